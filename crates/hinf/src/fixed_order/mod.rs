//! Fixed-order, multi-model H∞ synthesis (`hinfstruct`): one discrete controller of chosen
//! order `k ≥ 0` for a set of generalized plants,
//! $$ \min_{K \text{ of order } k}\ \max_{i = 1\ldots N} \|F_l(P_i, K)\|_\infty
//!    \quad\text{subject to every } F_l(P_i, K) \text{ stable}, $$
//! by the method of HIFOO (Burke, Henrion, Lewis & Overton, "HIFOO — a MATLAB package for
//! fixed-order controller design and H∞ optimization", IFAC ROCOND 2006; Gumussoy et al.
//! 2009 for the multi-model version):
//!
//! 1. **Starts** ([`starts`]): every plant's full-order [`crate::hinfsyn()`] controller
//!    reduced to order `k` by balanced truncation, controllers given by the caller, and
//!    seeded random controllers; all in balanced coordinates.
//! 2. **Stabilization** (only from a start that does not stabilize every plant): minimize
//!    the largest closed-loop spectral radius `max_i ρ(A_cl,i)` until it is below
//!    `1 − min_stability_margin`.
//! 3. **H∞ phase**: minimize `f(K) = max_i ‖F_l(P_i, K)‖∞` (`+∞` where a loop is unstable) by
//!    BFGS with a weak Wolfe line search ([`bfgs`], Lewis–Overton 2013), with the exact
//!    gradient of the active plant's norm from the singular vectors at its peak frequency
//!    ([`closed_loop`]). The run stops on HANSO's optimality measure: the norm of the
//!    smallest vector in the convex hull of the gradients at nearby iterates
//!    ([`min_norm`]), reported with the result.
//!
//! **Evaluation.** Inside the optimizer each plant's peak is *located* by a search from the
//! closed-loop pole angles on the modal form of `A_cl` ([`modal`]; the eigendecomposition
//! also decides stability), and *valued* with its gradient by one dense solve at the argmax —
//! a fraction of the cost of the level-set `lti::hinf_norm` (an eigenproblem of twice the
//! size, a pole scan and a polish). The end of every run is certified by `lti::hinf_norm`;
//! a peak the search missed joins that start's candidate frequencies and the run restarts
//! (as it does after a failed line search, with a fresh inverse Hessian; the restarts share
//! the start's budget of [`HinfstructOptions::max_iterations`]).
//! A trial point of the line search only has to be shown above the Armijo threshold
//! ([`bfgs`]'s bounded evaluation): the dense `σ` of the last active plant at its last peak
//! frequency, or the first plant found above it, rejects it without valuing the others.
//!
//! **Race.** The starts run in rounds of [`HinfstructOptions::race_iterations`] iterations
//! of the H∞ phase; after each round only those within [`HinfstructOptions::race_ratio`] of
//! the best (by certified `f`, a finished start counting with its final `f`) go on. Every
//! start is judged after the same number of iterations, restarts included: when a start
//! that restarted outside the rounds set the bar with its final `f`, it dropped starts that
//! would have won (seed 0 of the 4-plant, order-4 harmonic design, BENCHMARKS.md session 9).
//! BFGS is resumable ([`bfgs::Bfgs`]), so a survivor follows exactly the iterates it would
//! follow without the race, and the race only changes the result when it drops the start
//! that would have won.
//!
//! Starts run in parallel on rayon's current pool; each is sequential and deterministic,
//! results are collected in start order and the best is chosen with ties to the first, so
//! the controller has the same bits for any number of threads. The winner is verified on
//! every plant independently of the optimizer: the loop is closed by lti's general LFT (with
//! the plant's `D₂₂`), its poles must lie inside the unit circle and its norm is recomputed
//! by `lti::hinf_norm` at relative accuracy 1e-10.
//!
//! Continuous plants are optimized in the continuous controller's own parameters (as HIFOO
//! does): not through a Tustin map of the plants, whose `D₂₂ ≠ 0` made the optimizer's
//! loop-shifted parameters reach infinite continuous gains at a finite point (COMPleib HE4,
//! static feedback: γ = 128 against HIFOO's 22.84, session 11). Only the measures of
//! stability and the peak search use the Cayley picture of the loop ([`closed_loop`]'s
//! docs, [`modal`]).
//!
//! ```
//! use hinf::{hinfstruct, weighted, HinfstructOptions};
//! use lti::{Mat, SampleTime, StateSpace, TransferFunction};
//! let t = SampleTime::Discrete(0.05);
//! let wy = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 2.0), t).unwrap();
//! let wu = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| 0.5), t).unwrap();
//! // two plants: a resonance whose gain differs by 30 %
//! let plants: Vec<_> = [0.3, 0.4]
//!     .iter()
//!     .map(|&b| {
//!         let g = TransferFunction::siso(vec![b, 0.1], vec![1.0, -1.5, 0.8], t).unwrap();
//!         weighted(&g.to_ss().unwrap(), &wy, &wu).unwrap()
//!     })
//!     .collect();
//! let r = hinfstruct(&plants, 1, &HinfstructOptions::default()).unwrap();
//! assert_eq!(r.controller.nstates(), 1);
//! assert!(r.plants.iter().all(|p| p.spectral_radius < 1.0 && p.closed_loop_norm <= r.gamma));
//! ```
#![allow(non_snake_case)]

