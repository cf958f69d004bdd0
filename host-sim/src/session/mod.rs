//! The robot's sessions: training on a target (in process or over a link),
//! evaluating, showing and replaying a rules file, and the files and tables
//! a training leaves; what `host-sim train`, `eval`, `show` and `replay` run.

use crate::env::world::{ConfigError, Event, Map, MapError, WorldConfig, MAX_MAP_BYTES};
use crate::link::remote::{connect, Remote, RemoteError};
use crate::link::{Link, LinkSpec, Transport};
use crate::numeric::Numeric;
use crate::report::plot::{self, LearningCurve, PhaseCurve, WorldPicture};
use crate::report::replay::{self, Replay};
use crate::report::rules_file::{self, Header, RulesError};
use crate::report::rules_text::{self, SystemRules, View};
use crate::train::robot::{
    evaluate, evaluate_cycles, evaluation_seed, total_arith, train, Driver, Evaluation,
    Observation, PerNode, PhaseReport, RobotHierarchy, RobotMonolithic, TrainConfig, TrainError,
    TrainMode, Trainee, PAPER_MAP_NAME,
};
use crate::with_numeric;
use lcs_nostd::robot::{Controller, HierarchyRules, Inputs, Node, NODES};
use lcs_nostd::{Params, RuleBase, Stats, Strength};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Where a world comes from: a map file (or the built-in paper map), a TOML
/// file of world parameters, and single parameters overriding the file's.
#[derive(Clone, Debug, Default)]
pub struct WorldSource {
    /// Map file; `None`: the built-in paper map.
    pub map: Option<PathBuf>,
    /// TOML file of world parameters.
    pub config: Option<PathBuf>,
    /// Emergency radius.
    pub emergency_radius: Option<u32>,
    /// Lost radius.
    pub lost_radius: Option<u32>,
    /// The object steps once every this many cycles.
    pub object_period: Option<u32>,
    /// Cycles per episode at most.
    pub episode_limit: Option<u32>,
}

