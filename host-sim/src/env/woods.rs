//! Wilson's ANIMAT "woods" environments: a toroidal grid of empty cells,
//! rocks (trees) and food, read from a text map.
//!
//! # Map format
//!
//! One row per line, `.` for an empty cell and one letter per cell for a kind
//! of rock or food. Which letters are rocks and which are food is given by the
//! caller (for Woods1: rocks `"O"`, foods `"F"`). All rows must be equally
//! wide; blank trailing lines are ignored. The grid wraps around in both
//! directions: the row above the first is the last, the column left of the
//! first is the last.
//!
//! # Sensing
//!
//! The animat senses its 8 neighbours clockwise from north (N, NE, E, SE, S,
//! SW, W, NW). Each neighbour is coded in 2 bits when the map has exactly one
//! rock kind and one food kind (Wilson's Woods1 code), in 3 bits otherwise
//! (Wilson's Woods2 code, XCS 1995: the first bit says food, the second
//! that the cell is not empty, the third the kind):
//!
//! | cell            | 2-bit code | 3-bit code                    |
//! |-----------------|------------|-------------------------------|
//! | empty           | `00`       | `000`                         |
//! | rock kind `k`   | `10`       | `01k`: `010` (O), `011` (Q)   |
//! | food kind `k`   | `11`       | `11k`: `110` (F), `111` (G)   |
//!
//! `k` is the 0-based index of the letter in the caller's rocks or foods
//! string, so at most 2 rock kinds and 2 food kinds are possible. The codes
//! are laid out left to right: the north neighbour's code first, the first
//! bit of each code leftmost, giving a message of 16 or 24 bits.
//!
//! # Moving
//!
//! Directions 0 to 7 are N, NE, E, SE, S, SW, W, NW. A move into a rock
//! leaves the animat where it was; diagonal moves are allowed whatever the
//! neighbouring cells hold. Moving onto food ends a trial.
//!
//! # Woods1
//!
//! `maps/woods1.txt` is Woods1 from Wilson, "ZCS: A zeroth level classifier
//! system", *Evolutionary Computation* 2(1), 1994: a 5x5 tile, repeated
//! indefinitely in the paper, holding a 3x3 block of trees with the food in
//! its top-right corner and a one-cell empty border. The file stores a single
//! tile; on the torus that is equivalent to the repeated tiling (same
//! sensations, same moves). It has 16 empty cells and an optimal mean of
//! 27/16 = 1.6875 steps to food (Wilson reports 1.7).
//!
//! ```text
//! .....
//! .OOF.
//! .OOO.
//! .OOO.
//! .....
//! ```
//!
//! # Woods2
//!
//! `maps/woods2.txt` is Woods2 from Wilson, "Classifier fitness based on
//! accuracy", *Evolutionary Computation* 3(2), 1995: 30x15 cells, eighteen
//! 3x3 blocks of two rock kinds (`O`, `Q`) with food of two kinds (`F`, `G`)
//! in a corner, two empty rows between block rows and two empty columns
//! between blocks (one at the map's edges, which wrap). Run it with
//! `--rocks OQ --foods FG`. Its 288 empty cells are 1 or 2 steps from food:
//! an optimal mean of 1.6875 steps (Wilson reports 1.7).
//!
//! # Example
//!
//! ```
//! use host_sim::env::woods::{Maze, Position};
//! use lcs_nostd::robot::Direction;
//!
//! let maze = Maze::parse(".O.\n...\n..F\n", "O", "F").unwrap();
//! assert_eq!(maze.sensor_bits(), 16);
//!
//! // From the top-left corner: north and west wrap around; the rock is to
//! // the east and the food to the north-west.
//! let start = Position { x: 0, y: 0 };
//! //                 N  NE E  SE S  SW W  NW
//! assert_eq!(maze.sense(start).to_string(), "0000100000000011");
//!
//! // East is a rock: the animat stays put.
//! let blocked = maze.moved(start, Direction::E);
//! assert_eq!((blocked.to, blocked.food), (start, false));
//!
//! // North-west wraps onto the food.
//! let fed = maze.moved(start, Direction::NW);
//! assert_eq!((fed.to, fed.food), (Position { x: 2, y: 2 }, true));
//! ```

