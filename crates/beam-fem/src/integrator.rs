//! Chung–Hulbert generalized-α time integration with full Newton iteration.
//!
//! For $M\ddot u + C\dot u + F(u, \dot u) = f$ the method (J. Chung, G. M. Hulbert, J. Appl.
//! Mech. 60:371–375, 1993) enforces balance at intermediate points,
//!
//! $$M a_{n+1-\alpha_m} + C v_{n+1-\alpha_f} + F(u_{n+1-\alpha_f}, v_{n+1-\alpha_f})
//!   = f(t_{n+1-\alpha_f}),\qquad x_{n+1-\alpha} = (1-\alpha) x_{n+1} + \alpha x_n,$$
//!
//! with the Newmark relations
//! $u_{n+1} = u_n + \Delta t\, v_n + \Delta t^2[(\tfrac12-\beta) a_n + \beta a_{n+1}]$,
//! $v_{n+1} = v_n + \Delta t[(1-\gamma) a_n + \gamma a_{n+1}]$ and the parameters
//!
//! $$\alpha_m = \frac{2\rho_\infty - 1}{\rho_\infty + 1},\quad
//!   \alpha_f = \frac{\rho_\infty}{\rho_\infty + 1},\quad
//!   \beta = \tfrac14(1 - \alpha_m + \alpha_f)^2,\quad \gamma = \tfrac12 - \alpha_m + \alpha_f,$$
//!
//! which give second-order accuracy and spectral radius $\rho_\infty$ as $\omega\Delta t \to
//! \infty$. (Some codes write the balance with $x_{n+\alpha}$ and $\alpha \mapsto 1-\alpha$; this
//! is the original paper's convention: $\rho_\infty = 1$ gives $\alpha_m = \alpha_f = \tfrac12$,
//! the trapezoidal rule.)
//!
//! The Newton variable is $a_{n+1}$; written for $u_{n+1}$ the tangent is
//!
//! $$\frac{1-\alpha_m}{\beta\Delta t^2} M + \frac{(1-\alpha_f)\gamma}{\beta\Delta t}(C +
//!   \partial_v F) + (1-\alpha_f)\,\partial_u F .$$
//!
//! **Modified Newton** (opt-in, [`AlphaIntegrator::with_modified_newton`]). The factorized
//! tangent is reused across corrections and steps (the step size, hence the coefficients,
//! is fixed) while it contracts the residual by at least [`MAX_CONTRACTION`] per correction;
//! after a correction that contracts less it is refactorized at the current iterate. A step
//! that fails with a reused tangent is retried from its predictor with full Newton, so the
//! method fails only where full Newton does. The converged state satisfies the same residual
//! test, so it differs from the full-Newton iterate by less than the tolerance; on a flutter
//! transient that difference is amplified (8e-11 of the peak after 6000 steps, 2e-8 after
//! 200 000; `examples/newton_reuse.rs`), and `aeroctl reproduce`'s robust study turns it into
//! a different winning start, so it is not the default.
//!
//! Convergence is tested on the scaled residual $\|r\|_\infty / \max(\|M a + C v\|_\infty,
//! \|F\|_\infty, \|f\|_\infty, \bar F)$, where $\bar F$ is the running average of that force
//! scale over the last [`FORCE_AVERAGE_STEPS`] steps; a residual at its floating-point floor
//! ([`ROUNDOFF_ALLOWANCE`]) also counts as converged.

use crate::FemError;
use serde::Serialize;

/// Coefficients of the Newton tangent `mass · M + damping · (C + ∂F/∂v) + stiffness · ∂F/∂u`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TangentCoefficients {
    pub mass: f64,
    pub damping: f64,
    pub stiffness: f64,
}

/// Magnitudes returned by [`SecondOrderSystem::residual`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResidualScale {
    /// `max(‖M a‖∞, ‖C v‖∞, ‖F‖∞, ‖f‖∞)`: the size of the balanced forces.
    pub force: f64,
    /// `maxᵢ Σⱼ |Aᵢⱼ xⱼ|` over the products forming the residual: its floating-point error is
    /// about ε times this, which bounds the attainable residual (for a fine mesh `K u` is a
    /// fourth difference, far smaller than its terms).
    pub roundoff: f64,
}

/// Residuals below `ROUNDOFF_ALLOWANCE · ε · roundoff` count as converged: they are at the
/// floating-point floor of their evaluation (measured floor ≈ 1.6 ε · roundoff on a
/// 200-element beam).
pub const ROUNDOFF_ALLOWANCE: f64 = 32.0;

