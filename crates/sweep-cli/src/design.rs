//! The synthesis stage (paper §III.A–B, §III.D, §IV.A.2, §IV.B.2): the identified model at the
//! selected order, the frequency weights `W_y`, `W_u`, the generalized plant (interconnection
//! option) and the discrete H∞ controller from `hinf`.

use crate::identification::IdentificationReport;
use crate::{Scenario, ScenarioError};
use hinf::interconnect::{implemented_controller, paper_literal, weighted, Interconnection};
use hinf::weights::Weight;
use hinf::{HinfsynOptions, Method};
use lti::StateSpace;
use serde::{Deserialize, Serialize};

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
    pub method: Method,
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
            method: Method::Riccati,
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
            method: self.method,
            rel_tol: self.rel_tol,
            design_margin: self.design_margin,
            ..Default::default()
        }
    }
}

/// Errors of the synthesis stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    #[error("synthesis.order = {order} was not identified: available orders {available}")]
    MissingOrder { order: usize, available: String },
    #[error(transparent)]
    Sysid(#[from] sysid::SysidError),
    #[error(transparent)]
    Hinf(#[from] hinf::HinfError),
    #[error(transparent)]
    Resources(#[from] crate::resources::ResourceError),
}

/// The designed controller and how it came about.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    pub model_order: usize,
    pub interconnection: Interconnection,
    pub method: Method,
    /// γ the controller was built at, `(1 + δ) γ_opt`.
    pub gamma: f64,
    /// `(lo, hi]` bracket of γ_opt from the bisection.
    pub gamma_opt_bracket: (f64, f64),
    /// ‖T_zw‖∞ of the weighted closed loop with the designed controller.
    pub closed_loop_norm: f64,
    pub iterations: usize,
    pub preprocessing: Vec<String>,
    /// States of the implemented controller.
    pub controller_order: usize,
    #[serde(skip)]
    pub controller: StateSpace,
    #[serde(skip)]
    pub model: StateSpace,
}

/// Design the controller for the identified model.
pub fn design(
    scenario: &Scenario,
    identification: &IdentificationReport,
) -> Result<DesignReport, DesignError> {
    crate::resources::design(scenario).check(&crate::resources::Limits::machine())?;
    let syn = &scenario.synthesis;
    let order = syn.order.unwrap_or(identification.selection.order);
    let fit = identification
        .sweep
        .fit(order)
        .ok_or_else(|| DesignError::MissingOrder {
            order,
            available: identification
                .sweep
                .fits
                .iter()
                .map(|f| f.order.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        })?;
    let g = fit.model.to_state_space()?;
    let wy = syn.w_y.to_ss(g.sample_time)?;
    let wu = syn.w_u.to_ss(g.sample_time)?;
    let plant = match syn.interconnection {
        Interconnection::Weighted => weighted(&g, &wy, &wu)?,
        Interconnection::PaperLiteral => paper_literal(&g, &wy, &wu)?,
    };
    let result = hinf::hinfsyn(&plant.sys, 1, 1, &syn.hinfsyn_options())?;
    let controller = match syn.interconnection {
        Interconnection::Weighted => result.controller.clone(),
        Interconnection::PaperLiteral => implemented_controller(&result.controller, &wy, &wu)?,
    };
    Ok(DesignReport {
        model_order: order,
        interconnection: syn.interconnection,
        method: syn.method,
        gamma: result.gamma,
        gamma_opt_bracket: result.gamma_bracket,
        closed_loop_norm: result.closed_loop_norm,
        iterations: result.iterations,
        preprocessing: result.preprocessing.clone(),
        controller_order: controller.nstates(),
        controller,
        model: g,
    })
}
