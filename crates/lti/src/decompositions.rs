//! The dense decompositions of the workspace, compiled once.
//!
//! faer's decompositions are generic over the scalar, and a release build does not share
//! generic instantiations between crates: every crate that called `a.svd()` on a `Mat<f64>`
//! compiled its own copy of faer's SVD (and of the Schur, QZ, LU … code under it). These
//! functions take concrete `f64` or [`c64`] matrices, so the generic code is instantiated here,
//! in `lti`, and `hinf`, `sysid` and `beam-fem` call the compiled symbol (BENCHMARKS.md,
//! "Clean build of the main job (issue 17)", has the IR lines and build time saved).
//!
//! Each function is exactly the faer call of the same name with the same arguments (faer's
//! global parallelism, default parameters), so results are bit-identical to calling faer
//! directly ([`lu_solve_checked`] is [`lu`] then [`lu_solve`] with a pivot test between). `#[inline(never)]` keeps them from being inlined into a caller, which would bring
//! the instantiation back into the calling crate.
//!
//! | decomposition | real `f64` | complex [`c64`] |
//! |---|---|---|
//! | $PA = LU$ (partial pivoting) and its solves $A^{-1}B$, $A^{-H}B$ | [`lu`], [`lu_solve`], [`lu_solve_checked`] (with a pivot test) | [`lu_c64`], [`lu_solve_c64`], [`lu_solve_adjoint_c64`] |
//! | Cholesky $A = LL^\top$ | [`llt`] | |
//! | QR $A = QR$ and the thin $Q$ | | [`qr_c64`], [`thin_q_c64`] |
//! | eigen $AU = U\Lambda$, eigenvalues | [`eigen`], [`eigenvalues`] | |
//! | symmetric eigen $A = U\Lambda U^\top$, eigenvalues (ascending) | [`self_adjoint_eigen`], [`self_adjoint_eigenvalues`] | |
//! | SVD $A = U\Sigma V^H$, singular values (descending) | [`svd`], [`singular_values`] | [`svd_c64`], [`singular_values_c64`] |
//! | triangular solves $L^{-1}B$, $U^{-1}B$ in place | [`solve_lower_triangular_in_place`], [`solve_upper_triangular_in_place`] | |

use faer::linalg::solvers::{
    Eigen, EvdError, Llt, LltError, PartialPivLu, Qr, SelfAdjointEigen, Solve, Svd, SvdError,
};
use faer::{c64, Mat, MatMut, MatRef, Par, Side};

/// LU factorization with partial (row) pivoting, $PA = LU$.
#[inline(never)]
pub fn lu(a: MatRef<'_, f64>) -> PartialPivLu<f64> {
    a.partial_piv_lu()
}

/// $A^{-1}B$ from the factorization of [`lu`] (no singularity check: see faer's
/// `PartialPivLu`).
#[inline(never)]
pub fn lu_solve(lu: &PartialPivLu<f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    lu.solve(b)
}

