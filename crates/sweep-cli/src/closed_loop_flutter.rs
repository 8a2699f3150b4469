//! Closed-loop flutter analysis (`aeroctl flutter --controller FILE`, issue #15).
//!
//! At each λ the sampled-data loop is linear and time invariant at the samples: the exact ZOH
//! model of the linearized FEM $(A, B, C)$ ([`crate::linearized::zoh_plant`]) with the discrete
//! controller $(A_K, B_K, C_K, D_K)$, `u = K y`:
//!
//! $$A_{cl} = \begin{bmatrix} A + B D_K C & B C_K \\ B_K C & A_K \end{bmatrix},$$
//!
//! stable iff its spectral radius is below 1. The closed-loop flutter boundary is the edge of
//! the stable λ-interval that contains the scenario's λ (found on the grid, refined by
//! bisection). The loop's robustness is its symmetric disk margin (Blight, Dailey & Gangsaas;
//! Seiler, Packard & Gahinet 2020): with $S = (1 + L)^{-1}$, $L = -GK$,
//!
//! $$\alpha = 1/\|S - \tfrac12\|_\infty,\qquad
//!   \text{GM} = 20\log_{10}\frac{1 + \alpha/2}{1 - \alpha/2}\ \text{dB},\qquad
//!   \text{PM} = 2\arctan(\alpha/2),$$
//!
//! every simultaneous gain and phase variation inside that disk keeps the loop stable. The
//! robust flutter speed (Theis & Seiler's definition) is where the margins first fall below
//! 6 dB or 45° on the way out of the stable interval.

use crate::design::loop_sensitivity;
use crate::linearized::{zoh_plant, LinearizedError};
use crate::Scenario;
use lti::StateSpace;
use serde::Serialize;
use std::fmt;

/// Disk-margin thresholds of the robust flutter speed: 6 dB and 45°.
pub const GAIN_MARGIN_DB: f64 = 6.0;
pub const PHASE_MARGIN_DEG: f64 = 45.0;

/// Closed loops with spectral radius within this of 1 are on the flutter boundary (α = 0).
const BOUNDARY_RADIUS_TOL: f64 = 1e-9;

/// Errors of the closed-loop flutter analysis.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClosedLoopFlutterError {
    #[error(transparent)]
    Linearized(#[from] LinearizedError),
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    #[error(transparent)]
    Scenario(#[from] crate::ScenarioError),
    #[error(transparent)]
    Controller(#[from] crate::controller::ControllerError),
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
    #[error("{name} = {value} is not allowed: {allowed}")]
    Invalid {
        name: String,
        value: String,
        allowed: String,
    },
}

/// The loop at one λ.
#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoopPoint {
    pub lambda: f64,
    /// Spectral radius of the open-loop ZOH model.
    pub open_loop_radius: f64,
    /// Spectral radius of the sampled closed loop (< 1: stable).
    pub closed_loop_radius: f64,
    /// Symmetric disk margin α (0 when the loop is unstable).
    pub disk_margin: f64,
    pub gain_margin_db: f64,
    pub phase_margin_deg: f64,
    /// Closed-loop eigenvalues as continuous-time equivalents `ln(z)/T_s`, `(Re, Im)` rad/s
    /// with Im ≥ 0, the slowest-decaying 8 (the trace beside the open-loop one).
    pub eigenvalues: Vec<(f64, f64)>,
}

/// Result of [`closed_loop_flutter`].
#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoopFlutter {
    /// λ of the scenario (where the controller must work).
    pub design_lambda: f64,
    /// Whether the loop is stable at the design λ.
    pub stable_at_design: bool,
    /// The loop at the design λ (its disk margins: when they are below 6 dB / 45° there is no
    /// robust interval around the design λ).
    pub at_design: ClosedLoopPoint,
    /// Edges of the stable λ-interval containing the design λ (None: stable to the grid's end).
    pub critical_lambda_below: Option<f64>,
    pub critical_lambda_above: Option<f64>,
    /// Edges of the interval where the disk margins stay ≥ 6 dB and ≥ 45°.
    pub robust_lambda_below: Option<f64>,
    pub robust_lambda_above: Option<f64>,
    pub trace: Vec<ClosedLoopPoint>,
}

fn at_lambda(scenario: &Scenario, lambda: f64) -> Result<Scenario, ClosedLoopFlutterError> {
    let mut s = scenario.clone();
    s.aero.lambda = Some(lambda);
    s.validate()?;
    Ok(s)
}

fn radius(sys: &StateSpace) -> Result<f64, lti::LtiError> {
    sys.stability_measure()
}

