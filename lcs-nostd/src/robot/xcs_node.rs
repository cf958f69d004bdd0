//! Wilson's XCS standing in for a node's classifier system
//! ([`Hierarchy::use_xcs`](super::Hierarchy::use_xcs)).
//!
//! An XCS node reads the same list the node's classifier system would and
//! posts the same kind of message, with nothing computed on the way:
//!
//! - its input is the list as one bit string, every entry's payload
//!   verbatim in list order (entry `i` at bit `i * payload`), the tags
//!   dropped since an entry's place names its poster;
//! - its action is the message it posts: a message of the node's action
//!   width (a move for `CHASE`, `ESCAPE` and raw `AVOID`, a turn for
//!   engineered `AVOID`), or, at a coordinator, which of the moves on its
//!   list it forwards, as it is (the pass-through of the classifier
//!   systems' coordinators);
//! - a node that posts a move of its own while its list holds another
//!   system's move (raw `AVOID`, which reads `SELECT`'s) has, with
//!   pass-through on ([`Hierarchy::use_xcs`](super::Hierarchy::use_xcs)),
//!   Holland's pass-through by field as well: an action may
//!   take the direction or the speed, or both, as the listed move has it
//!   ([`PassThrough`]). The 16 literal moves stay actions 0-15.
//!
//! It learns as a single-step problem from a verdict on its output: a right
//! one pays [`XCS_PAYOFF`], a wrong one 0, and a cycle with no verdict
//! updates nothing. The verdict is the trainer's, where the trainer gives
//! the node a reward (its sign); otherwise it is the brigade's
//! ([`Hierarchy`](super::Hierarchy)'s `settle`): right when a learning
//! consumer that used the node's message this cycle earned something, wrong
//! when none did, none when no learning consumer used it. So in holistic
//! training, where only `FINAL` is rewarded, an XCS node learns whether its
//! output led to a right move. As a consumer it takes part in the brigade
//! the way a classifier system's winner does: it passes on what it earned
//! this cycle (its reward and what its own consumers paid it, times the
//! discount) to the suppliers of the entries it used (the one it forwarded,
//! or every supplied entry of a list it posts its own move on).
//!
//! Under [`XcsPayoff::Return`] ([`Hierarchy::xcs_payoff`](super::Hierarchy::xcs_payoff))
//! it learns instead as a multi-step problem from the reward that enters
//! it (its income: the trainer's reward at the node and what its consumers
//! paid it): each decision's action set is updated with that reward plus
//! `gamma` times the highest prediction of the next decision, the last
//! decision of an episode with its reward alone (XCS's credit through time,
//! as in Woods).

use super::node::{Node, NodeMap, NodeSet};
use super::percept::{Percept, MOVE_BITS};
use super::wiring;
use super::{Direction, Inputs, Wiring};
use crate::error::Error;
use crate::message::{mask, Message};
use crate::strength::Strength;
use crate::system::{Decision, Stats};
use crate::xcs::{Xcs, XcsError, XcsParams};

/// What an XCS node is paid for a right output (XCS's customary 1000,
/// against which its `eps0` of 10 is 1%); a wrong one is paid 0.
pub const XCS_PAYOFF: f32 = 1000.0;

/// XCS's parameters at a hierarchy's node, the host's default
/// (`host-sim train`) and the measure program's: Butz and Wilson's
/// ([`XcsParams::DEFAULT`], uniform crossover) with a population bound `N`
/// of 4,000 micro-classifiers, which raw `AVOID`'s moves need, and no
/// action-set subsumption.
///
/// Action-set subsumption is off because a node's exceptions are rare and
/// come in runs: a ring with several blocked directions, an emergency. Over
/// a run without one, an overgeneral rule's error (learnt at rate `beta`)
/// falls below `eps0`, the rule passes for accurate, and subsumption
/// deletes, for good, the specific rules that held the exception. GA
/// subsumption stays: it only keeps an offspring out. Measured figures are
/// in the repository's docs/architecture.md, "XCS at the nodes".
pub const NODE_XCS_PARAMS: XcsParams = XcsParams {
    max_population: 4000,
    as_subsumption: false,
    ..XcsParams::DEFAULT
};

/// What an XCS node learns from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum XcsPayoff {
    /// A verdict on each output, single-step: [`XCS_PAYOFF`] right, 0 wrong.
    #[default]
    Verdict,
    /// The reward that enters it, multi-step: `P = r + gamma max PA`.
    Return,
}

/// Which nodes run Wilson's XCS, on what ([`Hierarchy::use_xcs`] and
/// [`Hierarchy::xcs_payoff`]): what a host configures on a device.
///
/// [`Hierarchy::use_xcs`]: super::Hierarchy::use_xcs
/// [`Hierarchy::xcs_payoff`]: super::Hierarchy::xcs_payoff
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct XcsSetup {
    /// The nodes (none: every node on its classifier system).
    pub nodes: NodeSet,
    /// XCS's parameters at every such node, but for `p_hash_at`.
    pub params: XcsParams,
    /// `P#` at the nodes where it is not `params.p_hash` (see
    /// [`XcsSetup::params_at`]); an entry at a node not on XCS is unused.
    pub p_hash_at: NodeMap<Option<f32>>,
    /// [`PassThrough`] actions where they apply.
    pub pass_through: bool,
    /// What the nodes learn from.
    pub payoff: XcsPayoff,
}

