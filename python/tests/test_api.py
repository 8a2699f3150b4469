"""Shapes, dtypes and the small conveniences of the Python API."""

import json
import numpy as np
import pytest

import aeroctl


def test_scenario_overrides_and_toml():
    sc = aeroctl.Scenario.builtin("harmonic").with_(beam__elements=40, **{"actuator.location": 0.7})
    d = sc.to_dict()
    assert d["beam"]["elements"] == 40 and d["actuator"]["location"] == 0.7
    assert "elements = 40" in sc.to_toml()
    assert sc == aeroctl.Scenario("harmonic", ["beam.elements=40", "actuator.location=0.7"])
    assert sc.with_(actuator__location=None).to_dict()["actuator"]["location"] == 1.0


def test_sequence_overrides_are_toml_arrays():
    """A list, tuple or numpy array is the TOML array the CLI's `--set` takes; the schedule
    reads back as given (floats exact: shortest round-trip text)."""
    ramp = [[0.0, 0.0], (0.5, 123.25), np.array([2.0, 750.0])]
    sc = aeroctl.Scenario.builtin("flutter").with_(aero__lambda_schedule=ramp)
    assert sc.to_dict()["aero"]["lambda_schedule"] == [[0.0, 0.0], [0.5, 123.25], [2.0, 750.0]]
    assert sc == aeroctl.Scenario(
        "flutter", ["aero.lambda_schedule=[[0.0, 0.0], [0.5, 123.25], [2.0, 750.0]]"]
    )
    with pytest.raises(aeroctl.InputError, match="aero.lambda_schedule"):
        aeroctl.Scenario.builtin("flutter").with_(aero__lambda_schedule=[[0.0, "a"]])
    with pytest.raises(aeroctl.InputError, match="aero.lambda_schedule"):
        aeroctl.Scenario.builtin("flutter").with_(aero__lambda_schedule={"a": 1})


def test_simulate_arrays():
    r = aeroctl.simulate(aeroctl.Scenario("harmonic").with_(simulation__samples=300))
    for a in (r.t, r.y, r.u, r.w):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (300,)
    t, y, u = r
    assert t[1] - t[0] == pytest.approx(r.dt, rel=1e-12)  # t_k = k T_s
    assert not u.any()  # open loop: u = 0 exactly


def test_identify_table_and_models():
    sc = aeroctl.Scenario("harmonic").with_(identification__max_order=4,
                                             identification__samples=600,
                                             identification__validation_samples=300)
    r = aeroctl.identify(sc)
    for k, a in r.table.items():
        assert a.shape == (4,), k
        assert a.dtype == (bool if k == "stable" else np.float64), k
    assert sorted(r.models) == [1, 2, 3, 4]
    assert r.models[3].a.shape == (3,) and r.models[3].b.dtype == np.float64
    assert r.estimation["u"].shape == (600,) and r.validation["y"].shape == (300,)
    assert r.spectrum_hz.shape == r.spectrum_m.shape


def test_design_controller_matrices():
    sc = aeroctl.Scenario("harmonic").with_(identification__max_order=5)
    K = aeroctl.design(sc)
    n = K.nstates
    assert K.A.shape == (n, n) and K.B.shape == (n, 1) and K.C.shape == (1, n) and K.D.shape == (1, 1)
    assert all(getattr(K, m).dtype == np.float64 for m in "ABCD")
    assert K.dt == sc.to_dict()["sampling"]["dt"] and K.gamma > 0
    assert isinstance(K.report["model"], aeroctl.StateSpace)


def test_design_from_a_saved_identification(tmp_path):
    # Reference: the one-shot design; the saved identification must give the same controller
    # bit for bit (JSON floats round-trip exactly), from the result object and from a file.
    sc = aeroctl.Scenario("harmonic").with_(identification__samples=600, identification__max_order=5)
    direct = aeroctl.design(sc)
    ident = aeroctl.identify(sc)
    again = aeroctl.design(sc, identification=ident)
    path = tmp_path / "identification.json"
    path.write_text(json.dumps(ident.report))
    from_file = aeroctl.design(sc, identification=path)
    for K in (again, from_file):
        for m in "ABCD":
            np.testing.assert_array_equal(getattr(K, m), getattr(direct, m))
        assert K.gamma == direct.gamma
    with pytest.raises(aeroctl.IdentificationError, match="sampling.dt"):
        aeroctl.design(sc.with_(sampling__dt=0.001), identification=ident)


