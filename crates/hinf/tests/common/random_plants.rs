//! The seeded random generalized-plant suite of issue 12: discrete plants of four classes
//! (stable, lightly damped, open-loop unstable, ZOH-sampled flexible structures), n = 2…25,
//! half of them singular (D12 = 0 and/or D21 = 0, both zero, and D11 ≠ 0 in the deficient
//! rows or columns, where the exact shift does not apply).
//!
//! Kept as code (included by path from tests, the `random_suite` example and the benches) so
//! the tests, the full-suite run and `benches/random_suite_slycot.py` (which reads the plants
//! the example writes) see the same plants. Deterministic: ChaCha8 with a fixed seed and
//! only `+ − × ÷`, `sqrt`, `exp`, `sin`, `cos` and lti's `c2d` on the draws.
#![allow(dead_code)]

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use lti::{c2d, Discretization, SampleTime, StateSpace};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seed of the committed suite (the golden references in
/// `tests/data/random_suite_reference.json` are for these plants).
pub const SUITE_SEED: u64 = 12;
/// Plants in the suite.
pub const SUITE_SIZE: usize = 80;

/// Open-loop dynamics class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Eigenvalues of modulus 0.2 … 0.9.
    Stable,
    /// Modal pairs with ζ = 0.002 … 0.02 (modulus up to 0.9999).
    LightlyDamped,
    /// One real pole or a pair of modulus 1.02 … 1.3, the rest stable.
    Unstable,
    /// A continuous modal beam-like model (ω_k ∝ (k − ½)², ζ = 0.01), ZOH-sampled.
    Flexible,
}

/// Feedthrough structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Structure {
    /// D12 full column rank, D21 full row rank.
    Regular,
    /// D12 = 0 with D11's rows zero (the exact shift applies).
    D12Zero,
    /// D21 = 0 with D11's columns zero (the exact shift applies).
    D21Zero,
    /// D12 = 0, D21 = 0, D11 = 0.
    BothZero,
    /// D12 = 0 and D11 ≠ 0 (every row of z deficient and not strictly proper).
    D12ZeroD11,
    /// D21 = 0 and D11 ≠ 0.
    D21ZeroD11,
}

/// One plant of the suite.
#[derive(Debug, Clone)]
pub struct SuitePlant {
    pub index: usize,
    pub class: Class,
    pub structure: Structure,
    pub sys: StateSpace,
    pub nmeas: usize,
    pub ncon: usize,
}

impl SuitePlant {
    /// `"#07 lightly-damped D12=0 n=12 (nmeas 2, ncon 1)"`.
    pub fn label(&self) -> String {
        format!(
            "#{:02} {:?} {:?} n={} (nmeas {}, ncon {})",
            self.index,
            self.class,
            self.structure,
            self.sys.nstates(),
            self.nmeas,
            self.ncon
        )
    }