pub mod bfgs;
pub mod closed_loop;
pub mod controller;
pub mod h2_cost;
pub mod h2_design;
pub mod min_norm;
pub mod modal;
pub mod orders;
pub mod starts;
pub mod status;

use crate::plant::GeneralizedPlant;
use crate::HinfError;
use bfgs::{minimize, Settings, Stop};
use closed_loop::AffineLoop;
use controller::{shift_feedthrough, Shape};
use faer::Mat;
use lti::{hinf_norm, StateSpace};
use modal::ModalLoop;
pub use orders::{hinfstruct_above, hinfstruct_orders};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
pub use starts::StartKind;
pub use status::StopStatus;

/// Options of [`hinfstruct()`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HinfstructOptions {
    /// Seeded random starts (default 5; HIFOO's default is 3). On the harmonic design's five
    /// cases over seeds 0–7, 3 random starts left the worst γ up to 24× the median (a seed
    /// was a lottery); 5 bring every case within 1.33× for about 20 % more time, since the
    /// race drops most extra starts early (crates/hinf/BENCHMARKS.md, session 9).
    pub random_starts: usize,
    /// Seed of the random starts (default 0).
    pub seed: u64,
    /// Start from each plant's full-order H∞ controller reduced to the order (default on).
    pub reduced_starts: bool,
    /// BFGS iterations per phase and start, restarts included (default 1000, HANSO's and
    /// HIFOO's `maxit`; 500 until session 11, when static output feedback on COMPleib HE4
    /// ended at the limit 2.3 % above HIFOO's 22.84, and at 1000 1.0 % above; the harmonic
    /// cases' γ fell by 0.2–20 % for 1.3–1.9× the time, BENCHMARKS.md).
    pub max_iterations: usize,
    /// Stop when the optimality measure is below `opt_tol · max(1, f)` (default 1e-6,
    /// HANSO's `normtol`).
    pub opt_tol: f64,
    /// Stop after 15 iterations with a relative decrease of `f` below this (default 1e-10).
    pub f_tol: f64,
    /// Race the starts (default 50; 0: no race, every start to its end): after every round
    /// of `max(race_iterations, 2·p)` iterations of the H∞ phase (`p` = number of
    /// controller parameters, `(n_u + k)(n_y + k)`), only the starts within
    /// [`race_ratio`](Self::race_ratio) of the best go on. BFGS needs of the order of `p`
    /// iterations to learn the curvature, and a start is not judged before. On the harmonic
    /// cases (BENCHMARKS.md, session 7) rounds of 50 dropped the winner at k = 6 (p = 49)
    /// but not at k = 2, 4; rounds of 25 dropped it at k = 4 (p = 25).
    pub race_iterations: usize,
    /// A start goes on after a round of the race when its certified `f` is at most this
    /// times the best (default 1.5, ≥ 1).
    pub race_ratio: f64,
    /// Relative radius of the iterates whose gradients enter the optimality measure
    /// (default 1e-4, HANSO's `evaldist`).
    pub sample_radius: f64,
    /// Relative accuracy of the H∞ norms inside the optimization (default 1e-9; the
    /// result is verified at 1e-10).
    pub norm_tol: f64,
    /// Every closed loop must have spectral radius ≤ `1 − min_stability_margin`
    /// (default 1e-6: strictly stable, not marginally).
    pub min_stability_margin: f64,
}

impl Default for HinfstructOptions {
    fn default() -> Self {
        Self {
            random_starts: 5,
            seed: 0,
            reduced_starts: true,
            max_iterations: 1000,
            opt_tol: 1e-6,
            f_tol: 1e-10,
            race_iterations: 50,
            race_ratio: 1.5,
            sample_radius: 1e-4,
            norm_tol: 1e-9,
            min_stability_margin: 1e-6,
        }
    }
}

impl HinfstructOptions {
    /// Reject out-of-range options, naming the option and the allowed range.
    pub fn validate(&self) -> Result<(), HinfError> {
        let bad = |name: &str, value: String, allowed: &str| {
            Err(HinfError::invalid_option(name, value, allowed))
        };
        if self.max_iterations == 0 {
            return bad("max_iterations", "0".into(), ">= 1");
        }
        if !(self.race_ratio.is_finite() && self.race_ratio >= 1.0) {
            return bad("race_ratio", self.race_ratio.to_string(), ">= 1 (finite)");
        }
        for (name, v, lo, hi) in [
            ("opt_tol", self.opt_tol, 0.0, 1.0),
            ("f_tol", self.f_tol, 0.0, 1.0),
            ("sample_radius", self.sample_radius, 0.0, 1.0),
            ("min_stability_margin", self.min_stability_margin, 0.0, 0.5),
        ] {
            if !(v.is_finite() && v >= lo && v < hi) {
                return bad(name, v.to_string(), &format!("in [{lo}, {hi})"));
            }
        }
        if !(self.norm_tol.is_finite() && (1e-14..=1e-3).contains(&self.norm_tol)) {
            return bad("norm_tol", self.norm_tol.to_string(), "in [1e-14, 1e-3]");
        }
        Ok(())
    }
}

