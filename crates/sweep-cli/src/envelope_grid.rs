//! The check grid of an envelope (issue 26, item 3): the values of `synthesis.robust_over`'s
//! key at which a controller designed over them is checked on the full linearized FEM — every
//! design value and, when the values are numbers, a grid between consecutive ones.
//!
//! With the design values $v_0 < v_1 < \dots < v_m$ and the step $h$
//! (`synthesis.envelope_step`), each gap $[v_i, v_{i+1}]$ is cut into
//! $n_i = \lceil (v_{i+1} - v_i)/h \rceil$ equal parts, so no two neighbouring check points are
//! more than $h$ apart and the design values are among them. Without a step, $h$ is 1/100 of
//! the span $v_m - v_0$ and every gap gets at least two parts (one point inside it).
//!
//! With a range $[a, b]$ (`synthesis.envelope_range`, $a \le v_0$, $v_m \le b$) the grid
//! covers it: $a$ and $b$ join the values that cut the gaps, as check points that are not
//! design values.
//!
//! A controller stable at the design values only is not shown stable between them: a given
//! step that leaves some gap without a point inside is refused as too coarse to check.
//! This module knows numbers only (no scenario), so [`crate::Scenario::validate`] checks the
//! grid at load.

use crate::error::ScenarioError;

/// Check points of one envelope at most (each is an exact ZOH and a closed-loop analysis of
/// the full FEM, about 0.1 s of one core at 20 elements).
pub const MAX_POINTS: usize = 5000;

/// The scenario key of the step, for errors.
const STEP_KEY: &str = "synthesis.envelope_step";

/// The scenario key of the range, for errors.
const RANGE_KEY: &str = "synthesis.envelope_range";

/// One check point: the key's value, and whether it is a design value.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    pub value: toml::Value,
    pub design: bool,
}

/// A number of a design value (TOML integer or float), `None` otherwise.
fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        _ => None,
    }
}

fn range_error(lo: f64, hi: f64, message: String) -> ScenarioError {
    ScenarioError::Key {
        path: RANGE_KEY.into(),
        message: format!("[{lo}, {hi}] {message}"),
    }
}

fn step_error(step: f64, message: String) -> ScenarioError {
    ScenarioError::Key {
        path: STEP_KEY.into(),
        message: format!("{step} {message}"),
    }
}

