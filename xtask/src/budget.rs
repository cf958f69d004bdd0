//! `budget-check`: the instruction budget that CI holds. QEMU's `-icount`
//! makes the measure program's counts deterministic, so a cycle that grows
//! is a change in the code, not noise. The budget lives in one file,
//! [`BUDGET_FILE`]; `--update` rewrites it with the measured figures, on
//! purpose and in the same commit as the change that moved them.

use crate::error::{bail, Context, Result};
use std::path::{Path, PathBuf};
use target_link::cost::{run_measure, MeasureRun};
use target_link::firmware::{figures_board, M0, M4F};
use target_link::toolchain::Toolchain;
use target_link::Numeric;

/// The budget file, from the repository root.
pub const BUDGET_FILE: &str = "xtask/cycle-budget.toml";

/// The measure program's figures a budget holds, by their names there (the
/// XCS ones with the board's slots: 400 on the M4F, 64 on the micro:bit;
/// the XCS hierarchy's on the M4F only).
pub const FIGURES: [&str; 8] = [
    "hierarchy-learn",
    "hierarchy-exploit",
    "learn",
    "exploit",
    "xcs-learn",
    "xcs-exploit",
    "xcs-hierarchy-learn",
    "xcs-hierarchy-exploit",
];

/// The cores a budget holds, each measured as `I16F16` on its
/// [`figures_board`].
pub const CORES: [(&str, &str); 2] = [("m4f", M4F), ("m0", M0)];

/// The recorded budget.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// How far above its budget a figure may rise, in percent.
    pub tolerance_percent: f64,
    /// Mean instructions of each figure, per core, I16F16.
    pub m4f: Figures,
    /// As `m4f`, for the Cortex-M0.
    pub m0: Figures,
}

/// Mean instructions of the measure program's figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Figures {
    /// A hierarchy cycle with all five systems learning.
    pub hierarchy_learn: u64,
    /// A frozen hierarchy cycle.
    pub hierarchy_exploit: u64,
    /// One system's learning step, no GA.
    pub learn: u64,
    /// One system's exploit step.
    pub exploit: u64,
    /// XCS on the 6-multiplexer (the board's slots, `N`: 400 on the M4F,
    /// 64 on the micro:bit): an explore trial, its update and GA included;
    /// `None` where it is not measured.
    #[serde(default)]
    pub xcs_learn: Option<u64>,
    /// XCS on the 6-multiplexer: an exploit trial (a decision; the measure
    /// program's exploit trials update nothing, `XcsParams::DEFAULT`).
    #[serde(default)]
    pub xcs_exploit: Option<u64>,
    /// The default command's controller, XCS at `AVOID` and `FINAL`
    /// (`lcs_nostd::robot::XcsHierarchy`): a learning cycle; `None` where
    /// it is not measured (the micro:bit does not hold it).
    #[serde(default)]
    pub xcs_hierarchy_learn: Option<u64>,
    /// The same controller's frozen cycle.
    #[serde(default)]
    pub xcs_hierarchy_exploit: Option<u64>,
}

impl Figures {
    /// The figure called `name` in [`FIGURES`].
    pub fn get(&self, name: &str) -> Option<u64> {
        match name {
            "hierarchy-learn" => Some(self.hierarchy_learn),
            "hierarchy-exploit" => Some(self.hierarchy_exploit),
            "learn" => Some(self.learn),
            "exploit" => Some(self.exploit),
            "xcs-learn" => self.xcs_learn,
            "xcs-exploit" => self.xcs_exploit,
            "xcs-hierarchy-learn" => self.xcs_hierarchy_learn,
            "xcs-hierarchy-exploit" => self.xcs_hierarchy_exploit,
            _ => None,
        }
    }

    fn from_measured(mut mean: impl FnMut(&str) -> Result<u64>) -> Result<Self> {
        Ok(Self {
            hierarchy_learn: mean("hierarchy-learn")?,
            hierarchy_exploit: mean("hierarchy-exploit")?,
            learn: mean("learn")?,
            exploit: mean("exploit")?,
            xcs_learn: mean("xcs-learn").ok(),
            xcs_exploit: mean("xcs-exploit").ok(),
            xcs_hierarchy_learn: mean("xcs-hierarchy-learn").ok(),
            xcs_hierarchy_exploit: mean("xcs-hierarchy-exploit").ok(),
        })
    }
}

