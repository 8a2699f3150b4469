//! Shared machinery of the algebraic Riccati solvers ([`crate::dare`], [`crate::care`]):
//! the stabilizing solution from the stable deflating subspace of an extended pencil.
//!
//! Both equations are written as a `(2n + m)`-dimensional pencil `M − λL` in the variables
//! `(x, λ, u)` (state, costate, input). The last `m` columns are eliminated by an orthogonal
//! compression (a QR factorization of `M[:, 2n:]`, Van Dooren's trick), leaving a `2n × 2n`
//! pencil. No inverse of `A` or `R` is formed, so singular `A` (ARX companion models) and
//! singular or indefinite `R` (the H∞ case `R = diag(R₁, −γ² I)`) are fine. The `n` stable
//! generalized eigenvalues are moved to the top of an ordered complex QZ form; if
//! `[U₁; U₂]` spans that subspace, the stabilizing solution is `X = U₂ U₁⁻¹`. A few Newton
//! steps on the equation itself then remove the rounding of the subspace computation.
//!
//! For the DARE with invertible `R`, [`RiccatiMethod::Doubling`] replaces the QZ step by the
//! structure-preserving doubling iteration (module `doubling`); refinement and checks
//! are shared.

use crate::dense::{
    eigenvalues, max_imag, real_part, singular_values, solve_c, symmetrize, to_complex,
};
use crate::lyapunov::{dlyap, lyap};
use crate::schur::{qz, reorder};
use crate::LtiError;
use faer::{Mat, MatRef};
use num_complex::Complex64;

/// Solution of an algebraic Riccati equation.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilizing solution `X = Xᵀ`.
    pub x: Mat<f64>,
    /// The optimal gain `K` (`u = −K x`): `(R + BᵀXB)⁻¹(BᵀXA + Sᵀ)` (DARE) or
    /// `R⁻¹(BᵀX + Sᵀ)` (CARE).
    pub gain: Mat<f64>,
    /// Relative residual `‖Res(X)‖_F / (sum of the Frobenius norms of the equation's terms)`.
    pub residual: f64,
    /// Reciprocal condition number `σ_min(U₁)/σ_max(U₁)` of the basis block that is
    /// inverted to form `X` (small: `X` is large and sensitive, e.g. near γ_opt in H∞).
    pub rcond: f64,
    /// Eigenvalues of `A − B K`.
    pub closed_loop_poles: Vec<Complex64>,
    /// The method that produced `x` (with [`RiccatiMethod::Auto`]: the one that succeeded).
    pub method: RiccatiMethod,
}

/// How [`crate::dare_with`] computes the stabilizing solution before Newton refinement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[non_exhaustive]
pub enum RiccatiMethod {
    /// Ordered QZ of the extended pencil (see the module docs): works for singular `A` and
    /// singular or indefinite `R`. The only method of [`crate::care_with`].
    #[default]
    Qz,
    /// Structure-preserving doubling (DARE only): needs an invertible (possibly indefinite)
    /// `R`; faster than QZ on small dense problems (1.2–2.7× at 8–40 states, `BENCHMARKS.md`).
    Doubling,
    /// Doubling first; QZ when doubling fails (singular `R`, breakdown, no convergence, not
    /// stabilizing, or residual above `accept_residual`). For the CARE: QZ.
    Auto,
}

/// Which half-plane / disk is "stable".
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Domain {
    Continuous,
    Discrete,
}

impl Domain {
    /// The equation's name in error messages.
    pub(crate) fn equation(self) -> &'static str {
        match self {
            Domain::Continuous => "CARE",
            Domain::Discrete => "DARE",
        }
    }

    /// The Newton correction `E` at `X_k`: the Fréchet derivative of `Res` at `X_k` is
    /// `E ↦ A_kᵀE + EA_k` (CARE, a Lyapunov equation) or `E ↦ A_kᵀEA_k − E` (DARE, a Stein
    /// equation), with `A_k = A − BK(X_k)`; `E` solves `derivative(E) + Res(X_k) = 0`.
    fn newton_correction(self, ev: &Evaluation) -> Result<Mat<f64>, LtiError> {
        match self {
            Domain::Continuous => lyap(ev.closed_loop.transpose(), ev.res.as_ref()),
            Domain::Discrete => dlyap(ev.closed_loop.transpose(), ev.res.as_ref()),
        }
    }

    /// How stable the closed-loop `poles` are, as `(name, value, bound)`: stable iff
    /// `value < bound` (spectral abscissa < 0, or spectral radius < 1).
    fn stability(self, poles: &[Complex64]) -> (&'static str, f64, f64) {
        match self {
            Domain::Continuous => (
                "spectral abscissa",
                poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max),
                0.0,
            ),
            Domain::Discrete => (
                "spectral radius",
                poles.iter().map(|z| z.norm()).fold(0.0, f64::max),
                1.0,
            ),
        }
    }
}

