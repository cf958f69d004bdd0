//! The target columns: instructions per learning step and flash size, on
//! both cores, from thumb builds run under QEMU by `target_link::cost`.

use super::error::CompareError;
use super::report::TargetCost;
use crate::numeric::Numeric;
use target_link::cost::{measure, Core};

/// Measures `numerics`' target cost on the Cortex-M4F and the Cortex-M0
/// (the thumb builds' and QEMU's progress goes to stderr).
pub fn measure_target_cost(
    numerics: &[Numeric],
) -> Result<Vec<(Numeric, TargetCost)>, CompareError> {
    Ok(measure(numerics, &Core::ALL)?)
}
