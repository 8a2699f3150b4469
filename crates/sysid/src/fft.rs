//! Discrete Fourier transform and the single-sided amplitude spectrum (paper Fig. "FFT of the
//! beam tip displacement", §IV.B.1: a dominant frequency near 70 Hz under aero load).
//!
//! $$ X_m = \sum_{t=0}^{T-1} x_t e^{-2\pi i m t / T}, $$
//! by iterative radix-2 Cooley–Tukey for `T = 2^k` and by Bluestein's chirp-z identity
//! `m t = (m² + t² − (m − t)²) / 2` (a convolution, done with radix-2 FFTs) for other `T`,
//! so every length costs `O(T log T)`.
//!
//! The single-sided amplitude spectrum of a real record is `A_0 = |X_0| / T`,
//! `A_m = 2 |X_m| / T` for `0 < m < T/2`, `A_{T/2} = |X_{T/2}| / T` (even `T`), at the
//! frequencies `f_m = m / (T T_s)` Hz: a sinusoid `A cos(2π f_m t)` on a bin shows amplitude `A`.

use crate::SysidError;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// In-place radix-2 FFT (`sign = −1`: forward, `+1`: unnormalized inverse). `x.len()` must
/// be a power of two.
fn radix2(x: &mut [Complex64], sign: f64) {
    let n = x.len();
    debug_assert!(n.is_power_of_two());
    if n <= 1 {
        return;
    }
    let bits = n.trailing_zeros();
    for i in 0..n {
        let j = i.reverse_bits() >> (usize::BITS - bits);
        if j > i {
            x.swap(i, j);
        }
    }
    // Twiddles from sin/cos of each angle (no recurrence, so no accumulated rounding).
    let twiddle: Vec<Complex64> = (0..n / 2)
        .map(|k| Complex64::from_polar(1.0, sign * 2.0 * PI * k as f64 / n as f64))
        .collect();
    let mut len = 2;
    while len <= n {
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let w = twiddle[k * stride];
                let a = x[start + k];
                let b = x[start + k + len / 2] * w;
                x[start + k] = a + b;
                x[start + k + len / 2] = a - b;
            }
        }
        len *= 2;
    }
}

/// Forward DFT of a complex sequence of any length.
pub fn dft(x: &[Complex64]) -> Vec<Complex64> {
    let n = x.len();
    if n.is_power_of_two() || n == 0 {
        let mut out = x.to_vec();
        radix2(&mut out, -1.0);
        return out;
    }
    // Bluestein: X_m = c_m Σ_t (x_t c_t) conj(c_{m−t}),  c_t = exp(−iπ t² / n).
    // t² is reduced mod 2n in integers first so the angle stays accurate for long records.
    let chirp: Vec<Complex64> = (0..n)
        .map(|t| {
            let r = ((t as u128 * t as u128) % (2 * n as u128)) as f64;
            Complex64::from_polar(1.0, -PI * r / n as f64)
        })
        .collect();
    let m = (2 * n - 1).next_power_of_two();
    let mut a = vec![Complex64::new(0.0, 0.0); m];
    for t in 0..n {
        a[t] = x[t] * chirp[t];
    }
    let mut b = vec![Complex64::new(0.0, 0.0); m];
    b[0] = chirp[0].conj();
    for t in 1..n {
        b[t] = chirp[t].conj();
        b[m - t] = chirp[t].conj();
    }
    radix2(&mut a, -1.0);
    radix2(&mut b, -1.0);
    for (ai, bi) in a.iter_mut().zip(&b) {
        *ai *= bi;
    }
    radix2(&mut a, 1.0);
    let scale = 1.0 / m as f64;
    (0..n).map(|k| a[k] * scale * chirp[k]).collect()
}

/// Single-sided amplitude spectrum of a real, uniformly sampled signal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// Frequencies `f_m = m / (T T_s)`, `m = 0 … ⌊T/2⌋` (Hz).
    pub frequency_hz: Vec<f64>,
    /// Amplitudes `A_m` (units of the signal).
    pub amplitude: Vec<f64>,
}

impl Spectrum {
    /// Frequency and amplitude of the largest peak at or above `min_hz` (pass a small positive
    /// value to skip the DC bin).
    pub fn peak(&self, min_hz: f64) -> Option<(f64, f64)> {
        self.frequency_hz
            .iter()
            .zip(&self.amplitude)
            .filter(|(f, _)| **f >= min_hz)
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(f, a)| (*f, *a))
    }
}

