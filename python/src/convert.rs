//! numpy ↔ Rust conversions. Nothing here computes; it only moves numbers and checks that a
//! Python argument is what the Rust signature needs.

use crate::errors;
use faer::Mat;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// A numpy float64 matrix as a faer matrix (copied: the GIL is released afterwards).
pub fn mat(a: &PyReadonlyArray2<'_, f64>) -> Mat<f64> {
    let v = a.as_array();
    Mat::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
}

/// A faer matrix as a new numpy float64 array.
pub fn array2<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

pub fn vec(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().to_vec()
}

pub fn array1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// A Python int argument that must be a count (`>= min`).
pub fn count(name: &str, value: i64, min: i64) -> PyResult<usize> {
    if value < min {
        return Err(errors::input(format!(
            "{name} = {value} is not allowed: expected an integer >= {min}"
        )));
    }
    usize::try_from(value).map_err(|_| errors::input(format!("{name} = {value} is too large")))
}

/// A state-space system from numpy matrices and python-control's `dt` (0 = continuous).
pub fn state_space(
    a: &PyReadonlyArray2<'_, f64>,
    b: &PyReadonlyArray2<'_, f64>,
    c: &PyReadonlyArray2<'_, f64>,
    d: &PyReadonlyArray2<'_, f64>,
    dt: f64,
) -> PyResult<lti::StateSpace> {
    let t = lti::SampleTime::from_dt(dt).map_err(errors::input)?;
    lti::StateSpace::new(mat(a), mat(b), mat(c), mat(d), t).map_err(errors::input)
}

/// `(A, B, C, D)` as numpy arrays.
pub type Matrices<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

pub fn matrices<'py>(py: Python<'py>, s: &lti::StateSpace) -> Matrices<'py> {
    (
        array2(py, &s.a),
        array2(py, &s.b),
        array2(py, &s.c),
        array2(py, &s.d),
    )
}

/// A serde value as JSON text (the thin Python layer parses it with `json.loads`).
pub fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| errors::InternalError::new_err(e.to_string()))
}

/// A kebab-case option name (`"riccati"`, `"min-one-step"`, ...) as its Rust enum.
pub fn option<T: serde::de::DeserializeOwned>(
    name: &str,
    value: &str,
    allowed: &str,
) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(value.to_string())).map_err(|_| {
        errors::input(format!(
            "{name} = {value:?} is not allowed: expected {allowed}"
        ))
    })
}
