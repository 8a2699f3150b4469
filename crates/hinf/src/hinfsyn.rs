//! H∞ synthesis: `hinfsyn(plant, nmeas, ncon, &opts)`, the front of the Riccati γ search
//! ([`crate::gamma_search`]) and the LMI solver (`crate::lmi`, feature `sdp`) on the problem
//! of [`crate::problem`].
//!
//! **Singular problems** (`D₁₂` without full column rank or `D₂₁` without full row rank, as
//! the paper's plant) are always solved by [`Regularization::Auto`], in this order:
//! 1. the exact one-sample shift ([`crate::regularize`]) when it applies (the rows of `z`,
//!    columns of `w` it moves must be strictly proper): the same γ_opt, exactly;
//! 2. otherwise an ε-series: the problem with `ε s₁₂ u` appended to `z` and `ε s₂₁ v` to `y`
//!    (only on the deficient side; `s` the gain scales of
//!    [`crate::regularize::epsilon_scales`]) for ε = 10⁻², 10⁻³, … 10⁻⁸, each search capped
//!    by the previous γ(ε) (γ(ε) decreases with ε) and, from the third ε on, started at
//!    γ(ε) extrapolated from the previous ones (`gamma_search::Continuation`; 34 % fewer
//!    Riccati steps on COMPleib, BENCHMARKS.md), until γ(ε) stops moving (by less than
//!    `rel_tol/10`), or is within `rel_tol` of its extrapolation to ε → 0 (from three
//!    points on), or a search fails; the controller of the smallest ε is returned, verified
//!    on the plant as given (stable, `‖T_zw‖∞ ≤ γ(ε)(1 + rel_tol)`), and γ(ε) is
//!    extrapolated to ε → 0 (Richardson with the order estimated from the last three points)
//!    for `gamma_unregularized`;
//! 3. otherwise (feature `sdp`, at most [`LMI_MAX_STATES`] states) the LMI.
//!
//! The ε-series comes before the LMI (the reverse of issue 12's wording): on the plants
//! where both work the series reaches γ_opt to ~1e-6, Clarabel's LMI only to ~1e-4
//! (DESIGN.md), so the LMI is the fallback for a series that does not verify. A path whose
//! controller does not verify on the plant as given is never returned: if no path
//! verifies, the error lists what each path found ([`HinfError::SingularUnsolved`]).
//!
//! **γ search** (Riccati):
//!
//! Discrete plants are solved natively ([`crate::discrete_riccati`]). Continuous plants are
//! mapped to discrete time by the Cayley transform `z = (1 + s/ω₀)/(1 − s/ω₀)`, which maps
//! the imaginary axis onto the unit circle and preserves stability and the H∞ norm of every
//! closed loop; the controller is mapped back.
//!
//! **Continuous singular plants.** Whether a continuous plant is singular is decided on the
//! plant as given, not on its Cayley map: `D₁₂ = 0` means `P₁₂(s) → 0` as `s → ∞`, which the
//! map sends to a zero of `P₁₂(z)` at `z = −1` *on* the unit circle, while the mapped
//! feedthrough `D₁₂ + C₁(ω₀I − A)⁻¹B₂`-like has full rank. Judged on the map (as before
//! issue 25) such plants went to the regular search, which cannot converge with a
//! unit-circle zero: 32 of the 78 COMPleib plants ended in "no admissible controller for
//! gamma in [5e14, 1e30]" and several returned loops with poles on the axis. Now they take
//! the ε-series; the ε is added on the sides deficient in the plant as given, which is the
//! same problem whether added before or after the map (the channels `ε u` and `ε v` are
//! static, and the Cayley map leaves static channels unchanged), so the series runs on the
//! mapped plant. The discrete Riccati solver thus serves both time domains: 76 of the 78
//! COMPleib plants reach the reference within 1e-3 this way (REA4 has no stabilizing
//! controller). The Cayley frequency is the plant's spectral radius
//! (`problem::cayley_frequency`: the series' controllers are faster than the plant, and
//! with the geometric mean of the poles TF1, TF3, PAS, ROC5 and ROC4 lost the digits their
//! small-ε controllers need).
//!
//! **Native continuation.** Where the Cayley route's small-ε central controllers do not
//! verify (their poles grow like `1/ε`, and the map back loses `ε_mach |s|/ω₀`), so that
//! its verified γ stays more than `NATIVE_TRIGGER` (1e-4) above the γ(ε) its own searches
//! reached, the series goes on in continuous time ([`crate::continuous_riccati`]: two
//! CAREs, the central controller built without a map), on the same ε-problems (the
//! Cayley searches' γ(ε) as the starting γ) and on those of the plant's own gain scales
//! (bisections), then one side's ε at a time (`native_series`), each controller
//! verified on the plant as given like the others, and claimed at the larger of its γ and
//! the bound its loop certifies with lti's rounding estimate over the near-peak band of a
//! refined frequency grid (these loops are flat near their peak, where the estimate varies
//! 2–3×). COMPleib NN3: 8.1498 → 7.94127 (reference 7.97464, SLICOT SB10FD); ROC4: 13.935
//! → 8.00549 (reference 8.2965; there the equal-ε loops keep a pole at −0.0118 ± 1.69j
//! while their fastest poles pass 1e6 with ε, a relative margin below
//! [`crate::problem::STABILITY_MARGIN`], and only the sensor side's ε may go further);
//! NN11 0.019397 → 0.016118 (reference 0.034268).
//!
//! **Imaginary-axis modes hidden from the disturbances.** A mode on the axis that `w` does
//! not drive (`[A − jωI, B₁]` rank deficient: COMPleib ROC4, ROC5, TF1–TF3) or `z` does not
//! see (`[A − jωI; C₁]`: AC1, ROC4, ROC5) is an imaginary-axis eigenvalue of the
//! Hamiltonians at every γ, whatever ε is added on `u` and `v`
//! ([`crate::assumptions::disturbance_blind_axis_modes`]); such plants ended in "no
//! stabilizing solution" at every ε. The series then also adds `δ_b v_x` to `ẋ` and
//! `δ_c x` to `z` (`δ = ε ·` the gain scale of `B₁`, `C₁`,
//! [`crate::regularize::state_regularize`]): every mode becomes visible to both, the loop's
//! state matrix is unchanged, and the loop on the plant as given is a sub-block of the
//! regularized one, so the same verification on the plant as given applies.
//!
//! **Continuous stability margin.** A continuous controller is accepted only when every
//! closed-loop pole has `−Re λ ≥ 1e-8 · max |λ|` ([`crate::problem::STABILITY_MARGIN`],
//! reported as `stability_margin`), unless the plant has a mode that close to the axis which
//! no controller can move (then `preprocessing` says so): near γ_opt the controllers of
//! plants with imaginary-axis zeros put poles on the axis to rounding (COMPleib DLR1 −3e-9,
//! ROC7 −6e-15), so the ε-series then returns the controller of a larger ε.
//!
//! The search brackets γ_opt in `(lo, hi]` with `hi − lo ≤ rel_tol · hi`:
//! 1. the full-information bound `sup_θ σ_max(P⊥G₁)(e^{jθ})` of [`crate::full_information`]
//!    — an attained value, so every γ below it is proven infeasible — and the X-equation at
//!    `(1 + rel_tol/2)` times it;
//! 2. if that X-equation is admissible, the whole problem there: accepted, the bracket is
//!    closed with two Riccati solves (the usual case on lightly damped plants, where the
//!    state-feedback part of the problem binds);
//! 3. otherwise the same with the output-estimation bound (the full-information bound of the
//!    dual plant, whose X-equation is the filtering equation), when it is higher;
//! 4. otherwise (the coupling condition binds), γ_opt is the root of the smooth coupling
//!    function `q(γ) = γ²/ρ(X(γ)Y(γ)) − 1`, known on both sides of the root (below it both
//!    Riccati equations still hold): safeguarded Newton (one point) or cubic Hermite
//!    interpolation (both sides) with `dq/dγ` from `dX/dγ`, `dY/dγ` (Stein equations of
//!    the Riccati closed loops), Riccati solves warm-started from the previous γ
//!    ([`crate::gamma_search`]); bisection with a secant on the distance of the Riccati
//!    conditions to failure only if that finds no usable step.
//!
//! A step accepts γ when the central controller exists (both Riccati equations with their
//! sign conditions, and the coupling), which by the theorem gives a stabilizing controller
//! with `‖T_zw‖∞ < γ`; the γ returned is accepted only if, in addition, its closed loop on
//! the plant as given is Schur stable with `‖T_zw‖∞ ≤ γ (1 + rel_tol)` by lti's level-set
//! algorithm — solvers are known to report success with destabilizing controllers near
//! γ_opt. If that final check fails, the search is redone with the exact check at every
//! step (and without the shortcuts of steps 1–3).
#![allow(non_snake_case)]

