//! Banded matrices and a banded LU with partial pivoting.
//!
//! A uniform Hermite mesh couples DOF $i$ only with DOFs $|i - j| \le 3$, so every global matrix
//! (mass, stiffness, geometric, aerodynamic, Newton tangent) is banded with half-bandwidth 3.
//! The pattern is fixed once; values are refilled. Storage, matrix–vector products and the LU
//! all cost $O(n)$, which makes the time step linear in the element count.

use crate::FemError;
use faer::Mat;

/// A square band matrix, row-major: row `i` stores columns `i − kl ..= i + ku`.
#[derive(Debug, Clone, PartialEq)]
pub struct Banded {
    n: usize,
    kl: usize,
    ku: usize,
    data: Vec<f64>,
}

impl Banded {
    /// The zero `n × n` matrix with `kl` sub- and `ku` super-diagonals.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            data: vec![0.0; n * (kl + ku + 1)],
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of sub-diagonals.
    pub fn kl(&self) -> usize {
        self.kl
    }

    /// Number of super-diagonals.
    pub fn ku(&self) -> usize {
        self.ku
    }

    fn width(&self) -> usize {
        self.kl + self.ku + 1
    }

    /// True when `(i, j)` lies inside the band.
    pub fn in_band(&self, i: usize, j: usize) -> bool {
        i < self.n && j < self.n && j + self.kl >= i && j <= i + self.ku
    }

