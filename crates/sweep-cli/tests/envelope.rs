//! Issue 26, item 3: a controller designed over `synthesis.robust_over` is checked on the full
//! linearized FEM over the envelope's grid, and the design models of `identification.method =
//! "linearized"` are the reduced exact-ZOH models at each condition (not ARX identifications).

mod common;

use common::closed_loop_radius;
use lti::{Mat, StateSpace};
use sweep_cli::envelope::check_envelope;
use sweep_cli::linearized::{linearized_model, zoh_plant};
use sweep_cli::Scenario;

/// The scenario. No `lti::sequential_dense_kernels` here (`aeroctl` calls it): the library's
/// results do not depend on faer's global parallelism, which
/// `envelope_refinement_gives_the_cli_bits_in_the_library` checks against the CLI (before the
/// decompositions fixed their own, this file had to pin it: the refinement's round-1 γ was
/// 3.7905 here against 3.7228 from `aeroctl design`).
fn load(case: &str, overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(case, &o).unwrap()
}

fn static_gain(value: f64, dt: f64) -> StateSpace {
    StateSpace::static_gain(
        Mat::from_fn(1, 1, |_, _| value),
        lti::SampleTime::Discrete(dt),
    )
    .unwrap()
}

// Reference (independent method): with K = 0 the loop is the open-loop beam, whose flutter
// boundary `beam_fem::flutter_analysis` finds from the continuous eigenvalues of the
// linearized FEM (λ_cr = 140.74 for the flutter case); the exact ZOH maps Re s > 0 to |z| > 1,
// so the check must call exactly the grid points above λ_cr unstable. And at every point its
// spectral radius equals that of the closed loop assembled by hand, to 1e-9 (two eigenvalue
// computations of one 84-state matrix, reached through different constructions).
#[test]
fn open_loop_envelope_is_unstable_exactly_above_the_flutter_boundary() {
    let s = load(
        "flutter",
        &[
            "synthesis.method=fixed-order",
            "synthesis.robust_over={\"aero.lambda\"=[100.0, 180.0]}",
            "synthesis.envelope_step=10",
        ],
    );
    let zero = static_gain(0.0, s.sampling.dt);
    let check = check_envelope(&s, &zero).unwrap().unwrap();
    let lambdas: Vec<f64> = (0..=150).map(|i| i as f64 * 2.0).collect();
    let cr = beam_fem::flutter_analysis(&s.model(), &lambdas)
        .unwrap()
        .critical_lambda
        .unwrap();
    assert!((cr - 140.74).abs() < 0.05, "λ_cr = {cr}");
    assert_eq!(check.points.len(), 9, "100, 110, ..., 180");
    for p in &check.points {
        let l: f64 = p.value.parse().unwrap();
        assert_eq!(
            p.check.stable,
            l < cr,
            "λ = {l}: {:?}",
            p.check.closed_loop_radius
        );
        let g = zoh_plant(&s.with_value("aero.lambda", toml::Value::Float(l)).unwrap()).unwrap();
        let by_hand = closed_loop_radius(&g, &zero);
        assert!(
            (by_hand - p.check.closed_loop_radius).abs() < 1e-9,
            "λ = {l}: {by_hand} by hand, {} checked",
            p.check.closed_loop_radius
        );
    }
    assert_eq!(check.unstable_points, 4, "150, 160, 170, 180");
    let e = check.require_stable().unwrap_err().to_string();
    assert!(
        e.contains("aero.lambda = 150.0, 160.0, 170.0, 180.0") && e.contains("4 of the 9"),
        "{e}"
    );
}

