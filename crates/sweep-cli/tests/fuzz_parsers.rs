//! Many-case property tests of the parsers a user feeds directly: the scenario TOML (file and
//! `--set` values), the plant/controller JSON and the `u,y` CSV reader. Property: every input,
//! however mangled, gives `Ok` or a typed error — never a panic. Inputs are mutations of
//! valid documents (byte edits, deleted/duplicated lines, inserted tokens), which reach deeper
//! than random bytes. Budgeted for CI: 1500 cases per parser, about a second each.

use proptest::prelude::*;
use sweep_cli::controller::ControllerFile;
use sweep_cli::scenario::BUILTIN;
use sweep_cli::Scenario;

const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "\n",
    "#",
    ".",
    "-",
    "nan",
    "inf",
    "1e308",
    "-1",
    "0",
    "18446744073709551616",
    "true",
    "[beam]",
    "[[x]]",
    "elements",
    "= []",
    "\u{0}",
    "é",
    "\\",
];

/// A mutation of `text`: `edits` of (position, kind, token) applied in turn.
fn mutate(text: &str, edits: &[(usize, u8, usize)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(pos, kind, tok) in edits {
        let at = if s.is_empty() { 0 } else { pos % (s.len() + 1) };
        match kind % 4 {
            0 => {
                s.splice(at..at, TOKENS[tok % TOKENS.len()].chars());
            }
            1 if at < s.len() => {
                s.remove(at);
            }
            2 => {
                // Delete from here to the end of the line.
                let end = s[at..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(s.len(), |e| at + e);
                s.drain(at..end);
            }
            _ => {
                // Duplicate the line that contains `at`.
                let start = s[..at]
                    .iter()
                    .rposition(|&c| c == '\n')
                    .map_or(0, |b| b + 1);
                let end = s[at..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(s.len(), |e| at + e);
                let line: Vec<char> = s[start..end].to_vec();
                s.splice(end..end, std::iter::once('\n').chain(line));
            }
        }
    }
    s.into_iter().collect()
}

fn edits() -> impl Strategy<Value = Vec<(usize, u8, usize)>> {
    prop::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 1..6)
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        ..ProptestConfig::default()
    }
}

const PLANT: &str = r#"{"A": [[0.5, 0.1], [0, 0.2]], "B": [[1, 0], [0, 1]],
 "C": [[1, 0], [0, 1]], "D": [[0, 0], [0, 0]], "dt": 0.1}"#;

const CONTROLLER: &str = r#"{"A": [[0.5]], "B": [[1]], "C": [[2]], "D": [[0]], "dt": 0.005,
 "gamma": 1.2, "method": "riccati", "interconnection": "weighted"}"#;

proptest! {
    #![proptest_config(config(1500))]

    /// Scenario files: a mangled built-in case loads or is refused with a typed error; a
    /// syntax error carries its line and column.
    #[test]
    fn scenario_files_never_panic(which in 0usize..2, e in edits()) {
        let text = mutate(BUILTIN[which].1, &e);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, &text).unwrap();
        match Scenario::load(path.to_str().unwrap(), &[]) {
            Ok(s) => prop_assert!(s.validate().is_ok()),
            Err(sweep_cli::ScenarioError::Syntax { line, column, .. }) => {
                prop_assert!(line >= 1 && column >= 1);
            }
            Err(_) => {}
        }
    }

    /// `--set` values: any token sequence as the value of any key.
    #[test]
    fn override_values_never_panic(
        key in prop::sample::select(vec![
            "beam.elements", "beam.length", "synthesis.w_y", "synthesis.w_y.num",
            "identification.max_order", "aero.lambda", "sampling.substeps", "beam",
            "synthesis.order", "x.y.z",
        ]),
        e in edits(),
    ) {
        let value = mutate("1", &e);
        let _ = Scenario::load("harmonic", &[format!("{key}={value}")]);
    }

    /// Plant JSON (`aeroctl hinfsyn --plant`): parsed and checked, or refused.
    #[test]
    fn plant_json_never_panics(e in edits()) {
        let text = mutate(PLANT, &e);
        if let Ok(f) = hinf::PlantFile::from_json(&text) {
            let _ = f.to_state_space();
        }
    }

    /// Controller JSON (`aeroctl simulate --controller`).
    #[test]
    fn controller_json_never_panics(e in edits()) {
        let text = mutate(CONTROLLER, &e);
        if let Ok(f) = serde_json::from_str::<ControllerFile>(&text) {
            let _ = f.to_state_space();
        }
    }

    /// The `u,y` CSV reader (`aeroctl arx --data`).
    #[test]
    fn csv_reader_never_panics(e in edits(), dt in prop::sample::select(vec![5e-3, 0.0, -1.0, f64::NAN])) {
        let text = mutate("k,u,y\n0,1.5,0\n1,-2,0.25\n2,0.5,1e-3\n", &e);
        let _ = sysid::IoData::read_csv(std::io::Cursor::new(text), dt);
    }
}