impl XcsSetup {
    /// No node on XCS.
    pub const NONE: Self = Self {
        nodes: NodeSet::EMPTY,
        params: XcsParams::DEFAULT,
        p_hash_at: NodeMap::splat(None),
        pass_through: true,
        payoff: XcsPayoff::Verdict,
    };

    /// All zero bytes: a vacant device's, until it starts.
    pub(crate) const VACANT: Self = Self {
        nodes: NodeSet::EMPTY,
        params: XcsParams::VACANT,
        p_hash_at: NodeMap::splat(None),
        pass_through: false,
        payoff: XcsPayoff::Verdict,
    };

    /// XCS's parameters at `node`: `params`, with `P#` from `p_hash_at`
    /// where it has one. `P#` is the one a node may have of its own because
    /// its best value follows the node's list: a level-1 node that reads
    /// all 16 detector bits needs general covering rules (docs/architecture.md
    /// has the figures), a coordinator reading two moves does not.
    ///
    /// ```
    /// use lcs_nostd::robot::{Node, NodeMap, XcsSetup};
    ///
    /// let setup = XcsSetup {
    ///     p_hash_at: NodeMap::from_fn(|node| (node == Node::Avoid).then_some(0.8)),
    ///     ..XcsSetup::NONE
    /// };
    /// assert_eq!(setup.params_at(Node::Avoid).p_hash, 0.8);
    /// assert_eq!(setup.params_at(Node::Final).p_hash, XcsSetup::NONE.params.p_hash);
    /// ```
    pub fn params_at(&self, node: Node) -> XcsParams {
        XcsParams {
            p_hash: self.p_hash_at[node].unwrap_or(self.params.p_hash),
            ..self.params
        }
    }
}

/// The actions of a node with pass-through: the 16 literal moves (0-15),
/// then the 8 directions with the listed move's speed (16-23), then the
/// listed move's direction at one step, at two, and at its own speed
/// (24-26).
///
/// A `#` copies a whole field, as a classifier system's `#` copies a bit:
/// the node decides whether its move keeps the speed (or the direction) it
/// reads, and a rule that keeps it holds whatever that speed is, so a
/// direction learnt at one speed serves at the other.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassThrough;

impl PassThrough {
    /// The literal moves, actions `0..LITERAL`: all a node without
    /// pass-through has.
    pub const LITERAL: u8 = 1 << MOVE_BITS;

    /// Actions of a node with pass-through.
    pub const ACTIONS: u8 = Self::LITERAL + 8 + 3;

    /// The move `action` posts, with `listed` the move on the node's list
    /// (its first [`MOVE_BITS`] bits).
    pub fn post(action: u8, listed: u32) -> u32 {
        // The effector message's fields (`Move::to_message`).
        const DIRECTION: u32 = 0b0111;
        const SPEED: u32 = 0b1000;
        let literal = u32::from(Self::LITERAL);
        let action = u32::from(action);
        match action {
            a if a < literal => a,
            a if a < literal + 8 => (a - literal) | (listed & SPEED),
            24 => listed & DIRECTION,
            25 => (listed & DIRECTION) | SPEED,
            _ => listed & (DIRECTION | SPEED),
        }
    }
}

/// One node's XCS learner, with `X` macro-classifier slots, and how its
/// list and action read.
#[derive(Clone, Debug)]
pub struct XcsNode<S: Strength, const X: usize> {
    node: Node,
    learner: Xcs<S, X>,
    layout: Layout,
    /// A decision waits for its verdict.
    awaiting: bool,
    /// The list entries the last decision used (bit `i` for entry `i`):
    /// the one it forwarded, or all.
    used: u32,
    /// What it learns from.
    payoff: XcsPayoff,
    /// Under [`XcsPayoff::Return`], the last decision's reward, handed to
    /// the learner once it is known whether the episode goes on.
    returned: Option<S>,
}

/// How an XCS node's list and action read, as [`XcsNode::new`] lays them
/// out for a node.
#[derive(Clone, Copy, Debug)]
struct Layout {
    /// Entries on the node's list.
    entries: u8,
    /// Bits of an entry, its tag included.
    entry_bits: u8,
    /// Bits of an entry's payload, its tag dropped.
    payload_bits: u8,
    /// The action's width: the message posted.
    action_bits: u8,
    /// Whether an action names the entry forwarded.
    forwards: bool,
    /// The list entry whose move a [`PassThrough`] action copies from, for
    /// a node that has them.
    passes_from: Option<u8>,
    /// The learner's input width and number of actions.
    width: u8,
    actions: u8,
}

impl Layout {
    /// A vacant node's: all zero bytes.
    const VACANT: Self = Self {
        entries: 0,
        entry_bits: 0,
        payload_bits: 0,
        action_bits: 0,
        forwards: false,
        passes_from: None,
        width: 0,
        actions: 0,
    };

