//! Sampled-data co-simulation: Newton convergence, the exact-ZOH oracle, state handling.

use beam_fem::{ClampMethod, Model, ModelConfig, Simulator, Stretching, StretchingKind};

mod common {
    pub mod flutter_workload;
}

/// The paper's flutter case (§IV.B, Table 2 read nondimensionally), T_s = 1 ms, 20 elements.
fn flutter_config() -> ModelConfig {
    common::flutter_workload::flutter_config(20)
}

/// Max error of the simulator against the exact ZOH discretization of the linear model, over
/// the second half (steady state) of `samples` samples of the paper's harmonic disturbance
/// w_k = 1e-3 sin(πk/3), relative to the steady-state peak.
fn zoh_error(cfg: &ModelConfig, samples: usize) -> f64 {
    let model = Model::new(cfg).unwrap();
    let sys = model.discretize_zoh().unwrap();
    let n = sys.nstates();
    let mut x = vec![0.0; n];
    let mut sim = Simulator::new(cfg).unwrap();
    let (mut err, mut peak) = (0.0_f64, 0.0_f64);
    for k in 0..samples {
        let w = cfg.disturbance.amplitude * (cfg.disturbance.omega_per_sample * k as f64).sin();
        let y_sim = sim.step(0.0, w).unwrap();
        let xn: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| sys.a[(i, j)] * x[j]).sum::<f64>() + sys.b[(i, 1)] * w)
            .collect();
        x = xn;
        let y: f64 = (0..n).map(|j| sys.c[(0, j)] * x[j]).sum();
        if k >= samples / 2 {
            err = err.max((y_sim - y).abs());
            peak = peak.max(y.abs());
        }
    }
    err / peak
}

// Reference: the exact ZOH discretization of the linearized model (lti::c2d on the balanced
// realization), an independent method. The held load is a staircase whose harmonics lie at
// 33.3 ± k·200 Hz; the one at 366.7 Hz sits on the fourth bending mode (368.1 Hz, modal damping
// ζ/(2m) = 12.5 s⁻¹, Q ≈ 92) and aliases back onto 33.3 Hz in y_k, so the sampled response is
// only right when mode 4's period is integrated to well under its 1 % resonance width:
// ω₄Δt ≲ 0.1. Measured study (steady-state max error, 20 elements, ρ∞ = 0.9, penalty and
// elimination identical to 1e-6): substeps 1 → 6.5 %, 10 → 3.9 %, 50 → 3.4 %, 100 → 0.77 %,
// 200 → 0.18 %. Hence the default `sampling.substeps = 100`.
#[test]
fn sampled_response_converges_to_exact_zoh() {
    let mut cfg = ModelConfig::default();
    cfg.beam.stretching = Stretching::Named(StretchingKind::None);
    cfg.sampling.substeps = 10;
    let e10 = zoh_error(&cfg, 400);
    cfg.sampling.substeps = 100;
    let e100 = zoh_error(&cfg, 400);
    cfg.sampling.substeps = 200;
    let e200 = zoh_error(&cfg, 400);
    println!("ZOH error: 10 → {e10}, 100 → {e100}, 200 → {e200}");
    assert!(e10 > 0.01, "10 substeps cannot resolve mode 4: {e10}");
    assert!(e100 < 0.01, "100 substeps: {e100}");
    // Second order once resolved: halving Δt divides the error by ≈ 4.
    assert!(e200 < e100 / 3.0, "{e100} → {e200}");
    assert_eq!(ModelConfig::default().sampling.substeps, 100);
}

// Reference: the same oracle with the clamp eliminated and with first-order piston theory on
// (λ = 600, the linear aero terms enter both models identically), at the flutter case's T_s =
// 1 ms: the linear simulator and the ZOH model agree within 1 % on the first 50 ms, before
// the flutter growth.
#[test]
fn linear_aero_matches_zoh() {
    let mut cfg = flutter_config();
    cfg.beam.stretching = Stretching::Named(StretchingKind::None);
    cfg.beam.clamp = ClampMethod::Eliminate;
    cfg.aero.theory = beam_fem::PistonTheory::Linear;
    cfg.disturbance.omega_per_sample = 0.3;
    cfg.sampling.substeps = 50;
    let e = zoh_error(&cfg, 100);
    assert!(e < 0.01, "{e}");
}

// Reference: Newton's method with the exact (consistent) tangent converges quadratically:
// r_{k+1} ≤ C r_k² once in the asymptotic range. Measured on the flutter limit cycle (tip
// ≈ 4–5 mm, stretching and full piston theory active), C ≈ 1.6e-4 in N/m-scaled units; the
// first correction from the predictor is pre-asymptotic, and the residual's round-off floor is
// measured at 2e-14…1e-12 (cancellation among the penalty, bending and stretching forces), so
// only values above 1e-11 are tested.
#[test]
fn newton_converges_quadratically() {
    let cfg = flutter_config();
    let mut sim = Simulator::new(&cfg).unwrap();
    sim.set_initial_velocity_impulse(1e-5).unwrap();
    let mut longest: Vec<f64> = vec![];
    for _ in 0..1000 {
        sim.step(0.0, 0.0).unwrap();
        let h = sim.newton_history();
        if h.len() > longest.len() {
            longest = h.to_vec();
        }
        for k in 1..h.len() - 1 {
            if h[k + 1] > 1e-11 {
                assert!(h[k + 1] <= 1e-2 * h[k] * h[k], "not quadratic: {h:?}");
            }
        }
    }
    println!("longest Newton history: {longest:?}");
    assert!(
        longest.len() >= 4,
        "a step with ≥ 3 corrections exercises the sequence"
    );
    let (steps, corrections) = sim.newton_statistics();
    assert!(
        corrections <= 3 * steps,
        "{corrections} corrections in {steps} steps"
    );
    assert!(
        sim.measure().abs() > 1e-3,
        "the λ = 600 beam flutters to a mm-size cycle"
    );
}

