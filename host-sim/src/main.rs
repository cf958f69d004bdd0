//! `host-sim`: train and evaluate `lcs-nostd` classifier systems on the host.

use clap::{Args, Parser, Subcommand, ValueEnum};
use host_sim::env::mux::Multiplexer;
use host_sim::env::woods::Maze;
use host_sim::link::remote::{connect, RemoteError};
use host_sim::link::{Link, LinkError, LinkSpec};
use host_sim::numeric::Numeric;
use host_sim::output::{claim_dir, AtomicFile, OutputError};
use host_sim::report::compare::{self, CompareError, Comparison};
use host_sim::robot_cli::{self, RobotError, WorldArgs};
use host_sim::train::robot::{defaults, robot_params, Evaluation, TrainConfig, TrainMode};
use host_sim::train::trials::{run_maze, run_mux, CurvePoint, Outcome, RunConfig};
use host_sim::{with_capacity, with_numeric};
use indicatif::{ProgressBar, ProgressStyle};
use lcs_nostd::protocol::{DeviceInfo, Request};
use lcs_nostd::robot::Inputs;
use lcs_nostd::{Credit, Param, ParamError, Params, Selection};
use serde_json::json;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use std::time::{Duration, Instant};

/// `print!` through [`emit`].
macro_rules! out {
    ($($arg:tt)*) => { emit(format_args!($($arg)*)) };
}

/// `println!` through [`emit`].
macro_rules! outln {
    () => { emit(format_args!("\n")) };
    ($($arg:tt)*) => { emit(format_args!("{}\n", format_args!($($arg)*))) };
}

#[derive(Parser)]
#[command(
    version,
    about = "Train and evaluate lcs-nostd classifier systems on the host"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Where the controller runs.
#[derive(clap::Args, Clone, Debug)]
struct TargetArgs {
    /// The device: `inproc` (in this process, through the byte interface),
    /// `qemu` (boot the firmware under QEMU here), `tcp:HOST:PORT` (a target
    /// already running, such as QEMU's UART socket) or `serial:PATH@BAUD`
    /// (a board, such as `serial:/dev/ttyACM0@115200`).
    #[arg(long, default_value = "inproc")]
    link: LinkSpec,
    /// The firmware ELF a `qemu` link boots (default: the build from
    /// `scripts/thumb-build` for the numeric type, built if missing).
    #[arg(long)]
    firmware: Option<PathBuf>,
}

impl TargetArgs {
    fn target(self) -> robot_cli::Target {
        robot_cli::Target {
            link: self.link,
            firmware: self.firmware,
        }
    }
}

/// One robot training run, as `train` and `compare` set it up.
#[derive(clap::Args)]
struct TrainingArgs {
    /// How to train.
    #[arg(long, value_enum, default_value_t = TrainMode::Modular)]
    mode: TrainMode,
    /// Cycles of a run, in all phases together.
    #[arg(long, default_value_t = defaults::STEPS, value_parser = clap::value_parser!(u64).range(0..=MAX_STEPS))]
    steps: u64,
    /// Frozen cycles in each exploit evaluation.
    #[arg(long, default_value_t = defaults::EVAL_STEPS, value_parser = clap::value_parser!(u64).range(1..=MAX_EVAL_STEPS))]
    eval_steps: u64,
    /// Reward for a correct output.
    #[arg(long, default_value_t = defaults::REWARD)]
    reward: f32,
    /// Penalty (a negative reward) for a wrong output. At 30 times the
    /// reward, a rule must be right 97% of the time to keep a positive
    /// strength: that is what drives overgeneral rules out.
    #[arg(long, default_value_t = defaults::PENALTY)]
    penalty: f32,
    /// What the hierarchy's level-1 systems read: the detector fields their
    /// behaviour needs, or the whole 16-bit detector message.
    #[arg(long, value_enum, default_value_t = InputsArg::Needed)]
    inputs: InputsArg,
    /// Modular shaping: a system is frozen once the answers it would give
    /// exploiting were right this often over the last `--shaping-window` cycles.
    #[arg(long, default_value_t = defaults::SHAPING_THRESHOLD)]
    shaping_threshold: f64,
    /// Modular shaping: cycles in a system's own window.
    #[arg(long, default_value_t = defaults::SHAPING_WINDOW as u64, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    shaping_window: u64,
    /// Modular shaping: a phase ends after this many cycles even if a system
    /// has not reached the threshold (default: a quarter of --steps).
    #[arg(long)]
    shaping_cap: Option<u64>,
    /// Exact rules: no `#` in new conditions and no pass-through in actions
    /// (`--dont-care 0 --pass-through 0`), the lookup-table setting.
    #[arg(long)]
    exact_rules: bool,
    /// More training maps, comma-separated: each new episode takes the next
    /// map in turn with the --map one.
    #[arg(long, value_delimiter = ',')]
    maps: Vec<PathBuf>,
    /// How the training world varies from episode to episode while a system
    /// learns, comma-separated: `relocate` (the goal and the lair move to
    /// random free cells), `random-maps` (every other episode on a freshly
    /// generated map), or `none`. Default: both.
    #[arg(long, value_enum, value_delimiter = ',')]
    vary: Option<Vec<VaryArg>>,
    /// While the trainer drives (modular levels 1 and 2), the probability
    /// that its move is random instead of the teacher's.
    #[arg(long, default_value_t = defaults::TRAINER_RANDOM)]
    trainer_random: f32,
    #[command(flatten)]
    world: WorldArgs,
    #[command(flatten)]
    params: ParamArgs,
}