    /// `node`'s, as `inputs`, `wiring`, `memory` and `pass_through` give it.
    fn of(
        node: Node,
        (inputs, wiring, memory, pass_through): (Inputs, Wiring, bool, bool),
    ) -> Result<Self, Error> {
        let shape = wiring::shapes(inputs, wiring)?[node];
        let sample = Percept {
            object: Direction::N,
            lair: Direction::N,
            obstacles: 0,
            emergency: false,
            lost: false,
        };
        let (list, supplied) = wiring::list(node, &sample, inputs, wiring, &NodeMap::splat(None));
        let suppliers = wiring::suppliers_of(node, wiring).len() as u8;
        // A list holding posts tags every entry; a level-1 view is one
        // untagged detector message.
        let entry_bits = shape.condition_bits();
        let payload_bits = if suppliers > 0 {
            entry_bits - wiring::TAG_BITS
        } else {
            entry_bits
        };
        // With memory a coordinator's list also holds its own last post.
        let entries = list.len() as u8 + u8::from(memory && wiring::remembers(node));
        let width = u32::from(entries) * u32::from(payload_bits);
        let width = u8::try_from(width).map_err(|_| Error::Xcs(XcsError::Width))?;
        let forwards = shape.forwards();
        // One other system's move on the list of a node posting a move.
        let passes_from = (pass_through
            && !forwards
            && shape.action_bits() == MOVE_BITS
            && supplied.mask().count_ones() == 1)
            .then(|| supplied.mask().trailing_zeros() as u8);
        let actions = if forwards {
            suppliers
        } else if passes_from.is_some() {
            PassThrough::ACTIONS
        } else {
            1u8.checked_shl(u32::from(shape.action_bits()))
                .ok_or(Error::Xcs(XcsError::Actions))?
        };
        Ok(Self {
            entries,
            entry_bits,
            payload_bits,
            action_bits: shape.action_bits(),
            forwards,
            passes_from,
            width,
            actions,
        })
    }
}

/// What [`XcsNode::new`] is given: the list's layout (inputs, wiring,
/// memory, pass-through), XCS's parameters and the seed.
pub(crate) type XcsStart = ((Inputs, Wiring, bool, bool), XcsParams, u64);

impl<S: Strength, const X: usize> XcsNode<S, X> {
    /// An empty XCS learner for `node` as `inputs`, `wiring` and `memory`
    /// ([`Params::memory`](crate::Params::memory)) lay out its list, with
    /// [`PassThrough`] actions where they apply when `pass_through`,
    /// seeded by `seed`.
    ///
    /// # Errors
    ///
    /// [`Error::Xcs`] for parameters or a capacity [`Xcs::new`] refuses, or
    /// a list wider than 32 bits.
    pub fn new(
        node: Node,
        layout: (Inputs, Wiring, bool, bool),
        params: XcsParams,
        seed: u64,
    ) -> Result<Self, Error> {
        let mut learner = Self::vacant();
        learner.restart(node, (layout, params, seed))?;
        Ok(learner)
    }

    /// A node that must not run until [`XcsNode::restart`]: all zero bytes,
    /// so that a device's static of them lands in `.bss`.
    pub(crate) const fn vacant() -> Self {
        Self {
            node: Node::Chase,
            learner: Xcs::vacant(),
            layout: Layout::VACANT,
            awaiting: false,
            used: 0,
            payoff: XcsPayoff::Verdict,
            returned: None,
        }
    }

    /// What [`XcsNode::restart`] refuses for `node`, checked without
    /// touching a node.
    pub(crate) fn check(node: Node, (layout, params, _): &XcsStart) -> Result<(), Error> {
        let layout = Layout::of(node, *layout)?;
        Xcs::<S, X>::check(params, layout.width, layout.actions).map_err(Error::Xcs)
    }

    /// Makes this node what [`XcsNode::new`] returns for `node`, in place
    /// (no copy of its learner on the stack).
    ///
    /// # Errors
    ///
    /// As [`XcsNode::new`]; the node is then unchanged.
    pub(crate) fn restart(
        &mut self,
        node: Node,
        (layout, params, seed): XcsStart,
    ) -> Result<(), Error> {
        let layout = Layout::of(node, layout)?;
        self.learner
            .restart(params, layout.width, layout.actions, seed)
            .map_err(Error::Xcs)?;
        // Field by field: a whole node built here would be a copy of its
        // learner on the stack.
        self.node = node;
        self.layout = layout;
        self.awaiting = false;
        self.used = 0;
        self.payoff = XcsPayoff::Verdict;
        self.returned = None;
        Ok(())
    }

    /// The node it runs.
    pub fn node(&self) -> Node {
        self.node
    }

    /// The learner.
    pub fn learner(&self) -> &Xcs<S, X> {
        &self.learner
    }

    /// Replaces the learner's population ([`Xcs::restore`]); a cycle
    /// waiting for its verdict is forgotten.
    ///
    /// # Errors
    ///
    /// [`Error::Xcs`] for a population the learner refuses; it keeps its own.
    pub fn restore(&mut self, classifiers: &[crate::xcs::XcsClassifier<S>]) -> Result<(), Error> {
        self.learner.restore(classifiers).map_err(Error::Xcs)?;
        self.awaiting = false;
        self.returned = None;
        Ok(())
    }

    /// The list as the learner's input.
    fn input(&self, list: &[Message]) -> Result<Message, Error> {
        if list.len() != usize::from(self.layout.entries) {
            return Err(Error::ShapeMismatch);
        }
        let mut bits = 0;
        for (i, entry) in list.iter().enumerate() {
            if entry.len() != self.layout.entry_bits {
                return Err(Error::ShapeMismatch);
            }
            bits |= (entry.bits() & mask(self.layout.payload_bits))
                << (i as u32 * u32::from(self.layout.payload_bits));
        }
        Message::new(bits, self.layout.entries * self.layout.payload_bits)
    }

