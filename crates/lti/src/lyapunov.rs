//! Continuous and discrete Lyapunov equations by the (complex) Bartels–Stewart method.
//!
//! Continuous: $A X + X A^\top + Q = 0$.  Discrete (Stein): $A X A^\top - X + Q = 0$.
//!
//! With the complex Schur form `A = U R Uᴴ`, `Y = Uᴴ X U`, `W = Uᴴ Q U`, the equations become
//! triangular, `R Y + Y Rᴴ + W = 0` and `R Y Rᴴ − Y + W = 0`, and are solved one column at a
//! time from the last:
//! $$(R + \bar r_{jj} I)\,y_j = -w_j - \sum_{k>j} \bar r_{jk}\, y_k,\qquad
//!   (\bar r_{jj} R - I)\,y_j = -w_j - R\sum_{k>j} \bar r_{jk}\, y_k .$$
//! A unique solution exists iff `λᵢ + λ̄ⱼ ≠ 0` (continuous) or `λᵢ λ̄ⱼ ≠ 1` (discrete) for all
//! eigenvalue pairs; otherwise a typed error names the offending pair. Cost O(n³).

use crate::dense::{check, check_finite, real_part, symmetrize};
use crate::schur::schur;
use crate::LtiError;
use faer::{Mat, MatRef};
use num_complex::Complex64 as C64;

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Continuous,
    Discrete,
}

fn is_symmetric(q: MatRef<'_, f64>) -> bool {
    let n = q.nrows();
    (0..n).all(|j| (0..j).all(|i| q[(i, j)] == q[(j, i)]))
}

fn solve(a: MatRef<'_, f64>, q: MatRef<'_, f64>, kind: Kind) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    check("A (Lyapunov)", a, n, n)?;
    check("Q (Lyapunov)", q, n, n)?;
    check_finite("Q (Lyapunov)", q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    // Balance first: with A = D Ã D⁻¹ the equation holds for Ã, Y = D⁻¹ X D⁻¹ and
    // Q̃ = D⁻¹ Q D⁻¹ (both forms), and X = D Y D; powers of two make this exact.
    let (ab, dd) = crate::balance::balance(a);
    let a = ab.as_ref();
    let q_scaled = Mat::from_fn(n, n, |i, j| q[(i, j)] / (dd[i] * dd[j]));
    let q = q_scaled.as_ref();
    let sch = schur(a)?;
    let (r, u) = (&sch.r, &sch.u);
    let qc = crate::dense::to_complex(q);
    let w = u.adjoint() * &qc * u;
    let mut y = Mat::<C64>::zeros(n, n);
    let anorm = a.norm_l2().max(1.0);
    // Uniqueness threshold: a pair sum/product this close to the singular value is
    // indistinguishable from it at the backward error of the Schur form (~n·ε·‖A‖).
    let thresh = 1e2
        * (n as f64)
        * f64::EPSILON
        * if kind == Kind::Discrete {
            anorm * anorm
        } else {
            anorm
        };
    let mut rhs = vec![C64::new(0.0, 0.0); n];
    for j in (0..n).rev() {
        // t = Σ_{k>j} conj(r_jk) y_k
        let mut t = vec![C64::new(0.0, 0.0); n];
        for k in j + 1..n {
            let c = r[(j, k)].conj();
            if c != C64::new(0.0, 0.0) {
                for i in 0..n {
                    t[i] += c * y[(i, k)];
                }
            }
        }
        match kind {
            Kind::Continuous => {
                for i in 0..n {
                    rhs[i] = -w[(i, j)] - t[i];
                }
            }
            Kind::Discrete => {
                // R t (R upper triangular)
                for i in 0..n {
                    let mut s = C64::new(0.0, 0.0);
                    for k in i..n {
                        s += r[(i, k)] * t[k];
                    }
                    rhs[i] = -w[(i, j)] - s;
                }
            }
        }
        let rjj = r[(j, j)].conj();
        // back substitution with the triangular matrix T = R + r̄ⱼⱼ I  or  r̄ⱼⱼ R − I
        for i in (0..n).rev() {
            let mut s = rhs[i];
            for k in i + 1..n {
                let tik = match kind {
                    Kind::Continuous => r[(i, k)],
                    Kind::Discrete => rjj * r[(i, k)],
                };
                s -= tik * y[(k, j)];
            }
            let tii = match kind {
                Kind::Continuous => r[(i, i)] + rjj,
                Kind::Discrete => rjj * r[(i, i)] - 1.0,
            };
            if tii.norm() <= thresh {
                return Err(LtiError::LyapunovSingular {
                    equation: match kind {
                        Kind::Continuous => "continuous Lyapunov equation A X + X Aᵀ + Q = 0",
                        Kind::Discrete => "discrete Lyapunov equation A X Aᵀ − X + Q = 0",
                    },
                    lambda_i: format!("{}", r[(i, i)]),
                    lambda_j: format!("{}", r[(j, j)]),
                    condition: match kind {
                        Kind::Continuous => "λᵢ + conj(λⱼ) ≠ 0",
                        Kind::Discrete => "λᵢ · conj(λⱼ) ≠ 1",
                    },
                });
            }
            y[(i, j)] = s / tii;
        }
    }
    let x = u * &y * u.adjoint();
    let x = real_part(x.as_ref());
    let x = Mat::from_fn(n, n, |i, j| x[(i, j)] * dd[i] * dd[j]);
    check_finite("Lyapunov solution X", x.as_ref())?;
    Ok(if is_symmetric(q) { symmetrize(&x) } else { x })
}