    /// Sum of all entries of `A, B, C, D` — a fingerprint to detect a changed generator
    /// against the golden file.
    pub fn fingerprint(&self) -> f64 {
        let s = &self.sys;
        [&s.a, &s.b, &s.c, &s.d]
            .iter()
            .map(|m| {
                (0..m.nrows())
                    .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).sum::<f64>())
                    .sum::<f64>()
            })
            .sum()
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller (one of the pair): deterministic from two uniforms in (0, 1]
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn randn(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    let mut m = Mat::zeros(r, c);
    for j in 0..c {
        for i in 0..r {
            m[(i, j)] = normal(rng);
        }
    }
    m
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Real block-diagonal `A` with the given pairs `(r, θ)` (eigenvalues `r e^{±jθ}`) and real
/// eigenvalues, in a random well-conditioned basis `T = I + 0.3 N/√n`.
fn modal_a(rng: &mut ChaCha8Rng, pairs: &[(f64, f64)], reals: &[f64]) -> Mat<f64> {
    let n = 2 * pairs.len() + reals.len();
    let mut a = Mat::<f64>::zeros(n, n);
    for (k, &(r, th)) in pairs.iter().enumerate() {
        let i = 2 * k;
        a[(i, i)] = r * th.cos();
        a[(i, i + 1)] = r * th.sin();
        a[(i + 1, i)] = -r * th.sin();
        a[(i + 1, i + 1)] = r * th.cos();
    }
    for (k, &l) in reals.iter().enumerate() {
        let i = 2 * pairs.len() + k;
        a[(i, i)] = l;
    }
    let mut t = randn(rng, n, n);
    for j in 0..n {
        for i in 0..n {
            t[(i, j)] *= 0.3 / (n as f64).sqrt();
        }
        t[(j, j)] += 1.0;
    }
    match t.partial_piv_lu().inverse() {
        ti if ti.is_all_finite() => &ti * &a * &t,
        _ => a,
    }
}

/// `A` (and, for the flexible class, `B` and `C` of the continuous model sampled with it).
fn dynamics(rng: &mut ChaCha8Rng, class: Class, n: usize, dt: f64) -> Mat<f64> {
    let npairs = n / 2;
    let nreal = n % 2;
    match class {
        Class::Stable => {
            let pairs: Vec<(f64, f64)> = (0..npairs)
                .map(|_| (uniform(rng, 0.2, 0.9), uniform(rng, 0.05, 3.0)))
                .collect();
            let reals: Vec<f64> = (0..nreal).map(|_| uniform(rng, -0.9, 0.9)).collect();
            modal_a(rng, &pairs, &reals)
        }
        Class::LightlyDamped | Class::Unstable => {
            let mut pairs: Vec<(f64, f64)> = (0..npairs)
                .map(|_| {
                    let w = uniform(rng, 5.0, 250.0);
                    let zeta = uniform(rng, 0.002, 0.02);
                    ((-zeta * w * dt).exp(), w * (1.0 - zeta * zeta).sqrt() * dt)
                })
                .collect();
            let mut reals: Vec<f64> = (0..nreal).map(|_| uniform(rng, 0.3, 0.95)).collect();
            if class == Class::Unstable {
                // a real unstable pole when there is one, else the first pair
                match reals.first_mut() {
                    Some(l) => *l = uniform(rng, 1.02, 1.3),
                    None => pairs[0].0 = uniform(rng, 1.02, 1.3),
                }
            }
            modal_a(rng, &pairs, &reals)
        }
        Class::Flexible => unreachable!("flexible plants are built by `flexible`"),
    }
}

/// Continuous modal structure `q̈ + 2ζω q̇ + ω² q = φ(x_a) u`, ω_k = ω₁(k − ½)²·π²/4-like,
/// ζ = 0.01, `n/2` modes (one actuator lag state when `n` is odd), `m` inputs and `p`
/// outputs at random points, ZOH-sampled at `dt`: `(A, B, C)` discrete.
fn flexible(
    rng: &mut ChaCha8Rng,
    n: usize,
    m: usize,
    p: usize,
    dt: f64,
) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let modes = n / 2;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, m);
    let mut c = Mat::<f64>::zeros(p, n);
    let w1 = uniform(rng, 5.0, 20.0);
    let xa: Vec<f64> = (0..m).map(|_| uniform(rng, 0.2, 1.0)).collect();
    let xs: Vec<f64> = (0..p).map(|_| uniform(rng, 0.2, 1.0)).collect();
    for k in 0..modes {
        let beta = (k as f64 + 0.5) * std::f64::consts::PI;
        let w = w1 * beta * beta / 2.47;
        let zeta = 0.01;
        let i = 2 * k;
        a[(i, i + 1)] = 1.0;
        a[(i + 1, i)] = -w * w;
        a[(i + 1, i + 1)] = -2.0 * zeta * w;
        for (j, &x) in xa.iter().enumerate() {
            b[(i + 1, j)] = (beta * x).sin() * w1;
        }
        for (j, &x) in xs.iter().enumerate() {
            c[(j, i)] = (beta * x).sin() * w1;
        }
    }
    if n % 2 == 1 {
        // actuator lag 1/(τ s + 1) on the first input, feeding the first mode
        let i = n - 1;
        a[(i, i)] = -50.0;
        for r in 0..m {
            b[(i, r)] = 0.0;
        }
        b[(i, 0)] = 50.0;
        a[(1, i)] = 1.0;
    }
    let sys = StateSpace::new(a, b, c, Mat::zeros(p, m), SampleTime::Continuous)
        .expect("finite modal model");
    let d = c2d(&sys, dt, Discretization::Zoh).expect("ZOH of a finite model");
    (d.a, d.b, d.c)
}

