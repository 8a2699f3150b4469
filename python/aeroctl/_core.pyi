"""Type stubs of the native module ``aeroctl._core`` (see ``python/src/lib.rs``).

Reports cross as JSON text (``aeroctl ... --json``'s serialization); arrays as float64 numpy."""

from os import PathLike
from typing import List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class ScenarioError(ValueError): ...
class InputError(ValueError): ...
class SimulationError(RuntimeError): ...
class IdentificationError(RuntimeError): ...
class SynthesisError(RuntimeError): ...
class InternalError(RuntimeError): ...

F64 = npt.NDArray[np.float64]
Matrices = Tuple[F64, F64, F64, F64]
StrPath = Union[str, PathLike]

def scenario_toml(case: str, overrides: List[str]) -> str: ...
def scenario_json(case: str, overrides: List[str]) -> str: ...
def modes(case: str, overrides: List[str], count: int = 5) -> str: ...
def flutter(case: str, overrides: List[str], lambda_max: float, points: int) -> str: ...
def simulate(
    case: str,
    overrides: List[str],
    controller: Optional[Tuple[F64, F64, F64, F64, float]] = None,
) -> Tuple[str, F64, F64, F64, F64]: ...
def identify(case: str, overrides: List[str]) -> Tuple[str, F64, F64, F64, F64, float]: ...
def design(
    case: str, overrides: List[str], identification: Optional[str] = None
) -> Tuple[str, Matrices, float, Matrices]: ...
def hinfsyn(
    a: F64,
    b: F64,
    c: F64,
    d: F64,
    dt: float,
    nmeas: int,
    ncon: int,
    method: str = "riccati",
    rel_tol: float = 1e-6,
    design_margin: float = 0.0,
    regularization: str = "auto",
) -> Tuple[str, Matrices, Matrices]: ...
def arx(
    u: F64,
    y: F64,
    dt: float,
    min_order: int,
    max_order: int,
    validation: Optional[Tuple[F64, F64]] = None,
    select: str = "paper",
) -> str: ...
def reproduce(case: str, overrides: List[str], out_dir: StrPath) -> str: ...
def sweep(
    case: str,
    overrides: List[str],
    grid: List[str],
    stage: str,
    jobs: int,
    max_cases: int,
    out: StrPath,
) -> Tuple[int, int]: ...
def _panic_for_tests() -> None: ...