/// A way the training world varies.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum VaryArg {
    /// The goal and the lair move to random free cells.
    Relocate,
    /// Every other episode on a generated map.
    RandomMaps,
    /// No variation.
    None,
}

/// What the hierarchy's level 1 reads.
#[derive(Clone, Copy, ValueEnum)]
enum InputsArg {
    /// The fields each behaviour needs.
    Needed,
    /// All 16 detector bits.
    Full,
}

impl From<InputsArg> for Inputs {
    fn from(arg: InputsArg) -> Self {
        match arg {
            InputsArg::Needed => Inputs::Needed,
            InputsArg::Full => Inputs::Full,
        }
    }
}

impl TrainingArgs {
    /// The run's configuration for `seed`, and its checked parameters.
    fn config(self, seed: u64) -> Result<(TrainConfig, Params), CliError> {
        let (map, world) = self.world.load()?;
        let maps = self
            .maps
            .iter()
            .map(|path| robot_cli::load_map(path))
            .collect::<Result<_, _>>()?;
        let mut params = self.params.apply(robot_params());
        if self.exact_rules {
            params.dont_care = 0.0;
            params.pass_through = 0.0;
        }
        in_range("--reward", self.reward, "in (0, 10000]", |r| {
            r > 0.0 && r <= 10_000.0
        })?;
        in_range("--penalty", self.penalty, "in [0, 30000]", |p| {
            (0.0..=30_000.0).contains(&p)
        })?;
        in_range(
            "--shaping-threshold",
            self.shaping_threshold as f32,
            "in [0, 1]",
            |t| (0.0..=1.0).contains(&t),
        )?;
        in_range("--trainer-random", self.trainer_random, "in [0, 1]", |p| {
            (0.0..=1.0).contains(&p)
        })?;
        let mut config = TrainConfig::new(self.mode, self.steps, seed);
        config.inputs = self.inputs.into();
        config.map = map;
        config.world = world;
        config.variation.maps = maps;
        if let Some(vary) = &self.vary {
            config.variation.relocate = vary.contains(&VaryArg::Relocate);
            config.variation.random_maps = vary.contains(&VaryArg::RandomMaps);
        }
        config.reward = self.reward;
        config.penalty = self.penalty;
        config.shaping.threshold = self.shaping_threshold;
        config.shaping.window = self.shaping_window as usize;
        if let Some(cap) = self.shaping_cap {
            config.shaping.cap = cap;
        }
        config.trainer_random = self.trainer_random;
        config.eval_steps = self.eval_steps;
        Ok((config, params))
    }
}

