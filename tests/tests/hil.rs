//! Host in the loop: the firmware on a Cortex-M4 under QEMU (`mps2-an386`),
//! reached through its UART on a TCP socket.
//!
//! These tests need `qemu-system-arm` and the firmware ELFs that
//! `scripts/thumb-build` writes to `target/thumb/elf/`; `scripts/test-all`
//! builds them and runs these tests with `--ignored`. A missing piece fails
//! the test with a message saying what to build or install.

use host_sim::link::qemu::{firmware_elf, microbit_firmware_elf, MICROBIT};
use host_sim::link::{InProcess, Link, LinkError, Transport};
use host_sim::train::robot::robot_params;
use integration_tests::{
    boot_elf, boot_firmware, check_faults, fault_report, faults, frame, percepts, rewards_of,
    trace_of, train_timed, LogSink, Wire,
};
use lcs_nostd::protocol::{
    Device, DeviceInfo, Envelope, ProtocolError, Request, Response, PROTOCOL_VERSION,
};
use lcs_nostd::robot::{Direction, Inputs, Node, Percept, Plan, Wiring};
use lcs_nostd::{Brigade, Params, Strength, Xoshiro128, I16F16};
use std::time::{Duration, Instant};

/// A running QEMU with the firmware and an open session; killed on drop.
struct Qemu {
    link: Link<host_sim::link::qemu::Qemu>,
}

impl Qemu {
    fn start(numeric: &str) -> Self {
        Self::checked(boot_firmware(numeric, None), numeric)
    }

    /// The Cortex-M0 build on QEMU's micro:bit (16 KiB RAM), its log into `log`.
    fn start_microbit(log: &LogSink) -> Self {
        let booted = boot_elf(
            &microbit_firmware_elf(),
            MICROBIT,
            Some(Box::new(log.clone())),
        );
        Self::checked(booted, "i16f16")
    }

    fn checked(
        (link, info): (Link<host_sim::link::qemu::Qemu>, DeviceInfo),
        numeric: &str,
    ) -> Self {
        assert_eq!(info.numeric.as_str(), numeric);
        assert_eq!(
            info.capacities.map(usize::from),
            lcs_nostd::robot::CAPACITIES
        );
        Self { link }
    }
}

/// The same cycles on the firmware and in process: identical traces, then
/// identical rule bases.
fn lockstep<S: Strength>(qemu: &mut Qemu, numeric: &str, cycles: usize) {
    lockstep_on::<S>(qemu, numeric, cycles, None);
}

/// [`lockstep`] on a controller configured with `params` (the robot's,
/// by a `Reset`, for `None`).
fn lockstep_on<S: Strength>(qemu: &mut Qemu, numeric: &str, cycles: usize, params: Option<Params>) {
    let device: Device<S> = Device::new(robot_params(), 1, "in-process").unwrap();
    let mut local = Link::new(InProcess::new(device));
    local.hello().unwrap();
    let mut next = percepts(21);
    for link in [&mut qemu.link as &mut dyn Requester, &mut local] {
        let start = match params {
            Some(params) => Request::Configure {
                seed: 7,
                params,
                inputs: Inputs::Needed,
                wiring: Wiring::Raw,
                xcs: lcs_nostd::robot::XcsSetup::NONE,
            },
            None => Request::Reset { seed: 7 },
        };
        assert_eq!(link.call(start), Response::Done, "{numeric}: configured");
        link.call(Request::SetPlan(Plan::learning(&Node::ALL)));
    }
    for cycle in 0..cycles {
        let percept = next();
        let remote = trace_of(qemu.link.request(Request::Step(percept)).unwrap());
        let here = trace_of(local.request(Request::Step(percept)).unwrap());
        assert_eq!(remote, here, "{numeric}: cycle {cycle}");
        let settle = Request::Settle {
            rewards: rewards_of(&here, &percept),
        };
        qemu.link.request(settle.clone()).unwrap();
        local.request(settle).unwrap();
        if cycle % 7 == 6 {
            qemu.link.request(Request::EndEpisode).unwrap();
            local.request(Request::EndEpisode).unwrap();
        }
    }
    for node in Node::ALL {
        assert_eq!(
            qemu.link.download(node).unwrap(),
            local.download(node).unwrap(),
            "{numeric}: {node:?}"
        );
    }
    // Later Resets take the parameters configured last: the robot's again.
    if params.is_some() {
        let robot = Request::Configure {
            seed: 1,
            params: robot_params(),
            inputs: Inputs::Needed,
            wiring: Wiring::Raw,
            xcs: lcs_nostd::robot::XcsSetup::NONE,
        };
        assert_eq!(qemu.link.request(robot).unwrap(), Response::Done);
    }
}