use crate::full_information::proven_lower_bound;
use crate::gamma_search::{
    riccati_candidate, riccati_search, riccati_search_exact, Candidate, Continuation,
};
use crate::native_series::{native_continuation, CayleySeries, NativeBest};
use crate::plant::GeneralizedPlant;
use crate::problem::{prepare, prepare_with, Prepared, Preprocess};
pub use crate::problem::{HinfsynOptions, HinfsynResult, Method, Regularization, Route};
use crate::regularize::{epsilon_scales, is_regular, state_epsilon_scales, state_regularize};
use crate::HinfError;
use lti::StateSpace;

/// Plants (after preprocessing) up to this many states go to the LMI when the other paths
/// of [`Regularization::Auto`] fail: DESIGN.md measured Clarabel within ~5e-4 of γ_opt at 8
/// states and degrading (several 1e-3, or failure) at 16–17.
pub const LMI_MAX_STATES: usize = 12;

/// H∞ synthesis: the controller minimizing ‖F_l(P, K)‖∞ to relative tolerance
/// `opts.rel_tol`. `plant` maps `[w; u] → [z; y]` with the last `ncon` inputs `u` and the last
/// `nmeas` outputs `y`; `u = K y`.
///
/// With `opts.check_assumptions`, `(A, B₂)` stabilizable and `(C₂, A)` detectable are checked
/// first ([`crate::assumptions::check_stabilizable_detectable`]): a violation is an error
/// naming the assumption and the mode. Singular problems: see the module docs.
pub fn hinfsyn(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    opts.validate()?;
    let p = GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    if opts.check_assumptions {
        crate::assumptions::check_stabilizable_detectable(&p)?;
    }
    match (opts.method, opts.regularization) {
        (Method::Lmi, _) => lmi_dispatch(&p, opts),
        (Method::Riccati, Regularization::Auto) => auto(&p, opts),
        (Method::Riccati, _) => riccati_search(&p, &prepare(&p, opts)?, opts, None),
    }
}

