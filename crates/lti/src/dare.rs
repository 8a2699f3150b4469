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
use crate::doubling::{graph_rcond, sda};
use crate::lyapunov::dlyap;
use crate::riccati::{
    check_data, pencil_solution, scale_problem, symplectic_pencil, unscale_solution, Domain,
    RiccatiMethod, RiccatiOptions, RiccatiSolution,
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

/// [`dare`] with explicit [`RiccatiOptions`]: Newton steps, residual acceptance and the
/// subspace method ([`RiccatiMethod::Qz`], [`RiccatiMethod::Doubling`] for invertible `R`,
/// or [`RiccatiMethod::Auto`]: doubling, then QZ if doubling fails).
///
/// Every method ends with the same Newton refinement, the same stabilization check
/// (`ρ(A − BK) < 1`) and the same residual acceptance test (`accept_residual`).
///
/// Errors: as [`dare`]; with `Doubling`, also [`LtiError::Singular`] for singular `R` and
/// [`LtiError::NoConvergence`] when the doubling iteration does not converge (eigenvalues
/// on or near the unit circle); with `Auto`, a [`LtiError::NoStabilizingSolution`] naming
/// both failures.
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
    match options.method {
        RiccatiMethod::Auto => {
            solve_by(a, b, q, r, s, options, RiccatiMethod::Doubling).or_else(|doubling| {
                solve_by(a, b, q, r, s, options, RiccatiMethod::Qz).map_err(|qz| {
                    LtiError::NoStabilizingSolution {
                        equation: EQ,
                        reason: format!("doubling: {doubling}; QZ: {qz}"),
                    }
                })
            })
        }
        method => solve_by(a, b, q, r, s, options, method),
    }
}

