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

impl<S: Strength, const N: usize> Monolithic<S, N> {
    /// Under [`Brigade::Bid`](crate::Brigade::Bid) the system's suppliers
    /// are its own winners of the step before (the implicit bucket brigade
    /// of [`ClassifierSystem::step`], ZCS's); otherwise each cycle is
    /// settled alone, a single-step learner.
    fn holland(&self) -> bool {
        self.system.params().brigade == crate::params::Brigade::Bid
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
        let list = [percept.to_message()];
        let decision = if self.holland() {
            self.system.step(&list, mode)?
        } else {
            self.system.cycle(&list, mode)?
        };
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
        if !core::mem::take(&mut self.learned) {
            return;
        }
        if self.holland() {
            // The step paid its bid to the previous step's winners.
            self.system.reward(rewards[Node::Final]);
        } else {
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

    /// Two cycles worked by hand, two rules, bids a tenth of strength, no
    /// taxes: under Holland's brigade the second cycle's winner pays the
    /// first's 0.5 of its bid (the implicit brigade); otherwise each cycle
    /// is settled alone.
    #[test]
    fn holland_s_brigade_pays_the_previous_cycle_s_winner() {
        let run = |brigade| {
            let params = Params {
                brigade,
                ..crate::robot::hand_worked_params(0.5)
            };
            let mut robot = Monolithic::<f32, 2>::new(params, 1).unwrap();
            let mut rules = robot.rules();
            // A: the object not lost (bit 15 of the percept), B: lost.
            for (slot, text) in ["###############0 : 0010", "###############1 : 0110"]
                .iter()
                .enumerate()
            {
                rules.classifiers[slot] = crate::Classifier::parse(text, 100.0).unwrap();
            }
            robot.restore(&rules).unwrap();
            let plan = Plan::learning(&[Node::Final]);
            let mut rewards = NodeMap::splat(0.0);
            for lost in [false, true] {
                let percept = Percept {
                    object: crate::robot::Direction::E,
                    lair: crate::robot::Direction::W,
                    obstacles: 0,
                    emergency: false,
                    lost,
                };
                robot.decide(&percept, &plan).unwrap();
                rewards[Node::Final] = if lost { 100.0 } else { 0.0 };
                robot.settle(&rewards);
            }
            let rules = robot.rules();
            rules
                .classifiers
                .iter()
                .map(|c| c.strength)
                .collect::<Vec<f32>>()
        };
        // A wins, pays 10; B wins, pays 10, of which A gets 5, and takes 100.
        assert_eq!(run(crate::params::Brigade::Bid), vec![95.0, 190.0]);
        assert_eq!(run(crate::params::Brigade::Earned), vec![90.0, 190.0]);
    }
}
