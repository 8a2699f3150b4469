//! Finite-difference checks of every Jacobian of the internal force
//! C u̇ + (K_L + K_b) u + N(u) G u − f_a(u, u̇) (stiffening and full piston theory).

use beam_fem::{ClampMethod, Model, ModelConfig, PistonTheory, Stretching, StretchingKind};

fn flutter_config(elements: usize, clamp: ClampMethod) -> ModelConfig {
    let mut cfg = ModelConfig::default();
    cfg.beam.elements = elements;
    cfg.beam.clamp = clamp;
    cfg.aero.enabled = true;
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg
}

/// A smooth, large state: tip ≈ 3 cm (N(u) G comparable to K_L), ẇ ≈ 5 m/s (ẇ/a∞ ≈ 1 %).
/// The clamped DOFs stay 0 (with a penalty clamp a displaced root would carry a force
/// k_p·u ≈ 1e6 N whose round-off swamps the finite differences of everything else).
fn state(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let n = model.ndof();
    let clamped = if model.penalty() > 0.0 { 2 } else { 0 };
    let shape = |i: usize, k: f64| {
        if i < clamped {
            0.0
        } else {
            ((i as f64) * k).sin() * (i as f64 / n as f64)
        }
    };
    let u = (0..n).map(|i| 0.03 * shape(i, 0.37)).collect();
    let v = (0..n).map(|i| 5.0 * shape(i, 0.61)).collect();
    (u, v)
}

fn check(cfg: &ModelConfig) {
    let model = Model::new(cfg).unwrap();
    let (u, v) = state(&model);
    let (ju, jv) = model.internal_force_jacobians(&u, &v).unwrap();
    let n = model.ndof();
    for (which, jac) in [("u", &ju), ("v", &jv)] {
        for j in 0..n {
            // Central differences: truncation O(δ²·f''') and round-off O(ε‖f‖/δ), where ‖f‖
            // is dominated by the stretching force N G u ≈ 200 N. In u the cubic stiffening
            // gives truncation ≈ (δ/|u|)² = 1e-8 at δ = 1e-4|u|; in u̇ the only nonlinearity
            // is piston theory in u̇/a∞ ≈ 1 %, so δ = 1e-3|u̇| keeps truncation ≈ 1e-10 and
            // round-off ≈ 1e-14·200/5e-3 ≈ 4e-12.
            let x = if which == "u" { &u } else { &v };
            let scale = x.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
            let d = if which == "u" { 1e-4 } else { 1e-3 } * scale;
            // (the clamped DOFs are perturbed by the same δ although they are 0)
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += d;
            xm[j] -= d;
            let (fp, fm) = if which == "u" {
                (
                    model.internal_force(&xp, &v).unwrap(),
                    model.internal_force(&xm, &v).unwrap(),
                )
            } else {
                (
                    model.internal_force(&u, &xp).unwrap(),
                    model.internal_force(&u, &xm).unwrap(),
                )
            };
            let col: Vec<f64> = (0..n).map(|i| (fp[i] - fm[i]) / (2.0 * d)).collect();
            let norm = (0..n).map(|i| jac[(i, j)].abs()).fold(0.0, f64::max);
            for i in 0..n {
                let err = (col[i] - jac[(i, j)]).abs();
                assert!(
                    err <= 1e-6 * norm.max(1e-300),
                    "{:?} d/d{which}[{j}] row {i}: fd {} vs {} (col norm {norm})",
                    cfg.beam.clamp,
                    col[i],
                    jac[(i, j)]
                );
            }
        }
    }
}

// Reference: central finite differences of `Model::internal_force` (independent of the
// analytic tangent code), error O(δ²) ≈ 1e-10 relative, checked to 1e-6 of the column norm.
#[test]
fn full_model_jacobians_match_finite_differences() {
    for clamp in [ClampMethod::Penalty, ClampMethod::Eliminate] {
        check(&flutter_config(6, clamp));
    }
}

// Reference: as above, each nonlinearity alone (stiffening only; piston only, both readings
// of the stretching coefficient), so a compensating error cannot hide.
#[test]
fn each_nonlinearity_alone() {
    let mut stiffening = flutter_config(5, ClampMethod::Eliminate);
    stiffening.aero.enabled = false;
    check(&stiffening);
    stiffening.beam.stretching = Stretching::Named(StretchingKind::PaperLiteral);
    check(&stiffening);
    let mut piston = flutter_config(5, ClampMethod::Eliminate);
    piston.beam.stretching = Stretching::Named(StretchingKind::None);
    check(&piston);
    piston.aero.theory = PistonTheory::Linear;
    check(&piston);
}
