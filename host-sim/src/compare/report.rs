//! The comparison's report: spreads over the seeds, the table, the
//! columns' meaning, the curves and the files.

use super::comparison::{Comparison, Run, REFERENCE, THRESHOLDS};
use super::error::CompareError;
use super::probes::{jaccard, Learned};
use crate::numeric::Numeric;
use crate::output::JSON_SCHEMA;
use crate::report::plot::{self, BandPanel, BandPoint, BandSeries, PanelKind};
use crate::train::curve::CurvePoint;
use crate::train::robot::TrainMode;
use serde::Serialize;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

/// The median of `values`; `None` when there are none.
pub(crate) fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some((sorted[n / 2 - 1] + sorted[n / 2]) / 2.0),
    }
}

/// Mean, range and sample standard deviation of a set of figures (all NaN,
/// `null` in JSON, for an empty set).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
    /// Sample standard deviation (0 for one value).
    pub sd: f64,
}

impl Spread {
    /// The spread of `values`.
    pub fn of(values: &[f64]) -> Spread {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let squares = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        Spread {
            mean,
            min: values.iter().copied().fold(f64::NAN, f64::min),
            max: values.iter().copied().fold(f64::NAN, f64::max),
            sd: match values.len() {
                0 => f64::NAN,
                1 => 0.0,
                _ => (squares / (n - 1.0)).sqrt(),
            },
        }
    }
}

/// When a threshold was reached.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Reached {
    /// The window ratio reached.
    pub threshold: f64,
    /// Median step over the seeds that reached it (per seed the steps are
    /// often far apart: in modular training a seed reaches the threshold
    /// in level 1 or only in level 3).
    pub median_step: Option<f64>,
    /// Mean step over the seeds that reached it.
    pub mean_step: Option<f64>,
    /// Seeds that reached it.
    pub seeds: usize,
}

/// Where the trajectories leave the reference's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Divergence {
    /// Mean first differing step over the seeds that diverged.
    pub mean_step: Option<f64>,
    /// The earliest first differing step.
    pub min_step: Option<u64>,
    /// Seeds whose trajectory never left the reference's.
    pub never: usize,
}

/// Agreement of the learned rule bases with the reference's, over the seeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// Share of probe percepts with the same frozen move.
    pub moves: Spread,
    /// Jaccard index of the (condition, action) pairs, mean over the nodes.
    pub rules: Spread,
}

/// The target cost of one type, measured by `target_link::cost`.
pub use target_link::cost::TargetCost;

/// One row of the report: one strength type over its seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The type.
    pub numeric: Numeric,
    /// Frozen exploit correct-move ratio.
    pub exploit: Spread,
    /// Mean exploit ratio minus the reference's, in percentage points.
    pub exploit_vs_reference_pp: f64,
    /// The paper's cumulative ratio at the end of training.
    pub cumulative: Spread,
    /// The frozen controller's catches per 1000 cycles of the evaluation world.
    pub catches_per_1000: Spread,
    /// The teacher's policy's catches per 1000 cycles, driving in the same
    /// world and episodes.
    pub teacher_catches_per_1000: Spread,
    /// The controller's catches per 1000 over the teacher's, over the seeds
    /// on which the teacher caught anything.
    pub catch_rate_vs_teacher: Spread,
    /// The controller's stuck episodes in the evaluation.
    pub stuck_episodes: Spread,
    /// First full window at 90 %.
    pub steps_to_90: Reached,
    /// First full window at 95 %.
    pub steps_to_95: Reached,
    /// Saturations, summed over the nodes, mean per run.
    pub saturations: f64,
    /// Rounding losses, summed over the nodes, mean per run.
    pub rounding_losses: f64,
    /// Where the trajectories leave the reference's (`None` in the reference's row).
    pub divergence: Option<Divergence>,
    /// Agreement with the reference's rule bases (`None` in the reference's row).
    pub agreement: Option<Agreement>,
    /// Cost on the target.
    pub target_cost: TargetCost,
}