use crate::env::grid::{self, GridError};
use crate::env::{Environment, Feedback};
use lcs_nostd::robot::Direction;
use lcs_nostd::{Message, Xoshiro128};
use std::borrow::Borrow;
use std::collections::VecDeque;
use std::fmt;

/// Wilson's Woods1 (rocks `O`, food `F`), built in: `maze`'s default map.
pub const WOODS1: &str = include_str!("../../../maps/woods1.txt");

/// The most rock kinds a map can have (3-bit coding).
pub const MAX_ROCK_KINDS: usize = 2;
/// The most food kinds a map can have (3-bit coding).
pub const MAX_FOOD_KINDS: usize = 2;

/// A cell of the grid: `x` is the column (0 at the left), `y` the row (0 at
/// the top, north).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Position {
    /// Column, 0-based from the left.
    pub x: usize,
    /// Row, 0-based from the top.
    pub y: usize,
}

/// What a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cell {
    /// Nothing: the animat may stand here.
    Empty,
    /// A rock of the given kind (index in the rocks string): blocks moves.
    Rock(u8),
    /// Food of the given kind (index in the foods string): ends a trial.
    Food(u8),
}

/// The outcome of a move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Moved {
    /// Where the animat is after the move (unchanged if it hit a rock).
    pub to: Position,
    /// Whether `to` holds food: the animat is on the food, the trial ends.
    pub food: bool,
}

/// Why a map or its kind lists were refused. Line and column are 1-based.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WoodsError {
    /// The text is not a grid of known symbols.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// No cell holds food.
    #[error("the map has no food cell")]
    NoFood,
    /// No cell is empty, so there is nowhere to start a trial.
    #[error("the map has no empty cell")]
    NoEmptyCell,
    /// A letter listed both as a rock and as a food.
    #[error("'{symbol}' is listed both as a rock and as a food")]
    OverlappingKinds {
        /// The letter.
        symbol: char,
    },
    /// A letter listed twice in the same list.
    #[error("'{symbol}' is listed twice")]
    DuplicateKind {
        /// The letter.
        symbol: char,
    },
    /// `.`, white space or a control character used as a rock or food letter.
    #[error("{symbol:?} cannot name a rock or food kind")]
    ReservedSymbol {
        /// The symbol.
        symbol: char,
    },
    /// More rock kinds than the 3-bit code can hold.
    #[error("{count} rock kinds, at most {MAX_ROCK_KINDS} can be coded")]
    TooManyRocks {
        /// Number of rock kinds given.
        count: usize,
    },
    /// More food kinds than the 3-bit code can hold.
    #[error("{count} food kinds, at most {MAX_FOOD_KINDS} can be coded")]
    TooManyFoods {
        /// Number of food kinds given.
        count: usize,
    },
}

/// A kind list for error messages: the letters, or `none`.
fn shown(kinds: &str) -> &str {
    if kinds.is_empty() {
        "none"
    } else {
        kinds
    }
}

/// A woods world: a toroidal grid of empty cells, rocks and food.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Maze {
    width: usize,
    height: usize,
    /// Row-major, `y * width + x`.
    cells: Vec<Cell>,
    /// Row-major order.
    empty: Vec<Position>,
    /// Bits per sensed cell: 2 or 3.
    code_bits: u8,
    /// Letter of each rock kind.
    rocks: Vec<char>,
    /// Letter of each food kind.
    foods: Vec<char>,
}

