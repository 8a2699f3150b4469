//! Small dense-matrix helpers shared by the numerical modules (real and complex).
//!
//! Everything here is crate-private plumbing around faer: block assembly, checked linear
//! solves (faer's LU does not report singularity, so a pivot-ratio check is added), complex
//! conversions and norms.

use crate::isa::Isa;
use crate::LtiError;
use faer::prelude::*;
use faer::{Mat, MatMut};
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

/// `2^(−⌊log₂ x⌋)`, the power of two that brings a positive `x` into [1, 2); 1 for zero or
/// non-finite `x`.
fn pow2_scale(x: f64) -> f64 {
    // From the exponent bits for normal x (exact, and ~10× cheaper than log2/floor/powi,
    // which were half the cost of the small solves in the doubling iteration); subnormal
    // or extreme exponents take the general formula.
    if !(x > 0.0 && x.is_finite()) {
        return 1.0;
    }
    let e = ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    if (-1022..=1022).contains(&e) {
        f64::from_bits(((1023 - e) as u64) << 52)
    } else {
        2f64.powi(-(x.log2().floor() as i32))
    }
}

/// Power-of-two row and column scalings `(r, c)` that make every row, then every column, of
/// `diag(r) A diag(c)` have largest entry in [1, 2) (LAPACK `xGEEQU` style). `|aᵢⱼ|` comes
/// from `abs`; zero rows or columns keep factor 1.
fn equilibration(n: usize, abs: impl Fn(usize, usize) -> f64) -> (Vec<f64>, Vec<f64>) {
    // column-major traversal (faer's storage order); maxima are order-independent
    let mut rmax = vec![0.0f64; n];
    for j in 0..n {
        for (i, m) in rmax.iter_mut().enumerate() {
            *m = m.max(abs(i, j));
        }
    }
    let r: Vec<f64> = rmax.into_iter().map(pow2_scale).collect();
    let c: Vec<f64> = (0..n)
        .map(|j| pow2_scale((0..n).map(|i| r[i] * abs(i, j)).fold(0.0, f64::max)))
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
    solve_equilibrated(a, b, what, why)
}

/// An entry type of [`solve`] / [`solve_c`]: the magnitude the equilibration and the pivot
/// test read, and the exact scaling by the power-of-two equilibration factors.
trait Entry: faer::traits::ComplexField + Copy {
    fn magnitude(self) -> f64;
    /// `(D_r A D_c)_{ij}` from `a_{ij}`, `r_i`, `c_j`.
    fn equilibrate(self, r: f64, c: f64) -> Self;
    fn times(self, s: f64) -> Self;
}

impl Entry for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
    fn equilibrate(self, r: f64, c: f64) -> Self {
        self * r * c
    }
    fn times(self, s: f64) -> Self {
        self * s
    }
}

impl Entry for C64 {
    fn magnitude(self) -> f64 {
        self.norm()
    }
    fn equilibrate(self, r: f64, c: f64) -> Self {
        self * (r * c)
    }
    fn times(self, s: f64) -> Self {
        self * s
    }
}

/// `A X = B` by LU with partial pivoting of the equilibrated `D_r A D_c` (real or complex).
fn solve_equilibrated<T: Entry>(
    a: MatRef<'_, T>,
    b: MatRef<'_, T>,
    what: &str,
    why: &str,
) -> Result<Mat<T>, LtiError> {
    let n = a.nrows();
    let (r, c) = equilibration(n, |i, j| a[(i, j)].magnitude());
    let ae = Mat::from_fn(n, n, |i, j| a[(i, j)].equilibrate(r[i], c[j]));
    let lu = crate::decompositions::lu_generic(ae.as_ref());
    let u = lu.U();
    let rc = pivot_ratio((0..n).map(|i| u[(i, i)].magnitude()));
    let singular = || LtiError::Singular {
        what: what.to_string(),
        rcond: rc,
        why: why.to_string(),
    };
    if !(rc > singular_threshold(n)) {
        return Err(singular());
    }
    let be = Mat::from_fn(n, b.ncols(), |i, j| b[(i, j)].times(r[i]));
    let y = crate::decompositions::lu_solve_generic(&lu, be.as_ref(), false);
    let x = Mat::from_fn(n, b.ncols(), |i, j| y[(i, j)].times(c[i]));
    if !x.is_all_finite() {
        return Err(singular());
    }
    Ok(x)
}