/// The paths, for "wrote ..." lines.
fn listed(files: &[PathBuf]) -> String {
    files
        .iter()
        .map(|f| f.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[derive(Subcommand)]
enum Command {
    /// Train the paper's robot (the main job): hierarchy, modular shaping, I16F16 by default.
    Train {
        /// Seed of the run.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Strength type.
        #[arg(long, value_enum, default_value_t = Numeric::I16f16)]
        numeric: Numeric,
        /// Where the curve, plot, rules and picture go.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Print one JSON object as the last line of stdout.
        #[arg(long)]
        json: bool,
        /// Write every cycle to this CSV file (see docs/trace.md for the columns).
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Replace the results of an earlier run in --out (and the --trace file).
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        target: TargetArgs,
        #[command(flatten)]
        training: TrainingArgs,
    },
    /// Fixed point against floating point: the same training with each
    /// strength type, seeds 1..=N in parallel, and a report next to f64
    /// (report.md, curves.csv, curves.svg).
    Compare {
        /// Seeds 1..=N for each type.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1000))]
        seeds: u64,
        /// Strength types to compare, comma-separated; f64 is the reference
        /// and runs in process even when it is not listed.
        #[arg(
            long,
            value_enum,
            value_delimiter = ',',
            default_value = "i16f16,i20f12,f32,f64"
        )]
        numerics: Vec<Numeric>,
        /// Runs at once (default: the available cores in process, 1 over a
        /// device link: a QEMU run trains at about 400 steps a second).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
        jobs: Option<u64>,
        /// Also measure instructions per learning step and flash size on the
        /// Cortex-M4F and Cortex-M0 (scripts/target-cost: thumb builds and QEMU).
        #[arg(long)]
        target_cost: bool,
        /// Where the report goes.
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
        /// Print the table as one JSON object on the last line of stdout.
        #[arg(long)]
        json: bool,
        /// Replace the results of an earlier comparison in --out.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        target: TargetArgs,
        #[command(flatten)]
        training: TrainingArgs,
    },
    /// Run a saved rule base frozen and report its correct-move ratio.
    Eval {
        /// A rules file written by `train` (`out/rules.lcsr`).
        #[arg(long)]
        rules: PathBuf,
        /// Frozen cycles.
        #[arg(long, default_value_t = defaults::EVAL_STEPS, value_parser = clap::value_parser!(u64).range(1..=MAX_EVAL_STEPS))]
        steps: u64,
        /// Seed of the evaluation world (default: the one `train` evaluated
        /// in, so the same map gives the training's figure).
        #[arg(long)]
        seed: Option<u64>,
        /// Evaluate on this many generated maps (walls, rooms, corridors,
        /// rocks; drawn from the seed) instead of the --map one: worlds the
        /// controller has never seen.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
        generated: Option<u32>,
        /// Print one JSON object as the last line of stdout.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        world: WorldArgs,
    },
    /// Open a session with a device and print what it reports.
    Ping {
        #[command(flatten)]
        target: TargetArgs,
        /// Strength type of an `inproc` device, or of the `qemu` firmware.
        #[arg(long, value_enum, default_value_t = Numeric::I16f16)]
        numeric: Numeric,
    },
    /// Print a saved rule base.
    Show {
        /// A rules file written by `train`.
        #[arg(long)]
        rules: PathBuf,
    },
    /// Wilson's BOOLE task: the k-multiplexer (single-step).
    Mux {
        /// Input width: 3, 6, 11 or 20.
        #[arg(long, default_value_t = 6)]
        bits: u8,
        #[command(flatten)]
        common: Common,
    },
    /// Wilson's ANIMAT woods: find food in a toroidal maze (multi-step).
    Maze {
        /// Map file: `.` empty, letters for rocks and foods.
        #[arg(long, default_value = "maps/woods1.txt")]
        map: PathBuf,
        /// Letters that are rocks.
        #[arg(long, default_value = "O")]
        rocks: String,
        /// Letters that are food.
        #[arg(long, default_value = "F")]
        foods: String,
        #[command(flatten)]
        common: Common,
    },
}

