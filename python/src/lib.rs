//! `aeroctl._core`: the native half of the Python package `aeroctl`.
//!
//! Thin bindings over the `sweep_cli` pipeline library (and `sysid`, `hinf` for the
//! array-level entry points): each function converts its arguments, releases the GIL for the
//! computation, delegates, and maps the Rust error to a Python exception with the Rust message.
//! Nested reports cross the boundary as JSON text (the same serde serialization the `aeroctl`
//! CLI prints with `--json`, so the numbers are identical); time series and matrices cross as
//! numpy float64 arrays. The pure-Python package `aeroctl` wraps these functions in the public API.

mod convert;
mod errors;
mod overrides;
mod sweep;
mod synthesis;

use convert::{array1, count, json, matrices, option, state_space, Matrices};
use errors::detached;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use sweep_cli::{
    controller, design as design_stage, gain_schedule, identification, reproduce as repro,
    structural,
};
use sweep_cli::{sweep as sweep_stage, Scenario};

fn load(case: &str, overrides: &[String]) -> PyResult<Scenario> {
    Scenario::load(case, overrides).map_err(errors::scenario)
}

/// The fully resolved scenario as TOML text.
#[pyfunction]
fn scenario_toml(case: &str, overrides: Vec<String>) -> PyResult<String> {
    Ok(load(case, &overrides)?.to_toml())
}

/// The fully resolved scenario as JSON text.
#[pyfunction]
fn scenario_json(case: &str, overrides: Vec<String>) -> PyResult<String> {
    json(&load(case, &overrides)?)
}

/// `aeroctl modes --json`.
#[pyfunction]
#[pyo3(signature = (case, overrides, count=5))]
fn modes(py: Python<'_>, case: &str, overrides: Vec<String>, count: i64) -> PyResult<String> {
    let n = convert::count("count", count, 1)?;
    let sc = load(case, &overrides)?;
    detached(py, || {
        json(&structural::modes(&sc, n).map_err(errors::fem)?)
    })
}

/// `aeroctl flutter --json`.
#[pyfunction]
fn flutter(
    py: Python<'_>,
    case: &str,
    overrides: Vec<String>,
    lambda_max: f64,
    points: i64,
) -> PyResult<String> {
    let points = count("points", points, 2)?;
    let sc = load(case, &overrides)?;
    detached(py, || {
        json(&structural::flutter(&sc, lambda_max, points).map_err(errors::fem)?)
    })
}

type Series<'py> = (
    String,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// `aeroctl simulate --json` plus the series `(t, y, u, w)`; closed loop when a controller
/// `(A, B, C, D, dt)` is given, or the gain schedule of a schedule file (`aeroctl schedule
/// --out`, read by the same reader as `aeroctl simulate --controller`).
#[pyfunction]
#[allow(clippy::type_complexity)]
#[pyo3(signature = (case, overrides, controller=None, schedule=None))]
fn simulate<'py>(
    py: Python<'py>,
    case: &str,
    overrides: Vec<String>,
    controller: Option<(
        PyReadonlyArray2<'py, f64>,
        PyReadonlyArray2<'py, f64>,
        PyReadonlyArray2<'py, f64>,
        PyReadonlyArray2<'py, f64>,
        f64,
    )>,
    schedule: Option<std::path::PathBuf>,
) -> PyResult<Series<'py>> {
    if controller.is_some() && schedule.is_some() {
        return Err(errors::input(
            "simulate: give controller or schedule, not both",
        ));
    }
    let sc = load(case, &overrides)?;
    let k = controller
        .map(|(a, b, c, d, dt)| state_space(&a, &b, &c, &d, dt))
        .transpose()?;
    let schedule = schedule
        .map(|path| gain_schedule::Schedule::read(&path).map_err(errors::input))
        .transpose()?;
    let (report, text) = detached(py, || {
        let feedback = match (&k, &schedule) {
            (Some(k), _) => structural::Feedback::Controller(k),
            (None, Some(s)) => structural::Feedback::Schedule(s),
            (None, None) => structural::Feedback::Open,
        };
        let r = structural::simulate_with(&sc, feedback).map_err(errors::simulation)?;
        let text = json(&r)?;
        Ok((r, text))
    })?;
    let s = report.series;
    Ok((
        text,
        array1(py, s.t),
        array1(py, s.y),
        array1(py, s.u),
        array1(py, s.w),
    ))
}

