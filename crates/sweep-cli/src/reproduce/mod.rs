//! `aeroctl reproduce`: both paper cases end to end, every claim beside the measured value.
//!
//! Each case runs its stages (modes, identification, synthesis, the sampled-data simulations on
//! the nonlinear FEM — these in parallel) with the documented default options, plus the other
//! readings of the paper's ambiguities side by side. The outputs are `report.md` (the claims
//! table, the readings, the stage timings), `results.json` (`claims` with stable ids, each
//! stage's full result) and one CSV per figure of the paper.

pub mod claims;
mod flutter;
mod harmonic;
pub mod outcome;

use crate::output::{csv_columns, write_atomic};
use crate::Scenario;
use claims::Claim;
use outcome::Outcome;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Which paper case(s) to reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    Harmonic,
    Flutter,
    All,
}

impl std::str::FromStr for Case {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "harmonic" => Ok(Case::Harmonic),
            "flutter" => Ok(Case::Flutter),
            "all" => Ok(Case::All),
            _ => Err(format!(
                "--case = {s} is not allowed: expected harmonic, flutter or all"
            )),
        }
    }
}

/// A reading of an ambiguity: what open and closed loop give under it.
#[derive(Debug, Clone, Serialize)]
pub struct Reading {
    pub case: String,
    pub reading: String,
    pub open_loop_amplitude: Option<f64>,
    pub closed_loop_amplitude: Option<f64>,
    /// Open over closed amplitude.
    pub ratio: Option<f64>,
    pub note: String,
}

impl Reading {
    pub fn from_outcomes(case: &str, reading: &str, ol: &Outcome, cl: Option<&Outcome>) -> Self {
        let cla = cl.and_then(|c| c.amplitude);
        let ratio = match (ol.amplitude, cla, cl.map(|c| c.stable)) {
            (Some(a), Some(b), Some(true)) if b > 0.0 => Some(a / b),
            _ => None,
        };
        let note = match cl {
            None => "no controller (design failed)".into(),
            Some(c) if !c.stable => format!(
                "closed loop unstable{}",
                c.error
                    .as_ref()
                    .map(|e| format!(": {e}"))
                    .unwrap_or_default()
            ),
            Some(_) => String::new(),
        };
        Self {
            case: case.into(),
            reading: reading.into(),
            open_loop_amplitude: ol.amplitude,
            closed_loop_amplitude: cla,
            ratio,
            note,
        }
    }
}

/// The data behind one figure of the paper, as CSV.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    pub file: String,
    #[serde(skip)]
    pub csv: String,
}

impl Figure {
    fn rmse_vs_order(file: &str, sweep: &sysid::SweepResult) -> Self {
        let order: Vec<f64> = sweep.fits.iter().map(|f| f.order as f64).collect();
        let j: Vec<f64> = sweep.fits.iter().map(|f| f.one_step_rmse).collect();
        let val: Vec<f64> = sweep
            .fits
            .iter()
            .map(|f| {
                f.validation
                    .as_ref()
                    .and_then(|v| v.rmse)
                    .unwrap_or(f64::NAN)
            })
            .collect();
        let radius: Vec<f64> = sweep.fits.iter().map(|f| f.max_pole_radius).collect();
        let stable: Vec<f64> = sweep
            .fits
            .iter()
            .map(|f| f64::from(u8::from(f.stable)))
            .collect();
        Self {
            file: file.into(),
            csv: csv_columns(
                &[
                    "order",
                    "one_step_rmse_m",
                    "validation_rmse_m",
                    "max_pole_radius",
                    "stable",
                ],
                &[&order, &j, &val, &radius, &stable],
            ),
        }
    }

