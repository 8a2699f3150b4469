//! H∞ synthesis with a γ search: `hinfsyn(plant, nmeas, ncon, &opts)`.
//!
//! Discrete plants are solved natively ([`crate::discrete_riccati`]). Continuous plants are
//! mapped to discrete time by the Cayley transform `z = (1 + s/ω₀)/(1 − s/ω₀)`, which maps
//! the imaginary axis onto the unit circle and preserves stability and the H∞ norm of every
//! closed loop; the controller is mapped back. γ is bisected on `[lo, hi]` to
//! `hi − lo ≤ rel_tol · hi`, and a γ counts as achievable only if the central controller
//! exists **and** the closed loop is stable **and** `‖T_zw‖∞ < γ (1 + rel_tol)` by the
//! Hamiltonian level test — solvers are known to report success with destabilizing
//! controllers near γ_opt.
#![allow(non_snake_case)]

use crate::balance::balance_states;
use crate::discrete_riccati::{central_controller, Conditioning};
use crate::plant::GeneralizedPlant;
use crate::regularize::{epsilon_regularize, is_regular, shift_regularize};
use crate::HinfError;
use lti::StateSpace;
use lti::{c2d, d2c, hinf_norm, Discretization};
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

/// What to do when `D₁₂` or `D₂₁` is rank deficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Regularization {
    /// The exact one-sample shift when the plant is discrete and singular (default).
    #[default]
    Auto,
    /// Never regularize; singular problems fail with the assumption named.
    None,
    /// Always try the exact shift.
    Shift,
    /// `ε` on `u` in `z` and on a new sensor noise in `y`.
    Epsilon(f64),
}

/// Options of [`hinfsyn()`]; defaults follow MATLAB's hinfsyn where it has one.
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
            Err(HinfError::InvalidOption {
                name: name.into(),
                value,
                allowed: allowed.into(),
            })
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
    /// `(lo, hi)`: no controller verified at `lo`, one verified at `hi`; γ_opt ∈ (lo, hi].
    pub gamma_bracket: (f64, f64),
    /// Bisection steps (plus the steps that found the upper end).
    pub iterations: usize,
    /// Conditioning of the final fixed-γ solve.
    pub conditioning: Conditioning,
    pub method: Method,
    /// What was done to the plant before the solves (e.g. "shift: 1 output, 1 input").
    pub preprocessing: Vec<String>,
}

/// A synthesis problem after preprocessing: the discrete plant the solver sees and how
/// to map its controller back.
pub(crate) struct Prepared {
    pub plant: GeneralizedPlant,
    pub continuous_w0: Option<f64>,
    pub notes: Vec<String>,
}

/// Frequency for the Cayley map of a continuous plant: the geometric mean of the pole
/// magnitudes (clamped to [1e-3, 1e3] · 1), so the map's conditioning follows the plant.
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
    let w = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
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

