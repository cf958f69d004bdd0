//! The command line: flags in [`args`], one function per subcommand.

/// `print!` through [`emit`].
macro_rules! out {
    ($($arg:tt)*) => { crate::cli::emit(format_args!($($arg)*)) };
}

/// `println!` through [`emit`].
macro_rules! outln {
    () => { crate::cli::emit(format_args!("\n")) };
    ($($arg:tt)*) => { crate::cli::emit(format_args!("{}\n", format_args!($($arg)*))) };
}

pub(crate) mod args;
mod bench;
mod comparison;
mod progress;
mod robot;

use args::{Cli, Command};
use host_sim::compare::CompareError;
use host_sim::env::woods::StepLimitError;
use host_sim::link::remote::RemoteError;
use host_sim::link::LinkError;
use host_sim::output::{OutputError, OutputWarning};
use host_sim::report::replay::ReplayError;
use host_sim::session::RobotError;
use std::io::Write as _;
use std::path::PathBuf;

/// Everything that can stop a run, each with a message for the user.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
    #[error(transparent)]
    Size(#[from] host_sim::env::mux::SizeError),
    #[error(transparent)]
    Population(#[from] host_sim::numeric::PopulationError),
    #[error("{path}: {source}")]
    Map {
        path: PathBuf,
        source: host_sim::env::woods::WoodsError,
    },
    #[error("{map}: {source}")]
    StepLimit {
        map: String,
        source: host_sim::env::woods::StepLimitError,
    },
    #[error("cannot read {path}: {source}")]
    Read {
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
    #[error("--trace {0}: one of the run's own outputs, which the run writes")]
    TraceIsOutput(PathBuf),
    #[error("cannot write {path}: {source}; the trace is not kept, the run's other outputs were written")]
    Trace {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Plot(#[from] host_sim::report::plot::PlotError),
    #[error("{0}")]
    Flag(String),
    #[error(
        "{what}: {units} {unit} would take about {estimate} on a 2-core machine like the project's"
    )]
    Long {
        what: &'static str,
        units: u64,
        unit: &'static str,
        estimate: String,
    },
}

impl CliError {
    /// Which flag mends the error, when one does: the library's errors say
    /// what is wrong, the command line which of its flags to change.
    pub(crate) fn hint(&self) -> Option<String> {
        let remote = |e: &RemoteError| match e {
            // The device's own word, from the wire.
            RemoteError::Numeric { device, .. } => {
                Some(format!("pass --numeric {}", escaped(device)))
            }
            RemoteError::FirmwareWithoutQemu(_) => Some("--firmware needs --link qemu".into()),
            _ => None,
        };
        match self {
            CliError::Output(OutputError::Occupied { .. }) => {
                Some("pass --force to replace them, or --out another directory".into())
            }
            CliError::Output(OutputError::Exists(_)) => Some("pass --force to replace it".into()),
            CliError::Long { .. } => Some(format!(
                "pass --long to run it all the same (it reports its progress), or ask for less work: \
                 runs estimated above {} are refused without it",
                progress::duration(progress::LONG)
            )),
            CliError::StepLimit {
                source: StepLimitError::TooFar { farthest, .. },
                ..
            } => Some(format!("pass --step-limit {farthest} or more")),
            CliError::StepLimit { .. } => {
                Some("give every empty cell a way to food, or turn it into a rock".into())
            }
            CliError::Output(OutputError::NotRegular {
                kind: "symbolic link",
                ..
            }) => Some(
                "name the file the link points to (or - for stdout), or remove the link".into(),
            ),
            CliError::Output(OutputError::InUse(_)) => {
                Some("wait for that run to end, or --out another directory".into())
            }
            CliError::Remote(e) | CliError::Robot(RobotError::Remote(e)) => remote(e),
            CliError::Robot(RobotError::Replay(ReplayError::Steps(_))) => Some(format!(
                "--steps 1 to {}",
                host_sim::report::replay::MAX_STEPS
            )),
            CliError::Robot(RobotError::MonolithicLink(_)) => {
                Some("drop --link, or train --mode modular or holistic".into())
            }
            CliError::Compare(e) => match e {
                CompareError::NoSeeds => Some("--seeds 1 or more".into()),
                CompareError::NoNumerics | CompareError::Duplicate(_) => {
                    Some("list each type once in --numerics".into())
                }
                CompareError::NoJobs => Some("--jobs 1 or more".into()),
                CompareError::NoFirmware(_) => {
                    Some("--numerics i16f16,f32, or pass --firmware".into())
                }
                CompareError::NothingOnDevice(_) => Some("add i16f16 or f32 to --numerics".into()),
                CompareError::DeviceJobs(..) => Some("--jobs 1".into()),
                CompareError::OneDevice { .. } => Some("list one type in --numerics".into()),
                _ => None,
            },
            _ => None,
        }
    }
}

/// Runs the subcommand `cli` names.
pub(crate) fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Train(args) => robot::train(args),
        Command::Compare(args) => comparison::compare(args),
        Command::Eval(args) => robot::eval(args),
        Command::Ping(args) => robot::ping(args),
        Command::Show(args) => robot::show(args),
        Command::Replay(args) => robot::replay(args),
        Command::Mux(args) => bench::mux(args),
        Command::Maze(args) => bench::maze(args),
    }
}

/// Writes to stdout; a reader that went away (`host-sim ... | head`) ends
/// the program quietly instead of panicking.
pub(crate) fn emit(args: std::fmt::Arguments) {
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout.write_fmt(args).and_then(|()| stdout.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("host-sim: error: stdout: {e}");
        std::process::exit(2);
    }
}

/// Writes a run's report: to stdout through [`emit`], or to stderr when
/// stdout carries an output (`--trace -`, `replay --out -`).
pub(crate) fn report(on_stderr: bool, text: std::fmt::Arguments) {
    if on_stderr {
        eprint!("{text}");
    } else {
        emit(text);
    }
}

/// Says what went wrong after an output was in place.
pub(crate) fn warn(warning: &OutputWarning) {
    eprintln!("host-sim: warning: {}", escaped(&warning.to_string()));
}

/// `text` with its control characters but line ends and tabs escaped, so
/// an error quoting a file cannot drive the terminal.
pub(crate) fn escaped(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control() => c.escape_debug().to_string(),
            c => c.to_string(),
        })
        .collect()
}
