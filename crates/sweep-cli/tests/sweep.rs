//! `aeroctl sweep` contract (issue 6): rows identical whatever `--jobs`, resumable after SIGKILL
//! with no row lost, duplicated or truncated, and a results file of another sweep is refused.

use std::process::Command;
use std::time::{Duration, Instant};

const GRID: [&str; 4] = [
    "--grid",
    "actuator.location=0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0",
    "--grid",
    "disturbance.scale=1,2",
];

fn sweep_cmd(out: &std::path::Path, jobs: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aeroctl"));
    c.args([
        "sweep",
        "--stage",
        "simulate",
        "--set",
        "simulation.samples=400",
    ])
    .args(GRID)
    .args(["--jobs", jobs, "--out", out.to_str().unwrap()]);
    c
}

fn run(out: &std::path::Path, jobs: &str) {
    let o = sweep_cmd(out, jobs).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn killed_sweep_resumes_to_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference.jsonl");
    run(&reference, "2");
    let expected = std::fs::read(&reference).unwrap();
    // Header + 16 rows, each a complete JSON line.
    assert_eq!(expected.iter().filter(|&&b| b == b'\n').count(), 17);

    // Same rows with one thread: the file does not depend on --jobs.
    let one = dir.path().join("one.jsonl");
    run(&one, "1");
    assert_eq!(std::fs::read(&one).unwrap(), expected);

    // Kill mid-way (after a few rows are on disk), then resume.
    let killed = dir.path().join("killed.jsonl");
    let mut child = sweep_cmd(&killed, "2").spawn().unwrap();
    let start = Instant::now();
    loop {
        let rows = std::fs::read(&killed)
            .map(|b| b.iter().filter(|&&c| c == b'\n').count())
            .unwrap_or(0);
        if rows >= 4 || start.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let partial = std::fs::read(&killed).unwrap();
    assert!(
        partial.len() < expected.len(),
        "the sweep finished before the kill"
    );
    run(&killed, "2");
    assert_eq!(std::fs::read(&killed).unwrap(), expected);
}

#[test]
fn a_file_from_another_sweep_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.jsonl");
    std::fs::write(&out, "{\"not\": \"a sweep\"}\n").unwrap();
    let o = sweep_cmd(&out, "1").output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("different sweep"), "{err}");
}

#[test]
fn large_grids_need_yes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.jsonl");
    let o = sweep_cmd(&out, "1")
        .args(["--max-cases", "4"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--yes"));
    assert!(!out.exists());
}
