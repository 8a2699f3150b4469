//! Options of the structural model, one struct per scenario section.
//!
//! Every struct maps one-to-one onto a section of the scenario TOML (`[beam]`, `[aero]`, ...),
//! rejects unknown keys, and has a `validate()` that names the offending parameter, its value
//! and the allowed range. Defaults are the paper's harmonic case (Table 1, §IV.A).

pub use crate::boundary::Boundary;
use crate::FemError;
use serde::{Deserialize, Serialize};

/// Which bending stiffness the paper's `D` means (DESIGN.md, "The model" 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessModel {
    /// Plate: `D = E h³ / (12 (1 − ν²))` per unit width (default: ν is in the paper's table).
    #[default]
    Plate,
    /// Beam: `D = E I = E h³ / 12` per unit width.
    Beam,
}

/// How the constrained DOFs of `beam.boundary` are enforced (DESIGN.md, "The model" 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ClampMethod {
    /// Penalty stiffness `K_b` on each constrained DOF (the paper's method, on w(0) and w'(0)).
    #[default]
    Penalty,
    /// Remove the constrained DOFs from the system.
    Eliminate,
}

/// The coefficient `c` of the in-plane force `N[w] = c ∫ w_x² dx` (DESIGN.md, "The model" 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Stretching {
    /// `"stretching"` (default): membrane stretching `c = E h / (2L)`;
    /// `"paper-literal"`: the paper's `c = E I`; `"none"`: no stiffening.
    Named(StretchingKind),
    /// Any user coefficient `c` in N/m (per unit width).
    Coefficient(f64),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StretchingKind {
    Stretching,
    PaperLiteral,
    None,
}

impl Default for Stretching {
    fn default() -> Self {
        Stretching::Named(StretchingKind::Stretching)
    }
}

/// `[beam]`: geometry, material and discretization (paper Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeamConfig {
    /// Length L in m (Table 1: 1 m).
    pub length: f64,
    /// Thickness h in m, unit width (Table 1: 0.002 m).
    pub thickness: f64,
    /// Young's modulus E in Pa (Table 1: 1e9 Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (Table 1: 0.3).
    pub poisson: f64,
    /// Density ρ in kg/m³ (Table 1: 1 kg/m³), so m = ρ h.
    pub density: f64,
    /// Damping coefficient ζ of `p_d = −ζ ẇ`, in N·s/m² (Table 1: 0.05).
    pub damping: f64,
    /// Number of elements on a uniform mesh (§IV: 20).
    pub elements: usize,
    pub stiffness: StiffnessModel,
    /// Supports of the two ends (default `"clamped-free"`, the paper's cantilever; the panels
    /// `"simply-supported"`, `"clamped-clamped"`, `"clamped-pinned"`, `"pinned-clamped"`).
    pub boundary: Boundary,
    pub clamp: ClampMethod,
    /// Penalty scale relative to the largest diagonal entry of `K_L` (moderate: 1e4, see DESIGN.md).
    pub penalty_scale: f64,
    pub stretching: Stretching,
}

impl Default for BeamConfig {
    fn default() -> Self {
        Self {
            length: 1.0,
            thickness: 0.002,
            youngs_modulus: 1e9,
            poisson: 0.3,
            density: 1.0,
            damping: 0.05,
            elements: 20,
            stiffness: StiffnessModel::Plate,
            boundary: Boundary::ClampedFree,
            clamp: ClampMethod::Penalty,
            penalty_scale: 1e4,
            stretching: Stretching::default(),
        }
    }
}

