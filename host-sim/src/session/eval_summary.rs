//! What `eval` reports of a rules file's frozen evaluations, as JSON:
//! [`EvalSummary`], the one builder of `eval`'s keys for the command line
//! and the Python package alike.

use super::text::{add_task_keys, legend_of, ratio_cell, seed_origin, task_legend, task_table};
use crate::output::JSON_SCHEMA;
use crate::report::rules_file::Header;
use crate::train::baseline::Baselines;
use crate::train::robot::{evaluation_seed, Evaluation, PerNode};
use lcs_nostd::robot::Node;
use serde_json::{json, Value};
use std::fmt::Write as _;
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

    /// `eval`'s report as text: the worlds and where their seed comes
    /// from, a row per map (and one over all of them), each system's own
    /// ratio, the task figures beside the baselines', and a legend entry
    /// for every column.
    pub fn text(&self) -> String {
        let all = self.merged();
        let h = self.header;
        let on_each = if self.evaluations.len() > 1 {
            " on each map"
        } else {
            ""
        };
        let origin = match self.same_seed_as_training() {
            true => format!("the training's evaluation world, {}", seed_origin(h.seed)),
            false => format!(
                "--seed; not the training's evaluation world, which is seed {} ({})",
                evaluation_seed(h.seed),
                seed_origin(h.seed)
            ),
        };
        let mut out = format!(
            "eval: {} ({} mode, {} strengths, trained {} steps with --seed {})\n\
             evaluation world: {}, seed {} ({origin}), {} frozen cycles{on_each}\n\n",
            self.rules,
            h.mode.name(),
            h.numeric,
            h.steps,
            h.seed,
            self.map_name,
            self.seed,
            self.evaluations.first().map_or(0, Evaluation::steps),
        );
        let _ = writeln!(
            out,
            "{:<28}  {:>8}  {:>8}  {:>8}  {:>7}",
            "map", "cycles", "exploit", "catches", "losses"
        );
        let mut row = |name: &str, e: &Evaluation| {
            let _ = writeln!(
                out,
                "{name:<28}  {:>8}  {:>8.4}  {:>8}  {:>7}",
                e.steps(),
                e.ratio(),
                e.catches,
                e.losses
            );
        };
        if self.evaluations.len() > 1 {
            for (i, e) in self.evaluations.iter().enumerate() {
                let name = match self.map_files.get(i) {
                    Some(file) => file.display().to_string(),
                    None => format!("generated map {}", i + 1),
                };
                row(&name, e);
            }
            row("all maps", &all);
        } else {
            row(self.map_name, &all);
        }
        let _ = write!(out, "\n{:<11}", "own ratio");
        for node in Node::ALL {
            let _ = write!(out, "  {:>8}", node.name());
        }
        let _ = write!(out, "\n{:<11}", "evaluation");
        for tally in all.nodes.values() {
            let _ = write!(out, "  {:>8}", ratio_cell(tally.ratio()));
        }
        let _ = writeln!(
            out,
            "\n\nstrength arithmetic: {} saturations, {} rounding losses (summed over the systems)\n",
            all.arith.saturations, all.arith.rounding_losses
        );
        out.push_str(&task_table(&all.task, self.baselines));
        out.push('\n');
        out + &legend_of(&[
            ("map", "the world evaluated: a map file, the built-in paper map, a generated map; all maps: every map's cycles together"),
            ("cycles", "frozen cycles in that world"),
            ("exploit", "the frozen controller's correct-move ratio: its own move, every cycle, against the teacher's"),
            ("catches", "objects caught, a lost one too (the world's count); losses: episodes not ended by a catch in which the object reached the lost radius"),
            ("own ratio", "each system's own output against the teacher's answer for its behaviour, over the frozen cycles; - for a system the controller lacks"),
            ("task", &task_legend()),
        ])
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
