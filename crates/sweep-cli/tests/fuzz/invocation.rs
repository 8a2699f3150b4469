//! Random `aeroctl` invocations from a seed, and the check of one run's outcome.
//!
//! Shared (by `#[path]`) by the property test `tests/fuzz_cli.rs` and the long run
//! `examples/fuzz_cli.rs`. Each invocation is a command with a few random `--set` overrides
//! (valid, out-of-range, huge, non-finite, wrongly typed, unknown keys) and random option
//! values; sizes that a valid run would spend time on are kept small, so a correct program
//! answers every invocation within the budget: exit 0, or exit 1/2 with one line on stderr that
//! names a key, an option or a file.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Wall-clock budget of one invocation.
pub const BUDGET: Duration = Duration::from_secs(20);

/// Scenario keys with a generator of plausible values (small, so valid runs are quick).
const KEYS: &[(&str, &[&str])] = &[
    (
        "beam.elements",
        &[
            "4",
            "8",
            "0",
            "-3",
            "3000",
            "1000000000000",
            "9223372036854775807",
            "2.5",
            "x",
        ],
    ),
    (
        "beam.length",
        &["1", "0", "-1", "nan", "inf", "1e308", "\"a\""],
    ),
    ("beam.thickness", &["0.002", "0", "-0.002", "nan"]),
    ("beam.damping", &["0.05", "-1", "inf"]),
    ("beam.poisson", &["0.3", "0.5", "-1", "2"]),
    (
        "beam.stretching",
        &["stretching", "none", "-5", "1e5", "bogus"],
    ),
    ("beam.clamp", &["penalty", "eliminate", "glue"]),
    ("beam.penalty_scale", &["1e4", "0", "-1"]),
    ("aero.enabled", &["true", "false", "3"]),
    ("aero.lambda", &["600", "-5", "nan", "none"]),
    ("aero.mu", &["0.1", "0", "none"]),
    ("aero.mach", &["8", "0.8", "1"]),
    ("aero.p_inf", &["1.88", "none", "-1"]),
    ("disturbance.start", &["0.7", "0", "0.9", "-1", "2"]),
    ("disturbance.end", &["0.8", "0.7", "1.5"]),
    ("disturbance.amplitude", &["1e-3", "0", "nan"]),
    ("actuator.location", &["1", "0", "0.5", "1.3", "-0.1"]),
    ("sensor.location", &["1", "0", "0.25", "7"]),
    ("sampling.dt", &["5e-3", "0", "-1", "1e-9", "nan"]),
    ("sampling.substeps", &["2", "5", "0", "1000000000000"]),
    ("integrator.rho_inf", &["0.9", "1.5", "-0.1"]),
    ("integrator.newton_tol", &["1e-10", "0", "-1"]),
    (
        "integrator.newton_max_iter",
        &["20", "0", "1000000000000000"],
    ),
    ("simulation.samples", &["50", "0", "1000000000000000", "-1"]),
    ("simulation.initial_impulse", &["0", "1e-5", "nan"]),
    (
        "identification.samples",
        &["200", "10", "0", "100000000000000"],
    ),
    ("identification.validation_samples", &["100", "5", "0"]),
    ("identification.max_order", &["3", "0", "40", "1000000"]),
    ("identification.sigma", &["1e-4", "0", "-1"]),
    ("identification.seed", &["1", "-1", "18446744073709551615"]),
    ("identification.selection", &["paper", "aic", "best"]),
    ("synthesis.order", &["2", "0", "99", "none"]),
    ("synthesis.rel_tol", &["1e-6", "0", "-1", "5"]),
    ("synthesis.design_margin", &["0.01", "-1", "nan"]),
    ("synthesis.method", &["riccati", "lmi", "magic"]),
    (
        "synthesis.interconnection",
        &["weighted", "paper-literal", "x"],
    ),
    (
        "synthesis.w_y.num",
        &["[7.75, -7.75]", "[]", "[0.0]", "[1, 2, 3, 4]", "[nan]"],
    ),
    (
        "synthesis.w_y.den",
        &["[1.0, -0.99, 0.98]", "[0.0, 0.0]", "[]", "[1.0]"],
    ),
    ("synthesis.w_u.den", &["[1.0, 0.01]", "[0]", "[1, 2]"]),
    ("synthesis.w_u.kind", &["discrete", "gain", "continuous"]),
    ("beam.lenght", &["2"]),
    ("nosection.key", &["1"]),
];

/// Option values for the commands' own options.
const NUMBERS: &[&str] = &[
    "1",
    "0",
    "-1",
    "2",
    "5",
    "1.5",
    "-0.5",
    "1e-6",
    "nan",
    "inf",
    "1e308",
    "abc",
    "1000000000000",
];

