//! Checks of the standing assumptions of Riccati-based H∞/H2 synthesis, each failure named.
//!
//! (A1) `(A, B₂)` stabilizable and `(C₂, A)` detectable (PBH test at the unstable
//! eigenvalues); (A2) `D₁₂` full column rank, `D₂₁` full row rank; (A3)
//! `[A − λI, B₂; C₁, D₁₂]` full column rank and (A4) `[A − λI, B₁; C₂, D₂₁]` full row rank
//! for every `λ` on the stability boundary (unit circle or imaginary axis), tested on a
//! frequency grid refined at the arguments of the eigenvalues of `A`.
#![allow(non_snake_case)]

use crate::linalg::{blocks, eigenvalues, rank};
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::{c64, Mat};

const REL_TOL: f64 = 1e-9;

fn sv_ratio(M: &Mat<c64>) -> f64 {
    match lti::decompositions::singular_values_c64(M.as_ref()) {
        Ok(s) if !s.is_empty() => s[s.len() - 1] / s[0].max(f64::MIN_POSITIVE),
        _ => 0.0,
    }
}

/// `[A − λI, B]` (rows = n) has full row rank?
fn pbh_ok(A: &Mat<f64>, B: &Mat<f64>, lam: c64) -> bool {
    let n = A.nrows();
    let M = Mat::from_fn(n, n + B.ncols(), |i, j| {
        if j < n {
            c64::new(A[(i, j)], 0.0) - if i == j { lam } else { c64::new(0.0, 0.0) }
        } else {
            c64::new(B[(i, j - n)], 0.0)
        }
    });
    // full row rank ⇔ smallest of the n singular values is nonzero
    let s = lti::decompositions::singular_values_c64(M.as_ref()).unwrap_or_default();
    s.len() >= n && s[n - 1] > REL_TOL * s[0].max(1.0)
}

fn boundary_points(p: &GeneralizedPlant) -> Vec<c64> {
    let discrete = p.sys.is_discrete();
    let mut pts = Vec::new();
    for k in 0..=64 {
        if discrete {
            let th = std::f64::consts::PI * k as f64 / 64.0;
            pts.push(c64::new(th.cos(), th.sin()));
        } else {
            let w = 10f64.powf(-4.0 + 8.0 * k as f64 / 64.0);
            pts.push(c64::new(0.0, w));
        }
    }
    if !discrete {
        pts.push(c64::new(0.0, 0.0));
    }
    if let Some(ev) = eigenvalues(&p.sys.a) {
        for l in ev {
            pts.push(if discrete {
                let th = l.im.atan2(l.re);
                c64::new(th.cos(), th.sin())
            } else {
                c64::new(0.0, l.im)
            });
        }
    }
    pts
}

/// The cheap checks: (A2) ranks of `D₁₂` and `D₂₁`.
pub fn check_rank_conditions(p: &GeneralizedPlant) -> Result<(), HinfError> {
    let b = p.blocks();
    for (ok, assumption, r, need, what) in [
        (
            rank(&b.d12, REL_TOL) >= p.ncon,
            "D12 has full column rank",
            rank(&b.d12, REL_TOL),
            p.ncon,
            "ncon",
        ),
        (
            rank(&b.d21, REL_TOL) >= p.nmeas,
            "D21 has full row rank",
            rank(&b.d21, REL_TOL),
            p.nmeas,
            "nmeas",
        ),
    ] {
        if !ok {
            return Err(HinfError::AssumptionFailed {
                assumption: assumption.into(),
                detail: format!(
                    "rank = {r} < {what} = {need} (singular problem: use regularization = auto, shift or epsilon=VALUE, or method = lmi)"
                ),
            });
        }
    }
    Ok(())
}