// Reference (independent method): the stable λ-interval of a designed controller from the
// closed-loop flutter analysis (`closed_loop_flutter`, bisection of the closed-loop spectral
// radius to 1e-9 of the bracket) and the envelope check's pointwise verdicts agree: a grid
// point is stable iff it lies inside that interval; its radius equals the hand-assembled loop's.
#[test]
fn envelope_verdicts_match_the_stable_interval_of_the_near_limit_design() {
    let s = load("flutter-near-limit", &[]);
    let (_, d) = sweep_cli::design::design_linearized(&s).unwrap();
    let k = &d.controller;
    let grid: Vec<f64> = (0..=30).map(|i| 450.0 + 10.0 * i as f64).collect();
    let cl = sweep_cli::closed_loop_flutter::closed_loop_flutter(&s, k, &grid).unwrap();
    let (lo, hi) = (
        cl.critical_lambda_below.unwrap(),
        cl.critical_lambda_above.unwrap(),
    );
    assert!(lo < 600.0 && 600.0 < hi, "({lo}, {hi})");
    let env = s
        .edited(|e| {
            e.synthesis.method = sweep_cli::config::SynthesisMethod::FixedOrder;
            e.synthesis.robust_over =
                [("aero.lambda".to_string(), vec![450.0.into(), 750.0.into()])].into();
            e.synthesis.envelope_step = Some(10.0);
        })
        .unwrap();
    let check = check_envelope(&env, k).unwrap().unwrap();
    let mut inside = 0;
    for p in &check.points {
        let l: f64 = p.value.parse().unwrap();
        assert_eq!(p.check.stable, lo < l && l < hi, "λ = {l} vs ({lo}, {hi})");
        inside += usize::from(p.check.stable);
        let g = zoh_plant(
            &env.with_value("aero.lambda", toml::Value::Float(l))
                .unwrap(),
        )
        .unwrap();
        let by_hand = closed_loop_radius(&g, k);
        assert!(
            (by_hand - p.check.closed_loop_radius).abs() < 1e-9,
            "λ = {l}: {by_hand} vs {}",
            p.check.closed_loop_radius
        );
    }
    assert!(inside >= 2 && !check.stable, "{inside} stable points");
}

// Issue 26, item 3: with `identification.method = "linearized"` each design model of
// `synthesis.robust_over` is the reduced ZOH model at its own condition (before session 12
// it was an ARX model identified from a record on the limit cycle, and order 22 "was not
// identified"). Reference: `linearized_model` at each λ gives the model's state count (the
// generalized plant adds the weights' states, none for the preset's static weights).
#[test]
fn linearized_design_models_are_the_reduced_zoh_models_at_each_condition() {
    let s = load(
        "flutter-near-limit",
        &[
            "synthesis.method=fixed-order",
            "synthesis.robust_over={\"aero.lambda\"=[100.0, 450.0, 600.0]}",
        ],
    );
    let settings = s.robust_scenarios().unwrap();
    let plants = sweep_cli::design::design_models(&settings, 0, &|g| {
        sweep_cli::design::generalized_plant(&s, g)
    })
    .unwrap();
    for ((setting, sc), p) in settings.iter().zip(&plants) {
        let m = linearized_model(sc).unwrap();
        assert_eq!(p.nstates(), m.order, "{setting}");
        let unstable = if sc.aero.lambda.unwrap() > 140.74 {
            2
        } else {
            0
        };
        assert_eq!(m.unstable_order, unstable, "{setting}");
    }
}

