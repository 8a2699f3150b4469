//! Continuous-time H∞ sub-optimal central controller at a fixed γ by two CAREs with
//! indefinite weights (Glover & Doyle 1988; Zhou, Doyle & Glover, *Robust and Optimal
//! Control*, 1996, the output-feedback H∞ chapters, with the cross terms `D₁₂ᵀC₁`,
//! `B₁D₂₁ᵀ` kept; the route of SLICOT SB10FD, written from the formulas), and a bisection
//! on it.
//!
//! Used by the ε-series of continuous plants ([`crate::hinfsyn`](mod@crate::hinfsyn)) where
//! the Cayley route's central controllers at small ε lose the digits they need (COMPleib
//! NN3, ROC4: the mapped controllers' poles grow like `1/ε` and their map back has relative
//! errors `ε_mach |s|/ω₀`); here nothing is mapped.
//!
//! For `D₁₁ = 0`, `D₂₂ = 0`, `R₁₂ = D₁₂ᵀD₁₂ > 0` and `R₂₁ = D₂₁D₂₁ᵀ > 0` (a regularized
//! problem): with `B = [B₁ B₂]`, `D₁ = [D₁₁ D₁₂]`, the X-equation is the CARE
//! $$ A^\top X + X A - (X B + C_1^\top D_1) R^{-1} (B^\top X + D_1^\top C_1) + C_1^\top C_1 = 0,
//!    \qquad R = D_1^\top D_1 - \mathrm{diag}(\gamma^2 I, 0), $$
//! the Y-equation the same on the dual plant `(Aᵀ, [C₁ᵀ C₂ᵀ], B₁ᵀ, [D₁₁ᵀ D₂₁ᵀ])`. γ is
//! admissible when both have stabilizing solutions `X ⪰ 0`, `Y ⪰ 0` and `ρ(XY) < γ²`; then
//! the central controller (`u = K y`)
//! $$ F = -R_{12}^{-1}(D_{12}^\top C_1 + B_2^\top X),\quad
//!    L = -(B_1 D_{21}^\top + Y C_2^\top) R_{21}^{-1},\quad Z = (I - \gamma^{-2} Y X)^{-1}, $$
//! $$ A_K = A + \gamma^{-2} B_1 B_1^\top X + B_2 F + Z L (C_2 + \gamma^{-2} D_{21} B_1^\top X),
//!    \quad B_K = -Z L,\quad C_K = F,\quad D_K = 0 $$
//! stabilizes the loop with `‖T_zw‖∞ < γ` (the formulas of the normalized plant
//! `D₁₂ᵀD₁₂ = I`, `D₂₁D₂₁ᵀ = I` written back in the plant's own `u`, `y` scaling).
#![allow(non_snake_case)]
// `!(x > 0.0)` on purpose: a NaN margin must reject γ, not accept it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::discrete_riccati::{psd_ok, Conditioning};
use crate::linalg::{eye, hcat, scale, solve, spectral_radius, sym, tr, zeros};
use crate::plant::{GeneralizedPlant, PlantBlocks};
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

/// True when the plant is in the class of this module: continuous, `D₁₁ = 0`, `D₂₂ = 0`,
/// `D₁₂` of full column rank and `D₂₁` of full row rank.
pub fn applies(p: &GeneralizedPlant) -> bool {
    let b = p.blocks();
    !p.sys.is_discrete()
        && b.d11.norm_l2() == 0.0
        && b.d22.norm_l2() == 0.0
        && crate::regularize::is_regular(p)
}

fn not_admissible(gamma: f64, reason: impl Into<String>) -> HinfError {
    HinfError::NotAdmissible {
        gamma,
        reason: reason.into(),
    }
}

