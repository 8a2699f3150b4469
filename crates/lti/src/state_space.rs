use crate::dense::{check_finite, check_shape};
use crate::LtiError;
use faer::Mat;
use num_complex::Complex64;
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
        check_shape("A", a.as_ref(), n, n)?;
        let m = b.ncols();
        check_shape("B", b.as_ref(), n, m)?;
        let p = c.nrows();
        check_shape("C", c.as_ref(), p, n)?;
        check_shape("D", d.as_ref(), p, m)?;
        for (what, mat) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            check_finite(what, mat.as_ref())?;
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

    /// A static gain `y = D u` (no states) in the given time domain.
    pub fn static_gain(d: Mat<f64>, sample_time: SampleTime) -> Result<Self, LtiError> {
        let (p, m) = (d.nrows(), d.ncols());
        Self::new(
            Mat::zeros(0, 0),
            Mat::zeros(0, m),
            Mat::zeros(p, 0),
            d,
            sample_time,
        )
    }

    /// Refuse to combine systems with different sample times.
    pub fn check_same_time(&self, other: &StateSpace) -> Result<(), LtiError> {
        same_time(self.sample_time, other.sample_time)
    }

    /// The sample period, or [`LtiError::WrongTimeDomain`] for a continuous system.
    pub fn require_discrete(&self, operation: &'static str) -> Result<f64, LtiError> {
        match self.sample_time {
            SampleTime::Discrete(dt) => Ok(dt),
            SampleTime::Continuous => Err(LtiError::WrongTimeDomain {
                operation,
                required: "discrete",
                got: self.sample_time.to_string(),
            }),
        }
    }

    /// [`LtiError::WrongTimeDomain`] unless the system is continuous.
    pub fn require_continuous(&self, operation: &'static str) -> Result<(), LtiError> {
        match self.sample_time {
            SampleTime::Continuous => Ok(()),
            SampleTime::Discrete(_) => Err(LtiError::WrongTimeDomain {
                operation,
                required: "continuous",
                got: self.sample_time.to_string(),
            }),
        }
    }

    /// Poles: the eigenvalues of `A`.
    pub fn poles(&self) -> Result<Vec<Complex64>, LtiError> {
        crate::dense::eigenvalues(self.a.as_ref(), "eigenvalues of A (poles)")
    }

    /// Stability margin: the spectral abscissa `max Re λ(A)` (continuous) or the spectral
    /// radius `max |λ(A)|` (discrete). Empty `A` gives `-∞` / `0`.
    pub fn stability_measure(&self) -> Result<f64, LtiError> {
        let p = self.poles()?;
        Ok(if self.is_discrete() {
            p.iter().map(|z| z.norm()).fold(0.0, f64::max)
        } else {
            p.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max)
        })
    }

    /// Asymptotic stability: all poles in the open left half-plane (continuous) or the open
    /// unit disk (discrete).
    pub fn is_stable(&self) -> Result<bool, LtiError> {
        let m = self.stability_measure()?;
        Ok(if self.is_discrete() { m < 1.0 } else { m < 0.0 })
    }

    /// [`LtiError::Unstable`] unless the system is asymptotically stable.
    pub fn require_stable(&self, operation: &'static str) -> Result<(), LtiError> {
        let m = self.stability_measure()?;
        let (ok, measure, allowed) = if self.is_discrete() {
            (m < 1.0, "spectral radius of A", "< 1")
        } else {
            (m < 0.0, "spectral abscissa of A", "< 0")
        };
        if ok {
            Ok(())
        } else {
            Err(LtiError::Unstable {
                operation,
                measure,
                value: m,
                allowed,
            })
        }
    }
}

/// Refuse to combine two different sample times.
pub(crate) fn same_time(left: SampleTime, right: SampleTime) -> Result<(), LtiError> {
    let ok = match (left, right) {
        (SampleTime::Continuous, SampleTime::Continuous) => true,
        // Sample times must agree to rounding (1e-12 relative: they come from the same config).
        (SampleTime::Discrete(a), SampleTime::Discrete(b)) => {
            (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
        }
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(LtiError::SampleTimeMismatch {
            left: left.to_string(),
            right: right.to_string(),
        })
    }
}
