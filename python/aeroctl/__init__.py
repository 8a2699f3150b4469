"""aeroctl: low-order H2/H∞ controller design for aeroelastic vibration suppression.

Python bindings of the Rust pipeline (nonlinear cantilever-beam FEM with piston theory, ARX
identification, discrete H∞ synthesis, sampled-data validation) with numpy arrays in and out,
and :mod:`aeroctl.plot`, which redraws every figure of the paper from a ``reproduce`` folder.

>>> import aeroctl
>>> sc = aeroctl.Scenario.builtin("harmonic").with_(beam__elements=20)
>>> K = aeroctl.design(sc)                     # identify + H∞ design
>>> t, y, u = aeroctl.simulate(sc, controller=K)
"""

from ._core import (
    IdentificationError,
    InputError,
    InternalError,
    ScenarioError,
    SimulationError,
    SynthesisError,
    __version__,
)
from . import pipeline as _pipeline
from . import synthesis as _synthesis
from . import systems as _systems
from .pipeline import (
    ArxModel,
    ArxResult,
    IdentificationResult,
    Scenario,
    SimulationResult,
    arx,
    design,
    flutter,
    limits,
    grid_cases,
    identify,
    modes,
    read_rows,
    reproduce,
    run_case,
    simulate,
    sweep,
)
from .synthesis import (
    H2HinfsynResult,
    H2synResult,
    HinfstructResult,
    HinfsynResult,
    LinearizedPlant,
    h2hinfsyn,
    h2syn,
    hinfstruct,
    hinfsyn,
    linearize,
)
from .systems import Controller, StateSpace

# The modules' names (each listed once, in its own __all__), then the errors.
__all__ = [
    "__version__",
    *_systems.__all__,
    *_pipeline.__all__,
    *_synthesis.__all__,
    "ScenarioError",
    "InputError",
    "SimulationError",
    "IdentificationError",
    "SynthesisError",
    "InternalError",
]
