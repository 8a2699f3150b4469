//! `aeroctl reproduce` output contract (issue 6): `results.json` holds `claims` with the stable
//! ids and the fields `{id, description, paper_value, measured_value, unit, verdict}`, and the
//! report and figure CSVs are written, for both cases.

use sweep_cli::reproduce::{self, Case};

/// Reproduce `case` into a temporary folder; checks that every claim in `ids` is present with
/// the contract's fields and did not fail, and that every figure CSV in `figures` has data.
/// Returns the folder, `results.json` and `report.md`.
fn reproduce_checked(
    case: Case,
    ids: &[&str],
    figures: &[&str],
) -> (tempfile::TempDir, serde_json::Value, String) {
    let r = reproduce::reproduce(case, &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    reproduce::write(&r, dir.path()).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("results.json")).unwrap())
            .unwrap();
    let claims = json["claims"].as_array().unwrap();
    for id in ids {
        let c = claims
            .iter()
            .find(|c| c["id"] == *id)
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
    for f in figures {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(text.lines().count() > 2, "{f} is empty");
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    check_report_structure(dir.path(), &json, &report);
    (dir, json, report)
}

/// The report read at a glance (issue 17), checked on its structure, not its pixels: the summary
/// counts the claims of `results.json` exactly; every figure CSV has its SVG beside it, embedded
/// in the report; ratios past 10⁶ are capped in the readings table; the figures carry their
/// reference lines and verdict labels (from the claims they show).
fn check_report_structure(dir: &std::path::Path, json: &serde_json::Value, report: &str) {
    let claims = json["claims"].as_array().unwrap();
    let reproduced = claims
        .iter()
        .filter(|c| c["verdict"] == "reproduced")
        .count();
    let summary = format!("**{reproduced} of {} claims reproduced**", claims.len());
    assert!(report.contains(&summary), "no summary line {summary:?}");
    let summary_at = report.find("## Summary").expect("summary section");
    let first_case = report.find(" case\n\n### Claims").expect("per-case claims");
    assert!(summary_at < first_case, "the summary must come first");
    for c in claims.iter().filter(|c| c["verdict"] != "reproduced") {
        let id = format!("- `{}` — ", c["id"].as_str().unwrap());
        assert!(
            report[summary_at..first_case].contains(&id),
            "summary misses {id}"
        );
    }
    for case in json["cases"].as_array().unwrap() {
        for f in case["figures"].as_array().unwrap() {
            let svg_name = f["file"].as_str().unwrap().replace(".csv", ".svg");
            let svg = std::fs::read_to_string(dir.join(&svg_name))
                .unwrap_or_else(|e| panic!("{svg_name}: {e}"));
            assert!(
                svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
                "{svg_name}"
            );
            assert!(
                report.contains(&format!("]({svg_name})")),
                "{svg_name} not embedded"
            );
        }
        for rd in case["readings"].as_array().unwrap() {
            if rd["ratio"].as_f64().is_some_and(|r| r > 1e6) {
                let row = report
                    .lines()
                    .find(|l| l.contains(rd["reading"].as_str().unwrap()) && l.starts_with('|'))
                    .expect("reading row");
                assert!(row.contains("| > 10⁶ |"), "uncapped ratio: {row}");
            }
        }
        let name = case["case"].as_str().unwrap();
        let rmse = std::fs::read_to_string(dir.join(format!("{name}_rmse_vs_order.svg"))).unwrap();
        let selected = case["stages"]["identification"]["selection"]["order"]
            .as_u64()
            .unwrap();
        assert!(
            rmse.contains(&format!("selected n = {selected}")),
            "{name}: selected order line"
        );
        let paper_order = claims
            .iter()
            .find(|c| c["id"] == format!("{name}.selected_order"))
            .unwrap()["paper_value"]
            .as_str()
            .unwrap()
            .to_string();
        if paper_order != selected.to_string() {
            assert!(
                rmse.contains(&format!("paper n = {paper_order}")),
                "{name}: paper order line"
            );
        }
        let moved =
            std::fs::read_to_string(dir.join(format!("{name}_actuator_locations.svg"))).unwrap();
        assert!(
            moved.contains("open loop"),
            "{name}: no open-loop reference"
        );
        let unstable = claims
            .iter()
            .filter(|c| {
                c["id"]
                    .as_str()
                    .unwrap()
                    .starts_with(&format!("{name}.actuator_"))
            })
            .filter(|c| {
                c["measured_value"]
                    .as_str()
                    .unwrap()
                    .starts_with("unstable")
            })
            .count();
        assert_eq!(
            moved.matches("UNSTABLE").count(),
            unstable,
            "{name}: one label per unstable loop"
        );
    }
}

#[test]
fn harmonic_reproduction_has_every_claim_id_and_writes_its_files() {
    let (_dir, _json, report) = reproduce_checked(
        Case::Harmonic,
        &[
            "harmonic.natural_frequencies",
            "harmonic.open_loop_amplitude",
            "harmonic.selected_order",
            "harmonic.closed_loop_amplitude",
            "harmonic.attenuation",
            "harmonic.actuator_0.9",
            "harmonic.actuator_0.7",
            "harmonic.actuator_0.5",
            "harmonic.disturbance_location",
        ],
        &[
            "harmonic_rmse_vs_order.csv",
            "harmonic_ol_cl.csv",
            "harmonic_weights_bode.csv",
            "harmonic_actuator_locations.csv",
            "harmonic_disturbance_locations.csv",
        ],
    );
    assert!(report.contains("harmonic.attenuation"));
}

/// The flutter case: the open loop is a limit cycle whose dominant frequency is reported, and
/// the report says, for the paper's filters and for each documented alternative reading (λ
/// convention, linear-regime identification, W_y for y in mm), whether the controller
/// suppresses it. Reference for "limit cycle": a bounded, sustained oscillation — the rms of
/// the last quarter within 10 % of the third quarter's, far above the impulse response's size.
#[test]
fn flutter_reproduction_reports_the_limit_cycle_and_every_reading() {
    let (dir, json, report) = reproduce_checked(
        Case::Flutter,
        &[
            "flutter.dominant_frequency",
            "flutter.selected_order",
            "flutter.suppression",
            "flutter.actuator_0.9",
            "flutter.actuator_0.7",
            "flutter.actuator_0.5",
        ],
        &[
            "flutter_fft.csv",
            "flutter_ol_cl.csv",
            "flutter_weights_bode.csv",
        ],
    );
    let case = &json["cases"][0];
    let ol = case["stages"]["simulations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["label"] == "open loop")
        .unwrap();
    let growth = ol["growth"].as_f64().unwrap();
    assert!(
        (growth - 1.0).abs() < 0.1,
        "open loop not a limit cycle: {ol}"
    );
    assert!(ol["amplitude"].as_f64().unwrap() > 1e-4, "{ol}");
    // Reference: the figure data. The reported dominant frequency is the largest amplitude
    // above 1 Hz of flutter_fft.csv (the spectrum of the paper's Fig. fft_aeroload, §IV.B.1),
    // and its claim compares it with the paper's "≈ 70 Hz" under the report's ≈ rule (±25 %).
    let f = case["stages"]["identification"]["dominant_frequency_hz"]
        .as_f64()
        .expect("dominant frequency not reported");
    let fft = std::fs::read_to_string(dir.path().join("flutter_fft.csv")).unwrap();
    let (peak_hz, _) = fft
        .lines()
        .skip(1)
        .map(|l| {
            let (x, a) = l.split_once(',').unwrap();
            (x.parse::<f64>().unwrap(), a.parse::<f64>().unwrap())
        })
        .filter(|(x, _)| *x >= 1.0)
        .max_by(|p, q| p.1.total_cmp(&q.1))
        .unwrap();
    assert_eq!(f, peak_hz, "reported {f} Hz, figure peak {peak_hz} Hz");
    let claim = |id: &str| {
        json["claims"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["id"] == id)
            .unwrap()
            .clone()
    };
    let dominant = claim("flutter.dominant_frequency");
    assert_eq!(dominant["measured_value"], format!("{f:.2}"));
    assert_eq!(
        dominant["verdict"] == "reproduced",
        (f / 70.0 - 1.0).abs() <= 0.25,
        "{dominant}"
    );

    // Reference: the rule of §IV.B.3 as the report states it, "effectively suppressed" =
    // closed-loop amplitude at most 10 % of the open loop's (a stable closed loop, OL/CL >= 10).
    // Each alternative reading's report row must give the verdict its own numbers in
    // results.json imply, and the suppression claim must list exactly those readings.
    let readings = case["readings"].as_array().unwrap();
    let alternatives = case["stages"]["alternative_readings"].as_array().unwrap();
    assert_eq!(alternatives.len(), 4);
    let mut suppressing = Vec::new();
    for a in alternatives {
        let label = a["label"].as_str().unwrap();
        let prefix = format!("{label} [");
        let reading = readings
            .iter()
            .find(|r| r["reading"].as_str().unwrap().starts_with(&prefix))
            .unwrap_or_else(|| panic!("reading {label} not in results.json"));
        let suppressed = reading["ratio"].as_f64().is_some_and(|r| r >= 10.0);
        let row = report
            .lines()
            .find(|l| l.starts_with(&format!("| flutter | {prefix}")))
            .unwrap_or_else(|| panic!("reading {label} not in the report"));
        assert_eq!(row.contains("**suppressed**"), suppressed, "{row}");
        assert_eq!(row.contains("not suppressed"), !suppressed, "{row}");
        if suppressed {
            suppressing.push(label);
        }
    }
    let claim = claim("flutter.suppression");
    let listed = if suppressing.is_empty() {
        "none".to_string()
    } else {
        suppressing.join("; ")
    };
    let note = claim["note"].as_str().unwrap();
    assert!(
        note.ends_with(&format!("readings that suppress it: {listed}")),
        "{note}"
    );
}
