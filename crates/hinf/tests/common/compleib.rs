//! The 78 continuous-time COMPleib plants (tests/data/compleib, COMPleib 1.1, F. Leibfritz)
//! and a check of a synthesized controller that trusts nothing `hinfsyn` reports: the loop
//! `u = K y` is closed here on the plant as given (own formula, `D₂₂ = 0` as in COMPleib),
//! its poles come from an eigenvalue decomposition, and its H∞ norm is the larger of a
//! refined frequency grid of our own and lti's level-set value.
#![allow(dead_code)]
// `!(x <= bound)` on purpose: a NaN must fail these checks, not pass them.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use faer::{c64, Mat};
use lti::{SampleTime, StateSpace};
use serde_json::Value;

/// Required stability margin: every closed-loop pole has `−Re λ ≥ MARGIN · ρ` with `ρ` the
/// largest pole modulus (issue 25: "no pole within a relative 1e-8 of the axis").
pub const MARGIN: f64 = 1e-8;

/// One plant of the suite with its reference.
#[derive(Debug, Clone)]
pub struct Plant {
    pub name: String,
    pub sys: StateSpace,
    pub nmeas: usize,
    pub ncon: usize,
    /// `gamma_ref` of refs.json (SLICOT through slycot; `None` for REA4, CSE2).
    pub gamma_ref: Option<f64>,
    /// Regular plants: `gamma_ref` is the optimum of a verified SB10FD bisection (relative
    /// width 1e-7); singular plants: an upper bound of the infimum.
    pub regular: bool,
    pub confidence: String,
}

fn data_dir() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/compleib").to_string()
}

fn matrix(v: &Value, rows: usize, cols: usize) -> Mat<f64> {
    let r = v.as_array().map(|a| a.as_slice()).unwrap_or(&[]);
    Mat::from_fn(rows, cols, |i, j| r[i][j].as_f64().expect("numeric entry"))
}

fn dims(v: &Value) -> (usize, usize) {
    let r = v.as_array().expect("row list");
    (
        r.len(),
        r.first().and_then(|x| x.as_array()).map_or(0, |x| x.len()),
    )
}

/// The plants named by `--plant NAME` arguments (every plant when there is none), in the
/// order of [`plants`].
pub fn plants_named_in(args: &[String]) -> Vec<Plant> {
    let wanted: Vec<&String> = args
        .windows(2)
        .filter(|w| w[0] == "--plant")
        .map(|w| &w[1])
        .collect();
    plants()
        .into_iter()
        .filter(|p| wanted.is_empty() || wanted.contains(&&p.name))
        .collect()
}

/// Every plant, in the alphabetical order of its name.
pub fn plants() -> Vec<Plant> {
    let dir = data_dir();
    let refs: Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{dir}/refs.json")).unwrap())
            .unwrap();
    let table = refs["plants"].as_object().expect("plants object");
    let mut names: Vec<&String> = table.keys().collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let text = std::fs::read_to_string(format!("{dir}/plants/{name}.json")).unwrap();
            let f: Value = serde_json::from_str(&text).unwrap();
            let (n, _) = dims(&f["A"]);
            let (ny, nu) = dims(&f["D"]);
            let a = matrix(&f["A"], n, n);
            let b = matrix(&f["B"], n, nu);
            let c = matrix(&f["C"], ny, n);
            let d = matrix(&f["D"], ny, nu);
            let sys = StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap();
            let r = &table[name];
            Plant {
                name: name.clone(),
                sys,
                nmeas: f["nmeas"].as_u64().unwrap() as usize,
                ncon: f["ncon"].as_u64().unwrap() as usize,
                gamma_ref: r["gamma_ref"].as_f64(),
                regular: r["regular"].as_bool().unwrap(),
                confidence: r["confidence"].as_str().unwrap_or("").to_string(),
            }
        })
        .collect()
}

