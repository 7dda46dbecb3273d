"""terramech: wheel–soil interaction (terramechanics) and rover mobility simulation.

Implements NASA's white paper "Terramechanics for LTV Modeling and Simulation"
(Li & Bingham, NASA JSC).  SI units and radians throughout the Python API.
"""



def _quiet_start():
    """For the ``terramech`` command only: a Ctrl-C or SIGTERM while the package imports ends it quietly.

    Importing numpy and the rest takes a few tenths of a second, before the command's own
    handling (:func:`terramech.cli.main`) exists; a signal then would show Python's
    traceback.  Nothing has been read or written yet, so the process just exits, 130 for
    Ctrl-C and 143 for SIGTERM.  A program that imports the library is left alone.
    Returns the handlers to put back when the command's ``main`` starts (:func:`_end_quiet_start`).
    """
    import os
    import signal
    import sys

    command = os.path.basename(sys.argv[0] if sys.argv else "") == "terramech"
    orig = getattr(sys, "orig_argv", [])
    module = "-m" in orig and orig.index("-m") + 1 < len(orig) and orig[orig.index("-m") + 1] == "terramech"
    if not (command or module):
        return {}

    def stop(signum, frame):
        name = "interrupted" if signum == signal.SIGINT else f"stopped by {signal.Signals(signum).name}"
        os.write(2, f"terramech: {name}\n".encode())
        os._exit(128 + signum)

    previous = {}
    for signum in (signal.SIGINT, getattr(signal, "SIGTERM", None)):
        if signum is not None and signal.getsignal(signum) is not signal.SIG_IGN:
            try:
                previous[signum] = signal.signal(signum, stop)
            except ValueError:       # not the main thread
                pass
    return previous


_previous_handlers = _quiet_start()

from . import formulas, sim
from ._version import __version__  # noqa: E402
from .contact import ContactState, WheelSoilContact
from .errors import ConfigError, ParameterError, SimulationError, TerramechError
from .formulas import slip_ratio
from .gradeability import GradeabilityResult, gradeability
from .models import WheelModel
from .plotting import plot_result
from .resistance import WheelForces, WheelResistance
from .rig import RigResult, rig
from .run import run_batch, run_scenario
from .sim.results import RunResult, load_result
from .soil import SoilParameter, soil_presets
from .study import montecarlo, sweep
from .wheel import WheelParameter
from .wong_reece import WongReeceForces, WongReeceResistance


def _restore(previous):
    import signal

    for signum, handler in previous.items():
        signal.signal(signum, handler)


def _end_quiet_start():
    """Put back the handlers the command's import guard replaced; :func:`terramech.cli.main` calls it first.

    The guard stays on past this package's own imports: the command still imports
    ``terramech.cli`` and its modules after them, and a signal then would show a traceback too.
    """
    global _quiet_handlers
    _restore(_quiet_handlers)
    _quiet_handlers = {}


_quiet_handlers = _previous_handlers       # empty unless this is the terramech command
del _previous_handlers

__all__ = [
    "ConfigError",
    "ContactState",
    "GradeabilityResult",
    "ParameterError",
    "RigResult",
    "RunResult",
    "SimulationError",
    "SoilParameter",
    "WheelModel",
    "WongReeceForces",
    "WongReeceResistance",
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
