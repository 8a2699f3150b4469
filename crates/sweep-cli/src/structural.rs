//! The structural stage: modal analysis, linear flutter boundary and open-loop simulation of the
//! nonlinear FEM on a scenario (`aeroctl modes`, `aeroctl flutter`, `aeroctl simulate`).

use crate::amplitude::{amplitude_stats, AmplitudeStats};
use crate::controller::RunningController;
use crate::gain_schedule::{Schedule, ScheduledController};
use crate::resources::{self, Limits};
use crate::Scenario;
use beam_fem::{FemError, Model, Simulator};
use serde::Serialize;
use std::fmt;

/// `aeroctl modes`: FE natural frequencies beside the analytic values of `beam.boundary`.
#[derive(Debug, Clone, Serialize)]
pub struct ModesReport {
    pub elements: usize,
    pub clamp: beam_fem::ClampMethod,
    /// FE natural frequencies, Hz (aero off, undeformed state).
    pub frequencies_hz: Vec<f64>,
    /// Euler–Bernoulli beam of `beam.boundary`: f_n = (β_n L)² / (2π L²) · √(D/m), Hz.
    pub analytic_hz: Vec<f64>,
    /// (FE − analytic) / analytic.
    pub relative_error: Vec<f64>,
}

/// The table of `aeroctl modes`.
impl fmt::Display for ModesReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "natural frequencies ({} elements, clamp {:?})",
            self.elements, self.clamp
        )?;
        writeln!(
            f,
            "{:>4} {:>14} {:>14} {:>12}",
            "mode", "FE [Hz]", "analytic [Hz]", "rel. error"
        )?;
        for (i, fe) in self.frequencies_hz.iter().enumerate() {
            writeln!(
                f,
                "{:>4} {:>14.6} {:>14.6} {:>12.3e}",
                i + 1,
                fe,
                self.analytic_hz[i],
                self.relative_error[i]
            )?;
        }
        Ok(())
    }
}

pub fn modes(scenario: &Scenario, count: usize) -> Result<ModesReport, FemError> {
    resources::modes(scenario).check(&Limits::machine())?;
    let mut cfg = scenario.model();
    // Natural frequencies are a structural property: without aerodynamic loading.
    cfg.aero.enabled = false;
    let model = Model::new(&cfg)?;
    let modes = model.modes(count)?;
    let analytic = beam_fem::analytic_frequencies(&cfg.beam, modes.frequencies_hz.len());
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

/// The summary of `aeroctl flutter` (open loop): the boundary found on `0..=lambda_max`.
#[derive(Debug, Clone, Copy)]
pub struct FlutterBoundary<'a> {
    pub result: &'a beam_fem::FlutterResult,
    pub lambda_max: f64,
}

impl fmt::Display for FlutterBoundary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "linear flutter ({})",
            match self.result.model {
                beam_fem::FlutterModel::Linearized =>
                    "linearization of the simulated piston theory, with aerodynamic damping",
                beam_fem::FlutterModel::Dowell =>
                    "Dowell's first-order theory 2q/beta, no aerodynamic damping",
            }
        )?;
        match (self.result.critical_lambda, self.result.frequency_hz) {
            (Some(l), Some(hz)) => {
                writeln!(f, "critical lambda  {l:.4}")?;
                writeln!(f, "flutter frequency {hz:.4} Hz")
            }
            _ => writeln!(f, "no flutter up to lambda = {}", self.lambda_max),
        }
    }
}

/// A sampled-data time series: `y_k = w(x*, k T_s)`, the held control `u_k` and disturbance `w_k`,
/// and with `aero.lambda_schedule` the flow `λ(k T_s)` (empty otherwise).
#[derive(Debug, Clone, Serialize)]
pub struct TimeSeries {
    pub t: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
    pub lambda: Vec<f64>,
}

impl TimeSeries {
    /// Columns `t, y, u, w`, and `lambda` when the flow is scheduled.
    pub fn to_csv(&self) -> String {
        let (mut names, mut columns) = (
            vec!["t", "y", "u", "w"],
            vec![&self.t[..], &self.y, &self.u, &self.w],
        );
        if !self.lambda.is_empty() {
            names.push("lambda");
            columns.push(&self.lambda);
        }
        crate::output::csv_columns(&names, &columns)
    }
}