    /// The message `action` posts on `list`.
    fn post(&self, list: &[Message], action: u8) -> Message {
        let bits = if self.layout.forwards {
            // The supplied entries come first on a coordinator's list.
            list.get(usize::from(action)).map_or(0, Message::bits)
        } else if let Some(entry) = self.layout.passes_from {
            let listed = list.get(usize::from(entry)).map_or(0, Message::bits);
            PassThrough::post(action, listed)
        } else {
            u32::from(action)
        };
        Message::raw(
            bits & mask(self.layout.action_bits),
            self.layout.action_bits,
        )
    }

    /// One cycle on `list`, as a classifier system's [`Decision`] (no
    /// winner: XCS decides by its prediction array; the bid is the
    /// prediction of the action taken). Learning, an explore decision (a
    /// uniform draw among the actions its match set advocates, covering
    /// first); frozen, [`Xcs::answer`], which changes no classifier (a
    /// uniform draw when nothing matches, as a frozen classifier system
    /// posts a random message).
    ///
    /// # Errors
    ///
    /// [`Error::ShapeMismatch`] for a list of another layout.
    pub fn cycle(&mut self, list: &[Message], learning: bool) -> Result<Decision<S>, Error> {
        let input = self.input(list)?;
        if let Some(reward) = self.returned.take() {
            // The episode goes on: the next learning decision's prediction
            // completes the payoff; a frozen one makes none, so the reward
            // is the last.
            let _ = self.learner.reward(reward, !learning);
        } else if core::mem::take(&mut self.awaiting) {
            // The last cycle had no verdict.
            self.learner.end_problem();
        }
        let covers = self.learner.stats().covers;
        let (decision, greedy) = if learning {
            let decision = self.learner.decide(input, true).map_err(Error::Xcs)?;
            self.awaiting = true;
            (decision, Some(self.learner.exploit_action()))
        } else {
            let decision = self.learner.answer(input).map_err(Error::Xcs)?;
            let matched = self.learner.prediction_of(decision.action).is_some();
            (decision, matched.then_some(decision.action))
        };
        let mut sources = [None; crate::classifier::MAX_CONDITIONS];
        self.used = mask(self.layout.entries);
        if self.layout.forwards {
            sources[0] = Some(decision.action);
            self.used = 1 << decision.action;
        }
        Ok(Decision {
            action: self.post(list, decision.action),
            winner: None,
            bid: decision.prediction,
            covered: self.learner.stats().covers != covers,
            sources,
            greedy: greedy.map(|action| self.post(list, action)),
        })
    }

    /// The verdict on the last cycle, when it learned: right, wrong, or
    /// none (nothing is updated). Returns the list entries that decision
    /// used (bit `i` for entry `i`), whose suppliers the brigade may pay;
    /// `None` when no decision awaited a verdict (a frozen cycle).
    pub fn settle(&mut self, verdict: Option<bool>) -> Option<u32> {
        if !core::mem::take(&mut self.awaiting) {
            return None;
        }
        match verdict {
            Some(right) => {
                let payoff = if right {
                    S::from_f32(XCS_PAYOFF)
                } else {
                    S::ZERO
                };
                // A decision awaits it, so the learner takes it.
                let _ = self.learner.reward(payoff, true);
            }
            None => self.learner.end_problem(),
        }
        Some(self.used)
    }

    /// What it learns from.
    pub fn payoff(&self) -> XcsPayoff {
        self.payoff
    }

    /// Learns from `payoff` from now on; a decision waiting for its payoff
    /// is forgotten.
    pub fn set_payoff(&mut self, payoff: XcsPayoff) {
        self.end_episode();
        self.payoff = payoff;
    }

    /// Under [`XcsPayoff::Return`], the reward `income` of the last cycle,
    /// when it learned; returns the list entries that decision used, as
    /// [`XcsNode::settle`] does.
    pub fn settle_return(&mut self, income: S) -> Option<u32> {
        if !core::mem::take(&mut self.awaiting) {
            return None;
        }
        self.returned = Some(income);
        Some(self.used)
    }

    /// What this node passes on to its suppliers out of `income`, what it
    /// earned this cycle: `discount` times it, none of a loss (a consumer
    /// passes on only what it earned, as a classifier system's winner does).
    pub(crate) fn pass_on(&mut self, income: S, discount: S) -> S {
        income.max_of(S::ZERO).portion(discount, self.arith_mut())
    }

    /// The learner's arithmetic counters, for sums made on its behalf.
    pub(crate) fn arith_mut(&mut self) -> &mut crate::strength::Arith {
        self.learner.arith_mut()
    }

    /// Ends the problem under way: a decision's reward waiting under
    /// [`XcsPayoff::Return`] is its last payoff.
    pub fn end_episode(&mut self) {
        if let Some(reward) = self.returned.take() {
            let _ = self.learner.reward(reward, true);
        }
        self.learner.end_problem();
        self.awaiting = false;
    }

    /// Restarts the learner's random stream, keeping its population; a
    /// decision waiting for its payoff is forgotten.
    pub fn reseed(&mut self, seed: u64) {
        self.learner.reseed(seed);
        self.learner.end_problem();
        self.awaiting = false;
        self.returned = None;
    }

