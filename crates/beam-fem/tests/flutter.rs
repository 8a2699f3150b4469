//! Linear flutter of the cantilever under first-order piston theory (Dowell's λ).

use beam_fem::{flutter_analysis, ClampMethod, ModelConfig};

/// The classical analysis of Dowell's reference: first-order piston theory as a stiffness
/// `λ D/L³ A` only, no structural and no aerodynamic damping (set explicitly, so a change of
/// the defaults cannot move these references).
fn undamped(elements: usize, clamp: ClampMethod) -> ModelConfig {
    let mut cfg = ModelConfig::default();
    cfg.aero.flutter_damping = false;
    cfg.beam.damping = 0.0;
    cfg.beam.elements = elements;
    cfg.beam.clamp = clamp;
    cfg
}

fn grid() -> Vec<f64> {
    (0..=40).map(|i| 5.0 * i as f64).collect()
}

// Reference: Dowell's cantilever in supersonic flow from root to tip (first-order piston
// theory, no damping): flutter by coalescence of modes 1 and 2 at λ_cr ≈ 135.3 (DESIGN.md, the
// literature value). Measured here: 135.342 (20 elements, both clamps) and 135.342 (40
// elements): mesh-converged to 1e-5, so the 1 % tolerance is the literature value's precision.
#[test]
fn critical_lambda_is_dowells_135() {
    let mut freqs = Vec::new();
    for (ne, clamp) in [
        (20, ClampMethod::Penalty),
        (20, ClampMethod::Eliminate),
        (40, ClampMethod::Eliminate),
    ] {
        let r = flutter_analysis(&undamped(ne, clamp), &grid()).unwrap();
        let lc = r.critical_lambda.expect("flutter within λ ≤ 200");
        assert!((lc - 135.3).abs() < 0.01 * 135.3, "{ne} {clamp:?}: {lc}");
        // Bisection refines beyond the grid spacing of 5.
        assert!(lc % 5.0 != 0.0);
        // Modes 1 and 2 merge above the in-vacuo second frequency (67.12 Hz), at 71.78 Hz:
        // measured with 20 elements (both clamps) and 40 elements, which agree to FREQ_TOL,
        // so the value is mesh-converged to its 4 digits; pinned to them.
        let f = r.frequency_hz.unwrap();
        assert!((f - 71.78).abs() < FREQ_TOL, "{ne} {clamp:?}: {f} Hz");
        freqs.push(f);
    }
    let spread = freqs
        .iter()
        .fold(0.0_f64, |m, f| m.max((f - freqs[0]).abs()));
    assert!(
        spread < FREQ_TOL,
        "mesh/clamp spread {spread} Hz: {freqs:?}"
    );
}

/// Half a unit of the 4th digit of the flutter frequency (71.78 Hz).
const FREQ_TOL: f64 = 0.005;

// Reference: coalescence mechanism. Before λ_cr the two lowest eigenvalues are purely
// imaginary and distinct (Im s₁ < Im s₂); just after, modes 1 and 2 share one frequency with
// Re s = ±σ (a complex-conjugate μ pair of M⁻¹K(λ)), while mode 3 stays neutral.
#[test]
fn flutter_is_coalescence_of_modes_1_and_2() {
    let cfg = undamped(20, ClampMethod::Eliminate);
    let lc = flutter_analysis(&cfg, &grid())
        .unwrap()
        .critical_lambda
        .unwrap();
    let r = flutter_analysis(&cfg, &[0.0, 0.99 * lc, 1.01 * lc]).unwrap();
    let before = &r.trace[1].eigenvalues;
    assert!(before[0].0.abs() < 1e-9 * before[0].1 && before[1].0.abs() < 1e-9 * before[1].1);
    assert!(before[1].1 - before[0].1 > 10.0);
    // The flutter frequency lies between the two branches that merge.
    let wf = 2.0
        * std::f64::consts::PI
        * flutter_analysis(&cfg, &grid())
            .unwrap()
            .frequency_hz
            .unwrap();
    assert!(before[0].1 < wf && wf < before[1].1, "{before:?} {wf}");
    let after = &r.trace[2].eigenvalues;
    let (a, b) = (after[0], after[1]);
    assert!(
        (a.1 - b.1).abs() < 1e-9 * a.1,
        "same frequency: {a:?} {b:?}"
    );
    assert!(
        (a.0 + b.0).abs() < 1e-9 * a.1 && a.0.abs() > 1.0,
        "±σ: {a:?} {b:?}"
    );
    assert!(after[2].0.abs() < 1e-9 * after[2].1);
    // At λ = 0 the frequencies are the in-vacuo ones: 2π · (10.71, 67.12) Hz.
    let w = &r.trace[0].eigenvalues;
    assert!((w[0].1 / (2.0 * std::f64::consts::PI) - 10.710).abs() < 1e-3);
}

// Reference: independent method for proportional damping C = r M (r = ζ/m): the damped
// eigenvalues solve s² + r s + μ = 0 with μ the undamped eigenvalues of M⁻¹K(λ); a root
// crosses Re s = 0 when |Im μ| = r √(Re μ). From the undamped trace (s = i√μ ⇒ μ = −s²),
// that crossing is located by bisection on the undamped problem and compared.
#[test]
fn damped_boundary_matches_undamped_eigenvalues() {
    let mut damped = undamped(20, ClampMethod::Eliminate);
    damped.beam.damping = 0.05;
    let r = damped.beam.damping / damped.beam.mass_per_length();
    let ld = flutter_analysis(&damped, &grid())
        .unwrap()
        .critical_lambda
        .unwrap();
    let margin = |l: f64| {
        let t = flutter_analysis(&undamped(20, ClampMethod::Eliminate), &[l]).unwrap();
        t.trace[0]
            .eigenvalues
            .iter()
            .map(|&(re, im)| {
                // μ = −s² = −(re² − im²) − 2 i re im
                let mu_re = im * im - re * re;
                let mu_im = -2.0 * re * im;
                mu_im.abs() - r * mu_re.sqrt()
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (mut lo, mut hi) = (136.0, 200.0);
    assert!(margin(lo) < 0.0 && margin(hi) > 0.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if margin(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    assert!((ld - lo).abs() < 1e-6 * lo, "{ld} vs {lo}");
    assert!(ld > 135.4, "damping delays flutter: {ld}");
}

// Reference: bad input is an error naming the parameter.
#[test]
fn bad_grids_are_rejected() {
    let cfg = undamped(10, ClampMethod::Eliminate);
    for bad in [vec![], vec![-1.0, 2.0], vec![1.0, 1.0], vec![0.0, f64::NAN]] {
        let e = flutter_analysis(&cfg, &bad).unwrap_err().to_string();
        assert!(e.contains("lambdas"), "{e}");
    }
}

// Reference: aerodynamic damping (ρ∞a∞ ẇ from first-order piston theory, μ = 0.1, M∞ = 8)
// can only delay the coalescence instability (it adds a positive-definite ∝ M damping), and the
// crossing is then a Hopf crossing with one eigenvalue pair reaching Re s = 0.
#[test]
fn aero_damping_delays_flutter() {
    let mut cfg = undamped(20, ClampMethod::Eliminate);
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg.aero.flutter_damping = true;
    let r = flutter_analysis(&cfg, &grid()).unwrap();
    let lc = r.critical_lambda.unwrap();
    assert!(lc > 135.4 && lc < 200.0, "{lc}");
    let just_below = flutter_analysis(&cfg, &[0.999 * lc]).unwrap();
    assert!(just_below.trace[0].eigenvalues.iter().all(|e| e.0 < 0.0));
}