impl Row {
    /// The row of `numeric` from its `runs`, each against the `reference`
    /// run of the same seed.
    fn of(numeric: Numeric, runs: &[&Run], reference: &[&Run]) -> Row {
        let mean_exploit = |runs: &[&Run]| Spread::of(&collect(runs, |r| r.exploit)).mean;
        let pairs = pairs_by_seed(runs, reference);
        let against = numeric != REFERENCE;
        Row {
            numeric,
            exploit: Spread::of(&collect(runs, |r| r.exploit)),
            exploit_vs_reference_pp: (mean_exploit(runs) - mean_exploit(reference)) * 100.0,
            cumulative: Spread::of(&collect(runs, |r| r.cumulative)),
            catches_per_1000: Spread::of(&collect(runs, |r| r.task.catches_per_1000())),
            teacher_catches_per_1000: Spread::of(&collect(runs, |r| r.teacher.catches_per_1000())),
            catch_rate_vs_teacher: Spread::of(
                &runs
                    .iter()
                    .filter_map(|r| r.task.catch_rate_vs(&r.teacher))
                    .collect::<Vec<_>>(),
            ),
            stuck_episodes: Spread::of(&collect(runs, |r| r.task.stuck_episodes as f64)),
            steps_to_90: Reached::of(runs, 0),
            steps_to_95: Reached::of(runs, 1),
            saturations: Spread::of(&collect(runs, |r| r.saturations as f64)).mean,
            rounding_losses: Spread::of(&collect(runs, |r| r.rounding_losses as f64)).mean,
            divergence: against.then(|| Divergence::of(&pairs)),
            agreement: against.then(|| Agreement::of(&pairs)),
            target_cost: TargetCost::default(),
        }
    }
}

impl Reached {
    /// When `runs` first met threshold `i` of [`THRESHOLDS`].
    fn of(runs: &[&Run], i: usize) -> Reached {
        let steps: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.reached[i].map(|s| s as f64))
            .collect();
        Reached {
            threshold: THRESHOLDS[i],
            median_step: median(&steps),
            mean_step: (!steps.is_empty()).then(|| Spread::of(&steps).mean),
            seeds: steps.len(),
        }
    }
}

impl Divergence {
    /// Where each run of `pairs` left its reference's trajectory.
    fn of(pairs: &[(&Run, &Run)]) -> Divergence {
        let steps: Vec<u64> = pairs
            .iter()
            .filter_map(|(r, f)| r.trajectory.first_divergence(&f.trajectory))
            .collect();
        let mean = Spread::of(&steps.iter().map(|&d| d as f64).collect::<Vec<_>>()).mean;
        Divergence {
            mean_step: (!steps.is_empty()).then_some(mean),
            min_step: steps.iter().copied().min(),
            never: pairs.len() - steps.len(),
        }
    }
}

impl Agreement {
    /// How far each run of `pairs` learned what its reference learned.
    fn of(pairs: &[(&Run, &Run)]) -> Agreement {
        let over = |figure: fn(&Learned, &Learned) -> f64| {
            let values: Vec<f64> = pairs
                .iter()
                .map(|(r, f)| figure(&r.learned, &f.learned))
                .collect();
            Spread::of(&values)
        };
        Agreement {
            moves: over(move_agreement),
            rules: over(rule_overlap),
        }
    }
}

/// A curve point over the seeds of one type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveBand {
    /// Step.
    pub step: u64,
    /// The cumulative ratio over the seeds.
    pub cumulative: Spread,
    /// The moving-window ratio over the seeds.
    pub window: Spread,
}

/// The comparison's results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Training mode.
    pub mode: TrainMode,
    /// Learning cycles per run.
    pub steps: u64,
    /// Seeds per type.
    pub seeds: u64,
    /// Where the listed types ran.
    pub link: String,
    /// The reference type.
    pub reference: Numeric,
    /// Probe percepts per seed.
    pub probes: Spread,
    /// One per type.
    pub rows: Vec<Row>,
    /// Mean curves, per type (the rows' order).
    #[serde(skip)]
    pub curves: Vec<(Numeric, Vec<CurveBand>)>,
    /// Per type but the reference, its curve minus the reference's of the
    /// same seed, point by point, over the seeds (the rows' order).
    #[serde(skip)]
    pub differences: Vec<(Numeric, Vec<CurveBand>)>,
}

