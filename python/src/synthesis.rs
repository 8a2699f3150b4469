//! The H2 and mixed H2/H∞ syntheses and the linearized aeroelastic plant, on numpy arrays:
//! each converts, releases the GIL, calls the same `sweep_cli::objective` /
//! `sweep_cli::linearized` function as the CLI and the scenario pipeline, and maps errors.

use crate::convert::{count, json, matrices, state_space, Matrices};
use crate::errors::{self, detached};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use sweep_cli::objective::{self, Channels, HinfBound};

/// A generalized plant `(A, B, C, D, dt)` from Python.
pub type PlantArgs<'py> = (
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    f64,
);

/// The plant and its partition, checked (`nmeas`, `ncon` counts, the partition itself).
fn plant_of(
    plant: &PlantArgs<'_>,
    nmeas: i64,
    ncon: i64,
) -> PyResult<(lti::StateSpace, usize, usize, Channels)> {
    let (a, b, c, d, dt) = plant;
    let sys = state_space(a, b, c, d, *dt)?;
    let nmeas = count("nmeas", nmeas, 1)?;
    let ncon = count("ncon", ncon, 1)?;
    let p = hinf::GeneralizedPlant::new(sys.clone(), nmeas, ncon).map_err(errors::hinf)?;
    let channels = Channels::full(p.nz(), p.nw());
    Ok((sys, nmeas, ncon, channels))
}

/// `sweep_cli::objective::h2syn`: `(summary JSON {h2_norm, hinf_norm}, controller, closed loop)`.
#[pyfunction]
pub fn h2syn<'py>(
    py: Python<'py>,
    plant: PlantArgs<'py>,
    nmeas: i64,
    ncon: i64,
) -> PyResult<(String, Matrices<'py>, Matrices<'py>)> {
    let (sys, nmeas, ncon, channels) = plant_of(&plant, nmeas, ncon)?;
    let (r, norms) = detached(py, || {
        objective::h2syn(&sys, nmeas, ncon, &channels).map_err(errors::hinf)
    })?;
    Ok((
        json(&norms)?,
        matrices(py, &r.controller),
        matrices(py, &r.closed_loop),
    ))
}

/// `sweep_cli::objective::h2hinfsyn` with the bound `gamma` (absolute) or `(1 + relaxation)
/// γ_opt`: `(MixedDesign JSON, controller, closed loop)`.
#[pyfunction]
#[pyo3(signature = (plant, nmeas, ncon, gamma=None, relaxation=None, rel_tol=1e-6))]
pub fn h2hinfsyn<'py>(
    py: Python<'py>,
    plant: PlantArgs<'py>,
    nmeas: i64,
    ncon: i64,
    gamma: Option<f64>,
    relaxation: Option<f64>,
    rel_tol: f64,
) -> PyResult<(String, Matrices<'py>, Matrices<'py>)> {
    let (sys, nmeas, ncon, channels) = plant_of(&plant, nmeas, ncon)?;
    let (bound, name) = match (gamma, relaxation) {
        (Some(g), None) => (HinfBound::Absolute(g), "gamma"),
        (None, Some(d)) => (HinfBound::Relaxation(d), "relaxation"),
        _ => {
            return Err(errors::input(
                "give exactly one of gamma (the H-infinity bound) and relaxation (delta of (1 + delta) gamma_opt)",
            ))
        }
    };
    let opts = hinf::HinfsynOptions {
        rel_tol,
        ..Default::default()
    };
    opts.validate().map_err(errors::hinf)?;
    let m = detached(py, || {
        objective::h2hinfsyn(&sys, nmeas, ncon, bound, name, &channels, &opts).map_err(errors::hinf)
    })?;
    Ok((
        json(&m)?,
        matrices(py, &m.controller),
        matrices(py, &m.closed_loop),
    ))
}

/// `sweep_cli::linearized::linearized_plant`: `(report JSON, (A, B, C, D), dt)`.
#[pyfunction]
#[pyo3(signature = (case, overrides, discrete=true, order=None, disturbance=false))]
pub fn linearize<'py>(
    py: Python<'py>,
    case: &str,
    overrides: Vec<String>,
    discrete: bool,
    order: Option<i64>,
    disturbance: bool,
) -> PyResult<(String, Matrices<'py>, f64)> {
    let sc = sweep_cli::Scenario::load(case, &overrides).map_err(errors::scenario)?;
    let order = order.map(|r| count("order", r, 1)).transpose()?;
    let p = detached(py, || {
        sweep_cli::linearized::linearized_plant(&sc, discrete, order, disturbance)
            .map_err(errors::linearized)
    })?;
    Ok((json(&p)?, matrices(py, &p.sys), p.sys.sample_time.dt()))
}

/// `aeroctl limits --json`: the performance limits of the exact ZOH linearized FEM over
/// `actuators` × `sensors` (m), `sweep_cli::placement::placement_map`.
#[pyfunction]
#[pyo3(signature = (case, overrides, actuators, sensors))]
pub fn limits(
    py: Python<'_>,
    case: &str,
    overrides: Vec<String>,
    actuators: Vec<f64>,
    sensors: Vec<f64>,
) -> PyResult<String> {
    let sc = sweep_cli::Scenario::load(case, &overrides).map_err(errors::scenario)?;
    let map = detached(py, || {
        sweep_cli::placement::placement_map(&sc, &actuators, &sensors).map_err(errors::linearized)
    })?;
    /// The map and every placement ranked as `aeroctl limits` ranks them (`best`).
    #[derive(serde::Serialize)]
    struct Ranked<'a> {
        #[serde(flatten)]
        map: &'a sweep_cli::placement::PlacementMap,
        best: Vec<&'a sweep_cli::placement::Placement>,
    }
    json(&Ranked {
        map: &map,
        best: map.best(map.placements.len()),
    })
}

/// The verified `(h2_norm, hinf_norm)` of a closed loop `(A, B, C, D, dt)` (whole `w → z`).
pub fn norms_of(cl: &lti::StateSpace) -> PyResult<objective::ClosedLoopNorms> {
    objective::closed_loop_norms(cl, &Channels::full(cl.noutputs(), cl.ninputs()))
        .map_err(errors::hinf)
}