/// `[aero]`: piston-theory aerodynamics (paper Table 2). Flow given either nondimensionally
/// (Dowell's λ, μ with M∞, γ) or dimensionally (`p_inf`, `a_inf` with M∞, γ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AeroConfig {
    pub enabled: bool,
    /// Free-stream Mach number M∞ (Table 2: 8); must be > 1 for piston theory.
    pub mach: f64,
    /// Dowell's flow parameter λ = 2 q L³ / (β D) (Table 2: 600).
    pub lambda: Option<f64>,
    /// Mass ratio μ = ρ∞ L / (ρ_m h) (Table 2: 0.1).
    pub mu: Option<f64>,
    /// Ratio of specific heats γ (Table 2: 1.4).
    pub gamma: f64,
    /// Free-stream static pressure p∞ in Pa (dimensional reading; Table 2 lists 1.88).
    pub p_inf: Option<f64>,
    /// Free-stream speed of sound a∞ in m/s (dimensional reading).
    pub a_inf: Option<f64>,
    /// `"full"` nonlinear piston theory (paper) or `"linear"` first-order piston theory.
    pub theory: PistonTheory,
    /// The linear model of the flutter analysis (`aeroctl flutter`): `"linearized"` (default)
    /// or `"dowell"` (see [`FlutterModel`]).
    pub flutter_model: FlutterModel,
    /// A time-varying flow for the time simulations: points `[t in s, λ]`, times strictly
    /// increasing, λ(t) linear between them and held outside ([`crate::schedule`]); `None`
    /// (default): λ = `aero.lambda` throughout. Needs the nondimensional reading (λ, μ); the
    /// linear analyses (flutter, linearization, design) stay at `aero.lambda`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda_schedule: Option<Vec<[f64; 2]>>,
}

/// Which linear aeroelastic model the flutter analysis sweeps over λ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FlutterModel {
    /// The linearization about the undeformed state of the model the simulator integrates
    /// (either piston theory): aerodynamic stiffness $\gamma p_\infty M_\infty = 2q/M_\infty$ and
    /// damping $\gamma p_\infty / a_\infty = \rho_\infty a_\infty$, so its critical λ is where the
    /// simulated beam starts to flutter (issue #15).
    #[default]
    Linearized,
    /// Dowell's classical first-order theory: stiffness $2q/\beta$, no aerodynamic damping
    /// (λ_cr = 135.34 without structural damping, the literature's 135.3).
    Dowell,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PistonTheory {
    #[default]
    Full,
    Linear,
}

impl Default for AeroConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            mach: 8.0,
            // No flow by default: the flutter scenario sets λ = 600, μ = 0.1 (Table 2).
            lambda: None,
            mu: None,
            gamma: 1.4,
            p_inf: None,
            a_inf: None,
            theory: PistonTheory::Full,
            flutter_model: FlutterModel::Linearized,
            lambda_schedule: None,
        }
    }
}

/// `[disturbance]`: the distributed excitation `p_e` on (ℓ1, ℓ2) (paper §IV.A).
/// The held sample is `w_k = scale · amplitude · sin(omega_per_sample · k)` in N/m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// ℓ1 in m (§IV.A: 0.7).
    pub start: f64,
    /// ℓ2 in m (§IV.A: 0.8).
    pub end: f64,
    /// Amplitude in N/m (§IV.A: 1e-3).
    pub amplitude: f64,
    /// Discrete frequency in rad/sample (§IV.A: π/3).
    pub omega_per_sample: f64,
    /// Load scale: the paper's 2 mm open-loop amplitude does not follow from SI loads (DESIGN.md 9).
    pub scale: f64,
}

impl Default for DisturbanceConfig {
    fn default() -> Self {
        Self {
            start: 0.7,
            end: 0.8,
            amplitude: 1e-3,
            omega_per_sample: std::f64::consts::FRAC_PI_3,
            scale: 1.0,
        }
    }
}

/// `[actuator]`: point control force at x_c (paper §III.D: the tip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    /// x_c in m, anywhere in [0, L].
    pub location: f64,
}

impl Default for ActuatorConfig {
    fn default() -> Self {
        Self { location: 1.0 }
    }
}

/// `[sensor]`: displacement measurement by FE interpolation at x* (paper: the tip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// x* in m, anywhere in [0, L].
    pub location: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self { location: 1.0 }
    }
}

