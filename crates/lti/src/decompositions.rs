//! The dense decompositions of the workspace, compiled once.
//!
//! faer's decompositions are generic over the scalar, and a release build does not share
//! generic instantiations between crates: every crate that called `a.svd()` on a `Mat<f64>`
//! compiled its own copy of faer's SVD (and of the Schur, QZ, LU … code under it). These
//! functions take concrete `f64` or [`c64`] matrices, so the generic code is instantiated here,
//! in `lti`, and `hinf`, `sysid` and `beam-fem` call the compiled symbol (BENCHMARKS.md,
//! "Clean build of the main job (issue 17)", has the IR lines and build time saved).
//!
//! Every function here runs faer's kernel with [`PAR`] (`Par::Seq`), not with faer's *global*
//! parallelism: faer's high-level API (`a.svd()`, `a.qr()`, `lu.solve(b)`, …) reads
//! `faer::get_global_parallelism()` on every call, and its blocked algorithms then split the
//! work differently, so a library result depended on whether the calling program had called
//! `faer::set_global_parallelism` (measured with faer 0.24.4: the QR's `R` and the SVD's `U` of
//! an 84 × 84 matrix, and at 300 × 300 the singular values and eigenvalues, differ in the last
//! bits between `Par::Seq` and `Par::rayon(2)`; the balanced truncation of the linearized FEM
//! and an `hinfsyn` design changed with it, `sweep-cli/tests/global_parallelism.rs`). The
//! bodies are faer 0.24's own `new` of the same decomposition (same kernels, default
//! parameters, same post-processing) with the parallelism fixed, so the results are those of
//! faer's API under `Par::Seq`, which `aeroctl` always set. The returned types mirror faer's
//! accessors (`U()`, `S()`, `V()`, `L()`, `R()`) so callers read them as before.
//! [`lu_solve_checked`] is [`lu`] then [`lu_solve`] with a pivot test between.
//! `#[inline(never)]` keeps the concrete functions from being inlined into a caller, which would
//! bring the instantiation back into the calling crate.
//!
//! Products `&a * &b` read the global setting too, but their bits do not depend on it, so they
//! stay operators: faer 0.24 splits a matrix product only over tiles of the output (each
//! entry's inner sum is formed by one thread, in the sequential order), and a matrix–vector
//! product splits its inner dimension only from 256 × 256 = 65 536 matrix entries up, far above
//! the state dimensions here (84 for the FEM models). `lti/tests/global_parallelism.rs` checks
//! both, and every function below, under `Par::rayon(2)` against `Par::Seq`.
//!
//! | decomposition | real `f64` | complex [`c64`] |
//! |---|---|---|
//! | $PA = LU$ (partial pivoting) and its solves $A^{-1}B$, $A^{-H}B$ | [`lu`], [`lu_solve`], [`lu_solve_checked`] (with a pivot test) | [`lu_c64`], [`lu_solve_c64`], [`lu_solve_adjoint_c64`] |
//! | Cholesky $A = LL^\top$ | [`llt`] | |
//! | QR $A = QR$, its $Q$ and thin $Q$ | [`qr`], [`q_factor`] | [`qr_c64`], [`q_factor_c64`], [`thin_q_c64`] |
//! | eigen $AU = U\Lambda$, eigenvalues | [`eigen`], [`eigenvalues`] | |
//! | symmetric eigen $A = U\Lambda U^\top$, eigenvalues (ascending) | [`self_adjoint_eigen`], [`self_adjoint_eigenvalues`] | |
//! | SVD $A = U\Sigma V^H$ (full, thin), singular values (descending) | [`svd`], [`thin_svd`], [`singular_values`] | [`svd_c64`], [`singular_values_c64`] |
//! | triangular solves $L^{-1}B$, $U^{-1}B$ in place | [`solve_lower_triangular_in_place`], [`solve_upper_triangular_in_place`] | |

