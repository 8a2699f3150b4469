//! Python values as `--set` / `--grid` text: the one place that decides what `None`, a bool,
//! an int or a float means as an override value. The text is then parsed by the scenario loader
//! and the grid parser in `sweep_cli`, exactly as if typed on the command line.

use crate::errors;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString};

/// The override text of one value: `none` for None (back to the default), `true`/`false`,
/// integers in decimal, floats in Rust's shortest round-trip form with a decimal point or an
/// exponent (`0.7`, `1.0`, `1e-7`: a float stays a TOML float), strings unchanged, sequences
/// as TOML arrays.
fn literal(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_none() {
        return Ok("none".into());
    }
    // Python bool and numpy.bool_ (bool before int: True is an int too).
    if let Ok(b) = value.extract::<bool>() {
        return Ok(b.to_string());
    }
    if let Ok(s) = value.cast::<PyString>() {
        return s.extract::<String>();
    }
    // list, tuple, numpy array (before the integers: an array has __index__ too): a TOML
    // array `[a, b, …]` of numbers, bools or arrays, e.g. `aero.lambda_schedule = [[0, 0],
    // [2, 750]]` (strings and None have no place in the scenario's arrays, and quoting them
    // here would be a second TOML writer)
    if let (false, Ok(items)) = (value.is_instance_of::<PyDict>(), value.try_iter()) {
        let texts = items
            .map(|item| {
                let item = item?;
                if item.is_none() || item.is_instance_of::<PyString>() {
                    return Err(errors::input(format!(
                        "{key} = {value}: an array element {item:?} is not allowed: expected \
                         numbers, bools or arrays of them"
                    )));
                }
                literal(key, &item)
            })
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(format!("[{}]", texts.join(", ")));
    }
    // int, numpy integers (anything with __index__ that is not a float)
    if !value.is_instance_of::<PyFloat>() && value.hasattr("__index__")? {
        let i: i128 = value.extract().map_err(|_| {
            errors::input(format!(
                "{key} = {value}: the integer does not fit in 128 bits"
            ))
        })?;
        return Ok(i.to_string());
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf" } else { "-inf" }.into()
        } else {
            format!("{x:?}")
        });
    }
    Err(errors::input(format!(
        "{key} = {value:?} of type {} is not allowed: expected a number, a bool, a string, None \
         or a sequence of numbers",
        value.get_type().name()?
    )))
}

/// `key=value` for `--set` (`Scenario.with_`).
#[pyfunction]
pub fn override_spec(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    Ok(format!("{key}={}", literal(key, value)?))
}

/// `key=v1,v2,...` for `--grid`: `values` is one value or an iterable of them (a string is one
/// value). A value holding ',' is refused: it would split into two.
#[pyfunction]
pub fn grid_spec(key: &str, values: &Bound<'_, PyAny>) -> PyResult<String> {
    let items: Vec<Bound<'_, PyAny>> = if values.is_instance_of::<PyString>() {
        vec![values.clone()]
    } else {
        match values.try_iter() {
            Ok(it) => it.collect::<PyResult<_>>()?,
            Err(_) => vec![values.clone()],
        }
    };
    if items.is_empty() {
        return Err(errors::input(format!(
            "grid axis {key} has no values: expected at least one"
        )));
    }
    let texts = items
        .iter()
        .map(|v| {
            let t = literal(key, v)?;
            if t.contains(',') {
                return Err(errors::input(format!(
                    "grid value {t:?} of {key} contains ',', which separates values"
                )));
            }
            Ok(t)
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(format!("{key}={}", texts.join(",")))
}
