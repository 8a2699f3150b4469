//! The model-based design path (`identification.method = "linearized"`, issue #15).
//!
//! The FEM is linearized about the undeformed state (with the aerodynamic stiffness and
//! damping of the piston theory the simulator integrates, `beam_fem::Model::linearize`),
//! discretized exactly with a zero-order hold at `sampling.dt` (`Model::discretize_zoh`), cut
//! to the control input, and reduced by balanced truncation of its stable part with the
//! unstable (flutter) part kept exactly (`lti::balanced_truncation_unstable`):
//!
//! $$G = G_u + G_s \;\to\; G_r = G_u + G_{s,r},\qquad
//!   \|G - G_r\|_\infty \le 2\sum_{i>r}\sigma_i(G_s).$$
//!
//! The order is `synthesis.order` when given (it must keep every unstable pole), otherwise
//! the unstable poles plus the stable states whose Hankel singular value exceeds
//! `identification.hsv_tolerance · σ₁`.

use crate::Scenario;
use beam_fem::Model;
use hinf::limits::{performance_limits, PerformanceLimits};
use lti::{StateSpace, TruncationOrder};
use serde::Serialize;

/// Errors of the linearized design model.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinearizedError {
    #[error(transparent)]
    Fem(#[from] beam_fem::FemError),
    #[error(transparent)]
    Lti(#[from] lti::LtiError),
    #[error(transparent)]
    Hinf(#[from] hinf::HinfError),
    #[error("synthesis.order = {order} is not allowed: {reason}")]
    Order { order: usize, reason: String },
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// A placement grid (`aeroctl limits --actuators/--sensors`) that cannot be evaluated.
    #[error("--{key}: {reason}")]
    Grid { key: String, reason: String },
    /// The ZOH model's transfer function vanishes to working precision (every Markov
    /// parameter below its rounding), so it has no zeros, limits or design.
    #[error(
        "the exact ZOH model from actuator.location = {actuator} m to sensor.location = {sensor} m \
         at sampling.dt = {dt} s is identically zero to working precision: expected a sampling.dt \
         of the order of the beam's periods"
    )]
    ZeroTransfer { actuator: f64, sensor: f64, dt: f64 },
}

/// The reduced linearized model and what the reduction kept.
#[derive(Debug, Clone, Serialize)]
pub struct LinearizedModel {
    /// States of the exact ZOH model (2 × FE DOFs).
    pub full_order: usize,
    /// States of the reduced design model.
    pub order: usize,
    /// Unstable poles of the ZOH model, kept exactly.
    pub unstable_order: usize,
    /// Hankel singular values of the stable part that were kept, descending.
    pub kept_hankel_singular_values: Vec<f64>,
    /// The largest discarded Hankel singular values (up to 5).
    pub discarded_hankel_singular_values: Vec<f64>,
    /// `2 Σ` of the discarded Hankel singular values: `‖G − G_r‖∞ ≤ error_bound` (m/N).
    pub error_bound: f64,
    /// Performance limits of the exact ZOH model (the design model's are in the design).
    pub full_limits: PerformanceLimits,
    #[serde(skip)]
    pub model: StateSpace,
    #[serde(skip)]
    pub full: StateSpace,
}

/// The exact ZOH model from the actuator force (N) to the measured displacement (m).
pub fn zoh_plant(scenario: &Scenario) -> Result<StateSpace, LinearizedError> {
    let zoh = Model::new(&scenario.model())?.discretize_zoh()?;
    let g = zoh.select(&[0], &[0])?;
    nonzero(&g, scenario.actuator.location, scenario.sensor.location)?;
    Ok(g)
}

/// `g` (the ZOH model from the actuator at `actuator` to the sensor at `sensor`) unless its
/// transfer function is zero to working precision ([`LinearizedError::ZeroTransfer`]; found by
/// the CLI fuzzer at `sampling.dt = 8e16`, where it ended in an error naming no key).
pub fn nonzero(g: &StateSpace, actuator: f64, sensor: f64) -> Result<(), LinearizedError> {
    if g.relative_degree()? > g.nstates() {
        return Err(LinearizedError::ZeroTransfer {
            actuator,
            sensor,
            dt: g.sample_time.dt(),
        });
    }
    Ok(())
}

