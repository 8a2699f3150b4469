//! The ε-series of a continuous plant continued natively in continuous time
//! ([`crate::continuous_riccati`]: two CAREs, the central controller built without the
//! Cayley map), where the Cayley route's small-ε central controllers do not verify
//! ([`crate::hinfsyn`](mod@crate::hinfsyn), "Native continuation").
//!
//! Two phases, each controller verified on the plant as given ([`certify`]: stable with
//! the margin, the norm by the level set on both formations of the loop and a refined
//! frequency grid) and claimed at the larger of its γ and the γ its loop certifies with
//! lti's rounding estimate ([`certified_bound`]: these loops mix poles at 1e-2 and 1e7
//! rad/s), backed off above γ(ε) when it does not ([`backed_off`]):
//! 1. **the same ε on every channel**, decreasing by ×10 below the Cayley route's last
//!    verified ε: at an ε the Cayley route searched, its central controller at that
//!    search's γ(ε) (the ε-channels are static, so regularizing before or after the map is
//!    the same problem with the same γ(ε)); below the series, a bisection between the proven
//!    lower bound and the best verified γ;
//! 2. **one side at a time** from the best ε of phase 1: the sensor-noise ε, then the
//!    control ε, decreasing alone. The loop's fastest poles grow like `1/ε` on the control
//!    side only: COMPleib ROC4 keeps a pole at `−0.0118 ± 1.69j` whatever ε, so with
//!    `ε₁₂ = ε₂₁ = 1e-7` its relative margin is 1.5e-9 (fastest pole 7.9e6) while
//!    `ε₁₂ = 1e-6`, `ε₂₁ = 1e-8` gives 7.958 (reference 8.2965) at a margin 1.49e-8.
//!
//! A phase stops when γ stops moving (by less than `rel_tol/10`), after two ε in a row
//! without an improvement that verifies, or at [`SMALLEST_EPSILON`].
#![allow(non_snake_case)]

use crate::continuous_riccati::{applies, bisect, central_controller, Bisection};
use crate::plant::GeneralizedPlant;
use crate::problem::{
    certified_bound, certify, HinfsynOptions, HinfsynResult, Method, Prepared, Route, Verified,
};
use crate::regularize::{epsilon_regularize_parts, state_regularize};
use crate::HinfError;

/// Smallest relative ε, `10⁻ᵏ` (two decades below the Cayley series': SLICOT's SB10FD
/// series of the COMPleib references went to 1e-10).
const SMALLEST_EPSILON: i32 = 10;

/// Relative steps above γ(ε) at which [`backed_off`] tries the central controller.
const BACK_OFF: [f64; 5] = [0.0, 1e-5, 1e-4, 1e-3, 1e-2];

/// The Cayley route's ε-series as [`native_continuation`] continues it.
pub(crate) struct CayleySeries<'a> {
    /// Relative ε and result of the controller it verified.
    pub verified: (f64, &'a HinfsynResult),
    /// `(relative ε, γ(ε))` of every search, verified or not (empty when `scales` are
    /// not the series' own: another problem).
    pub points: &'a [(f64, f64)],
    /// Gain scales of the `u`/`v` channels and of the state channels.
    pub scales: (Option<f64>, Option<f64>),
    pub state: (Option<f64>, Option<f64>),
    /// Proven lower bound of γ_opt of the plant as given.
    pub proven: f64,
}

/// Relative ε of the control channel `ε₁₂ u` in `z`, of the sensor noise `ε₂₁ v` in `y`,
/// and of the state channels, as decimal exponents (`ε = 10⁻ᵏ`: exact decades, so that a
/// route prints as `epsilon=1e-7`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Epsilons {
    u: i32,
    y: i32,
    state: i32,
}

impl Epsilons {
    fn all(k: i32) -> Self {
        Self {
            u: k,
            y: k,
            state: k,
        }
    }

    fn value(k: i32) -> f64 {
        10f64.powi(-k)
    }

    fn show(&self) -> String {
        if self.u == self.y && self.y == self.state {
            format!("1e-{}", self.u)
        } else {
            format!(
                "(u 1e-{}, y 1e-{}, states 1e-{})",
                self.u, self.y, self.state
            )
        }
    }
}

/// What [`native_continuation`] found: the best verified controller (its relative ε, the
/// result, and the phase-1 series points `(ε, γ(ε))` up to it), Riccati steps and a
/// summary for the result's notes.
pub(crate) struct NativeContinuation {
    pub best: Option<NativeBest>,
    pub steps: usize,
    pub summary: String,
}

/// The best controller of a continuation.
pub(crate) struct NativeBest {
    /// Relative ε of the control channel and of the state channels.
    pub rel: f64,
    pub state_rel: f64,
    pub result: HinfsynResult,
    /// Phase-1 points `(ε, γ(ε))` up to it.
    pub points: Vec<(f64, f64)>,
}

