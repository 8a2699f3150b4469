//! Additive stable/unstable decomposition and balanced truncation of unstable systems.
//!
//! Every system splits as $G = G_s + G_u$, $G_s$ stable (carrying $D$) and $G_u$ anti-stable
//! (poles with $|z| \ge 1$, or $\operatorname{Re} s \ge 0$). From the complex Schur form with the
//! unstable eigenvalues first,
//!
//! $$A = U\begin{bmatrix} R_{11} & R_{12}\\ 0 & R_{22}\end{bmatrix}U^H,\qquad
//!   R_{11}X - XR_{22} = -R_{12},$$
//!
//! the spectral projector onto the unstable invariant subspace along the stable one is
//! $P_u = U\left[\begin{smallmatrix} I & -X\\ 0 & 0\end{smallmatrix}\right]U^H$ (real, since the
//! unstable set is closed under conjugation). Real orthonormal bases $V_u$ of its range and $V_s$
//! of the range of $I - P_u$ give $T = [V_u\ V_s]$ with $T^{-1}AT$ block diagonal, hence the
//! two parts $(T^{-1}AT, T^{-1}B, CT)$ split by rows and columns. The Sylvester equation is
//! solved column by column on the triangular factors; it is well posed because the two spectra
//! are disjoint. The realization is first balanced by a diagonal similarity (powers of two,
//! exact): a discretized FE model has entries from 1 to ω_max, which would swamp both the
//! Schur form and the Gramians' Lyapunov equations.
//!
//! [`balanced_truncation_unstable`] keeps $G_u$ exactly and truncates $G_s$ by
//! [`balanced_truncation`], so $\|G - G_r\|_\infty = \|G_s - G_{s,r}\|_\infty \le 2\sum_{i > r}
//! \sigma_i(G_s)$ — the approach of MATLAB's `balred` for unstable models.

use crate::dense::{singular_values, to_complex};
use crate::schur::{qz, reorder};
use crate::{balanced_truncation, hankel_singular_values, parallel, LtiError, StateSpace};
use faer::Mat;
use num_complex::Complex64 as C64;

/// The two parts of [`stable_unstable`].
#[derive(Debug, Clone)]
pub struct StableUnstable {
    /// Asymptotically stable part, with the feedthrough `D`.
    pub stable: StateSpace,
    /// Part with all poles unstable or marginal (`|z| ≥ 1`, `Re s ≥ 0`), `D = 0`.
    pub unstable: StateSpace,
}

fn is_unstable(sys: &StateSpace, l: C64) -> bool {
    if sys.is_discrete() {
        !(l.norm() < 1.0)
    } else {
        !(l.re < 0.0)
    }
}