/// A reused (possibly stale) tangent is kept while each correction it makes reduces the scaled
/// residual at least this much (`r_{k+1} ≤ MAX_CONTRACTION · r_k`); otherwise the next
/// correction refactorizes. On the sampled-data simulations (20 elements, Δt = 50 µs, full
/// piston theory, stretching) the predictor residual is ~1e-1 and a fresh tangent brings it
/// to ~1e-7 in one correction; the previous step's tangent gives ~1e-5 (the stiffening and
/// piston terms move that much per step). Two corrections reach the tolerance 1e-10 only if
/// the first contracts by ~1e-5 or better, so a weaker tangent is refreshed at once.
/// Measured (`examples/newton_reuse.rs`, λ = 600 flutter workload, 200 000 steps): 2.000
/// corrections and 0.98 factorizations per step (full Newton: 2.000 and 2.000); a limit of
/// 1e-3 kept stale tangents for many steps and needed 2.97 corrections per step, more CPU
/// than full Newton.
pub const MAX_CONTRACTION: f64 = 1e-5;

/// A second-order system $M\ddot u + C\dot u + F(u,\dot u) = f$ that [`AlphaIntegrator`] can
/// advance. The external load is the system's business (held constant by the sampled-data
/// simulator).
pub trait SecondOrderSystem {
    /// Number of unknowns.
    fn ndof(&self) -> usize;
    /// `r = M a + C v + F(u, v) − f`; returns the force and round-off scales.
    fn residual(
        &mut self,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        r: &mut [f64],
    ) -> Result<ResidualScale, FemError>;
    /// Factor the tangent at the `(u, v)` of the most recent [`Self::residual`] call
    /// (implementations may reuse values computed there).
    fn factor_tangent(&mut self, coefficients: TangentCoefficients) -> Result<(), FemError>;
    /// Overwrite `rhs` with the tangent's inverse applied to it.
    fn solve_tangent(&mut self, rhs: &mut [f64]);
    /// [`Self::factor_tangent`] then [`Self::solve_tangent`] (what a Newton correction does);
    /// implementations may fuse the two, e.g. solve for several right-hand sides at once.
    fn factor_and_solve_tangent(
        &mut self,
        coefficients: TangentCoefficients,
        rhs: &mut [f64],
    ) -> Result<(), FemError> {
        self.factor_tangent(coefficients)?;
        self.solve_tangent(rhs);
        Ok(())
    }
    /// Overwrite `rhs` with `M⁻¹ rhs`.
    fn solve_mass(&mut self, rhs: &mut [f64]);
    /// True when the system holds a factorized tangent for `coefficients` (from an earlier
    /// [`Self::factor_tangent`], possibly at another state) that [`Self::solve_tangent`] can
    /// apply: [`AlphaIntegrator`] then reuses it (modified Newton). The default, `false`,
    /// gives full Newton (a factorization per correction).
    fn holds_tangent(&self, coefficients: TangentCoefficients) -> bool {
        let _ = coefficients;
        false
    }
}

/// The generalized-α parameters for a given spectral radius ρ∞.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GeneralizedAlpha {
    pub rho_inf: f64,
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl GeneralizedAlpha {
    /// Chung–Hulbert parameters; ρ∞ ∈ [0, 1].
    pub fn new(rho_inf: f64) -> Result<Self, FemError> {
        crate::config::in_range("integrator.rho_inf", rho_inf, 0.0, 1.0, "")?;
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        let gamma = 0.5 - alpha_m + alpha_f;
        Ok(Self {
            rho_inf,
            alpha_m,
            alpha_f,
            beta,
            gamma,
        })
    }

    /// Tangent coefficients for step size `dt`.
    pub fn tangent(&self, dt: f64) -> TangentCoefficients {
        TangentCoefficients {
            mass: (1.0 - self.alpha_m) / (self.beta * dt * dt),
            damping: (1.0 - self.alpha_f) * self.gamma / (self.beta * dt),
            stiffness: 1.0 - self.alpha_f,
        }
    }
}

/// State `(u, v, a)` of a generalized-α integration plus its preallocated work vectors.
#[derive(Debug, Clone)]
pub struct AlphaIntegrator {
    params: GeneralizedAlpha,
    tol: f64,
    max_iter: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    u1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    uf: Vec<f64>,
    vf: Vec<f64>,
    am: Vec<f64>,
    r: Vec<f64>,
    residuals: Vec<f64>,
    /// Running average of the force scale over recent steps (see [`FORCE_AVERAGE_STEPS`]).
    force_average: f64,
    steps: usize,
    newton_iterations: usize,
    factorizations: usize,
    /// Modified Newton (module docs) when the system can hold a tangent.
    modified: bool,
}

