//! The firmware under QEMU: the one `qemu-system-arm` command line
//! ([`QemuCommand`]) that host-sim's links and every `cargo xtask` task
//! boot firmware with, the emulator with its UART0 on a local TCP socket
//! ([`Qemu`]) or on a pseudo-terminal ([`QemuPty`]), and where `cargo
//! xtask build-firmware` puts the firmware.
//!
//! QEMU waits for the host to connect before it starts the firmware
//! (`server=on,wait=on`), so no byte is lost; its stdout carries the
//! firmware's semihosting output, the defmt log, which [`Qemu::start`] can
//! decode (`crate::log`) into a writer. `Qemu` comes with the feature `log`,
//! since it is the launcher that shows that log.

#[cfg(feature = "log")]
use crate::log::{spawn_printer, TargetLogError};
use crate::numeric::Numeric;
use std::ffi::OsString;
use std::net::{TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;
#[cfg(feature = "log")]
use std::{io::Write, net::TcpListener, thread::JoinHandle, time::Instant};

/// Why QEMU could not be started.
#[derive(Debug, thiserror::Error)]
pub enum QemuError {
    /// `qemu-system-arm` is not installed or did not start.
    #[error("{CANNOT_RUN}: {0}", CANNOT_RUN = CANNOT_RUN)]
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
    #[cfg(feature = "log")]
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

/// The repository root this library was built in (the xtask and the thumb
/// builds live there).
pub fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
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

/// Where `cargo xtask build-firmware` puts the link firmware for strength
/// type `numeric` whose hierarchy may run XCS nodes (the feature `xcs`,
/// for the default board: its statics take half a megabyte).
pub fn xcs_firmware_elf(numeric: &str) -> PathBuf {
    repository()
        .join("target/thumb/elf")
        .join(format!("firmware-stub-{numeric}-xcs.elf"))
}

/// QEMU's BBC micro:bit (nRF51, Cortex-M0, 16 KiB RAM).
pub const MICROBIT: &str = "microbit";

/// Where `cargo xtask build-firmware` puts the link firmware for QEMU's
/// [`MICROBIT`] (thumbv6m, `I16F16`).
pub fn microbit_firmware_elf() -> PathBuf {
    repository().join("target/thumb/elf/firmware-stub-i16f16-microbit.elf")
}

/// The machine QEMU emulates unless told otherwise: the firmware's default
/// board, a Cortex-M4F.
pub const DEFAULT_MACHINE: &str = "mps2-an386";

/// What a failed start of `qemu-system-arm` says: the package to install.
pub const CANNOT_RUN: &str = "cannot run qemu-system-arm (apt-get install qemu-system-arm)";

/// Where QEMU puts the firmware's UART0. Read and written as `default`,
/// `tcp:PORT` (not waiting), `pty` or `null`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Uart {
    /// QEMU's default: with `-nographic`, the terminal (muxed with the
    /// monitor: Ctrl-A x quits).
    Default,
    /// A TCP server on 127.0.0.1:`port`; with `wait`, QEMU waits for the
    /// client before it starts the machine, so no byte is lost.
    Tcp {
        /// The port.
        port: u16,
        /// Wait for a client.
        wait: bool,
    },
    /// A pseudo-terminal, named on QEMU's stdout.
    Pty,
    /// Nowhere.
    Null,
}

impl std::str::FromStr for Uart {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        match text {
            "default" => Ok(Uart::Default),
            "pty" => Ok(Uart::Pty),
            "null" => Ok(Uart::Null),
            _ => match text.strip_prefix("tcp:").map(str::parse::<u16>) {
                Some(Ok(port)) => Ok(Uart::Tcp { port, wait: false }),
                _ => Err(format!("{text:?}: want default, tcp:PORT, pty or null")),
            },
        }
    }
}

impl std::fmt::Display for Uart {
    /// The text [`Uart::from_str`](std::str::FromStr::from_str) reads
    /// (`wait` is not written).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Uart::Default => write!(f, "default"),
            Uart::Tcp { port, .. } => write!(f, "tcp:{port}"),
            Uart::Pty => write!(f, "pty"),
            Uart::Null => write!(f, "null"),
        }
    }
}

