//! Frequency-domain lower bound of the full-information level: the γ below which the
//! X-equation of [`crate::discrete_riccati`] has no admissible solution.
//!
//! With `G(z) = [G₁ G₂] = C₁(zI − A)⁻¹[B₁ B₂] + [D₁₁ D₁₂]` (`w, u → z`), an admissible
//! stabilizing `X` at level γ, with its gain `K` and
//! `R(X) = D₁ᵀD₁ − diag(γ²I, 0) + BᵀXB`, factors the Popov function on the unit circle,
//! $$ \Phi_\gamma(z) = G(z)^{\mathsf H} G(z) - \operatorname{diag}(\gamma^2 I, 0)
//!    = W(z)^{\mathsf H} R(X) W(z), \qquad W(z) = I + K (zI - A)^{-1} B, $$
//! with `W(e^{jθ})` invertible (its zeros are the stable closed-loop poles). `R(X)` has
//! `m₂` positive (`R₃ > 0`) and `m₁` negative (`∇ < 0`) eigenvalues, so `Φ_γ(e^{jθ})` must
//! have that inertia at every θ. Where `G₂(e^{jθ})` has full column rank, the Schur
//! complement of `G₂ᴴG₂ > 0` turns this into
//! $$ \gamma > \gamma(\theta) = \sigma_{\max}\big(P_\perp(\theta)\, G_1(e^{j\theta})\big),
//!    \qquad P_\perp = I - G_2 (G_2^{\mathsf H} G_2)^{-1} G_2^{\mathsf H}: $$
//! γ must exceed what the disturbance does in the directions the control cannot reach,
//! frequency by frequency. Every θ thus gives an attained lower bound `γ(θ)` of the
//! full-information level and of γ_opt (no controller, however informed, does better).
//! When the X-equation is lost because a reciprocal pair of symplectic eigenvalues meets on
//! the unit circle (the usual way on lightly damped plants), that happens at
//! `sup_θ γ(θ)`, at the angle where the pair meets; so the γ search starts from the peak of
//! `γ(θ)` and, when the X-equation is admissible just above it, needs no bisection for
//! this part of the problem.

use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// An attained value of `γ(θ)` (see the module docs) and its angle θ ∈ [0, π].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullInformationBound {
    pub gamma: f64,
    pub theta: f64,
}

/// `γ(θ)` for the plant blocks, or `None` where `G₂(e^{jθ})` is rank deficient (no bound
/// there) or a solve fails (`e^{jθ}` a pole).
struct Popov<'a> {
    a: &'a Mat<f64>,
    /// `[B₁ B₂]`
    b: Mat<f64>,
    c1: &'a Mat<f64>,
    /// `[D₁₁ D₁₂]`
    d1: Mat<f64>,
    m1: usize,
}

impl Popov<'_> {
    fn gamma_at(&self, theta: f64) -> Option<f64> {
        let n = self.a.nrows();
        let z = c64::new(theta.cos(), theta.sin());
        let za = Mat::<c64>::from_fn(n, n, |i, j| {
            let v = c64::new(-self.a[(i, j)], 0.0);
            if i == j {
                v + z
            } else {
                v
            }
        });
        let rhs = Mat::<c64>::from_fn(n, self.b.ncols(), |i, j| c64::new(self.b[(i, j)], 0.0));
        let x = za.partial_piv_lu().solve(&rhs);
        if !x.is_all_finite() {
            return None;
        }
        let p1 = self.c1.nrows();
        let ncols = self.b.ncols();
        let g = Mat::<c64>::from_fn(p1, ncols, |i, j| {
            let mut s = c64::new(self.d1[(i, j)], 0.0);
            for k in 0..n {
                s += x[(k, j)] * self.c1[(i, k)];
            }
            s
        });
        let (m1, m2) = (self.m1, ncols - self.m1);
        let g1 = g.as_ref().submatrix(0, 0, p1, m1).to_owned();
        if m2 == 0 {
            return g1.singular_values().ok()?.first().copied();
        }
        let g2 = g.as_ref().submatrix(0, m1, p1, m2).to_owned();
        // P⊥G₁ = G₁ − Q(QᴴG₁) with the thin Q of G₂ (orthogonal projection, no normal
        // equations); refused when G₂ is nearly rank deficient (pivot ratio of its R below
        // 1e-8, where the projection's rounding, ~ε·cond(G₂), could reach 1e-8 of the value)
        let qr = g2.qr();
        let r = qr.thin_R();
        let rmax = (0..m2).map(|i| r[(i, i)].norm()).fold(0.0, f64::max);
        let rmin = (0..m2)
            .map(|i| r[(i, i)].norm())
            .fold(f64::INFINITY, f64::min);
        if rmin.is_nan() || rmin <= 1e-8 * rmax {
            return None;
        }
        let q = qr.compute_thin_Q();
        let proj = &g1 - &q * (q.adjoint() * &g1);
        proj.singular_values().ok()?.first().copied()
    }
}

impl<'a> Popov<'a> {
    fn new(b: &'a crate::plant::PlantBlocks, m1: usize) -> Self {
        Popov {
            a: &b.a,
            b: crate::linalg::hcat(&b.b1, &b.b2),
            c1: &b.c1,
            d1: crate::linalg::hcat(&b.d11, &b.d12),
            m1,
        }
    }
}

