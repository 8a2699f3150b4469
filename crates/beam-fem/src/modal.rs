//! Modal analysis: $K\phi = \omega^2 M\phi$ and the analytic cantilever reference.
//!
//! The symmetric-definite problem is reduced with the Cholesky factor $M = LL^\top$ to the
//! standard symmetric problem $L^{-1}KL^{-\top} y = \omega^2 y$, $\phi = L^{-\top}y$ (dense: modal
//! analysis runs once, not in the time loop).

use crate::assembly::Model;
use crate::boundary::Boundary;
use crate::config::BeamConfig;
use crate::FemError;
use faer::{Mat, Side};
use lti::decompositions::{
    llt, self_adjoint_eigen, solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use serde::Serialize;
use std::f64::consts::PI;

/// Natural frequencies and mode shapes, lowest first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Modes {
    /// Natural frequencies in Hz.
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalized shapes (φᵀ M φ = 1) as full DOF vectors `[w₀, w₀', w₁, w₁', …]`
    /// (constrained DOFs included, 0 when eliminated), signed so that the displacement at the
    /// [`reference_dof`] (the tip of a cantilever) is > 0.
    pub shapes: Vec<Vec<f64>>,
}

/// Roots βₙL of the cantilever characteristic equation cos βL cosh βL = −1 (Blevins,
/// "Formulas for Natural Frequency and Mode Shape", 1979, table 8-1: 1.875104, 4.694091,
/// 7.854757, 10.995541, 14.137168), here to full double precision (bisection of the
/// characteristic equation, checked in the tests) so that the FE convergence study is not
/// floored by the 7-digit table (1.875104 alone is 3.7e-8 low, 7e-8 in frequency). Beyond the
/// fifth root the asymptote (2n − 1)π/2 is exact to double precision.
pub const CANTILEVER_ROOTS: [f64; 5] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
    10.995_540_734_875_467,
    14.137_168_391_046_47,
];

/// Euler–Bernoulli cantilever frequencies fₙ = (βₙL)²/(2π L²) √(D/m) in Hz.
pub fn analytic_cantilever_frequencies(beam: &BeamConfig, count: usize) -> Vec<f64> {
    let c = (beam.bending_stiffness() / beam.mass_per_length()).sqrt()
        / (2.0 * std::f64::consts::PI * beam.length * beam.length);
    (0..count)
        .map(|n| {
            let bl = CANTILEVER_ROOTS
                .get(n)
                .copied()
                .unwrap_or((2.0 * n as f64 + 1.0) * std::f64::consts::FRAC_PI_2);
            c * bl * bl
        })
        .collect()
}

/// Roots βₙL (n = 1..=count) of the Euler–Bernoulli characteristic equation of `boundary`:
/// clamped–free cos β cosh β = −1 ([`CANTILEVER_ROOTS`], then (2n − 1)π/2); pinned–pinned
/// sin β = 0 (β = nπ); clamped–clamped cos β cosh β = 1 (roots in (n + ½)π ± ¼π); clamped–pinned
/// either way round tan β = tanh β (roots in (n + 0.05, n + 0.45)π). Each is bisected to the last
/// bit on the equation scaled by e^{−β}, so that cosh β does not swamp double precision
/// (tests/panels.rs checks them against Blevins 1979, table 8-1, to 9 digits).
pub fn characteristic_roots(boundary: Boundary, count: usize) -> Vec<f64> {
    let e = |b: f64| (-2.0 * b).exp();
    (1..=count)
        .map(|n| {
            let k = n as f64;
            match boundary {
                Boundary::ClampedFree => CANTILEVER_ROOTS
                    .get(n - 1)
                    .copied()
                    .unwrap_or((2.0 * k - 1.0) * std::f64::consts::FRAC_PI_2),
                Boundary::SimplySupported => k * PI,
                Boundary::ClampedClamped => bisect(
                    |b| b.cos() * 0.5 * (1.0 + e(b)) - (-b).exp(),
                    (k + 0.25) * PI,
                    (k + 0.75) * PI,
                ),
                Boundary::ClampedPinned | Boundary::PinnedClamped => bisect(
                    |b| b.sin() * (1.0 + e(b)) - b.cos() * (1.0 - e(b)),
                    (k + 0.05) * PI,
                    (k + 0.45) * PI,
                ),
            }
        })
        .collect()
}

/// Euler–Bernoulli frequencies fₙ = (βₙL)²/(2π L²) √(D/m) in Hz of `beam.boundary`.
pub fn analytic_frequencies(beam: &BeamConfig, count: usize) -> Vec<f64> {
    let c = (beam.bending_stiffness() / beam.mass_per_length()).sqrt()
        / (2.0 * PI * beam.length * beam.length);
    characteristic_roots(beam.boundary, count)
        .iter()
        .map(|b| c * b * b)
        .collect()
}

