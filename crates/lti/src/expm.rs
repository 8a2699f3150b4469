//! Matrix exponential by scaling and squaring with the degree-13 Padé approximant.
//!
//! $$e^{A} = \big(r_{13}(A / 2^{s})\big)^{2^{s}},\qquad
//!   r_{13}(X) = (V - U)^{-1}(V + U),$$
//! where `U` (odd) and `V` (even) collect the Padé coefficients `b₀…b₁₃` and
//! `s = max(0, ⌈log₂(‖A‖₁ / θ₁₃)⌉)`, `θ₁₃ = 5.371920351148152`, is the scaling for which the
//! backward error of `r₁₃` is below the unit roundoff (Higham, "The scaling and squaring
//! method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26, 2005).

use crate::dense::{check_finite, norm1, solve};
use crate::LtiError;
use faer::{Mat, MatRef};

/// Padé(13,13) coefficients `b₀ … b₁₃` (Higham 2005, Table 2.3 / eq. 2.9).
const B: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `θ₁₃`: largest ‖A‖₁ for which `r₁₃` is accurate to unit roundoff without scaling.
const THETA_13: f64 = 5.371920351148152;

/// Matrix exponential `e^A` of a real square matrix.
///
/// Errors: `A` not square or not finite; the Padé denominator `V − U` singular (cannot happen
/// for finite `A` after scaling, but it is checked rather than assumed).
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::Dimension {
            what: "A (expm argument)".into(),
            rows: n,
            cols: a.ncols(),
            expected: "square".into(),
        });
    }
    check_finite("A (expm argument)", a)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let nrm = norm1(a);
    let s = if nrm > THETA_13 {
        (nrm / THETA_13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let x = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let id = Mat::<f64>::identity(n, n);
    let x2 = &x * &x;
    let x4 = &x2 * &x2;
    let x6 = &x4 * &x2;
    let lin = |c6: f64, c4: f64, c2: f64, c0: f64| -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
            c6 * x6[(i, j)] + c4 * x4[(i, j)] + c2 * x2[(i, j)] + c0 * id[(i, j)]
        })
    };
    let u_inner = &x6 * lin(B[13], B[11], B[9], 0.0) + lin(B[7], B[5], B[3], B[1]);
    let u = &x * u_inner;
    let v = &x6 * lin(B[12], B[10], B[8], 0.0) + lin(B[6], B[4], B[2], B[0]);
    let p = &v + &u;
    let q = &v - &u;
    let mut r = solve(
        q.as_ref(),
        p.as_ref(),
        "Padé denominator V − U",
        "the scaled matrix exponential approximant cannot be formed",
    )?;
    for _ in 0..s {
        r = &r * &r;
    }
    check_finite("expm result (overflow)", r.as_ref())?;
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: rotation generator, e^{[[0, −θ],[θ, 0]]} = [[cos θ, −sin θ],[sin θ, cos θ]]
    // exactly; θ = 10 forces 2 squarings. Tolerance: a few ulps amplified by the squarings.
    #[test]
    fn rotation_generator() {
        let th = 10.0;
        let a = faer::mat![[0.0, -th], [th, 0.0]];
        let e = expm(a.as_ref()).unwrap();
        let want = faer::mat![[th.cos(), -th.sin()], [th.sin(), th.cos()]];
        assert!((&e - &want).norm_max() < 1e-13, "{:?}", e);
    }

    // Reference: Jordan block, e^{[[λ, 1],[0, λ]] t} = e^{λt} [[1, t],[0, 1]] (analytic).
    #[test]
    fn jordan_block() {
        let (l, t) = (-3.0, 2.5);
        let a = faer::mat![[l * t, t], [0.0, l * t]];
        let e = expm(a.as_ref()).unwrap();
        let g = (l * t).exp();
        let want = faer::mat![[g, g * t], [0.0, g]];
        assert!((&e - &want).norm_max() < 1e-13 * g * t, "{:?}", e);
    }

    #[test]
    fn rejects_nonfinite_and_nonsquare() {
        let a = faer::mat![[0.0, f64::NAN], [0.0, 0.0]];
        assert!(matches!(expm(a.as_ref()), Err(LtiError::NonFinite { .. })));
        let b = Mat::<f64>::zeros(2, 3);
        assert!(matches!(expm(b.as_ref()), Err(LtiError::Dimension { .. })));
    }
}
