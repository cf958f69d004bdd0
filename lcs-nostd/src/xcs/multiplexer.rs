//! The 6-multiplexer as the target runs it: one loop, here, that the
//! firmware's measure program times and a host test repeats, so the two
//! can be compared bit for bit.
//!
//! Explore and exploit trials alternate (a *pair* is one of each); inputs
//! come from a [`Xoshiro128`] of the run's seed; a right answer earns
//! [`REWARD`]. The run reports the first pair at which the last 1000
//! exploit answers held 99% right ones (XCSF's count), how many of the last
//! 1000 were right, a CRC-32 of every action taken and one of the final
//! population.
//!
//! ```
//! use lcs_nostd::xcs::{multiplexer, Xcs, XcsParams};
//! use lcs_nostd::I16F16;
//!
//! let mut xcs: Box<Xcs<I16F16, 400>> = Box::new(Xcs::new(XcsParams::DEFAULT, 6, 2, 1).unwrap());
//! let run = multiplexer::run(&mut xcs, 4000, 1, |_explore, trial| trial()).unwrap();
//! assert!(run.pairs_to_99.is_some_and(|pair| pair < 4000));
//! assert!(run.last_right >= 990);
//! ```

use super::{Xcs, XcsError};
use crate::checksum::Crc32;
use crate::message::Message;
use crate::rng::{EngineRng, Xoshiro128};
use crate::strength::Strength;

/// Input bits: two address bits (positions 0 and 1), four data bits.
pub const BITS: u8 = 6;
const ADDRESS_BITS: u8 = 2;
/// The reward of a right answer (XCS's 1000; `eps0` is 1% of it).
pub const REWARD: f32 = 1000.0;
/// Exploit answers in the window of the 99% criterion.
pub const WINDOW: usize = 1000;

/// The answer for `input`: the data bit the address bits name.
pub fn answer(input: Message) -> u8 {
    let address = (input.bits() & ((1 << ADDRESS_BITS) - 1)) as u8;
    u8::from(input.bit(ADDRESS_BITS + address))
}

/// What a run learned. Its `Display` is the line the firmware prints and
/// a host test rebuilds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Run {
    /// The learner's macro-classifier slots (its `N`).
    pub slots: usize,
    /// Explore and exploit pairs run.
    pub pairs: u32,
    /// The seed of the inputs.
    pub seed: u64,
    /// The first pair at which the last [`WINDOW`] exploit answers held 99%
    /// right ones; `None` if none did.
    pub pairs_to_99: Option<u32>,
    /// Right answers among the last [`WINDOW`] exploit trials.
    pub last_right: u32,
    /// CRC-32 of every action taken, explore and exploit, in order.
    pub actions: u32,
    /// [`Xcs::fingerprint`] of the population at the end.
    pub population: u32,
    /// Macro-classifiers at the end.
    pub macro_classifiers: usize,
}

impl core::fmt::Display for Run {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{} slots, {} pairs, seed {}, 99% at pair {}, last {WINDOW} right {}, actions {:08x}, population {:08x}, {} macro-classifiers",
            self.slots,
            self.pairs,
            self.seed,
            self.pairs_to_99.unwrap_or(0),
            self.last_right,
            self.actions,
            self.population,
            self.macro_classifiers
        )
    }
}

/// Runs `pairs` explore/exploit pairs of the 6-multiplexer on `xcs` (built
/// for [`BITS`] inputs and two actions), inputs drawn from `seed`. Each
/// trial goes through `trial(explore, run)`, which must call `run` once
/// (the firmware times it there).
///
/// # Errors
///
/// What [`Xcs::decide`] and [`Xcs::reward`] refuse: an `xcs` of another
/// width, say.
pub fn run<S: Strength, const N: usize, R: EngineRng>(
    xcs: &mut Xcs<S, N, R>,
    pairs: u32,
    seed: u64,
    mut trial: impl FnMut(bool, &mut dyn FnMut()),
) -> Result<Run, XcsError> {
    let mut inputs = Xoshiro128::from_u64(seed);
    let reward = S::from_f32(REWARD);
    let mut window = [false; WINDOW];
    let mut actions = Crc32::new();
    let mut outcome = Ok(());
    let mut pairs_to_99 = None;
    for pair in 1..=pairs {
        for explore in [true, false] {
            let input = Message::new(inputs.next_word() & ((1 << BITS) - 1), BITS)
                .map_err(|_| XcsError::Width)?;
            let mut right = false;
            trial(explore, &mut || {
                let decided = xcs.decide(input, explore).and_then(|decision| {
                    right = decision.action == answer(input);
                    actions.update(&[decision.action]);
                    xcs.reward(if right { reward } else { S::ZERO }, true)
                });
                if outcome.is_ok() {
                    outcome = decided;
                }
            });
            outcome?;
            if !explore {
                window[pair as usize % WINDOW] = right;
            }
        }
        let held = window.iter().filter(|&&r| r).count();
        if pairs_to_99.is_none() && pair as usize >= WINDOW && held * 100 >= WINDOW * 99 {
            pairs_to_99 = Some(pair);
        }
    }
    Ok(Run {
        slots: N,
        pairs,
        seed,
        pairs_to_99,
        last_right: window.iter().filter(|&&r| r).count() as u32,
        actions: actions.finish(),
        population: xcs.fingerprint(),
        macro_classifiers: xcs.classifiers().len(),
    })
}
