//! `hinfsyn` with the default options on plants of issue 12's seeded random suite
//! (tests/common/random_plants.rs), one per way the γ search ends: the full-information
//! bound closes the bracket (#01), Newton on the coupling function from just above the
//! bound (#00, #34: both Riccati equations admissible there) or from above (#09, #24: the
//! X-equation is lost above the bound), the exact shift (#05) and the ε-series (#47, a
//! 2-state flexible plant, where slycot's single regularized bisection is cheapest). The
//! side-by-side ratios against slycot's verified SB10DD bisection over all 80 plants are
//! `benches/random_suite_slycot.py`'s; BENCHMARKS.md has both.
use criterion::{criterion_group, criterion_main, Criterion};
use hinf::{hinfsyn, HinfsynOptions};

#[path = "../tests/common/random_plants.rs"]
mod random_plants;

fn bench(c: &mut Criterion) {
    lti::sequential_dense_kernels();
    let opts = HinfsynOptions::default();
    let mut group = c.benchmark_group("random_suite");
    for index in [0, 1, 5, 9, 24, 34, 47] {
        let p = random_plants::suite_plant(index, random_plants::SUITE_SEED);
        let r = hinfsyn(&p.sys, p.nmeas, p.ncon, &opts).unwrap();
        eprintln!(
            "{}: route {} gamma {} steps {}",
            p.label(),
            r.route,
            r.gamma,
            r.iterations
        );
        group.bench_function(format!("plant_{index:02}_n{}", p.sys.nstates()), |b| {
            b.iter(|| hinfsyn(std::hint::black_box(&p.sys), p.nmeas, p.ncon, &opts).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
