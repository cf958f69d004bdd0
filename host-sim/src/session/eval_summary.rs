//! What `eval` reports of a rules file's frozen evaluations, as JSON:
//! [`EvalSummary`], the one builder of `eval`'s keys for the command line
//! and the Python package alike.

use super::text::add_task_keys;
use crate::output::JSON_SCHEMA;
use crate::report::rules_file::Header;
use crate::train::baseline::Baselines;
use crate::train::robot::{evaluation_seed, Evaluation, PerNode};
use serde_json::{json, Value};
use std::path::PathBuf;

/// A rules file's frozen evaluations ([`super::eval_file`]'s results) and
/// the worlds they ran in.
#[derive(Clone, Copy, Debug)]
pub struct EvalSummary<'a> {
    /// The rules file, as its user named it.
    pub rules: &'a str,
    /// Its header.
    pub header: &'a Header,
    /// The evaluation worlds' seed.
    pub seed: u64,
    /// One evaluation per map.
    pub evaluations: &'a [Evaluation],
    /// The baseline policies' figures in the same worlds.
    pub baselines: &'a Baselines,
    /// The world's name: the map's, or how many maps.
    pub map_name: &'a str,
    /// The map files, one evaluation each (none: one map, or generated maps).
    pub map_files: &'a [PathBuf],
    /// Whether the maps were generated.
    pub generated: bool,
}

impl EvalSummary<'_> {
    /// The evaluations on every map as one.
    pub fn merged(&self) -> Evaluation {
        self.evaluations
            .iter()
            .fold(Evaluation::default(), |all, e| all.merged(e))
    }

    /// Whether the worlds are the ones the training evaluated in.
    pub fn same_seed_as_training(&self) -> bool {
        self.seed == evaluation_seed(self.header.seed)
    }

    /// The figures `eval` prints one a line: the settings, the merged
    /// evaluation and, over several maps, each map's.
    pub fn figures(&self) -> Value {
        let eval = self.merged();
        let mut summary = json!({
            "rules": self.rules, "mode": self.header.mode.name(), "numeric": self.header.numeric,
            "map": self.map_name, "seed": self.seed,
            "same_seed_as_training": self.same_seed_as_training(),
            "maps": self.evaluations.len(), "steps": eval.steps(), "exploit_correct_ratio": eval.ratio(),
            "catches": eval.catches, "losses": eval.losses,
            "node_exploit_ratios": PerNode(eval.nodes),
            "saturations": eval.arith.saturations, "rounding_losses": eval.arith.rounding_losses,
        });
        if self.generated || !self.map_files.is_empty() {
            summary["map_ratios"] = json!(self
                .evaluations
                .iter()
                .map(Evaluation::ratio)
                .collect::<Vec<_>>());
        }
        if !self.map_files.is_empty() {
            summary["map_files"] = json!(self
                .map_files
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>());
            summary["map_catches_per_1000"] = json!(self
                .evaluations
                .iter()
                .map(|e| e.task.catches_per_1000())
                .collect::<Vec<_>>());
        }
        summary
    }

    /// `eval --json`'s object: [`EvalSummary::figures`] and the task keys
    /// of the controller and the baselines ([`add_task_keys`]).
    pub fn json(&self) -> Value {
        let mut summary = self.figures();
        add_task_keys(&mut summary, &self.merged().task, self.baselines);
        summary["schema"] = json!(JSON_SCHEMA);
        summary
    }
}