/// [`Regularization::Auto`] (module docs).
fn auto(p: &GeneralizedPlant, opts: &HinfsynOptions) -> Result<HinfsynResult, HinfError> {
    let base = prepare_with(p, opts, Preprocess::None, false)?;
    // a continuous plant's regularity is that of the plant as given: its Cayley map has
    // `D₁₂ + C₁(I − A/ω₀)⁻¹B₂/ω₀`-like feedthroughs of full rank however singular the plant,
    // the deficiency turned into a zero at z = −1 on the unit circle (the image of s = ∞)
    // that no Riccati equation can handle
    if is_regular(&base.plant) && is_regular(p) {
        return riccati_search(p, &base, opts, None);
    }
    let mut attempts = Vec::new();
    if p.sys.is_discrete() {
        match prepare_with(p, opts, Preprocess::Shift, opts.check_assumptions)
            .and_then(|prep| riccati_search(p, &prep, opts, None))
        {
            Ok(r) => return Ok(r),
            // the shift is exact: no controller in the user's γ range exists, so no other
            // path may return one
            Err(e @ HinfError::GammaRangeInfeasible { .. }) => return Err(e),
            Err(e) => attempts.push(format!("exact shift: {e}")),
        }
    }
    match epsilon_series(p, &base, opts) {
        Ok(r) => return Ok(r),
        Err(e) => attempts.push(format!("epsilon series: {e}")),
    }
    #[cfg(feature = "sdp")]
    if base.plant.nstates() <= LMI_MAX_STATES {
        match lmi_dispatch(p, opts) {
            // the LMI has no γ range: its controller must still respect the user's
            Ok(r) if opts.gamma_max.is_some_and(|hi| r.gamma > hi) => attempts.push(format!(
                "LMI: its verified gamma {} is above gamma_max",
                r.gamma
            )),
            Ok(mut r) => {
                r.preprocessing.extend(
                    attempts
                        .iter()
                        .map(|a| format!("{a} (fell back to the LMI)")),
                );
                return Ok(r);
            }
            Err(e) => attempts.push(format!("LMI: {e}")),
        }
    }
    Err(HinfError::SingularUnsolved {
        attempts: attempts.join("; "),
    })
}