impl Report {
    pub(crate) fn new(comparison: &Comparison, runs: &[Run]) -> Report {
        let of = |numeric: Numeric| -> Vec<&Run> {
            runs.iter().filter(|r| r.numeric == numeric).collect()
        };
        let reference = of(REFERENCE);
        let rows = comparison
            .numerics
            .iter()
            .map(|&numeric| Row::of(numeric, &of(numeric), &reference))
            .collect();
        let curves = comparison
            .numerics
            .iter()
            .map(|&n| (n, curve_bands(&of(n))))
            .collect();
        let differences = comparison
            .numerics
            .iter()
            .filter(|&&n| n != REFERENCE)
            .map(|&n| (n, difference_bands(&pairs_by_seed(&of(n), &reference))))
            .collect();
        Report {
            mode: comparison.config.mode,
            steps: comparison.config.steps,
            seeds: comparison.seeds,
            link: comparison.target.link.to_string(),
            reference: REFERENCE,
            probes: Spread::of(&collect(&reference, |r| r.learned.moves.len() as f64)),
            rows,
            curves,
            differences,
        }
    }

    /// Fills the target-cost columns of the types in `costs`.
    pub fn set_target_cost(&mut self, costs: &[(Numeric, TargetCost)]) {
        for row in &mut self.rows {
            if let Some((_, cost)) = costs.iter().find(|(n, _)| *n == row.numeric) {
                row.target_cost = *cost;
            }
        }
    }

    /// The report as one JSON object.
    pub fn json(&self) -> Value {
        let mut report = json!(self);
        report["schema"] = json!(JSON_SCHEMA);
        report
    }

    /// The table, one row per type, in markdown.
    pub fn table(&self) -> String {
        const NOT_MEASURED: &str = "not measured (--target-cost)";
        let mut out = String::from(
            "| numeric | exploit ratio: mean (min-max) sd | exploit - f64 (pp) \
             | cumulative ratio: mean (min-max) sd \
             | catches per 1000: mean (min-max) sd | teacher's catches per 1000: mean (min-max) sd \
             | catch rate vs teacher: mean (min-max) sd | stuck episodes: mean (min-max) sd \
             | steps to 90%: median, mean (seeds) | steps to 95%: median, mean (seeds) \
             | saturations per run | rounding losses per run \
             | leaves f64's trajectory at step: mean, min (seeds never) \
             | same move as f64 on probes: mean (min) | rule overlap with f64 (Jaccard) \
             | M4F hierarchy learning cycle (instr.) | M4F one system's learning step (instr.) \
             | M0 hierarchy learning cycle (instr.) | M0 one system's learning step (instr.) \
             | flash M4F / M0 (bytes) |\n",
        );
        out.push_str(&format!("|{}\n", "---|".repeat(20)));
        let spread = |s: &Spread| format!("{:.4} ({:.4}-{:.4}) {:.4}", s.mean, s.min, s.max, s.sd);
        let spread2 = |s: &Spread| format!("{:.2} ({:.2}-{:.2}) {:.2}", s.mean, s.min, s.max, s.sd);
        let reached = |r: &Reached| match (r.median_step, r.mean_step) {
            (Some(median), Some(mean)) => {
                format!("{median:.0}, {mean:.0} ({}/{})", r.seeds, self.seeds)
            }
            _ => format!("never (0/{})", self.seeds),
        };
        let cost = |value: Option<u64>| value.map_or(NOT_MEASURED.to_string(), |v| v.to_string());
        for row in &self.rows {
            let divergence = match row.divergence {
                None => "reference".to_string(),
                Some(Divergence {
                    mean_step: Some(mean),
                    min_step: Some(min),
                    never,
                }) => format!("{mean:.0}, {min} (never {never}/{})", self.seeds),
                Some(d) => format!("never ({}/{})", d.never, self.seeds),
            };
            let (moves, rules) = match &row.agreement {
                None => ("reference".to_string(), "reference".to_string()),
                Some(a) => (
                    format!("{:.4} ({:.4})", a.moves.mean, a.moves.min),
                    format!("{:.3}", a.rules.mean),
                ),
            };
            let flash = match (row.target_cost.m4f_flash, row.target_cost.m0_flash) {
                (None, None) => NOT_MEASURED.to_string(),
                (m4f, m0) => format!("{} / {}", cost(m4f), cost(m0)),
            };
            let _ = writeln!(
                out,
                "| {} | {} | {:+.2} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.numeric.name(),
                spread(&row.exploit),
                row.exploit_vs_reference_pp,
                spread(&row.cumulative),
                spread2(&row.catches_per_1000),
                spread2(&row.teacher_catches_per_1000),
                if row.catch_rate_vs_teacher.mean.is_nan() {
                    "the teacher caught nothing".to_string()
                } else {
                    spread(&row.catch_rate_vs_teacher)
                },
                spread2(&row.stuck_episodes),
                reached(&row.steps_to_90),
                reached(&row.steps_to_95),
                row.saturations,
                row.rounding_losses,
                divergence,
                moves,
                rules,
                cost(row.target_cost.m4f_hierarchy_learn),
                cost(row.target_cost.m4f_learn),
                cost(row.target_cost.m0_hierarchy_learn),
                cost(row.target_cost.m0_learn),
                flash,
            );
        }
        out
    }

