//! The synthesis problem shared by the Riccati γ search ([`crate::gamma_search`]) and the
//! LMI solver (`crate::lmi`): options, result, the preprocessing of a plant into the discrete
//! problem a solver sees (Cayley map of a continuous plant, diagonal balancing,
//! regularization of a singular problem), the map of a controller back, and the exact
//! verification of a controller on the plant as given.
#![allow(non_snake_case)]

use crate::discrete_riccati::Conditioning;
use crate::plant::GeneralizedPlant;
use crate::regularize::{epsilon_regularize_parts, is_regular, shift_regularize};
use crate::HinfError;
use lti::StateSpace;
use lti::{balance_states, c2d, d2c, hinf_norm, Discretization};
use serde::{Deserialize, Serialize};

/// Synthesis method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Two Riccati equations and a γ bisection (default: fast and accurate).
    #[default]
    Riccati,
    /// Linear matrix inequalities solved by Clarabel (needs the `sdp` feature).
    Lmi,
}

/// What to do when `D₁₂` or `D₂₁` is rank deficient (a singular problem). Written as
/// `auto`, `none`, `shift` or `epsilon=VALUE` in scenario files, on the command line and in
/// Python ([`std::str::FromStr`] and serde both use that form).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(try_from = "String", into = "String")]
pub enum Regularization {
    /// Singular problems are always solved (default): the exact one-sample shift when it
    /// applies, else an ε-series with the controller of the smallest ε that verifies on the
    /// plant as given, else (feature `sdp`, small plants) the LMI; see
    /// [`crate::hinfsyn()`]. Regular problems are solved as given.
    #[default]
    Auto,
    /// Never regularize; singular problems fail with the assumption named.
    None,
    /// Always try the exact shift (an error when it does not apply).
    Shift,
    /// `ε` on `u` in `z` and on a new sensor noise in `y` (absolute, on the plant as given).
    Epsilon(f64),
}

impl std::fmt::Display for Regularization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Regularization::Auto => write!(f, "auto"),
            Regularization::None => write!(f, "none"),
            Regularization::Shift => write!(f, "shift"),
            Regularization::Epsilon(e) => write!(f, "epsilon={e:e}"),
        }
    }
}

impl std::str::FromStr for Regularization {
    type Err = HinfError;
    fn from_str(s: &str) -> Result<Self, HinfError> {
        let bad = || HinfError::InvalidOption {
            name: "regularization".into(),
            value: s.into(),
            allowed: "auto, none (or off), shift or epsilon=VALUE with VALUE finite and > 0".into(),
        };
        let t = s.trim().to_ascii_lowercase();
        match t.as_str() {
            "auto" => Ok(Self::Auto),
            // `off` too: on `--set` overrides, `none` resets a key to its default
            "none" | "off" => Ok(Self::None),
            "shift" => Ok(Self::Shift),
            _ => {
                let v: f64 = t
                    .strip_prefix("epsilon=")
                    .ok_or_else(bad)?
                    .trim()
                    .parse()
                    .map_err(|_| bad())?;
                if v.is_finite() && v > 0.0 {
                    Ok(Self::Epsilon(v))
                } else {
                    Err(bad())
                }
            }
        }
    }
}

impl TryFrom<String> for Regularization {
    type Error = HinfError;
    fn try_from(s: String) -> Result<Self, HinfError> {
        s.parse()
    }
}

impl From<Regularization> for String {
    fn from(r: Regularization) -> String {
        r.to_string()
    }
}

impl std::fmt::Display for Route {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Route::Direct => write!(f, "direct"),
            Route::Shift => write!(f, "shift"),
            Route::Epsilon { eps } => write!(f, "epsilon={eps:e}"),
            Route::Lmi => write!(f, "lmi"),
        }
    }
}

impl From<Route> for String {
    fn from(r: Route) -> String {
        r.to_string()
    }
}

impl std::str::FromStr for Method {
    type Err = HinfError;
    fn from_str(s: &str) -> Result<Self, HinfError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "riccati" => Ok(Self::Riccati),
            "lmi" => Ok(Self::Lmi),
            _ => Err(HinfError::InvalidOption {
                name: "method".into(),
                value: s.into(),
                allowed: "riccati or lmi".into(),
            }),
        }
    }
}

