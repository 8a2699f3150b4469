//! The closed loop of one plant as an affine function of the controller parameters, and the
//! derivatives of its two objectives.
//!
//! With `D₂₂` moved into the controller ([`super::controller`]) and `K̂ = [D_K C_K; B_K A_K]`,
//! $$ A_{cl} = \begin{bmatrix} A & 0\\ 0 & 0\end{bmatrix} + \hat B_2 \hat K \hat C_2,\quad
//!    B_{cl} = \begin{bmatrix} B_1\\ 0\end{bmatrix} + \hat B_2 \hat K \hat D_{21},\quad
//!    C_{cl} = [C_1\ 0] + \hat D_{12} \hat K \hat C_2,\quad
//!    D_{cl} = D_{11} + \hat D_{12} \hat K \hat D_{21}, $$
//! `B̂₂ = [B₂ 0; 0 I]`, `Ĉ₂ = [C₂ 0; 0 I]`, `D̂₁₂ = [D₁₂ 0]`, `D̂₂₁ = [D₂₁; 0]`.
//!
//! **H∞ norm.** Where the peak `σ = σ_max T(z₀)`, `z₀ = e^{jω₀ dt}`, is a simple singular
//! value with singular vectors `T v = σ u` attained at a single frequency, with
//! `M = z₀ I − A_cl`,
//! $$ dT = (\hat D_{12} + C_{cl} M^{-1} \hat B_2)\, d\hat K\, (\hat D_{21} + \hat C_2 M^{-1} B_{cl}),\qquad
//!    \frac{\partial \sigma}{\partial \hat K_{ij}} = \operatorname{Re}(\alpha_i \beta_j),$$
//! `α = uᴴ D̂₁₂ + rᴴ B̂₂` with `Mᴴ r = C_clᵀ u`, `β = D̂₂₁ v + Ĉ₂ q` with `M q = B_cl v`
//! (Boyd–Balakrishnan; the gradient HIFOO and Apkarian–Noll use). Elsewhere the norm is
//! not differentiable and this is one element of its Clarke subdifferential.
//!
//! **Continuous plants** are optimized in their own parameters (the controller `K̂` of the
//! continuous loop, as HIFOO does), not through a discretization: a Tustin plant has a
//! `D₂₂ ≠ 0`, its loop-shifted parameters `K̃ = K(I − D₂₂K)⁻¹` reach `K = ∞` at a finite
//! point, and on COMPleib HE4 the optimizer ran there (static gains of 1e6, γ = 128 against
//! HIFOO's 22.84). What is shared with the discrete case is only the *measure*: a
//! continuous loop is judged through the Cayley image `μ = (ω₀ + λ)/(ω₀ − λ)` of each pole
//! ([`Domain`]) for the peak search, which runs on the unit circle ([`super::modal`]); its
//! stability measure is `e(α/ω₀)` with `α` the spectral abscissa ([`Domain::measure`]),
//! so "stable with margin" is `measure ≤ 1 − margin` in both domains; the norm, its
//! frequency and its gradient are those of the continuous loop at `s = jω` (`ω = ∞`:
//! `D_cl`).
//!
//! **Spectral radius** (the stabilization phase). For a simple eigenvalue `λ` of `A_cl` with
//! right and left eigenvectors `A_cl x = λ x`, `wᵀ A_cl = λ wᵀ`,
//! $$ \frac{\partial |\lambda|}{\partial \hat K_{ij}} = \operatorname{Re}\Big(\frac{\bar\lambda}{|\lambda|}
//!    \frac{(w^\top \hat B_2)_i (\hat C_2 x)_j}{w^\top x}\Big). $$
//! Continuous: the largest `e(Re λ/ω₀)` instead ([`Domain::measure`]), `∂ = e'(Re λ/ω₀)/ω₀ ·
//! Re ∂λ`.
#![allow(non_snake_case)]

use super::controller::Shape;
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::{c64, Mat};
use lti::small_eigen::{NoConvergence, SmallEigen};
use lti::{hinf_norm, LtiError, SampleTime, StateSpace};
use std::cell::RefCell;

