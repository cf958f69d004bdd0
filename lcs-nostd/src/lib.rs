//! A learning classifier system for microcontrollers.
//!
//! `lcs-nostd` is the classifier system of Holland and Goldberg as the paper
//! *Learning Process Enhancement for Robot Behaviors* (Baneamoon, Abdul Salam
//! and Talib, 2007) describes it: ternary conditions, an auction with
//! specificity bids (eq. 1), payments and taxes (eqs. 2 to 5), the bucket
//! brigade, and a Michigan genetic algorithm with covering. It needs no heap:
//! every capacity is a const generic and every collection a fixed array, so
//! the same code runs on a host and on a Cortex-M0.
//!
//! Strengths are generic over [`Strength`]: [`I16F16`] (the default for a
//! target), [`I20F12`] (more range, less precision), `f32` and `f64`. The same
//! seed and strength type give the same trajectory on every platform.
//!
//! ```
//! use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength, I16F16};
//!
//! // Learn to copy the first of three input bits.
//! let mut lcs: ClassifierSystem<I16F16, 64> =
//!     ClassifierSystem::new(Shape::new(3, 1).unwrap(), Params::default(), 1).unwrap();
//! for trial in 0..3000u32 {
//!     let input = Message::new(trial.wrapping_mul(2654435761) >> 29, 3).unwrap();
//!     let decision = lcs.step(&[input], Mode::Explore).unwrap();
//!     let correct = decision.action.bit(0) == input.bit(0);
//!     lcs.reward(I16F16::from_f32(if correct { 100.0 } else { 0.0 }));
//!     lcs.end_episode();
//! }
//! let correct = (0..8u32)
//!     .filter(|&bits| {
//!         let input = Message::new(bits, 3).unwrap();
//!         lcs.step(&[input], Mode::Exploit).unwrap().action.bit(0) == input.bit(0)
//!     })
//!     .count();
//! assert_eq!(correct, 8);
//! ```
//!
//! # Features
//! - `defmt`: derive `defmt::Format` for the public types.
#![cfg_attr(not(test), no_std)]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

mod auction;
pub mod classifier;
pub mod condition;
mod credit;
mod discovery;
pub mod error;
pub mod message;
pub mod params;
pub mod protocol;
pub mod rng;
pub mod robot;
pub mod strength;
pub mod system;

pub use classifier::{Classifier, RuleBase, Shape, MAX_CONDITIONS};
pub use condition::{Condition, Ternary};
pub use error::{Error, Param, ParamError};
pub use fixed::types::{I16F16, I20F12};
pub use message::{Message, MessageList, MAX_BITS};
pub use params::{Credit, Params, Selection};
pub use rng::Xoshiro128;
pub use strength::{Arith, Strength};
pub use system::{ClassifierSystem, Decision, Mode, Stats, MAX_LIST};
