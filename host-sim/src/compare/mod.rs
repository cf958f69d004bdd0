//! `host-sim compare`: fixed point against floating point. The same training
//! (mode, map, parameters, steps) with each strength type and seeds
//! `1..=N`, the runs on a rayon thread pool, and a report of each type next
//! to [`REFERENCE`] (`f64`), run with the same seeds:
//!
//! - **exploit ratio** (the controller frozen after training, 20,000 cycles
//!   of an unseen world) and the paper's **cumulative ratio** (correct moves
//!   over all training moves): mean, min-max and sample standard deviation
//!   over the seeds;
//! - **steps to 90 % and 95 %**: the first step at which the ratio over the
//!   last `window` (1000) moves, a full window, reaches it; the mean over the
//!   seeds that reached it, and how many did;
//! - **saturations and rounding losses** (`Stats::arith`): summed over the
//!   nodes, mean per run;
//! - **divergence**: the first step at which the run's trajectory (per cycle,
//!   the percept and the whole [`Trace`](lcs_nostd::robot::Trace)) differs from the `f64` run's with
//!   the same seed ([`first_divergence`]);
//! - **agreement** with `f64`'s rule base: the share of probe percepts on
//!   which the frozen controller picks the same move as the frozen `f64`
//!   controller of the same seed; the probes are the distinct percepts of a
//!   teacher-driven walk of [`PROBE_STEPS`] cycles in the seed's evaluation
//!   world ([`probe_percepts`]). And the **rule overlap**: the Jaccard index
//!   of the sets of (condition, action) pairs, per node, averaged over the
//!   nodes;
//! - **target cost** (with `--target-cost`, measured by `target_link::cost`):
//!   instructions of a learning step on the Cortex-M4F and the Cortex-M0,
//!   and flash size ([`measure_target_cost`]).
//!
//! The `f64` reference always runs in process; when `--numerics` leaves it
//! out it runs anyway, as the reference, without a row of its own.

mod comparison;
mod error;
mod probes;
mod report;
mod target_cost;
mod trajectory;

use comparison::Run;
pub use comparison::{Comparison, REFERENCE, THRESHOLDS};
pub use error::CompareError;
use probes::*;
pub use probes::{jaccard, probe_percepts};
pub use report::*;
pub use target_cost::*;
pub use trajectory::*;

use crate::link::qemu::FIRMWARE_NUMERICS;
use crate::link::LinkSpec;
use crate::numeric::Numeric;
use crate::session::{train_with, Target};
use crate::train::curve::{Better, Crossings};
use crate::train::robot::TrainConfig;
use crate::with_numeric;
use lcs_nostd::Stats;
use rayon::prelude::*;

/// The files `compare` writes into its output directory.
pub const COMPARE_FILES: [&str; 3] = ["report.md", "curves.csv", "curves.svg"];

/// Cycles of the teacher-driven walk whose distinct percepts are the probes.
pub const PROBE_STEPS: u64 = 20_000;

impl Comparison {
    /// Checks the comparison before anything runs.
    pub fn validate(&self) -> Result<(), CompareError> {
        if self.seeds == 0 {
            return Err(CompareError::NoSeeds);
        }
        if self.numerics.is_empty() {
            return Err(CompareError::NoNumerics);
        }
        if self.jobs == Some(0) {
            return Err(CompareError::NoJobs);
        }
        if !self.config.xcs.nodes.is_empty() {
            return Err(CompareError::XcsNodes);
        }
        for (i, numeric) in self.numerics.iter().enumerate() {
            if self.numerics[..i].contains(numeric) {
                return Err(CompareError::Duplicate(numeric.name()));
            }
        }
        // The f64 reference runs in process whatever the link.
        let on_device: Vec<Numeric> = self
            .numerics
            .iter()
            .copied()
            .filter(|&n| n != REFERENCE)
            .collect();
        let link = &self.target.link;
        if *link != LinkSpec::InProcess && on_device.is_empty() {
            return Err(CompareError::NothingOnDevice(link.clone()));
        }
        let one_device = match (&self.target.firmware, link) {
            (Some(elf), _) => Some(format!("the firmware {}", elf.display())),
            (None, LinkSpec::Tcp(_) | LinkSpec::Serial { .. }) => Some(format!("the link {link}")),
            (None, LinkSpec::InProcess | LinkSpec::Qemu) => None,
        };
        if let Some(what) = one_device.filter(|_| on_device.len() > 1) {
            return Err(CompareError::OneDevice {
                what,
                count: on_device.len(),
            });
        }
        if let (LinkSpec::Tcp(_) | LinkSpec::Serial { .. }, Some(jobs @ 2..)) = (link, self.jobs) {
            return Err(CompareError::DeviceJobs(link.clone(), jobs));
        }
        if *link == LinkSpec::Qemu && self.target.firmware.is_none() {
            if let Some(n) = on_device.iter().find(|n| !FIRMWARE_NUMERICS.contains(n)) {
                return Err(CompareError::NoFirmware(n.name()));
            }
        }
        Ok(())
    }

