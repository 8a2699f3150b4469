//! `hinf_norm` on ill-conditioned continuous closed loops against 50-digit references
//! (`tests/data/gen_hinf_norm_golden.py`, mpmath; the JSON is committed beside it).
//!
//! The guarantee tested: `value ≤ ‖G‖∞ ≤ (1 + 2·rel_tol)·value` up to the reported relative
//! `rounding`, i.e. `|value − ref| ≤ (2·rel_tol + rounding)·ref`. Before `rounding` existed,
//! the NN17 order-3 loop read 2.635721 against the exact 2.640858 (1.9e-3 low) with a claimed
//! accuracy of 2e-10: the case fails on that code.

use lti::{hinf_norm, Mat, SampleTime, StateSpace};
use serde_json::Value;

fn m(v: &Value) -> Mat<f64> {
    let rows = v.as_array().unwrap();
    let nr = rows.len();
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    Mat::from_fn(nr, nc, |i, j| rows[i][j].as_f64().unwrap())
}

fn cases() -> Vec<(String, StateSpace, f64)> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/hinf_norm_golden.json"
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let sys = StateSpace::new(
                m(&c["a"]),
                m(&c["b"]),
                m(&c["c"]),
                m(&c["d"]),
                SampleTime::Continuous,
            )
            .unwrap();
            let name = c["name"].as_str().unwrap().to_string();
            (name, sys, c["hinf_norm"].as_f64().unwrap())
        })
        .collect()
}

#[test]
fn the_bracket_holds_up_to_the_reported_rounding() {
    let tol = 1e-10;
    for (name, sys, reference) in cases() {
        let h = hinf_norm(&sys, tol).unwrap();
        let err = (h.value - reference).abs() / reference;
        println!("{name}: error {err:.2e}, rounding {:.2e}", h.rounding);
        assert!(
            err <= 2.0 * tol + h.rounding,
            "{name}: {} vs {reference} (error {err:e}, rounding {:e})",
            h.value,
            h.rounding
        );
    }
}

// The estimate must flag the loops where double precision cannot give 1e-6 (NN17 order 3:
// error 1.9e-3) and stay small on a well-conditioned one (AC5: every evaluator agrees to
// 1e-10; an estimate above 1e-9 there would make callers refuse sound loops).
#[test]
fn rounding_flags_the_ill_conditioned_loop_only() {
    for (name, sys, _) in cases() {
        let h = hinf_norm(&sys, 1e-10).unwrap();
        match name.as_str() {
            "NN17 order 3" => assert!(h.rounding > 1e-4, "{name}: {:e}", h.rounding),
            "AC5 hinfsyn" => assert!(h.rounding < 1e-9, "{name}: {:e}", h.rounding),
            _ => {}
        }
    }
}
