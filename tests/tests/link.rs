//! The link, in process: a session drives the device exactly like a local
//! controller, every bad frame gets its typed error and costs nothing, and
//! rule bases travel by snapshot and restore.

use host_sim::link::{InProcess, Link, LinkError, Transport};
use host_sim::train::robot_params;
use integration_tests::{frame, percepts, rewards_in, rewards_of, trace_of};
use lcs_nostd::protocol::{
    Decoder, Device, Envelope, FrameError, ProtocolError, Request, Response, MAX_FRAME,
    PROTOCOL_VERSION, UNKNOWN_SEQ,
};
use lcs_nostd::robot::{Controller, Hierarchy, Inputs, Node, Percept, Plan, NODES};
use lcs_nostd::{Xoshiro128, I16F16};
use std::time::Duration;

type Robot = Device<I16F16, 64>;

fn device(seed: u64) -> Robot {
    Device::new(robot_params(), seed, "test").unwrap()
}

/// Drives `link` and a local hierarchy through the same cycles.
fn lockstep<T: Transport>(
    link: &mut Link<T>,
    local: &mut Hierarchy<I16F16, 64, 64, 64, 64, 64>,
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

#[test]
fn configure_sets_the_parameters_and_refuses_bad_ones_keeping_the_old_controller() {
    let mut link = Link::new(InProcess::new(device(1)));
    link.hello().unwrap();
    let params = lcs_nostd::Params {
        bid_tax: 0.2,
        dont_care: 0.5,
        ..robot_params()
    };
    link.request(Request::Configure {
        seed: 4,
        params,
        inputs: Inputs::Full,
    })
    .unwrap();
    let mut local = Hierarchy::new(params, 4, Inputs::Full).unwrap();
    lockstep(&mut link, &mut local, 500, 2);
    let before = link.transport().device().controller().rules();
    let bad = lcs_nostd::Params {
        bid_coefficient: 1.5,
        ..params
    };
    assert!(matches!(
        link.request(Request::Configure {
            seed: 5,
            params: bad,
            inputs: Inputs::Needed,
        }),
        Err(LinkError::Refused(ProtocolError::Engine(_)))
    ));
    assert_eq!(link.transport().device().controller().rules(), before);
    // A later Reset keeps the configured parameters and inputs.
    link.request(Request::Reset { seed: 6 }).unwrap();
    let mut local = Hierarchy::new(params, 6, Inputs::Full).unwrap();
    lockstep(&mut link, &mut local, 300, 3);
}

#[test]
fn a_session_matches_the_local_controller_step_for_step() {
    let mut link = Link::new(InProcess::new(device(1)));
    let info = link.hello().unwrap();
    assert_eq!(info.version, PROTOCOL_VERSION);
    assert_eq!(info.capacities, [64; NODES]);
    link.request(Request::Reset { seed: 11 }).unwrap();
    let mut local = Hierarchy::new(robot_params(), 11, Inputs::Needed).unwrap();
    lockstep(&mut link, &mut local, 3000, 5);
    assert_eq!(
        link.transport().device().controller().rules(),
        local.rules()
    );
}

fn send_raw(device: &mut Robot, bytes: &[u8]) -> Vec<Result<Envelope<Response>, FrameError>> {
    let mut decoder = Decoder::new();
    let mut replies = Vec::new();
    device.receive(bytes, |frame| {
        decoder.feed::<Response>(frame, |r| replies.push(r))
    });
    replies
}

fn error_of(reply: &Result<Envelope<Response>, FrameError>) -> (u16, ProtocolError) {
    match reply {
        Ok(Envelope {
            seq,
            body: Response::Error(e),
        }) => (*seq, *e),
        other => panic!("expected an error reply, got {other:?}"),
    }
}

#[test]
fn every_fault_gets_its_typed_error_and_the_session_goes_on() {
    let (mut faulty, mut clean) = (device(2), device(2));
    for d in [&mut faulty, &mut clean] {
        let hello = frame(
            0,
            Request::Hello {
                version: PROTOCOL_VERSION,
            },
        );
        assert!(matches!(
            &send_raw(d, &hello)[..],
            [Ok(Envelope {
                body: Response::Hello(_),
                ..
            })]
        ));
    }
    let step = |seq| {
        frame(
            seq,
            Request::Step(Percept {
                object: 3,
                lair: 1,
                obstacles: 0x11,
                emergency: true,
                lost: false,
            }),
        )
    };

    // Before any fault: one good step on both.
    assert_eq!(
        send_raw(&mut faulty, &step(1)),
        send_raw(&mut clean, &step(1))
    );

    let good = step(2);
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n - 3] ^= 0x01;
    let truncated = [&good[..good.len() / 2], &[0u8][..]].concat();
    let mut oversized = vec![0x42u8; MAX_FRAME + 10];
    oversized.push(0);
    let garbage = [0x13u8, 0x37, 0xC0, 0xFF, 0xEE, 0x00];
    // An unknown request tag: a well-formed frame of something else.
    let unknown = frame(2, (200u8, 1u8));
    let faults: Vec<(&str, Vec<u8>, ProtocolError)> = vec![
        (
            "flipped bit",
            flipped,
            ProtocolError::Frame(FrameError::Checksum),
        ),
        (
            "truncated",
            truncated,
            ProtocolError::Frame(FrameError::Malformed),
        ),
        (
            "oversized",
            oversized,
            ProtocolError::Frame(FrameError::Oversized),
        ),
        (
            "garbage",
            garbage.to_vec(),
            ProtocolError::Frame(FrameError::Malformed),
        ),
        (
            "unknown tag",
            unknown,
            ProtocolError::Frame(FrameError::Malformed),
        ),
        (
            "wrong version",
            frame(2, Request::Hello { version: 99 }),
            ProtocolError::Version {
                device: PROTOCOL_VERSION,
            },
        ),
        (
            "replayed sequence",
            step(1),
            ProtocolError::Sequence { expected: 2 },
        ),
        (
            "skipped sequence",
            step(7),
            ProtocolError::Sequence { expected: 2 },
        ),
    ];
    for (name, bytes, expected) in faults {
        let replies = send_raw(&mut faulty, &bytes);
        assert!(!replies.is_empty(), "{name}: no reply");
        for reply in &replies {
            let (seq, error) = error_of(reply);
            assert_eq!(error, expected, "{name}");
            if matches!(error, ProtocolError::Frame(_)) {
                assert_eq!(seq, UNKNOWN_SEQ, "{name}");
            }
        }
    }
    // The session goes on where it was: same answers as the device that saw no fault.
    for seq in 2..40 {
        assert_eq!(
            send_raw(&mut faulty, &step(seq)),
            send_raw(&mut clean, &step(seq)),
            "seq {seq}"
        );
    }
    assert_eq!(faulty.controller().rules(), clean.controller().rules());
}