/// `aeroctl identify --json` plus the estimation and validation records `(u, y)` and `dt`.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn identify<'py>(
    py: Python<'py>,
    case: &str,
    overrides: Vec<String>,
) -> PyResult<(
    String,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
)> {
    let sc = load(case, &overrides)?;
    let (r, text) = detached(py, || {
        let r = identification::identify(&sc).map_err(errors::identification)?;
        let text = json(&r)?;
        Ok((r, text))
    })?;
    Ok((
        text,
        array1(py, r.estimation.u),
        array1(py, r.estimation.y),
        array1(py, r.validation.u),
        array1(py, r.validation.y),
        r.estimation.dt,
    ))
}

/// `aeroctl design --json`: `(design report JSON, controller (A, B, C, D), dt, model (A, B, C, D),
/// generalized plant (A, B, C, D))`;
/// with `identification` (the JSON of a saved identification) the experiment is not rerun.
#[pyfunction]
#[pyo3(signature = (case, overrides, identification = None))]
fn design<'py>(
    py: Python<'py>,
    case: &str,
    overrides: Vec<String>,
    identification: Option<String>,
) -> PyResult<(String, Matrices<'py>, f64, Matrices<'py>, Matrices<'py>)> {
    let sc = load(case, &overrides)?;
    let linearized = sc.identification.method == sweep_cli::config::DesignModelMethod::Linearized;
    if linearized && identification.is_some() {
        return Err(errors::input(
            "identification cannot be given with identification.method = linearized (the design model is the linearized FEM)",
        ));
    }
    let (r, text) = detached(py, || {
        // the CLI's two paths (`aeroctl design`): the linearized FEM, or an identification
        let r = if linearized {
            design_stage::design_linearized(&sc)
                .map_err(errors::design)?
                .1
        } else {
            let id = match &identification {
                Some(text) => identification::parse_report(text, "identification", &sc),
                None => identification::identify(&sc),
            }
            .map_err(errors::identification)?;
            design_stage::design(&sc, &id).map_err(errors::design)?
        };
        let text = json(&r)?;
        Ok((r, text))
    })?;
    Ok((
        text,
        matrices(py, &r.controller),
        r.controller.sample_time.dt(),
        matrices(py, &r.model),
        matrices(py, &r.plant),
    ))
}

/// `hinf::hinfsyn` on a plant `(A, B, C, D, dt)`: `(summary JSON, controller, closed loop)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (a, b, c, d, dt, nmeas, ncon, method="riccati", rel_tol=1e-6, design_margin=0.0, regularization="auto"))]
fn hinfsyn<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    dt: f64,
    nmeas: i64,
    ncon: i64,
    method: &str,
    rel_tol: f64,
    design_margin: f64,
    regularization: &str,
) -> PyResult<(String, Matrices<'py>, Matrices<'py>)> {
    let plant = state_space(&a, &b, &c, &d, dt)?;
    let nmeas = count("nmeas", nmeas, 1)?;
    let ncon = count("ncon", ncon, 1)?;
    let opts = hinf::HinfsynOptions {
        method: option("method", method, "riccati or lmi")?,
        regularization: regularization
            .parse()
            .map_err(|e: hinf::HinfError| errors::input(e.to_string()))?,
        rel_tol,
        design_margin,
        ..Default::default()
    };
    let (r, norms) = detached(py, || {
        let r = hinf::hinfsyn(&plant, nmeas, ncon, &opts).map_err(errors::hinf)?;
        let norms = synthesis::norms_of(&r.closed_loop)?;
        Ok((r, norms))
    })?;
    let summary = serde_json::json!({
        "h2_norm": norms.h2_norm,
        "hinf_norm": norms.hinf_norm,
        "conditioning": r.conditioning,
        "gamma": r.gamma,
        "gamma_opt_bracket": r.gamma_bracket,
        "closed_loop_norm": r.closed_loop_norm,
        "iterations": r.iterations,
        "method": r.method,
        "preprocessing": r.preprocessing,
        "route": r.route,
        "gamma_unregularized": r.gamma_unregularized,
        "gamma_lower_bound": r.gamma_lower_bound,
        "stability_margin": r.stability_margin,
    });
    Ok((
        json(&summary)?,
        matrices(py, &r.controller),
        matrices(py, &r.closed_loop),
    ))
}

