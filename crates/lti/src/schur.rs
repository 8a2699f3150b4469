//! Complex (generalized) Schur forms with eigenvalue reordering.
//!
//! The generalized Schur (QZ) form of a pencil `A − λB` is
//! $$A = Q S Z^H,\qquad B = Q T Z^H,$$
//! with `Q`, `Z` unitary and `S`, `T` upper triangular; the generalized eigenvalues are
//! `λᵢ = Sᵢᵢ / Tᵢᵢ` (infinite when `Tᵢᵢ = 0`). faer 0.24 provides the complex QZ iteration but
//! no reordering, so adjacent 1×1 blocks are swapped here with one pair of Givens-like unitary
//! rotations: for the trailing eigenvalue `(s₂₂, t₂₂)` the 2×2 matrix `t₂₂ S − s₂₂ T` is upper
//! triangular with a zero (2,2) entry, its null vector `x` is the eigenvector of `λ₂`, and a
//! rotation with first column `x` (on the right) followed by one that maps the common image
//! direction of `S x`, `T x` to `e₁` (on the left) exchanges the two eigenvalues.
//!
//! The leading columns of `Z` after moving a selected set of eigenvalues to the top span the
//! corresponding deflating subspace — the object every Riccati solver here needs.
//! A standard complex Schur form `A = U R Uᴴ` is obtained from the QZ form of `(A, I)`.

use crate::decompositions::PAR;
use crate::LtiError;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::gevd::{gen_hessenberg, qz_cplx, ComputeEigenvectors, GeneralizedSchurParams};
use faer::prelude::*;
use faer::{Auto, Mat};
use num_complex::Complex64 as C64;

/// A complex generalized Schur decomposition `A = Q S Zᴴ`, `B = Q T Zᴴ`.
pub(crate) struct Qz {
    pub s: Mat<C64>,
    pub t: Mat<C64>,
    pub q: Mat<C64>,
    pub z: Mat<C64>,
}

impl Qz {
    /// Generalized eigenvalue pairs `(αᵢ, βᵢ) = (Sᵢᵢ, Tᵢᵢ)`.
    pub fn pairs(&self) -> Vec<(C64, C64)> {
        (0..self.s.nrows())
            .map(|i| (self.s[(i, i)], self.t[(i, i)]))
            .collect()
    }
}

/// Complex QZ decomposition of the pencil `(a, b)`.
pub(crate) fn qz(a: MatRef<'_, C64>, b: MatRef<'_, C64>) -> Result<Qz, LtiError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Qz {
            s: Mat::zeros(0, 0),
            t: Mat::zeros(0, 0),
            q: Mat::zeros(0, 0),
            z: Mat::zeros(0, 0),
        });
    }
    if !(a.is_all_finite() && b.is_all_finite()) {
        return Err(LtiError::Decomposition {
            what: "QZ decomposition",
            detail: "the pencil has non-finite entries".into(),
        });
    }
    // Triangularize B first (B = Q0 R), the precondition of the Hessenberg–triangular reduction.
    let qr = crate::decompositions::qr_c64(b.as_ref());
    let q0 = crate::decompositions::q_factor_c64(&qr);
    let mut t = qr.R().to_owned();
    for j in 0..n {
        for i in j + 1..n {
            t[(i, j)] = C64::new(0.0, 0.0);
        }
    }
    let mut s = q0.adjoint() * a;
    let mut q = q0;
    let mut z = Mat::<C64>::identity(n, n);

    let hess_params: gen_hessenberg::GeneralizedHessenbergParams = Auto::<C64>::auto();
    let mut schur_params: GeneralizedSchurParams = Auto::<C64>::auto();
    // faer's blocked (multishift + aggressive early deflation) complex QZ is dramatically
    // slower than the unblocked double-shift sweep at the sizes used here (2n ≤ 120: a
    // 80×80 pencil took ~2 s blocked); use the unblocked path up to a few hundred.
    schur_params.blocking_threshold = schur_params.blocking_threshold.max(400);
    let req = StackReq::any_of(&[
        gen_hessenberg::generalized_hessenberg_scratch::<C64>(n, hess_params),
        qz_cplx::hessenberg_to_qz_scratch::<C64>(n, PAR, schur_params),
    ]);
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    gen_hessenberg::generalized_hessenberg(
        s.as_mut(),
        t.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        PAR,
        stack,
        hess_params,
    );
    let mut alpha = Col::<C64>::zeros(n);
    let mut beta = Col::<C64>::zeros(n);
    qz_cplx::hessenberg_to_qz(
        s.as_mut(),
        t.as_mut(),
        Some(q.as_mut()),
        Some(z.as_mut()),
        alpha.as_mut(),
        beta.as_mut(),
        ComputeEigenvectors::Yes,
        PAR,
        schur_params,
        stack,
    );
    for j in 0..n {
        for i in j + 1..n {
            s[(i, j)] = C64::new(0.0, 0.0);
            t[(i, j)] = C64::new(0.0, 0.0);
        }
    }
    if !(s.is_all_finite() && t.is_all_finite() && q.is_all_finite() && z.is_all_finite()) {
        return Err(LtiError::Decomposition {
            what: "QZ decomposition",
            detail: "the QZ iteration produced non-finite values (no convergence)".into(),
        });
    }
    Ok(Qz { s, t, q, z })
}

