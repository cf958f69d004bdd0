//! XCS's parameters, their ranges and the errors of the XCS learner.
//!
//! The defaults are Butz and Wilson's (2002) for the multiplexers, with a
//! maximum payoff of 1000: `eps0` is 1% of it.
//!
//! ```
//! use lcs_nostd::xcs::{XcsError, XcsParam, XcsParamError, XcsParams};
//! use lcs_nostd::I16F16;
//!
//! assert!(XcsParams::default().validate_for::<I16F16>().is_ok());
//! // I16F16 holds at most 32767: an initial prediction of 50,000 is refused.
//! let params = XcsParams { p_i: 50_000.0, ..XcsParams::default() };
//! assert_eq!(
//!     params.validate_for::<I16F16>(),
//!     Err(XcsError::Param(XcsParamError::Unrepresentable(XcsParam::PI)))
//! );
//! assert!(params.validate_for::<f32>().is_ok());
//! ```

pub use crate::error::{XcsError, XcsParam, XcsParamError};
pub use crate::limits::MAX_ACTIONS;
use crate::params::holds;
use crate::strength::Strength;

/// The crossover operator of the niche GA.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum XcsCrossover {
    /// Two-point crossover on the condition (Butz and Wilson's 2002).
    TwoPoint,
    /// Each position swapped with probability 1/2.
    Uniform,
}

/// How the niche GA's mutation rate is set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum XcsMutation {
    /// Every offspring mutates with [`XcsParams::mu`] (Butz and Wilson's).
    Fixed,
    /// Every classifier carries its own rate, drawn at covering, inherited
    /// and adapted log-normally before each mutation (XCSF's;
    /// [`mutation`](crate::xcs::mutation)); [`XcsParams::mu`] is unused.
    SelfAdaptive,
}

