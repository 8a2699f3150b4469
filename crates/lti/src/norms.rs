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
//! Starting from an attained lower bound `γ_lb`, each step sets `γ = (1 + 2 tol) γ_lb`, finds
//! the imaginary-axis eigenvalues `jω₁ < … < jω_k` of `H(γ)`, and raises `γ_lb` to the
//! largest `σ_max G` at the interval midpoints; when `H(γ)` has no imaginary eigenvalue, or
//! none of the midpoints exceeds γ (so no level-set interval above γ exists),
//! `γ_lb ≤ ‖G‖∞ ≤ (1 + 2 tol) γ_lb`. The peak is finally polished by a golden-section search
//! inside the last level-set interval containing it (only ever raising the lower bound, which
//! is always an attained value of σ_max).
//!
//! Discrete systems use the same iteration on the unit circle: `γ` is a singular value of
//! `G(e^{jθ})` iff `e^{jθ}` is a zero of the Popov function `γ²I − G(z⁻¹)ᵀ G(z)`, i.e. a
//! generalized eigenvalue of the symplectic pencil of the DARE with `Q = −CᵀC`, `S = −CᵀD`,
//! `R = γ²I − DᵀD`, after compression and a structure-preserving scaling. Its eigenvalues
//! are computed as those of the Cayley transform `(M ± L)⁻¹(M ∓ L)` (the unit circle becomes
//! the imaginary axis; a third of the cost of faer's real QZ), or by QZ when both `M ± L`
//! are ill-conditioned.
//! Working with `A` itself avoids the bilinear map `(A + I)⁻¹(A − I)`, which loses digits
//! when fast sampling crowds the poles at `z = 1`.
//!
//! **Start.** Each eigenvalue problem (a `2n × 2n` Hamiltonian or pencil) costs as much as
//! hundreds of frequency-response evaluations, so the start is made good enough for the first
//! test to certify it: σ at the ends of the range and at the pole frequencies (`|λ|`, resp.
//! `arg λ / dt`), then a local maximization (uphill steps, then safeguarded parabolic
//! interpolation) around the best few, with the resonance half-width (`|Re λ|`, resp.
//! `|ln|λ|| / dt`) as the first step. These searches evaluate `G` on a Hessenberg realization
//! `Â = Uᵀ T⁻¹ A T U` (`T` a power-of-two balancing, `U` orthogonal), where
//! `(zI − Â)⁻¹ B̂` costs `O(n²)` instead of `O(n³)` (Laub 1981); the value kept at the
//! argmax is re-evaluated by the reference dense solve. When the first level set is empty,
//! one eigenvalue problem (and one eigenvalue computation of `A`, shared by the stability
//! check and the candidates) is the whole cost.
//!
//! The Hamiltonian's eigenvalues are computed after balancing by exact powers of two, and
//! every kept frequency-response value comes from an equilibrated solve (the searches'
//! Hessenberg solves run on the balanced `A`): without that, a badly scaled model (a
//! companion form of a lightly damped mode) gave a norm wrong in the fifth digit.
//!
//! **Accuracy.** The bracket is that of the computed values, i.e. of a realization within
//! rounding of the given one. Where the loop cancels huge entries (a controller with gains of
//! 10¹² on COMPleib NN17) that moves the norm far beyond `rel_tol`: there every double
//! evaluator scatters (level set 2.635721, dense grids 2.639–2.648, SLICOT AB13DD 2.745,
//! exact 2.640858). [`HinfNorm::rounding`] estimates that error by the componentwise
//! condition of `σ_max` at the peak ([`sigma_rounding`]: one more dense solve), so a caller
//! can tell a certified value from one that double precision cannot certify.

use crate::dense::{check_finite, eigenvalues, sigma_max_c, singular_values, solve};
use crate::lyapunov::{dlyap, lyap};
use crate::peak::local_peak;
use crate::riccati::{compress, extended_pencil, scale_problem, Data, Domain};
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
    /// First-order estimate of the relative error rounding puts on `value` (see
    /// [`sigma_rounding`]): the bracket above holds for the computed values, which are
    /// those of a realization within rounding of the given one, so for the given system it
    /// holds only up to this relative error. About `1e-14` on well-conditioned
    /// realizations; a value above the accuracy a caller needs means the norm cannot be
    /// certified to it in double precision (a controller with gains of 10¹² whose loop
    /// cancels them: the norm read 2e-3 low, COMPleib NN17, `tests/data/hinf_norm_golden.json`).
    pub rounding: f64,
}

const MAX_ITER: usize = 60;

/// `σ_max G(jω)` or `σ_max G(e^{jω dt})`, by an equilibrated dense solve: the evaluation
/// behind every value the iteration reports or compares with a level γ.
fn sigma_at(sys: &StateSpace, w: f64) -> Result<f64, LtiError> {
    sigma_max_c(sys.eval(sys.frequency_point(w))?.as_ref())
}