    /// The key columns of [`Report::table`] for a terminal, aligned, at
    /// most [`COMPACT_WIDTH`] characters wide: per type the exploit ratio
    /// (mean and sd), its difference from the reference's, the cumulative
    /// ratio, the median step to 95 % (with the seeds that reached it when
    /// not all did), where the trajectories leave the reference's (mean
    /// step) and the share of probes with the reference's move.
    pub fn compact_table(&self) -> String {
        let header = [
            "numeric",
            "exploit (sd)",
            "vs f64 pp",
            "cumulative",
            "steps to 95%",
            "leaves f64",
            "same move",
        ];
        let mut rows = vec![header.map(String::from)];
        for row in &self.rows {
            let reached = &row.steps_to_95;
            let steps = match reached.median_step {
                None => "never".to_string(),
                Some(median) if reached.seeds as u64 == self.seeds => format!("{median:.0}"),
                Some(median) => format!("{median:.0} ({}/{})", reached.seeds, self.seeds),
            };
            let leaves = match row.divergence {
                None => "reference".to_string(),
                Some(Divergence {
                    mean_step: Some(mean),
                    ..
                }) => format!("{mean:.0}"),
                Some(_) => "never".to_string(),
            };
            let same = row
                .agreement
                .map_or("reference".to_string(), |a| format!("{:.4}", a.moves.mean));
            rows.push([
                row.numeric.name().to_string(),
                format!("{:.4} ({:.4})", row.exploit.mean, row.exploit.sd),
                format!("{:+.2}", row.exploit_vs_reference_pp),
                format!("{:.4}", row.cumulative.mean),
                steps,
                leaves,
                same,
            ]);
        }
        aligned(&rows)
    }

    /// The task figures of [`Report::table`] for a terminal, as
    /// [`Report::compact_table`]: per type the mean catches per 1000
    /// evaluation cycles, the teacher's in the same worlds, the catch rate
    /// against the teacher's and the stuck episodes.
    pub fn compact_task_table(&self) -> String {
        let header = [
            "numeric",
            "catches per 1000",
            "teacher's",
            "vs teacher (min)",
            "stuck episodes",
        ];
        let mut rows = vec![header.map(String::from)];
        for row in &self.rows {
            let rate = &row.catch_rate_vs_teacher;
            rows.push([
                row.numeric.name().to_string(),
                format!("{:.2}", row.catches_per_1000.mean),
                format!("{:.2}", row.teacher_catches_per_1000.mean),
                format!("{:.3} ({:.3})", rate.mean, rate.min),
                format!("{:.1}", row.stuck_episodes.mean),
            ]);
        }
        aligned(&rows)
    }

