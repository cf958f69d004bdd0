//! The firmware under QEMU as a link: [`Qemu`] (from `target_link::qemu`,
//! which holds the one QEMU command line, the launcher and the firmware's
//! paths) is a [`Transport`] over its UART0, and a `qemu` link builds the
//! firmware it needs with `cargo xtask build-firmware` when it is missing.

use crate::link::Transport;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;
pub use target_link::qemu::{
    firmware_elf, microbit_firmware_elf, repository, Qemu, QemuCommand, QemuError, QemuPty, Uart,
    CANNOT_RUN, DEFAULT_MACHINE, FIRMWARE_NUMERICS, MICROBIT,
};

/// `cargo xtask TASK` in the repository: the thumb builds and the QEMU
/// measurements are xtask tasks.
pub fn xtask(task: &str) -> Command {
    let mut command = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(repository()).args(["xtask", task]);
    command
}

/// The link firmware for `numeric`, built with `cargo xtask build-firmware` if it
/// is not there yet.
pub fn find_or_build_firmware(numeric: &str) -> Result<PathBuf, QemuError> {
    let path = firmware_elf(numeric);
    if path.exists() {
        return Ok(path);
    }
    if !FIRMWARE_NUMERICS.iter().any(|n| n.name() == numeric) {
        return Err(QemuError::Firmware {
            path,
            why: format!(
                "cargo xtask build-firmware makes link firmware for i16f16 and f32 only; \
                 build one with --features {numeric} and pass --firmware"
            ),
        });
    }
    eprintln!(
        "{} is missing: building it with cargo xtask build-firmware",
        path.display()
    );
    let built = xtask("build-firmware").stdout(Stdio::null()).status();
    match built {
        Ok(status) if status.success() && path.exists() => Ok(path),
        Ok(status) if status.success() => Err(QemuError::Firmware {
            path,
            why: "cargo xtask build-firmware succeeded but did not write it".into(),
        }),
        Ok(status) => Err(QemuError::Firmware {
            path,
            why: format!("cargo xtask build-firmware exited with {status}"),
        }),
        Err(e) => Err(QemuError::Firmware {
            path,
            why: e.to_string(),
        }),
    }
}

impl Transport for Qemu {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.uart().send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.uart().receive(buf, timeout)
    }
}