/// A stabilizing, positive semidefinite solution of the X-equation of the blocks `q`
/// (`A, B₁, B₂, C₁, D₁₁, D₁₂`; the Y-equation is that of the dual's) at γ (module docs),
/// with its closed-loop margin `−max Re λ / max |λ|` and residual.
fn x_equation(which: &str, q: &PlantBlocks, gamma: f64) -> Result<(Mat<f64>, f64, f64), HinfError> {
    let (A, B1, B2, C1, D11, D12) = (&q.a, &q.b1, &q.b2, &q.c1, &q.d11, &q.d12);
    let B = hcat(B1, B2);
    let D1 = hcat(D11, D12);
    let mut R = tr(D1.as_ref()) * &D1;
    for i in 0..B1.ncols() {
        R[(i, i)] -= gamma * gamma;
    }
    let Q = tr(C1.as_ref()) * C1;
    let S = tr(C1.as_ref()) * &D1;
    let sol = lti::care(
        A.as_ref(),
        B.as_ref(),
        sym(&Q).as_ref(),
        sym(&R).as_ref(),
        Some(S.as_ref()),
    )
    .map_err(|e| not_admissible(gamma, format!("{which}-equation: {e}")))?;
    psd_ok(which, &sol.x, gamma)?;
    let rho = sol
        .closed_loop_poles
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    let abscissa = sol
        .closed_loop_poles
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let margin = if rho > 0.0 { -abscissa / rho } else { 1.0 };
    Ok((sol.x, margin, sol.residual))
}

/// The central controller at γ (module docs) and its conditioning; `NotAdmissible` when γ
/// is not (or the Riccati solves fail). The plant must satisfy [`applies`].
pub fn central_controller(
    p: &GeneralizedPlant,
    gamma: f64,
) -> Result<(StateSpace, Conditioning), HinfError> {
    let blocks = p.blocks();
    let (X, xm, xr) = x_equation("X", &blocks, gamma)?;
    let t = |m: &Mat<f64>| tr(m.as_ref());
    // the dual plant (inputs and outputs exchanged): its X-equation is the Y-equation
    let dual = PlantBlocks {
        a: t(&blocks.a),
        b1: t(&blocks.c1),
        b2: t(&blocks.c2),
        c1: t(&blocks.b1),
        c2: t(&blocks.b2),
        d11: t(&blocks.d11),
        d12: t(&blocks.d21),
        d21: t(&blocks.d12),
        d22: t(&blocks.d22),
    };
    let (Y, ym, yr) = x_equation("Y", &dual, gamma)?;
    let PlantBlocks {
        a,
        b1,
        b2,
        c1,
        c2,
        d12,
        d21,
        ..
    } = blocks;
    let g2 = gamma * gamma;
    let YX = &Y * &X;
    let rho = spectral_radius(&YX).ok_or(HinfError::EigenFailure)?;
    let coupling_margin = 1.0 - rho / g2;
    if !(coupling_margin > 0.0) {
        return Err(not_admissible(
            gamma,
            format!("coupling condition fails: rho(XY) = {rho:e} >= gamma^2 = {g2:e}"),
        ));
    }
    let n = a.nrows();
    let R12 = tr(d12.as_ref()) * &d12;
    let R21 = &d21 * tr(d21.as_ref());
    let singular = |what: &str| not_admissible(gamma, format!("{what} is singular"));
    // F = −R₁₂⁻¹(D₁₂ᵀC₁ + B₂ᵀX), Lᵀ = −R₂₁⁻¹(D₂₁B₁ᵀ + C₂Y)
    let F = scale(
        &solve(&R12, &(tr(d12.as_ref()) * &c1 + tr(b2.as_ref()) * &X))
            .ok_or_else(|| singular("D12' D12"))?,
        -1.0,
    );
    let Lt =
        solve(&R21, &(&d21 * tr(b1.as_ref()) + &c2 * &Y)).ok_or_else(|| singular("D21 D21'"))?;
    let L = scale(&tr(Lt.as_ref()), -1.0);
    let Zinv = &eye(n) - scale(&YX, 1.0 / g2);
    let ZL = solve(&Zinv, &L).ok_or_else(|| singular("I - Y X / gamma^2"))?;
    let worst = scale(&(tr(b1.as_ref()) * &X), 1.0 / g2); // γ⁻² B₁ᵀX
    let Ak = &a + &b1 * &worst + &b2 * &F + &ZL * (&c2 + &d21 * &worst);
    let Bk = scale(&ZL, -1.0);
    let Dk = zeros(F.nrows(), c2.nrows());
    let k = StateSpace::new(Ak, Bk, F, Dk, p.sys.sample_time)?;
    let conditioning = Conditioning {
        r3: crate::linalg::rcond(&R12),
        v21: crate::linalg::rcond(&R21),
        x_closed_loop_margin: xm,
        y_closed_loop_margin: ym,
        x_residual: xr,
        y_residual: yr,
        coupling_margin,
        im2_plus_dkhat_d22: crate::linalg::rcond(&Zinv),
        ..Conditioning::default()
    };
    Ok((k, conditioning))
}

