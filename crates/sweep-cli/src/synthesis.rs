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
use crate::objective::{Channels, ClosedLoopNorms, MixedDesign, Objective};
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
    /// `synthesis.objective`.
    pub objective: Objective,
    /// γ the controller was built at: `(1 + δ) γ_opt` (`hinf`), the H∞ bound (`h2-hinf`),
    /// its own ‖T_zw‖∞ (`h2`, fixed order).
    pub gamma: f64,
    /// `(lo, hi]` bracket of γ_opt from the bisection.
    pub gamma_opt_bracket: (f64, f64),
    /// ‖T_zw‖∞ of the weighted closed loop with the designed controller.
    pub closed_loop_norm: f64,
    /// Verified ‖T_zw‖₂ of the H2 channel (the weighted closed loop, or the H2 channel's own
    /// weights `synthesis.h2_w_y`/`h2_w_u`) with the designed controller, whatever the
    /// objective; the paper's H2 cost is its square.
    pub h2_norm: f64,
    /// Verified ‖T_zw‖∞ of the weighted closed loop, recomputed from it (`lti::hinf_norm`).
    pub hinf_norm: f64,
    /// The mixed design's evidence (`objective = "h2-hinf"`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mixed: Option<MixedDesign>,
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
    /// The generalized plant the controller was synthesized on (`[w; u] → [z; y]`, one
    /// measurement, one control; with own H2 weights and `h2-hinf`, `z = [z∞; z₂]`).
    #[serde(skip)]
    pub plant: StateSpace,
}

impl DesignReport {
    /// The metadata of the controller file: how it was designed and its verified norms.
    pub fn controller_info(&self) -> crate::controller::ControllerInfo {
        let name = |v: serde_json::Result<serde_json::Value>| {
            v.ok().and_then(|v| v.as_str().map(str::to_string))
        };
        let finite = |x: f64| x.is_finite().then_some(x);
        crate::controller::ControllerInfo {
            gamma: Some(self.gamma),
            method: name(serde_json::to_value(self.method)),
            interconnection: name(serde_json::to_value(self.interconnection)),
            objective: Some(self.objective.to_string()),
            h2_norm: finite(self.h2_norm),
            hinf_norm: finite(self.hinf_norm),
        }
    }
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

/// What `hinf::hinfstruct` reported (and `hinf::h2struct`, for the H2 objectives).
#[derive(Debug, Clone, Serialize)]
pub struct FixedOrderReport {
    pub models: Vec<DesignModel>,
    pub winning_start: String,
    pub starts: Vec<hinf::fixed_order::StartReport>,
    pub optimality: f64,
    /// How the winner's optimization stopped, and whether that is convergence.
    pub status: hinf::StopStatus,
    pub converged: bool,
    pub notes: Vec<String>,
    /// The H2 search (`objective = "h2"`, `"h2-hinf"`: `hinf::h2struct`, started from the
    /// fixed-order H∞ design the fields above describe).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h2: Option<serde_json::Value>,
}

/// Design on the model-based path (`identification.method = "linearized"`): the reduced
/// linearized FEM; returns the model's reduction report beside the design. `models` gives
/// the design models of `synthesis.robust_over` (fixed-order method only).
pub fn design_linearized(
    scenario: &Scenario,
    models: ModelSource<'_>,
) -> Result<(crate::linearized::LinearizedModel, DesignReport), DesignError> {
    design_linearized_from(scenario, models, &[])
}

/// [`design_linearized`] with extra starting controllers `given` for the fixed-order search
/// (`hinf::hinfstruct_from`: tried before the built-in starts; objective `hinf` only, the H2
/// searches start from their own fixed-order H∞ design). The envelope's refinement
/// ([`crate::envelope_design`]) warm-starts each round from the previous round's controller.
pub fn design_linearized_from(
    scenario: &Scenario,
    models: ModelSource<'_>,
    given: &[StateSpace],
) -> Result<(crate::linearized::LinearizedModel, DesignReport), DesignError> {
    let m = crate::linearized::linearized_model(scenario)?;
    let d = design_for_model_from(scenario, m.model.clone(), m.order, models, given)?;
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
    design_for_model_from(scenario, g, order, models, &[])
}

/// [`design_for_model`] with the fixed-order search's extra starts `given`
/// ([`design_linearized_from`]).
fn design_for_model_from(
    scenario: &Scenario,
    g: StateSpace,
    order: usize,
    models: ModelSource<'_>,
    given: &[StateSpace],
) -> Result<DesignReport, DesignError> {
    let syn = &scenario.synthesis;
    let wy = syn.w_y.to_ss(g.sample_time)?;
    let wu = syn.w_u.to_ss(g.sample_time)?;
    let build = |g: &StateSpace| generalized_plant(scenario, g);
    let plant = build(&g)?;
    if syn.method == SynthesisMethod::FixedOrder {
        let weights = (&wy, &wu);
        return design_fixed_order(scenario, order, g, plant, &build, weights, models, given);
    }
    let h2_plant = h2_generalized_plant(scenario, &g)?;
    let s = synthesize(scenario, &plant, h2_plant.as_ref(), g.nstates())?;
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => s.controller.clone(),
        Interconnection::PaperLiteral => implemented_controller(&s.controller, &wy, &wu)?,
    };
    let norms = verified_norms(&plant, h2_plant.as_ref(), &s.controller)?;
    let limits = hinf::performance_limits(&g)?;
    let (sensitivity_peak, complementary_peak) = sensitivity_peaks(&g, &controller)?;
    Ok(DesignReport {
        model_order: order,
        interconnection: syn.interconnection,
        method: syn.method,
        objective: syn.objective,
        gamma: s.gamma,
        gamma_opt_bracket: s.gamma_opt_bracket,
        closed_loop_norm: s.closed_loop_norm,
        h2_norm: norms.h2_norm,
        hinf_norm: norms.hinf_norm,
        mixed: s.mixed,
        iterations: s.iterations,
        preprocessing: s.preprocessing,
        route: s.route,
        controller_order: controller.nstates(),
        limits,
        sensitivity_peak,
        complementary_peak,
        fixed_order: None,
        controller,
        model: g,
        plant: s.plant,
    })
}