use faer::diag::{Diag, DiagRef};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
pub use faer::linalg::solvers::{EvdError, LltError, SvdError};
use faer::linalg::svd::{self as fsvd, ComputeSvdVectors};
use faer::linalg::{cholesky, householder, lu as flu, qr as fqr};
use faer::perm::{Perm, PermRef};
use faer::traits::ComplexField;
use faer::{c64, Conj, Mat, MatMut, MatRef, Par, Side};

/// The parallelism of every dense faer kernel the workspace's libraries run: sequential, on
/// the calling thread. The workspace parallelizes whole jobs (sweep points, concurrent
/// simulations) instead, and a fixed choice keeps library results independent of the global
/// setting (`faer::set_global_parallelism`) of whatever program links them.
pub const PAR: Par = Par::Seq;

/// $PA = LU$ with partial (row) pivoting: unit lower `L`, upper `U`, row permutation `P`.
#[derive(Clone, Debug)]
pub struct Lu<T> {
    l: Mat<T>,
    u: Mat<T>,
    p: Perm<usize>,
}

#[allow(non_snake_case)]
impl<T> Lu<T> {
    /// The unit lower-triangular factor.
    pub fn L(&self) -> MatRef<'_, T> {
        self.l.as_ref()
    }
    /// The upper-triangular factor.
    pub fn U(&self) -> MatRef<'_, T> {
        self.u.as_ref()
    }
    /// The row permutation.
    pub fn P(&self) -> PermRef<'_, usize> {
        self.p.as_ref()
    }
}

/// Householder QR $A = QR$ (the Householder basis and block coefficients of $Q$, and $R$).
#[derive(Clone, Debug)]
pub struct Qr<T> {
    basis: Mat<T>,
    coeff: Mat<T>,
    r: Mat<T>,
}

#[allow(non_snake_case)]
impl<T> Qr<T> {
    /// The factor $R$ (`nrows × ncols`, upper trapezoidal).
    pub fn R(&self) -> MatRef<'_, T> {
        self.r.as_ref()
    }
}

/// SVD $A = U\Sigma V^H$, singular values descending.
#[derive(Clone, Debug)]
pub struct Svd<T> {
    u: Mat<T>,
    s: Diag<T>,
    v: Mat<T>,
}

#[allow(non_snake_case)]
impl<T> Svd<T> {
    /// The left singular vectors.
    pub fn U(&self) -> MatRef<'_, T> {
        self.u.as_ref()
    }
    /// The singular values (descending, real and nonnegative).
    pub fn S(&self) -> DiagRef<'_, T> {
        self.s.as_ref()
    }
    /// The right singular vectors.
    pub fn V(&self) -> MatRef<'_, T> {
        self.v.as_ref()
    }
}

/// Eigendecomposition $AU = U\Lambda$: `U` the eigenvectors, `S` the eigenvalues $\Lambda$.
#[derive(Clone, Debug)]
pub struct Eigen<T> {
    u: Mat<T>,
    s: Diag<T>,
}

#[allow(non_snake_case)]
impl<T> Eigen<T> {
    /// The eigenvectors (columns).
    pub fn U(&self) -> MatRef<'_, T> {
        self.u.as_ref()
    }
    /// The eigenvalues.
    pub fn S(&self) -> DiagRef<'_, T> {
        self.s.as_ref()
    }
}

/// Cholesky factor `L` of $A = LL^\top$ (its strict upper part zero).
#[derive(Clone, Debug)]
pub struct Llt<T> {
    l: Mat<T>,
}

#[allow(non_snake_case)]
impl<T> Llt<T> {
    /// The lower-triangular factor.
    pub fn L(&self) -> MatRef<'_, T> {
        self.l.as_ref()
    }
}

