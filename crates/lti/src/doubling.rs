//! Structure-preserving doubling algorithm (SDA) for the DARE with invertible, possibly
//! indefinite `R` ([`crate::RiccatiMethod::Doubling`]).
//!
//! With `Â = A − B R⁻¹ Sᵀ`, `G = B R⁻¹ Bᵀ`, `H = Q − S R⁻¹ Sᵀ` the DARE of [`crate::dare`]
//! reads `X = Âᵀ X (I + G X)⁻¹ Â + H`. The doubling iteration (Chu, Fan, Lin, *Linear
//! Algebra Appl.* 396, 2005)
//! $$ W_k = I + G_k H_k,\quad A_{k+1} = A_k W_k^{-1} A_k,\quad
//!    G_{k+1} = G_k + A_k W_k^{-1} G_k A_k^\top,\quad
//!    H_{k+1} = H_k + A_k^\top H_k W_k^{-1} A_k, $$
//! started from `(Â, G, H)`, squares the symplectic pencil's eigenvalues at every step, so
//! `H_k → X` quadratically when no eigenvalue lies on the unit circle (`A_k → 0`). No
//! inverse of `A` is formed (singular `A` of delayed ARX models is fine), but `R` must be
//! invertible: singular `R` (the `D₁₂ = 0` LQR case) needs [`crate::RiccatiMethod::Qz`].
//!
//! On the small dense H∞ problems the iteration costs a handful of `n × n` LU solves and
//! products instead of the ordered complex QZ of a `2n × 2n` pencil, hence its use as the
//! first try of [`crate::RiccatiMethod::Auto`]. The caller ([`crate::dare_with`]) refines
//! the result by Newton's method and checks stability and the residual exactly as for QZ.

use crate::dense::{solve, symmetrize};
use crate::LtiError;
use faer::{Mat, MatRef, Side};

/// Doubling steps before giving up. Convergence is quadratic with rate `ρ(A − BK)²ᵏ`: with
/// `ρ = 1 − δ`, `ρ^(2^k) < ε` once `2^k δ > ln(1/ε) ≈ 36`, so 50 steps only fail when the
/// closed-loop spectral radius is within `36 · 2⁻⁵⁰ ≈ 3e-14` of 1, i.e. for eigenvalues on
/// the unit circle to working precision. (100 steps, the former limit, cost an H∞ γ search
/// twice as much at every infeasible γ for no case that converges between 50 and 100.)
const MAX_ITERATIONS: usize = 50;

/// Stop when `‖H_{k+1} − H_k‖_F ≤ TOL · ‖H_{k+1}‖_F`: the update then is below the rounding
/// of `H_k` itself (Newton refinement takes the remaining few ulps). The test is relative
/// to `‖H‖` alone (not `max(‖H‖, 1)`): weighted plants can have `‖X‖ ~ 1e-3`, where an
/// absolute floor stops the iteration early at a non-stabilizing iterate.
const TOL: f64 = 1e-14;

const EQ: &str = "DARE";

/// The doubling limit `X = lim H_k` (not yet refined, not yet checked for stability).
pub(crate) fn sda(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    let m = b.ncols();
    // R⁻¹ [Bᵀ Sᵀ] in one factorization.
    let mut bs_t = Mat::<f64>::zeros(m, 2 * n);
    bs_t.as_mut()
        .submatrix_mut(0, 0, m, n)
        .copy_from(b.transpose());
    bs_t.as_mut()
        .submatrix_mut(0, n, m, n)
        .copy_from(s.transpose());
    let rinv = solve(
        r,
        bs_t.as_ref(),
        "R",
        "the doubling DARE solver needs an invertible R (use RiccatiMethod::Qz for singular R)",
    )?;
    let rinv_bt = rinv.as_ref().submatrix(0, 0, m, n);
    let rinv_st = rinv.as_ref().submatrix(0, n, m, n);
    let mut ak = a - b * rinv_st;
    let mut gk = symmetrize(&(b * rinv_bt));
    let mut hk = symmetrize(&(q - s * rinv_st));
    let identity = Mat::<f64>::identity(n, n);
    let mut change = f64::INFINITY;
    for k in 0..MAX_ITERATIONS {
        let w = &identity + &gk * &hk;
        // W⁻¹ A_k and W⁻¹ G_k share one factorization.
        let mut rhs = Mat::<f64>::zeros(n, 2 * n);
        rhs.as_mut().submatrix_mut(0, 0, n, n).copy_from(&ak);
        rhs.as_mut().submatrix_mut(0, n, n, n).copy_from(&gk);
        let breakdown = |detail: String| LtiError::NoStabilizingSolution {
            equation: EQ,
            reason: format!("doubling breakdown at step {k}: {detail}"),
        };
        let wi = solve(
            w.as_ref(),
            rhs.as_ref(),
            "I + G_k H_k",
            "the doubling step is undefined",
        )
        .map_err(|e| breakdown(e.to_string()))?;
        let wi_a = wi.as_ref().submatrix(0, 0, n, n);
        let wi_g = wi.as_ref().submatrix(0, n, n, n);
        let h_next = symmetrize(&(&hk + ak.transpose() * &hk * wi_a));
        let g_next = symmetrize(&(&gk + &ak * wi_g * ak.transpose()));
        let a_next = &ak * wi_a;
        if !(h_next.is_all_finite() && g_next.is_all_finite() && a_next.is_all_finite()) {
            return Err(breakdown("an iterate is not finite".into()));
        }
        // Squared Frobenius norms: faer's overflow-safe `norm_l2` (scaled pairwise sums)
        // was ~15% of an H∞ γ search, called three times per step. Overflow of the
        // squares (entries ~1e154) only turns `change` into NaN or ∞, i.e. no convergence.
        change = ((&h_next - &hk).squared_norm_l2()
            / h_next.squared_norm_l2().max(f64::MIN_POSITIVE))
        .sqrt();
        hk = h_next;
        gk = g_next;
        ak = a_next;
        if change <= TOL || ak.norm_max() <= f64::MIN_POSITIVE {
            return Ok(hk);
        }
    }
    Err(LtiError::NoConvergence {
        algorithm: "structure-preserving doubling (DARE)",
        iterations: MAX_ITERATIONS,
        detail: format!(
            "last relative change of H_k {change:e} > {TOL:e}: symplectic eigenvalues on or \
             very near the unit circle"
        ),
    })
}

/// Reciprocal condition number of the graph basis `[I; X]` of the stable subspace, the
/// quantity [`crate::RiccatiSolution::rcond`] reports for QZ: any orthonormal basis is
/// `[I; X](I + X²)^{-1/2} V` with `V` unitary, so the singular values of its top block are
/// `1/√(1 + xᵢ²)` over the eigenvalues `xᵢ` of the symmetric `X`, and
/// `σ_min/σ_max = √(1 + min xᵢ²) / √(1 + max xᵢ²)`.
pub(crate) fn graph_rcond(x: &Mat<f64>) -> Result<f64, LtiError> {
    if x.nrows() == 0 {
        return Ok(1.0);
    }
    let ev = x
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| LtiError::Decomposition {
            what: "eigenvalues of the doubling DARE solution",
            detail: format!("{e:?}"),
        })?;
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v * v), hi.max(v * v))
    });
    Ok(((1.0 + lo) / (1.0 + hi)).sqrt())
}
