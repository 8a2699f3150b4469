//! ARX fits of one order, and of all orders `n = n_min … n_max` from one factorization.
//!
//! **One order** ([`fit_arx`]): build `[Φ | Y]` over the paper's `N = T − n − d` rows, Householder
//! QR, back substitution.
//!
//! **Sweep** ([`sweep`]): because the interleaved columns nest ([`crate::regressor`]), the
//! order-`n` regressor is the leading `p(n)` columns of the order-`n_max` one, but over
//! `n_max − n` *more* rows (the paper's `N = T − n` grows as `n` falls). The sweep therefore
//! 1. factors `[Φ_{n_max} | Y]` once (`O(N p_max²)`),
//! 2. walks down the orders: the triangle of order `n + 1` restricted to its leading `p(n)`
//!    columns, plus the single new row `t = n + d` absorbed by Givens rotations (`O(p²)`), is
//!    exactly the triangle of order `n` over its own `N = T − n − d` rows.
//!
//! Every order's `θ` and residual are thus those of its own least-squares problem with the
//! paper's row count, at the cost of one QR in total. The test `sweep_equals_independent_fits`
//! checks this against fresh factorizations.
//!
//! **Scaling.** Before factoring, `u` and `y` are multiplied by powers of two near the inverse
//! of their RMS values. Power-of-two scaling is exact in floating point (it changes no rounding);
//! it only makes the relative rank test on `diag(R)` independent of the physical units of `u`
//! and `y` (a tip displacement in metres and a force in newtons differ by many decades).
//!
//! **Rank.** Order `n` is numerically rank deficient if some `|R_jj| ≤ τ · max_i |R_ii|`, with
//! default `τ = max(N, p) · ε` (the convention of numpy's `matrix_rank` and MATLAB's `rank`,
//! applied to the triangular factor). Such an order is reported, never regularized.

use crate::data::IoData;
use crate::least_squares::{LsSolution, RankTest, Triangle};
use crate::model::ArxModel;
use crate::norm::norm2;
use crate::poles::DiscretePole;
use crate::regressor::ArxStructure;
use crate::SysidError;
use faer::Par;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Options of an order sweep (serde: the scenario's `[identification]` table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SweepOptions {
    /// Lowest order (≥ 1).
    pub min_order: usize,
    /// Highest order (≥ `min_order`).
    pub max_order: usize,
    /// Extra input delay `d` (samples) beyond the paper's one-step delay.
    pub delay: usize,
    /// Include the direct term `b_n u_{k+n}`.
    pub feedthrough: bool,
    /// Relative rank tolerance `τ` on `diag(R)`; `None` for `max(N, p) · ε`.
    pub rank_tolerance: Option<f64>,
}

impl Default for SweepOptions {
    fn default() -> Self {
        // Orders 1..15 as in the paper's RMSE figures (n = 5 and n = 12 are selected there);
        // the paper's strictly proper model without extra delay.
        Self {
            min_order: 1,
            max_order: 15,
            delay: 0,
            feedthrough: false,
            rank_tolerance: None,
        }
    }
}

impl SweepOptions {
    /// Check `1 ≤ min_order ≤ max_order` and the tolerance.
    pub fn validate(&self) -> Result<(), SysidError> {
        if self.min_order == 0 {
            return Err(SysidError::InvalidOrder {
                what: "min_order",
                value: 0,
                detail: String::new(),
            });
        }
        if self.max_order < self.min_order {
            return Err(SysidError::InvalidOrder {
                what: "max_order",
                value: self.max_order,
                detail: format!(" and >= min_order = {}", self.min_order),
            });
        }
        if let Some(tol) = self.rank_tolerance {
            if !(tol.is_finite() && (0.0..1.0).contains(&tol)) {
                return Err(SysidError::InvalidOption {
                    name: "rank_tolerance",
                    value: tol.to_string(),
                    allowed: "a finite number in [0, 1)".into(),
                });
            }
        }
        Ok(())
    }

    fn structure(&self, order: usize) -> ArxStructure {
        ArxStructure {
            order,
            delay: self.delay,
            feedthrough: self.feedthrough,
        }
    }
}

/// Free-run comparison with a held-out validation record, over samples `t ≥ n + d`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// Number of compared samples.
    pub samples: usize,
    /// `sqrt(mean((y − ŷ)²))` of the free-run simulation; `None` if it diverged to non-finite values.
    pub rmse: Option<f64>,
    /// `100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖)` (%); `None` if diverged or `y` is constant.
    pub fit_percent: Option<f64>,
}