fn pick<'a>(rng: &mut ChaCha8Rng, xs: &[&'a str]) -> &'a str {
    xs[rng.random_range(0..xs.len())]
}

/// Overrides that keep a valid run small: short records, low orders, coarse meshes.
const SMALL: &[&str] = &[
    "--set",
    "beam.elements=6",
    "--set",
    "sampling.substeps=4",
    "--set",
    "simulation.samples=60",
    "--set",
    "identification.samples=160",
    "--set",
    "identification.validation_samples=80",
    "--set",
    "identification.max_order=4",
];

/// The invocation number `seed`; `dir` is a scratch folder for `--out`, scenario files and
/// data files it may refer to.
pub fn invocation(seed: u64, dir: &Path) -> Vec<String> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let commands = [
        "show-scenario",
        "modes",
        "flutter",
        "simulate",
        "identify",
        "design",
        "arx",
        "hinfsyn",
        "sweep",
    ];
    let command = commands[rng.random_range(0..commands.len())];
    let mut args: Vec<String> = vec![command.to_string()];
    let s = |v: &str| v.to_string();
    match command {
        "arx" => {
            let data = dir.join("data.csv");
            let text = match rng.random_range(0..4) {
                0 => "u,y\n".to_string(),
                1 => "u,y\n1,2\nx,3\n".to_string(),
                _ => {
                    let mut t = String::from("k,u,y\n");
                    let mut y = 0.0f64;
                    for k in 0..120 {
                        let u = ((k * 7919) % 13) as f64 - 6.0;
                        y = 0.8 * y + 0.1 * u;
                        t.push_str(&format!("{k},{u},{y}\n"));
                    }
                    t
                }
            };
            std::fs::write(&data, text).expect("scratch data file");
            args.extend([s("--data"), data.display().to_string()]);
            if rng.random_bool(0.5) {
                let orders = ["1..4", "0..3", "3..1", "1..1000000000", "2", "x", "-1..2"];
                args.extend([s("--orders"), s(pick(&mut rng, &orders))]);
            } else {
                args.extend([s("--orders"), s("1..4")]);
            }
            for opt in ["--dt", "--validation-fraction"] {
                if rng.random_bool(0.5) {
                    args.extend([s(opt), s(pick(&mut rng, NUMBERS))]);
                }
            }
            if rng.random_bool(0.3) {
                args.extend([s("--select"), s(pick(&mut rng, &["aic", "paper", "worst"]))]);
            }
            return args;
        }
        "hinfsyn" => {
            let plant = dir.join("plant.json");
            let text = match rng.random_range(0..4) {
                0 => {
                    r#"{"A": [[0.5]], "B": [[1, 1]], "C": [[1], [1]], "D": [[0, 1], [1, 0]], "dt": 0.1}"#
                }
                1 => r#"{"A": [[0.5, 1]], "B": [[1]], "C": [[1]], "D": [[0]], "dt": 0.1}"#,
                2 => r#"{"A": [[nan]]}"#,
                _ => {
                    r#"{"A": [[0.9]], "B": [[1, 1]], "C": [[1], [1]], "D": [[0, 0], [0, 0]], "dt": -1}"#
                }
            };
            std::fs::write(&plant, text).expect("scratch plant file");
            args.extend([s("--plant"), plant.display().to_string()]);
            for opt in ["--nmeas", "--ncon", "--rel-tol"] {
                if rng.random_bool(0.4) {
                    args.extend([s(opt), s(pick(&mut rng, NUMBERS))]);
                }
            }
            if rng.random_bool(0.3) {
                args.extend([s("--method"), s(pick(&mut rng, &["riccati", "lmi", "x"]))]);
            }
            return args;
        }
        _ => {}
    }
    if command == "sweep" {
        args.extend(["--stage", "simulate", "--jobs", "1"].map(s));
    }
    args.extend(SMALL.iter().map(|a| s(a)));
    if rng.random_bool(0.2) {
        args.extend([
            s("--case"),
            s(pick(
                &mut rng,
                &["flutter", "harmonic", "nosuch", "missing.toml"],
            )),
        ]);
        if args.last().is_some_and(|c| c == "flutter") {
            // The flutter case at T_s = 1 ms: keep its records as short as the others.
            args.extend(["--set", "simulation.samples=60"].map(s));
        }
    }
    if rng.random_bool(0.15) {
        let file = dir.join("scenario.toml");
        let texts = [
            "[beam]\nelements = 6\n",
            "[beam]\nelements = \n",
            "[beam\nelements = 6\n",
            "[beam]\nelements = \"six\"\n",
            "[beam]\nlenght = 1\n",
            "[synthesis]\nw_y = { kind = \"discrete\", num = [], den = [1.0] }\n",
        ];
        std::fs::write(&file, pick(&mut rng, &texts)).expect("scratch scenario file");
        args.extend([s("--case"), file.display().to_string()]);
    }
    for _ in 0..rng.random_range(0..4) {
        let (key, values) = KEYS[rng.random_range(0..KEYS.len())];
        args.extend([s("--set"), format!("{key}={}", pick(&mut rng, values))]);
    }
    match command {
        "modes" if rng.random_bool(0.5) => {
            args.extend([s("--count"), s(pick(&mut rng, NUMBERS))]);
        }
        "flutter" => {
            let points = pick(&mut rng, &["5", "1", "0", "-2", "1000000000000", "x"]);
            args.extend([s("--points"), s(points)]);
            if rng.random_bool(0.5) {
                args.extend([s("--lambda-max"), s(pick(&mut rng, NUMBERS))]);
            }
        }
        "sweep" => {
            let grids = [
                "actuator.location=0.5,1.0",
                "beam.elements=4..5",
                "actuator.location=0.5,1.0 --grid actuator.location=0.7",
                "beam.elements=6,8",
                "nokey",
                "identification.seed=3..1",
            ];
            for g in pick(&mut rng, &grids).split(" --grid ") {
                args.extend([s("--grid"), s(g)]);
            }
            args.extend([s("--out"), dir.join("sweep.jsonl").display().to_string()]);
            return args;
        }
        _ => {}
    }
    if rng.random_bool(0.5) && command != "show-scenario" {
        args.extend([s("--out"), dir.join("out").display().to_string()]);
    }
    if rng.random_bool(0.1) {
        args.push(s(pick(&mut rng, &["--bogus", "-x", "--json", "--yes"])));
    }
    args
}