/// Everything `train`, `eval` and `show` can refuse.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A map that does not parse.
    #[error("{path}: {source}")]
    Map {
        /// The file.
        path: PathBuf,
        /// Where and why.
        source: MapError,
    },
    /// A world configuration that does not parse or validate.
    #[error("{path}: {source}")]
    Config {
        /// The file (or `flags`).
        path: PathBuf,
        /// Where and why.
        source: ConfigError,
    },
    /// A rules file that is refused.
    #[error("{path}: {source}")]
    Rules {
        /// The file.
        path: PathBuf,
        /// Why.
        source: RulesError,
    },
    /// A file larger than its kind may be.
    #[error("{path}: larger than {limit} bytes, too large for what it should hold")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit.
        limit: u64,
    },
    /// A file that cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file that cannot be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A picture that cannot be drawn.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    /// Training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// The device could not be used.
    #[error(transparent)]
    Remote(#[from] RemoteError),
    /// A replay that cannot be made.
    #[error(transparent)]
    Replay(#[from] replay::ReplayError),
    /// The monolithic baseline asked to run on a device (over the link named).
    #[error("the monolithic baseline runs only in process, not over the link {0}")]
    MonolithicLink(String),
}

/// The most bytes a world configuration file may have.
const MAX_CONFIG_BYTES: u64 = 64 * 1024;

/// The bytes of the file at `path`, refused if there are more than `limit`
/// (before they are all read: `/dev/zero` is refused, not read).
fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, RobotError> {
    use std::io::Read;
    let io = |source| RobotError::Read {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(RobotError::TooLarge {
            path: path.to_owned(),
            limit,
        });
    }
    Ok(bytes)
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), RobotError> {
    crate::output::write_atomic(path, bytes.as_ref())
        .map_err(crate::output::write_error(path))
        .map_err(RobotError::from)
}

/// The header line of `train --trace`: one row per cycle.
///
/// - `step`: cycles so far, this one included;
/// - `phase`: the training phase;
/// - `percept`: the 16 detector bits (object bearing, lair bearing, obstacle
///   ring, emergency, lost; see `lcs_nostd::robot::Percept`);
/// - `controller_move`: the move the controller's effectors output, the one
///   judged, as its 4-bit effector message (direction, most significant bit
///   first, then 1 for two steps);
/// - `executed_move`: the move the world executed (the trainer's while it drives);
/// - `teacher_drives`: 1 when the trainer moved the robot;
/// - `correct`: 1 when `controller_move` is a correct move; its mean over
///   the file is the summary's `cumulative_correct_ratio`;
/// - `posted_<system>`: the move message each system posted (`AVOID`'s in
///   world directions), empty when the controller has no such system;
/// - `correct_<system>`: 1 when it was right by its own signal, empty when none.
pub fn trace_header() -> String {
    let mut header =
        String::from("step,phase,percept,controller_move,executed_move,teacher_drives,correct");
    for prefix in ["posted", "correct"] {
        for node in Node::ALL {
            let _ = write!(header, ",{prefix}_{}", node.name().to_lowercase());
        }
    }
    header
}

/// One row of `train --trace` (see [`trace_header`]).
pub fn trace_row(seen: &Observation) -> String {
    let mut row = format!(
        "{},{},{},{},{},{},{}",
        seen.step,
        seen.phase.name,
        seen.percept.to_message(),
        seen.trace.action.to_message(),
        seen.executed.to_message(),
        (seen.phase.driver == Driver::Teacher) as u8,
        seen.judgement.whole as u8
    );
    for posted in &seen.trace.posted {
        row.push(',');
        if let Some(m) = posted {
            let _ = write!(row, "{}", m.to_message());
        }
    }
    for own in &seen.judgement.own {
        row.push(',');
        if let Some(correct) = own {
            let _ = write!(row, "{}", *correct as u8);
        }
    }
    row
}

/// The most bytes a row of `train --trace` takes besides its step number:
/// a phase name of at most 9 characters (`operation`; `monolithic`, one
/// more, posts no moves), 24 percept and move bits, 2 flags, 5 posted
/// moves of 4 bits, 5 flags, 16 commas and the line end.
const TRACE_ROW_BYTES: u64 = 9 + 24 + 2 + 20 + 5 + 16 + 1;

/// The bytes `train --trace` writes for `steps` cycles, at most: every row
/// counted with the longest step number.
pub fn trace_bytes(steps: u64) -> u64 {
    let step_digits = u64::from(steps.max(1).ilog10()) + 1;
    steps * (TRACE_ROW_BYTES + step_digits)
}

/// The map in the file at `path` (at most [`MAX_MAP_BYTES`]).
pub fn load_map(path: &Path) -> Result<Map, RobotError> {
    let text = String::from_utf8_lossy(&read_at_most(path, MAX_MAP_BYTES)?).into_owned();
    Map::parse(&text).map_err(|source| RobotError::Map {
        path: path.to_owned(),
        source,
    })
}

impl WorldSource {
    /// The map's name in reports: its file, or the built-in paper map.
    pub fn map_name(&self) -> String {
        self.map
            .as_ref()
            .map_or_else(|| PAPER_MAP_NAME.into(), |path| path.display().to_string())
    }

    /// The map and configuration these options name.
    pub fn load(&self) -> Result<(Map, WorldConfig), RobotError> {
        let map = match &self.map {
            None => Map::paper(),
            Some(path) => load_map(path)?,
        };
        let mut config = match &self.config {
            None => WorldConfig::default(),
            Some(path) => {
                let text =
                    String::from_utf8_lossy(&read_at_most(path, MAX_CONFIG_BYTES)?).into_owned();
                WorldConfig::from_toml(&text).map_err(|source| RobotError::Config {
                    path: path.clone(),
                    source,
                })?
            }
        };
        let set = |target: &mut u32, value: Option<u32>| *target = value.unwrap_or(*target);
        set(&mut config.emergency_radius, self.emergency_radius);
        set(&mut config.lost_radius, self.lost_radius);
        set(&mut config.object_period, self.object_period);
        set(&mut config.episode_limit, self.episode_limit);
        config.validate().map_err(|source| RobotError::Config {
            path: "flags".into(),
            source,
        })?;
        Ok((map, config))
    }
}

/// What a finished training run produced.
pub struct TrainOutcome {
    /// Per-phase figures.
    pub phases: Vec<PhaseReport>,
    /// The frozen controller's evaluation after the last phase.
    pub evaluation: Evaluation,
    /// The rules file's bytes.
    pub rules: Vec<u8>,
    /// The rules as text.
    pub rules_text: String,
    /// One evaluation episode, for the picture.
    pub picture: WorldPicture,
    /// The trained controller's counters, per node.
    pub stats: [Stats; NODES],
    /// Each system's mean specificity (`None` for a system the controller lacks).
    pub specificity: [Option<f32>; NODES],
    /// The classifier systems' parameters the run used.
    pub params: Params,
    /// Moves in the window of the curve's window ratio.
    pub window: usize,
}

/// A controller with a saved form.
pub(crate) trait Robot<S: Strength>: Controller<S> + Clone {
    type Rules: serde::Serialize + serde::de::DeserializeOwned;
    fn build(params: Params, seed: u64, inputs: Inputs) -> Result<Self, lcs_nostd::Error>;
    fn rules(&self) -> Self::Rules;
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error>;
    /// Each system's rules, for [`rules_text`]; `inputs`: what level 1 reads.
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules>;
    fn specificity(&self) -> [Option<f32>; NODES];
}

/// The rules of `robot`, saved with `header`, as a person reads them: what
/// `show` prints and `train` writes to `rules.txt`.
fn readable<S: Strength, R: Robot<S>>(header: &Header, robot: &R) -> String {
    rules_text::text(&title(header), &robot.systems(header.inputs))
}

/// The first line of a rules file's text.
fn title(header: &Header) -> String {
    let inputs = match header.mode {
        TrainMode::Monolithic => String::new(),
        _ => format!(", level-1 inputs {}", header.inputs.name()),
    };
    format!(
        "rules of a {} controller: {} strengths, seed {}, {} training steps{inputs}",
        header.mode.name(),
        header.numeric,
        header.seed,
        header.steps,
    )
}

impl<S: Strength> Robot<S> for RobotHierarchy<S> {
    type Rules = HierarchyRules<S>;
    fn build(params: Params, seed: u64, inputs: Inputs) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed, inputs)
    }
    fn specificity(&self) -> [Option<f32>; NODES] {
        RobotHierarchy::rules(self).specificity().map(Some)
    }
    fn rules(&self) -> Self::Rules {
        RobotHierarchy::rules(self)
    }
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error> {
        RobotHierarchy::restore(self, rules)
    }
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules> {
        let rules = RobotHierarchy::rules(self);
        let view = |node: Node| View::Node(node, inputs);
        vec![
            SystemRules::new(Node::Chase.name(), view(Node::Chase), &rules.chase),
            SystemRules::new(Node::Escape.name(), view(Node::Escape), &rules.escape),
            SystemRules::new(Node::Avoid.name(), view(Node::Avoid), &rules.avoid),
            SystemRules::new(Node::Select.name(), view(Node::Select), &rules.select),
            SystemRules::new(Node::Final.name(), view(Node::Final), &rules.final_),
        ]
    }
}