    /// A legend entry for every column of [`Report::compact_table`] and
    /// [`Report::compact_task_table`], for the terminal (report.md has the
    /// full table and [`COLUMNS`]).
    pub fn compact_legend(&self) -> String {
        let reference = self.reference.name();
        crate::session::legend_of(&[
            ("numeric", "the strength type of the row's runs, one per seed".to_string()),
            (
                "exploit (sd)",
                "correct moves of the controller frozen after training, in the evaluation \
                 world; mean over the seeds (sample standard deviation)"
                    .into(),
            ),
            ("vs f64 pp", format!("the mean exploit ratio minus {reference}'s, in percentage points")),
            ("cumulative", "the paper's figure: correct moves over all training moves".into()),
            (
                "steps to 95%",
                "the median first step at which the last 1000 training moves reached 95% \
                 (how many seeds did, when not all); never: none did"
                    .into(),
            ),
            (
                "leaves f64",
                format!(
                    "the mean first training step whose percept or trace differs from the \
                     {reference} run of the same seed"
                ),
            ),
            (
                "same move",
                format!(
                    "the share of probe percepts on which the frozen controller picks {reference}'s \
                     frozen controller's move"
                ),
            ),
            (
                "catches per 1000",
                "objects caught before they were lost per 1000 frozen cycles, the controller \
                 driving; mean over the seeds"
                    .into(),
            ),
            ("teacher's", "the same with the teacher's policy driving in the same world and episodes".into()),
            (
                "vs teacher (min)",
                "the controller's catches per 1000 over the teacher's, mean over the seeds \
                 (the worst seed)"
                    .into(),
            ),
            (
                "stuck episodes",
                "episodes of the frozen evaluation in which the robot revisited the same few \
                 cells without progress, per run"
                    .into(),
            ),
        ])
    }

    /// `report.md`: the table, what each column means, and the plot.
    pub fn markdown(&self, command: &str) -> String {
        let mut out = format!(
            "# Fixed point vs float\n\n`{command}`\n\n{} training, {} steps, seeds 1-{} per type, \
             link {}; reference {} (in process, same seeds); probes: {:.0} distinct percepts per \
             seed on average.\n\n",
            self.mode.name(),
            self.steps,
            self.seeds,
            self.link,
            self.reference.name(),
            self.probes.mean,
        );
        out.push_str(&self.table());
        out.push_str(COLUMNS);
        out.push_str("\n![learning curves](curves.svg)\n");
        out
    }

    /// The panels of `curves.svg`: each type's window and cumulative
    /// ratio minus the reference's, then the window ratios themselves. A
    /// type has the same colour in every panel.
    pub(crate) fn curve_panels(&self) -> Vec<BandPanel> {
        let colour = |numeric: Numeric| {
            self.curves
                .iter()
                .position(|(n, _)| *n == numeric)
                .unwrap_or(0)
        };
        let panel = |y_desc: String,
                     kind: PanelKind,
                     curves: &[(Numeric, Vec<CurveBand>)],
                     ratio: fn(&CurveBand) -> &Spread| BandPanel {
            x_desc: "step".into(),
            y_desc,
            kind,
            steps: None,
            reference: None,
            series: curves
                .iter()
                .map(|(numeric, bands)| BandSeries {
                    name: numeric.name().to_string(),
                    colour: colour(*numeric),
                    points: bands
                        .iter()
                        .map(|b| {
                            let s = ratio(b);
                            BandPoint {
                                step: b.step,
                                mean: s.mean,
                                low: s.mean - s.sd,
                                high: s.mean + s.sd,
                            }
                        })
                        .collect(),
                })
                .collect(),
        };
        let reference = self.reference.name();
        let window_steps = self.window_settled().map(|step| (0, step));
        vec![
            BandPanel {
                steps: window_steps,
                ..panel(
                    format!("window ratio - {reference}'s"),
                    PanelKind::Difference,
                    &self.differences,
                    |b| &b.window,
                )
            },
            panel(
                format!("cumulative ratio - {reference}'s"),
                PanelKind::Difference,
                &self.differences,
                |b| &b.cumulative,
            ),
            BandPanel {
                steps: window_steps,
                ..panel(
                    "window ratio (last 1000 moves)".into(),
                    PanelKind::Ratio,
                    &self.curves,
                    |b| &b.window,
                )
            },
        ]
    }

    /// The legend's notes under the types of `curves.svg`.
    fn curve_notes(&self) -> Vec<String> {
        let mut notes = vec![
            "line: mean over the seeds".to_string(),
            "band: +-1 sd over the seeds".to_string(),
            format!("difference: a type minus {}", self.reference.name()),
            "with the same seed, per step".to_string(),
        ];
        if let Some(step) = self.window_settled() {
            notes.push(format!("window panels: steps 0-{step},"));
            notes.push("where the types differ".to_string());
        }
        notes
    }

