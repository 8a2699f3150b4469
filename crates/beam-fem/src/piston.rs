//! Piston-theory aerodynamics (paper §II.A, DESIGN.md "The model" 5).
//!
//! Full nonlinear piston theory, with the sign that makes the $\dot w$ term damp (flow from the
//! root to the tip):
//!
//! $$p_a = -p_\infty\left[\left(1 + \tfrac{\gamma-1}{2} M_n\right)^{2\gamma/(\gamma-1)} - 1\right],
//!   \qquad M_n = M_\infty w_x + \dot w / a_\infty .$$
//!
//! Its first-order expansion is $p_a \approx -\gamma p_\infty M_n = -\rho_\infty a_\infty^2
//! (M_\infty w_x + \dot w/a_\infty)$ (the `linear` theory option).
//!
//! Flow parameters come either dimensionally ($p_\infty$, $a_\infty$, $M_\infty$, $\gamma$) or
//! in Dowell's nondimensional form, read as
//!
//! $$\beta = \sqrt{M_\infty^2 - 1},\quad q = \frac{\lambda \beta D}{2L^3},\quad
//!   \rho_\infty = \frac{\mu \rho_m h}{L},\quad U = \sqrt{2q/\rho_\infty},\quad
//!   a_\infty = U/M_\infty,\quad p_\infty = \rho_\infty a_\infty^2/\gamma.$$
//!
//! With this reading the linear aerodynamic stiffness is $(2q/M_\infty) \int\phi\phi_x^\top =
//! (\beta/M_\infty)\,(\lambda D/L^3)\int\phi\phi_x^\top$: plain piston theory has $2q/M_\infty$
//! where Dowell's linear theory has $2q/\beta$ (0.8 % apart at $M_\infty = 8$).
//! [`FlowParameters::lambda_piston`] reports the effective λ the FE model sees.

use crate::config::{AeroConfig, BeamConfig, PistonTheory};
use crate::element::GaussTable;
use crate::FemError;
use lti::isa::Isa;
use serde::Serialize;

/// Every flow quantity, derived from whichever reading the configuration uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlowParameters {
    /// Free-stream Mach number M∞.
    pub mach: f64,
    /// Ratio of specific heats γ.
    pub gamma: f64,
    /// β = √(M∞² − 1).
    pub beta: f64,
    /// Static pressure p∞ in Pa.
    pub p_inf: f64,
    /// Speed of sound a∞ in m/s.
    pub a_inf: f64,
    /// Density ρ∞ = γ p∞ / a∞² in kg/m³.
    pub rho_inf: f64,
    /// Dynamic pressure q = ½ ρ∞ U² in Pa.
    pub dynamic_pressure: f64,
    /// Flow speed U = M∞ a∞ in m/s.
    pub velocity: f64,
    /// Dowell's flow parameter λ = 2 q L³ / (β D).
    pub lambda: f64,
    /// Mass ratio μ = ρ∞ L / (ρ_m h).
    pub mu: f64,
    /// λ seen by the linearized piston-theory model: 2 q L³ / (M∞ D) = λ β / M∞.
    pub lambda_piston: f64,
}

/// Derive the flow quantities of `aero` on `beam` (either reading, see the module docs).
pub fn flow_parameters(aero: &AeroConfig, beam: &BeamConfig) -> Result<FlowParameters, FemError> {
    let mut check = aero.clone();
    check.enabled = true;
    check.validate()?;
    let (p_inf, a_inf, rho_inf) = match (aero.lambda, aero.mu, aero.p_inf, aero.a_inf) {
        (Some(lambda), Some(mu), _, _) => return Ok(dowell_flow(aero, beam, lambda, mu)),
        (_, _, Some(p), Some(a)) => (p, a, aero.gamma * p / (a * a)),
        _ => unreachable!("validate() accepts only the two complete readings"),
    };
    Ok(complete_flow(aero, beam, p_inf, a_inf, rho_inf))
}

