//! Poles of an identified discrete model and what they mean physically.
//!
//! The poles are the roots of the denominator `q^n − a_{n−1} q^{n−1} − … − a_0` (computed by
//! `lti::TransferFunction::poles`), plus `d` poles at the origin for an input delay `d`. A pole `z` of a model with sample time `T_s`
//! corresponds to the continuous pole `s = ln z / T_s`:
//! - natural frequency `ω_n / 2π = |ln z| / (2π T_s)` (Hz),
//! - damping ratio `ζ = −ln|z| / |ln z|`,
//! - decay rate `σ = −ln|z| / T_s` (1/s).

use serde::{Deserialize, Serialize};

/// One discrete-time pole `z` with its continuous-time interpretation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiscretePole {
    /// Real part of `z`.
    pub re: f64,
    /// Imaginary part of `z`.
    pub im: f64,
    /// `|z|` (stable iff < 1).
    pub radius: f64,
    /// `|ln z| / (2π T_s)` in Hz; `None` for `z = 0` (a pure delay).
    pub natural_frequency_hz: Option<f64>,
    /// `−ln|z| / |ln z|`; `None` for `z = 0` or `z = 1`.
    pub damping_ratio: Option<f64>,
    /// `−ln|z| / T_s` in 1/s (negative for an unstable pole); `None` for `z = 0`.
    pub decay_rate: Option<f64>,
}

impl DiscretePole {
    /// Interpret `z = re + i·im` with sample time `dt`.
    pub fn new(re: f64, im: f64, dt: f64) -> Self {
        let radius = re.hypot(im);
        if radius == 0.0 {
            return Self {
                re,
                im,
                radius,
                natural_frequency_hz: None,
                damping_ratio: None,
                decay_rate: None,
            };
        }
        // ln z = ln|z| + i arg z.
        let (ln_r, arg) = (radius.ln(), im.atan2(re));
        let ln_abs = ln_r.hypot(arg);
        Self {
            re,
            im,
            radius,
            natural_frequency_hz: Some(ln_abs / (2.0 * std::f64::consts::PI * dt)),
            damping_ratio: (ln_abs > 0.0).then(|| -ln_r / ln_abs),
            decay_rate: Some(-ln_r / dt),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pole_of_a_sampled_damped_oscillator() {
        // Reference: z = exp(s T) with s = −ζω ± iω√(1−ζ²), ω = 2π·10 Hz, ζ = 0.02, T = 1 ms.
        let (w, zeta, dt) = (2.0 * std::f64::consts::PI * 10.0, 0.02, 1e-3);
        let (sr, si) = (-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        let z = DiscretePole::new(
            (sr * dt).exp() * (si * dt).cos(),
            (sr * dt).exp() * (si * dt).sin(),
            dt,
        );
        assert!((z.natural_frequency_hz.unwrap() - 10.0).abs() < 1e-12);
        assert!((z.damping_ratio.unwrap() - zeta).abs() < 1e-12);
        assert!((z.decay_rate.unwrap() - zeta * w).abs() < 1e-10);
    }
}
