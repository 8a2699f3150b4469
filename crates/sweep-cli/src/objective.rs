//! The design objectives of paper §III.B on one generalized plant: the H∞ level alone
//! (`hinf`), the H2 cost alone (`h2`), and the paper's own problem, the H∞-constrained LQG
//! (`h2-hinf`):
//! $$ \min_K \|T_{z_2 w_2}\|_2^2 \quad\text{subject to}\quad \|T_{z_\infty w_\infty}\|_\infty \le \gamma_\infty ,$$
//! with `γ∞` given absolutely or as `(1 + δ) γ_opt` (the paper relaxes the H∞ constraint
//! "until it is satisfied"; `δ` says by how much).
//!
//! The scenario pipeline ([`crate::synthesis`]), the `aeroctl h2syn`/`hinfsyn --objective`
//! commands and the Python `h2syn`/`h2hinfsyn` all call [`h2hinfsyn`] and
//! [`closed_loop_norms`], so the three give the same numbers.
//!
//! The mixed design is `hinf::lmi::h2hinf_lmi` (Scherer–Gahinet–Chilali's common-Lyapunov
//! LMIs, an upper bound of the true mixed optimum) beside the central H∞ controller at the
//! same bound, which also meets the constraint: the one with the smaller verified H2 cost is
//! returned, so a mixed design never costs more in H2 than the central controller at its
//! bound (the LMI relaxation alone can).

use hinf::{HinfError, HinfsynOptions};
use lti::StateSpace;
use serde::{Deserialize, Serialize};

/// `synthesis.objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Minimize ‖T_zw‖∞ (the paper's practice: MATLAB's hinfsyn; default).
    #[default]
    Hinf,
    /// Minimize ‖T_zw‖₂ (`hinf::h2syn`: LQG, two Riccati equations).
    H2,
    /// Minimize ‖T_{z₂w₂}‖₂ subject to ‖T_{z∞w∞}‖∞ ≤ γ∞ (paper §III.B; feature `sdp`).
    H2Hinf,
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Objective::Hinf => "hinf",
            Objective::H2 => "h2",
            Objective::H2Hinf => "h2-hinf",
        })
    }
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "hinf" => Ok(Objective::Hinf),
            "h2" => Ok(Objective::H2),
            "h2-hinf" => Ok(Objective::H2Hinf),
            _ => Err(format!(
                "{s:?} is not allowed: expected hinf, h2 or h2-hinf"
            )),
        }
    }
}

/// The H∞ and H2 channels of a closed loop `T_zw`: row indices into `z`, column indices
/// into `w`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channels {
    pub hinf_z: Vec<usize>,
    pub hinf_w: Vec<usize>,
    pub h2_z: Vec<usize>,
    pub h2_w: Vec<usize>,
}

impl Channels {
    /// Both norms on the whole `w → z` map (the paper's: both on the weighted output).
    pub fn full(nz: usize, nw: usize) -> Self {
        Self {
            hinf_z: (0..nz).collect(),
            hinf_w: (0..nw).collect(),
            h2_z: (0..nz).collect(),
            h2_w: (0..nw).collect(),
        }
    }

    fn check(&self, nz: usize, nw: usize) -> Result<(), HinfError> {
        let bad = |what: &str, v: &[usize], n: usize| {
            (v.is_empty() || v.iter().any(|&i| i >= n)).then(|| {
                HinfError::invalid_option(
                    what,
                    format!("{v:?}"),
                    &format!("non-empty indices < {n}"),
                )
            })
        };
        let checks = [
            bad("hinf_z", &self.hinf_z, nz),
            bad("hinf_w", &self.hinf_w, nw),
            bad("h2_z", &self.h2_z, nz),
            bad("h2_w", &self.h2_w, nw),
        ];
        checks.into_iter().flatten().next().map_or(Ok(()), Err)
    }
}

/// The verified norms of a closed loop: ‖T_{z₂w₂}‖₂ and ‖T_{z∞w∞}‖∞, both recomputed from
/// the closed loop (`lti::h2_norm`, `lti::hinf_norm` at relative accuracy 1e-9); `+∞` when the
/// loop is unstable (or, continuous, a nonzero feedthrough on the H2 channel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosedLoopNorms {
    pub h2_norm: f64,
    pub hinf_norm: f64,
}

