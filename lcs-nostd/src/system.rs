//! One classifier system: the performance cycle, credit and discovery together.
//!
//! Two ways to drive it:
//!
//! - [`ClassifierSystem::step`] runs a whole learning step of a single system
//!   (multiplexer, woods): match every classifier against the message list
//!   (step 1), cover if nothing matches, hold the auction (eq. 1), settle
//!   payments and taxes (eqs. 2 to 4) with the implicit bucket brigade to the
//!   previous step's winners, and post the winning action (steps 2 to 4).
//!   [`ClassifierSystem::reward`] then credits the winners, and every
//!   `ga_period` learning steps the GA runs.
//! - [`ClassifierSystem::cycle`] and [`ClassifierSystem::settle`] split that
//!   for a system among others that pass messages (the robot's hierarchy):
//!   `cycle` matches the list, covers and holds the auction, and says which
//!   messages the winner matched; `settle` then takes the cycle's income (the
//!   trainer's reward and the payments of the winner's consumers), charges
//!   the bid and the taxes, and hands the bid to the suppliers of the
//!   messages the winners matched, which the caller routes to their posters.
//!
//! Exploit steps take the highest bid and change nothing.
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
//!
//! A coordinator with two conditions forwards the message of one list entry
//! (pass-through) and pays its supplier:
//!
//! ```
//! use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength};
//!
//! let shape = Shape::with_conditions(2, 4, 3).unwrap();
//! let params = Params { pass_through: 1.0, dont_care: 0.0, ..Params::default() };
//! let mut lcs: ClassifierSystem<f32, 8> = ClassifierSystem::empty(shape, params, 7).unwrap();
//! let list = [Message::from_str_bits("0110").unwrap(), Message::from_str_bits("1011").unwrap()];
//! let decision = lcs.cycle(&list, Mode::Explore).unwrap();
//! let forwarded = decision.sources[0].unwrap() as usize;
//! assert_eq!(decision.action.bits(), list[forwarded].bits() & 0b111);
//! let mut owed = [0.0f32; 2];
//! // Both messages came from other systems (bits 0 and 1 of `supplied`).
//! lcs.settle(&[100.0], 0b11, |message, amount, _| owed[message] += amount);
//! assert!(owed.iter().sum::<f32>() > 0.0);
//! ```

use crate::auction::{bid_at, bid_rate, choose_winner, noisy_bid, ActionSums};
use crate::classifier::{Classifier, EncodedRules, RuleBase, RuleBaseView, Shape, MAX_CONDITIONS};
use crate::credit::{settle, settle_after_income, share};
use crate::discovery::{cover, offspring, random_action, random_classifier, select_parent, victim};
use crate::error::Error;
pub use crate::limits::MAX_LIST;
use crate::matcher::{first_sources, keep_flagged, Matcher, NO_SOURCE};
use crate::message::Message;
use crate::params::{Credit, Params, Selection};
use crate::rates::Rates;
use crate::rng::{EngineRng, Xoshiro128};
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
    /// The winner's bid (eq. 1, without noise).
    pub bid: S,
    /// Whether covering created a classifier on this step.
    pub covered: bool,
    /// The list index of the message each of the winner's conditions matched
    /// (the first matching one); `None` past the shape's conditions or when
    /// nothing matched. The action's `#` positions copy `sources[0]`'s bits.
    pub sources: [Option<u8>; MAX_CONDITIONS],
    /// What an exploit step would have posted on this list: the highest
    /// noise-free bid among the classifiers that matched before covering
    /// (`None` if none did). On an exploit step, the action itself. It
    /// measures how well a learning system performs, free of exploration.
    pub greedy: Option<Message>,
}

/// Running counts of what the system did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
    /// Saturations and rounding losses in the strength arithmetic the
    /// system did. A frozen system that walks its bid order takes each
    /// rule's bid once, when it sorts them, and then only its winners'.
    pub arith: Arith,
}

impl Stats {
    /// Nothing counted yet (also the `Default`), usable in `const` contexts.
    pub const ZERO: Stats = Stats {
        steps: 0,
        learning_steps: 0,
        covers: 0,
        ga_runs: 0,
        arith: Arith {
            saturations: 0,
            rounding_losses: 0,
        },
    };
}

impl Default for Stats {
    fn default() -> Self {
        Self::ZERO
    }
}

/// A classifier system of at most `N` classifiers with strengths of type `S`,
/// drawing from a generator of type `R` ([`EngineRng`]: any `rand_core`
/// generator seeded from a `u64`; the doc example there brings its own).
///
/// `R` is [`Xoshiro128`] unless named, so a host and a target that do not
/// name it draw the same stream for the same seed.
#[derive(Clone, Debug)]
pub struct ClassifierSystem<S: Strength, const N: usize, R = Xoshiro128> {
    shape: Shape,
    params: Params,
    rates: Rates<S>,
    population: heapless::Vec<Classifier<S>, N>,
    /// Parallel to `population`: each rule's bid per unit of strength
    /// ([`bid_rate`]), kept as the rules change.
    bid_rates: heapless::Vec<S, N>,
    /// Scratch: the match set of the current step (ascending indices).
    /// Which messages a member matched is found again on `list` when asked
    /// (for the winners, the GA's niche): cheaper than keeping it for all.
    /// A frozen system keeps its bid order here instead ([`Scratch`]).
    matched: heapless::Vec<u16, N>,
    /// What `matched` holds.
    scratch: Scratch,
    /// The bits of the last list a learning match set was taken on.
    list: heapless::Vec<u32, MAX_LIST>,
    /// Winners of the current step (ascending indices); reward goes to them.
    /// The next [`ClassifierSystem::step`] of the episode pays them (the
    /// implicit brigade) before it replaces them.
    winners: heapless::Vec<u16, N>,
    /// A learning [`ClassifierSystem::cycle`] waits for its [`ClassifierSystem::settle`].
    unsettled: bool,
    rng: R,
    stats: Stats,
    since_ga: u32,
}

