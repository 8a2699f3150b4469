use crate::LtiError;
use faer::Mat;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Time domain of a system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum SampleTime {
    /// Continuous time: `ẋ = A x + B u`.
    Continuous,
    /// Discrete time with sample period `dt` seconds: `x[k+1] = A x[k] + B u[k]`.
    Discrete(f64),
}

impl SampleTime {
    /// Build from python-control's convention: `dt = 0` is continuous, `dt > 0` discrete.
    pub fn from_dt(dt: f64) -> Result<Self, LtiError> {
        if dt == 0.0 {
            Ok(SampleTime::Continuous)
        } else if dt.is_finite() && dt > 0.0 {
            Ok(SampleTime::Discrete(dt))
        } else {
            Err(LtiError::InvalidSampleTime(dt))
        }
    }

    /// `0` for continuous time, the sample period otherwise.
    pub fn dt(&self) -> f64 {
        match self {
            SampleTime::Continuous => 0.0,
            SampleTime::Discrete(dt) => *dt,
        }
    }

    pub fn is_discrete(&self) -> bool {
        matches!(self, SampleTime::Discrete(_))
    }
}

impl fmt::Display for SampleTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SampleTime::Continuous => write!(f, "continuous"),
            SampleTime::Discrete(dt) => write!(f, "discrete (dt = {dt} s)"),
        }
    }
}

/// A state-space realization `(A, B, C, D)` with its sample time.
#[derive(Debug, Clone)]
pub struct StateSpace {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    pub sample_time: SampleTime,
}

fn check_finite(what: &str, m: &Mat<f64>) -> Result<(), LtiError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(LtiError::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

fn check_shape(what: &str, m: &Mat<f64>, rows: usize, cols: usize) -> Result<(), LtiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::Dimension {
            what: what.to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
            expected: format!("{rows}x{cols}"),
        });
    }
    Ok(())
}

impl StateSpace {
    /// Checked constructor: `A` square n×n, `B` n×m, `C` p×n, `D` p×m, all finite.
    pub fn new(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        sample_time: SampleTime,
    ) -> Result<Self, LtiError> {
        let n = a.nrows();
        check_shape("A", &a, n, n)?;
        let m = b.ncols();
        check_shape("B", &b, n, m)?;
        let p = c.nrows();
        check_shape("C", &c, p, n)?;
        check_shape("D", &d, p, m)?;
        for (what, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(what, mat)?;
        }
        if let SampleTime::Discrete(dt) = sample_time {
            SampleTime::from_dt(dt)?;
        }
        Ok(Self {
            a,
            b,
            c,
            d,
            sample_time,
        })
    }

    pub fn nstates(&self) -> usize {
        self.a.nrows()
    }
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    pub fn dt(&self) -> f64 {
        self.sample_time.dt()
    }
    pub fn is_discrete(&self) -> bool {
        self.sample_time.is_discrete()
    }
}
