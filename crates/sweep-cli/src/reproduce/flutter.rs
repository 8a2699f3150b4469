//! Paper §IV.B: flutter induced by piston-theory aerodynamics, end to end.

use super::claims::{approx, Claim, Verdict};
use super::simulations::{Job, Simulations};
use super::RunCache;
use super::ACTUATOR_LOCATIONS;
use super::{
    figure_data, fmt_opt, timed, CaseResults, Fallible, Figure, FigureData, Reading, StageTime,
    Stages,
};
use crate::closed_loop_flutter::{closed_loop_flutter, ClosedLoopFlutter};
use crate::config::Experiment;
use crate::design::{design, design_linearized, DesignReport};
use crate::identification::{distinct_experiments, IdentificationReport};
use crate::linearized::LinearizedModel;
use crate::outcome::{fraction, Outcome};
use crate::resources::{self, Estimate};
use crate::structural::{suppression, Suppression};
use crate::{Scenario, ScenarioError};
use hinf::weights::Weight;
use serde::Serialize;
use std::fmt;

/// "Effectively suppressed" (§IV.B.3): the closed-loop limit-cycle amplitude is at most this
/// fraction of the open-loop one.
pub const SUPPRESSED_FRACTION: f64 = 0.1;
/// "Continues to provide attenuation" (§IV.B.4): closed loop below half the open loop.
pub const ATTENUATES_FRACTION: f64 = 0.5;

/// The simulations of the case and of each alternative reading.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    OpenLoop,
    ClosedLoop,
    /// The design on the ZOH-linearized FEM (issue #15), at the tip.
    ModelBased,
    /// The design from closed-loop identification (issue #15), at the tip.
    ClosedLoopIdentified,
    /// The tip design with the actuator moved to `location` (m).
    ActuatorMoved {
        location: f64,
    },
    /// Open loop under the dimensional reading of Table 2 (p∞ = 1.88 Pa).
    DimensionalOpenLoop,
}

/// The label of the run in `results.json`.
impl fmt::Display for Run {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Run::OpenLoop => write!(f, "open loop"),
            Run::ClosedLoop => write!(f, "closed loop"),
            Run::ModelBased => write!(f, "closed loop, model-based"),
            Run::ClosedLoopIdentified => write!(f, "closed loop, closed-loop identification"),
            Run::ActuatorMoved { location } => write!(f, "actuator {location}"),
            Run::DimensionalOpenLoop => write!(f, "open loop, p_inf = 1.88 Pa"),
        }
    }
}

/// The simulations of one design, planned: open loop, closed loop at the tip and, for each
/// scenario of `moved`, the actuator moved there with the same controller (`true`: closed
/// with the design's controller).
fn design_plan(s: &Scenario, moved: &[(f64, Scenario)]) -> Vec<(Run, Scenario, bool)> {
    let mut plan = vec![
        (Run::OpenLoop, s.clone(), false),
        (Run::ClosedLoop, s.clone(), true),
    ];
    for (location, m) in moved {
        let run = Run::ActuatorMoved {
            location: *location,
        };
        plan.push((run, m.clone(), true));
    }
    plan
}

/// The jobs of [`design_plan`] with the design `d` (open loop only when it failed).
fn design_jobs(
    s: &Scenario,
    d: Result<&DesignReport, &String>,
    moved: &[(f64, Scenario)],
) -> Vec<Job<Run>> {
    design_plan(s, moved)
        .into_iter()
        .filter_map(|(run, s, closed)| match (closed, d) {
            (false, _) => Some(Job::new(run, s, None)),
            (true, Ok(d)) => Some(Job::new(run, s, Some(d.controller.clone()))),
            (true, Err(_)) => None,
        })
        .collect()
}

/// The scenarios of the §IV.B.4 study: `s` with the actuator at each of [`ACTUATOR_LOCATIONS`].
fn moved_actuators(s: &Scenario) -> Result<Vec<(f64, Scenario)>, ScenarioError> {
    ACTUATOR_LOCATIONS
        .iter()
        .map(|&x| s.edited(|s| s.actuator.location = x).map(|m| (x, m)))
        .collect()
}

/// The paper's ARX order (§IV.B.1) and dominant frequency (§IV.B, the FFT figure) of the case.
const PAPER_ORDER: usize = 12;
const PAPER_DOMINANT_HZ: f64 = 70.0;

/// Dowell's λ on the grid of the linear flutter analysis and of the closed-loop one.
fn flutter_grid() -> Vec<f64> {
    (0..=80).map(|i| 10.0 * i as f64).collect()
}

/// Everything the case computed after the default reading's identification.
#[derive(Debug, Clone)]
struct Pipeline {
    id: IdentificationReport,
    design: Result<DesignReport, String>,
    /// Past the paper (issue #15): the design on the reduced linearized FEM.
    model_based: Result<(LinearizedModel, DesignReport), String>,
    /// Past the paper (issue #15): the design from closed-loop identification.
    cl_id: Result<(IdentificationReport, DesignReport), String>,
    /// The closed-loop flutter analysis of the model-based design (`None`: no such design).
    cl_flutter: Option<Result<ClosedLoopFlutter, String>>,
    sims: Simulations<Run>,
}

/// Everything the case computed (the compute step; [`study_claims`] judges it, [`run`]
/// renders it).
#[derive(Debug, Clone)]
struct FlutterStudy {
    scenario: Scenario,
    /// Linear flutter boundary: context for the λ reading (not a claim of the paper).
    open_trace: Result<beam_fem::FlutterResult, String>,
    flow: Option<beam_fem::FlowParameters>,
    alternatives: Vec<AlternativeReading>,
    /// `Err`: the default reading's identification failed, and nothing after it ran.
    pipeline: Result<Pipeline, String>,
    times: Vec<StageTime>,
}

