//! Linear time-invariant systems: the shared vocabulary of `sysid` and `hinf`.
//!
//! A [`StateSpace`] carries an explicit [`SampleTime`]; every operation that combines
//! systems refuses to mix continuous and discrete time.
#![allow(non_snake_case)]
// `!(x < y)` is used on purpose throughout: unlike `x >= y` it is also true for NaN, so a
// NaN can never pass a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod balred;
mod c2d;
mod care;
mod dare;
mod dense;
mod error;
mod expm;
mod freqresp;
mod interconnect;
mod lyapunov;
mod minreal;
mod norms;
mod polynomial;
mod riccati;
mod schur;
mod simulate;
mod state_space;
mod transfer_function;
mod zeros;

pub use balred::{balanced_truncation, gramians, hankel_singular_values, BalancedTruncation};
pub use c2d::{c2d, d2c, Discretization};
pub use care::care;
pub use dare::dare;
pub use error::LtiError;
pub use expm::expm;
pub use faer::Mat;
pub use freqresp::{bode, freqresp, Bode};
pub use interconnect::{append, feedback, lft_lower, lft_upper, parallel, series, FeedbackSign};
pub use lyapunov::{dlyap, lyap};
pub use norms::{h2_norm, hinf_norm, HinfNorm};
pub use num_complex::Complex64;
pub use riccati::RiccatiSolution;
pub use simulate::{impulse, lsim, lsim_zoh, step, Simulation};
pub use state_space::{SampleTime, StateSpace};
pub use transfer_function::TransferFunction;
