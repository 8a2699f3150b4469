//! BFGS for nonsmooth functions (Lewis & Overton, "Nonsmooth optimization via quasi-Newton
//! methods", Math. Program. 2013 — the method inside HIFOO and HANSO).
//!
//! Plain BFGS with an inverse-Hessian update and a weak Wolfe line search: a step `t`
//! along `d` (slope `s = gᵀd < 0`) is accepted when
//! $$ f(x + t d) < f(x) + c_1 t s \quad\text{(Armijo)},\qquad
//!    \nabla f(x + t d)^\top d > c_2 s \quad\text{(weak Wolfe)}, $$
//! found by doubling until Armijo fails and bisecting between the last point that satisfied
//! it and the first that did not (`c₁ = 10⁻⁴`, `c₂ = 0.9`, Lewis–Overton's values). Weak
//! Wolfe, unlike strong Wolfe, can be satisfied at a kink, and keeps `sᵀy > 0`, so the update
//! is always defined. On a nonsmooth function the iterates approach the kink, the inverse
//! Hessian becomes ill conditioned along the nonsmooth directions, and the method still
//! converges (linearly, in practice). `f = +∞` (an unstable closed loop) is an Armijo failure.
//!
//! Stopping (HANSO's): the smallest vector in the convex hull of the gradients at the
//! last ≤ [`HULL_SIZE`] iterates within `sample_radius` of the current one
//! ([`super::min_norm`]) below `opt_tol · max(1, |f|)`; or `f` at or below `target` (the
//! stabilization phase stops as soon as every loop is stable); or the line search found no
//! decrease; or no relative decrease above `f_tol` in [`STALL`] iterations; or the
//! iteration limit.
//!
//! **Bounded evaluations.** The objective is called as `eval(x, bound)`: where the value at
//! `x` is at least `bound`, it may return any value `≥ bound` without a gradient (an empty
//! vector). The line search passes the Armijo threshold `f(x) + c₁ t s` — a trial point above
//! it is rejected whatever its exact value — so for `f = maxᵢ fᵢ` the caller can stop at the
//! first `fᵢ ≥ bound`. With exact values the iterates are those of exact evaluations (the
//! same decisions are taken; test `bounded_evaluations_follow_the_exact_iterates`); only
//! the cost of rejected trial points falls. Elsewhere `bound = ∞`.

use super::min_norm::min_norm_in_hull;

/// Gradients kept for the optimality measure (HANSO uses 2·(number of parameters), capped).
pub const HULL_SIZE: usize = 20;
/// Iterations without relative decrease above `f_tol` after which the run stops.
pub const STALL: usize = 15;
const C1: f64 = 1e-4;
const C2: f64 = 0.9;
const MAX_BISECT: usize = 40;
const MAX_EXPAND: usize = 30;

/// Settings of one run.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    pub max_iterations: usize,
    pub opt_tol: f64,
    pub f_tol: f64,
    pub sample_radius: f64,
    /// Stop as soon as `f ≤ target`.
    pub target: f64,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    Optimal,
    Target,
    LineSearch,
    Stalled,
    Iterations,
    /// Stopped by the caller (a start that lost the race of [`super::hinfstruct()`]).
    Raced,
}

/// The end of a run.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub x: Vec<f64>,
    pub f: f64,
    pub iterations: usize,
    pub evaluations: usize,
    /// `‖min-norm element of the hull of nearby gradients‖`.
    pub optimality: f64,
    pub stop: Stop,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Minimize `f` from `x0` (where `f` must be finite). `eval(x, bound)` returns `(f, ∇f)`, or
/// any value `≥ bound` where `f ≥ bound` (module docs); `∇f` is only read where `f` is finite
/// and below the bound.
pub fn minimize<E>(
    mut eval: impl FnMut(&[f64], f64) -> Result<(f64, Vec<f64>), E>,
    x0: Vec<f64>,
    s: &Settings,
) -> Result<Outcome, E> {
    let mut run = Bfgs::new(&mut eval, x0)?;
    let stop = run.iterate(&mut eval, s)?;
    Ok(run.outcome(stop))
}

/// A BFGS run that can be paused at an iteration count and resumed: [`Bfgs::iterate`] up to
/// `max_iterations` iterations *in total*, so a run paused at `M` and resumed follows exactly
/// the iterates of an uninterrupted one (the same bits).
#[derive(Debug, Clone)]
pub struct Bfgs {
    x: Vec<f64>,
    f: f64,
    g: Vec<f64>,
    /// Inverse Hessian, row-major.
    h: Vec<f64>,
    /// The last ≤ HULL_SIZE iterates and their gradients.
    hull: Vec<(Vec<f64>, Vec<f64>)>,
    /// `f` at every iterate.
    history: Vec<f64>,
    optimality: f64,
    iterations: usize,
    /// Iterations since the last (re)start: the first one scales the inverse Hessian.
    since_restart: usize,
    evaluations: usize,
}

