//! Strength arithmetic: one trait for fixed-point and floating-point numbers.
//!
//! Every strength update in the engine goes through [`Strength`], so the same
//! learning code runs on `I16F16` on a Cortex-M0 and on `f64` on a workstation.
//! Fixed-point operations saturate instead of wrapping; each saturation is
//! counted in [`Arith`], which the system reports, so a user can tell whether a
//! numeric type was too narrow for a task. Float operations clamp to the finite
//! range and count the clamp the same way.
//!
//! ```
//! use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength, I16F16};
//!
//! // Rewards near I16F16's limit of 32768 overflow the strengths: the
//! // system clamps them and counts each clamp.
//! let mut lcs: ClassifierSystem<I16F16, 8> =
//!     ClassifierSystem::new(Shape::new(2, 1).unwrap(), Params::default(), 3).unwrap();
//! for _ in 0..20 {
//!     lcs.step(&[Message::new(0b01, 2).unwrap()], Mode::Explore).unwrap();
//!     lcs.reward(I16F16::from_f32(30_000.0));
//! }
//! assert!(lcs.stats().arith.saturations > 0);
//! assert!(lcs.classifiers().iter().all(|c| c.strength <= <I16F16 as Strength>::MAX));
//! ```

use core::fmt::{Debug, Display};
use fixed::types::{I16F16, I20F12};
use serde::{de::DeserializeOwned, Serialize};

/// Counters of numeric events during learning.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Arith {
    /// Operations whose exact result lay outside the type's range and was clamped.
    pub saturations: u32,
    /// Non-zero taxes or payments on a non-zero strength that rounded to zero.
    pub rounding_losses: u32,
}

/// A number the classifier system can keep strengths in: [`I16F16`],
/// [`I20F12`], `f32` or `f64`.
///
/// The trait is sealed: it cannot be implemented outside this crate, so every
/// strength type is one whose operations are known to be deterministic (the
/// same operations on the same values give bit-identical results on every
/// platform). The arithmetic the engine does with strengths (saturating
/// operations, wide sums, taxes) is internal; a user needs only the name,
/// the range and the conversions below.
///
/// ```
/// use lcs_nostd::{Strength, I16F16};
///
/// fn describe<S: Strength>(value: f32) -> (&'static str, f32) {
///     (S::NAME, S::from_f32(value).to_f32())
/// }
/// assert_eq!(describe::<I16F16>(0.5), ("i16f16", 0.5));
/// // Conversions saturate at the type's range instead of wrapping.
/// assert_eq!(I16F16::from_f32(1e9), <I16F16 as Strength>::MAX);
/// assert_eq!(describe::<f32>(f32::NAN), ("f32", 0.0));
/// ```
///
/// Another crate can neither call the engine's arithmetic:
///
/// ```compile_fail,E0624
/// use lcs_nostd::Strength;
///
/// fn wide<S: Strength>(value: S) {
///     let _ = value.widen();
/// }
/// ```
///
/// nor add a strength type:
///
/// ```compile_fail,E0277
/// use lcs_nostd::Strength;
///
/// #[derive(Clone, Copy, Debug, PartialEq, PartialOrd, serde::Serialize, serde::Deserialize)]
/// struct Mine(f32);
///
/// impl core::fmt::Display for Mine {
///     fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
///         self.0.fmt(f)
///     }
/// }
///
/// impl Strength for Mine {
///     const NAME: &'static str = "mine";
///     const ZERO: Self = Mine(0.0);
///     const MAX: Self = Mine(f32::MAX);
///     const MIN: Self = Mine(f32::MIN);
///     fn from_f32(value: f32) -> Self {
///         Mine(value)
///     }
///     fn to_f32(self) -> f32 {
///         self.0
///     }
/// }
/// ```
// `Sealed` is crate-private on purpose: a public trait in a private module
// would seal the trait but leave its methods callable through a
// `S: Strength` bound; a crate-private one makes them uncallable too.
#[allow(private_bounds)]
pub trait Strength:
    Sealed + Copy + PartialEq + PartialOrd + Debug + Display + Serialize + DeserializeOwned + 'static
{
    /// Short name used in reports and on the wire (`"i16f16"`, `"f32"`, ...).
    const NAME: &'static str;
    /// Zero.
    const ZERO: Self;
    /// The largest finite value.
    const MAX: Self;
    /// The smallest finite value.
    const MIN: Self;

    /// Converts a parameter, saturating at the type's range; NaN gives zero.
    fn from_f32(value: f32) -> Self;
    /// Converts to `f32`, for reports and display.
    fn to_f32(self) -> f32;
}

