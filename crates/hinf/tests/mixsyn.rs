//! Mixed-sensitivity textbook examples through `augw` + `hinfsyn`, and the identities
//! behind the `weighted` / `paper-literal` interconnections.

use faer::Mat;
use hinf::regularize::shift_regularize;
use hinf::{
    augw, hinfsyn, implemented_controller, paper_literal, weighted, GeneralizedPlant,
    HinfsynOptions, Weight,
};
use lti::{hinf_norm, Complex64, Discretization, SampleTime, StateSpace, TransferFunction};

fn tf(num: &[f64], den: &[f64], t: SampleTime) -> StateSpace {
    TransferFunction::siso(num.to_vec(), den.to_vec(), t)
        .unwrap()
        .to_ss()
        .unwrap()
}

/// (10s+1)(0.05s+1)² expanded: 0.025 s³ + 1.0025 s² + 10.1 s + 1.
const DEN_G: [f64; 4] = [0.025, 1.0025, 10.1, 1.0];

/// Skogestad & Postlethwaite, Ex. 2.11: G = 200/((10s+1)(0.05s+1)²), W1 = (s/1.5+10)/(s+1e-3),
/// W2 = 1: γ_opt = 1.3659253 (python-control mixsyn: 1.365925227). Our γ is a verified upper
/// bound; measured 1.3659305 (3.8e-6 above: just below it the central controller exists but
/// fails verification — W1's pole at −1e-3 sits next to the stability boundary). Asserted
/// within 1e-5 relative above the reference, never below it.
#[test]
fn skogestad_postlethwaite_ex_2_11() {
    let t = SampleTime::Continuous;
    let g = tf(&[200.0], &DEN_G, t);
    let w1 = tf(&[1.0 / 1.5, 10.0], &[1.0, 1e-3], t);
    let w2 = tf(&[1.0], &[1.0], t);
    let p = augw(&g, Some(&w1), Some(&w2), None).unwrap();
    let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
    println!("S&P 2.11: gamma {} bracket {:?}", r.gamma, r.gamma_bracket);
    assert!(
        r.gamma >= 1.3659253 * (1.0 - 1e-6) && r.gamma <= 1.3659253 * (1.0 + 1e-5),
        "{}",
        r.gamma
    );
    assert!(r.closed_loop.is_stable().unwrap());
    assert!(r.closed_loop_norm <= r.gamma * (1.0 + 1e-6));
}

/// MIT 16.323 lecture 15 (Julia hinf_example_MIT.jl): same G, W1, W_u = 0.1:
/// γ_opt = 0.92339934 (Julia's test expects 0.923430 ± 1e-3). Measured 0.9234014 (2.2e-6 above);
/// asserted within 1e-5 relative above, as for Ex. 2.11.
#[test]
fn mit_16_323_example() {
    let t = SampleTime::Continuous;
    let g = tf(&[200.0], &DEN_G, t);
    let w1 = tf(&[1.0 / 1.5, 10.0], &[1.0, 1e-3], t);
    let w2 = tf(&[0.1], &[1.0], t);
    let p = augw(&g, Some(&w1), Some(&w2), None).unwrap();
    let r = hinfsyn(&p.sys, 1, 1, &HinfsynOptions::default()).unwrap();
    println!("MIT: gamma {} bracket {:?}", r.gamma, r.gamma_bracket);
    assert!(
        r.gamma >= 0.92339934 * (1.0 - 1e-6) && r.gamma <= 0.92339934 * (1.0 + 1e-5),
        "{}",
        r.gamma
    );
}

fn sigma(s: &StateSpace, z: Complex64) -> Mat<Complex64> {
    s.eval(z).unwrap()
}