/// The verified closed loop of one plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlantResult {
    /// An upper estimate of `‖F_l(P_i, K)‖∞`: lti's level-set value (relative accuracy
    /// 1e-10) times `1 + rounding`.
    pub closed_loop_norm: f64,
    /// Where it peaks (rad/s).
    pub peak_frequency: f64,
    /// Largest closed-loop pole modulus (continuous plants: `exp` of the spectral abscissa,
    /// so that `< 1` means stable in both cases).
    pub spectral_radius: f64,
    /// Discrete: `1 − spectral_radius`. Continuous: the relative margin
    /// `−max Re λ / max |λ|` (at least 1e-8 on a verified loop unless the plant forces less).
    pub stability_margin: f64,
    /// lti's estimate of the relative error rounding puts on the level-set value
    /// (`lti::HinfNorm::rounding`; NaN for an unstable loop).
    pub rounding: f64,
}

/// What one start gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartReport {
    pub kind: StartKind,
    /// `max_i ‖F_l(P_i, K)‖∞` at the end of the run (`∞` if it never stabilized every plant).
    pub gamma: f64,
    /// Largest closed-loop spectral radius at the end of the stabilization phase.
    pub spectral_radius: f64,
    pub iterations: usize,
    pub evaluations: usize,
    pub optimality: f64,
    /// Why the H∞ phase stopped (or why the start failed).
    pub stop: StopStatus,
}

/// Result of [`hinfstruct()`].
#[derive(Debug, Clone)]
pub struct HinfstructResult {
    /// `u = K y`, order `k`, the plants' sample time.
    pub controller: StateSpace,
    /// `max_i ‖F_l(P_i, K)‖∞`, verified.
    pub gamma: f64,
    /// Each plant's verified closed loop, in the order given.
    pub plants: Vec<PlantResult>,
    /// Index into `starts` of the start that won.
    pub winning_start: usize,
    pub starts: Vec<StartReport>,
    /// BFGS iterations of the winner (both phases).
    pub iterations: usize,
    /// HANSO's optimality measure at the winner's last iterate (absolute; compare with γ).
    pub optimality: f64,
    /// How the winner's optimization ended ([`StopStatus::converged`]: whether by a
    /// convergence test).
    pub status: StopStatus,
    /// Starts that could not be built, and why.
    pub notes: Vec<String>,
}

/// Check that the plants form one problem: discrete, the same sample time, partition and
/// signal sizes, and the same `D₂₂` (the loop transformation of [`controller`] is shared).
fn check_plants(plants: &[GeneralizedPlant]) -> Result<(), HinfError> {
    let Some(p0) = plants.first() else {
        return Err(HinfError::PlantSet {
            reason: "no plant given: need at least one".into(),
        });
    };
    let d22 = p0.blocks().d22;
    for (i, p) in plants.iter().enumerate().skip(1) {
        let mismatch = |what: &str, a: String, b: String| {
            Err(HinfError::PlantSet {
                reason: format!("plant {i} has {what} {a} but plant 0 has {b}"),
            })
        };
        if p.sys.sample_time != p0.sys.sample_time {
            return mismatch(
                "sample time",
                format!("{:?}", p.sys.sample_time),
                format!("{:?}", p0.sys.sample_time),
            );
        }
        for (what, a, b) in [
            ("nmeas =", p.nmeas, p0.nmeas),
            ("ncon =", p.ncon, p0.ncon),
            ("nw (exogenous inputs) =", p.nw(), p0.nw()),
            ("nz (performance outputs) =", p.nz(), p0.nz()),
        ] {
            if a != b {
                return mismatch(what, a.to_string(), b.to_string());
            }
        }
        let dd = &p.blocks().d22 - &d22;
        if dd.norm_max() > 0.0 {
            return mismatch(
                "a different D22 (max difference",
                format!("{:e})", dd.norm_max()),
                "another; a common D22 is needed (e.g. strictly proper models)".into(),
            );
        }
    }
    Ok(())
}

/// One plant's located peak: `(value, ω, gradient)` (gradient `None`: the loop is unstable;
/// empty: only known to be at or above the bound of a bounded evaluation).
type Located = (f64, f64, Option<Vec<f64>>);

/// What a run's evaluations tell its next ones (only the cost depends on it, never a value):
/// the last active plant, evaluated first, and every plant's last peak frequency.
struct Hint {
    first: usize,
    omega: Vec<f64>,
}

impl Hint {
    fn new(plants: usize) -> Self {
        Self {
            first: 0,
            omega: vec![f64::NAN; plants],
        }
    }
}

/// The two objectives over all loops; `(f, ∇f)` of the active (first maximal) plant.
struct Objective<'a> {
    loops: &'a [AffineLoop],
    shape: Shape,
    norm_tol: f64,
    min_margin: f64,
}

