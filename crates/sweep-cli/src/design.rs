//! The synthesis stage (paper §III.A–B, §III.D, §IV.A.2, §IV.B.2): the identified model at the
//! selected order, the frequency weights `W_y`, `W_u`, the generalized plant (interconnection
//! option) and the discrete H∞ controller from `hinf`.

use crate::identification::IdentificationReport;
use crate::Scenario;
use hinf::interconnect::{implemented_controller, paper_literal, weighted, Interconnection};
use hinf::weights::Weight;
use hinf::{HinfsynOptions, Method, Regularization, Route};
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
    /// `riccati` (default) or `lmi`.
    pub method: Method,
    /// Singular problems (the paper's plant has `D12 = D21 = 0`): `auto` (default: exact
    /// shift, else an ε-series, else the LMI), `none`/`off`, `shift`, `epsilon=VALUE`.
    pub regularization: Regularization,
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
            regularization: Regularization::Auto,
            design_margin: 0.01,
            rel_tol: 1e-6,
            order: None,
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
    /// Which path solved the (singular) problem.
    pub route: Route,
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
    let opts = HinfsynOptions {
        method: syn.method,
        regularization: syn.regularization,
        rel_tol: syn.rel_tol,
        design_margin: syn.design_margin,
        ..Default::default()
    };
    let result = hinf::hinfsyn(&plant.sys, 1, 1, &opts)?;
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
        route: result.route,
        controller_order: controller.nstates(),
        controller,
        model: g,
    })
}