thread_local! {
    /// The eigen workspace of [`AffineLoop::spectral_radius`] (one per thread; results do
    /// not depend on its previous contents).
    static EIGEN: RefCell<SmallEigen> = RefCell::new(SmallEigen::new());
}

/// One plant's loop, ready to be closed by any `K̂` of `shape`.
#[derive(Debug, Clone)]
pub struct AffineLoop {
    a: Mat<f64>,
    b1: Mat<f64>,
    b2: Mat<f64>,
    c1: Mat<f64>,
    c2: Mat<f64>,
    d11: Mat<f64>,
    d12: Mat<f64>,
    d21: Mat<f64>,
    /// `B̂₂ = [B₂ 0; 0 I]` and `Ĉ₂ = [C₂ 0; 0 I]` (module docs), for the spectral radius's
    /// gradient.
    b2hat: Mat<f64>,
    c2hat: Mat<f64>,
    /// The closed loop's fixed states, when there are any ([`fixed_states`]).
    partition: Option<Partition>,
    shape: Shape,
    domain: Domain,
}

/// Where a loop lives, and how its poles and frequencies meet the unit circle of the
/// optimizer's measures (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// Sample time `dt`: poles and frequencies as they are.
    Discrete { dt: f64 },
    /// A continuous loop seen through `μ = (ω₀ + λ)/(ω₀ − λ)`, `θ = 2 atan(ω/ω₀)`.
    Continuous { w0: f64 },
}

impl Domain {
    /// The domain of a plant: its sample time, or the Cayley frequency of its poles.
    pub fn of(sys: &StateSpace) -> Self {
        match sys.sample_time {
            SampleTime::Discrete(dt) => Domain::Discrete { dt },
            SampleTime::Continuous => Domain::Continuous {
                w0: cayley_frequency(sys),
            },
        }
    }

    /// The sample time of the unit-circle picture (`2/ω₀` for a continuous loop: Tustin's).
    pub fn dt(&self) -> f64 {
        match *self {
            Domain::Discrete { dt } => dt,
            Domain::Continuous { w0 } => 2.0 / w0,
        }
    }

    /// The stability measure of a pole, `< 1` when stable: `|λ|` (discrete) or `e(Re λ/ω₀)`
    /// with `e(x) = exp(x)` for `x < 0` and `1 + x` above (continuous: the spectral abscissa
    /// in units of `ω₀`, HIFOO's measure, continuously differentiable and without the
    /// overflow of `exp` on a fast unstable pole; not `|μ|`, which tends to 1 for every
    /// fast pole and so made loops of large gain look marginal: 4 of 7 starts of HE4
    /// stalled at `|μ| = 1.0005`).
    pub fn measure(&self, lam: c64) -> f64 {
        match *self {
            Domain::Discrete { .. } => lam.norm(),
            Domain::Continuous { w0 } => {
                let x = lam.re / w0;
                if x < 0.0 {
                    x.exp()
                } else {
                    1.0 + x
                }
            }
        }
    }

    /// `d measure = Re(factor · dλ)` at `λ`, `m = measure(λ) > 0`.
    fn measure_factor(&self, lam: c64, m: f64) -> c64 {
        match *self {
            Domain::Discrete { .. } => lam.conj() / m,
            Domain::Continuous { w0 } => c64::new(m.min(1.0) / w0, 0.0),
        }
    }

    /// A loop frequency (rad/s, `∞` allowed when continuous) as a unit-circle frequency in
    /// `[0, π/dt]`.
    pub fn to_circle(&self, omega: f64) -> f64 {
        match *self {
            Domain::Discrete { .. } => omega,
            Domain::Continuous { w0 } => 2.0 * (omega / w0).atan() / self.dt(),
        }
    }

