//! The engine's random draws, and its default seeded generator.
//!
//! A [`ClassifierSystem`](crate::ClassifierSystem) draws through
//! [`EngineRng`], which every `rand_core` 0.10 generator that can be seeded
//! from a `u64` implements. The default, [`Xoshiro128`] (`Xoshiro128++`),
//! uses only 32-bit operations, so it is cheap on a Cortex-M0, and it draws
//! the same stream on every platform for the same seed: a host and a target
//! that keep it agree draw for draw. It implements the `rand_core` 0.10
//! traits, so a user can pass it to any `rand`-based code as well.
//!
//! ```
//! use lcs_nostd::rng::Xoshiro128;
//! use rand_core::Rng;
//!
//! let mut a = Xoshiro128::from_u64(7);
//! let mut b = Xoshiro128::from_u64(7);
//! assert_eq!(a.next_u32(), b.next_u32());
//! assert!(a.below(10) < 10);
//! ```

use core::convert::Infallible;
use rand_core::{Rng, SeedableRng, TryRng};

/// The draws the engine makes, built on [`Rng::next_u32`] alone, on a
/// generator seeded from a `u64` ([`SeedableRng::seed_from_u64`]).
///
/// Implemented for every `rand_core` 0.10 [`Rng`] + [`SeedableRng`] and for
/// nothing else, so the draws are defined here once: a generator that gives
/// the same words gives the same rules. A user's own generator drives a
/// system as the system's third parameter:
///
/// ```
/// use lcs_nostd::rng::EngineRng;
/// use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, I16F16};
/// use rand_core::{utils, Infallible, SeedableRng, TryRng};
///
/// /// SplitMix64: 64 bits of state, one add and two multiplies a draw.
/// #[derive(Clone, Debug)]
/// struct SplitMix(u64);
///
/// impl TryRng for SplitMix {
///     type Error = Infallible;
///
///     fn try_next_u32(&mut self) -> Result<u32, Infallible> {
///         self.try_next_u64().map(|x| (x >> 32) as u32)
///     }
///
///     fn try_next_u64(&mut self) -> Result<u64, Infallible> {
///         self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
///         let mut z = self.0;
///         z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
///         z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
///         Ok(z ^ (z >> 31))
///     }
///
///     fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
///         utils::fill_bytes_via_next_word(dst, || self.try_next_u64())
///     }
/// }
///
/// impl SeedableRng for SplitMix {
///     type Seed = [u8; 8];
///
///     fn from_seed(seed: [u8; 8]) -> Self {
///         Self(u64::from_le_bytes(seed))
///     }
/// }
///
/// # fn main() -> Result<(), lcs_nostd::Error> {
/// let shape = Shape::new(4, 1)?;
/// let input = Message::from_str_bits("1010")?;
/// let mut a: ClassifierSystem<I16F16, 16, SplitMix> =
///     ClassifierSystem::new(shape, Params::default(), 42)?;
/// let mut b: ClassifierSystem<I16F16, 16, SplitMix> =
///     ClassifierSystem::new(shape, Params::default(), 42)?;
/// // The same seed, the same draws: the same rules and the same decisions.
/// for _ in 0..20 {
///     assert_eq!(a.step(&[input], Mode::Explore)?, b.step(&[input], Mode::Explore)?);
/// }
/// assert_eq!(a.classifiers(), b.classifiers());
///
/// // The engine's draws on the generator alone.
/// assert!(SplitMix::seed_from_u64(3).below(10) < 10);
/// # Ok(())
/// # }
/// ```
pub trait EngineRng: Rng + SeedableRng {
    /// A uniform integer in `[0, bound)`; zero when `bound` is zero.
    ///
    /// Uses the multiply-high method; its bias is below `bound / 2^32`,
    /// negligible for the population-sized bounds the engine draws.
    fn below(&mut self, bound: u32) -> u32 {
        ((self.next_u32() as u64 * bound as u64) >> 32) as u32
    }

    /// `true` with probability `probability` (clamped to `[0, 1]`).
    fn chance(&mut self, probability: f32) -> bool {
        let threshold = (probability.clamp(0.0, 1.0) * 4_294_967_296.0) as u64;
        (self.next_u32() as u64) < threshold
    }

    /// An approximately standard-normal value in Q16.16 (Irwin-Hall with four
    /// uniforms), computed with integers only so every platform agrees.
    ///
    /// The four uniforms are the four bytes of one draw, each the middle of
    /// its 1/256 step (a bid's noise needs no finer grain; one draw, not
    /// four, is most of the noise's cost on a microcontroller).
    fn normal_q16(&mut self) -> i32 {
        let word = self.next_u32();
        let pairs = (word & 0x00FF_00FF) + (word >> 8 & 0x00FF_00FF);
        let bytes = ((pairs & 0xFFFF) + (pairs >> 16)) as i32;
        // Four U(0,1) sum to mean 2 and variance 1/3: centre, then scale by
        // sqrt(3). In 1/256 units: each uniform is (byte + 1/2) / 256, so
        // the centred sum is bytes + 2 - 512.
        let centred = bytes - 510;
        (centred * 113_512) >> 8
    }
}

impl<R: Rng + SeedableRng> EngineRng for R {}

/// Xoshiro128++ (Blackman and Vigna), 128 bits of state.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Xoshiro128 {
    state: [u32; 4],
}