/// The stages of the flutter case in `results.json` (a key is absent when its stage did not
/// run).
#[derive(Debug, Clone, Serialize)]
pub struct FlutterStages {
    linear_flutter: Fallible<beam_fem::FlutterResult>,
    flow: Option<beam_fem::FlowParameters>,
    alternative_readings: Vec<AlternativeReading>,
    #[serde(skip_serializing_if = "Option::is_none")]
    identification: Option<IdentificationReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    design: Option<Fallible<DesignReport>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    model_based: Option<Fallible<ModelBasedStage>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    closed_loop_identification: Option<Fallible<ClosedLoopIdentificationStage>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    simulations: Option<Vec<Outcome>>,
}

/// The model-based design in `results.json`.
#[derive(Debug, Clone, Serialize)]
struct ModelBasedStage {
    reduction: LinearizedModel,
    design: DesignReport,
    suppression: Option<Suppression>,
    closed_loop_flutter: Option<Fallible<ClosedLoopSummary>>,
}

/// The design from closed-loop identification in `results.json`.
#[derive(Debug, Clone, Serialize)]
struct ClosedLoopIdentificationStage {
    overrides: [&'static str; 3],
    selection: sysid::Selection,
    unstable_poles: Vec<(f64, f64)>,
    design: DesignReport,
    suppression: Option<Suppression>,
}

/// The simulations of the default reading: its design's (tip and moved actuators), the two
/// designs past the paper, and the dimensional reading of Table 2 in open loop.
fn simulation_jobs(
    scenario: &Scenario,
    design: Result<&DesignReport, &String>,
    past_the_paper: [(Run, Option<&DesignReport>); 2],
    flow: Option<&beam_fem::FlowParameters>,
) -> Result<Vec<Job<Run>>, ScenarioError> {
    let moved = match design {
        Ok(_) => moved_actuators(scenario)?,
        Err(_) => Vec::new(),
    };
    let mut jobs = design_jobs(scenario, design, &moved);
    for (run, design) in past_the_paper {
        if let Some(d) = design {
            jobs.push(Job::new(run, scenario.clone(), Some(d.controller.clone())));
        }
    }
    if let Some(s) = dimensional(scenario, flow)? {
        jobs.push(Job::new(Run::DimensionalOpenLoop, s, None));
    }
    Ok(jobs)
}

/// The dimensional reading of Table 2: p∞ = 1.88 Pa with a∞ from the (λ, μ) reading.
fn dimensional(
    scenario: &Scenario,
    flow: Option<&beam_fem::FlowParameters>,
) -> Result<Option<Scenario>, ScenarioError> {
    let Some(a_inf) = flow.map(|f| f.a_inf) else {
        return Ok(None);
    };
    scenario
        .edited(|s| {
            let a = &mut s.aero;
            (a.lambda, a.mu) = (None, None);
            (a.p_inf, a.a_inf) = (Some(1.88), Some(a_inf));
        })
        .map(Some)
}

/// Points of the closed-loop flutter analysis: the grid, the design λ and 30 bisection steps
/// on each of four edges ([`closed_loop_flutter`]).
const CLOSED_LOOP_FLUTTER_POINTS: usize = 81 + 1 + 4 * 30;

/// The work of the case, from its plan: the linear and the closed-loop flutter analyses, the
/// distinct identification experiments (the default reading, the alternatives, the
/// closed-loop identification), their designs with the model-based one, and every simulation.
pub fn work(scenario: &Scenario) -> Result<Estimate, ScenarioError> {
    let mut e = Estimate::default();
    e.add(&resources::flutter(scenario, flutter_grid().len()), 1.0);
    e.add(
        &resources::flutter(scenario, CLOSED_LOOP_FLUTTER_POINTS),
        1.0,
    );
    let cl_id = closed_loop_identification(scenario)?;
    let mut experiments = vec![scenario.clone(), cl_id.clone()];
    let mut sims = design_plan(scenario, &moved_actuators(scenario)?);
    sims.push((Run::ModelBased, scenario.clone(), true));
    sims.push((Run::ClosedLoopIdentified, scenario.clone(), true));
    let flow = beam_fem::flow_parameters(&scenario.aero, &scenario.beam).ok();
    if let Some(s) = dimensional(scenario, flow.as_ref())? {
        sims.push((Run::DimensionalOpenLoop, s, false));
    }
    for a in alternatives(scenario) {
        let s = a.scenario(scenario)?;
        let moved = if a.actuator_study {
            moved_actuators(&s)?
        } else {
            Vec::new()
        };
        sims.extend(design_plan(&s, &moved));
        experiments.push(s);
    }
    for s in distinct_experiments(&experiments) {
        e.add(&resources::identify(s), 1.0);
        e.add(&resources::design(s), 1.0);
    }
    // the model-based design, and the one in the closed-loop experiment's controller
    e.add(&resources::design(scenario), 2.0);
    for (_, s, _) in &sims {
        e.add(&resources::simulate(s, 0), 1.0);
    }
    Ok(e)
}

/// Compute: the linear flutter boundary, the default reading's identification concurrently
/// with the alternative readings end to end, the designs and the simulations.
fn study(scenario: Scenario, cache: &RunCache) -> Result<FlutterStudy, ScenarioError> {
    let mut times = Vec::new();
    let lambdas = flutter_grid();
    let open_trace = timed(&mut times, "linear flutter analysis", || {
        beam_fem::flutter_analysis(&scenario.model(), &lambdas)
    })
    .map_err(|e| e.to_string());
    let flow = beam_fem::flow_parameters(&scenario.aero, &scenario.beam).ok();
    // The default reading's identification and the other readings of §IV.B (each end to
    // end: identification, synthesis, open and closed loop) run concurrently.
    let (id, alternatives) = timed(
        &mut times,
        "identification, concurrently with the alternative readings end to end",
        || {
            rayon::join(
                || cache.identifications.identify(&scenario),
                || alternative_readings(&scenario, cache),
            )
        },
    );
    let alternatives = alternatives?;
    let id = match id {
        Ok(id) => id,
        Err(e) => {
            return Ok(FlutterStudy {
                scenario,
                open_trace,
                flow,
                alternatives,
                pipeline: Err(e),
                times,
            })
        }
    };
    let d = timed(&mut times, "synthesis", || {
        design(&scenario, &id).map_err(|e| e.to_string())
    });
    // Past the paper (issue #15): the model-based design and the design from closed-loop
    // identification, at the default reading λ = 600.
    let model_based = timed(
        &mut times,
        "model-based design (ZOH linearized FEM, balanced truncation, synthesis)",
        || design_linearized(&scenario).map_err(|e| e.to_string()),
    );
    let cl_id_scenario = closed_loop_identification(&scenario)?;
    // The closed-loop flutter analysis of the model-based design reads neither the closed-loop
    // identification nor the simulations: it runs concurrently with them.
    let (mut loop_times, mut flutter_times) = (Vec::new(), Vec::new());
    let (identified_and_simulated, cl_flutter) = rayon::join(
        || -> Result<_, ScenarioError> {
            let cl_id = timed(
                &mut loop_times,
                "closed-loop identification (controller from the linearized model) and synthesis",
                || {
                    cache
                        .identifications
                        .identify(&cl_id_scenario)
                        .and_then(|id| {
                            design(&cl_id_scenario, &id)
                                .map(|d| ((*id).clone(), d))
                                .map_err(|e| e.to_string())
                        })
                },
            );
            let jobs = simulation_jobs(
                &scenario,
                d.as_ref(),
                [
                    (Run::ModelBased, model_based.as_ref().ok().map(|(_, d)| d)),
                    (
                        Run::ClosedLoopIdentified,
                        cl_id.as_ref().ok().map(|(_, d)| d),
                    ),
                ],
                flow.as_ref(),
            )?;
            let sims = timed(
                &mut loop_times,
                &format!("{} simulations in parallel", jobs.len()),
                || Simulations::run(jobs, &cache.simulations),
            );
            Ok((cl_id, sims))
        },
        || {
            model_based.as_ref().ok().map(|(_, d)| {
                timed(
                    &mut flutter_times,
                    "closed-loop flutter analysis of the model-based design (concurrently with \
                     the closed-loop identification and the simulations)",
                    || {
                        closed_loop_flutter(&scenario, &d.controller, &lambdas)
                            .map_err(|e| e.to_string())
                    },
                )
            })
        },
    );
    let (cl_id, sims) = identified_and_simulated?;
    // In the order the stages start: identification, flutter analysis, simulations.
    let mut loop_times = loop_times.into_iter();
    times.extend(loop_times.next());
    times.extend(flutter_times);
    times.extend(loop_times);
    Ok(FlutterStudy {
        scenario,
        open_trace,
        flow,
        alternatives,
        pipeline: Ok(Pipeline {
            id: (*id).clone(),
            design: d,
            model_based,
            cl_id,
            cl_flutter,
            sims,
        }),
        times,
    })
}

/// Judge: every claim `flutter.*`.
fn study_claims(st: &FlutterStudy) -> Vec<Claim> {
    let p = match &st.pipeline {
        Ok(p) => p,
        Err(e) => {
            let failed = [
                ("flutter.dominant_frequency", "dominant frequency"),
                ("flutter.selected_order", "selected order"),
                ("flutter.suppression", "suppression"),
            ];
            return Claim::failed_each(&failed, e).collect();
        }
    };
    let alternatives = &st.alternatives;
    let mut claims = identification_claims(&p.id, alternatives).to_vec();
    let ol = p.sims.get(&Run::OpenLoop).expect("open loop job");
    let cl = p.sims.get(&Run::ClosedLoop);
    claims.push(suppression_claim(ol, cl, &p.design, alternatives));
    let tip = cl.and_then(|c| fraction(ol, c));
    for x in ACTUATOR_LOCATIONS {
        claims.push(actuator_claim(
            x,
            p.sims.get(&Run::ActuatorMoved { location: x }),
            ol,
            tip,
            alternatives,
        ));
    }
    claims
}

fn identification_claims(
    id: &IdentificationReport,
    alternatives: &[AlternativeReading],
) -> [Claim; 2] {
    [
        Claim::new(
            "flutter.dominant_frequency",
            "dominant frequency of the tip response under aero load + random input (FFT)",
            format!("≈ {PAPER_DOMINANT_HZ}"),
            fmt_opt(id.dominant_frequency_hz, 2),
            "Hz",
            Verdict::from_bool(
                id.dominant_frequency_hz
                    .is_some_and(|f| approx(f, PAPER_DOMINANT_HZ)),
            ),
            format!(
                "the λ = 600 reading of Table 2 is far past the linear boundary, whose flutter \
                 frequency at onset is in the flutter eigenvalue trace; other readings: {}",
                per_reading(alternatives, |a| format!(
                    "{} Hz",
                    fmt_opt(a.dominant_frequency_hz, 2)
                ))
            ),
        ),
        super::claims::selected_order(
            "flutter",
            PAPER_ORDER,
            id,
            &format!(
                "other readings: {}",
                per_reading(alternatives, |a| a
                    .selected_order
                    .map_or("—".to_string(), |n| format!("n = {n}")))
            ),
        ),
    ]
}

/// §IV.B.3: the default reading's design suppresses the limit cycle.
fn suppression_claim(
    ol: &Outcome,
    cl: Option<&Outcome>,
    design: &Result<DesignReport, String>,
    alternatives: &[AlternativeReading],
) -> Claim {
    let Some(cl) = cl else {
        return Claim::failed(
            "flutter.suppression",
            "suppression",
            "effectively suppressed",
            "mm",
            design
                .as_ref()
                .err()
                .map(String::as_str)
                .unwrap_or("no design"),
        );
    };
    let suppressing: Vec<&str> = alternatives
        .iter()
        .filter(|a| a.suppressed())
        .map(|a| a.label.as_str())
        .collect();
    let f = fraction(ol, cl);
    Claim::new(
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
            "rule: closed-loop half peak-to-peak <= {:.0} % of the open loop's; \
             readings that suppress it: {}",
            100.0 * SUPPRESSED_FRACTION,
            if suppressing.is_empty() {
                "none".to_string()
            } else {
                suppressing.join("; ")
            }
        ),
    )
}