/// Workspace of [`solve`] for repeated `n × n` solves with `k` right-hand sides, so that
/// an iteration (the doubling DARE solver) allocates once instead of at every step: the
/// caller writes `A` into [`Self::lhs_mut`] and `B` into [`Self::rhs_mut`], then
/// [`Self::solve`] returns a view of `X = A⁻¹ B`.
///
/// The solve is Gaussian elimination with partial pivoting on the augmented matrix
/// `[D_r A D_c | D_r B]`, followed by back substitution with `U`: the arithmetic of an LU
/// factorization followed by two triangular solves, but the unit lower factor is applied
/// to `B` while it is formed and never stored. The augmented matrix is kept row-major, so
/// that every update runs along a whole row (`n + k` entries) rather than along the short
/// columns below the pivot: at `n ≈ 17` this is several times faster than faer's recursive
/// LU and triangular solves, whose per-call set-up dominates at that size.
pub(crate) struct SolveWorkspace {
    n: usize,
    k: usize,
    r: Vec<f64>,
    c: Vec<f64>,
    /// `[A | B]`, `n × (n + k)` row-major.
    aug: Vec<f64>,
}

impl SolveWorkspace {
    pub(crate) fn new(n: usize, k: usize) -> Self {
        Self {
            n,
            k,
            r: vec![1.0; n],
            c: vec![1.0; n],
            aug: vec![0.0; n * (n + k)],
        }
    }

    /// Row-major view of columns `j0 .. j0 + ncols` of the augmented matrix.
    fn view_mut(&mut self, j0: usize, ncols: usize) -> MatMut<'_, f64> {
        let (n, w) = (self.n, self.n + self.k);
        if n == 0 {
            return MatMut::from_column_major_slice_mut(&mut [], 0, ncols);
        }
        // A row-major n × ncols matrix with row stride w is the transpose of a column-major
        // ncols × n one with column stride w.
        MatMut::from_column_major_slice_with_stride_mut(&mut self.aug[j0..], ncols, n, w)
            .transpose_mut()
    }

    /// The matrix `A` (contents on entry to [`Self::solve`]).
    pub(crate) fn lhs_mut(&mut self) -> MatMut<'_, f64> {
        self.view_mut(0, self.n)
    }

    /// The right-hand sides `B` (contents on entry to [`Self::solve`]).
    pub(crate) fn rhs_mut(&mut self) -> MatMut<'_, f64> {
        self.view_mut(self.n, self.k)
    }

    /// `X = A⁻¹ B` for the matrices written into [`Self::lhs_mut`] and [`Self::rhs_mut`]
    /// (both are overwritten): the same equilibration, pivot-ratio test and errors as
    /// [`solve`].
    pub(crate) fn solve(&mut self, what: &str, why: &str) -> Result<MatRef<'_, f64>, LtiError> {
        let (n, k) = (self.n, self.k);
        if n == 0 {
            return Ok(self.view_mut(n, k).into_const());
        }
        let (rc, finite) = self.kernel_on(Isa::detect());
        let singular = || LtiError::Singular {
            what: what.to_string(),
            rcond: rc,
            why: why.to_string(),
        };
        if !(rc > singular_threshold(n)) || !finite {
            return Err(singular());
        }
        Ok(self.view_mut(n, k).into_const())
    }

    /// Equilibration, elimination, pivot ratio and (unless singular) back substitution and
    /// unscaling of the solution: `(pivot ratio, solution finite)`.
    #[inline(always)]
    fn kernel(&mut self) -> (f64, bool) {
        let (n, w) = (self.n, self.n + self.k);
        self.equilibrate();
        eliminate(n, &mut self.aug);
        let rc = pivot_ratio((0..n).map(|i| self.aug[i * w + i].abs()));
        if !(rc > singular_threshold(n)) {
            return (rc, true);
        }
        back_substitute(n, &mut self.aug);
        // finiteness on the bit patterns: an integer reduction, which vectorizes
        let mut nonfinite = false;
        for (row, ci) in self.aug.chunks_exact_mut(w).zip(&self.c) {
            for y in &mut row[n..] {
                *y *= ci;
                nonfinite |= (y.to_bits() & !SIGN) >= INFINITY_BITS;
            }
        }
        (rc, !nonfinite)
    }

    /// `[A | B] ← [D_r A D_c | D_r B]` with the scalings of [`equilibration`] (the same
    /// factors: maxima do not depend on the traversal order), `D_c` kept for the solution.
    #[inline(always)]
    fn equilibrate(&mut self) {
        let (n, w) = (self.n, self.n + self.k);
        let (r, c) = (&mut self.r, &mut self.c);
        c.fill(0.0);
        for (row, ri) in self.aug.chunks_exact(w).zip(r.iter_mut()) {
            // four running maxima, so that the loop vectorizes (max is order-independent)
            let mut m = [0.0f64; 4];
            let chunks = row[..n].chunks_exact(4);
            for x in chunks.remainder() {
                m[0] = m[0].max(x.abs());
            }
            for x in chunks {
                for (ml, xl) in m.iter_mut().zip(x) {
                    *ml = ml.max(xl.abs());
                }
            }
            *ri = pow2_scale(m[0].max(m[1]).max(m[2].max(m[3])));
            for (cj, x) in c.iter_mut().zip(&row[..n]) {
                *cj = cj.max(*ri * x.abs());
            }
        }
        for cj in c.iter_mut() {
            *cj = pow2_scale(*cj);
        }
        for (row, ri) in self.aug.chunks_exact_mut(w).zip(r.iter()) {
            let (lhs, rhs) = row.split_at_mut(n);
            for (x, cj) in lhs.iter_mut().zip(c.iter()) {
                *x = *x * ri * cj;
            }
            for x in rhs {
                *x *= ri;
            }
        }
    }
}

