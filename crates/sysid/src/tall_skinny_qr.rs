//! The triangular factor `R` of a tall-skinny matrix (`N ≫ m`) by row blocks, never forming `Q`.
//!
//! Least squares through `[Φ | Y]` needs only the triangle of `Qᵀ A = [R; 0]`
//! ([`crate::least_squares`]). This module computes it as a *tall-skinny QR* (TSQR): with the
//! rows of `A` split into blocks `A_1, A_2, …`,
//! $$ R^{(0)} = 0, \qquad
//!    \begin{bmatrix} R^{(i-1)} \\ A_i \end{bmatrix} = Q_i \begin{bmatrix} R^{(i)} \\ 0 \end{bmatrix}, $$
//! and the last `R^{(i)}` is the triangle of `A` (unique up to the signs of its rows when `A`
//! has full column rank), since a product of orthogonal transformations is orthogonal.
//!
//! Each step uses `m` Householder reflectors that respect the triangular top (the structure of
//! LAPACK's `tpqrt`): the reflector of column `k` combines row `k` of `R^{(i−1)}` with the rows of
//! the block only, `v = [R_kk − α; a_k]`, `α = −sign(R_kk) ‖(R_kk, a_k)‖`. The total cost is the
//! `2 N m²` flops of one Householder QR of `A`, but a block of [`BLOCK_ROWS`] rows stays in the
//! L1 cache for all `m` reflectors instead of the whole matrix streaming from memory once per
//! column. The block is filled straight from the caller's column slices (for ARX: shifted
//! windows of `u` and `y`), so the full regressor is never stored.
//!
//! **Stability.** The reflectors are exactly the textbook ones, applied to `[R; A_i]`: the
//! result is backward stable like Householder QR of `A`; `AᵀA` is never formed. Every column gets
//! a reflector, even a numerically dependent one, so `|R_kk|` is the distance of column `k` from
//! the span of the previous ones and a rank test on `diag(R)` sees a deficiency.
//!
//! **Determinism.** The rows are cut into a number of segments that depends only on `N`; each
//! segment is factored on its own (in parallel if the caller's [`Par`] allows) and the segment
//! triangles are merged along a fixed binary tree, each merge being one more structured step with
//! the right triangle as the block. The dot products use a fixed number of partial sums
//! ([`LANES`]) combined in a fixed order, and no fused multiply-add, so the result is the same bit
//! for bit whatever the thread count and whichever SIMD instruction set the CPU offers.

use crate::least_squares::norm2;
use faer::Par;

/// Rows per block: `128 × 41` doubles (the sweep's widest case, 42 KB) fit the 48 KB L1 data
/// cache of the benchmark machine. Multiple of [`LANES`]. Measured in `benches/BENCHMARKS.md`.
pub(crate) const BLOCK_ROWS: usize = 128;

/// Partial sums per dot product (two 8-wide AVX-512 registers).
const LANES: usize = 16;

/// Columns updated together by one pass over the reflector (so it is loaded once per group).
const GROUP: usize = 4;

/// Fewest rows worth a segment of their own (below, segment merges cost more than they save).
const MIN_SEGMENT_ROWS: usize = 1024;

/// Most segments; four allows the two threads of the benchmark machine to balance their load.
const MAX_SEGMENTS: usize = 4;

/// `m × m` upper triangle, row-major (a reflector updates one row of it).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Upper {
    pub m: usize,
    pub r: Vec<f64>,
}

impl Upper {
    fn zeros(m: usize) -> Self {
        Self {
            m,
            r: vec![0.0; m * m],
        }
    }

    /// Entry `R_ij`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.r[i * self.m + j]
    }
}

/// Triangular factor of the matrix whose columns are `columns` (all of the same length `N`).
pub(crate) fn triangular_factor(columns: &[&[f64]], par: Par) -> Upper {
    let rows = columns.first().map_or(0, |c| c.len());
    debug_assert!(columns.iter().all(|c| c.len() == rows));
    let segments = (rows / MIN_SEGMENT_ROWS).clamp(1, MAX_SEGMENTS);
    factor_segments(columns, rows, 0, segments, segments, par)
}

