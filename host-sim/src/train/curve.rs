//! Learning curves: the one moving window every figure over "the last N"
//! is taken with, and the points of the robot's curve.

use std::collections::VecDeque;

/// A moving window over the last values pushed: 0 or 1 for a right or wrong
/// answer, a step count for a maze trial. Sums are exact integers, so the
/// mean does not drift however long the run.
///
/// ```
/// use host_sim::train::curve::Window;
///
/// let mut window = Window::new(3);
/// for value in [1, 0, 1, 1] {
///     window.push(value);
/// }
/// assert!(window.is_full());
/// assert_eq!(window.mean(), 2.0 / 3.0);
/// ```
#[derive(Clone, Debug)]
pub struct Window {
    values: VecDeque<u32>,
    capacity: usize,
    sum: u64,
}

impl Window {
    /// An empty window of `capacity` (at least 1) values.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            values: VecDeque::with_capacity(capacity),
            capacity,
            sum: 0,
        }
    }

    /// Adds `value`, dropping the oldest when full.
    pub fn push(&mut self, value: u32) {
        if self.values.len() == self.capacity {
            self.sum -= u64::from(self.values.pop_front().unwrap_or(0));
        }
        self.values.push_back(value);
        self.sum += u64::from(value);
    }

    /// Whether it holds `capacity` values.
    pub fn is_full(&self) -> bool {
        self.values.len() == self.capacity
    }

    /// The mean of the values held (0 when empty).
    pub fn mean(&self) -> f64 {
        if self.values.is_empty() {
            0.0
        } else {
            self.sum as f64 / self.values.len() as f64
        }
    }
}

/// One point of the robot's learning curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Global step, increasing across phases.
    pub step: u64,
    /// Correct-move ratio since the start, in 0..=1.
    pub cumulative: f64,
    /// Correct-move ratio over the recent moving window, in 0..=1.
    pub window: f64,
}

/// Whether a figure improves upwards (accuracy) or downwards (steps to food).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Better {
    /// Higher is better.
    Higher,
    /// Lower is better.
    Lower,
}

/// When a moving window first meets each of some thresholds: the point
/// (a step, a trial) of the first full window whose mean meets it.
///
/// ```
/// use host_sim::train::curve::{Better, Crossings};
///
/// // Ten wrong answers, then right ones: a window of 10 first holds 90%
/// // right at the 19th answer, 100% at the 20th.
/// let mut crossings = Crossings::new(10, &[0.9, 1.0], Better::Higher);
/// for at in 1..=40 {
///     crossings.push(at, u32::from(at > 10));
/// }
/// assert_eq!(crossings.reached(), [Some(19), Some(20)]);
/// ```
#[derive(Clone, Debug)]
pub struct Crossings {
    window: Window,
    thresholds: Vec<f64>,
    better: Better,
    reached: Vec<Option<u64>>,
}

impl Crossings {
    /// None met yet, over windows of `window` values.
    pub fn new(window: usize, thresholds: &[f64], better: Better) -> Self {
        Self {
            window: Window::new(window),
            thresholds: thresholds.to_vec(),
            better,
            reached: vec![None; thresholds.len()],
        }
    }

    /// The value at point `at`.
    pub fn push(&mut self, at: u64, value: u32) {
        self.window.push(value);
        if !self.window.is_full() {
            return;
        }
        let mean = self.window.mean();
        for (reached, &threshold) in self.reached.iter_mut().zip(&self.thresholds) {
            let met = match self.better {
                Better::Higher => mean >= threshold,
                Better::Lower => mean <= threshold,
            };
            if met && reached.is_none() {
                *reached = Some(at);
            }
        }
    }

    /// Per threshold, the point where it was first met.
    pub fn reached(&self) -> &[Option<u64>] {
        &self.reached
    }

    /// The window's mean now.
    pub fn mean(&self) -> f64 {
        self.window.mean()
    }
}
