//! The world's map: the grid, its obstacles, the goal, the lair and the
//! robot's start, read from text (see the format in [`super`]) or generated.

use crate::env::grid::{self, GridError};

use crate::env::woods::Position;
use lcs_nostd::robot::Direction;
use lcs_nostd::Xoshiro128;
use std::collections::VecDeque;

/// The default map, `maps/paper.txt`: a world like the paper's Fig. 2.
pub const PAPER_MAP: &str = include_str!("../../../../maps/paper.txt");

/// The most rows, and the most columns, a map may have.
pub const MAX_MAP_SIDE: usize = grid::MAX_SIDE;

/// The most bytes a map file may have.
pub const MAX_MAP_BYTES: u64 = grid::MAX_BYTES;

/// Distance of a cell the BFS did not reach.
pub(super) const UNREACHED: u32 = u32::MAX;

/// Why a map was refused. Lines and columns are 1-based (columns counted in
/// characters) and refer to the text given to [`Map::parse`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MapError {
    /// The text is not a grid of known symbols.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// No goal, or no lair.
    #[error("the map has no {name} '{symbol}'")]
    Missing {
        /// `goal` or `lair`.
        name: &'static str,
        /// `G` or `L`.
        symbol: char,
    },
    /// A second goal, lair or robot start.
    #[error("line {line}, column {column}: a second {name} '{symbol}' (the first is at line {first_line}, column {first_column})")]
    Duplicate {
        /// `goal`, `lair` or `robot start`.
        name: &'static str,
        /// `G`, `L` or `R`.
        symbol: char,
        /// Line of the second one.
        line: usize,
        /// Column of the second one.
        column: usize,
        /// Line of the first one.
        first_line: usize,
        /// Column of the first one.
        first_column: usize,
    },
    /// Two features not connected through free cells.
    #[error("line {line}, column {column}: the {name} '{symbol}' cannot be reached from the {from_name} '{from_symbol}' at line {from_line}, column {from_column} (8-neighbour moves through non-obstacle cells)")]
    Unreachable {
        /// `lair` (from the goal) or `robot start` (from the lair).
        name: &'static str,
        /// `L` or `R`.
        symbol: char,
        /// Line of the unreachable feature.
        line: usize,
        /// Column of the unreachable feature.
        column: usize,
        /// `goal` or `lair`.
        from_name: &'static str,
        /// `G` or `L`.
        from_symbol: char,
        /// Line of the feature searched from.
        from_line: usize,
        /// Column of the feature searched from.
        from_column: usize,
    },
}

/// A parsed map: the grid, its obstacles, the goal, the lair and the robot's
/// start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Map {
    pub(super) width: usize,
    pub(super) height: usize,
    /// Row-major, `y * width + x`.
    pub(super) obstacles: Vec<bool>,
    pub(super) goal: Position,
    pub(super) lair: Position,
    pub(super) start: Position,
}

/// A map's fixed cells as `(x, y)`, `y = 0` the top row: what a picture
/// of the world or the replay page draws under the moving parts.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Cells {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Obstacle cells, row by row from the top.
    pub obstacles: Vec<(usize, usize)>,
    /// The goal cell.
    pub goal: (usize, usize),
    /// The lair cell.
    pub lair: (usize, usize),
}

/// Chebyshev distance.
pub(super) fn chebyshev(a: Position, b: Position) -> u32 {
    (a.x.abs_diff(b.x)).max(a.y.abs_diff(b.y)) as u32
}

/// `b - a` as signed `(dx, dy)`.
pub(super) fn offset(a: Position, b: Position) -> (i32, i32) {
    (b.x as i32 - a.x as i32, b.y as i32 - a.y as i32)
}

impl Map {
    /// Parses a map (see the module docs for the format).
    pub fn parse(text: &str) -> Result<Self, MapError> {
        let grid = grid::read(text, "# . G L R", |symbol| {
            "#.GLR".contains(symbol).then_some(symbol)
        })?;
        let first_line = grid.first_line;
        let (mut goal, mut lair, mut start) = (None, None, None);
        for (index, &symbol) in grid.cells.iter().enumerate() {
            let (slot, name) = match symbol {
                'G' => (&mut goal, "goal"),
                'L' => (&mut lair, "lair"),
                'R' => (&mut start, "robot start"),
                _ => continue,
            };
            let here = Position {
                x: index % grid.width,
                y: index / grid.width,
            };
            if let Some(first) = *slot {
                let (line, column) = grid.place(index);
                let (first_line, first_column) = Self::place(first_line, first);
                return Err(MapError::Duplicate {
                    name,
                    symbol,
                    line,
                    column,
                    first_line,
                    first_column,
                });
            }
            *slot = Some(here);
        }
        let (width, height) = (grid.width, grid.height);
        let obstacles = grid.cells.iter().map(|&symbol| symbol == '#').collect();
        let goal = goal.ok_or(MapError::Missing {
            name: "goal",
            symbol: 'G',
        })?;
        let lair = lair.ok_or(MapError::Missing {
            name: "lair",
            symbol: 'L',
        })?;
        let map = Self {
            width,
            height,
            obstacles,
            goal,
            lair,
            start: start.unwrap_or(lair),
        };

        let unreachable = |name, symbol, at: Position, from_name, from_symbol, from: Position| {
            let (line, column) = Self::place(first_line, at);
            let (from_line, from_column) = Self::place(first_line, from);
            MapError::Unreachable {
                name,
                symbol,
                line,
                column,
                from_name,
                from_symbol,
                from_line,
                from_column,
            }
        };
        if map.distances_from(goal)[map.index(lair)] == UNREACHED {
            return Err(unreachable("lair", 'L', lair, "goal", 'G', goal));
        }
        if let Some(start) = start {
            if map.distances_from(lair)[map.index(start)] == UNREACHED {
                return Err(unreachable("robot start", 'R', start, "lair", 'L', lair));
            }
        }
        Ok(map)
    }

