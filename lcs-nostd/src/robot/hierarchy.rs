//! The five classifier systems in three levels, and the monolithic baseline,
//! behind one [`Controller`] interface.
//!
//! | level | system | reads | posts |
//! |---|---|---|---|
//! | 1 | `CHASE` | object bearing, emergency (4 bits) | direction, speed (4 bits) |
//! | 1 | `ESCAPE` | lair bearing (3 bits) | direction (3 bits) |
//! | 1 | `AVOID` | obstacle ring seen from the intended direction (8 bits) | turn, clockwise in 45-degree steps (3 bits) |
//! | 2 | `SELECT` | emergency, lost (2 bits) | 1 = escape, 0 = chase (1 bit) |
//! | 3 | `FINAL` | intended direction blocked, emergency, lost (3 bits) | 1 = avoid, 0 = intended (1 bit) |
//!
//! A cycle runs `SELECT` first, then the behaviour it chose, whose message is
//! the *intended move*; `FINAL` then decides between it and `AVOID`'s move
//! (the direction `AVOID` posts for the intended one, at the intended speed).
//! `AVOID` works in the robot's own frame: its ring starts straight ahead
//! along the intended direction and it answers with a turn, so one rule
//! ("ahead blocked, half-right free: turn half right") serves every heading.
//! That is DESIGN's obstacle ring + intended direction, rotated by the
//! effector side instead of learned eight times over.
//!
//! `SELECT` and `FINAL` read only detector bits and the intended direction,
//! not the proposals, so a system whose output is not used is not stepped and
//! pays no bid: credit reaches only the systems that acted.
//!
//! For modular shaping a trainer can impose the intended move
//! ([`Plan::intent`]), so `AVOID` learns on correct intentions before
//! `SELECT` has learned to produce them.
//!
//! ```
//! use lcs_nostd::robot::{Controller, Hierarchy, Node, Percept, Plan};
//! use lcs_nostd::{Params, Strength, I16F16};
//!
//! let mut robot: Hierarchy<I16F16, 32, 32, 64, 16, 16> =
//!     Hierarchy::new(Params::default(), 1).unwrap();
//! let percept = Percept { object: 2, lair: 6, obstacles: 0, emergency: false, lost: false };
//! let plan = Plan::learning(&[Node::Chase, Node::Escape, Node::Avoid]);
//! let trace = robot.decide(&percept, &plan).unwrap();
//! // Reward CHASE if it chose east at one step; the others get no reward.
//! let chase_right = trace.chase == Some(lcs_nostd::robot::Move { direction: 2, speed: 1 });
//! robot.reinforce(&[chase_right, false, false, false, false], I16F16::from_f32(100.0));
//! ```

use super::percept::{field, number, Move, Percept, DIRECTIONS, MOVE_BITS, PERCEPT_BITS};
use crate::classifier::{RuleBase, Shape};
use crate::error::Error;
use crate::message::Message;
use crate::params::{Credit, Params};
use crate::strength::Strength;
use crate::system::{ClassifierSystem, Mode, Stats};

/// The systems of the hierarchy, in the order of every per-node array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Node {
    /// Level 1: chasing and approaching the object.
    Chase = 0,
    /// Level 1: escaping to the lair.
    Escape = 1,
    /// Level 1: avoiding obstacles.
    Avoid = 2,
    /// Level 2: chooses the goal behaviour.
    Select = 3,
    /// Level 3: chooses the intended or the avoiding move.
    Final = 4,
}

/// Number of systems in the hierarchy.
pub const NODES: usize = 5;

impl Node {
    /// Every node, in array order.
    pub const ALL: [Node; NODES] = [
        Node::Chase,
        Node::Escape,
        Node::Avoid,
        Node::Select,
        Node::Final,
    ];

    /// The node's name in reports.
    pub fn name(self) -> &'static str {
        ["CHASE", "ESCAPE", "AVOID", "SELECT", "FINAL"][self as usize]
    }
}

/// What a cycle may change: which systems learn, and an optional trainer's
/// intended move.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Plan {
    /// `learning[node as usize]`: the node explores and learns this cycle.
    pub learning: [bool; NODES],
    /// When set, `AVOID` and `FINAL` read this intended move instead of the
    /// chosen behaviour's (used while level 2 is untrained).
    pub intent: Option<Move>,
}

