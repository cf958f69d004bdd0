//! The benchmark subcommands: the multiplexer and the woods.

use super::args::{check_params, in_range, listed, Common, LearnerArg, MazeArgs, MuxArgs, XcsArgs};
use super::error::CliError;
use super::progress::{seconds, Work};
use super::terminal::warn;

use host_sim::env::mux::Multiplexer;
use host_sim::env::mux::MuxTask;
use host_sim::env::woods::WoodsTask;
use host_sim::env::woods::{Maze, WOODS1};
use host_sim::output::{write_error, OutputSet, JSON_SCHEMA};
use host_sim::report::plot::{
    band_curves_svg, BandPanel, BandPoint, BandSeries, PanelKind, Reference,
};
use host_sim::train::curve::Better;
use host_sim::train::trials::defaults::{
    MAZE_POPULATION, MAZE_REWARD, MAZE_TRIALS, MUX_POPULATION, MUX_REWARD, MUX_TRIALS,
    SMALL_MUX_BITS, XCS_MUX_REWARD,
};
use host_sim::train::trials::{
    run, run_xcs, xcs_maze_params, xcs_mux_params, Outcome, RunConfig, XcsOutcome,
};
use host_sim::{with_capacity, with_numeric};
use lcs_nostd::xcs::XcsParams;
use lcs_nostd::Params;
use serde_json::json;
use std::path::Path;

use std::time::Instant;

/// `host-sim mux`: the multiplexer benchmark.
pub(super) fn mux(args: MuxArgs) -> Result<(), CliError> {
    let MuxArgs {
        bits,
        learner,
        xcs: xcs_args,
        common,
    } = args;
    let mux = Multiplexer::new(bits)?;
    let defaults = host_sim::train::trials::mux_params();
    let small = usize::from(bits > SMALL_MUX_BITS);
    let xcs = learner == LearnerArg::Xcs;
    refuse_strength_flags(xcs, &common, defaults)?;
    refuse_xcs_flags(xcs, &xcs_args)?;
    let reward = if xcs { XCS_MUX_REWARD } else { MUX_REWARD };
    let config = config(&common, defaults, MUX_TRIALS[small], reward)?;
    let population = common.population.unwrap_or(MUX_POPULATION[small]);
    let work = trials_work("mux", &config, population as f64);
    work.check(common.long)?;
    let set = claim_out(&common)?;
    let bar = work.progress(common.json);
    let started = Instant::now();
    // Trials 0.95, 0.98 and 0.99 of the window were first met at.
    let thresholds = [0.95, 0.98, 0.99];
    let mut task = MuxTask::new(mux);
    let show = |t: u32| {
        if t.is_multiple_of(1000) {
            bar.set_position(t as u64)
        }
    };
    let (outcome, extra) = if xcs {
        let defaults = xcs_mux_params(config.reward, population);
        let params = xcs_args.apply(defaults);
        let run = with_numeric!(common.numeric, S => with_capacity!(population, N =>
            run_xcs::<S, N>(&mut task, &config, params, &thresholds, Better::Higher, show)
        ))?
        .map_err(|e| CliError::Flag(format!("--learner xcs: {e}")))?;
        // How much of the population is Kovacs's optimal [O], as XCS
        // papers report it.
        let optimal = run
            .rules
            .iter()
            .filter(|(c, _, _)| mux.is_optimal(c.care, c.value));
        let optimal_rules = optimal.clone().count();
        let optimal_numerosity: u32 = optimal.map(|&(_, _, n)| u32::from(n)).sum();
        let (outcome, mut extra) = xcs_extra(params, run);
        extra["optimal_rules"] = json!(optimal_rules);
        extra["optimal_numerosity"] = json!(optimal_numerosity);
        (outcome, extra)
    } else {
        let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
            run::<S, N>(&mut task, &config, &thresholds, Better::Higher, show)
        ))??;
        (outcome, json!({}))
    };
    bar.finish();
    let mut summary = json!({
        "schema": JSON_SCHEMA, "task": "mux", "bits": bits, "seed": common.seed,
        "learner": learner_name(xcs),
        "numeric": common.numeric.name(), "population": population,
        "trials": config.trials, "exploit_accuracy": outcome.value,
        "trials_to_95": outcome.reached[0], "trials_to_98": outcome.reached[1],
        // XCSF's count: the first explore/exploit pair at which the last
        // `window` exploit answers held 99% right (trial 2k ends pair k).
        "pairs_to_99": outcome.reached[2].map(|trial| trial / 2),
        "seconds": started.elapsed().as_secs_f64(),
    });
    for (key, value) in extra.as_object().into_iter().flatten() {
        summary[key] = value.clone();
    }
    let plot = CurvePlot {
        title: format!("{bits}-multiplexer: exploit accuracy"),
        y_desc: format!("right answers, last {} exploit trials", config.window),
        series: "exploit accuracy",
        kind: PanelKind::Ratio,
        reference: None,
    };
    finish(
        &common,
        set,
        ("exploit_accuracy", "right"),
        &plot,
        &outcome,
        summary,
    )
}

