//! Beyond the paper (issue 14): one low-order controller for every actuator location.
//!
//! The tip-only H∞ design destabilizes the beam when the actuator moves inboard (mode 2's
//! input gain changes sign at its node, x ≈ 0.78 L). Here one controller of order
//! [`ORDER`] is designed by `hinf::hinfstruct` over the design models at
//! [`DESIGN_LOCATIONS`] with the `sensitivity` interconnection, whose output weight has a
//! floor `1/M` (bounds ‖S‖∞) and a sharp peak at the disturbance frequency (the internal-model
//! principle: a pure tone is rejected by a controller pole pair at its frequency). It is
//! evaluated on the nonlinear FEM at every location of [`EVAL_LOCATIONS`] (three not in the
//! design set), with the tip-only design beside it, and on the identified model at each
//! location (‖S‖∞, disk margin).

use super::claims::{Claim, Verdict};
use super::simulations::{Job, Simulations};
use super::{attenuation, fmt_opt, timed, Figure, StageTime};
use crate::config::SynthesisMethod;
use crate::design::{design, DesignReport};
use crate::identification::{identify, IdentificationReport};
use crate::outcome::Outcome;
use crate::{Scenario, ScenarioError};
use hinf::interconnect::Interconnection;
use hinf::{sensitivity, GeneralizedPlant, Weight};
use lti::{hinf_norm, Mat, StateSpace};
use rayon::prelude::*;
use std::fmt;

/// Actuator locations of the design models (m).
pub const DESIGN_LOCATIONS: [f64; 4] = [0.5, 0.7, 0.9, 1.0];
/// Actuator locations of the evaluation (m): the design set and 0.6, 0.8, 0.95.
pub const EVAL_LOCATIONS: [f64; 7] = [0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0];
/// Controller order (the issue allows ≤ 6).
pub const ORDER: usize = 4;
/// Targets of the issue: tip attenuation and peak sensitivity at every location.
pub const TARGET_ATTENUATION: f64 = 100.0;
pub const TARGET_PEAK_SENSITIVITY: f64 = 6.0;
/// Sensitivity floor of the output weight: `|W_y| ≥ 1/M` everywhere.
const M_FLOOR: f64 = 5.0;
/// `|W_y|` at the disturbance frequency.
const PEAK: f64 = 300.0;
/// Pole radius of the weight's resonance (its half-width, `(1 − r)/dt` ≈ 1 rad/s).
const RADIUS: f64 = 0.995;
/// Control weight (a gain: |K S| ≤ γ / W_U).
const W_U: f64 = 0.01;

/// `W_y(q) = (1/M) + (PEAK − 1/M) · R(q)`, `R(q) = (1 − r²)/2 · (q² − 1)/(q² − 2 r cos θ₀ q + r²)`,
/// a resonator with `R(e^{jθ₀}) = 1` (to O((1 − r)²)) at the disturbance's `θ₀` rad/sample.
pub fn output_weight(theta0: f64) -> Weight {
    let (r, c) = (RADIUS, theta0.cos());
    let g = (PEAK - 1.0 / M_FLOOR) * (1.0 - r * r) / 2.0;
    let f = 1.0 / M_FLOOR;
    Weight::Discrete {
        num: vec![f + g, -2.0 * r * c * f, f * r * r - g],
        den: vec![1.0, -2.0 * r * c, r * r],
    }
}

/// The robust design's scenario: the harmonic scenario `harmonic` with the fixed-order method
/// at [`ORDER`], the `sensitivity` interconnection, [`output_weight`] at the disturbance's
/// frequency, the gain `W_U` and one design model per location of [`DESIGN_LOCATIONS`].
pub fn design_scenario(harmonic: &Scenario) -> Result<Scenario, ScenarioError> {
    harmonic.edited(|s| {
        let y = &mut s.synthesis;
        y.method = SynthesisMethod::FixedOrder;
        y.controller_order = ORDER;
        y.interconnection = Interconnection::Sensitivity;
        y.w_y = output_weight(s.disturbance.omega_per_sample);
        y.w_u = Weight::Gain { value: W_U };
        y.robust_over = [(
            "actuator.location".to_string(),
            DESIGN_LOCATIONS.map(toml::Value::Float).to_vec(),
        )]
        .into();
    })
}

/// `‖S‖∞` and the balanced disk margin `α = 1/‖S − 1/2‖∞` (Seiler, Packard & Gahinet 2020;
/// gain margin `[(2 − α)/(2 + α), (2 + α)/(2 − α)]`, phase margin `2 atan(α/2)`) of the loop
/// `u = K y` on `g`; `None` when the loop is unstable.
pub fn loop_margins(g: &StateSpace, k: &StateSpace) -> Option<(f64, f64)> {
    let t = g.sample_time;
    let one = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 1.0), t).ok()?;
    let zero = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 0.0), t).ok()?;
    let p = sensitivity(g, &one, &zero).ok()?;
    let cl = p.close_loop(k).ok()?;
    if !cl.is_stable().ok()? {
        return None;
    }
    let s = hinf_norm(&cl, 1e-8).ok()?.value;
    let mut sys = p.sys.clone();
    sys.d[(0, 0)] -= 0.5;
    let half = GeneralizedPlant::new(sys, 1, 1).ok()?.close_loop(k).ok()?;
    let d = hinf_norm(&half, 1e-8).ok()?.value;
    Some((s, 1.0 / d))
}

