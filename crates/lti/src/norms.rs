//! System norms of stable systems.
//!
//! **H2.** With the controllability Gramian `W` (`A W + W Aᵀ + B Bᵀ = 0`, resp.
//! `A W Aᵀ − W + B Bᵀ = 0`):
//! $$\|G\|_2^2 = \operatorname{tr}(C W C^\top)\ \text{(continuous, } D = 0),\qquad
//!   \|G\|_2^2 = \operatorname{tr}(C W C^\top + D D^\top)\ \text{(discrete)}.$$
//! A continuous system with `D ≠ 0` has infinite H2 norm: returned as `f64::INFINITY`.
//!
//! **H∞** (`sup_ω σ_max G(jω)`) by the level-set method of Boyd–Balakrishnan and
//! Bruinsma–Steinbuch: for `γ > σ_max(D)`, `γ` is a singular value of `G(jω)` iff `jω` is an
//! eigenvalue of the Hamiltonian
//! $$H(\gamma) = \begin{bmatrix} A + B R^{-1} D^\top C & B R^{-1} B^\top\\
//!   -C^\top (I + D R^{-1} D^\top) C & -(A + B R^{-1} D^\top C)^\top\end{bmatrix},\quad
//!   R = \gamma^2 I - D^\top D.$$
//! Starting from a lower bound (σ at ω = 0, ∞ and at the pole magnitudes), each step sets
//! `γ = (1 + 2 tol) γ_lb`, finds the imaginary-axis eigenvalues `jω₁ < … < jω_k` of `H(γ)`,
//! and raises `γ_lb` to the largest `σ_max G` at the interval midpoints; when `H(γ)` has no
//! imaginary eigenvalue, or none of the midpoints exceeds γ (so no level-set interval above γ
//! exists), `γ_lb ≤ ‖G‖∞ ≤ (1 + 2 tol) γ_lb`. The peak is finally polished by a
//! golden-section search inside the last level-set interval containing it (only ever raising
//! the lower bound, which is always an attained value of σ_max).
//!
//! Discrete systems use the same iteration on the unit circle: `γ` is a singular value of
//! `G(e^{jθ})` iff `e^{jθ}` is a zero of the Popov function `γ²I − G(z⁻¹)ᵀ G(z)`, i.e. a
//! generalized eigenvalue of the symplectic pencil of the DARE with `Q = −CᵀC`, `S = −CᵀD`,
//! `R = γ²I − DᵀD` (computed by QZ after compression and a structure-preserving scaling).
//! Working with `A` itself avoids the bilinear map `(A + I)⁻¹(A − I)`, which loses digits
//! when fast sampling crowds the poles at `z = 1`; the bilinear image (which preserves the norm
//! exactly in exact arithmetic) is only used for a fast first pass whose result the pencil
//! then certifies.
//!
//! The Hamiltonian's eigenvalues are computed after balancing by exact powers of two, and
//! every frequency-response solve is equilibrated: without that, a badly scaled model (a
//! companion form of a lightly damped mode) gave a norm wrong in the fifth digit.

use crate::dense::{check_finite, eigenvalues, sigma_max_c, singular_values, solve};
use crate::lyapunov::{dlyap, lyap};
use crate::riccati::{compress, scale_problem, symplectic_pencil};
use crate::{LtiError, SampleTime, StateSpace};
use faer::Mat;
use num_complex::Complex64 as C64;

/// H2 norm of a stable system (see the module equations).
///
/// Errors: [`LtiError::Unstable`] for an unstable system. Continuous with `D ≠ 0`: `+∞`.
pub fn h2_norm(sys: &StateSpace) -> Result<f64, LtiError> {
    sys.require_stable("h2_norm")?;
    let bbt = &sys.b * sys.b.transpose();
    let (w, dd) = match sys.sample_time {
        SampleTime::Continuous => {
            if sys.d.norm_max() > 0.0 {
                return Ok(f64::INFINITY);
            }
            (lyap(sys.a.as_ref(), bbt.as_ref())?, 0.0)
        }
        SampleTime::Discrete(_) => (
            dlyap(sys.a.as_ref(), bbt.as_ref())?,
            sys.d.squared_norm_l2(),
        ),
    };
    let cwc = &sys.c * &w * sys.c.transpose();
    let tr: f64 = (0..cwc.nrows()).map(|i| cwc[(i, i)]).sum::<f64>() + dd;
    // tr(C W Cᵀ) ≥ 0 exactly; a tiny negative value is rounding of a (near-)zero norm.
    Ok(tr.max(0.0).sqrt())
}

