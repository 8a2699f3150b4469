//! Gauss–Legendre quadrature.
//!
//! The paper (§IV) integrates every nonlinear term with 7-point Gauss per element; the rule is
//! exact for polynomials of degree ≤ 13, so it also integrates the (polynomial) Hermite element
//! matrices and load vectors exactly.

/// Abscissae of the 7-point Gauss–Legendre rule on [−1, 1].
pub const GAUSS7_POINTS: [f64; 7] = [
    -0.949_107_912_342_758_5,
    -0.741_531_185_599_394_4,
    -0.405_845_151_377_397_2,
    0.0,
    0.405_845_151_377_397_2,
    0.741_531_185_599_394_4,
    0.949_107_912_342_758_5,
];

/// Weights of the 7-point Gauss–Legendre rule on [−1, 1] (they sum to 2).
pub const GAUSS7_WEIGHTS: [f64; 7] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
    0.381_830_050_505_118_9,
    0.279_705_391_489_276_7,
    0.129_484_966_168_869_7,
];

/// Points and weights of the 7-point rule mapped to `[a, b]`.
pub fn gauss7_on(a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    GAUSS7_POINTS
        .iter()
        .zip(GAUSS7_WEIGHTS.iter())
        .map(move |(&x, &w)| (mid + half * x, half * w))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: ∫_a^b x^k dx = (b^{k+1} − a^{k+1})/(k+1) exactly for k ≤ 13.
    #[test]
    fn exact_to_degree_13() {
        let (a, b) = (0.3_f64, 1.7_f64);
        for k in 0..=13 {
            let q: f64 = gauss7_on(a, b).map(|(x, w)| w * x.powi(k)).sum();
            let exact = (b.powi(k + 1) - a.powi(k + 1)) / f64::from(k + 1);
            assert!((q - exact).abs() <= 1e-14 * exact.abs().max(1.0), "k = {k}");
        }
    }
}
