//! Diagonal state scaling (balancing) of a plant before the Riccati solves.
//!
//! A similarity `x = T x̃`, `T = diag(t)`, leaves every transfer function — hence the
//! closed loop of any controller, which only sees `y` and `u` — unchanged, but a lightly
//! damped plant in a badly scaled realization can have entries spread over many decades,
//! which the Riccati equations inherit. Osborne's iteration equalizes, for each state `i`,
//! the 1-norms of column `i` of `[A; C]` and row `i` of `[A, B]` (off-diagonal parts),
//! with powers of two so that the scaling itself is exact in floating point.
#![allow(non_snake_case)]

use lti::StateSpace;

/// Balanced realization `(T⁻¹AT, T⁻¹B, CT, D)` and the scaling vector `t`.
pub fn balance_states(sys: &StateSpace) -> (StateSpace, Vec<f64>) {
    let n = sys.nstates();
    let (mut A, mut B, mut C) = (sys.a.clone(), sys.b.clone(), sys.c.clone());
    let mut t = vec![1.0f64; n];
    for _sweep in 0..40 {
        let mut changed = false;
        for i in 0..n {
            let col: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| A[(k, i)].abs())
                .sum::<f64>()
                + (0..C.nrows()).map(|k| C[(k, i)].abs()).sum::<f64>();
            let row: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| A[(i, k)].abs())
                .sum::<f64>()
                + (0..B.ncols()).map(|k| B[(i, k)].abs()).sum::<f64>();
            if col == 0.0 || row == 0.0 {
                continue;
            }
            // f = 2^round(log2 √(row/col)): column i scaled by f, row i by 1/f.
            let f = 2f64.powi(((row / col).sqrt().log2()).round() as i32);
            if f == 1.0 {
                continue;
            }
            // accept only if it reduces the total (Osborne's 0.95 rule prevents cycling)
            if col * f + row / f >= 0.95 * (col + row) {
                continue;
            }
            changed = true;
            t[i] *= f;
            for k in 0..n {
                A[(k, i)] *= f;
                A[(i, k)] /= f;
            }
            for k in 0..C.nrows() {
                C[(k, i)] *= f;
            }
            for k in 0..B.ncols() {
                B[(i, k)] /= f;
            }
        }
        if !changed {
            break;
        }
    }
    match StateSpace::new(A, B, C, sys.d.clone(), sys.sample_time) {
        Ok(out) => (out, t),
        // powers of two cannot produce NaN, but could overflow for absurd data: keep the input
        Err(_) => (sys.clone(), vec![1.0; n]),
    }
}
