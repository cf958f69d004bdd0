//! The baseline: one classifier system on all 16 detector bits, behind the
//! same [`Controller`] interface as the hierarchy. Its move is reported in
//! `FINAL`'s slot, the node that emits the action.

use super::controller::{Controller, Plan, Trace};
use super::node::{Node, NodeMap, NodeSet};
use super::percept::{Move, Percept, MOVE_BITS, PERCEPT_BITS};
use crate::classifier::{RuleBase, Shape};
use crate::error::Error;
use crate::params::Params;
use crate::strength::Strength;
use crate::system::{ClassifierSystem, Mode, Stats};

/// One classifier system of capacity `N` reading the whole detector message.
#[derive(Clone, Debug)]
pub struct Monolithic<S: Strength, const N: usize> {
    system: ClassifierSystem<S, N>,
    learned: bool,
}

impl<S: Strength, const N: usize> Monolithic<S, N> {
    /// A random population seeded by `seed`.
    ///
    /// # Errors
    ///
    /// [`Error::Param`] for parameters out of range or not representable
    /// in `S`.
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
    ///
    /// # Errors
    ///
    /// As [`ClassifierSystem::restore`].
    pub fn restore(&mut self, rules: &RuleBase<S, N>) -> Result<(), Error> {
        self.system.restore(rules)
    }
}

impl<S: Strength, const N: usize> Controller<S> for Monolithic<S, N> {
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, Error> {
        self.learned = !plan.learning.is_empty();
        let mode = if self.learned {
            Mode::Explore
        } else {
            Mode::Exploit
        };
        let decision = self.system.cycle(&[percept.to_message()], mode)?;
        let action = Move::from_message(decision.action).unwrap_or_default();
        let mut trace = Trace {
            action,
            ..Trace::default()
        };
        trace.posted[Node::Final] = Some(action);
        trace.winners[Node::Final] = decision.winner;
        trace.greedy[Node::Final] = decision.greedy.and_then(Move::from_message);
        if self.learned {
            trace.learned = NodeSet::of(&[Node::Final]);
        }
        Ok(trace)
    }

    fn settle(&mut self, rewards: &NodeMap<S>) {
        if core::mem::take(&mut self.learned) {
            // One list of detector messages: no supplier to pay.
            self.system.settle(&[rewards[Node::Final]], 0, |_, _, _| {});
        }
    }

    fn end_episode(&mut self) {
        self.system.end_episode();
        self.learned = false;
    }

    fn stats(&self) -> NodeMap<Stats> {
        let mut stats = NodeMap::default();
        stats[Node::Final] = self.system.stats();
        stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monolithic_reads_all_sixteen_bits() {
        let mut robot = Monolithic::<f32, 64>::new(Params::default(), 1).unwrap();
        let percept = Percept {
            object: crate::robot::Direction::E,
            lair: crate::robot::Direction::W,
            obstacles: 0,
            emergency: false,
            lost: false,
        };
        let trace = robot
            .decide(&percept, &Plan::learning(&[Node::Final]))
            .unwrap();
        assert!(trace.learned.contains(Node::Final));
        assert_eq!(trace.posted(Node::Final), Some(trace.action));
        assert_eq!(trace.posted(Node::Chase), None);
        assert_eq!(robot.rules().shape, Shape::new(16, 4).unwrap());
    }
}
