//! Seeded property tests (proptest with a fixed ChaCha seed and no failure persistence, so
//! every run checks the same cases).

use lti::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn runner(cases: u32, seed: u8) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

fn mat_from(v: &[f64], r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |i, j| v[i * c + j])
}

/// (n, m, p, entries) with n in 1..=6, m, p in 1..=3.
fn dims_and_data() -> impl Strategy<Value = (usize, usize, usize, Vec<f64>)> {
    (1usize..=6, 1usize..=3, 1usize..=3).prop_flat_map(|(n, m, p)| {
        let len = n * n + n * m + p * n + p * m + m * p;
        (
            Just(n),
            Just(m),
            Just(p),
            proptest::collection::vec(-1.0f64..1.0, len),
        )
    })
}

/// (A, B, C, D, K) of a random test case.
type Matrices = (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>);

fn split(n: usize, m: usize, p: usize, v: &[f64]) -> Matrices {
    let mut o = 0;
    let mut take = |r: usize, c: usize| {
        let out = mat_from(&v[o..o + r * c], r, c);
        o += r * c;
        out
    };
    let a = take(n, n);
    let b = take(n, m);
    let c = take(p, n);
    let d = take(p, m);
    let k = take(m, p);
    (a, b, c, d, k)
}

// Reference: algebra. tf → ss → tf returns the same rational function: after making both
// denominators monic, coefficients agree to 1e-8 relative (eigenvalue-based characteristic
// polynomials of companion matrices with coefficients ≤ 1 in size; random polynomials are
// coprime with probability one and these seeded cases are).
#[test]
fn tf_ss_tf_round_trip() {
    let strat = (1usize..=5).prop_flat_map(|n| {
        (
            Just(n),
            0usize..=n,
            proptest::collection::vec(-1.0f64..1.0, n),
            proptest::collection::vec(-1.0f64..1.0, n + 1),
        )
    });
    runner(64, 11)
        .run(&strat, |(n, nd, den_tail, num_all)| {
            let mut den = vec![1.0];
            den.extend(den_tail);
            let num: Vec<f64> = num_all[n - nd..].to_vec();
            let g = TransferFunction::siso(num.clone(), den.clone(), SampleTime::Discrete(0.1))
                .unwrap();
            let back = g.to_ss().unwrap().to_tf().unwrap();
            let (bn, bd) = (back.num(0, 0), back.den(0, 0));
            prop_assert_eq!(bd.len(), den.len());
            let scale = num.iter().fold(0.0f64, |s, c| s.max(c.abs()));
            for (x, y) in bd.iter().zip(&den) {
                prop_assert!((x / bd[0] - y).abs() < 1e-8, "den {:?} vs {:?}", bd, den);
            }
            // compare numerators aligned at the constant term
            let pad = |p: &[f64], len: usize| {
                let mut v = vec![0.0; len.saturating_sub(p.len())];
                v.extend_from_slice(p);
                v
            };
            let len = bn.len().max(num.len());
            for (x, y) in pad(bn, len).iter().zip(pad(&num, len).iter()) {
                prop_assert!(
                    (x / bd[0] - y).abs() < 1e-8 * scale.max(1.0),
                    "num {:?} vs {:?}",
                    bn,
                    num
                );
            }
            Ok(())
        })
        .unwrap();
}

// Reference: algebra. d2c(c2d(G, Tustin), Tustin) reproduces (A, B, C, D) exactly in exact
// arithmetic (the maps are inverse on realizations, see c2d.rs). Tolerance 1e-10 relative:
// two linear solves with kI − A and A_d + I, well conditioned for these data.
#[test]
fn tustin_round_trip() {
    runner(64, 12)
        .run(&(dims_and_data(), 0.001f64..0.5), |((n, m, p, v), dt)| {
            let (a, b, c, d, _) = split(n, m, p, &v);
            let g = StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap();
            for prewarp in [None, Some(0.5 / dt)] {
                let method = Discretization::Tustin { prewarp };
                let back = d2c(&c2d(&g, dt, method).unwrap(), method).unwrap();
                for (x, y) in [
                    (&back.a, &g.a),
                    (&back.b, &g.b),
                    (&back.c, &g.c),
                    (&back.d, &g.d),
                ] {
                    let err = (x - y).norm_l2() / y.norm_l2().max(1.0);
                    prop_assert!(err < 1e-10, "round trip error {err:e}");
                }
            }
            Ok(())
        })
        .unwrap();
}

