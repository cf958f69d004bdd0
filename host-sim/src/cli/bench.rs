//! The benchmark subcommands: the multiplexer and the woods.

use super::args::{check_params, in_range, listed, Common, MazeArgs, MuxArgs};
use super::{progress_bar, warn, CliError};

use host_sim::env::mux::Multiplexer;
use host_sim::env::mux::MuxTask;
use host_sim::env::woods::WoodsTask;
use host_sim::env::woods::{Maze, WOODS1};
use host_sim::output::{write_error, OutputSet};
use host_sim::report::plot::{band_curves_svg, BandPanel, BandPoint, BandSeries, PanelKind};
use host_sim::train::curve::Better;
use host_sim::train::trials::{run, Outcome, RunConfig, TrialPoint};
use host_sim::{with_capacity, with_numeric};
use lcs_nostd::Params;
use serde_json::json;
use std::path::Path;

use std::time::Instant;

/// The widest multiplexer that takes the smaller defaults.
pub(super) const SMALL_MUX_BITS: u8 = 6;
/// `mux`'s trials: up to [`SMALL_MUX_BITS`] bits, and wider.
pub(super) const MUX_TRIALS: [u32; 2] = [50_000, 200_000];
/// `mux`'s classifiers: up to [`SMALL_MUX_BITS`] bits, and wider.
pub(super) const MUX_POPULATION: [usize; 2] = [400, 800];
/// `mux`'s reward for a right answer.
pub(super) const MUX_REWARD: f32 = 100.0;
/// `maze`'s trials.
pub(super) const MAZE_TRIALS: u32 = 10_000;
/// `maze`'s classifiers.
pub(super) const MAZE_POPULATION: usize = 400;
/// `maze`'s reward for food.
pub(super) const MAZE_REWARD: f32 = 1000.0;

/// `host-sim mux`: the multiplexer benchmark.
pub(super) fn mux(args: MuxArgs) -> Result<(), CliError> {
    let MuxArgs { bits, common } = args;
    let mux = Multiplexer::new(bits)?;
    let defaults = host_sim::train::trials::mux_params();
    let small = usize::from(bits > SMALL_MUX_BITS);
    let (config, set) = config(&common, defaults, MUX_TRIALS[small], MUX_REWARD)?;
    let population = common.population.unwrap_or(MUX_POPULATION[small]);
    let bar = progress_bar(config.trials, common.json);
    let started = Instant::now();
    let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
        run::<S, N>(&mut MuxTask::new(mux), &config, &[0.95, 0.98], Better::Higher, |t| if t % 1000 == 0 { bar.set_position(t as u64) })
    ))??;
    bar.finish_and_clear();
    let summary = json!({
        "task": "mux", "bits": bits, "seed": common.seed,
        "numeric": common.numeric.name(), "population": population,
        "trials": config.trials, "exploit_accuracy": outcome.value,
        "trials_to_95": outcome.reached[0], "trials_to_98": outcome.reached[1],
        "seconds": started.elapsed().as_secs_f64(),
    });
    let plot = CurvePlot {
        title: format!("{bits}-multiplexer: exploit accuracy"),
        y_desc: "exploit accuracy, moving window",
        ratio: &|accuracy| accuracy,
    };
    finish(&common, set, "exploit_accuracy", &plot, &outcome, summary)
}