/// The one `qemu-system-arm` command line, for host-sim's links and for
/// every `cargo xtask` task that boots firmware.
///
/// The firmware prints and exits through semihosting, always enabled
/// (`-semihosting-config enable=on,target=native`), so QEMU's exit status
/// is the firmware's and its stdout the firmware's console.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QemuCommand {
    /// The firmware ELF (`-kernel`).
    pub elf: PathBuf,
    /// The `-machine`.
    pub machine: String,
    /// Count instructions: `-icount shift=N,align=off,sleep=off`, so the
    /// virtual clock advances 2^N ns per instruction; `None` runs freely.
    pub icount_shift: Option<u32>,
    /// Where UART0 goes.
    pub uart: Uart,
}

impl QemuCommand {
    /// `elf` on [`DEFAULT_MACHINE`], running freely, UART0 on the terminal.
    pub fn new(elf: impl Into<PathBuf>) -> Self {
        QemuCommand {
            elf: elf.into(),
            machine: DEFAULT_MACHINE.to_string(),
            icount_shift: None,
            uart: Uart::Default,
        }
    }

    /// The arguments after `qemu-system-arm`.
    pub fn args(&self) -> Vec<OsString> {
        let mut args: Vec<OsString> = Vec::new();
        let mut push = |words: &[&str]| args.extend(words.iter().map(OsString::from));
        push(&["-machine", &self.machine, "-nographic"]);
        // With a -serial (or -icount's quiet runs), -monitor none keeps
        // stdio free for semihosting.
        if self.icount_shift.is_some() || self.uart != Uart::Default {
            push(&["-monitor", "none"]);
        }
        if let Some(shift) = self.icount_shift {
            push(&["-icount", &format!("shift={shift},align=off,sleep=off")]);
        }
        match &self.uart {
            Uart::Default => {}
            Uart::Tcp { port, wait } => {
                // nodelay=on: QEMU sends a byte at a time, and with Nagle each
                // small exchange stalls ~40 ms on the host's delayed ACK.
                let wait = if *wait { "on" } else { "off" };
                push(&[
                    "-chardev",
                    &format!(
                        "socket,id=uart0,host=127.0.0.1,port={port},server=on,wait={wait},nodelay=on"
                    ),
                    "-serial",
                    "chardev:uart0",
                ]);
            }
            Uart::Pty => push(&["-serial", "pty"]),
            Uart::Null => push(&["-serial", "null"]),
        }
        push(&["-semihosting-config", "enable=on,target=native", "-kernel"]);
        args.push(self.elf.clone().into_os_string());
        args
    }

    /// `qemu-system-arm` with [`QemuCommand::args`]; stdio as the caller sets it.
    pub fn command(&self) -> Command {
        let mut command = Command::new("qemu-system-arm");
        command.args(self.args());
        command
    }
}

/// Starts QEMU on `elf` on `machine` with UART0 on `uart`, stdout piped
/// when `log` (the firmware's semihosting output), stderr piped.
fn spawn(elf: &Path, machine: &str, uart: Uart, log: bool) -> Result<Child, QemuError> {
    QemuCommand {
        uart,
        machine: machine.to_string(),
        ..QemuCommand::new(elf)
    }
    .command()
    .stdin(Stdio::null())
    .stdout(if log { Stdio::piped() } else { Stdio::null() })
    .stderr(Stdio::piped())
    .spawn()
    .map_err(QemuError::Spawn)
}

/// QEMU running the firmware with its UART0 on a pseudo-terminal, as a
/// board's USB serial port appears: reach it with host-sim's serial transport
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
        let mut child = spawn(elf, DEFAULT_MACHINE, Uart::Pty, true)?;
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
#[cfg(feature = "log")]
pub struct Qemu {
    child: Child,
    uart: TcpStream,
    log: Option<JoinHandle<std::io::Result<()>>>,
    errors: Option<JoinHandle<()>>,
}

#[cfg(feature = "log")]
impl Qemu {
    /// Boots `elf` and connects to its UART0. With `log`, the firmware's
    /// defmt log is decoded into it as `target: ` lines (all of them are
    /// written by the time the `Qemu` is dropped); otherwise it is dropped.
    pub fn start(elf: &Path, log: Option<Box<dyn Write + Send>>) -> Result<Self, QemuError> {
        Self::start_on(elf, DEFAULT_MACHINE, log)
    }