    /// The inverse of [`Domain::to_circle`] (`π/dt` → `∞` when continuous).
    pub fn from_circle(&self, omega: f64) -> f64 {
        match *self {
            Domain::Discrete { .. } => omega,
            Domain::Continuous { w0 } => {
                let half = 0.5 * omega * self.dt();
                if half >= 0.5 * std::f64::consts::PI {
                    f64::INFINITY
                } else {
                    w0 * half.tan()
                }
            }
        }
    }
}

/// `ω₀` of a continuous loop's Cayley picture: the geometric mean of the pole magnitudes of
/// the plant above `1e-8` of the largest (1 rad/s when there is none), so that the poles
/// land away from `μ = ±1`; moved off a real pole at `ω₀`, where the map is singular. A pole
/// at the origin to rounding (COMPleib AC11: 2.7e-19) is left out: it dragged `ω₀` to
/// 1.5e-3 rad/s, below every other pole.
pub fn cayley_frequency(sys: &StateSpace) -> f64 {
    let ev = crate::linalg::eigenvalues(&sys.a).unwrap_or_default();
    let top = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let logs: Vec<f64> = ev
        .iter()
        .map(|l| l.norm())
        .filter(|m| *m > 1e-8 * top && m.is_finite())
        .map(f64::ln)
        .collect();
    let w = if logs.is_empty() {
        1.0
    } else {
        (logs.iter().sum::<f64>() / logs.len() as f64).exp()
    };
    if ev.iter().any(|l| (*l - c64::new(w, 0.0)).norm() < 1e-6 * w) {
        w * 1.37
    } else {
        w
    }
}

/// The closed-loop matrices `(A_cl, B_cl, C_cl, D_cl)`.
pub struct ClosedLoop {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
}

/// The states of a closed loop split into those the controller moves and the fixed ones
/// ([`super::modal`]'s docs, "Fixed modes"), in the loop's numbering.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Partition {
    pub moving: Vec<usize>,
    pub fixed: Vec<usize>,
}

/// `‖T_zw‖∞` and where it peaks.
#[derive(Debug, Clone, Copy)]
pub struct Peak {
    pub value: f64,
    pub omega: f64,
}

impl AffineLoop {
    /// The loop of `plant` without its `D₂₂` (see the module docs).
    pub fn new(plant: &GeneralizedPlant, shape: Shape) -> Self {
        let b = plant.blocks();
        let (n, k) = (b.a.nrows(), shape.order);
        let (nu, ny) = (shape.ncon, shape.nmeas);
        let b2hat = Mat::<f64>::from_fn(n + k, nu + k, |i, j| match (i < n, j < nu) {
            (true, true) => b.b2[(i, j)],
            (false, false) if i - n == j - nu => 1.0,
            _ => 0.0,
        });
        let c2hat = Mat::<f64>::from_fn(ny + k, n + k, |i, j| match (i < ny, j < n) {
            (true, true) => b.c2[(i, j)],
            (false, false) if i - ny == j - n => 1.0,
            _ => 0.0,
        });
        let fixed = fixed_states(&b.a, &b.c2);
        let partition = (!fixed.is_empty()).then(|| Partition {
            moving: (0..n + k).filter(|i| !fixed.contains(i)).collect(),
            fixed,
        });
        Self {
            partition,
            a: b.a,
            b1: b.b1,
            b2: b.b2,
            c1: b.c1,
            c2: b.c2,
            d11: b.d11,
            d12: b.d12,
            d21: b.d21,
            b2hat,
            c2hat,
            shape,
            domain: Domain::of(&plant.sys),
        }
    }

    /// The factors through which `K̂` enters the loop (module docs): `B̂₂`, `Ĉ₂`, and `D₁₂`,
    /// `D₂₁` of `D̂₁₂ = [D₁₂ 0]`, `D̂₂₁ = [D₂₁; 0]` ([`super::h2_cost`]'s gradient).
    pub fn factors(&self) -> (&Mat<f64>, &Mat<f64>, &Mat<f64>, &Mat<f64>) {
        (&self.b2hat, &self.c2hat, &self.d12, &self.d21)
    }

    /// The closed loop's fixed states, if any: [`super::modal`] deflates them.
    pub fn partition(&self) -> Option<&Partition> {
        self.partition.as_ref()
    }