impl Objective<'_> {
    /// The plants in the order of evaluation: `first` (the last active one: the likeliest to
    /// exceed a bound), then the others in their order.
    fn order(&self, first: usize) -> impl Iterator<Item = usize> {
        let first = first.min(self.loops.len() - 1);
        std::iter::once(first).chain((0..self.loops.len()).filter(move |&i| i != first))
    }

    /// `max_i value(i)` over the plants from `first` on, ties to the lowest index (the same
    /// as visiting them in order), with [`bfgs`]'s bounded evaluation: the first value at or
    /// above `bound`, or NaN, ends it and is returned without its gradient. Also the plant
    /// that decided it (the next evaluation's `first`).
    fn max_over_plants(
        &self,
        first: usize,
        bound: f64,
        mut value: impl FnMut(usize) -> Result<(f64, Vec<f64>), HinfError>,
    ) -> Result<(f64, Vec<f64>, usize), HinfError> {
        let mut best: Option<(usize, f64, Vec<f64>)> = None;
        for i in self.order(first) {
            let (v, g) = value(i)?;
            if v.is_nan() || v >= bound {
                return Ok((v, Vec::new(), i));
            }
            if best
                .as_ref()
                .is_none_or(|b| v > b.1 || (v == b.1 && i < b.0))
            {
                best = Some((i, v, g));
            }
        }
        let (i, v, g) = best.expect("at least one plant");
        Ok((v, g, i))
    }

    /// `(max_i ρ(A_cl,i), gradient)` with [`bfgs`]'s bounded evaluation: the first plant
    /// with `ρ_i ≥ bound` ends it (the hint's `first` is updated to the active plant).
    fn spectral_radius(
        &self,
        x: &[f64],
        bound: f64,
        hint: &mut Hint,
    ) -> Result<(f64, Vec<f64>), HinfError> {
        let kh = self.shape.khat(x);
        let (r, g, i) = self.max_over_plants(hint.first, bound, |i| {
            self.loops[i].spectral_radius(&self.loops[i].close(&kh))
        })?;
        hint.first = i;
        Ok((r, g))
    }

    /// `(f, ∇f)` with each plant's peak located by the modal search from its pole angles
    /// and the frequencies `extra[i]` ([`modal`]), valued by a dense solve there; lti's
    /// level-set `hinf_norm` where the modal form is untrustworthy (its value at the argmax
    /// disagrees with the dense one by more than 1e-6). A lower bound of the true `f` when a
    /// peak is missed, which [`Objective::certify`] detects.
    ///
    /// [`bfgs`]'s bounded evaluation: any attained `σ_max T_i(e^{jω dt})` is a lower bound of
    /// `f` (of the norm when the loop is stable; `f = ∞` otherwise), so the dense `σ` of the
    /// last active plant at its last peak frequency (one solve, no eigenvalues) can already
    /// reach `bound`; otherwise the plants are evaluated, that one first, and the first at or
    /// above `bound` (or unstable) ends it.
    fn hinf(
        &self,
        x: &[f64],
        extra: &[Vec<f64>],
        bound: f64,
        hint: &mut Hint,
    ) -> Result<(f64, Vec<f64>), HinfError> {
        let kh = self.shape.khat(x);
        let first = hint.first.min(self.loops.len() - 1);
        let w = hint.omega[first];
        if bound.is_finite() && w.is_finite() {
            let lp = &self.loops[first];
            let cl = lp.close(&kh);
            if cl.a.is_all_finite() {
                if let Ok(s) = lp.sigma(&cl, w) {
                    if s >= bound {
                        return Ok((s, Vec::new()));
                    }
                }
            }
        }
        let mut unstable = false;
        let (v, g, i) = self.max_over_plants(first, bound, |i| {
            let (v, w, g) = self.located(i, &kh, &extra[i], bound)?;
            let Some(g) = g else {
                unstable = true;
                return Ok((f64::INFINITY, Vec::new()));
            };
            if v < bound {
                hint.omega[i] = w;
            }
            Ok((v, g))
        })?;
        // an unstable loop has no peak frequency to pre-check at: the hint stays with the
        // last plant that had one
        if !unstable {
            hint.first = i;
        }
        Ok((v, g))
    }

    /// Plant `i`'s `(‖T_i‖∞ estimate, ω, gradient)` at `K̂ = kh` ([`Objective::hinf`]);
    /// `(∞, NaN, None)` for an unstable loop. With a finite `bound` the peak search may end
    /// at the first attained `σ ≥ bound` (dense-checked like the peak).
    fn located(
        &self,
        i: usize,
        kh: &Mat<f64>,
        extra: &[f64],
        bound: f64,
    ) -> Result<Located, HinfError> {
        let lp = &self.loops[i];
        let unstable = (f64::INFINITY, f64::NAN, None);
        let cl = lp.close(kh);
        if !cl.a.is_all_finite() {
            return Ok(unstable);
        }
        let modal = ModalLoop::new(&cl, lp.domain(), lp.partition());
        let rho = match &modal {
            Some(m) => m.spectral_radius(),
            None => lp.radius(&cl.a).ok_or(HinfError::EigenFailure)?,
        };
        if !(rho < 1.0 && rho <= 1.0 - self.min_margin) {
            return Ok(unstable);
        }
        let located = match &modal {
            Some(m) => {
                let (w, s_modal) = m.peak(extra, bound);
                let (s, g) = lp.peak_gradient(&cl, w)?;
                let trusted = (s - s_modal).abs() <= 1e-6 * s;
                if trusted && s_modal >= bound && s < bound {
                    // the search stopped on a modal value the dense one puts just below the
                    // bound: search on to the end
                    let (w, s_modal) = m.peak(extra, f64::INFINITY);
                    let (s, g) = lp.peak_gradient(&cl, w)?;
                    ((s - s_modal).abs() <= 1e-6 * s).then_some((s, w, g))
                } else {
                    trusted.then_some((s, w, g))
                }
            }
            None => None,
        };
        let (s, w, g) = match located {
            Some(swg) => swg,
            None => {
                let Some(pk) = lp.hinf(&cl, self.norm_tol)? else {
                    return Ok(unstable);
                };
                let (s, g) = lp.peak_gradient(&cl, pk.omega)?;
                (s, pk.omega, g)
            }
        };
        Ok((s, w, Some(g)))
    }

    /// Each plant's `(‖T_i‖∞ estimate, gradient)` in order; `(∞, None)` for an unstable loop
    /// (the plants after it are not evaluated).
    fn peaks(&self, x: &[f64], extra: &[Vec<f64>]) -> Result<Vec<Located>, HinfError> {
        let kh = self.shape.khat(x);
        let mut out = Vec::with_capacity(self.loops.len());
        for (i, e) in extra.iter().enumerate().take(self.loops.len()) {
            let l = self.located(i, &kh, e, f64::INFINITY)?;
            let unstable = l.2.is_none();
            out.push(l);
            if unstable {
                break;
            }
        }
        Ok(out)
    }

    /// Certify the located peaks at `x` by lti's level-set `hinf_norm`: a plant whose norm
    /// exceeds its located peak by more than the norm tolerance gets the certified peak
    /// frequency added to `extra[i]`. Returns the certified `f` and whether a peak was missed.
    fn certify(&self, x: &[f64], extra: &mut [Vec<f64>]) -> Result<(f64, bool), HinfError> {
        let located = self.peaks(x, extra)?;
        if located.len() < self.loops.len() || located.iter().any(|(_, _, g)| g.is_none()) {
            return Ok((f64::INFINITY, false));
        }
        let kh = self.shape.khat(x);
        let (mut f, mut missed) = (0.0f64, false);
        for (i, lp) in self.loops.iter().enumerate() {
            let Some(pk) = lp.hinf(&lp.close(&kh), self.norm_tol)? else {
                return Ok((f64::INFINITY, false));
            };
            if pk.value > located[i].0 * (1.0 + 4.0 * self.norm_tol) {
                extra[i].push(pk.omega);
                missed = true;
            }
            f = f.max(pk.value.max(located[i].0));
        }
        Ok((f, missed))
    }
}

