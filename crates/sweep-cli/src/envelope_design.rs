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
//!    ([`crate::envelope::check_envelope`], the grid of the *given* design values, fixed over
//!    the rounds);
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
    /// The point added after this round and why (none: the round passed, or the last round).
    pub added: Option<String>,
    pub violation: Option<Violation>,
}

/// The record of the refinement: every round, and which one was kept.
#[derive(Debug, Clone, Serialize)]
pub struct Refinement {
    pub key: String,
    pub rounds: Vec<Round>,
    /// Index into `rounds` of the controller returned.
    pub kept: usize,
    /// Whether the last round found no violation (the loop converged).
    pub converged: bool,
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
    let rounds = scenario.synthesis.envelope_refinement;
    let grid = scenario.envelope_grid()?;
    let (Some((key, grid)), true) = (grid, rounds > 0) else {
        let (m, d) = crate::design::design_linearized(scenario)?;
        return Ok((m, d, None));
    };
    let mut values = scenario.synthesis.robust_over[&key].clone();
    let mut given: Vec<StateSpace> = Vec::new();
    let mut record = Vec::new();
    let mut best: Option<(LinearizedModel, DesignReport)> = None;
    let mut converged = false;
    let mut kept = 0;
    for r in 0..=rounds {
        let at = scenario.edited(|e| {
            e.synthesis.robust_over = [(key.clone(), values.clone())].into();
            e.synthesis.envelope_step = None;
            e.synthesis.envelope_refinement = 0;
        })?;
        let (m, d) = crate::synthesis::design_linearized_from(
            &at,
            &crate::identification::model_at_order,
            &given,
        )?;
        // `scenario` has the envelope `grid` came from, so the check has its points
        let check = check_envelope(scenario, &d.controller)?.expect("an envelope");
        let design: Vec<bool> = grid.iter().map(|p| values.contains(&p.value)).collect();
        let found = violation(&check, &design);
        let s = check.max_sensitivity();
        let round = Round {
            design_values: values.iter().map(|v| v.to_string()).collect(),
            gamma: d.closed_loop_norm,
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
        rounds: record,
        kept,
        converged,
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
                (false, Some(r)) if r.added.is_none() && r.violation.is_none() => {
                    "stopped: unstable at design values only (nothing to add)"
                }
                _ => "stopped at synthesis.envelope_refinement",
            },
            self.kept + 1
        )?;
        for (i, r) in self.rounds.iter().enumerate() {
            write!(
                f,
                "  round {}: {} design values, gamma {:.4}, ",
                i + 1,
                r.design_values.len(),
                r.gamma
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
        Ok(())
    }
}