    /// The loop's time domain and its unit-circle picture.
    pub fn domain(&self) -> Domain {
        self.domain
    }

    /// The plant's sample time.
    pub fn sample_time(&self) -> SampleTime {
        match self.domain {
            Domain::Discrete { dt } => SampleTime::Discrete(dt),
            Domain::Continuous { .. } => SampleTime::Continuous,
        }
    }

    /// The largest [`Domain::measure`] over the eigenvalues of `a` (the spectral radius of
    /// a discrete loop); `None` when the eigenvalues fail.
    pub fn radius(&self, a: &Mat<f64>) -> Option<f64> {
        let ev = crate::linalg::eigenvalues(a)?;
        ev.iter()
            .map(|l| self.domain.measure(*l))
            .try_fold(0.0f64, |acc, r| (!r.is_nan()).then_some(acc.max(r)))
    }

    /// The closed loop for `K̂` (the block formulas of the module docs, as plain loops:
    /// it runs for every plant at every evaluation, and faer's products of these small
    /// blocks each allocate).
    pub fn close(&self, kh: &Mat<f64>) -> ClosedLoop {
        let (n, k) = (self.a.nrows(), self.shape.order);
        let (nu, ny) = (self.shape.ncon, self.shape.nmeas);
        let (nw, nz) = (self.b1.ncols(), self.c1.nrows());
        // K̂ = [D_K C_K; B_K A_K]: rows 0..nu then nu..nu+k, columns 0..ny then ny..ny+k
        let kk = |i: usize, j: usize| kh[(i, j)];
        // B₂ D_K (n × ny) and D₁₂ D_K (nz × ny)
        let b2dk = Mat::<f64>::from_fn(n, ny, |i, j| {
            (0..nu).map(|l| self.b2[(i, l)] * kk(l, j)).sum()
        });
        let d12dk = Mat::<f64>::from_fn(nz, ny, |i, j| {
            (0..nu).map(|l| self.d12[(i, l)] * kk(l, j)).sum()
        });
        let a = Mat::<f64>::from_fn(n + k, n + k, |i, j| match (i < n, j < n) {
            // A + B₂ D_K C₂
            (true, true) => {
                self.a[(i, j)] + (0..ny).map(|l| b2dk[(i, l)] * self.c2[(l, j)]).sum::<f64>()
            }
            // B₂ C_K
            (true, false) => (0..nu).map(|l| self.b2[(i, l)] * kk(l, ny + j - n)).sum(),
            // B_K C₂
            (false, true) => (0..ny).map(|l| kk(nu + i - n, l) * self.c2[(l, j)]).sum(),
            // A_K
            (false, false) => kk(nu + i - n, ny + j - n),
        });
        let b = Mat::<f64>::from_fn(n + k, nw, |i, j| {
            if i < n {
                self.b1[(i, j)]
                    + (0..ny)
                        .map(|l| b2dk[(i, l)] * self.d21[(l, j)])
                        .sum::<f64>()
            } else {
                (0..ny).map(|l| kk(nu + i - n, l) * self.d21[(l, j)]).sum()
            }
        });
        let c = Mat::<f64>::from_fn(nz, n + k, |i, j| {
            if j < n {
                self.c1[(i, j)]
                    + (0..ny)
                        .map(|l| d12dk[(i, l)] * self.c2[(l, j)])
                        .sum::<f64>()
            } else {
                (0..nu).map(|l| self.d12[(i, l)] * kk(l, ny + j - n)).sum()
            }
        });
        let d = Mat::<f64>::from_fn(nz, nw, |i, j| {
            self.d11[(i, j)]
                + (0..ny)
                    .map(|l| d12dk[(i, l)] * self.d21[(l, j)])
                    .sum::<f64>()
        });
        ClosedLoop { a, b, c, d }
    }

