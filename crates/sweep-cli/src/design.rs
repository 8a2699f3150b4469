//! The synthesis stage (paper §III.A–B, §III.D, §IV.A.2, §IV.B.2): the identified model at the
//! selected order, the frequency weights `W_y`, `W_u`, the generalized plant (interconnection
//! option) and the discrete H∞ controller from `hinf`.

pub use crate::config::{SynthesisConfig, SynthesisMethod};
use crate::identification::IdentificationReport;
use crate::Scenario;
use hinf::interconnect::{
    implemented_controller, paper_literal, sensitivity, weighted, Interconnection,
};
use hinf::Route;
use lti::StateSpace;
use serde::Serialize;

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
    let build = |g: &StateSpace| generalized_plant(scenario, g);
    let plant = build(&g)?;
    if syn.method == SynthesisMethod::FixedOrder {
        return design_fixed_order(scenario, order, g, plant, &build, &wy, &wu);
    }
    let result = hinf::hinfsyn(&plant.sys, 1, 1, &syn.hinfsyn_options())?;
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => result.controller.clone(),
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
        route: Some(result.route),
        controller_order: controller.nstates(),
        fixed_order: None,
        controller,
        model: g,
    })
}

/// The generalized plants of the design models `settings` ([`Scenario::robust_scenarios`]), each
/// identified as its scenario configures, at model order `order`, in parallel.
pub fn design_models(
    settings: &[(String, Scenario)],
    order: usize,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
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
            let id = crate::identification::identify(s).map_err(|e| fail(e.to_string()))?;
            let fit = id
                .sweep
                .fit(order)
                .ok_or_else(|| fail(format!("model order {order} was not identified")))?;
            Ok(build(&fit.model.to_state_space()?)?)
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
fn design_fixed_order(
    scenario: &Scenario,
    order: usize,
    g: StateSpace,
    plant: hinf::GeneralizedPlant,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
    wy: &StateSpace,
    wu: &StateSpace,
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
        design_models(&settings, order, build)?
    };
    let orders = vec![order; plants.len()];
    let r = hinf::hinfstruct(&plants, syn.controller_order, &syn.fixed_order)?;
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => r.controller.clone(),
        Interconnection::PaperLiteral => implemented_controller(&r.controller, wy, wu)?,
    };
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
