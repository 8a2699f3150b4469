//! One controller over an envelope, judged on the full model (issue 26, item 3): a controller
//! designed over the models of `synthesis.robust_over` is checked on the exact ZOH linearized
//! FEM ([`crate::full_model::check_on_full_model`], every state kept) at every point of the
//! envelope's check grid ([`crate::envelope_grid`]: each design value and a grid between them).
//! Stable at a point means the closed loop's spectral radius is below 1; a controller unstable
//! at any point is not a robust design, whatever its design models say (`aeroctl design`
//! refuses it unless asked to keep it).
//!
//! The check is pointwise: stability between two check points is not proven, only sampled at
//! the grid's step (`synthesis.envelope_step`).

use crate::closed_loop_flutter::ClosedLoopFlutterError;
use crate::full_model::{check_on_full_model, FullModelCheck};
use crate::Scenario;
use lti::StateSpace;
use serde::Serialize;
use std::fmt;

/// The full-model check at one point of the envelope.
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopePoint {
    /// The key's value here (as TOML writes it).
    pub value: String,
    /// Whether it is one of `robust_over`'s design values.
    pub design: bool,
    #[serde(flatten)]
    pub check: FullModelCheck,
}

/// The check of one controller over the envelope of `synthesis.robust_over`.
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopeCheck {
    /// The key of `synthesis.robust_over`.
    pub key: String,
    /// Every check point, in ascending order of the key (design values in their given order
    /// when they are not numbers).
    pub points: Vec<EnvelopePoint>,
    /// Stable at every check point.
    pub stable: bool,
    /// How many check points are unstable.
    pub unstable_points: usize,
}

/// [`EnvelopeCheck`] of `k` over `scenario`'s `synthesis.robust_over` (`None` without it).
/// The points are checked in parallel and collected in grid order.
pub fn check_envelope(
    scenario: &Scenario,
    k: &StateSpace,
) -> Result<Option<EnvelopeCheck>, ClosedLoopFlutterError> {
    use rayon::prelude::*;
    let Some((key, grid)) = scenario.envelope_grid()? else {
        return Ok(None);
    };
    let points = grid
        .par_iter()
        .map(|p| {
            let s = scenario.with_value(&key, p.value.clone())?;
            Ok(EnvelopePoint {
                value: p.value.to_string(),
                design: p.design,
                check: check_on_full_model(&s, k)?,
            })
        })
        .collect::<Result<Vec<_>, ClosedLoopFlutterError>>()?;
    let unstable_points = points.iter().filter(|p| !p.check.stable).count();
    Ok(Some(EnvelopeCheck {
        key,
        stable: unstable_points == 0,
        unstable_points,
        points,
    }))
}

/// A controller that fails the envelope's check: where, and by how much.
#[derive(Debug, Clone, thiserror::Error)]
#[error(
    "the controller destabilizes the full linearized FEM ({full_order} states) at {unstable} of \
     the {points} check points of synthesis.robust_over ({key} = {values}); the largest \
     closed-loop spectral radius is {radius:.6} at {key} = {worst}"
)]
pub struct EnvelopeUnstable {
    pub key: String,
    pub full_order: usize,
    pub unstable: usize,
    pub points: usize,
    /// The unstable values (the first 8).
    pub values: String,
    /// Where the spectral radius is largest, and its value.
    pub worst: String,
    pub radius: f64,
}

impl EnvelopeCheck {
    /// `Err` naming the failing conditions and the largest spectral radius when the controller
    /// is unstable at any check point.
    pub fn require_stable(&self) -> Result<(), EnvelopeUnstable> {
        let Some(w) = self.worst_unstable() else {
            return Ok(());
        };
        Err(EnvelopeUnstable {
            key: self.key.clone(),
            full_order: w.check.full_order,
            unstable: self.unstable_points,
            points: self.points.len(),
            values: self.unstable_values(8),
            worst: w.value.clone(),
            radius: w.check.closed_loop_radius,
        })
    }

    /// The point where `measure` is largest (NaN-free: an unstable point's ∞ counts as largest).
    fn worst(&self, measure: impl Fn(&EnvelopePoint) -> f64) -> &EnvelopePoint {
        self.points
            .iter()
            .max_by(|a, b| measure(a).total_cmp(&measure(b)))
            .expect("an envelope has at least two points")
    }

    /// The unstable point with the largest closed-loop spectral radius.
    pub fn worst_unstable(&self) -> Option<&EnvelopePoint> {
        (!self.stable).then(|| self.worst(|p| p.check.closed_loop_radius))
    }

    /// The largest ‖S‖∞ over the check points (∞ when one is unstable).
    pub fn max_sensitivity(&self) -> &EnvelopePoint {
        self.worst(|p| p.check.sensitivity_peak)
    }

    /// The unstable check points' values, as a list (at most `n`, then "…").
    pub fn unstable_values(&self, n: usize) -> String {
        let bad: Vec<&str> = self
            .points
            .iter()
            .filter(|p| !p.check.stable)
            .map(|p| p.value.as_str())
            .collect();
        let mut list = bad.iter().take(n).copied().collect::<Vec<_>>().join(", ");
        if bad.len() > n {
            list.push_str(", ...");
        }
        list
    }
}

impl fmt::Display for EnvelopeCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (first, last) = (&self.points[0], &self.points[self.points.len() - 1]);
        write!(
            f,
            "envelope {} from {} to {} on the full linearized FEM, {} points ({} design values): ",
            self.key,
            first.value,
            last.value,
            self.points.len(),
            self.points.iter().filter(|p| p.design).count()
        )?;
        if let Some(w) = self.worst_unstable() {
            return writeln!(
                f,
                "UNSTABLE at {} of them ({}); largest closed-loop spectral radius {:.6} at {} = {}",
                self.unstable_points,
                self.unstable_values(8),
                w.check.closed_loop_radius,
                self.key,
                w.value
            );
        }
        let s = self.max_sensitivity();
        let r = self.worst(|p| p.check.closed_loop_radius);
        let dm = self.worst(|p| -p.check.disk_margin);
        writeln!(
            f,
            "stable at every point (largest spectral radius {:.6} at {} = {}); largest ||S||inf = {:.4} at {} = {}; \
             smallest disk margin {:.3} ({:.2} dB, {:.1} deg) at {} = {}",
            r.check.closed_loop_radius,
            self.key,
            r.value,
            s.check.sensitivity_peak,
            self.key,
            s.value,
            dm.check.disk_margin,
            dm.check.gain_margin_db,
            dm.check.phase_margin_deg,
            self.key,
            dm.value
        )
    }
}