// Reference: a linear model (no stretching, aero off) needs exactly one correction per step.
#[test]
fn linear_problem_one_correction_per_step() {
    let mut cfg = ModelConfig::default();
    cfg.beam.stretching = Stretching::Named(StretchingKind::None);
    cfg.sampling.substeps = 5;
    let mut sim = Simulator::new(&cfg).unwrap();
    for k in 0..20 {
        sim.step(0.1, (k as f64).sin()).unwrap();
    }
    assert_eq!(sim.newton_statistics(), (100, 100));
}

// Reference: momentum balance of an impulse: M v₀ = f_c · I exactly; restart semantics.
#[test]
fn impulse_and_reset() {
    let mut cfg = ModelConfig::default();
    cfg.actuator.location = 0.63; // not a node
    let mut sim = Simulator::new(&cfg).unwrap();
    sim.set_initial_velocity_impulse(2e-3).unwrap();
    let model = sim.model().clone();
    let mut mv = vec![0.0; model.ndof()];
    model.mass().mul_vec(sim.velocity(), &mut mv);
    for (a, f) in mv.iter().zip(model.control()) {
        assert!((a - 2e-3 * f).abs() < 1e-15);
    }
    assert_eq!(sim.time(), 0.0);
    sim.step(0.0, 0.0).unwrap();
    sim.step(0.0, 0.0).unwrap();
    assert!((sim.time() - 2.0 * cfg.sampling.dt).abs() < 1e-18);
    assert!(sim.measure() != 0.0);
    sim.reset().unwrap();
    assert_eq!((sim.time(), sim.measure()), (0.0, 0.0));
    assert!(sim.step(f64::NAN, 0.0).is_err());
}

// Reference: a Newton iteration that cannot meet its tolerance is reported as
// `NewtonDiverged` (not a panic, not NaN): one correction is not enough on the limit cycle,
// where two are needed (see `newton_converges_quadratically`).
#[test]
fn newton_failure_is_an_error() {
    let mut cfg = flutter_config();
    cfg.integrator.newton_max_iter = 1;
    let mut sim = Simulator::new(&cfg).unwrap();
    sim.set_initial_velocity_impulse(1e-5).unwrap();
    let err = (0..1000).find_map(|_| sim.step(0.0, 0.0).err());
    match err {
        Some(beam_fem::FemError::NewtonDiverged {
            iterations: 1,
            residual,
            ..
        }) => {
            assert!(residual.is_finite() && residual > cfg.integrator.newton_tol);
        }
        other => panic!("{other:?}"),
    }
}

/// A nearly undeformed beam in the flow converges like any other: in the small-amplitude
/// regime the response is linear in the impulse, so 30 samples after impulses of 1e-12 and
/// 1e-18 N·s (the peak stays below 1e-6 m although λ = 600 flutters fast) differ by the factor
/// 1e6. Reference: linearity (the piston and stiffening nonlinearities are relatively
/// ~κM∞|w_x| ≲ 1e-5 and ~(w/h)² ≲ 1e-6 at that peak, hence the 1e-4 bound); before the
/// piston pressure was made cancellation-free, its ε·p∞ round-off stalled Newton above the
/// tolerance on the smaller run (`NewtonDiverged`).
#[test]
fn tiny_responses_converge_and_scale_linearly() {
    let cfg = flutter_config();
    let run = |impulse: f64| -> Vec<f64> {
        let mut sim = Simulator::new(&cfg).unwrap();
        sim.set_initial_velocity_impulse(impulse).unwrap();
        (0..30).map(|_| sim.step(0.0, 0.0).unwrap()).collect()
    };
    let big = run(1e-12);
    let small = run(1e-18);
    let peak = big.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    assert!(peak < 1e-6, "not small: peak {peak:e}");
    for (k, (b, s)) in big.iter().zip(&small).enumerate() {
        assert!(
            (s * 1e6 - b).abs() <= 1e-4 * peak,
            "sample {k}: {s:e} x 1e6 vs {b:e} (peak {peak:e})"
        );
    }
}

/// The modal start is the same physical state on every mesh (unlike a point impulse): the tip
/// moves at the requested velocity, and the tip responses on 20 and 40 elements agree to the
/// discretization error of the first two modes (≤ 2e-6 relative in frequency at 20 elements,
/// see tests/modes.rs), well inside 1e-3 over 20 samples. Mode 0 is refused.
#[test]
fn modal_start_is_mesh_independent() {
    let run = |elements: usize| -> Vec<f64> {
        let mut sim = Simulator::new(&common::flutter_workload::flutter_config(elements)).unwrap();
        sim.set_initial_modal_velocity(1, 0.1).unwrap();
        let n = sim.model().ndof();
        assert!((sim.velocity()[n - 2] - 0.1).abs() <= 1e-15);
        (0..20).map(|_| sim.step(0.0, 0.0).unwrap()).collect()
    };
    let (coarse, fine) = (run(20), run(40));
    let peak = fine.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
    for (k, (c, f)) in coarse.iter().zip(&fine).enumerate() {
        assert!((c - f).abs() <= 1e-3 * peak, "sample {k}: {c:e} vs {f:e}");
    }
    let mut sim = Simulator::new(&flutter_config()).unwrap();
    assert!(sim.set_initial_modal_velocity(0, 0.1).is_err());
}
