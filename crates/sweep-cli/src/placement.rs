//! Sensor and actuator placement from the performance limits (issue 26, item 1).
//!
//! For every pair (actuator location $x_c$, sensor location $x^*$) of a grid, the exact ZOH
//! linearized FEM $G(z)$ from the actuator force (N) to the measured displacement (m) at the
//! scenario's flow condition, and the limits every stabilizing controller obeys
//! ([`hinf::limits`]): with the unstable poles $p_i$ and the non-minimum-phase zeros $z_j$
//! (finite ones from lti's zero dynamics, so that a numerically infinite zero is not counted
//! beside the $d$ zeros at infinity of relative degree $d$),
//! $$\|S\|_\infty \ge \max_j \prod_i \left|\frac{1 - \bar p_i z_j}{z_j - p_i}\right|,\qquad
//!   \|T\|_\infty \ge \max_i |p_i|^{d} \prod_j \left|\frac{1 - \bar z_j p_i}{p_i - z_j}\right| .$$
//!
//! The model changes with the pair only through $B$ (the actuator's load vector) and $C$ (the
//! sensor's shape-function row): one exact ZOH per actuator location (its `A_d` is the same
//! for all, `B_d` its own), one measurement row per sensor location, so the grid costs
//! `n_a` discretizations and `n_a · n_s` SISO limit computations (two eigenproblems of the
//! 2 × DOF state dimension each).

use crate::linearized::{zoh_plant, LinearizedError};
use crate::Scenario;
use hinf::limits::{performance_limits, PerformanceLimits};
use lti::{Mat, StateSpace};
use serde::Serialize;

/// The limits at one placement.
#[derive(Debug, Clone, Serialize)]
pub struct Placement {
    /// Actuator location x_c (m).
    pub actuator: f64,
    /// Sensor location x* (m).
    pub sensor: f64,
    /// The limits of the exact ZOH model at this placement.
    pub limits: PerformanceLimits,
}

/// The placement map of a scenario: every grid pair and the best ones.
#[derive(Debug, Clone, Serialize)]
pub struct PlacementMap {
    /// Dowell's λ of the scenario's flow (`aero.lambda`; none when the flow is given otherwise).
    pub lambda: Option<f64>,
    /// States of the exact ZOH model.
    pub full_order: usize,
    /// Actuator locations of the grid (m), in the order given.
    pub actuators: Vec<f64>,
    /// Sensor locations of the grid (m), in the order given.
    pub sensors: Vec<f64>,
    /// Row-major by actuator: `placements[i * sensors.len() + j]` is `(actuators[i], sensors[j])`.
    pub placements: Vec<Placement>,
}

/// One column of the placement table, in both renderings: its CSV name, its table header and
/// width (`None`: CSV only), and its value at a placement.
struct Column {
    csv: &'static str,
    table: Option<(&'static str, usize)>,
    value: fn(&Placement) -> Cell,
}

/// A value of the table, formatted by its kind: a location as given, a count, a bound (9
/// significant digits in the CSV, 4 decimals in the table).
enum Cell {
    Location(f64),
    Count(usize),
    Bound(f64),
}

impl Cell {
    fn csv(&self) -> String {
        match self {
            Cell::Location(x) => x.to_string(),
            Cell::Count(n) => n.to_string(),
            Cell::Bound(b) => format!("{b:.9e}"),
        }
    }