/// Restarts of a start's H∞ phase ([`advance`]) at most.
const RESTARTS: usize = 5;

/// A start between two checkpoints of the race.
enum Run {
    /// Finished, raced out or never stabilized: the outcome (`f = ∞` when not stabilized),
    /// `ρ` and the iterations of the stabilization phase.
    Done(bfgs::Outcome, f64, usize),
    /// The H∞ phase paused at a checkpoint: the run, the peaks the certificates added, the
    /// certified `f` there, `ρ` and the iterations of the stabilization phase.
    Paused {
        run: bfgs::Bfgs,
        extra: Vec<Vec<f64>>,
        at: f64,
        rho: f64,
        iters: usize,
        restarts: Restarts,
    },
}

impl Run {
    /// `f` to rank the starts by at a checkpoint (certified; `∞` if not stabilized).
    fn f(&self) -> f64 {
        match self {
            Run::Done(o, ..) => o.f,
            Run::Paused { at, .. } => *at,
        }
    }
}

fn hinf_settings(opts: &HinfstructOptions) -> Settings {
    Settings {
        max_iterations: opts.max_iterations,
        opt_tol: opts.opt_tol,
        f_tol: opts.f_tol,
        sample_radius: opts.sample_radius,
        target: f64::NEG_INFINITY,
    }
}

/// A start's stabilization phase and the first evaluation of its H∞ phase.
fn begin_start(
    obj: &Objective<'_>,
    x0: Vec<f64>,
    opts: &HinfstructOptions,
) -> Result<Run, HinfError> {
    let base = hinf_settings(opts);
    let target = 1.0 - opts.min_stability_margin.max(1e-9);
    let (rho0, _) = obj.spectral_radius(&x0, f64::INFINITY, &mut Hint::new(0))?;
    let (x, rho, iters) = if rho0 < target {
        (x0, rho0, 0)
    } else {
        let s = Settings {
            target: 1.0 - 2.0 * opts.min_stability_margin.max(1e-9),
            f_tol: 0.0,
            ..base
        };
        let mut hint = Hint::new(obj.loops.len());
        let o = minimize(|x, b| obj.spectral_radius(x, b, &mut hint), x0, &s)?;
        (o.x, o.f, o.iterations)
    };
    if rho.is_nan() || rho >= target {
        let o = bfgs::Outcome {
            x,
            f: f64::INFINITY,
            iterations: iters,
            evaluations: 0,
            optimality: f64::NAN,
            stop: Stop::Target,
        };
        return Ok(Run::Done(o, rho, iters));
    }
    let extra = vec![Vec::new(); obj.loops.len()];
    let mut hint = Hint::new(obj.loops.len());
    let run = bfgs::Bfgs::new(|x, b| obj.hinf(x, &extra, b, &mut hint), x)?;
    Ok(Run::Paused {
        at: run.f(),
        run,
        extra,
        rho,
        iters,
        restarts: Restarts::NONE,
    })
}