/// Root of `f` in `[a, b]` (a sign change) by bisection to the last bit.
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let negative_at_a = f(a) < 0.0;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        if (f(m) < 0.0) == negative_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The full DOF whose displacement signs and scales a mode shape: the nodal displacement of
/// largest magnitude, ties (within a relative 1e-6, e.g. the two equal crests of an
/// antisymmetric panel mode) going to the node nearest x = L. For a cantilever mode that is
/// the tip (|φ(L)| is the largest |φ(x)| of every cantilever mode), which is where the
/// convention "tip displacement > 0" came from; a panel's ends are held at zero, so the tip
/// cannot serve there.
pub fn reference_dof(shape: &[f64]) -> usize {
    let peak = shape.iter().step_by(2).fold(0.0_f64, |m, x| m.max(x.abs()));
    let nodes = shape.len() / 2;
    (0..nodes)
        .rev()
        .map(|i| 2 * i)
        .find(|&j| shape[j].abs() >= (1.0 - 1e-6) * peak)
        .unwrap_or(shape.len() - 2)
}

pub(crate) fn linalg_error(what: &str, e: impl std::fmt::Debug) -> FemError {
    FemError::LinearAlgebra(format!("{what}: {e:?}"))
}

/// `L⁻¹ X L⁻ᵀ` for a dense square X and lower-triangular L.
pub(crate) fn congruence(l: &Mat<f64>, x: &Mat<f64>) -> Mat<f64> {
    let mut y = x.clone();
    solve_lower_triangular_in_place(l.as_ref(), y.as_mut());
    let mut z = y.transpose().to_owned();
    solve_lower_triangular_in_place(l.as_ref(), z.as_mut());
    z.transpose().to_owned()
}

impl Model {
    /// The `count` lowest natural frequencies and mode shapes.
    ///
    /// Solved in inverted form, $L_K^{-1} M L_K^{-\top} y = \omega^{-2} y$ with $K = L_K L_K^\top$:
    /// a symmetric eigen-solver is accurate to $\epsilon\,\|A\|$ in absolute terms, and here
    /// $\|A\| = \omega_1^{-2}$, so the low modes come out to relative round-off however stiff
    /// the penalty or fine the mesh (the direct form $L_M^{-1} K L_M^{-\top}$ has
    /// $\|A\| = \omega_{max}^2$ and loses the fundamental at 80 elements with a penalty clamp).
    pub fn modes(&self, count: usize) -> Result<Modes, FemError> {
        if count == 0 || count > self.ndof {
            return Err(FemError::InvalidParameter {
                name: "mode count".into(),
                value: count.to_string(),
                allowed: format!("1..={} (the model's DOF count)", self.ndof),
            });
        }
        let k = self.stiffness.to_dense();
        let lk = llt(k.as_ref(), Side::Lower)
            .map_err(|e| {
                linalg_error(
                    "Cholesky of the stiffness matrix: it is not positive definite, so the beam \
                     is not held (beam.boundary; beam.clamp = penalty needs a beam.penalty_scale \
                     that dominates the element stiffness, the default 1e4)",
                    e,
                )
            })?
            .L()
            .to_owned();
        let mut a = congruence(&lk, &self.mass.to_dense());
        let n = self.ndof;
        for j in 0..n {
            for i in (j + 1)..n {
                let s = 0.5 * (a[(i, j)] + a[(j, i)]);
                a[(i, j)] = s;
                a[(j, i)] = s;
            }
        }
        let evd = self_adjoint_eigen(a.as_ref(), Side::Lower)
            .map_err(|e| linalg_error("symmetric eigen-solver", e))?;
        // Eigenvalues ascend, so the lowest frequencies are the last columns.
        let theta: Vec<f64> = (0..count)
            .map(|k| evd.S().column_vector()[n - 1 - k])
            .collect();
        let mut vectors = Mat::from_fn(n, count, |i, k| evd.U()[(i, n - 1 - k)]);
        solve_upper_triangular_in_place(lk.transpose(), vectors.as_mut());
        let mut frequencies_hz = Vec::with_capacity(count);
        let mut shapes = Vec::with_capacity(count);
        for k in 0..count {
            if !(theta[k].is_finite() && theta[k] > 0.0) {
                return Err(FemError::LinearAlgebra(format!(
                    "eigenvalue {k} of M φ = ω⁻² K φ is {}: not positive definite",
                    theta[k]
                )));
            }
            frequencies_hz.push(1.0 / (theta[k].sqrt() * 2.0 * std::f64::consts::PI));
            let mut u: Vec<f64> = (0..n).map(|i| vectors[(i, k)]).collect();
            let norm = self.mass.bilinear(&u, &u).sqrt();
            u.iter_mut().for_each(|x| *x /= norm);
            let mut full = self.expand(&u);
            if full[reference_dof(&full)] < 0.0 {
                full.iter_mut().for_each(|x| *x = -*x);
            }
            shapes.push(full);
        }
        Ok(Modes {
            frequencies_hz,
            shapes,
        })
    }
}
