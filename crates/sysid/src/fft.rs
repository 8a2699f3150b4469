//! The single-sided amplitude spectrum of a real record (paper Fig. "FFT of the beam tip
//! displacement", §IV.B.1: a dominant frequency near 70 Hz under aero load).
//!
//! $$ X_m = \sum_{t=0}^{T-1} x_t e^{-2\pi i m t / T}, $$
//! computed for `m = 0 … ⌊T/2⌋` by `realfft` (the real-input front of `rustfft`, `O(T log T)`
//! for every length: mixed radix, Rader or Bluestein as the length needs).
//!
//! The single-sided amplitude spectrum of a real record is `A_0 = |X_0| / T`,
//! `A_m = 2 |X_m| / T` for `0 < m < T/2`, `A_{T/2} = |X_{T/2}| / T` (even `T`), at the
//! frequencies `f_m = m / (T T_s)` Hz: a sinusoid `A cos(2π f_m t)` on a bin shows amplitude `A`.

use crate::SysidError;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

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
    let mut input: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let r2c = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    // X_0 … X_{⌊n/2⌋}; the rest of a real record's spectrum is their conjugate mirror.
    let mut spectrum = r2c.make_output_vec();
    r2c.process(&mut input, &mut spectrum)
        .map_err(|e| SysidError::InvalidOption {
            name: "signal length",
            value: n.to_string(),
            allowed: format!("a length the FFT plan accepts ({e})"),
        })?;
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
    use std::f64::consts::PI;

    /// Independent reference: the O(n²) definition of the single-sided amplitude spectrum,
    /// with the angle `2π (m t mod n) / n` reduced in integers.
    fn naive_amplitudes(x: &[f64]) -> Vec<f64> {
        let n = x.len();
        (0..=n / 2)
            .map(|m| {
                let (re, im) = x.iter().enumerate().fold((0.0, 0.0), |(re, im), (t, v)| {
                    let angle = -2.0 * PI * ((m * t) % n) as f64 / n as f64;
                    (re + v * angle.cos(), im + v * angle.sin())
                });
                let twice = m != 0 && !(n % 2 == 0 && m == n / 2);
                f64::hypot(re, im) * if twice { 2.0 } else { 1.0 } / n as f64
            })
            .collect()
    }

    /// Reference: the definition, for power-of-two, prime, composite and odd lengths (the old
    /// hand-written radix-2 + Bluestein transform was checked the same way to 1e-12 Σ|x|).
    #[test]
    fn spectrum_matches_the_definition_for_all_lengths() {
        for n in [1, 2, 3, 5, 8, 12, 64, 97, 100, 1000] {
            let x: Vec<f64> = (0..n)
                .map(|t| (t as f64 * 0.37).sin() + 0.1 * t as f64 + (t as f64 * 1.3).cos())
                .collect();
            let s = amplitude_spectrum(&x, 0.5, false).unwrap();
            let slow = naive_amplitudes(&x);
            assert_eq!(s.amplitude.len(), n / 2 + 1);
            // Both are O(ε log n) / O(ε n)-accurate relative to Σ|x| / n.
            let scale: f64 = x.iter().map(|v| v.abs()).sum::<f64>() / n as f64;
            for (m, (a, b)) in s.amplitude.iter().zip(&slow).enumerate() {
                assert!(
                    (a - b).abs() < 1e-12 * scale,
                    "n = {n}, m = {m}: {a} vs {b}"
                );
                assert_eq!(s.frequency_hz[m], m as f64 / (n as f64 * 0.5));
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
        // Reference: Σ x_t² = (1/n) Σ_m |X_m|² over the two-sided spectrum; with the
        // single-sided amplitudes (n odd: no Nyquist bin) that is n (A_0² + Σ_{m>0} A_m² / 2).
        let n = 777;
        let x: Vec<f64> = (0..n).map(|t| ((t * t) % 17) as f64 - 8.0).collect();
        let energy: f64 = x.iter().map(|v| v * v).sum();
        let a = amplitude_spectrum(&x, 1.0, false).unwrap().amplitude;
        let spectral = n as f64 * (a[0] * a[0] + a[1..].iter().map(|v| v * v / 2.0).sum::<f64>());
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
