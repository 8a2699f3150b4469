//! Small dense helpers on faer matrices used throughout the crate.
//!
//! Everything here is plain linear algebra (blocks, solves, symmetric parts, spectral
//! quantities); the control-theoretic meaning lives in the modules that call it.
#![allow(non_snake_case)]

use faer::{c64, Mat, MatRef, Side};
use lti::decompositions as dec;

/// `rows × cols` zero matrix.
pub fn zeros(rows: usize, cols: usize) -> Mat<f64> {
    Mat::zeros(rows, cols)
}

/// `n × n` identity.
pub fn eye(n: usize) -> Mat<f64> {
    Mat::identity(n, n)
}

/// Owned transpose.
pub fn tr(a: MatRef<'_, f64>) -> Mat<f64> {
    a.transpose().to_owned()
}

/// Assemble a block matrix from rows of blocks; every block row must have blocks of equal
/// height and every block column equal width (checked by `debug_assert`).
pub fn blocks(rows: &[&[&Mat<f64>]]) -> Mat<f64> {
    let heights: Vec<usize> = rows.iter().map(|r| r[0].nrows()).collect();
    let widths: Vec<usize> = rows[0].iter().map(|b| b.ncols()).collect();
    let (nr, nc) = (heights.iter().sum(), widths.iter().sum());
    let mut out = Mat::zeros(nr, nc);
    let mut r0 = 0;
    for (i, row) in rows.iter().enumerate() {
        let mut c0 = 0;
        for (j, b) in row.iter().enumerate() {
            debug_assert_eq!(b.nrows(), heights[i]);
            debug_assert_eq!(b.ncols(), widths[j]);
            out.as_mut()
                .submatrix_mut(r0, c0, b.nrows(), b.ncols())
                .copy_from(b.as_ref());
            c0 += widths[j];
        }
        r0 += heights[i];
    }
    out
}

/// Vertical concatenation `[a; b]`.
pub fn vcat(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    blocks(&[&[a], &[b]])
}

/// Horizontal concatenation `[a, b]`.
pub fn hcat(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    blocks(&[&[a, b]])
}

/// Symmetric part `(a + aᵀ)/2`.
pub fn sym(a: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// Solve `a x = b` by LU with partial pivoting; `None` when `a` is numerically singular
/// (a pivot below `1e-14 ×` the largest) or the result is not finite.
pub fn solve(a: &Mat<f64>, b: &Mat<f64>) -> Option<Mat<f64>> {
    dec::lu_solve_checked(a.as_ref(), b.as_ref())
}

/// Solve `x a = b` (right division `b a⁻¹`).
pub fn rsolve(b: &Mat<f64>, a: &Mat<f64>) -> Option<Mat<f64>> {
    solve(&tr(a.as_ref()), &tr(b.as_ref())).map(|x| tr(x.as_ref()))
}

/// Reciprocal 1-norm condition number `1 / (‖a‖₁ ‖a⁻¹‖₁)` computed from the explicit
/// inverse (the matrices here are small). Returns 0 for a singular matrix.
pub fn rcond(a: &Mat<f64>) -> f64 {
    let n = a.nrows();
    if n == 0 {
        return 1.0;
    }
    let ainv = dec::lu_solve(&dec::lu(a.as_ref()), eye(n).as_ref());
    let (na, ni) = (norm1(a), norm1(&ainv));
    if !ni.is_finite() || ni == 0.0 || na == 0.0 {
        return 0.0;
    }
    1.0 / (na * ni)
}

/// Matrix 1-norm (maximum column sum).
pub fn norm1(a: &Mat<f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Eigenvalues of a general real matrix.
pub fn eigenvalues(a: &Mat<f64>) -> Option<Vec<c64>> {
    if a.nrows() == 0 {
        return Some(Vec::new());
    }
    dec::eigenvalues(a.as_ref()).ok()
}

/// Eigenvalues of the symmetric part of `a`, ascending.
pub fn sym_eigenvalues(a: &Mat<f64>) -> Option<Vec<f64>> {
    if a.nrows() == 0 {
        return Some(Vec::new());
    }
    let mut v = dec::self_adjoint_eigenvalues(sym(a).as_ref(), Side::Lower).ok()?;
    v.sort_by(|x, y| x.total_cmp(y));
    Some(v)
}

/// Spectral radius `max |λ|`.
pub fn spectral_radius(a: &Mat<f64>) -> Option<f64> {
    Some(eigenvalues(a)?.iter().map(|l| l.norm()).fold(0.0, f64::max))
}

/// Singular values, descending.
pub fn singular_values(a: &Mat<f64>) -> Option<Vec<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Some(Vec::new());
    }
    dec::singular_values(a.as_ref()).ok()
}

/// Numerical rank with relative tolerance `tol` on the singular values.
pub fn rank(a: &Mat<f64>, tol: f64) -> usize {
    match singular_values(a) {
        Some(s) if !s.is_empty() => {
            let smax = s[0];
            s.iter()
                .filter(|&&v| v > tol * smax.max(f64::MIN_POSITIVE))
                .count()
        }
        _ => 0,
    }
}

/// Cholesky-based test of positive definiteness.
pub fn is_pos_def(a: &Mat<f64>) -> bool {
    a.nrows() == 0 || dec::llt(sym(a).as_ref(), Side::Lower).is_ok()
}

/// Scale by a scalar.
pub fn scale(a: &Mat<f64>, s: f64) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| s * a[(i, j)])
}

