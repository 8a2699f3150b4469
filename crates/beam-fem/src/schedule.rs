//! A time-varying flow condition: Dowell's λ as a piecewise-linear function of time
//! (`aero.lambda_schedule`, DESIGN.md "The model" 5b).
//!
//! Given points $(t_0, \lambda_0), \dots, (t_n, \lambda_n)$ with $t_0 < t_1 < \dots < t_n$,
//!
//! $$\lambda(t) = \begin{cases} \lambda_0 & t \le t_0,\\
//!   \lambda_i + \frac{t - t_i}{t_{i+1} - t_i}(\lambda_{i+1} - \lambda_i) & t_i \le t \le t_{i+1},\\
//!   \lambda_n & t \ge t_n, \end{cases}$$
//!
//! the rule of `numpy.interp` (held constant outside the points). A linear ramp
//! $\lambda_0 \to \lambda_1$ over a record of length $T$ is `[[0, λ0], [T, λ1]]`.
//!
//! With the nondimensional reading the mass ratio μ and M∞ are held, so ρ∞ is fixed and
//! $q \propto \lambda$, $U \propto \sqrt\lambda$: piston theory's stiffness $\gamma p_\infty
//! M_\infty \propto \lambda$ and its damping $\gamma p_\infty / a_\infty \propto \sqrt\lambda$.
//! Only the two scalars $p_\infty$, $1/a_\infty$ of [`crate::piston::PistonLaw`] change; every
//! assembled matrix is independent of λ, so nothing is re-assembled.

use crate::FemError;

/// The scenario key of the schedule (named in every error).
pub const KEY: &str = "aero.lambda_schedule";

/// A validated piecewise-linear λ(t).
#[derive(Debug, Clone, PartialEq)]
pub struct LambdaSchedule {
    points: Vec<[f64; 2]>,
}

impl LambdaSchedule {
    /// Check `points` (`[t in s, λ]`): at least one; every time finite and ≥ 0, strictly
    /// increasing; every λ finite and ≥ 0 (λ < 0 would reverse the flow, outside the piston
    /// theory of a flow from root to tip).
    pub fn new(points: &[[f64; 2]]) -> Result<Self, FemError> {
        let bad = |value: String, allowed: &str| FemError::InvalidParameter {
            name: KEY.into(),
            value,
            allowed: allowed.into(),
        };
        if points.is_empty() {
            return Err(bad(
                "[]".into(),
                "at least one point [t, lambda] (a ramp over a record of T seconds is \
                 [[0, lambda0], [T, lambda1]])",
            ));
        }
        for (i, &[t, l]) in points.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                return Err(bad(
                    format!("point {i} [{t}, {l}]"),
                    "a time t that is finite and >= 0 s",
                ));
            }
            if !(l.is_finite() && l >= 0.0) {
                return Err(bad(
                    format!("point {i} [{t}, {l}]"),
                    "a lambda that is finite and >= 0 (the flow runs from root to tip)",
                ));
            }
            if i > 0 && t <= points[i - 1][0] {
                return Err(bad(
                    format!(
                        "point {i} [{t}, {l}] after [{}, {}]",
                        points[i - 1][0],
                        points[i - 1][1]
                    ),
                    "times in strictly increasing order",
                ));
            }
        }
        Ok(Self {
            points: points.to_vec(),
        })
    }

    /// The points `[t, λ]`.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// λ(t) by linear interpolation, held constant before the first and after the last point.
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        // The segment [t_{i-1}, t_i] containing t; the count of points at or before t.
        let i = p.partition_point(|q| q[0] <= t);
        if i == 0 {
            return p[0][1];
        }
        if i == p.len() {
            return p[i - 1][1];
        }
        let ([t0, l0], [t1, l1]) = (p[i - 1], p[i]);
        // λ0 + s (λ1 − λ0): a flat segment gives λ0 exactly.
        l0 + (t - t0) / (t1 - t0) * (l1 - l0)
    }

    /// The largest λ of the schedule (the condition a ramp ends in, for a rising ramp).
    pub fn max(&self) -> f64 {
        self.points.iter().fold(0.0_f64, |m, p| m.max(p[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the interpolation rule written out by hand at the points, midpoints and
    // outside (numpy.interp's values for the same points).
    #[test]
    fn interpolates_and_holds() {
        let s = LambdaSchedule::new(&[[1.0, 100.0], [3.0, 300.0], [4.0, 0.0]]).unwrap();
        assert_eq!(s.at(0.0), 100.0);
        assert_eq!(s.at(1.0), 100.0);
        assert_eq!(s.at(2.0), 200.0);
        assert_eq!(s.at(3.0), 300.0);
        assert_eq!(s.at(3.5), 150.0);
        assert_eq!(s.at(4.0), 0.0);
        assert_eq!(s.at(9.0), 0.0);
        assert_eq!(s.max(), 300.0);
        let flat = LambdaSchedule::new(&[[0.0, 600.0], [2.0, 600.0]]).unwrap();
        for k in 0..100 {
            assert_eq!(flat.at(k as f64 * 0.0137).to_bits(), 600.0_f64.to_bits());
        }
    }

    #[test]
    fn bad_schedules_name_the_key() {
        let cases: [&[[f64; 2]]; 5] = [
            &[],
            &[[0.0, 1.0], [0.0, 2.0]],
            &[[1.0, 1.0], [0.5, 2.0]],
            &[[0.0, -1.0]],
            &[[f64::NAN, 1.0]],
        ];
        for c in cases {
            let e = LambdaSchedule::new(c).unwrap_err().to_string();
            assert!(e.starts_with("aero.lambda_schedule"), "{e}");
        }
        let e = LambdaSchedule::new(&[[1.0, 1.0], [0.5, 2.0]])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("strictly increasing") && e.contains("point 1"),
            "{e}"
        );
    }
}
