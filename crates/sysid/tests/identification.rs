//! Identification on data from known systems (analytic test models kept as code).

mod common;
use common::{gaussian, simulate, two_mode_system, up_to};
use faer::Par;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sysid::{
    fit_arx, select_order, sweep, sweep_with, ArxStructure, IoData, OrderSelection, SweepOptions,
    SysidError,
};

fn noise_free_record(len: usize, seed: u64) -> (IoData, Vec<f64>, Vec<f64>) {
    let (a, b) = two_mode_system();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = gaussian(&mut rng, len, 1.0);
    let y = simulate(&a, &b, &u, &vec![0.0; len], &vec![0.0; len]);
    (IoData::new(u, y, 5e-3).unwrap(), a, b)
}

#[test]
fn exact_recovery_from_noise_free_data() {
    // Reference: the generating coefficients. Noise-free data satisfy Y = Φθ exactly, so the
    // least-squares error is rounding only, ~cond(Φ)·ε ≈ 1e-13 here; 1e-9 is the bound.
    let (data, a, b) = noise_free_record(2000, 1);
    let s = ArxStructure {
        order: 4,
        ..Default::default()
    };
    let fit = fit_arx(&data, None, &s, None).unwrap();
    for (x, r) in fit.model.a.iter().zip(&a).chain(fit.model.b.iter().zip(&b)) {
        assert!((x - r).abs() < 1e-9, "{x} vs {r}");
    }
    assert!(fit.one_step_rmse < 1e-12);
    // The same from the sweep (order 4 reached by leading columns + Givens rows from order 8),
    // and the poles are those of the generating pairs: radii 0.98 and 0.95.
    let result = sweep(&data, None, &up_to(8)).unwrap();
    let swept = result.fit(4).unwrap();
    for (x, r) in swept
        .model
        .a
        .iter()
        .zip(&a)
        .chain(swept.model.b.iter().zip(&b))
    {
        assert!((x - r).abs() < 1e-9, "{x} vs {r}");
    }
    assert!((swept.max_pole_radius - 0.98).abs() < 1e-9);
    assert!((swept.poles[2].radius - 0.95).abs() < 1e-9);
    assert!(swept.stable);
    // Order 3 cannot represent the system: its J is far above the rounding level.
    assert!(result.fit(3).unwrap().one_step_rmse > 1e-3);
    // Orders above 4 are exactly rank deficient in exact arithmetic: multiplying numerator and
    // denominator by any (q − c) gives the same data, so order n has a null space of dimension
    // n − 4 (reference: that common-factor argument). The generated data carry rounding of
    // ~1e-14 relative, which blurs a single null direction to |R_jj|/max|R_ii| ≈ 7e-13 at
    // n = 5, within a factor 2 of τ = N·ε ≈ 4.4e-13; from n = 6 on they are flagged.
    let deficient: Vec<(usize, usize)> = result
        .rank_deficient
        .iter()
        .map(|d| (d.order, d.columns - d.rank))
        .collect();
    assert!(
        deficient.ends_with(&[(6, 2), (7, 3), (8, 4)]),
        "{deficient:?}"
    );
    if let Some(five) = result.fit(5) {
        assert!(
            five.diag_ratio < 1e-11,
            "order 5 must at least look nearly deficient: {five:?}"
        );
    }
}

#[test]
fn sweep_equals_independent_fits() {
    // Reference: a fresh build + QR per order over its own N = T − n rows (fit_arx). The sweep's
    // updates are orthogonal transformations, so both agree to rounding: 1e-10 relative is
    // ~1e3·cond·ε for these well-conditioned noisy regressors.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (a, b) = two_mode_system();
    let len = 3000;
    let u = gaussian(&mut rng, len, 1.0);
    let e = gaussian(&mut rng, len, 0.05);
    let y = simulate(&a, &b, &u, &e, &vec![0.0; len]);
    let data = IoData::new(u, y, 1e-3).unwrap();
    for (delay, feedthrough) in [(0, false), (2, true)] {
        let options = SweepOptions {
            max_order: 10,
            delay,
            feedthrough,
            ..Default::default()
        };
        let result = sweep(&data, None, &options).unwrap();
        assert_eq!(result.fits.len(), 10);
        for swept in &result.fits {
            let s = ArxStructure {
                order: swept.order,
                delay,
                feedthrough,
            };
            let fresh = fit_arx(&data, None, &s, None).unwrap();
            assert_eq!(swept.rows, len - swept.order - delay);
            let (ts, tf) = (swept.model.theta(), fresh.model.theta());
            for (x, r) in ts.iter().zip(&tf) {
                assert!(
                    (x - r).abs() < 1e-10 * (1.0 + r.abs()),
                    "n = {}: {x} vs {r}",
                    swept.order
                );
            }
            let rel = (swept.one_step_rmse - fresh.one_step_rmse).abs() / fresh.one_step_rmse;
            assert!(
                rel < 1e-10,
                "n = {}: J {} vs {}",
                swept.order,
                swept.one_step_rmse,
                fresh.one_step_rmse
            );
        }
    }
}

