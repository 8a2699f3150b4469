//! Gain scheduling over Dowell's λ (issue 26, item 4): a family of controllers designed on a λ
//! grid, the rule that picks one at each flow condition, its check on the full linearized FEM,
//! and the schedule file that `aeroctl simulate` and `aeroctl flutter --controller` accept.
//!
//! **The rule: piecewise constant in λ, switching at stored breakpoints.** Entry $i$ (designed
//! at $\lambda^d_i$) runs on $[\lambda^{from}_i, \lambda^{from}_{i+1})$; the last one up from its
//! `from`. At fixed μ and M∞, λ = 2qL³/(βD) is proportional to the dynamic pressure q, the
//! quantity an air-data system measures, so the schedule is one in q. State-space controllers
//! are not interpolated: the realizations of two H∞ designs have unrelated coordinates (and
//! possibly different orders), so a blend of their matrices is not a blend of their transfer
//! functions and carries no stability guarantee; switching between controllers each verified
//! at frozen λ is the rule whose claim can be checked exactly.
//!
//! **The build** ([`build_schedule`]) walks the check grid $0, h, 2h, \dots$ upwards
//! (h ≤ 5): while the running controller passes at the next grid λ it stays; where it fails,
//! a controller is designed there (the scenario's synthesis on the reduced ZOH linearized
//! model, `identification.method = "linearized"`) and takes over from the last grid λ where the
//! old one passed, after it is checked to pass at both. "Passes" is the frozen-λ criterion of
//! [`check_point`]: the loop on the full (unreduced) ZOH linearized FEM is stable and
//! ‖S‖∞ ≤ 2 max(1, b_S(λ)) with b_S the Blaschke lower bound ([`hinf::limits`]; 1 below λ_cr,
//! where no pole is unstable).
//!
//! **In a time simulation** ([`ScheduledController`]) the entry of λ(t) runs; at a switch the
//! new controller starts from a zero state (the loop at frozen λ is then the verified one; the
//! switching transient is what the ramp simulation measures).

use crate::controller::{ControllerError, ControllerFile, ControllerInfo, RunningController};
use crate::design::DesignError;
use crate::linearized::zoh_plant;
use crate::synthesis::{loop_sensitivity, sensitivity_peaks};
use crate::Scenario;
use hinf::limits::performance_limits;
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// The `kind` of a schedule file, which tells it from a single controller's file.
pub const KIND: &str = "lambda-schedule";

/// The frozen-λ criterion: ‖S‖∞ at most this multiple of max(1, the Blaschke bound).
pub const SENSITIVITY_FACTOR: f64 = 2.0;

/// The largest step of the check grid (issue 26: step ≤ 5).
pub const MAX_CHECK_STEP: f64 = 5.0;

/// One controller of a schedule and the λ range it runs on.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleEntry {
    /// Runs for λ ≥ `from` up to the next entry's `from`.
    pub from: f64,
    /// The λ of its design model.
    pub designed_at: f64,
    pub controller: ControllerFile,
}

/// The schedule file: `{"kind": "lambda-schedule", "variable": "aero.lambda", "rule":
/// "piecewise-constant", "dt", "entries": [{"from", "designed_at", "controller": {A, B, C, D,
/// dt, …}}, …]}`, entries by increasing `from`, the first from 0.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSchedule {
    pub kind: String,
    pub variable: String,
    pub rule: String,
    pub dt: f64,
    pub entries: Vec<ScheduleEntry>,
}

/// A schedule read and checked: each entry's controller as a system.
#[derive(Debug, Clone)]
pub struct Schedule {
    pub file: GainSchedule,
    controllers: Vec<StateSpace>,
}

/// Errors of a schedule: its file, its build, its check.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScheduleError {
    #[error("schedule file {path}: {message}")]
    File { path: String, message: String },
    #[error("{name} = {value} is not allowed: expected {allowed}")]
    Invalid {
        name: String,
        value: String,
        allowed: String,
    },
    /// A controller designed at λ does not pass there on the full model.
    #[error(
        "the controller designed at lambda = {lambda} fails its own condition on the full \
         linearized FEM: spectral radius {radius:.6}, ||S||inf = {peak:.4} against \
         {factor} x max(1, bound {bound:.4})"
    )]
    DesignFails {
        lambda: f64,
        radius: f64,
        peak: f64,
        bound: f64,
        factor: f64,
    },
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error(transparent)]
    Controller(#[from] ControllerError),
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
}