/// Read a controller file (`aeroctl design --out`): the matrices, `dt` and the metadata
/// (`gamma`, `method`, `interconnection`, `objective`, `h2_norm`, `hinf_norm` as JSON), by the
/// same reader as `aeroctl simulate --controller`.
#[pyfunction]
fn controller_read<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<(Matrices<'py>, f64, String)> {
    let (k, info) = controller::read(&path).map_err(errors::input)?;
    Ok((matrices(py, &k), k.dt(), json(&info)?))
}

/// Write a controller file (the layout `aeroctl design --out` writes).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (path, a, b, c, d, dt, gamma=None, method=None, interconnection=None, objective=None, h2_norm=None, hinf_norm=None))]
fn controller_write<'py>(
    path: std::path::PathBuf,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    dt: f64,
    gamma: Option<f64>,
    method: Option<String>,
    interconnection: Option<String>,
    objective: Option<String>,
    h2_norm: Option<f64>,
    hinf_norm: Option<f64>,
) -> PyResult<()> {
    let k = state_space(&a, &b, &c, &d, dt)?;
    let info = controller::ControllerInfo {
        gamma,
        method,
        interconnection,
        objective,
        h2_norm,
        hinf_norm,
    };
    controller::write(&path, &k, info).map_err(errors::input)
}

/// `aeroctl arx --json` on arrays: the ARX order sweep `min_order..=max_order` and the selection.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (u, y, dt, min_order, max_order, validation=None, select="paper"))]
fn arx<'py>(
    py: Python<'py>,
    u: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
    dt: f64,
    min_order: i64,
    max_order: i64,
    validation: Option<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    select: &str,
) -> PyResult<String> {
    let min_order = count("min order", min_order, 1)?;
    let max_order = count("max order", max_order, 1)?;
    let rule: sysid::OrderSelection = option(
        "select",
        select,
        "paper, min-one-step, min-validation or aic",
    )?;
    let est = sysid::IoData::new(convert::vec(&u), convert::vec(&y), dt).map_err(errors::sysid)?;
    let val = validation
        .map(|(vu, vy)| sysid::IoData::new(convert::vec(&vu), convert::vec(&vy), dt))
        .transpose()
        .map_err(errors::sysid)?;
    let options = sysid::SweepOptions {
        min_order,
        max_order,
        ..Default::default()
    };
    detached(py, || {
        let result = sysid::sweep(&est, val.as_ref(), &options).map_err(errors::sysid)?;
        let selection = sysid::select_order(&result, rule).map_err(errors::sysid)?;
        json(&serde_json::json!({ "sweep": result, "selection": selection }))
    })
}

/// `aeroctl reproduce --out DIR`: runs the case(s), writes the folder, returns `results.json`'s text.
#[pyfunction]
fn reproduce(
    py: Python<'_>,
    case: &str,
    overrides: Vec<String>,
    out_dir: std::path::PathBuf,
) -> PyResult<String> {
    let which: repro::Case = case.parse().map_err(errors::scenario)?;
    detached(py, || {
        let r = repro::reproduce(which, &overrides).map_err(errors::scenario)?;
        // The error names the file that could not be written.
        repro::write(&r, &out_dir)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
        json(&r)
    })
}