impl Plan {
    /// Everything frozen: the exploit plan.
    pub const FROZEN: Plan = Plan {
        learning: [false; NODES],
        intent: None,
    };

    /// A plan in which exactly `nodes` learn.
    pub fn learning(nodes: &[Node]) -> Self {
        let mut plan = Self::FROZEN;
        for &node in nodes {
            plan.learning[node as usize] = true;
        }
        plan
    }
}

/// Everything one cycle decided, for the teacher and for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Trace {
    /// `CHASE`'s proposal, when it ran.
    pub chase: Option<Move>,
    /// `ESCAPE`'s direction, when it ran.
    pub escape: Option<u8>,
    /// `SELECT` chose escaping.
    pub chose_escape: bool,
    /// The intended move `AVOID` and `FINAL` read.
    pub intended: Move,
    /// `FINAL` chose `AVOID`'s move.
    pub chose_avoid: bool,
    /// `AVOID`'s direction, when it ran.
    pub avoid: Option<u8>,
    /// The move sent to the effectors.
    pub action: Move,
    /// The nodes that learned on this cycle (and so can be reinforced).
    pub learned: [bool; NODES],
}

/// A robot controller: the hierarchy or the monolithic baseline.
pub trait Controller<S: Strength> {
    /// One cycle: percept in, move out.
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error>;
    /// Pays `reward` to each node that learned on the last cycle and whose
    /// `credit` is set (a monolithic controller reads `credit[Node::Final]`,
    /// the node that emits the action).
    fn reinforce(&mut self, credit: &[bool; NODES], reward: S);
    /// Ends an episode in every system.
    fn end_episode(&mut self);
    /// Per-node counters (a monolithic controller reports in `Node::Final`'s slot).
    fn stats(&self) -> [Stats; NODES];
}

/// The five-system hierarchy with capacities `C` (CHASE), `E` (ESCAPE),
/// `A` (AVOID), `L` (SELECT, level 2) and `F` (FINAL).
#[derive(Clone, Debug)]
pub struct Hierarchy<
    S: Strength,
    const C: usize,
    const E: usize,
    const A: usize,
    const L: usize,
    const F: usize,
> {
    chase: ClassifierSystem<S, C>,
    escape: ClassifierSystem<S, E>,
    avoid: ClassifierSystem<S, A>,
    select: ClassifierSystem<S, L>,
    final_: ClassifierSystem<S, F>,
    learned: [bool; NODES],
}

/// The rule bases of a [`Hierarchy`], for snapshots.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: Strength")]
pub struct HierarchyRules<
    S,
    const C: usize,
    const E: usize,
    const A: usize,
    const L: usize,
    const F: usize,
> {
    /// `CHASE`'s rules.
    pub chase: RuleBase<S, C>,
    /// `ESCAPE`'s rules.
    pub escape: RuleBase<S, E>,
    /// `AVOID`'s rules.
    pub avoid: RuleBase<S, A>,
    /// `SELECT`'s rules.
    pub select: RuleBase<S, L>,
    /// `FINAL`'s rules.
    pub final_: RuleBase<S, F>,
}

/// The obstacle ring seen from `heading`: bit `k` set when direction
/// `heading + k` (clockwise) is blocked, so bit 0 is straight ahead.
pub fn ahead_ring(obstacles: u8, heading: u8) -> u8 {
    obstacles.rotate_right((heading % DIRECTIONS) as u32)
}

/// The shipped parameters for the robot's classifier systems.
///
/// The teacher pays every cycle and no rule of `CHASE`, `ESCAPE` or
/// `SELECT` can generalise (each input has its own answer), so the robot
/// uses the paper's single winner rather than ZCS's shared action set, starts
/// new rules at the initial strength (an untested rule must not outbid a
/// proven one in a state that is rarely seen), covers exactly (`dont_care`
/// 0) when a match set has gone weak, explores uniformly on a fifth of the
/// learning steps so a decayed right rule is retried, and runs a slow niche
/// GA whose offspring replace the weakest rules of the whole population.
pub const fn robot_params() -> Params {
    Params {
        credit: Credit::Winner,
        cover_threshold: 0.5,
        dont_care: 0.0,
        inherit_strength: false,
        explore_uniform: 0.2,
        ga_period: 50,
        crowding_subpop: 64,
        niche_ga: true,
        mutation: 0.05,
        ..Params::DEFAULT
    }
}