impl Maze {
    /// Parses a map; `rocks` and `foods` list the letters of each kind of
    /// rock and food, kind `k` being the `k`-th letter.
    ///
    /// Fails on a symbol outside `.`, `rocks` and `foods`, on rows of unequal
    /// width, on a map with no food or no empty cell, on a letter listed twice
    /// (in the same list or in both), and on more than 2 rock or 2 food kinds.
    pub fn parse(text: &str, rocks: &str, foods: &str) -> Result<Self, WoodsError> {
        let rock_kinds: Vec<char> = rocks.chars().collect();
        let food_kinds: Vec<char> = foods.chars().collect();
        check_kinds(&rock_kinds, &food_kinds)?;
        let code_bits = if rock_kinds.len() == 1 && food_kinds.len() == 1 {
            2
        } else {
            if rock_kinds.len() > MAX_ROCK_KINDS {
                return Err(WoodsError::TooManyRocks {
                    count: rock_kinds.len(),
                });
            }
            if food_kinds.len() > MAX_FOOD_KINDS {
                return Err(WoodsError::TooManyFoods {
                    count: food_kinds.len(),
                });
            }
            3
        };

        let expected = format!(". (empty), rocks {}, foods {}", shown(rocks), shown(foods));
        let grid = grid::read(text, &expected, |symbol| {
            if symbol == '.' {
                Some(Cell::Empty)
            } else if let Some(k) = rock_kinds.iter().position(|&c| c == symbol) {
                Some(Cell::Rock(k as u8))
            } else {
                let k = food_kinds.iter().position(|&c| c == symbol)?;
                Some(Cell::Food(k as u8))
            }
        })?;
        let (width, height, cells) = (grid.width, grid.height, grid.cells);
        if !cells.iter().any(|c| matches!(c, Cell::Food(_))) {
            return Err(WoodsError::NoFood);
        }
        let empty: Vec<Position> = cells
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == Cell::Empty)
            .map(|(i, _)| Position {
                x: i % width,
                y: i / width,
            })
            .collect();
        if empty.is_empty() {
            return Err(WoodsError::NoEmptyCell);
        }
        Ok(Self {
            width,
            height,
            cells,
            empty,
            code_bits,
            rocks: rock_kinds,
            foods: food_kinds,
        })
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The empty cells in row-major order: the start positions of trials.
    pub fn empty_cells(&self) -> &[Position] {
        &self.empty
    }

    /// What the cell at `at` holds.
    ///
    /// # Panics
    ///
    /// If `at` lies outside the map.
    pub fn cell(&self, at: Position) -> Cell {
        self.cells[self.index(at)]
    }

    /// Width of a sensation: 16 bits (2 per neighbour) with one rock and one
    /// food kind, 24 bits (3 per neighbour) otherwise.
    pub fn sensor_bits(&self) -> u8 {
        8 * self.code_bits
    }

    /// The sensation at `at`: the codes of the 8 neighbours, N first,
    /// clockwise, wrapping around the edges.
    ///
    /// # Panics
    ///
    /// If `at` lies outside the map.
    pub fn sense(&self, at: Position) -> Message {
        self.index(at);
        let bits = u32::from(self.code_bits);
        let mut message = 0u32;
        for direction in Direction::ALL {
            let code = self.code(self.cell(self.neighbour(at, direction)));
            let first = u32::from(direction.index()) * bits;
            for j in 0..bits {
                if code >> (bits - 1 - j) & 1 == 1 {
                    message |= 1 << (first + j);
                }
            }
        }
        Message::new(message, self.sensor_bits()).expect("16 or 24 bits is a valid width")
    }

    /// The result of moving from `from` in `direction`, wrapping around the
    /// edges. A rock leaves the animat at `from`.
    ///
    /// # Panics
    ///
    /// If `from` lies outside the map.
    pub fn moved(&self, from: Position, direction: Direction) -> Moved {
        self.index(from);
        let target = self.neighbour(from, direction);
        match self.cell(target) {
            Cell::Rock(_) => Moved {
                to: from,
                food: matches!(self.cell(from), Cell::Food(_)),
            },
            Cell::Food(_) => Moved {
                to: target,
                food: true,
            },
            Cell::Empty => Moved {
                to: target,
                food: false,
            },
        }
    }

