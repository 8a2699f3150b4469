//! Regression test of the flutter-scenario trajectory against golden data.
//!
//! Reference: `tests/data/flutter_golden_20.json`, written by `examples/flutter_golden.rs`
//! (`20 600`). First written with the beam-fem sources of commit 0472d2eb (before the step-loop
//! optimizations of issue #2, which reproduced it bit for bit); rewritten when the piston
//! pressure became cancellation-free (`seventh_power_excess`: the old `b⁷ − 1` had an absolute
//! error ε·p∞ at every Gauss point), which moved the trajectory by 2.0e-13 (y), 1.6e-13 (u) and
//! 1.45e-12 (v) relative to the peak — the old file's own round-off, not a change of model. Optimizations may reorder
//! floating-point operations (rounding of the tangent and of the piston quadrature) but must
//! not change the converged solution: with the Newton tolerance kept at 1e-10 each step
//! converges to a scaled residual of ~1e-13, so 1e-12 relative to the peak allows accumulated
//! round-off and flags any change of the discrete solution or of the Newton path. (The
//! optimizations made so far keep every operation and its order, and reproduce the file bit
//! for bit.)

use beam_fem::Simulator;

mod common {
    pub mod flutter_workload;
}
use common::flutter_workload::{flutter_config, started};
use serde::Deserialize;

#[derive(Deserialize)]
struct Golden {
    elements: usize,
    samples: usize,
    y: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
}

/// The benchmark's flutter workload (`common/flutter_workload.rs`).
fn flutter_simulator(elements: usize) -> Simulator {
    started(&flutter_config(elements)).unwrap()
}

/// Largest absolute deviation over the largest magnitude of the reference.
fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    diff / scale
}

#[test]
fn flutter_trajectory_matches_golden_data() {
    let golden: Golden = serde_json::from_str(include_str!("data/flutter_golden_20.json")).unwrap();
    let mut sim = flutter_simulator(golden.elements);
    let y: Vec<f64> = (0..golden.samples)
        .map(|_| sim.step(0.0, 0.0).unwrap())
        .collect();
    // The run reaches the limit cycle (tip amplitude ≈ 5.6 mm), so the nonlinear terms are
    // exercised.
    let peak = y.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!(peak > 5e-3, "peak {peak}");
    let tol = 1e-12;
    for (name, a, b) in [
        ("y", &y[..], &golden.y[..]),
        ("u", sim.displacement(), &golden.u[..]),
        ("v", sim.velocity(), &golden.v[..]),
    ] {
        let e = relative_error(a, b);
        assert!(e <= tol, "{name}: relative deviation {e:e} > {tol:e}");
    }
}