/// Every parameter of an [`Xcs`](crate::xcs::Xcs) learner, in Butz and
/// Wilson's names. Plain `f32` and integers, converted once to the
/// strength type at construction.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct XcsParams {
    /// `N`: the bound on the population in micro-classifiers (the sum of
    /// numerosities). Default 400.
    pub max_population: u32,
    /// `beta`, the learning rate of prediction, error, action-set size and
    /// fitness. Default 0.2.
    pub beta: f32,
    /// `alpha` of the accuracy `kappa = alpha (eps / eps0)^-nu`. Default 0.1.
    pub alpha: f32,
    /// `eps0`, the error below which a classifier counts as accurate.
    /// Default 10 (1% of a maximum payoff of 1000).
    pub eps0: f32,
    /// `nu`, the power of the accuracy function. Default 5.
    pub nu: u8,
    /// `gamma`, the discount of multi-step problems. Default 0.71.
    pub gamma: f32,
    /// `theta_GA`: the GA runs in an action set whose mean time stamp lies
    /// more than this many explore steps back. Default 25.
    pub theta_ga: u32,
    /// `chi`, the probability of crossover. Default 0.8.
    pub chi: f32,
    /// The crossover operator. Default [`XcsCrossover::Uniform`], XCSF's
    /// for ternary conditions: with two-point crossover (and exploit
    /// updates) the pairs to 99% were 6,580 (11-multiplexer, seeds 1-10)
    /// and 42,885 (20-multiplexer, seeds 1-5) against 6,412 and 35,224
    /// (seeds 1-3) with uniform (docs/engine.md).
    pub crossover: XcsCrossover,
    /// `mu`, the per-position mutation probability (the action mutates with
    /// it too) under [`XcsMutation::Fixed`]. Default 0.04.
    pub mu: f32,
    /// Whether the mutation rate is fixed or each classifier's own.
    /// Default [`XcsMutation::Fixed`].
    pub mutation: XcsMutation,
    /// Whether an update measures the error against the prediction before
    /// updating the prediction (XCSJava's and XCSF's order) rather than
    /// after (Butz and Wilson's pseudo-code). After, a classifier's first
    /// update sets its prediction to the payoff and so its error to 0: a
    /// new classifier looks accurate until it has been wrong a few times.
    /// Default `false`.
    pub error_first: bool,
    /// `theta_del`: a classifier more experienced than this with a fitness
    /// per micro-classifier below `delta` times the mean is deleted
    /// preferentially. Default 20.
    pub theta_del: u32,
    /// `delta`, see `theta_del`. Default 0.1.
    pub delta: f32,
    /// `theta_sub`: the experience a classifier needs to subsume. Default 20.
    pub theta_sub: u32,
    /// `P#`, the probability of `#` in a covering condition. Default 0.33.
    pub p_hash: f32,
    /// `p_I`, the prediction of a new (covering) classifier. Default 10.
    pub p_i: f32,
    /// `eps_I`, its prediction error. Default 0.
    pub eps_i: f32,
    /// `F_I`, its fitness. Default 0.01.
    pub f_i: f32,
    /// `theta_mna`, the number of actions a match set must hold (covering
    /// adds the missing ones); 0 means all the actions. Default 0.
    pub theta_mna: u8,
    /// GA subsumption: an offspring a parent subsumes is not inserted, the
    /// parent's numerosity grows instead. Default `true`.
    pub ga_subsumption: bool,
    /// Action-set subsumption: the most general accurate, experienced
    /// classifier of an action set absorbs the ones it subsumes. Default `true`.
    pub as_subsumption: bool,
    /// Exploit decisions update their action sets too (prediction, error,
    /// fitness, action-set subsumption; never the GA), as XCSF's do.
    /// Default `false`: Wilson's protocol, in which exploit decisions only
    /// measure. `host-sim mux` and `maze` turn it on with XCSF's other ways
    /// (docs/engine.md has the figures of each). A multi-step problem needs
    /// it: a frozen exploit policy can loop until the step limit, and the
    /// updates unlearn the loop (Woods1, seed 1: 1.71 steps to food with
    /// them, 6.86 frozen).
    pub exploit_updates: bool,
    /// Tournament size of the GA's parent selection, as a fraction of the
    /// action set's micro-classifiers. Default 0.4.
    pub tournament: f32,
}

impl Default for XcsParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl XcsParams {
    /// Zero throughout (all zero bytes): a vacant learner's, replaced
    /// before it runs; not valid.
    pub(crate) const VACANT: XcsParams = XcsParams {
        max_population: 0,
        beta: 0.0,
        alpha: 0.0,
        eps0: 0.0,
        nu: 0,
        gamma: 0.0,
        theta_ga: 0,
        chi: 0.0,
        crossover: XcsCrossover::TwoPoint,
        mu: 0.0,
        mutation: XcsMutation::Fixed,
        error_first: false,
        theta_del: 0,
        delta: 0.0,
        theta_sub: 0,
        p_hash: 0.0,
        p_i: 0.0,
        eps_i: 0.0,
        f_i: 0.0,
        theta_mna: 0,
        ga_subsumption: false,
        as_subsumption: false,
        exploit_updates: false,
        tournament: 0.0,
    };

    /// The documented defaults, usable in `const` contexts.
    pub const DEFAULT: XcsParams = XcsParams {
        max_population: 400,
        beta: 0.2,
        alpha: 0.1,
        eps0: 10.0,
        nu: 5,
        gamma: 0.71,
        theta_ga: 25,
        chi: 0.8,
        crossover: XcsCrossover::Uniform,
        mu: 0.04,
        mutation: XcsMutation::Fixed,
        error_first: false,
        theta_del: 20,
        delta: 0.1,
        theta_sub: 20,
        p_hash: 0.33,
        p_i: 10.0,
        eps_i: 0.0,
        f_i: 0.01,
        theta_mna: 0,
        ga_subsumption: true,
        as_subsumption: true,
        exploit_updates: false,
        tournament: 0.4,
    };

