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
//!
//! γ_opt alone comes from the projected LMIs in `X, Y` ([`gamma_opt_lmi`], module
//! `projected`), which stay small for large plants. Every H∞ solve is repeated in rescaled
//! coordinates (see [`hinfsyn_lmi`] for why and how).
//!
//! Time domains: H∞ on continuous plants goes through the Cayley map of
//! [`crate::hinfsyn`](mod@crate::hinfsyn) (it preserves H∞ norms and closed-loop stability). The H2 and mixed
//! H2/H∞ LMIs ([`h2hinf_lmi`]) are discrete-only — the bilinear map does not preserve H2
//! norms — and refuse continuous plants with [`HinfError::WrongTimeDomain`]; continuous H2
//! is [`crate::h2syn()`]'s two CAREs.
#![allow(non_snake_case)]

mod affine;
pub mod projected;
mod solve;

pub use projected::LmiGamma;
pub use solve::{solve_lmis, LmiAccuracy, LmiOptions, LmiSolution};

use crate::problem::{
    controller_back, prepare, HinfsynOptions, HinfsynResult, Method, Prepared, Regularization,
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

/// `z ← z / σ` (rows of `C₁`, `D₁₁`, `D₁₂`): every closed-loop norm scales by `1/σ` and the
/// optimal controllers are unchanged. With σ ≈ the optimum the rescaled problem's optimum is
/// ≈ 1 (on SB10DD's example, γ_opt = 111, Clarabel stopped at 94 unscaled); for the H2 and
/// mixed designs this is the only rescaling between passes.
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

/// `x ← T x̃` on every state of the plant: `(T⁻¹AT, T⁻¹B, CT, D)`; transfer functions and
/// hence the controllers of the problem are unchanged.
fn transform_states(
    p: &GeneralizedPlant,
    T: &Mat<f64>,
    Tinv: &Mat<f64>,
) -> Result<GeneralizedPlant, HinfError> {
    let s = &p.sys;
    GeneralizedPlant::new(
        StateSpace::new(
            Tinv * &s.a * T,
            Tinv * &s.b,
            &s.c * T,
            s.d.clone(),
            s.sample_time,
        )?,
        p.nmeas,
        p.ncon,
    )
}

/// The balancing similarity of a pair `X, Y ≻ 0`: `T` with `TᵀXT = T⁻¹YT⁻ᵀ = Σ`,
/// `Σ = diag(√λ(XY))`. With `X = RᵀR`, `R = diag(√s)Vᵀ` from `X = V diag(s) Vᵀ`, and
/// `RYRᵀ = U Σ² Uᵀ`: `T = R⁻¹UΣ^{1/2}`, `T⁻¹ = Σ^{-1/2}UᵀR`. `None` when either matrix is
/// not numerically positive definite.
fn balancing(X: &Mat<f64>, Y: &Mat<f64>) -> Option<(Mat<f64>, Mat<f64>)> {
    let n = X.nrows();
    let ex = crate::linalg::sym(X)
        .self_adjoint_eigen(faer::Side::Lower)
        .ok()?;
    let s = ex.S().column_vector();
    let smax = (0..n).map(|i| s[i]).fold(0.0, f64::max);
    if !(0..n).all(|i| s[i] > 1e-12 * smax) {
        return None;
    }
    let V = ex.U();
    let R = Mat::from_fn(n, n, |i, j| s[i].sqrt() * V[(j, i)]);
    let Rinv = Mat::from_fn(n, n, |i, j| V[(i, j)] / s[j].sqrt());
    let ey = crate::linalg::sym(&(&R * Y * tr(R.as_ref())))
        .self_adjoint_eigen(faer::Side::Lower)
        .ok()?;
    let l = ey.S().column_vector();
    let lmax = (0..n).map(|i| l[i]).fold(0.0, f64::max);
    if !(0..n).all(|i| l[i] > 1e-12 * lmax) {
        return None;
    }
    let U = ey.U();
    // Σ^{1/2} = λ^{1/4}
    let q: Vec<f64> = (0..n).map(|i| l[i].sqrt().sqrt()).collect();
    let T = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| Rinv[(i, k)] * U[(k, j)]).sum::<f64>() * q[j]
    });
    let Tinv = Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| U[(k, i)] * R[(k, j)]).sum::<f64>() / q[i]
    });
    (crate::linalg::all_finite(&T) && crate::linalg::all_finite(&Tinv)).then_some((T, Tinv))
}

