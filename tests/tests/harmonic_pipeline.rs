//! End-to-end on the paper's harmonic case (§IV.A): identification on the nonlinear FEM, H∞
//! design with the paper's filters, and the sampled-data closed loop on the nonlinear FEM.
//!
//! Reference: the paper reports an attenuation of the tip amplitude by ≈ 28 (2 mm → 0.07 mm,
//! §IV.A.3) and "low sensitivity" to the disturbance location (§IV.A.4). The acceptance bounds
//! (issue 6) are ≥ 20× and the same attenuation within 5 % over the disturbance intervals; the
//! amplitude is the least-squares sine fit at the disturbance frequency over the last quarter of
//! the record (README, `simulate --json`).

use sweep_cli::{design, identification, structural, Scenario};

fn tip_amplitude(s: &Scenario, k: Option<&lti::StateSpace>) -> f64 {
    structural::simulate(s, k)
        .unwrap()
        .steady_state
        .sine_fit_amplitude
        .unwrap()
}

#[test]
fn near_optimal_controller_attenuates_and_is_insensitive_to_disturbance_location() {
    let scenario = Scenario::load("harmonic", &[]).unwrap();
    let id = identification::identify(&scenario).unwrap();
    let d = design::design(&scenario, &id).unwrap();
    // Near-optimal: built within 1 % of γ_opt (the bracket's upper end).
    assert!(
        d.gamma <= 1.01 * d.gamma_opt_bracket.1 * (1.0 + 1e-9),
        "{d:?}"
    );

    let mut attenuations = Vec::new();
    for (l1, l2) in [(0.1, 0.2), (0.3, 0.4), (0.5, 0.6), (0.7, 0.8), (0.9, 1.0)] {
        let s = Scenario::load(
            "harmonic",
            &[
                format!("disturbance.start={l1}"),
                format!("disturbance.end={l2}"),
            ],
        )
        .unwrap();
        let ol = tip_amplitude(&s, None);
        let cl = tip_amplitude(&s, Some(&d.controller));
        attenuations.push(((l1, l2), ol / cl));
    }
    let at_design = attenuations[3].1;
    assert!(at_design >= 20.0, "attenuation {attenuations:?}");
    for (interval, a) in &attenuations {
        assert!(
            (a / at_design - 1.0).abs() <= 0.05,
            "attenuation at {interval:?} is {a}, at (0.7, 0.8) {at_design}: {attenuations:?}"
        );
    }
}
