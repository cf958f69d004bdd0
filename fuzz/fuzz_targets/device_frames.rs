//! Arbitrary bytes into the device's frame input, after a `Hello`.
//!
//! The input is a series of segments, each `op`, `len`, then `len` bytes
//! (cut short at the end of the input). With `op`'s low bit clear the bytes
//! go to the device as they are; with it set they become the body of a
//! frame with a correct CRC (which a mutator would hardly ever hit by
//! chance), numbered as the session expects next when `op & 2` is set and
//! by the body's first two bytes otherwise. So the fuzzer reaches the
//! request handlers (steps, settles, snapshots, uploads) and not only the
//! frame layer.
//!
//! Checked: nothing panics, every frame the device decodes gets exactly one
//! reply, and every reply is a well-formed response frame.

#![no_main]

use integration_tests::Raw;
use lcs_nostd::protocol::{
    encode, next_seq, Decoder, Device, Envelope, ProtocolError, Request, Response, MAX_FRAME,
    PROTOCOL_VERSION, UNKNOWN_SEQ,
};
use lcs_nostd::I16F16;
use libfuzzer_sys::fuzz_target;

/// The device and what the harness knows of it.
struct Harness {
    device: Device<I16F16>,
    /// Decodes the same bytes as the device, to count its frames.
    mirror: Decoder,
    /// The sequence number the session expects next.
    next: u16,
}

impl Harness {
    fn send(&mut self, bytes: &[u8]) {
        let mut frames = 0usize;
        self.mirror.feed::<Request>(bytes, |_| frames += 1);
        let mut replies = Decoder::new();
        let mut answered = 0usize;
        let next = &mut self.next;
        self.device.receive(bytes, |reply| {
            replies.feed::<Response>(reply, |reply| {
                let reply = reply.expect("a well-formed reply");
                answered += 1;
                // Every reply takes its number but those the session refused.
                let untaken = matches!(
                    reply.body,
                    Response::Error(
                        ProtocolError::Frame(_)
                            | ProtocolError::Version { .. }
                            | ProtocolError::NoSession
                            | ProtocolError::Sequence { .. }
                    )
                );
                if reply.seq != UNKNOWN_SEQ && !untaken {
                    *next = next_seq(reply.seq);
                }
            })
        });
        assert_eq!(answered, frames, "one reply per frame");
    }
}

fuzz_target!(|data: &[u8]| {
    let params = host_sim::train::robot::robot_params();
    let mut harness = Harness {
        device: Device::new(params, 1, "fuzz").expect("the shipped parameters are valid"),
        mirror: Decoder::new(),
        next: 0,
    };
    let mut buf = [0u8; MAX_FRAME];
    let hello = Envelope {
        seq: 0,
        body: Request::Hello {
            version: PROTOCOL_VERSION,
        },
    };
    harness.send(encode(&hello, &mut buf).expect("a hello fits a frame"));

    let mut rest = data;
    while let [op, tail @ ..] = rest {
        let (len, tail) = match tail {
            [len, tail @ ..] => (usize::from(*len), tail),
            [] => (0, tail),
        };
        let (segment, tail) = tail.split_at(len.min(tail.len()));
        rest = tail;
        if op & 1 == 0 {
            harness.send(segment);
            continue;
        }
        let (seq, body) = match segment {
            _ if op & 2 != 0 => (harness.next, segment),
            [a, b, body @ ..] => (u16::from_le_bytes([*a, *b]), body),
            _ => (harness.next, segment),
        };
        let mut buf = [0u8; 2 * MAX_FRAME];
        // A body too long for a frame goes as it is.
        let bytes = match encode(
            &Envelope {
                seq,
                body: Raw(body),
            },
            &mut buf,
        ) {
            Ok(frame) => &frame[..],
            Err(_) => segment,
        };
        harness.send(bytes);
    }
    // Ends whatever frame the input left open.
    harness.send(&[0]);
});
