//! Frequency response `G(jω) = C (jωI − A)⁻¹ B + D` (continuous) or
//! `G(e^{jωT}) = C (e^{jωT} I − A)⁻¹ B + D` (discrete, ω in rad/s, T the sample time),
//! and Bode magnitude/phase arrays.

use crate::dense::{solve_c, to_complex};
use crate::{LtiError, SampleTime, StateSpace};
use faer::Mat;
use num_complex::Complex64 as C64;

impl StateSpace {
    /// `G(z)` at a complex point `z` (`s` for continuous, `z` for discrete systems).
    ///
    /// Errors: `z` is an eigenvalue of `A` (a pole).
    pub fn eval(&self, z: C64) -> Result<Mat<C64>, LtiError> {
        let n = self.nstates();
        let a = to_complex(self.a.as_ref());
        let zi_a = Mat::from_fn(n, n, |i, j| if i == j { z - a[(i, j)] } else { -a[(i, j)] });
        let b = to_complex(self.b.as_ref());
        let x = solve_c(
            zi_a.as_ref(),
            b.as_ref(),
            "zI − A",
            "the evaluation point is a pole",
        )?;
        Ok(to_complex(self.c.as_ref()) * x + to_complex(self.d.as_ref()))
    }

    /// The complex point of frequency ω: `jω` or `e^{jωT}`.
    pub fn frequency_point(&self, omega: f64) -> C64 {
        match self.sample_time {
            SampleTime::Continuous => C64::new(0.0, omega),
            SampleTime::Discrete(dt) => C64::from_polar(1.0, omega * dt),
        }
    }
}

/// Frequency response at the given frequencies (rad/s), one `p × m` complex matrix each.
///
/// Errors: a non-finite or negative frequency; a frequency at a pole.
pub fn freqresp(sys: &StateSpace, omegas: &[f64]) -> Result<Vec<Mat<C64>>, LtiError> {
    omegas
        .iter()
        .map(|&w| {
            if !(w.is_finite() && w >= 0.0) {
                return Err(LtiError::InvalidParameter {
                    name: "omega",
                    value: format!("{w}"),
                    allowed: "finite and ≥ 0 rad/s".into(),
                });
            }
            sys.eval(sys.frequency_point(w))
        })
        .collect()
}

/// Bode data: `magnitude[i][j][k] = |G_ij(jω_k)|`, `phase[i][j][k]` in radians, unwrapped
/// along frequency (no jumps larger than π between neighbours).
#[derive(Debug, Clone)]
pub struct Bode {
    pub omega: Vec<f64>,
    pub magnitude: Vec<Vec<Vec<f64>>>,
    pub phase: Vec<Vec<Vec<f64>>>,
}

/// Bode magnitude and (unwrapped) phase at the given frequencies.
pub fn bode(sys: &StateSpace, omegas: &[f64]) -> Result<Bode, LtiError> {
    let g = freqresp(sys, omegas)?;
    let (p, m) = (sys.noutputs(), sys.ninputs());
    let mut magnitude = vec![vec![Vec::with_capacity(omegas.len()); m]; p];
    let mut phase = vec![vec![Vec::with_capacity(omegas.len()); m]; p];
    for i in 0..p {
        for j in 0..m {
            let mut prev: Option<f64> = None;
            for gk in &g {
                let z = gk[(i, j)];
                magnitude[i][j].push(z.norm());
                let mut ph = z.arg();
                if let Some(pv) = prev {
                    let two_pi = 2.0 * std::f64::consts::PI;
                    ph += two_pi * ((pv - ph) / two_pi).round();
                }
                prev = Some(ph);
                phase[i][j].push(ph);
            }
        }
    }
    Ok(Bode {
        omega: omegas.to_vec(),
        magnitude,
        phase,
    })
}
