//! Write the flutter-scenario reference trajectory that `tests/golden.rs` compares against:
//! `cargo run --release -p beam-fem --example flutter_golden -- [ELEMENTS] [SAMPLES] > FILE`.
//!
//! The workload is the benchmark's (`benches/steps.rs`): full piston theory at λ = 600,
//! μ = 0.1, M∞ = 8, stretching on, T_s = 1 ms with 10 generalized-α substeps, started from the
//! first in-vacuo mode with a 0.1 m/s tip velocity. The output (JSON, every float printed in
//! its shortest round-trip form, so the file is exact) holds the measured tip displacement
//! after every sample and the final state (u, u̇). The committed file
//! `tests/data/flutter_golden_20.json` was produced with `20 600` at the commit named in it.

#[path = "../tests/common/flutter_workload.rs"]
mod flutter_workload;
use flutter_workload::{flutter_config, started};

fn main() -> Result<(), beam_fem::FemError> {
    let arg = |k: usize, default: usize| {
        std::env::args()
            .nth(k)
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let (elements, samples) = (arg(1, 20), arg(2, 600));
    let mut sim = started(&flutter_config(elements))?;
    let mut y = Vec::with_capacity(samples);
    for _ in 0..samples {
        y.push(sim.step(0.0, 0.0)?);
    }
    let out = serde_json::json!({
        "scenario": "flutter: full piston theory lambda=600 mu=0.1 M=8, stretching on, \
                     dt=1e-3 s, 10 substeps, first mode with 0.1 m/s tip velocity",
        "commit": std::env::var("GOLDEN_COMMIT").unwrap_or_else(|_| "unknown".into()),
        "elements": elements,
        "samples": samples,
        "y": y,
        "u": sim.displacement(),
        "v": sim.velocity(),
    });
    println!("{out}");
    Ok(())
}
