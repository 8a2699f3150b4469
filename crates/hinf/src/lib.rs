//! H∞, H2 and mixed H2/H∞ output-feedback synthesis (paper §III.A–B, D).
//!
//! Conventions (python-control's): the generalized plant maps `[w; u] → [z; y]`; the last
//! `ncon` inputs are the controls `u`, the last `nmeas` outputs the measurements `y`, and the
//! controller closes the loop as `u = K y` (lower LFT, `T_zw = F_l(P, K)`).

mod error;
mod linalg;

pub mod assumptions;
pub mod balance;
pub mod discrete_riccati;
pub mod h2syn;
pub mod hinfsyn;
pub mod interconnect;
pub mod lti_ext;
pub mod plant;
pub mod plant_file;
pub mod reduction;
pub mod regularize;
pub mod weights;

pub use error::HinfError;
pub use h2syn::{h2syn, H2synResult};
pub use hinfsyn::{hinfsyn, HinfsynOptions, HinfsynResult, Method, Regularization};
pub use interconnect::{augw, implemented_controller, paper_literal, weighted, Interconnection};
pub use plant::{GeneralizedPlant, PlantBlocks};
pub use plant_file::{hinfsyn_from_json, PlantFile};
pub use reduction::{reduce_controller, ReducedController};
pub use weights::Weight;
