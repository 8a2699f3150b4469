//! Nonlinear cantilever-beam FEM (paper §II).
#![allow(non_snake_case)]

pub mod config;
mod error;

pub use config::*;
pub use error::FemError;
