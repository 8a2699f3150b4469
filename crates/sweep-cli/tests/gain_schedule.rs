//! Issue 26, item 4 and the ramp of item 5: a gain schedule over λ ∈ [0, 750] built on the
//! reduced linearized FEM, judged at frozen λ on the full linearized FEM by methods
//! independent of the ones that built it, and run on the nonlinear FEM while λ ramps 0 → 750.

mod common;

use common::closed_loop_radius;
use lti::StateSpace;
use sweep_cli::gain_schedule::{build_schedule, check_grid, Schedule, SENSITIVITY_FACTOR};
use sweep_cli::structural::{simulate, simulate_with, Feedback};
use sweep_cli::Scenario;

/// The flutter case with the mixed-sensitivity weights of the schedule (`w_y` = 1 on S,
/// `w_u` = 1e-4 on KS, the `sensitivity` interconnection) on the reduced linearized model.
fn scenario(extra: &[&str]) -> Scenario {
    let mut o: Vec<String> = [
        "identification.method=linearized",
        "synthesis.interconnection=sensitivity",
        "synthesis.w_y={kind=\"gain\",value=1.0}",
        "synthesis.w_u={kind=\"gain\",value=1e-4}",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    o.extend(extra.iter().map(|s| s.to_string()));
    Scenario::load("flutter", &o).unwrap()
}

/// max |S(e^{jωT})| = max |1/(1 − G K)| on 4000 frequencies over (0, π/T], by lti's frequency
/// response (a solve per frequency; independent of the Hamiltonian-based ‖·‖∞ of the check).
fn sampled_sensitivity_peak(g: &StateSpace, k: &StateSpace) -> f64 {
    let nyquist = std::f64::consts::PI / g.dt();
    let omegas: Vec<f64> = (1..=4000).map(|i| nyquist * i as f64 / 4000.0).collect();
    let gr = lti::freqresp(g, &omegas).unwrap();
    let kr = lti::freqresp(k, &omegas).unwrap();
    gr.iter()
        .zip(&kr)
        .map(|(gg, kk)| {
            (lti::Complex64::new(1.0, 0.0) - gg[(0, 0)] * kk[(0, 0)])
                .inv()
                .norm()
        })
        .fold(0.0, f64::max)
}

/// Build the schedule over [0, 750] on a step-5 grid and judge it at every grid λ with the
/// independent closed-loop eigenvalues; ‖S‖∞ against a frequency sweep at every fourth λ.
fn judge(s: &Scenario) -> Schedule {
    let (schedule, points) = build_schedule(s, 750.0, 5.0).unwrap();
    let grid = check_grid(750.0, 5.0).unwrap();
    assert_eq!(points.len(), grid.len());
    let (mut worst_radius, mut worst_ratio) = (0.0_f64, 0.0_f64);
    for (i, (p, &lambda)) in points.iter().zip(&grid).enumerate() {
        assert_eq!(p.lambda, lambda);
        let at = s.edited(|x| x.aero.lambda = Some(lambda)).unwrap();
        let g = sweep_cli::linearized::zoh_plant(&at).unwrap();
        let k = schedule.controller_at(lambda);
        let r = closed_loop_radius(&g, k);
        // The same eigenvalues by two assemblies of the loop: round-off of an 84 + 26 state
        // eigenproblem, 1e-9.
        assert!(
            (r - p.closed_loop_radius).abs() < 1e-9,
            "λ = {lambda}: {r} vs {p:?}"
        );
        assert!(r < 1.0, "λ = {lambda}: unstable, radius {r}");
        assert!(p.sensitivity_bound >= 1.0);
        assert!(
            p.sensitivity_peak <= SENSITIVITY_FACTOR * p.sensitivity_bound,
            "λ = {lambda}: {p:?}"
        );
        if i % 4 == 0 {
            // A sampled peak can only miss the maximum from below; the norm's tolerance 1e-9.
            let sampled = sampled_sensitivity_peak(&g, k);
            assert!(
                sampled <= p.sensitivity_peak * (1.0 + 1e-6),
                "λ = {lambda}: sampled {sampled} above ‖S‖∞ {}",
                p.sensitivity_peak
            );
            assert!(
                sampled >= 0.9 * p.sensitivity_peak,
                "λ = {lambda}: {sampled} {p:?}"
            );
        }
        worst_radius = worst_radius.max(r);
        worst_ratio = worst_ratio.max(p.ratio);
    }
    println!(
        "{} controllers; over {} grid λ: largest radius {worst_radius:.6}, largest ‖S‖∞ / \
         max(1, bound) {worst_ratio:.3}",
        schedule.len(),
        grid.len()
    );
    schedule
}

// References: closed-loop eigenvalues of the hand-assembled loop and a frequency sweep of
// |S|, both on the full (84-state) ZOH linearized FEM at each λ; the Blaschke bound of item 1
// (its own test checks it against an independent zero computation). Then the ramp on the
// nonlinear FEM: the open-loop limit cycle at λ = 750 (the simulator at constant λ) is the
// scale, and the same ramp open loop must reach it (so the check can fail).
#[test]
fn tip_tip_schedule_holds_over_the_envelope_and_the_ramp() {
    let s = scenario(&[]);
    let schedule = judge(&s);
    let lco = {
        let at = s
            .edited(|x| {
                x.aero.lambda = Some(750.0);
                x.simulation.samples = 4000;
            })
            .unwrap();
        simulate(&at, None).unwrap().steady_state.half_peak_to_peak
    };
    // The ramp 0 → 750 over the 2 s record, from the paper's impulse (1e-5 N·s at the tip).
    let ramp = s
        .edited(|x| x.aero.lambda_schedule = Some(vec![[0.0, 0.0], [2.0, 750.0]]))
        .unwrap();
    let closed = simulate_with(&ramp, Feedback::Schedule(&schedule)).unwrap();
    let open = simulate(&ramp, None).unwrap();
    let peak = |y: &[f64]| y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let lambda = &closed.series.lambda;
    let past_cr = lambda.iter().position(|&l| l >= 140.0).unwrap();
    let (first, after) = (
        peak(&closed.series.y[..past_cr]) / lco,
        peak(&closed.series.y[past_cr..]) / lco,
    );
    let open_end = peak(&open.series.y[open.series.y.len() / 2..]) / lco;
    println!(
        "LCO at λ = 750: {lco:.4e} m; scheduled loop: peak / LCO {first:.4} before λ = 140 (the \
         impulse response of the stable beam), {after:.2e} after; open loop {open_end:.3}"
    );
    assert!(after < 0.01, "{after}");
    assert!(
        open_end > 0.5,
        "the open-loop ramp must flutter: {open_end}"
    );
    // From the report's seed (`RAMP_IMPULSE`, 1e-6 N·s, why in its doc): the whole record
    // below 1 % of the limit cycle, and no growth past the seed's free response in the first
    // 50 ms (a loop that let the flutter mode grow would exceed it long before the 1 %).
    let seeded = ramp
        .edited(|x| x.simulation.initial_impulse = sweep_cli::reproduce::envelope::RAMP_IMPULSE)
        .unwrap();
    let run = simulate_with(&seeded, Feedback::Schedule(&schedule)).unwrap();
    let seed_end = run.series.t.iter().position(|&t| t >= 0.05).unwrap();
    let (whole, seed) = (peak(&run.series.y), peak(&run.series.y[..seed_end]));
    println!(
        "seeded ramp: peak / LCO {:.3e}, growth {:.4}",
        whole / lco,
        whole / seed
    );
    assert!(whole / lco < 0.01, "{}", whole / lco);
    assert!(whole / seed < 1.5, "growth {}", whole / seed);
}

// The same judgement at the best placement of item 1 (`aeroctl limits`' 6 × 9 grid at the
// scenario's λ = 600, lowest ‖S‖∞ bound first: x_c = 0.5 m, x* = 0.5 m, bound 1.6057).
#[test]
fn best_placement_schedule_holds_over_the_envelope() {
    let s = scenario(&[]);
    let actuators = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
    let sensors = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
    let map = sweep_cli::placement::placement_map(&s, &actuators, &sensors).unwrap();
    let best = map.best(1)[0];
    println!(
        "best placement x_c = {}, x* = {} (bound {:.4})",
        best.actuator, best.sensor, best.limits.sensitivity_bound
    );
    let (xc, xs) = (best.actuator, best.sensor);
    let at = s
        .edited(|x| {
            x.actuator.location = xc;
            x.sensor.location = xs;
        })
        .unwrap();
    judge(&at);
}