def test_to_control_when_installed():
    control = pytest.importorskip("control")
    r = aeroctl.hinfsyn(([[0.5]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]],
                        [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]], 0.01), 1, 1)
    sys = r.controller.to_control()
    assert isinstance(sys, control.StateSpace) and sys.dt == 0.01


def test_all_names_exist():
    for name in aeroctl.__all__:
        assert hasattr(aeroctl, name), name


def _scalar_plant(a, r):
    """x+ = a x + w + u, z = [x; r u], y = x (the analytic problem of hinf's fixed_order tests)."""
    return ([[a]], [[1.0, 1.0]], [[1.0], [0.0], [1.0]], [[0.0, 0.0], [0.0, r], [0.0, 0.0]])


def test_hinfstruct_static_feedback_analytic_optimum():
    # Reference (analytic): f(k) = sqrt(1 + r^2 k^2) / (1 - |a + k|) is minimal at
    # k* = -1/(r^2 (1 - a)) = -0.1, f* = sqrt(2)/0.2 for a = 0.9, r = 10.
    r = aeroctl.hinfstruct([_scalar_plant(0.9, 10.0)], order=0, dt=0.1)
    K, gamma = r
    assert gamma == pytest.approx(2**0.5 / 0.2, rel=1e-8)
    assert K.D[0, 0] == pytest.approx(-0.1, abs=1e-4)
    assert K.A.shape == (0, 0) and r.plants[0]["spectral_radius"] < 1.0
    # the typed stop status of the winner, and whether it is a convergence test
    assert r.status.startswith(("converged", "not converged"))
    assert r.converged == r.status.startswith("converged")
    # two plants, nonsmooth optimum at the kink k = 0, f = 10 (analytic)
    r = aeroctl.hinfstruct([_scalar_plant(0.9, 10.0), _scalar_plant(-0.9, 10.0)], order=0, dt=0.1)
    assert r.gamma == pytest.approx(10.0, rel=1e-4)


def test_hinfstruct_rejects_mismatched_plants():
    p = _scalar_plant(0.9, 10.0)
    q = ([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]])
    with pytest.raises(aeroctl.InputError, match="nz"):
        aeroctl.hinfstruct([p, q], order=1, dt=0.1)
    with pytest.raises(ValueError, match="dt"):
        aeroctl.hinfstruct([p], order=0)


def test_hinfsyn_solves_a_singular_plant_by_every_route():
    # D12 = D21 = 0 with D11 = 0.5 in the deficient row and column (the exact shift does not
    # apply). Reference (analytic, Caratheodory-Fejer; crates/hinf/tests/regularization.rs):
    # gamma_opt = 0.5 + 1/sqrt(2); epsilon series to 1e-5, Clarabel's LMI to 1e-3.
    gopt = 0.5 + 0.5 ** 0.5
    args = (([[0.5]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.5, 0.0], [0.0, 0.0]], 0.1), 1, 1)
    r = aeroctl.hinfsyn(*args)
    assert r.route.startswith("epsilon=") and gopt * (1 - 1e-9) <= r.gamma <= gopt * (1 + 1e-5)
    assert r.gamma_lower_bound <= gopt
    r = aeroctl.hinfsyn(*args, method="lmi")
    assert r.route == "lmi" and gopt * (1 - 1e-9) <= r.gamma <= gopt * (1 + 1e-3)
    r = aeroctl.hinfsyn(*args, regularization="epsilon=1e-3")
    assert r.route == "epsilon=1e-3" and r.gamma >= gopt * (1 - 1e-9)