/// Refuses the strength learner's parameter flags under `--learner xcs`.
fn refuse_strength_flags(xcs: bool, common: &Common, defaults: Params) -> Result<(), CliError> {
    if xcs && common.params.apply(defaults) != defaults {
        return Err(CliError::Flag(
            "--learner xcs: the strength learner's parameter flags do not apply to XCS, \
             which runs its own (--xcs-mutation, --error-first, --exploit-updates; \
             --json lists them)"
                .into(),
        ));
    }
    Ok(())
}

/// Refuses XCS's flags under the strength learner.
fn refuse_xcs_flags(xcs: bool, flags: &XcsArgs) -> Result<(), CliError> {
    match flags.given() {
        Some(flag) if !xcs => Err(CliError::Flag(format!(
            "{flag} applies to --learner xcs; the strength learner's exploit trials never \
             learn and its parameters are the engine flags"
        ))),
        _ => Ok(()),
    }
}

/// An XCS run's figures and the keys only XCS reports.
fn xcs_extra(params: XcsParams, run: XcsOutcome) -> (Outcome, serde_json::Value) {
    let extra = json!({
        "xcs_params": params,
        "macro_classifiers": run.macro_classifiers,
        "micro_classifiers": run.micro_classifiers,
        "subsumptions": run.stats.subsumptions,
        "deletions": run.stats.deletions,
    });
    (run.outcome, extra)
}

/// The JSON value of `--learner`.
fn learner_name(xcs: bool) -> &'static str {
    if xcs {
        "xcs"
    } else {
        "strength"
    }
}

