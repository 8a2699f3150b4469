//! Discretization of continuous systems (ZOH, Tustin) and the inverse Tustin map.
//!
//! **Zero-order hold** (exact for piecewise-constant inputs):
//! $$\exp\!\left(\begin{bmatrix} A & B\\ 0 & 0\end{bmatrix} T\right)
//!   = \begin{bmatrix} A_d & B_d\\ 0 & I\end{bmatrix},\qquad C_d = C,\ D_d = D.$$
//!
//! **Tustin** (bilinear) with `s = k (z − 1)/(z + 1)`, `k = 2/T`, or `k = ω/tan(ωT/2)` when
//! prewarped at ω (the continuous and discrete responses then agree exactly at ω):
//! $$A_d = (kI - A)^{-1}(kI + A),\quad B_d = \sqrt{2k}\,(kI - A)^{-1}B,\quad
//!   C_d = \sqrt{2k}\,C (kI - A)^{-1},\quad D_d = D + C (kI - A)^{-1} B.$$
//! This is `G_d(z) = G_c(k (z−1)/(z+1))` exactly, so the H∞ norm is preserved exactly.
//! The inverse map ([`d2c`]) is
//! $$A = k (A_d + I)^{-1}(A_d - I),\quad B = \sqrt{2k}\,(A_d + I)^{-1} B_d,\quad
//!   C = \sqrt{2k}\,C_d (A_d + I)^{-1},\quad D = D_d - C_d (A_d + I)^{-1} B_d.$$

use crate::dense::{block, rsolve, solve};
use crate::expm::expm;
use crate::{LtiError, SampleTime, StateSpace};
use faer::Mat;
use serde::{Deserialize, Serialize};

/// Discretization method of [`c2d`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Discretization {
    /// Zero-order hold on the input (exact sampling of the continuous system).
    Zoh,
    /// Bilinear (Tustin) map, optionally prewarped at `prewarp` rad/s.
    Tustin { prewarp: Option<f64> },
}

fn tustin_k(dt: f64, prewarp: Option<f64>) -> Result<f64, LtiError> {
    match prewarp {
        None => Ok(2.0 / dt),
        Some(w) => {
            let nyq = std::f64::consts::PI / dt;
            if !(w.is_finite() && w > 0.0 && w < nyq) {
                return Err(LtiError::InvalidParameter {
                    name: "prewarp",
                    value: format!("{w}"),
                    allowed: format!("a frequency in (0, π/dt) = (0, {nyq}) rad/s"),
                });
            }
            Ok(w / (w * dt / 2.0).tan())
        }
    }
}

fn check_dt(dt: f64) -> Result<(), LtiError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(LtiError::InvalidSampleTime(dt))
    }
}

/// Discretize a continuous system with sample time `dt`.
///
/// Errors: `sys` already discrete; `dt` not finite and positive; Tustin with `kI − A` singular
/// (A has an eigenvalue at `s = k`) or a prewarp frequency outside (0, π/dt).
pub fn c2d(sys: &StateSpace, dt: f64, method: Discretization) -> Result<StateSpace, LtiError> {
    sys.require_continuous("c2d")?;
    check_dt(dt)?;
    let (n, m) = (sys.nstates(), sys.ninputs());
    match method {
        Discretization::Zoh => {
            let ab = block(
                &[n, m],
                &[n, m],
                &[&[Some(sys.a.as_ref()), Some(sys.b.as_ref())], &[None, None]],
            );
            let e = expm((&ab * faer::Scale(dt)).as_ref())?;
            let ad = e.as_ref().submatrix(0, 0, n, n).to_owned();
            let bd = e.as_ref().submatrix(0, n, n, m).to_owned();
            StateSpace::new(
                ad,
                bd,
                sys.c.clone(),
                sys.d.clone(),
                SampleTime::Discrete(dt),
            )
        }
        Discretization::Tustin { prewarp } => {
            let k = tustin_k(dt, prewarp)?;
            let kima = Mat::<f64>::identity(n, n) * faer::Scale(k) - &sys.a;
            let kipa = Mat::<f64>::identity(n, n) * faer::Scale(k) + &sys.a;
            let why =
                "A has an eigenvalue at s = k = 2/dt (or the prewarped k); Tustin is undefined";
            let ad = solve(kima.as_ref(), kipa.as_ref(), "kI − A", why)?;
            let pb = solve(kima.as_ref(), sys.b.as_ref(), "kI − A", why)?;
            let cp = rsolve(kima.as_ref(), sys.c.as_ref(), "kI − A", why)?;
            let r = (2.0 * k).sqrt();
            let bd = &pb * faer::Scale(r);
            let cd = &cp * faer::Scale(r);
            let dd = &sys.d + &sys.c * &pb;
            StateSpace::new(ad, bd, cd, dd, SampleTime::Discrete(dt))
        }
    }
}

