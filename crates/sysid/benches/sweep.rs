//! ARX order sweep n = 1..20 on T = 10⁴ samples (issue 4). Compare with
//! `benches/numpy_reference.py` (numpy lstsq looped over the orders, same data generation).
//!
//! Run: `cargo bench -p sysid --bench sweep -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use faer::Par;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::hint::black_box;
use sysid::{fit_arx, sweep, sweep_with, ArxStructure, IoData, SweepOptions};

const T: usize = 10_000;
const N_MAX: usize = 20;

/// The two-mode 4th-order system of `tests/identification.rs` (poles 0.98 e^{±0.2i},
/// 0.95 e^{±0.9i}), Gaussian input σ = 1, white output noise σ = 0.01.
fn record(seed: u64) -> IoData {
    let pair = |r: f64, th: f64| [r * r, -2.0 * r * th.cos()];
    let (p, q) = (pair(0.98, 0.2), pair(0.95, 0.9));
    let monic = [
        p[0] * q[0],
        p[1] * q[0] + q[1] * p[0],
        p[0] + q[0] + p[1] * q[1],
        p[1] + q[1],
    ];
    let a: Vec<f64> = monic.iter().map(|c| -c).collect();
    let b = [0.3, -0.2, 0.5, 1.0];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let u: Vec<f64> = (0..T).map(|_| normal.sample(&mut rng)).collect();
    let mut y = vec![0.0; T];
    for k in 0..T - 4 {
        y[k + 4] = (0..4).map(|i| a[i] * y[k + i] + b[i] * u[k + i]).sum();
    }
    let y = y
        .iter()
        .map(|y| y + 0.01 * normal.sample(&mut rng))
        .collect();
    IoData::new(u, y, 1e-3).unwrap()
}

fn bench(c: &mut Criterion) {
    let estimation = record(1);
    let validation = record(2);
    let options = SweepOptions {
        max_order: N_MAX,
        ..Default::default()
    };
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
