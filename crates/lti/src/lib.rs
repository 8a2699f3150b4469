//! Linear time-invariant systems: the shared vocabulary of `sysid` and `hinf`.
//!
//! A [`StateSpace`] carries an explicit [`SampleTime`]; every operation that combines
//! systems refuses to mix continuous and discrete time.
#![allow(non_snake_case)]

mod c2d;
mod dense;
mod error;
mod expm;
mod schur;
mod state_space;

pub use c2d::{c2d, d2c, Discretization};
pub use error::LtiError;
pub use expm::expm;
pub use faer::Mat;
pub use num_complex::Complex64;
pub use state_space::{SampleTime, StateSpace};