/// `aeroctl simulate` result.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationReport {
    pub samples: usize,
    pub dt: f64,
    /// Whether a controller closed the loop.
    pub closed_loop: bool,
    /// `aero.lambda_schedule` when the flow varied over the record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda_schedule: Option<Vec<[f64; 2]>>,
    /// Statistics of y over the last quarter of the record (steady state).
    pub steady_state: AmplitudeStats,
    #[serde(skip)]
    pub series: TimeSeries,
}

/// The summary of `aeroctl simulate`: the steady-state statistics of the tip.
impl fmt::Display for SimulationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.steady_state;
        writeln!(
            f,
            "{}: {} samples, T_s = {} s; steady state over the last {} samples:",
            if self.closed_loop {
                "closed loop"
            } else {
                "open loop"
            },
            self.samples,
            self.dt,
            s.window
        )?;
        if let Some(points) = &self.lambda_schedule {
            let t_end = self.samples as f64 * self.dt;
            let schedule = beam_fem::LambdaSchedule::new(points).map_err(|_| fmt::Error)?;
            writeln!(
                f,
                "  flow: aero.lambda_schedule, lambda = {} at t = 0 to {} at t = {t_end} s",
                schedule.at(0.0),
                schedule.at(t_end)
            )?;
        }
        if let Some(a) = s.sine_fit_amplitude {
            writeln!(
                f,
                "  tip amplitude (sine fit at the disturbance frequency) {a:.6e} m"
            )?;
        }
        writeln!(f, "  half peak-to-peak {:.6e} m", s.half_peak_to_peak)?;
        writeln!(f, "  max |y|           {:.6e} m", s.max_abs)?;
        writeln!(f, "  rms               {:.6e} m", s.rms)
    }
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
    simulate_with(
        scenario,
        controller.map_or(Feedback::Open, Feedback::Controller),
    )
}

/// What closes the loop of a simulation.
#[derive(Clone, Copy)]
pub enum Feedback<'a> {
    /// `u_k = 0`.
    Open,
    /// One controller.
    Controller(&'a lti::StateSpace),
    /// A gain schedule: the controller of the flow's λ at each sample (`λ(k T_s)` of
    /// `aero.lambda_schedule`, else `aero.lambda`).
    Schedule(&'a Schedule),
}

/// [`Feedback`] running in the loop.
enum Running<'a> {
    Open,
    Controller(RunningController),
    Schedule(ScheduledController<'a>),
}

impl Running<'_> {
    fn step(&mut self, y: f64, lambda: f64) -> f64 {
        match self {
            Running::Open => 0.0,
            Running::Controller(c) => c.step(y),
            Running::Schedule(s) => s.step(y, lambda),
        }
    }
}

/// [`simulate`] with any [`Feedback`].
pub fn simulate_with(
    scenario: &Scenario,
    feedback: Feedback<'_>,
) -> Result<SimulationReport, SimulationError> {
    simulate_steps(scenario, feedback).map_err(|e| match e {
        SimulationError::Fem(f @ FemError::NewtonDiverged { .. }) => SimulationError::Diverged {
            message: f.to_string(),
            dt: scenario.sampling.dt,
            impulse: scenario.simulation.initial_impulse,
        },
        SimulationError::Fem(f @ FemError::PistonTheoryUndefined { .. }) => {
            SimulationError::OutsidePistonTheory {
                message: f.to_string(),
                flow: flow_keys(scenario),
                impulse: scenario.simulation.initial_impulse,
            }
        }
        other => other,
    })
}

/// The keys that set the flow of `scenario`, with their values, for errors.
fn flow_keys(scenario: &Scenario) -> String {
    let lambda = match &scenario.aero.lambda_schedule {
        Some(points) => {
            let top = points.iter().map(|p| p[1]).fold(0.0_f64, f64::max);
            format!("aero.lambda_schedule reaches {top}")
        }
        None => format!("aero.lambda = {}", scenario.aero.lambda.unwrap_or(0.0)),
    };
    format!("{lambda}, aero.mach = {}", scenario.aero.mach)
}

