//! Full γ search to relative 1e-6 on a 17-state lightly damped discrete plant (7 modes,
//! ζ = 0.02, plus the paper's W_y (2 states) and W_u (1 state), weighted interconnection,
//! singular D12 = D21 = 0 handled by the exact shift). Reference: slycot's SB10DD in a Python
//! bisection ≈ 0.17 s for this size (5.7 ms per call), see BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use hinf::{hinfsyn, weighted, HinfsynOptions, Weight};
use lti::SampleTime;

#[path = "../tests/common/plants.rs"]
mod plants;

fn bench(c: &mut Criterion) {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    let g = plants::modal_plant(7, dt);
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    assert_eq!(p.nstates(), 17);
    let opts = HinfsynOptions::default();
    let r = hinfsyn(&p.sys, 1, 1, &opts).unwrap();
    eprintln!(
        "17-state plant: gamma {} bracket {:?} iterations {} closed-loop norm {}",
        r.gamma, r.gamma_bracket, r.iterations, r.closed_loop_norm
    );
    c.bench_function("hinfsyn_17_states_rel_tol_1e-6", |b| {
        b.iter(|| hinfsyn(std::hint::black_box(&p.sys), 1, 1, &opts).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
