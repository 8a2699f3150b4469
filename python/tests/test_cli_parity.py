"""The bindings return the CLI's numbers exactly: both serialize the same Rust values, and the
JSON text of f64 is shortest-round-trip, so equality (not a tolerance) is the right check; any
difference would mean the binding computed something of its own."""

import json

import numpy as np
import pytest

import aeroctl

SC = aeroctl.Scenario.builtin("harmonic")


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {h: data[:, i] for i, h in enumerate(header)}


def test_modes_match_cli(cli):
    sc = SC.with_(beam__elements=30, beam__clamp="eliminate")
    py = aeroctl.modes(sc, count=6)
    ref = cli(["modes", *sc.cli_args(), "--count", 6], json_out=True)
    for k in ("frequencies_hz", "analytic_hz", "relative_error"):
        assert py[k].tolist() == ref[k]
    assert py["elements"] == ref["elements"] == 30


def test_flutter_matches_cli(cli):
    py = aeroctl.flutter("flutter", lambda_max=300.0, points=31)
    ref = cli(["flutter", "--case", "flutter", "--lambda-max", 300, "--points", 31], json_out=True)
    assert py["critical_lambda"] == ref["critical_lambda"]
    assert py["frequency_hz"] == ref["frequency_hz"]
    assert py["trace"] == ref["trace"]
    assert py["eigenvalues"].shape == (31, len(ref["trace"][0]["eigenvalues"]))


def test_simulate_matches_cli(cli, tmp_path):
    sc = SC.with_(simulation__samples=400)
    r = aeroctl.simulate(sc)
    ref = cli(["simulate", *sc.cli_args(), "--out", tmp_path], json_out=True)
    assert r.steady_state == ref["steady_state"]
    assert (r.samples, r.dt, r.closed_loop) == (ref["samples"], ref["dt"], ref["closed_loop"])
    csv = read_csv(tmp_path / "simulate.csv")
    for k in "tyuw":
        np.testing.assert_array_equal(getattr(r, k), csv[k])


def test_identify_design_and_closed_loop_match_cli(cli, tmp_path):
    sc = SC.with_(identification__max_order=8)
    idr = aeroctl.identify(sc)
    ref = cli(["identify", *sc.cli_args(), "--out", tmp_path], json_out=True)
    assert idr.report == ref
    fits = ref["sweep"]["fits"]
    assert idr.table["one_step_rmse"].tolist() == [f["one_step_rmse"] for f in fits]
    assert idr.selected_order == ref["selection"]["order"]
    est = read_csv(tmp_path / "identification.csv")
    np.testing.assert_array_equal(idr.estimation["u"], est["u"])
    np.testing.assert_array_equal(idr.estimation["y"], est["y"])

    K = aeroctl.design(sc)
    dref = cli(["design", *sc.cli_args(), "--out", tmp_path], json_out=True)
    for name in "ABCD":
        assert K.__dict__[name].tolist() == dref["controller"][name]
    assert (K.dt, K.gamma) == (dref["controller"]["dt"], dref["controller"]["gamma"])
    assert K.report["gamma_opt_bracket"] == dref["design"]["gamma_opt_bracket"]

    # Closed loop: the same controller through both fronts.
    sc_cl = sc.with_(simulation__samples=400)
    py_cl = aeroctl.simulate(sc_cl, controller=K)
    cl_ref = cli(
        ["simulate", *sc_cl.cli_args(), "--controller", tmp_path / "controller.json"], json_out=True
    )
    assert py_cl.closed_loop and cl_ref["closed_loop"]
    # The controller file round-trips exactly through Python's (correctly rounded) JSON parser...
    K_file = aeroctl.Controller.load(tmp_path / "controller.json")
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(K_file, name), getattr(K, name))
    # ...but the CLI reads it with serde_json's default float parser, which is not correctly
    # rounded (serde_json's `float_roundtrip` feature is off) and may be 1 ulp off per entry.
    # A 1-ulp (1e-16 relative) change of the controller moves these statistics by ~1e-12
    # relative (observed 4e-15..2e-12), so 1e-9 separates that from any real difference.
    for key, value in cl_ref["steady_state"].items():
        assert py_cl.steady_state[key] == pytest.approx(value, rel=1e-9, abs=0), key
    # Controller.save writes the file format the CLI reads.
    K.save(tmp_path / "k2.json")
    assert json.loads((tmp_path / "k2.json").read_text())["A"] == dref["controller"]["A"]


def test_arx_matches_cli(cli, tmp_path):
    sc = SC.with_(identification__max_order=6, identification__samples=800,
                  identification__validation_samples=400)
    idr = aeroctl.identify(sc)
    cli(["identify", *sc.cli_args(), "--out", tmp_path])
    py = aeroctl.arx(idr.estimation["u"], idr.estimation["y"], orders=range(2, 7), dt=idr.dt)
    ref = cli(["arx", "--data", tmp_path / "identification.csv", "--orders", "2..=6",
               "--dt", idr.dt], json_out=True)
    assert py.report == ref
    assert py.table["order"].tolist() == [2, 3, 4, 5, 6]
    assert py.selected_model.order == ref["selection"]["order"]