/// Room for a [`ClassifierSystem`] in a static, all zero bytes, so it lands
/// in `.bss` and costs no flash; [`SystemSlot::start`] builds the system in
/// it, in place. [`ClassifierSystem::new`] returns the system by value, so
/// a firmware that keeps it in a static would need two more copies of it on
/// the stack while it is built. It holds the default generator,
/// [`Xoshiro128`], the one with a const (all-zero) vacant state.
///
/// ```
/// use lcs_nostd::system::SystemSlot;
/// use lcs_nostd::{Params, Shape, I16F16};
///
/// static mut SLOT: SystemSlot<I16F16, 64> = SystemSlot::new();
/// # fn main() -> Result<(), lcs_nostd::Error> {
/// // A firmware takes the one reference to SLOT once, at boot.
/// let slot = unsafe { &mut *core::ptr::addr_of_mut!(SLOT) };
/// let lcs = slot.start(Shape::new(6, 1)?, Params::default(), 1)?;
/// assert_eq!(lcs.classifiers().len(), 64);
/// # Ok(())
/// # }
/// ```
#[derive(Debug)]
pub struct SystemSlot<S: Strength, const N: usize> {
    system: ClassifierSystem<S, N>,
}

impl<S: Strength, const N: usize> SystemSlot<S, N> {
    /// An empty slot.
    pub const fn new() -> Self {
        Self {
            system: ClassifierSystem::vacant(),
        }
    }

    /// Builds in the slot what [`ClassifierSystem::new`] returns, and lends
    /// it; a second call starts it afresh.
    ///
    /// # Errors
    ///
    /// As [`ClassifierSystem::new`]; a system started before stays as it was.
    pub fn start(
        &mut self,
        shape: Shape,
        params: Params,
        seed: u64,
    ) -> Result<&mut ClassifierSystem<S, N>, Error> {
        self.system.reset(shape, params, seed)?;
        Ok(&mut self.system)
    }
}

impl<S: Strength, const N: usize> Default for SystemSlot<S, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// What a system's `matched` scratch holds. A frozen system's bids do not
/// change, so after [`order_after`] exploit steps in a row it sorts its
/// rules by bid, and each exploit step then walks them in that order up to
/// the first that matches instead of matching and bidding all of them. The
/// match set is needed only by learning steps, which take it anew.
///
/// `repr(u8)` with `MatchSet` first: a vacant system ([`Scratch::FRESH`])
/// is all zero bytes.
#[derive(Clone, Copy, Debug)]
#[repr(u8)]
enum Scratch {
    /// The match set of the last learning step, or nothing of use, and the
    /// exploit steps (scans of every rule) since the last learning step,
    /// restore or reset.
    MatchSet { scans: u16 },
    /// Every rule's index by bid, highest first (ties: the lowest index
    /// first, as the auction breaks them).
    BidOrder,
}

impl Scratch {
    /// After a learning step, a restore or a reset.
    const FRESH: Scratch = Scratch::MatchSet { scans: 0 };
}

/// Exploit steps in a row after which a system of `capacity` rules sorts
/// them by bid ([`Scratch`]). The sort (by insertion) takes up to about
/// `capacity` squared over two compare-and-move steps of a few
/// instructions; a scan matches and bids `capacity` rules, several times
/// that each. So after about `capacity / 4` scans they have cost about
/// what the sort does, and the order is built then: a frozen run that
/// stops earlier pays at most about twice its scans (rent or buy).
const fn order_after(capacity: usize) -> u16 {
    // A capacity fits u16 (`CAPACITY_FITS_INDICES`), so its quarter does.
    if capacity < 8 {
        2
    } else {
        (capacity / 4) as u16
    }
}

impl<S: Strength, const N: usize> ClassifierSystem<S, N> {
    /// No rules, no shape, no parameters, all zero bytes: what a static
    /// holds until [`ClassifierSystem::reset`] (so it lands in `.bss` and
    /// costs no flash). Not public: a vacant system must not run.
    ///
    /// The default generator's alone: a vacant system is built in a const,
    /// so its generator must be too, and most `rand_core` generators have no
    /// const constructor (`EngineRng` asks for none, so that every one
    /// fits). The statics ([`SystemSlot`], the robot's hierarchy) hold the
    /// default; a system with another generator is built by value.
    pub(crate) const fn vacant() -> Self {
        Self::holding(Xoshiro128::VACANT)
    }
}

impl<S: Strength, const N: usize, R: EngineRng> ClassifierSystem<S, N, R> {
    const CAPACITY_FITS_INDICES: () = assert!(N > 0 && N <= u16::MAX as usize);

    /// A system with a full random population (SCS initialisation), seeded by `seed`.
    ///
    /// # Errors
    ///
    /// As [`ClassifierSystem::empty`].
    pub fn new(shape: Shape, params: Params, seed: u64) -> Result<Self, Error> {
        // `reset` seeds the generator again, to the same state.
        let mut system = Self::holding(R::seed_from_u64(seed));
        system.reset(shape, params, seed)?;
        Ok(system)
    }

    /// A system with no classifiers: covering creates them as inputs arrive.
    ///
    /// # Errors
    ///
    /// [`Error::Param`] for parameters out of range or not representable in
    /// `S` ([`Params::validate_for`]). (Every [`Shape`] is valid.)
    pub fn empty(shape: Shape, params: Params, seed: u64) -> Result<Self, Error> {
        // `restart` seeds the generator again, to the same state.
        let mut system = Self::holding(R::seed_from_u64(seed));
        system.restart(shape, params, seed)?;
        Ok(system)
    }

