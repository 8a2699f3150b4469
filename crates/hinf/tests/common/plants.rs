//! Test plants kept as code: lightly damped discrete modal plants like the identified beam.

use faer::Mat;
use lti::{SampleTime, StateSpace};

/// Discrete SISO plant made of `modes` lightly damped modes (ζ = 0.02) at frequencies
/// 2π·(3, 19, 53, …) Hz-like spacing, ZOH-like exact modal discretization at `dt`, with
/// one-sample delay (strictly proper, D = 0) — the structure of the paper's ARX models.
pub fn modal_plant(modes: usize, dt: f64) -> StateSpace {
    let n = 2 * modes;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut c = Mat::<f64>::zeros(1, n);
    for k in 0..modes {
        let w = 2.0 * std::f64::consts::PI * (3.0 + 16.0 * (k as f64).powf(1.3));
        let zeta = 0.02;
        let r = (-zeta * w * dt).exp();
        let th = w * (1.0 - zeta * zeta).sqrt() * dt;
        let i = 2 * k;
        a[(i, i)] = r * th.cos();
        a[(i, i + 1)] = r * th.sin();
        a[(i + 1, i)] = -r * th.sin();
        a[(i + 1, i + 1)] = r * th.cos();
        b[(i + 1, 0)] = dt * (1.0 + k as f64).recip();
        c[(0, i)] = 1.0;
    }
    StateSpace::new(a, b, c, Mat::zeros(1, 1), SampleTime::Discrete(dt)).unwrap()
}

/// `g` in the paper's `weighted` interconnection (D₁₂ = D₂₁ = 0) with its W_y and W_u
/// sampled at `t`.
#[allow(dead_code)] // not every test binary that includes this file uses it
pub fn paper_weighted(
    g: &StateSpace,
    t: SampleTime,
) -> Result<hinf::GeneralizedPlant, hinf::HinfError> {
    hinf::weighted(
        g,
        &hinf::Weight::paper_wy().to_ss(t).unwrap(),
        &hinf::Weight::paper_wu().to_ss(t).unwrap(),
    )
}

/// The γ-search benchmark plant (benches/gamma_search.rs): `modal_plant(7, 0.005)` with the
/// paper's W_y and W_u, `weighted` interconnection (D₁₂ = D₂₁ = 0), 17 states, one
/// measurement and one control.
#[allow(dead_code)] // not every test binary that includes this file uses it
pub fn benchmark_plant() -> StateSpace {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    paper_weighted(&modal_plant(7, dt), t).unwrap().sys
}
