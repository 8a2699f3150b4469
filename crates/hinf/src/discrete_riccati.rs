//! Discrete-time H∞ sub-optimal central controller at a fixed γ by two Riccati equations
//! with indefinite weights (Green & Limebeer, *Linear Robust Control*, 1995, ch. 8; the
//! same route as SLICOT SB10DD, written from the formulas).
//!
//! With `D₁ = [D₁₁ D₁₂]`, `B = [B₁ B₂]`, the X-equation is the DARE
//! $$ X = A^\top X A - (A^\top X B + C_1^\top D_1) R^{-1} (\cdot)^\top + C_1^\top C_1,\quad
//!    R = D_1^\top D_1 - \mathrm{diag}(\gamma^2 I, 0) + B^\top X B
//!      = \begin{bmatrix} R_1 & R_2^\top \\ R_2 & R_3 \end{bmatrix}, $$
//! admissible when `X ⪰ 0` is stabilizing, `R₃ > 0` and `∇ = R₁ − R₂ᵀR₃⁻¹R₂ < 0`.
//! Factor `R₃ = V₁₂ᵀV₁₂`, `−∇ = V₂₁ᵀV₂₁`; with `[L₁; L₂] = D₁ᵀC₁ + BᵀXA` the
//! "worst disturbance" change of variables gives the transformed filtering problem
//! `Ã = A + B₁V₂₁⁻¹ L̃_∇`, `B̃₁ = γ B₁ V₂₁⁻¹`,
//! `C̃ = [V₁₂⁻ᵀL₂; C₂] + [V₁₂⁻ᵀR₂; D₂₁]V₂₁⁻¹ L̃_∇`, `D̃ = γ[V₁₂⁻ᵀR₂; D₂₁]V₂₁⁻¹`,
//! `L̃_∇ = V₂₁⁻ᵀ(L₁ − R₂ᵀR₃⁻¹L₂)`, whose dual DARE in `Z` (weight
//! `S = D̃D̃ᵀ − diag(γ²I, 0) + C̃ZC̃ᵀ`) must have a stabilizing `Z ⪰ 0` with `S₃ > 0` and
//! `S₁ − S₂S₃⁻¹S₂ᵀ < 0`. The central controller follows in closed form, then the
//! loop transformation for `D₂₂ ≠ 0`.
#![allow(non_snake_case)]

use crate::linalg::{
    eye, hcat, is_pos_def, rcond, scale, solve, sym, sym_eigenvalues, tr, vcat, zeros,
};
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::{Mat, Side};
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// Reciprocal condition numbers of the matrices inverted by the fixed-γ solver (the same
/// quantities SLICOT SB10DD reports in RCOND(1..6)), and the stability margins `1 − ρ` of
/// the X- and Y-Riccati closed loops (in place of SB10DD's RCOND(7..8) estimates).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Conditioning {
    pub r3: f64,
    pub nabla: f64,
    pub v21: f64,
    pub st3: f64,
    pub v12: f64,
    pub im2_plus_dkhat_d22: f64,
    pub x_closed_loop_margin: f64,
    pub y_closed_loop_margin: f64,
    /// Backward errors of the two Riccati solutions (`lti::dare`'s measure).
    pub x_residual: f64,
    pub y_residual: f64,
    /// Coupling margin `1 − ρ(XY)/γ²` (positive when the coupling condition holds).
    pub coupling_margin: f64,
}

/// Result of the fixed-γ solve.
#[derive(Debug, Clone)]
pub struct CentralController {
    pub controller: StateSpace,
    pub x: Mat<f64>,
    /// Stabilizing solution of the filtering Riccati equation (the dual plant's X).
    pub y: Mat<f64>,
    pub z: Mat<f64>,
    pub conditioning: Conditioning,
}

fn not_admissible(gamma: f64, reason: impl Into<String>) -> HinfError {
    HinfError::NotAdmissible {
        gamma,
        reason: reason.into(),
    }
}

