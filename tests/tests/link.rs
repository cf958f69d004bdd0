//! The link, in process: a session drives the device exactly like a local
//! controller, every bad frame gets its typed error and costs nothing, and
//! rule bases travel by snapshot and restore.

use host_sim::link::{InProcess, Link, LinkError, Transport};
use host_sim::train::robot::robot_params;
use integration_tests::{
    check_faults, fault_report, faults, frame, lockstep, percepts, rewards_of, trace_of,
    train_timed, Raw,
};
use lcs_nostd::protocol::{
    Decoder, Device, Envelope, FrameError, ProtocolError, Request, Response, MAX_FRAME,
    PROTOCOL_VERSION, UNKNOWN_SEQ,
};
use lcs_nostd::robot::{
    Direction, Hierarchy, Inputs, Node, NodeMap, NodeSet, Percept, Plan, Wiring, XcsSetup, NODES,
};
use lcs_nostd::{Xoshiro128, I16F16};
use std::time::Duration;

type Robot = Device<I16F16>;

fn device(seed: u64) -> Robot {
    Device::new(robot_params(), seed, "test").unwrap()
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
        wiring: Wiring::Raw,
        xcs: XcsSetup::NONE,
    })
    .unwrap();
    let mut local = Hierarchy::new(params, 4, Inputs::Full, Wiring::Raw).unwrap();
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
            wiring: Wiring::Raw,
            xcs: XcsSetup::NONE,
        }),
        Err(LinkError::Refused(ProtocolError::Engine(_)))
    ));
    assert_eq!(link.transport().device().controller().rules(), before);
    // A later Reset keeps the configured parameters and inputs.
    link.request(Request::Reset { seed: 6 }).unwrap();
    let mut local = Hierarchy::new(params, 6, Inputs::Full, Wiring::Raw).unwrap();
    lockstep(&mut link, &mut local, 300, 3);
}

#[test]
fn xcs_nodes_train_on_a_device_that_holds_them_and_are_refused_by_one_that_does_not() {
    use host_sim::session::train_through;
    use host_sim::train::robot::{RobotXcsHierarchy, TrainConfig, TrainMode};
    let mut config = TrainConfig::new(TrainMode::Modular, 2_000, 3);
    config.eval_steps = 500;
    config.xcs.nodes = NodeSet::of(&[Node::Avoid, Node::Final]);
    // A device without XCS slots: refused before any cycle, naming what it holds.
    let plain = Link::new(InProcess::new(device(1)));
    let refused = train_through::<I16F16, _>(plain, &config, robot_params(), |_| {})
        .err()
        .expect("refused");
    assert!(
        refused.to_string().contains("holds 0 XCS nodes of 0 slots"),
        "{refused}"
    );
    // One with them: its frozen copy is the device's, XCS populations too.
    let mut link = Link::new(InProcess::<I16F16, _, _, _, _>::with_xcs(robot_params(), 0).unwrap());
    link.hello().unwrap();
    let mut setup = config.xcs_setup();
    setup.params.max_population = 200;
    let mut remote =
        host_sim::link::remote::Remote::<I16F16, _, RobotXcsHierarchy<I16F16>>::open_with(
            link,
            robot_params(),
            3,
            (Inputs::Needed, Wiring::Raw, setup),
        )
        .unwrap();
    use host_sim::train::robot::Trainee;
    let mut local = RobotXcsHierarchy::<I16F16>::new(
        robot_params(),
        3,
        Inputs::Needed,
        Wiring::Raw,
        &(&setup).into(),
    )
    .unwrap();
    let plan = Plan::learning(&Node::ALL);
    let mut next = integration_tests::percepts(8);
    for cycle in 0..1_500 {
        let percept = next();
        let remote_trace = remote.decide(&percept, &plan).unwrap();
        let local_trace =
            lcs_nostd::robot::Controller::decide(&mut local, &percept, &plan).unwrap();
        assert_eq!(remote_trace, local_trace, "cycle {cycle}");
        let rewards = integration_tests::rewards_of(&local_trace, &percept)
            .map(<I16F16 as lcs_nostd::Strength>::from_f32);
        remote.settle(&rewards).unwrap();
        lcs_nostd::robot::Controller::settle(&mut local, &rewards);
    }
    let frozen = remote.frozen().unwrap();
    let populations = |robot: &RobotXcsHierarchy<I16F16>| {
        robot
            .xcs_nodes()
            .map(|x| x.learner().classifiers().to_vec())
            .collect::<Vec<_>>()
    };
    assert!(populations(&local).iter().all(|p| !p.is_empty()));
    assert_eq!(populations(&frozen), populations(&local));
    assert_eq!(frozen.rules(), local.rules());
}