/// (A1) alone: `(A, B₂)` stabilizable and `(C₂, A)` detectable, by the PBH test at each
/// eigenvalue of `A` on or outside the stability boundary; a failure names the assumption
/// and the mode. One eigenvalue decomposition and an SVD per unstable mode: cheap enough to
/// run before every synthesis.
///
/// A mode the test rejects is tested again on the diagonally balanced plant (a state
/// similarity, which leaves controllability unchanged): on badly scaled plants the
/// singular-value ratio of `[A − λI, B₂]` is set by the scaling (COMPleib PAS: states
/// 1e5 apart, ratio 1.5e-12 as given, controllable once balanced).
pub fn check_stabilizable_detectable(p: &GeneralizedPlant) -> Result<(), HinfError> {
    let discrete = p.sys.is_discrete();
    let ev = eigenvalues(&p.sys.a).ok_or(HinfError::EigenFailure)?;
    let unstable = |l: &c64| {
        if discrete {
            l.norm() >= 1.0 - 1e-12
        } else {
            l.re >= -1e-12
        }
    };
    let modes: Vec<c64> = ev.into_iter().filter(unstable).collect();
    let Err(e) = check_modes(p, &modes) else {
        return Ok(());
    };
    let (balanced, _) = lti::balance_states(&p.sys);
    match GeneralizedPlant::new(balanced, p.nmeas, p.ncon) {
        Ok(q) if check_modes(&q, &modes).is_ok() => Ok(()),
        _ => Err(e),
    }
}

/// The PBH tests of [`check_stabilizable_detectable`] at the given modes.
fn check_modes(p: &GeneralizedPlant, modes: &[c64]) -> Result<(), HinfError> {
    let b = p.blocks();
    for l in modes {
        if !pbh_ok(&b.a, &b.b2, *l) {
            return Err(HinfError::AssumptionFailed {
                assumption: "(A, B2) stabilizable".into(),
                detail: format!(
                    "the mode at {:.6}{:+.6}i (|lambda| = {:.6}, real part {:.6}) is not controllable from u, so no controller stabilizes the plant",
                    l.re, l.im, l.norm(), l.re
                ),
            });
        }
        let At = b.a.transpose().to_owned();
        let Ct = b.c2.transpose().to_owned();
        if !pbh_ok(&At, &Ct, l.conj()) {
            return Err(HinfError::AssumptionFailed {
                assumption: "(C2, A) detectable".into(),
                detail: format!(
                    "the mode at {:.6}{:+.6}i (|lambda| = {:.6}, real part {:.6}) is not observable from y, so no controller stabilizes the plant",
                    l.re, l.im, l.norm(), l.re
                ),
            });
        }
    }
    Ok(())
}

/// Modes `λ` of a continuous plant with `−Re λ < rel · max |λ(A)|` that `u` cannot move or
/// `y` cannot see (PBH on the balanced plant): every closed loop keeps them as poles, so no
/// controller gives a larger relative margin than they have.
pub fn fixed_modes_near_axis(p: &GeneralizedPlant, rel: f64) -> Result<Vec<c64>, HinfError> {
    let (balanced, _) = lti::balance_states(&p.sys);
    let b = GeneralizedPlant::new(balanced, p.nmeas, p.ncon)?.blocks();
    let ev = eigenvalues(&b.a).ok_or(HinfError::EigenFailure)?;
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let At = b.a.transpose().to_owned();
    let Ct = b.c2.transpose().to_owned();
    Ok(ev
        .into_iter()
        .filter(|l| -l.re < rel * rho)
        .filter(|l| !pbh_ok(&b.a, &b.b2, *l) || !pbh_ok(&At, &Ct, l.conj()))
        .collect())
}

