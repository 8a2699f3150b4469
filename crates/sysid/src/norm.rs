//! The Euclidean norm of a vector of any magnitude (used by the Householder reflectors of
//! [`crate::least_squares`] and [`crate::tall_skinny_qr`], and by the fit measures of
//! [`crate::sweep`]).

/// Euclidean norm `‖x‖₂` without overflow or underflow (plain sum of squares in the safe range,
/// rescaled by `max |x_i|` outside it); non-finite input gives a non-finite result.
/// (`f64::hypot` folded over a long vector is exact but ~10× slower.)
pub(crate) fn norm2<I: Iterator<Item = f64> + Clone>(x: I) -> f64 {
    let mut max = 0.0_f64;
    for v in x.clone() {
        if !v.is_finite() {
            return f64::INFINITY;
        }
        max = max.max(v.abs());
    }
    if max == 0.0 {
        return 0.0;
    }
    if (1e-140..1e140).contains(&max) {
        return x.map(|v| v * v).sum::<f64>().sqrt();
    }
    max * x.map(|v| (v / max) * (v / max)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm2_is_safe_at_the_extremes() {
        // Reference: ‖(3, 4)‖ = 5 scaled by powers of ten far outside the squaring range.
        for scale in [1.0, 1e-200, 1e200] {
            let v = [3.0 * scale, 4.0 * scale];
            assert!(
                (norm2(v.iter().copied()) - 5.0 * scale).abs() <= 4.0 * f64::EPSILON * 5.0 * scale
            );
        }
        assert_eq!(norm2([f64::NAN, 1.0].iter().copied()), f64::INFINITY);
    }
}
