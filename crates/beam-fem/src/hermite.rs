//! Hermite-cubic shape functions of a beam element.
//!
//! On an element of length $h$ with local coordinate $\xi = (x - x_e)/h \in [0, 1]$ and element
//! DOFs $(w_1, w_1', w_2, w_2')$,
//!
//! $$N_1 = 1 - 3\xi^2 + 2\xi^3,\quad N_2 = h(\xi - 2\xi^2 + \xi^3),\quad
//!   N_3 = 3\xi^2 - 2\xi^3,\quad N_4 = h(\xi^3 - \xi^2).$$
//!
//! They interpolate $w$ and $w'$ at both nodes, so the global interpolant is $C^1$: the
//! conforming element for the fourth-order beam operator.

/// Values $N_k(\xi)$ for an element of length `h`.
pub fn values(xi: f64, h: f64) -> [f64; 4] {
    let xi2 = xi * xi;
    let xi3 = xi2 * xi;
    [
        1.0 - 3.0 * xi2 + 2.0 * xi3,
        h * (xi - 2.0 * xi2 + xi3),
        3.0 * xi2 - 2.0 * xi3,
        h * (xi3 - xi2),
    ]
}

/// First derivatives $\mathrm{d}N_k/\mathrm{d}x$ (chain rule $\mathrm{d}\xi/\mathrm{d}x = 1/h$).
pub fn slopes(xi: f64, h: f64) -> [f64; 4] {
    let xi2 = xi * xi;
    [
        (6.0 * xi2 - 6.0 * xi) / h,
        1.0 - 4.0 * xi + 3.0 * xi2,
        (6.0 * xi - 6.0 * xi2) / h,
        3.0 * xi2 - 2.0 * xi,
    ]
}

/// Second derivatives $\mathrm{d}^2N_k/\mathrm{d}x^2$ (curvatures).
pub fn curvatures(xi: f64, h: f64) -> [f64; 4] {
    [
        (12.0 * xi - 6.0) / (h * h),
        (6.0 * xi - 4.0) / h,
        (6.0 - 12.0 * xi) / (h * h),
        (6.0 * xi - 2.0) / h,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the defining interpolation property N_k(node) / N_k'(node) = Kronecker delta.
    #[test]
    fn interpolation_property() {
        let h = 0.37;
        let v0 = values(0.0, h);
        let v1 = values(1.0, h);
        let s0 = slopes(0.0, h);
        let s1 = slopes(1.0, h);
        let expect = |a: [f64; 4], b: [f64; 4]| {
            for k in 0..4 {
                assert!((a[k] - b[k]).abs() < 1e-15, "{a:?} vs {b:?}");
            }
        };
        expect(v0, [1.0, 0.0, 0.0, 0.0]);
        expect(s0, [0.0, 1.0, 0.0, 0.0]);
        expect(v1, [0.0, 0.0, 1.0, 0.0]);
        expect(s1, [0.0, 0.0, 0.0, 1.0]);
    }

    // Reference: central finite differences of the closed-form polynomials (error O(δ²) ~ 1e-10).
    #[test]
    fn derivatives_match_finite_differences() {
        let h = 0.8;
        let d = 1e-5;
        for &xi in &[0.1, 0.45, 0.9] {
            let vp = values(xi + d, h);
            let vm = values(xi - d, h);
            let sp = slopes(xi + d, h);
            let sm = slopes(xi - d, h);
            let s = slopes(xi, h);
            let c = curvatures(xi, h);
            for k in 0..4 {
                let fd1 = (vp[k] - vm[k]) / (2.0 * d * h);
                let fd2 = (sp[k] - sm[k]) / (2.0 * d * h);
                assert!((fd1 - s[k]).abs() < 1e-8);
                assert!((fd2 - c[k]).abs() < 1e-7);
            }
        }
    }
}
