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

use crate::dense::{solve, symmetrize};
use crate::doubling::{graph_rcond, sda};
use crate::riccati::{
    pencil_solution, refined_solution, scale_problem, Data, Domain, Equation, Evaluation, Problem,
    RiccatiMethod, RiccatiOptions, RiccatiSolution,
};
use crate::LtiError;
use faer::{Mat, MatRef};

const EQ: &str = "DARE";

/// The discrete-time equation in the shared Riccati machinery.
struct Dare;

impl Equation for Dare {
    const DOMAIN: Domain = Domain::Discrete;

    fn evaluate(d: Data<'_>, x: &Mat<f64>) -> Result<Evaluation, LtiError> {
        let (a, b) = (d.a, d.b);
        let xb = x * b;
        let g = d.r + b.transpose() * &xb; // R + BᵀXB
        let h = xb.transpose() * a + d.s.transpose(); // BᵀXA + Sᵀ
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
        let res = &atxa - x - &cross + d.q;
        let scale = atxa.norm_l2() + x.norm_l2() + cross.norm_l2() + d.q.norm_l2();
        Ok(Evaluation::new(d, gain, res, scale))
    }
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
    let problem = Problem::new(a, b, q, r, s)?;
    let data = problem.data();
    match options.method {
        RiccatiMethod::Auto => {
            solve_by(data, options, RiccatiMethod::Doubling).or_else(|doubling| {
                solve_by(data, options, RiccatiMethod::Qz).map_err(|qz| {
                    LtiError::NoStabilizingSolution {
                        equation: EQ,
                        reason: format!("doubling: {doubling}; QZ: {qz}"),
                    }
                })
            })
        }
        method => solve_by(data, options, method),
    }
}