#[test]
fn parallel_sweep_is_identical_to_the_sequential_one() {
    // Reference: the sequential sweep. Fixed row segments and merge tree in the QR, per-order
    // reports collected in order: every field must be equal bit for bit, with validation, for
    // 2 and 4 threads (the 7000 estimation rows give the QR four segments).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (a, b) = two_mode_system();
    let len = 10_000;
    let u = gaussian(&mut rng, len, 1.0);
    let e = gaussian(&mut rng, len, 0.05);
    let y = simulate(&a, &b, &u, &e, &vec![0.0; len]);
    let (estimation, validation) = IoData::new(u, y, 1e-3).unwrap().split(0.7).unwrap();
    let options = up_to(20);
    let seq = sweep(&estimation, Some(&validation), &options).unwrap();
    for threads in [2, 4] {
        let par = sweep_with(
            &estimation,
            Some(&validation),
            &options,
            Par::rayon(threads),
        );
        assert_eq!(par.unwrap(), seq, "{threads} threads");
    }
}

#[test]
fn one_step_rmse_is_the_papers_j() {
    // Reference: J computed literally from its definition, sqrt(1/N Σ (y_{k+n} − φ_k θ)²), with
    // the one-step predictor of the identified model (independent of the QR residual ρ).
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (a, b) = two_mode_system();
    let u = gaussian(&mut rng, 1500, 1.0);
    let e = gaussian(&mut rng, 1500, 0.1);
    let y = simulate(&a, &b, &u, &e, &vec![0.0; 1500]);
    let data = IoData::new(u, y, 1e-3).unwrap();
    let result = sweep(&data, None, &up_to(6)).unwrap();
    for fit in &result.fits {
        let n = fit.order;
        let pred = fit.model.predict(&data.u, &data.y);
        let ss: f64 = (n..data.len()).map(|t| (data.y[t] - pred[t]).powi(2)).sum();
        let j = (ss / (data.len() - n) as f64).sqrt();
        assert!(
            (fit.one_step_rmse - j).abs() < 1e-10 * j,
            "n = {n}: {} vs {j}",
            fit.one_step_rmse
        );
    }
}

