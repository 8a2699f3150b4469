//! One file format for a state-space system on disk: the plants `aeroctl hinfsyn --plant`
//! reads, the controllers `aeroctl design` writes and `aeroctl simulate --controller` reads, and
//! Python's `Controller.save`/`load` (which call this code through the bindings).
//!
//! A JSON object with the realization of
//! $$x^+ = A x + B u,\qquad y = C x + D u$$
//! as row lists, and python-control's sample time (`dt = 0`: continuous):
//!
//! ```json
//! { "A": [[0.5]], "B": [[1.0]], "C": [[2.0]], "D": [[0.0]], "dt": 0.005,
//!   "names": { "inputs": ["y"], "outputs": ["u"] }, "gamma": 1.2 }
//! ```
//!
//! `names` (signal names, each list optional) is written only when some name is set; the
//! remaining keys are the file's metadata, a serde type `M` chosen by the user of the file (a
//! controller's γ and design method, say), flattened into the same object. Keys that neither
//! the matrices nor `M` know are kept in [`StateSpaceFile::unknown_keys`], so that a strict
//! reader can refuse a misspelt key and a lenient one can ignore notes. The lower-case
//! spellings `a, b, c, d` of older plant files are read as well.

use crate::{LtiError, Mat, SampleTime, StateSpace};
use serde::de::IgnoredAny;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Signal names of a state-space file; an empty list means "unnamed".
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SignalNames {
    pub inputs: Vec<String>,
    pub outputs: Vec<String>,
    pub states: Vec<String>,
}

impl SignalNames {
    /// No name is set (the file then has no `names` key).
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty() && self.outputs.is_empty() && self.states.is_empty()
    }
}

/// No metadata: a bare state-space file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NoMetadata {}

/// A state-space system as stored in JSON, with metadata `M` (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpaceFile<M = NoMetadata> {
    #[serde(rename = "A", alias = "a")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B", alias = "b")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C", alias = "c")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D", alias = "d")]
    pub d: Vec<Vec<f64>>,
    /// Sample time in seconds; 0 = continuous (python-control's convention).
    pub dt: f64,
    #[serde(default, skip_serializing_if = "SignalNames::is_empty")]
    pub names: SignalNames,
    #[serde(flatten)]
    pub metadata: M,
    /// Keys read from the file that belong to neither the system nor `M` (never written).
    #[serde(flatten, skip_serializing)]
    pub unknown: BTreeMap<String, IgnoredAny>,
}

/// `rows` as a matrix, checking that every row has the same length; `ncols_if_empty` gives the
/// column count of a matrix without rows.
fn to_mat(what: &str, rows: &[Vec<f64>], ncols_if_empty: usize) -> Result<Mat<f64>, LtiError> {
    let nc = rows.first().map_or(ncols_if_empty, |r| r.len());
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != nc) {
        return Err(LtiError::FileFormat(format!(
            "matrix {what}: row {i} has {} entries, row 0 has {nc}",
            r.len()
        )));
    }
    Ok(Mat::from_fn(rows.len(), nc, |i, j| rows[i][j]))
}

fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn check_names(what: &str, names: &[String], len: usize) -> Result<(), LtiError> {
    if names.is_empty() || names.len() == len {
        return Ok(());
    }
    Err(LtiError::FileFormat(format!(
        "names.{what} has {} names but the system has {len} {what}",
        names.len()
    )))
}

impl<M> StateSpaceFile<M> {
    /// The file of `sys` with `metadata` and no signal names.
    pub fn new(sys: &StateSpace, metadata: M) -> Self {
        Self {
            a: rows(&sys.a),
            b: rows(&sys.b),
            c: rows(&sys.c),
            d: rows(&sys.d),
            dt: sys.dt(),
            names: SignalNames::default(),
            metadata,
            unknown: BTreeMap::new(),
        }
    }

    /// The system, with shapes, finiteness, `dt` and the lengths of the name lists checked.
    pub fn to_state_space(&self) -> Result<StateSpace, LtiError> {
        let d = to_mat("D", &self.d, 0)?;
        let a = to_mat("A", &self.a, 0)?;
        let b = to_mat("B", &self.b, d.ncols())?;
        let c = to_mat("C", &self.c, a.nrows())?;
        let d = if self.d.is_empty() {
            Mat::zeros(0, b.ncols())
        } else {
            d
        };
        let sys = StateSpace::new(a, b, c, d, SampleTime::from_dt(self.dt)?)?;
        check_names("inputs", &self.names.inputs, sys.ninputs())?;
        check_names("outputs", &self.names.outputs, sys.noutputs())?;
        check_names("states", &self.names.states, sys.nstates())?;
        Ok(sys)
    }

    /// The keys of the file that neither the system nor the metadata type read.
    pub fn unknown_keys(&self) -> Vec<&str> {
        self.unknown.keys().map(String::as_str).collect()
    }
}

