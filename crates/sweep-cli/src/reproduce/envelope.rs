//! Flutter across the envelope (issue 26, item 6; `aeroctl reproduce --case envelope`): beyond
//! the paper's single condition λ = 600, what an engineer flying the controller needs.
//!
//! Compute → judge → render, as [`super::robust`]:
//! 1. the placement map at λ = 600 ([`crate::placement`]: Blaschke lower bounds on ‖S‖∞ and
//!    ‖T‖∞ of the exact ZOH model over 6 actuator × 9 sensor locations);
//! 2. the near-limit design (`--case flutter-near-limit`) at tip/tip and at the map's best
//!    placement, judged on the full linearized FEM (‖S‖∞ over the bound) and on the nonlinear
//!    FEM (the λ = 600 limit cycle suppressed);
//! 3. the frozen-λ loops over λ ∈ [0, 750] (step 5) on the full linearized FEM of three
//!    controllers: the paper-weights design (the flutter case's linearized design at λ = 600),
//!    the near-limit design, and the gain schedule ([`crate::gain_schedule`]) built on the
//!    same grid;
//! 4. λ ramped 0 → 750 over the record on the nonlinear FEM with the schedule in the loop,
//!    against the open-loop limit cycle at λ = 750.
//!
//! The stable intervals are sampled on the grid (stable at every grid λ, not proven between).

use super::claims::{Claim, Verdict};
use super::{timed, CaseResults, Fallible, Figure, FigureData, Stages};
use crate::full_model::{check_on_full_model, FullModelCheck};
use crate::gain_schedule::{
    build_schedule, check_grid, check_point, full_model_at, Schedule, SchedulePoint,
    SENSITIVITY_FACTOR,
};
use crate::placement::{placement_map, PlacementMap};
use crate::resources::{self, Estimate};
use crate::structural::{simulate, simulate_with, Feedback};
use crate::{Scenario, ScenarioError};
use serde::Serialize;

/// The placement grid of item 1 (m): `aeroctl limits`' default 6 × 9.
pub const ACTUATORS: [f64; 6] = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
pub const SENSORS: [f64; 9] = [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];
/// The envelope and its check step (issue 26, items 4–5).
pub const LAMBDA_MAX: f64 = 750.0;
pub const STEP: f64 = 5.0;
/// The paper's condition, where the single-point designs are made.
pub const DESIGN_LAMBDA: f64 = 600.0;
/// Targets of item 2: ‖S‖∞ on the full model over the Blaschke bound.
pub const NEAR_LIMIT_TIP_RATIO: f64 = 1.5;
pub const NEAR_LIMIT_BEST_RATIO: f64 = 1.25;
/// Item 3's target for one controller: stable at every grid λ up to [`SINGLE_LAMBDA_MAX`]
/// with ‖S‖∞ ≤ [`SINGLE_PEAK`] (≤ [`SINGLE_PEAK_LOW`] up to [`SINGLE_LAMBDA_LOW`]).
pub const SINGLE_LAMBDA_MAX: f64 = 400.0;
pub const SINGLE_PEAK: f64 = 10.0;
pub const SINGLE_LAMBDA_LOW: f64 = 300.0;
pub const SINGLE_PEAK_LOW: f64 = 6.0;
/// "Suppressed": the closed loop's steady amplitude below this fraction of the limit cycle.
pub const SUPPRESSED_FRACTION: f64 = 0.01;
/// Item 5: the ramp's tip below this fraction of the limit cycle at its end value, at every
/// time of the record.
pub const RAMP_FRACTION: f64 = 0.01;
/// The ramps' seed (N·s at the actuator at t = 0). A beam at rest in a steady flow stays at
/// rest, so a ramp needs a perturbation to show growth; the question is whether the loop lets
/// it grow. The flutter case's 1e-5 (the paper gives no size) moves the tip by 4.5 % of the
/// λ = 750 limit cycle within 17 ms — the free response of the stable beam at λ ≈ 0, which
/// no controller can undo — so "below 1 % at every time" would judge the seed, not the loop.
/// A tenth of it (free response ≈ 0.45 % of the limit cycle) still grows to the limit cycle
/// open loop within the 2 s ramp, so the check can fail; the claim also reports the growth
/// factor (largest |tip| over the seed's free response), which does not depend on the seed
/// while the loop is linear.
pub const RAMP_IMPULSE: f64 = 1e-6;
/// The seed's free response: the largest |tip| over the record's first this many seconds.
pub const SEED_WINDOW: f64 = 0.05;
/// The ramps' record: 0 → 750 over [0, 2] s for the schedule, 0 → 400 for item 3's envelope
/// controller.
pub const RAMP_SECONDS: f64 = 2.0;
pub const SINGLE_RAMP_END: f64 = 400.0;

