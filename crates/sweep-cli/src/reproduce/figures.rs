//! The paper's figures as SVG, drawn from what a case produced: its figure CSVs (the data, the
//! same bytes `aeroctl.plot` reads), its claims (verdict labels) and its stage results
//! (selected order, critical λ, the readings' labels).
//!
//! Each figure carries its reference lines — the paper's order n = 5 (harmonic) or 12
//! (flutter) beside the selected one, the disturbance frequency on the weights, the paper's
//! ≈ 70 Hz on the FFT, the critical λ and the scenario's λ on the eigenvalue trace, the
//! open-loop response behind every closed loop — and says "unstable" where a closed loop is.

use super::claims::Claim;
use super::{CaseResults, Figure};
use crate::chart::{Axis, Chart, Panel, Reference, Series, Style, CLOSED_LOOP, OPEN_LOOP, PALETTE};
use serde_json::Value;

/// Tip deflection is plotted in mm (the paper's unit); the CSVs are in m.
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

/// The figures of a reproduce folder, by the CSV they are drawn from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    RmseVsOrder,
    WeightsBode,
    OpenVsClosed,
    ActuatorLocations,
    DisturbanceLocations,
    Spectrum,
    Readings,
    EigenvalueTrace,
    /// A CSV this module has no recipe for: its first column against the others.
    Generic,
}

impl Kind {
    fn of(case: &str, file: &str) -> Self {
        let stem = file
            .strip_suffix(".csv")
            .and_then(|f| f.strip_prefix(case))
            .and_then(|f| f.strip_prefix('_'));
        match stem {
            Some("rmse_vs_order") => Kind::RmseVsOrder,
            Some("weights_bode") => Kind::WeightsBode,
            Some("ol_cl") => Kind::OpenVsClosed,
            Some("actuator_locations") => Kind::ActuatorLocations,
            Some("disturbance_locations") => Kind::DisturbanceLocations,
            Some("fft") => Kind::Spectrum,
            Some("readings_ol_cl") => Kind::Readings,
            Some("eigenvalue_trace") => Kind::EigenvalueTrace,
            _ => Kind::Generic,
        }
    }
}

/// Columns of a CSV written by [`crate::output::csv_columns`] (header line, then numbers).
fn columns(csv: &str) -> Vec<(String, Vec<f64>)> {
    let mut lines = csv.lines();
    let mut cols: Vec<(String, Vec<f64>)> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(|h| (h.to_string(), Vec::new()))
        .collect();
    for line in lines {
        for (col, v) in cols.iter_mut().zip(line.split(',')) {
            col.1.push(v.parse().unwrap_or(f64::NAN));
        }
    }
    cols
}

fn column<'a>(cols: &'a [(String, Vec<f64>)], name: &str) -> Option<&'a [f64]> {
    cols.iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_slice())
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

    fn stage(&self, path: &[&str]) -> Option<&'a Value> {
        let mut v = self.case.stages.get(*path.first()?)?;
        for key in &path[1..] {
            v = v.get(key)?;
        }
        Some(v)
    }

    fn title(&self) -> &'static str {
        match self.case.case.as_str() {
            "harmonic" => "harmonic disturbance (§IV.A)",
            "flutter" => "flutter (§IV.B)",
            _ => "",
        }
    }

    /// "measured — verdict" of a claim, for a panel's status line.
    fn verdict(&self, id: &str) -> Option<String> {
        self.claim(id)
            .map(|c| format!("{} ({})", c.measured_value, c.verdict.label()))
    }

    /// The open-loop tip response of the case (m), the reference behind closed loops.
    fn open_loop(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let f = self
            .case
            .figures
            .iter()
            .find(|f| Kind::of(&self.case.case, &f.file) == Kind::OpenVsClosed)?;
        let cols = columns(&f.csv);
        Some((
            column(&cols, "t_s")?.to_vec(),
            column(&cols, "y_open_loop_m")?.to_vec(),
        ))
    }
}

