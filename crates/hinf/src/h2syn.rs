//! H2-optimal output feedback by two Riccati equations: [`h2syn()`] dispatches on the plant's
//! sample time.
//!
//! # Discrete time (the SLICOT SB10ED problem)
//!
//! `D₁₁` enters only the feedthrough term `F₀` (as in SB10ED, whose DK this reproduces); in
//! discrete time `D₁₁` adds the constant `‖·‖_F²` term to the cost.
//!
//! $$ X = A^\top X A - (A^\top X B_2 + C_1^\top D_{12})(D_{12}^\top D_{12} + B_2^\top X B_2)^{-1}
//!        (\cdot)^\top + C_1^\top C_1, \qquad
//!    Y = A Y A^\top - (A Y C_2^\top + B_1 D_{21}^\top)(D_{21} D_{21}^\top + C_2 Y C_2^\top)^{-1}
//!        (\cdot)^\top + B_1 B_1^\top, $$
//! `F = −(D₁₂ᵀD₁₂ + B₂ᵀXB₂)⁻¹(B₂ᵀXA + D₁₂ᵀC₁)`, `F₀ = −(D₁₂ᵀD₁₂ + B₂ᵀXB₂)⁻¹(B₂ᵀXB₁ + D₁₂ᵀD₁₁)`,
//! `L = −(AYC₂ᵀ + B₁D₂₁ᵀ)(D₂₁D₂₁ᵀ + C₂YC₂ᵀ)⁻¹`, `L₀ = (FYC₂ᵀ + F₀D₂₁ᵀ)(D₂₁D₂₁ᵀ + C₂YC₂ᵀ)⁻¹`,
//! and the optimal controller (current-estimator form, Chen & Francis, *Optimal
//! Sampled-Data Control Systems*, §6.4)
//! `K = [A + B₂F + LC₂ − B₂L₀C₂, −(L − B₂L₀); F − L₀C₂, L₀]`, then the loop transformation
//! for `D₂₂ ≠ 0`.
//!
//! # Continuous time (Doyle, Glover, Khargonekar & Francis, IEEE TAC 34(8), 1989)
//!
//! Requirements, checked in this order and reported by name: `D₁₁ = 0` (the optimal
//! controller is strictly proper, so `T_zw(∞) = D₁₁` and any `D₁₁ ≠ 0` makes `‖T_zw‖₂`
//! infinite), `D₁₂` of full column rank and `D₂₁` of full row rank (so that the Riccati
//! weights `D₁₂ᵀD₁₂`, `D₂₁D₂₁ᵀ` are invertible), and stabilizing solutions of
//! $$ A^\top X + X A - (X B_2 + C_1^\top D_{12})(D_{12}^\top D_{12})^{-1}
//!        (B_2^\top X + D_{12}^\top C_1) + C_1^\top C_1 = 0, $$
//! $$ A Y + Y A^\top - (Y C_2^\top + B_1 D_{21}^\top)(D_{21} D_{21}^\top)^{-1}
//!        (C_2 Y + D_{21} B_1^\top) + B_1 B_1^\top = 0 $$
//! (which exist iff `(A, B₂)` is stabilizable, `(C₂, A)` detectable and the two
//! imaginary-axis rank conditions hold). With
//! `F = −(D₁₂ᵀD₁₂)⁻¹(B₂ᵀX + D₁₂ᵀC₁)` and `L = −(YC₂ᵀ + B₁D₂₁ᵀ)(D₂₁D₂₁ᵀ)⁻¹` the unique
//! optimal controller is `K = [A + B₂F + LC₂, −L; F, 0]` (then the same loop transformation
//! for `D₂₂`), and
//! $$ \min_K \|T_{zw}\|_2^2 = \operatorname{tr}(B_1^\top X B_1)
//!    + \operatorname{tr}(D_{12}^\top D_{12}\, F Y F^\top). $$
#![allow(non_snake_case)]

use crate::linalg::{eye, rsolve, solve, sym, tr};
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

/// Result of [`h2syn()`].
#[derive(Debug, Clone)]
pub struct H2synResult {
    pub controller: StateSpace,
    pub closed_loop: StateSpace,
    /// ‖T_zw‖₂ of the closed loop with `D₁₁` as given (lti::h2_norm).
    pub h2_norm: f64,
    pub x: Mat<f64>,
    pub y: Mat<f64>,
}

