//! One classifier system: the performance cycle, credit and discovery together.
//!
//! A learning step runs the paper's cycle: match every classifier against the
//! message list (step 1), cover if nothing matches, hold the auction (eq. 1),
//! settle payments and taxes (eqs. 2 to 4, bucket brigade), and post the
//! winning action (steps 2 to 4). [`ClassifierSystem::reward`] then credits the
//! winners, and every `ga_period` learning steps the GA runs. Exploit steps
//! take the highest bid and change nothing.
//!
//! ```
//! use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength, I16F16};
//!
//! let shape = Shape::new(4, 1).unwrap();
//! let mut lcs: ClassifierSystem<I16F16, 32> =
//!     ClassifierSystem::new(shape, Params::default(), 42).unwrap();
//! let input = Message::from_str_bits("1010").unwrap();
//! let decision = lcs.step(&[input], Mode::Explore).unwrap();
//! // Reward the rule that fired if its action was the first bit of the input.
//! if decision.action.bit(0) == input.bit(0) {
//!     lcs.reward(I16F16::from_f32(100.0));
//! }
//! lcs.end_episode();
//! assert_eq!(lcs.stats().steps, 1);
//! ```

use crate::auction::{bid, choose, noisy_bid};
use crate::classifier::{Classifier, RuleBase, Shape};
use crate::credit::{settle, share, Rates};
use crate::discovery::{cover, offspring, random_action, random_condition, select_parent, victim};
use crate::error::Error;
use crate::message::Message;
use crate::params::{Credit, Params, Selection};
use crate::rng::Xoshiro128;
use crate::strength::{Arith, Strength};
use core::fmt;

/// Whether a step learns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Explore and learn: noisy or roulette auction, credit, covering, GA.
    Explore,
    /// Frozen: the highest bid wins and no strength or rule changes.
    Exploit,
}

/// What one step decided.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Decision<S> {
    /// The action posted for the effectors.
    pub action: Message,
    /// Population index of the winning (top) classifier; `None` when nothing
    /// matched (an exploit step, or an empty message list) and the action is
    /// random.
    pub winner: Option<u16>,
    /// Number of matched classifiers.
    pub matched: u16,
    /// The winner's bid (eq. 1, without noise).
    pub bid: S,
    /// Whether covering created a classifier on this step.
    pub covered: bool,
}

/// Running counts of what the system did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Stats {
    /// Steps taken, learning or not.
    pub steps: u32,
    /// Learning steps.
    pub learning_steps: u32,
    /// Classifiers created by covering.
    pub covers: u32,
    /// GA invocations.
    pub ga_runs: u32,
    /// Saturations and rounding losses in strength arithmetic.
    pub arith: Arith,
}

/// A classifier system of at most `N` classifiers with strengths of type `S`.
#[derive(Clone, Debug)]
pub struct ClassifierSystem<S: Strength, const N: usize> {
    shape: Shape,
    params: Params,
    rates: Rates<S>,
    population: heapless::Vec<Classifier<S>, N>,
    /// Scratch: the match set of the current step (ascending indices).
    matched: heapless::Vec<u16, N>,
    /// Scratch: auction bids, parallel to `matched`.
    bids: heapless::Vec<S, N>,
    /// Winners of the current step (ascending indices); reward goes to them.
    winners: heapless::Vec<u16, N>,
    /// Winners of the previous step in this episode: the brigade pays them.
    previous: heapless::Vec<u16, N>,
    rng: Xoshiro128,
    stats: Stats,
    since_ga: u32,
}

impl<S: Strength, const N: usize> ClassifierSystem<S, N> {
    const CAPACITY_FITS_INDICES: () = assert!(N > 0 && N <= u16::MAX as usize);

    /// A system with a full random population (SCS initialisation), seeded by `seed`.
    pub fn new(shape: Shape, params: Params, seed: u64) -> Result<Self, Error> {
        let () = Self::CAPACITY_FITS_INDICES;
        let mut system = Self::empty(shape, params, seed)?;
        let strength = S::from_f32(params.initial_strength);
        for _ in 0..N {
            let condition =
                random_condition(shape.condition_bits, params.dont_care, &mut system.rng);
            let action = random_action(shape.action_bits, &mut system.rng);
            // Exactly N pushes into a capacity of N.
            let _ = system.population.push(Classifier {
                condition,
                action,
                strength,
            });
        }
        Ok(system)
    }

    /// A system with no classifiers: covering creates them as inputs arrive.
    pub fn empty(shape: Shape, params: Params, seed: u64) -> Result<Self, Error> {
        let () = Self::CAPACITY_FITS_INDICES;
        Shape::new(shape.condition_bits, shape.action_bits)?;
        params.validate()?;
        Ok(Self {
            shape,
            params,
            rates: Rates::from_params(&params),
            population: heapless::Vec::new(),
            matched: heapless::Vec::new(),
            bids: heapless::Vec::new(),
            winners: heapless::Vec::new(),
            previous: heapless::Vec::new(),
            rng: Xoshiro128::from_u64(seed),
            stats: Stats::default(),
            since_ga: 0,
        })
    }