/// Result of [`hinf_norm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// An attained value `σ_max G` at `peak_frequency` with
    /// `value ≤ ‖G‖∞ ≤ (1 + 2·rel_tol)·value`.
    pub value: f64,
    /// Frequency of the peak in rad/s (`∞` for a continuous system whose peak is at ω = ∞;
    /// in `[0, π/dt]` for a discrete one).
    pub peak_frequency: f64,
}

const MAX_ITER: usize = 60;

/// `σ_max G(jω)` or `σ_max G(e^{jω dt})`.
fn sigma_at(sys: &StateSpace, w: f64) -> Result<f64, LtiError> {
    sigma_max_c(sys.eval(sys.frequency_point(w))?.as_ref())
}

/// Outcome of the level-set iteration: the attained lower bound, its frequency, and the
/// level-set interval that contains the peak (for the final polish).
struct LevelSet {
    value: f64,
    peak: f64,
    bracket: Option<(f64, f64)>,
}

/// Continuous-time level-set iteration.
/// `start`: a known attained `(σ, ω)` to begin from instead of the initial candidates.
fn level_set(sys: &StateSpace, tol: f64, start: Option<(f64, f64)>) -> Result<LevelSet, LtiError> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    // Initial lower bound from σ_max at the ends of the frequency range and at the pole
    // frequencies (resonances sit near |λ| in continuous time, at arg λ / dt in discrete).
    let (mut glb, mut wpk, cands) = match sys.sample_time {
        SampleTime::Continuous => {
            let sd = singular_values(sys.d.as_ref(), "σ(D)")?
                .first()
                .copied()
                .unwrap_or(0.0);
            let mut c = vec![0.0];
            c.extend(
                sys.poles()?
                    .iter()
                    .filter(|z| z.im >= 0.0)
                    .map(|z| z.norm()),
            );
            (sd, f64::INFINITY, c)
        }
        SampleTime::Discrete(dt) => {
            let nyq = std::f64::consts::PI / dt;
            let mut c = vec![0.0, nyq];
            c.extend(
                sys.poles()?
                    .iter()
                    .filter(|z| z.im >= 0.0)
                    .map(|z| z.arg().abs() / dt),
            );
            (0.0, 0.0, c)
        }
    };
    if n == 0 || m == 0 || p == 0 {
        let sd = singular_values(sys.d.as_ref(), "σ(D)")?
            .first()
            .copied()
            .unwrap_or(0.0);
        return Ok(LevelSet {
            value: sd,
            peak: if sys.is_discrete() {
                0.0
            } else {
                f64::INFINITY
            },
            bracket: None,
        });
    }
    if let Some((v, w)) = start {
        glb = v;
        wpk = w;
    } else {
        for &w in &cands {
            let s = sigma_at(sys, w)?;
            if s > glb {
                glb = s;
                wpk = w;
            }
        }
    }
    if glb == 0.0 {
        return Ok(LevelSet {
            value: 0.0,
            peak: 0.0,
            bracket: None,
        });
    }
    let mut bracket: Option<(f64, f64)> = None;
    let mut iterations = 0;
    loop {
        iterations += 1;
        if iterations > MAX_ITER {
            return Err(LtiError::NoConvergence {
                algorithm: "H∞ level-set iteration",
                iterations: MAX_ITER,
                detail: format!("lower bound {glb}"),
            });
        }
        let gamma = (1.0 + 2.0 * tol) * glb;
        let omegas = match sys.sample_time {
            SampleTime::Continuous => imaginary_eigenvalues(sys, gamma)?,
            SampleTime::Discrete(dt) => unit_circle_eigenvalues(sys, gamma, dt)?,
        };
        if omegas.is_empty() {
            break;
        }
        // Evaluation points (point, bracket): every interval midpoint, and the candidates
        // themselves (a lone candidate is a tangency, or a crossing whose partner is at ω < 0
        // for a real-axis symmetric pair).
        let mut pts: Vec<(f64, f64, f64)> = Vec::new();
        for (k, &w) in omegas.iter().enumerate() {
            let lo = if k > 0 { omegas[k - 1] } else { 0.0 };
            let hi = omegas.get(k + 1).copied().unwrap_or(w);
            pts.push((w, lo, hi));
        }
        for w in omegas.windows(2) {
            pts.push((0.5 * (w[0] + w[1]), w[0], w[1]));
        }
        let mut improved = false;
        for (w, lo, hi) in pts {
            let s = sigma_at(sys, w)?;
            if s > glb {
                if s > glb * (1.0 + 0.5 * tol) {
                    improved = true;
                }
                glb = s;
                wpk = w;
                bracket = Some((lo, hi));
            }
        }
        if !improved {
            // No interval of the level set {ω : σ_max G(jω) > γ} exists (its midpoint would
            // have raised the bound past γ): ‖G‖∞ ≤ (1 + 2 tol) γ_lb.
            break;
        }
    }
    Ok(LevelSet {
        value: glb,
        peak: wpk,
        bracket,
    })
}