/// The stabilizing DARE solution by `lti::dare_continued` (the γ iteration's policy:
/// warm-started Newton, unrefined doubling, shifted doubling, QZ), its failure named for
/// the diagnostics.
#[allow(clippy::too_many_arguments)]
fn solve_dare(
    which: &str,
    gamma: f64,
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    L: &Mat<f64>,
    warm: Option<&Mat<f64>>,
) -> Result<lti::DareStep, HinfError> {
    let (a, b, q, r, l) = (A.as_ref(), B.as_ref(), Q.as_ref(), R.as_ref(), L.as_ref());
    lti::dare_continued(a, b, q, r, l, warm.map(|w| w.as_ref())).map_err(|e| {
        let reason = match e {
            lti::LtiError::NoConvergence { detail, .. } => {
                format!("no stabilizing solution (doubling: {detail})")
            }
            lti::LtiError::NoStabilizingSolution { reason, .. } => reason,
            e => e.to_string(),
        };
        not_admissible(gamma, format!("{which}-Riccati equation: {reason}"))
    })
}

/// Bounded-real certificate: for a Schur-stable `(A, B, C, D)`, `‖G‖∞ < γ` iff the DARE
/// `X = AᵀXA + CᵀC + (AᵀXB + CᵀD)(γ²I − DᵀD − BᵀXB)⁻¹(·)ᵀ` has a stabilizing solution
/// `X ⪰ 0` with `γ²I − DᵀD − BᵀXB > 0` (discrete bounded real lemma). `Ok(true)` only when
/// that is established numerically; `Ok(false)` when it fails or cannot be decided.
pub fn bounded_real_certificate(sys: &StateSpace, gamma: f64) -> bool {
    let (A, B, C, D) = (&sys.a, &sys.b, &sys.c, &sys.d);
    let mut R = tr(D.as_ref()) * D;
    for i in 0..R.nrows() {
        R[(i, i)] -= gamma * gamma;
    }
    let Q = tr(C.as_ref()) * C;
    let L = tr(C.as_ref()) * D;
    // Doubling only (no QZ fallback): a certificate that is not quickly established is
    // reported as not established; the unrefined doubling residual must be below 1e-8
    // (no Newton steps, for speed as in `solve_dare`).
    let Ok(s) = lti::dare_with(
        A.as_ref(),
        B.as_ref(),
        sym(&Q).as_ref(),
        sym(&R).as_ref(),
        Some(L.as_ref()),
        &lti::RiccatiOptions {
            method: lti::RiccatiMethod::Doubling,
            accept_residual: 1e-8,
            newton_steps: 0,
            ..lti::RiccatiOptions::default()
        },
    ) else {
        return false;
    };
    let Rx = &R + tr(B.as_ref()) * &s.x * B;
    let neg = scale(&Rx, -1.0);
    let ev = sym_eigenvalues(&s.x).unwrap_or_default();
    let xmin_ok = ev
        .first()
        .is_none_or(|v| *v >= -1e-9 * ev.last().copied().unwrap_or(1.0).abs().max(1.0));
    xmin_ok && is_pos_def(&neg)
}

/// Lower Cholesky factor `L` (`M = L Lᵀ`) or `None` if `M` is not positive definite.
fn chol(M: &Mat<f64>) -> Option<Mat<f64>> {
    if M.nrows() == 0 {
        return Some(zeros(0, 0));
    }
    lti::decompositions::llt(sym(M).as_ref(), Side::Lower)
        .ok()
        .map(|f| f.L().to_owned())
}

/// `M ⪰ 0` up to rounding: `M + τI` must have a Cholesky factor, `τ = 1e-9 · max(‖M‖_F, 1)`,
/// i.e. `λ_min(M) > −τ` (the former eigenvalue test used `1e-9 · max(λ_max, 1)`; the
/// Frobenius norm bounds `λ_max` within `√n`). One Cholesky instead of a symmetric
/// eigendecomposition, at each γ of the search.
pub(crate) fn psd_ok(which: &str, M: &Mat<f64>, gamma: f64) -> Result<(), HinfError> {
    let tau = 1e-9 * M.norm_l2().max(1.0);
    let mut shifted = sym(M);
    for i in 0..shifted.nrows() {
        shifted[(i, i)] += tau;
    }
    if !is_pos_def(&shifted) {
        let ev = sym_eigenvalues(M).unwrap_or_default();
        return Err(not_admissible(
            gamma,
            format!(
                "{which} is not positive semidefinite (smallest eigenvalue {:.3e}, tolerance {tau:.3e})",
                ev.first().copied().unwrap_or(f64::NAN)
            ),
        ));
    }
    Ok(())
}

