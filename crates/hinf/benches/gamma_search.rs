//! Full γ search to relative 1e-6 on a 17-state lightly damped discrete plant (7 modes,
//! ζ = 0.02, plus the paper's W_y (2 states) and W_u (1 state), weighted interconnection,
//! singular D12 = D21 = 0 handled by the exact shift). Reference: slycot's SB10DD in a Python
//! bisection ≈ 0.17 s for this size (5.7 ms per call), see BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use hinf::{hinfsyn, HinfsynOptions};

#[path = "../tests/common/plants.rs"]
mod plants;

fn bench(c: &mut Criterion) {
    // as the aeroctl CLI and Python module run it (faer's rayon dispatch of small products
    // costs more than the arithmetic: 5.8 instead of 3.7 ms here, BENCHMARKS.md)
    lti::sequential_dense_kernels();
    let sys = plants::benchmark_plant();
    assert_eq!(sys.nstates(), 17);
    if let Ok(path) = std::env::var("HINF_EXPORT_PLANT") {
        export(&sys, &path);
    }
    let opts = HinfsynOptions::default();
    let r = hinfsyn(&sys, 1, 1, &opts).unwrap();
    eprintln!(
        "17-state plant: gamma {} bracket {:?} iterations {} closed-loop norm {}",
        r.gamma, r.gamma_bracket, r.iterations, r.closed_loop_norm
    );
    c.bench_function("hinfsyn_17_states_rel_tol_1e-6", |b| {
        b.iter(|| hinfsyn(std::hint::black_box(&sys), 1, 1, &opts).unwrap())
    });
}

/// Write the plant and its exact one-sample shift (the regular problem SB10DD is given by
/// `slycot_bisection.py`) as JSON, so that the Python reference solves exactly this plant.
fn export(sys: &lti::StateSpace, path: &str) {
    let gp = hinf::GeneralizedPlant::new(sys.clone(), 1, 1).unwrap();
    let (shifted, rows, cols) = hinf::regularize::shift_regularize(&gp).unwrap();
    let mat = |m: &faer::Mat<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
            .collect()
    };
    let ss = |s: &lti::StateSpace| serde_json::json!({"a": mat(&s.a), "b": mat(&s.b), "c": mat(&s.c), "d": mat(&s.d)});
    let doc = serde_json::json!({
        "description": "benches/gamma_search.rs plant: 7 modes (zeta = 0.02, dt = 0.005) with the paper's W_y, W_u, weighted interconnection; 'shifted' is hinf::regularize::shift_regularize of 'plant'",
        "dt": 0.005, "nmeas": 1, "ncon": 1,
        "output_shifts": rows, "input_shifts": cols,
        "plant": ss(sys), "shifted": ss(&shifted.sys),
    });
    std::fs::write(path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    eprintln!("plant written to {path}");
}

criterion_group!(benches, bench);
criterion_main!(benches);