impl Bfgs {
    /// Start at `x0` (one evaluation).
    pub fn new<E>(
        mut eval: impl FnMut(&[f64], f64) -> Result<(f64, Vec<f64>), E>,
        x0: Vec<f64>,
    ) -> Result<Self, E> {
        let n = x0.len();
        let (f, g) = eval(&x0, f64::INFINITY)?;
        let mut h = vec![0.0; n * n];
        (0..n).for_each(|i| h[i * n + i] = 1.0);
        Ok(Self {
            hull: vec![(x0.clone(), g.clone())],
            x: x0,
            f,
            g,
            h,
            history: vec![f],
            optimality: f64::INFINITY,
            iterations: 0,
            since_restart: 0,
            evaluations: 1,
        })
    }

    /// Start afresh from the current iterate (HANSO restarts likewise: the inverse Hessian
    /// built near one kink can be useless near the next): the inverse Hessian back to the
    /// identity, the gradient samples and the stall history cleared, `f` and `∇f`
    /// re-evaluated (one evaluation: the objective may have changed). The counts go on, so
    /// `max_iterations` of [`Bfgs::iterate`] bounds the iterations of all the restarts
    /// together.
    pub fn restart<E>(
        &mut self,
        mut eval: impl FnMut(&[f64], f64) -> Result<(f64, Vec<f64>), E>,
    ) -> Result<(), E> {
        let (f, g) = eval(&self.x, f64::INFINITY)?;
        let n = self.x.len();
        self.h.iter_mut().for_each(|v| *v = 0.0);
        (0..n).for_each(|i| self.h[i * n + i] = 1.0);
        self.hull = vec![(self.x.clone(), g.clone())];
        self.history = vec![f];
        (self.f, self.g) = (f, g);
        self.optimality = f64::INFINITY;
        self.since_restart = 0;
        self.evaluations += 1;
        Ok(())
    }

    /// `f` at the current iterate.
    pub fn f(&self) -> f64 {
        self.f
    }

    /// The current iterate, `f` there, and the counts so far.
    pub fn outcome(&self, stop: Stop) -> Outcome {
        Outcome {
            x: self.x.clone(),
            f: self.f,
            iterations: self.iterations,
            evaluations: self.evaluations,
            optimality: self.optimality,
            stop,
        }
    }

