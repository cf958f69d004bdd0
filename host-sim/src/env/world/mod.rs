//! The paper's world: a bounded grid with obstacles, a fixed goal and lair,
//! the robot, and a moving object that walks to the goal.
//!
//! # Map format
//!
//! One row per line: `#` obstacle, `.` free, `G` the goal (exactly one),
//! `L` the lair (exactly one), `R` the robot's start (at most one; the lair
//! when absent). `G`, `L` and `R` cells are free. All rows must be equally
//! wide; blank lines before the first and after the last row are ignored.
//! The goal and the lair, and the start and the lair, must be connected by
//! 8-neighbour moves through free cells. `x` is the column (0 at the left),
//! `y` the row (0 at the top, north); directions are numbered clockwise from
//! north as in [`lcs_nostd::robot`]. Diagonal moves are allowed whatever the
//! two cells beside them hold.
//!
//! # A cycle
//!
//! [`World::apply`] moves the robot `speed` steps, one at a time, stopping
//! before the first step into an obstacle or out of the grid, and stopping
//! with a catch as soon as it is within Chebyshev distance 1 of the object.
//! Then, on every `object_period`-th cycle of the episode, the object takes
//! one step along a shortest path to the goal (ties: lowest direction
//! number; it stays on the goal) and may be caught the same way. The object
//! is *lost* for the rest of the episode once it is within `lost_radius` of
//! the goal; the emergency is heard while it is within `emergency_radius`
//! and not lost. An episode ends with a catch, with an escape (the robot on
//! the lair at the end of a cycle while the object is lost) or after
//! `episode_limit` cycles; a new object then appears at a random cell (see
//! [`World::apply`]) while the robot stays where it is.
//!
//! ```
//! use host_sim::env::teacher;
//! use host_sim::env::world::{Event, Map, World, WorldConfig};
//! use lcs_nostd::robot::{Direction, Move};
//!
//! let mut world = World::new(Map::paper(), WorldConfig::default(), 7).unwrap();
//! assert_eq!((world.map().width(), world.map().height()), (24, 16));
//! let mut events = Vec::new();
//! for _ in 0..500 {
//!     let percept = world.percept();
//!     let correct = teacher::correct_move(&percept);
//!     assert_eq!(correct, world.correct_move_from_state());
//!     // Follow the teacher, taking the lowest correct direction.
//!     let direction = Direction::lowest_in(correct.directions).unwrap();
//!     let mv = Move { direction, speed: correct.speed };
//!     events.push(world.apply(mv));
//! }
//! assert!(events.contains(&Event::Caught));
//! assert_eq!(world.counters().episodes, world.counters().catches
//!     + world.counters().escapes + world.counters().timeouts);
//! ```

mod config;
mod map;

pub use config::*;
pub use map::*;

use crate::env::teacher::CorrectMove;
use crate::env::woods::Position;
use lcs_nostd::robot::{Direction, Move, Percept};
use lcs_nostd::Xoshiro128;
use map::{chebyshev, offset, UNREACHED};

/// Why a world could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum WorldError {
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// No free cell connected to the goal lies farther than the emergency
    /// radius from it, so no object can appear.
    #[error("no free cell connected to the goal is farther than emergency_radius ({emergency_radius}) from it, so no object can appear")]
    NoSpawnCell {
        /// The emergency radius.
        emergency_radius: u32,
    },
}

/// How a cycle ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Event {
    /// The episode goes on.
    Continue,
    /// The robot came within distance 1 of the object; a new episode began.
    Caught,
    /// The robot stands on the lair and the object is lost; a new episode began.
    Escaped,
    /// The episode reached its cycle limit; a new episode began.
    Timeout,
}

/// What happened since the world was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Counters {
    /// Cycles run.
    pub cycles: u64,
    /// Episodes ended (`catches + escapes + timeouts`).
    pub episodes: u64,
    /// Episodes ended by a catch (even after the object was lost).
    pub catches: u64,
    /// Episodes ended by an escape.
    pub escapes: u64,
    /// Episodes ended by the cycle limit.
    pub timeouts: u64,
    /// Episodes not ended by a catch in which the object got lost: the
    /// escapes plus the timeouts with the object lost.
    pub losses: u64,
}

/// How a training world changes from one episode to the next, so that the
/// controller meets layouts, bearings and obstacle rings a single map never
/// shows.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Variation {
    /// More maps: each new episode takes the next one, in turn with the
    /// world's own (the robot stays on its cell if it is free there, and
    /// starts at the map's start otherwise).
    pub maps: Vec<Map>,
    /// At each new episode, the goal and the lair move to random free cells:
    /// the lair connected to the goal and farther than the emergency radius
    /// from it, with room left for an object to appear.
    pub relocate: bool,
    /// At each new episode, a freshly generated map ([`Map::random`]) in
    /// turn with the others: domain randomisation, so obstacle layouts vary
    /// as much as bearings do.
    pub random_maps: bool,
}