/// How a synthesis was solved: which path of [`Regularization::Auto`] (or of the option
/// given) produced the controller returned.
/// Written `direct`, `shift`, `epsilon=VALUE` or `lmi` (Display and serde).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(into = "String")]
pub enum Route {
    /// The plant as given (a regular problem, or `regularization = none`).
    Direct,
    /// The exact one-sample shift: the γ is that of the plant as given.
    Shift,
    /// ε-regularization; `eps` is the ε of the controller returned (for `Auto`, relative to
    /// the plant's gain scales, see [`crate::regularize::epsilon_scales`]).
    Epsilon { eps: f64 },
    /// The LMI solver.
    Lmi,
}

/// Options of [`hinfsyn()`](crate::hinfsyn()); defaults follow MATLAB's hinfsyn where it has one.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct HinfsynOptions {
    pub method: Method,
    /// Lower end of the γ search (default: 0).
    pub gamma_min: Option<f64>,
    /// Upper end; default: found by growing ×10 from 1 until a γ is achievable.
    pub gamma_max: Option<f64>,
    /// Relative bisection tolerance (default 1e-6, as MATLAB hinfsyn's `RelTol`... its
    /// default is 1e-3; the issue asks for 1e-6 so that γ_opt is reproduced to 6 digits).
    pub rel_tol: f64,
    /// Design the returned controller at `(1 + δ) γ_opt` (better conditioned; default 0).
    pub design_margin: f64,
    pub regularization: Regularization,
    /// Diagonal state scaling before the Riccati solves (default on).
    pub balance: bool,
    /// Check the standing assumptions first and report the one that fails (default on).
    pub check_assumptions: bool,
    /// Bisection step limit (default 200: far more than 1e-6 needs from any bracket).
    pub max_iterations: usize,
}

impl Default for HinfsynOptions {
    fn default() -> Self {
        Self {
            method: Method::Riccati,
            gamma_min: None,
            gamma_max: None,
            rel_tol: 1e-6,
            design_margin: 0.0,
            regularization: Regularization::Auto,
            balance: true,
            check_assumptions: true,
            max_iterations: 200,
        }
    }
}

impl HinfsynOptions {
    /// Reject out-of-range options with the allowed range.
    pub fn validate(&self) -> Result<(), HinfError> {
        let bad = |name: &str, value: String, allowed: &str| {
            Err(HinfError::invalid_option(name, value, allowed))
        };
        if !(self.rel_tol.is_finite() && self.rel_tol >= 1e-12 && self.rel_tol <= 0.1) {
            return bad("rel_tol", self.rel_tol.to_string(), "in [1e-12, 0.1]");
        }
        if !(self.design_margin.is_finite() && self.design_margin >= 0.0) {
            return bad(
                "design_margin",
                self.design_margin.to_string(),
                "finite and >= 0",
            );
        }
        if let Some(lo) = self.gamma_min {
            if !(lo.is_finite() && lo >= 0.0) {
                return bad("gamma_min", lo.to_string(), "finite and >= 0");
            }
        }
        if let Some(hi) = self.gamma_max {
            if !(hi.is_finite() && hi > 0.0) {
                return bad("gamma_max", hi.to_string(), "finite and > 0");
            }
            if let Some(lo) = self.gamma_min {
                if lo >= hi {
                    return bad(
                        "gamma_min",
                        format!("{lo} (gamma_max = {hi})"),
                        "gamma_min < gamma_max",
                    );
                }
            }
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", "0".into(), ">= 1");
        }
        Ok(())
    }
}

