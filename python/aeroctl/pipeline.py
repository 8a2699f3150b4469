"""The public Python API over the native module ``aeroctl._core``.

Everything here only converts: Python values to the override strings and float64 arrays the
Rust functions take, and the Rust results (JSON text, the same serialization ``aeroctl ... --json``
prints, and numpy arrays) back to small Python objects. No numerics happen in Python.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core
from ._core import InputError
from .sweep_file import read_rows  # noqa: F401  (public here: aeroctl.pipeline.read_rows)
from .systems import Controller, StateSpace, _matrix, _ss

__all__ = [
    "Scenario",
    "SimulationResult",
    "ArxModel",
    "ArxResult",
    "IdentificationResult",
    "modes",
    "flutter",
    "limits",
    "simulate",
    "identify",
    "design",
    "arx",
    "reproduce",
    "sweep",
    "grid_cases",
    "run_case",
    "read_rows",
]


# --------------------------------------------------------------------------- scenarios


class Scenario:
    """A resolved aeroctl scenario: a built-in paper case or a TOML file, plus overrides.

    ``Scenario.builtin("harmonic").with_(beam__elements=40, **{"actuator.location": 0.7})``.
    The scenario is validated (in Rust) when it is created, so a bad key or value raises
    :class:`aeroctl.ScenarioError` here, not later in a simulation.
    """

    __slots__ = ("case", "overrides")

    def __init__(self, case: Union[str, os.PathLike] = "harmonic", overrides: Sequence[str] = ()):
        self.case = os.fspath(case)
        self.overrides: Tuple[str, ...] = tuple(overrides)
        _core.scenario_toml(self.case, list(self.overrides))

    @classmethod
    def builtin(cls, name: str) -> "Scenario":
        """One of the paper's cases: ``"harmonic"`` (§IV.A) or ``"flutter"`` (§IV.B)."""
        return cls(name)

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike]) -> "Scenario":
        """A scenario TOML file (the format ``aeroctl show-scenario`` prints)."""
        return cls(path)

    def with_(self, **overrides: Any) -> "Scenario":
        """A copy with ``section.key = value`` overrides; ``beam__elements=40`` means
        ``beam.elements=40`` (keyword names cannot hold dots) and ``None`` removes a key."""
        extra = [_core.override_spec(k.replace("__", "."), v) for k, v in overrides.items()]
        return Scenario(self.case, self.overrides + tuple(extra))

    def to_toml(self) -> str:
        """The fully resolved scenario (every key) as TOML."""
        return _core.scenario_toml(self.case, list(self.overrides))

    def to_dict(self) -> Dict[str, Any]:
        """The fully resolved scenario as nested dicts."""
        return json.loads(_core.scenario_json(self.case, list(self.overrides)))

    def cli_args(self) -> List[str]:
        """The equivalent ``aeroctl`` command-line options."""
        args = ["--case", self.case]
        for o in self.overrides:
            args += ["--set", o]
        return args

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        extra = "".join(f", {o!r}" for o in self.overrides)
        return f"Scenario({self.case!r}{extra})"


ScenarioLike = Union[Scenario, str]


def _scenario(sc: ScenarioLike) -> Scenario:
    return sc if isinstance(sc, Scenario) else Scenario(sc)


def _args(sc: ScenarioLike) -> Tuple[str, List[str]]:
    s = _scenario(sc)
    return s.case, list(s.overrides)


def _vector(name: str, x: Any) -> np.ndarray:
    try:
        a = np.array(x, dtype=np.float64, order="C")
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} is not a real vector: {e}") from None
    if a.ndim != 1:
        raise InputError(f"{name} has shape {a.shape}: expected a 1-D array")
    return a


# --------------------------------------------------------------------------- structural


def modes(sc: ScenarioLike = "harmonic", count: int = 5) -> Dict[str, Any]:
    """Natural frequencies (aero off): ``frequencies_hz``, ``analytic_hz``, ``relative_error``
    (float64 arrays), ``elements``, ``clamp``; the keys of ``aeroctl modes --json``."""
    r = json.loads(_core.modes(*_args(sc), count))
    for k in ("frequencies_hz", "analytic_hz", "relative_error"):
        r[k] = np.asarray(r[k], dtype=np.float64)
    return r


