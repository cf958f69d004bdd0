//! Building the firmware's programs (`firmware-stub/src/bin/`) and finding
//! their ELFs.

use crate::numeric::Numeric;
use crate::qemu::{microbit_firmware_elf, xcs_firmware_elf, FIRMWARE_NUMERICS};
use crate::toolchain::{self, BuildError, Toolchain};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The Cortex-M4F target (hardware f32).
pub const M4F: &str = "thumbv7em-none-eabihf";
/// The Cortex-M0 target (soft float).
pub const M0: &str = "thumbv6m-none-eabi";
/// The board a build is for unless told otherwise (the crate's default feature).
pub const DEFAULT_BOARD: &str = "mps2-an386";
/// QEMU's BBC micro:bit (nRF51822, Cortex-M0, 16 KiB of RAM): the M0's
/// board (its feature `board-microbit`; QEMU's machine of the same name is
/// [`crate::qemu::MICROBIT`]).
pub const MICROBIT: &str = "microbit";

/// The board a core's figures (cycles, flash, RAM) of `numeric` are
/// measured on: the M0 on the micro:bit, the M4F on mps2-an386. `f64` on
/// the M0 too runs on mps2-an386: on the micro:bit the measure program's
/// self-test system's auctions leave less than its headroom of stack beside
/// the hierarchy.
pub fn figures_board(target: &str, numeric: Numeric) -> &'static str {
    if target == M0 && numeric != Numeric::F64 {
        MICROBIT
    } else {
        DEFAULT_BOARD
    }
}

/// The real board: the BBC micro:bit v2 (nRF52833, Cortex-M4F), flashed
/// with probe-rs; no QEMU machine.
pub const MICROBIT_V2: &str = "microbit-v2";

/// The firmware feature that picks `numeric` as the controller's strength
/// type, none for I16F16, the firmware's default.
pub fn numeric_feature(numeric: Numeric) -> Option<&'static str> {
    match numeric {
        Numeric::I16f16 => None,
        other => Some(other.name()),
    }
}

/// One cargo build of firmware programs.
#[derive(Debug, Clone)]
pub struct Build<'a> {
    /// The thumb target.
    pub target: &'a str,
    /// Release or debug profile.
    pub release: bool,
    /// The numeric type.
    pub numeric: Numeric,
    /// The board (a `board-*` feature).
    pub board: &'a str,
    /// The programs, all if empty.
    pub bins: Vec<&'a str>,
    /// More features.
    pub features: Vec<String>,
    /// A target directory of its own instead of `target/thumb`.
    pub target_dir: Option<PathBuf>,
    /// Pass `--quiet` to cargo.
    pub quiet: bool,
}

impl<'a> Build<'a> {
    /// A debug build of every program for `target` on the default board.
    pub fn new(target: &'a str) -> Self {
        Build {
            target,
            release: false,
            numeric: Numeric::I16f16,
            board: DEFAULT_BOARD,
            bins: Vec::new(),
            features: Vec::new(),
            target_dir: None,
            quiet: false,
        }
    }

    /// The same build of `bin` only, in release.
    pub fn release_bin(target: &'a str, bin: &'a str, numeric: Numeric) -> Self {
        Build {
            release: true,
            numeric,
            bins: vec![bin],
            ..Build::new(target)
        }
    }

    /// The cargo arguments after the subcommand.
    pub fn args(&self) -> Vec<String> {
        let mut args: Vec<String> =
            vec!["--manifest-path".into(), "firmware-stub/Cargo.toml".into()];
        if self.quiet {
            args.push("--quiet".into());
        }
        if self.release {
            args.push("--release".into());
        }
        args.extend(["--target".into(), self.target.into()]);
        for bin in &self.bins {
            args.extend(["--bin".into(), bin.to_string()]);
        }
        let mut features: Vec<String> = Vec::new();
        if self.board != DEFAULT_BOARD {
            args.push("--no-default-features".into());
            features.push(format!("board-{}", self.board));
        }
        features.extend(numeric_feature(self.numeric).map(String::from));
        features.extend(self.features.iter().cloned());
        if !features.is_empty() {
            args.extend(["--features".into(), features.join(",")]);
        }
        if let Some(dir) = &self.target_dir {
            args.extend(["--target-dir".into(), dir.display().to_string()]);
        }
        args
    }

