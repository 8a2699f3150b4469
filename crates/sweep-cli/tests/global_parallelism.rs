//! The project standard "results are deterministic: the same bits whatever the threads or
//! executor" against faer's *global* parallelism (issue 26): the library's results must not
//! depend on whether the calling program ran `faer::set_global_parallelism` (`aeroctl` and the
//! Python module run `lti::sequential_dense_kernels`, a library user need not). This file is
//! its own test binary, with one test, because it changes that process-wide setting.

use faer::Par;
use lti::{Mat, StateSpace};
use sweep_cli::Scenario;

fn bits(m: &Mat<f64>) -> Vec<u64> {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)].to_bits()))
        .collect()
}

fn system_bits(s: &StateSpace) -> Vec<Vec<u64>> {
    vec![bits(&s.a), bits(&s.b), bits(&s.c), bits(&s.d)]
}

fn load(case: &str, overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(case, &o).unwrap()
}

/// Representative library computations, as `(what, result)`: every float printed by `{:?}` or
/// serde_json, both the shortest text that reads back to the same bits, so equal strings are
/// equal bits.
fn computations() -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    // The balanced truncation of an unstable model (stable/unstable split, Gramians, SVD, LU):
    // the exact ZOH model of the linearized FEM at λ = 600 (far above flutter, λ_cr ≈ 140.7).
    let deep = load(
        "flutter",
        &["identification.method=linearized", "aero.lambda=600.0"],
    );
    let m = sweep_cli::linearized::linearized_model(&deep).unwrap();
    out.push((
        "linearized FEM at λ = 600: reduction report",
        serde_json::to_string(&m).unwrap(),
    ));
    out.push((
        "linearized FEM at λ = 600: reduced model",
        format!("{:?}", system_bits(&m.model)),
    ));
    // hinfsyn (Riccati γ-iteration, verified norms) on the reduced model of the near-limit case.
    let near = load("flutter-near-limit", &[]);
    let (_, d) = sweep_cli::design::design_linearized(&near).unwrap();
    out.push((
        "hinfsyn on flutter-near-limit",
        serde_json::to_string(&d).unwrap(),
    ));
    // The ARX order sweep of the flutter case's random-input experiment, and sysid's own
    // parallel tall-skinny QR (`Par::rayon(2)`), which must give the sequential bits.
    let id = sweep_cli::identification::identify(&load("flutter", &[])).unwrap();
    out.push((
        "ARX identification of flutter",
        serde_json::to_string(&id).unwrap(),
    ));
    let e = &id.estimation;
    let data = sysid::IoData::new(e.u.clone(), e.y.clone(), e.dt).unwrap();
    let options = sysid::SweepOptions::default();
    let seq = sysid::sweep_with(&data, None, &options, Par::Seq).unwrap();
    let par = sysid::sweep_with(&data, None, &options, Par::rayon(2)).unwrap();
    out.push((
        "ARX sweep, sequential QR",
        serde_json::to_string(&seq).unwrap(),
    ));
    out.push((
        "ARX sweep, rayon(2) QR",
        serde_json::to_string(&par).unwrap(),
    ));
    out
}

// Reference: the same computations with faer's global setting at `Par::Seq` (what `aeroctl`
// sets). faer 0.24's default is `Par::rayon(0)` (every thread); `Par::rayon(2)` is the same on
// this 2-core machine and fixed elsewhere.
#[test]
fn library_results_do_not_depend_on_faers_global_parallelism() {
    faer::set_global_parallelism(Par::rayon(2));
    let threaded = computations();
    faer::set_global_parallelism(Par::Seq);
    let sequential = computations();
    let differ: Vec<&str> = threaded
        .iter()
        .zip(&sequential)
        .filter(|(t, s)| t.1 != s.1)
        .map(|(t, _)| t.0)
        .collect();
    assert!(
        differ.is_empty(),
        "differ between Par::rayon(2) and Par::Seq: {differ:?}"
    );
    // sysid's parallel QR is deterministic by design (fixed segments and reduction tree)
    assert_eq!(sequential[4].1, sequential[5].1);
}