/// Plant `index` of the suite drawn from `seed` (each plant has its own stream, so a subset
/// is the same plants as in the full suite).
pub fn suite_plant(index: usize, seed: u64) -> SuitePlant {
    let mut rng =
        ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(index as u64));
    let class = [
        Class::Stable,
        Class::LightlyDamped,
        Class::Unstable,
        Class::Flexible,
    ][index % 4];
    let structure = if (index / 4) % 2 == 0 {
        Structure::Regular
    } else {
        [
            Structure::D12Zero,
            Structure::D21Zero,
            Structure::BothZero,
            Structure::D12ZeroD11,
            Structure::D21ZeroD11,
        ][(index / 8) % 5]
    };
    let n = 2 + (index * 11 + index / 4) % 24;
    let ncon = 1 + (index / 2) % 2;
    let nmeas = 1 + (index / 3) % 2;
    let nz = ncon + 1 + index % 2;
    let nw = nmeas + 1 + (index / 5) % 2;
    let dt = 0.01;
    let (a, b, c) = if class == Class::Flexible {
        // one continuous model for all inputs and outputs
        let (a, b, c) = flexible(&mut rng, n, nw + ncon, nz + nmeas, 0.005);
        (a, b, c)
    } else {
        let a = dynamics(&mut rng, class, n, dt);
        (
            a,
            randn(&mut rng, n, nw + ncon),
            randn(&mut rng, nz + nmeas, n),
        )
    };
    let mut d11 = randn(&mut rng, nz, nw);
    let mut d12 = randn(&mut rng, nz, ncon);
    let mut d21 = randn(&mut rng, nmeas, nw);
    for v in [&mut d11] {
        for j in 0..v.ncols() {
            for i in 0..v.nrows() {
                v[(i, j)] *= 0.2;
            }
        }
    }
    let zero = |m: &mut Mat<f64>| {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                m[(i, j)] = 0.0;
            }
        }
    };
    match structure {
        Structure::Regular => {}
        Structure::D12Zero => {
            zero(&mut d12);
            zero(&mut d11);
        }
        Structure::D21Zero => {
            zero(&mut d21);
            zero(&mut d11);
        }
        Structure::BothZero => {
            zero(&mut d12);
            zero(&mut d21);
            zero(&mut d11);
        }
        Structure::D12ZeroD11 => zero(&mut d12),
        Structure::D21ZeroD11 => zero(&mut d21),
    }
    // D22 ≠ 0 on a few regular plants (the loop transformation of the central controller)
    let d22 = if structure == Structure::Regular && index % 3 == 0 {
        let mut m = randn(&mut rng, nmeas, ncon);
        for j in 0..ncon {
            for i in 0..nmeas {
                m[(i, j)] *= 0.1;
            }
        }
        m
    } else {
        Mat::zeros(nmeas, ncon)
    };
    let d = Mat::from_fn(nz + nmeas, nw + ncon, |i, j| match (i < nz, j < nw) {
        (true, true) => d11[(i, j)],
        (true, false) => d12[(i, j - nw)],
        (false, true) => d21[(i - nz, j)],
        (false, false) => d22[(i - nz, j - nw)],
    });
    let sample = if class == Class::Flexible { 0.005 } else { dt };
    let sys = StateSpace::new(a, b, c, d, SampleTime::Discrete(sample)).expect("finite plant");
    SuitePlant {
        index,
        class,
        structure,
        sys,
        nmeas,
        ncon,
    }
}

/// The whole committed suite.
pub fn suite() -> Vec<SuitePlant> {
    (0..SUITE_SIZE)
        .map(|i| suite_plant(i, SUITE_SEED))
        .collect()
}
