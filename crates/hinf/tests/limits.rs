//! Performance limits against direct computations: the optimal achievable peaks.

use hinf::limits::performance_limits;
use hinf::GeneralizedPlant;
#[cfg(feature = "sdp")]
use hinf::{hinfsyn, HinfsynOptions, Method};
use lti::{hinf_norm, Mat, SampleTime, StateSpace, TransferFunction};

const DT: SampleTime = SampleTime::Discrete(0.001);

fn siso(num: Vec<f64>, den: Vec<f64>) -> StateSpace {
    TransferFunction::siso(num, den, DT)
        .unwrap()
        .to_ss()
        .unwrap()
}

/// The sensitivity problem as a generalized plant: `y = w + G u`, `z = y`, `u = K y`, so
/// `T_zw = (1 − G K)⁻¹`, the sensitivity of the loop with `−K` (same peak over all K).
fn sensitivity_plant(g: &StateSpace) -> StateSpace {
    let n = g.nstates();
    let b = Mat::from_fn(n, 2, |i, j| if j == 1 { g.b[(i, 0)] } else { 0.0 });
    let c = Mat::from_fn(2, n, |_, j| g.c[(0, j)]);
    let d = Mat::from_fn(2, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    StateSpace::new(g.a.clone(), b, c, d, g.sample_time).unwrap()
}

// Reference: the direct computation on a case where the bound is tight. G = 1/(z − p), p = 1.27
// (the flutter pair's |z| per sample at λ = 600): the bound is ‖S‖∞ ≥ |p| (the zero at
// infinity), and the static controller u = −(p − 1/p) y attains it exactly, S = (z − p)/(z −
// 1/p) with |S(−1)| = p (derived by Nevanlinna–Pick: S = b_p(z)/b_p(∞)). The H∞ synthesis on
// the sensitivity problem (singular, D12 = 0 with a biproper performance output, so by the
// LMI method) finds the same optimum within Clarabel's ~5e-4 (DESIGN.md) and never below it.
#[test]
fn bound_is_attained_by_the_optimal_sensitivity_design() {
    let p = 1.27;
    let g = siso(vec![1.0], vec![1.0, -p]);
    let l = performance_limits(&g).unwrap();
    assert_eq!(l.zeros_at_infinity, 1);
    assert!((l.sensitivity_bound - p).abs() < 1e-12, "{l:?}");
    let gp = GeneralizedPlant::new(sensitivity_plant(&g), 1, 1).unwrap();
    let k = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| -(p - 1.0 / p)), DT).unwrap();
    let s = gp.close_loop(&k).unwrap();
    assert!(s.is_stable().unwrap());
    let peak = hinf_norm(&s, 1e-12).unwrap().value;
    assert!((peak - p).abs() < 1e-9 * p, "{peak}");
    #[cfg(feature = "sdp")]
    {
        let r = hinfsyn(&gp.sys, 1, 1, &lmi()).unwrap();
        let cl = gp.close_loop(&r.controller).unwrap();
        assert!(cl.is_stable().unwrap());
        let achieved = hinf_norm(&cl, 1e-10).unwrap().value;
        println!("γ {} achieved {achieved}", r.gamma);
        assert!(achieved >= p * (1.0 - 1e-9), "below the bound: {achieved}");
        assert!(achieved <= p * (1.0 + 1e-3), "{achieved}");
    }
}

#[cfg(feature = "sdp")]
fn lmi() -> HinfsynOptions {
    HinfsynOptions {
        method: Method::Lmi,
        ..Default::default()
    }
}

// Reference: the bound is a bound (needs the LMI method, see above). For a plant with an unstable pair |p| = 1.27 and a
// non-minimum-phase zero pair close to it (the flutter case's structure), the optimal
// sensitivity design's peak (hinfsyn, verified on the closed loop) is never below the bound
// and the bound exceeds the zero-at-infinity bound Π|p_i| = 1.613 because the zero is close.
#[cfg(feature = "sdp")]
#[test]
fn near_cancelling_nmp_zero_raises_the_bound_and_synthesis_respects_it() {
    let (rp, tp) = (1.27_f64, 0.9_f64);
    let (rz, tz) = (1.30_f64, 0.95_f64);
    let den = [1.0, -2.0 * rp * tp.cos(), rp * rp];
    let num = vec![1.0, -2.0 * rz * tz.cos(), rz * rz];
    // (z² − 2 r_z cos θ_z z + r_z²) / (z (z² − …)): strictly proper, relative degree 1.
    let g = siso(num, vec![den[0], den[1], den[2], 0.0]);
    let l = performance_limits(&g).unwrap();
    assert_eq!(l.unstable_poles.len(), 2);
    assert_eq!(l.nonminimum_phase_zeros.len(), 2);
    assert!(l.sensitivity_bound > rp * rp, "{l:?}");
    let gp = GeneralizedPlant::new(sensitivity_plant(&g), 1, 1).unwrap();
    let r = hinfsyn(&gp.sys, 1, 1, &lmi()).unwrap();
    let cl = gp.close_loop(&r.controller).unwrap();
    assert!(cl.is_stable().unwrap());
    let peak = hinf_norm(&cl, 1e-10).unwrap().value;
    println!("bound {} achieved {peak}", l.sensitivity_bound);
    assert!(
        peak >= l.sensitivity_bound * (1.0 - 1e-9),
        "{peak} < {}",
        l.sensitivity_bound
    );
}
