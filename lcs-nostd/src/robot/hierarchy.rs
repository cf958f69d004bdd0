//! The paper's distributed classifier system: five classifier systems in
//! three levels that talk only by messages.
//!
//! A cycle runs the paper's steps 0 to 5 in every system, in the order the
//! messages flow ([`CYCLE_ORDER`](super::wiring::CYCLE_ORDER); see
//! [`wiring`](super::wiring) for the lists):
//!
//! 1. the detectors post the environment message; `CHASE` and `ESCAPE` match
//!    it and their winners post their proposals (level 1);
//! 2. `SELECT` matches the two proposals and the emergency and lost bits and
//!    its winner posts the intended move (level 2), typically by passing one
//!    proposal through;
//! 3. `AVOID` matches the obstacle ring and the intended move (raw wiring:
//!    both verbatim, its winner posts a move) or the ring facing the
//!    intended move (engineered wiring: its winner posts a turn of the
//!    intended move), the way around an obstacle ahead (a basic behaviour,
//!    level 1, but it reads the intended move, so it runs after `SELECT`);
//! 4. `FINAL` matches the intended move, `AVOID`'s move and the obstacle
//!    ring (raw) or whether the intended direction is blocked (engineered),
//!    and its winner posts the action (level 3);
//! 5. the effectors decode `FINAL`'s message.
//!
//! Each system's list is built anew every cycle (the new list replaces the
//! old; under [`Params::memory`] a coordinator's also holds its own post of
//! the cycle before), and no code chooses between proposals: every choice
//! is a rule's.
//!
//! [`Controller::settle`] runs the bucket brigade top-down
//! ([`SETTLE_ORDER`](super::wiring::SETTLE_ORDER)): the trainer's
//! reward enters where it is given, then each learning winner pays its bid to
//! the suppliers of the messages it matched (`FINAL` to `SELECT` or `AVOID`,
//! `AVOID` to `SELECT` under the raw wiring, `SELECT` to `CHASE` or
//! `ESCAPE`; under [`Params::memory`] also a coordinator's winners of the
//! cycle before); environment messages have no supplier, and a frozen
//! system neither pays nor is paid. What a winner pays is
//! [`Params::brigade`]'s rule.
//!
//! ```
//! use lcs_nostd::robot::{robot_params, Controller, Direction, Hierarchy, Inputs, Node, NodeMap, Percept, Plan, Wiring};
//! use lcs_nostd::{Strength, I16F16};
//!
//! let mut robot: Hierarchy<I16F16, 16> =
//!     Hierarchy::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap();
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
//! let mut rewards = NodeMap::splat(I16F16::ZERO);
//! rewards[Node::Final] = I16F16::from_f32(100.0);
//! robot.settle(&rewards);
//! ```

use super::controller::{Controller, Inputs, Plan, Trace, Wiring};
use super::node::{Node, NodeMap, NodeSet, NODES};
use super::percept::{Move, Percept, MOVE_BITS};
use super::wiring::{self, Suppliers};
use super::xcs_node::{XcsNode, XcsPayoff};
use crate::classifier::RuleBase;
use crate::error::Error;
use crate::message::{Message, MessageList};
use crate::params::Params;
use crate::strength::{Arith, Strength};
use crate::system::{ClassifierSystem, Decision, Mode, Stats};
use crate::xcs::XcsParams;

/// Rules each of the five systems holds. Measured over seeds 1-10 with the
/// level-1 views of `Inputs::Needed`, 32 trains the robot as well as 48
/// (frozen ratio 0.999 against 0.994; seeds 11-20: 0.993 against 0.999) in
/// two thirds of the memory and of the cycle. Reading the whole detector
/// message (`Inputs::Full`) needs more: 0.85 at 32, 0.97 at 48, so a
/// hierarchy for it takes larger capacities. One size keeps one copy of the
/// engine's code in flash.
pub const RULES_PER_SYSTEM: usize = 32;

/// Macro-classifier slots of each XCS node of an [`XcsHierarchy`]: the
/// host's, and the device's that holds one (`firmware-stub`'s feature
/// `xcs`), so that both decide alike.
pub const XCS_SLOTS: usize = 2000;

/// The most nodes XCS may run in an [`XcsHierarchy`]: all five.
pub const XCS_NODES: usize = NODES;

/// The hierarchy with up to [`XCS_NODES`] nodes on Wilson's XCS, each of
/// [`XCS_SLOTS`] slots (440 KB with `I16F16` strengths, 645 KB with
/// `f64`).
pub type XcsHierarchy<S> = Hierarchy<S, RULES_PER_SYSTEM, XCS_SLOTS, XCS_NODES>;

/// The five-system hierarchy, `N` classifiers a system; by default the
/// robot's [`RULES_PER_SYSTEM`], so `Hierarchy<S>` is the shipped controller.
/// One capacity for every node keeps one copy of the engine's code in flash.
///
/// Up to `K` nodes (none by default) may run Wilson's XCS instead, each
/// with `X` macro-classifier slots ([`Hierarchy::use_xcs`]).
#[derive(Clone, Debug)]
pub struct Hierarchy<
    S: Strength,
    const N: usize = RULES_PER_SYSTEM,
    const X: usize = 0,
    const K: usize = 0,
> {
    systems: NodeMap<ClassifierSystem<S, N>>,
    /// The learners of the nodes XCS runs, the first `xcs_running` in node
    /// order; their classifier systems stay, unused. An array, so that
    /// `K = 0` takes no byte; vacant learners, so that a vacant hierarchy
    /// is all zero bytes.
    xcs: [XcsNode<S, X>; K],
    xcs_running: u8,
    inputs: Inputs,
    wiring: Wiring,
    /// Who supplied each entry of every system's list of the last cycle:
    /// all the brigade needs of the lists.
    suppliers: NodeMap<Suppliers>,
    /// Each coordinator's post of the last cycle, its move message's bits
    /// (0, the zero move, at an episode's start): the internal state its
    /// list holds under [`Params::memory`].
    memory: NodeMap<u8>,
    /// Under [`Params::memory`], the winners of `SELECT`'s and `FINAL`'s
    /// last settled learning cycle (bit `i` for index `i`), whom the
    /// brigade pays for the post of theirs the next cycle's list holds;
    /// cleared when the next cycle does not learn or covers (a cover may
    /// take a winner's slot), and when a cycle was left unsettled.
    previous: [u64; 2],
    learned: NodeSet,
}

