//! The Riccati γ search of [`crate::hinfsyn()`] on a prepared discrete problem
//! ([`crate::problem`]).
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

use crate::discrete_riccati::{
    controller_of_pair, coupling_slope, full_information, riccati_pair, Conditioning, Equations,
    XEquation,
};
use crate::full_information::full_information_bound;
use crate::plant::GeneralizedPlant;
use crate::problem::{verify, HinfsynOptions, HinfsynResult, Method, Prepared};
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

/// What a step found at an accepted γ: controller, conditioning, `X` and `Y` (Newton starts
/// of the next Riccati equations).
struct Found {
    controller: StateSpace,
    conditioning: Conditioning,
    x: Mat<f64>,
    y: Mat<f64>,
}

/// The coupling function `g(γ) = ln γ − ½ ln ρ(X(γ)Y(γ))` at a γ where both Riccati
/// equations are admissible (`g > 0` iff the coupling condition `ρ(XY) < γ²` holds), and
/// its derivative `g′ = 1/γ − ρ′/(2ρ)` ([`coupling_slope`]) when computed.
#[derive(Debug, Clone, Copy)]
struct Coupling {
    gamma: f64,
    g: f64,
    slope: Option<f64>,
}

impl Coupling {
    /// The function Newton's method works on, `q = γ²/ρ − 1 = e^{2g} − 1` (same sign
    /// as `g`), and `dq/dγ`: where a Riccati solution blows up like `1/(γ − γ_level)`,
    /// `1/ρ` and so `q` is close to linear in γ (`g` has a logarithmic singularity).
    fn q(&self) -> (f64, f64) {
        let e = (2.0 * self.g).exp();
        (e - 1.0, 2.0 * e * self.slope.unwrap_or(f64::NAN))
    }
}

/// The variable of [`coupling_newton`]: `s = √(γ − base)` when the search starts just
/// above the level `base` where a Riccati equation is lost by a pair of symplectic
/// eigenvalues meeting on the unit circle (its solution then behaves like
/// `X₀ + X₁√(γ − base)`), else γ itself.
#[derive(Debug, Clone, Copy)]
struct Variable {
    base: Option<f64>,
}

impl Variable {
    fn of(&self, gamma: f64) -> f64 {
        self.base.map_or(gamma, |b| (gamma - b).max(0.0).sqrt())
    }
    fn gamma(&self, s: f64) -> f64 {
        self.base.map_or(s, |b| b + s * s)
    }
    /// `dγ/ds` at `s`.
    fn dgamma(&self, s: f64) -> f64 {
        if self.base.is_some() {
            2.0 * s
        } else {
            1.0
        }
    }
    /// A valid `s` (positive in the square-root variable).
    fn valid(&self, s: f64) -> bool {
        s.is_finite() && (self.base.is_none() || s > 0.0)
    }
}

/// Tests γ values on a prepared problem, keeping the Riccati solutions of the last γ where
/// both equations were admissible as Newton starts for the next.
struct Tester<'a> {
    plant: &'a GeneralizedPlant,
    prep: &'a Prepared,
    rel_tol: f64,
    /// [`Decide::Verify`]: [`verify`] every accepted step (not only the γ returned).
    decide: Decide,
    /// Start the X-equation from the last `X` too (the Y-equation always is). Off while
    /// the X-equation may be near its own level, where its closed loop approaches the
    /// unit circle and Newton slows down (doubling, ~15 steps, is then as fast).
    warm_x: bool,
    /// Compute [`Coupling::slope`] at accepted γ too (always at coupling failures).
    slope_when_accepted: bool,
    x_start: Option<Mat<f64>>,
    y_start: Option<Mat<f64>>,
    /// The γ-independent data of the prepared plant's X- and Y-equations.
    equations: Equations,
}

impl Tester<'_> {
    /// One γ: the central controller must exist (both Riccati equations, their sign
    /// conditions and the coupling); with [`Decide::Verify`] it is also [`verify`]-ed at this γ. Returns the step and, when both Riccati
    /// equations were admissible, the coupling function there.
    fn test(
        &mut self,
        gamma: f64,
        xe: Option<XEquation>,
    ) -> Result<(Step<Found>, Option<Coupling>), HinfError> {
        let p = &self.prep.plant;
        let x_start = self.x_start.as_ref().filter(|_| self.warm_x);
        let eq = &self.equations;
        let pair = match riccati_pair(eq, gamma, xe, x_start, self.y_start.as_ref()) {
            Ok(pair) => pair,
            Err(HinfError::NotAdmissible { reason, .. }) => {
                return Ok((Step::Rejected(reason), None))
            }
            Err(e) => return Err(e),
        };
        self.x_start = Some(pair.x().clone());
        self.y_start = Some(pair.y().clone());
        let holds = pair.rho < gamma * gamma;
        let slope = (!holds || self.slope_when_accepted)
            .then(|| coupling_slope(eq, gamma, &pair))
            .flatten()
            .map(|d| 1.0 / gamma - d / (2.0 * pair.rho));
        let coupling = Some(Coupling {
            gamma,
            g: if pair.rho > 0.0 {
                gamma.ln() - 0.5 * pair.rho.ln()
            } else {
                f64::INFINITY
            },
            slope,
        });
        let reject = |r: String| Ok((Step::Rejected(r), coupling));
        let c = match controller_of_pair(p, gamma, pair) {
            Ok(c) => c,
            Err(HinfError::NotAdmissible { reason, .. }) => return reject(reason),
            Err(e) => return Err(e),
        };
        // No closed-loop eigenvalues here: the Riccati conditions imply that the central
        // controller stabilizes (and `‖T_zw‖∞ < γ`), and the closed loop of the controller
        // returned is checked by `verify`, which the exact search applies to every step.
        // The check of every step this replaced (a 2n-state eigenvalue problem, 15–18 % of
        // a search) never rejected a step on the random suite (BENCHMARKS.md, session 6).
        if self.decide == Decide::Verify {
            if let Err(reason) = verify(self.plant, self.prep, &c.controller, gamma, self.rel_tol)?
            {
                return reject(reason);
            }
        }
        let f = indicator(&c.conditioning);
        Ok((
            Step::Accepted(
                Found {
                    controller: c.controller,
                    conditioning: c.conditioning,
                    x: c.x,
                    y: c.y,
                },
                f,
            ),
            coupling,
        ))
    }

    /// [`Self::test`] for [`bracket`].
    fn step(&mut self, gamma: f64) -> Result<Step<Found>, HinfError> {
        Ok(self.test(gamma, None)?.0)
    }
}