    /// Training runs in all, the reference's included.
    pub fn runs(&self) -> u64 {
        let reference = (!self.numerics.contains(&REFERENCE)) as u64;
        (self.numerics.len() as u64 + reference) * self.seeds
    }

    /// Runs trained at once: `jobs`, or by default every core in process
    /// and one at a time on a device.
    pub fn jobs(&self) -> usize {
        self.jobs.unwrap_or_else(|| match self.target.link {
            LinkSpec::InProcess => std::thread::available_parallelism().map_or(1, |n| n.get()),
            _ => 1,
        })
    }

    /// Runs every training and builds the report; `progress` is told of
    /// every `curve_every` cycles any run completes.
    pub fn run(&self, progress: &(dyn Fn(u64) + Sync)) -> Result<Report, CompareError> {
        self.validate()?;
        let in_process = Target::default();
        let mut work = Vec::new();
        for &numeric in &self.numerics {
            let target = if numeric == REFERENCE {
                &in_process
            } else {
                &self.target
            };
            work.extend((1..=self.seeds).map(|seed| (numeric, target, seed)));
        }
        if !self.numerics.contains(&REFERENCE) {
            work.extend((1..=self.seeds).map(|seed| (REFERENCE, &in_process, seed)));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.jobs())
            .build()?;
        let runs: Vec<Run> = pool.install(|| {
            work.par_iter()
                .map(|&(numeric, target, seed)| self.run_one(numeric, target, seed, progress))
                .collect::<Result<_, _>>()
        })?;
        Ok(Report::new(self, &runs))
    }

