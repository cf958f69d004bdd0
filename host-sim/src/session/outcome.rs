//! What a finished training run produced, [`TrainOutcome`]: what the
//! tables print and the files hold.

use crate::report::plot::WorldPicture;
use crate::train::baseline::Baselines;
use crate::train::robot::{Evaluation, PhaseReport, Speed};
use lcs_nostd::robot::NodeMap;
use lcs_nostd::{Params, Stats};

/// What a finished training run produced.
pub struct TrainOutcome {
    /// Per-phase figures.
    pub phases: Vec<PhaseReport>,
    /// The frozen controller's evaluation after the last phase.
    pub evaluation: Evaluation,
    /// The baseline policies' task figures in the same evaluation world.
    pub baselines: Baselines,
    /// The rules file's bytes.
    pub rules: Vec<u8>,
    /// The rules as text.
    pub rules_text: String,
    /// One evaluation episode, for the picture.
    pub picture: WorldPicture,
    /// The trained controller's counters, per node.
    pub stats: NodeMap<Stats>,
    /// Each system's mean specificity (`None` for a system the controller lacks).
    pub specificity: NodeMap<Option<f32>>,
    /// The classifier systems' parameters the run used.
    pub params: Params,
    /// Moves in the window of the curve's window ratio.
    pub window: usize,
    /// How fast it learned.
    pub speed: Speed,
    /// The rules file of the controller as each phase left it, in phase
    /// order (the last one's is [`TrainOutcome::rules`]).
    pub checkpoints: Vec<Vec<u8>>,
}
