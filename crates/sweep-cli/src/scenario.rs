//! Scenarios: every option of every stage in one serde/TOML document.
//!
//! A scenario is resolved in three layers — the library defaults, then a TOML file (or one of the
//! built-in paper cases), then `--set section.key=value` overrides — and validated as a whole
//! before any work starts. Unknown keys are an error naming the full key path.

use crate::config::{IdentificationConfig, SynthesisConfig};
use beam_fem::{
    ActuatorConfig, AeroConfig, BeamConfig, DisturbanceConfig, IntegratorConfig, ModelConfig,
    SamplingConfig, SensorConfig, SimulationConfig,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::error::ScenarioError;

/// The built-in paper scenarios, embedded at compile time.
pub const BUILTIN: &[(&str, &str)] = &[
    ("harmonic", include_str!("../scenarios/harmonic.toml")),
    ("flutter", include_str!("../scenarios/flutter.toml")),
    ("panel", include_str!("../scenarios/panel.toml")),
];

/// Named designs on a built-in case: the name, the case, and the overrides applied to it
/// before the user's own (so `--set` can change any of them).
///
/// `flutter-near-limit` (issue 26, item 2): the flutter case designed for the smallest peak
/// sensitivity on the reduced linearized FEM — the `sensitivity` interconnection
/// (`T_zw = [W_y S; W_u K S]`) with `W_y = 1`, so γ bounds ‖S‖∞ itself, and a small constant
/// `W_u = 3·10⁻⁴` m/N on the control. Smaller `W_u` gets closer to the Blaschke bound on the
/// design model but leaves the loop too little margin against the simulator's own discretization:
/// at tip/tip, `W_u = 10⁻⁴` and `2·10⁻⁴` give ‖S‖∞ = 1.46 × the bound on the full FEM and a
/// 318 Hz limit cycle of 2 % of the open-loop one on the nonlinear FEM at 100 substeps (none at
/// 400 substeps), `3·10⁻⁴` gives 1.47 × the bound and the limit cycle decays (DESIGN.md).
pub const PRESETS: &[(&str, &str, &[&str])] = &[(
    "flutter-near-limit",
    "flutter",
    &[
        "identification.method=linearized",
        "synthesis.interconnection=sensitivity",
        "synthesis.w_y={kind=\"gain\",value=1.0}",
        "synthesis.w_u={kind=\"gain\",value=3e-4}",
    ],
)];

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
        if let Some((_, base, preset)) = PRESETS.iter().find(|(name, ..)| *name == case) {
            let all: Vec<String> = preset
                .iter()
                .map(|o| o.to_string())
                .chain(overrides.iter().cloned())
                .collect();
            return Self::load(base, &all);
        }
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
        // The file on its own first, so that its syntax and type errors point at a line and
        // column; then the overrides on the parsed table.
        let located = |span: Option<std::ops::Range<usize>>| {
            let at = span.map_or(0, |r| r.start.min(text.len()));
            let before = &text[..at];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (line, column)
        };
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let (line, column) = located(e.span());
            ScenarioError::Syntax {
                source_name: source_name.clone(),
                line,
                column,
                message: e.message().trim_end().to_string(),
            }
        })?;
        // (The text parsed above, so only a type or key error can come out of this.)
        let file_only = toml::de::Deserializer::parse(&text)
            .map(serde_path_to_error::deserialize::<_, Scenario>);
        if let Ok(Err(e)) = file_only {
            let (line, column) = located(e.inner().span());
            return Err(ScenarioError::FileKey {
                source_name,
                line,
                column,
                path: e.path().to_string(),
                message: e.inner().message().trim_end().to_string(),
            });
        }
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        crate::config::envelope_defaults(&mut table);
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

    /// Validate every section (each config type checks itself), then the rules that join
    /// sections; the first problem found is returned, before any stage runs.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.model().validate()?;
        self.simulation.validate()?;
        if self.aero.lambda_schedule.is_some() && !self.aero.enabled {
            return Err(ScenarioError::Key {
                path: beam_fem::schedule::KEY.into(),
                message: "is set with aero.enabled = false: a flow schedule needs the \
                          aerodynamic load (set aero.enabled = true, or remove the schedule)"
                    .into(),
            });
        }
        self.identification.validate()?;
        self.synthesis.validate(self.sampling.dt)?;
        let id = &self.identification;
        if let Some(n) = self.synthesis.order {
            // An ARX order must be one the sweep fits; the linearized model's order is bounded
            // by its state count, checked (with the unstable count) when it is reduced.
            let arx = id.method == crate::config::DesignModelMethod::Arx;
            if n == 0 || (arx && n > id.max_order) {
                return Err(ScenarioError::Key {
                    path: "synthesis.order".into(),
                    message: if arx {
                        format!(
                            "{n} is not allowed: expected 1 ..= identification.max_order = {}",
                            id.max_order
                        )
                    } else {
                        format!("{n} is not allowed: expected an integer >= 1")
                    },
                });
            }
        }
        self.synthesis
            .fixed_order
            .validate()
            .map_err(|e| ScenarioError::Key {
                path: "synthesis.fixed_order".into(),
                message: e.to_string(),
            })?;
        // `synthesis.robust_over`: one key, at least two values, each giving a valid scenario
        self.robust_scenarios()?;
        self.envelope_grid()?;
        self.validate_refinement()?;
        self.validate_continuation()
    }

    /// `synthesis.envelope_continuation`: a Hankel tolerance coarser than
    /// `identification.hsv_tolerance` (the first design's models must be the cheaper ones),
    /// for a refined envelope design, whose first round takes its controller as a start.
    fn validate_continuation(&self) -> Result<(), ScenarioError> {
        let Some(t) = self.synthesis.continuation_tolerance() else {
            return Ok(());
        };
        let fine = self.identification.hsv_tolerance;
        let fail = |why: String| {
            Err(ScenarioError::Key {
                path: "synthesis.envelope_continuation".into(),
                message: format!("{t} is not allowed: {why}"),
            })
        };
        if !(t > fine && t < 1.0) {
            return fail(format!(
                "expected a Hankel tolerance above identification.hsv_tolerance = {fine} and \
                 below 1 (the first design is on the coarser models), or 0 (no continuation)"
            ));
        }
        if self.synthesis.envelope_refinement == 0 {
            return fail(
                "it starts the envelope's refinement: set synthesis.envelope_refinement >= 1"
                    .into(),
            );
        }
        Ok(())
    }

    /// `synthesis.envelope_refinement`: its rounds add check-grid points of a numeric
    /// `robust_over` key as linearized design models of an H∞ search
    /// (`crate::envelope_design`).
    fn validate_refinement(&self) -> Result<(), ScenarioError> {
        let syn = &self.synthesis;
        let n = syn.envelope_refinement;
        if n == 0 {
            return Ok(());
        }
        let fail = |why: String| {
            Err(ScenarioError::Key {
                path: "synthesis.envelope_refinement".into(),
                message: format!("{n} is not allowed: {why}"),
            })
        };
        if n > crate::config::MAX_REFINEMENT_ROUNDS {
            return fail(format!(
                "expected 0 ..= {}",
                crate::config::MAX_REFINEMENT_ROUNDS
            ));
        }
        let numeric = syn.robust_over.values().all(|v| {
            v.iter()
                .all(|x| matches!(x, toml::Value::Integer(_) | toml::Value::Float(_)))
        });
        if syn.robust_over.is_empty() || !numeric {
            return fail(
                "it refines an envelope: set synthesis.robust_over to one key with numeric values"
                    .into(),
            );
        }
        if self.identification.method != crate::config::DesignModelMethod::Linearized {
            return fail(
                "the added design models are the reduced linearized FEM: set \
                 identification.method = \"linearized\""
                    .into(),
            );
        }
        if syn.interconnection == hinf::interconnect::Interconnection::PaperLiteral {
            return fail(
                "the next search starts from the synthesized controller, which \
                 synthesis.interconnection = \"paper-literal\" does not implement: use \
                 \"weighted\" or \"sensitivity\""
                    .into(),
            );
        }
        if syn.objective != crate::objective::Objective::Hinf {
            return fail(format!(
                "the refinement warm-starts the H-infinity search: expected synthesis.objective = \"hinf\", not \"{}\"",
                syn.objective
            ));
        }
        Ok(())
    }

    /// The check grid of `synthesis.robust_over` (its key, and every point with whether it is a
    /// design value: [`crate::envelope_grid`]); `None` without `robust_over`.
    pub fn envelope_grid(
        &self,
    ) -> Result<Option<(String, Vec<crate::envelope_grid::GridPoint>)>, ScenarioError> {
        let syn = &self.synthesis;
        let Some((key, values)) = syn.robust_over.iter().next() else {
            if let Some(h) = syn.envelope_step {
                return Err(ScenarioError::Key {
                    path: "synthesis.envelope_step".into(),
                    message: format!(
                        "{h} is only used with synthesis.robust_over (the envelope it checks)"
                    ),
                });
            }
            if let Some([lo, hi]) = syn.envelope_range {
                return Err(ScenarioError::Key {
                    path: "synthesis.envelope_range".into(),
                    message: format!(
                        "[{lo}, {hi}] is only used with synthesis.robust_over (the envelope it checks)"
                    ),
                });
            }
            return Ok(None);
        };
        let grid = crate::envelope_grid::envelope_grid(
            key,
            values,
            syn.envelope_step,
            syn.envelope_range,
        )?;
        Ok(Some((key.clone(), grid)))
    }

    /// A copy of this scenario changed by `edit` (typed fields, no TOML round trip), validated
    /// as a whole like a loaded one. The studies of `aeroctl reproduce` derive their variants
    /// this way.
    pub fn edited(&self, edit: impl FnOnce(&mut Scenario)) -> Result<Scenario, ScenarioError> {
        let mut scenario = self.clone();
        edit(&mut scenario);
        scenario.validate()?;
        Ok(scenario)
    }

    /// This scenario with one existing key (`section.key`) set to `value`, validated.
    /// Errors: the key does not exist, or the new scenario is not valid.
    pub fn with_value(&self, key: &str, value: toml::Value) -> Result<Scenario, ScenarioError> {
        let mut table: toml::Table =
            toml::from_str(&self.to_toml()).map_err(|e| ScenarioError::Syntax {
                source_name: "resolved scenario".into(),
                line: 0,
                column: 0,
                message: e.to_string(),
            })?;
        let parts: Vec<&str> = key.split('.').collect();
        let (last, sections) = parts.split_last().ok_or_else(|| ScenarioError::Key {
            path: key.into(),
            message: "empty key".into(),
        })?;
        let mut node = &mut table;
        for s in sections {
            node = match node.get_mut(*s) {
                Some(toml::Value::Table(t)) => t,
                _ => {
                    return Err(ScenarioError::Key {
                        path: key.into(),
                        message: format!("no scenario section '{s}'"),
                    })
                }
            };
        }
        match node.get(*last) {
            Some(toml::Value::Table(_)) => {
                return Err(ScenarioError::Key {
                    path: key.into(),
                    message: "is a section, not a value".into(),
                })
            }
            // a key left at its default (an absent optional) may be set too, if the type accepts it
            _ => {
                node.insert(last.to_string(), value);
            }
        }
        let mut scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| ScenarioError::Key {
                path: e.path().to_string(),
                message: e.inner().message().to_string(),
            })?;
        // a design model is one model (and has no envelope to check)
        scenario.synthesis.robust_over.clear();
        scenario.synthesis.envelope_step = None;
        scenario.synthesis.envelope_range = None;
        scenario.synthesis.envelope_refinement = 0;
        scenario.synthesis.envelope_continuation = None;
        scenario.validate()?;
        Ok(scenario)
    }

    /// The scenarios of the design models: one per value of `synthesis.robust_over`, or the
    /// scenario itself when it is empty.
    pub fn robust_scenarios(&self) -> Result<Vec<(String, Scenario)>, ScenarioError> {
        let ro = &self.synthesis.robust_over;
        let key_err = |message: String| ScenarioError::Key {
            path: "synthesis.robust_over".into(),
            message,
        };
        if ro.is_empty() {
            return Ok(vec![(String::new(), self.clone())]);
        }
        if self.synthesis.method != crate::config::SynthesisMethod::FixedOrder {
            return Err(key_err(
                "needs synthesis.method = \"fixed-order\" (a full-order design has one model)"
                    .into(),
            ));
        }
        if ro.len() != 1 {
            return Err(key_err(format!(
                "{} keys given ({}): expected exactly one scenario key",
                ro.len(),
                ro.keys().cloned().collect::<Vec<_>>().join(", ")
            )));
        }
        let (key, values) = ro.iter().next().expect("one key");
        if key.starts_with("synthesis.") {
            return Err(key_err(format!(
                "key {key}: a synthesis option cannot vary between design models"
            )));
        }
        if values.len() < 2 {
            return Err(key_err(format!(
                "key {key} has {} value(s): expected at least two (one design model per value)",
                values.len()
            )));
        }
        values
            .iter()
            .map(|v| {
                let s = self
                    .with_value(key, v.clone())
                    .map_err(|e| key_err(format!("key {key} = {v}: {e}")))?;
                Ok((format!("{key} = {v}"), s))
            })
            .collect()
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

    // The preset is its case with its overrides, and the user's overrides come after them.
    #[test]
    fn preset_is_its_case_with_its_overrides() {
        let p = Scenario::load("flutter-near-limit", &[]).unwrap();
        let (_, base, sets) = PRESETS[0];
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        assert_eq!(p, Scenario::load(base, &sets).unwrap());
        assert_eq!(
            p.synthesis.interconnection,
            hinf::interconnect::Interconnection::Sensitivity
        );
        let q = Scenario::load(
            "flutter-near-limit",
            &["synthesis.w_u={kind=\"gain\",value=1e-3}".into()],
        )
        .unwrap();
        assert_eq!(q.synthesis.w_u, hinf::weights::Weight::Gain { value: 1e-3 });
        let e = Scenario::load("flutter-near-limt", &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("flutter-near-limit"), "{e}");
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

    // Issue 27: a sensor at a support of the panel and an unknown boundary name are errors
    // naming the key; the boundary survives the resolved-TOML round trip.
    #[test]
    fn panel_boundary_and_supports_are_checked() {
        let s = Scenario::load("panel", &[]).unwrap();
        assert_eq!(s.beam.boundary, beam_fem::Boundary::SimplySupported);
        let back: Scenario = toml::from_str(&s.to_toml()).unwrap();
        assert_eq!(back, s);
        for (set, key) in [
            ("sensor.location=1.0", "sensor.location"),
            ("actuator.location=0.0", "actuator.location"),
            ("beam.boundary=free-free", "beam.boundary"),
        ] {
            let err = Scenario::load("panel", &[set.into()])
                .unwrap_err()
                .to_string();
            assert!(err.contains(key), "{set}: {err}");
        }
        let err = Scenario::load("panel", &["beam.boundary=free-free".into()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("\"clamped-pinned\""), "{err}");
    }

    #[test]
    fn synthesis_order_must_be_identified() {
        let err = Scenario::load("harmonic", &["synthesis.order=30".into()]).unwrap_err();
        assert!(err.to_string().contains("synthesis.order"), "{err}");
    }

    #[test]
    fn robust_over_is_validated_with_the_key_named() {
        let fo = "synthesis.method=fixed-order".to_string();
        let s = Scenario::load(
            "harmonic",
            &[
                fo.clone(),
                "synthesis.robust_over={\"actuator.location\"=[0.5, 1.0]}".into(),
            ],
        )
        .unwrap();
        let models = s.robust_scenarios().unwrap();
        assert_eq!(models.len(), 2);
        assert_eq!(models[0].1.actuator.location, 0.5);
        for (value, needle) in [
            ("{\"actuator.locaton\"=[0.5, 1.0]}", "actuator.locaton"),
            ("{\"actuator.location\"=[0.5]}", "has 1 value"),
            ("{\"actuator.location\"=[0.5, 1.3]}", "1.3"),
        ] {
            let e = Scenario::load(
                "harmonic",
                &[fo.clone(), format!("synthesis.robust_over={value}")],
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.contains("synthesis.robust_over") && e.contains(needle),
                "{e}"
            );
        }
        let e = Scenario::load(
            "harmonic",
            &["synthesis.robust_over={\"actuator.location\"=[0.5, 1.0]}".into()],
        )
        .unwrap_err();
        assert!(e.to_string().contains("fixed-order"), "{e}");
    }

    #[test]
    fn synthesis_regularization_and_method_are_validated() {
        let s = Scenario::load(
            "harmonic",
            &[
                "synthesis.regularization=epsilon=1e-4".into(),
                "synthesis.method=lmi".into(),
            ],
        )
        .unwrap();
        assert_eq!(
            s.synthesis.regularization,
            hinf::Regularization::Epsilon(1e-4)
        );
        assert_eq!(s.synthesis.method, crate::config::SynthesisMethod::Lmi);
        // `none` resets a key; `off` is the spelling of no regularization on --set
        let s = Scenario::load("harmonic", &["synthesis.regularization=off".into()]).unwrap();
        assert_eq!(s.synthesis.regularization, hinf::Regularization::None);
        for bad in [
            "synthesis.regularization=magic",
            "synthesis.regularization=epsilon=0",
        ] {
            let err = Scenario::load("harmonic", &[bad.into()])
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("synthesis.regularization") && err.contains("epsilon=VALUE"),
                "{err}"
            );
        }
    }

    #[test]
    fn stretching_accepts_names_and_numbers() {
        let s = Scenario::load("harmonic", &["beam.stretching=paper-literal".into()]).unwrap();
        assert!(matches!(s.beam.stretching, beam_fem::Stretching::Named(_)));
        let s = Scenario::load("harmonic", &["beam.stretching=2.5e5".into()]).unwrap();
        assert_eq!(s.beam.stretching, beam_fem::Stretching::Coefficient(2.5e5));
    }
}