/// The world: map, robot, moving object and the random source placing
/// objects.
#[derive(Clone, Debug)]
pub struct World {
    map: Map,
    config: WorldConfig,
    rng: Xoshiro128,
    /// BFS distance of each cell to the goal, row-major.
    to_goal: Vec<u32>,
    /// Free cells connected to the goal and farther than the emergency radius.
    spawns: Vec<Position>,
    robot: Position,
    object: Position,
    lost: bool,
    /// Whether the object was lost when the last episode ended.
    ended_lost: bool,
    /// Cycles run in the current episode.
    cycle: u32,
    counters: Counters,
    /// The maps episodes take in turn (the first is the world's own) and
    /// the index of the current one; empty without variation.
    maps: Vec<Map>,
    current: usize,
    relocate: bool,
    /// After each turn through `maps`, an episode on a generated map.
    random_maps: bool,
    /// The current episode runs on a generated map.
    on_random: bool,
    /// Variation is on; off, new episodes return to the world's own map.
    varying: bool,
}

/// Cells of `map` farther than `radius` from `goal` and connected to it,
/// and the BFS distances to the goal.
fn spawn_cells(map: &Map, goal: Position, radius: u32) -> (Vec<u32>, Vec<Position>) {
    let to_goal = map.distances_from(goal);
    let spawns = (0..map.height)
        .flat_map(|y| (0..map.width).map(move |x| Position { x, y }))
        .filter(|&p| to_goal[map.index(p)] != UNREACHED && chebyshev(p, goal) > radius)
        .collect();
    (to_goal, spawns)
}

/// Tries for a random goal and lair on a map before keeping its own.
const RELOCATION_TRIES: u32 = 32;

impl World {
    /// A world on `map`, the robot at the map's start and a first object
    /// placed from `seed`.
    pub fn new(map: Map, config: WorldConfig, seed: u64) -> Result<Self, WorldError> {
        Self::varying(map, Variation::default(), config, seed)
    }

    /// A world that starts on `map` and changes at every new episode as
    /// `variation` says. Every map must leave room for an object.
    pub fn varying(
        map: Map,
        variation: Variation,
        config: WorldConfig,
        seed: u64,
    ) -> Result<Self, WorldError> {
        config.validate()?;
        let no_room = WorldError::NoSpawnCell {
            emergency_radius: config.emergency_radius,
        };
        for m in &variation.maps {
            if spawn_cells(m, m.goal, config.emergency_radius).1.is_empty() {
                return Err(no_room);
            }
        }
        let (to_goal, spawns) = spawn_cells(&map, map.goal, config.emergency_radius);
        if spawns.is_empty() {
            return Err(no_room);
        }
        let start = map.start;
        let varies = variation.relocate || variation.random_maps || !variation.maps.is_empty();
        let maps = if varies {
            std::iter::once(map.clone()).chain(variation.maps).collect()
        } else {
            Vec::new()
        };
        let mut world = Self {
            map,
            config,
            rng: Xoshiro128::from_u64(seed),
            to_goal,
            spawns,
            robot: start,
            object: start,
            lost: false,
            ended_lost: false,
            cycle: 0,
            counters: Counters::default(),
            maps,
            current: 0,
            relocate: variation.relocate,
            random_maps: variation.random_maps,
            on_random: false,
            varying: true,
        };
        world.new_object();
        Ok(world)
    }

    /// Turns the variation on or off from the next episode on; off, new
    /// episodes take the world's own map, goal and lair.
    pub fn set_varying(&mut self, on: bool) {
        self.varying = on;
    }

    /// The next episode's layout: the next map (or a generated one), and a
    /// random goal and lair.
    fn vary(&mut self) {
        if self.maps.is_empty() {
            return;
        }
        let radius = self.config.emergency_radius;
        if !self.varying {
            if self.current != 0 || self.on_random || self.relocate {
                self.current = 0;
                self.on_random = false;
                self.enter(self.maps[0].clone());
            }
            return;
        }
        let generated = self.random_maps && !self.on_random;
        self.on_random = generated;
        let mut map = if generated {
            Map::random(&mut self.rng, radius)
        } else {
            self.current = (self.current + 1) % self.maps.len();
            self.maps[self.current].clone()
        };
        if self.relocate && !generated {
            for _ in 0..RELOCATION_TRIES {
                if let Some(moved) = self.relocated(&map) {
                    map = moved;
                    break;
                }
            }
        }
        self.enter(map);
    }

    /// Makes `map` the current one; the robot stays on its cell if it is
    /// free and connected to the goal there, and starts at the map's start
    /// otherwise.
    fn enter(&mut self, map: Map) {
        let (to_goal, spawns) = spawn_cells(&map, map.goal, self.config.emergency_radius);
        if map.is_obstacle(self.robot.x, self.robot.y)
            || to_goal[map.index(self.robot)] == UNREACHED
        {
            self.robot = map.start;
        }
        (self.map, self.to_goal, self.spawns) = (map, to_goal, spawns);
    }