/// Lets both links be driven by one loop.
trait Requester {
    fn call(&mut self, request: Request) -> Response;
}

impl<T: Transport> Requester for Link<T> {
    fn call(&mut self, request: Request) -> Response {
        self.request(request).unwrap()
    }
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn firmware_matches_in_process_i16f16() {
    lockstep::<I16F16>(&mut Qemu::start("i16f16"), "i16f16", 5000);
}

/// The whole hierarchy on a Cortex-M0 with 16 KiB of RAM: learning in
/// rules saved to the nRF51's flash and loaded back, learning in
/// lockstep, restored rules, every fault; then at least a tenth of its
/// stack was never touched (the firmware reports its high-water mark).
#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_cortex_m0_on_the_microbit_matches_in_process_with_stack_to_spare() {
    let log = LogSink::default();
    let mut qemu = Qemu::start_microbit(&log);
    // First, while the flash holds no copy (learning saves by itself).
    saved_rules_load_back(&mut qemu);
    lockstep::<I16F16>(&mut qemu, "i16f16", 5000);
    let across_cycles = Params {
        brigade: Brigade::Bid,
        memory: true,
        ..robot_params()
    };
    lockstep_on::<I16F16>(&mut qemu, "i16f16", 2000, Some(across_cycles));
    restored_rules_behave_the_same(&mut qemu);
    every_fault_is_answered_and_the_state_kept(&mut qemu);
    qemu.link.hello().unwrap();
    drop(qemu);
    let log = log.text();
    let (used, size) = log
        .lines()
        .rev()
        .find_map(stack_used)
        .unwrap_or_else(|| panic!("no stack report in the log:\n{log}"));
    eprintln!("micro:bit link firmware: stack used {used} of {size} bytes");
    assert!(
        used * 10 <= size * 9,
        "stack used {used} of {size} bytes: less than a tenth left"
    );
}