/// Fast frequency response on a Hessenberg realization (Laub's method): with the exact
/// power-of-two balancing `Ã = T⁻¹ A T` and an orthogonal reduction `Ã = U H Uᵀ`
/// (`H` upper Hessenberg),
/// $$G(z) = (C T U)\,(zI - H)^{-1}\,(U^\top T^{-1} B) + D,$$
/// and `(zI − H) X = B̂` costs `O(n² m)` by Gaussian elimination with partial pivoting
/// between neighbouring rows (a Hessenberg LU, growth at most `n`), instead of the
/// `O(n³)` dense LU. In [`hinf_norm`] it only steers the local searches for the argmax:
/// every value the iteration keeps is re-evaluated by a dense solve.
///
/// Public for callers that evaluate a response at many points (hinf's full-information
/// bound): [`HessenbergResponse::response_into`] writes `G(z)` into a caller's buffer, so
/// the per-point cost is the `O(n² m)` solve and two small vectors, with no matrix
/// allocation.
pub struct HessenbergResponse {
    /// `H`, row-major.
    h: Vec<f64>,
    /// `B̂ = Uᵀ T⁻¹ B`, row-major `n × m`.
    b: Vec<f64>,
    /// `Ĉ = C T U`, row-major `p × n`.
    c: Vec<f64>,
    d: Mat<f64>,
    n: usize,
    m: usize,
    p: usize,
}

impl HessenbergResponse {
    /// The Hessenberg realization of `sys` (balancing and one orthogonal reduction).
    pub fn new(sys: &StateSpace) -> Self {
        let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
        let (ab, t) = crate::balance::balance(sys.a.as_ref());
        let mut h: Vec<f64> = (0..n * n).map(|k| ab[(k / n, k % n)]).collect();
        let mut b: Vec<f64> = (0..n * m)
            .map(|k| sys.b[(k / m, k % m)] / t[k / m])
            .collect();
        let mut c: Vec<f64> = (0..p * n)
            .map(|k| sys.c[(k / n, k % n)] * t[k % n])
            .collect();
        // Householder reflections P = I − τ v vᵀ zeroing column k below its subdiagonal,
        // applied as H ← P H P, B̂ ← P B̂, Ĉ ← Ĉ P.
        let mut v = vec![0.0; n];
        for k in 0..n.saturating_sub(2) {
            let len = n - k - 1;
            let x0 = h[(k + 1) * n + k];
            let alpha = (k + 1..n)
                .map(|i| h[i * n + k] * h[i * n + k])
                .sum::<f64>()
                .sqrt();
            if alpha == 0.0 {
                continue;
            }
            let beta = if x0 >= 0.0 { -alpha } else { alpha };
            for (i, vi) in v[..len].iter_mut().enumerate() {
                *vi = h[(k + 1 + i) * n + k];
            }
            v[0] -= beta;
            let vv: f64 = v[..len].iter().map(|x| x * x).sum();
            if vv == 0.0 {
                continue;
            }
            let tau = 2.0 / vv;
            let v = &v[..len];
            // left: rows k+1.. (columns < k are already zero there)
            for j in k..n {
                let s = tau * (0..len).map(|i| v[i] * h[(k + 1 + i) * n + j]).sum::<f64>();
                for i in 0..len {
                    h[(k + 1 + i) * n + j] -= s * v[i];
                }
            }
            for j in 0..m {
                let s = tau * (0..len).map(|i| v[i] * b[(k + 1 + i) * m + j]).sum::<f64>();
                for i in 0..len {
                    b[(k + 1 + i) * m + j] -= s * v[i];
                }
            }
            // right: columns k+1..
            for row in h.chunks_exact_mut(n).chain(c.chunks_exact_mut(n)) {
                let s = tau * (0..len).map(|i| v[i] * row[k + 1 + i]).sum::<f64>();
                for i in 0..len {
                    row[k + 1 + i] -= s * v[i];
                }
            }
            h[(k + 1) * n + k] = beta;
            for i in k + 2..n {
                h[i * n + k] = 0.0;
            }
        }
        Self {
            h,
            b,
            c,
            d: sys.d.clone(),
            n,
            m,
            p,
        }
    }