/// γ search deciding each step by the Riccati conditions (which by the theorem imply a
/// stabilizing controller with `‖T_zw‖∞ < γ`), then the exact [`verify`] of the γ returned. If that
/// verification fails (never observed: it guards against solvers that report success near
/// γ_opt with a controller that misses the bound), the whole search is repeated with
/// [`verify`] deciding every step ([`riccati_search_exact`]).
///
/// With `known_lower`, a proven lower bound of γ_opt of the prepared problem known already
/// (the ε-series passes that of the unregularized plant, which bounds every γ(ε) from
/// below): the frequency-domain bounds and the steps just above them (steps 1–3) are
/// skipped, the coupling search starts from `gamma_max`.
pub(crate) fn riccati_search(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    opts: &HinfsynOptions,
    known_lower: Option<f64>,
) -> Result<HinfsynResult, HinfError> {
    let from = Continuation {
        known_lower,
        ..Continuation::default()
    };
    let fast = search(plant, prep, opts, Decide::Riccati, from)?;
    match fast.verified(plant, prep, opts.rel_tol)? {
        Ok(r) => Ok(r),
        Err(_) => riccati_search_exact(plant, prep, opts),
    }
}

/// The search with [`verify`] deciding every step, without the shortcuts through the
/// frequency-domain bounds: the fallback when the controller of the fast search does not
/// verify.
pub(crate) fn riccati_search_exact(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    search(plant, prep, opts, Decide::Verify, Continuation::default())?
        .verified(plant, prep, opts.rel_tol)?
        .map_err(|(gamma, reason)| HinfError::NotAdmissible {
            gamma,
            reason: format!("final verification: {reason}"),
        })
}

/// The fast search of [`riccati_search`] without the exact check of its controller
/// on the plant as given, which the caller does ([`Candidate::verified`]) — the ε-series
/// verifies only the controller it returns — continuing `from` what a neighbouring
/// search found.
pub(crate) fn riccati_candidate(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    opts: &HinfsynOptions,
    from: Continuation,
) -> Result<Candidate, HinfError> {
    search(plant, prep, opts, Decide::Riccati, from)
}

/// What a search may start from besides the problem: what the search of a neighbouring
/// problem found (the ε-series: the previous ε's). None of it decides a step — each γ is
/// still accepted by its own Riccati equations, solved to their own tolerance — so it
/// changes which γ are tried and how fast Newton converges, not what a step certifies.
#[derive(Default)]
pub(crate) struct Continuation {
    /// A proven lower bound of γ_opt of the prepared problem known already (the ε-series
    /// passes that of the unregularized plant, which bounds every γ(ε) from below): the
    /// frequency-domain bounds and the steps just above them (steps 1–3) are skipped, the
    /// coupling search starts from `gamma_max` — or from `guess`.
    pub(crate) known_lower: Option<f64>,
    /// With `known_lower`: the first γ the coupling search tries when it lies in its range
    /// (the ε-series: γ(ε) extrapolated from the previous ε, within ~1e-7 of the root on
    /// the series that converge linearly, where `gamma_max` is a decade of the series away
    /// — one to three Newton steps fewer per ε).
    pub(crate) guess: Option<f64>,
    /// Newton starts of the first X- and Y-equations (solutions of a neighbouring problem
    /// of the same state dimension; ignored otherwise): `lti::dare_continued` takes a
    /// start only when its Newton iteration converges from it to a stabilizing solution,
    /// otherwise it solves from scratch.
    pub(crate) x: Option<Mat<f64>>,
    pub(crate) y: Option<Mat<f64>>,
}

/// What a γ search found, before the exact check of its controller on the plant as given.
pub(crate) struct Candidate {
    /// Controller of the prepared problem at `gamma`.
    controller: StateSpace,
    conditioning: Conditioning,
    gamma: f64,
    /// `(lo, hi]` of the search.
    pub(crate) bracket: (f64, f64),
    pub(crate) iterations: usize,
    /// Proven lower bound of γ_opt of the prepared problem.
    pub(crate) proven: f64,
    /// Closed by a frequency-domain bound (steps 1–3 of the module docs), not by the
    /// coupling search.
    pub(crate) closed_by_bound: bool,
    /// The last Riccati solutions the search computed (at `gamma` or next to it), for
    /// [`Continuation`].
    pub(crate) x: Option<Mat<f64>>,
    pub(crate) y: Option<Mat<f64>>,
}

impl Candidate {
    /// The exact check ([`verify`]) of the controller on the plant as given, and the
    /// result; `Err((γ, reason))` when it fails.
    pub(crate) fn verified(
        self,
        plant: &GeneralizedPlant,
        prep: &Prepared,
        tol: f64,
    ) -> Result<Result<HinfsynResult, (f64, String)>, HinfError> {
        let v = match verify(plant, prep, &self.controller, self.gamma, tol)? {
            Ok(v) => v,
            Err(reason) => return Ok(Err((self.gamma, reason))),
        };
        let mut preprocessing = prep.notes.clone();
        preprocessing.extend(v.note);
        Ok(Ok(HinfsynResult {
            controller: v.controller,
            closed_loop: v.closed_loop,
            gamma: self.gamma,
            closed_loop_norm: v.norm,
            stability_margin: v.margin,
            gamma_bracket: self.bracket,
            iterations: self.iterations,
            conditioning: self.conditioning,
            method: Method::Riccati,
            preprocessing,
            route: prep.route,
            gamma_unregularized: self.bracket.1,
            gamma_lower_bound: self.proven,
        }))
    }
}

