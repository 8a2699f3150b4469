//! Steady-state amplitude of a sampled response.
//!
//! Harmonic case: least-squares fit `y_k ≈ a sin(Ω k) + b cos(Ω k) + c` over the last part of the
//! record at the known disturbance frequency Ω (rad/sample); amplitude `√(a² + b²)`. The fit
//! rejects transients and noise at other frequencies, which a max-abs reading would not.
//! Flutter case: half the peak-to-peak over the last window.

use serde::Serialize;

/// Amplitude statistics of the last `window` samples of a record.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AmplitudeStats {
    /// Number of trailing samples used.
    pub window: usize,
    /// Amplitude of the sine fit at the disturbance frequency (None when Ω = 0).
    pub sine_fit_amplitude: Option<f64>,
    /// Half of max − min over the window.
    pub half_peak_to_peak: f64,
    /// max |y| over the window.
    pub max_abs: f64,
    /// Root mean square over the window.
    pub rms: f64,
}

/// Statistics over the last `fraction` (0, 1] of `y`, with the sine fit at `omega` rad/sample.
pub fn amplitude_stats(y: &[f64], omega: f64, fraction: f64) -> AmplitudeStats {
    let n = y.len();
    let window = ((n as f64 * fraction).round() as usize).clamp(1.min(n), n);
    let start = n - window;
    let tail = &y[start..];
    let (mut lo, mut hi, mut max_abs, mut ss) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0);
    for &v in tail {
        lo = lo.min(v);
        hi = hi.max(v);
        max_abs = max_abs.max(v.abs());
        ss += v * v;
    }
    let sine_fit_amplitude = (omega != 0.0 && window >= 3).then(|| sine_fit(tail, omega, start));
    AmplitudeStats {
        window,
        sine_fit_amplitude,
        half_peak_to_peak: if window > 0 { 0.5 * (hi - lo) } else { 0.0 },
        max_abs,
        rms: if window > 0 {
            (ss / window as f64).sqrt()
        } else {
            0.0
        },
    }
}

/// Least-squares amplitude of the Ω-component of `y` (samples `k0, k0+1, …`), with an offset.
/// Solves the 3×3 normal equations of the basis (sin, cos, 1): the basis is orthogonal up to
/// O(1/(NΩ)) for a window of many periods, so the system is well conditioned.
fn sine_fit(y: &[f64], omega: f64, k0: usize) -> f64 {
    let mut g = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (i, &v) in y.iter().enumerate() {
        let th = omega * (k0 + i) as f64;
        let basis = [th.sin(), th.cos(), 1.0];
        for p in 0..3 {
            r[p] += basis[p] * v;
            for q in 0..3 {
                g[p][q] += basis[p] * basis[q];
            }
        }
    }
    let x = solve3(g, r);
    (x[0] * x[0] + x[1] * x[1]).sqrt()
}

/// Gaussian elimination with partial pivoting for a 3×3 system.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> [f64; 3] {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .expect("non-empty range");
        a.swap(col, piv);
        b.swap(col, piv);
        if a[col][col] == 0.0 {
            continue;
        }
        let pivot_row = a[col];
        for row in col + 1..3 {
            let f = a[row][col] / pivot_row[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let s: f64 = (row + 1..3).map(|k| a[row][k] * x[k]).sum();
        x[row] = if a[row][row] != 0.0 {
            (b[row] - s) / a[row][row]
        } else {
            0.0
        };
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: a pure sinusoid of known amplitude plus offset and an off-frequency component;
    /// the fit at Ω recovers the amplitude to round-off over an integer number of periods.
    #[test]
    fn sine_fit_recovers_known_amplitude() {
        let omega = std::f64::consts::FRAC_PI_3;
        let y: Vec<f64> = (0..600)
            .map(|k| {
                let k = k as f64;
                2.5e-3 * (omega * k + 0.4).sin() + 1e-4 + 3e-4 * (0.05 * k).sin()
            })
            .collect();
        let s = amplitude_stats(&y, omega, 0.5);
        let a = s.sine_fit_amplitude.unwrap();
        // The off-frequency component leaks O(3e-4 / (N·ΔΩ)) into the fit: N = 300, ΔΩ ≈ 1.
        assert!((a - 2.5e-3).abs() < 1e-5, "{a}");
        assert_eq!(s.window, 300);
    }

    #[test]
    fn peak_to_peak_of_known_signal() {
        let y: Vec<f64> = (0..100)
            .map(|k: usize| if k.is_multiple_of(2) { 1.0 } else { -3.0 })
            .collect();
        let s = amplitude_stats(&y, 0.0, 1.0);
        assert_eq!(s.half_peak_to_peak, 2.0);
        assert_eq!(s.max_abs, 3.0);
        assert!(s.sine_fit_amplitude.is_none());
    }
}