// Reference: closed form of negative feedback with a static gain K (u = r − K y):
// A − B K (I + D K)⁻¹ C, B (I − K (I + D K)⁻¹ D), (I + D K)⁻¹ C, (I + D K)⁻¹ D.
// Tolerance 10³·ε·κ(I + DK): the same linear algebra in a different association, so the
// difference is rounding amplified by the conditioning of the loop matrix.
#[test]
fn feedback_with_static_gain_matches_closed_form() {
    runner(64, 13)
        .run(&dims_and_data(), |(n, m, p, v)| {
            let (a, b, c, d, k) = split(n, m, p, &v);
            let st = SampleTime::Discrete(0.01);
            let g = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone(), st).unwrap();
            let kk = StateSpace::static_gain(k.clone(), st).unwrap();
            let idk = Mat::<f64>::identity(p, p) + &d * &k;
            let lu = idk.partial_piv_lu();
            use faer::linalg::solvers::{DenseSolveCore, Solve};
            let kappa = idk.norm_l2() * lu.inverse().norm_l2();
            let e_c = lu.solve(&c);
            let e_d = lu.solve(&d);
            let a_cl = &a - &b * &k * &e_c;
            let b_cl = &b * (Mat::<f64>::identity(m, m) - &k * &e_d);
            let cl = feedback(&g, &kk, FeedbackSign::Negative).unwrap();
            for (x, y) in [(&cl.a, &a_cl), (&cl.b, &b_cl), (&cl.c, &e_c), (&cl.d, &e_d)] {
                let err = (x - y).norm_l2() / y.norm_l2().max(1.0);
                prop_assert!(
                    err < 1e3 * f64::EPSILON * kappa,
                    "feedback mismatch {err:e} (κ = {kappa:e})"
                );
            }
            Ok(())
        })
        .unwrap();
}

// Reference: the Riccati equations themselves. Relative residual ≤ 1e-9 and a stabilizing
// gain for random stabilizable problems (B square-ish random, Q ≻ 0, R ≻ 0), and for the
// indefinite H∞-type R = diag(R₁, −γ² I) with a stable A and a large γ.
#[test]
fn riccati_residuals_are_small() {
    runner(48, 14)
        .run(
            &(dims_and_data(), proptest::collection::vec(-1.0f64..1.0, 36)),
            |((n, m, p, v), extra)| {
                let (a, b, c, _, _) = split(n, m, p, &v);
                let q = c.transpose() * &c + Mat::<f64>::identity(n, n) * faer::Scale(0.1);
                let rr = mat_from(&extra[..m * m], m, m);
                let r = rr.transpose() * &rr + Mat::<f64>::identity(m, m);
                // B with full row rank keeps every random A stabilizable
                let bfull = Mat::from_fn(n, m + n, |i, j| {
                    if j < m {
                        b[(i, j)]
                    } else if j - m == i {
                        1.0
                    } else {
                        0.0
                    }
                });
                let rfull = Mat::from_fn(m + n, m + n, |i, j| {
                    if i < m && j < m {
                        r[(i, j)]
                    } else if i == j {
                        1.0
                    } else {
                        0.0
                    }
                });
                let sd =
                    dare(a.as_ref(), bfull.as_ref(), q.as_ref(), rfull.as_ref(), None).unwrap();
                prop_assert!(sd.residual <= 1e-9, "DARE residual {:e}", sd.residual);
                prop_assert!(sd.closed_loop_poles.iter().all(|z| z.norm() < 1.0));
                let sc =
                    care(a.as_ref(), bfull.as_ref(), q.as_ref(), rfull.as_ref(), None).unwrap();
                prop_assert!(sc.residual <= 1e-9, "CARE residual {:e}", sc.residual);
                prop_assert!(sc.closed_loop_poles.iter().all(|z| z.re < 0.0));
                // indefinite R: stable A (scaled into the unit disk), B = [B₂ B₁], R = diag(I, −γ² I)
                let rho = a
                    .eigenvalues()
                    .unwrap()
                    .iter()
                    .map(|z| z.norm())
                    .fold(0.0, f64::max);
                let a_s = &a * faer::Scale(0.8 / rho.max(1e-3));
                let b2 = mat_from(&extra[..n * m], n, m);
                let bi = Mat::from_fn(
                    n,
                    2 * m,
                    |i, j| if j < m { b[(i, j)] } else { b2[(i, j - m)] },
                );
                let gamma2 = 1e4;
                let ri = Mat::from_fn(2 * m, 2 * m, |i, j| {
                    if i != j {
                        0.0
                    } else if i < m {
                        1.0
                    } else {
                        -gamma2
                    }
                });
                let si = dare(a_s.as_ref(), bi.as_ref(), q.as_ref(), ri.as_ref(), None).unwrap();
                prop_assert!(
                    si.residual <= 1e-9,
                    "indefinite DARE residual {:e}",
                    si.residual
                );
                Ok(())
            },
        )
        .unwrap();
}

