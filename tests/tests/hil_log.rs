//! Host in the loop: the link firmware's defmt log, read from QEMU's stdout
//! (semihosting) and decoded with the firmware's ELF by
//! `host_sim::link::target_log`.
//!
//! Like `hil.rs`, these tests need `qemu-system-arm` and the ELFs that
//! `scripts/thumb-build` writes to `target/thumb/elf/`; `scripts/test-all`
//! runs them with `--ignored`.

use host_sim::link::LinkError;
use integration_tests::{boot_firmware, LogSink as Sink};
use lcs_nostd::protocol::{ProtocolError, Request};
use std::time::{Duration, Instant};

/// Boots the link firmware for `numeric`, opens a session, gets one request
/// refused, and returns the decoded log.
fn session_log(numeric: &str) -> String {
    let sink = Sink::default();
    let (mut link, _) = boot_firmware(numeric, Some(Box::new(sink.clone())));
    // No snapshot begun: the device refuses the chunk.
    let refused = link.request(Request::SnapshotChunk { index: 0 });
    assert!(
        matches!(refused, Err(LinkError::Refused(ProtocolError::Transfer))),
        "{refused:?}"
    );
    // The firmware logs before it replies, but the line comes through
    // QEMU's stdout pipe and the printer thread: wait for it.
    let deadline = Instant::now() + Duration::from_secs(10);
    while !sink.text().contains("refused") && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    // Dropping the link stops QEMU and waits for the rest of the log.
    drop(link);
    sink.text()
}

fn check(numeric: &str) {
    let log = session_log(numeric);
    let lines: Vec<&str> = log.lines().collect();
    assert!(
        lines.iter().all(|line| line.starts_with("target: ")),
        "{log}"
    );
    // The first line that contains `text`, else a panic naming `what`.
    let first = |text: &str, what: &str| {
        *lines
            .iter()
            .find(|line| line.contains(text))
            .unwrap_or_else(|| panic!("no {what} in:\n{log}"))
    };
    let boot = first("boot:", "boot line");
    assert!(
        boot.starts_with("target: INFO  boot: firmware-stub"),
        "{boot}"
    );
    assert!(boot.contains(numeric), "{boot}");
    assert!(
        boot.contains("classifiers per node [32, 32, 32, 32, 32]"),
        "{boot}"
    );
    assert!(boot.contains("main.rs:"), "location: {boot}");
    // The RAM flash of mps2-an386 is empty at every boot.
    let flash = first("flash:", "flash line");
    assert!(
        flash.starts_with("target: INFO  flash: no saved rules, fresh ones"),
        "{flash}"
    );
    assert!(
        lines
            .iter()
            .any(|line| line.starts_with("target: INFO  session open: seq 0")),
        "{log}"
    );
    let refused = first("refused", "refusal");
    assert!(
        refused.starts_with("target: WARN  refused seq 1: Transfer"),
        "{refused}"
    );
    assert!(refused.contains("refusal 1 since boot"), "{refused}");
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_link_firmware_logs_boot_and_session_events_i16f16() {
    check("i16f16");
}

#[test]
#[ignore = "needs QEMU and the firmware: scripts/test-all runs it"]
fn the_link_firmware_logs_boot_and_session_events_f32() {
    check("f32");
}
