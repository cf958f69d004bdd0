//! The paper's distributed classifier system: five classifier systems in
//! three levels that talk only by messages.
//!
//! A cycle runs the paper's steps 0 to 5 in every system, in the order the
//! messages flow (see [`wiring`](super::wiring) for the lists):
//!
//! 1. the detectors post the environment message; `CHASE` and `ESCAPE` match
//!    it and their winners post their proposals (level 1);
//! 2. `SELECT` matches the two proposals and the emergency and lost bits and
//!    its winner posts the intended move (level 2), typically by passing one
//!    proposal through;
//! 3. `AVOID` matches the obstacle ring facing the intended move and its
//!    winner posts the way around an obstacle ahead, a turn of the intended
//!    move (a basic behaviour, level 1, but it senses in the intended move's
//!    frame, so it runs after `SELECT`);
//! 4. `FINAL` matches the intended move, `AVOID`'s move and whether the
//!    intended direction is blocked, and its winner posts the action (level 3);
//! 5. the effectors decode `FINAL`'s message.
//!
//! Each system's list is built anew every cycle (the new list replaces the
//! old), and no code chooses between proposals: every choice is a rule's.
//!
//! [`Controller::settle`] runs the bucket brigade top-down: the trainer's
//! reward enters where it is given, then each learning winner pays its bid to
//! the suppliers of the messages it matched (`FINAL` to `SELECT` or `AVOID`,
//! `SELECT` to `CHASE` or `ESCAPE`); environment
//! messages have no supplier, and a frozen system neither pays nor is paid.
//!
//! ```
//! use lcs_nostd::robot::{robot_params, Controller, Direction, Hierarchy, Inputs, Node, Percept, Plan};
//! use lcs_nostd::{Strength, I16F16};
//!
//! let mut robot: Hierarchy<I16F16, 16, 16, 16, 16, 16> =
//!     Hierarchy::new(robot_params(), 1, Inputs::Needed).unwrap();
//! let percept = Percept {
//!     object: Direction::E,
//!     lair: Direction::W,
//!     obstacles: 0,
//!     emergency: false,
//!     lost: false,
//! };
//! let trace = robot.decide(&percept, &Plan::learning(&Node::ALL)).unwrap();
//! assert_eq!(trace.action, trace.posted(Node::Final).unwrap());
//! // Reward only the final action; the brigade carries it down.
//! let mut rewards = [I16F16::ZERO; 5];
//! rewards[Node::Final as usize] = I16F16::from_f32(100.0);
//! robot.settle(&rewards);
//! ```

use super::controller::{Controller, Inputs, Node, Plan, Trace, NODES};
use super::percept::{Move, Percept};
use super::wiring::{self, source_of, Source};
use super::RULES_PER_SYSTEM;
use crate::classifier::RuleBase;
use crate::error::Error;
use crate::message::{Message, MessageList};
use crate::params::Params;
use crate::strength::Strength;
use crate::system::{ClassifierSystem, Mode, Stats};

/// The five-system hierarchy with capacities `C` (CHASE), `E` (ESCAPE),
/// `A` (AVOID), `L` (SELECT, level 2) and `F` (FINAL); by default the
/// robot's ([`CAPACITIES`](super::CAPACITIES)), so `Hierarchy<S>` is the
/// shipped controller.
#[derive(Clone, Debug)]
pub struct Hierarchy<
    S: Strength,
    const C: usize = RULES_PER_SYSTEM,
    const E: usize = RULES_PER_SYSTEM,
    const A: usize = RULES_PER_SYSTEM,
    const L: usize = RULES_PER_SYSTEM,
    const F: usize = RULES_PER_SYSTEM,
> {
    chase: ClassifierSystem<S, C>,
    escape: ClassifierSystem<S, E>,
    avoid: ClassifierSystem<S, A>,
    select: ClassifierSystem<S, L>,
    final_: ClassifierSystem<S, F>,
    inputs: Inputs,
    /// Every system's message list of the last cycle.
    lists: Lists,
    learned: [bool; NODES],
}

