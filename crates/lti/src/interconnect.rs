//! Interconnections of state-space systems. Every function refuses to mix sample times.
//!
//! Conventions follow python-control:
//! - [`series`]`(g1, g2)` is `g2 · g1` (u → g1 → g2 → y);
//! - [`parallel`]: `y = g1 u + g2 u`;
//! - [`feedback`]`(g1, g2, sign)`: `u₁ = u + sign · y₂`, `u₂ = y₁`, output `y₁`
//!   (`sign = −1` is negative feedback);
//! - [`lft_lower`]`(P, K, nu, ny)`: the last `nu` inputs and last `ny` outputs of `P` are
//!   closed with `u = K y`:
//!   $$\mathcal F_l(P, K) = P_{11} + P_{12} K (I - P_{22} K)^{-1} P_{21};$$
//! - [`lft_upper`]`(P, Δ, nw, nz)`: the first `nw` inputs and `nz` outputs with `w = Δ z`:
//!   $$\mathcal F_u(P, \Delta) = P_{22} + P_{21} \Delta (I - P_{11} \Delta)^{-1} P_{12}.$$
//!
//! Algebraic loops (`I − D₂ D₁` or `I − D₂₂ D_K` singular) are typed errors.

use crate::dense::{blkdiag, block, solve};
use crate::{LtiError, StateSpace};
use faer::{Mat, MatRef};

fn dims_err(what: &str, got: usize, expected: usize) -> LtiError {
    LtiError::Dimension {
        what: what.to_string(),
        rows: got,
        cols: 0,
        expected: format!("{expected}"),
    }
}

