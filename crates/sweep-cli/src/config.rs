//! The options of the pipeline's own stages, `[identification]` and `[synthesis]` of a
//! scenario (the model's sections are beam-fem's config types). They live below both the
//! [`Scenario`](crate::Scenario) that holds them and the stages that read them
//! ([`crate::experiment`], [`crate::identification`], [`crate::design`]), so that no module
//! imports one that imports it back.

use crate::error::ScenarioError;
use crate::objective::HinfBound;
pub use crate::objective::Objective;
use hinf::interconnect::Interconnection;
use hinf::weights::Weight;
use hinf::{HinfstructOptions, HinfsynOptions, Method, Regularization};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `[identification]`: the random-input experiment and the order sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationConfig {
    /// Seed of the input sequence; the validation record uses `seed + 1`.
    pub seed: u64,
    /// Standard deviation σ of the input force, N. The paper does not give it; 1e-4 N matches the
    /// resultant of the harmonic disturbance (1e-3 N/m over 0.1 m), so the identification sees
    /// the same deflection regime as the closed loop.
    pub sigma: f64,
    /// Identification record length, samples.
    pub samples: usize,
    /// Held-out validation record length, samples.
    pub validation_samples: usize,
    /// Orders swept: 1..=max_order (the paper's figures go to 15).
    pub max_order: usize,
    /// Order selection rule (paper: minimum one-step RMSE J among stable models).
    pub selection: sysid::OrderSelection,
    /// Where the design model comes from: `"arx"` (default, the paper's identification) or
    /// `"linearized"` (the exact-ZOH linearized FEM, reduced; issue #15).
    pub method: DesignModelMethod,
    /// `linearized`: keep the stable states whose Hankel singular value exceeds this fraction
    /// of the largest (unless `synthesis.order` forces the order).
    pub hsv_tolerance: f64,
    /// `"open-loop"` (default, the paper's) or `"closed-loop"`: the random input is a dither
    /// added at the plant input while a stabilizing controller runs (issue #15).
    pub experiment: Experiment,
    /// `closed-loop`: the controller JSON (as `aeroctl design` writes it); when absent the
    /// controller is designed on the linearized model (`identification.method = linearized`
    /// with this scenario's `[synthesis]`).
    pub controller: Option<std::path::PathBuf>,
}

/// `identification.experiment`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Experiment {
    /// The plant driven by the random input alone (paper §III.C).
    #[default]
    OpenLoop,
    /// `u_k = K y_k + d_k`: the dither `d_k` at the plant input, the controller in the loop.
    ClosedLoop,
}

/// `identification.method`: the source of the design model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DesignModelMethod {
    /// ARX from the random-input experiment (paper §III.C).
    #[default]
    Arx,
    /// Exact-ZOH discretization of the FEM linearized about the undeformed state, reduced by
    /// balanced truncation of its stable part with the unstable part kept exactly.
    Linearized,
}

impl Default for IdentificationConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            sigma: 1e-4,
            samples: 4000,
            validation_samples: 2000,
            max_order: 15,
            selection: sysid::OrderSelection::Paper,
            method: DesignModelMethod::Arx,
            hsv_tolerance: 1e-3,
            experiment: Experiment::OpenLoop,
            controller: None,
        }
    }
}