const SIGN: u64 = 1 << 63;
const INFINITY_BITS: u64 = f64::INFINITY.to_bits();

impl SolveWorkspace {
    /// [`Self::kernel`] compiled for `isa` (`crate::isa`): its plain loops are
    /// auto-vectorized for AVX2/FMA-class CPUs too (the crate is built for baseline x86-64;
    /// there is no AVX-512 twin, the AVX2 one runs there). No fused multiply-add is formed
    /// (Rust never contracts `x − l·u`; `mul_add` would fall back to a slow software routine
    /// on CPUs without FMA), so the results do not depend on the instruction set (test
    /// `identical_bits_for_every_instruction_set`).
    #[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
    fn kernel_on(&mut self, isa: Isa) -> (f64, bool) {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            unsafe fn avx2(ws: &mut SolveWorkspace) -> (f64, bool) {
                ws.kernel()
            }
            if isa.at_most_avx2().kind() == crate::isa::Kind::Avx2 {
                // SAFETY: an `Isa` of this kind is made only after run-time detection of
                // the features (crate::isa), so the CPU has them.
                return unsafe { avx2(self) };
            }
        }
        self.kernel()
    }
}

/// Pivots eliminated together: the rows below are updated once per block, with the block's
/// multipliers applied in turn to each entry held in a register, instead of once per pivot
/// (the update is bound by loads and stores, not arithmetic).
const BLOCK: usize = 4;

/// `x ← x − Σ_r l_r u_r` over the block's rows `u_r`, applied in the order `r = 0, 1, …` to
/// each entry: exactly the rounding of the one-pivot-at-a-time update.
#[inline(always)]
fn block_update(x: &mut [f64], l: &[f64], u: &[&[f64]]) {
    if let ([l0, l1, l2, l3], [u0, u1, u2, u3]) = (l, u) {
        for ((((x, a), b), c), d) in x.iter_mut().zip(*u0).zip(*u1).zip(*u2).zip(*u3) {
            *x = *x - l0 * a - l1 * b - l2 * c - l3 * d;
        }
    } else {
        for (lr, ur) in l.iter().zip(u) {
            for (x, y) in x.iter_mut().zip(*ur) {
                *x -= lr * y;
            }
        }
    }
}

