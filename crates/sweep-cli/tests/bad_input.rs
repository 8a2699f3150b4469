//! Issue 16's cases, each as a test: a clean error within 1 s naming the key, no panic, no
//! abort, no file left behind. (The sweep-file cases — lock, resume, grid expansion — are
//! tested with the sweep in `tests/sweep.rs`.)

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// The issue's bound on a refusal: it must come before any work, not after a long run.
const PROMPT: Duration = Duration::from_secs(1);

fn aeroctl(args: &[&str]) -> (Output, Duration) {
    let t = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_aeroctl"))
        .args(args)
        .output()
        .expect("aeroctl runs");
    (o, t.elapsed())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Run `args` with `--out` in a fresh folder; assert a prompt one-line error containing every
/// string of `needles`, exit code 1 or 2 (never 101 = panic or a signal), nothing written.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut full = args.to_vec();
    let takes_out = !matches!(args[0], "show-scenario" | "arx" | "sweep");
    if takes_out {
        full.extend(["--out", out.to_str().unwrap()]);
    }
    let (o, took) = aeroctl(&full);
    let err = stderr(&o);
    assert!(
        matches!(o.status.code(), Some(1) | Some(2)),
        "{args:?}: status {:?}, {err}",
        o.status
    );
    assert!(took < PROMPT, "{args:?} took {took:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error"), "{args:?}: {err}");
    assert!(!err.contains("internal error"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in: {err}");
    }
    assert!(
        listing(dir.path()).is_empty(),
        "{args:?} left {:?}",
        listing(dir.path())
    );
    err
}

/// Sizes have upper bounds derived from the model (memory the machine has, the work budget),
/// checked before any allocation; values are the issue's.
#[test]
fn sizes_are_refused_before_any_allocation() {
    // Work: the dense modal problem on 6002 DOFs is minutes, past the 120 s budget.
    refused(
        &["modes", "--set", "beam.elements=3000"],
        &["beam.elements = 3000", "--yes"],
    );
    // Memory: the model alone is terabytes.
    refused(
        &["modes", "--set", "beam.elements=1000000000000"],
        &["beam.elements", "memory"],
    );
    refused(
        &["simulate", "--set", "simulation.samples=1000000000000000"],
        &["simulation.samples", "memory"],
    );
    refused(
        &[
            "identify",
            "--set",
            "identification.samples=100000000000000",
        ],
        &["identification.samples"],
    );
    refused(
        &[
            "identify",
            "--set",
            "identification.validation_samples=100000000000000",
            "--set",
            "identification.samples=100000000000000",
        ],
        &["identification."],
    );
    refused(
        &[
            "simulate",
            "--set",
            "integrator.newton_max_iter=1000000000000000",
        ],
        &["integrator.newton_max_iter", "--yes"],
    );
    refused(
        &["simulate", "--set", "sampling.substeps=1000000000000"],
        &["sampling.substeps", "--yes"],
    );
    refused(
        &["flutter", "--case", "flutter", "--points", "1000000000000"],
        &["--points"],
    );
    // max_order is checked at load, against the record lengths, before the experiment.
    let e = refused(
        &["identify", "--set", "identification.max_order=1000000"],
        &["identification.max_order = 1000000"],
    );
    assert!(!e.contains("12297829382473034412"), "{e}");
    // ... and a record long enough for it is refused on the sweep's cost.
    refused(
        &[
            "identify",
            "--set",
            "identification.max_order=100000",
            "--set",
            "identification.samples=400000",
            "--set",
            "identification.validation_samples=400000",
        ],
        &["identification."],
    );
    // The largest values TOML can hold: no overflow anywhere.
    refused(
        &[
            "simulate",
            "--set",
            "simulation.samples=9223372036854775807",
        ],
        &["simulation.samples"],
    );
    refused(
        &[
            "identify",
            "--set",
            "identification.max_order=9223372036854775807",
        ],
        &["identification.max_order"],
    );
}

/// `--yes` lifts the work budget (not the memory limit): the run is then attempted.
#[test]
fn yes_lifts_the_work_budget_only() {
    let (o, _) = aeroctl(&["modes", "--json", "--yes", "--set", "beam.elements=40"]);
    assert!(o.status.success(), "{}", stderr(&o));
    refused(
        &["modes", "--yes", "--set", "beam.elements=1000000000000"],
        &["beam.elements", "memory"],
    );
}

