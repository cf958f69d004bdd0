//! The population: insertion that merges identical classifiers, and
//! deletion by action-set size and fitness (Butz and Wilson's DELETION VOTE)
//! that keeps the micro-population within `max_population`.

use super::{Xcs, XcsClassifier, NONE};
use crate::rng::EngineRng;
use crate::strength::Strength;

impl<S: Strength, const N: usize, R: EngineRng> Xcs<S, N, R> {
    /// Adds one micro-classifier: to an identical macro-classifier's
    /// numerosity if there is one, else in a new slot (deleting first when
    /// every slot is taken). Does not enforce the micro bound: see
    /// [`Xcs::enforce_bound`].
    pub(super) fn insert(&mut self, classifier: XcsClassifier<S>) {
        if let Some(twin) = self
            .population
            .iter_mut()
            .find(|c| c.same_rule(&classifier))
        {
            twin.numerosity = twin.numerosity.saturating_add(1);
            self.micro += 1;
            return;
        }
        while self.population.is_full() {
            self.delete_one();
        }
        let pushed = self.population.push(XcsClassifier {
            numerosity: 1,
            ..classifier
        });
        debug_assert!(pushed.is_ok());
        self.micro += 1;
    }

    /// Deletes micro-classifiers until at most `max_population` remain.
    pub(super) fn enforce_bound(&mut self) {
        while self.micro > self.params.max_population {
            self.delete_one();
        }
    }

    /// The deletion vote of `c`: `as * num`, times `F_mean / (F / num)` for
    /// an experienced classifier whose fitness per micro-classifier is
    /// below `delta * F_mean` (`unfit`, from [`Xcs::unfit_below`]).
    pub(super) fn vote(&self, c: &XcsClassifier<S>, mean_fitness: S, unfit: S) -> S::Wide {
        let base = S::wide_mul_count(c.action_set_size.widen(), c.numerosity as u32);
        if c.experience > self.params.theta_del && c.fitness.share_below(c.numerosity as u32, unfit)
        {
            let per_micro = c.fitness.div_count(c.numerosity as u32);
            return S::wide_mul_ratio(base, mean_fitness, per_micro);
        }
        base
    }

    /// The fitness per micro-classifier below which an experienced
    /// classifier's vote grows: `delta * F_mean`.
    pub(super) fn unfit_below(&self, mean_fitness: S) -> S {
        self.rates.delta.mul_in_range(mean_fitness)
    }

    /// Deletes one micro-classifier, drawn with probability proportional to
    /// its deletion vote.
    pub(super) fn delete_one(&mut self) {
        if self.population.is_empty() {
            return;
        }
        let fitness = S::wide_sum(self.population.iter().map(|c| c.fitness));
        let mean = S::wide_mean(fitness, self.micro, &mut self.stats.arith);
        let unfit = self.unfit_below(mean);
        let mut total = S::WIDE_ZERO;
        for c in self.population.iter() {
            total = total + self.vote(c, mean, unfit);
        }
        let point = S::wide_scale_u32(total, self.rng.next_u32());
        let mut sum = S::WIDE_ZERO;
        let mut victim = self.population.len() - 1;
        for (i, c) in self.population.iter().enumerate() {
            sum = sum + self.vote(c, mean, unfit);
            if sum > point {
                victim = i;
                break;
            }
        }
        self.stats.deletions = self.stats.deletions.wrapping_add(1);
        self.micro -= 1;
        if self.population[victim].numerosity > 1 {
            self.population[victim].numerosity -= 1;
        } else {
            self.remove_macro(victim);
        }
    }

    /// Removes the macro-classifier at `index` (its numerosity already taken
    /// off `micro`), keeping the sets' and the pinned indices valid: the
    /// last classifier moves into the hole.
    pub(super) fn remove_macro(&mut self, index: usize) {
        let last = self.population.len() - 1;
        self.population.swap_remove(index);
        let (index, last) = (index as u16, last as u16);
        let moved = |x: &mut u16| {
            if *x == last {
                *x = index;
            }
        };
        for set in self.sets.iter_mut() {
            set.retain(|&x| x != index);
            set.iter_mut().for_each(moved);
        }
        for pin in self.pinned.iter_mut() {
            if *pin == index {
                *pin = NONE;
            } else {
                moved(pin);
            }
        }
    }
}
