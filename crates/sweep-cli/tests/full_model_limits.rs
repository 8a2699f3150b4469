//! Issue 26, item 1 (part): the performance limits of the exact ZOH linearized FEM, whose
//! zeros must be counted once — a displacement/force ZOH model has relative degree one and
//! `n − 1` finite zeros, so a numerically infinite zero of the pencil (|z| ≈ 8.5e16 before
//! lti's SISO zero dynamics) must not be counted beside the zero at infinity. That error made
//! the full model's ‖T‖∞ bound exactly |p| times the design model's at every placement.

use lti::decompositions::singular_values;
use lti::{Mat, StateSpace};
use sweep_cli::linearized::{linearized_model, zoh_plant};
use sweep_cli::Scenario;

fn flutter(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load("flutter", &o).unwrap()
}

/// σ_min / σ_max of the Rosenbrock matrix `M(z) = [A − z I, B; C, D]` at `z = re + j im`, from
/// its real embedding `[[Re M, −Im M], [Im M, Re M]]` (the same singular values, each twice).
fn rosenbrock_rank_gap(g: &StateSpace, re: f64, im: f64) -> f64 {
    let n = g.nstates();
    let k = n + 1;
    let real = |i: usize, j: usize| match (i < n, j < n) {
        (true, true) => g.a[(i, j)] - if i == j { re } else { 0.0 },
        (true, false) => g.b[(i, 0)],
        (false, true) => g.c[(0, j)],
        (false, false) => g.d[(0, 0)],
    };
    let imag = |i: usize, j: usize| if i == j && i < n { -im } else { 0.0 };
    let m = Mat::<f64>::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
        (true, true) => real(i, j),
        (true, false) => -imag(i, j - k),
        (false, true) => imag(i - k, j),
        (false, false) => real(i - k, j - k),
    });
    let s = singular_values(m.as_ref()).unwrap();
    s[2 * k - 1] / s[0]
}

// Reference (independent method and structure): every non-minimum-phase zero returned for the
// full model makes the Rosenbrock matrix singular — its smallest singular value is ≤ 1e-9 of the
// largest (a zero computed to ~1e-12 moves σ_min by that much; a non-zero point of this
// well-scaled 84-state pencil has σ_min/σ_max ≥ 1e-6 in practice); the count is n − d with d = 1
// (ZOH of a displacement/force model: CB ≠ 0); and the ‖T‖∞ bound of the full model agrees
// with the order-14 design model's (unstable pair kept exactly, the discarded Hankel values
// below 1e-6 of the kept ones) to 2 %, the agreement the ‖S‖∞ bounds already had (0.7 %).
#[test]
fn full_zoh_model_counts_each_zero_once() {
    for overrides in [
        vec![],
        vec!["sensor.location=0.9"],
        vec!["actuator.location=0.7", "sensor.location=0.8"],
    ] {
        let mut o = vec!["identification.method=linearized", "synthesis.order=14"];
        o.extend(overrides.iter().copied());
        let s = flutter(&o);
        let full = zoh_plant(&s).unwrap();
        let n = full.nstates();
        assert_eq!(full.relative_degree().unwrap(), 1, "{overrides:?}");
        let zeros = full.zeros().unwrap();
        assert_eq!(zeros.len(), n - 1, "{overrides:?}");
        let lin = linearized_model(&s).unwrap();
        let l = &lin.full_limits;
        assert_eq!(l.zeros_at_infinity, 1);
        for &(re, im) in &l.nonminimum_phase_zeros {
            let gap = rosenbrock_rank_gap(&full, re, im);
            assert!(
                gap < 1e-9,
                "{overrides:?}: zero ({re}, {im}) has rank gap {gap:e}"
            );
        }
        let reduced = hinf::performance_limits(&lin.model).unwrap();
        let ratio_t = l.complementary_bound / reduced.complementary_bound;
        let ratio_s = l.sensitivity_bound / reduced.sensitivity_bound;
        assert!(
            (ratio_t - 1.0).abs() < 0.02 && (ratio_s - 1.0).abs() < 0.02,
            "{overrides:?}: full/reduced ‖T‖ bound {ratio_t}, ‖S‖ bound {ratio_s} (full {l:?})"
        );
    }
}

