"""Scenario configuration: TOML files with units, validated, resolved and written back.

A scenario is a TOML document with the sections ``[scenario]``, ``[rover]``,
``[terrain]``, ``[controller]`` and ``[simulation]`` (see ``docs/scenarios.md``).
Every dimensional value carries its unit as a string (``mass = "700 kg"``); they are
converted to SI here, once, with :func:`terramech.units.to_si`.  Validation uses
pydantic; every error of one file is reported together, each naming the file, the
key and what is allowed (``scenario.toml [rover.drive] unknown key 'motor_torqe';
did you mean 'motor_torque'?``).

:func:`resolved_toml` writes the fully resolved config (every default filled in,
every value in SI with its unit), which reproduces the run exactly.

The package has one module a job, each depending only on those above it:

- :mod:`~terramech.config.schema`: the sections as pydantic models, values in SI;
- :mod:`~terramech.config.messages`: errors in TOML terms (section, key, unit, hint);
- :mod:`~terramech.config.checks`: :func:`validate` and the checks across keys;
- :mod:`~terramech.config.reading`: scenario names and paths, TOML files, ``--set`` overrides;
- :mod:`~terramech.config.writing`: :func:`resolved_toml`;
- :mod:`~terramech.config.builder`: :func:`build` and :func:`batch_model`, the simulator's objects.
"""

from __future__ import annotations

# the errors and the unit conversion config.py imported: importable from terramech.config as before
from ..errors import ConfigError, ParameterError, suggest
from ..units import to_si
from .builder import batch_model, build
from .checks import COM_HEIGHT_LIMIT, MASS_LIMIT, STEP_BUDGET, physical_problems, step_count, validate
from .reading import apply_overrides, builtin_scenarios, load_scenario, read_toml, scenario_path
from .schema import (
    AxleConfig,
    BrakeConfig,
    ControllerConfig,
    Count,
    DriveConfig,
    ModelConfig,
    Q,
    Ratio,
    RoverConfig,
    ScenarioConfig,
    ScenarioMeta,
    SegmentConfig,
    SimulationConfig,
    SoilZoneConfig,
    StopConfig,
    TerrainConfig,
    WheelConfig,
    _inner_model,  # with _modulus_unit and _unit_of: read by study.keys, importable here as before
    _modulus_unit,
    _unit_of,
)
from .writing import resolved_toml

__all__ = ["ScenarioConfig", "load_scenario", "builtin_scenarios", "apply_overrides", "resolved_toml",
           "scenario_path"]
