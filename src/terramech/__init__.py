"""terramech: wheel–soil interaction (terramechanics) and rover mobility simulation.

Implements NASA's white paper "Terramechanics for LTV Modeling and Simulation"
(Li & Bingham, NASA JSC).  SI units and radians throughout the Python API.
"""

from . import formulas, sim
from .contact import ContactState, WheelSoilContact
from .errors import ConfigError, ParameterError, SimulationError, TerramechError
from .formulas import slip_ratio
from .resistance import WheelForces, WheelResistance
from .run import run_batch, run_scenario
from .sim.results import RunResult, load_result
from .soil import SoilParameter, soil_presets
from .study import montecarlo, sweep
from .wheel import WheelParameter

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "ContactState",
    "ParameterError",
    "RunResult",
    "SimulationError",
    "SoilParameter",
    "TerramechError",
    "WheelForces",
    "WheelParameter",
    "WheelResistance",
    "WheelSoilContact",
    "formulas",
    "sim",
    "load_result",
    "montecarlo",
    "run_batch",
    "run_scenario",
    "slip_ratio",
    "soil_presets",
    "sweep",
    "__version__",
]
