//! Generalized-α steps per second vs element count, flutter scenario (paper §IV.B: full
//! piston theory at λ = 600, μ = 0.1, M∞ = 8, stretching on, T_s = 1 ms), on a developed limit
//! cycle so that Newton works on the nonlinear terms. One iteration = one sample of
//! `SUBSTEPS` generalized-α steps; criterion's throughput is reported in steps.

use beam_fem::{Model, ModelConfig, Simulator};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

const SUBSTEPS: usize = 10;

fn flutter_simulator(elements: usize) -> Simulator {
    let mut cfg = ModelConfig::default();
    cfg.beam.elements = elements;
    cfg.aero.enabled = true;
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg.sampling.dt = 1e-3;
    cfg.sampling.substeps = SUBSTEPS;
    let mut sim = Simulator::new(&cfg).expect("flutter scenario is valid");
    // Smooth start, the same on every mesh: the first in-vacuo mode with a 0.1 m/s tip
    // velocity (a point impulse is mesh-dependent, v₀ = M⁻¹f_c·I grows like 1/h at x_c).
    let mut structural = cfg.clone();
    structural.aero.enabled = false;
    let shape = Model::new(&structural)
        .and_then(|m| m.modes(1))
        .expect("modes")
        .shapes
        .remove(0);
    let tip = shape[shape.len() - 2];
    let off = shape.len() - sim.model().ndof();
    let v: Vec<f64> = shape[off..].iter().map(|x| 0.1 * x / tip).collect();
    sim.restart(&vec![0.0; v.len()], &v).expect("restart");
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