    /// The value of `param` (integers as `f32`).
    pub fn value(&self, param: XcsParam) -> f32 {
        match param {
            XcsParam::MaxPopulation => self.max_population as f32,
            XcsParam::Beta => self.beta,
            XcsParam::Alpha => self.alpha,
            XcsParam::Eps0 => self.eps0,
            XcsParam::Nu => self.nu as f32,
            XcsParam::Gamma => self.gamma,
            XcsParam::ThetaGa => self.theta_ga as f32,
            XcsParam::Chi => self.chi,
            XcsParam::Mu => self.mu,
            XcsParam::ThetaDel => self.theta_del as f32,
            XcsParam::Delta => self.delta,
            XcsParam::ThetaSub => self.theta_sub as f32,
            XcsParam::PHash => self.p_hash,
            XcsParam::PI => self.p_i,
            XcsParam::EpsI => self.eps_i,
            XcsParam::FI => self.f_i,
            XcsParam::ThetaMna => self.theta_mna as f32,
            XcsParam::Tournament => self.tournament,
        }
    }

    /// Every parameter in its range ([`XcsParam::range`]).
    ///
    /// # Errors
    ///
    /// [`XcsError::Param`] with [`XcsParamError::Range`] naming the first
    /// parameter out of range.
    pub fn validate(&self) -> Result<(), XcsError> {
        match XcsParam::ALL
            .into_iter()
            .find(|&p| !p.range().contains(self.value(p)))
        {
            Some(p) => Err(XcsError::Param(XcsParamError::Range(p))),
            None => Ok(()),
        }
    }

    /// [`XcsParams::validate`], and that the strength type `S` holds every
    /// rate and payoff-sized value as what it means ([`holds`]), and an
    /// action-set size (a count of micro-classifiers) up to `max_population`.
    ///
    /// # Errors
    ///
    /// What [`XcsParams::validate`] refuses, then [`XcsError::Param`] with
    /// [`XcsParamError::Unrepresentable`] naming the first value `S`
    /// cannot hold.
    pub fn validate_for<S: Strength>(&self) -> Result<(), XcsError> {
        self.validate()?;
        use XcsParam::*;
        let rates = [
            (Beta, self.beta),
            (Alpha, self.alpha),
            (Eps0, self.eps0),
            (Gamma, self.gamma),
            (Delta, self.delta),
            (PI, self.p_i),
            (EpsI, self.eps_i),
            (FI, self.f_i),
            (FI, self.f_i * FITNESS_REDUCTION),
        ];
        if let Some((p, _)) = rates.into_iter().find(|&(_, v)| !holds::<S>(v)) {
            return Err(XcsError::Param(XcsParamError::Unrepresentable(p)));
        }
        // Action-set sizes, numerosity products (kappa * num) and the count
        // itself must fit below the type's maximum, exactly.
        let count = self.max_population as f32;
        if S::from_f32(count).to_f32() != count || count >= S::MAX.to_f32() {
            return Err(XcsError::Param(XcsParamError::Unrepresentable(
                MaxPopulation,
            )));
        }
        Ok(())
    }
}

/// The fraction of the parents' fitness an offspring starts with.
pub(crate) const FITNESS_REDUCTION: f32 = 0.1;

/// A probability as a threshold on a uniform 32-bit draw.
pub(crate) fn threshold(probability: f32) -> u64 {
    (probability.clamp(0.0, 1.0) as f64 * 4_294_967_296.0) as u64
}

/// The parameters converted to the strength type and to integer thresholds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rates<S> {
    pub(crate) beta: S,
    pub(crate) alpha: S,
    pub(crate) eps0: S,
    pub(crate) gamma: S,
    pub(crate) delta: S,
    pub(crate) p_i: S,
    pub(crate) eps_i: S,
    pub(crate) f_i: S,
    pub(crate) one: S,
    pub(crate) half: S,
    pub(crate) fitness_reduction: S,
    /// `exp < mam_until` iff `exp < 1 / beta`: the MAM's averaging steps.
    pub(crate) mam_until: u32,
    pub(crate) chi: u64,
    pub(crate) mu: u64,
    pub(crate) p_hash: u64,
    pub(crate) tournament: u64,
}

