//! Modified against full Newton on the sampled-data simulation of `aeroctl reproduce` (the
//! default model: 20 elements, T_s = 5 ms with 100 generalized-α substeps, stretching on) at
//! the paper's flutter condition (full piston theory, λ = 600, μ = 0.1), driven by a
//! disturbance `w_k = 10 sin(0.3 k)` N/m from a 0.1 m/s first-mode start:
//! corrections and factorizations per step, thread-independent CPU seconds of each run
//! (`std::time::Instant` of the loop; run it on an idle core), and the largest deviation of
//! the modified run's output from the full run's, and of both from full Newton at the
//! tolerance 1e-12 (the discrete solution's own uncertainty at 1e-10), relative to the peak.
//!
//! `cargo run --release -p beam-fem --example newton_reuse -- [SAMPLES] [REPEATS] [structural]`
//! (`structural`: aerodynamics off, the harmonic case's open loop)

use beam_fem::{ModelConfig, Simulator};
use std::time::Instant;

/// The trajectory `y_k`, the seconds of the loop, and (steps, corrections, factorizations).
fn run(
    modified: bool,
    samples: usize,
    tol: f64,
    aero: bool,
) -> (Vec<f64>, f64, (usize, usize, usize)) {
    let mut cfg = ModelConfig::default();
    cfg.aero.enabled = aero;
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg.integrator.modified_newton = modified;
    cfg.integrator.newton_tol = tol;
    let mut sim = Simulator::new(&cfg).expect("model");
    sim.set_initial_modal_velocity(1, 0.1).expect("start");
    let t0 = Instant::now();
    let y: Vec<f64> = (0..samples)
        .map(|k| sim.step(0.0, 10.0 * (0.3 * k as f64).sin()).expect("step"))
        .collect();
    let secs = t0.elapsed().as_secs_f64();
    let (steps, corrections) = sim.newton_statistics();
    (y, secs, (steps, corrections, sim.tangent_factorizations()))
}

fn main() {
    let arg = |i: usize, default: usize| {
        std::env::args()
            .nth(i)
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let (samples, repeats) = (arg(1, 2000), arg(2, 3));
    let aero = std::env::args().nth(3).is_none_or(|s| s != "structural");
    let mut best = [f64::INFINITY; 2];
    let mut out = Vec::new();
    // interleaved full, modified, full, … so that a change of machine load hits both
    for _ in 0..repeats {
        for (i, modified) in [false, true].into_iter().enumerate() {
            let (y, secs, stats) = run(modified, samples, 1e-10, aero);
            best[i] = best[i].min(secs);
            if out.len() < 2 {
                out.push((y, stats));
            }
        }
    }
    for (i, name) in ["full Newton", "modified Newton"].iter().enumerate() {
        let (steps, corrections, factorizations) = out[i].1;
        println!(
            "{name}: {steps} steps, {:.3} corrections and {:.3} factorizations per step, best of {repeats} {:.3} s",
            corrections as f64 / steps as f64,
            factorizations as f64 / steps as f64,
            best[i]
        );
    }
    let peak = out[0].0.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    let dev = out[0]
        .0
        .iter()
        .zip(&out[1].0)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    // the trajectory's own sensitivity to the Newton tolerance: full Newton at 1e-12
    let (tight, _, _) = run(false, samples, 1e-12, aero);
    let deviation = |y: &[f64]| {
        y.iter()
            .zip(&tight)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
    };
    println!(
        "against full Newton at tolerance 1e-12: full {:.2e}, modified {:.2e} (relative to the peak)",
        deviation(&out[0].0) / peak,
        deviation(&out[1].0) / peak
    );
    println!(
        "modified/full time {:.3}; largest |y_modified − y_full| / peak |y| = {:.2e} (peak {peak:.4e} m)",
        best[1] / best[0],
        dev / peak
    );
}
