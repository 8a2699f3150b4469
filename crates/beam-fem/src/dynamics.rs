//! The FE model as a [`SecondOrderSystem`]: residual and Newton tangent of
//!
//! $$M\ddot u + C\dot u + (K_L + K_b)u + N(u)\,G u - f_a(u, \dot u) = f_c\,u_c + f_e\,w,
//!   \qquad N(u) = c\,u^\top G u .$$
//!
//! Stiffening tangent: $\partial_u[N(u) G u] = N G + 2c\,(Gu)(Gu)^\top$, banded plus rank
//! one; the rank-one term is applied by Sherman–Morrison,
//! $(S + \alpha g g^\top)^{-1} r = S^{-1} r - \frac{\alpha\, g^\top S^{-1} r}{1 + \alpha\, g^\top
//! S^{-1} g} S^{-1} g$, so the tangent is never densified. Piston-theory tangents
//! $\partial_u f_a = \int \phi\, p_a'(M_n) M_\infty \phi_x^\top$ and
//! $\partial_{\dot u} f_a = \int \phi\, p_a'(M_n) a_\infty^{-1} \phi^\top$ are assembled element
//! by element at the 7 Gauss points. When the problem is linear (no stretching; aero off, or
//! first-order theory) one factorization serves the whole run.

use crate::assembly::{Model, BAND};
use crate::banded::{Banded, BandedLu};
use crate::config::PistonTheory;
use crate::integrator::{ResidualScale, SecondOrderSystem, TangentCoefficients};
use crate::piston::{dp_index, element_tangents_on, LANES};
use crate::FemError;
use faer::Mat;
use lti::isa::Isa;

/// Preallocated work space of [`FemDynamics`] (no allocation in the time loop).
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub(crate) f_ext: Vec<f64>,
    u_full: Vec<f64>,
    v_full: Vec<f64>,
    fa_full: Vec<f64>,
    /// f_a at the model DOFs, gathered from `fa_full` when the unknowns are not contiguous.
    fa_model: Vec<f64>,
    t_m: Vec<f64>,
    t_c: Vec<f64>,
    t_k: Vec<f64>,
    /// G u at the latest residual point.
    g: Vec<f64>,
    /// N(u) at the latest residual point.
    normal_force: f64,
    /// p_a'(M_n) at each Gauss point of the latest residual point ([`dp_index`] layout).
    dp: Vec<f64>,
    base: Banded,
    /// `base` in the LU workspace's storage (refilled by a copy).
    base_raw: Vec<f64>,
    base_for: Option<TangentCoefficients>,
    /// G in the LU workspace's storage (the stiffening term N G is added by an axpy).
    geometric_raw: Vec<f64>,
    lu: BandedLu,
    factored_for: Option<TangentCoefficients>,
    mass_lu: BandedLu,
    sm_g: Vec<f64>,
    sm_z: Vec<f64>,
    sm_alpha: f64,
    sm_denominator: f64,
    linear: bool,
    /// The instruction set of the element kernels (`lti::isa`: same results on every one).
    isa: Isa,
}

impl Workspace {
    pub(crate) fn new(model: &Model) -> Result<Self, FemError> {
        let n = model.ndof;
        let nf = model.dofs.full_len();
        // The piston kernels take the elements in groups of LANES; the state copies are padded
        // with zeros up to the last group's last DOF.
        let groups = model.elements.div_ceil(LANES);
        let padded = 2 * (groups * LANES + 1);
        let mut lu = BandedLu::new(n, BAND, BAND);
        lu.load(&[(1.0, &model.geometric)]);
        let geometric_raw = lu.raw().to_vec();
        let mut mass_lu = BandedLu::new(n, BAND, BAND);
        mass_lu.load(&[(1.0, &model.mass)]);
        mass_lu.factor()?;
        let nonlinear_aero = model
            .piston
            .as_ref()
            .is_some_and(|_| model.config.aero.theory == PistonTheory::Full);
        Ok(Self {
            f_ext: vec![0.0; n],
            u_full: vec![0.0; padded],
            v_full: vec![0.0; padded],
            fa_full: vec![0.0; nf],
            fa_model: vec![0.0; n],
            t_m: vec![0.0; n],
            t_c: vec![0.0; n],
            t_k: vec![0.0; n],
            g: vec![0.0; n],
            normal_force: 0.0,
            dp: vec![0.0; 7 * LANES * groups],
            base: Banded::zeros(n, BAND, BAND),
            base_raw: Vec::new(),
            base_for: None,
            geometric_raw,
            lu,
            factored_for: None,
            mass_lu,
            sm_g: vec![0.0; n],
            sm_z: vec![0.0; n],
            sm_alpha: 0.0,
            sm_denominator: 1.0,
            linear: model.stretching == 0.0 && !nonlinear_aero,
            isa: Isa::detect(),
        })
    }