/// The paper-literal plant closed by G_c equals, at every frequency, equation
/// (tildeGzw_aug): G + G W_u (1 − G_c W_y G W_u)⁻¹ G_c W_y G, and equals the loop
/// y = G(u + w), u = K y with the implemented K = W_u G_c W_y. Reference: the formula,
/// evaluated pointwise in complex arithmetic (identity up to rounding, 1e-10).
#[test]
fn paper_literal_matches_equation_tildegzw_aug() {
    let t = SampleTime::Discrete(0.005);
    let g = tf(&[0.2, 0.1], &[1.0, -1.2, 0.5], t);
    let wy = Weight::paper_wy().to_ss(t).unwrap();
    let wu = Weight::paper_wu().to_ss(t).unwrap();
    let gc = tf(&[-0.3, 0.1], &[1.0, -0.2], t);
    let p = paper_literal(&g, &wy, &wu).unwrap();
    let t1 = p.close_loop(&gc).unwrap();
    let k = implemented_controller(&gc, &wy, &wu).unwrap();
    // y = G(u + w): plant [G G; G G] with z = y
    let gg = StateSpace::new(
        g.a.clone(),
        Mat::from_fn(g.nstates(), 2, |i, _| g.b[(i, 0)]),
        Mat::from_fn(2, g.nstates(), |_, j| g.c[(0, j)]),
        Mat::from_fn(2, 2, |_, _| g.d[(0, 0)]),
        t,
    )
    .unwrap();
    let t2 = GeneralizedPlant::new(gg, 1, 1)
        .unwrap()
        .close_loop(&k)
        .unwrap();
    for th in [0.05, 0.3, 1.0, 2.0, 3.0] {
        let z = Complex64::new(f64::cos(th), f64::sin(th));
        let (gz, wyz, wuz, gcz) = (
            sigma(&g, z)[(0, 0)],
            sigma(&wy, z)[(0, 0)],
            sigma(&wu, z)[(0, 0)],
            sigma(&gc, z)[(0, 0)],
        );
        let formula =
            gz + gz * wuz / (Complex64::new(1.0, 0.0) - gcz * wyz * gz * wuz) * gcz * wyz * gz;
        let a = sigma(&t1, z)[(0, 0)];
        let b = sigma(&t2, z)[(0, 0)];
        assert!(
            (a - formula).norm() <= 1e-10 * formula.norm().max(1.0),
            "theta {th}: {a} vs {formula}"
        );
        assert!(
            (b - formula).norm() <= 1e-10 * formula.norm().max(1.0),
            "theta {th}: {b} vs {formula}"
        );
    }
}

/// The one-sample shift leaves the closed-loop H∞ norm of a fixed controller unchanged
/// (diag(q^a) T diag(q^b) is T times unimodular factors on the unit circle). Reference:
/// lti::hinf_norm of both closed loops, equal to its tolerance (1e-9 relative).
#[test]
fn shift_regularization_preserves_every_closed_loop_norm() {
    let t = SampleTime::Discrete(0.005);
    let g = tf(&[0.2, 0.1], &[1.0, -1.2, 0.5], t);
    let wy = Weight::paper_wy().to_ss(t).unwrap();
    let wu = Weight::paper_wu().to_ss(t).unwrap();
    let p = weighted(&g, &wy, &wu).unwrap();
    let b = p.blocks();
    assert_eq!(b.d12.norm_l2(), 0.0);
    assert_eq!(b.d21.norm_l2(), 0.0);
    let (ps, rows, cols) = shift_regularize(&p).unwrap();
    assert!(rows >= 1 && cols >= 1);
    for k in [
        tf(&[-0.3, 0.1], &[1.0, -0.2], t),
        tf(&[-1.0], &[1.0, 0.3], t),
    ] {
        let c1 = p.close_loop(&k).unwrap();
        let c2 = ps.close_loop(&k).unwrap();
        if !c1.is_stable().unwrap() {
            continue;
        }
        let (n1, n2) = (
            hinf_norm(&c1, 1e-10).unwrap().value,
            hinf_norm(&c2, 1e-10).unwrap().value,
        );
        assert!((n1 - n2).abs() <= 1e-9 * n1, "{n1} vs {n2}");
    }
}

/// Continuous weights are discretized with lti's c2d at the plant's sample time.
#[test]
fn continuous_weight_is_discretized() {
    let t = SampleTime::Discrete(0.01);
    let w = Weight::Continuous {
        num: vec![1.0],
        den: vec![1.0, 1.0],
        method: Discretization::Zoh,
    };
    let wd = w.to_ss(t).unwrap();
    // ZOH of 1/(s+1): pole e^{−dt}
    assert!((wd.a[(0, 0)] - (-0.01f64).exp()).abs() < 1e-14);
    assert!(Weight::paper_wy().to_ss(SampleTime::Continuous).is_err());
}
