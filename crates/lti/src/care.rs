//! Continuous-time algebraic Riccati equation (CARE).
//!
//! $$A^\top X + X A - (X B + S) R^{-1} (B^\top X + S^\top) + Q = 0,$$
//! stabilizing solution: `A − B K` Hurwitz with `K = R⁻¹(BᵀX + Sᵀ)`; `R` must be invertible
//! (it may be indefinite).
//!
//! Extended Hamiltonian pencil (see [`crate::riccati`]):
//! $$M = \begin{bmatrix} A & 0 & B\\ -Q & -A^\top & -S\\ S^\top & B^\top & R\end{bmatrix},\qquad
//!   L = \begin{bmatrix} I & 0 & 0\\ 0 & I & 0\\ 0 & 0 & 0\end{bmatrix},$$
//! stable eigenvalues `Re λ < 0`. Newton (Kleinman) refinement: `A_k = A − B K(X_k)`, solve
//! `A_kᵀ E + E A_k + Res(X_k) = 0`, `X_{k+1} = X_k + E`.

use crate::dense::solve;
use crate::riccati::{
    pencil_solution, refined_solution, scale_problem, Data, Domain, Equation, Evaluation, Problem,
    RiccatiMethod, RiccatiOptions, RiccatiSolution,
};
use crate::LtiError;
use faer::{Mat, MatRef};

/// The continuous-time equation in the shared Riccati machinery.
struct Care;

impl Equation for Care {
    const DOMAIN: Domain = Domain::Continuous;

    fn evaluate(d: Data<'_>, x: &Mat<f64>) -> Result<Evaluation, LtiError> {
        let h = d.b.transpose() * x + d.s.transpose(); // BᵀX + Sᵀ
        let gain = solve(d.r, h.as_ref(), "R", "the CARE needs an invertible R")?;
        let atx = d.a.transpose() * x;
        let cross = h.transpose() * &gain;
        let res = &atx + atx.transpose() - &cross + d.q;
        let scale = 2.0 * atx.norm_l2() + cross.norm_l2() + d.q.norm_l2();
        Ok(Evaluation::new(d, gain, res, scale))
    }
}

/// Solve the CARE for its stabilizing solution (`s`: cross weight, `None` = 0).
///
/// Errors: as [`crate::dare`], plus [`LtiError::Singular`] for a singular `R`.
pub fn care(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: Option<MatRef<'_, f64>>,
) -> Result<RiccatiSolution, LtiError> {
    care_with(a, b, q, r, s, &RiccatiOptions::default())
}

/// [`care`] with explicit [`RiccatiOptions`] (Newton steps, residual acceptance).
///
/// The CARE is always solved by QZ: `method` may be [`RiccatiMethod::Qz`] or
/// [`RiccatiMethod::Auto`]; [`RiccatiMethod::Doubling`] (discrete-time only) is an
/// [`LtiError::InvalidParameter`].
pub fn care_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    s: Option<MatRef<'_, f64>>,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, LtiError> {
    options.validate()?;
    if options.method == RiccatiMethod::Doubling {
        return Err(LtiError::InvalidParameter {
            name: "RiccatiOptions::method",
            value: "Doubling".into(),
            allowed: "Qz or Auto for the CARE (the doubling solver is for the DARE)".into(),
        });
    }
    let problem = Problem::new(a, b, q, r, s)?;
    let m = b.ncols();
    solve(
        r,
        Mat::<f64>::identity(m, m).as_ref(),
        "R",
        "the CARE needs an invertible R",
    )?;
    let data = problem.data();
    // Solve in balanced state coordinates, report in the caller's.
    let sc = scale_problem(data);
    let (x, rcond) = pencil_solution(sc.data(), Domain::Continuous)?;
    refined_solution::<Care>(data, &sc, x, rcond, RiccatiMethod::Qz, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CARE of `(a, b, q, r)` without cross weight, by `method`.
    fn solve(
        a: &Mat<f64>,
        b: &Mat<f64>,
        q: &Mat<f64>,
        r: &Mat<f64>,
        method: RiccatiMethod,
    ) -> Result<RiccatiSolution, LtiError> {
        let options = RiccatiOptions {
            method,
            ..RiccatiOptions::default()
        };
        crate::riccati::solve_owned(care_with, [a, b, q, r], &options)
    }

    // Reference: scalar CARE 2 a x − x²/r + q = 0 → x = r (a + √(a² + q/r)) (analytic), by
    // `care` itself (default options) and by `Auto` (QZ for the CARE).
    #[test]
    fn scalar_care() {
        let (a, q, r) = (1.0f64, 2.0, 0.5);
        let x = r * (a + (a * a + q / r).sqrt());
        let (am, bm, qm, rm) = (
            faer::mat![[a]],
            faer::mat![[1.0]],
            faer::mat![[q]],
            faer::mat![[r]],
        );
        let by_default = care(am.as_ref(), bm.as_ref(), qm.as_ref(), rm.as_ref(), None).unwrap();
        let by_auto = solve(&am, &bm, &qm, &rm, RiccatiMethod::Auto).unwrap();
        for sol in [by_default, by_auto] {
            assert_eq!(sol.method, RiccatiMethod::Qz);
            assert!((sol.x[(0, 0)] - x).abs() < 8.0 * f64::EPSILON * x);
            assert!((sol.closed_loop_poles[0].re + (a * a + q / r).sqrt()).abs() < 1e-14);
        }
    }

    // Reference (analytic): indefinite R of the continuous H∞ form. A = −1, B = [1 1], Q = 1,
    // R = diag(1, −4): B R⁻¹ Bᵀ = 3/4, so −2X − (3/4)X² + 1 = 0, X = (√7 − 2)/(3/2), and
    // A − BK = −1 − (3/4)X = −√7/2.
    #[test]
    fn indefinite_r_scalar_case() {
        let r = faer::mat![[1.0, 0.0], [0.0, -4.0]];
        let (a, b, q) = (
            faer::mat![[-1.0]],
            faer::mat![[1.0, 1.0]],
            faer::mat![[1.0]],
        );
        let sol = solve(&a, &b, &q, &r, RiccatiMethod::Qz).unwrap();
        let x = (7f64.sqrt() - 2.0) / 1.5;
        assert!(
            (sol.x[(0, 0)] - x).abs() < 8.0 * f64::EPSILON,
            "{}",
            sol.x[(0, 0)]
        );
        assert!((sol.closed_loop_poles[0].re + 7f64.sqrt() / 2.0).abs() < 1e-14);
    }

    // Reference: undamped oscillator without input: not stabilizable, typed error.
    #[test]
    fn no_stabilizing_solution() {
        let a = faer::mat![[0.0, 1.0], [-1.0, 0.0]];
        let b = faer::mat![[0.0], [0.0]];
        let e = solve(
            &a,
            &b,
            &Mat::identity(2, 2),
            &faer::mat![[1.0]],
            RiccatiMethod::Qz,
        );
        assert!(
            matches!(e, Err(LtiError::NoStabilizingSolution { .. })),
            "{e:?}"
        );
    }

    // The CARE has no doubling solver: asking for it is a typed parameter error.
    #[test]
    fn refuses_doubling() {
        let one = faer::mat![[1.0]];
        let e = solve(
            &faer::mat![[-1.0]],
            &one,
            &one,
            &one,
            RiccatiMethod::Doubling,
        );
        assert!(
            matches!(
                e,
                Err(LtiError::InvalidParameter {
                    name: "RiccatiOptions::method",
                    ..
                })
            ),
            "{e:?}"
        );
    }
}