/// $A^{-1}B$ by [`lu`] and [`lu_solve`], or `None` when `A` is numerically singular (a pivot
/// $|u_{ii}| \le 10^{-14} \max_j |u_{jj}|$, or a NaN pivot) or the result is not finite.
/// An empty `A` gives the empty `0 × k` solution.
pub fn lu_solve_checked(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Option<Mat<f64>> {
    if a.nrows() == 0 {
        return Some(Mat::zeros(0, b.ncols()));
    }
    let lu = lu(a);
    let u = lu.U();
    let (mut umax, mut umin) = (0.0f64, f64::INFINITY);
    for i in 0..u.nrows() {
        let v = u[(i, i)].abs();
        umax = umax.max(v);
        umin = umin.min(v);
    }
    if umin.is_nan() || umin <= 1e-14 * umax {
        return None;
    }
    let x = lu_solve(&lu, b);
    x.is_all_finite().then_some(x)
}

/// Complex LU factorization with partial (row) pivoting, $PA = LU$.
#[inline(never)]
pub fn lu_c64(a: MatRef<'_, c64>) -> PartialPivLu<c64> {
    a.partial_piv_lu()
}

/// $A^{-1}B$ from the factorization of [`lu_c64`].
#[inline(never)]
pub fn lu_solve_c64(lu: &PartialPivLu<c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    lu.solve(b)
}

/// $A^{-H}B$ from the factorization of [`lu_c64`].
#[inline(never)]
pub fn lu_solve_adjoint_c64(lu: &PartialPivLu<c64>, b: MatRef<'_, c64>) -> Mat<c64> {
    lu.solve_adjoint(b)
}

/// Cholesky factorization $A = LL^\top$ of the `side` triangle; an error when `a` is not
/// numerically positive definite.
#[inline(never)]
pub fn llt(a: MatRef<'_, f64>, side: Side) -> Result<Llt<f64>, LltError> {
    a.llt(side)
}

/// Complex Householder QR, $A = QR$.
#[inline(never)]
pub fn qr_c64(a: MatRef<'_, c64>) -> Qr<c64> {
    a.qr()
}

/// The thin (economy) $Q$ of a QR factorization from [`qr_c64`].
#[inline(never)]
pub fn thin_q_c64(qr: &Qr<c64>) -> Mat<c64> {
    qr.compute_thin_Q()
}

/// Eigendecomposition of a general real square matrix, $AU = U\Lambda$ (complex $U$,
/// $\Lambda$).
#[inline(never)]
pub fn eigen(a: MatRef<'_, f64>) -> Result<Eigen<f64>, EvdError> {
    a.eigen()
}

/// Eigenvalues of a general real square matrix (faer's order).
#[inline(never)]
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<c64>, EvdError> {
    a.eigenvalues()
}

/// Eigendecomposition $A = U\Lambda U^\top$ of a symmetric matrix read from its `side`
/// triangle; eigenvalues ascending.
#[inline(never)]
pub fn self_adjoint_eigen(
    a: MatRef<'_, f64>,
    side: Side,
) -> Result<SelfAdjointEigen<f64>, EvdError> {
    a.self_adjoint_eigen(side)
}

/// Eigenvalues of a symmetric matrix read from its `side` triangle, ascending.
#[inline(never)]
pub fn self_adjoint_eigenvalues(a: MatRef<'_, f64>, side: Side) -> Result<Vec<f64>, EvdError> {
    a.self_adjoint_eigenvalues(side)
}

/// Full SVD $A = U\Sigma V^\top$, singular values descending.
#[inline(never)]
pub fn svd(a: MatRef<'_, f64>) -> Result<Svd<f64>, SvdError> {
    a.svd()
}

/// Singular values of a real matrix, descending.
#[inline(never)]
pub fn singular_values(a: MatRef<'_, f64>) -> Result<Vec<f64>, SvdError> {
    a.singular_values()
}

/// Full complex SVD $A = U\Sigma V^H$, singular values descending.
#[inline(never)]
pub fn svd_c64(a: MatRef<'_, c64>) -> Result<Svd<c64>, SvdError> {
    a.svd()
}

/// Singular values of a complex matrix, descending.
#[inline(never)]
pub fn singular_values_c64(a: MatRef<'_, c64>) -> Result<Vec<f64>, SvdError> {
    a.singular_values()
}

/// $B \leftarrow L^{-1}B$ for a lower-triangular `l` (its strict upper part is not read).
#[inline(never)]
pub fn solve_lower_triangular_in_place(l: MatRef<'_, f64>, b: MatMut<'_, f64>, par: Par) {
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, b, par);
}

/// $B \leftarrow U^{-1}B$ for an upper-triangular `u` (its strict lower part is not read).
#[inline(never)]
pub fn solve_upper_triangular_in_place(u: MatRef<'_, f64>, b: MatMut<'_, f64>, par: Par) {
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(u, b, par);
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
