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
//!   the percept and the whole [`Trace`]) differs from the `f64` run's with
//!   the same seed ([`first_divergence`]);
//! - **agreement** with `f64`'s rule base: the share of probe percepts on
//!   which the frozen controller picks the same move as the frozen `f64`
//!   controller of the same seed; the probes are the distinct percepts of a
//!   teacher-driven walk of [`PROBE_STEPS`] cycles in the seed's evaluation
//!   world ([`probe_percepts`]). And the **rule overlap**: the Jaccard index
//!   of the sets of (condition, action) pairs, per node, averaged over the
//!   nodes;
//! - **target cost** (with `--target-cost`, from `scripts/target-cost`):
//!   instructions of a learning step on the Cortex-M4F and the Cortex-M0,
//!   and flash size ([`measure_target_cost`]).
//!
//! The `f64` reference always runs in process; when `--numerics` leaves it
//! out it runs anyway, as the reference, without a row of its own.

use crate::env::teacher;
use crate::env::world::{Map, World, WorldConfig, WorldError};
use crate::link::qemu::FIRMWARE_NUMERICS;
use crate::link::LinkSpec;
use crate::numeric::Numeric;
use crate::report::plot::{self, BandPanel, BandPoint, BandSeries, PlotError};
use crate::report::rules_file::{self, RulesError};
use crate::session::{load, train_with, RobotError, Target};
use crate::train::curve::CurvePoint;
use crate::train::curve::{Better, Crossings};
use crate::train::robot::{
    evaluation_seed, RobotHierarchy, RobotMonolithic, TrainConfig, TrainMode,
};
use crate::with_numeric;
use lcs_nostd::robot::{Controller, Move, Percept, Plan, Trace};
use lcs_nostd::{Params, RuleBase, Stats, Strength, Ternary, MAX_CONDITIONS};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{json, Value};
use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The files `compare` writes into its output directory.
pub const COMPARE_FILES: [&str; 3] = ["report.md", "curves.csv", "curves.svg"];

/// The type every other is compared with.
pub const REFERENCE: Numeric = Numeric::F64;

/// The moving-window ratios whose first crossing the report gives.
pub const THRESHOLDS: [f64; 2] = [0.90, 0.95];

/// Cycles of the teacher-driven walk whose distinct percepts are the probes.
pub const PROBE_STEPS: u64 = 20_000;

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