/// Every section is validated at load, `[synthesis]` included, before any stage runs (each
/// refusal is prompt: `design` would otherwise run the experiment first).
#[test]
fn whole_scenario_is_validated_at_load() {
    refused(
        &["design", "--set", "synthesis.w_y.num=[]"],
        &["synthesis.w_y.num"],
    );
    refused(
        &["design", "--set", "synthesis.w_u.num=[0.0]"],
        &["synthesis.w_u.num"],
    );
    refused(
        &["design", "--set", "synthesis.w_y.den=[0.0, 0.0]"],
        &["synthesis.w_y.den"],
    );
    refused(
        &["design", "--set", "synthesis.w_u.den=[]"],
        &["synthesis.w_u.den"],
    );
    refused(
        &["design", "--set", "synthesis.w_y.num=[1.0, 2.0, 3.0, 4.0]"],
        &["synthesis.w_y.num", "degree"],
    );
    refused(
        &["design", "--set", "synthesis.rel_tol=-1"],
        &["synthesis.rel_tol"],
    );
    refused(
        &["design", "--set", "synthesis.design_margin=nan"],
        &["synthesis.design_margin"],
    );
    refused(
        &["identify", "--set", "synthesis.rel_tol=5"],
        &["synthesis.rel_tol"],
    );
    refused(
        &["design", "--set", "synthesis.order=99"],
        &["synthesis.order"],
    );
    refused(
        &["simulate", "--set", "actuator.location=0"],
        &["actuator.location"],
    );
    refused(
        &["simulate", "--set", "sensor.location=0"],
        &["sensor.location"],
    );
    refused(
        &[
            "simulate",
            "--set",
            "disturbance.start=0.8",
            "--set",
            "disturbance.end=0.7",
        ],
        &["disturbance.start"],
    );
    refused(
        &[
            "simulate",
            "--set",
            "actuator.location=0.9",
            "--set",
            "beam.length=0.5",
            "--set",
            "disturbance.start=0.1",
            "--set",
            "disturbance.end=0.2",
        ],
        &["actuator.location"],
    );
}

// Issue 26, item 3: an envelope grid too coarse to check between the design values, a step
// without an envelope, and a step on values that are not numbers name synthesis.envelope_step;
// a range that leaves out a design value or has no envelope names synthesis.envelope_range.
#[test]
fn envelope_grids_that_cannot_be_checked_are_refused() {
    let over = "synthesis.robust_over={\"aero.lambda\"=[0.0, 100.0, 400.0]}";
    let fixed = "synthesis.method=fixed-order";
    // `key = value` on the fixed-order envelope over `over`, refused naming the key and `needle`
    let on_envelope = |key: &str, value: &str, needle: &str| {
        let set = format!("{key}={value}");
        refused(
            &[
                "design",
                "--case",
                "flutter-near-limit",
                "--set",
                fixed,
                "--set",
                over,
                "--set",
                &set,
            ],
            &[key, needle],
        );
    };
    for (step, needle) in [("100", "too coarse"), ("0", "> 0"), ("1e-9", "more than")] {
        on_envelope("synthesis.envelope_step", step, needle);
    }
    // a range that does not hold the design values
    for (range, needle) in [("[100.0, 600.0]", "lo <= 0"), ("[0.0, 300.0]", "hi >= 400")] {
        on_envelope("synthesis.envelope_range", range, needle);
    }
    // either without an envelope
    for set in [
        "synthesis.envelope_step=5",
        "synthesis.envelope_range=[0.0, 600.0]",
    ] {
        let key = set.split('=').next().unwrap();
        refused(
            &["design", "--case", "flutter", "--set", set],
            &[key, "robust_over"],
        );
    }
    refused(
        &[
            "design",
            "--case",
            "flutter",
            "--set",
            fixed,
            "--set",
            "synthesis.robust_over={\"beam.stiffness\"=[\"plate\", \"beam\"]}",
            "--set",
            "synthesis.envelope_step=1",
        ],
        &["synthesis.envelope_step", "not numbers"],
    );
}