/// Run a paused start on to `limit` iterations of its H∞ phase (all its BFGS runs together).
/// Paused again (its `f` certified; a missed peak joins the candidates and the run goes on
/// with the corrected objective) if it is still iterating at `limit < max_iterations`.
/// Where a BFGS run ends, its end is certified and the run restarted from there
/// ([`bfgs::Bfgs::restart`]) after a failed line search, while a restart still gains, and
/// after a missed peak (the objective changed), at most [`RESTARTS`] times; otherwise the
/// start is finished. The restarts count against `limit` like any iteration, so at a
/// checkpoint of the race every start has had the same number of iterations.
fn advance(
    obj: &Objective<'_>,
    state: Run,
    limit: usize,
    opts: &HinfstructOptions,
) -> Result<Run, HinfError> {
    let Run::Paused {
        mut run,
        mut extra,
        rho,
        iters,
        mut restarts,
        ..
    } = state
    else {
        return Ok(state);
    };
    let s = Settings {
        max_iterations: limit.min(opts.max_iterations),
        ..hinf_settings(opts)
    };
    loop {
        let mut hint = Hint::new(obj.loops.len());
        let stop = run.iterate(|x, b| obj.hinf(x, &extra, b, &mut hint), &s)?;
        let x = run.outcome(stop).x;
        if stop == Stop::Iterations && limit < opts.max_iterations {
            let at = obj.certify(&x, &mut extra)?.0;
            return Ok(Run::Paused {
                run,
                extra,
                at,
                rho,
                iters,
                restarts,
            });
        }
        let (certified, missed) = obj.certify(&x, &mut extra)?;
        let gained = restarts.gained(run.f(), opts.f_tol);
        let again = restarts.count < RESTARTS
            && stop != Stop::Iterations
            && (missed || (stop == Stop::LineSearch && gained));
        if !again {
            let mut o = run.outcome(stop);
            o.f = certified;
            return Ok(Run::Done(o, rho, iters));
        }
        restarts = Restarts {
            count: restarts.count + 1,
            f: run.f(),
        };
        run.restart(|x, b| obj.hinf(x, &extra, b, &mut hint))?;
    }
}

/// The restarts of a start's H∞ phase so far, and `f` where the last one began.
#[derive(Debug, Clone, Copy)]
struct Restarts {
    count: usize,
    f: f64,
}

impl Restarts {
    const NONE: Restarts = Restarts {
        count: 0,
        f: f64::INFINITY,
    };

    /// Whether the BFGS run since the last restart decreased `f` (relatively, by more than
    /// `f_tol`) to `f_now`: a restart that gains nothing is not repeated.
    fn gained(&self, f_now: f64, f_tol: f64) -> bool {
        !self.f.is_finite() || self.f - f_now > f_tol * self.f
    }
}

/// A start's result: a paused one is raced out at its checkpoint (its state there, with the
/// `f` certified there).
fn stopped(state: Run) -> (bfgs::Outcome, f64, usize) {
    match state {
        Run::Paused {
            run,
            at,
            rho,
            iters,
            ..
        } => {
            let mut o = run.outcome(Stop::Raced);
            o.f = at;
            (o, rho, iters)
        }
        Run::Done(o, rho, iters) => (o, rho, iters),
    }
}

/// The controller of parameters `x` for the plants (with their `D₂₂`).
fn controller_of(
    shape: Shape,
    x: &[f64],
    plants: &[GeneralizedPlant],
) -> Result<StateSpace, HinfError> {
    let kt = shape.controller(x, plants[0].sys.sample_time)?;
    shift_feedthrough(&kt, &plants[0].blocks().d22, 1.0)
}

/// Close `k` on every plant by lti's LFT and check each loop `F_l(P, K)`: stable
/// (continuous plants: with hinfsyn's relative margin `−max Re λ ≥ 1e-8 · max |λ|`,
/// [`crate::problem::STABILITY_MARGIN`], unless the plant forces a mode nearer the axis),
/// else `closed_loop_norm = ∞`; the norm is
/// lti's level-set value raised by its rounding estimate, `value · (1 + rounding)`, so that
/// the γ reported is an upper bound of the norm of the loop as given, not only of one within
/// rounding of it (COMPleib NN17 at order 3: 2.635721 reported, 2.640858 exact); with
/// `D₂₂ = 0` the larger value of the loop formed as `B₂(D_K C₂)` and as `(B₂D_K)C₂`, their
/// spread added to the rounding.
pub fn verify(plants: &[GeneralizedPlant], k: &StateSpace) -> Result<Vec<PlantResult>, HinfError> {
    plants.iter().map(|p| verify_plant(p, k)).collect()
}