/// Random modal system: `modes` second-order modes with ζ ∈ [1e-4, 0.3], ωₙ ∈ [0.1, 1000],
/// random B, C, D (scaled by `dscale`).
fn modal(modes: usize, v: &[f64], dscale: f64) -> StateSpace {
    let n = 2 * modes;
    let mut a = Mat::<f64>::zeros(n, n);
    for k in 0..modes {
        let wn = 10f64.powf(-1.0 + 4.0 * (v[k] + 1.0) / 2.0);
        let zeta = 10f64.powf(-4.0 + 3.5 * (v[modes + k] + 1.0) / 2.0);
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -wn * wn;
        a[(2 * k + 1, 2 * k + 1)] = -2.0 * zeta * wn;
    }
    let o = 2 * modes;
    let b = Mat::from_fn(n, 2, |i, j| {
        v[o + 2 * i + j] * if i % 2 == 1 { 1.0 } else { 0.1 }
    });
    let o = o + 2 * n;
    let c = Mat::from_fn(2, n, |i, j| v[o + n * i + j]);
    let o = o + 2 * n;
    let d = Mat::from_fn(2, 2, |i, j| dscale * v[o + 2 * i + j]);
    StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap()
}

// Reference: the definition ‖G‖∞ = sup σ_max(G(jω)). The level-set value must (a) be
// attained, i.e. not exceed the σ_max at its own peak frequency, and (b) be at least every
// σ_max on a dense grid (1500 log-spaced points plus the pole magnitudes) up to the
// guaranteed factor 1 + 2·rel_tol. Lightly damped modes (ζ down to 1e-4) make grids miss
// peaks, so (b) only checks that no sampled value is *above* the computed norm. Same for the
// ZOH-discretized system on the unit circle. "Attained" allows 1e-10 relative: re-evaluating
// at the reported frequency is a different rounding path (for discrete systems the value was
// computed on the bilinear image), with errors ~κ(jωI − A)·ε ≈ ε/ζ ≤ 1e-12 here.
#[test]
fn hinf_norm_bounds_every_sampled_gain() {
    let strat = (1usize..=6, 0.0f64..1.0).prop_flat_map(|(modes, ds)| {
        (
            Just(modes),
            Just(ds),
            proptest::collection::vec(-1.0f64..1.0, 2 * modes + 12 * modes + 4),
        )
    });
    runner(40, 15)
        .run(&strat, |(modes, ds, v)| {
            let g = modal(modes, &v, ds);
            for sys in [g.clone(), c2d(&g, 1e-3, Discretization::Zoh).unwrap()] {
                let h = hinf_norm(&sys, 1e-8).unwrap();
                let top = if sys.is_discrete() {
                    std::f64::consts::PI / sys.dt()
                } else {
                    1e4
                };
                let mut grid: Vec<f64> = (0..1500)
                    .map(|k| 1e-2 * (top / 1e-2f64).powf(k as f64 / 1499.0))
                    .collect();
                grid.extend(
                    sys.poles()
                        .unwrap()
                        .iter()
                        .map(|z| z.im.abs())
                        .filter(|w| *w < top),
                );
                let mut best = 0.0f64;
                for w in grid {
                    let gw = sys.eval(sys.frequency_point(w)).unwrap();
                    best = best.max(gw.singular_values().unwrap()[0]);
                }
                prop_assert!(
                    best <= h.value * (1.0 + 2e-8),
                    "{}: grid {best} > hinf {}",
                    sys.sample_time,
                    h.value
                );
                if h.peak_frequency.is_finite() {
                    let at = sys
                        .eval(sys.frequency_point(h.peak_frequency))
                        .unwrap()
                        .singular_values()
                        .unwrap()[0];
                    prop_assert!(
                        (at - h.value).abs() <= 1e-10 * h.value,
                        "value {} not attained ({at})",
                        h.value
                    );
                }
            }
            Ok(())
        })
        .unwrap();
}

type CMat = Mat<Complex64>;

fn cinv(m: &CMat) -> CMat {
    use faer::linalg::solvers::DenseSolveCore;
    m.partial_piv_lu().inverse()
}

fn cmax(m: &CMat) -> f64 {
    let mut best = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            best = best.max(m[(i, j)].norm());
        }
    }
    best
}

