//! The cargo runner (`cargo xtask qemu ELF`): the firmware under
//! `qemu-system-arm` on host-sim's one QEMU command line ([`QemuCommand`]),
//! on the machine the ELF's board note names ([`for_elf`], from
//! `target_link::run`, which the measuring tasks use too). An ELF whose
//! note names a probe-rs chip instead is for real hardware (the micro:bit
//! v2): the runner hands it to `probe-rs run --chip CHIP`, and the
//! measuring tasks refuse it, with how to flash it (`cargo xtask flash`).
//! A console of defmt frames (the ELF has a non-empty defmt table: the link program) is
//! decoded with the ELF's table into lines `LEVEL message (file:line)`;
//! text passes through as it is. `target_link::log` decodes the same
//! frames for `host-sim`.

use crate::error::{bail, Context, Result};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::thread::JoinHandle;
use std::time::Duration;
use target_link::elf::{self, BoardNote, RunsOn};
use target_link::log::TargetLog;
use target_link::qemu::{QemuCommand, Uart};
use target_link::run::{for_elf, start, wait};

/// Flashes `elf` onto the board's `chip` and runs it with `probe-rs run`,
/// passing `extra` on; its exit status. An error that says how to install
/// probe-rs when it is not on the PATH.
pub fn probe_rs_run(chip: &str, elf: &Path, extra: &[String]) -> Result<i32> {
    let by_hand = format!("probe-rs run --chip {chip} {}", elf.display());
    let Some(probe_rs) = target_link::toolchain::find_on_path("probe-rs") else {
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

/// Starts `qemu` with `stdout` for its stdout, stderr inherited; stdin is
/// the terminal if UART0 is there.
pub fn spawn(qemu: &QemuCommand, stdout: Stdio) -> Result<Child> {
    let stdin = if qemu.uart == Uart::Default {
        Stdio::inherit()
    } else {
        Stdio::null()
    };
    Ok(start(qemu.command().stdin(stdin).stdout(stdout))?)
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
        target_link::toolchain::thumb_target_dir().join("thumbv7em-none-eabihf/debug/self-test")
    });
    let bytes = elf::read(&elf)?;
    // A program for real hardware goes to the board, as a runner of cargo's.
    if let Some(RunsOn::Hardware { chip, .. }) =
        BoardNote::of_elf(&elf, &bytes)?.map(|note| note.runs_on)
    {
        return probe_rs_run(&chip, &elf, &[]);
    }
    let log = TargetLog::from_elf_if_any(&bytes)?
        .map(|log| log.with_base(target_link::qemu::repository()));
    let mut qemu = for_elf(&elf)?;
    qemu.icount_shift = args
        .options
        .icount
        .then_some(target_link::measure::ICOUNT_SHIFT);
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
}
