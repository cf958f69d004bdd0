//! Helpers shared by the integration tests in `tests/` (and the fuzz targets
//! in `fuzz/`): a percept stream, frame building, the fault table every
//! device transport is checked against, and the link firmware under QEMU.

use host_sim::link::fault::FaultInjector;
use host_sim::link::qemu::{firmware_elf, Qemu, DEFAULT_MACHINE};
use host_sim::link::{Link, Transport};
use host_sim::session::{summary, train_through};
use host_sim::train::robot::TrainConfig;
use lcs_nostd::protocol::{
    encode, Decoder, Device, DeviceInfo, Envelope, FrameError, ProtocolError, Request, Response,
    MAX_FRAME, PROTOCOL_VERSION, UNKNOWN_SEQ,
};
use lcs_nostd::robot::{Controller, Direction, Hierarchy, Node, NodeMap, Percept, Plan, Trace};
use lcs_nostd::{Strength, Xoshiro128, I16F16};
use std::io::Write;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A reproducible stream of percepts (obstacles sparse, emergencies and losses common).
pub fn percepts(seed: u64) -> impl FnMut() -> Percept {
    let mut rng = Xoshiro128::from_u64(seed);
    move || Percept {
        object: Direction::wrapping(rng.below(8) as u8),
        lair: Direction::wrapping(rng.below(8) as u8),
        obstacles: (rng.next_word() & rng.next_word() & 0xFF) as u8,
        emergency: rng.below(3) == 0,
        lost: rng.below(6) == 0,
    }
}

/// A deterministic teacher for link tests: each node that learned gets 100
/// for a right message and -100 for a wrong one (its own signal).
pub fn rewards_of(trace: &Trace, percept: &Percept) -> NodeMap<f32> {
    let own = host_sim::env::teacher::own_correct(percept, trace);
    NodeMap::from_fn(|node| match (trace.learned.contains(node), own[node]) {
        (true, Some(true)) => 100.0,
        (true, Some(false)) => -100.0,
        _ => 0.0,
    })
}

/// [`rewards_of`] in strength type `S`, as the device converts them.
pub fn rewards_in<S: Strength>(rewards: &NodeMap<f32>) -> NodeMap<S> {
    rewards.map(S::from_f32)
}

/// The trace in a response; panics on anything else.
pub fn trace_of(response: Response) -> Trace {
    match response {
        Response::Trace(t) => t,
        other => panic!("expected a trace, got {other:?}"),
    }
}

/// Drives `link` and a local hierarchy through the same `cycles` learning
/// cycles of every node (percepts from `seed`, an episode ending every
/// seventh cycle): their traces must agree.
pub fn lockstep<T: Transport>(
    link: &mut Link<T>,
    local: &mut Hierarchy<I16F16>,
    cycles: usize,
    seed: u64,
) {
    let mut next = percepts(seed);
    let plan = Plan::learning(&Node::ALL);
    link.request(Request::SetPlan(plan)).unwrap();
    for cycle in 0..cycles {
        let percept = next();
        let remote = trace_of(link.request(Request::Step(percept)).unwrap());
        let here = local.decide(&percept, &plan).unwrap();
        assert_eq!(remote, here, "cycle {cycle}");
        let rewards = rewards_of(&here, &percept);
        link.request(Request::Settle { rewards }).unwrap();
        local.settle(&rewards_in(&rewards));
        if cycle % 7 == 6 {
            link.request(Request::EndEpisode).unwrap();
            local.end_episode();
        }
    }
}

/// What an `I16F16` training over a link leaves: its wall time, its JSON
/// summary, its rules file and every cycle's trace.
pub struct Trained {
    /// Wall time, handshake to the last download.
    pub elapsed: Duration,
    /// `session::summary`, as JSON text.
    pub summary: String,
    /// The rules file's bytes.
    pub rules: Vec<u8>,
    /// Every training cycle's trace, in order.
    pub traces: Vec<Trace>,
}

