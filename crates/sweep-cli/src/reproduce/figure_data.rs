//! The data behind each figure of the report, typed: the SVG ([`super::figures`]) and the CSV
//! written beside it ([`FigureData::csv`]) are both drawn from these values, never from each
//! other.

use super::robust::LocationResult;
use crate::outcome::Outcome;
use crate::output::csv_columns;
use crate::Scenario;

/// One disturbance interval of the §IV.A.4 study: open and closed loop, and their ratio.
#[derive(Debug, Clone)]
pub struct DisturbanceRun {
    pub interval: (f64, f64),
    pub open_loop: Vec<f64>,
    pub closed_loop: Vec<f64>,
    /// `a_OL / a_CL` (`None`: the closed loop is unstable or failed).
    pub attenuation: Option<f64>,
}

/// One alternative reading of §IV.B: its traces and what its status line needs.
#[derive(Debug, Clone)]
pub struct ReadingRun {
    pub id: String,
    pub label: String,
    pub open_loop: Vec<f64>,
    /// NaN where the reading has no closed loop.
    pub closed_loop: Vec<f64>,
    /// Whether the closed loop is stable (`None`: no controller).
    pub closed_stable: Option<bool>,
    /// CL/OL amplitude (the reading's own `tip_fraction`; `None`: unstable or failed).
    pub fraction: Option<f64>,
}

/// A disturbance interval, its open and closed loop, and the attenuation between them.
pub type IntervalRuns<'a> = ((f64, f64), &'a Outcome, &'a Outcome, Option<f64>);

/// Eigenvalues `(Re, Im)` (rad/s) at each λ of a trace.
pub type Trace = Vec<(f64, Vec<(f64, f64)>)>;

/// The data of one figure. Time series share the time axis `t` (s) of their first run; every
/// series is aligned to it (NaN where a run is shorter or missing).
#[derive(Debug, Clone)]
pub enum FigureData {
    /// RMSE of the ARX models vs order, with the selected order and the paper's.
    RmseVsOrder {
        order: Vec<usize>,
        one_step_rmse: Vec<f64>,
        /// NaN where there is no validation record.
        validation_rmse: Vec<f64>,
        max_pole_radius: Vec<f64>,
        stable: Vec<bool>,
        selected_order: usize,
        paper_order: usize,
    },
    /// |W_y| and |W_u| up to Nyquist; the disturbance's frequency where it is a tone.
    WeightsBode {
        frequency_hz: Vec<f64>,
        wy: Vec<f64>,
        wu: Vec<f64>,
        disturbance_hz: Option<f64>,
    },
    /// Open vs closed loop at the design condition (closed loop NaN without a design).
    OpenVsClosed {
        t: Vec<f64>,
        open_loop: Vec<f64>,
        closed_loop: Vec<f64>,
    },
    /// The tip design with the actuator moved to each location (m).
    ActuatorLocations {
        t: Vec<f64>,
        runs: Vec<(f64, Vec<f64>)>,
    },
    DisturbanceLocations {
        t: Vec<f64>,
        runs: Vec<DisturbanceRun>,
    },
    /// Amplitude spectrum of the identification record, its peak and the paper's value.
    Spectrum {
        frequency_hz: Vec<f64>,
        amplitude: Vec<f64>,
        dominant_hz: Option<f64>,
        paper_hz: f64,
    },
    Readings {
        t: Vec<f64>,
        runs: Vec<ReadingRun>,
    },
    /// Eigenvalues vs λ: the open-loop linear flutter analysis and the sampled closed loop.
    EigenvalueTrace {
        open: Trace,
        closed: Trace,
        critical_lambda: Option<f64>,
        scenario_lambda: Option<f64>,
    },
    /// The model-based and closed-loop-identified designs over the open loop at λ = 600.
    Suppression {
        t: Vec<f64>,
        open_loop: Vec<f64>,
        model_based: Vec<f64>,
        closed_loop_identification: Vec<f64>,
    },
    /// The robust controller and the tip design at every evaluation location.
    RobustLocations {
        rows: Vec<LocationResult>,
    },
    /// The Blaschke bounds over actuator × sensor locations (`aeroctl limits`).
    Placement(Box<crate::placement::PlacementMap>),
    /// Each controller's frozen-λ loops on the full linearized FEM over the envelope.
    Envelopes(Vec<super::envelope::DesignEnvelope>),
    /// λ(t) ramped on the nonlinear FEM: open loop and the scheduled loop.
    Ramp {
        t: Vec<f64>,
        lambda: Vec<f64>,
        open_loop: Vec<f64>,
        closed_loop: Vec<f64>,
    },
}