/// One solve of the H∞ LMI (minimize `t`, `‖T_zw‖∞² < t`) on a discrete plant with `D₂₂ = 0`.
struct HinfPass {
    sol: LmiSolution,
    v: CtrlVars,
    b: PlantBlocks,
    t: f64,
}

fn solve_hinf(q: &GeneralizedPlant, lmi: &LmiOptions) -> Result<HinfPass, HinfError> {
    let b = q.blocks();
    let mut vars = Vars::default();
    let v = alloc(q, &mut vars);
    let (_, ti) = vars.scalar();
    let zs: Vec<usize> = (0..q.nz()).collect();
    let ws: Vec<usize> = (0..q.nw()).collect();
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
    let t = sol.x[ti].max(0.0);
    Ok(HinfPass { sol, v, b, t })
}

/// The coordinates a solution suggests for the next solve: performance outputs scaled by
/// `1/√t` (optimum ≈ 1) and states by the balancing similarity of its `X, Y` (both ≈ `Σ`).
/// Returns the new plant and `√t`.
fn rescale(
    q: &GeneralizedPlant,
    t: f64,
    X: &Mat<f64>,
    Y: &Mat<f64>,
) -> Result<Option<(GeneralizedPlant, f64)>, HinfError> {
    let s = t.sqrt();
    if !(s.is_finite() && s > 0.0) {
        return Ok(None);
    }
    let mut next = scale_z(q, s)?;
    if let Some((T, Tinv)) = balancing(X, Y) {
        next = transform_states(&next, &T, &Tinv)?;
    }
    Ok(Some((next, s)))
}

/// A sequence of projected passes: the last solved pass (its `t` in the starting plant's
/// units via `sigma`), the coordinates it suggests for a next solve (`next`, `next_sigma`),
/// the number of passes, and whether the last two values of `√t·σ` agree to [`SETTLED`].
struct Passes {
    r: projected::Projected,
    sigma: f64,
    next: GeneralizedPlant,
    next_sigma: f64,
    count: usize,
    settled: bool,
    /// `(t, tr(R + S))` of the first pass, in the starting plant's coordinates.
    first: (f64, f64),
}

impl Passes {
    /// `(√t_dual, √t)` of the last pass in the starting plant's units, ordered (the
    /// projected dual and primal values can cross by rounding).
    fn bracket(&self) -> (f64, f64) {
        let gd = self.r.t_dual.max(0.0).sqrt() * self.sigma;
        let gp = self.r.t.sqrt() * self.sigma;
        (gd.min(gp), gd.max(gp))
    }
}

/// Relative change of `√t·σ` between the last two passes below which the passes count as
/// settled: the well-conditioned examples settle to < 5e-6 (SB10DD, SB10FD, SGC97 Ex. 7,
/// case 1), S&P Ex. 2.11 drifts by 9e-3 from pass to pass.
const SETTLED: f64 = 1e-4;

/// Weight `ε` of the trace regularization in [`projected_passes`], relative to `t`: on
/// S&P Ex. 2.11 it gives `δ = 1.04e-5` in the first pass, where a fixed `δ = 1e-5` had been
/// measured to bring `R, S` from 1e6 down to 1e4–1e5.
const TRACE_WEIGHT: f64 = 30.0;

/// Factor of `ε` from one regularized pass to the next: a strong first pass bounds `R, S`,
/// the later ones refine with less bias (with `ε = 30` in every pass the S&P values rose to
/// 2.18 and 4.37, the regularization dominating `t`).
const TRACE_DECAY: f64 = 1.0 / 30.0;

fn trace(m: &Mat<f64>) -> f64 {
    (0..m.nrows()).map(|i| m[(i, i)]).sum()
}