/// `σ_max` of the small complex matrix with the given columns (all of one length): the
/// norm for one column or one row, else `√λ_max` of the Gram matrix on the smaller side
/// ([`hermitian_lambda_max`]). The largest eigenvalue of the Gram matrix is perturbed by
/// `O(ε‖G‖²)`, so `σ_max` keeps full relative accuracy (only small singular values lose
/// digits by squaring). Used per angle by the full-information bound, where faer's SVD
/// was the largest cost.
pub fn sigma_max_columns(cols: &[Vec<c64>]) -> f64 {
    let m = cols.len();
    let p = cols.first().map_or(0, Vec::len);
    if m == 0 || p == 0 {
        return 0.0;
    }
    if m == 1 || p == 1 {
        return cols
            .iter()
            .flat_map(|c| c.iter().map(|x| x.norm_sqr()))
            .sum::<f64>()
            .sqrt();
    }
    // Gram matrix on the smaller side: GᴴG (m × m) or GGᴴ (p × p)
    let k = m.min(p);
    let entry = |i: usize, j: usize| -> c64 {
        if m <= p {
            cols[i]
                .iter()
                .zip(&cols[j])
                .map(|(a, b)| a.conj() * b)
                .sum()
        } else {
            cols.iter().map(|c| c[i] * c[j].conj()).sum()
        }
    };
    let gram: Vec<c64> = (0..k * k).map(|ij| entry(ij / k, ij % k)).collect();
    hermitian_lambda_max(&gram, k).max(0.0).sqrt()
}

/// Largest eigenvalue of the Hermitian `k × k` matrix `h` (row-major) by cyclic Jacobi on
/// its real symmetric form `[[Re h, −Im h], [Im h, Re h]]` (same eigenvalues, each twice):
/// rotations until the off-diagonal part is below `1e-15` of the norm (the eigenvalues then
/// move by less than that, Weyl), quadratic convergence,
/// a few sweeps at the sizes here (k ≤ 4). Deterministic (fixed sweep order).
pub fn hermitian_lambda_max(h: &[c64], k: usize) -> f64 {
    let n = 2 * k;
    let mut a = vec![0.0f64; n * n];
    for i in 0..k {
        for j in 0..k {
            let v = h[i * k + j];
            // symmetrize exactly: the Gram matrices are Hermitian to rounding
            let w = h[j * k + i].conj();
            let (re, im) = (0.5 * (v.re + w.re), 0.5 * (v.im + w.im));
            a[i * n + j] = re;
            a[(i + k) * n + (j + k)] = re;
            a[i * n + (j + k)] = -im;
            a[(i + k) * n + j] = im;
        }
    }
    let total: f64 = a.iter().map(|x| x * x).sum();
    for _ in 0..30 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        if off <= 1e-30 * total {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                // the rotation that zeroes a_pq (Golub & Van Loan, Alg. 8.5.1)
                let tau = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                let t = if tau == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                for r in 0..n {
                    let (x, y) = (a[r * n + p], a[r * n + q]);
                    a[r * n + p] = c * x - s * y;
                    a[r * n + q] = s * x + c * y;
                }
                for r in 0..n {
                    let (x, y) = (a[p * n + r], a[q * n + r]);
                    a[p * n + r] = c * x - s * y;
                    a[q * n + r] = s * x + c * y;
                }
            }
        }
    }
    (0..n)
        .map(|i| a[i * n + i])
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded complex matrix (columns), entries from a fixed LCG in [−1, 1).
    fn columns(p: usize, m: usize, seed: u64) -> Vec<Vec<c64>> {
        let mut x = seed;
        let mut next = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        (0..m)
            .map(|_| (0..p).map(|_| c64::new(next(), next())).collect())
            .collect()
    }

    // Reference (independent method): faer's complex SVD. σ_max from the Gram matrix's
    // largest eigenvalue keeps full relative accuracy (its perturbation is O(ε‖G‖²)), and
    // Jacobi stops at an off-diagonal part below 1e-15 of the norm: 1e-13 relative allows
    // the roundings of the Gram products and of the SVD for these ≤ 4 × 4 sizes.
    #[test]
    fn sigma_max_columns_matches_the_svd() {
        for (p, m) in [(1, 3), (3, 1), (2, 2), (3, 4), (4, 3), (4, 4), (2, 4)] {
            for seed in 0..5 {
                let cols = columns(p, m, 17 * seed + p as u64 * 5 + m as u64);
                let g = Mat::<c64>::from_fn(p, m, |i, j| cols[j][i]);
                let svd = g.singular_values().unwrap()[0];
                let s = sigma_max_columns(&cols);
                assert!(
                    (s - svd).abs() <= 1e-13 * svd,
                    "{p}x{m} seed {seed}: {s} vs {svd}"
                );
            }
        }
        assert_eq!(sigma_max_columns(&[]), 0.0);
    }

    // Reference (analytic): the Hermitian [[2, i], [−i, 2]] has eigenvalues 1 and 3; a
    // diagonal matrix needs no rotation and returns its largest entry exactly.
    #[test]
    fn hermitian_lambda_max_analytic() {
        let (o, i) = (c64::new(0.0, 0.0), c64::new(0.0, 1.0));
        let two = c64::new(2.0, 0.0);
        let l = hermitian_lambda_max(&[two, i, -i, two], 2);
        assert!((l - 3.0).abs() <= 4.0 * f64::EPSILON, "{l}");
        let d = [c64::new(0.5, 0.0), o, o, c64::new(-7.0, 0.0)];
        assert_eq!(hermitian_lambda_max(&d, 2), 0.5);
    }
}
