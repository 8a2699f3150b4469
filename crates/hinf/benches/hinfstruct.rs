//! `hinfstruct` on the harmonic case's design plants at the actuator locations
//! x_c = 0.5, 0.7, 0.9, 1.0 m (`benches/data/harmonic-4-plants.json`, written by
//! `cargo run --release -p sweep-cli --example robust_plants`), on one core: the issue's
//! target is ≤ 2 s for order 4 over the 4 plants. Also the scaling with the order k and the
//! number of plants N (BENCHMARKS.md).

use criterion::{criterion_group, criterion_main, Criterion};
use hinf::{hinfstruct, GeneralizedPlant, HinfstructOptions, PlantFile};

fn plants() -> Vec<GeneralizedPlant> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/data/harmonic-4-plants.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let files: Vec<PlantFile> = serde_json::from_str(&text).unwrap();
    files
        .iter()
        .map(|f| GeneralizedPlant::new(f.to_state_space().unwrap(), 1, 1).unwrap())
        .collect()
}

fn bench(c: &mut Criterion) {
    lti::sequential_dense_kernels();
    let all = plants();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let opts = HinfstructOptions::default();
    let mut g = c.benchmark_group("hinfstruct_harmonic");
    g.sample_size(10);
    for (k, n) in [(4, 4), (2, 4), (6, 4), (4, 1), (4, 2)] {
        let ps = &all[all.len() - n..];
        let r = pool.install(|| hinfstruct(ps, k, &opts).unwrap());
        eprintln!(
            "k = {k}, N = {n}: gamma {:.6} start {} iterations {} evaluations {}",
            r.gamma,
            r.starts[r.winning_start].kind,
            r.iterations,
            r.starts.iter().map(|s| s.evaluations).sum::<usize>()
        );
        g.bench_function(format!("order_{k}_plants_{n}_one_thread"), |b| {
            b.iter(|| pool.install(|| hinfstruct(std::hint::black_box(ps), k, &opts).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