    /// Makes this system what [`ClassifierSystem::new`] would return, in
    /// place: a system in a static is rebuilt without a second copy of it
    /// on the stack.
    ///
    /// # Errors
    ///
    /// As [`ClassifierSystem::new`]; the system is then unchanged.
    pub fn reset(&mut self, shape: Shape, params: Params, seed: u64) -> Result<(), Error> {
        self.restart(shape, params, seed)?;
        let strength = S::from_f32(params.initial_strength);
        for _ in 0..N {
            let rule = random_classifier(shape, &params, strength, &mut self.rng);
            // Exactly N pushes into a capacity of N.
            let _ = self.insert(rule);
        }
        Ok(())
    }

    /// No rules, no shape, no parameters, and `rng`: a system that must not
    /// run until `restart` makes it one (const, for `vacant`).
    const fn holding(rng: R) -> Self {
        let () = Self::CAPACITY_FITS_INDICES;
        Self {
            shape: Shape::VACANT,
            params: Params::VACANT,
            rates: Rates::VACANT,
            population: heapless::Vec::new(),
            bid_rates: heapless::Vec::new(),
            matched: heapless::Vec::new(),
            scratch: Scratch::FRESH,
            list: heapless::Vec::new(),
            winners: heapless::Vec::new(),
            unsettled: false,
            rng,
            stats: Stats::ZERO,
            since_ga: 0,
        }
    }

    /// Makes this system what [`ClassifierSystem::empty`] would return, in place.
    fn restart(&mut self, shape: Shape, params: Params, seed: u64) -> Result<(), Error> {
        params.validate_for::<S>()?;
        // Every field named, so a new one cannot be forgotten here.
        let Self {
            shape: old_shape,
            params: old_params,
            rates,
            population,
            bid_rates,
            matched,
            scratch,
            list,
            winners,
            unsettled,
            rng,
            stats,
            since_ga,
        } = self;
        *old_shape = shape;
        *old_params = params;
        *rates = Rates::from_params(&params);
        population.clear();
        bid_rates.clear();
        matched.clear();
        *scratch = Scratch::FRESH;
        list.clear();
        winners.clear();
        *unsettled = false;
        *rng = R::seed_from_u64(seed);
        *stats = Stats::ZERO;
        *since_ga = 0;
        Ok(())
    }

    /// One whole learning (or exploit) step of a single system on the message
    /// list `messages`, with the implicit bucket brigade: this step's bid pays
    /// the previous step's winners (the winners the system holds: those of
    /// its last learning step in this episode; a system driven by `step`
    /// alone, not mixed with [`ClassifierSystem::cycle`]).
    ///
    /// A classifier matches when each of its conditions matches some message.
    /// Messages of another width than the system's condition are refused.
    ///
    /// # Errors
    ///
    /// [`Error::Capacity`] for more than [`MAX_LIST`] messages and
    /// [`Error::ShapeMismatch`] for a message of another width than the
    /// system's conditions; the system is then unchanged.
    pub fn step(&mut self, messages: &[Message], mode: Mode) -> Result<Decision<S>, Error> {
        if messages.len() > MAX_LIST {
            return Err(Error::Capacity);
        }
        self.check(messages)?;
        self.stats.steps = self.stats.steps.saturating_add(1);
        let learning = mode == Mode::Explore;
        if !learning && self.params.credit == Credit::Winner {
            // An exploit step neither pays nor is paid: it breaks the chain
            // (it leaves no winners).
            return Ok(self.exploit(messages));
        }
        let covered = self.prepare(messages, learning);
        // The last step's winners, whom this step's bids pay: copied after
        // covering, which drops a replaced rule from them, before the
        // auction replaces them. (Only the indices: a `take` would copy the
        // whole capacity.)
        let mut previous: heapless::Vec<u16, N> = heapless::Vec::new();
        if learning {
            let _ = previous.extend_from_slice(&self.winners);
        }
        let Some((top, greedy)) = self.decide(messages, learning, covered) else {
            // No winners (nothing matched: an empty list, or an exploit step
            // under action-set credit): nothing is paid and the chain breaks.
            return Ok(self.nothing_matched(covered.is_some(), messages));
        };
        let decision = self.decision(top, greedy, messages, covered.is_some());
        if learning {
            settle(
                (&mut self.population, &self.bid_rates),
                &self.matched,
                &self.winners,
                &previous,
                &self.rates,
                &mut self.stats.arith,
            );
            self.stats.learning_steps = self.stats.learning_steps.saturating_add(1);
            self.after_learning();
        } else {
            // An exploit step neither pays nor is paid: it breaks the chain.
            self.winners.clear();
        }
        Ok(decision)
    }

    /// Steps 1 to 3 of the paper's cycle for a system among others: match
    /// every classifier against `list`, cover when learning and nothing (or
    /// too little) matches, hold the auction, and return what the winner
    /// posts and which messages it matched. A learning cycle then waits for
    /// [`ClassifierSystem::settle`]; one still waiting when the next cycle
    /// begins is settled with no income first.
    ///
    /// At most [`MAX_LIST`] messages; widths other than the system's are refused.
    ///
    /// # Errors
    ///
    /// As [`ClassifierSystem::step`]; the system is then unchanged (a
    /// cycle still waiting to be settled keeps waiting).
    pub fn cycle(&mut self, list: &[Message], mode: Mode) -> Result<Decision<S>, Error> {
        if list.len() > MAX_LIST {
            return Err(Error::Capacity);
        }
        self.check(list)?;
        if self.unsettled {
            self.settle(&[], 0, |_, _, _| {});
        }
        self.stats.steps = self.stats.steps.saturating_add(1);
        let learning = mode == Mode::Explore;
        if !learning && self.params.credit == Credit::Winner {
            return Ok(self.exploit(list));
        }
        let covered = self.prepare(list, learning);
        let Some((top, greedy)) = self.decide(list, learning, covered) else {
            return Ok(self.nothing_matched(covered.is_some(), list));
        };
        let decision = self.decision(top, greedy, list, covered.is_some());
        if learning {
            self.unsettled = true;
        } else {
            self.winners.clear();
        }
        Ok(decision)
    }