fn golden_max(
    f: impl Fn(f64) -> Result<f64, LtiError>,
    lo: f64,
    hi: f64,
    iters: usize,
) -> Result<(f64, f64), LtiError> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - r * (b - a);
    let mut x2 = a + r * (b - a);
    let (mut f1, mut f2) = (f(x1)?, f(x2)?);
    for _ in 0..iters {
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = f(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = f(x2)?;
        }
        if b - a <= 1e-15 * b.abs() {
            break;
        }
    }
    Ok(if f1 > f2 { (x1, f1) } else { (x2, f2) })
}

/// Sorted, nonnegative frequencies ω with `jω` an eigenvalue of `H(γ)`.
fn imaginary_eigenvalues(sys: &StateSpace, gamma: f64) -> Result<Vec<f64>, LtiError> {
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let (a, b, c, d) = (&sys.a, &sys.b, &sys.c, &sys.d);
    let r = Mat::<f64>::identity(m, m) * faer::Scale(gamma * gamma) - d.transpose() * d;
    let rinv = solve(
        r.as_ref(),
        Mat::<f64>::identity(m, m).as_ref(),
        "γ²I − DᵀD",
        "γ ≤ σ_max(D)",
    )?;
    let ae = a + b * &rinv * d.transpose() * c;
    let g = b * &rinv * b.transpose();
    let hq = c.transpose() * (Mat::<f64>::identity(p, p) + d * &rinv * d.transpose()) * c;
    let mut h = Mat::<f64>::zeros(2 * n, 2 * n);
    h.as_mut().submatrix_mut(0, 0, n, n).copy_from(&ae);
    h.as_mut().submatrix_mut(0, n, n, n).copy_from(&g);
    h.as_mut().submatrix_mut(n, 0, n, n).copy_from(-&hq);
    h.as_mut()
        .submatrix_mut(n, n, n, n)
        .copy_from(-ae.transpose());
    check_finite("Hamiltonian H(γ)", h.as_ref())?;
    let hn = h.norm_l2();
    let ev = eigenvalues(h.as_ref(), "Hamiltonian eigenvalues")?;
    // Candidate crossings: |Re λ| ≤ 1e-5 |λ| + 1e-9 ‖H‖. Generous on purpose. A crossing
    // pair close to a tangency is a nearly double eigenvalue and is perturbed by up to
    // ~√ε relative, and a missed crossing misaligns the intervals; a spurious candidate only
    // adds evaluation points (every bound is an attained σ, and a spurious point inside a
    // true interval merely splits it), so the iteration's certificate survives.
    let mut w: Vec<f64> = ev
        .iter()
        .filter(|z| z.im >= 0.0 && z.re.abs() <= 1e-5 * z.norm() + 1e-9 * hn)
        .map(|z| z.im)
        .collect();
    w.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    w.dedup_by(|x, y| (*x - *y).abs() <= 1e-14 * y.abs());
    Ok(w)
}