/// `F_l(P, K)` for `u = K y` with `D₂₂ = 0` (asserted), written out here rather than taken
/// from hinf: `A_cl = [A + B₂D_kC₂, B₂C_k; B_kC₂, A_k]`, `B_cl = [B₁ + B₂D_kD₂₁; B_kD₂₁]`,
/// `C_cl = [C₁ + D₁₂D_kC₂, D₁₂C_k]`, `D_cl = D₁₁ + D₁₂D_kD₂₁`.
pub fn close_loop(p: &StateSpace, nmeas: usize, ncon: usize, k: &StateSpace) -> StateSpace {
    let (n, nk) = (p.nstates(), k.nstates());
    let (nw, nz) = (p.ninputs() - ncon, p.noutputs() - nmeas);
    let sub = |m: &Mat<f64>, r: usize, c: usize, nr: usize, nc: usize| {
        m.as_ref().submatrix(r, c, nr, nc).to_owned()
    };
    let (b1, b2) = (sub(&p.b, 0, 0, n, nw), sub(&p.b, 0, nw, n, ncon));
    let (c1, c2) = (sub(&p.c, 0, 0, nz, n), sub(&p.c, nz, 0, nmeas, n));
    let d11 = sub(&p.d, 0, 0, nz, nw);
    let d12 = sub(&p.d, 0, nw, nz, ncon);
    let d21 = sub(&p.d, nz, 0, nmeas, nw);
    let d22 = sub(&p.d, nz, nw, nmeas, ncon);
    assert!(d22.norm_l2() == 0.0, "D22 = 0 in the suites checked here");
    let (ak, bk, ck, dk) = (&k.a, &k.b, &k.c, &k.d);
    let mut a = Mat::zeros(n + nk, n + nk);
    let mut b = Mat::zeros(n + nk, nw);
    let mut c = Mat::zeros(nz, n + nk);
    let put = |m: &mut Mat<f64>, r: usize, cc: usize, v: &Mat<f64>| {
        m.as_mut()
            .submatrix_mut(r, cc, v.nrows(), v.ncols())
            .copy_from(v)
    };
    put(&mut a, 0, 0, &(&p.a + &b2 * dk * &c2));
    put(&mut a, 0, n, &(&b2 * ck));
    put(&mut a, n, 0, &(bk * &c2));
    put(&mut a, n, n, ak);
    put(&mut b, 0, 0, &(&b1 + &b2 * dk * &d21));
    put(&mut b, n, 0, &(bk * &d21));
    put(&mut c, 0, 0, &(&c1 + &d12 * dk * &c2));
    put(&mut c, 0, n, &(&d12 * ck));
    let d = &d11 + &d12 * dk * &d21;
    StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap()
}

/// `σ_max(T(jω))`.
fn sigma_max(sys: &StateSpace, w: f64) -> f64 {
    match sys.eval(c64::new(0.0, w)) {
        Ok(g) => g.singular_values().map_or(f64::INFINITY, |s| s[0]),
        Err(_) => f64::INFINITY,
    }
}