fn simulate_steps(
    scenario: &Scenario,
    feedback: Feedback<'_>,
) -> Result<SimulationReport, SimulationError> {
    let states = match feedback {
        Feedback::Open => 0,
        Feedback::Controller(k) => k.nstates(),
        Feedback::Schedule(s) => s.max_states(),
    };
    resources::simulate(scenario, states).check(&Limits::machine())?;
    let cfg = scenario.model();
    let dt = cfg.sampling.dt;
    let schedule = flow_schedule(scenario)?;
    let lambda_at = |t: f64| match &schedule {
        Some(s) => s.at(t),
        None => scenario.aero.lambda.unwrap_or(0.0),
    };
    let mut running = match feedback {
        Feedback::Open => Running::Open,
        Feedback::Controller(k) => Running::Controller(RunningController::new(k.clone(), dt)?),
        Feedback::Schedule(s) => {
            Running::Schedule(ScheduledController::new(s, lambda_at(0.0), dt)?)
        }
    };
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
        lambda: Vec::with_capacity(if schedule.is_some() { n } else { 0 }),
    };
    let mut y = sim.measure();
    for k in 0..n {
        let w = disturbance_sample(scenario, k);
        let t = k as f64 * dt;
        let u = running.step(y, lambda_at(t));
        series.t.push(t);
        series.y.push(y);
        series.u.push(u);
        series.w.push(w);
        if let Some(s) = &schedule {
            series.lambda.push(s.at(t));
        }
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
        closed_loop: !matches!(feedback, Feedback::Open),
        lambda_schedule: scenario.aero.lambda_schedule.clone(),
        steady_state,
        series,
    })
}

/// The scenario's `aero.lambda_schedule`, validated (`None` without one).
pub fn flow_schedule(scenario: &Scenario) -> Result<Option<beam_fem::LambdaSchedule>, FemError> {
    scenario
        .aero
        .lambda_schedule
        .as_deref()
        .map(beam_fem::LambdaSchedule::new)
        .transpose()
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
    /// Newton's method failed on a step: the keys that size the step's change are named.
    #[error(
        "{message}: the step is too large for the implicit integrator (sampling.dt = {dt} s, \
         simulation.initial_impulse = {impulse}; the flow, aero.lambda, adds to it): try a \
         smaller sampling.dt (the paper's 1e-3 s) or simulation.initial_impulse"
    )]
    Diverged {
        message: String,
        dt: f64,
        impulse: f64,
    },
    /// The motion left piston theory's range: the keys that drive it are named.
    #[error(
        "{message} ({flow}, simulation.initial_impulse = {impulse}): the flow or the start is \
         outside the model's validity; lower the flow's lambda or simulation.initial_impulse"
    )]
    OutsidePistonTheory {
        message: String,
        flow: String,
        impulse: f64,
    },
}

/// Flutter suppression targets of issue #15: the closed-loop tip response below 1 % of the
/// open-loop limit-cycle amplitude over the last half of the record and below 10 % at any time.
pub const SUPPRESSION_LAST_HALF: f64 = 0.01;
pub const SUPPRESSION_ANY_TIME: f64 = 0.10;

/// How well a closed loop suppresses a limit cycle (issue #15's measures).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Suppression {
    /// Open-loop limit-cycle amplitude (half peak-to-peak at steady state), m.
    pub limit_cycle_amplitude: f64,
    /// max |y| over the last half of the closed-loop record over the limit-cycle amplitude.
    pub last_half_ratio: f64,
    /// max |y| over the whole closed-loop record over the limit-cycle amplitude.
    pub peak_ratio: f64,
    /// max |u_k|, N.
    pub peak_force: f64,
    /// Both targets met ([`SUPPRESSION_LAST_HALF`], [`SUPPRESSION_ANY_TIME`]).
    pub suppressed: bool,
}

/// [`Suppression`] of the closed-loop `series` against the open-loop amplitude `lco` (m).
pub fn suppression(lco: f64, series: &TimeSeries) -> Suppression {
    let peak = |y: &[f64]| y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let n = series.y.len();
    let last_half_ratio = peak(&series.y[n / 2..]) / lco;
    let peak_ratio = peak(&series.y) / lco;
    Suppression {
        limit_cycle_amplitude: lco,
        last_half_ratio,
        peak_ratio,
        peak_force: peak(&series.u),
        suppressed: last_half_ratio < SUPPRESSION_LAST_HALF && peak_ratio < SUPPRESSION_ANY_TIME,
    }
}
