//! The options of the pipeline's own stages, `[identification]` and `[synthesis]` of a
//! scenario (the model's sections are beam-fem's config types). They live below both the
//! [`Scenario`](crate::Scenario) that holds them and the stages that read them
//! ([`crate::experiment`], [`crate::identification`], [`crate::design`]), so that no module
//! imports one that imports it back.

use crate::error::ScenarioError;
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
            regularization: Regularization::Auto,
            controller_order: 4,
            robust_over: BTreeMap::new(),
            fixed_order: HinfstructOptions::default(),
            design_margin: 0.01,
            rel_tol: 1e-6,
            order: None,
        }
    }
}

impl SynthesisConfig {
    /// Check `[synthesis]` at scenario load, before any stage runs: both weights (coefficients,
    /// and a realization at the loop's sample time `dt`), the γ-search options under their
    /// scenario keys. Cross-key rules with `[identification]` are in `Scenario::validate`.
    pub fn validate(&self, dt: f64) -> Result<(), ScenarioError> {
        for (key, w) in [("synthesis.w_y", &self.w_y), ("synthesis.w_u", &self.w_u)] {
            w.validate(key)
                .map_err(|e| ScenarioError::from_option(e, ""))?;
            w.to_ss(lti::SampleTime::Discrete(dt))
                .map_err(|e| ScenarioError::Key {
                    path: key.into(),
                    message: format!("cannot be realized at sampling.dt = {dt} s: {e}"),
                })?;
        }
        self.hinfsyn_options()
            .validate()
            .map_err(|e| ScenarioError::from_option(e, "synthesis."))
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
