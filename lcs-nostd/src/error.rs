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

    /// The values it may take.
    pub fn range(self) -> &'static str {
        match self {
            Param::BidCoefficient => "in (0, 1)",
            Param::LifeTax => "in [0, 1)",
            Param::BidNoise => "in [0, 10]",
            Param::InitialStrength => "in (0, 10000]",
            Param::GaPeriod => "between 1 and 1000000",
            Param::GaPairs => "between 1 and 4",
            Param::CrowdingFactor => "between 1 and 16",
            Param::CrowdingSubpop => "between 1 and 64",
            _ => "in [0, 1]",
        }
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
        }
    }
}

impl core::error::Error for Error {}
