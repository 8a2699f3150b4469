//! `aeroctl reproduce`: both paper cases end to end, every claim beside the measured value.
//!
//! Each case runs its stages (modes, identification, synthesis, the sampled-data simulations on
//! the nonlinear FEM — these in parallel) with the documented default options, plus the other
//! readings of the paper's ambiguities side by side. The outputs are `report.md` (the claims
//! table, the readings, the stage timings), `results.json` (`claims` with stable ids, each
//! stage's full result) and one CSV per figure of the paper.

pub mod claims;
pub mod envelope;
mod figure_data;
mod figures;
mod flutter;
mod harmonic;
pub mod robust;
mod simulations;

use crate::identification::IdentificationCache;
use crate::outcome::{attenuation, Outcome};
use crate::output::{OutputError, OutputSet};
use crate::Scenario;
use claims::{Claim, Verdict};
pub use figure_data::FigureData;
use serde::Serialize;
pub use simulations::SimulationCache;
use std::path::Path;
use std::time::Instant;

/// Actuator locations of the paper's robustness studies (§IV.A.4 and §IV.B.4 move the
/// actuator of the tip design to the same three places), m.
pub const ACTUATOR_LOCATIONS: [f64; 3] = [0.9, 0.7, 0.5];

/// Which paper case(s) to reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    Harmonic,
    Flutter,
    /// Beyond the paper: flutter control over λ ∈ [0, 750] ([`envelope`], issue 26).
    Envelope,
    /// The paper's two cases.
    All,
}

impl std::str::FromStr for Case {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "harmonic" => Ok(Case::Harmonic),
            "flutter" => Ok(Case::Flutter),
            "envelope" => Ok(Case::Envelope),
            "all" => Ok(Case::All),
            _ => Err(format!(
                "--case = {s} is not allowed: expected harmonic, flutter, envelope or all"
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
        let ratio = cl.and_then(|c| attenuation(ol, c));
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

/// One figure of the report: its CSV file's name and its typed data.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    pub file: String,
    #[serde(skip)]
    pub data: FigureData,
}

impl Figure {
    pub fn new(file: &str, data: FigureData) -> Self {
        Self {
            file: file.into(),
            data,
        }
    }

    /// The figure's CSV (the data `aeroctl.plot` reads).
    pub fn csv(&self) -> String {
        self.data.csv()
    }
}

/// What each stage of a case produced, typed (`stages` of `results.json`).
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Stages {
    Harmonic(Box<harmonic::HarmonicStages>),
    Flutter(Box<flutter::FlutterStages>),
    Envelope(Box<envelope::EnvelopeStages>),
}

/// A stage's result in `results.json`: the value, or `{"error": …}` when it failed.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum Fallible<T> {
    Done(T),
    Failed { error: String },
}

impl<T> From<Result<T, String>> for Fallible<T> {
    fn from(r: Result<T, String>) -> Self {
        match r {
            Ok(v) => Fallible::Done(v),
            Err(error) => Fallible::Failed { error },
        }
    }
}

/// `stages` as a JSON value: its object keys sorted at every level, as `results.json` has
/// always written them.
fn sorted_keys<S: serde::Serializer>(stages: &Stages, ser: S) -> Result<S::Ok, S::Error> {
    use serde::ser::Error;
    serde_json::to_value(stages)
        .map_err(S::Error::custom)?
        .serialize(ser)
}

/// Everything one case produced.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResults {
    pub case: String,
    pub scenario: Scenario,
    pub claims: Vec<Claim>,
    pub readings: Vec<Reading>,
    pub figures: Vec<Figure>,
    #[serde(serialize_with = "sorted_keys")]
    pub stages: Stages,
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
        stages: Stages,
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

/// Ratios (open over closed loop) beyond which the digits say nothing: a closed loop at the
/// round-off floor of the FEM gives 10¹⁵, which reads as a result when it is not one.
pub const RATIO_CAP: f64 = 1e6;

/// A ratio with `prec` decimals, or "> 10⁶" beyond [`RATIO_CAP`].
pub(crate) fn fmt_ratio(x: Option<f64>, prec: usize) -> String {
    match x {
        Some(v) if v.is_finite() && v > RATIO_CAP => "> 10⁶".into(),
        _ => fmt_opt(x, prec),
    }
}

/// A fraction (closed over open loop) with three significant digits, or "< 10⁻⁶" below
/// 1/[`RATIO_CAP`].
pub(crate) fn fmt_fraction(f: f64) -> String {
    if f.is_finite() && f < 1.0 / RATIO_CAP {
        "< 10⁻⁶".into()
    } else if f < 1e-2 {
        format!("{f:.2e}")
    } else {
        format!("{f:.3}")
    }
}

pub(crate) fn fmt_opt(x: Option<f64>, prec: usize) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.prec$}"),
        Some(v) => v.to_string(),
        None => "—".into(),
    }
}

