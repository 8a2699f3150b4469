use lti::*;
use std::time::Instant;
fn main() {
    for &n in &[8usize, 17, 40] {
        let a = Mat::from_fn(n, n, |i, j| ((i * 7 + j * 13) % 11) as f64 / 11.0 - 0.5)
            * faer::Scale(0.3);
        let b = Mat::from_fn(n, 2, |i, j| ((i + 3 * j) % 5) as f64 - 2.0);
        let q = Mat::<f64>::identity(n, n);
        let r = Mat::<f64>::identity(2, 2);
        let t = Instant::now();
        for _ in 0..20 {
            let _ = dlyap(a.as_ref(), q.as_ref()).unwrap();
        }
        let tl = t.elapsed().as_secs_f64() / 20.0;
        let t = Instant::now();
        for _ in 0..20 {
            let _ = a.eigenvalues().unwrap();
        }
        let te = t.elapsed().as_secs_f64() / 20.0;
        let t = Instant::now();
        let o0 = RiccatiOptions {
            newton_steps: 0,
            accept_residual: f64::INFINITY,
        };
        for _ in 0..20 {
            let _ = dare_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, &o0).unwrap();
        }
        let t0 = t.elapsed().as_secs_f64() / 20.0;
        let t = Instant::now();
        for _ in 0..20 {
            let _ = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap();
        }
        let t1 = t.elapsed().as_secs_f64() / 20.0;
        let s = dare_with(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None, &o0).unwrap();
        let s1 = dare(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), None).unwrap();
        println!("n={n}: dlyap {:.0}us eig {:.0}us dare(no newton) {:.0}us dare {:.0}us  res0 {:.1e} res {:.1e}", tl*1e6, te*1e6, t0*1e6, t1*1e6, s.residual, s1.residual);
    }
}
