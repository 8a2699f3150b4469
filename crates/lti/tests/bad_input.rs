//! Bad input gives typed errors naming the matrix or assumption, never a panic or NaN.

use lti::*;

fn first_order(st: SampleTime) -> StateSpace {
    StateSpace::new(
        faer::mat![[-0.5]],
        faer::mat![[1.0]],
        faer::mat![[1.0]],
        faer::mat![[0.0]],
        st,
    )
    .unwrap()
}

#[test]
fn constructor_checks_shapes_and_finiteness() {
    let e = StateSpace::new(
        Mat::zeros(2, 2),
        Mat::zeros(3, 1),
        Mat::zeros(1, 2),
        Mat::zeros(1, 1),
        SampleTime::Continuous,
    );
    assert!(
        matches!(e, Err(LtiError::Dimension { ref what, .. }) if what == "B"),
        "{e:?}"
    );
    let mut c = Mat::<f64>::zeros(1, 2);
    c[(0, 1)] = f64::INFINITY;
    let e = StateSpace::new(
        Mat::zeros(2, 2),
        Mat::zeros(2, 1),
        c,
        Mat::zeros(1, 1),
        SampleTime::Continuous,
    );
    assert!(
        matches!(e, Err(LtiError::NonFinite { ref what, row: 0, col: 1, .. }) if what == "C"),
        "{e:?}"
    );
    let e = StateSpace::new(
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        Mat::zeros(1, 1),
        SampleTime::Discrete(-0.1),
    );
    assert!(matches!(e, Err(LtiError::InvalidSampleTime(_))));
}

#[test]
fn riccati_and_lyapunov_name_the_bad_matrix() {
    let i2 = Mat::<f64>::identity(2, 2);
    let b = faer::mat![[1.0], [0.0]];
    let e = dare(i2.as_ref(), b.as_ref(), i2.as_ref(), i2.as_ref(), None);
    assert!(
        matches!(e, Err(LtiError::Dimension { ref what, .. }) if what == "R"),
        "{e:?}"
    );
    let q = faer::mat![[1.0, 0.5], [0.0, 1.0]];
    let e = care(
        i2.as_ref(),
        b.as_ref(),
        q.as_ref(),
        faer::mat![[1.0]].as_ref(),
        None,
    );
    assert!(
        matches!(e, Err(LtiError::InvalidParameter { .. })),
        "non-symmetric Q: {e:?}"
    );
    let e = care(
        i2.as_ref(),
        b.as_ref(),
        i2.as_ref(),
        faer::mat![[0.0]].as_ref(),
        None,
    );
    assert!(
        matches!(e, Err(LtiError::Singular { .. })),
        "singular R: {e:?}"
    );
    let mut qn = i2.clone();
    qn[(1, 1)] = f64::NAN;
    let e = dare(
        i2.as_ref(),
        b.as_ref(),
        qn.as_ref(),
        faer::mat![[1.0]].as_ref(),
        None,
    );
    assert!(
        matches!(e, Err(LtiError::NonFinite { ref what, .. }) if what == "Q"),
        "{e:?}"
    );
    let e = lyap(Mat::<f64>::zeros(2, 3).as_ref(), i2.as_ref());
    assert!(matches!(e, Err(LtiError::Dimension { .. })));
    // A DARE without a stabilizing solution: unstable, uncontrollable mode (A = diag(2, 0.5),
    // B = e₂): typed error, no hang.
    let a = faer::mat![[2.0, 0.0], [0.0, 0.5]];
    let e = dare(
        a.as_ref(),
        faer::mat![[0.0], [1.0]].as_ref(),
        i2.as_ref(),
        faer::mat![[1.0]].as_ref(),
        None,
    );
    assert!(
        matches!(
            e,
            Err(LtiError::NoStabilizingSolution {
                equation: "DARE",
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn interconnection_errors() {
    let st = SampleTime::Discrete(0.1);
    let g = StateSpace::static_gain(faer::mat![[1.0]], st).unwrap();
    // u₁ = u + y₂ with D₁ = D₂ = 1: the loop I − D₂D₁ = 0 has no solution.
    let e = feedback(&g, &g, FeedbackSign::Positive);
    assert!(matches!(e, Err(LtiError::Singular { .. })), "{e:?}");
    let e = first_order(st).select(&[1], &[0]);
    assert!(matches!(
        e,
        Err(LtiError::IndexOutOfRange {
            what: "input",
            index: 1,
            len: 1
        })
    ));
    let two = StateSpace::static_gain(Mat::zeros(2, 2), st).unwrap();
    assert!(matches!(series(&two, &g), Err(LtiError::Dimension { .. })));
    assert!(matches!(
        lft_lower(&g, &two, 1, 1),
        Err(LtiError::Dimension { .. })
    ));
}

#[test]
fn analysis_errors() {
    let g = first_order(SampleTime::Continuous);
    assert!(matches!(
        hinf_norm(&g, 0.0),
        Err(LtiError::InvalidParameter {
            name: "rel_tol",
            ..
        })
    ));
    assert!(matches!(
        hinf_norm(&g, f64::NAN),
        Err(LtiError::InvalidParameter { .. })
    ));
    assert!(matches!(
        g.eval(Complex64::new(-0.5, 0.0)),
        Err(LtiError::Singular { .. })
    ));
    assert!(matches!(
        balanced_truncation(&g, 2),
        Err(LtiError::InvalidParameter { name: "order", .. })
    ));
    assert!(matches!(
        freqresp(&g, &[-1.0]),
        Err(LtiError::InvalidParameter { .. })
    ));
    assert!(matches!(
        impulse(&g, 3),
        Err(LtiError::WrongTimeDomain { .. })
    ));
    let tf = TransferFunction::new(
        vec![vec![vec![1.0], vec![1.0]]],
        vec![vec![vec![1.0, 1.0]]],
        SampleTime::Continuous,
    );
    assert!(matches!(tf, Err(LtiError::Dimension { .. })), "{tf:?}");
    assert!(matches!(
        d2c(&g, Discretization::Tustin { prewarp: None }),
        Err(LtiError::WrongTimeDomain { .. })
    ));
    // z = −1 has no continuous counterpart under Tustin.
    let gm1 = StateSpace {
        a: faer::mat![[-1.0]],
        sample_time: SampleTime::Discrete(0.1),
        ..g.clone()
    };
    assert!(matches!(
        d2c(&gm1, Discretization::Tustin { prewarp: None }),
        Err(LtiError::Singular { .. })
    ));
}