/// The schedule's designs: the mixed-sensitivity weights of `tests/gain_schedule.rs`
/// (`W_y` = 1 on S, `W_u` = 1e-4 on KS) on the reduced linearized model at each λ.
pub const SCHEDULE_OVERRIDES: [&str; 4] = [
    "identification.method=linearized",
    "synthesis.interconnection=sensitivity",
    "synthesis.w_y={kind=\"gain\",value=1.0}",
    "synthesis.w_u={kind=\"gain\",value=1e-4}",
];

/// Item 3's envelope controller (README, "One controller over an envelope"): one order-8
/// controller by hinfstruct over the reduced ZOH models at five λ, on the near-limit preset.
pub const ENVELOPE_OVERRIDES: [&str; 4] = [
    "synthesis.method=fixed-order",
    "synthesis.controller_order=8",
    "synthesis.robust_over={\"aero.lambda\"=[0,100,180,300,400]}",
    "synthesis.fixed_order.max_iterations=3000",
];
/// Where item 3 asks the envelope controller to hold on the nonlinear FEM.
pub const NONLINEAR_LAMBDAS: [f64; 3] = [100.0, 250.0, 400.0];
/// "Decays": the largest |tip| over the last tenth of the record below this fraction of the
/// largest over the whole record (the impulse response of a stable loop).
pub const DECAY_FRACTION: f64 = 0.01;

/// The near-limit design at one placement, on the full and on the nonlinear FEM.
#[derive(Debug, Clone, Serialize)]
pub struct NearLimitDesign {
    pub actuator: f64,
    pub sensor: f64,
    pub full_model: FullModelCheck,
    /// Closed-loop steady amplitude over the open-loop limit cycle at λ = 600.
    pub fraction: Option<f64>,
}

/// One controller's frozen-λ loops over the grid.
#[derive(Debug, Clone, Serialize)]
pub struct DesignEnvelope {
    pub design: String,
    /// The λ around which [`Self::stable_interval`] is taken (its design λ, or the middle
    /// of its design range).
    pub anchor: f64,
    pub points: Vec<SchedulePoint>,
    /// The grid interval around the design λ on which every loop is stable (sampled).
    pub stable_interval: Option<(f64, f64)>,
    /// Stable with ‖S‖∞ ≤ [`SENSITIVITY_FACTOR`] max(1, bound) at every grid λ.
    pub passes_everywhere: bool,
}

/// The ramp on the nonlinear FEM.
#[derive(Debug, Clone, Serialize)]
pub struct RampRun {
    /// Open-loop limit-cycle amplitude at λ = 750 (m).
    pub limit_cycle: f64,
    /// Largest |tip| of the closed loop over the limit cycle, before and after λ_cr, and over
    /// the whole record.
    pub before_critical: f64,
    pub after_critical: f64,
    pub whole_record: f64,
    /// Largest |tip| of the closed loop over its largest in the first [`SEED_WINDOW`] s (the
    /// seed's free response): how much the loop lets the perturbation grow along the ramp.
    pub growth: f64,
    /// Largest |tip| of the open loop over the second half of the ramp, over the limit cycle.
    pub open_loop_end: f64,
    /// λ at the end of the ramp.
    pub lambda_end: f64,
    /// Controller switches along the ramp (a schedule).
    pub switches: Option<usize>,
    #[serde(skip)]
    pub t: Vec<f64>,
    #[serde(skip)]
    pub lambda: Vec<f64>,
    #[serde(skip)]
    pub open_loop: Vec<f64>,
    #[serde(skip)]
    pub closed_loop: Vec<f64>,
}

