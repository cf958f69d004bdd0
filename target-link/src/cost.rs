//! The target cost of the strength types ([`measure`]): flash of the
//! release link program and mean instructions of a learning step and of a
//! hierarchy learning cycle, per core, from thumb builds of the firmware
//! and the measure program run under QEMU with `-icount`. `host-sim
//! compare --target-cost` and `cargo xtask target-cost` both call it.

use crate::elf::{BoardNote, ElfError};
use crate::firmware::{figures_board, Build, M0, M4F};
use crate::measure::{ns_per_tick, ReadingError, Readings, ICOUNT_SHIFT};
use crate::numeric::Numeric;
use crate::qemu::QemuCommand;
use crate::run::{self, RunError};
use crate::size::Sizes;
use crate::toolchain::{thumb_target_dir, BuildError, Toolchain};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitStatus;
use std::time::Duration;

/// How long a measure run may take under QEMU.
const MEASURE_TIMEOUT: Duration = Duration::from_secs(300);

/// Why a target cost could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum CostError {
    /// No thumb toolchain, or a build failed.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// A built ELF could not be read.
    #[error(transparent)]
    Elf(#[from] ElfError),
    /// QEMU did not run the measure program to its end.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The measure program printed a malformed reading.
    #[error(transparent)]
    Readings(#[from] ReadingError),
    /// The measure program failed.
    #[error("{target} {}: the measure program failed ({status})", .numeric.name())]
    Failed {
        /// Its thumb target.
        target: &'static str,
        /// Its numeric type.
        numeric: Numeric,
        /// QEMU's exit status.
        status: ExitStatus,
    },
    /// The nop calibration is off: ticks do not become instructions.
    #[error("{target} {}: calibration {instructions:.1} instructions, want 1000", .numeric.name())]
    Calibration {
        /// Its thumb target.
        target: &'static str,
        /// Its numeric type.
        numeric: Numeric,
        /// What 1000 nops came out as.
        instructions: f64,
    },
}

/// A core the figures are measured for, each on its [`figures_board`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Core {
    /// The Cortex-M4F ([`M4F`]).
    M4f,
    /// The Cortex-M0 ([`M0`]).
    M0,
}

impl Core {
    /// Both cores.
    pub const ALL: [Core; 2] = [Core::M4f, Core::M0];

    /// Its name in the figures (`m4f`, `m0`).
    pub fn name(self) -> &'static str {
        match self {
            Core::M4f => "m4f",
            Core::M0 => "m0",
        }
    }

    /// Its thumb target.
    pub fn target(self) -> &'static str {
        match self {
            Core::M4f => M4F,
            Core::M0 => M0,
        }
    }
}

/// The target cost of one type; `None`: not measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TargetCost {
    /// Cortex-M4F: instructions of a hierarchy learning cycle (all five nodes learning).
    pub m4f_hierarchy_learn: Option<u64>,
    /// Cortex-M4F: instructions of one 64-classifier system's learning step.
    pub m4f_learn: Option<u64>,
    /// Cortex-M0: instructions of one 64-classifier system's learning step.
    pub m0_learn: Option<u64>,
    /// Cortex-M0 (QEMU micro:bit): instructions of a hierarchy learning
    /// cycle.
    pub m0_hierarchy_learn: Option<u64>,
    /// Cortex-M4F link firmware: flash bytes.
    pub m4f_flash: Option<u64>,
    /// Cortex-M0 link firmware: flash bytes.
    pub m0_flash: Option<u64>,
}

/// The metrics of a core, by the measure program's names (and flash), in
/// the order of [`TargetCost::of_core`].
pub const METRICS: [&str; 3] = ["flash", "learn", "hierarchy-learn"];

