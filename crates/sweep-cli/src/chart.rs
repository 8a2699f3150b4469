//! Line and point charts rendered to SVG, for the figures `aeroctl reproduce` writes beside
//! `report.md`.
//!
//! A [`Chart`] is a stack of [`Panel`]s sharing one width; each panel has its axes (with units
//! in the labels), data series, reference lines (the paper's value, a selected order, a
//! critical λ) and a verdict line printed under its title. Rendering goes through plotters'
//! SVG backend, which is pure Rust and needs no font or C library (text is emitted as SVG
//! `<text>`, drawn by the viewer), so the figures come with the main job and need no Python.
//!
//! Logarithmic axes are drawn on log₁₀ of the data with tick labels mapped back
//! (`10^t`): one code path for the four linear/log combinations instead of plotters' four
//! coordinate types. Non-finite points (a diverged closed loop, an order without validation
//! data) break a line rather than pull the axis range to infinity.

use plotters::coord::Shift;
use plotters::prelude::*;

/// Red for the open loop, blue for the closed loop (as `aeroctl.plot` draws them), then a
/// palette distinguishable in grey print.
pub const OPEN_LOOP: RGBColor = RGBColor(214, 39, 40);
pub const CLOSED_LOOP: RGBColor = RGBColor(31, 119, 180);
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];
const REFERENCE: RGBColor = RGBColor(90, 90, 90);

/// Linear or base-10 logarithmic axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// One axis: its label (with the unit) and scale.
#[derive(Debug, Clone)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            scale: Scale::Linear,
        }
    }

    pub fn log(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            scale: Scale::Log,
        }
    }

    /// The plotted coordinate of a data value (`None`: not drawable on this axis).
    fn map(&self, v: f64) -> Option<f64> {
        match self.scale {
            Scale::Linear if v.is_finite() => Some(v),
            Scale::Log if v.is_finite() && v > 0.0 => Some(v.log10()),
            _ => None,
        }
    }

    fn tick_label(&self, t: f64) -> String {
        match self.scale {
            Scale::Linear => format!("{}", round_tick(t)),
            // decades and half-decades: 1e-5, 3.2e-5 (plain digits would run to 13 characters)
            Scale::Log => format!("{:.1e}", 10f64.powf(t)),
        }
    }
}

/// Tick values printed without binary noise (0.30000000000000004 → 0.3).
fn round_tick(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let digits = 6 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits.clamp(-300, 300));
    (v * scale).round() / scale
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy)]
pub enum Style {
    /// A polyline of the given width (px).
    Line(RGBColor, u32),
    /// Filled dots of the given radius (px), unconnected.
    Points(RGBColor, u32),
    /// Crosses (x) of the given half-size (px): flagged entries such as unstable models.
    Crosses(RGBColor, u32),
}

/// One data series with its legend entry.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
}

impl Series {
    pub fn line(name: impl Into<String>, x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self {
            name: name.into(),
            x: x.to_vec(),
            y: y.to_vec(),
            style: Style::Line(color, 2),
        }
    }

    pub fn with_style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }
}

/// A vertical (`x = at`) or horizontal (`y = at`) reference line with its label.
#[derive(Debug, Clone)]
pub struct Reference {
    pub at: f64,
    pub label: String,
}

