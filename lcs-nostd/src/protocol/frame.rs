//! Frames: a postcard message and its CRC-32, COBS-encoded, ended by `0x00`.
//!
//! The byte layer validates untrusted input once: a frame either decodes to a
//! typed [`Envelope`] or yields a [`FrameError`]; a bad frame never costs the
//! next one, since the decoder resynchronises at every delimiter.
//!
//! ```
//! use lcs_nostd::protocol::{encode, Decoder, Envelope, FrameError, MAX_FRAME};
//!
//! let mut buf = [0u8; MAX_FRAME];
//! let frame = encode(&Envelope { seq: 7, body: 42u32 }, &mut buf).unwrap();
//! assert_eq!(*frame.last().unwrap(), 0);
//! let mut decoder = Decoder::new();
//! let mut got = None;
//! decoder.feed::<u32>(frame, |result| got = Some(result));
//! assert_eq!(got, Some(Ok(Envelope { seq: 7, body: 42 })));
//! ```

use super::Crc32;
use postcard::accumulator::{CobsAccumulator, FeedResult};
use serde::{de::DeserializeOwned, Deserialize, Serialize};

/// The longest frame on the wire, delimiter included.
pub const MAX_FRAME: usize = 256;

/// A message with its sequence number.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Envelope<T> {
    /// Request number; a response repeats its request's.
    pub seq: u16,
    /// The message.
    pub body: T,
}

/// Why bytes did not make a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum FrameError {
    /// More than [`MAX_FRAME`] bytes before a delimiter.
    Oversized,
    /// Not COBS, or not a message of the expected type (including unknown tags).
    Malformed,
    /// A well-formed frame whose CRC-32 does not match its content.
    Checksum,
    /// The message does not fit in a frame (an encoding error).
    TooLong,
}

/// What travels inside the COBS encoding: the envelope (owned when decoding,
/// borrowed when encoding) and the CRC-32 of its postcard bytes.
#[derive(Serialize, Deserialize)]
struct Checked<E> {
    envelope: E,
    crc: u32,
}

/// CRC-32 (ISO-HDLC, as zlib) of `envelope`'s postcard bytes, which may
/// be at most [`MAX_FRAME`] long.
fn checksum<T: Serialize>(envelope: &Envelope<T>) -> Result<u32, FrameError> {
    let hasher = Hasher {
        digest: Crc32::new(),
        len: 0,
    };
    postcard::serialize_with_flavor(envelope, hasher).map_err(|_| FrameError::TooLong)
}

/// A postcard flavor that hashes the bytes instead of keeping them: no
/// frame-sized buffer on the stack.
struct Hasher {
    digest: Crc32,
    len: usize,
}

impl postcard::ser_flavors::Flavor for Hasher {
    type Output = u32;

    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.try_extend(&[byte])
    }

    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        self.len += bytes.len();
        if self.len > MAX_FRAME {
            return Err(postcard::Error::SerializeBufferFull);
        }
        self.digest.update(bytes);
        Ok(())
    }

    fn finalize(self) -> postcard::Result<u32> {
        Ok(self.digest.finish())
    }
}

/// Encodes `envelope` into `buf` and returns the frame, delimiter included.
///
/// # Errors
///
/// [`FrameError::TooLong`] when the frame would exceed [`MAX_FRAME`] bytes
/// or does not fit in `buf`.
pub fn encode<'b, T: Serialize>(
    envelope: &Envelope<T>,
    buf: &'b mut [u8],
) -> Result<&'b mut [u8], FrameError> {
    let checked = Checked {
        envelope,
        crc: checksum(envelope)?,
    };
    let frame = postcard::to_slice_cobs(&checked, buf).map_err(|_| FrameError::TooLong)?;
    if frame.len() > MAX_FRAME {
        return Err(FrameError::TooLong);
    }
    Ok(frame)
}

/// Collects bytes into frames and decodes them.
pub struct Decoder {
    accumulator: CobsAccumulator<MAX_FRAME>,
    /// Inside an oversized run: drop bytes up to the next delimiter.
    skipping: bool,
}

impl core::fmt::Debug for Decoder {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Decoder")
            .field("skipping", &self.skipping)
            .finish_non_exhaustive()
    }
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Self {
        Self {
            accumulator: CobsAccumulator::new(),
            skipping: false,
        }
    }

    /// Feeds `input`; calls `frame` once per complete frame, in order.
    pub fn feed<T: DeserializeOwned + Serialize>(
        &mut self,
        mut input: &[u8],
        mut frame: impl FnMut(Result<Envelope<T>, FrameError>),
    ) {
        while !input.is_empty() {
            if self.skipping {
                match input.iter().position(|&b| b == 0) {
                    Some(end) => {
                        self.skipping = false;
                        input = &input[end + 1..];
                    }
                    None => return,
                }
                continue;
            }
            input = match self.accumulator.feed::<Checked<Envelope<T>>>(input) {
                FeedResult::Consumed => return,
                FeedResult::OverFull(rest) => {
                    frame(Err(FrameError::Oversized));
                    // The accumulator restarts mid-frame; resync at the delimiter.
                    self.skipping = !ends_frame(input, rest);
                    rest
                }
                FeedResult::DeserError(rest) => {
                    frame(Err(FrameError::Malformed));
                    rest
                }
                FeedResult::Success { data, remaining } => {
                    let verdict = match checksum(&data.envelope) {
                        Ok(crc) if crc == data.crc => Ok(data.envelope),
                        _ => Err(FrameError::Checksum),
                    };
                    frame(verdict);
                    remaining
                }
            };
        }
    }
}

