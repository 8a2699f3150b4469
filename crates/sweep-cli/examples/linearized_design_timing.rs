//! Wall-clock of the model-based design path on the default flutter scenario (issue #15 target:
//! ≤ 1 s): FEM assembly + linearization + exact ZOH discretization, balanced truncation of the
//! stable part with the unstable pair kept, limits, H∞ synthesis (`design_linearized`), at the
//! default Hankel tolerance and at the forced order 14. Prints median and worst of `RUNS`.
//!
//! `cargo run --release -p sweep-cli --example linearized_design_timing`

use std::time::Instant;
use sweep_cli::design::design_linearized;
use sweep_cli::Scenario;

const RUNS: usize = 11;

fn main() {
    lti::sequential_dense_kernels();
    for extra in [None, Some("synthesis.order=14")] {
        let mut o = vec!["identification.method=linearized".to_string()];
        o.extend(extra.map(str::to_string));
        let s = Scenario::load("flutter", &o).unwrap();
        let mut t: Vec<f64> = (0..RUNS)
            .map(|_| {
                let start = Instant::now();
                let (m, d) = design_linearized(&s).unwrap();
                std::hint::black_box((m.order, d.controller_order));
                start.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        let (m, d) = design_linearized(&s).unwrap();
        println!(
            "{:<22} model order {:>2} of {}, controller order {:>2}: median {:.1} ms, worst {:.1} ms ({RUNS} runs)",
            extra.unwrap_or("hsv_tolerance = 1e-3"),
            m.order,
            m.full_order,
            d.controller_order,
            1e3 * t[RUNS / 2],
            1e3 * t[RUNS - 1]
        );
    }
}
