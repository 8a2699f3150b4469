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
from .pipeline import (
    ArxModel,
    ArxResult,
    Controller,
    HinfsynResult,
    IdentificationResult,
    Scenario,
    SimulationResult,
    StateSpace,
    arx,
    design,
    flutter,
    grid_cases,
    hinfsyn,
    hinfstruct,
    identify,
    modes,
    read_rows,
    reproduce,
    run_case,
    simulate,
    sweep,
)

# The pipeline's names (listed once, in pipeline.__all__), then the errors.
__all__ = [
    "__version__",
    *_pipeline.__all__,
    "ScenarioError",
    "InputError",
    "SimulationError",
    "IdentificationError",
    "SynthesisError",
    "InternalError",
]
