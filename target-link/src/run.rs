//! Firmware run to its end under QEMU: the machine an ELF's board note
//! names ([`for_elf`]), and a run with a deadline that keeps what the
//! firmware printed ([`output`]), for the measurements and xtask's checks.
//!
//! The firmware prints and exits through semihosting, so QEMU's exit
//! status is the firmware's and its stdout the firmware's console.

use crate::elf::{self, BoardNote, ElfError, RunsOn};
use crate::qemu::{QemuCommand, CANNOT_RUN, DEFAULT_MACHINE};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Why a firmware run under QEMU did not come to its end.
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
}
