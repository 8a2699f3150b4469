//! Synthesis on given design models (paper §III.A–B, §III.D, §IV.A.2, §IV.B.2): the
//! frequency weights `W_y`, `W_u`, the generalized plant (interconnection option) and the
//! discrete H∞ controller from `hinf` (full order), or one fixed-order controller over several
//! design models (`synthesis.method = "fixed-order"`).
//!
//! This module does not identify: where a fixed-order design needs the model of another
//! scenario (`synthesis.robust_over`), the caller passes a [`ModelSource`]. That keeps the
//! layering one-way — [`crate::identification`] designs the controller of its closed-loop
//! experiment here, and [`crate::design`] (the stage from an identification report) sits above
//! both.

pub use crate::config::{SynthesisConfig, SynthesisMethod};
use crate::Scenario;
use hinf::interconnect::{
    implemented_controller, paper_literal, sensitivity, weighted, Interconnection,
};
use hinf::Route;
use lti::StateSpace;
use serde::Serialize;

/// The ARX model of order `order` of a scenario (for [`design_models`]): identified as the
/// scenario configures; `Err` is the reason there is none, in words.
pub type ModelSource<'a> = &'a (dyn Fn(&Scenario, usize) -> Result<sysid::ArxModel, String> + Sync);

/// Errors of the synthesis stage.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    #[error("synthesis.order = {order} was not identified: available orders {available}")]
    MissingOrder { order: usize, available: String },
    #[error(transparent)]
    Sysid(#[from] sysid::SysidError),
    #[error("design model for {key} = {value}: {message}")]
    RobustModel {
        key: String,
        value: String,
        message: String,
    },
    #[error(transparent)]
    Hinf(#[from] hinf::HinfError),
    #[error(transparent)]
    Linearized(#[from] crate::linearized::LinearizedError),
    #[error(transparent)]
    Resources(#[from] crate::resources::ResourceError),
}

/// The designed controller and how it came about.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    pub model_order: usize,
    pub interconnection: Interconnection,
    pub method: SynthesisMethod,
    /// γ the controller was built at, `(1 + δ) γ_opt`.
    pub gamma: f64,
    /// `(lo, hi]` bracket of γ_opt from the bisection.
    pub gamma_opt_bracket: (f64, f64),
    /// ‖T_zw‖∞ of the weighted closed loop with the designed controller.
    pub closed_loop_norm: f64,
    pub iterations: usize,
    pub preprocessing: Vec<String>,
    /// Which path solved the (singular) problem (full-order methods only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub route: Option<Route>,
    /// States of the implemented controller.
    pub controller_order: usize,
    /// Unstable poles, non-minimum-phase zeros of the design model and the lower bounds they
    /// put on ‖S‖∞, ‖T‖∞ (`hinf::performance_limits`).
    pub limits: hinf::PerformanceLimits,
    /// ‖S‖∞ and ‖T‖∞ achieved by the controller on the design model (∞ when it does not
    /// stabilize it), beside the bounds.
    pub sensitivity_peak: f64,
    pub complementary_peak: f64,
    /// The fixed-order search (`method = "fixed-order"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed_order: Option<FixedOrderReport>,
    #[serde(skip)]
    pub controller: StateSpace,
    #[serde(skip)]
    pub model: StateSpace,
}

/// One design model of a fixed-order design and its verified closed loop.
#[derive(Debug, Clone, Serialize)]
pub struct DesignModel {
    /// `key = value` of `synthesis.robust_over` (empty for the scenario's own model).
    pub setting: String,
    pub model_order: usize,
    #[serde(flatten)]
    pub closed_loop: hinf::fixed_order::PlantResult,
}

/// What `hinf::hinfstruct` reported.
#[derive(Debug, Clone, Serialize)]
pub struct FixedOrderReport {
    pub models: Vec<DesignModel>,
    pub winning_start: String,
    pub starts: Vec<hinf::fixed_order::StartReport>,
    pub optimality: f64,
    pub notes: Vec<String>,
}

/// Design on the model-based path (`identification.method = "linearized"`): the reduced
/// linearized FEM; returns the model's reduction report beside the design. `models` gives
/// the design models of `synthesis.robust_over` (fixed-order method only).
pub fn design_linearized(
    scenario: &Scenario,
    models: ModelSource<'_>,
) -> Result<(crate::linearized::LinearizedModel, DesignReport), DesignError> {
    let m = crate::linearized::linearized_model(scenario)?;
    let d = design_for_model(scenario, m.model.clone(), m.order, models)?;
    Ok((m, d))
}

/// Synthesis on a given discrete SISO design model `g` of `order` states.
///
/// `models` gives the design models of `synthesis.robust_over` (fixed-order method only).
pub fn design_for_model(
    scenario: &Scenario,
    g: StateSpace,
    order: usize,
    models: ModelSource<'_>,
) -> Result<DesignReport, DesignError> {
    let syn = &scenario.synthesis;
    let wy = syn.w_y.to_ss(g.sample_time)?;
    let wu = syn.w_u.to_ss(g.sample_time)?;
    let build = |g: &StateSpace| generalized_plant(scenario, g);
    let plant = build(&g)?;
    if syn.method == SynthesisMethod::FixedOrder {
        return design_fixed_order(scenario, order, g, plant, &build, &wy, &wu, models);
    }
    let result = hinf::hinfsyn(&plant.sys, 1, 1, &syn.hinfsyn_options())?;
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => result.controller.clone(),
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
        route: Some(result.route),
        controller_order: controller.nstates(),
        limits,
        sensitivity_peak,
        complementary_peak,
        fixed_order: None,
        controller,
        model: g,
    })
}