/// Result of a synthesis (python-control's `K, CL, gam, rcond` and more).
#[derive(Debug, Clone)]
pub struct HinfsynResult {
    /// `u = K y`, same sample time as the plant.
    pub controller: StateSpace,
    /// `T_zw = F_l(P, K)` on the plant as given (before any regularization).
    pub closed_loop: StateSpace,
    /// The γ at which the controller was built (`(1 + δ) × gamma_bracket.1`).
    pub gamma: f64,
    /// ‖T_zw‖∞ of `closed_loop` (level-set algorithm, relative accuracy 1e-9).
    pub closed_loop_norm: f64,
    /// Stability margin of `closed_loop`, relative to its fastest pole: continuous time
    /// `−max Re λ / max |λ|` (a controller is returned only when it is at least
    /// [`STABILITY_MARGIN`], unless the plant has a mode that close to the axis which `u`
    /// cannot move or `y` cannot see — then `preprocessing` says so); discrete time
    /// `1 − max |λ|`.
    pub stability_margin: f64,
    /// `(lo, hi)` of the search: a controller verified at `hi`; `lo` is the last γ the
    /// search rejected, or the frequency-domain bound it started from — numerical evidence
    /// that γ_opt ∈ (lo, hi], not a proof: a Riccati test near γ_opt can reject a feasible γ
    /// by rounding. The proven lower bound is `gamma_lower_bound`. On the ε route,
    /// `(gamma_lower_bound, γ(ε))`; on the LMI route the projected LMI's dual and primal
    /// values.
    pub gamma_bracket: (f64, f64),
    /// γ values tested (the X-equation just above the full-information bound, then every
    /// step of the whole problem, including those that found the upper end; on the ε route
    /// the sum over the searches of the series; on the LMI route the solver's iterations).
    pub iterations: usize,
    /// Conditioning of the final fixed-γ solve.
    pub conditioning: Conditioning,
    pub method: Method,
    /// What was done to the plant before the solves (e.g. "shift: 1 output, 1 input").
    pub preprocessing: Vec<String>,
    /// Which path produced the controller (see [`Regularization::Auto`]).
    pub route: Route,
    /// γ_opt of the plant as given: `gamma_bracket.1` on the direct and shift routes (the
    /// shift leaves every closed-loop norm unchanged), the LMI's value on the LMI route, and
    /// on the ε route the extrapolation of γ(ε) to ε → 0 (never below `gamma_lower_bound`
    /// nor above `gamma`).
    pub gamma_unregularized: f64,
    /// A proven lower bound of γ_opt of the plant as given: the larger of its
    /// full-information and output-estimation bounds ([`crate::full_information`]),
    /// frequency-domain values attained by no controller, however informed. (Unlike
    /// `gamma_bracket.0`, which may be a γ the Riccati test rejected numerically.)
    pub gamma_lower_bound: f64,
}

/// Smallest relative stability margin (`−max Re λ / max |λ|`) of a continuous closed loop
/// that the verification of a controller on the plant as given accepts: a pole closer to
/// the axis than this is at the level of the rounding of the Cayley map and the Riccati
/// solves (the loop is numerically on the axis, as near-optimal controllers of plants with
/// imaginary-axis zeros are).
pub const STABILITY_MARGIN: f64 = 1e-8;

/// A synthesis problem after preprocessing: the discrete plant the solver sees and how
/// to map its controller back.
pub(crate) struct Prepared {
    pub plant: GeneralizedPlant,
    pub continuous_w0: Option<f64>,
    pub notes: Vec<String>,
    /// The route this preprocessing stands for in the result.
    pub route: Route,
}

/// Frequency for the Cayley map of a continuous plant: the largest pole magnitude of the
/// plant (its spectral radius; clamped to [1e-3, 1e3], 1 when every pole is at 0).
///
/// The map `z = (1 + s/ω₀)/(1 − s/ω₀)` loses digits on both sides of `ω₀`: a pole at
/// `|s| ≪ ω₀` lands at `|z − 1| ≈ 2|s|/ω₀`, a pole at `|s| ≫ ω₀` at `|z + 1| ≈ 2ω₀/|s|`,
/// and mapping it back (`s = ω₀ (z − 1)/(z + 1)`, the controller's `d2c`) has the relative
/// error `ε_mach ω₀/|s|` resp. `ε_mach |s|/ω₀`. The geometric mean of the plant's pole
/// magnitudes balances the two for the plant alone, but the loops a synthesis builds are
/// faster than the plant, never slower (poles at `s = 0` map exactly to `z = 1`): the
/// controllers of an ε-series have poles growing like `1/ε` above the plant's. With
/// the geometric mean, plants with integrators and slow modes (COMPleib TF1, TF3, PAS,
/// ROC5: ω₀ = 1e-3 … 9e-3 against poles up to 0.3 … 523 rad/s) had candidates at small ε
/// that did not verify on the plant as given (unstable, or Riccati solutions not positive
/// semidefinite), and their series stopped 2–200 % above γ_opt; with the spectral radius
/// all four reach it.
fn cayley_frequency(sys: &StateSpace) -> f64 {
    let ev = crate::linalg::eigenvalues(&sys.a).unwrap_or_default();
    let logs: Vec<f64> = ev
        .iter()
        .map(|l| l.norm())
        .filter(|m| *m > 1e-8)
        .map(f64::ln)
        .collect();
    if logs.is_empty() {
        return 1.0;
    }
    let w = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max).exp();
    // avoid s = ω₀ being a pole (the map is singular there)
    let w = w.clamp(1e-3, 1e3);
    if ev
        .iter()
        .any(|l| (l.re - w).abs() < 1e-6 * w && l.im.abs() < 1e-6 * w)
    {
        w * 1.37
    } else {
        w
    }
}

