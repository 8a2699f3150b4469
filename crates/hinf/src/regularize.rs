//! Regularization of singular problems (`D₁₂` without full column rank or `D₂₁` without
//! full row rank — the paper's plant has `D₁₂ = D₂₁ = 0`).
//!
//! **Exact one-sample shift (discrete time).** Multiplying performance outputs by the
//! advance `q` or exogenous inputs by `q` changes the closed loop to
//! `T'(q) = diag(q^{a_i}) T(q) diag(q^{b_j})`, and `|e^{jθ}| = 1`, so the H∞ norm of *every*
//! closed loop (and its stability, since `y`, `u` and the loop are untouched) is unchanged.
//! It is realizable when the shifted row (column) of the plant is strictly proper:
//! a row `z_i = C_i x + 0` becomes `q z_i = C_i A x + C_i B [w; u]`, a column
//! `x⁺ = … + b_j w_j` with zero feedthrough becomes `w_j` entering through `A b_j` with
//! feedthrough `C b_j`. Rows/columns are shifted until `D₁₂`/`D₂₁` have full rank (at
//! most `n` times: each shift lowers the relative degree by one).
//!
//! **ε-regularization.** Append `ε u` to `z` and `ε v` (a new disturbance) to `y`; this
//! changes the problem (the achieved norm is an upper bound on the original one's closed
//! loop norm with the same controller).
#![allow(non_snake_case)]

use crate::linalg::{blocks, eye, rank, scale, vcat, zeros};
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

const RANK_TOL: f64 = 1e-10;

/// True when `D₁₂` has full column rank and `D₂₁` full row rank.
pub fn is_regular(p: &GeneralizedPlant) -> bool {
    let b = p.blocks();
    rank(&b.d12, RANK_TOL) == p.ncon && rank(&b.d21, RANK_TOL) == p.nmeas
}

fn row_is_zero(m: &Mat<f64>, i: usize) -> bool {
    (0..m.ncols()).all(|j| m[(i, j)] == 0.0)
}

/// One output shift: every row `i` of the first `nrows` outputs with zero feedthrough,
/// `z_i = C_i x`, becomes `q z_i = C_i A x + C_i B [w; u]`. `None` when there is no such row.
fn shift_proper_rows(s: &StateSpace, nrows: usize) -> Option<StateSpace> {
    let rows: Vec<usize> = (0..nrows).filter(|&i| row_is_zero(&s.d, i)).collect();
    if rows.is_empty() {
        return None;
    }
    let n = s.nstates();
    let (mut C, mut D) = (s.c.clone(), s.d.clone());
    for &i in &rows {
        let ci = s.c.as_ref().submatrix(i, 0, 1, n).to_owned();
        C.as_mut()
            .submatrix_mut(i, 0, 1, n)
            .copy_from(&(&ci * &s.a));
        D.as_mut()
            .submatrix_mut(i, 0, 1, s.ninputs())
            .copy_from(&(&ci * &s.b));
    }
    StateSpace::new(s.a.clone(), s.b.clone(), C, D, s.sample_time).ok()
}

/// `(Aᵀ, Cᵀ, Bᵀ, Dᵀ)`: inputs and outputs exchanged.
fn transpose(s: &StateSpace) -> Result<StateSpace, HinfError> {
    Ok(StateSpace::new(
        s.a.transpose().to_owned(),
        s.c.transpose().to_owned(),
        s.b.transpose().to_owned(),
        s.d.transpose().to_owned(),
        s.sample_time,
    )?)
}

/// The error of [`shift_regularize`] when the block of `assumption` (`"D12 has full column
/// rank"`) is deficient and nothing can be shifted (`why`).
fn not_shiftable(assumption: &str, why: &str) -> HinfError {
    let block = &assumption[..3];
    HinfError::AssumptionFailed {
        assumption: assumption.into(),
        detail: format!(
            "{block} is rank deficient and {why}, so the exact shift does not apply; use regularization = epsilon or method = lmi"
        ),
    }
}