/// `T_{zs ws}` of `cl`.
pub fn sub_channel(cl: &StateSpace, zs: &[usize], ws: &[usize]) -> Result<StateSpace, HinfError> {
    let b = lti::Mat::from_fn(cl.nstates(), ws.len(), |i, j| cl.b[(i, ws[j])]);
    let c = lti::Mat::from_fn(zs.len(), cl.nstates(), |i, j| cl.c[(zs[i], j)]);
    let d = lti::Mat::from_fn(zs.len(), ws.len(), |i, j| cl.d[(zs[i], ws[j])]);
    Ok(StateSpace::new(cl.a.clone(), b, c, d, cl.sample_time)?)
}

/// [`ClosedLoopNorms`] of the closed loop `cl` on `channels`.
pub fn closed_loop_norms(
    cl: &StateSpace,
    channels: &Channels,
) -> Result<ClosedLoopNorms, HinfError> {
    channels.check(cl.noutputs(), cl.ninputs())?;
    if !cl.is_stable()? {
        return Ok(ClosedLoopNorms {
            h2_norm: f64::INFINITY,
            hinf_norm: f64::INFINITY,
        });
    }
    let h2 = sub_channel(cl, &channels.h2_z, &channels.h2_w)?;
    let hi = sub_channel(cl, &channels.hinf_z, &channels.hinf_w)?;
    Ok(ClosedLoopNorms {
        h2_norm: lti::h2_norm(&h2)?,
        hinf_norm: lti::hinf_norm(&hi, 1e-9)?.value,
    })
}

/// The H∞ level of a mixed design: absolute, or `(1 + δ) γ_opt` of the H∞ channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HinfBound {
    Absolute(f64),
    Relaxation(f64),
}

impl HinfBound {
    /// `name` is the option's user-facing name (`synthesis.hinf_bound`, `--gamma`, `gamma`).
    fn validate(&self, name: &str) -> Result<(), HinfError> {
        match *self {
            HinfBound::Absolute(g) if !(g.is_finite() && g > 0.0) => {
                Err(HinfError::invalid_option(name, g, "a finite number > 0"))
            }
            HinfBound::Relaxation(d) if !(d.is_finite() && d >= 0.0) => {
                Err(HinfError::invalid_option(name, d, "a finite number >= 0"))
            }
            _ => Ok(()),
        }
    }
}

/// Which controller a mixed design returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MixedSource {
    /// The mixed H2/H∞ LMI's controller.
    Lmi,
    /// The central H∞ controller at the bound (the LMI failed or cost more in H2).
    Central,
    /// The central H∞ controller built at a level `central_level` above the bound whose
    /// closed loop still meets it.
    CentralAbove,
    /// The H2-optimal controller: its closed loop meets the bound, so it solves the mixed
    /// problem exactly.
    H2Optimal,
}

/// The mixed LMI runs only while Clarabel's KKT system stays small: its three PSD blocks
/// (of orders `2n + n_w + n_z`-ish, `n` the plant's states) enter it dense, as `d(d+1)/2`
/// rows each, and the sparse LDL factor of a dense system of `D` rows costs `~D³/3` per
/// interior-point iteration. Measured on the 18-state harmonic plant (`D ≈ 2300`): minutes
/// per solve on this machine; `D ≤ 1000` keeps a solve to seconds.
pub const MIXED_LMI_MAX_KKT_ROWS: usize = 1000;

/// Rows of the mixed LMI's dense PSD blocks for `p` on `channels` (see
/// [`MIXED_LMI_MAX_KKT_ROWS`]).
pub fn mixed_lmi_kkt_rows(p: &hinf::GeneralizedPlant, channels: &Channels) -> usize {
    let n = p.nstates();
    let tri = |d: usize| d * (d + 1) / 2;
    // closed-loop order 2n (full-order controller); H∞: [2n + w∞ + z∞], H2: [2n + w₂], [z₂ + 2n]
    tri(2 * n + channels.hinf_w.len() + channels.hinf_z.len())
        + tri(2 * n + channels.h2_w.len())
        + tri(2 * n + channels.h2_z.len())
}