/// The time axis of the first run with a series, and every run's `y` aligned to it.
pub fn aligned(runs: &[Option<&Outcome>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let t: Vec<f64> = runs
        .iter()
        .flatten()
        .find_map(|o| o.series.as_ref().map(|s| s.t.clone()))
        .unwrap_or_default();
    let ys = runs
        .iter()
        .map(|o| {
            let y = o.and_then(|o| o.series.as_ref()).map(|s| s.y.as_slice());
            (0..t.len())
                .map(|k| y.and_then(|y| y.get(k)).copied().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (t, ys)
}

impl FigureData {
    pub fn rmse_vs_order(sweep: &sysid::SweepResult, selected: usize, paper: usize) -> Self {
        let fits = &sweep.fits;
        FigureData::RmseVsOrder {
            order: fits.iter().map(|f| f.order).collect(),
            one_step_rmse: fits.iter().map(|f| f.one_step_rmse).collect(),
            validation_rmse: fits
                .iter()
                .map(|f| {
                    f.validation
                        .as_ref()
                        .and_then(|v| v.rmse)
                        .unwrap_or(f64::NAN)
                })
                .collect(),
            max_pole_radius: fits.iter().map(|f| f.max_pole_radius).collect(),
            stable: fits.iter().map(|f| f.stable).collect(),
            selected_order: selected,
            paper_order: paper,
        }
    }

    /// |W_y|, |W_u| on 400 log-spaced frequencies up to Nyquist.
    pub fn weights_bode(scenario: &Scenario, disturbance_hz: Option<f64>) -> Self {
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
        FigureData::WeightsBode {
            frequency_hz: w.iter().map(|x| x / (2.0 * std::f64::consts::PI)).collect(),
            wy: mag(&scenario.synthesis.w_y),
            wu: mag(&scenario.synthesis.w_u),
            disturbance_hz,
        }
    }

    pub fn open_vs_closed(ol: &Outcome, cl: Option<&Outcome>) -> Self {
        let (t, mut ys) = aligned(&[Some(ol), cl]);
        let closed_loop = ys.pop().unwrap_or_default();
        let open_loop = ys.pop().unwrap_or_default();
        FigureData::OpenVsClosed {
            t,
            open_loop,
            closed_loop,
        }
    }

    pub fn actuator_locations(runs: &[(f64, &Outcome)]) -> Self {
        let outcomes: Vec<Option<&Outcome>> = runs.iter().map(|(_, o)| Some(*o)).collect();
        let (t, ys) = aligned(&outcomes);
        FigureData::ActuatorLocations {
            t,
            runs: runs.iter().map(|(x, _)| *x).zip(ys).collect(),
        }
    }

    /// Each interval's open and closed loop, and the attenuation between them.
    pub fn disturbance_locations(runs: &[IntervalRuns]) -> Self {
        let outcomes: Vec<Option<&Outcome>> = runs
            .iter()
            .flat_map(|(_, o, c, _)| [Some(*o), Some(*c)])
            .collect();
        let (t, ys) = aligned(&outcomes);
        let mut ys = ys.into_iter();
        let runs = runs
            .iter()
            .map(|&(interval, _, _, attenuation)| DisturbanceRun {
                interval,
                open_loop: ys.next().unwrap_or_default(),
                closed_loop: ys.next().unwrap_or_default(),
                attenuation,
            })
            .collect();
        FigureData::DisturbanceLocations { t, runs }
    }

    pub fn eigenvalue_trace(
        open: &beam_fem::FlutterResult,
        closed: Option<&crate::closed_loop_flutter::ClosedLoopFlutter>,
        scenario_lambda: Option<f64>,
    ) -> Self {
        FigureData::EigenvalueTrace {
            open: open
                .trace
                .iter()
                .map(|p| (p.lambda, p.eigenvalues.clone()))
                .collect(),
            closed: closed
                .map(|c| {
                    c.trace
                        .iter()
                        .map(|p| (p.lambda, p.eigenvalues.clone()))
                        .collect()
                })
                .unwrap_or_default(),
            critical_lambda: open.critical_lambda,
            scenario_lambda,
        }
    }

    /// The CSV written beside the figure (the data `aeroctl.plot` reads).
    pub fn csv(&self) -> String {
        match self {
            FigureData::RmseVsOrder {
                order,
                one_step_rmse,
                validation_rmse,
                max_pole_radius,
                stable,
                ..
            } => {
                let order: Vec<f64> = order.iter().map(|&n| n as f64).collect();
                let stable: Vec<f64> = stable.iter().map(|&s| f64::from(u8::from(s))).collect();
                csv_columns(
                    &[
                        "order",
                        "one_step_rmse_m",
                        "validation_rmse_m",
                        "max_pole_radius",
                        "stable",
                    ],
                    &[
                        &order,
                        one_step_rmse,
                        validation_rmse,
                        max_pole_radius,
                        &stable,
                    ],
                )
            }
            FigureData::WeightsBode {
                frequency_hz,
                wy,
                wu,
                ..
            } => csv_columns(
                &["frequency_hz", "wy_magnitude", "wu_magnitude"],
                &[frequency_hz, wy, wu],
            ),
            FigureData::OpenVsClosed {
                t,
                open_loop,
                closed_loop,
            } => series_csv(
                t,
                &[
                    ("y_open_loop_m".into(), open_loop),
                    ("y_closed_loop_m".into(), closed_loop),
                ],
            ),
            FigureData::ActuatorLocations { t, runs } => series_csv(
                t,
                &runs
                    .iter()
                    .map(|(x, y)| (format!("y_xc_{x}_m"), y))
                    .collect::<Vec<_>>(),
            ),
            FigureData::DisturbanceLocations { t, runs } => series_csv(
                t,
                &runs
                    .iter()
                    .flat_map(|r| {
                        let (a, b) = r.interval;
                        [
                            (format!("y_ol_{a}_{b}_m"), &r.open_loop),
                            (format!("y_cl_{a}_{b}_m"), &r.closed_loop),
                        ]
                    })
                    .collect::<Vec<_>>(),
            ),
            FigureData::Spectrum {
                frequency_hz,
                amplitude,
                ..
            } => csv_columns(&["frequency_hz", "amplitude_m"], &[frequency_hz, amplitude]),
            FigureData::Readings { t, runs } => series_csv(
                t,
                &runs
                    .iter()
                    .flat_map(|r| {
                        [
                            (format!("y_{}_open_loop_m", r.id), &r.open_loop),
                            (format!("y_{}_closed_loop_m", r.id), &r.closed_loop),
                        ]
                    })
                    .collect::<Vec<_>>(),
            ),
            FigureData::EigenvalueTrace { open, closed, .. } => {
                let mut s = String::from("lambda,mode,real_rad_s,imag_rad_s,closed_loop\n");
                for (trace, flag) in [(open, 0), (closed, 1)] {
                    for (lambda, eigenvalues) in trace {
                        for (i, (re, im)) in eigenvalues.iter().enumerate() {
                            s.push_str(&format!("{lambda},{i},{re:e},{im:e},{flag}\n"));
                        }
                    }
                }
                s
            }
            FigureData::Suppression {
                t,
                open_loop,
                model_based,
                closed_loop_identification,
            } => series_csv(
                t,
                &[
                    ("y_open_loop_m".into(), open_loop),
                    ("y_model_based_m".into(), model_based),
                    (
                        "y_closed_loop_identification_m".into(),
                        closed_loop_identification,
                    ),
                ],
            ),
            FigureData::RobustLocations { rows } => robust_csv(rows),
            FigureData::Placement(map) => map.to_csv(),
            FigureData::Envelopes(designs) => envelopes_csv(designs),
            FigureData::Ramp {
                t,
                lambda,
                open_loop,
                closed_loop,
            } => series_csv(
                t,
                &[
                    ("lambda".into(), lambda),
                    ("y_open_loop_m".into(), open_loop),
                    ("y_scheduled_m".into(), closed_loop),
                ],
            ),
        }
    }
}

/// `t_s` and the named series as CSV columns.
fn series_csv(t: &[f64], series: &[(String, &Vec<f64>)]) -> String {
    let mut header = vec!["t_s"];
    header.extend(series.iter().map(|(n, _)| n.as_str()));
    let mut columns: Vec<&[f64]> = vec![t];
    columns.extend(series.iter().map(|(_, y)| y.as_slice()));
    csv_columns(&header, &columns)
}

fn robust_csv(rows: &[LocationResult]) -> String {
    let mut csv = String::from(
        "actuator_location_m,in_design_set,attenuation_robust,attenuation_tip_design,peak_sensitivity_robust,disk_margin_robust,peak_sensitivity_tip_design\n",
    );
    let num = |v: Option<f64>| v.map(|v| format!("{v:e}")).unwrap_or_default();
    for r in rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.location,
            r.in_design_set,
            num(r.robust_attenuation),
            num(r.tip_attenuation),
            num(r.peak_sensitivity()),
            num(r.disk_margin()),
            num(r.tip_peak_sensitivity)
        ));
    }
    csv
}

/// One row per (design, λ): `design` and the schedule check's columns.
fn envelopes_csv(designs: &[super::envelope::DesignEnvelope]) -> String {
    use crate::gain_schedule::CHECK_COLUMNS;
    let mut csv = format!("design,{CHECK_COLUMNS}\n");
    for d in designs {
        for p in &d.points {
            csv.push_str(&format!("{},{}\n", d.design, p.csv_row()));
        }
    }
    csv
}
