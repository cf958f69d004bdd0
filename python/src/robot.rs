//! The robot through `host_sim::session`, as `host-sim train`, `eval` and
//! `show` run it: the same options, the same training and evaluation, the
//! same JSON (built by the same functions), the same files.

use crate::errors::{output_error, robot_error, value_error};
use crate::settings::{check_params, numeric, overlaid};
use host_sim::output::{write_error, OutputFile, OutputSet};
use host_sim::session::{self, EvalSummary, RulesFile, Target, TrainOptions, WorldSource};
use host_sim::train::robot::{defaults, TrainMode, MAX_EVAL_STEPS};
use lcs_nostd::robot::Wiring;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use serde_json::json;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// A curve point: the phase, the step, the cumulative and window ratios.
type CurvePoint = (String, u64, f64, f64);

/// What a training returns to Python: `train --json`'s object (as JSON),
/// the rules file's bytes, the curve, the trace rows (with `trace`), and
/// the warnings of a written `out` directory.
type Trained = (
    String,
    Py<PyBytes>,
    Vec<CurvePoint>,
    Option<Vec<String>>,
    Vec<String>,
);

/// Trains the robot as `host-sim train` does with the same settings:
/// `options` (a JSON object of [`TrainOptions`] fields, each a flag's
/// name), `seed` and strength type `numeric`, in this process. With
/// `trace`, every cycle's `train --trace` row; with `out`, the files
/// `train` writes, swapped into that directory whole.
#[pyfunction]
#[pyo3(signature = (options, seed, numeric_name, trace, out, force))]
pub(crate) fn train(
    py: Python<'_>,
    options: &str,
    seed: u64,
    numeric_name: &str,
    trace: bool,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Trained> {
    let numeric = numeric(numeric_name)?;
    let options: TrainOptions = overlaid(&defaults_for(options)?, options, "train")?;
    let (config, params) = options.config(seed).map_err(robot_error)?;
    let rewards = [("reward", config.reward), ("penalty", config.penalty)];
    check_params(&params, &rewards, numeric)?;
    let set = out
        .map(|dir| OutputSet::claim(&dir, &session::TRAIN_FILES, force))
        .transpose()
        .map_err(output_error)?;
    let lists = session::trace_lists(&config);
    let started = Instant::now();
    let (outcome, rows) = py
        .detach(|| {
            let mut rows = trace.then(Vec::new);
            let target = Target::default();
            session::train_with(numeric, &config, params, &target, |seen| {
                if let Some(rows) = &mut rows {
                    rows.push(session::trace_row(seen, lists));
                }
            })
            .map(|outcome| (outcome, rows))
        })
        .map_err(robot_error)?;
    let mut warnings = Vec::new();
    if let Some(set) = set {
        session::write_outputs(
            set.staging(),
            (config.mode, config.reward_at),
            &outcome,
            false,
        )
        .map_err(robot_error)?;
        let committed = set.commit().map_err(output_error)?;
        warnings.extend(committed.warnings.iter().map(ToString::to_string));
    }
    let mut summary = session::summary(config.mode, numeric, &config, &outcome);
    summary["seconds"] = json!(started.elapsed().as_secs_f64());
    let curve = outcome
        .phases
        .iter()
        .flat_map(|phase| {
            let name = &phase.name;
            let points = phase.curve.iter();
            points.map(|p| (name.clone(), p.step, p.cumulative, p.window))
        })
        .collect();
    let rules = PyBytes::new(py, &outcome.rules).unbind();
    Ok((summary.to_string(), rules, curve, rows, warnings))
}

/// `train --trace`'s header line: the trace rows' column names.
#[pyfunction]
pub(crate) fn trace_header() -> String {
    session::trace_header()
}

/// `host-sim train`'s options and their defaults for a run of `mode`
/// (each mode has its own penalty and engine parameters), as JSON.
#[pyfunction]
#[pyo3(signature = (mode = "modular"))]
pub(crate) fn train_defaults(mode: &str) -> PyResult<String> {
    let mode = mode_named(&json!(mode))?;
    serde_json::to_string(&TrainOptions::for_mode(mode)).map_err(value_error)
}

/// The defaults a run of the mode `options` names (modular shaping when it
/// names none) starts from, as `train`'s flags do.
fn defaults_for(options: &str) -> PyResult<TrainOptions> {
    let named: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(options).map_err(value_error)?;
    let mode = match named.get("mode") {
        Some(mode) => mode_named(mode)?,
        None => TrainMode::Modular,
    };
    Ok(TrainOptions::for_mode(mode))
}

/// The training mode `value` names (`"modular"`, `"holistic"`, `"monolithic"`).
fn mode_named(value: &serde_json::Value) -> PyResult<TrainMode> {
    serde_json::from_value(value.clone())
        .map_err(|error| value_error(format!("train: mode {value}: {error}")))
}

/// The wiring named `name`, any case.
fn wiring(name: &str) -> PyResult<Wiring> {
    Wiring::ALL
        .into_iter()
        .find(|w| w.name().eq_ignore_ascii_case(name))
        .ok_or_else(|| value_error(format!("wiring {name:?}: expected raw or engineered")))
}

/// Evaluates rules (`rules`, named `name` in reports and errors) frozen as
/// `host-sim eval` does, and returns `eval --json`'s object as JSON.
/// `world` is a JSON object of [`WorldSource`] fields; `maps` map files
/// or `generated` generated maps instead of its map; `seed`, `steps` and
/// `wiring` as `eval`'s flags (`None`: their defaults).
#[pyfunction]
#[pyo3(signature = (rules, name, world, maps, generated, seed, steps, wiring_name))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate(
    py: Python<'_>,
    rules: &[u8],
    name: PathBuf,
    world: &str,
    maps: Vec<PathBuf>,
    generated: Option<u32>,
    seed: Option<u64>,
    steps: Option<u64>,
    wiring_name: Option<&str>,
) -> PyResult<String> {
    let steps = steps.unwrap_or(defaults::EVAL_STEPS);
    if !(1..=MAX_EVAL_STEPS).contains(&steps) {
        return Err(value_error(format!(
            "steps {steps}: must be 1 to {MAX_EVAL_STEPS}"
        )));
    }
    if generated.is_some() && !maps.is_empty() {
        return Err(value_error("give maps or generated, not both"));
    }
    if generated == Some(0) {
        return Err(value_error("generated 0: at least one map"));
    }
    let wiring = wiring_name.map(wiring).transpose()?;
    let source: WorldSource = overlaid(&WorldSource::default(), world, "evaluate")?;
    let (worlds, map_name, world) =
        session::eval_worlds(&source, &maps, generated, seed).map_err(robot_error)?;
    let file = in_memory(rules, name);
    let (header, seed, evaluations, baselines) = py
        .detach(|| session::eval_rules(&file, wiring, &worlds, &world, seed, steps, |_| {}))
        .map_err(robot_error)?;
    let rules_name = file.path.display().to_string();
    let summary = EvalSummary {
        rules: &rules_name,
        header: &header,
        seed,
        evaluations: &evaluations,
        baselines: &baselines,
        map_name: &map_name,
        map_files: &maps,
        generated: generated.is_some(),
    };
    Ok(summary.json().to_string())
}