/// Balanced truncation of the stable part of `full` (the unstable part kept); an order that
/// cannot be met is reported as `synthesis.order`'s.
fn truncate(
    full: &StateSpace,
    order: TruncationOrder,
) -> Result<lti::UnstableTruncation, LinearizedError> {
    lti::balanced_truncation_unstable(full, order).map_err(|e| match (order, e) {
        (TruncationOrder::Order(order), lti::LtiError::InvalidParameter { allowed, .. }) => {
            LinearizedError::Order {
                order,
                reason: format!("expected {allowed}"),
            }
        }
        (_, e) => LinearizedError::Lti(e),
    })
}

/// The reduced linearized design model of `scenario` (module docs).
pub fn linearized_model(scenario: &Scenario) -> Result<LinearizedModel, LinearizedError> {
    let full = zoh_plant(scenario)?;
    let order = match scenario.synthesis.order {
        Some(r) => TruncationOrder::Order(r),
        None => TruncationOrder::RelativeTolerance(scenario.identification.hsv_tolerance),
    };
    let t = truncate(&full, order)?;
    let unstable_order = t.unstable.nstates();
    let kept = t.reduced.nstates() - unstable_order;
    let hsv = &t.hankel_singular_values;
    Ok(LinearizedModel {
        full_order: full.nstates(),
        order: t.reduced.nstates(),
        unstable_order,
        kept_hankel_singular_values: hsv[..kept].to_vec(),
        discarded_hankel_singular_values: hsv[kept..].iter().take(5).copied().collect(),
        error_bound: t.error_bound,
        full_limits: performance_limits(&full)?,
        model: t.reduced,
        full,
    })
}

/// The aeroelastic plant as a system to design on with any tool (Python's
/// `aeroctl.linearize`): inputs `[u]` (actuator force, N) or `[u, w]` (with the disturbance
/// load's channel), output the measured displacement (m); continuous (`Model::linearize`) or
/// the exact ZOH at `sampling.dt`; reduced to `order` states by balanced truncation of the
/// stable part (the unstable part kept exactly) when an order is given.
#[derive(Debug, Clone, Serialize)]
pub struct LinearizedPlant {
    /// States of the unreduced model (2 × FE DOFs).
    pub full_order: usize,
    pub order: usize,
    /// `‖G − G_r‖∞ ≤ error_bound` of the reduction (0 without one).
    pub error_bound: f64,
    /// Unstable poles, non-minimum-phase zeros and the ‖S‖∞, ‖T‖∞ bounds of the control
    /// channel `u → y` (of the returned, possibly reduced, system).
    pub limits: PerformanceLimits,
    #[serde(skip)]
    pub sys: StateSpace,
}

/// [`LinearizedPlant`] of `scenario`.
pub fn linearized_plant(
    scenario: &Scenario,
    discrete: bool,
    order: Option<usize>,
    disturbance: bool,
) -> Result<LinearizedPlant, LinearizedError> {
    let model = Model::new(&scenario.model())?;
    let both = if discrete {
        model.discretize_zoh()?
    } else {
        model.linearize()?
    };
    let inputs: &[usize] = if disturbance { &[0, 1] } else { &[0] };
    let full = both.select(inputs, &[0])?;
    let (sys, error_bound) = match order {
        None => (full.clone(), 0.0),
        Some(r) => {
            let t = truncate(&full, TruncationOrder::Order(r))?;
            (t.reduced, t.error_bound)
        }
    };
    // the limits' zero computation on the balanced realization: the unscaled continuous FEM
    // spreads its entries over decades (stiffness / mass ~ 1e8 s⁻²) and its zeros are lost
    let (control, _) = lti::balance_states(&sys.select(&[0], &[0])?);
    Ok(LinearizedPlant {
        full_order: full.nstates(),
        order: sys.nstates(),
        error_bound,
        limits: performance_limits(&control)?,
        sys,
    })
}
