//! The thumb targets' cargo runner (`scripts/firmware-runner`, which
//! `.cargo/config.toml` and `firmware-stub/.cargo/config.toml` name, and
//! `cargo xtask run`): `firmware-runner [OPTIONS] ELF` boots the firmware
//! under `qemu-system-arm` on the one QEMU command line ([`QemuCommand`]),
//! on the machine the ELF's board note names ([`for_elf`]). An ELF whose
//! note names a probe-rs chip instead is for real hardware (the micro:bit
//! v2): it goes to `probe-rs run --chip CHIP`.
//!
//! A console of defmt frames (the ELF has a non-empty defmt table: the link
//! program) is decoded with the ELF's table into lines `LEVEL message
//! (file:line)`; text passes through as it is. The exit status is the
//! firmware's.
//!
//! It is a crate of its own because the defmt decoder is most of what it
//! builds: `cargo xtask` stays small and quick to build without it.

use clap::Parser;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::{Child, ExitCode, Stdio};
use std::thread::JoinHandle;
use std::time::Duration;
use target_link::elf::{self, BoardNote, RunsOn};
use target_link::log::TargetLog;
use target_link::qemu::{QemuCommand, Uart};
use target_link::run::{for_elf, probe_rs_run, start, wait, RunnerOptions};

/// The runner's errors: a message for the user.
type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// Boots a firmware ELF under QEMU (the cargo runner of the thumb targets):
/// text passes through, a defmt log is decoded with the ELF; exits with the
/// firmware's status.
#[derive(Debug, Parser)]
#[command(name = "firmware-runner", version)]
struct Args {
    #[command(flatten)]
    options: RunnerOptions,
    /// The firmware ELF (default: the thumbv7em debug self-test).
    elf: Option<PathBuf>,
    /// Arguments after the ELF (cargo run -- ARGS): refused, the firmware
    /// takes none.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    rest: Vec<String>,
}

/// The UART port a defmt program gets by default.
const LINK_PORT: u16 = 4444;

fn main() -> ExitCode {
    match runner(&Args::parse()) {
        Ok(0) => ExitCode::SUCCESS,
        Ok(status) => ExitCode::from(u8::try_from(status).unwrap_or(1).max(1)),
        Err(error) => {
            eprintln!("firmware-runner: error: {error}");
            ExitCode::FAILURE
        }
    }
}

/// Starts `qemu` with `stdout` for its stdout, stderr inherited; stdin is
/// the terminal if UART0 is there.
fn spawn(qemu: &QemuCommand, stdout: Stdio) -> Result<Child> {
    let stdin = if qemu.uart == Uart::Default {
        Stdio::inherit()
    } else {
        Stdio::null()
    };
    Ok(start(qemu.command().stdin(stdin).stdout(stdout))?)
}

/// Boots the ELF and passes its console through (decoded, for defmt); the
/// result is the firmware's exit status.
fn runner(args: &Args) -> Result<i32> {
    if !args.rest.is_empty() {
        return Err(format!(
            "the firmware takes no arguments (got {:?}); put the runner's options before the ELF",
            args.rest
        )
        .into());
    }
    let elf = args.elf.clone().unwrap_or_else(|| {
        target_link::toolchain::thumb_target_dir().join("thumbv7em-none-eabihf/debug/self-test")
    });
    let bytes = elf::read(&elf)?;
    // A program for real hardware goes to the board, as a runner of cargo's.
    if let Some(RunsOn::Hardware { chip, .. }) =
        BoardNote::of_elf(&elf, &bytes)?.map(|note| note.runs_on)
    {
        return Ok(probe_rs_run(&chip, &elf, &[])?);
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
            return Err("a defmt program's UART cannot share the terminal with its log: use tcp:PORT, pty or null".into());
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
            "firmware-runner: UART0 on tcp:127.0.0.1:{port} (host-sim train --link tcp:127.0.0.1:{port})"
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
                .map_err(|e| format!("cannot show the firmware's log: {e}"))?;
            status
        }
    };
    match status.code() {
        Some(code) => Ok(code),
        None => Err(format!("QEMU was killed ({status})").into()),
    }
}

/// Decodes `reader` (QEMU's stdout) on a thread, printing each line on
/// stdout, until QEMU exits. With `pty`, QEMU's first line names the
/// pseudo-terminal: it goes to stderr. (`target_link::log::spawn_printer`
/// prefixes lines with `target: ` for host-sim; here the log is the output.)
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
            eprint!("firmware-runner: {}", String::from_utf8_lossy(&line));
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