/// The peak of `σ_max(T(jω))` over ω ≥ 0 (and `σ_max(D)` at ∞): 60 points per decade over
/// the decades the poles span (±4 decades), the pole frequencies `|Im λ|` and `|λ|` with
/// neighbours at ±|Re λ|, then golden-section search (relative width 1e-12) around the 12
/// best points. A lower estimate of the norm independent of lti's level-set method.
pub fn hinf_norm_by_grid(sys: &StateSpace) -> f64 {
    let poles = sys.poles().expect("eigenvalues");
    let mags: Vec<f64> = poles
        .iter()
        .map(|l| l.norm())
        .filter(|m| *m > 0.0)
        .collect();
    let lo = mags.iter().cloned().fold(1.0, f64::min).log10().floor() - 4.0;
    let hi = mags.iter().cloned().fold(1.0, f64::max).log10().ceil() + 4.0;
    let steps = ((hi - lo) * 60.0) as usize;
    let mut w: Vec<f64> = (0..=steps)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / steps as f64))
        .collect();
    w.push(0.0);
    for l in &poles {
        for f in [l.im.abs(), l.norm()] {
            let d = l.re.abs().max(1e-12 * f);
            w.extend([f, (f - d).max(0.0), f + d]);
        }
    }
    w.sort_by(|a, b| a.total_cmp(b));
    w.dedup();
    let vals: Vec<f64> = w.iter().map(|&x| sigma_max(sys, x)).collect();
    let d_inf = sys
        .d
        .singular_values()
        .map_or(0.0, |s| s.first().copied().unwrap_or(0.0));
    let mut order: Vec<usize> = (0..w.len()).collect();
    order.sort_by(|&i, &j| vals[j].total_cmp(&vals[i]));
    let mut best = vals[order[0]].max(d_inf);
    for &i in order.iter().take(12) {
        let (a, b) = (w[i.saturating_sub(1)], w[(i + 1).min(w.len() - 1)]);
        let f = |x: f64| sigma_max(sys, x);
        best = best
            .max(super::independent::golden_section_max(
                f,
                a,
                b,
                1e-12 * b.max(1e-300),
            ))
            .max(vals[i]);
    }
    best
}

/// What the independent check found for one controller.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// `max Re λ` of the closed loop.
    pub abscissa: f64,
    /// `−max Re λ / max |λ|` (≥ [`MARGIN`] required).
    pub margin: f64,
    /// The plant itself has a mode within [`MARGIN`] of the axis that `u` cannot move or `y`
    /// cannot see (PBH), so no controller can give the margin.
    pub forced: bool,
    pub norm_grid: f64,
    /// lti's level-set norm times `1 +` its rounding estimate (`NaN` if it reported the loop
    /// unstable).
    pub norm_levelset: f64,
    /// `max(norm_grid, norm_levelset)`.
    pub norm: f64,
}

impl Verdict {
    pub fn stable_with_margin(&self) -> bool {
        self.abscissa < 0.0 && (self.margin >= MARGIN || self.forced)
    }
}

/// Modes of the plant with `−Re λ < MARGIN·ρ(A)` that are uncontrollable from `u` or
/// unobservable from `y` (smallest singular value of `[A − λI, B₂]` or `[A − λI; C₂]`
/// below `1e-8` of its scale).
pub fn plant_forces_axis_pole(p: &StateSpace, nmeas: usize, ncon: usize) -> bool {
    let n = p.nstates();
    let (nw, nz) = (p.ninputs() - ncon, p.noutputs() - nmeas);
    let ev = p.poles().expect("eigenvalues");
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let ac = Mat::<c64>::from_fn(n, n, |i, j| c64::new(p.a[(i, j)], 0.0));
    ev.iter()
        .filter(|l| -l.re < MARGIN * rho.max(f64::MIN_POSITIVE))
        .any(|l| {
            let mut h = Mat::<c64>::zeros(n, n + ncon);
            let mut v = Mat::<c64>::zeros(n + nmeas, n);
            for i in 0..n {
                for j in 0..n {
                    let x = ac[(i, j)] - if i == j { *l } else { c64::new(0.0, 0.0) };
                    h[(i, j)] = x;
                    v[(i, j)] = x;
                }
                for j in 0..ncon {
                    h[(i, n + j)] = c64::new(p.b[(i, nw + j)], 0.0);
                }
            }
            for i in 0..nmeas {
                for j in 0..n {
                    v[(n + i, j)] = c64::new(p.c[(nz + i, j)], 0.0);
                }
            }
            let small = |m: &Mat<c64>| {
                let s = m.singular_values().unwrap();
                s[n - 1] <= 1e-8 * s[0].max(f64::MIN_POSITIVE)
            };
            small(&h) || small(&v)
        })
}