impl IdentificationConfig {
    /// Check `[identification]` on its own and against its record lengths, before the
    /// experiment runs (so a bad `max_order` never costs a simulation).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(ScenarioError::Key {
                path: "identification.sigma".into(),
                message: format!(
                    "{} is not allowed: expected a finite number > 0 (N)",
                    self.sigma
                ),
            });
        }
        if self.max_order == 0 {
            return Err(ScenarioError::Key {
                path: "identification.max_order".into(),
                message: "0 is not allowed: expected an integer >= 1".into(),
            });
        }
        if !(self.hsv_tolerance > 0.0 && self.hsv_tolerance < 1.0) {
            return Err(ScenarioError::Key {
                path: "identification.hsv_tolerance".into(),
                message: format!(
                    "{} is not allowed: expected a relative tolerance in (0, 1)",
                    self.hsv_tolerance
                ),
            });
        }
        if self.controller.is_some() && self.experiment != Experiment::ClosedLoop {
            return Err(ScenarioError::Key {
                path: "identification.controller".into(),
                message: "is only used by identification.experiment = \"closed-loop\"".into(),
            });
        }
        // Order n has N = T - n rows and 2n unknowns; a determined fit needs N >= 2n + 1,
        // i.e. T >= 3n + 1 (checked arithmetic: a huge max_order must not wrap around).
        let need = self.max_order.checked_mul(3).and_then(|m| m.checked_add(1));
        for (path, n) in [
            ("identification.samples", self.samples),
            ("identification.validation_samples", self.validation_samples),
        ] {
            let short = need.is_none_or(|need| n < need);
            if short {
                let need = need.map_or_else(|| "3 max_order + 1".to_string(), |v| v.to_string());
                return Err(ScenarioError::Key {
                    path: path.into(),
                    message: format!(
                        "{n} is too short for identification.max_order = {}: expected >= {need}",
                        self.max_order
                    ),
                });
            }
        }
        Ok(())
    }
}

/// `synthesis.method`: hinf's full-order methods, or the fixed-order multi-model search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SynthesisMethod {
    /// Riccati γ-iteration (`hinf::hinfsyn`, default).
    #[default]
    Riccati,
    /// LMIs (`hinf::hinfsyn` with `method = lmi`, feature `sdp`).
    Lmi,
    /// `hinf::hinfstruct`: a controller of order `synthesis.controller_order`, minimizing the
    /// largest closed-loop H∞ norm over the design models of `synthesis.robust_over`.
    FixedOrder,
}

/// Largest `synthesis.envelope_refinement` (each round is one fixed-order search and one
/// check of the envelope on the full model).
pub const MAX_REFINEMENT_ROUNDS: usize = 50;

/// `identification.hsv_tolerance` of a refined envelope (`synthesis.envelope_refinement` ≥ 1)
/// when the scenario does not set it. At the general default 1e-3 the reduced model at λ = 0
/// keeps 10–12 states and disagrees with the full FEM at that design value (‖S‖∞ 14.1 on the
/// full model against γ = 5.7 on the reduced one), which no refinement round can repair; at
/// 1e-4 (20–22 states at λ = 0, 26–36 at 100–400) all six cases of
/// `scripts/near-limit-suite.py --envelope` are stable at every check point (BENCHMARKS.md).
pub const ENVELOPE_HSV_TOLERANCE: f64 = 1e-4;

/// `synthesis.envelope_continuation` of a refined envelope when the scenario does not set it:
/// this factor times `identification.hsv_tolerance` (1e-3 on the default 1e-4, the coarse
/// models of the general default), when that is below 1. The continuation repaired the
/// fine models' poor local optimum at tip/tip (γ 9.36 → 3.53) and won round 1 in 5 of the
/// suite's 6 cases; a coarser τ_c = 1e-2 was worse (README).
pub const ENVELOPE_CONTINUATION_FACTOR: f64 = 10.0;

/// `synthesis.fixed_order.max_iterations` of a refined envelope when the scenario does not set
/// it (the general default is HIFOO's 1000). The envelope's min-max over the design models is
/// nonsmooth and its descent slow: on the suite's one miss (μ = 0.188, M∞ = 3.51, x_c = 0.9,
/// x* = 0.5) every start stopped at the limit, and the largest ‖S‖∞ on the full FEM fell
/// with the budget, 9.00 at 3000 iterations, 7.47 at 8000, 5.28 at 20000, where the winning
/// start converged (relative decrease below `f_tol`) after 11 762 iterations (BENCHMARKS.md).
/// The race still drops the losing starts after a few hundred iterations, so the budget is
/// mostly the winner's.
pub const ENVELOPE_MAX_ITERATIONS: i64 = 20_000;

