//! Linear-systems algorithms hinf needs beyond what `lti` provides.
//!
//! TODO: move to lti. `lti::dare` rejects solutions whose backward error stays above √ε;
//! near γ_opt the H∞ Z-equation is that ill-conditioned although the controller built from
//! it still verifies, so hinf falls back to this structure-preserving doubling solver that
//! *reports* its residual. If `lti::dare` gains an acceptance-threshold option, this module
//! can go.

mod dare;
mod stein;

pub use dare::{dare, dare_residual, DareFailure, DareSolution};
pub use stein::stein;