impl Reference {
    pub fn new(at: f64, label: impl Into<String>) -> Self {
        Self {
            at,
            label: label.into(),
        }
    }
}

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    /// A verdict or status line under the title ("closed loop unstable", "attenuation 25.9×").
    pub verdict: Option<String>,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub vertical: Vec<Reference>,
    pub horizontal: Vec<Reference>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            verdict: None,
            x,
            y,
            series: Vec::new(),
            vertical: Vec::new(),
            horizontal: Vec::new(),
        }
    }

    pub fn verdict(mut self, v: impl Into<String>) -> Self {
        self.verdict = Some(v.into());
        self
    }

    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    pub fn vertical(mut self, r: Reference) -> Self {
        self.vertical.push(r);
        self
    }

    pub fn horizontal(mut self, r: Reference) -> Self {
        self.horizontal.push(r);
        self
    }

    /// Data range of the mapped coordinates, padded by 4 % (a flat series gets ±1 around it);
    /// `None` when nothing is drawable.
    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let mut xr = Range::default();
        let mut yr = Range::default();
        for s in &self.series {
            for (&x, &y) in s.x.iter().zip(&s.y) {
                if let (Some(x), Some(y)) = (self.x.map(x), self.y.map(y)) {
                    xr.add(x);
                    yr.add(y);
                }
            }
        }
        // Reference lines do not widen the range: they are drawn where they fall inside it (a
        // paper value far outside the data would otherwise flatten the data to a line).
        Some((xr.padded()?, yr.padded()?))
    }
}

#[derive(Default)]
struct Range(Option<(f64, f64)>);

impl Range {
    fn add(&mut self, v: f64) {
        self.0 = Some(match self.0 {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }

    fn padded(&self) -> Option<(f64, f64)> {
        let (a, b) = self.0?;
        if b > a {
            let pad = 0.04 * (b - a);
            Some((a - pad, b + pad))
        } else {
            Some((a - 1.0, b + 1.0))
        }
    }
}

/// A figure: a title and panels stacked vertically.
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub panels: Vec<Panel>,
    /// Width and height of one panel (px).
    pub panel_size: (u32, u32),
}

impl Chart {
    pub fn new(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Self {
            title: title.into(),
            panels,
            panel_size: (820, 340),
        }
    }