/// The equation at a candidate solution `X`: the gain `K(X)`, the closed loop `A − BK` and the
/// residual `Res(X)` (symmetrized) with its size relative to the equation's terms.
pub(crate) struct Evaluation {
    pub gain: Mat<f64>,
    pub closed_loop: Mat<f64>,
    pub res: Mat<f64>,
    pub rel: f64,
}

impl Evaluation {
    /// From the gain, the residual and the sum `scale` of the Frobenius norms of the terms.
    pub(crate) fn new(d: Data<'_>, gain: Mat<f64>, res: Mat<f64>, scale: f64) -> Self {
        let rel = res.norm_l2() / scale.max(f64::MIN_POSITIVE);
        let closed_loop = d.a - d.b * &gain;
        Evaluation {
            gain,
            closed_loop,
            res: symmetrize(&res),
            rel,
        }
    }
}

/// What one algebraic Riccati equation adds to the shared machinery: its stability domain
/// and its residual.
pub(crate) trait Equation {
    const DOMAIN: Domain;
    /// Gain, closed loop and residual of the equation with data `d` at `x`.
    fn evaluate(d: Data<'_>, x: &Mat<f64>) -> Result<Evaluation, LtiError>;
}

/// Newton refinement of a subspace solution `x` of the `scaled` problem, then the checks in
/// the caller's coordinates (data `d`): `A − BK` stable and the relative residual at most
/// `accept_residual`.
///
/// Refinement stops at `newton_tolerance`, after `newton_steps`, or as soon as a step fails
/// to halve the residual (keeping that step only if it reduced it): Newton converges
/// quadratically from a good start, so a step that does not halve the residual has reached
/// rounding level.
pub(crate) fn refined_solution<E: Equation>(
    d: Data<'_>,
    scaled: &Scaled<'_>,
    mut x: Mat<f64>,
    rcond: f64,
    method: RiccatiMethod,
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, LtiError> {
    let equation = E::DOMAIN.equation();
    let ds = scaled.data();
    let mut ev = E::evaluate(ds, &x)?;
    for _ in 0..options.newton_steps {
        if ev.rel <= options.newton_tolerance {
            break;
        }
        let Ok(e) = E::DOMAIN.newton_correction(&ev) else {
            break;
        };
        let x_new = symmetrize(&(&x + &e));
        let Ok(ev_new) = E::evaluate(ds, &x_new) else {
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
    let x = unscale_solution(&x, &scaled.d);
    let ev = E::evaluate(d, &x)?;
    let poles = eigenvalues(ev.closed_loop.as_ref(), "closed-loop poles A − BK")?;
    let (measure, value, bound) = E::DOMAIN.stability(&poles);
    if !(value < bound) {
        return Err(LtiError::NoStabilizingSolution {
            equation,
            reason: format!(
                "the computed solution gives {measure} {value} of A − BK (must be < {bound})"
            ),
        });
    }
    if !(ev.rel <= options.accept_residual) {
        return Err(LtiError::NoStabilizingSolution {
            equation,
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

/// Eliminate the last `k` (input) columns of the `(2n + k)`-dimensional extended pencil by an
/// orthogonal compression: with `[B; −S; R] = Q [R₀; 0]`, the `2n × 2n` pencil
/// `Wᵀ M[:, :2n] − λ Wᵀ L[:, :2n]`, `W` = the last `2n` columns of `Q`, has the same finite
/// eigenvalues and the same (state, costate) deflating subspaces.
pub(crate) fn compress(
    m: Mat<f64>,
    l: Mat<f64>,
    n: usize,
    k: usize,
    equation: &'static str,
) -> Result<(Mat<f64>, Mat<f64>), LtiError> {
    let dim = 2 * n + k;
    debug_assert!(m.nrows() == dim && m.ncols() == dim);
    if k == 0 {
        return Ok((m, l));
    }
    let last = m.as_ref().submatrix(0, 2 * n, dim, k);
    let qr = crate::decompositions::qr(last);
    let r = qr.R();
    let rmax = (0..k).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let rmin = (0..k)
        .map(|i| r[(i, i)].abs())
        .fold(f64::INFINITY, f64::min);
    if !(rmin > 1e2 * f64::EPSILON * (dim as f64) * rmax.max(f64::MIN_POSITIVE)) {
        return Err(LtiError::NoStabilizingSolution {
            equation,
            reason: format!(
                "the input block [B; −S; R] of the extended pencil has rank < m = {k} \
                 (pivot ratio {:e}); the problem is degenerate",
                if rmax > 0.0 { rmin / rmax } else { 0.0 }
            ),
        });
    }
    let qf = crate::decompositions::q_factor(&qr);
    let w = qf.as_ref().submatrix(0, k, dim, 2 * n);
    Ok((
        w.transpose() * m.as_ref().submatrix(0, 0, dim, 2 * n),
        w.transpose() * l.as_ref().submatrix(0, 0, dim, 2 * n),
    ))
}

/// The data `(A, B, Q, R, S)` of one Riccati equation (`S = 0` when the caller gave none).
#[derive(Clone, Copy)]
pub(crate) struct Data<'a> {
    pub a: MatRef<'a, f64>,
    pub b: MatRef<'a, f64>,
    pub q: MatRef<'a, f64>,
    pub r: MatRef<'a, f64>,
    pub s: MatRef<'a, f64>,
}

/// The extended pencil `M − λL` of the equation of `domain` in the variables `(x, λ, u)`.
///
/// The state and input block columns of `M`, `[A; −Q; Sᵀ]` and `[B; −S; R]`, are those of
/// both equations; the costate column and `L` tell them apart:
/// - CARE (Hamiltonian): `M[:, λ] = [0; −Aᵀ; Bᵀ]`, `L = diag(I, I, 0)`;
/// - DARE (symplectic): `M[:, λ] = [0; I; 0]`, `L = [[I, 0, 0], [0, Aᵀ, 0], [0, −Bᵀ, 0]]`,
///   whose finite eigenvalues are the zeros of the Popov function
///   `Φ(z) = [(z⁻¹I − A)⁻¹B; I]ᵀ [[Q, S], [Sᵀ, R]] [(zI − A)⁻¹B; I]`.
pub(crate) fn extended_pencil(d: Data<'_>, domain: Domain) -> (Mat<f64>, Mat<f64>) {
    let (n, m) = (d.a.nrows(), d.b.ncols());
    let dim = 2 * n + m;
    let mut mm = Mat::<f64>::zeros(dim, dim);
    let mut ll = Mat::<f64>::zeros(dim, dim);
    mm.as_mut().submatrix_mut(0, 0, n, n).copy_from(d.a);
    mm.as_mut().submatrix_mut(0, 2 * n, n, m).copy_from(d.b);
    mm.as_mut().submatrix_mut(n, 0, n, n).copy_from(-d.q);
    mm.as_mut().submatrix_mut(n, 2 * n, n, m).copy_from(-d.s);
    mm.as_mut()
        .submatrix_mut(2 * n, 0, m, n)
        .copy_from(d.s.transpose());
    mm.as_mut().submatrix_mut(2 * n, 2 * n, m, m).copy_from(d.r);
    for i in 0..n {
        ll[(i, i)] = 1.0;
    }
    match domain {
        Domain::Continuous => {
            mm.as_mut()
                .submatrix_mut(n, n, n, n)
                .copy_from(-d.a.transpose());
            mm.as_mut()
                .submatrix_mut(2 * n, n, m, n)
                .copy_from(d.b.transpose());
            for i in n..2 * n {
                ll[(i, i)] = 1.0;
            }
        }
        Domain::Discrete => {
            for i in n..2 * n {
                mm[(i, i)] = 1.0;
            }
            ll.as_mut()
                .submatrix_mut(n, n, n, n)
                .copy_from(d.a.transpose());
            ll.as_mut()
                .submatrix_mut(2 * n, n, m, n)
                .copy_from(-d.b.transpose());
        }
    }
    (mm, ll)
}

/// Stabilizing `X` from the stable deflating subspace of the [`extended_pencil`] of `d`
/// (its input block compressed away). Returns `(X, rcond)`.
pub(crate) fn pencil_solution(d: Data<'_>, domain: Domain) -> Result<(Mat<f64>, f64), LtiError> {
    let (n, k) = (d.a.nrows(), d.b.ncols());
    let equation = domain.equation();
    let (m, l) = extended_pencil(d, domain);
    let (mc, lc) = compress(m, l, n, k, equation)?;
    let mut f = qz(
        to_complex(mc.as_ref()).as_ref(),
        to_complex(lc.as_ref()).as_ref(),
    )?;
    let select: Vec<bool> = f
        .pairs()
        .iter()
        .map(|&(a, b)| match domain {
            Domain::Continuous => b.norm() > 0.0 && (a * b.conj()).re < 0.0,
            Domain::Discrete => a.norm() < b.norm(),
        })
        .collect();
    let count = reorder(&mut f, &select);
    if count != n {
        return Err(LtiError::NoStabilizingSolution {
            equation,
            reason: format!(
                "the pencil has {count} stable eigenvalues, {n} are needed (eigenvalues on the \
                 {} or a non-stabilizable/non-detectable problem)",
                match domain {
                    Domain::Continuous => "imaginary axis",
                    Domain::Discrete => "unit circle",
                }
            ),
        });
    }
    let u1 = f.z.as_ref().submatrix(0, 0, n, n).to_owned();
    let u2 = f.z.as_ref().submatrix(n, 0, n, n).to_owned();
    let sv = singular_values(real_and_imag_stack(u1.as_ref()).as_ref(), "SVD of U₁")?;
    let rcond = if sv.is_empty() {
        1.0
    } else {
        sv[sv.len() - 1] / sv[0].max(f64::MIN_POSITIVE)
    };
    // X U₁ = U₂  ⇔  U₁ᵀ Xᵀ = U₂ᵀ
    let xt = solve_c(
        u1.transpose(),
        u2.transpose(),
        "U₁ (basis of the stable deflating subspace)",
        "the stable subspace is not a graph over the state: no stabilizing solution",
    )
    .map_err(|e| LtiError::NoStabilizingSolution {
        equation,
        reason: e.to_string(),
    })?;
    let x = xt.transpose().to_owned();
    let xr = real_part(x.as_ref());
    let scale = xr.norm_max().max(f64::MIN_POSITIVE);
    // The exact stabilizing solution is real. A small imaginary part is rounding of an
    // ill-conditioned subspace and is dropped (Newton refinement and the final residual and
    // stability checks judge the result); an O(1) one means the selected subspace is not
    // conjugation-invariant, i.e. eigenvalues sit on the stability boundary.
    if max_imag(x.as_ref()) > 1e-2 * scale {
        return Err(LtiError::NoStabilizingSolution {
            equation,
            reason: format!(
                "the computed solution has an imaginary part {:e} relative to its size \
                 (eigenvalues at the stability boundary)",
                max_imag(x.as_ref()) / scale
            ),
        });
    }
    Ok((symmetrize(&xr), rcond))
}

/// `[Re U; Im U]`-type real embedding `[[Re, −Im], [Im, Re]]` whose singular values are
/// those of the complex matrix (each twice).
fn real_and_imag_stack(u: MatRef<'_, Complex64>) -> Mat<f64> {
    let (r, c) = (u.nrows(), u.ncols());
    Mat::from_fn(2 * r, 2 * c, |i, j| {
        let z = u[(i % r, j % c)];
        match (i < r, j < c) {
            (true, true) | (false, false) => z.re,
            (true, false) => -z.im,
            (false, true) => z.im,
        }
    })
}

/// The checked data of one call, owning the cross weight `S` (zero when the caller gave none).
pub(crate) struct Problem<'a> {
    a: MatRef<'a, f64>,
    b: MatRef<'a, f64>,
    q: MatRef<'a, f64>,
    r: MatRef<'a, f64>,
    s: Mat<f64>,
}

impl<'a> Problem<'a> {
    /// Check `A` n×n, `B` n×m, `Q` n×n symmetric, `R` m×m symmetric, `S` n×m; all finite.
    pub(crate) fn new(
        a: MatRef<'a, f64>,
        b: MatRef<'a, f64>,
        q: MatRef<'a, f64>,
        r: MatRef<'a, f64>,
        s: Option<MatRef<'_, f64>>,
    ) -> Result<Self, LtiError> {
        use crate::dense::{check, check_symmetric};
        let n = a.nrows();
        let m = b.ncols();
        check("A", a, n, n)?;
        check("B", b, n, m)?;
        check("Q", q, n, n)?;
        check("R", r, m, m)?;
        if let Some(s) = s {
            check("S", s, n, m)?;
        }
        check_symmetric("Q", q)?;
        check_symmetric("R", r)?;
        let s = s.map(|s| s.to_owned()).unwrap_or_else(|| Mat::zeros(n, m));
        Ok(Problem { a, b, q, r, s })
    }

    pub(crate) fn data(&self) -> Data<'_> {
        Data {
            a: self.a,
            b: self.b,
            q: self.q,
            r: self.r,
            s: self.s.as_ref(),
        }
    }
}

/// Options of [`crate::dare_with`] and [`crate::care_with`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RiccatiOptions {
    /// Maximum number of Newton refinement steps after the subspace solution (default 8:
    /// Newton converges quadratically from the subspace solution, 1–3 steps are typical;
    /// refinement also stops as soon as a step fails to halve the residual).
    pub newton_steps: usize,
    /// Relative residual above which the solution is refused with
    /// [`LtiError::NoStabilizingSolution`] (default √ε ≈ 1.5e-8: a stabilizing solution of
    /// a well-posed equation refines to ~n·ε). `f64::INFINITY` returns every stabilizing
    /// solution with its residual and leaves the judgement to the caller (useful near
    /// γ_opt in H∞ synthesis, where the equation becomes ill-conditioned but the
    /// controller may still be verified directly).
    pub accept_residual: f64,
    /// Subspace method (default [`RiccatiMethod::Qz`]); absent in serialized options means
    /// the default.
    #[serde(default)]
    pub method: RiccatiMethod,
    /// Newton refinement stops once the relative residual is at most this (default 4ε:
    /// refine to rounding level). A caller that only needs, say, a 1e-10 backward error can
    /// skip the Newton steps (each one a Stein equation, the dominant cost after doubling)
    /// when the subspace solution is already that good.
    #[serde(default = "default_newton_tolerance")]
    pub newton_tolerance: f64,
}

fn default_newton_tolerance() -> f64 {
    4.0 * f64::EPSILON
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        Self {
            newton_steps: 8,
            accept_residual: 1.5e-8,
            method: RiccatiMethod::Qz,
            newton_tolerance: default_newton_tolerance(),
        }
    }
}

impl RiccatiOptions {
    /// Check the option values.
    pub fn validate(&self) -> Result<(), LtiError> {
        if !(self.accept_residual > 0.0) {
            return Err(LtiError::InvalidParameter {
                name: "accept_residual",
                value: format!("{}", self.accept_residual),
                allowed: "> 0 (f64::INFINITY accepts any residual)".into(),
            });
        }
        if !(self.newton_tolerance >= 0.0) {
            return Err(LtiError::InvalidParameter {
                name: "newton_tolerance",
                value: format!("{}", self.newton_tolerance),
                allowed: ">= 0 (0 refines for all newton_steps while a step halves the residual)"
                    .into(),
            });
        }
        Ok(())
    }
}

/// A Riccati problem in scaled state coordinates `x = D x̃` (see
/// [`crate::balance::riccati_scaling`]): `Ã = D⁻¹AD`, `B̃ = D⁻¹B`, `Q̃ = DQD`, `S̃ = DS`,
/// whose solution is `X̃ = DXD`. Powers of two keep the transformation exact.
pub(crate) struct Scaled<'a> {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub q: Mat<f64>,
    pub r: MatRef<'a, f64>,
    pub s: Mat<f64>,
    pub d: Vec<f64>,
}

impl Scaled<'_> {
    /// The scaled data `(Ã, B̃, Q̃, R, S̃)`.
    pub(crate) fn data(&self) -> Data<'_> {
        Data {
            a: self.a.as_ref(),
            b: self.b.as_ref(),
            q: self.q.as_ref(),
            r: self.r,
            s: self.s.as_ref(),
        }
    }
}