/// faer's in-place $PA = LU$ of a copy of `a` (with [`PAR`]): the packed factor (unit `L`
/// strictly below the diagonal, `U` on and above) and the forward and backward row
/// permutations. [`lu_generic`] splits it; [`lu_solve_checked`] solves from it directly.
fn packed_lu<T: ComplexField>(a: MatRef<'_, T>) -> (Mat<T>, Vec<usize>, Vec<usize>) {
    let mut lu = a.to_owned();
    let (m, n) = lu.shape();
    let (mut fwd, mut bwd) = (vec![0usize; m], vec![0usize; m]);
    let req = flu::partial_pivoting::factor::lu_in_place_scratch::<usize, T>(
        m,
        n,
        PAR,
        Default::default(),
    );
    flu::partial_pivoting::factor::lu_in_place(
        lu.as_mut(),
        &mut fwd,
        &mut bwd,
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    );
    (lu, fwd, bwd)
}

/// Generic $PA = LU$ (faer's `PartialPivLu::new` with [`PAR`]); the crate's generic callers
/// use it directly, the others through [`lu`] and [`lu_c64`].
pub(crate) fn lu_generic<T: ComplexField>(a: MatRef<'_, T>) -> Lu<T> {
    let (lu, fwd, bwd) = packed_lu(a);
    let (m, n) = lu.shape();
    // faer's split: L is m × min(m, n) unit lower, U min(m, n) × n upper
    let size = m.min(n);
    let l = Mat::from_fn(m, size, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Greater => lu[(i, j)].clone(),
        std::cmp::Ordering::Equal => T::one_impl(),
        std::cmp::Ordering::Less => T::zero_impl(),
    });
    let u = Mat::from_fn(size, n, |i, j| {
        if i <= j {
            lu[(i, j)].clone()
        } else {
            T::zero_impl()
        }
    });
    let p = Perm::new_checked(fwd.into_boxed_slice(), bwd.into_boxed_slice(), m);
    Lu { l, u, p }
}

/// $A^{-1}B$ (`conj` = `Conj::No`) or $A^{-H}B$ (`Conj::Yes` with `adjoint`) from [`lu_generic`].
pub(crate) fn lu_solve_generic<T: ComplexField>(
    lu: &Lu<T>,
    b: MatRef<'_, T>,
    adjoint: bool,
) -> Mat<T> {
    let n = lu.l.nrows();
    assert!(lu.l.ncols() == n && b.nrows() == n, "LU solve: shapes");
    let mut x = b.to_owned();
    let k = x.ncols();
    if adjoint {
        let req =
            flu::partial_pivoting::solve::solve_transpose_in_place_scratch::<usize, T>(n, k, PAR);
        flu::partial_pivoting::solve::solve_transpose_in_place_with_conj(
            lu.L(),
            lu.U(),
            lu.P(),
            Conj::Yes,
            x.as_mut(),
            PAR,
            MemStack::new(&mut MemBuffer::new(req)),
        );
    } else {
        let req = flu::partial_pivoting::solve::solve_in_place_scratch::<usize, T>(n, k, PAR);
        flu::partial_pivoting::solve::solve_in_place_with_conj(
            lu.L(),
            lu.U(),
            lu.P(),
            Conj::No,
            x.as_mut(),
            PAR,
            MemStack::new(&mut MemBuffer::new(req)),
        );
    }
    x
}

/// LU factorization with partial (row) pivoting, $PA = LU$.
#[inline(never)]
pub fn lu(a: MatRef<'_, f64>) -> Lu<f64> {
    lu_generic(a)
}

/// $A^{-1}B$ from the factorization of [`lu`] (no singularity check: see [`lu_solve_checked`]).
#[inline(never)]
pub fn lu_solve(lu: &Lu<f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    lu_solve_generic(lu, b, false)
}