/// Projected passes from the plant `q0`, each in the coordinates the previous one suggests
/// ([`rescale`]). With `trace_weight = ε > 0` each pass minimizes `t + δ tr(R + S)` with
/// `δ = ε t₀ / tr(R₀ + S₀)`, `(t₀, R₀, S₀)` the previous pass (`first` for the first) in the
/// coordinates of the new one (after the rescaling `t₀ = 1`, `tr R₀ = tr S₀ = tr Σ`): the
/// term keeps `R, S` at the size the constraints need instead of letting them follow an
/// unbounded direction of the feasible set. Stops early when `√t·σ` changes by < 1e-7.
fn projected_passes(
    q0: &GeneralizedPlant,
    lmi: &LmiOptions,
    trace_weight: f64,
    first: Option<(f64, f64)>,
) -> Result<Passes, HinfError> {
    let mut q = q0.clone();
    let mut sigma = 1.0;
    let mut last: Option<(projected::Projected, f64)> = None;
    let mut values: Vec<f64> = Vec::new();
    // the previous pass's (t₀, tr(R₀ + S₀)) in the current coordinates
    let mut scale = first;
    let mut first_scale = (0.0, 0.0);
    for k in 0..lmi.passes.max(1) {
        let delta = match scale {
            Some((t0, s0)) if trace_weight > 0.0 && t0 > 0.0 && s0 > 0.0 => {
                trace_weight * TRACE_DECAY.powi(k as i32) * t0 / s0
            }
            _ => 0.0,
        };
        let r = match projected::solve_projected(&q.blocks(), lmi, delta) {
            Ok(r) => r,
            Err(e) if last.is_none() => return Err(e),
            Err(_) => break,
        };
        let g = r.t.sqrt() * sigma;
        if values.is_empty() {
            first_scale = (r.t, trace(&r.R) + trace(&r.S));
        }
        let converged = values.last().is_some_and(|&l| (l - g).abs() <= 1e-7 * g);
        values.push(g);
        let rescaled = rescale(&q, r.t, &r.S, &r.R)?;
        let (R, S) = (r.R.clone(), r.S.clone());
        last = Some((r, sigma));
        let Some((next, s)) = rescaled else {
            break;
        };
        scale = Some((
            1.0,
            2.0 * balanced_trace(&R, &S).unwrap_or(trace(&R) + trace(&S)),
        ));
        q = next;
        sigma *= s;
        if converged {
            break;
        }
    }
    let (r, s_last) = last.expect("at least one pass solved");
    let n = values.len();
    let settled = n >= 2 && (values[n - 1] - values[n - 2]).abs() <= SETTLED * values[n - 1];
    Ok(Passes {
        r,
        sigma: s_last,
        next: q,
        next_sigma: sigma,
        count: n,
        settled,
        first: first_scale,
    })
}

/// `tr Σ = Σᵢ √λᵢ(RS)` (the trace of the balanced pair, [`balancing`]).
fn balanced_trace(R: &Mat<f64>, S: &Mat<f64>) -> Option<f64> {
    let ev = crate::linalg::eigenvalues(&(R * S))?;
    let t: f64 = ev.iter().map(|l| l.re.max(0.0).sqrt()).sum();
    (t.is_finite() && t > 0.0).then_some(t)
}

/// The coordinate-finding passes: the plain ones ([`projected_passes`] without
/// regularization) and, when they have not settled (their last two values differ by more
/// than [`SETTLED`]), trace-regularized passes followed by one plain pass in the coordinates
/// they suggest. Returns the plain result, and the regularized passes with their final plain
/// pass (σ of both relative to `q0`).
///
/// Why: on S&P Ex. 2.11 and the MIT 16.323 mixsyn example `W₁ = (s/1.5 + 10)/(s + 1e-3)`
/// has a pole that no controller moves; the plain passes' `R, S` grow to 1e5–1e6 along an
/// unbounded direction of the feasible set, Clarabel's tolerances are relative to that size
/// and its values drift upward from pass to pass (S&P: 1.3687, 1.3802, 1.3928 for γ_opt =
/// 1.3659). The regularized passes keep `R, S` at 1e2–1e4; they give biased values of `t`
/// but good coordinates, in which the plain pass reaches γ_opt. Each candidate is a solved
/// LMI in its own right: the caller keeps the lower one.
fn coordinate_passes(
    q0: &GeneralizedPlant,
    lmi: &LmiOptions,
) -> Result<(Passes, Option<(Passes, Passes)>), HinfError> {
    let plain = projected_passes(q0, lmi, 0.0, None)?;
    if plain.settled {
        return Ok((plain, None));
    }
    // `plain.first` is in q0's coordinates, those of the first regularized pass. One pass
    // more than the plain ones: with ε = 30, 1, 1/30, 1/900 the last regularized pass is
    // nearly unbiased (S&P: 1.36883, then the plain pass 1.365994; with three regularized
    // passes the MIT example's full LMI came out 1.6e-3 above γ_opt)
    let more = LmiOptions {
        passes: lmi.passes.max(1) + 1,
        ..lmi.clone()
    };
    let reg = match projected_passes(q0, &more, TRACE_WEIGHT, Some(plain.first)) {
        Ok(r) => r,
        Err(_) => return Ok((plain, None)),
    };
    let one = LmiOptions {
        passes: 1,
        ..lmi.clone()
    };
    match projected_passes(&reg.next, &one, 0.0, None) {
        Ok(mut fin) => {
            fin.sigma *= reg.next_sigma;
            fin.next_sigma *= reg.next_sigma;
            fin.count += reg.count;
            Ok((plain, Some((reg, fin))))
        }
        Err(_) => Ok((plain, None)),
    }
}