/// The X-equation and its full-information conditions.
pub(crate) struct XEquation {
    x: lti::DareStep,
    r3: Mat<f64>,
    neg_nabla: Mat<f64>,
}

/// The γ-independent data of an X-equation (of a plant, or of its dual for the
/// Y-equation): formed once per γ search instead of at every γ, the same products of the
/// same operands, so every equation is bit for bit the one formed from the plant directly.
pub(crate) struct XData {
    a: Mat<f64>,
    /// `[B₁ B₂]` and its transpose
    b: Mat<f64>,
    bt: Mat<f64>,
    /// `D₁ᵀD₁`, `C₁ᵀC₁`, `C₁ᵀD₁`, `D₁ᵀC₁` (`D₁ = [D₁₁ D₁₂]`)
    d1td1: Mat<f64>,
    q: Mat<f64>,
    lx: Mat<f64>,
    d1tc1: Mat<f64>,
    m1: usize,
    m2: usize,
}

impl XData {
    pub(crate) fn of(p: &GeneralizedPlant) -> Self {
        let b = p.blocks();
        let D1 = hcat(&b.d11, &b.d12);
        let B = hcat(&b.b1, &b.b2);
        XData {
            d1td1: tr(D1.as_ref()) * &D1,
            q: tr(b.c1.as_ref()) * &b.c1,
            lx: tr(b.c1.as_ref()) * &D1,
            d1tc1: tr(D1.as_ref()) * &b.c1,
            bt: tr(B.as_ref()),
            b: B,
            a: b.a,
            m1: p.nw(),
            m2: p.ncon,
        }
    }
}

/// The [`XData`] of a plant's X- and Y-equations (the latter that of its [`dual`]).
pub(crate) struct Equations {
    pub(crate) x: XData,
    pub(crate) y: XData,
}

impl Equations {
    pub(crate) fn of(p: &GeneralizedPlant) -> Result<Self, HinfError> {
        Ok(Equations {
            x: XData::of(p),
            y: XData::of(&dual(p)?),
        })
    }
}

fn x_equation(
    d: &XData,
    gamma: f64,
    which: &str,
    warm: Option<&Mat<f64>>,
) -> Result<XEquation, HinfError> {
    let (m1, m2) = (d.m1, d.m2);
    let B = &d.b;
    let mut R0 = d.d1td1.clone();
    for i in 0..m1 {
        R0[(i, i)] -= gamma * gamma;
    }
    let xs = solve_dare(which, gamma, &d.a, B, &d.q, &R0, &d.lx, warm)?;
    psd_ok(which, &xs.x, gamma)?;
    let R = sym(&(&R0 + &d.bt * &xs.x * B));
    let R1 = R.as_ref().submatrix(0, 0, m1, m1).to_owned();
    let R2 = R.as_ref().submatrix(m1, 0, m2, m1).to_owned();
    let R3 = R.as_ref().submatrix(m1, m1, m2, m2).to_owned();
    let L3 = chol(&R3).ok_or_else(|| {
        not_admissible(
            gamma,
            format!("{which}-equation: R3 = D12'D12 + B2'X B2 is not positive definite"),
        )
    })?;
    let R2t = solve(&L3, &R2).ok_or_else(|| not_admissible(gamma, "R3 is singular"))?;
    let neg_nabla = &tr(R2t.as_ref()) * &R2t - &R1;
    if chol(&neg_nabla).is_none() {
        return Err(not_admissible(
            gamma,
            format!("{which}-equation: Nabla = R1 - R2' R3^-1 R2 is not negative definite (gamma below the {} bound)",
                if which == "X" { "full-information" } else { "output-estimation" }),
        ));
    }
    Ok(XEquation {
        x: xs,
        r3: R3,
        neg_nabla,
    })
}

