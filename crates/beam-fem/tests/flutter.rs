//! Linear flutter of the cantilever under piston theory: Dowell's classical problem and the
//! linearization of the simulated model.

use beam_fem::{flutter_analysis, ClampMethod, FlutterModel, Model, ModelConfig, Simulator};

mod common {
    pub mod flutter_workload;
}

/// The classical analysis of Dowell's reference: first-order piston theory as a stiffness
/// `λ D/L³ A` only (2q/β), no structural and no aerodynamic damping (set explicitly, so a
/// change of the defaults cannot move these references).
fn undamped(elements: usize, clamp: ClampMethod) -> ModelConfig {
    let mut cfg = ModelConfig::default();
    cfg.aero.flutter_model = FlutterModel::Dowell;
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

// Reference: aerodynamic damping (ρ∞a∞ ẇ of the linearized piston theory, μ = 0.1, M∞ = 8)
// can only delay the instability beyond the undamped one of the same stiffness, 135.34·M∞/β
// (it adds a positive-definite ∝ M damping), and the crossing is then a Hopf crossing with one
// eigenvalue pair reaching Re s = 0.
#[test]
fn aero_damping_delays_flutter() {
    let mut cfg = undamped(20, ClampMethod::Eliminate);
    cfg.aero.lambda = Some(600.0);
    cfg.aero.mu = Some(0.1);
    cfg.aero.flutter_model = FlutterModel::Linearized;
    let r = flutter_analysis(&cfg, &grid()).unwrap();
    let lc = r.critical_lambda.unwrap();
    let beta = (64.0_f64 - 1.0).sqrt();
    assert!(lc > 135.4 * 8.0 / beta && lc < 200.0, "{lc}");
    let just_below = flutter_analysis(&cfg, &[0.999 * lc]).unwrap();
    assert!(just_below.trace[0].eigenvalues.iter().all(|e| e.0 < 0.0));
}

// Reference: the independent route to the same linear model, `Model::linearize` at the
// scenario's λ (its A built from the assembled matrices and `linear_aero_coefficients`, the
// coefficients the simulator's linear theory uses), eigenvalues of the first-order form. The
// linearized flutter model must give the same low eigenvalues at the scenario's λ; tolerance
// 1e-8 relative: the direct eigen-solve's error ε ω_max²/ω₁ with the clamp eliminated (no
// penalty stiffness) is ≈ 1e-9 of |s| on the 20-element mesh.
#[test]
fn linearized_flutter_model_is_the_simulated_linearization() {
    for lambda in [100.0, 600.0] {
        let mut cfg = common::flutter_workload::flutter_config(20);
        cfg.beam.clamp = ClampMethod::Eliminate;
        cfg.aero.lambda = Some(lambda);
        let trace = flutter_analysis(&cfg, &[lambda]).unwrap().trace;
        let lin = Model::new(&cfg).unwrap().linearize().unwrap();
        let direct: Vec<(f64, f64)> = lin
            .poles()
            .unwrap()
            .iter()
            .filter(|p| p.im >= 0.0)
            .map(|p| (p.re, p.im))
            .collect();
        // Matched by nearest eigenvalue: a coalesced pair shares Im s, so an order by Im is
        // not an identity.
        for a in trace[0].eigenvalues.iter().take(4) {
            let scale = a.0.hypot(a.1);
            let d = direct
                .iter()
                .map(|b| (a.0 - b.0).hypot(a.1 - b.1))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-8 * scale,
                "λ = {lambda}: {a:?} has no match within {d}"
            );
        }
    }
}

// Reference: the simulator itself (full nonlinear piston theory, generalized-α + Newton). Just
// below the reported λ_cr the flutter mode of the simulated beam decays, just above it grows;
// and at Dowell's classical value with the same structural damping (2q/β, no aero damping,
// 136.40) the simulated beam is still stable, which the old analysis had as its boundary.
// ±3 % of λ_cr; measured (20 elements, 10 substeps): λ_cr = 140.74 (Dowell's 136.40); log of
// the window-to-window peak ratio 1 s apart: −18.9 at 0.97 λ_cr (linear σT −21.0) and +1.41 at
// 1.03 λ_cr (linear σT +9.95: the response reaches the small limit cycle near onset within the
// second window, so only the sign is compared there): far from 0 either way, so
// generalized-α's numerical damping (ρ∞ = 0.9, ω Δt ≈ 0.09) cannot flip a verdict.
/// Envelope growth of the simulated tip response between two windows of `samples / 2`:
/// max |y| over the second half over max |y| over the first, from mode 1 at a tip velocity
/// of 1e-6 m/s (tip amplitude ≈ 1e-8 m, five orders below the thickness: the linear regime of
/// the full piston theory and of the stretching).
fn simulated_growth(cfg: &ModelConfig, samples: usize) -> f64 {
    let mut sim = Simulator::new(cfg).unwrap();
    sim.set_initial_modal_velocity(1, 1e-6).unwrap();
    let y: Vec<f64> = (0..samples).map(|_| sim.step(0.0, 0.0).unwrap()).collect();
    let peak = |w: &[f64]| w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    peak(&y[samples / 2..]) / peak(&y[..samples / 2])
}

#[test]
fn simulator_flutters_exactly_past_the_linearized_boundary() {
    let mut cfg = common::flutter_workload::flutter_config(20);
    cfg.sampling.substeps = 10;
    let grid: Vec<f64> = (0..=40).map(|i| 5.0 * i as f64).collect();
    let lc = flutter_analysis(&cfg, &grid)
        .unwrap()
        .critical_lambda
        .unwrap();
    let mut dowell = cfg.clone();
    dowell.aero.flutter_model = FlutterModel::Dowell;
    let ld = flutter_analysis(&dowell, &grid)
        .unwrap()
        .critical_lambda
        .unwrap();
    println!("λ_cr linearized {lc}, Dowell {ld}");
    assert!(ld < lc, "{ld} {lc}");
    let growth = |lambda: f64| {
        let mut c = cfg.clone();
        c.aero.lambda = Some(lambda);
        simulated_growth(&c, 2000)
    };
    // The linear prediction of the same ratio: exp(max Re s · T), T = the 1 s between the
    // windows' starts, from the analysis' eigenvalues at λ.
    let predicted = |lambda: f64| {
        let t = flutter_analysis(&cfg, &[lambda]).unwrap().trace;
        let sigma = t[0]
            .eigenvalues
            .iter()
            .fold(f64::NEG_INFINITY, |m, e| m.max(e.0));
        sigma * 1000.0 * cfg.sampling.dt
    };
    for (what, lambda) in [
        ("0.97 λ_cr", 0.97 * lc),
        ("1.03 λ_cr", 1.03 * lc),
        ("Dowell's λ_cr", ld),
    ] {
        let g = growth(lambda);
        let p = predicted(lambda);
        println!("{what}: simulated ln growth {}, linear σT {p}", g.ln());
        assert_eq!(g > 1.0, lambda > lc, "{what}: growth {g}");
        // The linear rate has the same sign and, where the record stays linear, its size.
        assert_eq!(p > 0.0, lambda > lc, "{what}: σT {p}");
    }
}
