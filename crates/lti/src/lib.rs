//! Linear time-invariant systems: the shared vocabulary of `sysid` and `hinf`.
//!
//! A [`StateSpace`] carries an explicit [`SampleTime`]; every operation that combines
//! systems refuses to mix continuous and discrete time.
#![allow(non_snake_case)]

mod error;
mod state_space;

pub use error::LtiError;
pub use faer::Mat;
pub use state_space::{SampleTime, StateSpace};