#[derive(Args)]
struct Common {
    /// Trials in all; explore and exploit trials alternate.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000_000))]
    trials: Option<u32>,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Strength type.
    #[arg(long, value_enum, default_value_t = Numeric::I16f16)]
    numeric: Numeric,
    /// Classifiers (64, 128, 256, 400, 800 or 1600).
    #[arg(long)]
    population: Option<usize>,
    /// Reward for success.
    #[arg(long)]
    reward: Option<f32>,
    /// Exploit trials in the moving window.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    window: u64,
    /// Write the learning curve as CSV here.
    #[arg(long)]
    curve: Option<PathBuf>,
    /// Print one JSON object as the last line of stdout.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    params: ParamArgs,
}

/// Overrides of the task's default parameters.
#[derive(Args)]
struct ParamArgs {
    /// C_bid of eq. 1.
    #[arg(long)]
    bid_coefficient: Option<f32>,
    /// Weight of specificity in the bid (1 = eq. 1).
    #[arg(long)]
    specificity_weight: Option<f32>,
    /// Relative bid noise on learning steps.
    #[arg(long)]
    bid_noise: Option<f32>,
    /// Tax_bid of eq. 4.
    #[arg(long)]
    bid_tax: Option<f32>,
    /// Tax_life of eq. 3.
    #[arg(long)]
    life_tax: Option<f32>,
    /// Bucket-brigade discount.
    #[arg(long)]
    discount: Option<f32>,
    /// Who wins an auction.
    #[arg(long, value_enum)]
    credit: Option<CreditArg>,
    /// How learning steps pick the winner.
    #[arg(long, value_enum)]
    selection: Option<SelectionArg>,
    /// P(#) in new conditions.
    #[arg(long)]
    dont_care: Option<f32>,
    /// P(#) in new actions: Holland's pass-through, which copies the
    /// matched message's bit.
    #[arg(long)]
    pass_through: Option<f32>,
    /// Crossover probability.
    #[arg(long)]
    crossover: Option<f32>,
    /// Mutation probability per position.
    #[arg(long)]
    mutation: Option<f32>,
    /// Learning steps between GA runs.
    #[arg(long)]
    ga_period: Option<u32>,
    /// Offspring pairs per GA run.
    #[arg(long)]
    ga_pairs: Option<u8>,
    /// SCS crowding factor: replacement candidates per offspring.
    #[arg(long)]
    crowding_factor: Option<u8>,
    /// SCS crowding subpopulation: each candidate is the weakest of this many.
    #[arg(long)]
    crowding_subpop: Option<u8>,
    /// Cover when the match set is weaker than this fraction of the mean.
    #[arg(long)]
    cover_threshold: Option<f32>,
    /// Offspring take half their parents' strength (ZCS), parents keep half.
    #[arg(long)]
    conserve_strength: Option<bool>,
    /// New rules inherit strength (true) or start at the initial strength.
    #[arg(long)]
    inherit_strength: Option<bool>,
    /// Probability that a learning step picks its winner uniformly.
    #[arg(long)]
    explore_uniform: Option<f32>,
    /// Draw GA parents from the match set (niche GA).
    #[arg(long)]
    niche_ga: Option<bool>,
}

#[derive(Clone, Copy, ValueEnum)]
enum CreditArg {
    Winner,
    ActionSet,
}

#[derive(Clone, Copy, ValueEnum)]
enum SelectionArg {
    HighestBid,
    Roulette,
    Uniform,
}

