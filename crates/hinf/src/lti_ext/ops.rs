//! State-space operations hinf needs: interconnections, the bilinear map, ZOH, transfer
//! functions in realization form.
//!
//! TODO: move to lti (these were not in lti when hinf needed them; the lti crate's
//! versions should replace them).
#![allow(non_snake_case)]

use crate::linalg::{blkdiag, blocks, eye, hcat, inv, scale, solve, vcat, zeros};
use crate::HinfError;
use faer::Mat;
use lti::{SampleTime, StateSpace};

fn ss(
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    t: SampleTime,
) -> Result<StateSpace, HinfError> {
    StateSpace::new(a, b, c, d, t).map_err(HinfError::from)
}

/// Series connection `y = G₂ G₁ u` (G₁ first).
pub fn series(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, HinfError> {
    same_time(g1, g2)?;
    let A = blocks(&[
        &[&g1.a, &zeros(g1.nstates(), g2.nstates())],
        &[&(&g2.b * &g1.c), &g2.a],
    ]);
    let B = vcat(&g1.b, &(&g2.b * &g1.d));
    let C = hcat(&(&g2.d * &g1.c), &g2.c);
    let D = &g2.d * &g1.d;
    ss(A, B, C, D, g1.sample_time)
}

/// Block-diagonal append: inputs and outputs stacked.
pub fn append(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, HinfError> {
    same_time(g1, g2)?;
    ss(
        blkdiag(&g1.a, &g2.a),
        blkdiag(&g1.b, &g2.b),
        blkdiag(&g1.c, &g2.c),
        blkdiag(&g1.d, &g2.d),
        g1.sample_time,
    )
}

/// Static gain as a state-space system with no states.
pub fn gain(d: Mat<f64>, t: SampleTime) -> Result<StateSpace, HinfError> {
    let (p, m) = (d.nrows(), d.ncols());
    ss(zeros(0, 0), zeros(0, m), zeros(p, 0), d, t)
}

fn same_time(g1: &StateSpace, g2: &StateSpace) -> Result<(), HinfError> {
    if g1.sample_time != g2.sample_time {
        return Err(HinfError::SampleTimeMismatch {
            left: g1.sample_time.to_string(),
            right: g2.sample_time.to_string(),
        });
    }
    Ok(())
}

/// Lower linear fractional transformation `F_l(P, K)`: the last `ncon` inputs of `P` are
/// driven by `K`, whose inputs are the last `nmeas` outputs of `P`:
/// `z = P₁₁ w + P₁₂ u`, `y = P₂₁ w + P₂₂ u`, `u = K y`.
pub fn lft_lower(
    p: &StateSpace,
    k: &StateSpace,
    nmeas: usize,
    ncon: usize,
) -> Result<StateSpace, HinfError> {
    same_time(p, k)?;
    let (n, nk) = (p.nstates(), k.nstates());
    let m1 = p.ninputs() - ncon;
    let p1 = p.noutputs() - nmeas;
    let B1 = p.b.as_ref().submatrix(0, 0, n, m1).to_owned();
    let B2 = p.b.as_ref().submatrix(0, m1, n, ncon).to_owned();
    let C1 = p.c.as_ref().submatrix(0, 0, p1, n).to_owned();
    let C2 = p.c.as_ref().submatrix(p1, 0, nmeas, n).to_owned();
    let D11 = p.d.as_ref().submatrix(0, 0, p1, m1).to_owned();
    let D12 = p.d.as_ref().submatrix(0, m1, p1, ncon).to_owned();
    let D21 = p.d.as_ref().submatrix(p1, 0, nmeas, m1).to_owned();
    let D22 = p.d.as_ref().submatrix(p1, m1, nmeas, ncon).to_owned();
    // u = Ck xk + Dk y, y = C2 x + D21 w + D22 u ⇒ (I − Dk D22) u = Ck xk + Dk (C2 x + D21 w).
    let M = eye(ncon) - &k.d * &D22;
    let Mi = inv(&M).ok_or(HinfError::IllPosedLoop)?;
    let Uu_x = &Mi * &k.d * &C2;
    let Uu_xk = &Mi * &k.c;
    let Uu_w = &Mi * &k.d * &D21;
    // y in terms of (x, xk, w)
    let Y_x = &C2 + &D22 * &Uu_x;
    let Y_xk = &D22 * &Uu_xk;
    let Y_w = &D21 + &D22 * &Uu_w;
    let A = blocks(&[
        &[&(&p.a + &B2 * &Uu_x), &(&B2 * &Uu_xk)],
        &[&(&k.b * &Y_x), &(&k.a + &k.b * &Y_xk)],
    ]);
    let B = vcat(&(&B1 + &B2 * &Uu_w), &(&k.b * &Y_w));
    let C = hcat(&(&C1 + &D12 * &Uu_x), &(&D12 * &Uu_xk));
    let D = &D11 + &D12 * &Uu_w;
    let _ = (n, nk);
    ss(A, B, C, D, p.sample_time)
}

/// Bilinear (Cayley) map of a discrete system to the continuous system with the same
/// transfer values under `z = (1 + s)/(1 − s)` (unit circle ↔ imaginary axis, `ω = tan(θ/2)`):
/// `A_c = (A+I)⁻¹(A−I)`, `B_c = √2 (A+I)⁻¹B`, `C_c = √2 C(A+I)⁻¹`, `D_c = D − C(A+I)⁻¹B`.
/// H∞ norms and stability are preserved exactly.
pub fn cayley_d2c(sys: &StateSpace) -> Result<StateSpace, HinfError> {
    let n = sys.nstates();
    let ApI = &sys.a + eye(n);
    let Ai = inv(&ApI).ok_or(HinfError::PoleAtMinusOne)?;
    let r2 = 2f64.sqrt();
    let Ac = &Ai * (&sys.a - eye(n));
    let Bc = scale(&(&Ai * &sys.b), r2);
    let Cc = scale(&(&sys.c * &Ai), r2);
    let Dc = &sys.d - &sys.c * &Ai * &sys.b;
    ss(Ac, Bc, Cc, Dc, SampleTime::Continuous)
}

/// Inverse of [`cayley_d2c`]: `A = (I+A_c)(I−A_c)⁻¹`, `B = √2 (I−A_c)⁻¹B_c`,
/// `C = √2 C_c(I−A_c)⁻¹`, `D = D_c + C_c(I−A_c)⁻¹B_c`.
pub fn cayley_c2d(sys: &StateSpace, dt: f64) -> Result<StateSpace, HinfError> {
    let n = sys.nstates();
    let ImA = eye(n) - &sys.a;
    let Ai = inv(&ImA).ok_or(HinfError::PoleAtMinusOne)?;
    let r2 = 2f64.sqrt();
    let A = (eye(n) + &sys.a) * &Ai;
    let B = scale(&(&Ai * &sys.b), r2);
    let C = scale(&(&sys.c * &Ai), r2);
    let D = &sys.d + &sys.c * &Ai * &sys.b;
    ss(A, B, C, D, SampleTime::Discrete(dt))
}

/// Time scaling of a continuous system: `G'(s) = G(ω₀ s)` has `(A/ω₀, B/ω₀, C, D)`.
pub fn time_scale(sys: &StateSpace, w0: f64) -> Result<StateSpace, HinfError> {
    ss(
        scale(&sys.a, 1.0 / w0),
        scale(&sys.b, 1.0 / w0),
        sys.c.clone(),
        sys.d.clone(),
        sys.sample_time,
    )
}

/// Matrix exponential by scaling and squaring with the diagonal (6, 6) Padé approximant
/// (truncation error below 1e-16 once the scaled matrix has `‖A‖₁ ≤ 1/2`).
pub fn expm(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let norm = crate::linalg::norm1(a);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let a_s = scale(a, 0.5f64.powi(s));
    // Padé(6,6) coefficients c_k = (2q−k)! q! / ((2q)! k! (q−k)!), q = 6.
    let q = 6usize;
    let mut c = vec![1.0f64; q + 1];
    for k in 1..=q {
        c[k] = c[k - 1] * ((q + 1 - k) as f64) / ((k * (2 * q + 1 - k)) as f64);
    }
    let mut x = eye(n);
    let mut num = eye(n);
    let mut den = eye(n);
    for (k, ck) in c.iter().enumerate().skip(1) {
        x = &a_s * &x;
        let t = scale(&x, *ck);
        num = &num + &t;
        if k % 2 == 0 {
            den = &den + &t;
        } else {
            den = &den - &t;
        }
    }
    let mut e = solve(&den, &num).unwrap_or_else(|| eye(n));
    for _ in 0..s {
        e = &e * &e;
    }
    e
}

/// Zero-order-hold discretization with sample period `dt` (exact for piecewise-constant
/// inputs), from `exp([[A, B], [0, 0]] dt)`.
pub fn c2d_zoh(sys: &StateSpace, dt: f64) -> Result<StateSpace, HinfError> {
    if sys.is_discrete() {
        return Err(HinfError::WrongTimeDomain {
            what: "c2d input".into(),
            expected: "continuous".into(),
        });
    }
    let (n, m) = (sys.nstates(), sys.ninputs());
    let M = scale(
        &blocks(&[&[&sys.a, &sys.b], &[&zeros(m, n), &zeros(m, m)]]),
        dt,
    );
    let E = expm(&M);
    let Ad = E.as_ref().submatrix(0, 0, n, n).to_owned();
    let Bd = E.as_ref().submatrix(0, n, n, m).to_owned();
    ss(
        Ad,
        Bd,
        sys.c.clone(),
        sys.d.clone(),
        SampleTime::Discrete(dt),
    )
}

/// SISO transfer function `num(x)/den(x)` (coefficients in descending powers of `x = s`
/// or `x = q`) as a realization in controllable canonical form. Requires
/// `deg num ≤ deg den` (proper) and a nonzero leading denominator coefficient.
pub fn tf2ss(num: &[f64], den: &[f64], t: SampleTime) -> Result<StateSpace, HinfError> {
    let den: Vec<f64> = trim_leading(den);
    let num: Vec<f64> = trim_leading(num);
    if den.is_empty() {
        return Err(HinfError::InvalidWeight {
            reason: "denominator is zero".into(),
        });
    }
    if num.len() > den.len() {
        return Err(HinfError::InvalidWeight {
            reason: format!(
                "transfer function is improper: numerator degree {} > denominator degree {}",
                num.len() - 1,
                den.len() - 1
            ),
        });
    }
    if num.iter().chain(den.iter()).any(|v| !v.is_finite()) {
        return Err(HinfError::InvalidWeight {
            reason: "non-finite coefficient".into(),
        });
    }
    let n = den.len() - 1;
    let a0 = den[0];
    let a: Vec<f64> = den.iter().map(|v| v / a0).collect();
    let mut b = vec![0.0; n + 1];
    let off = n + 1 - num.len();
    for (i, v) in num.iter().enumerate() {
        b[off + i] = v / a0;
    }
    // G = b0 + (β(x))/(a(x)) with β_i = b_i − b0 a_i.
    let d0 = b[0];
    let A = Mat::from_fn(n, n, |i, j| {
        if i == 0 {
            -a[j + 1]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let B = Mat::from_fn(n, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let C = Mat::from_fn(1, n, |_, j| b[j + 1] - d0 * a[j + 1]);
    let D = Mat::from_fn(1, 1, |_, _| d0);
    ss(A, B, C, D, t)
}

fn trim_leading(p: &[f64]) -> Vec<f64> {
    let first = p.iter().position(|v| *v != 0.0).unwrap_or(p.len());
    p[first..].to_vec()
}

/// Frequency response `D + C (x I − A)⁻¹ B` at the complex point `x` (`x = jω` or `e^{jθ}`).
pub fn evaluate(sys: &StateSpace, x: faer::c64) -> Option<Mat<faer::c64>> {
    use faer::c64;
    use faer::linalg::solvers::Solve;
    let n = sys.nstates();
    let to_c = |m: &Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0));
    let (Bc, Cc, Dc) = (to_c(&sys.b), to_c(&sys.c), to_c(&sys.d));
    if n == 0 {
        return Some(Dc);
    }
    let M = Mat::from_fn(n, n, |i, j| {
        let v = c64::new(-sys.a[(i, j)], 0.0);
        if i == j {
            v + x
        } else {
            v
        }
    });
    let X = M.partial_piv_lu().solve(&Bc);
    let G = &Dc + &Cc * &X;
    let finite = (0..G.ncols())
        .all(|j| (0..G.nrows()).all(|i| G[(i, j)].re.is_finite() && G[(i, j)].im.is_finite()));
    finite.then_some(G)
}
