//! Discrete algebraic Riccati equation with a possibly indefinite weight `R`.
//!
//! TODO: move to lti (see the parent module: a residual-reporting fallback for `lti::dare`).
//!
//! Solves for the stabilizing solution `X = Xᵀ` of
//! $$ X = A^\top X A - (A^\top X B + L)(R + B^\top X B)^{-1}(B^\top X A + L^\top) + Q, $$
//! where `R` is symmetric and invertible but may be indefinite (H∞ synthesis needs
//! `R = D₁ᵀD₁ − diag(γ²I, 0)`). With `Â = A − B R⁻¹ Lᵀ`, `G = B R⁻¹ Bᵀ`,
//! `H = Q − L R⁻¹ Lᵀ` the equation is `X = Âᵀ X (I + G X)⁻¹ Â + H`, which the
//! structure-preserving doubling algorithm (Chu, Fan, Lin, 2005) solves without inverting
//! `Â` (our plants have singular `A`: one-sample delays):
//! $$ W = I + G_k H_k,\quad A_{k+1} = A_k W^{-1} A_k,\quad
//!    G_{k+1} = G_k + A_k W^{-1} G_k A_k^\top,\quad
//!    H_{k+1} = H_k + A_k^\top H_k W^{-1} A_k, $$
//! with `H_k → X` quadratically when the symplectic pencil has no eigenvalue on the unit
//! circle, followed by Newton (Hewer) refinement while it lowers the residual. The result
//! is accepted only if `A − B K` (the closed loop with `K = (R + BᵀXB)⁻¹(BᵀXA + Lᵀ)`) is
//! Schur stable. The backward error is *reported*, not used to reject: near γ_opt the
//! H∞ Z-equation has `‖Z‖ ~ 1/(γ − γ_opt)` and `R + BᵀZB` nearly singular, so its residual
//! cannot be evaluated accurately (measured on SB10DD's example: 1e-16 at γ = 200, 2e-5 at
//! γ = 111.3, 2e-2 at γ = 111.294 while the controller still verifies); callers verify the
//! end product (hinf checks the closed loop) instead.
#![allow(non_snake_case)]

use crate::linalg::{all_finite, eye, normf, solve, spectral_radius, sym, tr};
use faer::Mat;

/// Why a DARE had no acceptable stabilizing solution.
#[derive(Debug, Clone, PartialEq)]
pub enum DareFailure {
    /// `R` (or `R + BᵀXB`) is singular.
    SingularR,
    /// A doubling step needed `(I + G H)⁻¹` of a singular matrix.
    Breakdown { iteration: usize },
    /// No convergence within the iteration limit (eigenvalues on or very near the unit circle).
    NotConverged { iterations: usize, change: f64 },
    /// Converged, but `A − B K` has spectral radius ≥ 1.
    NotStabilizing { spectral_radius: f64 },
    /// The residual is not finite.
    Residual { relative_residual: f64 },
}

/// Stabilizing DARE solution.
#[derive(Debug, Clone)]
pub struct DareSolution {
    /// `X = Xᵀ`.
    pub x: Mat<f64>,
    /// `K = (R + BᵀXB)⁻¹(BᵀXA + Lᵀ)`; the closed loop is `A − B K`.
    pub gain: Mat<f64>,
    /// Backward error `‖residual‖_F / (‖AᵀXA‖ + ‖Mᵀ(R+BᵀXB)⁻¹M‖ + ‖Q‖ + ‖X‖)`.
    pub relative_residual: f64,
    /// Spectral radius of `A − B K` (< 1).
    pub closed_loop_spectral_radius: f64,
    /// Doubling iterations used.
    pub iterations: usize,
}

/// Right-hand side minus left-hand side of the DARE at `X`.
pub fn dare_residual(
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
    X: &Mat<f64>,
) -> Option<Mat<f64>> {
    residual_and_scale(A, B, Q, R, L, X).map(|(r, _)| r)
}

/// The residual and the sum of the Frobenius norms of the equation's terms
/// `‖AᵀXA‖ + ‖Mᵀ(R+BᵀXB)⁻¹M‖ + ‖Q‖ + ‖X‖`: the residual relative to that sum is a
/// backward error, meaningful also when the terms are large and nearly cancel.
fn residual_and_scale(
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
    X: &Mat<f64>,
) -> Option<(Mat<f64>, f64)> {
    let XA = X * A;
    let M = tr(B.as_ref()) * &XA + tr(L.as_ref());
    let Rx = R + tr(B.as_ref()) * X * B;
    let K = solve(&Rx, &M)?;
    let t1 = tr(A.as_ref()) * &XA;
    let t2 = tr(M.as_ref()) * K;
    let s = normf(&t1) + normf(&t2) + normf(Q) + normf(X);
    Some((&t1 - &t2 + Q - X, s.max(f64::MIN_POSITIVE)))
}

