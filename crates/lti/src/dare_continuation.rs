//! The stabilizing DARE along a sequence of nearby equations (the γ iteration of discrete
//! H∞ synthesis): the solving policy that chooses between a warm-started Newton iteration,
//! doubling, a shifted doubling and QZ, with every result checked.
//!
//! For $X = A^\top X A - (A^\top X B + L)(R + B^\top X B)^{-1}(\cdot)^\top + Q$:
//!
//! 1. **Warm start** (a stabilizing solution `X₀` of the equation at a neighbouring
//!    parameter): Newton (Hewer) with Smith-solved Stein equations ([`newton_from`]).
//! 2. **Doubling**, unrefined: accepted when its residual is ≤ [`DOUBLING_ACCEPT`].
//!    Doubling converges like `ρ^(2^k)` whenever the symplectic pencil has no eigenvalue
//!    on the unit circle, so not converging within the step limit means an eigenvalue
//!    within ~1e-14 of the circle: the equation is refused at once
//!    ([`LtiError::NoConvergence`], QZ would only confirm it at ~4× the cost).
//! 3. A stabilizing doubling limit with a larger residual: Newton from it.
//! 4. A doubling breakdown (`I + G_k H_k` singular): the shifted equation
//!    ([`shifted_doubling`]).
//! 5. QZ with [`RiccatiOptions::default`] (fully Newton-refined); if QZ refuses too, a
//!    stabilizing doubling solution is used whatever its residual.
//!
//! Why not Newton-refine every doubling result through [`crate::dare_with`]: each of its
//! steps solves a Bartels–Stewart Stein equation (complex Schur form by QZ), which made the
//! γ search 1.7× slower (249 vs 143 ms, hinf's BENCHMARKS.md); Smith's squared series needs
//! only products on these small dense problems.
#![allow(non_snake_case)]

use crate::decompositions::{eigenvalues, lu_solve_checked};
use crate::dense::symmetrize as sym;
use crate::riccati::{Problem, RiccatiMethod, RiccatiOptions, RiccatiSolution};
use crate::smith::{squared_frobenius, stein_smith};
use crate::LtiError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef};

/// Residual up to which the doubling solution is taken without trying QZ: well inside
/// the default acceptance √ε of [`crate::dare_with`], so that QZ gets the chance to do
/// better on the ill-conditioned equations near γ_opt.
pub const DOUBLING_ACCEPT: f64 = 1e-10;

/// Which step of the policy produced a [`DareStep`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DareRoute {
    /// Newton from the caller's warm start.
    WarmNewton,
    /// Doubling, residual ≤ [`DOUBLING_ACCEPT`].
    Doubling,
    /// Newton from a stabilizing doubling limit.
    DoublingNewton,
    /// Doubling on the shifted equation, then Newton.
    ShiftedDoubling,
    /// Ordered QZ, Newton-refined ([`crate::dare_with`]'s default).
    Qz,
    /// A stabilizing doubling limit whose residual is above [`DOUBLING_ACCEPT`], used
    /// because QZ refused.
    UnrefinedDoubling,
}

/// A stabilizing DARE solution from [`dare_continued`].
#[derive(Debug, Clone)]
pub struct DareStep {
    /// The stabilizing solution `X = Xᵀ`.
    pub x: Mat<f64>,
    /// `ρ(A − BK)`, below 1.
    pub spectral_radius: f64,
    /// Relative residual (as [`RiccatiSolution::residual`]).
    pub residual: f64,
    /// How it was found.
    pub route: DareRoute,
}

impl DareStep {
    fn from_solution(s: RiccatiSolution, route: DareRoute) -> Self {
        Self {
            spectral_radius: s
                .closed_loop_poles
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max),
            x: s.x,
            residual: s.residual,
            route,
        }
    }
}

