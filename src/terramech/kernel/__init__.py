"""The compiled simulation core: the rover's whole time loop on floats, with numba, one concern a module.

==================  ================================================================
module              what it holds
==================  ================================================================
``layout``          the packed arrays' columns and the codes the kernel writes
``white_paper``     the white paper's wheel law (eqs. 7-27), and its part in a step
``wong_reece``      the Wong-Reece wheel law, and its part in a step
``wheel_law``       both laws over arrays of wheels, for a host with its own dynamics
``slip``            the regularised slip and the sign function
``terrain``         the path's table look-ups: slope, pitch, elevation, zones
``loads``           axle loads of the sprung chassis, with lift-off
``control``         the drive's torque-speed line, stops, PI control and brakes
``step``            one implicit step: observe, control, loads, soil, solve, torques, regimes
``loop``            one rover's time loop: step, check, commit, sums, record, events
``batch``           the entry points, one compiled loop per wheel law, serial and parallel
``_cache``          numba's on-disk cache, keyed by the text of every module above
==================  ================================================================

Each wheel law is a scalar transcription of its numpy model (:mod:`terramech.formulas`,
:class:`terramech.WongReeceResistance`) in the same operation order; the numpy steps of
:mod:`terramech.sim.dynamics` and :mod:`terramech.sim.wong_reece_step` are the references
the kernel's step is tested against, one step at a time.  Parameters travel as packed
float arrays (see :mod:`terramech.sim.batch`, which builds them; :mod:`.layout` names
their columns).  A failure inside the kernel (a state that became non-finite) is a
status code in the rover's state that Python turns into
:class:`terramech.SimulationError`.
"""

from __future__ import annotations

# _cache first: its locator must be in place before anything compiles
from . import _cache, layout  # noqa: F401
from .batch import rovers_by_model, run_chunk, run_serial, run_white_paper, run_wong_reece, step_once
from .control import drive_line, drive_line_slope
from .layout import *  # noqa: F403  (the packed arrays' columns, by name)
from .loads import axle_loads
from .slip import regularised_slip
from .wheel_law import load_from_sinkage, wheel_law
from .white_paper import bracket_and_slope, shear_factor, wheel_forces
from .wong_reece import MAX_NODES, N_WRF, wr_shear, wr_wheel

__all__ = ["rovers_by_model", "run_chunk", "run_serial", "run_white_paper", "run_wong_reece", "step_once",
           "drive_line", "drive_line_slope", "axle_loads", "regularised_slip", "bracket_and_slope", "shear_factor",
           "wheel_forces", "wheel_law", "load_from_sinkage", "MAX_NODES", "N_WRF", "wr_shear", "wr_wheel",
           *layout.__all__]