    /// The mean, over all empty cells, of the fewest moves to reach food:
    /// the best any animat can do. Infinite if some empty cell cannot reach
    /// food.
    pub fn optimal_steps(&self) -> f64 {
        let distances = self.distances_to_food();
        match distances.iter().copied().sum::<Option<u32>>() {
            Some(total) => f64::from(total) / distances.len() as f64,
            None => f64::INFINITY,
        }
    }

    /// The most moves an empty cell needs to reach food, the farthest
    /// cell's optimum; `None` if some empty cell cannot reach food.
    pub fn farthest_from_food(&self) -> Option<u32> {
        let distances = self.distances_to_food();
        distances
            .iter()
            .copied()
            .collect::<Option<Vec<u32>>>()?
            .into_iter()
            .max()
    }

    /// Whether every trial can reach food within `limit` steps, so that a
    /// trial that times out has done worse than the optimum from its start
    /// and the mean steps to food cannot look better than optimal.
    ///
    /// # Errors
    ///
    /// [`StepLimitError`] naming the unreachable cell or the farthest distance.
    pub fn check_step_limit(&self, limit: u32) -> Result<(), StepLimitError> {
        let distances = self.distances_to_food();
        if let Some(i) = distances.iter().position(Option::is_none) {
            let at = self.empty[i];
            return Err(StepLimitError::Unreachable {
                line: at.y + 1,
                column: at.x + 1,
            });
        }
        let farthest = distances.into_iter().flatten().max().unwrap_or(0);
        if farthest > limit {
            return Err(StepLimitError::TooFar { farthest, limit });
        }
        Ok(())
    }

    /// Each empty cell's fewest moves to food (in [`Maze::empty_cells`]'
    /// order), `None` where no food can be reached.
    fn distances_to_food(&self) -> Vec<Option<u32>> {
        // Breadth-first search outwards from every food cell at once through
        // empty cells; the 8 moves are symmetric, so the distance from a food
        // to a cell equals the cell's distance to its nearest food.
        let mut distance: Vec<Option<u32>> = vec![None; self.cells.len()];
        let mut queue = VecDeque::new();
        for (i, cell) in self.cells.iter().enumerate() {
            if matches!(cell, Cell::Food(_)) {
                distance[i] = Some(0);
                queue.push_back(Position {
                    x: i % self.width,
                    y: i / self.width,
                });
            }
        }
        while let Some(at) = queue.pop_front() {
            let next = distance[self.index(at)].expect("queued cells have a distance") + 1;
            for direction in Direction::ALL {
                let to = self.neighbour(at, direction);
                let i = self.index(to);
                if self.cells[i] == Cell::Empty && distance[i].is_none() {
                    distance[i] = Some(next);
                    queue.push_back(to);
                }
            }
        }
        self.empty
            .iter()
            .map(|&at| distance[self.index(at)])
            .collect()
    }

    /// Row-major index of `at`; panics unless `at` lies on the map.
    fn index(&self, at: Position) -> usize {
        assert!(
            at.x < self.width && at.y < self.height,
            "{at:?} lies outside the {}x{} map",
            self.width,
            self.height
        );
        at.y * self.width + at.x
    }

    /// The neighbour of `at` in `direction`, wrapping around.
    fn neighbour(&self, at: Position, direction: Direction) -> Position {
        // The robot's compass: N, NE, E, SE, S, SW, W, NW.
        let (dx, dy) = direction.step();
        Position {
            x: (at.x + self.width).wrapping_add_signed(dx as isize) % self.width,
            y: (at.y + self.height).wrapping_add_signed(dy as isize) % self.height,
        }
    }

    /// The sensor code of a cell, in the low `code_bits` bits.
    fn code(&self, cell: Cell) -> u32 {
        match (self.code_bits, cell) {
            (_, Cell::Empty) => 0b000,
            (2, Cell::Rock(_)) => 0b10,
            (2, Cell::Food(_)) => 0b11,
            (_, Cell::Rock(k)) => 0b010 | u32::from(k),
            (_, Cell::Food(k)) => 0b110 | u32::from(k),
        }
    }
}

