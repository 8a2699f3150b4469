//! Nonlinear cantilever-beam FEM with piston-theory aerodynamics (paper §II, §IV).
//!
//! The beam $m\ddot w + D w'''' - N(w)\,w'' = p$ on $[0, L]$, clamped at $x = 0$, is discretized
//! with Hermite-cubic elements $w = \phi^\top u$ ([`hermite`]) into
//!
//! $$M\ddot u + C\dot u + \big(K_L + K_b + N(u)\,G\big)u = f_a(u,\dot u) + f_c\,u_c(t) + f_e\,w(t),$$
//!
//! with $M = \int m\phi\phi^\top$, $K_L = \int D\phi''\phi''^\top$, $G = \int\phi'\phi'^\top$,
//! $N(u) = c\,u^\top G u$ (moderate-deflection stiffening, sign of the paper's FE equation),
//! $C = (\zeta/m)M$ (the paper's $p_d = -\zeta\dot w$), $K_b$ a penalty clamp (or the clamped
//! DOFs eliminated), $f_e = \int_{\ell_1}^{\ell_2}\phi$, $f_c = \phi(x_c)$, and $f_a = \int\phi\,
//! p_a$ with full nonlinear piston theory ([`piston`]). The measurement is $y = \phi(x^*)^\top u$.
//!
//! - [`Model`]: assembly ([`assembly`]), [`Model::modes`] ([`modal`]), [`Model::linearize`] and
//!   [`Model::discretize_zoh`] ([`linearize`]);
//! - [`flutter_analysis`]: linear flutter boundary vs Dowell's λ ([`flutter`]);
//! - [`Simulator`]: sampled-data co-simulation with generalized-α + Newton ([`integrator`],
//!   [`simulator`]).
//!
//! Verified (see `tests/`): the first five natural frequencies against the analytic cantilever
//! (modes 1–4 within 1e-4 on the paper's 20 elements, mode 5 within 1.7e-4, all five within 1e-4
//! from 23 elements; error ∝ h⁴); penalty vs elimination; generalized-α order 2 and spectral
//! radius ρ∞; quadratic Newton convergence; finite-difference checks of every Jacobian; Dowell's
//! flutter boundary λ_cr = 135.34 (literature 135.3) by coalescence of modes 1 and 2; the
//! sampled-data response against the exact ZOH model (within 1 % from 100 substeps at
//! T_s = 5 ms, because the held staircase has a harmonic at 366.7 Hz on the fourth mode).
//!
//! Every global matrix is banded (half-bandwidth 3, [`banded`]); the Newton tangent is banded
//! plus the rank-one stiffening term, solved by banded LU and Sherman–Morrison, so a time step
//! costs $O(N_e)$ and allocates nothing.
//!
//! ```
//! use beam_fem::{ModelConfig, Simulator};
//! let cfg = ModelConfig::default(); // the paper's harmonic case (Table 1, §IV.A)
//! let mut sim = Simulator::new(&cfg)?;
//! let y1 = sim.step(0.0, 1e-3)?; // one sample T_s with the disturbance held at 1e-3 N/m
//! assert!(y1.is_finite());
//! # Ok::<(), beam_fem::FemError>(())
//! ```
#![allow(non_snake_case)]

pub mod assembly;
pub mod banded;
pub mod boundary;
pub mod config;
mod dynamics;
pub mod element;
mod error;
pub mod flutter;
pub mod hermite;
pub mod integrator;
pub mod linearize;
pub mod modal;
pub mod piston;
pub mod quadrature;
pub mod schedule;
pub mod simulator;

pub use assembly::Model;
pub use boundary::{Boundary, DofMap};
pub use config::*;
pub use error::FemError;
pub use flutter::{flutter_analysis, FlutterPoint, FlutterResult};
pub use integrator::{
    AlphaIntegrator, GeneralizedAlpha, ResidualScale, SecondOrderSystem, TangentCoefficients,
};
pub use modal::{
    analytic_cantilever_frequencies, analytic_frequencies, characteristic_roots, Modes,
    CANTILEVER_ROOTS,
};
pub use piston::{flow_parameters, FlowParameters};
pub use schedule::LambdaSchedule;
pub use simulator::Simulator;
