//! What to compare (the types, the seeds, the training, where it runs),
//! the type they are compared with, and the figures of one training run.

use super::probes::Learned;
use super::trajectory::Trajectory;
use crate::numeric::Numeric;
use crate::session::Target;
use crate::train::curve::CurvePoint;
use crate::train::robot::TrainConfig;
use crate::train::task::TaskFigures;
use lcs_nostd::Params;

/// The type every other is compared with.
pub const REFERENCE: Numeric = Numeric::F64;

/// The moving-window ratios whose first crossing the report gives.
pub const THRESHOLDS: [f64; 2] = [0.90, 0.95];

/// What to compare.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The types with a row in the report, in order.
    pub numerics: Vec<Numeric>,
    /// Seeds `1..=seeds` for each type.
    pub seeds: u64,
    /// The training; its `seed` is replaced by each run's.
    pub config: TrainConfig,
    /// Parameters of the classifier systems.
    pub params: Params,
    /// Where the listed types' controllers run (the reference runs in process).
    pub target: Target,
    /// Runs at once; default: the available cores in process, one over a device link.
    pub jobs: Option<usize>,
}

/// One training run's figures.
pub(crate) struct Run {
    pub(crate) numeric: Numeric,
    pub(crate) seed: u64,
    pub(crate) exploit: f64,
    pub(crate) cumulative: f64,
    pub(crate) reached: [Option<u64>; THRESHOLDS.len()],
    /// The frozen controller's task figures in the evaluation world.
    pub(crate) task: TaskFigures,
    /// The teacher's policy's, driving in the same world and episodes.
    pub(crate) teacher: TaskFigures,
    pub(crate) saturations: u64,
    pub(crate) rounding_losses: u64,
    pub(crate) trajectory: Trajectory,
    pub(crate) curve: Vec<CurvePoint>,
    pub(crate) learned: Learned,
}
