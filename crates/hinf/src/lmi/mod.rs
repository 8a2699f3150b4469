//! LMI synthesis (feature `sdp`): discrete-time H∞, H2 and mixed H2/H∞ output feedback by
//! the linearizing change of variables (Gahinet & Apkarian 1994; Scherer, Gahinet &
//! Chilali, IEEE TAC 42(7), 1997), solved with Clarabel's PSD cone.
//!
//! With full-order controller variables `X, Y` (symmetric), `Â, B̂, Ĉ, D̂` the closed-loop
//! data after the congruence `Π = [[Y, I], [Mᵀ, 0]]` are affine:
//! $$ \mathbf X = \begin{bmatrix} Y & I \\ I & X \end{bmatrix},\
//!    \mathbf A = \begin{bmatrix} AY + B_2\hat C & A + B_2\hat D C_2 \\ \hat A & XA + \hat B C_2 \end{bmatrix},\
//!    \mathbf B = \begin{bmatrix} B_1 + B_2\hat D D_{21} \\ XB_1 + \hat B D_{21} \end{bmatrix},$$
//! `𝐂 = [C₁Y + D₁₂Ĉ, C₁ + D₁₂D̂C₂]`, `𝐃 = D₁₁ + D₁₂D̂D₂₁`. Discrete H∞ (‖T‖∞² < t, `t`
//! minimized directly): `[[𝐗, 𝐀, 𝐁, 0], [𝐀ᵀ, 𝐗, 0, 𝐂ᵀ], [𝐁ᵀ, 0, I, 𝐃ᵀ], [0, 𝐂, 𝐃, tI]] ≻ 0`.
//! Discrete H2 (‖T‖₂² < tr W): `[[𝐗, 𝐀, 𝐁], [𝐀ᵀ, 𝐗, 0], [𝐁ᵀ, 0, I]] ≻ 0` and
//! `[[W, 𝐂, 𝐃], [𝐂ᵀ, 𝐗, 0], [𝐃ᵀ, 0, I]] ≻ 0`. Mixed: both with one common `𝐗` (the
//! SGC97 common-Lyapunov relaxation). Controller: `MNᵀ = I − YX` with `N = I`,
//! `D_K = D̂`, `C_K = (Ĉ − D_K C₂Y)M⁻ᵀ`, `B_K = B̂ − XB₂D_K`,
//! `A_K = (Â − B_KC₂Y − XB₂C_KMᵀ − X(A + B₂D_KC₂)Y)M⁻ᵀ`, then `D₂₂` by loop transformation.
#![allow(non_snake_case)]

mod affine;
mod solve;

pub use solve::{solve_lmis, LmiAccuracy, LmiOptions, LmiSolution};

use crate::hinfsyn::{
    controller_back, prepare, HinfsynOptions, HinfsynResult, Method, Regularization,
};
use crate::linalg::{eye, rsolve, tr};
use crate::plant::{GeneralizedPlant, PlantBlocks};
use crate::HinfError;
use affine::{Aff, Vars};
use faer::Mat;
use lti::StateSpace;

/// Controller variables of the change of variables.
struct CtrlVars {
    X: Aff,
    Y: Aff,
    Ah: Aff,
    Bh: Aff,
    Ch: Aff,
    Dh: Aff,
}

/// The affine closed-loop blocks for the channel `(rows of z, columns of w)`.
struct ClosedLoop {
    XX: Aff,
    AA: Aff,
    BB: Aff,
    CC: Aff,
    DD: Aff,
}

fn select_rows(m: &Mat<f64>, rows: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)])
}
fn select_cols(m: &Mat<f64>, cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), cols.len(), |i, j| m[(i, cols[j])])
}

fn closed_loop(b: &PlantBlocks, v: &CtrlVars, zs: &[usize], ws: &[usize]) -> ClosedLoop {
    let n = b.a.nrows();
    let B1 = select_cols(&b.b1, ws);
    let C1 = select_rows(&b.c1, zs);
    let D11 = select_cols(&select_rows(&b.d11, zs), ws);
    let D12 = select_rows(&b.d12, zs);
    let D21 = select_cols(&b.d21, ws);
    let I = Aff::identity(n);
    let XX = Aff::blocks(&[vec![v.Y.clone(), I.clone()], vec![I.clone(), v.X.clone()]]);
    let a11 = v.Y.lmul(&b.a).add(&v.Ch.lmul(&b.b2));
    let a12 = Aff::cst(&b.a).add(&v.Dh.lmul(&b.b2).rmul(&b.c2));
    let a21 = v.Ah.clone();
    let a22 = v.X.rmul(&b.a).add(&v.Bh.rmul(&b.c2));
    let AA = Aff::blocks(&[vec![a11, a12], vec![a21, a22]]);
    let b1 = Aff::cst(&B1).add(&v.Dh.lmul(&b.b2).rmul(&D21));
    let b2 = v.X.rmul(&B1).add(&v.Bh.rmul(&D21));
    let BB = Aff::blocks(&[vec![b1], vec![b2]]);
    let c1 = v.Y.lmul(&C1).add(&v.Ch.lmul(&D12));
    let c2 = Aff::cst(&C1).add(&v.Dh.lmul(&D12).rmul(&b.c2));
    let CC = Aff::blocks(&[vec![c1, c2]]);
    let DD = Aff::cst(&D11).add(&v.Dh.lmul(&D12).rmul(&D21));
    ClosedLoop { XX, AA, BB, CC, DD }
}