/// The full-information conditions alone at level γ: the X-equation has a stabilizing
/// solution `X ⪰ 0` with `R₃ > 0` and `∇ < 0`. They are necessary for any output-feedback
/// controller with `‖T_zw‖∞ < γ` (a controller that only sees `y` does no better than one
/// that sees `x` and `w`), so a γ that fails them lies below γ_opt, and the γ search can
/// locate their boundary with one Riccati equation per step. Returns the closed-loop
/// margin `1 − ρ(A − BK_X)`.
pub fn full_information_margin(p: &GeneralizedPlant, gamma: f64) -> Result<f64, HinfError> {
    Ok(full_information(p, gamma)?.margin())
}

/// [`full_information_margin`] keeping the solution, for [`central_controller_with`].
pub(crate) fn full_information(p: &GeneralizedPlant, gamma: f64) -> Result<XEquation, HinfError> {
    x_equation(&XData::of(p), gamma, "X", None)
}

impl XEquation {
    /// `1 − ρ(A − BK_X)`.
    pub(crate) fn margin(&self) -> f64 {
        1.0 - self.x.spectral_radius
    }
}

/// The dual plant `Pᵀ = (Aᵀ, Cᵀ, Bᵀ, Dᵀ)` (inputs and outputs exchanged): its X-equation
/// is the filtering Riccati equation `Y` of `P`.
pub(crate) fn dual(p: &GeneralizedPlant) -> Result<GeneralizedPlant, HinfError> {
    let s = &p.sys;
    let d = StateSpace::new(
        tr(s.a.as_ref()),
        tr(s.c.as_ref()),
        tr(s.b.as_ref()),
        tr(s.d.as_ref()),
        s.sample_time,
    )?;
    GeneralizedPlant::new(d, p.ncon, p.nmeas)
}

/// The central discrete-time H∞ controller at level γ (see the module docs). The plant
/// must be discrete; rank conditions on `D₁₂`, `D₂₁` are the caller's (see
/// [`crate::assumptions`]).
///
/// `Z` is not obtained from its own Riccati equation (whose solution grows like
/// `1/(γ − γ_opt)` and becomes too ill-conditioned to solve near γ_opt) but from the
/// identity `Z = Y (I − γ⁻² X Y)⁻¹`, where `Y` is the X-equation of the dual plant; the
/// coupling condition is `ρ(XY) < γ²`. (Checked against the Z-equation solved directly:
/// equal to 1e-13 relative on SB10DD's example at γ = 200.)
pub fn central_controller(
    p: &GeneralizedPlant,
    gamma: f64,
) -> Result<CentralController, HinfError> {
    central_controller_from(p, gamma, None)
}

/// [`central_controller`] with the filtering Riccati solution `Y` of a neighbouring γ as
/// the Newton start for this γ's `Y` (the γ search passes the last accepted one). On the
/// 17-state benchmark the doubling iteration breaks down on the Y-equation and QZ costs
/// ~1.5 ms, against two or three Smith-solved Newton steps from the neighbour. The
/// X-equation is always solved from scratch: near γ_opt its closed loop approaches the unit
/// circle, where Newton slows down and doubling (~15 steps) is as fast.
pub fn central_controller_from(
    p: &GeneralizedPlant,
    gamma: f64,
    y_start: Option<&Mat<f64>>,
) -> Result<CentralController, HinfError> {
    central_controller_with(p, gamma, None, y_start)
}

/// [`central_controller_from`] with the X-equation already solved at this γ (by
/// [`full_information`]) when available.
pub(crate) fn central_controller_with(
    p: &GeneralizedPlant,
    gamma: f64,
    xe: Option<XEquation>,
    y_start: Option<&Mat<f64>>,
) -> Result<CentralController, HinfError> {
    let pair = riccati_pair(&Equations::of(p)?, gamma, xe, None, y_start)?;
    controller_of_pair(p, gamma, pair)
}

/// The X- and Y-equations at one γ, both admissible, and `ρ(XY)`: everything of the
/// fixed-γ problem but the coupling condition `ρ(XY) < γ²` and the controller.
pub(crate) struct RiccatiPair {
    xe: XEquation,
    ye: XEquation,
    /// `ρ(XY)`.
    pub(crate) rho: f64,
}

impl RiccatiPair {
    pub(crate) fn x(&self) -> &Mat<f64> {
        &self.xe.x.x
    }
    pub(crate) fn y(&self) -> &Mat<f64> {
        &self.ye.x.x
    }
}