/// The regularization [`prepare_with`] applies (what [`Regularization`] resolves to).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Preprocess {
    None,
    Shift,
    /// `ε₁₂` on `u` in `z` and `ε₂₁` on a new noise in `y`, each only when set.
    Epsilon {
        e12: Option<f64>,
        e21: Option<f64>,
    },
}

/// [`prepare_with`] with `opts.regularization`: `Auto` is the shift when the discrete
/// problem is singular (the other paths of `Auto` are [`crate::hinfsyn()`]'s).
pub(crate) fn prepare(
    plant: &GeneralizedPlant,
    opts: &HinfsynOptions,
) -> Result<Prepared, HinfError> {
    let pre = match opts.regularization {
        Regularization::None => Preprocess::None,
        Regularization::Shift => Preprocess::Shift,
        Regularization::Auto => {
            let base = prepare_with(plant, opts, Preprocess::None, false)?;
            if plant.sys.is_discrete() && !is_regular(&base.plant) {
                Preprocess::Shift
            } else {
                return finish(base, opts);
            }
        }
        Regularization::Epsilon(eps) => Preprocess::Epsilon {
            e12: Some(eps),
            e21: Some(eps),
        },
    };
    prepare_with(plant, opts, pre, opts.check_assumptions)
}

/// The rank checks of `opts.check_assumptions` on a prepared problem.
fn finish(prep: Prepared, opts: &HinfsynOptions) -> Result<Prepared, HinfError> {
    if opts.check_assumptions {
        crate::assumptions::check_rank_conditions(&prep.plant)?;
    }
    Ok(prep)
}

/// The discrete problem a solver sees: the Cayley map of a continuous plant, the diagonal
/// balancing of `opts.balance`, then the regularization `pre`; with `check` the rank
/// conditions of Riccati-based synthesis (the cheap part of [`crate::assumptions`]).
pub(crate) fn prepare_with(
    plant: &GeneralizedPlant,
    opts: &HinfsynOptions,
    pre: Preprocess,
    check: bool,
) -> Result<Prepared, HinfError> {
    let mut notes = Vec::new();
    let mut sys = plant.sys.clone();
    let mut continuous_w0 = None;
    if !sys.is_discrete() {
        let w0 = cayley_frequency(&sys);
        // Tustin with dt = 2/ω₀ is exactly s = ω₀ (z − 1)/(z + 1)
        sys = c2d(&sys, 2.0 / w0, Discretization::Tustin { prewarp: None })?;
        continuous_w0 = Some(w0);
        notes.push(format!(
            "continuous plant solved through the Cayley map with w0 = {w0:.6e} rad/s"
        ));
    }
    if opts.balance {
        let (b, t) = balance_states(&sys);
        if t.iter().any(|v| *v != 1.0) {
            notes.push("diagonal state balancing".into());
        }
        sys = b;
    }
    let mut p = GeneralizedPlant::new(sys, plant.nmeas, plant.ncon)?;
    let route = match pre {
        Preprocess::None => Route::Direct,
        Preprocess::Shift => Route::Shift,
        Preprocess::Epsilon { e12, e21 } => Route::Epsilon {
            eps: e12.or(e21).unwrap_or(0.0),
        },
    };
    match pre {
        Preprocess::None => {}
        Preprocess::Shift => {
            if !plant.sys.is_discrete() {
                return Err(HinfError::WrongTimeDomain {
                    what: "the one-sample shift regularization".into(),
                    expected:
                        "applied to a discrete plant (use regularization = epsilon or method = lmi)"
                            .into(),
                });
            }
            let (q, r, c) = shift_regularize(&p)?;
            notes.push(format!(
                "exact one-sample shift: {r} output shift(s), {c} input shift(s)"
            ));
            p = q;
        }
        Preprocess::Epsilon { e12, e21 } => {
            p = epsilon_regularize_parts(&p, e12, e21)?;
            let show = |e: Option<f64>| e.map_or("none".to_string(), |v| format!("{v:e}"));
            notes.push(format!(
                "epsilon regularization: {} on u in z, {} on a sensor noise in y",
                show(e12),
                show(e21)
            ));
        }
    }
    let prep = Prepared {
        plant: p,
        continuous_w0,
        notes,
        route,
    };
    if check {
        crate::assumptions::check_rank_conditions(&prep.plant)?;
    }
    Ok(prep)
}

