//! Controller-order reduction by balanced truncation (lti) with the closed-loop effect.
//!
//! Balanced truncation of a stable controller keeps the `order` states with the largest
//! Hankel singular values; the error bound `‖K − K_r‖∞ ≤ 2 Σ_{i>order} σ_i` says nothing
//! about the closed loop, so the reduced controller is closed around the plant again and
//! its stability and H∞ norm are reported beside the full-order ones.

use crate::plant::GeneralizedPlant;
use crate::HinfError;
use lti::StateSpace;

/// A reduced controller and what it does to the closed loop.
#[derive(Debug, Clone)]
pub struct ReducedController {
    pub controller: StateSpace,
    pub hankel_singular_values: Vec<f64>,
    /// `2 Σ_{i>order} σ_i`, the open-loop error bound.
    pub error_bound: f64,
    pub closed_loop: StateSpace,
    pub closed_loop_stable: bool,
    /// ‖T_zw‖∞ with the reduced controller (`f64::INFINITY` if unstable).
    pub closed_loop_norm: f64,
    /// ‖T_zw‖∞ with the full controller, for comparison.
    pub full_order_norm: f64,
}

/// Reduce `k` (which must be stable) to `order` states and re-close the loop on `plant`.
pub fn reduce_controller(
    plant: &GeneralizedPlant,
    k: &StateSpace,
    order: usize,
) -> Result<ReducedController, HinfError> {
    if order > k.nstates() {
        return Err(HinfError::InvalidOption {
            name: "order".into(),
            value: order.to_string(),
            allowed: format!("<= the controller order {}", k.nstates()),
        });
    }
    let bt = lti::balanced_truncation(k, order)?;
    let error_bound = 2.0 * bt.hankel_singular_values.iter().skip(order).sum::<f64>();
    let full = plant.close_loop(k)?;
    let full_order_norm = if full.is_stable()? {
        lti::hinf_norm(&full, 1e-9)?.value
    } else {
        f64::INFINITY
    };
    let closed_loop = plant.close_loop(&bt.reduced)?;
    let closed_loop_stable = closed_loop.is_stable()?;
    let closed_loop_norm = if closed_loop_stable {
        lti::hinf_norm(&closed_loop, 1e-9)?.value
    } else {
        f64::INFINITY
    };
    Ok(ReducedController {
        controller: bt.reduced,
        hankel_singular_values: bt.hankel_singular_values,
        error_bound,
        closed_loop,
        closed_loop_stable,
        closed_loop_norm,
        full_order_norm,
    })
}
