//! The paper's case-1 design problem (§IV.A, harmonic gust) as a fixed golden plant:
//! `tests/data/case1-harmonic-plant.json` is the `weighted` interconnection of the ARX model
//! that `aeroctl identify` selects on the built-in harmonic scenario and the paper's weights
//! `W_y = (7.75q − 7.75)/(q² − 0.99q + 0.98)`, `W_u = 1/(q + 0.01)` — the plant
//! `aeroctl design` hands to `hinfsyn`. How it was produced: tests/data/README.md and
//! [`generate_case1_plant`].

mod common;
use common::case1_plant;
use common::plants::paper_weighted;
use hinf::{hinfsyn, HinfsynOptions, PlantFile};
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
    let p = paper_weighted(&g, t).unwrap();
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
/// `dt` = 5 ms. References for the γ search: lti's level-set H∞ norm of the returned closed
/// loop (a computation independent of the Riccati test that accepted γ) must lie in the final
/// bracket `(γ_lo, γ]` — above γ_lo because no controller beats γ_opt, below γ up to the
/// norm's tolerance — the bracket must be as narrow as the bisection tolerance (1e-6
/// relative), and a search capped at γ_lo must find no controller. The value of γ_opt itself
/// is pinned to its bracket (GAMMA_OPT, measured by this search; the LMI route agrees to 1e-3
/// in tests/lmi.rs).
#[test]
fn case1_plant_riccati_gamma() {
    let p = case1_plant();
    assert_eq!((p.nstates(), p.nw(), p.nz(), p.sys.dt()), (18, 1, 2, 0.005));
    let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
    let (lo, hi) = r.gamma_bracket;
    println!(
        "case 1: gamma {} bracket ({lo}, {hi}] notes {:?}",
        r.gamma, r.preprocessing
    );
    assert!(r.closed_loop.is_stable().unwrap());
    let norm = lti::hinf_norm(&r.closed_loop, 1e-10).unwrap().value;
    assert!(norm <= r.gamma * (1.0 + 1e-6), "{norm} > {}", r.gamma);
    assert!(norm > lo, "{norm} <= gamma_lo {lo}");
    assert!(hi - lo <= 1e-6 * hi, "bracket ({lo}, {hi}]");
    assert!(
        (GAMMA_OPT - hi).abs() <= 2e-6 * GAMMA_OPT,
        "gamma_opt {hi} vs {GAMMA_OPT}"
    );
    let capped = HinfsynOptions {
        gamma_max: Some(lo),
        ..Default::default()
    };
    let e = hinfsyn(&p.sys, 1, 1, &capped).unwrap_err();
    assert!(
        matches!(e, hinf::HinfError::GammaRangeInfeasible { .. }),
        "{e}"
    );
}

/// γ_opt of the golden plant: the upper end of the bracket `(1.1200167866701696,
/// 1.1200178177245044]` that `aeroctl reproduce` (harmonic case, design "selected order,
/// weighted", the same ARX model and weights) reports; the LMI route finds 1.2e-4–2.2e-4
/// above it (tests/lmi.rs). Any bisection from another start ends within its 1e-6 tolerance,
/// hence the 2e-6 allowed above.
const GAMMA_OPT: f64 = 1.1200178177245044;