/// `[[𝐗, 𝐀, 𝐁, 0], [𝐀ᵀ, 𝐗, 0, 𝐂ᵀ], [𝐁ᵀ, 0, I, 𝐃ᵀ], [0, 𝐂, 𝐃, level]]` with `level = t I`.
fn hinf_lmi(cl: &ClosedLoop, level: Aff) -> Aff {
    let (n2, m, p) = (cl.XX.rows(), cl.BB.cols(), cl.CC.rows());
    Aff::blocks(&[
        vec![
            cl.XX.clone(),
            cl.AA.clone(),
            cl.BB.clone(),
            Aff::zeros(n2, p),
        ],
        vec![cl.AA.t(), cl.XX.clone(), Aff::zeros(n2, m), cl.CC.t()],
        vec![cl.BB.t(), Aff::zeros(m, n2), Aff::identity(m), cl.DD.t()],
        vec![Aff::zeros(p, n2), cl.CC.clone(), cl.DD.clone(), level],
    ])
}

fn h2_lmis(cl: &ClosedLoop, W: &Aff) -> (Aff, Aff) {
    let (n2, m, p) = (cl.XX.rows(), cl.BB.cols(), cl.CC.rows());
    let first = Aff::blocks(&[
        vec![cl.XX.clone(), cl.AA.clone(), cl.BB.clone()],
        vec![cl.AA.t(), cl.XX.clone(), Aff::zeros(n2, m)],
        vec![cl.BB.t(), Aff::zeros(m, n2), Aff::identity(m)],
    ]);
    let second = Aff::blocks(&[
        vec![W.clone(), cl.CC.clone(), cl.DD.clone()],
        vec![cl.CC.t(), cl.XX.clone(), Aff::zeros(n2, m)],
        vec![cl.DD.t(), Aff::zeros(m, n2), Aff::identity(m)],
    ]);
    let _ = p;
    (first, second)
}

fn alloc(p: &GeneralizedPlant, vars: &mut Vars) -> CtrlVars {
    let (n, m2, p2) = (p.nstates(), p.ncon, p.nmeas);
    CtrlVars {
        X: vars.sym(n),
        Y: vars.sym(n),
        Ah: vars.full(n, n),
        Bh: vars.full(n, p2),
        Ch: vars.full(m2, n),
        Dh: vars.full(m2, p2),
    }
}