/// The flow of the nondimensional reading at Dowell's `lambda` and mass ratio `mu` (M∞, γ of
/// `aero`), unchecked: the caller has validated `aero` and `lambda ≥ 0` (the simulator calls
/// it at every substep of an `aero.lambda_schedule`, so it allocates nothing).
pub(crate) fn dowell_flow(
    aero: &AeroConfig,
    beam: &BeamConfig,
    lambda: f64,
    mu: f64,
) -> FlowParameters {
    let (d, l3, beta) = scales(aero, beam);
    let (mach, gamma) = (aero.mach, aero.gamma);
    let q = lambda * beta * d / (2.0 * l3);
    let rho = mu * beam.mass_per_length() / beam.length;
    let u = (2.0 * q / rho).sqrt();
    let a = u / mach;
    complete_flow(aero, beam, rho * a * a / gamma, a, rho)
}

/// `(D, L³, β)`: the scales of Dowell's λ = 2qL³/(βD).
fn scales(aero: &AeroConfig, beam: &BeamConfig) -> (f64, f64, f64) {
    let mach = aero.mach;
    (
        beam.bending_stiffness(),
        beam.length.powi(3),
        (mach * mach - 1.0).sqrt(),
    )
}

/// Every derived quantity from `(p∞, a∞, ρ∞)`.
fn complete_flow(
    aero: &AeroConfig,
    beam: &BeamConfig,
    p_inf: f64,
    a_inf: f64,
    rho_inf: f64,
) -> FlowParameters {
    let (d, l3, beta) = scales(aero, beam);
    let (mach, gamma) = (aero.mach, aero.gamma);
    let velocity = mach * a_inf;
    let q = 0.5 * rho_inf * velocity * velocity;
    FlowParameters {
        mach,
        gamma,
        beta,
        p_inf,
        a_inf,
        rho_inf,
        dynamic_pressure: q,
        velocity,
        lambda: 2.0 * q * l3 / (beta * d),
        mu: rho_inf * beam.length / beam.mass_per_length(),
        lambda_piston: 2.0 * q * l3 / (mach * d),
    }
}

/// The local pressure law $p_a(M_n)$ and its derivative.
#[derive(Debug, Clone, Copy)]
pub struct PistonLaw {
    p_inf: f64,
    /// M∞ (multiplies w_x).
    pub mach: f64,
    /// 1/a∞ (multiplies ẇ); zero when there is no flow.
    pub inv_a_inf: f64,
    gamma: f64,
    kappa: f64,
    exponent: f64,
    /// `Some(k)` when 2γ/(γ−1) is an integer (γ = 1.4 gives 7): `powi` is exact and much
    /// cheaper than `powf` in the time loop.
    integer_exponent: Option<i32>,
    linear: bool,
}

impl PistonLaw {
    pub fn new(flow: &FlowParameters, theory: PistonTheory) -> Self {
        let exponent = 2.0 * flow.gamma / (flow.gamma - 1.0);
        let rounded = exponent.round();
        let integer_exponent =
            ((exponent - rounded).abs() < 1e-12 && rounded.abs() < 64.0).then_some(rounded as i32);
        Self {
            p_inf: flow.p_inf,
            mach: flow.mach,
            inv_a_inf: if flow.a_inf > 0.0 {
                1.0 / flow.a_inf
            } else {
                0.0
            },
            gamma: flow.gamma,
            kappa: 0.5 * (flow.gamma - 1.0),
            exponent,
            integer_exponent,
            linear: theory == PistonTheory::Linear,
        }
    }

    /// True when the law is affine in $M_n$ (first-order theory or no flow).
    pub fn is_linear(&self) -> bool {
        self.linear || self.p_inf == 0.0
    }

    /// Local Mach number $M_n = M_\infty w_x + \dot w/a_\infty$.
    #[inline]
    pub fn normal_mach(&self, slope: f64, velocity: f64) -> f64 {
        self.mach * slope + self.inv_a_inf * velocity
    }

