//! The firmware under QEMU (`mps2-an386`, a Cortex-M4F), its UART0 on a
//! local TCP socket: a [`Transport`] that owns the emulator; or on a
//! pseudo-terminal ([`QemuPty`]), to test the serial transport.
//!
//! QEMU waits for the host to connect before it starts the firmware
//! (`server=on,wait=on`), so no byte is lost; its stdout carries the
//! firmware's semihosting output, the defmt log, which [`Qemu::start`] can
//! decode ([`crate::link::target_log`]) into a writer.

use crate::link::target_log::{spawn_printer, TargetLogError};
use crate::link::{Tcp, Transport};
use crate::numeric::Numeric;
use std::io::Write;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Why QEMU could not be started.
#[derive(Debug, thiserror::Error)]
pub enum QemuError {
    /// `qemu-system-arm` is not installed or did not start.
    #[error("cannot run qemu-system-arm (apt-get install qemu-system-arm): {0}")]
    Spawn(std::io::Error),
    /// The firmware ELF is not there and could not be built.
    #[error("{path}: no firmware ELF ({why})")]
    Firmware {
        /// The ELF looked for.
        path: PathBuf,
        /// What went wrong.
        why: String,
    },
    /// The firmware's defmt log cannot be decoded (no table in the ELF).
    #[error(transparent)]
    Log(#[from] TargetLogError),
    /// QEMU exited before its UART opened (a bad ELF, a taken port).
    #[error("QEMU exited with {status} before its UART on {address} opened")]
    Exited {
        /// The socket.
        address: String,
        /// QEMU's exit status.
        status: std::process::ExitStatus,
    },
    /// QEMU's UART socket never opened.
    #[error("QEMU's UART socket {address} did not open: {why}")]
    Socket {
        /// The socket.
        address: String,
        /// What went wrong.
        why: String,
    },
}

/// The repository root this binary was built in (the xtask and the thumb
/// builds live there).
pub fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `cargo xtask TASK` in the repository: the thumb builds and the QEMU
/// measurements are xtask tasks.
pub fn xtask(task: &str) -> Command {
    let mut command = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    command.current_dir(repository()).args(["xtask", task]);
    command
}

/// The types `cargo xtask build-firmware` builds link firmware for, so the only
/// ones a `qemu` link can boot without `--firmware`.
pub const FIRMWARE_NUMERICS: [Numeric; 2] = [Numeric::I16f16, Numeric::F32];

/// Where `cargo xtask build-firmware` puts the link firmware for strength type `numeric`.
pub fn firmware_elf(numeric: &str) -> PathBuf {
    repository()
        .join("target/thumb/elf")
        .join(format!("firmware-stub-{numeric}.elf"))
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

/// Where QEMU puts the firmware's UART0.
enum Uart {
    /// A TCP server on this local port, waiting for the host to connect.
    Socket(u16),
    /// A pseudo-terminal, named on QEMU's stderr.
    Pty,
}

/// Starts QEMU on `elf` with UART0 on `uart`, stdout piped when `log` (the
/// firmware's semihosting output), stderr piped. The one QEMU command line.
fn spawn(elf: &Path, uart: Uart, log: bool) -> Result<Child, QemuError> {
    let mut command = Command::new("qemu-system-arm");
    command
        .args(["-machine", "mps2-an386", "-nographic", "-monitor", "none"])
        .args(["-semihosting-config", "enable=on,target=native"]);
    match uart {
        Uart::Socket(port) => command
            .arg("-chardev")
            .arg(format!(
                "socket,id=uart0,host=127.0.0.1,port={port},server=on,wait=on,nodelay=on"
            ))
            .args(["-serial", "chardev:uart0"]),
        Uart::Pty => command.args(["-serial", "pty"]),
    };
    command
        .arg("-kernel")
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(if log { Stdio::piped() } else { Stdio::null() })
        .stderr(Stdio::piped())
        .spawn()
        .map_err(QemuError::Spawn)
}

/// QEMU running the firmware with its UART0 on a pseudo-terminal, as a
/// board's USB serial port appears: reach it with [`crate::link::Serial`]
/// at [`QemuPty::path`]. Killed when dropped.
///
/// QEMU checks for a reader on the pseudo-terminal once a second, so the
/// first answer after opening it can take up to a second; later ones do not.
pub struct QemuPty {
    child: Child,
    path: String,
}

impl QemuPty {
    /// Boots `elf` and reads the pseudo-terminal's name from QEMU's stdout
    /// (where the firmware's semihosting output follows, then dropped).
    pub fn start(elf: &Path) -> Result<Self, QemuError> {
        use std::io::{BufRead, Read};
        if !elf.exists() {
            return Err(QemuError::Firmware {
                path: elf.to_owned(),
                why: "not found".into(),
            });
        }
        let mut child = spawn(elf, Uart::Pty, true)?;
        if let Some(stderr) = child.stderr.take() {
            std::thread::spawn(move || forward_errors(stderr));
        }
        let mut stdout = std::io::BufReader::new(child.stdout.take().expect("stdout is piped"));
        // "char device redirected to /dev/pts/3 (label serial0)", bounded
        // so a QEMU that prints something else cannot hold this forever.
        let mut line = Vec::new();
        let read = (&mut stdout).take(256).read_until(b'\n', &mut line);
        let line = String::from_utf8_lossy(&line);
        let path = line
            .split_once("redirected to ")
            .and_then(|(_, rest)| rest.split_whitespace().next())
            .map(str::to_string);
        let (Ok(_), Some(path)) = (read, path) else {
            let _ = child.kill();
            let status = child.wait().map_err(QemuError::Spawn)?;
            return Err(QemuError::Exited {
                address: "a pseudo-terminal".into(),
                status,
            });
        };
        std::thread::spawn(move || std::io::copy(&mut stdout, &mut std::io::sink()));
        Ok(Self { child, path })
    }

    /// The pseudo-terminal, such as `/dev/pts/3`.
    pub fn path(&self) -> &str {
        &self.path
    }
}

impl Drop for QemuPty {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Passes QEMU's messages on to stderr, except its note that it waits for
/// the connection this module makes anyway.
fn forward_errors(stderr: impl std::io::Read) {
    use std::io::BufRead;
    for line in std::io::BufReader::new(stderr)
        .lines()
        .map_while(Result::ok)
    {
        if !line.contains("QEMU waiting for connection") {
            eprintln!("{line}");
        }
    }
}

/// A running QEMU with the firmware; killed when dropped.
pub struct Qemu {
    child: Child,
    uart: Tcp,
    log: Option<JoinHandle<std::io::Result<()>>>,
    errors: Option<JoinHandle<()>>,
}

impl Qemu {
    /// Boots `elf` and connects to its UART0. With `log`, the firmware's
    /// defmt log is decoded into it as `target: ` lines (all of them are
    /// written by the time the `Qemu` is dropped); otherwise it is dropped.
    pub fn start(elf: &Path, log: Option<Box<dyn Write + Send>>) -> Result<Self, QemuError> {
        if !elf.exists() {
            return Err(QemuError::Firmware {
                path: elf.to_owned(),
                why: "not found".into(),
            });
        }
        // The port is free when probed but QEMU binds it later; if another
        // process took it meanwhile, QEMU exits and a new port is tried.
        let mut attempt = 0;
        let (mut qemu, errors) = loop {
            attempt += 1;
            let port = TcpListener::bind("127.0.0.1:0")
                .and_then(|probe| probe.local_addr())
                .map_err(QemuError::Spawn)?
                .port();
            let mut child = spawn(elf, Uart::Socket(port), log.is_some())?;
            let errors = child
                .stderr
                .take()
                .map(|stderr| std::thread::spawn(move || forward_errors(stderr)));
            match Self::connect(child, &format!("127.0.0.1:{port}")) {
                Ok(qemu) => break (qemu, errors),
                Err(QemuError::Exited { .. }) if attempt < 3 => continue,
                Err(e) => return Err(e),
            }
        };
        qemu.errors = errors;
        if let (Some(sink), Some(stdout)) = (log, qemu.child.stdout.take()) {
            qemu.log = Some(spawn_printer(stdout, elf, sink)?);
        }
        Ok(qemu)
    }

    /// Waits for QEMU's UART socket to open.
    fn connect(mut child: Child, address: &str) -> Result<Self, QemuError> {
        let deadline = Instant::now() + Duration::from_secs(10);
        let uart = loop {
            let socket = |why: String| QemuError::Socket {
                address: address.to_string(),
                why,
            };
            if let Ok(Some(status)) = child.try_wait() {
                return Err(QemuError::Exited {
                    address: address.to_string(),
                    status,
                });
            }
            match Tcp::connect(address, Duration::from_millis(200)) {
                Ok(uart) => break uart,
                Err(_) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(50))
                }
                Err(e) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(socket(e.to_string()));
                }
            }
        };
        Ok(Self {
            child,
            uart,
            log: None,
            errors: None,
        })
    }

    /// The emulator process (to kill it in a test).
    pub fn process(&mut self) -> &mut Child {
        &mut self.child
    }
}

impl Transport for Qemu {
    fn send(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        self.uart.send(bytes)
    }

    fn receive(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        self.uart.receive(buf, timeout)
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        // QEMU is gone, so its stdout and stderr end and the threads finish.
        if let Some(log) = self.log.take() {
            let _ = log.join();
        }
        if let Some(errors) = self.errors.take() {
            let _ = errors.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_firmware_is_a_clear_error() {
        let error = Qemu::start(Path::new("/nonexistent/firmware.elf"), None)
            .err()
            .unwrap();
        assert!(matches!(error, QemuError::Firmware { .. }), "{error}");
        assert!(error.to_string().contains("/nonexistent/firmware.elf"));
    }
}