#[test]
fn a_hundred_thousand_random_frames_each_get_a_well_formed_reply() {
    let mut d = device(3);
    let mut rng = Xoshiro128::from_u64(4);
    let mut replies = 0usize;
    let frames = 100_000;
    for _ in 0..frames {
        let len = rng.below(80) as usize;
        let mut bytes: Vec<u8> = (0..len).map(|_| 1 + rng.below(255) as u8).collect();
        bytes.push(0);
        let got = send_raw(&mut d, &bytes);
        assert!(got.iter().all(|r| r.is_ok()), "{got:?}");
        replies += got.len();
    }
    assert_eq!(replies, frames);
}

#[test]
fn snapshots_move_rule_bases_and_a_corrupt_upload_changes_nothing() {
    // Train one device a little.
    let mut trained = Link::new(InProcess::new(device(5)));
    trained.hello().unwrap();
    let mut local = Hierarchy::new(robot_params(), 5, Inputs::Needed).unwrap();
    lockstep(&mut trained, &mut local, 1500, 6);

    // Copy every node into a fresh device.
    let mut fresh = Link::new(InProcess::new(device(99)));
    fresh.hello().unwrap();
    for node in Node::ALL {
        let bytes = trained.download(node).unwrap();
        fresh.upload(node, &bytes).unwrap();
    }
    assert_eq!(
        fresh.transport().device().controller().rules(),
        local.rules()
    );

    // Frozen and with the same random stream (for cycles no rule answers), both answer alike.
    let mut next = percepts(8);
    for link in [&mut trained, &mut fresh] {
        link.request(Request::SetPlan(Plan::FROZEN)).unwrap();
        link.request(Request::Reseed { seed: 42 }).unwrap();
    }
    for _ in 0..200 {
        let p = next();
        let a = trained.request(Request::Step(p)).unwrap();
        let b = fresh.request(Request::Step(p)).unwrap();
        assert_eq!(trace_of(a).action, trace_of(b).action);
    }

    // A corrupted upload is refused and the old rules keep running.
    let before = fresh.transport().device().controller().rules();
    let mut bytes = trained.download(Node::Avoid).unwrap();
    let crc = crc32fast::hash(&bytes);
    bytes[10] ^= 0x40;
    assert!(matches!(
        fresh.upload_announcing(Node::Avoid, &bytes, crc),
        Err(LinkError::Refused(ProtocolError::Checksum))
    ));
    // Bytes that pass the checksum but are not a rule base are refused too.
    let junk = vec![0xFFu8; 40];
    assert!(matches!(
        fresh.upload(Node::Avoid, &junk),
        Err(LinkError::Refused(ProtocolError::Engine(_)))
    ));
    assert_eq!(fresh.transport().device().controller().rules(), before);
    // A chunk out of order is refused.
    fresh
        .request(Request::RestoreBegin {
            node: 0,
            len: 10,
            crc: 0,
        })
        .unwrap();
    let data = heapless::Vec::from_slice(&[1, 2]).unwrap();
    assert!(matches!(
        fresh.request(Request::RestoreChunk { index: 3, data }),
        Err(LinkError::Refused(ProtocolError::Transfer))
    ));
}