    /// Iterate until a stopping test holds, `s.max_iterations` counting every iteration of
    /// this run (module docs).
    pub fn iterate<E>(
        &mut self,
        mut eval: impl FnMut(&[f64], f64) -> Result<(f64, Vec<f64>), E>,
        s: &Settings,
    ) -> Result<Stop, E> {
        let n = self.x.len();
        let identity = |h: &mut Vec<f64>, c: f64| {
            h.iter_mut().for_each(|v| *v = 0.0);
            (0..n).for_each(|i| h[i * n + i] = c);
        };
        let Self {
            x,
            f,
            g,
            h,
            hull,
            history,
            optimality,
            iterations,
            since_restart,
            evaluations,
        } = self;
        let stop = loop {
            if *f <= s.target {
                break Stop::Target;
            }
            // optimality measure on the gradients near x
            let near: Vec<Vec<f64>> = hull
                .iter()
                .filter(|(y, _)| {
                    let d2: f64 = y.iter().zip(x.iter()).map(|(a, b)| (a - b) * (a - b)).sum();
                    d2.sqrt() <= s.sample_radius * (1.0 + dot(x, x).sqrt())
                })
                .map(|(_, g)| g.clone())
                .collect();
            *optimality = min_norm_in_hull(&near).0;
            if *optimality <= s.opt_tol * f.abs().max(1.0) {
                break Stop::Optimal;
            }
            if *iterations >= s.max_iterations {
                break Stop::Iterations;
            }
            if history.len() > STALL {
                let old = history[history.len() - 1 - STALL];
                if old - *f <= s.f_tol * f.abs().max(f64::MIN_POSITIVE) {
                    break Stop::Stalled;
                }
            }
            let mut d: Vec<f64> = (0..n).map(|i| -dot(&h[i * n..(i + 1) * n], g)).collect();
            let mut slope = dot(g, &d);
            if slope.is_nan() || slope >= 0.0 {
                // the inverse Hessian lost definiteness to rounding: restart from steepest
                // descent
                identity(h, 1.0);
                d = g.iter().map(|v| -v).collect();
                slope = dot(g, &d);
                if slope.is_nan() || slope >= 0.0 {
                    break Stop::Optimal;
                }
            }
            // weak Wolfe line search
            let (mut lo, mut hi, mut t) = (0.0f64, f64::INFINITY, 1.0f64);
            let mut accepted: Option<(f64, f64, Vec<f64>)> = None;
            let mut best_armijo: Option<(f64, f64, Vec<f64>)> = None;
            let mut expansions = 0;
            for _ in 0..MAX_BISECT + MAX_EXPAND {
                let xt: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + t * b).collect();
                // a value at or above the Armijo threshold is rejected whatever it is exactly
                let threshold = *f + C1 * t * slope;
                let (ft, gt) = eval(&xt, threshold)?;
                *evaluations += 1;
                // NaN or +∞ (an unstable loop) fails Armijo too
                let armijo = ft < threshold;
                if !armijo {
                    hi = t;
                } else if dot(&gt, &d) < C2 * slope {
                    lo = t;
                    best_armijo = Some((t, ft, gt));
                } else {
                    accepted = Some((t, ft, gt));
                    break;
                }
                if hi.is_finite() {
                    t = 0.5 * (lo + hi);
                    if hi - lo <= 1e-14 * hi {
                        break;
                    }
                } else {
                    expansions += 1;
                    if expansions > MAX_EXPAND {
                        break;
                    }
                    t = 2.0 * lo;
                }
            }
            let Some((t, ft, gt)) = accepted.or(best_armijo) else {
                break Stop::LineSearch;
            };
            *iterations += 1;
            *since_restart += 1;
            let step: Vec<f64> = d.iter().map(|v| t * v).collect();
            let y: Vec<f64> = gt.iter().zip(g.iter()).map(|(a, b)| a - b).collect();
            let sy = dot(&step, &y);
            if sy > 0.0 {
                if *since_restart == 1 {
                    // scale the first inverse Hessian as Nocedal–Wright (6.20)
                    identity(h, sy / dot(&y, &y));
                }
                // H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ
                let rho = 1.0 / sy;
                let hy: Vec<f64> = (0..n).map(|i| dot(&h[i * n..(i + 1) * n], &y)).collect();
                let yhy = dot(&y, &hy);
                for i in 0..n {
                    for j in 0..n {
                        h[i * n + j] += -rho * (step[i] * hy[j] + hy[i] * step[j])
                            + (rho * rho * yhy + rho) * step[i] * step[j];
                    }
                }
            }
            x.iter_mut().zip(&step).for_each(|(a, b)| *a += b);
            (*f, *g) = (ft, gt);
            history.push(*f);
            hull.push((x.clone(), g.clone()));
            if hull.len() > HULL_SIZE {
                hull.remove(0);
            }
        };
        Ok(stop)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Settings {
        Settings {
            max_iterations: 500,
            opt_tol: 1e-8,
            f_tol: 1e-14,
            sample_radius: 1e-4,
            target: f64::NEG_INFINITY,
        }
    }

    /// Rosenbrock's function and its gradient.
    fn rosenbrock(x: &[f64]) -> Result<(f64, Vec<f64>), ()> {
        let (a, b) = (x[0], x[1]);
        Ok((
            (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2),
            vec![
                -2.0 * (1.0 - a) - 400.0 * a * (b - a * a),
                200.0 * (b - a * a),
            ],
        ))
    }

    // Reference (analytic): Rosenbrock's minimum 0 at (1, 1), from (−1.2, 1).
    #[test]
    fn smooth_rosenbrock() {
        let f = |x: &[f64], _: f64| rosenbrock(x);
        let o = minimize(f, vec![-1.2, 1.0], &settings()).unwrap();
        assert!(
            (o.x[0] - 1.0).abs() <= 1e-6 && (o.x[1] - 1.0).abs() <= 1e-6,
            "{o:?}"
        );
    }

    // Reference: the uninterrupted run. A run paused after 7 iterations and resumed must
    // follow the same iterates bit for bit (racing starts relies on it).
    #[test]
    fn paused_run_resumes_exactly() {
        let f = |x: &[f64], _: f64| rosenbrock(x);
        let whole = minimize(f, vec![-1.2, 1.0], &settings()).unwrap();
        let mut run = Bfgs::new(f, vec![-1.2, 1.0]).unwrap();
        let paused = Settings {
            max_iterations: 7,
            ..settings()
        };
        assert_eq!(run.iterate(f, &paused).unwrap(), Stop::Iterations);
        let stop = run.iterate(f, &settings()).unwrap();
        let resumed = run.outcome(stop);
        assert_eq!(resumed.x, whole.x);
        assert_eq!(resumed.f.to_bits(), whole.f.to_bits());
        assert_eq!(
            (resumed.iterations, resumed.evaluations, resumed.stop),
            (whole.iterations, whole.evaluations, whole.stop)
        );
    }