/// `[sampling]`: sample period and integrator substeps per sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SamplingConfig {
    /// T_s in s (§IV.A: 5e-3; §IV.B: 1e-3).
    pub dt: f64,
    /// Generalized-α steps per sample. 100 by the substep convergence study against the exact
    /// ZOH model (tests/simulator.rs): with T_s = 5 ms the held staircase has a harmonic on the
    /// 4th mode (368 Hz), which needs ω₄Δt ≲ 0.1; 100 substeps give 0.8 % error, 10 give 4 %.
    pub substeps: usize,
}

impl Default for SamplingConfig {
    fn default() -> Self {
        Self {
            dt: 5e-3,
            substeps: 100,
        }
    }
}

/// `[integrator]`: Chung–Hulbert generalized-α and its Newton iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorConfig {
    /// Spectral radius at infinite frequency ρ∞ ∈ [0, 1] (DESIGN.md 7: 0.9).
    pub rho_inf: f64,
    /// Newton tolerance on the scaled residual.
    pub newton_tol: f64,
    /// Newton iteration limit per step.
    pub newton_max_iter: usize,
    /// Reuse the factorized tangent while it converges fast enough (modified Newton, see
    /// [`crate::AlphaIntegrator`]) instead of one factorization per correction. Off by
    /// default: it moves each step's converged state within the Newton tolerance, which
    /// `aeroctl reproduce`'s robust study amplifies into a different design (BENCHMARKS.md).
    pub modified_newton: bool,
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        Self {
            rho_inf: 0.9,
            newton_tol: 1e-10,
            newton_max_iter: 20,
            modified_newton: false,
        }
    }
}

/// `[simulation]`: record length and initial condition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Number of samples to simulate.
    pub samples: usize,
    /// Initial impulse (N·s) applied at the actuator at t = 0 (§IV.B: "excited at t = 0 by an
    /// impulse"); it sets the initial velocity `v0 = M⁻¹ f_c · impulse`.
    pub initial_impulse: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            samples: 2000,
            initial_impulse: 0.0,
        }
    }
}

/// Everything that defines the structural model and its sampled-data interface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    pub beam: BeamConfig,
    pub aero: AeroConfig,
    pub disturbance: DisturbanceConfig,
    pub actuator: ActuatorConfig,
    pub sensor: SensorConfig,
    pub sampling: SamplingConfig,
    pub integrator: IntegratorConfig,
}

pub(crate) fn positive(name: &str, value: f64, unit: &str) -> Result<(), FemError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FemError::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            allowed: format!("a finite number > 0 {unit}").trim_end().to_string(),
        })
    }
}

pub(crate) fn in_range(
    name: &str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<(), FemError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        // An unbounded side prints as an inequality, not as a 309-digit f64::MAX.
        let interval = if hi >= f64::MAX {
            format!("a finite number >= {lo}")
        } else {
            format!("[{lo}, {hi}]")
        };
        Err(FemError::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            allowed: format!("{interval} {unit}").trim_end().to_string(),
        })
    }
}

/// A point load or measurement location on the beam, `x ∈ [0, L]` and not at a point the
/// boundary condition holds at zero displacement (the clamp of a cantilever at x = 0, either end
/// of a panel): there the Hermite shape functions of the unknowns vanish, so an actuator does
/// nothing and a sensor reads 0.
fn on_beam(name: &str, value: f64, beam: &BeamConfig) -> Result<(), FemError> {
    let length = beam.length;
    let held = beam.boundary.zero_displacement_points(length);
    let inside = value.is_finite() && (0.0..=length).contains(&value);
    if inside && !held.contains(&value) {
        return Ok(());
    }
    let points: Vec<String> = held.iter().map(|p| format!("x = {p}")).collect();
    let allowed = match (held.first() == Some(&0.0), held.contains(&length)) {
        (true, false) => format!("(0, {length}] m"),
        (false, true) => format!("[0, {length}) m"),
        (true, true) => format!("(0, {length}) m"),
        (false, false) => format!("[0, {length}] m"),
    };
    Err(FemError::InvalidParameter {
        name: name.to_string(),
        value: value.to_string(),
        allowed: format!(
            "{allowed}, i.e. on the beam (beam.length = {length} m) and not at {} where \
             beam.boundary = \"{}\" holds w = 0",
            points.join(" or "),
            beam.boundary.name()
        ),
    })
}