/// Everything the section computed (`stages` of `results.json`).
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopeStages {
    pub placement: Fallible<PlacementMap>,
    pub near_limit: Vec<Fallible<NearLimitDesign>>,
    pub envelopes: Fallible<Vec<DesignEnvelope>>,
    pub schedule_controllers: Option<usize>,
    /// The envelope controller on the nonlinear FEM at [`NONLINEAR_LAMBDAS`]: λ, and whether
    /// the impulse response decays.
    pub envelope_nonlinear: Fallible<Vec<(f64, bool)>>,
    pub ramp: Fallible<RampRun>,
    /// λ ramped 0 → 400 with the envelope controller.
    pub single_ramp: Fallible<RampRun>,
}

/// λ_cr of the open loop is below this: the ramp's "after" window starts here.
const PAST_CRITICAL: f64 = 140.0;

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The near-limit preset at `(actuator, sensor)`: design, full-model check, nonlinear run.
fn near_limit_at(
    base: &Scenario,
    actuator: f64,
    sensor: f64,
) -> Result<(NearLimitDesign, lti::StateSpace), String> {
    let s = base
        .edited(|x| {
            x.actuator.location = actuator;
            x.sensor.location = sensor;
        })
        .map_err(err)?;
    let (_, report) = crate::design::design_linearized(&s).map_err(err)?;
    let full_model = check_on_full_model(&s, &report.controller).map_err(err)?;
    let open = simulate(&s, None)
        .map_err(err)?
        .steady_state
        .half_peak_to_peak;
    let closed = simulate(&s, Some(&report.controller))
        .map_err(err)?
        .steady_state
        .half_peak_to_peak;
    let fraction = (open > 0.0 && closed.is_finite()).then(|| closed / open);
    Ok((
        NearLimitDesign {
            actuator,
            sensor,
            full_model,
            fraction,
        },
        report.controller,
    ))
}

/// The grid interval containing `at` on which every point is stable.
fn stable_interval(points: &[SchedulePoint], at: f64) -> Option<(f64, f64)> {
    let i = points.iter().position(|p| p.lambda >= at)?;
    let stable = |p: &SchedulePoint| p.closed_loop_radius < 1.0;
    if !stable(&points[i]) {
        return None;
    }
    let lo = points[..=i]
        .iter()
        .rposition(|p| !stable(p))
        .map_or(0, |j| j + 1);
    let hi = points[i..]
        .iter()
        .position(|p| !stable(p))
        .map_or(points.len(), |j| i + j);
    Some((points[lo].lambda, points[hi - 1].lambda))
}

/// The frozen-λ loops of each single controller and of the schedule on the full model of
/// `s` (its placement) at every grid λ; each λ's model is built once for all of them.
fn envelopes(
    s: &Scenario,
    singles: &[(String, lti::StateSpace, f64)],
    schedule: &Schedule,
) -> Result<Vec<DesignEnvelope>, String> {
    use rayon::prelude::*;
    let grid = check_grid(LAMBDA_MAX, STEP).map_err(err)?;
    let rows: Vec<Vec<SchedulePoint>> = grid
        .par_iter()
        .map(|&lambda| {
            let (g, bound) = full_model_at(s, lambda).map_err(err)?;
            let mut row = singles
                .iter()
                .map(|(_, k, at)| check_point(&g, bound, lambda, k, *at).map_err(err))
                .collect::<Result<Vec<_>, String>>()?;
            let i = schedule.active(lambda);
            let at = schedule.file.entries[i].designed_at;
            row.push(
                check_point(&g, bound, lambda, schedule.controller_at(lambda), at).map_err(err)?,
            );
            Ok(row)
        })
        .collect::<Result<_, String>>()?;
    let names = singles
        .iter()
        .map(|(n, _, at)| (n.clone(), *at))
        .chain(std::iter::once((
            "gain schedule".to_string(),
            DESIGN_LAMBDA,
        )));
    Ok(names
        .enumerate()
        .map(|(j, (design, anchor))| {
            let points: Vec<SchedulePoint> = rows.iter().map(|r| r[j]).collect();
            DesignEnvelope {
                design,
                anchor,
                stable_interval: stable_interval(&points, anchor),
                passes_everywhere: points.iter().all(|p| p.passes),
                points,
            }
        })
        .collect())
}

