//! The engine's error type.

use crate::limits::MAX_ACTIONS;
use core::fmt;

/// Everything the engine can refuse.
///
/// New variants may be added in a minor release: a `match` on it needs a
/// wildcard arm. Variants keep their position, so an error sent over the
/// link ([`ProtocolError::Engine`](crate::protocol::ProtocolError::Engine))
/// decodes the same on both sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Error {
    /// A width of zero or above [`MAX_BITS`](crate::message::MAX_BITS), or a
    /// number of conditions other than 1 to
    /// [`MAX_CONDITIONS`](crate::classifier::MAX_CONDITIONS).
    Width,
    /// A symbol other than `0`, `1` (or `#` in a condition), or text that is
    /// not `conditions : action`.
    Symbol,
    /// A message, condition or action whose width is not the system's, or a
    /// rule base of another shape.
    ShapeMismatch,
    /// A parameter outside its documented range.
    Param(ParamError),
    /// A message list longer than [`MAX_LIST`](crate::MAX_LIST).
    Capacity,
    /// Snapshot bytes that do not decode to a rule base.
    Decode,
    /// A rule base holding a strength that is NaN or infinite.
    NotFinite,
    /// A snapshot that does not fit the buffer it is encoded into.
    Encode,
    /// What an XCS node of the hierarchy refuses
    /// ([`Hierarchy::use_xcs`](crate::robot::Hierarchy::use_xcs)).
    Xcs(XcsError),
}

/// A parameter the engine refuses: which one, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ParamError {
    /// The parameter lies outside its range ([`Param::range`]).
    Range(Param),
    /// The parameter is not zero but the strength type turns it into zero,
    /// or into a value more than 5% away: it would not mean what it says.
    Unrepresentable(Param),
}

/// A field of [`Params`](crate::Params), for errors. New fields may be
/// added in a minor release.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Param {
    /// `bid_coefficient`.
    BidCoefficient,
    /// `specificity_weight`.
    SpecificityWeight,
    /// `bid_noise`.
    BidNoise,
    /// `bid_tax`.
    BidTax,
    /// `life_tax`.
    LifeTax,
    /// `initial_strength`.
    InitialStrength,
    /// `discount`.
    Discount,
    /// `dont_care`.
    DontCare,
    /// `pass_through`.
    PassThrough,
    /// `crossover`.
    Crossover,
    /// `mutation`.
    Mutation,
    /// `ga_period`.
    GaPeriod,
    /// `ga_pairs`.
    GaPairs,
    /// `crowding_factor`.
    CrowdingFactor,
    /// `crowding_subpop`.
    CrowdingSubpop,
    /// `cover_threshold`.
    CoverThreshold,
    /// `explore_uniform`.
    ExploreUniform,
}

impl Param {
    /// The field's name (the command line's flag, with `-` for `_`).
    pub fn name(self) -> &'static str {
        match self {
            Param::BidCoefficient => "bid_coefficient",
            Param::SpecificityWeight => "specificity_weight",
            Param::BidNoise => "bid_noise",
            Param::BidTax => "bid_tax",
            Param::LifeTax => "life_tax",
            Param::InitialStrength => "initial_strength",
            Param::Discount => "discount",
            Param::DontCare => "dont_care",
            Param::PassThrough => "pass_through",
            Param::Crossover => "crossover",
            Param::Mutation => "mutation",
            Param::GaPeriod => "ga_period",
            Param::GaPairs => "ga_pairs",
            Param::CrowdingFactor => "crowding_factor",
            Param::CrowdingSubpop => "crowding_subpop",
            Param::CoverThreshold => "cover_threshold",
            Param::ExploreUniform => "explore_uniform",
        }
    }

    /// The values it may take: the one table [`Params::validate`](crate::Params::validate)
    /// checks and every message quotes.
    pub fn range(self) -> Range {
        let unit = Range::closed(0.0, 1.0);
        match self {
            Param::BidCoefficient => Range {
                low_open: true,
                high_open: true,
                ..unit
            },
            Param::LifeTax => Range {
                high_open: true,
                ..unit
            },
            Param::BidNoise => Range::closed(0.0, 10.0),
            Param::InitialStrength => Range {
                low_open: true,
                ..Range::closed(0.0, 10_000.0)
            },
            Param::GaPeriod => Range::whole(1, 1_000_000),
            Param::GaPairs => Range::whole(1, 4),
            Param::CrowdingFactor => Range::whole(1, 16),
            Param::CrowdingSubpop => Range::whole(1, 64),
            Param::SpecificityWeight
            | Param::BidTax
            | Param::Discount
            | Param::DontCare
            | Param::PassThrough
            | Param::Crossover
            | Param::Mutation
            | Param::CoverThreshold
            | Param::ExploreUniform => unit,
        }
    }

    /// Every parameter, in [`Params`](crate::Params)' order.
    pub const ALL: [Param; 17] = [
        Param::BidCoefficient,
        Param::SpecificityWeight,
        Param::BidNoise,
        Param::BidTax,
        Param::LifeTax,
        Param::InitialStrength,
        Param::Discount,
        Param::DontCare,
        Param::PassThrough,
        Param::Crossover,
        Param::Mutation,
        Param::GaPeriod,
        Param::GaPairs,
        Param::CrowdingFactor,
        Param::CrowdingSubpop,
        Param::CoverThreshold,
        Param::ExploreUniform,
    ];
}