    /// The denominator $1 + \alpha g^\top z$ of Sherman–Morrison, once `sm_z` holds
    /// $z = S^{-1} g$.
    fn set_sherman_morrison(&mut self) -> Result<(), FemError> {
        let gz: f64 = self.sm_g.iter().zip(&self.sm_z).map(|(a, b)| a * b).sum();
        self.sm_denominator = 1.0 + self.sm_alpha * gz;
        let regular = self.sm_denominator.abs() > f64::EPSILON;
        if !regular {
            return Err(FemError::LinearAlgebra(format!(
                "Sherman–Morrison update of the stiffening tangent is singular \
                 (1 + α gᵀS⁻¹g = {:e})",
                self.sm_denominator
            )));
        }
        Ok(())
    }

    /// `y ← y − z α gᵀy / (1 + α gᵀz)` for `y = S⁻¹ rhs`: the rank-one stiffening term.
    fn apply_sherman_morrison(&self, y: &mut [f64]) {
        if self.sm_alpha != 0.0 {
            let gy: f64 = self.sm_g.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
            let k = self.sm_alpha * gy / self.sm_denominator;
            for (x, z) in y.iter_mut().zip(&self.sm_z) {
                *x -= k * z;
            }
        }
    }

    pub(crate) fn solve_mass(&self, rhs: &mut [f64]) {
        self.mass_lu.solve_in_place(rhs);
    }

    /// The flow changed (`aero.lambda_schedule`): the cached tangents may hold the old
    /// piston-theory coefficients (the linear theory's are in `base`).
    pub(crate) fn flow_changed(&mut self) {
        self.base_for = None;
        self.factored_for = None;
    }
}

/// A model borrowed together with its work space.
pub(crate) struct FemDynamics<'a> {
    pub(crate) model: &'a Model,
    pub(crate) work: &'a mut Workspace,
}