impl fmt::Display for Maze {
    /// The map as parsed: one row per line, each ending in a newline.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for row in self.cells.chunks(self.width) {
            for cell in row {
                let symbol = match cell {
                    Cell::Empty => '.',
                    Cell::Rock(k) => self.rocks[usize::from(*k)],
                    Cell::Food(k) => self.foods[usize::from(*k)],
                };
                fmt::Write::write_char(f, symbol)?;
            }
            f.write_str("\n")?;
        }
        Ok(())
    }
}

/// Checks the kind letters: none reserved, none listed twice.
fn check_kinds(rocks: &[char], foods: &[char]) -> Result<(), WoodsError> {
    let all: Vec<char> = rocks.iter().chain(foods).copied().collect();
    for (i, &symbol) in all.iter().enumerate() {
        if symbol == '.' || symbol.is_whitespace() || symbol.is_control() {
            return Err(WoodsError::ReservedSymbol { symbol });
        }
        if let Some(j) = all[..i].iter().position(|&c| c == symbol) {
            // j < i: a repeat within the rocks, within the foods, or across.
            return Err(if j < rocks.len() && i >= rocks.len() {
                WoodsError::OverlappingKinds { symbol }
            } else {
                WoodsError::DuplicateKind { symbol }
            });
        }
    }
    Ok(())
}

/// The most steps a woods trial may take by default (Wilson's).
pub const STEP_LIMIT: u32 = 50;

/// A maze whose trials cannot all reach food within the step limit: the
/// steps to food it reports would then be cut off by the limit, even
/// better than the optimum.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum StepLimitError {
    /// An empty cell from which no food can be reached.
    #[error("line {line}, column {column}: no food can be reached from this empty cell")]
    Unreachable {
        /// 1-based line of the cell.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// The farthest empty cell is more steps from food than a trial may take.
    #[error("the farthest empty cell is {farthest} steps from food, more than a trial's {limit}")]
    TooFar {
        /// The farthest cell's fewest moves to food.
        farthest: u32,
        /// The step limit.
        limit: u32,
    },
}

/// A woods maze as an [`Environment`]: each trial starts on a random empty
/// cell and ends on food (rewarded) or after the step limit; its figure is
/// the steps taken. It borrows its maze (`&Maze`) or owns it (`Maze`, for
/// a task that outlives its caller's maze, as the Python package's does).
#[derive(Clone, Debug)]
pub struct WoodsTask<M: Borrow<Maze>> {
    maze: M,
    at: Position,
    limit: u32,
}

impl<M: Borrow<Maze>> WoodsTask<M> {
    /// Trials in `maze` of at most [`STEP_LIMIT`] steps.
    pub fn new(maze: M) -> Self {
        Self::with_step_limit(maze, STEP_LIMIT)
    }

    /// Trials in `maze` of at most `limit` steps (check it first with
    /// [`Maze::check_step_limit`]).
    pub fn with_step_limit(maze: M, limit: u32) -> Self {
        let at = maze.borrow().empty_cells()[0];
        Self { maze, at, limit }
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        self.maze.borrow()
    }
}

impl<M: Borrow<Maze>> Environment for WoodsTask<M> {
    fn condition_bits(&self) -> u8 {
        self.maze().sensor_bits()
    }

    fn action_bits(&self) -> u8 {
        3
    }

    fn max_steps(&self) -> u32 {
        self.limit
    }

    fn reset(&mut self, rng: &mut Xoshiro128) {
        let starts = self.maze().empty_cells();
        self.at = starts[rng.below(starts.len() as u32) as usize];
    }

    fn sense(&self) -> Message {
        self.maze().sense(self.at)
    }

    fn execute(&mut self, action: Message) -> Feedback {
        // The action's three bits, N first and clockwise.
        let moved = self
            .maze()
            .moved(self.at, Direction::wrapping(action.bits() as u8));
        self.at = moved.to;
        Feedback {
            reward: moved.food.then_some(true),
            done: moved.food,
        }
    }

