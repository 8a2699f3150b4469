//! A second, independent estimate of a continuous loop's H∞ norm (for `hinfstruct`'s
//! verification of every loop and `hinfsyn`'s of the native continuous controllers,
//! [`crate::problem::verify`]): the largest `σ_max(T(jω))` over a frequency grid refined by
//! golden-section search.
//!
//! lti's level-set value can fall short on an ill-conditioned loop by more than its rounding
//! estimate: COMPleib AC12 at full order, started from hinfsyn's ε-series controller, reported
//! 3.12191e-5 where the grid finds 3.12302e-5 (3.6e-4 higher, in both formations of the loop).
//! Every grid value is a σ_max of the loop as formed, so the larger of the two is what the
//! reported γ must bound. Grid: 60 points per decade over the decades the poles span (±4),
//! each pole's `|Im λ|` and `|λ|` with neighbours at ±|Re λ|, and ω = 0; then golden-section
//! search (relative width 1e-12) between the neighbours of the 12 best points (the density
//! of the COMPleib tests' independent grid: a coarser one, 40 per decade and 8 refined, left
//! AC12 2.7e-5 short of the peak).

use lti::StateSpace;

/// Points per decade of the grid.
const PER_DECADE: f64 = 60.0;
/// Grid points refined by golden-section search.
const REFINED: usize = 12;

fn sigma_max(sys: &StateSpace, w: f64) -> f64 {
    match sys.eval(sys.frequency_point(w)) {
        Ok(g) => {
            lti::decompositions::singular_values_c64(g.as_ref()).map_or(f64::INFINITY, |s| s[0])
        }
        // a frequency at a pole: the loop is not stable, which the caller has ruled out
        Err(_) => f64::INFINITY,
    }
}

/// The maximum of `f` on `[a, b]` by golden-section search to width `width`, and where.
fn golden_section_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, width: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > width {
        if fc > fd {
            (b, d, fd) = (d, c, fc);
            c = b - g * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    if fc > fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// The grid peak of a stable continuous loop with `poles` (module docs); `σ_max(D)` included.
pub(crate) fn grid_peak(sys: &StateSpace, poles: &[faer::c64]) -> f64 {
    let d_inf = lti::decompositions::singular_values(sys.d.as_ref())
        .map_or(0.0, |s| s.first().copied().unwrap_or(0.0));
    scan(sys, poles).iter().fold(d_inf, |m, &(_, s)| m.max(s))
}

/// Every point `(ω, σ_max)` of [`grid_peak`]'s grid (module docs) and its refined maxima:
/// a flat H∞-optimal loop is within rounding of its peak over a band, and a rounding
/// estimate taken at one frequency of it need not hold at the others.
pub(crate) fn scan(sys: &StateSpace, poles: &[faer::c64]) -> Vec<(f64, f64)> {
    let mags: Vec<f64> = poles
        .iter()
        .map(|l| l.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let lo = mags.iter().copied().fold(1.0, f64::min).log10().floor() - 4.0;
    let hi = mags.iter().copied().fold(1.0, f64::max).log10().ceil() + 4.0;
    let steps = ((hi - lo) * PER_DECADE) as usize;
    let mut w: Vec<f64> = (0..=steps)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / steps as f64))
        .collect();
    w.push(0.0);
    for l in poles {
        for f in [l.im.abs(), l.norm()] {
            let d = l.re.abs().max(1e-12 * f);
            w.extend([f, (f - d).max(0.0), f + d]);
        }
    }
    w.sort_by(|a, b| a.total_cmp(b));
    w.dedup();
    let vals: Vec<f64> = w.iter().map(|&x| sigma_max(sys, x)).collect();
    let mut order: Vec<usize> = (0..w.len()).collect();
    order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    let refined: Vec<(f64, f64)> = order
        .iter()
        .take(REFINED)
        .map(|&i| {
            let (a, b) = (w[i.saturating_sub(1)], w[(i + 1).min(w.len() - 1)]);
            let f = |x: f64| sigma_max(sys, x);
            golden_section_max(f, a, b, 1e-12 * b.max(f64::MIN_POSITIVE))
        })
        .collect();
    w.into_iter().zip(vals).chain(refined).collect()
}
