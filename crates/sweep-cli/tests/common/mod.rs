//! What several integration tests of sweep-cli share.

use lti::{Mat, StateSpace};

/// Spectral radius of the loop `u = K y` on the ZOH plant `g` (D = 0: a displacement under a
/// held force has relative degree one), assembled by hand,
/// `A_cl = [[A + B D_K C, B C_K], [B_K C, A_K]]` (closed_loop_flutter.rs's formula), balanced
/// (`lti::balance_matrix`, exact powers of two), and its eigenvalues by faer: independent of the
/// LFT (`GeneralizedPlant::close_loop`) that the envelope and schedule checks use. Unbalanced,
/// faer's QR gives a spectral radius of 18.25 for the λ = 0 loop, whose poles all lie inside
/// the unit circle: the penalty clamp's rows are decades off the beam's.
pub fn closed_loop_radius(g: &StateSpace, k: &StateSpace) -> f64 {
    assert_eq!(g.d[(0, 0)], 0.0);
    let (n, m) = (g.nstates(), k.nstates());
    let a = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => g.a[(i, j)] + g.b[(i, 0)] * k.d[(0, 0)] * g.c[(0, j)],
        (true, false) => g.b[(i, 0)] * k.c[(0, j - n)],
        (false, true) => k.b[(i - n, 0)] * g.c[(0, j)],
        (false, false) => k.a[(i - n, j - n)],
    });
    let (balanced, _) = lti::balance_matrix(a.as_ref());
    lti::decompositions::eigenvalues(balanced.as_ref())
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}
