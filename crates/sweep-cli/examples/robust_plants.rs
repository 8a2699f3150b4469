//! Write the generalized plants of the robust harmonic design (`reproduce::robust`: the
//! `sensitivity` interconnection and its weights, one identified model per actuator location
//! x_c = 0.5, 0.7, 0.9, 1.0 m) to `crates/hinf/benches/data/harmonic-4-plants.json`, the data
//! of hinf's `hinfstruct` benchmark (an array of `hinf::PlantFile`, nmeas = ncon = 1).
//!
//! `cargo run --release -p sweep-cli --example robust_plants [OUT.json]`

use sweep_cli::design::{design_models, generalized_plant};
use sweep_cli::reproduce::robust;
use sweep_cli::{identification, Scenario};

fn main() -> anyhow::Result<()> {
    lti::sequential_dense_kernels();
    let out = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../hinf/benches/data/harmonic-4-plants.json"
        )
        .into()
    });
    let base = Scenario::load("harmonic", &[])?;
    let s = robust::design_scenario(&base, &robust::RobustWeights::default())?;
    let order = identification::identify(&s)?.selection.order;
    let settings = s.robust_scenarios()?;
    let plants = design_models(&settings, order, &|g| generalized_plant(&s, g))?;
    let files: Vec<hinf::PlantFile> = plants
        .iter()
        .map(|p| hinf::PlantFile::from_state_space(&p.sys))
        .collect();
    std::fs::write(&out, serde_json::to_string(&files)?)?;
    for ((setting, _), p) in settings.iter().zip(&plants) {
        eprintln!("{setting}: {} states", p.nstates());
    }
    eprintln!("model order {order}; written to {out}");
    Ok(())
}