/// `host-sim maze`: the woods benchmark.
pub(super) fn maze(args: MazeArgs) -> Result<(), CliError> {
    let MazeArgs {
        map,
        rocks,
        foods,
        step_limit,
        learner,
        xcs: xcs_args,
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
    maze.check_step_limit(step_limit)
        .map_err(|source| CliError::StepLimit {
            map: map_name.clone(),
            source,
        })?;
    let defaults = host_sim::train::trials::maze_params();
    let xcs = learner == LearnerArg::Xcs;
    refuse_strength_flags(xcs, &common, defaults)?;
    refuse_xcs_flags(xcs, &xcs_args)?;
    let config = config(&common, defaults, MAZE_TRIALS, MAZE_REWARD)?;
    let population = common.population.unwrap_or(MAZE_POPULATION);
    let optimal = maze.optimal_steps();
    // Trials of a learner take a few times the optimum, the first up to the limit.
    let steps_each = (2.0 * optimal + 1.0).min(f64::from(step_limit));
    let work = trials_work("maze", &config, population as f64 * steps_each);
    work.check(common.long)?;
    let set = claim_out(&common)?;
    let bar = work.progress(common.json);
    let started = Instant::now();
    let mut task = WoodsTask::with_step_limit(&maze, step_limit);
    let show = |t: u32| {
        if t.is_multiple_of(100) {
            bar.set_position(t as u64)
        }
    };
    let (outcome, extra) = if xcs {
        let defaults = xcs_maze_params(config.reward, population);
        let params = xcs_args.apply(defaults);
        let run = with_numeric!(common.numeric, S => with_capacity!(population, N =>
            run_xcs::<S, N>(&mut task, &config, params, &[], Better::Lower, show)
        ))?
        .map_err(|e| CliError::Flag(format!("--learner xcs: {e}")))?;
        xcs_extra(params, run)
    } else {
        let outcome = with_numeric!(common.numeric, S => with_capacity!(population, N =>
            run::<S, N>(&mut task, &config, &[], Better::Lower, show)
        ))??;
        (outcome, json!({}))
    };
    bar.finish();
    let mut summary = json!({
        "schema": JSON_SCHEMA, "task": "maze", "map": map_name, "seed": common.seed,
        "learner": learner_name(xcs),
        "numeric": common.numeric.name(), "population": population,
        "trials": config.trials, "step_limit": step_limit,
        "steps_to_food": outcome.value, "optimal_steps": optimal,
        "timed_out_share": outcome.timeout_share,
        "exploit_timeouts": outcome.exploit_timeouts,
        // The mean over the last `window` exploit trials (all, if fewer).
        "exploit_window": config.window,
        "seconds": started.elapsed().as_secs_f64(),
    });
    for (key, value) in extra.as_object().into_iter().flatten() {
        summary[key] = value.clone();
    }
    let plot = CurvePlot {
        title: format!("{map_name}: steps to food"),
        y_desc: format!("mean steps, last {} exploit trials", config.window),
        series: "steps to food",
        kind: PanelKind::Count,
        reference: Some(Reference {
            value: optimal,
            name: format!("optimum {optimal:.2} steps"),
        }),
    };
    finish(
        &common,
        set,
        ("steps_to_food", "steps"),
        &plot,
        &outcome,
        summary,
    )
}

/// A benchmark run's work: its trials, each about `rule_steps` steps of
/// one classifier (a step times the population).
fn trials_work(what: &'static str, config: &RunConfig, rule_steps: f64) -> Work {
    Work {
        what,
        units: config.trials.into(),
        unit: "trials",
        seconds_each: seconds::STEP_PER_RULE * rule_steps,
    }
}

/// Claims `--out` for the curve, if one is asked for.
fn claim_out(common: &Common) -> Result<Option<OutputSet>, CliError> {
    match &common.out {
        Some(dir) => Ok(Some(OutputSet::claim(dir, &CURVE_FILES, common.force)?)),
        None => Ok(None),
    }
}

/// The files `mux` and `maze` write into `--out`: the moving-window curve,
/// its picture, and every exploit trial's figure (so that anyone can
/// recompute `pairs_to_99` or `steps_to_food`).
const CURVE_FILES: [&str; 3] = ["curve.csv", "curve.svg", "exploits.csv"];

/// How a benchmark's curve is drawn: a ratio in 0..1 on the y axis.
pub(super) struct CurvePlot {
    title: String,
    y_desc: String,
    series: &'static str,
    kind: PanelKind,
    reference: Option<Reference>,
}

/// Writes `outcome`'s curve into `dir` (an [`OutputSet`]'s staging
/// directory) as `curve.csv` (`trial,{column}`) and `curve.svg`, and its
/// exploit trials as `exploits.csv` (`trial,{each}`).
fn write_curve(
    dir: &Path,
    (column, each): (&str, &str),
    plot: &CurvePlot,
    outcome: &Outcome,
) -> Result<(), CliError> {
    let [csv, svg, exploits] = CURVE_FILES.map(|name| dir.join(name));
    let curve = &outcome.curve;
    let mut text = format!("trial,{column}\n");
    for point in curve {
        text.push_str(&format!("{},{:.6}\n", point.trial, point.value));
    }
    host_sim::output::write_atomic(&csv, text.as_bytes()).map_err(write_error(&csv))?;
    let mut text = format!("trial,{each}\n");
    for (trial, value) in &outcome.exploits {
        text.push_str(&format!("{trial},{value}\n"));
    }
    host_sim::output::write_atomic(&exploits, text.as_bytes()).map_err(write_error(&exploits))?;
    let points = curve
        .iter()
        .map(|p| BandPoint {
            step: p.trial.into(),
            mean: p.value,
            low: p.value,
            high: p.value,
        })
        .collect();
    let panel = BandPanel {
        x_desc: "trial".into(),
        y_desc: plot.y_desc.clone(),
        kind: plot.kind,
        steps: None,
        series: vec![BandSeries {
            name: plot.series.into(),
            colour: 0,
            points,
        }],
        reference: plot.reference.clone(),
    };
    band_curves_svg(&svg, &plot.title, &[panel], &[])?;
    Ok(())
}

/// The run's configuration, its flags checked.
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
        keep_exploits: common.out.is_some(),
    };
    in_range("--reward", config.reward, "in (0, 10000]", |r| {
        r > 0.0 && r <= 10_000.0
    })?;
    check_params(
        &config.params,
        &[("--reward", config.reward)],
        &[common.numeric],
    )?;
    Ok(config)
}

pub(super) fn finish(
    common: &Common,
    set: Option<OutputSet>,
    column: (&str, &str),
    plot: &CurvePlot,
    outcome: &Outcome,
    mut summary: serde_json::Value,
) -> Result<(), CliError> {
    let files = match set {
        Some(set) => {
            write_curve(set.staging(), column, plot, outcome)?;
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
        out!("{}", text(&summary));
        if !files.is_empty() {
            outln!("wrote {}", listed(&files));
        }
    }
    Ok(())
}

/// A column of `mux`'s or `maze`'s table: its heading, the summary key it
/// shows (a value or `[value, in brackets]`), and its legend entry.
struct Column {
    heading: &'static str,
    keys: &'static [&'static str],
    legend: &'static str,
}

