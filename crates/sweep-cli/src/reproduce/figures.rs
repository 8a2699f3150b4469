//! The paper's figures as SVG, drawn from what a case produced: each figure's typed data
//! ([`FigureData`], from which its CSV is written too) and the case's claims (verdict labels).
//!
//! Each figure carries its reference lines — the paper's order n = 5 (harmonic) or 12
//! (flutter) beside the selected one, the disturbance frequency on the weights, the paper's
//! ≈ 70 Hz on the FFT, the critical λ and the scenario's λ on the eigenvalue trace, the
//! open-loop response behind every closed loop — and says "unstable" where a closed loop is.

use super::claims::Claim;
use super::figure_data::{DisturbanceRun, ReadingRun, Trace};
use super::{CaseResults, FigureData};
use crate::chart::{Axis, Chart, Panel, Reference, Series, Style, CLOSED_LOOP, OPEN_LOOP, PALETTE};

/// Tip deflection is plotted in mm (the paper's unit); the data are in m.
const MM: f64 = 1e3;

/// One rendered figure: the SVG file, its caption, and the claims it carries.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// File name beside `report.md` (`harmonic_ol_cl.svg`).
    pub file: String,
    pub caption: String,
    /// Ids of the claims whose evidence the figure shows.
    pub claims: Vec<String>,
    pub svg: String,
}

fn scaled(v: &[f64], s: f64) -> Vec<f64> {
    v.iter().map(|x| s * x).collect()
}

fn has_finite(v: &[f64]) -> bool {
    v.iter().any(|x| x.is_finite())
}

/// Where the case's figures draw their context from.
struct Context<'a> {
    case: &'a CaseResults,
}

impl<'a> Context<'a> {
    fn claim(&self, id: &str) -> Option<&'a Claim> {
        self.case.claims.iter().find(|c| c.id == id)
    }

    fn title(&self) -> &'static str {
        match self.case.case.as_str() {
            "harmonic" => "harmonic disturbance (§IV.A)",
            "flutter" => "flutter (§IV.B)",
            "envelope" => "flutter across the envelope",
            _ => "",
        }
    }

    /// "measured — verdict" of a claim, for a panel's status line.
    fn verdict(&self, id: &str) -> Option<String> {
        self.claim(id)
            .map(|c| format!("{} ({})", c.measured_value, c.verdict.label()))
    }

    /// The open-loop tip response of the case (m), the reference behind closed loops.
    fn open_loop(&self) -> Option<(&'a [f64], &'a [f64])> {
        self.case.figures.iter().find_map(|f| match &f.data {
            FigureData::OpenVsClosed { t, open_loop, .. } => {
                Some((t.as_slice(), open_loop.as_slice()))
            }
            _ => None,
        })
    }
}

/// Every figure of a case as SVG, in the order its CSVs were produced.
pub fn render_case(case: &CaseResults) -> Vec<Rendered> {
    let cx = Context { case };
    case.figures
        .iter()
        .filter_map(|f| {
            let (chart, caption, claims) = recipe(&cx, &f.data)?;
            let svg = chart.to_svg().ok()?;
            Some(Rendered {
                file: f.file.replace(".csv", ".svg"),
                caption,
                claims,
                svg,
            })
        })
        .collect()
}

type Recipe = (Chart, String, Vec<String>);

