//! Wilson's XCS, the accuracy-based learner, beside the strength-based
//! [`ClassifierSystem`](crate::ClassifierSystem).
//!
//! It follows Butz and Wilson, "An algorithmic description of XCS" (2002):
//! macro-classifiers with prediction, error, fitness, numerosity,
//! experience, action-set size estimate and time stamp; a match set covered
//! until `theta_mna` actions are present; a fitness-weighted prediction
//! array; the MAM update; accuracy `kappa = alpha (eps / eps0)^-nu`,
//! relative accuracy and fitness; a niche GA in the action set with
//! tournament selection, crossover, niche mutation and GA subsumption;
//! action-set subsumption; deletion by action-set size and fitness. The
//! population is bounded in micro-classifiers (`max_population`, XCS's `N`)
//! and held in `N` macro-classifier slots of a static array.
//!
//! Two phases, for single- and multi-step problems alike: [`Xcs::decide`]
//! chooses an action and remembers its action set, [`Xcs::reward`] pays it.
//! A single-step problem (the multiplexer) calls `reward(r, true)` after
//! every decision; a multi-step one calls `reward(r, false)` until the last
//! step of the problem. The action set of a step is updated with
//! `P = r + gamma max PA` when the next decision's prediction array is
//! known, and the last one with `r` at the end of the problem. Exploit
//! decisions (`explore == false`) take the best action and run no GA; with
//! [`XcsParams::exploit_updates`] (off in [`XcsParams::DEFAULT`], on in
//! XCSF and for multi-step problems) they update their action sets as
//! explore ones do. They cover
//! either way, so that every input gets an answer.
//!
//! ```
//! use lcs_nostd::xcs::{Xcs, XcsParams};
//! use lcs_nostd::{Message, Strength, I16F16};
//!
//! # fn main() -> Result<(), lcs_nostd::xcs::XcsError> {
//! // The 3-multiplexer: bit 0 addresses bit 1 or bit 2.
//! let mut xcs: Xcs<I16F16, 64> = Xcs::new(XcsParams { max_population: 60, ..XcsParams::default() }, 3, 2, 7)?;
//! let answer = |bits: u32| (bits >> (1 + (bits & 1))) & 1;
//! for step in 0..3000u32 {
//!     let bits = step.wrapping_mul(2_654_435_761) >> 29;
//!     let decision = xcs.decide(Message::new(bits, 3).unwrap(), true)?;
//!     let right = decision.action as u32 == answer(bits);
//!     xcs.reward(I16F16::from_f32(if right { 1000.0 } else { 0.0 }), true)?;
//! }
//! // Every input is now answered right.
//! for bits in 0..8 {
//!     let decision = xcs.decide(Message::new(bits, 3).unwrap(), false)?;
//!     assert_eq!(decision.action as u32, answer(bits));
//!     xcs.reward(I16F16::from_f32(1000.0), true)?;
//! }
//! assert!(xcs.micro_population() <= 60);
//! # Ok(())
//! # }
//! ```

mod classifier;
mod credit;
mod discovery;
mod matching;
pub mod multiplexer;
pub mod mutation;
mod params;
mod population;

pub use classifier::XcsClassifier;
pub use params::{
    XcsCrossover, XcsError, XcsMutation, XcsParam, XcsParamError, XcsParams, MAX_ACTIONS,
};

use crate::message::{mask, Message};
use crate::rng::{EngineRng, Xoshiro128};
use crate::strength::{Arith, Strength};
use params::Rates;

/// What [`Xcs::decide`] chose.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Decision<S> {
    /// The action, below the learner's number of actions.
    pub action: u8,
    /// The prediction array's value for it.
    pub prediction: S,
    /// Whether it was an explore decision.
    pub explore: bool,
}

/// Counters of an [`Xcs`] learner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct XcsStats {
    /// Explore decisions (XCS's time `t`).
    pub explore_steps: u32,
    /// Exploit decisions.
    pub exploit_steps: u32,
    /// Classifiers created by covering.
    pub covers: u32,
    /// GA invocations.
    pub ga_runs: u32,
    /// Micro-classifiers absorbed by GA or action-set subsumption.
    pub subsumptions: u32,
    /// Micro-classifiers deleted.
    pub deletions: u32,
    /// Saturations and rounding losses of the updates. Accuracies below
    /// the type's resolution (a kappa that rounds to zero) are not counted:
    /// they lie below any fitness the type can tell apart.
    pub arith: Arith,
}