/// §IV.B.4 at actuator location `x`: the tip design's closed loop there (`moved`), against
/// the tip's CL/OL `tip`, with the alternative readings' in the note.
fn actuator_claim(
    x: f64,
    moved: Option<&Outcome>,
    ol: &Outcome,
    tip: Option<f64>,
    alternatives: &[AlternativeReading],
) -> Claim {
    let id = format!("flutter.actuator_{x}");
    let desc = format!("controller designed for the tip, actuator moved to x_c = {x} m");
    let Some(o) = moved else {
        return Claim::failed(&id, &desc, "", "", "no closed-loop design");
    };
    let elsewhere = per_reading(alternatives, |a| {
        match a.actuator_fractions.iter().find(|(at, _)| *at == x) {
            Some((_, f)) => format!(
                "CL/OL {} ({})",
                fmt_opt(*f, 3),
                if actuator_claim_holds(x, *f, a.tip_fraction()) {
                    "holds"
                } else {
                    "does not hold"
                }
            ),
            None => "not run".into(),
        }
    });
    let f = fraction(ol, o);
    Claim::new(
        &id,
        &desc,
        if x >= 0.7 { "attenuates" } else { "degraded" },
        match f {
            Some(f) => format!("CL/OL amplitude {f:.3}"),
            None => "unstable or failed".into(),
        },
        "",
        Verdict::from_bool(actuator_claim_holds(x, f, tip)),
        format!(
            "rule: attenuates = stable with CL/OL <= {ATTENUATES_FRACTION}; degraded = CL/OL above the tip actuator's ({}); other readings: {elsewhere}",
            fmt_opt(tip, 3)
        ),
    )
}