    /// $(p_a, \mathrm{d}p_a/\mathrm{d}M_n)$. `None` when the base $1 + \frac{\gamma-1}{2}M_n$ of
    /// the power is not positive (the expansion-side limit of piston theory: the flow would
    /// expand to vacuum), where the formula has no meaning.
    #[inline]
    pub fn pressure(&self, mn: f64) -> Option<(f64, f64)> {
        if self.linear {
            let k = -self.p_inf * self.gamma;
            return Some((k * mn, k));
        }
        let base = 1.0 + self.kappa * mn;
        if base <= 0.0 || !base.is_finite() {
            return None;
        }
        let pm1 = match self.integer_exponent {
            // γ = 1.4 (air): (1 + M_n/5)^7, the paper's case, spelled out.
            Some(7) => {
                let b3 = base * base * base;
                b3 * b3
            }
            Some(k) => int_power(base, k - 1),
            None => base.powf(self.exponent - 1.0),
        };
        let x = self.kappa * mn;
        let excess = match self.integer_exponent {
            Some(7) => seventh_power_excess(x),
            _ => (self.exponent * x.ln_1p()).exp_m1(),
        };
        let p = -self.p_inf * excess;
        let dp = -self.p_inf * self.exponent * self.kappa * pm1;
        Some((p, dp))
    }
}

/// The law of a diatomic gas (γ = 1.4, 2γ/(γ−1) = 7) in the form the time loop evaluates:
/// $p_a = -p_\infty(b^7 - 1)$, $p_a' = -p_\infty \cdot 7 \cdot \kappa\, b^6$ with
/// $b = 1 + \kappa M_n$, $\kappa = (\gamma-1)/2$: the same operations, in the same order, as
/// [`PistonLaw::pressure`], so the results are bit for bit the same.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SeventhPowerLaw {
    mach: f64,
    inv_a_inf: f64,
    kappa: f64,
    p_inf: f64,
    /// $-p_\infty \cdot 7 \cdot \kappa$, evaluated left to right as in [`PistonLaw::pressure`].
    derivative: f64,
}

impl PistonLaw {
    /// The γ = 1.4 fast path of the full theory, when it applies.
    pub(crate) fn seventh_power(&self) -> Option<SeventhPowerLaw> {
        (!self.linear && self.integer_exponent == Some(7)).then(|| SeventhPowerLaw {
            mach: self.mach,
            inv_a_inf: self.inv_a_inf,
            kappa: self.kappa,
            p_inf: self.p_inf,
            derivative: -self.p_inf * self.exponent * self.kappa,
        })
    }
}

/// Elements per group of the element kernels ([`SeventhPowerLaw::element_loads`],
/// [`element_tangents`]): the kernels run the same arithmetic on `LANES` elements side by side,
/// which vectorizes and hides the latency of each element's dependency chains.
pub(crate) const LANES: usize = 4;

/// Position of $p_a'$ of element `e` at Gauss point `g` in the grouped layout: groups of
/// [`LANES`] elements, point-major inside a group (`[group][g][lane]`).
#[inline]
pub(crate) fn dp_index(e: usize, g: usize) -> usize {
    (e / LANES * 7 + g) * LANES + e % LANES
}