    /// `G(z)` into `g` (row-major `p × m`, resized); `false` if `zI − H` is numerically
    /// singular (z at a pole) or the result is not finite.
    pub fn response_into(&self, z: C64, g: &mut Vec<C64>) -> bool {
        let (n, m, p) = (self.n, self.m, self.p);
        // zI − H, row-major; only the Hessenberg part is ever read.
        let mut w = vec![C64::new(0.0, 0.0); n * n];
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                w[i * n + j] = C64::new(-self.h[i * n + j], 0.0);
            }
            w[i * n + i] += z;
        }
        let mut x: Vec<C64> = self.b.iter().map(|&v| C64::new(v, 0.0)).collect();
        for k in 0..n {
            if k + 1 < n && w[(k + 1) * n + k].norm_sqr() > w[k * n + k].norm_sqr() {
                for j in k..n {
                    w.swap(k * n + j, (k + 1) * n + j);
                }
                for j in 0..m {
                    x.swap(k * m + j, (k + 1) * m + j);
                }
            }
            let piv = w[k * n + k];
            if piv.norm_sqr() == 0.0 {
                return false;
            }
            if k + 1 < n {
                let l = w[(k + 1) * n + k] / piv;
                if l.norm_sqr() != 0.0 {
                    for j in k + 1..n {
                        let u = w[k * n + j];
                        w[(k + 1) * n + j] -= l * u;
                    }
                    for j in 0..m {
                        let u = x[k * m + j];
                        x[(k + 1) * m + j] -= l * u;
                    }
                }
            }
        }
        for i in (0..n).rev() {
            let inv = 1.0 / w[i * n + i];
            for j in 0..m {
                let mut s = x[i * m + j];
                for k in i + 1..n {
                    s -= w[i * n + k] * x[k * m + j];
                }
                x[i * m + j] = s * inv;
            }
        }
        g.clear();
        g.extend((0..p * m).map(|ij| {
            let (i, j) = (ij / m, ij % m);
            let mut s = C64::new(self.d[(i, j)], 0.0);
            for k in 0..n {
                s += self.c[i * n + k] * x[k * m + j];
            }
            s
        }));
        g.iter().all(|v| v.re.is_finite() && v.im.is_finite())
    }

    /// `σ_max G(z)`; `None` if `zI − H` is numerically singular (z at a pole).
    fn sigma(&self, z: C64) -> Result<Option<f64>, LtiError> {
        let (m, p) = (self.m, self.p);
        let mut buf = Vec::new();
        if !self.response_into(z, &mut buf) {
            return Ok(None);
        }
        let g = Mat::<C64>::from_fn(p, m, |i, j| buf[i * m + j]);
        let s = if m == 1 || p == 1 {
            // rank one: σ_max is the Euclidean norm
            g.norm_l2()
        } else {
            sigma_max_c(g.as_ref())?
        };
        Ok(Some(s))
    }
}

/// The time domain's frequency range `[0, w_max]` and its search scale: `σ_max` as a function
/// of ω through the fast evaluator (falling back to [`sigma_at`] at a pole).
struct Response<'a> {
    sys: &'a StateSpace,
    fast: HessenbergResponse,
    /// π/dt (discrete) or ∞.
    w_max: f64,
}

impl Response<'_> {
    fn sigma(&self, w: f64) -> Result<f64, LtiError> {
        match self.fast.sigma(self.sys.frequency_point(w))? {
            Some(s) => Ok(s),
            None => sigma_at(self.sys, w),
        }
    }

    /// A local maximum of `σ_max` near `w0` (with `s0 = σ(w0)`) by [`local_peak`] on
    /// `[0, w_max]`: `(ω, σ)` with `σ ≥ s0`, and the range the climb went through.
    fn local_max(&self, w0: f64, s0: f64, h: f64) -> Result<(f64, f64, (f64, f64)), LtiError> {
        local_peak(|w| self.sigma(w), w0, s0, h, self.w_max)
    }
}

/// Outcome of the level-set iteration: the attained lower bound, its frequency, and the
/// level-set interval that contains the peak (for the final polish).
struct LevelSet {
    value: f64,
    peak: f64,
    bracket: Option<(f64, f64)>,
}

/// Number of the best pole-frequency candidates refined by a local maximization.
const REFINED_CANDIDATES: usize = 3;