/// [`RiccatiPair`] at γ: the X-equation given (by [`full_information`]) or solved (by
/// Newton from `x_start` when given, else from scratch), the Y-equation by Newton from
/// `y_start` when given. `NotAdmissible` when either equation or its sign conditions fail.
pub(crate) fn riccati_pair(
    eq: &Equations,
    gamma: f64,
    xe: Option<XEquation>,
    x_start: Option<&Mat<f64>>,
    y_start: Option<&Mat<f64>>,
) -> Result<RiccatiPair, HinfError> {
    let xe = match xe {
        Some(x) => x,
        None => x_equation(&eq.x, gamma, "X", x_start)?,
    };
    let ye = x_equation(&eq.y, gamma, "Y", y_start)?;
    let rho =
        crate::linalg::spectral_radius(&(&xe.x.x * &ye.x.x)).ok_or(HinfError::EigenFailure)?;
    Ok(RiccatiPair { xe, ye, rho })
}

/// `dX/dγ` of the stabilizing solution of the X-equation of `p` at γ: differentiating
/// `X = AᵀXA + Q − Hᵀ R⁻¹ H` (`H = BᵀXA + Lᵀ`, `R = R₀(γ) + BᵀXB`,
/// `R₀ = D₁ᵀD₁ − diag(γ²I, 0)`) gives, with `K = R⁻¹H` and `A_K = A − BK`, the Stein equation
/// $$ X' = A_K^\top X' A_K + K^\top R_0' K, \qquad R_0' = -2\gamma\,\mathrm{diag}(I, 0), $$
/// i.e. `X' = −2γ Σ_j (A_Kᵀ)^j K₁ᵀK₁ A_K^j` with `K₁` the disturbance rows of `K` (so `X`
/// decreases with γ). `None` when the gain or the Stein series fails.
fn gamma_derivative(d: &XData, gamma: f64, X: &Mat<f64>) -> Option<Mat<f64>> {
    let m1 = d.m1;
    let B = &d.b;
    let mut R = &d.d1td1 + &d.bt * X * B;
    for i in 0..m1 {
        R[(i, i)] -= gamma * gamma;
    }
    let H = &d.bt * X * &d.a + &d.d1tc1;
    let K = solve(&sym(&R), &H)?;
    let AK = &d.a - B * &K;
    let K1 = K.as_ref().submatrix(0, 0, m1, K.ncols());
    let F = scale(&(K1.transpose() * K1), -2.0 * gamma);
    lti::stein_smith(AK.as_ref(), F.as_ref()).map(|e| sym(&e))
}

/// `dρ(XY)/dγ` at the pair's γ. With `X = RᵀR` (`R = diag(√s)Vᵀ` from `X = V diag(s) Vᵀ`),
/// `ρ = λ_max(RYRᵀ)` with unit eigenvector `q`; `u = Rᵀq` and `v = YRᵀq` are right and left
/// eigenvectors of `XY` with `vᵀu = ρ`, so for a simple eigenvalue
/// $$ \rho' = \frac{v^\top (X'Y + XY') u}{v^\top u}
///    = \frac{v^\top X' v}{\rho} + u^\top Y' u $$
/// (`Yu = v` and `vᵀX = qᵀRYRᵀR = ρuᵀ`), with `X'`, `Y'` from [`gamma_derivative`] on the plant and
/// on its dual. `None` when ρ = 0 or a factorization or Stein series fails.
pub(crate) fn coupling_slope(eq: &Equations, gamma: f64, pair: &RiccatiPair) -> Option<f64> {
    let n = eq.x.a.nrows();
    let (X, Y) = (pair.x(), pair.y());
    let ex = lti::decompositions::self_adjoint_eigen(sym(X).as_ref(), Side::Lower).ok()?;
    let s = ex.S().column_vector();
    let V = ex.U();
    let R = Mat::from_fn(n, n, |i, j| s[i].max(0.0).sqrt() * V[(j, i)]);
    let ey = lti::decompositions::self_adjoint_eigen(
        sym(&(&R * Y * tr(R.as_ref()))).as_ref(),
        Side::Lower,
    )
    .ok()?;
    let l = ey.S().column_vector();
    let k = (0..n).max_by(|&i, &j| l[i].total_cmp(&l[j]))?;
    let rho = l[k];
    if !(rho > 0.0 && rho.is_finite()) {
        return None;
    }
    let q = ey.U().col(k).to_owned();
    let u = tr(R.as_ref()) * &q;
    let v = Y * &u;
    let dX = gamma_derivative(&eq.x, gamma, X)?;
    let dY = gamma_derivative(&eq.y, gamma, Y)?;
    let quad = |m: &Mat<f64>, x: &faer::Col<f64>| x.transpose() * m * x;
    let d = quad(&dX, &v) / rho + quad(&dY, &u);
    d.is_finite().then_some(d)
}