    /// [`Qemu::start`] on another QEMU `machine`, such as [`MICROBIT`] for
    /// the Cortex-M0 build ([`microbit_firmware_elf`]).
    pub fn start_on(
        elf: &Path,
        machine: &str,
        log: Option<Box<dyn Write + Send>>,
    ) -> Result<Self, QemuError> {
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
            let mut child = spawn(elf, machine, Uart::Tcp { port, wait: true }, log.is_some())?;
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
            match connect(address, Duration::from_millis(200)) {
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

    /// The firmware's UART0, connected, without Nagle's delay.
    pub fn uart(&mut self) -> &mut TcpStream {
        &mut self.uart
    }
}

/// Connects to a device's socket at `address` (`host:port`), such as
/// QEMU's UART, waiting at most `timeout`, without Nagle's delay.
pub fn connect(address: &str, timeout: Duration) -> std::io::Result<TcpStream> {
    let mut last = std::io::Error::new(
        std::io::ErrorKind::NotFound,
        format!("{address}: no address"),
    );
    for addr in address.to_socket_addrs()? {
        match TcpStream::connect_timeout(&addr, timeout) {
            Ok(stream) => {
                // QEMU sends a byte at a time; with Nagle each small
                // exchange would stall on the host's delayed ACK.
                stream.set_nodelay(true)?;
                return Ok(stream);
            }
            Err(e) => last = e,
        }
    }
    Err(last)
}

#[cfg(feature = "log")]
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

    /// The command line of `qemu` as one string.
    fn line(qemu: &QemuCommand) -> String {
        qemu.args()
            .iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn the_command_line_has_each_option_in_its_place() {
        let run = QemuCommand::new("fw.elf");
        assert_eq!(
            line(&run),
            "-machine mps2-an386 -nographic -semihosting-config enable=on,target=native \
             -kernel fw.elf"
        );
        let measure = QemuCommand {
            machine: "microbit".into(),
            icount_shift: Some(6),
            ..run.clone()
        };
        assert_eq!(
            line(&measure),
            "-machine microbit -nographic -monitor none -icount shift=6,align=off,sleep=off \
             -semihosting-config enable=on,target=native -kernel fw.elf"
        );
        let uart = |uart| {
            line(&QemuCommand {
                uart,
                ..run.clone()
            })
        };
        assert_eq!(
            uart(Uart::Tcp {
                port: 4444,
                wait: true
            }),
            "-machine mps2-an386 -nographic -monitor none -chardev \
             socket,id=uart0,host=127.0.0.1,port=4444,server=on,wait=on,nodelay=on \
             -serial chardev:uart0 -semihosting-config enable=on,target=native -kernel fw.elf"
        );
        assert!(uart(Uart::Tcp {
            port: 5,
            wait: false
        })
        .contains(" socket,id=uart0,host=127.0.0.1,port=5,server=on,wait=off,nodelay=on "));
        assert_eq!(
            uart(Uart::Pty),
            "-machine mps2-an386 -nographic -monitor none -serial pty \
             -semihosting-config enable=on,target=native -kernel fw.elf"
        );
        assert_eq!(
            uart(Uart::Null),
            "-machine mps2-an386 -nographic -monitor none -serial null \
             -semihosting-config enable=on,target=native -kernel fw.elf"
        );
        assert_eq!(run.command().get_program(), "qemu-system-arm");
        assert_eq!(
            run.command().get_args().collect::<Vec<_>>(),
            run.args()
                .iter()
                .map(OsString::as_os_str)
                .collect::<Vec<_>>()
        );
    }

    #[test]
    fn uarts_parse_and_print() {
        for (text, uart) in [
            ("default", Uart::Default),
            (
                "tcp:4444",
                Uart::Tcp {
                    port: 4444,
                    wait: false,
                },
            ),
            ("pty", Uart::Pty),
            ("null", Uart::Null),
        ] {
            assert_eq!(text.parse(), Ok(uart.clone()));
            assert_eq!(uart.to_string(), text);
        }
        assert!("tcp:x".parse::<Uart>().is_err());
        assert!("tcp:70000".parse::<Uart>().is_err());
        assert!("serial".parse::<Uart>().is_err());
    }

    #[test]
    #[cfg(feature = "log")]
    fn a_missing_firmware_is_a_clear_error() {
        let error = Qemu::start(Path::new("/nonexistent/firmware.elf"), None)
            .err()
            .unwrap();
        assert!(matches!(error, QemuError::Firmware { .. }), "{error}");
        assert!(error.to_string().contains("/nonexistent/firmware.elf"));
    }
}
