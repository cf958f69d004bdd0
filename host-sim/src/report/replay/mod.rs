//! An evaluation episode to watch: [`record`] runs a frozen controller for
//! some cycles and keeps, for each, what the robot sensed, what each system
//! posted, the move and the teacher's verdict, in words; [`html::page`]
//! turns that into one self-contained HTML page that animates it
//! (`host-sim replay`).

pub mod html;

use crate::env::teacher::{self, CorrectMove};
use crate::env::world::{Cells, Event, Map, WorldConfig};
use crate::report::rules_text::{rule_words, SystemRules};
use crate::train::robot::{evaluate_cycles, EvalCycle, TrainError};
use lcs_nostd::robot::{wiring, Controller, Direction, Move, Node, NodeMap, Percept, Wiring};
use lcs_nostd::Strength;
use serde::Serialize;

/// The most cycles a replay may hold: a page of about 1.4 MB on the paper
/// map, and eight minutes of watching at four frames a second.
pub const MAX_STEPS: u64 = 2_000;

/// Why a replay cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A length outside 1 to [`MAX_STEPS`].
    #[error("a replay of {0} cycles: it must hold 1 to {MAX_STEPS}")]
    Steps(u64),
    /// The evaluation failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// The frames could not be encoded as JSON.
    #[error("cannot encode the replay's frames: {0}")]
    Encode(#[from] serde_json::Error),
}

/// Where the replay comes from, for its title.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct About {
    /// The rules file.
    pub rules: String,
    /// The controller: `modular`, `holistic` or `monolithic`.
    pub mode: String,
    /// The strength type.
    pub numeric: String,
    /// The map: its file, or the built-in paper map.
    pub map: String,
    /// Seed of the evaluation world; written as text, since a script's
    /// numbers hold only 53 bits.
    #[serde(serialize_with = "as_text")]
    pub seed: u64,
}

fn as_text<S: serde::Serializer>(number: &u64, to: S) -> Result<S::Ok, S::Error> {
    to.collect_str(number)
}

/// The world's fixed parts: the grid, the goal, the lair and the radii.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Ground {
    /// The grid, its obstacles, the goal and the lair (flat in the page's data).
    #[serde(flatten)]
    pub cells: Cells,
    /// The emergency is heard while the object is this close to the goal (Chebyshev).
    pub emergency_radius: u32,
    /// The object is lost once it comes this close to the goal.
    pub lost_radius: u32,
}

/// A system as the page introduces it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct System {
    /// Its name (`CHASE` ...).
    pub name: &'static str,
    /// Its level in the hierarchy (docs/architecture.md).
    pub level: u8,
    /// What it posts, in words.
    pub role: &'static str,
}

/// What `node` posts, in the replay's words (the page lists the systems in
/// the order a cycle runs them: `AVOID`, a level-1 behaviour, runs after
/// `SELECT` because it turns `SELECT`'s move).
fn role(node: Node) -> &'static str {
    match node {
        Node::Chase => "a move toward the object",
        Node::Escape => "a move toward the lair",
        Node::Select => "the intended move: CHASE's or ESCAPE's",
        Node::Avoid => "the way around an obstacle ahead of the intended move",
        Node::Final => "the move: SELECT's, or AVOID's way around",
    }
}

/// What one system posted on one cycle.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Post {
    /// The move in words (`east, 1 step`); `None`: the controller has no such system.
    pub says: Option<String>,
    /// Its 4-bit move message, as in `train --trace`.
    pub bits: Option<String>,
    /// Right by its own teacher signal; `None` when it has none.
    pub right: Option<bool>,
    /// Index of the winning rule in its rule base, from 0 (`host-sim
    /// show`'s `index` column); `None`: no rule matched, it posted at
    /// random, or the node runs XCS (no single winner).
    pub rule: Option<u16>,
    /// The winning rule as `host-sim show` prints it: the rule and what it
    /// means (`None` as for `rule`, or when the rules were not given).
    pub rule_text: Option<String>,
    /// For the coordinators: the proposals on its list its message equals.
    pub same_as: Vec<&'static str>,
}

