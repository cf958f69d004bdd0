//! The niche GA in the action set: time stamps, tournament selection,
//! crossover, niche mutation, GA subsumption and insertion with deletion.

use super::mutation::{self, MutationRates};
use super::{params::XcsCrossover, Xcs, XcsClassifier, XcsMutation, NONE};
use crate::message::mask;
use crate::rng::EngineRng;
use crate::strength::Strength;

impl<S: Strength, const N: usize, R: EngineRng> Xcs<S, N, R> {
    /// Runs the GA in the action set `which`, of input `bits`, when its
    /// numerosity-weighted mean time stamp lies more than `theta_GA` explore
    /// steps back.
    pub(super) fn run_ga(&mut self, which: usize, bits: u32) {
        if self.sets[which].is_empty() {
            return;
        }
        let now = self.stats.explore_steps;
        let (mut stamps, mut count) = (0u64, 0u64);
        for &i in self.sets[which].iter() {
            let c = &self.population[i as usize];
            stamps += c.time_stamp as u64 * c.numerosity as u64;
            count += c.numerosity as u64;
        }
        if (now as u64) * count <= stamps + self.params.theta_ga as u64 * count {
            return;
        }
        self.stats.ga_runs = self.stats.ga_runs.wrapping_add(1);
        for &i in self.sets[which].iter() {
            self.population[i as usize].time_stamp = now;
        }
        let first = self.select(which);
        let second = self.select(which);
        let (p1, p2) = (self.population[first], self.population[second]);
        let mut children = [p1, p2];
        // A child is one micro-classifier: it starts from its parent's
        // fitness per micro-classifier (as Butz's XCSJava copies a parent;
        // the 2002 description leaves the copy's fitness unsaid), then takes
        // the reduction below. The macro fitness instead left 3 of 20 runs
        // of the 6-multiplexer (seeds 1-10, I16F16 and f32, host-sim) at
        // 0.998-0.999 after 25,000 pairs; per micro-classifier, all 20 at 1.000.
        for child in children.iter_mut() {
            child.fitness = child.fitness.div_count(child.numerosity as u32);
            child.numerosity = 1;
            child.experience = 0;
        }
        if self.chance(self.rates.chi) {
            // Crossover: both take the parents' mean prediction, error and
            // fitness (per micro-classifier).
            self.crossover(&mut children);
            let arith = &mut self.stats.arith;
            let half = self.rates.half;
            let prediction = p1
                .prediction
                .mul(half, arith)
                .add(p2.prediction.mul(half, arith), arith);
            let error = p1
                .error
                .mul(half, arith)
                .add(p2.error.mul(half, arith), arith);
            let (f1, f2) = (children[0].fitness, children[1].fitness);
            let fitness = f1.mul(half, arith).add(f2.mul(half, arith), arith);
            for child in children.iter_mut() {
                child.prediction = prediction;
                child.error = error;
                child.fitness = fitness;
            }
        }
        for child in children.iter_mut() {
            child.fitness = child
                .fitness
                .portion(self.rates.fitness_reduction, &mut self.stats.arith);
            self.mutate(child, bits);
        }
        self.pinned = [first as u16, second as u16];
        for child in children {
            self.insert_offspring(child);
        }
        self.pinned = [NONE; 2];
        self.enforce_bound();
    }

    /// A child: absorbed by a parent that subsumes it (GA subsumption), or
    /// inserted. A parent deleted in the meantime subsumes nothing.
    pub(super) fn insert_offspring(&mut self, child: XcsClassifier<S>) {
        if self.params.ga_subsumption {
            for k in 0..2 {
                let parent = self.pinned[k];
                if parent == NONE {
                    continue;
                }
                let p = self.population[parent as usize];
                if self.does_subsume(&p, &child) {
                    let p = &mut self.population[parent as usize];
                    p.numerosity = p.numerosity.saturating_add(1);
                    self.micro += 1;
                    self.stats.subsumptions = self.stats.subsumptions.wrapping_add(1);
                    return;
                }
            }
        }
        self.insert(child);
    }

    /// Tournament selection over the set's micro-classifiers: each takes
    /// part with probability `tournament`; the one of the highest fitness
    /// per micro-classifier wins (the first on a tie). Drawn again until
    /// someone takes part.
    fn select(&mut self, which: usize) -> usize {
        loop {
            let mut winner: Option<(usize, S)> = None;
            for k in 0..self.sets[which].len() {
                let i = self.sets[which][k] as usize;
                let c = self.population[i];
                let mut takes_part = false;
                for _ in 0..c.numerosity {
                    if self.chance(self.rates.tournament) {
                        takes_part = true;
                        break;
                    }
                }
                if takes_part {
                    let fitness = c.fitness.div_count(c.numerosity as u32);
                    if winner.is_none_or(|(_, f)| fitness > f) {
                        winner = Some((i, fitness));
                    }
                }
            }
            if let Some((i, _)) = winner {
                return i;
            }
        }
    }

    /// Crosses the two children's conditions over.
    fn crossover(&mut self, children: &mut [XcsClassifier<S>; 2]) {
        let width = self.width as u32;
        let swap = match self.params.crossover {
            XcsCrossover::TwoPoint => {
                let (a, b) = (self.below(width + 1), self.below(width + 1));
                let (low, high) = if a <= b { (a, b) } else { (b, a) };
                mask(high as u8) & !mask(low as u8)
            }
            XcsCrossover::Uniform => self.rng.next_u32() & mask(self.width),
        };
        let [x, y] = children;
        let (xc, yc) = (x.condition, y.condition);
        x.condition.care = (xc.care & !swap) | (yc.care & swap);
        x.condition.value = (xc.value & !swap) | (yc.value & swap);
        y.condition.care = (yc.care & !swap) | (xc.care & swap);
        y.condition.value = (yc.value & !swap) | (xc.value & swap);
    }

    /// Niche mutation: at each position with probability `mu` a `0` or `1`
    /// becomes `#` and a `#` the input's bit, so the child still matches
    /// `bits`; the action becomes another one with probability `mu`. Under
    /// self-adaptive mutation the condition and the action each mutate with
    /// the child's own rate, adapted first.
    fn mutate(&mut self, child: &mut XcsClassifier<S>, bits: u32) {
        let (condition_rate, action_rate) = match self.params.mutation {
            XcsMutation::Fixed => (self.rates.mu, self.rates.mu),
            XcsMutation::SelfAdaptive => {
                let own = child.mutation;
                let condition = mutation::adapt(own.condition(), self.rng.next_u32());
                let action = mutation::adapt(own.action(), self.rng.next_u32());
                child.mutation = MutationRates::new(condition, action);
                (mutation::threshold(condition), mutation::threshold(action))
            }
        };
        for position in 0..self.width {
            if self.chance(condition_rate) {
                let bit = 1u32 << position;
                child.condition.care ^= bit;
            }
        }
        child.condition.value = bits & child.condition.care;
        if self.actions > 1 && self.chance(action_rate) {
            let shift = 1 + self.below(self.actions as u32 - 1) as u8;
            child.action = (child.action + shift) % self.actions;
        }
    }
}
