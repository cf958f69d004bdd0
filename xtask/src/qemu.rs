//! The firmware under `qemu-system-arm`, on host-sim's one QEMU command
//! line ([`QemuCommand`]), and the cargo runner (`cargo xtask qemu ELF`).
//!
//! The firmware prints and exits through semihosting
//! (`-semihosting-config enable=on,target=native`), so QEMU's exit status
//! is the firmware's and its stdout the firmware's console. The machine is
//! the one the ELF's board note names (`.firmware_board`, written by the
//! firmware's `board_note!`), `mps2-an386` for an ELF without one. An ELF
//! whose note names a probe-rs chip instead is for real hardware (the
//! micro:bit v2): the runner hands it to `probe-rs run --chip CHIP`, and
//! the measuring tasks refuse it, with how to flash it (`cargo xtask flash`).
//! A console
//! of defmt frames (the ELF has a non-empty defmt table: the link program) is
//! decoded with the ELF's table into lines `LEVEL message (file:line)`;
//! text passes through as it is. `target_link::log` decodes the same
//! frames for `host-sim`.

use crate::error::{bail, Context, Error, Result};
use crate::firmware::read_elf;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use target_link::log::TargetLog;
use target_link::qemu::{QemuCommand, Uart, CANNOT_RUN, DEFAULT_MACHINE};

/// What a firmware's board note says (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoardNote {
    /// Where the board runs: under QEMU, or on the hardware through probe-rs.
    pub runs_on: RunsOn,
    /// The core clock SysTick counts, in Hz.
    pub core_clock_hz: u64,
}

/// Where a board runs, from its board note.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunsOn {
    /// QEMU's `-machine` (`qemu-machine=`).
    Qemu(String),
    /// Real hardware, flashed and run by probe-rs with this `--chip`
    /// (`probe-rs-chip=`); `board=` names the firmware's board, if given.
    Hardware {
        /// The probe-rs chip, such as `nRF52833_xxAA`.
        chip: String,
        /// The firmware's board (its `board-*` feature without the prefix).
        board: Option<String>,
    },
}

impl BoardNote {
    /// The section's text: `qemu-machine=M core-clock-hz=N`, or
    /// `board=B probe-rs-chip=C core-clock-hz=N` for real hardware; fields in
    /// any order, unknown ones ignored.
    pub fn parse(text: &str) -> Result<Self> {
        let mut machine = None;
        let mut chip = None;
        let mut board = None;
        let mut clock = None;
        for field in text.split_whitespace() {
            match field.split_once('=') {
                Some(("qemu-machine", value)) => machine = Some(value.to_string()),
                Some(("probe-rs-chip", value)) => chip = Some(value.to_string()),
                Some(("board", value)) => board = Some(value.to_string()),
                Some(("core-clock-hz", value)) => {
                    clock =
                        Some(value.parse::<u64>().map_err(|_| {
                            Error(format!("board note: bad core-clock-hz {value:?}"))
                        })?)
                }
                _ => {}
            }
        }
        let runs_on = match (machine, chip) {
            (Some(machine), None) => Some(RunsOn::Qemu(machine)),
            (None, Some(chip)) => Some(RunsOn::Hardware { chip, board }),
            _ => None,
        };
        match (runs_on, clock) {
            (Some(runs_on), Some(core_clock_hz)) if core_clock_hz > 0 => Ok(BoardNote {
                runs_on,
                core_clock_hz,
            }),
            _ => bail!(
                "board note {text:?}: want qemu-machine=... or probe-rs-chip=..., \
                 and core-clock-hz=..."
            ),
        }
    }

    /// The board note of an ELF, `None` if it has none.
    pub fn of_elf(elf: &[u8]) -> Result<Option<Self>> {
        use object::{Object, ObjectSection};
        let file = object::File::parse(elf).context(|| "not an ELF".into())?;
        let Some(section) = file.section_by_name(".firmware_board") else {
            return Ok(None);
        };
        let data = section
            .data()
            .context(|| "cannot read .firmware_board".into())?;
        Self::parse(&String::from_utf8_lossy(data)).map(Some)
    }

    /// The board note of the ELF file at `path`, which must have one.
    pub fn of_elf_file(path: &Path) -> Result<Self> {
        Self::of_elf(&read_elf(path)?)?.ok_or_else(|| {
            Error(format!(
                "{}: no board note (.firmware_board): not a firmware-stub program?",
                path.display()
            ))
        })
    }
}

