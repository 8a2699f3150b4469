//! Issue 12's random-plant suite (tests/common/random_plants.rs: seeded, four classes,
//! n = 2…25, half singular including both-zero and D11 ≠ 0 in the deficient rows/columns):
//! a subset here, the full 80 in `examples/random_suite.rs` (figures in BENCHMARKS.md).
//!
//! References, per plant:
//! * closed-loop stability by an eigenvalue decomposition of the closed loop;
//! * the closed-loop norm by a refined frequency grid (tests/common/independent.rs), not
//!   the level-set algorithm the search used: ≤ γ (1 + 1e-6);
//! * γ against the golden slycot reference (tests/data/random_suite_reference.json,
//!   benches/random_suite_slycot.py: the lowest verified AB13DD norm of SB10DD controllers,
//!   regularized by ε = 1e-2 … 1e-6 on singular plants): γ ≤ reference (1 + 1e-5);
//! * every proven lower bound (`gamma_lower_bound`) at most every independently verified
//!   closed-loop norm: ours and slycot's, up to the rounding of the two norm evaluations
//!   (1e-9 relative, the level-set accuracy).

// `!(x <= bound)` on purpose: a NaN must fail these checks, not pass them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
mod common;

use common::{independent, random_plants, suite_reference};
use hinf::{hinfsyn, HinfsynOptions};

/// Plants checked in `cargo test`: every third (27 of 80, all classes and structures).
fn subset() -> Vec<random_plants::SuitePlant> {
    (0..random_plants::SUITE_SIZE)
        .filter(|i| i % 3 == 0)
        .map(|i| random_plants::suite_plant(i, random_plants::SUITE_SEED))
        .collect()
}

#[test]
fn random_suite_subset_is_solved_verified_and_near_the_slycot_reference() {
    let refs = suite_reference::load();
    assert_eq!(
        refs.len(),
        random_plants::SUITE_SIZE,
        "one reference per plant"
    );
    let opts = HinfsynOptions::default();
    let mut problems = Vec::new();
    for p in subset() {
        let rf = &refs[p.index];
        assert_eq!(rf.index, p.index);
        suite_reference::check_fingerprint(rf, &p);
        let r = match hinfsyn(&p.sys, p.nmeas, p.ncon, &opts) {
            Ok(r) => r,
            Err(e) => {
                problems.push(format!("{}: not solved: {e}", p.label()));
                continue;
            }
        };
        let rho = independent::spectral_radius(&r.closed_loop);
        let grid = independent::hinf_norm_by_grid(&r.closed_loop);
        if !(rho < 1.0) {
            problems.push(format!("{}: closed loop unstable, rho = {rho}", p.label()));
        }
        if !(grid <= r.gamma * (1.0 + 1e-6)) {
            problems.push(format!(
                "{}: grid norm {grid} > gamma {} (1 + 1e-6)",
                p.label(),
                r.gamma
            ));
        }
        if !(r.gamma <= rf.gamma * (1.0 + 1e-5)) {
            problems.push(format!(
                "{}: gamma {} above the slycot reference {} ({}) by {:.2e}",
                p.label(),
                r.gamma,
                rf.gamma,
                rf.method,
                r.gamma / rf.gamma - 1.0
            ));
        }
        let upper = grid.min(rf.gamma).min(r.closed_loop_norm);
        if !(r.gamma_lower_bound <= upper * (1.0 + 1e-9)) {
            problems.push(format!(
                "{}: proven lower bound {} above a verified norm {upper}",
                p.label(),
                r.gamma_lower_bound
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

// Reference: the slycot norms of the golden file, upper bounds of γ_opt found without hinf.
// The frequency-domain bounds are attained values of `σ_max(P⊥G₁)` (and of the dual), so
// no stabilizing controller may do better; the tolerance 1e-9 is the accuracy of AB13DD's
// and of our peak evaluations. On all 80 plants (the bounds are cheap: no synthesis).
#[test]
fn proven_lower_bounds_never_exceed_a_verified_slycot_norm() {
    let refs = suite_reference::load();
    let mut problems = Vec::new();
    for p in random_plants::suite() {
        let rf = &refs[p.index];
        suite_reference::check_fingerprint(rf, &p);
        let g = hinf::GeneralizedPlant::new(p.sys.clone(), p.nmeas, p.ncon).unwrap();
        let bound = hinf::full_information::proven_lower_bound(&g).unwrap();
        if !(bound <= rf.gamma * (1.0 + 1e-9)) {
            problems.push(format!(
                "{}: bound {bound} > slycot's verified {} by {:.2e}",
                p.label(),
                rf.gamma,
                bound / rf.gamma - 1.0
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