    /// The counters, as a classifier system's.
    pub fn stats(&self) -> Stats {
        let xcs = self.learner.stats();
        Stats {
            steps: xcs.explore_steps.wrapping_add(xcs.exploit_steps),
            learning_steps: xcs.explore_steps,
            covers: xcs.covers,
            ga_runs: xcs.ga_runs,
            arith: xcs.arith,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{robot_params, Controller, Hierarchy, Move, NodeSet, Plan};
    use fixed::types::I16F16;

    type Node16 = XcsNode<I16F16, 16>;

    fn params() -> XcsParams {
        XcsParams {
            max_population: 16,
            ..XcsParams::DEFAULT
        }
    }

    fn mv(direction: Direction, speed: u8) -> Move {
        Move { direction, speed }
    }

    /// Under `XcsPayoff::Return` a decision's action set is updated when
    /// the next decision is made, with its reward plus gamma times the next
    /// prediction array's best, and the episode's last with its reward at
    /// the episode's end. Exact conditions, so each input has its own
    /// classifiers; a first update sets a prediction to its payoff.
    #[test]
    fn a_multi_step_node_pays_each_decision_its_reward_and_the_next_prediction() {
        let params = XcsParams {
            p_hash: 0.0,
            theta_ga: 1000,
            ..params()
        };
        let mut last = Node16::new(
            Node::Final,
            (Inputs::Needed, Wiring::Raw, false, false),
            params,
            3,
        )
        .unwrap();
        last.set_payoff(XcsPayoff::Return);
        let percept = |obstacles| Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles,
            emergency: false,
            lost: false,
        };
        let (intended, around) = (mv(Direction::E, 1), mv(Direction::N, 1));
        let list = |obstacles| wiring::raw_final_list(&percept(obstacles), intended, around).0;
        let first = last.cycle(list(0).as_slice(), true).unwrap();
        assert_eq!(last.settle_return(I16F16::ZERO), Some(last.used));
        let second = last.cycle(list(0xff).as_slice(), true).unwrap();
        assert!(last.settle_return(I16F16::from_num(500)).is_some());
        last.end_episode();
        let first_action = u8::from(first.action != intended.to_message());
        let second_action = u8::from(second.action != intended.to_message());
        let input = |obstacles| last.input(list(obstacles).as_slice()).unwrap().bits();
        let paid = |bits: u32, action: u8| -> Vec<f32> {
            let learner = last.learner();
            learner
                .classifiers()
                .iter()
                .filter(|c| c.experience > 0 && c.action == action && c.condition.value == bits)
                .map(|c| c.prediction.to_num::<f32>())
                .collect()
        };
        // 0 + 0.71 * 10: the second decision's classifiers were new, p_I 10.
        let gamma = XcsParams::DEFAULT.gamma;
        let p = paid(input(0), first_action);
        assert!(
            !p.is_empty() && p.iter().all(|&x| (x - gamma * 10.0).abs() < 0.01),
            "{p:?}"
        );
        let p = paid(input(0xff), second_action);
        assert!(
            !p.is_empty() && p.iter().all(|&x| (x - 500.0).abs() < 0.01),
            "{p:?}"
        );
    }

    #[test]
    fn the_input_is_every_payload_verbatim_in_list_order_and_the_tags_are_dropped() {
        let p = Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles: 0b1010_0110,
            emergency: false,
            lost: false,
        };
        let (intended, around) = (mv(Direction::E, 2), mv(Direction::SE, 1));
        let (list, _) = wiring::raw_final_list(&p, intended, around);
        let last = Node16::new(
            Node::Final,
            (Inputs::Needed, Wiring::Raw, false, false),
            params(),
            1,
        )
        .unwrap();
        assert_eq!(last.learner.width(), 24);
        assert_eq!(last.learner.actions(), 2);
        let input = last.input(list.as_slice()).unwrap();
        let expected = intended.to_message().bits()
            | around.to_message().bits() << 8
            | u32::from(p.obstacles) << 16;
        assert_eq!(input, Message::new(expected, 24).unwrap());
        // A level-1 view is one untagged message: the input is the message.
        let chase = Node16::new(
            Node::Chase,
            (Inputs::Full, Wiring::Raw, false, false),
            params(),
            1,
        )
        .unwrap();
        assert_eq!(chase.learner.actions(), 16);
        assert_eq!(chase.input(&[p.to_message()]).unwrap(), p.to_message());
        // A list of another layout is refused.
        assert_eq!(last.input(&list.as_slice()[..2]), Err(Error::ShapeMismatch));
        assert_eq!(
            chase.input(&[intended.to_message()]),
            Err(Error::ShapeMismatch)
        );
    }

    #[test]
    fn a_coordinator_forwards_a_move_of_its_list_as_it_is_and_a_producer_posts_its_action() {
        let p = Percept {
            object: Direction::NE,
            lair: Direction::S,
            obstacles: 0,
            emergency: true,
            lost: false,
        };
        let (chase, escape) = (mv(Direction::NE, 2), mv(Direction::S, 1));
        let (list, _) = wiring::select_list(&p, chase, escape);
        let select = Node16::new(
            Node::Select,
            (Inputs::Needed, Wiring::Raw, false, false),
            params(),
            1,
        )
        .unwrap();
        assert_eq!(select.post(list.as_slice(), 0), chase.to_message());
        assert_eq!(select.post(list.as_slice(), 1), escape.to_message());
        let avoid = Node16::new(
            Node::Avoid,
            (Inputs::Needed, Wiring::Raw, false, false),
            params(),
            1,
        )
        .unwrap();
        assert_eq!(avoid.post(&[], 0b1011), Message::new(0b1011, 4).unwrap());
        // Engineered AVOID posts a turn, which the hierarchy applies.
        let turn = Node16::new(
            Node::Avoid,
            (Inputs::Needed, Wiring::Engineered, false, false),
            params(),
            1,
        )
        .unwrap();
        assert_eq!(turn.learner.actions(), 8);
        assert_eq!(turn.post(&[], 5), Message::new(5, 3).unwrap());
    }

