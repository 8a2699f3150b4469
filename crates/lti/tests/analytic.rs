//! Tests against analytic references.

use lti::*;

fn mode(wn: f64, zeta: f64) -> StateSpace {
    // G(s) = ωₙ² / (s² + 2ζωₙ s + ωₙ²)
    StateSpace::new(
        faer::mat![[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]],
        faer::mat![[0.0], [wn * wn]],
        faer::mat![[1.0, 0.0]],
        faer::mat![[0.0]],
        SampleTime::Continuous,
    )
    .unwrap()
}

/// Analytic resonance of a second-order mode: peak 1/(2ζ√(1−ζ²)) at ωₙ√(1−2ζ²).
fn mode_peak(wn: f64, zeta: f64) -> (f64, f64) {
    (
        1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt()),
        wn * (1.0 - 2.0 * zeta * zeta).sqrt(),
    )
}

// Reference: the analytic peak above. Tolerance 2e-8: hinf_norm returns a lower bound within
// 2·rel_tol (rel_tol = 1e-8) of the norm.
#[test]
fn hinf_of_lightly_damped_mode_is_its_analytic_peak() {
    for &(wn, zeta) in &[(50.0, 1e-3), (1.0, 0.05), (300.0, 2e-4), (0.01, 0.3)] {
        let h = hinf_norm(&mode(wn, zeta), 1e-8).unwrap();
        let (peak, wpk) = mode_peak(wn, zeta);
        assert!(
            (h.value - peak).abs() <= 2e-8 * peak,
            "ζ = {zeta}: {} vs {peak}",
            h.value
        );
        // The peak frequency is only determined to ~√tol relative (σ is flat at its maximum).
        assert!(
            (h.peak_frequency - wpk).abs() <= 1e-3 * wpk,
            "{} vs {wpk}",
            h.peak_frequency
        );
    }
}

// Reference: the same analytic peak, for the badly scaled realizations a user actually gets
// from `TransferFunction::to_ss` (A = [[0, 1], [−ωₙ², −2ζωₙ]], C = [ωₙ², 0]): the H∞ norm
// is realization-independent. Regression: without balancing the Hamiltonian eigenvalues were
// wrong in the fourth digit and the norm came out 5e-5 low for ωₙ = 50, ζ = 0.01.
#[test]
fn hinf_is_realization_independent() {
    for &(wn, zeta) in &[(50.0, 0.01), (300.0, 1e-3), (2000.0, 0.02)] {
        let g = TransferFunction::siso(
            vec![wn * wn],
            vec![1.0, 2.0 * zeta * wn, wn * wn],
            SampleTime::Continuous,
        )
        .unwrap()
        .to_ss()
        .unwrap();
        let (peak, _) = mode_peak(wn, zeta);
        let h = hinf_norm(&g, 1e-8).unwrap();
        assert!(
            (h.value - peak).abs() <= 2e-8 * peak,
            "ωₙ = {wn}: {} vs {peak}",
            h.value
        );
        let d = c2d(&g, 1e-3, Discretization::Tustin { prewarp: None }).unwrap();
        let hd = hinf_norm(&d, 1e-8).unwrap();
        assert!(
            (hd.value - peak).abs() <= 2e-8 * peak,
            "Tustin, ωₙ = {wn}: {} vs {peak}",
            hd.value
        );
    }
}

// Reference: Tustin maps s = k(z−1)/(z+1) so G_d(e^{jθ}) = G_c(jω) exactly: same H∞ norm,
// with the peak at θ = 2 atan(ω_peak/k). Tolerance 2e-8 as above.
#[test]
fn tustin_preserves_the_hinf_norm_exactly() {
    let (wn, zeta) = (50.0, 1e-3);
    let dt = 0.01;
    let d = c2d(
        &mode(wn, zeta),
        dt,
        Discretization::Tustin { prewarp: None },
    )
    .unwrap();
    let h = hinf_norm(&d, 1e-8).unwrap();
    let (peak, wpk) = mode_peak(wn, zeta);
    assert!(
        (h.value - peak).abs() <= 2e-8 * peak,
        "{} vs {peak}",
        h.value
    );
    let w_d = 2.0 / dt * (wpk * dt / 2.0).atan();
    assert!((h.peak_frequency - w_d).abs() <= 1e-3 * w_d);
    // With prewarping at the resonance, the discrete peak sits at the continuous frequency.
    let dp = c2d(
        &mode(wn, zeta),
        dt,
        Discretization::Tustin { prewarp: Some(wpk) },
    )
    .unwrap();
    let hp = hinf_norm(&dp, 1e-8).unwrap();
    assert!((hp.value - peak).abs() <= 2e-8 * peak);
    assert!((hp.peak_frequency - wpk).abs() <= 1e-3 * wpk);
}

