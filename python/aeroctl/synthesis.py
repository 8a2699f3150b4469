"""Controller synthesis on generalized plants, python-control style.

``K, CL, gam, rcond = aeroctl.hinfsyn(P, nmeas, ncon)`` as with python-control, where ``P``
is a ``control.StateSpace``, an :class:`aeroctl.StateSpace` or an ``(A, B, C, D, dt)``
tuple (the last ``nmeas`` outputs are measurements, the last ``ncon`` inputs controls,
``u = K y``). Unpacked, ``K`` and ``CL`` are of the caller's kind: ``control.StateSpace``
when ``P`` was python-control's, aeroctl systems otherwise; the result object keeps every
field (``result.controller`` is always an :class:`aeroctl.Controller`) and
``result.to_control()`` gives the python-control tuple whatever ``P`` was.

Every result carries the verified ``h2_norm`` (‖T_zw‖₂) and ``hinf_norm`` (‖T_zw‖∞) of its
closed loop, recomputed from the closed loop by the Rust ``lti`` norms. Nothing here computes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import _core
from ._core import InputError
from .systems import Controller, StateSpace, _is_control, _is_plant_tuple, _matrix, _plant, _ss

__all__ = [
    "HinfsynResult",
    "H2synResult",
    "H2HinfsynResult",
    "HinfstructResult",
    "LinearizedPlant",
    "hinfsyn",
    "h2syn",
    "h2hinfsyn",
    "hinfstruct",
    "linearize",
]


def _norm(x: Optional[float]) -> float:
    """A norm from the JSON report: serde writes ∞ (an unstable loop, a continuous H2 norm
    with feedthrough) as null."""
    return float("inf") if x is None else float(x)


def _from_report(cls: Any, report: Mapping[str, Any], **given: Any) -> Any:
    """The result dataclass ``cls`` with the fields in ``given`` as given and every other field
    taken from the Rust JSON report under its own name (a missing key is a ``KeyError``)."""
    names = [f.name for f in fields(cls) if f.name not in given and f.init]
    return cls(**given, **{n: report[n] for n in names})


class _Result:
    """Shared behaviour: unpacking in the caller's kind of system, ``to_control()``, value
    equality (the dataclasses compare numpy fields by value)."""

    def _items(self) -> Tuple[Any, ...]:
        raise NotImplementedError

    def _control_input(self) -> bool:
        return bool(getattr(self, "_as_control", False))

    def __iter__(self) -> Iterator[Any]:
        if self._control_input():
            return iter(self.to_control())
        return iter(self._items())

    def to_control(self) -> Tuple[Any, ...]:
        """The unpacked tuple with every system as a ``control.StateSpace``."""
        return tuple(x.to_control() if isinstance(x, StateSpace) else x for x in self._items())

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        from .systems import _same

        return all(
            _same(getattr(self, f.name), getattr(other, f.name)) for f in fields(self)  # type: ignore[arg-type]
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(eq=False)
class HinfsynResult(_Result):
    """python-control's ``K, CL, gam, rcond = hinfsyn(P, nmeas, ncon)``: unpacks as those
    four (``rcond``: the reciprocal condition numbers SLICOT SB10DD reports as RCOND(1..6)
    of the final fixed-γ solve), with the search's evidence as attributes."""

    controller: Controller
    closed_loop: StateSpace
    gamma: float
    gamma_bracket: Tuple[float, float]
    closed_loop_norm: float
    iterations: int
    preprocessing: List[str]
    #: which path solved the problem: "direct", "shift", "epsilon=VALUE" or "lmi"
    route: str = "direct"
    #: gamma_opt of the plant as given (the epsilon route's extrapolation to epsilon -> 0)
    gamma_unregularized: float = float("nan")
    #: proven lower bound of gamma_opt (full-information / output-estimation bounds)
    gamma_lower_bound: float = float("nan")
    #: closed-loop stability margin: continuous -max Re(pole) / max |pole| (at least 1e-8
    #: unless the plant forces less, then ``preprocessing`` says so), discrete 1 - max |pole|
    stability_margin: float = float("nan")
    #: verified ||T_zw||_2 and ||T_zw||_inf of the closed loop
    h2_norm: float = float("nan")
    hinf_norm: float = float("nan")
    rcond: np.ndarray = field(default_factory=lambda: np.empty(0))
    _as_control: bool = field(default=False, repr=False)

    def _items(self) -> Tuple[Any, ...]:
        return (self.controller, self.closed_loop, self.gamma, self.rcond)


