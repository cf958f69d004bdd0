//! The robot's subcommands: train, eval, ping, show, replay.

use super::args::{
    check_map_count, check_params, listed, rewards_of, EvalArgs, PingArgs, ReplayArgs, ShowArgs,
    TrainArgs,
};
use super::error::CliError;
use super::progress::{seconds, Work};
use super::terminal::{report, warn};

use host_sim::link::remote::connect;
use host_sim::link::Link;
use host_sim::numeric::Numeric;
use host_sim::output::{write_error, OutputFile, OutputSet, STDOUT};
use host_sim::report::replay;
use host_sim::session::{self};
use host_sim::with_numeric;
use lcs_nostd::protocol::{DeviceInfo, Request, Response};
use serde_json::json;
use std::io::Write as _;
use std::path::Path;

use std::time::{Duration, Instant};

/// A trace from this many bytes on is announced before the run: at the
/// largest `--steps` a trace takes 8.6 GB.
const LARGE_TRACE_BYTES: u64 = 1_000_000_000;

/// `host-sim train`: trains the robot and writes its outputs.
pub(super) fn train(args: TrainArgs) -> Result<(), CliError> {
    let TrainArgs {
        seed,
        numeric,
        out,
        json,
        trace,
        force,
        long,
        checkpoints,
        target,
        training,
    } = args;
    let (config, params) = training.config(seed)?;
    check_params(&params, &rewards_of(&config), &[numeric])?;
    let target = target.target();
    session::check_target(&config, &target)?;
    let steps = config.steps;
    let work = Work {
        what: "train",
        units: steps,
        unit: "cycles",
        seconds_each: seconds::cycle_on(&target.link, seconds::TRAIN_CYCLE),
    };
    work.check(long)?;
    let (files, earlier) = (
        session::train_files(config.mode, config.reward_at, checkpoints),
        session::all_checkpoint_files(),
    );
    let files: Vec<&str> = files.iter().map(String::as_str).collect();
    let earlier: Vec<&str> = earlier.iter().map(String::as_str).collect();
    // An earlier run's checkpoints go with its set, kept by this run or not.
    let set = OutputSet::claim(&out, &files, force)?.replacing(&earlier);
    if let Some(path) = trace.as_ref().filter(|p| set.holds(p)) {
        return Err(CliError::TraceIsOutput(path.clone()));
    }
    let mode = (config.mode, config.reward_at);
    let lists = session::trace_lists(&config);
    // With the trace on stdout, stdout is the trace alone: the report goes to stderr.
    let on_stderr = trace.as_deref() == Some(Path::new(STDOUT));
    let mut trace_file = match &trace {
        Some(path) => {
            let bytes = session::trace_bytes(steps, lists);
            if bytes >= LARGE_TRACE_BYTES {
                eprintln!(
                    "host-sim: warning: --trace {}: the trace will take up to {:.1} GB ({} bytes a row x {steps} steps)",
                    path.display(),
                    bytes as f64 / 1e9,
                    bytes / steps,
                );
            }
            let mut file = OutputFile::create(path, force)?;
            writeln!(file, "{}", session::trace_header()).map_err(write_error(path))?;
            Some(file)
        }
        None => None,
    };
    let mut trace_failed = None;
    if !json {
        report(
            on_stderr,
            format_args!("{}", session::run_description(numeric, &config)),
        );
    }
    let bar = work.progress(json);
    let started = Instant::now();
    let every = config.curve_every;
    let outcome = session::train_with(numeric, &config, params, &target, |seen| {
        if seen.step.is_multiple_of(every) {
            bar.set_position(seen.step);
            bar.set_message(format!("correct-move ratio {:.4}", seen.cumulative));
        }
        if let Some(file) = &mut trace_file {
            if let Err(e) = writeln!(file, "{}", session::trace_row(seen, lists)) {
                trace_failed.get_or_insert(e);
            }
        }
    })?;
    bar.finish();
    // A failed trace is told after the outputs are written: it does not
    // discard the training.
    let trace_result = match trace.as_ref().zip(trace_file) {
        Some((path, file)) => match trace_failed.map_or_else(|| file.finish(), Err) {
            Ok(warning) => {
                warning.iter().for_each(warn);
                Ok(())
            }
            Err(source) => Err(CliError::Trace {
                path: path.clone(),
                source,
            }),
        },
        None => Ok(()),
    };
    session::write_outputs(set.staging(), mode, &outcome, checkpoints)?;
    let committed = set.commit()?;
    committed.warnings.iter().for_each(warn);
    let elapsed = started.elapsed().as_secs_f64();
    let mut summary = session::summary(config.mode, numeric, &config, &outcome);
    summary["seconds"] = json!(elapsed);
    if json {
        report(on_stderr, format_args!("{summary}\n"));
    } else {
        report(
            on_stderr,
            format_args!(
                "\n{}\n{}\nwrote {}\nelapsed {elapsed:.1} s\n",
                session::table(&outcome),
                session::legend(&config),
                listed(&committed.files)
            ),
        );
    }
    trace_result
}