/// Everything the sweep reports for one order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderFit {
    /// Order `n`.
    pub order: usize,
    /// Number of estimated coefficients `p = 2n (+1)`.
    pub parameters: usize,
    /// Regression rows `N = T − n − d`.
    pub rows: usize,
    /// The identified model (coefficients `a_i`, `b_i` as in the paper).
    pub model: ArxModel,
    /// The paper's one-step RMSE `J = sqrt(‖Y − Φθ‖² / N)` on the estimation data.
    pub one_step_rmse: f64,
    /// Residual sum of squares `‖Y − Φθ‖²`.
    pub ssr: f64,
    /// Akaike's criterion `N ln(SSR / N) + 2p`; `None` when `SSR = 0` (exact fit).
    pub aic: Option<f64>,
    /// Free-run error on the validation record, if one was given.
    pub validation: Option<Validation>,
    /// `max |z|` over the poles.
    pub max_pole_radius: f64,
    /// `max |z| < 1`.
    pub stable: bool,
    /// All poles, by decreasing radius.
    pub poles: Vec<DiscretePole>,
    /// `min_j |R_jj| / max_i |R_ii|` of the scaled regressor: how close to rank deficiency.
    pub diag_ratio: f64,
}

/// An order skipped because its regressor is numerically rank deficient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RankDeficiency {
    pub order: usize,
    /// Numerical rank.
    pub rank: usize,
    /// Number of regressor columns `p`.
    pub columns: usize,
    /// Column (interleaved order) with the smallest relative diagonal, and its name.
    pub column: usize,
    pub column_name: String,
    /// Its `|R_jj| / max |R_ii|`.
    pub ratio: f64,
    /// Tolerance it fell below.
    pub tolerance: f64,
}

impl RankDeficiency {
    /// The corresponding error.
    pub fn to_error(&self) -> SysidError {
        SysidError::RankDeficient {
            order: self.order,
            rank: self.rank,
            columns: self.columns,
            column: self.column,
            column_name: self.column_name.clone(),
            min_ratio: self.ratio,
            tolerance: self.tolerance,
        }
    }
}

/// Result of [`sweep`]: one [`OrderFit`] per full-rank order, ascending.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// The options used.
    pub options: SweepOptions,
    /// Sample time (s).
    pub dt: f64,
    /// Samples `T` of the estimation record.
    pub estimation_samples: usize,
    /// Samples of the validation record, if any.
    pub validation_samples: Option<usize>,
    /// Full-rank orders, ascending.
    pub fits: Vec<OrderFit>,
    /// Orders skipped as rank deficient, ascending.
    pub rank_deficient: Vec<RankDeficiency>,
}

impl SweepResult {
    /// The fit of order `n`, if it was identified.
    pub fn fit(&self, order: usize) -> Option<&OrderFit> {
        self.fits.iter().find(|f| f.order == order)
    }

    /// Orders whose identified model has a pole on or outside the unit circle, ascending
    /// (the paper treats them as `J = ∞`).
    pub fn unstable_orders(&self) -> Vec<usize> {
        self.fits
            .iter()
            .filter(|f| !f.stable)
            .map(|f| f.order)
            .collect()
    }
}

/// The order table for a terminal: one line per order, rank-deficient orders included.
impl std::fmt::Display for SweepResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let opt = |v: Option<f64>, prec: usize| match v {
            Some(v) => format!("{v:.prec$e}"),
            None => "-".to_string(),
        };
        writeln!(
            f,
            "{:>3} {:>5} {:>11} {:>13} {:>11} {:>8} {:>8} {:>6}",
            "n", "N", "J", "AIC", "val RMSE", "fit %", "max|z|", "stable"
        )?;
        let orders = self.options.min_order..=self.options.max_order;
        for n in orders {
            if let Some(r) = self.fit(n) {
                let val = r.validation.as_ref();
                let fit = val
                    .and_then(|v| v.fit_percent)
                    .map_or("-".to_string(), |p| format!("{p:.2}"));
                writeln!(
                    f,
                    "{:>3} {:>5} {:>11.4e} {:>13} {:>11} {:>8} {:>8.5} {:>6}",
                    n,
                    r.rows,
                    r.one_step_rmse,
                    opt(r.aic, 5),
                    opt(val.and_then(|v| v.rmse), 4),
                    fit,
                    r.max_pole_radius,
                    if r.stable { "yes" } else { "NO" }
                )?;
            } else if let Some(d) = self.rank_deficient.iter().find(|d| d.order == n) {
                writeln!(
                    f,
                    "{n:>3}  rank deficient: rank {} of {} ({} has |R_jj|/max = {:.1e})",
                    d.rank, d.columns, d.column_name, d.ratio
                )?;
            }
        }
        Ok(())
    }
}