/// The stabilizing solution of the DARE with cross weight `l` by the policy of the module
/// docs, Newton-started from `warm` when given (a stabilizing solution of a nearby equation;
/// a bad start only costs the attempt).
///
/// Errors: the input checks of [`crate::dare_with`] (dimensions, finiteness, symmetry after
/// symmetrizing `q` and `r`); [`LtiError::NoConvergence`] from doubling (an eigenvalue of
/// the pencil on the unit circle to working precision: no stabilizing solution);
/// [`LtiError::NoStabilizingSolution`] naming both the QZ and the doubling failure.
pub fn dare_continued(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    l: MatRef<'_, f64>,
    warm: Option<MatRef<'_, f64>>,
) -> Result<DareStep, LtiError> {
    let (A, B, L) = (a.to_owned(), b.to_owned(), l.to_owned());
    let (Q, R) = (sym(&q.to_owned()), sym(&r.to_owned()));
    Problem::new(
        A.as_ref(),
        B.as_ref(),
        Q.as_ref(),
        R.as_ref(),
        Some(L.as_ref()),
    )?;
    if let Some(X0) = warm {
        if X0.nrows() == A.nrows() && X0.ncols() == A.nrows() {
            if let Some(s) = newton_from(&A, &B, &Q, &R, &L, &X0.to_owned()) {
                return Ok(s.with_route(DareRoute::WarmNewton));
            }
        }
    }
    let dare = |options: &RiccatiOptions| {
        crate::dare_with(
            A.as_ref(),
            B.as_ref(),
            Q.as_ref(),
            R.as_ref(),
            Some(L.as_ref()),
            options,
        )
    };
    let doubling = dare(&unrefined_doubling());
    match doubling {
        Ok(s) if s.residual <= DOUBLING_ACCEPT => {
            Ok(DareStep::from_solution(s, DareRoute::Doubling))
        }
        Err(e @ LtiError::NoConvergence { .. }) => Err(e),
        doubling => {
            if let Ok(s) = &doubling {
                if s.closed_loop_poles.iter().all(|l| l.norm() < 1.0) {
                    if let Some(r) = newton_from(&A, &B, &Q, &R, &L, &s.x) {
                        return Ok(r.with_route(DareRoute::DoublingNewton));
                    }
                }
            }
            if doubling.is_err() {
                if let Some(s) = shifted_doubling(&A, &B, &Q, &R, &L) {
                    return Ok(s.with_route(DareRoute::ShiftedDoubling));
                }
            }
            match dare(&RiccatiOptions::default()) {
                Ok(s) => Ok(DareStep::from_solution(s, DareRoute::Qz)),
                Err(qz) => match doubling {
                    Ok(s) => Ok(DareStep::from_solution(s, DareRoute::UnrefinedDoubling)),
                    Err(d) => Err(LtiError::NoStabilizingSolution {
                        equation: "DARE",
                        reason: format!("{qz}; doubling solver: {d}"),
                    }),
                },
            }
        }
    }
}

/// Doubling with its residual only reported (`accept_residual = ∞`, no Newton steps): near
/// γ_opt the H∞ Z-equation has ‖Z‖ ~ 1/(γ − γ_opt) and its residual cannot be evaluated to
/// √ε although the controller still verifies; the policy judges the residual itself.
fn unrefined_doubling() -> RiccatiOptions {
    RiccatiOptions {
        method: RiccatiMethod::Doubling,
        accept_residual: f64::INFINITY,
        newton_steps: 0,
        ..RiccatiOptions::default()
    }
}

/// A solution found by [`newton_from`], before its route is known.
struct Newton {
    x: Mat<f64>,
    spectral_radius: f64,
    residual: f64,
}

impl Newton {
    fn with_route(self, route: DareRoute) -> DareStep {
        DareStep {
            x: self.x,
            spectral_radius: self.spectral_radius,
            residual: self.residual,
            route,
        }
    }
}

/// Owned transpose.
fn tr(a: MatRef<'_, f64>) -> Mat<f64> {
    a.transpose().to_owned()
}

/// `s · a`.
fn scale(a: &Mat<f64>, s: f64) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| s * a[(i, j)])
}

/// `max |λ(a)|` by faer's (unbalanced) eigenvalues.
fn spectral_radius(a: &Mat<f64>) -> Option<f64> {
    if a.nrows() == 0 {
        return Some(0.0);
    }
    let ev = eigenvalues(a.as_ref()).ok()?;
    Some(ev.iter().map(|l| l.norm()).fold(0.0, f64::max))
}