impl Schedule {
    /// Check `file`: its kind, variable and rule, at least one entry, the first from λ = 0,
    /// `from` strictly increasing, every controller SISO at the file's `dt`.
    pub fn new(file: GainSchedule) -> Result<Self, ScheduleError> {
        let bad = |name: &str, value: String, allowed: &str| ScheduleError::Invalid {
            name: name.into(),
            value,
            allowed: allowed.into(),
        };
        for (name, got, want) in [
            ("kind", &file.kind, KIND),
            ("variable", &file.variable, "aero.lambda"),
            ("rule", &file.rule, "piecewise-constant"),
        ] {
            if got != want {
                return Err(bad(&format!("schedule {name}"), got.clone(), want));
            }
        }
        let first = file.entries.first().map(|e| e.from);
        if first != Some(0.0) {
            return Err(bad(
                "schedule entries[0].from",
                format!("{first:?}"),
                "0 (the schedule covers every lambda >= 0)",
            ));
        }
        let mut controllers = Vec::with_capacity(file.entries.len());
        for (i, e) in file.entries.iter().enumerate() {
            if !e.from.is_finite() || (i > 0 && e.from <= file.entries[i - 1].from) {
                return Err(bad(
                    &format!("schedule entries[{i}].from"),
                    e.from.to_string(),
                    "finite and greater than the previous entry's",
                ));
            }
            if !e.controller.unknown.is_empty() {
                let keys: Vec<&String> = e.controller.unknown.keys().collect();
                return Err(bad(
                    &format!("schedule entries[{i}].controller"),
                    format!("unknown key(s) {keys:?}"),
                    "A, B, C, D, dt and the controller metadata",
                ));
            }
            let k = e.controller.to_state_space()?;
            RunningController::new(k.clone(), file.dt)?;
            controllers.push(k);
        }
        Ok(Self { file, controllers })
    }