/// Rows of segment `s` of `segments`: an even split, the remainder spread over the first ones.
fn segment_rows(rows: usize, segments: usize, s: usize) -> std::ops::Range<usize> {
    let (base, extra) = (rows / segments, rows % segments);
    let start = s * base + s.min(extra);
    start..start + base + usize::from(s < extra)
}

/// Triangle of segments `lo..hi`: halves factored (possibly in parallel), then merged.
fn factor_segments(
    columns: &[&[f64]],
    rows: usize,
    lo: usize,
    hi: usize,
    segments: usize,
    par: Par,
) -> Upper {
    if hi - lo == 1 {
        return factor_rows(columns, segment_rows(rows, segments, lo));
    }
    let mid = lo + (hi - lo) / 2;
    let left = || factor_segments(columns, rows, lo, mid, segments, par);
    let right = || factor_segments(columns, rows, mid, hi, segments, par);
    let (mut a, b) = match par {
        Par::Rayon(threads) if threads.get() > 1 => rayon::join(left, right),
        _ => (left(), right()),
    };
    merge(&mut a, &b);
    a
}

/// Absorb the triangle `b` into `a`: the triangle of `[a; b]`.
fn merge(a: &mut Upper, b: &Upper) {
    let m = a.m;
    let nb = m.div_ceil(LANES) * LANES;
    let mut block = vec![0.0; nb * m];
    for (j, col) in block.chunks_exact_mut(nb).enumerate() {
        for (i, v) in col.iter_mut().enumerate().take(j + 1) {
            *v = b.get(i, j);
        }
    }
    with_simd(|| absorb_block(&mut a.r, m, &mut block, nb, nb));
}

/// Sequential TSQR over a contiguous range of rows.
fn factor_rows(columns: &[&[f64]], range: std::ops::Range<usize>) -> Upper {
    let m = columns.len();
    let mut upper = Upper::zeros(m);
    let mut block = vec![0.0; BLOCK_ROWS * m];
    with_simd(|| {
        let mut start = range.start;
        while start < range.end {
            let len = (range.end - start).min(BLOCK_ROWS);
            // Pad to whole LANES with zero rows: they stay zero under every reflector and
            // change no sum.
            let nb = len.div_ceil(LANES) * LANES;
            for (dst, src) in block.chunks_exact_mut(BLOCK_ROWS).zip(columns) {
                dst[..len].copy_from_slice(&src[start..start + len]);
                dst[len..nb].fill(0.0);
            }
            absorb_block(&mut upper.r, m, &mut block, BLOCK_ROWS, nb);
            start += len;
        }
    });
    upper
}

/// Run `f` compiled for the widest SIMD instruction set the CPU has. The arithmetic is the same
/// in every variant (see the module docs), only the vector width changes.
#[inline(always)]
fn with_simd<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f")]
        unsafe fn avx512<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        #[target_feature(enable = "avx2")]
        unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { avx512(f) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { avx2(f) };
        }
    }
    f()
}

