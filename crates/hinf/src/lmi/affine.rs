//! Affine matrix expressions `F(x) = F₀ + Σ_k x_k F_k` in the decision variables, with the
//! few operations the synthesis LMIs need (constant left/right products, blocks, transpose).
#![allow(non_snake_case)]

use faer::Mat;

/// A `rows × cols` affine expression: a dense constant plus sparse variable terms
/// `(variable, row, col, coefficient)`.
#[derive(Debug, Clone)]
pub struct Aff {
    pub constant: Mat<f64>,
    pub terms: Vec<(usize, usize, usize, f64)>,
}

impl Aff {
    pub fn rows(&self) -> usize {
        self.constant.nrows()
    }
    pub fn cols(&self) -> usize {
        self.constant.ncols()
    }
    /// Constant expression.
    pub fn cst(m: &Mat<f64>) -> Self {
        Self {
            constant: m.clone(),
            terms: Vec::new(),
        }
    }
    pub fn zeros(r: usize, c: usize) -> Self {
        Self::cst(&Mat::zeros(r, c))
    }
    pub fn identity(n: usize) -> Self {
        Self::cst(&Mat::identity(n, n))
    }
    /// `L · self`.
    pub fn lmul(&self, L: &Mat<f64>) -> Self {
        let mut terms = Vec::new();
        for &(v, r, c, a) in &self.terms {
            for i in 0..L.nrows() {
                let l = L[(i, r)];
                if l != 0.0 {
                    terms.push((v, i, c, a * l));
                }
            }
        }
        Self {
            constant: L * &self.constant,
            terms,
        }
    }
    /// `self · R`.
    pub fn rmul(&self, R: &Mat<f64>) -> Self {
        let mut terms = Vec::new();
        for &(v, r, c, a) in &self.terms {
            for j in 0..R.ncols() {
                let x = R[(c, j)];
                if x != 0.0 {
                    terms.push((v, r, j, a * x));
                }
            }
        }
        Self {
            constant: &self.constant * R,
            terms,
        }
    }
    pub fn add(&self, o: &Aff) -> Self {
        debug_assert_eq!((self.rows(), self.cols()), (o.rows(), o.cols()));
        let mut terms = self.terms.clone();
        terms.extend_from_slice(&o.terms);
        Self {
            constant: &self.constant + &o.constant,
            terms,
        }
    }
    pub fn scale(&self, s: f64) -> Self {
        Self {
            constant: Mat::from_fn(self.rows(), self.cols(), |i, j| s * self.constant[(i, j)]),
            terms: self
                .terms
                .iter()
                .map(|&(v, r, c, a)| (v, r, c, s * a))
                .collect(),
        }
    }
    pub fn t(&self) -> Self {
        Self {
            constant: self.constant.transpose().to_owned(),
            terms: self
                .terms
                .iter()
                .map(|&(v, r, c, a)| (v, c, r, a))
                .collect(),
        }
    }
    /// Block matrix from rows of blocks (heights/widths taken from the first row/column).
    pub fn blocks(rows: &[Vec<Aff>]) -> Self {
        let heights: Vec<usize> = rows.iter().map(|r| r[0].rows()).collect();
        let widths: Vec<usize> = rows[0].iter().map(|b| b.cols()).collect();
        let (nr, nc) = (heights.iter().sum(), widths.iter().sum());
        let mut constant = Mat::zeros(nr, nc);
        let mut terms = Vec::new();
        let mut r0 = 0;
        for (i, row) in rows.iter().enumerate() {
            let mut c0 = 0;
            for (j, b) in row.iter().enumerate() {
                debug_assert_eq!((b.rows(), b.cols()), (heights[i], widths[j]));
                constant
                    .as_mut()
                    .submatrix_mut(r0, c0, b.rows(), b.cols())
                    .copy_from(&b.constant);
                terms.extend(b.terms.iter().map(|&(v, r, c, a)| (v, r + r0, c + c0, a)));
                c0 += widths[j];
            }
            r0 += heights[i];
        }
        Self { constant, terms }
    }
    /// Value at the decision vector `x`.
    pub fn value(&self, x: &[f64]) -> Mat<f64> {
        let mut m = self.constant.clone();
        for &(v, r, c, a) in &self.terms {
            m[(r, c)] += a * x[v];
        }
        m
    }
}

/// Allocator of decision variables.
#[derive(Debug, Default)]
pub struct Vars {
    pub count: usize,
}

impl Vars {
    /// Symmetric `n × n` matrix variable (n(n+1)/2 scalars).
    pub fn sym(&mut self, n: usize) -> Aff {
        let mut terms = Vec::new();
        for j in 0..n {
            for i in 0..=j {
                let v = self.count;
                self.count += 1;
                terms.push((v, i, j, 1.0));
                if i != j {
                    terms.push((v, j, i, 1.0));
                }
            }
        }
        Aff {
            constant: Mat::zeros(n, n),
            terms,
        }
    }
    /// Full `r × c` matrix variable.
    pub fn full(&mut self, r: usize, c: usize) -> Aff {
        let mut terms = Vec::new();
        for j in 0..c {
            for i in 0..r {
                terms.push((self.count, i, j, 1.0));
                self.count += 1;
            }
        }
        Aff {
            constant: Mat::zeros(r, c),
            terms,
        }
    }
    /// Scalar variable as a 1×1 expression, and its index.
    pub fn scalar(&mut self) -> (Aff, usize) {
        let v = self.count;
        self.count += 1;
        (
            Aff {
                constant: Mat::zeros(1, 1),
                terms: vec![(v, 0, 0, 1.0)],
            },
            v,
        )
    }
}