impl From<&super::random_continuous::RandomPlant> for Plant {
    /// A plant of the random continuous suite (no reference: `gamma_ref = None`).
    fn from(r: &super::random_continuous::RandomPlant) -> Self {
        Plant {
            name: r.label(),
            sys: r.sys.clone(),
            nmeas: r.nmeas,
            ncon: r.ncon,
            gamma_ref: None,
            regular: false,
            confidence: String::new(),
        }
    }
}

/// Close `u = K y` on `p` and check it (module docs).
pub fn verdict(p: &StateSpace, nmeas: usize, ncon: usize, k: &StateSpace) -> Verdict {
    let cl = close_loop(p, nmeas, ncon, k);
    let ev = cl.poles().expect("eigenvalues of the closed loop");
    let abscissa = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let rho = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let margin = if ev.is_empty() {
        f64::INFINITY
    } else {
        -abscissa / rho.max(f64::MIN_POSITIVE)
    };
    let stable = abscissa < 0.0;
    let norm_grid = if stable {
        hinf_norm_by_grid(&cl)
    } else {
        f64::INFINITY
    };
    // lti's level-set value raised by its rounding estimate: the grid and the level set both
    // evaluate a loop within rounding of the one given, and on an ill-conditioned loop that
    // moves either far beyond their tolerances (NN17 at order 3: 2.6357 and 2.6392 against
    // the exact 2.6409, lti/tests/data/hinf_norm_golden.json)
    let norm_levelset = if stable {
        lti::hinf_norm(&cl, 1e-10).map_or(f64::NAN, |n| n.value * (1.0 + n.rounding))
    } else {
        f64::NAN
    };
    Verdict {
        abscissa,
        margin,
        forced: plant_forces_axis_pole(p, nmeas, ncon),
        norm_grid,
        norm_levelset,
        norm: if norm_levelset.is_nan() {
            f64::INFINITY
        } else {
            norm_grid.max(norm_levelset)
        },
    }
}

/// The outcome of `hinfsyn` on one plant, judged.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub name: String,
    pub route: String,
    pub gamma: f64,
    pub bracket: (f64, f64),
    pub lower_bound: f64,
    pub verdict: Option<Verdict>,
    pub gamma_ref: Option<f64>,
    pub seconds: f64,
    /// The error `hinfsyn` returned (REA4's expected one is not listed here).
    pub error: Option<String>,
    /// Every guarantee that failed on a returned controller, or REA4 not rejected.
    pub guarantee: Vec<String>,
    /// The verified norm is more than 1e-3 above the reference.
    pub suboptimal: Option<String>,
    /// `HinfsynResult::preprocessing` (what the solver did, for the example's `--notes`).
    pub notes: Vec<String>,
}

impl Outcome {
    pub fn pass(&self) -> bool {
        self.error.is_none() && self.guarantee.is_empty() && self.suboptimal.is_none()
    }

    pub fn problems(&self) -> Vec<String> {
        let mut v: Vec<String> = self.error.iter().cloned().collect();
        v.extend(self.guarantee.iter().cloned());
        v.extend(self.suboptimal.iter().cloned());
        v
    }
}