/// One structured step: replace the triangle `r` (`m × m`, row-major) by that of `[r; B]`, `B`
/// being the first `nb` rows (a multiple of [`LANES`]) of the column-major `block` with column
/// stride `ld`. `B` is overwritten.
#[inline(always)]
fn absorb_block(r: &mut [f64], m: usize, block: &mut [f64], ld: usize, nb: usize) {
    for k in 0..m {
        let (done, rest) = block.split_at_mut((k + 1) * ld);
        let x = &done[k * ld..k * ld + nb];
        let ss = sum_squares(x);
        if ss == 0.0 {
            // Nothing below R_kk: the reflector would be the identity.
            continue;
        }
        // ‖a_k‖ by the plain sum of squares unless it may have overflowed or lost the small
        // entries to underflow.
        let x_norm = if ss.is_finite() && ss > 1e-280 {
            ss.sqrt()
        } else {
            norm2(x.iter().copied())
        };
        let row = &mut r[k * m..(k + 1) * m];
        let rkk = row[k];
        let norm = rkk.hypot(x_norm);
        // α = −sign(R_kk)‖(R_kk, a_k)‖, v = [R_kk − α; a_k] with |v₀| = |R_kk| + ‖·‖ (no
        // cancellation), vᵀv = 2 ‖·‖ (‖·‖ + |R_kk|); column j becomes c − (2 vᵀc / vᵀv) v.
        let alpha = if rkk >= 0.0 { -norm } else { norm };
        let v0 = rkk - alpha;
        let denom = norm + rkk.abs();
        row[k] = alpha;
        let tail = &mut row[k + 1..];
        let mut groups = rest[..(m - k - 1) * ld].chunks_exact_mut(GROUP * ld);
        let mut j = 0;
        for group in groups.by_ref() {
            let (c0, g) = group.split_at_mut(ld);
            let (c1, g) = g.split_at_mut(ld);
            let (c2, c3) = g.split_at_mut(ld);
            let cols = [&mut c0[..nb], &mut c1[..nb], &mut c2[..nb], &mut c3[..nb]];
            let dots = dot4(x, &cols);
            let mut s = [0.0; GROUP];
            for (c, si) in s.iter_mut().enumerate() {
                *si = (v0 * tail[j + c] + dots[c]) / norm / denom;
                tail[j + c] -= *si * v0;
            }
            axpy4(x, s, cols);
            j += GROUP;
        }
        for col in groups.into_remainder().chunks_exact_mut(ld) {
            let col = &mut col[..nb];
            let s = (v0 * tail[j] + dot(x, col)) / norm / denom;
            tail[j] -= s * v0;
            for (cv, xv) in col.chunks_exact_mut(LANES).zip(x.chunks_exact(LANES)) {
                for l in 0..LANES {
                    cv[l] -= s * xv[l];
                }
            }
            j += 1;
        }
    }
}

/// Pairwise sum of the partial sums, in a fixed order.
#[inline(always)]
fn reduce(mut acc: [f64; LANES]) -> f64 {
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for l in 0..width {
            acc[l] += acc[l + width];
        }
    }
    acc[0]
}

#[inline(always)]
fn sum_squares(x: &[f64]) -> f64 {
    dot(x, x)
}

#[inline(always)]
fn dot(x: &[f64], c: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    for (xv, cv) in x.chunks_exact(LANES).zip(c.chunks_exact(LANES)) {
        for l in 0..LANES {
            acc[l] += xv[l] * cv[l];
        }
    }
    reduce(acc)
}

/// `xᵀc` for four columns in one pass over `x` (each sum exactly as [`dot`] forms it).
#[inline(always)]
fn dot4(x: &[f64], cols: &[&mut [f64]; GROUP]) -> [f64; GROUP] {
    let mut acc = [[0.0; LANES]; GROUP];
    let chunks = x.len() / LANES;
    for i in 0..chunks {
        let range = i * LANES..(i + 1) * LANES;
        let xv: &[f64; LANES] = x[range.clone()].try_into().unwrap();
        for (a, col) in acc.iter_mut().zip(cols) {
            let cv: &[f64; LANES] = col[range.clone()].try_into().unwrap();
            for l in 0..LANES {
                a[l] += xv[l] * cv[l];
            }
        }
    }
    acc.map(reduce)
}

/// `c_g −= s_g x` for four columns in one pass over `x`.
#[inline(always)]
fn axpy4(x: &[f64], s: [f64; GROUP], cols: [&mut [f64]; GROUP]) {
    let chunks = x.len() / LANES;
    let [c0, c1, c2, c3] = cols;
    for i in 0..chunks {
        let range = i * LANES..(i + 1) * LANES;
        let xv: &[f64; LANES] = x[range.clone()].try_into().unwrap();
        for (col, &sg) in [&mut *c0, &mut *c1, &mut *c2, &mut *c3].into_iter().zip(&s) {
            let cv: &mut [f64; LANES] = (&mut col[range.clone()]).try_into().unwrap();
            for l in 0..LANES {
                cv[l] -= sg * xv[l];
            }
        }
    }
}