impl<S: Strength> Robot<S> for RobotMonolithic<S> {
    type Rules = RuleBase<S, { lcs_nostd::robot::TOTAL_RULES }>;
    fn build(params: Params, seed: u64, _: Inputs) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed)
    }
    fn specificity(&self) -> [Option<f32>; NODES] {
        let mut out = [None; NODES];
        out[Node::Final as usize] = Some(RobotMonolithic::rules(self).mean_specificity());
        out
    }
    fn rules(&self) -> Self::Rules {
        RobotMonolithic::rules(self)
    }
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error> {
        RobotMonolithic::restore(self, rules)
    }
    fn systems(&self, _: Inputs) -> Vec<SystemRules> {
        let rules = RobotMonolithic::rules(self);
        vec![SystemRules::new("MONOLITHIC", View::Monolithic, &rules)]
    }
}

/// One frozen evaluation episode, as the picture shows it.
#[derive(Clone, Debug, Default)]
struct Episode {
    /// The robot's cell at the start and after every cycle.
    robot: Vec<(usize, usize)>,
    /// The object's cell at the start and after every cycle but the last.
    object: Vec<(usize, usize)>,
    /// Cycles whose move was correct.
    correct: usize,
    /// Whether the object got lost before the last cycle.
    lost: bool,
    /// How the last cycle ended the episode.
    ending: Option<Event>,
}

impl Episode {
    /// A new episode with the robot and the object at `start`.
    fn starting(start: ((usize, usize), (usize, usize))) -> Self {
        Episode {
            robot: vec![start.0],
            object: vec![start.1],
            ..Episode::default()
        }
    }

    /// Cycles run.
    fn steps(&self) -> usize {
        self.robot.len().saturating_sub(1)
    }

    /// How the episode ended and how many of its moves were correct.
    fn outcome(&self) -> String {
        let steps = self.steps();
        let ending = match (self.ending, self.lost) {
            (Some(Event::Caught), false) => format!("caught the object at step {steps}"),
            (Some(Event::Caught), true) => {
                format!("caught the object at step {steps}, after it was lost")
            }
            (Some(Event::Escaped), _) => {
                format!("object lost, robot reached the lair at step {steps}")
            }
            (_, true) => format!("object lost, lair not reached in {steps} steps"),
            (_, false) => format!("object neither caught nor lost in {steps} steps"),
        };
        let ratio = self.correct as f64 / steps.max(1) as f64;
        format!(
            "{ending}; {} of {steps} moves correct ({ratio:.4})",
            self.correct
        )
    }
}