/// The coupling condition and the central controller of an admissible [`RiccatiPair`].
pub(crate) fn controller_of_pair(
    p: &GeneralizedPlant,
    gamma: f64,
    pair: RiccatiPair,
) -> Result<CentralController, HinfError> {
    let RiccatiPair { xe, ye, rho } = pair;
    let n = p.nstates();
    let X = xe.x.x.clone();
    let Y = ye.x.x.clone();
    let XY = &X * &Y;
    if rho.is_nan() || rho >= gamma * gamma {
        return Err(not_admissible(
            gamma,
            format!(
                "spectral-radius coupling fails: rho(XY) = {rho:.6e} >= gamma^2 = {:.6e}",
                gamma * gamma
            ),
        ));
    }
    let M = eye(n) - scale(&XY, 1.0 / (gamma * gamma));
    let Z = sym(&crate::linalg::rsolve(&Y, &M)
        .ok_or_else(|| not_admissible(gamma, "I - XY/gamma^2 is singular"))?);
    psd_ok("Z", &Z, gamma)?;
    let mut c = controller_from(p, gamma, &xe, &X, &Z, ye.x.spectral_radius, ye.x.residual)?;
    c.conditioning.coupling_margin = 1.0 - rho / (gamma * gamma);
    c.y = Y;
    Ok(c)
}