    /// One performance cycle on the message list `messages`.
    ///
    /// A classifier matches when it matches any message. Messages of another
    /// width than the system's condition are refused.
    pub fn step(&mut self, messages: &[Message], mode: Mode) -> Result<Decision<S>, Error> {
        if messages
            .iter()
            .any(|m| m.len() != self.shape.condition_bits)
        {
            return Err(Error::ShapeMismatch);
        }
        self.stats.steps = self.stats.steps.saturating_add(1);
        let learning = mode == Mode::Explore;
        self.collect_matches(messages);
        let mut covered = false;
        if learning {
            if let Some(&message) = messages.first() {
                if self.needs_cover() {
                    self.insert_cover(message);
                    covered = true;
                }
            }
        }
        if self.matched.is_empty() {
            self.winners.clear();
            // No rule fires: act at random, as an animat without a rule would
            // (a fixed default action walks a frozen animat into a wall forever).
            let action = random_action(self.shape.action_bits, &mut self.rng);
            return Ok(Decision {
                action,
                winner: None,
                matched: 0,
                bid: S::ZERO,
                covered,
            });
        }
        let top = self.auction(learning);
        let top_index = self.matched[top];
        let top_rule = self.population[top_index as usize];
        let winning_bid = bid(&top_rule, &self.rates, &mut self.stats.arith);
        self.winners.clear();
        match self.params.credit {
            Credit::Winner => {
                let _ = self.winners.push(top_index);
            }
            Credit::ActionSet => {
                for &i in &self.matched {
                    if self.population[i as usize].action == top_rule.action {
                        let _ = self.winners.push(i);
                    }
                }
            }
        }
        if learning {
            settle(
                &mut self.population,
                &self.matched,
                &self.winners,
                &self.previous,
                &self.rates,
                &mut self.stats.arith,
            );
            self.stats.learning_steps = self.stats.learning_steps.saturating_add(1);
            // Copies the winners only: `clone_from` builds and moves a whole Vec.
            self.previous.clear();
            let _ = self.previous.extend_from_slice(&self.winners);
            self.since_ga += 1;
            if self.since_ga >= self.params.ga_period {
                self.since_ga = 0;
                self.run_ga();
            }
        } else {
            // An exploit step neither pays nor is paid: it breaks the chain.
            self.winners.clear();
            self.previous.clear();
        }
        Ok(Decision {
            action: top_rule.action,
            winner: Some(top_index),
            matched: self.matched.len() as u16,
            bid: winning_bid,
            covered,
        })
    }

    /// Credits the last learning step's winners with `reward` (eq. 2's `R`),
    /// shared equally. Ignored after an exploit step.
    pub fn reward(&mut self, reward: S) {
        share(
            &mut self.population,
            &self.winners,
            reward,
            &mut self.stats.arith,
        );
    }

    /// Ends an episode: the next step's bid is paid to no one.
    pub fn end_episode(&mut self) {
        self.previous.clear();
        self.winners.clear();
    }

    /// The classifiers.
    pub fn classifiers(&self) -> &[Classifier<S>] {
        &self.population
    }

