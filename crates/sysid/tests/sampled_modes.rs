//! Identification of a zero-order-hold sampled continuous two-mode structure — the situation of
//! the paper's beam (§III.D: the input is held over each sample, the tip displacement sampled).

use faer::Mat;
use lti::{c2d, lsim, Discretization, SampleTime, StateSpace};
use sysid::{sweep, IoData};

mod common;
use common::up_to;

/// `ẍ_i + 2ζ_i ω_i ẋ_i + ω_i² x_i = φ_i u`, `y = Σ x_i` (modal form, states `[x_i, ẋ_i]`).
fn two_modes(modes: &[(f64, f64, f64)]) -> StateSpace {
    let n = 2 * modes.len();
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut c = Mat::<f64>::zeros(1, n);
    for (i, &(w, z, phi)) in modes.iter().enumerate() {
        a[(2 * i, 2 * i + 1)] = 1.0;
        a[(2 * i + 1, 2 * i)] = -w * w;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * z * w;
        b[(2 * i + 1, 0)] = phi;
        c[(0, 2 * i)] = 1.0;
    }
    StateSpace::new(a, b, c, Mat::zeros(1, 1), SampleTime::Continuous).unwrap()
}

#[test]
fn natural_frequencies_and_decay_rates_of_zoh_sampled_modes() {
    // Reference: analytic. The ZOH sampling of a strictly proper 4th-order system is exactly a
    // 4th-order discrete transfer function with one step of delay (the paper's ARX structure),
    // with poles z = e^{s T_s}, s = −ζω ± iω√(1−ζ²). So from noise-free sampled data the order-4
    // ARX model has |ln z| / (2π T_s) = ω / 2π and −ln|z| / T_s = ζω. Modes at 8 Hz and 50 Hz,
    // ζ = 0.02 and 0.01, T_s = 5 ms (the harmonic case's sample time).
    let dt = 5e-3;
    let two_pi = 2.0 * std::f64::consts::PI;
    let modes = [(two_pi * 8.0, 0.02, 1.0), (two_pi * 50.0, 0.01, 0.3)];
    let sys = c2d(&two_modes(&modes), dt, Discretization::Zoh).unwrap();
    let t = 4000;
    let u: Vec<f64> = (0..t)
        .map(|k| ((k as f64 * 12.9898).sin() * 43758.5453).fract() - 0.5)
        .collect();
    let um = Mat::from_fn(t, 1, |i, _| u[i]);
    let sim = lsim(&sys, um.as_ref(), None).unwrap();
    let y: Vec<f64> = (0..t).map(|k| sim.y[(k, 0)]).collect();
    let data = IoData::new(u, y, dt).unwrap();
    let result = sweep(&data, None, &up_to(4)).unwrap();
    let fit = result.fit(4).unwrap();
    assert!(fit.stable);
    let mut found: Vec<(f64, f64)> = fit
        .poles
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| (p.natural_frequency_hz.unwrap(), p.decay_rate.unwrap()))
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(found.len(), 2, "{:?}", fit.poles);
    for ((f, sigma), &(w, z, _)) in found.iter().zip(&modes) {
        // The data are exact to rounding (lsim of the exact ZOH model), so the poles are good to
        // ~cond(Φ)·ε ≈ 1e-13 (measured 6e-14): 1e-10 relative for the frequency. The decay rate
        // comes from ln|z| ≈ −ζωT_s = −8e-3 … −2.5e-2, a small number obtained from |z| ≈ 1, so its
        // relative error is ~100× larger (measured 1.3e-12): 1e-9.
        assert!(
            (f - w / two_pi).abs() < 1e-10 * f,
            "natural frequency {f} vs {}",
            w / two_pi
        );
        assert!(
            (sigma - z * w).abs() < 1e-9 * sigma,
            "decay rate {sigma} vs {}",
            z * w
        );
    }
}