impl XcsStats {
    /// Nothing counted yet (also the `Default`), usable in `const` contexts.
    pub const ZERO: XcsStats = XcsStats {
        explore_steps: 0,
        exploit_steps: 0,
        covers: 0,
        ga_runs: 0,
        subsumptions: 0,
        deletions: 0,
        arith: Arith {
            saturations: 0,
            rounding_losses: 0,
        },
    };
}

/// Indices of the three sets kept in [`Xcs::sets`].
const MATCH: usize = 0;
const ACTION: usize = 1;
const PREVIOUS: usize = 2;

/// An index no classifier has.
const NONE: u16 = u16::MAX;

/// Wilson's XCS with at most `N` macro-classifiers of strength type `S`,
/// drawing from a generator `R` ([`Xoshiro128`] unless named).
#[derive(Clone, Debug)]
pub struct Xcs<S: Strength, const N: usize, R = Xoshiro128> {
    params: XcsParams,
    rates: Rates<S>,
    width: u8,
    actions: u8,
    theta_mna: u8,
    population: heapless::Vec<XcsClassifier<S>, N>,
    /// The sum of the numerosities.
    micro: u32,
    /// The match set, the action set and the previous step's action set:
    /// indices into `population`, kept valid as classifiers are removed.
    sets: [heapless::Vec<u16, N>; 3],
    /// Two indices (the GA's parents) kept valid like the sets; [`NONE`]
    /// once removed.
    pinned: [u16; 2],
    /// The prediction array of the last decision, and which actions it holds.
    prediction: [S; MAX_ACTIONS],
    present: u32,
    input: u32,
    previous_input: u32,
    previous_reward: S,
    /// Whether the waiting previous action set was an explore decision's
    /// (only those run the GA).
    previous_explore: bool,
    /// The last decision awaits its reward, and whether it explored (two
    /// flags, not an `Option`, so that a vacant learner is all zero bytes).
    pending: bool,
    pending_explore: bool,
    rng: R,
    stats: XcsStats,
}

impl<S: Strength, const N: usize, R: EngineRng> Xcs<S, N, R> {
    /// An empty learner (covering creates the classifiers) for inputs of
    /// `width` bits and `actions` actions, seeded by `seed`.
    ///
    /// # Errors
    ///
    /// [`XcsError::Param`] for parameters [`XcsParams::validate_for`]
    /// refuses or a `theta_mna` above `actions`; [`XcsError::Width`],
    /// [`XcsError::Actions`], [`XcsError::Capacity`] for a width, a number
    /// of actions or a capacity `N` out of range.
    pub fn new(params: XcsParams, width: u8, actions: u8, seed: u64) -> Result<Self, XcsError> {
        let mut xcs = Self::holding(R::seed_from_u64(seed));
        xcs.restart(params, width, actions, seed)?;
        Ok(xcs)
    }

    /// Makes this learner what [`Xcs::new`] would return, in place, field
    /// by field, with no copy of the learner on the stack (an
    /// [`XcsSlot`] starts in its static this way).
    ///
    /// # Errors
    ///
    /// As [`Xcs::new`]; the learner is then unchanged.
    pub fn restart(
        &mut self,
        params: XcsParams,
        width: u8,
        actions: u8,
        seed: u64,
    ) -> Result<(), XcsError> {
        Self::check(&params, width, actions)?;
        self.theta_mna = if params.theta_mna == 0 {
            actions
        } else {
            params.theta_mna
        };
        self.params = params;
        self.rates = Rates::new(&params);
        self.width = width;
        self.actions = actions;
        self.population.clear();
        self.micro = 0;
        for set in &mut self.sets {
            set.clear();
        }
        self.pinned = [NONE; 2];
        self.prediction = [S::ZERO; MAX_ACTIONS];
        self.present = 0;
        self.input = 0;
        self.previous_input = 0;
        self.previous_reward = S::ZERO;
        self.previous_explore = false;
        self.pending = false;
        self.pending_explore = false;
        self.rng = R::seed_from_u64(seed);
        self.stats = XcsStats::ZERO;
        Ok(())
    }