/// The engine's arithmetic on strengths, out of reach of other crates.
pub(crate) mod sealed {
    use super::{Arith, Strength};
    use core::fmt::Debug;

    /// Every operation the engine performs on a strength. Implemented for
    /// the four strength types only; see [`Strength`].
    pub(crate) trait Sealed: Copy + PartialOrd {
        /// An accumulator for population-wide sums (roulette totals,
        /// action-set totals, means), wide enough that summing every
        /// strength cannot overflow: the raw bits as `i64` for fixed point,
        /// `f64` for floats.
        type Wide: Copy
            + PartialOrd
            + Debug
            + core::ops::Add<Output = Self::Wide>
            + core::ops::Sub<Output = Self::Wide>;
        /// The accumulator's zero.
        const WIDE_ZERO: Self::Wide;
        /// Exact conversion to the accumulator.
        fn widen(self) -> Self::Wide;
        /// Back from the accumulator, saturating.
        fn narrow(wide: Self::Wide, arith: &mut Arith) -> Self;
        /// `wide * fraction / 2^32`.
        fn wide_scale_u32(wide: Self::Wide, fraction: u32) -> Self::Wide;
        /// `values` summed in order in the accumulator, from
        /// [`Sealed::WIDE_ZERO`]: bit-identical to folding `+` over their
        /// [`Sealed::widen`]s.
        fn wide_sum<I: Iterator<Item = Self> + Clone>(values: I) -> Self::Wide {
            values.fold(Self::WIDE_ZERO, |total, v| total + v.widen())
        }
        /// Bounds `(low, high)` on [`Sealed::wide_sum`] of `values`, for a
        /// type where they cost much less than the sum; `None` (the default)
        /// when the caller should compute the sum.
        fn wide_sum_bounds<I: Iterator<Item = Self>>(
            _values: I,
        ) -> Option<(Self::Wide, Self::Wide)> {
            None
        }
        /// `wide / count`, narrowed; zero when `count` is zero.
        fn wide_mean(wide: Self::Wide, count: u32, arith: &mut Arith) -> Self;

        /// `numerator / denominator`; zero when `denominator` is zero.
        fn from_ratio(numerator: u32, denominator: u32) -> Self;
        /// Converts a Q16.16 fixed-point integer (`raw / 65536`).
        fn from_q16(raw: i32) -> Self;
        /// Saturating addition.
        fn add(self, rhs: Self, arith: &mut Arith) -> Self;
        /// Saturating subtraction.
        fn sub(self, rhs: Self, arith: &mut Arith) -> Self;
        /// Saturating multiplication.
        fn mul(self, rhs: Self, arith: &mut Arith) -> Self;
        /// `self * rhs` for a product known to lie in range: the bits of
        /// [`Sealed::mul`] without its saturation test.
        fn mul_in_range(self, rhs: Self) -> Self {
            self.mul(rhs, &mut Arith::default())
        }
        /// Division by a positive count; `self` when `count` is zero.
        fn div_count(self, count: u32) -> Self;
        /// `self.div_count(count) < threshold`, for the same answer
        /// without the division where the type allows (XCS's deletion
        /// vote asks it of every classifier).
        fn share_below(self, count: u32, threshold: Self) -> bool {
            self.div_count(count) < threshold
        }
        /// `self / rhs`, saturating; zero when `rhs` is zero.
        fn div(self, rhs: Self, arith: &mut Arith) -> Self;
        /// `numerator / denominator` of two accumulators, narrowed
        /// (saturating); zero when `denominator` is zero.
        fn wide_ratio(numerator: Self::Wide, denominator: Self::Wide, arith: &mut Arith) -> Self;
        /// `wide * count`, saturating at the accumulator's range.
        fn wide_mul_count(wide: Self::Wide, count: u32) -> Self::Wide;
        /// `wide * numerator / denominator`, a `denominator` of zero taken as
        /// the smallest positive value; clamped to the accumulator's range.
        fn wide_mul_ratio(wide: Self::Wide, numerator: Self, denominator: Self) -> Self::Wide;

        /// `rate * self`, counting a rounding loss when a non-zero rate
        /// applied to a non-zero strength vanishes.
        #[inline]
        fn portion(self, rate: Self, arith: &mut Arith) -> Self
        where
            Self: Strength,
        {
            let part = self.mul(rate, arith);
            if part == Self::ZERO && self != Self::ZERO && rate != Self::ZERO {
                arith.rounding_losses = arith.rounding_losses.saturating_add(1);
            }
            part
        }

        /// `self - self.portion(rate)`, with the same result and counts.
        fn taxed(self, rate: Self, arith: &mut Arith) -> Self
        where
            Self: Strength,
        {
            self.sub(self.portion(rate, arith), arith)
        }

