//! Linear flutter analysis under first-order piston theory (Dowell's form).
//!
//! $$M\ddot u + (C + c_a M/m)\dot u + \Big(K_L + K_b + \lambda\frac{D}{L^3}A\Big)u = 0,\qquad
//!   A = \int_0^L \phi\,\phi_x^\top\,\mathrm{d}x,$$
//!
//! i.e. $p_a = -(2q/\beta)\,w_x$ with $\lambda = 2qL^3/(\beta D)$. The aerodynamic damping
//! $c_a = \rho_\infty a_\infty = \sqrt{\rho_\infty \lambda\beta D/L^3}/M_\infty$ (ρ∞ from μ or from
//! p∞, a∞) is included only when `aero.flutter_damping` is set; structural damping ζ always.
//!
//! With $M = LL^\top$, $\tilde K = L^{-1}KL^{-\top}$ and $\tilde C = L^{-1}CL^{-\top}$ the
//! eigenvalues $s$ are those of the balanced first-order matrix
//! $\begin{bmatrix}0 & \omega_s I\\ -\tilde K/\omega_s & -\tilde C\end{bmatrix}$ with
//! $\omega_s = \|\tilde K\|_F^{1/2}$ (a diagonal similarity of $[0\ I; -\tilde K\ -\tilde C]$
//! whose blocks then have comparable norms, so the round-off in $s$ is $\sim\epsilon\,\omega_{max}$
//! rather than $\epsilon\,\omega_{max}^2$). The critical λ is the first λ of the grid bracket
//! where an eigenvalue crosses into the right half-plane, refined by bisection; for the
//! undamped problem that is the coalescence of two modes.

use crate::assembly::Model;
use crate::config::ModelConfig;
use crate::modal::{congruence, linalg_error, mass_cholesky};
use crate::piston::flow_parameters;
use crate::FemError;
use faer::Mat;
use serde::Serialize;

/// Eigenvalues reported per λ in the trace (lowest by imaginary part).
pub const FLUTTER_TRACE_MODES: usize = 8;

/// Eigenvalues at one λ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlutterPoint {
    pub lambda: f64,
    /// `(Re s, Im s)` in rad/s with Im s ≥ 0, sorted by Im s then Re s; the lowest
    /// [`FLUTTER_TRACE_MODES`].
    pub eigenvalues: Vec<(f64, f64)>,
}

/// Result of [`flutter_analysis`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlutterResult {
    /// Critical Dowell λ (None when the grid brackets no loss of stability).
    pub critical_lambda: Option<f64>,
    /// Frequency Im s / 2π of the unstable eigenvalue at the critical λ, Hz.
    pub frequency_hz: Option<f64>,
    pub trace: Vec<FlutterPoint>,
}

struct FlutterProblem {
    k0: Mat<f64>,
    ka: Mat<f64>,
    structural_rate: f64,
    /// c_a / (m √λ): aero damping rate per √λ (0 without aero damping).
    aero_rate_per_sqrt_lambda: f64,
    omega_s: f64,
}

impl FlutterProblem {
    fn new(cfg: &ModelConfig) -> Result<Self, FemError> {
        let mut structural = cfg.clone();
        structural.aero.enabled = false;
        let model = Model::new(&structural)?;
        let beam = &cfg.beam;
        let l = mass_cholesky(&model)?;
        let k0 = congruence(&l, &model.stiffness.to_dense());
        let scale = beam.bending_stiffness() / beam.length.powi(3);
        let ka = congruence(&l, &model.aero_slope.to_dense()) * faer::Scale(scale);
        let aero_rate_per_sqrt_lambda = if cfg.aero.flutter_damping {
            let flow = flow_parameters(&cfg.aero, beam)?;
            (flow.rho_inf * flow.beta * scale).sqrt() / flow.mach / beam.mass_per_length()
        } else {
            0.0
        };
        let omega_s = k0.norm_l2().sqrt();
        Ok(Self {
            k0,
            ka,
            structural_rate: model.damping_rate,
            aero_rate_per_sqrt_lambda,
            omega_s,
        })
    }

