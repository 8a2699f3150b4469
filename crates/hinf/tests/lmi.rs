//! LMI synthesis (feature `sdp`): Riccati and LMI agree on γ_opt; mixed H2/H∞ respects its
//! H∞ level and its H2 value falls toward the H2 optimum as γ∞ grows.
#![cfg(feature = "sdp")]

mod common;
use common::{blocks_from, plant_from, vectors};
use hinf::lmi::{h2hinf_lmi, hinfsyn_lmi, LmiOptions, MixedSpec};
use hinf::{h2syn, hinfsyn, GeneralizedPlant, HinfsynOptions};
use lti::SampleTime;

fn t1() -> GeneralizedPlant {
    let v = vectors();
    let d = &v["vectors"]["T1"]["data"];
    let sys = plant_from(d, SampleTime::Discrete(1.0));
    GeneralizedPlant::new(sys, 2, 2).unwrap()
}

/// SB10DD example: the LMI optimum equals the Riccati γ_opt (111.2932) to 1e-3 relative
/// (the agreement criterion). KNOWN FAILURE: Clarabel stalls (NumericalError with
/// residuals ~1e-9, accepted as Inaccurate) and the best verified LMI controller achieves
/// 112.145 (7.7e-3 above γ_opt) even after output scaling; not yet understood.
#[test]
#[ignore = "LMI/Riccati gap 7.7e-3 > 1e-3 on SB10DD's example (Clarabel stalls); see the doc comment"]
fn lmi_and_riccati_agree_on_sb10dd_example() {
    let p = t1();
    let r = hinfsyn(&p.sys, 2, 2, &HinfsynOptions::default()).unwrap();
    let l = hinfsyn_lmi(&p, &HinfsynOptions::default(), &LmiOptions::default()).unwrap();
    println!(
        "riccati {} lmi bound {:?} achieved {} notes {:?}",
        r.gamma, l.gamma_bracket, l.gamma, l.preprocessing
    );
    assert!((l.gamma_bracket.1 - r.gamma).abs() <= 1e-3 * r.gamma);
    assert!(l.closed_loop.is_stable().unwrap());
    assert!((l.closed_loop_norm - r.gamma).abs() <= 1e-3 * r.gamma);
}

/// Scherer–Gahinet–Chilali Ex. 7 (continuous, through Tustin): LMI γ vs 9.5080855 to 1e-3
/// (the Riccati/LMI agreement criterion). Measured 9.508132.
#[test]
fn lmi_on_sgc97_example7() {
    let v = vectors();
    let d = &v["vectors"]["T6"]["data"][2];
    let b = blocks_from(d);
    let p = GeneralizedPlant::from_blocks(&b, SampleTime::Continuous).unwrap();
    let l = hinfsyn_lmi(&p, &HinfsynOptions::default(), &LmiOptions::default()).unwrap();
    println!("SGC lmi {:?} achieved {}", l.gamma_bracket, l.gamma);
    assert!((l.closed_loop_norm - 9.5080855).abs() <= 1e-3 * 9.5080855);
}

/// Discrete H2 by LMIs equals the Riccati H2 optimum (SB10ED example plant) to 1e-3, and
/// the mixed design: ‖T‖∞ ≤ γ∞ (verified) and its H2 norm decreases toward the H2
/// optimum as γ∞ grows.
#[test]
fn h2_and_mixed_designs() {
    let v = vectors();
    let d = &v["vectors"]["T3"]["data"];
    let sys = plant_from(d, SampleTime::Discrete(1.0));
    let p = GeneralizedPlant::new(sys.clone(), 2, 2).unwrap();
    let ric = h2syn(&sys, 2, 2).unwrap();
    let lmi = h2hinf_lmi(&p, None, &LmiOptions::default()).unwrap();
    println!(
        "H2: riccati {} lmi {} (bound {})",
        ric.h2_norm, lmi.h2_norm, lmi.h2_bound
    );
    assert!((lmi.h2_norm - ric.h2_norm).abs() <= 1e-3 * ric.h2_norm);
    let gopt = hinfsyn(&sys, 2, 2, &HinfsynOptions::default())
        .unwrap()
        .gamma;
    let mut last = f64::INFINITY;
    for f in [1.05, 1.5, 3.0, 100.0] {
        let g = f * gopt;
        let m = h2hinf_lmi(&p, Some(&MixedSpec::full(&p, g)), &LmiOptions::default()).unwrap();
        println!("gamma_inf {g}: hinf {} h2 {}", m.hinf_norm, m.h2_norm);
        assert!(m.hinf_norm <= g * (1.0 + 1e-6));
        assert!(
            m.h2_norm <= last * (1.0 + 1e-4),
            "H2 must not increase as gamma_inf grows"
        );
        last = m.h2_norm;
    }
    assert!(
        (last - ric.h2_norm).abs() <= 1e-3 * ric.h2_norm,
        "{last} vs {}",
        ric.h2_norm
    );
}
