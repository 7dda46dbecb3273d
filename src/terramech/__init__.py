"""terramech: wheel–soil interaction (terramechanics) and rover mobility simulation.

Implements NASA's white paper "Terramechanics for LTV Modeling and Simulation"
(Li & Bingham, NASA JSC).  SI units and radians throughout the Python API.
"""

from . import formulas, sim
from .contact import ContactState, WheelSoilContact
from .errors import ConfigError, ParameterError, SimulationError, TerramechError
from .formulas import slip_ratio
from .gradeability import GradeabilityResult, gradeability
from .plotting import plot_result
from .resistance import WheelForces, WheelResistance
from .rig import RigResult, rig
from .run import run_batch, run_scenario
from .sim.results import RunResult, load_result
from .soil import SoilParameter, soil_presets
from .study import montecarlo, sweep
from .wheel import WheelParameter

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "ContactState",
    "GradeabilityResult",
    "ParameterError",
    "RigResult",
    "RunResult",
    "SimulationError",
    "SoilParameter",
    "TerramechError",
    "WheelForces",
    "WheelParameter",
    "WheelResistance",
    "WheelSoilContact",
    "formulas",
    "gradeability",
    "sim",
    "load_result",
    "montecarlo",
    "plot_result",
    "rig",
    "run_batch",
    "run_scenario",
    "slip_ratio",
    "soil_presets",
    "sweep",
    "__version__",
]