/// Initial lower bound `(σ, ω)`: σ at the ends of the frequency range and at the pole
/// frequencies (resonances sit near `|λ|` in continuous time, at `arg λ / dt` in discrete),
/// then a local maximization around the best [`REFINED_CANDIDATES`] pole frequencies, with
/// the resonance half-width (`|Re λ|`, resp. `|ln |λ|| / dt`) as the first step. A start
/// within `2·rel_tol` of the peak lets the first level-set test already certify it, so the
/// common case costs a single eigenvalue problem.
fn initial_bound(rsp: &Response<'_>, poles: &[C64]) -> Result<(f64, f64), LtiError> {
    let sys = rsp.sys;
    // (ω, step) of each pole candidate
    let cands: Vec<(f64, f64)> = poles
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| match sys.sample_time {
            SampleTime::Continuous => (z.norm(), z.re.abs()),
            SampleTime::Discrete(dt) => (z.arg().abs() / dt, z.norm().ln().abs() / dt),
        })
        .filter(|(w, _)| w.is_finite())
        .collect();
    let mut scored: Vec<(f64, f64, f64)> = Vec::with_capacity(cands.len());
    for &(w, h) in &cands {
        scored.push((rsp.sigma(w)?, w, h));
    }
    // best first; ties keep the pole order (deterministic)
    scored.sort_by(|x, y| y.0.partial_cmp(&x.0).unwrap_or(std::cmp::Ordering::Equal));
    let (mut best_s, mut best_w) = (f64::NEG_INFINITY, 0.0);
    // frequency ranges already climbed through: a candidate inside one leads to the same peak
    let mut covered: Vec<(f64, f64)> = Vec::new();
    for &(s, w, h) in scored.iter().take(REFINED_CANDIDATES) {
        if covered.iter().any(|&(lo, hi)| lo <= w && w <= hi) {
            continue;
        }
        // a step below 1e-9 of the frequency scale (a pole on the boundary) would stall the
        // climb; above the range it would jump over the peak
        let scale = if rsp.w_max.is_finite() {
            rsp.w_max
        } else {
            w.max(f64::MIN_POSITIVE)
        };
        let h = h.clamp(1e-9 * scale, 0.25 * scale);
        let (w, s, range) = rsp.local_max(w, s, h)?;
        covered.push(range);
        if s > best_s {
            (best_s, best_w) = (s, w);
        }
    }
    // the ends of the frequency range
    let ends: &[f64] = match sys.sample_time {
        SampleTime::Continuous => &[0.0],
        SampleTime::Discrete(dt) => &[0.0, std::f64::consts::PI / dt],
    };
    for &w in ends {
        let s = rsp.sigma(w)?;
        if s > best_s {
            (best_s, best_w) = (s, w);
        }
    }
    // the value kept is evaluated by the reference evaluator
    let mut start = (sigma_at(sys, best_w)?, best_w);
    if !sys.is_discrete() {
        let sd = singular_values(sys.d.as_ref(), "σ(D)")?
            .first()
            .copied()
            .unwrap_or(0.0);
        if sd > start.0 {
            start = (sd, f64::INFINITY);
        }
    }
    Ok(start)
}

