//! The synthesis stage (paper §III.A–B, §III.D, §IV.A.2, §IV.B.2): the identified model at the
//! selected order, the frequency weights `W_y`, `W_u`, the generalized plant (interconnection
//! option) and the discrete H∞ controller from `hinf`.

use crate::identification::IdentificationReport;
use crate::Scenario;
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
    Linearized(#[from] crate::linearized::LinearizedError),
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
    /// Unstable poles, non-minimum-phase zeros of the design model and the lower bounds they
    /// put on ‖S‖∞, ‖T‖∞ (issue #15).
    pub limits: hinf::PerformanceLimits,
    /// ‖S‖∞ and ‖T‖∞ achieved by the controller on the design model (∞ when it does not
    /// stabilize it), beside the bounds.
    pub sensitivity_peak: f64,
    pub complementary_peak: f64,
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
    design_for_model(scenario, g, order)
}

/// Design on the model-based path (`identification.method = "linearized"`): the reduced
/// linearized FEM; returns the model's reduction report beside the design.
pub fn design_linearized(
    scenario: &Scenario,
) -> Result<(crate::linearized::LinearizedModel, DesignReport), DesignError> {
    let m = crate::linearized::linearized_model(scenario)?;
    let d = design_for_model(scenario, m.model.clone(), m.order)?;
    Ok((m, d))
}

/// Synthesis on a given discrete SISO design model `g` of `order` states.
pub fn design_for_model(
    scenario: &Scenario,
    g: StateSpace,
    order: usize,
) -> Result<DesignReport, DesignError> {
    let syn = &scenario.synthesis;
    let wy = syn.w_y.to_ss(g.sample_time)?;
    let wu = syn.w_u.to_ss(g.sample_time)?;
    let plant = match syn.interconnection {
        Interconnection::Weighted => weighted(&g, &wy, &wu)?,
        Interconnection::PaperLiteral => paper_literal(&g, &wy, &wu)?,
    };
    let opts = HinfsynOptions {
        method: syn.method,
        rel_tol: syn.rel_tol,
        design_margin: syn.design_margin,
        ..Default::default()
    };
    let result = hinf::hinfsyn(&plant.sys, 1, 1, &opts)?;
    let controller = match syn.interconnection {
        Interconnection::Weighted => result.controller.clone(),
        Interconnection::PaperLiteral => implemented_controller(&result.controller, &wy, &wu)?,
    };
    let limits = hinf::performance_limits(&g)?;
    let (sensitivity_peak, complementary_peak) = sensitivity_peaks(&g, &controller)?;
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
        limits,
        sensitivity_peak,
        complementary_peak,
        controller,
        model: g,
    })
}

/// The sensitivity `S = (1 − GK)⁻¹` of the loop `u = K y` on `g` (hinf's sign convention, so
/// `S = (1 + L)⁻¹` with the loop gain `L = −GK`): the map from an output disturbance `w`
/// (`y = w + G u`) to `y`; its `A` is the closed loop's.
pub fn sensitivity(g: &StateSpace, k: &StateSpace) -> Result<StateSpace, hinf::HinfError> {
    let n = g.nstates();
    let b = lti::Mat::from_fn(n, 2, |i, j| if j == 1 { g.b[(i, 0)] } else { 0.0 });
    let c = lti::Mat::from_fn(2, n, |_, j| g.c[(0, j)]);
    let d = lti::Mat::from_fn(2, 2, |_, j| if j == 0 { 1.0 } else { g.d[(0, 0)] });
    let p = StateSpace::new(g.a.clone(), b, c, d, g.sample_time)?;
    hinf::GeneralizedPlant::new(p, 1, 1)?.close_loop(k)
}

/// ‖S‖∞ and ‖T‖∞ (`T = 1 − S`) of the loop `u = K y` on `g`; ∞ when the loop is unstable.
pub fn sensitivity_peaks(g: &StateSpace, k: &StateSpace) -> Result<(f64, f64), DesignError> {
    let s = sensitivity(g, k)?;
    let lti_err = hinf::HinfError::from;
    if !s.is_stable().map_err(lti_err)? {
        return Ok((f64::INFINITY, f64::INFINITY));
    }
    let one = StateSpace::static_gain(lti::Mat::from_fn(1, 1, |_, _| -1.0), g.sample_time)
        .map_err(lti_err)?;
    // S − 1 = −T.
    let t = lti::parallel(&s, &one).map_err(lti_err)?;
    let norm = |x: &StateSpace| lti::hinf_norm(x, 1e-9).map(|h| h.value).map_err(lti_err);
    Ok((norm(&s)?, norm(&t)?))
}
