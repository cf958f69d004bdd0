//! Self-adaptive mutation, XCSF's for ternary conditions and integer
//! actions, on a log scale of [`LEVELS`] rates.
//!
//! XCSF gives every classifier two mutation rates of its own, one for its
//! condition and one for its action: each drawn uniformly from `[0.0005,
//! 1]` when covering creates the classifier, copied to its offspring, and
//! multiplied by `exp(N(0, 1))` (clamped to the same range) each time an
//! offspring is mutated, before the rate is used. Rates that make fit
//! offspring spread with them: early on most rates are high and the GA
//! searches widely; they fall as the population converges.
//!
//! Here a rate is a level `k` in `0..LEVELS`, `mu_k = 0.0005 * 2000^(k /
//! 15)`, and a classifier's two levels share one byte ([`MutationRates`]):
//! no floating point on the target and no more RAM per classifier. The
//! log-normal step is the normal deviate in units of the levels' spacing
//! (`ln 2000 / 15`, so about 1.97 levels per standard deviation), rounded;
//! the first level is the uniform `[0.0005, 1]` draw rounded on the log
//! scale. Each draw is one 32-bit number looked up in a table of
//! cumulative probabilities.
//!
//! ```
//! use lcs_nostd::xcs::mutation::{rate, LEVELS};
//!
//! assert!((rate(0) - 0.0005).abs() < 1e-6);
//! assert_eq!(rate(LEVELS - 1), 1.0);
//! ```

/// The number of mutation-rate levels.
pub const LEVELS: u8 = 16;

/// `mu_k` as a threshold on a uniform 32-bit draw (`round(mu_k * 2^32)`).
const RATE: [u64; LEVELS as usize] = [
    2147484, 3564499, 5916532, 9820551, 16300635, 27056599, 44909877, 74543629, 123731192,
    205375136, 340891780, 565828992, 939190870, 1558915332, 2587564563, 4294967296,
];

/// `P(level <= k) * 2^32` for `k < 15` of a rate drawn uniformly from
/// `[0.0005, 1]` and rounded to the nearest level on the log scale.
const FIRST: [u32; LEVELS as usize - 1] = [
    619540, 2446067, 5477827, 10510092, 18862894, 32727287, 55740089, 93937874, 157340441,
    262579149, 437259548, 727202690, 1208464619, 2007286908, 3333211546,
];

/// The largest step, in levels, the table below draws (about 5 standard
/// deviations): a larger one is drawn as this one, with a probability
/// below 1e-6.
const REACH: i32 = 10;

/// `P(step <= d) * 2^32` for `d` in `-REACH..REACH` of the normal deviate
/// `N(0, 1)` divided by the levels' spacing and rounded.
const STEP: [u32; 2 * REACH as usize] = [
    3178, 35509, 310167, 2123204, 11424372, 48515169, 163506448, 440708107, 960356068, 1717959851,
    2577007445, 3334611228, 3854259189, 4131460848, 4246452127, 4283542924, 4292844092, 4294657129,
    4294931787, 4294964118,
];

/// The mutation rate of `level` (for reports); 1 above the last level.
pub fn rate(level: u8) -> f32 {
    RATE.get(level as usize)
        .map_or(1.0, |&t| (t as f64 / 4_294_967_296.0) as f32)
}

/// A classifier's own mutation rates under self-adaptive mutation: the
/// levels of its condition's and of its action's, in one byte (the
/// condition's in the low four bits). Every byte is a valid pair.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MutationRates(u8);

impl MutationRates {
    /// Both levels 0: a classifier's under a fixed rate, where they are unused.
    pub const UNUSED: MutationRates = MutationRates(0);

    /// The levels `condition` and `action`, each clamped below [`LEVELS`].
    pub const fn new(condition: u8, action: u8) -> Self {
        let top = LEVELS - 1;
        let c = if condition > top { top } else { condition };
        let a = if action > top { top } else { action };
        Self(c | a << 4)
    }

    /// The level of the condition's rate.
    pub const fn condition(self) -> u8 {
        self.0 & 0x0F
    }

    /// The level of the action's rate.
    pub const fn action(self) -> u8 {
        self.0 >> 4
    }
}

