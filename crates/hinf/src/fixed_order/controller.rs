//! The controller's parameters: one matrix
//! $$ \hat K = \begin{bmatrix} D_K & C_K \\ B_K & A_K \end{bmatrix}
//!    \in \mathbb{R}^{(n_u + k) \times (n_y + k)} $$
//! for `u = K y`, `x_K⁺ = A_K x_K + B_K y`, `u = C_K x_K + D_K y` (order `k ≥ 0`; `k = 0` is
//! static output feedback `u = D_K y`). The closed loop is affine in `K̂`
//! ([`super::closed_loop`]), which makes every derivative a rank-one product.
//!
//! The realization is not unique (`A_K ↦ T A_K T⁻¹`…); the optimizer works in the
//! coordinates of its start, which [`super::starts`] balances, so that the entries of `K̂`
//! have comparable sizes (a well-conditioned start for BFGS, as HIFOO's normalization).
//!
//! **Feedthrough `D₂₂`.** With `ỹ = y − D₂₂ u` the plant's loop has no direct term, and
//! `u = K y` is `u = K̃ ỹ` with `K̃ = K (I − D₂₂ K)⁻¹`. The parameters describe `K̃`;
//! [`shift_feedthrough`] maps between the two (`sign = +1`: `K̃ → K`).
#![allow(non_snake_case)]

use crate::linalg::{eye, scale, solve};
use crate::HinfError;
use faer::Mat;
use lti::{SampleTime, StateSpace};

/// Sizes of `K̂`: `ncon` controls, `nmeas` measurements, `order` states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape {
    pub order: usize,
    pub nmeas: usize,
    pub ncon: usize,
}

impl Shape {
    /// Rows of `K̂`.
    pub fn rows(&self) -> usize {
        self.ncon + self.order
    }
    /// Columns of `K̂`.
    pub fn cols(&self) -> usize {
        self.nmeas + self.order
    }
    /// Number of free parameters `(n_u + k)(n_y + k)`.
    pub fn len(&self) -> usize {
        self.rows() * self.cols()
    }
    /// True for a controller with no parameter (never: `n_u, n_y ≥ 1`).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `K̂` from the parameter vector (row-major).
    pub fn khat(&self, x: &[f64]) -> Mat<f64> {
        let c = self.cols();
        Mat::from_fn(self.rows(), c, |i, j| x[i * c + j])
    }

    /// The parameter vector (row-major) of a controller of this shape.
    pub fn params(&self, k: &StateSpace) -> Vec<f64> {
        let (nu, ny) = (self.ncon, self.nmeas);
        let mut x = Vec::with_capacity(self.len());
        for i in 0..self.rows() {
            for j in 0..self.cols() {
                x.push(match (i < nu, j < ny) {
                    (true, true) => k.d[(i, j)],
                    (true, false) => k.c[(i, j - ny)],
                    (false, true) => k.b[(i - nu, j)],
                    (false, false) => k.a[(i - nu, j - ny)],
                });
            }
        }
        x
    }

    /// The controller of the parameter vector `x`.
    pub fn controller(&self, x: &[f64], t: SampleTime) -> Result<StateSpace, HinfError> {
        let (nu, ny, k) = (self.ncon, self.nmeas, self.order);
        let c = self.cols();
        let at = |i: usize, j: usize| x[i * c + j];
        Ok(StateSpace::new(
            Mat::from_fn(k, k, |i, j| at(nu + i, ny + j)),
            Mat::from_fn(k, ny, |i, j| at(nu + i, j)),
            Mat::from_fn(nu, k, |i, j| at(i, ny + j)),
            Mat::from_fn(nu, ny, at),
            t,
        )?)
    }
}

/// `K (I + sign·D₂₂ K)⁻¹` as a state space: `sign = +1` maps the optimized `K̃` (loop without
/// `D₂₂`) to the controller `K` of the plant, `sign = −1` the other way. With
/// `E = (I + s D_K D₂₂)⁻¹`: `A = A_K − s B_K D₂₂ E C_K`, `B = B_K (I − s D₂₂ E D_K)`,
/// `C = E C_K`, `D = E D_K`.
///
/// Errors: [`HinfError::IllPosedLoop`] when `I + s D_K D₂₂` is singular.
pub fn shift_feedthrough(
    k: &StateSpace,
    d22: &Mat<f64>,
    sign: f64,
) -> Result<StateSpace, HinfError> {
    if d22.norm_max() == 0.0 {
        return Ok(k.clone());
    }
    let nu = k.noutputs();
    let m = &eye(nu) + &scale(&(&k.d * d22), sign);
    let e = solve(&m, &eye(nu)).ok_or(HinfError::IllPosedLoop)?;
    let ec = &e * &k.c;
    let ed = &e * &k.d;
    let a = &k.a - &scale(&(&k.b * d22 * &ec), sign);
    let b = &k.b - &scale(&(&k.b * d22 * &ed), sign);
    Ok(StateSpace::new(a, b, ec, ed, k.sample_time)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the definition — parameters → controller → parameters is the identity, and
    // shifting by +D₂₂ then −D₂₂ restores the controller (to rounding, 1e-13).
    #[test]
    fn parameters_round_trip_and_shift_inverts() {
        let s = Shape {
            order: 2,
            nmeas: 1,
            ncon: 2,
        };
        let x: Vec<f64> = (0..s.len()).map(|i| 0.1 * i as f64 - 0.4).collect();
        let k = s.controller(&x, SampleTime::Discrete(0.1)).unwrap();
        assert_eq!(s.params(&k), x);
        let d22 = Mat::from_fn(1, 2, |_, j| 0.3 + j as f64);
        let back =
            shift_feedthrough(&shift_feedthrough(&k, &d22, 1.0).unwrap(), &d22, -1.0).unwrap();
        for (p, q) in s.params(&back).iter().zip(&x) {
            assert!((p - q).abs() <= 1e-13, "{p} vs {q}");
        }
    }
}