fn node_seed(seed: u64, node: Node) -> u64 {
    seed.wrapping_mul(8).wrapping_add(node as u64)
}

fn mode(learning: bool) -> Mode {
    if learning {
        Mode::Explore
    } else {
        Mode::Exploit
    }
}

fn bits(flags: &[bool]) -> Message {
    let value = flags.iter().fold(0u32, |v, &f| (v << 1) | f as u32);
    number(value, flags.len() as u8)
}

impl<
        S: Strength,
        const C: usize,
        const E: usize,
        const A: usize,
        const L: usize,
        const F: usize,
    > Hierarchy<S, C, E, A, L, F>
{
    /// Five systems with random populations; node `i` is seeded `seed * 8 + i`.
    pub fn new(params: Params, seed: u64) -> Result<Self, Error> {
        let seed_of = |node: Node| node_seed(seed, node);
        Ok(Self {
            chase: ClassifierSystem::new(Shape::new(4, MOVE_BITS)?, params, seed_of(Node::Chase))?,
            escape: ClassifierSystem::new(Shape::new(3, 3)?, params, seed_of(Node::Escape))?,
            avoid: ClassifierSystem::new(Shape::new(8, 3)?, params, seed_of(Node::Avoid))?,
            select: ClassifierSystem::new(Shape::new(2, 1)?, params, seed_of(Node::Select))?,
            final_: ClassifierSystem::new(Shape::new(3, 1)?, params, seed_of(Node::Final))?,
            learned: [false; NODES],
        })
    }

    /// Makes this hierarchy what [`Hierarchy::new`] would return, one system
    /// at a time, so the stack holds one system, not five (a device resets in
    /// place). Invalid parameters are refused before anything changes.
    pub fn reset(&mut self, params: Params, seed: u64) -> Result<(), Error> {
        params.validate()?;
        let seed_of = |node: Node| node_seed(seed, node);
        self.chase = ClassifierSystem::new(self.chase.shape(), params, seed_of(Node::Chase))?;
        self.escape = ClassifierSystem::new(self.escape.shape(), params, seed_of(Node::Escape))?;
        self.avoid = ClassifierSystem::new(self.avoid.shape(), params, seed_of(Node::Avoid))?;
        self.select = ClassifierSystem::new(self.select.shape(), params, seed_of(Node::Select))?;
        self.final_ = ClassifierSystem::new(self.final_.shape(), params, seed_of(Node::Final))?;
        self.learned = [false; NODES];
        Ok(())
    }

    /// Restarts every system's random stream as [`Hierarchy::new`] would for
    /// `seed`, keeping the rules.
    pub fn reseed(&mut self, seed: u64) {
        self.chase.reseed(node_seed(seed, Node::Chase));
        self.escape.reseed(node_seed(seed, Node::Escape));
        self.avoid.reseed(node_seed(seed, Node::Avoid));
        self.select.reseed(node_seed(seed, Node::Select));
        self.final_.reseed(node_seed(seed, Node::Final));
    }

    /// Copies of the five rule bases.
    pub fn rules(&self) -> HierarchyRules<S, C, E, A, L, F> {
        HierarchyRules {
            chase: self.chase.snapshot(),
            escape: self.escape.snapshot(),
            avoid: self.avoid.snapshot(),
            select: self.select.snapshot(),
            final_: self.final_.snapshot(),
        }
    }

    /// Restores all five rule bases, or none: each is checked before any is swapped in.
    pub fn restore(&mut self, rules: &HierarchyRules<S, C, E, A, L, F>) -> Result<(), Error> {
        let mut staged = self.clone();
        staged.chase.restore(&rules.chase)?;
        staged.escape.restore(&rules.escape)?;
        staged.avoid.restore(&rules.avoid)?;
        staged.select.restore(&rules.select)?;
        staged.final_.restore(&rules.final_)?;
        *self = staged;
        Ok(())
    }

    /// Serialises `node`'s rule base (postcard) into `buf`; returns its length.
    pub fn snapshot_node(&self, node: Node, buf: &mut [u8]) -> Result<usize, Error> {
        fn put<S: Strength, const N: usize>(
            system: &ClassifierSystem<S, N>,
            buf: &mut [u8],
        ) -> Result<usize, Error> {
            postcard::to_slice(&system.snapshot(), buf)
                .map(|b| b.len())
                .map_err(|_| Error::Capacity)
        }
        match node {
            Node::Chase => put(&self.chase, buf),
            Node::Escape => put(&self.escape, buf),
            Node::Avoid => put(&self.avoid, buf),
            Node::Select => put(&self.select, buf),
            Node::Final => put(&self.final_, buf),
        }
    }

    /// Restores `node`'s rule base from postcard `bytes`; on any error the
    /// old rules stay.
    pub fn restore_node(&mut self, node: Node, bytes: &[u8]) -> Result<(), Error> {
        fn take<S: Strength, const N: usize>(
            system: &mut ClassifierSystem<S, N>,
            bytes: &[u8],
        ) -> Result<(), Error> {
            let rules: RuleBase<S, N> = match postcard::take_from_bytes(bytes) {
                Ok((rules, [])) => rules,
                _ => return Err(Error::Decode),
            };
            system.restore(&rules)
        }
        match node {
            Node::Chase => take(&mut self.chase, bytes),
            Node::Escape => take(&mut self.escape, bytes),
            Node::Avoid => take(&mut self.avoid, bytes),
            Node::Select => take(&mut self.select, bytes),
            Node::Final => take(&mut self.final_, bytes),
        }
    }

    fn run<const N: usize>(
        system: &mut ClassifierSystem<S, N>,
        input: Message,
        learning: bool,
    ) -> Result<Message, Error> {
        Ok(system.step(&[input], mode(learning))?.action)
    }
}