/// Additive decomposition `sys = stable + unstable` (module docs).
pub fn stable_unstable(sys: &StateSpace) -> Result<StableUnstable, LtiError> {
    let n = sys.nstates();
    let (a_bal, dd) = crate::balance::balance(sys.a.as_ref());
    let sys = &StateSpace::new(
        a_bal,
        Mat::from_fn(n, sys.ninputs(), |i, j| sys.b[(i, j)] / dd[i]),
        Mat::from_fn(sys.noutputs(), n, |i, j| sys.c[(i, j)] * dd[j]),
        sys.d.clone(),
        sys.sample_time,
    )?;
    let ac = to_complex(sys.a.as_ref());
    let mut f = qz(ac.as_ref(), Mat::<C64>::identity(n, n).as_ref())?;
    // With B = I, QᴴZ = T is unitary triangular (diagonal), so Zᴴ A Z = T⁻¹S is the Schur form
    // of A and the generalized eigenvalues are the eigenvalues.
    let select: Vec<bool> = f
        .pairs()
        .iter()
        .map(|(a, b)| is_unstable(sys, a / b))
        .collect();
    let k = reorder(&mut f, &select);
    let u = f.z;
    let r = u.adjoint() * &ac * &u;
    // X (k × (n−k)) from R₁₁X − XR₂₂ = −R₁₂, column j: (R₁₁ − r_jj I) x_j = −R₁₂e_j + Σ_{i<j} x_i r_ij.
    let mut x = Mat::<C64>::zeros(k, n - k);
    for j in 0..n - k {
        let jj = k + j;
        let mut rhs: Vec<C64> = (0..k).map(|i| -r[(i, jj)]).collect();
        for i in 0..j {
            let rij = r[(k + i, jj)];
            for (row, v) in rhs.iter_mut().enumerate() {
                *v += x[(row, i)] * rij;
            }
        }
        let shift = r[(jj, jj)];
        for row in (0..k).rev() {
            let mut v = rhs[row];
            for c in row + 1..k {
                v -= r[(row, c)] * x[(c, j)];
            }
            let d = r[(row, row)] - shift;
            if !(d.norm() > f64::EPSILON * (1.0 + shift.norm())) {
                return Err(LtiError::Singular {
                    what: "Sylvester equation of the stable/unstable split".into(),
                    rcond: d.norm(),
                    why: "an eigenvalue lies on the stability boundary".into(),
                });
            }
            x[(row, j)] = v / d;
        }
    }
    let mut middle = Mat::<C64>::zeros(n, n);
    for i in 0..k {
        middle[(i, i)] = C64::new(1.0, 0.0);
        for j in 0..n - k {
            middle[(i, k + j)] = -x[(i, j)];
        }
    }
    let pu_c = &u * &middle * u.adjoint();
    let pu = Mat::from_fn(n, n, |i, j| pu_c[(i, j)].re);
    let ps = Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 } - pu[(i, j)]);
    let basis = |p: &Mat<f64>, rank: usize| -> Result<Mat<f64>, LtiError> {
        let svd = crate::decompositions::svd(p.as_ref()).map_err(|e| LtiError::Decomposition {
            what: "SVD of a spectral projector",
            detail: format!("{e:?}"),
        })?;
        Ok(svd.U().subcols(0, rank).to_owned())
    };
    let vu = basis(&pu, k)?;
    let vs = basis(&ps, n - k)?;
    let t = Mat::from_fn(n, n, |i, j| if j < k { vu[(i, j)] } else { vs[(i, j - k)] });
    let sv = singular_values(t.as_ref(), "SVD of the splitting basis")?;
    let cond = sv.first().copied().unwrap_or(1.0) / sv.last().copied().unwrap_or(1.0);
    if !(cond < 1e12) {
        return Err(LtiError::Singular {
            what: "basis of the stable/unstable split".into(),
            rcond: 1.0 / cond,
            why: "the stable and unstable invariant subspaces are nearly parallel".into(),
        });
    }
    let lu = crate::decompositions::lu(t.as_ref());
    let ab = crate::decompositions::lu_solve(&lu, (&sys.a * &t).as_ref());
    let bb = crate::decompositions::lu_solve(&lu, sys.b.as_ref());
    let cb = &sys.c * &t;
    let (m, p) = (sys.ninputs(), sys.noutputs());
    let part = |off: usize, len: usize, d: Mat<f64>| {
        StateSpace::new(
            ab.submatrix(off, off, len, len).to_owned(),
            bb.submatrix(off, 0, len, m).to_owned(),
            cb.submatrix(0, off, p, len).to_owned(),
            d,
            sys.sample_time,
        )
    };
    Ok(StableUnstable {
        unstable: part(0, k, Mat::zeros(p, m))?,
        stable: part(k, n - k, sys.d.clone())?,
    })
}

/// Result of [`balanced_truncation_unstable`].
#[derive(Debug, Clone)]
pub struct UnstableTruncation {
    /// `unstable + reduced stable part`, of the requested order.
    pub reduced: StateSpace,
    /// The unstable part, kept exactly.
    pub unstable: StateSpace,
    /// Hankel singular values of the stable part, descending.
    pub hankel_singular_values: Vec<f64>,
    /// `2 Σ_{i > r} σ_i` over the truncated stable states: `‖G − G_r‖∞ ≤ error_bound`.
    pub error_bound: f64,
}