pub(crate) fn scale_problem(data: Data<'_>) -> Scaled<'_> {
    let Data { a, b, q, r, s } = data;
    let d = crate::balance::riccati_scaling(a, b, q);
    let (n, m) = (a.nrows(), b.ncols());
    Scaled {
        a: Mat::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]),
        b: Mat::from_fn(n, m, |i, j| b[(i, j)] / d[i]),
        q: Mat::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]),
        r,
        s: Mat::from_fn(n, m, |i, j| s[(i, j)] * d[i]),
        d,
    }
}

/// `X = D⁻¹ X̃ D⁻¹`.
pub(crate) fn unscale_solution(x: &Mat<f64>, d: &[f64]) -> Mat<f64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] / (d[i] * d[j]))
}

/// [`crate::care_with`] or [`crate::dare_with`].
#[cfg(test)]
pub(crate) type Solver = fn(
    MatRef<'_, f64>,
    MatRef<'_, f64>,
    MatRef<'_, f64>,
    MatRef<'_, f64>,
    Option<MatRef<'_, f64>>,
    &RiccatiOptions,
) -> Result<RiccatiSolution, LtiError>;

/// `solver` on owned matrices without cross weight, by `method` (unit tests).
#[cfg(test)]
pub(crate) fn solve_owned(
    solver: Solver,
    [a, b, q, r]: [&Mat<f64>; 4],
    options: &RiccatiOptions,
) -> Result<RiccatiSolution, LtiError> {
    solver(
        a.as_ref(),
        b.as_ref(),
        q.as_ref(),
        r.as_ref(),
        None,
        options,
    )
}
