//! Poles of an identified discrete model and what they mean physically.
//!
//! The poles are the roots of the denominator `q^n − a_{n−1} q^{n−1} − … − a_0`, computed as
//! the eigenvalues of its companion matrix (faer's dense nonsymmetric eigensolver), plus `d`
//! poles at the origin for an input delay `d`. A pole `z` of a model with sample time `T_s`
//! corresponds to the continuous pole `s = ln z / T_s`:
//! - natural frequency `ω_n / 2π = |ln z| / (2π T_s)` (Hz),
//! - damping ratio `ζ = −ln|z| / |ln z|`,
//! - decay rate `σ = −ln|z| / T_s` (1/s).
//!
//! (`lti` has no pole function yet; when it gets one this module should call it.)

use crate::SysidError;
use faer::Mat;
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

/// Roots of `q^n − Σ_{i<n} a_i q^i` (the paper's denominator) as poles with sample time `dt`,
/// sorted by decreasing radius. `order` is only used in the error message.
pub(crate) fn denominator_roots(
    a: &[f64],
    dt: f64,
    order: usize,
) -> Result<Vec<DiscretePole>, SysidError> {
    let n = a.len();
    // Companion matrix: first row [a_{n−1}, …, a_0], ones on the subdiagonal; its
    // characteristic polynomial is q^n − a_{n−1} q^{n−1} − … − a_0.
    let companion = Mat::from_fn(n, n, |i, j| {
        if i == 0 {
            a[n - 1 - j]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let eig = companion.eigenvalues().map_err(|e| SysidError::Poles {
        order,
        message: format!("{e:?}"),
    })?;
    let mut poles: Vec<DiscretePole> = eig
        .iter()
        .map(|z| DiscretePole::new(z.re, z.im, dt))
        .collect();
    if let Some(p) = poles
        .iter()
        .find(|p| !(p.re.is_finite() && p.im.is_finite()))
    {
        return Err(SysidError::Poles {
            order,
            message: format!("non-finite eigenvalue {} + {}i", p.re, p.im),
        });
    }
    poles.sort_by(|x, y| y.radius.total_cmp(&x.radius));
    Ok(poles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_a_known_polynomial() {
        // Reference: (q − 0.5)(q² − 2·0.9 cos(0.3) q + 0.81) expanded by hand;
        // poles 0.5 and 0.9 e^{±0.3i}.
        let c = 0.3_f64.cos();
        // q³ − (0.5 + 1.8c) q² + (0.81 + 0.9c) q − 0.405  ⇒  a_2, a_1, a_0 = −coefficients.
        let a = [0.405, -(0.81 + 0.9 * c), 0.5 + 1.8 * c];
        let poles = denominator_roots(&a, 0.01, 3).unwrap();
        assert!((poles[0].radius - 0.9).abs() < 1e-13);
        assert!((poles[1].radius - 0.9).abs() < 1e-13);
        assert!((poles[2].re - 0.5).abs() < 1e-13);
        // arg z = 0.3 rad, ln|z| = ln 0.9: natural frequency |ln z| / (2π T_s).
        let expected = (0.9_f64.ln()).hypot(0.3) / (2.0 * std::f64::consts::PI * 0.01);
        assert!((poles[0].natural_frequency_hz.unwrap() - expected).abs() < 1e-10 * expected);
    }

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