// Issue 26, item 3's target on golden data: `tests/data/envelope-controller-order8.json` is the
// order-8 controller of
//   aeroctl design --case flutter-near-limit --set synthesis.method=fixed-order
//     --set synthesis.controller_order=8
//     --set 'synthesis.robust_over={"aero.lambda"=[0.0,100.0,180.0,300.0,400.0]}'
//     --set synthesis.envelope_step=5 --set synthesis.fixed_order.max_iterations=3000
// (session 12; `controller` of its design.json). Checked on the full linearized FEM at the 81
// points λ = 0, 5, …, 400 it must be stable at every one — each verdict confirmed by the
// hand-assembled closed loop's spectral radius (< 1 − 1e-9, the two computations agreeing to
// 1e-9) — with ‖S‖∞ ≤ 6 on [0, 300] and ≤ 10 on [0, 400] (the targets; it has 3.64).
#[test]
fn golden_envelope_controller_is_stable_from_0_to_400() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/envelope-controller-order8.json"
    );
    let (k, _) = sweep_cli::controller::read(std::path::Path::new(path)).unwrap();
    assert_eq!(k.nstates(), 8);
    let s = load(
        "flutter-near-limit",
        &[
            "synthesis.method=fixed-order",
            "synthesis.robust_over={\"aero.lambda\"=[0.0, 100.0, 180.0, 300.0, 400.0]}",
            "synthesis.envelope_step=5",
        ],
    );
    let check = check_envelope(&s, &k).unwrap().unwrap();
    assert_eq!(check.points.len(), 81);
    assert!(check.stable, "{check}");
    for p in &check.points {
        let l: f64 = p.value.parse().unwrap();
        let g = zoh_plant(&s.with_value("aero.lambda", toml::Value::Float(l)).unwrap()).unwrap();
        let by_hand = closed_loop_radius(&g, &k);
        assert!(by_hand < 1.0 - 1e-9, "λ = {l}: radius {by_hand}");
        assert!(
            (by_hand - p.check.closed_loop_radius).abs() < 1e-9,
            "λ = {l}"
        );
        let target = if l <= 300.0 { 6.0 } else { 10.0 };
        assert!(
            p.check.sensitivity_peak <= target,
            "λ = {l}: {}",
            p.check.sensitivity_peak
        );
    }
}

// Issue 26, item 3: the envelope's refinement (`synthesis.envelope_refinement`,
// `sweep_cli::envelope_design`) on a small case (order 4, design values λ = 100, 300, checked
// every 25: its first controller is unstable at 7 grid points, the second stable with ‖S‖∞
// 11.6 at λ = 175, the third stable with the largest ‖S‖∞ at a design value). References: its first round is the plain design over the given values (the same
// search from the same starts, so the same γ to the bit); each later round's design set is the
// last one's plus the point it added, a grid point not yet in it, chosen by the rule of the
// module docs as recomputed here from an independent check of the kept controller; the kept
// controller's re-check reproduces its round's record, and no round scores better.
/// The overrides of the refinement tests (the case is `flutter-near-limit`): the models of the
/// general default tolerance 1e-3 and no continuation, instead of a refined envelope's
/// defaults (`sweep_cli::config::envelope_defaults`), to keep them fast.
const REFINEMENT_SET: [&str; 8] = [
    "synthesis.method=fixed-order",
    "synthesis.controller_order=4",
    "synthesis.robust_over={\"aero.lambda\"=[100.0, 300.0]}",
    "synthesis.envelope_step=25",
    "synthesis.fixed_order.max_iterations=300",
    "synthesis.fixed_order.random_starts=1",
    "identification.hsv_tolerance=1e-3",
    "synthesis.envelope_continuation=0",
];