    fn score(&self, steps: u32) -> u32 {
        steps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: usize, y: usize) -> Position {
        Position { x, y }
    }

    fn lands(to: Position, food: bool) -> Moved {
        Moved { to, food }
    }

    #[test]
    fn parses_woods1() {
        let maze = Maze::parse(WOODS1, "O", "F").unwrap();
        assert_eq!((maze.width(), maze.height()), (5, 5));
        assert_eq!(maze.empty_cells().len(), 16);
        assert_eq!(maze.sensor_bits(), 16);
        assert_eq!(maze.cell(at(3, 1)), Cell::Food(0));
        assert_eq!(maze.cell(at(1, 3)), Cell::Rock(0));
        assert_eq!(maze.to_string(), WOODS1);
        assert_eq!(maze.empty_cells()[0], at(0, 0));
        assert_eq!(maze.empty_cells()[5], at(0, 1));
    }

    #[test]
    fn woods1_optimum_is_27_over_16() {
        // 5 empty cells touch the food (1 step), the other 11 are 2 steps
        // away: 27 / 16 = 1.6875, Wilson's "1.7".
        let maze = Maze::parse(WOODS1, "O", "F").unwrap();
        assert_eq!(maze.optimal_steps(), 1.6875);
    }

    #[test]
    fn optimum_counts_detours_and_unreachable_food() {
        let maze = Maze::parse("..O..\n.FO..\n..O..\n", "O", "F").unwrap();
        // Column 2 is a full wall, but the torus wraps: columns 3 and 4 reach
        // the food round the back. Distances: columns 0..1 -> 1 (5 cells),
        // column 4 -> 2 (3 cells), column 3 -> 3 (3 cells).
        assert_eq!(maze.empty_cells().len(), 11);
        assert_eq!(maze.optimal_steps(), (5.0 + 6.0 + 9.0) / 11.0);

        assert_eq!(maze.farthest_from_food(), Some(3));
        assert_eq!(maze.check_step_limit(3), Ok(()));
        assert_eq!(
            maze.check_step_limit(2),
            Err(StepLimitError::TooFar {
                farthest: 3,
                limit: 2
            })
        );

        let walled = Maze::parse("F.O.O\nOOOOO\n", "O", "F").unwrap();
        assert_eq!(walled.optimal_steps(), f64::INFINITY);
        assert_eq!(walled.farthest_from_food(), None);
        // The cell between the rocks (column 4 of line 1) is walled off.
        assert_eq!(
            walled.check_step_limit(50),
            Err(StepLimitError::Unreachable { line: 1, column: 4 })
        );
    }

    #[test]
    fn senses_woods1_with_wilson_code() {
        let maze = Maze::parse(WOODS1, "O", "F").unwrap();
        // Above the left tree: N, NE, E empty, SE food, S and SW trees,
        // W and NW empty (N, NE and NW wrap onto the bottom row).
        assert_eq!(maze.sense(at(2, 0)).to_string(), "0000001110100000");
        // Right of the food, on the right edge: W is the food, SW a tree,
        // E wraps onto the empty left column.
        assert_eq!(maze.sense(at(4, 1)).to_string(), "0000000000101100");
    }

    #[test]
    fn two_bit_coding_by_hand() {
        let maze = Maze::parse("FOF\nO.O\n.OO\n", "O", "F").unwrap();
        let s = maze.sense(at(1, 1));
        assert_eq!(s.len(), 16);
        //                     N  NE E  SE S  SW W  NW
        assert_eq!(s.to_string(), "1011101010001011");
        let maze = Maze::parse("FOF\nO..\n.FO\n", "O", "F").unwrap();
        //                                     N  NE E  SE S  SW W  NW
        assert_eq!(maze.sense(at(1, 1)).to_string(), "1011001011001011");
    }

