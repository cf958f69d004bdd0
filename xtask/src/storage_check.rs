//! `storage-check`: the rule store on a board's flash, under QEMU. The
//! `storage-check` program (firmware-stub/src/bin/storage-check.rs) saves
//! and loads a device's rules, wraps the store's region and cuts the power
//! at every step of a save; on `microbit` it runs on the nRF51's NVMC,
//! which QEMU emulates, and on `mps2-an386` on the RAM flash.

use crate::error::{bail, Result};
use std::time::Duration;
use target_link::firmware::{Build, DEFAULT_BOARD, M0, M4F, MICROBIT};
use target_link::run;
use target_link::toolchain::Toolchain;
use target_link::Numeric;

/// How long one run may take (a few seconds on an idle machine).
const TIMEOUT: Duration = Duration::from_secs(300);

/// The line a passing run ends with.
const OK: &str = "storage check ok: ";

/// Builds and runs the check on the micro:bit (NVMC) and on mps2-an386
/// (RAM flash); fails unless both exit with success and report `OK`.
pub fn check() -> Result<i32> {
    let toolchain = Toolchain::detect()?;
    for (target, board) in [(M0, MICROBIT), (M4F, DEFAULT_BOARD)] {
        let build = Build {
            board,
            quiet: true,
            ..Build::release_bin(target, "storage-check", Numeric::I16f16)
        };
        build.run(&toolchain, &[])?;
        let qemu = run::for_elf(&build.elf("storage-check"))?;
        let (status, output) = run::output(&qemu, TIMEOUT)?;
        let report = output.lines().find(|line| line.starts_with(OK));
        match (status.success(), report) {
            (true, Some(report)) => println!("{target} on {}: {report}", qemu.machine),
            _ => bail!(
                "storage check, {target} on {}: QEMU exited with {status}; the firmware printed:\n{output}",
                qemu.machine
            ),
        }
    }
    println!("storage check ok");
    Ok(0)
}