/// Records a frozen evaluation episode for the picture.
fn picture<S: Strength, R: Robot<S>>(
    robot: &R,
    map: &Map,
    world: &WorldConfig,
    seed: u64,
) -> Result<WorldPicture, RobotError> {
    // The longest of the first episodes shows the most behaviour.
    const EPISODES: usize = 20;
    let mut frozen = robot.clone();
    let (mut best, mut current) = (Episode::default(), Episode::default());
    let mut episodes = 0;
    let at = |p: crate::env::woods::Position| (p.x, p.y);
    // Stops after its episodes; each lasts at most `episode_limit` cycles,
    // which WorldConfig bounds, so the paths are bounded too.
    evaluate_cycles(
        &mut frozen,
        map,
        world,
        seed,
        EPISODES as u64 * world.episode_limit as u64,
        |w, cycle| {
            let Some(cycle) = cycle else {
                current = Episode::starting((at(w.robot()), at(w.object())));
                return true;
            };
            current.robot.push(at(w.robot()));
            current.correct += cycle.judgement.whole as usize;
            if cycle.event == Event::Continue {
                current.object.push(at(w.object()));
                current.lost |= w.lost();
                return true;
            }
            // A new object has already appeared: the old one was last seen a cycle ago.
            current.ending = Some(cycle.event);
            episodes += 1;
            let next = Episode::starting((at(w.robot()), at(w.object())));
            let ended = std::mem::replace(&mut current, next);
            if ended.steps() > best.steps() {
                best = ended;
            }
            episodes < EPISODES
        },
    )?;
    Ok(WorldPicture {
        cells: map.cells(),
        outcome: best.outcome(),
        robot_path: best.robot,
        object_path: best.object,
        title: format!("longest of {EPISODES} frozen evaluation episodes"),
    })
}

fn run_training<S: Strength, T: Trainee<S>>(
    mut trainee: T,
    config: &TrainConfig,
    params: Params,
    observe: impl FnMut(&Observation),
) -> Result<TrainOutcome, RobotError>
where
    T::Frozen: Robot<S>,
{
    let phases = train(&mut trainee, config, observe)?;
    let stats = trainee.stats()?;
    let robot = trainee.frozen()?;
    // The last phase's evaluation is the trained controller's.
    let evaluation = phases
        .last()
        .map_or_else(Evaluation::default, |p| p.evaluation);
    let header = Header::new(
        S::NAME,
        config.mode,
        config.inputs,
        config.seed,
        config.steps,
        params,
    );
    Ok(TrainOutcome {
        phases,
        evaluation,
        rules: rules_file::encode(&header, &robot.rules()),
        rules_text: readable(&header, &robot),
        picture: picture(
            &robot,
            &config.map,
            &config.world,
            evaluation_seed(config.seed),
        )?,
        stats,
        specificity: robot.specificity(),
        params,
        window: config.window,
    })
}

/// Where a training run's controller lives.
#[derive(Clone, Debug)]
pub struct Target {
    /// The link to the device (`inproc` by default).
    pub link: LinkSpec,
    /// The firmware a `qemu` link boots, instead of the one `cargo xtask build-firmware` builds.
    pub firmware: Option<PathBuf>,
}

impl Default for Target {
    fn default() -> Self {
        Self {
            link: LinkSpec::InProcess,
            firmware: None,
        }
    }
}

/// Trains with strength type `numeric` on `target`. The hierarchy always
/// trains through the link, in process by default, so every run exercises
/// the byte interface a board uses; the monolithic baseline has no device
/// build and runs in process directly.
pub fn train_with(
    numeric: Numeric,
    config: &TrainConfig,
    params: Params,
    target: &Target,
    observe: impl FnMut(&Observation),
) -> Result<TrainOutcome, RobotError> {
    with_numeric!(numeric, S => match config.mode {
        TrainMode::Monolithic if target.link != LinkSpec::InProcess => {
            Err(RobotError::MonolithicLink(target.link.to_string()))
        }
        TrainMode::Monolithic => {
            let robot = RobotMonolithic::<S>::new(params, config.seed).map_err(TrainError::from)?;
            run_training(robot, config, params, observe)
        }
        _ => {
            let transport = connect::<S>(&target.link, target.firmware.as_deref())?;
            train_through::<S, _>(Link::new(transport), config, params, observe)
        }
    })
}

