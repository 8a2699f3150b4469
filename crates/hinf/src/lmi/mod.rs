//! LMI synthesis (feature `sdp`): discrete-time H∞, H2 and mixed H2/H∞ output feedback by
//! the linearizing change of variables (Gahinet & Apkarian 1994; Scherer, Gahinet &
//! Chilali, IEEE TAC 42(7), 1997), solved with Clarabel's PSD cone.
//!
//! With full-order controller variables `X, Y` (symmetric), `Â, B̂, Ĉ, D̂` the closed-loop
//! data after the congruence `Π = [[Y, I], [Mᵀ, 0]]` are affine:
//! $$ \mathbf X = \begin{bmatrix} Y & I \\ I & X \end{bmatrix},\
//!    \mathbf A = \begin{bmatrix} AY + B_2\hat C & A + B_2\hat D C_2 \\ \hat A & XA + \hat B C_2 \end{bmatrix},\
//!    \mathbf B = \begin{bmatrix} B_1 + B_2\hat D D_{21} \\ XB_1 + \hat B D_{21} \end{bmatrix},$$
//! `𝐂 = [C₁Y + D₁₂Ĉ, C₁ + D₁₂D̂C₂]`, `𝐃 = D₁₁ + D₁₂D̂D₂₁`. Discrete H∞ (‖T‖∞² < t, `t`
//! minimized directly): `[[𝐗, 𝐀, 𝐁, 0], [𝐀ᵀ, 𝐗, 0, 𝐂ᵀ], [𝐁ᵀ, 0, I, 𝐃ᵀ], [0, 𝐂, 𝐃, tI]] ≻ 0`.
//! Discrete H2 (‖T‖₂² < tr W): `[[𝐗, 𝐀, 𝐁], [𝐀ᵀ, 𝐗, 0], [𝐁ᵀ, 0, I]] ≻ 0` and
//! `[[W, 𝐂, 𝐃], [𝐂ᵀ, 𝐗, 0], [𝐃ᵀ, 0, I]] ≻ 0`. Mixed: both with one common `𝐗` (the
//! SGC97 common-Lyapunov relaxation). Controller: `MNᵀ = I − YX` with `N = I`,
//! `D_K = D̂`, `C_K = (Ĉ − D_K C₂Y)M⁻ᵀ`, `B_K = B̂ − XB₂D_K`,
//! `A_K = (Â − B_KC₂Y − XB₂C_KMᵀ − X(A + B₂D_KC₂)Y)M⁻ᵀ`, then `D₂₂` by loop transformation.
//!
//! γ_opt alone comes from the projected LMIs in `X, Y` ([`gamma_opt_lmi`], module
//! `projected`), which stay small for large plants. Every H∞ solve is repeated in rescaled
//! coordinates (see [`hinfsyn_lmi`] for why and how).
//!
//! Time domains: H∞ on continuous plants goes through the Cayley map of
//! [`crate::hinfsyn`](mod@crate::hinfsyn) (it preserves H∞ norms and closed-loop stability). The H2 and mixed
//! H2/H∞ LMIs ([`h2hinf_lmi`]) are discrete-only — the bilinear map does not preserve H2
//! norms — and refuse continuous plants with [`HinfError::WrongTimeDomain`](crate::HinfError::WrongTimeDomain); continuous H2
//! is [`crate::h2syn()`]'s two CAREs.
#![allow(non_snake_case)]

mod affine;
pub mod projected;
mod solve;

pub use projected::LmiGamma;
pub use solve::{solve_lmis, LmiAccuracy, LmiOptions, LmiSolution};

mod closed_loop;
mod hinf;
mod mixed;
mod reconstruction;
mod scaling;

pub use hinf::{gamma_opt_lmi, hinfsyn_lmi};
pub use mixed::{h2hinf_lmi, H2LmiResult, MixedSpec};