/// Sorted frequencies `ω = θ/dt ∈ [0, π/dt]` with `e^{jθ}` a generalized eigenvalue of the
/// symplectic pencil of the Popov function `γ²I − G(z⁻¹)ᵀG(z)`, i.e. of the DARE pencil with
/// `Q = −CᵀC`, `S = −CᵀD`, `R = γ²I − DᵀD` (see [`crate::riccati::symplectic_pencil`]).
fn unit_circle_eigenvalues(sys: &StateSpace, gamma: f64, dt: f64) -> Result<Vec<f64>, LtiError> {
    let m = sys.ninputs();
    let (c, d) = (&sys.c, &sys.d);
    let q = -(c.transpose() * c);
    let s = -(c.transpose() * d);
    let r = Mat::<f64>::identity(m, m) * faer::Scale(gamma * gamma) - d.transpose() * d;
    let sc = scale_problem(sys.a.as_ref(), sys.b.as_ref(), q.as_ref(), s.as_ref());
    let (mm, ll) = symplectic_pencil(
        sc.a.as_ref(),
        sc.b.as_ref(),
        sc.q.as_ref(),
        r.as_ref(),
        sc.s.as_ref(),
    );
    let (mc, lc) = compress(mm, ll, sys.nstates(), m, "H∞ level set (symplectic pencil)")?;
    let pairs = pencil_eigenvalues(mc, lc)?;
    // Candidate crossings: ||λ| − 1| ≤ 1e-5 (generous, for the reasons given in
    // `imaginary_eigenvalues`).
    let mut w: Vec<f64> = pairs
        .iter()
        .filter(|(al, be)| {
            let (x, y) = (al.norm(), be.norm());
            y > 0.0 && (x - y).abs() <= 1e-5 * x.max(y)
        })
        .map(|(al, be)| (al / be).arg().abs() / dt)
        .collect();
    w.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    w.dedup_by(|x, y| (*x - *y).abs() <= 1e-14 * y.abs().max(1.0 / dt));
    Ok(w)
}

/// Generalized eigenvalue pairs `(α, β)` (`λ = α/β`) of the real pencil `(a, b)` by faer's
/// real QZ without Schur vectors: only the eigenvalues are needed here, and the real
/// double-shift QZ without accumulating `Q`, `Z` took ~2 ms instead of ~8 ms for the
/// complex QZ with vectors on a 69 × 69 pencil (a 34-state closed loop). Both are backward
/// stable, so the computed eigenvalues are those of a pencil within rounding of `(a, b)`.
fn pencil_eigenvalues(mut a: Mat<f64>, mut b: Mat<f64>) -> Result<Vec<(C64, C64)>, LtiError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::gevd::{gevd_real, gevd_scratch, ComputeEigenvectors, GevdParams};
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let fail = |detail: String| LtiError::Decomposition {
        what: "real QZ of the H∞ level-set pencil",
        detail,
    };
    check_finite("H∞ level-set pencil", a.as_ref())?;
    check_finite("H∞ level-set pencil", b.as_ref())?;
    let mut params: GevdParams = faer::Auto::<f64>::auto();
    // the unblocked double-shift sweep is much faster than faer's blocked (multishift)
    // QZ at these sizes (see `crate::schur::qz`)
    params.schur.blocking_threshold = params.schur.blocking_threshold.max(400);
    let mut buf = MemBuffer::new(gevd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        faer::Par::Seq,
        params.into(),
    ));
    let mut re = faer::diag::Diag::<f64>::zeros(n);
    let mut im = faer::diag::Diag::<f64>::zeros(n);
    let mut beta = faer::diag::Diag::<f64>::zeros(n);
    gevd_real(
        a.as_mut(),
        b.as_mut(),
        re.as_mut(),
        im.as_mut(),
        beta.as_mut(),
        None,
        None,
        faer::Par::Seq,
        MemStack::new(&mut buf),
        params.into(),
    )
    .map_err(|e| fail(format!("{e:?}")))?;
    let (re, im, beta) = (re.column_vector(), im.column_vector(), beta.column_vector());
    let pairs: Vec<(C64, C64)> = (0..n)
        .map(|i| (C64::new(re[i], im[i]), C64::new(beta[i], 0.0)))
        .collect();
    if pairs
        .iter()
        .any(|(al, be)| !(al.re.is_finite() && al.im.is_finite() && be.re.is_finite()))
    {
        return Err(fail("the QZ iteration produced non-finite values".into()));
    }
    Ok(pairs)
}