/// The values a parameter may take: an interval, each end open or closed;
/// whole numbers only for a count. Printed as messages quote it: `in (0, 1]`,
/// `between 1 and 4`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lower end.
    pub low: f32,
    /// The upper end.
    pub high: f32,
    /// Whether `low` itself is outside.
    pub low_open: bool,
    /// Whether `high` itself is outside.
    pub high_open: bool,
    /// Whether only whole numbers are inside (counts: `ga_period`).
    pub whole: bool,
}

impl Range {
    /// `[low, high]`.
    pub const fn closed(low: f32, high: f32) -> Self {
        Range {
            low,
            high,
            low_open: false,
            high_open: false,
            whole: false,
        }
    }

    /// The whole numbers from `low` to `high`.
    pub const fn whole(low: u32, high: u32) -> Self {
        Range {
            whole: true,
            ..Range::closed(low as f32, high as f32)
        }
    }

    /// Whether `value` lies in the range (NaN never does).
    pub fn contains(self, value: f32) -> bool {
        let above = if self.low_open {
            value > self.low
        } else {
            value >= self.low
        };
        let below = if self.high_open {
            value < self.high
        } else {
            value <= self.high
        };
        above && below && (!self.whole || value == (value as u32) as f32)
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.whole {
            return write!(f, "between {} and {}", self.low, self.high);
        }
        let open = if self.low_open { '(' } else { '[' };
        let close = if self.high_open { ')' } else { ']' };
        write!(f, "in {open}{}, {}{close}", self.low, self.high)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Width => {
                f.write_str("width must be between 1 and 32 bits, with 1 or 2 conditions")
            }
            Error::Symbol => f.write_str("unexpected symbol (expected 0, 1 or #)"),
            Error::ShapeMismatch => f.write_str("width differs from the system's shape"),
            Error::Param(ParamError::Range(p)) => {
                write!(f, "{} must be {}", p.name(), p.range())
            }
            Error::Param(ParamError::Unrepresentable(p)) => write!(
                f,
                "{} is not zero but the strength type makes it zero or more than 5% off",
                p.name()
            ),
            Error::Capacity => write!(
                f,
                "more than {} messages in a list",
                crate::limits::MAX_LIST
            ),
            Error::Decode => f.write_str("snapshot bytes do not decode to a rule base"),
            Error::NotFinite => f.write_str("a strength is NaN or infinite"),
            Error::Encode => f.write_str("the snapshot does not fit the buffer"),
            Error::Xcs(e) => write!(f, "XCS node: {e}"),
        }
    }
}

impl core::error::Error for Error {}

/// A field of [`XcsParams`](crate::xcs::XcsParams), for errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
#[allow(missing_docs)]
pub enum XcsParam {
    MaxPopulation,
    Beta,
    Alpha,
    Eps0,
    Nu,
    Gamma,
    ThetaGa,
    Chi,
    Mu,
    ThetaDel,
    Delta,
    ThetaSub,
    PHash,
    PI,
    EpsI,
    FI,
    ThetaMna,
    Tournament,
}

impl XcsParam {
    /// Every field, in the order
    /// [`XcsParams::validate`](crate::xcs::XcsParams::validate) checks them.
    pub const ALL: [XcsParam; 18] = [
        XcsParam::MaxPopulation,
        XcsParam::Beta,
        XcsParam::Alpha,
        XcsParam::Eps0,
        XcsParam::Nu,
        XcsParam::Gamma,
        XcsParam::ThetaGa,
        XcsParam::Chi,
        XcsParam::Mu,
        XcsParam::ThetaDel,
        XcsParam::Delta,
        XcsParam::ThetaSub,
        XcsParam::PHash,
        XcsParam::PI,
        XcsParam::EpsI,
        XcsParam::FI,
        XcsParam::ThetaMna,
        XcsParam::Tournament,
    ];

