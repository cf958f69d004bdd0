//! The robot's sessions: training on a target (in process or over a link),
//! evaluating, showing and replaying a rules file, and the files and tables
//! a training leaves; what `host-sim train`, `eval`, `show` and `replay` run.
//!
//! One file a concern: this one runs the sessions (the public API, all
//! re-exported here); [`RobotError`] in `error.rs`; [`TrainOutcome`] in
//! `outcome.rs`; what `eval` reports, [`EvalSummary`], in
//! `eval_summary.rs`; [`TrainOptions`], a run's settings by name, in
//! `options.rs`; the `Robot` trait and its impls in `robot.rs`; the files
//! read and written in `files.rs`; the text and JSON printed in `text.rs`;
//! the picture's episode in `picture.rs`. The arrows go one way: this file
//! imports from the others, and none imports from it.

mod error;
mod eval_summary;
mod files;
mod options;
mod outcome;
mod picture;
mod robot;
mod text;

pub use self::error::RobotError;
pub use self::eval_summary::EvalSummary;
pub use self::files::{
    all_checkpoint_files, checkpoint_files, load_map, train_files, write_outputs, RulesFile,
    WorldSource, TRAIN_FILES,
};
pub use self::options::{TrainOptions, Vary, XcsPHash};
pub use self::outcome::TrainOutcome;
pub(crate) use self::robot::{load, load_wired};
pub use self::text::{
    add_task_keys, evaluation_world, legend, legend_of, run_description, summary, table,
    task_table, trace_bytes, trace_header, trace_lists, trace_row, TraceLists, BITS,
};

use self::files::{decode_file, in_file, read_at_most};
use self::picture::picture;
use self::robot::Robot;
use self::robot::XcsPopulation;
use self::text::{readable, title, xcs_json, xcs_setting_json, xcs_text};

use crate::env::world::{Map, WorldConfig};
use crate::link::remote::{connect, Remote};
use crate::link::{Link, LinkSpec, Transport};
use crate::numeric::Numeric;
use crate::output::JSON_SCHEMA;
use crate::report::replay::{self, Replay};
use crate::report::rules_file::{self, Header};
use crate::report::rules_text::{self, SystemRules};
use crate::train::baseline::Baselines;
use crate::train::robot::{
    evaluate, evaluation_seed, train_phases, Evaluation, Observation, RobotHierarchy,
    RobotMonolithic, RobotXcsHierarchy, Speed, TrainConfig, TrainError, TrainMode, Trainee,
};
use crate::with_numeric;
use lcs_nostd::robot::{Controller, NodeMap, Percept, Plan, Trace, Wiring};
use lcs_nostd::{Params, Stats, Strength};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Runs `$body` with `$R` the controller type a rules file of `$header`
/// holds, of strength type `$S`: the monolithic baseline, the hierarchy,
/// or the hierarchy with XCS nodes.
macro_rules! with_robot {
    ($header:expr, $S:ty, $R:ident => $body:expr) => {
        if $header.mode == TrainMode::Monolithic {
            type $R = RobotMonolithic<$S>;
            $body
        } else if $header.xcs.nodes.is_empty() {
            type $R = RobotHierarchy<$S>;
            $body
        } else {
            type $R = RobotXcsHierarchy<$S>;
            $body
        }
    };
}

/// The rules file's header of a run of `config`.
fn header_of<S: Strength>(config: &TrainConfig, params: Params) -> Header {
    Header::new(
        S::NAME,
        config.mode,
        config.inputs,
        config.seed,
        config.steps,
        params,
    )
    .with_xcs(config.xcs)
}

/// A controller in this process (the monolithic baseline, a hierarchy
/// with XCS nodes) whose frozen copies are rebuilt from its rules, as
/// `eval` loads its rules file: the training's figures are then `eval`'s,
/// random draws of a frozen cycle included (a clone would keep the trained
/// random streams). A device's frozen copies are made so too ([`Remote`]).
struct Reloaded<R> {
    robot: R,
    header: Header,
}

