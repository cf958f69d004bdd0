//! Everything that can stop a run of the command line.

use host_sim::compare::CompareError;
use host_sim::link::remote::RemoteError;
use host_sim::link::LinkError;
use host_sim::output::OutputError;
use host_sim::session::RobotError;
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