/// Newton (Hewer) iteration for the DARE from a nearby stabilizing solution `X₀`: with
/// `K = (R + BᵀXB)⁻¹(BᵀXA + Lᵀ)`, `A_K = A − BK`, solve the Stein equation
/// `A_Kᵀ E A_K − E + Res(X) = 0` and set `X ← X + E`. The Stein equation is solved by
/// Smith's squared series ([`stein_smith`]), which converges exactly when `ρ(A_K) < 1`, so a
/// converged result is the (unique) stabilizing solution once its residual is at
/// [`DOUBLING_ACCEPT`] and its closed loop is checked Schur stable. `None` when any of this
/// fails.
fn newton_from(
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
    X0: &Mat<f64>,
) -> Option<Newton> {
    let (n, m) = (A.nrows(), B.ncols());
    let mut X = X0.clone();
    // the loop-invariant transposes once, the products into buffers allocated once: each
    // product is the same `matmul` on the same column-major operands as the operator form
    // `tr(A) * &X * A` etc., so the iterates are bit for bit those of that form
    let (At, Bt, Lt) = (tr(A.as_ref()), tr(B.as_ref()), tr(L.as_ref()));
    let zeros = Mat::<f64>::zeros;
    let (mut XB, mut XBt, mut BtXB) = (zeros(n, m), zeros(m, n), zeros(m, m));
    let (mut H, mut Ht) = (zeros(m, n), zeros(n, m));
    let (mut AtX, mut AtXA, mut cross, mut BK) =
        (zeros(n, n), zeros(n, n), zeros(n, n), zeros(n, n));
    let par = faer::get_global_parallelism();
    let mul = |dst: &mut Mat<f64>, l: &Mat<f64>, r: &Mat<f64>| {
        matmul(dst, Accum::Replace, l, r, 1.0, par);
    };
    for _ in 0..8 {
        mul(&mut XB, &X, B);
        mul(&mut BtXB, &Bt, &XB);
        let Rx = sym(&(R + &BtXB));
        XBt.copy_from(XB.transpose());
        mul(&mut H, &XBt, A); // BᵀXA + Lᵀ
        H += &Lt;
        let K = lu_solve_checked(Rx.as_ref(), H.as_ref())?;
        mul(&mut AtX, &At, &X);
        mul(&mut AtXA, &AtX, A);
        Ht.copy_from(H.transpose());
        mul(&mut cross, &Ht, &K);
        // ((AᵀXA − X) − cross) + Q, element by element as the operator form sums it
        let mut res = AtXA.clone();
        res -= &X;
        res -= &cross;
        res += Q;
        let res = sym(&res);
        // plain sums of squares (`squared_frobenius`): entries beyond 1e154 only make `rel`
        // non-finite, i.e. no acceptance
        let scale = frobenius(&AtXA) + frobenius(&X) + frobenius(&cross) + frobenius(Q);
        let rel = frobenius(&res) / scale.max(f64::MIN_POSITIVE);
        mul(&mut BK, B, &K);
        let AK = A - &BK;
        if rel <= 1e-13 {
            let rho = spectral_radius(&AK)?;
            return (rho < 1.0 && rel <= DOUBLING_ACCEPT).then_some(Newton {
                x: X,
                spectral_radius: rho,
                residual: rel,
            });
        }
        X = sym(&(&X + &stein_smith(AK.as_ref(), res.as_ref())?));
    }
    None
}

/// Frobenius norm from [`squared_frobenius`].
fn frobenius(m: &Mat<f64>) -> f64 {
    squared_frobenius(m).sqrt()
}