/// QEMU for `elf` on the machine its board note names ([`DEFAULT_MACHINE`]
/// for an ELF without one), running freely, UART0 on the terminal; an
/// error that says how to run it instead if it is for real hardware.
pub fn for_elf(elf: &Path) -> Result<QemuCommand> {
    let note =
        BoardNote::of_elf(&read_elf(elf)?).map_err(|e| Error(format!("{}: {e}", elf.display())))?;
    let machine = match note.map(|note| note.runs_on) {
        None => DEFAULT_MACHINE.to_string(),
        Some(RunsOn::Qemu(machine)) => machine,
        Some(RunsOn::Hardware { chip, board }) => {
            let board = board.as_deref().unwrap_or("BOARD");
            // Cargo names a program's ELF after it, without an extension.
            let program = match (elf.file_name(), elf.extension()) {
                (Some(name), None) => name.to_string_lossy(),
                _ => "PROGRAM".into(),
            };
            bail!(
                "{elf}: this program is for the board {board}, real hardware with no QEMU \
                 machine: it runs on the board, flashed by probe-rs. Connect the board and run\n  \
                 cargo xtask flash {program} --board {board}\n\
                 or, with this ELF,\n  \
                 probe-rs run --chip {chip} {elf}",
                elf = elf.display()
            )
        }
    };
    Ok(QemuCommand {
        machine,
        ..QemuCommand::new(elf)
    })
}

/// Flashes `elf` onto the board's `chip` and runs it with `probe-rs run`,
/// passing `extra` on; its exit status. An error that says how to install
/// probe-rs when it is not on the PATH.
pub fn probe_rs_run(chip: &str, elf: &Path, extra: &[String]) -> Result<i32> {
    let by_hand = format!("probe-rs run --chip {chip} {}", elf.display());
    let Some(probe_rs) = crate::toolchain::find_on_path("probe-rs") else {
        bail!(
            "probe-rs is not installed (no probe-rs on PATH), so nothing was flashed.\n  \
             Install it with `cargo install probe-rs-tools --locked` (https://probe.rs),\n  \
             connect the board over USB and run this again, or flash the ELF with\n    \
             {by_hand}"
        );
    };
    println!("+ {by_hand} {}", extra.join(" "));
    let status = std::process::Command::new(probe_rs)
        .args(["run", "--chip", chip])
        .args(extra)
        .arg(elf)
        .status()
        .context(|| "cannot run probe-rs".into())?;
    Ok(status.code().unwrap_or(1))
}

/// Starts `command` (a [`QemuCommand::command`] with its stdio set).
pub fn start(command: &mut Command) -> Result<Child> {
    command.spawn().context(|| CANNOT_RUN.into())
}

/// Starts `qemu` with `stdout` for its stdout, stderr inherited; stdin is
/// the terminal if UART0 is there.
pub fn spawn(qemu: &QemuCommand, stdout: Stdio) -> Result<Child> {
    let stdin = if qemu.uart == Uart::Default {
        Stdio::inherit()
    } else {
        Stdio::null()
    };
    start(qemu.command().stdin(stdin).stdout(stdout))
}

/// Runs `qemu` to the end (at most `timeout`) and returns the exit status
/// and everything the firmware printed.
pub fn output(qemu: &QemuCommand, timeout: Duration) -> Result<(ExitStatus, String)> {
    let mut child = start(qemu.command().stdin(Stdio::null()).stdout(Stdio::piped()))?;
    let mut stdout = child.stdout.take().expect("stdout is piped");
    let reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        stdout.read_to_end(&mut bytes).map(|_| bytes)
    });
    let status = wait(&mut child, Some(timeout), &qemu.elf)?;
    let bytes = reader
        .join()
        .expect("the reader does not panic")
        .context(|| "cannot read QEMU's output".into())?;
    Ok((status, String::from_utf8_lossy(&bytes).into_owned()))
}