fn max_coefficient_error(len: usize, seed: u64, equation_sigma: f64, output_sigma: f64) -> f64 {
    let (a, b) = two_mode_system();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = gaussian(&mut rng, len, 1.0);
    let e = gaussian(&mut rng, len, equation_sigma);
    let v = gaussian(&mut rng, len, output_sigma);
    let y = simulate(&a, &b, &u, &e, &v);
    let data = IoData::new(u, y, 1e-3).unwrap();
    let fit = fit_arx(
        &data,
        None,
        &ArxStructure {
            order: 4,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    fit.model
        .theta()
        .iter()
        .zip(a.iter().rev().chain(b.iter().rev()))
        .map(|(x, r)| (x - r).abs())
        .fold(0.0, f64::max)
}

#[test]
fn consistent_under_white_equation_noise() {
    // Reference: least-squares theory. With white equation error e (the ARX noise model), the
    // estimate is consistent and its error falls like 1/sqrt(T); 100× more data ⇒ ≈10× smaller.
    // Averaged over 4 seeds, a factor of at least 4 leaves room for the sampling spread.
    let seeds = [11, 12, 13, 14];
    let mean = |len| {
        seeds
            .iter()
            .map(|&s| max_coefficient_error(len, s, 0.1, 0.0))
            .sum::<f64>()
            / 4.0
    };
    let (short, long) = (mean(1_000), mean(100_000));
    assert!(
        long < short / 4.0,
        "error {short:.3e} at T = 1e3, {long:.3e} at T = 1e5"
    );
    assert!(long < 5e-3, "{long}");
}

#[test]
fn white_output_noise_gives_the_errors_in_variables_limit() {
    // With white noise v on the *measured output* (y = x + v), the ARX equation error
    // (1 − A(q)) v is coloured and correlated with the regressor y_{t−1}: ordinary least squares
    // is NOT consistent. For the first-order system x_t = a x_{t−1} + b u_{t−1} with white u
    // (σ_u = 1) the limit is analytic: E[y_{t−1}²] = V + σ_v², V = b²/(1 − a²),
    // E[y_t y_{t−1}] = a V, E[u_{t−1} y_{t−1}] = 0, E[y_t u_{t−1}] = b, hence
    //   â → a V / (V + σ_v²),   b̂ → b.
    // Reference: that formula. The estimate converges to it, not to a.
    let (a, b, sv) = (0.9, 1.0, 1.0);
    let v_x = b * b / (1.0 - a * a);
    let a_limit = a * v_x / (v_x + sv * sv);
    let estimate = |len: usize, seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let u = gaussian(&mut rng, len, 1.0);
        let v = gaussian(&mut rng, len, sv);
        let y = simulate(&[a], &[b], &u, &vec![0.0; len], &v);
        let data = IoData::new(u, y, 1e-3).unwrap();
        fit_arx(
            &data,
            None,
            &ArxStructure {
                order: 1,
                ..Default::default()
            },
            None,
        )
        .unwrap()
        .model
    };
    // 8 seeded records of T = 2·10⁵: the mean estimate must sit on the limit within 4 standard
    // errors (estimated from the seeds' spread) and away from the true a by many of them.
    let estimates: Vec<sysid::ArxModel> = (31..39).map(|seed| estimate(200_000, seed)).collect();
    let count = estimates.len() as f64;
    let mean_a = estimates.iter().map(|m| m.a[0]).sum::<f64>() / count;
    let spread = (estimates
        .iter()
        .map(|m| (m.a[0] - mean_a).powi(2))
        .sum::<f64>()
        / (count - 1.0))
        .sqrt();
    let standard_error = spread / count.sqrt();
    assert!(
        (mean_a - a_limit).abs() < 4.0 * standard_error,
        "mean â = {mean_a}, limit {a_limit}, s.e. {standard_error:.2e}"
    );
    assert!(
        (mean_a - a).abs() > 20.0 * standard_error,
        "the bias is real: â = {mean_a}"
    );
    let mean_b = estimates.iter().map(|m| m.b[0]).sum::<f64>() / count;
    // std(b̂) ≈ sqrt(Var(equation error) / T) ≈ sqrt(2.5 / 2e5) ≈ 3.5e-3 per record, 1.2e-3 for
    // the mean of 8: 0.01 is about 8 standard errors.
    assert!((mean_b - b).abs() < 0.01, "b̂ = {mean_b} is unbiased");
}

#[test]
fn free_run_validation_on_held_out_data() {
    // Reference: noise-free data from the true order-4 system; the order-4 model reproduces
    // the validation record exactly (fit 100 % up to rounding), a low order does not.
    let (est, ..) = noise_free_record(2000, 5);
    let (val, ..) = noise_free_record(1000, 6);
    let result = sweep(&est, Some(&val), &up_to(6)).unwrap();
    let v4 = result.fit(4).unwrap().validation.clone().unwrap();
    assert_eq!(v4.samples, 1000 - 4);
    assert!(
        v4.rmse.unwrap() < 1e-9 && v4.fit_percent.unwrap() > 100.0 - 1e-6,
        "{v4:?}"
    );
    let v1 = result.fit(1).unwrap().validation.clone().unwrap();
    assert!(v1.fit_percent.unwrap() < 90.0);
    let pick = select_order(&result, OrderSelection::MinValidation).unwrap();
    assert!(pick.order >= 4, "{pick:?}");
}

#[test]
fn selection_rules_and_reasons() {
    // Reference: the paper's rule excludes unstable models. A record of a stable 4th-order system
    // with noise: every rule must return a stable order and say which rule and value it used.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (a, b) = two_mode_system();
    let u = gaussian(&mut rng, 6000, 1.0);
    let e = gaussian(&mut rng, 6000, 0.05);
    let y = simulate(&a, &b, &u, &e, &vec![0.0; 6000]);
    let data = IoData::new(u, y, 1e-3).unwrap();
    let (est, val) = data.split(0.7).unwrap();
    let result = sweep(&est, Some(&val), &up_to(8)).unwrap();
    for rule in [
        OrderSelection::Paper,
        OrderSelection::MinValidation,
        OrderSelection::Aic,
    ] {
        let s = select_order(&result, rule).unwrap();
        assert!(result.fit(s.order).unwrap().stable);
        assert!(
            s.reason.starts_with(&format!("n = {}", s.order)),
            "{}",
            s.reason
        );
    }
    // AIC penalizes over-fitting of white equation noise: the true order 4 (Akaike's criterion
    // is not consistent, so one or two extra orders are possible; more would be a bug).
    let aic = select_order(&result, OrderSelection::Aic).unwrap();
    assert!((4..=6).contains(&aic.order), "{aic:?}");
    // Without a validation record the validation rule has nothing to go on.
    let no_val = sweep(&est, None, &up_to(3)).unwrap();
    assert!(matches!(
        select_order(&no_val, OrderSelection::MinValidation),
        Err(SysidError::NoEligibleOrder { .. })
    ));
}

#[test]
fn bad_input_is_reported() {
    let (data, ..) = noise_free_record(100, 2);
    // Too few samples: order 20 needs T > 20 + 40.
    let e = sweep(&data.split(0.5).unwrap().0, None, &up_to(20)).unwrap_err();
    assert!(
        matches!(
            e,
            SysidError::TooFewSamples {
                order: 20,
                samples: 50,
                ..
            }
        ),
        "{e}"
    );
    // Orders ≤ 0.
    let e = sweep(
        &data,
        None,
        &SweepOptions {
            min_order: 0,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, SysidError::InvalidOrder { value: 0, .. }),
        "{e}"
    );
    let e = sweep(
        &data,
        None,
        &SweepOptions {
            min_order: 3,
            max_order: 2,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SysidError::InvalidOrder {
                what: "max_order",
                ..
            }
        ),
        "{e}"
    );
    // NaN in data (fields are public, so a record can be built unchecked).
    let mut bad = data.clone();
    bad.y[17] = f64::NAN;
    let e = sweep(&bad, None, &SweepOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            SysidError::NonFinite {
                signal: "y",
                index: 17,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn zero_and_constant_input_are_rank_deficient() {
    // Reference: with u ≡ 0 the u-columns of Φ are zero (rank n of 2n); with u ≡ c the columns
    // u_{t−1}, u_{t−2}, … are equal, so order 1 is fine and order n ≥ 2 has rank n + 1 of 2n.
    let len = 500;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (a, b) = two_mode_system();
    let e = gaussian(&mut rng, len, 0.1);
    let zero = vec![0.0; len];
    let y = simulate(&a, &b, &zero, &e, &zero);
    let data = IoData::new(zero.clone(), y, 1e-3).unwrap();
    let err = sweep(&data, None, &up_to(3)).unwrap_err();
    match err {
        SysidError::RankDeficient {
            order,
            rank,
            columns,
            ref column_name,
            ..
        } => {
            assert_eq!((order, rank, columns), (1, 1, 2));
            assert_eq!(column_name, "u[t-1]");
        }
        ref other => panic!("expected RankDeficient, got {other}"),
    }
    assert!(err.to_string().contains("rank deficient"));

    let constant = vec![2.5; len];
    let y = simulate(&a, &b, &constant, &e, &zero);
    let data = IoData::new(constant, y, 1e-3).unwrap();
    let result = sweep(&data, None, &up_to(4)).unwrap();
    assert_eq!(
        result.fits.iter().map(|f| f.order).collect::<Vec<_>>(),
        vec![1]
    );
    let deficient: Vec<(usize, usize)> = result
        .rank_deficient
        .iter()
        .map(|r| (r.order, r.rank))
        .collect();
    // Order n has 2n columns, of which the n u-columns span one dimension: rank n + 1.
    assert_eq!(deficient, vec![(2, 3), (3, 4), (4, 5)]);
    let table = result.to_string();
    assert!(
        table
            .lines()
            .nth(2)
            .unwrap()
            .contains("rank deficient: rank 3 of 4"),
        "{table}"
    );
    let fit_err = fit_arx(
        &data,
        None,
        &ArxStructure {
            order: 2,
            ..Default::default()
        },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            fit_err,
            SysidError::RankDeficient {
                order: 2,
                rank: 3,
                columns: 4,
                ..
            }
        ),
        "{fit_err}"
    );
}

#[test]
fn results_serialize_to_json() {
    let (data, ..) = noise_free_record(300, 8);
    let result = sweep(&data, None, &up_to(3)).unwrap();
    let text = serde_json::to_string(&result).unwrap();
    let back: sysid::SweepResult = serde_json::from_str(&text).unwrap();
    // serde_json's default float parser may be off by one ulp, so compare to 1e-15 relative.
    assert_eq!(back.fits.len(), result.fits.len());
    for (x, r) in back.fits.iter().zip(&result.fits) {
        assert_eq!(x.order, r.order);
        assert!((x.one_step_rmse - r.one_step_rmse).abs() <= 1e-15 * r.one_step_rmse);
        for (p, q) in x.model.theta().iter().zip(r.model.theta()) {
            assert!((p - q).abs() <= 1e-15 * q.abs());
        }
    }
    assert!(text.contains("\"one_step_rmse\""));
    let rule: OrderSelection = serde_json::from_str("\"min-validation\"").unwrap();
    assert_eq!(rule, OrderSelection::MinValidation);
}