/// The lower of the plain and the regularized-then-plain projected values.
fn best_projected(plain: &Passes, reg: Option<&(Passes, Passes)>) -> bool {
    reg.is_some_and(|(_, fin)| fin.r.t.sqrt() * fin.sigma < plain.r.t.sqrt() * plain.sigma)
}

/// γ_opt by the projected LMIs (module [`projected`]): `t = γ²` minimized over `R, S` only,
/// in passes rescaled as in [`hinfsyn_lmi`]. No controller is built; this is the LMI value
/// of γ_opt for plants too large for the full LMI.
pub fn gamma_opt_lmi(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
    lmi: &LmiOptions,
) -> Result<LmiGamma, HinfError> {
    let (prep, _d22) = prepared(p, opts)?;
    let (plain, reg) = coordinate_passes(&prep.plant, lmi)?;
    let pick = match &reg {
        Some((_, fin)) if best_projected(&plain, reg.as_ref()) => fin,
        _ => &plain,
    };
    let (gamma_dual, gamma) = (
        pick.r.t_dual.max(0.0).sqrt() * pick.sigma,
        pick.r.t.sqrt() * pick.sigma,
    );
    Ok(LmiGamma {
        gamma,
        gamma_dual,
        passes: pick.count,
        accuracy: pick.r.sol.accuracy,
        iterations: pick.r.sol.iterations,
    })
}

/// H∞ synthesis by LMIs (minimize `t = γ²`).
///
/// Why the passes: Clarabel's iterates stall far from the optimum when the optimal `X, Y`
/// are badly scaled — on SB10DD's example (γ_opt = 111.29) their eigenvalues spread over
/// [0.02, 1.7e3] and [31, 1.6e4], and the single solve stopped (NumericalError, residuals
/// ~1e-9, accepted as stalled) at γ = 112.3, 9e-3 above γ_opt even with `z` scaled to make
/// the optimum 1. Each pass therefore re-solves in the coordinates the previous solution
/// suggests (`z ← z/√t`, states by the balancing similarity `TᵀXT = T⁻¹YT⁻ᵀ = Σ` of its
/// `X, Y`); this is exact (the controllers of the problem are unchanged) and brings the
/// optimum near `t = 1`, `X = Y = Σ`. The cheap projected LMIs ([`gamma_opt_lmi`]) find the
/// coordinates; one full solve there (a second, rebalanced, if it is not within 1e-4 of the
/// projected value) builds the controller, verified on the closed loop.
///
/// When the passes do not settle (last two values apart by more than 1e-4 relative), a
/// second sequence minimizes `t + δ tr(X + Y)` with a decreasing weight `δ`, then `t` alone
/// in the coordinates it suggests, and the full LMI is solved in these coordinates too.
/// Needed on S&P Ex. 2.11 and the MIT 16.323 mixsyn example, where a weight pole at
/// `s = −1e-3` that no controller moves lets `X, Y` grow to 1e6 and the plain passes drift
/// 2e-2 and 1e-1 above γ_opt. Every candidate is a solved LMI (a feasible point) or a
/// verified controller on its own: the lower projected value and the controller of lower
/// verified closed-loop norm are kept.
///
/// `gamma` and `closed_loop_norm` are the verified closed-loop norm of the rebuilt
/// controller; `gamma_bracket` = the projected LMI's dual and primal values
/// `(√t_dual, √t)` (ordered; they agree to the solver's tolerance) of the lower of the
/// candidate projected values, the LMI's estimate of γ_opt.
pub fn hinfsyn_lmi(
    p: &GeneralizedPlant,
    opts: &HinfsynOptions,
    lmi: &LmiOptions,
) -> Result<HinfsynResult, HinfError> {
    let (prep, d22) = prepared(p, opts)?;
    let (plain, reg) = coordinate_passes(&prep.plant, lmi)?;
    let bracket = match &reg {
        Some((_, fin)) if best_projected(&plain, reg.as_ref()) => fin.bracket(),
        _ => plain.bracket(),
    };
    let mut found = Found::default();
    // full-LMI starting coordinates: the plain passes' and, if run, the regularized passes'
    let mut starts = vec![(plain.next.clone(), plain.next_sigma, plain.count)];
    if let Some((r, fin)) = &reg {
        starts.push((r.next.clone(), r.next_sigma, r.count));
        starts.push((fin.next.clone(), fin.next_sigma, fin.count));
    }
    for (q, sigma, passes) in starts {
        full_solves(
            p,
            &prep,
            &d22,
            lmi,
            (q, sigma, passes),
            bracket.1,
            &mut found,
        )?;
    }
    match found.best {
        Some(mut b) => {
            b.gamma_bracket = bracket;
            // the LMI's estimate of γ_opt; a verified controller may do slightly better
            b.gamma_unregularized = bracket.1.min(b.closed_loop_norm);
            Ok(b)
        }
        None => Err(found.last_err.unwrap_or(HinfError::Lmi {
            status: "not solved".into(),
            detail: "no pass produced a verified controller".into(),
        })),
    }
}

