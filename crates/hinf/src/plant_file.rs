//! Plant files for `aeroctl hinfsyn --plant FILE.json`: `{ "a": [[..]], "b": .., "c": ..,
//! "d": .., "dt": 0.005 }`, matrices row-major, `dt = 0` for continuous time.

use crate::{hinfsyn, HinfError, HinfsynOptions, HinfsynResult};
use faer::Mat;
use lti::{SampleTime, StateSpace};
use serde::{Deserialize, Serialize};

/// A generalized plant as stored in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantFile {
    #[serde(alias = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(alias = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(alias = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(alias = "D")]
    pub d: Vec<Vec<f64>>,
    /// Sample time in seconds; 0 = continuous.
    pub dt: f64,
}

fn to_mat(what: &str, rows: &[Vec<f64>], ncols_if_empty: usize) -> Result<Mat<f64>, HinfError> {
    let nc = rows.first().map_or(ncols_if_empty, |r| r.len());
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != nc) {
        return Err(HinfError::PlantFile {
            reason: format!(
                "matrix {what}: row {i} has {} entries, row 0 has {nc}",
                r.len()
            ),
        });
    }
    Ok(Mat::from_fn(rows.len(), nc, |i, j| rows[i][j]))
}

impl PlantFile {
    /// Parse JSON text.
    pub fn from_json(text: &str) -> Result<Self, HinfError> {
        serde_json::from_str(text).map_err(|e| HinfError::PlantFile {
            reason: e.to_string(),
        })
    }

    /// The plant as a state-space system (shapes and finiteness checked by lti).
    pub fn to_state_space(&self) -> Result<StateSpace, HinfError> {
        let a = to_mat("A", &self.a, 0)?;
        let n = a.nrows();
        let b = to_mat("B", &self.b, 0)?;
        let c = to_mat("C", &self.c, n)?;
        let d = to_mat("D", &self.d, b.ncols())?;
        Ok(StateSpace::new(a, b, c, d, SampleTime::from_dt(self.dt)?)?)
    }

    /// From a state-space system.
    pub fn from_state_space(sys: &StateSpace) -> Self {
        let rows = |m: &Mat<f64>| {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect()
        };
        Self {
            a: rows(&sys.a),
            b: rows(&sys.b),
            c: rows(&sys.c),
            d: rows(&sys.d),
            dt: sys.dt(),
        }
    }
}

/// Parse a plant file and run [`hinfsyn()`](crate::hinfsyn()) on it.
pub fn hinfsyn_from_json(
    text: &str,
    nmeas: usize,
    ncon: usize,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    let sys = PlantFile::from_json(text)?.to_state_space()?;
    hinfsyn(&sys, nmeas, ncon, opts)
}
