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

use crate::decompositions::PAR;
use crate::dense::{solve, symmetrize, SolveWorkspace};
use crate::riccati::Data;
use crate::LtiError;
use faer::linalg::matmul::matmul;
use faer::reborrow::ReborrowMut;
use faer::{Accum, Mat, Side};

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

const SIGN: u64 = 1 << 63;
const INFINITY_BITS: u64 = f64::INFINITY.to_bits();
const MIN_POSITIVE_BITS: u64 = f64::MIN_POSITIVE.to_bits();

/// The doubling limit `X = lim H_k` (not yet refined, not yet checked for stability).
pub(crate) fn sda(data: Data<'_>) -> Result<Mat<f64>, LtiError> {
    let Data { a, b, q, r, s } = data;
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
    // Every buffer of the loop is allocated here once: at the sizes of the H∞ γ search
    // (n ≈ 17) allocation and faer's per-call set-up cost as much as the arithmetic.
    let mut t = Mat::<f64>::zeros(n, n);
    let mut a_next = Mat::<f64>::zeros(n, n);
    let mut g_next = Mat::<f64>::zeros(n, n);
    let mut h_next = Mat::<f64>::zeros(n, n);
    // W and [A_k G_k]: W⁻¹ A_k and W⁻¹ G_k share one factorization.
    let mut lu = SolveWorkspace::new(n, 2 * n);
    let mut change = f64::INFINITY;
    for k in 0..MAX_ITERATIONS {
        // W = I + G_k H_k
        let mut w = lu.lhs_mut();
        matmul(w.rb_mut(), Accum::Replace, &gk, &hk, 1.0, PAR);
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        let mut rhs = lu.rhs_mut();
        rhs.rb_mut().submatrix_mut(0, 0, n, n).copy_from(&ak);
        // G_k is exactly symmetric: copying G_kᵀ into the row-major workspace is the
        // same and runs along contiguous memory.
        rhs.rb_mut()
            .submatrix_mut(0, n, n, n)
            .copy_from(gk.transpose());
        let breakdown = |detail: String| LtiError::NoStabilizingSolution {
            equation: EQ,
            reason: format!("doubling breakdown at step {k}: {detail}"),
        };
        let wi = lu
            .solve("I + G_k H_k", "the doubling step is undefined")
            .map_err(|e| breakdown(e.to_string()))?;
        let wi_a = wi.submatrix(0, 0, n, n);
        let wi_g = wi.submatrix(0, n, n, n);
        // H_{k+1} = H_k + (A_kᵀ H_k) W⁻¹A_k, with A_kᵀ H_k formed as (H_k A_k)ᵀ (H_k is
        // exactly symmetric): faer's kernels are slower with a transposed left factor.
        matmul(
            t.as_mut().transpose_mut(),
            Accum::Replace,
            &hk,
            &ak,
            1.0,
            PAR,
        );
        // h_next, g_next: the increments; H_k, G_k are added in the symmetrization below
        matmul(h_next.as_mut(), Accum::Replace, &t, wi_a, 1.0, PAR);
        // G_{k+1} = G_k + (A_k W⁻¹G_k) A_kᵀ
        matmul(t.as_mut(), Accum::Replace, &ak, wi_g, 1.0, PAR);
        matmul(
            g_next.as_mut(),
            Accum::Replace,
            &t,
            ak.transpose(),
            1.0,
            PAR,
        );
        // A_{k+1} = A_k W⁻¹A_k
        matmul(a_next.as_mut(), Accum::Replace, &ak, wi_a, 1.0, PAR);
        // Add H_k and G_k, symmetrize, test finiteness and accumulate the squared
        // Frobenius norms in one pass: `H_{k+1} = ((H_k + ΔH) + (H_k + ΔH)ᵀ)/2` as
        // before, with `H_k = H_kᵀ` exactly. Squared norms: faer's overflow-safe
        // `norm_l2` (scaled pairwise sums) was ~15% of an H∞ γ search. Overflow of the
        // squares (entries ~1e154) only turns `change` into NaN or ∞, i.e. no convergence.
        let mut finite = true;
        let (mut d2, mut h2) = (0.0f64, 0.0f64);
        for j in 0..n {
            for i in j..n {
                let (h0, g0) = (hk[(i, j)], gk[(i, j)]);
                let h = 0.5 * ((h0 + h_next[(i, j)]) + (h0 + h_next[(j, i)]));
                let g = 0.5 * ((g0 + g_next[(i, j)]) + (g0 + g_next[(j, i)]));
                h_next[(i, j)] = h;
                h_next[(j, i)] = h;
                g_next[(i, j)] = g;
                g_next[(j, i)] = g;
                finite &= h.is_finite() & g.is_finite();
                let wgt = if i == j { 1.0 } else { 2.0 };
                let d = h - h0;
                d2 += wgt * d * d;
                h2 += wgt * h * h;
            }
        }
        // A_{k+1}: finite, and is any |entry| above the smallest normal number (the stop
        // `‖A_{k+1}‖_max ≤ MIN_POSITIVE`)? Decided on the bit patterns of |a|, which
        // order as the values: integer reductions vectorize, NaN-aware `f64::max` does not.
        let (mut nonfinite, mut above) = (false, false);
        for j in 0..n {
            for v in a_next.col_as_slice(j) {
                let bits = v.to_bits() & !SIGN;
                nonfinite |= bits >= INFINITY_BITS;
                above |= bits > MIN_POSITIVE_BITS;
            }
        }
        finite &= !nonfinite;
        if !finite {
            return Err(breakdown("an iterate is not finite".into()));
        }
        change = (d2 / h2.max(f64::MIN_POSITIVE)).sqrt();
        std::mem::swap(&mut hk, &mut h_next);
        std::mem::swap(&mut gk, &mut g_next);
        std::mem::swap(&mut ak, &mut a_next);
        if change <= TOL || !above {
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
    let ev =
        crate::decompositions::self_adjoint_eigenvalues(x.as_ref(), Side::Lower).map_err(|e| {
            LtiError::Decomposition {
                what: "eigenvalues of the doubling DARE solution",
                detail: format!("{e:?}"),
            }
        })?;
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v * v), hi.max(v * v))
    });
    Ok(((1.0 + lo) / (1.0 + hi)).sqrt())
}