/// What one run did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    Ok,
    /// A clean error: non-zero exit, one line, naming a key, option or file.
    CleanError,
    Panic(String),
    Abort(String),
    OverBudget,
    /// More than one line on stderr, or an error that names nothing.
    BadMessage(String),
    /// An output folder left partially written, or a stray temporary file.
    LeftBehind(String),
}

/// Whether a one-line error names a key (`section.key`), an option (`--name`) or a file.
fn names_something(line: &str, args: &[String]) -> bool {
    let words: Vec<&str> = line
        .split(|c: char| c.is_whitespace() || c == '\'' || c == '`' || c == ',' || c == ':')
        .collect();
    let key = words.iter().any(|w| {
        let parts: Vec<&str> = w.split('.').collect();
        parts.len() >= 2
            && parts
                .iter()
                .all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
    });
    let option = words.iter().any(|w| w.starts_with("--") && w.len() > 2);
    let file = args
        .iter()
        .filter(|a| a.contains('/') || a.ends_with(".toml"))
        .any(|a| line.contains(a.as_str()));
    let case = line.contains("unknown case");
    // "scenario key NAME: unknown field": a section name is a key too.
    let key = key || line.contains("scenario key ");
    key || option || file || case
}

/// Run `aeroctl` (binary `exe`) with `args`, killing it past [`BUDGET`].
pub fn run(exe: &Path, args: &[String], dir: &Path) -> Verdict {
    let start = Instant::now();
    let mut child = Command::new(exe)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("aeroctl starts");
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait on aeroctl") {
            break st;
        }
        if start.elapsed() > BUDGET {
            let _ = child.kill();
            let _ = child.wait();
            return Verdict::OverBudget;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut err);
    }
    if let Some(stray) = stray_files(dir) {
        return Verdict::LeftBehind(stray);
    }
    use std::os::unix::process::ExitStatusExt;
    if let Some(sig) = status.signal() {
        return Verdict::Abort(format!("signal {sig}: {err}"));
    }
    if err.contains("internal error") || err.contains("panicked") || status.code() == Some(101) {
        return Verdict::Panic(err);
    }
    if status.success() {
        return Verdict::Ok;
    }
    let lines: Vec<&str> = err.trim_end().lines().collect();
    if lines.len() != 1 || !lines[0].starts_with("error") {
        return Verdict::BadMessage(err);
    }
    if names_something(lines[0], args) {
        Verdict::CleanError
    } else {
        Verdict::BadMessage(err)
    }
}

/// A temporary file or folder of aeroctl's left in `dir` or its `out` folder.
fn stray_files(dir: &Path) -> Option<String> {
    for d in [dir.to_path_buf(), dir.join("out")] {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.contains("aeroctl-tmp-")
                || name.contains("aeroctl-commit-")
                || name.contains(".tmp-")
            {
                return Some(d.join(name).display().to_string());
            }
        }
    }
    None
}
