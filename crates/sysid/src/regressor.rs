//! The ARX regressor of paper §III.C, in a column order that nests the orders.
//!
//! With `t = k + n`, the paper's model
//! $$ y_{k+n} = \sum_{i=0}^{n-1} a_i y_{k+i} + \sum_{i=0}^{n-1} b_i u_{k+i} $$
//! reads $y_t = \sum_{j=1}^{n} a_{n-j} y_{t-j} + \sum_{j=1}^{n} b_{n-j} u_{t-j}$, one row
//! per `t = n, …, T−1`, i.e. `N = T − n` rows. The options add an input delay `d ≥ 0`
//! (`u_{t−j}` becomes `u_{t−d−j}`, rows start at `t = n + d`) and direct feedthrough
//! (a column `u_{t−d}` with coefficient `b_n`).
//!
//! The paper orders the columns `[y_{k+n−1} … y_k, u_{k+n−1} … u_k]`; here they are
//! interleaved by lag, `[u_{t−d} (feedthrough only), y_{t−1}, u_{t−d−1}, y_{t−2}, u_{t−d−2}, …]`,
//! so that the order-`n` regressor is exactly the leading `p(n) = 2n (+1)` columns of the
//! order-`N_max` one. That nesting is what lets one QR factorization serve every order
//! (see [`mod@crate::sweep`]). The coefficients are mapped back to the paper's `a_i`, `b_i`.

use crate::SysidError;
#[cfg(test)]
use faer::Mat;
use serde::{Deserialize, Serialize};

/// The structure of an ARX model: order and options (serde: the scenario's `[sysid]` table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArxStructure {
    /// Order `n`: number of past outputs (and inputs) in the regressor. Must be ≥ 1.
    pub order: usize,
    /// Extra input delay `d` in samples beyond the paper's one-step delay (default 0: the paper).
    pub delay: usize,
    /// Include `b_n u_{k+n}` (direct feedthrough; default false: the paper's strictly proper model).
    pub feedthrough: bool,
}

impl Default for ArxStructure {
    fn default() -> Self {
        // Paper §IV.A.1 selects n = 5 for the harmonic case.
        Self {
            order: 5,
            delay: 0,
            feedthrough: false,
        }
    }
}

/// Which signal a regressor column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Signal {
    Input,
    Output,
}

impl ArxStructure {
    /// Check `order ≥ 1`.
    pub fn validate(&self) -> Result<(), SysidError> {
        if self.order == 0 {
            return Err(SysidError::InvalidOrder {
                what: "n",
                value: 0,
                detail: String::new(),
            });
        }
        Ok(())
    }

    /// Number of unknowns `p(n) = 2n`, plus one with feedthrough.
    pub fn parameters(&self) -> usize {
        2 * self.order + usize::from(self.feedthrough)
    }

    /// First regression time `t_0 = n + d` (the largest lag in the regressor).
    pub fn first_row(&self) -> usize {
        self.order + self.delay
    }

    /// Number of regression rows `N = T − n − d` for a record of `samples` samples.
    pub fn rows(&self, samples: usize) -> usize {
        samples.saturating_sub(self.first_row())
    }

    /// Error unless the record gives more rows than parameters.
    pub fn check_samples(&self, samples: usize) -> Result<(), SysidError> {
        let rows = self.rows(samples);
        let parameters = self.parameters();
        if rows <= parameters {
            return Err(SysidError::TooFewSamples {
                order: self.order,
                delay: self.delay,
                parameters,
                samples,
                rows,
                required: self.first_row() + parameters + 1,
            });
        }
        Ok(())
    }

    /// Signal and lag of regressor column `col` (in the interleaved order).
    pub(crate) fn column(&self, col: usize) -> (Signal, usize) {
        let ff = usize::from(self.feedthrough);
        if col < ff {
            return (Signal::Input, self.delay);
        }
        let j = (col - ff) / 2 + 1;
        if (col - ff) % 2 == 0 {
            (Signal::Output, j)
        } else {
            (Signal::Input, self.delay + j)
        }
    }

    /// Human-readable name of column `col`, e.g. `y[t-2]`.
    pub(crate) fn column_name(&self, col: usize) -> String {
        match self.column(col) {
            (Signal::Output, lag) => format!("y[t-{lag}]"),
            (Signal::Input, 0) => "u[t]".to_string(),
            (Signal::Input, lag) => format!("u[t-{lag}]"),
        }
    }