/// Trains the hierarchy, with strength type `S`, on the device behind
/// `link`, which the caller connected: [`train_with`] without a
/// [`Target`], for a transport of one's own (a
/// [`FaultInjector`](crate::link::fault::FaultInjector) around a device,
/// for instance). The monolithic baseline has no device build: refused.
pub fn train_through<S: Strength, T: Transport>(
    link: Link<T>,
    config: &TrainConfig,
    params: Params,
    observe: impl FnMut(&Observation),
) -> Result<TrainOutcome, RobotError> {
    if config.mode == TrainMode::Monolithic {
        return Err(RobotError::MonolithicLink("of a transport given".into()));
    }
    let remote = Remote::<S, _>::open(link, params, config.seed, config.inputs)?;
    run_training(remote, config, params, observe)
}

/// The files `train` writes into its output directory.
pub const TRAIN_FILES: [&str; 5] = [
    "curve.csv",
    "curve.svg",
    "rules.lcsr",
    "rules.txt",
    "path.svg",
];

/// Writes the curve (CSV and SVG), the rules (binary and text) and the
/// picture, [`TRAIN_FILES`], into `dir` (an [`crate::output::OutputSet`]'s
/// staging directory, swapped in whole once they are all written).
pub fn write_outputs(
    dir: &Path,
    mode: TrainMode,
    outcome: &TrainOutcome,
) -> Result<(), RobotError> {
    let mut csv = String::from("phase,step,cumulative_ratio,window_ratio\n");
    for phase in &outcome.phases {
        for p in &phase.curve {
            let _ = writeln!(
                csv,
                "{},{},{:.6},{:.6}",
                phase.name, p.step, p.cumulative, p.window
            );
        }
    }
    let files = TRAIN_FILES.map(|f| dir.join(f));
    write(&files[0], csv)?;
    let mut end_step = 0;
    let phases = outcome
        .phases
        .iter()
        .map(|p| {
            end_step += p.steps;
            PhaseCurve {
                name: p.name.clone(),
                points: p.curve.clone(),
                end_step,
                exploit_ratio: p.evaluation.moves.ratio(),
            }
        })
        .collect();
    let curve = LearningCurve {
        title: format!("{} training: correct-move ratio", mode.name()),
        phases,
        window: outcome.window,
        exploit_cycles: outcome.evaluation.steps(),
    };
    plot::learning_curve_svg(&files[1], &curve)?;
    write(&files[2], &outcome.rules)?;
    write(&files[3], &outcome.rules_text)?;
    plot::world_svg(&files[4], &outcome.picture)?;
    Ok(())
}

/// `0.1234`, or `-` for nothing counted.
fn ratio_cell(ratio: Option<f64>) -> String {
    ratio.map_or_else(|| "-".to_string(), |r| format!("{r:.4}"))
}

/// Each phase's cumulative and window ratios, `None` while no cycle has run
/// yet (a zero-step run): the ratios count the cycles since the start.
fn running_ratios(phases: &[PhaseReport]) -> Vec<(Option<f64>, Option<f64>)> {
    let mut cycles = 0;
    phases
        .iter()
        .map(|p| {
            cycles += p.steps;
            let ran = cycles > 0;
            (
                ran.then_some(p.cumulative_ratio),
                ran.then_some(p.window_ratio),
            )
        })
        .collect()
}

/// The world the frozen evaluations run in: `eval --rules` repeats it by default.
pub fn evaluation_world(config: &TrainConfig) -> String {
    format!(
        "{}, seed {}, {} frozen cycles",
        config.map_name,
        evaluation_seed(config.seed),
        config.eval_steps
    )
}

/// The lines above `train`'s table: what was run, on which map, in which worlds.
pub fn run_description(numeric: Numeric, config: &TrainConfig) -> String {
    let varies = &config.variation;
    let mut variation = Vec::new();
    if varies.relocate {
        variation.push("the goal and the lair move".to_string());
    }
    if varies.random_maps {
        variation.push("every other episode runs on a generated map".into());
    }
    if !varies.maps.is_empty() {
        variation.push(format!("{} more maps in turn", varies.maps.len()));
    }
    let variation = match variation.is_empty() {
        true => "it does not vary".to_string(),
        false => variation.join(", "),
    };
    format!(
        "train: {} mode, {} steps, {} strengths, seed {}, level-1 inputs {}\n\
         training world: {} ({}x{}); while a system learns, {variation}\n\
         evaluation world: {}\n",
        config.mode.name(),
        config.steps,
        numeric.name(),
        config.seed,
        config.inputs.name(),
        config.map_name,
        config.map.width(),
        config.map.height(),
        evaluation_world(config),
    )
}