        /// The larger of two values.
        fn max_of(self, other: Self) -> Self {
            if other > self {
                other
            } else {
                self
            }
        }

        /// The smaller of two values.
        fn min_of(self, other: Self) -> Self {
            if other < self {
                other
            } else {
                self
            }
        }
    }
}

pub(crate) use sealed::Sealed;

fn count(arith: &mut Arith) {
    arith.saturations = arith.saturations.saturating_add(1);
}

macro_rules! fixed_strength {
    ($ty:ty, $name:literal, $frac:literal) => {
        impl Strength for $ty {
            const NAME: &'static str = $name;
            const ZERO: Self = <$ty>::ZERO;
            const MAX: Self = <$ty>::MAX;
            const MIN: Self = <$ty>::MIN;

            fn from_f32(value: f32) -> Self {
                if value.is_nan() {
                    return Self::ZERO;
                }
                <$ty>::saturating_from_num(value)
            }
            fn to_f32(self) -> f32 {
                self.to_num()
            }
        }

        impl Sealed for $ty {
            type Wide = i64;
            const WIDE_ZERO: i64 = 0;

            fn widen(self) -> i64 {
                self.to_bits() as i64
            }
            fn narrow(wide: i64, arith: &mut Arith) -> Self {
                let clamped = wide.clamp(i32::MIN as i64, i32::MAX as i64);
                if clamped != wide {
                    count(arith);
                }
                Self::from_bits(clamped as i32)
            }
            fn wide_scale_u32(wide: i64, fraction: u32) -> i64 {
                ((wide as i128 * fraction as i128) >> 32) as i64
            }
            fn wide_mean(wide: i64, count: u32, arith: &mut Arith) -> Self {
                match (i32::try_from(wide), i32::try_from(count)) {
                    (_, Ok(0)) => Self::ZERO,
                    // A sum that fits 32 bits: a 32-bit division, the same quotient.
                    (Ok(wide), Ok(count)) => Self::from_bits(wide.wrapping_div(count)),
                    _ => Self::narrow(wide.checked_div(count as i64).unwrap_or(0), arith),
                }
            }
            #[inline]
            fn from_ratio(numerator: u32, denominator: u32) -> Self {
                if denominator == 0 {
                    return Self::ZERO;
                }
                // A whole count (the common case: set sizes, numerosities)
                // needs no 64-bit division, a long routine on a Cortex-M.
                let shifted = (numerator as i64) << $frac;
                let raw = if denominator == 1 {
                    shifted
                } else {
                    shifted / denominator as i64
                };
                Self::from_bits(raw.clamp(i32::MIN as i64, i32::MAX as i64) as i32)
            }
            fn from_q16(raw: i32) -> Self {
                let shifted = if $frac >= 16 {
                    (raw as i64) << ($frac - 16)
                } else {
                    (raw as i64) >> (16 - $frac)
                };
                Self::from_bits(shifted.clamp(i32::MIN as i64, i32::MAX as i64) as i32)
            }
            fn add(self, rhs: Self, arith: &mut Arith) -> Self {
                self.checked_add(rhs).unwrap_or_else(|| {
                    count(arith);
                    self.saturating_add(rhs)
                })
            }
            fn sub(self, rhs: Self, arith: &mut Arith) -> Self {
                self.checked_sub(rhs).unwrap_or_else(|| {
                    count(arith);
                    self.saturating_sub(rhs)
                })
            }
            #[inline]
            fn mul(self, rhs: Self, arith: &mut Arith) -> Self {
                // The same floor-rounded product and overflow test as `fixed`'s
                // checked_mul, which multiplies in i64 x i64 (about four times
                // the instructions on a Cortex-M): a 32 x 32 product fits i64.
                let product = (self.to_bits() as i64 * rhs.to_bits() as i64) >> $frac;
                if product == product as i32 as i64 {
                    Self::from_bits(product as i32)
                } else {
                    count(arith);
                    if (self < Self::ZERO) != (rhs < Self::ZERO) {
                        Self::MIN
                    } else {
                        Self::MAX
                    }
                }
            }
            #[inline]
            fn mul_in_range(self, rhs: Self) -> Self {
                Self::from_bits(((self.to_bits() as i64 * rhs.to_bits() as i64) >> $frac) as i32)
            }
            fn div(self, rhs: Self, arith: &mut Arith) -> Self {
                if rhs == Self::ZERO {
                    return Self::ZERO;
                }
                let quotient = ((self.to_bits() as i64) << $frac) / rhs.to_bits() as i64;
                Self::narrow(quotient, arith)
            }
            fn wide_ratio(numerator: i64, denominator: i64, arith: &mut Arith) -> Self {
                if denominator == 0 {
                    return Self::ZERO;
                }
                // A shifted numerator that fits 64 bits: a 64-bit division,
                // the same quotient (128-bit division is a long routine on a
                // Cortex-M).
                if let Some(shifted) = numerator.checked_mul(1 << $frac) {
                    if let Some(quotient) = shifted.checked_div(denominator) {
                        if let Ok(bits) = i32::try_from(quotient) {
                            return Self::from_bits(bits);
                        }
                    }
                }
                let quotient = ((numerator as i128) << $frac) / denominator as i128;
                let clamped = quotient.clamp(i32::MIN as i128, i32::MAX as i128);
                if clamped != quotient {
                    count(arith);
                }
                Self::from_bits(clamped as i32)
            }
            fn wide_mul_count(wide: i64, count: u32) -> i64 {
                wide.saturating_mul(count as i64)
            }
            fn wide_mul_ratio(wide: i64, numerator: Self, denominator: Self) -> i64 {
                let denominator = denominator.to_bits().max(1);
                // A product that fits 64 bits: a 64-bit division, the same
                // quotient (128-bit division is a long routine on a Cortex-M).
                if let Some(product) = wide.checked_mul(numerator.to_bits() as i64) {
                    return product / denominator as i64;
                }
                let product = wide as i128 * numerator.to_bits() as i128 / denominator as i128;
                product.clamp(i64::MIN as i128, i64::MAX as i128) as i64
            }
            #[inline]
            fn taxed(self, rate: Self, arith: &mut Arith) -> Self {
                if !(Self::ZERO..=Self::ONE).contains(&rate) {
                    return self.sub(self.portion(rate, arith), arith);
                }
                // A rate in [0, 1] takes at most all of the strength, toward
                // zero (the floor of a negative product is not below `self`),
                // so neither the product nor the difference can saturate.
                let tax = ((self.to_bits() as i64 * rate.to_bits() as i64) >> $frac) as i32;
                if tax == 0 && self != Self::ZERO && rate != Self::ZERO {
                    arith.rounding_losses = arith.rounding_losses.saturating_add(1);
                }
                Self::from_bits(self.to_bits() - tax)
            }
            #[inline]
            fn div_count(self, count: u32) -> Self {
                match i32::try_from(count) {
                    Ok(0) => self,
                    // The i64 quotient's bits, by a 32-bit division (one
                    // instruction on a Cortex-M4, a software call for i64).
                    Ok(count) => Self::from_bits(self.to_bits().wrapping_div(count)),
                    Err(_) => Self::from_bits((self.to_bits() as i64 / count as i64) as i32),
                }
            }
            #[inline]
            fn share_below(self, count: u32, threshold: Self) -> bool {
                // For self >= 0 the truncated quotient is the floor, and
                // floor(a / n) < t exactly when a < t n, for whole t.
                if count == 0 || self < Self::ZERO {
                    return self.div_count(count) < threshold;
                }
                (self.to_bits() as i64) < threshold.to_bits() as i64 * count as i64
            }
        }
    };
}