/// `(used, size)` from the link firmware's session line "... stack used
/// so far U of S bytes".
fn stack_used(line: &str) -> Option<(usize, usize)> {
    let rest = line.split("stack used so far ").nth(1)?;
    let mut words = rest.split_whitespace();
    let used = words.next()?.parse().ok()?;
    let size = words.nth(1)?.parse().ok()?;
    Some((used, size))
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn firmware_matches_in_process_f32() {
    lockstep::<f32>(&mut Qemu::start("f32"), "f32", 5000);
}

/// The credit paths across cycles: Holland's brigade, paying the bid to the
/// posters of every message matched, and the coordinators' own previous
/// posts on their lists, on both numeric types.
#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_brigade_across_cycles_matches_in_process() {
    let params = Params {
        brigade: Brigade::Bid,
        memory: true,
        ..robot_params()
    };
    lockstep_on::<I16F16>(&mut Qemu::start("i16f16"), "i16f16", 3000, Some(params));
    lockstep_on::<f32>(&mut Qemu::start("f32"), "f32", 3000, Some(params));
    let earned = Params {
        memory: true,
        ..robot_params()
    };
    lockstep_on::<I16F16>(&mut Qemu::start("i16f16"), "i16f16", 3000, Some(earned));
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_firmware_answers_every_fault_and_keeps_its_state() {
    every_fault_is_answered_and_the_state_kept(&mut Qemu::start("i16f16"));
}

/// The fault table, then random frames, on a session just opened.
fn every_fault_is_answered_and_the_state_kept(qemu: &mut Qemu) {
    // A late reply of the link client's last exchange is not one of these.
    let late = qemu.link.drain(Duration::from_millis(500));
    if late > 0 {
        eprintln!("dropped {late} late bytes before the fault table");
    }
    // A session opened afresh with sequence 0; continue by hand from 1.
    let hello = frame(
        0,
        Request::Hello {
            version: PROTOCOL_VERSION,
        },
    );
    assert_eq!(qemu.link.exchange(&hello, 1).len(), 1);
    let step = |seq| {
        frame(
            seq,
            Request::Step(Percept {
                object: Direction::E,
                lair: Direction::SW,
                obstacles: 0x81,
                emergency: false,
                lost: false,
            }),
        )
    };
    // A frozen system that matches nothing acts at random: reseed before each
    // step so that the same state gives the same trace.
    let reseed = |seq| frame(seq, Request::Reseed { seed: 7 });
    assert_eq!(qemu.link.exchange(&reseed(1), 1).len(), 1);
    let first = qemu.link.exchange(&step(2), 1);
    assert_eq!(first.len(), 1, "no reply to the first step");
    let good = step(4);
    check_faults(&mut qemu.link, faults(3, &good, reseed(1)));
    // State intact: the same step answers as before the faults.
    assert_eq!(qemu.link.exchange(&reseed(3), 1).len(), 1);
    let again = qemu.link.exchange(&good, 1);
    match (&first[0], &again[0]) {
        (
            Ok(Envelope {
                body: Response::Trace(a),
                ..
            }),
            Ok(Envelope {
                seq: 4,
                body: Response::Trace(b),
            }),
        ) => {
            assert_eq!(a, b)
        }
        other => panic!("{other:?}"),
    }

    // Random frames: each gets one well-formed reply.
    let mut rng = Xoshiro128::from_u64(3);
    let frames = 2000;
    let mut batch = Vec::new();
    let mut replies = 0;
    for i in 0..frames {
        let len = rng.below(60) as usize;
        batch.extend((0..len).map(|_| 1 + rng.below(255) as u8));
        batch.push(0);
        if i % 50 == 49 {
            let got = qemu.link.exchange(&batch, 50);
            assert!(got.iter().all(|r| r.is_ok()), "{got:?}");
            replies += got.len();
            batch.clear();
        }
    }
    assert_eq!(replies, frames);
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn rules_restored_into_the_firmware_behave_the_same_and_a_corrupt_upload_is_refused() {
    restored_rules_behave_the_same(&mut Qemu::start("i16f16"));
}

/// Rules trained in process, uploaded, answer as in process; a corrupt
/// upload is refused and the old rules stay.
fn restored_rules_behave_the_same(qemu: &mut Qemu) {
    // Train in process.
    let device: Device<I16F16> = Device::new(robot_params(), 1, "in-process").unwrap();
    let mut local = Link::new(InProcess::new(device));
    local.hello().unwrap();
    local
        .request(Request::SetPlan(Plan::learning(&Node::ALL)))
        .unwrap();
    let mut next = percepts(5);
    for _ in 0..1500 {
        let p = next();
        let t = trace_of(local.request(Request::Step(p)).unwrap());
        local
            .request(Request::Settle {
                rewards: rewards_of(&t, &p),
            })
            .unwrap();
    }
    for node in Node::ALL {
        let bytes = local.download(node).unwrap();
        qemu.link.upload(node, &bytes).unwrap();
        assert_eq!(qemu.link.download(node).unwrap(), bytes);
    }
    for link in [&mut qemu.link as &mut dyn Requester, &mut local] {
        link.call(Request::SetPlan(Plan::FROZEN));
        link.call(Request::Reseed { seed: 9 });
    }
    for _ in 0..300 {
        let p = next();
        let a = trace_of(qemu.link.request(Request::Step(p)).unwrap());
        let b = trace_of(local.request(Request::Step(p)).unwrap());
        assert_eq!(a, b);
    }
    let before = qemu.link.download(Node::Avoid).unwrap();
    let mut bad = local.download(Node::Avoid).unwrap();
    let crc = lcs_nostd::protocol::crc32(&bad);
    bad[3] ^= 0x10;
    let refused = qemu.link.upload_announcing(Node::Avoid, &bad, crc);
    assert!(
        matches!(refused, Err(LinkError::Refused(ProtocolError::Checksum))),
        "{refused:?}"
    );
    assert_eq!(qemu.link.download(Node::Avoid).unwrap(), before);
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_firmware_saves_its_rules_to_its_flash_and_loads_them_back() {
    // On mps2-an386 the flash is RAM: it lasts the boot, which is enough
    // to run the store's code on the target.
    saved_rules_load_back(&mut Qemu::start("i16f16"));
}

/// A fresh boot holds no copy; learned rules saved, changed, reset and
/// loaded back are the saved ones, node for node.
fn saved_rules_load_back(qemu: &mut Qemu) {
    qemu.link.hello().unwrap();
    qemu.link.request(Request::Reset { seed: 1 }).unwrap();
    assert!(!qemu.link.load_rules().unwrap(), "a fresh boot has no copy");
    let learn = |link: &mut Link<host_sim::link::qemu::Qemu>, seed, cycles| {
        link.request(Request::SetPlan(Plan::learning(&Node::ALL)))
            .unwrap();
        let mut next = percepts(seed);
        for _ in 0..cycles {
            let p = next();
            let t = trace_of(link.request(Request::Step(p)).unwrap());
            let rewards = rewards_of(&t, &p);
            link.request(Request::Settle { rewards }).unwrap();
        }
    };
    learn(&mut qemu.link, 31, 600);
    qemu.link.save_rules().unwrap();
    let saved: Vec<Vec<u8>> = Node::ALL
        .iter()
        .map(|&node| qemu.link.download(node).unwrap())
        .collect();
    learn(&mut qemu.link, 32, 300);
    qemu.link.request(Request::Reset { seed: 3 }).unwrap();
    assert_ne!(qemu.link.download(Node::Chase).unwrap(), saved[0]);
    assert!(qemu.link.load_rules().unwrap());
    for (node, bytes) in Node::ALL.iter().zip(&saved) {
        assert_eq!(&qemu.link.download(*node).unwrap(), bytes, "{node:?}");
    }
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn a_killed_qemu_is_reported_within_the_timeout() {
    let mut qemu = Qemu::start("i16f16");
    qemu.link.timeout = Duration::from_millis(500);
    qemu.link.request(Request::Stats).unwrap();
    let process = qemu.link.transport().process();
    process.kill().unwrap();
    process.wait().unwrap();
    let started = Instant::now();
    let error = qemu.link.request(Request::Stats).unwrap_err();
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "took {:?}",
        started.elapsed()
    );
    assert!(
        matches!(error, LinkError::Io(_) | LinkError::Timeout { .. }),
        "{error}"
    );
}

/// `config` trained on the firmware `firmware(numeric)` under QEMU and in
/// process, for both numeric types the firmware is built with: the same
/// moves, figures and rules.
fn trains_alike(
    config: &host_sim::train::robot::TrainConfig,
    firmware: fn(&str) -> std::path::PathBuf,
) {
    use host_sim::link::LinkSpec;
    use host_sim::session::{summary, train_with, Target};
    let run = |numeric, link| {
        let target = Target {
            firmware: (link == LinkSpec::Qemu).then(|| firmware(numeric)),
            link,
        };
        let numeric = match numeric {
            "f32" => host_sim::numeric::Numeric::F32,
            _ => host_sim::numeric::Numeric::I16f16,
        };
        let mut actions = Vec::new();
        let outcome = train_with(numeric, config, robot_params(), &target, |seen| {
            actions.push(seen.trace.action)
        })
        .unwrap_or_else(|e| panic!("{e}"));
        (
            summary(config.mode, numeric, config, &outcome),
            outcome.rules,
            actions,
        )
    };
    for numeric in ["i16f16", "f32"] {
        let (remote, remote_rules, remote_actions) = run(numeric, LinkSpec::Qemu);
        let (local, local_rules, local_actions) = run(numeric, LinkSpec::InProcess);
        assert_eq!(remote_actions.len() as u64, config.steps);
        assert!(
            remote_actions == local_actions,
            "{numeric}: the moves differ"
        );
        assert_eq!(remote, local, "{numeric}");
        assert!(remote_rules == local_rules, "{numeric}: the rules differ");
    }
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn training_over_qemu_gives_the_in_process_results() {
    use host_sim::train::robot::{TrainConfig, TrainMode};
    let mut config = TrainConfig::new(TrainMode::Modular, 3_000, 4);
    config.eval_steps = 2_000;
    trains_alike(&config, firmware_elf);
}

/// XCS nodes on the firmware built with them: modular shaping with XCS at
/// `AVOID` and `FINAL` (single-step, from verdicts), then every node on XCS
/// from episode outcomes alone (multi-step), 6,000 and 3,000 cycles, both
/// numeric types; their populations come back over the link in every
/// phase's frozen copy, so the rules files compare them too.
#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn xcs_nodes_trained_over_qemu_give_the_in_process_results() {
    use host_sim::link::qemu::xcs_firmware_elf;
    use host_sim::train::robot::{Feedback, TrainConfig, TrainMode};
    use lcs_nostd::robot::NodeSet;
    let mut config = TrainConfig::new(TrainMode::Modular, 6_000, 4);
    config.eval_steps = 2_000;
    config.xcs.nodes = NodeSet::of(&[Node::Avoid, Node::Final]);
    config.shaping.threshold = 1.0;
    trains_alike(&config, xcs_firmware_elf);
    let mut config = TrainConfig::new(TrainMode::Holistic, 3_000, 5);
    config.eval_steps = 2_000;
    config.xcs.nodes = NodeSet::of(&Node::ALL);
    config.reward_at = Feedback::EpisodeEnd;
    trains_alike(&config, xcs_firmware_elf);
}

#[test]
#[ignore = "needs QEMU: scripts/test-all runs it"]
fn a_firmware_that_does_not_boot_is_a_clear_error() {
    // QEMU boots anything as a raw image; the host learns of a bad one when
    // QEMU drops the link or nothing answers.
    let bogus = std::env::temp_dir().join(format!("not-firmware-{}.elf", std::process::id()));
    std::fs::write(&bogus, b"not an ELF").unwrap();
    let qemu = host_sim::link::qemu::Qemu::start(&bogus, None).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_file(&bogus).unwrap();
    let mut link = Link::new(qemu);
    link.timeout = Duration::from_millis(300);
    let started = Instant::now();
    let error = link.hello().unwrap_err();
    assert!(
        matches!(error, LinkError::Io(_) | LinkError::Timeout { .. }),
        "{error}"
    );
    assert!(started.elapsed() < Duration::from_secs(3));
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_serial_transport_trains_over_a_pseudo_terminal() {
    use host_sim::link::{LinkSpec, Serial};
    use host_sim::session::{summary, train_with, Target};
    use host_sim::train::robot::{TrainConfig, TrainMode};
    let qemu = host_sim::link::qemu::QemuPty::start(&firmware_elf("i16f16"))
        .unwrap_or_else(|e| panic!("{e}"));
    let spec: LinkSpec = format!("serial:{}@115200", qemu.path()).parse().unwrap();
    // After the first answer, a round trip over the tty takes no timeout.
    let mut link = Link::new(Serial::open(qemu.path(), 115_200).unwrap());
    link.hello().unwrap();
    let mut round_trips: Vec<Duration> = (0..20)
        .map(|_| {
            let started = Instant::now();
            link.request(Request::Stats).unwrap();
            started.elapsed()
        })
        .collect();
    round_trips.sort();
    assert!(
        round_trips[10] < Duration::from_millis(50),
        "{round_trips:?}"
    );
    drop(link);
    let mut config = TrainConfig::new(TrainMode::Modular, 2_000, 4);
    config.eval_steps = 500;
    let numeric = host_sim::numeric::Numeric::I16f16;
    let run = |link| {
        let target = Target {
            firmware: None,
            link,
        };
        let outcome = train_with(numeric, &config, robot_params(), &target, |_| {})
            .unwrap_or_else(|e| panic!("{e}"));
        (
            summary(config.mode, numeric, &config, &outcome),
            outcome.rules,
        )
    };
    let (remote, remote_rules) = run(spec);
    let (local, local_rules) = run(LinkSpec::InProcess);
    assert_eq!(remote, local);
    assert!(remote_rules == local_rules, "the rules differ");
}

/// A training of 5,000 cycles over QEMU's UART through a wire that drops,
/// corrupts, duplicates and delays 1% of the frames in each direction
/// makes the moves and learns the rules of a clean training in process.
/// The wall times of a clean and the lossy run on QEMU go to stderr
/// (`--nocapture`) for docs/architecture.md; nothing is asserted about them.
#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn a_training_over_a_lossy_uart_learns_what_it_learns_over_a_clean_one() {
    use host_sim::link::fault::{FaultInjector, FaultRates};
    use host_sim::train::robot::{TrainConfig, TrainMode};
    let mut config = TrainConfig::new(TrainMode::Modular, 5_000, 4);
    config.eval_steps = 500;
    let qemu = || {
        host_sim::link::qemu::Qemu::start(&firmware_elf("i16f16"), None)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let device: Device<I16F16> = Device::new(robot_params(), 0, "in-process").unwrap();
    let local = train_timed(InProcess::new(device), &config);
    let none = FaultRates::default();
    let mut clean_wire = FaultInjector::new(qemu(), none, none, 5);
    let clean = train_timed(&mut clean_wire, &config);
    let rates = FaultRates::all(0.01);
    let mut wire = FaultInjector::new(qemu(), rates, rates, 5);
    let lossy = train_timed(&mut wire, &config);
    let report = fault_report((&clean, &clean_wire), (&lossy, &wire), 20);
    eprintln!("5,000 cycles on QEMU: {report}");
    assert_eq!(local.traces.len(), 5_000);
    for (name, run) in [("clean", clean), ("lossy", lossy)] {
        assert!(run.traces == local.traces, "{name}: the moves differ");
        assert!(run.rules == local.rules, "{name}: the rules differ");
        assert_eq!(run.summary, local.summary, "{name}");
    }
}

/// Random bytes (zeros among them, so some make frames), then a `Hello`:
/// the handshake succeeds and the session works, on `machine`.
fn garbage_then_handshake(elf: &std::path::Path, machine: &str) {
    let qemu =
        host_sim::link::qemu::Qemu::start_on(elf, machine, None).unwrap_or_else(|e| panic!("{e}"));
    let mut link = Link::new(qemu);
    let mut rng = Xoshiro128::from_u64(29);
    for _ in 0..8 {
        let len = 1 + rng.below(500) as usize;
        let garbage: Vec<u8> = (0..len).map(|_| rng.next_word() as u8).collect();
        link.transport().send(&garbage).unwrap();
    }
    let info = link.hello().unwrap_or_else(|e| panic!("{machine}: {e}"));
    assert_eq!(info.version, PROTOCOL_VERSION);
    link.request(Request::Reset { seed: 2 }).unwrap();
    link.request(Request::SetPlan(Plan::learning(&Node::ALL)))
        .unwrap();
    let mut next = percepts(8);
    for _ in 0..50 {
        let p = next();
        let t = trace_of(link.request(Request::Step(p)).unwrap());
        let rewards = rewards_of(&t, &p);
        assert_eq!(
            link.request(Request::Settle { rewards }).unwrap(),
            Response::Done
        );
    }
    match link.request(Request::Stats).unwrap() {
        Response::Stats { nodes: stats, .. } => {
            assert!(stats.values().iter().all(|s| s.steps == 50), "{stats:?}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn garbage_then_a_handshake_opens_a_working_session_on_the_cortex_m4f() {
    garbage_then_handshake(
        &firmware_elf("i16f16"),
        host_sim::link::qemu::DEFAULT_MACHINE,
    );
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn garbage_then_a_handshake_opens_a_working_session_on_the_cortex_m0() {
    garbage_then_handshake(&microbit_firmware_elf(), MICROBIT);
}