impl ParamArgs {
    fn apply(&self, mut p: Params) -> Params {
        let set = |target: &mut f32, value: Option<f32>| {
            if let Some(v) = value {
                *target = v;
            }
        };
        set(&mut p.bid_coefficient, self.bid_coefficient);
        set(&mut p.specificity_weight, self.specificity_weight);
        set(&mut p.bid_noise, self.bid_noise);
        set(&mut p.bid_tax, self.bid_tax);
        set(&mut p.life_tax, self.life_tax);
        set(&mut p.discount, self.discount);
        set(&mut p.dont_care, self.dont_care);
        set(&mut p.pass_through, self.pass_through);
        set(&mut p.crossover, self.crossover);
        set(&mut p.mutation, self.mutation);
        set(&mut p.cover_threshold, self.cover_threshold);
        if let Some(c) = self.credit {
            p.credit = match c {
                CreditArg::Winner => Credit::Winner,
                CreditArg::ActionSet => Credit::ActionSet,
            };
        }
        if let Some(s) = self.selection {
            p.selection = match s {
                SelectionArg::HighestBid => Selection::HighestBid,
                SelectionArg::Roulette => Selection::Roulette,
                SelectionArg::Uniform => Selection::Uniform,
            };
        }
        p.ga_period = self.ga_period.unwrap_or(p.ga_period);
        p.ga_pairs = self.ga_pairs.unwrap_or(p.ga_pairs);
        p.crowding_factor = self.crowding_factor.unwrap_or(p.crowding_factor);
        p.crowding_subpop = self.crowding_subpop.unwrap_or(p.crowding_subpop);
        p.conserve_strength = self.conserve_strength.unwrap_or(p.conserve_strength);
        p.niche_ga = self.niche_ga.unwrap_or(p.niche_ga);
        p.inherit_strength = self.inherit_strength.unwrap_or(p.inherit_strength);
        set(&mut p.explore_uniform, self.explore_uniform);
        p
    }
}

/// The most cycles a `train` or `compare` run may ask for.
const MAX_STEPS: u64 = 100_000_000;

/// The most cycles a frozen evaluation may ask for.
const MAX_EVAL_STEPS: u64 = 10_000_000;

/// Refuses `value` for `flag` unless `ok` (NaN never is).
fn in_range(flag: &str, value: f32, range: &str, ok: impl Fn(f32) -> bool) -> Result<(), CliError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(CliError::Flag(format!("{flag} {value}: must be {range}")))
    }
}

/// The command-line flag of a parameter.
fn flag(param: Param) -> String {
    format!("--{}", param.name().replace('_', "-"))
}

/// Checks `params` for each strength type in `numerics`: its ranges, and
/// that each type holds every rate within 5%; notes smaller differences.
fn check_params(params: &Params, numerics: &[Numeric]) -> Result<(), CliError> {
    for &numeric in numerics {
        let (result, held) = with_numeric!(numeric, S => (
            params.validate_for::<S>(),
            params.held_as::<S>().collect::<Vec<_>>(),
        ));
        match result {
            Err(lcs_nostd::Error::Param(ParamError::Range(param))) => {
                return Err(CliError::Flag(format!(
                    "{} {}: {} must be {}",
                    flag(param),
                    params.value(param),
                    param.name(),
                    param.range()
                )));
            }
            Err(lcs_nostd::Error::Param(ParamError::Unrepresentable(param))) => {
                let value = params.value(param);
                let as_held = held
                    .iter()
                    .find(|&&(p, _, _)| p == param)
                    .map_or(value, |&(_, _, h)| h);
                return Err(CliError::Flag(format!(
                    "{} {value}: {} holds it as {as_held}, zero or more than 5% off; choose a value the type can hold",
                    flag(param),
                    numeric.name(),
                )));
            }
            Err(e) => return Err(e.into()),
            Ok(()) => {}
        }
        for (param, value, as_held) in held {
            if ((as_held - value) / value).abs() > 0.01 {
                eprintln!(
                    "host-sim: note: {} {value} is held as {as_held} in {}",
                    flag(param),
                    numeric.name()
                );
            }
        }
    }
    Ok(())
}