/// Why a comparison cannot run or be written.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// `--seeds 0`.
    #[error("compare needs at least one seed: --seeds 1 or more")]
    NoSeeds,
    /// An empty `--numerics`.
    #[error("compare needs at least one numeric type in --numerics")]
    NoNumerics,
    /// A type listed twice.
    #[error("--numerics lists {0} twice")]
    Duplicate(&'static str),
    /// `--jobs 0`.
    #[error("--jobs must be at least 1")]
    NoJobs,
    /// A type with no firmware build for a `qemu` link.
    #[error(
        "no {0} link firmware to boot on --link qemu: \
         compare runs only i16f16 and f32 there (--numerics i16f16,f32), or pass --firmware"
    )]
    NoFirmware(&'static str),
    /// A device link with no type to run on it (the f64 reference runs in process).
    #[error("--link {0} has nothing to run: f64 is the in-process reference, list another type")]
    NothingOnDevice(LinkSpec),
    /// Several runs at once on one device.
    #[error("--link {0} is one device: it takes one run at a time, not --jobs {1}")]
    DeviceJobs(LinkSpec, usize),
    /// Several types for one device build.
    #[error("{what} is one device build, so it takes one numeric type in --numerics, not {count}")]
    OneDevice {
        /// `--firmware` or the link.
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
    /// `scripts/target-cost` failed or printed something else.
    #[error("scripts/target-cost: {0}")]
    TargetCost(String),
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
            (Some(_), _) => Some("--firmware".to_string()),
            (None, LinkSpec::Tcp(_) | LinkSpec::Serial { .. }) => Some(format!("--link {link}")),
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
        let jobs = self.jobs.unwrap_or_else(|| match self.target.link {
            LinkSpec::InProcess => std::thread::available_parallelism().map_or(1, |n| n.get()),
            _ => 1,
        });
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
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
        let total = |count: fn(&Stats) -> u32| outcome.stats.iter().map(|s| count(s) as u64).sum();
        Ok(Run {
            numeric,
            seed,
            exploit: outcome.evaluation.ratio(),
            cumulative: outcome.phases.last().map_or(0.0, |p| p.cumulative_ratio),
            reached: std::array::from_fn(|i| crossings.reached()[i]),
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

/// One cycle of a trajectory, as a CRC-32 of its percept and trace.
fn fingerprint(percept: &Percept, trace: &Trace) -> u32 {
    let mut buf = [0u8; 128];
    let bytes = postcard::to_slice(&(percept, trace), &mut buf)
        .expect("a percept and a trace take fewer than 128 bytes");
    lcs_nostd::protocol::crc32(bytes)
}

/// Cycles whose fingerprints a [`Trajectory`] keeps one by one.
pub const EXACT_STEPS: usize = 65_536;

/// Cycles after [`EXACT_STEPS`] that share one hash in a [`Trajectory`].
pub const BLOCK_STEPS: u64 = 4096;

/// A run's trajectory in bounded memory: the fingerprint of each of the
/// first [`EXACT_STEPS`] cycles, then one hash per block of [`BLOCK_STEPS`]
/// cycles (a million steps take 256 KiB and 1 KiB).
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    exact: Vec<u32>,
    blocks: Vec<u32>,
    block: lcs_nostd::protocol::Crc32,
    len: u64,
}

impl Trajectory {
    /// Adds the next cycle's fingerprint.
    pub fn push(&mut self, fingerprint: u32) {
        self.len += 1;
        if self.exact.len() < EXACT_STEPS {
            self.exact.push(fingerprint);
            return;
        }
        self.block.update(&fingerprint.to_le_bytes());
        if (self.len - EXACT_STEPS as u64).is_multiple_of(BLOCK_STEPS) {
            let done = std::mem::take(&mut self.block);
            self.blocks.push(done.finish());
        }
    }

    /// Cycles pushed.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether nothing was pushed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The first step (1-based) at which the two trajectories differ, or at
    /// which the shorter one ends; `None` if they are the same. Exact within
    /// the first [`EXACT_STEPS`] cycles; after them, the first step of the
    /// first block that differs.
    pub fn first_divergence(&self, other: &Trajectory) -> Option<u64> {
        if let Some(step) = first_divergence(&self.exact, &other.exact) {
            return Some(step);
        }
        let blocks = self
            .blocks
            .iter()
            .zip(&other.blocks)
            .position(|(a, b)| a != b);
        let start = |block: usize| EXACT_STEPS as u64 + block as u64 * BLOCK_STEPS + 1;
        match blocks {
            Some(block) => Some(start(block)),
            None if self.len != other.len => Some(self.len.min(other.len) + 1),
            None => None,
        }
    }
}

/// The first step (1-based) at which two sequences differ, or at which the
/// shorter one ends; `None` if they are the same.
pub fn first_divergence<T: PartialEq>(a: &[T], b: &[T]) -> Option<u64> {
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .or_else(|| (a.len() != b.len()).then(|| a.len().min(b.len())))
        .map(|i| i as u64 + 1)
}

/// The probe percepts of `seed`: the distinct percepts, in order of first
/// sight, of `steps` cycles in the seed's evaluation world with the robot
/// driven by the teacher's correct move. They depend on the world alone, so
/// every type's controller answers the same probes.
pub fn probe_percepts(
    map: &Map,
    world: &WorldConfig,
    seed: u64,
    steps: u64,
) -> Result<Vec<Percept>, WorldError> {
    let mut world = World::new(map.clone(), *world, evaluation_seed(seed))?;
    let (mut seen, mut probes) = (HashSet::new(), Vec::new());
    for _ in 0..steps {
        let percept = world.percept();
        if seen.insert(percept) {
            probes.push(percept);
        }
        world.apply(teacher::correct_move(&percept).first());
    }
    Ok(probes)
}

/// The Jaccard index of two sets (1 for two empty sets).
pub fn jaccard<T: Eq + std::hash::Hash>(a: &HashSet<T>, b: &HashSet<T>) -> f64 {
    let union = a.union(b).count();
    if union == 0 {
        1.0
    } else {
        a.intersection(b).count() as f64 / union as f64
    }
}

/// What the comparison reads of a trained controller.
struct Learned {
    /// The frozen controller's move on each probe percept.
    moves: Vec<Move>,
    /// Per node, its (conditions, action) pairs.
    rules: Vec<HashSet<Rule>>,
}

/// A classifier without its strength.
type Rule = ([Ternary; MAX_CONDITIONS], Ternary);

fn pairs<S: Strength, const N: usize>(rules: &RuleBase<S, N>) -> HashSet<Rule> {
    rules
        .classifiers
        .iter()
        .map(|c| (c.conditions, c.action))
        .collect()
}

fn probe<S: Strength>(
    robot: &mut impl Controller<S>,
    probes: &[Percept],
) -> Result<Vec<Move>, RulesError> {
    probes
        .iter()
        .map(|p| {
            Ok(robot
                .decide(p, &Plan::FROZEN)
                .map_err(RulesError::Invalid)?
                .action)
        })
        .collect()
}

/// Decodes a run's rules file (`TrainOutcome::rules`) into its frozen
/// controller, with the parameters it was trained with, and reads it.
fn learned<S: Strength>(
    mode: TrainMode,
    file: &[u8],
    probes: &[Percept],
) -> Result<Learned, RulesError> {
    let (header, body) = rules_file::decode(file)?;
    match mode {
        TrainMode::Monolithic => {
            let mut robot: RobotMonolithic<S> = load(&header, body)?;
            Ok(Learned {
                rules: vec![pairs(&robot.rules())],
                moves: probe(&mut robot, probes)?,
            })
        }
        TrainMode::Modular | TrainMode::Holistic => {
            let mut robot: RobotHierarchy<S> = load(&header, body)?;
            let rules = robot.rules();
            Ok(Learned {
                moves: probe(&mut robot, probes)?,
                rules: vec![
                    pairs(&rules.chase),
                    pairs(&rules.escape),
                    pairs(&rules.avoid),
                    pairs(&rules.select),
                    pairs(&rules.final_),
                ],
            })
        }
    }
}

/// The median of `values`; `None` when there are none.
fn median(values: &[f64]) -> Option<f64> {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(sorted[n / 2]),
        _ => Some((sorted[n / 2 - 1] + sorted[n / 2]) / 2.0),
    }
}

/// One training run's figures.
struct Run {
    numeric: Numeric,
    seed: u64,
    exploit: f64,
    cumulative: f64,
    reached: [Option<u64>; THRESHOLDS.len()],
    saturations: u64,
    rounding_losses: u64,
    trajectory: Trajectory,
    curve: Vec<CurvePoint>,
    learned: Learned,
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

/// The target cost of one type (`scripts/target-cost`); `None`: not measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TargetCost {
    /// Cortex-M4F: instructions of a hierarchy learning cycle (all five nodes learning).
    pub m4f_hierarchy_learn: Option<u64>,
    /// Cortex-M4F: instructions of one 64-classifier system's learning step.
    pub m4f_learn: Option<u64>,
    /// Cortex-M0: instructions of one 64-classifier system's learning step.
    pub m0_learn: Option<u64>,
    /// Cortex-M0 (thumbv6m code; run on mps2-an386, the micro:bit's RAM is
    /// too small): instructions of a hierarchy learning cycle.
    pub m0_hierarchy_learn: Option<u64>,
    /// Cortex-M4F link firmware: flash bytes.
    pub m4f_flash: Option<u64>,
    /// Cortex-M0 link firmware: flash bytes.
    pub m0_flash: Option<u64>,
}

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
}

impl Report {
    fn new(comparison: &Comparison, runs: &[Run]) -> Report {
        let of = |numeric: Numeric| -> Vec<&Run> {
            runs.iter().filter(|r| r.numeric == numeric).collect()
        };
        let reference = of(REFERENCE);
        let mean_exploit = |runs: &[&Run]| Spread::of(&collect(runs, |r| r.exploit)).mean;
        let reference_exploit = mean_exploit(&reference);
        let rows = comparison
            .numerics
            .iter()
            .map(|&numeric| {
                let runs = of(numeric);
                let pairs: Vec<(&Run, &Run)> = runs
                    .iter()
                    .filter_map(|&r| Some((r, *reference.iter().find(|f| f.seed == r.seed)?)))
                    .collect();
                let divergences: Vec<u64> = pairs
                    .iter()
                    .filter_map(|(r, f)| r.trajectory.first_divergence(&f.trajectory))
                    .collect();
                let reached = |i: usize| {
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
                };
                Row {
                    numeric,
                    exploit: Spread::of(&collect(&runs, |r| r.exploit)),
                    exploit_vs_reference_pp: (mean_exploit(&runs) - reference_exploit) * 100.0,
                    cumulative: Spread::of(&collect(&runs, |r| r.cumulative)),
                    steps_to_90: reached(0),
                    steps_to_95: reached(1),
                    saturations: Spread::of(&collect(&runs, |r| r.saturations as f64)).mean,
                    rounding_losses: Spread::of(&collect(&runs, |r| r.rounding_losses as f64)).mean,
                    divergence: (numeric != REFERENCE).then(|| Divergence {
                        mean_step: (!divergences.is_empty()).then(|| {
                            Spread::of(&divergences.iter().map(|&d| d as f64).collect::<Vec<_>>())
                                .mean
                        }),
                        min_step: divergences.iter().copied().min(),
                        never: pairs.len() - divergences.len(),
                    }),
                    agreement: (numeric != REFERENCE).then(|| Agreement {
                        moves: Spread::of(
                            &pairs
                                .iter()
                                .map(|(r, f)| move_agreement(&r.learned, &f.learned))
                                .collect::<Vec<_>>(),
                        ),
                        rules: Spread::of(
                            &pairs
                                .iter()
                                .map(|(r, f)| rule_overlap(&r.learned, &f.learned))
                                .collect::<Vec<_>>(),
                        ),
                    }),
                    target_cost: TargetCost::default(),
                }
            })
            .collect();
        let curves = comparison
            .numerics
            .iter()
            .map(|&n| (n, curve_bands(&of(n))))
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
        json!(self)
    }

    /// The table, one row per type, in markdown.
    pub fn table(&self) -> String {
        const NOT_MEASURED: &str = "not measured (--target-cost)";
        let mut out = String::from(
            "| numeric | exploit ratio: mean (min-max) sd | exploit - f64 (pp) \
             | cumulative ratio: mean (min-max) sd \
             | steps to 90%: median, mean (seeds) | steps to 95%: median, mean (seeds) \
             | saturations per run | rounding losses per run \
             | leaves f64's trajectory at step: mean, min (seeds never) \
             | same move as f64 on probes: mean (min) | rule overlap with f64 (Jaccard) \
             | M4F hierarchy learning cycle (instr.) | M4F one system's learning step (instr.) \
             | M0 hierarchy learning cycle (instr.) | M0 one system's learning step (instr.) \
             | flash M4F / M0 (bytes) |\n",
        );
        out.push_str(&format!("|{}\n", "---|".repeat(16)));
        let spread = |s: &Spread| format!("{:.4} ({:.4}-{:.4}) {:.4}", s.mean, s.min, s.max, s.sd);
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
                "| {} | {} | {:+.2} | {} | {} | {} | {:.1} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.numeric.name(),
                spread(&row.exploit),
                row.exploit_vs_reference_pp,
                spread(&row.cumulative),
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
    /// curves over the seeds with a band of one standard deviation) into
    /// `out` (claimed with [`crate::output::claim_dir`]), each atomically.
    pub fn write(&self, out: &Path, command: &str) -> Result<Vec<PathBuf>, CompareError> {
        let write = |name: &str, text: String| {
            let path = out.join(name);
            crate::output::write_atomic(&path, text.as_bytes()).map_err(|source| {
                CompareError::Write {
                    path: path.clone(),
                    source,
                }
            })?;
            Ok::<_, CompareError>(path)
        };
        let mut files = vec![
            write("report.md", self.markdown(command))?,
            write("curves.csv", self.curves_csv())?,
        ];
        let panel = |y_desc: &str, ratio: fn(&CurveBand) -> &Spread| BandPanel {
            y_desc: y_desc.to_string(),
            series: self
                .curves
                .iter()
                .map(|(numeric, bands)| BandSeries {
                    name: numeric.name().to_string(),
                    points: bands
                        .iter()
                        .map(|b| {
                            let s = ratio(b);
                            BandPoint {
                                step: b.step,
                                mean: s.mean,
                                low: (s.mean - s.sd).max(0.0),
                                high: (s.mean + s.sd).min(1.0),
                            }
                        })
                        .collect(),
                })
                .collect(),
        };
        let svg = out.join("curves.svg");
        plot::band_curves_svg(
            &svg,
            &format!(
                "{} training, seeds 1-{}: correct-move ratio, mean and band of +-1 sd",
                self.mode.name(),
                self.seeds
            ),
            &[
                panel("window ratio (last 1000 moves)", |b| &b.window),
                panel("cumulative ratio", |b| &b.cumulative),
            ],
        )?;
        files.push(svg);
        Ok(files)
    }
}

/// What each column of the table means: the report's text, and
/// `docs/compare-columns.md` (see [`columns_doc`]).
pub const COLUMNS: &str = "
- exploit ratio: correct moves of the controller frozen after training, 20,000 cycles of an
  unseen world; mean over the seeds (min-max) and sample standard deviation.
- exploit - f64: the mean exploit ratio minus f64's, in percentage points.
- cumulative ratio: the paper's figure, correct moves over all training moves.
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
  hierarchy (5 x 64 classifiers, all five learning, GA cycles included) and one
  64-classifier system's learning step (no GA); mean instructions (scripts/target-cost).
- M0 (Cortex-M0, thumbv6m, soft float): one 64-classifier system's learning step on QEMU
  microbit; the hierarchy's learning cycle from the same thumbv6m code run on mps2-an386,
  since the hierarchy does not fit the micro:bit's 16 KB of RAM (QEMU counts the same
  instructions; single-system figures of the two runs agree within about 2 %).
- flash: text + data of the release link firmware.
";

/// `docs/compare-columns.md`: [`COLUMNS`] as a page; a test keeps the file
/// equal to it (`UPDATE_DOCS=1 cargo test -p host-sim columns` rewrites it).
pub fn columns_doc() -> String {
    format!(
        "# The columns of `host-sim compare`\n\n\
         Generated from `host_sim::compare::COLUMNS`, the text `report.md` carries.\n{COLUMNS}"
    )
}

fn collect(runs: &[&Run], figure: impl Fn(&Run) -> f64) -> Vec<f64> {
    runs.iter().map(|r| figure(r)).collect()
}

fn move_agreement(a: &Learned, b: &Learned) -> f64 {
    let same = a.moves.iter().zip(&b.moves).filter(|(x, y)| x == y).count();
    same as f64 / a.moves.len().max(1) as f64
}

fn rule_overlap(a: &Learned, b: &Learned) -> f64 {
    let overlaps: Vec<f64> = a
        .rules
        .iter()
        .zip(&b.rules)
        .map(|(x, y)| jaccard(x, y))
        .collect();
    Spread::of(&overlaps).mean
}

/// The mean curve of `runs`, point by point (they share their steps).
fn curve_bands(runs: &[&Run]) -> Vec<CurveBand> {
    let points = runs.iter().map(|r| r.curve.len()).min().unwrap_or(0);
    (0..points)
        .map(|k| CurveBand {
            step: runs[0].curve[k].step,
            cumulative: Spread::of(&collect(runs, |r| r.curve[k].cumulative)),
            window: Spread::of(&collect(runs, |r| r.curve[k].window)),
        })
        .collect()
}

/// Runs `scripts/target-cost` for `numerics` (its progress goes to stderr)
/// and reads its figures.
pub fn measure_target_cost(
    numerics: &[Numeric],
) -> Result<Vec<(Numeric, TargetCost)>, CompareError> {
    let script = crate::link::qemu::repository().join("scripts/target-cost");
    let output = Command::new("bash")
        .arg(&script)
        .args(numerics.iter().map(|n| n.name()))
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| CompareError::TargetCost(format!("cannot run {}: {e}", script.display())))?;
    if !output.status.success() {
        return Err(CompareError::TargetCost(format!(
            "exited with {}",
            output.status
        )));
    }
    parse_target_cost(&String::from_utf8_lossy(&output.stdout))
}