    /// The steps the window panels show, so that they show where the types
    /// differ: a quarter past the last step at which some type's mean
    /// window ratio differs from the reference's by more than 0.05 (later
    /// single dips of one seed stay below); `None` when that is most of the run.
    fn window_settled(&self) -> Option<u64> {
        const SETTLED: f64 = 0.05;
        let last_step = self
            .curves
            .iter()
            .flat_map(|(_, b)| b.last())
            .map(|b| b.step)
            .max()?;
        let moving = self
            .differences
            .iter()
            .flat_map(|(_, bands)| bands)
            .filter(|b| b.window.mean.abs() > SETTLED)
            .map(|b| b.step)
            .max()?;
        let shown = moving + moving / 4;
        (shown < last_step / 2).then_some(shown)
    }

    /// The mean curves as CSV.
    pub fn curves_csv(&self) -> String {
        let mut out = String::from(
            "numeric,step,cumulative_mean,cumulative_min,cumulative_max,cumulative_sd,\
             window_mean,window_min,window_max,window_sd\n",
        );
        for (numeric, bands) in &self.curves {
            for b in bands {
                let (c, w) = (&b.cumulative, &b.window);
                let _ = writeln!(
                    out,
                    "{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                    numeric.name(),
                    b.step,
                    c.mean,
                    c.min,
                    c.max,
                    c.sd,
                    w.mean,
                    w.min,
                    w.max,
                    w.sd
                );
            }
        }
        out
    }

    /// Writes `report.md`, `curves.csv` and `curves.svg` (per type, the mean
    /// curves over the seeds with a band of one standard deviation),
    /// [`super::COMPARE_FILES`], into `out` (an
    /// [`crate::output::OutputSet`]'s staging directory).
    pub fn write(&self, out: &Path, command: &str) -> Result<(), CompareError> {
        let write = |name: &str, text: String| {
            let path = out.join(name);
            crate::output::write_atomic(&path, text.as_bytes())
                .map_err(|source| CompareError::Write { path, source })
        };
        write("report.md", self.markdown(command))?;
        write("curves.csv", self.curves_csv())?;
        plot::band_curves_svg(
            &out.join("curves.svg"),
            &format!(
                "{} training, seeds 1-{}: each type against {}",
                self.mode.name(),
                self.seeds,
                self.reference.name()
            ),
            &self.curve_panels(),
            &self.curve_notes(),
        )?;
        Ok(())
    }
}

/// `rows` as lines of aligned columns, the first left-aligned, the others
/// right-aligned, two spaces apart.
fn aligned<const N: usize>(rows: &[[String; N]]) -> String {
    let widths: Vec<usize> = (0..N)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (cell, &w))| match c {
                0 => format!("{cell:<w$}"),
                _ => format!("{cell:>w$}"),
            })
            .collect();
        let _ = writeln!(out, "{}", cells.join("  ").trim_end());
    }
    out
}

/// The widest line of [`Report::compact_table`] can be, in characters.
pub const COMPACT_WIDTH: usize = 100;

/// What each column of the table means: the report's text, and
/// `docs/compare-columns.md` (see [`columns_doc`]).
pub const COLUMNS: &str = "
- exploit ratio: correct moves of the controller frozen after training, 20,000 cycles of an
  unseen world; mean over the seeds (min-max) and sample standard deviation.
