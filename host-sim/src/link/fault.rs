//! A transport that loses, damages, repeats and delays frames, to test that
//! the link's retries give the same results as a clean wire.
//!
//! [`FaultInjector`] wraps any [`Transport`] and, frame by frame (a frame
//! ends at its `0x00`), in each direction on its own, drops a frame,
//! corrupts one of its bytes, sends it twice or holds it back until the
//! next frame in that direction has passed (a delay that also reorders).
//! The faults come from a seeded generator, one stream per direction, so a
//! run's faults depend only on the seed and the frames, not on timing.
//! smoltcp's `FaultInjector` is the model.
//!
//! ```
//! use host_sim::link::fault::{FaultInjector, FaultRates};
//! use host_sim::link::{InProcess, Link};
//! use lcs_nostd::protocol::{Device, Request, Response};
//! use lcs_nostd::{Params, I16F16};
//!
//! let device: Device<I16F16, 16> = Device::new(Params::default(), 1, "doc").unwrap();
//! let lossy = FaultInjector::new(InProcess::new(device), FaultRates::all(0.05), FaultRates::all(0.05), 7);
//! let mut link = Link::new(lossy);
//! link.hello().unwrap();
//! for _ in 0..100 {
//!     assert_eq!(link.request(Request::EndEpisode).unwrap(), Response::Done);
//! }
//! assert!(link.transport().to_device().faults() > 0);
//! ```

use super::Transport;
use lcs_nostd::Xoshiro128;
use std::time::Duration;

/// How often each fault strikes a frame in one direction: probabilities
/// from 0 to 1, summing to at most 1 (a frame gets at most one fault).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaultRates {
    /// The frame is lost.
    pub drop: f64,
    /// One byte of the frame is replaced by another non-zero byte: it stays
    /// one frame, with a bad CRC-32.
    pub corrupt: f64,
    /// The frame arrives twice.
    pub duplicate: f64,
    /// The frame arrives after the next frame in its direction.
    pub delay: f64,
}

impl FaultRates {
    /// Every fault at `rate`.
    pub fn all(rate: f64) -> Self {
        Self {
            drop: rate,
            corrupt: rate,
            duplicate: rate,
            delay: rate,
        }
    }
}

/// What one direction of a [`FaultInjector`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Frames that went in.
    pub frames: u64,
    /// Frames lost.
    pub dropped: u64,
    /// Frames corrupted.
    pub corrupted: u64,
    /// Frames sent twice.
    pub duplicated: u64,
    /// Frames held back.
    pub delayed: u64,
}

impl FaultCounts {
    /// Frames that met a fault.
    pub fn faults(&self) -> u64 {
        self.dropped + self.corrupted + self.duplicated + self.delayed
    }
}

/// One direction of the wire: its faults, the frame arriving, the frames
/// held back.
struct Direction {
    rates: FaultRates,
    rng: Xoshiro128,
    /// The bytes of a frame whose delimiter has not come yet.
    partial: Vec<u8>,
    /// Delayed frames, passed on after the next frame.
    held: Vec<Vec<u8>>,
    counts: FaultCounts,
}

impl Direction {
    fn new(rates: FaultRates, seed: u64) -> Self {
        Self {
            rates,
            rng: Xoshiro128::from_u64(seed),
            partial: Vec::new(),
            held: Vec::new(),
            counts: FaultCounts::default(),
        }
    }

    /// The bytes to pass on for `bytes` that went in.
    fn pass(&mut self, bytes: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        for &byte in bytes {
            self.partial.push(byte);
            if byte == 0 {
                let frame = std::mem::take(&mut self.partial);
                self.frame(frame, &mut out);
            }
        }
        out
    }