    /// Read a schedule file (unknown keys refused).
    pub fn read(path: &std::path::Path) -> Result<Self, ScheduleError> {
        let err = |message: String| ScheduleError::File {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let file: GainSchedule = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
        Self::new(file).map_err(|e| err(e.to_string()))
    }

    /// Write the schedule file (pretty JSON).
    pub fn write(&self, path: &std::path::Path) -> Result<(), ScheduleError> {
        let text = serde_json::to_string_pretty(&self.file).expect("a schedule serializes");
        crate::output::write_atomic(path, text.as_bytes()).map_err(|e| ScheduleError::File {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Index of the entry that runs at `lambda` (the rule of the module docs).
    pub fn active(&self, lambda: f64) -> usize {
        let e = &self.file.entries;
        e.partition_point(|x| x.from <= lambda).saturating_sub(1)
    }

    /// The controller that runs at `lambda`.
    pub fn controller_at(&self, lambda: f64) -> &StateSpace {
        &self.controllers[self.active(lambda)]
    }

    /// The most states of any entry's controller.
    pub fn max_states(&self) -> usize {
        self.controllers
            .iter()
            .map(|k| k.nstates())
            .max()
            .unwrap_or(0)
    }

    pub fn len(&self) -> usize {
        self.controllers.len()
    }

    pub fn is_empty(&self) -> bool {
        self.controllers.is_empty()
    }
}

/// A schedule running in the loop: the entry of the current λ steps, a newly active one from
/// a zero state.
pub struct ScheduledController<'a> {
    schedule: &'a Schedule,
    running: RunningController,
    index: usize,
    /// Switches so far.
    pub switches: usize,
}

impl<'a> ScheduledController<'a> {
    pub fn new(schedule: &'a Schedule, lambda: f64, dt: f64) -> Result<Self, ControllerError> {
        let index = schedule.active(lambda);
        let running = RunningController::new(schedule.controllers[index].clone(), dt)?;
        Ok(Self {
            schedule,
            running,
            index,
            switches: 0,
        })
    }

    /// `u_k` for `y_k` at the flow `lambda`.
    pub fn step(&mut self, y: f64, lambda: f64) -> f64 {
        let index = self.schedule.active(lambda);
        if index != self.index {
            let k = self.schedule.controllers[index].clone();
            self.running = RunningController::new(k, self.schedule.file.dt)
                .expect("checked when the schedule was read");
            self.index = index;
            self.switches += 1;
        }
        self.running.step(y)
    }
}

/// The frozen-λ loop of one controller at one λ on the full linearized FEM.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SchedulePoint {
    pub lambda: f64,
    /// The λ of the design of the controller checked.
    pub designed_at: f64,
    pub closed_loop_radius: f64,
    /// ‖S‖∞ (∞ when unstable).
    pub sensitivity_peak: f64,
    /// The Blaschke lower bound on ‖S‖∞ of the full model (1 when no pole is unstable).
    pub sensitivity_bound: f64,
    /// ‖S‖∞ / max(1, bound).
    pub ratio: f64,
    /// Stable and `ratio ≤` [`SENSITIVITY_FACTOR`].
    pub passes: bool,
}

/// The full ZOH linearized FEM of `scenario` at `lambda`, and its ‖S‖∞ bound (≥ 1).
pub fn full_model_at(scenario: &Scenario, lambda: f64) -> Result<(StateSpace, f64), ScheduleError> {
    let at = scenario.edited(|s| s.aero.lambda = Some(lambda))?;
    let g = zoh_plant(&at).map_err(DesignError::from)?;
    let bound = performance_limits(&g)
        .map_err(DesignError::from)?
        .sensitivity_bound
        .max(1.0);
    Ok((g, bound))
}

/// [`SchedulePoint`] of `k` (designed at `designed_at`) on the full model `g` (bound `bound`).
pub fn check_point(
    g: &StateSpace,
    bound: f64,
    lambda: f64,
    k: &StateSpace,
    designed_at: f64,
) -> Result<SchedulePoint, ScheduleError> {
    let s = loop_sensitivity(g, k).map_err(DesignError::from)?;
    let closed_loop_radius = s.stability_measure()?;
    let sensitivity_peak = if closed_loop_radius < 1.0 {
        sensitivity_peaks(g, k)?.0
    } else {
        f64::INFINITY
    };
    let ratio = sensitivity_peak / bound;
    Ok(SchedulePoint {
        lambda,
        designed_at,
        closed_loop_radius,
        sensitivity_peak,
        sensitivity_bound: bound,
        ratio,
        passes: closed_loop_radius < 1.0 && ratio <= SENSITIVITY_FACTOR,
    })
}

/// The check grid `0, step, …` up to and including `lambda_max`.
pub fn check_grid(lambda_max: f64, step: f64) -> Result<Vec<f64>, ScheduleError> {
    if !(step.is_finite() && step > 0.0 && step <= MAX_CHECK_STEP) {
        return Err(ScheduleError::Invalid {
            name: "--step".into(),
            value: step.to_string(),
            allowed: format!(
                "(0, {MAX_CHECK_STEP}]: the frozen-lambda check needs a grid of step <= 5"
            ),
        });
    }
    if !(lambda_max.is_finite() && lambda_max > 0.0) {
        return Err(ScheduleError::Invalid {
            name: "--lambda-max".into(),
            value: lambda_max.to_string(),
            allowed: "a finite number > 0".into(),
        });
    }
    let n = (lambda_max / step).ceil() as usize;
    Ok((0..=n).map(|i| (i as f64 * step).min(lambda_max)).collect())
}

/// The controller of the scenario's design at `lambda` (reduced ZOH linearized model).
fn design_at(
    scenario: &Scenario,
    lambda: f64,
) -> Result<(StateSpace, ControllerInfo), ScheduleError> {
    let at = scenario.edited(|s| {
        s.aero.lambda = Some(lambda);
        s.identification.method = crate::config::DesignModelMethod::Linearized;
    })?;
    let (_, report) = crate::design::design_linearized(&at)?;
    let info = report.controller_info();
    Ok((report.controller, info))
}

/// Build a schedule over `[0, lambda_max]` on the grid of `step` (module docs), with the
/// check of every grid point by the controller that runs there.
pub fn build_schedule(
    scenario: &Scenario,
    lambda_max: f64,
    step: f64,
) -> Result<(Schedule, Vec<SchedulePoint>), ScheduleError> {
    let grid = check_grid(lambda_max, step)?;
    let mut entries: Vec<ScheduleEntry> = Vec::new();
    let mut current: Option<(StateSpace, f64)> = None;
    let mut checks: Vec<SchedulePoint> = Vec::with_capacity(grid.len());
    let mut previous: Option<(StateSpace, f64)> = None;
    for &lambda in &grid {
        let (g, bound) = full_model_at(scenario, lambda)?;
        if let Some((k, at)) = &current {
            let p = check_point(&g, bound, lambda, k, *at)?;
            if p.passes {
                checks.push(p);
                previous = Some((g, bound));
                continue;
            }
        }
        let (k, info) = design_at(scenario, lambda)?;
        let here = check_point(&g, bound, lambda, &k, lambda)?;
        if !here.passes {
            return Err(ScheduleError::DesignFails {
                lambda,
                radius: here.closed_loop_radius,
                peak: here.sensitivity_peak,
                bound,
                factor: SENSITIVITY_FACTOR,
            });
        }
        // Take over at the last grid λ where the old controller passed, if the new one passes
        // there too (an overlap at the switch); else at this λ.
        let mut from = lambda;
        if let (Some((gp, bp)), Some(last)) = (&previous, checks.last().copied()) {
            let back = check_point(gp, *bp, last.lambda, &k, lambda)?;
            if back.passes && last.lambda > entries.last().map_or(-1.0, |e| e.from) {
                from = last.lambda;
                *checks.last_mut().expect("a last check") = back;
            }
        }
        entries.push(ScheduleEntry {
            from: if entries.is_empty() { 0.0 } else { from },
            designed_at: lambda,
            controller: ControllerFile::new(&k, info),
        });
        checks.push(here);
        current = Some((k, lambda));
        previous = Some((g, bound));
    }
    let file = GainSchedule {
        kind: KIND.into(),
        variable: "aero.lambda".into(),
        rule: "piecewise-constant".into(),
        dt: scenario.sampling.dt,
        entries,
    };
    Ok((Schedule::new(file)?, checks))
}

/// The frozen-λ check of `schedule` on `scenario`'s full model at every λ of `grid`.
pub fn check_schedule(
    scenario: &Scenario,
    schedule: &Schedule,
    grid: &[f64],
) -> Result<Vec<SchedulePoint>, ScheduleError> {
    grid.iter()
        .map(|&lambda| {
            let (g, bound) = full_model_at(scenario, lambda)?;
            let i = schedule.active(lambda);
            let at = schedule.file.entries[i].designed_at;
            check_point(&g, bound, lambda, &schedule.controllers[i], at)
        })
        .collect()
}

/// The columns of [`SchedulePoint::csv_row`].
pub const CHECK_COLUMNS: &str = "lambda,designed_at,radius,sensitivity_peak,bound,ratio,passes";

impl SchedulePoint {
    /// The point as a CSV row of [`CHECK_COLUMNS`] (`passes` as 0/1), no newline.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{},{}",
            self.lambda,
            self.designed_at,
            self.closed_loop_radius,
            self.sensitivity_peak,
            self.sensitivity_bound,
            self.ratio,
            self.passes as u8
        )
    }
}

