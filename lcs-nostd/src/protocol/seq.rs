//! Sequence numbers: every request carries one, and both ends count with
//! [`next_seq`].
//!
//! A device answers bytes that were not a frame with [`UNKNOWN_SEQ`], since
//! it cannot know whose they were. No request ever carries that number, so
//! such a reply can never be taken for the answer to a request: the count
//! wraps from 65534 to 0.
//!
//! ```
//! use lcs_nostd::protocol::{next_seq, UNKNOWN_SEQ};
//!
//! assert_eq!(next_seq(7), 8);
//! assert_eq!(next_seq(UNKNOWN_SEQ - 1), 0);
//! ```

/// The sequence number of a response to bytes that were not a frame; never
/// a request's.
pub const UNKNOWN_SEQ: u16 = u16::MAX;

/// The request number after `seq`: one more, wrapping from 65534 to 0 so
/// that it is never [`UNKNOWN_SEQ`].
pub const fn next_seq(seq: u16) -> u16 {
    if seq >= UNKNOWN_SEQ - 1 {
        0
    } else {
        seq + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_count_skips_unknown_seq_and_visits_every_other_number() {
        let mut seen = std::vec![false; 1 << 16];
        let mut seq = 0u16;
        for _ in 0..UNKNOWN_SEQ {
            assert!(!seen[seq as usize], "{seq} twice");
            seen[seq as usize] = true;
            seq = next_seq(seq);
        }
        assert_eq!(seq, 0, "the count is a cycle of 65535 numbers");
        assert!(!seen[UNKNOWN_SEQ as usize]);
        assert_eq!(next_seq(UNKNOWN_SEQ), 0);
    }
}