/// The readings of the paper's ambiguities: the dimensional reading, the default, the two
/// designs past the paper, then every alternative.
fn readings(st: &FlutterStudy, p: &Pipeline) -> Vec<Reading> {
    let ol = p.sims.get(&Run::OpenLoop).expect("open loop job");
    let dimensional = p.sims.get(&Run::DimensionalOpenLoop);
    let mut readings = vec![
        Reading {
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
        },
        Reading::from_outcomes(
            "flutter",
            "lambda = 600, mu = 0.1 (default)",
            ol,
            p.sims.get(&Run::ClosedLoop),
        ),
    ];
    let mut mb_reading = past_the_paper_reading(
        "λ = 600 (Dowell), model-based [identification.method=linearized]",
        ol,
        p.sims.get(&Run::ModelBased),
        p.model_based.as_ref().map(|(_, d)| d),
    );
    if let Some(Ok(c)) = &p.cl_flutter {
        let opt = |x: Option<f64>| x.map_or("beyond the grid".to_string(), |v| format!("{v:.2}"));
        mb_reading.note.push_str(&format!(
            "; closed-loop flutter boundary: stable for λ in ({}, {}), disk margins at λ = 600 \
             {:.2} dB / {:.1}° (robust flutter speed needs 6 dB / 45°)",
            opt(c.critical_lambda_below),
            opt(c.critical_lambda_above),
            c.at_design.gain_margin_db,
            c.at_design.phase_margin_deg
        ));
    }
    readings.push(mb_reading);
    readings.push(past_the_paper_reading(
        &format!(
            "λ = 600 (Dowell), closed-loop identification [{}]",
            CLOSED_LOOP_IDENTIFICATION.join(" ")
        ),
        ol,
        p.sims.get(&Run::ClosedLoopIdentified),
        p.cl_id.as_ref().map(|(_, d)| d),
    ));
    readings.extend(st.alternatives.iter().map(AlternativeReading::reading));
    readings
}

/// The figures of the case, in the report's order.
fn figures(st: &FlutterStudy, p: &Pipeline) -> Vec<Figure> {
    let find = |run: Run| p.sims.get(&run);
    let ol = find(Run::OpenLoop).expect("open loop job");
    let mut figures = vec![
        Figure::new(
            "flutter_rmse_vs_order.csv",
            FigureData::rmse_vs_order(&p.id.sweep, p.id.selection.order, PAPER_ORDER),
        ),
        Figure::new(
            "flutter_fft.csv",
            FigureData::Spectrum {
                frequency_hz: p.id.output_spectrum.frequency_hz.clone(),
                amplitude: p.id.output_spectrum.amplitude.clone(),
                dominant_hz: p.id.dominant_frequency_hz,
                paper_hz: PAPER_DOMINANT_HZ,
            },
        ),
    ];
    if let Ok(f) = &st.open_trace {
        let closed = match &p.cl_flutter {
            Some(Ok(c)) => Some(c),
            _ => None,
        };
        figures.push(Figure::new(
            "flutter_eigenvalue_trace.csv",
            FigureData::eigenvalue_trace(f, closed, st.scenario.aero.lambda),
        ));
    }
    figures.push(Figure::new(
        "flutter_ol_cl.csv",
        FigureData::open_vs_closed(ol, find(Run::ClosedLoop)),
    ));
    let (t, mut ys) = figure_data::aligned(&[
        Some(ol),
        find(Run::ModelBased),
        find(Run::ClosedLoopIdentified),
    ]);
    let closed_loop_identification = ys.pop().unwrap_or_default();
    let model_based = ys.pop().unwrap_or_default();
    let open_loop = ys.pop().unwrap_or_default();
    figures.push(Figure::new(
        "flutter_suppression.csv",
        FigureData::Suppression {
            t,
            open_loop,
            model_based,
            closed_loop_identification,
        },
    ));
    figures.push(readings_figure(&st.alternatives));
    let moved: Vec<(f64, &Outcome)> = ACTUATOR_LOCATIONS
        .iter()
        .filter_map(|&x| Some((x, find(Run::ActuatorMoved { location: x })?)))
        .collect();
    figures.push(Figure::new(
        "flutter_actuator_locations.csv",
        FigureData::actuator_locations(&moved),
    ));
    figures.push(Figure::new(
        "flutter_weights_bode.csv",
        FigureData::weights_bode(&st.scenario, None),
    ));
    figures
}