/// Exact power of two closest (in log scale) to `1 / rms(x)`, or 1 for a zero signal.
fn power_of_two_scale(x: &[f64]) -> f64 {
    let ss = norm2(x.iter().copied());
    let rms = ss / (x.len().max(1) as f64).sqrt();
    if rms > 0.0 && rms.is_finite() {
        2.0_f64.powi(-(rms.log2().round() as i32))
    } else {
        1.0
    }
}

/// The data scaled by powers of two, with the factors to undo it.
struct Scaled {
    u: Vec<f64>,
    y: Vec<f64>,
    su: f64,
    sy: f64,
}

impl Scaled {
    fn new(data: &IoData) -> Self {
        let (su, sy) = (power_of_two_scale(&data.u), power_of_two_scale(&data.y));
        Self {
            u: data.u.iter().map(|v| v * su).collect(),
            y: data.y.iter().map(|v| v * sy).collect(),
            su,
            sy,
        }
    }

    /// Row `[φ_t | y_t]` of the order-`s.order` regression.
    fn row(&self, s: &ArxStructure, t: usize) -> Vec<f64> {
        let p = s.parameters();
        let mut row: Vec<f64> = (0..p).map(|c| s.entry(&self.u, &self.y, t, c)).collect();
        row.push(self.y[t]);
        row
    }
}

fn rank_tolerance(options_tol: Option<f64>, rows: usize, parameters: usize) -> f64 {
    options_tol.unwrap_or(rows.max(parameters) as f64 * f64::EPSILON)
}

fn check_validation(
    validation: Option<&IoData>,
    estimation: &IoData,
    s: &ArxStructure,
) -> Result<(), SysidError> {
    if let Some(v) = validation {
        v.validate()?;
        if v.dt != estimation.dt {
            return Err(SysidError::InvalidOption {
                name: "validation dt",
                value: v.dt.to_string(),
                allowed: format!("the estimation record's dt = {}", estimation.dt),
            });
        }
        if v.len() <= s.first_row() {
            return Err(SysidError::ValidationTooShort {
                order: s.order,
                samples: v.len(),
                initial: s.first_row(),
            });
        }
    }
    Ok(())
}

fn validate_free_run(model: &ArxModel, v: &IoData) -> Validation {
    let t0 = model.structure().first_row();
    let sim = model.simulate(&v.u, &v.y);
    let measured = &v.y[t0..];
    let samples = measured.len();
    let err = norm2(measured.iter().zip(&sim[t0..]).map(|(y, s)| y - s));
    let mean = measured.iter().sum::<f64>() / samples as f64;
    let spread = norm2(measured.iter().map(|y| y - mean));
    let finite = err.is_finite();
    Validation {
        samples,
        rmse: finite.then(|| err / (samples as f64).sqrt()),
        fit_percent: (finite && spread > 0.0).then(|| 100.0 * (1.0 - err / spread)),
    }
}

/// Turn a scaled least-squares solution into the reported fit.
fn finish(
    s: &ArxStructure,
    sol: &LsSolution,
    rank: &RankTest,
    rows: usize,
    scaled: &Scaled,
    dt: f64,
    validation: Option<&IoData>,
) -> Result<OrderFit, SysidError> {
    // Scaled model: (s_y y) = Σ a (s_y y) + Σ b' (s_u u)  ⇒  a unchanged, b = b' s_u / s_y.
    let (a, b_scaled) = s.paper_coefficients(&sol.theta);
    let b = b_scaled.iter().map(|b| b * scaled.su / scaled.sy).collect();
    let model = ArxModel {
        a,
        b,
        delay: s.delay,
        dt,
    };
    let ssr = sol.ssr / (scaled.sy * scaled.sy);
    let poles = model.poles()?;
    let max_pole_radius = poles.iter().map(|p| p.radius).fold(0.0, f64::max);
    let n_rows = rows as f64;
    Ok(OrderFit {
        order: s.order,
        parameters: s.parameters(),
        rows,
        one_step_rmse: (ssr / n_rows).sqrt(),
        ssr,
        aic: (ssr > 0.0).then(|| n_rows * (ssr / n_rows).ln() + 2.0 * s.parameters() as f64),
        validation: validation.map(|v| validate_free_run(&model, v)),
        max_pole_radius,
        stable: max_pole_radius < 1.0,
        poles,
        diag_ratio: rank.worst_ratio,
        model,
    })
}

fn deficiency(s: &ArxStructure, rank: &RankTest, tolerance: f64) -> RankDeficiency {
    RankDeficiency {
        order: s.order,
        rank: rank.rank,
        columns: s.parameters(),
        column: rank.worst_column,
        column_name: s.column_name(rank.worst_column),
        ratio: rank.worst_ratio,
        tolerance,
    }
}