/// Run `hinfsyn` with default options and judge it: for REA4 (no stabilizable `(A, B₂)`) an
/// error naming stabilizability; otherwise stable with margin, verified norm ≤ γ(1 + 1e-6),
/// the bracket's lower end and the proven lower bound at most the verified norm (and at most
/// `gamma_ref` on regular plants, where it is the proven optimum), and the verified norm within
/// 1e-3 of `gamma_ref` or below it.
pub fn judge(p: &Plant) -> Outcome {
    let t = std::time::Instant::now();
    let res = hinf::hinfsyn(&p.sys, p.nmeas, p.ncon, &hinf::HinfsynOptions::default());
    let seconds = t.elapsed().as_secs_f64();
    let mut o = Outcome {
        name: p.name.clone(),
        route: String::new(),
        gamma: f64::NAN,
        bracket: (f64::NAN, f64::NAN),
        lower_bound: f64::NAN,
        verdict: None,
        gamma_ref: p.gamma_ref,
        seconds,
        error: None,
        guarantee: Vec::new(),
        suboptimal: None,
        notes: Vec::new(),
    };
    let r = match (res, p.name == "REA4") {
        (Err(e), true) => {
            let s = e.to_string();
            o.route = "error".into();
            if !s.contains("no controller stabilizes") {
                o.guarantee.push(format!(
                    "REA4 error does not say no controller stabilizes it: {s}"
                ));
            }
            return o;
        }
        (Ok(_), true) => {
            o.guarantee
                .push("REA4 has no stabilizing controller but a result was returned".into());
            return o;
        }
        (Err(e), false) => {
            o.route = "error".into();
            o.error = Some(format!("error: {e}"));
            return o;
        }
        (Ok(r), false) => r,
    };
    o.route = r.route.to_string();
    o.notes = r.preprocessing.clone();
    o.gamma = r.gamma;
    o.bracket = r.gamma_bracket;
    o.lower_bound = r.gamma_lower_bound;
    let v = verdict(&p.sys, p.nmeas, p.ncon, &r.controller);
    if !v.stable_with_margin() {
        o.guarantee.push(format!(
            "closed loop not stable with margin: max Re = {:e}, relative margin {:e}",
            v.abscissa, v.margin
        ));
    }
    // `!(a <= b)`: a NaN fails
    let tol = 1e-6;
    if !(v.norm <= r.gamma * (1.0 + tol)) {
        o.guarantee.push(format!(
            "verified norm {} > gamma {} (1 + 1e-6)",
            v.norm, r.gamma
        ));
    }
    // a lower bound above an achieved norm is false (rounding of the norm: 1e-9)
    for (what, lo) in [
        ("bracket lower end", o.bracket.0),
        ("proven lower bound", o.lower_bound),
    ] {
        if !(lo <= v.norm * (1.0 + 1e-9)) {
            o.guarantee
                .push(format!("{what} {lo} above the verified norm {}", v.norm));
        }
        if let (true, Some(g)) = (p.regular, p.gamma_ref) {
            // the reference optimum has relative width 1e-7
            if !(lo <= g * (1.0 + 1e-6)) {
                o.guarantee
                    .push(format!("{what} {lo} above the proven optimum {g}"));
            }
        }
    }
    if let Some(g) = p.gamma_ref {
        if !(v.norm <= g * (1.0 + 1e-3) || (g == 0.0 && v.norm <= 1e-9)) {
            o.suboptimal = Some(format!(
                "verified norm {} more than 1e-3 above the reference {g}",
                v.norm
            ));
        }
    }
    o.verdict = Some(v);
    o
}

/// One line of the per-plant table (`header()` names the columns).
pub fn row(o: &Outcome) -> String {
    let (norm, margin) = o
        .verdict
        .as_ref()
        .map_or((f64::NAN, f64::NAN), |v| (v.norm, v.margin));
    let r = o.gamma_ref.unwrap_or(f64::NAN);
    format!(
        "{:<6} {:<16} {:>13.6e} {:>13.6e} {:>13.6e} {:>10.6} {:>9.1e} {:>8.3} {}",
        o.name,
        o.route,
        o.gamma,
        norm,
        r,
        norm / r,
        margin,
        o.seconds,
        if o.pass() {
            "ok".to_string()
        } else {
            format!("FAIL: {}", o.problems().join("; "))
        }
    )
}

pub fn header() -> String {
    format!(
        "{:<6} {:<16} {:>13} {:>13} {:>13} {:>10} {:>9} {:>8} verdict",
        "plant", "route", "gamma", "verified", "reference", "ratio", "margin", "time s"
    )
}