impl<
        S: Strength,
        const C: usize,
        const E: usize,
        const A: usize,
        const L: usize,
        const F: usize,
    > Controller<S> for Hierarchy<S, C, E, A, L, F>
{
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error> {
        let learn = |node: Node| plan.learning[node as usize];
        let mut trace = Trace::default();
        let mut learned = [false; NODES];

        let choice = Self::run(
            &mut self.select,
            bits(&[percept.emergency, percept.lost]),
            learn(Node::Select),
        )?;
        learned[Node::Select as usize] = learn(Node::Select);
        trace.chose_escape = choice.bit(0);

        // A behaviour runs when it drives the robot or when it is being trained.
        if !trace.chose_escape || learn(Node::Chase) {
            let input = number(((percept.object as u32) << 1) | percept.emergency as u32, 4);
            let out = Self::run(&mut self.chase, input, learn(Node::Chase))?;
            trace.chase = Move::from_message(out);
            learned[Node::Chase as usize] = learn(Node::Chase);
        }
        if trace.chose_escape || learn(Node::Escape) {
            let out = Self::run(
                &mut self.escape,
                number(percept.lair as u32, 3),
                learn(Node::Escape),
            )?;
            trace.escape = Some(field(out, 0, 3));
            learned[Node::Escape as usize] = learn(Node::Escape);
        }
        let proposed = if trace.chose_escape {
            trace.escape.map(|direction| Move {
                direction,
                speed: 1,
            })
        } else {
            trace.chase
        };
        trace.intended = plan.intent.or(proposed).unwrap_or_default().normalized();

        let blocked = percept.blocked(trace.intended.direction);
        let choice = Self::run(
            &mut self.final_,
            bits(&[blocked, percept.emergency, percept.lost]),
            learn(Node::Final),
        )?;
        learned[Node::Final as usize] = learn(Node::Final);
        trace.chose_avoid = choice.bit(0);

        if trace.chose_avoid || learn(Node::Avoid) {
            let heading = trace.intended.direction % DIRECTIONS;
            let message = Message::new(ahead_ring(percept.obstacles, heading) as u32, 8)?;
            let turn = field(
                Self::run(&mut self.avoid, message, learn(Node::Avoid))?,
                0,
                3,
            );
            trace.avoid = Some((heading + turn) % DIRECTIONS);
            learned[Node::Avoid as usize] = learn(Node::Avoid);
        }
        trace.action = match (trace.chose_avoid, trace.avoid) {
            (true, Some(direction)) => Move {
                direction,
                speed: trace.intended.speed,
            },
            _ => trace.intended,
        };
        trace.learned = learned;
        self.learned = learned;
        Ok(trace)
    }

    fn reinforce(&mut self, credit: &[bool; NODES], reward: S) {
        let pay = |node: Node| self.learned[node as usize] && credit[node as usize];
        let (chase, escape, avoid, select, final_) = (
            pay(Node::Chase),
            pay(Node::Escape),
            pay(Node::Avoid),
            pay(Node::Select),
            pay(Node::Final),
        );
        if chase {
            self.chase.reward(reward);
        }
        if escape {
            self.escape.reward(reward);
        }
        if avoid {
            self.avoid.reward(reward);
        }
        if select {
            self.select.reward(reward);
        }
        if final_ {
            self.final_.reward(reward);
        }
    }

    fn end_episode(&mut self) {
        self.chase.end_episode();
        self.escape.end_episode();
        self.avoid.end_episode();
        self.select.end_episode();
        self.final_.end_episode();
    }

    fn stats(&self) -> [Stats; NODES] {
        [
            self.chase.stats(),
            self.escape.stats(),
            self.avoid.stats(),
            self.select.stats(),
            self.final_.stats(),
        ]
    }
}