def flutter(sc: ScenarioLike = "flutter", lambda_max: float = 400.0, points: int = 81) -> Dict[str, Any]:
    """Linear flutter boundary on ``λ = 0..lambda_max``: ``critical_lambda``, ``frequency_hz``
    (None without flutter), ``trace`` (as ``aeroctl flutter --json``), plus ``lambdas`` (points,)
    and ``eigenvalues`` (points, modes) complex arrays in rad/s."""
    r = json.loads(_core.flutter(*_args(sc), float(lambda_max), points))
    r["lambdas"] = np.array([p["lambda"] for p in r["trace"]], dtype=np.float64)
    r["eigenvalues"] = np.array(
        [[complex(re, im) for re, im in p["eigenvalues"]] for p in r["trace"]], dtype=np.complex128
    )
    return r


def limits(
    sc: ScenarioLike = "flutter",
    actuators: Sequence[float] = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
    sensors: Sequence[float] = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
) -> Dict[str, Any]:
    """Performance limits of the exact ZOH linearized FEM over ``actuators`` × ``sensors``
    (m, each in (0, L]): the keys of ``aeroctl limits --json`` (``placements``: actuator, sensor
    and ``limits`` with the unstable poles, non-minimum-phase zeros and the lower bounds on
    ‖S‖∞ and ‖T‖∞ every stabilizing controller obeys), ``best`` (every placement, lowest ‖S‖∞
    bound first, ties by the ‖T‖∞ bound), and ``sensitivity_bound``, ``complementary_bound``
    as (len(actuators), len(sensors)) float64 arrays."""
    a = _vector("actuators", actuators)
    s = _vector("sensors", sensors)
    r = json.loads(_core.limits(*_args(sc), a.tolist(), s.tolist()))
    shape = (len(r["actuators"]), len(r["sensors"]))
    for key in ("sensitivity_bound", "complementary_bound"):
        r[key] = np.array([p["limits"][key] for p in r["placements"]], dtype=np.float64).reshape(shape)
    return r


@dataclass
class SimulationResult:
    """A sampled-data run: tip deflection ``y`` (m), control force ``u`` (N) and disturbance
    ``w`` (N/m) at ``t = k dt`` (s); unpacks as ``t, y, u = result``."""

    t: np.ndarray
    y: np.ndarray
    u: np.ndarray
    w: np.ndarray
    dt: float
    samples: int
    closed_loop: bool
    steady_state: Dict[str, Any]

    def __iter__(self) -> Iterator[np.ndarray]:
        return iter((self.t, self.y, self.u))


def simulate(
    sc: ScenarioLike = "harmonic",
    controller: Optional[StateSpace] = None,
    schedule: Union[str, os.PathLike, None] = None,
) -> SimulationResult:
    """Simulate the nonlinear FEM (paper §III.D), open loop, closed with ``controller``, or
    closed with the gain schedule of the file ``schedule`` (``aeroctl schedule --out``: at each
    sample the controller of the flow's λ, ``aero.lambda_schedule`` for a ramp, as
    ``aeroctl simulate --controller schedule.json``). Giving both is an ``InputError``.

    The GIL is released while the FEM runs, so threads can simulate in parallel.
    """
    k = None
    if controller is not None:
        k = tuple(_matrix(n, getattr(controller, n)) for n in ("A", "B", "C", "D")) + (
            float(controller.dt),
        )
    path = None if schedule is None else os.fspath(schedule)
    text, t, y, u, w = _core.simulate(*_args(sc), k, path)
    r = json.loads(text)
    return SimulationResult(
        t=t, y=y, u=u, w=w, dt=r["dt"], samples=r["samples"], closed_loop=r["closed_loop"],
        steady_state=r["steady_state"],
    )


# --------------------------------------------------------------------------- identification