fn recipe(cx: &Context, data: &FigureData) -> Option<Recipe> {
    match data {
        FigureData::RmseVsOrder {
            order,
            one_step_rmse,
            validation_rmse,
            stable,
            selected_order,
            paper_order,
            ..
        } => {
            let order: Vec<f64> = order.iter().map(|&n| n as f64).collect();
            let orders = Orders {
                selected: *selected_order as f64,
                paper: *paper_order as f64,
            };
            rmse_vs_order(cx, &order, one_step_rmse, validation_rmse, stable, orders)
        }
        FigureData::WeightsBode {
            frequency_hz,
            wy,
            wu,
            disturbance_hz,
        } => weights_bode(cx, frequency_hz, wy, wu, *disturbance_hz),
        FigureData::OpenVsClosed {
            t,
            open_loop,
            closed_loop,
        } => open_vs_closed(cx, t, open_loop, closed_loop),
        FigureData::ActuatorLocations { t, runs } => actuator_locations(cx, t, runs),
        FigureData::DisturbanceLocations { t, runs } => disturbance_locations(cx, t, runs),
        FigureData::Spectrum {
            frequency_hz,
            amplitude,
            dominant_hz,
            paper_hz,
        } => spectrum(cx, frequency_hz, amplitude, *dominant_hz, *paper_hz),
        FigureData::Readings { t, runs } => readings(cx, t, runs),
        FigureData::EigenvalueTrace {
            open,
            closed,
            critical_lambda,
            scenario_lambda,
        } => eigenvalue_trace(cx, [open, closed], *critical_lambda, *scenario_lambda),
        FigureData::Suppression {
            t,
            open_loop,
            model_based,
            closed_loop_identification,
        } => suppression(cx, t, open_loop, model_based, closed_loop_identification),
        FigureData::RobustLocations { rows } => robust_locations(cx, rows),
        FigureData::Placement(map) => Some((
            map.chart(),
            "lower bounds on ‖S‖∞ and ‖T‖∞ that every stabilizing controller obeys, from the \
             unstable poles and non-minimum-phase zeros of the exact ZOH linearized FEM at \
             λ = 600, against the sensor location, one line per actuator location"
                .into(),
            vec!["envelope.near_limit_best".into()],
        )),
        FigureData::Envelopes(designs) => envelopes(designs),
        FigureData::Ramp {
            t,
            lambda,
            open_loop,
            closed_loop,
        } => ramp(t, lambda, open_loop, closed_loop),
    }
}

/// The selected ARX order and the paper's.
#[derive(Clone, Copy)]
struct Orders {
    selected: f64,
    paper: f64,
}

fn rmse_vs_order(
    cx: &Context,
    order: &[f64],
    j: &[f64],
    validation: &[f64],
    stable: &[bool],
    orders: Orders,
) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let mut p = Panel::new(
        "one-step RMSE J and validation RMSE of the ARX models",
        Axis::linear("ARX model order n (-)"),
        Axis::log("RMSE of tip deflection (m)"),
    )
    .series(
        Series::line("one-step RMSE J (estimation)", order, j, CLOSED_LOOP)
            .with_style(Style::Line(CLOSED_LOOP, 2)),
    );
    if has_finite(validation) {
        p = p.series(Series::line(
            "RMSE on the validation record",
            order,
            validation,
            PALETTE[1],
        ));
    }
    let (xs, ys): (Vec<f64>, Vec<f64>) = order
        .iter()
        .zip(j)
        .zip(stable)
        .filter(|(_, s)| !**s)
        .map(|((o, j), _)| (*o, *j))
        .unzip();
    if !xs.is_empty() {
        p = p.series(
            Series::line("unstable model", &xs, &ys, OPEN_LOOP)
                .with_style(Style::Crosses(OPEN_LOOP, 6)),
        );
    }
    let id = format!("{case}.selected_order");
    let n = orders.selected;
    p = p.vertical(Reference::new(n, format!("selected n = {n}")));
    if orders.paper != n {
        let n = orders.paper;
        p = p.vertical(Reference::new(n, format!("paper n = {n}")));
    }
    if let Some(v) = cx.verdict(&id) {
        p = p.verdict(format!("selected order {v}"));
    }
    Some((
        Chart::new(
            format!("Identification: RMSE vs order, {}", cx.title()),
            vec![p],
        ),
        "RMSE of the identified G_yu vs ARX order (the paper's RMSE-vs-order figure); crosses \
         mark unstable models, the vertical lines the selected order and the paper's"
            .into(),
        vec![id, format!("{case}.unstable_orders")],
    ))
}

fn weights_bode(
    cx: &Context,
    f: &[f64],
    wy: &[f64],
    wu: &[f64],
    disturbance_hz: Option<f64>,
) -> Option<Recipe> {
    let db = |m: &[f64]| m.iter().map(|x| 20.0 * x.log10()).collect::<Vec<_>>();
    let mut p = Panel::new(
        "magnitude of the frequency weights",
        Axis::log("frequency (Hz)"),
        Axis::linear("magnitude (dB)"),
    )
    .series(Series::line("W_y (output)", f, &db(wy), OPEN_LOOP))
    .series(Series::line("W_u (control)", f, &db(wu), CLOSED_LOOP));
    if let Some(fd) = disturbance_hz {
        p = p.vertical(Reference::new(fd, format!("disturbance {fd:.1} Hz")));
    }
    Some((
        Chart::new(format!("Weights, {}", cx.title()), vec![p]),
        "Bode magnitude of the performance weight W_y and the control weight W_u up to Nyquist \
         (the paper's frequency-weighted filters)"
            .into(),
        vec![],
    ))
}

