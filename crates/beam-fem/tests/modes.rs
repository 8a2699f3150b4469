//! Natural frequencies against the Euler–Bernoulli cantilever (Blevins 1979, βₙL roots of
//! cos βL cosh βL = −1), penalty vs elimination, and the h⁴ convergence of Hermite cubics.

use beam_fem::{
    analytic_cantilever_frequencies, ClampMethod, Model, ModelConfig, CANTILEVER_ROOTS,
};

fn frequencies(clamp: ClampMethod, elements: usize, penalty_scale: f64, count: usize) -> Vec<f64> {
    let mut cfg = ModelConfig::default();
    cfg.beam.clamp = clamp;
    cfg.beam.elements = elements;
    cfg.beam.penalty_scale = penalty_scale;
    Model::new(&cfg)
        .unwrap()
        .modes(count)
        .unwrap()
        .frequencies_hz
}

fn relative_errors(clamp: ClampMethod, elements: usize, count: usize) -> Vec<f64> {
    let fem = frequencies(clamp, elements, 1e4, count);
    let exact = analytic_cantilever_frequencies(&ModelConfig::default().beam, count);
    fem.iter().zip(&exact).map(|(f, e)| (f - e) / e).collect()
}

// Reference: the roots satisfy cos βL cosh βL + 1 = 0 to round-off, and round to the tabulated
// 7-digit values 1.875104, 4.694091, 7.854757, 10.995541, 14.137168 (Blevins table 8-1).
#[test]
fn roots_solve_the_characteristic_equation() {
    let table = [1.875104, 4.694091, 7.854757, 10.995541, 14.137168];
    for (b, t) in CANTILEVER_ROOTS.iter().zip(table) {
        let f = b.cos() * b.cosh() + 1.0;
        // |d/dβ (cos β cosh β)| ~ cosh β, so a root good to ε·β leaves f ~ ε β cosh β.
        assert!(f.abs() < 10.0 * f64::EPSILON * b * b.cosh(), "{b}: {f}");
        assert!((b - t).abs() < 5e-7);
    }
}

// Reference: analytic cantilever frequencies. Hermite cubics with consistent mass converge from
// above with error ≈ C (βₙh)⁴; on the paper's 20-element mesh modes 1–4 are within 1e-4 and
// mode 5 is 1.69e-4 high (β₅h = 0.71), a discretization error, not a bug (see the h⁴ test).
// From 23 elements on all five are within 1e-4.
#[test]
fn first_five_frequencies_match_analytic() {
    for clamp in [ClampMethod::Penalty, ClampMethod::Eliminate] {
        let e20 = relative_errors(clamp, 20, 5);
        for (k, e) in e20.iter().enumerate().take(4) {
            assert!(*e > 0.0 && *e < 1e-4, "{clamp:?} mode {}: {e}", k + 1);
        }
        assert!(
            e20[4] > 1e-4 && e20[4] < 2e-4,
            "{clamp:?} mode 5: {}",
            e20[4]
        );
        let e23 = relative_errors(clamp, 23, 5);
        for (k, e) in e23.iter().enumerate() {
            assert!(e.abs() < 1e-4, "{clamp:?} 23 elements, mode {}: {e}", k + 1);
        }
    }
}

// Reference: Hermite-cubic eigenvalue error O(h⁴) (Strang & Fix, "An Analysis of the Finite
// Element Method", §6.3: eigenvalue error h^{2(k+1−m)} = h⁴ for cubics, m = 2): halving h must
// divide the frequency error by ≈ 16 in the asymptotic range.
#[test]
fn error_falls_like_h4() {
    let coarse = relative_errors(ClampMethod::Eliminate, 20, 5);
    let fine = relative_errors(ClampMethod::Eliminate, 40, 5);
    for k in 1..5 {
        let ratio = coarse[k] / fine[k];
        assert!(
            (14.0..18.0).contains(&ratio),
            "mode {}: ratio {ratio}",
            k + 1
        );
        let order = ratio.log2();
        assert!((order - 4.0).abs() < 0.2, "mode {}: order {order}", k + 1);
    }
}

// Reference: the eliminated clamp (exact w(0) = w'(0) = 0). The penalty clamp is a spring of
// stiffness k_p = s·max diag K_L; its compliance error falls like 1/s until round-off. The study
// on the 20-element mesh (first five modes, max relative difference to elimination, measured):
// s = 1 → 2.1e-3; 1e2 → 2.1e-5; 1e4 (default) → 2.1e-7; 1e6 → 2.1e-9; 1e8 → 2.1e-11;
// 1e12 → 5e-14. With the
// inverted eigenproblem (see `Model::modes`) large s costs no accuracy, but a moderate 1e4 is
// kept as DESIGN.md asks because the time integrator's tangent and the linearized model's
// stiff penalty mode (ω ~ √k_p) are better conditioned with it.
#[test]
fn penalty_agrees_with_elimination() {
    let exact = frequencies(ClampMethod::Eliminate, 20, 1e4, 5);
    let diff = |s: f64| {
        frequencies(ClampMethod::Penalty, 20, s, 5)
            .iter()
            .zip(&exact)
            .map(|(p, e)| ((p - e) / e).abs())
            .fold(0.0, f64::max)
    };
    let study: Vec<(f64, f64)> = [1.0, 1e2, 1e4, 1e6, 1e8, 1e12]
        .iter()
        .map(|&s| (s, diff(s)))
        .collect();
    println!("penalty study (scale, max rel. diff): {study:?}");
    assert!(
        study[0].1 > 1e-4,
        "a unit penalty is too soft to be a clamp"
    );
    assert!(study[2].1 < 1e-6, "default penalty 1e4: {}", study[2].1);
    assert!(study[4].1 < 1e-10, "penalty 1e8: {}", study[4].1);
    // Monotone until the round-off floor.
    assert!(study[1].1 < study[0].1 && study[2].1 < study[1].1 && study[3].1 < study[2].1);
}

// Reference: mass normalization φᵀMφ = 1 and K-orthogonality φᵢᵀKφⱼ = ωᵢ² δᵢⱼ (exact for the
// discrete eigenvectors, so round-off tolerances).
#[test]
fn shapes_are_mass_normalized() {
    let mut cfg = ModelConfig::default();
    cfg.beam.clamp = ClampMethod::Eliminate;
    let model = Model::new(&cfg).unwrap();
    let modes = model.modes(4).unwrap();
    for (i, si) in modes.shapes.iter().enumerate() {
        let ui = &si[2..];
        assert!(si[si.len() - 2] > 0.0);
        for (j, sj) in modes.shapes.iter().enumerate() {
            let uj = &sj[2..];
            let m = model.mass().bilinear(ui, uj);
            let k = model.stiffness().bilinear(ui, uj);
            let w2 = (2.0 * std::f64::consts::PI * modes.frequencies_hz[i]).powi(2);
            if i == j {
                assert!((m - 1.0).abs() < 1e-10);
                assert!((k - w2).abs() < 1e-9 * w2);
            } else {
                assert!(m.abs() < 1e-10 && k.abs() < 1e-9 * w2);
            }
        }
    }
}
