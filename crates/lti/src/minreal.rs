//! Minimal realization by orthogonal projection onto the controllable, then the observable,
//! subspace.
//!
//! The controllable subspace `𝒦 = span[B, AB, A²B, …]` is built one Krylov block at a time
//! with full re-orthogonalization; each new block's rank is decided by its singular values
//! (`σ > tol · ‖B‖_F` for the first block, `σ > tol · ‖A‖_F` for the later ones, in balanced
//! coordinates), which is the orthogonal staircase reduction in exact arithmetic. With an orthonormal basis `V` of `𝒦` the controllable part is
//! `(Vᵀ A V, Vᵀ B, C V, D)`; applying the same to the dual `(Aᵀ, Cᵀ)` removes the
//! unobservable part. Transfer function and sample time are unchanged.

use crate::{LtiError, StateSpace};
use faer::prelude::*;
use faer::Mat;

/// Orthonormal basis (n × r) of the controllable subspace of `(a, b)`.
fn controllable_basis(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    tol: f64,
) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    // Rank thresholds relative to the natural size of each block: ‖B‖ for the first block
    // (so a rescaled input changes nothing) and ‖A‖ for the later ones, which are A times an
    // orthonormal basis.
    let mut scale = b.norm_l2();
    let mut basis: Vec<Col<f64>> = Vec::new();
    let mut block = b.to_owned();
    while basis.len() < n && block.ncols() > 0 {
        // Orthogonalize the block against the basis, twice (classical Gram–Schmidt is only
        // stable with re-orthogonalization).
        for _ in 0..2 {
            for v in &basis {
                let coeffs = v.transpose() * &block;
                for j in 0..block.ncols() {
                    let c = coeffs[j];
                    for i in 0..n {
                        block[(i, j)] -= c * v[i];
                    }
                }
            }
        }
        let svd = crate::decompositions::thin_svd(block.as_ref()).map_err(|e| {
            LtiError::Decomposition {
                what: "minimal realization (SVD of a Krylov block)",
                detail: format!("{e:?}"),
            }
        })?;
        let s = svd.S().column_vector();
        let u = svd.U();
        let mut added = Vec::new();
        for k in 0..s.nrows() {
            if s[k] > tol * scale && basis.len() + added.len() < n {
                added.push(u.col(k).to_owned());
            }
        }
        if added.is_empty() {
            break;
        }
        let next = Mat::from_fn(n, added.len(), |i, j| added[j][i]);
        block = a * &next;
        basis.extend(added);
        scale = a.norm_l2();
    }
    Ok(Mat::from_fn(n, basis.len(), |i, j| basis[j][i]))
}

impl StateSpace {
    /// Minimal realization: remove uncontrollable and unobservable states.
    ///
    /// `tol` is the relative rank tolerance of the Krylov blocks (`None`: `1e-10`, about
    /// 10⁶ ulps, which keeps modes that are weakly but genuinely controllable in
    /// well-scaled models and drops exact cancellations up to rounding).
    pub fn minreal(&self, tol: Option<f64>) -> Result<StateSpace, LtiError> {
        let tol = tol.unwrap_or(1e-10);
        if !(tol.is_finite() && tol > 0.0) {
            return Err(LtiError::InvalidParameter {
                name: "tol",
                value: format!("{tol}"),
                allowed: "finite and > 0".into(),
            });
        }
        // Work in balanced coordinates (an exact similarity), so badly scaled physical
        // states do not masquerade as rank deficiency.
        let (a, dd) = crate::balance::balance(self.a.as_ref());
        let n = self.nstates();
        let b = Mat::from_fn(n, self.ninputs(), |i, j| self.b[(i, j)] / dd[i]);
        let c = Mat::from_fn(self.noutputs(), n, |i, j| self.c[(i, j)] * dd[j]);
        let vc = controllable_basis(a.as_ref(), b.as_ref(), tol)?;
        let ac = vc.transpose() * &a * &vc;
        let bc = vc.transpose() * &b;
        let cc = &c * &vc;
        let vo = controllable_basis(ac.transpose(), cc.transpose(), tol)?;
        let am = vo.transpose() * &ac * &vo;
        let bm = vo.transpose() * &bc;
        let cm = &cc * &vo;
        StateSpace::new(am, bm, cm, self.d.clone(), self.sample_time)
    }
}

#[cfg(test)]
mod tests {
    use crate::{SampleTime, StateSpace};

    // Reference: a state that is neither driven by B nor seen by C (analytic: the minimal
    // order is 1, the remaining pole −1).
    #[test]
    fn drops_uncontrollable_and_unobservable_states() {
        let sys = StateSpace::new(
            faer::mat![[-1.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, -3.0]],
            faer::mat![[1.0], [0.0], [1.0]],
            faer::mat![[1.0, 1.0, 0.0]],
            faer::mat![[0.0]],
            SampleTime::Continuous,
        )
        .unwrap();
        let m = sys.minreal(None).unwrap();
        assert_eq!(m.nstates(), 1);
        assert!((m.a[(0, 0)] + 1.0).abs() < 1e-14);
    }

    // Reference: a minimal system is left alone whatever its scaling — the ZOH model of a
    // lightly damped mode (A ≈ I, B ~ 1e-7…1e-3) and the same system with B scaled by 1e-9
    // both stay at two states.
    #[test]
    fn badly_scaled_minimal_systems_are_kept() {
        let sys = StateSpace::new(
            faer::mat![[0.0, 1.0], [-250000.0, -10.0]],
            faer::mat![[0.0], [1.0]],
            faer::mat![[1.0, 0.0]],
            faer::mat![[0.0]],
            SampleTime::Continuous,
        )
        .unwrap();
        let d = crate::c2d(&sys, 1e-3, crate::Discretization::Zoh).unwrap();
        assert_eq!(d.minreal(None).unwrap().nstates(), 2);
        let tiny = StateSpace {
            b: &d.b * faer::Scale(1e-9),
            ..d.clone()
        };
        assert_eq!(tiny.minreal(None).unwrap().nstates(), 2);
    }
}