/// Gaussian elimination with partial pivoting (largest |entry| of the column, first on
/// ties, as LAPACK `xGETF2`) of the `n × n` left block of the row-major `aug` (`n` rows),
/// applied to whole rows: afterwards the left block holds `U` on and above the diagonal
/// and the right block holds `L⁻¹ P B` (multipliers are not kept beyond their block).
///
/// Pivots are taken in blocks of [`BLOCK`]: within a block the panel columns are updated
/// at once (they are needed for the next pivot search), the multipliers are stored in
/// place, and each pivot row is brought up to date just before it is used; the columns
/// right of the panel of the remaining rows are updated once at the end of the block. The
/// arithmetic, and its rounding, is that of the unblocked right-looking elimination.
#[inline(always)]
fn eliminate(n: usize, aug: &mut [f64]) {
    let w = aug.len() / n;
    let mut p = 0;
    while p < n {
        let b = BLOCK.min(n - p);
        let e = p + b; // panel columns p..e, trailing columns e..w
        for q in p..e {
            let mut imax = q;
            let mut max = 0.0f64;
            for i in q..n {
                let v = aug[i * w + q].abs();
                if v > max {
                    max = v;
                    imax = i;
                }
            }
            let (top, below) = aug.split_at_mut((q + 1) * w);
            let (done, pivot_row) = top.split_at_mut(q * w);
            if imax != q {
                // whole row from the panel start: the block's multipliers move with it
                pivot_row[p..].swap_with_slice(&mut below[(imax - q - 1) * w + p..(imax - q) * w]);
            }
            // the pivot row's trailing columns still lack the block's earlier pivots
            let earlier: [&[f64]; BLOCK] = core::array::from_fn(|r| {
                if p + r < q {
                    &done[(p + r) * w + e..(p + r + 1) * w]
                } else {
                    &[]
                }
            });
            let (head, tail) = pivot_row.split_at_mut(e);
            block_update(tail, &head[p..q], &earlier[..q - p]);
            let inv = pivot_row[q].recip();
            let pivot_panel = &pivot_row[q + 1..e];
            for row in below.chunks_exact_mut(w) {
                let l = row[q] * inv;
                row[q] = l;
                for (x, y) in row[q + 1..e].iter_mut().zip(pivot_panel) {
                    *x -= l * y;
                }
            }
        }
        let (top, below) = aug.split_at_mut(e * w);
        let pivots: [&[f64]; BLOCK] = core::array::from_fn(|r| {
            if r < b {
                &top[(p + r) * w + e..(p + r + 1) * w]
            } else {
                &[]
            }
        });
        for row in below.chunks_exact_mut(w) {
            let (head, tail) = row.split_at_mut(e);
            block_update(tail, &head[p..e], &pivots[..b]);
        }
        p = e;
    }
}

/// `Y ← U⁻¹ Y` for the upper triangle `U` of the left `n × n` block of the row-major
/// `aug` and its right block `Y`: row `p` of the solution, from the last, then its
/// multiples subtracted from the rows above — in blocks of [`BLOCK`] rows, the rows above
/// a block updated once per block in the same order (and rounding) as row by row.
#[inline(always)]
fn back_substitute(n: usize, aug: &mut [f64]) {
    let w = aug.len() / n;
    let mut e = n;
    while e > 0 {
        let b = BLOCK.min(e);
        let p = e - b; // block rows p..e
        let (above, block) = aug.split_at_mut(p * w);
        let block = &mut block[..b * w];
        for q in (0..b).rev() {
            let (upper, rest) = block.split_at_mut(q * w);
            let row = &mut rest[..w];
            let d = row[p + q];
            for y in &mut row[n..] {
                *y /= d;
            }
            let row = &row[n..];
            for other in upper.chunks_exact_mut(w) {
                let u = other[p + q];
                for (x, y) in other[n..].iter_mut().zip(row) {
                    *x -= u * y;
                }
            }
        }
        // rows above: the block's solution rows from the last, as row by row
        let sol: [&[f64]; BLOCK] = core::array::from_fn(|r| {
            if r < b {
                &block[(b - 1 - r) * w + n..(b - r) * w]
            } else {
                &[]
            }
        });
        for other in above.chunks_exact_mut(w) {
            let l: [f64; BLOCK] =
                core::array::from_fn(|r| if r < b { other[e - 1 - r] } else { 0.0 });
            block_update(&mut other[n..], &l[..b], &sol[..b]);
        }
        e = p;
    }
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
    solve_equilibrated(a, b, what, why)
}

