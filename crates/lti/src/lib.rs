//! Linear time-invariant systems: the shared vocabulary of `sysid` and `hinf`
//! (paper §III: the identified ARX plant, the weights, the generalized plant and the
//! controller are all [`StateSpace`] or [`TransferFunction`] values).
//!
//! Every system carries an explicit [`SampleTime`]:
//! $$\dot x = A x + B u \ \ (\text{continuous}),\qquad
//!   x_{k+1} = A x_k + B u_k \ \ (\text{discrete},\ dt > 0),\qquad y = C x + D u,$$
//! and every operation that combines systems refuses to mix time domains
//! ([`LtiError::SampleTimeMismatch`]); operations defined for one domain only say so
//! ([`LtiError::WrongTimeDomain`]). Discrete time is never treated as continuous.
//!
//! | module (math) | entry points |
//! |---|---|
//! | matrix exponential (Padé 13, scaling and squaring) | [`expm`] |
//! | discretization: ZOH $\exp\big(\begin{smallmatrix}A&B\\0&0\end{smallmatrix}dt\big)$, Tustin $s = k\frac{z-1}{z+1}$ | [`c2d`], [`d2c`] |
//! | transfer functions (descending powers of s or q), minimal realizations | [`TransferFunction`], [`StateSpace::to_tf`], [`StateSpace::minreal`] |
//! | interconnection, LFTs $\mathcal F_l(P,K) = P_{11} + P_{12}K(I-P_{22}K)^{-1}P_{21}$ | [`series`], [`parallel`], [`feedback`], [`append`], [`lft_lower`], [`lft_upper`], [`StateSpace::select`] |
//! | frequency response $G(j\omega)$ or $G(e^{j\omega dt})$ | [`freqresp`], [`bode`], [`StateSpace::eval`] |
//! | poles and transmission zeros | [`StateSpace::poles`], [`StateSpace::zeros`] |
//! | Lyapunov $AX + XA^\top + Q = 0$, $AXA^\top - X + Q = 0$ | [`lyap`], [`dlyap`]; [`stein_smith`] (Smith's squared series, $\rho < 1$) |
//! | Riccati (stabilizing solution, indefinite $R$ allowed) | [`dare`], [`care`], [`dare_with`], [`care_with`], [`RiccatiOptions`], [`RiccatiMethod`] (QZ or doubling) |
//! | the DARE along a parameter sequence (warm-started Newton, doubling, QZ fallback: the H∞ γ iteration's policy) | [`dare_continued`], [`DareStep`], [`DareRoute`] |
//! | norms $\|G\|_2$, $\|G\|_\infty$ (level-set / Hamiltonian) | [`h2_norm`], [`hinf_norm`] |
//! | balanced truncation, Gramians, Hankel singular values | [`balanced_truncation`], [`gramians`], [`hankel_singular_values`] |
//! | additive stable/unstable split $G = G_s + G_u$, truncation of unstable systems | [`stable_unstable`], [`balanced_truncation_unstable`] |
//! | simulation | [`lsim`], [`lsim_zoh`], [`impulse`], [`step`] |
//! | the JSON file of a system (plants, controllers) | [`StateSpaceFile`] |
//!
//! The DARE solved by [`dare`] is
//! $$X = A^\top X A - (A^\top X B + S)(R + B^\top X B)^{-1}(B^\top X A + S^\top) + Q,$$
//! via the ordered QZ decomposition of the extended symplectic pencil (no inverse of $A$ or
//! $R$ is formed, so singular $A$ and the H∞ weight $R = \operatorname{diag}(R_1, -\gamma^2 I)$
//! work) followed by Newton refinement; the result reports the relative residual, a
//! conditioning estimate and the closed-loop poles, and a problem without a stabilizing
//! solution is an [`LtiError::NoStabilizingSolution`].
//!
//! ```
//! use lti::{c2d, dare, hinf_norm, Discretization, SampleTime, StateSpace, TransferFunction};
//! # fn main() -> Result<(), lti::LtiError> {
//! // A lightly damped mode ω² / (s² + 2ζω s + ω²), ω = 50 rad/s, ζ = 0.01 …
//! let g = TransferFunction::siso(vec![2500.0], vec![1.0, 1.0, 2500.0], SampleTime::Continuous)?;
//! // … sampled at 1 kHz with a zero-order hold.
//! let gd = c2d(&g.to_ss()?, 1e-3, Discretization::Zoh)?;
//! assert!(gd.is_discrete());
//! let peak = hinf_norm(&gd, 1e-8)?;
//! assert!((peak.value - 50.0).abs() < 0.1); // ≈ 1/(2ζ) for the sampled mode
//!
//! // The indefinite-R DARE of the issue: P = 1/2 + √(19/12).
//! let sol = dare(
//!     faer::mat![[1.0]].as_ref(),
//!     faer::mat![[1.0, 1.0]].as_ref(),
//!     faer::mat![[1.0]].as_ref(),
//!     faer::mat![[1.0, 0.0], [0.0, -4.0]].as_ref(),
//!     None,
//! )?;
//! assert!((sol.x[(0, 0)] - (0.5 + (19.0f64 / 12.0).sqrt())).abs() < 1e-14);
//!
//! // Mixing time domains is an error, never a silent conversion.
//! assert!(lti::series(&g.to_ss()?, &gd).is_err());
//! # Ok(())
//! # }
//! ```
#![allow(non_snake_case)]
// `!(x < y)` is used on purpose throughout: unlike `x >= y` it is also true for NaN, so a
// NaN can never pass a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod balance;
mod balred;
mod c2d;
mod care;
mod dare;
mod dare_continuation;
pub mod decompositions;
mod dense;
mod doubling;
mod error;
mod expm;
mod freqresp;
mod interconnect;
pub mod isa;
mod lyapunov;
mod minreal;
mod norms;
mod peak;
mod polynomial;
mod riccati;
mod schur;
mod simulate;
pub mod small_eigen;
mod smith;
mod stable_unstable;
mod state_space;
mod state_space_file;
mod transfer_function;
mod zeros;