@dataclass
class ArxModel:
    """``y_{k+n} = Σ a_i y_{k+i} + Σ b_i u_{k+i}`` (paper §III.C), sample time ``dt`` (s)."""

    a: np.ndarray
    b: np.ndarray
    dt: float
    delay: int = 0

    @property
    def order(self) -> int:
        return int(self.a.shape[0])


@dataclass
class ArxResult:
    """An ARX order sweep: ``table`` (dict of float64 arrays, one entry per order: ``order``,
    ``one_step_rmse``, ``validation_rmse``, ``fit_percent``, ``aic``, ``max_pole_radius``,
    ``stable``), ``models`` by order, the selected order, and the raw report (``sweep``,
    ``selection`` as in ``aeroctl arx --json``)."""

    table: Dict[str, np.ndarray]
    models: Dict[int, ArxModel]
    selected_order: int
    selection: Dict[str, Any]
    report: Dict[str, Any] = field(repr=False)

    @property
    def selected_model(self) -> ArxModel:
        return self.models[self.selected_order]


def _nan(x: Optional[float]) -> float:
    return np.nan if x is None else float(x)


def _arx_result(report: Dict[str, Any]) -> ArxResult:
    fits = report["sweep"]["fits"]
    val = [f.get("validation") or {} for f in fits]
    table = {
        "order": np.array([f["order"] for f in fits], dtype=np.float64),
        "one_step_rmse": np.array([f["one_step_rmse"] for f in fits], dtype=np.float64),
        "validation_rmse": np.array([_nan(v.get("rmse")) for v in val], dtype=np.float64),
        "fit_percent": np.array([_nan(v.get("fit_percent")) for v in val], dtype=np.float64),
        "aic": np.array([_nan(f.get("aic")) for f in fits], dtype=np.float64),
        "max_pole_radius": np.array([f["max_pole_radius"] for f in fits], dtype=np.float64),
        "stable": np.array([f["stable"] for f in fits], dtype=bool),
    }
    models = {
        int(f["order"]): ArxModel(
            a=np.asarray(f["model"]["a"], dtype=np.float64),
            b=np.asarray(f["model"]["b"], dtype=np.float64),
            dt=float(f["model"]["dt"]),
            delay=int(f["model"].get("delay", 0)),
        )
        for f in fits
    }
    return ArxResult(
        table=table,
        models=models,
        selected_order=int(report["selection"]["order"]),
        selection=report["selection"],
        report=report,
    )


@dataclass
class IdentificationResult(ArxResult):
    """:class:`ArxResult` of the random-input experiment, plus its records and the output
    spectrum (``spectrum_hz``, ``spectrum_m``) and the dominant frequency (Hz)."""

    estimation: Dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    validation: Dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    dt: float = 0.0
    spectrum_hz: np.ndarray = field(default_factory=lambda: np.empty(0))
    spectrum_m: np.ndarray = field(default_factory=lambda: np.empty(0))
    dominant_frequency_hz: Optional[float] = None


def identify(sc: ScenarioLike = "harmonic") -> IdentificationResult:
    """The random-input experiment on the nonlinear FEM and the ARX order sweep (§III.C);
    the report's keys are those of ``aeroctl identify --json``."""
    text, eu, ey, vu, vy, dt = _core.identify(*_args(sc))
    report = json.loads(text)
    base = _arx_result(report)
    spec = report["output_spectrum"]
    return IdentificationResult(
        table=base.table,
        models=base.models,
        selected_order=base.selected_order,
        selection=base.selection,
        report=report,
        estimation={"u": eu, "y": ey},
        validation={"u": vu, "y": vy},
        dt=dt,
        spectrum_hz=np.asarray(spec["frequency_hz"], dtype=np.float64),
        spectrum_m=np.asarray(spec["amplitude"], dtype=np.float64),
        dominant_frequency_hz=report["dominant_frequency_hz"],
    )


