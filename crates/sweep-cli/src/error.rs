//! The error of a scenario: everything wrong with it, found before any stage runs. It sits
//! below both the scenario and the stages' option types ([`crate::config`]) that check
//! themselves, so that neither imports the other back.

use thiserror::Error;

/// Everything wrong with a scenario, reported before any simulation starts.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    #[error(
        "unknown case '{0}': expected one of harmonic, flutter, panel, flutter-near-limit, or a path to a .toml file"
    )]
    UnknownCase(String),
    #[error("cannot read scenario file {path}: {message}")]
    Io { path: String, message: String },
    #[error("scenario {source_name} is not valid TOML at line {line}, column {column}: {message}")]
    Syntax {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("scenario {source_name}, line {line}, column {column}: key {path}: {message}")]
    FileKey {
        source_name: String,
        line: usize,
        column: usize,
        path: String,
        message: String,
    },
    #[error("override '{0}' (--set) is not of the form section.key=value")]
    OverrideSyntax(String),
    #[error("scenario key {path}: {message}")]
    Key { path: String, message: String },
    #[error(transparent)]
    Invalid(#[from] beam_fem::FemError),
}

impl ScenarioError {
    /// A `hinf` option error under its scenario key (`prefix` + the option's name).
    pub(crate) fn from_option(e: hinf::HinfError, prefix: &str) -> Self {
        match e {
            hinf::HinfError::InvalidOption {
                name,
                value,
                allowed,
            } => ScenarioError::Key {
                path: format!("{prefix}{name}"),
                message: format!("{value} is not allowed: expected {allowed}"),
            },
            other => ScenarioError::Key {
                path: "synthesis".into(),
                message: other.to_string(),
            },
        }
    }
}
