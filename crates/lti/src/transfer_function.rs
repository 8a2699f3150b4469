//! Transfer functions: matrices of ratios of real polynomials in s (continuous) or q/z
//! (discrete), coefficients in descending powers.
//!
//! A SISO entry `G(s) = (b₀ sⁿ + … + bₙ)/(a₀ sⁿ + … + aₙ)` is realized in controllable
//! canonical form: with the denominator made monic and `D = b₀/a₀`,
//! $$A = \begin{bmatrix} -a_1 & \cdots & -a_{n-1} & -a_n\\ 1 & & & 0\\ & \ddots & & \vdots\\
//!   & & 1 & 0\end{bmatrix},\ B = e_1,\ C = [c_1 \cdots c_n],\ c_i = b_i - D a_i,$$
//! then reduced to a minimal realization ([`StateSpace::minreal`]), so common factors of
//! numerator and denominator are cancelled. The reverse map uses the determinant identity
//! $$C (sI - A)^{-1} B + D = \frac{\det(sI - A + BC) - \det(sI - A)}{\det(sI - A)} + D$$
//! per input/output pair (after reducing that pair to a minimal realization).

use crate::dense::eigenvalues;
use crate::polynomial as poly;
use crate::state_space::same_time;
use crate::{LtiError, SampleTime, StateSpace};
use faer::Mat;
use num_complex::Complex64 as C64;

/// A (MIMO) transfer function `G[i][j] = num[i][j] / den[i][j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    num: Vec<Vec<Vec<f64>>>,
    den: Vec<Vec<Vec<f64>>>,
    /// Time domain (`s` for continuous, `z`/`q` for discrete).
    pub sample_time: SampleTime,
}

fn check_coeffs(what: String, p: &[f64]) -> Result<(), LtiError> {
    for (k, &c) in p.iter().enumerate() {
        if !c.is_finite() {
            return Err(LtiError::NonFinite {
                what,
                row: 0,
                col: k,
                value: c,
            });
        }
    }
    Ok(())
}

impl TransferFunction {
    /// SISO transfer function `num/den` (descending powers).
    ///
    /// Errors: empty or zero denominator, non-finite coefficients, invalid sample time.
    pub fn siso(num: Vec<f64>, den: Vec<f64>, sample_time: SampleTime) -> Result<Self, LtiError> {
        Self::new(vec![vec![num]], vec![vec![den]], sample_time)
    }

    /// MIMO transfer function from `p × m` grids of numerators and denominators.
    pub fn new(
        num: Vec<Vec<Vec<f64>>>,
        den: Vec<Vec<Vec<f64>>>,
        sample_time: SampleTime,
    ) -> Result<Self, LtiError> {
        if let SampleTime::Discrete(dt) = sample_time {
            SampleTime::from_dt(dt)?;
        }
        let p = num.len();
        let m = num.first().map_or(0, |r| r.len());
        if den.len() != p {
            return Err(LtiError::Dimension {
                what: "transfer-function denominator grid".into(),
                rows: den.len(),
                cols: den.first().map_or(0, |r| r.len()),
                expected: format!("{p}x{m} (the numerator grid)"),
            });
        }
        let mut nn = Vec::with_capacity(p);
        let mut dd = Vec::with_capacity(p);
        for i in 0..p {
            if num[i].len() != m || den[i].len() != m {
                return Err(LtiError::Dimension {
                    what: format!("transfer-function row {i}"),
                    rows: 1,
                    cols: num[i].len().min(den[i].len()),
                    expected: format!("{m} entries in every numerator and denominator row"),
                });
            }
            let mut rn = Vec::with_capacity(m);
            let mut rd = Vec::with_capacity(m);
            for j in 0..m {
                check_coeffs(format!("numerator ({i}, {j})"), &num[i][j])?;
                check_coeffs(format!("denominator ({i}, {j})"), &den[i][j])?;
                if poly::is_zero(&den[i][j]) {
                    return Err(LtiError::ZeroPolynomial {
                        what: format!("denominator ({i}, {j})"),
                    });
                }
                rn.push(poly::trim(&num[i][j]));
                rd.push(poly::trim(&den[i][j]));
            }
            nn.push(rn);
            dd.push(rd);
        }
        Ok(Self {
            num: nn,
            den: dd,
            sample_time,
        })
    }

