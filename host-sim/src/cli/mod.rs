//! The command line: flags in [`args`], one function per subcommand; what
//! stops a run in [`error`], what it writes for its user in [`terminal`].

/// `print!` through [`emit`](terminal::emit).
macro_rules! out {
    ($($arg:tt)*) => { crate::cli::terminal::emit(format_args!($($arg)*)) };
}

/// `println!` through [`emit`](terminal::emit).
macro_rules! outln {
    () => { crate::cli::terminal::emit(format_args!("\n")) };
    ($($arg:tt)*) => { crate::cli::terminal::emit(format_args!("{}\n", format_args!($($arg)*))) };
}

pub(crate) mod args;
mod bench;
mod comparison;
mod error;
mod progress;
mod robot;
mod terminal;

use args::{Cli, Command};
pub(crate) use error::CliError;
use host_sim::compare::CompareError;
use host_sim::env::woods::StepLimitError;
use host_sim::link::remote::RemoteError;
use host_sim::output::OutputError;
use host_sim::report::replay::ReplayError;
use host_sim::session::RobotError;
pub(crate) use terminal::escaped;

// The hints are here, not in `error`: they name `progress`'s limit, and
// `progress` makes a `CliError` (a circle if `error` imported `progress`).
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