/// The claim that an open- vs closed-loop figure is the evidence of.
fn loop_claim(case: &str) -> String {
    match case {
        "flutter" => "flutter.suppression".into(),
        _ => format!("{case}.attenuation"),
    }
}

/// A whole-record panel and one of its last 5 % per time series set: `series` are (name, y
/// in m, colour, line width) over the open loop `ol`; `missing` is the status line when the
/// first closed loop has no finite value.
fn record_panels(t: &[f64], ol: &[f64], series: &[(&str, &[f64])], missing: &str) -> Vec<Panel> {
    let ol = scaled(ol, MM);
    let tail_from = t.len() - t.len() / 20;
    let mut panels = Vec::new();
    for (title, range) in [
        ("whole record", 0..t.len()),
        ("last 5 % of the record", tail_from..t.len()),
    ] {
        let mut p = Panel::new(title, Axis::linear("time t (s)"), tip_axis()).series(Series::line(
            "open loop",
            &t[range.clone()],
            &ol[range.clone()],
            OPEN_LOOP,
        ));
        for (i, (name, y)) in series.iter().enumerate() {
            if !has_finite(y) {
                if i == 0 {
                    p = p.verdict(missing);
                }
                continue;
            }
            let colour = if i == 0 {
                CLOSED_LOOP
            } else {
                PALETTE[(i + 1) % PALETTE.len()]
            };
            let y = scaled(y, MM);
            p = p.series(
                Series::line(*name, &t[range.clone()], &y[range.clone()], colour)
                    .with_style(Style::Line(colour, 1)),
            );
        }
        panels.push(p);
    }
    panels
}

fn open_vs_closed(cx: &Context, t: &[f64], ol: &[f64], cl: &[f64]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let id = loop_claim(case);
    let mut panels = record_panels(
        t,
        ol,
        &[("closed loop (H∞)", cl)],
        "no closed loop (design failed)",
    );
    if let Some(v) = cx.verdict(&id) {
        panels[0] = panels[0].clone().verdict(v);
    }
    Some((
        Chart::new(format!("Open vs closed loop, {}", cx.title()), panels),
        "tip deflection of the nonlinear FEM, open loop and closed with the H∞ controller \
         (sampled-data); the lower panel enlarges the end of the record"
            .into(),
        vec![
            id,
            format!("{case}.open_loop_amplitude"),
            format!("{case}.closed_loop_amplitude"),
        ],
    ))
}

fn tip_axis() -> Axis {
    Axis::linear("tip deflection w(L, t) (mm)")
}

