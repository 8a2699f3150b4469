//! Generalized plants from a plant `G` and weights (paper §III.A–B).
//!
//! * [`weighted`] (default): `y = G (u + w)`, `z = [W_y y; W_u u]`, `u = K y` — the
//!   disturbance enters at the actuator (the paper's `G_zw = G_zu`, `G_yw = G_yu`), `W_y`
//!   emphasizes the output at the disturbance frequency, `W_u` penalizes control effort.
//! * [`paper_literal`]: equation (tildeGzw_aug) read literally, the filters inside the
//!   loop: the designed `G_c` sees `y_f = W_y y` and drives `u = W_u u_c`, so
//!   `T_zw = G + G W_u (I − G_c W_y G W_u)⁻¹ G_c W_y G` and the implemented controller is
//!   `K = W_u G_c W_y` ([`implemented_controller`]).
//! * [`sensitivity`]: the disturbance at the output (`y = G u + w`), `T_zw = [W_y S; W_u K S]`.
//! * [`augw`]: MATLAB-style mixed sensitivity `P = [W₁, −W₁G; 0, W₂; 0, W₃G; I, −G]`
//!   (`z = [W₁ e; W₂ u; W₃ G u]`, `y = e = w − G u`).
#![allow(non_snake_case)]

use crate::linalg::{blocks, eye, scale, zeros};
use crate::plant::GeneralizedPlant;
use crate::HinfError;
use faer::Mat;
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// Which interconnection to build (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Interconnection {
    #[default]
    Weighted,
    PaperLiteral,
    /// [`sensitivity`]: output disturbance, `T_zw = [W_y S; W_u K S]`.
    Sensitivity,
}

fn check_siso_square(g: &StateSpace, wy: &StateSpace, wu: &StateSpace) -> Result<(), HinfError> {
    g.check_same_time(wy)?;
    g.check_same_time(wu)?;
    let (p, m) = (g.noutputs(), g.ninputs());
    if wy.ninputs() != p || wy.noutputs() != p {
        return Err(HinfError::Partition {
            reason: format!(
                "W_y must be {p}x{p} (G has {p} outputs), got {}x{}",
                wy.noutputs(),
                wy.ninputs()
            ),
        });
    }
    if wu.ninputs() != m || wu.noutputs() != m {
        return Err(HinfError::Partition {
            reason: format!(
                "W_u must be {m}x{m} (G has {m} inputs), got {}x{}",
                wu.noutputs(),
                wu.ninputs()
            ),
        });
    }
    Ok(())
}

/// `weighted` interconnection; inputs `[w; u]` (each `m` wide), outputs `[W_y y; W_u u; y]`.
pub fn weighted(
    g: &StateSpace,
    wy: &StateSpace,
    wu: &StateSpace,
) -> Result<GeneralizedPlant, HinfError> {
    weighted_loop(g, wy, wu, DisturbanceAt::Input)
}

/// `sensitivity` interconnection: the disturbance at the output, `y = G u + w`,
/// `z = [W_y y; W_u u]`, `u = K y`, so that `T_zw = [W_y S; W_u K S]` with
/// `S = (I − G K)⁻¹` — the classic S/KS mixed sensitivity in this crate's `u = K y` sign
/// convention. A weight `W_y` with a floor `1/M` bounds the peak sensitivity `‖S‖∞ ≤ γ M`;
/// its peak at the disturbance frequency forces the attenuation there. Inputs `[w; u]`,
/// outputs `[W_y y; W_u u; y]`.
pub fn sensitivity(
    g: &StateSpace,
    wy: &StateSpace,
    wu: &StateSpace,
) -> Result<GeneralizedPlant, HinfError> {
    weighted_loop(g, wy, wu, DisturbanceAt::Output)
}

/// Where the disturbance `w` of [`weighted_loop`] enters.
#[derive(Debug, Clone, Copy)]
enum DisturbanceAt {
    /// At the actuator, `y = G (u + w)`: `w` is `m` wide.
    Input,
    /// At the output, `y = G u + w`: `w` is `p` wide.
    Output,
}