/// The five message lists of a cycle: each system's, built anew every cycle
/// (see [`wiring`](super::wiring) for what they hold). The brigade reads the
/// coordinators' to know who supplied what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lists {
    /// `CHASE`'s: the detector message.
    pub chase: MessageList<1>,
    /// `ESCAPE`'s: the detector message.
    pub escape: MessageList<1>,
    /// `AVOID`'s: the detector message facing the intended move.
    pub avoid: MessageList<1>,
    /// `SELECT`'s: the two proposals and the detector bits.
    pub select: MessageList<3>,
    /// `FINAL`'s: the intended move, `AVOID`'s and the detector bit.
    pub final_: MessageList<3>,
}

impl Lists {
    /// Five empty lists (also the `Default`), usable in `const` contexts.
    pub const EMPTY: Lists = Lists {
        chase: MessageList::new(),
        escape: MessageList::new(),
        avoid: MessageList::new(),
        select: MessageList::new(),
        final_: MessageList::new(),
    };
}

impl Default for Lists {
    fn default() -> Self {
        Self::EMPTY
    }
}

/// The rule bases of a [`Hierarchy`], for snapshots; by default of the
/// robot's capacities, as [`Hierarchy`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: Strength")]
pub struct HierarchyRules<
    S,
    const C: usize = RULES_PER_SYSTEM,
    const E: usize = RULES_PER_SYSTEM,
    const A: usize = RULES_PER_SYSTEM,
    const L: usize = RULES_PER_SYSTEM,
    const F: usize = RULES_PER_SYSTEM,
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

