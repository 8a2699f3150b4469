//! Linear time-invariant systems: the shared vocabulary of `sysid` and `hinf`.
//!
//! A [`StateSpace`] carries an explicit [`SampleTime`]; every operation that combines
//! systems refuses to mix continuous and discrete time.
#![allow(non_snake_case)]

mod c2d;
mod dense;
mod error;
mod expm;
mod interconnect;
mod minreal;
mod polynomial;
mod schur;
mod state_space;
mod transfer_function;
mod zeros;

pub use c2d::{c2d, d2c, Discretization};
pub use error::LtiError;
pub use expm::expm;
pub use faer::Mat;
pub use interconnect::{append, feedback, lft_lower, lft_upper, parallel, series, FeedbackSign};
pub use num_complex::Complex64;
pub use state_space::{SampleTime, StateSpace};
pub use transfer_function::TransferFunction;
