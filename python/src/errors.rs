//! The library's errors as Python exceptions, each with its message: bad
//! settings and files that do not parse are `ValueError`, files that cannot
//! be read or written `OSError` (its subclass for the cause), anything else
//! `RuntimeError`. Nothing here panics across the FFI boundary.

use host_sim::output::OutputError;
use host_sim::session::RobotError;
use host_sim::train::robot::TrainError;
use pyo3::exceptions::{PyFileExistsError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// A `ValueError` saying `message`.
pub(crate) fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// A session's refusal as the exception that fits it.
pub(crate) fn robot_error(error: RobotError) -> PyErr {
    let message = error.to_string();
    match error {
        RobotError::Read { source, .. } => io_error(source, message),
        RobotError::Output(output) => output_error(output),
        RobotError::Map { .. }
        | RobotError::Config { .. }
        | RobotError::Rules { .. }
        | RobotError::TooLarge { .. }
        | RobotError::Train(TrainError::Config(_) | TrainError::World(_)) => {
            PyValueError::new_err(message)
        }
        _ => PyRuntimeError::new_err(message),
    }
}

/// A file that cannot be written: `FileExistsError` for one that `force`
/// would replace, the I/O error's own subclass otherwise.
pub(crate) fn output_error(error: OutputError) -> PyErr {
    let message = error.to_string();
    match error {
        OutputError::Exists(_) | OutputError::Occupied { .. } => {
            PyFileExistsError::new_err(format!("{message} (pass force=True to replace it)"))
        }
        OutputError::Write { source, .. } => io_error(source, message),
        _ => PyOSError::new_err(message),
    }
}

/// `source` as the `OSError` subclass of its kind (`FileNotFoundError`,
/// `PermissionError`, ...), saying `message`.
fn io_error(source: std::io::Error, message: String) -> PyErr {
    PyErr::from(std::io::Error::new(source.kind(), message))
}
