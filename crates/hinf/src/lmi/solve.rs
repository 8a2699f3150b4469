//! LMI problems `min cᵀx s.t. F_i(x) ⪰ margin·I` solved with Clarabel's PSD cone, and the
//! mapping of every Clarabel `SolverStatus` to a typed outcome — in this one place.
//!
//! Clarabel's conic form is `min cᵀx` s.t. `s = b − A x ∈ K`; a PSD constraint on a
//! symmetric `F(x) = F₀ + Σ x_k F_k` uses the scaled upper-triangle vectorization
//! `svec(F) = [F₁₁, √2 F₁₂, F₂₂, √2 F₁₃, …]` (column-major upper triangle, off-diagonals
//! times √2 so that `svec(A)ᵀsvec(B) = tr(AB)`), hence `b = svec(F₀)`, `A_{:,k} = −svec(F_k)`.
#![allow(non_snake_case)]

use super::affine::Aff;
use crate::HinfError;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

extern "C" {
    /// OpenBLAS's thread-count setter (the system library, linked by build.rs).
    fn openblas_set_num_threads(num_threads: std::os::raw::c_int);
}

/// Run OpenBLAS single-threaded, once per process. Clarabel's PSD cone calls LAPACK on small
/// dense blocks, where threads buy nothing; with the default thread pool the solves on this
/// 2-core machine came out different (and failed the SGC97 Ex. 7 and H2 tests) while one
/// thread reproduces them — results must not depend on the thread count.
fn single_threaded_blas() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // SAFETY: a plain setter of OpenBLAS's global configuration, called before any solve.
    ONCE.call_once(|| unsafe { openblas_set_num_threads(1) });
}

/// Solver limits and acceptance (defaults: Clarabel's tolerances, 200 iterations, 60 s —
/// the SDPs here are small; a hung solve is a bug, so both limits are always set).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct LmiOptions {
    pub max_iter: u32,
    pub time_limit_s: f64,
    /// Strictness margin: `F(x) ⪰ margin · I` in place of `F(x) ≻ 0`.
    pub margin: f64,
    /// Accept Clarabel's `AlmostSolved` (reduced accuracy) — the result is still verified
    /// by rebuilding the controller and checking the closed loop (default on, per the
    /// lessons in DESIGN.md).
    pub accept_almost_solved: bool,
    /// Accept a `NumericalError` / `InsufficientProgress` stop whose primal and dual
    /// residuals are both below this value as `Inaccurate` (default 1e-6): on these synthesis
    /// LMIs Clarabel often stalls at the optimum's boundary with residuals ~1e-8; the
    /// controller is rebuilt and verified on the closed loop either way. 0 disables.
    pub accept_stalled_below: f64,
    /// Most solves of the projected H∞ problem, each in the coordinates the previous one
    /// suggests (see `hinfsyn_lmi`; stops earlier when γ changes by < 1e-7 relative; 0 is
    /// taken as 1). Default 3: on SB10DD's example (Riccati γ_opt = 111.29320) pass 1 stalls
    /// at 110.678 (an inaccurate point below γ_opt), passes 2, 3, 4 give 111.29383,
    /// 111.29353, 111.29404: settled to ~5e-6 from the second pass on. When the last two
    /// differ by more than 1e-4 relative, `passes + 1` trace-regularized passes and one
    /// plain pass follow (see `hinfsyn_lmi`).
    pub passes: usize,
    pub verbose: bool,
}

impl Default for LmiOptions {
    fn default() -> Self {
        Self {
            max_iter: 200,
            time_limit_s: 60.0,
            margin: 1e-8,
            accept_almost_solved: true,
            accept_stalled_below: 1e-6,
            passes: 3,
            verbose: false,
        }
    }
}

/// Solution quality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LmiAccuracy {
    Solved,
    /// Clarabel's `AlmostSolved`, or a stalled solve with small residuals (see
    /// [`LmiOptions::accept_stalled_below`]).
    Inaccurate,
}

/// A solved LMI problem.
#[derive(Debug, Clone)]
pub struct LmiSolution {
    pub x: Vec<f64>,
    pub objective: f64,
    /// Clarabel's dual objective: a lower bound on the optimum up to the residuals.
    pub dual_objective: f64,
    pub accuracy: LmiAccuracy,
    pub primal_residual: f64,
    pub dual_residual: f64,
    pub iterations: u32,
}

fn svec_index(r: usize, c: usize) -> usize {
    c * (c + 1) / 2 + r
}

/// Clarabel's default static regularization of the KKT system.
const STATIC_REGULARIZATION: f64 = 1e-8;
/// The retry's, after a failure within [`EARLY_FAILURE`] iterations.
const RETRY_STATIC_REGULARIZATION: f64 = 1e-7;
/// Iterations within which a numerical failure is a failure of the start, not of the solve.
const EARLY_FAILURE: u32 = 3;

