//! Real polynomials with coefficients in descending powers, `p(s) = c₀ sⁿ + c₁ sⁿ⁻¹ + … + cₙ`
//! (the order in which the paper writes transfer functions in s or q).

use crate::dense::eigenvalues;
use crate::LtiError;
use faer::Mat;
use num_complex::Complex64 as C64;

/// Drop exact leading zeros (keeps at least one coefficient).
pub(crate) fn trim(p: &[f64]) -> Vec<f64> {
    let first = p
        .iter()
        .position(|&c| c != 0.0)
        .unwrap_or(p.len().saturating_sub(1));
    if p.is_empty() {
        vec![0.0]
    } else {
        p[first..].to_vec()
    }
}

/// Drop leading coefficients below `rel · max|cᵢ|`: for polynomials formed by subtraction,
/// whose leading terms cancel up to rounding.
pub(crate) fn trim_rel(p: &[f64], rel: f64) -> Vec<f64> {
    let scale = p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let first = p
        .iter()
        .position(|&c| c.abs() > rel * scale)
        .unwrap_or(p.len().saturating_sub(1));
    if p.is_empty() {
        vec![0.0]
    } else {
        p[first..].to_vec()
    }
}

/// Degree of a trimmed polynomial (the zero polynomial has degree 0 here; callers check it).
pub(crate) fn degree(p: &[f64]) -> usize {
    p.len().saturating_sub(1)
}

pub(crate) fn is_zero(p: &[f64]) -> bool {
    p.iter().all(|&c| c == 0.0)
}

/// Horner evaluation at a complex point.
pub(crate) fn eval(p: &[f64], z: C64) -> C64 {
    p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * z + c)
}

/// Monic polynomial with the given roots (complex roots must come in conjugate pairs;
/// the imaginary parts of the coefficients, pure rounding then, are dropped).
pub(crate) fn from_roots(roots: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// Roots as the eigenvalues of the companion matrix (leading zeros are trimmed first).
pub(crate) fn roots(p: &[f64]) -> Result<Vec<C64>, LtiError> {
    let p = trim(p);
    let n = degree(&p);
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut comp = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        comp[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        comp[(i, i - 1)] = 1.0;
    }
    eigenvalues(comp.as_ref(), "polynomial roots (companion eigenvalues)")
}

/// Sum of two polynomials (aligned at the constant term).
pub(crate) fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (k, &x) in a.iter().rev().enumerate() {
        out[n - 1 - k] += x;
    }
    for (k, &y) in b.iter().rev().enumerate() {
        out[n - 1 - k] += y;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: (s − 1)(s − 2)(s² + 1) = s⁴ − 3s³ + 3s² − 3s + 2 (expanded by hand).
    #[test]
    fn roots_and_from_roots() {
        let r = [
            C64::new(1.0, 0.0),
            C64::new(2.0, 0.0),
            C64::new(0.0, 1.0),
            C64::new(0.0, -1.0),
        ];
        let p = from_roots(&r);
        assert_eq!(p, vec![1.0, -3.0, 3.0, -3.0, 2.0]);
        let mut back = roots(&p).unwrap();
        back.sort_by(|a, b| (a.re, a.im).partial_cmp(&(b.re, b.im)).unwrap());
        assert!((back[0] - C64::new(0.0, -1.0)).norm() < 1e-12);
        assert!((back[3] - C64::new(2.0, 0.0)).norm() < 1e-12);
        assert_eq!(add(&[1.0, 2.0], &[1.0, 0.0, 1.0]), vec![1.0, 1.0, 3.0]);
    }
}
