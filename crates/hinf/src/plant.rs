//! The generalized plant and its partition.
//!
//! $$ P = \left[\begin{array}{c|cc} A & B_1 & B_2 \\ \hline C_1 & D_{11} & D_{12} \\
//!        C_2 & D_{21} & D_{22} \end{array}\right], \qquad
//!    \begin{bmatrix} z \\ y \end{bmatrix} = P \begin{bmatrix} w \\ u \end{bmatrix},
//!    \quad u = K y . $$
//! The last `ncon` inputs are the controls `u`, the last `nmeas` outputs the measurements
//! `y`; the closed loop `T_zw` is the lower LFT `F_l(P, K)` (python-control's convention).
#![allow(non_snake_case)]

use crate::HinfError;
use faer::Mat;
use lti::StateSpace;

/// A generalized plant with its partition sizes.
#[derive(Debug, Clone)]
pub struct GeneralizedPlant {
    /// The whole plant `[w; u] → [z; y]`.
    pub sys: StateSpace,
    /// Number of measurements `y` (the last outputs).
    pub nmeas: usize,
    /// Number of controls `u` (the last inputs).
    pub ncon: usize,
}

/// The nine blocks of a partitioned plant, copied out.
#[derive(Debug, Clone)]
pub struct PlantBlocks {
    pub a: Mat<f64>,
    pub b1: Mat<f64>,
    pub b2: Mat<f64>,
    pub c1: Mat<f64>,
    pub c2: Mat<f64>,
    pub d11: Mat<f64>,
    pub d12: Mat<f64>,
    pub d21: Mat<f64>,
    pub d22: Mat<f64>,
}

impl GeneralizedPlant {
    /// Check the partition: `1 ≤ ncon < ninputs` and `1 ≤ nmeas < noutputs`, so that
    /// at least one exogenous input `w` and one performance output `z` remain.
    pub fn new(sys: StateSpace, nmeas: usize, ncon: usize) -> Result<Self, HinfError> {
        if ncon == 0 || ncon >= sys.ninputs() {
            return Err(HinfError::Partition {
                reason: format!(
                    "ncon = {ncon} but the plant has {} inputs; need 1 <= ncon < ninputs so that w is not empty",
                    sys.ninputs()
                ),
            });
        }
        if nmeas == 0 || nmeas >= sys.noutputs() {
            return Err(HinfError::Partition {
                reason: format!(
                    "nmeas = {nmeas} but the plant has {} outputs; need 1 <= nmeas < noutputs so that z is not empty",
                    sys.noutputs()
                ),
            });
        }
        Ok(Self { sys, nmeas, ncon })
    }

    /// Build from the nine blocks (shapes are checked by `StateSpace::new`).
    pub fn from_blocks(b: &PlantBlocks, sample_time: lti::SampleTime) -> Result<Self, HinfError> {
        use crate::linalg::{blocks, hcat};
        let (ncon, nmeas) = (b.b2.ncols(), b.c2.nrows());
        let check = |what: &str, m: &Mat<f64>, r: usize, c: usize| {
            if m.nrows() != r || m.ncols() != c {
                Err(HinfError::Partition {
                    reason: format!("{what} is {}x{}, expected {r}x{c}", m.nrows(), m.ncols()),
                })
            } else {
                Ok(())
            }
        };
        let (n, m1, p1) = (b.a.nrows(), b.b1.ncols(), b.c1.nrows());
        check("B1", &b.b1, n, m1)?;
        check("B2", &b.b2, n, ncon)?;
        check("C1", &b.c1, p1, n)?;
        check("C2", &b.c2, nmeas, n)?;
        check("D11", &b.d11, p1, m1)?;
        check("D12", &b.d12, p1, ncon)?;
        check("D21", &b.d21, nmeas, m1)?;
        check("D22", &b.d22, nmeas, ncon)?;
        let sys = StateSpace::new(
            b.a.clone(),
            hcat(&b.b1, &b.b2),
            crate::linalg::vcat(&b.c1, &b.c2),
            blocks(&[&[&b.d11, &b.d12], &[&b.d21, &b.d22]]),
            sample_time,
        )?;
        Self::new(sys, nmeas, ncon)
    }

    pub fn nstates(&self) -> usize {
        self.sys.nstates()
    }
    /// Number of exogenous inputs `w`.
    pub fn nw(&self) -> usize {
        self.sys.ninputs() - self.ncon
    }
    /// Number of performance outputs `z`.
    pub fn nz(&self) -> usize {
        self.sys.noutputs() - self.nmeas
    }

    /// The nine blocks.
    pub fn blocks(&self) -> PlantBlocks {
        let s = &self.sys;
        let (n, m1, p1) = (self.nstates(), self.nw(), self.nz());
        let (m2, p2) = (self.ncon, self.nmeas);
        let sub = |m: &Mat<f64>, r, c, nr, nc| m.as_ref().submatrix(r, c, nr, nc).to_owned();
        PlantBlocks {
            a: s.a.clone(),
            b1: sub(&s.b, 0, 0, n, m1),
            b2: sub(&s.b, 0, m1, n, m2),
            c1: sub(&s.c, 0, 0, p1, n),
            c2: sub(&s.c, p1, 0, p2, n),
            d11: sub(&s.d, 0, 0, p1, m1),
            d12: sub(&s.d, 0, m1, p1, m2),
            d21: sub(&s.d, p1, 0, p2, m1),
            d22: sub(&s.d, p1, m1, p2, m2),
        }
    }

    /// Closed loop `T_zw = F_l(P, K)`.
    pub fn close_loop(&self, k: &StateSpace) -> Result<StateSpace, HinfError> {
        if k.ninputs() != self.nmeas || k.noutputs() != self.ncon {
            return Err(HinfError::Partition {
                reason: format!(
                    "controller is {}x{} (outputs x inputs) but the plant needs ncon x nmeas = {}x{}",
                    k.noutputs(),
                    k.ninputs(),
                    self.ncon,
                    self.nmeas
                ),
            });
        }
        Ok(lti::lft_lower(&self.sys, k, self.ncon, self.nmeas)?)
    }
}