    #[test]
    fn three_bit_coding_by_hand() {
        // Wilson's Woods2 code: rocks O, Q = 010, 011; foods F, G = 110, 111.
        let maze = Maze::parse("OQF\n.G.\n.QO\n", "OQ", "FG").unwrap();
        assert_eq!(maze.sensor_bits(), 24);
        assert_eq!(maze.cell(at(1, 1)), Cell::Food(1));
        assert_eq!(maze.to_string(), "OQF\n.G.\n.QO\n");
        let s = maze.sense(at(0, 1));
        assert_eq!(s.len(), 24);
        // N=O 010, NE=Q 011, E=G 111, SE=Q 011, S=. 000, SW=O 010 (wraps),
        // W=. 000, NW=F 110.
        assert_eq!(s.to_string(), "010011111011000010000110");

        // One rock kind but two food kinds: 3 bits.
        let maze = Maze::parse("OF.\n.G.\n...\n", "O", "FG").unwrap();
        assert_eq!(maze.sensor_bits(), 24);
        //                                    N   NE  E   SE  S   SW  W   NW
        assert_eq!(maze.sense(at(1, 2)).to_string(), "111000000000110010000000");
        // No rock at all: 3 bits too.
        let maze = Maze::parse("F.\n..\n", "", "F").unwrap();
        assert_eq!(maze.sensor_bits(), 24);
        assert_eq!(maze.sense(at(1, 1)).to_string(), "000110000110000110000110");
    }

    #[test]
    fn woods2_is_wilsons() {
        let text = include_str!("../../../maps/woods2.txt");
        let maze = Maze::parse(text, "OQ", "FG").unwrap();
        assert_eq!((maze.width(), maze.height()), (30, 15));
        assert_eq!(maze.sensor_bits(), 24);
        let foods = (0..15)
            .flat_map(|y| (0..30).map(move |x| at(x, y)))
            .filter(|&p| matches!(maze.cell(p), Cell::Food(_)))
            .count();
        assert_eq!(foods, 18);
        // Wilson's 1.7, exactly: 288 empty cells, 90 one step from food and
        // 198 two.
        assert_eq!(maze.empty_cells().len(), 288);
        assert_eq!(maze.optimal_steps(), 1.6875);
    }

    #[test]
    fn sensing_wraps_around() {
        // A 4x3 map with marks only on the far edges of the corner (0,0).
        let maze = Maze::parse(".O.F\n....\nF..O\n", "O", "F").unwrap();
        // N (0,2)=F, NE (1,2)=., E (1,0)=O, SE (1,1)=., S (0,1)=.,
        // SW (3,1)=., W (3,0)=F, NW (3,2)=O.
        //                                    N  NE E  SE S  SW W  NW
        assert_eq!(maze.sense(at(0, 0)).to_string(), "1100100000001110");
    }

    #[test]
    fn moving_wraps_and_rocks_block() {
        let maze = Maze::parse(".O.F\n....\nF..O\n", "O", "F").unwrap();
        let from = at(0, 0);
        assert_eq!(maze.moved(from, Direction::N), lands(at(0, 2), true));
        assert_eq!(maze.moved(from, Direction::NE), lands(at(1, 2), false));
        assert_eq!(maze.moved(from, Direction::E), lands(from, false));
        assert_eq!(maze.moved(from, Direction::SE), lands(at(1, 1), false));
        assert_eq!(maze.moved(from, Direction::S), lands(at(0, 1), false));
        assert_eq!(maze.moved(from, Direction::SW), lands(at(3, 1), false));
        assert_eq!(maze.moved(from, Direction::W), lands(at(3, 0), true));
        assert_eq!(maze.moved(from, Direction::NW), lands(from, false));
        // Diagonals pass between rocks.
        let maze = Maze::parse(".O.\nO.F\n...\n", "O", "F").unwrap();
        assert_eq!(maze.moved(at(0, 0), Direction::SE), lands(at(1, 1), false));
        // Moving off the bottom-right corner wraps to the top-left.
        assert_eq!(maze.moved(at(2, 2), Direction::SE), lands(at(0, 0), false));
    }