    #[test]
    fn pass_through_actions_take_the_listed_moves_fields_and_the_literal_moves_stay() {
        let p = Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles: Direction::E.bit(),
            emergency: true,
            lost: false,
        };
        let layout = |pass_through| (Inputs::Needed, Wiring::Raw, false, pass_through);
        let avoid = Node16::new(Node::Avoid, layout(true), params(), 1).unwrap();
        assert_eq!(avoid.learner.actions(), PassThrough::ACTIONS);
        // Every move SELECT may post, at both speeds.
        let moves = Direction::ALL
            .into_iter()
            .flat_map(|d| [mv(d, 1), mv(d, 2)]);
        for intended in moves {
            let (list, _) = wiring::raw_avoid_list(&p, Inputs::Needed, intended);
            let post = |action| Move::from_message(avoid.post(list.as_slice(), action)).unwrap();
            for action in 0..16 {
                let literal = Message::new(u32::from(action), MOVE_BITS).unwrap();
                assert_eq!(avoid.post(list.as_slice(), action), literal);
            }
            for (action, direction) in
                (16..24).zip(Direction::ALL.map(|d| post(d.index()).direction))
            {
                assert_eq!(post(action), mv(direction, intended.speed));
            }
            assert_eq!(post(24), mv(intended.direction, 1));
            assert_eq!(post(25), mv(intended.direction, 2));
            assert_eq!(post(26), intended);
        }
        // Off, or with nothing to copy (no move on the list, or a
        // coordinator), a node has its literal actions only.
        let actions = |node, layout| {
            Node16::new(node, layout, params(), 1)
                .unwrap()
                .learner
                .actions()
        };
        assert_eq!(actions(Node::Avoid, layout(false)), 16);
        assert_eq!(actions(Node::Chase, layout(true)), 16);
        assert_eq!(actions(Node::Final, layout(true)), 2);
        let engineered = (Inputs::Needed, Wiring::Engineered, false, true);
        assert_eq!(actions(Node::Avoid, engineered), 8);
    }

    #[test]
    fn a_right_output_pays_the_payoff_a_wrong_one_zero_and_no_verdict_nothing() {
        let p = Percept {
            object: Direction::E,
            lair: Direction::W,
            obstacles: Direction::E.bit(),
            emergency: false,
            lost: false,
        };
        let (list, _) = wiring::raw_final_list(&p, mv(Direction::E, 1), mv(Direction::NE, 1));
        let mut last = Node16::new(
            Node::Final,
            (Inputs::Needed, Wiring::Raw, false, false),
            params(),
            3,
        )
        .unwrap();
        let predictions = |node: &Node16| -> Vec<I16F16> {
            node.learner
                .classifiers()
                .iter()
                .map(|c| c.prediction)
                .collect()
        };
        let first = last.cycle(list.as_slice(), true).unwrap();
        let covered = predictions(&last);
        assert!(!covered.is_empty());
        // No verdict: nothing is updated. FINAL forwards one of its two
        // moves: the entry its decision used.
        assert_eq!(last.settle(None), Some(1 << first.sources[0].unwrap()));
        assert_eq!(predictions(&last), covered);
        // A reward moves the action set's predictions towards the payoff
        // (the MAM update: the first update sets it), a penalty towards 0.
        let decision = last.cycle(list.as_slice(), true).unwrap();
        let forwarded = decision.sources[0].unwrap();
        assert_eq!(last.settle(Some(true)), Some(1 << forwarded));
        let paid: Vec<_> = last
            .learner
            .classifiers()
            .iter()
            .filter(|c| c.experience > 0)
            .collect();
        assert!(!paid.is_empty());
        assert!(paid
            .iter()
            .all(|c| c.prediction == I16F16::from_num(XCS_PAYOFF)));
        assert_eq!(decision.winner, None);
        // A frozen cycle changes nothing, on an input never seen either
        // (a learning one would cover it).
        let before = last.learner.fingerprint();
        let unseen = Percept {
            obstacles: 0b0101_0000,
            ..p
        };
        let (fresh, _) = wiring::raw_final_list(&unseen, mv(Direction::S, 2), mv(Direction::N, 1));
        for list in [&list, &fresh] {
            let frozen = last.cycle(list.as_slice(), false).unwrap();
            assert_eq!(last.settle(Some(false)), None);
            assert!(!frozen.covered);
        }
        assert_eq!(last.learner.fingerprint(), before);
        let learning = last.cycle(fresh.as_slice(), true).unwrap();
        assert!(learning.covered);
        // A cycle left without a verdict does not block the next.
        last.cycle(list.as_slice(), true).unwrap();
        last.cycle(list.as_slice(), true).unwrap();
    }

    type Mixed = Hierarchy<I16F16, 32, 64, 2>;

    #[test]
    fn use_xcs_takes_at_most_k_nodes_and_a_refusal_keeps_the_hierarchy() {
        let mut robot = Mixed::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap();
        let two = NodeSet::of(&[Node::Avoid, Node::Final]);
        let params = XcsParams {
            max_population: 64,
            ..XcsParams::DEFAULT
        };
        robot.use_xcs(two, params, true, 1).unwrap();
        assert_eq!(robot.xcs_nodes().count(), 2);
        // Raw AVOID has pass-through when asked, its literal moves else;
        // FINAL forwards either way.
        let actions = |robot: &Mixed| -> Vec<u8> {
            robot.xcs_nodes().map(|x| x.learner().actions()).collect()
        };
        assert_eq!(actions(&robot), [PassThrough::ACTIONS, 2]);
        let mut literal = robot.clone();
        literal.use_xcs(two, params, false, 1).unwrap();
        assert_eq!(actions(&literal), [16, 2]);
        let three = two.with(Node::Select);
        assert_eq!(robot.use_xcs(three, params, true, 1), Err(Error::Capacity));
        let bad = XcsParams {
            beta: 2.0,
            ..params
        };
        assert!(matches!(
            robot.use_xcs(NodeSet::of(&[Node::Final]), bad, true, 1),
            Err(Error::Xcs(_))
        ));
        let nodes: Vec<_> = robot.xcs_nodes().map(XcsNode::node).collect();
        assert_eq!(nodes, [Node::Avoid, Node::Final]);
        // reset gives what new gives: no XCS node.
        robot
            .reset(robot_params(), 1, Inputs::Needed, Wiring::Raw)
            .unwrap();
        assert_eq!(robot.xcs_nodes().count(), 0);
    }

    #[test]
    fn use_xcs_with_gives_each_node_its_own_parameters() {
        let mut robot = Mixed::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
        let setup = XcsSetup {
            nodes: NodeSet::of(&[Node::Avoid, Node::Final]),
            params: XcsParams {
                max_population: 64,
                p_hash: 0.0,
                // The GA's offspring keep their parents' `#`s.
                mu: 0.0,
                ..XcsParams::DEFAULT
            },
            p_hash_at: NodeMap::from_fn(|node| (node == Node::Avoid).then_some(1.0)),
            ..XcsSetup::NONE
        };
        robot
            .use_xcs_with(setup.nodes, |node| setup.params_at(node), true, 5)
            .unwrap();
        for step in 0..50 {
            let (p, _) = spread(step);
            robot.decide(&p, &Plan::learning(&Node::ALL)).unwrap();
            robot.settle(&NodeMap::splat(I16F16::from_num(100)));
        }
        // Covering under P# 1 writes only `#`, under P# 0 none.
        let cares = |node| -> Vec<u32> {
            let mut x = robot.xcs_nodes().filter(|x| x.node() == node);
            let learner = x.next().unwrap().learner();
            learner
                .classifiers()
                .iter()
                .map(|c| c.condition.care)
                .collect()
        };
        let (avoid, fin) = (cares(Node::Avoid), cares(Node::Final));
        assert!(!avoid.is_empty() && avoid.iter().all(|&care| care == 0));
        let full = |x: &XcsNode<I16F16, 64>| (1u32 << x.learner().width()) - 1;
        let final_full = robot
            .xcs_nodes()
            .find(|x| x.node() == Node::Final)
            .map(full);
        assert!(!fin.is_empty() && fin.iter().all(|&care| Some(care) == final_full));
        // A P# out of range at one node refuses the whole setup.
        let bad = XcsSetup {
            p_hash_at: NodeMap::from_fn(|node| (node == Node::Final).then_some(1.5)),
            ..setup
        };
        let refused = robot.use_xcs_with(bad.nodes, |node| bad.params_at(node), true, 5);
        assert!(matches!(refused, Err(Error::Xcs(_))));
        assert_eq!(robot.xcs_nodes().count(), 2);
    }

    #[test]
    fn a_hierarchy_with_xcs_nodes_is_deterministic_and_its_xcs_nodes_post_what_they_decided() {
        let run = || {
            let mut robot = Mixed::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
            let params = XcsParams {
                max_population: 64,
                ..XcsParams::DEFAULT
            };
            robot
                .use_xcs(NodeSet::of(&[Node::Avoid, Node::Final]), params, true, 5)
                .unwrap();
            let mut traces = Vec::new();
            for step in 0..500u32 {
                let p = Percept {
                    object: Direction::wrapping(step as u8),
                    lair: Direction::wrapping((step / 8) as u8),
                    obstacles: (step.wrapping_mul(2_654_435_761) >> 24) as u8,
                    emergency: step % 5 == 0,
                    lost: step % 7 == 0,
                };
                let trace = robot.decide(&p, &Plan::learning(&Node::ALL)).unwrap();
                assert_eq!(trace.winners[Node::Final], None);
                // FINAL forwards SELECT's move or AVOID's, as they posted it.
                assert!([trace.posted[Node::Select], trace.posted[Node::Avoid]]
                    .contains(&trace.posted[Node::Final]));
                let mut rewards = NodeMap::splat(I16F16::from_num(100));
                rewards[Node::Avoid] = I16F16::from_num(if step % 2 == 0 { 100 } else { -3000 });
                robot.settle(&rewards);
                traces.push(trace);
            }
            let stats = robot.stats();
            assert_eq!(stats[Node::Final].learning_steps, 500);
            assert!(stats[Node::Final].covers > 0);
            let fingerprints: Vec<_> = robot
                .xcs_nodes()
                .map(|x| x.learner().fingerprint())
                .collect();
            (traces, fingerprints)
        };
        assert_eq!(run(), run());
    }

    /// A percept and every node's post, spread over their values by `step`.
    fn spread(step: u32) -> (Percept, NodeMap<Option<Move>>) {
        let h = step.wrapping_mul(2_654_435_761);
        let p = Percept {
            object: Direction::wrapping((h >> 3) as u8),
            lair: Direction::wrapping((h >> 7) as u8),
            obstacles: (h >> 24) as u8,
            emergency: h & 1 != 0,
            lost: h & 2 != 0,
        };
        let posted = NodeMap::from_fn(|n| {
            let bits = (h >> (n.index() as u32 * 4 + 8)) & 0xF;
            Move::from_message(Message::new(bits, 4).unwrap())
        });
        (p, posted)
    }

    #[test]
    fn every_node_under_every_layout_reads_its_list_verbatim_and_posts_a_message_of_it() {
        for (inputs, wiring) in wiring::LAYOUTS {
            let shapes = wiring::shapes(inputs, wiring).unwrap();
            let nodes = Node::ALL.into_iter().flat_map(|n| [(n, false), (n, true)]);
            for (node, pass_through) in nodes {
                let layout = (inputs, wiring, false, pass_through);
                let mut x = Node16::new(node, layout, params(), 1).unwrap();
                let tagged = !wiring::suppliers_of(node, wiring).is_empty();
                let payload =
                    shapes[node].condition_bits() - if tagged { wiring::TAG_BITS } else { 0 };
                for step in 0..300 {
                    let (p, posted) = spread(step);
                    let (list, suppliers) = wiring::list(node, &p, inputs, wiring, &posted);
                    let mut expected = 0u64;
                    for (i, entry) in list.iter().enumerate() {
                        expected |= u64::from(entry.bits() & mask(payload))
                            << (i as u32 * u32::from(payload));
                    }
                    let input = x.input(list.as_slice()).unwrap();
                    assert_eq!(
                        u64::from(input.bits()),
                        expected,
                        "{node:?} {inputs:?} {wiring:?}"
                    );
                    assert_eq!(usize::from(input.len()), list.len() * usize::from(payload));
                    let learning = step % 2 == 0;
                    let decision = x.cycle(list.as_slice(), learning).unwrap();
                    if x.layout.forwards {
                        // The forwarded message is a supplier's post, as it posted it.
                        let supplier = suppliers
                            .get(usize::from(decision.sources[0].unwrap()))
                            .unwrap();
                        assert_eq!(decision.action, posted[supplier].unwrap().to_message());
                    } else {
                        assert_eq!(decision.action.len(), shapes[node].action_bits());
                    }
                    let used = x.settle(learning.then_some(step % 3 == 0));
                    let every = mask(x.layout.entries);
                    match (learning, x.layout.forwards) {
                        (false, _) => assert_eq!(used, None),
                        (true, true) => {
                            assert_eq!(used, Some(1 << decision.sources[0].unwrap()))
                        }
                        (true, false) => assert_eq!(used, Some(every)),
                    }
                }
            }
        }
    }

    #[test]
    fn a_frozen_plan_changes_no_xcs_node_and_the_brigade_passes_them_by() {
        let params = XcsParams {
            max_population: 64,
            ..XcsParams::DEFAULT
        };
        let mut robot = Mixed::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
        robot
            .use_xcs(NodeSet::of(&[Node::Avoid, Node::Final]), params, true, 5)
            .unwrap();
        for step in 0..200 {
            robot
                .decide(&spread(step).0, &Plan::learning(&Node::ALL))
                .unwrap();
            robot.settle(&NodeMap::splat(I16F16::from_num(100)));
        }
        let fingerprints = |robot: &Mixed| -> Vec<u32> {
            robot
                .xcs_nodes()
                .map(|x| x.learner().fingerprint())
                .collect()
        };
        let (before, rules) = (fingerprints(&robot), robot.rules());
        for step in 1000..1500 {
            robot.decide(&spread(step).0, &Plan::FROZEN).unwrap();
            robot.settle(&NodeMap::splat(I16F16::from_num(100)));
        }
        assert_eq!(fingerprints(&robot), before);
        assert_eq!(robot.rules(), rules);

        // A learning SELECT under an XCS FINAL: FINAL's reward reaches
        // FINAL, and what FINAL earned reaches SELECT through the brigade
        // (an_xcs_supplier_is_judged_by_whether_its_consumer_earned, in
        // hierarchy.rs, works it cycle by cycle).
        let mut a = Mixed::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
        a.use_xcs(NodeSet::of(&[Node::Final]), params, true, 5)
            .unwrap();
        let mut b = a.clone();
        let plan = Plan::learning(&[Node::Select, Node::Final]);
        for step in 0..300 {
            let p = spread(step).0;
            a.decide(&p, &plan).unwrap();
            b.decide(&p, &plan).unwrap();
            let mut rewards = NodeMap::splat(I16F16::ZERO);
            a.settle(&rewards);
            rewards[Node::Final] = I16F16::from_num(5000);
            b.settle(&rewards);
        }
        assert_ne!(a.rules()[Node::Select], b.rules()[Node::Select]);
        assert_ne!(fingerprints(&a), fingerprints(&b));
    }
}