/// A controller of [`backed_off`]: its γ, how it was found, its verification.
type BackedOff = (f64, Bisection, Verified);

/// The running state of a continuation.
struct Run<'a, 'b> {
    p: &'a GeneralizedPlant,
    series: &'a CayleySeries<'b>,
    tol: f64,
    best_gamma: f64,
    best: Option<(Epsilons, HinfsynResult)>,
    /// phase-1 points `(ε, γ)` and their list up to the best
    points: Vec<(f64, f64)>,
    best_points: Vec<(f64, f64)>,
    steps: usize,
    log: Vec<String>,
}

impl Run<'_, '_> {
    /// One ε: its problem, the controller (at the Cayley route's γ(ε) when `searched`, else
    /// by bisection), verified and backed off; `Ok(true)` when it improves on the best.
    fn try_epsilons(&mut self, e: Epsilons, searched: Option<f64>) -> Result<bool, HinfError> {
        let (p, series, tol) = (self.p, self.series, self.tol);
        let (s12, s21) = series.scales;
        let px = match series.state {
            (None, None) => p.clone(),
            (sb, sc) => {
                let d = Epsilons::value(e.state);
                state_regularize(p, sb.map(|s| s * d), sc.map(|s| s * d))?
            }
        };
        let (eu, ey) = (Epsilons::value(e.u), Epsilons::value(e.y));
        let pe = epsilon_regularize_parts(&px, s12.map(|s| s * eu), s21.map(|s| s * ey))?;
        let start = match searched {
            Some(g) => Ok(((series.proven, g), None)),
            None => bisect(&pe, series.proven, self.best_gamma * (1.0 + 2.0 * tol), tol).map(|b| {
                self.steps += b.iterations;
                (b.bracket, Some(b))
            }),
        };
        let prep = Prepared {
            plant: pe,
            continuous_w0: None,
            notes: Vec::new(),
            route: Route::Epsilon { eps: eu },
        };
        let found = match start {
            Ok((bracket, first)) => backed_off(p, &prep, bracket, first, self.best_gamma)?,
            Err(err) => Err(err.to_string()),
        };
        let (g, b, v) = match found {
            // a controller backed off above the best verified γ is no improvement
            Ok((g, _, _)) if g >= self.best_gamma => {
                self.log.push(format!(
                    "{}: verified only at gamma {g:.9e}, not below {:.9e}",
                    e.show(),
                    self.best_gamma
                ));
                return Ok(false);
            }
            Ok(found) => found,
            Err(m) => {
                self.log.push(format!("{}: {m}", e.show()));
                return Ok(false);
            }
        };
        self.steps += b.iterations;
        self.log.push(format!("{}: {g:.9e}", e.show()));
        let show =
            |s: Option<f64>, rel: f64| s.map_or("none".to_string(), |v| format!("{:e}", v * rel));
        let note = format!(
            "continuous plant solved natively (two CAREs, no Cayley map) below the Cayley route's last verified epsilon: epsilon regularization {} on u in z, {} on a sensor noise in y",
            show(s12, eu),
            show(s21, ey)
        );
        self.best_gamma = g;
        self.best = Some((e, native_result(g, b, v, note, series.proven)));
        Ok(true)
    }

    /// Decrease the ε `next` changes by a decade from `e` until γ stops moving, two in a row
    /// do not improve, or [`SMALLEST_EPSILON`]; `series_points` records phase 1's points.
    fn descend(
        &mut self,
        mut e: Epsilons,
        next: impl Fn(Epsilons) -> Epsilons,
        series_points: bool,
    ) -> Result<(), HinfError> {
        let mut misses = 0;
        loop {
            e = next(e);
            if e.u.max(e.y).max(e.state) > SMALLEST_EPSILON {
                return Ok(());
            }
            let searched = series_points
                .then(|| {
                    self.series
                        .points
                        .iter()
                        .find(|(r, _)| (r / Epsilons::value(e.u) - 1.0).abs() < 1e-9)
                        .map(|&(_, g)| g)
                })
                .flatten();
            let before = self.best_gamma;
            if self.try_epsilons(e, searched)? {
                misses = 0;
                if series_points {
                    self.points.push((Epsilons::value(e.u), self.best_gamma));
                    self.best_points = self.points.clone();
                }
                if before - self.best_gamma <= 0.1 * self.tol * self.best_gamma {
                    return Ok(());
                }
            } else {
                misses += 1;
                if misses >= 2 {
                    return Ok(());
                }
            }
        }
    }
}