/// Scalar that vanishes where the Riccati conditions are lost as γ decreases, and is
/// close to linear in `γ − γ_opt` just above: when a stabilizing X (or Y) is lost, a
/// reciprocal pair of symplectic eigenvalues meets on the unit circle, so the closed-loop
/// margin `1 − ρ` behaves like `√(γ − γ_opt)` and its square is linear; the coupling margin
/// `1 − ρ(XY)/γ²` crosses zero linearly. (On the 17-state benchmark
/// `(1 − ρ_X)² / (γ − γ_opt)` = 7.2e-4, 7.5e-4, 7.6e-4, 7.7e-4 at `γ − γ_opt` = 6e-4 … 1.6e-5.)
fn indicator(c: &Conditioning) -> f64 {
    let x = c.x_closed_loop_margin.max(0.0);
    let y = c.y_closed_loop_margin.max(0.0);
    (x * x).min(y * y).min(c.coupling_margin.max(0.0))
}

/// Root of the line through the two smallest accepted `(γ, indicator)` points, if it is
/// a proper extrapolation (indicator decreasing with γ).
fn secant_estimate(accepted: &[(f64, f64)]) -> Option<f64> {
    let &[.., (g1, f1), (g2, f2)] = accepted else {
        return None;
    };
    // accepted γ decrease along the search: g2 < g1. Only points within 1% of each other:
    // farther out the indicator is not linear (on the benchmark another eigenvalue sets
    // ρ_X, and the extrapolation falls far below γ_opt).
    if !(g2 < g1 && g1 - g2 <= 0.01 * g2 && f2 < f1 && f2 >= 0.0) {
        return None;
    }
    let r = g2 - f2 * (g1 - g2) / (f1 - f2);
    r.is_finite().then_some(r)
}

/// One γ tested by [`bracket`].
enum Step<T> {
    /// Achievable at the level the caller decides, with the [`indicator`] there.
    Accepted(T, f64),
    Rejected(String),
}

/// `γ_opt ∈ (lo, hi]` for the condition a [`bracket`] call tested, with what was found
/// at `hi` (`hi` accepted, `lo` rejected or the lower end of the range).
struct Bracket<T> {
    lo: f64,
    hi: f64,
    at_hi: T,
    evaluations: usize,
}

/// No γ of the range was accepted: `(lo, highest γ tried, the last reason)`.
type NoneAccepted = (f64, f64, String);

/// Where a [`bracket`] call starts.
struct Range {
    /// Everything at or below `lo` is known (or given) to be rejected.
    lo: f64,
    /// First γ tried.
    start: f64,
    /// Grow `start` ×10 until accepted (else only `start` is tried: a user `gamma_max`).
    grow: bool,
    /// A user `gamma_min`, which may itself be achievable.
    try_lo: Option<f64>,
}

/// The γ search on one acceptance rule `eval`: the upper end (`start`, growing ×10 if
/// allowed), then bisection and a safeguarded secant on the indicator until
/// `hi − lo ≤ tol · hi` or `max_evaluations`.
///
/// Safeguarded secant: after an accepted step, test just below the extrapolated root of
/// the indicator (expecting a rejection), after a rejection just above it (expecting
/// acceptance), so that two good estimates close the bracket to 0.6 tol. The candidate must
/// lie inside the bracket; after a secant step that was rejected although aimed above the
/// root, or whenever no estimate is usable, bisect (geometrically while `hi/lo > 4`).
fn bracket<T>(
    range: Range,
    tol: f64,
    max_evaluations: usize,
    mut eval: impl FnMut(f64) -> Result<Step<T>, HinfError>,
) -> Result<Result<Bracket<T>, NoneAccepted>, HinfError> {
    let mut evaluations = 0;
    let mut lo = range.lo;
    let mut hi = range.start;
    let mut found = None;
    let mut last_reason = String::new();
    for _ in 0..(if range.grow { 16 } else { 1 }) {
        evaluations += 1;
        match eval(hi)? {
            Step::Accepted(t, f) => {
                found = Some((hi, t, f));
                break;
            }
            Step::Rejected(r) => {
                last_reason = r;
                lo = lo.max(hi);
                if range.grow {
                    hi *= 10.0;
                }
            }
        }
    }
    let Some((mut hi_ok, mut at_hi, f)) = found else {
        let tried = if range.grow { hi / 10.0 } else { hi };
        return Ok(Err((range.lo, tried, last_reason)));
    };
    if lo >= hi_ok {
        lo = 0.0;
    }
    // accepted (γ, indicator) in the order found (γ decreasing)
    let mut accepted = vec![(hi_ok, f)];
    if let Some(l) = range.try_lo.filter(|l| *l > 0.0 && *l < hi_ok) {
        evaluations += 1;
        if let Step::Accepted(t, f) = eval(l)? {
            hi_ok = l;
            at_hi = t;
            accepted.push((l, f));
        }
    }
    let mut last: Option<(bool, bool)> = None; // (secant step, accepted)
    while hi_ok - lo > tol * hi_ok && evaluations < max_evaluations {
        evaluations += 1;
        let bisect = if lo > 0.0 && hi_ok / lo > 4.0 {
            (lo * hi_ok).sqrt()
        } else {
            0.5 * (lo + hi_ok)
        };
        let secant = match (secant_estimate(&accepted), last) {
            (Some(r), Some((was_secant, was_accepted))) if lo > 0.0 => {
                let c = if was_accepted {
                    r * (1.0 - 0.3 * tol)
                } else if was_secant {
                    // rejected just below the estimate: the root should be just above
                    r * (1.0 + 0.3 * tol)
                } else {
                    f64::NAN
                };
                // a rejected step aimed above the root: the estimate is off, bisect
                let missed = was_secant && !was_accepted && lo >= r;
                (c > lo && c < hi_ok && !missed).then_some(c)
            }
            _ => None,
        };
        let mid = secant.unwrap_or(bisect);
        match eval(mid)? {
            Step::Accepted(t, f) => {
                hi_ok = mid;
                at_hi = t;
                accepted.push((mid, f));
                last = Some((secant.is_some(), true));
            }
            Step::Rejected(_) => {
                lo = mid;
                last = Some((secant.is_some(), false));
            }
        }
    }
    Ok(Ok(Bracket {
        lo,
        hi: hi_ok,
        at_hi,
        evaluations,
    }))
}