/// Map a controller of the prepared (discrete) problem back to the plant's time domain.
pub(crate) fn controller_back(
    k: &StateSpace,
    prep: &Prepared,
    plant: &GeneralizedPlant,
) -> Result<StateSpace, HinfError> {
    match prep.continuous_w0 {
        None => Ok(k.clone()),
        Some(w0) => {
            let _ = (plant, w0);
            Ok(d2c(k, Discretization::Tustin { prewarp: None })?)
        }
    }
}

/// A controller verified on the plant as given ([`verify`]).
pub(crate) struct Verified {
    pub controller: StateSpace,
    pub closed_loop: StateSpace,
    pub norm: f64,
    /// [`HinfsynResult::stability_margin`].
    pub margin: f64,
    /// Set when the margin is below [`STABILITY_MARGIN`] because the plant forces it.
    pub note: Option<String>,
    /// Relative rounding estimate of `norm` (lti's, plus the spread of the two formations).
    pub rounding: f64,
}

/// Exact check of a controller of the prepared problem on the plant as given: the closed
/// loop `F_l(P, K)` must be stable (continuous plants: with the relative margin
/// [`STABILITY_MARGIN`], unless the plant forces a pole nearer the axis,
/// [`crate::assumptions::fixed_modes_near_axis`]) and its H∞ norm by lti's level-set
/// algorithm (`lti::hinf_norm`, relative accuracy 1e-9), raised by its rounding estimate
/// (`value · (1 + rounding)`), at most `γ (1 + rel_tol)`. Returns
/// the controller in the plant's time domain, the closed loop and its norm, or the reason.
pub(crate) fn verify(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    k: &StateSpace,
    gamma: f64,
    rel_tol: f64,
) -> Result<Result<Verified, String>, HinfError> {
    // A discrete controller of the Cayley route with a pole at z = −1 to working precision
    // has no continuous counterpart (the bilinear map sends it to s = ∞): the candidate is
    // refused like an unstable one and the caller goes on (random suite seed 15 #30, where
    // this error ended the whole ε-series)
    let controller = match controller_back(k, prep, plant) {
        Ok(c) => c,
        Err(HinfError::Lti(e @ lti::LtiError::Singular { .. })) => {
            return Ok(Err(format!(
                "the controller has no continuous-time counterpart: {e}"
            )))
        }
        Err(e) => return Err(e),
    };
    let closed_loop = plant.close_loop(&controller)?;
    let (margin, note) = match relative_margin(plant, &closed_loop)? {
        Ok(m) => m,
        Err(reason) => return Ok(Err(reason)),
    };
    // hinf_norm checks stability itself (one eigenvalue computation for both)
    // a loop whose norm cannot be evaluated (`jωI − A_cl` singular to working precision:
    // gains of 1e16, COMPleib NN3's ε-series at small ε) is not verified, the candidate is
    // refused as an unstable one is, and the caller goes on (the next larger ε)
    let h = match hinf_norm(&closed_loop, 1e-9) {
        Ok(h) => h,
        Err(lti::LtiError::Unstable { .. }) => {
            return Ok(Err(
                "the closed loop on the original plant is unstable".into()
            ))
        }
        Err(e) => {
            return Ok(Err(format!(
                "the norm of the closed loop on the original plant cannot be evaluated: {e}"
            )))
        }
    };
    // the same loop formed a second way: the spread of the two level-set values is rounding
    // of the loop's formation that lti's estimate (componentwise in the loop as formed)
    // does not see, and the claim must hold for both. The second formation can only raise
    // the norm and the rounding (the larger of each is kept), so a first one that already
    // fails the claim below is refused without it (a third of the exact search's steps).
    let claim = gamma * (1.0 + rel_tol);
    if h.value > claim || h.value * (1.0 + h.rounding) > claim {
        return Ok(Err(refusal(h.value, h.rounding, gamma, rel_tol)));
    }
    let (norm, rounding) = match reassociated_loop(plant, &controller)? {
        None => (h.value, h.rounding),
        Some(alt) => match hinf_norm(&alt, 1e-9) {
            Ok(h2) => {
                let spread = (h.value - h2.value).abs() / h.value.min(h2.value);
                (h.value.max(h2.value), h.rounding.max(h2.rounding) + spread)
            }
            Err(e) => {
                return Ok(Err(format!(
                    "the closed loop formed as (B2 DK) C2 instead of B2 (DK C2) has no certified norm: {e}"
                )))
            }
        },
    };
    if norm > claim || norm * (1.0 + rounding) > claim {
        return Ok(Err(refusal(norm, rounding, gamma, rel_tol)));
    }
    Ok(Ok(Verified {
        controller,
        closed_loop,
        norm,
        margin,
        note,
        rounding,
    }))
}

