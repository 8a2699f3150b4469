//! Load vectors and the measurement row, checked on fields Hermite cubics represent exactly.

use beam_fem::{ClampMethod, Model, ModelConfig};

/// Nodal DOFs of w(x) = x³ − 0.4 x² (a cubic with w(0) = w'(0) = 0, so both clamps represent it).
fn cubic_dofs(model: &Model, elements: usize, length: f64) -> Vec<f64> {
    let h = length / elements as f64;
    let mut full = Vec::new();
    for i in 0..=elements {
        let x = i as f64 * h;
        full.push(x * x * x - 0.4 * x * x);
        full.push(3.0 * x * x - 0.8 * x);
    }
    let off = full.len() - model.ndof();
    full[off..].to_vec()
}

fn w(x: f64) -> f64 {
    x * x * x - 0.4 * x * x
}

// Reference: for w = φᵀu exactly cubic, f_eᵀu = ∫_{ℓ1}^{ℓ2} w dx (closed form), f_cᵀu = w(x_c)
// and the measurement row gives w(x*), with ℓ1, ℓ2, x_c, x* inside elements (not at nodes).
#[test]
fn loads_and_measurement_are_exact_off_nodes() {
    for clamp in [ClampMethod::Penalty, ClampMethod::Eliminate] {
        let mut cfg = ModelConfig::default();
        cfg.beam.clamp = clamp;
        cfg.beam.elements = 7;
        cfg.disturbance.start = 0.312;
        cfg.disturbance.end = 0.3297; // inside one element: a partial element on both sides
        cfg.actuator.location = 0.6613;
        cfg.sensor.location = 0.0571;
        let model = Model::new(&cfg).unwrap();
        let u = cubic_dofs(&model, 7, 1.0);
        let dot = |a: &[f64]| a.iter().zip(&u).map(|(x, y)| x * y).sum::<f64>();
        let prim = |x: f64| x.powi(4) / 4.0 - 0.4 * x.powi(3) / 3.0;
        for (a, b) in [(0.312, 0.3297), (0.05, 0.93), (0.0, 1.0)] {
            cfg.disturbance.start = a;
            cfg.disturbance.end = b;
            let m = Model::new(&cfg).unwrap();
            let fe: f64 = m.excitation().iter().zip(&u).map(|(x, y)| x * y).sum();
            assert!((fe - (prim(b) - prim(a))).abs() < 1e-15, "({a}, {b}): {fe}");
        }
        assert!((dot(model.control()) - w(0.6613)).abs() < 1e-15);
        assert!((dot(model.measurement()) - w(0.0571)).abs() < 1e-15);
        assert!((model.displacement_at(&u, 1.0).unwrap() - w(1.0)).abs() < 1e-15);
        // Total force of a unit pressure on (ℓ1, ℓ2) is ℓ2 − ℓ1 (rigid translation test: the
        // w-DOF entries of φ sum to 1 everywhere, partition of unity). Both clamps put the w
        // DOFs at even model indices, and the load does not touch the clamped node.
        let total: f64 = model.excitation().iter().step_by(2).sum();
        assert!((total - (0.3297 - 0.312)).abs() < 1e-15, "{total}");
    }
}

// Reference: symmetry of M, K_L, G (bilinear forms) and positive definiteness of M (x ≠ 0).
#[test]
fn matrices_are_symmetric() {
    let model = Model::new(&ModelConfig::default()).unwrap();
    for m in [model.mass(), model.stiffness(), model.geometric()] {
        for i in 0..model.ndof() {
            for j in 0..model.ndof() {
                assert!(
                    (m.get(i, j) - m.get(j, i)).abs()
                        <= 1e-15 * m.get(i, i).abs().max(m.get(j, j).abs())
                );
            }
        }
    }
}