    fn table(&self, width: usize) -> String {
        match self {
            Cell::Location(x) => format!("{x:>width$}"),
            Cell::Count(n) => format!("{n:>width$}"),
            Cell::Bound(b) => format!("{b:>width$.4}"),
        }
    }
}

/// The placement table's columns: `limits.csv` has all of them, the terminal table all but the
/// zeros at infinity.
const COLUMNS: [Column; 7] = [
    Column {
        csv: "actuator_m",
        table: Some(("x_c (m)", 8)),
        value: |p| Cell::Location(p.actuator),
    },
    Column {
        csv: "sensor_m",
        table: Some(("x* (m)", 8)),
        value: |p| Cell::Location(p.sensor),
    },
    Column {
        csv: "unstable_poles",
        table: Some(("p_u", 5)),
        value: |p| Cell::Count(p.limits.unstable_poles.len()),
    },
    Column {
        csv: "nonminimum_phase_zeros",
        table: Some(("z_nmp", 5)),
        value: |p| Cell::Count(p.limits.nonminimum_phase_zeros.len()),
    },
    Column {
        csv: "zeros_at_infinity",
        table: None,
        value: |p| Cell::Count(p.limits.zeros_at_infinity),
    },
    Column {
        csv: "sensitivity_bound",
        table: Some(("||S|| >=", 12)),
        value: |p| Cell::Bound(p.limits.sensitivity_bound),
    },
    Column {
        csv: "complementary_bound",
        table: Some(("||T|| >=", 12)),
        value: |p| Cell::Bound(p.limits.complementary_bound),
    },
];

/// A grid location outside the beam, or at a point where the beam cannot move (the clamp:
/// no force enters, no displacement is measured there).
fn check_locations(key: &str, xs: &[f64], length: f64) -> Result<(), LinearizedError> {
    if xs.is_empty() {
        return Err(LinearizedError::Grid {
            key: key.into(),
            reason: "the grid is empty: give at least one location".into(),
        });
    }
    if let Some(x) = xs
        .iter()
        .find(|x| !(x.is_finite() && **x > 0.0 && **x <= length))
    {
        return Err(LinearizedError::Grid {
            key: key.into(),
            reason: format!(
                "location {x} m is not allowed: expected 0 < x <= L = {length} m (at the clamp \
                 x = 0 the beam does not move)"
            ),
        });
    }
    Ok(())
}

/// The `k` placements of `all` with the lowest ‖S‖∞ bound (ties by the ‖T‖∞ bound, then the
/// order of `all`: the sort is stable, so the choice is deterministic).
fn lowest_bounds(all: &[Placement], k: usize) -> Vec<&Placement> {
    let mut v: Vec<&Placement> = all.iter().collect();
    v.sort_by(|a, b| {
        a.limits
            .sensitivity_bound
            .total_cmp(&b.limits.sensitivity_bound)
            .then(
                a.limits
                    .complementary_bound
                    .total_cmp(&b.limits.complementary_bound),
            )
    });
    v.truncate(k);
    v
}

/// The placement map over `actuators` × `sensors` at `scenario`'s flow condition (module docs).
pub fn placement_map(
    scenario: &Scenario,
    actuators: &[f64],
    sensors: &[f64],
) -> Result<PlacementMap, LinearizedError> {
    let length = scenario.beam.length;
    check_locations("actuators", actuators, length)?;
    check_locations("sensors", sensors, length)?;
    // one exact ZOH per actuator location: (A_d, its B_d column)
    let zoh: Vec<StateSpace> = actuators
        .iter()
        .map(|&x| {
            let s = scenario.edited(|s| s.actuator.location = x)?;
            zoh_plant(&s)
        })
        .collect::<Result<_, _>>()?;
    let n = zoh[0].nstates();
    // the measurement row C = [φ(x*)ᵀ 0] of each sensor location (the model's own)
    let rows: Vec<Mat<f64>> = sensors
        .iter()
        .map(|&x| {
            let s = scenario.edited(|s| s.sensor.location = x)?;
            let m = beam_fem::Model::new(&s.model())?;
            let phi = m.measurement();
            Ok(Mat::from_fn(
                1,
                n,
                |_, j| if j < phi.len() { phi[j] } else { 0.0 },
            ))
        })
        .collect::<Result<_, LinearizedError>>()?;
    let mut placements = Vec::with_capacity(actuators.len() * sensors.len());
    for (g, &xa) in zoh.iter().zip(actuators) {
        for (c, &xs) in rows.iter().zip(sensors) {
            let pair = StateSpace::new(
                g.a.clone(),
                g.b.clone(),
                c.clone(),
                g.d.clone(),
                g.sample_time,
            )?;
            crate::linearized::nonzero(&pair, xa, xs)?;
            placements.push(Placement {
                actuator: xa,
                sensor: xs,
                limits: performance_limits(&pair)?,
            });
        }
    }
    Ok(PlacementMap {
        lambda: scenario.aero.lambda,
        full_order: n,
        actuators: actuators.to_vec(),
        sensors: sensors.to_vec(),
        placements,
    })
}

impl PlacementMap {
    /// The `k` placements with the lowest ‖S‖∞ bound (ties by the ‖T‖∞ bound, then grid
    /// order: deterministic).
    pub fn best(&self, k: usize) -> Vec<&Placement> {
        lowest_bounds(&self.placements, k)
    }

