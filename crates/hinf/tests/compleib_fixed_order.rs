//! `hinfstruct` on COMPleib plants (tests/data/compleib) along the ladder of orders 0, 1, 2
//! and full (`hinf::hinfstruct_orders`' rungs, tests/common/fixed_order_compleib.rs), every
//! controller judged independently (tests/common/compleib.rs: loop closed by the test's own
//! formula, poles by an eigendecomposition with the relative margin 1e-8, the norm the
//! larger of a refined grid and lti's level-set value).
//!
//! * **Guarantee, every plant and order:** the returned loop is stable with the margin, its
//!   verified norm is ≤ γ (1 + 1e-6), and the verified γ does not grow with the order
//!   (1e-9: two verifications of the same transfer function at relative accuracy 1e-10).
//! * **Published static output feedback** (refs.json `published_fixed_order`): HE4 and AC15
//!   within 2 % of the best published value (HIFOO 3.501 22.8382 and MATLAB hinfstruct
//!   22.8 on HE4; hinfstruct 15.2 and HIFOO 15.2919 on AC15) — the tolerance; both
//!   are local optima of a nonconvex problem, so doing better is allowed.
//! * **Full order** on the regular plants of the set: within 1e-3 of γ_opt (`gamma_ref`, a
//!   verified SB10FD bisection of relative width 1e-7).
//!
//! The 16 plants are the suite's plants of at most 5 states plus HE4 and HE5 (8 states),
//! regular and singular; the whole suite is examples/compleib_fixed_order.rs (BENCHMARKS.md).

// `!(x <= bound)` on purpose: a NaN must fail these checks, not pass them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
mod common;

use common::compleib::{plants, Plant};
use common::fixed_order_compleib::{best_published, broken_guarantees, ladder, orders, Rung};
use hinf::HinfstructOptions;

const PLANTS: &[&str] = &[
    "AC15", "HE4", "HE5", "AC4", "DIS5", "REA2", "AC2", "AC3", "AC11", "AC12", "AC16", "AC17",
    "HE1", "HE2", "REA1", "DIS2",
];

fn print(p: &Plant, rungs: &[Rung]) {
    for r in rungs {
        println!(
            "{:<5} order {}: gamma {:.9e} verified {:.9e} ({:.2} s, {})",
            p.name,
            r.order,
            r.gamma(),
            r.verified(),
            r.seconds,
            r.status()
        );
    }
}

/// Everything the module docs promise that fails on `p`.
fn failures(p: &Plant, rungs: &[Rung]) -> Vec<String> {
    let mut bad = broken_guarantees(p, rungs);
    for r in rungs.iter().filter(|r| r.result.is_none()) {
        bad.push(format!("{} order {}: {}", p.name, r.order, r.status()));
    }
    if let (Some(best), Some(sof)) = (best_published(&p.name, 0), rungs.first()) {
        if !(sof.order == 0 && sof.verified() <= best * 1.02) {
            bad.push(format!(
                "{}: static output feedback {} more than 2 % above the published {best}",
                p.name,
                sof.verified()
            ));
        }
    }
    if let (true, Some(g), Some(full)) = (p.regular, p.gamma_ref, rungs.last()) {
        if !(full.verified() <= g * (1.0 + 1e-3)) {
            bad.push(format!(
                "{}: full order {} more than 1e-3 above gamma_opt {g}",
                p.name,
                full.verified()
            ));
        }
    }
    bad
}

#[test]
fn fixed_order_ladder_is_verified_monotone_and_near_the_references() {
    lti::sequential_dense_kernels();
    let opts = HinfstructOptions::default();
    let set: Vec<Plant> = plants()
        .into_iter()
        .filter(|p| PLANTS.contains(&p.name.as_str()))
        .collect();
    assert_eq!(
        set.len(),
        PLANTS.len(),
        "every listed plant is in the suite"
    );
    let mut bad = Vec::new();
    for p in &set {
        let rungs = ladder(p, &orders(p), &opts);
        print(p, &rungs);
        bad.extend(failures(p, &rungs));
    }
    assert!(
        bad.is_empty(),
        "{} failures:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

// The checks must be able to fail: the same judge on AC15's ladder (0, 1) with the two
// verdicts swapped (the higher order then shows the higher norm) and with a static gain
// that does not stabilize (the order-0 answer times −10) reports both.
#[test]
fn the_judge_catches_unstable_loops_and_growth_with_the_order() {
    lti::sequential_dense_kernels();
    let p = plants().into_iter().find(|p| p.name == "AC15").unwrap();
    let mut rungs = ladder(&p, &[0, 1], &HinfstructOptions::default());
    assert!(broken_guarantees(&p, &rungs).is_empty());
    let (lo, hi) = (rungs[0].verdict.clone(), rungs[1].verdict.clone());
    assert!(
        hi.as_ref().unwrap().norm < lo.as_ref().unwrap().norm,
        "order 1 improves on AC15"
    );
    rungs[0].verdict = hi;
    rungs[1].verdict = lo;
    assert!(broken_guarantees(&p, &rungs)
        .iter()
        .any(|b| b.contains("grows with the order")));
    let r = rungs[0].result.as_mut().unwrap();
    r.controller.d = -&r.controller.d * 10.0;
    rungs[0].verdict = Some(common::compleib::verdict(
        &p.sys,
        p.nmeas,
        p.ncon,
        &r.controller,
    ));
    assert!(broken_guarantees(&p, &rungs[..1])
        .iter()
        .any(|b| b.contains("not stable")));
}

// The four guarantees session 11 found broken (crates/hinf/BENCHMARKS.md): NN17 at order 3
// reported γ = 2.635721 for a loop of exact norm 2.640858 (50 digits,
// lti/tests/data/hinf_norm_golden.json; controller gains of 1e12 that the loop cancels put
// every double-precision evaluator off by 1e-3), NN3 at order 4 likewise, TF1 at order 2
// returned a loop of relative margin 9.4e-10 < 1e-8. The judge raises lti's level-set value
// by its rounding estimate, so an uncertifiable γ fails here; so does a margin below 1e-8.
#[test]
fn ill_conditioned_and_near_axis_loops_are_not_reported_as_verified() {
    lti::sequential_dense_kernels();
    let opts = HinfstructOptions::default();
    let mut bad = Vec::new();
    for p in plants()
        .into_iter()
        .filter(|p| ["NN17", "NN3", "TF1"].contains(&p.name.as_str()))
    {
        let rungs = ladder(&p, &orders(&p), &opts);
        print(&p, &rungs);
        bad.extend(broken_guarantees(&p, &rungs));
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
