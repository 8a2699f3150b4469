//! An identified ARX model: the paper's difference equation and its transfer function.
//!
//! $$ y_{k+n} = \sum_{i=0}^{n-1} a_i\, y_{k+i} + \sum_{i=0}^{n-1+f} b_i\, u_{k+i-d}, $$
//! with input delay `d` and feedthrough flag `f ∈ {0, 1}` (the paper: `d = 0`, `f = 0`), i.e.
//! $$ G(q) = \frac{\sum_i b_i q^i}{q^d \left(q^n - \sum_{i=0}^{n-1} a_i q^i\right)}, $$
//! a proper rational function in the forward shift `q` of degree `n + d`. (The paper prints the
//! denominator as `q^n − a_{n−1} q^{n−1} + … a_0`; the signs follow from its difference
//! equation, which is what is identified.)

use crate::poles::{denominator_roots, DiscretePole};
use crate::regressor::ArxStructure;
use crate::SysidError;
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

    /// Poles: the roots of [`ArxModel::den`], sorted by decreasing radius.
    pub fn poles(&self) -> Result<Vec<DiscretePole>, SysidError> {
        let mut poles = denominator_roots(&self.a, self.dt, self.order())?;
        poles.extend(std::iter::repeat_n(
            DiscretePole::new(0.0, 0.0, self.dt),
            self.delay,
        ));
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
            let k = t - n; // the paper's k: y_{k+n} is predicted
            let past = if free_run { &out[..] } else { y };
            let mut v = 0.0;
            for (i, &a) in self.a.iter().enumerate() {
                v += a * past[k + i];
            }
            for (i, &b) in self.b.iter().enumerate() {
                v += b * u[k + i - d];
            }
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
