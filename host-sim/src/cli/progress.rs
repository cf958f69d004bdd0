//! Work that says how long it takes: an estimate before it starts, a
//! refusal above [`LONG`] unless `--long` asks for it,, and progress while
//! it runs: a bar on a terminal, a line every [`LINE_PERIOD`] off one
//! (a log, a pipe, CI), so a run of hours is never silent.
//!
//! The estimate is the work's units (cycles, trials) times what one took
//! on the 2-core machine the project is measured on, in release builds
//! ([`seconds`]; `docs/engine.md`, "How long a run takes"): a guide to the order of
//! magnitude, not a promise. The lines tell the time left from the run's
//! own pace.

use super::error::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Estimates above this are refused without `--long`.
pub(crate) const LONG: Duration = Duration::from_secs(3600);
/// Estimates above this are printed before the work starts.
const WORTH_SAYING: Duration = Duration::from_secs(30);
/// Off a terminal, a progress line at most this often (the environment
/// variable `HOST_SIM_PROGRESS_SECONDS` sets another period).
pub(crate) const LINE_PERIOD: Duration = Duration::from_secs(30);

/// Seconds a unit of work takes in a release build on the project's 2-core
/// machine, as measured (with other work running; `docs/engine.md`).
pub(crate) mod seconds {
    /// A training cycle in process (`train --steps 1000000`: 5.6 s).
    pub(crate) const TRAIN_CYCLE: f64 = 5.6e-6;
    /// A training cycle over a device link (the firmware under QEMU:
    /// about 400 cycles a second).
    pub(crate) const DEVICE_CYCLE: f64 = 2.5e-3;
    /// A frozen evaluation cycle (`eval --steps 1000000`: 0.63 s).
    pub(crate) const EVAL_CYCLE: f64 = 6.5e-7;
    /// A cycle of one comparison run on one core, its probes and
    /// trajectory included (`compare`'s 40 runs of 300,000 steps: 105 s
    /// on two cores).
    pub(crate) const COMPARE_CYCLE: f64 = 1.75e-5;
    /// A step of one classifier system, per classifier of its population
    /// (`mux --population 1600`: 9 us a trial; 400: 3.8 us).
    pub(crate) const STEP_PER_RULE: f64 = 1e-8;

    /// A training cycle on `link`: `in_process` there, [`DEVICE_CYCLE`]
    /// on any device.
    pub(crate) fn cycle_on(link: &host_sim::link::LinkSpec, in_process: f64) -> f64 {
        match link {
            host_sim::link::LinkSpec::InProcess => in_process,
            _ => DEVICE_CYCLE,
        }
    }
}

/// What a run will do: `units` of `unit`, each taking about `seconds_each`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Work {
    /// The subcommand, for the messages.
    pub what: &'static str,
    /// How many units.
    pub units: u64,
    /// What a unit is, plural: `cycles`, `trials`.
    pub unit: &'static str,
    /// Seconds one unit takes, as measured (see the module doc).
    pub seconds_each: f64,
}

impl Work {
    /// How long the work should take.
    pub(crate) fn estimate(&self) -> Duration {
        Duration::try_from_secs_f64(self.units as f64 * self.seconds_each).unwrap_or(Duration::MAX)
    }

    /// Says how long the work should take when that is worth saying, and
    /// refuses it above [`LONG`] unless `long`: before anything is claimed
    /// or written.
    pub(crate) fn check(&self, long: bool) -> Result<(), CliError> {
        let estimate = self.estimate();
        if estimate > LONG && !long {
            return Err(CliError::Long {
                what: self.what,
                units: self.units,
                unit: self.unit,
                estimate: duration(estimate),
            });
        }
        if estimate > WORTH_SAYING {
            eprintln!(
                "host-sim: {}: {} {}, about {} on a 2-core machine like the project's",
                self.what,
                self.units,
                self.unit,
                duration(estimate)
            );
        }
        Ok(())
    }