/// Where [`coupling_newton`] starts besides `lo`.
struct NewtonStart {
    /// The coupling function at `lo` (with its slope), when known.
    coupling: Option<Coupling>,
    /// `gamma_max`: nothing above is tried.
    cap: Option<f64>,
    /// The first γ to try ([`Continuation::guess`]).
    guess: Option<f64>,
}

/// How [`coupling_newton`] ended.
enum NewtonEnd {
    Closed(Box<Bracket<Found>>),
    /// No usable Newton step and nothing accepted to bisect against: the caller brackets
    /// from `lo` with [`bracket`].
    GaveUp {
        lo: f64,
        evaluations: usize,
    },
}

/// Evaluations after which [`coupling_newton`] hands over to [`bracket`] (not reached on
/// the random suite, where it closes in 2–7).
const NEWTON_EVALUATIONS: usize = 24;

/// Step 4, when the coupling condition binds: γ_opt is the root of the coupling function
/// `q(γ) = γ²/ρ(X(γ)Y(γ)) − 1` ([`Coupling::q`]), smooth and increasing above the levels
/// where the X- and Y-equations are admissible, and known on both sides of the root (below
/// it both equations are still admissible, only `ρ(XY) ≥ γ²`). In the variable `var`
/// ([`Variable`]): Newton's step from the one point known with its slope, or the root of
/// the cubic Hermite interpolant once points with slopes are known on both sides.
///
/// Safeguards: the bracket `(lo, hi]` (`lo` rejected, `hi` accepted) is kept; a step
/// outside it, or none (no slope, or not positive), bisects in `var`; before anything is
/// accepted, a step goes at most ×4 up, and without any usable point the cap `gamma_max`
/// (if any) or `2 lo` is tried. End game: when the estimated root is within `0.8 tol` of
/// an end, the next γ is `0.9 tol` across it, which closes the bracket (the estimate's
/// error is then of the order of the square of the last step, far below tol). Gives up
/// ([`NewtonEnd::GaveUp`]) after [`NEWTON_EVALUATIONS`] or when no step is possible.
/// The first γ is `first.guess` when given and inside `(lo, cap)` (an estimate of the
/// root from elsewhere, [`Continuation::guess`]); a guess that is rejected without a
/// coupling value only raises `lo`.
fn coupling_newton(
    t: &mut Tester,
    var: Variable,
    mut lo: f64,
    first: NewtonStart,
    tol: f64,
    budget: usize,
) -> Result<NewtonEnd, HinfError> {
    let NewtonStart {
        coupling: start,
        cap,
        guess,
    } = first;
    // the highest rejected and the lowest accepted γ with the coupling function and its slope
    let mut left = start.filter(|k| k.g < 0.0 && k.slope.is_some());
    let mut right: Option<Coupling> = None;
    let mut hi: Option<(f64, Found)> = None;
    let mut evaluations = 0;
    t.warm_x = true;
    t.slope_when_accepted = true;
    loop {
        if let Some((h, _)) = &hi {
            if h - lo <= tol * h {
                let (h, at_hi) = hi.expect("checked");
                return Ok(NewtonEnd::Closed(Box::new(Bracket {
                    lo,
                    hi: h,
                    at_hi,
                    evaluations,
                })));
            }
        }
        let give_up = Ok(NewtonEnd::GaveUp { lo, evaluations });
        if evaluations >= budget.min(NEWTON_EVALUATIONS)
            || cap.is_some_and(|c| hi.is_none() && lo >= c)
        {
            return give_up;
        }
        let upper = hi.as_ref().map(|h| h.0).or(cap).unwrap_or(f64::INFINITY);
        let root = match (left, right) {
            (Some(l), Some(r)) => hermite_root(var, &l, &r),
            (Some(k), None) | (None, Some(k)) => newton_root(var, &k),
            (None, None) => f64::NAN,
        };
        // end game: the root within 0.8 tol of an end, test 0.9 tol across it
        let near = |end: f64| (root - end).abs() <= 0.8 * tol * end;
        let aim = if left.is_some() && near(lo) {
            lo * (1.0 + 0.9 * tol)
        } else if hi.as_ref().is_some_and(|h| near(h.0)) {
            upper * (1.0 - 0.9 * tol)
        } else if hi.is_none() {
            // nothing accepted yet: at most ×4 up (far below the root, `q` is flat near
            // −1 and its tangent can point far beyond γ_opt)
            root.min(4.0 * lo)
        } else {
            root
        };
        let c = if let Some(g) = guess.filter(|g| evaluations == 0 && *g > lo && *g < upper) {
            g
        } else if aim > lo && aim < upper {
            aim
        } else if let Some((h, _)) = &hi {
            // bisection in s
            var.gamma(0.5 * (var.of(lo) + var.of(*h)))
        } else if let Some(c) = cap {
            c
        } else if left.is_none() {
            // nothing evaluated yet where both Riccati equations hold: upwards from `lo`
            if lo > 0.0 {
                2.0 * lo
            } else {
                1.0
            }
        } else {
            return give_up;
        };
        evaluations += 1;
        let (step, coupling) = t.test(c, None)?;
        let coupling = coupling.filter(|k| k.slope.is_some_and(f64::is_finite) && k.g.is_finite());
        match step {
            Step::Accepted(found, _) => {
                hi = Some((c, found));
                if coupling.is_some_and(|k| k.g >= 0.0) {
                    right = coupling;
                }
            }
            Step::Rejected(_) => {
                lo = c;
                if coupling.is_some_and(|k| k.g < 0.0) {
                    left = coupling;
                }
            }
        }
    }
}