/// Largest level above the bound tried for a central controller, relative to the bound
/// (the central family tends to the H2-optimal controller as the level grows).
const CENTRAL_LEVEL_MAX: f64 = 1e3;
/// Bisection steps on the level between the last one that met the bound and the first that
/// did not.
const CENTRAL_LEVEL_BISECTIONS: usize = 8;

/// A mixed H2/H∞ design and the evidence behind it.
#[derive(Debug, Clone, Serialize)]
pub struct MixedDesign {
    #[serde(skip)]
    pub controller: StateSpace,
    #[serde(skip)]
    pub closed_loop: StateSpace,
    /// γ∞ the H∞ channel was held to.
    pub bound: f64,
    /// `(lo, hi]` of γ_opt of the H∞ channel (the pure-H∞ γ search).
    pub gamma_opt_bracket: (f64, f64),
    /// Verified norms of the returned controller's closed loop.
    pub norms: ClosedLoopNorms,
    pub source: MixedSource,
    /// The level γ' ≥ `bound` the returned central controller was built at
    /// ([`MixedSource::CentralAbove`]; `None` for the other sources).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub central_level: Option<f64>,
    /// Verified norms of the H2-optimal controller (it is returned when it meets the bound).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h2_optimal: Option<ClosedLoopNorms>,
    /// Verified norms of the central H∞ controller at the bound (`None` when the bound lies
    /// below the γ the Riccati search verified, so no central controller meets it).
    pub central: Option<ClosedLoopNorms>,
    /// Verified H2 norm of the LMI's controller and its LMI bound `√tr W` (`None`: the LMI
    /// failed, with `lmi_error` saying why).
    pub lmi_h2_norm: Option<f64>,
    pub lmi_h2_bound: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lmi_error: Option<String>,
}

/// The resolved bound, the γ_opt bracket of the H∞ channel and the central H∞ controller at
/// the bound (`None` when the bound is below the γ the search verified).
struct Central {
    gamma: f64,
    bracket: (f64, f64),
    result: Option<hinf::HinfsynResult>,
}

/// [`Central`] of the H∞ channel `plant` at `bound`.
fn central_at(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    bound: HinfBound,
    opts: &HinfsynOptions,
) -> Result<Central, HinfError> {
    let mut o = opts.clone();
    o.design_margin = match bound {
        HinfBound::Relaxation(d) => d,
        HinfBound::Absolute(_) => 0.0,
    };
    let r = hinf::hinfsyn(plant, nmeas, ncon, &o)?;
    let bracket = r.gamma_bracket;
    let HinfBound::Absolute(g) = bound else {
        return Ok(Central {
            gamma: r.gamma,
            bracket,
            result: Some(r),
        });
    };
    if g < bracket.0 {
        return Err(HinfError::GammaRangeInfeasible {
            lo: g,
            hi: g,
            reason: format!(
                "the bound is below gamma_opt in ({}, {}] of the H-infinity channel",
                bracket.0, bracket.1
            ),
        });
    }
    if g < bracket.1 {
        return Ok(Central {
            gamma: g,
            bracket,
            result: None,
        });
    }
    o.design_margin = g / bracket.1 - 1.0;
    let r = hinf::hinfsyn(plant, nmeas, ncon, &o)?;
    Ok(Central {
        gamma: g,
        bracket,
        result: Some(r),
    })
}