fixed_strength!(I16F16, "i16f16", 16);
fixed_strength!(I20F12, "i20f12", 12);

macro_rules! float_strength {
    ($ty:ty, $name:literal, $finite:ident $(, $extra:item)*) => {
        /// Clamps an infinite (or NaN) result back into the finite range.
        fn $finite(value: $ty, arith: &mut Arith) -> $ty {
            // One test on the common path, not three float compares.
            if value.is_finite() {
                return value;
            }
            count(arith);
            if value.is_nan() {
                0.0
            } else if value > 0.0 {
                <$ty>::MAX
            } else {
                <$ty>::MIN
            }
        }

        impl Strength for $ty {
            const NAME: &'static str = $name;
            const ZERO: Self = 0.0;
            const MAX: Self = <$ty>::MAX;
            const MIN: Self = <$ty>::MIN;

            fn from_f32(value: f32) -> Self {
                if value.is_nan() {
                    0.0
                } else {
                    (value as $ty).clamp(<$ty>::MIN, <$ty>::MAX)
                }
            }
            fn to_f32(self) -> f32 {
                self as f32
            }
        }

        impl Sealed for $ty {
            type Wide = f64;
            const WIDE_ZERO: f64 = 0.0;
            $($extra)*

            fn widen(self) -> f64 {
                self as f64
            }
            fn narrow(wide: f64, arith: &mut Arith) -> Self {
                $finite(wide as $ty, arith)
            }
            fn wide_scale_u32(wide: f64, fraction: u32) -> f64 {
                wide * (fraction as f64 / 4_294_967_296.0)
            }
            fn wide_mean(wide: f64, count: u32, arith: &mut Arith) -> Self {
                if count == 0 {
                    0.0
                } else {
                    Self::narrow(wide / count as f64, arith)
                }
            }
            fn from_ratio(numerator: u32, denominator: u32) -> Self {
                if denominator == 0 {
                    0.0
                } else {
                    numerator as $ty / denominator as $ty
                }
            }
            fn from_q16(raw: i32) -> Self {
                raw as $ty / 65536.0
            }
            fn add(self, rhs: Self, arith: &mut Arith) -> Self {
                $finite(self + rhs, arith)
            }
            fn sub(self, rhs: Self, arith: &mut Arith) -> Self {
                $finite(self - rhs, arith)
            }
            fn mul(self, rhs: Self, arith: &mut Arith) -> Self {
                $finite(self * rhs, arith)
            }
            #[inline]
            fn mul_in_range(self, rhs: Self) -> Self {
                self * rhs
            }
            fn div(self, rhs: Self, arith: &mut Arith) -> Self {
                if rhs == 0.0 {
                    0.0
                } else {
                    $finite(self / rhs, arith)
                }
            }
            fn wide_ratio(numerator: f64, denominator: f64, arith: &mut Arith) -> Self {
                if denominator == 0.0 {
                    0.0
                } else {
                    Self::narrow(numerator / denominator, arith)
                }
            }
            fn wide_mul_count(wide: f64, count: u32) -> f64 {
                (wide * count as f64).clamp(f64::MIN, f64::MAX)
            }
            fn wide_mul_ratio(wide: f64, numerator: Self, denominator: Self) -> f64 {
                let denominator = if denominator == 0.0 {
                    <$ty>::MIN_POSITIVE
                } else {
                    denominator
                };
                let product = wide * numerator as f64 / denominator as f64;
                if product.is_nan() {
                    0.0
                } else {
                    product.clamp(f64::MIN, f64::MAX)
                }
            }
            #[inline]
            fn taxed(self, rate: Self, arith: &mut Arith) -> Self {
                if !(0.0..=1.0).contains(&rate) {
                    return self.sub(self.portion(rate, arith), arith);
                }
                // With a rate in [0, 1] both the tax and the difference lie
                // within `self`'s magnitude: finite, so no clamp to test.
                let tax = self * rate;
                if tax == 0.0 && self != 0.0 && rate != 0.0 {
                    arith.rounding_losses = arith.rounding_losses.saturating_add(1);
                }
                self - tax
            }
            fn div_count(self, count: u32) -> Self {
                if count == 0 {
                    self
                } else {
                    self / count as $ty
                }
            }
        }
    };
}

