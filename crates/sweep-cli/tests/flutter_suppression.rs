//! Issue #15 at the default flutter scenario (Dowell λ = 600, μ = 0.1, M∞ = 8, tip actuator and
//! sensor, T_s = 1 ms): the model-based and the closed-loop-identified designs closed on the
//! nonlinear FEM, the closed-loop identification's unstable pair against the exact ZOH
//! linearization, and the closed-loop flutter boundary against time simulation.

use sweep_cli::closed_loop_flutter::closed_loop_flutter;
use sweep_cli::design::{design, design_linearized};
use sweep_cli::identification::identify;
use sweep_cli::linearized::zoh_plant;
use sweep_cli::structural::simulate;
use sweep_cli::Scenario;

fn flutter(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load("flutter", &o).unwrap()
}

fn peak(y: &[f64]) -> f64 {
    y.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The linearized design at model order 14: the lowest reduced order whose controller
/// stabilizes the full ZOH model at λ = 600 (orders 2..13 do not: measured with `aeroctl flutter
/// --controller`, BENCHMARKS.md), so the smallest controller (14 + 4 weight states).
const LINEARIZED_ORDER: &str = "synthesis.order=14";

/// The closed-loop experiment's ARX orders and the rule that may pick an unstable model (the
/// plant is unstable: `paper` keeps only stable models).
const CLOSED_LOOP_ID: [&str; 3] = [
    "identification.experiment=closed-loop",
    "identification.selection=min-one-step",
    "identification.max_order=20",
];

/// Tip response relative to the open-loop limit cycle: (max over the last half, max at any time).
fn suppression(k: &lti::StateSpace, limit_cycle: f64) -> (f64, f64, f64) {
    let r = simulate(&flutter(&[]), Some(k)).unwrap();
    let y = &r.series.y;
    let n = y.len();
    (
        peak(&y[n / 2..]) / limit_cycle,
        peak(y) / limit_cycle,
        peak(&r.series.u),
    )
}

// Reference: the "Done means" on the nonlinear FEM itself (the scenario's 2000-sample
// record from its 1e-5 N s impulse): below 1 % of the open-loop limit-cycle amplitude over the
// last half, below 10 % at any time. Measured (BENCHMARKS.md): linearized 3.3e-8 / 2.18e-2,
// closed-loop identified 2.7e-8 / 2.18e-2 of the 4.73 mm limit cycle; the any-time peak is the
// impulse response of the first samples, before the loop can act.
#[test]
fn both_designs_suppress_the_limit_cycle_at_lambda_600() {
    let open = simulate(&flutter(&[]), None).unwrap();
    let limit_cycle = open.steady_state.half_peak_to_peak;
    assert!(limit_cycle > 1e-3, "the open loop flutters: {limit_cycle}");
    let (_, lin) = design_linearized(&flutter(&[
        "identification.method=linearized",
        LINEARIZED_ORDER,
    ]))
    .unwrap();
    let s = flutter(&CLOSED_LOOP_ID);
    let id = identify(&s).unwrap();
    let clid = design(&s, &id).unwrap();
    for (what, k) in [
        ("linearized", &lin.controller),
        ("closed-loop id", &clid.controller),
    ] {
        let (late, any, u) = suppression(k, limit_cycle);
        println!(
            "{what}: order {}, last half {late:.3e}, any time {any:.3e}, peak u {u:.3e} N",
            k.nstates()
        );
        assert!(late < 0.01, "{what}: {late}");
        assert!(any < 0.1, "{what}: {any}");
    }
}

// Reference: the exact ZOH discretization of the linearized FEM (`Model::discretize_zoh`), whose
// unstable pair the closed-loop ARX fit must recover to 0.1 % in |z| and in angle (the issue's
// figure). Measured: order 20 is within 0.012 % / 0.021 %; order 15 (the default max_order) was
// 0.11 % / 0.06 %, hence max_order = 20 above.
#[test]
fn closed_loop_identification_recovers_the_unstable_pair() {
    let s = flutter(&CLOSED_LOOP_ID);
    let exact = zoh_plant(&s).unwrap().poles().unwrap();
    // (|z|, angle) of the unstable pole with Im z > 0.
    let polar = |re: f64, im: f64| (re.hypot(im), im.atan2(re));
    let p = exact
        .iter()
        .map(|z| polar(z.re, z.im))
        .filter(|&(r, a)| r > 1.0 && a > 0.0)
        .fold((0.0, 0.0), |m, z| if z.0 > m.0 { z } else { m });
    let id = identify(&s).unwrap();
    let fit = id.sweep.fit(id.selection.order).unwrap();
    let q = fit
        .poles
        .iter()
        .map(|z| polar(z.re, z.im))
        .filter(|&(r, a)| r > 1.0 && a > 0.0)
        .fold((0.0, 0.0), |m, z| if z.0 > m.0 { z } else { m });
    assert!(p.0 > 1.0 && q.0 > 1.0, "{p:?} {q:?}");
    let (dr, da) = (q.0 / p.0 - 1.0, q.1 / p.1 - 1.0);
    println!("exact {p:?}, identified {q:?}: |z| {dr:.3e}, angle {da:.3e}");
    assert!(dr.abs() < 1e-3 && da.abs() < 1e-3, "{dr} {da}");
}

// Reference: the nonlinear FEM in closed loop with the λ = 600 controller (time simulation,
// small initial impulse so the linear regime decides): the loop the linear analysis calls stable
// (λ = 600) decays and the ones it calls unstable (2 % beyond each edge of the stable interval
// (523.08, 647.18)) grow. Measured over 0.2 s: 4.6e-3 at λ = 600, 3.3 at 0.98·523, 3.9 at
// 1.02·647. Farther out the unstable loops leave the piston theory's range (|M_n| > 5) within
// the record.
#[test]
fn closed_loop_boundary_matches_simulation() {
    let s = flutter(&["identification.method=linearized", LINEARIZED_ORDER]);
    let (_, d) = design_linearized(&s).unwrap();
    let grid: Vec<f64> = (0..=24).map(|i| 50.0 * i as f64).collect();
    let cl = closed_loop_flutter(&s, &d.controller, &grid).unwrap();
    let (lo, hi) = (
        cl.critical_lambda_below.unwrap(),
        cl.critical_lambda_above.unwrap(),
    );
    println!("closed-loop stable interval ({lo}, {hi})");
    assert!(cl.stable_at_design && lo < 600.0 && 600.0 < hi);
    let growth = |lambda: f64| {
        let mut t = s.clone();
        t.aero.lambda = Some(lambda);
        // 0.4 s: long enough for the stable loop's slowest pole (|z| ≈ 0.99 per sample) to
        // dominate, short enough that the unstable loops stay in the linear regime.
        t.simulation.samples = 400;
        t.simulation.initial_impulse = 1e-8;
        let y = match simulate(&t, Some(&d.controller)) {
            Ok(r) => r.series.y,
            Err(e) => panic!("λ = {lambda}: {e}"),
        };
        peak(&y[200..]) / peak(&y[..200])
    };
    for (lambda, stable) in [(600.0, true), (0.98 * lo, false), (1.02 * hi, false)] {
        let g = growth(lambda);
        println!("λ = {lambda}: growth {g:.3e}");
        assert_eq!(g < 1.0, stable, "λ = {lambda}: growth {g}");
    }
}

// Reference: the bad-input list, each an error naming the key.
#[test]
fn bad_input_names_the_key() {
    let dir = std::env::temp_dir().join(format!("aeroctl-i15-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, k: &lti::StateSpace| {
        let path = dir.join(name);
        sweep_cli::controller::write(&path, k, Default::default()).unwrap();
        path
    };
    // A reduction order below the number of unstable poles (2).
    let e = design_linearized(&flutter(&[
        "identification.method=linearized",
        "synthesis.order=1",
    ]))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("synthesis.order") && e.contains("unstable"),
        "{e}"
    );
    // A controller whose dt does not match (the harmonic case's 5 ms design).
    let harmonic =
        Scenario::load("harmonic", &["identification.method=linearized".into()]).unwrap();
    let wrong_dt = write(
        "wrong-dt.json",
        &design_linearized(&harmonic).unwrap().1.controller,
    );
    let mut s = flutter(&CLOSED_LOOP_ID);
    s.identification.controller = Some(wrong_dt.clone());
    let e = identify(&s).unwrap_err().to_string();
    assert!(
        e.contains("identification.controller") && e.contains("dt"),
        "{e}"
    );
    // A controller that does not stabilize (the order-2 design: spill-over), refused before any
    // data is taken, with its growth per sample.
    let (_, d2) = design_linearized(&flutter(&[
        "identification.method=linearized",
        "synthesis.order=2",
    ]))
    .unwrap();
    s.identification.controller = Some(write("unstable.json", &d2.controller));
    let e = identify(&s).unwrap_err().to_string();
    assert!(
        e.contains("identification.controller")
            && e.contains("does not stabilize")
            && e.contains("per sample"),
        "{e}"
    );
    // The closed-loop flutter analysis refuses the wrong dt too.
    let (k, _) = sweep_cli::controller::read(&wrong_dt).unwrap();
    let e = closed_loop_flutter(&flutter(&[]), &k, &[500.0, 700.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("dt"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