/// The mixed H2/H∞ design on the generalized plant `plant` (`nmeas`, `ncon` as in
/// `hinf::hinfsyn`): the H∞ channel held to `bound`, the H2 channel's cost minimized (see
/// the module docs for the two candidates). The γ search runs on the plant restricted to
/// the H∞ channel. `bound_name` names the bound in errors.
pub fn h2hinfsyn(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    bound: HinfBound,
    bound_name: &str,
    channels: &Channels,
    opts: &HinfsynOptions,
) -> Result<MixedDesign, HinfError> {
    bound.validate(bound_name)?;
    if !plant.is_discrete() {
        return Err(HinfError::invalid_option(
            "dt",
            0,
            "a discrete plant (dt > 0): the mixed H2/H-infinity LMI is discrete-only (the bilinear map does not preserve H2 norms)",
        ));
    }
    let p = hinf::GeneralizedPlant::new(plant.clone(), nmeas, ncon)?;
    channels.check(p.nz(), p.nw())?;
    let hinf_plant = hinf_channel_plant(&p, channels)?;
    let Central {
        gamma,
        bracket,
        result: central,
    } = central_at(&hinf_plant, nmeas, ncon, bound, opts).map_err(|e| name_bound(e, bound_name))?;
    let meets = |n: &ClosedLoopNorms| n.hinf_norm <= gamma * (1.0 + 1e-6);
    // The H2-optimal controller of the H2 channel: when its loop meets the bound it solves
    // the mixed problem exactly, and nothing else needs to run.
    let h2_optimal = hinf::h2syn(&h2_channel_plant(&p, channels)?, nmeas, ncon)
        .ok()
        .map(|r| -> Result<_, HinfError> {
            let cl = p.close_loop(&r.controller)?;
            let n = closed_loop_norms(&cl, channels)?;
            Ok((r.controller, cl, n))
        })
        .transpose()?;
    let h2_optimal_norms = h2_optimal.as_ref().map(|c| c.2);
    let central = central
        .map(|r| {
            let cl = p.close_loop(&r.controller)?;
            let n = closed_loop_norms(&cl, channels)?;
            Ok::<_, HinfError>((r.controller, cl, n))
        })
        .transpose()?
        .filter(|(_, _, n)| meets(n));
    let central_norms = central.as_ref().map(|c| c.2);
    let design =
        |controller, closed_loop, norms, source, central_level, lmi: LmiOutcome| MixedDesign {
            controller,
            closed_loop,
            bound: gamma,
            gamma_opt_bracket: bracket,
            norms,
            source,
            central_level,
            h2_optimal: h2_optimal_norms,
            central: central_norms,
            lmi_h2_norm: lmi.h2_norm,
            lmi_h2_bound: lmi.h2_bound,
            lmi_error: lmi.error,
        };
    if let Some((k, cl, n)) = h2_optimal.filter(|c| meets(&c.2)) {
        let lmi = LmiOutcome::not_run("the H2-optimal controller meets the bound");
        return Ok(design(k, cl, n, MixedSource::H2Optimal, None, lmi));
    }
    let above = match &central {
        Some(_) => central_above(
            &p,
            &hinf_plant,
            (nmeas, ncon),
            gamma,
            bracket,
            channels,
            opts,
        ),
        None => None,
    };
    let rows = mixed_lmi_kkt_rows(&p, channels);
    let lmi = if rows <= MIXED_LMI_MAX_KKT_ROWS {
        mixed_lmi(&p, gamma, channels)
    } else {
        Err(HinfError::Lmi {
            status: "not run".into(),
            detail: format!(
                "its KKT system would have {rows} dense rows (at most {MIXED_LMI_MAX_KKT_ROWS} \
                 are solved: the cost grows as the cube)"
            ),
        })
    };
    let lmi_outcome = match &lmi {
        Ok((_, _, n, b)) => LmiOutcome {
            h2_norm: Some(n.h2_norm),
            h2_bound: Some(*b),
            error: None,
        },
        Err(e) => LmiOutcome::not_run(&e.to_string()),
    };
    // the verified candidates that meet the bound, the least H2 cost first (ties: the order
    // below, the LMI first as before)
    let mut candidates: Vec<(
        StateSpace,
        StateSpace,
        ClosedLoopNorms,
        MixedSource,
        Option<f64>,
    )> = Vec::new();
    let lmi_err = lmi.as_ref().err().cloned();
    if let Ok((k, cl, n, _)) = lmi {
        candidates.push((k, cl, n, MixedSource::Lmi, None));
    }
    if let Some((k, cl, n)) = central {
        candidates.push((k, cl, n, MixedSource::Central, None));
    }
    if let Some((level, k, cl, n)) = above {
        candidates.push((k, cl, n, MixedSource::CentralAbove, Some(level)));
    }
    let best = candidates
        .into_iter()
        .reduce(|a, b| if b.2.h2_norm < a.2.h2_norm { b } else { a });
    match best {
        Some((k, cl, n, source, level)) => Ok(design(k, cl, n, source, level, lmi_outcome)),
        None => Err(lmi_err.expect("no central controller, so the LMI was the only candidate")),
    }
}