impl<S: Strength, R: Robot<S>> Trainee<S> for Reloaded<R> {
    type Frozen = R;
    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError> {
        Ok(Controller::decide(&mut self.robot, percept, plan)?)
    }
    fn settle(&mut self, rewards: &NodeMap<S>) -> Result<(), TrainError> {
        Controller::settle(&mut self.robot, rewards);
        Ok(())
    }
    fn end_episode(&mut self) -> Result<(), TrainError> {
        Controller::end_episode(&mut self.robot);
        Ok(())
    }
    fn frozen(&mut self) -> Result<R, TrainError> {
        let wiring = self.robot.wiring().unwrap_or_default();
        let mut copy = R::build(&self.header, wiring)?;
        copy.restore(&self.robot.rules())?;
        Ok(copy)
    }
    fn stats(&mut self) -> Result<NodeMap<Stats>, TrainError> {
        Ok(Controller::stats(&self.robot))
    }
}

/// Refuses a run of `config` on `target` that only this process can run
/// (the monolithic baseline), before anything is written.
pub fn check_target(config: &TrainConfig, target: &Target) -> Result<(), RobotError> {
    if target.link != LinkSpec::InProcess && config.mode == TrainMode::Monolithic {
        return Err(RobotError::MonolithicLink(target.link.to_string()));
    }
    Ok(())
}