/// Which disturbance channels miss a mode of a continuous plant on the imaginary axis:
/// `(b1, c1)` with `b1` when `[A − jωI, B₁]` loses row rank and `c1` when `[A − jωI; C₁]`
/// loses column rank at some `jω = j Im λ` of an eigenvalue with
/// `|Re λ| ≤ AXIS_REL · max |λ(A)|` (PBH on the balanced plant, at the point of the axis
/// itself so that a Jordan block's rounding-split eigenvalues are tested where they belong).
///
/// Such a mode (COMPleib AC1, ROC4, ROC5, TF1–TF3: integrators that `w` does not drive or
/// `z` does not see) is an imaginary-axis eigenvalue of both Hamiltonians of every γ and
/// every ε of the `u`/`v` regularization — (A3)/(A4) fail however `D₁₂`, `D₂₁` are
/// completed — so the Riccati equations have no stabilizing solution. `false, false` for a
/// discrete plant.
pub fn disturbance_blind_axis_modes(p: &GeneralizedPlant) -> Result<(bool, bool), HinfError> {
    if p.sys.is_discrete() {
        return Ok((false, false));
    }
    let (balanced, _) = lti::balance_states(&p.sys);
    let b = GeneralizedPlant::new(balanced, p.nmeas, p.ncon)?.blocks();
    let ev = eigenvalues(&b.a).ok_or(HinfError::EigenFailure)?;
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let At = b.a.transpose().to_owned();
    let Ct = b.c1.transpose().to_owned();
    let (mut b1, mut c1) = (false, false);
    for l in ev.iter().filter(|l| l.re.abs() <= AXIS_REL * rho) {
        let jw = c64::new(0.0, l.im);
        b1 |= !pbh_ok(&b.a, &b.b1, jw);
        c1 |= !pbh_ok(&At, &Ct, jw.conj());
    }
    Ok((b1, c1))
}

/// Eigenvalues this close to the axis (relative to the spectral radius) count as on it in
/// [`disturbance_blind_axis_modes`]: a Jordan block of size k at 0 splits by rounding to
/// `ε^{1/k}` (3-blocks: 6e-6), the PBH test at the axis point then decides.
const AXIS_REL: f64 = 1e-5;

/// Run all checks; the first failure is returned, naming the assumption.
pub fn check_assumptions(p: &GeneralizedPlant) -> Result<(), HinfError> {
    check_stabilizable_detectable(p)?;
    let b = p.blocks();
    if rank(&b.d12, REL_TOL) < p.ncon {
        return Err(HinfError::AssumptionFailed {
            assumption: "D12 has full column rank".into(),
            detail: format!(
                "rank(D12) = {} < ncon = {} (singular problem: use regularization = auto, shift or epsilon=VALUE, or method = lmi)",
                rank(&b.d12, REL_TOL),
                p.ncon
            ),
        });
    }
    if rank(&b.d21, REL_TOL) < p.nmeas {
        return Err(HinfError::AssumptionFailed {
            assumption: "D21 has full row rank".into(),
            detail: format!(
                "rank(D21) = {} < nmeas = {} (singular problem: use regularization = auto, shift or epsilon=VALUE, or method = lmi)",
                rank(&b.d21, REL_TOL),
                p.nmeas
            ),
        });
    }
    let n = p.nstates();
    let top = blocks(&[&[&b.a, &b.b2], &[&b.c1, &b.d12]]);
    let bot = blocks(&[&[&b.a, &b.b1], &[&b.c2, &b.d21]]);
    let to_c = |M: &Mat<f64>, lam: c64| {
        Mat::from_fn(M.nrows(), M.ncols(), |i, j| {
            let v = c64::new(M[(i, j)], 0.0);
            if i < n && j < n && i == j {
                v - lam
            } else {
                v
            }
        })
    };
    for lam in boundary_points(p) {
        if sv_ratio(&to_c(&top, lam)) <= REL_TOL {
            return Err(HinfError::AssumptionFailed {
                assumption:
                    "[A - lambda I, B2; C1, D12] has full column rank on the stability boundary"
                        .into(),
                detail: format!(
                    "rank drop at lambda = {:.6}{:+.6}i (G12 has a zero there)",
                    lam.re, lam.im
                ),
            });
        }
        if sv_ratio(&to_c(&bot, lam).transpose().to_owned()) <= REL_TOL {
            return Err(HinfError::AssumptionFailed {
                assumption:
                    "[A - lambda I, B1; C2, D21] has full row rank on the stability boundary".into(),
                detail: format!(
                    "rank drop at lambda = {:.6}{:+.6}i (G21 has a zero there)",
                    lam.re, lam.im
                ),
            });
        }
    }
    Ok(())
}