/// What the mixed LMI gave: its verified H2 norm and LMI bound, or why there is none.
struct LmiOutcome {
    h2_norm: Option<f64>,
    h2_bound: Option<f64>,
    error: Option<String>,
}

impl LmiOutcome {
    fn not_run(why: &str) -> Self {
        Self {
            h2_norm: None,
            h2_bound: None,
            error: Some(why.to_string()),
        }
    }
}

/// The central H∞ controllers above the bound `gamma`: the one built at level `γ' ≥ γ∞` has
/// a closed loop with `‖T‖∞ < γ'`, often well below it, and the family tends to the
/// H2-optimal controller as `γ'` grows (the central controller minimizes an entropy that
/// bounds the H2 cost; Mustafa & Glover 1990). So the largest level whose verified loop still
/// meets the bound trades the slack for H2 cost. The level's excess over the bound doubles
/// from 5 % until a loop fails the bound (or [`CENTRAL_LEVEL_MAX`]), then
/// [`CENTRAL_LEVEL_BISECTIONS`] bisections; the result is the least H2 cost among the loops
/// tried that meet the bound, with its level (`None`: none above the bound did).
fn central_above(
    p: &hinf::GeneralizedPlant,
    hinf_plant: &StateSpace,
    (nmeas, ncon): (usize, usize),
    gamma: f64,
    bracket: (f64, f64),
    channels: &Channels,
    opts: &HinfsynOptions,
) -> Option<(f64, StateSpace, StateSpace, ClosedLoopNorms)> {
    let at = |ratio: f64| -> Option<(f64, StateSpace, StateSpace, ClosedLoopNorms)> {
        let level = gamma * ratio;
        let mut o = opts.clone();
        (o.gamma_min, o.gamma_max) = (Some(bracket.0), Some(bracket.1));
        o.design_margin = level / bracket.1 - 1.0;
        let r = hinf::hinfsyn(hinf_plant, nmeas, ncon, &o).ok()?;
        let cl = p.close_loop(&r.controller).ok()?;
        let n = closed_loop_norms(&cl, channels).ok()?;
        (n.hinf_norm <= gamma * (1.0 + 1e-6) && n.h2_norm.is_finite()).then_some((
            level,
            r.controller,
            cl,
            n,
        ))
    };
    let mut best: Option<(f64, StateSpace, StateSpace, ClosedLoopNorms)> = None;
    let mut keep = |c: (f64, StateSpace, StateSpace, ClosedLoopNorms)| {
        if best.as_ref().is_none_or(|b| c.3.h2_norm < b.3.h2_norm) {
            best = Some(c);
        }
    };
    let (mut lo, mut hi) = (1.0, None);
    let mut excess = 0.05;
    while 1.0 + excess <= CENTRAL_LEVEL_MAX {
        match at(1.0 + excess) {
            Some(c) => {
                keep(c);
                lo = 1.0 + excess;
                excess *= 2.0;
            }
            None => {
                hi = Some(1.0 + excess);
                break;
            }
        }
    }
    if let Some(mut hi) = hi {
        for _ in 0..CENTRAL_LEVEL_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            match at(mid) {
                Some(c) => {
                    keep(c);
                    lo = mid;
                }
                None => hi = mid,
            }
        }
    }
    best
}

/// An infeasible bound reported under the option's name.
fn name_bound(e: HinfError, name: &str) -> HinfError {
    match e {
        HinfError::GammaRangeInfeasible { lo, reason, .. } => HinfError::invalid_option(
            name,
            lo,
            &format!("a bound that admits a controller: {reason}"),
        ),
        other => other,
    }
}

/// The plant with only the `z` rows `zs` and `w` columns `ws` (the measurements and
/// controls kept).
fn channel_plant(
    p: &hinf::GeneralizedPlant,
    zs: &[usize],
    ws: &[usize],
) -> Result<StateSpace, HinfError> {
    let (nz, nw) = (p.nz(), p.nw());
    let zs: Vec<usize> = zs.iter().copied().chain(nz..nz + p.nmeas).collect();
    let ws: Vec<usize> = ws.iter().copied().chain(nw..nw + p.ncon).collect();
    sub_channel(&p.sys, &zs, &ws)
}