impl Budget {
    /// Reads a budget, refusing a tolerance outside 0 to 100 percent and a
    /// zero figure.
    pub fn parse(text: &str) -> Result<Self> {
        let budget: Budget = toml::from_str(text).context(|| BUDGET_FILE.to_string())?;
        if !(0.0..=100.0).contains(&budget.tolerance_percent) {
            bail!(
                "{BUDGET_FILE}: tolerance_percent {} is outside 0 to 100",
                budget.tolerance_percent
            );
        }
        for (core, figures) in [("m4f", &budget.m4f), ("m0", &budget.m0)] {
            for name in FIGURES {
                if figures.get(name) == Some(0) {
                    bail!("{BUDGET_FILE}: [{core}] {name} is 0");
                }
            }
        }
        Ok(budget)
    }

    /// The budget as its file says it, with the measured `m4f` and `m0`.
    pub fn render(tolerance_percent: f64, m4f: &Figures, m0: &Figures) -> String {
        // Every figure the core has, in FIGURES' order.
        let table = |core: &str, f: &Figures| {
            let mut table = format!("[{core}]\n");
            for name in FIGURES {
                if let Some(value) = f.get(name) {
                    table.push_str(&format!("{name} = {value}\n"));
                }
            }
            table
        };
        format!(
            "# The instruction budget CI holds (`cargo xtask budget-check`, run by\n\
             # scripts/test-all): mean instructions of the measure program's figures,\n\
             # I16F16, counted by QEMU -icount (the M4F on mps2-an386, the M0 on the\n\
             # micro:bit). The check fails when a figure rises more than\n\
             # tolerance_percent above its budget. Change it on purpose, with the\n\
             # change that moved it: `cargo xtask budget-check --update` writes\n\
             # the measured figures here.\n\
             tolerance_percent = {tolerance_percent}\n\n{}\n{}",
            table("m4f", m4f),
            table("m0", m0)
        )
    }

    /// Compares `measured` with the budget: one line per figure, and whether
    /// every figure is within its budget plus the tolerance.
    pub fn judge(&self, core: &str, measured: &Figures) -> (Vec<String>, bool) {
        let budget = if core == "m4f" { &self.m4f } else { &self.m0 };
        let mut lines = Vec::new();
        let mut ok = true;
        for name in FIGURES {
            let (limit, value) = match (budget.get(name), measured.get(name)) {
                (Some(limit), Some(value)) => (limit, value),
                (Some(limit), None) => {
                    ok = false;
                    lines.push(format!(
                        "  {core:<4} {name:<18} not measured, budget {limit:>9}: MISSING"
                    ));
                    continue;
                }
                (None, _) => continue,
            };
            let change = 100.0 * (value as f64 - limit as f64) / limit as f64;
            let verdict = if change > self.tolerance_percent {
                ok = false;
                "OVER BUDGET"
            } else if change < -self.tolerance_percent {
                "below budget: lower it (--update)"
            } else {
                "ok"
            };
            lines.push(format!(
                "  {core:<4} {name:<18} {value:>9} instr, budget {limit:>9} ({change:+.1}%): {verdict}"
            ));
        }
        (lines, ok)
    }
}

fn budget_path() -> PathBuf {
    target_link::qemu::repository().join(BUDGET_FILE)
}

/// Measures the figures of each core and checks them against the budget
/// file, or with `update` rewrites the file with them. Exit status 1 when a
/// figure is over budget.
pub fn check(update: bool) -> Result<i32> {
    let path = budget_path();
    let text = std::fs::read_to_string(&path).context(|| format!("reading {}", path.display()));
    let budget = match (text, update) {
        (Ok(text), _) => Some(Budget::parse(&text)?),
        (Err(_), true) => None,
        (Err(error), false) => return Err(error),
    };
    let toolchain = Toolchain::detect()?;
    let mut measured = Vec::new();
    for (core, target) in CORES {
        eprintln!("budget-check: building and measuring {core} i16f16");
        let run = MeasureRun {
            target,
            numeric: Numeric::I16f16,
            board: figures_board(target, Numeric::I16f16),
        };
        let (run, status) = run_measure(&toolchain, run, None)?;
        if !status.success() {
            bail!("{core}: the measure program failed ({status})");
        }
        let calibration = run.readings.calibration(run.ns_per_tick())?;
        if !calibration.ok {
            bail!(
                "{core}: the calibration gives {:.1} instructions for 1000 nops: \
                 the ticks-to-instructions formula does not hold, so no figure can be judged",
                calibration.instructions
            );
        }
        let figures = Figures::from_measured(|name| {
            run.mean(name)
                .ok_or_else(|| crate::error::Error(format!("{core}: no `{name}` figure measured")))
        })?;
        measured.push((core, figures));
    }
    let [(_, m4f), (_, m0)] = [measured[0], measured[1]];
    if update {
        let tolerance = budget.as_ref().map_or(5.0, |b| b.tolerance_percent);
        let text = Budget::render(tolerance, &m4f, &m0);
        write_replacing(&path, &text).context(|| format!("writing {}", path.display()))?;
        println!("budget-check: wrote {BUDGET_FILE}");
        return Ok(0);
    }
    let budget = budget.expect("read above when not updating");
    let mut ok = true;
    println!(
        "budget-check: mean instructions against {BUDGET_FILE} (+{}% allowed)",
        budget.tolerance_percent
    );
    for (core, figures) in &measured {
        let (lines, within) = budget.judge(core, figures);
        for line in lines {
            println!("{line}");
        }
        ok &= within;
    }
    if !ok {
        println!(
            "budget-check: over budget. If the rise is meant, record it with \
             `cargo xtask budget-check --update` and say why in the commit."
        );
        return Ok(1);
    }
    Ok(0)
}

