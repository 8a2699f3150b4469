//! The closed loop of the linearizing change of variables (affine in the LMI variables) and
//! the H∞ and H2 LMIs built on it (see the [module docs](super)).
#![allow(non_snake_case)]

use super::affine::{Aff, Vars};
use crate::plant::{GeneralizedPlant, PlantBlocks};
use faer::Mat;

/// Controller variables of the change of variables.
pub(super) struct CtrlVars {
    pub(super) X: Aff,
    pub(super) Y: Aff,
    pub(super) Ah: Aff,
    pub(super) Bh: Aff,
    pub(super) Ch: Aff,
    pub(super) Dh: Aff,
}

/// The affine closed-loop blocks for the channel `(rows of z, columns of w)`.
pub(super) struct ClosedLoop {
    pub(super) XX: Aff,
    pub(super) AA: Aff,
    pub(super) BB: Aff,
    pub(super) CC: Aff,
    pub(super) DD: Aff,
}

pub(super) fn select_rows(m: &Mat<f64>, rows: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)])
}
pub(super) fn select_cols(m: &Mat<f64>, cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), cols.len(), |i, j| m[(i, cols[j])])
}

pub(super) fn closed_loop(b: &PlantBlocks, v: &CtrlVars, zs: &[usize], ws: &[usize]) -> ClosedLoop {
    let n = b.a.nrows();
    let B1 = select_cols(&b.b1, ws);
    let C1 = select_rows(&b.c1, zs);
    let D11 = select_cols(&select_rows(&b.d11, zs), ws);
    let D12 = select_rows(&b.d12, zs);
    let D21 = select_cols(&b.d21, ws);
    let I = Aff::identity(n);
    let XX = Aff::blocks(&[vec![v.Y.clone(), I.clone()], vec![I.clone(), v.X.clone()]]);
    let a11 = v.Y.lmul(&b.a).add(&v.Ch.lmul(&b.b2));
    let a12 = Aff::cst(&b.a).add(&v.Dh.lmul(&b.b2).rmul(&b.c2));
    let a21 = v.Ah.clone();
    let a22 = v.X.rmul(&b.a).add(&v.Bh.rmul(&b.c2));
    let AA = Aff::blocks(&[vec![a11, a12], vec![a21, a22]]);
    let b1 = Aff::cst(&B1).add(&v.Dh.lmul(&b.b2).rmul(&D21));
    let b2 = v.X.rmul(&B1).add(&v.Bh.rmul(&D21));
    let BB = Aff::blocks(&[vec![b1], vec![b2]]);
    let c1 = v.Y.lmul(&C1).add(&v.Ch.lmul(&D12));
    let c2 = Aff::cst(&C1).add(&v.Dh.lmul(&D12).rmul(&b.c2));
    let CC = Aff::blocks(&[vec![c1, c2]]);
    let DD = Aff::cst(&D11).add(&v.Dh.lmul(&D12).rmul(&D21));
    ClosedLoop { XX, AA, BB, CC, DD }
}

/// `[[𝐗, 𝐀, 𝐁, 0], [𝐀ᵀ, 𝐗, 0, 𝐂ᵀ], [𝐁ᵀ, 0, I, 𝐃ᵀ], [0, 𝐂, 𝐃, level]]` with `level = t I`.
pub(super) fn hinf_lmi(cl: &ClosedLoop, level: Aff) -> Aff {
    let (n2, m, p) = (cl.XX.rows(), cl.BB.cols(), cl.CC.rows());
    Aff::blocks(&[
        vec![
            cl.XX.clone(),
            cl.AA.clone(),
            cl.BB.clone(),
            Aff::zeros(n2, p),
        ],
        vec![cl.AA.t(), cl.XX.clone(), Aff::zeros(n2, m), cl.CC.t()],
        vec![cl.BB.t(), Aff::zeros(m, n2), Aff::identity(m), cl.DD.t()],
        vec![Aff::zeros(p, n2), cl.CC.clone(), cl.DD.clone(), level],
    ])
}

pub(super) fn h2_lmis(cl: &ClosedLoop, W: &Aff) -> (Aff, Aff) {
    let (n2, m, p) = (cl.XX.rows(), cl.BB.cols(), cl.CC.rows());
    let first = Aff::blocks(&[
        vec![cl.XX.clone(), cl.AA.clone(), cl.BB.clone()],
        vec![cl.AA.t(), cl.XX.clone(), Aff::zeros(n2, m)],
        vec![cl.BB.t(), Aff::zeros(m, n2), Aff::identity(m)],
    ]);
    let second = Aff::blocks(&[
        vec![W.clone(), cl.CC.clone(), cl.DD.clone()],
        vec![cl.CC.t(), cl.XX.clone(), Aff::zeros(n2, m)],
        vec![cl.DD.t(), Aff::zeros(m, n2), Aff::identity(m)],
    ]);
    let _ = p;
    (first, second)
}

pub(super) fn alloc(p: &GeneralizedPlant, vars: &mut Vars) -> CtrlVars {
    let (n, m2, p2) = (p.nstates(), p.ncon, p.nmeas);
    CtrlVars {
        X: vars.sym(n),
        Y: vars.sym(n),
        Ah: vars.full(n, n),
        Bh: vars.full(n, p2),
        Ch: vars.full(m2, n),
        Dh: vars.full(m2, p2),
    }
}
