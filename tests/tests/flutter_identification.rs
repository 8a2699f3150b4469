//! Identification of the unstable flutter plant (paper §IV.B.1) in the linear regime.
//!
//! Reference: the exact-ZOH discretization of the FEM linearized about the undeformed state
//! (`beam_fem::Model::discretize_zoh`, itself checked against the sampled-data simulation in
//! beam-fem's tests). Past the flutter boundary it has one pole pair outside the unit circle;
//! an ARX model identified from a short, small random-input record of the nonlinear FEM (before
//! the limit cycle builds up) must reproduce that pair. The data are noise-free and the record's
//! peak is 1.4 % of the limit cycle, where the stiffening and piston nonlinearities (quadratic
//! in the response) are negligible; measured agreement: |z| 1.020892 vs 1.020898, so the
//! tolerances below (|z| to 1e-4, frequency to 0.1 %) hold with a wide margin.

use sweep_cli::{identification, Scenario};

#[test]
fn linear_regime_arx_model_has_the_fem_flutter_pole() {
    // λ read as q L³/D: Dowell's λ = 2·600/√(M∞² − 1), just past the boundary (≈ 135).
    let lambda = 2.0 * 600.0 / 63.0_f64.sqrt();
    let s = Scenario::load(
        "flutter",
        &[
            format!("aero.lambda={lambda}"),
            "identification.sigma=3e-6".into(),
            "identification.samples=200".into(),
            "identification.validation_samples=200".into(),
            "identification.selection=min-one-step".into(),
        ],
    )
    .unwrap();
    let dt = s.sampling.dt;
    let hz = |z: &lti::Complex64| z.arg().abs() / (2.0 * std::f64::consts::PI * dt);
    let largest = |p: Vec<lti::Complex64>| {
        p.into_iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap()
    };

    let exact = beam_fem::Model::new(&s.model())
        .unwrap()
        .discretize_zoh()
        .unwrap();
    let z_fem = largest(exact.poles().unwrap());
    assert!(
        z_fem.norm() > 1.01,
        "FEM linearization is not fluttering: {z_fem}"
    );

    let id = identification::identify(&s).unwrap();
    let fit = id.sweep.fit(id.selection.order).unwrap();
    let z_id = largest(fit.model.to_state_space().unwrap().poles().unwrap());
    assert!(
        (z_id.norm() - z_fem.norm()).abs() < 1e-4,
        "|z|: identified {} vs FEM {}",
        z_id.norm(),
        z_fem.norm()
    );
    assert!(
        (hz(&z_id) / hz(&z_fem) - 1.0).abs() < 1e-3,
        "frequency: identified {} Hz vs FEM {} Hz",
        hz(&z_id),
        hz(&z_fem)
    );
}
