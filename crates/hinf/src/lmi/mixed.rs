//! Discrete H2 and mixed H2/H∞ synthesis by LMIs with a common Lyapunov matrix.
#![allow(non_snake_case)]

use super::affine::{Aff, Vars};
use super::closed_loop::{alloc, closed_loop, h2_lmis, hinf_lmi, select_cols, select_rows};
use super::reconstruction::{prepared, reconstruct, undo_d22};
use super::scaling::scale_z;
use super::solve::{solve_lmis, LmiAccuracy, LmiOptions};
use crate::linalg::{eye, tr};
use crate::plant::GeneralizedPlant;
use crate::problem::{controller_back, HinfsynOptions};
use crate::HinfError;
use lti::StateSpace;

/// Channel selection and level of a mixed H2/H∞ design (indices into `z` and `w`).
#[derive(Debug, Clone)]
pub struct MixedSpec {
    /// ‖T_{z∞ w∞}‖∞ ≤ gamma_inf.
    pub gamma_inf: f64,
    pub hinf_z: Vec<usize>,
    pub hinf_w: Vec<usize>,
    pub h2_z: Vec<usize>,
    pub h2_w: Vec<usize>,
}

impl MixedSpec {
    /// Both constraints on the whole `w → z` channel.
    pub fn full(p: &GeneralizedPlant, gamma_inf: f64) -> Self {
        Self {
            gamma_inf,
            hinf_z: (0..p.nz()).collect(),
            hinf_w: (0..p.nw()).collect(),
            h2_z: (0..p.nz()).collect(),
            h2_w: (0..p.nw()).collect(),
        }
    }
}

/// Result of an H2 or mixed design.
#[derive(Debug, Clone)]
pub struct H2LmiResult {
    pub controller: StateSpace,
    pub closed_loop: StateSpace,
    /// LMI bound `√tr W` on the H2 norm of the H2 channel.
    pub h2_bound: f64,
    /// Verified H2 norm of the H2 channel of the closed loop.
    pub h2_norm: f64,
    /// Verified H∞ norm of the H∞ channel (mixed designs; NaN for pure H2).
    pub hinf_norm: f64,
    pub accuracy: LmiAccuracy,
}

pub(super) fn sub_channel(
    cl: &StateSpace,
    zs: &[usize],
    ws: &[usize],
) -> Result<StateSpace, HinfError> {
    Ok(StateSpace::new(
        cl.a.clone(),
        select_cols(&cl.b, ws),
        select_rows(&cl.c, zs),
        select_cols(&select_rows(&cl.d, zs), ws),
        cl.sample_time,
    )?)
}

/// Discrete H2 (`spec = None`) or mixed H2/H∞ synthesis by LMIs, with the output scaling
/// `z ← z/σ` (σ = the best verified H2 norm so far, γ∞ scaled alike; at most three
/// passes). Only designs whose rebuilt controller meets `‖T∞‖∞ ≤ γ∞ (1 + 1e-6)` on the
/// original plant are returned.
pub fn h2hinf_lmi(
    p: &GeneralizedPlant,
    spec: Option<&MixedSpec>,
    lmi: &LmiOptions,
) -> Result<H2LmiResult, HinfError> {
    let meets = |r: &H2LmiResult| spec.is_none_or(|s| r.hinf_norm <= s.gamma_inf * (1.0 + 1e-6));
    let mut best: Option<H2LmiResult> = None;
    let mut sigma = 1.0;
    let mut last_err = None;
    for pass in 0..3 {
        let ps = scale_z(p, sigma)?;
        let spec_s = spec.map(|s| MixedSpec {
            gamma_inf: s.gamma_inf / sigma,
            ..s.clone()
        });
        let r = match h2hinf_lmi_once(&ps, spec_s.as_ref(), lmi) {
            Ok(r) => r,
            Err(e) => {
                last_err = Some(e);
                if pass == 0 {
                    // unscaled solve failed: retry at the H∞ level's scale (or 10)
                    sigma = spec.map_or(10.0, |s| s.gamma_inf);
                    continue;
                }
                break;
            }
        };
        let closed_loop = p.close_loop(&r.controller)?;
        let (h2z, h2w): (Vec<usize>, Vec<usize>) = spec
            .map_or(((0..p.nz()).collect(), (0..p.nw()).collect()), |s| {
                (s.h2_z.clone(), s.h2_w.clone())
            });
        let h2_norm = lti::h2_norm(&sub_channel(&closed_loop, &h2z, &h2w)?)?;
        let hinf_norm = match spec {
            Some(s) => {
                lti::hinf_norm(&sub_channel(&closed_loop, &s.hinf_z, &s.hinf_w)?, 1e-9)?.value
            }
            None => f64::NAN,
        };
        let cand = H2LmiResult {
            controller: r.controller,
            closed_loop,
            h2_bound: r.h2_bound * sigma,
            h2_norm,
            hinf_norm,
            accuracy: r.accuracy,
        };
        sigma = h2_norm;
        let better = best
            .as_ref()
            .is_none_or(|b| !meets(b) || (meets(&cand) && cand.h2_norm < b.h2_norm));
        if better {
            best = Some(cand);
        }
    }
    match best {
        Some(b) if meets(&b) => Ok(b),
        Some(b) => Err(HinfError::Lmi {
            status: format!("{:?}", b.accuracy),
            detail: format!(
                "the rebuilt controller violates the H-infinity constraint: {} > gamma_inf = {}",
                b.hinf_norm,
                spec.map_or(f64::NAN, |s| s.gamma_inf)
            ),
        }),
        None => Err(last_err.unwrap_or(HinfError::Lmi {
            status: "not solved".into(),
            detail: "no pass produced a solution".into(),
        })),
    }
}