/// CSV of a check: [`CHECK_COLUMNS`], one row per point.
pub fn checks_csv(points: &[SchedulePoint]) -> String {
    let mut s = format!("{CHECK_COLUMNS}\n");
    for p in points {
        s.push_str(&p.csv_row());
        s.push('\n');
    }
    s
}

/// Whether the JSON file at `path` is a schedule (its `kind` is [`KIND`]) rather than one
/// controller; unreadable files are left to the controller reader's error.
pub fn is_schedule_file(path: &std::path::Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("kind").and_then(|k| k.as_str()) == Some(KIND))
}

/// The frozen-λ verdict of a schedule over a grid (`aeroctl schedule`, `aeroctl flutter
/// --controller SCHEDULE`).
#[derive(Debug, Clone, Serialize)]
pub struct ScheduleCheck {
    /// `(from, designed_at, controller states)` of each entry.
    pub entries: Vec<(f64, f64, usize)>,
    pub points: Vec<SchedulePoint>,
    /// Every grid point stable with ‖S‖∞ ≤ 2 max(1, bound).
    pub all_pass: bool,
    /// The largest closed-loop spectral radius and ‖S‖∞ / max(1, bound) over the grid.
    pub worst_radius: f64,
    pub worst_ratio: f64,
}

impl ScheduleCheck {
    pub fn new(schedule: &Schedule, points: Vec<SchedulePoint>) -> Self {
        let worst = |f: fn(&SchedulePoint) -> f64| points.iter().map(f).fold(0.0, f64::max);
        Self {
            entries: schedule
                .file
                .entries
                .iter()
                .zip(&schedule.controllers)
                .map(|(e, k)| (e.from, e.designed_at, k.nstates()))
                .collect(),
            all_pass: points.iter().all(|p| p.passes),
            worst_radius: worst(|p| p.closed_loop_radius),
            worst_ratio: worst(|p| p.ratio),
            points,
        }
    }
}

impl std::fmt::Display for ScheduleCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "gain schedule over aero.lambda: {} controllers, piecewise constant",
            self.entries.len()
        )?;
        for (from, at, n) in &self.entries {
            writeln!(
                f,
                "  from lambda {from:>8.2}: designed at {at:>8.2}, {n} states"
            )?;
        }
        let (lo, hi) = (
            self.points.first().map_or(0.0, |p| p.lambda),
            self.points.last().map_or(0.0, |p| p.lambda),
        );
        writeln!(
            f,
            "frozen-lambda check on the full linearized FEM, {} points over [{lo}, {hi}]: \
             largest spectral radius {:.6}, largest ||S||inf / max(1, bound) {:.3} (target <= {SENSITIVITY_FACTOR})",
            self.points.len(),
            self.worst_radius,
            self.worst_ratio
        )?;
        match self.points.iter().find(|p| !p.passes) {
            None => writeln!(f, "  every point stable and within the target"),
            Some(p) => writeln!(
                f,
                "  FAILS at lambda = {}: spectral radius {:.6}, ||S||inf = {:.4}, bound {:.4}",
                p.lambda, p.closed_loop_radius, p.sensitivity_peak, p.sensitivity_bound
            ),
        }
    }
}
