//! Frequency weights: discrete transfer functions in the shift `q` (as the paper writes
//! `W_y(q) = (7.75q − 7.75)/(q² − 0.99q + 0.98)`, `W_u(q) = 1/(q + 0.01)`), or continuous
//! ones discretized with `c2d`.

use crate::HinfError;
use lti::{c2d, Discretization, SampleTime, StateSpace, TransferFunction};
use serde::{Deserialize, Serialize};

/// A SISO weight, coefficients in descending powers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Weight {
    /// `num(q)/den(q)` at the plant's sample time.
    Discrete { num: Vec<f64>, den: Vec<f64> },
    /// `num(s)/den(s)`, discretized at the plant's sample time with `method`
    /// (the paper used MATLAB's `c2d`, whose default is ZOH).
    Continuous {
        num: Vec<f64>,
        den: Vec<f64>,
        method: Discretization,
    },
    /// A constant gain.
    Gain { value: f64 },
}

/// Leading zeros stripped: the coefficients from the highest nonzero power down.
fn trimmed(c: &[f64]) -> &[f64] {
    let first = c.iter().position(|&x| x != 0.0).unwrap_or(c.len());
    &c[first..]
}

impl Weight {
    /// Check the coefficients before any realization, naming the scenario key `key`
    /// (e.g. `synthesis.w_y`) and its field: both polynomials present and finite, a nonzero
    /// denominator, a nonzero weight (a zero `W` removes its channel from `z`, and the "optimal"
    /// controller is then `K = 0` with γ = 0), and properness (deg num ≤ deg den).
    pub fn validate(&self, key: &str) -> Result<(), HinfError> {
        let bad = |field: &str, value: String, allowed: &str| {
            Err(HinfError::InvalidOption {
                name: format!("{key}.{field}"),
                value,
                allowed: allowed.into(),
            })
        };
        let (num, den) = match self {
            Weight::Gain { value } => {
                if !(value.is_finite() && *value != 0.0) {
                    return bad(
                        "value",
                        value.to_string(),
                        "a finite nonzero gain (a zero weight makes the design trivial: K = 0, γ = 0)",
                    );
                }
                return Ok(());
            }
            Weight::Discrete { num, den } | Weight::Continuous { num, den, .. } => (num, den),
        };
        for (field, c) in [("num", num), ("den", den)] {
            if c.iter().any(|x| !x.is_finite()) {
                return bad(field, format!("{c:?}"), "finite coefficients");
            }
        }
        if trimmed(den).is_empty() {
            return bad(
                "den",
                format!("{den:?}"),
                "a nonzero polynomial (coefficients in descending powers, e.g. [1.0, 0.01])",
            );
        }
        if trimmed(num).is_empty() {
            return bad(
                "num",
                format!("{num:?}"),
                "a nonzero polynomial (a zero weight makes the design trivial: K = 0, γ = 0)",
            );
        }
        let (dn, dd) = (trimmed(num).len() - 1, trimmed(den).len() - 1);
        if dn > dd {
            return bad(
                "num",
                format!("{num:?}"),
                &format!(
                    "degree <= the denominator's degree {dd} (a proper weight), got degree {dn}"
                ),
            );
        }
        Ok(())
    }

    /// Realization with sample time `t` (a `Discrete` weight requires discrete `t`;
    /// a `Continuous` weight is discretized when `t` is discrete and kept otherwise).
    pub fn to_ss(&self, t: SampleTime) -> Result<StateSpace, HinfError> {
        let invalid = |reason: String| HinfError::InvalidWeight { reason };
        let tf = |num: &[f64], den: &[f64], tt: SampleTime| -> Result<StateSpace, HinfError> {
            let tf = TransferFunction::siso(num.to_vec(), den.to_vec(), tt)?;
            if !tf.is_proper() {
                return Err(invalid(format!(
                    "weight {num:?}/{den:?} is improper (numerator degree above denominator degree)"
                )));
            }
            Ok(tf.to_ss()?)
        };
        match self {
            Weight::Gain { value } => {
                if !value.is_finite() {
                    return Err(invalid(format!("gain {value} is not finite")));
                }
                Ok(StateSpace::static_gain(
                    faer::Mat::from_fn(1, 1, |_, _| *value),
                    t,
                )?)
            }
            Weight::Discrete { num, den } => match t {
                SampleTime::Discrete(_) => tf(num, den, t),
                SampleTime::Continuous => Err(HinfError::WrongTimeDomain {
                    what: "a weight given in q".into(),
                    expected: "used with a discrete plant (give a continuous weight instead)"
                        .into(),
                }),
            },
            Weight::Continuous { num, den, method } => {
                let wc = tf(num, den, SampleTime::Continuous)?;
                match t {
                    SampleTime::Continuous => Ok(wc),
                    SampleTime::Discrete(dt) => Ok(c2d(&wc, dt, *method)?),
                }
            }
        }
    }

    /// The paper's case-1 output weight `W_y(q) = (7.75q − 7.75)/(q² − 0.99q + 0.98)`
    /// (§IV.A, "H∞ Controller Design").
    pub fn paper_wy() -> Self {
        Weight::Discrete {
            num: vec![7.75, -7.75],
            den: vec![1.0, -0.99, 0.98],
        }
    }

    /// The paper's case-1 input weight `W_u(q) = 1/(q + 0.01)` (§IV.A).
    pub fn paper_wu() -> Self {
        Weight::Discrete {
            num: vec![1.0],
            den: vec![1.0, 0.01],
        }
    }
}
