//! Identification on the paper's harmonic case (§IV.A.1) against the FEM's own modal analysis.
//!
//! Reference: `beam_fem::Model::modes` (itself checked against the analytic cantilever roots) and
//! the damping model `p_d = −ζ ẇ`, i.e. `C = (ζ/m) M`, which gives every mode the same decay rate
//! `σ = ζ / (2m)` (= 12.5 1/s for Table 1). A discrete pole `z` of an identified model maps to the
//! natural frequency `|ln z| / (2π T_s)` and the decay rate `−ln|z| / T_s`.

use sweep_cli::{identification, structural, Scenario};

/// (natural frequency Hz, decay rate 1/s) of each pole pair with Im z > 0.
fn modal_pairs(fit: &sysid::OrderFit, dt: f64) -> Vec<(f64, f64)> {
    fit.poles
        .iter()
        .filter(|p| p.im > 0.0)
        .map(|p| {
            let (r, th) = (p.radius, p.im.atan2(p.re));
            let ln_r = r.ln();
            (
                (ln_r * ln_r + th * th).sqrt() / (2.0 * std::f64::consts::PI * dt),
                -ln_r / dt,
            )
        })
        .collect()
}

#[test]
fn identified_models_reproduce_the_first_two_modes() {
    let scenario = Scenario::load("harmonic", &[]).unwrap();
    let modes = structural::modes(&scenario, 2).unwrap().frequencies_hz;
    let sigma = scenario.beam.damping / (2.0 * scenario.beam.mass_per_length());
    let report = identification::identify(&scenario).unwrap();
    let dt = report.sweep.dt;

    // The paper's order n = 5 and the order the paper's rule selects both carry modes 1 and 2.
    for order in [5, report.selection.order] {
        let fit = report.sweep.fit(order).unwrap();
        let pairs = modal_pairs(fit, dt);
        for (i, f_fe) in modes.iter().enumerate() {
            let (f, s) = pairs
                .iter()
                .copied()
                .min_by(|a, b| (a.0 - f_fe).abs().total_cmp(&(b.0 - f_fe).abs()))
                .unwrap_or_else(|| panic!("order {order}: no pole pair"));
            // Issue 4: natural frequency within 1 % of the FE value.
            assert!(
                (f / f_fe - 1.0).abs() < 0.01,
                "order {order}, mode {}: {f} Hz vs FE {f_fe} Hz ({pairs:?})",
                i + 1
            );
            // Decay rate: 5 % (the record holds ~40 decay times of mode 1; the stiffening of
            // the nonlinear FEM and the finite record bias the estimate by a few percent).
            assert!(
                (s / sigma - 1.0).abs() < 0.05,
                "order {order}, mode {}: decay {s} 1/s vs ζ/(2m) = {sigma} ({pairs:?})",
                i + 1
            );
        }
    }
    // What the paper's claims become here is reported, not asserted (the reproduction report
    // gives the verdict): on noise-free FEM data the one-step J keeps falling with n, so the
    // paper's rule picks the largest order, and no order up to 15 is unstable.
    let unstable = report.sweep.unstable_orders();
    eprintln!(
        "selected order {} ({}); unstable orders {unstable:?}",
        report.selection.order, report.selection.reason
    );
}
