//! The assembled finite-element model: global banded matrices and load vectors (paper §II.B).
//!
//! DOF layout: node $i$ at $x_i = i h$ carries $(w(x_i), w'(x_i))$ at full indices $2i, 2i+1$.
//! With the clamp enforced by penalty all $2(N_e+1)$ DOFs are kept and
//! $K_b = k_p(e_0e_0^\top + e_1e_1^\top)$ with $k_p = s_p \max_i (K_L)_{ii}$; with elimination
//! the two clamped DOFs are removed and model DOF $k$ is full DOF $k + 2$.
//!
//! $$M = \int_0^L m\,\phi\phi^\top,\ K_L = \int_0^L D\,\phi''\phi''^\top,\
//!   G = \int_0^L \phi'\phi'^\top,\ A = \int_0^L \phi\,\phi'^\top,\ C = \tfrac{\zeta}{m} M,$$
//! $$f_e = \int_{\ell_1}^{\ell_2}\phi\,\mathrm{d}x,\quad f_c = \phi(x_c),\quad
//!   y = \phi(x^*)^\top u .$$

use crate::banded::Banded;
use crate::config::{ClampMethod, ModelConfig};
use crate::element::{ElementMatrix, GaussTable};
use crate::hermite;
use crate::piston::{flow_parameters, FlowParameters, PistonLaw};
use crate::quadrature::gauss7_on;
use crate::FemError;

/// Half-bandwidth of every global matrix of a Hermite mesh (node i couples with node i ± 1).
pub(crate) const BAND: usize = 3;

/// The paper's structural model, assembled once.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) config: ModelConfig,
    pub(crate) elements: usize,
    pub(crate) h: f64,
    /// Number of leading full DOFs removed by elimination (0 or 2).
    pub(crate) offset: usize,
    pub(crate) ndof: usize,
    pub(crate) table: GaussTable,
    pub(crate) mass: Banded,
    pub(crate) bending: Banded,
    pub(crate) stiffness: Banded,
    pub(crate) geometric: Banded,
    pub(crate) aero_slope: Banded,
    pub(crate) penalty: f64,
    /// Row sums of |K_L + K_b| and |G| (round-off scales of the residual).
    pub(crate) stiffness_row_abs: Vec<f64>,
    pub(crate) geometric_row_abs: Vec<f64>,
    pub(crate) damping_rate: f64,
    pub(crate) stretching: f64,
    pub(crate) excitation: Vec<f64>,
    pub(crate) control: Vec<f64>,
    pub(crate) measurement: Vec<f64>,
    pub(crate) flow: Option<FlowParameters>,
    pub(crate) piston: Option<PistonLaw>,
}

impl Model {
    /// Validate `cfg` and assemble every matrix and vector.
    pub fn new(cfg: &ModelConfig) -> Result<Model, FemError> {
        cfg.validate()?;
        let beam = &cfg.beam;
        let elements = beam.elements;
        let h = beam.length / elements as f64;
        let offset = match beam.clamp {
            ClampMethod::Penalty => 0,
            ClampMethod::Eliminate => 2,
        };
        let ndof = 2 * (elements + 1) - offset;
        let table = GaussTable::new(h);
        let m = beam.mass_per_length();
        let d = beam.bending_stiffness();
        let assemble = |e: &ElementMatrix| assemble_uniform(elements, offset, e);
        let mass = assemble(&table.mass(m));
        let bending = assemble(&table.bending(d));
        let geometric = assemble(&table.geometric());
        let aero_slope = assemble(&table.aero_slope());
        let mut stiffness = bending.clone();
        let mut penalty = 0.0;
        if offset == 0 {
            penalty = beam.penalty_scale * bending.max_abs_diagonal();
            stiffness.add(0, 0, penalty);
            stiffness.add(1, 1, penalty);
        }
        let l = beam.length;
        let excitation = reduce(
            distributed_load(elements, h, cfg.disturbance.start, cfg.disturbance.end),
            offset,
        );
        let control = reduce(point_vector(elements, h, l, cfg.actuator.location), offset);
        let measurement = reduce(point_vector(elements, h, l, cfg.sensor.location), offset);
        let (flow, piston) = if cfg.aero.enabled {
            let flow = flow_parameters(&cfg.aero, beam)?;
            let law = (flow.p_inf > 0.0).then(|| PistonLaw::new(&flow, cfg.aero.theory));
            (Some(flow), law)
        } else {
            (None, None)
        };
        Ok(Model {
            stiffness_row_abs: stiffness.row_abs_sums(),
            geometric_row_abs: geometric.row_abs_sums(),
            config: cfg.clone(),
            elements,
            h,
            offset,
            ndof,
            table,
            mass,
            bending,
            stiffness,
            geometric,
            aero_slope,
            penalty,
            damping_rate: beam.damping / m,
            stretching: beam.stretching_coefficient(),
            excitation,
            control,
            measurement,
            flow,
            piston,
        })
    }