/// A full-order design by the scenario's objective, before the controller is implemented.
struct Synthesized {
    plant: StateSpace,
    controller: StateSpace,
    gamma: f64,
    gamma_opt_bracket: (f64, f64),
    closed_loop_norm: f64,
    iterations: usize,
    preprocessing: Vec<String>,
    route: Option<Route>,
    mixed: Option<MixedDesign>,
}

/// `synthesis.objective` on the H∞ plant `plant` (and the H2 channel's own plant `h2_plant`,
/// when the H2 weights differ).
fn synthesize(
    scenario: &Scenario,
    plant: &hinf::GeneralizedPlant,
    h2_plant: Option<&hinf::GeneralizedPlant>,
    model_states: usize,
) -> Result<Synthesized, DesignError> {
    let syn = &scenario.synthesis;
    match syn.objective {
        Objective::Hinf => {
            let r = hinf::hinfsyn(&plant.sys, 1, 1, &syn.hinfsyn_options())?;
            Ok(Synthesized {
                plant: plant.sys.clone(),
                controller: r.controller,
                gamma: r.gamma,
                gamma_opt_bracket: r.gamma_bracket,
                closed_loop_norm: r.closed_loop_norm,
                iterations: r.iterations,
                preprocessing: r.preprocessing,
                route: Some(r.route),
                mixed: None,
            })
        }
        Objective::H2 => {
            let p2 = h2_plant.unwrap_or(plant);
            let r = hinf::h2syn(&p2.sys, 1, 1)?;
            let hinf = crate::objective::closed_loop_norms(
                &plant.close_loop(&r.controller)?,
                &Channels::full(plant.nz(), plant.nw()),
            )?
            .hinf_norm;
            Ok(Synthesized {
                plant: p2.sys.clone(),
                controller: r.controller,
                // any stabilizing controller bounds γ_opt from above
                gamma: hinf,
                gamma_opt_bracket: (0.0, hinf),
                closed_loop_norm: hinf,
                iterations: 0,
                preprocessing: Vec::new(),
                route: None,
                mixed: None,
            })
        }
        Objective::H2Hinf => {
            let (sys, channels) = match h2_plant {
                Some(p2) => stack_h2_channel(plant, p2, model_states)?,
                None => (plant.sys.clone(), Channels::full(plant.nz(), plant.nw())),
            };
            let (bound, name) = syn.hinf_bound_spec();
            let mut opts = syn.hinfsyn_options();
            opts.method = hinf::Method::Riccati;
            let m = crate::objective::h2hinfsyn(&sys, 1, 1, bound, name, &channels, &opts)?;
            Ok(Synthesized {
                plant: sys,
                controller: m.controller.clone(),
                gamma: m.bound,
                gamma_opt_bracket: m.gamma_opt_bracket,
                closed_loop_norm: m.norms.hinf_norm,
                iterations: 0,
                preprocessing: Vec::new(),
                route: None,
                mixed: Some(m),
            })
        }
    }
}

