//! Wilson's BOOLE task: the k-multiplexer, single-step.
//!
//! An input of `k + 2^k` bits is `k` address bits followed by `2^k` data
//! bits; the correct answer is the data bit the address selects. Sizes 3, 6,
//! 11 and 20 fit the engine's 32-bit messages.
//!
//! ```
//! use host_sim::env::mux::Multiplexer;
//! use lcs_nostd::Message;
//!
//! let mux = Multiplexer::new(6).unwrap();
//! // Address 10 (= 2) selects data bit 2 of 0010: the answer is 1.
//! assert!(mux.answer(Message::from_str_bits("100010").unwrap()));
//! ```

use crate::env::{Environment, Feedback};
use lcs_nostd::{Message, Xoshiro128};

/// A k-multiplexer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Multiplexer {
    address_bits: u8,
    bits: u8,
}

/// A multiplexer size that is not `k + 2^k` for k in 1..=4.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{0} is not a multiplexer size: use 3, 6, 11 or 20 bits")]
pub struct SizeError(pub u8);

impl Multiplexer {
    /// The multiplexer on `bits` inputs.
    pub fn new(bits: u8) -> Result<Self, SizeError> {
        (1..=4u8)
            .find(|&k| k + (1 << k) == bits)
            .map(|address_bits| Self { address_bits, bits })
            .ok_or(SizeError(bits))
    }

    /// Input width.
    pub fn bits(&self) -> u8 {
        self.bits
    }

    /// A uniformly random input.
    pub fn random_input(&self, rng: &mut Xoshiro128) -> Message {
        Message::new(rng.next_word(), self.bits).expect("a multiplexer is at most 20 bits wide")
    }

    /// Whether a condition (`care` clear: `#`) is one of the optimal
    /// population's, Kovacs's `[O]`: it specifies the address bits and the
    /// data bit they address, and nothing else. With either action, `[O]`
    /// holds `2^(k + 2)` rules (16 for the 6-multiplexer).
    pub fn is_optimal(&self, care: u32, value: u32) -> bool {
        let k = self.address_bits;
        let address = (0..k).fold(0u32, |a, position| (a << 1) | (value >> position & 1));
        care == ((1u32 << k) - 1) | 1 << (u32::from(k) + address)
    }

    /// The correct output for `input`.
    pub fn answer(&self, input: Message) -> bool {
        let address =
            (0..self.address_bits).fold(0u8, |a, position| (a << 1) | input.bit(position) as u8);
        input.bit(self.address_bits + address)
    }
}

/// The multiplexer as an [`Environment`]: one input per trial, rewarded
/// when the answer is right.
#[derive(Clone, Debug)]
pub struct MuxTask {
    mux: Multiplexer,
    input: Message,
    right: bool,
}

impl MuxTask {
    /// Trials of `mux`.
    pub fn new(mux: Multiplexer) -> Self {
        Self {
            mux,
            input: Message::new(0, mux.bits()).expect("a multiplexer width is a message width"),
            right: false,
        }
    }
}

impl Environment for MuxTask {
    fn condition_bits(&self) -> u8 {
        self.mux.bits()
    }

    fn action_bits(&self) -> u8 {
        1
    }

    fn max_steps(&self) -> u32 {
        1
    }

    fn reset(&mut self, rng: &mut Xoshiro128) {
        self.input = self.mux.random_input(rng);
    }

    fn sense(&self) -> Message {
        self.input
    }

    fn execute(&mut self, action: Message) -> Feedback {
        self.right = action.bit(0) == self.mux.answer(self.input);
        Feedback {
            reward: Some(self.right),
            done: true,
        }
    }

    fn score(&self, _steps: u32) -> u32 {
        self.right.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_multiplexer_sizes() {
        for bits in [3, 6, 11, 20] {
            assert_eq!(Multiplexer::new(bits).unwrap().bits(), bits);
        }
        assert_eq!(Multiplexer::new(7), Err(SizeError(7)));
    }

    #[test]
    fn the_optimal_population_is_kovacs_o() {
        let mux = Multiplexer::new(6).unwrap();
        // Every condition over 6 bits: 3^6 of them; [O] has 8 (16 rules
        // with the two actions), each right on exactly the inputs it matches.
        let mut optimal = Vec::new();
        for care in 0..64u32 {
            for value in 0..64u32 {
                if value & !care == 0 && mux.is_optimal(care, value) {
                    optimal.push((care, value));
                }
            }
        }
        assert_eq!(optimal.len(), 8);
        for (care, value) in optimal {
            let answers: Vec<bool> = (0..64u32)
                .filter(|bits| bits & care == value)
                .map(|bits| mux.answer(Message::new(bits, 6).unwrap()))
                .collect();
            assert_eq!(answers.len(), 8);
            assert!(
                answers.iter().all(|&a| a == answers[0]),
                "{care:06b} {value:06b}"
            );
        }
        // One specific bit too many or too few is not optimal.
        assert!(!mux.is_optimal(0b11_1111, 0));
        assert!(!mux.is_optimal(0b00_0011, 0));
    }

    #[test]
    fn eleven_multiplexer_by_hand() {
        let mux = Multiplexer::new(11).unwrap();
        // Address 011 = 3 selects data bit 3.
        assert!(mux.answer(Message::from_str_bits("01100010000").unwrap()));
        assert!(!mux.answer(Message::from_str_bits("01111101111").unwrap()));
        // Address 111 = 7 selects the last bit.
        assert!(mux.answer(Message::from_str_bits("11100000001").unwrap()));
    }

    #[test]
    fn half_the_inputs_answer_one() {
        let mux = Multiplexer::new(6).unwrap();
        let ones = (0..64u32)
            .filter(|&b| mux.answer(Message::new(b, 6).unwrap()))
            .count();
        assert_eq!(ones, 32);
    }
}