/// Newton's root of `q` ([`Coupling::q`]) in the variable `var` from one point; NaN when
/// the slope is missing or not positive.
fn newton_root(var: Variable, k: &Coupling) -> f64 {
    let s0 = var.of(k.gamma);
    let (q, dq) = k.q();
    let ds = dq * var.dgamma(s0);
    if ds.is_nan() || ds <= 0.0 {
        return f64::NAN;
    }
    let s1 = s0 - q / ds;
    if var.valid(s1) {
        var.gamma(s1)
    } else {
        f64::NAN
    }
}

/// Root of the cubic Hermite interpolant of `q` ([`Coupling::q`]) in the variable `var`
/// between a point below the root (`q < 0`) and one above (`q ≥ 0`), with both slopes: a
/// sign change in between, located by bisection on the cubic (60 halvings, to rounding).
/// Error `O(Δs⁴)`, against `O(Δs²)` for Newton from one end.
fn hermite_root(var: Variable, l: &Coupling, r: &Coupling) -> f64 {
    let (s0, s1) = (var.of(l.gamma), var.of(r.gamma));
    let h = s1 - s0;
    let ((q0, d0), (q1, d1)) = (l.q(), r.q());
    if !(h > 0.0 && d0.is_finite() && d1.is_finite()) {
        return f64::NAN;
    }
    // slopes in s, scaled to the unit interval
    let (m0, m1) = (d0 * var.dgamma(s0) * h, d1 * var.dgamma(s1) * h);
    let p = |u: f64| {
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * q0
            + (u3 - 2.0 * u2 + u) * m0
            + (-2.0 * u3 + 3.0 * u2) * q1
            + (u3 - u2) * m1
    };
    let (mut a, mut b) = (0.0, 1.0);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if p(m) < 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    var.gamma(s0 + 0.5 * (a + b) * h)
}

/// Step 1 of the search: the frequency-domain full-information bound
/// ([`full_information_bound`]), attained, so every γ below it is proven infeasible, and the
/// X-equation at `(1 + tol/2)` times it (`None` when the bound is 0, that γ is outside
/// `(gamma_min, gamma_max]`, or
/// the X-equation is not admissible there — lost in another way, e.g. `X` no longer
/// positive semidefinite, or the peak was missed). When the state-feedback part of the
/// problem binds, as on lightly damped plants, that γ is within tolerance of γ_opt.
fn full_information_start(
    prep: &Prepared,
    opts: &HinfsynOptions,
) -> Result<FullInformationStart, HinfError> {
    let bound = full_information_bound(&prep.plant)?.gamma;
    let near = bound * (1.0 + 0.5 * opts.rel_tol);
    // only inside the user's range: below gamma_min the search must not go
    let outside =
        opts.gamma_min.is_some_and(|lo| near <= lo) || opts.gamma_max.is_some_and(|hi| near > hi);
    if bound.is_nan() || bound <= 0.0 || outside {
        return Ok(FullInformationStart {
            bound: bound.max(0.0),
            evaluations: 0,
            near: None,
        });
    }
    let near = match full_information(&prep.plant, near) {
        Ok(x) => Some((near, x)),
        Err(HinfError::NotAdmissible { .. }) => None,
        Err(e) => return Err(e),
    };
    Ok(FullInformationStart {
        bound,
        evaluations: 1,
        near,
    })
}

/// What [`full_information_start`] found.
struct FullInformationStart {
    bound: f64,
    /// X-equations solved (0 or 1).
    evaluations: usize,
    /// `(1 + tol/2)·bound` and its X-equation, if admissible.
    near: Option<(f64, XEquation)>,
}

/// How the steps of a [`search`] are decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Decide {
    /// By the Riccati conditions, through the frequency-domain bounds and the coupling
    /// Newton (steps 1–4 of the module docs); the caller verifies the γ returned.
    Riccati,
    /// By [`verify`] at every step, with bisection and secant alone (no shortcut through a
    /// necessary condition): the fallback when the controller of the fast search does not
    /// verify.
    Verify,
}

/// `γ_opt` of the prepared problem bracketed as `decide` says, then the design margin
/// ([`with_design_margin`]).
fn search(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    opts: &HinfsynOptions,
    decide: Decide,
    from: Continuation,
) -> Result<Candidate, HinfError> {
    let lo0 = opts.gamma_min.unwrap_or(0.0);
    let range = Range {
        lo: lo0,
        start: opts.gamma_max.unwrap_or(lo0.max(1.0)),
        grow: opts.gamma_max.is_none(),
        try_lo: opts.gamma_min,
    };
    let n = prep.plant.nstates();
    let mut t = Tester {
        plant,
        prep,
        rel_tol: opts.rel_tol,
        decide,
        warm_x: false,
        slope_when_accepted: false,
        x_start: from.x.filter(|x| x.nrows() == n),
        y_start: from.y.filter(|y| y.nrows() == n),
        equations: Equations::of(&prep.plant)?,
    };
    let Continuation {
        known_lower, guess, ..
    } = from;
    // with the frequency-domain bounds computed on the way (proven lower bounds, unlike a
    // rejected step)
    let (found, proven, closed_by_bound) = match decide {
        Decide::Verify => {
            let b = bracket(range, opts.rel_tol, opts.max_iterations, |g| t.step(g))?
                .map_err(infeasible)?;
            (b, None, false)
        }
        Decide::Riccati => {
            let (found, low) = bound_steps(&mut t, prep, opts, &range, known_lower)?;
            match found {
                Some(b) => (b, Some(low.proven), true),
                None => {
                    let proven = low.proven;
                    (
                        above_bounds(&mut t, opts, range, low, known_lower, guess)?,
                        Some(proven),
                        false,
                    )
                }
            }
        }
    };
    let proven = match proven {
        Some(b) => b,
        None => full_information_bound(&prep.plant)?.gamma.max(0.0),
    };
    with_design_margin(&mut t, found, proven, closed_by_bound, opts)
}