/// The H2 channel's own generalized plant (`synthesis.h2_w_y`/`h2_w_u`), `None` when both
/// weights are the H∞ channel's.
pub fn h2_generalized_plant(
    scenario: &Scenario,
    g: &StateSpace,
) -> Result<Option<hinf::GeneralizedPlant>, hinf::HinfError> {
    let syn = &scenario.synthesis;
    if syn.h2_w_y.is_none() && syn.h2_w_u.is_none() {
        return Ok(None);
    }
    let wy = syn
        .h2_w_y
        .as_ref()
        .unwrap_or(&syn.w_y)
        .to_ss(g.sample_time)?;
    let wu = syn
        .h2_w_u
        .as_ref()
        .unwrap_or(&syn.w_u)
        .to_ss(g.sample_time)?;
    match syn.interconnection {
        Interconnection::Sensitivity => sensitivity(g, &wy, &wu).map(Some),
        // paper-literal is refused at validation (the weights are inside the loop there)
        _ => weighted(g, &wy, &wu).map(Some),
    }
}

/// The verified ‖T_zw‖₂ (of the H2 channel's plant) and ‖T_zw‖∞ (of the H∞ plant) of the
/// synthesized controller `k` (before any implementation of `paper-literal`'s weights).
pub fn verified_norms(
    plant: &hinf::GeneralizedPlant,
    h2_plant: Option<&hinf::GeneralizedPlant>,
    k: &StateSpace,
) -> Result<ClosedLoopNorms, hinf::HinfError> {
    let full = |p: &hinf::GeneralizedPlant| {
        crate::objective::closed_loop_norms(&p.close_loop(k)?, &Channels::full(p.nz(), p.nw()))
    };
    let n = full(plant)?;
    let h2_norm = match h2_plant {
        Some(p2) => full(p2)?.h2_norm,
        None => n.h2_norm,
    };
    Ok(ClosedLoopNorms {
        h2_norm,
        hinf_norm: n.hinf_norm,
    })
}

/// Whether the first `ng` states of `p` and `p2` are one subsystem: the same rows of `A`
/// and `B` on them, not driven by the later states, and the same measurement `y` of them alone.
fn shares_leading_states(
    p: &hinf::GeneralizedPlant,
    p2: &hinf::GeneralizedPlant,
    ng: usize,
) -> bool {
    let (s1, s2) = (&p.sys, &p2.sys);
    let entry = |m: &lti::Mat<f64>, r: usize, j: usize| if j < m.ncols() { m[(r, j)] } else { 0.0 };
    let rows_agree = |m1: &lti::Mat<f64>, m2: &lti::Mat<f64>, r1: usize, r2: usize| {
        (0..m1.ncols().max(m2.ncols())).all(|j| {
            let (v1, v2) = (entry(m1, r1, j), entry(m2, r2, j));
            if j < ng {
                v1 == v2
            } else {
                v1 == 0.0 && v2 == 0.0
            }
        })
    };
    let same_io = s1.ninputs() == s2.ninputs() && p.nmeas == p2.nmeas && p.ncon == p2.ncon;
    let states = ng <= s1.nstates().min(s2.nstates())
        && (0..ng).all(|i| {
            rows_agree(&s1.a, &s2.a, i, i)
                && (0..s1.ninputs()).all(|j| s1.b[(i, j)] == s2.b[(i, j)])
        });
    let measured = (0..p.nmeas).all(|k| {
        let (r1, r2) = (p.nz() + k, p2.nz() + k);
        rows_agree(&s1.c, &s2.c, r1, r2)
            && (0..s1.ninputs()).all(|j| s1.d[(r1, j)] == s2.d[(r2, j)])
    });
    same_io && states && measured
}

