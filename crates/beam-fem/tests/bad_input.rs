//! Bad input is a `FemError::InvalidParameter` naming the parameter and the allowed range.

use beam_fem::{FemError, Model, ModelConfig, Simulator};

fn expect_error(cfg: &ModelConfig, name: &str) {
    match Model::new(cfg) {
        Err(FemError::InvalidParameter {
            name: n, allowed, ..
        }) => {
            assert_eq!(n, name);
            assert!(!allowed.is_empty());
        }
        other => panic!("{name}: expected InvalidParameter, got {other:?}"),
    }
    assert!(Simulator::new(cfg).is_err());
}

/// A change that makes a valid configuration invalid.
type Edit = Box<dyn Fn(&mut ModelConfig)>;

// Reference: the list of bad inputs (issue 2, "Bad input").
#[test]
fn every_bad_input_names_its_parameter() {
    let base = ModelConfig::default();
    let cases: Vec<(&str, Edit)> = vec![
        ("beam.length", Box::new(|c| c.beam.length = 0.0)),
        ("beam.length", Box::new(|c| c.beam.length = f64::NAN)),
        ("beam.thickness", Box::new(|c| c.beam.thickness = -1e-3)),
        (
            "beam.youngs_modulus",
            Box::new(|c| c.beam.youngs_modulus = 0.0),
        ),
        ("beam.density", Box::new(|c| c.beam.density = f64::INFINITY)),
        ("beam.elements", Box::new(|c| c.beam.elements = 0)),
        ("beam.damping", Box::new(|c| c.beam.damping = -0.1)),
        ("actuator.location", Box::new(|c| c.actuator.location = 1.2)),
        ("sensor.location", Box::new(|c| c.sensor.location = -0.1)),
        // At the clamp the shape functions vanish: no control authority, a zero measurement.
        ("actuator.location", Box::new(|c| c.actuator.location = 0.0)),
        ("sensor.location", Box::new(|c| c.sensor.location = 0.0)),
        ("disturbance.start", Box::new(|c| c.disturbance.start = 0.9)),
        (
            "disturbance.amplitude",
            Box::new(|c| c.disturbance.amplitude = f64::NAN),
        ),
        ("sampling.substeps", Box::new(|c| c.sampling.substeps = 0)),
        ("sampling.dt", Box::new(|c| c.sampling.dt = 0.0)),
        (
            "integrator.rho_inf",
            Box::new(|c| c.integrator.rho_inf = 1.5),
        ),
        (
            "aero.lambda",
            Box::new(|c| {
                c.aero.enabled = true;
                c.aero.lambda = Some(-1.0);
                c.aero.mu = Some(0.1);
            }),
        ),
        (
            "aero.mach",
            Box::new(|c| {
                c.aero.enabled = true;
                c.aero.mach = 1.0;
                c.aero.lambda = Some(600.0);
                c.aero.mu = Some(0.1);
            }),
        ),
    ];
    for (name, edit) in cases {
        let mut cfg = base.clone();
        edit(&mut cfg);
        expect_error(&cfg, name);
    }
}

// Reference: piston theory outside its domain (1 + (γ−1)/2·M_n ≤ 0) is an error, not NaN.
#[test]
fn piston_domain_is_checked() {
    let mut cfg = ModelConfig::default();
    cfg.aero.enabled = true;
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    let model = Model::new(&cfg).unwrap();
    let n = model.ndof();
    let u: Vec<f64> = (0..n)
        .map(|i| if i % 2 == 1 { -1.0 } else { 0.0 })
        .collect();
    match model.internal_force(&u, &vec![0.0; n]) {
        Err(FemError::PistonTheoryUndefined { normal_mach, .. }) => assert!(normal_mach < -5.0),
        other => panic!("{other:?}"),
    }
}
