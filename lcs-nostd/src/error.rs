//! The engine's error type.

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
    Xcs(crate::xcs::XcsError),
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