/// `z = [W_y y; W_u u]`, `y = G u + G_w w` with `G_w = G` (disturbance at the input) or
/// `G_w = I` (at the output). With `G = (A, B, C, D)`, `G_w` shares `G`'s states as
/// `(A, B_w, C, D_w)`, `(B_w, D_w) = (B, D)` or `(0, I)`, so on the states
/// `[x_G; x_Wy; x_Wu]` only the `w` column differs:
/// `B = [B_w, B; B_y D_w, B_y D; 0, B_u]`, `D = [D_y D_w, D_y D; 0, D_u; D_w, D]`.
fn weighted_loop(
    g: &StateSpace,
    wy: &StateSpace,
    wu: &StateSpace,
    at: DisturbanceAt,
) -> Result<GeneralizedPlant, HinfError> {
    check_siso_square(g, wy, wu)?;
    let (ng, ny, nu) = (g.nstates(), wy.nstates(), wu.nstates());
    let (p, m) = (g.noutputs(), g.ninputs());
    let (b_w, d_w) = match at {
        DisturbanceAt::Input => (g.b.clone(), g.d.clone()),
        DisturbanceAt::Output => (zeros(ng, p), eye(p)),
    };
    let nw = d_w.ncols();
    let A = blocks(&[
        &[&g.a, &zeros(ng, ny), &zeros(ng, nu)],
        &[&(&wy.b * &g.c), &wy.a, &zeros(ny, nu)],
        &[&zeros(nu, ng), &zeros(nu, ny), &wu.a],
    ]);
    let Bw = blocks(&[&[&b_w], &[&(&wy.b * &d_w)], &[&zeros(nu, nw)]]);
    let Bu = blocks(&[&[&g.b], &[&(&wy.b * &g.d)], &[&wu.b]]);
    let B = blocks(&[&[&Bw, &Bu]]);
    let C = blocks(&[
        &[&(&wy.d * &g.c), &wy.c, &zeros(p, nu)],
        &[&zeros(m, ng), &zeros(m, ny), &wu.c],
        &[&g.c, &zeros(p, ny), &zeros(p, nu)],
    ]);
    let D = blocks(&[
        &[&(&wy.d * &d_w), &(&wy.d * &g.d)],
        &[&zeros(m, nw), &wu.d],
        &[&d_w, &g.d],
    ]);
    GeneralizedPlant::new(StateSpace::new(A, B, C, D, g.sample_time)?, p, m)
}

/// `paper-literal` interconnection for the designed `G_c`: inputs `[w; u_c]`, outputs
/// `[z = y; y_f = W_y y]` with `u = W_u u_c`, `y = G (u + w)`.
pub fn paper_literal(
    g: &StateSpace,
    wy: &StateSpace,
    wu: &StateSpace,
) -> Result<GeneralizedPlant, HinfError> {
    check_siso_square(g, wy, wu)?;
    let (ng, ny, nu) = (g.nstates(), wy.nstates(), wu.nstates());
    let (p, m) = (g.noutputs(), g.ninputs());
    // u = Cu xu + Du uc; states [x_G; x_Wy; x_Wu]
    let A = blocks(&[
        &[&g.a, &zeros(ng, ny), &(&g.b * &wu.c)],
        &[&(&wy.b * &g.c), &wy.a, &(&wy.b * &g.d * &wu.c)],
        &[&zeros(nu, ng), &zeros(nu, ny), &wu.a],
    ]);
    let Bw = blocks(&[&[&g.b], &[&(&wy.b * &g.d)], &[&zeros(nu, m)]]);
    let Bu = blocks(&[&[&(&g.b * &wu.d)], &[&(&wy.b * &g.d * &wu.d)], &[&wu.b]]);
    let B = blocks(&[&[&Bw, &Bu]]);
    let C = blocks(&[
        &[&g.c, &zeros(p, ny), &(&g.d * &wu.c)],
        &[&(&wy.d * &g.c), &wy.c, &(&wy.d * &g.d * &wu.c)],
    ]);
    let D = blocks(&[
        &[&g.d, &(&g.d * &wu.d)],
        &[&(&wy.d * &g.d), &(&wy.d * &g.d * &wu.d)],
    ]);
    GeneralizedPlant::new(StateSpace::new(A, B, C, D, g.sample_time)?, p, m)
}

/// The controller to implement for the `paper-literal` design: `K = W_u G_c W_y`.
pub fn implemented_controller(
    gc: &StateSpace,
    wy: &StateSpace,
    wu: &StateSpace,
) -> Result<StateSpace, HinfError> {
    let a = lti::series(wy, gc)?;
    Ok(lti::series(&a, wu)?)
}