/// Suppression of the limit cycle by the closed loop `cl` (`None`: no run or no limit cycle).
fn suppression_of(ol: &Outcome, cl: Option<&Outcome>) -> Option<Suppression> {
    match (ol.amplitude, cl.and_then(|c| c.series.as_ref())) {
        (Some(a), Some(series)) if a > 0.0 => Some(suppression(a, series)),
        _ => None,
    }
}

impl FlutterStages {
    /// The result at the paper's own condition (Dowell's λ = 600, Table 2 as printed), for
    /// the report's first line: whether the model-based design suppresses the limit cycle.
    pub fn paper_condition(&self) -> Option<String> {
        let Some(Fallible::Done(mb)) = &self.model_based else {
            return None;
        };
        let d = &mb.design;
        let s = mb.suppression.as_ref()?;
        Some(format!(
            "**At the paper's own condition (flutter case, Dowell's λ = 600):** the model-based \
             design (ZOH-linearized FEM reduced to order {}, controller order {}) {} the limit \
             cycle of {:.3} mm: over the last half of the record the tip stays within {:.2e} % \
             of it (peak {:.3} % at any time, peak force {:.3e} N).",
            d.model_order,
            d.controller_order,
            if s.suppressed {
                "suppresses"
            } else {
                "does not suppress"
            },
            1e3 * s.limit_cycle_amplitude,
            100.0 * s.last_half_ratio,
            100.0 * s.peak_ratio,
            s.peak_force,
        ))
    }
}

impl FlutterStudy {
    /// The typed `stages` of `results.json`.
    fn into_stages(self) -> FlutterStages {
        let mut stages = FlutterStages {
            linear_flutter: self.open_trace.into(),
            flow: self.flow,
            alternative_readings: self.alternatives,
            identification: None,
            design: None,
            model_based: None,
            closed_loop_identification: None,
            simulations: None,
        };
        let Ok(p) = self.pipeline else {
            return stages;
        };
        let ol = p.sims.get(&Run::OpenLoop).expect("open loop job");
        let mb_suppression = suppression_of(ol, p.sims.get(&Run::ModelBased));
        let clid_suppression = suppression_of(ol, p.sims.get(&Run::ClosedLoopIdentified));
        let cl_flutter = p
            .cl_flutter
            .map(|c| c.map(|c| ClosedLoopSummary::from(&c)).into());
        stages.identification = Some(p.id);
        stages.design = Some(p.design.into());
        stages.model_based = Some(
            p.model_based
                .map(|(reduction, design)| ModelBasedStage {
                    reduction,
                    design,
                    suppression: mb_suppression,
                    closed_loop_flutter: cl_flutter,
                })
                .into(),
        );
        stages.closed_loop_identification = Some(
            p.cl_id
                .map(|(id, d)| ClosedLoopIdentificationStage {
                    overrides: CLOSED_LOOP_IDENTIFICATION,
                    selection: id.selection,
                    unstable_poles: d.limits.unstable_poles.clone(),
                    design: d,
                    suppression: clid_suppression,
                })
                .into(),
        );
        stages.simulations = Some(p.sims.into_outcomes());
        stages
    }
}

/// The flutter case: compute, judge, render.
pub fn run(overrides: &[String], cache: &RunCache) -> Result<CaseResults, ScenarioError> {
    let st = study(Scenario::load("flutter", overrides)?, cache)?;
    let claims = study_claims(&st);
    let (readings, figures) = match &st.pipeline {
        Ok(p) => (readings(&st, p), figures(&st, p)),
        Err(_) => (Vec::new(), Vec::new()),
    };
    let (scenario, times) = (st.scenario.clone(), st.times.clone());
    let stages = Stages::Flutter(Box::new(st.into_stages()));
    Ok(CaseResults::new("flutter", scenario, claims, readings, figures, stages).with_times(times))
}

/// §IV.B.4 at actuator location `x` given CL/OL there (`None`: unstable or failed) and at the
/// tip: up to 0.7 m the controller "continues to provide attenuation" (stable, CL/OL ≤
/// [`ATTENUATES_FRACTION`]); below, "its performance begins to degrade" (worse than at the tip).
fn actuator_claim_holds(x: f64, f: Option<f64>, tip: Option<f64>) -> bool {
    if x >= 0.7 {
        f.is_some_and(|f| f <= ATTENUATES_FRACTION)
    } else {
        match (f, tip) {
            (Some(f), Some(t)) => f > t,
            (None, _) => true,
            _ => false,
        }
    }
}

/// `flutter_readings_ol_cl.csv`: open and closed loop of every alternative reading, the data
/// of the paper's OL/CL flutter figure under each reading.
fn readings_figure(alternatives: &[AlternativeReading]) -> Figure {
    let outcomes: Vec<Option<&Outcome>> = alternatives
        .iter()
        .flat_map(|a| [Some(&a.open_loop), a.closed_loop.as_ref()])
        .collect();
    let (t, ys) = figure_data::aligned(&outcomes);
    let mut ys = ys.into_iter();
    let runs = alternatives
        .iter()
        .map(|a| figure_data::ReadingRun {
            id: a.id.clone(),
            label: a.label.clone(),
            open_loop: ys.next().unwrap_or_default(),
            closed_loop: ys.next().unwrap_or_default(),
            closed_stable: a.closed_loop.as_ref().map(|c| c.stable),
            fraction: a.tip_fraction(),
        })
        .collect();
    Figure::new(
        "flutter_readings_ol_cl.csv",
        FigureData::Readings { t, runs },
    )
}

