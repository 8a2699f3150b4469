//! Loader of `closed_loop_34.json` (see its `description` field: the closed loop of hinf's
//! `gamma_search` bench, 34 states, dt = 5 ms), shared by lti's benches and unit tests.

use crate::{Mat, SampleTime, StateSpace};

/// The closed loop of `closed_loop_34.json`.
pub fn closed_loop_34() -> StateSpace {
    let text = include_str!("closed_loop_34.json");
    let v: serde_json::Value = serde_json::from_str(text).expect("closed_loop_34.json");
    let mat = |key: &str| {
        let rows = v[key].as_array().expect("matrix rows");
        let ncols = rows.first().map_or(0, |r| r.as_array().expect("row").len());
        Mat::from_fn(rows.len(), ncols, |i, j| {
            rows[i][j].as_f64().expect("matrix entry")
        })
    };
    let dt = v["dt"].as_f64().expect("dt");
    StateSpace::new(
        mat("a"),
        mat("b"),
        mat("c"),
        mat("d"),
        SampleTime::Discrete(dt),
    )
    .expect("closed loop")
}