/// One plant with both channels, `[w; u] → [z∞; z₂; y]`, from the H∞ plant `p` and the H2
/// plant `p2` (both `weighted_loop` plants of one `G`, so their first `n_G` states, `y` and
/// the `G` rows of `A`, `B` coincide; the weight states of `p2` are appended). Returns the
/// plant and its channels.
fn stack_h2_channel(
    p: &hinf::GeneralizedPlant,
    p2: &hinf::GeneralizedPlant,
    ng: usize,
) -> Result<(StateSpace, Channels), hinf::HinfError> {
    let (s1, s2) = (&p.sys, &p2.sys);
    let (n1, n2) = (s1.nstates(), s2.nstates());
    if !shares_leading_states(p, p2, ng) {
        return Err(hinf::HinfError::Partition {
            reason: format!(
                "the H2 channel's plant does not share the first {ng} states (the model's) with the H-infinity plant"
            ),
        });
    }
    let (nz1, nz2, ny) = (p.nz(), p2.nz(), p.nmeas);
    let n = n1 + n2 - ng;
    // combined state j as a state of p (first n1) or of p2 (shared, then its own)
    let in1 = |j: usize| (j < n1).then_some(j);
    let in2 = |j: usize| {
        if j < ng {
            Some(j)
        } else if j >= n1 {
            Some(ng + j - n1)
        } else {
            None
        }
    };
    let pick = |m: &lti::Mat<f64>, r: usize, c: Option<usize>| c.map_or(0.0, |c| m[(r, c)]);
    let a = lti::Mat::from_fn(n, n, |i, j| {
        if i < n1 {
            pick(&s1.a, i, in1(j))
        } else {
            pick(&s2.a, ng + i - n1, in2(j))
        }
    });
    let b = lti::Mat::from_fn(n, s1.ninputs(), |i, j| {
        if i < n1 {
            s1.b[(i, j)]
        } else {
            s2.b[(ng + i - n1, j)]
        }
    });
    let nout = nz1 + nz2 + ny;
    let row = |i: usize| {
        if i < nz1 {
            (true, i)
        } else if i < nz1 + nz2 {
            (false, i - nz1)
        } else {
            (true, i - nz2)
        }
    };
    let c = lti::Mat::from_fn(nout, n, |i, j| match row(i) {
        (true, r) => pick(&s1.c, r, in1(j)),
        (false, r) => pick(&s2.c, r, in2(j)),
    });
    let d = lti::Mat::from_fn(nout, s1.ninputs(), |i, j| match row(i) {
        (true, r) => s1.d[(r, j)],
        (false, r) => s2.d[(r, j)],
    });
    let sys = StateSpace::new(a, b, c, d, s1.sample_time)?;
    let channels = Channels {
        hinf_z: (0..nz1).collect(),
        hinf_w: (0..p.nw()).collect(),
        h2_z: (nz1..nz1 + nz2).collect(),
        h2_w: (0..p.nw()).collect(),
    };
    Ok((sys, channels))
}