    fn run_one(
        &self,
        numeric: Numeric,
        target: &Target,
        seed: u64,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Run, CompareError> {
        let config = TrainConfig {
            seed,
            ..self.config.clone()
        };
        let mut trajectory = Trajectory::default();
        let mut crossings = Crossings::new(config.window, &THRESHOLDS, Better::Higher);
        let every = config.curve_every.max(1);
        let outcome = train_with(numeric, &config, self.params, target, |seen| {
            trajectory.push(fingerprint(seen.percept, seen.trace));
            crossings.push(seen.step, seen.judgement.whole.into());
            if seen.step.is_multiple_of(every) {
                progress(every);
            }
        })
        .map_err(|source| CompareError::Run {
            numeric: numeric.name(),
            seed,
            source: Box::new(source),
        })?;
        progress(trajectory.len() % every);
        let probes = probe_percepts(&config.map, &config.world, seed, PROBE_STEPS)?;
        let learned = with_numeric!(numeric, S => {
            learned::<S>(config.mode, &outcome.rules, &probes)
        })
        .map_err(|source| CompareError::Rules {
            numeric: numeric.name(),
            seed,
            source,
        })?;
        let total =
            |count: fn(&Stats) -> u32| outcome.stats.values().iter().map(|s| count(s) as u64).sum();
        Ok(Run {
            numeric,
            seed,
            exploit: outcome.evaluation.ratio(),
            cumulative: outcome.phases.last().map_or(0.0, |p| p.cumulative_ratio),
            reached: std::array::from_fn(|i| crossings.reached()[i]),
            task: outcome.evaluation.task,
            teacher: outcome.baselines.teacher,
            saturations: total(|s| s.arith.saturations),
            rounding_losses: total(|s| s.arith.rounding_losses),
            trajectory,
            curve: outcome
                .phases
                .iter()
                .flat_map(|p| p.curve.iter().copied())
                .collect(),
            learned,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::world::{Map, WorldConfig};
    use crate::report::plot::PanelKind;
    use crate::train::curve::CurvePoint;
    use crate::train::robot::TrainMode;
    use crate::train::task::TaskFigures;
    use lcs_nostd::robot::{Direction, Move};
    use std::collections::HashSet;

    #[test]
    fn divergence_finds_a_planted_difference() {
        let a: Vec<u32> = (0..100).collect();
        let mut b = a.clone();
        assert_eq!(first_divergence(&a, &b), None);
        b[41] = 7;
        assert_eq!(first_divergence(&a, &b), Some(42), "index 41 is step 42");
        assert_eq!(
            first_divergence(&a, &a[..60]),
            Some(61),
            "a shorter run ends"
        );
        assert_eq!(first_divergence::<u32>(&[], &[]), None);
    }

    #[test]
    fn a_long_trajectory_finds_its_divergence_by_block() {
        let steps = EXACT_STEPS as u64 + 10 * BLOCK_STEPS + 5;
        let make = |planted: Option<u64>| {
            let mut t = Trajectory::default();
            for step in 1..=steps {
                t.push(if Some(step) == planted {
                    7
                } else {
                    step as u32
                });
            }
            t
        };
        let a = make(None);
        assert_eq!(a.len(), steps);
        assert_eq!(a.first_divergence(&make(None)), None);
        assert_eq!(a.first_divergence(&make(Some(42))), Some(42));
        // After the exact part: the first step of the block that differs.
        let late = EXACT_STEPS as u64 + 3 * BLOCK_STEPS + 17;
        assert_eq!(
            a.first_divergence(&make(Some(late))),
            Some(EXACT_STEPS as u64 + 3 * BLOCK_STEPS + 1)
        );
        // Memory: one word per block after the exact part.
        assert_eq!(a.blocks.len(), 10);
    }

    fn run(numeric: Numeric, seed: u64, trajectory: Vec<u32>, moves: Vec<Move>) -> Run {
        let trajectory = trajectory
            .into_iter()
            .fold(Trajectory::default(), |mut t, f| {
                t.push(f);
                t
            });
        Run {
            numeric,
            seed,
            exploit: 0.9 + seed as f64 / 100.0,
            cumulative: 0.8,
            reached: [Some(100 * seed), None],
            // Seed s catches 10 s objects in 1000 cycles, stuck s times;
            // the teacher 20.
            task: TaskFigures {
                cycles: 1000,
                catches: 10 * seed,
                stuck_episodes: seed,
                ..TaskFigures::default()
            },
            teacher: TaskFigures {
                cycles: 1000,
                catches: 20,
                ..TaskFigures::default()
            },
            saturations: seed,
            rounding_losses: 10,
            trajectory,
            curve: Vec::new(),
            learned: Learned {
                moves,
                rules: vec![HashSet::new()],
            },
        }
    }

    #[test]
    fn the_report_pairs_each_run_with_the_reference_of_its_seed() {
        let comparison = Comparison {
            numerics: vec![Numeric::I16f16, REFERENCE],
            seeds: 2,
            config: TrainConfig {
                window: 5,
                eval_steps: 10,
                curve_every: 5,
                ..TrainConfig::new(TrainMode::Modular, 10, 1)
            },
            params: crate::train::robot::robot_params(),
            target: Target::default(),
            jobs: None,
        };
        let (a, b) = (
            Move {
                direction: Direction::NE,
                speed: 1,
            },
            Move {
                direction: Direction::E,
                speed: 1,
            },
        );
        let path: Vec<u32> = (0..10).collect();
        let mut planted = path.clone();
        planted[6] = 99;
        // Listed in another order than the seeds: pairing goes by seed.
        let runs = [
            run(Numeric::I16f16, 2, path.clone(), vec![a, a]),
            run(REFERENCE, 1, path.clone(), vec![a, b, a, b]),
            run(Numeric::I16f16, 1, planted, vec![a, b, b, b]),
            run(REFERENCE, 2, path, vec![a, b]),
        ];
        let report = Report::new(&comparison, &runs);
        let row = &report.rows[0];
        assert_eq!(row.numeric, Numeric::I16f16);
        let divergence = row.divergence.unwrap();
        assert_eq!(
            (divergence.min_step, divergence.never),
            (Some(7), 1),
            "seed 1 leaves at step 7, seed 2 never"
        );
        let agreement = row.agreement.unwrap();
        assert_eq!((agreement.moves.min, agreement.moves.max), (0.5, 0.75));
        assert_eq!(row.steps_to_90.median_step, Some(150.0));
        assert_eq!(row.steps_to_95.seeds, 0);
        assert_eq!(row.saturations, 1.5);
        // The task figures: seeds 1 and 2 catch 10 and 20 per 1000 cycles,
        // the teacher 20 on each.
        assert_eq!(
            (row.catches_per_1000.min, row.catches_per_1000.max),
            (10.0, 20.0)
        );
        assert_eq!(row.teacher_catches_per_1000.mean, 20.0);
        assert_eq!(
            (
                row.catch_rate_vs_teacher.mean,
                row.catch_rate_vs_teacher.min
            ),
            (0.75, 0.5)
        );
        assert_eq!(row.stuck_episodes.mean, 1.5);
        let json = report.json();
        assert_eq!(json["rows"][0]["catch_rate_vs_teacher"]["mean"], 0.75);
        assert_eq!(json["rows"][0]["catches_per_1000"]["max"], 20.0);
        assert_eq!(json["rows"][0]["stuck_episodes"]["min"], 1.0);
        let task = report.compact_task_table();
        assert_eq!(
            task.lines().nth(1).unwrap(),
            "i16f16              15.00      20.00     0.750 (0.500)             1.5",
            "{task}"
        );
        assert!(report
            .table()
            .contains("| 15.00 (10.00-20.00) 7.07 | 20.00 (20.00-20.00) 0.00 | 0.7500 (0.5000-1.0000) 0.3536 | 1.50 (1.00-2.00) 0.71 |"));
        assert!((row.exploit_vs_reference_pp).abs() < 1e-9);
        let reference = &report.rows[1];
        assert!(reference.divergence.is_none() && reference.agreement.is_none());
        assert!(report.table().contains("(never 1/2)"));
    }

    /// A comparison of i16f16 against f64 over `seeds` seeds, for reports built by hand.
    fn comparison(seeds: u64) -> Comparison {
        Comparison {
            numerics: vec![Numeric::I16f16, REFERENCE],
            seeds,
            config: TrainConfig::new(TrainMode::Modular, 10, 1),
            params: crate::train::robot::robot_params(),
            target: Target::default(),
            jobs: None,
        }
    }

    /// A curve of three points every 10 steps, its ratios `level` plus the step's share.
    fn curve(level: f64) -> Vec<CurvePoint> {
        (1..=3)
            .map(|k| CurvePoint {
                step: 10 * k,
                cumulative: level + k as f64 / 100.0,
                window: level,
            })
            .collect()
    }

    #[test]
    fn differences_take_each_run_minus_the_reference_of_its_seed() {
        let with_curve = |numeric, seed, level| Run {
            curve: curve(level),
            ..run(numeric, seed, Vec::new(), Vec::new())
        };
        let runs = [
            with_curve(Numeric::I16f16, 1, 0.5),
            with_curve(Numeric::I16f16, 2, 0.9),
            with_curve(REFERENCE, 2, 0.6),
            with_curve(REFERENCE, 1, 0.7),
        ];
        let report = Report::new(&comparison(2), &runs);
        let [(numeric, bands)] = &report.differences[..] else {
            panic!("one difference, i16f16's: {:?}", report.differences);
        };
        assert_eq!(*numeric, Numeric::I16f16);
        assert_eq!(bands.len(), 3);
        // Seed 1: 0.5 - 0.7, seed 2: 0.9 - 0.6.
        let window = bands[0].window;
        assert!((window.mean - 0.05).abs() < 1e-12, "{window:?}");
        assert!((window.min + 0.2).abs() < 1e-12 && (window.max - 0.3).abs() < 1e-12);
        assert!((bands[2].cumulative.mean - 0.05).abs() < 1e-12);
        // The difference panels hold i16f16 alone, in the colour it has
        // among the absolute curves.
        let panels = report.curve_panels();
        assert_eq!(panels.len(), 3);
        for panel in &panels[..2] {
            assert_eq!(panel.kind, PanelKind::Difference);
            let names: Vec<(&str, usize)> = panel
                .series
                .iter()
                .map(|s| (s.name.as_str(), s.colour))
                .collect();
            assert_eq!(names, [("i16f16", 0)]);
        }
        assert_eq!(panels[2].kind, PanelKind::Ratio);
        assert_eq!(panels[2].series[1].name, "f64");
        assert_eq!(panels[2].series[1].colour, 1);
    }

    #[test]
    fn the_compact_table_stays_narrow_whatever_its_figures() {
        let runs = [
            run(Numeric::I16f16, 1, vec![1, 2], vec![]),
            run(REFERENCE, 1, vec![1, 3], vec![]),
        ];
        let mut report = Report::new(&comparison(1000), &runs);
        for row in &mut report.rows {
            row.exploit.mean = -0.123456;
            row.exploit.sd = 123.456;
            row.exploit_vs_reference_pp = -100.0;
            row.cumulative.mean = f64::NAN;
            row.steps_to_95.median_step = Some(99_999_999.5);
            row.steps_to_95.seeds = 999;
        }
        if let Some(d) = &mut report.rows[0].divergence {
            d.mean_step = Some(99_999_999.0);
        }
        let table = report.compact_table();
        assert_eq!(table.lines().count(), 3, "{table}");
        for line in table.lines() {
            assert!(
                line.chars().count() <= COMPACT_WIDTH,
                "{} characters: {line}",
                line.chars().count()
            );
        }
        assert!(table.starts_with("numeric"));
        assert!(table.contains("(999/1000)"), "{table}");
        assert!(table.lines().nth(2).unwrap().contains("reference"));
    }

    #[test]
    fn medians() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
    }

    #[test]
    fn spread_and_jaccard() {
        let s = Spread::of(&[1.0, 2.0, 3.0]);
        assert_eq!((s.mean, s.min, s.max, s.sd), (2.0, 1.0, 3.0, 1.0));
        assert_eq!(Spread::of(&[5.0]).sd, 0.0);
        let set = |v: &[u8]| v.iter().copied().collect::<HashSet<u8>>();
        assert_eq!(jaccard(&set(&[1, 2, 3]), &set(&[2, 3, 4])), 0.5);
        assert_eq!(jaccard(&set(&[]), &set(&[])), 1.0);
    }

    #[test]
    fn probes_are_distinct_and_repeatable() {
        let (map, world) = (Map::paper(), WorldConfig::default());
        let probes = probe_percepts(&map, &world, 3, 5000).unwrap();
        assert!(probes.len() > 20, "{} probes", probes.len());
        assert_eq!(probes.len(), probes.iter().collect::<HashSet<_>>().len());
        assert_eq!(probes, probe_percepts(&map, &world, 3, 5000).unwrap());
    }

    #[test]
    fn the_docs_describe_the_columns_as_the_report_does() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/compare-columns.md");
        if std::env::var_os("UPDATE_DOCS").is_some() {
            crate::output::write_atomic(&path, columns_doc().as_bytes()).unwrap();
        }
        let docs = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            docs == columns_doc(),
            "{} is stale: UPDATE_DOCS=1 cargo test -p host-sim columns",
            path.display()
        );
    }
}
