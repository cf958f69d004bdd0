//! Learning parameters.
//!
//! The defaults were tuned on the 6- and 11-multiplexer (see docs/engine.md's
//! benchmark table): Wilson's ZCS rates on the paper's equations. They differ
//! from Goldberg's SCS (C_bid 0.1, Tax_bid 0.01, GA every 25+ steps), which
//! reaches about 0.90 on the 6-multiplexer; with these, 1.00.
//!
//! Parameters are plain `f32`/integers, independent of the strength type; the
//! system converts them once at construction.
//!
//! ```
//! use lcs_nostd::Params;
//!
//! let params = Params { ga_period: 50, ..Params::default() };
//! assert!(params.validate().is_ok());
//! assert!(Params { bid_coefficient: 1.5, ..params }.validate().is_err());
//! ```

use crate::error::{Error, Param, ParamError};
use crate::strength::Strength;

/// Who counts as the winner of an auction, and so pays and gets paid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Credit {
    /// The paper's rule: the single highest bidder pays its bid and takes the
    /// reward; the bucket brigade pays the previous single winner.
    Winner,
    /// Every matched classifier that advocates the winning action is a winner
    /// (Wilson's ZCS action set): each pays its own bid, reward and incoming
    /// payment are shared equally, and actions are auctioned by their summed bids.
    ActionSet,
}

/// How the auction picks a winner on a learning step. Exploit steps always
/// take the highest bid, without noise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Selection {
    /// The highest (noisy) bid wins, as in the paper and SCS.
    HighestBid,
    /// A bid-proportional draw, as in ZCS: more exploration.
    Roulette,
    /// A uniform draw among the candidates (actions, or classifiers under
    /// [`Credit::Winner`]): pure exploration, used for `explore_uniform`.
    Uniform,
}

/// What a winner of a system among others (the hierarchy) pays the
/// suppliers of the messages it matched.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Brigade {
    /// What it earned this cycle, no more than its bid, times `discount`:
    /// a penalised consumer passes nothing down, so a cycle's outcome
    /// reaches the chain that produced it within the cycle.
    Earned,
    /// Holland's bucket brigade: its bid times `discount`, whatever it
    /// earned, so a strength a rule has built up over many cycles flows
    /// back along the chain, one link a cycle, to rules that acted before
    /// the reward (with `memory`, across cycles). A penalty stays with the
    /// consumer: it lowers its strength and so its later bids, which is how
    /// it reaches the suppliers, rather than being charged to them at once.
    Bid,
}

