//! Scenarios: every option of every stage in one serde/TOML document.
//!
//! A scenario is resolved in three layers — the library defaults, then a TOML file (or one of the
//! built-in paper cases), then `--set section.key=value` overrides — and validated as a whole
//! before any work starts. Unknown keys are an error naming the full key path.

use crate::design::SynthesisConfig;
use crate::experiment::IdentificationConfig;
use beam_fem::{
    ActuatorConfig, AeroConfig, BeamConfig, DisturbanceConfig, IntegratorConfig, ModelConfig,
    SamplingConfig, SensorConfig, SimulationConfig,
};
use serde::{Deserialize, Serialize};
use std::path::Path;
use thiserror::Error;

/// The built-in paper scenarios, embedded at compile time.
pub const BUILTIN: &[(&str, &str)] = &[
    ("harmonic", include_str!("../scenarios/harmonic.toml")),
    ("flutter", include_str!("../scenarios/flutter.toml")),
];

/// Everything wrong with a scenario, reported before any simulation starts.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    #[error("unknown case '{0}': expected one of harmonic, flutter, or a path to a .toml file")]
    UnknownCase(String),
    #[error("cannot read scenario file {path}: {message}")]
    Io { path: String, message: String },
    #[error("scenario {source_name} is not valid TOML: {message}")]
    Syntax {
        source_name: String,
        message: String,
    },
    #[error("override '{0}' is not of the form section.key=value")]
    OverrideSyntax(String),
    #[error("scenario key {path}: {message}")]
    Key { path: String, message: String },
    #[error(transparent)]
    Invalid(#[from] beam_fem::FemError),
}

/// A complete, resolved scenario (see the README for every key).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub beam: BeamConfig,
    pub aero: AeroConfig,
    pub disturbance: DisturbanceConfig,
    pub actuator: ActuatorConfig,
    pub sensor: SensorConfig,
    pub sampling: SamplingConfig,
    pub integrator: IntegratorConfig,
    pub simulation: SimulationConfig,
    pub identification: IdentificationConfig,
    pub synthesis: SynthesisConfig,
}

impl Scenario {
    /// Resolve `case` (a built-in name or a TOML path) and apply `overrides` (`section.key=value`).
    pub fn load(case: &str, overrides: &[String]) -> Result<Self, ScenarioError> {
        let (source_name, text) = match BUILTIN.iter().find(|(name, _)| *name == case) {
            Some((name, text)) => (format!("'{name}' (built-in)"), text.to_string()),
            None => {
                let path = Path::new(case);
                if path.extension().and_then(|e| e.to_str()) != Some("toml") {
                    return Err(ScenarioError::UnknownCase(case.to_string()));
                }
                let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
                    path: case.to_string(),
                    message: e.to_string(),
                })?;
                (case.to_string(), text)
            }
        };
        let mut table: toml::Table =
            text.parse()
                .map_err(|e: toml::de::Error| ScenarioError::Syntax {
                    source_name: source_name.clone(),
                    message: e.message().to_string(),
                })?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        let scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| ScenarioError::Key {
                path: e.path().to_string(),
                message: e.inner().message().to_string(),
            })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// The structural model's part of the scenario.
    pub fn model(&self) -> ModelConfig {
        ModelConfig {
            beam: self.beam.clone(),
            aero: self.aero.clone(),
            disturbance: self.disturbance.clone(),
            actuator: self.actuator.clone(),
            sensor: self.sensor.clone(),
            sampling: self.sampling.clone(),
            integrator: self.integrator.clone(),
        }
    }

    /// Validate every stage's options together.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.model().validate()?;
        if self.simulation.samples == 0 {
            return Err(ScenarioError::Key {
                path: "simulation.samples".into(),
                message: "0 is not allowed: expected an integer >= 1".into(),
            });
        }
        if !self.simulation.initial_impulse.is_finite() {
            return Err(ScenarioError::Key {
                path: "simulation.initial_impulse".into(),
                message: format!(
                    "{} is not allowed: expected a finite number (N s)",
                    self.simulation.initial_impulse
                ),
            });
        }
        let id = &self.identification;
        id.validate_design_model()?;
        if !(id.sigma.is_finite() && id.sigma > 0.0) {
            return Err(ScenarioError::Key {
                path: "identification.sigma".into(),
                message: format!(
                    "{} is not allowed: expected a finite number > 0 (N)",
                    id.sigma
                ),
            });
        }
        if id.max_order == 0 {
            return Err(ScenarioError::Key {
                path: "identification.max_order".into(),
                message: "0 is not allowed: expected an integer >= 1".into(),
            });
        }
        if let Some(n) = self.synthesis.order {
            if n == 0 || n > id.max_order {
                return Err(ScenarioError::Key {
                    path: "synthesis.order".into(),
                    message: format!(
                        "{n} is not allowed: expected 1 ..= identification.max_order = {}",
                        id.max_order
                    ),
                });
            }
        }
        for (path, n) in [
            ("identification.samples", id.samples),
            ("identification.validation_samples", id.validation_samples),
        ] {
            // Each order n needs at least 2n + 1 equations beyond its n initial samples.
            let need = 3 * id.max_order + 1;
            if n < need {
                return Err(ScenarioError::Key {
                    path: path.into(),
                    message: format!(
                        "{n} is too short for identification.max_order = {}: expected >= {need}",
                        id.max_order
                    ),
                });
            }
        }
        Ok(())
    }

    /// The fully resolved scenario as TOML (every key, defaults included).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Scenario always serializes to TOML")
    }
}

