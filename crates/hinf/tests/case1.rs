//! The paper's case-1 design problem (§IV.A, harmonic gust) as a fixed golden plant:
//! `tests/data/case1-harmonic-plant.json` is the `weighted` interconnection of the ARX model
//! that `aeroctl identify` selects on the built-in harmonic scenario and the paper's weights
//! `W_y = (7.75q − 7.75)/(q² − 0.99q + 0.98)`, `W_u = 1/(q + 0.01)` — the plant
//! `aeroctl design` hands to `hinfsyn`. How it was produced: tests/data/README.md and
//! [`generate_case1_plant`].

mod common;
use common::case1_plant;
use hinf::{hinfsyn, weighted, HinfsynOptions, PlantFile, Weight};
use lti::{SampleTime, TransferFunction};
use serde_json::Value;

const PLANT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/case1-harmonic-plant.json"
);

/// Regenerates the golden plant from the JSON report of
/// `cargo run --release -p sweep-cli --bin aeroctl -- identify --json > identify.json`:
/// `AEROCTL_IDENTIFY_JSON=identify.json cargo test -p hinf --test case1 -- --ignored`.
/// The selected order's ARX model `G(q) = Σ b_i q^i / (q^n − Σ a_i q^i)` is realized by lti's
/// `TransferFunction::to_ss` (what `ArxModel::to_state_space` does) and weighted by
/// `hinf::weighted` with the paper's weights, as `sweep_cli::design::design` does.
#[test]
#[ignore = "generator of tests/data/case1-harmonic-plant.json (needs AEROCTL_IDENTIFY_JSON)"]
fn generate_case1_plant() {
    let path = std::env::var("AEROCTL_IDENTIFY_JSON").expect("AEROCTL_IDENTIFY_JSON=<file>");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let order = report["selection"]["order"].as_u64().unwrap();
    let fit = report["sweep"]["fits"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["order"].as_u64() == Some(order))
        .unwrap();
    let arx = &fit["model"];
    let coef = |k: &str| -> Vec<f64> { serde_json::from_value(arx[k].clone()).unwrap() };
    let (a, b) = (coef("a"), coef("b"));
    let delay = arx["delay"].as_u64().unwrap() as usize;
    let dt = arx["dt"].as_f64().unwrap();
    // descending powers of q, as sysid's ArxModel::{num, den}
    let n = a.len();
    let len = n + delay + 1;
    let mut den = vec![1.0];
    den.extend(a.iter().rev().map(|x| -x));
    den.extend(std::iter::repeat_n(0.0, delay));
    let mut num = vec![0.0; len];
    for (i, &bi) in b.iter().enumerate() {
        num[len - 1 - i] = bi;
    }
    let t = SampleTime::Discrete(dt);
    let g = TransferFunction::siso(num, den, t)
        .unwrap()
        .to_ss()
        .unwrap();
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    let mut file = serde_json::to_value(PlantFile::from_state_space(&p.sys)).unwrap();
    file["nmeas"] = 1.into();
    file["ncon"] = 1.into();
    file["source"] = format!(
        "weighted(G, W_y, W_u): G = ARX model of order {order} selected by `aeroctl identify` \
         on the built-in harmonic scenario; paper case-1 weights (see tests/data/README.md)"
    )
    .into();
    file["arx"] = arx.clone();
    std::fs::write(PLANT, one_row_per_line(&file)).unwrap();
}

/// JSON with one matrix row (or scalar field) per line: diffable and compact.
fn one_row_per_line(v: &Value) -> String {
    let obj = v.as_object().unwrap();
    let mut out = String::from("{\n");
    let fields: Vec<String> = obj
        .iter()
        .map(|(k, x)| {
            let key = serde_json::to_string(k).unwrap();
            match x.as_array() {
                Some(rows) if rows.iter().all(Value::is_array) => {
                    let rows: Vec<String> = rows
                        .iter()
                        .map(|r| format!("    {}", serde_json::to_string(r).unwrap()))
                        .collect();
                    format!("  {key}: [\n{}\n  ]", rows.join(",\n"))
                }
                _ => format!("  {key}: {}", serde_json::to_string(x).unwrap()),
            }
        })
        .collect();
    out += &fields.join(",\n");
    out += "\n}\n";
    out
}

/// The golden plant is the case-1 problem: 15 ARX states + 2 (W_y) + 1 (W_u), SISO loop,
/// `dt` = 5 ms; the Riccati search finds a verified γ_opt (its value is printed; the
/// Riccati/LMI agreement is asserted in tests/lmi.rs).
#[test]
fn case1_plant_riccati_gamma() {
    let p = case1_plant();
    assert_eq!((p.nstates(), p.nw(), p.nz(), p.sys.dt()), (18, 1, 2, 0.005));
    let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
    println!(
        "case 1: gamma {} bracket {:?} notes {:?}",
        r.gamma, r.gamma_bracket, r.preprocessing
    );
    assert!(r.closed_loop.is_stable().unwrap());
    assert!(r.closed_loop_norm <= r.gamma * (1.0 + 1e-6));
}
