//! `lcs_robot._native`: the engine (`lcs-nostd`) and the host library
//! (`host-sim`) for Python, in process. The pure-Python package
//! `lcs_robot` wraps it with scikit-learn conventions, NumPy arrays and
//! type hints; this module is what it calls.
//!
//! One file a concern: the errors as Python exceptions (`errors.rs`),
//! keyword settings and strength types (`settings.rs`), the learners
//! (`learners.rs`), the benchmark environments (`envs.rs`), the robot's
//! training, evaluation and rules files (`robot.rs`).

mod envs;
mod errors;
mod learners;
mod robot;
mod settings;

use pyo3::prelude::*;

/// The module's classes and functions.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<learners::Learner>()?;
    m.add_class::<envs::Benchmark>()?;
    m.add_function(wrap_pyfunction!(robot::train, m)?)?;
    m.add_function(wrap_pyfunction!(robot::train_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(robot::trace_header, m)?)?;
    m.add_function(wrap_pyfunction!(robot::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(robot::read_rules, m)?)?;
    m.add_function(wrap_pyfunction!(robot::write_rules, m)?)?;
    m.add_function(wrap_pyfunction!(robot::show_json, m)?)?;
    m.add_function(wrap_pyfunction!(robot::show_text, m)?)?;
    Ok(())
}