    /// Value of regressor column `col` at time `t`.
    #[inline]
    pub(crate) fn entry(&self, u: &[f64], y: &[f64], t: usize, col: usize) -> f64 {
        match self.column(col) {
            (Signal::Output, lag) => y[t - lag],
            (Signal::Input, lag) => u[t - lag],
        }
    }

    /// The columns of the augmented regression matrix `[Φ | Y]` over rows `t = t_start, …, T−1`
    /// (`t_start ≥ n + d`), `p(n) + 1` of them: each is a shifted window of `u` or `y`, so they
    /// are borrowed, not copied.
    pub(crate) fn augmented_columns<'a>(
        &self,
        u: &'a [f64],
        y: &'a [f64],
        t_start: usize,
    ) -> Vec<&'a [f64]> {
        debug_assert!(t_start >= self.first_row());
        let p = self.parameters();
        (0..=p)
            .map(|col| {
                let (signal, lag) = if col == p {
                    (Signal::Output, 0)
                } else {
                    self.column(col)
                };
                let source = match signal {
                    Signal::Input => u,
                    Signal::Output => y,
                };
                &source[t_start - lag..y.len() - lag]
            })
            .collect()
    }

    /// [`Self::augmented_columns`] as a column-major matrix (for the reference factorizations).
    #[cfg(test)]
    pub(crate) fn augmented_matrix(&self, u: &[f64], y: &[f64], t_start: usize) -> Mat<f64> {
        let cols = self.augmented_columns(u, y, t_start);
        Mat::from_fn(cols[0].len(), cols.len(), |i, j| cols[j][i])
    }

    /// Split an interleaved coefficient vector `θ` (length `p(n)`) into the paper's
    /// `a = [a_0, …, a_{n−1}]` and `b = [b_0, …, b_{n−1}]` (plus `b_n` with feedthrough).
    pub(crate) fn paper_coefficients(&self, theta: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.order;
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n + usize::from(self.feedthrough)];
        for (col, &value) in theta.iter().enumerate() {
            match self.column(col) {
                // y_{t−j} multiplies a_{n−j}; u_{t−d−j} multiplies b_{n−j}.
                (Signal::Output, j) => a[n - j] = value,
                (Signal::Input, lag) => b[n - (lag - self.delay)] = value,
            }
        }
        (a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_interleaved_by_lag() {
        let s = ArxStructure {
            order: 2,
            delay: 1,
            feedthrough: true,
        };
        let names: Vec<String> = (0..s.parameters()).map(|c| s.column_name(c)).collect();
        assert_eq!(names, ["u[t-1]", "y[t-1]", "u[t-2]", "y[t-2]", "u[t-3]"]);
        // θ in column order → paper's a_i, b_i: u[t-1] is b_2 (feedthrough), y[t-1] is a_1, …
        let (a, b) = s.paper_coefficients(&[10.0, 11.0, 12.0, 13.0, 14.0]);
        assert_eq!(a, vec![13.0, 11.0]);
        assert_eq!(b, vec![14.0, 12.0, 10.0]);
    }

    #[test]
    fn augmented_matrix_matches_the_paper_rows() {
        // Reference: paper eq. (IOModel) for n = 2, row k = 0: φ_0 = [y_1 y_0 u_1 u_0], Y_0 = y_2.
        let u = [1.0, 2.0, 3.0, 4.0];
        let y = [10.0, 20.0, 30.0, 40.0];
        let s = ArxStructure {
            order: 2,
            ..Default::default()
        };
        let m = s.augmented_matrix(&u, &y, s.first_row());
        assert_eq!(m.nrows(), 2); // N = T − n
        let row0: Vec<f64> = (0..5).map(|j| m[(0, j)]).collect();
        assert_eq!(row0, vec![20.0, 2.0, 10.0, 1.0, 30.0]);
    }

    #[test]
    fn too_few_samples_and_order_zero() {
        let s = ArxStructure {
            order: 3,
            ..Default::default()
        };
        assert!(s.check_samples(10).is_ok()); // 7 rows > 6 parameters
        let e = s.check_samples(9).unwrap_err();
        assert!(
            matches!(
                e,
                SysidError::TooFewSamples {
                    rows: 6,
                    required: 10,
                    ..
                }
            ),
            "{e}"
        );
        let zero = ArxStructure {
            order: 0,
            ..Default::default()
        };
        assert!(matches!(
            zero.validate(),
            Err(SysidError::InvalidOrder { value: 0, .. })
        ));
    }
}
