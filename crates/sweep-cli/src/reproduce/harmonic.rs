//! Paper §IV.A: harmonic disturbance, end to end.

use super::claims::{approx, Claim, Verdict};
use super::simulations::{Job, Simulations};
use super::{attenuation, fmt_opt, fmt_ratio, timed, CaseResults, Figure, Reading};
use crate::design::{design, DesignReport};
use crate::identification::identify;
use crate::{structural, Scenario, ScenarioError};
use beam_fem::{Stretching, StretchingKind};
use hinf::interconnect::Interconnection;
use std::fmt;

/// Disturbance intervals of the location study (§IV.A.4, the paper's figure legends).
pub const DISTURBANCE_INTERVALS: [(f64, f64); 5] =
    [(0.1, 0.2), (0.3, 0.4), (0.5, 0.6), (0.7, 0.8), (0.9, 1.0)];
/// Actuator locations of the robustness study (§IV.A.4).
pub const ACTUATOR_LOCATIONS: [f64; 3] = [0.9, 0.7, 0.5];
/// "Low sensitivity": the attenuation stays within this fraction of the design value.
pub const LOW_SENSITIVITY_REL: f64 = 0.5;
/// Same attenuation "within 5 %" for the disturbance-location study (issue 6).
pub const LOCATION_SPREAD: f64 = 0.05;

/// The designs of the case: the documented default, plus the readings the paper's
/// ambiguities allow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Design {
    /// The selected order with the `weighted` interconnection (the defaults).
    Default,
    /// The paper's order n = 5.
    PaperOrder,
    /// The `paper-literal` interconnection (eq. tildeGzw_aug).
    PaperLiteral,
}

impl Design {
    const ALL: [Design; 3] = [Design::Default, Design::PaperOrder, Design::PaperLiteral];

    /// The reading's name in the report.
    fn label(self) -> &'static str {
        match self {
            Design::Default => "selected order, weighted",
            Design::PaperOrder => "n = 5 (paper), weighted",
            Design::PaperLiteral => "selected order, paper-literal",
        }
    }

    fn scenario(self, base: &Scenario) -> Result<Scenario, ScenarioError> {
        base.edited(|s| match self {
            Design::Default => {}
            Design::PaperOrder => s.synthesis.order = Some(5),
            Design::PaperLiteral => s.synthesis.interconnection = Interconnection::PaperLiteral,
        })
    }
}

/// The simulations of the case.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    OpenLoop,
    ClosedLoop(Design),
    /// The default design with the actuator moved to `location` (m).
    ActuatorMoved {
        location: f64,
    },
    /// The disturbance on `interval` (m), open loop or with the default design.
    Disturbance {
        interval: (f64, f64),
        closed_loop: bool,
    },
    /// Open loop with the paper's stretching coefficient `c = E I`.
    PaperLiteralStretching,
}

/// The label of the run in `results.json`.
impl fmt::Display for Run {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Run::OpenLoop => write!(f, "open loop"),
            Run::ClosedLoop(d) => write!(f, "closed loop: {}", d.label()),
            Run::ActuatorMoved { location } => write!(f, "actuator {location}"),
            Run::Disturbance {
                interval: (a, b),
                closed_loop,
            } => write!(
                f,
                "disturbance ({a}, {b}) {}",
                if *closed_loop {
                    "closed loop"
                } else {
                    "open loop"
                }
            ),
            Run::PaperLiteralStretching => write!(f, "open loop, stretching = paper-literal"),
        }
    }
}

