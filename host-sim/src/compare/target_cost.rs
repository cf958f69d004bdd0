//! The target columns: instructions per learning step and flash size,
//! measured on the thumb builds under QEMU.

use super::error::CompareError;
use super::report::TargetCost;
use crate::link::qemu::xtask;
use crate::numeric::Numeric;
use std::process::Stdio;

/// Runs `cargo xtask target-cost` for `numerics` (its progress goes to
/// stderr) and reads its figures.
pub fn measure_target_cost(
    numerics: &[Numeric],
) -> Result<Vec<(Numeric, TargetCost)>, CompareError> {
    let output = xtask("target-cost")
        .args(numerics.iter().map(|n| n.name()))
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| CompareError::TargetCost(format!("cannot run cargo xtask: {e}")))?;
    if !output.status.success() {
        return Err(CompareError::TargetCost(format!(
            "exited with {}",
            output.status
        )));
    }
    parse_target_cost(&String::from_utf8_lossy(&output.stdout))
}

/// Reads `cargo xtask target-cost`'s output: a header, then lines of
/// `core numeric metric value`, tab-separated.
pub fn parse_target_cost(text: &str) -> Result<Vec<(Numeric, TargetCost)>, CompareError> {
    let mut costs: Vec<(Numeric, TargetCost)> = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let bad = || CompareError::TargetCost(format!("unexpected line {line:?}"));
        let [core, numeric, metric, value] = line.split('\t').collect::<Vec<_>>()[..] else {
            return Err(bad());
        };
        let numeric = Numeric::named(numeric).ok_or_else(bad)?;
        let value = Some(value.parse::<u64>().map_err(|_| bad())?);
        let index = match costs.iter().position(|(n, _)| *n == numeric) {
            Some(index) => index,
            None => {
                costs.push((numeric, TargetCost::default()));
                costs.len() - 1
            }
        };
        let cost = &mut costs[index].1;
        match (core, metric) {
            ("m4f", "hierarchy-learn") => cost.m4f_hierarchy_learn = value,
            ("m4f", "learn") => cost.m4f_learn = value,
            ("m0", "learn") => cost.m0_learn = value,
            ("m0", "hierarchy-learn") => cost.m0_hierarchy_learn = value,
            ("m4f", "flash") => cost.m4f_flash = value,
            ("m0", "flash") => cost.m0_flash = value,
            _ => return Err(bad()),
        }
    }
    Ok(costs)
}