/// Unitary 2×2 matrix `[[u₀, −ū₁], [u₁, ū₀]]` with first column `u/‖u‖`.
fn rotation_with_first_column(u0: C64, u1: C64) -> Option<[C64; 4]> {
    let nrm = (u0.norm_sqr() + u1.norm_sqr()).sqrt();
    if !(nrm > 0.0) || !nrm.is_finite() {
        return None;
    }
    let (a, b) = (u0 / nrm, u1 / nrm);
    Some([a, -b.conj(), b, a.conj()])
}

/// Apply `M ← M G` to columns `k, k+1` (rows `0..rows`), `G = [[g00, g01], [g10, g11]]`.
fn rot_cols(m: &mut Mat<C64>, k: usize, rows: usize, g: &[C64; 4]) {
    for i in 0..rows {
        let x = m[(i, k)];
        let y = m[(i, k + 1)];
        m[(i, k)] = x * g[0] + y * g[2];
        m[(i, k + 1)] = x * g[1] + y * g[3];
    }
}

/// Apply `M ← Gᴴ M` to rows `k, k+1` (columns `from..`).
fn rot_rows_adj(m: &mut Mat<C64>, k: usize, from: usize, g: &[C64; 4]) {
    for j in from..m.ncols() {
        let x = m[(k, j)];
        let y = m[(k + 1, j)];
        m[(k, j)] = g[0].conj() * x + g[2].conj() * y;
        m[(k + 1, j)] = g[1].conj() * x + g[3].conj() * y;
    }
}

/// Swap the adjacent eigenvalues at positions `k`, `k+1` of a complex QZ form.
fn swap_adjacent(f: &mut Qz, k: usize) {
    let n = f.s.nrows();
    let (s11, s12, s22) = (f.s[(k, k)], f.s[(k, k + 1)], f.s[(k + 1, k + 1)]);
    let (t11, t12, t22) = (f.t[(k, k)], f.t[(k, k + 1)], f.t[(k + 1, k + 1)]);
    // Null vector of t22·S − s22·T (2×2, upper triangular, zero (2,2) entry).
    let m11 = t22 * s11 - s22 * t11;
    let m12 = t22 * s12 - s22 * t12;
    let Some(gz) = rotation_with_first_column(-m12, m11) else {
        return; // equal eigenvalues: nothing to swap
    };
    rot_cols(&mut f.s, k, k + 2, &gz);
    rot_cols(&mut f.t, k, k + 2, &gz);
    rot_cols(&mut f.z, k, n, &gz);
    // S x and T x are parallel; use the larger for the direction (better conditioned).
    let (sx0, sx1) = (f.s[(k, k)], f.s[(k + 1, k)]);
    let (tx0, tx1) = (f.t[(k, k)], f.t[(k + 1, k)]);
    let (u0, u1) = if sx0.norm_sqr() + sx1.norm_sqr() >= tx0.norm_sqr() + tx1.norm_sqr() {
        (sx0, sx1)
    } else {
        (tx0, tx1)
    };
    if let Some(gq) = rotation_with_first_column(u0, u1) {
        rot_rows_adj(&mut f.s, k, k, &gq);
        rot_rows_adj(&mut f.t, k, k, &gq);
        rot_cols(&mut f.q, k, n, &gq);
    }
    f.s[(k + 1, k)] = C64::new(0.0, 0.0);
    f.t[(k + 1, k)] = C64::new(0.0, 0.0);
}