    pub fn noutputs(&self) -> usize {
        self.num.len()
    }
    pub fn ninputs(&self) -> usize {
        self.num.first().map_or(0, |r| r.len())
    }
    /// Numerator of entry (i, j), descending powers, leading zeros trimmed.
    pub fn num(&self, i: usize, j: usize) -> &[f64] {
        &self.num[i][j]
    }
    /// Denominator of entry (i, j), descending powers, leading zeros trimmed.
    pub fn den(&self, i: usize, j: usize) -> &[f64] {
        &self.den[i][j]
    }
    pub fn is_siso(&self) -> bool {
        self.noutputs() == 1 && self.ninputs() == 1
    }

    /// Every entry proper (numerator degree ≤ denominator degree)?
    pub fn is_proper(&self) -> bool {
        self.check_proper().is_ok()
    }

    fn check_proper(&self) -> Result<(), LtiError> {
        for i in 0..self.noutputs() {
            for j in 0..self.ninputs() {
                let (nd, dd) = (poly::degree(&self.num[i][j]), poly::degree(&self.den[i][j]));
                if !poly::is_zero(&self.num[i][j]) && nd > dd {
                    return Err(LtiError::ImproperTransferFunction {
                        row: i,
                        col: j,
                        num_degree: nd,
                        den_degree: dd,
                    });
                }
            }
        }
        Ok(())
    }

    /// `G(z)` at a complex point (`s` in continuous time, `z` in discrete time).
    ///
    /// Errors: `z` is a root of some denominator.
    pub fn eval(&self, z: C64) -> Result<Mat<C64>, LtiError> {
        let mut out = Mat::<C64>::zeros(self.noutputs(), self.ninputs());
        for i in 0..self.noutputs() {
            for j in 0..self.ninputs() {
                let d = poly::eval(&self.den[i][j], z);
                if d.norm() == 0.0 {
                    return Err(LtiError::Singular {
                        what: format!("denominator ({i}, {j}) at {z}"),
                        rcond: 0.0,
                        why: "the evaluation point is a pole".into(),
                    });
                }
                out[(i, j)] = poly::eval(&self.num[i][j], z) / d;
            }
        }
        Ok(out)
    }

    /// SISO convenience: `G(z)` as a scalar. Errors for MIMO systems.
    pub fn eval_siso(&self, z: C64) -> Result<C64, LtiError> {
        self.require_siso("eval_siso")?;
        Ok(self.eval(z)?[(0, 0)])
    }

    fn require_siso(&self, op: &str) -> Result<(), LtiError> {
        if self.is_siso() {
            Ok(())
        } else {
            Err(LtiError::Unsupported(format!(
                "{op} needs a SISO transfer function, this one is {}x{}",
                self.noutputs(),
                self.ninputs()
            )))
        }
    }