fn blocks(g: &CMat, r: usize, c: usize) -> [CMat; 4] {
    let (p, m) = (g.nrows(), g.ncols());
    let s = |r0: usize, c0: usize, nr: usize, nc: usize| {
        g.as_ref().submatrix(r0, c0, nr, nc).to_owned()
    };
    [
        s(0, 0, r, c),
        s(0, c, r, m - c),
        s(r, 0, p - r, c),
        s(r, c, p - r, m - c),
    ]
}

// Reference: frequency-domain algebra. At test points s = j·0.7 and s = 0.3 + 2j the
// state-space interconnections must equal the products/inverses of the evaluated transfer
// matrices: series G₂G₁, parallel G₁ + G₂, feedback G₁(I − sign·G₂G₁)⁻¹,
// F_l = P₁₁ + P₁₂K(I − P₂₂K)⁻¹P₂₁, F_u = P₂₂ + P₂₁Δ(I − P₁₁Δ)⁻¹P₁₂. Tolerance 1e-9
// relative to the largest entry: a handful of small complex solves on random data.
#[test]
fn interconnections_match_frequency_domain_algebra() {
    let strat = (dims_and_data(), dims_and_data());
    runner(48, 17)
        .run(&strat, |((n1, m1, p1, v1), (n2, _, _, v2))| {
            let st = SampleTime::Continuous;
            let (a1, b1, c1, d1, _) = split(n1, m1, p1, &v1);
            let g1 = StateSpace::new(a1, b1, c1, d1, st).unwrap();
            // second system shaped to fit: p1 inputs, m1 outputs (for series and feedback)
            let len = n2 * n2 + n2 * p1 + m1 * n2 + m1 * p1;
            let w: Vec<f64> = (0..len)
                .map(|k| v2[k % v2.len()] * if k % 3 == 0 { -0.5 } else { 0.7 })
                .collect();
            let mut o = 0;
            let mut take = |r: usize, c: usize| {
                let out = mat_from(&w[o..o + r * c], r, c);
                o += r * c;
                out
            };
            let g2 = StateSpace::new(take(n2, n2), take(n2, p1), take(m1, n2), take(m1, p1), st)
                .unwrap();
            for s in [Complex64::new(0.0, 0.7), Complex64::new(0.3, 2.0)] {
                let (Ok(e1), Ok(e2)) = (g1.eval(s), g2.eval(s)) else {
                    continue;
                };
                let check = |got: CMat, want: CMat| -> Result<(), TestCaseError> {
                    let err = cmax(&(&got - &want));
                    prop_assert!(err <= 1e-9 * cmax(&want).max(1.0), "error {err:e}");
                    Ok(())
                };
                check(series(&g1, &g2).unwrap().eval(s).unwrap(), &e2 * &e1)?;
                let par =
                    StateSpace::new(g1.a.clone(), g1.b.clone(), g1.c.clone(), g1.d.clone(), st)
                        .unwrap();
                check(parallel(&g1, &par).unwrap().eval(s).unwrap(), &e1 + &e1)?;
                let id = CMat::identity(m1, m1);
                if let Ok(fb) = feedback(&g1, &g2, FeedbackSign::Negative) {
                    check(fb.eval(s).unwrap(), &e1 * cinv(&(&id + &e2 * &e1)))?;
                }
                if let Ok(fb) = feedback(&g1, &g2, FeedbackSign::Positive) {
                    check(fb.eval(s).unwrap(), &e1 * cinv(&(&id - &e2 * &e1)))?;
                }
                // LFTs: P = g1 with nu = 1 control input (its last) and ny = 1 measurement.
                if m1 >= 2 && p1 >= 2 {
                    let k = g2.select(&[0], &[0]).unwrap();
                    let ek = k.eval(s).unwrap();
                    let [p11, p12, p21, p22] = blocks(&e1, p1 - 1, m1 - 1);
                    let i1 = CMat::identity(1, 1);
                    if let Ok(fl) = lft_lower(&g1, &k, 1, 1) {
                        let want = &p11 + &p12 * &ek * cinv(&(&i1 - &p22 * &ek)) * &p21;
                        check(fl.eval(s).unwrap(), want)?;
                    }
                    let [q11, q12, q21, q22] = blocks(&e1, 1, 1);
                    if let Ok(fu) = lft_upper(&g1, &k, 1, 1) {
                        let want = &q22 + &q21 * &ek * cinv(&(&i1 - &q11 * &ek)) * &q12;
                        check(fu.eval(s).unwrap(), want)?;
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

// Reference: zeros by hand. G(s) = (s + 3)/((s + 1)(s + 2)) has the zero −3; the square
// system diag((s + 4)/(s + 1), (s − 2)/(s + 5)) (D = I, invertible) has zeros −4 and 2.
#[test]
fn transmission_zeros() {
    let g = TransferFunction::siso(vec![1.0, 3.0], vec![1.0, 3.0, 2.0], SampleTime::Continuous)
        .unwrap();
    let z = g.to_ss().unwrap().zeros().unwrap();
    assert_eq!(z.len(), 1);
    assert!((z[0] - Complex64::new(-3.0, 0.0)).norm() < 1e-12);
    let g1 = TransferFunction::siso(vec![1.0, 4.0], vec![1.0, 1.0], SampleTime::Continuous)
        .unwrap()
        .to_ss()
        .unwrap();
    let g2 = TransferFunction::siso(vec![1.0, -2.0], vec![1.0, 5.0], SampleTime::Continuous)
        .unwrap()
        .to_ss()
        .unwrap();
    let mut z: Vec<f64> = append(&g1, &g2)
        .unwrap()
        .zeros()
        .unwrap()
        .iter()
        .map(|z| z.re)
        .collect();
    z.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert!(
        (z[0] + 4.0).abs() < 1e-12 && (z[1] - 2.0).abs() < 1e-12,
        "{z:?}"
    );
}

// Reference: invariance. ‖G‖∞ and ‖G‖₂ do not depend on the realization: under a diagonal
// state scaling x = D x̃ with dᵢ = 10^{±3} (the badly scaled coordinates of physical models)
// they must agree with the unscaled values to the algorithm tolerance (H∞: 2·rel_tol plus
// rounding), to the conditioning of the Stein equation for H2 (κ ≈ 1/(1 − ρ(A)²): poles at
// ωdt ~ 1e-4 and ζ ~ 1e-4 sit within 1e-7 of the unit circle here, tolerance 10²·ε·κ), and
// the DARE solution must transform as X̃ = D X D.
#[test]
fn norms_and_riccati_are_invariant_under_state_scaling() {
    let strat = (
        1usize..=4,
        proptest::collection::vec(-1.0f64..1.0, 2 * 4 + 12 * 4 + 4 + 8),
    );
    runner(40, 18)
        .run(&strat, |(modes, v)| {
            let g = c2d(&modal(modes, &v, 0.2), 1e-3, Discretization::Zoh).unwrap();
            let n = g.nstates();
            let d: Vec<f64> = (0..n)
                .map(|i| 10f64.powf(3.0 * v[v.len() - 1 - i]))
                .collect();
            let gs = StateSpace::new(
                Mat::from_fn(n, n, |i, j| g.a[(i, j)] * d[j] / d[i]),
                Mat::from_fn(n, 2, |i, j| g.b[(i, j)] / d[i]),
                Mat::from_fn(2, n, |i, j| g.c[(i, j)] * d[j]),
                g.d.clone(),
                g.sample_time,
            )
            .unwrap();
            let (h, hs) = (
                hinf_norm(&g, 1e-8).unwrap().value,
                hinf_norm(&gs, 1e-8).unwrap().value,
            );
            prop_assert!((h - hs).abs() <= 3e-8 * h, "H∞ {h} vs scaled {hs}");
            let (h2, h2s) = (h2_norm(&g).unwrap(), h2_norm(&gs).unwrap());
            let rho = g
                .poles()
                .unwrap()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let kappa = 1.0 / (1.0 - rho * rho);
            let tol_h2 = (1e2 * f64::EPSILON * kappa).max(1e-12);
            prop_assert!(
                (h2 - h2s).abs() <= tol_h2 * h2,
                "H2 {h2} vs scaled {h2s} (κ = {kappa:e})"
            );
            let q = g.c.transpose() * &g.c + Mat::<f64>::identity(n, n) * faer::Scale(1e-6);
            let qs = Mat::from_fn(n, n, |i, j| q[(i, j)] * d[i] * d[j]);
            let r = Mat::<f64>::identity(2, 2) * faer::Scale(1e-2);
            let x = dare(g.a.as_ref(), g.b.as_ref(), q.as_ref(), r.as_ref(), None)
                .unwrap()
                .x;
            let xs = dare(gs.a.as_ref(), gs.b.as_ref(), qs.as_ref(), r.as_ref(), None)
                .unwrap()
                .x;
            let back = Mat::from_fn(n, n, |i, j| xs[(i, j)] / (d[i] * d[j]));
            let err = (&back - &x).norm_l2() / x.norm_l2();
            prop_assert!(err <= 1e-8, "DARE scaled solution differs by {err:e}");
            Ok(())
        })
        .unwrap();
}
