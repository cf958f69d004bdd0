//! The benchmark subcommands: the multiplexer and the woods.

use super::args::{check_params, in_range, Common, MazeArgs, MuxArgs};
use super::{progress_bar, CliError};

use host_sim::env::mux::Multiplexer;
use host_sim::env::mux::MuxTask;
use host_sim::env::woods::Maze;
use host_sim::env::woods::WoodsTask;
use host_sim::train::curve::Better;
use host_sim::train::trials::{run, Outcome, RunConfig, TrialPoint};
use host_sim::{with_capacity, with_numeric};
use lcs_nostd::Params;
use serde_json::json;
use std::path::Path;

use std::time::Instant;

/// `host-sim mux`: the multiplexer benchmark.
pub(super) fn mux(args: MuxArgs) -> Result<(), CliError> {
    let MuxArgs { bits, common } = args;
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
    finish(&common, "exploit_accuracy", &outcome, summary)
}

/// `host-sim maze`: the woods benchmark.
pub(super) fn maze(args: MazeArgs) -> Result<(), CliError> {
    let MazeArgs {
        map,
        rocks,
        foods,
        common,
    } = args;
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
        run::<S, N>(&mut WoodsTask::new(&maze), &config, &[], Better::Lower, |t| if t % 100 == 0 { bar.set_position(t as u64) })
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

pub(super) fn write_curve(path: &Path, column: &str, curve: &[TrialPoint]) -> Result<(), CliError> {
    let mut text = format!("trial,{column}\n");
    for point in curve {
        text.push_str(&format!("{},{:.6}\n", point.trial, point.value));
    }
    host_sim::output::write_atomic(path, text.as_bytes()).map_err(|source| CliError::Write {
        path: path.to_owned(),
        source,
    })
}

pub(super) fn config(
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

pub(super) fn finish(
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