impl<S: Strength> Rates<S> {
    /// Zero throughout: a vacant learner's, replaced before it runs.
    pub(crate) const VACANT: Self = Self {
        beta: S::ZERO,
        alpha: S::ZERO,
        eps0: S::ZERO,
        gamma: S::ZERO,
        delta: S::ZERO,
        p_i: S::ZERO,
        eps_i: S::ZERO,
        f_i: S::ZERO,
        one: S::ZERO,
        half: S::ZERO,
        fitness_reduction: S::ZERO,
        mam_until: 0,
        chi: 0,
        mu: 0,
        p_hash: 0,
        tournament: 0,
    };

    pub(crate) fn new(params: &XcsParams) -> Self {
        Self {
            beta: S::from_f32(params.beta),
            alpha: S::from_f32(params.alpha),
            eps0: S::from_f32(params.eps0),
            gamma: S::from_f32(params.gamma),
            delta: S::from_f32(params.delta),
            p_i: S::from_f32(params.p_i),
            eps_i: S::from_f32(params.eps_i),
            f_i: S::from_f32(params.f_i),
            one: S::from_ratio(1, 1),
            half: S::from_ratio(1, 2),
            fitness_reduction: S::from_f32(FITNESS_REDUCTION),
            // The smallest whole number not below 1 / beta.
            mam_until: {
                let inverse = 1.0 / params.beta as f64;
                let whole = inverse as u32;
                if (whole as f64) < inverse {
                    whole + 1
                } else {
                    whole
                }
            },
            chi: threshold(params.chi),
            mu: threshold(params.mu),
            p_hash: threshold(params.p_hash),
            tournament: threshold(params.tournament),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::{I16F16, I20F12};

    #[test]
    fn defaults_are_valid_for_every_type() {
        let params = XcsParams::default();
        assert!(params.validate_for::<I16F16>().is_ok());
        assert!(params.validate_for::<I20F12>().is_ok());
        assert!(params.validate_for::<f32>().is_ok());
        assert!(params.validate_for::<f64>().is_ok());
        assert_eq!(Rates::<f32>::new(&params).mam_until, 5);
        assert_eq!(
            Rates::<f32>::new(&XcsParams {
                beta: 0.3,
                ..params
            })
            .mam_until,
            4
        );
    }

    #[test]
    fn out_of_range_and_unrepresentable_are_refused() {
        let params = XcsParams::default();
        let range = |p| Err(XcsError::Param(XcsParamError::Range(p)));
        let unheld = |p| Err(XcsError::Param(XcsParamError::Unrepresentable(p)));
        assert_eq!(
            XcsParams {
                beta: 0.0,
                ..params
            }
            .validate(),
            range(XcsParam::Beta)
        );
        assert_eq!(
            XcsParams { nu: 0, ..params }.validate(),
            range(XcsParam::Nu)
        );
        assert_eq!(
            XcsParams {
                eps0: 0.0,
                ..params
            }
            .validate(),
            range(XcsParam::Eps0)
        );
        assert_eq!(
            XcsParams {
                tournament: 1.5,
                ..params
            }
            .validate(),
            range(XcsParam::Tournament)
        );
        // I20F12's step is 1/4096: a beta of 0.0001 becomes zero.
        assert_eq!(
            XcsParams {
                beta: 0.0001,
                ..params
            }
            .validate_for::<I20F12>(),
            unheld(XcsParam::Beta)
        );
        assert_eq!(
            XcsParams {
                max_population: 40_000,
                ..params
            }
            .validate_for::<I16F16>(),
            unheld(XcsParam::MaxPopulation)
        );
        assert!(XcsParams {
            max_population: 40_000,
            ..params
        }
        .validate_for::<I20F12>()
        .is_ok());
    }
}