/// Eigenvalues of a real square matrix (after diagonal balancing, see [`crate::balance`]).
pub(crate) fn eigenvalues(a: MatRef<'_, f64>, what: &'static str) -> Result<Vec<C64>, LtiError> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    check_finite(what, a)?;
    let (ab, _) = crate::balance::balance(a);
    crate::decompositions::eigenvalues(ab.as_ref()).map_err(|e| LtiError::Decomposition {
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
    crate::decompositions::singular_values(a).map_err(|e| LtiError::Decomposition {
        what,
        detail: format!("SVD: {e:?}"),
    })
}

/// Largest singular value of a complex matrix.
pub(crate) fn sigma_max_c(a: MatRef<'_, C64>) -> Result<f64, LtiError> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(0.0);
    }
    let s = crate::decompositions::singular_values_c64(a).map_err(|e| LtiError::Decomposition {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-place solve of the doubling iteration against [`solve`] (faer's LU, the same
    /// equilibration), on a badly scaled regular matrix (row scales 10⁻⁶ … 10⁶, as in the
    /// weighted plants that made the equilibration necessary) with pivoting.
    #[test]
    fn workspace_solve_matches_solve() {
        for n in [1usize, 2, 5, 8, 17, 40] {
            let k = 2 * n;
            // deterministic pseudo-random entries in [-1, 1), diagonal not dominant
            let mut seed = 0x2545_f491_4f6c_dd1du64 ^ n as u64;
            let mut next = || {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            };
            let scale = |i: usize| 10f64.powi((i % 13) as i32 - 6);
            let a = Mat::from_fn(n, n, |i, _| scale(i) * next());
            let b = Mat::from_fn(n, k, |i, _| scale(i) * next());
            let reference = solve(a.as_ref(), b.as_ref(), "A", "test").unwrap();
            let mut ws = SolveWorkspace::new(n, k);
            ws.lhs_mut().copy_from(&a);
            ws.rhs_mut().copy_from(&b);
            let x = ws.solve("A", "test").unwrap();
            // Both are backward-stable solves of the same equilibrated system, so they agree
            // to the forward-error bound n·ε·κ (κ of the equilibrated matrix, times 8 for
            // the growth factor and the two independent roundings).
            let (r, c) = equilibration(n, |i, j| a[(i, j)].abs());
            let ae = Mat::from_fn(n, n, |i, j| a[(i, j)] * r[i] * c[j]);
            let s = ae.singular_values().unwrap();
            let kappa = s[0] / s[n - 1];
            for j in 0..k {
                let col_max = (0..n).map(|i| reference[(i, j)].abs()).fold(0.0, f64::max);
                for i in 0..n {
                    let err = (x[(i, j)] - reference[(i, j)]).abs();
                    assert!(
                        err <= 8.0 * n as f64 * f64::EPSILON * kappa * col_max,
                        "n = {n}, x[{i},{j}] = {} vs {} (κ = {kappa:e})",
                        x[(i, j)],
                        reference[(i, j)]
                    );
                }
            }
        }
    }

    /// Reference (analytic): `[[0, 2], [3, 0]] X = I` needs the row exchange and has
    /// `X = [[0, 1/3], [1/2, 0]]`, correctly rounded (one division per entry).
    #[test]
    fn workspace_solve_pivots() {
        let mut ws = SolveWorkspace::new(2, 2);
        ws.lhs_mut()
            .copy_from(faer::mat![[0.0, 2.0], [3.0, 0.0]].as_ref());
        ws.rhs_mut().copy_from(Mat::<f64>::identity(2, 2).as_ref());
        let x = ws.solve("A", "test").unwrap();
        assert_eq!(x[(0, 0)], 0.0);
        assert_eq!(x[(1, 1)], 0.0);
        assert!((x[(0, 1)] - 1.0 / 3.0).abs() <= f64::EPSILON / 3.0);
        assert_eq!(x[(1, 0)], 0.5);
    }

    /// Reference: the baseline (SSE2) build of the kernel. The AVX2 twin performs the same
    /// operations in the same order with no fused multiply-add, so not a bit may differ.
    #[test]
    fn identical_bits_for_every_instruction_set() {
        let n = 23;
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let a = Mat::from_fn(n, n, |i, _| 10f64.powi((i % 7) as i32 - 3) * next());
        let b = Mat::from_fn(n, 5, |_, _| next());
        let run = |isa: Isa| {
            let mut ws = SolveWorkspace::new(n, 5);
            ws.lhs_mut().copy_from(&a);
            ws.rhs_mut().copy_from(&b);
            let (rc, finite) = ws.kernel_on(isa);
            assert!(finite && rc > singular_threshold(n), "rcond {rc:e}");
            let bits: Vec<u64> = ws.aug.iter().map(|x| x.to_bits()).collect();
            (rc.to_bits(), bits)
        };
        let baseline = run(Isa::baseline());
        for isa in Isa::supported() {
            assert!(run(isa) == baseline, "{isa:?}");
        }
    }

    /// A singular matrix (two equal rows) is refused with the pivot ratio, as by [`solve`].
    #[test]
    fn workspace_solve_refuses_singular() {
        let a = faer::mat![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [1.0, 2.0, 3.0]];
        let mut ws = SolveWorkspace::new(3, 1);
        ws.lhs_mut().copy_from(&a);
        ws.rhs_mut().fill(1.0);
        match ws.solve("A", "test") {
            Err(LtiError::Singular { what, rcond, .. }) => {
                assert_eq!(what, "A");
                assert!(rcond <= singular_threshold(3), "rcond = {rcond:e}");
            }
            other => panic!("expected Singular, got {other:?}"),
        }
        assert!(matches!(
            solve(a.as_ref(), Mat::<f64>::ones(3, 1).as_ref(), "A", "test"),
            Err(LtiError::Singular { .. })
        ));
        // n = 0: nothing to solve
        let mut ws = SolveWorkspace::new(0, 0);
        assert_eq!(ws.solve("A", "test").unwrap().nrows(), 0);
    }
}
