//! H∞ synthesis by LMIs: projected passes in rescaled coordinates, then the full LMI and the
//! verified controller.
#![allow(non_snake_case)]

use super::affine::{Aff, Vars};
use super::closed_loop::{alloc, closed_loop, hinf_lmi, CtrlVars};
use super::projected;
use super::reconstruction::{prepared, reconstruct, undo_d22};
use super::scaling::rescale;
use super::solve::{solve_lmis, LmiOptions, LmiSolution};
use super::LmiGamma;
use crate::plant::{GeneralizedPlant, PlantBlocks};
use crate::problem::{HinfsynOptions, HinfsynResult, Method, Prepared};
use crate::HinfError;
use faer::Mat;

/// One solve of the H∞ LMI (minimize `t`, `‖T_zw‖∞² < t`) on a discrete plant with `D₂₂ = 0`.
pub(super) struct HinfPass {
    pub(super) sol: LmiSolution,
    pub(super) v: CtrlVars,
    pub(super) b: PlantBlocks,
    pub(super) t: f64,
}

pub(super) fn solve_hinf(q: &GeneralizedPlant, lmi: &LmiOptions) -> Result<HinfPass, HinfError> {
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

/// A sequence of projected passes: the last solved pass (its `t` in the starting plant's
/// units via `sigma`), the coordinates it suggests for a next solve (`next`, `next_sigma`),
/// the number of passes, and whether the last two values of `√t·σ` agree to [`SETTLED`].
pub(super) struct Passes {
    pub(super) r: projected::Projected,
    pub(super) sigma: f64,
    pub(super) next: GeneralizedPlant,
    pub(super) next_sigma: f64,
    pub(super) count: usize,
    pub(super) settled: bool,
    /// `(t, tr(R + S))` of the first pass, in the starting plant's coordinates.
    pub(super) first: (f64, f64),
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
pub(super) const SETTLED: f64 = 1e-4;

/// Weight `ε` of the trace regularization in [`projected_passes`], relative to `t`: on
/// S&P Ex. 2.11 it gives `δ = 1.04e-5` in the first pass, where a fixed `δ = 1e-5` had been
/// measured to bring `R, S` from 1e6 down to 1e4–1e5.
pub(super) const TRACE_WEIGHT: f64 = 30.0;

/// Factor of `ε` from one regularized pass to the next: a strong first pass bounds `R, S`,
/// the later ones refine with less bias (with `ε = 30` in every pass the S&P values rose to
/// 2.18 and 4.37, the regularization dominating `t`).
pub(super) const TRACE_DECAY: f64 = 1.0 / 30.0;

pub(super) fn trace(m: &Mat<f64>) -> f64 {
    (0..m.nrows()).map(|i| m[(i, i)]).sum()
}

/// Projected passes from the plant `q0`, each in the coordinates the previous one suggests
/// ([`rescale`]). With `trace_weight = ε > 0` each pass minimizes `t + δ tr(R + S)` with
/// `δ = ε t₀ / tr(R₀ + S₀)`, `(t₀, R₀, S₀)` the previous pass (`first` for the first) in the
/// coordinates of the new one (after the rescaling `t₀ = 1`, `tr R₀ = tr S₀ = tr Σ`): the
/// term keeps `R, S` at the size the constraints need instead of letting them follow an
/// unbounded direction of the feasible set. Stops early when `√t·σ` changes by < 1e-7.
pub(super) fn projected_passes(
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
pub(super) fn balanced_trace(R: &Mat<f64>, S: &Mat<f64>) -> Option<f64> {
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
pub(super) fn coordinate_passes(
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
pub(super) fn best_projected(plain: &Passes, reg: Option<&(Passes, Passes)>) -> bool {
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
/// candidate projected values, the LMI's estimate of γ_opt, its lower end capped at the
/// verified norm (numerical evidence, not a proof: `gamma_lower_bound` is the proven one).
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
            // the dual value is the interior-point solver's, to its tolerance: evidence, and
            // never above a norm a controller verifiably attains (COMPleib NN16, ROC6, ROC8:
            // 1e-8 … 2e-6 above it)
            b.gamma_bracket = (bracket.0.min(b.closed_loop_norm), bracket.1);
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
pub(super) struct Found {
    pub(super) best: Option<HinfsynResult>,
    pub(super) last_err: Option<HinfError>,
}

/// One full-LMI solve from the coordinates `q` (`σ` relative to the prepared plant), a
/// second one rebalanced on its `X, Y` if its verified norm is not within 1e-4 of
/// `target`; keeps the controller of lowest verified norm in `found`. Nothing is solved when
/// `found` already holds a controller within 1e-4 of `target`.
pub(super) fn full_solves(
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

pub(super) fn finish_hinf(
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
    // the claim is the verified norm raised by its rounding estimate (both formations of
    // the loop, and in continuous time the refined grid: seed-13 random plant #06, a loop
    // with D_K = 6.6e7 whose level-set value alone was 4.7e-5 below the bound)
    let v = crate::problem::certify(p, prep, &k)?.map_err(|reason| HinfError::Lmi {
        status: format!("{:?}", sol.accuracy),
        detail: format!("the rebuilt controller: {reason}"),
    })?;
    let gamma = crate::problem::certified_bound(&v);
    let crate::problem::Verified {
        controller,
        closed_loop,
        norm: closed_loop_norm,
        margin: stability_margin,
        note,
        ..
    } = v;
    let mut notes = prep.notes.clone();
    notes.extend(note);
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
        gamma,
        closed_loop_norm,
        stability_margin,
        gamma_bracket: (
            sol.dual_objective.max(0.0).sqrt() * sigma,
            r.t.sqrt() * sigma,
        ),
        iterations: sol.iterations as usize,
        conditioning: Default::default(),
        method: Method::Lmi,
        preprocessing: notes,
        route: crate::problem::Route::Lmi,
        gamma_unregularized: gamma,
        gamma_lower_bound: crate::full_information::proven_lower_bound(&prep.plant)?,
    })
}
