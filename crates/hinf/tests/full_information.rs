//! The frequency-domain full-information bound `sup_θ σ_max(P⊥G₁)(e^{jθ})` that starts the
//! γ search (`hinf::full_information`), against independent references: bisection on the
//! solvability of the X-equation itself, the published γ_opt of SLICOT's SB10DD example,
//! and the verified γ of the search.

mod common;

use common::plants;
use common::{plant_from, vectors};
use hinf::discrete_riccati::full_information_margin;
use hinf::full_information::{full_information_bound, full_information_levels};
use hinf::{hinfsyn, GeneralizedPlant, HinfsynOptions};
use lti::SampleTime;

/// The γ-search benchmark plant and its exact one-sample shift, as the search sees it.
fn benchmark_plant() -> (lti::StateSpace, GeneralizedPlant) {
    let sys = plants::benchmark_plant();
    let gp = GeneralizedPlant::new(sys.clone(), 1, 1).unwrap();
    let (shifted, _, _) = hinf::regularize::shift_regularize(&gp).unwrap();
    (sys, shifted)
}

/// Smallest γ at which the X-equation is admissible, by bisection on its solvability
/// alone (the definition of the full-information level, no frequency response involved),
/// to `rel` relative.
fn x_equation_level(p: &GeneralizedPlant, mut lo: f64, mut hi: f64, rel: f64) -> f64 {
    assert!(full_information_margin(p, hi).is_ok());
    while hi - lo > rel * hi {
        let mid = 0.5 * (lo + hi);
        if full_information_margin(p, mid).is_ok() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

// Reference (independent method): on the benchmark the X-equation is lost where a pair of
// symplectic eigenvalues meets on the unit circle, so its level found by bisection on the
// Riccati solvability equals the peak of γ(θ). Tolerance: the bisection is run to 1e-9,
// and the peak is located to ~1e-12 (golden section to 1e-6 of a resonance width on a
// quadratic peak), so they agree within 2e-9 relative.
#[test]
fn bound_is_the_x_equation_level_on_the_benchmark() {
    let (_, p) = benchmark_plant();
    let b = full_information_bound(&p).unwrap();
    let level = x_equation_level(&p, 0.5, 1.0, 1e-9);
    assert!(
        (b.gamma / level - 1.0).abs() <= 2e-9,
        "bound {} at theta {}, X-equation level {level}",
        b.gamma,
        b.theta
    );
    // below the bound the X-equation must fail (the inertia of the Popov function at θ is
    // wrong there): the bound is a proof of infeasibility, not an estimate
    assert!(full_information_margin(&p, b.gamma * (1.0 - 1e-8)).is_err());
}

// Reference (the search's verified result): the bound is attained, hence ≤ γ_opt, and on
// this plant it is γ_opt (the state-feedback part binds): the γ returned, verified by
// lti::hinf_norm, lies within rel_tol (1e-6) above it.
#[test]
fn bound_brackets_the_verified_gamma_of_the_search() {
    let (sys, p) = benchmark_plant();
    let b = full_information_bound(&p).unwrap();
    let r = hinfsyn(&sys, 1, 1, &HinfsynOptions::default()).unwrap();
    assert!(
        b.gamma <= r.closed_loop_norm * (1.0 + 1e-12),
        "{b:?} {}",
        r.closed_loop_norm
    );
    assert!(r.gamma <= b.gamma * (1.0 + 1e-6), "{b:?} {}", r.gamma);
}

// Reference (dense grid, a direct evaluation of the definition): no grid angle exceeds the
// bound (it is the supremum), and the best grid value approaches it. 20 001 angles on
// [0, π] are 1.6e-4 apart, against a resonance half-width of ~1e-3 rad at the peak: the
// grid maximum is within 1e-4 relative of the peak.
#[test]
fn no_angle_of_a_dense_grid_exceeds_the_bound() {
    let (_, p) = benchmark_plant();
    let b = full_information_bound(&p).unwrap();
    let thetas: Vec<f64> = (0..=20_000)
        .map(|k| std::f64::consts::PI * k as f64 / 20_000.0)
        .collect();
    let best = full_information_levels(&p, &thetas)
        .into_iter()
        .flatten()
        .fold(0.0, f64::max);
    assert!(best <= b.gamma * (1.0 + 1e-12), "grid {best} > bound {b:?}");
    assert!(best >= b.gamma * (1.0 - 1e-4), "grid {best} bound {b:?}");
}

// Reference (published): SLICOT SB10DD's example has γ_opt ≈ 111.2932 (vector T1); the
// bound, a lower bound of γ_opt, must not exceed it (plus the 1e-6 of the search).
#[test]
fn bound_is_below_the_published_gamma_opt_of_sb10dd() {
    let v = vectors();
    let d = &v["vectors"]["T1"]["data"];
    let p = GeneralizedPlant::new(plant_from(d, SampleTime::Discrete(1.0)), 2, 2).unwrap();
    let b = full_information_bound(&p).unwrap();
    assert!(b.gamma > 0.0 && b.gamma <= 111.2932 * (1.0 + 1e-6), "{b:?}");
}