    /// What [`Xcs::restart`] refuses, checked without touching a learner
    /// (so that a caller starting several can refuse before starting any).
    ///
    /// # Errors
    ///
    /// As [`Xcs::new`].
    pub fn check(params: &XcsParams, width: u8, actions: u8) -> Result<(), XcsError> {
        params.validate_for::<S>()?;
        if width == 0 || width as u32 > crate::message::MAX_BITS {
            return Err(XcsError::Width);
        }
        if actions == 0 || actions as usize > MAX_ACTIONS {
            return Err(XcsError::Actions);
        }
        if N == 0 || N >= NONE as usize {
            return Err(XcsError::Capacity);
        }
        if params.theta_mna > actions {
            return Err(XcsError::Param(XcsParamError::Range(XcsParam::ThetaMna)));
        }
        Ok(())
    }

    /// A learner that must not run until [`Xcs::restart`], drawing from
    /// `rng`: all zero bytes but the generator (const, for a static).
    const fn holding(rng: R) -> Self {
        Self {
            params: XcsParams::VACANT,
            rates: Rates::VACANT,
            width: 0,
            actions: 0,
            theta_mna: 0,
            population: heapless::Vec::new(),
            micro: 0,
            sets: [
                heapless::Vec::new(),
                heapless::Vec::new(),
                heapless::Vec::new(),
            ],
            pinned: [0; 2],
            prediction: [S::ZERO; MAX_ACTIONS],
            present: 0,
            input: 0,
            previous_input: 0,
            previous_reward: S::ZERO,
            previous_explore: false,
            pending: false,
            pending_explore: false,
            rng,
            stats: XcsStats::ZERO,
        }
    }

    /// Chooses an action for `input`: on an explore decision a uniform one
    /// among those the match set advocates, on an exploit decision the one
    /// of the highest prediction (the lowest on a tie). A decision that
    /// continues a multi-step problem first updates the previous step's
    /// action set with `P = r + gamma max PA` (an exploit decision only with
    /// [`XcsParams::exploit_updates`]), and runs the GA in it if that step
    /// explored.
    ///
    /// # Errors
    ///
    /// [`XcsError::ShapeMismatch`] for an input of another width,
    /// [`XcsError::RewardDue`] when the last decision has not had its
    /// [`Xcs::reward`]; the learner is then unchanged.
    pub fn decide(&mut self, input: Message, explore: bool) -> Result<Decision<S>, XcsError> {
        if input.len() != self.width {
            return Err(XcsError::ShapeMismatch);
        }
        if self.pending {
            return Err(XcsError::RewardDue);
        }
        let bits = input.bits();
        self.input = bits;
        if explore {
            self.stats.explore_steps = self.stats.explore_steps.wrapping_add(1);
        } else {
            self.stats.exploit_steps = self.stats.exploit_steps.wrapping_add(1);
        }
        self.match_and_cover(bits);
        self.prediction_array();
        let action = if explore {
            self.random_present_action()
        } else {
            self.best_action()
        };
        self.form_action_set(action);
        if (explore || self.params.exploit_updates) && !self.sets[PREVIOUS].is_empty() {
            let max = self.max_prediction();
            let payoff = {
                let arith = &mut self.stats.arith;
                self.previous_reward
                    .add(self.rates.gamma.mul(max, arith), arith)
            };
            self.update_set(PREVIOUS, payoff);
            if self.previous_explore {
                self.run_ga(PREVIOUS, self.previous_input);
            }
        }
        self.sets[PREVIOUS].clear();
        self.pending = true;
        self.pending_explore = explore;
        Ok(Decision {
            action,
            prediction: self.prediction[action as usize],
            explore,
        })
    }

    /// Answers `input` as an exploit decision would, without covering: the
    /// population, the waiting action sets and the random stream stay as
    /// they are unless nothing matches, when the answer is a uniform draw
    /// among all actions ([`Xcs::prediction_of`] is then `None` for every
    /// action). No reward follows it. What a frozen learner runs.
    ///
    /// # Errors
    ///
    /// [`XcsError::ShapeMismatch`] for an input of another width,
    /// [`XcsError::RewardDue`] when the last decision has not had its
    /// [`Xcs::reward`]; the learner is then unchanged.
    pub fn answer(&mut self, input: Message) -> Result<Decision<S>, XcsError> {
        if input.len() != self.width {
            return Err(XcsError::ShapeMismatch);
        }
        if self.pending {
            return Err(XcsError::RewardDue);
        }
        self.stats.exploit_steps = self.stats.exploit_steps.wrapping_add(1);
        let present = self.match_set(input.bits());
        self.prediction_array();
        let action = if present == 0 {
            self.random_present_action()
        } else {
            self.best_action()
        };
        Ok(Decision {
            action,
            prediction: self.prediction[action as usize],
            explore: false,
        })
    }

