//! The whole COMPleib suite (78 continuous plants, tests/data/compleib): `hinfsyn` with the
//! default options on every plant, each result judged by tests/common/compleib.rs (closed
//! loop formed and checked independently), one table row per plant and a summary.
//!
//! ```sh
//! cargo run --release -p hinf --all-features --example compleib              # table + summary
//! cargo run --release -p hinf --example compleib -- --plant AC5 --plant HE1   # some plants
//! cargo run --release -p hinf --example compleib -- --json /tmp/ours.json     # for benches/compleib_slycot.py
//! cargo run --release -p hinf --example compleib -- --random                 # the seeded random continuous suite
//! cargo run --release -p hinf --example compleib -- --random --seed 7        # another seed's (no test uses it)
//! cargo run --release -p hinf --example compleib -- --random --seed 15 --index 30 --notes  # one plant
//! ```
#[path = "../tests/common/compleib.rs"]
mod compleib;
#[path = "../tests/common/independent.rs"]
mod independent;
#[path = "../tests/common/random_continuous.rs"]
mod random_continuous;

use independent::median;

fn main() {
    lti::sequential_dense_kernels();
    let args: Vec<String> = std::env::args().collect();
    let json = args
        .windows(2)
        .find(|w| w[0] == "--json")
        .map(|w| w[1].clone());
    let seed = args.windows(2).find(|w| w[0] == "--seed").map(|w| {
        w[1].parse::<u64>()
            .expect("--seed takes an unsigned integer")
    });
    let plants: Vec<compleib::Plant> = if args.iter().any(|a| a == "--random") {
        let suite = seed.map_or_else(random_continuous::suite, random_continuous::suite_of);
        // `--index I`: only plant #I of the suite
        let only = args.windows(2).find(|w| w[0] == "--index").map(|w| {
            w[1].parse::<usize>()
                .expect("--index takes a plant number of the random suite")
        });
        suite
            .iter()
            .filter(|p| only.is_none_or(|i| p.index == i))
            .map(Into::into)
            .collect()
    } else {
        compleib::plants_named_in(&args)
    };
    println!("{}", compleib::header());
    let mut outcomes = Vec::new();
    for p in &plants {
        let o = compleib::judge(p);
        println!("{}", compleib::row(&o));
        if args.iter().any(|a| a == "--notes") {
            o.notes.iter().for_each(|n| println!("    {n}"));
        }
        outcomes.push(o);
    }
    let pass = outcomes.iter().filter(|o| o.pass()).count();
    let mut times: Vec<f64> = outcomes.iter().map(|o| o.seconds).collect();
    let worst_t = times.iter().cloned().fold(0.0, f64::max);
    let mut ratios: Vec<f64> = outcomes
        .iter()
        .filter_map(|o| Some(o.verdict.as_ref()?.norm / o.gamma_ref.filter(|g| *g > 0.0)?))
        .collect();
    let worst_r = ratios.iter().cloned().fold(0.0, f64::max);
    // the random suite has no reference: the verified norm against the proven lower bound
    let mut to_lower: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.lower_bound > 0.0)
        .filter_map(|o| Some(o.verdict.as_ref()?.norm / o.lower_bound))
        .filter(|r| r.is_finite())
        .collect();
    let worst_l = to_lower.iter().cloned().fold(0.0, f64::max);
    println!(
        "verified norm / proven lower bound (where > 0): median {:.6}, worst {worst_l:.6} ({} plants)",
        median(&mut to_lower),
        to_lower.len()
    );
    println!(
        "pass {pass} of {}; time median {:.3} s, worst {worst_t:.3} s; verified norm / reference median {:.6}, worst {worst_r:.6}",
        outcomes.len(),
        median(&mut times),
        median(&mut ratios)
    );
    if let Some(path) = json {
        let rows: Vec<serde_json::Value> = outcomes
            .iter()
            .map(|o| {
                serde_json::json!({
                    "name": o.name, "route": o.route, "gamma": o.gamma,
                    "verified": o.verdict.as_ref().map(|v| v.norm),
                    "margin": o.verdict.as_ref().map(|v| v.margin),
                    "seconds": o.seconds, "ok": o.pass(),
                    "problems": o.problems(),
                })
            })
            .collect();
        std::fs::write(&path, serde_json::to_string_pretty(&rows).unwrap()).unwrap();
    }
}
