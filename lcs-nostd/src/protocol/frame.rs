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

use super::{crc32, Crc32};
use postcard::ser_flavors::{Cobs, Flavor, Slice};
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
    /// Not COBS, or not a message of the expected type (including unknown
    /// tags and bytes after the checksum).
    Malformed,
    /// A well-formed frame whose CRC-32 does not match its content.
    Checksum,
    /// The message does not fit in a frame (an encoding error).
    TooLong,
}

/// A postcard flavor that hashes the envelope's bytes on their way to the
/// COBS encoder, so that a message is serialised once: the frame's content
/// is the envelope's postcard bytes and then its CRC-32 as a postcard `u32`.
struct Hashing<'b> {
    digest: Crc32,
    hashed: usize,
    frame: Cobs<Slice<'b>>,
}

impl<'b> Flavor for Hashing<'b> {
    type Output = &'b mut [u8];

    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.try_extend(&[byte])
    }

    fn try_extend(&mut self, bytes: &[u8]) -> postcard::Result<()> {
        self.hashed += bytes.len();
        if self.hashed > MAX_FRAME {
            return Err(postcard::Error::SerializeBufferFull);
        }
        self.digest.update(bytes);
        self.frame.try_extend(bytes)
    }

    fn finalize(self) -> postcard::Result<&'b mut [u8]> {
        self.frame.finalize()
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
    let too_long = |_| FrameError::TooLong;
    let frame = Cobs::try_new(Slice::new(buf)).map_err(too_long)?;
    let mut serializer = postcard::Serializer {
        output: Hashing {
            digest: Crc32::new(),
            hashed: 0,
            frame,
        },
    };
    envelope.serialize(&mut serializer).map_err(too_long)?;
    let crc = serializer.output.digest.clone().finish();
    crc.serialize(&mut serializer).map_err(too_long)?;
    let frame = serializer.output.finalize().map_err(too_long)?;
    if frame.len() > MAX_FRAME {
        return Err(FrameError::TooLong);
    }
    Ok(frame)
}

/// Opens a COBS-decoded frame: the envelope, then the CRC-32 of its bytes,
/// then nothing; the envelope and that CRC-32.
fn open<T: DeserializeOwned>(content: &[u8]) -> Result<(Envelope<T>, u32), FrameError> {
    let malformed = |_| FrameError::Malformed;
    let (envelope, rest) = postcard::take_from_bytes::<Envelope<T>>(content).map_err(malformed)?;
    let (crc, trailing) = postcard::take_from_bytes::<u32>(rest).map_err(malformed)?;
    if !trailing.is_empty() {
        return Err(FrameError::Malformed);
    }
    if crc32(&content[..content.len() - rest.len()]) != crc {
        return Err(FrameError::Checksum);
    }
    Ok((envelope, crc))
}

/// Collects bytes into frames and decodes them.
pub struct Decoder {
    /// The frame so far, delimiter included once it came.
    frame: [u8; MAX_FRAME],
    len: usize,
    /// Inside an oversized run: drop bytes up to the next delimiter.
    skipping: bool,
}

impl core::fmt::Debug for Decoder {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Decoder")
            .field("len", &self.len)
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
            frame: [0; MAX_FRAME],
            len: 0,
            skipping: false,
        }
    }

    /// Feeds `input`; calls `frame` once per complete frame, in order.
    pub fn feed<T: DeserializeOwned>(
        &mut self,
        input: &[u8],
        mut frame: impl FnMut(Result<Envelope<T>, FrameError>),
    ) {
        self.feed_with_crc(input, |result| frame(result.map(|(envelope, _)| envelope)));
    }

    /// [`Decoder::feed`] with each frame's CRC-32, that of its envelope's
    /// bytes (sequence number and body): two frames of the same number
    /// carry the same message exactly when it is the same, but for a
    /// collision of 1 in 2^32, and the frame brings it for free.
    pub fn feed_with_crc<T: DeserializeOwned>(
        &mut self,
        mut input: &[u8],
        mut frame: impl FnMut(Result<(Envelope<T>, u32), FrameError>),
    ) {
        while !input.is_empty() {
            let delimiter = input.iter().position(|&b| b == 0);
            if self.skipping {
                match delimiter {
                    Some(end) => {
                        self.skipping = false;
                        input = &input[end + 1..];
                        continue;
                    }
                    None => return,
                }
            }
            let (part, rest) = match delimiter {
                Some(end) => input.split_at(end + 1),
                None => (input, &[][..]),
            };
            if self.len + part.len() > MAX_FRAME {
                frame(Err(FrameError::Oversized));
                self.len = 0;
                self.skipping = delimiter.is_none();
                input = rest;
                continue;
            }
            self.frame[self.len..self.len + part.len()].copy_from_slice(part);
            self.len += part.len();
            if delimiter.is_some() {
                let received = &mut self.frame[..self.len];
                self.len = 0;
                frame(match cobs::decode_in_place(received) {
                    Ok(content) => open(&received[..content]),
                    Err(_) => Err(FrameError::Malformed),
                });
            }
            input = rest;
        }
    }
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
    fn a_frame_comes_with_the_crc_it_carries() {
        let bytes = frame_of(4, 99);
        let mut got = std::vec::Vec::new();
        Decoder::new().feed_with_crc::<u32>(&bytes, |r| got.push(r));
        let envelope = Envelope {
            seq: 4,
            body: 99u32,
        };
        let crc = crate::protocol::crc32(&postcard::to_allocvec(&envelope).unwrap());
        assert_eq!(got, [Ok((envelope, crc))]);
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

        /// The wire format: a frame's COBS content is the envelope's
        /// postcard bytes and then their CRC-32 as a postcard `u32`; an
        /// envelope past a frame is refused.
        #[test]
        fn a_frame_is_the_postcard_bytes_and_their_crc(
            seq in any::<u16>(),
            body in proptest::collection::vec(any::<u8>(), 0..300),
        ) {
            let envelope = Envelope { seq, body };
            let mut expected = postcard::to_allocvec(&envelope).unwrap();
            let crc = crate::protocol::crc32(&expected);
            expected.extend(postcard::to_allocvec(&crc).unwrap());
            // COBS adds a code byte a run of 254 (and one after a full run),
            // the delimiter one more: 253 bytes of content always fit.
            let fits = expected.len() + 3 <= MAX_FRAME;
            let mut buf = [0u8; 2 * MAX_FRAME];
            match encode(&envelope, &mut buf) {
                Ok(frame) => {
                    prop_assert!(frame.len() <= MAX_FRAME);
                    let content = cobs::decode_in_place(frame).unwrap();
                    prop_assert_eq!(&frame[..content], &expected[..]);
                }
                Err(error) => {
                    prop_assert_eq!(error, FrameError::TooLong);
                    prop_assert!(!fits, "{} bytes", expected.len());
                }
            }
        }
    }
}