/// Solve the continuous Lyapunov equation `A X + X Aᵀ + Q = 0`.
pub fn lyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>, LtiError> {
    solve(a, q, Kind::Continuous)
}

/// Solve the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0`.
pub fn dlyap(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>, LtiError> {
    solve(a, q, Kind::Discrete)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(n: usize, seed: u64, shift: f64) -> Mat<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Mat::from_fn(n, n, |i, j| {
            rng.random::<f64>() - 0.5 + if i == j { shift } else { 0.0 }
        })
    }

    // Reference: the equation itself (residual relative to the terms, a small multiple of
    // n·ε·cond), for a non-symmetric Q too.
    #[test]
    fn residuals_are_tiny() {
        for &n in &[1usize, 5, 20] {
            let a = random(n, 1 + n as u64, -1.5);
            let q = random(n, 100 + n as u64, 0.0);
            let x = lyap(a.as_ref(), q.as_ref()).unwrap();
            let res = &a * &x + &x * a.transpose() + &q;
            let scale = 2.0 * (&a * &x).norm_l2() + q.norm_l2();
            assert!(
                res.norm_l2() / scale < 1e-13,
                "n = {n}: {}",
                res.norm_l2() / scale
            );
            let ad = &random(n, 7 + n as u64, 0.0) * faer::Scale(1.0 / n as f64);
            let x = dlyap(ad.as_ref(), q.as_ref()).unwrap();
            let res = &ad * &x * ad.transpose() - &x + &q;
            let scale = (&ad * &x * ad.transpose()).norm_l2() + x.norm_l2() + q.norm_l2();
            assert!(
                res.norm_l2() / scale < 1e-13,
                "n = {n}: {}",
                res.norm_l2() / scale
            );
        }
    }

    // Reference: scalar case a x + x a + q = 0 → x = −q/(2a); a x a − x + q = 0 → x = q/(1 − a²).
    #[test]
    fn scalar_and_singular() {
        let x = lyap(faer::mat![[-2.0]].as_ref(), faer::mat![[3.0]].as_ref()).unwrap();
        assert!((x[(0, 0)] - 0.75).abs() < 1e-15);
        let x = dlyap(faer::mat![[0.5]].as_ref(), faer::mat![[3.0]].as_ref()).unwrap();
        assert!((x[(0, 0)] - 4.0).abs() < 1e-14);
        let e = lyap(
            faer::mat![[0.0, 1.0], [-1.0, 0.0]].as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
        );
        assert!(matches!(e, Err(LtiError::LyapunovSingular { .. })));
        let e = dlyap(faer::mat![[1.0]].as_ref(), faer::mat![[1.0]].as_ref());
        assert!(matches!(e, Err(LtiError::LyapunovSingular { .. })));
    }
}
