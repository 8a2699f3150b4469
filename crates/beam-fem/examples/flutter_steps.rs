//! Time the flutter scenario's generalized-α steps (the benchmark's workload, as a plain
//! program for profilers):
//! `cargo run --release -p beam-fem --example flutter_steps -- ELEMENTS [SAMPLES] [NEWTON_TOL]`.

#[path = "../tests/common/flutter_workload.rs"]
mod flutter_workload;
use flutter_workload::{flutter_config, started};
use std::time::Instant;

fn main() -> Result<(), beam_fem::FemError> {
    let elements: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let mut cfg = flutter_config(elements);
    if let Some(tol) = std::env::args().nth(3).and_then(|s| s.parse().ok()) {
        cfg.integrator.newton_tol = tol;
    }
    let mut sim = started(&cfg)?;
    let samples: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let start = Instant::now();
    let mut peak = 0.0_f64;
    for _ in 0..samples {
        peak = peak.max(sim.step(0.0, 0.0)?.abs());
    }
    let secs = start.elapsed().as_secs_f64();
    let (steps, corrections) = sim.newton_statistics();
    println!(
        "{elements} elements: {steps} steps in {secs:.3} s = {:.0} steps/s, {:.2} Newton corrections/step, peak |y| = {peak:.3e} m",
        steps as f64 / secs,
        corrections as f64 / steps as f64
    );
    Ok(())
}