/// One method: subspace solution in balanced coordinates, then the shared Newton refinement
/// and checks in the caller's coordinates.
fn solve_by(
    data: Data<'_>,
    options: &RiccatiOptions,
    method: RiccatiMethod,
) -> Result<RiccatiSolution, LtiError> {
    // Solve in balanced state coordinates, report in the caller's.
    let sc = scale_problem(data);
    let (x, rcond) = match method {
        RiccatiMethod::Doubling => {
            let x = sda(sc.data())?;
            let rcond = graph_rcond(&x)?;
            (x, rcond)
        }
        _ => pencil_solution(sc.data(), Domain::Discrete)?,
    };
    refined_solution::<Dare>(data, &sc, x, rcond, method, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(method: RiccatiMethod) -> RiccatiOptions {
        RiccatiOptions {
            method,
            ..RiccatiOptions::default()
        }
    }

    /// The DARE of `(a, b, q, r)` without cross weight, by `method` (`Qz`: what [`dare`] does).
    fn solve(
        a: &Mat<f64>,
        b: &Mat<f64>,
        q: &Mat<f64>,
        r: &Mat<f64>,
        method: RiccatiMethod,
    ) -> Result<RiccatiSolution, LtiError> {
        crate::riccati::solve_owned(dare_with, [a, b, q, r], &with(method))
    }

    // Reference (analytic, derived in the test comment of the issue and re-derived here):
    // A = 1, B = [1 1], Q = 1, R = diag(1, −4). With M = R + BᵀPB,
    // [P P] M⁻¹ [P P]ᵀ = 3P²/(3P + 4) must equal Q = 1, so 3P² − 3P − 4 = 0 and
    // P = 1/2 ± √(19/12); the + root gives A − BK = 4/(3P + 4) ≈ 0.43 (stabilizing), the − root
    // 2.3 (not). Tolerance: a few ulps of P ≈ 1.76; by QZ (what `dare` does) and by doubling.
    #[test]
    fn indefinite_r_scalar_case() {
        let r = faer::mat![[1.0, 0.0], [0.0, -4.0]];
        let (one, b) = (faer::mat![[1.0]], faer::mat![[1.0, 1.0]]);
        let p = 0.5 + (19.0f64 / 12.0).sqrt();
        for method in [RiccatiMethod::Qz, RiccatiMethod::Doubling] {
            let sol = solve(&one, &b, &one, &r, method).unwrap();
            assert!(
                (sol.x[(0, 0)] - p).abs() < 8.0 * f64::EPSILON * p,
                "{method:?}: {}",
                sol.x[(0, 0)]
            );
            assert!((sol.closed_loop_poles[0].re - 4.0 / (3.0 * p + 4.0)).abs() < 1e-14);
            assert!(sol.residual < 1e-15, "{method:?}: {}", sol.residual);
        }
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
    // Doubling needs R⁻¹ and refuses with a typed error; Auto falls back to QZ and finds X = 1.
    #[test]
    fn singular_r_by_qz_and_auto_doubling_is_typed() {
        let (a, one, r) = (faer::mat![[0.5]], faer::mat![[1.0]], faer::mat![[0.0]]);
        let e = solve(&a, &one, &one, &r, RiccatiMethod::Doubling);
        assert!(matches!(e, Err(LtiError::Singular { .. })), "{e:?}");
        for method in [RiccatiMethod::Qz, RiccatiMethod::Auto] {
            let sol = solve(&a, &one, &one, &r, method).unwrap();
            assert_eq!(sol.method, RiccatiMethod::Qz);
            assert!(
                (sol.x[(0, 0)] - 1.0).abs() < 4.0 * f64::EPSILON,
                "{method:?}: {:?}",
                sol.x
            );
            assert!((sol.gain[(0, 0)] - 0.5).abs() < 4.0 * f64::EPSILON);
            assert!(sol.closed_loop_poles[0].norm() < 1e-14);
        }
    }

    // Reference (analytic): a = 2, b = 1, q = 1, r = 1, s = 0 gives
    // x = 4x − 4x²/(1 + x) + 1 ⇒ x² − 4x − 1 = 0 ⇒ x = 2 + √5 (the stabilizing root;
    // a − bk = 2/(1 + x) = 2/(3 + √5) ≈ 0.38). Tolerance: a few ulps of x ≈ 4.24.
    #[test]
    fn doubling_scalar_analytic_root() {
        let one = faer::mat![[1.0]];
        let sol = solve(
            &faer::mat![[2.0]],
            &one,
            &one,
            &one,
            RiccatiMethod::Doubling,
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
        let x = (19.25 + 2770.5625f64.sqrt()) / 48.0;
        for method in [RiccatiMethod::Doubling, RiccatiMethod::Qz] {
            let sol = solve(&a, &b, &q, &r, method).unwrap();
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

    // Reference: A = 2 unstable, B = 0 is not stabilizable (the symplectic eigenvalues 2 and
    // 1/2 do not split with a graph subspace): every method must refuse with a typed error,
    // QZ (what `dare` does) with NoStabilizingSolution.
    #[test]
    fn not_stabilizable_is_typed() {
        let (a, b, one) = (faer::mat![[2.0]], faer::mat![[0.0]], faer::mat![[1.0]]);
        let e = solve(&a, &b, &one, &one, RiccatiMethod::Qz);
        assert!(
            matches!(e, Err(LtiError::NoStabilizingSolution { .. })),
            "{e:?}"
        );
        for method in [RiccatiMethod::Doubling, RiccatiMethod::Auto] {
            let e = solve(&a, &b, &one, &one, method);
            assert!(
                matches!(
                    e,
                    Err(LtiError::NoStabilizingSolution { .. } | LtiError::NoConvergence { .. })
                ),
                "{method:?}: {e:?}"
            );
        }
        let e = solve(&a, &faer::mat![[1.0, 0.0]], &one, &one, RiccatiMethod::Qz);
        assert!(matches!(e, Err(LtiError::Dimension { .. })));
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
            let options = RiccatiOptions {
                newton_tolerance,
                ..with(RiccatiMethod::Doubling)
            };
            crate::riccati::solve_owned(dare_with, [&a, &b, &q, &r], &options)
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
}