    /// The chart as an SVG document.
    pub fn to_svg(&self) -> Result<String, String> {
        let (w, h) = self.panel_size;
        let rows = self.panels.len().max(1) as u32;
        let head = 36;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (w, head + rows * h)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            root.draw(&Text::new(
                self.title.clone(),
                (12, 10),
                ("sans-serif", 20).into_font(),
            ))
            .map_err(|e| e.to_string())?;
            let (_, body) = root.split_vertically(head);
            for (panel, area) in self
                .panels
                .iter()
                .zip(body.split_evenly((rows as usize, 1)))
            {
                draw_panel(panel, &area).map_err(|e| format!("panel '{}': {e}", panel.title))?;
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(svg)
    }
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw_panel(p: &Panel, area: &DrawingArea<SVGBackend, Shift>) -> DrawResult {
    let caption = match &p.verdict {
        Some(v) => format!("{} — {v}", p.title),
        None => p.title.clone(),
    };
    let Some(((x0, x1), (y0, y1))) = p.ranges() else {
        area.draw(&Text::new(
            format!("{caption}: no finite data to plot"),
            (60, 40),
            ("sans-serif", 15).into_font(),
        ))?;
        return Ok(());
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(84)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xa, ya) = (p.x.clone(), p.y.clone());
    chart
        .configure_mesh()
        .x_desc(p.x.label.as_str())
        .y_desc(p.y.label.as_str())
        .x_label_formatter(&|v| xa.tick_label(*v))
        .y_label_formatter(&|v| ya.tick_label(*v))
        .light_line_style(RGBColor(235, 235, 235))
        .label_style(("sans-serif", 12))
        .draw()?;

    for r in &p.vertical {
        if let Some(x) = p.x.map(r.at).filter(|x| (x0..=x1).contains(x)) {
            chart
                .draw_series(LineSeries::new(
                    [(x, y0), (x, y1)],
                    REFERENCE.stroke_width(1),
                ))?
                .label(r.label.clone())
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], REFERENCE));
            chart.draw_series(std::iter::once(Text::new(
                r.label.clone(),
                (x, y1),
                ("sans-serif", 12).into_font(),
            )))?;
        }
    }
    for r in &p.horizontal {
        if let Some(y) = p.y.map(r.at).filter(|y| (y0..=y1).contains(y)) {
            chart
                .draw_series(LineSeries::new(
                    [(x0, y), (x1, y)],
                    REFERENCE.stroke_width(1),
                ))?
                .label(r.label.clone())
                .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], REFERENCE));
        }
    }
    for s in &p.series {
        let pts: Vec<Option<(f64, f64)>> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| Some((p.x.map(x)?, p.y.map(y)?)))
                .collect();
        match s.style {
            Style::Line(color, width) => {
                let style = color.stroke_width(width);
                let mut first = true;
                for seg in pts.split(Option::is_none).filter(|seg| !seg.is_empty()) {
                    let drawn =
                        chart.draw_series(LineSeries::new(seg.iter().flatten().copied(), style))?;
                    if first {
                        drawn
                            .label(s.name.clone())
                            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], style));
                        first = false;
                    }
                }
            }
            Style::Points(color, r) => {
                chart
                    .draw_series(
                        pts.iter()
                            .flatten()
                            .map(|&c| Circle::new(c, r, color.filled())),
                    )?
                    .label(s.name.clone())
                    .legend(move |(x, y)| Circle::new((x + 8, y), r, color.filled()));
            }
            Style::Crosses(color, r) => {
                chart
                    .draw_series(
                        pts.iter()
                            .flatten()
                            .map(|&c| Cross::new(c, r, color.stroke_width(2))),
                    )?
                    .label(s.name.clone())
                    .legend(move |(x, y)| Cross::new((x + 8, y), r, color.stroke_width(2)));
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel() -> Panel {
        Panel::new("p", Axis::linear("t (s)"), Axis::log("J (m)"))
    }

    #[test]
    fn log_axis_drops_nonpositive_and_nonfinite_points() {
        let a = Axis::log("x");
        assert_eq!(a.map(100.0), Some(2.0));
        assert_eq!(a.map(0.0), None);
        assert_eq!(a.map(-1.0), None);
        assert_eq!(a.map(f64::NAN), None);
        assert_eq!(Axis::linear("x").map(f64::INFINITY), None);
    }

    #[test]
    fn ranges_ignore_undrawable_points_and_pad() {
        let p = panel().series(Series::line(
            "s",
            &[0.0, 1.0, 2.0, 3.0],
            &[1e-3, f64::NAN, 1e-1, -1.0],
            OPEN_LOOP,
        ));
        let ((x0, x1), (y0, y1)) = p.ranges().unwrap();
        // drawable points: (0, -3), (2, -1) in mapped coordinates; 4 % padding of each span
        assert!((x0 + 0.08).abs() < 1e-12 && (x1 - 2.08).abs() < 1e-12);
        assert!((y0 + 3.08).abs() < 1e-12 && (y1 + 0.92).abs() < 1e-12);
        assert!(panel().ranges().is_none());
    }

    #[test]
    fn tick_labels_have_no_binary_noise() {
        assert_eq!(Axis::linear("x").tick_label(0.1 + 0.2), "0.3");
        assert_eq!(Axis::log("x").tick_label(-3.0), "1.0e-3");
        assert_eq!(Axis::log("x").tick_label(-2.5), "3.2e-3");
    }

    #[test]
    fn svg_has_every_title_label_and_legend_entry() {
        let chart = Chart::new(
            "figure title",
            vec![panel()
                .verdict("unstable")
                .series(Series::line(
                    "open loop",
                    &[0.0, 1.0],
                    &[1.0, 2.0],
                    OPEN_LOOP,
                ))
                .vertical(Reference::new(0.5, "paper n = 5"))],
        );
        let svg = chart.to_svg().unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        for text in [
            "figure title",
            "p — unstable",
            "t (s)",
            "J (m)",
            "open loop",
            "paper n = 5",
        ] {
            assert!(svg.contains(text), "missing {text:?}");
        }
    }

    #[test]
    fn empty_panel_says_so_instead_of_failing() {
        let svg = Chart::new("t", vec![panel()]).to_svg().unwrap();
        assert!(svg.contains("no finite data to plot"));
    }
}