/// `host-sim eval`: runs a rules file frozen.
pub(super) fn eval(args: EvalArgs) -> Result<(), CliError> {
    let EvalArgs {
        rules,
        wiring,
        steps,
        seed,
        generated,
        maps: map_files,
        long,
        json,
        world,
    } = args;
    check_map_count(&map_files)?;
    let (maps, map_name, world) =
        session::eval_worlds(&world.source(), &map_files, generated, seed)?;
    let work = Work {
        what: "eval",
        units: maps.len() as u64 * steps,
        unit: "cycles",
        seconds_each: seconds::EVAL_CYCLE,
    };
    work.check(long)?;
    let progress = work.progress(json);
    let (header, seed, evals, baselines) = session::eval_file(
        &rules,
        wiring.map(Into::into),
        &maps,
        &world,
        seed,
        steps,
        |cycles| progress.inc(cycles),
    )?;
    progress.finish();
    let rules_name = rules.display().to_string();
    let report = session::EvalSummary {
        rules: &rules_name,
        header: &header,
        seed,
        evaluations: &evals,
        baselines: &baselines,
        map_name: &map_name,
        map_files: &map_files,
        generated: generated.is_some(),
    };
    if json {
        outln!("{}", report.json());
    } else {
        out!("{}", report.text());
    }
    Ok(())
}

/// `host-sim ping`: the handshake and round trips with a device.
pub(super) fn ping(args: PingArgs) -> Result<(), CliError> {
    let PingArgs { target, numeric } = args;
    let (info, times) = round_trips(&target.target(), numeric)?;
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    // The device's own words: escaped, as they come from the wire.
    outln!(
        "device: protocol {}, numeric {}, capacities {:?}, XCS nodes {} of {} slots, build \"{}\"",
        info.version,
        super::terminal::escaped(&info.numeric),
        info.capacities.values(),
        info.xcs_nodes,
        info.xcs_slots,
        super::terminal::escaped(&info.build),
    );
    outln!(
        "first answer {:.3} ms; round trip {:.3} ms (median of {}, max {:.3} ms)",
        ms(times.first),
        ms(times.round_trips[PING_ROUND_TRIPS / 2]),
        PING_ROUND_TRIPS,
        ms(times.round_trips[PING_ROUND_TRIPS - 1]),
    );
    outln!(
        "saves of its rules that failed since boot: {}",
        times.failed_saves
    );
    Ok(())
}

/// `host-sim show`: prints a rules file.
pub(super) fn show(args: ShowArgs) -> Result<(), CliError> {
    let ShowArgs { rules, json } = args;
    if json {
        outln!("{}", session::show_file_json(&rules)?);
    } else {
        out!("{}", session::show_file(&rules)?);
    }
    Ok(())
}

/// `host-sim replay`: writes a page that animates a rules file's evaluation.
pub(super) fn replay(args: ReplayArgs) -> Result<(), CliError> {
    let ReplayArgs {
        rules,
        wiring,
        out,
        steps,
        seed,
        force,
        world,
    } = args;
    if out.is_dir() {
        return Err(CliError::Flag(format!(
            "--out {}: a directory; name the page's file, such as {}",
            out.display(),
            out.join("replay.html").display()
        )));
    }
    let mut page_file = OutputFile::create(&out, force)?;
    let source = world.source();
    let map_name = source.map_name();
    let (map, world) = source.load()?;
    let replay = session::replay_file(
        &rules,
        wiring.map(Into::into),
        &map,
        &map_name,
        &world,
        seed,
        steps,
    )?;
    let page = replay::html::page(&replay).map_err(session::RobotError::from)?;
    page_file
        .write_all(page.as_bytes())
        .map_err(write_error(&out))?;
    page_file
        .finish()
        .map_err(write_error(&out))?
        .iter()
        .for_each(warn);
    report(
        out == Path::new(STDOUT),
        format_args!(
            "wrote {} ({} frames, {} of them correct moves; {} KB)\n",
            out.display(),
            replay.frames.len(),
            replay.correct,
            page.len().div_ceil(1024)
        ),
    );
    Ok(())
}

/// How long a device took to answer.
pub(super) struct PingTimes {
    /// The handshake, the first request after opening the link.
    pub first: Duration,
    /// Later round trips, sorted.
    pub round_trips: Vec<Duration>,
    /// Saves of its rules that failed since the device booted, as its
    /// last `Stats` reported them.
    pub failed_saves: u32,
}

/// Round trips `ping` times after the handshake.
pub(super) const PING_ROUND_TRIPS: usize = 10;

/// The handshake with `target`'s device, then [`PING_ROUND_TRIPS`] cheap
/// requests: the first answer can wait on the link itself (QEMU's
/// pseudo-terminal notices a new reader only once a second), so it is
/// reported apart from the round trip.
fn round_trips(
    target: &session::Target,
    numeric: Numeric,
) -> Result<(DeviceInfo, PingTimes), CliError> {
    let transport =
        with_numeric!(numeric, S => connect::<S>(&target.link, target.firmware.as_deref(), false))?;
    let mut link = Link::new(transport);
    let started = Instant::now();
    let info = link.hello()?;
    let first = started.elapsed();
    let mut round_trips = Vec::with_capacity(PING_ROUND_TRIPS);
    let mut failed_saves = 0;
    for _ in 0..PING_ROUND_TRIPS {
        let started = Instant::now();
        if let Response::Stats {
            failed_saves: n, ..
        } = link.request(Request::Stats)?
        {
            failed_saves = n;
        }
        round_trips.push(started.elapsed());
    }
    round_trips.sort();
    let times = PingTimes {
        first,
        round_trips,
        failed_saves,
    };
    Ok((info, times))
}