impl SeventhPowerLaw {
    /// Piston-theory loads $f_e = \sum_g w_g p_a(M_{n,g}) N_g$ of the [`LANES`] elements
    /// `e0..e0 + LANES` (`e0` a multiple of `LANES`), and $p_a'(M_{n,g})$ into the group's
    /// block of the [`dp_index`] layout; `u`, `v` are full-DOF vectors, padded so that every
    /// element of the group has its four DOFs `2e..2e + 4`. `fe[k][l]` is load `k` of element
    /// `e0 + l`. Each element's arithmetic is the scalar one of the general loop.
    ///
    /// Returns false unless the base $1 + \kappa M_n$ is positive and finite at every point;
    /// the check is conservative (a sum of the bases that overflows also fails it), the caller
    /// then reruns the exact test of [`PistonLaw::pressure`].
    #[inline(always)]
    pub(crate) fn element_loads(
        &self,
        t: &GaussTable,
        u: &[f64],
        v: &[f64],
        e0: usize,
        dp: &mut [f64; 7 * LANES],
        fe: &mut [[f64; LANES]; 4],
    ) -> bool {
        let mut uk = [[0.0; LANES]; 4];
        let mut vk = [[0.0; LANES]; 4];
        for l in 0..LANES {
            for k in 0..4 {
                uk[k][l] = u[2 * (e0 + l) + k];
                vk[k][l] = v[2 * (e0 + l) + k];
            }
        }
        // Smallest base (NaN skipped) and sum of the bases (NaN and ∞ propagate).
        let mut lowest = [f64::INFINITY; LANES];
        let mut sum = [0.0; LANES];
        *fe = [[0.0; LANES]; 4];
        for g in 0..7 {
            let (s, n, wg) = (&t.slopes[g], &t.values[g], t.weights[g]);
            for l in 0..LANES {
                let wx = s[0] * uk[0][l] + s[1] * uk[1][l] + s[2] * uk[2][l] + s[3] * uk[3][l];
                let wt = n[0] * vk[0][l] + n[1] * vk[1][l] + n[2] * vk[2][l] + n[3] * vk[3][l];
                let mn = self.mach * wx + self.inv_a_inf * wt;
                let base = 1.0 + self.kappa * mn;
                lowest[l] = if base < lowest[l] { base } else { lowest[l] };
                sum[l] += base;
                let b3 = base * base * base;
                let pm1 = b3 * b3;
                let p = -self.p_inf * seventh_power_excess(self.kappa * mn);
                dp[g * LANES + l] = self.derivative * pm1;
                let pw = p * wg;
                for k in 0..4 {
                    fe[k][l] += pw * n[k];
                }
            }
        }
        (0..LANES).all(|l| lowest[l] > 0.0 && sum[l].is_finite())
    }
}