#[test]
fn requests_before_hello_are_refused() {
    let mut d = device(6);
    let (_, e) = error_of(&send_raw(&mut d, &frame(0, Request::Stats))[0]);
    assert_eq!(e, ProtocolError::NoSession);
}

/// A transport that drops every frame: the client times out, it does not hang.
struct Silent;

impl Transport for Silent {
    fn send(&mut self, _: &[u8]) -> std::io::Result<()> {
        Ok(())
    }
    fn receive(&mut self, _: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        std::thread::sleep(timeout);
        Ok(0)
    }
}

#[test]
fn a_silent_device_times_out() {
    let mut link = Link::new(Silent);
    link.timeout = Duration::from_millis(20);
    let started = std::time::Instant::now();
    assert!(matches!(
        link.hello(),
        Err(LinkError::Timeout { attempts: 3, .. })
    ));
    assert!(started.elapsed() < Duration::from_secs(1));
}

/// A peer that answers every request with the same bytes.
struct Scripted {
    reply: Vec<u8>,
    pending: Vec<u8>,
}

impl Transport for Scripted {
    fn send(&mut self, _: &[u8]) -> std::io::Result<()> {
        self.pending = self.reply.clone();
        Ok(())
    }
    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            std::thread::sleep(timeout);
            return Ok(0);
        }
        let n = buf.len().min(self.pending.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

#[test]
fn garbage_from_the_device_is_reported_with_what_arrived() {
    let text = b"Hello, world!\r\n\0".to_vec();
    let mut link = Link::new(Scripted {
        reply: text,
        pending: Vec::new(),
    });
    link.timeout = Duration::from_millis(20);
    match link.hello() {
        Err(error @ LinkError::Garbage { frames: 3, .. }) => {
            let message = error.to_string();
            assert!(message.contains("48 65 6c 6c 6f"), "{message}");
            assert!(message.contains("Hello, world!"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_device_of_another_protocol_version_is_refused() {
    let mut info = Link::new(InProcess::new(device(1))).hello().unwrap();
    info.version = 99;
    let mut link = Link::new(Scripted {
        reply: frame(0, Response::Hello(info)),
        pending: Vec::new(),
    });
    assert!(matches!(
        link.hello(),
        Err(LinkError::Version { device: 99 })
    ));
}

/// The in-process device behind a wire that turns faulty near the sequence
/// wrap (from request 60,000 on): a request numbered in `corrupt` is damaged
/// the first time it is sent, and a bad-frame reply (as the device sends for
/// noise on the line) arrives before the answer to each request numbered in
/// `noise`.
struct Faulty<S: lcs_nostd::Strength, const N: usize> {
    inner: InProcess<S, N>,
    armed: bool,
    corrupt: Vec<u16>,
    noise: Vec<u16>,
    injected: std::collections::VecDeque<u8>,
    /// The sequence numbers whose requests were damaged, in order.
    corrupted: Vec<u16>,
    /// Requests sent numbered `UNKNOWN_SEQ`.
    unknown_seq_requests: usize,
}

impl<S: lcs_nostd::Strength, const N: usize> Faulty<S, N> {
    fn new(inner: InProcess<S, N>, corrupt: &[u16], noise: &[u16]) -> Self {
        Self {
            inner,
            armed: false,
            corrupt: corrupt.to_vec(),
            noise: noise.to_vec(),
            injected: Default::default(),
            corrupted: Vec::new(),
            unknown_seq_requests: 0,
        }
    }
}

impl<S: lcs_nostd::Strength, const N: usize> Transport for Faulty<S, N> {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        let mut seq = None;
        Decoder::new().feed::<Request>(bytes, |r| seq = r.ok().map(|e| e.seq));
        let seq = seq.expect("the host sends well-formed frames");
        if seq == UNKNOWN_SEQ {
            self.unknown_seq_requests += 1;
        }
        self.armed |= seq >= 60_000;
        if !self.armed {
            return self.inner.send(bytes);
        }
        if self.noise.contains(&seq) {
            let bad = Response::Error(ProtocolError::Frame(FrameError::Checksum));
            self.injected.extend(frame(UNKNOWN_SEQ, bad));
        }
        if let Some(at) = self.corrupt.iter().position(|&s| s == seq) {
            self.corrupt.remove(at);
            self.corrupted.push(seq);
            let mut bad = bytes.to_vec();
            let mid = bad.len() / 2;
            // Any other non-zero byte: the frame stays one frame, with a bad CRC.
            bad[mid] = if bad[mid] == 0xFF { 0xFE } else { 0xFF };
            return self.inner.send(&bad);
        }
        self.inner.send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        if self.injected.is_empty() {
            return self.inner.receive(buf, timeout);
        }
        let n = buf.len().min(self.injected.len());
        for (slot, byte) in buf.iter_mut().zip(self.injected.drain(..n)) {
            *slot = byte;
        }
        Ok(n)
    }
}

#[test]
fn a_training_past_the_sequence_wrap_survives_faults_at_the_wrap() {
    // A small device: the point is the ~70,000 requests, not the learning.
    let device: Device<f32, 8> = Device::new(robot_params(), 1, "test").unwrap();
    let near_wrap = [65_533, 65_534, UNKNOWN_SEQ, 0, 1];
    let mut link = Link::new(Faulty::new(InProcess::new(device), &near_wrap, &near_wrap));
    link.timeout = Duration::from_millis(20);
    link.hello().unwrap();
    link.request(Request::SetPlan(Plan::learning(&Node::ALL)))
        .unwrap();
    let mut next = percepts(12);
    let mut requests = 2usize;
    let mut cycles = 0u32;
    let fail = |requests, e| panic!("request {requests}: {e}");
    while requests < 70_000 {
        let percept = next();
        let trace = link
            .request(Request::Step(percept))
            .unwrap_or_else(|e| fail(requests, e));
        let rewards = rewards_of(&trace_of(trace), &percept);
        link.request(Request::Settle { rewards })
            .unwrap_or_else(|e| fail(requests + 1, e));
        requests += 2;
        cycles += 1;
        if cycles.is_multiple_of(7) {
            link.request(Request::EndEpisode)
                .unwrap_or_else(|e| fail(requests, e));
            requests += 1;
        }
    }
    let wire = link.transport();
    assert_eq!(
        wire.unknown_seq_requests, 0,
        "a request numbered UNKNOWN_SEQ"
    );
    assert_eq!(wire.corrupted, [65_533, 65_534, 0, 1]);
    // Every cycle ran once on every node: no retry lost or repeated one.
    match link.request(Request::Stats).unwrap() {
        Response::Stats(stats) => assert!(stats.iter().all(|s| s.steps == cycles), "{stats:?}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn seventy_thousand_empty_restore_chunks_are_refused_and_the_session_goes_on() {
    let mut link = Link::new(InProcess::new(device(7)));
    link.hello().unwrap();
    let bytes = link.download(Node::Avoid).unwrap();
    link.request(Request::RestoreBegin {
        node: Node::Avoid as u8,
        len: bytes.len() as u16,
        crc: crc32fast::hash(&bytes),
    })
    .unwrap();
    for index in 0..70_000u32 {
        let reply = link.request(Request::RestoreChunk {
            index: index as u16,
            data: heapless::Vec::new(),
        });
        assert!(
            matches!(reply, Err(LinkError::Refused(ProtocolError::EmptyChunk))),
            "empty chunk {index}: {reply:?}"
        );
    }
    // The upload goes on as if the empty chunks had not come.
    for (index, chunk) in bytes.chunks(lcs_nostd::protocol::CHUNK).enumerate() {
        link.request(Request::RestoreChunk {
            index: index as u16,
            data: heapless::Vec::from_slice(chunk).unwrap(),
        })
        .unwrap();
    }
    link.request(Request::RestoreCommit).unwrap();
    assert_eq!(link.download(Node::Avoid).unwrap(), bytes);
    let percept = percepts(1)();
    trace_of(link.request(Request::Step(percept)).unwrap());
}
