//! A time-varying flow (`aero.lambda_schedule`) on the nonlinear FEM: against the constant-λ
//! simulation and against the frozen-λ eigenvalues of the linearized model.

use beam_fem::{flutter_analysis, ModelConfig, PistonTheory, Simulator};

mod common {
    pub mod flutter_workload;
}

/// Tip record of `samples` samples from the impulse of §IV.B (1e-5 N·s at the tip: the large
/// start, where the nonlinear terms of piston theory and stretching are active).
fn record(cfg: &ModelConfig, samples: usize) -> (Vec<f64>, Vec<f64>) {
    let mut sim = Simulator::new(cfg).unwrap();
    sim.set_initial_velocity_impulse(1e-5).unwrap();
    let y = (0..samples).map(|_| sim.step(0.0, 0.0).unwrap()).collect();
    (y, sim.displacement().to_vec())
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

// Reference: the constant-flow simulation itself. A schedule that holds λ must reproduce it bit
// for bit (same piston law, same arithmetic), both when it holds the model's own `aero.lambda`
// and when it holds another value than the one the model was assembled at (the law is then
// replaced at every substep, so any state cached from the assembly's λ would show), for the full
// and the linear piston theory (whose λ-dependent terms sit in the cached tangent).
#[test]
fn a_flat_schedule_is_the_constant_flow_bit_for_bit() {
    for theory in [PistonTheory::Full, PistonTheory::Linear] {
        let mut cfg = common::flutter_workload::flutter_config(20);
        cfg.aero.theory = theory;
        let constant = record(&cfg, 300);
        let mut own = cfg.clone();
        own.aero.lambda_schedule = Some(vec![[0.0, 600.0], [0.1, 600.0], [5.0, 600.0]]);
        let flat = record(&own, 300);
        assert_eq!(bits(&flat.0), bits(&constant.0), "{theory:?}: y");
        assert_eq!(bits(&flat.1), bits(&constant.1), "{theory:?}: u");

        let mut at_300 = cfg.clone();
        at_300.aero.lambda = Some(300.0);
        let constant_300 = record(&at_300, 300);
        let mut other = cfg.clone();
        other.aero.lambda_schedule = Some(vec![[0.0, 300.0]]);
        let held = record(&other, 300);
        assert_eq!(bits(&held.0), bits(&constant_300.0), "{theory:?}: y at 300");
        assert_ne!(
            bits(&held.0),
            bits(&constant.0),
            "{theory:?}: the schedule acts"
        );
    }
}

/// Largest Re s of the frozen-λ linearized model (the flutter analysis' eigenvalues), s⁻¹.
fn frozen_growth_rate(cfg: &ModelConfig, lambdas: &[f64]) -> Vec<f64> {
    flutter_analysis(cfg, lambdas)
        .unwrap()
        .trace
        .iter()
        .map(|p| {
            p.eigenvalues
                .iter()
                .fold(f64::NEG_INFINITY, |m, e| m.max(e.0))
        })
        .collect()
}

/// ln of the envelope of `y`: the largest |y| over a window of `width` samples centred on
/// each sample (one period of the flutter mode, so the window always holds a crest).
fn log_envelope(y: &[f64], width: usize) -> Vec<f64> {
    (0..y.len())
        .map(|k| {
            let lo = k.saturating_sub(width / 2);
            let hi = (k + width / 2 + 1).min(y.len());
            y[lo..hi].iter().fold(0.0_f64, |m, v| m.max(v.abs())).ln()
        })
        .collect()
}

// Reference: the frozen-λ eigenvalues of the linearized model (`flutter_analysis`, an
// independent method: eigenvalues of M, C, K, A, no time integration). For a ramp slow against
// the flutter period the log envelope of the linear response follows ∫σ(λ(t)) dt with σ(λ) the
// largest real part at the frozen λ, and its minimum (the growth onset) sits where λ(t) = λ_cr.
// The ramp 130 → 150 over 2 s crosses λ_cr = 140.74 (20 elements) near t = 1.07 s; the start
// is the first mode at a tip velocity of 1e-4 m/s (tip ≈ 1e-6 m, three decades below the
// thickness: the linear regime of piston theory and stretching over the record).
#[test]
fn a_slow_ramp_through_flutter_grows_at_the_frozen_rate() {
    let mut cfg = common::flutter_workload::flutter_config(20);
    let (l0, l1, seconds) = (130.0, 150.0, 2.0);
    let samples = (seconds / cfg.sampling.dt) as usize;
    let lambda_at = |k: usize| l0 + (l1 - l0) * (k as f64 * cfg.sampling.dt) / seconds;
    let boundary = flutter_analysis(&cfg, &[120.0, 130.0, 140.0, 150.0]).unwrap();
    let (critical, hz) = (
        boundary.critical_lambda.unwrap(),
        boundary.frequency_hz.unwrap(),
    );
    cfg.aero.lambda_schedule = Some(vec![[0.0, l0], [seconds, l1]]);
    let mut sim = Simulator::new(&cfg).unwrap();
    sim.set_initial_modal_velocity(1, 1e-4).unwrap();
    let y: Vec<f64> = (0..samples).map(|_| sim.step(0.0, 0.0).unwrap()).collect();
    let period = (1.0 / (hz * cfg.sampling.dt)).ceil() as usize;
    let env = log_envelope(&y, period);
    let lambdas: Vec<f64> = (0..samples).map(lambda_at).collect();
    let sigma = frozen_growth_rate(&cfg, &lambdas);
    // ∫σ dt by the trapezoid rule on the sample grid.
    let mut integral = vec![0.0; samples];
    for k in 1..samples {
        integral[k] = integral[k - 1] + 0.5 * (sigma[k - 1] + sigma[k]) * cfg.sampling.dt;
    }
    let onset = (period..samples - period)
        .min_by(|&a, &b| env[a].total_cmp(&env[b]))
        .unwrap();
    let end = samples - period;
    // Decay after the other modes have died out (0.3 s: they decay at ≥ 25 s⁻¹), growth after
    // the crossing.
    let start = (0.3 / cfg.sampling.dt) as usize;
    let cross = lambdas.iter().position(|&l| l >= critical).unwrap();
    let decay = (env[cross] - env[start], integral[cross] - integral[start]);
    let growth = (env[end] - env[cross], integral[end] - integral[cross]);
    println!(
        "λ_cr {critical:.3} ({hz:.2} Hz); envelope minimum at t = {:.3} s, λ = {:.3}; \
         Δ ln envelope / ∫σ dt: decay {:.3} / {:.3}, growth {:.3} / {:.3}",
        onset as f64 * cfg.sampling.dt,
        lambdas[onset],
        decay.0,
        decay.1,
        growth.0,
        growth.1
    );
    // The onset: near λ_cr the log envelope is c + ½ σ̇ (t − t_cr)² with σ̇ ≈ 28 s⁻² (σ from
    // −2.2 to +3.3 s⁻¹ over 0.2 s), and the sampled envelope of a 72.5 Hz sine misses a crest
    // by up to 1 − cos(π · 72.5 Hz · 1 ms) = 2.6 %: a minimum is located to ±√(2 · 0.026 / 28)
    // = ±0.043 s, ±0.43 in λ. Measured: λ = 141.19 against 140.74.
    assert!(
        (lambdas[onset] - critical).abs() < 1.0,
        "onset at λ = {}, λ_cr = {critical}",
        lambdas[onset]
    );
    // The rates: ln-envelope changes of 12 and 9.3 against the ripple's ±0.05 and the
    // frozen-λ approximation's first correction (the ramp moves λ by 0.14 per flutter period).
    // 5 %; measured 1.3 % (decay) and 2.1 % (growth).
    for (what, (simulated, frozen)) in [("decay", decay), ("growth", growth)] {
        assert!(
            (simulated - frozen).abs() < 0.05 * frozen.abs(),
            "{what}: Δ ln envelope {simulated} against ∫σ dt {frozen}"
        );
    }
}