    /// The default map, [`PAPER_MAP`].
    pub fn paper() -> Self {
        Self::parse(PAPER_MAP).expect("maps/paper.txt is a valid map")
    }

    /// A generated map: 16 to 28 columns by 10 to 18 rows holding partitions
    /// across the map with doorways, corridors (two parallel walls with
    /// gaps), rooms (outlines of 4x4 to 10x8 boxes with doorways), walls
    /// (straight runs of 3 to 10 cells), blocks (2x2 to 4x3) and single
    /// rocks, with the goal, the lair and the start on free cells
    /// connected to each other, the lair farther than `radius` from the goal
    /// and room left for objects. After 64 failed draws (never seen) it is
    /// the paper map.
    pub fn random(rng: &mut Xoshiro128, radius: u32) -> Self {
        for _ in 0..64 {
            if let Some(map) = Self::draw(rng, radius) {
                return map;
            }
        }
        Self::paper()
    }

    fn draw(rng: &mut Xoshiro128, radius: u32) -> Option<Self> {
        let width = 16 + rng.below(13) as usize;
        let height = 10 + rng.below(9) as usize;
        let mut obstacles = vec![false; width * height];
        let at = |rng: &mut Xoshiro128, below: usize| rng.below(below as u32) as usize;
        // A box anywhere: its corner, then its width and height drawn from
        // `least + [0, spread)`.
        let place = |rng: &mut Xoshiro128, (least_w, spread_w), (least_h, spread_h)| {
            let (x, y) = (at(rng, width), at(rng, height));
            let (w, h) = (least_w + at(rng, spread_w), least_h + at(rng, spread_h));
            (x, y, w, h)
        };
        // A straight run from (x, y), horizontal or vertical, with a gap of
        // one or two cells every `every` cells (0: no gaps).
        let mut run = |x: usize, y: usize, length: usize, horizontal: bool, every: usize| {
            for k in 0..length {
                if every > 0 && k % every >= every - 1 - (k / every) % 2 {
                    continue;
                }
                let (cx, cy) = if horizontal { (x + k, y) } else { (x, y + k) };
                if cx < width && cy < height {
                    obstacles[cy * width + cx] = true;
                }
            }
        };
        for _ in 0..at(rng, 3) {
            // A partition across the map with doorways.
            let horizontal = rng.chance(0.5);
            let (span, across) = if horizontal {
                (width, height)
            } else {
                (height, width)
            };
            let line = 2 + at(rng, across - 4);
            let every = 4 + at(rng, 6);
            let (x, y) = if horizontal { (0, line) } else { (line, 0) };
            run(x, y, span, horizontal, every);
        }
        for _ in 0..at(rng, 3) {
            // A corridor: two parallel walls one or two cells apart.
            let horizontal = rng.chance(0.5);
            let (x, y, length) = (at(rng, width), at(rng, height), 5 + at(rng, 10));
            let apart = 2 + at(rng, 2);
            let every = if rng.chance(0.5) { 0 } else { 5 + at(rng, 5) };
            run(x, y, length, horizontal, every);
            let (x2, y2) = if horizontal {
                (x, y + apart)
            } else {
                (x + apart, y)
            };
            run(x2, y2, length, horizontal, every);
        }
        for _ in 0..at(rng, 5) {
            // A room: a box's outline with doorways, gapped as the
            // partitions are. Its corners give the inner corners, three
            // blocked neighbours in a row, that straight runs rarely make.
            let (x, y, w, h) = place(rng, (4, 7), (4, 5));
            let every = 4 + at(rng, 6);
            run(x, y, w, true, every);
            run(x, y + h - 1, w, true, every);
            run(x, y, h, false, every);
            run(x + w - 1, y, h, false, every);
        }
        for _ in 0..at(rng, 5) {
            let (x, y, length) = (at(rng, width), at(rng, height), 3 + at(rng, 8));
            run(x, y, length, rng.chance(0.5), 0);
        }
        for _ in 0..at(rng, 5) {
            let (x, y, w, h) = place(rng, (2, 3), (2, 2));
            for dy in 0..h {
                run(x, y + dy, w, true, 0);
            }
        }
        for _ in 0..at(rng, 12) {
            let (x, y) = (at(rng, width), at(rng, height));
            run(x, y, 1, true, 0);
        }
        let free: Vec<Position> = (0..height)
            .flat_map(|y| (0..width).map(move |x| Position { x, y }))
            .filter(|p| !obstacles[p.y * width + p.x])
            .collect();
        if free.len() < 3 {
            return None;
        }
        let pick = |rng: &mut Xoshiro128| free[rng.below(free.len() as u32) as usize];
        let (goal, lair, start) = (pick(rng), pick(rng), pick(rng));
        let map = Self {
            width,
            height,
            obstacles,
            goal,
            lair,
            start,
        };
        let to_goal = map.distances_from(goal);
        let connected = |p: Position| to_goal[map.index(p)] != UNREACHED;
        let room = (0..height)
            .flat_map(|y| (0..width).map(move |x| Position { x, y }))
            .any(|p| connected(p) && chebyshev(p, goal) > radius);
        (chebyshev(goal, lair) > radius && connected(lair) && connected(start) && room)
            .then_some(map)
    }

