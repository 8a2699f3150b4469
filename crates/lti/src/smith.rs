//! The Stein equation $M^\top E M - E + F = 0$ by Smith's squared series
//! $E = \sum_{j \ge 0} (M^\top)^j F M^j$, summed in doubling blocks: with $M_0 = M$,
//! $E \leftarrow E + M_k^\top E M_k$, $M_{k+1} = M_k^2$, step $k$ adds the terms
//! $2^k \dots 2^{k+1} - 1$. It converges exactly when $\rho(M) < 1$ and needs only matrix
//! products (no Schur form, unlike [`crate::dlyap`]), which on the small dense closed loops
//! of the H∞ γ iteration is several times cheaper.
#![allow(non_snake_case)]

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef};

/// The solution `E` of `MᵀEM − E + F = 0` by Smith's squared series (module docs), to a
/// relative change `‖ΔE‖_F² ≤ 10⁻³² ‖E‖_F²`. `None` when it does not converge within 60
/// squarings (`ρ(M) ≥ 1` or too close to 1) or overflows.
pub fn stein_smith(m: MatRef<'_, f64>, f: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = m.nrows();
    let mut M = m.to_owned();
    let mut E = f.to_owned();
    // the products of each step go to buffers allocated once (the squarings are the inner
    // loop of the γ iteration's Newton steps, and an allocation per product was a third of
    // their time); each is the same `matmul` on the same column-major operands as the
    // operator form `Mᵀ.to_owned() * E * M`, so the bits are those of that form
    let (mut Mt, mut MtE, mut dE, mut M2) = (
        Mat::<f64>::zeros(n, n),
        Mat::<f64>::zeros(n, n),
        Mat::<f64>::zeros(n, n),
        Mat::<f64>::zeros(n, n),
    );
    let par = faer::get_global_parallelism();
    for _ in 0..60 {
        Mt.copy_from(M.transpose());
        matmul(&mut MtE, Accum::Replace, &Mt, &E, 1.0, par);
        matmul(&mut dE, Accum::Replace, &MtE, &M, 1.0, par);
        let (d, e) = (squared_frobenius(&dE), squared_frobenius(&E));
        E += &dE;
        if !(d.is_finite() && e.is_finite()) {
            return None;
        }
        if d <= 1e-32 * e {
            return Some(E);
        }
        matmul(&mut M2, Accum::Replace, &M, &M, 1.0, par);
        std::mem::swap(&mut M, &mut M2);
    }
    None
}

/// `Σ m_ij²`, without overflow protection: entries beyond 1e154 give ∞, which every
/// caller treats as a failure (faer's overflow-safe `norm_l2`, a scaled sum, cost 18 % of
/// the warm-started DARE Newton iteration).
pub(crate) fn squared_frobenius(m: &Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| m.col_as_slice(j).iter().map(|x| x * x).sum::<f64>())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (analytic): for scalar M = m, F = f the series sums to f/(1 − m²); m = 0.9,
    // f = 1 gives 1/0.19. Tolerance: the stop rule leaves a relative tail ≤ 1e-16 and the
    // ~6 squarings round at a few ε. Beyond ρ(M) = 1 the series diverges: None.
    #[test]
    fn scalar_geometric_series() {
        let e = stein_smith(faer::mat![[0.9]].as_ref(), faer::mat![[1.0]].as_ref()).unwrap();
        assert!(
            (e[(0, 0)] - 1.0 / 0.19).abs() < 16.0 * f64::EPSILON / 0.19,
            "{e:?}"
        );
        assert!(stein_smith(faer::mat![[1.0]].as_ref(), faer::mat![[1.0]].as_ref()).is_none());
        assert!(stein_smith(faer::mat![[1.1]].as_ref(), faer::mat![[1.0]].as_ref()).is_none());
    }

    // Reference (independent method): lti's Bartels–Stewart `dlyap` solves
    // `A X Aᵀ − X + Q = 0`; with A = Mᵀ it is this equation. Tolerance: both are backward
    // stable on this well-conditioned 3×3 case (ρ(M) ≈ 0.6): 1e-13 relative.
    #[test]
    fn agrees_with_bartels_stewart() {
        let m = faer::mat![[0.5, 0.2, 0.0], [-0.1, 0.4, 0.3], [0.0, -0.2, 0.3]];
        let f = faer::mat![[2.0, 0.5, 0.1], [0.5, 1.0, 0.0], [0.1, 0.0, 3.0]];
        let e = stein_smith(m.as_ref(), f.as_ref()).unwrap();
        let bs = crate::dlyap(m.transpose(), f.as_ref()).unwrap();
        let rel = (&e - &bs).norm_l2() / bs.norm_l2();
        assert!(rel < 1e-13, "{rel:e}");
    }
}