/// The plant with only the H∞ channel.
fn hinf_channel_plant(
    p: &hinf::GeneralizedPlant,
    channels: &Channels,
) -> Result<StateSpace, HinfError> {
    channel_plant(p, &channels.hinf_z, &channels.hinf_w)
}

/// The plant with only the H2 channel.
fn h2_channel_plant(
    p: &hinf::GeneralizedPlant,
    channels: &Channels,
) -> Result<StateSpace, HinfError> {
    channel_plant(p, &channels.h2_z, &channels.h2_w)
}

/// The LMI's controller at `gamma`, its closed loop, verified norms and LMI H2 bound.
#[cfg(feature = "sdp")]
fn mixed_lmi(
    p: &hinf::GeneralizedPlant,
    gamma: f64,
    channels: &Channels,
) -> Result<(StateSpace, StateSpace, ClosedLoopNorms, f64), HinfError> {
    let spec = hinf::lmi::MixedSpec {
        gamma_inf: gamma,
        hinf_z: channels.hinf_z.clone(),
        hinf_w: channels.hinf_w.clone(),
        h2_z: channels.h2_z.clone(),
        h2_w: channels.h2_w.clone(),
    };
    let r = hinf::lmi::h2hinf_lmi(p, Some(&spec), &hinf::lmi::LmiOptions::default())?;
    // The rebuilt controller's entries can spread over many decades (`M Nᵀ = I − YX` near
    // singular); a diagonal state similarity leaves its transfer function unchanged and keeps
    // the closed loop's Lyapunov solves from losing digits to that spread.
    let (controller, _) = lti::balance_states(&r.controller);
    let closed_loop = p.close_loop(&controller)?;
    let norms = closed_loop_norms(&closed_loop, channels)?;
    if norms.hinf_norm.is_nan() || norms.hinf_norm > gamma * (1.0 + 1e-6) {
        return Err(HinfError::Lmi {
            status: format!("{:?}", r.accuracy),
            detail: format!(
                "the controller's H-infinity norm {} exceeds {gamma}",
                norms.hinf_norm
            ),
        });
    }
    Ok((controller, closed_loop, norms, r.h2_bound))
}

#[cfg(not(feature = "sdp"))]
fn mixed_lmi(
    _: &hinf::GeneralizedPlant,
    _: f64,
    _: &Channels,
) -> Result<(StateSpace, StateSpace, ClosedLoopNorms, f64), HinfError> {
    Err(HinfError::Lmi {
        status: "not built".into(),
        detail: "the mixed H2/H-infinity LMI needs the `sdp` feature".into(),
    })
}

/// The H2-optimal controller (`hinf::h2syn`) and the verified norms of its closed loop on
/// `channels` (the design minimizes the whole `w → z` map's H2 norm: pass a plant whose `z`
/// is the H2 channel).
pub fn h2syn(
    plant: &StateSpace,
    nmeas: usize,
    ncon: usize,
    channels: &Channels,
) -> Result<(hinf::H2synResult, ClosedLoopNorms), HinfError> {
    let r = hinf::h2syn(plant, nmeas, ncon)?;
    let norms = closed_loop_norms(&r.closed_loop, channels)?;
    Ok((r, norms))
}

/// A fixed-order design by its objective: `hinf::hinfstruct` (`hinf`) or `hinf::h2struct`
/// (`h2`, and `h2-hinf` with the bound; there `(1 + δ)` multiplies the fixed-order H∞
/// design's γ at the same order, the best this order is known to reach, not the full-order
/// γ_opt).
#[derive(Debug, Clone)]
pub enum FixedOrderResult {
    Hinf(Box<hinf::HinfstructResult>),
    H2(Box<hinf::H2structResult>),
}

impl FixedOrderResult {
    pub fn controller(&self) -> &StateSpace {
        match self {
            FixedOrderResult::Hinf(r) => &r.controller,
            FixedOrderResult::H2(r) => &r.controller,
        }
    }

    /// `max_i ‖T_i‖∞`, verified.
    pub fn gamma(&self) -> f64 {
        match self {
            FixedOrderResult::Hinf(r) => r.gamma,
            FixedOrderResult::H2(r) => r.gamma,
        }
    }