/// The control and filter Riccati solutions of H2 synthesis, the same weights in both time
/// domains: $X$ for $(A, B_2; C_1^\top C_1, D_{12}^\top D_{12}, C_1^\top D_{12})$ and $Y$ for
/// the dual $(A^\top, C_2^\top; B_1 B_1^\top, D_{21} D_{21}^\top, B_1 D_{21}^\top)$.
fn riccati_pair(
    continuous: bool,
    b: &crate::plant::PlantBlocks,
) -> Result<(Mat<f64>, Mat<f64>), HinfError> {
    let X = riccati(
        continuous,
        "X",
        &b.a,
        &b.b2,
        &(tr(b.c1.as_ref()) * &b.c1),
        &(tr(b.d12.as_ref()) * &b.d12),
        &(tr(b.c1.as_ref()) * &b.d12),
    )?;
    let Y = riccati(
        continuous,
        "Y",
        &tr(b.a.as_ref()),
        &tr(b.c2.as_ref()),
        &(&b.b1 * tr(b.b1.as_ref())),
        &(&b.d21 * tr(b.d21.as_ref())),
        &(&b.b1 * tr(b.d21.as_ref())),
    )?;
    Ok((X, Y))
}

/// The result for `controller`: its closed loop and ‖T_zw‖₂ (lti::h2_norm, `D₁₁` as given).
fn finish(
    p: &GeneralizedPlant,
    controller: StateSpace,
    x: Mat<f64>,
    y: Mat<f64>,
) -> Result<H2synResult, HinfError> {
    let closed_loop = p.close_loop(&controller)?;
    let h2_norm = lti::h2_norm(&closed_loop)?;
    Ok(H2synResult {
        controller,
        closed_loop,
        h2_norm,
        x,
        y,
    })
}

/// Loop transformation for `D₂₂`: the controller `K̂ = (Â, B̂, Ĉ, D̂)` designed for the plant
/// with `D₂₂` removed becomes `K = K̂ (I + D₂₂ K̂)⁻¹`, i.e. `u = (I + D̂ D₂₂)⁻¹(Ĉ x + D̂ y)`.
fn undo_d22(
    AKh: Mat<f64>,
    BKh: Mat<f64>,
    CKh: Mat<f64>,
    DKh: Mat<f64>,
    d22: &Mat<f64>,
    t: lti::SampleTime,
) -> Result<StateSpace, HinfError> {
    let Mk = eye(DKh.nrows()) + &DKh * d22;
    let CK = solve(&Mk, &CKh).ok_or(HinfError::IllPosedLoop)?;
    let DK = solve(&Mk, &DKh).ok_or(HinfError::IllPosedLoop)?;
    let BD = &BKh * d22;
    let AK = &AKh - &BD * &CK;
    let BK = &BKh - &BD * &DK;
    Ok(StateSpace::new(AK, BK, CK, DK, t)?)
}

/// The stabilizing solution of the H2 `which`-Riccati equation (X: control, Y: filter), by
/// `lti::care` (continuous) or `lti::dare` (discrete); a failure names the assumption behind it.
fn riccati(
    continuous: bool,
    which: &str,
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    S: &Mat<f64>,
) -> Result<Mat<f64>, HinfError> {
    let solve = if continuous { lti::care } else { lti::dare };
    solve(
        A.as_ref(),
        B.as_ref(),
        sym(Q).as_ref(),
        sym(R).as_ref(),
        Some(S.as_ref()),
    )
    .map(|s| s.x)
    .map_err(|e| HinfError::AssumptionFailed {
        assumption: format!(
            "the {} H2 {which}-Riccati equation has a stabilizing solution ({})",
            if continuous { "continuous" } else { "discrete" },
            if which == "X" {
                "(A, B2) stabilizable and [A - λI, B2; C1, D12] of full column rank on the stability boundary"
            } else {
                "(C2, A) detectable and [A - λI, B1; C2, D21] of full row rank on the stability boundary"
            }
        ),
        detail: e.to_string(),
    })
}

/// H2-optimal controller `u = K y` for a generalized plant (`nmeas` last outputs, `ncon`
/// last inputs): discrete plants by the SB10ED formulas, continuous ones (`dt = 0`) by the
/// two CAREs of Doyle–Glover–Khargonekar–Francis (see the module docs for both).
pub fn h2syn(plant: &StateSpace, nmeas: usize, ncon: usize) -> Result<H2synResult, HinfError> {
    let p = GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    if plant.is_discrete() {
        h2syn_discrete(&p)
    } else {
        h2syn_continuous(&p)
    }
}