    /// Settles the last learning [`ClassifierSystem::cycle`]: each winner
    /// pays its bid (eq. 1 on its strength before the cycle) and the winners
    /// share the sum of `income` (the trainer's reward, if any, and what this
    /// system's consumers paid), eq. 2; matched losers pay the bid tax, the
    /// others the life tax. What each winner owes its suppliers (its bid, no
    /// more than it was paid, times `discount`) is split equally among the
    /// messages it matched that have a supplier (bit `i` of `supplied` set
    /// for list index `i`; environment messages have none); a forwarding
    /// winner owes only the poster of the message it forwards. `pay` gets
    /// each list index, its share, and this system's arithmetic counters for
    /// the caller's sums. Then the GA runs if it is due. Does nothing after
    /// an exploit cycle.
    pub fn settle(&mut self, income: &[S], supplied: u32, pay: impl FnMut(usize, S, &mut Arith)) {
        self.settle_then(income, supplied, pay, |_| {});
    }

    /// [`ClassifierSystem::settle`], running `then` on the system after the
    /// payments and before the GA, which may replace rules: where a caller
    /// pays rules of an earlier cycle ([`ClassifierSystem::pay_slots`]) while
    /// they are still in their slots.
    pub fn settle_then(
        &mut self,
        income: &[S],
        supplied: u32,
        mut pay: impl FnMut(usize, S, &mut Arith),
        then: impl FnOnce(&mut Self),
    ) {
        if !self.unsettled {
            return;
        }
        self.unsettled = false;
        let arith = &mut self.stats.arith;
        let income = income
            .iter()
            .fold(S::ZERO, |sum, &part| sum.add(part, arith));
        let suppliers = self.suppliers(supplied);
        let winners = &self.winners;
        settle_after_income(
            (&mut self.population, &self.bid_rates),
            (&self.matched, winners),
            income,
            &self.rates,
            &mut self.stats.arith,
            |winner, amount, arith| {
                let Some(slot) = winners.iter().position(|&w| w == winner) else {
                    return;
                };
                let owed = suppliers[slot];
                if owed == 0 {
                    return;
                }
                let each = amount.div_count(owed.count_ones());
                for index in 0..MAX_LIST {
                    if owed >> index & 1 == 1 {
                        pay(index, each, arith);
                    }
                }
            },
        );
        then(self);
        self.stats.learning_steps = self.stats.learning_steps.saturating_add(1);
        self.after_learning();
    }

    /// Credits the last learning step's winners with `reward` (eq. 2's `R`),
    /// shared equally. Ignored after an exploit step. (For [`ClassifierSystem::step`];
    /// a [`ClassifierSystem::cycle`] takes its reward in [`ClassifierSystem::settle`].)
    pub fn reward(&mut self, reward: S) {
        share(
            &mut self.population,
            &self.winners,
            reward,
            &mut self.stats.arith,
        );
    }

    /// The winners of the last step or cycle (ascending indices; none after
    /// an exploit step or the end of an episode).
    pub fn winners(&self) -> &[u16] {
        &self.winners
    }

    /// Pays `amount`, shared equally, to the classifiers whose indices are
    /// set in `slots` (bit `i` for index `i`; the first 64): what a consumer
    /// owes the winners of an earlier cycle whose message it matched.
    pub fn pay_slots(&mut self, slots: u64, amount: S) {
        let count = slots.count_ones();
        if count == 0 {
            return;
        }
        let each = amount.div_count(count);
        let arith = &mut self.stats.arith;
        for (index, classifier) in self.population.iter_mut().enumerate().take(64) {
            if slots >> index & 1 == 1 {
                classifier.strength = classifier.strength.add(each, arith);
            }
        }
    }

    /// Ends an episode: the next step's bid is paid to no one. A cycle still
    /// waiting for its settlement is dropped.
    pub fn end_episode(&mut self) {
        self.winners.clear();
        self.unsettled = false;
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

    /// The brigade's discount, in the strength type.
    pub(crate) fn discount(&self) -> S {
        self.rates.discount
    }

    /// Counts since construction.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Restarts the random stream from `seed`, keeping the rules: two systems
    /// with the same rules and the same seed then behave alike.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = R::seed_from_u64(seed);
        self.since_ga = 0;
        self.end_episode();
    }

