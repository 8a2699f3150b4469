//! Small dense-matrix helpers shared by the numerical modules (real and complex).
//!
//! Everything here is crate-private plumbing around faer: block assembly, checked linear
//! solves (faer's LU does not report singularity, so a pivot-ratio check is added), complex
//! conversions and norms.

use crate::LtiError;
use faer::prelude::*;
use faer::Mat;
use num_complex::Complex64 as C64;

/// Real matrix as a complex one.
pub(crate) fn to_complex(a: MatRef<'_, f64>) -> Mat<C64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| C64::new(a[(i, j)], 0.0))
}

/// Real part of a complex matrix.
pub(crate) fn real_part(a: MatRef<'_, C64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)].re)
}

/// Largest |imaginary part| of a complex matrix.
pub(crate) fn max_imag(a: MatRef<'_, C64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max(a[(i, j)].im.abs());
        }
    }
    m
}

/// Induced 1-norm (largest absolute column sum).
pub(crate) fn norm1(a: MatRef<'_, f64>) -> f64 {
    let mut best = 0.0f64;
    for j in 0..a.ncols() {
        let s: f64 = (0..a.nrows()).map(|i| a[(i, j)].abs()).sum();
        best = best.max(s);
    }
    best
}

/// `(X + Xᵀ)/2`.
pub(crate) fn symmetrize(x: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| 0.5 * (x[(i, j)] + x[(j, i)]))
}

/// Block matrix from a row-major grid of blocks; `None` blocks are zero.
/// Block sizes are taken from `rows` and `cols`.
pub(crate) fn block(
    rows: &[usize],
    cols: &[usize],
    blocks: &[&[Option<MatRef<'_, f64>>]],
) -> Mat<f64> {
    let nr: usize = rows.iter().sum();
    let nc: usize = cols.iter().sum();
    let mut out = Mat::<f64>::zeros(nr, nc);
    let mut r0 = 0;
    for (bi, &h) in rows.iter().enumerate() {
        let mut c0 = 0;
        for (bj, &w) in cols.iter().enumerate() {
            if let Some(b) = blocks[bi][bj] {
                debug_assert!(b.nrows() == h && b.ncols() == w, "block ({bi},{bj}) shape");
                out.as_mut().submatrix_mut(r0, c0, h, w).copy_from(b);
            }
            c0 += w;
        }
        r0 += h;
    }
    out
}

/// Block-diagonal matrix.
pub(crate) fn blkdiag(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    block(
        &[a.nrows(), b.nrows()],
        &[a.ncols(), b.ncols()],
        &[&[Some(a), None], &[None, Some(b)]],
    )
}

/// Pivot-ratio estimate of the reciprocal condition number from an LU factor's U diagonal.
/// Cheap and crude, but it is zero for an exactly singular matrix and tiny for a nearly
/// singular one, which is what the callers need to refuse a solve.
fn pivot_ratio(diag_abs: impl Iterator<Item = f64>) -> f64 {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    let mut any = false;
    for d in diag_abs {
        any = true;
        lo = lo.min(d);
        hi = hi.max(d);
    }
    if !any {
        return 1.0;
    }
    if hi == 0.0 || !lo.is_finite() || !hi.is_finite() {
        return 0.0;
    }
    lo / hi
}

/// Threshold below which a pivot ratio counts as singular: a few ulps times the dimension.
pub(crate) fn singular_threshold(n: usize) -> f64 {
    (n.max(1) as f64) * f64::EPSILON
}

/// Power-of-two row and column scalings `(r, c)` that make every row, then every column, of
/// `diag(r) A diag(c)` have largest entry in [1, 2) (LAPACK `xGEEQU` style). `|aᵢⱼ|` comes
/// from `abs`; zero rows or columns keep factor 1.
fn equilibration(n: usize, abs: impl Fn(usize, usize) -> f64) -> (Vec<f64>, Vec<f64>) {
    // 2^(−⌊log₂ x⌋) from the exponent bits for normal x (exact, and ~10× cheaper than
    // log2/floor/powi, which were half the cost of the small solves in the doubling
    // iteration); subnormal or extreme exponents take the general formula.
    let pow2 = |x: f64| {
        if !(x > 0.0 && x.is_finite()) {
            return 1.0;
        }
        let e = ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023;
        if (-1022..=1022).contains(&e) {
            f64::from_bits(((1023 - e) as u64) << 52)
        } else {
            2f64.powi(-(x.log2().floor() as i32))
        }
    };
    // column-major traversal (faer's storage order); maxima are order-independent
    let mut rmax = vec![0.0f64; n];
    for j in 0..n {
        for (i, m) in rmax.iter_mut().enumerate() {
            *m = m.max(abs(i, j));
        }
    }
    let r: Vec<f64> = rmax.into_iter().map(pow2).collect();
    let c: Vec<f64> = (0..n)
        .map(|j| pow2((0..n).map(|i| r[i] * abs(i, j)).fold(0.0, f64::max)))
        .collect();
    (r, c)
}

/// Solve `A X = B` (real), refusing a singular `A` with an error naming `what`.
///
/// The system is equilibrated first (`(D_r A D_c)(D_c⁻¹ X) = D_r B`, exact powers of two), so
/// the singularity test — the pivot ratio of the LU factor — is not fooled by badly scaled
/// but regular matrices such as `jωI − A` of a physical model.
pub(crate) fn solve(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    what: &str,
    why: &str,
) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    let (r, c) = equilibration(n, |i, j| a[(i, j)].abs());
    let ae = Mat::from_fn(n, n, |i, j| a[(i, j)] * r[i] * c[j]);
    let lu = ae.partial_piv_lu();
    let u = lu.U();
    let rc = pivot_ratio((0..n).map(|i| u[(i, i)].abs()));
    let singular = || LtiError::Singular {
        what: what.to_string(),
        rcond: rc,
        why: why.to_string(),
    };
    if !(rc > singular_threshold(n)) {
        return Err(singular());
    }
    let be = Mat::from_fn(n, b.ncols(), |i, j| b[(i, j)] * r[i]);
    let y = lu.solve(&be);
    let x = Mat::from_fn(n, b.ncols(), |i, j| y[(i, j)] * c[i]);
    if !x.is_all_finite() {
        return Err(singular());
    }
    Ok(x)
}

/// Solve `X A = B` (real), i.e. `Aᵀ Xᵀ = Bᵀ`.
pub(crate) fn rsolve(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    what: &str,
    why: &str,
) -> Result<Mat<f64>, LtiError> {
    let xt = solve(a.transpose(), b.transpose(), what, why)?;
    Ok(xt.transpose().to_owned())
}

/// Solve `A X = B` (complex), refusing a singular `A` (equilibrated as [`solve`]).
pub(crate) fn solve_c(
    a: MatRef<'_, C64>,
    b: MatRef<'_, C64>,
    what: &str,
    why: &str,
) -> Result<Mat<C64>, LtiError> {
    let n = a.nrows();
    let (r, c) = equilibration(n, |i, j| a[(i, j)].norm());
    let ae = Mat::from_fn(n, n, |i, j| a[(i, j)] * (r[i] * c[j]));
    let lu = ae.partial_piv_lu();
    let u = lu.U();
    let rc = pivot_ratio((0..n).map(|i| u[(i, i)].norm()));
    let singular = || LtiError::Singular {
        what: what.to_string(),
        rcond: rc,
        why: why.to_string(),
    };
    if !(rc > singular_threshold(n)) {
        return Err(singular());
    }
    let be = Mat::from_fn(n, b.ncols(), |i, j| b[(i, j)] * r[i]);
    let y = lu.solve(&be);
    let x = Mat::from_fn(n, b.ncols(), |i, j| y[(i, j)] * c[i]);
    if !x.is_all_finite() {
        return Err(singular());
    }
    Ok(x)
}

/// Eigenvalues of a real square matrix (after diagonal balancing, see [`crate::balance`]).
pub(crate) fn eigenvalues(a: MatRef<'_, f64>, what: &'static str) -> Result<Vec<C64>, LtiError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    check_finite(what, a)?;
    let (ab, _) = crate::balance::balance(a);
    ab.eigenvalues().map_err(|e| LtiError::Decomposition {
        what,
        detail: format!("eigenvalue iteration: {e:?}"),
    })
}