/// Reads `scripts/target-cost`'s output: a header, then lines of
/// `core numeric metric value`, tab-separated.
pub fn parse_target_cost(text: &str) -> Result<Vec<(Numeric, TargetCost)>, CompareError> {
    use clap::ValueEnum;
    let mut costs: Vec<(Numeric, TargetCost)> = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let bad = || CompareError::TargetCost(format!("unexpected line {line:?}"));
        let [core, numeric, metric, value] = line.split('\t').collect::<Vec<_>>()[..] else {
            return Err(bad());
        };
        let numeric = *Numeric::value_variants()
            .iter()
            .find(|n| n.name() == numeric)
            .ok_or_else(bad)?;
        let value = Some(value.parse::<u64>().map_err(|_| bad())?);
        let index = match costs.iter().position(|(n, _)| *n == numeric) {
            Some(index) => index,
            None => {
                costs.push((numeric, TargetCost::default()));
                costs.len() - 1
            }
        };
        let cost = &mut costs[index].1;
        match (core, metric) {
            ("m4f", "hierarchy-learn") => cost.m4f_hierarchy_learn = value,
            ("m4f", "learn") => cost.m4f_learn = value,
            ("m0", "learn") => cost.m0_learn = value,
            ("m0", "hierarchy-learn") => cost.m0_hierarchy_learn = value,
            ("m4f", "flash") => cost.m4f_flash = value,
            ("m0", "flash") => cost.m0_flash = value,
            _ => return Err(bad()),
        }
    }
    Ok(costs)
}