@dataclass(eq=False)
class H2synResult(_Result):
    """The H2-optimal (LQG) controller: unpacks as ``K, CL, h2_norm`` (python-control's
    ``h2syn`` returns ``K`` alone; the closed loop and its norm come along here)."""

    controller: Controller
    closed_loop: StateSpace
    h2_norm: float
    hinf_norm: float
    _as_control: bool = field(default=False, repr=False)

    def _items(self) -> Tuple[Any, ...]:
        return (self.controller, self.closed_loop, self.h2_norm)


@dataclass(eq=False)
class H2HinfsynResult(_Result):
    """The mixed H2/H∞ design (paper §III.B): minimal ‖T_zw‖₂ with ‖T_zw‖∞ ≤ ``gamma``.
    Unpacks as ``K, CL, h2_norm, hinf_norm``. ``source`` says which candidate won
    (``"lmi"``: the mixed LMI; ``"central"``: the central H∞ controller at the bound),
    ``central`` holds that controller's norms, ``lmi_h2_norm``/``lmi_h2_bound`` the LMI's."""

    controller: Controller
    closed_loop: StateSpace
    h2_norm: float
    hinf_norm: float
    gamma: float
    gamma_bracket: Tuple[float, float]
    source: str
    central: Optional[Dict[str, float]]
    lmi_h2_norm: Optional[float]
    lmi_h2_bound: Optional[float]
    lmi_error: Optional[str] = None
    _as_control: bool = field(default=False, repr=False)

    def _items(self) -> Tuple[Any, ...]:
        return (self.controller, self.closed_loop, self.h2_norm, self.hinf_norm)