- exploit - f64: the mean exploit ratio minus f64's, in percentage points.
- cumulative ratio: the paper's figure, correct moves over all training moves.
- catches per 1000, teacher's catches per 1000: objects caught (before they were lost) per
  1000 cycles of the frozen evaluation (the exploit ratio's world and cycles), with the
  controller driving, and with the teacher's policy driving in the same world and episodes
  (same seed); mean over the seeds (min-max) and sample standard deviation.
- catch rate vs teacher: the controller's catches per 1000 over the teacher's, per seed
  (seeds on which the teacher caught nothing left out), then over the seeds.
- stuck episodes: episodes of the frozen evaluation in which the robot revisited the same
  few cells without progress (host-sim's stuck detector), per run.
- steps to 90% / 95%: the first step at which the last 1000 training moves (a full window)
  reached the ratio; median and mean over the seeds that reached it (how many did). In
  modular training the whole move is right once the coordinators are trained, at the end
  of shaping, so this is about the length of shaping.
- saturations, rounding losses: fixed-point results clamped to the range, and non-zero taxes
  or payments that rounded to zero; summed over the five nodes, mean per run.
- leaves f64's trajectory: the first training step whose percept or trace (every node's
  output, the move) differs from the f64 run with the same seed; mean and earliest over the
  seeds that diverged (seeds that never did).
- same move as f64 on probes: the share of probe percepts on which the frozen controller
  picks the same move as f64's frozen controller of the same seed. The probes are the
  distinct percepts of 20,000 cycles of the seed's evaluation world with the robot driven
  by the teacher: a fixed, reachable set that does not depend on either controller.
- rule overlap: the Jaccard index of the sets of (condition, action) pairs of each node's
  rule base and f64's, mean over the nodes.
- M4F (Cortex-M4F, hardware f32, soft f64; QEMU mps2-an386): a learning cycle of the whole
  hierarchy (5 x 32 classifiers, all five learning, GA cycles included) and one
  64-classifier system's learning step (no GA); mean instructions (cargo xtask target-cost).
- M0 (Cortex-M0, thumbv6m, soft float): one 64-classifier system's learning step on QEMU
  microbit, and a learning cycle of the whole hierarchy there, built in place next to that
  system in the micro:bit's 16 KB of RAM; f64's from the same thumbv6m code on mps2-an386,
  since beside the hierarchy its self-test system's auctions leave the micro:bit too little
  stack.
- flash: text + data of the release link firmware (the M0's for the micro:bit, f64's for
  mps2-an386).
";

/// `docs/compare-columns.md`: [`COLUMNS`] as a page; a test keeps the file
/// equal to it (`UPDATE_DOCS=1 cargo test -p host-sim columns` rewrites it).
pub fn columns_doc() -> String {
    format!(
        "# The columns of `host-sim compare`\n\n\
         Generated from `host_sim::compare::COLUMNS`, the text `report.md` carries.\n{COLUMNS}"
    )
}

pub(crate) fn collect(runs: &[&Run], figure: impl Fn(&Run) -> f64) -> Vec<f64> {
    runs.iter().map(|r| figure(r)).collect()
}

pub(crate) fn move_agreement(a: &Learned, b: &Learned) -> f64 {
    let same = a.moves.iter().zip(&b.moves).filter(|(x, y)| x == y).count();
    same as f64 / a.moves.len().max(1) as f64
}

pub(crate) fn rule_overlap(a: &Learned, b: &Learned) -> f64 {
    let overlaps: Vec<f64> = a
        .rules
        .iter()
        .zip(&b.rules)
        .map(|(x, y)| jaccard(x, y))
        .collect();
    Spread::of(&overlaps).mean
}

/// Each of `runs` with the run of `reference` of the same seed (runs
/// without one are left out).
pub(crate) fn pairs_by_seed<'a>(
    runs: &[&'a Run],
    reference: &[&'a Run],
) -> Vec<(&'a Run, &'a Run)> {
    runs.iter()
        .filter_map(|&r| Some((r, *reference.iter().find(|f| f.seed == r.seed)?)))
        .collect()
}

/// The curve of each run of `pairs` minus its reference's, point by point
/// (they share their steps), over the pairs.
pub(crate) fn difference_bands(pairs: &[(&Run, &Run)]) -> Vec<CurveBand> {
    let points = pairs
        .iter()
        .map(|(r, f)| r.curve.len().min(f.curve.len()))
        .min()
        .unwrap_or(0);
    let over = |k: usize, ratio: fn(&CurvePoint) -> f64| {
        let values: Vec<f64> = pairs
            .iter()
            .map(|(r, f)| ratio(&r.curve[k]) - ratio(&f.curve[k]))
            .collect();
        Spread::of(&values)
    };
    (0..points)
        .map(|k| CurveBand {
            step: pairs[0].0.curve[k].step,
            cumulative: over(k, |p| p.cumulative),
            window: over(k, |p| p.window),
        })
        .collect()
}

/// The mean curve of `runs`, point by point (they share their steps).
pub(crate) fn curve_bands(runs: &[&Run]) -> Vec<CurveBand> {
    let points = runs.iter().map(|r| r.curve.len()).min().unwrap_or(0);
    (0..points)
        .map(|k| CurveBand {
            step: runs[0].curve[k].step,
            cumulative: Spread::of(&collect(runs, |r| r.curve[k].cumulative)),
            window: Spread::of(&collect(runs, |r| r.curve[k].window)),
        })
        .collect()
}