/// Everything that can stop a run, each with a message for the user.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    Size(#[from] host_sim::env::mux::SizeError),
    #[error(transparent)]
    Population(#[from] host_sim::numeric::PopulationError),
    #[error("{path}: {source}")]
    Map {
        path: PathBuf,
        source: host_sim::env::woods::MapError,
    },
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("invalid configuration: {0}")]
    Engine(#[from] lcs_nostd::Error),
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error(transparent)]
    Link(#[from] LinkError),
    #[error(transparent)]
    Remote(#[from] RemoteError),
    #[error(transparent)]
    Compare(#[from] CompareError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("{0}")]
    Flag(String),
}

fn progress_bar(trials: u32, json: bool) -> ProgressBar {
    if json {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(trials as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    bar
}

fn write_curve(path: &Path, column: &str, curve: &[CurvePoint]) -> Result<(), CliError> {
    let mut text = format!("trial,{column}\n");
    for point in curve {
        text.push_str(&format!("{},{:.6}\n", point.trial, point.value));
    }
    host_sim::output::write_atomic(path, text.as_bytes()).map_err(|source| CliError::Write {
        path: path.to_owned(),
        source,
    })
}

fn config(
    common: &Common,
    defaults: Params,
    trials: u32,
    reward: f32,
) -> Result<RunConfig, CliError> {
    let config = RunConfig {
        trials: common.trials.unwrap_or(trials),
        seed: common.seed,
        params: common.params.apply(defaults),
        reward: common.reward.unwrap_or(reward),
        window: common.window as usize,
        curve_every: 100,
    };
    in_range("--reward", config.reward, "in (0, 10000]", |r| {
        r > 0.0 && r <= 10_000.0
    })?;
    check_params(&config.params, &[common.numeric])?;
    Ok(config)
}

fn finish(
    common: &Common,
    column: &str,
    outcome: &Outcome,
    mut summary: serde_json::Value,
) -> Result<(), CliError> {
    if let Some(path) = &common.curve {
        write_curve(path, column, &outcome.curve)?;
    }
    let stats = &outcome.stats;
    summary["covers"] = json!(stats.covers);
    summary["ga_runs"] = json!(stats.ga_runs);
    summary["saturations"] = json!(stats.arith.saturations);
    summary["rounding_losses"] = json!(stats.arith.rounding_losses);
    if common.json {
        outln!("{summary}");
    } else {
        for (key, value) in summary.as_object().into_iter().flatten() {
            outln!("{key:>18}: {value}");
        }
    }
    Ok(())
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Train {
            seed,
            numeric,
            out,
            json,
            trace,
            force,
            target,
            training,
        } => {
            let (config, params) = training.config(seed)?;
            check_params(&params, &[numeric])?;
            claim_dir(&out, &robot_cli::TRAIN_FILES, force)?;
            if let Some(path) = trace.as_ref().filter(|p| p.exists() && !force) {
                return Err(CliError::Output(OutputError::Exists(path.clone())));
            }
            let (mode, steps) = (config.mode, config.steps);
            let write_error = |path: &Path| {
                let path = path.to_owned();
                move |source| CliError::Write { path, source }
            };
            let mut trace_file = match &trace {
                Some(path) => {
                    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                        std::fs::create_dir_all(dir).map_err(write_error(dir))?;
                    }
                    let mut file = AtomicFile::create(path).map_err(write_error(path))?;
                    writeln!(file, "{}", robot_cli::trace_header()).map_err(write_error(path))?;
                    Some(file)
                }
                None => None,
            };
            let mut trace_failed = None;
            let bar = progress_bar(steps.min(u32::MAX as u64) as u32, json);
            let started = Instant::now();
            let every = config.curve_every;
            let outcome =
                robot_cli::train_with(numeric, &config, params, &target.target(), |seen| {
                    if seen.step.is_multiple_of(every) {
                        bar.set_position(seen.step);
                        bar.set_message(format!("correct-move ratio {:.4}", seen.cumulative));
                    }
                    if let Some(file) = &mut trace_file {
                        if let Err(e) = writeln!(file, "{}", robot_cli::trace_row(seen)) {
                            trace_failed.get_or_insert(e);
                        }
                    }
                })?;
            bar.finish_and_clear();
            if let (Some(path), Some(file)) = (&trace, trace_file) {
                if let Some(e) = trace_failed {
                    return Err(write_error(path)(e));
                }
                file.commit().map_err(write_error(path))?;
            }
            let files = robot_cli::write_outputs(&out, mode, &outcome)?;
            let mut summary = robot_cli::summary(mode, numeric, &config, &outcome);
            summary["seconds"] = json!(started.elapsed().as_secs_f64());
            if json {
                outln!("{summary}");
            } else {
                out!("{}", robot_cli::table(&outcome));
                outln!("wrote {}", listed(&files));
            }
            Ok(())
        }
        Command::Compare {
            seeds,
            numerics,
            jobs,
            target_cost,
            out,
            json,
            force,
            target,
            training,
        } => {
            let (config, params) = training.config(1)?;
            claim_dir(&out, &compare::COMPARE_FILES, force)?;
            let steps = config.steps;
            let comparison = Comparison {
                numerics,
                seeds,
                config,
                params,
                target: target.target(),
                jobs: jobs.map(|j| j as usize),
            };
            comparison.validate()?;
            let mut numerics = comparison.numerics.clone();
            numerics.push(compare::REFERENCE);
            check_params(&comparison.params, &numerics)?;
            let costs = if target_cost {
                Some(compare::measure_target_cost(&comparison.numerics)?)
            } else {
                None
            };
            let total = comparison.runs() * steps;
            let bar = progress_bar(total.min(u32::MAX as u64) as u32, json);
            bar.set_message(format!("{} runs", comparison.runs()));
            let started = Instant::now();
            let mut report = comparison.run(&|steps| bar.inc(steps))?;
            bar.finish_and_clear();
            if let Some(costs) = &costs {
                report.set_target_cost(costs);
            }
            let command = std::iter::once("host-sim".to_string())
                .chain(std::env::args().skip(1))
                .collect::<Vec<_>>()
                .join(" ");
            let files = report.write(&out, &command)?;
            if json {
                let mut summary = report.json();
                summary["seconds"] = json!(started.elapsed().as_secs_f64());
                summary["files"] = json!(files);
                outln!("{summary}");
            } else {
                out!("{}", report.table());
                outln!(
                    "{} runs in {:.1} s; wrote {}",
                    comparison.runs(),
                    started.elapsed().as_secs_f64(),
                    listed(&files)
                );
            }
            Ok(())
        }
        Command::Eval {
            rules,
            steps,
            seed,
            generated,
            json,
            world,
        } => {
            let (map, world) = world.load()?;
            let maps = match generated {
                None => vec![map],
                Some(count) => robot_cli::generated_maps(count, seed.unwrap_or(1), &world)?,
            };
            let (header, seed, evals) = robot_cli::eval_file(&rules, &maps, &world, seed, steps)?;
            let eval = evals
                .iter()
                .fold(Evaluation::default(), |all, e| all.merged(e));
            let mut summary = json!({
                "rules": rules.display().to_string(), "mode": header.mode.name(), "numeric": header.numeric,
                "seed": seed, "maps": maps.len(), "steps": eval.steps(), "exploit_correct_ratio": eval.ratio(),
                "catches": eval.catches, "losses": eval.losses,
                "node_exploit_ratios": host_sim::train::robot::PerNode(eval.nodes),
                "saturations": eval.arith.saturations, "rounding_losses": eval.arith.rounding_losses,
            });
            if generated.is_some() {
                summary["map_ratios"] =
                    json!(evals.iter().map(Evaluation::ratio).collect::<Vec<_>>());
            }
            if json {
                outln!("{summary}");
            } else {
                for (key, value) in summary.as_object().into_iter().flatten() {
                    outln!("{key:>22}: {value}");
                }
            }
            Ok(())
        }
        Command::Ping { target, numeric } => {
            let (info, times) = ping(&target.target(), numeric)?;
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            outln!(
                "device: protocol {}, numeric {}, capacities {:?}, build {:?}",
                info.version,
                info.numeric,
                info.capacities,
                info.build.as_str(),
            );
            outln!(
                "first answer {:.3} ms; round trip {:.3} ms (median of {}, max {:.3} ms)",
                ms(times.first),
                ms(times.round_trips[PING_ROUND_TRIPS / 2]),
                PING_ROUND_TRIPS,
                ms(times.round_trips[PING_ROUND_TRIPS - 1]),
            );
            Ok(())
        }
        Command::Show { rules } => {
            out!("{}", robot_cli::show_file(&rules)?);
            Ok(())
        }
        Command::Mux { bits, common } => {
            let mux = Multiplexer::new(bits)?;
            let defaults = host_sim::train::trials::mux_params();
            let trials = if bits <= 6 { 50_000 } else { 200_000 };
            let config = config(&common, defaults, trials, 100.0)?;
            let population = common
                .population
                .unwrap_or(if bits <= 6 { 400 } else { 800 });
            let bar = progress_bar(config.trials, common.json);
            let started = Instant::now();
            let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
                run_mux::<S, N>(mux, &config, &[0.95, 0.98], |t| if t % 1000 == 0 { bar.set_position(t as u64) })
            ))??;
            bar.finish_and_clear();
            let summary = json!({
                "task": "mux", "bits": bits, "seed": common.seed,
                "numeric": common.numeric.name(), "population": population,
                "trials": config.trials, "exploit_accuracy": outcome.value,
                "trials_to_95": outcome.reached[0], "trials_to_98": outcome.reached[1],
                "seconds": started.elapsed().as_secs_f64(),
            });
            finish(&common, "exploit_accuracy", &outcome, summary)
        }
        Command::Maze {
            map,
            rocks,
            foods,
            common,
        } => {
            let text = std::fs::read_to_string(&map).map_err(|source| CliError::Read {
                path: map.clone(),
                source,
            })?;
            let maze = Maze::parse(&text, &rocks, &foods).map_err(|source| CliError::Map {
                path: map.clone(),
                source,
            })?;
            let config = config(
                &common,
                host_sim::train::trials::maze_params(),
                10_000,
                1000.0,
            )?;
            let population = common.population.unwrap_or(400);
            let bar = progress_bar(config.trials, common.json);
            let started = Instant::now();
            let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
                run_maze::<S, N>(&maze, &config, &[], |t| if t % 100 == 0 { bar.set_position(t as u64) })
            ))??;
            bar.finish_and_clear();
            let summary = json!({
                "task": "maze", "map": map.display().to_string(), "seed": common.seed,
                "numeric": common.numeric.name(), "population": population,
                "trials": config.trials, "steps_to_food": outcome.value,
                "optimal_steps": maze.optimal_steps(),
                "seconds": started.elapsed().as_secs_f64(),
            });
            finish(&common, "steps_to_food", &outcome, summary)
        }
    }
}

