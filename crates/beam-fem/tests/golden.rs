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
//! for bit.) The golden trajectory is checked with full Newton (the default); the opt-in
//! modified Newton (`integrator.modified_newton`) is checked against it with its own bound.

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

/// The benchmark's flutter workload (`common/flutter_workload.rs`) with full Newton (a
/// factorization per correction, the default and the iteration the golden data was written
/// with) or modified Newton.
fn flutter_simulator(elements: usize, modified_newton: bool) -> Simulator {
    let mut cfg = flutter_config(elements);
    cfg.integrator.modified_newton = modified_newton;
    started(&cfg).unwrap()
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
    let mut sim = flutter_simulator(golden.elements, false);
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

// Reference: the golden trajectory (full Newton). Modified Newton converges
// each step to the same residual test, so the two discrete solutions differ per step by at
// most the accepted residual (scaled 1e-10, typically 1e-13), which the flutter transient
// then amplifies (the growth from the 0.1 m/s start to the 5.6 mm cycle). Measured: 8.3e-11
// relative to the peak. The bound 1e-9 allows a factor 12 over that and still catches steps
// accepted too early: the same run with the Newton tolerance 1e-8 deviates by 1.3e-9 (and
// 2.1e-8 at 1e-7), which fails it.
// The work: full Newton takes 2.0 corrections and 2.0 factorizations per step here
// (beam-fem BENCHMARKS.md); reusing the tangent may add a few corrections (measured 2.11 per
// step, 0.99 factorizations), bounded at 2.2 so that a reuse that stalls is noticed.
#[test]
fn modified_newton_stays_on_the_golden_trajectory() {
    let golden: Golden = serde_json::from_str(include_str!("data/flutter_golden_20.json")).unwrap();
    let mut sim = flutter_simulator(golden.elements, true);
    let y: Vec<f64> = (0..golden.samples)
        .map(|_| sim.step(0.0, 0.0).unwrap())
        .collect();
    let e = relative_error(&y, &golden.y);
    let (steps, corrections) = sim.newton_statistics();
    let factorizations = sim.tangent_factorizations();
    assert!(e <= 1e-9, "relative deviation {e:e} > 1e-9");
    assert!(
        factorizations < corrections,
        "{factorizations} of {corrections}"
    );
    let per_step = corrections as f64 / steps as f64;
    assert!(per_step <= 2.2, "{per_step} corrections per step");
}