/// Apply the exact shift regularization; returns the new plant and the number of row and
/// column shifts applied. Errors name the block that cannot be regularized this way.
pub fn shift_regularize(
    p: &GeneralizedPlant,
) -> Result<(GeneralizedPlant, usize, usize), HinfError> {
    if !p.sys.is_discrete() {
        return Err(HinfError::WrongTimeDomain {
            what: "the one-sample shift regularization".into(),
            expected: "applied to a discrete plant (use regularization = epsilon or method = lmi)"
                .into(),
        });
    }
    let mut cur = p.clone();
    let n = p.nstates();
    let (mut row_shifts, mut col_shifts) = (0, 0);
    let (nz, nw) = (p.nz(), p.nw());
    for _ in 0..=n {
        let b = cur.blocks();
        if rank(&b.d12, RANK_TOL) == p.ncon {
            break;
        }
        let shifted = shift_proper_rows(&cur.sys, nz).ok_or_else(|| {
            not_shiftable(
                "D12 has full column rank",
                "no performance output is strictly proper",
            )
        })?;
        cur = GeneralizedPlant::new(shifted, p.nmeas, p.ncon)?;
        row_shifts += 1;
    }
    for _ in 0..=n {
        let b = cur.blocks();
        if rank(&b.d21, RANK_TOL) == p.nmeas {
            break;
        }
        // a column shift is the row shift of the transposed system
        let shifted = shift_proper_rows(&transpose(&cur.sys)?, nw).ok_or_else(|| {
            not_shiftable(
                "D21 has full row rank",
                "no disturbance column has zero feedthrough",
            )
        })?;
        cur = GeneralizedPlant::new(transpose(&shifted)?, p.nmeas, p.ncon)?;
        col_shifts += 1;
    }
    if !is_regular(&cur) {
        return Err(HinfError::AssumptionFailed {
            assumption: "D12 full column rank and D21 full row rank".into(),
            detail: format!(
                "still rank deficient after {row_shifts} output and {col_shifts} input shifts"
            ),
        });
    }
    Ok((cur, row_shifts, col_shifts))
}

/// ε-regularization: `z ← [z; ε u]`, `w ← [w; v]` with `y ← y + ε v`.
pub fn epsilon_regularize(p: &GeneralizedPlant, eps: f64) -> Result<GeneralizedPlant, HinfError> {
    epsilon_regularize_parts(p, Some(eps), Some(eps))
}

/// Each given ε finite and > 0, else the option error naming `name`.
fn positive_epsilons(name: &str, eps: [Option<f64>; 2]) -> Result<(), HinfError> {
    match eps
        .into_iter()
        .flatten()
        .find(|e| !(e.is_finite() && *e > 0.0))
    {
        Some(e) => Err(HinfError::InvalidOption {
            name: name.into(),
            value: e.to_string(),
            allowed: "finite and > 0".into(),
        }),
        None => Ok(()),
    }
}

/// ε-regularization of either side: `z ← [z; ε₁₂ u]` when `e12` is set, `w ← [w; v]` with
/// `y ← y + ε₂₁ v` when `e21` is set. Any controller's closed loop on the plant as given is
/// a sub-block of its closed loop here (`v = 0`, the new rows of `z` dropped), so its norm
/// is at most the regularized one: γ(ε) ≥ γ_opt, decreasing as ε decreases.
pub fn epsilon_regularize_parts(
    p: &GeneralizedPlant,
    e12: Option<f64>,
    e21: Option<f64>,
) -> Result<GeneralizedPlant, HinfError> {
    positive_epsilons("regularization epsilon", [e12, e21])?;
    let b = p.blocks();
    let (n, m1, m2, p1, p2) = (p.nstates(), p.nw(), p.ncon, p.nz(), p.nmeas);
    // rows added to z (m2 or 0) and columns added to w (p2 or 0)
    let (rz, cw) = (
        if e12.is_some() { m2 } else { 0 },
        if e21.is_some() { p2 } else { 0 },
    );
    let B1 = crate::linalg::hcat(&b.b1, &zeros(n, cw));
    let C1 = vcat(&b.c1, &zeros(rz, n));
    let D11 = blocks(&[&[&b.d11, &zeros(p1, cw)], &[&zeros(rz, m1), &zeros(rz, cw)]]);
    let D12 = match e12 {
        Some(e) => vcat(&b.d12, &scale(&eye(m2), e)),
        None => b.d12.clone(),
    };
    let D21 = match e21 {
        Some(e) => crate::linalg::hcat(&b.d21, &scale(&eye(p2), e)),
        None => b.d21.clone(),
    };
    let nb = crate::plant::PlantBlocks {
        a: b.a,
        b1: B1,
        b2: b.b2,
        c1: C1,
        c2: b.c2,
        d11: D11,
        d12: D12,
        d21: D21,
        d22: b.d22,
    };
    GeneralizedPlant::from_blocks(&nb, p.sys.sample_time)
}

