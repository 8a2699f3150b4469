//! An identified ARX model: the paper's difference equation and its transfer function.
//!
//! $$ y_{k+n} = \sum_{i=0}^{n-1} a_i y_{k+i} + \sum_{i=0}^{n-1+f} b_i u_{k+i-d}, $$
//! with input delay `d` and feedthrough flag `f ∈ {0, 1}` (the paper: `d = 0`, `f = 0`), i.e.
//! $$ G(q) = \frac{\sum_i b_i q^i}{q^d \left(q^n - \sum_{i=0}^{n-1} a_i q^i\right)}, $$
//! a proper rational function in the forward shift `q` of degree `n + d`. (The paper prints the
//! denominator as `q^n − a_{n−1} q^{n−1} + … a_0`; the signs follow from its difference
//! equation, which is what is identified.)

use crate::poles::DiscretePole;
use crate::regressor::ArxStructure;
use crate::SysidError;
use lti::{SampleTime, StateSpace, TransferFunction};
use serde::{Deserialize, Serialize};

/// An ARX model with coefficients indexed as in the paper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArxModel {
    /// `a[i] = a_i`, `i = 0 … n−1` (coefficient of `y_{k+i}`).
    pub a: Vec<f64>,
    /// `b[i] = b_i`, `i = 0 … n−1` (coefficient of `u_{k+i−d}`), plus `b_n` with feedthrough.
    pub b: Vec<f64>,
    /// Extra input delay `d` in samples.
    pub delay: usize,
    /// Sample time `T_s` in seconds.
    pub dt: f64,
}

impl ArxModel {
    /// Order `n`.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// `true` if the model has the direct term `b_n u_{k+n}`.
    pub fn feedthrough(&self) -> bool {
        self.b.len() > self.a.len()
    }

    /// The structure (order, delay, feedthrough).
    pub fn structure(&self) -> ArxStructure {
        ArxStructure {
            order: self.order(),
            delay: self.delay,
            feedthrough: self.feedthrough(),
        }
    }

    /// The paper's parameter vector `θ = [a_{n−1} … a_0, b_{n−1} … b_0]ᵀ` (eq. IOModel),
    /// with `b_n` first among the `b`'s when the model has feedthrough.
    pub fn theta(&self) -> Vec<f64> {
        self.a
            .iter()
            .rev()
            .chain(self.b.iter().rev())
            .copied()
            .collect()
    }

    /// Denominator `q^d (q^n − a_{n−1} q^{n−1} − … − a_0)`, descending powers of `q`,
    /// length `n + d + 1`, monic.
    pub fn den(&self) -> Vec<f64> {
        let mut den = Vec::with_capacity(self.order() + self.delay + 1);
        den.push(1.0);
        den.extend(self.a.iter().rev().map(|a| -a));
        den.extend(std::iter::repeat_n(0.0, self.delay));
        den
    }

    /// Numerator `Σ b_i q^i`, descending powers of `q`, same length as [`ArxModel::den`]
    /// (leading zero when strictly proper).
    pub fn num(&self) -> Vec<f64> {
        let len = self.order() + self.delay + 1;
        let mut num = vec![0.0; len];
        // b_i multiplies q^i, which sits at index len − 1 − i of the descending vector.
        for (i, &b) in self.b.iter().enumerate() {
            num[len - 1 - i] = b;
        }
        num
    }

    /// `G(q) = num / den` as an `lti` transfer function with `SampleTime::Discrete(dt)`.
    pub fn to_transfer_function(&self) -> Result<TransferFunction, SysidError> {
        Ok(TransferFunction::siso(
            self.num(),
            self.den(),
            SampleTime::Discrete(self.dt),
        )?)
    }

    /// A minimal state-space realization of `G(q)` (lti's `to_ss`), sample time `dt`.
    pub fn to_state_space(&self) -> Result<StateSpace, SysidError> {
        Ok(self.to_transfer_function()?.to_ss()?)
    }

    /// Poles: the roots of [`ArxModel::den`], sorted by decreasing radius: lti's roots
    /// (companion-matrix eigenvalues) of `q^n − Σ a_i q^i`, plus `d` exact zeros for an input
    /// delay (an eigensolver would return a `d`-fold root at 0 perturbed by ~ε^{1/d}).
    pub fn poles(&self) -> Result<Vec<DiscretePole>, SysidError> {
        let mut den = self.den();
        den.truncate(self.order() + 1);
        let core = TransferFunction::siso(vec![1.0], den, SampleTime::Discrete(self.dt))?;
        let mut poles: Vec<DiscretePole> = core
            .poles()?
            .iter()
            .map(|z| DiscretePole::new(z.re, z.im, self.dt))
            .chain(std::iter::repeat_n(
                DiscretePole::new(0.0, 0.0, self.dt),
                self.delay,
            ))
            .collect();
        poles.sort_by(|x, y| y.radius.total_cmp(&x.radius));
        Ok(poles)
    }

    /// One-step-ahead prediction `ŷ_t = φ_t θ` from measured data, for `t ≥ n + d`
    /// (entries before that are copied from `y`).
    pub fn predict(&self, u: &[f64], y: &[f64]) -> Vec<f64> {
        self.recurse(u, y, false)
    }

    /// Free-run simulation: the model driven by `u` alone, its own past outputs fed back,
    /// started from the measured `y_0 … y_{n+d−1}` (entries before `n + d` are copied from `y`).
    pub fn simulate(&self, u: &[f64], y: &[f64]) -> Vec<f64> {
        self.recurse(u, y, true)
    }