/// [`verify`] of one plant.
fn verify_plant(p: &GeneralizedPlant, k: &StateSpace) -> Result<PlantResult, HinfError> {
    let cl = p.close_loop(k)?;
    // discrete: spectral radius; continuous: spectral abscissa, reported as e^{α}
    // (the radius of the Cayley image is not needed to judge stability)
    let rho = if cl.nstates() == 0 {
        0.0
    } else if cl.is_discrete() {
        cl.stability_measure()?
    } else {
        cl.stability_measure()?.exp()
    };
    let mut margin = 1.0 - rho;
    let unstable = |margin: f64| PlantResult {
        closed_loop_norm: f64::INFINITY,
        peak_frequency: f64::NAN,
        spectral_radius: rho,
        stability_margin: margin,
        rounding: f64::NAN,
    };
    if rho.is_nan() || rho >= 1.0 {
        return Ok(unstable(margin));
    }
    if !cl.is_discrete() && cl.nstates() > 0 {
        match crate::problem::relative_margin(p, &cl)? {
            Ok((m, _)) => margin = m,
            Err(_) => return Ok(unstable(relative_margin_of(&cl)?)),
        }
    }
    let h = hinf_norm(&cl, 1e-10)?;
    // the same loop formed a second way, as hinfsyn's `problem::verify` does: the spread of
    // the two level-set values is rounding of the loop's formation that lti's estimate does
    // not see (COMPleib AC12 at full order, started from hinfsyn's controller: 3.6e-4), and
    // the γ reported must bound both; a loop without a norm in either formation is not
    // certified
    let alt = crate::problem::reassociated_loop(p, k)?;
    let (value, rounding) = match &alt {
        None => (h.value, h.rounding),
        Some(alt) => match hinf_norm(alt, 1e-10) {
            Ok(h2) => {
                let spread = (h.value - h2.value).abs() / h.value.min(h2.value);
                (h.value.max(h2.value), h.rounding.max(h2.rounding) + spread)
            }
            Err(_) => return Ok(unstable(margin)),
        },
    };
    // continuous loops: lti's level-set value checked against a refined frequency grid, the
    // larger kept (peak_grid: AC12 at full order, 3.6e-4 above the level set). Discrete loops
    // (every design of the aeroelastic pipeline) keep the level set alone: no case of a
    // shortfall is known there and the grid would cost ~30 ms per loop and start.
    let value = if cl.is_discrete() || cl.nstates() == 0 {
        value
    } else {
        let poles = crate::linalg::eigenvalues(&cl.a).ok_or(HinfError::EigenFailure)?;
        let grid = alt
            .as_ref()
            .map_or(0.0, |alt| crate::peak_grid::grid_peak(alt, &poles));
        value
            .max(crate::peak_grid::grid_peak(&cl, &poles))
            .max(grid)
    };
    Ok(PlantResult {
        closed_loop_norm: value * (1.0 + rounding),
        peak_frequency: h.peak_frequency,
        spectral_radius: rho,
        stability_margin: margin,
        rounding,
    })
}

/// `−max Re λ / max |λ|` of a continuous loop (for the report of a loop that fails it).
fn relative_margin_of(cl: &StateSpace) -> Result<f64, HinfError> {
    let ev = crate::linalg::eigenvalues(&cl.a).ok_or(HinfError::EigenFailure)?;
    let abscissa = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    Ok(-abscissa / rho.max(f64::MIN_POSITIVE))
}

/// Fixed-order multi-model H∞ synthesis from the built-in starts (module docs).
pub fn hinfstruct(
    plants: &[GeneralizedPlant],
    order: usize,
    opts: &HinfstructOptions,
) -> Result<HinfstructResult, HinfError> {
    hinfstruct_from(plants, order, &[], opts)
}

/// [`hinfstruct()`] with extra starting controllers `given` (each `ncon × nmeas`, any order:
/// truncated or padded to `order`), tried before the built-in starts.
pub fn hinfstruct_from(
    plants: &[GeneralizedPlant],
    order: usize,
    given: &[StateSpace],
    opts: &HinfstructOptions,
) -> Result<HinfstructResult, HinfError> {
    hinfstruct_with(plants, order, given, None, opts)
}

/// [`hinfstruct_from`] with, when given, the answer `lower` of a lower order among the
/// starts ([`starts::Recipe::lower`]).
fn hinfstruct_with(
    plants: &[GeneralizedPlant],
    order: usize,
    given: &[StateSpace],
    lower: Option<&StateSpace>,
    opts: &HinfstructOptions,
) -> Result<HinfstructResult, HinfError> {
    opts.validate()?;
    check_plants(plants)?;
    let shape = Shape {
        order,
        nmeas: plants[0].nmeas,
        ncon: plants[0].ncon,
    };
    let mut notes = Vec::new();
    let recipe = starts::Recipe {
        given,
        lower,
        reduced: opts.reduced_starts,
        random: opts.random_starts,
        seed: opts.seed,
    };
    let starts = starts::starts(plants, shape, &recipe, &mut notes)?;
    if starts.is_empty() {
        return Err(HinfError::InvalidOption {
            name: "random_starts".into(),
            value: opts.random_starts.to_string(),
            allowed: "at least one start: >= 1 when no other start can be built".into(),
        });
    }
    let loops: Vec<AffineLoop> = plants.iter().map(|p| AffineLoop::new(p, shape)).collect();
    let obj = Objective {
        loops: &loops,
        shape,
        norm_tol: opts.norm_tol,
        min_margin: opts.min_stability_margin,
    };
    let runs = race(&obj, &starts, opts);
    let (reports, best_rho) = start_reports(&starts, &runs);
    best_verified(plants, shape, &starts, &runs, reports, notes)?.ok_or(
        HinfError::NoStabilizingController {
            order,
            starts: starts.len(),
            best_spectral_radius: best_rho,
        },
    )
}

