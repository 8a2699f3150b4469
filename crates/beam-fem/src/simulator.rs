//! Sampled-data co-simulation (paper §III.D, DESIGN.md "The model" 8).
//!
//! At sample $k$ the caller reads $y_k = \phi(x^*)^\top u(kT_s)$, computes $u_k$, and the
//! simulator holds the point force $u_k$ at $x_c$ and the pressure $w_k$ on $(\ell_1,\ell_2)$
//! constant over $[kT_s, (k+1)T_s)$ while it takes `sampling.substeps` generalized-α steps.
//!
//! With `aero.lambda_schedule` the flow varies in time ([`crate::schedule`]): each substep
//! $[t_n, t_n + \Delta t]$ uses the piston law at $\lambda(t_n + (1-\alpha_f)\Delta t)$, the
//! time of generalized-α's force balance, so a schedule is followed to the integrator's order.

use crate::assembly::Model;
use crate::config::ModelConfig;
use crate::dynamics::{FemDynamics, Workspace};
use crate::integrator::{AlphaIntegrator, GeneralizedAlpha};
use crate::piston::{dowell_flow, PistonLaw};
use crate::schedule::LambdaSchedule;
use crate::FemError;

/// The nonlinear FE model advanced one sample at a time.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    work: Workspace,
    integrator: AlphaIntegrator,
    samples: usize,
    substep_dt: f64,
    /// λ(t) of `aero.lambda_schedule`, with μ; `None` for a constant flow.
    schedule: Option<(LambdaSchedule, f64)>,
    /// 1 − α_f: where in a substep generalized-α balances the forces.
    force_point: f64,
}

impl Simulator {
    /// Assemble the model of `cfg` and start at rest.
    pub fn new(cfg: &ModelConfig) -> Result<Self, FemError> {
        Self::from_model(Model::new(cfg)?)
    }