def _counts(nmeas: Any, ncon: Any) -> Tuple[int, int]:
    for name, v in (("nmeas", nmeas), ("ncon", ncon)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise InputError(f"{name} = {v!r} is not allowed: expected an integer >= 1")
    return int(nmeas), int(ncon)


def hinfsyn(
    P: Any,
    nmeas: int = 1,
    ncon: int = 1,
    method: str = "riccati",
    rel_tol: float = 1e-6,
    design_margin: float = 0.0,
    regularization: str = "auto",
) -> HinfsynResult:
    """H∞ synthesis on the generalized plant ``P`` (discrete, or continuous with ``dt = 0``
    through the bilinear map), as ``aeroctl hinfsyn``.

    ``method``: ``"riccati"`` or ``"lmi"``. ``regularization`` (singular plants, ``D12`` or
    ``D21`` rank deficient): ``"auto"`` (exact shift, else an epsilon series verified on the
    plant as given, else the LMI), ``"none"``, ``"shift"`` or ``"epsilon=VALUE"``.
    ``design_margin`` δ builds the controller at ``(1 + δ) γ_opt``."""
    mats, dt = _plant(P)
    nmeas, ncon = _counts(nmeas, ncon)
    text, kmats, clmats = _core.hinfsyn(
        *mats, dt, nmeas, ncon, method, float(rel_tol), float(design_margin), regularization
    )
    r = json.loads(text)
    c = r["conditioning"]
    rcond = np.array([c[k] for k in ("r3", "nabla", "v21", "st3", "v12", "im2_plus_dkhat_d22")])
    h2, hi = _norm(r["h2_norm"]), _norm(r["hinf_norm"])
    K = Controller(*kmats, dt, gamma=r["gamma"], method=r["method"], objective="hinf",
                   h2_norm=h2, hinf_norm=hi)
    return _from_report(
        HinfsynResult, r, controller=K, closed_loop=_ss(clmats, dt),
        gamma_bracket=tuple(r["gamma_opt_bracket"]), h2_norm=h2, hinf_norm=hi, rcond=rcond,
        _as_control=_is_control(P),
    )


def h2syn(P: Any, nmeas: int = 1, ncon: int = 1) -> H2synResult:
    """H2-optimal (LQG) output feedback on ``P`` (``aeroctl h2syn``): discrete by the SLICOT
    SB10ED formulas, continuous (``dt = 0``) by the two CAREs of Doyle–Glover–Khargonekar–
    Francis (which need ``D11 = 0``, ``D12`` of full column and ``D21`` of full row rank)."""
    mats, dt = _plant(P)
    nmeas, ncon = _counts(nmeas, ncon)
    text, kmats, clmats = _core.h2syn((*mats, dt), nmeas, ncon)
    r = json.loads(text)
    h2, hi = _norm(r["h2_norm"]), _norm(r["hinf_norm"])
    K = Controller(*kmats, dt, method="riccati", objective="h2", h2_norm=h2, hinf_norm=hi)
    return H2synResult(K, _ss(clmats, dt), h2, hi, _as_control=_is_control(P))


def h2hinfsyn(
    P: Any,
    nmeas: int = 1,
    ncon: int = 1,
    gamma: Optional[float] = None,
    relaxation: Optional[float] = None,
    rel_tol: float = 1e-6,
) -> H2HinfsynResult:
    """Mixed H2/H∞ design on a discrete ``P`` (``aeroctl hinfsyn --objective h2-hinf``):
    minimize ‖T_zw‖₂ subject to ‖T_zw‖∞ ≤ ``gamma``, or ≤ ``(1 + relaxation) γ_opt`` (give
    exactly one). A ``gamma`` below γ_opt raises :class:`InputError` naming ``gamma``."""
    mats, dt = _plant(P)
    nmeas, ncon = _counts(nmeas, ncon)
    for name, v in (("gamma", gamma), ("relaxation", relaxation)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float, np.floating))):
            raise InputError(f"{name} = {v!r} is not allowed: expected a number")
    text, kmats, clmats = _core.h2hinfsyn(
        (*mats, dt), nmeas, ncon,
        None if gamma is None else float(gamma),
        None if relaxation is None else float(relaxation),
        float(rel_tol),
    )
    r = json.loads(text)
    h2, hi = _norm(r["norms"]["h2_norm"]), _norm(r["norms"]["hinf_norm"])
    K = Controller(*kmats, dt, gamma=r["bound"], method="lmi" if r["source"] == "lmi" else "riccati",
                   objective="h2-hinf", h2_norm=h2, hinf_norm=hi)
    return H2HinfsynResult(
        controller=K, closed_loop=_ss(clmats, dt), h2_norm=h2, hinf_norm=hi, gamma=r["bound"],
        gamma_bracket=tuple(r["gamma_opt_bracket"]), source=r["source"], central=r["central"],
        lmi_h2_norm=r["lmi_h2_norm"], lmi_h2_bound=r["lmi_h2_bound"],
        lmi_error=r.get("lmi_error"), _as_control=_is_control(P),
    )