/// The baseline: one classifier system of capacity `N` on all 16 detector bits.
#[derive(Clone, Debug)]
pub struct Monolithic<S: Strength, const N: usize> {
    system: ClassifierSystem<S, N>,
    learned: bool,
}

impl<S: Strength, const N: usize> Monolithic<S, N> {
    /// A random population seeded by `seed`.
    pub fn new(params: Params, seed: u64) -> Result<Self, Error> {
        let shape = Shape::new(PERCEPT_BITS, MOVE_BITS)?;
        Ok(Self {
            system: ClassifierSystem::new(shape, params, seed)?,
            learned: false,
        })
    }

    /// A copy of the rule base.
    pub fn rules(&self) -> RuleBase<S, N> {
        self.system.snapshot()
    }

    /// Restores the rule base; on error nothing changes.
    pub fn restore(&mut self, rules: &RuleBase<S, N>) -> Result<(), Error> {
        self.system.restore(rules)
    }
}

impl<S: Strength, const N: usize> Controller<S> for Monolithic<S, N> {
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error> {
        self.learned = plan.learning.iter().any(|&l| l);
        let out = self
            .system
            .step(&[percept.to_message()], mode(self.learned))?
            .action;
        let action = Move::from_message(out).unwrap_or(Move {
            direction: 0,
            speed: 1,
        });
        let mut learned = [false; NODES];
        learned[Node::Final as usize] = self.learned;
        Ok(Trace {
            intended: action,
            action,
            learned,
            ..Trace::default()
        })
    }

    fn reinforce(&mut self, credit: &[bool; NODES], reward: S) {
        if self.learned && credit[Node::Final as usize] {
            self.system.reward(reward);
        }
    }

    fn end_episode(&mut self) {
        self.system.end_episode();
    }