fn point(
    scenario: &Scenario,
    k: &StateSpace,
    lambda: f64,
) -> Result<ClosedLoopPoint, ClosedLoopFlutterError> {
    let s = at_lambda(scenario, lambda)?;
    let g = zoh_plant(&s)?;
    let cl = loop_sensitivity(&g, k).map_err(crate::design::DesignError::from)?;
    let closed_loop_radius = radius(&cl)?;
    let dt = g.dt();
    let mut eigenvalues: Vec<(f64, f64)> = cl
        .poles()?
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let l = z.ln();
            (l.re / dt, l.im / dt)
        })
        .collect();
    eigenvalues.sort_by(|a, b| b.0.total_cmp(&a.0));
    eigenvalues.truncate(8);
    // On the boundary S has a pole on the unit circle, ‖S‖∞ = ∞ and α = 0; within 1e-9 of it
    // (the end of the bisection) the norm's frequency evaluation is singular to working
    // precision, so α is taken as its limit 0 there.
    let disk_margin = if closed_loop_radius < 1.0 - BOUNDARY_RADIUS_TOL {
        disk_margin_of(&cl).map_err(|e| ClosedLoopFlutterError::Invalid {
            name: "disk margin".into(),
            value: format!("λ = {lambda} (closed-loop spectral radius {closed_loop_radius})"),
            allowed: e.to_string(),
        })?
    } else {
        0.0
    };
    let (gain_margin_db, phase_margin_deg) = disk_margins(disk_margin);
    Ok(ClosedLoopPoint {
        lambda,
        open_loop_radius: radius(&g)?,
        closed_loop_radius,
        disk_margin,
        gain_margin_db,
        phase_margin_deg,
        eigenvalues,
    })
}

/// Symmetric disk margin α = 1/‖S − ½‖∞ of the loop `u = K y` on `g` (0 when unstable).
pub fn disk_margin(g: &StateSpace, k: &StateSpace) -> Result<f64, ClosedLoopFlutterError> {
    let s = loop_sensitivity(g, k).map_err(crate::design::DesignError::from)?;
    if !s.is_stable()? {
        return Ok(0.0);
    }
    Ok(disk_margin_of(&s)?)
}

/// Relative accuracy of ‖S − ½‖∞ in [`disk_margin_of`]: the robust-flutter edges are bisected
/// to 1e-9 of their bracket on thresholds of α, so α is computed to the same relative
/// accuracy (the one disk-margin computation of the crate: the robust actuator-location study
/// reads it too).
pub const DISK_MARGIN_REL_TOL: f64 = 1e-9;

/// α = 1/‖S − ½‖∞ from a stable sensitivity `s` (SISO).
pub fn disk_margin_of(s: &StateSpace) -> Result<f64, lti::LtiError> {
    let shifted = StateSpace::new(
        s.a.clone(),
        s.b.clone(),
        s.c.clone(),
        lti::Mat::from_fn(1, 1, |_, _| s.d[(0, 0)] - 0.5),
        s.sample_time,
    )?;
    Ok(1.0 / lti::hinf_norm(&shifted, DISK_MARGIN_REL_TOL)?.value)
}

/// Disk-based gain margin (dB) and phase margin (degrees) of a disk margin α.
pub fn disk_margins(alpha: f64) -> (f64, f64) {
    if alpha.is_nan() || alpha <= 0.0 {
        return (0.0, 0.0);
    }
    let gm = if alpha >= 2.0 {
        f64::INFINITY
    } else {
        20.0 * ((1.0 + alpha / 2.0) / (1.0 - alpha / 2.0)).log10()
    };
    (gm, (2.0 * (alpha / 2.0).atan()).to_degrees())
}

fn robust(p: &ClosedLoopPoint) -> bool {
    p.closed_loop_radius < 1.0
        && p.gain_margin_db >= GAIN_MARGIN_DB
        && p.phase_margin_deg >= PHASE_MARGIN_DEG
}