/// The check grid of the design values `values` of `key` with the step `step` over the range
/// `range` (module docs). Non-numeric values are checked where they are (no grid between
/// them; a step or a range is then an error). Integer values give integer check points (a
/// step below 1, or a range with a fractional end, is refused).
pub fn envelope_grid(
    key: &str,
    values: &[toml::Value],
    step: Option<f64>,
    range: Option<[f64; 2]>,
) -> Result<Vec<GridPoint>, ScenarioError> {
    let design = |v: &toml::Value| GridPoint {
        value: v.clone(),
        design: true,
    };
    let numbers: Option<Vec<f64>> = values.iter().map(number).collect();
    let Some(mut xs) = numbers else {
        if let Some(h) = step {
            return Err(step_error(
                h,
                format!("is not allowed: the values of {key} are not numbers, so there is no grid between them; remove the step"),
            ));
        }
        if let Some([lo, hi]) = range {
            return Err(range_error(
                lo,
                hi,
                format!("is not allowed: the values of {key} are not numbers, so there is no interval to check; remove the range"),
            ));
        }
        return Ok(values.iter().map(design).collect());
    };
    let integers = values.iter().all(|v| matches!(v, toml::Value::Integer(_)));
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    // the design values, before the range's ends join the cuts
    let designs = xs.clone();
    if let Some([lo, hi]) = range {
        let (first, last) = (xs[0], xs[xs.len() - 1]);
        if !(lo.is_finite() && hi.is_finite() && lo <= first && hi >= last && lo < hi) {
            return Err(range_error(
                lo,
                hi,
                format!("is not allowed: expected finite ends with lo <= {first} and hi >= {last} (the design values of {key} lie inside the range), lo < hi"),
            ));
        }
        if integers && (lo.fract() != 0.0 || hi.fract() != 0.0) {
            return Err(range_error(
                lo,
                hi,
                format!("is not allowed: the values of {key} are integers, expected integer ends"),
            ));
        }
        xs.insert(0, lo);
        xs.push(hi);
        xs.dedup();
    }
    let span = xs[xs.len() - 1] - xs[0];
    let h = match step {
        Some(h) if !(h.is_finite() && h > 0.0) => {
            return Err(step_error(
                h,
                "is not allowed: expected a finite number > 0".into(),
            ))
        }
        Some(h) if integers && h < 1.0 => {
            return Err(step_error(
                h,
                format!("is not allowed: the values of {key} are integers, expected a step >= 1"),
            ))
        }
        Some(h) => h,
        None => span / 100.0,
    };
    let mut points = Vec::new();
    for w in xs.windows(2) {
        let gap = w[1] - w[0];
        let parts = (gap / h).ceil();
        if step.is_some() && parts < 2.0 {
            return Err(step_error(
                h,
                format!(
                    "is too coarse to check the envelope of {key}: it leaves no check point between the values {} and {} (gap {gap}); expected a step below the smallest gap",
                    w[0], w[1]
                ),
            ));
        }
        let parts = parts.max(2.0);
        if points.len() as f64 + parts > MAX_POINTS as f64 {
            return Err(step_error(
                h,
                format!(
                    "is not allowed: it gives more than {MAX_POINTS} check points over {key} in [{}, {}]; expected a step >= {}",
                    xs[0],
                    xs[xs.len() - 1],
                    span / MAX_POINTS as f64
                ),
            ));
        }
        let parts = parts as usize;
        for j in 0..parts {
            let x = w[0] + gap * j as f64 / parts as f64;
            points.push((x, j == 0 && designs.contains(&w[0])));
        }
    }
    let last = xs[xs.len() - 1];
    points.push((last, designs.contains(&last)));
    if integers {
        // integer keys: round, keep the first of equal points (a design value comes first)
        let mut rounded: Vec<(f64, bool)> = Vec::new();
        for (x, d) in points {
            let r = x.round();
            match rounded.last_mut() {
                Some(last) if last.0 == r => last.1 |= d,
                _ => rounded.push((r, d)),
            }
        }
        points = rounded;
    }
    Ok(points
        .into_iter()
        .map(|(x, design)| GridPoint {
            value: if integers {
                toml::Value::Integer(x as i64)
            } else {
                toml::Value::Float(x)
            },
            design,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floats(xs: &[f64]) -> Vec<toml::Value> {
        xs.iter().map(|&x| toml::Value::Float(x)).collect()
    }

    fn values(g: &[GridPoint]) -> Vec<f64> {
        g.iter().map(|p| number(&p.value).unwrap()).collect()
    }

    /// The grid without a range.
    fn grid(
        key: &str,
        values: &[toml::Value],
        step: Option<f64>,
    ) -> Result<Vec<GridPoint>, ScenarioError> {
        envelope_grid(key, values, step, None)
    }

    // Reference: the definition (module docs), by hand: the design values 0, 200, 400 over the
    // range [0, 600] at step 50 are 12 parts of 50, 13 points, of which only the three values
    // are design points; 600 is checked, not designed at.
    #[test]
    fn a_range_extends_the_grid_with_check_points_only() {
        let g = envelope_grid(
            "aero.lambda",
            &floats(&[0.0, 200.0, 400.0]),
            Some(50.0),
            Some([0.0, 600.0]),
        )
        .unwrap();
        let x = values(&g);
        assert_eq!(x, (0..=12).map(|i| 50.0 * i as f64).collect::<Vec<_>>());
        let design: Vec<f64> = g
            .iter()
            .filter(|p| p.design)
            .map(|p| number(&p.value).unwrap())
            .collect();
        assert_eq!(design, vec![0.0, 200.0, 400.0]);
        // below the first value too
        let g = envelope_grid(
            "aero.lambda",
            &floats(&[100.0]),
            Some(50.0),
            Some([0.0, 200.0]),
        )
        .unwrap();
        assert_eq!(values(&g), vec![0.0, 50.0, 100.0, 150.0, 200.0]);
        assert_eq!(g.iter().filter(|p| p.design).count(), 1);
        for (range, needle) in [
            ([100.0, 600.0], "lo <= 0"),
            ([0.0, 300.0], "hi >= 400"),
            ([0.0, f64::INFINITY], "finite"),
        ] {
            let e = envelope_grid("aero.lambda", &floats(&[0.0, 400.0]), None, Some(range))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(RANGE_KEY) && e.contains(needle),
                "{range:?}: {e}"
            );
        }
        let ints = [toml::Value::Integer(10), toml::Value::Integer(20)];
        let e = envelope_grid("beam.elements", &ints, None, Some([5.5, 20.0])).unwrap_err();
        assert!(e.to_string().contains("integer ends"), "{e}");
    }

    // Reference: the grid's definition (module docs), counted by hand: [0, 100, 400] at step 5
    // is 20 + 60 parts, 81 points, the three design values among them, no neighbours > 5 apart.
    #[test]
    fn grid_has_the_step_and_the_design_values() {
        let g = grid("aero.lambda", &floats(&[400.0, 0.0, 100.0]), Some(5.0)).unwrap();
        let x = values(&g);
        assert_eq!(x.len(), 81);
        assert!(x
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 5.0 + 1e-12));
        let design: Vec<f64> = g
            .iter()
            .filter(|p| p.design)
            .map(|p| number(&p.value).unwrap())
            .collect();
        assert_eq!(design, vec![0.0, 100.0, 400.0]);
        // a step that does not divide the gap: ceil(100 / 30) = 4 parts of 25
        let g = grid("aero.lambda", &floats(&[0.0, 100.0]), Some(30.0)).unwrap();
        assert_eq!(values(&g), vec![0.0, 25.0, 50.0, 75.0, 100.0]);
        // default: 1/100 of the span
        let g = grid("aero.lambda", &floats(&[0.0, 400.0]), None).unwrap();
        assert_eq!(g.len(), 101);
    }

    #[test]
    fn too_coarse_and_bad_steps_are_named() {
        for (step, needle) in [
            (100.0, "too coarse"),
            (250.0, "too coarse"),
            (0.0, "> 0"),
            (f64::NAN, "> 0"),
            (1e-6, "more than"),
        ] {
            let e = grid("aero.lambda", &floats(&[0.0, 100.0, 400.0]), Some(step))
                .unwrap_err()
                .to_string();
            assert!(e.contains(STEP_KEY) && e.contains(needle), "{step}: {e}");
        }
        let names = [
            toml::Value::String("a".into()),
            toml::Value::String("b".into()),
        ];
        let e = grid("beam.stiffness", &names, Some(1.0)).unwrap_err();
        assert!(e.to_string().contains("not numbers"), "{e}");
        // without a step, non-numeric values are their own check points
        assert_eq!(grid("beam.stiffness", &names, None).unwrap().len(), 2);
    }

    #[test]
    fn integer_values_give_integer_points() {
        let ints = [toml::Value::Integer(10), toml::Value::Integer(14)];
        let g = grid("beam.elements", &ints, None).unwrap();
        let x = values(&g);
        assert_eq!(x, vec![10.0, 11.0, 12.0, 13.0, 14.0]);
        assert!(g.iter().all(|p| matches!(p.value, toml::Value::Integer(_))));
        assert!(grid("beam.elements", &ints, Some(0.5)).is_err());
    }
}
