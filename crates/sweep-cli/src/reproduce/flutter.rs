//! Paper §IV.B: flutter induced by piston-theory aerodynamics, end to end.

use super::claims::{approx, Claim, Verdict};
use super::outcome::{run_all, Job, Outcome};
use super::{fmt_opt, with, CaseResults, Figure, Reading};
use crate::design::design;
use crate::identification::identify;
use crate::Scenario;

/// Actuator locations of the robustness study (§IV.B.4).
pub const ACTUATOR_LOCATIONS: [f64; 3] = [0.9, 0.7, 0.5];
/// "Effectively suppressed" (§IV.B.3): the closed-loop limit-cycle amplitude is at most this
/// fraction of the open-loop one.
pub const SUPPRESSED_FRACTION: f64 = 0.1;
/// "Continues to provide attenuation" (§IV.B.4): closed loop below half the open loop.
pub const ATTENUATES_FRACTION: f64 = 0.5;

fn fraction(ol: &Outcome, cl: &Outcome) -> Option<f64> {
    match (ol.amplitude, cl.amplitude) {
        (Some(a), Some(b)) if cl.stable && a > 0.0 => Some(b / a),
        _ => None,
    }
}

pub fn run(overrides: &[String]) -> Result<CaseResults, crate::ScenarioError> {
    let scenario = Scenario::load("flutter", overrides)?;
    let mut claims = Vec::new();
    let mut readings = Vec::new();
    let mut figures = Vec::new();
    let mut stages = serde_json::Map::new();

    // Linear flutter boundary: context for the λ reading (not a claim of the paper).
    let lambdas: Vec<f64> = (0..=80).map(|i| 10.0 * i as f64).collect();
    match beam_fem::flutter_analysis(&scenario.model(), &lambdas) {
        Ok(f) => {
            figures.push(Figure::flutter_trace("flutter_eigenvalue_trace.csv", &f));
            stages.insert(
                "linear_flutter".into(),
                serde_json::to_value(&f).unwrap_or_default(),
            );
        }
        Err(e) => {
            stages.insert(
                "linear_flutter".into(),
                serde_json::json!({ "error": e.to_string() }),
            );
        }
    }
    let derived = beam_fem::flow_parameters(&scenario.aero, &scenario.beam).ok();
    stages.insert(
        "flow".into(),
        serde_json::to_value(derived).unwrap_or_default(),
    );

    let id = identify(&scenario);
    let id = match id {
        Ok(id) => id,
        Err(e) => {
            let msg = e.to_string();
            for (cid, d) in [
                ("flutter.dominant_frequency", "dominant frequency"),
                ("flutter.selected_order", "selected order"),
                ("flutter.suppression", "suppression"),
            ] {
                claims.push(Claim::failed(cid, d, "", "", &msg));
            }
            return Ok(CaseResults::new(
                "flutter", scenario, claims, readings, figures, stages,
            ));
        }
    };
    figures.push(Figure::rmse_vs_order(
        "flutter_rmse_vs_order.csv",
        &id.sweep,
    ));
    figures.push(Figure::spectrum("flutter_fft.csv", &id.output_spectrum));
    claims.push(Claim::new(
        "flutter.dominant_frequency",
        "dominant frequency of the tip response under aero load + random input (FFT)",
        "≈ 70",
        fmt_opt(id.dominant_frequency_hz, 2),
        "Hz",
        Verdict::from_bool(id.dominant_frequency_hz.is_some_and(|f| approx(f, 70.0))),
        "the λ = 600 reading of Table 2 is far past the linear boundary, whose flutter \
         frequency at onset is in the flutter eigenvalue trace",
    ));
    claims.push(Claim::new(
        "flutter.selected_order",
        "ARX order chosen by the minimum one-step RMSE J among stable models",
        "12",
        id.selection.order.to_string(),
        "",
        Verdict::from_bool(id.selection.order == 12),
        id.selection.reason.clone(),
    ));
    stages.insert(
        "identification".into(),
        serde_json::to_value(&id).unwrap_or_default(),
    );

    let d = design(&scenario, &id).map_err(|e| e.to_string());
    stages.insert(
        "design".into(),
        match &d {
            Ok(d) => serde_json::to_value(d).unwrap_or_default(),
            Err(e) => serde_json::json!({ "error": e }),
        },
    );

    let mut jobs: Vec<Job> = vec![("open loop".into(), scenario.clone(), None)];
    if let Ok(d) = &d {
        jobs.push((
            "closed loop".into(),
            scenario.clone(),
            Some(d.controller.clone()),
        ));
        for x in ACTUATOR_LOCATIONS {
            let s = Scenario::load(
                "flutter",
                &with(overrides, &[format!("actuator.location={x}")]),
            )?;
            jobs.push((format!("actuator {x}"), s, Some(d.controller.clone())));
        }
    }
    // The dimensional reading of Table 2: p∞ = 1.88 Pa with a∞ from the (λ, μ) reading.
    if let Some(a_inf) = derived.as_ref().map(|f| f.a_inf) {
        let s = Scenario::load(
            "flutter",
            &with(
                overrides,
                &[
                    "aero.lambda=none".into(),
                    "aero.mu=none".into(),
                    "aero.p_inf=1.88".into(),
                    format!("aero.a_inf={a_inf}"),
                ],
            ),
        )?;
        jobs.push(("open loop, p_inf = 1.88 Pa".into(), s, None));
    }
    let out = run_all(&jobs);
    let find = |label: &str| out.iter().find(|o| o.label == label);
    let ol = find("open loop").expect("open loop job");
    let dimensional = find("open loop, p_inf = 1.88 Pa");
    readings.push(Reading {
        case: "flutter".into(),
        reading: "dimensional p_inf = 1.88 Pa (a_inf from the lambda, mu reading)".into(),
        open_loop_amplitude: dimensional.and_then(|o| o.amplitude),
        closed_loop_amplitude: None,
        ratio: None,
        note: dimensional
            .map(|o| {
                format!(
                    "open-loop growth {} over the last half (< 1: decays, no flutter)",
                    fmt_opt(o.growth, 3)
                )
            })
            .unwrap_or_default(),
    });
    let cl = find("closed loop");
    readings.push(Reading::from_outcomes(
        "flutter",
        "lambda = 600, mu = 0.1 (default)",
        ol,
        cl,
    ));
    figures.push(Figure::series(
        "flutter_ol_cl.csv",
        &[Some(ol), cl],
        &["y_open_loop_m", "y_closed_loop_m"],
    ));

    match cl {
        Some(cl) => {
            let f = fraction(ol, cl);
            claims.push(Claim::new(
                "flutter.suppression",
                "the H∞ controller suppresses the flutter limit cycle",
                "effectively suppressed",
                format!(
                    "OL {} mm, CL {} mm",
                    fmt_opt(ol.amplitude.map(|a| a * 1e3), 4),
                    fmt_opt(cl.amplitude.map(|a| a * 1e3), 4)
                ),
                "mm",
                Verdict::from_bool(f.is_some_and(|f| f <= SUPPRESSED_FRACTION)),
                format!(
                    "rule: closed-loop half peak-to-peak <= {:.0} % of the open loop's",
                    100.0 * SUPPRESSED_FRACTION
                ),
            ));
        }
        None => claims.push(Claim::failed(
            "flutter.suppression",
            "suppression",
            "effectively suppressed",
            "mm",
            d.as_ref().err().map(String::as_str).unwrap_or("no design"),
        )),
    }

    let tip = cl.and_then(|c| fraction(ol, c));
    let mut act = Vec::new();
    for x in ACTUATOR_LOCATIONS {
        let id = format!("flutter.actuator_{x}");
        let desc = format!("controller designed for the tip, actuator moved to x_c = {x} m");
        let expect_attenuation = x >= 0.7;
        match find(&format!("actuator {x}")) {
            Some(o) => {
                let f = fraction(ol, o);
                let attenuates = f.is_some_and(|f| f <= ATTENUATES_FRACTION);
                let verdict = if expect_attenuation {
                    attenuates
                } else {
                    // "after which its performance begins to degrade": worse than at the tip.
                    match (f, tip) {
                        (Some(f), Some(t)) => f > t,
                        (None, _) => true,
                        _ => false,
                    }
                };
                claims.push(Claim::new(
                    &id,
                    &desc,
                    if expect_attenuation { "attenuates" } else { "degraded" },
                    match f {
                        Some(f) => format!("CL/OL amplitude {f:.3}"),
                        None => "unstable or failed".into(),
                    },
                    "",
                    Verdict::from_bool(verdict),
                    format!(
                        "rule: attenuates = stable with CL/OL <= {ATTENUATES_FRACTION}; degraded = CL/OL above the tip actuator's ({})",
                        fmt_opt(tip, 3)
                    ),
                ));
                act.push(Some(o));
            }
            None => claims.push(Claim::failed(&id, &desc, "", "", "no closed-loop design")),
        }
    }
    figures.push(Figure::series(
        "flutter_actuator_locations.csv",
        &act,
        &["y_xc_0.9_m", "y_xc_0.7_m", "y_xc_0.5_m"],
    ));
    figures.push(Figure::weights_bode("flutter_weights_bode.csv", &scenario));
    stages.insert(
        "simulations".into(),
        serde_json::to_value(&out).unwrap_or_default(),
    );
    Ok(CaseResults::new(
        "flutter", scenario, claims, readings, figures, stages,
    ))
}