    /// Shows the work's progress from now on (no bar with `json` on a
    /// terminal: the line stays the JSON's).
    pub(crate) fn progress(self, json: bool) -> Progress {
        let on_terminal = std::io::stderr().is_terminal();
        let bar = if on_terminal && !json {
            let bar = ProgressBar::new(self.units);
            bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} {msg}")
                    .expect("the template is valid")
                    .progress_chars("=> "),
            );
            bar
        } else {
            ProgressBar::hidden()
        };
        let lines = (!on_terminal).then(|| Lines {
            period: line_period(),
            last: Mutex::new(Instant::now()),
        });
        Progress {
            work: self,
            bar,
            lines,
            done: AtomicU64::new(0),
            started: Instant::now(),
        }
    }
}

/// The progress of a [`Work`]: shared by reference, so the workers of a
/// parallel run can all report to it.
pub(crate) struct Progress {
    work: Work,
    bar: ProgressBar,
    lines: Option<Lines>,
    done: AtomicU64,
    started: Instant,
}

/// The progress lines written off a terminal.
struct Lines {
    period: Duration,
    last: Mutex<Instant>,
}

impl Progress {
    /// `units` done in all.
    pub(crate) fn set_position(&self, units: u64) {
        self.done.store(units, Ordering::Relaxed);
        self.bar.set_position(units);
        self.line();
    }

    /// `units` more done.
    pub(crate) fn inc(&self, units: u64) {
        self.done.fetch_add(units, Ordering::Relaxed);
        self.bar.inc(units);
        self.line();
    }

    /// What the bar says beside its count.
    pub(crate) fn set_message(&self, message: String) {
        self.bar.set_message(message);
    }

    /// The work is done: the bar goes.
    pub(crate) fn finish(&self) {
        self.bar.finish_and_clear();
    }

    /// A progress line, when one is due.
    fn line(&self) {
        let Some(lines) = &self.lines else { return };
        let Ok(mut last) = lines.last.lock() else {
            return;
        };
        if last.elapsed() < lines.period {
            return;
        }
        *last = Instant::now();
        let (done, total) = (self.done.load(Ordering::Relaxed), self.work.units);
        let elapsed = self.started.elapsed();
        let share = done as f64 / total.max(1) as f64;
        let left = match done {
            0 => String::new(),
            _ => format!(
                ", about {} left",
                duration(elapsed.mul_f64((1.0 - share).max(0.0) / share))
            ),
        };
        eprintln!(
            "host-sim: {}: {done} of {total} {} ({:.0}%) in {}{left}",
            self.work.what,
            self.work.unit,
            share * 100.0,
            duration(elapsed),
        );
    }
}

/// The period of progress lines: [`LINE_PERIOD`], or the whole seconds of
/// `HOST_SIM_PROGRESS_SECONDS`.
fn line_period() -> Duration {
    std::env::var("HOST_SIM_PROGRESS_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .map_or(LINE_PERIOD, Duration::from_secs)
}

/// `d` as a person reads it: `45 s`, `12 min`, `3.5 h`, `14 days`.
pub(crate) fn duration(d: Duration) -> String {
    let seconds = d.as_secs_f64();
    match seconds {
        s if s < 90.0 => format!("{s:.0} s"),
        s if s < 90.0 * 60.0 => format!("{:.0} min", s / 60.0),
        s if s < 48.0 * 3600.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.0} days", s / 86_400.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn work(units: u64) -> Work {
        Work {
            what: "test",
            units,
            unit: "cycles",
            seconds_each: 1e-3,
        }
    }

    #[test]
    fn durations_read_in_the_largest_fitting_unit() {
        let text = |s: u64| duration(Duration::from_secs(s));
        assert_eq!(text(45), "45 s");
        assert_eq!(text(12 * 60), "12 min");
        assert_eq!(text(7 * 1800), "3.5 h");
        assert_eq!(text(14 * 86_400), "14 days");
    }

    #[test]
    fn work_above_an_hour_is_refused_unless_asked_for() {
        assert_eq!(work(3_000).estimate(), Duration::from_secs(3));
        // 4 million cycles at 1 ms: about 67 minutes.
        let error = work(4_000_000).check(false).unwrap_err();
        assert_eq!(
            error.to_string(),
            "test: 4000000 cycles would take about 67 min on a 2-core machine like the project's"
        );
        assert!(work(4_000_000).check(true).is_ok());
        assert!(work(3_000).check(false).is_ok());
    }
}