// Reference: first-order lag 1/(s+a): ‖G‖₂ = 1/√(2a), ‖G‖∞ = 1/a at ω = 0; its ZOH
// discretization x⁺ = e^{−aT} x + (1−e^{−aT})/a u has ‖G‖₂² = b²/(1 − α²) with y = x.
#[test]
fn first_order_norms() {
    let a = 2.0;
    let g = StateSpace::new(
        faer::mat![[-a]],
        faer::mat![[1.0]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
        SampleTime::Continuous,
    )
    .unwrap();
    assert!((h2_norm(&g).unwrap() - 1.0 / (2.0 * a).sqrt()).abs() < 1e-15);
    let h = hinf_norm(&g, 1e-8).unwrap();
    assert!((h.value - 1.0 / a).abs() < 1e-15 && h.peak_frequency == 0.0);
    let t = 0.1;
    let gd = c2d(&g, t, Discretization::Zoh).unwrap();
    let (al, b) = ((-a * t).exp(), (1.0 - (-a * t).exp()) / a);
    let want = b / (1.0 - al * al).sqrt();
    assert!((h2_norm(&gd).unwrap() - want).abs() < 1e-14 * want);
    // continuous with D ≠ 0: infinite H2 norm (documented)
    let gd0 = StateSpace {
        d: faer::mat![[1.0]],
        ..g.clone()
    };
    assert_eq!(h2_norm(&gd0).unwrap(), f64::INFINITY);
}

// Reference: unstable systems have no H2/H∞ norm: typed error, no NaN.
#[test]
fn unstable_norms_are_typed_errors() {
    let g = StateSpace::new(
        faer::mat![[0.5]],
        faer::mat![[1.0]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
        SampleTime::Continuous,
    )
    .unwrap();
    assert!(matches!(
        hinf_norm(&g, 1e-8),
        Err(LtiError::Unstable { .. })
    ));
    assert!(matches!(h2_norm(&g), Err(LtiError::Unstable { .. })));
    let gd = StateSpace {
        a: faer::mat![[1.5]],
        sample_time: SampleTime::Discrete(0.1),
        ..g
    };
    assert!(matches!(
        hinf_norm(&gd, 1e-8),
        Err(LtiError::Unstable { .. })
    ));
    assert!(matches!(
        balanced_truncation(&gd, 1),
        Err(LtiError::Unstable { .. })
    ));
}

// Reference: the H∞ norm of a discrete system with a peak at Nyquist: G(z) = 1/(z + 0.5),
// |G(e^{jθ})| is largest at θ = π where it equals 1/0.5 = 2.
#[test]
fn discrete_peak_at_nyquist() {
    let dt = 0.2;
    let g = StateSpace::new(
        faer::mat![[-0.5]],
        faer::mat![[1.0]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
        SampleTime::Discrete(dt),
    )
    .unwrap();
    let h = hinf_norm(&g, 1e-8).unwrap();
    assert!((h.value - 2.0).abs() < 4e-8, "{}", h.value);
    assert!(
        (h.peak_frequency - std::f64::consts::PI / dt).abs() < 1e-3 * std::f64::consts::PI / dt
    );
}

// Reference: mixing sample times is refused by every combining operation.
#[test]
fn sample_time_mixing_is_refused() {
    let c = mode(1.0, 0.1);
    let d = c2d(&c, 0.1, Discretization::Zoh).unwrap();
    let d2 = c2d(&c, 0.2, Discretization::Zoh).unwrap();
    assert!(matches!(
        series(&c, &d),
        Err(LtiError::SampleTimeMismatch { .. })
    ));
    assert!(matches!(
        parallel(&d, &d2),
        Err(LtiError::SampleTimeMismatch { .. })
    ));
    assert!(matches!(
        feedback(&d, &c, FeedbackSign::Negative),
        Err(LtiError::SampleTimeMismatch { .. })
    ));
    assert!(matches!(
        append(&c, &d),
        Err(LtiError::SampleTimeMismatch { .. })
    ));
    assert!(matches!(
        lft_lower(&d, &d2, 1, 1),
        Err(LtiError::SampleTimeMismatch { .. })
    ));
    assert!(matches!(
        lsim(&c, faer::Mat::zeros(3, 1).as_ref(), None),
        Err(LtiError::WrongTimeDomain { .. })
    ));
}

// Reference: impulse response of x⁺ = a x + u, y = x is 0, 1, a, a², …; step is the sum;
// lsim with a unit pulse reproduces the impulse response.
#[test]
fn simulation_of_a_first_order_system() {
    let a = 0.5;
    let g = StateSpace::new(
        faer::mat![[a]],
        faer::mat![[1.0]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
        SampleTime::Discrete(1.0),
    )
    .unwrap();
    let h = impulse(&g, 5).unwrap();
    let want = [0.0, 1.0, 0.5, 0.25, 0.125];
    for (hk, w) in h.iter().zip(want) {
        assert_eq!(hk[(0, 0)], w);
    }
    let s = step(&g, 5).unwrap();
    assert_eq!(s[4][(0, 0)], 1.875);
    let mut u = faer::Mat::<f64>::zeros(5, 1);
    u[(0, 0)] = 1.0;
    let sim = lsim(&g, u.as_ref(), None).unwrap();
    for (k, w) in want.iter().enumerate() {
        assert_eq!(sim.y[(k, 0)], *w);
    }
}

// Reference: balanced-truncation theory — the full-order balanced realization has both
// Gramians equal to diag(σ₁…σₙ) (so does the truncation in continuous time; in discrete time
// the truncated Gramians pick up A₁₂Σ₂A₁₂ᵀ), and ‖G − G_r‖∞ ≤ 2 Σ_{i>r} σᵢ (Enns/Glover;
// Al-Saggaf–Franklin for discrete time). Gramian tolerance 1e-9·σ₁: Lyapunov solves of a
// model with condition ~σ₁/σₙ.
#[test]
fn balanced_truncation_is_balanced_and_within_the_bound() {
    for st in [SampleTime::Continuous, SampleTime::Discrete(0.05)] {
        let modes = append(
            &mode(3.0, 0.05),
            &append(&mode(10.0, 0.1), &mode(40.0, 0.2)).unwrap(),
        )
        .unwrap();
        let sum_in = faer::mat![[1.0], [1.0], [1.0]];
        let sum_out = faer::mat![[1.0, 1.0, 1.0]];
        let g = series(
            &StateSpace::static_gain(sum_in, SampleTime::Continuous).unwrap(),
            &series(
                &modes,
                &StateSpace::static_gain(sum_out, SampleTime::Continuous).unwrap(),
            )
            .unwrap(),
        )
        .unwrap();
        let g = match st {
            SampleTime::Continuous => g,
            SampleTime::Discrete(dt) => c2d(&g, dt, Discretization::Zoh).unwrap(),
        };
        let full = balanced_truncation(&g, g.nstates()).unwrap();
        let hsv = &full.hankel_singular_values;
        let (wc, wo) = gramians(&full.reduced).unwrap();
        for i in 0..g.nstates() {
            for j in 0..g.nstates() {
                let want = if i == j { hsv[i] } else { 0.0 };
                assert!(
                    (wc[(i, j)] - want).abs() < 1e-9 * hsv[0],
                    "{st}: Wc {i},{j}: {}",
                    wc[(i, j)]
                );
                assert!(
                    (wo[(i, j)] - want).abs() < 1e-9 * hsv[0],
                    "{st}: Wo {i},{j}: {}",
                    wo[(i, j)]
                );
            }
        }
        let r = 4;
        let bt = balanced_truncation(&g, r).unwrap();
        let err = parallel(
            &g,
            &StateSpace {
                c: -&bt.reduced.c,
                d: -&bt.reduced.d,
                ..bt.reduced.clone()
            },
        )
        .unwrap();
        let e = hinf_norm(&err, 1e-8).unwrap().value;
        let bound: f64 = 2.0 * hsv[r..].iter().sum::<f64>();
        assert!(e <= bound * (1.0 + 1e-6), "{st}: error {e} > bound {bound}");
    }
}