fn finite(name: &str, value: f64) -> Result<(), FemError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(FemError::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            allowed: "a finite number".to_string(),
        })
    }
}

impl BeamConfig {
    pub fn validate(&self) -> Result<(), FemError> {
        positive("beam.length", self.length, "m")?;
        positive("beam.thickness", self.thickness, "m")?;
        positive("beam.youngs_modulus", self.youngs_modulus, "Pa")?;
        positive("beam.density", self.density, "kg/m^3")?;
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(FemError::InvalidParameter {
                name: "beam.poisson".into(),
                value: self.poisson.to_string(),
                allowed: "(-1, 0.5)".into(),
            });
        }
        in_range("beam.damping", self.damping, 0.0, f64::MAX, "N s/m^2")?;
        if self.elements == 0 {
            return Err(FemError::InvalidParameter {
                name: "beam.elements".into(),
                value: "0".into(),
                allowed: "an integer >= 1".into(),
            });
        }
        positive("beam.penalty_scale", self.penalty_scale, "")?;
        // Each value may be finite and the model still not representable: the element
        // stiffness D/h³ and mass m·h (h = L/N_e) must be normal doubles, or the assembled
        // matrices are inf or 0 and the first factorization fails without naming a key.
        let h = self.length / self.elements as f64;
        let d = self.bending_stiffness();
        let scales = [
            d,
            self.mass_per_length(),
            d / h.powi(3),
            self.mass_per_length() * h,
        ];
        if !scales.iter().all(|x| x.is_normal() && *x > 0.0) {
            return Err(FemError::InvalidParameter {
                name: "beam.length, beam.thickness, beam.youngs_modulus, beam.density".into(),
                value: format!(
                    "{}, {}, {}, {} (with beam.elements = {})",
                    self.length, self.thickness, self.youngs_modulus, self.density, self.elements
                ),
                allowed: format!(
                    "values whose element stiffness D/h^3 = {:e} and mass m h = {:e} are finite \
                     and nonzero in double precision",
                    scales[2], scales[3]
                ),
            });
        }
        if let Stretching::Coefficient(c) = self.stretching {
            in_range("beam.stretching", c, 0.0, f64::MAX, "N/m")?;
        }
        Ok(())
    }

    /// Bending stiffness D per unit width, N·m.
    pub fn bending_stiffness(&self) -> f64 {
        let ei = self.youngs_modulus * self.thickness.powi(3) / 12.0;
        match self.stiffness {
            StiffnessModel::Plate => ei / (1.0 - self.poisson * self.poisson),
            StiffnessModel::Beam => ei,
        }
    }

    /// Mass per unit length m = ρ h, kg/m.
    pub fn mass_per_length(&self) -> f64 {
        self.density * self.thickness
    }

    /// Stretching coefficient c of `N[w] = c ∫ w_x² dx`, N/m.
    pub fn stretching_coefficient(&self) -> f64 {
        match self.stretching {
            Stretching::Named(StretchingKind::Stretching) => {
                self.youngs_modulus * self.thickness / (2.0 * self.length)
            }
            Stretching::Named(StretchingKind::PaperLiteral) => {
                self.youngs_modulus * self.thickness.powi(3) / 12.0
            }
            Stretching::Named(StretchingKind::None) => 0.0,
            Stretching::Coefficient(c) => c,
        }
    }
}