/// `label: value` for every alternative reading, joined for a claim's note.
fn per_reading(
    alternatives: &[AlternativeReading],
    value: impl Fn(&AlternativeReading) -> String,
) -> String {
    if alternatives.is_empty() {
        return "none".into();
    }
    alternatives
        .iter()
        .map(|a| format!("{}: {}", a.label, value(a)))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Table 2's λ = 600 read as `q L³ / D`, without Dowell's `2/β`: Dowell's λ is then `2 λ / β`
/// (≈ 151 at M∞ = 8, just past the linear boundary ≈ 135, where the flutter frequency is
/// ≈ 72 Hz — the paper's ≈ 70 Hz; Dowell's reading λ = 600 is 4.4× past it).
fn lambda_without_dowell_factor(scenario: &Scenario) -> Option<f64> {
    let a = &scenario.aero;
    let beta = (a.mach * a.mach - 1.0).sqrt();
    a.lambda.map(|l| 2.0 * l / beta)
}

/// σ (N) of the linear-regime identification ([`Edit::LinearRegimeIdentification`]).
const LINEAR_REGIME_SIGMA: f64 = 3e-6;
/// Record lengths (identification and validation) of the linear-regime identification.
const LINEAR_REGIME_SAMPLES: usize = 200;
/// Order selection of the linear-regime identification.
const LINEAR_REGIME_SELECTION: sysid::OrderSelection = sysid::OrderSelection::MinOneStep;

/// One change an alternative reading makes to the flutter scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Edit {
    /// Dowell's λ set to this value (Table 2's λ read as `q L³/D`:
    /// [`lambda_without_dowell_factor`]).
    Lambda(f64),
    /// Identification in the linear regime about the undeformed state: a record short and
    /// small enough that the flutter instability has not yet grown into the limit cycle, so the
    /// ARX model sees the unstable flutter pair the controller must stabilize (a record of the
    /// limit cycle yields its describing-function model instead, with poles on the unit
    /// circle). σ = 3e-6 N keeps the response above the FE round-off floor, 200 samples
    /// (0.2 s) keep its peak a few percent of the limit cycle (the measured ratio is in the
    /// reading's note); the order is the minimum one-step J over all orders, as §IV.B.1 states
    /// it ("the order that minimizes the RMSE"), since the models of an unstable plant are
    /// unstable.
    LinearRegimeIdentification,
    /// The scenario's W_y (the paper's flutter filter by default) for the output in
    /// millimetres: × 10³, since the paper does not state the unit of y its filters were
    /// scaled for.
    WyInMillimetres,
}

impl Edit {
    fn apply(self, s: &mut Scenario) {
        match self {
            Edit::Lambda(l) => s.aero.lambda = Some(l),
            Edit::LinearRegimeIdentification => {
                let id = &mut s.identification;
                id.sigma = LINEAR_REGIME_SIGMA;
                (id.samples, id.validation_samples) =
                    (LINEAR_REGIME_SAMPLES, LINEAR_REGIME_SAMPLES);
                id.selection = LINEAR_REGIME_SELECTION;
            }
            Edit::WyInMillimetres => match &mut s.synthesis.w_y {
                Weight::Discrete { num, .. } | Weight::Continuous { num, .. } => {
                    num.iter_mut().for_each(|c| *c *= 1e3);
                }
                Weight::Gain { value } => *value *= 1e3,
            },
        }
    }

    /// The same change as `--set` overrides of `s`, shown beside the reading so that a reader
    /// can run it with `aeroctl run flutter --set …` (a unit test holds the two forms equal).
    fn overrides(self, s: &Scenario) -> Vec<String> {
        match self {
            Edit::Lambda(l) => vec![format!("aero.lambda={l}")],
            Edit::LinearRegimeIdentification => vec![
                format!("identification.sigma={LINEAR_REGIME_SIGMA:e}"),
                format!("identification.samples={LINEAR_REGIME_SAMPLES}"),
                format!("identification.validation_samples={LINEAR_REGIME_SAMPLES}"),
                format!("identification.selection={LINEAR_REGIME_SELECTION}"),
            ],
            Edit::WyInMillimetres => {
                let scaled = |num: &[f64]| {
                    let terms: Vec<String> = num.iter().map(|c| format!("{:e}", 1e3 * c)).collect();
                    format!("synthesis.w_y.num=[{}]", terms.join(", "))
                };
                vec![match &s.synthesis.w_y {
                    Weight::Discrete { num, .. } | Weight::Continuous { num, .. } => scaled(num),
                    Weight::Gain { value } => format!("synthesis.w_y.value={:e}", 1e3 * value),
                }]
            }
        }
    }
}

/// An alternative reading of §IV.B: its short name (the columns of
/// `flutter_readings_ol_cl.csv`), its label, its edits of the flutter scenario, and whether it
/// runs the actuator-location study.
#[derive(Debug, Clone, PartialEq)]
struct Alternative {
    id: &'static str,
    label: &'static str,
    edits: Vec<Edit>,
    actuator_study: bool,
}

impl Alternative {
    fn scenario(&self, base: &Scenario) -> Result<Scenario, ScenarioError> {
        base.edited(|s| self.edits.iter().for_each(|e| e.apply(s)))
    }

    fn overrides(&self, base: &Scenario) -> Vec<String> {
        self.edits.iter().flat_map(|e| e.overrides(base)).collect()
    }
}

