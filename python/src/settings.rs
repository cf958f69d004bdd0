//! Settings from Python: keyword arguments (as a JSON object) laid over a
//! settings struct's defaults, strength types by name, and the engine's
//! parameters checked for the strength type that will hold them.

use crate::errors::value_error;
use host_sim::numeric::Numeric;
use host_sim::with_numeric;
use lcs_nostd::{Error, ParamError, Params, Strength};
use pyo3::exceptions::PyTypeError;
use pyo3::PyResult;
use serde::{de::DeserializeOwned, Serialize};
use serde_json::{Map, Value};

/// `defaults` with each of `overrides` (a JSON object of keyword
/// arguments) in place of the field of its name: a `TypeError` for a name
/// that is no field, a `ValueError` for a value the field does not take.
/// `what` names the settings in messages.
pub(crate) fn overlaid<T: Serialize + DeserializeOwned>(
    defaults: &T,
    overrides: &str,
    what: &str,
) -> PyResult<T> {
    let overrides: Map<String, Value> = serde_json::from_str(overrides).map_err(value_error)?;
    let mut all = match serde_json::to_value(defaults).map_err(value_error)? {
        Value::Object(all) => all,
        _ => return Err(value_error(format!("{what}: not a set of named fields"))),
    };
    let defaults_only = all.clone();
    for (key, value) in &overrides {
        let Some(field) = all.get_mut(key) else {
            let mut names: Vec<&String> = all.keys().collect();
            names.sort();
            let names: Vec<&str> = names.iter().map(|n| n.as_str()).collect();
            return Err(PyTypeError::new_err(format!(
                "{what}: unexpected keyword argument {key:?}; the keywords are {}",
                names.join(", ")
            )));
        };
        *field = value.clone();
    }
    serde_json::from_value(Value::Object(all)).map_err(|error| {
        // serde names no field: the first override refused on its own is the one.
        let refused = overrides.iter().find(|&(key, value)| {
            let mut one = defaults_only.clone();
            one.insert(key.clone(), value.clone());
            serde_json::from_value::<T>(Value::Object(one)).is_err()
        });
        match refused {
            Some((key, value)) => value_error(format!("{what}: {key} {value}: {error}")),
            None => value_error(format!("{what}: {error}")),
        }
    })
}

/// The strength type named `name` (`i16f16`, `i20f12`, `f32`, `f64`).
pub(crate) fn numeric(name: &str) -> PyResult<Numeric> {
    Numeric::named(name).ok_or_else(|| {
        value_error(format!(
            "numeric {name:?}: expected one of i16f16, i20f12, f32, f64"
        ))
    })
}

/// Refuses `params` out of their ranges, or not held by `numeric` within
/// 5%, and each of `rewards` (a name and an amount) that `numeric` would
/// hold as zero or more than 5% off.
pub(crate) fn check_params(
    params: &Params,
    rewards: &[(&str, f32)],
    numeric: Numeric,
) -> PyResult<()> {
    let checked = with_numeric!(numeric, S => params.validate_for::<S>());
    match checked {
        Ok(()) => {}
        Err(Error::Param(ParamError::Range(param))) => {
            let value = params.value(param);
            return Err(value_error(format!(
                "{} {value}: must be {}",
                param.name(),
                param.range()
            )));
        }
        Err(Error::Param(ParamError::Unrepresentable(param))) => {
            return Err(unheld(param.name(), params.value(param), numeric));
        }
        Err(other) => return Err(value_error(other)),
    }
    for &(name, value) in rewards {
        if !with_numeric!(numeric, S => lcs_nostd::params::holds::<S>(value)) {
            return Err(unheld(name, value, numeric));
        }
    }
    Ok(())
}

/// The error of a value `numeric` cannot hold faithfully.
fn unheld(name: &str, value: f32, numeric: Numeric) -> pyo3::PyErr {
    let held = with_numeric!(numeric, S => S::from_f32(value).to_f32());
    value_error(format!(
        "{name} {value}: {} holds it as {held}, zero or more than 5% off; choose a value the type can hold",
        numeric.name()
    ))
}