    /// DC gain: `G(0)` in continuous time, `G(1)` in discrete time.
    pub fn dc_gain(&self) -> Result<Mat<f64>, LtiError> {
        let z0 = if self.sample_time.is_discrete() {
            C64::new(1.0, 0.0)
        } else {
            C64::new(0.0, 0.0)
        };
        let g = self.eval(z0)?;
        Ok(Mat::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].re))
    }

    /// Poles: roots of the denominator (SISO), or the poles of the minimal realization (MIMO).
    pub fn poles(&self) -> Result<Vec<C64>, LtiError> {
        if self.is_siso() {
            poly::roots(&self.den[0][0])
        } else {
            self.to_ss()?.poles()
        }
    }

    /// Zeros: roots of the numerator (SISO), or the transmission zeros of the minimal
    /// realization (square MIMO).
    pub fn zeros(&self) -> Result<Vec<C64>, LtiError> {
        if self.is_siso() {
            poly::roots(&self.num[0][0])
        } else {
            self.to_ss()?.zeros()
        }
    }

    /// State-space realization; minimal (controllable canonical form per entry, then
    /// [`StateSpace::minreal`]).
    ///
    /// Errors: an improper entry ([`LtiError::ImproperTransferFunction`]).
    pub fn to_ss(&self) -> Result<StateSpace, LtiError> {
        self.check_proper()?;
        let (p, m) = (self.noutputs(), self.ninputs());
        let mut parts: Vec<(usize, usize, StateSpace)> = Vec::new();
        for i in 0..p {
            for j in 0..m {
                parts.push((
                    i,
                    j,
                    siso_canonical(&self.num[i][j], &self.den[i][j], self.sample_time)?,
                ));
            }
        }
        let n: usize = parts.iter().map(|(_, _, s)| s.nstates()).sum();
        let mut a = Mat::<f64>::zeros(n, n);
        let mut b = Mat::<f64>::zeros(n, m);
        let mut c = Mat::<f64>::zeros(p, n);
        let mut d = Mat::<f64>::zeros(p, m);
        let mut off = 0;
        for (i, j, s) in &parts {
            let k = s.nstates();
            a.as_mut().submatrix_mut(off, off, k, k).copy_from(&s.a);
            b.as_mut().submatrix_mut(off, *j, k, 1).copy_from(&s.b);
            c.as_mut().submatrix_mut(*i, off, 1, k).copy_from(&s.c);
            d[(*i, *j)] = s.d[(0, 0)];
            off += k;
        }
        StateSpace::new(a, b, c, d, self.sample_time)?.minreal(None)
    }

    /// Product `self · other` (series connection `other` first), SISO entries multiplied
    /// as a matrix product of rational functions. Sample times must agree.
    pub fn mul(&self, other: &TransferFunction) -> Result<TransferFunction, LtiError> {
        same_time(self.sample_time, other.sample_time)?;
        let a = self.to_ss()?;
        let b = other.to_ss()?;
        crate::interconnect::series(&b, &a)?.to_tf()
    }
}

/// Controllable canonical form of one proper SISO entry (not reduced).
fn siso_canonical(num: &[f64], den: &[f64], st: SampleTime) -> Result<StateSpace, LtiError> {
    let a0 = den[0];
    let n = poly::degree(den);
    let a: Vec<f64> = den.iter().map(|x| x / a0).collect();
    // pad numerator to n + 1 coefficients
    let mut b = vec![0.0; n + 1];
    for (k, &x) in num.iter().rev().enumerate() {
        b[n - k] = x / a0;
    }
    let d = b[0];
    let mut am = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        am[(0, j)] = -a[j + 1];
    }
    for i in 1..n {
        am[(i, i - 1)] = 1.0;
    }
    let mut bm = Mat::<f64>::zeros(n, 1);
    if n > 0 {
        bm[(0, 0)] = 1.0;
    }
    let cm = Mat::from_fn(1, n, |_, j| b[j + 1] - d * a[j + 1]);
    StateSpace::new(am, bm, cm, faer::mat![[d]], st)
}

/// Characteristic polynomial `det(sI − A)` from the eigenvalues.
fn charpoly(a: &Mat<f64>) -> Result<Vec<f64>, LtiError> {
    Ok(poly::from_roots(&eigenvalues(
        a.as_ref(),
        "characteristic polynomial",
    )?))
}