/// $A^{-1}B$ by [`lu`] and [`lu_solve`], or `None` when `A` is numerically singular (a pivot
/// $|u_{ii}| \le 10^{-14} \max_j |u_{jj}|$, or a NaN pivot) or the result is not finite.
/// An empty `A` gives the empty `0 × k` solution.
pub fn lu_solve_checked(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Option<Mat<f64>> {
    if a.nrows() == 0 {
        return Some(Mat::zeros(0, b.ncols()));
    }
    // the factor packed as faer leaves it (unit L strictly below the diagonal, U on and
    // above), solved from there: the same factorization and triangular solves as
    // [`lu`] + [`lu_solve`], without copying L and U apart (the γ iteration's Newton steps
    // call this once per step on small systems, where the copies cost as much as the solve)
    let n = a.nrows();
    assert!(a.ncols() == n && b.nrows() == n, "LU solve: shapes");
    let (lu, fwd, bwd) = packed_lu(a);
    let (mut umax, mut umin) = (0.0f64, f64::INFINITY);
    for i in 0..n {
        let v = lu[(i, i)].abs();
        umax = umax.max(v);
        umin = umin.min(v);
    }
    if umin.is_nan() || umin <= 1e-14 * umax {
        return None;
    }
    let p = Perm::new_checked(fwd.into_boxed_slice(), bwd.into_boxed_slice(), n);
    let mut x = b.to_owned();
    let req = flu::partial_pivoting::solve::solve_in_place_scratch::<usize, f64>(n, x.ncols(), PAR);
    flu::partial_pivoting::solve::solve_in_place_with_conj(
        lu.as_ref(),
        lu.as_ref(),
        p.as_ref(),
        Conj::No,
        x.as_mut(),
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
    );
    x.is_all_finite().then_some(x)
}

/// Complex LU factorization with partial (row) pivoting, $PA = LU$.
#[inline(never)]
pub fn lu_c64(a: MatRef<'_, c64>) -> Lu<c64> {
    lu_generic(a)
}

/// $A^{-1}B$ from the factorization of [`lu_c64`].
#[inline(never)]
pub fn lu_solve_c64(lu: &Lu<c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    lu_solve_generic(lu, b, false)
}

/// $A^{-H}B$ from the factorization of [`lu_c64`].
#[inline(never)]
pub fn lu_solve_adjoint_c64(lu: &Lu<c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    lu_solve_generic(lu, b, true)
}

/// Cholesky factorization $A = LL^\top$ of the `side` triangle; an error when `a` is not
/// numerically positive definite.
#[inline(never)]
pub fn llt(a: MatRef<'_, f64>, side: Side) -> Result<Llt<f64>, LltError> {
    assert!(a.nrows() == a.ncols(), "Cholesky: square matrix");
    let n = a.nrows();
    let src = match side {
        Side::Lower => a,
        Side::Upper => a.transpose(),
    };
    let mut l = Mat::from_fn(n, n, |i, j| if i >= j { src[(i, j)] } else { 0.0 });
    let req = cholesky::llt::factor::cholesky_in_place_scratch::<f64>(n, PAR, Default::default());
    cholesky::llt::factor::cholesky_in_place(
        l.as_mut(),
        Default::default(),
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )?;
    for j in 0..n {
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    Ok(Llt { l })
}

fn qr_generic<T: ComplexField>(a: MatRef<'_, T>) -> Qr<T> {
    let mut qr = a.to_owned();
    let (m, n) = qr.shape();
    let size = m.min(n);
    let block = fqr::no_pivoting::factor::recommended_block_size::<T>(m, n);
    let mut coeff = Mat::zeros(block, size);
    let req =
        fqr::no_pivoting::factor::qr_in_place_scratch::<T>(m, n, block, PAR, Default::default());
    fqr::no_pivoting::factor::qr_in_place(
        qr.as_mut(),
        coeff.as_mut(),
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    );
    // faer's split: the Householder basis below the diagonal (unit diagonal), R on and above
    let basis = Mat::from_fn(m, size, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Greater => qr[(i, j)].clone(),
        std::cmp::Ordering::Equal => T::one_impl(),
        std::cmp::Ordering::Less => T::zero_impl(),
    });
    let r = if m >= n {
        Mat::from_fn(size, n, |i, j| {
            if i <= j {
                qr[(i, j)].clone()
            } else {
                T::zero_impl()
            }
        })
    } else {
        Mat::from_fn(m, n, |i, j| {
            if i <= j {
                qr[(i, j)].clone()
            } else {
                T::zero_impl()
            }
        })
    };
    Qr { basis, coeff, r }
}

/// The first `ncols` columns of $Q$ (`ncols` = `nrows` for the full $Q$).
fn q_generic<T: ComplexField>(qr: &Qr<T>, ncols: usize) -> Mat<T> {
    let m = qr.basis.nrows();
    let mut q = Mat::identity(m, ncols);
    let req = householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<T>(
        m,
        qr.coeff.nrows(),
        ncols,
    );
    householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
        qr.basis.as_ref(),
        qr.coeff.as_ref(),
        Conj::No,
        q.as_mut(),
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
    );
    q
}

