//! Controllers as files and as sampled-data feedback on the nonlinear FEM.
//!
//! A controller is a discrete state-space system `x_{k+1} = A x_k + B y_k`, `u_k = C x_k + D y_k`
//! with the sample time of the loop (paper §III.D: sampler + ZOH at `T_s`); the sign convention
//! is hinf's `u = K y` (the lower LFT). The JSON file holds `A, B, C, D` as row lists, `dt`, and
//! how it was designed (`gamma`, `method`, `interconnection`).

use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// Errors reading or using a controller.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    #[error("controller file {path}: {message}")]
    File { path: String, message: String },
    #[error("controller {what} is {got} but the loop needs {expected}")]
    Mismatch {
        what: String,
        got: String,
        expected: String,
    },
}

/// The controller JSON file (`aeroctl design` writes it, `aeroctl simulate --controller` reads it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    /// Sample time, s (> 0: discrete).
    pub dt: f64,
    /// The H∞ bound the design achieved, if any.
    #[serde(default)]
    pub gamma: Option<f64>,
    #[serde(default)]
    pub method: Option<String>,
    #[serde(default)]
    pub interconnection: Option<String>,
}

impl ControllerFile {
    pub fn from_state_space(k: &StateSpace) -> Self {
        let f = hinf::PlantFile::from_state_space(k);
        Self {
            a: f.a,
            b: f.b,
            c: f.c,
            d: f.d,
            dt: f.dt,
            gamma: None,
            method: None,
            interconnection: None,
        }
    }

    /// The controller as a checked discrete state-space system (the same matrix-file rules as
    /// `aeroctl hinfsyn --plant`).
    pub fn to_state_space(&self) -> Result<StateSpace, ControllerError> {
        let f = hinf::PlantFile {
            a: self.a.clone(),
            b: self.b.clone(),
            c: self.c.clone(),
            d: self.d.clone(),
            dt: self.dt,
        };
        f.to_state_space().map_err(|e| ControllerError::File {
            path: "controller".into(),
            message: e.to_string(),
        })
    }

    pub fn read(path: &std::path::Path) -> Result<Self, ControllerError> {
        let err = |message: String| ControllerError::File {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        serde_json::from_str(&text).map_err(|e| err(e.to_string()))
    }
}

/// A SISO discrete controller running in the loop: `u_k = C x_k + D y_k`, `x_{k+1} = A x_k + B y_k`.
pub struct RunningController {
    k: StateSpace,
    x: Vec<f64>,
    x_next: Vec<f64>,
}

impl RunningController {
    /// Check the controller fits a SISO loop sampled at `dt`.
    pub fn new(k: StateSpace, dt: f64) -> Result<Self, ControllerError> {
        if k.ninputs() != 1 || k.noutputs() != 1 {
            return Err(ControllerError::Mismatch {
                what: "size".into(),
                got: format!("{} outputs x {} inputs", k.noutputs(), k.ninputs()),
                expected: "1 x 1 (one tip measurement, one actuator force)".into(),
            });
        }
        let kdt = k.dt();
        if !k.is_discrete() || (kdt - dt).abs() > 1e-12 * dt {
            return Err(ControllerError::Mismatch {
                what: "sample time".into(),
                got: format!("{}", k.sample_time),
                expected: format!("discrete with dt = {dt} s (sampling.dt)"),
            });
        }
        let n = k.nstates();
        Ok(Self {
            k,
            x: vec![0.0; n],
            x_next: vec![0.0; n],
        })
    }

    /// One sample: the control `u_k` for the measurement `y_k`, and the state update.
    pub fn step(&mut self, y: f64) -> f64 {
        let k = &self.k;
        let n = self.x.len();
        let mut u = k.d[(0, 0)] * y;
        for j in 0..n {
            u += k.c[(0, j)] * self.x[j];
        }
        for i in 0..n {
            let mut v = k.b[(i, 0)] * y;
            for j in 0..n {
                v += k.a[(i, j)] * self.x[j];
            }
            self.x_next[i] = v;
        }
        std::mem::swap(&mut self.x, &mut self.x_next);
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lti::{Mat, SampleTime};

    /// Reference: the difference equation of a first-order controller computed by hand.
    #[test]
    fn running_controller_matches_difference_equation() {
        let k = StateSpace::new(
            Mat::from_fn(1, 1, |_, _| 0.5),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 2.0),
            Mat::from_fn(1, 1, |_, _| -1.0),
            SampleTime::Discrete(0.01),
        )
        .unwrap();
        let mut rc = RunningController::new(k, 0.01).unwrap();
        let ys = [1.0, 0.0, 2.0, -1.0];
        let mut x = 0.0;
        for y in ys {
            let u_ref = 2.0 * x - y;
            x = 0.5 * x + y;
            assert_eq!(rc.step(y), u_ref);
        }
    }

    #[test]
    fn file_round_trip_and_mismatch() {
        let f = ControllerFile {
            a: vec![vec![0.5]],
            b: vec![vec![1.0]],
            c: vec![vec![2.0]],
            d: vec![vec![0.0]],
            dt: 0.005,
            gamma: Some(1.2),
            method: Some("riccati".into()),
            interconnection: Some("weighted".into()),
        };
        let k = f.to_state_space().unwrap();
        assert_eq!(ControllerFile::from_state_space(&k).a, f.a);
        let err = RunningController::new(k, 0.001).err().unwrap();
        assert!(err.to_string().contains("sample time"), "{err}");
    }
}