/// Every learning parameter of one classifier system.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Params {
    /// `C_bid` of eq. 1, in (0, 1). Default 0.2 (ZCS's beta; SCS uses 0.1).
    pub bid_coefficient: f32,
    /// Weight `w` of specificity in the bid: `B = C_bid * S * (1 - w + w * sigma)`.
    /// 1 is eq. 1 exactly; below 1 also fully general rules pay for winning,
    /// which stops a rule of `sigma = 0` from hoarding shared reward under
    /// [`Credit::ActionSet`] (it would pay nothing and take its share).
    /// Default 0.25.
    pub specificity_weight: f32,
    /// Standard deviation of the relative bid noise on learning steps
    /// (SCS's `bidsigma`), except those that pick uniformly, which ignore
    /// the bids; 0 turns noise off. Default 0.075.
    pub bid_noise: f32,
    /// `Tax_bid` of eq. 4, in [0, 1]. Default 0.1 (ZCS's tau; SCS uses 0.01):
    /// a strong tax on matched losers is what drives wrong rules out.
    pub bid_tax: f32,
    /// `Tax_life` of eq. 3, in [0, 1]. Default 0.001: without it the
    /// 11-multiplexer stalls near 0.6, since rules that never match keep their
    /// strength and crowd the GA; 0.005 already taxes rare niches too hard.
    pub life_tax: f32,
    /// Strength of every classifier of a new random population. Default 10.
    pub initial_strength: f32,
    /// Fraction of a winner's bid passed back to the previous winners
    /// (bucket brigade). 1 is the paper's conservative brigade; below 1 it is
    /// ZCS's discount, which makes shorter chains worth more. Default 0.71.
    pub discount: f32,
    /// Who wins. Default [`Credit::ActionSet`].
    pub credit: Credit,
    /// How learning steps pick the winner. Default [`Selection::Roulette`].
    pub selection: Selection,
    /// Probability of `#` in random and covering conditions. Default 0.33.
    pub dont_care: f32,
    /// Probability of `#` (Holland's pass-through: copy the matched message's
    /// bit) in a new action position; above 0 the GA also mutates actions
    /// over `{0, 1, #}`. 0 keeps actions binary. Default 0.
    pub pass_through: f32,
    /// Probability that a GA pair is crossed over. Default 0.8.
    pub crossover: f32,
    /// Per-position mutation probability. Default 0.02.
    pub mutation: f32,
    /// Learning steps between GA invocations. Default 4 (ZCS's GA rate 0.25).
    pub ga_period: u32,
    /// Offspring pairs per GA invocation. Default 1.
    pub ga_pairs: u8,
    /// SCS crowding factor: candidates drawn for replacement. Default 3.
    pub crowding_factor: u8,
    /// SCS crowding subpopulation: the weakest of this many random
    /// classifiers is each candidate. Default 3.
    pub crowding_subpop: u8,
    /// Cover also when the match set's strength is below this fraction of the
    /// mean population strength (ZCS's phi); 0 covers only an empty match set.
    /// Default 0.
    pub cover_threshold: f32,
    /// ZCS's strength conservation in the GA: each offspring takes half of
    /// its parents' mean strength and each parent keeps half of its own.
    /// `false` (SCS) gives offspring the parents' mean and leaves the parents
    /// alone. Only with `inherit_strength`. Default `false`.
    pub conserve_strength: bool,
    /// A niche GA, as in XCS: parents come from the current match set rather
    /// than the whole population, so the GA refines the rules of the state at
    /// hand instead of copying the strongest rules everywhere; condition
    /// mutation is XCS's niche mutation (a `0` or `1` becomes `#`, a `#` the
    /// matched message's bit), which only moves an offspring along the
    /// generality axis; and an offspring that copies a rule already in the
    /// population is dropped. Default `false`.
    pub niche_ga: bool,
    /// New rules inherit strength: a covering rule starts at the population's
    /// mean (ZCS) and an offspring at its parents' mean (SCS). When `false`
    /// both start at `initial_strength`: inheriting lets a new rule compete at
    /// once, but an untested rule in a rarely visited state then outbids the
    /// right one there until it has lost enough auctions. Default `true`.
    pub inherit_strength: bool,
    /// Probability that a learning step draws its winner uniformly instead of
    /// by `selection`. Under bid-proportional exploration a right rule whose
    /// strength has decayed is almost never tried again; this retries it.
    /// Default 0.
    pub explore_uniform: f32,
    /// What a winner pays its suppliers in the hierarchy. Default
    /// [`Brigade::Earned`]. A single system's [`step`](crate::ClassifierSystem::step)
    /// always pays its bid to the previous step's winners; the robot's
    /// monolithic baseline runs on `step` under [`Brigade::Bid`], and
    /// settles each cycle alone otherwise.
    pub brigade: Brigade,
    /// Internal state: each coordinator's list (the hierarchy's `SELECT`
    /// and `FINAL`) also holds the move it posted itself the cycle before
    /// (the zero move at an episode's start), tagged as its own, so a rule
    /// may read it and the brigade pays the previous cycle's winners for
    /// it. Read by the hierarchy only. Default `false`.
    pub memory: bool,
}

/// Whether the strength type `S` holds `value` as what it means: zero as
/// zero, any other value neither as zero nor more than 5% away. The rule
/// [`Params::validate_for`] applies to every rate, and a trainer to the
/// rewards it pays.
///
/// ```
/// use lcs_nostd::{params::holds, I16F16};
///
/// assert!(holds::<I16F16>(100.0));
/// assert!(!holds::<I16F16>(1e-7), "I16F16 holds it as exactly 0");
/// assert!(holds::<f32>(1e-7));
/// ```
pub fn holds<S: Strength>(value: f32) -> bool {
    let held = S::from_f32(value).to_f32();
    value == 0.0 || (held != 0.0 && ((held - value) / value).abs() <= 0.05)
}

