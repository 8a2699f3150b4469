//! Wall-clock of `hinfstruct` on the harmonic case's 4 design plants (x_c = 0.5, 0.7, 0.9,
//! 1.0 m; `benches/data/harmonic-4-plants.json`) on one rayon thread, for the orders and
//! plant counts of BENCHMARKS.md (the criterion bench `benches/hinfstruct.rs` measures the
//! same problems; this runs in the release profile in seconds).
//!
//! `cargo run --release -p sweep-cli --example hinfstruct_timing [k,N ...] [race=M] [seed=S] [iters=N] [ratio=Q] [random=R] [no-reduced]`
//! (in sweep-cli, whose release build the CLI shares; the plants are hinf's bench data)

use hinf::{hinfstruct, GeneralizedPlant, HinfstructOptions, PlantFile};
use std::time::Instant;

fn main() {
    lti::sequential_dense_kernels();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hinf/benches/data/harmonic-4-plants.json"
    );
    let files: Vec<PlantFile> =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let all: Vec<GeneralizedPlant> = files
        .iter()
        .map(|f| GeneralizedPlant::new(f.to_state_space().unwrap(), 1, 1).unwrap())
        .collect();
    // `race=M` sets `HinfstructOptions::race_iterations`, `seed=S` the seed of the random
    // starts (to compare race schedules, and optimizers over several seeds)
    let mut opts = HinfstructOptions::default();
    let cases: Vec<(usize, usize)> = {
        let mut args: Vec<String> = std::env::args().skip(1).collect();
        args.retain(|a| {
            if let Some(m) = a.strip_prefix("race=") {
                opts.race_iterations = m.parse().expect("race=M");
                false
            } else if let Some(s) = a.strip_prefix("seed=") {
                opts.seed = s.parse().expect("seed=S");
                false
            } else if let Some(s) = a.strip_prefix("iters=") {
                opts.max_iterations = s.parse().expect("iters=N");
                false
            } else if let Some(s) = a.strip_prefix("ratio=") {
                opts.race_ratio = s.parse().expect("ratio=R");
                false
            } else if let Some(s) = a.strip_prefix("random=") {
                opts.random_starts = s.parse().expect("random=R");
                false
            } else if a == "no-reduced" {
                opts.reduced_starts = false;
                false
            } else {
                true
            }
        });
        if args.is_empty() {
            vec![(4, 4), (2, 4), (6, 4), (4, 1), (4, 2)]
        } else {
            args.iter()
                .map(|a| {
                    let (k, n) = a.split_once(',').expect("k,N");
                    (k.parse().unwrap(), n.parse().unwrap())
                })
                .collect()
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for (k, n) in cases {
        let ps = &all[all.len() - n..];
        let t = Instant::now();
        let r = pool.install(|| hinfstruct(ps, k, &opts));
        let secs = t.elapsed().as_secs_f64();
        match r {
            Ok(r) => {
                let evals: usize = r.starts.iter().map(|s| s.evaluations).sum();
                println!(
                    "k = {k}, N = {n}: {secs:.3} s, gamma {:.6}, winner {} ({} iterations), {evals} evaluations over {} starts, per-plant norms {:?}, spectral radii {:?}",
                    r.gamma,
                    r.starts[r.winning_start].kind,
                    r.iterations,
                    r.starts.len(),
                    r.plants.iter().map(|p| (p.closed_loop_norm * 1e4).round() / 1e4).collect::<Vec<_>>(),
                    r.plants.iter().map(|p| (p.spectral_radius * 1e5).round() / 1e5).collect::<Vec<_>>(),
                );
                for s in &r.starts {
                    println!(
                        "    {} gamma {:.6} it {} ev {} stop {}",
                        s.kind, s.gamma, s.iterations, s.evaluations, s.stop
                    );
                }
            }
            Err(e) => println!("k = {k}, N = {n}: {secs:.3} s, error: {e}"),
        }
    }
}