/// How long a device took to answer.
struct PingTimes {
    /// The handshake, the first request after opening the link.
    first: Duration,
    /// Later round trips, sorted.
    round_trips: Vec<Duration>,
}

/// Round trips `ping` times after the handshake.
const PING_ROUND_TRIPS: usize = 10;

/// The handshake with `target`'s device, then [`PING_ROUND_TRIPS`] cheap
/// requests: the first answer can wait on the link itself (QEMU's
/// pseudo-terminal notices a new reader only once a second), so it is
/// reported apart from the round trip.
fn ping(target: &robot_cli::Target, numeric: Numeric) -> Result<(DeviceInfo, PingTimes), CliError> {
    let transport =
        with_numeric!(numeric, S => connect::<S>(&target.link, target.firmware.as_deref()))?;
    let mut link = Link::new(transport);
    let started = Instant::now();
    let info = link.hello()?;
    let first = started.elapsed();
    let mut round_trips = Vec::with_capacity(PING_ROUND_TRIPS);
    for _ in 0..PING_ROUND_TRIPS {
        let started = Instant::now();
        link.request(Request::Stats)?;
        round_trips.push(started.elapsed());
    }
    round_trips.sort();
    Ok((info, PingTimes { first, round_trips }))
}

/// Writes to stdout; a reader that went away (`host-sim ... | head`) ends
/// the program quietly instead of panicking.
fn emit(args: std::fmt::Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("host-sim: error: stdout: {e}");
        std::process::exit(2);
    }
}

/// `text` with its control characters but line ends and tabs escaped, so
/// an error quoting a file cannot drive the terminal.
fn escaped(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control() => c.escape_debug().to_string(),
            c => c.to_string(),
        })
        .collect()
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("host-sim: error: {}", escaped(&error.to_string()));
            ExitCode::from(2)
        }
    }
}