/// The defaults of a refined envelope design, on the scenario's TOML table before it is
/// deserialized (so that only a key the scenario leaves out is chosen): when
/// `synthesis.envelope_refinement` ≥ 1, an absent `identification.hsv_tolerance` becomes
/// [`ENVELOPE_HSV_TOLERANCE`], and an absent `synthesis.envelope_continuation` becomes
/// [`ENVELOPE_CONTINUATION_FACTOR`] × the tolerance (when below 1), and an absent
/// `synthesis.fixed_order.max_iterations` becomes [`ENVELOPE_MAX_ITERATIONS`]. The values chosen are
/// written into the scenario, so `design.json`'s scenario reloads to the same design.
pub fn envelope_defaults(table: &mut toml::Table) {
    let section = |t: &toml::Table, name: &str| t.get(name).and_then(|v| v.as_table()).cloned();
    let synthesis = section(table, "synthesis").unwrap_or_default();
    let refined = synthesis
        .get("envelope_refinement")
        .and_then(|v| v.as_integer())
        .is_some_and(|n| n >= 1);
    if !refined {
        return;
    }
    let mut identification = section(table, "identification").unwrap_or_default();
    let tolerance = identification
        .entry("hsv_tolerance")
        .or_insert(toml::Value::Float(ENVELOPE_HSV_TOLERANCE))
        .clone();
    let mut synthesis = synthesis;
    if let Some(t) = tolerance.as_float() {
        let coarse = ENVELOPE_CONTINUATION_FACTOR * t;
        if coarse < 1.0 && !synthesis.contains_key("envelope_continuation") {
            synthesis.insert("envelope_continuation".into(), toml::Value::Float(coarse));
        }
    }
    let mut fixed_order = section(&synthesis, "fixed_order").unwrap_or_default();
    fixed_order
        .entry("max_iterations")
        .or_insert(toml::Value::Integer(ENVELOPE_MAX_ITERATIONS));
    synthesis.insert("fixed_order".into(), toml::Value::Table(fixed_order));
    table.insert("identification".into(), toml::Value::Table(identification));
    table.insert("synthesis".into(), toml::Value::Table(synthesis));
}

