//! Continuous-time `hinfsyn` on the 78 COMPleib plants (tests/data/compleib, COMPleib 1.1,
//! F. Leibfritz), every result judged by tests/common/compleib.rs, which trusts nothing the
//! solver reports: the loop `u = K y` is closed on the plant as given by its own formula,
//! stability from an eigenvalue decomposition with the relative margin 1e-8 of issue 25, the
//! norm the larger of a refined frequency grid and lti's level-set value.
//!
//! References: `gamma_ref` of refs.json (SLICOT through slycot: the optimum of a verified
//! SB10FD bisection of relative width 1e-7 on the 11 regular plants, the best verified norm
//! over an ε-regularized SB10FD series on the singular ones, an upper bound of the infimum).
//!
//! * **Guarantee, every plant:** a returned controller stabilizes with the margin, its
//!   verified norm is ≤ γ (1 + 1e-6), the bracket's lower end and the proven lower bound are
//!   at most the verified norm and, on regular plants, at most the proven optimum
//!   `gamma_ref (1 + 1e-6)`; REA4 ((A, B₂) not stabilizable) is an error saying no
//!   controller stabilizes it. A plant may end in an error only if listed in [`UNSOLVED`].
//! * **Optimality:** the verified norm within 1e-3 of `gamma_ref` or below it, on every plant
//!   but those of [`UNSOLVED`] and [`SUBOPTIMAL`] (with the reason found).
//!
//! All 78 plants run (ROC4 was left out while it ended in an error after ~3 minutes in the
//! LMI fallback; since the Cayley frequency is the plant's spectral radius its ε-series
//! verifies in 0.5 s).

// `!(x <= bound)` on purpose: a NaN must fail these checks, not pass them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
mod common;

use common::compleib::{header, judge, plants, row, Outcome};

/// Plants on which `hinfsyn` ends in an error (no false claim, but no controller), why:
/// none.
const UNSOLVED: &[&str] = &[];

/// Plants solved and verified but more than 1e-3 above `gamma_ref`, why: none (NN3 +2.2 %
/// and ROC4 +68 % with the Cayley route alone are below the reference since the native
/// continuous continuation of the ε-series, `hinf::native_series`).
const SUBOPTIMAL: &[&str] = &[];

fn outcomes() -> Vec<Outcome> {
    lti::sequential_dense_kernels();
    let plants = plants();
    assert_eq!(plants.len(), 78, "the 78 plants of tests/data/compleib");
    println!("{}", header());
    plants
        .iter()
        .map(|p| {
            let o = judge(p);
            println!("{}", row(&o));
            o
        })
        .collect()
}

#[test]
fn compleib_guarantees_and_optimality() {
    let all = outcomes();
    let mut failures = Vec::new();
    for o in &all {
        let name = o.name.as_str();
        for g in &o.guarantee {
            failures.push(format!("{name}: {g}"));
        }
        match (&o.error, UNSOLVED.contains(&name)) {
            (Some(e), false) => failures.push(format!("{name}: {e}")),
            (None, true) => failures.push(format!(
                "{name}: listed as unsolved but solved: update UNSOLVED"
            )),
            _ => {}
        }
        match (&o.suboptimal, SUBOPTIMAL.contains(&name)) {
            (Some(s), false) => failures.push(format!("{name}: {s}")),
            (None, true) if o.error.is_none() => failures.push(format!(
                "{name}: listed as suboptimal but within 1e-3: update SUBOPTIMAL"
            )),
            _ => {}
        }
    }
    let pass = all.iter().filter(|o| o.pass()).count();
    println!("pass {pass} of {}", all.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The seeded random continuous suite of tests/common/random_continuous.rs (32 plants,
/// `D₂₁ = 0`, `D₁₂` deficient, both zero, an imaginary-axis zero of `P₁₂`): no reference, so
/// the guarantee only — every plant solved, the controller stable with the margin, its
/// verified norm ≤ γ (1 + 1e-6), the lower bounds at most the verified norm.
#[test]
fn random_continuous_singular_suite_guarantees() {
    lti::sequential_dense_kernels();
    println!("{}", header());
    let failures: Vec<String> = common::random_continuous::suite()
        .iter()
        .flat_map(|rp| judged_problems(rp, rp.label()))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `rp` judged (its table row printed), and each problem found prefixed with `label`.
fn judged_problems(rp: &common::random_continuous::RandomPlant, label: String) -> Vec<String> {
    let o = judge(&rp.into());
    println!("{label}: {}", row(&o));
    o.problems()
        .into_iter()
        .map(|p| format!("{label}: {p}"))
        .collect()
}

/// Plants of other seeds' suites (`examples/compleib --random --seed S`) that once failed,
/// with the same guarantee as above. Seed 15 #30 (`D₁₂ = D₂₁ = 0`, 10 states): at relative
/// ε = 1e-8 the Cayley route's discrete controller had a pole at z = −1 to working precision,
/// whose map back to continuous time (`A_d + I` singular) ended the whole ε-series with an
/// error after 108 s; such a controller is now refused like an unstable one and the larger ε
/// give a verified controller.
#[test]
fn random_continuous_plants_that_failed() {
    /// (seed, plant index) of each plant that once failed; more join as they are found.
    const FAILED_ONCE: [(u64, usize); 1] = [(15, 30)];
    lti::sequential_dense_kernels();
    let failures: Vec<String> = FAILED_ONCE
        .iter()
        .flat_map(|&(seed, index)| {
            let rp = common::random_continuous::plant(index, seed);
            judged_problems(&rp, format!("seed {seed} {}", rp.label()))
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Continuous `h2syn` (two CAREs, DGKF) on the regular COMPleib plants with `D₁₁ = 0`
/// against SLICOT SB10HD (golden file tests/data/compleib/h2_sb10hd.json, made by
/// benches/compleib_h2_slycot.py): the loop closed here is stable and its H2 norm (lti's
/// Lyapunov-based `h2_norm` on our own closed-loop formula) equals SB10HD's closed-loop norm
/// to 1e-6 relative — both are the unique optimum, computed by two independent Riccati
/// solvers. Measured: ≤ 6e-12 on eight plants, 1.5e-7 on the 40-state beam EB5 (ours the
/// higher: our CARE solution of that ill-conditioned beam model is the less accurate one);
/// 1e-6 bounds that with a margin, and a wrong controller (not the optimum) is off by far
/// more (the H2 norm is quadratic in the controller's error only at the optimum).
#[test]
fn compleib_h2_matches_sb10hd() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/compleib/h2_sb10hd.json"
    );
    let golden: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let golden = golden["plants"].as_object().unwrap();
    assert_eq!(
        golden.len(),
        9,
        "the 11 regular plants less AC4, NN13 (D11 != 0)"
    );
    let mut failures = Vec::new();
    for p in plants().iter().filter(|p| golden.contains_key(&p.name)) {
        let want = golden[&p.name]["h2_norm"].as_f64().unwrap();
        let r = hinf::h2syn(&p.sys, p.nmeas, p.ncon).expect("h2syn on a regular plant");
        let cl = common::compleib::close_loop(&p.sys, p.nmeas, p.ncon, &r.controller);
        let stable = cl.poles().unwrap().iter().all(|l| l.re < 0.0);
        let got = lti::h2_norm(&cl).unwrap();
        println!(
            "{:<6} h2 {got:.12e} SB10HD {want:.12e} rel {:.1e}",
            p.name,
            (got - want).abs() / want
        );
        if !stable || !((got - want).abs() <= 1e-6 * want) {
            failures.push(format!(
                "{}: stable {stable}, H2 {got} against SB10HD {want}",
                p.name
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