    fn stats(&self) -> [Stats; NODES] {
        let mut stats = [Stats::default(); NODES];
        stats[Node::Final as usize] = self.system.stats();
        stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::I16F16;

    type Small = Hierarchy<I16F16, 32, 32, 64, 16, 16>;

    #[test]
    fn reset_in_place_is_new_and_refuses_bad_params_unchanged() {
        let params = Params {
            bid_tax: 0.3,
            ..robot_params()
        };
        let mut robot = Small::new(robot_params(), 1).unwrap();
        let plan = Plan::learning(&Node::ALL);
        robot.decide(&percept(false, true, 0b101), &plan).unwrap();
        robot.reset(params, 9).unwrap();
        let fresh = Small::new(params, 9).unwrap();
        assert_eq!(robot.rules(), fresh.rules());
        let (mut a, mut b) = (robot.clone(), fresh);
        for obstacles in 0..40 {
            let p = percept(obstacles % 3 == 0, obstacles % 2 == 0, obstacles);
            assert_eq!(a.decide(&p, &plan).unwrap(), b.decide(&p, &plan).unwrap());
        }
        let before = robot.rules();
        let bad = Params {
            discount: 2.0,
            ..params
        };
        assert!(robot.reset(bad, 3).is_err());
        assert_eq!(robot.rules(), before);
    }

    fn percept(lost: bool, emergency: bool, obstacles: u8) -> Percept {
        Percept {
            object: 2,
            lair: 6,
            obstacles,
            emergency,
            lost,
        }
    }

    #[test]
    fn frozen_plan_changes_no_rule() {
        let mut robot = Small::new(Params::default(), 3).unwrap();
        let before = robot.rules();
        for i in 0..200u8 {
            let trace = robot
                .decide(&percept(i % 3 == 0, i % 2 == 0, i), &Plan::FROZEN)
                .unwrap();
            assert_eq!(trace.learned, [false; NODES]);
            robot.reinforce(&[true; NODES], I16F16::from_f32(100.0));
        }
        assert_eq!(robot.rules(), before);
    }

    #[test]
    fn only_learning_nodes_change() {
        let mut robot = Small::new(Params::default(), 4).unwrap();
        let before = robot.rules();
        for i in 0..=255u8 {
            let trace = robot
                .decide(
                    &percept(false, i % 2 == 0, i),
                    &Plan::learning(&[Node::Chase]),
                )
                .unwrap();
            assert_eq!(trace.learned, [true, false, false, false, false]);
            robot.reinforce(&[true; NODES], I16F16::from_f32(100.0));
            robot.end_episode();
        }
        let after = robot.rules();
        assert_ne!(after.chase, before.chase);
        assert_eq!(after.escape, before.escape);
        assert_eq!(after.avoid, before.avoid);
        assert_eq!(after.select, before.select);
        assert_eq!(after.final_, before.final_);
    }

    #[test]
    fn trainer_intent_reaches_avoid_and_final() {
        let mut robot = Small::new(Params::default(), 5).unwrap();
        let intent = Move {
            direction: 5,
            speed: 2,
        };
        let plan = Plan {
            intent: Some(intent),
            ..Plan::learning(&[Node::Avoid])
        };
        let trace = robot.decide(&percept(false, true, 0), &plan).unwrap();
        assert_eq!(trace.intended, intent);
        assert!(trace.avoid.is_some(), "AVOID runs while it learns");
        // The action keeps the intended speed whichever direction wins.
        assert_eq!(trace.action.speed, 2);
    }

    #[test]
    fn the_selected_behaviour_drives_the_robot() {
        let mut robot = Small::new(Params::default(), 6).unwrap();
        for i in 0..100u8 {
            let trace = robot
                .decide(&percept(i % 2 == 0, false, 0), &Plan::FROZEN)
                .unwrap();
            if trace.chose_escape {
                assert_eq!(trace.chase, None);
                assert_eq!(trace.intended.direction, trace.escape.unwrap());
            } else {
                assert_eq!(trace.escape, None);
                assert_eq!(Some(trace.intended), trace.chase);
            }
            if !trace.chose_avoid {
                assert_eq!(trace.action, trace.intended);
            }
        }
    }

    #[test]
    fn restore_is_all_or_nothing() {
        let mut robot = Small::new(Params::default(), 7).unwrap();
        let good = Small::new(Params::default(), 8).unwrap().rules();
        let mut bad = good.clone();
        bad.final_.shape = Shape::new(5, 1).unwrap();
        let before = robot.rules();
        assert!(robot.restore(&bad).is_err());
        assert_eq!(robot.rules(), before);
        robot.restore(&good).unwrap();
        assert_eq!(robot.rules(), good);
    }

    #[test]
    fn the_ahead_ring_starts_at_the_heading() {
        // Blocked: east (2) and south-east (3). Heading east: ahead and half-right.
        assert_eq!(ahead_ring(0b0000_1100, 2), 0b0000_0011);
        // Heading north-west (7): east is 3 steps clockwise.
        assert_eq!(ahead_ring(0b0000_0100, 7), 0b0000_1000);
    }

    #[test]
    fn monolithic_reads_all_sixteen_bits() {
        let mut robot = Monolithic::<f32, 64>::new(Params::default(), 1).unwrap();
        let trace = robot
            .decide(&percept(false, false, 0), &Plan::learning(&[Node::Final]))
            .unwrap();
        assert!(trace.learned[Node::Final as usize]);
        assert_eq!(robot.rules().shape, Shape::new(16, 4).unwrap());
    }
}
