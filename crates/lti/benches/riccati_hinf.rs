//! DARE and H∞-norm timings at 8, 17 and 40 states (the sizes of the paper's weighted plants
//! and of larger FEM-based models), and the H∞ norm of a 34-state discrete closed loop (the
//! final verification of crate hinf's γ search). Run:
//! `cargo bench -p lti --bench riccati_hinf -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lti::{
    c2d, dare, dare_with, hinf_norm, Discretization, Mat, RiccatiMethod, RiccatiOptions,
    SampleTime, StateSpace,
};
use std::hint::black_box;

/// A lightly damped modal model (ζ = 0.01, modes spread over 5…500 rad/s; one real pole when
/// n is odd), two inputs and two outputs, ZOH-discretized at dt = 1 ms — the shape of the
/// identified and weighted aeroelastic plants.
fn modal_plant(n: usize) -> StateSpace {
    let mut a = Mat::<f64>::zeros(n, n);
    let modes = n / 2;
    for k in 0..modes {
        let w = 5.0 * (100.0f64).powf(k as f64 / (modes.max(2) - 1) as f64);
        let z = 0.01;
        let i = 2 * k;
        a[(i, i + 1)] = 1.0;
        a[(i + 1, i)] = -w * w;
        a[(i + 1, i + 1)] = -2.0 * z * w;
    }
    if n % 2 == 1 {
        a[(n - 1, n - 1)] = -20.0;
    }
    let b = Mat::from_fn(n, 2, |i, j| {
        if (i + j) % 2 == 1 {
            1.0 + 0.1 * i as f64
        } else {
            0.3
        }
    });
    let c = Mat::from_fn(2, n, |i, j| {
        if (i + j) % 2 == 0 {
            1.0
        } else {
            0.05 * j as f64
        }
    });
    let d = Mat::<f64>::zeros(2, 2);
    let sys = StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap();
    c2d(&sys, 1e-3, Discretization::Zoh).unwrap()
}

#[path = "data/closed_loop_34.rs"]
mod closed_loop_34;
use closed_loop_34::closed_loop_34;

fn bench(c: &mut Criterion) {
    // as the aeroctl CLI and Python module run (faer on the calling thread, see
    // `lti::sequential_dense_kernels`)
    lti::sequential_dense_kernels();
    let mut g = c.benchmark_group("dare_lqr");
    for &n in &[8usize, 17, 40] {
        let p = modal_plant(n);
        let q = p.c.transpose() * &p.c + Mat::<f64>::identity(n, n) * faer::Scale(1e-3);
        let r = Mat::<f64>::identity(2, 2);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| {
                dare(
                    black_box(p.a.as_ref()),
                    p.b.as_ref(),
                    q.as_ref(),
                    r.as_ref(),
                    None,
                )
                .unwrap()
            })
        });
    }
    g.finish();
    // The indefinite DARE of discrete H∞ (R = diag(I, −γ²I)), γ = 2‖G‖∞.
    let mut g = c.benchmark_group("dare_hinf_indefinite");
    for &n in &[8usize, 17, 40] {
        let p = modal_plant(n);
        let gamma = 2.0 * hinf_norm(&p, 1e-8).unwrap().value;
        let b = Mat::from_fn(
            n,
            4,
            |i, j| if j < 2 { p.b[(i, j)] } else { p.b[(i, j - 2)] },
        );
        let q = p.c.transpose() * &p.c;
        let r = Mat::from_fn(4, 4, |i, j| {
            if i != j {
                0.0
            } else if i < 2 {
                1.0
            } else {
                -gamma * gamma
            }
        });
        g.bench_with_input(BenchmarkId::new("qz", n), &n, |bch, _| {
            bch.iter(|| {
                dare(
                    black_box(p.a.as_ref()),
                    b.as_ref(),
                    q.as_ref(),
                    r.as_ref(),
                    None,
                )
                .unwrap()
            })
        });
        // The same equation by structure-preserving doubling (what hinf tries first).
        let doubling = RiccatiOptions {
            method: RiccatiMethod::Doubling,
            ..RiccatiOptions::default()
        };
        g.bench_with_input(BenchmarkId::new("doubling", n), &n, |bch, _| {
            bch.iter(|| {
                dare_with(
                    black_box(p.a.as_ref()),
                    b.as_ref(),
                    q.as_ref(),
                    r.as_ref(),
                    None,
                    &doubling,
                )
                .unwrap()
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("hinf_norm_discrete");
    for &n in &[8usize, 17, 40] {
        let p = modal_plant(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
            bch.iter(|| hinf_norm(black_box(&p), 1e-8).unwrap())
        });
    }
    // hinf's final check of its γ search, at the tolerance it uses.
    let cl = closed_loop_34();
    g.bench_function("closed_loop_34", |bch| {
        bch.iter(|| hinf_norm(black_box(&cl), 1e-9).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