/// The simulations of the study: at each evaluation location, the robust controller and the
/// tip-only design.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    Robust { location: f64 },
    TipDesign { location: f64 },
}

/// The label of the run in `results.json`.
impl fmt::Display for Run {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Run::Robust { location } => write!(f, "robust {location}"),
            Run::TipDesign { location } => write!(f, "tip {location}"),
        }
    }
}

/// One evaluation location.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LocationResult {
    pub location: f64,
    pub in_design_set: bool,
    pub robust_attenuation: Option<f64>,
    pub robust_stable: bool,
    pub tip_attenuation: Option<f64>,
    pub tip_stable: bool,
    /// On the identified model at this location.
    pub peak_sensitivity: Option<f64>,
    pub disk_margin: Option<f64>,
    pub tip_peak_sensitivity: Option<f64>,
}

/// The "beyond the paper" section: claims `robust.*`, the figure CSV and the stage JSON.
/// `identified` is the harmonic scenario's identification: the robust design changes only
/// `[synthesis]`, so its experiment is that one, and so is the model at the scenario's own
/// actuator location.
#[allow(clippy::too_many_arguments)]
pub fn run(
    scenario: &Scenario,
    identified: &IdentificationReport,
    ol: &Outcome,
    tip: Option<&StateSpace>,
    claims: &mut Vec<Claim>,
    figures: &mut Vec<Figure>,
    stages: &mut serde_json::Map<String, serde_json::Value>,
    times: &mut Vec<StageTime>,
) -> Result<(), ScenarioError> {
    let s = design_scenario(scenario)?;
    let at = |x: f64| scenario.edited(|s| s.actuator.location = x);
    let d: Result<DesignReport, String> = timed(times, "robust fixed-order synthesis", || {
        design(&s, identified).map_err(|e| e.to_string())
    });
    stages.insert(
        "robust_design".into(),
        match &d {
            Ok(d) => serde_json::to_value(d).unwrap_or_default(),
            Err(e) => serde_json::json!({ "error": e }),
        },
    );
    let k = match &d {
        Ok(d) => d.controller.clone(),
        Err(e) => {
            claims.push(Claim::failed(
                "robust.design",
                "one fixed-order controller over the actuator locations",
                "future work (§V)",
                "",
                e,
            ));
            return Ok(());
        }
    };
    // models at every evaluation location (for ‖S‖∞), in parallel
    let scen: Vec<Scenario> = EVAL_LOCATIONS
        .iter()
        .map(|&x| at(x))
        .collect::<Result<_, _>>()?;
    let order = d.as_ref().map(|d| d.model_order).unwrap_or(0);
    let models: Vec<Option<StateSpace>> = timed(times, "robust: models at 7 locations", || {
        scen.par_iter()
            .map(|sc| {
                let fresh;
                let id = if sc == scenario {
                    identified
                } else {
                    fresh = identify(sc).ok()?;
                    &fresh
                };
                id.sweep.fit(order)?.model.to_state_space().ok()
            })
            .collect()
    });
    let mut jobs = Vec::new();
    for (&location, sc) in EVAL_LOCATIONS.iter().zip(&scen) {
        jobs.push(Job::new(
            Run::Robust { location },
            sc.clone(),
            Some(k.clone()),
        ));
        if let Some(t) = tip {
            jobs.push(Job::new(
                Run::TipDesign { location },
                sc.clone(),
                Some(t.clone()),
            ));
        }
    }
    let out = timed(times, "robust: nonlinear FEM simulations", || {
        Simulations::run(jobs)
    });
    let mut rows = Vec::new();
    for (i, &location) in EVAL_LOCATIONS.iter().enumerate() {
        let r = out.get(&Run::Robust { location });
        let t = out.get(&Run::TipDesign { location });
        let m = models[i].as_ref();
        let margins = m.and_then(|g| loop_margins(g, &k));
        rows.push(LocationResult {
            location,
            in_design_set: DESIGN_LOCATIONS.contains(&location),
            robust_attenuation: r.and_then(|o| attenuation(ol, o)),
            robust_stable: r.is_some_and(|o| o.stable),
            tip_attenuation: t.and_then(|o| attenuation(ol, o)),
            tip_stable: t.is_some_and(|o| o.stable),
            peak_sensitivity: margins.map(|m| m.0),
            disk_margin: margins.map(|m| m.1),
            tip_peak_sensitivity: m
                .zip(tip)
                .and_then(|(g, t)| loop_margins(g, t))
                .map(|m| m.0),
        });
    }
    let dr = d.as_ref().expect("designed");
    claims.push(Claim::new(
        "robust.design",
        "one controller of order <= 6 designed over x_c = 0.5, 0.7, 0.9, 1.0 m (hinfstruct)",
        "future work (§V)",
        format!(
            "order {}, max_i ||T_zw,i||_inf = {:.4}",
            dr.controller_order, dr.gamma
        ),
        "",
        Verdict::from_bool(dr.controller_order <= 6),
        format!(
            "winning start: {}",
            dr.fixed_order
                .as_ref()
                .map(|f| f.winning_start.clone())
                .unwrap_or_default()
        ),
    ));
    let list = |f: &dyn Fn(&LocationResult) -> String| {
        rows.iter()
            .map(|r| format!("{}: {}", r.location, f(r)))
            .collect::<Vec<_>>()
            .join("; ")
    };
    claims.push(Claim::new(
        "robust.stable_everywhere",
        "the robust controller is stable on the nonlinear FEM at x_c = 0.5 … 1.0 m",
        "future work (§V)",
        list(&|r| {
            if r.robust_stable {
                "stable".into()
            } else {
                "unstable".into()
            }
        }),
        "",
        Verdict::from_bool(rows.iter().all(|r| r.robust_stable)),
        format!(
            "tip-only design: {}",
            list(&|r| if r.tip_stable {
                "stable".into()
            } else {
                "unstable".into()
            })
        ),
    ));
    claims.push(Claim::new(
        "robust.attenuation",
        "tip attenuation >= 100 at every actuator location (internal-model principle)",
        "future work (§V)",
        list(&|r| fmt_opt(r.robust_attenuation, 1)),
        "",
        Verdict::from_bool(rows.iter().all(|r| {
            r.robust_attenuation
                .is_some_and(|a| a >= TARGET_ATTENUATION)
        })),
        format!(
            "tip-only design: {}",
            list(&|r| fmt_opt(r.tip_attenuation, 1))
        ),
    ));
    claims.push(Claim::new(
        "robust.peak_sensitivity",
        "peak sensitivity ||S||_inf <= 6 on the identified model at every location",
        "future work (§V)",
        list(&|r| fmt_opt(r.peak_sensitivity, 2)),
        "",
        Verdict::from_bool(rows.iter().all(|r| {
            r.peak_sensitivity
                .is_some_and(|s| s <= TARGET_PEAK_SENSITIVITY)
        })),
        format!(
            "disk margin alpha: {}; tip-only design ||S||_inf: {}",
            list(&|r| fmt_opt(r.disk_margin, 3)),
            list(&|r| fmt_opt(r.tip_peak_sensitivity, 2))
        ),
    ));
    let mut csv = String::from(
        "actuator_location_m,in_design_set,attenuation_robust,attenuation_tip_design,peak_sensitivity_robust,disk_margin_robust,peak_sensitivity_tip_design\n",
    );
    let num = |v: Option<f64>| v.map(|v| format!("{v:e}")).unwrap_or_default();
    for r in &rows {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.location,
            r.in_design_set,
            num(r.robust_attenuation),
            num(r.tip_attenuation),
            num(r.peak_sensitivity),
            num(r.disk_margin),
            num(r.tip_peak_sensitivity)
        ));
    }
    figures.push(Figure {
        file: "robust_actuator_locations.csv".into(),
        csv,
    });
    stages.insert(
        "robust_locations".into(),
        serde_json::to_value(&rows).unwrap_or_default(),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the robust design as `--set` overrides in the scenario keys' own TOML
    /// spelling (README, "synthesis"), the form the study was first defined in. The typed edit
    /// must give exactly that scenario.
    #[test]
    fn design_scenario_is_the_documented_overrides() {
        let base = Scenario::load("harmonic", &[]).unwrap();
        let Weight::Discrete { num, den } = output_weight(base.disturbance.omega_per_sample) else {
            panic!("output_weight is discrete");
        };
        let overrides = [
            "synthesis.method=fixed-order".to_string(),
            format!("synthesis.controller_order={ORDER}"),
            "synthesis.interconnection=sensitivity".into(),
            format!("synthesis.w_y={{ kind = \"discrete\", num = {num:?}, den = {den:?} }}"),
            format!("synthesis.w_u={{ kind = \"gain\", value = {W_U} }}"),
            "synthesis.robust_over={ \"actuator.location\" = [0.5, 0.7, 0.9, 1.0] }".into(),
        ];
        let loaded = Scenario::load("harmonic", &overrides).unwrap();
        assert_eq!(design_scenario(&base).unwrap(), loaded);
    }
}
