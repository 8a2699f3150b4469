//! Discrete-time algebraic Riccati equation (DARE), including indefinite `R`.
//!
//! $$X = A^\top X A - (A^\top X B + S)(R + B^\top X B)^{-1}(B^\top X A + S^\top) + Q,$$
//! stabilizing solution: `A − B K` Schur stable with `K = (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)`.
//!
//! Extended symplectic pencil (variables `x_k, λ_k, u_k`; see [`crate::riccati`]):
//! $$M = \begin{bmatrix} A & 0 & B\\ -Q & I & -S\\ S^\top & 0 & R\end{bmatrix},\qquad
//!   L = \begin{bmatrix} I & 0 & 0\\ 0 & A^\top & 0\\ 0 & -B^\top & 0\end{bmatrix},$$
//! stable eigenvalues `|λ| < 1`. Newton (Hewer) refinement: with `A_k = A − B K(X_k)`,
//! solve the Stein equation `A_kᵀ E A_k − E + Res(X_k) = 0` and set `X_{k+1} = X_k + E`
//! (the Fréchet derivative of `Res` at `X` is `E ↦ A_kᵀ E A_k − E`).

use crate::dense::{eigenvalues, solve, symmetrize};
use crate::lyapunov::dlyap;
use crate::riccati::{
    check_data, pencil_solution, scale_problem, symplectic_pencil, unscale_solution, Domain,
    RiccatiOptions, RiccatiSolution,
};
use crate::LtiError;
use faer::{Mat, MatRef};

const EQ: &str = "DARE";

struct Eval {
    gain: Mat<f64>,
    closed_loop: Mat<f64>,
    res: Mat<f64>,
    rel: f64,
}

fn evaluate(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    x: &Mat<f64>,
) -> Result<Eval, LtiError> {
    let xb = x * b;
    let g = r + b.transpose() * &xb; // R + BᵀXB
    let h = xb.transpose() * a + s.transpose(); // BᵀXA + Sᵀ
    let gain = solve(
        symmetrize(&g).as_ref(),
        h.as_ref(),
        "R + BᵀXB",
        "the DARE gain is undefined (singular R + BᵀXB)",
    )
    .map_err(|e| LtiError::NoStabilizingSolution {
        equation: EQ,
        reason: e.to_string(),
    })?;
    let atxa = a.transpose() * x * a;
    let cross = h.transpose() * &gain; // (AᵀXB + S) K
    let res = &atxa - x - &cross + q;
    let scale = atxa.norm_l2() + x.norm_l2() + cross.norm_l2() + q.norm_l2();
    let rel = res.norm_l2() / scale.max(f64::MIN_POSITIVE);
    let closed_loop = a - b * &gain;
    Ok(Eval {
        gain,
        closed_loop,
        res: symmetrize(&res),
        rel,
    })
}

/// Solve the DARE for its stabilizing solution.
///
/// `s` is the cross weight (`None`: zero). `R` may be singular or indefinite as long as the
/// pencil is regular and `R + BᵀXB` is invertible at the solution.
///
/// Errors: dimension or finiteness problems naming the matrix; non-symmetric `Q`/`R`;
/// [`LtiError::NoStabilizingSolution`] when the symplectic pencil has eigenvalues on the unit
/// circle, the stable subspace is not a graph, the result does not stabilize, or its residual
/// stays above √ε.
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: Option<MatRef<'_, f64>>,
) -> Result<RiccatiSolution, LtiError> {
    dare_with(a, b, q, r, s, &RiccatiOptions::default())
}