const fn column(
    heading: &'static str,
    keys: &'static [&'static str],
    legend: &'static str,
) -> Column {
    Column {
        heading,
        keys,
        legend,
    }
}

/// `mux`'s figures, then XCS's, then the counts of both learners.
const MUX: &[Column] = &[
    column("accuracy", &["exploit_accuracy"], "the share of right answers over the last --window exploit trials"),
    column("trials to 95%", &["trials_to_95"], "the first trial (explore and exploit counted) at which the window's accuracy reached 95%; never: not reached"),
    column("trials to 98%", &["trials_to_98"], "the same for 98%"),
    column("pairs to 99%", &["pairs_to_99"], "XCSF's count: the first explore/exploit pair from which the last 1000 exploit answers were 99% right"),
];
const MAZE: &[Column] = &[
    column("steps to food", &["steps_to_food"], "the mean steps of the last --window exploit trials (all of them if fewer); a trial cut off at the step limit counts its limit"),
    column("optimum", &["optimal_steps"], "the map's mean shortest path to food over its empty cells: no learner does better"),
    column("timed out", &["timed_out_share"], "the share of exploit trials cut off at --step-limit"),
];
const XCS_ONLY: &[Column] = &[
    column("optimal [O]", &["optimal_rules", "optimal_numerosity"], "mux: how many rules of Kovacs's optimal set [O] the population holds [their micro-classifiers]"),
    column("macro", &["macro_classifiers"], "XCS's macro-classifiers at the end"),
    column("micro", &["micro_classifiers"], "their numerosity, at most --population"),
];
const COUNTS: &[Column] = &[
    column("covers", &["covers"], "rules made by covering"),
    column("GA runs", &["ga_runs"], "genetic algorithm invocations"),
    column("seconds", &["seconds"], "the run's wall time"),
];

/// `mux`'s or `maze`'s report as text (its `--json` object made a table):
/// what ran, one row of figures, and a legend entry for every column.
fn text(summary: &serde_json::Value) -> String {
    let get = |key: &str| summary.get(key).filter(|v| !v.is_null());
    let cell = |key: &str| match get(key) {
        None => "never".to_string(),
        Some(serde_json::Value::Number(n)) if n.is_f64() => {
            format!("{:.4}", n.as_f64().unwrap_or_default())
        }
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
    };
    let maze = summary["task"] == "maze";
    let xcs = summary["learner"] == "xcs";
    let groups: [&[Column]; 3] = [
        if maze { MAZE } else { MUX },
        if xcs { XCS_ONLY } else { &[] },
        COUNTS,
    ];
    let columns: Vec<&Column> = groups
        .into_iter()
        .flatten()
        .filter(|c| c.keys.iter().all(|k| summary.get(*k).is_some()))
        .collect();
    let cells: Vec<String> = columns
        .iter()
        .map(|c| match c.keys {
            [one] => cell(one),
            [value, bracketed, ..] => format!("{} [{}]", cell(value), cell(bracketed)),
            [] => String::new(),
        })
        .collect();
    let widths: Vec<usize> = columns
        .iter()
        .zip(&cells)
        .map(|(c, v)| c.heading.len().max(v.len()))
        .collect();
    let line = |texts: Vec<&str>| {
        let padded: Vec<String> = texts
            .iter()
            .zip(&widths)
            .map(|(t, w)| format!("{t:>w$}"))
            .collect();
        padded.join("  ")
    };
    let what = match maze {
        true => format!("maze: {}, step limit {}", cell("map"), cell("step_limit")),
        false => format!("mux: the {}-multiplexer", cell("bits")),
    };
    let learner = match xcs {
        true => "Wilson's XCS",
        false => "the strength-based classifier system",
    };
    let mut out = format!(
        "{what}; {learner}, {} rules, {} strengths, seed {}, {} trials (explore and exploit alternate)\n\n",
        cell("population"),
        cell("numeric"),
        cell("seed"),
        cell("trials"),
    );
    out += &line(columns.iter().map(|c| c.heading).collect());
    out += "\n";
    out += &line(cells.iter().map(String::as_str).collect());
    out += &format!(
        "\n\nstrength arithmetic: {} saturations, {} rounding losses\n\n",
        cell("saturations"),
        cell("rounding_losses")
    );
    let entries: Vec<(&str, &str)> = columns.iter().map(|c| (c.heading, c.legend)).collect();
    out + &host_sim::session::legend_of(&entries)
}