/// Householder QR, $A = QR$.
#[inline(never)]
pub fn qr(a: MatRef<'_, f64>) -> Qr<f64> {
    qr_generic(a)
}

/// The full (square, orthogonal) $Q$ of a QR factorization from [`qr`].
#[inline(never)]
pub fn q_factor(qr: &Qr<f64>) -> Mat<f64> {
    q_generic(qr, qr.basis.nrows())
}

/// Complex Householder QR, $A = QR$.
#[inline(never)]
pub fn qr_c64(a: MatRef<'_, c64>) -> Qr<c64> {
    qr_generic(a)
}

/// The full (square, unitary) $Q$ of a QR factorization from [`qr_c64`].
#[inline(never)]
pub fn q_factor_c64(qr: &Qr<c64>) -> Mat<c64> {
    q_generic(qr, qr.basis.nrows())
}

/// The thin (economy) $Q$ of a QR factorization from [`qr_c64`].
#[inline(never)]
pub fn thin_q_c64(qr: &Qr<c64>) -> Mat<c64> {
    q_generic(qr, qr.basis.nrows().min(qr.r.ncols()))
}

/// Real Schur-based eigen-decomposition (faer's `evd_real`); `u` the real right eigenvector
/// columns of faer's packed form, or `None` for the eigenvalues only.
fn evd_real(
    a: MatRef<'_, f64>,
    u: Option<MatMut<'_, f64>>,
) -> Result<(Diag<f64>, Diag<f64>), EvdError> {
    assert!(a.nrows() == a.ncols(), "eigen: square matrix");
    let n = a.nrows();
    let (mut re, mut im) = (Diag::zeros(n), Diag::zeros(n));
    let want = if u.is_some() {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let req = evd::evd_scratch::<f64>(n, ComputeEigenvectors::No, want, PAR, Default::default());
    evd::evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        None,
        u,
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )?;
    Ok((re, im))
}

/// Eigendecomposition of a general real square matrix, $AU = U\Lambda$ (complex $U$,
/// $\Lambda$; a complex pair $a \pm ib$ has the eigenvectors $u \pm iv$ from faer's packed
/// real columns $u, v$).
#[inline(never)]
pub fn eigen(a: MatRef<'_, f64>) -> Result<Eigen<c64>, EvdError> {
    let n = a.nrows();
    let mut ur = Mat::<f64>::zeros(n, n);
    let (re, im) = evd_real(a, Some(ur.as_mut()))?;
    let mut u = Mat::<c64>::zeros(n, n);
    let mut s = Diag::<c64>::zeros(n);
    let mut j = 0;
    while j < n {
        if im[j] == 0.0 {
            s[j] = c64::new(re[j], 0.0);
            for i in 0..n {
                u[(i, j)] = c64::new(ur[(i, j)], 0.0);
            }
            j += 1;
        } else {
            s[j] = c64::new(re[j], im[j]);
            s[j + 1] = c64::new(re[j], -im[j]);
            for i in 0..n {
                u[(i, j)] = c64::new(ur[(i, j)], ur[(i, j + 1)]);
                u[(i, j + 1)] = c64::new(ur[(i, j)], -ur[(i, j + 1)]);
            }
            j += 2;
        }
    }
    Ok(Eigen { u, s })
}

/// Eigenvalues of a general real square matrix (faer's order).
#[inline(never)]
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<c64>, EvdError> {
    let (re, im) = evd_real(a, None)?;
    Ok((0..a.nrows()).map(|i| c64::new(re[i], im[i])).collect())
}