    /// The rule base where it is, for serialising.
    pub(crate) fn rules_view(&self) -> RuleBaseView<'_, S> {
        RuleBaseView {
            shape: self.shape,
            classifiers: &self.population,
        }
    }

    /// A copy of the rule base.
    pub fn snapshot(&self) -> RuleBase<S, N> {
        RuleBase {
            shape: self.shape,
            classifiers: self.population.clone(),
        }
    }

    /// Replaces the rule base after checking it; on error nothing changes.
    ///
    /// # Errors
    ///
    /// [`Error::ShapeMismatch`] for a rule base of another shape, then what
    /// [`RuleBase::validate`] refuses: a classifier that does not fit the
    /// shape ([`Error::ShapeMismatch`]) or a strength that is NaN or
    /// infinite ([`Error::NotFinite`]).
    pub fn restore(&mut self, rules: &RuleBase<S, N>) -> Result<(), Error> {
        if rules.shape != self.shape {
            return Err(Error::ShapeMismatch);
        }
        rules.validate()?;
        self.population.clone_from(&rules.classifiers);
        self.installed();
        Ok(())
    }

    /// [`ClassifierSystem::restore`] from the postcard bytes of a
    /// [`RuleBase`], read where they are: no copy of the rules on the stack.
    ///
    /// # Errors
    ///
    /// [`Error::Decode`] for bytes that are not exactly one rule base of at
    /// most `N` classifiers, then what [`ClassifierSystem::restore`] refuses.
    pub fn restore_bytes(&mut self, bytes: &[u8]) -> Result<(), Error> {
        let rules = EncodedRules::<S>::parse::<N>(bytes)?;
        if rules.shape() != self.shape {
            return Err(Error::ShapeMismatch);
        }
        rules.validate()?;
        self.population.clear();
        for rule in rules.classifiers() {
            // At most N: `parse` checked the count.
            let _ = self.population.push(rule);
        }
        self.installed();
        Ok(())
    }

    /// After new rules came in: their bid rates, and no step in flight.
    fn installed(&mut self) {
        self.bid_rates.clear();
        for rule in &self.population {
            let rate = bid_rate(rule, self.shape, &self.rates, &mut self.stats.arith);
            let _ = self.bid_rates.push(rate);
        }
        self.matched.clear();
        self.scratch = Scratch::FRESH;
        self.end_episode();
    }

    fn check(&self, messages: &[Message]) -> Result<(), Error> {
        if messages
            .iter()
            .any(|m| m.len() != self.shape.condition_bits())
        {
            return Err(Error::ShapeMismatch);
        }
        Ok(())
    }

    /// Match set and covering; returns the index of the cover, if one was made.
    fn prepare(&mut self, list: &[Message], learning: bool) -> Option<u16> {
        self.collect_matches(list);
        if learning {
            self.list.clear();
            for message in list.iter().take(MAX_LIST) {
                let _ = self.list.push(message.bits());
            }
        }
        if learning && !list.is_empty() && self.needs_cover() {
            return Some(self.insert_cover(list));
        }
        None
    }

    /// The auction and the winners: the top slot and the greedy one (the
    /// highest noise-free bid but the cover's; ties: the first; the top slot
    /// on an exploit step); `None` when nothing matched.
    fn decide(
        &mut self,
        list: &[Message],
        learning: bool,
        covered: Option<u16>,
    ) -> Option<(usize, Option<usize>)> {
        if self.matched.is_empty() {
            return None;
        }
        if self.params.credit == Credit::ActionSet {
            return Some(self.decide_action_set(list, learning, covered));
        }
        // On the stack, not in the system: the auction is its only user.
        let mut auction: heapless::Vec<S, N> = heapless::Vec::new();
        let mut greedy: Option<(usize, S)> = None;
        let selection = self.selection(learning);
        let noisy = noise_for(selection);
        for slot in 0..self.matched.len() {
            let index = self.matched[slot];
            let (b, offered) = self.bid_of(index, noisy);
            if Some(index) != covered && greedy.is_none_or(|(_, best)| b > best) {
                greedy = Some((slot, b));
            }
            let _ = auction.push(offered);
        }
        let top = choose_winner(&auction, selection, &mut self.rng);
        let greedy = if learning {
            greedy.map(|(slot, _)| slot)
        } else {
            Some(top)
        };
        self.winners.clear();
        let _ = self.winners.push(self.matched[top]);
        Some((top, greedy))
    }

    /// [`ClassifierSystem::decide`] under [`Credit::ActionSet`], for a
    /// non-empty match set. On a uniform pick, which takes no bid noise,
    /// the chosen action's top slot is its highest noise-free bid. Not
    /// inlined: its tables stay off the stack of a system that credits
    /// single winners (a Cortex-M0's stack is small).
    #[inline(never)]
    fn decide_action_set(
        &mut self,
        list: &[Message],
        learning: bool,
        covered: Option<u16>,
    ) -> (usize, Option<usize>) {
        let mut actions = ActionSums::<S, N>::new();
        let mut posted: heapless::Vec<u32, N> = heapless::Vec::new();
        let matcher = self.matcher(list);
        let selection = self.selection(learning);
        let noisy = noise_for(selection);
        for slot in 0..self.matched.len() {
            let index = self.matched[slot];
            let (b, offered) = self.bid_of(index, noisy);
            let bits = self.posted(&matcher, index, list);
            let clean = if Some(index) == covered { S::ZERO } else { b };
            actions.add(slot, bits, offered, clean);
            let _ = posted.push(bits);
        }
        let top = actions.choose(selection, &mut self.rng);
        let greedy = if learning {
            // The greedy action is the highest sum of noise-free bids.
            let any = self.matched.iter().any(|&i| Some(i) != covered);
            any.then(|| actions.greedy())
        } else {
            Some(top)
        };
        let winning = posted[top];
        keep_flagged(
            &mut self.winners,
            self.matched
                .iter()
                .zip(&posted)
                .map(|(&index, &p)| (index, p == winning)),
        );
        (top, greedy)
    }

    /// Rule `index`'s bid, and the bid it makes in the auction: with noise
    /// if `noisy`.
    fn bid_of(&mut self, index: u16, noisy: bool) -> (S, S) {
        let arith = &mut self.stats.arith;
        let b = bid_at(
            self.population[index as usize].strength,
            self.bid_rates[index as usize],
            arith,
        );
        let offered = if noisy {
            noisy_bid(b, self.rates.bid_noise, &mut self.rng, arith)
        } else {
            b
        };
        (b, offered)
    }

    /// How this step's auction picks: the top bid when exploiting; when
    /// learning, the configured selection, or on an `explore_uniform` draw
    /// a uniform one. Drawn before the bids, so that a uniform pick, which
    /// ignores them, draws no bid noise.
    fn selection(&mut self, learning: bool) -> Option<Selection> {
        let uniform = learning
            && self.params.explore_uniform > 0.0
            && self.rng.chance(self.params.explore_uniform);
        match (learning, uniform) {
            (false, _) => None,
            (true, true) => Some(Selection::Uniform),
            (true, false) => Some(self.params.selection),
        }
    }

    fn decision(
        &mut self,
        top: usize,
        greedy: Option<usize>,
        list: &[Message],
        covered: bool,
    ) -> Decision<S> {
        let index = self.matched[top];
        let matcher = self.matcher(list);
        let mut sources = [None; MAX_CONDITIONS];
        for (k, &source) in self.sources_of(&matcher, index).iter().enumerate() {
            sources[k] = (source != NO_SOURCE).then_some(source);
        }
        Decision {
            action: Message::raw(self.posted(&matcher, index, list), self.shape.action_bits()),
            winner: Some(index),
            bid: bid_at(
                self.population[index as usize].strength,
                self.bid_rates[index as usize],
                &mut self.stats.arith,
            ),
            covered,
            sources,
            greedy: greedy.map(|slot| {
                let posted = self.posted(&matcher, self.matched[slot], list);
                Message::raw(posted, self.shape.action_bits())
            }),
        }
    }

    /// An exploit step with the winner alone credited: the highest bid
    /// among the rules that match wins (the first on ties), as the general
    /// auction decides it, and it is also the greedy choice. Nothing is
    /// kept but the bid order of a system that stays frozen ([`Scratch`]).
    fn exploit(&mut self, list: &[Message]) -> Decision<S> {
        self.winners.clear();
        let matcher = self.matcher(list);
        let best = if self.bid_order_ready() {
            matcher.first_match(&self.population, &self.matched)
        } else {
            self.top_bid(&matcher)
        };
        let Some((index, source_slots)) = best else {
            return self.nothing_matched(false, list);
        };
        // Taken again, as the general path's decision does.
        let bid = bid_at(
            self.population[index as usize].strength,
            self.bid_rates[index as usize],
            &mut self.stats.arith,
        );
        let bits = posted_bits(&self.population, self.shape, index, source_slots, list);
        let action = Message::raw(bits, self.shape.action_bits());
        Decision {
            action,
            winner: Some(index),
            bid,
            covered: false,
            sources: source_slots.map(|source| (source != NO_SOURCE).then_some(source)),
            greedy: Some(action),
        }
    }

    /// The matching rule of the highest bid (the first on ties) and its
    /// sources, in one pass over the population.
    fn top_bid(&mut self, matcher: &Matcher<'_>) -> Option<(u16, [u8; MAX_CONDITIONS])> {
        let mut best: Option<(u16, S, [u8; MAX_CONDITIONS])> = None;
        let arith = &mut self.stats.arith;
        let bid_rates = &self.bid_rates;
        matcher.each_match(&self.population, |index, rule, sources| {
            let b = bid_at(rule.strength, bid_rates[index], arith);
            if best.is_none_or(|(_, top, _)| b > top) {
                best = Some((index as u16, b, sources));
            }
        });
        best.map(|(index, _, sources)| (index, sources))
    }

    /// Whether this exploit step walks the bid order: counts the step and
    /// sorts the rules once [`order_after`] scans have run since the rules
    /// last changed. A cycle waiting for its settlement still needs its
    /// match set, so it keeps scanning.
    fn bid_order_ready(&mut self) -> bool {
        if self.unsettled {
            return false;
        }
        match self.scratch {
            Scratch::BidOrder => true,
            Scratch::MatchSet { scans } if scans >= order_after(N) => {
                self.order_by_bid();
                true
            }
            Scratch::MatchSet { scans } => {
                self.scratch = Scratch::MatchSet { scans: scans + 1 };
                false
            }
        }
    }

    /// Puts every rule's index in `matched` by bid ([`Scratch::BidOrder`]).
    /// Each bid is taken once, with its arithmetic counted. Not inlined:
    /// the bids stay off the stack of the exploit step.
    #[inline(never)]
    fn order_by_bid(&mut self) {
        let mut bids: heapless::Vec<S, N> = heapless::Vec::new();
        for (rule, &rate) in self.population.iter().zip(&self.bid_rates) {
            // At most N rules.
            let _ = bids.push(bid_at(rule.strength, rate, &mut self.stats.arith));
        }
        self.matched.clear();
        // Insertion in index order, after every bid at least as high: ties
        // keep the lowest index first.
        for (index, &bid) in bids.iter().enumerate() {
            let at = self
                .matched
                .iter()
                .position(|&other| bids[other as usize] < bid)
                .unwrap_or(self.matched.len());
            // At most N indices.
            let _ = self.matched.insert(at, index as u16);
        }
        self.scratch = Scratch::BidOrder;
    }

    /// No rule fires: act at random, as an animat without a rule would
    /// (a fixed default action walks a frozen animat into a wall forever);
    /// a forwarding system forwards a message of its list drawn at random.
    fn nothing_matched(&mut self, covered: bool, list: &[Message]) -> Decision<S> {
        self.winners.clear();
        let source = match (self.shape.forwards(), list.len()) {
            (true, len) if len > 0 => list[self.rng.below(len as u32) as usize].bits(),
            _ => 0,
        };
        let action = random_action(self.shape, &self.params, &mut self.rng);
        Decision {
            action: Message::raw(
                action.resolve(source, self.shape.action_bits()),
                self.shape.action_bits(),
            ),
            winner: None,
            bid: S::ZERO,
            covered,
            sources: [None; MAX_CONDITIONS],
            greedy: None,
        }
    }

    /// The bits matched rule `index` posts on the list `matcher` holds.
    fn posted(&self, matcher: &Matcher<'_>, index: u16, list: &[Message]) -> u32 {
        matched_posted(&self.population, self.shape, matcher, index, list)
    }

    /// The GA's clock, after a learning step or a settled cycle.
    fn after_learning(&mut self) {
        self.since_ga += 1;
        if self.since_ga >= self.params.ga_period {
            self.since_ga = 0;
            self.run_ga();
        }
    }

    /// The list index of the first message each condition of matched rule
    /// `index` matches on the list `matcher` holds.
    fn sources_of(&self, matcher: &Matcher<'_>, index: u16) -> [u8; MAX_CONDITIONS] {
        matcher.matched_sources(&self.population[index as usize].conditions)
    }

    /// [`ClassifierSystem::sources_of`] on the last learning list.
    fn kept_sources(&self, index: u16) -> [u8; MAX_CONDITIONS] {
        let conditions = &self.population[index as usize].conditions;
        first_sources(
            self.list.iter().copied(),
            conditions,
            self.shape.conditions() as usize,
        )
        .unwrap_or([NO_SOURCE; MAX_CONDITIONS])
    }

    /// The messages of the last learning list that rule `index`'s
    /// conditions match (0 past them): the niche a GA parent mutates toward.
    /// A parent that replaced a niche member in an earlier pair of the same
    /// GA run mutates toward what it matches itself, or toward zero
    /// messages if it does not match the list.
    fn niche_messages(&self, index: u16) -> [u32; MAX_CONDITIONS] {
        let message = |source: u8| self.list.get(source as usize).copied().unwrap_or(0);
        self.kept_sources(index).map(message)
    }

    /// For each winner of the last learning cycle, the distinct messages it
    /// matched that have a supplier (bit `i` for list index `i`, set in
    /// `supplied`); a message matched twice is paid once. A forwarding
    /// classifier's own message is the one it passes on: that message's
    /// poster is its supplier, not those it only tests; under Holland's
    /// brigade ([`Brigade::Bid`](crate::params::Brigade::Bid)) the poster of
    /// every message it matched is.
    fn suppliers(&self, supplied: u32) -> heapless::Vec<u8, N> {
        const { assert!(MAX_LIST <= 8, "a list index must fit a u8 bit mask") };
        let conditions = if self.shape.forwards() && !self.rates.pays_bid {
            1
        } else {
            self.shape.conditions() as usize
        };
        let mut suppliers = heapless::Vec::new();
        for &winner in &self.winners {
            let mut owed = 0u8;
            for &source in &self.kept_sources(winner)[..conditions] {
                if (source as usize) < MAX_LIST && supplied >> source & 1 == 1 {
                    owed |= 1 << source;
                }
            }
            // As many as winners, at most N.
            let _ = suppliers.push(owed);
        }
        suppliers
    }

    /// `list` prepared for matching this system's rules.
    fn matcher<'a>(&self, list: &'a [Message]) -> Matcher<'a> {
        Matcher::new(list, self.shape.conditions() as usize)
    }

    fn collect_matches(&mut self, list: &[Message]) {
        self.scratch = Scratch::FRESH;
        self.matcher(list)
            .collect(&self.population, &mut self.matched);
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

    fn insert_cover(&mut self, list: &[Message]) -> u16 {
        let strength = if self.population.is_empty() || !self.params.inherit_strength {
            S::from_f32(self.params.initial_strength)
        } else {
            self.mean_strength()
        };
        let matcher = self.matcher(list);
        let (population, shape, matched) = (&self.population, self.shape, &self.matched);
        let advocated = |posted: Message| {
            matched
                .iter()
                .any(|&i| matched_posted(population, shape, &matcher, i, list) == posted.bits())
        };
        let (child, _) = cover(
            list,
            self.shape,
            &self.params,
            strength,
            advocated,
            &mut self.rng,
        );
        let matches = matcher.sources(&child.conditions).is_some();
        let index = self.insert(child);
        self.stats.covers = self.stats.covers.saturating_add(1);
        // Keep the match set ascending and free of the replaced classifier.
        if let Some(at) = self.matched.iter().position(|&i| i == index) {
            self.matched.remove(at);
        }
        if matches {
            let at = self
                .matched
                .iter()
                .position(|&i| i > index)
                .unwrap_or(self.matched.len());
            let _ = self.matched.insert(at, index);
        }
        index
    }

    /// Adds `child`, replacing a weak classifier by crowding when full.
    /// Returns its index.
    fn insert(&mut self, child: Classifier<S>) -> u16 {
        let rate = bid_rate(&child, self.shape, &self.rates, &mut self.stats.arith);
        match self.population.push(child) {
            Ok(()) => {
                // Parallel to the population: room for one more.
                let _ = self.bid_rates.push(rate);
                (self.population.len() - 1) as u16
            }
            Err(child) => {
                let index = victim(
                    &self.population,
                    &child,
                    self.shape,
                    &self.params,
                    &mut self.rng,
                );
                self.population[index] = child;
                self.bid_rates[index] = rate;
                let index = index as u16;
                // The replaced rule no longer earns or pays.
                self.winners.retain(|&i| i != index);
                index
            }
        }
    }

    fn run_ga(&mut self) {
        if self.population.len() < 2 {
            return;
        }
        self.stats.ga_runs = self.stats.ga_runs.saturating_add(1);
        for _ in 0..self.params.ga_pairs {
            let (a, b, niches) = if self.params.niche_ga && !self.matched.is_empty() {
                let niche = &self.matched;
                let pick = |rng: &mut R| {
                    select_parent(
                        niche.len(),
                        |i| self.population[niche[i] as usize].strength,
                        rng,
                    )
                };
                let (x, y) = (pick(&mut self.rng), pick(&mut self.rng));
                let (a, b) = (niche[x], niche[y]);
                let niches = [self.niche_messages(a), self.niche_messages(b)];
                (a as usize, b as usize, Some(niches))
            } else {
                let all = |i: usize| self.population[i].strength;
                (
                    select_parent(self.population.len(), all, &mut self.rng),
                    select_parent(self.population.len(), all, &mut self.rng),
                    None,
                )
            };
            let arith = &mut self.stats.arith;
            let children = offspring(
                &self.population[a],
                &self.population[b],
                self.shape,
                &self.params,
                niches,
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
                // In a niche GA (XCS) a copy of an existing rule adds only
                // numerosity, which strengths here do not keep: drop it.
                let copy = self.params.niche_ga
                    && self
                        .population
                        .iter()
                        .any(|c| c.conditions == child.conditions && c.action == child.action);
                if !copy {
                    self.insert(child);
                }
            }
        }
    }
}