def arx(
    u: Any,
    y: Any,
    orders: Union[int, Sequence[int], range] = 15,
    dt: float = 5e-3,
    validation: Optional[Tuple[Any, Any]] = None,
    select: str = "paper",
) -> ArxResult:
    """ARX order sweep on arrays (``aeroctl arx``): ``orders`` is ``N`` (1..N), a range, or
    ``(min, max)`` inclusive; ``validation=(u_val, y_val)`` adds held-out RMSE and fit."""
    if isinstance(orders, range):
        if len(orders) == 0 or orders.step != 1:
            raise InputError(f"orders = {orders!r} is not allowed: expected a non-empty range with step 1")
        lo, hi = orders.start, orders.stop - 1
    elif isinstance(orders, (int, np.integer)):
        lo, hi = 1, int(orders)
    else:
        try:
            lo, hi = (int(o) for o in orders)
        except (TypeError, ValueError):
            raise InputError(
                f"orders = {orders!r} is not allowed: expected N, range(a, b) or (min, max)"
            ) from None
    val = None
    if validation is not None:
        val = (_vector("validation u", validation[0]), _vector("validation y", validation[1]))
    text = _core.arx(_vector("u", u), _vector("y", y), float(dt), lo, hi, val, select)
    return _arx_result(json.loads(text))


# --------------------------------------------------------------------------- synthesis


def design(
    sc: ScenarioLike = "harmonic",
    identification: Union[IdentificationResult, str, os.PathLike, None] = None,
) -> Controller:
    """Identify, then design the discrete H∞ controller (§III.A–B): the controller's
    ``A, B, C, D, dt, gamma``, the ``objective`` and the verified ``h2_norm``, ``hinf_norm``;
    ``report`` holds ``aeroctl design --json``'s ``design``, ``report["model"]`` the identified
    plant model and ``report["plant"]`` the generalized plant it was synthesized on (both
    :class:`StateSpace`).

    ``identification`` skips the experiment: an :class:`IdentificationResult` of
    :func:`identify`, or the path of an ``identification.json`` written by
    ``aeroctl identify --out`` (``aeroctl design --identification FILE``); the scenario's
    ``[synthesis]`` then applies to it."""
    s = _scenario(sc)
    saved = None
    if isinstance(identification, IdentificationResult):
        saved = json.dumps(identification.report)
    elif identification is not None:
        saved = Path(identification).read_text()
    text, kmats, dt, gmats, pmats = _core.design(s.case, list(s.overrides), saved)
    report = json.loads(text)
    report["model"] = _ss(gmats, dt)
    report["plant"] = _ss(pmats, dt)
    return Controller(
        *kmats,
        dt,
        gamma=report["gamma"],
        method=report["method"],
        interconnection=report["interconnection"],
        objective=report["objective"],
        h2_norm=report["h2_norm"],
        hinf_norm=report["hinf_norm"],
        report=report,
    )


# --------------------------------------------------------------------------- batch


def reproduce(
    out_dir: Union[str, os.PathLike] = "results",
    case: str = "all",
    overrides: Sequence[str] = (),
) -> Dict[str, Any]:
    """Both paper cases end to end (``aeroctl reproduce``): writes ``report.md``,
    ``results.json`` and the figure CSVs into ``out_dir`` and returns ``results.json``."""
    return json.loads(_core.reproduce(case, list(overrides), os.fspath(out_dir)))


GridLike = Union[Mapping[str, Any], Sequence[str]]


def _grid(grid: GridLike) -> List[str]:
    """``--grid`` specs: a mapping's axes are formatted by Rust (``_core.grid_spec``), strings
    pass through; both are parsed only by the Rust grid parser."""
    if isinstance(grid, Mapping):
        return [_core.grid_spec(str(key), values) for key, values in grid.items()]
    if isinstance(grid, str):
        return [grid]
    return [str(g) for g in grid]