/// Eigendecomposition $A = U\Lambda U^\top$ of a symmetric matrix read from its `side`
/// triangle; eigenvalues ascending.
#[inline(never)]
pub fn self_adjoint_eigen(a: MatRef<'_, f64>, side: Side) -> Result<Eigen<f64>, EvdError> {
    let n = a.nrows();
    let mut u = Mat::zeros(n, n);
    let s = self_adjoint_evd(a, side, Some(u.as_mut()))?;
    Ok(Eigen { u, s })
}

/// Eigenvalues of a symmetric matrix read from its `side` triangle, ascending.
#[inline(never)]
pub fn self_adjoint_eigenvalues(a: MatRef<'_, f64>, side: Side) -> Result<Vec<f64>, EvdError> {
    let s = self_adjoint_evd(a, side, None)?;
    Ok(s.column_vector().iter().copied().collect())
}

fn self_adjoint_evd(
    a: MatRef<'_, f64>,
    side: Side,
    u: Option<MatMut<'_, f64>>,
) -> Result<Diag<f64>, EvdError> {
    assert!(a.nrows() == a.ncols(), "symmetric eigen: square matrix");
    let a = match side {
        Side::Lower => a,
        Side::Upper => a.transpose(),
    };
    let n = a.nrows();
    let want = if u.is_some() {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut s = Diag::zeros(n);
    let req = evd::self_adjoint_evd_scratch::<f64>(n, want, PAR, Default::default());
    evd::self_adjoint_evd(
        a,
        s.as_mut(),
        u,
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )?;
    Ok(s)
}

/// SVD with the `vectors` kind of `U` and `V` (`Full`, `Thin`), or the singular values only
/// (`No`: empty `U`, `V`).
fn svd_generic<T: ComplexField>(
    a: MatRef<'_, T>,
    vectors: ComputeSvdVectors,
) -> Result<Svd<T>, SvdError> {
    let (m, n) = a.shape();
    let size = m.min(n);
    let cols = |full: usize| match vectors {
        ComputeSvdVectors::No => 0,
        ComputeSvdVectors::Thin => size,
        ComputeSvdVectors::Full => full,
    };
    let (rows_u, rows_v) = match vectors {
        ComputeSvdVectors::No => (0, 0),
        _ => (m, n),
    };
    let mut u = Mat::zeros(rows_u, cols(m));
    let mut v = Mat::zeros(rows_v, cols(n));
    let mut s = Diag::zeros(size);
    let req = fsvd::svd_scratch::<T>(m, n, vectors, vectors, PAR, Default::default());
    let (uo, vo) = match vectors {
        ComputeSvdVectors::No => (None, None),
        _ => (Some(u.as_mut()), Some(v.as_mut())),
    };
    fsvd::svd(
        a,
        s.as_mut(),
        uo,
        vo,
        PAR,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )?;
    Ok(Svd { u, s, v })
}

/// Full SVD $A = U\Sigma V^\top$, singular values descending.
#[inline(never)]
pub fn svd(a: MatRef<'_, f64>) -> Result<Svd<f64>, SvdError> {
    svd_generic(a, ComputeSvdVectors::Full)
}

/// Thin SVD ($U$: `m × min(m, n)`, $V$: `n × min(m, n)`), singular values descending.
#[inline(never)]
pub fn thin_svd(a: MatRef<'_, f64>) -> Result<Svd<f64>, SvdError> {
    svd_generic(a, ComputeSvdVectors::Thin)
}

/// Singular values of a real matrix, descending.
#[inline(never)]
pub fn singular_values(a: MatRef<'_, f64>) -> Result<Vec<f64>, SvdError> {
    let s = svd_generic(a, ComputeSvdVectors::No)?.s;
    Ok(s.column_vector().iter().copied().collect())
}

/// Full complex SVD $A = U\Sigma V^H$, singular values descending.
#[inline(never)]
pub fn svd_c64(a: MatRef<'_, c64>) -> Result<Svd<c64>, SvdError> {
    svd_generic(a, ComputeSvdVectors::Full)
}

/// Singular values of a complex matrix, descending.
#[inline(never)]
pub fn singular_values_c64(a: MatRef<'_, c64>) -> Result<Vec<f64>, SvdError> {
    let s = svd_generic(a, ComputeSvdVectors::No)?.s;
    Ok(s.column_vector().iter().map(|x| x.re).collect())
}

/// $B \leftarrow L^{-1}B$ for a lower-triangular `l` (its strict upper part is not read).
#[inline(never)]
pub fn solve_lower_triangular_in_place(l: MatRef<'_, f64>, b: MatMut<'_, f64>) {
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, b, PAR);
}

