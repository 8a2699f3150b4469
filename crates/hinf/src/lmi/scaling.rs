//! Exact changes of coordinates between LMI solves: performance outputs scaled, states by
//! the balancing similarity of a solution's `X, Y` (the controllers of the problem are
//! unchanged).
#![allow(non_snake_case)]

use crate::linalg::tr;
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::Mat;
use lti::decompositions::self_adjoint_eigen;
use lti::StateSpace;

/// `z ← z / σ` (rows of `C₁`, `D₁₁`, `D₁₂`): every closed-loop norm scales by `1/σ` and the
/// optimal controllers are unchanged. With σ ≈ the optimum the rescaled problem's optimum is
/// ≈ 1 (on SB10DD's example, γ_opt = 111, Clarabel stopped at 94 unscaled); for the H2 and
/// mixed designs this is the only rescaling between passes.
pub(super) fn scale_z(p: &GeneralizedPlant, sigma: f64) -> Result<GeneralizedPlant, HinfError> {
    let s = &p.sys;
    let nz = p.nz();
    let c = Mat::from_fn(s.c.nrows(), s.c.ncols(), |i, j| {
        if i < nz {
            s.c[(i, j)] / sigma
        } else {
            s.c[(i, j)]
        }
    });
    let d = Mat::from_fn(s.d.nrows(), s.d.ncols(), |i, j| {
        if i < nz {
            s.d[(i, j)] / sigma
        } else {
            s.d[(i, j)]
        }
    });
    GeneralizedPlant::new(
        StateSpace::new(s.a.clone(), s.b.clone(), c, d, s.sample_time)?,
        p.nmeas,
        p.ncon,
    )
}

/// `x ← T x̃` on every state of the plant: `(T⁻¹AT, T⁻¹B, CT, D)`; transfer functions and
/// hence the controllers of the problem are unchanged.
pub(super) fn transform_states(
    p: &GeneralizedPlant,
    T: &Mat<f64>,
    Tinv: &Mat<f64>,
) -> Result<GeneralizedPlant, HinfError> {
    let s = &p.sys;
    GeneralizedPlant::new(
        StateSpace::new(
            Tinv * &s.a * T,
            Tinv * &s.b,
            &s.c * T,
            s.d.clone(),
            s.sample_time,
        )?,
        p.nmeas,
        p.ncon,
    )
}

/// The balancing similarity of a pair `X, Y ≻ 0`: `T` with `TᵀXT = T⁻¹YT⁻ᵀ = Σ`,
/// `Σ = diag(√λ(XY))`. With `X = RᵀR`, `R = diag(√s)Vᵀ` from `X = V diag(s) Vᵀ`, and
/// `RYRᵀ = U Σ² Uᵀ`: `T = R⁻¹UΣ^{1/2}`, `T⁻¹ = Σ^{-1/2}UᵀR`. `None` when either matrix is
/// not numerically positive definite.
pub(super) fn balancing(X: &Mat<f64>, Y: &Mat<f64>) -> Option<(Mat<f64>, Mat<f64>)> {
    let n = X.nrows();
    let ex = self_adjoint_eigen(crate::linalg::sym(X).as_ref(), faer::Side::Lower).ok()?;
    let s = ex.S().column_vector();
    let smax = (0..n).map(|i| s[i]).fold(0.0, f64::max);
    if !(0..n).all(|i| s[i] > 1e-12 * smax) {
        return None;
    }
    let V = ex.U();
    let R = Mat::from_fn(n, n, |i, j| s[i].sqrt() * V[(j, i)]);
    let Rinv = Mat::from_fn(n, n, |i, j| V[(i, j)] / s[j].sqrt());
    let ey = self_adjoint_eigen(
        crate::linalg::sym(&(&R * Y * tr(R.as_ref()))).as_ref(),
        faer::Side::Lower,
    )
    .ok()?;
    let l = ey.S().column_vector();
    let lmax = (0..n).map(|i| l[i]).fold(0.0, f64::max);
    if !(0..n).all(|i| l[i] > 1e-12 * lmax) {
        return None;
    }
    let U = ey.U();
    // Σ^{1/2} = λ^{1/4}
    let q: Vec<f64> = (0..n).map(|i| l[i].sqrt().sqrt()).collect();
    let T = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| Rinv[(i, k)] * U[(k, j)]).sum::<f64>() * q[j]
    });
    let Tinv = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| U[(k, i)] * R[(k, j)]).sum::<f64>() / q[i]
    });
    (T.is_all_finite() && Tinv.is_all_finite()).then_some((T, Tinv))
}

/// The coordinates a solution suggests for the next solve: performance outputs scaled by
/// `1/√t` (optimum ≈ 1) and states by the balancing similarity of its `X, Y` (both ≈ `Σ`).
/// Returns the new plant and `√t`.
pub(super) fn rescale(
    q: &GeneralizedPlant,
    t: f64,
    X: &Mat<f64>,
    Y: &Mat<f64>,
) -> Result<Option<(GeneralizedPlant, f64)>, HinfError> {
    let s = t.sqrt();
    if !(s.is_finite() && s > 0.0) {
        return Ok(None);
    }
    let mut next = scale_z(q, s)?;
    if let Some((T, Tinv)) = balancing(X, Y) {
        next = transform_states(&next, &T, &Tinv)?;
    }
    Ok(Some((next, s)))
}