    /// Each plant's verified closed loop.
    pub fn plants(&self) -> Vec<hinf::fixed_order::PlantResult> {
        match self {
            FixedOrderResult::Hinf(r) => r.plants.clone(),
            FixedOrderResult::H2(r) => r.plants.iter().map(|p| p.closed_loop).collect(),
        }
    }

    /// The fixed-order H∞ design: the result itself, or the one the H2 search started from.
    pub fn hinf_design(&self) -> &hinf::HinfstructResult {
        match self {
            FixedOrderResult::Hinf(r) => r.as_ref(),
            FixedOrderResult::H2(r) => &r.hinf_design,
        }
    }

    /// The H2 search's evidence (`h2`, `h2-hinf`) for a report.
    pub fn h2_report(&self) -> Option<serde_json::Value> {
        let FixedOrderResult::H2(r) = self else {
            return None;
        };
        Some(serde_json::json!({
            "h2_norm": r.h2_norm,
            "bound": r.bound,
            "plants": r.plants,
            "starts": r.starts,
            "winning_start": r.winning_start.map(|i| r.starts[i].kind.to_string())
                .unwrap_or_else(|| "the fixed-order H-infinity design itself".into()),
            "hinf_design": { "gamma": r.hinf_design.gamma, "h2_norm": r.hinf_design_h2_norm },
            "notes": r.notes,
        }))
    }
}

/// What a design minimizes, with the H∞ bound of `h2-hinf` and the name it goes by in
/// errors (`--gamma`, `synthesis.hinf_bound`, …).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignGoal<'a> {
    pub objective: Objective,
    pub bound: HinfBound,
    pub bound_name: &'a str,
}

impl<'a> DesignGoal<'a> {
    /// The goal of a command's options: `gamma` (absolute, named `names.0`) or `relaxation`
    /// (δ, named `names.1`; default 0.1), only with `h2-hinf`; `Err` says why not.
    pub fn from_options(
        objective: Objective,
        gamma: Option<f64>,
        relaxation: Option<f64>,
        names: (&'a str, &'a str),
    ) -> Result<Self, String> {
        let (bound, bound_name) = match (objective, gamma, relaxation) {
            (Objective::H2Hinf, Some(g), None) => (HinfBound::Absolute(g), names.0),
            (Objective::H2Hinf, Some(_), Some(_)) => {
                return Err(format!("give {} or {}, not both", names.0, names.1))
            }
            (_, None, d) if objective == Objective::H2Hinf || d.is_none() => {
                (HinfBound::Relaxation(d.unwrap_or(0.1)), names.1)
            }
            _ => {
                return Err(format!(
                    "{} and {} are only used by the objective h2-hinf",
                    names.0, names.1
                ))
            }
        };
        Ok(Self {
            objective,
            bound,
            bound_name,
        })
    }
}

/// The fixed-order design of `goal` on `plants`; `given` are extra starting controllers of
/// the H∞ search (`hinf::hinfstruct_from`; the H2 objectives start `hinf::h2struct` from its
/// own fixed-order H∞ design and do not use them).
pub fn fixed_order(
    plants: &[hinf::GeneralizedPlant],
    order: usize,
    goal: &DesignGoal<'_>,
    opts: &hinf::HinfstructOptions,
    given: &[StateSpace],
) -> Result<FixedOrderResult, HinfError> {
    let DesignGoal {
        objective,
        bound,
        bound_name,
    } = *goal;
    let bound = match objective {
        Objective::Hinf => {
            return Ok(FixedOrderResult::Hinf(Box::new(hinf::hinfstruct_from(
                plants, order, given, opts,
            )?)))
        }
        Objective::H2 => None,
        Objective::H2Hinf => {
            bound.validate(bound_name)?;
            Some(match bound {
                HinfBound::Absolute(g) => hinf::FixedOrderBound::Absolute(g),
                HinfBound::Relaxation(d) => hinf::FixedOrderBound::Relaxation(d),
            })
        }
    };
    let r = hinf::h2struct(plants, order, bound, opts).map_err(|e| match e {
        HinfError::InvalidOption {
            name,
            value,
            allowed,
        } if name == "bound" => HinfError::InvalidOption {
            name: bound_name.into(),
            value,
            allowed,
        },
        other => other,
    })?;
    Ok(FixedOrderResult::H2(Box::new(r)))
}
