//! Generalized-α on the undamped single-DOF oscillator ü + ω²u = 0 (Chung & Hulbert 1993).

use beam_fem::{
    AlphaIntegrator, FemError, GeneralizedAlpha, ResidualScale, SecondOrderSystem,
    TangentCoefficients,
};
use faer::Mat;

/// m ü + c u̇ + k u = f, the analytic test model.
struct Oscillator {
    m: f64,
    c: f64,
    k: f64,
    f: f64,
    tangent: f64,
}

impl Oscillator {
    fn undamped(omega: f64) -> Self {
        Self {
            m: 1.0,
            c: 0.0,
            k: omega * omega,
            f: 0.0,
            tangent: 0.0,
        }
    }
}

impl SecondOrderSystem for Oscillator {
    fn ndof(&self) -> usize {
        1
    }
    fn residual(
        &mut self,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        r: &mut [f64],
    ) -> Result<ResidualScale, FemError> {
        let (ma, cv, ku) = (self.m * a[0], self.c * v[0], self.k * u[0]);
        r[0] = ma + cv + ku - self.f;
        let force = ma.abs().max(cv.abs()).max(ku.abs()).max(self.f.abs());
        Ok(ResidualScale {
            force,
            roundoff: force,
        })
    }
    fn factor_tangent(&mut self, c: TangentCoefficients) -> Result<(), FemError> {
        self.tangent = c.mass * self.m + c.damping * self.c + c.stiffness * self.k;
        Ok(())
    }
    fn solve_tangent(&mut self, rhs: &mut [f64]) {
        rhs[0] /= self.tangent;
    }
    fn solve_mass(&mut self, rhs: &mut [f64]) {
        rhs[0] /= self.m;
    }
}

fn error_after_one_period(rho_inf: f64, steps: usize) -> f64 {
    let mut osc = Oscillator::undamped(1.0);
    let period = 2.0 * std::f64::consts::PI;
    let dt = period / steps as f64;
    let mut int = AlphaIntegrator::new(GeneralizedAlpha::new(rho_inf).unwrap(), 1e-12, 5, 1);
    int.set_state(&mut osc, &[1.0], &[0.0]).unwrap();
    for k in 0..steps {
        int.step(&mut osc, dt, k as f64 * dt).unwrap();
    }
    // Exact: u(t) = cos t, so u(T) = 1 and u̇(T) = 0.
    (int.displacement()[0] - 1.0).hypot(int.velocity()[0])
}

// Reference: the exact solution cos t; Chung & Hulbert (1993) prove second-order accuracy for
// every ρ∞ ∈ [0, 1]. Halving Δt must divide the error by 4 (observed order 2 ± 0.05 from 80
// steps per period on; at 40 the ρ∞ = 0 order is still 1.92, pre-asymptotic).
#[test]
fn second_order_accurate() {
    for rho in [0.0, 0.5, 0.9, 1.0] {
        let errs: Vec<f64> = [80, 160, 320, 640]
            .iter()
            .map(|&n| error_after_one_period(rho, n))
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 2.0).abs() < 0.05, "ρ∞ = {rho}: errors {errs:?}");
        }
    }
}

