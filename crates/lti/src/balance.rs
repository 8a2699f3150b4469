//! Diagonal balancing by powers of two (Osborne / Parlett–Reinsch, as LAPACK `xGEBAL`
//! without permutations).
//!
//! A similarity `Ã = D⁻¹ A D` with `D = diag(2^{kᵢ})` is exact in floating point and leaves
//! the eigenvalues unchanged, but equalizes row and column norms; without it the eigenvalues
//! of badly scaled matrices (a Hamiltonian with `CᵀC ~ 10⁷` beside `B R⁻¹ Bᵀ ~ 10⁻⁴`) can be
//! wrong in the fourth digit. Each coordinate's factor `f` minimizes `c f + r / f`
//! (`c`, `r`: off-diagonal column and row 1-norms), `f = √(r/c)` rounded to a power of two.
//!
//! For Riccati problems the scaling must keep the Hamiltonian/symplectic structure: the state
//! change `x = D x̃` acts as `diag(D, D⁻¹)` on (state, costate), so coordinate `i` and its
//! costate `n + i` get reciprocal factors ([`riccati_scaling`]).

use faer::{Mat, MatRef};

/// Power of two nearest to `√(r/c)`, or 1 if the change would not reduce `c f + r/f` by 5 %.
fn factor(c: f64, r: f64) -> f64 {
    if !(c > 0.0 && r > 0.0 && c.is_finite() && r.is_finite()) {
        return 1.0;
    }
    let f = 2f64.powi((0.5 * (r / c).log2()).round() as i32);
    if c * f + r / f < 0.95 * (c + r) {
        f
    } else {
        1.0
    }
}

const MAX_SWEEPS: usize = 64;

/// Balanced copy `D⁻¹ A D` of a square matrix and the diagonal of `D`.
pub(crate) fn balance(a: MatRef<'_, f64>) -> (Mat<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut m = a.to_owned();
    let mut d = vec![1.0; n];
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            let f = factor(c, r);
            if f != 1.0 {
                changed = true;
                d[i] *= f;
                for j in 0..n {
                    m[(j, i)] *= f;
                    m[(i, j)] /= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    (m, d)
}

/// State scaling `D` for a Riccati problem: balances the magnitude pattern of the
/// Hamiltonian-like matrix `[[A, |B||B|ᵀ], [Q, Aᵀ]]` under similarities `diag(D, D⁻¹)`.
pub(crate) fn riccati_scaling(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
) -> Vec<f64> {
    let n = a.nrows();
    let m = b.ncols();
    let g = Mat::from_fn(n, n, |i, j| {
        (0..m)
            .map(|k| b[(i, k)].abs() * b[(j, k)].abs())
            .sum::<f64>()
    });
    let mut d = vec![1.0f64; n];
    // Scaled entries: A_ij d_j/d_i, G_ij /(d_i d_j), Q_ij d_i d_j.
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            // Terms growing with d_i (col i of A, row i of Q, col i of Q) and shrinking
            // (row i of A, row/col i of G); the Aᵀ block repeats A's pattern.
            let (mut grow, mut shrink) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    grow += 2.0 * a[(j, i)].abs() * d[i] / d[j];
                    shrink += 2.0 * a[(i, j)].abs() * d[j] / d[i];
                }
                grow += 2.0 * q[(i, j)].abs() * d[i] * d[j];
                shrink += 2.0 * g[(i, j)] / (d[i] * d[j]);
            }
            let f = factor(grow, shrink);
            if f != 1.0 {
                changed = true;
                d[i] *= f;
            }
        }
        if !changed {
            break;
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: balancing is an exact similarity (powers of two), so D⁻¹ A D reproduces
    // entry by entry; the badly scaled matrix gets comparable row/column norms.
    #[test]
    fn balancing_is_an_exact_similarity() {
        let a = faer::mat![[1.0, 1e6, 0.0], [1e-6, 2.0, 1e3], [0.0, 1e-3, 3.0]];
        let (m, d) = balance(a.as_ref());
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(m[(i, j)], a[(i, j)] * d[j] / d[i]);
            }
        }
        assert!(m.norm_max() < 10.0, "{m:?}");
    }
}