/// Series connection `y = g2(g1(u))`, i.e. `g2 · g1`.
pub fn series(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, LtiError> {
    g1.check_same_time(g2)?;
    if g2.ninputs() != g1.noutputs() {
        return Err(dims_err(
            "series: inputs of g2 (must equal outputs of g1)",
            g2.ninputs(),
            g1.noutputs(),
        ));
    }
    let (n1, n2) = (g1.nstates(), g2.nstates());
    let b2c1 = &g2.b * &g1.c;
    let a = block(
        &[n1, n2],
        &[n1, n2],
        &[
            &[Some(g1.a.as_ref()), None],
            &[Some(b2c1.as_ref()), Some(g2.a.as_ref())],
        ],
    );
    let b2d1 = &g2.b * &g1.d;
    let b = block(
        &[n1, n2],
        &[g1.ninputs()],
        &[&[Some(g1.b.as_ref())], &[Some(b2d1.as_ref())]],
    );
    let d2c1 = &g2.d * &g1.c;
    let c = block(
        &[g2.noutputs()],
        &[n1, n2],
        &[&[Some(d2c1.as_ref()), Some(g2.c.as_ref())]],
    );
    let d = &g2.d * &g1.d;
    StateSpace::new(a, b, c, d, g1.sample_time)
}

/// Parallel connection `y = g1 u + g2 u`.
pub fn parallel(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, LtiError> {
    g1.check_same_time(g2)?;
    if g1.ninputs() != g2.ninputs() || g1.noutputs() != g2.noutputs() {
        return Err(LtiError::Dimension {
            what: "parallel: g2 (inputs x outputs)".into(),
            rows: g2.ninputs(),
            cols: g2.noutputs(),
            expected: format!(
                "{} inputs, {} outputs (those of g1)",
                g1.ninputs(),
                g1.noutputs()
            ),
        });
    }
    let (n1, n2) = (g1.nstates(), g2.nstates());
    let a = blkdiag(g1.a.as_ref(), g2.a.as_ref());
    let b = block(
        &[n1, n2],
        &[g1.ninputs()],
        &[&[Some(g1.b.as_ref())], &[Some(g2.b.as_ref())]],
    );
    let c = block(
        &[g1.noutputs()],
        &[n1, n2],
        &[&[Some(g1.c.as_ref()), Some(g2.c.as_ref())]],
    );
    StateSpace::new(a, b, c, &g1.d + &g2.d, g1.sample_time)
}

/// Block-diagonal stacking: inputs `[u₁; u₂]`, outputs `[y₁; y₂]`.
pub fn append(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace, LtiError> {
    g1.check_same_time(g2)?;
    StateSpace::new(
        blkdiag(g1.a.as_ref(), g2.a.as_ref()),
        blkdiag(g1.b.as_ref(), g2.b.as_ref()),
        blkdiag(g1.c.as_ref(), g2.c.as_ref()),
        blkdiag(g1.d.as_ref(), g2.d.as_ref()),
        g1.sample_time,
    )
}

/// Sign of a feedback connection (explicit on purpose: no silent default).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u₁ = u − y₂`.
    Negative,
    /// `u₁ = u + y₂`.
    Positive,
}

/// Feedback: `u₁ = u ± y₂`, `u₂ = y₁`, output `y₁`.
pub fn feedback(
    g1: &StateSpace,
    g2: &StateSpace,
    sign: FeedbackSign,
) -> Result<StateSpace, LtiError> {
    g1.check_same_time(g2)?;
    if g2.ninputs() != g1.noutputs() || g2.noutputs() != g1.ninputs() {
        return Err(LtiError::Dimension {
            what: "feedback: g2 (outputs x inputs)".into(),
            rows: g2.noutputs(),
            cols: g2.ninputs(),
            expected: format!("{}x{} (g1's inputs x outputs)", g1.ninputs(), g1.noutputs()),
        });
    }
    let sg = match sign {
        FeedbackSign::Negative => -1.0,
        FeedbackSign::Positive => 1.0,
    };
    // Express as a lower LFT of P = [[g1, g1],[g1, g1]]-like plant is overkill; solve directly:
    // u₁ = E (u + s D₂ C₁ x₁ + s C₂ x₂), E = (I − s D₂ D₁)⁻¹.
    let m1 = g1.ninputs();
    let (n1, n2) = (g1.nstates(), g2.nstates());
    let loop_m = Mat::<f64>::identity(m1, m1) - &g2.d * &g1.d * faer::Scale(sg);
    let why = "algebraic loop: I − sign·D₂D₁ is not invertible";
    let e = solve(
        loop_m.as_ref(),
        Mat::<f64>::identity(m1, m1).as_ref(),
        "I − sign·D2·D1",
        why,
    )?;
    // u₁ = Ux1 x₁ + Ux2 x₂ + Uu u
    let ux1 = &e * &g2.d * &g1.c * faer::Scale(sg);
    let ux2 = &e * &g2.c * faer::Scale(sg);
    let uu = e;
    // y₁ = C₁ x₁ + D₁ u₁
    let yx1 = &g1.c + &g1.d * &ux1;
    let yx2 = &g1.d * &ux2;
    let yu = &g1.d * &uu;
    let a11 = &g1.a + &g1.b * &ux1;
    let a12 = &g1.b * &ux2;
    let a21 = &g2.b * &yx1;
    let a22 = &g2.a + &g2.b * &yx2;
    let a = block(
        &[n1, n2],
        &[n1, n2],
        &[
            &[Some(a11.as_ref()), Some(a12.as_ref())],
            &[Some(a21.as_ref()), Some(a22.as_ref())],
        ],
    );
    let b1 = &g1.b * &uu;
    let b2 = &g2.b * &yu;
    let b = block(
        &[n1, n2],
        &[m1],
        &[&[Some(b1.as_ref())], &[Some(b2.as_ref())]],
    );
    let c = block(
        &[g1.noutputs()],
        &[n1, n2],
        &[&[Some(yx1.as_ref()), Some(yx2.as_ref())]],
    );
    StateSpace::new(a, b, c, yu, g1.sample_time)
}

fn sub(m: &Mat<f64>, r0: usize, c0: usize, nr: usize, nc: usize) -> MatRef<'_, f64> {
    m.as_ref().submatrix(r0, c0, nr, nc)
}

/// Lower LFT `F_l(P, K)`: the last `nu` inputs (u) and last `ny` outputs (y) of `P` are
/// closed by `u = K y`; `K` must have `ny` inputs and `nu` outputs.
pub fn lft_lower(
    p: &StateSpace,
    k: &StateSpace,
    nu: usize,
    ny: usize,
) -> Result<StateSpace, LtiError> {
    p.check_same_time(k)?;
    if nu > p.ninputs() || ny > p.noutputs() {
        return Err(LtiError::Dimension {
            what: "lft_lower: (nu, ny)".into(),
            rows: nu,
            cols: ny,
            expected: format!(
                "at most ({}, {}) (the inputs and outputs of P)",
                p.ninputs(),
                p.noutputs()
            ),
        });
    }
    if k.ninputs() != ny || k.noutputs() != nu {
        return Err(LtiError::Dimension {
            what: "lft_lower: K (outputs x inputs)".into(),
            rows: k.noutputs(),
            cols: k.ninputs(),
            expected: format!("{nu}x{ny} (nu x ny)"),
        });
    }
    let n = p.nstates();
    let nk = k.nstates();
    let nw = p.ninputs() - nu;
    let nz = p.noutputs() - ny;
    let (b1, b2) = (sub(&p.b, 0, 0, n, nw), sub(&p.b, 0, nw, n, nu));
    let (c1, c2) = (sub(&p.c, 0, 0, nz, n), sub(&p.c, nz, 0, ny, n));
    let d11 = sub(&p.d, 0, 0, nz, nw);
    let d12 = sub(&p.d, 0, nw, nz, nu);
    let d21 = sub(&p.d, nz, 0, ny, nw);
    let d22 = sub(&p.d, nz, nw, ny, nu);
    // y = Ey (C₂ x + D₂₂ C_K x_K + D₂₁ w), Ey = (I − D₂₂ D_K)⁻¹
    let loop_m = Mat::<f64>::identity(ny, ny) - d22 * &k.d;
    let ey = solve(
        loop_m.as_ref(),
        Mat::<f64>::identity(ny, ny).as_ref(),
        "I − D22·DK",
        "algebraic loop in the lower LFT",
    )?;
    let yx = &ey * c2;
    let yk = &ey * d22 * &k.c;
    let yw = &ey * d21;
    let ux = &k.d * &yx;
    let uk = &k.c + &k.d * &yk;
    let uw = &k.d * &yw;
    let a11 = &p.a + b2 * &ux;
    let a12 = b2 * &uk;
    let a21 = &k.b * &yx;
    let a22 = &k.a + &k.b * &yk;
    let a = block(
        &[n, nk],
        &[n, nk],
        &[
            &[Some(a11.as_ref()), Some(a12.as_ref())],
            &[Some(a21.as_ref()), Some(a22.as_ref())],
        ],
    );
    let bb1 = b1 + b2 * &uw;
    let bb2 = &k.b * &yw;
    let b = block(
        &[n, nk],
        &[nw],
        &[&[Some(bb1.as_ref())], &[Some(bb2.as_ref())]],
    );
    let cc1 = c1 + d12 * &ux;
    let cc2 = d12 * &uk;
    let c = block(
        &[nz],
        &[n, nk],
        &[&[Some(cc1.as_ref()), Some(cc2.as_ref())]],
    );
    let d = d11 + d12 * &uw;
    StateSpace::new(a, b, c, d, p.sample_time)
}

/// Upper LFT `F_u(P, Δ)`: the first `nw` inputs and first `nz` outputs of `P` are closed by
/// `w = Δ z`; `Δ` must have `nz` inputs and `nw` outputs.
pub fn lft_upper(
    p: &StateSpace,
    delta: &StateSpace,
    nw: usize,
    nz: usize,
) -> Result<StateSpace, LtiError> {
    if nw > p.ninputs() || nz > p.noutputs() {
        return Err(LtiError::Dimension {
            what: "lft_upper: (nw, nz)".into(),
            rows: nw,
            cols: nz,
            expected: format!(
                "at most ({}, {}) (the inputs and outputs of P)",
                p.ninputs(),
                p.noutputs()
            ),
        });
    }
    // Move the upper channels last, then it is a lower LFT.
    let inputs: Vec<usize> = (nw..p.ninputs()).chain(0..nw).collect();
    let outputs: Vec<usize> = (nz..p.noutputs()).chain(0..nz).collect();
    let swapped = p.select(&inputs, &outputs)?;
    lft_lower(&swapped, delta, nw, nz)
}

impl StateSpace {
    /// Subsystem with the given inputs and outputs, in the given order (selection and
    /// reordering; indices may repeat).
    pub fn select(&self, inputs: &[usize], outputs: &[usize]) -> Result<StateSpace, LtiError> {
        for &j in inputs {
            if j >= self.ninputs() {
                return Err(LtiError::IndexOutOfRange {
                    what: "input",
                    index: j,
                    len: self.ninputs(),
                });
            }
        }
        for &i in outputs {
            if i >= self.noutputs() {
                return Err(LtiError::IndexOutOfRange {
                    what: "output",
                    index: i,
                    len: self.noutputs(),
                });
            }
        }
        let n = self.nstates();
        let b = Mat::from_fn(n, inputs.len(), |r, c| self.b[(r, inputs[c])]);
        let c = Mat::from_fn(outputs.len(), n, |r, k| self.c[(outputs[r], k)]);
        let d = Mat::from_fn(outputs.len(), inputs.len(), |r, k| {
            self.d[(outputs[r], inputs[k])]
        });
        StateSpace::new(self.a.clone(), b, c, d, self.sample_time)
    }
}