/// What the columns of [`table`] count, one entry per column, wrapped to
/// a terminal's width.
pub fn legend(config: &TrainConfig) -> String {
    let entries = [
        ("steps", "cycles of the phase".to_string()),
        (
            "driver",
            format!(
                "who moved the robot in the training world: teacher (the trainer: the \
                 teacher's correct move, or a random one {:.0}% of the time) or \
                 controller (its own move)",
                f64::from(config.trainer_random) * 100.0
            ),
        ),
        (
            "cumulative",
            "correct moves of the controller's own output over every cycle since \
             training began: all phases so far, in the training world, judged even \
             while the trainer moved the robot; - before any cycle"
                .into(),
        ),
        (
            "window",
            format!("the same over the last {} cycles", config.window),
        ),
        (
            "exploit",
            format!(
                "the whole controller frozen after the phase, moving the robot itself in \
                 the evaluation world ({}): its correct-move ratio. In modular mode, \
                 after level 1 SELECT and FINAL are still untrained and choose the \
                 moves, so exploit can be low while the level-1 systems' own ratios are \
                 high. The evaluation row is the last phase's: the figure eval gives \
                 for out/rules.lcsr by default",
                evaluation_world(config)
            ),
        ),
        (
            "catches",
            "objects caught in the phase; losses: episodes in which the object \
             reached the lost radius"
                .into(),
        ),
        (
            "own ratio",
            "each system's own output against the teacher's answer for its behaviour, \
             over the phase's cycles (evaluation: the frozen cycles); - for a system \
             the controller lacks"
                .into(),
        ),
        (
            "specificity",
            "each system's mean share of condition positions that are not #".into(),
        ),
    ];
    const WIDTH: usize = 92;
    const INDENT: usize = 12;
    let mut out = String::new();
    for (name, text) in entries {
        let mut line = format!("{name:<INDENT$}");
        for word in text.split(' ') {
            if line.len() + word.len() >= WIDTH && line.len() > INDENT {
                let _ = writeln!(out, "{}", line.trim_end());
                line = " ".repeat(INDENT);
            }
            line.push_str(word);
            line.push(' ');
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
    out
}

/// The per-phase table, and each system's own ratio in every phase.
pub fn table(outcome: &TrainOutcome) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9} {:>8} {:>7}",
        "phase", "steps", "driver", "cumulative", "window", "exploit", "catches", "losses"
    );
    for (p, (cumulative, window)) in outcome.phases.iter().zip(running_ratios(&outcome.phases)) {
        let driver = match p.driver {
            Driver::Teacher => "teacher",
            Driver::Controller => "controller",
        };
        let _ = writeln!(
            out,
            "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9.4} {:>8} {:>7}",
            p.name,
            p.steps,
            driver,
            ratio_cell(cumulative),
            ratio_cell(window),
            p.exploit_ratio,
            p.catches,
            p.losses
        );
    }
    let e = &outcome.evaluation;
    let _ = writeln!(
        out,
        "{:<11} {:>8} {:>10} {:>11} {:>9} {:>9.4} {:>8} {:>7}",
        "evaluation",
        e.steps(),
        "controller",
        "-",
        "-",
        e.ratio(),
        e.catches,
        e.losses
    );
    let _ = write!(out, "\n{:<11}", "own ratio");
    for node in Node::ALL {
        let _ = write!(out, " {:>8}", node.name());
    }
    for p in &outcome.phases {
        let _ = write!(out, "\n{:<11}", p.name);
        for tally in &p.node_ratios.0 {
            let _ = write!(out, " {:>8}", ratio_cell(tally.ratio()));
        }
    }
    let _ = write!(out, "\n{:<11}", "evaluation");
    for tally in &e.nodes {
        let _ = write!(out, " {:>8}", ratio_cell(tally.ratio()));
    }
    let _ = write!(out, "\n{:<11}", "specificity");
    for s in &outcome.specificity {
        let _ = write!(out, " {:>8}", ratio_cell(s.map(f64::from)));
    }
    let arith = total_arith(&outcome.stats);
    let _ = writeln!(
        out,
        "\n\nstrength arithmetic: {} saturations, {} rounding losses (summed over the systems)",
        arith.saturations, arith.rounding_losses
    );
    out
}