/// Relative ε of the [`Regularization::Auto`] series: 10⁻² down to 10⁻⁸.
const EPSILON_SERIES: std::ops::RangeInclusive<i32> = 2..=8;

/// One search of the ε-series: its relative ε, problem, options and what it found (not
/// yet verified on the plant as given).
struct EpsilonSearch {
    rel: f64,
    prep: Prepared,
    opts: HinfsynOptions,
    candidate: Candidate,
}

/// Step 2 of [`Regularization::Auto`] (module docs); `base` is the unregularized problem.
///
/// Only the controller returned is verified on the plant as given (the other searches
/// only locate γ(ε), which the Riccati conditions decide on the regularized problem):
/// that of the smallest ε first; if it fails, that ε is searched again with the exact
/// check at every step, and if that fails too, the next larger ε is tried the same way.
fn epsilon_series(
    p: &GeneralizedPlant,
    base: &Prepared,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    let tol = opts.rel_tol;
    // the deficient sides are those of the plant as given (see `auto`), their gain scales
    // those of the prepared plant the ε is added to (ε-regularization commutes with the
    // Cayley map: the channels it adds are static)
    // modes on the axis that `w` does not drive or `z` does not see get a state channel
    // each, scaled like the other ε (`state_regularize`: the plant's A, B₂, C₂ unchanged)
    let (sb, sc) = state_epsilon_scales(p)?;
    let with_states = sb.is_some() || sc.is_some();
    let (s12, s21) = epsilon_scales(&base.plant, p);
    let proven = proven_lower_bound(&base.plant)?;
    // (relative ε, γ(ε) = upper end of its bracket)
    let mut points: Vec<(f64, f64)> = Vec::new();
    let mut searches: Vec<EpsilonSearch> = Vec::new();
    let mut stopped = String::new();
    // Riccati steps of all the searches of the series
    let mut steps = 0;
    let mut shortcut = false;
    for k in EPSILON_SERIES {
        let rel = 10f64.powi(-k);
        let pre = Preprocess::Epsilon {
            e12: s12.map(|s| s * rel),
            e21: s21.map(|s| s * rel),
        };
        let (o, known) = series_step_options(opts, &points, shortcut, proven);
        let px = if with_states {
            state_regularize(p, sb.map(|s| s * rel), sc.map(|s| s * rel))?
        } else {
            p.clone()
        };
        // the previous ε's Riccati solutions as Newton starts, and its γ(ε) extrapolated
        let previous = searches.last_mut().map(|s| &mut s.candidate);
        let from = Continuation {
            known_lower: known,
            guess: known.and_then(|_| predict_next(&points)),
            x: previous.as_ref().and_then(|c| c.x.clone()),
            y: previous.and_then(|c| c.y.take()),
        };
        let found = prepare_with(&px, &o, pre, o.check_assumptions)
            .and_then(|prep| riccati_candidate(p, &prep, &o, from).map(|c| (prep, c)));
        let (prep, candidate) = match found {
            Ok(f) => f,
            Err(e) => {
                if searches.is_empty() {
                    return Err(HinfError::NotAdmissible {
                        gamma: f64::NAN,
                        reason: format!("at relative epsilon {rel:e}: {e}"),
                    });
                }
                stopped = format!("; stopped at relative epsilon {rel:e}: {e}");
                break;
            }
        };
        let g = candidate.bracket.1;
        steps += candidate.iterations;
        shortcut = candidate.closed_by_bound;
        let moved = points.last().map(|&(_, prev)| prev - g);
        points.push((rel, g));
        searches.push(EpsilonSearch {
            rel,
            prep,
            opts: o,
            candidate,
        });
        // converged: γ(ε) stopped moving, or (three points or more) it is within tol of
        // its extrapolation to ε → 0 — a smaller ε would not improve the controller by
        // more than the search tolerance
        if moved.is_some_and(|d| d <= 0.1 * tol * g)
            || (points.len() >= 3 && g - extrapolate_to_zero(&points, tol) <= tol * g)
        {
            break;
        }
    }
    let mut failed = Vec::new();
    let mut chosen = None;
    while let Some(s) = searches.pop() {
        // (result, Riccati steps beyond those of the series)
        let r = match s.candidate.verified(p, &s.prep, tol)? {
            Ok(r) => Ok((r, 0)),
            Err(_) => riccati_search_exact(p, &s.prep, &s.opts).map(|r| {
                let n = r.iterations;
                (r, n)
            }),
        };
        match r {
            Ok((r, extra)) => {
                steps += extra;
                chosen = Some((s.rel, r));
                break;
            }
            Err(e) => failed.push(format!("relative epsilon {:e}: {e}", s.rel)),
        }
    }
    let Some((mut rel, mut r)) = chosen else {
        return Err(HinfError::NotAdmissible {
            gamma: f64::NAN,
            reason: format!(
                "no controller of the epsilon series verifies on the plant as given: {}",
                failed.join("; ")
            ),
        });
    };
    // the native continuation (when the Cayley route stopped short, `best_native`)
    let cayley = CayleySeries {
        verified: (rel, &r),
        points: &points,
        scales: (s12, s21),
        state: (sb, sc),
        proven,
    };
    let (best, n, summary) = best_native(p, &cayley, opts)?;
    (steps, stopped) = (steps + n, stopped + &summary);
    let mut state_rel = rel;
    if let Some(b) = best {
        // the series is then the verified part of the Cayley route's and the native one
        points.retain(|&(e, _)| e >= rel);
        points.extend(b.points);
        (rel, state_rel, r) = (b.rel, b.state_rel, b.result);
    }
    let g = r.gamma_bracket.1;
    let g0 = extrapolate_to_zero(&points, tol).clamp(proven.min(g), g);
    if !failed.is_empty() {
        stopped += &format!("; did not verify: {}", failed.join("; "));
    }
    if with_states {
        let show =
            |s: Option<f64>| s.map_or("none".to_string(), |v| format!("{:e}", v * state_rel));
        r.preprocessing.push(format!(
            "state regularization (imaginary-axis modes that w does not drive or z does not see): {} on a state noise in x', {} on x in z",
            show(sb),
            show(sc)
        ));
    }
    r.preprocessing
        .push(series_note(&points, &stopped, g0, proven));
    r.route = Route::Epsilon { eps: rel };
    r.iterations = steps;
    r.gamma_unregularized = g0;
    r.gamma_lower_bound = proven;
    r.gamma_bracket = (proven.min(g), g);
    Ok(r)
}

