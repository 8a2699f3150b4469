//! 10⁴ random `aeroctl` invocations (seeded; the generator is `tests/fuzz/invocation.rs`,
//! shared with the property test), with a tally of the outcomes.
//!
//! ```text
//! cargo build --release -p sweep-cli --bin aeroctl --example fuzz_cli
//! target/release/examples/fuzz_cli target/release/aeroctl [COUNT=10000] [FIRST_SEED=0] [JOBS=2]
//! ```
//! Exits non-zero if any run panicked, aborted, went past the budget, printed an error that
//! names nothing, or left a temporary file; prints the first few of each for replay.

#[path = "../tests/fuzz/invocation.rs"]
mod invocation;

use invocation::Verdict;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(exe) = args.get(1) else {
        eprintln!("usage: fuzz_cli PATH/TO/aeroctl [COUNT] [FIRST_SEED] [JOBS]");
        std::process::exit(2);
    };
    let num = |i: usize, default: u64| args.get(i).and_then(|v| v.parse().ok()).unwrap_or(default);
    let (count, first, jobs) = (num(2, 10_000), num(3, 0), num(4, 2));
    let exe = std::path::PathBuf::from(exe);
    let next = AtomicU64::new(first);
    let tally: Mutex<BTreeMap<&'static str, u64>> = Mutex::new(BTreeMap::new());
    let failures: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let start = std::time::Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let seed = next.fetch_add(1, Ordering::Relaxed);
                if seed >= first + count {
                    break;
                }
                let dir = tempfile::tempdir().expect("scratch folder");
                let argv = invocation::invocation(seed, dir.path());
                let verdict = invocation::run(&exe, &argv, dir.path());
                let name = match &verdict {
                    Verdict::Ok => "exit 0",
                    Verdict::CleanError => "clean one-line error naming a key/option/file",
                    Verdict::Panic(_) => "PANIC",
                    Verdict::Abort(_) => "ABORT",
                    Verdict::OverBudget => "OVER BUDGET",
                    Verdict::BadMessage(_) => "BAD MESSAGE",
                    Verdict::LeftBehind(_) => "LEFT A FILE BEHIND",
                };
                *tally.lock().unwrap().entry(name).or_default() += 1;
                if !matches!(verdict, Verdict::Ok | Verdict::CleanError) {
                    failures.lock().unwrap().push(format!(
                        "seed {seed}: aeroctl {}: {verdict:?}",
                        argv.join(" ")
                    ));
                }
            });
        }
    });
    println!(
        "{count} invocations (seeds {first}..{}), {jobs} at a time, {:.0} s",
        first + count,
        start.elapsed().as_secs_f64()
    );
    for (k, v) in tally.lock().unwrap().iter() {
        println!("{v:>7}  {k}");
    }
    let failures = failures.into_inner().unwrap();
    for f in failures.iter().take(20) {
        println!("{f}");
    }
    if !failures.is_empty() {
        std::process::exit(1);
    }
}
