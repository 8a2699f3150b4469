//! Seeded property tests: every controller `hinfsyn` returns stabilizes its plant and
//! achieves its γ; the paper-style singular problem is solved through the exact shift.

mod common;
use common::plants::{modal_plant, paper_weighted};
use faer::{c64, Mat};
use hinf::{hinfsyn, HinfsynOptions};
use lti::{hinf_norm, SampleTime, StateSpace};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random discrete plant: n states with A scaled to spectral radius in [0.5, 1.3] (some
/// open-loop unstable), one control, one measurement, D12 = [0; 1] and D21 = [0, 1] so that
/// the regular-problem assumptions hold generically.
fn random_plant(rng: &mut ChaCha8Rng) -> StateSpace {
    let n = rng.random_range(1..=5);
    let (m1, p1) = (2, 2);
    let mut a = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
    let rho = a
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
        .max(1e-3);
    let target = rng.random_range(0.5..1.3);
    a = Mat::from_fn(n, n, |i, j| a[(i, j)] * target / rho);
    let b = Mat::from_fn(n, m1 + 1, |_, _| rng.random_range(-1.0..1.0));
    let c = Mat::from_fn(p1 + 1, n, |_, _| rng.random_range(-1.0..1.0));
    let mut d = Mat::zeros(p1 + 1, m1 + 1);
    d[(1, 2)] = 1.0; // D12
    d[(2, 1)] = 1.0; // D21
    d[(0, 0)] = rng.random_range(-0.5..0.5); // D11
    StateSpace::new(a, b, c, d, SampleTime::Discrete(1.0)).unwrap()
}

/// Smallest singular value of `[A − λI, B]` over the eigenvalues λ of `A` with |λ| ≥ 1,
/// relative to ‖[A, B]‖: 0 when a mode that needs moving cannot be reached (Hautus/PBH test).
/// Applied to `(Aᵀ, Cᵀ)` it measures detectability.
fn pbh_margin(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let n = a.nrows();
    let scale = Mat::from_fn(n, n + b.ncols(), |i, j| {
        if j < n {
            a[(i, j)]
        } else {
            b[(i, j - n)]
        }
    })
    .singular_values()
    .unwrap()[0];
    a.eigenvalues()
        .unwrap()
        .iter()
        .filter(|l| l.norm() >= 1.0)
        .map(|&l| {
            let m = Mat::from_fn(n, n + b.ncols(), |i, j| {
                if j < n {
                    c64::new(a[(i, j)], 0.0) - if i == j { l } else { c64::new(0.0, 0.0) }
                } else {
                    c64::new(b[(i, j - n)], 0.0)
                }
            });
            m.singular_values().unwrap()[n - 1] / scale
        })
        .fold(f64::INFINITY, f64::min)
}

/// Reference: lti's stability test and level-set H∞ norm of the closed loop; for a plant
/// hinfsyn refuses, an independent Hautus test of (A, B₂) and (C₂, A). D₁₂ and D₂₁ are of
/// full rank by construction and random B₂, C₂ make (A, B₂) controllable and (C₂, A)
/// observable with probability 1, so every case must be solved unless the Hautus margin shows
/// the draw is (numerically) close to losing stabilizability or detectability.
#[test]
fn every_synthesized_controller_stabilizes_and_achieves_gamma() {
    let mut rng = ChaCha8Rng::seed_from_u64(20260514);
    let total = 40;
    for case in 0..total {
        let p = random_plant(&mut rng);
        let r = match hinfsyn(&p, 1, 1, &HinfsynOptions::default()) {
            Ok(r) => r,
            Err(e) => {
                let b2 = Mat::from_fn(p.nstates(), 1, |i, _| p.b[(i, 2)]);
                let c2 = Mat::from_fn(1, p.nstates(), |_, j| p.c[(2, j)]);
                let margin = pbh_margin(&p.a, &b2).min(pbh_margin(
                    &p.a.transpose().to_owned(),
                    &c2.transpose().to_owned(),
                ));
                assert!(
                    matches!(e, hinf::HinfError::AssumptionFailed { .. }) && margin < 1e-6,
                    "case {case}: {e} (Hautus margin {margin:.2e})"
                );
                continue;
            }
        };
        assert!(
            r.closed_loop.is_stable().unwrap(),
            "case {case}: unstable closed loop"
        );
        let nrm = hinf_norm(&r.closed_loop, 1e-10).unwrap().value;
        assert!(
            nrm <= r.gamma * (1.0 + 1e-6),
            "case {case}: norm {nrm} > gamma {}",
            r.gamma
        );
        // No controller beats γ_opt, and γ_opt lies above the bracket's lower end.
        assert!(
            nrm >= r.gamma_bracket.0 * (1.0 - 1e-9),
            "case {case}: norm {nrm} below the infeasible level {}",
            r.gamma_bracket.0
        );
        assert!(r.gamma_bracket.0 < r.gamma_bracket.1);
    }
}

/// The paper's case-1 structure: a strictly proper lightly damped plant, W_y and W_u of
/// §IV.A, the weighted interconnection (D12 = D21 = 0). The default Auto regularization
/// applies the exact shift; the returned closed loop (on the unshifted plant) is stable and
/// meets γ. Repeated on a badly scaled realization of the same plant (states scaled by up to
/// 1e4): γ must agree to the bisection tolerance, since the shift and balancing change no
/// transfer function.
#[test]
fn paper_style_singular_problem_and_bad_scaling() {
    let dt = 0.005;
    let g = modal_plant(2, dt);
    let t = SampleTime::Discrete(dt);
    let p = paper_weighted(&g, t).unwrap();
    let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
    println!("paper-style: gamma {} notes {:?}", r.gamma, r.preprocessing);
    assert!(r.preprocessing.iter().any(|s| s.contains("shift")));
    assert!(r.closed_loop.is_stable().unwrap());
    assert!(hinf_norm(&r.closed_loop, 1e-10).unwrap().value <= r.gamma * (1.0 + 1e-6));
    // similarity with T = diag(10^k): same transfer functions, entries spread over 1e8
    let n = p.sys.nstates();
    let tvec: Vec<f64> = (0..n).map(|i| 10f64.powi((i % 5) as i32)).collect();
    let s = &p.sys;
    let a = Mat::from_fn(n, n, |i, j| s.a[(i, j)] * tvec[j] / tvec[i]);
    let b = Mat::from_fn(n, s.ninputs(), |i, j| s.b[(i, j)] / tvec[i]);
    let c = Mat::from_fn(s.noutputs(), n, |i, j| s.c[(i, j)] * tvec[j]);
    let ps = StateSpace::new(a, b, c, s.d.clone(), t).unwrap();
    let r2 = hinfsyn(&ps, 1, 1, &HinfsynOptions::default()).unwrap();
    println!("badly scaled: gamma {}", r2.gamma);
    assert!(
        (r2.gamma - r.gamma).abs() <= 3e-6 * r.gamma,
        "{} vs {}",
        r2.gamma,
        r.gamma
    );
}

/// Bad input is a typed error naming the reason.
#[test]
fn bad_input_is_reported() {
    let g = modal_plant(1, 0.01);
    // nmeas larger than the plant
    assert!(matches!(
        hinfsyn(&g, 1, 1, &HinfsynOptions::default()),
        Err(hinf::HinfError::Partition { .. })
    ));
    let t = SampleTime::Discrete(0.01);
    let p = paper_weighted(&g, t).unwrap();
    let opts = HinfsynOptions {
        gamma_min: Some(2.0),
        gamma_max: Some(1.0),
        ..Default::default()
    };
    assert!(matches!(
        hinfsyn(&p.sys, 1, 1, &opts),
        Err(hinf::HinfError::InvalidOption { .. })
    ));
    // an infeasible range: gamma_max far below gamma_opt
    let opts = HinfsynOptions {
        gamma_max: Some(1e-6),
        ..Default::default()
    };
    let e = hinfsyn(&p.sys, 1, 1, &opts).unwrap_err();
    assert!(
        matches!(e, hinf::HinfError::GammaRangeInfeasible { .. }),
        "{e}"
    );
    // singular problem with regularization off names the assumption
    let opts = HinfsynOptions {
        regularization: hinf::Regularization::None,
        ..Default::default()
    };
    let e = hinfsyn(&p.sys, 1, 1, &opts).unwrap_err();
    assert!(e.to_string().contains("D12"), "{e}");
    // continuous/discrete mix-up in the interconnection
    let gc = StateSpace::new(
        g.a.clone(),
        g.b.clone(),
        g.c.clone(),
        g.d.clone(),
        SampleTime::Continuous,
    )
    .unwrap();
    assert!(paper_weighted(&gc, t).is_err());
    // plant file with a ragged matrix
    let e = hinf::hinfsyn_from_json(
        r#"{"a":[[0.5]],"b":[[1,1]],"c":[[1],[1]],"d":[[0,1],[1]],"dt":1}"#,
        1,
        1,
        &HinfsynOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, hinf::HinfError::PlantFile { .. }), "{e}");
}