/// The options of the next search of the ε-series and the lower bound it may start from:
/// γ(ε) ≤ γ(previous ε), so that γ (plus the search tolerance) caps the search; after the
/// first ε the search starts from the cap above the proven bound of the plant as given
/// (γ(ε) ≥ γ_opt ≥ it), without the regularized plant's own bounds — unless the previous
/// search was closed by them (`shortcut`: the full-information or output-estimation level
/// binds, which the coupling search cannot locate).
fn series_step_options(
    opts: &HinfsynOptions,
    points: &[(f64, f64)],
    shortcut: bool,
    proven: f64,
) -> (HinfsynOptions, Option<f64>) {
    let cap = points.last().map(|&(_, g)| g * (1.0 + 2.0 * opts.rel_tol));
    let o = HinfsynOptions {
        gamma_max: cap.or(opts.gamma_max),
        gamma_min: opts.gamma_min.filter(|lo| cap.is_none_or(|c| *lo < c)),
        ..opts.clone()
    };
    (o, cap.map(|_| proven).filter(|_| !shortcut))
}

/// The note of an ε-series: its points `(relative ε, γ(ε))`, why it stopped, γ(0) and
/// the proven lower bound.
fn series_note(points: &[(f64, f64)], stopped: &str, g0: f64, proven: f64) -> String {
    let list: Vec<String> = points
        .iter()
        .map(|(e, g)| format!("{e:.0e}: {g:.9e}"))
        .collect();
    format!(
        "epsilon series (relative eps: gamma) {}{stopped}; extrapolated gamma(0) = {g0:.9e}, proven lower bound {proven:.9e}",
        list.join(", ")
    )
}