// Reference: the `aeroctl design --json` binary on the same case and keys. The library in this
// process (faer's default global parallelism) and the CLI (`Par::Seq`) must give the same bits
// for every round's γ and check (the project's determinism rule); when the decompositions took
// faer's global setting, round 1 was 3.790488843724761 here against 3.722800233821183 from the
// CLI.
#[test]
fn envelope_refinement_gives_the_cli_bits_in_the_library() {
    let mut set = REFINEMENT_SET.to_vec();
    set.push("synthesis.envelope_refinement=3");
    let s = load("flutter-near-limit", &set);
    let (_, _, r) = sweep_cli::envelope_design::design_linearized(&s).unwrap();
    let r = r.expect("a refinement record");
    let mut args = vec!["design", "--case", "flutter-near-limit", "--json"];
    for kv in &set {
        args.extend(["--set", kv]);
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aeroctl"))
        .args(&args)
        .output()
        .expect("aeroctl runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rounds = cli["refinement"]["rounds"].as_array().expect("CLI rounds");
    assert_eq!(rounds.len(), r.rounds.len(), "{r}");
    for (mine, theirs) in r.rounds.iter().zip(rounds) {
        assert_eq!(
            mine.gamma.to_bits(),
            theirs["gamma"].as_f64().unwrap().to_bits(),
            "library {r} against CLI {theirs}"
        );
        assert_eq!(
            mine.worst_radius.to_bits(),
            theirs["worst_radius"].as_f64().unwrap().to_bits()
        );
        assert_eq!(
            mine.unstable_points as u64,
            theirs["unstable_points"].as_u64().unwrap()
        );
    }
}

#[test]
fn envelope_refinement_adds_the_worst_grid_point_and_keeps_the_best_round() {
    use sweep_cli::envelope_design::{design_linearized, Violation, SENSITIVITY_SLACK};
    let plain = load("flutter-near-limit", &REFINEMENT_SET);
    let (_, d0, none) = design_linearized(&plain).unwrap();
    assert!(none.is_none(), "no refinement without the key");
    let (_, reference) = sweep_cli::design::design_linearized(&plain).unwrap();
    assert_eq!(d0.controller.a, reference.controller.a);

    let s = plain
        .edited(|e| e.synthesis.envelope_refinement = 3)
        .unwrap();
    let (_, d, r) = design_linearized(&s).unwrap();
    let r = r.expect("a refinement record");
    println!("{r}");
    assert_eq!(r.key, "aero.lambda");
    assert!(r.rounds.len() >= 2, "round 1 had nothing to add: {r}");
    assert!(r.rounds.len() <= 4);
    assert_eq!(r.rounds[0].design_values, ["100.0", "300.0"]);
    assert_eq!(
        r.rounds[0].gamma.to_bits(),
        reference.closed_loop_norm.to_bits()
    );
    let grid: Vec<String> = (0..=12)
        .map(|i| format!("{:.1}", 25.0 * i as f64))
        .collect();
    for w in r.rounds.windows(2) {
        let added = w[0]
            .added
            .clone()
            .expect("a later round follows an added point");
        assert!(
            grid.contains(&added) && !w[0].design_values.contains(&added),
            "{added}"
        );
        let mut next = w[0].design_values.clone();
        next.push(added);
        assert_eq!(w[1].design_values, next);
    }
    assert_eq!(r.converged, r.rounds.last().unwrap().violation.is_none());

    // the kept controller, checked again on the full model
    let kept = &r.rounds[r.kept];
    let check = check_envelope(&s, &d.controller).unwrap().unwrap();
    assert_eq!(check.unstable_points, kept.unstable_points);
    let s_max = check.max_sensitivity();
    assert_eq!(
        s_max.check.sensitivity_peak.to_bits(),
        kept.max_sensitivity.to_bits()
    );
    let score = |u: usize, radius: f64, s: f64| if u > 0 { (u, radius) } else { (0, s) };
    let best = score(
        kept.unstable_points,
        kept.worst_radius,
        kept.max_sensitivity,
    );
    for (i, o) in r.rounds.iter().enumerate() {
        let other = score(o.unstable_points, o.worst_radius, o.max_sensitivity);
        // the first of the best is kept: earlier rounds are worse, later ones no better
        let ok = if i < r.kept {
            best < other
        } else {
            best <= other
        };
        assert!(
            ok,
            "round {} against the kept round {}: {r}",
            i + 1,
            r.kept + 1
        );
    }
    // the rule, by hand: outside the design set, the largest radius ≥ 1 when unstable, else the
    // largest ‖S‖∞ above (1 + σ) × the design points' largest
    let outside = check
        .points
        .iter()
        .filter(|p| !kept.design_values.contains(&p.value));
    let by = |m: fn(&sweep_cli::envelope::EnvelopePoint) -> f64| {
        outside
            .clone()
            .max_by(|a, b| m(a).total_cmp(&m(b)))
            .map(|p| (p.value.clone(), m(p)))
            .unwrap()
    };
    let expected = if !check.stable {
        let (at, radius) = by(|p| p.check.closed_loop_radius);
        (radius >= 1.0).then_some((at, Violation::Unstable { radius }))
    } else {
        let design_peak = check
            .points
            .iter()
            .filter(|p| kept.design_values.contains(&p.value))
            .map(|p| p.check.sensitivity_peak)
            .fold(0.0, f64::max);
        let (at, peak) = by(|p| p.check.sensitivity_peak);
        (peak > (1.0 + SENSITIVITY_SLACK) * design_peak)
            .then_some((at, Violation::Sensitivity { peak, design_peak }))
    };
    assert_eq!(kept.violation, expected.as_ref().map(|e| e.1));
    if r.kept + 1 < r.rounds.len() {
        assert_eq!(kept.added, expected.map(|e| e.0));
    }
}

// Issue 26, item 3: `synthesis.envelope_range` grows an envelope from the design values. The
// check covers the range (reference: the grid's definition, 100 to 400 in steps of 25, with only
// 100 and 300 designed at), a point the refinement adds may lie beyond the design values, and
// a round whose added point no start stabilizes ends the loop with the rounds before it kept
// (its design set is the last round's plus that point). Each later round's set is the last
// one's plus its added point, as without a range.
#[test]
fn envelope_range_grows_the_design_set_beyond_the_values() {
    use sweep_cli::envelope_design::design_linearized;
    let mut set = REFINEMENT_SET.to_vec();
    set.push("synthesis.envelope_range=[100.0, 400.0]");
    set.push("synthesis.envelope_refinement=2");
    let s = load("flutter-near-limit", &set);
    let (_, d, r) = design_linearized(&s).unwrap();
    let r = r.expect("a refinement record");
    println!("{r}");
    let check = check_envelope(&s, &d.controller).unwrap().unwrap();
    let grid: Vec<String> = check.points.iter().map(|p| p.value.to_string()).collect();
    let expected: Vec<String> = (4..=16)
        .map(|i| format!("{:.1}", 25.0 * i as f64))
        .collect();
    assert_eq!(grid, expected);
    let designed: Vec<String> = check
        .points
        .iter()
        .filter(|p| p.design)
        .map(|p| p.value.to_string())
        .collect();
    assert_eq!(designed, ["100.0", "300.0"]);
    assert_eq!(r.rounds[0].design_values, ["100.0", "300.0"]);
    for w in r.rounds.windows(2) {
        let mut next = w[0].design_values.clone();
        next.push(
            w[0].added
                .clone()
                .expect("a later round follows an added point"),
        );
        assert_eq!(w[1].design_values, next);
    }
    if let Some(u) = &r.unstabilized {
        let last = r.rounds.last().unwrap();
        let mut next = last.design_values.clone();
        next.push(
            last.added
                .clone()
                .expect("the unstabilized round followed an added point"),
        );
        assert_eq!(u.design_values, next);
        assert!(u.best_radius >= 1.0, "{r}");
        assert!(!r.converged);
    }
    // round 1 (order 4, 300 iterations; measured: unstable at 10 of the 13 points, worst at
    // λ = 400) leaves a violation beyond the design values, so a point there is added
    let added: Vec<f64> = r
        .rounds
        .iter()
        .filter_map(|x| x.added.as_ref())
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(added.iter().any(|&x| x > 300.0), "{r}");
}

// Issue 26, item 3: `aeroctl design --start` grows an envelope across runs. Reference: the
// search descends from every start it keeps and never drops its best, so a design started from
// an earlier design's controller on the same design models reaches a γ no larger than that
// controller's own (to the search's norm tolerance, 1e-9, well inside the 1e-6 used here), and
// its record names the given start. Bad starts (another order, another sample time, ARX design
// models) are refused naming --start.
#[test]
fn design_started_from_a_saved_controller_is_no_worse_than_it() {
    let dir = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_aeroctl");
    let run = |extra: &[&str]| {
        // (this quick design is unstable between its design values: kept, it is a start)
        let mut args = vec![
            "design",
            "--case",
            "flutter-near-limit",
            "--json",
            "--allow-unstable-full-model",
        ];
        for kv in REFINEMENT_SET {
            args.extend(["--set", kv]);
        }
        args.extend(extra);
        std::process::Command::new(exe)
            .args(&args)
            .output()
            .expect("aeroctl runs")
    };
    let first = run(&["--out", dir.path().join("a").to_str().unwrap()]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("a/design.json")).unwrap())
            .unwrap();
    let gamma_a = a["design"]["closed_loop_norm"].as_f64().unwrap();
    let start = dir.path().join("a/controller.json");
    // with other random starts, so that the bound does not hold by repeating the same search
    let second = run(&[
        "--start",
        start.to_str().unwrap(),
        "--set",
        "synthesis.fixed_order.seed=7",
    ]);
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let b: serde_json::Value = serde_json::from_slice(&second.stdout).unwrap();
    let gamma_b = b["design"]["closed_loop_norm"].as_f64().unwrap();
    assert!(gamma_b <= gamma_a * (1.0 + 1e-6), "{gamma_b} > {gamma_a}");
    let starts = b["design"]["fixed_order"]["starts"].as_array().unwrap();
    let given: Vec<f64> = starts
        .iter()
        .filter(|s| s["kind"].to_string().contains("given"))
        .map(|s| s["gamma"].as_f64().unwrap())
        .collect();
    assert_eq!(given.len(), 1, "{starts:?}");
    assert!(
        given[0] <= gamma_a * (1.0 + 1e-6),
        "{} > {gamma_a}",
        given[0]
    );
    for (extra, needle) in [
        (
            &["--set", "synthesis.controller_order=3"][..],
            "controller_order = 3",
        ),
        (&["--set", "sampling.dt=0.002"][..], "sampling.dt = 0.002"),
        (&["--set", "identification.method=arx"][..], "linearized"),
    ] {
        let mut args = vec!["--start", start.to_str().unwrap()];
        args.extend(extra);
        let o = run(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("--start") && e.contains(needle), "{needle}: {e}");
    }
}

// Issue 26, item 3: the continuation in the model fidelity (`synthesis.envelope_continuation`).
// Reference (independent computation): the continuation's controller K₀ — the design over the
// same values on the coarser models, recomputed here through the public function — closed by
// hand (`lti::lft_lower`) around the generalized plant of each *fine* design model (the reduced
// ZOH model at `identification.hsv_tolerance`, built here from `linearized_model`), its
// ‖T_zw‖∞ by `lti::hinf_norm`. Round 1's search runs K₀ as a start (its record names the γ
// that start reached) and descends from it, so that γ cannot exceed K₀'s largest norm there,
// nor round 1's γ — the best of all starts — that one (both to the norms' relative tolerance
// 1e-6, the search's own `norm_tol` being 1e-9); a start skipped or not descended fails. The coarse models have no more states
// than the fine ones (a larger Hankel tolerance truncates more).
#[test]
fn envelope_continuation_starts_round_one_from_the_coarse_design() {
    use sweep_cli::envelope_design::{continuation_design, design_linearized};
    let mut set = REFINEMENT_SET.to_vec();
    set.extend([
        "synthesis.envelope_refinement=1",
        "synthesis.envelope_continuation=1e-2",
    ]);
    let s = load("flutter-near-limit", &set);
    let (_, _, r) = design_linearized(&s).unwrap();
    let r = r.expect("a refinement record");
    println!("{r}");
    let c = r.continuation.as_ref().expect("a continuation record");
    assert_eq!(c.hsv_tolerance, 1e-2);
    let values = s.synthesis.robust_over["aero.lambda"].clone();
    let k0 = continuation_design(&s, "aero.lambda", &values)
        .unwrap()
        .expect("the key is set");
    assert_eq!(c.gamma.to_bits(), k0.closed_loop_norm.to_bits());

    let mut start = 0.0_f64;
    let settings = s.robust_scenarios().unwrap();
    assert_eq!(settings.len(), c.model_orders.len());
    for ((_, sv), &coarse_order) in settings.iter().zip(&c.model_orders) {
        let fine = linearized_model(sv).unwrap();
        assert!(
            coarse_order <= fine.order,
            "{coarse_order} > {}",
            fine.order
        );
        let p = sweep_cli::synthesis::generalized_plant(sv, &fine.model).unwrap();
        let cl = lti::lft_lower(&p.sys, &k0.controller, p.ncon, p.nmeas).unwrap();
        let norm = lti::hinf_norm(&cl, 1e-8).map_or(f64::INFINITY, |n| n.value);
        start = start.max(norm);
    }
    let round1 = &r.rounds[0];
    assert_eq!(round1.design_values, ["100.0", "300.0"]);
    // the start was run (not skipped), descended from K₀'s norm, and the round kept the best
    let from_k0 = round1
        .given_gamma
        .expect("the continuation's start was run");
    assert!(
        from_k0 <= start * (1.0 + 1e-6),
        "the start ended at {from_k0}, above where it began, {start}: {r}"
    );
    assert!(
        round1.gamma <= from_k0 * (1.0 + 1e-6),
        "round 1 gamma {} above its start's {from_k0}: {r}",
        round1.gamma
    );
}

// Issue 26, item 3: a refined envelope chooses its own reduced models
// (`sweep_cli::config::envelope_defaults`). Reference: the scenario with the two keys the suite
// used to need set by hand (`identification.hsv_tolerance = 1e-4`,
// `synthesis.envelope_continuation = 1e-3`, README "One controller over an envelope", and the
// search budget that repaired the suite's miss, `synthesis.fixed_order.max_iterations = 20000`) — the
// defaulted scenario must be that one, key for key (its TOML), so it designs the same
// controller. A key the user sets is kept (the continuation follows a set tolerance at 10×
// it; 0 turns it off), and nothing changes without the refinement.
#[test]
fn refined_envelope_defaults_are_the_suites_hand_set_models() {
    let envelope = [
        "synthesis.method=fixed-order",
        "synthesis.robust_over={\"aero.lambda\"=[0.0, 200.0, 400.0]}",
        "synthesis.envelope_refinement=2",
    ];
    let with = |extra: &[&str]| {
        let mut set = envelope.to_vec();
        set.extend(extra);
        load("flutter-near-limit", &set)
    };
    let defaulted = with(&[]);
    let by_hand = with(&[
        "identification.hsv_tolerance=1e-4",
        "synthesis.envelope_continuation=1e-3",
        "synthesis.fixed_order.max_iterations=20000",
    ]);
    assert_eq!(defaulted.to_toml(), by_hand.to_toml());
    assert_eq!(defaulted.identification.hsv_tolerance, 1e-4);
    assert_eq!(defaulted.synthesis.continuation_tolerance(), Some(1e-3));
    assert_eq!(defaulted.synthesis.fixed_order.max_iterations, 20000);
    // the search's other options keep their defaults, a set budget is kept
    let general = hinf::HinfstructOptions::default();
    assert_eq!(
        defaulted.synthesis.fixed_order.random_starts,
        general.random_starts
    );
    let budget = with(&["synthesis.fixed_order.max_iterations=3000"]);
    assert_eq!(budget.synthesis.fixed_order.max_iterations, 3000);

    let coarser = with(&["identification.hsv_tolerance=1e-3"]);
    assert_eq!(coarser.identification.hsv_tolerance, 1e-3);
    assert_eq!(coarser.synthesis.continuation_tolerance(), Some(1e-2));
    let own = with(&["synthesis.envelope_continuation=5e-4"]);
    assert_eq!(own.synthesis.continuation_tolerance(), Some(5e-4));
    let off = with(&["synthesis.envelope_continuation=0"]);
    assert_eq!(off.identification.hsv_tolerance, 1e-4);
    assert_eq!(off.synthesis.continuation_tolerance(), None);
    // the defaults are written out: the scenario reloads to itself
    let path = std::env::temp_dir().join(format!("envelope-defaults-{}.toml", std::process::id()));
    std::fs::write(&path, off.to_toml()).unwrap();
    let reloaded = Scenario::load(path.to_str().unwrap(), &[]).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(reloaded.to_toml(), off.to_toml());

    let unrefined = load("flutter-near-limit", &envelope[..2]);
    assert_eq!(unrefined.identification.hsv_tolerance, 1e-3);
    assert_eq!(unrefined.synthesis.envelope_continuation, None);
    assert_eq!(
        unrefined.synthesis.fixed_order.max_iterations,
        general.max_iterations
    );
}

/// `scripts/near-limit-suite.py`'s `nonlinear_decay` for `controller` on the default case, run
/// by python3 with this test's `aeroctl`: λ → max |y| over the record's last tenth over max |y|.
fn suite_script_decay(controller: &std::path::Path, work: &std::path::Path) -> Vec<(f64, f64)> {
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scripts/near-limit-suite.py"
    );
    let code = "import importlib.util, json, sys, pathlib\n\
        spec = importlib.util.spec_from_file_location('suite', sys.argv[1])\n\
        m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)\n\
        r = m.nonlinear_decay(sys.argv[2], [], sys.argv[3], pathlib.Path(sys.argv[4]))\n\
        print(json.dumps([[k, v] for k, v in r.items()]))";
    let out = std::process::Command::new("python3")
        .args(["-c", code, script, env!("CARGO_BIN_EXE_aeroctl")])
        .arg(controller)
        .arg(work)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<(f64, f64)> = serde_json::from_slice(&out.stdout).unwrap();
    rows
}

