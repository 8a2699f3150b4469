//! Resource estimates from the model's sizes, checked before any allocation or long loop.
//!
//! Every command's cost is a sum of [`Part`]s, each the cost of one stage as a function of the
//! scenario keys that size it (elements, samples × substeps, orders, flutter points, plant
//! states). A part's memory and single-core time come from the stage's operation count times a
//! per-operation constant measured on the project machine (the constants below say where).
//! Estimates are computed in `f64`, so no size product can overflow: a huge key gives a huge
//! (or infinite) estimate and a refusal, never a wrapped number.
//!
//! Two limits ([`Limits`]):
//! - **memory**: the machine's available memory (`MemAvailable` of `/proc/meminfo`); past it a
//!   run would abort on a failed allocation, so it is always refused;
//! - **work**: a default budget of [`DEFAULT_WORK_BUDGET_SECONDS`] estimated single-core
//!   seconds, about 2.4 times the estimate for the default `aeroctl reproduce --case all`
//!   (≈ 50 s; it measures 15 s idle); `--yes` on the command line lifts it.
//!
//! The refusal names the key (the part with the largest share), its value, the estimate and
//! how to go past it.

use crate::Scenario;

/// Default work budget, estimated single-core seconds (see the module docs).
pub const DEFAULT_WORK_BUDGET_SECONDS: f64 = 120.0;

/// Seconds per element per generalized-α substep, Newton iterations included: 172.8 k steps/s
/// at 20 elements, 16.9 k at 200, 1.95 k at 2000 on the flutter scenario (BENCHMARKS.md,
/// beam-fem criterion bench) give 2.9e-7, 3.0e-7, 2.6e-7; the largest is taken.
pub const SECONDS_PER_ELEMENT_STEP: f64 = 3.0e-7;

/// Seconds per element per Newton iteration: a third of a typical step (two to three
/// iterations per step). A step that never converges costs `newton_max_iter` of these before it
/// reports divergence.
pub const SECONDS_PER_ELEMENT_ITERATION: f64 = 1.0e-7;

/// Memory per element of the assembled model and the integrator: about 16 banded
/// `n × 7` matrices and 40 vectors per DOF (2 DOFs per element), rounded up to 4 KiB.
pub const BYTES_PER_ELEMENT: f64 = 4096.0;

/// Seconds per `n³` of the dense modal analysis (Cholesky, congruence and symmetric
/// eigen-solver on `n = 2 (N_e + 1)` DOFs), measured with `aeroctl modes` (BENCHMARKS.md,
/// "Resource estimates").
pub const SECONDS_PER_MODAL_CUBE: f64 = 2.0e-9;

/// Seconds per `(2n)³` of one flutter point (LU solve and the `2n × 2n` nonsymmetric
/// eigenvalues), measured with `aeroctl flutter` (BENCHMARKS.md, "Resource estimates").
pub const SECONDS_PER_FLUTTER_CUBE: f64 = 1.0e-8;

/// Bisection steps of the flutter boundary after the grid (1e-10 relative from one grid cell).
pub const FLUTTER_BISECTION_STEPS: f64 = 40.0;

/// Seconds per `rows × columns²` of the ARX order sweep's one QR factorization of the largest
/// order's regressor: 2.53 ms for orders 1..20 on 10⁴ samples (41 columns, BENCHMARKS.md) is
/// 1.5e-10; validation doubles it, and a margin gives 4e-10.
pub const SECONDS_PER_ARX_ROW_COLUMN2: f64 = 4.0e-10;

/// Seconds per `n³` of order `n` in the walk down the orders (its poles: the eigenvalues of
/// the `n × n` companion matrix, faer's Hessenberg reduction and Francis QR), and
/// [`SECONDS_PER_ARX_ORDER_SQUARE`] per `n²` (the triangle's copy and Givens update, and the
/// eigen-solver's overhead at these sizes, which dominates below `n` ≈ 800). Fitted to the user
/// CPU time of `aeroctl arx --data (4000 rows) --orders 1..N --yes` at N = 100, 200, 300, 400,
/// 600 (0.12, 1.14, 4.1, 9.9, 38 s; QR share subtracted): 4.0e-10 and 3.4e-7 reproduce all five
/// within 10 %; rounded up by about 20 % (BENCHMARKS.md, "Resource estimates"). With the
/// rank-deficient term ([`SECONDS_PER_ARX_DEFICIENT_CUBE`]) orders 1..1000 on 4000 rows are
/// estimated at 13 min (the issue measured 239 s wall on full-rank data).
pub const SECONDS_PER_ARX_ORDER_CUBE: f64 = 5.0e-10;