/// Mixed-sensitivity plant (MATLAB `augw`): `z = [W₁ e; W₂ u; W₃ G u]`, `y = e = w − G u`.
/// `None` weights are omitted from `z`. `G` is `p × m`; `W₁`, `W₃` must be `·×p`, `W₂` `·×m`.
pub fn augw(
    g: &StateSpace,
    w1: Option<&StateSpace>,
    w2: Option<&StateSpace>,
    w3: Option<&StateSpace>,
) -> Result<GeneralizedPlant, HinfError> {
    let (ng, p, m) = (g.nstates(), g.noutputs(), g.ninputs());
    for w in [w1, w2, w3].into_iter().flatten() {
        g.check_same_time(w)?;
    }
    if w1.is_none() && w2.is_none() && w3.is_none() {
        return Err(HinfError::Partition {
            reason: "augw needs at least one of W1, W2, W3".into(),
        });
    }
    let dims =
        |w: Option<&StateSpace>, inputs: usize, name: &str| -> Result<(usize, usize), HinfError> {
            match w {
                None => Ok((0, 0)),
                Some(w) if w.ninputs() == inputs => Ok((w.nstates(), w.noutputs())),
                Some(w) => Err(HinfError::Partition {
                    reason: format!("{name} must have {inputs} inputs, got {}", w.ninputs()),
                }),
            }
        };
    let (n1, q1) = dims(w1, p, "W1")?;
    let (n2, q2) = dims(w2, m, "W2")?;
    let (n3, q3) = dims(w3, p, "W3")?;
    let get = |w: Option<&StateSpace>, inputs: usize| -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        match w {
            Some(w) => (w.a.clone(), w.b.clone(), w.c.clone(), w.d.clone()),
            None => (zeros(0, 0), zeros(0, inputs), zeros(0, 0), zeros(0, inputs)),
        }
    };
    let (A1, B1, C1, D1) = get(w1, p);
    let (A2, B2, C2, D2) = get(w2, m);
    let (A3, B3, C3, D3) = get(w3, p);
    // e = w − (Cg xg + Dg u); states [xg; x1; x2; x3]
    let nC = |x: &Mat<f64>| scale(x, -1.0);
    let A = blocks(&[
        &[&g.a, &zeros(ng, n1), &zeros(ng, n2), &zeros(ng, n3)],
        &[&nC(&(&B1 * &g.c)), &A1, &zeros(n1, n2), &zeros(n1, n3)],
        &[&zeros(n2, ng), &zeros(n2, n1), &A2, &zeros(n2, n3)],
        &[&(&B3 * &g.c), &zeros(n3, n1), &zeros(n3, n2), &A3],
    ]);
    let Bw = blocks(&[&[&zeros(ng, p)], &[&B1], &[&zeros(n2, p)], &[&zeros(n3, p)]]);
    let Bu = blocks(&[&[&g.b], &[&nC(&(&B1 * &g.d))], &[&B2], &[&(&B3 * &g.d)]]);
    let B = blocks(&[&[&Bw, &Bu]]);
    let C = blocks(&[
        &[&nC(&(&D1 * &g.c)), &C1, &zeros(q1, n2), &zeros(q1, n3)],
        &[&zeros(q2, ng), &zeros(q2, n1), &C2, &zeros(q2, n3)],
        &[&(&D3 * &g.c), &zeros(q3, n1), &zeros(q3, n2), &C3],
        &[&nC(&g.c), &zeros(p, n1), &zeros(p, n2), &zeros(p, n3)],
    ]);
    let D = blocks(&[
        &[&D1, &nC(&(&D1 * &g.d))],
        &[&zeros(q2, p), &D2],
        &[&zeros(q3, p), &(&D3 * &g.d)],
        &[&eye(p), &nC(&g.d)],
    ]);
    GeneralizedPlant::new(StateSpace::new(A, B, C, D, g.sample_time)?, p, m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weights::Weight;
    use lti::SampleTime;

    fn siso(num: &[f64], den: &[f64]) -> StateSpace {
        Weight::Discrete {
            num: num.into(),
            den: den.into(),
        }
        .to_ss(SampleTime::Discrete(0.1))
        .unwrap()
    }

    /// Reference: the loop equations of each interconnection, evaluated from the scalar
    /// frequency responses of `G`, `W_y`, `W_u` and a static `K` (`u = K y`,
    /// `S = 1/(1 − G K)`): `weighted` (w at the input) closes to `T_zw = [W_y S G; W_u K S G]`,
    /// `sensitivity` (w at the output) to `[W_y S; W_u K S]`. Tolerance 1e-10 relative: the
    /// responses are O(1) and the state-space evaluation costs a few dozen roundings.
    #[test]
    fn closed_loops_are_the_weighted_sensitivities() {
        let g = siso(&[0.2, 0.1], &[1.0, -1.2, 0.5]);
        let wy = siso(&[1.0, -0.3], &[1.0, -0.8]);
        let wu = siso(&[0.5], &[1.0, 0.2]);
        let k = 0.3;
        let kss = StateSpace::static_gain(Mat::from_fn(1, 1, |_, _| k), g.sample_time).unwrap();
        for omega in [0.7, 3.0, 12.0] {
            let z = g.frequency_point(omega);
            let at = |s: &StateSpace| s.eval(z).unwrap()[(0, 0)];
            let (gz, y, u) = (at(&g), at(&wy), at(&wu));
            let s = 1.0 / (1.0 - gz * k);
            let cases = [
                (
                    weighted(&g, &wy, &wu).unwrap(),
                    [y * s * gz, u * k * s * gz],
                ),
                (sensitivity(&g, &wy, &wu).unwrap(), [y * s, u * k * s]),
            ];
            for (plant, expected) in cases {
                let t = plant.close_loop(&kss).unwrap().eval(z).unwrap();
                for (i, e) in expected.iter().enumerate() {
                    let err = (t[(i, 0)] - e).norm();
                    assert!(
                        err <= 1e-10 * e.norm().max(1.0),
                        "ω = {omega}, z_{i}: {err:e}"
                    );
                }
            }
        }
    }
}
