//! The `aeroctl` command-line contract (DESIGN.md "Interfaces"): JSON on stdout, one-line errors
//! on stderr with a non-zero exit, no partial output files.

use std::process::{Command, Output};

fn aeroctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeroctl"))
        .args(args)
        .output()
        .expect("aeroctl runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Bad input: a clear one-line error naming the parameter, non-zero exit, no file written.
#[test]
fn bad_values_are_one_line_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let cases: &[(&[&str], &str)] = &[
        (&["modes", "--set", "beam.thickness=-1"], "beam.thickness"),
        (&["modes", "--set", "beam.elements=0"], "beam.elements"),
        (&["modes", "--set", "beam.lenght=2"], "beam.lenght"),
        (
            &["modes", "--set", "actuator.location=1.3"],
            "actuator.location",
        ),
        (
            &["simulate", "--set", "sampling.substeps=0"],
            "sampling.substeps",
        ),
        (
            &["simulate", "--set", "disturbance.start=0.9"],
            "disturbance.start",
        ),
        (
            &["flutter", "--case", "flutter", "--set", "aero.mach=0.8"],
            "aero.mach",
        ),
        (
            &["flutter", "--case", "flutter", "--set", "aero.lambda=-5"],
            "aero.lambda",
        ),
        (
            &["modes", "--set", "beam.youngs_modulus=nan"],
            "beam.youngs_modulus",
        ),
        (&["modes", "--case", "nosuchcase"], "nosuchcase"),
    ];
    for (args, key) in cases {
        let mut full: Vec<&str> = args.to_vec();
        full.extend(["--out", out.to_str().unwrap()]);
        let o = aeroctl(&full);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} should fail");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} left output behind");
    }
}

