//! A run's trajectory, per cycle a CRC-32 of its percept and trace, in
//! bounded memory, and where two trajectories part.

use lcs_nostd::robot::{Percept, Trace};

/// One cycle of a trajectory, as a CRC-32 of its percept and trace.
pub(crate) fn fingerprint(percept: &Percept, trace: &Trace) -> u32 {
    let mut buf = [0u8; 128];
    let bytes = postcard::to_slice(&(percept, trace), &mut buf)
        .expect("a percept and a trace take fewer than 128 bytes");
    lcs_nostd::protocol::crc32(bytes)
}

/// Cycles whose fingerprints a [`Trajectory`] keeps one by one.
pub const EXACT_STEPS: usize = 65_536;

/// Cycles after [`EXACT_STEPS`] that share one hash in a [`Trajectory`].
pub const BLOCK_STEPS: u64 = 4096;

/// A run's trajectory in bounded memory: the fingerprint of each of the
/// first [`EXACT_STEPS`] cycles, then one hash per block of [`BLOCK_STEPS`]
/// cycles (a million steps take 256 KiB and 1 KiB).
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    exact: Vec<u32>,
    pub(crate) blocks: Vec<u32>,
    block: lcs_nostd::protocol::Crc32,
    len: u64,
}

impl Trajectory {
    /// Adds the next cycle's fingerprint.
    pub fn push(&mut self, fingerprint: u32) {
        self.len += 1;
        if self.exact.len() < EXACT_STEPS {
            self.exact.push(fingerprint);
            return;
        }
        self.block.update(&fingerprint.to_le_bytes());
        if (self.len - EXACT_STEPS as u64).is_multiple_of(BLOCK_STEPS) {
            let done = std::mem::take(&mut self.block);
            self.blocks.push(done.finish());
        }
    }

    /// Cycles pushed.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether nothing was pushed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The first step (1-based) at which the two trajectories differ, or at
    /// which the shorter one ends; `None` if they are the same. Exact within
    /// the first [`EXACT_STEPS`] cycles; after them, the first step of the
    /// first block that differs.
    pub fn first_divergence(&self, other: &Trajectory) -> Option<u64> {
        if let Some(step) = first_divergence(&self.exact, &other.exact) {
            return Some(step);
        }
        let blocks = self
            .blocks
            .iter()
            .zip(&other.blocks)
            .position(|(a, b)| a != b);
        let start = |block: usize| EXACT_STEPS as u64 + block as u64 * BLOCK_STEPS + 1;
        match blocks {
            Some(block) => Some(start(block)),
            None if self.len != other.len => Some(self.len.min(other.len) + 1),
            None => None,
        }
    }
}

/// The first step (1-based) at which two sequences differ, or at which the
/// shorter one ends; `None` if they are the same.
pub fn first_divergence<T: PartialEq>(a: &[T], b: &[T]) -> Option<u64> {
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .or_else(|| (a.len() != b.len()).then(|| a.len().min(b.len())))
        .map(|i| i as u64 + 1)
}