impl AeroConfig {
    pub fn validate(&self) -> Result<(), FemError> {
        if !self.enabled {
            return Ok(());
        }
        if !(self.mach.is_finite() && self.mach > 1.0) {
            return Err(FemError::InvalidParameter {
                name: "aero.mach".into(),
                value: self.mach.to_string(),
                allowed: "a finite number > 1 (piston theory is supersonic)".into(),
            });
        }
        if !(self.gamma.is_finite() && self.gamma > 1.0) {
            return Err(FemError::InvalidParameter {
                name: "aero.gamma".into(),
                value: self.gamma.to_string(),
                allowed: "a finite number > 1".into(),
            });
        }
        match (self.lambda, self.mu, self.p_inf, self.a_inf) {
            (Some(l), Some(mu), None, None) => {
                in_range("aero.lambda", l, 0.0, f64::MAX, "")?;
                positive("aero.mu", mu, "")?;
            }
            (None, None, Some(p), Some(a)) => {
                in_range("aero.p_inf", p, 0.0, f64::MAX, "Pa")?;
                positive("aero.a_inf", a, "m/s")?;
            }
            _ => {
                let show = |v: Option<f64>| v.map_or("unset".to_string(), |x| x.to_string());
                return Err(FemError::InvalidParameter {
                    name: "aero.lambda, aero.mu, aero.p_inf, aero.a_inf".into(),
                    value: format!(
                        "{}, {}, {}, {}",
                        show(self.lambda),
                        show(self.mu),
                        show(self.p_inf),
                        show(self.a_inf)
                    ),
                    allowed: "either (lambda, mu) or (p_inf, a_inf), not both and not neither"
                        .into(),
                });
            }
        }
        if let Some(points) = &self.lambda_schedule {
            crate::schedule::LambdaSchedule::new(points)?;
            if self.lambda.is_none() {
                return Err(FemError::InvalidParameter {
                    name: crate::schedule::KEY.into(),
                    value: format!("{points:?} with aero.p_inf, aero.a_inf"),
                    allowed: "the nondimensional reading (aero.lambda, aero.mu): the schedule \
                              varies lambda at fixed mu and mach"
                        .into(),
                });
            }
        }
        Ok(())
    }
}

impl SimulationConfig {
    pub fn validate(&self) -> Result<(), FemError> {
        if self.samples == 0 {
            return Err(FemError::InvalidParameter {
                name: "simulation.samples".into(),
                value: "0".into(),
                allowed: "an integer >= 1".into(),
            });
        }
        finite("simulation.initial_impulse", self.initial_impulse)
    }
}

impl ModelConfig {
    /// Validate every section; the first problem found is returned.
    pub fn validate(&self) -> Result<(), FemError> {
        self.beam.validate()?;
        self.aero.validate()?;
        let l = self.beam.length;
        let d = &self.disturbance;
        in_range("disturbance.start", d.start, 0.0, l, "m")?;
        in_range("disturbance.end", d.end, 0.0, l, "m")?;
        if d.start >= d.end {
            return Err(FemError::InvalidParameter {
                name: "disturbance.start".into(),
                value: d.start.to_string(),
                allowed: format!("< disturbance.end = {}", d.end),
            });
        }
        finite("disturbance.amplitude", d.amplitude)?;
        finite("disturbance.omega_per_sample", d.omega_per_sample)?;
        finite("disturbance.scale", d.scale)?;
        on_beam("actuator.location", self.actuator.location, &self.beam)?;
        on_beam("sensor.location", self.sensor.location, &self.beam)?;
        positive("sampling.dt", self.sampling.dt, "s")?;
        if self.sampling.substeps == 0 {
            return Err(FemError::InvalidParameter {
                name: "sampling.substeps".into(),
                value: "0".into(),
                allowed: "an integer >= 1".into(),
            });
        }
        in_range("integrator.rho_inf", self.integrator.rho_inf, 0.0, 1.0, "")?;
        positive("integrator.newton_tol", self.integrator.newton_tol, "")?;
        if self.integrator.newton_max_iter == 0 {
            return Err(FemError::InvalidParameter {
                name: "integrator.newton_max_iter".into(),
                value: "0".into(),
                allowed: "an integer >= 1".into(),
            });
        }
        Ok(())
    }
}
