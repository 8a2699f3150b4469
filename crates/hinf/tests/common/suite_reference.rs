//! Golden references of the random suite: `tests/data/random_suite_reference.json`, written by
//! `benches/random_suite_slycot.py` (slycot's SB10DD: a verified bisection on regular plants
//! and on the ε-regularized singular ones, ε = 1e-2 … 1e-6 relative, each controller checked
//! on the plant as given by closed-loop eigenvalues and SLICOT's AB13DD norm).
#![allow(dead_code)]

use serde::Deserialize;

/// One plant's reference.
#[derive(Debug, Clone, Deserialize)]
pub struct Reference {
    pub index: usize,
    /// Sum of the plant's entries when the reference was made (generator unchanged?).
    pub fingerprint: f64,
    /// Lowest AB13DD closed-loop norm of a verified stabilizing slycot controller on the
    /// plant as given: an upper bound of γ_opt found independently of hinf.
    pub gamma: f64,
    /// How it was obtained (`sb10dd`, `sb10dd eps=…`).
    pub method: String,
}

/// The references by plant index (empty when the file is missing).
pub fn load() -> Vec<Reference> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/random_suite_reference.json"
    );
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    #[derive(Deserialize)]
    struct File {
        references: Vec<Reference>,
    }
    let mut r = serde_json::from_str::<File>(&text)
        .expect("random_suite_reference.json parses")
        .references;
    r.sort_by_key(|x| x.index);
    r
}

/// Panics when the plant is not the one the reference was made for (the generator or lti's
/// c2d changed: rerun the script).
#[track_caller]
pub fn check_fingerprint(r: &Reference, p: &super::random_plants::SuitePlant) {
    let f = p.fingerprint();
    assert!(
        (f - r.fingerprint).abs() <= 1e-9 * r.fingerprint.abs().max(1.0),
        "plant {} fingerprint {f} != reference {}: regenerate tests/data/random_suite_reference.json",
        p.index,
        r.fingerprint
    );
}