    /// Time series of several runs side by side (t from the first run).
    fn series(file: &str, runs: &[Option<&Outcome>], names: &[&str]) -> Self {
        let t: Vec<f64> = runs
            .iter()
            .flatten()
            .find_map(|o| o.series.as_ref().map(|s| s.t.clone()))
            .unwrap_or_default();
        let cols: Vec<Vec<f64>> = runs
            .iter()
            .map(|o| {
                let y = o
                    .and_then(|o| o.series.as_ref())
                    .map(|s| s.y.clone())
                    .unwrap_or_default();
                (0..t.len())
                    .map(|k| y.get(k).copied().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let mut header = vec!["t_s"];
        header.extend(names.iter().take(cols.len()));
        let mut columns: Vec<&[f64]> = vec![&t];
        columns.extend(cols.iter().map(Vec::as_slice));
        Self {
            file: file.into(),
            csv: csv_columns(&header, &columns),
        }
    }

    fn spectrum(file: &str, s: &sysid::Spectrum) -> Self {
        Self {
            file: file.into(),
            csv: csv_columns(
                &["frequency_hz", "amplitude_m"],
                &[&s.frequency_hz, &s.amplitude],
            ),
        }
    }

    /// |W_y|, |W_u| on 400 log-spaced frequencies up to Nyquist.
    fn weights_bode(file: &str, scenario: &Scenario) -> Self {
        let dt = scenario.sampling.dt;
        let nyq = std::f64::consts::PI / dt;
        let w: Vec<f64> = (0..400)
            .map(|i| nyq * 10f64.powf(-3.0 + 3.0 * i as f64 / 399.0))
            .collect();
        let t = lti::SampleTime::Discrete(dt);
        let mag = |wt: &hinf::weights::Weight| -> Vec<f64> {
            wt.to_ss(t)
                .ok()
                .and_then(|s| lti::bode(&s, &w).ok())
                .map(|b| b.magnitude[0][0].clone())
                .unwrap_or_else(|| vec![f64::NAN; w.len()])
        };
        let f: Vec<f64> = w.iter().map(|x| x / (2.0 * std::f64::consts::PI)).collect();
        let (wy, wu) = (mag(&scenario.synthesis.w_y), mag(&scenario.synthesis.w_u));
        Self {
            file: file.into(),
            csv: csv_columns(
                &["frequency_hz", "wy_magnitude", "wu_magnitude"],
                &[&f, &wy, &wu],
            ),
        }
    }

    /// Eigenvalues vs λ: the open-loop linear flutter analysis (`closed_loop = 0`, continuous
    /// eigenvalues) and, when given, the sampled closed loop of a controller (`closed_loop = 1`,
    /// the equivalents ln z / T_s of the closed-loop eigenvalues).
    fn flutter_trace(
        file: &str,
        f: &beam_fem::FlutterResult,
        closed: Option<&crate::closed_loop_flutter::ClosedLoopFlutter>,
    ) -> Self {
        let mut s = String::from("lambda,mode,real_rad_s,imag_rad_s,closed_loop\n");
        for p in &f.trace {
            for (i, (re, im)) in p.eigenvalues.iter().enumerate() {
                s.push_str(&format!("{},{i},{re:e},{im:e},0\n", p.lambda));
            }
        }
        for p in closed.map(|c| c.trace.as_slice()).unwrap_or_default() {
            for (i, (re, im)) in p.eigenvalues.iter().enumerate() {
                s.push_str(&format!("{},{i},{re:e},{im:e},1\n", p.lambda));
            }
        }
        Self {
            file: file.into(),
            csv: s,
        }
    }
}

/// Everything one case produced.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResults {
    pub case: String,
    pub scenario: Scenario,
    pub claims: Vec<Claim>,
    pub readings: Vec<Reading>,
    pub figures: Vec<Figure>,
    pub stages: serde_json::Map<String, serde_json::Value>,
    /// Wall-clock seconds per stage, in the order the stages ran.
    pub stage_seconds: Vec<StageTime>,
    pub seconds: f64,
}

/// Wall-clock time of one stage of a case.
#[derive(Debug, Clone, Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// Run `f` as stage `stage`, recording its wall-clock time in `times`.
pub(crate) fn timed<T>(times: &mut Vec<StageTime>, stage: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    times.push(StageTime {
        stage: stage.into(),
        seconds: t.elapsed().as_secs_f64(),
    });
    out
}

impl CaseResults {
    fn new(
        case: &str,
        scenario: Scenario,
        claims: Vec<Claim>,
        readings: Vec<Reading>,
        figures: Vec<Figure>,
        stages: serde_json::Map<String, serde_json::Value>,
    ) -> Self {
        Self {
            case: case.into(),
            scenario,
            claims,
            readings,
            figures,
            stages,
            stage_seconds: Vec::new(),
            seconds: 0.0,
        }
    }

    fn with_times(mut self, times: Vec<StageTime>) -> Self {
        self.stage_seconds = times;
        self
    }
}

/// The whole reproduction.
#[derive(Debug, Clone, Serialize)]
pub struct Reproduction {
    pub claims: Vec<Claim>,
    pub cases: Vec<CaseResults>,
    pub seconds: f64,
}

/// The case's overrides followed by a reading's extra ones.
fn with(base: &[String], extra: &[String]) -> Vec<String> {
    base.iter().chain(extra).cloned().collect()
}

pub(crate) fn fmt_opt(x: Option<f64>, prec: usize) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.prec$}"),
        Some(v) => v.to_string(),
        None => "—".into(),
    }
}