    /// `map` with its goal and lair on random free cells, if the draw
    /// leaves the lair connected to the goal, outside the emergency radius,
    /// and room for an object.
    fn relocated(&mut self, map: &Map) -> Option<Map> {
        let free: Vec<Position> = (0..map.height)
            .flat_map(|y| (0..map.width).map(move |x| Position { x, y }))
            .filter(|p| !map.is_obstacle(p.x, p.y))
            .collect();
        let pick = |rng: &mut Xoshiro128| free[rng.below(free.len() as u32) as usize];
        let (goal, lair) = (pick(&mut self.rng), pick(&mut self.rng));
        let radius = self.config.emergency_radius;
        if chebyshev(goal, lair) <= radius {
            return None;
        }
        let moved = Map {
            goal,
            lair,
            ..map.clone()
        };
        let (to_goal, spawns) = spawn_cells(&moved, goal, radius);
        (to_goal[moved.index(lair)] != UNREACHED && !spawns.is_empty()).then_some(moved)
    }

    /// Places a new object: uniformly among the free cells connected to the
    /// goal that are farther than the emergency radius from it and farther
    /// than 1 from the robot (or, if the robot leaves no such cell, among all
    /// those farther than the emergency radius).
    fn new_object(&mut self) {
        let robot = self.robot;
        let away: Vec<Position> = self
            .spawns
            .iter()
            .copied()
            .filter(|&p| chebyshev(p, robot) > 1)
            .collect();
        let pool = if away.is_empty() { &self.spawns } else { &away };
        self.object = pool[self.rng.below(pool.len() as u32) as usize];
        self.lost = false;
        self.cycle = 0;
    }