    /// Entry `(i, j)`; zero outside the band.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if self.in_band(i, j) {
            self.data[i * self.width() + j + self.kl - i]
        } else {
            0.0
        }
    }

    /// Add `v` to entry `(i, j)`.
    ///
    /// # Panics
    /// If `(i, j)` lies outside the band (an assembly bug, not a user error).
    #[inline]
    #[track_caller]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(self.in_band(i, j), "({i}, {j}) outside the band");
        let w = self.width();
        self.data[i * w + j + self.kl - i] += v;
    }

    /// Set every stored entry to zero (the pattern is kept).
    pub fn fill_zero(&mut self) {
        self.data.iter_mut().for_each(|x| *x = 0.0);
    }

    /// `self += alpha · other` (same shape and band).
    #[track_caller]
    pub fn axpy(&mut self, alpha: f64, other: &Banded) {
        assert!(self.n == other.n && self.kl == other.kl && self.ku == other.ku);
        for (a, b) in self.data.iter_mut().zip(other.data.iter()) {
            *a += alpha * b;
        }
    }

    /// `y = A x`.
    #[track_caller]
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        assert!(x.len() == self.n && y.len() == self.n);
        let w = self.width();
        if self.kl == 3 && self.ku == 3 && self.n > 6 {
            // The Hermite band: fixed-width interior rows the compiler unrolls.
            for i in 3..self.n - 3 {
                let row: &[f64; 7] = self.data[i * 7..i * 7 + 7].try_into().expect("width 7");
                let xs: &[f64; 7] = x[i - 3..i + 4].try_into().expect("width 7");
                let mut s = 0.0;
                for k in 0..7 {
                    s += row[k] * xs[k];
                }
                y[i] = s;
            }
            for i in (0..3).chain(self.n - 3..self.n) {
                y[i] = self.row_dot(i, x);
            }
            return;
        }
        for (i, yi) in y.iter_mut().enumerate() {
            let j0 = i.saturating_sub(self.kl);
            let j1 = (i + self.ku).min(self.n - 1);
            let row = &self.data[i * w + j0 + self.kl - i..];
            let mut s = 0.0;
            for (a, xj) in row.iter().zip(&x[j0..=j1]) {
                s += a * xj;
            }
            *yi = s;
        }
    }

    /// `yₖ = Aₖ xₖ` for `K` matrices of one shape in one pass over the rows (each product
    /// summed exactly as [`Banded::mul_vec`] does: the same values, fewer loop overheads, and
    /// the `K` independent sums overlap).
    #[track_caller]
    pub fn mul_vecs<const K: usize>(a: [&Banded; K], x: [&[f64]; K], y: [&mut [f64]; K]) {
        let n = a[0].n;
        for k in 0..K {
            assert!(a[k].n == n && a[k].kl == a[0].kl && a[k].ku == a[0].ku);
            assert!(x[k].len() == n && y[k].len() == n);
        }
        if a[0].kl != 3 || a[0].ku != 3 || n <= 6 {
            for ((a, x), y) in a.into_iter().zip(x).zip(y) {
                a.mul_vec(x, y);
            }
            return;
        }
        for i in 3..n - 3 {
            for k in 0..K {
                let row: &[f64; 7] = a[k].data[i * 7..i * 7 + 7].try_into().expect("width 7");
                let xs: &[f64; 7] = x[k][i - 3..i + 4].try_into().expect("width 7");
                let mut s = 0.0;
                for (r, xj) in row.iter().zip(xs) {
                    s += r * xj;
                }
                y[k][i] = s;
            }
        }
        for i in (0..3).chain(n - 3..n) {
            for k in 0..K {
                y[k][i] = a[k].row_dot(i, x[k]);
            }
        }
    }

    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let w = self.width();
        let j0 = i.saturating_sub(self.kl);
        let j1 = (i + self.ku).min(self.n - 1);
        let row = &self.data[i * w + j0 + self.kl - i..];
        row.iter().zip(&x[j0..=j1]).map(|(a, b)| a * b).sum()
    }

    /// Row sums `Σⱼ |Aᵢⱼ|`.
    pub fn row_abs_sums(&self) -> Vec<f64> {
        let w = self.width();
        (0..self.n)
            .map(|i| self.data[i * w..(i + 1) * w].iter().map(|a| a.abs()).sum())
            .collect()
    }

    /// `y = A x`, returning `maxᵢ Σⱼ |Aᵢⱼ xⱼ|` (the scale of the product's round-off).
    #[track_caller]
    pub fn mul_vec_abs(&self, x: &[f64], y: &mut [f64]) -> f64 {
        assert!(x.len() == self.n && y.len() == self.n);
        let w = self.width();
        let mut big = 0.0_f64;
        for (i, yi) in y.iter_mut().enumerate() {
            let j0 = i.saturating_sub(self.kl);
            let j1 = (i + self.ku).min(self.n - 1);
            let row = &self.data[i * w + j0 + self.kl - i..];
            let (mut s, mut t) = (0.0, 0.0);
            for (a, xj) in row.iter().zip(&x[j0..=j1]) {
                let p = a * xj;
                s += p;
                t += p.abs();
            }
            *yi = s;
            big = big.max(t);
        }
        big
    }

    /// `xᵀ A y`.
    pub fn bilinear(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut t = vec![0.0; self.n];
        self.mul_vec(y, &mut t);
        x.iter().zip(&t).map(|(a, b)| a * b).sum()
    }

    /// The largest absolute diagonal entry.
    pub fn max_abs_diagonal(&self) -> f64 {
        (0..self.n)
            .map(|i| self.get(i, i).abs())
            .fold(0.0, f64::max)
    }

    /// Dense copy (for eigen-solvers and the state-space export).
    pub fn to_dense(&self) -> Mat<f64> {
        Mat::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }
}

/// LU factorization of a band matrix. The piston-theory Jacobian is not symmetric, hence LU
/// rather than Cholesky.
///
/// The Newton tangents here are dominated by `M/(βΔt²)` and `K`, both symmetric positive
/// definite, so elimination without pivoting is tried first (no fill beyond `ku`, about half
/// the work); if a pivot is tiny or the elements grow by more than [`MAX_GROWTH`] the matrix is
/// refactored with partial pivoting (the unblocked LAPACK `gbtf2` algorithm), whose row
/// interchanges widen `U` to `kl + ku` super-diagonals. Storage is column-major with
/// `2 kl + ku + 1` rows per column, as in LAPACK.
#[derive(Debug, Clone)]
pub struct BandedLu {
    n: usize,
    kl: usize,
    ku: usize,
    ld: usize,
    ab: Vec<f64>,
    backup: Vec<f64>,
    inv_diag: Vec<f64>,
    pivots: Vec<usize>,
    factored: bool,
    pivoted: bool,
}