    /// The CSV of the map: one row per placement.
    pub fn to_csv(&self) -> String {
        let header: Vec<&str> = COLUMNS.iter().map(|c| c.csv).collect();
        let mut s = header.join(",") + "\n";
        for p in &self.placements {
            let cells: Vec<String> = COLUMNS.iter().map(|c| (c.value)(p).csv()).collect();
            s += &(cells.join(",") + "\n");
        }
        s
    }

    /// The map as a chart: the two bounds against the sensor location, one line per actuator
    /// location.
    pub fn chart(&self) -> crate::chart::Chart {
        use crate::chart::{Axis, Chart, Panel, Series, PALETTE};
        let ns = self.sensors.len();
        let panel = |title: &str, label: &str, f: fn(&PerformanceLimits) -> f64| {
            let mut p = Panel::new(
                title,
                Axis::linear("sensor location x* (m)"),
                Axis::log(label),
            );
            for (i, xa) in self.actuators.iter().enumerate() {
                let y: Vec<f64> = self.placements[i * ns..(i + 1) * ns]
                    .iter()
                    .map(|p| f(&p.limits))
                    .collect();
                p = p.series(Series::line(
                    format!("actuator x_c = {xa} m"),
                    &self.sensors,
                    &y,
                    PALETTE[i % PALETTE.len()],
                ));
            }
            p
        };
        Chart::new(
            format!(
                "Performance limits of the exact ZOH model over the placements{}",
                self.lambda
                    .map(|l| format!(", λ = {l}"))
                    .unwrap_or_default()
            ),
            vec![
                panel(
                    "lower bound on ‖S‖∞ (every stabilizing controller)",
                    "‖S‖∞ bound (-)",
                    |l| l.sensitivity_bound,
                ),
                panel(
                    "lower bound on ‖T‖∞ (every stabilizing controller)",
                    "‖T‖∞ bound (-)",
                    |l| l.complementary_bound,
                ),
            ],
        )
    }
}

impl std::fmt::Display for PlacementMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "performance limits of the exact ZOH model ({} states){}",
            self.full_order,
            self.lambda
                .map(|l| format!(" at lambda = {l}"))
                .unwrap_or_default()
        )?;
        // The table's columns, with their headers and widths.
        let table: Vec<(&Column, &str, usize)> = COLUMNS
            .iter()
            .filter_map(|c| c.table.map(|(header, width)| (c, header, width)))
            .collect();
        let header: Vec<String> = table.iter().map(|&(_, h, w)| format!("{h:>w$}")).collect();
        writeln!(f, "{}", header.join(" "))?;
        for p in &self.placements {
            let cells: Vec<String> = table
                .iter()
                .map(|&(c, _, w)| (c.value)(p).table(w))
                .collect();
            writeln!(f, "{}", cells.join(" "))?;
        }
        writeln!(f, "best placements (lowest ||S|| bound):")?;
        for p in self.best(3) {
            writeln!(
                f,
                "  x_c = {} m, x* = {} m: ||S|| >= {:.4}, ||T|| >= {:.4}",
                p.actuator, p.sensor, p.limits.sensitivity_bound, p.limits.complementary_bound
            )?;
        }
        Ok(())
    }
}