/// The rules file at `path`, its size checked, as bytes.
#[pyfunction]
pub(crate) fn read_rules(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyBytes>> {
    let file = RulesFile::read(&path).map_err(robot_error)?;
    Ok(PyBytes::new(py, &file.bytes).unbind())
}

/// Writes `rules` to `path` as `train` writes its files: into a temporary
/// beside it, then renamed over it; an existing file only with `force`.
/// Returns a warning when the file is in place but its rename may not be
/// durable.
#[pyfunction]
pub(crate) fn write_rules(path: PathBuf, rules: &[u8], force: bool) -> PyResult<Option<String>> {
    let mut file = OutputFile::create(&path, force).map_err(output_error)?;
    file.write_all(rules)
        .map_err(write_error(&path))
        .map_err(output_error)?;
    let warning = file
        .finish()
        .map_err(write_error(&path))
        .map_err(output_error)?;
    Ok(warning.map(|w| w.to_string()))
}

/// Rules held in memory, named `name` in errors.
fn in_memory(rules: &[u8], name: PathBuf) -> RulesFile {
    RulesFile {
        path: name,
        bytes: rules.to_vec(),
    }
}

/// `host-sim show --json`'s object for `rules` (named `name` in errors).
#[pyfunction]
pub(crate) fn show_json(rules: &[u8], name: PathBuf) -> PyResult<String> {
    let file = in_memory(rules, name);
    Ok(session::show_json(&file).map_err(robot_error)?.to_string())
}

/// `host-sim show`'s text for `rules` (named `name` in errors).
#[pyfunction]
pub(crate) fn show_text(rules: &[u8], name: PathBuf) -> PyResult<String> {
    let file = in_memory(rules, name);
    session::show_text(&file).map_err(robot_error)
}