/// $B \leftarrow U^{-1}B$ for an upper-triangular `u` (its strict lower part is not read).
#[inline(never)]
pub fn solve_upper_triangular_in_place(u: MatRef<'_, f64>, b: MatMut<'_, f64>) {
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(u, b, PAR);
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    // Reference: analytic. The rotation-scaling block [[a, -b], [b, a]] has eigenvalues a ± ib
    // and singular values |a + ib| (twice); the symmetric [[2, 1], [1, 2]] has eigenvalues 1, 3.
    // Backward-stable 2×2 decompositions are exact to a few ε.
    #[test]
    fn small_decompositions_match_their_closed_forms() {
        let tol = 8.0 * f64::EPSILON;
        let r = mat![[3.0, -4.0], [4.0, 3.0]];
        let mut ev = eigenvalues(r.as_ref()).unwrap();
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        assert!((ev[0] - c64::new(3.0, -4.0)).norm() < 5.0 * tol);
        assert!((ev[1] - c64::new(3.0, 4.0)).norm() < 5.0 * tol);
        for s in singular_values(r.as_ref()).unwrap() {
            assert!((s - 5.0).abs() < 5.0 * tol, "{s}");
        }
        let s = mat![[2.0, 1.0], [1.0, 2.0]];
        let l = self_adjoint_eigenvalues(s.as_ref(), Side::Lower).unwrap();
        assert!((l[0] - 1.0).abs() < 3.0 * tol && (l[1] - 3.0).abs() < 3.0 * tol);
        // L = [[√2, 0], [1/√2, √(3/2)]]
        let f = llt(s.as_ref(), Side::Lower).unwrap();
        assert!((f.L()[(1, 1)] - 1.5f64.sqrt()).abs() < 2.0 * tol);
        assert!(llt(mat![[1.0, 2.0], [2.0, 1.0]].as_ref(), Side::Lower).is_err());
    }

    // Reference: the exact solution x = (1, -2, 3) of a diagonally dominant system (real, and
    // the same system times i for the complex and adjoint solves).
    #[test]
    fn lu_solves_recover_an_exact_solution() {
        let a = mat![[4.0, 1.0, 0.0], [1.0, 5.0, 2.0], [0.0, 2.0, 6.0]];
        let x = mat![[1.0], [-2.0], [3.0]];
        let b = &a * &x;
        let got = lu_solve(&lu(a.as_ref()), b.as_ref());
        assert!((&got - &x).norm_max() < 16.0 * f64::EPSILON);
        let ai = Mat::from_fn(3, 3, |i, j| c64::new(0.0, a[(i, j)]));
        let bi = Mat::from_fn(3, 1, |i, _| c64::new(0.0, b[(i, 0)]));
        let xi = Mat::from_fn(3, 1, |i, _| c64::new(x[(i, 0)], 0.0));
        let f = lu_c64(ai.as_ref());
        assert!((&lu_solve_c64(&f, bi.as_ref()) - &xi).norm_max() < 16.0 * f64::EPSILON);
        // (iA)ᴴ = −iA (A symmetric), so (iA)ᴴ y = −ib has the solution y = x.
        let minus_bi = Mat::from_fn(3, 1, |i, _| -bi[(i, 0)]);
        let y = lu_solve_adjoint_c64(&f, minus_bi.as_ref());
        assert!((&y - &xi).norm_max() < 16.0 * f64::EPSILON);
    }
}
