//! Building the firmware's programs (`firmware-stub/src/bin/`) and finding
//! their ELFs.

use crate::numeric::Numeric;
use crate::toolchain::{self, Toolchain, ToolchainError};
use std::path::PathBuf;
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
    pub fn run(&self, toolchain: &Toolchain, more: &[String]) -> Result<(), ToolchainError> {
        let (mut cargo, what) = self.cargo_build(toolchain, more);
        toolchain::run(&mut cargo, &what)
    }

    /// Runs `cargo build` with [`Build::args`], cargo's stdout on stderr, so
    /// that a task's stdout holds its results alone.
    pub fn run_stdout_on_stderr(&self, toolchain: &Toolchain) -> Result<(), ToolchainError> {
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