// Reference (independent path): `aeroctl limits`' grid splices one ZOH per actuator with the
// sensors' measurement rows; each entry must equal the limits of the ZOH model built directly
// for that (actuator, sensor) scenario (`zoh_plant`, whose exponential of [A B; 0 0] differs
// only in rounding: 1e-9 relative on the bounds, exact counts).
#[test]
fn placement_map_matches_the_directly_built_models() {
    let s = flutter(&[]);
    let (act, sen) = ([0.6, 1.0], [0.3, 0.9, 1.0]);
    let map = sweep_cli::placement::placement_map(&s, &act, &sen).unwrap();
    assert_eq!(map.placements.len(), 6);
    for p in &map.placements {
        let direct = s
            .edited(|s| {
                s.actuator.location = p.actuator;
                s.sensor.location = p.sensor;
            })
            .unwrap();
        let l = hinf::performance_limits(&zoh_plant(&direct).unwrap()).unwrap();
        let q = &p.limits;
        assert_eq!(l.unstable_poles.len(), q.unstable_poles.len());
        assert_eq!(
            l.nonminimum_phase_zeros.len(),
            q.nonminimum_phase_zeros.len()
        );
        for (a, b) in [
            (l.sensitivity_bound, q.sensitivity_bound),
            (l.complementary_bound, q.complementary_bound),
        ] {
            assert!((a - b).abs() <= 1e-9 * a, "{p:?}: {a} vs {b}");
        }
    }
    // the best placement has the lowest ‖S‖∞ bound of the grid
    let best = map.best(1)[0].limits.sensitivity_bound;
    assert!(map
        .placements
        .iter()
        .all(|p| p.limits.sensitivity_bound >= best));
    // bad grids name the option
    for (a, s_) in [
        (vec![0.0], vec![1.0]),
        (vec![1.0], vec![1.5]),
        (vec![], vec![1.0]),
    ] {
        let e = sweep_cli::placement::placement_map(&s, &a, &s_)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--actuators") || e.contains("--sensors"), "{e}");
    }
}

/// Spectral radius of `[A + B D_K C, B C_K; B_K C, A_K]`, assembled here from the matrices
/// (independent of the generalized-plant interconnection the library closes the loop with).
/// Positive feedback `u = K y`, as every aeroctl loop.
fn closed_loop_radius_by_hand(g: &StateSpace, k: &StateSpace) -> f64 {
    let (n, nk) = (g.nstates(), k.nstates());
    let a = Mat::<f64>::from_fn(n + nk, n + nk, |i, j| match (i < n, j < n) {
        (true, true) => g.a[(i, j)] + g.b[(i, 0)] * k.d[(0, 0)] * g.c[(0, j)],
        (true, false) => g.b[(i, 0)] * k.c[(0, j - n)],
        (false, true) => k.b[(i - n, 0)] * g.c[(0, j)],
        (false, false) => k.a[(i - n, j - n)],
    });
    // poles() balances first: the ZOH matrix mixes [u; u̇] scales (‖M⁻¹K‖ = ω_max²), which an
    // unbalanced eigen-solve resolves to only a few digits
    let zero = |r, c| Mat::<f64>::zeros(r, c);
    StateSpace::new(
        a,
        zero(n + nk, 1),
        zero(1, n + nk),
        zero(1, 1),
        g.sample_time,
    )
    .unwrap()
    .poles()
    .unwrap()
    .iter()
    .map(|z| z.norm())
    .fold(0.0, f64::max)
}

