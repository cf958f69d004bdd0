//! What a session can refuse: [`RobotError`], the one error of `train`,
//! `eval`, `show` and `replay`.

use crate::env::world::{ConfigError, MapError};
use crate::link::remote::RemoteError;
use crate::report::plot;
use crate::report::replay;
use crate::report::rules_file::RulesError;
use crate::train::robot::TrainError;
use std::path::PathBuf;

/// Everything `train`, `eval` and `show` can refuse.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// A map that does not parse.
    #[error("{path}: {source}")]
    Map {
        /// The file.
        path: PathBuf,
        /// Where and why.
        source: MapError,
    },
    /// A world configuration that does not parse or validate.
    #[error("{path}: {source}")]
    Config {
        /// The file (or `flags`).
        path: PathBuf,
        /// Where and why.
        source: ConfigError,
    },
    /// A rules file that is refused.
    #[error("{path}: {source}")]
    Rules {
        /// The file.
        path: PathBuf,
        /// Why.
        source: RulesError,
    },
    /// A file larger than its kind may be.
    #[error("{path}: larger than {limit} bytes, too large for what it should hold")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit.
        limit: u64,
    },
    /// A file that cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file that cannot be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A picture that cannot be drawn.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    /// Training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// The device could not be used.
    #[error(transparent)]
    Remote(#[from] RemoteError),
    /// A replay that cannot be made.
    #[error(transparent)]
    Replay(#[from] replay::ReplayError),
    /// The monolithic baseline asked to run on a device (over the link named).
    #[error("the monolithic baseline runs only in process, not over the link {0}")]
    MonolithicLink(String),
}