fn h2syn_continuous(p: &GeneralizedPlant) -> Result<H2synResult, HinfError> {
    let b = p.blocks();
    let (ncon, nmeas) = (p.ncon, p.nmeas);
    let d11_norm = b.d11.norm_l2();
    if d11_norm != 0.0 {
        return Err(HinfError::AssumptionFailed {
            assumption: "D11 = 0 (continuous H2: the optimal controller is strictly proper, so a nonzero D11 makes the H2 norm infinite)".into(),
            detail: format!("||D11||_F = {d11_norm:e}"),
        });
    }
    // full rank to 1e-12 relative to the data the weights are formed from
    let rank_tol = 1e-12;
    let r12 = crate::linalg::rank(&b.d12, rank_tol);
    if r12 < ncon {
        return Err(HinfError::AssumptionFailed {
            assumption: "D12 has full column rank (continuous H2 needs D12'D12 invertible)".into(),
            detail: format!("rank(D12) = {r12} < ncon = {ncon}"),
        });
    }
    let r21 = crate::linalg::rank(&b.d21, rank_tol);
    if r21 < nmeas {
        return Err(HinfError::AssumptionFailed {
            assumption: "D21 has full row rank (continuous H2 needs D21 D21' invertible)".into(),
            detail: format!("rank(D21) = {r21} < nmeas = {nmeas}"),
        });
    }
    let D12t = tr(b.d12.as_ref());
    let D21t = tr(b.d21.as_ref());
    let R1 = &D12t * &b.d12;
    let R2 = &b.d21 * &D21t;
    let (X, Y) = riccati_pair(true, &b)?;
    let singular = |what: &str| HinfError::AssumptionFailed {
        assumption: "D12'D12 and D21 D21' invertible".into(),
        detail: format!("{what} is numerically singular"),
    };
    let F = -solve(&R1, &(tr(b.b2.as_ref()) * &X + &D12t * &b.c1))
        .ok_or_else(|| singular("D12'D12"))?;
    let L = -rsolve(&(&Y * tr(b.c2.as_ref()) + &b.b1 * &D21t), &R2)
        .ok_or_else(|| singular("D21 D21'"))?;
    let AKh = &b.a + &b.b2 * &F + &L * &b.c2;
    let controller = undo_d22(
        AKh,
        -&L,
        F,
        Mat::zeros(ncon, nmeas),
        &b.d22,
        p.sys.sample_time,
    )?;
    finish(p, controller, X, Y)
}

fn h2syn_discrete(p: &GeneralizedPlant) -> Result<H2synResult, HinfError> {
    let plant = &p.sys;
    let b = p.blocks();
    let fail = |what: &str| HinfError::AssumptionFailed {
        assumption: "D12'D12 + B2'XB2 and D21D21' + C2YC2' invertible".into(),
        detail: what.into(),
    };
    let (X, Y) = riccati_pair(false, &b)?;
    let Rx = tr(b.d12.as_ref()) * &b.d12 + tr(b.b2.as_ref()) * &X * &b.b2;
    let F = -solve(
        &Rx,
        &(tr(b.b2.as_ref()) * &X * &b.a + tr(b.d12.as_ref()) * &b.c1),
    )
    .ok_or_else(|| fail("R_x singular"))?;
    let F0 = -solve(
        &Rx,
        &(tr(b.b2.as_ref()) * &X * &b.b1 + tr(b.d12.as_ref()) * &b.d11),
    )
    .ok_or_else(|| fail("R_x singular"))?;
    let Ry = &b.d21 * tr(b.d21.as_ref()) + &b.c2 * &Y * tr(b.c2.as_ref());
    let L = -rsolve(
        &(&b.a * &Y * tr(b.c2.as_ref()) + &b.b1 * tr(b.d21.as_ref())),
        &Ry,
    )
    .ok_or_else(|| fail("R_y singular"))?;
    let L0 = rsolve(
        &(&F * &Y * tr(b.c2.as_ref()) + &F0 * tr(b.d21.as_ref())),
        &Ry,
    )
    .ok_or_else(|| fail("R_y singular"))?;
    let AKh = &b.a + &b.b2 * &F + &L * &b.c2 - &b.b2 * &L0 * &b.c2;
    let BKh = -(&L - &b.b2 * &L0);
    let CKh = &F - &L0 * &b.c2;
    let DKh = L0;
    let controller = undo_d22(AKh, BKh, CKh, DKh, &b.d22, plant.sample_time)?;
    finish(p, controller, X, Y)
}