/// `[synthesis]`: weights, interconnection and γ search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SynthesisConfig {
    /// `weighted` (default, DESIGN.md) or `paper-literal` (eq. tildeGzw_aug).
    pub interconnection: Interconnection,
    /// Output weight (§IV.A: `(7.75q − 7.75)/(q² − 0.99q + 0.98)`).
    pub w_y: Weight,
    /// Input weight (§IV.A: `1/(q + 0.01)`).
    pub w_u: Weight,
    pub method: SynthesisMethod,
    /// `"hinf"` (default: minimize ‖T_zw‖∞, the paper's practice with MATLAB's hinfsyn),
    /// `"h2"` (minimize ‖T_zw‖₂, LQG) or `"h2-hinf"` (paper §III.B: minimize ‖T_zw‖₂ subject
    /// to ‖T_zw‖∞ ≤ γ∞; the LMI of the `sdp` feature; with `method = "fixed-order"`,
    /// `hinf::h2struct`, the bound's relaxation relative to the fixed-order H∞ design's γ).
    pub objective: Objective,
    /// `h2-hinf`: the H∞ bound γ∞ itself; when absent, `(1 + hinf_relaxation) γ_opt`.
    pub hinf_bound: Option<f64>,
    /// `h2-hinf`: δ of the bound `(1 + δ) γ_opt` (default 0.1: the paper gives no value, it
    /// relaxes γ∞ "until it is satisfied"; 10 % leaves the H2 cost room below the central
    /// H∞ controller's, which the 1 % of `design_margin` hardly does).
    pub hinf_relaxation: f64,
    /// The H2 channel's own output weight (default: the H∞ channel's `w_y`, the paper's
    /// reading with both norms on one weighted output). `weighted`/`sensitivity` only.
    pub h2_w_y: Option<Weight>,
    /// The H2 channel's own input weight (default: `w_u`).
    pub h2_w_u: Option<Weight>,
    /// Singular problems (the paper's plant has `D12 = D21 = 0`): `auto` (default: exact
    /// shift, else an ε-series, else the LMI), `none`/`off`, `shift`, `epsilon=VALUE`.
    pub regularization: Regularization,
    /// Controller order of `method = "fixed-order"` (default 4: the harmonic robust design's
    /// order, below the limit of 6).
    pub controller_order: usize,
    /// One design model per value of one scenario key, e.g.
    /// `{ "actuator.location" = [0.5, 0.7, 0.9, 1.0] }` (fixed-order only; empty: the
    /// scenario's own model).
    pub robust_over: BTreeMap<String, Vec<toml::Value>>,
    /// Largest step of the grid on which a controller designed over `robust_over` is checked
    /// on the full linearized FEM between its design values (numeric keys; default 1/100 of
    /// their span, at least one point in each gap: `crate::envelope_grid`).
    pub envelope_step: Option<f64>,
    /// The interval `[lo, hi]` of the `robust_over` key that the envelope check covers
    /// (default: the design values' span). Points beyond the design values are check points
    /// only; with `envelope_refinement` they join the design models when the check finds them
    /// violated, each round started from the last controller: an envelope grown from where a
    /// design holds (`crate::envelope_design`).
    pub envelope_range: Option<[f64; 2]>,
    /// Rounds of the envelope's refinement (default 0: design on the `robust_over` values
    /// only): after each design, the check-grid point where the full linearized FEM is worst
    /// (unstable, or ‖S‖∞ above the design values') joins the design models and the search
    /// restarts from the last controller (`crate::envelope_design`). Linearized design models,
    /// numeric values and objective `hinf` only.
    pub envelope_refinement: usize,
    /// Continuation in the model fidelity of the envelope's refinement: the Hankel tolerance
    /// of a first design on coarser reduced models at the given design values, whose
    /// controller is an extra start of the first round's search on the models of
    /// `identification.hsv_tolerance` (`crate::envelope_design`). Above that tolerance, below
    /// 1; 0 turns it off. Default none, except for a refined envelope
    /// ([`envelope_defaults`]): [`ENVELOPE_CONTINUATION_FACTOR`] × `hsv_tolerance`.
    pub envelope_continuation: Option<f64>,
    /// Options of the fixed-order search (`hinf::HinfstructOptions`).
    pub fixed_order: HinfstructOptions,
    /// Design at `(1 + δ) γ_opt`: 1 % keeps the controller well conditioned and is the
    /// "near-optimal" controller of the end-to-end test.
    pub design_margin: f64,
    /// Relative tolerance of the γ bisection (hinfsyn's default 1e-6).
    pub rel_tol: f64,
    /// Use this model order instead of the selected one.
    pub order: Option<usize>,
}

impl Default for SynthesisConfig {
    fn default() -> Self {
        Self {
            interconnection: Interconnection::Weighted,
            w_y: Weight::paper_wy(),
            w_u: Weight::paper_wu(),
            method: SynthesisMethod::Riccati,
            objective: Objective::Hinf,
            hinf_bound: None,
            hinf_relaxation: 0.1,
            h2_w_y: None,
            h2_w_u: None,
            regularization: Regularization::Auto,
            controller_order: 4,
            robust_over: BTreeMap::new(),
            envelope_step: None,
            envelope_range: None,
            envelope_refinement: 0,
            envelope_continuation: None,
            fixed_order: HinfstructOptions::default(),
            design_margin: 0.01,
            rel_tol: 1e-6,
            order: None,
        }
    }
}

impl SynthesisConfig {
    /// The continuation's Hankel tolerance, `None` when it is off (absent, or 0).
    pub fn continuation_tolerance(&self) -> Option<f64> {
        self.envelope_continuation.filter(|&t| t != 0.0)
    }