/// The verified controller of lowest closed-loop norm so far, and the last failure.
#[derive(Default)]
struct Found {
    best: Option<HinfsynResult>,
    last_err: Option<HinfError>,
}

/// One full-LMI solve from the coordinates `q` (`σ` relative to the prepared plant), a
/// second one rebalanced on its `X, Y` if its verified norm is not within 1e-4 of
/// `target`; keeps the controller of lowest verified norm in `found`. Nothing is solved when
/// `found` already holds a controller within 1e-4 of `target`.
fn full_solves(
    p: &GeneralizedPlant,
    prep: &Prepared,
    d22: &Mat<f64>,
    lmi: &LmiOptions,
    start: (GeneralizedPlant, f64, usize),
    target: f64,
    found: &mut Found,
) -> Result<(), HinfError> {
    let Found { best, last_err } = found;
    let good = |b: &Option<HinfsynResult>| {
        b.as_ref()
            .is_some_and(|b| b.closed_loop_norm <= target * (1.0 + 1e-4))
    };
    if good(best) {
        return Ok(());
    }
    let (mut q, mut sigma, passes) = start;
    for full in 0..2 {
        let r = match solve_hinf(&q, lmi) {
            Ok(r) => r,
            Err(e) => {
                *last_err = Some(e);
                break;
            }
        };
        match finish_hinf(p, prep, &r, d22, sigma, passes + full) {
            Ok(c) => {
                if best
                    .as_ref()
                    .is_none_or(|b| c.closed_loop_norm < b.closed_loop_norm)
                {
                    *best = Some(c);
                }
            }
            Err(e) => *last_err = Some(e),
        }
        if good(best) {
            break;
        }
        let (X, Y) = (r.v.X.value(&r.sol.x), r.v.Y.value(&r.sol.x));
        match rescale(&q, r.t, &X, &Y)? {
            Some((next, s)) => {
                q = next;
                sigma *= s;
            }
            None => break,
        }
    }
    Ok(())
}

fn finish_hinf(
    p: &GeneralizedPlant,
    prep: &Prepared,
    r: &HinfPass,
    d22: &Mat<f64>,
    sigma: f64,
    pass: usize,
) -> Result<HinfsynResult, HinfError> {
    let sol = &r.sol;
    let k = undo_d22(
        &reconstruct(&r.b, &r.v, &sol.x, prep.plant.sys.sample_time)?,
        d22,
    )?;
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
    if pass > 0 {
        notes.push(format!(
            "LMI solve {}: performance outputs scaled by 1/{sigma:.6e}, states balanced on the previous solve's X, Y",
            pass + 1
        ));
    }
    notes.push(format!(
        "full LMI {:?}: {} iterations, primal residual {:.2e}, dual residual {:.2e}",
        sol.accuracy, sol.iterations, sol.primal_residual, sol.dual_residual
    ));
    Ok(HinfsynResult {
        controller,
        closed_loop,
        gamma: closed_loop_norm,
        closed_loop_norm,
        gamma_bracket: (
            sol.dual_objective.max(0.0).sqrt() * sigma,
            r.t.sqrt() * sigma,
        ),
        iterations: sol.iterations as usize,
        conditioning: Default::default(),
        method: Method::Lmi,
        preprocessing: notes,
        route: crate::problem::Route::Lmi,
        gamma_unregularized: closed_loop_norm,
        gamma_lower_bound: crate::full_information::proven_lower_bound(&prep.plant)?,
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
