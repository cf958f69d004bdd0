//! Firmware run to its end under QEMU: the machine an ELF's board note
//! names ([`for_elf`]), and a run with a deadline that keeps what the
//! firmware printed ([`output`]), for the measurements and xtask's checks;
//! the cargo runner's options ([`RunnerOptions`], which `cargo xtask run`
//! passes on), and a real board's run through probe-rs ([`probe_rs_run`],
//! for the runner and `cargo xtask flash`).
//!
//! The firmware prints and exits through semihosting, so QEMU's exit
//! status is the firmware's and its stdout the firmware's console.

use crate::elf::{self, BoardNote, ElfError, RunsOn};
use crate::qemu::{QemuCommand, Uart, CANNOT_RUN, DEFAULT_MACHINE};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Why a firmware run under QEMU (or probe-rs) did not come to its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The ELF or its board note could not be read.
    #[error(transparent)]
    Elf(#[from] ElfError),
    /// The ELF is for real hardware: no QEMU machine runs it.
    #[error(
        "{elf}: this program is for the board {board}, real hardware with no QEMU \
         machine: it runs on the board, flashed by probe-rs. Connect the board and run\n  \
         cargo xtask flash {program} --board {board}\n\
         or, with this ELF,\n  \
         probe-rs run --chip {chip} {elf}",
        elf = elf.display()
    )]
    Hardware {
        /// The ELF.
        elf: PathBuf,
        /// The firmware's board, `BOARD` if the note does not say.
        board: String,
        /// The probe-rs chip.
        chip: String,
        /// The program, `PROGRAM` if the ELF's name does not say.
        program: String,
    },
    /// `qemu-system-arm` did not start.
    #[error("{CANNOT_RUN}: {0}")]
    Spawn(std::io::Error),
    /// QEMU could not be waited for or read.
    #[error("cannot {what} QEMU: {source}")]
    Io {
        /// What was being done: wait for, read the output of.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// The firmware did not end in time: QEMU was killed.
    #[error("{elf}: QEMU still running after {seconds} s: killed (the firmware hangs?)", elf = elf.display())]
    Timeout {
        /// The ELF.
        elf: PathBuf,
        /// The time it had.
        seconds: u64,
    },
    /// No `probe-rs` on PATH: nothing was flashed.
    #[error(
        "probe-rs is not installed (no probe-rs on PATH), so nothing was flashed.\n  \
         Install it with `cargo install probe-rs-tools --locked` (https://probe.rs),\n  \
         connect the board over USB and run this again, or flash the ELF with\n    \
         {by_hand}"
    )]
    NoProbeRs {
        /// The `probe-rs run` command line for the ELF.
        by_hand: String,
    },
    /// `probe-rs` did not start.
    #[error("cannot run probe-rs: {0}")]
    ProbeRs(std::io::Error),
}

/// The cargo runner's options (`firmware-runner [OPTIONS] ELF`), here so
/// that `cargo xtask run` takes the same ones and passes them on.
#[derive(Debug, Clone, Default, PartialEq, Eq, clap::Args)]
pub struct RunnerOptions {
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

impl RunnerOptions {
    /// The options as the runner's arguments.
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

/// Flashes `elf` onto the board's `chip` and runs it with `probe-rs run`,
/// passing `extra` on; its exit status. Without probe-rs on PATH, an error
/// that says how to install it and how to flash the ELF by hand.
pub fn probe_rs_run(chip: &str, elf: &Path, extra: &[String]) -> Result<i32, RunError> {
    let by_hand = format!("probe-rs run --chip {chip} {}", elf.display());
    let Some(probe_rs) = crate::toolchain::find_on_path("probe-rs") else {
        return Err(RunError::NoProbeRs { by_hand });
    };
    println!("+ {by_hand} {}", extra.join(" "));
    let status = Command::new(probe_rs)
        .args(["run", "--chip", chip])
        .args(extra)
        .arg(elf)
        .status()
        .map_err(RunError::ProbeRs)?;
    Ok(status.code().unwrap_or(1))
}

/// QEMU for `elf` on the machine its board note names ([`DEFAULT_MACHINE`]
/// for an ELF without one), running freely, UART0 on the terminal; an
/// error that says how to run it instead if it is for real hardware.
pub fn for_elf(elf: &Path) -> Result<QemuCommand, RunError> {
    let note = BoardNote::of_elf(elf, &elf::read(elf)?)?;
    let machine = match note.map(|note| note.runs_on) {
        None => DEFAULT_MACHINE.to_string(),
        Some(RunsOn::Qemu(machine)) => machine,
        Some(RunsOn::Hardware { chip, board }) => {
            // Cargo names a program's ELF after it, without an extension.
            let program = match (elf.file_name(), elf.extension()) {
                (Some(name), None) => name.to_string_lossy().into_owned(),
                _ => "PROGRAM".into(),
            };
            return Err(RunError::Hardware {
                elf: elf.to_owned(),
                board: board.unwrap_or_else(|| "BOARD".into()),
                chip,
                program,
            });
        }
    };
    Ok(QemuCommand {
        machine,
        ..QemuCommand::new(elf)
    })
}

/// Starts `command` (a [`QemuCommand::command`] with its stdio set).
pub fn start(command: &mut Command) -> Result<Child, RunError> {
    command.spawn().map_err(RunError::Spawn)
}

/// Runs `qemu` to the end (at most `timeout`) and returns the exit status
/// and everything the firmware printed.
pub fn output(qemu: &QemuCommand, timeout: Duration) -> Result<(ExitStatus, String), RunError> {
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
        .map_err(|source| RunError::Io {
            what: "read the output of",
            source,
        })?;
    Ok((status, String::from_utf8_lossy(&bytes).into_owned()))
}

/// Waits for `child`, QEMU running `elf`, at most `timeout`; kills it and
/// fails after that.
pub fn wait(
    child: &mut Child,
    timeout: Option<Duration>,
    elf: &Path,
) -> Result<ExitStatus, RunError> {
    let deadline = timeout.map(|t| (Instant::now() + t, t));
    loop {
        let exited = child.try_wait().map_err(|source| RunError::Io {
            what: "wait for",
            source,
        })?;
        if let Some(status) = exited {
            return Ok(status);
        }
        if let Some((deadline, timeout)) = deadline {
            if Instant::now() >= deadline {
                stop(child);
                return Err(RunError::Timeout {
                    elf: elf.to_owned(),
                    seconds: timeout.as_secs(),
                });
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_elf_is_a_clear_error() {
        let error = for_elf(Path::new("/nonexistent/measure")).unwrap_err();
        assert!(
            matches!(error, RunError::Elf(ElfError::Read { .. })),
            "{error}"
        );
        assert!(error.to_string().contains("/nonexistent/measure"));
    }

    #[test]
    fn runner_options_print_as_arguments() {
        let options = RunnerOptions {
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
        assert!(RunnerOptions::default().to_args().is_empty());
    }
}
