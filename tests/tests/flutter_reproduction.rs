//! `aeroctl reproduce --case flutter` (issue 6): the open loop is a limit cycle whose dominant
//! frequency is reported, and the report says, for the paper's filters and for each documented
//! alternative reading (λ convention, linear-regime identification, W_y for y in mm), whether the
//! controller suppresses it.
//!
//! Reference for "limit cycle": a bounded, sustained oscillation — the rms of the last quarter
//! of the record within 10 % of the third quarter's (neither decaying nor growing) at an
//! amplitude far above the initial impulse's response.

use sweep_cli::reproduce::{self, Case};

#[test]
fn flutter_reproduction_reports_the_limit_cycle_and_every_reading() {
    let r = reproduce::reproduce(Case::Flutter, &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    reproduce::write(&r, dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    for id in [
        "flutter.dominant_frequency",
        "flutter.selected_order",
        "flutter.suppression",
        "flutter.actuator_0.9",
        "flutter.actuator_0.7",
        "flutter.actuator_0.5",
    ] {
        let c = json["claims"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("claim {id} missing"));
        assert_ne!(c["verdict"], "failed", "{id}: {c}");
    }
    let case = &json["cases"][0];
    let ol = case["stages"]["simulations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["label"] == "open loop")
        .unwrap();
    let growth = ol["growth"].as_f64().unwrap();
    assert!((growth - 1.0).abs() < 0.1, "open loop not a limit cycle: {ol}");
    assert!(ol["amplitude"].as_f64().unwrap() > 1e-4, "{ol}");
    let f = case["stages"]["identification"]["dominant_frequency_hz"].as_f64();
    assert!(f.is_some_and(|f| f > 1.0), "dominant frequency not reported");

    let alternatives = case["stages"]["alternative_readings"].as_array().unwrap();
    assert_eq!(alternatives.len(), 4);
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for a in alternatives {
        let label = a["label"].as_str().unwrap();
        let row = report
            .lines()
            .find(|l| l.contains(label))
            .unwrap_or_else(|| panic!("reading {label} not in the report"));
        assert!(row.contains("suppressed"), "{row}");
    }
    for f in ["flutter_fft.csv", "flutter_ol_cl.csv", "flutter_weights_bode.csv"] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(text.lines().count() > 2, "{f} is empty");
    }
}