/// Trains `config` with `I16F16` strengths on the device behind
/// `transport` (`session::train_through`), timed.
pub fn train_timed(transport: impl Transport, config: &TrainConfig) -> Trained {
    let mut traces = Vec::new();
    let started = Instant::now();
    let outcome = train_through::<I16F16, _>(
        Link::new(transport),
        config,
        host_sim::train::robot::robot_params(),
        |seen| traces.push(*seen.trace),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let elapsed = started.elapsed();
    let numeric = host_sim::numeric::Numeric::I16f16;
    Trained {
        elapsed,
        summary: summary(config.mode, numeric, config, &outcome).to_string(),
        rules: outcome.rules,
        traces,
    }
}

/// The wall times of a clean run over `clean_wire` (a fault injector
/// without faults, which counts the frames sent: resends among them) and a
/// lossy run over `wire`, and what each wire carried, for the report a
/// lossy-link test prints; panics unless each kind of fault struck more
/// than `at_least` frames in each direction of `wire`.
pub fn fault_report<T: Transport, C: Transport>(
    (clean, clean_wire): (&Trained, &FaultInjector<C>),
    (lossy, wire): (&Trained, &FaultInjector<T>),
    at_least: u64,
) -> String {
    for counts in [wire.to_device(), wire.to_host()] {
        for count in [
            counts.dropped,
            counts.corrupted,
            counts.duplicated,
            counts.delayed,
        ] {
            assert!(count > at_least, "{counts:?}");
        }
    }
    let (clean, lossy) = (clean.elapsed.as_secs_f64(), lossy.elapsed.as_secs_f64());
    format!(
        "clean {clean:.2} s ({} frames sent), 1% of each fault each way {lossy:.2} s ({:.2}x); to the device {:?}, to the host {:?}",
        clean_wire.to_device().frames,
        lossy / clean,
        wire.to_device(),
        wire.to_host()
    )
}

/// The bytes of one frame holding `body` numbered `seq`.
pub fn frame<T: serde::Serialize>(seq: u16, body: T) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    encode(&Envelope { seq, body }, &mut buf).unwrap().to_vec()
}

/// A frame body written as its bytes alone (postcard writes a tuple of `u8`s
/// byte for byte), so a frame with a correct CRC can carry any body at all:
/// `frame(seq, Raw(bytes))`. The link tests and the `device_frames` fuzz
/// target forge frames with it.
pub struct Raw<'a>(pub &'a [u8]);

impl serde::Serialize for Raw<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeTuple;
        let mut tuple = serializer.serialize_tuple(self.0.len())?;
        for byte in self.0 {
            tuple.serialize_element(byte)?;
        }
        tuple.end()
    }
}

/// Something that carries raw bytes to a device and brings back its replies:
/// the in-process device itself, or any link transport (QEMU's UART).
pub trait Wire {
    /// Sends `bytes`; returns the replies, waiting for `expected` of them
    /// (a device in process answers at once, so it ignores `expected`).
    fn exchange(
        &mut self,
        bytes: &[u8],
        expected: usize,
    ) -> Vec<Result<Envelope<Response>, FrameError>>;

    /// Reads and drops what the device still sends, until it has been
    /// quiet for `quiet`, and returns how many bytes that was: a reply to a
    /// request the link's client resent (its timer ran out on a loaded
    /// host) arrives after the client had its answer, and would be read as
    /// the next exchange's. A device in process sends nothing unasked.
    fn drain(&mut self, _quiet: Duration) -> usize {
        0
    }
}

impl<S: Strength, const N: usize> Wire for Device<S, N> {
    fn exchange(&mut self, bytes: &[u8], _: usize) -> Vec<Result<Envelope<Response>, FrameError>> {
        let mut decoder = Decoder::new();
        let mut replies = Vec::new();
        self.receive(bytes, |frame| {
            decoder.feed::<Response>(frame, |r| replies.push(r))
        });
        replies
    }
}

impl<T: Transport> Wire for Link<T> {
    fn exchange(
        &mut self,
        bytes: &[u8],
        expected: usize,
    ) -> Vec<Result<Envelope<Response>, FrameError>> {
        let transport = self.transport();
        transport.send(bytes).unwrap();
        let mut decoder = Decoder::new();
        let mut replies = Vec::new();
        // Generous: a reply arrives long before it, but QEMU on a loaded
        // host can stall for seconds, and a reply that comes after the
        // deadline would be read as the next exchange's.
        let deadline = Instant::now() + Duration::from_secs(30);
        while replies.len() < expected && Instant::now() < deadline {
            let mut buf = [0u8; 1024];
            let n = transport
                .receive(&mut buf, Duration::from_millis(100))
                .unwrap();
            decoder.feed::<Response>(&buf[..n], |r| replies.push(r));
        }
        replies
    }

    fn drain(&mut self, quiet: Duration) -> usize {
        let transport = self.transport();
        let mut dropped = 0;
        let mut buf = [0u8; 1024];
        while let Ok(n @ 1..) = transport.receive(&mut buf, quiet) {
            dropped += n;
        }
        dropped
    }
}