/// Reorder a QZ form so the eigenvalues with `select[i] == true` come first (stable order
/// otherwise). Returns the number of selected eigenvalues.
pub(crate) fn reorder(f: &mut Qz, select: &[bool]) -> usize {
    let n = f.s.nrows();
    let mut sel = select.to_vec();
    let mut placed = 0;
    for i in 0..n {
        if sel[i] {
            // bubble eigenvalue i up to position `placed`
            let mut k = i;
            while k > placed {
                swap_adjacent(f, k - 1);
                sel.swap(k - 1, k);
                k -= 1;
            }
            placed += 1;
        }
    }
    placed
}

/// Complex Schur form `A = U R Uᴴ` (R upper triangular, U unitary).
pub(crate) struct Schur {
    pub r: Mat<C64>,
    pub u: Mat<C64>,
}

/// Complex Schur decomposition of a real square matrix, from the QZ form of `(A, I)`:
/// `Qᴴ Z = T` is unitary and upper triangular, hence diagonal, so `Zᴴ A Z = T⁻¹ S` is
/// upper triangular and `U = Z`.
pub(crate) fn schur(a: MatRef<'_, f64>) -> Result<Schur, LtiError> {
    let n = a.nrows();
    let ac = crate::dense::to_complex(a);
    let f = qz(ac.as_ref(), Mat::<C64>::identity(n, n).as_ref())?;
    let u = f.z;
    let mut r = u.adjoint() * &ac * &u;
    for j in 0..n {
        for i in j + 1..n {
            r[(i, j)] = C64::new(0.0, 0.0);
        }
    }
    Ok(Schur { r, u })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn rand_c(n: usize, rng: &mut ChaCha8Rng) -> Mat<C64> {
        Mat::from_fn(n, n, |_, _| {
            C64::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
        })
    }

    // Reference: the defining identities A = Q S Zᴴ, B = Q T Zᴴ (backward error of a few
    // ulps times n, independent of the eigenvalue ordering) and the selection invariant.
    #[test]
    fn reordered_qz_reconstructs_the_pencil() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 12;
        let a = rand_c(n, &mut rng);
        let b = rand_c(n, &mut rng);
        let mut f = qz(a.as_ref(), b.as_ref()).unwrap();
        let sel: Vec<bool> = f
            .pairs()
            .iter()
            .map(|(al, be)| al.norm() < be.norm())
            .collect();
        let k = reorder(&mut f, &sel);
        for (i, (al, be)) in f.pairs().iter().enumerate() {
            assert_eq!(
                al.norm() < be.norm(),
                i < k,
                "selected eigenvalues must lead"
            );
        }
        let ra = &f.q * &f.s * f.z.adjoint() - &a;
        let rb = &f.q * &f.t * f.z.adjoint() - &b;
        let tol = 1e3 * f64::EPSILON * n as f64;
        assert!(ra.norm_l2() / a.norm_l2() < tol, "{}", ra.norm_l2());
        assert!(rb.norm_l2() / b.norm_l2() < tol, "{}", rb.norm_l2());
        let orth = f.z.adjoint() * &f.z - Mat::<C64>::identity(n, n);
        assert!(orth.norm_l2() < tol);
    }

    // Reference: A = U R Uᴴ identity, R upper triangular with the eigenvalues of A.
    #[test]
    fn complex_schur_of_a_real_matrix() {
        let n = 9;
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 0.5 } else { 0.0 }
        });
        let s = schur(a.as_ref()).unwrap();
        let rec = &s.u * &s.r * s.u.adjoint();
        let err = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| (rec[(i, j)] - a[(i, j)]).norm())
            .fold(0.0, f64::max);
        assert!(err < 1e3 * f64::EPSILON * a.norm_l2(), "{err}");
    }
}
