//! The cargo runner lives in its own crate, `firmware-runner`, so that
//! xtask builds without the defmt decoder; here it is built with the host's
//! cargo for `cargo xtask run` ([`runner_exe`]) and run by the thin alias
//! `cargo xtask qemu` ([`qemu`]).

use crate::error::{bail, Context, Result};
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// Builds `firmware-runner` with the cargo that runs xtask, from the
/// repository root (so no thumb settings apply), and returns its binary.
pub fn runner_exe() -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "build",
            "-q",
            "-p",
            "firmware-runner",
            "--message-format=json-render-diagnostics",
        ])
        .current_dir(target_link::qemu::repository())
        .stderr(Stdio::inherit())
        .output()
        .context(|| "cannot run cargo to build firmware-runner".into())?;
    if !output.status.success() {
        bail!("cargo build -p firmware-runner failed ({})", output.status);
    }
    // One JSON message a line; the binary is the bin target's artifact.
    let stdout = String::from_utf8_lossy(&output.stdout);
    let exe = stdout
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .find(|message| {
            message["reason"] == "compiler-artifact"
                && message["target"]["name"] == "firmware-runner"
        })
        .and_then(|message| message["executable"].as_str().map(PathBuf::from));
    match exe {
        Some(exe) => Ok(exe),
        None => bail!("cargo build -p firmware-runner named no binary"),
    }
}

/// `cargo xtask qemu ARGS`: `firmware-runner ARGS`; its exit status.
pub fn qemu(args: &[String]) -> Result<i32> {
    let status = Command::new(runner_exe()?)
        .args(args)
        .status()
        .context(|| "cannot run firmware-runner".into())?;
    Ok(status.code().unwrap_or(1))
}
