//! A seeded random suite of continuous-time singular plants (issue 25), in the classes of the
//! COMPleib failures: `D₂₁ = 0`; `D₁₂` rank deficient (two controls, one of them absent
//! from `z`) with `D₂₁ = 0`; `D₁₂ = D₂₁ = 0`; and `D₂₁ = 0` with a transmission zero of
//! `(A, B₂, C₁, D₁₂)` at `s = 0` on the imaginary axis. Modal dynamics (ζ = 0.01 … 0.5,
//! ω = 0.1 … 10, a third of the plants with an unstable real pole), mixed by a random
//! similarity; `D₁₁ = 0`, `D₂₂ = 0`. Deterministic: ChaCha8, a fixed seed, `+ − × ÷`,
//! `sqrt`, `sin`, `cos` on the draws.
#![allow(dead_code)]

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use lti::{SampleTime, StateSpace};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const SEED: u64 = 25;
pub const SIZE: usize = 32;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    D21Zero,
    D12Deficient,
    BothZero,
    AxisZero,
}

#[derive(Debug, Clone)]
pub struct RandomPlant {
    pub index: usize,
    pub class: Class,
    pub sys: StateSpace,
    pub nmeas: usize,
    pub ncon: usize,
}

impl RandomPlant {
    pub fn label(&self) -> String {
        format!(
            "#{:02} {:?} n={}",
            self.index,
            self.class,
            self.sys.nstates()
        )
    }
}

fn randn(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller without `ln`: the sum of 12 uniforms (Irwin–Hall), mean 0, variance 1
    (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0
}

fn random_mat(rng: &mut ChaCha8Rng, r: usize, c: usize) -> Mat<f64> {
    let mut m = Mat::zeros(r, c);
    for i in 0..r {
        for j in 0..c {
            m[(i, j)] = randn(rng);
        }
    }
    m
}

/// Modal `A` (pairs and, if `unstable`, one real pole in (0.1, 1)), mixed by `T = I + 0.3 G/√n`.
fn dynamics(rng: &mut ChaCha8Rng, n: usize, unstable: bool) -> Mat<f64> {
    let mut a = Mat::<f64>::zeros(n, n);
    let mut k = 0;
    if unstable || n % 2 == 1 {
        a[(0, 0)] = if unstable {
            0.1 + 0.9 * rng.random::<f64>()
        } else {
            -(0.1 + rng.random::<f64>())
        };
        k = 1;
    }
    while k + 1 < n {
        let w = 0.1 * 100f64.powf(rng.random::<f64>());
        let z = 0.01 + 0.49 * rng.random::<f64>();
        let (re, im) = (-z * w, w * (1.0 - z * z).sqrt());
        a[(k, k)] = re;
        a[(k + 1, k + 1)] = re;
        a[(k, k + 1)] = im;
        a[(k + 1, k)] = -im;
        k += 2;
    }
    if k < n {
        a[(k, k)] = -(0.1 + rng.random::<f64>());
    }
    let g = random_mat(rng, n, n);
    let t = Mat::<f64>::identity(n, n) + &g * (0.3 / (n as f64).sqrt());
    let ti = t.partial_piv_lu().inverse();
    &t * &a * &ti
}

/// Plant `index` of the suite of `seed`.
pub fn plant(index: usize, seed: u64) -> RandomPlant {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1000).wrapping_add(index as u64));
    let class = [
        Class::D21Zero,
        Class::D12Deficient,
        Class::BothZero,
        Class::AxisZero,
    ][index % 4];
    let n = 2 + rng.random_range(0..9usize);
    let nw = 1 + rng.random_range(0..3usize);
    let nz1 = 1 + rng.random_range(0..3usize);
    let ny = 1 + rng.random_range(0..2usize);
    let nu = if class == Class::D12Deficient {
        2
    } else {
        1 + rng.random_range(0..2usize)
    };
    let a = dynamics(&mut rng, n, index % 3 == 0);
    let b1 = random_mat(&mut rng, n, nw);
    let mut b2 = random_mat(&mut rng, n, nu);
    let mut c1 = random_mat(&mut rng, nz1, n);
    let c2 = random_mat(&mut rng, ny, n);
    // z = [C₁x; D₁₂-rows u]: D₁₂ = [0; I] (full), [0; e₁ᵀ] (rank 1 of 2) or nothing (0)
    let (c1z, d12) = match class {
        Class::BothZero => (c1.clone(), Mat::zeros(nz1, nu)),
        Class::D12Deficient => {
            let mut d = Mat::zeros(nz1 + 1, nu);
            d[(nz1, 0)] = 1.0;
            (stack(&c1, &Mat::zeros(1, n)), d)
        }
        _ => {
            if class == Class::AxisZero {
                // a zero of [A B₂; C₁ 0] at s = 0 in the direction (x₀, u₀): the first column
                // of B₂ makes A x₀ + B₂ u₀ = 0 and a rank-one change of C₁ makes C₁ x₀ = 0
                let x0 = random_mat(&mut rng, n, 1);
                let mut u0 = random_mat(&mut rng, nu, 1);
                u0[(0, 0)] = 1.0 + u0[(0, 0)].abs();
                let rest = &a * &x0 + &b2 * &u0 - b2.as_ref().col(0).as_mat() * u0[(0, 0)];
                for i in 0..n {
                    b2[(i, 0)] = -rest[(i, 0)] / u0[(0, 0)];
                }
                let r = &c1 * &x0;
                let s = (x0.transpose() * &x0)[(0, 0)];
                c1 = &c1 - &r * x0.transpose() * (1.0 / s);
            }
            let mut d = Mat::zeros(nz1 + nu, nu);
            for j in 0..nu {
                d[(nz1 + j, j)] = 1.0;
            }
            (stack(&c1, &Mat::zeros(nu, n)), d)
        }
    };
    let nz = c1z.nrows();
    let b = hcat(&b1, &b2);
    let c = stack(&c1z, &c2);
    let mut d = Mat::zeros(nz + ny, nw + nu);
    d.as_mut().submatrix_mut(0, nw, nz, nu).copy_from(&d12);
    // D₂₁ = 0 in every class; D₁₂-deficient keeps D₂₁ = 0 as well
    let sys = StateSpace::new(a, b, c, d, SampleTime::Continuous).unwrap();
    RandomPlant {
        index,
        class,
        sys,
        nmeas: ny,
        ncon: nu,
    }
}

fn stack(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let mut m = Mat::zeros(a.nrows() + b.nrows(), a.ncols());
    m.as_mut()
        .submatrix_mut(0, 0, a.nrows(), a.ncols())
        .copy_from(a);
    m.as_mut()
        .submatrix_mut(a.nrows(), 0, b.nrows(), b.ncols())
        .copy_from(b);
    m
}

fn hcat(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    stack(&a.transpose().to_owned(), &b.transpose().to_owned())
        .transpose()
        .to_owned()
}

pub fn suite() -> Vec<RandomPlant> {
    suite_of(SEED)
}

/// The suite of another seed (the example's `--random --seed S`: plants no test uses).
#[allow(dead_code)]
pub fn suite_of(seed: u64) -> Vec<RandomPlant> {
    (0..SIZE).map(|i| plant(i, seed)).collect()
}