/// Why [`verify`] refuses a loop of level-set value `norm` and rounding estimate `rounding`
/// at γ: the norm above `γ(1 + rel_tol)`, or (the level-set value is that of a loop within
/// rounding of this one, so the claim must hold up to lti's rounding estimate too; COMPleib
/// NN17's ε-series loop: 6e-4) not below it once raised by the rounding.
fn refusal(norm: f64, rounding: f64, gamma: f64, rel_tol: f64) -> String {
    let claim = gamma * (1.0 + rel_tol);
    if norm > claim {
        format!("closed-loop norm {norm} exceeds gamma (1 + {rel_tol:e}) = {claim}")
    } else {
        format!(
            "closed-loop norm {norm} not certified below gamma (1 + {rel_tol:e}) = {claim}: rounding may move it by a relative {rounding:.1e} in double precision (ill-conditioned loop)"
        )
    }
}

/// The allowance of [`certify`] on lti's rounding estimate (at one frequency it moved by
/// 2.5 % between two level-set runs on a random plant, seed 25 #13).
const ROUNDING_ALLOWANCE: f64 = 1.25;

/// A loop's norm and the γ it certifies, without a γ to meet: [`verify`]'s checks
/// (stability with the margin, both formations of the loop) and, for a continuous loop, a
/// refined frequency grid ([`crate::peak_grid`], the larger value kept as the norm) and
/// lti's rounding estimate at every grid point within 1e-4 of the top
/// ([`certified_bound`]). For the routes that report the γ their controller certifies
/// rather than the γ it was built at: the native continuous continuation, whose loops mix
/// poles at 1e-2 and 1e7 rad/s (rounding estimates of 1e-6 to 1e-3), and the LMI.
pub(crate) fn certify(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    k: &StateSpace,
) -> Result<Result<Verified, String>, HinfError> {
    let mut v = match verify(plant, prep, k, f64::INFINITY, 0.0)? {
        Ok(v) => v,
        Err(reason) => return Ok(Err(reason)),
    };
    if v.closed_loop.is_discrete() || v.closed_loop.nstates() == 0 {
        return Ok(Ok(v));
    }
    let poles = crate::linalg::eigenvalues(&v.closed_loop.a).ok_or(HinfError::EigenFailure)?;
    let alt = reassociated_loop(plant, &v.controller)?;
    let mut points = crate::peak_grid::scan(&v.closed_loop, &poles);
    if let Some(alt) = &alt {
        points.extend(crate::peak_grid::scan(alt, &poles));
    }
    let grid = points.iter().fold(0.0f64, |m, &(_, s)| m.max(s));
    let top = grid.max(v.norm);
    // lti's rounding estimate is taken at the one frequency its level set stops at; a flat
    // (near-optimal) loop is within rounding of its top over a band where the estimate
    // differs (random plants: seed 7 #21, 6.7e-7 at ω = 0.705 and 1.4e-6 at 0.097; seed 13
    // #22, 6.5e-7 at 1.52 and 2.2e-6 at 0.82, where the claim γ(1 + 1e-6) held with the
    // first only): the largest over the grid points within 1e-4 of the top
    for &(w, s) in &points {
        if s >= top * (1.0 - 1e-4) {
            v.rounding = v.rounding.max(lti::sigma_rounding(&v.closed_loop, w)?);
        }
    }
    v.norm = top;
    Ok(Ok(v))
}

