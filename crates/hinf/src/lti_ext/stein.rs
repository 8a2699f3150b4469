//! Stein equation by Smith doubling, used by the doubling DARE's Newton steps.
#![allow(non_snake_case)]

use crate::linalg::tr;
use crate::HinfError;
use faer::Mat;

/// Solution of the Stein equation `X = A X Aᵀ + Q` for Schur-stable `A` by Smith's
/// doubling `X ← X + A_k X A_kᵀ`, `A_k ← A_k²`.
pub fn stein(A: &Mat<f64>, Q: &Mat<f64>) -> Result<Mat<f64>, HinfError> {
    let mut X = Q.clone();
    let mut Ak = A.clone();
    for _ in 0..80 {
        let inc = &Ak * &X * tr(Ak.as_ref());
        X = &X + &inc;
        Ak = &Ak * &Ak;
        let (ni, nx) = (inc.norm_l2(), X.norm_l2().max(f64::MIN_POSITIVE));
        if !ni.is_finite() {
            break;
        }
        if ni <= 1e-16 * nx {
            return Ok(crate::linalg::sym(&X));
        }
    }
    Err(HinfError::LyapunovFailure)
}