/// Piston-theory element tangents of the [`LANES`] elements of one group from their
/// $p_a'(M_{n,g})$ (`dp`, the group's block of the [`dp_index`] layout):
///
/// $$k_e = \sum_g N_g\, q_g^\top,\qquad q_g = s_g (c_k N_g' + c_c N_g),\quad
///   s_g = -p_a'(M_{n,g})\, w_g,$$
///
/// with $c_k$ = (tangent stiffness coefficient)·M∞ and $c_c$ = (damping coefficient)/a∞.
/// `ke[l]` is the column-major 4×4 tangent of element `l` of the group (entry `(i, j)` at
/// `4 j + i`). Every entry is summed over the points in the same order, with the same
/// operations, as one element at a time would.
#[inline(always)]
pub(crate) fn element_tangents(
    t: &GaussTable,
    dp: &[f64; 7 * LANES],
    ck: f64,
    cc: f64,
    ke: &mut [[f64; 16]; LANES],
) {
    let mut s1 = [[0.0; LANES]; 7];
    let mut s2 = [[0.0; LANES]; 7];
    for g in 0..7 {
        for l in 0..LANES {
            let s = -dp[g * LANES + l] * t.weights[g];
            s1[g][l] = s * ck;
            s2[g][l] = s * cc;
        }
    }
    for j in 0..4 {
        let mut acc = [[0.0; LANES]; 4];
        for g in 0..7 {
            let (n, sl) = (&t.values[g], &t.slopes[g]);
            let mut q = [0.0; LANES];
            for l in 0..LANES {
                q[l] = s1[g][l] * sl[j] + s2[g][l] * n[j];
            }
            for i in 0..4 {
                for l in 0..LANES {
                    acc[i][l] += n[i] * q[l];
                }
            }
        }
        for l in 0..LANES {
            for i in 0..4 {
                ke[l][4 * j + i] = acc[i][l];
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn element_tangents_avx2(
    t: &GaussTable,
    dp: &[f64; 7 * LANES],
    ck: f64,
    cc: f64,
    ke: &mut [[f64; 16]; LANES],
) {
    element_tangents(t, dp, ck, cc, ke)
}

// The `_avx2` functions are deliberate twins of the portable entry points: the same signature
// and the same inlined kernel body, compiled once more under `target_feature(avx2, fma)` so the
// dispatch can pick the vectorized build at run time (`duplicates` lists the pair).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn element_loads_avx2(
    law: &SeventhPowerLaw,
    t: &GaussTable,
    u: &[f64],
    v: &[f64],
    e0: usize,
    dp: &mut [f64; 7 * LANES],
    fe: &mut [[f64; LANES]; 4],
) -> bool {
    law.element_loads(t, u, v, e0, dp, fe)
}

/// [`element_tangents`], compiled for AVX2 when `isa` proves it (`lti::isa`; no AVX-512
/// twin: the AVX2 one runs there).
#[inline]
pub(crate) fn element_tangents_on(
    isa: Isa,
    t: &GaussTable,
    dp: &[f64; 7 * LANES],
    ck: f64,
    cc: f64,
    ke: &mut [[f64; 16]; LANES],
) {
    match isa.at_most_avx2().kind() {
        // SAFETY: an `Isa` of this kind is made only after run-time detection (lti::isa),
        // on a CPU that has AVX2 and FMA.
        #[cfg(target_arch = "x86_64")]
        lti::isa::Kind::Avx2 => unsafe { element_tangents_avx2(t, dp, ck, cc, ke) },
        _ => element_tangents(t, dp, ck, cc, ke),
    }
}

impl SeventhPowerLaw {
    /// [`SeventhPowerLaw::element_loads`], compiled for AVX2 when `isa` proves it.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn element_loads_on(
        &self,
        isa: Isa,
        t: &GaussTable,
        u: &[f64],
        v: &[f64],
        e0: usize,
        dp: &mut [f64; 7 * LANES],
        fe: &mut [[f64; LANES]; 4],
    ) -> bool {
        match isa.at_most_avx2().kind() {
            // SAFETY: an `Isa` of this kind is made only after run-time detection (lti::isa),
            // on a CPU that has AVX2 and FMA.
            #[cfg(target_arch = "x86_64")]
            lti::isa::Kind::Avx2 => unsafe { element_loads_avx2(self, t, u, v, e0, dp, fe) },
            _ => self.element_loads(t, u, v, e0, dp, fe),
        }
    }
}

/// $(1 + x)^7 - 1 = x\,(7 + 21x + 35x^2 + 35x^3 + 21x^4 + 7x^5 + x^6)$ (binomial theorem),
/// evaluated by Horner's rule. The pressure of piston theory is this excess times $-p_\infty$;
/// computed as `b.powi(7) - 1` it would lose all digits of a small $x$ to cancellation (an
/// absolute error $\varepsilon p_\infty$ however small the deflection), so the residual of a
/// nearly undeformed beam could never converge below the Newton tolerance. Here the error is
/// relative: a few ε for small $|x|$, at most ≈ 100 ε as $x \to -1$ (the sum of the terms'
/// magnitudes over the value), and all terms are positive for $x > 0$.
#[inline(always)]
pub(crate) fn seventh_power_excess(x: f64) -> f64 {
    x * (7.0 + x * (21.0 + x * (35.0 + x * (35.0 + x * (21.0 + x * (7.0 + x))))))
}

/// `x^k` by binary powering, inlined (`powi` is an out-of-line libcall in the hot loop).
#[inline]
fn int_power(x: f64, k: i32) -> f64 {
    let (mut base, mut e, mut acc) = (if k < 0 { 1.0 / x } else { x }, k.unsigned_abs(), 1.0);
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2 read nondimensionally: M∞ = 8, λ = 600, μ = 0.1, γ = 1.4.
    fn table2() -> AeroConfig {
        AeroConfig {
            enabled: true,
            lambda: Some(600.0),
            mu: Some(0.1),
            ..AeroConfig::default()
        }
    }

    fn law(theory: PistonTheory) -> PistonLaw {
        let beam = BeamConfig::default();
        let aero = table2();
        PistonLaw::new(&flow_parameters(&aero, &beam).unwrap(), theory)
    }

    /// Reference: the baseline (SSE2) build of the element kernels. The AVX2 twins run the
    /// same operations in the same order (no fused multiply-add is formed), so not a bit of
    /// the loads, derivatives or tangents may differ on any instruction set of this CPU.
    #[test]
    fn element_kernels_identical_bits_for_every_instruction_set() {
        let fast = law(PistonTheory::Full)
            .seventh_power()
            .expect("γ = 1.4: exponent 7");
        let t = crate::element::GaussTable::new(1.0 / 20.0);
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        // a group of LANES elements: 2·LANES + 2 DOFs, deflections of 1e-3 of the length
        let u: Vec<f64> = (0..2 * LANES + 2).map(|_| 1e-3 * next()).collect();
        let v: Vec<f64> = (0..2 * LANES + 2).map(|_| 1e-1 * next()).collect();
        let run = |isa: Isa| {
            let (mut dp, mut fe) = ([0.0; 7 * LANES], [[0.0; LANES]; 4]);
            let ok = fast.element_loads_on(isa, &t, &u, &v, 0, &mut dp, &mut fe);
            let mut ke = [[0.0; 16]; LANES];
            element_tangents_on(isa, &t, &dp, 0.7, 0.3, &mut ke);
            let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (
                ok,
                bits(&dp),
                bits(fe.as_flattened()),
                bits(ke.as_flattened()),
            )
        };
        let baseline = run(Isa::baseline());
        assert!(baseline.0, "positive bases");
        for isa in Isa::supported() {
            assert!(run(isa) == baseline, "{isa:?}");
        }
    }

    // Reference: central difference of the closed-form law, truncation O(δ²) with δ = 1e-6.
    #[test]
    fn pressure_derivative_matches_finite_difference() {
        for theory in [PistonTheory::Full, PistonTheory::Linear] {
            let l = law(theory);
            for &mn in &[-0.5, -0.01, 0.0, 0.2, 1.3] {
                let (_, dp) = l.pressure(mn).unwrap();
                let d = 1e-6;
                let fd =
                    (l.pressure(mn + d).unwrap().0 - l.pressure(mn - d).unwrap().0) / (2.0 * d);
                assert!(
                    (fd - dp).abs() <= 1e-7 * dp.abs(),
                    "{theory:?} {mn}: {fd} vs {dp}"
                );
            }
        }
    }

    // Reference: binary powering equals repeated multiplication (exact for small k).
    #[test]
    fn int_power_exact() {
        // Dyadic values: every product is exact, so any association gives the same bits.
        assert_eq!(int_power(1.5, 6), 11.390625);
        assert_eq!(int_power(1.5, 7), 17.0859375);
        assert_eq!(int_power(2.0, -3), 0.125);
        assert_eq!(int_power(3.0, 0), 1.0);
    }

    // Reference: the powf path and the powi fast path compute the same function (γ = 1.4 → 7).
    #[test]
    fn integer_exponent_fast_path() {
        let l = law(PistonTheory::Full);
        assert_eq!(l.integer_exponent, Some(7));
        let mut slow = l;
        slow.integer_exponent = None;
        for &mn in &[-1.0, 0.3, 2.0] {
            let (a, da) = l.pressure(mn).unwrap();
            let (b, db) = slow.pressure(mn).unwrap();
            assert!((a - b).abs() <= 1e-13 * a.abs().max(1.0));
            assert!((da - db).abs() <= 1e-13 * da.abs());
        }
    }

    // Reference: the Taylor series p = −γ p∞ M_n (1 + 3κ M_n + O(M_n²)) with κ = (γ−1)/2,
    // whose truncation error at |M_n| ≤ 1e-9 is below 1e-17 relative: the pressure of a nearly
    // undeformed beam must be accurate relative to itself (to a few ε), not only to p∞, or the
    // Newton residual of a decaying response stalls above its tolerance. Both the γ = 1.4
    // polynomial and the general expm1/ln1p form are checked.
    #[test]
    fn tiny_deflection_pressure_is_relatively_accurate() {
        let fast = law(PistonTheory::Full);
        let mut general = fast;
        general.integer_exponent = None;
        for l in [fast, general] {
            for &mn in &[1e-9, -3e-12, 2e-15, -1e-18] {
                let (p, _) = l.pressure(mn).unwrap();
                let taylor = -1.4 * l.p_inf * mn * (1.0 + 3.0 * 0.2 * mn);
                assert!(
                    (p - taylor).abs() <= 1e-14 * taylor.abs(),
                    "M_n = {mn}: {p} vs {taylor}"
                );
            }
        }
    }

    // Reference: the first-order expansion p ≈ −γ p∞ M_n (Taylor series at M_n = 0), and
    // the sign: positive slope (w_x > 0) gives a negative (restoring-for-flutter) pressure.
    #[test]
    fn small_mach_limit_and_sign() {
        let full = law(PistonTheory::Full);
        let lin = law(PistonTheory::Linear);
        let mn = 1e-6;
        let (pf, _) = full.pressure(mn).unwrap();
        let (pl, _) = lin.pressure(mn).unwrap();
        assert!(pl < 0.0);
        assert!((pf - pl).abs() <= 1e-5 * pl.abs());
    }

    // Reference: the base 1 + (γ−1)/2 M_n reaches zero at M_n = −2/(γ−1) = −5.
    #[test]
    fn vacuum_limit_is_reported() {
        let l = law(PistonTheory::Full);
        assert!(l.pressure(-5.001).is_none());
        assert!(l.pressure(-4.999).is_some());
    }

    // Reference: the two readings of the paper's Table 2 computed by hand:
    // D = 1e9·0.002³/(12·0.91) = 0.732601 N·m, β = √63, q = 600·√63·D/2 = 1744.5 Pa,
    // ρ∞ = 0.1·0.002 = 2e-4 kg/m³, U = √(2q/ρ∞) = 4176.7 m/s, a∞ = U/8, p∞ = ρ∞a∞²/1.4 = 38.95 Pa.
    #[test]
    fn table2_reading() {
        let beam = BeamConfig::default();
        let aero = table2();
        let f = flow_parameters(&aero, &beam).unwrap();
        let d = 1e9 * 0.002_f64.powi(3) / (12.0 * 0.91);
        let q = 600.0 * 63.0_f64.sqrt() * d / 2.0;
        assert!((f.dynamic_pressure - q).abs() < 1e-10 * q);
        assert!((f.lambda - 600.0).abs() < 1e-10);
        assert!((f.mu - 0.1).abs() < 1e-12);
        let u = (2.0 * q / 2e-4_f64).sqrt();
        assert!((f.velocity - u).abs() < 1e-9 * u);
        let p = 2e-4 * (u / 8.0).powi(2) / 1.4;
        assert!((f.p_inf - p).abs() < 1e-10 * p);
        assert!((f.lambda_piston - 600.0 * 63.0_f64.sqrt() / 8.0).abs() < 1e-9);
        // The dimensional reading round-trips.
        let dim = AeroConfig {
            enabled: true,
            lambda: None,
            mu: None,
            p_inf: Some(f.p_inf),
            a_inf: Some(f.a_inf),
            ..AeroConfig::default()
        };
        let g = flow_parameters(&dim, &beam).unwrap();
        assert!((g.lambda - 600.0).abs() < 1e-9 && (g.mu - 0.1).abs() < 1e-12);
    }
}