/// Rebuild `K` from the solved variables; the plant must have `D₂₂ = 0` here.
fn reconstruct(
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
fn undo_d22(k: &StateSpace, d22: &Mat<f64>) -> Result<StateSpace, HinfError> {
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
fn prepared(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
) -> Result<(crate::hinfsyn::Prepared, Mat<f64>), HinfError> {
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

/// `z ← z / σ` (rows of `C₁`, `D₁₁`, `D₁₂`): every closed-loop norm scales by `1/σ` and the
/// optimal controllers are unchanged. Clarabel stalls far from the optimum when the optimal
/// level is large (measured on SB10DD's example, γ_opt = 111: LMI bound 94 at σ = 1,
/// 111.56 at σ = 10, 111.88 at σ = 100), so the LMIs are solved twice: once as given, then
/// with σ = the norm achieved by the first pass's (verified) controller, making the second
/// problem's optimum ≈ 1.
fn scale_z(p: &GeneralizedPlant, sigma: f64) -> Result<GeneralizedPlant, HinfError> {
    let s = &p.sys;
    let nz = p.nz();
    let c = Mat::from_fn(s.c.nrows(), s.c.ncols(), |i, j| {
        if i < nz {
            s.c[(i, j)] / sigma
        } else {
            s.c[(i, j)]
        }
    });
    let d = Mat::from_fn(s.d.nrows(), s.d.ncols(), |i, j| {
        if i < nz {
            s.d[(i, j)] / sigma
        } else {
            s.d[(i, j)]
        }
    });
    GeneralizedPlant::new(
        StateSpace::new(s.a.clone(), s.b.clone(), c, d, s.sample_time)?,
        p.nmeas,
        p.ncon,
    )
}

/// H∞ synthesis by LMIs with the output scaling `z ← z/σ` (see the private `scale_z`), repeated (at most three
/// passes) while the verified closed-loop norm improves; see [`hinfsyn_lmi_once`].
pub fn hinfsyn_lmi(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
    lmi: &LmiOptions,
) -> Result<HinfsynResult, HinfError> {
    let mut best = hinfsyn_lmi_once(p, opts, lmi)?;
    for _pass in 1..3 {
        let sigma = best.closed_loop_norm;
        if !(sigma.is_finite() && sigma > 0.0) {
            break;
        }
        let Ok(mut next) = hinfsyn_lmi_once(&scale_z(p, sigma)?, opts, lmi) else {
            break;
        };
        // re-close on the original plant; the controller is the same object
        next.closed_loop = p.close_loop(&next.controller)?;
        next.closed_loop_norm = lti::hinf_norm(&next.closed_loop, 1e-9)?.value;
        next.gamma = next.closed_loop_norm;
        next.gamma_bracket = (next.gamma_bracket.0 * sigma, next.gamma_bracket.1 * sigma);
        next.preprocessing
            .push(format!("performance outputs scaled by 1/{sigma:.6e}"));
        if next.closed_loop_norm < best.closed_loop_norm * (1.0 - 1e-9) {
            best = next;
        } else {
            break;
        }
    }
    Ok(best)
}

/// H∞ synthesis by LMIs: minimize `t = γ²` directly. `gamma` in the result is the verified
/// closed-loop norm of the rebuilt controller; `gamma_bracket = (√t, √t)` is the LMI value.
pub fn hinfsyn_lmi_once(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
    lmi: &LmiOptions,
) -> Result<HinfsynResult, HinfError> {
    let (prep, d22) = prepared(p, opts)?;
    let b = prep.plant.blocks();
    let mut vars = Vars::default();
    let v = alloc(&prep.plant, &mut vars);
    let (_, ti) = vars.scalar();
    let zs: Vec<usize> = (0..prep.plant.nz()).collect();
    let ws: Vec<usize> = (0..prep.plant.nw()).collect();
    let cl = closed_loop(&b, &v, &zs, &ws);
    // t·I on the diagonal of the last block
    let level = Aff {
        constant: Mat::zeros(zs.len(), zs.len()),
        terms: (0..zs.len()).map(|i| (ti, i, i, 1.0)).collect(),
    };
    let F = hinf_lmi(&cl, level);
    let mut c = vec![0.0; vars.count];
    c[ti] = 1.0;
    let sol = solve_lmis(vars.count, &c, &[F], lmi)?;
    let t_opt = sol.x[ti].max(0.0);
    finish_hinf(p, &prep, &b, &v, &sol, &d22, t_opt.sqrt())
}

fn finish_hinf(
    p: &GeneralizedPlant,
    prep: &crate::hinfsyn::Prepared,
    b: &PlantBlocks,
    v: &CtrlVars,
    sol: &LmiSolution,
    d22: &Mat<f64>,
    gamma_lmi: f64,
) -> Result<HinfsynResult, HinfError> {
    let k = undo_d22(&reconstruct(b, v, &sol.x, prep.plant.sys.sample_time)?, d22)?;
    let controller = controller_back(&k, prep, p)?;
    let closed_loop = p.close_loop(&controller)?;
    if !closed_loop.is_stable()? {
        return Err(HinfError::Lmi {
            status: format!("{:?}", sol.accuracy),
            detail: "the rebuilt controller does not stabilize the plant".into(),
        });
    }
    let closed_loop_norm = lti::hinf_norm(&closed_loop, 1e-9)?.value;
    let mut notes = prep.notes.clone();
    notes.push(format!(
        "LMI {:?}: {} iterations, primal residual {:.2e}, dual residual {:.2e}",
        sol.accuracy, sol.iterations, sol.primal_residual, sol.dual_residual
    ));
    Ok(HinfsynResult {
        controller,
        closed_loop,
        gamma: closed_loop_norm,
        closed_loop_norm,
        gamma_bracket: (gamma_lmi, gamma_lmi),
        iterations: sol.iterations as usize,
        conditioning: Default::default(),
        method: Method::Lmi,
        preprocessing: notes,
    })
}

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

fn sub_channel(cl: &StateSpace, zs: &[usize], ws: &[usize]) -> Result<StateSpace, HinfError> {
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

fn h2hinf_lmi_once(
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