// Issue 26, item 3: synthesis.envelope_refinement refines a numeric envelope of linearized,
// H-infinity, warm-startable designs; anything else is refused naming the key and why.
#[test]
fn envelope_refinements_that_cannot_run_are_refused() {
    let over = "synthesis.robust_over={\"aero.lambda\"=[0.0, 100.0, 400.0]}";
    let fixed = "synthesis.method=fixed-order";
    let refine = |n: &str| format!("synthesis.envelope_refinement={n}");
    let with = |extra: &[&str], n: &str, needles: &[&str]| {
        let r = refine(n);
        let mut args = vec!["design", "--case", "flutter-near-limit", "--set", &r];
        for e in extra {
            args.extend(["--set", e]);
        }
        let mut all = vec!["synthesis.envelope_refinement"];
        all.extend(needles);
        refused(&args, &all);
    };
    with(&[], "3", &["3 is not allowed", "robust_over"]);
    with(&[fixed, over], "51", &["51 is not allowed", "0 ..= 50"]);
    with(
        &[fixed, over, "identification.method=\"arx\""],
        "2",
        &["identification.method = \"linearized\""],
    );
    with(
        &[fixed, over, "synthesis.objective=\"h2\""],
        "2",
        &["synthesis.objective = \"hinf\"", "not \"h2\""],
    );
    with(
        &[fixed, over, "synthesis.interconnection=\"paper-literal\""],
        "2",
        &["paper-literal"],
    );
    with(
        &[
            fixed,
            "synthesis.robust_over={\"beam.stiffness\"=[\"plate\", \"beam\"]}",
        ],
        "2",
        &["numeric values"],
    );
    with(&[fixed, over], "-1", &[]);
}

// Issue 26, item 3: synthesis.envelope_continuation is a Hankel tolerance coarser than
// identification.hsv_tolerance (default 1e-3, 1e-4 for a refined envelope:
// `sweep_cli::config::envelope_defaults`), below 1, for a refined envelope design, or 0 (off).
#[test]
fn envelope_continuations_that_cannot_run_are_refused() {
    let over = "synthesis.robust_over={\"aero.lambda\"=[0.0, 100.0, 400.0]}";
    let fixed = "synthesis.method=fixed-order";
    let with = |extra: &[&str], t: &str, needles: &[&str]| {
        let c = format!("synthesis.envelope_continuation={t}");
        let mut args = vec!["design", "--case", "flutter-near-limit", "--set", &c];
        args.extend(["--set", fixed, "--set", over]);
        for e in extra {
            args.extend(["--set", e]);
        }
        let mut all = vec!["synthesis.envelope_continuation"];
        all.extend(needles);
        refused(&args, &all);
    };
    let refine = "synthesis.envelope_refinement=2";
    with(
        &[],
        "1e-2",
        &["0.01 is not allowed", "envelope_refinement >= 1"],
    );
    with(
        &[refine],
        "1e-5",
        &[
            "0.00001 is not allowed",
            "above identification.hsv_tolerance = 0.0001",
            "or 0 (no continuation)",
        ],
    );
    with(
        &[refine, "identification.hsv_tolerance=1e-3"],
        "1e-4",
        &[
            "0.0001 is not allowed",
            "above identification.hsv_tolerance = 0.001",
        ],
    );
    with(&[refine], "1.5", &["1.5 is not allowed", "below 1"]);
    with(&[refine], "-1e-3", &["-0.001 is not allowed"]);
    with(
        &[refine, "identification.hsv_tolerance=1e-2"],
        "1e-3",
        &["0.001 is not allowed"],
    );
}

/// Ranges print as intervals, not as f64::MAX's 309 digits.
#[test]
fn unbounded_ranges_print_as_inequalities() {
    for (args, key) in [
        (&["modes", "--set", "beam.damping=-1"][..], "beam.damping"),
        (
            &["flutter", "--case", "flutter", "--set", "aero.lambda=-5"][..],
            "aero.lambda",
        ),
        (
            &["modes", "--set", "beam.stretching=-5"][..],
            "beam.stretching",
        ),
    ] {
        let e = refused(args, &[key, ">= 0"]);
        assert!(!e.contains("1797693") && !e.contains("e308"), "{e}");
    }
}

