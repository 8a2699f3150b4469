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
    // the upper triangle, mirrored: the (j, i) entry sums the conjugated products of the
    // (i, j) one in the same order, so it is its exact conjugate (IEEE sums and products are
    // symmetric in sign) and the mirror is the matrix the full loop forms, at half the cost
    let mut gram = vec![c64::new(0.0, 0.0); k * k];
    for i in 0..k {
        for j in i..k {
            let e = entry(i, j);
            gram[i * k + j] = e;
            gram[j * k + i] = e.conj();
        }
    }
    hermitian_lambda_max(&gram, k).max(0.0).sqrt()
}

/// Largest eigenvalue of the Hermitian `k × k` matrix `h` (row-major) by cyclic complex
/// Jacobi: for each pair `(p, q)` with `h_pq = r e^{iφ}`, the unitary
/// `U = [c, s; −s e^{−iφ}, c e^{−iφ}]` on the coordinates `p, q` (the phase makes `h_pq`
/// real, then the real rotation of Golub & Van Loan, Alg. 8.5.1, zeroes it), rotations until
/// the off-diagonal part is below `1e-15` of the norm (the eigenvalues then move by less than
/// that, Weyl); quadratic convergence, a few sweeps at the sizes here (`k` the smaller of
/// the numbers of disturbances and performance outputs).
/// Deterministic (fixed sweep order). On `k × k` directly: the real symmetric `2k × 2k`
/// form used before (same eigenvalues, each twice) cost four times the rotations and was
/// the largest single cost of a COMPleib γ search (session 14, perf).
pub fn hermitian_lambda_max(h: &[c64], k: usize) -> f64 {
    // symmetrize exactly: the Gram matrices are Hermitian to rounding
    let mut a: Vec<c64> = (0..k * k)
        .map(|ij| {
            let (i, j) = (ij / k, ij % k);
            if i == j {
                c64::new(h[ij].re, 0.0)
            } else {
                (h[ij] + h[j * k + i].conj()) * 0.5
            }
        })
        .collect();
    let total: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    for _ in 0..30 {
        let off: f64 = (0..k * k)
            .filter(|ij| ij / k != ij % k)
            .map(|ij| a[ij].norm_sqr())
            .sum();
        if off <= 1e-30 * total {
            break;
        }
        for p in 0..k {
            for q in p + 1..k {
                let apq = a[p * k + q];
                let r = apq.norm();
                if r == 0.0 {
                    continue;
                }
                let phase = apq / r; // e^{iφ}
                let tau = (a[q * k + q].re - a[p * k + p].re) / (2.0 * r);
                let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                let t = if tau == 0.0 { 1.0 } else { t };
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                // columns: A ← A U
                let pc = phase.conj();
                for row in 0..k {
                    let (x, y) = (a[row * k + p], a[row * k + q] * pc);
                    a[row * k + p] = x * c - y * s;
                    a[row * k + q] = x * s + y * c;
                }
                // rows: A ← Uᴴ A
                for col in 0..k {
                    let (x, y) = (a[p * k + col], a[q * k + col] * phase);
                    a[p * k + col] = x * c - y * s;
                    a[q * k + col] = x * s + y * c;
                }
                // exact zero and real diagonal (rounding leaves ~ε‖A‖ there)
                a[p * k + q] = c64::new(0.0, 0.0);
                a[q * k + p] = c64::new(0.0, 0.0);
                a[p * k + p].im = 0.0;
                a[q * k + q].im = 0.0;
            }
        }
    }
    (0..k)
        .map(|i| a[i * k + i].re)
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