    /// Number of unknowns (2(N_e + 1) with penalty, 2 N_e with elimination).
    pub fn ndof(&self) -> usize {
        self.ndof
    }
    pub fn config(&self) -> &ModelConfig {
        &self.config
    }
    pub fn elements(&self) -> usize {
        self.elements
    }
    /// Mass matrix M.
    pub fn mass(&self) -> &Banded {
        &self.mass
    }
    /// Linear stiffness K_L + K_b (K_b = 0 with elimination).
    pub fn stiffness(&self) -> &Banded {
        &self.stiffness
    }
    /// Bending stiffness K_L alone.
    pub fn bending_stiffness(&self) -> &Banded {
        &self.bending
    }
    /// Geometric matrix G = ∫ φ_x φ_xᵀ dx.
    pub fn geometric(&self) -> &Banded {
        &self.geometric
    }
    /// Aerodynamic slope matrix A = ∫ φ φ_xᵀ dx.
    pub fn aero_slope(&self) -> &Banded {
        &self.aero_slope
    }
    /// Penalty stiffness k_p (0 with elimination).
    pub fn penalty(&self) -> f64 {
        self.penalty
    }
    /// ζ/m, so that C = (ζ/m) M.
    pub fn damping_rate(&self) -> f64 {
        self.damping_rate
    }
    /// Stretching coefficient c of N = c uᵀ G u.
    pub fn stretching_coefficient(&self) -> f64 {
        self.stretching
    }
    /// Excitation vector f_e = ∫_{ℓ1}^{ℓ2} φ dx (per unit pressure, N/m → N).
    pub fn excitation(&self) -> &[f64] {
        &self.excitation
    }
    /// Control vector f_c = φ(x_c) (per unit point force).
    pub fn control(&self) -> &[f64] {
        &self.control
    }
    /// Measurement row φ(x*)ᵀ.
    pub fn measurement(&self) -> &[f64] {
        &self.measurement
    }
    /// Flow quantities when the aerodynamic load is enabled.
    pub fn flow(&self) -> Option<&FlowParameters> {
        self.flow.as_ref()
    }

    /// Displacement w(x) = φ(x)ᵀ u of the model DOF vector `u`.
    pub fn displacement_at(&self, u: &[f64], x: f64) -> Result<f64, FemError> {
        crate::config::in_range("x", x, 0.0, self.config.beam.length, "m")?;
        let phi = reduce(
            point_vector(self.elements, self.h, self.config.beam.length, x),
            self.offset,
        );
        Ok(phi.iter().zip(u).map(|(a, b)| a * b).sum())
    }

    /// Model DOF vector → full DOF vector (clamped DOFs 0 when eliminated).
    pub fn expand(&self, u: &[f64]) -> Vec<f64> {
        let mut full = vec![0.0; self.ndof + self.offset];
        full[self.offset..].copy_from_slice(u);
        full
    }

    /// Linear piston-theory coefficients `(k_a, c_a)`: f_a ≈ −k_a A u − c_a ∫φφᵀ u̇ with
    /// k_a = γ p∞ M∞ and c_a = γ p∞ / a∞ (zero without flow).
    pub fn linear_aero_coefficients(&self) -> (f64, f64) {
        match &self.flow {
            Some(f) if f.p_inf > 0.0 => {
                let k = f.gamma * f.p_inf;
                (k * f.mach, k / f.a_inf)
            }
            _ => (0.0, 0.0),
        }
    }
}

/// Assemble one element matrix repeated over a uniform mesh into a band matrix, dropping the
/// first `offset` full DOFs.
pub(crate) fn assemble_uniform(elements: usize, offset: usize, e: &ElementMatrix) -> Banded {
    let n = 2 * (elements + 1) - offset;
    let mut a = Banded::zeros(n, BAND, BAND);
    for el in 0..elements {
        for (i, row) in e.iter().enumerate() {
            let Some(gi) = (2 * el + i).checked_sub(offset) else {
                continue;
            };
            for (j, &v) in row.iter().enumerate() {
                if let Some(gj) = (2 * el + j).checked_sub(offset) {
                    a.add(gi, gj, v);
                }
            }
        }
    }
    a
}

fn reduce(full: Vec<f64>, offset: usize) -> Vec<f64> {
    full[offset..].to_vec()
}

/// Element index and local coordinate ξ of the point x (the last element owns x = L).
fn locate(elements: usize, h: f64, x: f64) -> (usize, f64) {
    let e = ((x / h).floor() as usize).min(elements - 1);
    (e, ((x - e as f64 * h) / h).clamp(0.0, 1.0))
}

/// Full-DOF vector φ(x): point load / interpolation row at any x, not only at nodes.
pub(crate) fn point_vector(elements: usize, h: f64, length: f64, x: f64) -> Vec<f64> {
    let mut f = vec![0.0; 2 * (elements + 1)];
    let (e, xi) = locate(elements, h, x.clamp(0.0, length));
    for (k, v) in hermite::values(xi, h).iter().enumerate() {
        f[2 * e + k] += v;
    }
    f
}

/// Full-DOF vector ∫_a^b φ dx for a unit distributed load on (a, b): each element is
/// integrated over its intersection with (a, b), so partial elements are exact.
pub(crate) fn distributed_load(elements: usize, h: f64, a: f64, b: f64) -> Vec<f64> {
    let mut f = vec![0.0; 2 * (elements + 1)];
    for e in 0..elements {
        let x0 = e as f64 * h;
        let lo = a.max(x0);
        let hi = b.min(x0 + h);
        if hi <= lo {
            continue;
        }
        for (x, w) in gauss7_on(lo, hi) {
            for (k, v) in hermite::values((x - x0) / h, h).iter().enumerate() {
                f[2 * e + k] += w * v;
            }
        }
    }
    f
}