    /// The map.
    pub fn map(&self) -> &Map {
        &self.map
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The robot's cell.
    pub fn robot(&self) -> Position {
        self.robot
    }

    /// The moving object's cell.
    pub fn object(&self) -> Position {
        self.object
    }

    /// The goal.
    pub fn goal(&self) -> Position {
        self.map.goal
    }

    /// The lair.
    pub fn lair(&self) -> Position {
        self.map.lair
    }

    /// Whether the object is lost (it came within the lost radius of the
    /// goal this episode).
    pub fn lost(&self) -> bool {
        self.lost
    }

    /// Whether the object was lost when the last episode ended (`false`
    /// before any ended): after [`Event::Caught`], whether the catch was of
    /// a lost object, which [`Counters::catches`] counts too.
    pub fn ended_lost(&self) -> bool {
        self.ended_lost
    }

    /// Whether the emergency is heard: the object within the emergency
    /// radius of the goal and not lost.
    pub fn emergency(&self) -> bool {
        !self.lost && chebyshev(self.object, self.map.goal) <= self.config.emergency_radius
    }

    /// Cycles run in the current episode.
    pub fn episode_cycle(&self) -> u32 {
        self.cycle
    }

    /// Counters since the world was built.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// What the robot's detectors report.
    pub fn percept(&self) -> Percept {
        let (ox, oy) = offset(self.robot, self.object);
        let (lx, ly) = offset(self.robot, self.map.lair);
        let obstacles = Direction::ALL
            .into_iter()
            .filter(|&d| self.map.neighbour(self.robot, d).is_none())
            .fold(0u8, |ring, d| ring | d.bit());
        Percept {
            object: Direction::toward(ox, oy),
            lair: Direction::toward(lx, ly),
            obstacles,
            emergency: self.emergency(),
            lost: self.lost,
        }
    }

    /// The correct move computed from the world itself (positions, radii,
    /// obstacles), not through [`World::percept`]: toward the lair at speed 1
    /// when the object is lost, else toward the object, at speed 2 when it
    /// is within the emergency radius of the goal; a blocked direction is
    /// replaced by the free directions at the least angle from it.
    pub fn correct_move_from_state(&self) -> CorrectMove {
        let object_near_goal =
            chebyshev(self.object, self.map.goal) <= self.config.emergency_radius;
        let (target, speed) = if self.lost {
            (self.map.lair, 1)
        } else if object_near_goal {
            (self.object, 2)
        } else {
            (self.object, 1)
        };
        let (dx, dy) = offset(self.robot, target);
        let wanted = Direction::toward(dx, dy);
        let free = |d: Direction| {
            let (sx, sy) = d.step();
            !self
                .map
                .blocked(self.robot.x as i32 + sx, self.robot.y as i32 + sy)
        };
        let angle = |d: Direction| d.steps_from(wanted);
        let free_directions = || Direction::ALL.into_iter().filter(|&d| free(d));
        let directions = match free_directions().map(angle).min() {
            Some(best) => free_directions()
                .filter(|&d| angle(d) == best)
                .fold(0, |set, d| set | d.bit()),
            None => wanted.bit(),
        };
        CorrectMove { directions, speed }
    }

    /// Runs one cycle with the robot's move `mv` (speed 2 or more is two
    /// steps, anything else one).
    ///
    /// The robot steps one cell at a time and stops before an obstacle or
    /// the edge; it catches the object as soon as it is within distance 1
    /// of it. Otherwise, on every `object_period`-th cycle of the episode,
    /// the object steps toward the goal and may be caught likewise; it
    /// becomes lost within `lost_radius` of the goal. The cycle ends the
    /// episode with [`Event::Caught`], [`Event::Escaped`] (the robot on the
    /// lair, the object lost) or [`Event::Timeout`] (`episode_limit` cycles),
    /// in that priority; a new object then appears uniformly at random among
    /// the free cells connected to the goal that are farther than
    /// `emergency_radius` from it and farther than 1 from the robot (the
    /// last condition is dropped if no cell meets it).
    pub fn apply(&mut self, mv: Move) -> Event {
        self.cycle += 1;
        self.counters.cycles += 1;
        let steps = if mv.speed >= 2 { 2 } else { 1 };
        let mut caught = false;
        for _ in 0..steps {
            match self.map.neighbour(self.robot, mv.direction) {
                Some(next) => self.robot = next,
                None => break,
            }
            if chebyshev(self.robot, self.object) <= 1 {
                caught = true;
                break;
            }
        }
        if !caught && self.cycle.is_multiple_of(self.config.object_period) {
            self.step_object();
            caught = chebyshev(self.robot, self.object) <= 1;
        }
        if chebyshev(self.object, self.map.goal) <= self.config.lost_radius {
            self.lost = true;
        }

        let event = if caught {
            Event::Caught
        } else if self.lost && self.robot == self.map.lair {
            Event::Escaped
        } else if self.cycle >= self.config.episode_limit {
            Event::Timeout
        } else {
            return Event::Continue;
        };
        let c = &mut self.counters;
        c.episodes += 1;
        match event {
            Event::Caught => c.catches += 1,
            Event::Escaped => c.escapes += 1,
            _ => c.timeouts += 1,
        }
        if self.lost && event != Event::Caught {
            c.losses += 1;
        }
        self.ended_lost = self.lost;
        self.vary();
        self.new_object();
        event
    }

    /// One object step along a shortest path to the goal: the lowest
    /// direction whose neighbour is one step closer; none on the goal.
    fn step_object(&mut self) {
        let here = self.to_goal[self.map.index(self.object)];
        if here == 0 || here == UNREACHED {
            return;
        }
        if let Some(next) = Direction::ALL
            .into_iter()
            .filter_map(|d| self.map.neighbour(self.object, d))
            .find(|&n| self.to_goal[self.map.index(n)] == here - 1)
        {
            self.object = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::grid::GridError;
    use crate::env::teacher;
    use std::collections::HashMap;

    fn at(x: usize, y: usize) -> Position {
        Position { x, y }
    }

    fn config(emergency_radius: u32, lost_radius: u32, object_period: u32) -> WorldConfig {
        WorldConfig {
            emergency_radius,
            lost_radius,
            object_period,
            episode_limit: 150,
        }
    }

    /// A world with the object placed by hand at the start of an episode.
    fn world(text: &str, config: WorldConfig, object: Position) -> World {
        let mut world = World::new(Map::parse(text).unwrap(), config, 1).unwrap();
        world.object = object;
        world.lost = false;
        world.cycle = 0;
        world
    }

    fn go(direction: u8, speed: u8) -> Move {
        Move {
            direction: Direction::new(direction).unwrap(),
            speed,
        }
    }

    fn error(text: &str) -> (MapError, String) {
        let e = Map::parse(text).unwrap_err();
        let shown = e.to_string();
        (e, shown)
    }

    #[test]
    fn parses_the_paper_map() {
        let map = Map::paper();
        assert_eq!((map.width(), map.height()), (24, 16));
        assert_eq!(map.goal(), at(1, 7));
        assert_eq!(map.lair(), at(22, 8));
        assert_eq!(map.start(), at(11, 9));
        let obstacles = (0..16)
            .flat_map(|y| (0..24).map(move |x| (x, y)))
            .filter(|&(x, y)| map.is_obstacle(x, y))
            .count();
        assert_eq!(obstacles, 33);
        // Every free cell is reachable from the goal.
        let distance = map.distances_from(map.goal());
        for y in 0..16 {
            for x in 0..24 {
                assert_eq!(
                    map.is_obstacle(x, y),
                    distance[map.index(at(x, y))] == UNREACHED,
                    "({x}, {y})"
                );
            }
        }
        assert!(map.is_obstacle(24, 0) && map.is_obstacle(0, 16));
    }

    #[test]
    fn maps_are_bounded_and_errors_escape_control_characters() {
        let wide = format!("G{}L\n", ".".repeat(MAX_MAP_SIDE));
        assert_eq!(error(&wide).0, GridError::TooLarge { line: 1 }.into());
        let tall = format!("G.L\n{}", "...\n".repeat(MAX_MAP_SIDE));
        assert_eq!(
            error(&tall).0,
            GridError::TooLarge {
                line: MAX_MAP_SIDE + 1
            }
            .into()
        );
        let square = format!("G{}\n", ".".repeat(MAX_MAP_SIDE - 1)).repeat(MAX_MAP_SIDE - 1)
            + &format!("L{}\n", ".".repeat(MAX_MAP_SIDE - 1));
        assert!(Map::parse(&square).is_err_and(|e| matches!(e, MapError::Duplicate { .. })));
        let (_, shown) = error("G.\u{1b}[2J.L\n");
        assert!(shown.contains("'\\u{1b}'"), "{shown}");
    }

    #[test]
    fn start_defaults_to_the_lair_and_blank_edges_are_ignored() {
        let map = Map::parse("\n\nG..L\n....\n\n").unwrap();
        assert_eq!(map.start(), map.lair());
        assert_eq!((map.width(), map.height()), (4, 2));
        // Lines still count the leading blank lines.
        let (_, shown) = error("\nG.x.L\n");
        assert_eq!(
            shown,
            "line 2, column 3: unknown symbol 'x' (expected # . G L R)"
        );
    }

    #[test]
    fn map_errors_name_line_and_column() {
        let (e, shown) = error("G....\n.....\n...x.L\n");
        assert_eq!(
            e,
            GridError::UnknownSymbol {
                line: 3,
                column: 4,
                symbol: 'x',
                expected: "# . G L R".into()
            }
            .into()
        );
        assert_eq!(
            shown,
            "line 3, column 4: unknown symbol 'x' (expected # . G L R)"
        );

        let (e, shown) = error("G...\n..\n...L\n");
        assert_eq!(
            e,
            GridError::RaggedRow {
                line: 2,
                column: 3,
                expected: 4,
                found: 2,
                first_line: 1
            }
            .into()
        );
        assert_eq!(
            shown,
            "line 2, column 3: row is 2 cells wide, expected 4 (the width of line 1)"
        );
        let (_, shown) = error("G...\n\n...L\n");
        assert_eq!(
            shown,
            "line 2, column 1: row is 0 cells wide, expected 4 (the width of line 1)"
        );

        assert_eq!(error("").0, GridError::NoRows.into());
        assert_eq!(error(" \n\n").1, "the map has no rows");
        assert_eq!(error("....\n...L\n").1, "the map has no goal 'G'");
        assert_eq!(error("G...\n....\n").1, "the map has no lair 'L'");

        let (e, shown) = error("G...\n..G.\n...L\n");
        assert!(matches!(e, MapError::Duplicate { symbol: 'G', .. }));
        assert_eq!(
            shown,
            "line 2, column 3: a second goal 'G' (the first is at line 1, column 1)"
        );
        let (_, shown) = error("G.L.\n....\n...L\n");
        assert_eq!(
            shown,
            "line 3, column 4: a second lair 'L' (the first is at line 1, column 3)"
        );
        let (_, shown) = error("G.R.\n.R..\n...L\n");
        assert_eq!(
            shown,
            "line 2, column 2: a second robot start 'R' (the first is at line 1, column 3)"
        );

        let (e, shown) = error("G.#..\n..#..\n###.L\n");
        assert!(matches!(e, MapError::Unreachable { symbol: 'L', .. }));
        assert_eq!(
            shown,
            "line 3, column 5: the lair 'L' cannot be reached from the goal 'G' at line 1, \
             column 1 (8-neighbour moves through non-obstacle cells)"
        );
        // Diagonal gaps connect.
        assert!(Map::parse("G.#..\n..#..\n##..L\n").is_ok());
        let (_, shown) = error("G...L\n#####\n..R..\n");
        assert_eq!(
            shown,
            "line 3, column 3: the robot start 'R' cannot be reached from the lair 'L' at line \
             1, column 5 (8-neighbour moves through non-obstacle cells)"
        );
    }

    #[test]
    fn config_from_toml() {
        assert_eq!(WorldConfig::from_toml("").unwrap(), WorldConfig::default());
        let c = WorldConfig::from_toml("episode_limit = 40\nlost_radius = 3").unwrap();
        assert_eq!(
            (c.episode_limit, c.lost_radius, c.emergency_radius),
            (40, 3, 6)
        );

        let unknown = WorldConfig::from_toml("lost_radius = 1\n\nobjet_period = 3\n").unwrap_err();
        assert!(matches!(unknown, ConfigError::Parse(_)));
        let shown = unknown.to_string();
        assert!(shown.contains("line 3, column 1"), "{shown}");
        assert!(shown.contains("objet_period"), "{shown}");
        let typed = WorldConfig::from_toml("object_period = \"two\"\n").unwrap_err();
        assert!(typed.to_string().contains("line 1, column 17"), "{typed}");
        let negative = WorldConfig::from_toml("object_period = -1\n").unwrap_err();
        assert!(matches!(negative, ConfigError::Parse(_)), "{negative}");

        assert_eq!(
            WorldConfig::from_toml("lost_radius = 6").unwrap_err(),
            ConfigError::LostRadius {
                lost_radius: 6,
                emergency_radius: 6
            }
        );
        assert_eq!(
            WorldConfig::from_toml("lost_radius = 6")
                .unwrap_err()
                .to_string(),
            "lost_radius (6) must be smaller than emergency_radius (6)"
        );
        assert_eq!(
            WorldConfig::from_toml("object_period = 0").unwrap_err(),
            ConfigError::ObjectPeriod
        );
        assert_eq!(
            WorldConfig::from_toml("episode_limit = 0").unwrap_err(),
            ConfigError::EpisodeLimit(0)
        );
        // Bounded: a huge limit would keep the path picture running forever.
        assert_eq!(
            WorldConfig::from_toml("episode_limit = 4294967295").unwrap_err(),
            ConfigError::EpisodeLimit(u32::MAX)
        );
        assert!(WorldConfig::from_toml("object_period = 100000").is_err());
        assert!(WorldConfig::from_toml("emergency_radius = 100000").is_err());
        let bad = WorldConfig {
            object_period: 0,
            ..WorldConfig::default()
        };
        assert_eq!(
            World::new(Map::paper(), bad, 0).unwrap_err(),
            WorldError::Config(ConfigError::ObjectPeriod)
        );
    }

    #[test]
    fn a_world_needs_a_cell_for_the_object() {
        let map = Map::parse("G...L\n").unwrap();
        assert_eq!(
            World::new(map.clone(), config(4, 1, 1), 0).unwrap_err(),
            WorldError::NoSpawnCell {
                emergency_radius: 4
            }
        );
        assert!(World::new(map, config(3, 1, 1), 0).is_ok());
    }

    #[test]
    fn the_object_walks_the_shortest_path_around_an_obstacle() {
        // The wall forces a detour through the gap at the bottom.
        let text = "\
G.#......
..#......
..#......
.........
R.......L
";
        let mut w = world(text, config(1, 0, 1), at(6, 0));
        w.robot = at(8, 4);
        let mut path = vec![w.object()];
        for _ in 0..8 {
            assert_eq!(w.apply(go(0, 1)), Event::Continue);
            path.push(w.object());
            w.robot = at(8, 4);
        }
        // BFS distance from (6, 0) to the goal is 7 (Chebyshev 6), through
        // the gap at (2, 3). Ties go to the lowest direction: SW (5) before
        // W (6) at (6, 0), (5, 1) and (4, 2); N (0) before NW (7) at (1, 2).
        // The object then stays on the goal.
        assert_eq!(
            path,
            vec![
                at(6, 0),
                at(5, 1),
                at(4, 2),
                at(3, 3),
                at(2, 3),
                at(1, 2),
                at(1, 1),
                at(0, 0),
                at(0, 0)
            ]
        );
        assert_eq!(w.to_goal[w.map.index(at(6, 0))], 7);
        assert!(w.lost());
    }

    #[test]
    fn a_path_move_goes_around_a_wall_and_uses_both_steps() {
        // The object is east, behind a wall open at the bottom.
        let text = "\
G...#....
....#....
....#....
.........
R.......L
";
        let map = Map::parse(text).unwrap();
        let (from, to) = (at(2, 1), at(6, 1));
        // The bearing (east) runs into the wall; the path goes down through the gap.
        assert_eq!(
            map.path_move(from, to, 1, Direction::E),
            Some(Direction::SE)
        );
        assert_eq!(
            map.path_move(from, to, 2, Direction::E),
            Some(Direction::SE)
        );
        // In the open, ties go to the heading: two steps east, not north-east.
        assert_eq!(
            map.path_move(at(5, 3), at(8, 3), 2, Direction::E),
            Some(Direction::E)
        );
        assert_eq!(
            map.path_move(at(5, 3), at(8, 1), 2, Direction::NE),
            Some(Direction::NE)
        );
        // A walled-off cell cannot be reached.
        let pocket = Map::parse("G.#.\n..##\n...L\n").unwrap();
        assert_eq!(pocket.path_move(at(0, 1), at(3, 0), 1, Direction::E), None);
    }

    #[test]
    fn the_object_steps_once_every_period() {
        // A corridor: the object's path is the top row.
        let text = "G..........\n##########L\n";
        let mut w = world(text, config(2, 1, 3), at(7, 0));
        for cycle in 1..=7 {
            // South is off the grid: the robot stays on the lair.
            assert_eq!(w.apply(go(4, 1)), Event::Continue);
            assert_eq!(w.robot(), at(10, 1));
            assert_eq!(w.episode_cycle(), cycle);
            let expected = 7 - (cycle as usize) / 3;
            assert_eq!(w.object(), at(expected, 0), "cycle {cycle}");
        }
    }

    #[test]
    fn catching_ends_the_episode() {
        let text = "G..........\n...........\n..R.......L\n";
        let mut w = world(text, config(2, 1, 2), at(6, 0));
        assert_eq!(w.percept().object, Direction::toward(4, -2));
        // Cycle 1: robot to (3, 2); the object waits (period 2).
        assert_eq!(w.apply(go(2, 1)), Event::Continue);
        assert_eq!(w.object(), at(6, 0));
        // Cycle 2: robot NE to (4, 1): distance 2; then the object steps SW
        // (before W) to (5, 1), distance 1: caught by the object's move.
        assert_eq!(w.apply(go(1, 1)), Event::Caught);
        assert_eq!(w.counters().catches, 1);
        assert_eq!(w.counters().episodes, 1);
        assert_eq!(w.robot(), at(4, 1));
        // The new object is far from the goal and from the robot.
        assert!(chebyshev(w.object(), w.goal()) > 2);
        assert!(chebyshev(w.object(), w.robot()) > 1);
        assert_eq!(w.episode_cycle(), 0);
        assert!(!w.lost());

        // A catch by the robot's own move: the second step of a speed-2 move
        // is not taken once the object is within reach.
        let mut w = world(text, config(2, 1, 2), at(8, 1));
        w.robot = at(6, 2);
        assert_eq!(w.apply(go(2, 2)), Event::Caught);
        assert_eq!(w.robot(), at(7, 2));
    }

    #[test]
    fn a_catch_of_a_lost_object_is_a_catch_that_ended_lost() {
        let text = "G.........\n..........\n.........L\n";
        let mut w = world(text, config(3, 1, 1), at(2, 0));
        w.robot = at(5, 2);
        // The object steps SW to (1, 1), within the lost radius: lost.
        assert_eq!(w.apply(go(6, 1)), Event::Continue);
        assert!(w.lost() && !w.ended_lost());
        assert_eq!(w.apply(go(6, 1)), Event::Continue);
        assert_eq!((w.object(), w.robot()), (at(0, 0), at(3, 2)));
        assert_eq!(w.apply(go(7, 1)), Event::Continue);
        assert_eq!(w.apply(go(7, 1)), Event::Caught);
        // The world counts it a catch and not a loss; it ended lost.
        let c = w.counters();
        assert_eq!((c.catches, c.losses), (1, 0));
        assert!(w.ended_lost() && !w.lost());
    }

    #[test]
    fn escaping_ends_the_episode() {
        // The object walks the top row: (3, 0), (2, 0), then (1, 0): lost.
        let text = "G.........\n#######...\n.......R.L\n";
        let mut w = world(text, config(3, 1, 1), at(4, 0));
        assert!(!w.emergency() && !w.percept().emergency);
        assert_eq!(w.apply(go(6, 1)), Event::Continue);
        assert!(w.emergency() && w.percept().emergency && !w.lost());
        assert_eq!(w.apply(go(2, 1)), Event::Continue);
        assert!(w.emergency() && !w.lost());
        assert_eq!(w.apply(go(2, 1)), Event::Continue);
        assert_eq!(w.object(), at(1, 0));
        assert!(w.lost() && !w.emergency());
        let p = w.percept();
        assert!(p.lost && !p.emergency);
        assert_eq!(p.lair, Direction::E);
        assert_eq!(w.robot(), at(8, 2));
        assert_eq!(w.apply(go(2, 1)), Event::Escaped);
        let c = w.counters();
        assert_eq!((c.episodes, c.escapes, c.losses, c.catches), (1, 1, 1, 0));
        assert_eq!(w.robot(), w.lair());
        assert!(w.ended_lost());
    }

    #[test]
    fn timeouts_end_the_episode() {
        // The robot waits at the bottom left, walled off from the object.
        let text = "G.........\n#######...\nR........L\n";
        let limit = WorldConfig {
            episode_limit: 5,
            ..config(3, 1, 1)
        };
        let mut w = world(text, limit, at(9, 0));
        for _ in 0..4 {
            assert_eq!(w.apply(go(4, 1)), Event::Continue);
        }
        assert!(!w.lost());
        assert_eq!(w.apply(go(4, 1)), Event::Timeout);
        let c = w.counters();
        assert_eq!((c.timeouts, c.losses, c.cycles), (1, 0, 5));

        // A timeout after the object was lost counts as a loss.
        let mut w = world(text, limit, at(5, 0));
        for _ in 0..4 {
            assert_eq!(w.apply(go(4, 1)), Event::Continue);
        }
        assert!(w.lost());
        assert_eq!(w.apply(go(4, 1)), Event::Timeout);
        let c = w.counters();
        assert_eq!((c.episodes, c.timeouts, c.losses, c.escapes), (1, 1, 1, 0));
    }

    #[test]
    fn a_two_step_move_stops_at_a_wall() {
        let text = "G.........\n....#.....\n..........\n.........L\n";
        let mut w = world(text, config(2, 1, 99), at(9, 0));
        w.robot = at(2, 1);
        assert_eq!(w.percept().obstacles, 0);
        assert_eq!(w.apply(go(2, 2)), Event::Continue);
        assert_eq!(w.robot(), at(3, 1));
        assert_eq!(w.percept().obstacles, 1 << 2);
        // Straight into it: no move at all.
        assert_eq!(w.apply(go(2, 2)), Event::Continue);
        assert_eq!(w.robot(), at(3, 1));
        // And the edge of the grid.
        w.robot = at(1, 3);
        assert_eq!(w.apply(go(6, 2)), Event::Continue);
        assert_eq!(w.robot(), at(0, 3));
        assert_eq!(w.percept().obstacles, 0b1111_1000);
    }

    #[test]
    fn new_objects_appear_only_where_allowed() {
        let mut w = World::new(Map::paper(), WorldConfig::default(), 3).unwrap();
        let mut seen = std::collections::HashSet::new();
        for _ in 0..2000 {
            let o = w.object();
            assert!(chebyshev(o, w.goal()) > 6);
            assert!(!w.map().is_obstacle(o.x, o.y));
            seen.insert(o);
            w.new_object();
            assert!(chebyshev(w.object(), w.robot()) > 1);
        }
        assert!(seen.len() > 200, "{}", seen.len());
    }

    #[test]
    fn generated_maps_hold_inner_corners() {
        // A free cell in an inner corner: two orthogonal neighbours and the
        // diagonal between them blocked, all inside the map. Before rooms,
        // the generator gave 5.9 such cells a map on this draw; now 12.8.
        let mut rng = Xoshiro128::from_u64(7);
        let maps = 400;
        let mut corners = 0;
        for _ in 0..maps {
            let map = Map::random(&mut rng, 6);
            let (width, height) = (map.width() as i32, map.height() as i32);
            let inside = |x: i32, y: i32| (0..width).contains(&x) && (0..height).contains(&y);
            let wall = |x: i32, y: i32| inside(x, y) && map.is_obstacle(x as usize, y as usize);
            for (x, y) in (0..height).flat_map(|y| (0..width).map(move |x| (x, y))) {
                let corner = [(0, -1, 1, 0), (1, 0, 0, 1), (0, 1, -1, 0), (-1, 0, 0, -1)]
                    .iter()
                    .any(|&(ax, ay, bx, by)| {
                        wall(x + ax, y + ay)
                            && wall(x + bx, y + by)
                            && wall(x + ax + bx, y + ay + by)
                    });
                corners += usize::from(!wall(x, y) && corner);
            }
        }
        assert!(
            corners > 10 * maps,
            "{corners} inner corners on {maps} maps"
        );
    }

    /// A random map: random size and obstacle density, `G`, `L` and `R` on
    /// random free cells; `None` when it does not parse (disconnected).
    fn random_map(rng: &mut Xoshiro128) -> Option<Map> {
        let width = 3 + rng.below(18) as usize;
        let height = 3 + rng.below(14) as usize;
        let density = rng.below(40);
        let mut cells: Vec<char> = (0..width * height)
            .map(|_| if rng.below(100) < density { '#' } else { '.' })
            .collect();
        for symbol in ['G', 'L', 'R'] {
            let free: Vec<usize> = (0..cells.len()).filter(|&i| cells[i] == '.').collect();
            if free.is_empty() {
                return None;
            }
            cells[free[rng.below(free.len() as u32) as usize]] = symbol;
        }
        let text: String = cells
            .chunks(width)
            .map(|row| row.iter().collect::<String>() + "\n")
            .collect();
        Map::parse(&text).ok()
    }

    #[test]
    fn the_percept_fixes_the_correct_move() {
        let mut rng = Xoshiro128::from_u64(2024);
        let mut seen: HashMap<Percept, CorrectMove> = HashMap::new();
        let (mut worlds, mut cycles) = (0, 0u64);
        let mut totals = Counters::default();
        for seed in 0..400u64 {
            let map = if seed.is_multiple_of(4) {
                Map::paper()
            } else {
                match random_map(&mut rng) {
                    Some(map) => map,
                    None => continue,
                }
            };
            let emergency_radius = 1 + rng.below(7);
            let config = WorldConfig {
                emergency_radius,
                lost_radius: rng.below(emergency_radius),
                object_period: 1 + rng.below(3),
                episode_limit: 20 + rng.below(150),
            };
            let Ok(mut w) = World::new(map, config, seed) else {
                continue;
            };
            worlds += 1;
            for _ in 0..2000 {
                let percept = w.percept();
                let correct = w.correct_move_from_state();
                assert_eq!(correct, teacher::correct_move(&percept), "{percept:?}");
                if let Some(previous) = seen.insert(percept, correct) {
                    assert_eq!(previous, correct, "{percept:?}");
                }
                // Random moves, with a bias to the correct one so that
                // escapes and catches happen too.
                let mv = if rng.below(2) == 0 {
                    let d = Direction::lowest_in(correct.directions).unwrap();
                    go(d.index(), correct.speed)
                } else {
                    go(rng.below(8) as u8, 1 + rng.below(2) as u8)
                };
                w.apply(mv);
                cycles += 1;
            }
            let c = w.counters();
            totals.catches += c.catches;
            totals.escapes += c.escapes;
            totals.timeouts += c.timeouts;
            totals.losses += c.losses;
        }
        let lost = seen.keys().filter(|p| p.lost).count();
        let emergency = seen.keys().filter(|p| p.emergency).count();
        let blocked = seen.keys().filter(|p| p.obstacles != 0).count();
        let ties = seen
            .values()
            .filter(|c| c.directions.count_ones() == 2)
            .count();
        eprintln!(
            "Markov test: {worlds} worlds, {cycles} cycles, {} distinct percepts \
             ({lost} lost, {emergency} emergency, {blocked} with obstacles, {ties} ties); \
             {} catches, {} escapes, {} timeouts, {} losses",
            seen.len(),
            totals.catches,
            totals.escapes,
            totals.timeouts,
            totals.losses
        );
        assert!(worlds > 200);
        assert!(seen.len() > 5000, "{}", seen.len());
        assert!(lost > 500 && emergency > 500 && ties > 100);
        assert!(totals.catches > 0 && totals.escapes > 0 && totals.timeouts > 0);
    }
}