    /// Start at rest on an already assembled model.
    pub fn from_model(mut model: Model) -> Result<Self, FemError> {
        let schedule = flow_schedule(&model)?;
        if let Some((s, mu)) = &schedule {
            // The piston law at λ(0), present even where λ(0) = 0 (where the model has none),
            // so that the work space is laid out for the aerodynamic load the schedule brings.
            set_flow(&mut model, s.at(0.0), *mu);
        }
        let cfg = &model.config;
        let params = GeneralizedAlpha::new(cfg.integrator.rho_inf)?;
        let integrator = AlphaIntegrator::new(
            params,
            cfg.integrator.newton_tol,
            cfg.integrator.newton_max_iter,
            model.ndof,
        )
        .with_modified_newton(cfg.integrator.modified_newton);
        let work = Workspace::new(&model)?;
        let substep_dt = cfg.sampling.dt / cfg.sampling.substeps as f64;
        Ok(Self {
            model,
            work,
            integrator,
            samples: 0,
            substep_dt,
            schedule,
            force_point: 1.0 - params.alpha_f,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Measured displacement y = φ(x*)ᵀ u at the current time.
    pub fn measure(&self) -> f64 {
        dot(&self.model.measurement, self.integrator.displacement())
    }

    /// Time of the current state, `k T_s`.
    pub fn time(&self) -> f64 {
        self.samples as f64 * self.model.config.sampling.dt
    }

    /// Samples taken since the last reset.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Generalized coordinates u (model DOFs).
    pub fn displacement(&self) -> &[f64] {
        self.integrator.displacement()
    }

    /// Generalized velocities u̇.
    pub fn velocity(&self) -> &[f64] {
        self.integrator.velocity()
    }

    /// Advance one sample with control force `u` (N at x_c) and disturbance pressure `w`
    /// (N/m on (ℓ1, ℓ2), any load scale already applied) held; returns y at the new time.
    ///
    /// On error (Newton failure, piston theory out of its domain) the state is left at the
    /// start of the failing substep and the sample is not counted.
    pub fn step(&mut self, u: f64, w: f64) -> Result<f64, FemError> {
        let bad = |name: &str, v: f64| FemError::InvalidParameter {
            name: name.into(),
            value: v.to_string(),
            allowed: "a finite number".into(),
        };
        if !u.is_finite() {
            return Err(bad("control force u", u));
        }
        if !w.is_finite() {
            return Err(bad("disturbance w", w));
        }
        for ((f, c), e) in self
            .work
            .f_ext
            .iter_mut()
            .zip(&self.model.control)
            .zip(&self.model.excitation)
        {
            *f = c * u + e * w;
        }
        let substeps = self.model.config.sampling.substeps;
        let t0 = self.time();
        for s in 0..substeps {
            let t = t0 + s as f64 * self.substep_dt;
            if let Some((schedule, mu)) = &self.schedule {
                let lambda = schedule.at(t + self.force_point * self.substep_dt);
                self.set_lambda(lambda, *mu);
            }
            let mut system = FemDynamics {
                model: &self.model,
                work: &mut self.work,
            };
            self.integrator.step(&mut system, self.substep_dt, t)?;
        }
        self.samples += 1;
        let y = self.measure();
        if !y.is_finite() {
            return Err(FemError::NonFinite {
                step: self.samples,
                time: self.time(),
            });
        }
        Ok(y)
    }

    /// Return to rest at t = 0.
    pub fn reset(&mut self) -> Result<(), FemError> {
        let z = vec![0.0; self.model.ndof];
        self.restart(&z, &z)
    }

    /// Restart at t = 0 from the undeformed state with the velocity an impulse `impulse` (N·s)
    /// at x_c imparts: v₀ = M⁻¹ f_c · impulse (paper §IV.B).
    ///
    /// A point impulse on a continuum is a delta in velocity, so v₀ near x_c grows like 1/h
    /// under mesh refinement (tip velocity 1.38 m/s for 1e-5 N·s on 20 elements, 13.8 m/s on
    /// 200, with slope rates growing like 1/h², so that on 200 elements M∞ w_x leaves piston
    /// theory's domain within the first step of the flutter case). For mesh-independent
    /// studies start from a smooth state with [`Simulator::restart`].
    pub fn set_initial_velocity_impulse(&mut self, impulse: f64) -> Result<(), FemError> {
        crate::config::in_range(
            "simulation.initial_impulse",
            impulse,
            f64::MIN,
            f64::MAX,
            "N s",
        )?;
        let mut v: Vec<f64> = self.model.control.iter().map(|c| c * impulse).collect();
        self.work.solve_mass(&mut v);
        let z = vec![0.0; self.model.ndof];
        self.restart(&z, &v)
    }

    /// Restart at t = 0, undeformed, moving in in-vacuo mode `mode` (1-based) with velocity
    /// `tip_velocity` (m/s) at the shape's [`crate::modal::reference_dof`] (its largest
    /// displacement: the tip of a cantilever, a crest of a panel mode): $\dot u_0 =
    /// c\,\phi_{mode}$. Unlike [`Simulator::set_initial_velocity_impulse`] (a point impulse, $\dot u_0 =
    /// M^{-1} f_c I$, whose velocity field concentrates at $x_c$ as the mesh is refined), this
    /// initial condition is the same physical state on every mesh.
    pub fn set_initial_modal_velocity(
        &mut self,
        mode: usize,
        tip_velocity: f64,
    ) -> Result<(), FemError> {
        crate::config::in_range(
            "initial tip velocity",
            tip_velocity,
            f64::MIN,
            f64::MAX,
            "m/s",
        )?;
        if mode == 0 {
            return Err(FemError::InvalidParameter {
                name: "mode".into(),
                value: "0".into(),
                allowed: "1, 2, … (1-based mode number)".into(),
            });
        }
        let mut structural = self.model.config.clone();
        structural.aero.enabled = false;
        let shape = Model::new(&structural)?
            .modes(mode)?
            .shapes
            .swap_remove(mode - 1);
        let reference = shape[crate::modal::reference_dof(&shape)];
        let v: Vec<f64> = self
            .model
            .dofs
            .reduce(&shape)
            .iter()
            .map(|x| tip_velocity * x / reference)
            .collect();
        self.restart(&vec![0.0; v.len()], &v)
    }

    /// Restart at t = 0 from any state `(u, u̇)` (model DOFs).
    pub fn restart(&mut self, u: &[f64], v: &[f64]) -> Result<(), FemError> {
        let n = self.model.ndof;
        if u.len() != n || v.len() != n {
            return Err(FemError::InvalidParameter {
                name: "initial state length".into(),
                value: format!("({}, {})", u.len(), v.len()),
                allowed: format!("{n} (the model's DOF count)"),
            });
        }
        self.work.f_ext.iter_mut().for_each(|x| *x = 0.0);
        if let Some((schedule, mu)) = &self.schedule {
            self.set_lambda(schedule.at(0.0), *mu);
        }
        let mut system = FemDynamics {
            model: &self.model,
            work: &mut self.work,
        };
        self.integrator.set_state(&mut system, u, v)?;
        self.samples = 0;
        Ok(())
    }

    /// Dowell's λ of the flow the last substep ran at (`aero.lambda` without a schedule; `None`
    /// without aerodynamic load).
    pub fn lambda(&self) -> Option<f64> {
        self.model.flow.map(|f| f.lambda)
    }

    /// Put the flow at `lambda` (mass ratio `mu`): two scalars of the piston law change, and
    /// the work space forgets the tangents that held the old ones.
    fn set_lambda(&mut self, lambda: f64, mu: f64) {
        set_flow(&mut self.model, lambda, mu);
        self.work.flow_changed();
    }

    /// Scaled Newton residuals of the last generalized-α step (predictor first).
    pub fn newton_history(&self) -> &[f64] {
        self.integrator.newton_residuals()
    }

    /// Total generalized-α steps and Newton corrections since the last restart.
    pub fn newton_statistics(&self) -> (usize, usize) {
        (self.integrator.steps(), self.integrator.newton_iterations())
    }

    /// Tangent factorizations since the last restart (fewer than the Newton corrections:
    /// the integrator reuses a factorized tangent while it converges fast enough).
    pub fn tangent_factorizations(&self) -> usize {
        self.integrator.tangent_factorizations()
    }
}

/// The validated `aero.lambda_schedule` of `model` with its μ (`None` without one, or with the
/// aerodynamic load off).
fn flow_schedule(model: &Model) -> Result<Option<(LambdaSchedule, f64)>, FemError> {
    let aero = &model.config.aero;
    match (&aero.lambda_schedule, aero.enabled, aero.mu) {
        (Some(points), true, Some(mu)) => Ok(Some((LambdaSchedule::new(points)?, mu))),
        _ => Ok(None),
    }
}

/// The model's flow and piston law at `lambda`: [`dowell_flow`] is the arithmetic of
/// [`crate::flow_parameters`], so a schedule that holds `aero.lambda` reproduces the constant
/// flow bit for bit.
fn set_flow(model: &mut Model, lambda: f64, mu: f64) {
    let flow = dowell_flow(&model.config.aero, &model.config.beam, lambda, mu);
    model.piston = Some(PistonLaw::new(&flow, model.config.aero.theory));
    model.flow = Some(flow);
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