@dataclass(eq=False)
class HinfstructResult(_Result):
    """Fixed-order, multi-model design (``hinf::hinfstruct``, or ``hinf::h2struct`` for the
    H2 objectives): unpacks as ``K, gamma`` (MATLAB's ``[K, gamma] = hinfstruct(...)``).
    ``plants`` holds each plant's verified ``closed_loop_norm``, ``peak_frequency``,
    ``spectral_radius``, ``stability_margin`` (continuous: the relative margin
    ``-max Re λ / max |λ|``) and ``rounding`` (lti's estimate of the norm's rounding error,
    already included in ``closed_loop_norm``); ``norms`` each closed loop's verified
    ``h2_norm`` and ``hinf_norm``; ``status`` how the fixed-order H∞ search's winner stopped
    and ``converged`` whether that was a convergence test (optimality measure or relative
    decrease), not the iteration limit or a failed line search; ``h2_norm`` (``max_i``),
    ``bound`` and ``h2`` (the H2 search's starts and the fixed-order H∞ design it started
    from) for the H2 objectives; ``starts``, ``iterations`` and ``optimality`` describe the
    fixed-order H∞ search."""

    controller: Controller
    gamma: float
    plants: List[Dict[str, Any]]
    winning_start: int
    starts: List[Dict[str, Any]]
    iterations: int
    optimality: float
    status: str
    converged: bool
    notes: List[str]
    norms: List[Dict[str, float]] = field(default_factory=list)
    objective: str = "hinf"
    bound: Optional[float] = None
    h2_norm: Optional[float] = None
    h2: Optional[Dict[str, Any]] = None
    _as_control: bool = field(default=False, repr=False)

    def _items(self) -> Tuple[Any, ...]:
        return (self.controller, self.gamma)


def _plant_list(plants: Any, dt: Optional[float]) -> Tuple[List[Tuple[np.ndarray, ...]], float, bool]:
    """The matrices of one plant or a list of plants (each as :func:`_plant` takes it, or an
    ``(A, B, C, D)`` tuple with ``dt`` given), their common ``dt``, and whether they were
    python-control's."""
    one = isinstance(plants, StateSpace) or _is_control(plants) or _is_plant_tuple(plants)
    items = [plants] if one else plants
    if not isinstance(items, (list, tuple)) or len(items) == 0:
        raise InputError("plants must be a plant or a non-empty list of plants")
    mats, dts = [], []
    for i, p in enumerate(items):
        if isinstance(p, (tuple, list)) and len(p) == 4:
            if dt is None:
                raise InputError(
                    f"dt is required when plants[{i}] is an (A, B, C, D) tuple"
                )
            mats.append(tuple(_matrix(f"plants[{i}].{n}", m) for n, m in zip("ABCD", p)))
            dts.append(float(dt))
            continue
        m, d = _plant(p, f"plants[{i}]")
        mats.append(m)
        dts.append(d)
    common = float(dt) if dt is not None else dts[0]
    for i, d in enumerate(dts):
        if d != common:
            raise InputError(f"plants[{i}].dt = {d} is not allowed: expected the common dt = {common}")
    return mats, common, any(_is_control(p) for p in items)


