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
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(FemError::InvalidParameter {
            name: "identification.sigma".into(),
            value: sigma.to_string(),
            allowed: "a finite number > 0 (N)".into(),
        });
    }
    let normal = Normal::new(0.0, sigma).map_err(|e| FemError::InvalidParameter {
        name: "identification.sigma".into(),
        value: sigma.to_string(),
        allowed: e.to_string(),
    })?;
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
