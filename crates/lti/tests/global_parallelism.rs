//! `lti::decompositions` and faer's products against faer's *global* parallelism: the same
//! bits under `Par::rayon(2)` as under `Par::Seq` (the setting `aeroctl` runs with). Its own
//! test binary, with one test, because it changes that process-wide setting.

use faer::{c64, Mat, Par, Side};
use lti::decompositions as dec;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random(rows: usize, cols: usize, seed: u64) -> Mat<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Mat::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

fn bits(m: &Mat<f64>) -> Vec<u64> {
    (0..m.ncols())
        .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)].to_bits()))
        .collect()
}

fn cbits(m: &Mat<c64>) -> Vec<u64> {
    let re = Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].re);
    let im = Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)].im);
    [bits(&re), bits(&im)].concat()
}

fn vbits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every decomposition of `lti::decompositions` and the products, on `n × n` matrices (and an
/// `n × 30` block), as `(what, bits)`.
fn computations(n: usize) -> Vec<(String, Vec<u64>)> {
    let a = random(n, n, 1);
    let b = random(n, 30.min(n), 2);
    let s = &a * a.transpose() + Mat::<f64>::identity(n, n);
    let ac = Mat::from_fn(n, n, |i, j| c64::new(a[(i, j)], s[(i, j)]));
    let x = random(n, 1, 3);
    let mut out: Vec<(&str, Vec<u64>)> = vec![
        ("A B", bits(&(&a * &b))),
        ("A Aᵀ", bits(&(&a * a.transpose()))),
        ("A x", bits(&(&a * &x))),
        ("xᵀ A", bits(&(x.transpose() * &a).transpose().to_owned())),
        ("A_c A_c", cbits(&(&ac * &ac))),
    ];
    let lu = dec::lu(a.as_ref());
    out.push(("LU: U", bits(&lu.U().to_owned())));
    out.push(("LU solve", bits(&dec::lu_solve(&lu, b.as_ref()))));
    let luc = dec::lu_c64(ac.as_ref());
    let bc = Mat::from_fn(n, 1, |i, _| c64::new(x[(i, 0)], 1.0));
    out.push((
        "complex LU solve",
        cbits(&dec::lu_solve_c64(&luc, bc.as_ref())),
    ));
    let adj = dec::lu_solve_adjoint_c64(&luc, bc.as_ref());
    out.push(("complex LU adjoint solve", cbits(&adj)));
    let qr = dec::qr(a.as_ref());
    out.push(("QR: R", bits(&qr.R().to_owned())));
    out.push(("QR: Q", bits(&dec::q_factor(&qr))));
    out.push((
        "complex QR: thin Q",
        cbits(&dec::thin_q_c64(&dec::qr_c64(ac.as_ref()))),
    ));
    let svd = dec::svd(a.as_ref()).unwrap();
    out.push(("SVD: U", bits(&svd.U().to_owned())));
    out.push(("SVD: V", bits(&svd.V().to_owned())));
    out.push((
        "thin SVD of B: U",
        bits(&dec::thin_svd(b.as_ref()).unwrap().U().to_owned()),
    ));
    out.push((
        "singular values",
        vbits(&dec::singular_values(a.as_ref()).unwrap()),
    ));
    let svc = dec::singular_values_c64(ac.as_ref()).unwrap();
    out.push(("complex singular values", vbits(&svc)));
    out.push((
        "complex SVD: U",
        cbits(&dec::svd_c64(ac.as_ref()).unwrap().U().to_owned()),
    ));
    let ev = dec::eigenvalues(a.as_ref()).unwrap();
    out.push((
        "eigenvalues",
        ev.iter().flat_map(|z| vbits(&[z.re, z.im])).collect(),
    ));
    out.push((
        "eigenvectors",
        cbits(&dec::eigen(a.as_ref()).unwrap().U().to_owned()),
    ));
    let se = dec::self_adjoint_eigen(s.as_ref(), Side::Lower).unwrap();
    out.push(("symmetric eigenvectors", bits(&se.U().to_owned())));
    let sv = dec::self_adjoint_eigenvalues(s.as_ref(), Side::Upper).unwrap();
    out.push(("symmetric eigenvalues", vbits(&sv)));
    let l = dec::llt(s.as_ref(), Side::Lower).unwrap().L().to_owned();
    out.push(("Cholesky", bits(&l)));
    let mut y = b.clone();
    dec::solve_lower_triangular_in_place(l.as_ref(), y.as_mut());
    dec::solve_upper_triangular_in_place(l.transpose(), y.as_mut());
    out.push(("triangular solves", bits(&y)));
    out.into_iter()
        .map(|(w, b)| (format!("{w} (n = {n})"), b))
        .collect()
}

// Reference: the same computations under `Par::Seq`. With faer 0.24.4's own API (`a.qr()`,
// `a.svd()`, `a.eigenvalues()`) instead, the QR's R and the SVD's U differed already at
// n = 84, and the singular values and eigenvalues at n = 300 (measured on this 2-core
// machine). The products stay here as the check that faer's products, which do read the
// global setting, split only the output (n ≤ 255 keeps `A x` below the 256 × 256 entries
// from which faer's matrix–vector product splits its inner dimension).
#[test]
fn decompositions_and_products_do_not_depend_on_faers_global_parallelism() {
    let sizes = [8, 40, 84, 150, 255];
    faer::set_global_parallelism(Par::rayon(2));
    let threaded: Vec<_> = sizes.iter().flat_map(|&n| computations(n)).collect();
    faer::set_global_parallelism(Par::Seq);
    let sequential: Vec<_> = sizes.iter().flat_map(|&n| computations(n)).collect();
    let differ: Vec<&str> = threaded
        .iter()
        .zip(&sequential)
        .filter(|(t, s)| t.1 != s.1)
        .map(|(t, _)| t.0.as_str())
        .collect();
    assert!(
        differ.is_empty(),
        "differ between Par::rayon(2) and Par::Seq: {differ:?}"
    );
}
