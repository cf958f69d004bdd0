//! The firmware under QEMU as a link: [`Qemu`] (from `target_link::qemu`,
//! which holds the one QEMU command line, the launcher and the firmware's
//! paths) is a [`Transport`] over its UART0, and a `qemu` link builds the
//! firmware it needs as `cargo xtask build-firmware` does
//! (`target_link::firmware::build_all`) when it is missing.

use crate::link::Transport;
use std::path::PathBuf;
use std::time::Duration;
use target_link::firmware::build_all;
pub use target_link::qemu::{
    firmware_elf, microbit_firmware_elf, repository, xcs_firmware_elf, Qemu, QemuCommand,
    QemuError, QemuPty, Uart, CANNOT_RUN, DEFAULT_MACHINE, FIRMWARE_NUMERICS, MICROBIT,
};
use target_link::toolchain::Toolchain;

/// The link firmware for `numeric`, with XCS nodes when `xcs`, built with
/// every thumb build (as `cargo xtask build-firmware`) if it is not there
/// yet.
pub fn find_or_build_firmware(numeric: &str, xcs: bool) -> Result<PathBuf, QemuError> {
    let path = if xcs {
        xcs_firmware_elf(numeric)
    } else {
        firmware_elf(numeric)
    };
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
        "{} is missing: building it as cargo xtask build-firmware does",
        path.display()
    );
    let firmware = |why: String| QemuError::Firmware {
        path: path.clone(),
        why,
    };
    // The cargo commands are not echoed: cargo's own output on stderr
    // shows the builds.
    Toolchain::detect()
        .and_then(|toolchain| build_all(&toolchain, &mut |_| {}))
        .map_err(|e| firmware(e.to_string()))?;
    if !path.exists() {
        return Err(firmware(
            "the thumb builds succeeded but did not write it".into(),
        ));
    }
    Ok(path)
}

impl Transport for Qemu {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.uart().send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.uart().receive(buf, timeout)
    }
}
