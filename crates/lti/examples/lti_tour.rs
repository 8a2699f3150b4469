//! A tour of the `lti` vocabulary on a lightly damped mode:
//! `cargo run -p lti --example lti_tour`.

use lti::{
    balanced_truncation, c2d, dare, feedback, h2_norm, hinf_norm, step, Discretization,
    FeedbackSign, LtiError, SampleTime, StateSpace, TransferFunction,
};

fn main() -> Result<(), LtiError> {
    // G(s) = ω² / (s² + 2ζω s + ω²), ω = 50 rad/s, ζ = 0.01, in descending powers of s.
    let (w, zeta) = (50.0, 0.01);
    let g = TransferFunction::siso(
        vec![w * w],
        vec![1.0, 2.0 * zeta * w, w * w],
        SampleTime::Continuous,
    )?;
    let gc = g.to_ss()?;
    let hc = hinf_norm(&gc, 1e-8)?;
    println!(
        "continuous: ‖G‖∞ = {:.6} at {:.4} rad/s (analytic 1/(2ζ√(1−ζ²)) = {:.6})",
        hc.value,
        hc.peak_frequency,
        1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt())
    );

    // Sampled at 1 kHz with a zero-order hold; everything below is discrete time.
    let dt = 1e-3;
    let gd = c2d(&gc, dt, Discretization::Zoh)?;
    let hd = hinf_norm(&gd, 1e-8)?;
    println!(
        "ZOH, dt = {dt}: ‖G‖∞ = {:.6} at {:.4} rad/s, ‖G‖₂ = {:.6}",
        hd.value,
        hd.peak_frequency,
        h2_norm(&gd)?
    );
    println!(
        "discrete transfer function (descending powers of q): num {:?}, den {:?}",
        gd.to_tf()?.num(0, 0),
        gd.to_tf()?.den(0, 0)
    );

    // LQR state feedback from the DARE, then an output-feedback loop with a static gain.
    let q = gd.c.transpose() * &gd.c;
    let r = faer::mat![[1e-2]];
    let lqr = dare(gd.a.as_ref(), gd.b.as_ref(), q.as_ref(), r.as_ref(), None)?;
    println!(
        "DARE: residual {:.1e}, closed-loop spectral radius {:.6}",
        lqr.residual,
        lqr.closed_loop_poles
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    );
    let k = StateSpace::static_gain(faer::mat![[0.5]], gd.sample_time)?;
    let cl = feedback(&gd, &k, FeedbackSign::Negative)?;
    let s = step(&cl, 60_000)?;
    println!(
        "closed loop with u = r − 0.5 y: step response after 60 s = {:.6}, DC gain {:.6} (analytic 1/1.5)",
        s[59_999][(0, 0)],
        cl.to_tf()?.dc_gain()?[(0, 0)]
    );

    // Balanced truncation of the 2-state model to 1 state (Hankel singular values first).
    let bt = balanced_truncation(&gd, 1)?;
    println!("Hankel singular values {:?}", bt.hankel_singular_values);

    // Mixing time domains is an error.
    if let Err(e) = lti::series(&gc, &gd) {
        println!("as expected: {e}");
    }
    Ok(())
}