/// Spectral radius of the amplification matrix of (u, v, a) over one step at ωΔt.
fn spectral_radius(rho_inf: f64, omega_dt: f64) -> f64 {
    let mut osc = Oscillator::undamped(omega_dt);
    // The problem is linear, so the first Newton correction is exact up to round-off; the
    // residual's round-off floor grows like ε(ωΔt)² (u_{n+1} ≪ u_n is formed by cancellation,
    // then multiplied by k), 3e-9 at ωΔt = 1e4, hence the loose tolerance here.
    let mut int = AlphaIntegrator::new(GeneralizedAlpha::new(rho_inf).unwrap(), 1e-6, 5, 1);
    let mut amp = Mat::<f64>::zeros(3, 3);
    for j in 0..3 {
        let e: Vec<f64> = (0..3).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
        int.set_raw_state(&[e[0]], &[e[1]], &[e[2]]);
        int.step(&mut osc, 1.0, 0.0).unwrap();
        assert_eq!(int.newton_residuals().len(), 2, "one exact correction");
        amp[(0, j)] = int.displacement()[0];
        amp[(1, j)] = int.velocity()[0];
        amp[(2, j)] = int.acceleration()[0];
    }
    amp.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

// Reference: Chung & Hulbert (1993), eq. (25)–(27): the parameters are chosen so that all three
// roots of the amplification matrix have modulus ρ∞ as ωΔt → ∞ (the high-frequency
// dissipation), and the method is non-dissipative-to-O(Δt³) at small ωΔt (radius → 1).
#[test]
fn spectral_radius_at_infinity_is_rho_inf() {
    for rho in [0.0, 0.3, 0.6, 0.9, 1.0] {
        let wdt = 1e4;
        let r = spectral_radius(rho, wdt);
        // At infinity the three roots coincide at −ρ∞ (a defective triple root for ρ∞ = 0), so
        // the O((ωΔt)⁻²) perturbation of the matrix moves them by O((ωΔt)^{−2/3}) ≈ 2e-3.
        let tol = 3.0 * wdt.powf(-2.0 / 3.0);
        println!("ρ∞ = {rho}: radius {r}");
        assert!((r - rho).abs() < tol, "ρ∞ = {rho}: radius {r}");
        let low = spectral_radius(rho, 1e-3);
        assert!(
            (low - 1.0).abs() < 1e-6,
            "ρ∞ = {rho}: radius {low} at small ωΔt"
        );
    }
}

// Reference: the parameter definitions of Chung & Hulbert (1993); ρ∞ = 1 is the trapezoidal
// rule (α_m = α_f = ½, β = ¼, γ = ½), ρ∞ = 0 is asymptotic annihilation (α_m = −1, α_f = 0).
#[test]
fn parameters() {
    let p = GeneralizedAlpha::new(1.0).unwrap();
    assert_eq!(
        (p.alpha_m, p.alpha_f, p.beta, p.gamma),
        (0.5, 0.5, 0.25, 0.5)
    );
    let p = GeneralizedAlpha::new(0.0).unwrap();
    assert_eq!(
        (p.alpha_m, p.alpha_f, p.beta, p.gamma),
        (-1.0, 0.0, 1.0, 1.5)
    );
    assert!(GeneralizedAlpha::new(1.5).is_err() && GeneralizedAlpha::new(f64::NAN).is_err());
}

// Reference: a linear problem is solved by one Newton correction (the tangent is exact).
#[test]
fn linear_problem_one_newton_correction() {
    let mut osc = Oscillator::undamped(3.0);
    osc.c = 0.4;
    osc.f = 2.0;
    let mut int = AlphaIntegrator::new(GeneralizedAlpha::new(0.9).unwrap(), 1e-12, 5, 1);
    int.set_state(&mut osc, &[0.0], &[0.0]).unwrap();
    for k in 0..50 {
        int.step(&mut osc, 0.01, k as f64 * 0.01).unwrap();
        assert!(int.newton_residuals().len() <= 2);
    }
    assert_eq!(int.newton_iterations(), 50);
}

// Reference: a Newton iteration that cannot converge must be an error, not a panic or NaN.
#[test]
fn divergence_is_an_error() {
    let mut osc = Oscillator::undamped(1.0);
    osc.f = 1.0;
    // Zero allowed corrections: the predictor residual is not below tolerance.
    let mut int = AlphaIntegrator::new(GeneralizedAlpha::new(0.9).unwrap(), 1e-12, 0, 1);
    int.set_state(&mut osc, &[0.0], &[0.0]).unwrap();
    osc.f = 5.0;
    match int.step(&mut osc, 0.1, 0.0) {
        Err(FemError::NewtonDiverged { iterations: 0, .. }) => {}
        other => panic!("{other:?}"),
    }
    assert_eq!(int.displacement(), &[0.0]);
}

/// ü + u + u³ = 0 (Duffing), which keeps its factorized tangent between steps.
struct Duffing {
    u: f64,
    tangent: Option<(TangentCoefficients, f64)>,
}

impl SecondOrderSystem for Duffing {
    fn ndof(&self) -> usize {
        1
    }
    fn residual(
        &mut self,
        u: &[f64],
        _v: &[f64],
        a: &[f64],
        r: &mut [f64],
    ) -> Result<ResidualScale, FemError> {
        self.u = u[0];
        let (ma, ku) = (a[0], u[0] + u[0].powi(3));
        r[0] = ma + ku;
        let force = ma.abs().max(ku.abs());
        Ok(ResidualScale {
            force,
            roundoff: force,
        })
    }
    fn factor_tangent(&mut self, c: TangentCoefficients) -> Result<(), FemError> {
        let t = c.mass + c.stiffness * (1.0 + 3.0 * self.u * self.u);
        self.tangent = Some((c, t));
        Ok(())
    }
    fn solve_tangent(&mut self, rhs: &mut [f64]) {
        rhs[0] /= self.tangent.expect("factorized").1;
    }
    fn solve_mass(&mut self, rhs: &mut [f64]) {
        let _ = rhs;
    }
    fn holds_tangent(&self, c: TangentCoefficients) -> bool {
        self.tangent.is_some_and(|(t, _)| t == c)
    }
}

/// The Duffing trajectory from u = 1 (100 steps of 0.05) with full or modified Newton, the
/// held tangent multiplied by `spoil` after every step: final (u, v), corrections,
/// factorizations.
fn duffing(modified: bool, spoil: f64) -> ([f64; 2], usize, usize) {
    let mut sys = Duffing {
        u: 0.0,
        tangent: None,
    };
    let mut int = AlphaIntegrator::new(GeneralizedAlpha::new(0.9).unwrap(), 1e-12, 20, 1)
        .with_modified_newton(modified);
    int.set_state(&mut sys, &[1.0], &[0.0]).unwrap();
    for k in 0..100 {
        int.step(&mut sys, 0.05, k as f64 * 0.05).unwrap();
        if let Some((c, t)) = sys.tangent {
            sys.tangent = Some((c, spoil * t));
        }
    }
    let state = [int.displacement()[0], int.velocity()[0]];
    (state, int.newton_iterations(), int.tangent_factorizations())
}

// Reference: full Newton on the same problem (independent of the reuse logic). Modified
// Newton must reach the same converged steps (tolerance 1e-12 on a force scale ~1, so the
// states agree to ~1e-11 after 100 steps of this regular oscillation) with fewer
// factorizations. With the held tangent made 10× too stiff after every step (corrections
// 10× too short, contraction 0.9), the first correction of each step must trigger a fresh
// factorization and the run land on the same trajectory.
#[test]
fn modified_newton_reuses_the_tangent_and_refreshes_a_bad_one() {
    let (full, full_corrections, full_factorizations) = duffing(false, 1.0);
    assert_eq!(full_corrections, full_factorizations);
    let (modified, corrections, factorizations) = duffing(true, 1.0);
    assert!(
        factorizations < corrections,
        "{factorizations} of {corrections}"
    );
    let d = (modified[0] - full[0]).hypot(modified[1] - full[1]);
    assert!(d < 1e-10, "modified {modified:?} full {full:?}");
    let (spoiled, corrections, factorizations) = duffing(true, 10.0);
    let d = (spoiled[0] - full[0]).hypot(spoiled[1] - full[1]);
    assert!(d < 1e-10, "spoiled modified {spoiled:?} full {full:?}");
    assert!(
        factorizations >= 100,
        "{factorizations} factorizations, {corrections} corrections"
    );
}