impl Default for Params {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Params {
    /// Every number zero, every flag off, every choice its first: the
    /// placeholder of a system not yet started in its static (all zero
    /// bytes, so the static costs no flash). Never validated, never run.
    pub(crate) const VACANT: Params = Params {
        bid_coefficient: 0.0,
        specificity_weight: 0.0,
        bid_noise: 0.0,
        bid_tax: 0.0,
        life_tax: 0.0,
        initial_strength: 0.0,
        discount: 0.0,
        credit: Credit::Winner,
        selection: Selection::HighestBid,
        dont_care: 0.0,
        pass_through: 0.0,
        crossover: 0.0,
        mutation: 0.0,
        ga_period: 0,
        ga_pairs: 0,
        crowding_factor: 0,
        crowding_subpop: 0,
        cover_threshold: 0.0,
        conserve_strength: false,
        niche_ga: false,
        inherit_strength: false,
        explore_uniform: 0.0,
        brigade: Brigade::Earned,
        memory: false,
    };

    /// The documented defaults, usable in `const` contexts (firmware statics).
    pub const DEFAULT: Params = Params {
        bid_coefficient: 0.2,
        specificity_weight: 0.25,
        bid_noise: 0.075,
        bid_tax: 0.1,
        life_tax: 0.001,
        initial_strength: 10.0,
        discount: 0.71,
        credit: Credit::ActionSet,
        selection: Selection::Roulette,
        dont_care: 0.33,
        pass_through: 0.0,
        crossover: 0.8,
        mutation: 0.02,
        ga_period: 4,
        ga_pairs: 1,
        crowding_factor: 3,
        crowding_subpop: 3,
        cover_threshold: 0.0,
        conserve_strength: false,
        niche_ga: false,
        inherit_strength: true,
        explore_uniform: 0.0,
        brigade: Brigade::Earned,
        memory: false,
    };

    /// Checks every range; a system refuses parameters that fail this.
    ///
    /// The ranges also bound the work of one step: at most 4 GA pairs, each
    /// offspring's crowding search drawing at most 16 x 64 candidates, so a
    /// learning step with a GA costs at most 8 x 1,024 draws on top of the
    /// match and the auction (linear in the capacity).
    ///
    /// # Errors
    ///
    /// [`Error::Param`] with [`ParamError::Range`] naming the first field
    /// outside its range ([`Param::range`]); NaN is outside every range.
    pub fn validate(&self) -> Result<(), Error> {
        match Param::ALL
            .into_iter()
            .find(|&param| !param.range().contains(self.value(param)))
        {
            Some(param) => Err(Error::Param(ParamError::Range(param))),
            None => Ok(()),
        }
    }

    /// [`Params::validate`], and that every rate the strength type `S`
    /// holds means what it says: a parameter that is not zero must not
    /// become zero in `S`, nor a value more than 5% away (`I20F12` cannot
    /// hold a life tax of 0.0001, for instance). [`Params::held_as`] lists
    /// the smaller differences.
    ///
    /// # Errors
    ///
    /// What [`Params::validate`] refuses, then [`Error::Param`] with
    /// [`ParamError::Unrepresentable`] naming the first rate `S` cannot hold.
    pub fn validate_for<S: Strength>(&self) -> Result<(), Error> {
        self.validate()?;
        for (param, value, _) in self.held_as::<S>() {
            if !holds::<S>(value) {
                return Err(Error::Param(ParamError::Unrepresentable(param)));
            }
        }
        Ok(())
    }

    /// The value of `param` (integers as `f32`).
    pub fn value(&self, param: Param) -> f32 {
        match param {
            Param::BidCoefficient => self.bid_coefficient,
            Param::SpecificityWeight => self.specificity_weight,
            Param::BidNoise => self.bid_noise,
            Param::BidTax => self.bid_tax,
            Param::LifeTax => self.life_tax,
            Param::InitialStrength => self.initial_strength,
            Param::Discount => self.discount,
            Param::DontCare => self.dont_care,
            Param::PassThrough => self.pass_through,
            Param::Crossover => self.crossover,
            Param::Mutation => self.mutation,
            Param::GaPeriod => self.ga_period as f32,
            Param::GaPairs => self.ga_pairs as f32,
            Param::CrowdingFactor => self.crowding_factor as f32,
            Param::CrowdingSubpop => self.crowding_subpop as f32,
            Param::CoverThreshold => self.cover_threshold,
            Param::ExploreUniform => self.explore_uniform,
        }
    }