/// The placement maps of one scenario at several λ (`aeroctl limits --lambdas`: the bounds
/// over actuator × sensor × λ). A placement for a whole envelope is judged by its worst
/// condition: per pair, $\max_\lambda b_S(\lambda)$ and $\max_\lambda b_T(\lambda)$ (below
/// λ_cr no pole is unstable and both bounds are trivial, so the worst is set by the largest λ
/// with unstable poles — but not always at the grid's end, the zeros move with λ too).
#[derive(Debug, Clone, Serialize)]
pub struct PlacementEnvelope {
    /// The λ of each map, in the order given.
    pub lambdas: Vec<f64>,
    /// `maps[k]`: [`placement_map`] of the scenario with `aero.lambda = lambdas[k]`.
    pub maps: Vec<PlacementMap>,
    /// Per pair (the maps' row-major order), its largest bounds over the λ grid.
    pub worst: Vec<Placement>,
}

/// [`placement_map`] at each of `lambdas` (Dowell's λ, `aero.lambda`, each ≥ 0: a value
/// the scenario refuses is an error naming `aero.lambda`) and the worst bounds over them.
pub fn placement_envelope(
    scenario: &Scenario,
    actuators: &[f64],
    sensors: &[f64],
    lambdas: &[f64],
) -> Result<PlacementEnvelope, LinearizedError> {
    if lambdas.is_empty() {
        return Err(LinearizedError::Grid {
            key: "lambdas".into(),
            reason: "the grid is empty: give at least one lambda".into(),
        });
    }
    let maps = lambdas
        .iter()
        .map(|&l| {
            let s = scenario.with_value("aero.lambda", toml::Value::Float(l))?;
            placement_map(&s, actuators, sensors)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let worst = (0..maps[0].placements.len())
        .map(|i| {
            let at = |k: usize| &maps[k].placements[i];
            let mut w = at(0).clone();
            for k in 1..maps.len() {
                let l = &at(k).limits;
                if l.sensitivity_bound > w.limits.sensitivity_bound {
                    w.limits.sensitivity_bound = l.sensitivity_bound;
                }
                if l.complementary_bound > w.limits.complementary_bound {
                    w.limits.complementary_bound = l.complementary_bound;
                }
            }
            w
        })
        .collect();
    Ok(PlacementEnvelope {
        lambdas: lambdas.to_vec(),
        maps,
        worst,
    })
}

impl PlacementEnvelope {
    /// `limits.csv` over the λ grid: a `lambda` column before [`PlacementMap::to_csv`]'s, the
    /// rows of each λ's map in grid order (each row as the single-λ `limits.csv` has it).
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        for (k, (l, map)) in self.lambdas.iter().zip(&self.maps).enumerate() {
            let csv = map.to_csv();
            let mut lines = csv.lines();
            let header = lines.next().unwrap_or_default();
            if k == 0 {
                out += &format!("lambda,{header}\n");
            }
            for row in lines {
                out += &format!("{l},{row}\n");
            }
        }
        out
    }

    /// The `k` pairs with the lowest worst-case ‖S‖∞ bound over the λ grid (ties as
    /// [`PlacementMap::best`]).
    pub fn best(&self, k: usize) -> Vec<&Placement> {
        lowest_bounds(&self.worst, k)
    }
}

impl std::fmt::Display for PlacementEnvelope {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for map in &self.maps {
            let b = map.best(1)[0];
            writeln!(
                f,
                "lambda = {}: best x_c = {} m, x* = {} m: ||S|| >= {:.4}, ||T|| >= {:.4}",
                map.lambda.unwrap_or(f64::NAN),
                b.actuator,
                b.sensor,
                b.limits.sensitivity_bound,
                b.limits.complementary_bound
            )?;
        }
        writeln!(
            f,
            "best placements over lambda = {:?} (lowest largest ||S|| bound):",
            self.lambdas
        )?;
        for p in self.best(3) {
            writeln!(
                f,
                "  x_c = {} m, x* = {} m: ||S|| >= {:.4}, ||T|| >= {:.4} at the worst lambda",
                p.actuator, p.sensor, p.limits.sensitivity_bound, p.limits.complementary_bound
            )?;
        }
        Ok(())
    }
}
