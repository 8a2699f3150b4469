//! Time the flutter scenario's generalized-α steps (the benchmark's workload, as a plain
//! program for profilers):
//! `cargo run --release -p beam-fem --example flutter_steps -- ELEMENTS [SAMPLES] [NEWTON_TOL]`.

use beam_fem::{Model, ModelConfig, Simulator};
use std::time::Instant;

fn main() -> Result<(), beam_fem::FemError> {
    let elements: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let mut cfg = ModelConfig::default();
    cfg.beam.elements = elements;
    cfg.aero.enabled = true;
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg.sampling.dt = 1e-3;
    cfg.sampling.substeps = 10;
    if let Some(tol) = std::env::args().nth(3).and_then(|s| s.parse().ok()) {
        cfg.integrator.newton_tol = tol;
    }
    let mut sim = Simulator::new(&cfg)?;
    // Smooth start: the first in-vacuo mode with a 0.1 m/s tip velocity (a point impulse
    // is mesh-dependent: v₀ = M⁻¹f_c·I grows like 1/h at x_c).
    let mut structural = cfg.clone();
    structural.aero.enabled = false;
    let shape = Model::new(&structural)?.modes(1)?.shapes.remove(0);
    let tip = shape[shape.len() - 2];
    let off = shape.len() - sim.model().ndof();
    let v: Vec<f64> = shape[off..].iter().map(|x| 0.1 * x / tip).collect();
    sim.restart(&vec![0.0; v.len()], &v)?;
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