/// The alternatives: λ read without `2/β`, with the default and with the linear-regime
/// identification, and the latter with W_y for y in mm; Dowell's λ with the linear-regime
/// identification. The default reading itself is the main pipeline of [`run`]. The
/// actuator-location study runs where the paper's filters can suppress the limit cycle at all.
fn alternatives(scenario: &Scenario) -> Vec<Alternative> {
    let Some(lambda) = lambda_without_dowell_factor(scenario) else {
        return Vec::new();
    };
    let (l, linear, mm) = (
        Edit::Lambda(lambda),
        Edit::LinearRegimeIdentification,
        Edit::WyInMillimetres,
    );
    let alternative = |id, label, edits, actuator_study| Alternative {
        id,
        label,
        edits,
        actuator_study,
    };
    vec![
        alternative("q_lambda", "λ = q L³/D", vec![l], false),
        alternative(
            "q_lambda_linear_id",
            "λ = q L³/D, linear-regime identification",
            vec![l, linear],
            true,
        ),
        alternative(
            "q_lambda_linear_id_wy_mm",
            "λ = q L³/D, linear-regime identification, W_y for y in mm",
            vec![l, linear, mm],
            false,
        ),
        alternative(
            "dowell_linear_id",
            "λ = 600 (Dowell), linear-regime identification",
            vec![linear],
            false,
        ),
    ]
}

/// One alternative reading of §IV.B run end to end.
#[derive(Debug, Clone, Serialize)]
pub struct AlternativeReading {
    /// Short name, used in the columns of `flutter_readings_ol_cl.csv`.
    pub id: String,
    pub label: String,
    /// The overrides on top of the flutter scenario (and the user's).
    pub overrides: Vec<String>,
    pub dominant_frequency_hz: Option<f64>,
    pub selected_order: Option<usize>,
    /// Peak |y| of the identification record over the open-loop amplitude.
    pub identification_peak_ratio: Option<f64>,
    pub gamma: Option<f64>,
    pub error: Option<String>,
    pub open_loop: Outcome,
    pub closed_loop: Option<Outcome>,
    /// CL/OL with the tip-designed controller and the actuator moved to each of
    /// [`ACTUATOR_LOCATIONS`] (`None`: unstable or failed); empty unless the reading runs the
    /// §IV.B.4 study.
    pub actuator_fractions: Vec<(f64, Option<f64>)>,
}

impl AlternativeReading {
    fn tip_fraction(&self) -> Option<f64> {
        self.closed_loop
            .as_ref()
            .and_then(|c| fraction(&self.open_loop, c))
    }

    fn suppressed(&self) -> bool {
        self.tip_fraction()
            .is_some_and(|f| f <= SUPPRESSED_FRACTION)
    }

    fn reading(&self) -> Reading {
        let mut r = Reading::from_outcomes(
            "flutter",
            &format!("{} [{}]", self.label, self.overrides.join(" ")),
            &self.open_loop,
            self.closed_loop.as_ref(),
        );
        let mut note = format!(
            "FFT peak {} Hz, n = {}, γ = {}, identification peak / LCO = {}; {}",
            fmt_opt(self.dominant_frequency_hz, 2),
            self.selected_order
                .map_or("—".to_string(), |n| n.to_string()),
            fmt_opt(self.gamma, 4),
            fmt_opt(self.identification_peak_ratio, 3),
            if self.suppressed() {
                "**suppressed**"
            } else {
                "not suppressed"
            }
        );
        for (x, f) in &self.actuator_fractions {
            note.push_str(&format!("; actuator at {x} m: CL/OL {}", fmt_opt(*f, 3)));
        }
        if let Some(e) = &self.error {
            note.push_str(&format!("; {e}"));
        }
        if !r.note.is_empty() {
            note.push_str(&format!("; {}", r.note));
        }
        r.note = note;
        r
    }
}

/// Every alternative reading of [`alternatives`] end to end, concurrently.
fn alternative_readings(
    scenario: &Scenario,
    cache: &RunCache,
) -> Result<Vec<AlternativeReading>, ScenarioError> {
    use rayon::prelude::*;
    let specs = alternatives(scenario);
    let prepared = specs
        .iter()
        .map(|a| {
            let s = a.scenario(scenario)?;
            let moved = if a.actuator_study {
                moved_actuators(&s)?
            } else {
                Vec::new()
            };
            Ok((a.overrides(scenario), s, moved))
        })
        .collect::<Result<Vec<_>, ScenarioError>>()?;
    Ok(specs
        .par_iter()
        .zip(&prepared)
        .map(|(a, (extra, s, moved))| end_to_end(a, extra, s, moved, cache))
        .collect())
}

/// One reading end to end; `moved` are the scenarios of the actuator-location study (may be
/// empty).
fn end_to_end(
    a: &Alternative,
    extra: &[String],
    s: &Scenario,
    moved: &[(f64, Scenario)],
    cache: &RunCache,
) -> AlternativeReading {
    let (ident, d) = match cache.identifications.identify(s) {
        Ok(ident) => {
            let d = design(s, &ident).map_err(|e| e.to_string());
            (Some(ident), d)
        }
        Err(e) => (None, Err(e)),
    };
    let mut out = Simulations::run(design_jobs(s, d.as_ref(), moved), &cache.simulations);
    let open_loop = out.take(&Run::OpenLoop).expect("open-loop job");
    let closed_loop = out.take(&Run::ClosedLoop);
    let actuator_fractions = moved
        .iter()
        .filter_map(|(x, _)| {
            out.get(&Run::ActuatorMoved { location: *x })
                .map(|o| (*x, fraction(&open_loop, o)))
        })
        .collect();
    let peak = ident
        .as_ref()
        .map(|r| r.estimation.y.iter().fold(0.0_f64, |m, y| m.max(y.abs())));
    AlternativeReading {
        id: a.id.into(),
        label: a.label.into(),
        overrides: extra.to_vec(),
        dominant_frequency_hz: ident.as_ref().and_then(|r| r.dominant_frequency_hz),
        selected_order: d.as_ref().ok().map(|d| d.model_order),
        identification_peak_ratio: match (peak, open_loop.amplitude) {
            (Some(p), Some(a)) if a > 0.0 => Some(p / a),
            _ => None,
        },
        gamma: d.as_ref().ok().map(|d| d.gamma),
        error: d.as_ref().err().cloned(),
        open_loop,
        closed_loop,
        actuator_fractions,
    }
}

