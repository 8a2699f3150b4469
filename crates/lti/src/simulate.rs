//! Time-domain simulation of discrete systems (continuous ones through an exact ZOH
//! discretization):
//! $$x_{k+1} = A x_k + B u_k,\qquad y_k = C x_k + D u_k .$$

use crate::c2d::{c2d, Discretization};
use crate::dense::{check, check_finite};
use crate::{LtiError, StateSpace};
use faer::{Mat, MatRef};

/// Result of [`lsim`].
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Outputs, one row per sample (`N × p`).
    pub y: Mat<f64>,
    /// States `x_0 … x_N`, one row per sample (`(N + 1) × n`).
    pub x: Mat<f64>,
}

/// Simulate a discrete system for the input sequence `u` (`N × m`, one row per sample) from
/// `x0` (`None`: zero).
///
/// Errors: a continuous system (use [`lsim_zoh`]); wrong shapes; non-finite data.
pub fn lsim(
    sys: &StateSpace,
    u: MatRef<'_, f64>,
    x0: Option<&[f64]>,
) -> Result<Simulation, LtiError> {
    sys.require_discrete("lsim")?;
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let steps = u.nrows();
    check("u (lsim input, samples x inputs)", u, steps, m)?;
    let mut x = Mat::<f64>::zeros(steps + 1, n);
    if let Some(x0) = x0 {
        if x0.len() != n {
            return Err(LtiError::Dimension {
                what: "x0".into(),
                rows: x0.len(),
                cols: 1,
                expected: format!("{n}x1"),
            });
        }
        for (i, &v) in x0.iter().enumerate() {
            x[(0, i)] = v;
        }
        check_finite("x0", x.as_ref().submatrix(0, 0, 1, n))?;
    }
    let mut y = Mat::<f64>::zeros(steps, p);
    let mut xk = vec![0.0; n];
    let mut xn = vec![0.0; n];
    for (i, xi) in xk.iter_mut().enumerate() {
        *xi = x[(0, i)];
    }
    for k in 0..steps {
        for r in 0..p {
            let cx: f64 = xk
                .iter()
                .enumerate()
                .map(|(j, &xj)| sys.c[(r, j)] * xj)
                .sum();
            let du: f64 = (0..m).map(|j| sys.d[(r, j)] * u[(k, j)]).sum();
            y[(k, r)] = cx + du;
        }
        for (r, xr) in xn.iter_mut().enumerate() {
            let ax: f64 = xk
                .iter()
                .enumerate()
                .map(|(j, &xj)| sys.a[(r, j)] * xj)
                .sum();
            let bu: f64 = (0..m).map(|j| sys.b[(r, j)] * u[(k, j)]).sum();
            *xr = ax + bu;
        }
        std::mem::swap(&mut xk, &mut xn);
        for (i, &xi) in xk.iter().enumerate() {
            x[(k + 1, i)] = xi;
        }
    }
    check_finite("simulated output (overflow)", y.as_ref())?;
    Ok(Simulation { y, x })
}

/// Simulate a continuous system for an input held constant over each sample interval of
/// length `dt` (exact: the system is discretized by ZOH first).
pub fn lsim_zoh(
    sys: &StateSpace,
    dt: f64,
    u: MatRef<'_, f64>,
    x0: Option<&[f64]>,
) -> Result<Simulation, LtiError> {
    let d = c2d(sys, dt, Discretization::Zoh)?;
    lsim(&d, u, x0)
}

/// Unit-pulse response (Markov parameters) of a discrete system: `h₀ = D`,
/// `h_k = C A^{k−1} B`, for `k = 0 … steps − 1` (input `u₀ = 1`, not `1/dt`).
pub fn impulse(sys: &StateSpace, steps: usize) -> Result<Vec<Mat<f64>>, LtiError> {
    sys.require_discrete("impulse")?;
    let mut out = Vec::with_capacity(steps);
    let mut akb = sys.b.clone();
    for k in 0..steps {
        if k == 0 {
            out.push(sys.d.clone());
        } else {
            out.push(&sys.c * &akb);
            akb = &sys.a * &akb;
        }
    }
    Ok(out)
}

/// Unit-step response of a discrete system: `s_k = Σ_{i≤k} h_i`.
pub fn step(sys: &StateSpace, steps: usize) -> Result<Vec<Mat<f64>>, LtiError> {
    let h = impulse(sys, steps)?;
    let mut acc = Mat::<f64>::zeros(sys.noutputs(), sys.ninputs());
    Ok(h.into_iter()
        .map(|hk| {
            acc = &acc + &hk;
            acc.clone()
        })
        .collect())
}
