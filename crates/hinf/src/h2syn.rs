//! Discrete-time H2-optimal output feedback by two Riccati equations (the SLICOT SB10ED
//! problem). `D₁₁` enters only the feedthrough term `F₀` (as in SB10ED, whose DK this
//! reproduces); in discrete time `D₁₁` adds the constant `‖·‖_F²` term to the cost.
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

fn riccati(
    which: &str,
    A: &Mat<f64>,
    B: &Mat<f64>,
    Q: &Mat<f64>,
    R: &Mat<f64>,
    S: &Mat<f64>,
) -> Result<Mat<f64>, HinfError> {
    lti::dare(
        A.as_ref(),
        B.as_ref(),
        sym(Q).as_ref(),
        sym(R).as_ref(),
        Some(S.as_ref()),
    )
    .map(|s| s.x)
    .map_err(|e| HinfError::AssumptionFailed {
        assumption: format!("the H2 {which}-Riccati equation has a stabilizing solution"),
        detail: e.to_string(),
    })
}

/// Discrete H2-optimal controller for a discrete generalized plant.
pub fn h2syn(plant: &StateSpace, nmeas: usize, ncon: usize) -> Result<H2synResult, HinfError> {
    let p = GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    if !plant.is_discrete() {
        return Err(HinfError::WrongTimeDomain {
            what: "h2syn's plant".into(),
            expected: "discrete (continuous H2 synthesis is not implemented)".into(),
        });
    }
    let b = p.blocks();
    let fail = |what: &str| HinfError::AssumptionFailed {
        assumption: "D12'D12 + B2'XB2 and D21D21' + C2YC2' invertible".into(),
        detail: what.into(),
    };
    let X = riccati(
        "X",
        &b.a,
        &b.b2,
        &(tr(b.c1.as_ref()) * &b.c1),
        &(tr(b.d12.as_ref()) * &b.d12),
        &(tr(b.c1.as_ref()) * &b.d12),
    )?;
    let Y = riccati(
        "Y",
        &tr(b.a.as_ref()),
        &tr(b.c2.as_ref()),
        &(&b.b1 * tr(b.b1.as_ref())),
        &(&b.d21 * tr(b.d21.as_ref())),
        &(&b.b1 * tr(b.d21.as_ref())),
    )?;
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
    // loop transformation for D22: u = (I + D̂ D22)⁻¹(Ĉ x + D̂ y)
    let Mk = eye(ncon) + &DKh * &b.d22;
    let CK = solve(&Mk, &CKh).ok_or(HinfError::IllPosedLoop)?;
    let DK = solve(&Mk, &DKh).ok_or(HinfError::IllPosedLoop)?;
    let BD = &BKh * &b.d22;
    let AK = &AKh - &BD * &CK;
    let BK = &BKh - &BD * &DK;
    let controller = StateSpace::new(AK, BK, CK, DK, plant.sample_time)?;
    let closed_loop = p.close_loop(&controller)?;
    let h2_norm = lti::h2_norm(&closed_loop)?;
    Ok(H2synResult {
        controller,
        closed_loop,
        h2_norm,
        x: X,
        y: Y,
    })
}