/// The closed-loop identification of the default reading, as `--set` overrides (printed in
/// the reading's label): the dither-driven experiment with the model-based controller in the
/// loop; σ = 1e-4 N and 4000 samples as the open-loop default (the loop holds the beam in the
/// linear regime), the order by the minimum one-step J among all models, since the open-loop
/// plant is unstable (the paper's rule admits stable models only), over orders up to 20: the
/// order-15 model of the default sweep misses the unstable pair of the exact ZOH linearization
/// by 0.11 % in |z|, order 20 is within 0.012 % (`tests/flutter_suppression.rs`).
const CLOSED_LOOP_IDENTIFICATION: [&str; 3] = [
    "identification.experiment=closed-loop",
    "identification.selection=min-one-step",
    "identification.max_order=20",
];

/// `s` under [`CLOSED_LOOP_IDENTIFICATION`] (typed edits; a test checks they are the overrides).
fn closed_loop_identification(s: &Scenario) -> Result<Scenario, ScenarioError> {
    s.edited(|s| {
        s.identification.experiment = Experiment::ClosedLoop;
        s.identification.selection = sysid::OrderSelection::MinOneStep;
        s.identification.max_order = 20;
    })
}

/// A reading of the issue-#15 designs: the suppression figures as its note.
fn past_the_paper_reading(
    label: &str,
    ol: &Outcome,
    cl: Option<&Outcome>,
    design: Result<&DesignReport, &String>,
) -> Reading {
    let mut r = Reading::from_outcomes("flutter", label, ol, cl);
    let mut note = match &suppression_of(ol, cl) {
        Some(s) => format!(
            "last half {:.2e} % and peak {:.3} % of the open-loop limit cycle (targets < {} %, < {} %), \
             peak force {:.3e} N: {}",
            100.0 * s.last_half_ratio,
            100.0 * s.peak_ratio,
            100.0 * crate::structural::SUPPRESSION_LAST_HALF,
            100.0 * crate::structural::SUPPRESSION_ANY_TIME,
            s.peak_force,
            if s.suppressed { "**suppressed**" } else { "not suppressed" }
        ),
        None => "no closed-loop run".into(),
    };
    match design {
        Ok(d) => note.push_str(&format!(
            "; model order {}, controller order {}, γ = {:.4}; limits: ‖S‖∞ ≥ {:.3}, ‖T‖∞ ≥ {:.3} \
             (achieved {:.3}, {:.3})",
            d.model_order,
            d.controller_order,
            d.gamma,
            d.limits.sensitivity_bound,
            d.limits.complementary_bound,
            d.sensitivity_peak,
            d.complementary_peak
        )),
        Err(e) => note.push_str(&format!("; {e}")),
    }
    if !r.note.is_empty() {
        note.push_str(&format!("; {}", r.note));
    }
    r.note = note;
    r
}

/// The closed-loop flutter analysis without its trace (the trace is in the CSV).
#[derive(Debug, Clone, Serialize)]
struct ClosedLoopSummary {
    design_lambda: f64,
    stable_at_design: bool,
    critical_lambda_below: Option<f64>,
    critical_lambda_above: Option<f64>,
    robust_lambda_below: Option<f64>,
    robust_lambda_above: Option<f64>,
}

impl From<&ClosedLoopFlutter> for ClosedLoopSummary {
    fn from(c: &ClosedLoopFlutter) -> Self {
        Self {
            design_lambda: c.design_lambda,
            stable_at_design: c.stable_at_design,
            critical_lambda_below: c.critical_lambda_below,
            critical_lambda_above: c.critical_lambda_above,
            robust_lambda_below: c.robust_lambda_below,
            robust_lambda_above: c.robust_lambda_above,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the scenario loader, as for the alternative readings below: the typed edits
    /// of the closed-loop-identification reading are the overrides its label prints.
    #[test]
    fn closed_loop_identification_is_the_scenario_its_overrides_load() {
        let base = Scenario::load("flutter", &[]).unwrap();
        let overrides: Vec<String> = CLOSED_LOOP_IDENTIFICATION.map(String::from).to_vec();
        let loaded = Scenario::load("flutter", &overrides).unwrap();
        assert_eq!(closed_loop_identification(&base).unwrap(), loaded);
        assert_ne!(loaded, base);
    }

    /// Reference: the scenario loader. Each alternative reading's typed edits give the same
    /// scenario as the `--set` overrides the report prints for it, so a reader who reruns a
    /// reading from the report gets the reading that was run (and the printed overrides are
    /// those of the original string-built study, byte for byte).
    #[test]
    fn every_reading_is_the_scenario_its_overrides_load() {
        let base = Scenario::load("flutter", &[]).unwrap();
        let specs = alternatives(&base);
        assert_eq!(specs.len(), 4);
        for a in &specs {
            let typed = a.scenario(&base).unwrap();
            let loaded = Scenario::load("flutter", &a.overrides(&base)).unwrap();
            assert_eq!(typed, loaded, "{}", a.id);
            assert_ne!(typed, base, "{} changes nothing", a.id);
        }
        let overrides = specs[2].overrides(&base);
        assert_eq!(
            overrides[0],
            format!("aero.lambda={}", 1200.0 / 63f64.sqrt())
        );
        assert_eq!(
            &overrides[1..5],
            [
                "identification.sigma=3e-6",
                "identification.samples=200",
                "identification.validation_samples=200",
                "identification.selection=min-one-step",
            ]
        );
        assert!(
            overrides[5].starts_with("synthesis.w_y.num=["),
            "{overrides:?}"
        );
    }
}