/// [`dare`] with explicit [`RiccatiOptions`] (Newton steps, residual acceptance).
pub fn dare_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: Option<MatRef<'_, f64>>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, LtiError> {
    options.validate()?;
    let (n, m) = check_data(a, b, q, r, s)?;
    let s_mat = s.map(|s| s.to_owned()).unwrap_or_else(|| Mat::zeros(n, m));
    let s = s_mat.as_ref();
    // Solve in balanced state coordinates, report in the caller's.
    let (a0, b0, q0, s0) = (a, b, q, s);
    let sc = scale_problem(a, b, q, s);
    let (a, b, q, s) = (sc.a.as_ref(), sc.b.as_ref(), sc.q.as_ref(), sc.s.as_ref());
    let (mm, ll) = symplectic_pencil(a, b, q, r, s);
    let (mut x, rcond) = pencil_solution(mm, ll, n, m, Domain::Discrete, EQ)?;
    let mut ev = evaluate(a, b, q, r, s, &x)?;
    for _ in 0..options.newton_steps {
        if ev.rel <= 4.0 * f64::EPSILON {
            break;
        }
        let Ok(e) = dlyap(ev.closed_loop.transpose(), ev.res.as_ref()) else {
            break;
        };
        let x_new = symmetrize(&(&x + &e));
        let Ok(ev_new) = evaluate(a, b, q, r, s, &x_new) else {
            break;
        };
        if !(ev_new.rel < 0.5 * ev.rel) {
            if ev_new.rel < ev.rel {
                x = x_new;
            }
            break;
        }
        x = x_new;
        ev = ev_new;
    }
    let x = unscale_solution(&x, &sc.d);
    let ev = evaluate(a0, b0, q0, r, s0, &x)?;
    let poles = eigenvalues(ev.closed_loop.as_ref(), "closed-loop poles A − BK")?;
    let rho = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if !(rho < 1.0) {
        return Err(LtiError::NoStabilizingSolution {
            equation: EQ,
            reason: format!(
                "the computed solution gives spectral radius {rho} of A − BK (must be < 1)"
            ),
        });
    }
    if !(ev.rel <= options.accept_residual) {
        return Err(LtiError::NoStabilizingSolution {
            equation: EQ,
            reason: format!(
                "relative residual {:e} after Newton refinement exceeds {:e} (RiccatiOptions::accept_residual)",
                ev.rel, options.accept_residual
            ),
        });
    }
    Ok(RiccatiSolution {
        x,
        gain: ev.gain,
        residual: ev.rel,
        rcond,
        closed_loop_poles: poles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (analytic, derived in the test comment of the issue and re-derived here):
    // A = 1, B = [1 1], Q = 1, R = diag(1, −4). With M = R + BᵀPB,
    // [P P] M⁻¹ [P P]ᵀ = 3P²/(3P + 4) must equal Q = 1, so 3P² − 3P − 4 = 0 and
    // P = 1/2 ± √(19/12); the + root gives A − BK = 4/(3P + 4) ≈ 0.43 (stabilizing), the − root
    // 2.3 (not). Tolerance: a few ulps of P ≈ 1.76.
    #[test]
    fn indefinite_r_scalar_case() {
        let sol = dare(
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0, 1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0, 0.0], [0.0, -4.0]].as_ref(),
            None,
        )
        .unwrap();
        let p = 0.5 + (19.0f64 / 12.0).sqrt();
        assert!(
            (sol.x[(0, 0)] - p).abs() < 8.0 * f64::EPSILON * p,
            "{}",
            sol.x[(0, 0)]
        );
        assert!((sol.closed_loop_poles[0].re - 4.0 / (3.0 * p + 4.0)).abs() < 1e-14);
        assert!(sol.residual < 1e-15);
    }

    // Reference (analytic): nilpotent (singular) A = [[0, 1], [0, 0]], B = e₂, Q = I, R = 1.
    // With X = [[x₁, x₂], [x₂, x₃]]: AᵀXA = diag(0, x₁), BᵀXA = [0, x₂], so the DARE gives
    // x₁ = 1, x₂ = 0, x₃ = x₁ + 1 = 2: X = diag(1, 2), K = 0, closed-loop poles 0.
    #[test]
    fn singular_a() {
        let sol = dare(
            faer::mat![[0.0, 1.0], [0.0, 0.0]].as_ref(),
            faer::mat![[0.0], [1.0]].as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
        )
        .unwrap();
        let want = faer::mat![[1.0, 0.0], [0.0, 2.0]];
        assert!(
            (&sol.x - &want).norm_max() < 8.0 * f64::EPSILON,
            "{:?}",
            sol.x
        );
        assert!(sol.gain.norm_max() < 8.0 * f64::EPSILON);
        assert!(sol.residual < 1e-15, "{}", sol.residual);
    }

    // Reference (analytic): singular R (the D₁₂ = 0 case). A = 1/2, B = 1, Q = 1, R = 0:
    // X = X/4 − (X/2)² / X + 1 = 1, K = (R + X)⁻¹ X/2 = 1/2, A − BK = 0 (deadbeat).
    #[test]
    fn singular_r() {
        let sol = dare(
            faer::mat![[0.5]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[0.0]].as_ref(),
            None,
        )
        .unwrap();
        assert!(
            (sol.x[(0, 0)] - 1.0).abs() < 4.0 * f64::EPSILON,
            "{:?}",
            sol.x
        );
        assert!((sol.gain[(0, 0)] - 0.5).abs() < 4.0 * f64::EPSILON);
        assert!(sol.closed_loop_poles[0].norm() < 1e-14);
    }

    // Reference: A = 2 unstable, B = 0: not stabilizable, so no stabilizing solution.
    #[test]
    fn not_stabilizable_is_typed() {
        let e = dare(
            faer::mat![[2.0]].as_ref(),
            faer::mat![[0.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
        );
        assert!(
            matches!(e, Err(LtiError::NoStabilizingSolution { .. })),
            "{e:?}"
        );
        let e = dare(
            faer::mat![[2.0]].as_ref(),
            faer::mat![[1.0, 0.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
        );
        assert!(matches!(e, Err(LtiError::Dimension { .. })));
    }
}
