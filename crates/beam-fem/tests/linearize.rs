//! The linearized state-space model and its exact-ZOH discretization.

use beam_fem::{ClampMethod, Model, ModelConfig};
use faer::prelude::Solve;
use faer::Mat;

/// Static gain −C A⁻¹ B (continuous) or C (I − A)⁻¹ B (discrete) from input `k` to y.
fn dc_gain(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, k: usize, discrete: bool) -> f64 {
    let n = a.nrows();
    let m = if discrete {
        Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - a[(i, j)])
    } else {
        Mat::from_fn(n, n, |i, j| -a[(i, j)])
    };
    let x = m.partial_piv_lu().solve(b.col(k).as_mat());
    (0..n).map(|i| c[(0, i)] * x[(i, 0)]).sum()
}

// Reference: Euler–Bernoulli statics. A tip force P deflects the tip by P L³/(3D); a uniform
// pressure q on (ℓ1, ℓ2) by q ∫ x²(3L − x)/(6D) dx over (ℓ1, ℓ2) (unit-load method). Static
// solutions are cubic between load discontinuities, which Hermite cubics represent exactly, so
// the FE gain is exact up to the clamp and round-off. The dense solve with the unbalanced
// 2n×2n state matrix (κ ≈ ω_max²/ω₁² ≈ 1e7 at 20 elements) leaves ≈ κε ≈ 1e-9 (measured
// 1.3e-9 with elimination); the penalty clamp's compliance adds ~1e-7 (see tests/modes.rs).
#[test]
fn static_gains_are_euler_bernoulli() {
    for (clamp, tol) in [(ClampMethod::Eliminate, 1e-8), (ClampMethod::Penalty, 1e-6)] {
        let mut cfg = ModelConfig::default();
        cfg.beam.clamp = clamp;
        let model = Model::new(&cfg).unwrap();
        let d = cfg.beam.bending_stiffness();
        let l = cfg.beam.length;
        let tip = l.powi(3) / (3.0 * d);
        let prim = |x: f64| (l * x.powi(3) - x.powi(4) / 4.0) / (6.0 * d);
        let dist = prim(cfg.disturbance.end) - prim(cfg.disturbance.start);
        let sys = model.linearize().unwrap();
        let g_u = dc_gain(&sys.a, &sys.b, &sys.c, 0, false);
        let g_w = dc_gain(&sys.a, &sys.b, &sys.c, 1, false);
        assert!((g_u - tip).abs() < tol * tip, "{clamp:?}: {g_u} vs {tip}");
        assert!(
            (g_w - dist).abs() < tol * dist,
            "{clamp:?}: {g_w} vs {dist}"
        );
        // The ZOH model has the same static gains (a held constant input reaches the same
        // equilibrium), checking c2d's B_d = ∫e^{Aτ}dτ B through the balancing transform.
        let zoh = model.discretize_zoh().unwrap();
        assert_eq!(zoh.dt(), cfg.sampling.dt);
        let z_u = dc_gain(&zoh.a, &zoh.b, &zoh.c, 0, true);
        assert!(
            (z_u - tip).abs() < 1e3 * tol * tip,
            "{clamp:?} ZOH: {z_u} vs {tip}"
        );
    }
}

// Reference: the modal frequencies (the independent, inverted symmetric eigenproblem). With
// C = (ζ/m) M every mode has s = −r/2 ± i√(ω² − r²/4), r = ζ/m.
#[test]
fn poles_are_the_damped_modes() {
    let mut cfg = ModelConfig::default();
    cfg.beam.clamp = ClampMethod::Eliminate;
    let model = Model::new(&cfg).unwrap();
    let r = model.damping_rate();
    let modes = model.modes(4).unwrap();
    let sys = model.linearize().unwrap();
    let mut poles: Vec<(f64, f64)> = sys
        .a
        .eigenvalues()
        .unwrap()
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| (z.re, z.im))
        .collect();
    poles.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (k, f) in modes.frequencies_hz.iter().enumerate() {
        let w = 2.0 * std::f64::consts::PI * f;
        let wd = (w * w - r * r / 4.0).sqrt();
        // The eigen-solver's absolute error on the unbalanced state matrix is ≈ ε‖A‖_F
        // (‖M⁻¹K‖ ≈ ω_max² ≈ 4e10): measured 3.5e-6 on Re s of mode 1.
        let tol = 1e3 * f64::EPSILON * sys.a.norm_l2();
        assert!(
            (poles[k].0 + r / 2.0).abs() < tol,
            "{:?} (tol {tol})",
            poles[k]
        );
        assert!((poles[k].1 - wd).abs() < tol, "{:?} vs {wd}", poles[k]);
    }
}