/// State ε-regularization of a continuous plant's disturbance channels:
/// `w ← [w; v_x]` with `ẋ = … + δ_b v_x` when `db` is set, `z ← [z; δ_c x]` when `dc` is.
/// As for [`epsilon_regularize_parts`], any controller's closed loop on the plant as given
/// is a sub-block of its loop here (`v_x = 0`, the new rows of `z` dropped), so its norm
/// is at most the regularized one; the loop's state matrix is the same (`A`, `B₂`, `C₂`
/// are untouched), so is its stability. It makes every mode visible to `w` and `z`, which
/// the `u`/`v` channels cannot ([`crate::assumptions::disturbance_blind_axis_modes`]).
pub fn state_regularize(
    p: &GeneralizedPlant,
    db: Option<f64>,
    dc: Option<f64>,
) -> Result<GeneralizedPlant, HinfError> {
    positive_epsilons("state regularization epsilon", [db, dc])?;
    let b = p.blocks();
    let (n, m1, p1, p2) = (p.nstates(), p.nw(), p.nz(), p.nmeas);
    // columns added to w (n or 0) and rows added to z (n or 0)
    let (cw, rz) = (db.map_or(0, |_| n), dc.map_or(0, |_| n));
    let B1 = crate::linalg::hcat(&b.b1, &db.map_or(zeros(n, 0), |e| scale(&eye(n), e)));
    let C1 = vcat(&b.c1, &dc.map_or(zeros(0, n), |e| scale(&eye(n), e)));
    let nb = crate::plant::PlantBlocks {
        a: b.a,
        b1: B1,
        b2: b.b2,
        c1: C1,
        c2: b.c2,
        d11: blocks(&[&[&b.d11, &zeros(p1, cw)], &[&zeros(rz, m1), &zeros(rz, cw)]]),
        d12: vcat(&b.d12, &zeros(rz, p.ncon)),
        d21: crate::linalg::hcat(&b.d21, &zeros(p2, cw)),
        d22: b.d22,
    };
    GeneralizedPlant::from_blocks(&nb, p.sys.sample_time)
}

/// Gain scales of [`state_regularize`]'s channels, `(‖B₁‖_F, ‖C₁‖_F)` (`‖B₂‖_F`, `‖C₂‖_F`
/// for an empty one, 1 if that is zero too), each only when
/// [`crate::assumptions::disturbance_blind_axis_modes`] finds its side blind.
pub fn state_epsilon_scales(p: &GeneralizedPlant) -> Result<(Option<f64>, Option<f64>), HinfError> {
    let (b1, c1) = crate::assumptions::disturbance_blind_axis_modes(p)?;
    let b = p.blocks();
    let pick = |s: f64, t: f64| {
        [s, t, 1.0]
            .into_iter()
            .find(|v| v.is_finite() && *v > 0.0)
            .unwrap_or(1.0)
    };
    Ok((
        b1.then(|| pick(b.b1.norm_l2(), b.b2.norm_l2())),
        c1.then(|| pick(b.c1.norm_l2(), b.c2.norm_l2())),
    ))
}

/// Gain scales of the two channels the ε-regularization adds to, `(s₁₂, s₂₁)`: `ε₁₂ u` is
/// compared with what `u` does to `z`, `s₁₂ = max(‖D₁₂‖_F, ‖C₁‖_F‖B₂‖_F)`, and `ε₂₁ v`
/// with what `w` does to `y`, `s₂₁ = max(‖D₂₁‖_F, ‖C₂‖_F‖B₁‖_F)`, so that a relative ε means
/// the same on any plant scaling. `None` for a side that is regular in `given` (it gets no
/// ε): `given` is the plant as the user gave it, `p` the one the ε is added to (its Cayley
/// map and balancing, whose feedthroughs have full rank even when `given`'s do not).
pub fn epsilon_scales(
    p: &GeneralizedPlant,
    given: &GeneralizedPlant,
) -> (Option<f64>, Option<f64>) {
    let b = p.blocks();
    let g = given.blocks();
    let s12 = b.d12.norm_l2().max(b.c1.norm_l2() * b.b2.norm_l2());
    let s21 = b.d21.norm_l2().max(b.c2.norm_l2() * b.b1.norm_l2());
    let pos = |s: f64| if s.is_finite() && s > 0.0 { s } else { 1.0 };
    (
        (rank(&b.d12, RANK_TOL) < p.ncon || rank(&g.d12, RANK_TOL) < p.ncon).then(|| pos(s12)),
        (rank(&b.d21, RANK_TOL) < p.nmeas || rank(&g.d21, RANK_TOL) < p.nmeas).then(|| pos(s21)),
    )
}