/// Waits for `child` at most `timeout`; kills it and fails after that.
pub fn wait(child: &mut Child, timeout: Option<Duration>, elf: &Path) -> Result<ExitStatus> {
    let deadline = timeout.map(|t| (Instant::now() + t, t));
    loop {
        if let Some(status) = child.try_wait().context(|| "cannot wait for QEMU".into())? {
            return Ok(status);
        }
        if let Some((deadline, timeout)) = deadline {
            if Instant::now() >= deadline {
                stop(child);
                bail!(
                    "{}: QEMU still running after {} s: killed (the firmware hangs?)",
                    elf.display(),
                    timeout.as_secs()
                );
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Stops QEMU: SIGTERM first, so that it gives the terminal back, then
/// SIGKILL after a second.
pub fn stop(child: &mut Child) {
    let _ = Command::new("kill")
        .arg(child.id().to_string())
        .stderr(Stdio::null())
        .status();
    let deadline = Instant::now() + Duration::from_secs(1);
    while Instant::now() < deadline {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// The runner's options.
#[derive(Debug, Clone, clap::Args)]
pub struct QemuOptions {
    /// The QEMU machine (default: the ELF's board note, else mps2-an386).
    #[arg(long)]
    pub machine: Option<String>,
    /// Where UART0 goes: default (the terminal; text programs), tcp:PORT (a
    /// server, for `host-sim --link tcp:127.0.0.1:PORT`), pty or null.
    /// Default for a defmt program (the link program): tcp:4444.
    #[arg(long)]
    pub uart: Option<Uart>,
    /// Kill QEMU after this many seconds, 0 for never (default: 60, never
    /// for a defmt program, which serves until stopped).
    #[arg(long)]
    pub timeout: Option<u64>,
    /// Count instructions (-icount shift=6), as the measurements do.
    #[arg(long)]
    pub icount: bool,
}

impl QemuOptions {
    /// The options as `cargo xtask qemu` arguments.
    pub fn to_args(&self) -> Vec<String> {
        let mut args = Vec::new();
        if let Some(machine) = &self.machine {
            args.extend(["--machine".into(), machine.clone()]);
        }
        if let Some(uart) = &self.uart {
            args.extend(["--uart".into(), uart.to_string()]);
        }
        if let Some(timeout) = self.timeout {
            args.extend(["--timeout".into(), timeout.to_string()]);
        }
        if self.icount {
            args.push("--icount".into());
        }
        args
    }
}

/// `cargo xtask qemu`: the runner's arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct QemuArgs {
    #[command(flatten)]
    pub options: QemuOptions,
    /// The firmware ELF (default: the thumbv7em debug self-test).
    pub elf: Option<PathBuf>,
    /// Arguments after the ELF (cargo run -- ARGS): refused, the firmware
    /// takes none.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    pub rest: Vec<String>,
}

/// The UART port a defmt program gets by default.
pub const LINK_PORT: u16 = 4444;

/// Boots the ELF and passes its console through (decoded, for defmt); the
/// result is the firmware's exit status.
pub fn runner(args: &QemuArgs) -> Result<i32> {
    if !args.rest.is_empty() {
        bail!(
            "the firmware takes no arguments (got {:?}); put QEMU options before the ELF",
            args.rest
        );
    }
    let elf = args.elf.clone().unwrap_or_else(|| {
        crate::toolchain::thumb_target_dir().join("thumbv7em-none-eabihf/debug/self-test")
    });
    let bytes = read_elf(&elf)?;
    // A program for real hardware goes to the board, as a runner of cargo's.
    if let Some(RunsOn::Hardware { chip, .. }) = BoardNote::of_elf(&bytes)
        .map_err(|e| Error(format!("{}: {e}", elf.display())))?
        .map(|note| note.runs_on)
    {
        return probe_rs_run(&chip, &elf, &[]);
    }
    let log = TargetLog::from_elf_if_any(&bytes)
        .map_err(|e| Error(e.to_string()))?
        .map(|log| log.with_base(crate::toolchain::root()));
    let mut qemu = for_elf(&elf)?;
    qemu.icount_shift = args.options.icount.then_some(crate::measure::ICOUNT_SHIFT);
    if let Some(machine) = &args.options.machine {
        qemu.machine = machine.clone();
    }
    let defmt = log.is_some();
    qemu.uart = match &args.options.uart {
        Some(Uart::Default) if defmt => {
            bail!("a defmt program's UART cannot share the terminal with its log: use tcp:PORT, pty or null")
        }
        Some(uart) => uart.clone(),
        None if defmt => Uart::Tcp {
            port: LINK_PORT,
            wait: false,
        },
        None => Uart::Default,
    };
    let timeout = match args.options.timeout {
        Some(0) => None,
        Some(seconds) => Some(Duration::from_secs(seconds)),
        None if defmt => None,
        None => Some(Duration::from_secs(60)),
    };
    if let Uart::Tcp { port, .. } = qemu.uart {
        eprintln!(
            "xtask: UART0 on tcp:127.0.0.1:{port} (host-sim train --link tcp:127.0.0.1:{port})"
        );
    }
    let status = match log {
        None => {
            let mut child = spawn(&qemu, Stdio::inherit())?;
            wait(&mut child, timeout, &elf)?
        }
        Some(log) => {
            let mut child = spawn(&qemu, Stdio::piped())?;
            let stdout = child.stdout.take().expect("stdout is piped");
            let printer = spawn_printer(stdout, log, qemu.uart == Uart::Pty);
            let status = wait(&mut child, timeout, &elf)?;
            printer
                .join()
                .expect("the printer does not panic")
                .context(|| "cannot show the firmware's log".into())?;
            status
        }
    };
    match status.code() {
        Some(code) => Ok(code),
        None => bail!("QEMU was killed ({status})"),
    }
}

/// Decodes `reader` (QEMU's stdout) on a thread, printing each line on
/// stdout, until QEMU exits. With `pty`, QEMU's first line names the
/// pseudo-terminal: it goes to stderr.
fn spawn_printer(
    mut reader: impl Read + Send + 'static,
    mut log: TargetLog,
    pty: bool,
) -> JoinHandle<std::io::Result<()>> {
    std::thread::spawn(move || {
        let mut buf = [0u8; 512];
        let mut out = std::io::stdout();
        if pty {
            // "char device redirected to /dev/pts/3 (label serial0)\n"
            let mut line = Vec::new();
            let mut byte = [0u8; 1];
            while line.len() < 256 && reader.read(&mut byte)? == 1 {
                line.push(byte[0]);
                if byte[0] == b'\n' {
                    break;
                }
            }
            eprint!("xtask: {}", String::from_utf8_lossy(&line));
        }
        loop {
            let count = match reader.read(&mut buf) {
                Ok(0) => break,
                Ok(count) => count,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            for line in log.feed(&buf[..count]) {
                writeln!(out, "{line}")?;
            }
            out.flush()?;
        }
        if log.pending() > 0 {
            writeln!(out, "(log ended inside a frame: {} bytes)", log.pending())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn board_notes_parse() {
        assert_eq!(
            BoardNote::parse("qemu-machine=mps2-an386 core-clock-hz=25000000\n").unwrap(),
            BoardNote {
                runs_on: RunsOn::Qemu("mps2-an386".into()),
                core_clock_hz: 25_000_000
            }
        );
        assert_eq!(
            BoardNote::parse("core-clock-hz=16000000 later=1 qemu-machine=microbit")
                .unwrap()
                .runs_on,
            RunsOn::Qemu("microbit".into())
        );
        assert_eq!(
            BoardNote::parse(
                "board=microbit-v2 probe-rs-chip=nRF52833_xxAA core-clock-hz=64000000"
            )
            .unwrap(),
            BoardNote {
                runs_on: RunsOn::Hardware {
                    chip: "nRF52833_xxAA".into(),
                    board: Some("microbit-v2".into())
                },
                core_clock_hz: 64_000_000
            }
        );
        assert!(BoardNote::parse("qemu-machine=microbit").is_err());
        assert!(BoardNote::parse("qemu-machine=x probe-rs-chip=y core-clock-hz=1").is_err());
        assert!(BoardNote::parse("qemu-machine=x core-clock-hz=fast").is_err());
        assert!(BoardNote::parse("qemu-machine=x core-clock-hz=0").is_err());
    }

    #[test]
    fn runner_options_print_as_arguments() {
        let options = QemuOptions {
            machine: Some("microbit".into()),
            uart: Some(Uart::Tcp {
                port: 5,
                wait: false,
            }),
            timeout: Some(0),
            icount: true,
        };
        assert_eq!(
            options.to_args().join(" "),
            "--machine microbit --uart tcp:5 --timeout 0 --icount"
        );
    }

    #[test]
    fn a_file_that_is_not_an_elf_is_an_error() {
        assert!(BoardNote::of_elf(b"not an elf").is_err());
    }
}
