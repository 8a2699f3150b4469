//! The structural stage: modal analysis, linear flutter boundary and open-loop simulation of the
//! nonlinear FEM on a scenario (`aeroctl modes`, `aeroctl flutter`, `aeroctl simulate`).

use crate::amplitude::{amplitude_stats, AmplitudeStats};
use crate::controller::RunningController;
use crate::resources::{self, Limits};
use crate::Scenario;
use beam_fem::{FemError, Model, Simulator};
use serde::Serialize;

/// `aeroctl modes`: FE natural frequencies beside the analytic cantilever values.
#[derive(Debug, Clone, Serialize)]
pub struct ModesReport {
    pub elements: usize,
    pub clamp: beam_fem::ClampMethod,
    /// FE natural frequencies, Hz (aero off, undeformed state).
    pub frequencies_hz: Vec<f64>,
    /// Euler–Bernoulli cantilever: f_n = (β_n L)² / (2π L²) · √(D/m), Hz.
    pub analytic_hz: Vec<f64>,
    /// (FE − analytic) / analytic.
    pub relative_error: Vec<f64>,
}

pub fn modes(scenario: &Scenario, count: usize) -> Result<ModesReport, FemError> {
    resources::modes(scenario).check(&Limits::machine())?;
    let mut cfg = scenario.model();
    // Natural frequencies are a structural property: without aerodynamic loading.
    cfg.aero.enabled = false;
    let model = Model::new(&cfg)?;
    let modes = model.modes(count)?;
    let analytic = beam_fem::analytic_cantilever_frequencies(&cfg.beam, modes.frequencies_hz.len());
    let relative_error = modes
        .frequencies_hz
        .iter()
        .zip(&analytic)
        .map(|(f, a)| (f - a) / a)
        .collect();
    Ok(ModesReport {
        elements: cfg.beam.elements,
        clamp: cfg.beam.clamp,
        frequencies_hz: modes.frequencies_hz,
        analytic_hz: analytic,
        relative_error,
    })
}

/// `aeroctl flutter`: the linear flutter boundary on a λ grid `0..=lambda_max`.
pub fn flutter(
    scenario: &Scenario,
    lambda_max: f64,
    points: usize,
) -> Result<beam_fem::FlutterResult, FemError> {
    if !(lambda_max.is_finite() && lambda_max > 0.0) {
        return Err(FemError::InvalidParameter {
            name: "--lambda-max".into(),
            value: lambda_max.to_string(),
            allowed: "a finite number > 0".into(),
        });
    }
    if points < 2 {
        return Err(FemError::InvalidParameter {
            name: "--points".into(),
            value: points.to_string(),
            allowed: "an integer >= 2".into(),
        });
    }
    resources::flutter(scenario, points).check(&Limits::machine())?;
    let lambdas: Vec<f64> = (0..points)
        // The fraction first: λ_max · i could overflow for a huge (finite) λ_max.
        .map(|i| lambda_max * (i as f64 / (points - 1) as f64))
        .collect();
    beam_fem::flutter_analysis(&scenario.model(), &lambdas)
}

/// A sampled-data time series: `y_k = w(x*, k T_s)`, the held control `u_k` and disturbance `w_k`.
#[derive(Debug, Clone, Serialize)]
pub struct TimeSeries {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
}

impl TimeSeries {
    pub fn to_csv(&self) -> String {
        crate::output::csv_columns(&["t", "y", "u", "w"], &[&self.t, &self.y, &self.u, &self.w])
    }
}

/// `aeroctl simulate` result.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    pub samples: usize,
    pub dt: f64,
    /// Whether a controller closed the loop.
    pub closed_loop: bool,
    /// Statistics of y over the last quarter of the record (steady state).
    pub steady_state: AmplitudeStats,
    #[serde(skip)]
    pub series: TimeSeries,
}

/// The held disturbance sample `w_k = scale · amplitude · sin(Ω k)`, N/m (paper §IV.A).
pub fn disturbance_sample(scenario: &Scenario, k: usize) -> f64 {
    let d = &scenario.disturbance;
    d.scale * d.amplitude * (d.omega_per_sample * k as f64).sin()
}

/// Fraction of the record used for the steady-state statistics.
pub const STEADY_STATE_FRACTION: f64 = 0.25;

/// Sampled-data simulation of the nonlinear FEM (paper §III.D): at each sample the tip is
/// measured, the controller (if any) computes `u_k`, and `u_k` and the disturbance `w_k` are held
/// over `[k T_s, (k+1) T_s)`. Without a controller `u_k = 0` (open loop).
pub fn simulate(
    scenario: &Scenario,
    controller: Option<&lti::StateSpace>,
) -> Result<SimulationReport, SimulationError> {
    resources::simulate(scenario, controller.map_or(0, |k| k.nstates()))
        .check(&Limits::machine())?;
    let cfg = scenario.model();
    let dt = cfg.sampling.dt;
    let mut running = controller
        .map(|k| RunningController::new(k.clone(), dt))
        .transpose()?;
    let mut sim = Simulator::new(&cfg)?;
    if scenario.simulation.initial_impulse != 0.0 {
        sim.set_initial_velocity_impulse(scenario.simulation.initial_impulse)?;
    }
    let n = scenario.simulation.samples;
    let mut series = TimeSeries {
        t: Vec::with_capacity(n),
        y: Vec::with_capacity(n),
        u: Vec::with_capacity(n),
        w: Vec::with_capacity(n),
    };
    let mut y = sim.measure();
    for k in 0..n {
        let w = disturbance_sample(scenario, k);
        let u = running.as_mut().map_or(0.0, |c| c.step(y));
        series.t.push(k as f64 * dt);
        series.y.push(y);
        series.u.push(u);
        series.w.push(w);
        y = sim.step(u, w)?;
    }
    let steady_state = amplitude_stats(
        &series.y,
        scenario.disturbance.omega_per_sample,
        STEADY_STATE_FRACTION,
    );
    Ok(SimulationReport {
        samples: n,
        dt,
        closed_loop: controller.is_some(),
        steady_state,
        series,
    })
}

/// Errors of a (closed-loop) simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimulationError {
    #[error(transparent)]
    Fem(#[from] FemError),
    #[error(transparent)]
    Controller(#[from] crate::controller::ControllerError),
    #[error(transparent)]
    Resources(#[from] crate::resources::ResourceError),
}
