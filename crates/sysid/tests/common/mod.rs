//! Shared helpers of the identification tests and the sweep benchmark: the two-mode test
//! system, its ARX simulation and seeded Gaussian sequences.
#![allow(dead_code)] // not every target that includes this file uses every helper

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sysid::SweepOptions;

/// Denominator coefficients `a_0..a_{n−1}` of `Π (q² − 2 r cos θ q + r²)` in the paper's sign
/// convention `q^n − Σ a_i q^i`: two lightly damped pole pairs, like the beam's first two modes.
pub fn two_mode_system() -> (Vec<f64>, Vec<f64>) {
    let pair = |r: f64, th: f64| [r * r, -2.0 * r * th.cos()]; // q² + c1 q + c0 → [c0, c1]
    let (p, q) = (pair(0.98, 0.2), pair(0.95, 0.9));
    // (q² + p1 q + p0)(q² + q1 q + q0) = q⁴ + (p1+q1) q³ + (p0+q0+p1 q1) q² + (p1 q0+q1 p0) q + p0 q0
    let monic = [
        p[0] * q[0],
        p[1] * q[0] + q[1] * p[0],
        p[0] + q[0] + p[1] * q[1],
        p[1] + q[1],
    ];
    let a = monic.iter().map(|c| -c).collect();
    let b = vec![0.3, -0.2, 0.5, 1.0];
    (a, b)
}

/// Simulate `y_{k+n} = Σ a_i y_{k+i} + Σ b_i u_{k+i} + e_{k+n}` from rest (ARX with equation
/// error `e`), then add white measurement noise `v` to the output.
pub fn simulate(
    a: &[f64],
    b: &[f64],
    u: &[f64],
    equation_noise: &[f64],
    output_noise: &[f64],
) -> Vec<f64> {
    let n = a.len();
    let mut y = vec![0.0; u.len()];
    for k in 0..u.len() - n {
        let mut v = equation_noise[k + n];
        for i in 0..n {
            v += a[i] * y[k + i] + b[i] * u[k + i];
        }
        y[k + n] = v;
    }
    y.iter().zip(output_noise).map(|(y, v)| y + v).collect()
}

pub fn gaussian(rng: &mut ChaCha8Rng, len: usize, sigma: f64) -> Vec<f64> {
    let normal = Normal::new(0.0, sigma).unwrap();
    (0..len).map(|_| normal.sample(rng)).collect()
}

/// Sweep options for the orders `1..=max_order`, everything else at its default.
pub fn up_to(max_order: usize) -> SweepOptions {
    SweepOptions {
        max_order,
        ..Default::default()
    }
}