/// Writes `text` to `path` through a temporary file renamed over it, so
/// the budget file is never half written.
fn write_replacing(path: &Path, text: &str) -> std::io::Result<()> {
    let temporary = path.with_extension("toml.tmp");
    std::fs::write(&temporary, text)?;
    std::fs::rename(&temporary, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIGS: Figures = Figures {
        hierarchy_learn: 1000,
        hierarchy_exploit: 400,
        learn: 300,
        exploit: 100,
        xcs_learn: Some(2000),
        xcs_exploit: Some(500),
        xcs_hierarchy_learn: Some(40_000),
        xcs_hierarchy_exploit: Some(9000),
    };

    #[test]
    fn a_budgeted_figure_not_measured_fails() {
        let budget = Budget {
            tolerance_percent: 5.0,
            m4f: FIGS,
            m0: Figures {
                xcs_learn: None,
                xcs_exploit: None,
                xcs_hierarchy_learn: None,
                xcs_hierarchy_exploit: None,
                ..FIGS
            },
        };
        let unmeasured = Figures {
            xcs_learn: None,
            ..FIGS
        };
        let (lines, ok) = budget.judge("m4f", &unmeasured);
        assert!(
            !ok && lines.iter().any(|l| l.contains("MISSING")),
            "{lines:?}"
        );
        // Not budgeted on the M0: nothing to judge.
        let (lines, ok) = budget.judge("m0", &unmeasured);
        assert!(ok && lines.len() == 4, "{lines:?}");
        let text = Budget::render(5.0, &FIGS, &budget.m0);
        assert_eq!(Budget::parse(&text).unwrap(), budget);
    }

    #[test]
    fn a_rendered_budget_reads_back() {
        let text = Budget::render(5.0, &FIGS, &Figures { learn: 301, ..FIGS });
        let budget = Budget::parse(&text).unwrap();
        assert_eq!(budget.tolerance_percent, 5.0);
        assert_eq!(budget.m4f, FIGS);
        assert_eq!(budget.m0.learn, 301);
    }

    #[test]
    fn the_budget_file_is_what_update_writes() {
        let text = include_str!("../cycle-budget.toml");
        let budget = Budget::parse(text).unwrap();
        let rendered = Budget::render(budget.tolerance_percent, &budget.m4f, &budget.m0);
        assert_eq!(rendered, text);
    }

    #[test]
    fn a_rise_past_the_tolerance_fails_and_a_smaller_one_passes() {
        let budget = Budget {
            tolerance_percent: 5.0,
            m4f: FIGS,
            m0: FIGS,
        };
        let (_, ok) = budget.judge(
            "m4f",
            &Figures {
                hierarchy_learn: 1050,
                ..FIGS
            },
        );
        assert!(ok, "exactly 5% is allowed");
        let (lines, ok) = budget.judge(
            "m4f",
            &Figures {
                hierarchy_learn: 1051,
                ..FIGS
            },
        );
        assert!(!ok);
        assert!(lines[0].contains("OVER BUDGET"), "{lines:?}");
        let (lines, ok) = budget.judge(
            "m0",
            &Figures {
                exploit: 50,
                ..FIGS
            },
        );
        assert!(ok, "a fall passes");
        assert!(lines[3].contains("lower it"), "{lines:?}");
    }

    #[test]
    fn bad_budgets_are_refused() {
        let good = Budget::render(5.0, &FIGS, &FIGS);
        assert!(
            Budget::parse(&good.replace("tolerance_percent = 5", "tolerance_percent = 500"))
                .is_err()
        );
        assert!(Budget::parse(&good.replace("learn = 300", "learn = 0")).is_err());
        assert!(Budget::parse(&good.replace("exploit = 100", "exploot = 100")).is_err());
        assert!(Budget::parse("tolerance_percent = 5").is_err());
    }
}