impl FemDynamics<'_> {
    /// Piston-theory force f_a(u, v) into `work.fa_full` (full DOFs), caching p_a'.
    fn piston_force(&mut self, u: &[f64], v: &[f64]) -> Result<(), FemError> {
        let model = self.model;
        let Some(law) = model.piston.as_ref() else {
            return Ok(());
        };
        let w = &mut *self.work;
        let ne = model.elements;
        model.dofs.scatter(u, &mut w.u_full);
        model.dofs.scatter(v, &mut w.v_full);
        w.fa_full.iter_mut().for_each(|x| *x = 0.0);
        let t = &model.table;
        if let Some(fast) = law.seventh_power() {
            // Elements in groups of LANES (see `SeventhPowerLaw::element_loads`); each load is
            // added in the element order of the general loop below, so the sums are the same.
            let (uf, vf, fa) = (&w.u_full, &w.v_full, &mut w.fa_full);
            let mut ok = true;
            for (group, dp) in w.dp.chunks_exact_mut(7 * LANES).enumerate() {
                let e0 = group * LANES;
                let mut fe = [[0.0; LANES]; 4];
                let dp: &mut [f64; 7 * LANES] = dp.try_into().expect("group");
                ok &= fast.element_loads_on(w.isa, t, uf, vf, e0, dp, &mut fe);
                for l in 0..LANES.min(ne - e0) {
                    for (k, f) in fe.iter().enumerate() {
                        fa[2 * (e0 + l) + k] += f[l];
                    }
                }
            }
            if ok {
                return Ok(());
            }
            // Outside piston theory somewhere (or a false alarm of the cheap check): the
            // general loop finds and reports the point.
            w.fa_full.iter_mut().for_each(|x| *x = 0.0);
        }
        let mut undefined = None;
        for e in 0..model.elements {
            let ue: [f64; 4] = w.u_full[2 * e..2 * e + 4].try_into().expect("4 DOFs");
            let ve: [f64; 4] = w.v_full[2 * e..2 * e + 4].try_into().expect("4 DOFs");
            let mut fe = [0.0; 4];
            #[allow(clippy::needless_range_loop)] // g indexes four tables of the Gauss rule
            for g in 0..7 {
                let s = &t.slopes[g];
                let n = &t.values[g];
                let wx = s[0] * ue[0] + s[1] * ue[1] + s[2] * ue[2] + s[3] * ue[3];
                let wt = n[0] * ve[0] + n[1] * ve[1] + n[2] * ve[2] + n[3] * ve[3];
                let mn = law.normal_mach(wx, wt);
                let (p, dp) = match law.pressure(mn) {
                    Some(pd) => pd,
                    None => {
                        undefined.get_or_insert((e, g, mn));
                        (0.0, 0.0)
                    }
                };
                w.dp[dp_index(e, g)] = dp;
                let pw = p * t.weights[g];
                fe[0] += pw * n[0];
                fe[1] += pw * n[1];
                fe[2] += pw * n[2];
                fe[3] += pw * n[3];
            }
            for (fa, f) in w.fa_full[2 * e..2 * e + 4].iter_mut().zip(&fe) {
                *fa += f;
            }
        }
        if let Some((e, g, mn)) = undefined {
            let xi = 0.5 * (crate::quadrature::GAUSS7_POINTS[g] + 1.0);
            return Err(FemError::PistonTheoryUndefined {
                x: (e as f64 + xi) * model.h,
                normal_mach: mn,
                limit: -2.0 / (model.config.aero.gamma - 1.0),
            });
        }
        Ok(())
    }

    /// Banded part of the tangent loaded into `work.lu`; the rank-one part `sm_alpha · g gᵀ`
    /// into `work.sm_alpha`, `work.sm_g`. Uses the values cached by the latest residual.
    pub(crate) fn assemble_tangent(&mut self, c: TangentCoefficients) -> Result<(), FemError> {
        self.refresh_base(c);
        let model = self.model;
        let w = &mut *self.work;
        // `lu` now holds an unfactored matrix: no tangent to reuse until `factor` ends
        w.factored_for = None;
        if model.stretching != 0.0 {
            w.lu.load_raw_axpy(&w.base_raw, c.stiffness * w.normal_force, &w.geometric_raw);
        } else {
            w.lu.load_raw(&w.base_raw);
        }
        if let (Some(law), PistonTheory::Full) = (model.piston.as_ref(), model.config.aero.theory) {
            let dofs = &model.dofs;
            let t = &model.table;
            let (ck, cc) = (c.stiffness * law.mach, c.damping * law.inv_a_inf);
            let ne = model.elements;
            for (group, dp) in w.dp.chunks_exact(7 * LANES).enumerate() {
                let mut ke = [[0.0; 16]; LANES];
                element_tangents_on(w.isa, t, dp.try_into().expect("group"), ck, cc, &mut ke);
                // Element by element, in order: the entries two elements share are summed as
                // in a plain element loop.
                for (l, ke) in ke.iter().enumerate().take(ne - group * LANES) {
                    let e = group * LANES + l;
                    if let Some(k) = dofs.block4(2 * e) {
                        w.lu.add_block4_col_major(k, ke);
                    } else {
                        for j in 0..4 {
                            let Some(gj) = dofs.model_dof(2 * e + j) else {
                                continue;
                            };
                            for i in 0..4 {
                                if let Some(gi) = dofs.model_dof(2 * e + i) {
                                    w.lu.add(gi, gj, ke[4 * j + i]);
                                }
                            }
                        }
                    }
                }
            }
        }
        w.sm_alpha = 2.0 * c.stiffness * model.stretching;
        if w.sm_alpha != 0.0 {
            w.sm_g.copy_from_slice(&w.g);
        }
        Ok(())
    }

    /// Factor the tangent for `c` and, with `rhs`, solve with it: the Sherman–Morrison vector
    /// $z = S^{-1} g$ and $S^{-1}$ `rhs` then go through the triangular factors together.
    fn factor(&mut self, c: TangentCoefficients, rhs: Option<&mut [f64]>) -> Result<(), FemError> {
        if self.work.linear && self.work.factored_for == Some(c) {
            if let Some(rhs) = rhs {
                self.solve_tangent(rhs);
            }
            return Ok(());
        }
        self.assemble_tangent(c)?;
        let w = &mut *self.work;
        w.factored_for = None;
        w.lu.factor()?;
        if w.sm_alpha == 0.0 {
            w.factored_for = Some(c);
            if let Some(rhs) = rhs {
                w.lu.solve_in_place(rhs);
            }
            return Ok(());
        }
        w.sm_z.copy_from_slice(&w.sm_g);
        match rhs {
            Some(rhs) => {
                w.lu.solve2_in_place(rhs, &mut w.sm_z);
                w.set_sherman_morrison()?;
                w.factored_for = Some(c);
                w.apply_sherman_morrison(rhs);
            }
            None => {
                w.lu.solve_in_place(&mut w.sm_z);
                w.set_sherman_morrison()?;
                w.factored_for = Some(c);
            }
        }
        Ok(())
    }

    fn refresh_base(&mut self, c: TangentCoefficients) {
        let model = self.model;
        let w = &mut *self.work;
        if w.base_for == Some(c) {
            return;
        }
        w.base.fill_zero();
        w.base
            .axpy(c.mass + c.damping * model.damping_rate, &model.mass);
        w.base.axpy(c.stiffness, &model.stiffness);
        if model.piston.is_some() && model.config.aero.theory == PistonTheory::Linear {
            let (ka, ca) = model.linear_aero_coefficients();
            let m = model.config.beam.mass_per_length();
            w.base.axpy(c.stiffness * ka, &model.aero_slope);
            w.base.axpy(c.damping * ca / m, &model.mass);
        }
        w.lu.load(&[(1.0, &w.base)]);
        w.base_raw.clear();
        w.base_raw.extend_from_slice(w.lu.raw());
        w.base_for = Some(c);
    }
}