fn controller_from(
    p: &GeneralizedPlant,
    gamma: f64,
    xe: &XEquation,
    X: &Mat<f64>,
    Z: &Mat<f64>,
    y_rho: f64,
    y_res: f64,
) -> Result<CentralController, HinfError> {
    let b = p.blocks();
    let (n, m1, m2, p2) = (p.nstates(), p.nw(), p.ncon, p.nmeas);
    let g2 = gamma * gamma;
    let D1 = hcat(&b.d11, &b.d12);
    let B = hcat(&b.b1, &b.b2);
    let R = sym(&({
        let mut R0 = tr(D1.as_ref()) * &D1;
        for i in 0..m1 {
            R0[(i, i)] -= g2;
        }
        R0
    } + tr(B.as_ref()) * X * &B));
    let R2 = R.as_ref().submatrix(m1, 0, m2, m1).to_owned();
    let R3 = xe.r3.clone();
    let neg_nabla = xe.neg_nabla.clone();
    let L3 = chol(&R3).ok_or_else(|| not_admissible(gamma, "R3 is not positive definite"))?;
    let R2t = solve(&L3, &R2).ok_or_else(|| not_admissible(gamma, "R3 is singular"))?;
    let Ln =
        chol(&neg_nabla).ok_or_else(|| not_admissible(gamma, "Nabla is not negative definite"))?;
    let LL = tr(D1.as_ref()) * &b.c1 + tr(B.as_ref()) * X * &b.a;
    let L1 = LL.as_ref().submatrix(0, 0, m1, n).to_owned();
    let L2 = LL.as_ref().submatrix(m1, 0, m2, n).to_owned();
    let L2t = solve(&L3, &L2).ok_or_else(|| not_admissible(gamma, "R3 is singular"))?;
    let Lnab = solve(&Ln, &(&L1 - tr(R2t.as_ref()) * &L2t))
        .ok_or_else(|| not_admissible(gamma, "Nabla is singular"))?;
    let Lnt = tr(Ln.as_ref()); // V21
                               // B̃₁ = B₁ V₂₁⁻¹ and D̃ = [R̃₂; D₂₁] V₂₁⁻¹ (right divisions by the upper factor V₂₁ = Lₙᵀ)
    let Bt1 = crate::linalg::rsolve(&b.b1, &Lnt)
        .ok_or_else(|| not_admissible(gamma, "V21 is singular"))?;
    let Dt = crate::linalg::rsolve(&vcat(&R2t, &b.d21), &Lnt)
        .ok_or_else(|| not_admissible(gamma, "V21 is singular"))?;
    let At = &b.a + &Bt1 * &Lnab;
    let Ct = vcat(&L2t, &b.c2) + &Dt * &Lnab;
    let Bt1s = scale(&Bt1, gamma);
    let Dts = scale(&Dt, gamma);

    let mut S0 = &Dts * tr(Dts.as_ref());
    for i in 0..m2 {
        S0[(i, i)] -= g2;
    }
    let St = sym(&(&S0 + &Ct * Z * tr(Ct.as_ref())));
    let St1 = St.as_ref().submatrix(0, 0, m2, m2).to_owned();
    let St2 = St.as_ref().submatrix(0, m2, m2, p2).to_owned();
    let St3 = St.as_ref().submatrix(m2, m2, p2, p2).to_owned();
    if !is_pos_def(&St3) {
        return Err(not_admissible(
            gamma,
            "St3 (filter weight of the Z-equation) is not positive definite",
        ));
    }
    let St2_St3i = crate::linalg::rsolve(&St2, &St3)
        .ok_or_else(|| not_admissible(gamma, "St3 is singular"))?;
    let schur = &St2_St3i * tr(St2.as_ref()) - &St1;
    if !is_pos_def(&schur) {
        return Err(not_admissible(
            gamma,
            "St1 - St2 St3^-1 St2' is not negative definite (coupling condition fails: gamma too small)",
        ));
    }
    let Ct1 = Ct.as_ref().submatrix(0, 0, m2, n).to_owned();
    let Ct2 = Ct.as_ref().submatrix(m2, 0, p2, n).to_owned();
    let Dt21s = Dts.as_ref().submatrix(m2, 0, p2, m1).to_owned();
    let Mt2 = &Bt1s * tr(Dt21s.as_ref()) + &At * Z * tr(Ct2.as_ref());
    let BK0 = crate::linalg::rsolve(&Mt2, &St3)
        .ok_or_else(|| not_admissible(gamma, "St3 is singular"))?;
    let V12 = tr(L3.as_ref());
    let DKh = scale(
        &solve(&V12, &St2_St3i).ok_or_else(|| not_admissible(gamma, "V12 is singular"))?,
        -1.0,
    );
    let CKh = scale(
        &solve(&V12, &(&Ct1 - &St2_St3i * &Ct2))
            .ok_or_else(|| not_admissible(gamma, "V12 is singular"))?,
        -1.0,
    );
    let AKh = &At + &b.b2 * &CKh - &BK0 * &Ct2;
    let BKh = &BK0 + &b.b2 * &DKh;
    // Loop transformation for D₂₂: u = (I + D̂_K D₂₂)⁻¹ (Ĉ_K x_K + D̂_K y).
    let Mk = eye(m2) + &DKh * &b.d22;
    let rc_mk = rcond(&Mk);
    let CK = solve(&Mk, &CKh).ok_or_else(|| not_admissible(gamma, "I + DKhat D22 is singular"))?;
    let DK = solve(&Mk, &DKh).ok_or_else(|| not_admissible(gamma, "I + DKhat D22 is singular"))?;
    let BD = &BKh * &b.d22;
    let AK = &AKh - &BD * &CK;
    let BK = &BKh - &BD * &DK;
    let controller = StateSpace::new(AK, BK, CK, DK, p.sys.sample_time)?;
    let conditioning = Conditioning {
        r3: rcond(&R3),
        nabla: rcond(&neg_nabla),
        v21: rcond(&Lnt),
        st3: rcond(&St3),
        v12: rcond(&V12),
        im2_plus_dkhat_d22: rc_mk,
        x_closed_loop_margin: 1.0 - xe.x.spectral_radius,
        y_closed_loop_margin: 1.0 - y_rho,
        x_residual: xe.x.residual,
        y_residual: y_res,
        coupling_margin: f64::NAN, // set by the caller, who knows ρ(XY)
    };
    Ok(CentralController {
        controller,
        x: X.clone(),
        y: Mat::zeros(0, 0), // set by the caller
        z: Z.clone(),
        conditioning,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (independent method: lti's QZ route, refined by Newton to 4ε): the
    // filtering equation of the γ-search benchmark (the X-equation of the dual of its
    // shifted plant) at γ = 1 has `Q − S R⁻¹ Sᵀ = 0` to rounding and an unstable
    // `A − B R⁻¹ Sᵀ`; doubling breaks down on it, the shifted doubling must give the
    // stabilizing solution. Both results are refined to a relative residual ≤ 1e-13; the
    // measured difference is 1.2e-14 relative; 1e-11 allows a condition number of 100.
    #[test]
    fn shifted_doubling_solves_the_equation_plain_doubling_breaks_down_on() {
        let sys = crate::hinfsyn::test_plants::benchmark_plant();
        let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
        let (shifted, _, _) = crate::regularize::shift_regularize(&p).unwrap();
        let d = dual(&shifted).unwrap();
        let b = d.blocks();
        let D1 = hcat(&b.d11, &b.d12);
        let B = hcat(&b.b1, &b.b2);
        let mut R = tr(D1.as_ref()) * &D1;
        for i in 0..d.nw() {
            R[(i, i)] -= 1.0;
        }
        let (R, Q) = (sym(&R), sym(&(tr(b.c1.as_ref()) * &b.c1)));
        let L = tr(b.c1.as_ref()) * &D1;
        let with = |method| {
            lti::dare_with(
                b.a.as_ref(),
                B.as_ref(),
                Q.as_ref(),
                R.as_ref(),
                Some(L.as_ref()),
                &lti::RiccatiOptions {
                    method,
                    ..lti::RiccatiOptions::default()
                },
            )
        };
        assert!(with(lti::RiccatiMethod::Doubling).is_err());
        let qz = with(lti::RiccatiMethod::Qz).unwrap().x;
        let s = solve_dare("Y", 1.0, &b.a, &B, &Q, &R, &L, None).unwrap();
        assert_eq!(s.route, lti::DareRoute::ShiftedDoubling);
        let rel = (&s.x - &qz).norm_l2() / qz.norm_l2();
        assert!(rel <= 1e-11, "relative difference {rel:e}");
        assert!(s.spectral_radius < 1.0);
    }

    // Reference (independent method): central finite differences of ρ(X(γ)Y(γ)) at
    // γ ± 1e-4 γ, on the shifted 17-state benchmark at γ = 1 (γ_opt ≈ 0.811, both equations
    // admissible). Truncation error ≈ ρ‴h²/6 ≈ 1e-8 relative for a smooth ρ, rounding
    // ≈ (residual 1e-13)/(1e-4) = 1e-9; 1e-6 leaves a margin of 100.
    #[test]
    fn coupling_slope_matches_finite_differences() {
        let sys = crate::hinfsyn::test_plants::benchmark_plant();
        let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
        let (p, _, _) = crate::regularize::shift_regularize(&p).unwrap();
        let g = 1.0;
        let h = 1e-4 * g;
        let eq = Equations::of(&p).unwrap();
        let rho = |g: f64| riccati_pair(&eq, g, None, None, None).unwrap().rho;
        let fd = (rho(g + h) - rho(g - h)) / (2.0 * h);
        let pair = riccati_pair(&eq, g, None, None, None).unwrap();
        let d = coupling_slope(&eq, g, &pair).unwrap();
        assert!(d < 0.0, "rho(XY) decreases with gamma: {d}");
        assert!(
            (d - fd).abs() <= 1e-6 * fd.abs(),
            "slope {d} finite differences {fd}"
        );
    }

    // Reference (definition): `psd_ok` accepts λ_min ≥ −1e-9 max(‖M‖_F, 1) and refuses
    // below. M = diag(1, −1e-12) is PSD to rounding, diag(1, −1e-6) is not.
    #[test]
    fn psd_test_tolerance() {
        assert!(psd_ok("M", &faer::mat![[1.0, 0.0], [0.0, -1e-12]], 1.0).is_ok());
        assert!(psd_ok("M", &faer::mat![[1.0, 0.0], [0.0, -1e-6]], 1.0).is_err());
        assert!(psd_ok("M", &zeros(0, 0), 1.0).is_ok());
    }
}