/// One cycle: the world as the robot sensed it, and what it did.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Frame {
    /// Episode, from 1.
    pub episode: u64,
    /// Cycle within the episode, from 1.
    pub cycle: u64,
    /// The robot's cell before its move.
    pub robot: (usize, usize),
    /// The object's cell before the robot's move.
    pub object: (usize, usize),
    /// What the detectors reported, in words.
    pub senses: String,
    /// The emergency was heard.
    pub emergency: bool,
    /// The object was lost.
    pub lost: bool,
    /// Each system's post, in [`Replay::systems`] order.
    pub posts: Vec<Post>,
    /// The controller's move in words.
    pub action: String,
    /// The move as an offset in cells (before walls stop it).
    pub reach: (i32, i32),
    /// The teacher judged the controller's move correct.
    pub correct: bool,
    /// The correct moves, in words.
    pub teacher: String,
    /// How the cycle ended the episode, if it did.
    pub ended: Option<&'static str>,
}

/// A recorded replay: everything the page shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replay {
    /// Where it comes from.
    pub about: About,
    /// The world's fixed parts.
    pub ground: Ground,
    /// The systems, in the order of every frame's posts.
    pub systems: Vec<System>,
    /// One frame per cycle.
    pub frames: Vec<Frame>,
    /// Frames whose move was correct.
    pub correct: u64,
    /// Objects caught.
    pub catches: u64,
    /// Episodes in which the object was lost.
    pub losses: u64,
}

/// The name of `direction`.
pub fn direction_name(direction: Direction) -> &'static str {
    const NAMES: [&str; 8] = [
        "north",
        "north-east",
        "east",
        "south-east",
        "south",
        "south-west",
        "west",
        "north-west",
    ];
    NAMES[direction.index() as usize]
}

/// "1 step" or "2 steps", as the effectors read a speed.
fn steps_words(speed: u8) -> &'static str {
    if speed >= 2 {
        "2 steps"
    } else {
        "1 step"
    }
}

/// `mv` in words: `east, 2 steps`.
pub fn move_words(mv: Move) -> String {
    format!(
        "{}, {}",
        direction_name(mv.direction),
        steps_words(mv.speed)
    )
}

/// The directions of the set `bits` ([`Direction::bit`]), joined by `joint`.
fn directions_words(bits: u8, joint: &str) -> String {
    Direction::ALL
        .into_iter()
        .filter(|d| bits & d.bit() != 0)
        .map(direction_name)
        .collect::<Vec<_>>()
        .join(joint)
}

/// The correct moves in words: `north-east or south-east, 2 steps`.
pub fn correct_words(correct: CorrectMove) -> String {
    format!(
        "{}, {}",
        directions_words(correct.directions, " or "),
        steps_words(correct.speed)
    )
}

/// What the detectors reported, in words.
pub fn senses_words(percept: &Percept) -> String {
    let mut words = format!(
        "object to the {}, lair to the {}; ",
        direction_name(percept.object),
        direction_name(percept.lair)
    );
    if percept.obstacles == 0 {
        words.push_str("nothing blocks");
    } else {
        words.push_str("blocked: ");
        words.push_str(&directions_words(percept.obstacles, ", "));
    }
    if percept.lost {
        words.push_str("; the object is lost");
    } else if percept.emergency {
        words.push_str("; emergency heard");
    }
    words
}

/// How `event` ended an episode, in words; `None` when it goes on.
fn ending(event: Event) -> Option<&'static str> {
    match event {
        Event::Continue => None,
        Event::Caught => Some("caught the object"),
        Event::Escaped => Some("escaped to the lair"),
        Event::Timeout => Some("out of time"),
    }
}

/// The proposals a coordinator's message equals: `SELECT` forwards
/// `CHASE`'s or `ESCAPE`'s, `FINAL` `SELECT`'s or `AVOID`'s.
fn same_as(node: Node, posted: &NodeMap<Option<Move>>) -> Vec<&'static str> {
    let Some(own) = posted[node].map(Move::normalized) else {
        return Vec::new();
    };
    // The coordinators' suppliers, the same under both wirings (AVOID,
    // which reads SELECT's move under the raw one, forwards nothing).
    wiring::suppliers_of(node, Wiring::Engineered)
        .iter()
        .filter(|&&input| posted[input].map(Move::normalized) == Some(own))
        .map(|&input| input.name())
        .collect()
}