/// Balanced truncation of the paper-style H∞ controller: keeping its minimal part
/// reproduces the full closed-loop norm (reference: the full-order closed loop, to 1e-6
/// relative — only numerically zero Hankel values are dropped), and a reduced controller
/// reports its closed-loop effect; the open-loop error bound is 2 Σ of the dropped Hankel
/// singular values (reference: the definition).
#[test]
fn controller_reduction_reports_the_closed_loop_effect() {
    let dt = 0.005;
    let g = modal_plant(2, dt);
    let t = SampleTime::Discrete(dt);
    let p = paper_weighted(&g, t).unwrap();
    let opts = HinfsynOptions {
        design_margin: 0.05,
        ..Default::default()
    };
    let r = hinfsyn(&p.sys, 1, 1, &opts).unwrap();
    if !r.controller.is_stable().unwrap() {
        // balanced truncation needs a stable controller; nothing to test for this design
        return;
    }
    // the controller of the shifted plant is not minimal: count the nonzero Hankel values
    let hsv = lti::hankel_singular_values(&r.controller).unwrap();
    let n = hsv.iter().filter(|s| **s > 1e-10 * hsv[0]).count();
    let same = hinf::reduce_controller(&p, &r.controller, n).unwrap();
    assert!(same.closed_loop_stable);
    assert!((same.closed_loop_norm - same.full_order_norm).abs() <= 1e-6 * same.full_order_norm);
    assert!(same.error_bound <= 1e-9 * hsv[0]);
    let red = hinf::reduce_controller(&p, &r.controller, n - 2).unwrap();
    let tail: f64 = red.hankel_singular_values.iter().skip(n - 2).sum();
    assert!((red.error_bound - 2.0 * tail).abs() <= 1e-15 * tail.max(1.0));
    println!(
        "reduced to {}: stable {} norm {} (full {})",
        n - 2,
        red.closed_loop_stable,
        red.closed_loop_norm,
        red.full_order_norm
    );
}