/// Whether the auction of `selection` takes noisy bids: a learning auction
/// does, but a uniform draw, which ignores the bids, needs no noise.
fn noise_for(selection: Option<Selection>) -> bool {
    !matches!(selection, None | Some(Selection::Uniform))
}

/// [`posted_bits`] of matched rule `index` on the list `matcher` holds (a
/// free function: the covering test calls it while the rng is lent).
fn matched_posted<S: Strength>(
    population: &[Classifier<S>],
    shape: Shape,
    matcher: &Matcher<'_>,
    index: u16,
    list: &[Message],
) -> u32 {
    let sources = matcher.matched_sources(&population[index as usize].conditions);
    posted_bits(population, shape, index, sources, list)
}

/// The bits classifier `index` posts when its conditions matched `sources` of `list`.
fn posted_bits<S: Strength>(
    population: &[Classifier<S>],
    shape: Shape,
    index: u16,
    sources: [u8; MAX_CONDITIONS],
    list: &[Message],
) -> u32 {
    let source = list.get(sources[0] as usize).map_or(0, |m| m.bits());
    population[index as usize]
        .action
        .resolve(source, shape.action_bits())
}

impl<S: Strength, const N: usize, R> fmt::Display for ClassifierSystem<S, N, R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for classifier in &self.population {
            writeln!(f, "{}", classifier.display(self.shape))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::I16F16;
    use rand_core::{utils, Infallible, SeedableRng, TryRng};