/// The frame of `cycle`, with the robot and the object where they were
/// before it.
fn frame(
    episode: u64,
    cycle_in_episode: u64,
    before: ((usize, usize), (usize, usize)),
    cycle: &EvalCycle,
    rules: &NodeMap<Vec<String>>,
) -> Frame {
    let trace = cycle.trace;
    let posts = wiring::CYCLE_ORDER
        .iter()
        .map(|&node| {
            let posted = trace.posted(node);
            let rule = trace.winners[node];
            Post {
                says: posted.map(move_words),
                bits: posted.map(|m| m.to_message().to_string()),
                right: cycle.judgement.own[node],
                rule,
                rule_text: rule.and_then(|index| rules[node].get(usize::from(index)).cloned()),
                same_as: same_as(node, &trace.posted),
            }
        })
        .collect();
    let action = trace.action.normalized();
    let (dx, dy) = action.direction.step();
    let speed = i32::from(action.speed);
    Frame {
        episode,
        cycle: cycle_in_episode,
        robot: before.0,
        object: before.1,
        senses: senses_words(cycle.percept),
        emergency: cycle.percept.emergency,
        lost: cycle.percept.lost,
        posts,
        action: move_words(action),
        reach: (dx * speed, dy * speed),
        correct: cycle.judgement.whole,
        teacher: correct_words(teacher::correct_move(cycle.percept)),
        ended: ending(cycle.event),
    }
}

