//! One controller over an envelope, refined on the full model (issue 26, item 3): an
//! active-set (cutting-plane) loop around the fixed-order design of `synthesis.robust_over`.
//!
//! A design over the reduced models at the design values $v_1, \dots, v_m$ only sees those
//! conditions: between them, on the full linearized FEM, the loop can be unstable or its
//! ‖S‖∞ well above the design values' (session 12: 8.02 at λ = 170 against 6.43 at the
//! design values λ = 0, 100, …, 400). Each round here
//!
//! 1. designs one controller $K_r$ on the reduced ZOH models at the current design set
//!    $V_r$, the search started from $K_{r-1}$ besides its own starts (`hinfstruct_from`);
//! 2. checks $K_r$ on the full linearized FEM at every point of the envelope's check grid
//!    ([`crate::envelope::check_envelope`], the grid of the *given* design values and
//!    `synthesis.envelope_range`, fixed over the rounds);
//! 3. judges it: the grid point outside $V_r$ with the largest closed-loop spectral radius,
//!    when one is unstable; else the one with the largest ‖S‖∞, when that exceeds
//!    $(1 + \sigma) \max_{v \in V_r} \|S_v\|_\infty$ ([`SENSITIVITY_SLACK`] $= \sigma$), the
//!    design values' own peak on the full model. That point joins the design set,
//!    $V_{r+1} = V_r \cup \{v^\*\}$; without one the loop ends — converged when the loop is
//!    stable at every grid point, not when it is unstable at design values only: there the
//!    reduced model itself misses the instability (measured at λ = 0, whose model keeps 10–12
//!    states at the default tolerance 1e-3: a finer `identification.hsv_tolerance` is the
//!    remedy, not one more point).
//!
//! With `synthesis.envelope_continuation = τ_c` the first round's search has one more start: the
//! controller $K_0$ of a first design over the given values on the coarser reduced models of
//! Hankel tolerance $τ_c$ (fewer states, so cheaper, and a different landscape): a
//! continuation in the model fidelity. The search is a descent from every start it keeps, so
//! round 1's γ on the fine models is at most $\max_v \|T_{zw}(K_0, v)\|_\infty$ there. It
//! is aimed at the poor local optima the fine models' search finds from its own starts
//! (measured at tip/tip: γ = 9.36 on the 1e-4 models, where the 1e-3 models reached 3.44).
//!
//! With `synthesis.envelope_range = [a, b]` the check grid covers $[a, b]$ beyond the design
//! values, so the rounds grow the envelope from where the given values' design holds: a
//! continuation in the envelope's extent, each added point's search started from the last
//! controller. A round whose search stabilizes no controller on its design set ends the loop
//! ([`Refinement::unstabilized`]), the rounds before it standing.
//!
//! After `synthesis.envelope_refinement` rounds at most, the controller kept is the best
//! verified one of all rounds: the fewest unstable grid points, then the smallest largest
//! spectral radius (when unstable) or the smallest largest ‖S‖∞ (when stable), ties to the
//! earlier round. Every step is deterministic (the search is, and the judgement is a
//! function of the check), so the controller has the same bits on any number of threads.
//! The caller still checks the kept controller over the grid and refuses it when unstable:
//! the refinement improves the design, it proves nothing between grid points.

use crate::closed_loop_flutter::ClosedLoopFlutterError;
use crate::envelope::{check_envelope, EnvelopeCheck};
use crate::linearized::LinearizedModel;
use crate::synthesis::{DesignError, DesignReport};
use crate::Scenario;
use lti::StateSpace;
use serde::Serialize;
use std::fmt;

/// σ of the module docs: a grid point whose ‖S‖∞ on the full model is within 5 % of the
/// design values' largest is not added (the reduced models' own error at the design values is
/// of this order: ‖S‖∞ on the reduced and the full model differ by up to ~2 % there).
pub const SENSITIVITY_SLACK: f64 = 0.05;