/// The better of the native continuations ([`native_continuation`]) on the Cayley route's
/// ε-problems (`cayley`) and on those of the plant's own gain scales, with their Riccati
/// steps and summaries — when the plant is continuous and the Cayley route's verified
/// controller is well above the γ(ε) its own searches reached at smaller ε (controllers
/// that did not verify); else nothing.
fn best_native(
    p: &GeneralizedPlant,
    cayley: &CayleySeries,
    opts: &HinfsynOptions,
) -> Result<(Option<NativeBest>, usize, String), HinfError> {
    let verified = cayley.verified.1.gamma_bracket.1;
    let reached = cayley
        .points
        .iter()
        .map(|&(_, g)| g)
        .fold(f64::INFINITY, f64::min);
    if p.sys.is_discrete() || verified - reached <= NATIVE_TRIGGER * verified {
        return Ok((None, 0, String::new()));
    }
    let own = CayleySeries {
        points: &[],
        scales: epsilon_scales(p, p),
        ..*cayley
    };
    let (mut best, mut steps, mut summary): (Option<NativeBest>, usize, String) =
        (None, 0, String::new());
    for series in [cayley, &own] {
        // an optional improvement: a failure of its own (an eigensolver, a norm) leaves the
        // Cayley route's verified controller in place
        let native = match native_continuation(p, series, opts) {
            Ok(n) => n,
            Err(e) => {
                summary += &format!("; native continuous continuation failed: {e}");
                continue;
            }
        };
        steps += native.steps;
        summary += &native.summary;
        if let Some(n) = native.best {
            if best
                .as_ref()
                .is_none_or(|b| n.result.gamma < b.result.gamma)
            {
                best = Some(n);
            }
        }
    }
    Ok((best, steps, summary))
}

/// The native continuation runs when the Cayley route's verified γ is above the smallest
/// γ(ε) its searches reached by more than this (relative): a tenth of the issue-25
/// acceptance (within 1e-3 of the reference); below it the continuation's cost (two CAREs
/// per bisection step) buys less than the target resolves.
const NATIVE_TRIGGER: f64 = 1e-4;

/// γ at the next ε (÷10) from `(ε, γ(ε))` at ε decreasing by ×10, by the model of
/// [`extrapolate_to_zero`] (the next difference is the last one over [`differences`]'
/// ratio); `None` with fewer than two points or when γ(ε) did not decrease. The first γ
/// the next search tries ([`Continuation::guess`]).
fn predict_next(points: &[(f64, f64)]) -> Option<f64> {
    let (d1, ratio) = differences(points)?;
    let next = points[points.len() - 1].1 - d1 / ratio;
    (d1 > 0.0 && next.is_finite()).then_some(next)
}

/// The last difference `γ(ε_{n−1}) − γ(ε_n)` of the series and the ratio by which the
/// differences shrink per decade (`γ(ε) ≈ γ₀ + c εᵖ`: `10ᵖ`, from the last two
/// differences clamped to `p ∈ [1/2, 4]`; `p = 1` from two points); `None` from one point.
fn differences(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let d1 = points[n - 2].1 - points[n - 1].1;
    let ratio = if n >= 3 {
        let d2 = points[n - 3].1 - points[n - 2].1;
        (d2 / d1).clamp(10f64.sqrt(), 1e4)
    } else {
        10.0
    };
    Some((d1, ratio))
}

/// γ(0) from `(ε, γ(ε))` at ε decreasing by ×10: Richardson with the order estimated from
/// the last three points ([`differences`]), linear from two: `γ₀ = γ(ε_n) − d/(10ᵖ − 1)`;
/// the last value itself when the last difference `d` is within the searches' tolerance
/// (`2 tol γ`).
fn extrapolate_to_zero(points: &[(f64, f64)], tol: f64) -> f64 {
    let g = points[points.len() - 1].1;
    match differences(points) {
        Some((d1, ratio)) if d1 > 2.0 * tol * g => g - d1 / (ratio - 1.0),
        _ => g,
    }
}

