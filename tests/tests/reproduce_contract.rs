//! `aeroctl reproduce` output contract (issue 6): `results.json` holds `claims` with the stable
//! ids and the fields `{id, description, paper_value, measured_value, unit, verdict}`, and the
//! report and figure CSVs are written.

use sweep_cli::reproduce::{self, Case};

#[test]
fn harmonic_reproduction_has_every_claim_id_and_writes_its_files() {
    let r = reproduce::reproduce(Case::Harmonic, &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    reproduce::write(&r, dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    let claims = json["claims"].as_array().unwrap();
    for id in [
        "harmonic.natural_frequencies",
        "harmonic.open_loop_amplitude",
        "harmonic.selected_order",
        "harmonic.closed_loop_amplitude",
        "harmonic.attenuation",
        "harmonic.actuator_0.9",
        "harmonic.actuator_0.7",
        "harmonic.actuator_0.5",
        "harmonic.disturbance_location",
    ] {
        let c = claims
            .iter()
            .find(|c| c["id"] == id)
            .unwrap_or_else(|| panic!("claim {id} missing"));
        for key in [
            "description",
            "paper_value",
            "measured_value",
            "unit",
            "verdict",
        ] {
            assert!(c.get(key).is_some(), "{id} has no {key}");
        }
        assert_ne!(c["verdict"], "failed", "{id}: {c}");
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("harmonic.attenuation"));
    for f in [
        "harmonic_rmse_vs_order.csv",
        "harmonic_ol_cl.csv",
        "harmonic_weights_bode.csv",
        "harmonic_actuator_locations.csv",
        "harmonic_disturbance_locations.csv",
    ] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(text.lines().count() > 2, "{f} is empty");
    }
}
