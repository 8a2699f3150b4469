//! The aeroctl pipeline library: scenarios, the stages wired together, result files.
//!
//! The `aeroctl` binary (`src/main.rs`) is a thin clap front over this crate; the Python
//! package binds the same functions.

pub mod amplitude;
pub mod chart;
pub mod closed_loop_flutter;
pub mod config;
pub mod controller;
pub mod design;
pub mod envelope;
pub mod envelope_design;
pub mod envelope_grid;
pub mod error;
pub mod experiment;
pub mod full_model;
pub mod gain_schedule;
pub mod identification;
pub mod linearized;
pub mod objective;
pub mod outcome;
pub mod output;
pub mod placement;
pub mod plant_design;
pub mod reproduce;
pub mod resources;
pub mod scenario;
pub mod structural;
pub mod sweep;
pub mod sweep_arguments;
pub mod synthesis;

pub use scenario::{Scenario, ScenarioError};