/// Seconds per `n²` of order `n` in the walk down the orders (see
/// [`SECONDS_PER_ARX_ORDER_CUBE`]).
pub const SECONDS_PER_ARX_ORDER_SQUARE: f64 = 4.0e-7;

/// Seconds per `p³` of a rank-deficient order (`p = 2n + 1` columns): its rank is counted from
/// the singular values of the `p × p` triangle. Measured: orders 12..600 on a noiseless
/// 4000-row record (every order deficient) take 61 s of user CPU (load 13), 2.3e-10 per `p³`;
/// 2.5e-10 is used. The estimate adds this to every order, so it bounds both kinds of data.
pub const SECONDS_PER_ARX_DEFICIENT_CUBE: f64 = 2.5e-10;

/// Seconds of the full γ search on a 17-state plant (hinf BENCHMARKS.md: 3.4 ms), scaled by
/// `(states / 17)³` (Riccati solves and norm checks are cubic in the state count).
pub const SECONDS_GAMMA_SEARCH_17: f64 = 3.4e-3;

/// Seconds of one closed-loop H∞ norm with its gradient at 17 states, the unit of the
/// fixed-order search: lti's `hinf_norm` takes 0.53 ms at 16 states (lti BENCHMARKS.md); the
/// gradient and the peak refinement about double it. Scaled by `(states / 17)³`.
pub const SECONDS_NORM_EVALUATION_17: f64 = 1.0e-3;

/// Norm evaluations per iteration of the fixed-order search (its line search included): 8226
/// over 6 starts × 500 iterations in hinf BENCHMARKS.md's 4-plant run is 2.7; 3 is used.
pub const EVALUATIONS_PER_ITERATION: f64 = 3.0;

/// One stage's share of a command's cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// The scenario key(s) or option(s) that size this stage, e.g.
    /// `simulation.samples × sampling.substeps × beam.elements`.
    pub key: String,
    /// Their values, in the same order, e.g. `2000 × 100 × 20`.
    pub value: String,
    pub bytes: f64,
    pub seconds: f64,
}

/// A command's estimated cost.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimate {
    pub parts: Vec<Part>,
}

/// The limits a run is checked against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Available memory, bytes (`None`: unknown, not checked).
    pub memory_bytes: Option<f64>,
    /// Work budget, estimated single-core seconds (`None`: unlimited).
    pub seconds: Option<f64>,
}

impl Limits {
    /// What the machine has: the memory limit only (the library's own guard).
    pub fn machine() -> Self {
        Self {
            memory_bytes: available_memory_bytes(),
            seconds: None,
        }
    }

    /// The command line's limits: the machine's memory and, unless `yes`, the default budget.
    pub fn command_line(yes: bool) -> Self {
        Self {
            seconds: (!yes).then_some(DEFAULT_WORK_BUDGET_SECONDS),
            ..Self::machine()
        }
    }
}

/// A run refused before it starts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResourceError {
    #[error(
        "{key} = {value} needs an estimated {need} of memory, more than the {available} this \
         machine has available: use smaller values"
    )]
    Memory {
        key: String,
        value: String,
        need: String,
        available: String,
    },
    #[error(
        "{key} = {value} is an estimated {need} of work, more than the default budget of \
         {budget}: pass --yes to run it anyway"
    )]
    Work {
        key: String,
        value: String,
        need: String,
        budget: String,
    },
}

/// The FEM stages' own error type carries a refusal as an out-of-range parameter.
impl From<ResourceError> for beam_fem::FemError {
    fn from(e: ResourceError) -> Self {
        match e {
            ResourceError::Memory {
                key,
                value,
                need,
                available,
            } => beam_fem::FemError::InvalidParameter {
                name: key,
                value,
                allowed: format!(
                    "sizes that fit the {available} of memory this machine has available (estimated {need})"
                ),
            },
            ResourceError::Work {
                key,
                value,
                need,
                budget,
            } => beam_fem::FemError::InvalidParameter {
                name: key,
                value,
                allowed: format!(
                    "sizes within the work budget of {budget} (estimated {need}; pass --yes to run it anyway)"
                ),
            },
        }
    }
}