/// How the order of [`balanced_truncation_unstable`] is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TruncationOrder {
    /// Exactly this many states in total (≥ the number of unstable poles).
    Order(usize),
    /// Keep the stable states whose Hankel singular value exceeds `tol · σ₁`.
    RelativeTolerance(f64),
}

/// Balanced truncation of a possibly unstable system (module docs).
///
/// Errors: an order below the number of unstable poles, or above what the stable part's
/// nonzero Hankel singular values allow; a tolerance outside (0, 1).
pub fn balanced_truncation_unstable(
    sys: &StateSpace,
    order: TruncationOrder,
) -> Result<UnstableTruncation, LtiError> {
    let split = stable_unstable(sys)?;
    let k = split.unstable.nstates();
    let hsv = hankel_singular_values(&split.stable)?;
    let stable_order = match order {
        TruncationOrder::Order(r) => {
            if r < k {
                return Err(LtiError::InvalidParameter {
                    name: "order",
                    value: r.to_string(),
                    allowed: format!(
                        ">= {k}, the number of unstable poles (kept exactly by the reduction)"
                    ),
                });
            }
            r - k
        }
        TruncationOrder::RelativeTolerance(tol) => {
            if !(tol > 0.0 && tol < 1.0) {
                return Err(LtiError::InvalidParameter {
                    name: "tolerance",
                    value: tol.to_string(),
                    allowed: "a relative Hankel-singular-value tolerance in (0, 1)".into(),
                });
            }
            let top = hsv.first().copied().unwrap_or(0.0);
            hsv.iter().filter(|&&s| s > tol * top).count()
        }
    };
    let bt = balanced_truncation(&split.stable, stable_order)?;
    let error_bound = 2.0 * hsv.iter().skip(stable_order).sum::<f64>();
    let reduced = parallel(&split.unstable, &bt.reduced)?;
    Ok(UnstableTruncation {
        reduced,
        unstable: split.unstable,
        hankel_singular_values: hsv,
        error_bound,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{hinf_norm, SampleTime};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A discrete system with known poles: a block-diagonal real form (pairs r e^{±iθ} and
    /// real poles) under a random similarity, random B, C, D.
    fn system(poles: &[(f64, f64)], seed: u64) -> StateSpace {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n: usize = poles.iter().map(|p| if p.1 == 0.0 { 1 } else { 2 }).sum();
        let mut d = Mat::<f64>::zeros(n, n);
        let mut i = 0;
        for &(r, th) in poles {
            if th == 0.0 {
                d[(i, i)] = r;
                i += 1;
            } else {
                let (c, s) = (r * th.cos(), r * th.sin());
                d[(i, i)] = c;
                d[(i, i + 1)] = s;
                d[(i + 1, i)] = -s;
                d[(i + 1, i + 1)] = c;
                i += 2;
            }
        }
        let t = Mat::from_fn(n, n, |i, j| {
            f64::from(u8::from(i == j)) + 0.3 * rng.random_range(-1.0..1.0)
        });
        let a = &t
            * &d
            * crate::decompositions::lu_solve(
                &crate::decompositions::lu(t.as_ref()),
                Mat::<f64>::identity(n, n).as_ref(),
            );
        let b = Mat::from_fn(n, 1, |_, _| rng.random_range(-1.0..1.0));
        let c = Mat::from_fn(1, n, |_, _| rng.random_range(-1.0..1.0));
        let dd = Mat::from_fn(1, 1, |_, _| 0.1);
        StateSpace::new(a, b, c, dd, SampleTime::Discrete(0.01)).unwrap()
    }

    fn poles_of(sys: &StateSpace) -> Vec<f64> {
        let mut r: Vec<f64> = sys.poles().unwrap().iter().map(|p| p.norm()).collect();
        r.sort_by(f64::total_cmp);
        r
    }

    // Reference: the construction. The parts carry exactly the constructed unstable poles
    // (moduli 1.27, 1.27, 1.05) and stable ones, and their sum has the original frequency
    // response (to 1e-10 relative: the splitting basis is well conditioned here).
    #[test]
    fn split_sums_to_the_system_and_separates_the_poles() {
        let sys = system(
            &[
                (1.27, 0.9),
                (0.98, 0.3),
                (1.05, 0.0),
                (0.5, 2.0),
                (-0.7, 0.0),
                (0.9, 1.4),
            ],
            7,
        );
        let split = stable_unstable(&sys).unwrap();
        let pu = poles_of(&split.unstable);
        assert_eq!(pu.len(), 3);
        for (got, want) in pu.iter().zip([1.05, 1.27, 1.27]) {
            assert!((got - want).abs() < 1e-10, "{pu:?}");
        }
        assert!(split.stable.is_stable().unwrap());
        assert_eq!(split.stable.nstates(), 7);
        let sum = parallel(&split.stable, &split.unstable).unwrap();
        for w in [0.0, 0.3, 1.1, 2.9] {
            let z = C64::from_polar(1.0, w * 0.01 * 100.0);
            let (g, h) = (sys.eval(z).unwrap()[(0, 0)], sum.eval(z).unwrap()[(0, 0)]);
            assert!((g - h).norm() < 1e-10 * g.norm(), "{w}: {g} vs {h}");
        }
    }

    // Reference: balanced-truncation theory. The truncation error of the stable part is within
    // 2 Σ σ_i of the discarded states (measured by hinf_norm of the difference, which is stable
    // because the unstable part cancels exactly), the unstable poles are kept, and an order
    // below their number is refused naming it.
    #[test]
    fn truncation_keeps_the_unstable_part_and_meets_the_bound() {
        let sys = system(
            &[
                (1.27, 0.9),
                (0.98, 0.3),
                (0.5, 2.0),
                (-0.7, 0.0),
                (0.9, 1.4),
                (0.2, 0.0),
            ],
            11,
        );
        for r in 3..=sys.nstates() {
            let t = balanced_truncation_unstable(&sys, TruncationOrder::Order(r)).unwrap();
            assert_eq!(t.reduced.nstates(), r);
            let unstable: Vec<f64> = poles_of(&t.reduced)
                .into_iter()
                .filter(|m| *m >= 1.0)
                .collect();
            assert_eq!(unstable.len(), 2);
            assert!((unstable[0] - 1.27).abs() < 1e-10);
            let neg = StateSpace::new(
                t.reduced.a.clone(),
                t.reduced.b.clone(),
                -&t.reduced.c,
                -&t.reduced.d,
                t.reduced.sample_time,
            )
            .unwrap();
            // Remove the (identical) unstable parts before measuring: G_s − G_{s,r}.
            let gs = stable_unstable(&sys).unwrap().stable;
            let grs = stable_unstable(&neg).unwrap().stable;
            let err = hinf_norm(&parallel(&gs, &grs).unwrap(), 1e-9)
                .unwrap()
                .value;
            assert!(
                err <= t.error_bound * (1.0 + 1e-6) + 1e-10,
                "r = {r}: {err} > {}",
                t.error_bound
            );
        }
        let e = balanced_truncation_unstable(&sys, TruncationOrder::Order(1)).unwrap_err();
        assert!(e.to_string().contains("unstable poles"), "{e}");
        let tol =
            balanced_truncation_unstable(&sys, TruncationOrder::RelativeTolerance(1e-2)).unwrap();
        let kept = tol
            .hankel_singular_values
            .iter()
            .filter(|s| **s > 1e-2 * tol.hankel_singular_values[0])
            .count();
        assert_eq!(tol.reduced.nstates(), 2 + kept);
    }
}