/// The fault table every device must answer, built around `good`, a
/// well-formed request numbered `next` (the number the device expects; the
/// request numbered `next - 1`, the last that ran, was not an `EndEpisode`),
/// and `stale`, a request numbered before `next - 1`: each fault with the
/// typed error it must get. (The last request itself, resent, is answered
/// again: no fault.)
pub fn faults(
    next: u16,
    good: &[u8],
    stale: Vec<u8>,
) -> Vec<(&'static str, Vec<u8>, ProtocolError)> {
    let mut flipped = good.to_vec();
    let n = flipped.len();
    flipped[n - 3] ^= 0x01;
    let truncated = [&good[..good.len() / 2], &[0u8][..]].concat();
    let mut oversized = vec![0x42u8; MAX_FRAME + 10];
    oversized.push(0);
    let malformed = ProtocolError::Frame(FrameError::Malformed);
    vec![
        (
            "flipped bit",
            flipped,
            ProtocolError::Frame(FrameError::Checksum),
        ),
        ("truncated", truncated, malformed),
        (
            "oversized",
            oversized,
            ProtocolError::Frame(FrameError::Oversized),
        ),
        (
            "garbage",
            vec![0x13, 0x37, 0xC0, 0xFF, 0xEE, 0x00],
            malformed,
        ),
        // A well-formed frame of something that is not a request.
        ("unknown tag", frame(next, (200u8, 1u8)), malformed),
        (
            "wrong version",
            frame(
                next,
                Request::Hello {
                    version: PROTOCOL_VERSION + 1,
                },
            ),
            ProtocolError::Version {
                device: PROTOCOL_VERSION,
            },
        ),
        (
            "stale sequence",
            stale,
            ProtocolError::Sequence { expected: next },
        ),
        (
            "another request under the last number",
            frame(next - 1, Request::EndEpisode),
            ProtocolError::Sequence { expected: next },
        ),
        (
            "skipped sequence",
            frame(next + 5, Request::EndEpisode),
            ProtocolError::Sequence { expected: next },
        ),
    ]
}

/// Sends each of `faults` over `wire` and checks that it gets exactly its
/// error, a frame error numbered [`UNKNOWN_SEQ`].
pub fn check_faults(wire: &mut impl Wire, faults: Vec<(&'static str, Vec<u8>, ProtocolError)>) {
    for (name, bytes, expected) in faults {
        let replies = wire.exchange(&bytes, 1);
        assert_eq!(replies.len(), 1, "{name}: {replies:?}");
        match &replies[0] {
            Ok(Envelope {
                seq,
                body: Response::Error(e),
            }) => {
                assert_eq!(*e, expected, "{name}");
                if matches!(e, ProtocolError::Frame(_)) {
                    assert_eq!(*seq, UNKNOWN_SEQ, "{name}");
                }
            }
            other => panic!("{name}: expected an error reply, got {other:?}"),
        }
    }
}

/// Where a firmware's decoded log goes in a test ([`boot_firmware`]'s
/// `log`): shared with the test, which reads it once QEMU has stopped.
#[derive(Clone, Default)]
pub struct LogSink(Arc<Mutex<Vec<u8>>>);

impl LogSink {
    /// What was written so far.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.0.lock().unwrap()).into_owned()
    }
}

impl Write for LogSink {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().write(bytes)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The link firmware for `numeric` booted under QEMU and reached over its
/// UART (3 s timeout), its session open; with `log`, the firmware's defmt
/// log goes there, decoded. Panics, saying what to build, if the firmware
/// is not there.
pub fn boot_firmware(
    numeric: &str,
    log: Option<Box<dyn Write + Send>>,
) -> (Link<Qemu>, DeviceInfo) {
    boot_elf(&firmware_elf(numeric), DEFAULT_MACHINE, log)
}

/// [`boot_firmware`] for the firmware `elf` on QEMU's `machine`.
pub fn boot_elf(
    elf: &Path,
    machine: &str,
    log: Option<Box<dyn Write + Send>>,
) -> (Link<Qemu>, DeviceInfo) {
    assert!(
        elf.exists(),
        "{} is missing: run cargo xtask build-firmware first",
        elf.display()
    );
    let qemu = Qemu::start_on(elf, machine, log).unwrap_or_else(|e| panic!("{e}"));
    let mut link = Link::new(qemu);
    link.timeout = Duration::from_secs(3);
    let info = link.hello().expect("the firmware answers Hello");
    (link, info)
}
