//! Designs on generalized-plant files (`aeroctl h2syn`, `aeroctl hinfsyn --objective
//! h2-hinf`, `aeroctl hinfstruct`): read the plant JSON (`hinf::PlantFile`, as `aeroctl
//! hinfsyn --plant` reads it), run the synthesis of [`crate::objective`] or `hinf`, and return
//! the controller with its file metadata and the `--json` report. Each report carries the
//! verified `h2_norm` and `hinf_norm` of the closed loop(s).

use crate::controller::{ControllerFile, ControllerInfo};
use crate::objective::{self, Channels, ClosedLoopNorms, DesignGoal, Objective};
use hinf::HinfError;
use lti::StateSpace;

/// A design on plant files: the controller file and the `--json` report.
pub struct PlantDesign {
    pub file: ControllerFile,
    pub report: serde_json::Value,
    /// One line for the terminal.
    pub summary: String,
}

/// The plant in the JSON text of a plant file; a problem with the file is a
/// [`HinfError::PlantFile`].
pub fn read_plant(text: &str) -> Result<StateSpace, HinfError> {
    hinf::PlantFile::from_json(text)
        .and_then(|f| f.to_state_space())
        .map_err(|e| HinfError::PlantFile {
            reason: e.to_string(),
        })
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn info(gamma: Option<f64>, method: &str, objective: &str, n: ClosedLoopNorms) -> ControllerInfo {
    ControllerInfo {
        gamma,
        method: Some(method.into()),
        interconnection: None,
        objective: Some(objective.into()),
        h2_norm: finite(n.h2_norm),
        hinf_norm: finite(n.hinf_norm),
    }
}

/// `aeroctl h2syn`: the H2-optimal controller of the plant.
pub fn h2syn(plant: &StateSpace, nmeas: usize, ncon: usize) -> Result<PlantDesign, HinfError> {
    let p = hinf::GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    let (r, norms) = objective::h2syn(plant, nmeas, ncon, &Channels::full(p.nz(), p.nw()))?;
    let file = ControllerFile::new(&r.controller, info(None, "riccati", "h2", norms));
    let report = serde_json::json!({
        "controller": file,
        "h2_norm": norms.h2_norm,
        "hinf_norm": norms.hinf_norm,
    });
    let summary = format!(
        "H2-optimal controller, {} states: ||T_zw||_2 = {:.6}, ||T_zw||_inf = {:.6} (verified on the closed loop)",
        r.controller.nstates(),
        norms.h2_norm,
        norms.hinf_norm
    );
    Ok(PlantDesign {
        file,
        report,
        summary,
    })
}

/// `aeroctl hinfsyn --objective h2-hinf`: the controller file, report and summary of the
/// mixed H2/H∞ design `m` ([`objective::h2hinfsyn`] on the whole `w → z` map).
pub fn mixed_design(m: objective::MixedDesign) -> Result<PlantDesign, HinfError> {
    let method = match m.source {
        objective::MixedSource::Lmi => "lmi",
        objective::MixedSource::Central
        | objective::MixedSource::CentralAbove
        | objective::MixedSource::H2Optimal => "riccati",
    };
    let file = ControllerFile::new(
        &m.controller,
        info(Some(m.bound), method, "h2-hinf", m.norms),
    );
    let summary = format!(
        "mixed H2/H-infinity controller ({:?}), {} states: ||T_zw||_2 = {:.6} with ||T_zw||_inf = {:.6} <= {:.6} (gamma_opt in ({:.6}, {:.6}]; central H-infinity controller's ||T_zw||_2 = {})",
        m.source,
        m.controller.nstates(),
        m.norms.h2_norm,
        m.norms.hinf_norm,
        m.bound,
        m.gamma_opt_bracket.0,
        m.gamma_opt_bracket.1,
        m.central
            .map_or("none at this bound".to_string(), |c| format!("{:.6}", c.h2_norm)),
    );
    let mut report = serde_json::to_value(&m).map_err(|e| HinfError::PlantFile {
        reason: e.to_string(),
    })?;
    report["controller"] = serde_json::to_value(&file).unwrap_or_default();
    Ok(PlantDesign {
        file,
        report,
        summary,
    })
}

/// `aeroctl hinfstruct`: one controller of `order` states over all `plants`, minimizing
/// `goal` (see [`objective::fixed_order`]).
pub fn hinfstruct(
    plants: &[StateSpace],
    (nmeas, ncon): (usize, usize),
    order: usize,
    goal: &DesignGoal<'_>,
    opts: &hinf::HinfstructOptions,
) -> Result<PlantDesign, HinfError> {
    let plants = plants
        .iter()
        .map(|s| hinf::GeneralizedPlant::new(s.clone(), nmeas, ncon))
        .collect::<Result<Vec<_>, _>>()?;
    hinfstruct_plants(&plants, order, goal, opts)
}

/// [`hinfstruct`] on plants already partitioned.
pub fn hinfstruct_plants(
    plants: &[hinf::GeneralizedPlant],
    order: usize,
    goal: &DesignGoal<'_>,
    opts: &hinf::HinfstructOptions,
) -> Result<PlantDesign, HinfError> {
    let objective = goal.objective;
    let r = objective::fixed_order(plants, order, goal, opts, &[])?;
    let k = r.controller();
    let norms = plants
        .iter()
        .map(|p| {
            let cl = p.close_loop(k)?;
            objective::closed_loop_norms(&cl, &Channels::full(p.nz(), p.nw()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    // the worst plant of the objective: by H∞ norm (hinf), by H2 norm (h2, h2-hinf)
    let key = |n: &ClosedLoopNorms| match objective {
        Objective::Hinf => n.hinf_norm,
        _ => n.h2_norm,
    };
    let worst = norms
        .iter()
        .copied()
        .max_by(|a, b| key(a).total_cmp(&key(b)))
        .unwrap_or(ClosedLoopNorms {
            h2_norm: f64::NAN,
            hinf_norm: f64::NAN,
        });
    let bound_value = match &r {
        objective::FixedOrderResult::H2(h) => h.bound,
        _ => None,
    };
    let file = ControllerFile::new(
        k,
        info(
            Some(bound_value.unwrap_or(r.gamma())),
            "fixed-order",
            &objective.to_string(),
            worst,
        ),
    );
    let h = r.hinf_design();
    let summary = format!(
        "order-{order} controller over {} plants ({objective}): max ||T_zw||_inf = {:.6}, worst plant's ||T_zw||_2 = {:.6}{}; fixed-order H-infinity search: {} iterations, winning start {}, {}",
        plants.len(),
        r.gamma(),
        worst.h2_norm,
        bound_value.map_or(String::new(), |b| format!(" (bound {b:.6})")),
        h.iterations,
        h.starts[h.winning_start].kind,
        h.status
    );
    let report = serde_json::json!({
        "controller": file,
        "objective": objective,
        "gamma": r.gamma(),
        "bound": bound_value,
        "norms": norms,
        "plants": r.plants(),
        "winning_start": h.winning_start,
        "starts": h.starts,
        "iterations": h.iterations,
        "optimality": h.optimality,
        "status": h.status,
        "converged": h.status.converged(),
        "notes": h.notes,
        "h2": r.h2_report(),
    });
    Ok(PlantDesign {
        file,
        report,
        summary,
    })
}