    /// Each rate that the strength type `S` holds as another value: the
    /// parameter, the value given and the value held.
    pub fn held_as<S: Strength>(&self) -> impl Iterator<Item = (Param, f32, f32)> {
        use Param::*;
        [
            (BidCoefficient, self.bid_coefficient),
            (SpecificityWeight, self.specificity_weight),
            (SpecificityWeight, 1.0 - self.specificity_weight),
            (BidNoise, self.bid_noise),
            (BidTax, self.bid_tax),
            (LifeTax, self.life_tax),
            (InitialStrength, self.initial_strength),
            (Discount, self.discount),
            (CoverThreshold, self.cover_threshold),
        ]
        .into_iter()
        .filter(|&(_, value)| value != 0.0)
        .map(|(param, value)| (param, value, S::from_f32(value).to_f32()))
        .filter(|&(_, value, held)| held != value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(Params::default().validate(), Ok(()));
    }

    #[test]
    fn each_range_is_checked() {
        let d = Params::default();
        let bad = [
            (
                Params {
                    bid_coefficient: 0.0,
                    ..d
                },
                Param::BidCoefficient,
            ),
            (Params { bid_tax: -0.1, ..d }, Param::BidTax),
            (
                Params {
                    mutation: f32::NAN,
                    ..d
                },
                Param::Mutation,
            ),
            (
                Params {
                    initial_strength: f32::INFINITY,
                    ..d
                },
                Param::InitialStrength,
            ),
            (Params { discount: 1.1, ..d }, Param::Discount),
            (Params { ga_period: 0, ..d }, Param::GaPeriod),
            (Params { life_tax: 1.0, ..d }, Param::LifeTax),
            (Params { ga_pairs: 255, ..d }, Param::GaPairs),
            (
                Params {
                    crowding_subpop: 255,
                    ..d
                },
                Param::CrowdingSubpop,
            ),
        ];
        for (params, expected) in bad {
            assert_eq!(
                params.validate(),
                Err(Error::Param(ParamError::Range(expected)))
            );
        }
        let shown = Params { ga_pairs: 9, ..d }
            .validate()
            .unwrap_err()
            .to_string();
        assert_eq!(shown, "ga_pairs must be between 1 and 4");
    }

    #[test]
    fn a_rate_the_strength_type_cannot_hold_is_refused() {
        use fixed::types::{I16F16, I20F12};
        let tiny_bid = Params {
            bid_coefficient: 1e-6,
            ..Params::default()
        };
        assert_eq!(
            tiny_bid.validate_for::<I16F16>(),
            Err(Error::Param(ParamError::Unrepresentable(
                Param::BidCoefficient
            )))
        );
        assert_eq!(tiny_bid.validate_for::<f32>(), Ok(()));
        let tax = Params {
            life_tax: 0.0001,
            ..Params::default()
        };
        // 0.0001 is 0.4 ulp of I20F12 and 6.6 of I16F16 (held 7% off).
        assert!(tax.validate_for::<I20F12>().is_err());
        assert!(tax.validate_for::<I16F16>().is_err());
        assert_eq!(tax.validate_for::<f32>(), Ok(()));
        // The defaults are held within 5% by every type (I20F12: the life
        // tax 0.001 as 0.000977).
        assert_eq!(Params::default().validate_for::<I20F12>(), Ok(()));
        assert_eq!(Params::default().validate_for::<I16F16>(), Ok(()));
        let held: Vec<_> = Params::default().held_as::<I20F12>().collect();
        assert!(held
            .iter()
            .any(|&(p, _, h)| p == Param::LifeTax && (h - 0.000977).abs() < 1e-6));
    }
}
