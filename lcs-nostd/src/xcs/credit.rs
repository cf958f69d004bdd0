//! The update of an action set: experience, the MAM updates of prediction,
//! error and action-set size, accuracy and fitness, and action-set
//! subsumption.
//!
//! In fixed point the accuracy `alpha (eps / eps0)^-nu` is computed as
//! `alpha (eps0 / eps)^nu` with `eps0 / eps <= 1`, raised to `nu` by
//! repeated multiplication, which only shrinks: it cannot overflow.

use super::{Xcs, XcsClassifier};
use crate::rng::EngineRng;
use crate::strength::{Arith, Strength};

/// `value + (target - value) * rate`, or `/ experience` while the MAM
/// averages; a non-zero difference whose step rounds to zero is a
/// rounding loss.
fn mam<S: Strength>(value: S, target: S, averaging: Option<u32>, rate: S, arith: &mut Arith) -> S {
    let difference = target.sub(value, arith);
    let step = match averaging {
        Some(experience) => {
            let step = difference.div_count(experience);
            if step == S::ZERO && difference != S::ZERO {
                arith.rounding_losses = arith.rounding_losses.saturating_add(1);
            }
            step
        }
        None => difference.portion(rate, arith),
    };
    value.add(step, arith)
}

/// `|value|`, saturating.
fn abs<S: Strength>(value: S, arith: &mut Arith) -> S {
    if value < S::ZERO {
        S::ZERO.sub(value, arith)
    } else {
        value
    }
}

impl<S: Strength, const N: usize, R: EngineRng> Xcs<S, N, R> {
    /// The accuracy `kappa` of a classifier of error `error`: 1 below
    /// `eps0`, else `alpha (eps0 / eps)^nu`.
    pub(super) fn accuracy(&mut self, error: S) -> S {
        if error < self.rates.eps0 {
            return self.rates.one;
        }
        let power = self.shrinking_power(self.rates.eps0, error);
        self.rates.alpha.mul_in_range(power)
    }

    /// `(below / error)^nu` for `below <= error`: the ratio lies in (0, 1],
    /// so its powers only shrink and repeated multiplication cannot
    /// overflow.
    fn shrinking_power(&mut self, below: S, error: S) -> S {
        let ratio = below.div(error, &mut self.stats.arith);
        let mut power = ratio;
        for _ in 1..self.params.nu {
            power = power.mul_in_range(ratio);
        }
        power
    }

    /// Updates the action set `which` (one of the sets) with payoff `payoff`.
    pub(super) fn update_set(&mut self, which: usize, payoff: S) {
        let size: u32 = self.sets[which]
            .iter()
            .map(|&i| self.population[i as usize].numerosity as u32)
            .sum();
        let size = S::from_ratio(size, 1);
        let (beta, until) = (self.rates.beta, self.rates.mam_until);
        let error_first = self.params.error_first;
        let arith = &mut self.stats.arith;
        let mut least = S::MAX;
        for &i in self.sets[which].iter() {
            let c = &mut self.population[i as usize];
            c.experience = c.experience.saturating_add(1);
            let averaging = (c.experience < until).then_some(c.experience);
            let prediction = mam(c.prediction, payoff, averaging, beta, arith);
            let measured_against = if error_first {
                c.prediction
            } else {
                prediction
            };
            let miss = abs(payoff.sub(measured_against, arith), arith);
            c.error = mam(c.error, miss, averaging, beta, arith);
            c.prediction = prediction;
            c.action_set_size = mam(c.action_set_size, size, averaging, beta, arith);
            if c.error < least {
                least = c.error;
            }
        }
        self.update_fitness(which, least);
        if self.params.as_subsumption {
            self.action_set_subsumption(which);
        }
    }

    /// The accuracy of a classifier of error `error` in a set whose least
    /// error is `least`, up to a factor common to the set: `kappa` when the
    /// set holds an accurate classifier (`least < eps0`), else `(least /
    /// eps)^nu`, which is `kappa / kappa_best`. The relative accuracies are
    /// the same either way; in fixed point the second tells a set of
    /// inaccurate classifiers apart, where every `kappa` would round to
    /// zero (I16F16 holds none below 1.5e-5: an error above about 6 `eps0`)
    /// and the GA would choose among equal fitnesses.
    fn set_accuracy(&mut self, error: S, least: S) -> S {
        if least < self.rates.eps0 {
            return self.accuracy(error);
        }
        self.shrinking_power(least, error)
    }

    /// Relative accuracy and the fitness update `F += beta (k' - F)` in a
    /// set whose least error is `least`.
    fn update_fitness(&mut self, which: usize, least: S) {
        let mut accuracies: heapless::Vec<S, N> = heapless::Vec::new();
        let mut total = S::WIDE_ZERO;
        for k in 0..self.sets[which].len() {
            let c = self.population[self.sets[which][k] as usize];
            let kappa = self.set_accuracy(c.error, least);
            // kappa <= 1 and num <= max_population, which S holds.
            let weighted = kappa.mul(S::from_ratio(c.numerosity as u32, 1), &mut self.stats.arith);
            total = total + weighted.widen();
            let _ = accuracies.push(weighted);
        }
        let beta = self.rates.beta;
        let arith = &mut self.stats.arith;
        for (&i, &weighted) in self.sets[which].iter().zip(accuracies.iter()) {
            let c = &mut self.population[i as usize];
            let relative = S::wide_ratio(weighted.widen(), total, arith);
            c.fitness = mam(c.fitness, relative, None, beta, arith);
        }
    }

    /// Whether `c` may subsume: experienced beyond `theta_sub` and accurate.
    pub(super) fn could_subsume(&self, c: &XcsClassifier<S>) -> bool {
        c.experience > self.params.theta_sub && c.error < self.rates.eps0
    }

    /// Whether `general` subsumes `specific`: the same action, `general`
    /// could subsume and is strictly more general.
    pub(super) fn does_subsume(
        &self,
        general: &XcsClassifier<S>,
        specific: &XcsClassifier<S>,
    ) -> bool {
        general.action == specific.action
            && self.could_subsume(general)
            && general.is_more_general(specific)
    }

    /// The most general classifier of the set that could subsume (a fair
    /// coin between equally general ones) absorbs every classifier of the
    /// set it is more general than.
    fn action_set_subsumption(&mut self, which: usize) {
        let mut best: Option<usize> = None;
        for k in 0..self.sets[which].len() {
            let i = self.sets[which][k] as usize;
            let c = self.population[i];
            if !self.could_subsume(&c) {
                continue;
            }
            let hashes = c.condition.care.count_zeros();
            best = match best {
                None => Some(i),
                Some(b) => {
                    let best_hashes = self.population[b].condition.care.count_zeros();
                    if hashes > best_hashes || (hashes == best_hashes && self.below(2) == 0) {
                        Some(i)
                    } else {
                        Some(b)
                    }
                }
            };
        }
        let Some(best) = best else { return };
        self.pinned[0] = best as u16;
        loop {
            let general = self.population[self.pinned[0] as usize];
            let found = self.sets[which]
                .iter()
                .map(|&i| i as usize)
                .find(|&i| general.is_more_general(&self.population[i]));
            let Some(i) = found else { break };
            let absorbed = self.population[i].numerosity;
            let g = self.pinned[0] as usize;
            self.population[g].numerosity = self.population[g].numerosity.saturating_add(absorbed);
            self.stats.subsumptions = self.stats.subsumptions.wrapping_add(absorbed as u32);
            // The micro count is unchanged: the numerosity moves.
            self.remove_macro(i);
        }
        self.pinned[0] = super::NONE;
    }
}
