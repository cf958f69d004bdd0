//! Building the firmware's programs (`firmware-stub/src/bin/`) and finding
//! their ELFs.

use crate::error::{Context, Result};
use crate::toolchain::{self, Toolchain};
use std::path::{Path, PathBuf};

/// The Cortex-M4F target (hardware f32).
pub const M4F: &str = "thumbv7em-none-eabihf";
/// The Cortex-M0 target (soft float).
pub const M0: &str = "thumbv6m-none-eabi";
/// The board a build is for unless told otherwise (the crate's default feature).
pub const DEFAULT_BOARD: &str = "mps2-an386";
/// The real board: the BBC micro:bit v2 (nRF52833, Cortex-M4F), flashed
/// with probe-rs; no QEMU machine.
pub const MICROBIT_V2: &str = "microbit-v2";
/// Where the link program's release ELFs are kept, one per numeric type
/// (host-sim's `--link qemu` and the HIL tests boot them).
pub const LINK_ELF_DIR: &str = "target/thumb/elf";

/// The controller's numeric type: a firmware feature, I16F16 without one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Numeric {
    /// I16F16 fixed point (the default).
    I16f16,
    /// I20F12 fixed point.
    I20f12,
    /// f32.
    F32,
    /// f64 (soft float everywhere).
    F64,
}

impl Numeric {
    /// All four, in `target-cost`'s order.
    pub const ALL: [Numeric; 4] = [Numeric::I16f16, Numeric::I20f12, Numeric::F32, Numeric::F64];

    /// The name the firmware and host-sim use.
    pub fn name(self) -> &'static str {
        match self {
            Numeric::I16f16 => "i16f16",
            Numeric::I20f12 => "i20f12",
            Numeric::F32 => "f32",
            Numeric::F64 => "f64",
        }
    }

    /// The firmware feature, none for the default type.
    pub fn feature(self) -> Option<&'static str> {
        match self {
            Numeric::I16f16 => None,
            other => Some(other.name()),
        }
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
        features.extend(self.numeric.feature().map(String::from));
        features.extend(self.features.iter().cloned());
        if !features.is_empty() {
            args.extend(["--features".into(), features.join(",")]);
        }
        if let Some(dir) = &self.target_dir {
            args.extend(["--target-dir".into(), dir.display().to_string()]);
        }
        args
    }

    /// Runs `cargo build` with [`Build::args`].
    pub fn run(&self, toolchain: &Toolchain) -> Result<()> {
        let mut args = vec!["build".to_string()];
        args.extend(self.args());
        toolchain::run(
            &mut toolchain.cargo(&args),
            &format!("cargo {}", args.join(" ")),
        )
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

/// Where the link program's release ELF for `numeric` is kept.
pub fn link_elf(numeric: Numeric) -> PathBuf {
    toolchain::root()
        .join(LINK_ELF_DIR)
        .join(format!("firmware-stub-{}.elf", numeric.name()))
}

/// Reads an ELF file.
pub fn read_elf(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).context(|| format!("cannot read {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn build_arguments_pick_board_and_numeric_features() {
        let default = Build::new(M4F);
        assert_eq!(
            default.args().join(" "),
            "--manifest-path firmware-stub/Cargo.toml --target thumbv7em-none-eabihf"
        );
        let microbit = Build {
            board: "microbit",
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
    fn the_link_elves_keep_their_paths() {
        assert!(link_elf(Numeric::I16f16).ends_with("target/thumb/elf/firmware-stub-i16f16.elf"));
        assert!(link_elf(Numeric::F32).ends_with("target/thumb/elf/firmware-stub-f32.elf"));
    }
}