/// The continuation of the module docs from the Cayley route's `series`.
pub(crate) fn native_continuation(
    p: &GeneralizedPlant,
    series: &CayleySeries,
    opts: &HinfsynOptions,
) -> Result<NativeContinuation, HinfError> {
    let which = if series.points.is_empty() {
        "gain scales of the plant as given"
    } else {
        "the same problems"
    };
    let mut run = Run {
        p,
        series,
        tol: opts.rel_tol,
        best_gamma: series.verified.1.gamma_bracket.1,
        best: None,
        points: Vec::new(),
        best_points: Vec::new(),
        steps: 0,
        log: Vec::new(),
    };
    // the class of continuous_riccati: the same for every ε (the channels added are static
    // and D₁₁, D₂₂ untouched), so checked on one
    let probe = epsilon_regularize_parts(
        p,
        series.scales.0.map(|s| s * 1e-3),
        series.scales.1.map(|s| s * 1e-3),
    )?;
    if !applies(&probe) {
        return Ok(NativeContinuation {
            best: None,
            steps: 0,
            summary: format!(
                "; native continuous continuation ({which}): not applicable (D11 or D22 nonzero)"
            ),
        });
    }
    let start = Epsilons::all((-series.verified.0.log10()).round() as i32);
    run.descend(start, |e| Epsilons::all(e.u + 1), true)?;
    let from = run.best.as_ref().map_or(start, |(e, _)| *e);
    run.descend(from, |e| Epsilons { y: e.y + 1, ..e }, false)?;
    let from = run.best.as_ref().map_or(start, |(e, _)| *e);
    run.descend(from, |e| Epsilons { u: e.u + 1, ..e }, false)?;
    Ok(NativeContinuation {
        summary: format!(
            "; native continuous continuation ({which}, relative eps: gamma) {}",
            run.log.join("; ")
        ),
        steps: run.steps,
        best: run.best.map(|(e, result)| NativeBest {
            rel: Epsilons::value(e.u),
            state_rel: Epsilons::value(e.state),
            result,
            points: run.best_points,
        }),
    })
}

/// The result of a verified controller of [`native_continuation`] (its route and series
/// fields are the caller's to fill, as for the Cayley route's).
fn native_result(
    gamma: f64,
    b: Bisection,
    v: Verified,
    note: String,
    proven: f64,
) -> HinfsynResult {
    let mut preprocessing = vec![note];
    preprocessing.extend(v.note);
    HinfsynResult {
        controller: v.controller,
        closed_loop: v.closed_loop,
        gamma,
        closed_loop_norm: v.norm,
        stability_margin: v.margin,
        gamma_bracket: (b.bracket.0.min(gamma), gamma),
        iterations: b.iterations,
        conditioning: b.conditioning,
        method: Method::Riccati,
        preprocessing,
        route: Route::Epsilon { eps: 0.0 },
        gamma_unregularized: gamma,
        gamma_lower_bound: proven,
    }
}

/// The first central controller of the problem `prep.plant` at `γ = hi (1 + δ)`, δ in
/// [`BACK_OFF`] below `below` (`bracket = (lo, hi)`; `first`, when given, is the one at
/// `hi`), that verifies on the plant as given, with that γ; else the reasons. Near γ_opt(ε) the
/// central controller's `Z = (I − γ⁻²YX)⁻¹` and its fast poles (∝ 1/ε) make it lose the
/// stability that holds in exact arithmetic (COMPleib NN3 at ε = 1e-5: a pole at +21 with
/// the fastest at 2e6, a relative margin of −1e-5); a γ a little higher is better
/// conditioned.
fn backed_off(
    p: &GeneralizedPlant,
    prep: &Prepared,
    (lo, hi): (f64, f64),
    mut first: Option<Bisection>,
    below: f64,
) -> Result<Result<BackedOff, String>, HinfError> {
    let mut reasons = Vec::new();
    for (i, d) in BACK_OFF.into_iter().enumerate() {
        let g = hi * (1.0 + d);
        if g >= below {
            // no improvement on the best verified γ: not worth a verification
            reasons.push(format!("gamma {g:.9e} not below {below:.9e}"));
            break;
        }
        let cand = match first.take() {
            Some(c) => c,
            None => match central_controller(&prep.plant, g) {
                Ok((controller, conditioning)) => Bisection {
                    controller,
                    conditioning,
                    bracket: (lo, g),
                    iterations: i + 1,
                },
                Err(e) => {
                    reasons.push(format!("gamma {g:.9e}: {e}"));
                    continue;
                }
            },
        };
        match certify(p, prep, &cand.controller)? {
            // the claim is the larger of the γ it was built at and what its loop certifies
            Ok(v) => {
                let claim = g.max(certified_bound(&v));
                if claim < below {
                    return Ok(Ok((claim, cand, v)));
                }
                reasons.push(format!(
                    "gamma {g:.9e}: its loop certifies only {claim:.9e} (norm {:.9e}, rounding estimate {:.1e}), not below {below:.9e}",
                    v.norm, v.rounding
                ));
            }
            Err(reason) => reasons.push(format!("gamma {g:.9e} did not verify: {reason}")),
        }
    }
    Ok(Err(reasons.join("; ")))
}