    #[test]
    fn unknown_symbol_reports_line_and_column() {
        let err = Maze::parse(".....\n.OOF.\n....X\n", "O", "F").unwrap_err();
        assert!(matches!(
            err,
            WoodsError::Grid(GridError::UnknownSymbol {
                line: 3,
                column: 5,
                symbol: 'X',
                ..
            })
        ));
        assert_eq!(
            err.to_string(),
            "line 3, column 5: unknown symbol 'X' (expected . (empty), rocks O, foods F)"
        );
        let err = Maze::parse("F. x\n", "", "F").unwrap_err();
        assert_eq!(
            err.to_string(),
            "line 1, column 3: unknown symbol ' ' (expected . (empty), rocks none, foods F)"
        );
    }

    #[test]
    fn ragged_row_reports_line_and_column() {
        let err = Maze::parse("....\n.F..\n...\n....\n", "O", "F").unwrap_err();
        assert_eq!(
            err.to_string(),
            "line 3, column 4: row is 3 cells wide, expected 4 (the width of line 1)"
        );
        let err = Maze::parse("..\n.F.\n", "O", "F").unwrap_err();
        assert!(matches!(
            err,
            WoodsError::Grid(GridError::RaggedRow {
                line: 2,
                column: 3,
                expected: 2,
                found: 3,
                first_line: 1
            })
        ));
        let err = Maze::parse("..\n\n.F\n", "O", "F").unwrap_err();
        assert!(matches!(
            err,
            WoodsError::Grid(GridError::RaggedRow {
                line: 2,
                found: 0,
                ..
            })
        ));
    }

    #[test]
    fn blank_edges_and_crlf_are_accepted() {
        let maze = Maze::parse("\n.F\r\n..\r\n\r\n  \n\n", "O", "F").unwrap();
        assert_eq!((maze.width(), maze.height()), (2, 2));
        let no_rows = Err(WoodsError::Grid(GridError::NoRows));
        assert_eq!(Maze::parse("\n \n", "O", "F"), no_rows);
        assert_eq!(Maze::parse("", "O", "F"), no_rows);
    }

    #[test]
    fn map_needs_food_and_an_empty_cell() {
        assert_eq!(Maze::parse("..\n.O\n", "O", "F"), Err(WoodsError::NoFood));
        assert_eq!(
            Maze::parse("FO\nOO\n", "O", "F"),
            Err(WoodsError::NoEmptyCell)
        );
        assert_eq!(WoodsError::NoFood.to_string(), "the map has no food cell");
    }

    #[test]
    fn kind_lists_are_checked() {
        let err = Maze::parse(".F\n", "OF", "F").unwrap_err();
        assert_eq!(err, WoodsError::OverlappingKinds { symbol: 'F' });
        assert_eq!(
            err.to_string(),
            "'F' is listed both as a rock and as a food"
        );
        assert_eq!(
            Maze::parse(".F\n", "OO", "F"),
            Err(WoodsError::DuplicateKind { symbol: 'O' })
        );
        assert_eq!(
            Maze::parse(".F\n", "O", "FGF"),
            Err(WoodsError::DuplicateKind { symbol: 'F' })
        );
        assert_eq!(
            Maze::parse(".F\n", "O.", "F"),
            Err(WoodsError::ReservedSymbol { symbol: '.' })
        );
        assert_eq!(
            Maze::parse(".F\n", "O", "F "),
            Err(WoodsError::ReservedSymbol { symbol: ' ' })
        );
        assert_eq!(
            Maze::parse(".F\n", "OPQ", "F"),
            Err(WoodsError::TooManyRocks { count: 3 })
        );
        assert_eq!(
            Maze::parse(".F\n", "O", "FGH"),
            Err(WoodsError::TooManyFoods { count: 3 })
        );
        // The limits themselves are fine.
        assert!(Maze::parse(".FG\nOQ.\n", "OQ", "FG").is_ok());
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn positions_off_the_map_panic() {
        let maze = Maze::parse(WOODS1, "O", "F").unwrap();
        maze.sense(at(5, 0));
    }
}