#[cfg(feature = "sdp")]
fn lmi_dispatch(p: &GeneralizedPlant, opts: &HinfsynOptions) -> Result<HinfsynResult, HinfError> {
    crate::lmi::hinfsyn_lmi(p, opts, &crate::lmi::LmiOptions::default())
}

#[cfg(not(feature = "sdp"))]
fn lmi_dispatch(_: &GeneralizedPlant, _: &HinfsynOptions) -> Result<HinfsynResult, HinfError> {
    Err(HinfError::InvalidOption {
        name: "method".into(),
        value: "lmi".into(),
        allowed: "riccati (hinf was built without the `sdp` feature that provides the LMI solver)"
            .into(),
    })
}

#[cfg(test)]
#[path = "../tests/common/plants.rs"]
pub(crate) mod test_plants;

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (arithmetic): γ(ε) = 1 + 0.5 ε exactly at ε = 1e-2, 1e-3, 1e-4 has
    // differences shrinking ×10, so Richardson returns γ₀ = 1 up to rounding (a few ulps
    // of the differences, 1e-15).
    #[test]
    fn extrapolation_recovers_a_linear_limit() {
        let pts: Vec<(f64, f64)> = [1e-2, 1e-3, 1e-4]
            .iter()
            .map(|&e| (e, 1.0 + 0.5 * e))
            .collect();
        assert!((extrapolate_to_zero(&pts, 1e-9) - 1.0).abs() < 1e-14);
        // quadratic: differences shrink ×100
        let pts: Vec<(f64, f64)> = [1e-1, 1e-2, 1e-3]
            .iter()
            .map(|&e| (e, 2.0 + e * e))
            .collect();
        assert!((extrapolate_to_zero(&pts, 1e-9) - 2.0).abs() < 1e-14);
        // converged to tolerance: the last value
        assert_eq!(
            extrapolate_to_zero(&[(1e-2, 1.0 + 1e-7), (1e-3, 1.0)], 1e-6),
            1.0
        );
    }

    // Reference (arithmetic): the same model one decade ahead. γ(ε) = 1 + 0.5 ε at 1e-2,
    // 1e-3 predicts 1 + 0.5e-4 at 1e-4 (ratio 10 from two points), and with a third point
    // of a quadratic series 2 + ε² (ratio 100 measured) 2 + 1e-8 at 1e-4, to rounding of
    // the differences (1e-15); a series that did not decrease predicts nothing.
    #[test]
    fn prediction_continues_the_series() {
        let lin = [(1e-2, 1.0 + 0.5e-2), (1e-3, 1.0 + 0.5e-3)];
        assert!((predict_next(&lin).unwrap() - (1.0 + 0.5e-4)).abs() < 1e-15);
        let quad: Vec<(f64, f64)> = [1e-1, 1e-2, 1e-3]
            .iter()
            .map(|&e| (e, 2.0 + e * e))
            .collect();
        assert!((predict_next(&quad).unwrap() - (2.0 + 1e-8)).abs() < 1e-14);
        assert_eq!(predict_next(&[(1e-2, 1.0)]), None);
        assert_eq!(predict_next(&[(1e-2, 1.0), (1e-3, 1.0)]), None);
    }

    // Reference (the option grammar of the issue): the four spellings parse and print back.
    #[test]
    fn regularization_parses_its_spellings() {
        for (s, r) in [
            ("auto", Regularization::Auto),
            ("none", Regularization::None),
            ("shift", Regularization::Shift),
            ("epsilon=1e-4", Regularization::Epsilon(1e-4)),
        ] {
            assert_eq!(s.parse::<Regularization>().unwrap(), r);
            assert_eq!(r.to_string().parse::<Regularization>().unwrap(), r);
        }
        for bad in [
            "eps",
            "epsilon=0",
            "epsilon=-1",
            "epsilon=nan",
            "epsilon=x",
            "",
        ] {
            let e = bad.parse::<Regularization>().unwrap_err().to_string();
            assert!(
                e.contains("regularization") && e.contains("epsilon=VALUE"),
                "{e}"
            );
        }
    }
}
