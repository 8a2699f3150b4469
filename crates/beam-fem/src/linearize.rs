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
    pub fn discretize_zoh(&self) -> Result<StateSpace, FemError> {
        let sys = self.linearize()?;
        Ok(lti::c2d(
            &sys,
            self.config.sampling.dt,
            lti::Discretization::Zoh,
        )?)
    }
}
