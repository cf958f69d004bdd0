//! Why a comparison cannot run or be written.

use crate::env::world::WorldError;
use crate::link::LinkSpec;
use crate::report::plot::PlotError;
use crate::report::rules_file::RulesError;
use crate::session::RobotError;
use std::path::PathBuf;

/// Why a comparison cannot run or be written.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// No seed to run.
    #[error("compare needs at least one seed")]
    NoSeeds,
    /// No numeric type to compare.
    #[error("compare needs at least one numeric type")]
    NoNumerics,
    /// A type listed twice.
    #[error("the numeric type {0} is listed twice")]
    Duplicate(&'static str),
    /// XCS nodes, which compare does not run (its probes load the
    /// classifier systems' rules files).
    #[error("compare does not take --xcs-nodes or --learner xcs: train runs XCS nodes (docs/architecture.md, \"XCS at the nodes\")")]
    XcsNodes,
    /// No job to run the runs on.
    #[error("compare needs at least one job")]
    NoJobs,
    /// A type with no firmware build for a `qemu` link.
    #[error(
        "no {0} link firmware to boot under QEMU: the built ones are i16f16 and f32 \
         (or give a firmware ELF)"
    )]
    NoFirmware(&'static str),
    /// A device link with no type to run on it (the f64 reference runs in process).
    #[error("the link {0} has nothing to run: f64 is the in-process reference, list another type")]
    NothingOnDevice(LinkSpec),
    /// Several runs at once on one device.
    #[error("the link {0} is one device: it takes one run at a time, not {1}")]
    DeviceJobs(LinkSpec, usize),
    /// Several types for one device build.
    #[error("{what} is one device build, so it takes one numeric type, not {count}")]
    OneDevice {
        /// The firmware or the link.
        what: String,
        /// Types listed.
        count: usize,
    },
    /// The thread pool could not be built.
    #[error("cannot start the thread pool: {0}")]
    Pool(#[from] rayon::ThreadPoolBuildError),
    /// A training run failed.
    #[error("{numeric} seed {seed}: {source}")]
    Run {
        /// Its type.
        numeric: &'static str,
        /// Its seed.
        seed: u64,
        /// Why.
        source: Box<RobotError>,
    },
    /// A trained rule base could not be read back (a bug: it was just written).
    #[error("{numeric} seed {seed}: the trained rules: {source}")]
    Rules {
        /// Its type.
        numeric: &'static str,
        /// Its seed.
        seed: u64,
        /// Why.
        source: RulesError,
    },
    /// The probe world could not be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The target cost could not be measured.
    #[error("target cost: {0}")]
    TargetCost(#[from] target_link::cost::CostError),
    /// A report file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}
