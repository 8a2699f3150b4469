"""Type stubs of the native module ``aeroctl._core`` (see ``python/src/lib.rs``).

Checked against the built module by ``python -m mypy.stubtest aeroctl._core`` in
``python/test.sh`` (names, signatures, defaults; the allowlist says what it cannot express).

Reports cross as JSON text (``aeroctl ... --json``'s serialization); arrays as float64 numpy."""

from os import PathLike
from typing import List, Optional, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str

class ScenarioError(ValueError): ...
class InputError(ValueError): ...
class SimulationError(RuntimeError): ...
class IdentificationError(RuntimeError): ...
class SynthesisError(RuntimeError): ...
class InternalError(RuntimeError): ...

_F64 = npt.NDArray[np.float64]
_Matrices = Tuple[_F64, _F64, _F64, _F64]
_StrPath = Union[str, PathLike]

def scenario_toml(case: str, overrides: List[str]) -> str: ...
def scenario_json(case: str, overrides: List[str]) -> str: ...
def modes(case: str, overrides: List[str], count: int = 5) -> str: ...
def flutter(case: str, overrides: List[str], lambda_max: float, points: int) -> str: ...
def simulate(
    case: str,
    overrides: List[str],
    controller: Optional[Tuple[_F64, _F64, _F64, _F64, float]] = None,
    schedule: Optional[str] = None,
) -> Tuple[str, _F64, _F64, _F64, _F64]: ...
def identify(case: str, overrides: List[str]) -> Tuple[str, _F64, _F64, _F64, _F64, float]: ...
def design(
    case: str, overrides: List[str], identification: Optional[str] = None
) -> Tuple[str, _Matrices, float, _Matrices, _Matrices]: ...
def hinfsyn(
    a: _F64,
    b: _F64,
    c: _F64,
    d: _F64,
    dt: float,
    nmeas: int,
    ncon: int,
    method: str = "riccati",
    rel_tol: float = 1e-6,
    design_margin: float = 0.0,
    regularization: str = "auto",
) -> Tuple[str, _Matrices, _Matrices]: ...
def controller_read(path: _StrPath) -> Tuple[_Matrices, float, str]: ...
def controller_write(
    path: _StrPath,
    a: _F64,
    b: _F64,
    c: _F64,
    d: _F64,
    dt: float,
    gamma: Optional[float] = None,
    method: Optional[str] = None,
    interconnection: Optional[str] = None,
    objective: Optional[str] = None,
    h2_norm: Optional[float] = None,
    hinf_norm: Optional[float] = None,
) -> None: ...
def hinfstruct(
    plants: List[Tuple[_F64, _F64, _F64, _F64]],
    dt: float,
    nmeas: int,
    ncon: int,
    order: int,
    random_starts: int = 5,
    seed: int = 0,
    reduced_starts: bool = True,
    max_iterations: int = 1000,
    objective: str = "hinf",
    gamma: Optional[float] = None,
    relaxation: Optional[float] = None,
) -> Tuple[str, _Matrices]: ...
_Plant = Tuple[_F64, _F64, _F64, _F64, float]

def h2syn(plant: _Plant, nmeas: int, ncon: int) -> Tuple[str, _Matrices, _Matrices]: ...
def h2hinfsyn(
    plant: _Plant,
    nmeas: int,
    ncon: int,
    gamma: Optional[float] = None,
    relaxation: Optional[float] = None,
    rel_tol: float = 1e-6,
) -> Tuple[str, _Matrices, _Matrices]: ...
def linearize(
    case: str,
    overrides: List[str],
    discrete: bool = True,
    order: Optional[int] = None,
    disturbance: bool = False,
) -> Tuple[str, _Matrices, float]: ...
def limits(case: str, overrides: List[str], actuators: List[float], sensors: List[float]) -> str: ...
def arx(
    u: _F64,
    y: _F64,
    dt: float,
    min_order: int,
    max_order: int,
    validation: Optional[Tuple[_F64, _F64]] = None,
    select: str = "paper",
) -> str: ...
def reproduce(case: str, overrides: List[str], out_dir: _StrPath) -> str: ...
def sweep_rayon(
    case: str,
    overrides: List[str],
    grid: List[str],
    stage: str,
    jobs: int,
    max_cases: int,
    out: _StrPath,
    yes: bool = False,
) -> Tuple[int, int, Optional[str]]: ...
def run_case(
    case: str,
    overrides: List[str],
    case_overrides: List[str],
    stage_name: str = "pipeline",
    index: int = 0,
) -> str: ...
def override_spec(key: str, value: object) -> str: ...
def grid_spec(key: str, values: object) -> str: ...

@final
class SweepPlan:
    def __new__(
        cls,
        case: str,
        overrides: List[str],
        grid: List[str],
        stage_name: str = "pipeline",
        max_cases: int = 1000,
        yes: bool = False,
    ) -> "SweepPlan": ...
    def validate(self) -> None: ...
    @property
    def id(self) -> str: ...
    @property
    def header(self) -> str: ...
    @property
    def case(self) -> str: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def grid(self) -> List[str]: ...
    @property
    def stage(self) -> str: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int, /) -> List[str]: ...
    def run(self, index: int) -> str: ...
    def open(self, path: _StrPath) -> "SweepFile": ...

@final
class SweepFile:
    @property
    def next(self) -> int: ...
    @property
    def done(self) -> int: ...
    @property
    def repair_note(self) -> Optional[str]: ...
    @property
    def pending(self) -> int: ...
    def push(self, line: str) -> None: ...
    def finish(self) -> int: ...
    def close(self) -> None: ...
    def __enter__(self) -> "SweepFile": ...
    def __exit__(self, _kind: object, _value: object, _traceback: object) -> None: ...

def _panic_for_tests() -> None: ...