    /// `cargo build` with [`Build::args`] and then `more`, and how an error
    /// names it.
    fn cargo_build(&self, toolchain: &Toolchain, more: &[String]) -> (Command, String) {
        let mut args = vec!["build".to_string()];
        args.extend(self.args());
        args.extend_from_slice(more);
        (toolchain.cargo(&args), format!("cargo {}", args.join(" ")))
    }

    /// Runs `cargo build` with [`Build::args`] and then `more`.
    pub fn run(&self, toolchain: &Toolchain, more: &[String]) -> Result<(), BuildError> {
        let (mut cargo, what) = self.cargo_build(toolchain, more);
        toolchain::run(&mut cargo, &what)
    }

    /// Runs `cargo build` with [`Build::args`], cargo's stdout on stderr, so
    /// that a task's stdout holds its results alone.
    pub fn run_stdout_on_stderr(&self, toolchain: &Toolchain) -> Result<(), BuildError> {
        let (mut cargo, what) = self.cargo_build(toolchain, &[]);
        toolchain::run(cargo.stdout(std::io::stderr()), &what)
    }

    /// Where the build puts program `bin`.
    pub fn elf(&self, bin: &str) -> PathBuf {
        let dir = self
            .target_dir
            .clone()
            .unwrap_or_else(toolchain::thumb_target_dir);
        dir.join(self.target)
            .join(if self.release { "release" } else { "debug" })
            .join(bin)
    }
}

/// Where the link program's release ELF for `numeric` is kept: where
/// host-sim's `--link qemu` and the HIL tests look for it.
pub fn link_elf(numeric: Numeric) -> PathBuf {
    crate::qemu::firmware_elf(numeric.name())
}

/// Every thumb build (`cargo xtask build-firmware`, and host-sim's `qemu`
/// link when its firmware is missing): lcs-nostd for both targets, every
/// firmware program in debug for every board, and the release link
/// program, whose ELFs for QEMU go to [`link_elf`] and
/// [`microbit_firmware_elf`]. `echo` gets each cargo command before it
/// runs; cargo's output goes to stderr.
pub fn build_all(toolchain: &Toolchain, echo: &mut dyn FnMut(&str)) -> Result<(), BuildError> {
    let mut build = |args: &[String]| {
        let what = format!("cargo build {}", args.join(" "));
        echo(&format!("+ {what}"));
        let mut all = vec!["build".to_string()];
        all.extend_from_slice(args);
        // Cargo's stdout on stderr: the echo is all a caller's stdout gets.
        toolchain::run(toolchain.cargo(&all).stdout(std::io::stderr()), &what)
    };
    // -p keeps the root workspace's host-only members out.
    let lib = |target: &str, features: &[&str]| {
        let mut args: Vec<String> = ["--manifest-path", "lcs-nostd/Cargo.toml", "-p", "lcs-nostd"]
            .map(String::from)
            .into();
        args.extend(["--target".into(), target.into()]);
        if !features.is_empty() {
            args.extend(["--features".into(), features.join(",")]);
        }
        args
    };
    build(&lib(M4F, &[]))?;
    build(&lib(M4F, &["defmt"]))?;
    build(&lib(M0, &[]))?;

    // Every program (debug). The other boards first: the builds for the
    // default board that follow leave their ELFs where `cargo xtask run`
    // and `qemu` look (target/thumb/<target>/debug/<program>). The
    // micro:bit v2 is built, not run: it needs the board.
    let microbit = Build {
        board: MICROBIT,
        ..Build::new(M0)
    };
    build(&microbit.args())?;
    build(&Build::new(M0).args())?;
    let microbit_v2 = Build {
        board: MICROBIT_V2,
        ..Build::new(M4F)
    };
    build(&microbit_v2.args())?;
    build(&Build::new(M4F).args())?;

    // The link program (release): the micro:bit v2's, then one ELF per
    // numeric type on the default board for the HIL tests.
    let link_v2 = Build {
        board: MICROBIT_V2,
        ..Build::release_bin(M4F, "link", Numeric::I16f16)
    };
    build(&link_v2.args())?;
    // With XCS nodes first, so that the release link program left in the
    // target directory is the plain one, as before.
    for numeric in FIRMWARE_NUMERICS {
        let link = Build {
            features: vec!["xcs".into()],
            ..Build::release_bin(M4F, "link", numeric)
        };
        build(&link.args())?;
        copy_atomically(&link.elf("link"), &xcs_firmware_elf(numeric.name()))?;
    }
    for numeric in FIRMWARE_NUMERICS {
        let link = Build::release_bin(M4F, "link", numeric);
        build(&link.args())?;
        copy_atomically(&link.elf("link"), &link_elf(numeric))?;
    }
    // The Cortex-M0 link, on QEMU's micro:bit: its HIL lockstep test.
    let link_m0 = Build {
        board: MICROBIT,
        ..Build::release_bin(M0, "link", Numeric::I16f16)
    };
    build(&link_m0.args())?;
    copy_atomically(&link_m0.elf("link"), &microbit_firmware_elf())
}