    /// Pays the last decision `reward`. At the end of a problem
    /// (`end_of_problem`) its action set is updated with `reward`, and the
    /// GA runs in it after an explore decision; before the end, the set
    /// waits for the next decision's prediction array. After an exploit
    /// decision with [`XcsParams::exploit_updates`] off nothing changes.
    ///
    /// # Errors
    ///
    /// [`XcsError::NoDecision`] when no decision awaits a reward.
    pub fn reward(&mut self, reward: S, end_of_problem: bool) -> Result<(), XcsError> {
        if !core::mem::take(&mut self.pending) {
            return Err(XcsError::NoDecision);
        }
        let explore = self.pending_explore;
        if explore || self.params.exploit_updates {
            if end_of_problem {
                self.update_set(ACTION, reward);
                if explore {
                    self.run_ga(ACTION, self.input);
                }
            } else {
                let (action, previous) = self.sets.split_at_mut(PREVIOUS);
                previous[0].clone_from(&action[ACTION]);
                self.previous_reward = reward;
                self.previous_input = self.input;
                self.previous_explore = explore;
            }
        }
        self.sets[ACTION].clear();
        Ok(())
    }

    /// Forgets the problem under way (a multi-step problem cut short): the
    /// waiting action set is dropped without an update, and a decision
    /// waiting for its reward no longer does.
    pub fn end_problem(&mut self) {
        self.sets[PREVIOUS].clear();
        self.sets[ACTION].clear();
        self.pending = false;
    }

    /// The macro-classifiers, in no particular order.
    pub fn classifiers(&self) -> &[XcsClassifier<S>] {
        &self.population
    }

    /// A CRC-32 of the population, every classifier's fields as postcard
    /// encodes them, in slot order: equal on two machines exactly when their
    /// populations are.
    pub fn fingerprint(&self) -> u32 {
        let mut digest = crate::checksum::Crc32::new();
        // A classifier's fields in postcard: at most 48 bytes (varints).
        let mut buffer = [0u8; 64];
        for classifier in &self.population {
            if let Ok(bytes) = postcard::to_slice(classifier, &mut buffer) {
                digest.update(bytes);
            }
        }
        digest.finish()
    }

    /// Replaces the population by `classifiers` (a snapshot of
    /// [`Xcs::classifiers`]), or refuses it and keeps the old one. The
    /// problem under way is forgotten ([`Xcs::end_problem`]), and XCS's
    /// time `t` (the explore steps) moves up to the latest time stamp, so
    /// that the GA's clock never runs backwards.
    ///
    /// # Errors
    ///
    /// [`XcsError::Population`] for more classifiers than slots,
    /// numerosities of 0 or summing above `max_population`, a condition
    /// wider than the input (or with a value outside its cared-for
    /// positions), an action outside the learner's, or a value that is NaN
    /// or infinite.
    pub fn restore(&mut self, classifiers: &[XcsClassifier<S>]) -> Result<(), XcsError> {
        let width = mask(self.width);
        // NaN compares false both ways; infinities lie beyond MIN and MAX.
        let finite = |s: S| s <= S::MAX && s >= S::MIN;
        let fits = |c: &XcsClassifier<S>| {
            c.condition.care & !width == 0
                && c.condition.value & !c.condition.care == 0
                && c.action < self.actions
                && c.numerosity > 0
                && [c.prediction, c.error, c.fitness, c.action_set_size]
                    .into_iter()
                    .all(finite)
        };
        let micro: u64 = classifiers.iter().map(|c| u64::from(c.numerosity)).sum();
        if classifiers.len() > N
            || micro > u64::from(self.params.max_population)
            || !classifiers.iter().all(fits)
        {
            return Err(XcsError::Population);
        }
        self.end_problem();
        self.population.clear();
        // At most N into a capacity of N.
        let _ = self.population.extend_from_slice(classifiers);
        self.micro = micro as u32;
        self.sets[MATCH].clear();
        self.pinned = [NONE; 2];
        self.present = 0;
        let latest = classifiers.iter().map(|c| c.time_stamp).max().unwrap_or(0);
        self.stats.explore_steps = self.stats.explore_steps.max(latest);
        Ok(())
    }

