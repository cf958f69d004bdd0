//! The thumb toolchain, picked here and nowhere else (README, "The thumb
//! target"):
//!
//! 1. rustup with both thumb targets installed: the cargo that runs this
//!    process (`$CARGO`), as it is.
//! 2. otherwise Debian's `rustc-web`/`cargo-web`/`rust-web-src` + `lld`
//!    (Rust 1.96): `/usr/bin/cargo` with `RUSTC=/usr/bin/rustc` (rustup's
//!    `rustc` on PATH would win otherwise), `core` built from source
//!    (`-Z build-std=core`, hence `RUSTC_BOOTSTRAP=1`), and `ld.lld` as the
//!    linker because Debian ships no `rust-lld`.
//!
//! Thumb builds go to `target/thumb`, so they never invalidate the host's
//! cache in `target/`. The settings are given to the cargo child only.

use crate::qemu::repository;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus};

/// Why a thumb build (or another command run for one) did not happen.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// Neither toolchain is installed.
    #[error(
        "no thumb toolchain found.\n  \
         Need either rustup with both targets:\n    \
         rustup target add thumbv7em-none-eabihf thumbv6m-none-eabi\n  \
         or Debian's Rust 1.96 with core sources and lld (what .ci/run installs):\n    \
         apt-get install -y rustc-web cargo-web rust-web-src rust-web-clippy lld"
    )]
    NoToolchain,
    /// The command did not start.
    #[error("cannot run {what}: {source}")]
    Spawn {
        /// The command, as a shell would show it.
        what: String,
        /// Why.
        source: std::io::Error,
    },
    /// The command ran and failed.
    #[error("{what} failed ({status})")]
    Failed {
        /// The command, as a shell would show it.
        what: String,
        /// Its exit status.
        status: ExitStatus,
    },
    /// A built ELF could not be put in its place.
    #[error("cannot write {path}: {source}")]
    Write {
        /// Where it was to go.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// The thumb targets the project builds for.
pub const THUMB_TARGETS: [&str; 2] = ["thumbv7em-none-eabihf", "thumbv6m-none-eabi"];

/// The target directory of every thumb build.
pub fn thumb_target_dir() -> PathBuf {
    repository().join("target/thumb")
}

/// How this machine builds for the thumb targets.
#[derive(Debug, Clone)]
pub enum Toolchain {
    /// rustup's cargo, with both targets installed.
    Rustup {
        /// The cargo binary.
        cargo: PathBuf,
    },
    /// Debian's Rust with `-Z build-std=core` and `ld.lld`.
    Debian,
}

const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
const DEBIAN_CLIPPY: &str = "/usr/bin/cargo-clippy";

impl Toolchain {
    /// Picks the toolchain (see the module docs), or says what to install.
    pub fn detect() -> Result<Self, BuildError> {
        if let Some(cargo) = rustup_with_thumb_targets() {
            return Ok(Toolchain::Rustup { cargo });
        }
        if debian_usable() {
            return Ok(Toolchain::Debian);
        }
        Err(BuildError::NoToolchain)
    }

    /// One line for the logs: which toolchain and its cargo's version.
    pub fn describe(&self) -> String {
        let version = |cargo: &Path| {
            Command::new(cargo)
                .arg("--version")
                .output()
                .ok()
                .map(|out| String::from_utf8_lossy(&out.stdout).trim().to_string())
                .unwrap_or_else(|| "cargo of unknown version".into())
        };
        match self {
            Toolchain::Rustup { cargo } => format!("rustup ({})", version(cargo)),
            Toolchain::Debian => format!(
                "Debian ({}, build-std=core)",
                version(Path::new(DEBIAN_CARGO))
            ),
        }
    }

    /// What a cargo's environment needs for the thumb targets: nothing with
    /// rustup's targets; with Debian's Rust its `rustc` (rustup's on PATH
    /// would win otherwise), `core` built from source and `ld.lld` as the
    /// linker. `cargo xtask thumb-env` prints it, so that plain `cargo run`
    /// in firmware-stub/ builds and boots the firmware on such a machine.
    pub fn environment(&self) -> Vec<(String, String)> {
        match self {
            Toolchain::Rustup { .. } => Vec::new(),
            Toolchain::Debian => {
                let mut env: Vec<(String, String)> = [
                    ("RUSTC", DEBIAN_RUSTC),
                    ("RUSTC_BOOTSTRAP", "1"),
                    ("CARGO_UNSTABLE_BUILD_STD", "core"),
                ]
                .map(|(key, value)| (key.to_string(), value.to_string()))
                .into();
                for target in THUMB_TARGETS {
                    let key = format!(
                        "CARGO_TARGET_{}_LINKER",
                        target.to_uppercase().replace('-', "_")
                    );
                    env.push((key, "ld.lld".into()));
                }
                env
            }
        }
    }

    /// A cargo command for the thumb targets, `args` first (the subcommand
    /// and its arguments), run from the repository root with target dir
    /// `target/thumb`.
    pub fn cargo<S: AsRef<std::ffi::OsStr>>(&self, args: &[S]) -> Command {
        let mut command = match self {
            Toolchain::Rustup { cargo } => Command::new(cargo),
            Toolchain::Debian => {
                // `cargo clippy` would run rustup's cargo-clippy proxy from
                // ~/.cargo/bin; Debian's (package rust-web-clippy) must be
                // called directly, and finds its cargo through $CARGO.
                let clippy = args.first().is_some_and(|a| a.as_ref() == "clippy");
                let mut command = Command::new(if clippy { DEBIAN_CLIPPY } else { DEBIAN_CARGO });
                command.env("CARGO", DEBIAN_CARGO).envs(self.environment());
                command
            }
        };
        command
            .args(args)
            .env("CARGO_TARGET_DIR", thumb_target_dir())
            .current_dir(repository());
        command
    }
}

/// rustup's cargo if rustup has both thumb targets installed.
fn rustup_with_thumb_targets() -> Option<PathBuf> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let installed = String::from_utf8_lossy(&out.stdout);
    let has = |target: &str| installed.lines().any(|line| line.trim() == target);
    if !THUMB_TARGETS.iter().all(|t| has(t)) {
        return None;
    }
    // The cargo that runs this process is rustup's, for the active toolchain.
    Some(std::env::var_os("CARGO").map_or_else(|| "cargo".into(), PathBuf::from))
}

/// Whether Debian's toolchain is complete: cargo, rustc with core's
/// sources, and ld.lld on PATH.
fn debian_usable() -> bool {
    if !Path::new(DEBIAN_CARGO).is_file() || !Path::new(DEBIAN_RUSTC).is_file() {
        return false;
    }
    if find_on_path("ld.lld").is_none() {
        return false;
    }
    let Ok(out) = Command::new(DEBIAN_RUSTC)
        .args(["--print", "sysroot"])
        .output()
    else {
        return false;
    };
    let sysroot = String::from_utf8_lossy(&out.stdout).trim().to_string();
    Path::new(&sysroot)
        .join("lib/rustlib/src/rust/library/core")
        .is_dir()
}

/// The first `name` in a directory of PATH.
pub fn find_on_path(name: &str) -> Option<PathBuf> {
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|dir| dir.join(name))
        .find(|path| path.is_file())
}

/// Runs `command`, failing with `what` it was if it does not succeed.
pub fn run(command: &mut Command, what: &str) -> Result<(), BuildError> {
    let status = command.status().map_err(|source| BuildError::Spawn {
        what: what.to_string(),
        source,
    })?;
    if !status.success() {
        return Err(BuildError::Failed {
            what: what.to_string(),
            status,
        });
    }
    Ok(())
}
