//! H∞, H2 and mixed H2/H∞ output-feedback synthesis (paper §III.A–B, D).
//!
//! Conventions (python-control's): the generalized plant maps `[w; u] → [z; y]`; the last
//! `ncon` inputs are the controls `u`, the last `nmeas` outputs the measurements `y`, and the
//! controller closes the loop as `u = K y` (lower LFT, `T_zw = F_l(P, K)`):
//! $$ \begin{bmatrix} z \\ y \end{bmatrix} =
//!    \begin{bmatrix} P_{11} & P_{12} \\ P_{21} & P_{22} \end{bmatrix}
//!    \begin{bmatrix} w \\ u \end{bmatrix},\qquad
//!    T_{zw} = P_{11} + P_{12} K (I - P_{22} K)^{-1} P_{21}. $$
//!
//! * [`hinfsyn()`] — γ-iteration on the discrete two-Riccati solution (Green & Limebeer; the
//!   SB10DD route, [`discrete_riccati`]), every accepted γ verified on the closed loop;
//!   continuous plants through the bilinear map; singular problems always solved by
//!   [`Regularization::Auto`] (the exact one-sample shift of [`regularize`], else a verified
//!   ε-series, else the LMI; [`hinfsyn`](mod@hinfsyn)); `method = lmi` with the `sdp`
//!   feature (on by default in the `aeroctl` CLI and the Python wheel). The problem setup
//!   both solvers share is [`problem`], the Riccati γ search [`gamma_search`].
//! * [`h2syn()`] — H2: discrete (SB10ED route) and continuous (two CAREs, DGKF).
//! * `lmi` (feature `sdp`) — H∞, H2 and mixed H2/H∞ LMIs with Clarabel.
//! * [`weighted`], [`paper_literal`], [`augw`] — generalized plants from `G` and weights
//!   ([`Weight`]: discrete in `q` as the paper writes them, or continuous + c2d).
//! * [`hinfstruct()`] — fixed-order, multi-model H∞ (HIFOO's nonsmooth BFGS, [`fixed_order`]).
//! * [`h2struct()`] — fixed-order, multi-model H2 and H2 under an H∞ bound (HIFOO 3.0's H2
//!   objectives; [`fixed_order::h2_design`]).
//! * [`reduce_controller`] — balanced truncation with the closed-loop effect.
//! * [`performance_limits`] — unstable poles, non-minimum-phase zeros and the Blaschke-product
//!   lower bounds on ‖S‖∞, ‖T‖∞ that no controller can beat ([`limits`]).
//!
//! ```
//! use hinf::{hinfsyn, weighted, HinfsynOptions, Weight};
//! use lti::{SampleTime, StateSpace, TransferFunction};
//! let t = SampleTime::Discrete(0.005);
//! // a strictly proper, lightly damped plant and the paper's case-1 weights (§IV.A)
//! let g = TransferFunction::siso(vec![0.2, 0.1], vec![1.0, -1.2, 0.5], t).unwrap().to_ss().unwrap();
//! let p = weighted(&g, &Weight::paper_wy().to_ss(t).unwrap(), &Weight::paper_wu().to_ss(t).unwrap()).unwrap();
//! let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
//! assert!(r.closed_loop.is_stable().unwrap() && r.closed_loop_norm <= r.gamma * (1.0 + 1e-6));
//! ```

mod error;
mod linalg;

// `hinf::…` paths inside the crate too, for the test plants shared with the integration
// tests and benches (tests/common/plants.rs, included by path in the unit tests)
extern crate self as hinf;

pub mod assumptions;
pub mod continuous_riccati;
pub mod discrete_riccati;
pub mod fixed_order;
pub mod full_information;
pub mod gamma_search;
pub mod h2syn;
pub mod hinfsyn;
pub mod interconnect;
pub mod limits;
#[cfg(feature = "sdp")]
pub mod lmi;
mod native_series;
mod peak_grid;
pub mod plant;
pub mod plant_file;
pub mod problem;
pub mod reduction;
pub mod regularize;
pub mod weights;

pub use error::HinfError;
pub use fixed_order::h2_design::{h2struct, FixedOrderBound, H2structResult};
pub use fixed_order::{
    hinfstruct, hinfstruct_above, hinfstruct_from, hinfstruct_orders, HinfstructOptions,
    HinfstructResult, StopStatus,
};
pub use h2syn::{h2syn, H2synResult};
pub use hinfsyn::{hinfsyn, HinfsynOptions, HinfsynResult, Method, Regularization, Route};
pub use interconnect::{
    augw, implemented_controller, paper_literal, sensitivity, weighted, Interconnection,
};
pub use limits::{performance_limits, PerformanceLimits};
pub use plant::{GeneralizedPlant, PlantBlocks};
pub use plant_file::{hinfsyn_from_json, PlantFile};
pub use reduction::{reduce_controller, ReducedController};
pub use weights::Weight;