impl SecondOrderSystem for FemDynamics<'_> {
    fn ndof(&self) -> usize {
        self.model.ndof
    }

    fn residual(
        &mut self,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        r: &mut [f64],
    ) -> Result<ResidualScale, FemError> {
        let model = self.model;
        self.piston_force(u, v)?;
        let w = &mut *self.work;
        // Inertia and damping in one product: M (a + (ζ/m) v).
        let zm = model.damping_rate;
        for ((t, ai), vi) in w.t_c.iter_mut().zip(a).zip(v) {
            *t = ai + zm * vi;
        }
        let stretching = model.stretching != 0.0;
        let mut n = 0.0;
        if stretching {
            Banded::mul_vecs(
                [&model.mass, &model.stiffness, &model.geometric],
                [&w.t_c, u, u],
                [&mut w.t_m, &mut w.t_k, &mut w.g],
            );
            n = model.stretching * u.iter().zip(&w.g).map(|(a, b)| a * b).sum::<f64>();
        } else {
            Banded::mul_vecs(
                [&model.mass, &model.stiffness],
                [&w.t_c, u],
                [&mut w.t_m, &mut w.t_k],
            );
        }
        w.normal_force = n;
        let fa: &[f64] = match (model.piston.is_some(), model.dofs.contiguous_offset()) {
            (false, _) => &w.fa_full[..0],
            (true, Some(o)) => &w.fa_full[o..o + r.len()],
            (true, None) => {
                model.dofs.gather(&w.fa_full, &mut w.fa_model);
                &w.fa_model
            }
        };
        // One fused pass: r = M(a + (ζ/m)v) + K u + N G u − f_ext − f_a, the force scale
        // (largest term) and the round-off scale of K u (+ N G u). For the smooth fields of a
        // fine mesh K u is a fourth (G u a second) difference far below its terms
        // Σⱼ|Kᵢⱼ uⱼ| ≈ Σⱼ|Kᵢⱼ|·|uᵢ|, and its round-off follows the terms.
        let (mut force, mut roundoff) = (0.0_f64, 0.0_f64);
        let big = |m: &mut f64, x: f64| {
            if x > *m {
                *m = x;
            }
        };
        #[allow(clippy::needless_range_loop)] // six parallel arrays: an index reads best
        for i in 0..r.len() {
            let ui = u[i].abs();
            let mut k = w.t_k[i];
            let mut scale = ui * model.stiffness_row_abs[i];
            if stretching {
                k += n * w.g[i];
                scale = scale.max(n.abs() * ui * model.geometric_row_abs[i]);
            }
            let f = w.f_ext[i];
            let m = w.t_m[i];
            let mut ri = m + k - f;
            big(&mut force, m.abs());
            big(&mut force, k.abs());
            big(&mut force, f.abs());
            if let Some(&a) = fa.get(i) {
                ri -= a;
                big(&mut force, a.abs());
            }
            big(&mut roundoff, scale);
            r[i] = ri;
        }
        Ok(ResidualScale {
            force,
            roundoff: roundoff.max(force),
        })
    }

    fn factor_tangent(&mut self, c: TangentCoefficients) -> Result<(), FemError> {
        self.factor(c, None)
    }

    fn factor_and_solve_tangent(
        &mut self,
        c: TangentCoefficients,
        rhs: &mut [f64],
    ) -> Result<(), FemError> {
        self.factor(c, Some(rhs))
    }

    fn solve_tangent(&mut self, rhs: &mut [f64]) {
        let w = &mut *self.work;
        w.lu.solve_in_place(rhs);
        w.apply_sherman_morrison(rhs);
    }

    fn solve_mass(&mut self, rhs: &mut [f64]) {
        self.work.solve_mass(rhs);
    }

    fn holds_tangent(&self, c: TangentCoefficients) -> bool {
        self.work.factored_for == Some(c)
    }
}