/// Level-set iteration from the attained lower bound `start = (σ, ω)`: on the imaginary axis
/// (continuous) or the unit circle (discrete).
fn level_set(sys: &StateSpace, tol: f64, start: (f64, f64)) -> Result<LevelSet, LtiError> {
    let (mut glb, mut wpk) = start;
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

/// Golden-section search for a maximum of `f` on `[lo, hi]`, until the bracket is shorter
/// than `xtol` (or 1e-15 relative) or after `iters` steps.
fn golden_max(
    f: impl Fn(f64) -> Result<f64, LtiError>,
    lo: f64,
    hi: f64,
    xtol: f64,
    iters: usize,
) -> Result<(f64, f64), LtiError> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - r * (b - a);
    let mut x2 = a + r * (b - a);
    let (mut f1, mut f2) = (f(x1)?, f(x2)?);
    for _ in 0..iters {
        if b - a <= xtol.max(1e-15 * b.abs()) {
            break;
        }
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

/// The compressed `2n × 2n` symplectic pencil of the DARE with `Q = −CᵀC`, `S = −CᵀD`,
/// `R = γ²I − DᵀD` (after the structure-preserving scaling), whose unit-circle eigenvalues
/// are the frequencies where γ is a singular value of `G`.
fn level_set_pencil(sys: &StateSpace, gamma: f64) -> Result<(Mat<f64>, Mat<f64>), LtiError> {
    let m = sys.ninputs();
    let (c, d) = (&sys.c, &sys.d);
    let q = -(c.transpose() * c);
    let s = -(c.transpose() * d);
    let r = Mat::<f64>::identity(m, m) * faer::Scale(gamma * gamma) - d.transpose() * d;
    let sc = scale_problem(Data {
        a: sys.a.as_ref(),
        b: sys.b.as_ref(),
        q: q.as_ref(),
        r: r.as_ref(),
        s: s.as_ref(),
    });
    let (mm, ll) = extended_pencil(sc.data(), Domain::Discrete);
    compress(mm, ll, sys.nstates(), m, "H∞ level set (symplectic pencil)")
}

/// Sorted frequencies `ω = θ/dt ∈ [0, π/dt]` with `e^{jθ}` a generalized eigenvalue of the
/// symplectic pencil of the Popov function `γ²I − G(z⁻¹)ᵀG(z)`, i.e. of the DARE pencil with
/// `Q = −CᵀC`, `S = −CᵀD`, `R = γ²I − DᵀD` (see [`crate::riccati::extended_pencil`]).
fn unit_circle_eigenvalues(sys: &StateSpace, gamma: f64, dt: f64) -> Result<Vec<f64>, LtiError> {
    let (mc, lc) = level_set_pencil(sys, gamma)?;
    let pairs = match cayley_eigenvalues(&mc, &lc)? {
        Some(pairs) => pairs,
        None => pencil_eigenvalues(mc, lc)?,
    };
    Ok(circle_frequencies(&pairs, dt, 1e-14))
}

/// Sorted `ω = |arg λ| / dt` of the candidate crossings: pairs with `||α| − |β|| ≤ 1e-5
/// max(|α|, |β|)` (generous, for the reasons given in `imaginary_eigenvalues`), merged when
/// within `dedup` relative (of `max(ω, 1/dt)`).
fn circle_frequencies(pairs: &[(C64, C64)], dt: f64, dedup: f64) -> Vec<f64> {
    let mut w: Vec<f64> = pairs
        .iter()
        .filter(|(al, be)| {
            let (x, y) = (al.norm(), be.norm());
            y > 0.0 && (x - y).abs() <= 1e-5 * x.max(y)
        })
        .map(|(al, be)| (al / be).arg().abs() / dt)
        .collect();
    w.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    w.dedup_by(|x, y| (*x - *y).abs() <= dedup * y.abs().max(1.0 / dt));
    w
}

/// Largest 1-norm condition number of `M ± L` accepted by [`cayley_eigenvalues`]: the
/// eigenvalues of `K` then belong to a pencil within ~`1e8·ε ≈ 1e-8` (relative) of `(M, L)`,
/// three orders below the `1e-5` width of the unit-circle candidate test.
const CAYLEY_MAX_COND: f64 = 1e8;

/// Generalized eigenvalue pairs `(α, β)` of the real pencil `(M, L)` through its Cayley
/// transform: with `s = ±1`,
/// $$K = (M + sL)^{-1}(M - sL),\qquad K v = \mu v \iff M v = \lambda L v,\quad
///   \lambda = s\,rac{1 + \mu}{1 - \mu},$$
/// so the unit circle `|λ| = 1` becomes the imaginary axis `Re μ = 0`, and `(α, β) =
/// (s(1 + μ), 1 − μ)`. The standard eigenvalue problem of `K` costs about a third of the real
/// QZ (with the `Z` accumulation it needs, see [`pencil_eigenvalues`]) on a 68 × 68 pencil.
/// `M + sL` is singular exactly when `λ = −s` is an eigenvalue (γ a singular value at
/// θ = π, resp. 0), so `s` is chosen by the exact 1-norm condition number of `M + sL`; `None`
/// when both exceed [`CAYLEY_MAX_COND`] (the caller then uses the QZ).
fn cayley_eigenvalues(m: &Mat<f64>, l: &Mat<f64>) -> Result<Option<Vec<(C64, C64)>>, LtiError> {
    let n = m.nrows();
    if n == 0 {
        return Ok(Some(Vec::new()));
    }
    let norm1 = |a: &Mat<f64>| {
        (0..a.ncols())
            .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    for sign in [1.0, -1.0] {
        let p = m + l * faer::Scale(sign);
        let lu = p.partial_piv_lu();
        let pinv = faer::linalg::solvers::Solve::solve(&lu, Mat::<f64>::identity(n, n));
        let cond = norm1(&p) * norm1(&pinv);
        if !(cond.is_finite() && cond <= CAYLEY_MAX_COND) {
            continue;
        }
        let k = &pinv * (m - l * faer::Scale(sign));
        let mu = eigenvalues(k.as_ref(), "Cayley transform of the H∞ level-set pencil")?;
        let one = C64::new(1.0, 0.0);
        return Ok(Some(
            mu.iter().map(|&u| ((one + u) * sign, one - u)).collect(),
        ));
    }
    Ok(None)
}

/// Generalized eigenvalue pairs `(α, β)` (`λ = α/β`) of the real pencil `(a, b)` by faer's
/// real double-shift QZ (`b = Q₀R`, Hessenberg–triangular reduction, QZ sweeps), which took
/// less than half the time of the complex QZ on a 68 × 68 pencil (a 34-state closed loop).
/// Only the eigenvalues are needed, but the right transformation `Z` is accumulated anyway:
/// without it faer's real QZ (0.24.4, with or without full `H`, `T` updates) silently stopped
/// at its iteration limit on that pencil, leaving 64 of the 68 pairs at `(0, 0)`, which hid
/// every unit-circle crossing. An unconverged result (a `(0, 0)` pair, impossible for the
/// regular pencils here, or a non-finite one) falls back to the complex QZ. Both are
/// backward stable, so the computed eigenvalues are those of a pencil within rounding of
/// `(a, b)`.
fn pencil_eigenvalues(a: Mat<f64>, b: Mat<f64>) -> Result<Vec<(C64, C64)>, LtiError> {
    use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
    use faer::linalg::gevd::{gen_hessenberg, qz_real, ComputeEigenvectors};
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    check_finite("H∞ level-set pencil", a.as_ref())?;
    check_finite("H∞ level-set pencil", b.as_ref())?;
    // triangular b, the precondition of the Hessenberg–triangular reduction
    let qr = b.qr();
    let mut s = qr.compute_Q().transpose() * &a;
    let mut t = qr.R().to_owned();
    for j in 0..n {
        for i in j + 1..n {
            t[(i, j)] = 0.0;
        }
    }
    let hess_params: gen_hessenberg::GeneralizedHessenbergParams = faer::Auto::<f64>::auto();
    let mut schur_params: faer::linalg::gevd::GeneralizedSchurParams = faer::Auto::<f64>::auto();
    // the unblocked double-shift sweep is much faster than faer's blocked (multishift)
    // QZ at these sizes (see `crate::schur::qz`)
    schur_params.blocking_threshold = schur_params.blocking_threshold.max(400);
    let mut buf = MemBuffer::new(StackReq::any_of(&[
        gen_hessenberg::generalized_hessenberg_scratch::<f64>(n, hess_params),
        qz_real::hessenberg_to_qz_scratch::<f64>(n, faer::Par::Seq, schur_params),
    ]));
    let stack = MemStack::new(&mut buf);
    let mut z = Mat::<f64>::identity(n, n);
    gen_hessenberg::generalized_hessenberg(
        s.as_mut(),
        t.as_mut(),
        None,
        Some(z.as_mut()),
        faer::Par::Seq,
        stack,
        hess_params,
    );
    let mut re = faer::Col::<f64>::full(n, f64::NAN);
    let mut im = faer::Col::<f64>::full(n, f64::NAN);
    let mut beta = faer::Col::<f64>::full(n, f64::NAN);
    qz_real::hessenberg_to_qz(
        s.as_mut(),
        t.as_mut(),
        None,
        Some(z.as_mut()),
        re.as_mut(),
        im.as_mut(),
        beta.as_mut(),
        ComputeEigenvectors::No,
        faer::Par::Seq,
        schur_params,
        stack,
    );
    let pairs: Vec<(C64, C64)> = (0..n)
        .map(|i| (C64::new(re[i], im[i]), C64::new(beta[i], 0.0)))
        .collect();
    let converged = pairs.iter().all(|(al, be)| {
        al.re.is_finite()
            && al.im.is_finite()
            && be.re.is_finite()
            && (al.norm() > 0.0 || be.norm() > 0.0)
    });
    if converged {
        return Ok(pairs);
    }
    let f = crate::schur::qz(
        crate::dense::to_complex(a.as_ref()).as_ref(),
        crate::dense::to_complex(b.as_ref()).as_ref(),
    )?;
    Ok(f.pairs())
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
    // The poles serve both the stability check and the initial candidates.
    let poles = sys.poles()?;
    require_stable_poles(sys, &poles)?;
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    if n == 0 || m == 0 || p == 0 {
        let sd = singular_values(sys.d.as_ref(), "σ(D)")?
            .first()
            .copied()
            .unwrap_or(0.0);
        return Ok(HinfNorm {
            value: sd,
            peak_frequency: if sys.is_discrete() {
                0.0
            } else {
                f64::INFINITY
            },
            rounding: f64::EPSILON,
        });
    }
    let rsp = Response {
        sys,
        fast: HessenbergResponse::new(sys),
        w_max: match sys.sample_time {
            SampleTime::Continuous => f64::INFINITY,
            SampleTime::Discrete(dt) => std::f64::consts::PI / dt,
        },
    };
    let start = initial_bound(&rsp, &poles)?;
    let ls = level_set(sys, rel_tol, start)?;
    let (mut value, mut peak) = (ls.value, ls.peak);
    // Golden-section polish inside the last level-set interval around the peak (only ever
    // raising the attained lower bound).
    if let Some((lo, hi)) = ls.bracket.filter(|(lo, hi)| hi > lo) {
        let (w, _) = golden_max(|w| rsp.sigma(w), lo, hi, 0.0, 80)?;
        let s = sigma_at(sys, w)?;
        if s > value {
            value = s;
            peak = w;
        }
    }
    Ok(HinfNorm {
        value,
        peak_frequency: peak,
        rounding: sigma_rounding(sys, peak)?,
    })
}

/// First-order estimate of the relative error of `σ = σ_max G` at `ω` caused by rounding:
/// with `G = C̃ R B̃ + D`, `R = (zI − Ã)⁻¹`, on the power-of-two balanced realization
/// `(Ã, B̃, C̃) = (T⁻¹AT, T⁻¹B, CT)` (exact, and the coordinates the computations work in),
/// and `u`, `v` the singular vectors of `σ`, a perturbation `(δA, δB, δC, δD)` moves `σ` by
/// `Re uᴴ(C̃R δA RB̃ + δC RB̃ + C̃R δB + δD)v` to first order. A backward error bounded
/// componentwise, `|δX| ≤ n ε |X|` (the LU of `zI − Ã` with modest growth; the level-set
/// eigenvalue problems are backward stable in norm but see the same data), then gives
/// (Skeel's componentwise condition)
/// $$\frac{|\delta\sigma|}{\sigma} \lesssim \frac{n\varepsilon}{\sigma}\, \bigl(|r|^\top
///   |\tilde A|\, |q| + |r|^\top |\tilde B|\, |v| + |u|^\top |\tilde C|\, |q| + |u|^\top |D|\,
///   |v|\bigr),\qquad q = R\tilde B v,\quad r = R^{H} \tilde C^\top u.$$
/// An estimate (first order, at the peak only), not a rigorous bound: on the seven COMPleib
/// loops checked against 50-digit evaluations (`tests/data/gen_hinf_norm_golden.py`) it
/// exceeded the level-set value's actual error by 5 to 300 times (the normwise version
/// `‖Ã‖‖q‖‖r‖` by up to 10⁴ more). At `ω = ∞` (`σ = σ_max D`) it is `ε`; for `σ = 0`, 0.
pub fn sigma_rounding(sys: &StateSpace, omega: f64) -> Result<f64, LtiError> {
    let n = sys.nstates();
    if n == 0 || omega.is_infinite() || sys.ninputs() == 0 || sys.noutputs() == 0 {
        return Ok(f64::EPSILON);
    }
    let (bal, _) = crate::balance::balance_states(sys);
    let z = sys.frequency_point(omega);
    let m = Mat::<C64>::from_fn(n, n, |i, j| {
        let a = C64::new(-bal.a[(i, j)], 0.0);
        if i == j {
            a + z
        } else {
            a
        }
    });
    let lu = m.partial_piv_lu();
    let bc = crate::dense::to_complex(bal.b.as_ref());
    let x = faer::linalg::solvers::Solve::solve(&lu, bc.as_ref());
    let g =
        crate::dense::to_complex(bal.c.as_ref()) * &x + crate::dense::to_complex(bal.d.as_ref());
    if !g.is_all_finite() {
        return Ok(f64::INFINITY);
    }
    let svd = g.svd().map_err(|e| LtiError::Decomposition {
        what: "singular vectors of a frequency response",
        detail: format!("SVD: {e:?}"),
    })?;
    let sigma = svd.S().column_vector()[0].re;
    if sigma == 0.0 {
        return Ok(0.0);
    }
    let (u, v) = (svd.U().col(0), svd.V().col(0));
    let q = &x * v;
    let ctu = crate::dense::to_complex(bal.c.transpose()) * u;
    let r = faer::linalg::solvers::Solve::solve_adjoint(&lu, ctu.as_mat());
    let abs = |c: C64| c.norm();
    // |x|ᵀ |M| |y| for a real matrix M and complex vectors given by index
    let bilinear = |mat: &Mat<f64>, x: &dyn Fn(usize) -> f64, y: &dyn Fn(usize) -> f64| {
        (0..mat.nrows())
            .map(|i| {
                x(i) * (0..mat.ncols())
                    .map(|j| mat[(i, j)].abs() * y(j))
                    .sum::<f64>()
            })
            .sum::<f64>()
    };
    let (qa, ra) = (|j: usize| abs(q[j]), |i: usize| abs(r[(i, 0)]));
    let (ua, va) = (|i: usize| abs(u[i]), |j: usize| abs(v[j]));
    let sum = bilinear(&bal.a, &ra, &qa)
        + bilinear(&bal.b, &ra, &va)
        + bilinear(&bal.c, &ua, &qa)
        + bilinear(&bal.d, &ua, &va);
    Ok(n as f64 * f64::EPSILON * sum / sigma)
}

/// [`StateSpace::require_stable`] from already computed poles (same error).
fn require_stable_poles(sys: &StateSpace, poles: &[C64]) -> Result<(), LtiError> {
    let (ok, measure, allowed, value) = if sys.is_discrete() {
        let r = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
        (r < 1.0, "spectral radius of A", "< 1", r)
    } else {
        let a = poles.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        (a < 0.0, "spectral abscissa of A", "< 0", a)
    };
    if ok {
        Ok(())
    } else {
        Err(LtiError::Unstable {
            operation: "hinf_norm",
            measure,
            value,
            allowed,
        })
    }
}

#[cfg(test)]
#[path = "../benches/data/closed_loop_34.rs"]
mod closed_loop_34;

#[cfg(test)]
mod tests {
    use super::*;

    use super::closed_loop_34::closed_loop_34;

    // Reference: 0.8111274612969211, the value of the previous algorithm (bilinear first
    // pass, unit-circle pencil, golden polish; commit a05f7fc), also the file's
    // `closed_loop_norm`. Both values are attained σ within a factor (1 + 2·rel_tol) of the
    // norm, so they agree to 2·rel_tol = 2e-9 relative.
    #[test]
    fn closed_loop_34_norm_matches_the_reference() {
        let sys = closed_loop_34();
        let h = hinf_norm(&sys, 1e-9).unwrap();
        let reference = 0.811_127_461_296_921_1;
        assert!(
            (h.value - reference).abs() <= 2e-9 * reference,
            "{} vs {reference}",
            h.value
        );
        // The value is attained at the reported frequency (reference evaluator).
        let at_peak = sigma_at(&sys, h.peak_frequency).unwrap();
        assert!((at_peak - h.value).abs() <= 1e-14 * h.value);
        // Independent lower bounds: a uniform grid of 4001 points on [0, π/dt] may not exceed
        // the certified upper bound (1 + 2·rel_tol)·value. The grid spacing 0.157 rad/s is
        // small against the peak's half-width (|ln|λ||/dt ≈ 2 rad/s of its pole), so its
        // maximum, at the peak, is within (0.08/2)²/2 ≈ 1e-3 of the norm.
        let nyq = std::f64::consts::PI / 0.005;
        let (mut gmax, mut gw) = (0.0, 0.0);
        for k in 0..=4000 {
            let w = nyq * k as f64 / 4000.0;
            let s = sigma_at(&sys, w).unwrap();
            if s > gmax {
                (gmax, gw) = (s, w);
            }
        }
        assert!(gmax <= (1.0 + 2e-9) * h.value, "grid {gmax} > {}", h.value);
        assert!(gmax >= (1.0 - 1e-3) * h.value, "grid {gmax} vs {}", h.value);
        assert!((gw - h.peak_frequency).abs() <= nyq / 4000.0);
    }

    // Reference: the equilibrated dense solve `sigma_at`. The Hessenberg realization is an
    // exact balancing plus an orthogonal similarity, both backward stable, so the two agree
    // to a modest multiple of ε·n relative on this well-conditioned loop (1e-12).
    #[test]
    fn hessenberg_response_matches_the_dense_solve() {
        let sys = closed_loop_34();
        let fast = HessenbergResponse::new(&sys);
        let nyq = std::f64::consts::PI / 0.005;
        for k in 0..=200 {
            let w = nyq * k as f64 / 200.0;
            let s = fast.sigma(sys.frequency_point(w)).unwrap().unwrap();
            let r = sigma_at(&sys, w).unwrap();
            assert!((s - r).abs() <= 1e-12 * r, "ω = {w}: {s} vs {r}");
        }
    }

    // Reference: the complex QZ with Schur vectors (`crate::schur::qz`). At γ = 0.5 < ‖G‖∞
    // the level set of the closed loop has 8 crossings in [0, π/dt]; the Cayley transform and
    // the real QZ must find the same frequencies (1e-9 relative: backward-stable methods on a
    // pencil whose unit-circle eigenvalues are simple). Regression: faer's real QZ without
    // `Z` stopped unconverged and left (0, 0) pairs, so no crossing was ever found.
    #[test]
    fn level_set_pencil_eigenvalues_agree_with_the_complex_qz() {
        let sys = closed_loop_34();
        let dt = 0.005;
        let (mc, lc) = level_set_pencil(&sys, 0.5).unwrap();
        let qz = crate::schur::qz(
            crate::dense::to_complex(mc.as_ref()).as_ref(),
            crate::dense::to_complex(lc.as_ref()).as_ref(),
        )
        .unwrap();
        let reference = circle_frequencies(&qz.pairs(), dt, 1e-6);
        assert_eq!(reference.len(), 8, "{reference:?}");
        let real = pencil_eigenvalues(mc.clone(), lc.clone()).unwrap();
        assert!(real.iter().all(|(a, b)| a.norm() > 0.0 || b.norm() > 0.0));
        let cayley = cayley_eigenvalues(&mc, &lc)
            .unwrap()
            .expect("well conditioned");
        for (name, pairs) in [("real QZ", real), ("Cayley", cayley)] {
            let w = circle_frequencies(&pairs, dt, 1e-6);
            assert_eq!(w.len(), reference.len(), "{name}: {w:?} vs {reference:?}");
            for (x, y) in w.iter().zip(&reference) {
                assert!((x - y).abs() <= 1e-9 * y, "{name}: {x} vs {y}");
            }
        }
    }

    // Reference: 0.8111274612969211 as above. From a poor start (σ = 0.5, far below the
    // peak) the unit-circle iteration alone must climb to the norm: the pencil test, not the
    // start, certifies the result.
    #[test]
    fn unit_circle_iteration_recovers_from_a_poor_start() {
        let sys = closed_loop_34();
        let ls = level_set(&sys, 1e-9, (sigma_at(&sys, 0.0).unwrap(), 0.0)).unwrap();
        let reference = 0.811_127_461_296_921_1;
        assert!(
            ls.value <= (1.0 + 2e-9) * reference && ls.value >= (1.0 - 2e-9) * reference,
            "{} vs {reference}",
            ls.value
        );
    }
}