/// The envelope controller at each of [`NONLINEAR_LAMBDAS`] on the nonlinear FEM.
fn nonlinear_decay(s: &Scenario, k: &lti::StateSpace) -> Result<Vec<(f64, bool)>, String> {
    use rayon::prelude::*;
    NONLINEAR_LAMBDAS
        .par_iter()
        .map(|&lambda| {
            let at = s.edited(|x| x.aero.lambda = Some(lambda)).map_err(err)?;
            let y = simulate(&at, Some(k)).map_err(err)?.series.y;
            let peak = |y: &[f64]| y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let tail = peak(&y[y.len() - y.len() / 10..]);
            Ok((lambda, tail.is_finite() && tail < DECAY_FRACTION * peak(&y)))
        })
        .collect()
}

/// λ ramped 0 → 750 with the schedule in the loop, and open loop, on the nonlinear FEM.
fn ramp(s: &Scenario, feedback: Feedback<'_>, lambda_end: f64) -> Result<RampRun, String> {
    let at_end = s
        .edited(|x| {
            x.aero.lambda = Some(lambda_end);
            x.simulation.samples = 4000;
        })
        .map_err(err)?;
    let limit_cycle = simulate(&at_end, None)
        .map_err(err)?
        .steady_state
        .half_peak_to_peak;
    let ramped = s
        .edited(|x| {
            x.aero.lambda_schedule = Some(vec![[0.0, 0.0], [RAMP_SECONDS, lambda_end]]);
            x.simulation.initial_impulse = RAMP_IMPULSE;
        })
        .map_err(err)?;
    let schedule = match feedback {
        Feedback::Schedule(schedule) => Some(schedule),
        _ => None,
    };
    let closed = simulate_with(&ramped, feedback).map_err(err)?;
    let open = simulate(&ramped, None).map_err(err)?;
    let peak = |y: &[f64]| y.iter().fold(0.0_f64, |m, v| m.max(v.abs())) / limit_cycle;
    let lambda = closed.series.lambda.clone();
    let cut = lambda
        .iter()
        .position(|&l| l >= PAST_CRITICAL)
        .unwrap_or(lambda.len());
    // the λ(k T_s) the schedule read at each sample
    let switches = schedule.map(|sch| {
        lambda
            .windows(2)
            .filter(|w| sch.active(w[0]) != sch.active(w[1]))
            .count()
    });
    let seed = closed
        .series
        .t
        .iter()
        .position(|&t| t >= SEED_WINDOW)
        .unwrap_or(closed.series.t.len());
    let whole_record = peak(&closed.series.y);
    Ok(RampRun {
        limit_cycle,
        before_critical: peak(&closed.series.y[..cut]),
        after_critical: peak(&closed.series.y[cut..]),
        whole_record,
        growth: whole_record / peak(&closed.series.y[..seed]),
        open_loop_end: peak(&open.series.y[open.series.y.len() / 2..]),
        lambda_end,
        switches,
        t: closed.series.t.clone(),
        lambda,
        open_loop: open.series.y,
        closed_loop: closed.series.y,
    })
}

/// Everything computed, and the stage times.
struct EnvelopeStudy {
    scenario: Scenario,
    stages: EnvelopeStages,
    times: Vec<super::StageTime>,
}

