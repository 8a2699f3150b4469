//! The smallest vector in the convex hull of a few gradients — the optimality measure of a
//! nonsmooth local minimum (HANSO's stopping test, Lewis & Overton 2013, §6):
//! $$ d = \min \Big\{ \big\|\textstyle\sum_i \lambda_i g_i\big\| :
//!    \lambda \ge 0,\ \textstyle\sum_i \lambda_i = 1 \Big\}. $$
//! When the gradients were taken at points within a small distance of `x`, a small `d`
//! says that `0` is nearly in the Clarke subdifferential there (gradient sampling's
//! certificate, Burke–Lewis–Overton 2005).
//!
//! Solved on the Gram matrix `Q = GᵀG` by pairwise Frank–Wolfe with exact line search
//! (move weight from the worst active gradient to the best one), which converges linearly
//! on a simplex and needs no QP solver for the ≤ 20 gradients used here.

/// `(d, λ)` for the gradients `g` (all of the same length). An empty list gives `(∞, [])`.
pub fn min_norm_in_hull(g: &[Vec<f64>]) -> (f64, Vec<f64>) {
    let m = g.len();
    if m == 0 {
        return (f64::INFINITY, Vec::new());
    }
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let q: Vec<Vec<f64>> = g
        .iter()
        .map(|a| g.iter().map(|b| dot(a, b)).collect())
        .collect();
    // start at the shortest gradient
    let i0 = (0..m)
        .min_by(|&i, &j| q[i][i].total_cmp(&q[j][j]))
        .unwrap_or(0);
    let mut lam = vec![0.0; m];
    lam[i0] = 1.0;
    let scale = (0..m).map(|i| q[i][i]).fold(0.0, f64::max);
    for _ in 0..20 * m + 200 {
        // ∇(½ λᵀQλ) = Qλ
        let grad: Vec<f64> = (0..m).map(|i| dot(&q[i], &lam)).collect();
        let s = (0..m)
            .min_by(|&i, &j| grad[i].total_cmp(&grad[j]))
            .unwrap_or(0);
        let v = (0..m)
            .filter(|&i| lam[i] > 0.0)
            .max_by(|&i, &j| grad[i].total_cmp(&grad[j]))
            .unwrap_or(s);
        let gap = grad[v] - grad[s];
        if gap.is_nan() || gap <= 1e-15 * scale || s == v {
            break;
        }
        let curv = q[s][s] - 2.0 * q[s][v] + q[v][v];
        let step = if curv > 0.0 {
            (gap / curv).min(lam[v])
        } else {
            lam[v]
        };
        lam[s] += step;
        lam[v] -= step;
    }
    let val: f64 = (0..m)
        .map(|i| lam[i] * dot(&q[i], &lam))
        .sum::<f64>()
        .max(0.0);
    (val.sqrt(), lam)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference (analytic): the hull of (1, 1) and (1, −1) is the segment x = 1, whose
    // shortest point is (1, 0), norm 1; the hull of (1, 0), (−1, 1), (−1, −1) contains 0.
    #[test]
    fn analytic_hulls() {
        let (d, lam) = min_norm_in_hull(&[vec![1.0, 1.0], vec![1.0, -1.0]]);
        assert!(
            (d - 1.0).abs() <= 1e-12 && (lam[0] - 0.5).abs() <= 1e-12,
            "{d} {lam:?}"
        );
        let (d, _) = min_norm_in_hull(&[vec![1.0, 0.0], vec![-1.0, 1.0], vec![-1.0, -1.0]]);
        assert!(d <= 1e-7, "{d}");
        // a point nearest to a vertex: (2, 0), (3, 1) → (2, 0)
        let (d, _) = min_norm_in_hull(&[vec![2.0, 0.0], vec![3.0, 1.0]]);
        assert!((d - 2.0).abs() <= 1e-12, "{d}");
    }
}
