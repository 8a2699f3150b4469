//! Generalized-α steps per second vs element count, flutter scenario (paper §IV.B: full
//! piston theory at λ = 600, μ = 0.1, M∞ = 8, stretching on, T_s = 1 ms), on a developed limit
//! cycle so that Newton works on the nonlinear terms. One iteration = one sample of
//! `SUBSTEPS` generalized-α steps; criterion's throughput is reported in steps.

use beam_fem::Simulator;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

#[path = "../tests/common/flutter_workload.rs"]
mod flutter_workload;
use flutter_workload::{flutter_config, started, SUBSTEPS};

fn flutter_simulator(elements: usize) -> Simulator {
    let mut sim = started(&flutter_config(elements)).expect("flutter scenario is valid");
    // 0.5 s: the flutter oscillation has grown to its mm-size limit cycle.
    for _ in 0..500 {
        sim.step(0.0, 0.0).expect("flutter run");
    }
    sim
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("generalized_alpha_flutter");
    for elements in [20, 200, 2000] {
        let mut sim = flutter_simulator(elements);
        group.throughput(Throughput::Elements(SUBSTEPS as u64));
        group.bench_with_input(BenchmarkId::from_parameter(elements), &elements, |b, _| {
            b.iter(|| sim.step(0.0, 0.0).expect("step"))
        });
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
