//! What a learner senses and does: the benchmark environments and the
//! robot's world with its teacher and the fixed policies that drive it.
//!
//! A benchmark is an [`Environment`] (after XCSF's `env.h`: reset, sense,
//! execute, done); [`crate::train::trials::run`] runs any of them, so a new
//! benchmark's learning is one new file; its command takes three more
//! (docs/architecture.md, "Extending").

pub mod grid;
pub mod mux;
pub mod policy;
pub mod teacher;
pub mod woods;
pub mod world;

use lcs_nostd::{Message, Xoshiro128};

/// What the environment answers to an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Feedback {
    /// The reward to give: `Some(true)` the full reward, `Some(false)` none
    /// (a zero reward still settles the step), `None` no reward this step.
    pub reward: Option<bool>,
    /// Whether the trial is over.
    pub done: bool,
}

/// A task a single classifier system learns, one trial at a time.
pub trait Environment {
    /// Bits of the learner's condition.
    fn condition_bits(&self) -> u8;
    /// Bits of the learner's action.
    fn action_bits(&self) -> u8;
    /// Steps a trial may take at most.
    fn max_steps(&self) -> u32;
    /// Starts a trial, drawing from `rng`.
    fn reset(&mut self, rng: &mut Xoshiro128);
    /// The message the learner senses now.
    fn sense(&self) -> Message;
    /// Carries out `action`.
    fn execute(&mut self, action: Message) -> Feedback;
    /// The figure of a finished exploit trial that took `steps` steps (a
    /// right answer counts 1, say, or the steps to food).
    fn score(&self, steps: u32) -> u32;
}