/// Errors of the refined envelope design.
#[derive(Debug, thiserror::Error)]
pub enum EnvelopeDesignError {
    #[error(transparent)]
    Design(#[from] DesignError),
    #[error(transparent)]
    Check(#[from] ClosedLoopFlutterError),
    #[error(transparent)]
    Scenario(#[from] crate::ScenarioError),
}

/// Why a round's controller was not accepted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Violation {
    /// The loop is unstable there (spectral radius ≥ 1).
    Unstable { radius: f64 },
    /// Stable everywhere, but ‖S‖∞ there exceeds (1 + σ) × the design values' largest.
    Sensitivity { peak: f64, design_peak: f64 },
}

/// One round of the refinement.
#[derive(Debug, Clone, Serialize)]
pub struct Round {
    /// The design values of this round's search (the given ones, then the added ones).
    pub design_values: Vec<String>,
    /// Largest ‖T_zw‖∞ over the design models.
    pub gamma: f64,
    /// Unstable check points on the full model, and the largest spectral radius over all.
    pub unstable_points: usize,
    pub worst_radius: f64,
    /// Largest ‖S‖∞ on the full model over the grid (∞ when unstable) and where.
    pub max_sensitivity: f64,
    pub max_sensitivity_at: String,
    /// The start of the fixed-order search that won (`given`: a controller passed in, the
    /// last round's or the continuation's).
    pub winning_start: String,
    /// The smallest γ the search reached from a given start (none: no start was given, or
    /// the search skipped it); the round's γ is the best of all starts, so at most this.
    pub given_gamma: Option<f64>,
    /// The point added after this round and why (none: the round passed, or the last round).
    pub added: Option<String>,
    pub violation: Option<Violation>,
}

/// The record of the refinement: every round, and which one was kept.
#[derive(Debug, Clone, Serialize)]
pub struct Refinement {
    pub key: String,
    /// The continuation's first design (`synthesis.envelope_continuation`), when set.
    pub continuation: Option<Continuation>,
    pub rounds: Vec<Round>,
    /// Index into `rounds` of the controller returned.
    pub kept: usize,
    /// Whether the last round found no violation (the loop converged).
    pub converged: bool,
    /// The design that ended the loop without a controller, when one did: the point added
    /// last could not be stabilized together with the others from any start.
    pub unstabilized: Option<Unstabilized>,
}

/// A round whose fixed-order search found no controller stabilizing every design model.
#[derive(Debug, Clone, Serialize)]
pub struct Unstabilized {
    pub design_values: Vec<String>,
    /// The smallest largest closed-loop spectral radius over the design models it reached.
    pub best_radius: f64,
}

/// The first design of the continuation in the model fidelity (module docs).
#[derive(Debug, Clone, Serialize)]
pub struct Continuation {
    /// Its Hankel tolerance (`synthesis.envelope_continuation`).
    pub hsv_tolerance: f64,
    /// Its largest ‖T_zw‖∞ over its own (coarse) design models.
    pub gamma: f64,
    /// The orders of those models.
    pub model_orders: Vec<usize>,
}

/// The continuation's first design (module docs) of the envelope `key` over `values`: the
/// design of `scenario` at those values on the reduced models of Hankel tolerance
/// `synthesis.envelope_continuation`, unrefined; `None` when it is off.
pub fn continuation_design(
    scenario: &Scenario,
    key: &str,
    values: &[toml::Value],
) -> Result<Option<DesignReport>, EnvelopeDesignError> {
    let Some(tolerance) = scenario.synthesis.continuation_tolerance() else {
        return Ok(None);
    };
    let coarse = at_values(scenario, key, values, Some(tolerance))?;
    let (_, d) = crate::synthesis::design_linearized_from(
        &coarse,
        &crate::identification::model_at_order,
        &[],
    )?;
    Ok(Some(d))
}

/// `scenario` designing over `key = values` only (no check grid, no refinement, no
/// continuation), on models of Hankel tolerance `tolerance` when given.
fn at_values(
    scenario: &Scenario,
    key: &str,
    values: &[toml::Value],
    tolerance: Option<f64>,
) -> Result<Scenario, crate::ScenarioError> {
    scenario.edited(|e| {
        e.synthesis.robust_over = [(key.to_string(), values.to_vec())].into();
        e.synthesis.envelope_step = None;
        e.synthesis.envelope_range = None;
        e.synthesis.envelope_refinement = 0;
        e.synthesis.envelope_continuation = None;
        if let Some(t) = tolerance {
            e.identification.hsv_tolerance = t;
        }
    })
}

/// The grid point to add after a check, and why: module docs, step 3. `design[i]` says
/// whether grid point `i` is in the current design set (it is never added again).
pub fn violation(check: &EnvelopeCheck, design: &[bool]) -> Option<(usize, Violation)> {
    let outside = || check.points.iter().enumerate().filter(|(i, _)| !design[*i]);
    let largest = |m: &dyn Fn(usize) -> f64| {
        outside()
            .map(|(i, _)| (i, m(i)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    if !check.stable {
        let radius = |i: usize| check.points[i].check.closed_loop_radius;
        return largest(&radius)
            .filter(|&(_, r)| r >= 1.0)
            .map(|(i, radius)| (i, Violation::Unstable { radius }));
    }
    let design_peak = check
        .points
        .iter()
        .zip(design)
        .filter(|(_, &d)| d)
        .map(|(p, _)| p.check.sensitivity_peak)
        .fold(0.0, f64::max);
    let peak = |i: usize| check.points[i].check.sensitivity_peak;
    largest(&peak)
        .filter(|&(_, s)| s > (1.0 + SENSITIVITY_SLACK) * design_peak)
        .map(|(i, peak)| (i, Violation::Sensitivity { peak, design_peak }))
}

/// [`Round::given_gamma`] of a design's fixed-order search.
fn given_gamma(d: &DesignReport) -> Option<f64> {
    d.fixed_order
        .iter()
        .flat_map(|f| &f.starts)
        .filter(|s| matches!(s.kind, hinf::fixed_order::StartKind::Given { .. }))
        .map(|s| s.gamma)
        .min_by(f64::total_cmp)
}

/// The order in which rounds are preferred (module docs): smaller is better.
fn score(r: &Round) -> (usize, f64) {
    if r.unstable_points > 0 {
        (r.unstable_points, r.worst_radius)
    } else {
        (0, r.max_sensitivity)
    }
}

/// The design of `scenario` on the model-based path, refined over its envelope when
/// `synthesis.envelope_refinement > 0` (module docs); otherwise
/// [`crate::design::design_linearized`] as it is, with no refinement record.
pub fn design_linearized(
    scenario: &Scenario,
) -> Result<(LinearizedModel, DesignReport, Option<Refinement>), EnvelopeDesignError> {
    design_linearized_from(scenario, &[])
}

/// [`design_linearized`] with `start` among the starts of the fixed-order search (of round 1
/// when refined): controllers of `synthesis.controller_order` states at the scenario's sample
/// time, e.g. an earlier design over a smaller envelope (`aeroctl design --start`), so that
/// an envelope can be grown across runs as the refinement grows it within one.
pub fn design_linearized_from(
    scenario: &Scenario,
    start: &[StateSpace],
) -> Result<(LinearizedModel, DesignReport, Option<Refinement>), EnvelopeDesignError> {
    let rounds = scenario.synthesis.envelope_refinement;
    let grid = scenario.envelope_grid()?;
    let (Some((key, grid)), true) = (grid, rounds > 0) else {
        let (m, d) = crate::synthesis::design_linearized_from(
            scenario,
            &crate::identification::model_at_order,
            start,
        )?;
        return Ok((m, d, None));
    };
    let mut values = scenario.synthesis.robust_over[&key].clone();
    let first = continuation_design(scenario, &key, &values)?;
    let continuation = first.as_ref().map(|d| Continuation {
        hsv_tolerance: scenario
            .synthesis
            .continuation_tolerance()
            .unwrap_or(f64::NAN),
        gamma: d.closed_loop_norm,
        model_orders: d
            .fixed_order
            .iter()
            .flat_map(|f| f.models.iter().map(|m| m.model_order))
            .collect(),
    });
    let mut given: Vec<StateSpace> = first.into_iter().map(|d| d.controller).collect();
    given.extend(start.iter().cloned());
    let mut record = Vec::new();
    let mut best: Option<(LinearizedModel, DesignReport)> = None;
    let mut converged = false;
    let mut kept = 0;
    let mut unstabilized = None;
    for r in 0..=rounds {
        let at = at_values(scenario, &key, &values, None)?;
        let designed = crate::synthesis::design_linearized_from(
            &at,
            &crate::identification::model_at_order,
            &given,
        );
        let (m, d) = match designed {
            // a point added after round 1 that no start stabilizes with the others: the
            // rounds so far are the answer (the best of them is kept and judged as usual)
            Err(DesignError::Hinf(hinf::HinfError::NoStabilizingController {
                best_spectral_radius,
                ..
            })) if r > 0 => {
                unstabilized = Some(Unstabilized {
                    design_values: values.iter().map(|v| v.to_string()).collect(),
                    best_radius: best_spectral_radius,
                });
                break;
            }
            other => other?,
        };
        // `scenario` has the envelope `grid` came from, so the check has its points
        let check = check_envelope(scenario, &d.controller)?.expect("an envelope");
        let design: Vec<bool> = grid.iter().map(|p| values.contains(&p.value)).collect();
        let found = violation(&check, &design);
        let s = check.max_sensitivity();
        let round = Round {
            design_values: values.iter().map(|v| v.to_string()).collect(),
            gamma: d.closed_loop_norm,
            winning_start: d
                .fixed_order
                .as_ref()
                .map_or(String::new(), |f| f.winning_start.clone()),
            given_gamma: given_gamma(&d),
            unstable_points: check.unstable_points,
            worst_radius: check
                .points
                .iter()
                .map(|p| p.check.closed_loop_radius)
                .fold(0.0, f64::max),
            max_sensitivity: s.check.sensitivity_peak,
            max_sensitivity_at: s.value.clone(),
            added: found
                .filter(|_| r < rounds)
                .map(|(i, _)| grid[i].value.to_string()),
            violation: found.map(|(_, v)| v),
        };
        // the first of the best scores is kept
        if record.iter().all(|old| score(&round) < score(old)) {
            kept = record.len();
            best = Some((m, d.clone()));
        }
        record.push(round);
        let Some((i, _)) = found else {
            // unstable at design values only: the reduced models there miss it, and adding
            // them again would change nothing, so the loop ends unconverged
            converged = check.stable;
            break;
        };
        values.push(grid[i].value.clone());
        given = vec![d.controller];
    }
    let (m, d) = best.expect("at least one round");
    let refinement = Refinement {
        key,
        continuation,
        rounds: record,
        kept,
        converged,
        unstabilized,
    };
    Ok((m, d, Some(refinement)))
}

impl fmt::Display for Refinement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "envelope refinement over {}: {} rounds, {}; kept round {}",
            self.key,
            self.rounds.len(),
            match (self.converged, self.rounds.last()) {
                (true, _) => "no violation left on the check grid",
                _ if self.unstabilized.is_some() => {
                    "stopped: the last point added could not be stabilized with the others"
                }
                (false, Some(r)) if r.added.is_none() && r.violation.is_none() => {
                    "stopped: unstable at design values only (nothing to add)"
                }
                _ => "stopped at synthesis.envelope_refinement",
            },
            self.kept + 1
        )?;
        if let Some(c) = &self.continuation {
            writeln!(
                f,
                "  continuation: first design at hsv tolerance {:e} (model orders {:?}), gamma {:.4}",
                c.hsv_tolerance, c.model_orders, c.gamma
            )?;
        }
        for (i, r) in self.rounds.iter().enumerate() {
            write!(
                f,
                "  round {}: {} design values, gamma {:.4} (start {}), ",
                i + 1,
                r.design_values.len(),
                r.gamma,
                r.winning_start
            )?;
            if r.unstable_points > 0 {
                write!(
                    f,
                    "UNSTABLE at {} grid points (largest radius {:.6})",
                    r.unstable_points, r.worst_radius
                )?;
            } else {
                write!(
                    f,
                    "stable (largest radius {:.6}), largest ||S||inf {:.4} at {} = {}",
                    r.worst_radius, r.max_sensitivity, self.key, r.max_sensitivity_at
                )?;
            }
            match &r.added {
                Some(v) => writeln!(f, "; adds {} = {v}", self.key)?,
                None => writeln!(f)?,
            }
        }
        if let Some(u) = &self.unstabilized {
            writeln!(
                f,
                "  round {}: {} design values, no stabilizing controller (best largest radius {:.6})",
                self.rounds.len() + 1,
                u.design_values.len(),
                u.best_radius
            )?;
        }
        Ok(())
    }
}
