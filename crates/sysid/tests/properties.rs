//! Seeded property tests (proptest with a fixed ChaCha seed and no failure persistence, so
//! every run checks the same cases).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use sysid::{sweep, ArxModel, IoData, SweepOptions};

fn runner(cases: u32, seed: u8) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// A stable order-2 ARX model from a pole pair r e^{±iθ} and random b, delay, feedthrough.
fn model_strategy() -> impl Strategy<Value = ArxModel> {
    (
        0.2f64..0.95,
        0.05f64..3.0,
        proptest::collection::vec(-2.0f64..2.0, 3),
        0usize..=2,
        any::<bool>(),
    )
        .prop_map(|(r, th, b, delay, feedthrough)| ArxModel {
            // q² − a_1 q − a_0 = q² − 2r cos θ q + r²
            a: vec![-r * r, 2.0 * r * th.cos()],
            b: if feedthrough { b } else { b[..2].to_vec() },
            delay,
            dt: 1e-3,
        })
}

/// Deterministic, persistently exciting input (a hash of k, not a linear recurrence).
fn input(len: usize) -> Vec<f64> {
    (0..len)
        .map(|k| ((k as f64 * 12.9898).sin() * 43758.5453).fract() - 0.5)
        .collect()
}

// Reference: the generating model. Noise-free data from a true order-2 model satisfy the
// order-2 regression exactly; with |b| ≤ 2 and poles inside radius 0.95 the regressor's
// condition number stays moderate, so the recovered θ is exact to rounding; 1e-9 is the issue's
// bound. (A random b could cancel a pole, making the regressor rank deficient; the seeded cases
// do not, and the test would fail loudly — not silently — if one did.)
#[test]
fn sweep_recovers_random_stable_models_exactly() {
    runner(64, 7)
        .run(&model_strategy(), |truth| {
            let u = input(600);
            let y = truth.simulate(&u, &[0.0; 600]);
            let data = IoData::new(u, y, truth.dt).unwrap();
            let options = SweepOptions {
                max_order: 2,
                delay: truth.delay,
                feedthrough: truth.feedthrough(),
                ..Default::default()
            };
            let result = sweep(&data, None, &options).unwrap();
            let fit = result.fit(2).unwrap();
            for (x, r) in fit.model.theta().iter().zip(truth.theta()) {
                prop_assert!((x - r).abs() < 1e-9, "{x} vs {r} for {truth:?}");
            }
            prop_assert!(fit.stable);
            Ok(())
        })
        .unwrap();
}