/// Negative option values are values (a range error naming the option), and a bad fraction is
/// reported as given.
#[test]
fn option_values_are_reported_as_given() {
    refused(&["flutter", "--lambda-max", "-1"], &["--lambda-max = -1"]);
    let dir = tempfile::tempdir().unwrap();
    let plant = dir.path().join("p.json");
    std::fs::write(
        &plant,
        r#"{"A": [[0.5]], "B": [[1, 1]], "C": [[1], [1]], "D": [[0, 1], [1, 0]], "dt": 0.1}"#,
    )
    .unwrap();
    refused(
        &[
            "hinfsyn",
            "--plant",
            plant.to_str().unwrap(),
            "--rel-tol",
            "-1",
        ],
        &["--rel-tol", "-1"],
    );
    let data = dir.path().join("d.csv");
    std::fs::write(&data, "u,y\n1,0\n0,1\n1,0\n0,1\n1,1\n0,0\n1,0\n0,1\n").unwrap();
    refused(
        &[
            "arx",
            "--data",
            data.to_str().unwrap(),
            "--validation-fraction",
            "1.5",
        ],
        &["--validation-fraction = 1.5"],
    );
    refused(
        &["arx", "--data", data.to_str().unwrap(), "--dt", "-1"],
        &["--dt = -1"],
    );
    // Found by the CLI fuzzer (seed 4233608142334918615): min-validation without a held-out
    // record failed with a message naming no option.
    refused(
        &[
            "arx",
            "--data",
            data.to_str().unwrap(),
            "--select",
            "min-validation",
        ],
        &["--select = min-validation", "--validation-fraction"],
    );
    // Issue 29: orders 1..1000 on 4000 rows ran 239 s unchecked; their poles alone (1000
    // companion eigenproblems) are estimated at minutes, past the budget.
    let long = dir.path().join("long.csv");
    let rows: String = (0..4000)
        .map(|k| format!("{k},{},{}\n", (k * 7919 % 13) as f64 - 6.0, (k % 7) as f64))
        .collect();
    std::fs::write(&long, format!("k,u,y\n{rows}")).unwrap();
    refused(
        &[
            "arx",
            "--data",
            long.to_str().unwrap(),
            "--orders",
            "1..1000",
        ],
        &["--orders = 1..1000", "min of work", "--yes"],
    );
    // A usage error from the parser itself is one line too.
    refused(&["modes", "--count", "-1"], &["--count"]);
    refused(&["modes", "--bogus"], &["--bogus"]);
}

/// TOML errors carry line, column and key.
#[test]
fn toml_errors_have_line_column_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let syntax = dir.path().join("syntax.toml");
    std::fs::write(&syntax, "[beam]\nlength = 1.0\nelements = = 3\n").unwrap();
    refused(
        &["modes", "--case", syntax.to_str().unwrap()],
        &["line 3", "column"],
    );
    let typed = dir.path().join("typed.toml");
    std::fs::write(&typed, "[beam]\nlength = 1.0\n\nelements = \"six\"\n").unwrap();
    refused(
        &["modes", "--case", typed.to_str().unwrap()],
        &["line 4", "column", "beam.elements"],
    );
    let unknown = dir.path().join("unknown.toml");
    std::fs::write(&unknown, "[beam]\nlenght = 1.0\n").unwrap();
    refused(
        &["modes", "--case", unknown.to_str().unwrap()],
        &["line 2", "beam.lenght"],
    );
}

/// A sweep's arguments: one axis per key, and no `--set` of a key the grid also sets.
#[test]
fn sweep_arguments_do_not_contradict() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.jsonl");
    let o = out.to_str().unwrap();
    refused(
        &[
            "sweep",
            "--stage",
            "simulate",
            "--grid",
            "actuator.location=0.5,1.0",
            "--grid",
            "actuator.location=0.7",
            "--out",
            o,
        ],
        &["actuator.location", "twice"],
    );
    refused(
        &[
            "sweep",
            "--stage",
            "simulate",
            "--set",
            "actuator.location=0.5",
            "--grid",
            "actuator.location=0.7,1.0",
            "--out",
            o,
        ],
        &["actuator.location", "--set"],
    );
}