pub(super) fn h2hinf_lmi_once(
    p: &GeneralizedPlant,
    spec: Option<&MixedSpec>,
    lmi: &LmiOptions,
) -> Result<H2LmiResult, HinfError> {
    if !p.sys.is_discrete() {
        return Err(HinfError::WrongTimeDomain {
            what: "LMI H2 / mixed synthesis".into(),
            expected:
                "applied to a discrete plant (the H2 norm is not preserved by the bilinear map)"
                    .into(),
        });
    }
    let opts = HinfsynOptions::default();
    let (prep, d22) = prepared(p, &opts)?;
    let b = prep.plant.blocks();
    let mut vars = Vars::default();
    let v = alloc(&prep.plant, &mut vars);
    let all_z: Vec<usize> = (0..p.nz()).collect();
    let all_w: Vec<usize> = (0..p.nw()).collect();
    let (h2z, h2w) = spec.map_or((all_z.clone(), all_w.clone()), |s| {
        (s.h2_z.clone(), s.h2_w.clone())
    });
    let W = vars.sym(h2z.len());
    let cl2 = closed_loop(&b, &v, &h2z, &h2w);
    let (f1, f2) = h2_lmis(&cl2, &W);
    let mut lmis = vec![f1, f2];
    if let Some(s) = spec {
        if !(s.gamma_inf.is_finite() && s.gamma_inf > 0.0) {
            return Err(HinfError::InvalidOption {
                name: "gamma_inf".into(),
                value: s.gamma_inf.to_string(),
                allowed: "finite and > 0".into(),
            });
        }
        let cli = closed_loop(&b, &v, &s.hinf_z, &s.hinf_w);
        let g2 = s.gamma_inf * s.gamma_inf;
        lmis.push(hinf_lmi(
            &cli,
            Aff::cst(&crate::linalg::scale(&eye(s.hinf_z.len()), g2)),
        ));
    }
    // minimize tr W
    let mut c = vec![0.0; vars.count];
    for &(var, r, cc, a) in &W.terms {
        if r == cc {
            c[var] += a;
        }
    }
    let sol = solve_lmis(vars.count, &c, &lmis, lmi)?;
    let k = undo_d22(&reconstruct(&b, &v, &sol.x, p.sys.sample_time)?, &d22)?;
    let controller = controller_back(&k, &prep, p)?;
    let closed_loop = p.close_loop(&controller)?;
    if !closed_loop.is_stable()? {
        return Err(HinfError::Lmi {
            status: format!("{:?}", sol.accuracy),
            detail: "the rebuilt controller does not stabilize the plant".into(),
        });
    }
    let h2_norm = lti::h2_norm(&sub_channel(&closed_loop, &h2z, &h2w)?)?;
    let hinf_norm = match spec {
        Some(s) => lti::hinf_norm(&sub_channel(&closed_loop, &s.hinf_z, &s.hinf_w)?, 1e-9)?.value,
        None => f64::NAN,
    };
    let trW: f64 = (0..h2z.len()).map(|i| W.value(&sol.x)[(i, i)]).sum();
    let _ = tr;
    Ok(H2LmiResult {
        controller,
        closed_loop,
        h2_bound: trW.max(0.0).sqrt(),
        h2_norm,
        hinf_norm,
        accuracy: sol.accuracy,
    })
}
