//! `Regularization::Auto` on singular plants the exact shift cannot regularize, against an
//! analytic optimum, and the errors of the options.
use hinf::{hinfsyn, HinfError, HinfsynOptions, Method, Regularization, Route};
use lti::{SampleTime, StateSpace};

/// `x⁺ = 0.5x + w + u`, `z = x + 0.5w`, `y = x`: `D₁₂ = 0` and `D₂₁ = 0`, with `D₁₁ = 0.5`
/// in the deficient row and column (the shift applies to neither).
fn singular_plant() -> StateSpace {
    StateSpace::new(
        faer::mat![[0.5]],
        faer::mat![[1.0, 1.0]],
        faer::mat![[1.0], [1.0]],
        faer::mat![[0.5, 0.0], [0.0, 0.0]],
        SampleTime::Discrete(0.1),
    )
    .unwrap()
}

/// Reference (analytic): `y = x` reveals `w(k−1)` one sample late and `u(k)` acts on
/// `x(k+1)`, so every closed loop is `T(z) = 0.5 + z⁻¹ + z⁻² R(z)` with `R` any stable
/// transfer function (Youla, stable plant). By the Carathéodory–Fejér theorem the
/// infimum of `‖T‖∞` is the norm of the lower-triangular Toeplitz matrix
/// `[[0.5, 0], [1, 0.5]]`, `γ_opt = 0.5 + 1/√2`. The ε-series must return a controller
/// verified on this plant with γ within 1e-5 above it (the accuracy), never below,
/// and a proven lower bound below it.
#[test]
fn auto_solves_a_singular_plant_with_d11_in_the_deficient_row_and_column() {
    let gopt = 0.5 + 0.5f64.sqrt();
    let opts = HinfsynOptions::default();
    let r = hinfsyn(&singular_plant(), 1, 1, &opts).unwrap();
    assert!(matches!(r.route, Route::Epsilon { .. }), "{:?}", r.route);
    assert!(r.closed_loop.is_stable().unwrap());
    assert!(r.closed_loop_norm <= r.gamma * (1.0 + opts.rel_tol));
    assert!(
        r.closed_loop_norm >= gopt * (1.0 - 1e-9),
        "{}",
        r.closed_loop_norm
    );
    assert!(
        r.gamma <= gopt * (1.0 + 1e-5),
        "{} vs {gopt}: {:?}",
        r.gamma,
        r.preprocessing
    );
    assert!(r.gamma_lower_bound <= gopt);
    assert!(
        r.gamma_unregularized >= r.gamma_lower_bound && r.gamma_unregularized <= r.gamma,
        "{r:?}"
    );
    // without regularization the assumption is named
    let none = HinfsynOptions {
        regularization: Regularization::None,
        ..HinfsynOptions::default()
    };
    let e = hinfsyn(&singular_plant(), 1, 1, &none)
        .unwrap_err()
        .to_string();
    assert!(e.contains("D12 has full column rank"), "{e}");
    // the shift does not apply here: an error, not a silently different problem
    let shift = HinfsynOptions {
        regularization: Regularization::Shift,
        ..HinfsynOptions::default()
    };
    let e = hinfsyn(&singular_plant(), 1, 1, &shift)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shift does not apply"), "{e}");
}

/// Reference (definition of the ε-regularization): with an explicit ε the controller is
/// that of the regularized problem, verified on the plant as given, so its γ is at least
/// γ_opt = 0.5 + 1/√2 (above) and decreases with ε.
#[test]
fn explicit_epsilon_is_verified_on_the_plant_as_given() {
    let gopt = 0.5 + 0.5f64.sqrt();
    let at = |eps: f64| {
        let r = hinfsyn(
            &singular_plant(),
            1,
            1,
            &HinfsynOptions {
                regularization: Regularization::Epsilon(eps),
                ..HinfsynOptions::default()
            },
        )
        .unwrap();
        assert_eq!(r.route, Route::Epsilon { eps });
        assert!(r.closed_loop.is_stable().unwrap());
        assert!(r.closed_loop_norm <= r.gamma * (1.0 + 1e-6));
        r.gamma
    };
    let (g1, g2) = (at(1e-1), at(1e-3));
    assert!(g1 > g2 && g2 >= gopt * (1.0 - 1e-6), "{g1} {g2}");
}

/// Reference (PBH): `A = diag(2, 0.5)` with `B₂ = [0; 1]` leaves the unstable mode at 2
/// uncontrollable; `C₂ = [0, 1]` leaves it unobservable. Each error names the assumption and
/// the mode.
#[test]
fn stabilizability_and_detectability_errors_name_the_mode() {
    let plant = |b2: [f64; 2], c2: [f64; 2]| {
        StateSpace::new(
            faer::mat![[2.0, 0.0], [0.0, 0.5]],
            faer::mat![[1.0, b2[0]], [1.0, b2[1]]],
            faer::mat![[1.0, 1.0], [0.0, 0.0], [c2[0], c2[1]]],
            faer::mat![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
            SampleTime::Discrete(0.1),
        )
        .unwrap()
    };
    let opts = HinfsynOptions::default();
    let e = hinfsyn(&plant([0.0, 1.0], [1.0, 1.0]), 1, 1, &opts).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, HinfError::AssumptionFailed { .. }));
    assert!(
        s.contains("(A, B2) stabilizable") && s.contains("2.000000"),
        "{s}"
    );
    let s = hinfsyn(&plant([1.0, 1.0], [0.0, 1.0]), 1, 1, &opts)
        .unwrap_err()
        .to_string();
    assert!(
        s.contains("(C2, A) detectable") && s.contains("2.000000"),
        "{s}"
    );
}

/// Reference: the same analytic γ_opt by the LMI (no rank conditions), which the shipped
/// build has. Clarabel stops at ~1e-4 relative on small problems (DESIGN.md), and the
/// returned γ is the verified closed-loop norm, so it is ≥ γ_opt.
#[cfg(feature = "sdp")]
#[test]
fn lmi_solves_the_singular_plant_too() {
    let gopt = 0.5 + 0.5f64.sqrt();
    let r = hinfsyn(
        &singular_plant(),
        1,
        1,
        &HinfsynOptions {
            method: Method::Lmi,
            ..HinfsynOptions::default()
        },
    )
    .unwrap();
    assert_eq!(r.route, Route::Lmi);
    assert!(
        r.gamma >= gopt * (1.0 - 1e-9) && r.gamma <= gopt * (1.0 + 1e-3),
        "{}",
        r.gamma
    );
}

// Reference (the option grammar): the scenario/CLI spellings parse; serde uses the same.
#[test]
fn options_parse_from_their_spellings() {
    assert_eq!("lmi".parse::<Method>().unwrap(), Method::Lmi);
    assert!("magic".parse::<Method>().is_err());
    let r: Regularization = serde_json::from_str("\"epsilon=1e-3\"").unwrap();
    assert_eq!(r, Regularization::Epsilon(1e-3));
    assert_eq!(serde_json::to_string(&r).unwrap(), "\"epsilon=1e-3\"");
    let e = serde_json::from_str::<Regularization>("\"eps\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("epsilon=VALUE"), "{e}");
}
