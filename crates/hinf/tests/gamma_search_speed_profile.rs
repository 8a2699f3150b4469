//! Scratch profile of the 17-state γ search (temporary).
use hinf::{hinfsyn, weighted, HinfsynOptions, Weight};
use lti::SampleTime;

#[path = "common/plants.rs"]
mod plants;

#[test]
#[ignore]
fn profile() {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    let g = plants::modal_plant(7, dt);
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    let opts = HinfsynOptions::default();
    if std::env::var("SEQ").is_ok() { faer::set_global_parallelism(faer::Par::Seq); }
    for _ in 0..5 { hinfsyn(&p.sys, 1, 1, &opts).unwrap(); }
    let t0 = std::time::Instant::now();
    let r = hinfsyn(&p.sys, 1, 1, &opts).unwrap();
    eprintln!("total {:?} gamma {} bracket {:?} it {} norm {}", t0.elapsed(), r.gamma, r.gamma_bracket, r.iterations, r.closed_loop_norm);
}

#[test]
#[ignore]
fn indicator() {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    let g = plants::modal_plant(7, dt);
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    let (b, _) = hinf::balance::balance_states(&p.sys);
    let gp = hinf::GeneralizedPlant::new(b, 1, 1).unwrap();
    let (q, _, _) = hinf::regularize::shift_regularize(&gp).unwrap();
    let g0 = 0.81112764;
    for k in 0..9 {
        let gam = g0 * (1.0 + 0.3f64.powi(k) * 0.3);
        let t0 = std::time::Instant::now();
        let c = hinf::discrete_riccati::central_controller(&q, gam).unwrap();
        let el = t0.elapsed();
        let cd = c.conditioning;
        let xn = c.x.norm_l2();
        let zn = c.z.norm_l2();
        eprintln!("g {gam:.10} xm {:.6e} ym {:.6e} (xm^2 {:.4e}) |X| {xn:.4e} |Z| {zn:.4e} nab {:.3e} {el:?}", cd.x_closed_loop_margin, cd.y_closed_loop_margin, cd.x_closed_loop_margin.powi(2), cd.nabla);
    }
}

#[test]
#[ignore]
fn norm_cost() {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    let g = plants::modal_plant(7, dt);
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    let opts = HinfsynOptions::default();
    let r = hinfsyn(&p.sys, 1, 1, &opts).unwrap();
    for tol in [1e-9, 1e-8, 1e-7, 1e-6] {
        for _ in 0..2 {
            let t0 = std::time::Instant::now();
            let n = lti::hinf_norm(&r.closed_loop, tol).unwrap();
            eprintln!("tol {tol:e} {:?} value {} peak {}", t0.elapsed(), n.value, n.peak_frequency);
        }
    }
    let t0 = std::time::Instant::now();
    let st = r.closed_loop.is_stable().unwrap();
    eprintln!("stable {st} {:?}", t0.elapsed());
}

#[test]
#[ignore]
fn step_cost() {
    let dt = 0.005;
    let t = SampleTime::Discrete(dt);
    let g = plants::modal_plant(7, dt);
    let p = weighted(
        &g,
        &Weight::paper_wy().to_ss(t).unwrap(),
        &Weight::paper_wu().to_ss(t).unwrap(),
    )
    .unwrap();
    let (b, _) = hinf::balance::balance_states(&p.sys);
    let gp = hinf::GeneralizedPlant::new(b, 1, 1).unwrap();
    let (q, _, _) = hinf::regularize::shift_regularize(&gp).unwrap();
    for gam in [0.85, 0.8112, 0.80] {
        let mut best = std::time::Duration::from_secs(1);
        for _ in 0..30 {
            let t0 = std::time::Instant::now();
            let _ = hinf::discrete_riccati::central_controller(&q, gam);
            best = best.min(t0.elapsed());
        }
        eprintln!("step gamma {gam} min {best:?}");
    }
    let opts = HinfsynOptions::default();
    let mut best = std::time::Duration::from_secs(1);
    for _ in 0..15 {
        let t0 = std::time::Instant::now();
        let _ = hinfsyn(&p.sys, 1, 1, &opts).unwrap();
        best = best.min(t0.elapsed());
    }
    eprintln!("search min {best:?}");
}