/// The generalized plants of the design models `settings` ([`Scenario::robust_scenarios`]), each
/// built as its scenario's `identification.method` says, in parallel: `arx`, from `models`
/// (identified as its scenario configures) at model order `order`; `linearized`, the reduced
/// exact-ZOH linearized FEM at that setting's condition ([`crate::linearized::linearized_model`],
/// at `synthesis.order` or the Hankel tolerance, so the orders may differ between settings).
pub fn design_models(
    settings: &[(String, Scenario)],
    order: usize,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
    models: ModelSource<'_>,
) -> Result<Vec<hinf::GeneralizedPlant>, DesignError> {
    Ok(design_models_with_orders(settings, order, build, models)?
        .into_iter()
        .map(|(p, _)| p)
        .collect())
}

/// [`design_models`] with each design model's order beside its generalized plant.
fn design_models_with_orders(
    settings: &[(String, Scenario)],
    order: usize,
    build: &(dyn Fn(&StateSpace) -> Result<hinf::GeneralizedPlant, hinf::HinfError> + Sync),
    models: ModelSource<'_>,
) -> Result<Vec<(hinf::GeneralizedPlant, usize)>, DesignError> {
    use rayon::prelude::*;
    settings
        .par_iter()
        .map(|(setting, s)| {
            // `setting` is "key = value" (Scenario::robust_scenarios)
            let (key, value) = setting.split_once(" = ").unwrap_or((setting, ""));
            let fail = |message: String| DesignError::RobustModel {
                key: key.to_string(),
                value: value.to_string(),
                message,
            };
            let g = match s.identification.method {
                crate::config::DesignModelMethod::Linearized => {
                    crate::linearized::linearized_model(s)
                        .map_err(|e| fail(e.to_string()))?
                        .model
                }
                crate::config::DesignModelMethod::Arx => {
                    models(s, order).map_err(fail)?.to_state_space()?
                }
            };
            let n = g.nstates();
            Ok((build(&g)?, n))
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
    (wy, wu): (&StateSpace, &StateSpace),
    models: ModelSource<'_>,
    given: &[StateSpace],
) -> Result<DesignReport, DesignError> {
    let syn = &scenario.synthesis;
    let settings = scenario
        .robust_scenarios()
        .map_err(|e| DesignError::RobustModel {
            key: "synthesis.robust_over".into(),
            value: String::new(),
            message: e.to_string(),
        })?;
    let own_plant = plant.clone();
    let (plants, orders): (Vec<_>, Vec<_>) = if settings.len() == 1 {
        (vec![plant], vec![order])
    } else {
        design_models_with_orders(&settings, order, build, models)?
            .into_iter()
            .unzip()
    };
    let (bound, bound_name) = syn.hinf_bound_spec();
    let goal = crate::objective::DesignGoal {
        objective: syn.objective,
        bound,
        bound_name,
    };
    let fixed = crate::objective::fixed_order(
        &plants,
        syn.controller_order,
        &goal,
        &syn.fixed_order,
        given,
    )?;
    let synthesized = fixed.controller().clone();
    let controller = match syn.interconnection {
        Interconnection::Weighted | Interconnection::Sensitivity => synthesized.clone(),
        Interconnection::PaperLiteral => implemented_controller(&synthesized, wy, wu)?,
    };
    let norms = verified_norms(&own_plant, None, &synthesized)?;
    let gamma = match &fixed {
        crate::objective::FixedOrderResult::H2(h) => h.bound.unwrap_or(h.gamma),
        _ => fixed.gamma(),
    };
    let r = fixed.hinf_design();
    let limits = hinf::performance_limits(&g)?;
    let (sensitivity_peak, complementary_peak) = sensitivity_peaks(&g, &controller)?;
    let models = settings
        .iter()
        .zip(&fixed.plants())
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
        objective: syn.objective,
        gamma,
        gamma_opt_bracket: (0.0, r.gamma),
        closed_loop_norm: fixed.gamma(),
        h2_norm: norms.h2_norm,
        hinf_norm: norms.hinf_norm,
        mixed: None,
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
            converged: r.status.converged(),
            status: r.status.clone(),
            notes: r.notes.clone(),
            h2: fixed.h2_report(),
        }),
        controller,
        model: g,
        plant: own_plant.sys,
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
