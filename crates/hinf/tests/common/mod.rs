//! Shared helpers for the integration tests: the published vectors file and matrix parsing.
#![allow(dead_code)]

use faer::Mat;
use serde_json::Value;

pub mod plants;

/// `tests/data/published-vectors.json` (copied from `shared/testdata`, sources inside).
pub fn vectors() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/published-vectors.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Row-major JSON matrix → faer.
pub fn mat(v: &Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (r, c) = (rows.len(), rows.first().map_or(0, |x| x.len()));
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

pub fn m(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}