/// No γ of the range accepted, as the error.
fn infeasible((lo, hi, reason): NoneAccepted) -> HinfError {
    HinfError::GammaRangeInfeasible { lo, hi, reason }
}

/// What the steps through the frequency-domain bounds ([`bound_steps`]) left for the
/// coupling search.
struct Lower {
    /// Everything at or below `lo` is rejected.
    lo: f64,
    /// The full-information bound (or the known lower bound).
    bound: f64,
    /// The output-estimation bound (0 when not computed).
    estimation: f64,
    /// The proven lower bound of γ_opt.
    proven: f64,
    /// The coupling function where the coupling condition alone failed.
    coupling: Option<Coupling>,
    evaluations: usize,
}

impl Lower {
    /// The whole problem at `near`, just above a proven lower bound `bound`: accepted,
    /// γ_opt ∈ (bound, near]; rejected, `near` is the new lower end.
    fn just_above(
        &mut self,
        t: &mut Tester,
        bound: f64,
        near: f64,
        x: Option<XEquation>,
    ) -> Result<Option<Bracket<Found>>, HinfError> {
        self.evaluations += 1;
        let (step, k) = t.test(near, x)?;
        Ok(match step {
            Step::Accepted(f, _) => Some(Bracket {
                lo: bound,
                hi: near,
                at_hi: f,
                evaluations: self.evaluations,
            }),
            Step::Rejected(_) => {
                self.lo = self.lo.max(near);
                self.coupling = k.filter(|k| k.g < 0.0 && k.slope.is_some());
                None
            }
        })
    }
}

/// Steps 1–2b of the module docs: the frequency-domain bounds (or `known_lower`) and the
/// whole problem just above them; `Some` bracket when one of them closed the search.
fn bound_steps(
    t: &mut Tester,
    prep: &Prepared,
    opts: &HinfsynOptions,
    range: &Range,
    known_lower: Option<f64>,
) -> Result<(Option<Bracket<Found>>, Lower), HinfError> {
    let start = match known_lower {
        Some(bound) => FullInformationStart {
            bound,
            evaluations: 0,
            near: None,
        },
        None => full_information_start(prep, opts)?,
    };
    let bound = start.bound;
    let mut low = Lower {
        lo: range.lo.max(bound),
        bound,
        estimation: 0.0,
        proven: bound,
        coupling: None,
        evaluations: start.evaluations,
    };
    // 2. Just above the full-information bound, where its X-equation is admissible.
    let mut found = match start.near {
        Some((near, x)) => low.just_above(t, bound, near, Some(x))?,
        None => None,
    };
    // 2b. Otherwise the output-estimation bound: the full-information bound of the dual
    //     plant, whose X-equation is this plant's filtering equation — also attained,
    //     so also a proof — and the whole problem just above it, when it is higher.
    if found.is_none() && known_lower.is_none() {
        let dual = crate::discrete_riccati::dual(&prep.plant)?;
        let estimation = full_information_bound(&dual)?.gamma;
        low.estimation = estimation;
        low.proven = bound.max(estimation);
        let near = estimation * (1.0 + 0.5 * opts.rel_tol);
        if estimation > low.lo && opts.gamma_max.is_none_or(|hi| near <= hi) {
            low.lo = estimation;
            found = low.just_above(t, estimation, near, None)?;
        } else {
            low.lo = low.lo.max(estimation);
        }
    }
    Ok((found, low))
}

/// Steps 3–4 of the module docs, when no bound closed the search: Newton on the coupling
/// function from the lower end, else bisection and secant above it.
fn above_bounds(
    t: &mut Tester,
    opts: &HinfsynOptions,
    range: Range,
    low: Lower,
    known_lower: Option<f64>,
    guess: Option<f64>,
) -> Result<Bracket<Found>, HinfError> {
    let Lower {
        lo,
        bound,
        estimation,
        coupling,
        evaluations,
        ..
    } = low;
    let tol = opts.rel_tol;
    if opts.gamma_max.is_some_and(|hi| lo >= hi) {
        return Err(HinfError::GammaRangeInfeasible {
            lo: range.lo,
            hi: range.start,
            reason: format!(
                "the lower end {lo} (full-information bound {bound}, output-estimation bound {estimation}: proven, no controller does better) is not below gamma_max"
            ),
        });
    }
    let budget = opts.max_iterations.saturating_sub(evaluations).max(1);
    // 3. The coupling condition alone failed at the lower end: Newton on the
    //    coupling function (not below a user gamma_min, which `bracket` tries).
    let newton = if opts.gamma_min.is_none_or(|m| m < lo) {
        // the square-root variable when just above a bound where both Riccati
        // equations were admissible, or from a known bound (the ε-series: the
        // bound of the plant as given, which the regularized γ_opt approaches)
        let var = Variable {
            base: (coupling.is_some() || known_lower.is_some()).then_some(bound.max(estimation)),
        };
        let first = NewtonStart {
            coupling,
            cap: opts.gamma_max,
            guess,
        };
        coupling_newton(t, var, lo, first, tol, budget)?
    } else {
        NewtonEnd::GaveUp { lo, evaluations: 0 }
    };
    Ok(match newton {
        NewtonEnd::Closed(b) => Bracket {
            evaluations: b.evaluations + evaluations,
            ..*b
        },
        // 4. Otherwise (another way of losing a Riccati equation binds, or no
        //    usable Newton step): bisection and secant above the lower end.
        NewtonEnd::GaveUp {
            lo: l,
            evaluations: e,
        } => {
            let lo = lo.max(l);
            let above = Range {
                lo,
                start: if range.grow && range.start <= lo {
                    2.0 * lo
                } else {
                    range.start
                },
                try_lo: range.try_lo.filter(|l| *l >= lo),
                ..range
            };
            let budget = budget.saturating_sub(e).max(1);
            let b = bracket(above, tol, budget, |g| t.step(g))?.map_err(infeasible)?;
            Bracket {
                evaluations: b.evaluations + evaluations + e,
                ..b
            }
        }
    })
}