fn study(overrides: &[String]) -> Result<EnvelopeStudy, ScenarioError> {
    let mut times = Vec::new();
    let near = Scenario::load("flutter-near-limit", overrides)?;
    let mut sched_overrides: Vec<String> =
        SCHEDULE_OVERRIDES.iter().map(|s| s.to_string()).collect();
    sched_overrides.extend(overrides.iter().cloned());
    let sched_scenario = Scenario::load("flutter", &sched_overrides)?;
    let mut paper_overrides = vec!["identification.method=linearized".to_string()];
    paper_overrides.extend(overrides.iter().cloned());
    let paper = Scenario::load("flutter", &paper_overrides)?;
    let placement = timed(&mut times, "placement map (6 × 9, λ = 600)", || {
        placement_map(&near, &ACTUATORS, &SENSORS).map_err(err)
    });
    let best = placement
        .as_ref()
        .ok()
        .and_then(|m| m.best(1).first().map(|p| (p.actuator, p.sensor)));
    let tip = (near.actuator.location, near.sensor.location);
    let (near_tip, near_best) = timed(&mut times, "near-limit designs", || {
        rayon::join(
            || near_limit_at(&near, tip.0, tip.1),
            || best.map(|(a, s)| near_limit_at(&near, a, s)),
        )
    });
    let mut env_overrides: Vec<String> = ENVELOPE_OVERRIDES.iter().map(|s| s.to_string()).collect();
    env_overrides.extend(overrides.iter().cloned());
    let env_scenario = Scenario::load("flutter-near-limit", &env_overrides)?;
    let (schedule, envelope_k) = timed(
        &mut times,
        "gain schedule over [0, 750] and the envelope controller",
        || {
            rayon::join(
                || build_schedule(&sched_scenario, LAMBDA_MAX, STEP).map_err(err),
                || {
                    crate::design::design_linearized(&env_scenario)
                        .map(|(_, r)| r.controller)
                        .map_err(err)
                },
            )
        },
    );
    let paper_k = timed(&mut times, "paper-weights design", || {
        crate::design::design_linearized(&paper)
            .map(|(_, r)| r.controller)
            .map_err(err)
    });
    let mut singles = Vec::new();
    if let Ok(k) = &paper_k {
        singles.push((
            "paper weights (λ = 600)".to_string(),
            k.clone(),
            DESIGN_LAMBDA,
        ));
    }
    if let Ok((_, k)) = &near_tip {
        singles.push((
            "near-limit preset (λ = 600)".to_string(),
            k.clone(),
            DESIGN_LAMBDA,
        ));
    }
    if let Ok(k) = &envelope_k {
        singles.push((
            "envelope controller (order 8, λ = 0…400)".to_string(),
            k.clone(),
            200.0,
        ));
    }
    let (envelopes_r, ramp_r, envelope_nonlinear, single_ramp) = match &schedule {
        Ok((sch, _)) => timed(&mut times, "envelopes, ramps, nonlinear checks", || {
            let ((e, r), (n, sr)) = rayon::join(
                || {
                    rayon::join(
                        || envelopes(&sched_scenario, &singles, sch),
                        || ramp(&sched_scenario, Feedback::Schedule(sch), LAMBDA_MAX),
                    )
                },
                || match &envelope_k {
                    Ok(k) => rayon::join(
                        || nonlinear_decay(&env_scenario, k),
                        || ramp(&env_scenario, Feedback::Controller(k), SINGLE_RAMP_END),
                    ),
                    Err(e) => (Err(e.clone()), Err(e.clone())),
                },
            );
            (e, r, n, sr)
        }),
        Err(e) => (
            Err(e.clone()),
            Err(e.clone()),
            Err(e.clone()),
            Err(e.clone()),
        ),
    };
    let mut near_limit = vec![near_tip.map(|(d, _)| d).into()];
    if let Some(b) = near_best {
        near_limit.push(b.map(|(d, _)| d).into());
    }
    Ok(EnvelopeStudy {
        scenario: sched_scenario,
        stages: EnvelopeStages {
            placement: placement.into(),
            near_limit,
            envelopes: envelopes_r.into(),
            schedule_controllers: schedule.as_ref().ok().map(|(s, _)| s.len()),
            envelope_nonlinear: envelope_nonlinear.into(),
            ramp: ramp_r.into(),
            single_ramp: single_ramp.into(),
        },
        times,
    })
}

fn fmt3(x: f64) -> String {
    format!("{x:.3}")
}