pub use balance::{balance as balance_matrix, balance_states};
pub use balred::{balanced_truncation, gramians, hankel_singular_values, BalancedTruncation};
pub use c2d::{c2d, d2c, Discretization};
pub use care::{care, care_with};
pub use dare::{dare, dare_with};
pub use dare_continuation::{dare_continued, DareRoute, DareStep, DOUBLING_ACCEPT};
pub use error::LtiError;
pub use expm::expm;
pub use faer::Mat;
pub use freqresp::{bode, freqresp, Bode};
pub use interconnect::{append, feedback, lft_lower, lft_upper, parallel, series, FeedbackSign};
pub use lyapunov::{dlyap, lyap};
pub use norms::{h2_norm, hinf_norm, sigma_rounding, HessenbergResponse, HinfNorm};
pub use num_complex::Complex64;
pub use peak::local_peak;
pub use riccati::{RiccatiMethod, RiccatiOptions, RiccatiSolution};
pub use simulate::{impulse, lsim, lsim_zoh, step, Simulation};
pub use smith::stein_smith;
pub use stable_unstable::{
    balanced_truncation_unstable, stable_unstable, StableUnstable, TruncationOrder,
    UnstableTruncation,
};
pub use state_space::{SampleTime, StateSpace};
pub use state_space_file::{NoMetadata, SignalNames, StateSpaceFile};
pub use transfer_function::TransferFunction;

/// Run faer's dense kernels on the calling thread (`faer::Par::Seq`) for the whole process.
///
/// faer's default global parallelism dispatches every product (`&a * &b`) through rayon. On
/// the small matrices of this workspace (tens of states) that costs more than the arithmetic:
/// closing a 17-state plant with a 17-state controller took 170 µs instead of 7 µs, and the
/// 17-state H∞ γ search 5.8 ms instead of 3.7 ms (hinf's BENCHMARKS.md); a split of the work
/// makes results depend on the thread count. This workspace parallelizes at the job level
/// (sweeps, concurrent simulations) instead, so the `aeroctl` CLI and the Python module call
/// this at start-up. **Library users must call it too to get the CLI's bits**: without it the
/// products and decompositions split across rayon's threads, and the last digits move with
/// the thread count — measured, the Hankel singular values of `balanced_truncation_unstable`
/// (…171 against …18) and, through a fixed-order search stopped at its iteration limit, an
/// envelope design's γ 3.7905 against the CLI's 3.7228 (`sweep-cli/tests/envelope.rs`, which
/// now pins it and compares the library with the CLI bit for bit).
pub fn sequential_dense_kernels() {
    faer::set_global_parallelism(faer::Par::Seq);
}