/// The JSON summary of a training run: its effective settings (the
/// engine's parameters among them), the worlds, and what each phase
/// achieved; a ratio over nothing counted is `null`.
pub fn summary(
    mode: TrainMode,
    numeric: Numeric,
    config: &TrainConfig,
    outcome: &TrainOutcome,
) -> Value {
    let e = &outcome.evaluation;
    let ratios = running_ratios(&outcome.phases);
    let (cumulative, window) = ratios.last().copied().unwrap_or_default();
    let mut phases = json!(outcome.phases);
    for (phase, (cumulative, window)) in phases.as_array_mut().into_iter().flatten().zip(ratios) {
        phase["cumulative_ratio"] = json!(cumulative);
        phase["window_ratio"] = json!(window);
    }
    json!({
        "mode": mode.name(),
        "numeric": numeric.name(),
        "inputs": config.inputs.name(),
        "seed": config.seed,
        "steps": config.steps,
        "map": config.map_name,
        "world": config.world,
        "variation": {
            "relocate": config.variation.relocate,
            "random_maps": config.variation.random_maps,
            "more_maps": config.variation.maps.len(),
        },
        "evaluation_world": {
            "map": config.map_name,
            "seed": evaluation_seed(config.seed),
            "cycles": config.eval_steps,
        },
        "training": {
            "reward": config.reward,
            "penalty": config.penalty,
            "shaping": config.shaping,
            "trainer_random": config.trainer_random,
            "window": config.window,
        },
        "params": outcome.params,
        "exploit_correct_ratio": e.ratio(),
        "cumulative_correct_ratio": cumulative,
        "window_correct_ratio": window,
        "eval_steps": e.steps(),
        "catches": e.catches,
        "losses": e.losses,
        "node_exploit_ratios": PerNode(e.nodes),
        "specificity": PerNode(outcome.specificity),
        "saturations": total_arith(&outcome.stats).saturations,
        "rounding_losses": total_arith(&outcome.stats).rounding_losses,
        "phases": phases,
    })
}

/// A rules file, decoded into its controller.
pub(crate) fn load<S: Strength, R: Robot<S>>(
    header: &Header,
    body: &[u8],
) -> Result<R, RulesError> {
    let rules: R::Rules = rules_file::decode_body(header, body)?;
    let mut robot =
        R::build(header.params, header.seed, header.inputs).map_err(RulesError::Invalid)?;
    robot.restore(&rules).map_err(RulesError::Invalid)?;
    Ok(robot)
}

fn numeric_of(header: &Header) -> Result<Numeric, RulesError> {
    Numeric::named(&header.numeric)
        .ok_or_else(|| RulesError::Decode(format!("unknown numeric type {:?}", header.numeric)))
}

/// Makes a [`RulesError`] the [`RobotError`] that names the file at `path`.
fn in_file(path: &Path) -> impl Fn(RulesError) -> RobotError + '_ {
    move |source| RobotError::Rules {
        path: path.to_owned(),
        source,
    }
}

/// The header, body and strength type of the rules file `bytes`, read
/// from `path`.
fn decode_file<'a>(
    path: &Path,
    bytes: &'a [u8],
) -> Result<(Header, &'a [u8], Numeric), RobotError> {
    let (header, body) = rules_file::decode(bytes).map_err(in_file(path))?;
    let numeric = numeric_of(&header).map_err(in_file(path))?;
    Ok((header, body, numeric))
}

/// `count` generated maps ([`Map::random`]) drawn from `seed`, each
/// leaving room for an object under `world`.
pub fn generated_maps(count: u32, seed: u64, world: &WorldConfig) -> Result<Vec<Map>, RobotError> {
    let mut rng = lcs_nostd::Xoshiro128::from_u64(seed ^ 0x6E7E_4A7E_D000_0003);
    Ok((0..count)
        .map(|_| Map::random(&mut rng, world.emergency_radius))
        .collect())
}

/// Evaluates a saved rule base frozen on each of `maps`, in worlds seeded
/// `seed`, by default the one its training evaluated in; `progress` hears
/// of the cycles run, a few thousand at a time. Returns the header, the
/// seed and an evaluation per map.
pub fn eval_file(
    path: &Path,
    maps: &[Map],
    world: &WorldConfig,
    seed: Option<u64>,
    steps: u64,
    mut progress: impl FnMut(u64),
) -> Result<(Header, u64, Vec<Evaluation>), RobotError> {
    let bytes = read_at_most(path, rules_file::MAX_BYTES)?;
    let (header, body, numeric) = decode_file(path, &bytes)?;
    let seed = seed.unwrap_or_else(|| evaluation_seed(header.seed));
    fn each<S: Strength, C: Controller<S> + Clone>(
        robot: &C,
        maps: &[Map],
        world: &WorldConfig,
        seed: u64,
        steps: u64,
        progress: &mut dyn FnMut(u64),
    ) -> Result<Vec<Evaluation>, TrainError> {
        /// Cycles between two reports.
        const EVERY: u64 = 4096;
        maps.iter()
            .map(|map| {
                let mut cycles = 0;
                let evaluation =
                    evaluate(&mut robot.clone(), map, world, seed, steps, |_, cycle| {
                        if cycle.is_some() {
                            cycles += 1;
                            if cycles % EVERY == 0 {
                                progress(EVERY);
                            }
                        }
                    })?;
                progress(cycles % EVERY);
                Ok(evaluation)
            })
            .collect()
    }
    let evaluations = with_numeric!(numeric, S => match header.mode {
        TrainMode::Monolithic => {
            let robot = load::<S, RobotMonolithic<S>>(&header, body).map_err(in_file(path))?;
            each(&robot, maps, world, seed, steps, &mut progress)?
        }
        _ => {
            let robot = load::<S, RobotHierarchy<S>>(&header, body).map_err(in_file(path))?;
            each(&robot, maps, world, seed, steps, &mut progress)?
        }
    });
    Ok((header, seed, evaluations))
}

