//! Transmission (invariant) zeros.
//!
//! The invariant zeros are the finite `λ` where the Rosenbrock system matrix loses rank:
//! $$\operatorname{rank}\begin{bmatrix} A - \lambda I & B\\ C & D\end{bmatrix} < n + \min(p, m).$$
//! - SISO up to [`SISO_TF_STATES`] states: the roots of the numerator of the (minimal) transfer
//!   function; larger SISO systems (a discretized FE model) go through the pencil below, since
//!   the coefficients of a high-degree numerator do not determine its roots to working precision.
//! - square MIMO with `D` invertible: `eig(A − B D⁻¹ C)` exactly.
//! - square MIMO with `D` singular: finite generalized eigenvalues of the Rosenbrock pencil
//!   by QZ; an eigenvalue counts as finite when `|α| < 10¹⁰ · max(1, ‖M‖_F) · |β|`. Infinite
//!   zeros of high multiplicity perturb to `O(ε^{-1/k})` and can pass that test for `k ≥ 2`,
//!   so these results should be cross-checked by the caller.

use crate::dense::{eigenvalues, solve, to_complex};
use crate::schur::qz;
use crate::{LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64 as C64;

/// Largest SISO state dimension whose zeros are computed from the transfer function.
const SISO_TF_STATES: usize = 12;

impl StateSpace {
    /// Transmission zeros (see the module equation); non-square MIMO systems are refused.
    pub fn zeros(&self) -> Result<Vec<C64>, LtiError> {
        let (n, m, p) = (self.nstates(), self.ninputs(), self.noutputs());
        if m == 1 && p == 1 && n <= SISO_TF_STATES {
            let tf = self.to_tf()?;
            return crate::polynomial::roots(tf.num(0, 0));
        }
        if m != p {
            return Err(LtiError::Unsupported(format!(
                "transmission zeros are implemented for square systems; this one has {p} outputs and {m} inputs"
            )));
        }
        if let Ok(dinv_c) = solve(self.d.as_ref(), self.c.as_ref(), "D", "D singular") {
            let az = &self.a - &self.b * &dinv_c;
            return eigenvalues(az.as_ref(), "eig(A − B D⁻¹ C) (zeros)");
        }
        let k = n + m;
        let mut mm = Mat::<f64>::zeros(k, k);
        mm.as_mut().submatrix_mut(0, 0, n, n).copy_from(&self.a);
        mm.as_mut().submatrix_mut(0, n, n, m).copy_from(&self.b);
        mm.as_mut().submatrix_mut(n, 0, p, n).copy_from(&self.c);
        mm.as_mut().submatrix_mut(n, n, p, m).copy_from(&self.d);
        let mut nn = Mat::<f64>::zeros(k, k);
        for i in 0..n {
            nn[(i, i)] = 1.0;
        }
        let f = qz(
            to_complex(mm.as_ref()).as_ref(),
            to_complex(nn.as_ref()).as_ref(),
        )?;
        let scale = 1.0f64.max(mm.norm_l2());
        Ok(f.pairs()
            .into_iter()
            .filter(|(a, b)| a.norm() < 1e10 * scale * b.norm())
            .map(|(a, b)| a / b)
            .collect())
    }
}