def _overrides(overrides: Union[Mapping[str, Any], Sequence[str]]) -> List[str]:
    if isinstance(overrides, Mapping):
        return [_core.override_spec(str(k), v) for k, v in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


def grid_cases(
    grid: GridLike,
    scenario: ScenarioLike = "harmonic",
    stage: str = "pipeline",
    max_cases: int = 1000,
    yes: bool = False,
) -> "_core.SweepPlan":
    """The cases of a sweep, enumerated by Rust exactly as ``aeroctl sweep`` does: a sequence
    (``len(plan)``, ``plan[i]`` = case ``i``'s grid overrides, first axis slowest) with the
    sweep's stable ``id`` and ``header``. The grid is sized before it is expanded: more than
    ``max_cases`` cases raise unless ``yes``; a case is decoded from its index on demand."""
    s = _scenario(scenario)
    return _core.SweepPlan(s.case, list(s.overrides), _grid(grid), stage, max_cases, yes)


def run_case(
    scenario: ScenarioLike = "harmonic",
    overrides: Union[Mapping[str, Any], Sequence[str]] = (),
    stage: str = "pipeline",
    index: int = 0,
) -> Dict[str, Any]:
    """One sweep case: the row ``aeroctl sweep`` writes for ``scenario`` + ``overrides`` at
    ``stage`` (keys ``index``, ``overrides``, ``selected_order``, ``gamma``,
    ``open_loop_amplitude``, ``closed_loop_amplitude``, ``attenuation``, ``closed_loop_stable``,
    ``error``), computed by the same Rust function with the GIL released. A case that fails on
    valid input returns a row with ``error``; a bad scenario raises :class:`ScenarioError`."""
    s = _scenario(scenario)
    return json.loads(_core.run_case(s.case, list(s.overrides), _overrides(overrides), stage, index))


def _rows_table(rows: List[Dict[str, Any]]) -> Any:
    try:
        import pandas  # optional dependency
    except ImportError:
        return rows
    return pandas.DataFrame(rows)


def sweep(
    grid: GridLike,
    jobs: Optional[int] = None,
    scenario: ScenarioLike = "harmonic",
    stage: str = "pipeline",
    out: Optional[Union[str, os.PathLike]] = None,
    max_cases: int = 1000,
    yes: bool = False,
    executor: str = "rayon",
    client: Any = None,
    chunk: Optional[int] = None,
    **dask_options: Any,
) -> Any:
    """Run every case of the product ``grid`` (``{"actuator.location": [0.5, 0.7]}`` or
    ``["actuator.location=0.5,0.7"]``), like ``aeroctl sweep``.

    ``executor="rayon"`` runs the cases on ``jobs`` threads of this process (default: all
    cores). ``executor="dask"`` sends them in tasks of ``chunk`` cases to the Dask
    ``distributed.Client`` ``client`` (a ``LocalCluster`` of ``jobs`` worker processes when
    None; see :func:`aeroctl.cluster.sweep` for ``dask_options``: ``scheduler``, ``retries``,
    ``timeout``, ``parquet``, ``progress``). Both write the same file, row for row.

    Returns the rows (keys as in the README: ``index``, ``overrides``, ``selected_order``,
    ``gamma``, ``open_loop_amplitude``, ...) as a pandas DataFrame when pandas is installed,
    else a list of dicts. With ``out`` the JSON-lines file is kept (and resumed if re-run).
    """
    s = _scenario(scenario)
    if executor not in ("rayon", "dask"):
        raise InputError(f"executor = {executor!r} is not allowed: expected 'rayon' or 'dask'")
    if executor == "rayon" and (client is not None or chunk is not None or dask_options):
        extra = sorted(set(dask_options) | {k for k, v in (("client", client), ("chunk", chunk)) if v is not None})
        raise InputError(f"{', '.join(extra)} apply only to executor='dask'")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(out) if out is not None else Path(tmp) / "sweep.jsonl"
        if executor == "dask":
            from . import cluster

            plan = _core.SweepPlan(s.case, list(s.overrides), _grid(grid), stage, max_cases, yes)
            cluster.sweep(plan, path, client=client, chunk=chunk, local_workers=jobs, **dask_options)
        else:
            jobs = (os.cpu_count() or 1) if jobs is None else jobs
            _core.sweep_rayon(
                s.case, list(s.overrides), _grid(grid), stage, jobs, max_cases, os.fspath(path), yes
            )
        rows = read_rows(path)
    return _rows_table(rows)
