//! Linear-systems algorithms hinf needs that were not yet in `lti` when hinf was written.
//!
//! TODO: move to lti. Everything here is independent of H∞ synthesis (DARE with
//! indefinite weight, norms, Gramians, interconnections, bilinear map, ZOH, tf → ss);
//! once `lti` provides them, hinf should call lti's and this module should go.

mod dare;
mod norms;
mod ops;

pub use dare::{dare, dare_residual, DareFailure, DareSolution};
pub use norms::{
    gramian_ctrb, gramian_obsv, h2_norm, hinf_norm, hinf_norm_below, is_stable, stability_margin,
    stein, HinfNorm,
};
pub use ops::{
    append, c2d_zoh, cayley_c2d, cayley_d2c, evaluate, expm, gain, lft_lower, series, tf2ss,
    time_scale,
};
