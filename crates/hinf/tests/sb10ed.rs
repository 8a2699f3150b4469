//! SLICOT SB10ED documentation example (discrete-time H2 optimal controller).
//! Source: SLICOT SB10ED.html example, vector T3 of tests/data/published-vectors.json.

mod common;
use common::{controller_from, plant_from, vectors};
use hinf::h2syn;
use lti::SampleTime;

/// The controller matrices equal the published ones to their 4 printed decimals (same
/// formulas, so the same realization). Note: the feedthrough term F₀ = −R_x⁻¹(B₂ᵀXB₁ + D₁₂ᵀD₁₁)
/// must keep D₁₁ to reproduce SB10ED's DK (without it the entries differ by up to 4.7e-4);
/// "D11 ignored" refers to the norm being minimized, not to the controller formulas.
#[test]
fn h2_controller_matches_sb10ed() {
    let v = vectors();
    let d = &v["vectors"]["T3"]["data"];
    let sys = plant_from(d, SampleTime::Discrete(1.0));
    let r = h2syn(&sys, 2, 2).unwrap();
    let e = &d["expected"];
    let k_pub = controller_from(e, SampleTime::Discrete(1.0));
    let k = &r.controller;
    let mut worst = 0.0f64;
    for (a, b) in [
        (&k.a, &k_pub.a),
        (&k.b, &k_pub.b),
        (&k.c, &k_pub.c),
        (&k.d, &k_pub.d),
    ] {
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                worst = worst.max((a[(i, j)] - b[(i, j)]).abs());
            }
        }
    }
    // half a unit in the 4th printed decimal
    assert!(worst <= 5e-5 + 1e-12, "worst {worst}");
    assert!(r.closed_loop.is_stable().unwrap());
}