/// Amplitude spectrum of `x` sampled every `dt` seconds; with `remove_mean` the record's mean is
/// subtracted first (so the DC bin does not dominate a displacement record).
pub fn amplitude_spectrum(x: &[f64], dt: f64, remove_mean: bool) -> Result<Spectrum, SysidError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SysidError::InvalidSampleTime(dt));
    }
    if x.is_empty() {
        return Err(SysidError::InvalidOption {
            name: "signal length",
            value: "0".into(),
            allowed: "at least one sample".into(),
        });
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SysidError::NonFinite {
            signal: "x",
            index,
            value,
        });
    }
    let n = x.len();
    let mean = if remove_mean {
        x.iter().sum::<f64>() / n as f64
    } else {
        0.0
    };
    let input: Vec<Complex64> = x.iter().map(|v| Complex64::new(v - mean, 0.0)).collect();
    let spectrum = dft(&input);
    let half = n / 2;
    let (mut frequency_hz, mut amplitude) =
        (Vec::with_capacity(half + 1), Vec::with_capacity(half + 1));
    for (m, xm) in spectrum.iter().enumerate().take(half + 1) {
        // DC and (even n) Nyquist appear once in the two-sided spectrum, the rest twice.
        let twice = m != 0 && !(n % 2 == 0 && m == half);
        frequency_hz.push(m as f64 / (n as f64 * dt));
        amplitude.push(xm.norm() * if twice { 2.0 } else { 1.0 } / n as f64);
    }
    Ok(Spectrum {
        frequency_hz,
        amplitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Independent reference: the O(n²) definition.
    fn naive(x: &[Complex64]) -> Vec<Complex64> {
        let n = x.len();
        (0..n)
            .map(|m| {
                (0..n)
                    .map(|t| {
                        x[t] * Complex64::from_polar(
                            1.0,
                            -2.0 * PI * ((m * t) % n) as f64 / n as f64,
                        )
                    })
                    .sum()
            })
            .collect()
    }

    #[test]
    fn fft_matches_the_definition_for_all_lengths() {
        for n in [1, 2, 3, 5, 8, 12, 64, 97, 100, 1000] {
            let x: Vec<Complex64> = (0..n)
                .map(|t| {
                    Complex64::new(
                        (t as f64 * 0.37).sin() + 0.1 * t as f64,
                        (t as f64 * 1.3).cos(),
                    )
                })
                .collect();
            let fast = dft(&x);
            let slow = naive(&x);
            let scale: f64 = x.iter().map(|v| v.norm()).sum();
            for (a, b) in fast.iter().zip(&slow) {
                // Both are O(ε log n) / O(ε n)-accurate relative to Σ|x|.
                assert!((a - b).norm() < 1e-12 * scale, "n = {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn sinusoid_on_a_bin_has_its_amplitude() {
        // Reference: A cos(2π f t) + c with f on bin m: amplitude A at f, c at DC, ~0 elsewhere.
        for n in [1000, 1024] {
            let dt = 1e-3;
            // The bin nearest the paper's 70 Hz flutter frequency (70 Hz itself for n = 1000).
            let bin = (70.0 * n as f64 * dt).round();
            let f = bin / (n as f64 * dt);
            let x: Vec<f64> = (0..n)
                .map(|t| 0.002 * (2.0 * PI * f * t as f64 * dt + 0.4).cos() + 0.5)
                .collect();
            let s = amplitude_spectrum(&x, dt, false).unwrap();
            let (pf, pa) = s.peak(1.0).unwrap();
            assert!((pf - f).abs() < 1e-9);
            assert!((pa - 0.002).abs() < 1e-12, "n = {n}: {pa}");
            assert!((s.amplitude[0] - 0.5).abs() < 1e-12);
            let centred = amplitude_spectrum(&x, dt, true).unwrap();
            assert!(centred.amplitude[0] < 1e-12);
        }
    }

    #[test]
    fn parseval_holds() {
        // Reference: Σ|x_t|² = (1/n) Σ|X_m|².
        let x: Vec<Complex64> = (0..777)
            .map(|t| Complex64::new(((t * t) % 17) as f64 - 8.0, 0.0))
            .collect();
        let energy: f64 = x.iter().map(|v| v.norm_sqr()).sum();
        let spectral: f64 = dft(&x).iter().map(|v| v.norm_sqr()).sum::<f64>() / 777.0;
        assert!((energy - spectral).abs() < 1e-11 * energy);
    }

    #[test]
    fn bad_input() {
        assert!(matches!(
            amplitude_spectrum(&[1.0], 0.0, false),
            Err(SysidError::InvalidSampleTime(_))
        ));
        assert!(amplitude_spectrum(&[], 1.0, false).is_err());
        assert!(matches!(
            amplitude_spectrum(&[1.0, f64::NAN], 1.0, false),
            Err(SysidError::NonFinite { index: 1, .. })
        ));
    }
}