/// Singular values (descending) of a real matrix.
pub(crate) fn singular_values(
    a: MatRef<'_, f64>,
    what: &'static str,
) -> Result<Vec<f64>, LtiError> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(Vec::new());
    }
    a.singular_values().map_err(|e| LtiError::Decomposition {
        what,
        detail: format!("SVD: {e:?}"),
    })
}

/// Largest singular value of a complex matrix.
pub(crate) fn sigma_max_c(a: MatRef<'_, C64>) -> Result<f64, LtiError> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(0.0);
    }
    let s = a.singular_values().map_err(|e| LtiError::Decomposition {
        what: "singular values of a frequency response",
        detail: format!("SVD: {e:?}"),
    })?;
    Ok(s.first().copied().unwrap_or(0.0))
}

/// Check that a matrix is finite, naming it in the error.
pub(crate) fn check_finite(what: &str, m: MatRef<'_, f64>) -> Result<(), LtiError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(LtiError::NonFinite {
                    what: what.to_string(),
                    row: i,
                    col: j,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// Check a matrix shape, naming it in the error.
pub(crate) fn check_shape(
    what: &str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LtiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::Dimension {
            what: what.to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
            expected: format!("{rows}x{cols}"),
        });
    }
    Ok(())
}

/// Shape and finiteness in one call.
pub(crate) fn check(
    what: &str,
    m: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LtiError> {
    check_shape(what, m, rows, cols)?;
    check_finite(what, m)
}

/// Check that a square matrix is symmetric to a relative tolerance.
pub(crate) fn check_symmetric(what: &str, m: MatRef<'_, f64>) -> Result<(), LtiError> {
    let n = m.nrows();
    let scale = m.norm_max().max(f64::MIN_POSITIVE);
    for j in 0..n {
        for i in 0..j {
            let d = (m[(i, j)] - m[(j, i)]).abs();
            // 1e-10 relative: well above the rounding of a matrix formed as Mᵀ M or B Bᵀ.
            if d > 1e-10 * scale {
                return Err(LtiError::InvalidParameter {
                    name: "symmetric matrix",
                    value: format!(
                        "{what}[{i},{j}] - {what}[{j},{i}] = {:e}",
                        m[(i, j)] - m[(j, i)]
                    ),
                    allowed: format!("{what} must be symmetric (to 1e-10 relative)"),
                });
            }
        }
    }
    Ok(())
}