/// Largest loss `|a_jj| / |u_jj|` of a diagonal entry accepted from elimination without
/// pivoting (for matrices with a positive definite symmetric part, as here, elimination without
/// pivoting is stable; the test catches the matrices where it is not).
pub const MAX_GROWTH: f64 = 1e6;

impl BandedLu {
    /// Workspace for `n × n` matrices with band `(kl, ku)`.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        let ld = 2 * kl + ku + 1;
        Self {
            n,
            kl,
            ku,
            ld,
            ab: vec![0.0; ld * n],
            backup: vec![0.0; ld * n],
            inv_diag: vec![0.0; n],
            pivots: vec![0; n],
            factored: false,
            pivoted: false,
        }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        j * self.ld + self.kl + self.ku + i - j
    }

    /// Load `Σ cₖ Aₖ` (all with this workspace's band) as the matrix to factor.
    #[track_caller]
    pub fn load(&mut self, terms: &[(f64, &Banded)]) {
        self.ab.iter_mut().for_each(|x| *x = 0.0);
        self.factored = false;
        for &(c, a) in terms {
            assert!(a.n == self.n && a.kl == self.kl && a.ku == self.ku);
            self.add_banded(c, a);
        }
    }

    /// The loaded matrix in this workspace's storage (to cache and [`BandedLu::load_raw`]).
    pub fn raw(&self) -> &[f64] {
        &self.ab
    }

    /// Load a matrix previously saved from [`BandedLu::raw`] (a plain copy).
    #[track_caller]
    pub fn load_raw(&mut self, raw: &[f64]) {
        self.ab.copy_from_slice(raw);
        self.factored = false;
    }

    /// Load `raw + alpha · other`, two matrices saved from [`BandedLu::raw`] (one pass; the
    /// same values as [`BandedLu::load_raw`] followed by [`BandedLu::axpy_raw`]).
    #[track_caller]
    pub fn load_raw_axpy(&mut self, raw: &[f64], alpha: f64, other: &[f64]) {
        assert!(raw.len() == self.ab.len() && other.len() == self.ab.len());
        for ((x, r), o) in self.ab.iter_mut().zip(raw).zip(other) {
            *x = r + alpha * o;
        }
        self.factored = false;
    }

    /// Add `alpha ·` a matrix saved from [`BandedLu::raw`] to the loaded matrix.
    #[track_caller]
    pub fn axpy_raw(&mut self, alpha: f64, raw: &[f64]) {
        debug_assert!(!self.factored);
        for (x, r) in self.ab.iter_mut().zip(raw) {
            *x += alpha * r;
        }
    }

    /// Add `v` to entry `(i, j)` of the loaded (not yet factored) matrix.
    #[inline]
    #[track_caller]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(!self.factored);
        debug_assert!(j + self.kl >= i && j <= i + self.ku);
        let k = self.idx(i, j);
        self.ab[k] += v;
    }

    /// Add the row-major 4×4 block `b` at rows and columns `k..k + 4` (an element matrix;
    /// needs `kl, ku ≥ 3`).
    #[inline]
    #[track_caller]
    pub fn add_block4(&mut self, k: usize, b: &[f64; 16]) {
        debug_assert!(!self.factored && self.kl >= 3 && self.ku >= 3 && k + 4 <= self.n);
        let kv = self.kl + self.ku;
        for j in 0..4 {
            // Column k + j: entry (k + i, k + j) at (k + j)·ld + kv + i − j.
            let base = (k + j) * self.ld + kv - j;
            let col = &mut self.ab[base..base + 4];
            for (i, x) in col.iter_mut().enumerate() {
                *x += b[4 * i + j];
            }
        }
    }

    /// Add the column-major 4×4 block `b` (`b[4 j + i]` is entry `(k + i, k + j)`) at rows and
    /// columns `k..k + 4`: each block column is a contiguous run of the band storage.
    #[inline]
    #[track_caller]
    pub fn add_block4_col_major(&mut self, k: usize, b: &[f64; 16]) {
        debug_assert!(!self.factored && self.kl >= 3 && self.ku >= 3 && k + 4 <= self.n);
        let kv = self.kl + self.ku;
        for (j, bj) in b.chunks_exact(4).enumerate() {
            let base = (k + j) * self.ld + kv - j;
            for (x, v) in self.ab[base..base + 4].iter_mut().zip(bj) {
                *x += v;
            }
        }
    }

    /// Dense copy of the loaded matrix (before [`BandedLu::factor`]).
    pub fn to_dense_loaded(&self) -> Mat<f64> {
        assert!(
            !self.factored,
            "the matrix has been overwritten by its factors"
        );
        Mat::from_fn(self.n, self.n, |i, j| {
            if j + self.kl >= i && j <= i + self.ku {
                self.ab[self.idx(i, j)]
            } else {
                0.0
            }
        })
    }

    /// Add `alpha · A` to the loaded matrix.
    pub fn add_banded(&mut self, alpha: f64, a: &Banded) {
        let w = a.width();
        for i in 0..self.n {
            let j0 = i.saturating_sub(self.kl);
            let j1 = (i + self.ku).min(self.n - 1);
            for j in j0..=j1 {
                let k = self.idx(i, j);
                self.ab[k] += alpha * a.data[i * w + j + a.kl - i];
            }
        }
    }

    /// Factor in place. Fails on an exactly zero or non-finite pivot.
    pub fn factor(&mut self) -> Result<(), FemError> {
        self.backup.copy_from_slice(&self.ab);
        if self.factor_without_pivoting() {
            self.pivoted = false;
            self.factored = true;
            return Ok(());
        }
        std::mem::swap(&mut self.ab, &mut self.backup);
        self.pivoted = true;
        self.factor_with_pivoting()
    }

    /// True when every pivot was acceptable (see [`MAX_GROWTH`]).
    fn factor_without_pivoting(&mut self) -> bool {
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld);
        let kv = kl + ku;
        // In column-major band storage A(j + i, j) = ab[cj + i] and A(j, j + k) =
        // ab[cj + (ld − 1) k], with cj = j·ld + kv the diagonal.
        let step = ld - 1;
        let mut first = 0;
        if kl == 3 && ku == 3 && n >= 4 {
            if !self.factor_hermite_interior() {
                return false;
            }
            first = n - 3;
        }
        for j in first..n {
            let cj = j * ld + kv;
            // A pivot that lost most of its original diagonal entry signals cancellation (the
            // comparison also rejects NaN).
            let piv = self.ab[cj];
            let acceptable = piv.abs() * MAX_GROWTH > self.backup[cj].abs();
            if !acceptable {
                return false;
            }
            let inv = 1.0 / piv;
            self.inv_diag[j] = inv;
            let km = kl.min(n - 1 - j);
            for x in &mut self.ab[cj + 1..cj + 1 + km] {
                *x *= inv;
            }
            for k in 1..=ku.min(n - 1 - j) {
                let cc = cj + step * k;
                let t = self.ab[cc];
                if t != 0.0 {
                    let (lcol, ccol) = self.ab.split_at_mut(cc + 1);
                    let lv = &lcol[cj + 1..cj + 1 + km];
                    for (x, li) in ccol[..km].iter_mut().zip(lv) {
                        *x -= li * t;
                    }
                }
            }
        }
        true
    }

    /// Columns `0..n − 3` of [`BandedLu::factor_without_pivoting`] for the Hermite band.
    ///
    /// Column `j` touches only the 4×4 window `A(j..j + 4, j..j + 4)`, which is carried in
    /// registers from one column to the next (one new row and column are read per column),
    /// so the dependency from one pivot to the next does not go through memory. Each entry
    /// is stored once, when final (row `j` of `U`, column `j` of `L`); the trailing 3×3
    /// block is written back for the general loop. Every entry receives the same updates,
    /// in the same order, as in the column loop, so the factors are identical. False on an
    /// unacceptable pivot (see [`MAX_GROWTH`]).
    #[allow(clippy::needless_range_loop)] // i, k index the window: indices read best
    fn factor_hermite_interior(&mut self) -> bool {
        let (n, ld) = (self.n, self.ld);
        let kv = self.kl + self.ku;
        let step = ld - 1;
        // b[i][k] = A(j + i, j + k) at ab[cj + step·k + i].
        let mut b = [[0.0; 4]; 4];
        for (i, row) in b.iter_mut().enumerate() {
            for (k, x) in row.iter_mut().enumerate() {
                *x = self.ab[kv + step * k + i];
            }
        }
        for j in 0..n - 3 {
            let cj = j * ld + kv;
            let piv = b[0][0];
            let acceptable = piv.abs() * MAX_GROWTH > self.backup[cj].abs();
            if !acceptable {
                return false;
            }
            let inv = 1.0 / piv;
            self.inv_diag[j] = inv;
            let l = [b[1][0] * inv, b[2][0] * inv, b[3][0] * inv];
            self.ab[cj] = piv;
            self.ab[cj + 1..cj + 4].copy_from_slice(&l);
            for k in 1..4 {
                self.ab[cj + step * k] = b[0][k];
            }
            for i in 1..4 {
                for k in 1..4 {
                    b[i][k] -= l[i - 1] * b[0][k];
                }
            }
            let cn = cj + ld;
            if j + 4 < n {
                let mut next = [[0.0; 4]; 4];
                for i in 0..3 {
                    next[i][..3].copy_from_slice(&b[i + 1][1..]);
                    next[i][3] = self.ab[cn + step * 3 + i];
                }
                for k in 0..4 {
                    next[3][k] = self.ab[cn + step * k + 3];
                }
                b = next;
            } else {
                for i in 0..3 {
                    for k in 0..3 {
                        self.ab[cn + step * k + i] = b[i + 1][k + 1];
                    }
                }
            }
        }
        true
    }

    fn factor_with_pivoting(&mut self) -> Result<(), FemError> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let mut ju = 0usize;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            let mut p = 0;
            let mut amax = self.ab[self.idx(j, j)].abs();
            for i in 1..=km {
                let v = self.ab[self.idx(j + i, j)].abs();
                if v > amax {
                    amax = v;
                    p = i;
                }
            }
            self.pivots[j] = j + p;
            if amax == 0.0 || !amax.is_finite() {
                return Err(FemError::LinearAlgebra(format!(
                    "banded LU: pivot {j} of {n} is {amax} (singular or non-finite matrix)"
                )));
            }
            ju = ju.max((j + ku + p).min(n - 1));
            if p != 0 {
                for c in j..=ju {
                    let (a, b) = (self.idx(j, c), self.idx(j + p, c));
                    self.ab.swap(a, b);
                }
            }
            let inv = 1.0 / self.ab[self.idx(j, j)];
            for i in 1..=km {
                let k = self.idx(j + i, j);
                self.ab[k] *= inv;
            }
            for c in (j + 1)..=ju {
                let t = self.ab[self.idx(j, c)];
                if t != 0.0 {
                    for i in 1..=km {
                        let l = self.ab[self.idx(j + i, j)];
                        let k = self.idx(j + i, c);
                        self.ab[k] -= l * t;
                    }
                }
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Solve `A x = b` in place with the current factorization.
    ///
    /// # Panics
    /// If [`BandedLu::factor`] has not succeeded since the last load.
    #[track_caller]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert!(self.factored, "BandedLu::solve_in_place before factor");
        assert_eq!(b.len(), self.n);
        let n = self.n;
        let kv = self.kl + self.ku;
        if self.hermite_unpivoted() {
            self.substitute_hermite([b]);
            return;
        }
        if !self.pivoted {
            let (kl, ku, ld) = (self.kl, self.ku, self.ld);
            for j in 0..n {
                let bj = b[j];
                if kl == 3 && j + 3 < n {
                    let cj = j * ld + kv;
                    let l: &[f64; 3] = self.ab[cj + 1..cj + 4].try_into().expect("L column");
                    let x: &mut [f64; 3] = (&mut b[j + 1..j + 4]).try_into().expect("window");
                    x[0] -= l[0] * bj;
                    x[1] -= l[1] * bj;
                    x[2] -= l[2] * bj;
                    continue;
                }
                if bj != 0.0 {
                    let cj = j * ld + kv;
                    let km = kl.min(n - 1 - j);
                    let l = &self.ab[cj + 1..cj + 1 + km];
                    for (x, li) in b[j + 1..j + 1 + km].iter_mut().zip(l) {
                        *x -= li * bj;
                    }
                }
            }
            for j in (0..n).rev() {
                let cj = j * ld + kv;
                let bj = b[j] * self.inv_diag[j];
                b[j] = bj;
                if ku == 3 && j >= 3 {
                    let u: &[f64; 3] = self.ab[cj - 3..cj].try_into().expect("U column");
                    let x: &mut [f64; 3] = (&mut b[j - 3..j]).try_into().expect("window");
                    x[0] -= u[0] * bj;
                    x[1] -= u[1] * bj;
                    x[2] -= u[2] * bj;
                    continue;
                }
                let lo = j.saturating_sub(ku);
                let u = &self.ab[cj - (j - lo)..cj];
                for (x, ui) in b[lo..j].iter_mut().zip(u) {
                    *x -= ui * bj;
                }
            }
            return;
        }
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                b.swap(j, p);
            }
            let bj = b[j];
            if bj != 0.0 {
                let km = self.kl.min(n - 1 - j);
                for i in 1..=km {
                    b[j + i] -= self.ab[self.idx(j + i, j)] * bj;
                }
            }
        }
        for j in (0..n).rev() {
            b[j] /= self.ab[self.idx(j, j)];
            let bj = b[j];
            let lo = j.saturating_sub(kv);
            let (upper, _) = b.split_at_mut(j);
            for (i, x) in upper.iter_mut().enumerate().skip(lo) {
                *x -= self.ab[self.idx(i, j)] * bj;
            }
        }
    }

    /// Solve `A x = b` and `A y = c` in place with the current factorization: the same
    /// operations as two calls of [`BandedLu::solve_in_place`], interleaved so that the two
    /// substitutions' dependency chains overlap and `L`, `U` are read once.
    ///
    /// # Panics
    /// If [`BandedLu::factor`] has not succeeded since the last load.
    #[track_caller]
    pub fn solve2_in_place(&self, b: &mut [f64], c: &mut [f64]) {
        assert!(self.factored, "BandedLu::solve2_in_place before factor");
        assert!(b.len() == self.n && c.len() == self.n);
        if self.hermite_unpivoted() {
            self.substitute_hermite([b, c]);
        } else {
            self.solve_in_place(b);
            self.solve_in_place(c);
        }
    }

    /// True when the factors have the Hermite band (three sub- and super-diagonals, no row
    /// interchanges), the case [`BandedLu::substitute_hermite`] handles.
    fn hermite_unpivoted(&self) -> bool {
        !self.pivoted && self.kl == 3 && self.ku == 3 && self.n >= 4
    }

    /// Forward and back substitution with unpivoted Hermite-band factors for `R` right-hand
    /// sides. The three entries below (forward) or above (backward) the current one are carried
    /// in registers, so the dependency chain from one unknown to the next is one multiply and
    /// one subtraction, not a round trip through memory. Every entry receives the same
    /// updates in the same order as in the column-oriented loops of
    /// [`BandedLu::solve_in_place`], so the results are identical.
    fn substitute_hermite<const R: usize>(&self, rhs: [&mut [f64]; R]) {
        let (n, ld) = (self.n, self.ld);
        let kv = self.kl + self.ku;
        let mut rhs = rhs;
        // Forward, unit lower triangle: `cur` = x_j (final), `p1`, `p2` = x_{j+1}, x_{j+2}
        // (partially updated); x_{j+3} is first updated by column j.
        let mut cur = [0.0; R];
        let mut p1 = [0.0; R];
        let mut p2 = [0.0; R];
        for r in 0..R {
            (cur[r], p1[r], p2[r]) = (rhs[r][0], rhs[r][1], rhs[r][2]);
        }
        for j in 0..n - 3 {
            let cj = j * ld + kv;
            let l: &[f64; 3] = self.ab[cj + 1..cj + 4].try_into().expect("L column");
            for r in 0..R {
                let x = cur[r];
                rhs[r][j] = x;
                let p3 = rhs[r][j + 3] - l[2] * x;
                cur[r] = p1[r] - l[0] * x;
                p1[r] = p2[r] - l[1] * x;
                p2[r] = p3;
            }
        }
        for r in 0..R {
            (rhs[r][n - 3], rhs[r][n - 2], rhs[r][n - 1]) = (cur[r], p1[r], p2[r]);
        }
        for j in n - 3..n {
            let cj = j * ld + kv;
            let l = &self.ab[cj + 1..cj + n - j];
            for b in rhs.iter_mut() {
                let bj = b[j];
                if bj != 0.0 {
                    for (x, li) in b[j + 1..].iter_mut().zip(l) {
                        *x -= li * bj;
                    }
                }
            }
        }
        // Backward, U with the reciprocal diagonal `inv_diag`: `cur` = x_j (before scaling),
        // `p1`, `p2` = x_{j−1}, x_{j−2}; x_{j−3} is first updated by column j.
        for r in 0..R {
            (cur[r], p1[r], p2[r]) = (rhs[r][n - 1], rhs[r][n - 2], rhs[r][n - 3]);
        }
        for j in (3..n).rev() {
            let cj = j * ld + kv;
            let d = self.inv_diag[j];
            let u: &[f64; 3] = self.ab[cj - 3..cj].try_into().expect("U column");
            for r in 0..R {
                let x = cur[r] * d;
                rhs[r][j] = x;
                let p3 = rhs[r][j - 3] - u[0] * x;
                cur[r] = p1[r] - u[2] * x;
                p1[r] = p2[r] - u[1] * x;
                p2[r] = p3;
            }
        }
        for r in 0..R {
            (rhs[r][2], rhs[r][1], rhs[r][0]) = (cur[r], p1[r], p2[r]);
        }
        for j in (0..3).rev() {
            let cj = j * ld + kv;
            let u = &self.ab[cj - j..cj];
            for b in rhs.iter_mut() {
                let bj = b[j] * self.inv_diag[j];
                b[j] = bj;
                for (x, ui) in b[..j].iter_mut().zip(u) {
                    *x -= ui * bj;
                }
            }
        }
    }

    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// True when the last factorization needed row interchanges.
    pub fn is_pivoted(&self) -> bool {
        self.pivoted
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_banded(n: usize, kl: usize, ku: usize, seed: u64, diag: f64) -> Banded {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut a = Banded::zeros(n, kl, ku);
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                let v: f64 = rng.random_range(-1.0..1.0);
                a.add(i, j, v + if i == j { diag } else { 0.0 });
            }
        }
        a
    }

    // Reference: residual of the solve, ‖A x − b‖ ≤ c·n·ε·‖A‖‖x‖ (backward stability of LU
    // with partial pivoting). With a zero-mean diagonal the pivoting is exercised.
    #[test]
    fn lu_solves_random_band_systems() {
        let cases = [(1, 0.0, 37), (2, 0.1, 37), (3, 5.0, 37), (4, 8.0, 37)];
        // The Hermite kernels' smallest sizes (register loops over one to three columns).
        let small = [(5, 8.0, 4), (6, 8.0, 5), (7, 8.0, 6), (8, 0.0, 5)];
        for (seed, diag, n) in cases.into_iter().chain(small) {
            let (kl, ku) = (3, 3);
            let a = random_banded(n, kl, ku, seed, diag);
            let mut lu = BandedLu::new(n, kl, ku);
            lu.load(&[(1.0, &a)]);
            lu.factor().unwrap();
            if diag > 7.0 {
                // Diagonally dominant (|a_ii| > Σ|a_ij|): elimination needs no pivoting.
                assert!(!lu.is_pivoted(), "seed {seed}");
            }
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let mut r = vec![0.0; n];
            a.mul_vec(&x, &mut r);
            let xnorm = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (ri, bi) in r.iter().zip(&b) {
                assert!((ri - bi).abs() < 1e3 * f64::EPSILON * xnorm * (n as f64));
            }
        }
    }

    // Reference: the fused kernels promise the same operations as the plain ones, so the
    // results must be identical bit for bit (two single solves; three single products).
    #[test]
    fn fused_kernels_equal_plain_ones() {
        for n in [4, 5, 7, 37] {
            let a = random_banded(n, 3, 3, 11 + n as u64, 8.0);
            let mut lu = BandedLu::new(n, 3, 3);
            lu.load(&[(1.0, &a)]);
            lu.factor().unwrap();
            assert!(!lu.is_pivoted());
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
            let c: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).cos()).collect();
            let (mut b1, mut c1) = (b.clone(), c.clone());
            lu.solve_in_place(&mut b1);
            lu.solve_in_place(&mut c1);
            let (mut b2, mut c2) = (b.clone(), c.clone());
            lu.solve2_in_place(&mut b2, &mut c2);
            assert_eq!((b1, c1), (b2, c2), "n = {n}");
            let (a2, a3) = (
                random_banded(n, 3, 3, 100 + n as u64, 0.0),
                random_banded(n, 3, 3, 200 + n as u64, 0.0),
            );
            let mut plain = vec![vec![0.0; n]; 3];
            for (m, y) in [&a, &a2, &a3].into_iter().zip(plain.iter_mut()) {
                m.mul_vec(&b, y);
            }
            let (mut y1, mut y2, mut y3) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            Banded::mul_vecs([&a, &a2, &a3], [&b, &b, &b], [&mut y1, &mut y2, &mut y3]);
            assert_eq!(plain, vec![y1, y2, y3], "n = {n}");
        }
    }

    /// The LU workspace of the `n × n` tridiagonal matrix with the given `(i, j, value)`
    /// entries, loaded and not yet factored.
    fn loaded_tridiagonal(n: usize, entries: &[(usize, usize, f64)]) -> BandedLu {
        let mut a = Banded::zeros(n, 1, 1);
        for &(i, j, v) in entries {
            a.add(i, j, v);
        }
        let mut lu = BandedLu::new(n, 1, 1);
        lu.load(&[(1.0, &a)]);
        lu
    }

    // Reference: a zero leading pivot forces the pivoting path (permutation of the identity
    // solved exactly).
    #[test]
    fn zero_pivot_uses_partial_pivoting() {
        let mut lu = loaded_tridiagonal(3, &[(0, 1, 1.0), (1, 0, 1.0), (2, 2, 2.0)]);
        lu.factor().unwrap();
        assert!(lu.is_pivoted());
        let mut b = vec![3.0, 5.0, 4.0];
        lu.solve_in_place(&mut b);
        assert_eq!(b, vec![5.0, 3.0, 2.0]);
    }

    // Reference: a singular matrix (zero column) must be reported, not divided by.
    #[test]
    fn singular_is_an_error() {
        let mut lu = loaded_tridiagonal(4, &[(0, 0, 1.0), (1, 1, 1.0), (3, 3, 1.0)]);
        assert!(matches!(lu.factor(), Err(FemError::LinearAlgebra(_))));
    }
}