/// Bilinear map of a discrete system, `z = (1 + s)/(1 − s)`: `G_c(s) = G_d((1+s)/(1−s))`.
fn bilinear_to_continuous(sys: &StateSpace) -> Result<StateSpace, LtiError> {
    let n = sys.nstates();
    let api = &sys.a + Mat::<f64>::identity(n, n);
    let why = "A has an eigenvalue at z = −1";
    let ac = solve(
        api.as_ref(),
        (&sys.a - Mat::<f64>::identity(n, n)).as_ref(),
        "A + I",
        why,
    )?;
    let pb = solve(api.as_ref(), sys.b.as_ref(), "A + I", why)?;
    let cp = crate::dense::rsolve(api.as_ref(), sys.c.as_ref(), "A + I", why)?;
    let r = std::f64::consts::SQRT_2;
    let d = &sys.d - &sys.c * &pb;
    StateSpace::new(
        ac,
        &pb * faer::Scale(r),
        &cp * faer::Scale(r),
        d,
        SampleTime::Continuous,
    )
}

/// Discrete level set: a fast first pass on the bilinear image (real Hamiltonian
/// eigenvalues), then certification — and, if needed, continuation — on the unit circle
/// with the symplectic pencil, starting from the first pass's peak re-evaluated on the
/// original system. Typically the second stage is a single QZ that finds no crossing.
fn level_set_discrete(sys: &StateSpace, tol: f64, dt: f64) -> Result<LevelSet, LtiError> {
    let theta = |w: f64| {
        if w.is_infinite() {
            std::f64::consts::PI
        } else {
            2.0 * w.atan()
        }
    };
    let Ok(image) = bilinear_to_continuous(sys) else {
        return level_set(sys, tol, None);
    };
    let coarse = level_set(&image, tol, None)?;
    let peak = theta(coarse.peak) / dt;
    let mut start = (sigma_at(sys, peak)?, peak);
    // the ends of the range on the original system, in case rounding in the image hid them
    for w in [0.0, std::f64::consts::PI / dt] {
        let s = sigma_at(sys, w)?;
        if s > start.0 {
            start = (s, w);
        }
    }
    let fine = level_set(sys, tol, Some(start))?;
    let bracket = fine.bracket.or(coarse
        .bracket
        .map(|(lo, hi)| (theta(lo) / dt, theta(hi) / dt)));
    Ok(LevelSet { bracket, ..fine })
}

/// H∞ norm of a stable system to relative tolerance `rel_tol` (e.g. `1e-8`).
///
/// Errors: [`LtiError::Unstable`]; `rel_tol` outside `[1e-14, 0.1]`;
/// [`LtiError::NoConvergence`] if the level-set iteration exceeds its limit.
pub fn hinf_norm(sys: &StateSpace, rel_tol: f64) -> Result<HinfNorm, LtiError> {
    if !(rel_tol.is_finite() && (1e-14..=0.1).contains(&rel_tol)) {
        return Err(LtiError::InvalidParameter {
            name: "rel_tol",
            value: format!("{rel_tol}"),
            allowed: "in [1e-14, 0.1]".into(),
        });
    }
    sys.require_stable("hinf_norm")?;
    let ls = match sys.sample_time {
        SampleTime::Continuous => level_set(sys, rel_tol, None)?,
        SampleTime::Discrete(dt) => level_set_discrete(sys, rel_tol, dt)?,
    };
    let (mut value, mut peak) = (ls.value, ls.peak);
    // Golden-section polish inside the last level-set interval around the peak (only ever
    // raising the attained lower bound).
    if let Some((lo, hi)) = ls.bracket.filter(|(lo, hi)| hi > lo) {
        let (w, s) = golden_max(|w| sigma_at(sys, w), lo, hi, 80)?;
        if s > value {
            value = s;
            peak = w;
        }
    }
    Ok(HinfNorm {
        value,
        peak_frequency: peak,
    })
}