/// What one reproduction runs once, whichever study asks: each identification experiment and
/// each closed- or open-loop simulation on the nonlinear FEM.
#[derive(Debug, Default)]
pub struct RunCache {
    pub identifications: IdentificationCache,
    pub simulations: SimulationCache,
}

/// Run the case(s); `overrides` apply to both scenarios. With both, the two cases run
/// concurrently (rayon: each case's parallel stages fill the cores the other's sequential
/// stages leave idle), and every identification experiment and every simulation runs once
/// ([`RunCache`]). The results are the same bits whatever the scheduling: every stage is
/// deterministic and reads only its own inputs.
pub fn reproduce(case: Case, overrides: &[String]) -> Result<Reproduction, crate::ScenarioError> {
    let start = Instant::now();
    let cache = RunCache::default();
    let timed_case = |run: fn(&[String], &RunCache) -> Result<CaseResults, _>| {
        let t = Instant::now();
        run(overrides, &cache).map(|mut r: CaseResults| {
            r.seconds = t.elapsed().as_secs_f64();
            r
        })
    };
    let cases = match case {
        Case::Harmonic => vec![timed_case(harmonic::run)?],
        Case::Flutter => vec![timed_case(flutter::run)?],
        Case::Envelope => vec![timed_case(|o, _| envelope::run(o))?],
        Case::All => {
            let (h, f) = rayon::join(|| timed_case(harmonic::run), || timed_case(flutter::run));
            vec![h?, f?]
        }
    };
    Ok(Reproduction {
        claims: cases.iter().flat_map(|c| c.claims.clone()).collect(),
        cases,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The work of a reproduction, from the studies' own plans (`harmonic::work`,
/// `flutter::work`): checked against the budget before anything runs.
pub fn estimate(
    harmonic: Option<&Scenario>,
    flutter: Option<&Scenario>,
) -> Result<crate::resources::Estimate, crate::ScenarioError> {
    let mut e = crate::resources::Estimate::default();
    if let Some(s) = harmonic {
        e.add(&harmonic::work(s)?, 1.0);
    }
    if let Some(s) = flutter {
        e.add(&flutter::work(s)?, 1.0);
    }
    Ok(e)
}

/// The summary at the top of the report: how many claims reproduced, each one that did not in
/// a line, and the best of the alternative readings.
fn summary_markdown(r: &Reproduction) -> String {
    let count = |v: Verdict| r.claims.iter().filter(|c| c.verdict == v).count();
    let mut s = String::from("## Summary\n\n");
    for c in &r.cases {
        if let Stages::Flutter(f) = &c.stages {
            if let Some(line) = f.paper_condition() {
                s.push_str(&line);
                s.push_str("\n\n");
            }
        }
    }
    s.push_str(&format!(
        "**{} of {} claims reproduced**, {} not reproduced, {} failed",
        count(Verdict::Reproduced),
        r.claims.len(),
        count(Verdict::NotReproduced),
        count(Verdict::Failed),
    ));
    let per_case: Vec<String> = r
        .cases
        .iter()
        .map(|c| {
            let ok = c
                .claims
                .iter()
                .filter(|k| k.verdict == Verdict::Reproduced)
                .count();
            format!("{}: {ok} of {}", c.case, c.claims.len())
        })
        .collect();
    s.push_str(&format!(" ({}).\n\n", per_case.join("; ")));
    let missed: Vec<&Claim> = r
        .claims
        .iter()
        .filter(|c| c.verdict != Verdict::Reproduced)
        .collect();
    if !missed.is_empty() {
        s.push_str("Not reproduced, one line each (paper → measured; the rule is in the claim's note):\n\n");
        for c in missed {
            s.push_str(&format!(
                "- `{}` — {}: {} → {}{}\n",
                c.id,
                c.description,
                or_dash(&c.paper_value),
                or_dash(&c.measured_value),
                if c.verdict == Verdict::Failed {
                    " (stage failed)"
                } else {
                    ""
                },
            ));
        }
        s.push('\n');
    }
    for c in &r.cases {
        if let Some(best) = c
            .readings
            .iter()
            .filter(|rd| rd.ratio.is_some())
            .max_by(|a, b| a.ratio.unwrap_or(0.0).total_cmp(&b.ratio.unwrap_or(0.0)))
        {
            s.push_str(&format!(
                "Largest open over closed loop among the readings of the {} case: **{}** — {} (OL {} m, CL {} m).\n\n",
                c.case,
                best.reading,
                fmt_ratio(best.ratio, 2),
                fmt_amplitude(best.open_loop_amplitude),
                fmt_amplitude(best.closed_loop_amplitude),
            ));
        }
    }
    s
}

fn or_dash(s: &str) -> &str {
    if s.is_empty() {
        "—"
    } else {
        s
    }
}

fn fmt_amplitude(a: Option<f64>) -> String {
    a.map_or("—".into(), |a| format!("{a:.4e}"))
}

/// Why `aeroctl sweep --grid actuator.location=…` and this report disagree about actuator
/// locations (they answer different questions).
const MOVED_VERSUS_REDESIGNED: &str = "**One design moved, or a design per location.** The \
     actuator-location claims above keep the controller designed for the tip actuator and move \
     the actuator (the paper's §IV.A.4 / §IV.B.4 robustness question). `aeroctl sweep --grid \
     actuator.location=…` answers another one: each of its cases runs the whole pipeline — \
     identification and synthesis at that location — so each location gets a controller \
     designed for its own plant, and the attenuations it reports are of those redesigned \
     loops. The two agree at the tip only. Moved, the tip design meets a plant whose mode-2 \
     input gain changes sign at the mode's node (x ≈ 0.78 L), which is why it can destabilize \
     the loop at 0.7 and 0.5 m while a redesign at those locations works.\n\n";

/// The claims table of one case.
fn claims_markdown(claims: &[Claim]) -> String {
    let mut s = String::from(
        "| id | claim | paper | measured | unit | verdict | note |\n|---|---|---|---|---|---|---|\n",
    );
    for c in claims {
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
    s
}

/// Every case's figures, rendered once for both the report and the files.
fn render(r: &Reproduction) -> Vec<Vec<figures::Rendered>> {
    r.cases.iter().map(figures::render_case).collect()
}

/// The report: summary, then per case its claims with the figures that carry them, the
/// readings of the paper's ambiguities, the figure data and the timings.
pub fn report_markdown(r: &Reproduction) -> String {
    report_with_figures(r, &render(r))
}

fn report_with_figures(r: &Reproduction, rendered: &[Vec<figures::Rendered>]) -> String {
    let mut s = String::from("# aeroctl reproduction report\n\n");
    s.push_str(
        "Paper: *Low-Order H2/H∞ Controller Design for Aeroelastic Vibration Suppression*. Every \
         number below comes from the documented options (README, scenario keys); none is tuned to \
         the paper. Verdict rules are in the notes; the paper's ambiguities and the reading of \
         each are in `DESIGN.md` at the root of the repository.\n\n",
    );
    s.push_str(&summary_markdown(r));
    for (c, rendered) in r.cases.iter().zip(rendered) {
        s.push_str(&format!("## {} case\n\n### Claims\n\n", c.case));
        s.push_str(&claims_markdown(&c.claims));
        s.push_str("\n### Figures\n\n");
        for f in rendered {
            let evidence: Vec<String> = f
                .claims
                .iter()
                .filter_map(|id| c.claims.iter().find(|k| &k.id == id))
                .map(|k| format!("`{}` {}", k.id, k.verdict.label()))
                .collect();
            s.push_str(&format!("![{}]({})\n\n*{}.*", f.caption, f.file, f.caption));
            if !evidence.is_empty() {
                s.push_str(&format!(" Evidence for: {}.", evidence.join(", ")));
            }
            s.push_str("\n\n");
        }
        if c.claims.iter().any(|k| k.id.contains(".actuator_")) {
            s.push_str(MOVED_VERSUS_REDESIGNED);
        }
    }
    if r.cases.iter().any(|c| !c.readings.is_empty()) {
        readings_markdown(r, &mut s);
    }
    s.push_str("\n## Figure data (CSV)\n\n");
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
    s.push_str(&format!(
        "- total: {:.1} s wall{}\n",
        r.seconds,
        if r.cases.len() > 1 {
            " (the cases run concurrently, so their stage times overlap and share the cores)"
        } else {
            ""
        }
    ));
    s
}

/// The table of the readings of the paper's ambiguities.
fn readings_markdown(r: &Reproduction, s: &mut String) {
    s.push_str("## Readings of the paper's ambiguities\n\n| case | reading | open-loop amplitude (m) | closed-loop amplitude (m) | OL/CL | note |\n|---|---|---|---|---|---|\n");
    for c in &r.cases {
        for rd in &c.readings {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                rd.case,
                rd.reading,
                fmt_amplitude(rd.open_loop_amplitude),
                fmt_amplitude(rd.closed_loop_amplitude),
                fmt_ratio(rd.ratio, 2),
                rd.note
            ));
        }
    }
}

/// Write `report.md`, `results.json`, the figure CSVs and their SVGs into `dir` as one set: all
/// of them appear together or none does (see [`OutputSet`]).
pub fn write(r: &Reproduction, dir: &Path) -> Result<(), OutputError> {
    let mut set = OutputSet::new(dir)?;
    let rendered = render(r);
    for (c, svgs) in r.cases.iter().zip(&rendered) {
        for f in &c.figures {
            set.add(&f.file, f.csv().as_bytes())?;
        }
        for f in svgs {
            set.add(&f.file, f.svg.as_bytes())?;
        }
    }
    let json = serde_json::to_string_pretty(r).expect("a reproduction serializes to JSON");
    set.add("results.json", json.as_bytes())?;
    set.add("report.md", report_with_figures(r, &rendered).as_bytes())?;
    set.commit().map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::resources::{Limits, DEFAULT_WORK_BUDGET_SECONDS};

    /// The defaults fit the default budget (else every user would need --yes), and the
    /// estimate follows the plans: a longer simulation record is more work,
    /// in proportion to the simulations the studies plan (harmonic: 20 + 14 robust runs; the
    /// simulation cache runs the 6 repeated loops among them once, so the estimate is an
    /// upper bound).
    #[test]
    fn the_estimate_follows_the_studies_plans() {
        let h = Scenario::load("harmonic", &[]).unwrap();
        let f = Scenario::load("flutter", &[]).unwrap();
        let e = estimate(Some(&h), Some(&f)).unwrap();
        assert!(e.seconds() < DEFAULT_WORK_BUDGET_SECONDS, "{}", e.seconds());
        let lim = Limits {
            memory_bytes: Some(1e9),
            seconds: Some(DEFAULT_WORK_BUDGET_SECONDS),
        };
        e.check(&lim).unwrap();
        let n = h.simulation.samples;
        let longer = h.edited(|s| s.simulation.samples = 2 * n).unwrap();
        let extra = estimate(Some(&longer), None).unwrap().seconds()
            - estimate(Some(&h), None).unwrap().seconds();
        let one = crate::resources::simulate(&longer, 0).seconds()
            - crate::resources::simulate(&h, 0).seconds();
        assert!(
            (extra / one - 34.0).abs() < 1e-9,
            "{extra} / {one}: the harmonic plan has 20 + 14 simulations"
        );
    }
}