/// The slot of `node` in [`Hierarchy`]'s previous winners, for the
/// coordinators that remember ([`wiring::remembers`]).
fn coordinator_slot(node: Node) -> Option<usize> {
    wiring::remembers(node).then_some(usize::from(node == Node::Final))
}

/// `indices` as a bit mask (those below 64; a hierarchy with memory holds
/// at most 64 rules a system).
fn slots_of(indices: &[u16]) -> u64 {
    indices
        .iter()
        .filter(|&&i| i < 64)
        .fold(0, |mask, &i| mask | 1 << i)
}

/// The rule bases of a [`Hierarchy`], for snapshots; by default of the
/// robot's capacity, as [`Hierarchy`]. Its bytes are the five rule bases
/// in node order.
pub type HierarchyRules<S, const N: usize = RULES_PER_SYSTEM> = NodeMap<RuleBase<S, N>>;

impl<S: Strength, const N: usize> NodeMap<RuleBase<S, N>> {
    /// Each system's mean specificity (0 = all `#`, 1 = none).
    pub fn specificity(&self) -> NodeMap<f32> {
        self.each_ref().map(RuleBase::mean_specificity)
    }

    /// The inputs the level-1 shapes were built for.
    pub fn inputs(&self) -> Option<Inputs> {
        wiring::inputs_for(Node::Chase, self[Node::Chase].shape)
    }

    /// The wiring the shapes were built for (`AVOID`'s tells it), when
    /// `FINAL`'s shape agrees.
    pub fn wiring(&self) -> Option<Wiring> {
        let wiring = wiring::wiring_for(Node::Avoid, self[Node::Avoid].shape)?;
        (wiring::wiring_for(Node::Final, self[Node::Final].shape) == Some(wiring)).then_some(wiring)
    }
}

fn node_seed(seed: u64, node: Node) -> u64 {
    seed.wrapping_mul(8).wrapping_add(node.index() as u64)
}

/// Writes what `node` decided into `trace`.
fn record<S: Strength>(
    trace: &mut Trace,
    node: Node,
    decision: &Decision<S>,
    posted: Move,
    greedy: Option<Move>,
) {
    trace.posted[node] = Some(posted);
    trace.greedy[node] = greedy;
    trace.winners[node] = decision.winner;
}

/// The move a system's message names (every system posts one).
fn as_move(message: Message) -> Move {
    Move::from_message(message).unwrap_or_default()
}

fn mode(learning: bool) -> Mode {
    if learning {
        Mode::Explore
    } else {
        Mode::Exploit
    }
}

/// Room for a [`Hierarchy`] of `N` classifiers per system (by default the
/// robot's) in a static, all zero bytes, so it lands in `.bss` and costs no
/// flash; [`HierarchySlot::start`] builds the hierarchy in it, in place. On
/// a microcontroller whose RAM holds the hierarchy once (16 KiB on the
/// micro:bit), [`Hierarchy::new`], which returns it by value, would need a
/// second copy on the stack.
///
/// ```
/// use lcs_nostd::robot::{robot_params, HierarchySlot, Inputs, Node, Wiring};
/// use lcs_nostd::I16F16;
///
/// static mut SLOT: HierarchySlot<I16F16> = HierarchySlot::new();
/// # fn main() -> Result<(), lcs_nostd::Error> {
/// // A firmware takes the one reference to SLOT once, at boot.
/// let slot = unsafe { &mut *core::ptr::addr_of_mut!(SLOT) };
/// let robot = slot.start(robot_params(), 1, Inputs::Needed, Wiring::Raw)?;
/// assert_eq!(robot.rules()[Node::Chase].classifiers.len(), 32);
/// # Ok(())
/// # }
/// ```
///
/// `X` and `K` size the XCS nodes as [`Hierarchy`]'s do (none by default):
/// an [`XcsHierarchy`]'s slot is `HierarchySlot<S, RULES_PER_SYSTEM,
/// XCS_SLOTS, XCS_NODES>`.
#[derive(Debug)]
pub struct HierarchySlot<
    S: Strength,
    const N: usize = RULES_PER_SYSTEM,
    const X: usize = 0,
    const K: usize = 0,
