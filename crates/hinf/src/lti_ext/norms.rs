//! System norms and stability: H∞ (level-set / Hamiltonian method), H2 (Gramians).
//!
//! TODO: move to lti (lti's `hinf_norm` / `h2_norm` had not landed when hinf needed them).
//!
//! Discrete systems are mapped to continuous time by the Cayley transform
//! `z = (1+s)/(1−s)`, which maps the unit circle onto the imaginary axis and preserves
//! stability and the H∞ norm exactly, so one Hamiltonian algorithm serves both domains.
//! For `R = γ²I − DᵀD > 0` and stable `A`, `‖G‖∞ < γ` iff
//! $$ H(\gamma) = \begin{bmatrix} A + BR^{-1}D^\top C & BR^{-1}B^\top \\
//!   -C^\top (I + DR^{-1}D^\top) C & -(A + BR^{-1}D^\top C)^\top \end{bmatrix} $$
//! has no eigenvalue on the imaginary axis (Zhou, Doyle & Glover, Lemma 4.7). The
//! Boyd–Balakrishnan / Bruinsma–Steinbuch iteration raises a lower bound (an evaluated
//! singular value) until `(1 + 2 tol) × bound` passes that test.
#![allow(non_snake_case)]

use super::ops::{cayley_d2c, evaluate};
use crate::linalg::{blocks, eigenvalues, eye, scale, solve, tr, zeros};
use crate::HinfError;
use faer::{c64, Mat};
use lti::StateSpace;

/// H∞ norm with the frequency where it peaks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// Lower bound actually attained at `peak_frequency`; the norm is below
    /// `value × (1 + 2 rel_tol)`.
    pub value: f64,
    /// rad/s for continuous systems; rad/s (θ / dt) for discrete ones. `f64::INFINITY`
    /// when the peak is at s = ∞ (continuous feedthrough).
    pub peak_frequency: f64,
}

/// True when every pole is strictly inside the stability region (|z| < 1, Re s < 0).
pub fn is_stable(sys: &StateSpace) -> Result<bool, HinfError> {
    Ok(stability_margin(sys)? > 0.0)
}

/// `1 − ρ(A)` for discrete systems, `−max Re λ(A)` for continuous ones (positive ⇔ stable).
pub fn stability_margin(sys: &StateSpace) -> Result<f64, HinfError> {
    let ev = eigenvalues(&sys.a).ok_or(HinfError::EigenFailure)?;
    Ok(if sys.is_discrete() {
        1.0 - ev.iter().map(|l| l.norm()).fold(0.0, f64::max)
    } else {
        -ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
    })
}

fn sigma_max(sys: &StateSpace, s: c64) -> Option<f64> {
    let g = evaluate(sys, s)?;
    if g.nrows() == 0 || g.ncols() == 0 {
        return Some(0.0);
    }
    let sv = g.singular_values().ok()?;
    Some(sv[0])
}

/// Imaginary-axis eigenvalues (their frequencies ω ≥ 0, sorted) of `H(γ)` for a
/// continuous system, or `None` when `γ ≤ σ_max(D)` (then the norm is ≥ γ anyway).
fn hamiltonian_crossings(sys: &StateSpace, gamma: f64) -> Result<Option<Vec<f64>>, HinfError> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let (A, B, C, D) = (&sys.a, &sys.b, &sys.c, &sys.d);
    let R = scale(&eye(m), gamma * gamma) - tr(D.as_ref()) * D;
    if !crate::linalg::is_pos_def(&R) {
        return Ok(None);
    }
    let RiBt = solve(&R, &tr(B.as_ref())).ok_or(HinfError::EigenFailure)?;
    let RiDtC = solve(&R, &(tr(D.as_ref()) * C)).ok_or(HinfError::EigenFailure)?;
    let Ah = A + B * &RiDtC;
    let G = B * &RiBt;
    let Hq = -(tr(C.as_ref())
        * (eye(p) + D * solve(&R, &tr(D.as_ref())).ok_or(HinfError::EigenFailure)?)
        * C);
    let H = blocks(&[&[&Ah, &G], &[&Hq, &(-tr(Ah.as_ref()))]]);
    let ev = eigenvalues(&H).ok_or(HinfError::EigenFailure)?;
    let scale_h = crate::linalg::norm1(&H).max(1.0);
    let _ = (n, zeros(0, 0));
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|l| l.im >= 0.0 && l.re.abs() <= 1e-8 * scale_h.max(l.norm()))
        .map(|l| l.im)
        .collect();
    w.sort_by(|a, b| a.total_cmp(b));
    Ok(Some(w))
}

fn continuous_equivalent(sys: &StateSpace) -> Result<StateSpace, HinfError> {
    if sys.is_discrete() {
        cayley_d2c(sys)
    } else {
        Ok(sys.clone())
    }
}

fn to_native_frequency(sys: &StateSpace, w: f64) -> f64 {
    if sys.is_discrete() {
        2.0 * w.atan() / sys.dt()
    } else {
        w
    }
}