/// `MemAvailable` of `/proc/meminfo`, bytes (`None` where there is no such file).
pub fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Bytes in binary units, `∞` past f64.
pub fn format_bytes(b: f64) -> String {
    if !b.is_finite() {
        return "an unbounded amount".into();
    }
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// Seconds as a readable duration.
pub fn format_seconds(s: f64) -> String {
    if !s.is_finite() {
        "an unbounded amount".into()
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else if s < 2.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s < 2.0 * 365.25 * 86400.0 {
        format!("{:.0} days", s / 86400.0)
    } else {
        format!("{:.1e} years", s / (365.25 * 86400.0))
    }
}

impl Estimate {
    pub fn bytes(&self) -> f64 {
        self.parts.iter().map(|p| p.bytes).sum()
    }

    pub fn seconds(&self) -> f64 {
        self.parts.iter().map(|p| p.seconds).sum()
    }

    pub fn push(
        &mut self,
        key: impl Into<String>,
        value: impl Into<String>,
        bytes: f64,
        seconds: f64,
    ) {
        self.parts.push(Part {
            key: key.into(),
            value: value.into(),
            bytes,
            seconds,
        });
    }

    /// Add another estimate's parts (`times` runs of it).
    pub fn add(&mut self, other: &Estimate, times: f64) {
        for p in &other.parts {
            self.parts.push(Part {
                bytes: p.bytes, // runs one after the other (or their memory is counted by the caller)
                seconds: p.seconds * times,
                ..p.clone()
            });
        }
    }

    /// Refuse what does not fit `limits`, naming the part with the largest share.
    pub fn check(&self, limits: &Limits) -> Result<(), ResourceError> {
        let largest = |f: fn(&Part) -> f64| {
            self.parts
                .iter()
                .max_by(|a, b| f(a).total_cmp(&f(b)))
                .cloned()
        };
        let bytes = self.bytes();
        if let Some(available) = limits.memory_bytes {
            // NaN-safe: an unbounded or undefined estimate is refused too.
            if bytes.is_nan() || bytes > available {
                let p = largest(|p| p.bytes).expect("a positive estimate has a part");
                return Err(ResourceError::Memory {
                    key: p.key,
                    value: p.value,
                    need: format_bytes(bytes),
                    available: format_bytes(available),
                });
            }
        }
        let seconds = self.seconds();
        if let Some(budget) = limits.seconds {
            if seconds.is_nan() || seconds > budget {
                let p = largest(|p| p.seconds).expect("a positive estimate has a part");
                return Err(ResourceError::Work {
                    key: p.key,
                    value: p.value,
                    need: format_seconds(seconds),
                    budget: format_seconds(budget),
                });
            }
        }
        Ok(())
    }
}

/// `n` as f64 (sizes are far below 2⁵³ by the time they fit in memory; the estimate only needs
/// to be monotone).
fn f(n: usize) -> f64 {
    n as f64
}

/// The assembled FEM model and integrator state.
pub fn model(s: &Scenario) -> Estimate {
    let mut e = Estimate::default();
    let ne = s.beam.elements;
    e.push(
        "beam.elements",
        ne.to_string(),
        f(ne) * BYTES_PER_ELEMENT,
        0.0,
    );
    e
}

/// A nonlinear time simulation of `samples` samples (the key that sets them: `samples_key`),
/// storing `series` f64 per sample.
pub fn time_simulation(s: &Scenario, samples_key: &str, samples: usize, series: usize) -> Estimate {
    let mut e = model(s);
    let (ne, sub) = (s.beam.elements, s.sampling.substeps);
    e.push(
        format!("{samples_key} × sampling.substeps × beam.elements"),
        format!("{samples} × {sub} × {ne}"),
        f(samples) * f(series) * 8.0,
        f(samples) * f(sub) * f(ne) * SECONDS_PER_ELEMENT_STEP,
    );
    let iters = s.integrator.newton_max_iter;
    e.push(
        "integrator.newton_max_iter × beam.elements",
        format!("{iters} × {ne}"),
        0.0,
        f(iters) * f(ne) * SECONDS_PER_ELEMENT_ITERATION,
    );
    e
}

/// `aeroctl modes`: the dense symmetric eigenproblem on all DOFs.
pub fn modes(s: &Scenario) -> Estimate {
    let mut e = model(s);
    let n = 2.0 * (f(s.beam.elements) + 1.0);
    e.push(
        "beam.elements",
        s.beam.elements.to_string(),
        6.0 * n * n * 8.0,
        SECONDS_PER_MODAL_CUBE * n * n * n,
    );
    e
}

/// `aeroctl flutter`: `points` dense `2n × 2n` eigenproblems plus the boundary's bisection.
pub fn flutter(s: &Scenario, points: usize) -> Estimate {
    let mut e = model(s);
    let n2 = 4.0 * (f(s.beam.elements) + 1.0);
    let modes = f(beam_fem::flutter::FLUTTER_TRACE_MODES);
    // Dense K, M, K⁻¹M, the 2n × 2n matrix and the eigen-solver's complex workspace.
    e.push(
        "beam.elements",
        s.beam.elements.to_string(),
        8.0 * n2 * n2 * 8.0,
        0.0,
    );
    e.push(
        "--points × beam.elements",
        format!("{points} × {}", s.beam.elements),
        f(points) * (8.0 + modes * 16.0 + 64.0),
        (f(points) + FLUTTER_BISECTION_STEPS) * SECONDS_PER_FLUTTER_CUBE * n2 * n2 * n2,
    );
    e
}

/// `Σ_{n=a}^{b} n^p` for `p` = 2 and 3 in closed form, in `f64` (no overflow; `a ≥ 1`).
fn power_sums(a: usize, b: usize) -> (f64, f64) {
    let s2 = |n: f64| n * (n + 1.0) * (2.0 * n + 1.0) / 6.0;
    let s3 = |n: f64| (n * (n + 1.0) / 2.0).powi(2);
    let (lo, hi) = (f(a) - 1.0, f(b));
    (s2(hi) - s2(lo), s3(hi) - s3(lo))
}

/// The ARX order sweep `min_order..=max_order` (set by `order_key`, given as `order_value`) on `rows` estimation
/// samples (+ `validation` held out; both set by `samples_key`): the QR factorization of the
/// largest order's regressor, `rows × (2 max_order + 1)²`, then per order `n` the walk and the
/// poles, `Σ (α n³ + β n²)` ([`SECONDS_PER_ARX_ORDER_CUBE`], [`SECONDS_PER_ARX_ORDER_SQUARE`]).
pub fn arx_sweep(
    (order_key, order_value): (&str, &str),
    samples_key: &str,
    rows: usize,
    validation: usize,
    (min_order, max_order): (usize, usize),
) -> Estimate {
    let mut e = Estimate::default();
    let cols = 2.0 * f(max_order) + 1.0;
    e.push(
        format!("{order_key} × {samples_key}"),
        format!("{max_order} × {}", rows + validation),
        // The regressor and its factor, plus the validation runs' outputs.
        2.0 * f(rows) * cols * 8.0 + f(validation) * 16.0,
        SECONDS_PER_ARX_ROW_COLUMN2 * (f(rows) + f(validation)) * cols * cols,
    );
    let (squares, cubes) = power_sums(min_order.max(1), max_order.max(1));
    e.push(
        order_key,
        order_value,
        // One order's companion matrix and eigen-solver workspace at a time.
        4.0 * cols * cols * 8.0,
        SECONDS_PER_ARX_ORDER_CUBE * cubes
            + SECONDS_PER_ARX_ORDER_SQUARE * squares
            // Σ (2n + 1)³ ≤ 8 Σ n³ + 12 Σ n² + 7 Σ n (n ≥ 1), bounded by 8 Σ n³ + 19 Σ n².
            + SECONDS_PER_ARX_DEFICIENT_CUBE * (8.0 * cubes + 19.0 * squares),
    );
    e
}

/// `aeroctl identify`: two experiments on the FEM, the order sweep and the output spectrum.
pub fn identify(s: &Scenario) -> Estimate {
    let id = &s.identification;
    let mut e = time_simulation(s, "identification.samples", id.samples, 2);
    let val = time_simulation(
        s,
        "identification.validation_samples",
        id.validation_samples,
        2,
    );
    // The model is built twice but one after the other: count the records, not the models.
    e.parts.extend(val.parts.into_iter().skip(1));
    e.add(
        &arx_sweep(
            ("identification.max_order", &id.max_order.to_string()),
            "identification.samples + validation_samples",
            id.samples,
            id.validation_samples,
            (1, id.max_order),
        ),
        1.0,
    );
    e
}

/// One γ search on a generalized plant of `states` states.
pub fn gamma_search(key: &str, value: String, states: usize) -> Estimate {
    let mut e = Estimate::default();
    let n = f(states);
    e.push(
        key,
        value,
        // Hamiltonian/symplectic pencils of size 2n, a few dozen work matrices.
        40.0 * (2.0 * n) * (2.0 * n) * 8.0,
        SECONDS_GAMMA_SEARCH_17 * (n / 17.0).powi(3),
    );
    e
}

/// `aeroctl hinfstruct`: at most `max_iterations` iterations from each start (`random_starts`
/// and one reduced full-order design per plant), each evaluating the H∞ norm and gradient of
/// every plant's closed loop (`states + order` states) [`EVALUATIONS_PER_ITERATION`] times.
pub fn hinfstruct(
    (states, order): (usize, usize),
    plants: usize,
    random_starts: usize,
    max_iterations: usize,
) -> Estimate {
    let mut e = Estimate::default();
    let closed = f(states) + f(order);
    let starts = f(random_starts) + f(plants);
    e.push(
        "--max-iterations × starts × --plant × (states + --order)",
        format!("{max_iterations} × {starts} × {plants} × ({states} + {order})"),
        // Each plant's closed loop and its Hamiltonian pencil, a few dozen work matrices.
        f(plants) * 40.0 * (2.0 * closed) * (2.0 * closed) * 8.0,
        f(max_iterations)
            * starts
            * f(plants)
            * EVALUATIONS_PER_ITERATION
            * SECONDS_NORM_EVALUATION_17
            * (closed / 17.0).powi(3),
    );
    e
}

/// Polynomial degree of a weight (its states).
fn weight_states(w: &hinf::weights::Weight) -> usize {
    use hinf::weights::Weight;
    match w {
        Weight::Gain { .. } => 0,
        Weight::Discrete { den, .. } | Weight::Continuous { den, .. } => {
            den.len().saturating_sub(1)
        }
    }
}

/// The synthesis stage on the identified model (its largest possible order).
pub fn design(s: &Scenario) -> Estimate {
    let order = s.synthesis.order.unwrap_or(s.identification.max_order);
    let key = if s.synthesis.order.is_some() {
        "synthesis.order"
    } else {
        "identification.max_order"
    };
    let states = order
        .saturating_add(weight_states(&s.synthesis.w_y))
        .saturating_add(weight_states(&s.synthesis.w_u))
        .saturating_add(1);
    gamma_search(key, order.to_string(), states)
}

/// `aeroctl simulate` (a controller of `controller_states` states in the loop, if any).
pub fn simulate(s: &Scenario, controller_states: usize) -> Estimate {
    let n = s.simulation.samples;
    let mut e = time_simulation(s, "simulation.samples", n, 4);
    if controller_states > 0 {
        let k = f(controller_states);
        e.push(
            "controller states × simulation.samples",
            format!("{controller_states} × {n}"),
            k * k * 8.0,
            f(n) * k * k * 1e-9,
        );
    }
    e
}

/// `aeroctl design` (with the experiment unless `from_saved`).
pub fn design_command(s: &Scenario, from_saved: bool) -> Estimate {
    let mut e = if from_saved {
        Estimate::default()
    } else {
        identify(s)
    };
    e.add(&design(s), 1.0);
    e.add(&envelope_models(s), 1.0);
    e
}

/// The exact ZOH models of `synthesis.robust_over` and its envelope check: one dense `2n × 2n`
/// model per check point (the design models are among them), each about one flutter
/// eigenproblem's work, sized at the largest model over the grid's ends and design values (a
/// key such as `beam.elements` grows it: `robust_over = {"beam.elements" = [10, 20]}` with
/// `envelope_range = [10, 100000]` asked for 280 GB before this estimate).
fn envelope_models(s: &Scenario) -> Estimate {
    let mut e = Estimate::default();
    let Ok(Some((key, grid))) = s.envelope_grid() else {
        return e;
    };
    let ends = [grid.first(), grid.last()];
    let elements = ends
        .into_iter()
        .flatten()
        .chain(grid.iter().filter(|p| p.design))
        .filter_map(|p| s.with_value(&key, p.value.clone()).ok())
        .map(|v| v.beam.elements)
        .max()
        .unwrap_or(s.beam.elements);
    let n2 = 4.0 * (f(elements) + 1.0);
    e.push(
        "synthesis.robust_over check points × beam.elements",
        format!("{} × {elements}", grid.len()),
        4.0 * n2 * n2 * 8.0,
        f(grid.len()) * SECONDS_PER_FLUTTER_CUBE * n2 * n2 * n2,
    );
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default scenarios fit the default budget (else every user would need --yes; the
    /// whole reproduction's estimate is checked in `reproduce`'s tests).
    #[test]
    fn defaults_fit_the_default_budget() {
        let h = Scenario::load("harmonic", &[]).unwrap();
        let f = Scenario::load("flutter", &[]).unwrap();
        let lim = Limits {
            memory_bytes: Some(1e9),
            seconds: Some(DEFAULT_WORK_BUDGET_SECONDS),
        };
        modes(&h).check(&lim).unwrap();
        flutter(&f, 81).check(&lim).unwrap();
    }

    /// A huge size is refused naming its key and value, with no overflow in the message.
    #[test]
    fn huge_sizes_name_their_key() {
        let lim = Limits {
            memory_bytes: Some(16e9),
            seconds: Some(DEFAULT_WORK_BUDGET_SECONDS),
        };
        let s = Scenario::load("harmonic", &["beam.elements=3000".into()]).unwrap();
        let err = modes(&s).check(&lim).unwrap_err().to_string();
        assert!(
            err.contains("beam.elements = 3000") && err.contains("--yes"),
            "{err}"
        );
        let s = Scenario::load("harmonic", &[format!("simulation.samples={}", i64::MAX)]).unwrap();
        let err = simulate(&s, 0).check(&lim).unwrap_err().to_string();
        assert!(
            err.contains("simulation.samples") && err.contains("memory"),
            "{err}"
        );
        assert!(!err.contains("e308"), "{err}");
    }

    /// Reference: the user CPU times the constants were fitted to (docs of
    /// [`SECONDS_PER_ARX_ORDER_CUBE`] and [`SECONDS_PER_ARX_DEFICIENT_CUBE`]; 4000 rows;
    /// N = 100, 0.12 s, is mostly the process's start and the CSV and is left out). The
    /// estimate bounds both kinds of record, so it is at least every measurement, and on
    /// full-rank data (no SVD) at most 3.5 times it.
    #[test]
    fn the_arx_estimate_bounds_its_measurements() {
        let estimate =
            |a, b| arx_sweep(("--orders", "a..b"), "--data rows", 4000, 0, (a, b)).seconds();
        for (n, measured) in [(200, 1.14), (300, 4.07), (400, 9.95), (600, 38.1)] {
            let e = estimate(1, n);
            assert!(
                (1.0..3.5).contains(&(e / measured)),
                "orders 1..{n}: estimated {e:.2} s, measured {measured} s"
            );
        }
        let deficient = estimate(12, 600);
        assert!(
            deficient >= 61.0,
            "orders 12..600: estimated {deficient:.1} s, measured 61 s"
        );
        // Orders 10..20 cost what 1..20 costs less 1..9.
        let part = |a, b| arx_sweep(("k", "v"), "r", 100, 0, (a, b)).parts[1].seconds;
        assert!((part(10, 20) - (part(1, 20) - part(1, 9))).abs() < 1e-15);
    }

    #[test]
    fn units_read_well() {
        assert_eq!(format_bytes(1536.0), "1.5 KiB");
        assert_eq!(format_bytes(24.0 * 1024f64.powi(4)), "24.0 TiB");
        assert_eq!(format_seconds(30.0), "30.0 s");
        assert_eq!(format_seconds(600.0), "10 min");
        assert_eq!(format_bytes(f64::INFINITY), "an unbounded amount");
    }
}