/// `γ(θ) = σ_max(P⊥G₁)(e^{jθ})` of the module docs at each angle of `thetas` (`None` where
/// `G₂(e^{jθ})` is rank deficient or `e^{jθ}` is a pole): every value is a lower bound of
/// the full-information level of the (discrete) plant, hence of γ_opt.
pub fn full_information_levels(p: &GeneralizedPlant, thetas: &[f64]) -> Vec<Option<f64>> {
    let b = p.blocks();
    let popov = Popov::new(&b, p.nw());
    thetas.iter().map(|&t| popov.gamma_at(t)).collect()
}

/// Brent's maximization of `f` on `[lo, hi]` (which must bracket a local maximum), from the
/// interior point `x0` with value `f0`: parabolic interpolation through the three best
/// points when it is well inside the bracket and shrinks the step, golden section
/// otherwise (Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 5),
/// until the bracket is `1e-6` of its initial width — the peak is quadratic, so the value
/// is then within ~1e-12 relative of the local maximum. Near a smooth peak the parabolic
/// steps converge superlinearly: ~10 evaluations instead of golden section's ~30.
/// Returns the best point seen.
fn brent_max(f: &impl Fn(f64) -> Option<f64>, lo: f64, hi: f64, x0: f64, f0: f64) -> (f64, f64) {
    const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    let g = |t: f64| -f(t).unwrap_or(0.0); // minimize −f
    let (mut a, mut b) = (lo, hi);
    let tol = 1e-6 * (hi - lo);
    let (mut x, mut w, mut v) = (x0, x0, x0);
    let (mut fx, mut fw, mut fv) = (-f0, -f0, -f0);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if (x - m).abs() <= 2.0 * tol - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let e_old = e;
            e = d;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tol || b - u < 2.0 * tol {
                    d = tol.copysign(m - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= m { a - x } else { b - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else {
            x + tol.copysign(d)
        };
        let fu = g(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

/// Local maximum of `f` near `t0` (value `v0`) inside `[0, π]`: walk uphill from `t0` in
/// steps `h, 2h, 4h, …` (`h` about the half-width of the resonance there) until the value
/// drops, then Brent's method on the last three points.
fn local_max(f: &impl Fn(f64) -> Option<f64>, t0: f64, v0: f64, h: f64) -> (f64, f64) {
    let pi = std::f64::consts::PI;
    let at = |t: f64| f(t).unwrap_or(0.0);
    let (tr, tl) = ((t0 + h).min(pi), (t0 - h).max(0.0));
    let (vr, vl) = (at(tr), at(tl));
    if vr <= v0 && vl <= v0 {
        return brent_max(f, tl, tr, t0, v0);
    }
    let (dir, mut prev, mut cur, mut vcur) = if vr > vl {
        (1.0, t0, tr, vr)
    } else {
        (-1.0, t0, tl, vl)
    };
    let mut step = h;
    for _ in 0..40 {
        step *= 2.0;
        let next = (cur + dir * step).clamp(0.0, pi);
        let vnext = at(next);
        if vnext <= vcur || next == cur {
            let (a, b) = if dir > 0.0 {
                (prev, next)
            } else {
                (next, prev)
            };
            return brent_max(f, a, b, cur, vcur);
        }
        prev = cur;
        cur = next;
        vcur = vnext;
    }
    (cur, vcur)
}

/// The largest `γ(θ)` found: evaluated at `θ = 0, π`, at the angles of the plant's poles and
/// of the `hints` (e.g. the X-equation's closed-loop poles at an admissible γ, among which
/// the colliding pair sits), then maximized locally around the best three. Always an
/// attained value (a valid lower bound); it is the supremum when the peak is one of the
/// local maxima refined — the γ search checks that by solving the X-equation just above.
/// `hints` are `(angle, modulus)` of poles; the modulus sets the first step of the local
/// search, `1 − |λ|` being the half-width of a resonance.
pub fn full_information_bound(
    p: &GeneralizedPlant,
    hints: &[(f64, f64)],
) -> Result<FullInformationBound, HinfError> {
    let b = p.blocks();
    let popov = Popov::new(&b, p.nw());
    let pi = std::f64::consts::PI;
    let width = |modulus: f64| (1.0 - modulus).abs().clamp(1e-7, 0.05);
    let mut cands: Vec<(f64, f64)> = vec![(0.0, 0.05), (pi, 0.05)];
    cands.extend(
        crate::linalg::eigenvalues(&b.a)
            .ok_or(HinfError::EigenFailure)?
            .iter()
            .map(|l| (l.im.atan2(l.re).abs(), width(l.norm()))),
    );
    cands.extend(hints.iter().map(|&(t, m)| (t.abs().min(pi), width(m))));
    cands.sort_by(|x, y| x.0.total_cmp(&y.0));
    cands.dedup_by(|x, y| (x.0 - y.0).abs() <= 1e-12);
    let values: Vec<f64> = cands
        .iter()
        .map(|&(t, _)| popov.gamma_at(t).unwrap_or(0.0))
        .collect();
    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
    let mut best = FullInformationBound {
        gamma: values[order[0]],
        theta: cands[order[0]].0,
    };
    let f = |t: f64| popov.gamma_at(t);
    for &i in order.iter().take(3) {
        let (t, v) = local_max(&f, cands[i].0, values[i], 0.5 * cands[i].1);
        if v > best.gamma {
            best = FullInformationBound { gamma: v, theta: t };
        }
    }
    Ok(best)
}