    /// All eigenvalues at λ.
    fn eigenvalues(&self, lambda: f64) -> Result<Vec<(f64, f64)>, FemError> {
        let n = self.k0.nrows();
        let ws = self.omega_s;
        let rate = self.structural_rate + self.aero_rate_per_sqrt_lambda * lambda.sqrt();
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => {
                if j - n == i {
                    ws
                } else {
                    0.0
                }
            }
            (false, true) => -(self.k0[(i - n, j)] + lambda * self.ka[(i - n, j)]) / ws,
            (false, false) => {
                if i == j {
                    -rate
                } else {
                    0.0
                }
            }
        });
        let ev = a
            .eigenvalues()
            .map_err(|e| linalg_error("flutter eigenvalues", e))?;
        Ok(ev.iter().map(|z| (z.re, z.im)).collect())
    }

    /// Growth indicator: the largest Re s above the round-off floor (> 0 means unstable).
    fn growth(eigs: &[(f64, f64)], omega_s: f64) -> f64 {
        eigs.iter()
            .map(|&(re, im)| re - (1e-8 * re.hypot(im) + 1e3 * f64::EPSILON * omega_s))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

fn trace_point(lambda: f64, eigs: &[(f64, f64)]) -> FlutterPoint {
    let mut upper: Vec<(f64, f64)> = eigs.iter().copied().filter(|e| e.1 >= 0.0).collect();
    upper.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.total_cmp(&b.0)));
    upper.truncate(FLUTTER_TRACE_MODES);
    FlutterPoint {
        lambda,
        eigenvalues: upper,
    }
}

/// Eigenvalues versus λ on the grid `lambdas` (ascending, ≥ 0) and the critical λ.
pub fn flutter_analysis(cfg: &ModelConfig, lambdas: &[f64]) -> Result<FlutterResult, FemError> {
    if lambdas.is_empty() {
        return Err(FemError::InvalidParameter {
            name: "flutter lambdas".into(),
            value: "[]".into(),
            allowed: "a non-empty ascending list of λ ≥ 0".into(),
        });
    }
    for (i, &l) in lambdas.iter().enumerate() {
        crate::config::in_range(&format!("flutter lambdas[{i}]"), l, 0.0, f64::MAX, "")?;
        if i > 0 && l <= lambdas[i - 1] {
            return Err(FemError::InvalidParameter {
                name: format!("flutter lambdas[{i}]"),
                value: l.to_string(),
                allowed: format!("> lambdas[{}] = {} (ascending grid)", i - 1, lambdas[i - 1]),
            });
        }
    }
    let problem = FlutterProblem::new(cfg)?;
    let ws = problem.omega_s;
    let mut trace = Vec::with_capacity(lambdas.len());
    let mut bracket = None;
    let mut previous_stable = None;
    for &l in lambdas {
        let eigs = problem.eigenvalues(l)?;
        let unstable = FlutterProblem::growth(&eigs, ws) > 0.0;
        if bracket.is_none() {
            if let (Some(prev), true) = (previous_stable, unstable) {
                bracket = Some((prev, l));
            }
            previous_stable = (!unstable).then_some(l);
        }
        trace.push(trace_point(l, &eigs));
    }
    let (critical_lambda, frequency_hz) = match bracket {
        None => (None, None),
        Some((mut lo, mut hi)) => {
            for _ in 0..200 {
                if hi - lo <= 1e-10 * hi {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if FlutterProblem::growth(&problem.eigenvalues(mid)?, ws) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let eigs = problem.eigenvalues(hi)?;
            let &(_, im) = eigs
                .iter()
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .expect("a 2n×2n matrix has eigenvalues");
            (
                Some(0.5 * (lo + hi)),
                Some(im.abs() / (2.0 * std::f64::consts::PI)),
            )
        }
    };
    Ok(FlutterResult {
        critical_lambda,
        frequency_hz,
        trace,
    })
}
