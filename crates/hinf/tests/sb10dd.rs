//! SLICOT SB10DD documentation example (discrete-time H∞ at fixed γ = 111.294).
//! Source: SLICOT SB10DD.html example, vector T1 of tests/data/published-vectors.json.

mod common;
use common::{controller_from, plant_from, vectors};
use faer::c64;
use hinf::discrete_riccati::central_controller;
use hinf::GeneralizedPlant;
use lti::hinf_norm;
use lti::{SampleTime, StateSpace};

fn t1() -> (GeneralizedPlant, StateSpace) {
    let v = vectors();
    let d = &v["vectors"]["T1"]["data"];
    let sys = plant_from(d, SampleTime::Discrete(1.0));
    let e = &d["expected"];
    let k = controller_from(e, SampleTime::Discrete(1.0));
    (GeneralizedPlant::new(sys, 2, 2).unwrap(), k)
}

#[test]
fn central_controller_at_published_gamma_matches_sb10dd() {
    let (p, k_pub) = t1();
    let c = central_controller(&p, 111.294).unwrap();
    let k = &c.controller;
    // Same formulas as SB10DD: the reciprocal condition numbers of the inverted matrices
    // agree with the published RCOND(1), (4), (5), (6) to the printed digits.
    let rc = &c.conditioning;
    for (mine, published) in [
        (rc.r3, 0.2496),
        (rc.st3, 6.3733e-06),
        (rc.v12, 0.48625),
        (rc.im2_plus_dkhat_d22, 0.02943),
    ] {
        assert!(
            (mine - published).abs() <= 5e-4 * published.max(1e-3) + 5e-5 * published,
            "{mine} vs {published}"
        );
    }
    // Controller transfer functions: the published one is printed to 4 decimals and this γ
    // is only 6e-6 above γ_opt, where ‖Z‖ ≈ 8e6 and the Z-equation is ill-conditioned
    // (SB10DD's RCOND(4) = 6.4e-6): measured agreement is ~1e-4 relative. Assert 1e-3.
    for th in [0.0, 0.1, 0.7, 1.5, 2.5, 3.1, std::f64::consts::PI] {
        let z = c64::new(f64::cos(th), f64::sin(th));
        let g1 = k.eval(z).unwrap();
        let g2 = k_pub.eval(z).unwrap();
        let diff = (&g1 - &g2).norm_l2();
        assert!(diff <= 1e-3 * g2.norm_l2(), "theta {th}: diff {diff:e}");
    }
    // The defining property: stabilizing and ‖T_zw‖∞ ≤ γ (lti's level-set norm).
    let cl = p.close_loop(k).unwrap();
    assert!(cl.is_stable().unwrap());
    let nrm = hinf_norm(&cl, 1e-9).unwrap();
    assert!(nrm.value * (1.0 + 2e-9) <= 111.294, "{nrm:?}");
}