// Issue 26, item 3: the suite script's nonlinear check (`near-limit-suite.py --envelope`) is
// the judgement of `aeroctl reproduce --case envelope` (`reproduce::envelope::nonlinear_decay`).
// Reference: the library's nonlinear simulation (`structural::simulate`) at each λ of
// `NONLINEAR_LAMBDAS`, its tail ratio computed here by that rule; the script's ratio (from
// `aeroctl simulate`'s CSV, written at full precision) must equal it to 1e-12 and give the same
// verdict against `DECAY_FRACTION`. Both sides of the verdict occur: the golden envelope
// controller decays at all three λ (README), the same controller with C = D = 0 (the open
// loop) does not above λ_cr = 140.74, where the beam settles on its limit cycle.
#[test]
fn suite_script_judges_the_nonlinear_decay_as_the_reproduce_does() {
    use sweep_cli::reproduce::envelope::{DECAY_FRACTION, NONLINEAR_LAMBDAS};
    let golden = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/envelope-controller-order8.json"
    );
    let work = std::env::temp_dir().join(format!("suite-decay-{}", std::process::id()));
    std::fs::create_dir_all(&work).unwrap();
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(golden).unwrap()).unwrap();
    let zero = |m: &mut serde_json::Value| {
        for row in m.as_array_mut().unwrap() {
            for x in row.as_array_mut().unwrap() {
                *x = serde_json::json!(0.0);
            }
        }
    };
    zero(&mut json["C"]);
    zero(&mut json["D"]);
    let open = work.join("open-loop.json");
    std::fs::write(&open, json.to_string()).unwrap();
    for (path, decays_above_cr) in [(std::path::Path::new(golden), true), (&open, false)] {
        let (k, _) = sweep_cli::controller::read(path).unwrap();
        let script = suite_script_decay(path, &work);
        let lambdas: Vec<f64> = script.iter().map(|r| r.0).collect();
        assert_eq!(lambdas, NONLINEAR_LAMBDAS);
        for (lambda, ratio) in script {
            let s = load("flutter-near-limit", &[&format!("aero.lambda={lambda}")]);
            let y = sweep_cli::structural::simulate(&s, Some(&k))
                .unwrap()
                .series
                .y;
            let peak = |y: &[f64]| y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let expected = peak(&y[y.len() - y.len() / 10..]) / peak(&y);
            assert!(
                (ratio - expected).abs() <= 1e-12 * expected,
                "λ = {lambda}: script {ratio}, library {expected}"
            );
            let decays = ratio < DECAY_FRACTION;
            assert_eq!(decays, expected < DECAY_FRACTION);
            if lambda > 140.74 {
                assert_eq!(decays, decays_above_cr, "{path:?} at λ = {lambda}: {ratio}");
            }
        }
    }
    std::fs::remove_dir_all(&work).ok();
}