/// Reference: analytic Euler–Bernoulli cantilever roots (DESIGN.md); the FE values of the default
/// 20-element mesh agree to 1e-4 relative (the beam-fem tests verify the same from the library).
#[test]
fn modes_json_matches_analytic_values() {
    // Mode 5 on the default 20-element mesh is 1.7e-4 off (the h⁴ discretization error), so
    // the 1e-4 check runs on 40 elements, where the error is 16x smaller.
    let o = aeroctl(&["modes", "--json", "--set", "beam.elements=40"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let err = v["relative_error"].as_array().unwrap();
    assert_eq!(err.len(), 5);
    for e in err {
        assert!(e.as_f64().unwrap().abs() < 1e-4, "{v}");
    }
}

/// `show-scenario` prints a scenario that, read back as a file, resolves to the same scenario.
#[test]
fn show_scenario_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let o = aeroctl(&[
        "show-scenario",
        "--case",
        "flutter",
        "--set",
        "beam.elements=12",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = dir.path().join("s.toml");
    std::fs::write(&path, &o.stdout).unwrap();
    let a = aeroctl(&["show-scenario", "--case", path.to_str().unwrap(), "--json"]);
    let b = aeroctl(&[
        "show-scenario",
        "--case",
        "flutter",
        "--set",
        "beam.elements=12",
        "--json",
    ]);
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(a.stdout, b.stdout);
}

/// Reference: Scherer, Gahinet & Chilali (IEEE TAC 1997) Ex. 7, γ_opt = 9.5080855
/// (`shared/testdata/published-vectors.json`, T6). The bisection runs to 1e-6 relative, so the
/// reported upper end of the bracket is within 2e-6 of the published value.
#[test]
fn hinfsyn_reproduces_scherer_gahinet_chilali_example_7() {
    let dir = tempfile::tempdir().unwrap();
    let plant = dir.path().join("sgc7.json");
    std::fs::write(
        &plant,
        r#"{"A": [[0, 10, 2], [-1, 1, 0], [0, 2, -5]],
            "B": [[1, 0], [0, 1], [1, 0]],
            "C": [[1, 0, 0], [0, 0, 0], [0, 1, 0]],
            "D": [[0, 0], [0, 1], [2, 0]], "dt": 0}"#,
    )
    .unwrap();
    let o = aeroctl(&["hinfsyn", "--plant", plant.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let hi = v["gamma_opt_bracket"][1].as_f64().unwrap();
    assert!((hi / 9.5080855 - 1.0).abs() < 2e-6, "{v}");
    assert_eq!(v["controller"]["A"].as_array().unwrap().len(), 3);
}

/// A singular plant the exact shift cannot regularize (`D12 = D21 = 0` with `D11 = 0.5` in
/// the deficient row and column; tests/regularization.rs of hinf): `--regularization auto`
/// (the default) solves it by the ε-series, `--method lmi` is in the shipped build, and the
/// analytic γ_opt = 0.5 + 1/√2 (Carathéodory–Fejér, see that test) is met to 1e-5
/// (ε-series) and 1e-3 (Clarabel's LMI accuracy). Bad option values are one-line errors.
#[test]
fn hinfsyn_solves_singular_plants_and_checks_its_options() {
    let dir = tempfile::tempdir().unwrap();
    let plant = dir.path().join("singular.json");
    std::fs::write(
        &plant,
        r#"{"A": [[0.5]], "B": [[1, 1]], "C": [[1], [1]], "D": [[0.5, 0], [0, 0]], "dt": 0.1}"#,
    )
    .unwrap();
    let p = plant.to_str().unwrap();
    let gopt = 0.5 + 0.5f64.sqrt();
    for (args, tol) in [(&[][..], 1e-5), (&["--method", "lmi"][..], 1e-3)] {
        let mut all = vec!["hinfsyn", "--plant", p, "--json"];
        all.extend_from_slice(args);
        let o = aeroctl(&all);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let g = v["gamma"].as_f64().unwrap();
        assert!(
            g >= gopt * (1.0 - 1e-9) && g <= gopt * (1.0 + tol),
            "{args:?}: {v}"
        );
        let route = v["route"].as_str().unwrap();
        assert!(
            route.starts_with(if args.is_empty() { "epsilon=" } else { "lmi" }),
            "{v}"
        );
    }
    for (args, needle) in [
        (&["--regularization", "magic"][..], "--regularization"),
        (&["--regularization", "epsilon=-1"][..], "epsilon=VALUE"),
        (&["--method", "magic"][..], "--method"),
        (&["--regularization", "shift"][..], "shift does not apply"),
    ] {
        let mut all = vec!["hinfsyn", "--plant", p];
        all.extend_from_slice(args);
        let o = aeroctl(&all);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Bad input to `arx`: a CSV with text in a numeric field, a missing column, orders 0.
#[test]
fn arx_bad_input_names_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "u,y\n1,2\n3,abc\n").unwrap();
    let missing = dir.path().join("missing.csv");
    std::fs::write(&missing, "u,z\n1,2\n").unwrap();
    let cases: [(&[&str], &str); 3] = [
        (&["arx", "--data", bad.to_str().unwrap()], "abc"),
        (&["arx", "--data", missing.to_str().unwrap()], "y"),
        (
            &["arx", "--data", bad.to_str().unwrap(), "--orders", "0..3"],
            "--orders",
        ),
    ];
    for (args, needle) in cases {
        let o = aeroctl(args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Stages run alone from saved results: `design --identification` on the `identification.json`
/// written by `identify --out` gives the same controller, bit for bit, as `design` running the
/// experiment itself (reference: the one-shot command; the JSON keeps f64 round-trip exact).
/// A saved identification at another sample time is refused with a one-line error.
#[test]
fn design_runs_alone_from_a_saved_identification() {
    let dir = tempfile::tempdir().unwrap();
    let saved = dir.path().join("id");
    let fast = [
        "--set",
        "identification.samples=600",
        "--set",
        "identification.max_order=6",
    ];
    let mut args = vec!["identify", "--out", saved.to_str().unwrap()];
    args.extend(fast);
    let o = aeroctl(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = saved.join("identification.json");

    let mut alone = vec![
        "design",
        "--json",
        "--identification",
        file.to_str().unwrap(),
    ];
    alone.extend(fast);
    let mut direct = vec!["design", "--json"];
    direct.extend(fast);
    let a = aeroctl(&alone);
    let d = aeroctl(&direct);
    assert!(
        a.status.success() && d.status.success(),
        "{}{}",
        stderr(&a),
        stderr(&d)
    );
    let a: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    let d: serde_json::Value = serde_json::from_slice(&d.stdout).unwrap();
    assert_eq!(a["controller"], d["controller"]);
    assert_eq!(a["design"]["gamma"], d["design"]["gamma"]);

    let mut wrong = alone.clone();
    wrong.extend(["--set", "sampling.dt=0.001"]);
    let o = aeroctl(&wrong);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("sampling.dt"), "{e}");
}