/// The closed-loop flutter analysis of `k` on `scenario` over the ascending grid `lambdas`
/// (which must contain a point on each side of the scenario's λ to find both edges).
pub fn closed_loop_flutter(
    scenario: &Scenario,
    k: &StateSpace,
    lambdas: &[f64],
) -> Result<ClosedLoopFlutter, ClosedLoopFlutterError> {
    let design_lambda = scenario
        .aero
        .lambda
        .ok_or_else(|| ClosedLoopFlutterError::Invalid {
            name: "aero.lambda".into(),
            value: "none".into(),
            allowed:
                "the closed-loop flutter analysis sweeps Dowell's λ: give aero.lambda, aero.mu"
                    .into(),
        })?;
    if !scenario.aero.enabled {
        return Err(ClosedLoopFlutterError::Invalid {
            name: "aero.enabled".into(),
            value: "false".into(),
            allowed: "true (the closed-loop flutter analysis needs the aerodynamic load)".into(),
        });
    }
    crate::controller::RunningController::new(k.clone(), scenario.sampling.dt)?;
    for w in lambdas.windows(2) {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(ClosedLoopFlutterError::Invalid {
                name: "flutter lambdas".into(),
                value: format!("{} after {}", w[1], w[0]),
                allowed: "an ascending grid".into(),
            });
        }
    }
    // The points are independent: computed in parallel, and the first error in grid order is
    // the one reported, as in a sequential pass.
    use rayon::prelude::*;
    let (trace, here) = rayon::join(
        || {
            lambdas
                .par_iter()
                .map(|&l| point(scenario, k, l))
                .collect::<Vec<_>>()
        },
        || point(scenario, k, design_lambda),
    );
    let trace = trace.into_iter().collect::<Result<Vec<_>, _>>()?;
    let here = here?;
    let stable_at_design = here.closed_loop_radius < 1.0;
    let stable = |p: &ClosedLoopPoint| p.closed_loop_radius < 1.0;
    // Edge of the set `ok` on the way out from the design λ, refined by bisection.
    let edge = |ok: &(dyn Fn(&ClosedLoopPoint) -> bool + Sync),
                upward: bool|
     -> Result<Option<f64>, ClosedLoopFlutterError> {
        if !ok(&here) {
            return Ok(None);
        }
        let outside = if upward {
            trace.iter().find(|p| p.lambda > design_lambda && !ok(p))
        } else {
            trace
                .iter()
                .rev()
                .find(|p| p.lambda < design_lambda && !ok(p))
        };
        let Some(out) = outside else { return Ok(None) };
        let (mut inside, mut outside) = (design_lambda, out.lambda);
        // 30 halvings: 1e-9 of the bracket.
        for _ in 0..30 {
            let mid = 0.5 * (inside + outside);
            if ok(&point(scenario, k, mid)?) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Ok(Some(0.5 * (inside + outside)))
    };
    // The four bisections are independent: run concurrently, their errors taken in the order
    // of the fields.
    let ((critical_below, critical_above), (robust_below, robust_above)) = rayon::join(
        || rayon::join(|| edge(&stable, false), || edge(&stable, true)),
        || rayon::join(|| edge(&robust, false), || edge(&robust, true)),
    );
    Ok(ClosedLoopFlutter {
        design_lambda,
        stable_at_design,
        critical_lambda_below: critical_below?,
        critical_lambda_above: critical_above?,
        robust_lambda_below: robust_below?,
        robust_lambda_above: robust_above?,
        at_design: here.clone(),
        trace,
    })
}

/// `aeroctl flutter --controller`: the open-loop flutter boundary beside the closed loop.
#[derive(Debug, Clone, Serialize)]
pub struct FlutterComparison {
    pub closed_loop: ClosedLoopFlutter,
    pub open_loop: beam_fem::FlutterResult,
}

/// The summary of `aeroctl flutter --controller`.
impl fmt::Display for FlutterComparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (open, closed) = (&self.open_loop, &self.closed_loop);
        let design = closed.design_lambda;
        let opt = |x: Option<f64>| x.map_or("none on the grid".to_string(), |v| format!("{v:.4}"));
        writeln!(
            f,
            "closed-loop flutter (ZOH linearized FEM + discrete controller)"
        )?;
        writeln!(
            f,
            "open-loop critical lambda        {}",
            opt(open.critical_lambda)
        )?;
        writeln!(
            f,
            "closed loop at lambda = {design}: {}",
            if closed.stable_at_design {
                "stable"
            } else {
                "UNSTABLE"
            }
        )?;
        writeln!(
            f,
            "disk margins at lambda = {design}: {:.2} dB, {:.1} deg (alpha = {:.4})",
            closed.at_design.gain_margin_db,
            closed.at_design.phase_margin_deg,
            closed.at_design.disk_margin
        )?;
        writeln!(
            f,
            "closed-loop stable interval      ({}, {})",
            opt(closed.critical_lambda_below),
            opt(closed.critical_lambda_above)
        )?;
        writeln!(
            f,
            "robust interval (>= {} dB, >= {} deg disk margins) ({}, {})",
            GAIN_MARGIN_DB,
            PHASE_MARGIN_DEG,
            opt(closed.robust_lambda_below),
            opt(closed.robust_lambda_above)
        )
    }
}
