//! Element matrices of the Hermite-cubic beam element, by 7-point Gauss quadrature.
//!
//! All integrands are polynomials of degree ≤ 6, so the 7-point rule (exact to degree 13)
//! reproduces the closed-form matrices to round-off:
//!
//! $$M_e = m\int_e N N^\top,\quad K_e = D\int_e N'' N''^\top,\quad
//!   G_e = \int_e N' N'^\top,\quad A_e = \int_e N N'^\top.$$

use crate::hermite;
use crate::quadrature::{GAUSS7_POINTS, GAUSS7_WEIGHTS};

/// A 4×4 element matrix, indexed `[row][col]` over the element DOFs `(w₁, w₁', w₂, w₂')`.
pub type ElementMatrix = [[f64; 4]; 4];

/// Shape functions tabulated at the 7 Gauss points of an element of length `h` (the same for
/// every element of a uniform mesh: computed once, used in every time step).
#[derive(Debug, Clone)]
pub struct GaussTable {
    /// Quadrature weights including the Jacobian h/2.
    pub weights: [f64; 7],
    /// $N_k$ at each point.
    pub values: [[f64; 4]; 7],
    /// $N_k'$ at each point.
    pub slopes: [[f64; 4]; 7],
    /// $N_k''$ at each point.
    pub curvatures: [[f64; 4]; 7],
}

impl GaussTable {
    pub fn new(h: f64) -> Self {
        let mut t = GaussTable {
            weights: [0.0; 7],
            values: [[0.0; 4]; 7],
            slopes: [[0.0; 4]; 7],
            curvatures: [[0.0; 4]; 7],
        };
        for g in 0..7 {
            let xi = 0.5 * (GAUSS7_POINTS[g] + 1.0);
            t.weights[g] = 0.5 * h * GAUSS7_WEIGHTS[g];
            t.values[g] = hermite::values(xi, h);
            t.slopes[g] = hermite::slopes(xi, h);
            t.curvatures[g] = hermite::curvatures(xi, h);
        }
        t
    }

    fn integrate(&self, f: impl Fn(usize, usize, usize) -> f64) -> ElementMatrix {
        let mut e = [[0.0; 4]; 4];
        for (g, &wg) in self.weights.iter().enumerate() {
            for (i, row) in e.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v += wg * f(g, i, j);
                }
            }
        }
        e
    }

    /// Consistent mass $m\int N N^\top$.
    pub fn mass(&self, m: f64) -> ElementMatrix {
        self.integrate(|g, i, j| m * self.values[g][i] * self.values[g][j])
    }

    /// Bending stiffness $D\int N'' N''^\top$.
    pub fn bending(&self, d: f64) -> ElementMatrix {
        self.integrate(|g, i, j| d * self.curvatures[g][i] * self.curvatures[g][j])
    }

    /// Geometric matrix $\int N' N'^\top$.
    pub fn geometric(&self) -> ElementMatrix {
        self.integrate(|g, i, j| self.slopes[g][i] * self.slopes[g][j])
    }

    /// Aerodynamic slope matrix $\int N N'^\top$ (not symmetric).
    pub fn aero_slope(&self) -> ElementMatrix {
        self.integrate(|g, i, j| self.values[g][i] * self.slopes[g][j])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: closed-form Hermite element matrices (e.g. Przemieniecki, "Theory of Matrix
    // Structural Analysis", 1968): K = D/h³ [12 6h −12 6h; …], M = m h/420 [156 22h 54 −13h; …],
    // G = 1/(30h) [36 3h −36 3h; …].
    #[test]
    fn closed_form_matrices() {
        let h = 0.3;
        let t = GaussTable::new(h);
        let k = t.bending(2.0);
        let m = t.mass(3.0);
        let g = t.geometric();
        let kref = [
            12.0,
            6.0 * h,
            -12.0,
            6.0 * h,
            4.0 * h * h,
            -6.0 * h,
            2.0 * h * h,
        ];
        let kv = [
            k[0][0], k[0][1], k[0][2], k[0][3], k[1][1], k[1][2], k[1][3],
        ];
        for (a, b) in kv.iter().zip(kref) {
            assert!((a - 2.0 / h.powi(3) * b).abs() < 1e-12 * a.abs().max(1.0));
        }
        let mref = [
            156.0,
            22.0 * h,
            54.0,
            -13.0 * h,
            4.0 * h * h,
            13.0 * h,
            -3.0 * h * h,
        ];
        let mv = [
            m[0][0], m[0][1], m[0][2], m[0][3], m[1][1], m[1][2], m[1][3],
        ];
        for (a, b) in mv.iter().zip(mref) {
            assert!((a - 3.0 * h / 420.0 * b).abs() < 1e-14);
        }
        let gref = [36.0, 3.0 * h, -36.0, 3.0 * h, 4.0 * h * h, -3.0 * h, -h * h];
        let gv = [
            g[0][0], g[0][1], g[0][2], g[0][3], g[1][1], g[1][2], g[1][3],
        ];
        for (a, b) in gv.iter().zip(gref) {
            assert!((a - b / (30.0 * h)).abs() < 1e-13);
        }
    }

    // Reference: A + Aᵀ = ∫ (N N')ᵀ + N' Nᵀ = [N Nᵀ] at the element ends (integration by parts).
    #[test]
    fn aero_matrix_by_parts() {
        let t = GaussTable::new(0.7);
        let a = t.aero_slope();
        let mut boundary = [[0.0; 4]; 4];
        boundary[0][0] = -1.0;
        boundary[2][2] = 1.0;
        for i in 0..4 {
            for j in 0..4 {
                assert!((a[i][j] + a[j][i] - boundary[i][j]).abs() < 1e-14);
            }
        }
    }
}