/// Every figure of a case as SVG, in the order its CSVs were produced.
pub fn render_case(case: &CaseResults) -> Vec<Rendered> {
    let cx = Context { case };
    case.figures
        .iter()
        .filter_map(|f| {
            let kind = Kind::of(&case.case, &f.file);
            let (chart, caption, claims) = recipe(&cx, kind, f)?;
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

fn recipe(cx: &Context, kind: Kind, f: &Figure) -> Option<Recipe> {
    let cols = columns(&f.csv);
    let case = cx.case.case.as_str();
    match kind {
        Kind::RmseVsOrder => rmse_vs_order(cx, &cols),
        Kind::WeightsBode => weights_bode(cx, &cols),
        Kind::OpenVsClosed => open_vs_closed(cx, &cols),
        Kind::ActuatorLocations => actuator_locations(cx, &cols),
        Kind::DisturbanceLocations => disturbance_locations(cx, &cols),
        Kind::Spectrum => spectrum(cx, &cols),
        Kind::Readings => readings(cx, &cols),
        Kind::EigenvalueTrace => eigenvalue_trace(cx, &cols),
        Kind::Generic => generic(case, &f.file, &cols),
    }
}

fn rmse_vs_order(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let order = column(cols, "order")?;
    let j = column(cols, "one_step_rmse_m")?;
    let mut p = Panel::new(
        "one-step RMSE J and validation RMSE of the ARX models",
        Axis::linear("ARX model order n (-)"),
        Axis::log("RMSE of tip deflection (m)"),
    )
    .series(
        Series::line("one-step RMSE J (estimation)", order, j, CLOSED_LOOP)
            .with_style(Style::Line(CLOSED_LOOP, 2)),
    );
    if let Some(v) = column(cols, "validation_rmse_m").filter(|v| has_finite(v)) {
        p = p.series(Series::line(
            "RMSE on the validation record",
            order,
            v,
            PALETTE[1],
        ));
    }
    if let Some(stable) = column(cols, "stable") {
        let (xs, ys): (Vec<f64>, Vec<f64>) = order
            .iter()
            .zip(j)
            .zip(stable)
            .filter(|(_, s)| **s < 0.5)
            .map(|((o, j), _)| (*o, *j))
            .unzip();
        if !xs.is_empty() {
            p = p.series(
                Series::line("unstable model", &xs, &ys, OPEN_LOOP)
                    .with_style(Style::Crosses(OPEN_LOOP, 6)),
            );
        }
    }
    let id = format!("{case}.selected_order");
    let selected = cx
        .stage(&["identification", "selection", "order"])
        .and_then(Value::as_f64);
    if let Some(n) = selected {
        p = p.vertical(Reference::new(n, format!("selected n = {n}")));
    }
    if let Some(n) = cx
        .claim(&id)
        .and_then(|c| c.paper_value.parse::<f64>().ok())
    {
        if Some(n) != selected {
            p = p.vertical(Reference::new(n, format!("paper n = {n}")));
        }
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

fn weights_bode(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let f = column(cols, "frequency_hz")?;
    let db = |m: &[f64]| m.iter().map(|x| 20.0 * x.log10()).collect::<Vec<_>>();
    let mut p = Panel::new(
        "magnitude of the frequency weights",
        Axis::log("frequency (Hz)"),
        Axis::linear("magnitude (dB)"),
    )
    .series(Series::line(
        "W_y (output)",
        f,
        &db(column(cols, "wy_magnitude")?),
        OPEN_LOOP,
    ))
    .series(Series::line(
        "W_u (control)",
        f,
        &db(column(cols, "wu_magnitude")?),
        CLOSED_LOOP,
    ));
    let s = &cx.case.scenario;
    let fd = s.disturbance.omega_per_sample / (2.0 * std::f64::consts::PI * s.sampling.dt);
    if cx.case.case == "harmonic" {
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

fn open_vs_closed(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let t = column(cols, "t_s")?;
    let ol = scaled(column(cols, "y_open_loop_m")?, MM);
    let cl = column(cols, "y_closed_loop_m").map(|c| scaled(c, MM));
    let id = loop_claim(case);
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
        match cl.as_ref().filter(|c| has_finite(c)) {
            Some(c) => {
                p = p.series(
                    Series::line(
                        "closed loop (H∞)",
                        &t[range.clone()],
                        &c[range],
                        CLOSED_LOOP,
                    )
                    .with_style(Style::Line(CLOSED_LOOP, 1)),
                )
            }
            None => p = p.verdict("no closed loop (design failed)"),
        }
        panels.push(p);
    }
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

/// `y_xc_0.9_m` → 0.9.
fn location_of(name: &str) -> Option<f64> {
    name.strip_prefix("y_xc_")?.strip_suffix("_m")?.parse().ok()
}

fn actuator_locations(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let t = column(cols, "t_s")?;
    let ol = cx.open_loop();
    let mut panels = Vec::new();
    let mut ids = Vec::new();
    for (name, y) in cols {
        let Some(x) = location_of(name) else { continue };
        let id = format!("{case}.actuator_{x}");
        let mut p = Panel::new(
            format!("actuator at x_c = {x} m, controller designed for the tip"),
            Axis::linear("time t (s)"),
            tip_axis(),
        );
        if let Some((tol, yol)) = &ol {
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

/// `y_ol_0.1_0.2_m` → ("0.1", "0.2").
fn interval_of(name: &str) -> Option<(&str, &str)> {
    name.strip_prefix("y_ol_")?
        .strip_suffix("_m")?
        .split_once('_')
}

fn disturbance_locations(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let t = column(cols, "t_s")?;
    let mut panels = Vec::new();
    let attenuations = cx
        .claim("harmonic.disturbance_location")
        .map(|c| c.measured_value.clone())
        .unwrap_or_default();
    for (name, y) in cols {
        let Some((a, b)) = interval_of(name) else {
            continue;
        };
        let mut p = Panel::new(
            format!("disturbance on ({a}, {b}) m"),
            Axis::linear("time t (s)"),
            tip_axis(),
        )
        .series(Series::line("open loop", t, &scaled(y, MM), OPEN_LOOP));
        if let Some(c) = column(cols, &format!("y_cl_{a}_{b}_m")).filter(|c| has_finite(c)) {
            p = p.series(
                Series::line("closed loop", t, &scaled(c, MM), CLOSED_LOOP)
                    .with_style(Style::Line(CLOSED_LOOP, 1)),
            );
        }
        let key = format!("({a},{b}): ");
        if let Some(r) = attenuations
            .split("; ")
            .find_map(|s| s.strip_prefix(key.as_str()))
        {
            p = p.verdict(format!("attenuation {r}"));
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

fn spectrum(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let case = cx.case.case.as_str();
    let f = column(cols, "frequency_hz")?;
    let a = scaled(column(cols, "amplitude_m")?, MM);
    let id = format!("{case}.dominant_frequency");
    let mut p = Panel::new(
        "single-sided amplitude spectrum of the identification record",
        Axis::linear("frequency (Hz)"),
        Axis::linear("amplitude of w(L, t) (mm)"),
    )
    .series(
        Series::line("tip response", f, &a, CLOSED_LOOP).with_style(Style::Line(CLOSED_LOOP, 1)),
    );
    if let Some(c) = cx.claim(&id) {
        if let Ok(fd) = c.measured_value.parse::<f64>() {
            p = p.vertical(Reference::new(fd, format!("peak {fd:.1} Hz")));
        }
        if let Ok(fp) = c.paper_value.trim_start_matches('≈').trim().parse::<f64>() {
            p = p.vertical(Reference::new(fp, format!("paper ≈ {fp} Hz")));
        }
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

/// Status of one alternative reading from its stage result: CL/OL and whether it suppresses.
fn reading_status(r: &Value) -> String {
    let amp = |v: Option<&Value>| v.and_then(|o| o.get("amplitude")).and_then(Value::as_f64);
    let ol = amp(r.get("open_loop"));
    let cl = r.get("closed_loop").filter(|c| !c.is_null());
    match cl {
        None => "no controller (design failed)".into(),
        Some(c) if c.get("stable").and_then(Value::as_bool) != Some(true) => {
            "UNSTABLE closed loop".into()
        }
        Some(c) => match (ol, amp(Some(c))) {
            (Some(a), Some(b)) if a > 0.0 => {
                let f = b / a;
                format!(
                    "CL/OL {} — {}",
                    super::fmt_fraction(f),
                    if f <= super::flutter::SUPPRESSED_FRACTION {
                        "suppressed"
                    } else {
                        "not suppressed"
                    }
                )
            }
            _ => "—".into(),
        },
    }
}

fn readings(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let t = column(cols, "t_s")?;
    let alternatives = cx.stage(&["alternative_readings"])?.as_array()?;
    let mut panels = Vec::new();
    for r in alternatives {
        let id = r.get("id")?.as_str()?;
        let label = r.get("label").and_then(Value::as_str).unwrap_or(id);
        let Some(ol) = column(cols, &format!("y_{id}_open_loop_m")) else {
            continue;
        };
        let mut p = Panel::new(label, Axis::linear("time t (s)"), tip_axis())
            .series(Series::line("open loop", t, &scaled(ol, MM), OPEN_LOOP))
            .verdict(reading_status(r));
        if let Some(c) = column(cols, &format!("y_{id}_closed_loop_m")).filter(|c| has_finite(c)) {
            p = p.series(
                Series::line("closed loop (H∞)", t, &scaled(c, MM), CLOSED_LOOP)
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

fn eigenvalue_trace(cx: &Context, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let lam = column(cols, "lambda")?;
    let re = column(cols, "real_rad_s")?;
    let im = column(cols, "imag_rad_s")?;
    let (mut stable, mut unstable) = (Vec::new(), Vec::new());
    for ((&l, &r), &i) in lam.iter().zip(re).zip(im) {
        if i >= 0.0 {
            let p = (l, r, i / (2.0 * std::f64::consts::PI));
            if r > 0.0 {
                unstable.push(p);
            } else {
                stable.push(p);
            }
        }
    }
    let split = |v: &[(f64, f64, f64)], pick: fn(&(f64, f64, f64)) -> f64| {
        (
            v.iter().map(|p| p.0).collect::<Vec<_>>(),
            v.iter().map(pick).collect::<Vec<_>>(),
        )
    };
    let critical = cx
        .stage(&["linear_flutter", "critical_lambda"])
        .and_then(Value::as_f64);
    let scenario_lambda = cx.case.scenario.aero.lambda;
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

fn generic(case: &str, file: &str, cols: &[(String, Vec<f64>)]) -> Option<Recipe> {
    let ((xname, x), rest) = cols.split_first()?;
    let mut p = Panel::new(file, Axis::linear(xname.clone()), Axis::linear("value"));
    for (i, (name, y)) in rest.iter().enumerate() {
        p = p.series(Series::line(name.clone(), x, y, PALETTE[i % PALETTE.len()]));
    }
    Some((
        Chart::new(format!("{case}: {file}"), vec![p]),
        file.into(),
        vec![],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_is_read_from_the_case_prefixed_file_name() {
        assert_eq!(
            Kind::of("harmonic", "harmonic_ol_cl.csv"),
            Kind::OpenVsClosed
        );
        assert_eq!(
            Kind::of("flutter", "flutter_readings_ol_cl.csv"),
            Kind::Readings
        );
        assert_eq!(Kind::of("flutter", "harmonic_ol_cl.csv"), Kind::Generic);
    }

    #[test]
    fn csv_columns_round_trip() {
        let csv = crate::output::csv_columns(&["t_s", "y"], &[&[0.0, 0.5], &[1.5, f64::NAN]]);
        let cols = columns(&csv);
        assert_eq!(column(&cols, "t_s"), Some(&[0.0, 0.5][..]));
        let y = column(&cols, "y").unwrap();
        assert_eq!(y[0], 1.5);
        assert!(y[1].is_nan());
    }

    #[test]
    fn column_names_parse() {
        assert_eq!(location_of("y_xc_0.9_m"), Some(0.9));
        assert_eq!(location_of("y_open_loop_m"), None);
        assert_eq!(interval_of("y_ol_0.1_0.2_m"), Some(("0.1", "0.2")));
    }
}