/// Output sets: a failed write names the file; stale temporaries of a dead run are swept by
/// the next; a SIGTERM mid-run leaves no partial set and no temporary.
#[test]
fn output_sets_are_all_or_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // `--out` under a regular file: the error names the file it could not write.
    let blocker = dir.path().join("plain");
    std::fs::write(&blocker, "x").unwrap();
    let out = blocker.join("sub");
    let (o, _) = aeroctl(&["modes", "--out", out.to_str().unwrap()]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("plain"), "{e}");

    // Leftovers of a dead process (PID 0x7ffffffe is never live) are swept by the next run.
    let results = dir.path().join("results");
    std::fs::create_dir(&results).unwrap();
    std::fs::create_dir(results.join(".aeroctl-tmp-2147483646")).unwrap();
    std::fs::write(results.join(".aeroctl-tmp-2147483646/modes.json"), "{").unwrap();
    std::fs::write(results.join(".report.md.tmp-2147483646"), "partial").unwrap();
    let (o, _) = aeroctl(&["modes", "--out", results.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(listing(&results), ["modes.json"]);

    // SIGTERM while `identify` runs: no output folder, no temporary. Exit 128 + 15 when the
    // signal lands after the output set installed its handler, else death by the signal itself
    // (the set does not exist yet, so nothing can be left): which one depends on timing.
    let killed = dir.path().join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_aeroctl"))
        .args(["identify", "--out", killed.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    // SAFETY: signalling our own child by its PID.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let status = child.wait().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert!(
        status.code() == Some(143) || status.signal() == Some(libc::SIGTERM),
        "{status:?}"
    );
    assert!(!killed.exists());
    assert_eq!(listing(dir.path()), ["plain", "results"]);
}

/// Issue 29 (fuzzing): `--out f/sub` over a plain file is one line naming the path, with the
/// OS error once (the chain printed whole used to repeat it: "File exists (os error 17):
/// File exists (os error 17)").
#[test]
fn out_below_a_file_names_it_once() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, "x").unwrap();
    let sub = file.join("sub");
    let (o, _) = aeroctl(&["modes", "--out", sub.to_str().unwrap()]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("cannot write") && e.contains(file.to_str().unwrap()),
        "{e}"
    );
    // Said in words, before any folder is made (session 11's fuzzing).
    assert!(e.contains("is a file, not a folder"), "{e}");
    let os = e.rsplit(": ").next().unwrap().trim();
    assert_eq!(e.matches(os).count(), 1, "the OS error is repeated: {e}");
}