/// Copies `from` to `to` through a temporary file (creating `to`'s
/// directory), so that a reader of `to` sees the old file or the new one,
/// never half of one.
fn copy_atomically(from: &Path, to: &Path) -> Result<(), BuildError> {
    let write = |source| BuildError::Write {
        path: to.to_owned(),
        source,
    };
    if let Some(dir) = to.parent() {
        std::fs::create_dir_all(dir).map_err(write)?;
    }
    let partial = to.with_extension("elf.partial");
    std::fs::copy(from, &partial).map_err(write)?;
    std::fs::rename(&partial, to).map_err(write)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_core_is_measured_on_its_board() {
        assert_eq!(figures_board(M4F, Numeric::I16f16), DEFAULT_BOARD);
        assert_eq!(figures_board(M0, Numeric::F32), MICROBIT);
        assert_eq!(figures_board(M0, Numeric::F64), DEFAULT_BOARD);
    }

    #[test]
    fn build_arguments_pick_board_and_numeric_features() {
        let default = Build::new(M4F);
        assert_eq!(
            default.args().join(" "),
            "--manifest-path firmware-stub/Cargo.toml --target thumbv7em-none-eabihf"
        );
        let microbit = Build {
            board: MICROBIT,
            quiet: true,
            ..Build::release_bin(M0, "measure", Numeric::F32)
        };
        assert_eq!(
            microbit.args().join(" "),
            "--manifest-path firmware-stub/Cargo.toml --quiet --release \
             --target thumbv6m-none-eabi --bin measure --no-default-features \
             --features board-microbit,f32"
        );
        assert!(microbit
            .elf("measure")
            .ends_with("target/thumb/thumbv6m-none-eabi/release/measure"));
    }

    #[test]
    fn every_type_but_the_default_is_a_firmware_feature() {
        use clap::ValueEnum;
        let features: Vec<_> = Numeric::value_variants()
            .iter()
            .map(|&n| numeric_feature(n))
            .collect();
        assert_eq!(features, [None, Some("i20f12"), Some("f32"), Some("f64")]);
    }

    #[test]
    fn the_link_elves_keep_their_paths() {
        assert!(link_elf(Numeric::I16f16).ends_with("target/thumb/elf/firmware-stub-i16f16.elf"));
        assert!(link_elf(Numeric::F32).ends_with("target/thumb/elf/firmware-stub-f32.elf"));
    }
}