/// Runs `controller` frozen for `steps` cycles (1 to [`MAX_STEPS`]) on
/// `map` in a world seeded `seed`, as `eval` does, and records a frame per
/// cycle; episodes follow one another as the world starts them. `rules`
/// are the controller's rule bases, as `show` reads them, for the winning
/// rules' texts (none: no texts).
pub fn record<S: Strength, C: Controller<S>>(
    controller: &mut C,
    map: &Map,
    world: &WorldConfig,
    (seed, steps): (u64, u64),
    about: About,
    rules: &[SystemRules],
) -> Result<Replay, ReplayError> {
    if !(1..=MAX_STEPS).contains(&steps) {
        return Err(ReplayError::Steps(steps));
    }
    // Each node's rules in words, by place, once. The monolithic
    // controller's one system posts FINAL's message.
    let words = NodeMap::from_fn(|node| {
        let system = rules.iter().find(|s| s.name == node.name());
        match (system, rules) {
            (Some(system), _) => rule_words(system),
            (None, [only]) if node == Node::Final => rule_words(only),
            _ => Vec::new(),
        }
    });
    let mut frames = Vec::with_capacity(steps as usize);
    let (mut episode, mut cycle_in_episode) = (1, 0);
    let mut before = ((0, 0), (0, 0));
    let evaluation = evaluate_cycles(controller, map, world, seed, steps, |w, cycle| {
        if let Some(cycle) = cycle {
            cycle_in_episode += 1;
            frames.push(frame(episode, cycle_in_episode, before, cycle, &words));
            if cycle.event != Event::Continue {
                episode += 1;
                cycle_in_episode = 0;
            }
        }
        // After an ending the world has already started the next episode.
        before = ((w.robot().x, w.robot().y), (w.object().x, w.object().y));
        true
    })?;
    Ok(Replay {
        about,
        ground: Ground {
            cells: map.cells(),
            emergency_radius: world.emergency_radius,
            lost_radius: world.lost_radius,
        },
        systems: wiring::CYCLE_ORDER
            .iter()
            .map(|&node| System {
                name: node.name(),
                level: node.level(),
                role: role(node),
            })
            .collect(),
        frames,
        correct: evaluation.moves.correct,
        catches: evaluation.catches,
        losses: evaluation.losses,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::robot::RobotHierarchy;
    use lcs_nostd::robot::Inputs;
    use lcs_nostd::I16F16;

    /// An untrained hierarchy: it posts at random, which is all the
    /// recording needs.
    fn untrained() -> RobotHierarchy<I16F16> {
        RobotHierarchy::new(
            lcs_nostd::robot::robot_params(),
            3,
            Inputs::Needed,
            lcs_nostd::robot::Wiring::Raw,
        )
        .unwrap()
    }

    fn replay(steps: u64) -> Result<Replay, ReplayError> {
        let world = WorldConfig::default();
        record(
            &mut untrained(),
            &Map::paper(),
            &world,
            (7, steps),
            About::default(),
            &[],
        )
    }

    #[test]
    fn a_frame_per_cycle_with_every_system_in_cycle_order() {
        let replay = replay(300).unwrap();
        assert_eq!(replay.frames.len(), 300);
        let names: Vec<&str> = replay.systems.iter().map(|s| s.name).collect();
        assert_eq!(names, ["CHASE", "ESCAPE", "SELECT", "AVOID", "FINAL"]);
        for frame in &replay.frames {
            assert_eq!(frame.posts.len(), lcs_nostd::robot::NODES);
            assert!(frame.posts.iter().all(|p| p.says.is_some()), "a hierarchy");
            // The move is FINAL's message, as the effectors read it.
            assert_eq!(frame.posts[4].says.as_deref(), Some(frame.action.as_str()));
            let (x, y) = frame.robot;
            assert!(x < replay.ground.cells.width && y < replay.ground.cells.height);
            assert!(!Map::paper().is_obstacle(x, y));
        }
        let correct = replay.frames.iter().filter(|f| f.correct).count() as u64;
        assert_eq!(correct, replay.correct);
    }

    #[test]
    fn episodes_are_numbered_and_restart_their_cycles() {
        let replay = replay(MAX_STEPS).unwrap();
        let endings = replay.frames.iter().filter(|f| f.ended.is_some()).count() as u64;
        assert!(endings > 0, "an untrained robot still times out");
        for pair in replay.frames.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if a.ended.is_some() {
                assert_eq!((b.episode, b.cycle), (a.episode + 1, 1));
            } else {
                assert_eq!((b.episode, b.cycle), (a.episode, a.cycle + 1));
                // The robot moves at most two cells a cycle.
                let far = |p: usize, q: usize| p.abs_diff(q) > 2;
                assert!(!far(a.robot.0, b.robot.0) && !far(a.robot.1, b.robot.1));
            }
        }
        assert_eq!(replay.frames.last().unwrap().episode, endings + 1);
    }

    #[test]
    fn lengths_outside_the_bound_are_refused() {
        for steps in [0, MAX_STEPS + 1, u64::MAX] {
            let error = replay(steps).unwrap_err();
            assert!(matches!(error, ReplayError::Steps(s) if s == steps));
            assert!(error.to_string().contains("1 to 2000"), "{error}");
        }
    }

    #[test]
    fn words_name_directions_speeds_and_ties() {
        let mv = Move {
            direction: Direction::SE,
            speed: 2,
        };
        assert_eq!(move_words(mv), "south-east, 2 steps");
        let tie = CorrectMove {
            directions: Direction::NE.bit() | Direction::SE.bit(),
            speed: 1,
        };
        assert_eq!(correct_words(tie), "north-east or south-east, 1 step");
        let percept = Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles: Direction::N.bit() | Direction::W.bit(),
            emergency: true,
            lost: false,
        };
        assert_eq!(
            senses_words(&percept),
            "object to the east, lair to the west; blocked: north, west; emergency heard"
        );
    }

    #[test]
    fn a_coordinator_is_matched_with_the_proposals_it_equals() {
        let at = |d: Direction| {
            Some(Move {
                direction: d,
                speed: 1,
            })
        };
        let mut posted = NodeMap::splat(None);
        posted[Node::Chase] = at(Direction::E);
        posted[Node::Escape] = at(Direction::W);
        posted[Node::Select] = at(Direction::E);
        posted[Node::Avoid] = at(Direction::NE);
        posted[Node::Final] = at(Direction::NE);
        assert_eq!(same_as(Node::Select, &posted), ["CHASE"]);
        assert_eq!(same_as(Node::Final, &posted), ["AVOID"]);
        assert!(same_as(Node::Chase, &posted).is_empty());
    }
}