    /// `‖T_zw‖∞` to relative accuracy `rel_tol` (lti's level-set algorithm), `None` when the
    /// closed loop is not stable.
    pub fn hinf(&self, cl: &ClosedLoop, rel_tol: f64) -> Result<Option<Peak>, HinfError> {
        let sys = StateSpace::new(
            cl.a.clone(),
            cl.b.clone(),
            cl.c.clone(),
            cl.d.clone(),
            self.sample_time(),
        )?;
        match hinf_norm(&sys, rel_tol) {
            Ok(h) => Ok(Some(Peak {
                value: h.value,
                omega: h.peak_frequency,
            })),
            Err(LtiError::Unstable { .. }) => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// `T(z₀) = D_cl + C_cl M⁻¹ B_cl` at `ω` by a dense solve: `(LU of M, M⁻¹ B_cl, T)`.
    #[allow(clippy::type_complexity)]
    fn response(
        &self,
        cl: &ClosedLoop,
        omega: f64,
    ) -> Result<(lti::decompositions::Lu<c64>, Mat<c64>, Mat<c64>), HinfError> {
        let nk = cl.a.nrows();
        let z = match self.domain {
            Domain::Discrete { dt } => c64::from_polar(1.0, omega * dt),
            Domain::Continuous { .. } => c64::new(0.0, omega),
        };
        let m = Mat::<c64>::from_fn(nk, nk, |i, j| {
            let v = c64::new(-cl.a[(i, j)], 0.0);
            if i == j {
                v + z
            } else {
                v
            }
        });
        let lu = lti::decompositions::lu_c64(m.as_ref());
        let bc = Mat::<c64>::from_fn(nk, cl.b.ncols(), |i, j| c64::new(cl.b[(i, j)], 0.0));
        let x = lti::decompositions::lu_solve_c64(&lu, bc.as_ref());
        let t = Mat::<c64>::from_fn(cl.c.nrows(), cl.b.ncols(), |i, j| {
            let mut s = c64::new(cl.d[(i, j)], 0.0);
            for l in 0..nk {
                s += x[(l, j)] * cl.c[(i, l)];
            }
            s
        });
        if !t.is_all_finite() {
            return Err(HinfError::EigenFailure);
        }
        Ok((lu, x, t))
    }

    /// `σ_max T(e^{jω dt})` (continuous: `T(jω)`, `D_cl` at `ω = ∞`) by a dense solve (no
    /// gradient).
    pub fn sigma(&self, cl: &ClosedLoop, omega: f64) -> Result<f64, HinfError> {
        if omega.is_infinite() {
            let d = Mat::<c64>::from_fn(cl.d.nrows(), cl.d.ncols(), |i, j| {
                c64::new(cl.d[(i, j)], 0.0)
            });
            return largest_singular_value(&d);
        }
        let (_, _, t) = self.response(cl, omega)?;
        largest_singular_value(&t)
    }

    /// [`AffineLoop::peak_gradient`] at `ω = ∞` of a continuous loop: `T = D_cl`, so only
    /// `D_K` moves it, `∂σ/∂D_K = Re((uᴴ D₁₂)ᵀ (D₂₁ v)ᵀ)`.
    fn peak_gradient_at_infinity(&self, cl: &ClosedLoop) -> Result<(f64, Vec<f64>), HinfError> {
        let (nu, ny, k) = (self.shape.ncon, self.shape.nmeas, self.shape.order);
        let d = Mat::<c64>::from_fn(cl.d.nrows(), cl.d.ncols(), |i, j| {
            c64::new(cl.d[(i, j)], 0.0)
        });
        let svd = lti::decompositions::svd_c64(d.as_ref()).map_err(|_| HinfError::EigenFailure)?;
        let sigma = svd.S().column_vector()[0].re;
        let (u, v) = (svd.U().col(0).to_owned(), svd.V().col(0).to_owned());
        let alpha: Vec<c64> = (0..nu + k)
            .map(|i| match i < nu {
                true => (0..u.nrows()).map(|l| u[l].conj() * self.d12[(l, i)]).sum(),
                false => c64::new(0.0, 0.0),
            })
            .collect();
        let beta: Vec<c64> = (0..ny + k)
            .map(|j| match j < ny {
                true => (0..v.nrows()).map(|l| v[l] * self.d21[(j, l)]).sum(),
                false => c64::new(0.0, 0.0),
            })
            .collect();
        Ok((sigma, outer_re(&alpha, &beta)))
    }

    /// `σ = σ_max T(e^{jω dt})` by a dense solve and `∂σ/∂K̂` (row-major, module docs): at
    /// the peak frequency, the norm and its gradient.
    pub fn peak_gradient(&self, cl: &ClosedLoop, omega: f64) -> Result<(f64, Vec<f64>), HinfError> {
        if omega.is_infinite() {
            return self.peak_gradient_at_infinity(cl);
        }
        let nk = cl.a.nrows();
        let (n, k) = (self.a.nrows(), self.shape.order);
        let (nu, ny) = (self.shape.ncon, self.shape.nmeas);
        let (lu, x, t) = self.response(cl, omega)?;
        let svd = lti::decompositions::svd_c64(t.as_ref()).map_err(|_| HinfError::EigenFailure)?;
        let sigma = svd.S().column_vector()[0].re;
        let (u, v) = (svd.U().col(0).to_owned(), svd.V().col(0).to_owned());
        // q = M⁻¹ B_cl v = X v;  r = M⁻ᴴ C_clᵀ u
        let q: Vec<c64> = (0..nk)
            .map(|i| (0..v.nrows()).map(|j| x[(i, j)] * v[j]).sum())
            .collect();
        let ctu = Mat::<c64>::from_fn(nk, 1, |i, _| {
            (0..u.nrows()).map(|l| u[l] * cl.c[(l, i)]).sum()
        });
        let r = lti::decompositions::lu_solve_adjoint_c64(&lu, ctu.as_ref());
        let alpha: Vec<c64> = (0..nu + k)
            .map(|i| {
                if i < nu {
                    let a: c64 = (0..u.nrows()).map(|l| u[l].conj() * self.d12[(l, i)]).sum();
                    let b: c64 = (0..n).map(|s| r[(s, 0)].conj() * self.b2[(s, i)]).sum();
                    a + b
                } else {
                    r[(n + i - nu, 0)].conj()
                }
            })
            .collect();
        let beta: Vec<c64> = (0..ny + k)
            .map(|j| {
                if j < ny {
                    let a: c64 = (0..v.nrows()).map(|l| v[l] * self.d21[(j, l)]).sum();
                    let b: c64 = (0..n).map(|s| q[s] * self.c2[(j, s)]).sum();
                    a + b
                } else {
                    q[n + j - ny]
                }
            })
            .collect();
        Ok((sigma, outer_re(&alpha, &beta)))
    }

    /// Spectral radius of `A_cl` and its gradient (module docs).
    pub fn spectral_radius(&self, cl: &ClosedLoop) -> Result<(f64, Vec<f64>), HinfError> {
        let nk = cl.a.nrows();
        if !cl.a.is_all_finite() {
            return Ok((f64::INFINITY, vec![0.0; self.shape.len()]));
        }
        if nk == 0 {
            return Ok((0.0, vec![0.0; self.shape.len()]));
        }
        // one modal decomposition of (A_cl, B̂₂, Ĉ₂) in the thread's reused workspace
        // (small_eigen): a row of V⁻¹ is the left eigenvector scaled to wᵀx = 1, so
        // (wᵀB̂₂)/(wᵀx) is a row of V⁻¹B̂₂ and Ĉ₂x a column of Ĉ₂V — no n × n eigenvector
        // matrix and no second (left) decomposition
        let (lam, alpha, beta) = EIGEN
            .with_borrow_mut(|e| {
                e.compute_modal(cl.a.as_ref(), self.b2hat.as_ref(), self.c2hat.as_ref())?;
                let (mut imax, mut rmax) = (0, -1.0);
                for i in 0..nk {
                    let m = self.domain.measure(e.eigenvalue_c(i));
                    // ties keep the first (deterministic); a conjugate pair gives the same |λ|
                    // and the first of a pair is the one with im > 0 (small_eigen's storage)
                    if m > rmax {
                        (imax, rmax) = (i, m);
                    }
                }
                let alpha: Vec<c64> = (0..self.b2hat.ncols()).map(|i| e.wb_c(imax, i)).collect();
                let beta: Vec<c64> = (0..self.c2hat.nrows()).map(|j| e.cv_c(j, imax)).collect();
                Ok((e.eigenvalue_c(imax), alpha, beta))
            })
            .map_err(|_: NoConvergence| HinfError::EigenFailure)?;
        let rmax = self.domain.measure(lam);
        if rmax == 0.0 {
            return Ok((0.0, vec![0.0; self.shape.len()]));
        }
        let scale = self.domain.measure_factor(lam, rmax);
        let alpha: Vec<c64> = alpha.iter().map(|a| a * scale).collect();
        let g = outer_re(&alpha, &beta);
        if g.iter().all(|v| v.is_finite()) {
            Ok((rmax, g))
        } else {
            // a defective eigenvalue (wᵀx = 0): no gradient; BFGS treats the point as a kink
            Ok((rmax, vec![0.0; self.shape.len()]))
        }
    }
}

/// The largest set `F` of plant states that neither the measurement nor a state outside `F`
/// sees (`C₂[:, F] = 0`, `A[i, F] = 0` for `i ∉ F`; exact zeros, as an interconnection
/// builds them — a weight on the performance output is the usual case). No controller moves
/// their modes: the closed loop's columns `F` are `[0; A_FF]` for every `K̂`, since `Ĉ₂` is
/// zero there. Found by removing, until none is left, every candidate seen by a non-member.
fn fixed_states(a: &Mat<f64>, c2: &Mat<f64>) -> Vec<usize> {
    let n = a.nrows();
    let mut member: Vec<bool> = (0..n)
        .map(|j| (0..c2.nrows()).all(|l| c2[(l, j)] == 0.0))
        .collect();
    loop {
        let mut changed = false;
        for j in 0..n {
            if member[j] && (0..n).any(|i| !member[i] && a[(i, j)] != 0.0) {
                member[j] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    (0..n).filter(|&j| member[j]).collect()
}

/// `σ_max` of a small complex matrix (the Euclidean norm when it is a row or a column).
fn largest_singular_value(t: &Mat<c64>) -> Result<f64, HinfError> {
    if t.nrows() == 1 || t.ncols() == 1 {
        let mut s = 0.0;
        for j in 0..t.ncols() {
            for i in 0..t.nrows() {
                s += t[(i, j)].norm_sqr();
            }
        }
        return Ok(s.sqrt());
    }
    lti::decompositions::singular_values_c64(t.as_ref())
        .ok()
        .and_then(|s| s.first().copied())
        .ok_or(HinfError::EigenFailure)
}

/// `Re(α_i β_j)`, row-major.
fn outer_re(alpha: &[c64], beta: &[c64]) -> Vec<f64> {
    let mut g = Vec::with_capacity(alpha.len() * beta.len());
    for a in alpha {
        for b in beta {
            g.push((a * b).re);
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixed_order::controller::Shape;
    use lti::TransferFunction;

    fn plant() -> GeneralizedPlant {
        let t = SampleTime::Discrete(0.05);
        let g = TransferFunction::siso(vec![0.3, 0.1], vec![1.0, -1.5, 0.8], t)
            .unwrap()
            .to_ss()
            .unwrap();
        let wy = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 2.0), t).unwrap();
        let wu = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 0.5), t).unwrap();
        crate::weighted(&g, &wy, &wu).unwrap()
    }

    // Reference: lti's general lower LFT (`GeneralizedPlant::close_loop`) — the affine
    // closed loop must have the same frequency response (1e-12 relative).
    #[test]
    fn affine_loop_matches_the_lft() {
        let p = plant();
        let s = Shape {
            order: 2,
            nmeas: 1,
            ncon: 1,
        };
        let x = [0.1, 0.2, -0.3, 0.4, 0.3, 0.1, -0.2, -0.1, 0.5];
        let k = s.controller(&x, p.sys.sample_time).unwrap();
        let lp = AffineLoop::new(&p, s);
        let cl = lp.close(&s.khat(&x));
        let sys = StateSpace::new(cl.a, cl.b, cl.c, cl.d, p.sys.sample_time).unwrap();
        let reference = p.close_loop(&k).unwrap();
        for w in [0.0, 3.0, 20.0, 60.0] {
            let (g1, g2) = (
                sys.eval(sys.frequency_point(w)).unwrap(),
                reference.eval(reference.frequency_point(w)).unwrap(),
            );
            for i in 0..g1.nrows() {
                for j in 0..g1.ncols() {
                    assert!((g1[(i, j)] - g2[(i, j)]).norm() <= 1e-12 * (1.0 + g2[(i, j)].norm()));
                }
            }
        }
    }

    // Reference: central finite differences of the same functions. Step 1e-6 on O(1)
    // parameters: truncation ~1e-12·f''', rounding ~1e-16/1e-6 ≈ 1e-10, so 1e-6 relative
    // agreement (of the gradient's norm) is a strict test of the formulas.
    #[test]
    fn gradients_match_finite_differences() {
        let p = plant();
        let s = Shape {
            order: 1,
            nmeas: 1,
            ncon: 1,
        };
        let x = [-0.4, 0.3, 0.5, 0.2];
        let lp = AffineLoop::new(&p, s);
        let hinf = |x: &[f64]| {
            let cl = lp.close(&s.khat(x));
            let pk = lp.hinf(&cl, 1e-13).unwrap().unwrap();
            (pk, cl)
        };
        let (pk, cl) = hinf(&x);
        let (s0, g) = lp.peak_gradient(&cl, pk.omega).unwrap();
        // the dense value at the peak is the norm (1e-12: both are the same σ_max)
        assert!(
            (s0 - pk.value).abs() <= 1e-12 * pk.value,
            "{s0} vs {}",
            pk.value
        );
        let h = 1e-6;
        let gnorm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        for i in 0..x.len() {
            let (mut xp, mut xm) = (x, x);
            xp[i] += h;
            xm[i] -= h;
            let fd = (hinf(&xp).0.value - hinf(&xm).0.value) / (2.0 * h);
            assert!(
                (fd - g[i]).abs() <= 1e-6 * gnorm,
                "H∞ {i}: {fd} vs {}",
                g[i]
            );
        }
        // the spectral radius where the largest |λ| is a complex pair (the plant's
        // resonance, at `x`) and where it is real (a slow controller pole, weakly coupled):
        // the two branches of the modal formula
        let rho = |x: &[f64]| lp.spectral_radius(&lp.close(&s.khat(x))).unwrap().0;
        for (x, complex) in [(x, true), ([-0.05, 0.05, 0.05, 0.97], false)] {
            let cl = lp.close(&s.khat(&x));
            let poles = StateSpace::new(
                cl.a.clone(),
                cl.b.clone(),
                cl.c.clone(),
                cl.d.clone(),
                p.sys.sample_time,
            )
            .unwrap()
            .poles()
            .unwrap();
            let top = poles
                .iter()
                .copied()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                .unwrap();
            assert_eq!(top.im.abs() > 1e-9, complex, "dominant pole {top}");
            let (r0, gr) = lp.spectral_radius(&cl).unwrap();
            assert!((r0 - top.norm()).abs() <= 1e-12, "{r0} vs {}", top.norm());
            let rnorm = gr.iter().map(|v| v * v).sum::<f64>().sqrt();
            for i in 0..x.len() {
                let (mut xp, mut xm) = (x, x);
                xp[i] += h;
                xm[i] -= h;
                let fd = (rho(&xp) - rho(&xm)) / (2.0 * h);
                assert!(
                    (fd - gr[i]).abs() <= 1e-6 * rnorm,
                    "ρ {i} (complex: {complex}): {fd} vs {}",
                    gr[i]
                );
            }
        }
    }
}