    /// One whole frame, delimiter included, through the faults into `out`.
    fn frame(&mut self, mut frame: Vec<u8>, out: &mut Vec<u8>) {
        self.counts.frames += 1;
        // Those held back come after this frame, whatever its fate.
        let earlier = std::mem::take(&mut self.held);
        let draw = f64::from(self.rng.next_word()) / 4_294_967_296.0;
        let FaultRates {
            drop,
            corrupt,
            duplicate,
            delay,
        } = self.rates;
        if draw < drop {
            self.counts.dropped += 1;
        } else if draw < drop + corrupt {
            // A frame of its delimiter alone has no byte to damage: it passes.
            if frame.len() > 1 {
                self.counts.corrupted += 1;
                let at = self.rng.below(frame.len() as u32 - 1) as usize;
                // Another byte of 1..=255: a COBS byte is never 0.
                let shift = 1 + self.rng.below(254) as u8;
                let old = u16::from(frame[at]) - 1;
                frame[at] = 1 + ((old + u16::from(shift)) % 255) as u8;
            }
            out.extend_from_slice(&frame);
        } else if draw < drop + corrupt + duplicate {
            self.counts.duplicated += 1;
            out.extend_from_slice(&frame);
            out.extend_from_slice(&frame);
        } else if draw < drop + corrupt + duplicate + delay {
            self.counts.delayed += 1;
            self.held.push(frame);
        } else {
            out.extend_from_slice(&frame);
        }
        for frame in earlier {
            out.extend_from_slice(&frame);
        }
    }
}

/// A [`Transport`] around `inner` that injects faults into the frames in
/// each direction (see the module's documentation).
pub struct FaultInjector<T: Transport> {
    inner: T,
    to_device: Direction,
    to_host: Direction,
    /// Bytes from the device that passed the faults, not yet received.
    arrived: std::collections::VecDeque<u8>,
}

impl<T: Transport> FaultInjector<T> {
    /// `inner` with faults at `to_device` on the frames the host sends and
    /// at `to_host` on those the device sends, drawn from `seed`.
    pub fn new(inner: T, to_device: FaultRates, to_host: FaultRates, seed: u64) -> Self {
        Self {
            inner,
            to_device: Direction::new(to_device, seed),
            to_host: Direction::new(to_host, seed ^ 0x9E37_79B9_7F4A_7C15),
            arrived: Default::default(),
        }
    }

    /// What happened to the frames the host sent.
    pub fn to_device(&self) -> FaultCounts {
        self.to_device.counts
    }

    /// What happened to the frames the device sent.
    pub fn to_host(&self) -> FaultCounts {
        self.to_host.counts
    }
}

impl<T: Transport> Transport for FaultInjector<T> {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        let out = self.to_device.pass(bytes);
        if out.is_empty() {
            return Ok(());
        }
        self.inner.send(&out)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        if self.arrived.is_empty() {
            let mut incoming = [0u8; 512];
            let n = self.inner.receive(&mut incoming, timeout)?;
            let out = self.to_host.pass(&incoming[..n]);
            self.arrived.extend(out);
        }
        let n = buf.len().min(self.arrived.len());
        for (slot, byte) in buf.iter_mut().zip(self.arrived.drain(..n)) {
            *slot = byte;
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames `rates` make of `frames` frames of `len` bytes (the
    /// delimiter included), all through one direction.
    fn through(rates: FaultRates, frames: usize, len: usize) -> (Vec<u8>, FaultCounts) {
        let mut direction = Direction::new(rates, 3);
        let mut out = Vec::new();
        for i in 0..frames {
            let mut frame = vec![1 + (i % 250) as u8; len - 1];
            frame.push(0);
            out.extend(direction.pass(&frame));
        }
        (out, direction.counts)
    }

    #[test]
    fn no_faults_pass_every_byte_as_it_came() {
        let (out, counts) = through(FaultRates::default(), 100, 9);
        assert_eq!(out.len(), 900);
        assert_eq!(counts.frames, 100);
        assert_eq!(counts.faults(), 0);
    }

    #[test]
    fn each_fault_does_what_it_says_at_about_its_rate() {
        let frames = 20_000;
        let (out, counts) = through(FaultRates::all(0.05), frames, 9);
        for count in [
            counts.dropped,
            counts.corrupted,
            counts.duplicated,
            counts.delayed,
        ] {
            assert!((800..1200).contains(&count), "{counts:?}");
        }
        let frames_out = out.iter().filter(|&&b| b == 0).count() as u64;
        // The last frame may still be held.
        let held = (frames as u64 + counts.duplicated) - (frames_out + counts.dropped);
        assert!(held <= 1, "{counts:?}: {frames_out} frames out");
        // A corrupted frame is one byte off, never a zero byte.
        let damaged = out
            .chunks(9)
            .filter(|f| f[..8].iter().any(|&b| b != f[0]))
            .count() as u64;
        assert_eq!(damaged, counts.corrupted);
    }

    #[test]
    fn the_same_seed_makes_the_same_faults() {
        assert_eq!(
            through(FaultRates::all(0.1), 500, 7),
            through(FaultRates::all(0.1), 500, 7)
        );
    }
}