/// Minimize `cᵀx` subject to `F_i(x) ⪰ margin·I` for each (symmetric) `F_i`.
pub fn solve_lmis(
    nvars: usize,
    c: &[f64],
    lmis: &[Aff],
    opts: &LmiOptions,
) -> Result<LmiSolution, HinfError> {
    let mut rows_b: Vec<f64> = Vec::new();
    let mut trip: BTreeMap<(usize, usize), f64> = BTreeMap::new(); // (col = var, row) -> value
    let mut cones = Vec::new();
    let s2 = 2f64.sqrt();
    for F in lmis {
        let n = F.rows();
        let off = rows_b.len();
        let dim = n * (n + 1) / 2;
        rows_b.resize(off + dim, 0.0);
        for cc in 0..n {
            for r in 0..=cc {
                let w = if r == cc { 1.0 } else { s2 };
                let v = F.constant[(r, cc)] - if r == cc { opts.margin } else { 0.0 };
                rows_b[off + svec_index(r, cc)] = w * v;
            }
        }
        for &(var, r, cc, a) in &F.terms {
            if r > cc {
                continue; // the symmetric counterpart (cc, r) carries the same coefficient
            }
            let w = if r == cc { 1.0 } else { s2 };
            *trip.entry((var, off + svec_index(r, cc))).or_insert(0.0) -= w * a;
        }
        cones.push(SupportedConeT::PSDTriangleConeT(n));
    }
    let m = rows_b.len();
    // CSC assembly (BTreeMap iterates column-major by construction)
    let mut colptr = vec![0usize; nvars + 1];
    let mut rowval = Vec::with_capacity(trip.len());
    let mut nzval = Vec::with_capacity(trip.len());
    for (&(col, row), &v) in &trip {
        if v != 0.0 {
            colptr[col + 1] += 1;
            rowval.push(row);
            nzval.push(v);
        }
    }
    for j in 0..nvars {
        colptr[j + 1] += colptr[j];
    }
    let A = CscMatrix::new(m, nvars, colptr, rowval, nzval);
    single_threaded_blas();
    let P = CscMatrix::zeros((nvars, nvars));
    // a solve that fails in its first iterations (the KKT system of the starting point is
    // too ill-conditioned to factor) is retried once with more static regularization of
    // that system: deterministic, and it does not change a solve that succeeds
    let solve = |static_regularization: f64| -> Result<DefaultSolver<f64>, HinfError> {
        let settings = DefaultSettingsBuilder::default()
            .max_iter(opts.max_iter)
            .time_limit(opts.time_limit_s)
            .verbose(opts.verbose)
            // chordal decomposition off: DESIGN.md's lesson on these dense synthesis LMIs
            .chordal_decomposition_enable(false)
            .static_regularization_constant(static_regularization)
            .build()
            .map_err(|e| HinfError::Lmi {
                status: "settings".into(),
                detail: format!("{e:?}"),
            })?;
        let mut solver = DefaultSolver::new(&P, c, &A, &rows_b, &cones, settings).map_err(|e| {
            HinfError::Lmi {
                status: "setup".into(),
                detail: format!("{e:?}"),
            }
        })?;
        solver.solve();
        Ok(solver)
    };
    let mut solver = solve(STATIC_REGULARIZATION)?;
    if matches!(
        solver.solution.status,
        SolverStatus::NumericalError | SolverStatus::InsufficientProgress
    ) && solver.solution.iterations <= EARLY_FAILURE
    {
        solver = solve(RETRY_STATIC_REGULARIZATION)?;
    }
    let sol = &solver.solution;
    let detail = format!(
        "{} iterations, primal residual {:.2e}, dual residual {:.2e}",
        sol.iterations, sol.r_prim, sol.r_dual
    );
    let ok = |accuracy| {
        Ok(LmiSolution {
            x: sol.x.clone(),
            objective: sol.obj_val,
            dual_objective: sol.obj_val_dual,
            accuracy,
            primal_residual: sol.r_prim,
            dual_residual: sol.r_dual,
            iterations: sol.iterations,
        })
    };
    let err = |status: &str| {
        Err(HinfError::Lmi {
            status: status.into(),
            detail: detail.clone(),
        })
    };
    match sol.status {
        SolverStatus::Solved => ok(LmiAccuracy::Solved),
        SolverStatus::AlmostSolved if opts.accept_almost_solved => ok(LmiAccuracy::Inaccurate),
        SolverStatus::AlmostSolved => {
            err("almost solved (reduced accuracy; rejected by accept_almost_solved = false)")
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            err("infeasible (no controller satisfies the LMIs at this level)")
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            err("unbounded (dual infeasible: the problem is ill-posed or badly scaled)")
        }
        SolverStatus::MaxIterations => err("iteration limit reached"),
        SolverStatus::MaxTime => err("time limit reached"),
        SolverStatus::NumericalError | SolverStatus::InsufficientProgress
            if sol.r_prim.max(sol.r_dual) <= opts.accept_stalled_below =>
        {
            ok(LmiAccuracy::Inaccurate)
        }
        SolverStatus::NumericalError => err("numerical failure"),
        SolverStatus::InsufficientProgress => err("numerical failure (insufficient progress)"),
        SolverStatus::CallbackTerminated | SolverStatus::Unsolved => err("not solved"),
    }
}