/// Inverse of [`c2d`] for the Tustin method (the bilinear map is invertible; ZOH would need a
/// matrix logarithm and is refused with [`LtiError::Unsupported`]).
///
/// Errors: `sys` continuous; `A_d + I` singular (an eigenvalue at z = −1 has no continuous
/// counterpart); a bad prewarp frequency.
pub fn d2c(sys: &StateSpace, method: Discretization) -> Result<StateSpace, LtiError> {
    let dt = sys.require_discrete("d2c")?;
    let prewarp =
        match method {
            Discretization::Tustin { prewarp } => prewarp,
            Discretization::Zoh => return Err(LtiError::Unsupported(
                "d2c supports only Discretization::Tustin (ZOH inversion needs a matrix logarithm)"
                    .into(),
            )),
        };
    let k = tustin_k(dt, prewarp)?;
    let n = sys.nstates();
    let api = &sys.a + Mat::<f64>::identity(n, n);
    let ami = &sys.a - Mat::<f64>::identity(n, n);
    let why = "A_d has an eigenvalue at z = −1, which the bilinear map sends to s = ∞";
    let a = solve(api.as_ref(), ami.as_ref(), "A_d + I", why)? * faer::Scale(k);
    let pb = solve(api.as_ref(), sys.b.as_ref(), "A_d + I", why)?;
    let cp = rsolve(api.as_ref(), sys.c.as_ref(), "A_d + I", why)?;
    let r = (2.0 * k).sqrt();
    let d = &sys.d - &sys.c * &pb;
    StateSpace::new(
        a,
        &pb * faer::Scale(r),
        &cp * faer::Scale(r),
        d,
        SampleTime::Continuous,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: first-order lag a/(s + a), ZOH: A_d = e^{−aT}, B_d = 1 − e^{−aT} (analytic,
    // with B = a, C = 1).
    #[test]
    fn zoh_first_order_lag() {
        let (a, t) = (3.0, 0.1);
        let sys = StateSpace::new(
            faer::mat![[-a]],
            faer::mat![[a]],
            faer::mat![[1.0]],
            faer::mat![[0.0]],
            SampleTime::Continuous,
        )
        .unwrap();
        let d = c2d(&sys, t, Discretization::Zoh).unwrap();
        let e = (-a * t).exp();
        assert!((d.a[(0, 0)] - e).abs() < 4.0 * f64::EPSILON);
        assert!((d.b[(0, 0)] - (1.0 - e)).abs() < 4.0 * f64::EPSILON);
        assert_eq!(d.sample_time, SampleTime::Discrete(t));
    }

    // Reference (analytic): double integrator (singular A), ZOH: A_d = [[1, T], [0, 1]],
    // B_d = [T²/2; T]. Tolerance: a few ulps.
    #[test]
    fn zoh_double_integrator() {
        let t = 0.05;
        let sys = StateSpace::new(
            faer::mat![[0.0, 1.0], [0.0, 0.0]],
            faer::mat![[0.0], [1.0]],
            faer::mat![[1.0, 0.0]],
            faer::mat![[0.0]],
            SampleTime::Continuous,
        )
        .unwrap();
        let d = c2d(&sys, t, Discretization::Zoh).unwrap();
        let (ad, bd) = (
            faer::mat![[1.0, t], [0.0, 1.0]],
            faer::mat![[t * t / 2.0], [t]],
        );
        assert!((&d.a - &ad).norm_max() < 4.0 * f64::EPSILON);
        assert!((&d.b - &bd).norm_max() < 4.0 * f64::EPSILON * t);
    }

    #[test]
    fn refuses_wrong_domain_and_dt() {
        let sys = StateSpace::new(
            faer::mat![[-1.0]],
            faer::mat![[1.0]],
            faer::mat![[1.0]],
            faer::mat![[0.0]],
            SampleTime::Discrete(0.1),
        )
        .unwrap();
        assert!(matches!(
            c2d(&sys, 0.1, Discretization::Zoh),
            Err(LtiError::WrongTimeDomain { .. })
        ));
        let c = StateSpace {
            sample_time: SampleTime::Continuous,
            ..sys
        };
        assert!(matches!(
            c2d(&c, -1.0, Discretization::Zoh),
            Err(LtiError::InvalidSampleTime(_))
        ));
        assert!(matches!(
            d2c(&c, Discretization::Tustin { prewarp: None }),
            Err(LtiError::WrongTimeDomain { .. })
        ));
        assert!(matches!(
            c2d(
                &c,
                0.1,
                Discretization::Tustin {
                    prewarp: Some(100.0)
                }
            ),
            Err(LtiError::InvalidParameter { .. })
        ));
    }
}