/// What [`bisect`] found: the central controller at the upper end of its bracket.
pub struct Bisection {
    pub controller: StateSpace,
    pub conditioning: Conditioning,
    /// `(lo, hi]`: `hi` admissible, `lo` rejected (or the caller's proven bound).
    pub bracket: (f64, f64),
    pub iterations: usize,
}

/// Bisection (geometric) on γ between `lo` (a bound below γ_opt) and `hi` (which must be
/// admissible) until `hi − lo ≤ rel_tol · hi`: admissibility is monotone in γ (every
/// γ > γ_opt is admissible, [`central_controller`] at each).
pub fn bisect(
    p: &GeneralizedPlant,
    lo: f64,
    hi: f64,
    rel_tol: f64,
) -> Result<Bisection, HinfError> {
    let (mut controller, mut conditioning) = central_controller(p, hi)?;
    let (mut lo, mut hi) = (lo.max(hi * 1e-12), hi);
    let mut iterations = 1;
    while hi - lo > rel_tol * hi {
        let g = (lo * hi).sqrt();
        iterations += 1;
        match central_controller(p, g) {
            Ok((k, c)) => {
                (controller, conditioning) = (k, c);
                hi = g;
            }
            Err(HinfError::NotAdmissible { .. }) => lo = g,
            Err(e) => return Err(e),
        }
    }
    Ok(Bisection {
        controller,
        conditioning,
        bracket: (lo, hi),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (independent method): the discrete route of `hinfsyn` (Cayley map, DAREs)
    // on the same regular first-order plant P = 1/(s + 1), z = [x; u], y = x + v; and the
    // loop's own H∞ norm (lti's level set): the central controller at γ has ‖T_zw‖∞ < γ,
    // tending to γ as γ → γ_opt.
    #[test]
    fn central_controller_meets_its_gamma_on_a_first_order_plant() {
        let sys = StateSpace::new(
            faer::mat![[-1.0]],
            faer::mat![[1.0, 0.0, 1.0]],
            faer::mat![[1.0], [0.0], [1.0]],
            faer::mat![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
            lti::SampleTime::Continuous,
        )
        .unwrap();
        let p = GeneralizedPlant::new(sys, 1, 1).unwrap();
        assert!(applies(&p));
        let b = bisect(&p, 0.1, 10.0, 1e-8).unwrap();
        let g = b.bracket.1;
        let cl = p.close_loop(&b.controller).unwrap();
        let h = lti::hinf_norm(&cl, 1e-10).unwrap();
        // the central controller at γ has ‖T‖∞ < γ; at γ → γ_opt it tends to γ_opt
        assert!(h.value < g * (1.0 + 1e-6), "{} vs {g}", h.value);
        assert!(h.value > g * (1.0 - 1e-3), "{} vs {g}", h.value);
        // and the γ_opt of this plant agrees with the discrete route's (Cayley) hinfsyn
        let r = crate::hinfsyn(&p.sys, 1, 1, &crate::HinfsynOptions::default()).unwrap();
        assert!(
            (r.gamma_bracket.1 - g).abs() < 1e-5 * g,
            "{} vs {g}",
            r.gamma_bracket.1
        );
    }
}