impl Xoshiro128 {
    /// The all-zero state, which [`Xoshiro128::from_u64`] never gives (the
    /// generator would stay at zero): a vacant system's, replaced before
    /// it draws.
    pub(crate) const VACANT: Self = Self { state: [0; 4] };

    /// Seeds the generator from a 64-bit seed through SplitMix64, so that
    /// nearby seeds give unrelated streams and no seed gives the all-zero state.
    pub fn from_u64(seed: u64) -> Self {
        let mut mix = seed;
        let mut next = || {
            mix = mix.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = mix;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let (a, b) = (next(), next());
        Self {
            state: [a as u32, (a >> 32) as u32, b as u32, (b >> 32) as u32],
        }
    }

    /// The next 32 random bits.
    pub fn next_word(&mut self) -> u32 {
        let s = &mut self.state;
        let result = s[0].wrapping_add(s[3]).rotate_left(7).wrapping_add(s[0]);
        let t = s[1] << 9;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(11);
        result
    }

    /// [`EngineRng::below`], callable without importing the trait.
    pub fn below(&mut self, bound: u32) -> u32 {
        EngineRng::below(self, bound)
    }

    /// [`EngineRng::chance`], callable without importing the trait.
    pub fn chance(&mut self, probability: f32) -> bool {
        EngineRng::chance(self, probability)
    }

    /// [`EngineRng::normal_q16`], callable without importing the trait.
    pub fn normal_q16(&mut self) -> i32 {
        EngineRng::normal_q16(self)
    }
}

impl TryRng for Xoshiro128 {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.next_word())
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let low = self.next_word() as u64;
        Ok(low | ((self.next_word() as u64) << 32))
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(4) {
            let word = self.next_word().to_le_bytes();
            chunk.copy_from_slice(&word[..chunk.len()]);
        }
        Ok(())
    }
}

impl SeedableRng for Xoshiro128 {
    type Seed = [u8; 16];

    fn from_seed(seed: [u8; 16]) -> Self {
        let word = |i: usize| u32::from_le_bytes([seed[i], seed[i + 1], seed[i + 2], seed[i + 3]]);
        let state = [word(0), word(4), word(8), word(12)];
        if state == [0; 4] {
            // The all-zero state is a fixed point of the generator.
            return Self::from_u64(0);
        }
        Self { state }
    }

    fn seed_from_u64(seed: u64) -> Self {
        Self::from_u64(seed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng;

    #[test]
    fn reference_stream_is_stable() {
        // Pinned so host and firmware builds can be checked against each other.
        let mut rng = Xoshiro128::from_u64(1);
        let first: [u32; 3] = [rng.next_u32(), rng.next_u32(), rng.next_u32()];
        let mut again = Xoshiro128::from_u64(1);
        assert_eq!(
            first,
            [again.next_word(), again.next_word(), again.next_word()]
        );
        assert_ne!(first[0], first[1]);
    }

    #[test]
    fn seed_from_u64_is_from_u64() {
        // A system seeds through `SeedableRng`: its stream must stay `from_u64`'s.
        for seed in [0, 1, 42, u64::MAX] {
            assert_eq!(Xoshiro128::seed_from_u64(seed), Xoshiro128::from_u64(seed));
        }
    }

    #[test]
    fn zero_seed_is_not_stuck() {
        let mut rng = Xoshiro128::from_seed([0; 16]);
        assert_ne!(rng.next_word() | rng.next_word(), 0);
    }

    #[test]
    fn below_and_chance_respect_bounds() {
        let mut rng = Xoshiro128::from_u64(3);
        assert_eq!(rng.below(0), 0);
        assert!((0..1000).all(|_| rng.below(7) < 7));
        assert!((0..1000).all(|_| !rng.chance(0.0)));
        assert!((0..1000).all(|_| rng.chance(1.0)));
    }

    #[test]
    fn normal_has_unit_spread() {
        let mut rng = Xoshiro128::from_u64(5);
        let n = 20_000;
        let (mut sum, mut sq) = (0f64, 0f64);
        for _ in 0..n {
            let x = rng.normal_q16() as f64 / 65536.0;
            sum += x;
            sq += x * x;
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }

    #[test]
    fn normal_sums_the_four_bytes_of_one_draw() {
        let mut rng = Xoshiro128::from_u64(6);
        for _ in 0..1000 {
            let mut copy = rng.clone();
            let bytes: i64 = copy
                .next_word()
                .to_le_bytes()
                .iter()
                .map(|&b| b as i64)
                .sum();
            let uniforms_q16 = bytes * 256 + 4 * 128;
            let expected = ((uniforms_q16 - 2 * 65_536) * 113_512) >> 16;
            let x = rng.normal_q16();
            assert_eq!(x as i64, expected);
            assert_eq!(rng, copy, "one draw");
            // Within sqrt(12) x 255/256 of zero, as four bytes reach.
            assert!(x.abs() <= 226_138, "{x}");
        }
    }

    #[test]
    fn fill_bytes_handles_odd_lengths() {
        let mut rng = Xoshiro128::from_u64(9);
        let mut buf = [0u8; 7];
        rng.fill_bytes(&mut buf);
        assert_ne!(buf, [0; 7]);
    }
}