    // Reference: the same run with exact evaluations. f = max of three convex quadratics
    // (nonsmooth where two are equal); the bounded evaluator stops at the first piece at or
    // above the bound, as hinfstruct's does over the plants. Same bits, fewer pieces valued.
    #[test]
    fn bounded_evaluations_follow_the_exact_iterates() {
        let piece = |i: usize, x: &[f64]| {
            let c = [(1.0, -0.5, 0.0), (-0.7, 0.9, 0.3), (0.2, 0.4, -0.6)][i];
            let (a, b) = (x[0] - c.0, x[1] - c.1);
            let w = 1.0 + i as f64;
            (
                w * (a * a + 2.0 * b * b) + c.2,
                vec![2.0 * w * a, 4.0 * w * b],
            )
        };
        let exact = |x: &[f64], _: f64| {
            let mut best = piece(0, x);
            for i in 1..3 {
                let p = piece(i, x);
                if p.0 > best.0 {
                    best = p;
                }
            }
            Ok::<_, ()>(best)
        };
        let skipped = std::cell::Cell::new(0);
        let bounded = |x: &[f64], bound: f64| {
            let mut best: Option<(f64, Vec<f64>)> = None;
            for i in 0..3 {
                let p = piece(i, x);
                if p.0 >= bound {
                    skipped.set(skipped.get() + 2 - i);
                    return Ok::<_, ()>((p.0, Vec::new()));
                }
                if best.as_ref().is_none_or(|b| p.0 > b.0) {
                    best = Some(p);
                }
            }
            Ok(best.unwrap())
        };
        let s = Settings {
            max_iterations: 200,
            ..settings()
        };
        let a = minimize(exact, vec![2.0, -1.5], &s).unwrap();
        let b = minimize(bounded, vec![2.0, -1.5], &s).unwrap();
        assert_eq!(a.x, b.x);
        assert_eq!(a.f.to_bits(), b.f.to_bits());
        assert_eq!(
            (a.iterations, a.evaluations, a.stop),
            (b.iterations, b.evaluations, b.stop)
        );
        assert!(skipped.get() > 0, "no trial point was rejected early");
    }

    // Reference: the definition of a restart. It re-evaluates once, keeps the iterate, and
    // the iteration count goes on, so `max_iterations` bounds the restarted run as a whole
    // (hinfstruct's race compares starts after equal numbers of iterations); the restarted
    // run still reaches Rosenbrock's minimum (1, 1).
    #[test]
    fn restart_keeps_the_iterate_and_the_counts() {
        let f = |x: &[f64], _: f64| rosenbrock(x);
        let mut run = Bfgs::new(f, vec![-1.2, 1.0]).unwrap();
        let ten = Settings {
            max_iterations: 10,
            ..settings()
        };
        assert_eq!(run.iterate(f, &ten).unwrap(), Stop::Iterations);
        let before = run.outcome(Stop::Iterations);
        run.restart(f).unwrap();
        let after = run.outcome(Stop::Iterations);
        assert_eq!(after.x, before.x);
        assert_eq!(after.f.to_bits(), before.f.to_bits());
        assert_eq!(
            (after.iterations, after.evaluations),
            (10, before.evaluations + 1)
        );
        assert_eq!(
            run.iterate(f, &ten).unwrap(),
            Stop::Iterations,
            "the budget is spent"
        );
        assert_eq!(run.outcome(Stop::Iterations).iterations, 10);
        let stop = run.iterate(f, &settings()).unwrap();
        let o = run.outcome(stop);
        assert!(
            o.iterations > 10 && (o.x[0] - 1.0).abs() <= 1e-6 && (o.x[1] - 1.0).abs() <= 1e-6,
            "{o:?}"
        );
    }

    // Reference (analytic): f(x) = max(|x₁|, 2|x₂|) + 0.1 x₁ has its minimum 0 at the kink
    // x = 0 (the subdifferential there contains 0). The stop certifies 0 in the hull of the
    // gradients within the sample radius δ, so f − f* ≤ L·δ (Lipschitz constant L ≤ 2.2):
    // with δ = 1e-8 the minimum must be reached to 1e-6.
    #[test]
    fn nonsmooth_max_of_linear_functions() {
        let f = |x: &[f64], _: f64| {
            let (a, b) = (x[0].abs(), 2.0 * x[1].abs());
            let g = if a >= b {
                vec![x[0].signum() + 0.1, 0.0]
            } else {
                vec![0.1, 2.0 * x[1].signum()]
            };
            Ok::<_, ()>((a.max(b) + 0.1 * x[0], g))
        };
        let s = Settings {
            sample_radius: 1e-8,
            ..settings()
        };
        let o = minimize(f, vec![0.7, -0.3], &s).unwrap();
        assert!(o.f <= 1e-6 && o.f >= 0.0, "{o:?}");
    }
}