/// Item 2's claim at one placement: stable on the full model, ‖S‖∞ within `target` × the
/// bound, the limit cycle suppressed on the nonlinear FEM.
fn near_limit_claim(id: &str, what: &str, d: &Fallible<NearLimitDesign>, target: f64) -> Claim {
    let description = format!(
        "near-limit design ({what}) at λ = 600: full-model ‖S‖∞ ≤ {target} × bound, LCO suppressed"
    );
    match d {
        Fallible::Failed { error } => Claim::failed(id, &description, "", "", error),
        Fallible::Done(d) => {
            let f = &d.full_model;
            let ok = f.stable
                && f.sensitivity_ratio <= target
                && d.fraction.is_some_and(|x| x < SUPPRESSED_FRACTION);
            Claim::new(
                id,
                &description,
                format!("≤ {target}"),
                format!(
                    "{} (‖S‖∞ {}, bound {}, x_c = {}, x* = {} m)",
                    fmt3(f.sensitivity_ratio),
                    fmt3(f.sensitivity_peak),
                    fmt3(f.limits.sensitivity_bound),
                    d.actuator,
                    d.sensor
                ),
                "-",
                Verdict::from_bool(ok),
                format!(
                    "disk margin {:.3} ({:.2} dB, {:.1}°); closed/open amplitude {}",
                    f.disk_margin,
                    f.gain_margin_db,
                    f.phase_margin_deg,
                    d.fraction.map_or("—".into(), super::fmt_fraction)
                ),
            )
        }
    }
}

/// Whether one controller's grid points meet item 3's target over [0, 400].
fn meets_single_target(e: &DesignEnvelope) -> bool {
    e.points
        .iter()
        .filter(|p| p.lambda <= SINGLE_LAMBDA_MAX)
        .all(|p| {
            let cap = if p.lambda <= SINGLE_LAMBDA_LOW {
                SINGLE_PEAK_LOW
            } else {
                SINGLE_PEAK
            };
            p.closed_loop_radius < 1.0 && p.sensitivity_peak <= cap
        })
}

/// Item 3's target judged on each single controller designed at λ = 600.
fn single_controller_claim(
    envelopes: &Fallible<Vec<DesignEnvelope>>,
    nonlinear: &Fallible<Vec<(f64, bool)>>,
) -> Claim {
    let id = "envelope.single_controller";
    let description = "one controller stable at every λ = 0, 5, …, 400 with ‖S‖∞ ≤ 10 (≤ 6 up to 300) on the full linearized FEM";
    let Fallible::Done(es) = envelopes else {
        return Claim::failed(id, description, "", "", "the envelope check failed");
    };
    let singles = &es[..es.len().saturating_sub(1)];
    let interval = |e: &DesignEnvelope| match e.stable_interval {
        Some((a, b)) => format!("{}: stable on λ ∈ [{a}, {b}]", e.design),
        None => format!("{}: unstable at λ = {}", e.design, e.anchor),
    };
    let decays = match nonlinear {
        Fallible::Done(runs) => runs.iter().all(|r| r.1),
        Fallible::Failed { .. } => false,
    };
    let runs = match nonlinear {
        Fallible::Done(runs) => runs
            .iter()
            .map(|(l, d)| format!("λ = {l} {}", if *d { "decays" } else { "does not decay" }))
            .collect::<Vec<_>>()
            .join(", "),
        Fallible::Failed { error } => error.clone(),
    };
    // the envelope controller, when designed, is the one item 3 names; it must also hold on
    // the nonlinear FEM
    let envelope = singles.iter().find(|e| e.design.starts_with("envelope"));
    let ok = match envelope {
        Some(e) => meets_single_target(e) && decays,
        None => singles.iter().any(meets_single_target),
    };
    Claim::new(
        id,
        description,
        "stable on [0, 400]",
        singles.iter().map(interval).collect::<Vec<_>>().join("; "),
        "-",
        Verdict::from_bool(ok),
        format!(
            "sampled on the step-5 grid; the envelope controller on the nonlinear FEM: {runs}; \
             over [0, 750] the gain schedule instead (envelope.schedule)"
        ),
    )
}

