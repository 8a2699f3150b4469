//! The controller rebuilt from a solved LMI, the loop transformation for `D₂₂`, and the
//! plant the LMIs see.
#![allow(non_snake_case)]

use super::closed_loop::CtrlVars;
use crate::linalg::{eye, rsolve};
use crate::plant::{GeneralizedPlant, PlantBlocks};
use crate::problem::{prepare, HinfsynOptions, Prepared, Regularization};
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

/// Rebuild `K` from the solved variables; the plant must have `D₂₂ = 0` here.
pub(super) fn reconstruct(
    b: &PlantBlocks,
    v: &CtrlVars,
    x: &[f64],
    t: lti::SampleTime,
) -> Result<StateSpace, HinfError> {
    let n = b.a.nrows();
    let (X, Y) = (v.X.value(x), v.Y.value(x));
    let (Ah, Bh, Ch, Dh) = (v.Ah.value(x), v.Bh.value(x), v.Ch.value(x), v.Dh.value(x));
    // Π₁ᵀPΠ₁ = [[Y, I], [I, X]] needs M Nᵀ = I − Y X; with N = I, Mᵀ = I − X Y
    let Mt = eye(n) - &X * &Y;
    let fail = || {
        HinfError::Lmi {
        status: "reconstruction".into(),
        detail: "I - XY is singular: the LMI solution is on the boundary (tighten the margin or rescale)".into(),
    }
    };
    let DK = Dh;
    let CK = rsolve(&(&Ch - &DK * &b.c2 * &Y), &Mt).ok_or_else(fail)?;
    let BK = &Bh - &X * &b.b2 * &DK;
    let AK = rsolve(
        &(&Ah - &BK * &b.c2 * &Y - &X * &b.b2 * &CK * &Mt - &X * (&b.a + &b.b2 * &DK * &b.c2) * &Y),
        &Mt,
    )
    .ok_or_else(fail)?;
    Ok(StateSpace::new(AK, BK, CK, DK, t)?)
}

/// `K = (I + K̃ D₂₂)⁻¹ K̃` for a controller designed on the plant with `D₂₂` removed.
pub(super) fn undo_d22(k: &StateSpace, d22: &Mat<f64>) -> Result<StateSpace, HinfError> {
    if d22.norm_l2() == 0.0 {
        return Ok(k.clone());
    }
    let M = eye(k.noutputs()) + &k.d * d22;
    let CK = crate::linalg::solve(&M, &k.c).ok_or(HinfError::IllPosedLoop)?;
    let DK = crate::linalg::solve(&M, &k.d).ok_or(HinfError::IllPosedLoop)?;
    let BD = &k.b * d22;
    Ok(StateSpace::new(
        &k.a - &BD * &CK,
        &k.b - &BD * &DK,
        CK,
        DK,
        k.sample_time,
    )?)
}

/// The plant the LMIs see: continuous plants through Tustin, balanced, no regularization
/// (LMIs need no rank conditions), and `D₂₂` set to zero (restored by [`undo_d22`]).
pub(super) fn prepared(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
) -> Result<(Prepared, Mat<f64>), HinfError> {
    let o = HinfsynOptions {
        regularization: Regularization::None,
        check_assumptions: false,
        ..opts.clone()
    };
    let mut prep = prepare(p, &o)?;
    let b = prep.plant.blocks();
    let d22 = b.d22.clone();
    let mut d = prep.plant.sys.d.clone();
    let (p1, m1) = (prep.plant.nz(), prep.plant.nw());
    for i in 0..p.nmeas {
        for j in 0..p.ncon {
            d[(p1 + i, m1 + j)] = 0.0;
        }
    }
    let s = &prep.plant.sys;
    prep.plant = GeneralizedPlant::new(
        StateSpace::new(s.a.clone(), s.b.clone(), s.c.clone(), d, s.sample_time)?,
        p.nmeas,
        p.ncon,
    )?;
    Ok((prep, d22))
}