PLANT = {
    # x+ = 0.5 x + w + u;  z = [x; u];  y = x + w  (D12 = [0; 1], D21 = 1: a regular problem)
    "A": [[0.5]],
    "B": [[1.0, 1.0]],
    "C": [[1.0], [0.0], [1.0]],
    "D": [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
    "dt": 0.01,
}


def test_hinfsyn_matches_cli(cli, tmp_path):
    path = tmp_path / "plant.json"
    path.write_text(json.dumps(PLANT))
    r = aeroctl.hinfsyn(tuple(PLANT[k] for k in ("A", "B", "C", "D", "dt")), nmeas=1, ncon=1)
    ref = cli(["hinfsyn", "--plant", path], json_out=True)
    assert r.gamma == ref["gamma"]
    assert list(r.gamma_bracket) == ref["gamma_opt_bracket"]
    for name in "ABCD":
        assert getattr(r.controller, name).tolist() == ref["controller"][name]
    K, CL, gam, rcond = r
    assert CL.A.shape == (1 + K.nstates, 1 + K.nstates)
    assert gam == r.gamma


def test_sweep_matches_cli(cli, tmp_path):
    grid = {"actuator.location": [0.7, 1.0]}
    over = ["simulation.samples=200"]
    rows = aeroctl.sweep(grid, jobs=2, scenario=aeroctl.Scenario("harmonic", over), stage="simulate")
    if not isinstance(rows, list):  # pandas installed
        rows = rows.to_dict("records")
    out = tmp_path / "s.jsonl"
    cli(["sweep", "--set", over[0], "--grid", "actuator.location=0.7,1.0", "--stage", "simulate",
         "--jobs", 1, "--out", out])
    ref = [json.loads(l) for l in out.read_text().splitlines()]
    ref = [r for r in ref if "index" in r]
    assert len(rows) == 2
    for a, b in zip(rows, ref):
        assert a["overrides"] == b["overrides"]
        assert a["open_loop_amplitude"] == b["open_loop_amplitude"]


def test_limits_match_cli(cli):
    """``aeroctl.limits`` is ``aeroctl limits --json`` (issue 26, item 1), with the bounds as
    (actuators, sensors) arrays and every placement ranked as the CLI ranks its best ones."""
    acts, sens = [0.7, 1.0], [0.5, 0.9, 1.0]
    py = aeroctl.limits("flutter", actuators=acts, sensors=sens)
    ref = cli(["limits", "--case", "flutter", "--actuators", "0.7,1.0", "--sensors", "0.5,0.9,1.0"],
              json_out=True)
    assert py["placements"] == ref["placements"]
    assert (py["actuators"], py["sensors"]) == (acts, sens)
    bounds = [[p["limits"]["sensitivity_bound"] for p in ref["placements"][i * 3:(i + 1) * 3]]
              for i in range(2)]
    assert py["sensitivity_bound"].tolist() == bounds
    # every placement once, by the ‖S‖∞ bound and then the ‖T‖∞ bound (the bound ties between
    # placements that share the unstable poles and zeros)
    assert len(py["best"]) == 6
    key = [(p["limits"]["sensitivity_bound"], p["limits"]["complementary_bound"]) for p in py["best"]]
    assert key == sorted(key)
    assert key[0][0] == py["sensitivity_bound"].min()
    assert sorted((p["actuator"], p["sensor"]) for p in py["best"]) == sorted(
        (a, s) for a in acts for s in sens)


def test_limits_bad_location_names_it():
    with pytest.raises(aeroctl.InputError, match="--sensors"):
        aeroctl.limits("flutter", sensors=[0.0])


def test_simulate_with_a_schedule_matches_cli(cli, tmp_path):
    """A gain schedule (`aeroctl schedule --out`) in the loop of a λ ramp: the same series
    through both fronts, and the loop is the schedule's (not open): the control force is
    nonzero."""
    weights = [
        "identification.method=linearized",
        "synthesis.interconnection=sensitivity",
        'synthesis.w_y={kind="gain",value=1.0}',
        'synthesis.w_u={kind="gain",value=1e-4}',
    ]
    sets = [a for w in weights for a in ("--set", w)]
    cli(["schedule", "--case", "flutter", *sets, "--lambda-max", 200, "--out", tmp_path])
    path = tmp_path / "schedule.json"
    sc = aeroctl.Scenario.builtin("flutter").with_(
        identification__method="linearized",
        simulation__samples=200,
        aero__lambda_schedule=[[0.0, 0.0], [0.02, 200.0]],
    )
    r = aeroctl.simulate(sc, schedule=path)
    ref = cli(["simulate", *sc.cli_args(), "--controller", path, "--out", tmp_path / "sim"],
              json_out=True)
    assert r.closed_loop and ref["closed_loop"]
    assert r.steady_state == ref["steady_state"]
    csv = read_csv(tmp_path / "sim" / "simulate.csv")
    for k in "tyuw":
        np.testing.assert_array_equal(getattr(r, k), csv[k])
    assert np.max(np.abs(r.u)) > 0.0
    with pytest.raises(aeroctl.InputError, match="not both"):
        aeroctl.simulate(sc, controller=_Gain(), schedule=path)


class _Gain:
    """A static gain in python-control's attribute names (the check comes before its use)."""

    A = np.array([[0.5]])
    B = np.array([[1.0]])
    C = np.array([[1.0]])
    D = np.array([[0.0]])
    dt = 1e-4