#[test]
fn a_session_matches_the_local_controller_step_for_step() {
    let mut link = Link::new(InProcess::new(device(1)));
    let info = link.hello().unwrap();
    assert_eq!(info.version, PROTOCOL_VERSION);
    assert_eq!(
        info.capacities.map(usize::from),
        lcs_nostd::robot::CAPACITIES
    );
    link.request(Request::Reset { seed: 11 }).unwrap();
    let mut local = Hierarchy::new(robot_params(), 11, Inputs::Needed, Wiring::Raw).unwrap();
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
                object: Direction::SE,
                lair: Direction::NE,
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

    check_faults(&mut faulty, faults(2, &step(2), step(0)));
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
    let mut local = Hierarchy::new(robot_params(), 5, Inputs::Needed, Wiring::Raw).unwrap();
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
    let crc = lcs_nostd::protocol::crc32(&bytes);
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
        Err(LinkError::Timeout { attempts: 1.., .. })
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
        Err(error @ LinkError::Garbage { frames: 1.., .. }) => {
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
struct Faulty<T: Transport> {
    inner: T,
    armed: bool,
    corrupt: Vec<u16>,
    noise: Vec<u16>,
    injected: std::collections::VecDeque<u8>,
    /// The sequence numbers whose requests were damaged, in order.
    corrupted: Vec<u16>,
    /// Requests sent numbered `UNKNOWN_SEQ`.
    unknown_seq_requests: usize,
}

impl<T: Transport> Faulty<T> {
    fn new(inner: T, corrupt: &[u16], noise: &[u16]) -> Self {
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

impl<T: Transport> Transport for Faulty<T> {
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
    let small = InProcess::<f32, 8>::new(device);
    let mut link = Link::new(Faulty::new(small, &near_wrap, &near_wrap));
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
        Response::Stats { nodes: stats, .. } => {
            assert!(
                stats.values().iter().all(|s| s.steps == cycles),
                "{stats:?}"
            )
        }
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
        crc: lcs_nostd::protocol::crc32(&bytes),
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

/// How many frames a stream delimits, counted byte by byte, independently
/// of the decoder: one per `0x00`, except that a run longer than
/// [`MAX_FRAME`] is one (oversized) frame however long it goes on.
#[derive(Default)]
struct Delimits {
    pending: usize,
    skipping: bool,
}

impl Delimits {
    fn frames(&mut self, bytes: &[u8]) -> usize {
        let mut frames = 0;
        for &byte in bytes {
            if self.skipping {
                self.skipping = byte != 0;
            } else if byte == 0 {
                frames += 1;
                self.pending = 0;
            } else if self.pending == MAX_FRAME {
                frames += 1;
                self.skipping = true;
                self.pending = 0;
            } else {
                self.pending += 1;
            }
        }
        frames
    }
}

/// A device under a stream of hostile bytes, with what the test knows of it:
/// a decoder that sees the same bytes (to pair every frame with its reply)
/// and the sequence number the session expects next.
struct Hammered {
    device: Robot,
    /// Decodes what the device decodes.
    mirror: Decoder,
    delimits: Delimits,
    /// The number the device expects next, once a `Hello` has been answered.
    session: Option<u16>,
    /// Frames sent so far.
    frames: usize,
    /// Replies by kind: frame errors, other refusals, answers.
    counts: std::collections::BTreeMap<&'static str, usize>,
}

impl Hammered {
    fn new(device: Robot) -> Self {
        Self {
            device,
            mirror: Decoder::new(),
            delimits: Delimits::default(),
            session: None,
            frames: 0,
            counts: Default::default(),
        }
    }

    /// The next request number: the session's, or (rarely, or without a
    /// session) any.
    fn seq(&self, rng: &mut Xoshiro128) -> u16 {
        match self.session {
            Some(seq) if rng.below(16) != 0 => seq,
            _ => rng.next_word() as u16,
        }
    }

    /// The number the session expects next.
    fn next(&self) -> u16 {
        self.session.unwrap_or(0)
    }

    /// Sends `bytes`; every frame they end gets exactly one well-formed
    /// reply, the one its content calls for.
    fn send(&mut self, bytes: &[u8]) {
        let delimited = self.delimits.frames(bytes);
        let mut frames = Vec::new();
        self.mirror.feed::<Request>(bytes, |f| frames.push(f));
        let replies = send_raw(&mut self.device, bytes);
        assert_eq!(frames.len(), delimited, "decoder: {bytes:02x?}");
        assert_eq!(replies.len(), delimited, "replies: {bytes:02x?}");
        self.frames += delimited;
        for (frame, reply) in frames.into_iter().zip(replies) {
            let reply = reply.unwrap_or_else(|e| panic!("reply {e:?} to {bytes:02x?}"));
            let request = match frame {
                Err(e) => {
                    let refusal = Response::Error(ProtocolError::Frame(e));
                    assert_eq!(reply.seq, UNKNOWN_SEQ, "{bytes:02x?}");
                    assert_eq!(reply.body, refusal, "{bytes:02x?}");
                    *self.counts.entry("frame error").or_default() += 1;
                    continue;
                }
                Ok(request) => request,
            };
            assert_eq!(reply.seq, request.seq, "{request:?}");
            let kind = match reply.body {
                Response::Error(ProtocolError::Sequence { expected }) => {
                    if request.seq != UNKNOWN_SEQ {
                        assert_eq!(Some(expected), self.session, "{request:?}");
                    }
                    "sequence refused"
                }
                Response::Error(ProtocolError::NoSession) => {
                    assert_eq!(self.session, None, "{request:?}");
                    "no session"
                }
                // Hello's: the session did not take it.
                Response::Error(ProtocolError::Version { .. }) => "other refusal",
                // Refused for what it asks: it took its number.
                Response::Error(_) => {
                    self.session = Some(lcs_nostd::protocol::next_seq(request.seq));
                    "other refusal"
                }
                answer => {
                    self.session = Some(lcs_nostd::protocol::next_seq(request.seq));
                    match (request.body, answer) {
                        (Request::RestoreCommit, _) => "restore committed",
                        (_, Response::Hello(_)) => "hello",
                        (_, Response::Trace(_)) => "trace",
                        (_, Response::Snapshot { .. } | Response::Chunk { .. }) => "snapshot",
                        _ => "other answer",
                    }
                }
            };
            *self.counts.entry(kind).or_default() += 1;
        }
    }

    /// Uploads `bytes` to `node` with a correct length and CRC-32, in
    /// chunks, each numbered as the session expects.
    fn upload(&mut self, node: u8, bytes: &[u8]) {
        let begin = Request::RestoreBegin {
            node,
            len: bytes.len() as u16,
            crc: lcs_nostd::protocol::crc32(bytes),
        };
        self.send(&frame(self.next(), begin));
        for (index, chunk) in bytes.chunks(lcs_nostd::protocol::CHUNK).enumerate() {
            let data = heapless::Vec::from_slice(chunk).unwrap();
            let request = Request::RestoreChunk {
                index: index as u16,
                data,
            };
            self.send(&frame(self.next(), request));
        }
        self.send(&frame(self.next(), Request::RestoreCommit));
    }
}

/// A request body as the hammer sends it: a request, or bytes no
/// [`Request`] encodes to (a `Step` whose percept has a bearing beyond 7).
enum Body {
    Request(Request),
    Bytes(Vec<u8>),
}

impl From<Request> for Body {
    fn from(request: Request) -> Self {
        Body::Request(request)
    }
}

impl serde::Serialize for Body {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Body::Request(request) => request.serialize(serializer),
            Body::Bytes(bytes) => Raw(bytes).serialize(serializer),
        }
    }
}

/// Any request, its fields mostly in range (node indices, sectors and chunk
/// indices sometimes beyond).
fn random_request(rng: &mut Xoshiro128) -> Body {
    let seed = u64::from(rng.next_word()) << 32 | u64::from(rng.next_word());
    let byte = |rng: &mut Xoshiro128, bound| rng.below(bound) as u8;
    let request = match rng.below(100) {
        0 => Request::Hello {
            version: if rng.below(4) == 0 {
                rng.next_word() as u16
            } else {
                PROTOCOL_VERSION
            },
        },
        1 => Request::Reset { seed },
        2 => Request::Configure {
            seed,
            params: lcs_nostd::Params {
                bid_tax: rng.below(1200) as f32 / 1000.0,
                dont_care: rng.below(1200) as f32 / 1000.0,
                ga_period: rng.below(300),
                ..robot_params()
            },
            inputs: if rng.below(2) == 0 {
                Inputs::Needed
            } else {
                Inputs::Full
            },
            wiring: if rng.below(2) == 0 {
                Wiring::Raw
            } else {
                Wiring::Engineered
            },
            // XCS nodes, which the device refuses (it holds none).
            xcs: XcsSetup {
                nodes: NodeSet::from_bits(byte(rng, 32).min(31) * u8::from(rng.below(4) == 0))
                    .unwrap_or(NodeSet::EMPTY),
                p_hash_at: NodeMap::from_fn(|_| {
                    (rng.below(3) == 0).then(|| rng.below(1200) as f32 / 1000.0)
                }),
                ..XcsSetup::NONE
            },
        },
        3..=4 => Request::Reseed { seed },
        5..=9 => match NodeSet::from_bits(byte(rng, 40)) {
            Some(learning) => Request::SetPlan(Plan { learning }),
            // A set with a bit that names no node: `SetPlan`'s tag (4), the byte.
            None => return Body::Bytes(vec![4, byte(rng, 40) | 0x20]),
        },
        10..=24 => {
            let (object, lair, obstacles) = (byte(rng, 9), byte(rng, 9), byte(rng, 256));
            let (emergency, lost) = (rng.below(2) == 0, rng.below(4) == 0);
            match (Direction::new(object), Direction::new(lair)) {
                (Some(object), Some(lair)) => Request::Step(Percept {
                    object,
                    lair,
                    obstacles,
                    emergency,
                    lost,
                }),
                // A bearing of 8: `Step`'s tag (5), then the percept's bytes.
                _ => {
                    let percept = [object, lair, obstacles, emergency.into(), lost.into()];
                    return Body::Bytes([&[5], &percept[..]].concat());
                }
            }
        }
        25..=34 => Request::Settle {
            rewards: NodeMap::from_fn(|_| rng.below(401) as f32 - 200.0),
        },
        35..=41 => Request::EndEpisode,
        42..=48 => Request::Stats,
        49..=52 => Request::SnapshotBegin { node: byte(rng, 7) },
        53..=56 => Request::XcsSnapshotBegin { node: byte(rng, 7) },
        57..=68 => Request::SnapshotChunk {
            index: rng.below(20) as u16,
        },
        69..=76 => Request::RestoreBegin {
            node: byte(rng, 7),
            len: rng.below(2200) as u16,
            crc: rng.next_word(),
        },
        77..=92 => {
            let len = rng.below(lcs_nostd::protocol::CHUNK as u32 + 1) as usize;
            let data = (0..len).map(|_| byte(rng, 256)).collect::<Vec<u8>>();
            Request::RestoreChunk {
                index: rng.below(20) as u16,
                data: heapless::Vec::from_slice(&data).unwrap(),
            }
        }
        93..=96 => Request::RestoreCommit,
        97 | 98 => Request::SaveRules,
        _ => Request::LoadRules,
    };
    request.into()
}

/// The kinds of request there are.
const REQUEST_KINDS: usize = 17;

/// The index of `request`'s kind, below [`REQUEST_KINDS`]. The match has no
/// wildcard: a new kind of request does not compile here until it is
/// counted, and `the_generator_makes_every_kind_of_request` then fails
/// until [`random_request`] makes it too.
fn kind_index(request: &Request) -> usize {
    match request {
        Request::Hello { .. } => 0,
        Request::Reset { .. } => 1,
        Request::Configure { .. } => 2,
        Request::Reseed { .. } => 3,
        Request::SetPlan(_) => 4,
        Request::Step(_) => 5,
        Request::Settle { .. } => 6,
        Request::EndEpisode => 7,
        Request::Stats => 8,
        Request::SnapshotBegin { .. } => 9,
        Request::SnapshotChunk { .. } => 10,
        Request::RestoreBegin { .. } => 11,
        Request::RestoreChunk { .. } => 12,
        Request::RestoreCommit => 13,
        Request::SaveRules => 14,
        Request::LoadRules => 15,
        Request::XcsSnapshotBegin { .. } => 16,
    }
}

#[test]
fn the_generator_makes_every_kind_of_request() {
    let mut rng = Xoshiro128::from_u64(5);
    let mut seen = [0u32; REQUEST_KINDS];
    for _ in 0..10_000 {
        if let Body::Request(request) = random_request(&mut rng) {
            seen[kind_index(&request)] += 1;
        }
    }
    assert!(
        seen.iter().all(|&n| n > 0),
        "requests made per kind: {seen:?}"
    );
}

/// `len` random bytes, a quarter of them `0x00`.
fn random_bytes(rng: &mut Xoshiro128, len: usize) -> Vec<u8> {
    (0..len)
        .map(|_| match rng.below(4) {
            0 => 0,
            _ => rng.below(256) as u8,
        })
        .collect()
}

/// The valid request frame `valid` as the fuzz loop's `kind` (below 65)
/// makes it: as it is, bit-flipped, truncated, duplicated, or run together
/// with the `next` frame.
fn mutated(
    kind: u32,
    mut valid: Vec<u8>,
    next: impl FnOnce(&mut Xoshiro128) -> Vec<u8>,
    rng: &mut Xoshiro128,
) -> Vec<u8> {
    let len = valid.len() as u32;
    match kind {
        // A valid request.
        0..=29 => valid,
        // Bit flips (the delimiter's too).
        30..=44 => {
            for _ in 0..=rng.below(3) {
                let bit = rng.below(len * 8) as usize;
                valid[bit / 8] ^= 1 << (bit % 8);
            }
            valid
        }
        // Truncated, delimited or not (then it runs into what follows).
        45..=54 => {
            valid.truncate(rng.below(len) as usize);
            if rng.below(2) == 0 {
                valid.push(0);
            }
            valid
        }
        // The frame twice, or a part of it repeated inside it.
        55..=59 => {
            if rng.below(2) == 0 {
                return valid.repeat(2);
            }
            let (a, b) = (rng.below(len), rng.below(len));
            let (from, to) = (a.min(b) as usize, a.max(b) as usize);
            let at = rng.below(len) as usize;
            [&valid[..at], &valid[from..to], &valid[at..]].concat()
        }
        // Two frames, the first delimited or not.
        _ => {
            if rng.below(2) == 0 {
                valid.pop();
            }
            valid.extend(next(rng));
            valid
        }
    }
}

#[test]
fn a_million_random_and_mutated_frames_cost_nothing_and_a_handshake_follows() {
    let mut rng = Xoshiro128::from_u64(0xF022);
    let mut hammered = Hammered::new(device(8));
    let hello = Request::Hello {
        version: PROTOCOL_VERSION,
    };
    hammered.send(&frame(rng.next_word() as u16, hello));
    // Rule bases as the device serialises them, to upload slightly damaged.
    let mut scratch = [0u8; lcs_nostd::protocol::SNAPSHOT_BYTES];
    let local = Hierarchy::<I16F16>::new(robot_params(), 8, Inputs::Needed, Wiring::Raw).unwrap();
    let rule_bases: Vec<Vec<u8>> = Node::ALL
        .iter()
        .map(|&node| {
            let len = local.snapshot_node(node, &mut scratch).unwrap();
            scratch[..len].to_vec()
        })
        .collect();

    let started = std::time::Instant::now();
    while hammered.frames < 1_000_000 {
        let kind = rng.below(100);
        let bytes = match kind {
            0..=64 => {
                let valid = frame(hammered.seq(&mut rng), random_request(&mut rng));
                let next = |rng: &mut _| frame(hammered.seq(rng), random_request(rng));
                mutated(kind, valid, next, &mut rng)
            }
            // A correct CRC around nonsense: a request tag (or beyond) and random fields.
            65..=79 => {
                let len = match rng.below(8) {
                    0 => rng.below(200),
                    _ => rng.below(12),
                } as usize;
                let mut body = random_bytes(&mut rng, len);
                body.insert(0, rng.below(16) as u8);
                frame(hammered.seq(&mut rng), Raw(&body))
            }
            // A node's rule base with a byte or two damaged (or none),
            // uploaded with a correct CRC, mostly to that node.
            80 if rng.below(4) == 0 => {
                let mut node = rng.below(NODES as u32) as u8;
                let mut bytes = rule_bases[usize::from(node)].clone();
                for _ in 0..rng.below(3) {
                    let at = rng.below(bytes.len() as u32) as usize;
                    bytes[at] = rng.below(256) as u8;
                }
                if rng.below(4) == 0 {
                    bytes.truncate(rng.below(bytes.len() as u32) as usize + 1);
                }
                if rng.below(4) == 0 {
                    node = rng.below(NODES as u32 + 1) as u8;
                }
                hammered.upload(node, &bytes);
                continue;
            }
            // Noise: mostly a few bytes, now and then a run past a frame.
            _ => {
                let len = match rng.below(50) {
                    0 => rng.below(3 * MAX_FRAME as u32),
                    _ => rng.below(8),
                } as usize;
                let mut bytes = random_bytes(&mut rng, len);
                if rng.below(4) != 0 {
                    bytes.push(0);
                }
                bytes
            }
        };
        hammered.send(&bytes);
    }
    // End whatever frame the noise left open.
    hammered.send(&[0]);
    eprintln!(
        "{} frames in {:.1?}: {:?}",
        hammered.frames,
        started.elapsed(),
        hammered.counts
    );
    // The run reached the deep states, not only the frame layer.
    for kind in [
        "hello",
        "trace",
        "snapshot",
        "restore committed",
        "other answer",
    ] {
        assert!(
            hammered.counts.get(kind).copied().unwrap_or(0) > 100,
            "{kind}: {:?}",
            hammered.counts
        );
    }

    // A fresh handshake on the same device, and the controller it then
    // configures runs step for step like a local one.
    let mut link = Link::new(InProcess::new(hammered.device));
    link.hello().unwrap();
    link.request(Request::Configure {
        seed: 9,
        params: robot_params(),
        inputs: Inputs::Needed,
        wiring: Wiring::Raw,
        xcs: XcsSetup::NONE,
    })
    .unwrap();
    let mut local = Hierarchy::new(robot_params(), 9, Inputs::Needed, Wiring::Raw).unwrap();
    lockstep(&mut link, &mut local, 100, 10);
}

/// A training of 100,000 cycles over a wire that drops, corrupts,
/// duplicates and delays 1% of the frames in each direction (4% in all)
/// makes the same moves and learns the same rules as over a clean wire: a
/// lost answer is resent, a repeated request replayed, not run twice. The
/// wall times of both go to stderr (`--nocapture`) for the figures in
/// docs/architecture.md; a unit test asserts nothing about time.
#[test]
fn a_training_over_a_lossy_wire_learns_what_it_learns_over_a_clean_one() {
    use host_sim::link::fault::{FaultInjector, FaultRates};
    use host_sim::train::robot::{TrainConfig, TrainMode};
    let mut config = TrainConfig::new(TrainMode::Modular, 100_000, 29);
    config.eval_steps = 1_000;
    let wire = |rates| FaultInjector::new(InProcess::new(device(0)), rates, rates, 29);
    let mut clean_wire = wire(FaultRates::default());
    let clean = train_timed(&mut clean_wire, &config);
    let mut lossy_wire = wire(FaultRates::all(0.01));
    let lossy = train_timed(&mut lossy_wire, &config);
    let report = fault_report((&clean, &clean_wire), (&lossy, &lossy_wire), 1_000);
    eprintln!("100,000 cycles in process: {report}");
    assert_eq!(clean.traces.len(), 100_000);
    assert!(lossy.traces == clean.traces, "the moves differ");
    assert!(lossy.rules == clean.rules, "the rules differ");
    assert_eq!(lossy.summary, clean.summary);
}