/// Stabilizing solution of the DARE above (see the module docs).
pub fn dare(
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
) -> Result<DareSolution, DareFailure> {
    const MAX_ITER: usize = 100;
    let n = A.nrows();
    let Rinv_Bt = solve(R, &tr(B.as_ref())).ok_or(DareFailure::SingularR)?;
    let Rinv_Lt = solve(R, &tr(L.as_ref())).ok_or(DareFailure::SingularR)?;
    let mut Ak = A - B * &Rinv_Lt;
    let mut Gk = sym(&(B * &Rinv_Bt));
    let mut Hk = sym(&(Q - L * &Rinv_Lt));
    let I = eye(n);
    let mut converged_at = None;
    let mut change = f64::INFINITY;
    for it in 0..MAX_ITER {
        let W = &I + &Gk * &Hk;
        // W⁻¹ A_k and W⁻¹ G_k share one factorization.
        let rhs = crate::linalg::hcat(&Ak, &Gk);
        let sol = solve(&W, &rhs).ok_or(DareFailure::Breakdown { iteration: it })?;
        let WiA = sol.as_ref().submatrix(0, 0, n, n).to_owned();
        let WiG = sol.as_ref().submatrix(0, n, n, n).to_owned();
        let At = tr(Ak.as_ref());
        let H_next = sym(&(&Hk + &At * &Hk * &WiA));
        let G_next = sym(&(&Gk + &Ak * &WiG * &At));
        let A_next = &Ak * &WiA;
        if !all_finite(&H_next) || !all_finite(&G_next) || !all_finite(&A_next) {
            return Err(DareFailure::Breakdown { iteration: it });
        }
        change = normf(&(&H_next - &Hk)) / normf(&H_next).max(1.0);
        Hk = H_next;
        Gk = G_next;
        Ak = A_next;
        if change <= 1e-14 || normf(&Ak) <= 1e-300 {
            converged_at = Some(it + 1);
            break;
        }
    }
    let iterations = converged_at.ok_or(DareFailure::NotConverged {
        iterations: MAX_ITER,
        change,
    })?;
    let mut X = Hk;
    let mut res_norm = residual_and_scale(A, B, Q, R, L, &X)
        .map(|(r, s)| normf(&r) / s)
        .ok_or(DareFailure::SingularR)?;
    // Newton refinement in correction form: with A_K = A − B K(X), solve the Stein
    // equation A_Kᵀ E A_K − E + Res(X) = 0 and set X ← X + E (the Fréchet derivative of
    // the residual is E ↦ A_Kᵀ E A_K − E). Correcting by E keeps the rounding of the large
    // terms out of the update, which matters when ‖X‖ is large near γ_opt.
    for _ in 0..6 {
        if res_norm <= 4.0 * f64::EPSILON {
            break;
        }
        let Rx = R + tr(B.as_ref()) * &X * B;
        let M = tr(B.as_ref()) * &X * A + tr(L.as_ref());
        let Some(K) = solve(&Rx, &M) else { break };
        let Ak = A - B * &K;
        let Some((res, _)) = residual_and_scale(A, B, Q, R, L, &X) else {
            break;
        };
        let Ok(E) = super::stein::stein(&tr(Ak.as_ref()), &sym(&res)) else {
            break;
        };
        let Xn = sym(&(&X + &E));
        let Some(rn) = residual_and_scale(A, B, Q, R, L, &Xn).map(|(r, s)| normf(&r) / s) else {
            break;
        };
        if rn.is_nan() || rn >= res_norm {
            break;
        }
        X = Xn;
        res_norm = rn;
    }
    let Rx = R + tr(B.as_ref()) * &X * B;
    let M = tr(B.as_ref()) * &X * A + tr(L.as_ref());
    let K = solve(&Rx, &M).ok_or(DareFailure::SingularR)?;
    let rho = spectral_radius(&(A - B * &K)).unwrap_or(f64::INFINITY);
    if rho.is_nan() || rho >= 1.0 {
        return Err(DareFailure::NotStabilizing {
            spectral_radius: rho,
        });
    }
    let relative_residual = res_norm;
    if !relative_residual.is_finite() {
        return Err(DareFailure::Residual { relative_residual });
    }
    Ok(DareSolution {
        x: X,
        gain: K,
        relative_residual,
        closed_loop_spectral_radius: rho,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar DARE with analytic solution: a = 2, b = 1, q = 1, r = 1, l = 0 gives
    /// x = a²x − a²x²/(1+x) + 1 ⇒ x² − 4x − 1 = 0 ⇒ x = 2 + √5 (the stabilizing root).
    #[test]
    fn scalar_dare_matches_the_analytic_root() {
        let m = |v: f64| Mat::from_fn(1, 1, |_, _| v);
        let s = dare(&m(2.0), &m(1.0), &m(1.0), &m(1.0), &m(0.0)).unwrap();
        assert!((s.x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-12);
        assert!(s.closed_loop_spectral_radius < 1.0);
    }

    /// Indefinite R: the scalar H∞ X-equation of the static-state-feedback problem
    /// x = a²x − (a x b)ᵀ (r + b x b)⁻¹ (a x b) + q with b = [1, 1], r = diag(−γ², 1).
    /// Reference: the residual of the equation itself (no closed form needed) and
    /// stability of the closed loop.
    #[test]
    fn indefinite_r_solution_satisfies_the_equation() {
        let a = Mat::from_fn(1, 1, |_, _| 0.9);
        let b = Mat::from_fn(1, 2, |_, _| 1.0);
        let q = Mat::from_fn(1, 1, |_, _| 1.0);
        let r = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => -25.0,
            (1, 1) => 1.0,
            _ => 0.0,
        });
        let l = Mat::zeros(1, 2);
        let s = dare(&a, &b, &q, &r, &l).unwrap();
        let res = dare_residual(&a, &b, &q, &r, &l, &s.x).unwrap();
        assert!(res[(0, 0)].abs() < 1e-12 * s.x[(0, 0)].abs().max(1.0));
    }
}
#[cfg(test)]
mod debug_tests {}