/// One start's end: the optimizer's outcome, the spectral radius and the iterations of the
/// stabilization phase.
type Ended = Result<(bfgs::Outcome, f64, usize), HinfError>;

/// The race: every start to a checkpoint (every `race_iterations` iterations), then only
/// those within `race_ratio` of the best go on — decided on certified values that do not
/// depend on the number of threads.
fn race(obj: &Objective, starts: &[starts::Start], opts: &HinfstructOptions) -> Vec<Ended> {
    let mut states: Vec<Result<Run, HinfError>> = starts
        .par_iter()
        .map(|s| begin_start(obj, s.params.clone(), opts))
        .collect();
    let step = if opts.race_iterations == 0 {
        opts.max_iterations
    } else {
        opts.race_iterations.max(2 * obj.shape.len())
    };
    let mut limit = step.min(opts.max_iterations);
    loop {
        states = states
            .into_par_iter()
            .map(|r| r.and_then(|r| advance(obj, r, limit, opts)))
            .collect();
        if !states.iter().any(|r| matches!(r, Ok(Run::Paused { .. }))) {
            break;
        }
        let best = states
            .iter()
            .map(|r| r.as_ref().map_or(f64::INFINITY, Run::f))
            .fold(f64::INFINITY, f64::min);
        states = states
            .into_iter()
            .map(|r| match r {
                Ok(run)
                    if best.is_finite()
                        && (run.f().is_nan() || run.f() > opts.race_ratio * best) =>
                {
                    let (o, rho, iters) = stopped(run);
                    Ok(Run::Done(o, rho, iters))
                }
                r => r,
            })
            .collect();
        limit = (limit + step).min(opts.max_iterations);
    }
    states.into_iter().map(|r| r.map(stopped)).collect()
}

/// The report of every start, and the smallest spectral radius reached.
fn start_reports(starts: &[starts::Start], runs: &[Ended]) -> (Vec<StartReport>, f64) {
    let mut reports = Vec::with_capacity(runs.len());
    let mut best_rho = f64::INFINITY;
    for (s, r) in starts.iter().zip(runs) {
        reports.push(match r {
            Ok((o, rho, it)) => {
                best_rho = best_rho.min(*rho);
                StartReport {
                    kind: s.kind,
                    gamma: o.f,
                    spectral_radius: *rho,
                    iterations: o.iterations + if o.f.is_finite() { *it } else { 0 },
                    evaluations: o.evaluations,
                    optimality: o.optimality,
                    stop: if o.f.is_finite() {
                        StopStatus::of(o.stop)
                    } else {
                        StopStatus::NotStabilized
                    },
                }
            }
            Err(e) => StartReport {
                kind: s.kind,
                gamma: f64::INFINITY,
                spectral_radius: f64::NAN,
                iterations: 0,
                evaluations: 0,
                optimality: f64::NAN,
                stop: StopStatus::Failed(e.to_string()),
            },
        });
    }
    (reports, best_rho)
}

/// The best candidate by the independent check ([`verify`]): every run that ended finite is
/// verified and the smallest verified γ wins, ties to the earlier start (deterministic), since
/// the verified value (raised by its rounding estimate) can reorder the runs' own values;
/// `None` when none passes.
fn best_verified(
    plants: &[GeneralizedPlant],
    shape: Shape,
    starts: &[starts::Start],
    runs: &[Ended],
    reports: Vec<StartReport>,
    mut notes: Vec<String>,
) -> Result<Option<HinfstructResult>, HinfError> {
    // (start, controller, per-plant check, γ, optimality measure)
    type Best = (usize, StateSpace, Vec<PlantResult>, f64, f64);
    let mut best: Option<Best> = None;
    for i in (0..runs.len()).filter(|&i| reports[i].gamma.is_finite()) {
        let Ok((o, _, _)) = &runs[i] else { continue };
        let k = controller_of(shape, &o.x, plants)?;
        let checked = verify(plants, &k)?;
        if !checked.iter().all(|p| p.closed_loop_norm.is_finite()) {
            notes.push(format!(
                "start {i} ({}) failed the independent stability check",
                starts[i].kind
            ));
            continue;
        }
        let gamma = checked
            .iter()
            .map(|p| p.closed_loop_norm)
            .fold(0.0, f64::max);
        if best.as_ref().is_none_or(|b| gamma < b.3) {
            best = Some((i, k, checked, gamma, o.optimality));
        }
    }
    let Some((i, controller, plants, gamma, optimality)) = best else {
        return Ok(None);
    };
    Ok(Some(HinfstructResult {
        controller,
        gamma,
        plants,
        winning_start: i,
        iterations: reports[i].iterations,
        optimality,
        status: reports[i].stop.clone(),
        starts: reports,
        notes,
    }))
}

#[cfg(test)]
mod tests;
