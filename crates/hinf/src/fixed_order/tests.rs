//! Tests of `hinfstruct` with analytic references (the published examples are in
//! `tests/fixed_order.rs`).
use super::*;
use crate::linalg::zeros;
use faer::Mat;
use lti::SampleTime;

/// `x⁺ = a x + w + u`, `z = [x; r u]`, `y = x`: with static `u = k y` the closed loop is
/// `T(z) = [1; r k] / (z − (a + k))`, whose norm is the value at `z = ±1`,
/// $$ f(k) = \frac{\sqrt{1 + r^2 k^2}}{1 - |a + k|}. $$
fn scalar_plant(a: f64, r: f64) -> GeneralizedPlant {
    let m = |r: usize, c: usize, v: &[f64]| Mat::from_fn(r, c, |i, j| v[i * c + j]);
    let sys = StateSpace::new(
        m(1, 1, &[a]),
        m(1, 2, &[1.0, 1.0]),
        m(3, 1, &[1.0, 0.0, 1.0]),
        m(3, 2, &[0.0, 0.0, 0.0, r, 0.0, 0.0]),
        SampleTime::Discrete(0.1),
    )
    .unwrap();
    GeneralizedPlant::new(sys, 1, 1).unwrap()
}

// Reference (analytic): for a + k ≥ 0, f'(k) = 0 ⇔ r² k (1 − a) + 1 = 0, so with a = 0.9,
// r = 10: k* = −1/(r²(1 − a)) = −0.1 and f* = √2 / 0.2 = 7.0710678… (a smooth minimum).
// Tolerance 1e-8 relative on f: the run stops at opt_tol = 1e-6 on the gradient, and near a
// smooth minimum f − f* is of the order of the squared gradient.
#[test]
fn static_feedback_smooth_analytic_optimum() {
    let p = scalar_plant(0.9, 10.0);
    let r = hinfstruct(&[p], 0, &HinfstructOptions::default()).unwrap();
    let fstar = 2f64.sqrt() / 0.2;
    assert!(
        (r.gamma - fstar).abs() <= 1e-8 * fstar,
        "{} vs {fstar}",
        r.gamma
    );
    assert!(
        (r.controller.d[(0, 0)] + 0.1).abs() <= 1e-4,
        "{:?}",
        r.controller.d
    );
}

// Reference (analytic): plants a = 0.9 and a = −0.9 with r = 10 and one static gain. For
// k < 0 the second plant's norm is larger and falls with k, for k > 0 the first one's is
// larger and rises, so the max has its minimum at the kink k = 0, f = 1/(1 − 0.9) = 10 — a
// nonsmooth optimum (two active plants). To 1e-4.
#[test]
fn two_plants_nonsmooth_analytic_optimum() {
    let plants = [scalar_plant(0.9, 10.0), scalar_plant(-0.9, 10.0)];
    let r = hinfstruct(&plants, 0, &HinfstructOptions::default()).unwrap();
    assert!((r.gamma - 10.0).abs() <= 1e-4 * 10.0, "{}", r.gamma);
    assert!(r.controller.d[(0, 0)].abs() <= 1e-4, "{:?}", r.controller.d);
    // both plants active, equal to the tolerance
    let (n0, n1) = (r.plants[0].closed_loop_norm, r.plants[1].closed_loop_norm);
    assert!((n0 - n1).abs() <= 1e-4 * 10.0, "{n0} {n1}");
}

// Reference: the same thread-count-independence the sweeps guarantee — one thread and four
// threads give the same controller bits.
#[test]
fn same_bits_for_any_thread_count() {
    let plants = [scalar_plant(0.9, 10.0), scalar_plant(0.5, 3.0)];
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| hinfstruct(&plants, 1, &HinfstructOptions::default()).unwrap())
    };
    let (a, b) = (run(1), run(4));
    let bits = |k: &StateSpace| {
        let mut v = Vec::new();
        for m in [&k.a, &k.b, &k.c, &k.d] {
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    v.push(m[(i, j)].to_bits());
                }
            }
        }
        v
    };
    assert_eq!(bits(&a.controller), bits(&b.controller));
    assert_eq!(a.gamma.to_bits(), b.gamma.to_bits());
    assert_eq!(a.winning_start, b.winning_start);
}

#[test]
fn mismatched_plants_are_rejected() {
    let p = scalar_plant(0.9, 10.0);
    let mut q = scalar_plant(0.5, 1.0);
    q.sys.sample_time = SampleTime::Discrete(0.2);
    let e = hinfstruct(&[p.clone(), q], 0, &HinfstructOptions::default()).unwrap_err();
    assert!(e.to_string().contains("plant 1 has sample time"), "{e}");
    // a plant with another number of performance outputs
    let sys = StateSpace::new(
        p.sys.a.clone(),
        p.sys.b.clone(),
        Mat::from_fn(2, 1, |_, _| 1.0),
        zeros(2, 2),
        p.sys.sample_time,
    )
    .unwrap();
    let q = GeneralizedPlant::new(sys, 1, 1).unwrap();
    let e = hinfstruct(&[p, q], 0, &HinfstructOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("nz (performance outputs) = 1"),
        "{e}"
    );
    let e = hinfstruct(&[], 0, &HinfstructOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no plant"), "{e}");
}

// Reference (analytic): x⁺ = 2x + w + u with y = x and plant 2: x⁺ = 2x + w − u. A static
// gain k stabilizes the first for k ∈ (−3, −1) and the second for k ∈ (1, 3): no common
// static controller exists, so the search must fail with the named error and the best
// spectral radius (≥ 1; the best compromise k = 0 gives 2).
#[test]
fn no_common_stabilizing_controller_is_reported() {
    let m = |r: usize, c: usize, v: &[f64]| Mat::from_fn(r, c, |i, j| v[i * c + j]);
    let plant = |b2: f64| {
        let sys = StateSpace::new(
            m(1, 1, &[2.0]),
            m(1, 2, &[1.0, b2]),
            m(2, 1, &[1.0, 1.0]),
            zeros(2, 2),
            SampleTime::Discrete(0.1),
        )
        .unwrap();
        GeneralizedPlant::new(sys, 1, 1).unwrap()
    };
    let e = hinfstruct(&[plant(1.0), plant(-1.0)], 0, &HinfstructOptions::default()).unwrap_err();
    match e {
        HinfError::NoStabilizingController {
            order,
            best_spectral_radius,
            ..
        } => {
            assert_eq!(order, 0);
            assert!(best_spectral_radius >= 1.0, "{best_spectral_radius}");
        }
        e => panic!("unexpected {e}"),
    }
}