// Reference (independent assembly, and the README's measured orders): the order-6 reduced
// flutter design destabilizes the full model at λ = 600 (spectral radius 1.15), the order-14
// one stabilizes it; the check's radius equals the hand-assembled loop's to 1e-12 and its
// verdict follows it. `aeroctl design` refuses the order-6 controller naming synthesis.order.
#[test]
fn designs_on_the_reduced_model_are_judged_on_the_full_one() {
    use sweep_cli::design::design_linearized;
    use sweep_cli::full_model::check_on_full_model;
    for (order, stable) in [("synthesis.order=6", false), ("synthesis.order=14", true)] {
        let s = flutter(&["identification.method=linearized", order]);
        let (_, d) = design_linearized(&s).unwrap();
        let check = check_on_full_model(&s, &d.controller).unwrap();
        let by_hand = closed_loop_radius_by_hand(&zoh_plant(&s).unwrap(), &d.controller);
        assert!(
            (check.closed_loop_radius - by_hand).abs() < 1e-12,
            "{order}: {} vs {by_hand}",
            check.closed_loop_radius
        );
        assert_eq!(check.stable, stable, "{order}: radius {by_hand}");
        assert_eq!(check.stable, by_hand < 1.0);
        if stable {
            assert!(check.sensitivity_ratio >= 1.0 && check.complementary_ratio >= 1.0);
        } else {
            assert!(check.sensitivity_peak.is_infinite() && check.disk_margin == 0.0);
        }
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aeroctl"))
        .args([
            "design",
            "--case",
            "flutter",
            "--set",
            "identification.method=linearized",
            "--set",
            "synthesis.order=6",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("synthesis.order") && err.contains("spectral radius"),
        "{err}"
    );
}

// Issue 26, item 1: `aeroctl limits --lambdas` over actuator × sensor × λ. Reference: the
// single-λ path, `aeroctl limits --set aero.lambda=λ`, whose `limits.csv` rows must appear
// unchanged (after the λ column) in the λ grid's; the worst bounds per pair are the maxima
// over those single-λ files. Bad λ values name aero.lambda.
#[test]
fn limits_over_a_lambda_grid_match_the_single_lambda_runs() {
    let dir = tempfile::tempdir().unwrap();
    let grid = ["--actuators", "0.6,1.0", "--sensors", "0.5,0.9,1.0"];
    let run = |extra: &[&str], out: &std::path::Path| {
        let mut args = vec!["limits", "--case", "flutter"];
        args.extend(grid);
        args.extend(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_aeroctl"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("limits.csv")).unwrap()
    };
    let lambdas = ["0", "300", "600"];
    let all = run(&["--lambdas", "0,300,600"], &dir.path().join("all"));
    let mut lines = all.lines();
    let header = lines.next().unwrap();
    let mut expected = Vec::new();
    for l in lambdas {
        let set = format!("aero.lambda={l}");
        let one = run(&["--set", &set], &dir.path().join(l));
        let mut rows = one.lines();
        assert_eq!(header, format!("lambda,{}", rows.next().unwrap()));
        for r in rows {
            expected.push((l.parse::<f64>().unwrap(), r.to_string()));
        }
    }
    let got: Vec<&str> = lines.collect();
    assert_eq!(got.len(), 3 * 6);
    for (g, (l, r)) in got.iter().zip(&expected) {
        assert_eq!(*g, format!("{l},{r}"));
    }
    // worst bounds over λ, per pair, from the single-λ rows (columns 5 and 6 of limits.csv)
    let s = flutter(&[]);
    let env = sweep_cli::placement::placement_envelope(
        &s,
        &[0.6, 1.0],
        &[0.5, 0.9, 1.0],
        &[0.0, 300.0, 600.0],
    )
    .unwrap();
    for (i, w) in env.worst.iter().enumerate() {
        let bound = |col: usize| {
            (0..3)
                .map(|k| {
                    let cells: Vec<&str> = expected[6 * k + i].1.split(',').collect();
                    cells[col].parse::<f64>().unwrap()
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        // the CSV has 9 significant digits
        for (got, col) in [
            (w.limits.sensitivity_bound, 5),
            (w.limits.complementary_bound, 6),
        ] {
            assert!((got - bound(col)).abs() <= 1e-8 * got.max(1.0), "{w:?}");
        }
    }
    let e = sweep_cli::placement::placement_envelope(&s, &[1.0], &[1.0], &[-5.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("aero.lambda") && e.contains("-5"), "{e}");
    let e = sweep_cli::placement::placement_envelope(&s, &[1.0], &[1.0], &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("--lambdas"), "{e}");
}