float_strength!(
    f32,
    "f32",
    finite_f32,
    fn wide_sum<I: Iterator<Item = f32> + Clone>(values: I) -> f64 {
        exact_f32_sum(values.clone()).unwrap_or_else(|| values.fold(0.0, |t, v| t + v as f64))
    },
    fn wide_sum_bounds<I: Iterator<Item = f32>>(values: I) -> Option<(f64, f64)> {
        f32_sum_bounds(values)
    }
);
float_strength!(f64, "f64", finite_f64);

/// The f64 sum of f32 values, computed in an integer, when that gives the
/// same bits as adding them in turn in f64; `None` otherwise.
///
/// f64 is software on a Cortex-M4F (an addition costs about 140
/// instructions). Every value is a whole number of units `2^(low - 150)`,
/// `low` the smallest biased exponent, and below `2^(24 + high - low)` units.
/// If `count` such values stay below `2^53` units, every partial sum is an
/// f64, so each f64 addition was exact and the integer sum is the same number.
fn exact_f32_sum(values: impl Iterator<Item = f32> + Clone) -> Option<f64> {
    const MANTISSA: u32 = 0x7F_FFFF;
    // Biased exponents, subnormals (0) counted as 1, of the non-zero values.
    let (mut low, mut high, mut count) = (u32::MAX, 0, 0u32);
    for v in values.clone() {
        let bits = v.to_bits();
        let exponent = (bits >> 23) & 0xFF;
        if exponent == 0xFF {
            return None;
        }
        if bits << 1 != 0 {
            low = low.min(exponent.max(1));
            high = high.max(exponent.max(1));
        }
        count += 1;
    }
    if low > high {
        // No non-zero value: the fold from +0.0 gives +0.0.
        return Some(0.0);
    }
    if 24 + (high - low) + (u32::BITS - count.leading_zeros()) > 53 {
        return None;
    }
    let mut total = 0i64;
    for v in values {
        let bits = v.to_bits();
        let exponent = (bits >> 23) & 0xFF;
        let implicit = if exponent == 0 { 0 } else { MANTISSA + 1 };
        let units = (((bits & MANTISSA) | implicit) as i64) << (exponent.max(low) - low);
        total += if bits >> 31 == 0 { units } else { -units };
    }
    // Exact: |total| < 2^53, and the scale is a power of two in f64's normal range.
    let scale = f64::from_bits(((low as u64 + 1023) - 150) << 52);
    Some(total as f64 * scale)
}