impl<M: Default> StateSpaceFile<M> {
    /// The file of `sys` with default metadata.
    pub fn from_state_space(sys: &StateSpace) -> Self {
        Self::new(sys, M::default())
    }
}

impl<M: for<'de> Deserialize<'de>> StateSpaceFile<M> {
    /// Parse JSON text (unknown keys are collected, not refused: see [`Self::unknown_keys`]).
    pub fn from_json(text: &str) -> Result<Self, LtiError> {
        serde_json::from_str(text).map_err(|e| LtiError::FileFormat(e.to_string()))
    }

    /// Parse JSON text, refusing keys that neither the system nor `M` know.
    pub fn from_json_strict(text: &str) -> Result<Self, LtiError> {
        let file = Self::from_json(text)?;
        match file.unknown_keys().as_slice() {
            [] => Ok(file),
            keys => Err(LtiError::FileFormat(format!(
                "unknown key(s) {}: allowed are A, B, C, D, dt, names and the metadata keys",
                keys.join(", ")
            ))),
        }
    }
}

impl<M: Serialize> StateSpaceFile<M> {
    /// Pretty-printed JSON (one matrix entry per line), the layout every writer uses.
    pub fn to_json_pretty(&self) -> Result<String, LtiError> {
        serde_json::to_string_pretty(self).map_err(|e| LtiError::FileFormat(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    struct Meta {
        #[serde(default)]
        gamma: Option<f64>,
    }

    fn first_order() -> StateSpace {
        StateSpace::new(
            Mat::from_fn(1, 1, |_, _| 0.5),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 2.0),
            Mat::from_fn(1, 1, |_, _| -1.0),
            SampleTime::Discrete(0.005),
        )
        .unwrap()
    }

    /// Reference: the written text, character by character (the controller file layout), and
    /// the exact round trip of every f64 (shortest round-trip printing).
    #[test]
    fn write_layout_and_round_trip() {
        let mut f = StateSpaceFile::new(&first_order(), Meta { gamma: Some(0.1) });
        f.a[0][0] = 0.1 + 0.2; // 0.30000000000000004: needs all 17 digits
        let text = f.to_json_pretty().unwrap();
        assert_eq!(
            text,
            "{\n  \"A\": [\n    [\n      0.30000000000000004\n    ]\n  ],\n  \"B\": [\n    [\n      1.0\n    ]\n  ],\n  \"C\": [\n    [\n      2.0\n    ]\n  ],\n  \"D\": [\n    [\n      -1.0\n    ]\n  ],\n  \"dt\": 0.005,\n  \"gamma\": 0.1\n}"
        );
        let back = StateSpaceFile::<Meta>::from_json_strict(&text).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.to_state_space().unwrap().a[(0, 0)], 0.1 + 0.2);
    }

    /// Old plant files: lower-case keys and free notes; a strict reader names the unknown key.
    #[test]
    fn lower_case_keys_and_unknown_keys() {
        let text =
            r#"{"a":[[0.5]],"b":[[1]],"c":[[2]],"d":[[0]],"dt":0.01,"source":"x","nmeas":1}"#;
        let f = StateSpaceFile::<NoMetadata>::from_json(text).unwrap();
        assert_eq!(f.unknown_keys(), ["nmeas", "source"]);
        assert_eq!(f.to_state_space().unwrap().dt(), 0.01);
        let e = StateSpaceFile::<Meta>::from_json_strict(text).unwrap_err();
        assert!(e.to_string().contains("nmeas, source"), "{e}");
    }

    /// Bad input: ragged rows, a name list of the wrong length, a negative dt.
    #[test]
    fn bad_files_are_errors_naming_the_problem() {
        let ragged = r#"{"A":[[0.5]],"B":[[1,1]],"C":[[1],[1]],"D":[[0,1],[1]],"dt":1}"#;
        let e = StateSpaceFile::<NoMetadata>::from_json(ragged)
            .unwrap()
            .to_state_space()
            .unwrap_err();
        assert!(
            e.to_string().contains("matrix D: row 1 has 1 entries"),
            "{e}"
        );
        let mut f = StateSpaceFile::<NoMetadata>::from_state_space(&first_order());
        f.names.inputs = vec!["y".into(), "extra".into()];
        let e = f.to_state_space().unwrap_err();
        assert!(e.to_string().contains("names.inputs has 2 names"), "{e}");
        f.names.inputs = vec!["y".into()];
        let text = f.to_json_pretty().unwrap();
        assert!(text.contains("\"names\""), "{text}");
        assert_eq!(StateSpaceFile::from_json(&text).unwrap(), f);
        f.dt = -1.0;
        assert!(matches!(
            f.to_state_space(),
            Err(LtiError::InvalidSampleTime(_))
        ));
    }
}