def hinfstruct(
    plants: Any,
    order: int,
    nmeas: int = 1,
    ncon: int = 1,
    dt: Optional[float] = None,
    random_starts: int = 5,
    seed: int = 0,
    reduced_starts: bool = True,
    max_iterations: int = 1000,
    objective: str = "hinf",
    gamma: Optional[float] = None,
    relaxation: Optional[float] = None,
) -> HinfstructResult:
    """One controller of ``order`` states over the generalized plants ``plants`` (one plant
    or a list; each a ``control.StateSpace``, an :class:`StateSpace`, an ``(A, B, C, D, dt)``
    tuple, or an ``(A, B, C, D)`` tuple with ``dt`` given; all with the same ``dt``,
    ``nmeas``, ``ncon`` and signal sizes), every closed loop stable, minimizing
    ``max_i ||F_l(P_i, K)||_inf`` (``objective="hinf"``, HIFOO's nonsmooth BFGS; ``order=0``
    is static output feedback), ``max_i ||F_l(P_i, K)||_2`` (``"h2"``), or the latter
    subject to ``max_i ||F_l(P_i, K)||_inf <= gamma`` or ``<= (1 + relaxation)`` times the
    fixed-order H∞ design's γ (``"h2-hinf"``; default relaxation 0.1). ``aeroctl hinfstruct
    --objective``."""
    mats, dt_, as_control = _plant_list(plants, dt)
    nmeas, ncon = _counts(nmeas, ncon)
    for name, v in (("gamma", gamma), ("relaxation", relaxation)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float, np.floating))):
            raise InputError(f"{name} = {v!r} is not allowed: expected a number")
    if not isinstance(objective, str):
        raise InputError(f"objective = {objective!r} is not allowed: expected hinf, h2 or h2-hinf")
    text, kmats = _core.hinfstruct(
        mats, dt_, nmeas, ncon, order, random_starts, seed, reduced_starts, max_iterations,
        objective, None if gamma is None else float(gamma),
        None if relaxation is None else float(relaxation),
    )
    r = json.loads(text)
    norms = [{k: _norm(v) for k, v in n.items()} for n in r["norms"]]
    key = "hinf_norm" if objective == "hinf" else "h2_norm"
    worst = max(norms, key=lambda n: n[key]) if norms else {}
    bound = r.get("bound")
    K = Controller(*kmats, dt_, gamma=r["gamma"] if bound is None else bound,
                   method="fixed-order", objective=objective,
                   h2_norm=worst.get("h2_norm"), hinf_norm=worst.get("hinf_norm"))
    h2 = r.get("h2")
    return _from_report(HinfstructResult, r, controller=K, norms=norms, h2=h2,
                        h2_norm=None if h2 is None else _norm(h2["h2_norm"]),
                        _as_control=as_control)


@dataclass(eq=False)
class LinearizedPlant(StateSpace):
    """The aeroelastic plant of a scenario, linearized about the undeformed beam: input the
    actuator force (N) (and the disturbance load's resultant, N, with ``disturbance=True``),
    output the measured displacement (m). ``unstable_poles`` (complex: z-plane when discrete,
    s-plane in rad/s when continuous) and ``limits`` (the control channel's performance limits:
    ``sensitivity_bound``, ``complementary_bound``, ``nonminimum_phase_zeros``, ...)."""

    unstable_poles: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=complex))
    limits: Dict[str, Any] = field(default_factory=dict)
    full_order: int = 0
    error_bound: float = 0.0
    input_names: Tuple[str, ...] = ("u",)
    output_names: Tuple[str, ...] = ("y",)

    def to_control(self) -> Any:
        """A ``control.StateSpace`` with the signal names."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, self.dt,
                          inputs=list(self.input_names), outputs=list(self.output_names))


def linearize(
    scenario: Any = "flutter",
    discrete: bool = True,
    order: Optional[int] = None,
    disturbance: bool = False,
) -> LinearizedPlant:
    """The aeroelastic plant of ``scenario`` (a :class:`aeroctl.Scenario` or a built-in case
    name) as a system: the FEM linearized about the undeformed state (piston-theory stiffness
    and damping included), continuous or its exact ZOH at ``sampling.dt`` (``discrete``),
    reduced to ``order`` states by balanced truncation of its stable part with the unstable
    (flutter) part kept exactly when ``order`` is given."""
    from .pipeline import _args

    if order is not None and (isinstance(order, bool) or not isinstance(order, (int, np.integer))):
        raise InputError(f"order = {order!r} is not allowed: expected an integer >= 1 or None")
    text, mats, dt = _core.linearize(*_args(scenario), bool(discrete),
                                     None if order is None else int(order), bool(disturbance))
    r = json.loads(text)
    lim = r["limits"]
    poles = np.array([complex(re, im) for re, im in lim["unstable_poles"]], dtype=np.complex128)
    inputs = ("u", "w") if disturbance else ("u",)
    return LinearizedPlant(*mats, dt, unstable_poles=poles, limits=lim,
                           full_order=r["full_order"], error_bound=r["error_bound"],
                           input_names=inputs, output_names=("y",))