    /// A user's generator: Knuth's 64-bit LCG, its high half a draw.
    #[derive(Clone, Debug)]
    struct Lcg(u64);

    impl TryRng for Lcg {
        type Error = Infallible;

        fn try_next_u32(&mut self) -> Result<u32, Infallible> {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            Ok((self.0 >> 32) as u32)
        }

        fn try_next_u64(&mut self) -> Result<u64, Infallible> {
            utils::next_u64_via_u32(self)
        }

        fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
            utils::fill_bytes_via_next_word(dst, || self.try_next_u32())
        }
    }

    impl SeedableRng for Lcg {
        type Seed = [u8; 8];

        fn from_seed(seed: [u8; 8]) -> Self {
            Self(u64::from_le_bytes(seed))
        }
    }

    /// 200 learning steps on the 3-multiplexer (rewarded when right), so
    /// covering, the auction's draws and the GA all run; then the rules.
    fn learn<R: EngineRng>(
        mut lcs: ClassifierSystem<I16F16, 16, R>,
    ) -> (ClassifierSystem<I16F16, 16, R>, Stats) {
        for step in 0u32..200 {
            let bits = step.wrapping_mul(2_654_435_761) >> 29;
            let input = Message::new(bits, 3).unwrap();
            let right = input.bit(1 + input.bit(0) as u8);
            let decision = lcs.step(&[input], Mode::Explore).unwrap();
            if decision.action.bit(0) == right {
                lcs.reward(I16F16::from_num(100));
            }
            lcs.end_episode();
        }
        let stats = lcs.stats();
        (lcs, stats)
    }

    fn shape() -> Shape {
        Shape::new(3, 1).unwrap()
    }

    #[test]
    fn a_users_generator_gives_the_same_rules_for_the_same_seed() {
        let system =
            |seed| ClassifierSystem::<I16F16, 16, Lcg>::new(shape(), Params::default(), seed);
        let (a, a_stats) = learn(system(5).unwrap());
        let (b, b_stats) = learn(system(5).unwrap());
        assert_eq!(a.classifiers(), b.classifiers());
        assert_eq!(a_stats, b_stats);
        assert!(a_stats.ga_runs > 0, "{a_stats:?}");
        let (c, _) = learn(system(6).unwrap());
        assert_ne!(
            a.classifiers(),
            c.classifiers(),
            "the seed reaches the generator"
        );
    }

    #[test]
    fn the_default_generator_is_xoshiro128() {
        let params = Params::default();
        let default: ClassifierSystem<I16F16, 16> =
            ClassifierSystem::new(shape(), params, 9).unwrap();
        let named: ClassifierSystem<I16F16, 16, Xoshiro128> =
            ClassifierSystem::new(shape(), params, 9).unwrap();
        let lcg: ClassifierSystem<I16F16, 16, Lcg> =
            ClassifierSystem::new(shape(), params, 9).unwrap();
        assert_eq!(default.classifiers(), named.classifiers());
        assert_ne!(
            default.classifiers(),
            lcg.classifiers(),
            "R is the one drawn from"
        );
        let (default, default_stats) = learn(default);
        let (named, named_stats) = learn(named);
        assert_eq!(default.classifiers(), named.classifiers());
        assert_eq!(default_stats, named_stats);
    }
}
