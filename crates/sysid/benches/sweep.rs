//! ARX order sweep n = 1..20 on T = 10⁴ samples (issue 4). Compare with
//! `benches/numpy_reference.py` (numpy lstsq looped over the orders, same data generation).
//!
//! Run: `cargo bench -p sysid --bench sweep -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use faer::Par;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;
use common::{gaussian, simulate, two_mode_system, up_to};
use sysid::{fit_arx, sweep, sweep_with, ArxStructure, IoData};

const T: usize = 10_000;
const N_MAX: usize = 20;

/// The two-mode 4th-order system of `tests/identification.rs` (poles 0.98 e^{±0.2i},
/// 0.95 e^{±0.9i}), Gaussian input σ = 1, white output noise σ = 0.01.
fn record(seed: u64) -> IoData {
    let (a, b) = two_mode_system();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = gaussian(&mut rng, T, 1.0);
    let v = gaussian(&mut rng, T, 0.01);
    let y = simulate(&a, &b, &u, &vec![0.0; T], &v);
    IoData::new(u, y, 1e-3).unwrap()
}

fn bench(c: &mut Criterion) {
    let estimation = record(1);
    let validation = record(2);
    let options = up_to(N_MAX);
    let mut group = c.benchmark_group("arx_sweep_1_20_T1e4");
    // What numpy's loop computes: θ and J for every order.
    group.bench_function("sweep", |bch| {
        bch.iter(|| sweep(black_box(&estimation), None, &options).unwrap())
    });
    // The same with the factorization's row segments on two rayon threads (identical result).
    group.bench_function("sweep_2_threads", |bch| {
        bch.iter(|| sweep_with(black_box(&estimation), None, &options, Par::rayon(2)).unwrap())
    });
    // Plus the free-run validation on another 10⁴ samples for every order.
    group.bench_function("sweep_with_validation", |bch| {
        bch.iter(|| sweep(black_box(&estimation), Some(&validation), &options).unwrap())
    });
    // The baseline the sweep replaces: a fresh build + QR for each order.
    group.bench_function("independent_fits", |bch| {
        bch.iter(|| {
            for order in 1..=N_MAX {
                let s = ArxStructure {
                    order,
                    ..Default::default()
                };
                black_box(fit_arx(black_box(&estimation), None, &s, None).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