/// The rate of `level` as a threshold on a uniform 32-bit draw.
pub(crate) fn threshold(level: u8) -> u64 {
    RATE[level.min(LEVELS - 1) as usize]
}

/// The level of a new classifier's rate, from the uniform draw `draw`.
pub(crate) fn first(draw: u32) -> u8 {
    FIRST
        .iter()
        .position(|&bound| draw < bound)
        .unwrap_or(FIRST.len()) as u8
}

/// `level` after one log-normal step, from the uniform draw `draw`.
pub(crate) fn adapt(level: u8, draw: u32) -> u8 {
    let index = STEP
        .iter()
        .position(|&bound| draw < bound)
        .unwrap_or(STEP.len());
    let step = index as i32 - REACH;
    (level as i32 + step).clamp(0, LEVELS as i32 - 1) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPSILON: f64 = 0.0005;

    fn spacing() -> f64 {
        (1.0 / EPSILON).ln() / (LEVELS - 1) as f64
    }

    fn scaled(p: f64) -> u64 {
        (p * 4_294_967_296.0).round() as u64
    }

    /// The standard normal's distribution function, from the series of erf
    /// (converges for the arguments below, |x| <= 6).
    fn phi(x: f64) -> f64 {
        let z = x / core::f64::consts::SQRT_2;
        let (mut term, mut sum) = (z, z);
        for n in 1..200 {
            term *= -z * z / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        0.5 * (1.0 + 2.0 / core::f64::consts::PI.sqrt() * sum)
    }

    #[test]
    fn the_tables_are_their_formulas() {
        let h = spacing();
        for (k, &t) in RATE.iter().enumerate() {
            let mu = (EPSILON * (k as f64 * h).exp()).min(1.0);
            assert!(t.abs_diff(scaled(mu)) <= 1, "rate of level {k}");
        }
        for (k, &t) in FIRST.iter().enumerate() {
            let bound = EPSILON * ((k as f64 + 0.5) * h).exp();
            let p = (bound - EPSILON) / (1.0 - EPSILON);
            assert!((t as u64).abs_diff(scaled(p)) <= 1, "first level {k}");
        }
        for (i, &t) in STEP.iter().enumerate() {
            let d = i as f64 - REACH as f64;
            let p = phi((d + 0.5) * h);
            assert!((t as u64).abs_diff(scaled(p)) <= 2, "step {d}");
        }
    }

    #[test]
    fn steps_are_symmetric_and_clamped() {
        let middle = REACH as usize;
        assert_eq!(
            adapt(7, STEP[middle - 1]),
            7,
            "the middle draw keeps the level"
        );
        assert_eq!(adapt(7, STEP[middle]), 8);
        assert_eq!(adapt(7, STEP[middle - 2]), 6);
        assert_eq!(adapt(0, 0), 0);
        assert_eq!(adapt(LEVELS - 1, u32::MAX), LEVELS - 1);
        for i in 0..STEP.len() / 2 {
            let (low, high) = (STEP[i] as u64, STEP[STEP.len() - 1 - i] as u64);
            assert!((low + high).abs_diff(1 << 32) <= 2, "symmetric at {i}");
        }
    }

    #[test]
    fn a_new_rate_is_mostly_high() {
        assert_eq!(first(0), 0);
        assert_eq!(first(u32::MAX), LEVELS - 1);
        // A uniform rate lies below 0.1 one time in ten.
        let level = (0..LEVELS).find(|&k| rate(k) > 0.1).unwrap();
        let below = FIRST[level as usize - 1] as f64 / 4_294_967_296.0;
        assert!((below - 0.1).abs() < 0.05, "{below}");
    }

    #[test]
    fn both_levels_share_a_byte() {
        let rates = MutationRates::new(3, 15);
        assert_eq!((rates.condition(), rates.action()), (3, 15));
        assert_eq!(MutationRates::new(99, 16), MutationRates::new(15, 15));
        for byte in 0..=255u8 {
            let rates = MutationRates(byte);
            assert_eq!(MutationRates::new(rates.condition(), rates.action()), rates);
        }
    }
}