/// The γ a loop of [`certify`] certifies: its norm raised by the rounding estimate with an
/// allowance for the estimate's own spread ([`ROUNDING_ALLOWANCE`]).
pub(crate) fn certified_bound(v: &Verified) -> f64 {
    v.norm * (1.0 + ROUNDING_ALLOWANCE * v.rounding)
}

/// `F_l(P, K)` for `D₂₂ = 0` with the products associated as `(B₂D_K)C₂`, `(D₁₂D_K)C₂`,
/// `(B₂D_K)D₂₁`, `(D₁₂D_K)D₂₁` — `lti::lft_lower` forms `B₂(D_K C₂)` and so on —, the two
/// exact in exact arithmetic. With large controller gains the sums `A + B₂D_KC₂` cancel,
/// and the rounding of their formation (COMPleib ROC2's ε-series at ε = 1e-7: 2.4e-10 in
/// `A_cl`) moved the level-set norm by 1.7e-6 relative, four times lti's rounding estimate
/// of the loop as formed, past a claim `≤ γ(1 + 1e-6)` that held for one formation only.
/// `None` when `D₂₂ ≠ 0` (the loop then has the extra factor `(I − D₂₂D_K)⁻¹`; not needed
/// by the ε-series, whose plants keep the given `D₂₂`, zero on every plant checked).
pub(crate) fn reassociated_loop(
    plant: &GeneralizedPlant,
    k: &StateSpace,
) -> Result<Option<StateSpace>, HinfError> {
    let b = plant.blocks();
    if b.d22.norm_l2() != 0.0 {
        return Ok(None);
    }
    let (b2k, d12k) = (&b.b2 * &k.d, &b.d12 * &k.d);
    let a = crate::linalg::blocks(&[
        &[&(&b.a + &b2k * &b.c2), &(&b.b2 * &k.c)],
        &[&(&k.b * &b.c2), &k.a],
    ]);
    let bb = crate::linalg::vcat(&(&b.b1 + &b2k * &b.d21), &(&k.b * &b.d21));
    let c = crate::linalg::hcat(&(&b.c1 + &d12k * &b.c2), &(&b.d12 * &k.c));
    let d = &b.d11 + &d12k * &b.d21;
    Ok(Some(StateSpace::new(a, bb, c, d, plant.sys.sample_time)?))
}

/// [`HinfsynResult::stability_margin`] of a closed loop, and the note when a continuous
/// one is below [`STABILITY_MARGIN`] because the plant forces it; `Err(reason)` when it is
/// below without that excuse (or unstable).
pub(crate) fn relative_margin(
    plant: &GeneralizedPlant,
    closed_loop: &StateSpace,
) -> Result<Result<(f64, Option<String>), String>, HinfError> {
    let ev = crate::linalg::eigenvalues(&closed_loop.a).ok_or(HinfError::EigenFailure)?;
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    if plant.sys.is_discrete() {
        return Ok(Ok((1.0 - rho, None)));
    }
    if ev.is_empty() {
        return Ok(Ok((f64::INFINITY, None)));
    }
    let abscissa = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let margin = -abscissa / rho.max(f64::MIN_POSITIVE);
    if margin >= STABILITY_MARGIN {
        return Ok(Ok((margin, None)));
    }
    let fixed = crate::assumptions::fixed_modes_near_axis(plant, STABILITY_MARGIN)?;
    if abscissa < 0.0 && !fixed.is_empty() {
        let list: Vec<String> = fixed.iter().map(|l| format!("{l:.3e}")).collect();
        return Ok(Ok((
            margin,
            Some(format!(
                "closed-loop margin {margin:.2e} below {STABILITY_MARGIN:e}: forced by the plant, whose modes {} are within it of the axis and uncontrollable from u or unobservable from y",
                list.join(", ")
            )),
        )));
    }
    Ok(Err(format!(
        "the closed loop on the original plant has a pole at real part {abscissa:e}, relative margin {margin:.2e} < {STABILITY_MARGIN:e} (numerically on the imaginary axis)"
    )))
}