/// Bounds on the f64 fold of f32 values from one pass in f32 (hardware on
/// a Cortex-M4F; the fold or [`exact_f32_sum`] costs many times more).
///
/// Recursive summation of `n` terms in a format of unit roundoff `u` is off
/// by at most `gamma(n - 1) * sum|v|`, `gamma(k) = k u / (1 - k u)`, and an
/// f32 sum of the `|v|` is within a factor `1 - gamma(n - 1)` of theirs. So
/// for `n <= 2^16` the f32 sum and the f64 fold (`u = 2^-24`, `2^-53`) differ
/// by less than `n * 2^-23 * magnitude`, `magnitude` the f32 sum of `|v|`.
/// The slack taken, about `n * 2^-21 * magnitude`, covers that four times
/// over, and its own rounding and that of `sum -+ slack` (relative `2^-24`)
/// with the rest. A `magnitude` above `2^-100` keeps the slack normal.
/// `None` for more than `2^16` values or a non-finite or tiny result.
fn f32_sum_bounds(values: impl Iterator<Item = f32>) -> Option<(f64, f64)> {
    let (mut sum, mut magnitude, mut count) = (0.0f32, 0.0f32, 0u32);
    for v in values {
        sum += v;
        magnitude += v.abs();
        count += 1;
    }
    if count > 1 << 16 || magnitude.is_nan() || magnitude <= 1e-30 {
        return None;
    }
    // count * 2^-21 is exact in f32.
    let slack = magnitude * (count as f32 / 2_097_152.0);
    let (low, high) = (sum - slack, sum + slack);
    (low.is_finite() && high.is_finite()).then_some((low as f64, high as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extremes<S: Strength>() {
        let mut arith = Arith::default();
        assert_eq!(S::MAX.add(S::MAX, &mut arith), S::MAX);
        assert_eq!(S::MIN.sub(S::MAX, &mut arith), S::MIN);
        assert_eq!(S::MAX.mul(S::MAX, &mut arith), S::MAX);
        assert_eq!(S::MIN.mul(S::MAX, &mut arith), S::MIN);
        assert_eq!(arith.saturations, 4);
        assert_eq!(S::MAX.div_count(0), S::MAX);
        assert_eq!(S::from_ratio(1, 0), S::ZERO);
        assert_eq!(S::from_f32(f32::INFINITY), S::MAX);
        assert_eq!(S::from_f32(f32::NEG_INFINITY), S::MIN);
        assert_eq!(S::from_f32(f32::NAN), S::ZERO);
    }

    #[test]
    fn every_type_saturates_at_its_extremes() {
        extremes::<I16F16>();
        extremes::<I20F12>();
        extremes::<f32>();
        extremes::<f64>();
    }

    proptest::proptest! {
        /// The 32-bit division gives the i64 quotient's bits, for every count.
        #[test]
        fn div_count_is_the_truncated_quotient(bits: i32, count: u32) {
            for (bits, count) in [(bits, count), (bits, count % 64), (i32::MIN, count)] {
                let quotient = if count == 0 { bits } else { (bits as i64 / count as i64) as i32 };
                proptest::prop_assert_eq!(I16F16::from_bits(bits).div_count(count).to_bits(), quotient);
                proptest::prop_assert_eq!(I20F12::from_bits(bits).div_count(count).to_bits(), quotient);
            }
        }

        /// The division-free comparison answers as the division would.
        #[test]
        fn share_below_is_the_quotient_compared(bits: i32, count: u32, threshold: i32) {
            for count in [count, count % 64, u32::MAX] {
                let (a, t) = (I16F16::from_bits(bits), I16F16::from_bits(threshold));
                proptest::prop_assert_eq!(a.share_below(count, t), a.div_count(count) < t);
                let (a, t) = (I20F12::from_bits(bits), I20F12::from_bits(threshold));
                proptest::prop_assert_eq!(a.share_below(count, t), a.div_count(count) < t);
            }
        }

        /// Its 32-bit shortcut gives the i64 quotient, narrowed, and counts alike.
        #[test]
        fn wide_mean_is_the_narrowed_quotient(wide: i64, small: i32, count: u32) {
            for (wide, count) in [(wide, count), (small as i64, count), (small as i64, count % 64)] {
                let (mut fast, mut slow) = (Arith::default(), Arith::default());
                let quotient = wide.checked_div(count as i64).unwrap_or(0);
                proptest::prop_assert_eq!(
                    I16F16::wide_mean(wide, count, &mut fast),
                    I16F16::narrow(quotient, &mut slow)
                );
                proptest::prop_assert_eq!(fast, slow);
            }
        }

        /// Its 64-bit shortcut gives the 128-bit quotient, clamped, and
        /// counts alike.
        #[test]
        fn wide_ratio_is_the_clamped_quotient(numerator: i64, small: i32, denominator: i64, divisor: i32) {
            for (numerator, denominator) in [
                (numerator, denominator),
                (small as i64, divisor as i64),
                (small as i64, denominator),
                (i64::MIN, -1),
                // Quotients past 32 bits that the 64-bit division reaches.
                (i32::MAX as i64, 1),
                (i64::MAX >> 16, 1),
                (small as i64, -1),
                (-(small as i64), divisor as i64),
            ] {
                if denominator == 0 {
                    let mut arith = Arith::default();
                    proptest::prop_assert_eq!(I16F16::wide_ratio(numerator, 0, &mut arith), I16F16::ZERO);
                    proptest::prop_assert_eq!(I20F12::wide_ratio(numerator, 0, &mut arith), I20F12::ZERO);
                    continue;
                }
                let (mut fast16, mut fast12) = (Arith::default(), Arith::default());
                let got = [
                    (I16F16::wide_ratio(numerator, denominator, &mut fast16).to_bits(), 16, fast16),
                    (I20F12::wide_ratio(numerator, denominator, &mut fast12).to_bits(), 12, fast12),
                ];
                for (bits, frac, arith) in got {
                    let quotient = ((numerator as i128) << frac) / denominator as i128;
                    let clamped = quotient.clamp(i32::MIN as i128, i32::MAX as i128);
                    proptest::prop_assert_eq!(bits as i128, clamped);
                    proptest::prop_assert_eq!(arith.saturations, u32::from(clamped != quotient));
                }
            }
        }

        /// Its 64-bit shortcut gives the 128-bit quotient, clamped.
        #[test]
        fn wide_mul_ratio_is_the_clamped_quotient(wide: i64, small: i32, numerator: i32, denominator: i32) {
            for (wide, numerator, denominator) in [
                (wide, numerator, denominator),
                (small as i64, numerator, denominator),
                (i64::MAX, -1, 1),
                (i64::MIN, i32::MIN, -5),
                (small as i64, numerator, 0),
            ] {
                let slow = (wide as i128 * numerator as i128 / denominator.max(1) as i128)
                    .clamp(i64::MIN as i128, i64::MAX as i128) as i64;
                let (n, d) = (I16F16::from_bits(numerator), I16F16::from_bits(denominator));
                proptest::prop_assert_eq!(I16F16::wide_mul_ratio(wide, n, d), slow);
                let (n, d) = (I20F12::from_bits(numerator), I20F12::from_bits(denominator));
                proptest::prop_assert_eq!(I20F12::wide_mul_ratio(wide, n, d), slow);
            }
        }
    }

    /// `mul` must stay bit-identical to `fixed`'s checked and saturating products.
    fn mul_agrees_with_fixed<T: Strength + fixed::traits::Fixed<Bits = i32>>() {
        let edges = [
            0,
            1,
            -1,
            2,
            -2,
            0xFFFF,
            0x1_0000,
            -0x1_0000,
            0x7FFF_FFFF,
            -0x8000_0000,
        ];
        let mut state = 0x1234_5678_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            // Mixed magnitudes, so products land on both sides of the range.
            (state as i32) >> (state % 31)
        };
        let values: Vec<i32> = edges.into_iter().chain((0..2000).map(|_| next())).collect();
        for &a in &values {
            for &b in &values[..200] {
                let (x, y) = (T::from_bits(a), T::from_bits(b));
                let mut arith = Arith::default();
                let want = x.checked_mul(y).unwrap_or(x.saturating_mul(y));
                assert_eq!(Sealed::mul(x, y, &mut arith), want, "{a} * {b}");
                assert_eq!(arith.saturations, x.checked_mul(y).is_none() as u32);
                if let Some(product) = x.checked_mul(y) {
                    assert_eq!(x.mul_in_range(y), product, "{a} * {b}");
                }
            }
        }
    }

    #[test]
    fn fixed_mul_matches_the_fixed_crate() {
        mul_agrees_with_fixed::<I16F16>();
        mul_agrees_with_fixed::<I20F12>();
    }

    #[test]
    fn f32_sums_match_the_f64_fold() {
        let fold = |v: &[f32]| v.iter().fold(0.0f64, |t, &x| t + x as f64);
        let mut state = 0x9E37_79B9_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state
        };
        for round in 0..20_000 {
            let len = (next() % 70) as usize;
            // Narrow exponent windows (the exact path) and wide ones (the fallback).
            let window = [4, 12, 24, 40, 255][round % 5];
            let base = next() % (255 - window.min(254));
            let values: Vec<f32> = (0..len)
                .map(|_| {
                    let r = next();
                    let exponent = (base + r % window.max(1)).min(254);
                    let bits = (r & 0x8000_0000) | (exponent << 23) | (next() & 0x7F_FFFF);
                    if r % 17 == 0 {
                        0.0
                    } else {
                        f32::from_bits(bits)
                    }
                })
                .collect();
            let want = fold(&values);
            let got = f32::wide_sum(values.iter().copied());
            assert_eq!(got.to_bits(), want.to_bits(), "{values:?}");
            if let Some((low, high)) = f32::wide_sum_bounds(values.iter().copied()) {
                assert!(low <= want && want <= high, "{values:?}");
            }
        }
        assert_eq!(f32::wide_sum([-0.0f32, -0.0].into_iter()).to_bits(), 0);
        assert_eq!(f32::wide_sum([1.5f32, -1.5].into_iter()).to_bits(), 0);
        let subnormal = f32::from_bits(3);
        assert_eq!(
            f32::wide_sum([subnormal; 5].into_iter()),
            fold(&[subnormal; 5])
        );
    }

    #[test]
    fn taxed_matches_portion_and_sub() {
        fn check<S: Strength>(strengths: &[f32], rates: &[f32]) {
            for &s in strengths {
                for &r in rates {
                    let (s, r) = (S::from_f32(s), S::from_f32(r));
                    let (mut fast, mut slow) = (Arith::default(), Arith::default());
                    let want = s.sub(s.portion(r, &mut slow), &mut slow);
                    assert_eq!(s.taxed(r, &mut fast), want, "{s} {r}");
                    assert_eq!(fast, slow, "{s} {r}");
                }
            }
        }
        let strengths = [
            0.0, 1e-5, 0.01, 1.0, 123.456, -0.01, -7.5, 32_767.0, -32_768.0, 1e30,
        ];
        let rates = [0.0, 1e-6, 0.001, 0.1, 0.5, 1.0, 1.5, -0.25];
        check::<I16F16>(&strengths, &rates);
        check::<I20F12>(&strengths, &rates);
        check::<f32>(&strengths, &rates);
        check::<f64>(&strengths, &rates);
    }

    #[test]
    fn ratio_and_q16_are_exact_where_representable() {
        assert_eq!(I16F16::from_ratio(3, 4), I16F16::from_f32(0.75));
        assert_eq!(f32::from_ratio(3, 4), 0.75);
        assert_eq!(I16F16::from_q16(65536 / 2), I16F16::from_f32(0.5));
        assert_eq!(I20F12::from_q16(65536 * 3), I20F12::from_f32(3.0));
        assert_eq!(f64::from_q16(-65536), -1.0);
    }

    #[test]
    fn tiny_portion_counts_a_rounding_loss() {
        let mut arith = Arith::default();
        let strength = I20F12::from_f32(0.01);
        assert_eq!(
            strength.portion(I20F12::from_f32(0.01), &mut arith),
            I20F12::ZERO
        );
        assert_eq!(arith.rounding_losses, 1);
        let f = 0.01f32.portion(0.01, &mut arith);
        assert!(f > 0.0);
        assert_eq!(arith.rounding_losses, 1);
    }

    #[test]
    fn wide_sums_do_not_saturate() {
        let mut arith = Arith::default();
        let total = (0..400).fold(I16F16::WIDE_ZERO, |t, _| t + I16F16::MAX.widen());
        assert_eq!(I16F16::narrow(total, &mut arith), I16F16::MAX);
        assert_eq!(arith.saturations, 1);
        let mean = I16F16::wide_mean(total, 400, &mut arith);
        assert_eq!(mean, I16F16::MAX);
        assert_eq!(arith.saturations, 1);
    }

    #[test]
    fn scale_draws_below_the_bound() {
        let bound = I16F16::from_f32(10.0).widen();
        assert_eq!(I16F16::wide_scale_u32(bound, 0), I16F16::WIDE_ZERO);
        assert!(I16F16::wide_scale_u32(bound, u32::MAX) < bound);
        assert!(f32::wide_scale_u32(10.0, u32::MAX) <= 10.0);
    }
}