type CaseRunner = fn(&[String]) -> Result<CaseResults, crate::ScenarioError>;

/// Run the case(s); `overrides` apply to both scenarios.
pub fn reproduce(case: Case, overrides: &[String]) -> Result<Reproduction, crate::ScenarioError> {
    let start = Instant::now();
    let mut cases = Vec::new();
    let runs: &[CaseRunner] = match case {
        Case::Harmonic => &[harmonic::run],
        Case::Flutter => &[flutter::run],
        Case::All => &[harmonic::run, flutter::run],
    };
    for run in runs {
        let t = Instant::now();
        let mut r = run(overrides)?;
        r.seconds = t.elapsed().as_secs_f64();
        cases.push(r);
    }
    Ok(Reproduction {
        claims: cases.iter().flat_map(|c| c.claims.clone()).collect(),
        cases,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The claims table and readings as Markdown.
pub fn report_markdown(r: &Reproduction) -> String {
    let mut s = String::from("# aeroctl reproduction report\n\n");
    s.push_str(
        "Paper: *Low-Order H2/H∞ Controller Design for Aeroelastic Vibration Suppression*. Every \
         number below comes from the documented options (README, scenario keys); none is tuned to \
         the paper. Verdict rules are in the notes.\n\n",
    );
    s.push_str("## Claims\n\n| id | claim | paper | measured | unit | verdict | note |\n|---|---|---|---|---|---|---|\n");
    for c in &r.claims {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | **{}** | {} |\n",
            c.id,
            c.description,
            c.paper_value,
            c.measured_value,
            c.unit,
            c.verdict.label(),
            c.note.replace('|', "/")
        ));
    }
    s.push_str("\n## Readings of the paper's ambiguities\n\n| case | reading | open-loop amplitude (m) | closed-loop amplitude (m) | OL/CL | note |\n|---|---|---|---|---|---|\n");
    for c in &r.cases {
        for rd in &c.readings {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                rd.case,
                rd.reading,
                rd.open_loop_amplitude
                    .map_or("—".into(), |a| format!("{a:.4e}")),
                rd.closed_loop_amplitude
                    .map_or("—".into(), |a| format!("{a:.4e}")),
                fmt_opt(rd.ratio, 2),
                rd.note
            ));
        }
    }
    s.push_str("\n## Figures (CSV)\n\n");
    for c in &r.cases {
        for f in &c.figures {
            s.push_str(&format!("- `{}`\n", f.file));
        }
    }
    s.push_str("\n## Timing\n\n");
    for c in &r.cases {
        let stages: Vec<String> = c
            .stage_seconds
            .iter()
            .map(|t| format!("{} {:.2} s", t.stage, t.seconds))
            .collect();
        s.push_str(&format!(
            "- {}: {:.1} s ({})\n",
            c.case,
            c.seconds,
            stages.join(", ")
        ));
    }
    s.push_str(&format!("- total: {:.1} s\n", r.seconds));
    s
}

/// Write `report.md`, `results.json` and the figure CSVs into `dir` (each atomically).
pub fn write(r: &Reproduction, dir: &Path) -> std::io::Result<()> {
    for c in &r.cases {
        for f in &c.figures {
            write_atomic(&dir.join(&f.file), f.csv.as_bytes())?;
        }
    }
    let json = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("results.json"), json.as_bytes())?;
    write_atomic(&dir.join("report.md"), report_markdown(r).as_bytes())
}