fn run_training<S: Strength, T: Trainee<S>>(
    mut trainee: T,
    config: &TrainConfig,
    params: Params,
    mut observe: impl FnMut(&Observation),
) -> Result<TrainOutcome, RobotError>
where
    T::Frozen: Robot<S>,
{
    let mut speed = Speed::new(config.window);
    let mut checkpoints = Vec::new();
    let mut steps = 0;
    let phases = train_phases(
        &mut trainee,
        config,
        |seen| {
            speed.observe(seen);
            observe(seen);
        },
        |phase, frozen| {
            // A checkpoint's header counts the cycles trained so far.
            steps += phase.steps;
            let header = Header {
                steps,
                ..header_of::<S>(config, params)
            };
            checkpoints.push(rules_file::encode(&header, &frozen.rules()));
            Ok(())
        },
    )?;
    let stats = trainee.stats()?;
    let robot = trainee.frozen()?;
    // The last phase's evaluation is the trained controller's.
    let evaluation = phases
        .last()
        .map_or_else(Evaluation::default, |p| p.evaluation);
    let seed = evaluation_seed(config.seed);
    let baselines = Baselines::measure(&config.map, &config.world, seed, config.eval_steps)
        .map_err(TrainError::from)?;
    let header = header_of::<S>(config, params);
    Ok(TrainOutcome {
        phases,
        evaluation,
        baselines,
        rules: rules_file::encode(&header, &robot.rules()),
        rules_text: readable(&header, &robot),
        picture: picture(&robot, &config.map, &config.world, seed)?,
        stats,
        specificity: robot.specificity(),
        params,
        window: config.window,
        speed,
        checkpoints,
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
    check_target(config, target)?;
    with_numeric!(numeric, S => match config.mode {
        TrainMode::Monolithic => {
            let robot = RobotMonolithic::<S>::new(params, config.seed).map_err(TrainError::from)?;
            let header = header_of::<S>(config, params);
            run_training(Reloaded { robot, header }, config, params, observe)
        }
        _ => {
            let xcs = !config.xcs.nodes.is_empty();
            let transport = connect::<S>(&target.link, target.firmware.as_deref(), xcs)?;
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
    let layout = (config.inputs, config.wiring, config.xcs_setup());
    if config.xcs.nodes.is_empty() {
        let remote = Remote::<S, _>::open_with(link, params, config.seed, layout)?;
        run_training(remote, config, params, observe)
    } else {
        let remote =
            Remote::<S, _, RobotXcsHierarchy<S>>::open_with(link, params, config.seed, layout)?;
        run_training(remote, config, params, observe)
    }
}

/// `count` generated maps ([`Map::random`]) drawn from `seed`, each
/// leaving room for an object under `world`.
pub fn generated_maps(count: u32, seed: u64, world: &WorldConfig) -> Result<Vec<Map>, RobotError> {
    let mut rng = lcs_nostd::Xoshiro128::from_u64(seed ^ 0x6E7E_4A7E_D000_0003);
    Ok((0..count)
        .map(|_| Map::random(&mut rng, world.emergency_radius))
        .collect())
}

/// The worlds `eval` runs a rules file in: `source`'s map, or each of
/// `map_files`, or `generated` maps drawn from `seed` (1 by default); with
/// their name in reports and `source`'s world parameters.
pub fn eval_worlds(
    source: &WorldSource,
    map_files: &[PathBuf],
    generated: Option<u32>,
    seed: Option<u64>,
) -> Result<(Vec<Map>, String, WorldConfig), RobotError> {
    let (map, world) = source.load()?;
    let (maps, name) = match generated {
        None if !map_files.is_empty() => (
            map_files
                .iter()
                .map(|path| load_map(path))
                .collect::<Result<Vec<_>, _>>()?,
            format!("{} maps", map_files.len()),
        ),
        None => (vec![map], source.map_name()),
        Some(count) => (
            generated_maps(count, seed.unwrap_or(1), &world)?,
            format!("{count} generated maps"),
        ),
    };
    Ok((maps, name, world))
}

/// Evaluates a saved rule base frozen on each of `maps`, in worlds seeded
/// `seed`, by default the one its training evaluated in; `progress` hears
/// of the cycles run, a few thousand at a time. With `wiring`, a file
/// trained with another wiring is refused. Returns the header, the seed, an
/// evaluation per map, and the baseline policies' figures in the same
/// worlds, all maps together.
pub fn eval_file(
    path: &Path,
    wiring: Option<Wiring>,
    maps: &[Map],
    world: &WorldConfig,
    seed: Option<u64>,
    steps: u64,
    progress: impl FnMut(u64),
) -> Result<(Header, u64, Vec<Evaluation>, Baselines), RobotError> {
    let rules = RulesFile::read(path)?;
    eval_rules(&rules, wiring, maps, world, seed, steps, progress)
}

/// [`eval_file`] of rules already read (or held in memory).
pub fn eval_rules(
    rules: &RulesFile,
    wiring: Option<Wiring>,
    maps: &[Map],
    world: &WorldConfig,
    seed: Option<u64>,
    steps: u64,
    mut progress: impl FnMut(u64),
) -> Result<(Header, u64, Vec<Evaluation>, Baselines), RobotError> {
    let path = rules.path.as_path();
    let (header, body, numeric) = decode_file(path, &rules.bytes)?;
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
    let evaluations = with_numeric!(numeric, S => with_robot!(header, S, R => {
        let robot = load_wired::<S, R>(&header, body, wiring).map_err(in_file(path))?;
        each(&robot, maps, world, seed, steps, &mut progress)?
    }));
    let mut baselines = Baselines::default();
    for map in maps {
        let on_map = Baselines::measure(map, world, seed, steps).map_err(TrainError::from)?;
        baselines = baselines.merged(&on_map);
    }
    Ok((header, seed, evaluations, baselines))
}

/// Loads the rules file `bytes` as `eval` does (any controller, any
/// strength type) and runs it frozen for `cycles` cycles on percepts drawn
/// from `seed`: what the fuzz target `rules_file` feeds arbitrary bytes.
///
/// # Errors
///
/// What `eval` refuses of the file; a cycle's refusal.
pub fn run_frozen(bytes: &[u8], cycles: u32, seed: u64) -> Result<(), RobotError> {
    fn run<S: Strength, R: Robot<S>>(
        robot: &mut R,
        cycles: u32,
        seed: u64,
    ) -> Result<(), RobotError> {
        let mut rng = lcs_nostd::Xoshiro128::from_u64(seed);
        for _ in 0..cycles {
            let percept = Percept {
                object: lcs_nostd::robot::Direction::wrapping(rng.below(8) as u8),
                lair: lcs_nostd::robot::Direction::wrapping(rng.below(8) as u8),
                obstacles: rng.below(256) as u8,
                emergency: rng.below(2) == 0,
                lost: rng.below(2) == 0,
            };
            robot
                .decide(&percept, &Plan::FROZEN)
                .map_err(TrainError::from)?;
        }
        Ok(())
    }
    let path = Path::new("the rules file");
    let (header, body, numeric) = decode_file(path, bytes)?;
    with_numeric!(numeric, S => with_robot!(header, S, R => {
        let mut robot = load::<S, R>(&header, body).map_err(in_file(path))?;
        run::<S, R>(&mut robot, cycles, seed)
    }))
}

/// A saved rule base as text, as `train` writes it to `rules.txt`.
pub fn show_file(path: &Path) -> Result<String, RobotError> {
    show_text(&RulesFile::read(path)?)
}

/// [`show_file`] of rules already read (or held in memory).
pub fn show_text(rules: &RulesFile) -> Result<String, RobotError> {
    let (header, systems, wiring, xcs) = systems_of(rules)?;
    let mut text = rules_text::text(&title(&header, wiring), wiring, &systems);
    text.push_str(&xcs_text(&xcs));
    Ok(text)
}

/// A saved rule base as one JSON object: the header's settings and, per
/// system, its distinct rules decoded ([`rules_text::json`]).
pub fn show_file_json(path: &Path) -> Result<Value, RobotError> {
    show_json(&RulesFile::read(path)?)
}

/// [`show_file_json`] of rules already read (or held in memory).
pub fn show_json(rules: &RulesFile) -> Result<Value, RobotError> {
    let (header, systems, wiring, xcs) = systems_of(rules)?;
    Ok(json!({
        "schema": JSON_SCHEMA,
        "mode": header.mode.name(),
        "numeric": header.numeric,
        "seed": header.seed,
        "steps": header.steps,
        "inputs": header.inputs.name(),
        "wiring": wiring.map(Wiring::name),
        "systems": rules_text::json(&systems),
        "xcs": xcs_setting_json(&header.xcs),
        "xcs_nodes": xcs_json(&xcs),
    }))
}

/// What a rules file holds for [`show_file`]: the header, the
/// classifier systems' rules, the hierarchy's wiring (`None` for the
/// monolithic baseline) and the XCS nodes' populations.
type FileRules = (Header, Vec<SystemRules>, Option<Wiring>, Vec<XcsPopulation>);

/// What `rules` hold ([`FileRules`]).
fn systems_of(rules: &RulesFile) -> Result<FileRules, RobotError> {
    type Rules = (Vec<SystemRules>, Option<Wiring>, Vec<XcsPopulation>);
    fn of<S: Strength, R: Robot<S>>(
        header: &Header,
        body: &[u8],
        path: &Path,
    ) -> Result<Rules, RobotError> {
        let robot = load::<S, R>(header, body).map_err(in_file(path))?;
        Ok((
            robot.systems(header.inputs),
            robot.wiring(),
            robot.xcs_populations(),
        ))
    }
    let path = rules.path.as_path();
    let (header, body, numeric) = decode_file(path, &rules.bytes)?;
    let (systems, wiring, xcs) = with_numeric!(numeric, S => with_robot!(header, S, R => {
        of::<S, R>(&header, body, path)?
    }));
    Ok((header, systems, wiring, xcs))
}

/// Replays a saved rule base frozen for `steps` cycles on `map`, in the
/// world `eval` evaluates in (seeded `seed`, by default the one its
/// training evaluated in); `map_name` names the map on the page. With
/// `wiring`, a file trained with another wiring is refused.
pub fn replay_file(
    path: &Path,
    wiring: Option<Wiring>,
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
    let replay = with_numeric!(numeric, S => with_robot!(header, S, R => {
        let mut robot = load_wired::<S, R>(&header, body, wiring).map_err(in_file(path))?;
        let rules = robot.systems(header.inputs);
        replay::record(&mut robot, map, world, (seed, steps), about, &rules)?
    }));
    Ok(replay)
}