/// Doubling on the equation for `Δ = X − Z`, `Z = cI`, then Newton on the original one.
///
/// Doubling breaks down (`I + G_k H_k` singular) when the anti-stable deflating subspace
/// `[U; V]` of the symplectic pencil has a singular `V`: e.g. the filtering equation of a
/// plant whose disturbance enters through the one-sample shift, where `Q − L R⁻¹ Lᵀ = 0` and
/// `A − B R⁻¹ Lᵀ` is unstable (hinf's 17-state benchmark). The shift `X = Z + Δ` maps that
/// subspace to `[U; V − ZU]`, invertible for a generic `Z`, and leaves the closed loop
/// `(I + G X)⁻¹Â` unchanged. `Δ` solves the DARE with (the Riccati operator's expansion at
/// `Z`, as in Newton's method)
/// $$ R_Z = R + B^\top Z B,\quad A_Z = A - B R_Z^{-1}(B^\top Z A + L^\top),\quad
///    Q_Z = \mathcal R(Z) = A^\top Z A - Z - (A^\top Z B + L) R_Z^{-1} (\cdot)^\top + Q,\quad L_Z = 0. $$
/// `c = 10⁻²‖Q‖_max`: at the scale of the solution (which is at least `Q` where `Q ⪰ 0`)
/// but small, as `X = Z + Δ` cancels digits in proportion to `c/‖X‖`; the Newton steps
/// ([`newton_from`]) restore them and check that the result is the stabilizing solution.
/// `None` when any step fails (the caller then tries QZ).
fn shifted_doubling(
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
) -> Option<Newton> {
    let c = 1e-2 * Q.norm_max();
    if !(c.is_finite() && c > 0.0) {
        return None;
    }
    let n = A.nrows();
    let eye = Mat::<f64>::identity(n, n);
    let Bt = tr(B.as_ref());
    let RZ = sym(&(R + scale(&(&Bt * B), c)));
    let H = scale(&(&Bt * A), c) + tr(L.as_ref()); // BᵀZA + Lᵀ
    let K = lu_solve_checked(RZ.as_ref(), H.as_ref())?;
    let AZ = A - B * &K;
    let QZ = sym(&(scale(&(tr(A.as_ref()) * A), c) - scale(&eye, c) - tr(H.as_ref()) * &K + Q));
    let d = crate::dare_with(
        AZ.as_ref(),
        B.as_ref(),
        QZ.as_ref(),
        RZ.as_ref(),
        None,
        &unrefined_doubling(),
    )
    .ok()?;
    let X = sym(&(&d.x + scale(&eye, c)));
    newton_from(A, B, Q, R, L, &X)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (analytic, as `dare`'s `indefinite_r_scalar_case`): A = 1, B = [1 1], Q = 1,
    // R = diag(1, −4), L = 0 has the DARE roots P = 1/2 ± √(19/12); the + root is the
    // stabilizing one with A − BK = 4/(3P + 4). Newton from 10% off must land on it.
    // Tolerance from the stop rule: relative residual ≤ 1e-13 of a scale ≈ 4P ≈ 7, over
    // |∂Res/∂P| = 1 − (A − BK)² ≈ 0.81, bounds |X − P| by ≈ 9e-13 < 1e-12 P.
    #[test]
    fn newton_from_a_nearby_start_finds_the_stabilizing_root() {
        let (a, b, q, r, l) = (
            faer::mat![[1.0]],
            faer::mat![[1.0, 1.0]],
            faer::mat![[1.0]],
            faer::mat![[1.0, 0.0], [0.0, -4.0]],
            faer::mat![[0.0, 0.0]],
        );
        let p = 0.5 + (19.0f64 / 12.0).sqrt();
        let s = newton_from(&a, &b, &q, &r, &l, &faer::mat![[1.1 * p]]).unwrap();
        assert!((s.x[(0, 0)] - p).abs() < 1e-12 * p, "{:?}", s.x);
        assert!((s.spectral_radius - 4.0 / (3.0 * p + 4.0)).abs() < 1e-12);
        // the anti-stabilizing root P₋ = 1/2 − √(19/12) solves the equation exactly but
        // gives A − BK = 4/(3P₋ + 4) ≈ 2.3: refused
        let pm = 0.5 - (19.0f64 / 12.0).sqrt();
        assert!(newton_from(&a, &b, &q, &r, &l, &faer::mat![[pm]]).is_none());
        // through the policy: the warm start is taken, and the anti-stabilizing start is
        // not (doubling then finds the stabilizing root)
        let solve = |x0: f64| {
            let x0 = faer::mat![[x0]];
            let (a, b, q, r, l) = (a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), l.as_ref());
            dare_continued(a, b, q, r, l, Some(x0.as_ref())).unwrap()
        };
        assert_eq!(solve(1.1 * p).route, DareRoute::WarmNewton);
        let s = solve(pm);
        assert_ne!(s.route, DareRoute::WarmNewton);
        assert!((s.x[(0, 0)] - p).abs() < 1e-12 * p, "{:?}", s.x);
    }

    // Reference (analytic): a = 2, b = 0 is not stabilizable; the pencil's eigenvalues 2 and
    // 1/2 do not split with a graph subspace, so every route must refuse with a typed error;
    // a mismatched B is a dimension error naming it.
    #[test]
    fn refusals_are_typed() {
        let (two, zero, one) = (faer::mat![[2.0]], faer::mat![[0.0]], faer::mat![[1.0]]);
        let e = dare_continued(
            two.as_ref(),
            zero.as_ref(),
            one.as_ref(),
            one.as_ref(),
            zero.as_ref(),
            None,
        );
        assert!(
            matches!(
                e,
                Err(LtiError::NoStabilizingSolution { .. } | LtiError::NoConvergence { .. })
            ),
            "{e:?}"
        );
        let b = faer::mat![[1.0, 0.0]];
        let e = dare_continued(
            two.as_ref(),
            b.as_ref(),
            one.as_ref(),
            one.as_ref(),
            zero.as_ref(),
            None,
        );
        assert!(matches!(e, Err(LtiError::Dimension { .. })), "{e:?}");
    }
}