/// The candidate at the upper end of `found`, moved up by `opts.design_margin` when the
/// problem is still solvable there.
fn with_design_margin(
    t: &mut Tester,
    found: Bracket<Found>,
    proven: f64,
    closed_by_bound: bool,
    opts: &HinfsynOptions,
) -> Result<Candidate, HinfError> {
    let (lo, hi_ok) = (found.lo, found.hi);
    let mut iterations = found.evaluations;
    let Found {
        controller: mut k,
        conditioning: mut cond,
        x,
        y,
    } = found.at_hi;
    t.x_start = Some(x);
    t.y_start = Some(y);
    let mut gamma = hi_ok;
    if opts.design_margin > 0.0 {
        let g = hi_ok * (1.0 + opts.design_margin);
        iterations += 1;
        if let Step::Accepted(f, _) = t.step(g)? {
            gamma = g;
            k = f.controller;
            cond = f.conditioning;
        }
    }
    Ok(Candidate {
        controller: k,
        conditioning: cond,
        gamma,
        bracket: (lo, hi_ok),
        iterations,
        proven,
        closed_by_bound,
        x: t.x_start.take(),
        y: t.y_start.take(),
    })
}

#[cfg(test)]
#[path = "../tests/common/random_plants.rs"]
mod random_plants;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hinfsyn;
    use crate::problem::prepare;

    /// The γ-search benchmark plant (benches/gamma_search.rs) and its dual `Pᵀ` (inputs and
    /// outputs exchanged, `nmeas` and `ncon` too): the same γ_opt (`F_l(Pᵀ, Kᵀ) = F_l(P, K)ᵀ`),
    /// but the roles of the X- and Y-equations swap.
    fn benchmark_and_dual() -> [GeneralizedPlant; 2] {
        let sys = crate::hinfsyn::test_plants::benchmark_plant();
        let s = &sys;
        let dual = StateSpace::new(
            s.a.transpose().to_owned(),
            s.c.transpose().to_owned(),
            s.b.transpose().to_owned(),
            s.d.transpose().to_owned(),
            s.sample_time,
        )
        .unwrap();
        [
            GeneralizedPlant::new(sys.clone(), 1, 1).unwrap(),
            GeneralizedPlant::new(dual, 1, 1).unwrap(),
        ]
    }

    /// Runs the fast search and the search with the exact check at every step on `p` and
    /// checks they agree (see the references at the tests); returns (full-information
    /// bound, γ of the fast search, its steps).
    fn assert_searches_agree(p: &GeneralizedPlant) -> (f64, f64, usize) {
        let opts = HinfsynOptions::default();
        let tol = opts.rel_tol;
        let prep = prepare(p, &opts).unwrap();
        let bound = full_information_bound(&prep.plant).unwrap().gamma;
        let run = |decide| {
            search(p, &prep, &opts, decide, Continuation::default())
                .unwrap()
                .verified(p, &prep, tol)
                .unwrap()
                .unwrap()
        };
        let (fast, full) = (run(Decide::Riccati), run(Decide::Verify));
        assert!(
            (fast.gamma - full.gamma).abs() <= (tol + 1e-12) * full.gamma,
            "fast {} full {}",
            fast.gamma,
            full.gamma
        );
        for r in [&fast, &full] {
            assert!(r.closed_loop_norm <= r.gamma * (1.0 + tol));
            assert!(r.gamma_bracket.1 - r.gamma_bracket.0 <= tol * r.gamma_bracket.1);
        }
        (bound, fast.gamma, fast.iterations)
    }

    // Reference (independent decision rule): the search with the exact check at every step
    // and no shortcut through the frequency-domain bounds. On the benchmark the
    // full-information bound is γ_opt (steps 1–2 close the bracket); on its dual the
    // filtering equation binds instead (the dual's full-information level is the
    // benchmark's output-estimation level, well below γ_opt), so the output-estimation
    // bound closes it (step 3). Both brackets contain γ_opt and are at most rel_tol wide:
    // their upper ends agree to rel_tol.
    #[test]
    fn fast_search_agrees_with_exact_check_on_the_benchmark_and_its_dual() {
        let tol = HinfsynOptions::default().rel_tol;
        let [g, d] = benchmark_and_dual().map(|p| assert_searches_agree(&p));
        // the two plants exercise the two bounds: the full-information bound is γ_opt on the
        // benchmark (X-equation and whole problem: 2 steps), far below it on the dual, where
        // the output-estimation bound closes the bracket (X-equation at the first bound,
        // whole problem above the second: at most 3 steps, against 16 for bisection)
        assert!(g.1 <= g.0 * (1.0 + tol) && g.2 == 2, "{g:?}");
        assert!(d.0 < 0.99 * d.1 && d.2 <= 3, "{d:?}");
        // and the same γ_opt
        assert!((g.1 - d.1).abs() <= tol * g.1, "{g:?} {d:?}");
    }

    // Reference (independent decision rule): the search with the exact check at every step
    // (bisection, no Newton), as above, on plants of the random suite where the coupling
    // condition binds: #00 (both Riccati equations admissible just above the lower bound:
    // Newton in √(γ − bound) from there), #09 and #24 (the X-equation is lost above the
    // full-information bound: Newton from above), #34 (24 states, ρ(XY) ≈ 40 γ² at the
    // bound). Both brackets contain γ_opt and are at most rel_tol wide. The step counts
    // are those measured (BENCHMARKS.md) plus one: the Newton phase must keep closing the
    // bracket in a few steps, against 20–30 for the bisection it replaced.
    #[test]
    fn newton_on_the_coupling_function_agrees_with_exact_check_in_few_steps() {
        for (index, most) in [(0, 9), (9, 9), (24, 9), (34, 7)] {
            let sp = random_plants::suite_plant(index, random_plants::SUITE_SEED);
            let p = GeneralizedPlant::new(sp.sys.clone(), sp.nmeas, sp.ncon).unwrap();
            let (bound, gamma, steps) = assert_searches_agree(&p);
            assert!(
                gamma > bound * (1.0 + 1e-3),
                "#{index}: the coupling condition binds"
            );
            assert!(steps <= most, "#{index}: {steps} steps");
        }
    }

    // Reference (arithmetic): the cubic Hermite interpolant of a linear function is that
    // function, so the root of q(γ) = γ − 1 from (0.5, −0.5, slope 1) and (2, 1, slope 1)
    // is 1 (in γ, and in s = √(γ − 0.25) where q is not linear but the cubic still has its
    // sign change bracketed, to the 60 halvings' 2⁻⁶⁰ of the interval); Newton's step
    // from either point is exact in γ.
    #[test]
    fn hermite_and_newton_roots_of_a_linear_function() {
        let at = |gamma: f64| Coupling {
            gamma,
            // q = γ²/ρ − 1 = γ − 1: e^{2g} = γ, dq/dγ = 2e^{2g} g′ = 1
            g: 0.5 * gamma.ln(),
            slope: Some(0.5 / gamma),
        };
        let (l, r) = (at(0.5), at(2.0));
        let var = Variable { base: None };
        assert!((hermite_root(var, &l, &r) - 1.0).abs() < 1e-15);
        assert!((newton_root(var, &l) - 1.0).abs() < 1e-15);
        assert!((newton_root(var, &r) - 1.0).abs() < 1e-15);
        let root = hermite_root(Variable { base: Some(0.25) }, &l, &r);
        assert!(
            root > 0.5 && root < 2.0 && (root - 1.0).abs() < 0.05,
            "{root}"
        );
    }

    // Reference (the option's definition): the search never goes below a user gamma_min.
    // On the benchmark (γ_opt ≈ 0.8111) gamma_min = 0.9 is achievable, so it is the γ
    // returned (as MATLAB's hinfsyn with a γ range), not the lower γ just above the
    // full-information bound.
    #[test]
    fn gamma_min_above_gamma_opt_is_returned() {
        let sys = crate::hinfsyn::test_plants::benchmark_plant();
        let opts = HinfsynOptions {
            gamma_min: Some(0.9),
            ..HinfsynOptions::default()
        };
        let r = hinfsyn(&sys, 1, 1, &opts).unwrap();
        assert_eq!(r.gamma, 0.9, "{:?}", r.gamma_bracket);
        assert!(r.closed_loop_norm <= 0.9 * (1.0 + opts.rel_tol));
    }

    /// One-state regular discrete plant: `x⁺ = 0.5x + w₁ + u`, `z = [x; u]`, `y = x + w₂`
    /// (`D₁₂ = [0; 1]`, `D₂₁ = [0 1]` of full rank).
    fn scalar_plant() -> GeneralizedPlant {
        let sys = StateSpace::new(
            faer::mat![[0.5]],
            faer::mat![[1.0, 0.0, 1.0]],
            faer::mat![[1.0], [0.0], [1.0]],
            faer::mat![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
            lti::SampleTime::Discrete(0.1),
        )
        .unwrap();
        GeneralizedPlant::new(sys, 1, 1).unwrap()
    }

    // Reference (independent decision rule): the search with the exact check (stability and
    // lti::hinf_norm ≤ γ(1 + tol)) at every step. The fast search (Riccati conditions and
    // stability per step, exact check of the γ returned) must return a γ within the same
    // tolerance: both brackets contain γ_opt, so their upper ends differ by at most
    // rel_tol · γ (up to the roundings of the two searches, 1e-12).
    #[test]
    fn fast_search_agrees_with_exact_check_at_every_step() {
        assert_searches_agree(&scalar_plant());
    }

    // Reference (arithmetic): the line through (1.0, 0.2) and (0.995, 0.1) vanishes at
    // 0.99; rounding of the three operations bounds the error by a few ulps.
    #[test]
    fn secant_estimate_extrapolates_linear_data() {
        let r = secant_estimate(&[(2.0, 5.0), (1.0, 0.2), (0.995, 0.1)]).unwrap();
        assert!((r - 0.99).abs() < 4.0 * f64::EPSILON, "{r}");
    }

    // Reference (the safeguards of `secant_estimate`): points more than 1% apart, or an
    // indicator that does not decrease with γ, give no estimate.
    #[test]
    fn secant_estimate_refuses_unreliable_data() {
        assert!(secant_estimate(&[(1.0, 0.2)]).is_none());
        assert!(secant_estimate(&[(1.0, 0.2), (0.9, 0.1)]).is_none());
        assert!(secant_estimate(&[(1.0, 0.1), (0.995, 0.2)]).is_none());
    }
}