/// `host-sim maze`: the woods benchmark.
pub(super) fn maze(args: MazeArgs) -> Result<(), CliError> {
    let MazeArgs {
        map,
        rocks,
        foods,
        common,
    } = args;
    let (text, map_name) = match &map {
        None => (WOODS1.to_string(), "built-in woods1".to_string()),
        Some(path) => (
            std::fs::read_to_string(path).map_err(|source| CliError::Read {
                path: path.clone(),
                source,
            })?,
            path.display().to_string(),
        ),
    };
    let maze = Maze::parse(&text, &rocks, &foods).map_err(|source| CliError::Map {
        path: map.clone().unwrap_or_else(|| map_name.clone().into()),
        source,
    })?;
    let (config, set) = config(
        &common,
        host_sim::train::trials::maze_params(),
        MAZE_TRIALS,
        MAZE_REWARD,
    )?;
    let population = common.population.unwrap_or(MAZE_POPULATION);
    let bar = progress_bar(config.trials, common.json);
    let started = Instant::now();
    let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
        run::<S, N>(&mut WoodsTask::new(&maze), &config, &[], Better::Lower, |t| if t % 100 == 0 { bar.set_position(t as u64) })
    ))??;
    bar.finish_and_clear();
    let summary = json!({
        "task": "maze", "map": map_name, "seed": common.seed,
        "numeric": common.numeric.name(), "population": population,
        "trials": config.trials, "steps_to_food": outcome.value,
        "optimal_steps": maze.optimal_steps(),
        "seconds": started.elapsed().as_secs_f64(),
    });
    // The plot's axis holds a ratio: the optimum over the steps taken, 1 at best.
    let optimal = maze.optimal_steps();
    let plot = CurvePlot {
        title: format!("{map_name}: optimal steps over steps to food"),
        y_desc: "optimal / steps to food, moving window",
        ratio: &|steps| if steps > 0.0 { optimal / steps } else { 0.0 },
    };
    finish(&common, set, "steps_to_food", &plot, &outcome, summary)
}

/// The files `mux` and `maze` write into `--out`.
const CURVE_FILES: [&str; 2] = ["curve.csv", "curve.svg"];

/// How a benchmark's curve is drawn: a ratio in 0..1 on the y axis.
pub(super) struct CurvePlot<'a> {
    title: String,
    y_desc: &'a str,
    ratio: &'a dyn Fn(f64) -> f64,
}

/// Writes `curve` into `dir` (an [`OutputSet`]'s staging directory) as
/// `curve.csv` (`trial,{column}`) and `curve.svg`.
fn write_curve(
    dir: &Path,
    column: &str,
    plot: &CurvePlot,
    curve: &[TrialPoint],
) -> Result<(), CliError> {
    let [csv, svg] = CURVE_FILES.map(|name| dir.join(name));
    let mut text = format!("trial,{column}\n");
    for point in curve {
        text.push_str(&format!("{},{:.6}\n", point.trial, point.value));
    }
    host_sim::output::write_atomic(&csv, text.as_bytes()).map_err(write_error(&csv))?;
    let points = curve
        .iter()
        .map(|p| {
            let y = (plot.ratio)(p.value);
            BandPoint {
                step: p.trial.into(),
                mean: y,
                low: y,
                high: y,
            }
        })
        .collect();
    let panel = BandPanel {
        y_desc: plot.y_desc.into(),
        kind: PanelKind::Ratio,
        steps: None,
        series: vec![BandSeries {
            name: plot.y_desc.into(),
            colour: 0,
            points,
        }],
    };
    band_curves_svg(&svg, &plot.title, &[panel], &[])?;
    Ok(())
}

/// The run's configuration, and `--out` claimed for its curve.
pub(super) fn config(
    common: &Common,
    defaults: Params,
    trials: u32,
    reward: f32,
) -> Result<(RunConfig, Option<OutputSet>), CliError> {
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
    let set = match &common.out {
        Some(dir) => Some(OutputSet::claim(dir, &CURVE_FILES, common.force)?),
        None => None,
    };
    Ok((config, set))
}

pub(super) fn finish(
    common: &Common,
    set: Option<OutputSet>,
    column: &str,
    plot: &CurvePlot,
    outcome: &Outcome,
    mut summary: serde_json::Value,
) -> Result<(), CliError> {
    let files = match set {
        Some(set) => {
            write_curve(set.staging(), column, plot, &outcome.curve)?;
            let committed = set.commit()?;
            committed.warnings.iter().for_each(warn);
            committed.files
        }
        None => Vec::new(),
    };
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
        if !files.is_empty() {
            outln!("wrote {}", listed(&files));
        }
    }
    Ok(())
}
