//! Linearization about the undeformed state and its exact-ZOH discretization.
//!
//! At $u = \dot u = 0$ the stiffening tangent vanishes ($N = 0$, $Gu = 0$) and piston theory
//! linearizes to $f_a \approx -k_a A u - c_a \int\phi\phi^\top \dot u$ with $k_a = \gamma p_\infty
//! M_\infty$, $c_a = \gamma p_\infty / a_\infty$, so with $x = [u; \dot u]$, inputs
//! $[u_c\ (\mathrm N);\ w\ (\mathrm{N/m})]$ and $y = w(x^*)$:
//!
//! $$A = \begin{bmatrix} 0 & I \\ -M^{-1}(K_L + K_b + k_a A) & -\frac{\zeta + c_a}{m} I
//!   \end{bmatrix},\quad B = \begin{bmatrix} 0 & 0 \\ M^{-1}f_c & M^{-1}f_e\end{bmatrix},\quad
//!   C = [\phi(x^*)^\top\ 0],\quad D = 0 .$$

use crate::assembly::{Model, BAND};
use crate::banded::BandedLu;
use crate::FemError;
use faer::Mat;
use lti::{SampleTime, StateSpace};

impl Model {
    /// Continuous linear model about the undeformed state (aero terms when aero is enabled).
    pub fn linearize(&self) -> Result<StateSpace, FemError> {
        let n = self.ndof;
        let mut lu = BandedLu::new(n, BAND, BAND);
        lu.load(&[(1.0, &self.mass)]);
        lu.factor()?;
        let (ka, ca) = self.linear_aero_coefficients();
        let rate = self.damping_rate + ca / self.config.beam.mass_per_length();
        let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
        let mut col = vec![0.0; n];
        for j in 0..n {
            a[(j, n + j)] = 1.0;
            for (i, c) in col.iter_mut().enumerate() {
                *c = -(self.stiffness.get(i, j) + ka * self.aero_slope.get(i, j));
            }
            lu.solve_in_place(&mut col);
            for (i, c) in col.iter().enumerate() {
                a[(n + i, j)] = *c;
            }
            a[(n + j, n + j)] = -rate;
        }
        let mut b = Mat::<f64>::zeros(2 * n, 2);
        for (k, f) in [&self.control, &self.excitation].into_iter().enumerate() {
            let mut x = f.clone();
            lu.solve_in_place(&mut x);
            for (i, v) in x.iter().enumerate() {
                b[(n + i, k)] = *v;
            }
        }
        let c = Mat::from_fn(
            1,
            2 * n,
            |_, j| if j < n { self.measurement[j] } else { 0.0 },
        );
        let d = Mat::<f64>::zeros(1, 2);
        Ok(StateSpace::new(a, b, c, d, SampleTime::Continuous)?)
    }

    /// [`Model::linearize`] discretized exactly (zero-order hold) at `sampling.dt`.
    ///
    /// The realization $[u; \dot u]$ is badly scaled for the scaling-and-squaring exponential
    /// ($\|M^{-1}K\| = \omega_{max}^2$ beside an identity block), so `lti::c2d` is applied to
    /// the diagonally balanced realization $T A T^{-1}$ (Osborne's iteration, the preconditioning
    /// LAPACK's `gebal` does before an eigen-solve) and the result is transformed back exactly:
    /// $A_d = T^{-1} A_d' T$, $B_d = T^{-1}B_d'$, states $[u; \dot u]$ as in [`Model::linearize`].
    pub fn discretize_zoh(&self) -> Result<StateSpace, FemError> {
        let sys = self.linearize()?;
        let t = osborne_scaling(&sys.a);
        let ns = sys.nstates();
        let a = Mat::from_fn(ns, ns, |i, j| t[i] * sys.a[(i, j)] / t[j]);
        let b = Mat::from_fn(ns, sys.ninputs(), |i, j| t[i] * sys.b[(i, j)]);
        let c = Mat::from_fn(sys.noutputs(), ns, |i, j| sys.c[(i, j)] / t[j]);
        let balanced = StateSpace::new(a, b, c, sys.d.clone(), SampleTime::Continuous)?;
        let dt = self.config.sampling.dt;
        // The model is valid (checked at construction), so a failing exponential can only
        // come from the step: ‖A‖·dt overflowing the scaling and squaring (e.g. dt = 1e308).
        let d = lti::c2d(&balanced, dt, lti::Discretization::Zoh).map_err(|e| {
            FemError::InvalidParameter {
                name: "sampling.dt".into(),
                value: format!("{dt:e} s"),
                allowed: format!(
                    "a step whose zero-order hold exp(A·dt) of the linearized model is finite \
                     (the paper's 1e-3 s): {e}"
                ),
            }
        })?;
        let ad = Mat::from_fn(ns, ns, |i, j| d.a[(i, j)] * t[j] / t[i]);
        let bd = Mat::from_fn(ns, sys.ninputs(), |i, j| d.b[(i, j)] / t[i]);
        Ok(StateSpace::new(
            ad,
            bd,
            sys.c.clone(),
            sys.d.clone(),
            d.sample_time,
        )?)
    }
}

/// Diagonal `t` (powers of 2, so the similarity is exact in floating point) that balances
/// the row and column 1-norms of `T A T⁻¹` (Osborne 1960; Parlett & Reinsch 1969).
fn osborne_scaling(a: &Mat<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut t = vec![1.0_f64; n];
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut row, mut col) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    row += (a[(i, j)] * t[i] / t[j]).abs();
                    col += (a[(j, i)] * t[j] / t[i]).abs();
                }
            }
            if row == 0.0 || col == 0.0 {
                continue;
            }
            // Scale by the power of 2 nearest √(col/row): row·f and col/f then match.
            let f = (0.5 * (col / row).log2()).round().exp2();
            if f != 1.0 && (row * f + col / f) < 0.95 * (row + col) {
                t[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    t
}