pub(crate) fn prepare(
    plant: &GeneralizedPlant,
    opts: &HinfsynOptions,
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
    match opts.regularization {
        Regularization::None => {}
        Regularization::Auto | Regularization::Shift => {
            let wanted = opts.regularization == Regularization::Shift || !is_regular(&p);
            if wanted && plant.sys.is_discrete() {
                let (q, r, c) = shift_regularize(&p)?;
                notes.push(format!(
                    "exact one-sample shift: {r} output shift(s), {c} input shift(s)"
                ));
                p = q;
            }
        }
        Regularization::Epsilon(eps) => {
            p = epsilon_regularize(&p, eps)?;
            notes.push(format!("epsilon regularization, eps = {eps:e}"));
        }
    }
    if opts.check_assumptions {
        // the cheap rank conditions up front; the boundary-rank and PBH tests (tens of
        // complex SVDs) only when the search fails, to name the cause
        crate::assumptions::check_rank_conditions(&p)?;
    }
    Ok(Prepared {
        plant: p,
        continuous_w0,
        notes,
    })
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

/// Outcome of testing one γ.
enum Trial {
    Verified(Box<(StateSpace, Conditioning)>),
    Rejected(String),
}

fn try_gamma(
    prep: &Prepared,
    gamma: f64,
    rel_tol: f64,
    full_check: bool,
) -> Result<Trial, HinfError> {
    let c = match central_controller(&prep.plant, gamma) {
        Ok(c) => c,
        Err(HinfError::NotAdmissible { reason, .. }) => return Ok(Trial::Rejected(reason)),
        Err(e) => return Err(e),
    };
    let cl = prep.plant.close_loop(&c.controller)?;
    if !cl.is_stable()? {
        return Ok(Trial::Rejected(format!(
            "the central controller does not stabilize the plant (spectral measure {:.9}) although the Riccati tests passed",
            cl.stability_measure()?
        )));
    }
    let level = gamma * (1.0 + rel_tol);
    if !full_check {
        // bounded-real certificate at γ(1 + tol): one doubling DARE on the closed loop
        if crate::discrete_riccati::bounded_real_certificate(&cl, level) {
            return Ok(Trial::Verified(Box::new((c.controller, c.conditioning))));
        }
    }
    // lti's level-set value is a lower bound within (1 + 2 tol/10): accepting value ≤ γ(1 + tol)
    // bounds the true norm by γ (1 + tol)(1 + tol/5).
    let nrm = hinf_norm(&cl, (rel_tol / 10.0).max(1e-14))?;
    if nrm.value > level {
        return Ok(Trial::Rejected(format!(
            "closed-loop H-infinity norm {} exceeds gamma (1 + {rel_tol:e}) although the Riccati tests passed",
            nrm.value
        )));
    }
    Ok(Trial::Verified(Box::new((c.controller, c.conditioning))))
}

/// H∞ synthesis: the controller minimizing ‖F_l(P, K)‖∞ to relative tolerance
/// `opts.rel_tol`. `plant` maps `[w; u] → [z; y]` with the last `ncon` inputs `u` and the last
/// `nmeas` outputs `y`; `u = K y`.
pub fn hinfsyn(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    opts.validate()?;
    let p = GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    match opts.method {
        Method::Riccati => riccati_search(&p, opts),
        Method::Lmi => lmi_dispatch(&p, opts),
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

/// Bisection with the fast bounded-real certificate; if the final lti::hinf_norm
/// verification disagrees (never observed), the whole search is repeated with lti's
/// level-set norm deciding every step.
fn riccati_search(
    plant: &GeneralizedPlant,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    let prep = prepare(plant, opts)?;
    match search(plant, &prep, opts, false) {
        Err(HinfError::NotAdmissible { reason, .. })
            if reason.starts_with("final verification") =>
        {
            search(plant, &prep, opts, true)
        }
        r => r,
    }
}

fn search(
    plant: &GeneralizedPlant,
    prep: &Prepared,
    opts: &HinfsynOptions,
    full: bool,
) -> Result<HinfsynResult, HinfError> {
    let tol = opts.rel_tol;
    let mut iterations = 0;
    let mut lo = opts.gamma_min.unwrap_or(0.0);
    let mut best: Option<(f64, StateSpace, Conditioning)> = None;
    // upper end
    let mut hi = match opts.gamma_max {
        Some(h) => h,
        None => lo.max(1.0),
    };
    let mut last_reason = String::new();
    for _ in 0..(if opts.gamma_max.is_some() { 1 } else { 16 }) {
        iterations += 1;
        match try_gamma(prep, hi, tol, full)? {
            Trial::Verified(b) => {
                best = Some((hi, b.0, b.1));
                break;
            }
            Trial::Rejected(r) => {
                last_reason = r;
                lo = lo.max(hi);
                hi *= 10.0;
            }
        }
    }
    let Some((mut hi_ok, mut k, mut cond)) = best else {
        let searched_hi = if opts.gamma_max.is_some() {
            hi
        } else {
            hi / 10.0
        };
        return Err(HinfError::GammaRangeInfeasible {
            lo: opts.gamma_min.unwrap_or(0.0),
            hi: searched_hi,
            reason: last_reason,
        });
    };
    if lo >= hi_ok {
        lo = 0.0;
    }
    // lo itself may be achievable when given by the user
    if let Some(l) = opts.gamma_min.filter(|l| *l > 0.0) {
        iterations += 1;
        if let Trial::Verified(b) = try_gamma(prep, l, tol, full)? {
            hi_ok = l;
            k = b.0;
            cond = b.1;
        }
    }
    while hi_ok - lo > tol * hi_ok && iterations < opts.max_iterations {
        iterations += 1;
        let mid = if lo > 0.0 && hi_ok / lo > 4.0 {
            (lo * hi_ok).sqrt()
        } else {
            0.5 * (lo + hi_ok)
        };
        match try_gamma(prep, mid, tol, full)? {
            Trial::Verified(b) => {
                hi_ok = mid;
                k = b.0;
                cond = b.1;
            }
            Trial::Rejected(_) => lo = mid,
        }
    }
    let mut gamma = hi_ok;
    if opts.design_margin > 0.0 {
        let g = hi_ok * (1.0 + opts.design_margin);
        iterations += 1;
        if let Trial::Verified(b) = try_gamma(prep, g, tol, full)? {
            gamma = g;
            k = b.0;
            cond = b.1;
        }
    }
    let controller = controller_back(&k, prep, plant)?;
    let closed_loop = plant.close_loop(&controller)?;
    // final verification with lti's level-set norm: the result is returned only if it holds
    if !closed_loop.is_stable()? {
        return Err(HinfError::NotAdmissible {
            gamma,
            reason: "final verification: the closed loop on the original plant is unstable".into(),
        });
    }
    let closed_loop_norm = hinf_norm(&closed_loop, 1e-9)?.value;
    if closed_loop_norm > gamma * (1.0 + 2.0 * tol) {
        return Err(HinfError::NotAdmissible {
            gamma,
            reason: format!("final verification: closed-loop norm {closed_loop_norm} exceeds gamma (1 + 2 rel_tol)"),
        });
    }
    Ok(HinfsynResult {
        controller,
        closed_loop,
        gamma,
        closed_loop_norm,
        gamma_bracket: (lo, hi_ok),
        iterations,
        conditioning: cond,
        method: Method::Riccati,
        preprocessing: prep.notes.clone(),
    })
}