/// A saved rule base as text, as `train` writes it to `rules.txt`.
pub fn show_file(path: &Path) -> Result<String, RobotError> {
    let (header, systems) = systems_of_file(path)?;
    Ok(rules_text::text(&title(&header), &systems))
}

/// A saved rule base as one JSON object: the header's settings and, per
/// system, its distinct rules decoded ([`rules_text::json`]).
pub fn show_file_json(path: &Path) -> Result<Value, RobotError> {
    let (header, systems) = systems_of_file(path)?;
    Ok(json!({
        "mode": header.mode.name(),
        "numeric": header.numeric,
        "seed": header.seed,
        "steps": header.steps,
        "inputs": header.inputs.name(),
        "systems": rules_text::json(&systems),
    }))
}

/// The header and the systems' rules of the rules file at `path`.
fn systems_of_file(path: &Path) -> Result<(Header, Vec<SystemRules>), RobotError> {
    let bytes = read_at_most(path, rules_file::MAX_BYTES)?;
    let (header, body, numeric) = decode_file(path, &bytes)?;
    let systems = with_numeric!(numeric, S => match header.mode {
        TrainMode::Monolithic => load::<S, RobotMonolithic<S>>(&header, body)
            .map_err(in_file(path))?
            .systems(header.inputs),
        _ => load::<S, RobotHierarchy<S>>(&header, body)
            .map_err(in_file(path))?
            .systems(header.inputs),
    });
    Ok((header, systems))
}

/// Replays a saved rule base frozen for `steps` cycles on `map`, in the
/// world `eval` evaluates in (seeded `seed`, by default the one its
/// training evaluated in); `map_name` names the map on the page.
pub fn replay_file(
    path: &Path,
    map: &Map,
    map_name: &str,
    world: &WorldConfig,
    seed: Option<u64>,
    steps: u64,
) -> Result<Replay, RobotError> {
    let bytes = read_at_most(path, rules_file::MAX_BYTES)?;
    let (header, body, numeric) = decode_file(path, &bytes)?;
    let seed = seed.unwrap_or_else(|| evaluation_seed(header.seed));
    let about = replay::About {
        rules: path.display().to_string(),
        mode: header.mode.name().into(),
        numeric: header.numeric.clone(),
        map: map_name.into(),
        seed,
    };
    let replay = with_numeric!(numeric, S => match header.mode {
        TrainMode::Monolithic => {
            let mut robot = load::<S, RobotMonolithic<S>>(&header, body).map_err(in_file(path))?;
            replay::record(&mut robot, map, world, seed, steps, about)?
        }
        _ => {
            let mut robot = load::<S, RobotHierarchy<S>>(&header, body).map_err(in_file(path))?;
            replay::record(&mut robot, map, world, seed, steps, about)?
        }
    });
    Ok(replay)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_episode_tells_how_it_ended_and_how_many_moves_were_right() {
        let mut episode = Episode::starting(((0, 0), (5, 5)));
        episode.robot.extend([(1, 1), (2, 2), (3, 3), (4, 4)]);
        episode.correct = 3;
        let told = |ending, lost| {
            Episode {
                ending,
                lost,
                ..episode.clone()
            }
            .outcome()
        };
        assert_eq!(
            told(Some(Event::Caught), false),
            "caught the object at step 4; 3 of 4 moves correct (0.7500)"
        );
        assert!(told(Some(Event::Caught), true).contains("after it was lost"));
        assert!(told(Some(Event::Escaped), true)
            .starts_with("object lost, robot reached the lair at step 4"));
        assert!(told(Some(Event::Timeout), true)
            .starts_with("object lost, lair not reached in 4 steps"));
        assert!(told(Some(Event::Timeout), false)
            .starts_with("object neither caught nor lost in 4 steps"));
        // No cycle at all: no division by zero.
        assert!(Episode::default()
            .outcome()
            .ends_with("0 of 0 moves correct (0.0000)"));
    }
}