/// Window (in steps) of the running force average that floors the residual scale. The
/// instantaneous scale `max(‖M a‖, ‖C v‖, ‖F‖, ‖f‖)` of an undamped oscillator vanishes at each
/// zero crossing, where a purely relative test would demand an impossible residual; flooring it
/// with a time-averaged force (as Abaqus does) keeps the test relative to the motion's size.
pub const FORCE_AVERAGE_STEPS: usize = 100;

impl AlphaIntegrator {
    /// At rest (`u = v = a = 0`) with `n` unknowns; Newton tolerance `tol` on the scaled
    /// residual and at most `max_iter` corrections per step.
    pub fn new(params: GeneralizedAlpha, tol: f64, max_iter: usize, n: usize) -> Self {
        let z = vec![0.0; n];
        Self {
            params,
            tol,
            max_iter,
            u: z.clone(),
            v: z.clone(),
            a: z.clone(),
            u1: z.clone(),
            v1: z.clone(),
            a1: z.clone(),
            uf: z.clone(),
            vf: z.clone(),
            am: z.clone(),
            r: z,
            // Room for a typical step's iterations; a step that needs more grows the history,
            // so a huge `newton_max_iter` never turns into a huge allocation up front.
            residuals: Vec::with_capacity(max_iter.saturating_add(1).min(64)),
            force_average: 0.0,
            steps: 0,
            newton_iterations: 0,
            factorizations: 0,
            modified: false,
        }
    }

    /// Modified Newton (`true`: reuse the factorized tangent, module docs) or full Newton
    /// (`false`, the default of [`Self::new`]: a factorization per correction).
    pub fn with_modified_newton(mut self, modified: bool) -> Self {
        self.modified = modified;
        self
    }

    pub fn parameters(&self) -> &GeneralizedAlpha {
        &self.params
    }

    /// Set `(u, v)` and the consistent acceleration `a = M⁻¹(f − C v − F(u, v))`.
    pub fn set_state<S: SecondOrderSystem>(
        &mut self,
        system: &mut S,
        u: &[f64],
        v: &[f64],
    ) -> Result<(), FemError> {
        self.u.copy_from_slice(u);
        self.v.copy_from_slice(v);
        self.a.iter_mut().for_each(|x| *x = 0.0);
        system.residual(&self.u, &self.v, &self.a, &mut self.r)?;
        for (ai, ri) in self.a.iter_mut().zip(&self.r) {
            *ai = -ri;
        }
        system.solve_mass(&mut self.a);
        self.steps = 0;
        self.newton_iterations = 0;
        self.factorizations = 0;
        self.residuals.clear();
        self.force_average = 0.0;
        Ok(())
    }

    /// Set `(u, v, a)` verbatim (e.g. to build the amplification matrix of the method).
    #[track_caller]
    pub fn set_raw_state(&mut self, u: &[f64], v: &[f64], a: &[f64]) {
        self.u.copy_from_slice(u);
        self.v.copy_from_slice(v);
        self.a.copy_from_slice(a);
        self.residuals.clear();
    }