pub fn run(overrides: &[String]) -> Result<CaseResults, ScenarioError> {
    let scenario = Scenario::load("harmonic", overrides)?;
    let mut claims = Vec::new();
    let mut readings = Vec::new();
    let mut figures = Vec::new();
    let mut stages = serde_json::Map::new();
    let mut times = Vec::new();

    // Natural frequencies vs the analytic cantilever (the paper's FEM has no table of them).
    match timed(&mut times, "modes", || structural::modes(&scenario, 5)) {
        Ok(m) => {
            let worst = m.relative_error.iter().fold(0.0f64, |a, e| a.max(e.abs()));
            claims.push(Claim::new(
                "harmonic.natural_frequencies",
                "FE natural frequencies of the 20-element cantilever equal the Euler–Bernoulli values",
                fmt_list(&m.analytic_hz, 3),
                fmt_list(&m.frequencies_hz, 3),
                "Hz",
                Verdict::from_bool(worst < 1e-3),
                format!("largest relative error {worst:.1e} (rule: < 1e-3)"),
            ));
            stages.insert("modes".into(), serde_json::to_value(&m).unwrap_or_default());
        }
        Err(e) => claims.push(Claim::failed(
            "harmonic.natural_frequencies",
            "natural frequencies",
            "analytic",
            "Hz",
            &e.to_string(),
        )),
    }

    // Identification (§IV.A.1).
    let id = match timed(&mut times, "identification", || identify(&scenario)) {
        Ok(id) => id,
        Err(e) => {
            let msg = e.to_string();
            for (cid, d) in [
                ("harmonic.selected_order", "selected ARX order"),
                ("harmonic.attenuation", "attenuation"),
            ] {
                claims.push(Claim::failed(cid, d, "", "", &msg));
            }
            return Ok(
                CaseResults::new("harmonic", scenario, claims, readings, figures, stages)
                    .with_times(times),
            );
        }
    };
    figures.push(Figure::rmse_vs_order(
        "harmonic_rmse_vs_order.csv",
        &id.sweep,
    ));
    let unstable = id.sweep.unstable_orders();
    let j_min = id
        .sweep
        .fits
        .iter()
        .min_by(|a, b| a.one_step_rmse.total_cmp(&b.one_step_rmse))
        .map(|f| f.order);
    claims.push(Claim::new(
        "harmonic.selected_order",
        "ARX order chosen by the minimum one-step RMSE J among stable models",
        "5",
        id.selection.order.to_string(),
        "",
        Verdict::from_bool(id.selection.order == 5),
        format!(
            "{}; J is smallest at n = {}",
            id.selection.reason,
            fmt_opt(j_min.map(|n| n as f64), 0)
        ),
    ));
    claims.push(Claim::new(
        "harmonic.unstable_orders",
        "identified models are unstable for n > 6",
        "n > 6 unstable",
        if unstable.is_empty() {
            "none unstable".to_string()
        } else {
            format!("unstable: {unstable:?}")
        },
        "",
        Verdict::from_bool(id.sweep.fits.iter().all(|f| f.stable == (f.order <= 6))),
        "noise-free FEM data: nothing makes high orders unstable",
    ));
    stages.insert(
        "identification".into(),
        serde_json::to_value(&id).unwrap_or_default(),
    );

    // Designs: the documented default, plus the readings the paper's ambiguities allow.
    let mut designed: Vec<(Design, Result<DesignReport, String>)> = Vec::new();
    for reading in Design::ALL {
        let s = reading.scenario(&scenario)?;
        let d = timed(
            &mut times,
            &format!("synthesis ({})", reading.label()),
            || design(&s, &id).map_err(|e| e.to_string()),
        );
        designed.push((reading, d));
    }
    stages.insert(
        "designs".into(),
        serde_json::Value::Array(
            designed
                .iter()
                .map(|(r, d)| match d {
                    Ok(d) => serde_json::json!({"reading": r.label(), "design": d}),
                    Err(e) => serde_json::json!({"reading": r.label(), "error": e}),
                })
                .collect(),
        ),
    );
    let primary = designed[0].1.as_ref().ok().map(|d| d.controller.clone());

    // Simulations, all in parallel.
    let mut jobs = vec![Job::new(Run::OpenLoop, scenario.clone(), None)];
    for (reading, d) in &designed {
        if let Ok(d) = d {
            jobs.push(Job::new(
                Run::ClosedLoop(*reading),
                scenario.clone(),
                Some(d.controller.clone()),
            ));
        }
    }
    if let Some(k) = &primary {
        for location in ACTUATOR_LOCATIONS {
            let s = scenario.edited(|s| s.actuator.location = location)?;
            jobs.push(Job::new(
                Run::ActuatorMoved { location },
                s,
                Some(k.clone()),
            ));
        }
        for interval in DISTURBANCE_INTERVALS {
            let s = scenario.edited(|s| (s.disturbance.start, s.disturbance.end) = interval)?;
            let run = |closed_loop| Run::Disturbance {
                interval,
                closed_loop,
            };
            jobs.push(Job::new(run(false), s.clone(), None));
            jobs.push(Job::new(run(true), s, Some(k.clone())));
        }
    }
    let paper_literal_stretching = scenario.edited(|s| {
        s.beam.stretching = Stretching::Named(StretchingKind::PaperLiteral);
    })?;
    jobs.push(Job::new(
        Run::PaperLiteralStretching,
        paper_literal_stretching,
        None,
    ));
    let out = timed(
        &mut times,
        &format!("{} simulations in parallel", jobs.len()),
        || Simulations::run(jobs),
    );
    let find = |run: Run| out.get(&run);
    let ol = find(Run::OpenLoop).expect("open loop job");

    // Open-loop amplitude (§IV.A.3: ≈ 2 mm).
    let ol_mm = ol.amplitude.map(|a| a * 1e3);
    let lit = find(Run::PaperLiteralStretching).and_then(|o| o.amplitude);
    claims.push(Claim::new(
        "harmonic.open_loop_amplitude",
        "open-loop tip amplitude under the harmonic disturbance",
        "≈ 2",
        fmt_opt(ol_mm, 4),
        "mm",
        Verdict::from_bool(ol_mm.is_some_and(|a| approx(a, 2.0))),
        format!(
            "SI loads (disturbance.scale = {}); stretching = paper-literal gives {} mm; in the \
             linear regime 2 mm needs the load x{} (DESIGN.md 9: the paper's 2 mm does not follow \
             from its table with SI loads)",
            scenario.disturbance.scale,
            fmt_opt(lit.map(|a| a * 1e3), 4),
            fmt_opt(ol.amplitude.map(|a| 2e-3 / a), 0),
        ),
    ));
    for (reading, _) in &designed {
        readings.push(Reading::from_outcomes(
            "harmonic",
            reading.label(),
            ol,
            find(Run::ClosedLoop(*reading)),
        ));
    }
    let cl = find(Run::ClosedLoop(Design::Default));
    figures.push(Figure::series(
        "harmonic_ol_cl.csv",
        &[Some(ol), cl],
        &["y_open_loop_m", "y_closed_loop_m"],
    ));

    let tip = cl.and_then(|c| attenuation(ol, c));
    match cl {
        Some(cl) => {
            let cl_mm = cl.amplitude.map(|a| a * 1e3);
            claims.push(Claim::new(
                "harmonic.closed_loop_amplitude",
                "closed-loop tip amplitude with the H∞ controller at the tip",
                "≈ 0.07",
                fmt_opt(cl_mm, 6),
                "mm",
                Verdict::from_bool(cl.stable && cl_mm.is_some_and(|a| approx(a, 0.07))),
                "scales with the open-loop amplitude (SI loads); the attenuation is the load-independent claim",
            ));
            claims.push(Claim::new(
                "harmonic.attenuation",
                "open-loop over closed-loop tip amplitude",
                "≈ 28",
                fmt_ratio(tip, 2),
                "",
                Verdict::from_bool(tip.is_some_and(|a| approx(a, 28.0))),
                format!("rule: within ±{:.0} %", 100.0 * super::claims::APPROX_REL),
            ));
        }
        None => {
            let e = designed[0].1.as_ref().err().cloned().unwrap_or_default();
            claims.push(Claim::failed(
                "harmonic.closed_loop_amplitude",
                "closed-loop amplitude",
                "≈ 0.07",
                "mm",
                &e,
            ));
            claims.push(Claim::failed(
                "harmonic.attenuation",
                "attenuation",
                "≈ 28",
                "",
                &e,
            ));
        }
    }

    // Actuator location (§IV.A.4: "low sensitivity to changes in actuator placement").
    let mut act_series = vec![];
    for x in ACTUATOR_LOCATIONS {
        let id = format!("harmonic.actuator_{x}");
        let desc = format!("controller designed for the tip, actuator moved to x_c = {x} m");
        match (find(Run::ActuatorMoved { location: x }), tip) {
            (Some(o), Some(a0)) => {
                let a = attenuation(ol, o);
                claims.push(Claim::new(
                    &id,
                    &desc,
                    "low sensitivity (attenuation kept)",
                    match a {
                        Some(a) => format!("attenuation {}", fmt_ratio(Some(a), 2)),
                        None if o.self_excited => format!(
                            "unstable: self-excited oscillation, rms {} mm",
                            fmt_opt(o.rms.map(|r| 1e3 * r), 3)
                        ),
                        None => "unstable".into(),
                    },
                    "",
                    Verdict::from_bool(a.is_some_and(|a| a >= LOW_SENSITIVITY_REL * a0)),
                    format!(
                        "rule: stable and attenuation >= {:.0} % of the tip design's {a0:.2}",
                        100.0 * LOW_SENSITIVITY_REL
                    ),
                ));
                act_series.push(Some(o));
            }
            _ => claims.push(Claim::failed(
                &id,
                &desc,
                "low sensitivity",
                "",
                "no closed-loop design",
            )),
        }
    }
    figures.push(Figure::series(
        "harmonic_actuator_locations.csv",
        &act_series,
        &["y_xc_0.9_m", "y_xc_0.7_m", "y_xc_0.5_m"],
    ));

    // Disturbance location (§IV.A.4).
    let mut att = Vec::new();
    let mut dist_series = Vec::new();
    let mut dist_names = Vec::new();
    for (a, b) in DISTURBANCE_INTERVALS {
        let run = |closed_loop| Run::Disturbance {
            interval: (a, b),
            closed_loop,
        };
        let (o, c) = (find(run(false)), find(run(true)));
        if let (Some(o), Some(c)) = (o, c) {
            att.push(((a, b), attenuation(o, c)));
            dist_series.push(Some(o));
            dist_series.push(Some(c));
            dist_names.push(format!("y_ol_{a}_{b}_m"));
            dist_names.push(format!("y_cl_{a}_{b}_m"));
        }
    }
    let names: Vec<&str> = dist_names.iter().map(String::as_str).collect();
    figures.push(Figure::series(
        "harmonic_disturbance_locations.csv",
        &dist_series,
        &names,
    ));
    let values: Vec<f64> = att.iter().filter_map(|(_, a)| *a).collect();
    if values.len() == DISTURBANCE_INTERVALS.len() {
        let (lo, hi) = values
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        claims.push(Claim::new(
            "harmonic.disturbance_location",
            "attenuation for disturbance intervals (0.1,0.2) … (0.9,1.0)",
            "low sensitivity",
            att.iter()
                .map(|((a, b), r)| format!("({a},{b}): {}", fmt_ratio(*r, 2)))
                .collect::<Vec<_>>()
                .join("; "),
            "",
            Verdict::from_bool((hi - lo) / mean <= LOCATION_SPREAD),
            format!(
                "rule: spread (max − min)/mean <= {:.0} %",
                100.0 * LOCATION_SPREAD
            ),
        ));
    } else {
        claims.push(Claim::failed(
            "harmonic.disturbance_location",
            "disturbance location",
            "low sensitivity",
            "",
            "a closed loop failed or was not designed",
        ));
    }
    figures.push(Figure::weights_bode("harmonic_weights_bode.csv", &scenario));
    // Beyond the paper: one fixed-order controller for every actuator location (issue 14).
    super::robust::run(
        &scenario,
        ol,
        primary.as_ref(),
        &mut claims,
        &mut figures,
        &mut stages,
        &mut times,
    )?;
    stages.insert(
        "simulations".into(),
        serde_json::to_value(out.outcomes()).unwrap_or_default(),
    );
    Ok(CaseResults::new("harmonic", scenario, claims, readings, figures, stages).with_times(times))
}

fn fmt_list(v: &[f64], prec: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.prec$}"))
        .collect::<Vec<_>>()
        .join(", ")
}