/// Fit one ARX model of the given structure by Householder QR over the paper's `N = T − n − d`
/// rows; optionally compare its free run with a validation record.
pub fn fit_arx(
    estimation: &IoData,
    validation: Option<&IoData>,
    structure: &ArxStructure,
    rank_tolerance_override: Option<f64>,
) -> Result<OrderFit, SysidError> {
    estimation.validate()?;
    structure.validate()?;
    structure.check_samples(estimation.len())?;
    check_validation(validation, estimation, structure)?;
    let scaled = Scaled::new(estimation);
    let tri = Triangle::from_columns(
        &structure.augmented_columns(&scaled.u, &scaled.y, structure.first_row()),
        Par::Seq,
    );
    let rows = tri.rows();
    let tol = rank_tolerance(rank_tolerance_override, rows, structure.parameters());
    let rank = tri.rank_test(tol);
    if rank.rank < structure.parameters() {
        return Err(deficiency(structure, &rank, tol).to_error());
    }
    finish(
        structure,
        &tri.solve(),
        &rank,
        rows,
        &scaled,
        estimation.dt,
        validation,
    )
}

/// Fit every order `min_order ..= max_order` from one QR factorization (see the module docs),
/// on the calling thread.
///
/// Rank-deficient orders are listed in [`SweepResult::rank_deficient`] and skipped; if every
/// order is rank deficient the lowest one's [`SysidError::RankDeficient`] is returned.
pub fn sweep(
    estimation: &IoData,
    validation: Option<&IoData>,
    options: &SweepOptions,
) -> Result<SweepResult, SysidError> {
    sweep_with(estimation, validation, options, Par::Seq)
}

/// [`sweep()`] with the QR factorization's parallelism chosen by the caller: with
/// `Par::rayon(k)`, `k > 1`, the row segments of the factorization and the per-order reports
/// (poles, free-run validation) run on rayon's pool. The result
/// is identical bit for bit to the sequential one (fixed segments and reduction tree, see
/// `tall_skinny_qr`). For a sweep over many cases, parallelize across the cases instead and keep
/// `Par::Seq` here.
pub fn sweep_with(
    estimation: &IoData,
    validation: Option<&IoData>,
    options: &SweepOptions,
    par: Par,
) -> Result<SweepResult, SysidError> {
    estimation.validate()?;
    options.validate()?;
    let top = options.structure(options.max_order);
    top.check_samples(estimation.len())?;
    check_validation(validation, estimation, &top)?;
    let scaled = Scaled::new(estimation);

    let mut tri = Triangle::from_columns(
        &top.augmented_columns(&scaled.u, &scaled.y, top.first_row()),
        par,
    );
    // The walk down the orders is sequential (each triangle comes from the previous one) and
    // cheap; the per-order reports (poles, free run) are independent and may run in parallel.
    let mut solved = Vec::new();
    let mut rank_deficient = Vec::new();
    for order in (options.min_order..=options.max_order).rev() {
        let s = options.structure(order);
        if order < options.max_order {
            // Leading columns of order n+1, plus the row t = n + d that order n adds.
            tri = tri.leading(s.parameters());
            tri.add_row(&mut scaled.row(&s, s.first_row()));
        }
        debug_assert_eq!(tri.rows(), s.rows(estimation.len()));
        let tol = rank_tolerance(options.rank_tolerance, tri.rows(), s.parameters());
        let rank = tri.rank_test(tol);
        if rank.rank < s.parameters() {
            rank_deficient.push(deficiency(&s, &rank, tol));
            continue;
        }
        solved.push((s, tri.solve(), rank, tri.rows()));
    }
    let report = |(s, sol, rank, rows): &(ArxStructure, LsSolution, RankTest, usize)| {
        finish(s, sol, rank, *rows, &scaled, estimation.dt, validation)
    };
    // Collected in order either way, and the first error in that order is returned.
    let reports: Vec<Result<OrderFit, SysidError>> = match par {
        Par::Rayon(threads) if threads.get() > 1 => {
            solved.par_iter().with_max_len(1).map(report).collect()
        }
        _ => solved.iter().map(report).collect(),
    };
    let mut fits = reports.into_iter().collect::<Result<Vec<_>, _>>()?;
    fits.reverse();
    rank_deficient.reverse();
    if fits.is_empty() {
        return Err(rank_deficient[0].to_error());
    }
    Ok(SweepResult {
        options: options.clone(),
        dt: estimation.dt,
        estimation_samples: estimation.len(),
        validation_samples: validation.map(IoData::len),
        fits,
        rank_deficient,
    })
}