impl Model {
    fn check_state(&self, u: &[f64], v: &[f64]) -> Result<(), FemError> {
        if u.len() != self.ndof || v.len() != self.ndof {
            return Err(FemError::InvalidParameter {
                name: "state length".into(),
                value: format!("({}, {})", u.len(), v.len()),
                allowed: format!("{} (the model's DOF count)", self.ndof),
            });
        }
        Ok(())
    }

    /// Every non-inertial, non-external force at `(u, u̇)`:
    /// $C\dot u + (K_L + K_b)u + N(u)Gu - f_a(u, \dot u)$.
    pub fn internal_force(&self, u: &[f64], v: &[f64]) -> Result<Vec<f64>, FemError> {
        self.at_state(u, v, |_, r| Ok(r))
    }

    /// The residual at `(u, u̇)` with no acceleration and no external load (the internal
    /// force), in a fresh workspace, handed to `then` with the system it leaves loaded.
    fn at_state<T>(
        &self,
        u: &[f64],
        v: &[f64],
        then: impl FnOnce(&mut FemDynamics<'_>, Vec<f64>) -> Result<T, FemError>,
    ) -> Result<T, FemError> {
        self.check_state(u, v)?;
        let mut work = Workspace::new(self)?;
        let mut system = FemDynamics {
            model: self,
            work: &mut work,
        };
        let zero = vec![0.0; self.ndof];
        let mut r = vec![0.0; self.ndof];
        system.residual(u, v, &zero, &mut r)?;
        then(&mut system, r)
    }

    /// Dense Jacobians $(\partial/\partial u, \partial/\partial\dot u)$ of
    /// [`Model::internal_force`], built by the same code as the Newton tangent (banded part plus
    /// the rank-one stiffening term), for verification against finite differences.
    pub fn internal_force_jacobians(
        &self,
        u: &[f64],
        v: &[f64],
    ) -> Result<(Mat<f64>, Mat<f64>), FemError> {
        self.at_state(u, v, |system, _| self.jacobians_loaded(system))
    }

    /// [`Model::internal_force_jacobians`] of the state `system` was loaded at.
    fn jacobians_loaded(
        &self,
        system: &mut FemDynamics<'_>,
    ) -> Result<(Mat<f64>, Mat<f64>), FemError> {
        let mut jac = |c: TangentCoefficients| -> Result<Mat<f64>, FemError> {
            system.assemble_tangent(c)?;
            let w = &*system.work;
            let mut m = w.lu.to_dense_loaded();
            if w.sm_alpha != 0.0 {
                for j in 0..self.ndof {
                    for i in 0..self.ndof {
                        m[(i, j)] += w.sm_alpha * w.sm_g[i] * w.sm_g[j];
                    }
                }
            }
            Ok(m)
        };
        let du = jac(TangentCoefficients {
            mass: 0.0,
            damping: 0.0,
            stiffness: 1.0,
        })?;
        let dv = jac(TangentCoefficients {
            mass: 0.0,
            damping: 1.0,
            stiffness: 0.0,
        })?;
        Ok((du, dv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ClampMethod, ModelConfig};

    // Reference: the plain element-by-element loop of piston theory (each element's seven
    // points in order through `PistonLaw::pressure`, loads added element by element), which the
    // grouped kernels promise to reproduce bit for bit, for a mesh whose last group is partial
    // (22 = 5·4 + 2 elements) and both clamp treatments.
    #[test]
    fn grouped_piston_kernel_equals_element_loop() {
        for clamp in [ClampMethod::Penalty, ClampMethod::Eliminate] {
            let mut cfg = ModelConfig::default();
            cfg.beam.elements = 22;
            cfg.beam.clamp = clamp;
            cfg.aero.enabled = true;
            cfg.aero.lambda = Some(600.0);
            cfg.aero.mu = Some(0.1);
            let model = Model::new(&cfg).unwrap();
            let n = model.ndof;
            // A state with slopes of a few percent, as on the limit cycle.
            let u: Vec<f64> = (0..n).map(|i| 2e-3 * (0.9 * i as f64).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| 0.5 * (1.7 * i as f64).cos()).collect();
            let mut work = Workspace::new(&model).unwrap();
            let mut system = FemDynamics {
                model: &model,
                work: &mut work,
            };
            system.piston_force(&u, &v).unwrap();
            let full_u = model.expand(&u);
            let full_v = model.expand(&v);
            let law = model.piston.as_ref().unwrap();
            let t = &model.table;
            let mut fa = vec![0.0; full_u.len()];
            for e in 0..model.elements {
                let mut fe = [0.0; 4];
                for g in 0..7 {
                    let (s, nv) = (&t.slopes[g], &t.values[g]);
                    let ue = &full_u[2 * e..2 * e + 4];
                    let ve = &full_v[2 * e..2 * e + 4];
                    let wx = s[0] * ue[0] + s[1] * ue[1] + s[2] * ue[2] + s[3] * ue[3];
                    let wt = nv[0] * ve[0] + nv[1] * ve[1] + nv[2] * ve[2] + nv[3] * ve[3];
                    let (p, dp) = law.pressure(law.normal_mach(wx, wt)).unwrap();
                    assert_eq!(system.work.dp[dp_index(e, g)], dp, "p_a' at ({e}, {g})");
                    let pw = p * t.weights[g];
                    for k in 0..4 {
                        fe[k] += pw * nv[k];
                    }
                }
                for k in 0..4 {
                    fa[2 * e + k] += fe[k];
                }
            }
            assert_eq!(system.work.fa_full, fa, "{clamp:?}");
        }
    }
}