    fn recurse(&self, u: &[f64], y: &[f64], free_run: bool) -> Vec<f64> {
        let (n, d) = (self.order(), self.delay);
        let t0 = (n + d).min(y.len());
        let mut out: Vec<f64> = y[..t0].to_vec();
        out.reserve(y.len() - t0);
        for t in t0..y.len() {
            let k = t - n; // the paper's k: y_{k+n} is predicted from y_k… and u_{k−d}…
            let past = if free_run { &out[k..t] } else { &y[k..t] };
            let inputs = &u[k - d..k - d + self.b.len()];
            let v: f64 = self.a.iter().zip(past).map(|(a, y)| a * y).sum::<f64>()
                + self.b.iter().zip(inputs).map(|(b, u)| b * u).sum::<f64>();
            out.push(v);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfer_function_coefficients() {
        // Reference: paper's TF with n = 2: (b_1 q + b_0) / (q² − a_1 q − a_0), then q^{-1}
        // for delay 1 ⇒ den q³ − a_1 q² − a_0 q, num 0 q³ + 0 q² + b_1 q + b_0.
        let m = ArxModel {
            a: vec![0.2, 0.5],
            b: vec![3.0, 4.0],
            delay: 1,
            dt: 0.1,
        };
        assert_eq!(m.den(), vec![1.0, -0.5, -0.2, 0.0]);
        assert_eq!(m.num(), vec![0.0, 0.0, 4.0, 3.0]);
        assert_eq!(m.theta(), vec![0.5, 0.2, 4.0, 3.0]);
        let ff = ArxModel {
            b: vec![3.0, 4.0, 5.0],
            delay: 0,
            ..m.clone()
        };
        assert_eq!(ff.num(), vec![5.0, 4.0, 3.0]);
        assert!(ff.feedthrough());
        assert_eq!(m.poles().unwrap().len(), 3);
    }

    #[test]
    fn poles_of_a_known_denominator() {
        // Reference: (q − 0.5)(q² − 2·0.9 cos(0.3) q + 0.81) expanded by hand, i.e.
        // q³ − (0.5 + 1.8c) q² + (0.81 + 0.9c) q − 0.405: poles 0.5 and 0.9 e^{±0.3i}.
        // Companion eigenvalues of a well-separated cubic: accurate to a few ε.
        let c = 0.3_f64.cos();
        let m = ArxModel {
            a: vec![0.405, -(0.81 + 0.9 * c), 0.5 + 1.8 * c],
            b: vec![1.0, 0.0, 0.0],
            delay: 2,
            dt: 0.01,
        };
        let poles = m.poles().unwrap();
        assert_eq!(poles.len(), 5);
        assert!((poles[0].radius - 0.9).abs() < 1e-13);
        assert!((poles[1].radius - 0.9).abs() < 1e-13);
        assert!((poles[2].re - 0.5).abs() < 1e-13);
        assert!(
            poles[3].radius == 0.0 && poles[4].radius == 0.0,
            "delay poles at 0"
        );
        // arg z = 0.3 rad, ln|z| = ln 0.9: natural frequency |ln z| / (2π T_s).
        let expected = (0.9_f64.ln()).hypot(0.3) / (2.0 * std::f64::consts::PI * 0.01);
        assert!((poles[0].natural_frequency_hz.unwrap() - expected).abs() < 1e-10 * expected);
    }

    #[test]
    fn state_space_reproduces_the_difference_equation() {
        // Reference: the difference equation itself (ArxModel::simulate from rest) against
        // lti::lsim of the realization, for a strictly proper, a delayed and a feedthrough model.
        // The input is zero for the first 4 ≥ n + d samples, so the recursion's initial
        // conditions y_0 … y_{n+d−1} = 0 are those of the system at rest.
        let u: Vec<f64> = (0..60)
            .map(|k| {
                if k < 4 {
                    0.0
                } else {
                    ((k * 7) % 5) as f64 - 2.0
                }
            })
            .collect();
        for (b, delay) in [
            (vec![0.3, 1.0], 0),
            (vec![0.3, 1.0], 2),
            (vec![0.3, 1.0, -0.4], 1),
        ] {
            let m = ArxModel {
                a: vec![-0.6, 1.2],
                b,
                delay,
                dt: 5e-3,
            };
            let ss = m.to_state_space().unwrap();
            assert_eq!(ss.sample_time, SampleTime::Discrete(5e-3));
            assert_eq!(ss.nstates(), 2 + delay);
            let um = faer::Mat::from_fn(u.len(), 1, |i, _| u[i]);
            let sim = lti::lsim(&ss, um.as_ref(), None).unwrap();
            let reference = m.simulate(&u, &vec![0.0; u.len()]);
            for (k, r) in reference.iter().enumerate() {
                // Both are a few flops per step on O(1) numbers: rounding ~1e-15 · growth.
                assert!(
                    (sim.y[(k, 0)] - r).abs() < 1e-12,
                    "k = {k}: {} vs {r}",
                    sim.y[(k, 0)]
                );
            }
        }
    }

    #[test]
    fn simulation_is_the_difference_equation() {
        // Reference: y_{k+1} = 0.5 y_k + u_k from y_0 = 1 with u = 1, by hand: 1, 1.5, 1.75, 1.875.
        let m = ArxModel {
            a: vec![0.5],
            b: vec![1.0],
            delay: 0,
            dt: 1.0,
        };
        let y = m.simulate(&[1.0; 4], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(y, vec![1.0, 1.5, 1.75, 1.875]);
        // One-step prediction uses the measured past instead.
        let p = m.predict(&[1.0; 4], &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(p, vec![1.0, 1.5, 1.0, 1.0]);
    }
}