/// Parse the value of an override: TOML syntax first (`40`, `1e-3`, `true`, `"plate"`), a bare
/// word otherwise (`plate`), and `none` to remove the key (back to its default).
fn parse_value(raw: &str) -> Option<toml::Value> {
    if raw == "none" {
        return None;
    }
    let doc = format!("v = {raw}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => t.remove("v"),
        Err(_) => Some(toml::Value::String(raw.to_string())),
    }
}

fn apply_override(table: &mut toml::Table, spec: &str) -> Result<(), ScenarioError> {
    let (key, raw) = spec
        .split_once('=')
        .ok_or_else(|| ScenarioError::OverrideSyntax(spec.to_string()))?;
    let parts: Vec<&str> = key.trim().split('.').collect();
    if parts.len() < 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(ScenarioError::OverrideSyntax(spec.to_string()));
    }
    let (last, sections) = parts.split_last().expect("at least two parts");
    let mut node = table;
    for s in sections {
        let entry = node
            .entry(s.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(ScenarioError::Key {
                    path: key.to_string(),
                    message: format!("'{s}' is a value, not a section"),
                })
            }
        };
    }
    match parse_value(raw.trim()) {
        Some(v) => {
            node.insert(last.to_string(), v);
        }
        None => {
            node.remove(*last);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_scenarios_load_and_validate() {
        for (name, _) in BUILTIN {
            Scenario::load(name, &[]).unwrap();
        }
    }

    #[test]
    fn overrides_change_values_and_round_trip() {
        let s = Scenario::load(
            "harmonic",
            &[
                "beam.elements=40".into(),
                "beam.clamp=eliminate".into(),
                "actuator.location=0.7".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.beam.elements, 40);
        assert_eq!(s.beam.clamp, beam_fem::ClampMethod::Eliminate);
        assert_eq!(s.actuator.location, 0.7);
        // The resolved TOML reproduces the same scenario.
        let back: Scenario = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn unknown_key_is_named() {
        let err = Scenario::load("harmonic", &["beam.lenght=2".into()]).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("beam.lenght"), "{msg}");
    }

    #[test]
    fn wrong_type_is_named() {
        let err = Scenario::load("harmonic", &["beam.elements=many".into()]).unwrap_err();
        assert!(err.to_string().contains("beam.elements"), "{err}");
    }

    #[test]
    fn out_of_range_is_named() {
        let err = Scenario::load("harmonic", &["actuator.location=1.3".into()]).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("actuator.location") && msg.contains("1.3"),
            "{msg}"
        );
    }

    #[test]
    fn synthesis_order_must_be_identified() {
        let err = Scenario::load("harmonic", &["synthesis.order=30".into()]).unwrap_err();
        assert!(err.to_string().contains("synthesis.order"), "{err}");
    }

    #[test]
    fn stretching_accepts_names_and_numbers() {
        let s = Scenario::load("harmonic", &["beam.stretching=paper-literal".into()]).unwrap();
        assert!(matches!(s.beam.stretching, beam_fem::Stretching::Named(_)));
        let s = Scenario::load("harmonic", &["beam.stretching=2.5e5".into()]).unwrap();
        assert_eq!(s.beam.stretching, beam_fem::Stretching::Coefficient(2.5e5));
    }
}