impl TargetCost {
    /// `core`'s figures, as [`METRICS`] names them.
    pub fn of_core(mut self, core: Core) -> [(&'static str, Option<u64>); 3] {
        let values = self.core_mut(core).map(|value| *value);
        [0, 1, 2].map(|i| (METRICS[i], values[i]))
    }

    /// `core`'s fields, in the order of [`METRICS`]: the one place that
    /// says which field holds which figure.
    fn core_mut(&mut self, core: Core) -> [&mut Option<u64>; 3] {
        match core {
            Core::M4f => [
                &mut self.m4f_flash,
                &mut self.m4f_learn,
                &mut self.m4f_hierarchy_learn,
            ],
            Core::M0 => [
                &mut self.m0_flash,
                &mut self.m0_learn,
                &mut self.m0_hierarchy_learn,
            ],
        }
    }
}

/// Measures each of `numerics` on each of `cores`: builds the release link
/// program and the measure program for the core's [`figures_board`] (in
/// `target/thumb/target-cost`, so that another thumb build running at the
/// same time cannot replace an ELF between its build and its run here),
/// reads the link program's flash, and runs the measure program under
/// QEMU. Progress and cargo's output go to stderr.
pub fn measure(
    numerics: &[Numeric],
    cores: &[Core],
) -> Result<Vec<(Numeric, TargetCost)>, CostError> {
    let toolchain = Toolchain::detect()?;
    let dir = thumb_target_dir().join("target-cost");
    let mut costs: Vec<(Numeric, TargetCost)> = numerics
        .iter()
        .map(|&numeric| (numeric, TargetCost::default()))
        .collect();
    for &core in cores {
        let target = core.target();
        for (numeric, cost) in &mut costs {
            let (numeric, [flash, learn, hierarchy_learn]) = (*numeric, cost.core_mut(core));
            let board = figures_board(target, numeric);
            let link = Build {
                board,
                target_dir: Some(dir.clone()),
                quiet: true,
                ..Build::release_bin(target, "link", numeric)
            };
            eprintln!(
                "target-cost: building link for {target} [{}]",
                numeric.name()
            );
            link.run_stdout_on_stderr(&toolchain)?;
            *flash = Some(Sizes::of_elf(&link.elf("link"))?.flash());
            eprintln!(
                "target-cost: building and measuring {} {} on {board}",
                core.name(),
                numeric.name()
            );
            let run = MeasureRun {
                target,
                numeric,
                board,
            };
            let (measured, status) = run_measure(&toolchain, run, Some(dir.clone()))?;
            if !status.success() {
                return Err(CostError::Failed {
                    target,
                    numeric,
                    status,
                });
            }
            let calibration = measured.readings.calibration(measured.ns_per_tick())?;
            if !calibration.ok {
                return Err(CostError::Calibration {
                    target,
                    numeric,
                    instructions: calibration.instructions,
                });
            }
            // `learn`: one system's learning step, no GA; `hierarchy-learn`:
            // a learning cycle of the hierarchy.
            *learn = measured.mean("learn");
            *hierarchy_learn = measured.mean("hierarchy-learn");
        }
    }
    Ok(costs)
}

/// One run of the measure program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeasureRun {
    /// The thumb target.
    pub target: &'static str,
    /// The numeric type.
    pub numeric: Numeric,
    /// The board.
    pub board: &'static str,
}

/// The results of one measure run.
#[derive(Debug, Clone)]
pub struct Measured {
    /// What ran.
    pub run: MeasureRun,
    /// The QEMU machine it ran on.
    pub machine: String,
    /// The core clock from the ELF's board note, in Hz.
    pub core_clock_hz: u64,
    /// The firmware's output.
    pub readings: Readings,
}

impl Measured {
    /// Nanoseconds per SysTick tick on this run's board.
    pub fn ns_per_tick(&self) -> f64 {
        ns_per_tick(self.core_clock_hz)
    }

    /// The mean instructions of figure `name`.
    pub fn mean(&self, name: &str) -> Option<u64> {
        self.readings.mean_instructions(name, self.ns_per_tick())
    }
}

/// Builds the measure program for `run` (quietly, cargo's output on
/// stderr; in `target_dir` if given) and runs it under QEMU with -icount;
/// its readings and QEMU's exit status, for the caller to judge.
pub fn run_measure(
    toolchain: &Toolchain,
    run: MeasureRun,
    target_dir: Option<PathBuf>,
) -> Result<(Measured, ExitStatus), CostError> {
    let build = Build {
        board: run.board,
        target_dir,
        quiet: true,
        ..Build::release_bin(run.target, "measure", run.numeric)
    };
    build.run_stdout_on_stderr(toolchain)?;
    let elf = build.elf("measure");
    let note = BoardNote::of_elf_file(&elf)?;
    let qemu = QemuCommand {
        icount_shift: Some(ICOUNT_SHIFT),
        ..run::for_elf(&elf)?
    };
    let (status, output) = run::output(&qemu, MEASURE_TIMEOUT)?;
    let readings = Readings::parse(&output)?;
    Ok((
        Measured {
            run,
            machine: qemu.machine,
            core_clock_hz: note.core_clock_hz,
            readings,
        },
        status,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_figure_has_its_field() {
        let cost = TargetCost {
            m4f_hierarchy_learn: Some(1),
            m4f_learn: Some(2),
            m0_learn: Some(3),
            m0_hierarchy_learn: Some(4),
            m4f_flash: Some(5),
            m0_flash: Some(6),
        };
        assert_eq!(
            cost.of_core(Core::M4f),
            [
                ("flash", Some(5)),
                ("learn", Some(2)),
                ("hierarchy-learn", Some(1))
            ]
        );
        assert_eq!(
            cost.of_core(Core::M0),
            [
                ("flash", Some(6)),
                ("learn", Some(3)),
                ("hierarchy-learn", Some(4))
            ]
        );
        assert_eq!(
            Core::ALL.map(|core| (core.name(), core.target())),
            [("m4f", M4F), ("m0", M0)]
        );
    }
}