/// One method: subspace solution in balanced coordinates, Newton refinement, checks in the
/// caller's coordinates.
fn solve_by(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    options: &RiccatiOptions,
    method: RiccatiMethod,
) -> Result<RiccatiSolution, LtiError> {
    let (n, m) = (a.nrows(), b.ncols());
    // Solve in balanced state coordinates, report in the caller's.
    let (a0, b0, q0, s0) = (a, b, q, s);
    let sc = scale_problem(a, b, q, s);
    let (a, b, q, s) = (sc.a.as_ref(), sc.b.as_ref(), sc.q.as_ref(), sc.s.as_ref());
    let (mut x, rcond) = match method {
        RiccatiMethod::Doubling => {
            let x = sda(a, b, q, r, s)?;
            let rcond = graph_rcond(&x)?;
            (x, rcond)
        }
        _ => {
            let (mm, ll) = symplectic_pencil(a, b, q, r, s);
            pencil_solution(mm, ll, n, m, Domain::Discrete, EQ)?
        }
    };
    let mut ev = evaluate(a, b, q, r, s, &x)?;
    for _ in 0..options.newton_steps {
        if ev.rel <= options.newton_tolerance {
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
        method,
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

    fn with(method: RiccatiMethod) -> RiccatiOptions {
        RiccatiOptions {
            method,
            ..RiccatiOptions::default()
        }
    }

    // Reference (analytic): a = 2, b = 1, q = 1, r = 1, s = 0 gives
    // x = 4x − 4x²/(1 + x) + 1 ⇒ x² − 4x − 1 = 0 ⇒ x = 2 + √5 (the stabilizing root;
    // a − bk = 2/(1 + x) = 2/(3 + √5) ≈ 0.38). Tolerance: a few ulps of x ≈ 4.24.
    #[test]
    fn doubling_scalar_analytic_root() {
        let sol = dare_with(
            faer::mat![[2.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
            &with(RiccatiMethod::Doubling),
        )
        .unwrap();
        let x = 2.0 + 5f64.sqrt();
        assert!(
            (sol.x[(0, 0)] - x).abs() < 8.0 * f64::EPSILON * x,
            "{:?}",
            sol.x
        );
        assert!((sol.closed_loop_poles[0].re - 2.0 / (1.0 + x)).abs() < 1e-14);
        assert_eq!(sol.method, RiccatiMethod::Doubling);
    }

    // Reference (analytic): the indefinite-R case of `indefinite_r_scalar_case`,
    // P = 1/2 + √(19/12), now by doubling. Same tolerance.
    #[test]
    fn doubling_indefinite_r_scalar_case() {
        let sol = dare_with(
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0, 1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0, 0.0], [0.0, -4.0]].as_ref(),
            None,
            &with(RiccatiMethod::Doubling),
        )
        .unwrap();
        let p = 0.5 + (19.0f64 / 12.0).sqrt();
        assert!(
            (sol.x[(0, 0)] - p).abs() < 8.0 * f64::EPSILON * p,
            "{:?}",
            sol.x
        );
        assert!(sol.residual < 1e-15, "{}", sol.residual);
    }

    // Reference (analytic): the static state-feedback H∞ X-equation (γ = 5) a = 0.9,
    // b = [1 1], q = 1, r = diag(−25, 1). With M = r + bᵀxb = [[x − 25, x], [x, x + 1]],
    // det M = −24x − 25 and [1 1] M⁻¹ [1 1]ᵀ = 24/(24x + 25), so the DARE is
    // x = a²x − 24a²x²/(24x + 25) + 1 ⇔ 24x² + (25(1 − a²) − 24)x − 25 = 0
    // ⇔ 24x² − 19.25x − 25 = 0. The + root x = (19.25 + √2770.5625)/48 ≈ 1.498 gives
    // a − bK = 25a/(24x + 25) ≈ 0.37 (stabilizing); the − root gives ≈ 2.7. QZ (independent
    // method) must agree. Tolerance: a few ulps of x, times the root's condition (≲ 2).
    #[test]
    fn doubling_indefinite_r_gamma_5() {
        let (a, b, q) = (faer::mat![[0.9]], faer::mat![[1.0, 1.0]], faer::mat![[1.0]]);
        let r = faer::mat![[-25.0, 0.0], [0.0, 1.0]];
        let solve = |method| {
            dare_with(
                a.as_ref(),
                b.as_ref(),
                q.as_ref(),
                r.as_ref(),
                None,
                &with(method),
            )
            .unwrap()
        };
        let x = (19.25 + 2770.5625f64.sqrt()) / 48.0;
        for method in [RiccatiMethod::Doubling, RiccatiMethod::Qz] {
            let sol = solve(method);
            assert!(
                (sol.x[(0, 0)] - x).abs() < 16.0 * f64::EPSILON * x,
                "{method:?}: {:?} vs {x}",
                sol.x
            );
            let pole = 25.0 * 0.9 / (24.0 * x + 25.0);
            assert!(
                (sol.closed_loop_poles[0].re - pole).abs() < 1e-14,
                "{method:?}"
            );
        }
    }

    // Reference (analytic, `singular_r`): A = 1/2, B = 1, Q = 1, R = 0 has X = 1. Doubling
    // needs R⁻¹ and refuses with a typed error; Auto falls back to QZ and finds X = 1.
    #[test]
    fn doubling_singular_r_is_typed_and_auto_falls_back() {
        let (a, b, q, r) = (
            faer::mat![[0.5]],
            faer::mat![[1.0]],
            faer::mat![[1.0]],
            faer::mat![[0.0]],
        );
        let solve = |method| {
            dare_with(
                a.as_ref(),
                b.as_ref(),
                q.as_ref(),
                r.as_ref(),
                None,
                &with(method),
            )
        };
        let e = solve(RiccatiMethod::Doubling);
        assert!(matches!(e, Err(LtiError::Singular { .. })), "{e:?}");
        let sol = solve(RiccatiMethod::Auto).unwrap();
        assert_eq!(sol.method, RiccatiMethod::Qz);
        assert!(
            (sol.x[(0, 0)] - 1.0).abs() < 4.0 * f64::EPSILON,
            "{:?}",
            sol.x
        );
    }

    // Reference: A = 2, B = 0 is not stabilizable (the symplectic eigenvalues 2 and 1/2 do
    // not split with a graph subspace): every method must refuse with a typed error.
    #[test]
    fn doubling_not_stabilizable_is_typed() {
        for method in [RiccatiMethod::Doubling, RiccatiMethod::Auto] {
            let e = dare_with(
                faer::mat![[2.0]].as_ref(),
                faer::mat![[0.0]].as_ref(),
                faer::mat![[1.0]].as_ref(),
                faer::mat![[1.0]].as_ref(),
                None,
                &with(method),
            );
            assert!(
                matches!(
                    e,
                    Err(LtiError::NoStabilizingSolution { .. } | LtiError::NoConvergence { .. })
                ),
                "{method:?}: {e:?}"
            );
        }
    }

    // Reference: the fully refined solution (default newton_tolerance 4ε). With
    // newton_tolerance = 1e-10 the refinement may stop early, but the residual is then at
    // most 1e-10 and X agrees with the refined one to that backward error times the
    // (modest, ≲ 10) condition number of this 3-state problem: 1e-8 relative.
    #[test]
    fn newton_tolerance_stops_refinement_early() {
        let a = faer::mat![[0.9, 0.3, 0.0], [-0.3, 0.9, 0.3], [0.0, -0.3, 0.5]];
        let b = faer::mat![[1.0, 0.2], [0.0, 1.0], [0.5, -0.4]];
        let q = Mat::<f64>::identity(3, 3);
        let r = faer::mat![[1.0, 0.0], [0.0, -100.0]];
        let solve = |newton_tolerance| {
            dare_with(
                a.as_ref(),
                b.as_ref(),
                q.as_ref(),
                r.as_ref(),
                None,
                &RiccatiOptions {
                    newton_tolerance,
                    ..with(RiccatiMethod::Doubling)
                },
            )
        };
        let full = solve(4.0 * f64::EPSILON).unwrap();
        let quick = solve(1e-10).unwrap();
        assert!(full.residual < 1e-14, "{}", full.residual);
        assert!(quick.residual <= 1e-10, "{}", quick.residual);
        let diff = (&quick.x - &full.x).norm_l2() / full.x.norm_l2();
        assert!(diff < 1e-8, "{diff:e}");
        assert!(matches!(
            solve(f64::NAN),
            Err(LtiError::InvalidParameter {
                name: "newton_tolerance",
                ..
            })
        ));
    }

    // The CARE has no doubling solver: asking for it is a typed parameter error.
    #[test]
    fn care_refuses_doubling() {
        let e = crate::care_with(
            faer::mat![[-1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
            &with(RiccatiMethod::Doubling),
        );
        assert!(matches!(e, Err(LtiError::InvalidParameter { .. })), "{e:?}");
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