impl StateSpace {
    /// Transfer function of every input/output pair (each pair reduced to a minimal
    /// realization first, so cancelled modes do not appear).
    pub fn to_tf(&self) -> Result<TransferFunction, LtiError> {
        let (p, m) = (self.noutputs(), self.ninputs());
        let mut num = vec![vec![Vec::new(); m]; p];
        let mut den = vec![vec![Vec::new(); m]; p];
        for i in 0..p {
            for j in 0..m {
                let sub = self.select(&[j], &[i])?.minreal(None)?;
                let d = sub.d[(0, 0)];
                let ca = charpoly(&sub.a)?;
                let bc = &sub.b * &sub.c;
                let cab = charpoly(&(&sub.a - &bc))?;
                // det(sI − A + BC) − det(sI − A): the sⁿ terms cancel exactly (both monic).
                let diff: Vec<f64> = cab.iter().zip(&ca).map(|(x, y)| x - y).collect();
                let mut nu = poly::add(&diff, &ca.iter().map(|x| x * d).collect::<Vec<_>>());
                // Rounding in the cancelled leading terms: 1e-12 relative is ~10⁴ ulps of the
                // coefficient scale, far below any genuine coefficient of a minimal system.
                nu = poly::trim_rel(&nu, 1e-12);
                num[i][j] = nu;
                den[i][j] = ca;
            }
        }
        TransferFunction::new(num, den, self.sample_time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: G(s) = (s + 3)/(s² + 3s + 2) = 2/(s+1) − 1/(s+2) (partial fractions by hand):
    // poles −1, −2, zero −3, G(0) = 1.5.
    #[test]
    fn siso_basics() {
        let g = TransferFunction::siso(vec![1.0, 3.0], vec![1.0, 3.0, 2.0], SampleTime::Continuous)
            .unwrap();
        let mut p: Vec<f64> = g.poles().unwrap().iter().map(|z| z.re).collect();
        p.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!((p[0] + 2.0).abs() < 1e-14 && (p[1] + 1.0).abs() < 1e-14);
        assert!((g.zeros().unwrap()[0].re + 3.0).abs() < 1e-14);
        assert!((g.dc_gain().unwrap()[(0, 0)] - 1.5).abs() < 1e-15);
        let ss = g.to_ss().unwrap();
        assert_eq!(ss.nstates(), 2);
        let back = ss.to_tf().unwrap();
        assert!((back.num(0, 0)[1] - 3.0).abs() < 1e-12);
    }

    // Reference: (s + 1)/((s + 1)(s + 2)) = 1/(s + 2): the common factor cancels in to_ss.
    #[test]
    fn to_ss_is_minimal() {
        let g = TransferFunction::siso(vec![1.0, 1.0], vec![1.0, 3.0, 2.0], SampleTime::Continuous)
            .unwrap();
        let ss = g.to_ss().unwrap();
        assert_eq!(ss.nstates(), 1);
        assert!((ss.a[(0, 0)] + 2.0).abs() < 1e-12);
    }

    // Reference: McMillan degree by hand. [[1, 1], [1, 1]]/(s + 1) has rank one, degree 1;
    // diag(1/(s+1), 1/(s+2)) has degree 2; the round trip returns the entries.
    #[test]
    fn mimo_realization_is_minimal() {
        let st = SampleTime::Continuous;
        let one = || vec![1.0];
        let p1 = || vec![1.0, 1.0];
        let g = TransferFunction::new(
            vec![vec![one(), one()], vec![one(), one()]],
            vec![vec![p1(), p1()], vec![p1(), p1()]],
            st,
        )
        .unwrap();
        assert_eq!(g.to_ss().unwrap().nstates(), 1);
        let h = TransferFunction::new(
            vec![vec![one(), vec![0.0]], vec![vec![0.0], one()]],
            vec![vec![p1(), one()], vec![one(), vec![1.0, 2.0]]],
            st,
        )
        .unwrap();
        let ss = h.to_ss().unwrap();
        assert_eq!(ss.nstates(), 2);
        let back = ss.to_tf().unwrap();
        assert!(
            (back.den(1, 1)[1] - 2.0).abs() < 1e-12 && back.num(0, 1).iter().all(|c| *c == 0.0)
        );
        let s = C64::new(0.3, 0.7);
        let (a, b) = (h.eval(s).unwrap(), back.eval(s).unwrap());
        for i in 0..2 {
            for j in 0..2 {
                assert!((a[(i, j)] - b[(i, j)]).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn bad_input_is_typed() {
        let st = SampleTime::Discrete(0.1);
        assert!(matches!(
            TransferFunction::siso(vec![1.0], vec![0.0, 0.0], st),
            Err(LtiError::ZeroPolynomial { .. })
        ));
        assert!(matches!(
            TransferFunction::siso(vec![1.0, f64::NAN], vec![1.0], st),
            Err(LtiError::NonFinite { .. })
        ));
        let improper = TransferFunction::siso(vec![1.0, 0.0, 0.0], vec![1.0, 1.0], st).unwrap();
        assert!(matches!(
            improper.to_ss(),
            Err(LtiError::ImproperTransferFunction {
                num_degree: 2,
                den_degree: 1,
                ..
            })
        ));
    }
}