    pub fn displacement(&self) -> &[f64] {
        &self.u
    }
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }
    pub fn acceleration(&self) -> &[f64] {
        &self.a
    }
    /// Steps taken since the last [`Self::set_state`].
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// Newton corrections (tangent solves) since the last [`Self::set_state`].
    pub fn newton_iterations(&self) -> usize {
        self.newton_iterations
    }
    /// Tangent factorizations since the last [`Self::set_state`] (at most one per Newton
    /// correction; fewer when a factorized tangent is reused).
    pub fn tangent_factorizations(&self) -> usize {
        self.factorizations
    }
    /// Scaled residuals of the last step: at the predictor, then after each Newton correction.
    pub fn newton_residuals(&self) -> &[f64] {
        &self.residuals
    }

    /// Newmark update of `(u₁, v₁)` from the current iterate `a₁`, then the α-point values.
    ///
    /// The acceleration is the primary Newton variable: recovering it from the displacement,
    /// `a₁ = (u₁ − uₙ − Δt vₙ)/(βΔt²) − …`, amplifies the round-off of `u₁ − uₙ` by `1/(βΔt²)`
    /// and floors the attainable relative residual near `ε/(ωΔt)²`; the other way round
    /// `u₁ = uₙ + Δt vₙ + Δt²(…)` adds small increments to `uₙ` and loses nothing.
    fn update_from_acceleration(&mut self, dt: f64) {
        let GeneralizedAlpha {
            alpha_m,
            alpha_f,
            beta,
            gamma,
            ..
        } = self.params;
        let dt2 = dt * dt;
        for i in 0..self.u.len() {
            let (u, v, a, a1) = (self.u[i], self.v[i], self.a[i], self.a1[i]);
            let u1 = u + dt * v + dt2 * ((0.5 - beta) * a + beta * a1);
            let v1 = v + dt * ((1.0 - gamma) * a + gamma * a1);
            self.u1[i] = u1;
            self.v1[i] = v1;
            self.uf[i] = (1.0 - alpha_f) * u1 + alpha_f * u;
            self.vf[i] = (1.0 - alpha_f) * v1 + alpha_f * v;
            self.am[i] = (1.0 - alpha_m) * a1 + alpha_m * a;
        }
    }

    /// `(‖r‖∞ / max(force scale, force average), force scale, at round-off floor)`.
    fn scaled_residual<S: SecondOrderSystem>(
        &mut self,
        system: &mut S,
    ) -> Result<(f64, f64, bool), FemError> {
        let scale = system.residual(&self.uf, &self.vf, &self.am, &mut self.r)?;
        let mut rmax = 0.0_f64;
        let mut finite = scale.force.is_finite();
        for x in &self.r {
            finite &= x.is_finite();
            rmax = rmax.max(x.abs());
        }
        if !finite {
            // A NaN or ∞ anywhere must fail the step, not pass a comparison silently.
            return Ok((f64::NAN, scale.force, false));
        }
        let reference = scale.force.max(self.force_average);
        let floor = rmax <= ROUNDOFF_ALLOWANCE * f64::EPSILON * scale.roundoff;
        Ok((
            if rmax == 0.0 { 0.0 } else { rmax / reference },
            scale.force,
            floor,
        ))
    }

    /// Advance one step `dt` from time `time` (used in error reports). On failure the state is
    /// left at the start of the step.
    pub fn step<S: SecondOrderSystem>(
        &mut self,
        system: &mut S,
        dt: f64,
        time: f64,
    ) -> Result<(), FemError> {
        let scale = match self.newton(system, dt, time, self.modified) {
            // A reused tangent may be too far from the current one (e.g. a sudden load):
            // retry with full Newton, which fails only where the method did before.
            Err(FemError::NewtonDiverged { .. })
                if system.holds_tangent(self.params.tangent(dt)) =>
            {
                self.newton(system, dt, time, false)?
            }
            r => r?,
        };
        let window = (self.steps + 1).min(FORCE_AVERAGE_STEPS) as f64;
        self.force_average += (scale - self.force_average) / window;
        std::mem::swap(&mut self.u, &mut self.u1);
        std::mem::swap(&mut self.v, &mut self.v1);
        std::mem::swap(&mut self.a, &mut self.a1);
        self.steps += 1;
        Ok(())
    }

    /// The Newton iteration of one step from the constant-acceleration predictor, into
    /// `(u₁, v₁, a₁)`; `reuse`: modified Newton (module docs), else a factorization per
    /// correction. Returns the force scale of the converged residual.
    fn newton<S: SecondOrderSystem>(
        &mut self,
        system: &mut S,
        dt: f64,
        time: f64,
        reuse: bool,
    ) -> Result<f64, FemError> {
        // Predictor: constant acceleration, a₁ = aₙ.
        self.a1.copy_from_slice(&self.a);
        self.update_from_acceleration(dt);
        // ∂a₁/∂u₁ of the Newmark relations: the tangent is written for Δu, the update is Δa.
        let du_to_da = 1.0 / (self.params.beta * dt * dt);
        self.residuals.clear();
        let coefficients = self.params.tangent(dt);
        let (mut res, mut scale, mut floor) = self.scaled_residual(system)?;
        self.residuals.push(res);
        let mut iterations = 0;
        let mut refactor = !reuse;
        loop {
            if res <= self.tol || floor {
                break;
            }
            if iterations == self.max_iter || !res.is_finite() {
                self.newton_iterations += iterations;
                return Err(FemError::NewtonDiverged {
                    step: self.steps,
                    time,
                    residual: res,
                    iterations,
                });
            }
            if refactor || !system.holds_tangent(coefficients) {
                system.factor_and_solve_tangent(coefficients, &mut self.r)?;
                self.factorizations += 1;
            } else {
                system.solve_tangent(&mut self.r);
            }
            for (a1, du) in self.a1.iter_mut().zip(&self.r) {
                *a1 -= du_to_da * du;
            }
            self.update_from_acceleration(dt);
            iterations += 1;
            let previous = res;
            (res, scale, floor) = self.scaled_residual(system)?;
            self.residuals.push(res);
            // false for a NaN residual too, which then asks for a fresh tangent
            let contracted = res <= MAX_CONTRACTION * previous;
            refactor = !reuse || !contracted;
        }
        self.newton_iterations += iterations;
        Ok(scale)
    }
}