    /// 1-based line and column of a cell.
    fn place(first_line: usize, at: Position) -> (usize, usize) {
        (first_line + at.y, at.x + 1)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Whether cell `(x, y)` is an obstacle; cells outside the grid count as
    /// obstacles.
    pub fn is_obstacle(&self, x: usize, y: usize) -> bool {
        x >= self.width || y >= self.height || self.obstacles[y * self.width + x]
    }

    /// The map's cells as pictures and pages draw them.
    pub fn cells(&self) -> Cells {
        let (goal, lair) = (self.goal(), self.lair());
        Cells {
            width: self.width,
            height: self.height,
            obstacles: (0..self.height)
                .flat_map(|y| (0..self.width).map(move |x| (x, y)))
                .filter(|&(x, y)| self.is_obstacle(x, y))
                .collect(),
            goal: (goal.x, goal.y),
            lair: (lair.x, lair.y),
        }
    }

    /// Whether the signed cell `(x, y)` is outside the grid or an obstacle.
    pub(super) fn blocked(&self, x: i32, y: i32) -> bool {
        x < 0 || y < 0 || self.is_obstacle(x as usize, y as usize)
    }

    /// The goal.
    pub fn goal(&self) -> Position {
        self.goal
    }

    /// The lair.
    pub fn lair(&self) -> Position {
        self.lair
    }

    /// The robot's start: the `R` cell, or the lair.
    pub fn start(&self) -> Position {
        self.start
    }

    /// The neighbour of `at` in `direction`, unless blocked.
    pub(super) fn neighbour(&self, at: Position, direction: Direction) -> Option<Position> {
        let (dx, dy) = direction.step();
        let (x, y) = (at.x as i32 + dx, at.y as i32 + dy);
        (!self.blocked(x, y)).then_some(Position {
            x: x as usize,
            y: y as usize,
        })
    }

    /// The direction in which `steps` steps from `from` (as the robot takes
    /// them: stopping before an obstacle, and once within path distance 1
    /// of `to`) end nearest `to` by 8-neighbour paths; ties go to the
    /// direction at the least angle from `heading`, then to the lowest.
    /// `None` when `to` cannot be reached from `from`.
    pub fn path_move(
        &self,
        from: Position,
        to: Position,
        steps: u8,
        heading: Direction,
    ) -> Option<Direction> {
        let distance = self.distances_from(to);
        if distance[self.index(from)] == UNREACHED {
            return None;
        }
        let end = |d: Direction| {
            let mut at = from;
            for _ in 0..steps {
                match self.neighbour(at, d) {
                    Some(next) => at = next,
                    None => break,
                }
                if distance[self.index(at)] <= 1 {
                    break;
                }
            }
            distance[self.index(at)]
        };
        Direction::ALL
            .into_iter()
            .min_by_key(|&d| (end(d), d.steps_from(heading)))
    }

    pub(super) fn index(&self, at: Position) -> usize {
        at.y * self.width + at.x
    }

    /// 8-neighbour BFS distances from `from` through free cells, row-major;
    /// [`UNREACHED`] where it cannot go.
    pub(super) fn distances_from(&self, from: Position) -> Vec<u32> {
        let mut distance = vec![UNREACHED; self.width * self.height];
        distance[self.index(from)] = 0;
        let mut queue = VecDeque::from([from]);
        while let Some(at) = queue.pop_front() {
            let next = distance[self.index(at)] + 1;
            for d in Direction::ALL {
                if let Some(n) = self.neighbour(at, d) {
                    let i = self.index(n);
                    if distance[i] == UNREACHED {
                        distance[i] = next;
                        queue.push_back(n);
                    }
                }
            }
        }
        distance
    }
}