    /// The system's widths.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The parameters in force.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Counts since construction.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Restarts the random stream from `seed`, keeping the rules: two systems
    /// with the same rules and the same seed then behave alike.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Xoshiro128::from_u64(seed);
        self.since_ga = 0;
        self.end_episode();
    }

    /// A copy of the rule base.
    pub fn snapshot(&self) -> RuleBase<S, N> {
        RuleBase {
            shape: self.shape,
            classifiers: self.population.clone(),
        }
    }

    /// Replaces the rule base after checking it; on error nothing changes.
    pub fn restore(&mut self, rules: &RuleBase<S, N>) -> Result<(), Error> {
        if rules.shape != self.shape {
            return Err(Error::ShapeMismatch);
        }
        rules.validate()?;
        self.population.clone_from(&rules.classifiers);
        self.end_episode();
        Ok(())
    }

    fn collect_matches(&mut self, messages: &[Message]) {
        self.matched.clear();
        if let [message] = messages {
            // The common case, one message, with the masks alone: `step` checked
            // its width, and every condition has the shape's width (built so,
            // and `restore` checks it).
            let bits = message.bits();
            for (index, classifier) in self.population.iter().enumerate() {
                let condition = &classifier.condition;
                if (bits ^ condition.value()) & condition.care() == 0 {
                    let _ = self.matched.push(index as u16);
                }
            }
            return;
        }
        for (index, classifier) in self.population.iter().enumerate() {
            if messages.iter().any(|&m| classifier.condition.matches(m)) {
                // At most N classifiers, so the match set cannot overflow.
                let _ = self.matched.push(index as u16);
            }
        }
    }

    fn mean_strength(&mut self) -> S {
        let total = S::wide_sum(self.population.iter().map(|c| c.strength));
        S::wide_mean(total, self.population.len() as u32, &mut self.stats.arith)
    }

    fn needs_cover(&mut self) -> bool {
        if self.matched.is_empty() {
            return true;
        }
        if self.rates.cover_threshold == S::ZERO {
            return false;
        }
        let population = &self.population;
        let matched_total = S::wide_sum(
            self.matched
                .iter()
                .map(|&i| population[i as usize].strength),
        );
        let n = population.len() as u32;
        let rate = self.rates.cover_threshold;
        let threshold =
            |total, arith: &mut Arith| S::wide_mean(total, n, arith).portion(rate, arith).widen();
        // `threshold` is non-decreasing in the total (each rounding is, and the
        // rate is not negative), so bounds on the total that put both ends on
        // one side decide the test. With no event at either end and a positive
        // low end, the exact total counts none either.
        if let Some((low, high)) = S::wide_sum_bounds(population.iter().map(|c| c.strength)) {
            let mut events = Arith::default();
            let (floor, ceiling) = (threshold(low, &mut events), threshold(high, &mut events));
            if events == Arith::default() && floor > S::WIDE_ZERO {
                if matched_total < floor {
                    return true;
                }
                if matched_total >= ceiling {
                    return false;
                }
            }
        }
        let total = S::wide_sum(population.iter().map(|c| c.strength));
        matched_total < threshold(total, &mut self.stats.arith)
    }

    fn insert_cover(&mut self, message: Message) {
        let strength = if self.population.is_empty() || !self.params.inherit_strength {
            S::from_f32(self.params.initial_strength)
        } else {
            self.mean_strength()
        };
        let (population, matched) = (&self.population, &self.matched);
        let advocated = |action| {
            matched
                .iter()
                .any(|&i| population[i as usize].action == action)
        };
        let child = cover(
            message,
            self.shape,
            self.params.dont_care,
            strength,
            advocated,
            &mut self.rng,
        );
        let index = self.insert(child);
        self.stats.covers = self.stats.covers.saturating_add(1);
        // Keep the match set ascending and free of the replaced classifier.
        self.matched.retain(|&i| i != index);
        let at = self
            .matched
            .iter()
            .position(|&i| i > index)
            .unwrap_or(self.matched.len());
        let _ = self.matched.insert(at, index);
    }

    /// Adds `child`, replacing a weak classifier by crowding when full.
    /// Returns its index.
    fn insert(&mut self, child: Classifier<S>) -> u16 {
        match self.population.push(child) {
            Ok(()) => (self.population.len() - 1) as u16,
            Err(child) => {
                let index = victim(&self.population, &child, &self.params, &mut self.rng);
                self.population[index] = child;
                let index = index as u16;
                // The replaced rule no longer earns or pays.
                self.winners.retain(|&i| i != index);
                self.previous.retain(|&i| i != index);
                index
            }
        }
    }

    /// Fills `bids` for the match set and returns the top winner's position in it.
    fn auction(&mut self, learning: bool) -> usize {
        let arith = &mut self.stats.arith;
        self.bids.clear();
        for &i in &self.matched {
            let b = bid(&self.population[i as usize], &self.rates, arith);
            let b = if learning {
                noisy_bid(b, self.rates.bid_noise, &mut self.rng, arith)
            } else {
                b
            };
            let _ = self.bids.push(b);
        }
        let uniform = learning
            && self.params.explore_uniform > 0.0
            && self.rng.chance(self.params.explore_uniform);
        let selection = match (learning, uniform) {
            (false, _) => None,
            (true, true) => Some(Selection::Uniform),
            (true, false) => Some(self.params.selection),
        };
        choose::<S, N>(
            &self.population,
            &self.matched,
            &self.bids,
            self.params.credit,
            selection,
            &mut self.rng,
        )
    }

    fn run_ga(&mut self) {
        if self.population.len() < 2 {
            return;
        }
        self.stats.ga_runs = self.stats.ga_runs.saturating_add(1);
        for _ in 0..self.params.ga_pairs {
            let arith = &mut self.stats.arith;
            let (a, b) = if self.params.niche_ga && !self.matched.is_empty() {
                let niche = &self.matched;
                let pick = |rng: &mut Xoshiro128| {
                    niche[select_parent(
                        niche.len(),
                        |i| self.population[niche[i] as usize].strength,
                        rng,
                    )] as usize
                };
                (pick(&mut self.rng), pick(&mut self.rng))
            } else {
                let all = |i: usize| self.population[i].strength;
                (
                    select_parent(self.population.len(), all, &mut self.rng),
                    select_parent(self.population.len(), all, &mut self.rng),
                )
            };
            let children = offspring(
                &self.population[a],
                &self.population[b],
                &self.params,
                &mut self.rng,
                arith,
            );
            if self.params.conserve_strength && self.params.inherit_strength {
                let distinct: &[usize] = if a == b { &[a] } else { &[a, b] };
                for &parent in distinct {
                    let s = self.population[parent].strength;
                    self.population[parent].strength = s.sub(s.div_count(2), arith);
                }
            }
            for child in children {
                self.insert(child);
            }
        }
    }
}

impl<S: Strength, const N: usize> fmt::Display for ClassifierSystem<S, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for classifier in &self.population {
            writeln!(f, "{classifier}")?;
        }
        Ok(())
    }
}
