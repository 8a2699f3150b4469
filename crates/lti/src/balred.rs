//! Balanced truncation of stable systems (both time domains), square-root method.
//!
//! Gramians: continuous `A W_c + W_c Aᵀ + B Bᵀ = 0`, `Aᵀ W_o + W_o A + Cᵀ C = 0`;
//! discrete `A W_c Aᵀ − W_c + B Bᵀ = 0`, `Aᵀ W_o A − W_o + Cᵀ C = 0`.
//! With factors `W_c = L_c L_cᵀ`, `W_o = L_o L_oᵀ` and the SVD `L_oᵀ L_c = U Σ Vᵀ`, the
//! Hankel singular values are `σᵢ = Σᵢᵢ` and the order-r model is
//! $$T = L_c V_r \Sigma_r^{-1/2},\quad T^{+} = \Sigma_r^{-1/2} U_r^\top L_o^\top,\quad
//!   (A_r, B_r, C_r, D_r) = (T^{+} A T,\ T^{+} B,\ C T,\ D),$$
//! balanced (both reduced Gramians equal `diag(σ₁…σ_r)`), stable, and within
//! `‖G − G_r‖∞ ≤ 2 Σ_{i>r} σᵢ` of the original.

use crate::dense::singular_values;
use crate::lyapunov::{dlyap, lyap};
use crate::{LtiError, StateSpace};
use faer::{Mat, Side};

/// Result of [`balanced_truncation`].
#[derive(Debug, Clone)]
pub struct BalancedTruncation {
    /// The reduced, balanced model of the requested order.
    pub reduced: StateSpace,
    /// All Hankel singular values of the original system, descending.
    pub hankel_singular_values: Vec<f64>,
}

/// Gramians `(W_c, W_o)` of a stable system in its own time domain.
pub fn gramians(sys: &StateSpace) -> Result<(Mat<f64>, Mat<f64>), LtiError> {
    sys.require_stable("gramians")?;
    let bbt = &sys.b * sys.b.transpose();
    let ctc = sys.c.transpose() * &sys.c;
    if sys.is_discrete() {
        Ok((
            dlyap(sys.a.as_ref(), bbt.as_ref())?,
            dlyap(sys.a.transpose(), ctc.as_ref())?,
        ))
    } else {
        Ok((
            lyap(sys.a.as_ref(), bbt.as_ref())?,
            lyap(sys.a.transpose(), ctc.as_ref())?,
        ))
    }
}

/// Symmetric PSD factor `L` with `W = L Lᵀ` (eigen-decomposition; negative rounding-level
/// eigenvalues of a semidefinite Gramian are clipped to zero, where Cholesky would fail).
fn psd_factor(w: &Mat<f64>) -> Result<Mat<f64>, LtiError> {
    let n = w.nrows();
    let e = crate::decompositions::self_adjoint_eigen(w.as_ref(), Side::Lower).map_err(|e| {
        LtiError::Decomposition {
            what: "Gramian eigen-decomposition",
            detail: format!("{e:?}"),
        }
    })?;
    let s = e.S().column_vector();
    let u = e.U();
    Ok(Mat::from_fn(n, n, |i, j| u[(i, j)] * s[j].max(0.0).sqrt()))
}

/// Hankel singular values of a stable system, descending.
pub fn hankel_singular_values(sys: &StateSpace) -> Result<Vec<f64>, LtiError> {
    let (wc, wo) = gramians(sys)?;
    let m = psd_factor(&wo)?.transpose() * psd_factor(&wc)?;
    singular_values(m.as_ref(), "SVD of L_oᵀ L_c")
}

/// Balanced truncation to `order` states.
///
/// Errors: unstable system; `order` larger than the number of states or than the number of
/// nonzero Hankel singular values (a minimal part of that order does not exist).
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<BalancedTruncation, LtiError> {
    let n = sys.nstates();
    if order > n {
        return Err(LtiError::InvalidParameter {
            name: "order",
            value: format!("{order}"),
            allowed: format!("at most the number of states, {n}"),
        });
    }
    let (wc, wo) = gramians(sys)?;
    let lc = psd_factor(&wc)?;
    let lo = psd_factor(&wo)?;
    let m = lo.transpose() * &lc;
    let svd = crate::decompositions::svd(m.as_ref()).map_err(|e| LtiError::Decomposition {
        what: "SVD of L_oᵀ L_c",
        detail: format!("{e:?}"),
    })?;
    let s = svd.S().column_vector();
    let hsv: Vec<f64> = (0..s.nrows()).map(|i| s[i]).collect();
    // σ_r must be clearly nonzero: below n·ε·σ₁ it is rounding of a non-minimal direction.
    if order > 0 && !(hsv[order - 1] > (n as f64) * f64::EPSILON * hsv[0]) {
        return Err(LtiError::InvalidParameter {
            name: "order",
            value: format!("{order}"),
            allowed: format!(
                "at most the number of nonzero Hankel singular values (σ_{order} = {:e})",
                hsv[order - 1]
            ),
        });
    }
    let (u, v) = (svd.U(), svd.V());
    let t = Mat::from_fn(n, order, |i, j| {
        (0..n).map(|k| lc[(i, k)] * v[(k, j)]).sum::<f64>() / hsv[j].sqrt()
    });
    let ti = Mat::from_fn(order, n, |i, j| {
        (0..n).map(|k| u[(k, i)] * lo[(j, k)]).sum::<f64>() / hsv[i].sqrt()
    });
    let reduced = StateSpace::new(
        &ti * &sys.a * &t,
        &ti * &sys.b,
        &sys.c * &t,
        sys.d.clone(),
        sys.sample_time,
    )?;
    Ok(BalancedTruncation {
        reduced,
        hankel_singular_values: hsv,
    })
}
