//! The fixed-vs-float comparison subcommand.

use super::args::{check_params, listed, rewards_of, CompareArgs};
use super::error::CliError;
use super::progress::{seconds, Work};
use super::terminal::warn;

use host_sim::compare::{self, Comparison};
use host_sim::output::OutputSet;
use serde_json::json;

use std::time::Instant;

/// `host-sim compare`: fixed point against floating point.
pub(super) fn compare(args: CompareArgs) -> Result<(), CliError> {
    let CompareArgs {
        seeds,
        numerics,
        jobs,
        target_cost,
        out,
        json,
        force,
        long,
        target,
        mut training,
    } = args;
    // The comparison of strengths is the classifier systems': every node
    // on one unless XCS is asked for (refused below).
    if training.xcs_nodes.is_empty() {
        training
            .learner
            .get_or_insert(super::args::LearnerArg::Strength);
    }
    let (config, params) = training.config(1)?;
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
    let rewards = rewards_of(&comparison.config);
    check_params(&comparison.params, &rewards, &numerics)?;
    let runs = comparison.runs();
    // Runs in parallel share the wall-clock time.
    let parallel = comparison.jobs().clamp(1, runs.max(1) as usize) as f64;
    let seconds_each =
        seconds::cycle_on(&comparison.target.link, seconds::COMPARE_CYCLE) / parallel;
    let work = Work {
        what: "compare",
        units: runs * steps,
        unit: "cycles",
        seconds_each,
    };
    work.check(long)?;
    let set = OutputSet::claim(&out, &compare::COMPARE_FILES, force)?;
    let costs = if target_cost {
        Some(compare::measure_target_cost(&comparison.numerics)?)
    } else {
        None
    };
    let bar = work.progress(json);
    bar.set_message(format!("{runs} runs"));
    let started = Instant::now();
    let mut report = comparison.run(&|steps| bar.inc(steps))?;
    bar.finish();
    if let Some(costs) = &costs {
        report.set_target_cost(costs);
    }
    let command = std::iter::once("host-sim".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    report.write(set.staging(), &command)?;
    let committed = set.commit()?;
    committed.warnings.iter().for_each(warn);
    let files = committed.files;
    if json {
        let mut summary = report.json();
        summary["seconds"] = json!(started.elapsed().as_secs_f64());
        summary["files"] = json!(files);
        outln!("{summary}");
    } else {
        out!("{}", report.compact_table());
        out!("{}", report.compact_task_table());
        out!("\n{}\n", report.compact_legend());
        outln!(
            "{} runs in {:.1} s; wrote {}",
            comparison.runs(),
            started.elapsed().as_secs_f64(),
            listed(&files)
        );
        if let Some(report_md) = files.first() {
            outln!(
                "the full table (every column) and what each column means: {}",
                report_md.display()
            );
        }
    }
    Ok(())
}