    /// The field's name.
    pub fn name(self) -> &'static str {
        match self {
            XcsParam::MaxPopulation => "max_population",
            XcsParam::Beta => "beta",
            XcsParam::Alpha => "alpha",
            XcsParam::Eps0 => "eps0",
            XcsParam::Nu => "nu",
            XcsParam::Gamma => "gamma",
            XcsParam::ThetaGa => "theta_ga",
            XcsParam::Chi => "chi",
            XcsParam::Mu => "mu",
            XcsParam::ThetaDel => "theta_del",
            XcsParam::Delta => "delta",
            XcsParam::ThetaSub => "theta_sub",
            XcsParam::PHash => "p_hash",
            XcsParam::PI => "p_i",
            XcsParam::EpsI => "eps_i",
            XcsParam::FI => "f_i",
            XcsParam::ThetaMna => "theta_mna",
            XcsParam::Tournament => "tournament",
        }
    }

    /// The values it may take
    /// ([`XcsParams::validate`](crate::xcs::XcsParams::validate) checks them).
    /// `theta_mna` must also not exceed the number of actions.
    pub fn range(self) -> Range {
        let unit = Range::closed(0.0, 1.0);
        let open_low = Range {
            low_open: true,
            ..unit
        };
        match self {
            XcsParam::MaxPopulation => Range::whole(1, u16::MAX as u32),
            XcsParam::Beta | XcsParam::Alpha | XcsParam::FI | XcsParam::Tournament => open_low,
            XcsParam::Eps0 => Range {
                low_open: true,
                ..Range::closed(0.0, 1_000_000.0)
            },
            XcsParam::Nu => Range::whole(1, 16),
            XcsParam::ThetaGa | XcsParam::ThetaDel | XcsParam::ThetaSub => {
                Range::whole(0, 1_000_000)
            }
            XcsParam::PI => Range::closed(-1_000_000.0, 1_000_000.0),
            XcsParam::EpsI => Range::closed(0.0, 1_000_000.0),
            XcsParam::ThetaMna => Range::whole(0, MAX_ACTIONS as u32),
            XcsParam::Gamma | XcsParam::Chi | XcsParam::Mu | XcsParam::Delta | XcsParam::PHash => {
                unit
            }
        }
    }
}

/// A parameter the XCS learner refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum XcsParamError {
    /// Outside its range ([`XcsParam::range`]), or `theta_mna` above the
    /// number of actions.
    Range(XcsParam),
    /// Not zero, but the strength type holds it as zero or more than 5% off
    /// (`crate::params::holds`), or (`max_population`) the type cannot hold an
    /// action-set size that large.
    Unrepresentable(XcsParam),
}

/// Everything the XCS learner refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum XcsError {
    /// A parameter out of range or not representable in the strength type.
    Param(XcsParamError),
    /// An input width of 0 or above 32 bits.
    Width,
    /// A number of actions below 1 or above [`MAX_ACTIONS`].
    Actions,
    /// An input whose width is not the learner's.
    ShapeMismatch,
    /// A capacity `N` of zero or above 65535 macro-classifier slots.
    Capacity,
    /// [`Xcs::reward`](crate::xcs::Xcs::reward) without a decision to reward.
    NoDecision,
    /// [`Xcs::decide`](crate::xcs::Xcs::decide) while the previous decision
    /// still awaits its reward.
    RewardDue,
    /// A population [`Xcs::restore`](crate::xcs::Xcs::restore) refuses: it
    /// does not fit the learner's slots, bound, input or actions, or holds
    /// a value that is not finite.
    Population,
}

impl fmt::Display for XcsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            XcsError::Param(XcsParamError::Range(p)) => {
                write!(f, "{} must be {}", p.name(), p.range())
            }
            XcsError::Param(XcsParamError::Unrepresentable(p)) => write!(
                f,
                "{} is not representable in the strength type (zero, more than 5% off or too large)",
                p.name()
            ),
            XcsError::Width => f.write_str("input width must be between 1 and 32 bits"),
            XcsError::Actions => write!(f, "number of actions must be between 1 and {MAX_ACTIONS}"),
            XcsError::ShapeMismatch => f.write_str("input width differs from the learner's"),
            XcsError::Capacity => f.write_str("capacity must be between 1 and 65535 slots"),
            XcsError::NoDecision => f.write_str("reward without a decision"),
            XcsError::RewardDue => f.write_str("decide before the previous decision's reward"),
            XcsError::Population => f.write_str(
                "a population that does not fit the learner (slots, N, input width, actions) or holds a value that is not finite",
            ),
        }
    }
}

impl core::error::Error for XcsError {}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn ranges_print_as_messages_quote_them_and_hold_their_ends() {
        let text = |param: Param| param.range().to_string();
        assert_eq!(text(Param::BidCoefficient), "in (0, 1)");
        assert_eq!(text(Param::LifeTax), "in [0, 1)");
        assert_eq!(text(Param::BidNoise), "in [0, 10]");
        assert_eq!(text(Param::InitialStrength), "in (0, 10000]");
        assert_eq!(text(Param::GaPeriod), "between 1 and 1000000");
        assert_eq!(text(Param::Mutation), "in [0, 1]");
        let life_tax = Param::LifeTax.range();
        assert!(life_tax.contains(0.0) && life_tax.contains(0.999));
        assert!(!life_tax.contains(1.0) && !life_tax.contains(-0.0001));
        assert!(!life_tax.contains(f32::NAN));
        assert!(!Param::BidCoefficient.range().contains(0.0));
        let pairs = Param::GaPairs.range();
        assert!(pairs.contains(1.0) && pairs.contains(4.0));
        assert!(!pairs.contains(0.0) && !pairs.contains(2.5) && !pairs.contains(5.0));
    }
}
