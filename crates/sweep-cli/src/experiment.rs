//! The identification experiment (paper §III.C–D, §IV.A.1, §IV.B.1): the nonlinear FEM is driven
//! at the actuator by a seeded white Gaussian force `u_k ~ N(0, σ²)`, held over each sample, and
//! the tip displacement `y_k` is recorded. In the flutter case the aerodynamic load stays on (the
//! scenario's `aero.enabled`). A second, independent record (seed + 1) is the validation data.

use crate::{Scenario, ScenarioError};
use beam_fem::{FemError, Simulator};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// `[identification]`: the random-input experiment and the order sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdentificationConfig {
    /// Seed of the input sequence; the validation record uses `seed + 1`.
    pub seed: u64,
    /// Standard deviation σ of the input force, N. The paper does not give it; 1e-4 N matches the
    /// resultant of the harmonic disturbance (1e-3 N/m over 0.1 m), so the identification sees
    /// the same deflection regime as the closed loop.
    pub sigma: f64,
    /// Identification record length, samples.
    pub samples: usize,
    /// Held-out validation record length, samples.
    pub validation_samples: usize,
    /// Orders swept: 1..=max_order (the paper's figures go to 15).
    pub max_order: usize,
    /// Order selection rule (paper: minimum one-step RMSE J among stable models).
    pub selection: sysid::OrderSelection,
}

impl Default for IdentificationConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            sigma: 1e-4,
            samples: 4000,
            validation_samples: 2000,
            max_order: 15,
            selection: sysid::OrderSelection::Paper,
        }
    }
}

impl IdentificationConfig {
    /// Check `[identification]` on its own and against its record lengths, before the
    /// experiment runs (so a bad `max_order` never costs a simulation).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if !(self.sigma.is_finite() && self.sigma > 0.0) {
            return Err(ScenarioError::Key {
                path: "identification.sigma".into(),
                message: format!(
                    "{} is not allowed: expected a finite number > 0 (N)",
                    self.sigma
                ),
            });
        }
        if self.max_order == 0 {
            return Err(ScenarioError::Key {
                path: "identification.max_order".into(),
                message: "0 is not allowed: expected an integer >= 1".into(),
            });
        }
        // Order n has N = T - n rows and 2n unknowns; a determined fit needs N >= 2n + 1,
        // i.e. T >= 3n + 1 (checked arithmetic: a huge max_order must not wrap around).
        let need = self.max_order.checked_mul(3).and_then(|m| m.checked_add(1));
        for (path, n) in [
            ("identification.samples", self.samples),
            ("identification.validation_samples", self.validation_samples),
        ] {
            let short = need.is_none_or(|need| n < need);
            if short {
                let need = need.map_or_else(|| "3 max_order + 1".to_string(), |v| v.to_string());
                return Err(ScenarioError::Key {
                    path: path.into(),
                    message: format!(
                        "{n} is too short for identification.max_order = {}: expected >= {need}",
                        self.max_order
                    ),
                });
            }
        }
        Ok(())
    }
}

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