fn study_claims(st: &EnvelopeStudy) -> Vec<Claim> {
    let s = &st.stages;
    let mut claims = vec![near_limit_claim(
        "envelope.near_limit_tip",
        "tip/tip",
        &s.near_limit[0],
        NEAR_LIMIT_TIP_RATIO,
    )];
    if let Some(b) = s.near_limit.get(1) {
        claims.push(near_limit_claim(
            "envelope.near_limit_best",
            "best placement",
            b,
            NEAR_LIMIT_BEST_RATIO,
        ));
    }
    let sched_desc = "gain schedule: frozen-λ loop stable with ‖S‖∞ ≤ 2 × max(1, bound) at every λ = 0, 5, …, 750 (full linearized FEM)";
    claims.push(match &s.envelopes {
        Fallible::Failed { error } => Claim::failed("envelope.schedule", sched_desc, "", "", error),
        Fallible::Done(es) => {
            let e = es.last().expect("the schedule's envelope");
            let worst = e.points.iter().map(|p| p.ratio).fold(0.0, f64::max);
            let radius = e
                .points
                .iter()
                .map(|p| p.closed_loop_radius)
                .fold(0.0, f64::max);
            Claim::new(
                "envelope.schedule",
                sched_desc,
                format!("≤ {SENSITIVITY_FACTOR}"),
                format!(
                    "worst ratio {} (largest radius {radius:.6}, {} controllers)",
                    fmt3(worst),
                    s.schedule_controllers.unwrap_or(0)
                ),
                "-",
                Verdict::from_bool(e.passes_everywhere),
                "",
            )
        }
    });
    claims.push(single_controller_claim(&s.envelopes, &s.envelope_nonlinear));
    claims.push(ramp_claim(
        "envelope.ramp",
        "λ ramped 0 → 750 with the schedule: tip < 1 % of the λ = 750 limit cycle at every time",
        &s.ramp,
    ));
    claims.push(ramp_claim(
        "envelope.ramp_single",
        "λ ramped 0 → 400 with the envelope controller: tip < 1 % of the λ = 400 limit cycle at every time",
        &s.single_ramp,
    ));
    claims
}

/// Item 5's claim on one ramp: at every time the tip stays below [`RAMP_FRACTION`] of the
/// limit cycle at the ramp's end value, and the same ramp open loop reaches it (so the check
/// can fail).
fn ramp_claim(id: &str, description: &str, r: &Fallible<RampRun>) -> Claim {
    match r {
        Fallible::Failed { error } => Claim::failed(id, description, "", "", error),
        Fallible::Done(r) => Claim::new(
            id,
            description,
            format!("< {RAMP_FRACTION}"),
            super::fmt_fraction(r.whole_record),
            "-",
            Verdict::from_bool(r.whole_record < RAMP_FRACTION && r.open_loop_end > 0.5),
            format!(
                "seed {RAMP_IMPULSE:e} N s at t = 0; open loop reaches {} of it; closed loop: \
                 growth ×{} over the seed's free response, past λ_cr {}{}",
                fmt3(r.open_loop_end),
                fmt3(r.growth),
                super::fmt_fraction(r.after_critical),
                r.switches
                    .map_or(String::new(), |n| format!("; {n} switches"))
            ),
        ),
    }
}

fn figures(st: &EnvelopeStudy) -> Vec<Figure> {
    let s = &st.stages;
    let mut f = Vec::new();
    if let Fallible::Done(m) = &s.placement {
        f.push(Figure::new(
            "envelope_placement.csv",
            FigureData::Placement(Box::new(m.clone())),
        ));
    }
    if let Fallible::Done(es) = &s.envelopes {
        f.push(Figure::new(
            "envelope_stability.csv",
            FigureData::Envelopes(es.clone()),
        ));
    }
    if let Fallible::Done(r) = &s.ramp {
        f.push(Figure::new(
            "envelope_ramp.csv",
            FigureData::Ramp {
                t: r.t.clone(),
                lambda: r.lambda.clone(),
                open_loop: r.open_loop.clone(),
                closed_loop: r.closed_loop.clone(),
            },
        ));
    }
    f
}

/// Designs a schedule over [`LAMBDA_MAX`] needs, with margin: 48 at tip/tip and 52 at the best
/// placement were measured (one per switch; at most one per grid λ).
const SCHEDULE_DESIGNS: f64 = 60.0;

/// The work: the near-limit, paper-weights and envelope designs, the schedule's designs, and
/// the nonlinear runs (near-limit open and closed at two placements, three envelope checks,
/// two ramps open and closed, two limit cycles of 4000 samples).
pub fn work(overrides: &[String]) -> Result<Estimate, ScenarioError> {
    let near = Scenario::load("flutter-near-limit", overrides)?;
    let mut e = Estimate::default();
    e.add(&resources::design(&near), 4.0 + SCHEDULE_DESIGNS);
    e.add(&resources::simulate(&near, 0), 11.0);
    let end = near.edited(|x| x.simulation.samples = 4000)?;
    e.add(&resources::simulate(&end, 0), 2.0);
    Ok(e)
}

