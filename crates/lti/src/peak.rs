//! Local maximization of a scalar function of one variable near a known point — the peak
//! of a frequency response near a pole frequency (`hinf_norm`'s start) or of hinf's
//! full-information level `σ_max(P⊥G₁)(e^{jθ})` near a pole angle.
//!
//! A resonance is a narrow peak next to the pole that causes it: its half-width, known from
//! the pole, is the natural first step. [`local_peak`] climbs uphill in steps growing by the
//! golden ratio until the peak is bracketed, then refines it by successive parabolic
//! interpolation safeguarded with golden-section steps. Every value returned is an
//! evaluation of `f`, so a maximum found is attained (a valid lower bound of the supremum).

/// Uphill steps at most (growing by φ, 60 steps span 10¹² half-widths).
const MAX_CLIMB: usize = 60;

/// A local maximum of `f` on `[0, w_max]` near `w0` (with `s0 = f(w0)`): uphill steps from
/// `w0` of length `h` (about the half-width of the peak there), growing by the golden ratio,
/// until the maximum is bracketed, then `parabolic_max` (below). Returns `(w, f(w))` with
/// `f(w) ≥ s0`, and the range the climb went through.
pub fn local_peak<E>(
    f: impl Fn(f64) -> Result<f64, E>,
    w0: f64,
    s0: f64,
    h: f64,
    w_max: f64,
) -> Result<(f64, f64, (f64, f64)), E> {
    const PHI: f64 = 1.618_033_988_749_895;
    let clamp = |w: f64| w.clamp(0.0, w_max);
    let (wr, wl) = (clamp(w0 + h), clamp(w0 - h));
    let sr = if wr > w0 { f(wr)? } else { f64::NEG_INFINITY };
    let sl = if wl < w0 { f(wl)? } else { f64::NEG_INFINITY };
    let (lo, mid, hi) = if sr <= s0 && sl <= s0 {
        if wr == w0 || wl == w0 {
            // a maximum at the end of the range
            return Ok((w0, s0, (wl, wr)));
        }
        ((wl, sl), (w0, s0), (wr, sr))
    } else {
        let dir = if sr > sl { 1.0 } else { -1.0 };
        let mut prev = (w0, s0);
        let mut cur = if dir > 0.0 { (wr, sr) } else { (wl, sl) };
        let mut step = h;
        let mut next = None;
        for _ in 0..MAX_CLIMB {
            step *= PHI;
            let w = clamp(cur.0 + dir * step);
            if w == cur.0 {
                break;
            }
            let s = f(w)?;
            if s <= cur.1 {
                next = Some((w, s));
                break;
            }
            (prev, cur) = (cur, (w, s));
        }
        let Some(next) = next else {
            // still climbing at the end of the range (or after MAX_CLIMB steps)
            return Ok((cur.0, cur.1, (w0.min(cur.0), w0.max(cur.0))));
        };
        if dir > 0.0 {
            (prev, cur, next)
        } else {
            (next, cur, prev)
        }
    };
    let (w, s) = parabolic_max(&f, lo, mid, hi, 1e-9 * h)?;
    Ok((w, s, (lo.0.min(wl), hi.0.max(wr))))
}

/// Maximum of `f` inside a bracket `a < b < c` with `f(b) ≥ f(a), f(c)`, by successive
/// parabolic interpolation safeguarded with golden-section steps. The parabola through the
/// three points, `P(x) = f_a + d₁(x − a) + β(x − a)(x − b)`, has its vertex at
/// `u = b − α/(2β)` (`α = P'(b) = d₁ + β(b − a)`) with predicted gain `P(u) − f_b = −α²/(4β)`;
/// the search stops when that gain is below `1e-14·f_b` (the maximum is then known far
/// beyond any admissible `rel_tol`), when the bracket is shorter than `xtol`, or after 100
/// steps. Returns the best evaluated point, so `σ ≥ f(b)`.
fn parabolic_max<E>(
    f: impl Fn(f64) -> Result<f64, E>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    (mut c, mut fc): (f64, f64),
    xtol: f64,
) -> Result<(f64, f64), E> {
    const GOLD: f64 = 0.381_966_011_250_105_1;
    for _ in 0..100 {
        let width = c - a;
        if !(width > xtol.max(4.0 * f64::EPSILON * b.abs())) {
            break;
        }
        let d1 = (fb - fa) / (b - a);
        let beta = ((fc - fb) / (c - b) - d1) / width;
        let alpha = d1 + beta * (b - a);
        // keep new points off the bracket points by a small fraction of the bracket
        let delta = 1e-3 * width;
        let mut u = f64::NAN;
        if beta < 0.0 {
            if -alpha * alpha / (4.0 * beta) <= 1e-14 * fb.abs() {
                break;
            }
            u = b - alpha / (2.0 * beta);
            if (u - b).abs() < delta {
                u = if u >= b { b + delta } else { b - delta };
            }
        }
        if !(u > a + delta && u < c - delta) {
            // no usable vertex: golden step into the larger half
            u = if c - b > b - a {
                b + GOLD * (c - b)
            } else {
                b - GOLD * (b - a)
            };
        }
        let fu = f(u)?;
        if u > b {
            if fu > fb {
                (a, fa, b, fb) = (b, fb, u, fu);
            } else {
                (c, fc) = (u, fu);
            }
        } else if fu > fb {
            (c, fc, b, fb) = (b, fb, u, fu);
        } else {
            (a, fa) = (u, fu);
        }
    }
    Ok((b, fb))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the analytic maximum of f(x) = 1/(1 + (x − 0.3)²/0.01) at x = 0.3, f = 1.
    // Stopping rule: predicted gain < 1e-14, so f is within ~1e-14 of its maximum.
    #[test]
    fn parabolic_max_finds_an_analytic_peak() {
        let f = |x: f64| Ok::<f64, ()>(1.0 / (1.0 + (x - 0.3) * (x - 0.3) / 0.01));
        let pt = |x: f64| (x, f(x).unwrap());
        let (x, fx) = parabolic_max(f, pt(0.0), pt(0.2), pt(1.0), 1e-12).unwrap();
        assert!(1.0 - fx <= 1e-13, "{fx}");
        assert!((x - 0.3).abs() <= 1e-6, "{x}");
    }

    // Reference: the same analytic peak, climbed to from x = 0.6 with a first step of 0.01
    // (its half-width is 0.1): the maximum 1 at 0.3 to the stopping rule's 1e-14.
    #[test]
    fn local_peak_climbs_to_an_analytic_peak() {
        let f = |x: f64| Ok::<f64, ()>(1.0 / (1.0 + (x - 0.3) * (x - 0.3) / 0.01));
        let (x, fx, range) = local_peak(f, 0.6, f(0.6).unwrap(), 0.01, 1.0).unwrap();
        assert!(1.0 - fx <= 1e-13 && (x - 0.3).abs() <= 1e-6, "{x} {fx}");
        assert!(range.0 <= 0.3 && range.1 >= 0.6, "{range:?}");
    }
}