/// The generalized plants of the design models `settings` ([`Scenario::robust_scenarios`]), each
/// from `models` (identified as its scenario configures) at model order `order`, in parallel.
pub fn design_models(
    settings: &[(String, Scenario)],
    order: usize,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
    models: ModelSource<'_>,
) -> Result<Vec<hinf::GeneralizedPlant>, DesignError> {
    use rayon::prelude::*;
    settings
        .par_iter()
        .map(|(setting, s)| {
            let fail = |message: String| DesignError::RobustModel {
                key: setting.clone(),
                value: String::new(),
                message,
            };
            let model = models(s, order).map_err(fail)?;
            Ok(build(&model.to_state_space()?)?)
        })
        .collect()
}

/// The generalized plant of `g` for the scenario's interconnection and weights.
pub fn generalized_plant(
    scenario: &Scenario,
    g: &StateSpace,
) -> Result<hinf::GeneralizedPlant, hinf::HinfError> {
    let syn = &scenario.synthesis;
    let wy = syn.w_y.to_ss(g.sample_time)?;
    let wu = syn.w_u.to_ss(g.sample_time)?;
    match syn.interconnection {
        Interconnection::Weighted => weighted(g, &wy, &wu),
        Interconnection::PaperLiteral => paper_literal(g, &wy, &wu),
        Interconnection::Sensitivity => sensitivity(g, &wy, &wu),
    }
}

/// `method = "fixed-order"`: one design model per `robust_over` value (each identified as the
/// scenario configures, at the same model order as the scenario's own), one controller.
#[allow(clippy::too_many_arguments)]
fn design_fixed_order(
    scenario: &Scenario,
    order: usize,
    g: StateSpace,
    plant: hinf::GeneralizedPlant,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
    wy: &StateSpace,
    wu: &StateSpace,
    models: ModelSource<'_>,
) -> Result<DesignReport, DesignError> {
    let syn = &scenario.synthesis;
    let settings = scenario
        .robust_scenarios()
        .map_err(|e| DesignError::RobustModel {
            key: "synthesis.robust_over".into(),
            value: String::new(),
            message: e.to_string(),
        })?;
    let plants = if settings.len() == 1 {
        vec![plant]
    } else {
        design_models(&settings, order, build, models)?
    };
    let orders = vec![order; plants.len()];
    let r = hinf::hinfstruct(&plants, syn.controller_order, &syn.fixed_order)?;
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => r.controller.clone(),
        Interconnection::PaperLiteral => implemented_controller(&r.controller, wy, wu)?,
    };
    let limits = hinf::performance_limits(&g)?;
    let (sensitivity_peak, complementary_peak) = sensitivity_peaks(&g, &controller)?;
    let models = settings
        .iter()
        .zip(&r.plants)
        .zip(&orders)
        .map(|(((setting, _), p), &model_order)| DesignModel {
            setting: setting.clone(),
            model_order,
            closed_loop: *p,
        })
        .collect();
    Ok(DesignReport {
        model_order: order,
        interconnection: syn.interconnection,
        method: syn.method,
        gamma: r.gamma,
        gamma_opt_bracket: (0.0, r.gamma),
        closed_loop_norm: r.gamma,
        iterations: r.iterations,
        preprocessing: r.notes.clone(),
        route: None,
        controller_order: controller.nstates(),
        limits,
        sensitivity_peak,
        complementary_peak,
        fixed_order: Some(FixedOrderReport {
            models,
            winning_start: r.starts[r.winning_start].kind.to_string(),
            starts: r.starts.clone(),
            optimality: r.optimality,
            notes: r.notes,
        }),
        controller,
        model: g,
    })
}

/// The sensitivity `S = (1 − GK)⁻¹` of the loop `u = K y` on `g` (hinf's sign convention, so
/// `S = (1 + L)⁻¹` with the loop gain `L = −GK`): the map from an output disturbance `w`
/// (`y = w + G u`) to `y`; its `A` is the closed loop's.
pub fn loop_sensitivity(g: &StateSpace, k: &StateSpace) -> Result<StateSpace, hinf::HinfError> {
    let n = g.nstates();
    let b = lti::Mat::from_fn(n, 2, |i, j| if j == 1 { g.b[(i, 0)] } else { 0.0 });
    let c = lti::Mat::from_fn(2, n, |_, j| g.c[(0, j)]);
    let d = lti::Mat::from_fn(2, 2, |_, j| if j == 0 { 1.0 } else { g.d[(0, 0)] });
    let p = StateSpace::new(g.a.clone(), b, c, d, g.sample_time)?;
    hinf::GeneralizedPlant::new(p, 1, 1)?.close_loop(k)
}

/// ‖S‖∞ and ‖T‖∞ (`T = 1 − S`) of the loop `u = K y` on `g`; ∞ when the loop is unstable.
pub fn sensitivity_peaks(g: &StateSpace, k: &StateSpace) -> Result<(f64, f64), DesignError> {
    let s = loop_sensitivity(g, k)?;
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