fn actuator_locations(cx: &Context, t: &[f64], runs: &[(f64, Vec<f64>)]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let ol = cx.open_loop();
    let mut panels = Vec::new();
    let mut ids = Vec::new();
    for (x, y) in runs {
        let id = format!("{case}.actuator_{x}");
        let mut p = Panel::new(
            format!("actuator at x_c = {x} m, controller designed for the tip"),
            Axis::linear("time t (s)"),
            tip_axis(),
        );
        if let Some((tol, yol)) = ol {
            p = p.series(Series::line("open loop", tol, &scaled(yol, MM), OPEN_LOOP));
        }
        p = p.series(
            Series::line("closed loop", t, &scaled(y, MM), CLOSED_LOOP)
                .with_style(Style::Line(CLOSED_LOOP, 1)),
        );
        if let Some(c) = cx.claim(&id) {
            let unstable = c.measured_value.starts_with("unstable");
            p = p.verdict(format!(
                "{}{}",
                if unstable { "UNSTABLE — " } else { "" },
                c.measured_value
            ));
        }
        ids.push(id);
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    Some((
        Chart::new(format!("Actuator locations, {}", cx.title()), panels),
        "the controller designed for the tip actuator, closed with the actuator moved (the \
         paper's actuator-location figure), each over the open-loop response; \"unstable\" marks \
         a closed loop that diverged or oscillates by itself"
            .into(),
        ids,
    ))
}

fn disturbance_locations(cx: &Context, t: &[f64], runs: &[DisturbanceRun]) -> Option<Recipe> {
    let mut panels = Vec::new();
    for r in runs {
        let (a, b) = r.interval;
        let mut p = Panel::new(
            format!("disturbance on ({a}, {b}) m"),
            Axis::linear("time t (s)"),
            tip_axis(),
        )
        .series(Series::line(
            "open loop",
            t,
            &scaled(&r.open_loop, MM),
            OPEN_LOOP,
        ));
        if has_finite(&r.closed_loop) {
            p = p.series(
                Series::line("closed loop", t, &scaled(&r.closed_loop, MM), CLOSED_LOOP)
                    .with_style(Style::Line(CLOSED_LOOP, 1)),
            );
        }
        if r.attenuation.is_some() {
            p = p.verdict(format!(
                "attenuation {}",
                super::fmt_ratio(r.attenuation, 2)
            ));
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    Some((
        Chart::new(format!("Disturbance locations, {}", cx.title()), panels),
        "open vs closed loop for the disturbance on each interval (ℓ1, ℓ2) (the paper's \
         disturbance-location figure)"
            .into(),
        vec!["harmonic.disturbance_location".into()],
    ))
}

fn spectrum(
    cx: &Context,
    f: &[f64],
    amplitude: &[f64],
    dominant_hz: Option<f64>,
    paper_hz: f64,
) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let a = scaled(amplitude, MM);
    let id = format!("{case}.dominant_frequency");
    let mut p = Panel::new(
        "single-sided amplitude spectrum of the identification record",
        Axis::linear("frequency (Hz)"),
        Axis::linear("amplitude of w(L, t) (mm)"),
    )
    .series(
        Series::line("tip response", f, &a, CLOSED_LOOP).with_style(Style::Line(CLOSED_LOOP, 1)),
    );
    if let Some(fd) = dominant_hz {
        p = p.vertical(Reference::new(fd, format!("peak {fd:.1} Hz")));
    }
    p = p.vertical(Reference::new(paper_hz, format!("paper ≈ {paper_hz} Hz")));
    if let Some(c) = cx.claim(&id) {
        p = p.verdict(c.verdict.label());
    }
    Some((
        Chart::new(format!("FFT of the tip response, {}", cx.title()), vec![p]),
        "FFT of the tip displacement under aeroelastic load and random input (the paper's FFT \
         figure: the dominant flutter frequency)"
            .into(),
        vec![id],
    ))
}

/// Status of one alternative reading: CL/OL and whether it suppresses.
fn reading_status(r: &ReadingRun) -> String {
    match (r.closed_stable, r.fraction) {
        (None, _) => "no controller (design failed)".into(),
        (Some(false), _) => "UNSTABLE closed loop".into(),
        (Some(true), Some(f)) => format!(
            "CL/OL {} — {}",
            super::fmt_fraction(f),
            if f <= super::flutter::SUPPRESSED_FRACTION {
                "suppressed"
            } else {
                "not suppressed"
            }
        ),
        (Some(true), None) => "—".into(),
    }
}

fn readings(cx: &Context, t: &[f64], runs: &[ReadingRun]) -> Option<Recipe> {
    let mut panels = Vec::new();
    for r in runs {
        let mut p = Panel::new(r.label.as_str(), Axis::linear("time t (s)"), tip_axis())
            .series(Series::line(
                "open loop",
                t,
                &scaled(&r.open_loop, MM),
                OPEN_LOOP,
            ))
            .verdict(reading_status(r));
        if has_finite(&r.closed_loop) {
            p = p.series(
                Series::line(
                    "closed loop (H∞)",
                    t,
                    &scaled(&r.closed_loop, MM),
                    CLOSED_LOOP,
                )
                .with_style(Style::Line(CLOSED_LOOP, 1)),
            );
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    Some((
        Chart::new(format!("Readings of §IV.B, {}", cx.title()), panels),
        "open vs closed loop under each alternative reading of the flutter case (λ convention, \
         linear-regime identification, W_y scaling), each identified and designed end to end"
            .into(),
        vec!["flutter.suppression".into()],
    ))
}

fn eigenvalue_trace(
    cx: &Context,
    traces: [&Trace; 2],
    critical: Option<f64>,
    scenario_lambda: Option<f64>,
) -> Option<Recipe> {
    let (mut stable, mut unstable) = (Vec::new(), Vec::new());
    for (l, eigenvalues) in traces.into_iter().flatten() {
        for &(r, i) in eigenvalues {
            if i >= 0.0 {
                let p = (*l, r, i / (2.0 * std::f64::consts::PI));
                if r > 0.0 {
                    unstable.push(p);
                } else {
                    stable.push(p);
                }
            }
        }
    }
    let split = |v: &[(f64, f64, f64)], pick: fn(&(f64, f64, f64)) -> f64| {
        (
            v.iter().map(|p| p.0).collect::<Vec<_>>(),
            v.iter().map(pick).collect::<Vec<_>>(),
        )
    };
    let mut panels = Vec::new();
    for (title, ylabel, pick) in [
        (
            "frequency of the aeroelastic eigenvalues",
            "frequency Im(s)/2π (Hz)",
            (|p: &(f64, f64, f64)| p.2) as fn(&(f64, f64, f64)) -> f64,
        ),
        (
            "real part (flutter where it crosses zero)",
            "real part Re(s) (1/s)",
            |p: &(f64, f64, f64)| p.1,
        ),
    ] {
        let (xs, ys) = split(&stable, pick);
        let (xu, yu) = split(&unstable, pick);
        let mut p = Panel::new(
            title,
            Axis::linear("dynamic pressure λ (-)"),
            Axis::linear(ylabel),
        )
        .series(
            Series::line("stable eigenvalue", &xs, &ys, CLOSED_LOOP)
                .with_style(Style::Points(CLOSED_LOOP, 2)),
        );
        if !xu.is_empty() {
            p = p.series(
                Series::line("Re(s) > 0 (flutter)", &xu, &yu, OPEN_LOOP)
                    .with_style(Style::Points(OPEN_LOOP, 2)),
            );
        }
        if let Some(l) = critical {
            p = p.vertical(Reference::new(l, format!("λ_cr = {l:.1}")));
        }
        if let Some(l) = scenario_lambda {
            p = p.vertical(Reference::new(l, format!("scenario λ = {l}")));
        }
        panels.push(p);
    }
    if let Some(l) = critical {
        panels[0] = panels[0]
            .clone()
            .verdict(format!("linear flutter boundary λ_cr = {l:.2}"));
    }
    Some((
        Chart::new(format!("Linear flutter analysis, {}", cx.title()), panels),
        "aeroelastic eigenvalues of the linearized beam vs Dowell's λ (points: the trace numbers \
         eigenvalues by sorted order, which swaps across the coalescence of modes 1 and 2)"
            .into(),
        vec![],
    ))
}

fn suppression(
    cx: &Context,
    t: &[f64],
    ol: &[f64],
    model_based: &[f64],
    closed_loop_identification: &[f64],
) -> Option<Recipe> {
    let panels = record_panels(
        t,
        ol,
        &[
            ("model-based design (linearized FEM)", model_based),
            (
                "design from closed-loop identification",
                closed_loop_identification,
            ),
        ],
        "no model-based design",
    );
    Some((
        Chart::new(
            format!("Limit-cycle suppression at λ = 600, {}", cx.title()),
            panels,
        ),
        "tip deflection at the paper's own condition λ = 600: the open-loop limit cycle, and \
         the loop closed with the model-based design (reduced ZOH-linearized FEM) and with the \
         design from closed-loop identification; the lower panel enlarges the end of the record"
            .into(),
        vec![],
    ))
}

fn robust_locations(cx: &Context, rows: &[super::robust::LocationResult]) -> Option<Recipe> {
    if rows.is_empty() {
        return None;
    }
    let x: Vec<f64> = rows.iter().map(|r| r.location).collect();
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let col = |f: &dyn Fn(&super::robust::LocationResult) -> Option<f64>| -> Vec<f64> {
        rows.iter().map(|r| nan(f(r))).collect()
    };
    // one panel: the robust controller beside the tip-only design at each location, and the
    // issue's target
    let panel = |title: &str, y: Axis, robust: &[f64], tip: &[f64], target: f64| {
        let crosses = |name: &str, v: &[f64], color| {
            Series::line(name, &x, v, color).with_style(Style::Crosses(color, 6))
        };
        Panel::new(title, Axis::linear("actuator location x_c (m)"), y)
            .series(crosses(
                "robust fixed-order controller",
                robust,
                CLOSED_LOOP,
            ))
            .series(crosses("tip-only H∞ design", tip, OPEN_LOOP))
            .horizontal(Reference::new(target, format!("target {target}")))
    };
    let attenuation = panel(
        "tip attenuation on the nonlinear FEM (open over closed loop)",
        Axis::log("attenuation (-)"),
        &col(&|r| r.robust_attenuation),
        &col(&|r| r.tip_attenuation),
        super::robust::TARGET_ATTENUATION,
    );
    let sensitivity = panel(
        "peak sensitivity on the identified model at each location",
        Axis::linear("||S||_inf (-)"),
        &col(&|r| r.peak_sensitivity()),
        &col(&|r| r.tip_peak_sensitivity),
        super::robust::TARGET_PEAK_SENSITIVITY,
    );
    Some((
        Chart::new(
            format!("One controller for every actuator location, {}", cx.title()),
            vec![attenuation, sensitivity],
        ),
        "the robust fixed-order controller designed over x_c = 0.5, 0.7, 0.9, 1.0 m beside the \
         tip-only H∞ design at every evaluation location: tip attenuation on the nonlinear FEM \
         and peak sensitivity on the identified model (missing points: the loop is unstable)"
            .into(),
        vec![
            "robust.stable_everywhere".into(),
            "robust.attenuation".into(),
            "robust.peak_sensitivity".into(),
        ],
    ))
}

/// Spectral radius and ‖S‖∞ over its bound against λ, one line per controller.
fn envelopes(designs: &[super::envelope::DesignEnvelope]) -> Option<Recipe> {
    if designs.is_empty() {
        return None;
    }
    let mut radius = Panel::new(
        "closed-loop spectral radius on the full linearized FEM (stable below 1)",
        Axis::linear("λ (-)"),
        Axis::linear("spectral radius (-)"),
    )
    .horizontal(Reference::new(1.0, "stability limit"));
    let mut ratio = Panel::new(
        "‖S‖∞ over max(1, its Blaschke bound), where stable",
        Axis::linear("λ (-)"),
        Axis::log("‖S‖∞ / bound (-)"),
    )
    .horizontal(Reference::new(
        crate::gain_schedule::SENSITIVITY_FACTOR,
        "schedule target",
    ));
    for (i, d) in designs.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let x: Vec<f64> = d.points.iter().map(|p| p.lambda).collect();
        let r: Vec<f64> = d.points.iter().map(|p| p.closed_loop_radius).collect();
        let q: Vec<f64> = d
            .points
            .iter()
            .map(|p| {
                if p.ratio.is_finite() {
                    p.ratio
                } else {
                    f64::NAN
                }
            })
            .collect();
        radius = radius.series(Series::line(d.design.clone(), &x, &r, colour));
        ratio = ratio.series(Series::line(d.design.clone(), &x, &q, colour));
    }
    Some((
        Chart::new("Frozen-λ loops over λ ∈ [0, 750]", vec![radius, ratio]),
        "each controller closed on the full (unreduced) ZOH linearized FEM at every λ of the \
         step-5 grid: the paper-weights and near-limit designs made at λ = 600, and the gain \
         schedule (the controller of each λ's range)"
            .into(),
        vec![
            "envelope.schedule".into(),
            "envelope.single_controller".into(),
        ],
    ))
}

/// The ramp: λ(t), and the tip of the open and the scheduled loop.
fn ramp(t: &[f64], lambda: &[f64], open_loop: &[f64], closed_loop: &[f64]) -> Option<Recipe> {
    if t.is_empty() {
        return None;
    }
    let flow = Panel::new(
        "the flow",
        Axis::linear("time t (s)"),
        Axis::linear("λ (-)"),
    )
    .series(Series::line("λ(t)", t, lambda, PALETTE[0]));
    let tip = Panel::new(
        "tip deflection on the nonlinear FEM",
        Axis::linear("time t (s)"),
        tip_axis(),
    )
    .series(Series::line(
        "open loop",
        t,
        &scaled(open_loop, MM),
        OPEN_LOOP,
    ))
    .series(Series::line(
        "gain schedule",
        t,
        &scaled(closed_loop, MM),
        CLOSED_LOOP,
    ));
    Some((
        Chart::new("λ ramped 0 → 750 over the record", vec![flow, tip]),
        "the flow ramped linearly through λ_cr = 140.7 to 750 on the nonlinear FEM: the open \
         loop grows into the limit cycle, the gain schedule (switching by λ) keeps the tip near \
         zero"
            .into(),
        vec!["envelope.ramp".into()],
    ))
}