    /// The population's size in micro-classifiers (at most `max_population`).
    pub fn micro_population(&self) -> u32 {
        self.micro
    }

    /// The prediction array of the last decision: `Some(prediction)` for
    /// each action its match set advocated.
    pub fn prediction_of(&self, action: u8) -> Option<S> {
        ((action as usize) < MAX_ACTIONS && self.present & (1 << action) != 0)
            .then(|| self.prediction[action as usize])
    }

    /// The action an exploit decision takes on the last decision's
    /// prediction array: the advocated action of the highest prediction,
    /// the lowest on a tie. After an explore decision it is what the
    /// learner would have answered, free of exploration.
    pub fn exploit_action(&self) -> u8 {
        self.best_action()
    }

    /// Restarts the random stream as [`Xcs::new`] would for `seed`,
    /// keeping the population.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = R::seed_from_u64(seed);
    }

    /// The parameters.
    pub fn params(&self) -> &XcsParams {
        &self.params
    }

    /// The input width in bits.
    pub fn width(&self) -> u8 {
        self.width
    }

    /// The number of actions.
    pub fn actions(&self) -> u8 {
        self.actions
    }

    /// The counters.
    pub fn stats(&self) -> XcsStats {
        self.stats
    }

    /// The saturation and rounding counters, for arithmetic done on this
    /// learner's behalf (an XCS node's brigade payments).
    pub(crate) fn arith_mut(&mut self) -> &mut Arith {
        &mut self.stats.arith
    }

    /// A uniform draw in `[0, bound)`.
    fn below(&mut self, bound: u32) -> u32 {
        self.rng.below(bound)
    }

    /// `true` with the probability a [`params::threshold`] stands for.
    fn chance(&mut self, threshold: u64) -> bool {
        (self.rng.next_u32() as u64) < threshold
    }
}

/// Room for an [`Xcs`] learner of `N` slots (with the default generator)
/// in a static, all zero bytes, so it lands in `.bss` and costs no flash;
/// [`XcsSlot::start`] builds the learner in it, in place. On a
/// microcontroller whose RAM holds the learner once (the micro:bit's 16
/// KiB), [`Xcs::new`], which returns it by value, would need a second copy
/// on the stack.
///
/// ```
/// use lcs_nostd::xcs::{XcsParams, XcsSlot};
/// use lcs_nostd::I16F16;
///
/// static mut SLOT: XcsSlot<I16F16, 64> = XcsSlot::new();
/// # fn main() -> Result<(), lcs_nostd::xcs::XcsError> {
/// // A firmware takes the one reference to SLOT once, at boot.
/// let slot = unsafe { &mut *core::ptr::addr_of_mut!(SLOT) };
/// let xcs = slot.start(XcsParams::DEFAULT, 6, 2, 1)?;
/// assert_eq!(xcs.micro_population(), 0);
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct XcsSlot<S: Strength, const N: usize> {
    xcs: Xcs<S, N>,
}

impl<S: Strength, const N: usize> Xcs<S, N> {
    /// A learner that must not run until [`Xcs::restart`], all zero bytes
    /// (for a static that holds learners, as [`XcsSlot`] does).
    pub(crate) const fn vacant() -> Self {
        Self::holding(Xoshiro128::VACANT)
    }
}

impl<S: Strength, const N: usize> XcsSlot<S, N> {
    /// An empty slot.
    pub const fn new() -> Self {
        Self { xcs: Xcs::vacant() }
    }

    /// Builds in the slot what [`Xcs::new`] returns, and lends it; a second
    /// call starts it afresh.
    ///
    /// # Errors
    ///
    /// As [`Xcs::new`]; a learner started before stays as it was.
    pub fn start(
        &mut self,
        params: XcsParams,
        width: u8,
        actions: u8,
        seed: u64,
    ) -> Result<&mut Xcs<S, N>, XcsError> {
        self.xcs.restart(params, width, actions, seed)?;
        Ok(&mut self.xcs)
    }
}

impl<S: Strength, const N: usize> Default for XcsSlot<S, N> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests;
