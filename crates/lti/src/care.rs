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

use crate::dense::{eigenvalues, solve, symmetrize};
use crate::lyapunov::lyap;
use crate::riccati::{
    check_data, pencil_solution, scale_problem, unscale_solution, Domain, RiccatiMethod,
    RiccatiOptions, RiccatiSolution,
};
use crate::LtiError;
use faer::prelude::*;
use faer::{Mat, MatRef};

const EQ: &str = "CARE";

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
    let h = b.transpose() * x + s.transpose(); // BᵀX + Sᵀ
    let gain = solve(r, h.as_ref(), "R", "the CARE needs an invertible R")?;
    let atx = a.transpose() * x;
    let cross = h.transpose() * &gain;
    let res = &atx + atx.transpose() - &cross + q;
    let scale = 2.0 * atx.norm_l2() + cross.norm_l2() + q.norm_l2();
    let rel = res.norm_l2() / scale.max(f64::MIN_POSITIVE);
    let closed_loop = a - b * &gain;
    Ok(Eval {
        gain,
        closed_loop,
        res: symmetrize(&res),
        rel,
    })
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
    let (n, m) = check_data(a, b, q, r, s)?;
    solve(
        r,
        Mat::<f64>::identity(m, m).as_ref(),
        "R",
        "the CARE needs an invertible R",
    )?;
    let s_mat = s.map(|s| s.to_owned()).unwrap_or_else(|| Mat::zeros(n, m));
    let s = s_mat.as_ref();
    // Solve in balanced state coordinates, report in the caller's.
    let (a0, b0, q0, s0) = (a, b, q, s);
    let sc = scale_problem(a, b, q, s);
    let (a, b, q, s) = (sc.a.as_ref(), sc.b.as_ref(), sc.q.as_ref(), sc.s.as_ref());
    let dim = 2 * n + m;
    let mut mm = Mat::<f64>::zeros(dim, dim);
    let mut ll = Mat::<f64>::zeros(dim, dim);
    {
        let mut w = mm.as_mut();
        w.rb_mut().submatrix_mut(0, 0, n, n).copy_from(a);
        w.rb_mut().submatrix_mut(0, 2 * n, n, m).copy_from(b);
        w.rb_mut().submatrix_mut(n, 0, n, n).copy_from(-q);
        w.rb_mut()
            .submatrix_mut(n, n, n, n)
            .copy_from(-a.transpose());
        w.rb_mut().submatrix_mut(n, 2 * n, n, m).copy_from(-s);
        w.rb_mut()
            .submatrix_mut(2 * n, 0, m, n)
            .copy_from(s.transpose());
        w.rb_mut()
            .submatrix_mut(2 * n, n, m, n)
            .copy_from(b.transpose());
        w.rb_mut().submatrix_mut(2 * n, 2 * n, m, m).copy_from(r);
        for i in 0..2 * n {
            ll[(i, i)] = 1.0;
        }
    }
    let (mut x, rcond) = pencil_solution(mm, ll, n, m, Domain::Continuous, EQ)?;
    let mut ev = evaluate(a, b, q, r, s, &x)?;
    for _ in 0..options.newton_steps {
        if ev.rel <= options.newton_tolerance {
            break;
        }
        let Ok(e) = lyap(ev.closed_loop.transpose(), ev.res.as_ref()) else {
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
    let abscissa = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    if !(abscissa < 0.0) {
        return Err(LtiError::NoStabilizingSolution {
            equation: EQ,
            reason: format!(
                "the computed solution gives spectral abscissa {abscissa} of A − BK (must be < 0)"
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
        method: RiccatiMethod::Qz,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: scalar CARE 2 a x − x²/r + q = 0 → x = r (a + √(a² + q/r)) (analytic).
    #[test]
    fn scalar_care() {
        let (a, q, r) = (1.0, 2.0, 0.5);
        let sol = care(
            faer::mat![[a]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[q]].as_ref(),
            faer::mat![[r]].as_ref(),
            None,
        )
        .unwrap();
        let x = r * (a + (a * a + q / r).sqrt());
        assert!((sol.x[(0, 0)] - x).abs() < 8.0 * f64::EPSILON * x);
        assert!((sol.closed_loop_poles[0].re + (a * a + q / r).sqrt()).abs() < 1e-14);
    }

    // Reference (analytic): indefinite R of the continuous H∞ form. A = −1, B = [1 1], Q = 1,
    // R = diag(1, −4): B R⁻¹ Bᵀ = 3/4, so −2X − (3/4)X² + 1 = 0, X = (√7 − 2)/(3/2), and
    // A − BK = −1 − (3/4)X = −√7/2.
    #[test]
    fn indefinite_r_scalar_case() {
        let sol = care(
            faer::mat![[-1.0]].as_ref(),
            faer::mat![[1.0, 1.0]].as_ref(),
            faer::mat![[1.0]].as_ref(),
            faer::mat![[1.0, 0.0], [0.0, -4.0]].as_ref(),
            None,
        )
        .unwrap();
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
        let e = care(
            faer::mat![[0.0, 1.0], [-1.0, 0.0]].as_ref(),
            faer::mat![[0.0], [0.0]].as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
            faer::mat![[1.0]].as_ref(),
            None,
        );
        assert!(
            matches!(e, Err(LtiError::NoStabilizingSolution { .. })),
            "{e:?}"
        );
    }
}
