//! The identification experiment (paper §III.C–D, §IV.A.1, §IV.B.1): the nonlinear FEM is driven
//! at the actuator by a seeded white Gaussian force `u_k ~ N(0, σ²)`, held over each sample, and
//! the tip displacement `y_k` is recorded. In the flutter case the aerodynamic load stays on (the
//! scenario's `aero.enabled`). A second, independent record (seed + 1) is the validation data.

use crate::Scenario;
use beam_fem::{FemError, Simulator};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// One input/output record `(k, u_k, y_k)` with its sample time.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Record {
    pub dt: f64,
    pub u: Vec<f64>,
    pub y: Vec<f64>,
}

impl Record {
    /// CSV with columns `k,u,y` (the format `aeroctl arx --data` reads).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("k,u,y\n");
        for (k, (u, y)) in self.u.iter().zip(&self.y).enumerate() {
            s.push_str(&format!("{k},{u:e},{y:e}\n"));
        }
        s
    }
}

/// Run the experiment with input seed `seed` for `samples` samples.
pub fn random_input_record(
    scenario: &Scenario,
    seed: u64,
    sigma: f64,
    samples: usize,
) -> Result<Record, FemError> {
    let normal = dither(sigma)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cfg = scenario.model();
    let mut sim = Simulator::new(&cfg)?;
    let mut u = Vec::with_capacity(samples);
    let mut y = Vec::with_capacity(samples);
    let mut yk = sim.measure();
    for _ in 0..samples {
        let uk = normal.sample(&mut rng);
        u.push(uk);
        y.push(yk);
        // The identification experiment has only the random input: no external disturbance.
        yk = sim.step(uk, 0.0)?;
    }
    Ok(Record {
        dt: cfg.sampling.dt,
        u,
        y,
    })
}

/// The excitation `N(0, σ²)` of both experiments (`identification.sigma`, N).
fn dither(sigma: f64) -> Result<Normal<f64>, FemError> {
    let bad = |allowed: String| FemError::InvalidParameter {
        name: "identification.sigma".into(),
        value: sigma.to_string(),
        allowed,
    };
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(bad("a finite number > 0 (N)".into()));
    }
    Normal::new(0.0, sigma).map_err(|e| bad(e.to_string()))
}

/// Closed-loop experiment: the nonlinear FEM from rest with `u_k = K y_k + d_k`, the dither
/// `d_k ~ N(0, σ²)` seeded by `seed`; records the total plant input `u_k` and `y_k`.
///
/// Identifying the open-loop plant from `(u, y)` (the direct method) is consistent here: the
/// simulated measurement is noise free, so nothing in `y` is correlated with `u` other than
/// through the plant, which removes the feedback bias of the direct method (Ljung, *System
/// Identification*, §13.4: the bias is driven by the noise/input correlation the loop
/// creates); and the external dither makes `u` persistently exciting for every order, which the
/// feedback `K y` alone (a linear function of past outputs) cannot.
pub fn closed_loop_record(
    scenario: &Scenario,
    controller: &lti::StateSpace,
    seed: u64,
    sigma: f64,
    samples: usize,
) -> Result<Record, ClosedLoopExperimentError> {
    let normal = dither(sigma)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cfg = scenario.model();
    let mut k = crate::controller::RunningController::new(controller.clone(), cfg.sampling.dt)?;
    let mut sim = Simulator::new(&cfg)?;
    let mut u = Vec::with_capacity(samples);
    let mut y = Vec::with_capacity(samples);
    let mut yk = sim.measure();
    for _ in 0..samples {
        let uk = k.step(yk) + normal.sample(&mut rng);
        u.push(uk);
        y.push(yk);
        yk = sim.step(uk, 0.0)?;
    }
    // Growth of the response: a loop that does not hold the beam near rest is no experiment.
    let peak = |r: &[f64]| r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let q = samples / 4;
    let growth = peak(&y[3 * q..]) / peak(&y[..q]).max(f64::MIN_POSITIVE);
    if growth.is_nan() || growth >= CLOSED_LOOP_GROWTH_LIMIT {
        return Err(ClosedLoopExperimentError::Diverging {
            growth,
            peak: peak(&y),
        });
    }
    Ok(Record {
        dt: cfg.sampling.dt,
        u,
        y,
    })
}

/// Largest accepted ratio of the closed-loop response's peak over the last quarter of the
/// record to that over the first quarter: a stable loop driven by stationary dither gives ≈ 1.
pub const CLOSED_LOOP_GROWTH_LIMIT: f64 = 10.0;

/// Errors of the closed-loop experiment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClosedLoopExperimentError {
    #[error(transparent)]
    Fem(#[from] FemError),
    #[error(transparent)]
    Controller(#[from] crate::controller::ControllerError),
    #[error(
        "identification.controller does not stabilize the plant: the closed-loop response grew \
         by {growth:.3e} from the first to the last quarter of the record (peak |y| = {peak:.3e} m); \
         no identification from diverging data"
    )]
    Diverging { growth: f64, peak: f64 },
    #[error(
        "identification.controller does not stabilize the linearized plant: closed-loop \
         spectral radius {radius:.6} (growth x{radius:.4} per sample); no experiment run"
    )]
    Unstable { radius: f64 },
}