/// Whether the bytes consumed before `rest` ended with a delimiter.
fn ends_frame(input: &[u8], rest: &[u8]) -> bool {
    let consumed = input.len() - rest.len();
    consumed > 0 && input[consumed - 1] == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn frame_of(seq: u16, body: u32) -> std::vec::Vec<u8> {
        let mut buf = [0u8; MAX_FRAME];
        encode(&Envelope { seq, body }, &mut buf).unwrap().to_vec()
    }

    fn decode_all(bytes: &[u8]) -> std::vec::Vec<Result<Envelope<u32>, FrameError>> {
        let mut decoder = Decoder::new();
        let mut out = std::vec::Vec::new();
        decoder.feed::<u32>(bytes, |r| out.push(r));
        out
    }

    #[test]
    fn frames_round_trip_in_any_split() {
        let bytes: std::vec::Vec<u8> =
            [frame_of(1, 10), frame_of(2, 0), frame_of(3, u32::MAX)].concat();
        for split in 0..bytes.len() {
            let mut decoder = Decoder::new();
            let mut out = std::vec::Vec::new();
            decoder.feed::<u32>(&bytes[..split], |r| out.push(r));
            decoder.feed::<u32>(&bytes[split..], |r| out.push(r));
            let seqs: std::vec::Vec<u16> = out.into_iter().map(|r| r.unwrap().seq).collect();
            assert_eq!(seqs, [1, 2, 3], "split at {split}");
        }
    }

    #[test]
    fn every_flipped_bit_is_caught_and_the_next_frame_survives() {
        let good = frame_of(5, 123_456);
        for bit in 0..(good.len() - 1) * 8 {
            let mut bad = good.clone();
            bad[bit / 8] ^= 1 << (bit % 8);
            let mut stream = bad.clone();
            stream.extend(frame_of(6, 1));
            let out = decode_all(&stream);
            let last = out.last().unwrap().clone();
            assert_eq!(last, Ok(Envelope { seq: 6, body: 1 }), "bit {bit}: {out:?}");
            assert!(
                out[..out.len() - 1].iter().all(|r| r.is_err()),
                "bit {bit}: {out:?}"
            );
        }
    }

    #[test]
    fn oversized_runs_are_reported_and_skipped() {
        let mut stream = std::vec![0x55u8; MAX_FRAME * 3];
        stream.push(0);
        stream.extend(frame_of(9, 9));
        let out = decode_all(&stream);
        assert!(out.contains(&Err(FrameError::Oversized)));
        assert_eq!(out.last().unwrap(), &Ok(Envelope { seq: 9, body: 9 }));
    }

    #[test]
    fn a_message_too_long_is_refused_at_encoding() {
        let mut buf = [0u8; 2 * MAX_FRAME];
        let long: &[u8] = &[7u8; MAX_FRAME];
        assert_eq!(
            encode(&Envelope { seq: 0, body: long }, &mut buf).err(),
            Some(FrameError::TooLong)
        );
    }

    proptest! {
        /// Fuzz: any bytes, then a good frame: no panic, and the good frame comes through.
        #[test]
        fn garbage_never_panics_and_resyncs(garbage in proptest::collection::vec(any::<u8>(), 0..600)) {
            let mut stream = garbage;
            stream.push(0);
            stream.extend(frame_of(77, 5));
            let out = decode_all(&stream);
            prop_assert_eq!(out.last().unwrap(), &Ok(Envelope { seq: 77, body: 5 }));
        }

        /// The checksum, hashed as postcard writes, is the CRC-32 of the
        /// envelope's bytes, and refused past a frame.
        #[test]
        fn the_checksum_is_the_crc_of_the_postcard_bytes(
            seq in any::<u16>(),
            body in proptest::collection::vec(any::<u8>(), 0..300),
        ) {
            let envelope = Envelope { seq, body };
            let bytes = postcard::to_allocvec(&envelope).unwrap();
            let expected = if bytes.len() <= MAX_FRAME {
                Ok(crate::protocol::crc32(&bytes))
            } else {
                Err(FrameError::TooLong)
            };
            prop_assert_eq!(checksum(&envelope), expected);
        }
    }
}