/// `aeroctl sweep`: runs (or resumes) the grid into the JSON-lines file `out` on `jobs` rayon
/// threads; returns `(cases run now, cases skipped, repair note or None)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (case, overrides, grid, stage, jobs, max_cases, out, yes=false))]
fn sweep_rayon(
    py: Python<'_>,
    case: &str,
    overrides: Vec<String>,
    grid: Vec<String>,
    stage: &str,
    jobs: i64,
    max_cases: i64,
    out: std::path::PathBuf,
    yes: bool,
) -> PyResult<(usize, usize, Option<String>)> {
    let opts_stage: sweep_stage::Stage = option("stage", stage, "simulate, identify or pipeline")?;
    let jobs = count("jobs", jobs, 1)?;
    let max_cases = count("max_cases", max_cases, 1)?;
    detached(py, || {
        let opts = sweep_stage::SweepOptions {
            case,
            overrides: &overrides,
            grid: &grid,
            stage: opts_stage,
            jobs,
            max_cases,
            yes,
            progress: false,
            limit: None,
        };
        let s = sweep_stage::run_sweep(&opts, &out).map_err(errors::sweep)?;
        Ok((s.ran, s.skipped, s.resume.repair_note(&out)))
    })
}

/// One plant `(A, B, C, D)` as numpy arrays.
type PlantArrays<'py> = (
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
);

/// `hinf::hinfstruct` on plants `[(A, B, C, D), …]` sharing `dt`, `nmeas`, `ncon`:
/// `(summary JSON, controller)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (plants, dt, nmeas, ncon, order, random_starts=5, seed=0, reduced_starts=true, max_iterations=1000, objective="hinf", gamma=None, relaxation=None))]
fn hinfstruct<'py>(
    py: Python<'py>,
    plants: Vec<PlantArrays<'py>>,
    dt: f64,
    nmeas: i64,
    ncon: i64,
    order: i64,
    random_starts: i64,
    seed: u64,
    reduced_starts: bool,
    max_iterations: i64,
    objective: &str,
    gamma: Option<f64>,
    relaxation: Option<f64>,
) -> PyResult<(String, Matrices<'py>)> {
    let objective: sweep_cli::objective::Objective = objective
        .parse()
        .map_err(|e: String| errors::input(format!("objective = {e}")))?;
    let goal = sweep_cli::objective::DesignGoal::from_options(
        objective,
        gamma,
        relaxation,
        ("gamma", "relaxation"),
    )
    .map_err(errors::input)?;
    let nmeas = count("nmeas", nmeas, 1)?;
    let ncon = count("ncon", ncon, 1)?;
    let order = count("order", order, 0)?;
    let plants = plants
        .iter()
        .map(|(a, b, c, d)| {
            let sys = state_space(a, b, c, d, dt)?;
            hinf::GeneralizedPlant::new(sys, nmeas, ncon).map_err(errors::hinf)
        })
        .collect::<PyResult<Vec<_>>>()?;
    let opts = hinf::HinfstructOptions {
        random_starts: count("random_starts", random_starts, 0)?,
        seed,
        reduced_starts,
        max_iterations: count("max_iterations", max_iterations, 1)?,
        ..Default::default()
    };
    let d = detached(py, || {
        sweep_cli::plant_design::hinfstruct_plants(&plants, order, &goal, &opts)
            .map_err(errors::hinf)
    })?;
    let k = d.file.to_state_space().map_err(errors::input)?;
    Ok((json(&d.report)?, matrices(py, &k)))
}

/// Panics on purpose, so that the tests can check a Rust panic arrives as `InternalError`.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    detached(py, || -> PyResult<()> {
        panic!("deliberate panic from aeroctl._core._panic_for_tests")
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // small dense problems: faer's products on the calling thread, for speed (the results do not
    // depend on it; see `lti::sequential_dense_kernels`)
    lti::sequential_dense_kernels();
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(flutter, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(hinfsyn, m)?)?;
    m.add_function(wrap_pyfunction!(controller_read, m)?)?;
    m.add_function(wrap_pyfunction!(controller_write, m)?)?;
    m.add_function(wrap_pyfunction!(hinfstruct, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::h2syn, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::h2hinfsyn, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::linearize, m)?)?;
    m.add_function(wrap_pyfunction!(synthesis::limits, m)?)?;
    m.add_function(wrap_pyfunction!(arx, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_rayon, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::run_case, m)?)?;
    m.add_function(wrap_pyfunction!(overrides::override_spec, m)?)?;
    m.add_function(wrap_pyfunction!(overrides::grid_spec, m)?)?;
    m.add_class::<sweep::PySweepPlan>()?;
    m.add_class::<sweep::PySweepFile>()?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