impl<
        S: Strength,
        const C: usize,
        const E: usize,
        const A: usize,
        const L: usize,
        const F: usize,
    > HierarchyRules<S, C, E, A, L, F>
{
    /// Each system's mean specificity (0 = all `#`, 1 = none), in node order.
    pub fn specificity(&self) -> [f32; NODES] {
        [
            self.chase.mean_specificity(),
            self.escape.mean_specificity(),
            self.avoid.mean_specificity(),
            self.select.mean_specificity(),
            self.final_.mean_specificity(),
        ]
    }

    /// The inputs the level-1 shapes were built for.
    pub fn inputs(&self) -> Option<Inputs> {
        wiring::inputs_for(Node::Chase, self.chase.shape)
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

/// The move a system's message names (every system posts one).
fn as_move(message: Message) -> Move {
    Move::from_message(message).unwrap_or_default()
}

/// Bit `i` set when entry `i` of `list` was posted by a system: the entries
/// whose bid shares have a supplier.
fn supplied(list: &[Message], payload: u8) -> u32 {
    list.iter().enumerate().fold(0, |mask, (i, &m)| {
        let by_system = matches!(source_of(m, payload), Some(Source::System(_)));
        mask | (by_system as u32) << i
    })
}

/// Room for a [`Hierarchy`] of `N` classifiers per system (by default the
/// robot's) in a static, all zero bytes, so it lands in `.bss` and costs no
/// flash; [`HierarchySlot::start`] builds the hierarchy in it, in place. On
/// a microcontroller whose RAM holds the hierarchy once (16 KiB on the
/// micro:bit), [`Hierarchy::new`], which returns it by value, would need a
/// second copy on the stack.
///
/// ```
/// use lcs_nostd::robot::{robot_params, HierarchySlot, Inputs};
/// use lcs_nostd::I16F16;
///
/// static mut SLOT: HierarchySlot<I16F16> = HierarchySlot::new();
/// # fn main() -> Result<(), lcs_nostd::Error> {
/// // A firmware takes the one reference to SLOT once, at boot.
/// let slot = unsafe { &mut *core::ptr::addr_of_mut!(SLOT) };
/// let robot = slot.start(robot_params(), 1, Inputs::Needed)?;
/// assert_eq!(robot.rules().chase.classifiers.len(), 32);
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct HierarchySlot<S: Strength, const N: usize = RULES_PER_SYSTEM> {
    hierarchy: Hierarchy<S, N, N, N, N, N>,
}

impl<S: Strength, const N: usize> HierarchySlot<S, N> {
    /// An empty slot.
    pub const fn new() -> Self {
        Self {
            hierarchy: Hierarchy::vacant(),
        }
    }

    /// Builds in the slot what [`Hierarchy::new`] returns, and lends it; a
    /// second call starts it afresh.
    ///
    /// # Errors
    ///
    /// As [`Hierarchy::new`]; a hierarchy started before stays as it was.
    pub fn start(
        &mut self,
        params: Params,
        seed: u64,
        inputs: Inputs,
    ) -> Result<&mut Hierarchy<S, N, N, N, N, N>, Error> {
        self.hierarchy.reset(params, seed, inputs)?;
        Ok(&mut self.hierarchy)
    }
}

impl<S: Strength, const N: usize> Default for HierarchySlot<S, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The node that posted a tagged message.
fn supplier(message: Message, payload: u8) -> Option<Node> {
    match source_of(message, payload)? {
        Source::Detectors => None,
        Source::System(node) => Some(node),
    }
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
    /// Five systems with random populations, level 1 reading `inputs`; node
    /// `i` is seeded `seed * 8 + i`.
    ///
    /// # Errors
    ///
    /// [`Error::Param`] for parameters out of range or not representable
    /// in `S` ([`Params::validate_for`]).
    pub fn new(params: Params, seed: u64, inputs: Inputs) -> Result<Self, Error> {
        let mut hierarchy = Self::vacant();
        hierarchy.reset(params, seed, inputs)?;
        Ok(hierarchy)
    }

    /// Five vacant systems, all zero bytes: what a device's static or a
    /// [`HierarchySlot`] holds until [`Hierarchy::reset`].
    pub(crate) const fn vacant() -> Self {
        Self {
            chase: ClassifierSystem::vacant(),
            escape: ClassifierSystem::vacant(),
            avoid: ClassifierSystem::vacant(),
            select: ClassifierSystem::vacant(),
            final_: ClassifierSystem::vacant(),
            inputs: Inputs::Needed,
            lists: Lists::EMPTY,
            learned: [false; NODES],
        }
    }

    /// Makes this hierarchy what [`Hierarchy::new`] would return, in place,
    /// one system at a time, with no copy of a system on the stack (a
    /// device resets in its static). Invalid parameters are refused before
    /// anything changes.
    ///
    /// # Errors
    ///
    /// As [`Hierarchy::new`]; the hierarchy is then unchanged.
    pub fn reset(&mut self, params: Params, seed: u64, inputs: Inputs) -> Result<(), Error> {
        params.validate_for::<S>()?;
        let [chase, escape, avoid, select, final_] = wiring::shapes(inputs)?;
        let seed_of = |node: Node| node_seed(seed, node);
        self.chase.reset(chase, params, seed_of(Node::Chase))?;
        self.escape.reset(escape, params, seed_of(Node::Escape))?;
        self.avoid.reset(avoid, params, seed_of(Node::Avoid))?;
        self.select.reset(select, params, seed_of(Node::Select))?;
        self.final_.reset(final_, params, seed_of(Node::Final))?;
        self.inputs = inputs;
        self.lists = Lists::EMPTY;
        self.learned = [false; NODES];
        Ok(())
    }

    /// The parameters every node runs on ([`Hierarchy::reset`] gives all
    /// five the same).
    pub fn params(&self) -> &Params {
        self.chase.params()
    }

    /// What level 1 reads.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// The message lists of the last cycle.
    pub fn lists(&self) -> &Lists {
        &self.lists
    }

    /// Restarts every system's random stream as [`Hierarchy::new`] would for
    /// `seed`, keeping the rules.
    pub fn reseed(&mut self, seed: u64) {
        self.chase.reseed(node_seed(seed, Node::Chase));
        self.escape.reseed(node_seed(seed, Node::Escape));
        self.avoid.reseed(node_seed(seed, Node::Avoid));
        self.select.reseed(node_seed(seed, Node::Select));
        self.final_.reseed(node_seed(seed, Node::Final));
        self.learned = [false; NODES];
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
    ///
    /// # Errors
    ///
    /// The first refusal of [`ClassifierSystem::restore`], in node order: a
    /// rule base of another shape ([`Error::ShapeMismatch`]), a classifier
    /// that does not fit it, or a strength that is not finite
    /// ([`Error::NotFinite`]).
    pub fn restore(&mut self, rules: &HierarchyRules<S, C, E, A, L, F>) -> Result<(), Error> {
        let mut staged = self.clone();
        staged.chase.restore(&rules.chase)?;
        staged.escape.restore(&rules.escape)?;
        staged.avoid.restore(&rules.avoid)?;
        staged.select.restore(&rules.select)?;
        staged.final_.restore(&rules.final_)?;
        staged.learned = [false; NODES];
        *self = staged;
        Ok(())
    }

    /// Serialises `node`'s rule base (postcard) into `buf`; returns its length.
    ///
    /// # Errors
    ///
    /// [`Error::Encode`] when the rule base does not fit in `buf`.
    pub fn snapshot_node(&self, node: Node, buf: &mut [u8]) -> Result<usize, Error> {
        fn put<S: Strength, const N: usize>(
            system: &ClassifierSystem<S, N>,
            buf: &mut [u8],
        ) -> Result<usize, Error> {
            postcard::to_slice(&system.rules_view(), buf)
                .map(|b| b.len())
                .map_err(|_| Error::Encode)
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
    ///
    /// # Errors
    ///
    /// [`Error::Decode`] for bytes that are not exactly one rule base of
    /// the node's capacity, then what [`ClassifierSystem::restore`] refuses.
    pub fn restore_node(&mut self, node: Node, bytes: &[u8]) -> Result<(), Error> {
        self.learned = [false; NODES];
        match node {
            Node::Chase => self.chase.restore_bytes(bytes),
            Node::Escape => self.escape.restore_bytes(bytes),
            Node::Avoid => self.avoid.restore_bytes(bytes),
            Node::Select => self.select.restore_bytes(bytes),
            Node::Final => self.final_.restore_bytes(bytes),
        }
    }

    /// Settles coordinator `node`'s cycle: its income is its reward plus
    /// what its consumers already owe it; the bid shares it owes go to the
    /// posters of the entries of its list that learn.
    fn settle_node<const N: usize>(
        system: &mut ClassifierSystem<S, N>,
        node: Node,
        list: &[Message],
        rewards: &[S; NODES],
        learned: &[bool; NODES],
        owed: &mut [S; NODES],
    ) {
        let payload = wiring::COORDINATOR_PAYLOAD;
        let income = [rewards[node as usize], owed[node as usize]];
        system.settle(&income, supplied(list, payload), |index, amount, arith| {
            if let Some(node) = list.get(index).and_then(|&m| supplier(m, payload)) {
                if learned[node as usize] {
                    owed[node as usize] = owed[node as usize].add(amount, arith);
                }
            }
        });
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
        let learn = |node: Node| mode(plan.learning[node as usize]);
        let mut trace = Trace {
            learned: plan.learning,
            ..Trace::default()
        };
        let mut record =
            |node: Node, decision: &crate::system::Decision<S>, read: &dyn Fn(Message) -> Move| {
                trace.posted[node as usize] = Some(read(decision.action));
                trace.greedy[node as usize] = decision.greedy.map(read);
                trace.winners[node as usize] = decision.winner;
            };

        self.lists.chase = MessageList::single(wiring::chase_view(percept, self.inputs));
        let chase = self
            .chase
            .cycle(self.lists.chase.as_slice(), learn(Node::Chase))?;
        record(Node::Chase, &chase, &as_move);
        self.lists.escape = MessageList::single(wiring::escape_view(percept, self.inputs));
        let escape = self
            .escape
            .cycle(self.lists.escape.as_slice(), learn(Node::Escape))?;
        record(Node::Escape, &escape, &as_move);

        self.lists.select =
            wiring::select_list(percept, as_move(chase.action), as_move(escape.action));
        let select = self
            .select
            .cycle(self.lists.select.as_slice(), learn(Node::Select))?;
        let intended = as_move(select.action);
        record(Node::Select, &select, &as_move);

        let view = wiring::avoid_view(percept, intended, self.inputs);
        self.lists.avoid = MessageList::single(view);
        let avoid = self
            .avoid
            .cycle(self.lists.avoid.as_slice(), learn(Node::Avoid))?;
        let around = wiring::avoid_move(avoid.action, intended);
        record(Node::Avoid, &avoid, &|turn| {
            wiring::avoid_move(turn, intended)
        });

        self.lists.final_ = wiring::final_list(percept, intended, around);
        let last = self
            .final_
            .cycle(self.lists.final_.as_slice(), learn(Node::Final))?;
        let action = as_move(last.action);
        record(Node::Final, &last, &as_move);

        trace.action = action;
        self.learned = plan.learning;
        Ok(trace)
    }

    fn settle(&mut self, rewards: &[S; NODES]) {
        let learned = self.learned;
        self.learned = [false; NODES];
        let mut owed = [S::ZERO; NODES];
        // Top-down: every consumer settles before its suppliers, so what it
        // pays them is already in their income.
        Self::settle_node(
            &mut self.final_,
            Node::Final,
            self.lists.final_.as_slice(),
            rewards,
            &learned,
            &mut owed,
        );
        Self::settle_node(
            &mut self.select,
            Node::Select,
            self.lists.select.as_slice(),
            rewards,
            &learned,
            &mut owed,
        );
        // Level 1 reads only the detectors: nothing to pass on.
        let income = |node: Node| [rewards[node as usize], owed[node as usize]];
        self.avoid.settle(&income(Node::Avoid), 0, |_, _, _| {});
        self.escape.settle(&income(Node::Escape), 0, |_, _, _| {});
        self.chase.settle(&income(Node::Chase), 0, |_, _, _| {});
    }

    fn end_episode(&mut self) {
        self.chase.end_episode();
        self.escape.end_episode();
        self.avoid.end_episode();
        self.select.end_episode();
        self.final_.end_episode();
        self.learned = [false; NODES];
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{robot_params, Direction};
    use fixed::types::I16F16;

    type Small = Hierarchy<I16F16, 32, 32, 32, 32, 32>;

    #[test]
    fn a_slot_starts_what_new_returns_and_a_refused_start_keeps_it() {
        let mut slot: HierarchySlot<I16F16, 8> = HierarchySlot::new();
        let expected = Hierarchy::<I16F16, 8, 8, 8, 8, 8>::new(robot_params(), 3, Inputs::Needed)
            .unwrap()
            .rules();
        let robot = slot.start(robot_params(), 3, Inputs::Needed).unwrap();
        assert_eq!(robot.rules(), expected);
        let refused = Params {
            bid_coefficient: -1.0,
            ..robot_params()
        };
        assert!(slot.start(refused, 4, Inputs::Needed).is_err());
        assert_eq!(slot.hierarchy.rules(), expected);
    }

    fn percept(lost: bool, emergency: bool, obstacles: u8) -> Percept {
        Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles,
            emergency,
            lost,
        }
    }

    fn final_reward(value: f32) -> [I16F16; NODES] {
        let mut rewards = [I16F16::ZERO; NODES];
        rewards[Node::Final as usize] = I16F16::from_f32(value);
        rewards
    }

    #[test]
    fn reset_in_place_is_new_and_refuses_bad_params_unchanged() {
        let params = Params {
            bid_tax: 0.3,
            ..robot_params()
        };
        let mut robot = Small::new(robot_params(), 1, Inputs::Needed).unwrap();
        let plan = Plan::learning(&Node::ALL);
        robot.decide(&percept(false, true, 0b101), &plan).unwrap();
        robot.reset(params, 9, Inputs::Full).unwrap();
        let fresh = Small::new(params, 9, Inputs::Full).unwrap();
        assert_eq!(robot.rules(), fresh.rules());
        let (mut a, mut b) = (robot.clone(), fresh);
        for obstacles in 0..40 {
            let p = percept(obstacles % 3 == 0, obstacles % 2 == 0, obstacles);
            assert_eq!(a.decide(&p, &plan).unwrap(), b.decide(&p, &plan).unwrap());
            a.settle(&final_reward(100.0));
            b.settle(&final_reward(100.0));
        }
        assert_eq!(a.rules(), b.rules());
        let before = robot.rules();
        let bad = Params {
            discount: 2.0,
            ..params
        };
        assert!(robot.reset(bad, 3, Inputs::Needed).is_err());
        assert_eq!(robot.rules(), before);
        assert_eq!(robot.inputs(), Inputs::Full);
        assert_eq!(before.inputs(), Some(Inputs::Full));
    }

    #[test]
    fn frozen_plan_changes_no_rule() {
        let mut robot = Small::new(robot_params(), 3, Inputs::Needed).unwrap();
        let before = robot.rules();
        for i in 0..200u8 {
            let trace = robot
                .decide(&percept(i % 3 == 0, i % 2 == 0, i), &Plan::FROZEN)
                .unwrap();
            assert_eq!(trace.learned, [false; NODES]);
            robot.settle(&[I16F16::from_f32(100.0); NODES]);
        }
        assert_eq!(robot.rules(), before);
    }

    #[test]
    fn only_learning_nodes_change() {
        let mut robot = Small::new(robot_params(), 4, Inputs::Needed).unwrap();
        let before = robot.rules();
        for i in 0..=255u8 {
            let trace = robot
                .decide(
                    &percept(false, i % 2 == 0, i),
                    &Plan::learning(&[Node::Chase]),
                )
                .unwrap();
            assert_eq!(trace.learned, [true, false, false, false, false]);
            robot.settle(&[I16F16::from_f32(100.0); NODES]);
        }
        let after = robot.rules();
        assert_ne!(after.chase, before.chase);
        assert_eq!(after.escape, before.escape);
        assert_eq!(after.avoid, before.avoid);
        assert_eq!(after.select, before.select);
        assert_eq!(after.final_, before.final_);
    }

    #[test]
    fn every_system_posts_and_the_action_is_finals_message() {
        let mut robot = Small::new(robot_params(), 6, Inputs::Needed).unwrap();
        for i in 0..200u8 {
            let plan = if i % 2 == 0 {
                Plan::FROZEN
            } else {
                Plan::learning(&Node::ALL)
            };
            let trace = robot.decide(&percept(i % 2 == 0, false, i), &plan).unwrap();
            assert!(trace.posted.iter().all(Option::is_some));
            assert_eq!(Some(trace.action), trace.posted(Node::Final));
            // FINAL's list holds what SELECT and AVOID posted this cycle.
            let lists = robot.lists();
            assert_eq!(lists.select.len(), 3);
            let posted = |slot: usize| lists.final_.as_slice()[slot].bits() & 0xF;
            assert_eq!(
                posted(0),
                trace.posted(Node::Select).unwrap().to_message().bits()
            );
            assert_eq!(
                posted(1),
                trace.posted(Node::Avoid).unwrap().to_message().bits()
            );
            robot.settle(&final_reward(100.0));
        }
    }

    /// One cycle worked by hand: one rule per system, the reward only at
    /// `FINAL`. Bids are a tenth of strength (sigma' = 1), no taxes, no noise.
    #[test]
    fn the_brigade_pays_the_suppliers_of_the_final_action() {
        let after = |discount: f32| {
            let params = Params {
                bid_coefficient: 0.1,
                specificity_weight: 0.0,
                bid_noise: 0.0,
                bid_tax: 0.0,
                life_tax: 0.0,
                explore_uniform: 0.0,
                cover_threshold: 0.0,
                selection: crate::params::Selection::HighestBid,
                ga_period: 1_000_000,
                discount,
                ..robot_params()
            };
            let mut robot = Small::new(params, 8, Inputs::Needed).unwrap();
            let mut rules = robot.rules();
            let only = |base: &mut RuleBase<I16F16, 32>, text: &str| {
                let rule = crate::Classifier::parse(text, I16F16::from_num(100)).unwrap();
                base.classifiers = heapless::Vec::from_slice(&[rule]).unwrap();
            };
            only(&mut rules.chase, "#### : ####");
            only(&mut rules.escape, "### : ###0");
            only(&mut rules.avoid, "######## : 001");
            // Forward CHASE's move (tag 001) when the object is not lost.
            only(&mut rules.select, "####001 & #0##000 : ####");
            // Forward SELECT's move (tag 100) whatever the detectors say.
            only(&mut rules.final_, "####100 & ####000 : ####");
            robot.restore(&rules).unwrap();
            let trace = robot
                .decide(&percept(false, false, 0), &Plan::learning(&Node::ALL))
                .unwrap();
            assert_eq!(
                trace.action,
                Move {
                    direction: Direction::E,
                    speed: 1
                }
            );
            robot.settle(&final_reward(100.0));
            let rules = robot.rules();
            let strength = |b: &RuleBase<I16F16, 32>| b.classifiers[0].strength.to_f32();
            [
                strength(&rules.chase),
                strength(&rules.escape),
                strength(&rules.avoid),
                strength(&rules.select),
                strength(&rules.final_),
            ]
        };
        let close = |a: [f32; NODES], b: [f32; NODES]| {
            assert!(
                a.iter().zip(b).all(|(x, y)| (x - y).abs() < 0.01),
                "{a:?} {b:?}"
            );
        };
        // FINAL: 100 - 10 + 100; it owes SELECT 0.5 * min(10, 100) = 5.
        // SELECT: 100 - 10 + 5; it owes CHASE, whose move it forwarded,
        // 0.5 * min(10, 5) = 2.5. ESCAPE and AVOID supplied nothing used.
        close(after(0.5), [92.5, 90.0, 90.0, 95.0, 190.0]);
        // No brigade: everyone below FINAL just pays its bid.
        close(after(0.0), [90.0, 90.0, 90.0, 90.0, 190.0]);
    }

    #[test]
    fn restore_is_all_or_nothing() {
        let mut robot = Small::new(robot_params(), 7, Inputs::Needed).unwrap();
        let good = Small::new(robot_params(), 8, Inputs::Needed)
            .unwrap()
            .rules();
        let mut bad = good.clone();
        bad.final_.shape = crate::classifier::Shape::new(5, 1).unwrap();
        let before = robot.rules();
        assert!(robot.restore(&bad).is_err());
        assert_eq!(robot.rules(), before);
        robot.restore(&good).unwrap();
        assert_eq!(robot.rules(), good);
        // Rules of the other inputs do not fit.
        let full = Small::new(robot_params(), 8, Inputs::Full).unwrap().rules();
        assert!(robot.restore(&full).is_err());
    }

    #[test]
    fn node_snapshots_round_trip_and_say_why_they_fail() {
        let robot = Small::new(robot_params(), 5, Inputs::Needed).unwrap();
        let mut buf = [0u8; 4096];
        let len = robot.snapshot_node(Node::Select, &mut buf).unwrap();
        // Sent from where the rules are, in the bytes of a copied RuleBase.
        let copied = postcard::to_allocvec(&robot.rules().select).unwrap();
        assert_eq!(&buf[..len], &copied[..]);
        let mut other = Small::new(robot_params(), 6, Inputs::Needed).unwrap();
        other.restore_node(Node::Select, &buf[..len]).unwrap();
        assert_eq!(other.rules().select, robot.rules().select);
        assert_eq!(
            robot.snapshot_node(Node::Select, &mut buf[..len - 1]),
            Err(Error::Encode)
        );
        assert_eq!(
            other.restore_node(Node::Select, &buf[..len - 1]),
            Err(Error::Decode)
        );
    }

    proptest::proptest! {
        /// Restoring a node from its bytes in place accepts and refuses
        /// exactly what decoding a `RuleBase` and restoring that does, and
        /// leaves the same rules.
        #[test]
        fn restoring_in_place_is_decoding_then_restoring(
            flips in proptest::collection::vec((0usize..4096, 0u8..8), 0..3),
            cut in 0usize..3,
        ) {
            let source = Small::new(robot_params(), 5, Inputs::Needed).unwrap();
            let mut buf = [0u8; 4096];
            let len = source.snapshot_node(Node::Avoid, &mut buf).unwrap();
            let mut bytes = buf[..len].to_vec();
            for (at, bit) in flips {
                bytes[at % len] ^= 1 << bit;
            }
            bytes.truncate(len - cut);
            let mut in_place = Small::new(robot_params(), 6, Inputs::Needed).unwrap();
            let mut staged = in_place.clone();
            let direct = in_place.restore_node(Node::Avoid, &bytes);
            let decoded = match postcard::take_from_bytes::<RuleBase<I16F16, 32>>(&bytes) {
                Ok((rules, [])) => staged.avoid.restore(&rules),
                _ => Err(Error::Decode),
            };
            proptest::prop_assert_eq!(direct, decoded);
            proptest::prop_assert_eq!(in_place.rules(), staged.rules());
        }
    }
}