    /// Check `[synthesis]` at scenario load, before any stage runs: both weights (coefficients,
    /// and a realization at the loop's sample time `dt`), the γ-search options under their
    /// scenario keys. Cross-key rules with `[identification]` are in `Scenario::validate`.
    pub fn validate(&self, dt: f64) -> Result<(), ScenarioError> {
        let own = [
            ("synthesis.h2_w_y", &self.h2_w_y),
            ("synthesis.h2_w_u", &self.h2_w_u),
        ];
        let own = own
            .into_iter()
            .filter_map(|(k, w)| w.as_ref().map(|w| (k, w)));
        let weights = [("synthesis.w_y", &self.w_y), ("synthesis.w_u", &self.w_u)];
        for (key, w) in weights.into_iter().chain(own) {
            w.validate(key)
                .map_err(|e| ScenarioError::from_option(e, ""))?;
            w.to_ss(lti::SampleTime::Discrete(dt))
                .map_err(|e| ScenarioError::Key {
                    path: key.into(),
                    message: format!("cannot be realized at sampling.dt = {dt} s: {e}"),
                })?;
        }
        self.validate_objective()?;
        self.hinfsyn_options()
            .validate()
            .map_err(|e| ScenarioError::from_option(e, "synthesis."))
    }

    /// The objective's keys: their ranges and the combinations that have a meaning.
    fn validate_objective(&self) -> Result<(), ScenarioError> {
        let key = |path: &str, message: String| {
            Err(ScenarioError::Key {
                path: path.into(),
                message,
            })
        };
        let own = self.h2_w_y.is_some() || self.h2_w_u.is_some();
        if own && self.method == SynthesisMethod::FixedOrder {
            return key(
                "synthesis.h2_w_y",
                "an own H2 weight is not available with synthesis.method = \"fixed-order\" (its H2 cost is on the weighted output of the design models)".into(),
            );
        }
        if let Some(g) = self.hinf_bound {
            if !(g.is_finite() && g > 0.0) {
                return key(
                    "synthesis.hinf_bound",
                    format!("{g} is not allowed: expected a finite number > 0"),
                );
            }
            if self.objective != Objective::H2Hinf {
                return key(
                    "synthesis.hinf_bound",
                    "is only used by synthesis.objective = \"h2-hinf\"".into(),
                );
            }
        }
        if !(self.hinf_relaxation.is_finite() && self.hinf_relaxation >= 0.0) {
            return key(
                "synthesis.hinf_relaxation",
                format!(
                    "{} is not allowed: expected a finite number >= 0",
                    self.hinf_relaxation
                ),
            );
        }
        if own && self.interconnection == Interconnection::PaperLiteral {
            return key(
                "synthesis.h2_w_y",
                "an own H2 weight needs synthesis.interconnection = \"weighted\" or \"sensitivity\" (paper-literal puts the weights inside the loop)".into(),
            );
        }
        Ok(())
    }

    /// The H∞ bound of `h2-hinf` (`synthesis.hinf_bound`, else `synthesis.hinf_relaxation`)
    /// and the key that gave it, for errors.
    pub fn hinf_bound_spec(&self) -> (HinfBound, &'static str) {
        match self.hinf_bound {
            Some(g) => (HinfBound::Absolute(g), "synthesis.hinf_bound"),
            None => (
                HinfBound::Relaxation(self.hinf_relaxation),
                "synthesis.hinf_relaxation",
            ),
        }
    }

    /// The γ-search options this section sets.
    pub fn hinfsyn_options(&self) -> HinfsynOptions {
        HinfsynOptions {
            method: if self.method == SynthesisMethod::Lmi {
                Method::Lmi
            } else {
                Method::Riccati
            },
            regularization: self.regularization,
            rel_tol: self.rel_tol,
            design_margin: self.design_margin,
            ..Default::default()
        }
    }
}