> {
    hierarchy: Hierarchy<S, N, X, K>,
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> HierarchySlot<S, N, X, K> {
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
        wiring: Wiring,
    ) -> Result<&mut Hierarchy<S, N, X, K>, Error> {
        self.hierarchy.reset(params, seed, inputs, wiring)?;
        Ok(&mut self.hierarchy)
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Default
    for HierarchySlot<S, N, X, K>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Hierarchy<S, N, X, K> {
    /// Five systems with random populations, level 1 reading `inputs`, the
    /// lists wired by `wiring`; node `i` is seeded `seed * 8 + i`.
    ///
    /// # Errors
    ///
    /// [`Error::Param`] for parameters out of range or not representable
    /// in `S` ([`Params::validate_for`]).
    pub fn new(params: Params, seed: u64, inputs: Inputs, wiring: Wiring) -> Result<Self, Error> {
        let mut hierarchy = Self::vacant();
        hierarchy.reset(params, seed, inputs, wiring)?;
        Ok(hierarchy)
    }

    /// Five vacant systems, all zero bytes: what a device's static or a
    /// [`HierarchySlot`] holds until [`Hierarchy::reset`].
    pub(crate) const fn vacant() -> Self {
        Self {
            systems: NodeMap::new([const { ClassifierSystem::vacant() }; NODES]),
            xcs: [const { XcsNode::vacant() }; K],
            xcs_running: 0,
            inputs: Inputs::Needed,
            wiring: Wiring::Raw,
            suppliers: NodeMap::splat(Suppliers::NONE),
            memory: NodeMap::splat(0),
            previous: [0; 2],
            learned: NodeSet::EMPTY,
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
    pub fn reset(
        &mut self,
        params: Params,
        seed: u64,
        inputs: Inputs,
        wiring: Wiring,
    ) -> Result<(), Error> {
        params.validate_for::<S>()?;
        // The previous winners are a 64-bit mask.
        if params.memory && N > 64 {
            return Err(Error::Capacity);
        }
        let shapes = wiring::shapes(inputs, wiring)?;
        for (node, system) in self.systems.iter_mut() {
            system.reset(shapes[node], params, node_seed(seed, node))?;
        }
        self.xcs_running = 0;
        self.inputs = inputs;
        self.wiring = wiring;
        self.suppliers = NodeMap::default();
        self.memory = NodeMap::splat(0);
        self.previous = [0; 2];
        self.learned = NodeSet::EMPTY;
        Ok(())
    }

    /// Runs `nodes` on Wilson's XCS from now on, each an empty learner of
    /// `params` reading its node's list as it is laid out now (see
    /// [`XcsNode`]), with [`PassThrough`](super::PassThrough) actions where
    /// they apply when `pass_through`; node `i`'s is seeded as its
    /// classifier system is. The
    /// other nodes, and the classifier systems of these, stay as they are.
    /// Snapshots ([`Hierarchy::rules`]) hold the classifier systems only.
    /// [`Hierarchy::use_xcs_with`] gives each node its own parameters.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] for more than `K` nodes, [`Error::Xcs`] for what
    /// [`XcsNode::new`] refuses; the hierarchy is then unchanged.
    pub fn use_xcs(
        &mut self,
        nodes: NodeSet,
        params: XcsParams,
        pass_through: bool,
        seed: u64,
    ) -> Result<(), Error> {
        self.use_xcs_with(nodes, |_| params, pass_through, seed)
    }

    /// [`Hierarchy::use_xcs`] with `params(node)` at each node: a node's
    /// best `P#`, say, depends on how wide its list is and how general its
    /// answers are.
    ///
    /// # Errors
    ///
    /// As [`Hierarchy::use_xcs`].
    pub fn use_xcs_with(
        &mut self,
        nodes: NodeSet,
        params: impl Fn(Node) -> XcsParams,
        pass_through: bool,
        seed: u64,
    ) -> Result<(), Error> {
        let layout = (self.inputs, self.wiring, self.params().memory, pass_through);
        Self::check_xcs(nodes, &params, layout)?;
        let start = |node| (layout, params(node), node_seed(seed, node));
        // Each starts in place, in its slot.
        self.xcs_running = 0;
        for (slot, node) in self.xcs.iter_mut().zip(nodes.iter()) {
            slot.restart(node, start(node))?;
            self.xcs_running += 1;
        }
        self.learned = NodeSet::EMPTY;
        Ok(())
    }

    /// What [`Hierarchy::use_xcs_with`] refuses for a hierarchy whose lists
    /// `layout` lays out (inputs, wiring, [`Params::memory`], pass-through),
    /// checked without one: a device checks a configuration before it
    /// changes its hierarchy.
    ///
    /// # Errors
    ///
    /// As [`Hierarchy::use_xcs`].
    pub fn check_xcs(
        nodes: NodeSet,
        params: &impl Fn(Node) -> XcsParams,
        layout: (Inputs, Wiring, bool, bool),
    ) -> Result<(), Error> {
        if nodes.iter().count() > K {
            return Err(Error::Capacity);
        }
        nodes
            .iter()
            .try_for_each(|node| XcsNode::<S, X>::check(node, &(layout, params(node), 0)))
    }

    /// Replaces the population of the XCS learner that runs `node` (as
    /// [`Xcs::restore`](crate::xcs::Xcs::restore) does).
    ///
    /// # Errors
    ///
    /// [`Error::ShapeMismatch`] when XCS does not run `node`,
    /// [`Error::Xcs`] for a population the learner refuses; it then keeps
    /// its own.
    pub fn restore_xcs(
        &mut self,
        node: Node,
        classifiers: &[crate::xcs::XcsClassifier<S>],
    ) -> Result<(), Error> {
        self.learned = NodeSet::EMPTY;
        let learner = self.xcs_of(node).ok_or(Error::ShapeMismatch)?;
        learner.restore(classifiers)
    }

    /// Every XCS node learns from `payoff` from now on
    /// ([`XcsPayoff::Verdict`] after [`Hierarchy::use_xcs`]).
    pub fn xcs_payoff(&mut self, payoff: XcsPayoff) {
        for learner in self.xcs_running_mut() {
            learner.set_payoff(payoff);
        }
    }

    /// The nodes XCS runs.
    pub fn xcs_node_set(&self) -> NodeSet {
        self.xcs_nodes().map(XcsNode::node).collect()
    }

    /// The nodes XCS runs, and their learners, in node order.
    pub fn xcs_nodes(&self) -> impl Iterator<Item = &XcsNode<S, X>> {
        self.xcs.iter().take(usize::from(self.xcs_running))
    }

    /// The XCS learner that runs `node`, if XCS runs it.
    pub fn xcs_node(&self, node: Node) -> Option<&XcsNode<S, X>> {
        self.xcs_nodes().find(|x| x.node() == node)
    }

    /// The learners of the nodes XCS runs.
    fn xcs_running_mut(&mut self) -> impl Iterator<Item = &mut XcsNode<S, X>> {
        self.xcs.iter_mut().take(usize::from(self.xcs_running))
    }

    /// One cycle of `node` on `list`: its XCS learner's, or its classifier
    /// system's.
    fn cycle(
        &mut self,
        node: Node,
        list: &[Message],
        learning: bool,
    ) -> Result<Decision<S>, Error> {
        match self.xcs_of(node) {
            Some(learner) => learner.cycle(list, learning),
            None => self.systems[node].cycle(list, mode(learning)),
        }
    }

    /// `node`'s XCS learner, if XCS runs it.
    fn xcs_of(&mut self, node: Node) -> Option<&mut XcsNode<S, X>> {
        // An empty array (`K = 0`, the shipped controller's) folds it away.
        self.xcs_running_mut().find(|x| x.node() == node)
    }

    /// The parameters every node runs on ([`Hierarchy::reset`] gives all
    /// five the same).
    pub fn params(&self) -> &Params {
        self.systems[Node::Final].params()
    }

    /// What level 1 reads.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// How the lists are wired.
    pub fn wiring(&self) -> Wiring {
        self.wiring
    }

    /// Restarts every system's random stream as [`Hierarchy::new`] would for
    /// `seed`, and each XCS node's as [`Hierarchy::use_xcs`] would, keeping
    /// the rules.
    pub fn reseed(&mut self, seed: u64) {
        for (node, system) in self.systems.iter_mut() {
            system.reseed(node_seed(seed, node));
        }
        for learner in self.xcs_running_mut() {
            learner.reseed(node_seed(seed, learner.node()));
        }
        self.memory = NodeMap::splat(0);
        self.previous = [0; 2];
        self.learned = NodeSet::EMPTY;
    }

    /// Copies of the five rule bases.
    pub fn rules(&self) -> HierarchyRules<S, N> {
        self.systems.each_ref().map(ClassifierSystem::snapshot)
    }

    /// Restores all five rule bases, or none: each is checked before any is
    /// swapped in. XCS nodes keep their learners (a rule base restored to
    /// one is its unused classifier system's).
    ///
    /// # Errors
    ///
    /// The first refusal of [`ClassifierSystem::restore`], in node order: a
    /// rule base of another shape ([`Error::ShapeMismatch`]), a classifier
    /// that does not fit it, or a strength that is not finite
    /// ([`Error::NotFinite`]).
    pub fn restore(&mut self, rules: &HierarchyRules<S, N>) -> Result<(), Error> {
        let mut staged = self.clone();
        for (node, system) in staged.systems.iter_mut() {
            system.restore(&rules[node])?;
        }
        staged.learned = NodeSet::EMPTY;
        staged.memory = NodeMap::splat(0);
        staged.previous = [0; 2];
        *self = staged;
        Ok(())
    }

    /// Serialises `node`'s rule base (postcard) into `buf`; returns its length.
    ///
    /// # Errors
    ///
    /// [`Error::Encode`] when the rule base does not fit in `buf`.
    pub fn snapshot_node(&self, node: Node, buf: &mut [u8]) -> Result<usize, Error> {
        postcard::to_slice(&self.systems[node].rules_view(), buf)
            .map(|b| b.len())
            .map_err(|_| Error::Encode)
    }

    /// Restores `node`'s rule base from postcard `bytes`; on any error the
    /// old rules stay. For a node XCS runs, the rule base is its unused
    /// classifier system's.
    ///
    /// # Errors
    ///
    /// [`Error::Decode`] for bytes that are not exactly one rule base of
    /// the node's capacity, then what [`ClassifierSystem::restore`] refuses.
    pub fn restore_node(&mut self, node: Node, bytes: &[u8]) -> Result<(), Error> {
        self.learned = NodeSet::EMPTY;
        self.memory = NodeMap::splat(0);
        self.previous = [0; 2];
        self.systems[node].restore_bytes(bytes)
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Hierarchy<S, N, X, K> {
    /// `listed`, `node`'s list, with its own previous post under `MEMORY`.
    fn remembered<const MEMORY: bool>(
        &self,
        listed: (MessageList<{ wiring::MAX_LIST }>, Suppliers),
        node: Node,
    ) -> (MessageList<{ wiring::MAX_LIST }>, Suppliers) {
        if MEMORY {
            let previous = Message::raw(u32::from(self.memory[node]), MOVE_BITS);
            wiring::remembering(listed, node, previous)
        } else {
            listed
        }
    }

    /// Under `MEMORY`, forgets coordinator `node`'s previous winners when
    /// its cycle did not learn or covered (a cover may take their slots).
    fn forget_previous<const MEMORY: bool>(
        &mut self,
        node: Node,
        learned: bool,
        decision: &Decision<S>,
    ) {
        if MEMORY && (!learned || decision.covered) {
            if let Some(k) = coordinator_slot(node) {
                self.previous[k] = 0;
            }
        }
    }

    /// [`Controller::decide`], the coordinators reading their own previous
    /// posts when `MEMORY` ([`Params::memory`]).
    fn run<const MEMORY: bool>(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error> {
        if MEMORY && !self.learned.is_empty() {
            // The last cycle was never settled: its winners were not
            // recorded, and the systems settle it with no income now.
            self.previous = [0; 2];
        }
        let mut trace = Trace {
            learned: plan.learning,
            ..Trace::default()
        };
        // The wiring's pipeline, in `wiring::CYCLE_ORDER`, each list built
        // from the posts before it. Named steps, not a loop over the order:
        // the loop costs a frozen cycle 400 instructions more on the M4F
        // (2,779 against 2,380, measured), past the target's 2,500.
        let learn = |node: Node| plan.learning.contains(node);
        let (inputs, wiring) = (self.inputs, self.wiring);
        let level_1 = |node: Node, posted: &NodeMap<Option<Move>>| {
            (wiring::list(node, percept, inputs, wiring, posted).0, node)
        };

        let (list, node) = level_1(Node::Chase, &trace.posted);
        let chase = self.cycle(node, list.as_slice(), learn(node))?;
        let chase_move = as_move(chase.action);
        record(
            &mut trace,
            node,
            &chase,
            chase_move,
            chase.greedy.map(as_move),
        );

        let (list, node) = level_1(Node::Escape, &trace.posted);
        let escape = self.cycle(node, list.as_slice(), learn(node))?;
        let escape_move = as_move(escape.action);
        record(
            &mut trace,
            node,
            &escape,
            escape_move,
            escape.greedy.map(as_move),
        );

        let node = Node::Select;
        let listed = wiring::select_list(percept, chase_move, escape_move);
        let (list, suppliers) = self.remembered::<MEMORY>(listed, node);
        let select = self.cycle(node, list.as_slice(), learn(node))?;
        self.suppliers[node] = suppliers;
        self.forget_previous::<MEMORY>(node, learn(node), &select);
        let intended = as_move(select.action);
        record(
            &mut trace,
            node,
            &select,
            intended,
            select.greedy.map(as_move),
        );

        // The wirings differ here: AVOID's list and what its action means,
        // and FINAL's list.
        let node = Node::Avoid;
        let (list, suppliers) = wiring::avoid_list(percept, self.inputs, self.wiring, intended);
        let avoid = self.cycle(node, list.as_slice(), learn(node))?;
        self.suppliers[node] = suppliers;
        let (around, greedy) = match self.wiring {
            Wiring::Raw => (as_move(avoid.action), avoid.greedy.map(as_move)),
            Wiring::Engineered => (
                wiring::avoid_move(avoid.action, intended),
                avoid.greedy.map(|turn| wiring::avoid_move(turn, intended)),
            ),
        };
        record(&mut trace, node, &avoid, around, greedy);

        let node = Node::Final;
        let listed = wiring::final_list_for(self.wiring, percept, intended, around);
        let (list, suppliers) = self.remembered::<MEMORY>(listed, node);
        let last = self.cycle(node, list.as_slice(), learn(node))?;
        self.suppliers[node] = suppliers;
        self.forget_previous::<MEMORY>(node, learn(node), &last);
        record(
            &mut trace,
            node,
            &last,
            as_move(last.action),
            last.greedy.map(as_move),
        );
        trace.action = trace.posted[Node::Final].unwrap_or_default();
        if MEMORY {
            for node in [Node::Select, Node::Final] {
                let posted = trace.posted[node].unwrap_or_default();
                self.memory[node] = posted.to_message().bits() as u8;
            }
        }
        self.learned = plan.learning;
        Ok(trace)
    }
}

impl<S: Strength, const N: usize, const X: usize, const K: usize> Controller<S>
    for Hierarchy<S, N, X, K>
{
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error> {
        // Two copies, so the shipped controller's cycle (no memory) has no
        // branch on it: one copy with the branches took a frozen cycle
        // 3,123 instructions on the M4F, two take 3,036 (measured).
        if self.params().memory {
            self.run::<true>(percept, plan)
        } else {
            self.run::<false>(percept, plan)
        }
    }

    fn settle(&mut self, rewards: &NodeMap<S>) {
        let learned = core::mem::take(&mut self.learned);
        let mut owed = NodeMap::splat(S::ZERO);
        // Per supplier, whether a learning consumer that used its message
        // earned anything this cycle: an XCS node's verdict where the
        // trainer gives it none. Kept only with XCS nodes (`K > 0`).
        let mut consumers_earned: NodeMap<Option<bool>> = NodeMap::splat(None);
        for node in wiring::SETTLE_ORDER {
            // Income: the node's reward plus what its consumers, settled
            // before it, owe it. The bid shares it owes go to the suppliers
            // of its list's entries that learn (detectors supply nothing).
            let income = [rewards[node], owed[node]];
            let suppliers = self.suppliers[node];
            let earned = K > 0 && income[0].add(income[1], &mut Arith::default()) > S::ZERO;
            let verdict = if rewards[node] != S::ZERO {
                Some(rewards[node] > S::ZERO)
            } else {
                consumers_earned[node]
            };
            let mut used_by = |supplier: Node| {
                let seen = &mut consumers_earned[supplier];
                *seen = Some(seen.unwrap_or(false) || earned);
            };
            let discount = self.systems[node].discount();
            if let Some(learner) = self.xcs_of(node) {
                // The income's sum, taken once: a multi-step node learns from it.
                let (settled, summed) = match learner.payoff() {
                    XcsPayoff::Verdict => (learner.settle(verdict), None),
                    XcsPayoff::Return => {
                        let sum = income[0].add(income[1], learner.arith_mut());
                        (learner.settle_return(sum), Some(sum))
                    }
                };
                let Some(used) = settled else {
                    continue;
                };
                let used = used & suppliers.mask();
                // Its own previous post is input only: an XCS node takes
                // no payment.
                let paid: heapless::Vec<Node, { wiring::MAX_LIST }> = (0..wiring::MAX_LIST)
                    .filter(|i| used >> i & 1 == 1)
                    .filter_map(|i| {
                        suppliers
                            .get(i)
                            .filter(|&s| s != node && learned.contains(s))
                    })
                    .collect();
                // Nothing computed for no one (modular shaping): the
                // counters stay those of the node's own learning.
                if paid.is_empty() {
                    continue;
                }
                let sum = summed.unwrap_or_else(|| income[0].add(income[1], learner.arith_mut()));
                let each = learner.pass_on(sum, discount).div_count(used.count_ones());
                for supplier in paid {
                    owed[supplier] = owed[supplier].add(each, learner.arith_mut());
                    used_by(supplier);
                }
                continue;
            }
            // What the node owes itself: its winners of the cycle before,
            // for the post of theirs its list held (internal state), paid
            // before the GA can take their slots.
            let own = core::cell::Cell::new(S::ZERO);
            let slot = coordinator_slot(node);
            let previous = slot.map_or(0, |k| self.previous[k]);
            self.systems[node].settle_then(
                &income,
                suppliers.mask(),
                |index, amount, arith| match suppliers.get(index).filter(|&s| learned.contains(s)) {
                    Some(supplier) if supplier == node => own.set(own.get().add(amount, arith)),
                    Some(supplier) => {
                        owed[supplier] = owed[supplier].add(amount, arith);
                        if K > 0 {
                            used_by(supplier);
                        }
                    }
                    None => {}
                },
                |system| system.pay_slots(previous, own.get()),
            );
            if let Some(k) = slot.filter(|_| self.params().memory) {
                self.previous[k] = slots_of(self.systems[node].winners());
            }
        }
    }

    fn end_episode(&mut self) {
        for (_, system) in self.systems.iter_mut() {
            system.end_episode();
        }
        for learner in self.xcs_running_mut() {
            learner.end_episode();
        }
        self.memory = NodeMap::splat(0);
        self.previous = [0; 2];
        self.learned = NodeSet::EMPTY;
    }

    fn stats(&self) -> NodeMap<Stats> {
        let mut stats = self.systems.each_ref().map(ClassifierSystem::stats);
        for learner in self.xcs_nodes() {
            stats[learner.node()] = learner.stats();
        }
        stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{robot_params, Direction, Move};
    use fixed::types::I16F16;

    type Small = Hierarchy<I16F16, 32>;

    /// Holistic training rewards only `FINAL`. An XCS node below it is
    /// judged by the brigade: right when `FINAL` forwarded its move and was
    /// rewarded, wrong when `FINAL` forwarded it and was penalised, and not
    /// at all when `FINAL` forwarded `SELECT`'s move instead.
    #[test]
    fn an_xcs_supplier_is_judged_by_whether_its_consumer_earned() {
        type Judged = Hierarchy<I16F16, 32, 1024, 2>;
        let mut robot = Judged::new(robot_params(), 4, Inputs::Needed, Wiring::Raw).unwrap();
        // Nothing deleted or subsumed: a classifier keeps its slot, so the
        // slots before and after a cycle compare one to one.
        let params = XcsParams {
            max_population: 1024,
            ga_subsumption: false,
            as_subsumption: false,
            ..XcsParams::DEFAULT
        };
        robot
            .use_xcs(NodeSet::of(&[Node::Avoid, Node::Final]), params, true, 4)
            .unwrap();
        let avoid = |robot: &Judged| -> Vec<(u32, I16F16)> {
            let learner = robot.xcs_node(Node::Avoid).unwrap();
            learner
                .learner()
                .classifiers()
                .iter()
                .map(|c| (c.experience, c.prediction))
                .collect()
        };
        let (mut right, mut wrong, mut unjudged) = (0, 0, 0);
        for step in 0..600u32 {
            // Two rings: few inputs, so the populations stay under their bound.
            let p = percept(false, false, [0, 0b0001_0100][step as usize % 2]);
            let trace = robot.decide(&p, &Plan::learning(&Node::ALL)).unwrap();
            let (select, around) = (trace.posted[Node::Select], trace.posted[Node::Avoid]);
            let reward = if step % 3 == 0 { 100.0 } else { -100.0 };
            let before = avoid(&robot);
            let winner = usize::from(trace.winners[Node::Select].unwrap());
            let strength =
                |robot: &Judged| robot.rules()[Node::Select].classifiers[winner].strength;
            let select_before = strength(&robot);
            let ga_runs = |robot: &Judged| robot.stats()[Node::Select].ga_runs;
            let runs_before = ga_runs(&robot);
            robot.settle(&final_reward(reward));
            let after = avoid(&robot);
            // XCS consumers pass on what they earned: `SELECT`'s winner is
            // paid more than its bid after a rewarded move, whichever of
            // `FINAL` (forwarding its move) or `AVOID` (reading it, and
            // forwarded) passed it on, and nothing after a penalised one.
            // (Unless the GA, run after the payments, replaced the winner.)
            if ga_runs(&robot) == runs_before {
                assert_eq!(
                    strength(&robot) > select_before,
                    reward > 0.0,
                    "step {step}"
                );
            }
            if select == around {
                continue; // which one FINAL forwarded cannot be told
            }
            // An action set takes one update: its members gain experience.
            let updated: Vec<_> = after
                .iter()
                .zip(before.iter().chain(core::iter::repeat(&(0, I16F16::ZERO))))
                .filter(|(a, b)| a.0 > b.0)
                .collect();
            if Some(trace.action) == around {
                assert!(
                    !updated.is_empty(),
                    "step {step}: AVOID forwarded, not judged"
                );
                // Towards the payoff when FINAL earned, towards 0 when not.
                for (a, b) in &updated {
                    if b.0 > 0 {
                        assert!((a.1 >= b.1) == (reward > 0.0) || a.1 == b.1, "step {step}");
                    }
                }
                if reward > 0.0 {
                    right += 1;
                } else {
                    wrong += 1;
                }
            } else {
                assert!(
                    updated.is_empty(),
                    "step {step}: AVOID judged, not forwarded"
                );
                unjudged += 1;
            }
        }
        assert!(
            right > 10 && wrong > 10 && unjudged > 10,
            "{right} {wrong} {unjudged}"
        );
        for learner in robot.xcs_nodes() {
            assert_eq!(learner.learner().stats().deletions, 0);
        }
    }

    #[test]
    fn a_slot_starts_what_new_returns_and_a_refused_start_keeps_it() {
        let mut slot: HierarchySlot<I16F16, 8> = HierarchySlot::new();
        let expected = Hierarchy::<I16F16, 8>::new(robot_params(), 3, Inputs::Needed, Wiring::Raw)
            .unwrap()
            .rules();
        let robot = slot
            .start(robot_params(), 3, Inputs::Needed, Wiring::Raw)
            .unwrap();
        assert_eq!(robot.rules(), expected);
        let refused = Params {
            bid_coefficient: -1.0,
            ..robot_params()
        };
        assert!(slot.start(refused, 4, Inputs::Needed, Wiring::Raw).is_err());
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

    fn final_reward(value: f32) -> NodeMap<I16F16> {
        let mut rewards = NodeMap::splat(I16F16::ZERO);
        rewards[Node::Final] = I16F16::from_f32(value);
        rewards
    }

    #[test]
    fn reset_in_place_is_new_and_refuses_bad_params_unchanged() {
        let params = Params {
            bid_tax: 0.3,
            ..robot_params()
        };
        let mut robot = Small::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap();
        let plan = Plan::learning(&Node::ALL);
        robot.decide(&percept(false, true, 0b101), &plan).unwrap();
        robot.reset(params, 9, Inputs::Full, Wiring::Raw).unwrap();
        let fresh = Small::new(params, 9, Inputs::Full, Wiring::Raw).unwrap();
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
        assert!(robot.reset(bad, 3, Inputs::Needed, Wiring::Raw).is_err());
        assert_eq!(robot.rules(), before);
        assert_eq!(robot.inputs(), Inputs::Full);
        assert_eq!(before.inputs(), Some(Inputs::Full));
        assert_eq!(before.wiring(), Some(Wiring::Raw));
    }

    #[test]
    fn frozen_plan_changes_no_rule() {
        let mut robot = Small::new(robot_params(), 3, Inputs::Needed, Wiring::Raw).unwrap();
        let before = robot.rules();
        for i in 0..200u8 {
            let trace = robot
                .decide(&percept(i % 3 == 0, i % 2 == 0, i), &Plan::FROZEN)
                .unwrap();
            assert_eq!(trace.learned, NodeSet::EMPTY);
            robot.settle(&NodeMap::splat(I16F16::from_f32(100.0)));
        }
        assert_eq!(robot.rules(), before);
    }

    #[test]
    fn only_learning_nodes_change() {
        let mut robot = Small::new(robot_params(), 4, Inputs::Needed, Wiring::Raw).unwrap();
        let before = robot.rules();
        for i in 0..=255u8 {
            let trace = robot
                .decide(
                    &percept(false, i % 2 == 0, i),
                    &Plan::learning(&[Node::Chase]),
                )
                .unwrap();
            assert_eq!(trace.learned, NodeSet::of(&[Node::Chase]));
            robot.settle(&NodeMap::splat(I16F16::from_f32(100.0)));
        }
        let after = robot.rules();
        for node in Node::ALL {
            let changed = after[node] != before[node];
            assert_eq!(changed, node == Node::Chase, "{node:?}");
        }
    }

    #[test]
    fn every_system_posts_and_the_action_is_finals_message() {
        for wiring in Wiring::ALL {
            every_system_posts_under(wiring);
        }
    }

    fn every_system_posts_under(wiring: Wiring) {
        let mut robot = Small::new(robot_params(), 6, Inputs::Needed, wiring).unwrap();
        for i in 0..200u8 {
            let plan = if i % 2 == 0 {
                Plan::FROZEN
            } else {
                Plan::learning(&Node::ALL)
            };
            let trace = robot.decide(&percept(i % 2 == 0, false, i), &plan).unwrap();
            assert!(trace.posted.values().iter().all(Option::is_some));
            assert_eq!(Some(trace.action), trace.posted(Node::Final));
            // The coordinators' suppliers are the systems their lists hold.
            let suppliers = |node: Node| {
                let s = robot.suppliers[node];
                [s.get(0), s.get(1), s.get(2)]
            };
            assert_eq!(
                suppliers(Node::Select),
                [Some(Node::Chase), Some(Node::Escape), None]
            );
            assert_eq!(
                suppliers(Node::Final),
                [Some(Node::Select), Some(Node::Avoid), None]
            );
            let avoid = match wiring {
                Wiring::Raw => [None, Some(Node::Select), None],
                Wiring::Engineered => [None; 3],
            };
            assert_eq!(suppliers(Node::Avoid), avoid);
            robot.settle(&final_reward(100.0));
        }
    }

    /// One cycle worked by hand: one rule per system, the reward only at
    /// `FINAL`. Bids are a tenth of strength (sigma' = 1), no taxes, no noise.
    #[test]
    fn the_brigade_pays_the_suppliers_of_the_final_action() {
        let after = |discount: f32, wiring: Wiring, avoid_reward: f32| {
            let params = crate::robot::hand_worked_params(discount);
            let mut robot = Small::new(params, 8, Inputs::Needed, wiring).unwrap();
            let mut rules = robot.rules();
            let only = |base: &mut RuleBase<I16F16, 32>, text: &str| {
                let rule = crate::Classifier::parse(text, I16F16::from_num(100)).unwrap();
                base.classifiers = heapless::Vec::from_slice(&[rule]).unwrap();
            };
            only(&mut rules[Node::Chase], "#### : ####");
            only(&mut rules[Node::Escape], "### : ###0");
            // Forward CHASE's move (tag 001) when the object is not lost.
            only(&mut rules[Node::Select], "####001 & #0##000 : ####");
            match wiring {
                Wiring::Engineered => {
                    only(&mut rules[Node::Avoid], "######## : 001");
                    // Forward SELECT's move (tag 100) whatever the detectors say.
                    only(&mut rules[Node::Final], "####100 & ####000 : ####");
                }
                Wiring::Raw => {
                    // Post SELECT's move (tag 100), whatever the ring (tag 000).
                    only(&mut rules[Node::Avoid], "####0000100 & ########000 : ####");
                    only(&mut rules[Node::Final], "########100 & ########000 : ####");
                }
            }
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
            let mut rewards = final_reward(100.0);
            rewards[Node::Avoid] = I16F16::from_f32(avoid_reward);
            robot.settle(&rewards);
            let rules = robot.rules();
            rules
                .map(|b| b.classifiers[0].strength.to_f32())
                .into_values()
        };
        let close = |a: [f32; NODES], b: [f32; NODES]| {
            assert!(
                a.iter().zip(b).all(|(x, y)| (x - y).abs() < 0.01),
                "{a:?} {b:?}"
            );
        };
        for wiring in Wiring::ALL {
            // FINAL: 100 - 10 + 100; it owes SELECT 0.5 * min(10, 100) = 5.
            // SELECT: 100 - 10 + 5; it owes CHASE, whose move it forwarded,
            // 0.5 * min(10, 5) = 2.5. ESCAPE and AVOID supplied nothing
            // used, and AVOID, paid nothing, owes SELECT nothing.
            close(after(0.5, wiring, 0.0), [92.5, 90.0, 90.0, 95.0, 190.0]);
            // No brigade: everyone below FINAL just pays its bid.
            close(after(0.0, wiring, 0.0), [90.0, 90.0, 90.0, 90.0, 190.0]);
        }
        // AVOID rewarded too: 100 - 10 + 100. Under the raw wiring it owes
        // SELECT, whose move it matched, 0.5 * min(10, 100) = 5, so SELECT
        // takes 100 - 10 + 10 and owes CHASE 0.5 * min(10, 10) = 5.
        close(
            after(0.5, Wiring::Raw, 100.0),
            [95.0, 90.0, 190.0, 100.0, 190.0],
        );
        close(
            after(0.5, Wiring::Engineered, 100.0),
            [92.5, 90.0, 190.0, 95.0, 190.0],
        );
    }

    /// Three cycles worked by hand with internal state and Holland's
    /// brigade: `FINAL` alone learns, and its two rules read the obstacle
    /// ring and `FINAL`'s own previous action (tag 101), which every cycle's
    /// list holds. Bids are a tenth of strength, no taxes, no noise.
    #[test]
    fn the_brigade_pays_across_cycles_through_the_previous_action() {
        let run = |brigade: crate::params::Brigade| {
            let params = Params {
                brigade,
                memory: true,
                ..crate::robot::hand_worked_params(0.5)
            };
            let mut robot = Small::new(params, 8, Inputs::Needed, Wiring::Raw).unwrap();
            let mut rules = robot.rules();
            let set = |base: &mut RuleBase<I16F16, 32>, texts: &[&str]| {
                base.classifiers = texts
                    .iter()
                    .map(|text| crate::Classifier::parse(text, I16F16::from_num(100)).unwrap())
                    .collect();
            };
            set(&mut rules[Node::Chase], &["#### : ####"]);
            set(&mut rules[Node::Escape], &["### : ###0"]);
            set(&mut rules[Node::Select], &["####001 & #0##000 : ####"]);
            set(
                &mut rules[Node::Avoid],
                &["####0000100 & ########000 : ####"],
            );
            // A: a clear ring; B: a ring all blocked; both read FINAL's
            // previous action (any move, tag 101), the only supplied entry
            // either matches.
            set(
                &mut rules[Node::Final],
                &[
                    "00000000000 & ########101 : ####",
                    "11111111000 & ########101 : ####",
                ],
            );
            robot.restore(&rules).unwrap();
            let plan = Plan::learning(&[Node::Final]);
            let mut strengths = Vec::new();
            for (obstacles, reward) in [(0, 0.0), (0xff, 0.0), (0, 100.0)] {
                let trace = robot
                    .decide(&percept(false, false, obstacles), &plan)
                    .unwrap();
                assert!(trace.winners[Node::Final].is_some());
                robot.settle(&final_reward(reward));
                let finals = robot.rules()[Node::Final].clone();
                strengths.push([0, 1].map(|i| finals.classifiers[i].strength.to_f32()));
            }
            strengths
        };
        let close = |got: Vec<[f32; 2]>, want: [[f32; 2]; 3]| {
            assert!(
                got.iter()
                    .zip(want)
                    .all(|(g, w)| (g[0] - w[0]).abs() < 0.01 && (g[1] - w[1]).abs() < 0.01),
                "{got:?} {want:?}"
            );
        };
        // Holland's brigade pays the posters of every message a winner
        // matched. Cycle 1: A bids 10 -> 90; it owes 0.5 * 10 = 5 to the
        // winners of the cycle before, of which the episode's first has none.
        // Cycle 2: B bids 10 -> 90 and pays A, whose action its list held,
        // 5, though B earned nothing -> A 95. Cycle 3: A bids 9.5 and takes
        // the reward -> 95 - 9.5 + 100 = 185.5, and pays B 4.75 -> 94.75.
        close(
            run(crate::params::Brigade::Bid),
            [[90.0, 100.0], [95.0, 90.0], [185.5, 94.75]],
        );
        // Paying what it earned, a forwarding winner pays only the poster
        // of the message it forwards, here the detectors' ring: nothing
        // crosses a cycle, and A takes 90 - 9 + 100.
        close(
            run(crate::params::Brigade::Earned),
            [[90.0, 100.0], [90.0, 90.0], [181.0, 90.0]],
        );
    }

    /// Under `Params::memory` each coordinator's list ends with its own
    /// previous post, the zero move at an episode's start, tagged as its own.
    #[test]
    fn coordinators_read_their_own_previous_post() {
        let params = Params {
            memory: true,
            ..robot_params()
        };
        let mut robot = Small::new(params, 3, Inputs::Needed, Wiring::Raw).unwrap();
        let plan = Plan::FROZEN;
        let first = robot.decide(&percept(false, false, 0), &plan).unwrap();
        for node in [Node::Select, Node::Final] {
            assert_eq!(robot.suppliers[node].get(3), Some(node));
            assert_eq!(
                robot.memory[node],
                first.posted[node].unwrap().to_message().bits() as u8
            );
        }
        assert_eq!(robot.suppliers[Node::Avoid].get(3), None);
        robot.end_episode();
        assert_eq!(robot.memory, NodeMap::splat(0));
        let plain = Small::new(robot_params(), 3, Inputs::Needed, Wiring::Raw).unwrap();
        assert_eq!(plain.memory, NodeMap::splat(0));
    }

    #[test]
    fn restore_is_all_or_nothing() {
        let mut robot = Small::new(robot_params(), 7, Inputs::Needed, Wiring::Raw).unwrap();
        let good = Small::new(robot_params(), 8, Inputs::Needed, Wiring::Raw)
            .unwrap()
            .rules();
        let mut bad = good.clone();
        bad[Node::Final].shape = crate::classifier::Shape::new(5, 1).unwrap();
        let before = robot.rules();
        assert!(robot.restore(&bad).is_err());
        assert_eq!(robot.rules(), before);
        robot.restore(&good).unwrap();
        assert_eq!(robot.rules(), good);
        // Rules of the other inputs, or of the other wiring, do not fit.
        let full = Small::new(robot_params(), 8, Inputs::Full, Wiring::Raw)
            .unwrap()
            .rules();
        assert!(robot.restore(&full).is_err());
        let engineered = Small::new(robot_params(), 8, Inputs::Needed, Wiring::Engineered)
            .unwrap()
            .rules();
        assert_eq!(robot.restore(&engineered), Err(Error::ShapeMismatch));
        assert_eq!(engineered.wiring(), Some(Wiring::Engineered));
        assert_eq!(good.wiring(), Some(Wiring::Raw));
    }

    #[test]
    fn node_snapshots_round_trip_and_say_why_they_fail() {
        let robot = Small::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
        let mut buf = [0u8; 4096];
        let len = robot.snapshot_node(Node::Select, &mut buf).unwrap();
        // Sent from where the rules are, in the bytes of a copied RuleBase.
        let copied = postcard::to_allocvec(&robot.rules()[Node::Select]).unwrap();
        assert_eq!(&buf[..len], &copied[..]);
        let mut other = Small::new(robot_params(), 6, Inputs::Needed, Wiring::Raw).unwrap();
        other.restore_node(Node::Select, &buf[..len]).unwrap();
        assert_eq!(other.rules()[Node::Select], robot.rules()[Node::Select]);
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
            let source = Small::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
            let mut buf = [0u8; 4096];
            let len = source.snapshot_node(Node::Avoid, &mut buf).unwrap();
            let mut bytes = buf[..len].to_vec();
            for (at, bit) in flips {
                bytes[at % len] ^= 1 << bit;
            }
            bytes.truncate(len - cut);
            let mut in_place = Small::new(robot_params(), 6, Inputs::Needed, Wiring::Raw).unwrap();
            let mut staged = in_place.clone();
            let direct = in_place.restore_node(Node::Avoid, &bytes);
            let decoded = match postcard::take_from_bytes::<RuleBase<I16F16, 32>>(&bytes) {
                Ok((rules, [])) => staged.systems[Node::Avoid].restore(&rules),
                _ => Err(Error::Decode),
            };
            proptest::prop_assert_eq!(direct, decoded);
            proptest::prop_assert_eq!(in_place.rules(), staged.rules());
        }
    }
}