/// Issue 29 (fuzzing): a Newton failure names the keys that size the step and a remedy,
/// in one line (`sampling.dt = 1e308`, `simulation.initial_impulse = 1e6`).
#[test]
fn newton_failures_name_the_step_keys() {
    for set in ["sampling.dt=1e308", "simulation.initial_impulse=1e6"] {
        let (o, _) = aeroctl(&["simulate", "--set", set]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{set}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(
            e.contains("Newton")
                && e.contains("sampling.dt =")
                && e.contains("simulation.initial_impulse =")
                && e.contains("try a smaller"),
            "{set}: {e}"
        );
    }
}

/// Issue 26: a flow schedule out of range or unsorted, or where no flow is, is refused before
/// the simulation, naming `aero.lambda_schedule`, the offending point and what is allowed.
#[test]
fn bad_flow_schedules_name_the_key() {
    let simulate = |value: &str, extra: &[&str], needles: &[&str]| {
        let set = format!("aero.lambda_schedule={value}");
        let mut args = vec!["simulate", "--case", "flutter", "--set", &set];
        args.extend(extra);
        refused(&args, needles);
    };
    simulate(
        "[[0, 100], [2, 300], [1, 400]]",
        &[],
        &[
            "aero.lambda_schedule",
            "point 2 [1, 400]",
            "strictly increasing",
        ],
    );
    simulate(
        "[[0, 0], [2, -50]]",
        &[],
        &["aero.lambda_schedule", "point 1 [2, -50]", ">= 0"],
    );
    simulate(
        "[[-1, 100]]",
        &[],
        &["aero.lambda_schedule", "point 0", ">= 0 s"],
    );
    simulate("[]", &[], &["aero.lambda_schedule", "at least one point"]);
    simulate(
        "[[0, 100]]",
        &["--set", "aero.enabled=false"],
        &["aero.lambda_schedule", "aero.enabled = false"],
    );
    simulate(
        "[[0, 100]]",
        &[
            "--set",
            "aero.lambda=none",
            "--set",
            "aero.mu=none",
            "--set",
            "aero.p_inf=2",
            "--set",
            "aero.a_inf=100",
        ],
        &["aero.lambda_schedule", "nondimensional reading"],
    );
    // Not a list of [t, lambda] pairs: the deserializer names the key.
    simulate("[[0, 100, 5]]", &[], &["aero.lambda_schedule"]);
}

/// Issue 29 (fuzzing, seed 20268187): a step so large that the zero-order hold of the
/// linearized model overflows names `sampling.dt` in one line, wherever the ZOH model is built
/// (`limits`, and the linearized design model of `design`).
#[test]
fn zoh_overflow_names_the_step() {
    for args in [
        &["limits", "--case", "flutter", "--set", "sampling.dt=1e308"][..],
        &[
            "design",
            "--case",
            "flutter",
            "--set",
            "identification.method=linearized",
            "--set",
            "sampling.dt=1e308",
        ][..],
    ] {
        let (o, _) = aeroctl(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("sampling.dt = 1e308 s"), "{args:?}: {e}");
    }
}

/// Issue 26: an envelope whose check grid reaches huge models (robust_over over beam.elements,
/// or a range beyond it) is refused by the work estimate before any model is built; it used to
/// allocate until faer's 280 GB request panicked.
#[test]
fn envelope_of_huge_models_is_refused_by_the_estimate() {
    for extra in [
        &[
            "synthesis.robust_over={\"beam.elements\"=[10, 20]}",
            "synthesis.envelope_range=[10, 100000]",
        ][..],
        &["synthesis.robust_over={\"beam.elements\"=[10, 100000]}"][..],
    ] {
        let mut args = vec![
            "design",
            "--case",
            "flutter-near-limit",
            "--set",
            "synthesis.method=fixed-order",
        ];
        for kv in extra {
            args.extend(["--set", kv]);
        }
        refused(&args, &["synthesis.robust_over", "beam.elements", "memory"]);
    }
}

/// Issue 29 (fuzzing, seed 7000417): a step so long that the ZOH model's transfer function
/// vanishes to working precision (the harmonic case at `sampling.dt = 8e16` s) names
/// `sampling.dt` and the placement in one line, instead of "zeros of a system whose transfer
/// function is identically zero".
#[test]
fn zoh_vanishing_names_the_step() {
    let (o, _) = aeroctl(&[
        "limits",
        "--set",
        "beam.elements=6",
        "--set",
        "sampling.dt=80000000000000000",
        "--actuators",
        "0.5,1.0",
        "--sensors",
        "0.5,1.0",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    for part in [
        "sampling.dt = 80000000000000000 s",
        "actuator.location",
        "sensor.location",
    ] {
        assert!(e.contains(part), "{part}: {e}");
    }
}

/// Issue 26: a ramp outside the model's validity (λ ramped to 1e9: the loads drive the local
/// normal Mach number of piston theory out of range) names the flow's key, its largest value,
/// and the start, in one line.
#[test]
fn ramp_outside_piston_theory_names_the_flow() {
    let (o, _) = aeroctl(&[
        "simulate",
        "--case",
        "flutter",
        "--set",
        "aero.lambda_schedule=[[0, 0], [2, 1e9]]",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("piston theory is undefined"), "{e}");
    assert!(e.contains("aero.lambda_schedule reaches 1000000000"), "{e}");
    assert!(e.contains("simulation.initial_impulse = 0.00001"), "{e}");
}

/// Issue 26: a schedule file that is not one (unsorted, not from 0) and a closed-loop check
/// grid too coarse for a schedule are refused naming what is wrong.
#[test]
fn bad_gain_schedules_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let k = r#"{"A": [[0.5]], "B": [[1.0]], "C": [[0.1]], "D": [[0.0]], "dt": 0.001}"#;
    let file = |entries: &str| {
        format!(
            r#"{{"kind": "lambda-schedule", "variable": "aero.lambda", "rule": "piecewise-constant", "dt": 0.001, "entries": [{entries}]}}"#
        )
    };
    let write = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let entry =
        |from: u32| format!(r#"{{"from": {from}, "designed_at": {from}, "controller": {k}}}"#);
    for (name, froms, needles) in [
        (
            "unsorted.json",
            &[0, 300, 200][..],
            &["entries[2].from = 200", "greater than the previous"][..],
        ),
        (
            "late.json",
            &[100],
            &["entries[0].from", "0 (the schedule covers"],
        ),
    ] {
        let entries: Vec<String> = froms.iter().map(|&f| entry(f)).collect();
        let path = write(name, file(&entries.join(", ")));
        refused(
            &["simulate", "--case", "flutter", "--controller", &path],
            needles,
        );
    }
    let ok = write("one.json", file(&entry(0)));
    refused(
        &[
            "flutter",
            "--case",
            "flutter",
            "--controller",
            &ok,
            "--lambda-max",
            "750",
        ],
        &["--points = 81", "<= 5", "--points >= 151"],
    );
    refused(
        &["schedule", "--case", "flutter", "--step", "10"],
        &["--step = 10", "step <= 5"],
    );
}