/// The envelope section: compute, judge, render.
pub fn run(overrides: &[String]) -> Result<CaseResults, ScenarioError> {
    let st = study(overrides)?;
    let claims = study_claims(&st);
    let figures = figures(&st);
    let EnvelopeStudy {
        scenario,
        stages,
        times,
    } = st;
    Ok(CaseResults::new(
        "envelope",
        scenario,
        claims,
        Vec::new(),
        figures,
        Stages::Envelope(Box::new(stages)),
    )
    .with_times(times))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(lambda: f64, radius: f64) -> SchedulePoint {
        SchedulePoint {
            lambda,
            designed_at: DESIGN_LAMBDA,
            closed_loop_radius: radius,
            sensitivity_peak: 1.0,
            sensitivity_bound: 1.0,
            ratio: 1.0,
            passes: radius < 1.0,
        }
    }

    fn envelope(points: Vec<SchedulePoint>) -> DesignEnvelope {
        DesignEnvelope {
            design: "k".into(),
            anchor: DESIGN_LAMBDA,
            stable_interval: stable_interval(&points, DESIGN_LAMBDA),
            passes_everywhere: points.iter().all(|p| p.passes),
            points,
        }
    }

    /// Item 3's target: stable up to λ = 400 with ‖S‖∞ ≤ 6 up to 300 and ≤ 10 above; what
    /// happens past 400 does not count. Each broken condition alone fails it.
    #[test]
    fn single_target_is_item_3() {
        let grid: Vec<f64> = (0..=150).map(|i| 5.0 * i as f64).collect();
        let with = |f: &dyn Fn(f64, &mut SchedulePoint)| {
            let pts = grid
                .iter()
                .map(|&l| {
                    let mut p = point(l, 0.5);
                    p.sensitivity_peak = 5.0;
                    f(l, &mut p);
                    p
                })
                .collect();
            envelope(pts)
        };
        assert!(meets_single_target(&with(&|_, _| {})));
        assert!(!meets_single_target(&with(&|l, p| if l == 250.0 {
            p.sensitivity_peak = 6.5
        })));
        assert!(meets_single_target(&with(&|l, p| if l == 350.0 {
            p.sensitivity_peak = 9.5
        })));
        assert!(!meets_single_target(&with(&|l, p| if l == 400.0 {
            p.closed_loop_radius = 1.0
        })));
        assert!(meets_single_target(&with(&|l, p| if l > 400.0 {
            p.closed_loop_radius = 2.0
        })));
        // the claim: the last envelope is the schedule's and is not judged as a single one
        let good = with(&|_, _| {});
        let bad = with(&|l, p| {
            if l < 500.0 {
                p.closed_loop_radius = 1.1
            }
        });
        let decays = Fallible::Done(vec![(100.0, true)]);
        let verdict =
            |es: Vec<DesignEnvelope>| single_controller_claim(&Fallible::Done(es), &decays).verdict;
        assert_eq!(
            verdict(vec![bad.clone(), good.clone()]),
            Verdict::NotReproduced
        );
        assert_eq!(verdict(vec![good, bad]), Verdict::Reproduced);
    }

    /// The interval is the stable run of grid points that contains the design λ.
    #[test]
    fn stable_interval_is_the_run_around_the_design() {
        let radii = [1.2, 0.9, 0.95, 1.01, 0.8, 0.7, 0.99, 1.5];
        let lambdas = [0.0, 100.0, 200.0, 300.0, 500.0, 600.0, 700.0, 750.0];
        let p: Vec<SchedulePoint> = lambdas
            .iter()
            .zip(radii)
            .map(|(&l, r)| point(l, r))
            .collect();
        assert_eq!(stable_interval(&p, 600.0), Some((500.0, 700.0)));
        assert_eq!(stable_interval(&p, 100.0), Some((100.0, 200.0)));
        assert_eq!(stable_interval(&p, 300.0), None);
        let all: Vec<SchedulePoint> = lambdas.iter().map(|&l| point(l, 0.5)).collect();
        assert_eq!(stable_interval(&all, 600.0), Some((0.0, 750.0)));
    }
}