/// H∞ norm to relative tolerance `rel_tol` of a stable system (error if unstable).
pub fn hinf_norm(sys: &StateSpace, rel_tol: f64) -> Result<HinfNorm, HinfError> {
    if !is_stable(sys)? {
        return Err(HinfError::UnstableSystem {
            margin: stability_margin(sys)?,
        });
    }
    let c = continuous_equivalent(sys)?;
    let dnorm = crate::linalg::singular_values(&c.d)
        .and_then(|v| v.first().copied())
        .unwrap_or(0.0);
    let (mut lb, mut wpk) = (dnorm, f64::INFINITY);
    let try_at = |w: f64, lb: &mut f64, wpk: &mut f64| -> Result<(), HinfError> {
        let s = sigma_max(&c, c64::new(0.0, w)).ok_or(HinfError::EigenFailure)?;
        if s > *lb {
            *lb = s;
            *wpk = w;
        }
        Ok(())
    };
    try_at(0.0, &mut lb, &mut wpk)?;
    for l in eigenvalues(&c.a).ok_or(HinfError::EigenFailure)? {
        // lightly damped poles peak near their imaginary part; real poles near |λ|
        let w = if l.im.abs() > 0.0 {
            l.im.abs()
        } else {
            l.norm()
        };
        try_at(w, &mut lb, &mut wpk)?;
    }
    for _ in 0..60 {
        let level = lb * (1.0 + 2.0 * rel_tol);
        if level == 0.0 {
            break;
        }
        let Some(ws) = hamiltonian_crossings(&c, level)? else {
            break;
        };
        if ws.is_empty() {
            break;
        }
        let before = lb;
        let mut mids: Vec<f64> = ws.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
        mids.extend(ws.iter().copied());
        for w in mids {
            try_at(w, &mut lb, &mut wpk)?;
        }
        if lb <= before {
            break;
        }
    }
    Ok(HinfNorm {
        value: lb,
        peak_frequency: to_native_frequency(sys, wpk),
    })
}

/// `Ok(true)` iff the system is stable and its H∞ norm is below `level`
/// (one Hamiltonian eigenvalue test; cheaper than [`hinf_norm`]).
pub fn hinf_norm_below(sys: &StateSpace, level: f64) -> Result<bool, HinfError> {
    if !is_stable(sys)? {
        return Ok(false);
    }
    let c = continuous_equivalent(sys)?;
    match hamiltonian_crossings(&c, level)? {
        None => Ok(false),
        Some(ws) if ws.is_empty() => {
            // also rule out a peak at ω = 0 exceeding the level without a crossing report
            Ok(sigma_max(&c, c64::new(0.0, 0.0)).is_some_and(|s| s < level))
        }
        Some(_) => Ok(false),
    }
}

/// Solution of the Stein equation `X = A X Aᵀ + Q` for Schur-stable `A` by Smith's
/// doubling `X ← X + A_k X A_kᵀ`, `A_k ← A_k²`.
pub fn stein(A: &Mat<f64>, Q: &Mat<f64>) -> Result<Mat<f64>, HinfError> {
    let mut X = Q.clone();
    let mut Ak = A.clone();
    for _ in 0..80 {
        let inc = &Ak * &X * tr(Ak.as_ref());
        X = &X + &inc;
        Ak = &Ak * &Ak;
        let (ni, nx) = (inc.norm_l2(), X.norm_l2().max(f64::MIN_POSITIVE));
        if !ni.is_finite() {
            break;
        }
        if ni <= 1e-16 * nx {
            return Ok(crate::linalg::sym(&X));
        }
    }
    Err(HinfError::LyapunovFailure)
}

/// Controllability Gramian: discrete `W = A W Aᵀ + B Bᵀ`, continuous `A W + W Aᵀ + B Bᵀ = 0`
/// (the latter through the Cayley map `A_d = (I−A)⁻¹(I+A)`, `Q_d = 2(I−A)⁻¹BBᵀ(I−A)⁻ᵀ`).
pub fn gramian_ctrb(sys: &StateSpace) -> Result<Mat<f64>, HinfError> {
    let n = sys.nstates();
    let BBt = &sys.b * tr(sys.b.as_ref());
    if sys.is_discrete() {
        stein(&sys.a, &BBt)
    } else {
        let ImA = eye(n) - &sys.a;
        let Ad = solve(&ImA, &(eye(n) + &sys.a)).ok_or(HinfError::LyapunovFailure)?;
        let T = solve(&ImA, &BBt).ok_or(HinfError::LyapunovFailure)?;
        let Qd = scale(
            &tr(solve(&ImA, &tr(T.as_ref()))
                .ok_or(HinfError::LyapunovFailure)?
                .as_ref()),
            2.0,
        );
        stein(&Ad, &Qd)
    }
}

/// Observability Gramian (the dual of [`gramian_ctrb`]).
pub fn gramian_obsv(sys: &StateSpace) -> Result<Mat<f64>, HinfError> {
    let dual = StateSpace::new(
        tr(sys.a.as_ref()),
        tr(sys.c.as_ref()),
        tr(sys.b.as_ref()),
        tr(sys.d.as_ref()),
        sys.sample_time,
    )?;
    gramian_ctrb(&dual)
}

/// H2 norm: discrete `√tr(Bᵀ W_o B + DᵀD)`; continuous `√tr(Bᵀ W_o B)` (requires `D = 0`).
pub fn h2_norm(sys: &StateSpace) -> Result<f64, HinfError> {
    if !is_stable(sys)? {
        return Err(HinfError::UnstableSystem {
            margin: stability_margin(sys)?,
        });
    }
    let Wo = gramian_obsv(sys)?;
    let mut t = (tr(sys.b.as_ref()) * &Wo * &sys.b)
        .as_ref()
        .diagonal()
        .column_vector()
        .iter()
        .sum::<f64>();
    if sys.is_discrete() {
        t += sys.d.squared_norm_l2();
    } else if sys.d.norm_l2() > 0.0 {
        return Ok(f64::INFINITY);
    }
    Ok(t.max(0.0).sqrt())
}
