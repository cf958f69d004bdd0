//! The match set with covering, the prediction array and action selection.

use super::mutation::{self, MutationRates};
use super::{Xcs, XcsClassifier, XcsMutation, ACTION, MATCH, MAX_ACTIONS};
use crate::condition::Ternary;
use crate::matcher::{keep_flagged, keep_tagged};
use crate::message::mask;
use crate::rng::EngineRng;
use crate::strength::Strength;

/// Covering rounds per decision before the learner gives up on having
/// `theta_mna` actions (deletion can remove a new covering classifier
/// again, so each round is likely, not certain, to add one).
const COVER_ROUNDS: usize = 4 * MAX_ACTIONS;

impl<S: Strength, const N: usize, R: EngineRng> Xcs<S, N, R> {
    /// Builds the match set of `bits` in one pass, covering a missing
    /// action (drawn uniformly among the missing ones) and building it again
    /// until it advocates `theta_mna` actions. Leaves the advocated actions
    /// in `present`.
    pub(super) fn match_and_cover(&mut self, bits: u32) {
        for _ in 0..COVER_ROUNDS {
            let present = self.match_set(bits);
            if present.count_ones() >= self.theta_mna as u32 {
                return;
            }
            let missing = mask(self.actions) & !present;
            let mut nth = self.below(missing.count_ones());
            let mut action = 0;
            for a in 0..self.actions {
                if missing & (1 << a) != 0 {
                    if nth == 0 {
                        action = a;
                        break;
                    }
                    nth -= 1;
                }
            }
            let cover = self.cover(bits, action);
            self.stats.covers = self.stats.covers.wrapping_add(1);
            self.insert(cover);
            self.enforce_bound();
        }
    }

    /// Builds the match set of `bits` in one pass, without covering; leaves
    /// the advocated actions in `present` and returns them.
    pub(super) fn match_set(&mut self, bits: u32) -> u32 {
        let tagged = self
            .population
            .iter()
            .enumerate()
            .map(|(i, c)| (i as u16, c.matches(bits), 1 << c.action));
        // The population has at most N classifiers, the set room for N.
        let present = keep_tagged(&mut self.sets[MATCH], tagged);
        self.present = present;
        present
    }

    /// A classifier matching `bits` with `#` at each position with
    /// probability `P#`, advocating `action`, its mutation rates (if its
    /// own) drawn as [`mutation`] says.
    fn cover(&mut self, bits: u32, action: u8) -> XcsClassifier<S> {
        let mut care = 0u32;
        for position in 0..self.width {
            if !self.chance(self.rates.p_hash) {
                care |= 1 << position;
            }
        }
        let mut classifier = XcsClassifier::new(
            Ternary::new(care, bits, self.width),
            action,
            self.rates.p_i,
            self.rates.eps_i,
            self.rates.f_i,
            self.stats.explore_steps,
        );
        if self.params.mutation == XcsMutation::SelfAdaptive {
            let condition = mutation::first(self.rng.next_u32());
            let action = mutation::first(self.rng.next_u32());
            classifier.mutation = MutationRates::new(condition, action);
        }
        classifier
    }

    /// The fitness-weighted mean prediction of each advocated action.
    pub(super) fn prediction_array(&mut self) {
        let mut weighted = [S::WIDE_ZERO; MAX_ACTIONS];
        let mut fitness = [S::WIDE_ZERO; MAX_ACTIONS];
        for &i in self.sets[MATCH].iter() {
            let c = &self.population[i as usize];
            let a = c.action as usize;
            weighted[a] = weighted[a] + c.prediction.mul(c.fitness, &mut self.stats.arith).widen();
            fitness[a] = fitness[a] + c.fitness.widen();
        }
        for a in 0..self.actions as usize {
            self.prediction[a] = if self.present & (1 << a) != 0 {
                S::wide_ratio(weighted[a], fitness[a], &mut self.stats.arith)
            } else {
                S::ZERO
            };
        }
    }

    /// The highest prediction in the array (zero when it is empty).
    pub(super) fn max_prediction(&self) -> S {
        self.best_action_value().map_or(S::ZERO, |(_, p)| p)
    }

    fn best_action_value(&self) -> Option<(u8, S)> {
        let mut best: Option<(u8, S)> = None;
        for a in 0..self.actions {
            if self.present & (1 << a) != 0 {
                let p = self.prediction[a as usize];
                if best.is_none_or(|(_, b)| p > b) {
                    best = Some((a, p));
                }
            }
        }
        best
    }

    /// The advocated action of the highest prediction, the lowest on a tie
    /// (action 0 for an empty match set).
    pub(super) fn best_action(&self) -> u8 {
        self.best_action_value().map_or(0, |(a, _)| a)
    }

    /// A uniform draw among the advocated actions (any action for an
    /// empty match set).
    pub(super) fn random_present_action(&mut self) -> u8 {
        let present = if self.present == 0 {
            mask(self.actions)
        } else {
            self.present
        };
        let mut nth = self.below(present.count_ones());
        for a in 0..self.actions {
            if present & (1 << a) != 0 {
                if nth == 0 {
                    return a;
                }
                nth -= 1;
            }
        }
        0
    }

    /// The action set: the match set's classifiers advocating `action`.
    pub(super) fn form_action_set(&mut self, action: u8) {
        let (matched, rest) = self.sets.split_at_mut(ACTION);
        let population = &self.population;
        let flagged = matched[MATCH]
            .iter()
            .map(|&i| (i, population[i as usize].action == action));
        keep_flagged(&mut rest[0], flagged);
    }
}
