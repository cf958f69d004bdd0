//! One error type: a message for the user.

use std::fmt;

/// What went wrong, said plainly; `main` prints it and exits with failure.
#[derive(Debug, PartialEq, Eq)]
pub struct Error(pub String);

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

/// The tasks' result.
pub type Result<T> = std::result::Result<T, Error>;

/// Returns early with an [`Error`] made like `format!`.
macro_rules! bail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error(format!($($arg)*)))
    };
}
pub(crate) use bail;

/// Adds what was being done to an error from std.
pub trait Context<T> {
    /// The error becomes `what: error`.
    fn context(self, what: impl FnOnce() -> String) -> Result<T>;
}

impl<T, E: fmt::Display> Context<T> for std::result::Result<T, E> {
    fn context(self, what: impl FnOnce() -> String) -> Result<T> {
        self.map_err(|e| Error(format!("{}: {e}", what())))
    }
}

/// The errors of `target_link`'s builds, runs and readings become messages.
macro_rules! from_target_link {
    ($($error:ty),*) => {
        $(impl From<$error> for Error {
            fn from(error: $error) -> Self {
                Error(error.to_string())
            }
        })*
    };
}
from_target_link!(
    target_link::cost::CostError,
    target_link::elf::ElfError,
    target_link::measure::ReadingError,
    target_link::run::RunError,
    target_link::toolchain::BuildError
);