#[cfg(test)]
mod tests {
    use super::*;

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
                direction: 1,
                speed: 1,
            },
            Move {
                direction: 2,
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
        assert!((row.exploit_vs_reference_pp).abs() < 1e-9);
        let reference = &report.rows[1];
        assert!(reference.divergence.is_none() && reference.agreement.is_none());
        assert!(report.table().contains("(never 1/2)"));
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
    fn target_cost_lines_fill_the_columns() {
        let text = "core\tnumeric\tmetric\tvalue\n\
                    m4f\ti16f16\tflash\t41960\nm4f\ti16f16\tlearn\t3765\n\
                    m4f\ti16f16\thierarchy-learn\t38782\nm0\ti16f16\tflash\t44112\n\
                    m0\ti16f16\tlearn\t11260\nm0\ti16f16\thierarchy-learn\t115048\n\
                    m0\tf64\tlearn\t81254\n";
        let costs = parse_target_cost(text).unwrap();
        assert_eq!(costs.len(), 2);
        assert_eq!(
            costs[0],
            (
                Numeric::I16f16,
                TargetCost {
                    m4f_hierarchy_learn: Some(38782),
                    m4f_learn: Some(3765),
                    m0_learn: Some(11260),
                    m0_hierarchy_learn: Some(115048),
                    m4f_flash: Some(41960),
                    m0_flash: Some(44112),
                }
            )
        );
        assert_eq!(costs[1].1.m0_learn, Some(81254));
        for bad in [
            "h\nm4f\tf16\tlearn\t1\n",
            "h\nm4f\tf32\tlearn\n",
            "h\nm9\tf32\tlearn\t1\n",
        ] {
            assert!(matches!(
                parse_target_cost(bad),
                Err(CompareError::TargetCost(_))
            ));
        }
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
