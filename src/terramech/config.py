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
"""

from __future__ import annotations

import copy
import functools
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

import pydantic
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    field_validator,
    model_validator,
)

from .errors import ConfigError, ParameterError, suggest
from .units import to_si

__all__ = ["ScenarioConfig", "load_scenario", "builtin_scenarios", "apply_overrides", "resolved_toml",
           "scenario_path"]

_UNIT_KEY = "terramech_unit"


def Q(unit: str, **constraints):  # noqa: N802 - reads as a type: Q("m")
    """A float field written with a unit in the file and held in SI (``unit``)."""

    def convert(value):
        if isinstance(value, (int, float)) and not isinstance(value, bool) and unit in ("", "rad"):
            return float(value) if unit == "" else _bare_angle(value)
        return _si(value, unit)

    return Annotated[float, BeforeValidator(convert), Field(json_schema_extra={_UNIT_KEY: unit}, **constraints)]


def _si(value, unit: str) -> float:
    """``to_si`` with its error as the ValueError pydantic reports (the key is named by the caller)."""
    try:
        return to_si(value, unit, field="value")
    except ParameterError as error:
        raise ValueError(str(error).removeprefix("value = ").removeprefix("value ")) from None


def _bare_angle(value):
    raise ValueError(f"{value!r} has no unit; angles need one, e.g. \"{value} deg\"")


def _finite(value: float) -> float:
    if not math.isfinite(value):
        raise ValueError("must be a finite number")
    return value


# strict: TOML has real numbers, so "0.05" (a string) or true (a bool) is a mistake, not a number
Ratio = Annotated[float, Field(strict=True), AfterValidator(_finite)]
Count = StrictInt  # 3, not 3.0, "3" or true


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ScenarioMeta(_Section):
    name: str
    description: str = ""
    sources: list[str] = []


class WheelConfig(_Section):
    diameter: Q("m", gt=0)
    width: Q("m", gt=0)
    rolling_coefficient: Annotated[Ratio, Field(ge=0, le=1)]
    braked_rolling_coefficient: Annotated[Ratio, Field(ge=0, le=1)]
    grouser_count: Annotated[Count, Field(ge=0)] = 0
    grouser_height: Q("m", ge=0) = 0.0
    inertia: Q("kg*m^2", gt=0)


class DriveConfig(_Section):
    motor_torque: Q("N*m", ge=0)
    gear_ratio: Annotated[Ratio, Field(gt=0)]
    max_motor_speed: Q("rad/s", gt=0)
    efficiency: Annotated[Ratio, Field(gt=0, le=1)]
    rated_power: Q("W", gt=0) | None = None     # continuous mechanical output; absent: no power limit


class BrakeConfig(_Section):
    torque: Q("N*m", ge=0)


class AxleConfig(_Section):
    position: Q("m")
    wheels: Annotated[Count, Field(ge=1)] = 2
    driven: StrictBool = True
    suspension_stiffness: Q("N/m", gt=0) = 1.0e5
    wheel: WheelConfig | None = None
    drive: DriveConfig | None = None
    brake: BrakeConfig | None = None


class RoverConfig(_Section):
    name: str = ""
    mass: Q("kg", gt=0)
    com_position: Q("m")
    com_height: Q("m", ge=0)
    gravity: Q("m/s^2", gt=0)
    wheel: WheelConfig
    drive: DriveConfig
    brake: BrakeConfig
    axles: Annotated[list[AxleConfig], Field(min_length=2)]
    notes: list[str] = []


class SegmentConfig(_Section):
    length: Q("m", gt=0)
    slope: Q("rad", gt=-math.pi / 3, lt=math.pi / 3)


class SoilZoneConfig(_Section):
    start: Q("m", ge=0) = 0.0
    preset: str | None = None
    n: Annotated[Ratio, Field(gt=0, lt=3)] | None = None
    k_c: str | int | float | None = None      # unit N/m^(n+1), checked by _modulus_with_unit
    k_phi: str | int | float | None = None    # unit N/m^(n+2)
    cohesion: Q("Pa", ge=0) | None = None
    friction_angle: Q("rad", ge=0, lt=math.pi / 2) | None = None
    unit_weight: Q("N/m^3", gt=0) | None = None
    shear_modulus: Q("m", gt=0) | None = None
    source: str = ""

    @field_validator("k_c", "k_phi")
    @classmethod
    def _modulus_with_unit(cls, raw, info):
        """k_c and k_phi carry their unit, N/m^(n+1) and N/m^(n+2), with n of the zone or its preset."""
        if raw is None:
            return raw
        from .soil import soil_presets

        n = info.data.get("n")
        preset = soil_presets().get(info.data.get("preset") or "")
        if n is None and preset is not None:
            n = preset.n
        if n is None:  # n missing or invalid: reported on its own; a bare number is wrong for any n
            if isinstance(raw, (int, float)):
                power = "n+1" if info.field_name == "k_c" else "n+2"
                raise ValueError(f"{raw!r} has no unit; write it with its unit N/m^({power})")
            return raw
        _si(raw, _modulus_unit(info.field_name, n))
        return raw  # kept as written: resolved_toml writes it back unchanged

    @model_validator(mode="after")
    def _preset_or_values(self):
        from .soil import soil_presets

        presets = soil_presets()
        if self.preset is not None and self.preset not in presets:
            raise ValueError(f"unknown soil preset {self.preset!r}{suggest(self.preset, presets)}")
        if self.preset is None:
            missing = [k for k in ("n", "k_c", "k_phi", "cohesion", "friction_angle", "unit_weight",
                                   "shear_modulus") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"a soil zone without 'preset' needs every value; missing {missing}")
        return self

    def soil_values(self) -> dict:
        """SoilParameter keyword arguments in SI (preset values, then the zone's own)."""
        from .soil import soil_presets

        values: dict[str, Any] = {}
        if self.preset is not None:
            p = soil_presets()[self.preset]
            values = dict(k_c=p.k_c, k_phi=p.k_phi, n=p.n, cohesion=p.cohesion, friction_angle=p.friction_angle,
                          unit_weight=p.unit_weight, shear_modulus=p.shear_modulus, name=p.name, source=p.source)
        for key in ("n", "cohesion", "friction_angle", "unit_weight", "shear_modulus"):
            if getattr(self, key) is not None:
                values[key] = getattr(self, key)
        n = values["n"]
        for key in ("k_c", "k_phi"):
            raw = getattr(self, key)
            if raw is not None:
                values[key] = to_si(raw, _modulus_unit(key, n), field=key)
        if self.source:
            values["source"] = self.source
        return values


def _modulus_unit(key: str, n: float) -> str:
    """``N/m^2.2``: the unit of k_c (``n + 1``) or k_phi (``n + 2``), the exponent in full (not rounded)."""
    power = n + (1.0 if key == "k_c" else 2.0)
    return f"N/m^{int(power)}" if power.is_integer() else f"N/m^{power!r}"


def _absolute(path: str) -> str:
    """A file named in a config, as an absolute path (a resolved config.toml runs from any directory)."""
    return str(Path(path).expanduser().resolve())


class RouteConfig(_Section):
    """A route across the site: a file (GeoJSON, CSV, TOML) or inline waypoints in the map's metres."""

    name: str | None = None
    file: Annotated[str, AfterValidator(_absolute)] | None = None
    waypoints: Annotated[list[tuple[float, float]], Field(min_length=2)] | None = None

    @model_validator(mode="after")
    def _file_or_waypoints(self):
        if (self.file is None) == (self.waypoints is None):
            raise ValueError("give exactly one of 'file' (GeoJSON, CSV or TOML) or 'waypoints' ([[x, y], ...] in m)")
        return self


class FieldConfig(_Section):
    """Which realisation of the site's random soil fields to drive on (default: the class values)."""

    seed: Annotated[StrictInt, Field(ge=0)]
    realisation: Annotated[StrictInt, Field(ge=0)]
    spacing: Q("m", gt=0) = 5.0


def _routes(value):
    """``route = "a.geojson"``, one table or a list of them: always a list of route tables."""
    if isinstance(value, str):
        return [{"file": value}]
    if isinstance(value, dict):
        return [value]
    return value


class TerrainConfig(_Section):
    segments: list[SegmentConfig] | None = None
    profile: list[tuple[Q("m"), Q("m")]] | None = None
    soil: Annotated[list[SoilZoneConfig], Field(min_length=1)] | None = None
    # a site map and routes across it, in place of segments/profile and soil (terramech.maps)
    site: Annotated[str, AfterValidator(_absolute)] | None = None
    route: Annotated[list[RouteConfig], BeforeValidator(_routes), Field(min_length=1)] | None = None
    drive: str | None = None
    field: FieldConfig | None = None
    spacing: Q("m", gt=0) | None = None

    @model_validator(mode="after")
    def _one_profile(self):
        if self.site is not None or self.route is not None:
            return self._site_and_route()
        if self.soil is None:
            raise ValueError("give the soil zones ([[terrain.soil]]), or a site map and a route (site, route)")
        if (self.segments is None) == (self.profile is None):
            raise ValueError("give exactly one of 'segments' (lengths and slopes) or 'profile' "
                             "([distance, elevation] pairs)")
        return self

    def _site_and_route(self):
        if self.site is None or self.route is None:
            raise ValueError("a site map needs a route across it and a route needs a site: give both site = "
                             "\"site.toml\" and route = ...")
        given = [k for k in ("segments", "profile", "soil") if getattr(self, k) is not None]
        if given:
            raise ValueError(f"with a site map the route gives the profile and the site's classes the soil; remove "
                             f"{', '.join(given)}")
        names = [r.name or f"route {i}" for i, r in enumerate(self.route)]
        if len(set(names)) != len(names):
            raise ValueError(f"route names must differ (got {names})")
        if self.drive is not None and self.drive not in names:
            raise ValueError(f"drive = {self.drive!r} is not a route name{suggest(self.drive, names)}; routes: "
                             f"{', '.join(names)}")
        return self

    def points(self) -> tuple[list[float], list[float]]:
        """Horizontal distances and elevations of the profile. [m]"""
        if self.profile is not None:
            return [p[0] for p in self.profile], [p[1] for p in self.profile]
        d, z = [0.0], [0.0]
        for seg in self.segments:
            d.append(d[-1] + seg.length * math.cos(seg.slope))
            z.append(z[-1] + seg.length * math.sin(seg.slope))
        return d, z


class StopConfig(_Section):
    position: Q("m", ge=0)
    duration: Q("s", ge=0)


class ControllerConfig(_Section):
    kp: Q("N*m*s/m", ge=0)
    ki: Q("N*m/m", ge=0)
    hold_speed: Q("m/s", ge=0) = 0.05
    target_speed: Q("m/s", ge=0) | None = None
    speed_profile: list[tuple[Q("m"), Q("m/s", ge=0)]] | None = None
    stops: list[StopConfig] = []

    @model_validator(mode="after")
    def _one_target(self):
        if (self.target_speed is None) == (self.speed_profile is None):
            raise ValueError("give exactly one of 'target_speed' or 'speed_profile' ([distance, speed] pairs)")
        return self


class SimulationConfig(_Section):
    time_step: Q("s", gt=0, le=0.05) = 0.01
    time_limit: Q("s", gt=0) = 1200.0
    stuck_time: Q("s", gt=0) = 5.0
    stuck_speed: Q("m/s", gt=0) = 0.01
    record_every: Annotated[Count, Field(ge=1)] = 1
    slip_speed_floor: Q("m/s", gt=0) = 0.01
    newton_tolerance: Q("m/s", gt=0, le=1e-3) = 1e-9
    newton_max_iterations: Annotated[Count, Field(ge=1, le=1000)] = 30


class ModelConfig(_Section):
    """``[model]``: the wheel-soil model and its options (terramech.models.WheelModel).

    After validation every option of the chosen model holds a value (its default where the
    file gives none) and those of the other model are None.
    """

    wheel: str = "white-paper"
    bulldozing: StrictBool | None = None          # white paper only (default true)
    a0: Ratio | None = None                       # Wong-Reece only, from here on
    a1: Ratio | None = None
    rear_angle: Q("rad", gt=-math.pi / 2, le=0) | None = None
    sinkage_exponent_slope: Ratio | None = None
    lyasko: StrictBool | None = None
    grouser_factor: Annotated[Ratio, Field(ge=0, le=1)] | None = None

    @model_validator(mode="after")
    def _options_of_the_model(self):
        from .models import MODEL_NAMES, WONG_REECE, WONG_REECE_OPTIONS

        if self.wheel not in MODEL_NAMES:
            raise ValueError(f"unknown wheel model {self.wheel!r}{suggest(self.wheel, MODEL_NAMES)}; "
                             f"allowed: {', '.join(repr(m) for m in MODEL_NAMES)}")
        if self.wheel == WONG_REECE and self.bulldozing is not None:
            raise ValueError("'bulldozing' is an option of the white paper's model; the Wong-Reece model's "
                             "resistance is the normal stress on the rim, which has no separate bulldozing term")
        if self.wheel != WONG_REECE:
            given = [k for k in WONG_REECE_OPTIONS if getattr(self, k) is not None]
            if given:
                raise ValueError(f"{', '.join(repr(k) for k in given)} apply to wheel = \"wong-reece\" only "
                                 f"(this scenario's model is {self.wheel!r})")
        # every option of the chosen model filled in with its default: a resolved file reproduces the run
        for name, value in self.wheel_model().options().items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)    # frozen: set once, while validating
        return self

    def wheel_model(self):
        """The :class:`terramech.models.WheelModel` of this section (defaults filled in)."""
        from .models import WheelModel

        given = {k: v for k, v in self.model_dump().items() if v is not None}
        return WheelModel(**given)


class ScenarioConfig(_Section):
    scenario: ScenarioMeta
    rover: RoverConfig
    terrain: TerrainConfig
    controller: ControllerConfig
    model: ModelConfig = ModelConfig()
    simulation: SimulationConfig = SimulationConfig()


# --------------------------------------------------------------------------- loading


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names and their TOML files."""
    return dict(_builtin_scenarios())


@functools.cache
def _builtin_scenarios() -> dict[str, Path]:
    folder = resources.files("terramech.data") / "scenarios"
    return {Path(p.name).stem: Path(str(p)) for p in sorted(folder.iterdir(), key=lambda p: p.name)
            if p.name.endswith(".toml")}


def scenario_path(name_or_path: str) -> Path:
    """The TOML file of a built-in scenario name or a path."""
    builtin = builtin_scenarios()
    if name_or_path in builtin:
        return builtin[name_or_path]
    path = Path(name_or_path)
    if path.is_dir() and (path / "config.toml").is_file():
        return path / "config.toml"
    if path.is_file():
        return path
    known = f"built-in: {', '.join(builtin)}"
    if path.suffix == ".toml" or len(path.parts) > 1:
        message = f"no such file ({known})" if not path.is_dir() else \
            f"a directory without config.toml, not a scenario ({known})"
    else:
        message = f"no built-in scenario or file of this name{suggest(name_or_path, builtin)} ({known})"
    raise ConfigError([message], source=name_or_path)


def apply_overrides(data: dict, overrides: list[str], source: str = "command line") -> dict:
    """Apply ``KEY=VALUE`` overrides (dotted keys, list indices as numbers) to a raw config dict.

    VALUE is read as a TOML value (``"5 ms"``, ``3``, ``true``, ``[1, 2]``), or taken as a
    string if it is not one (``5 ms``, as the shell passes ``--set k="5 ms"``).  Missing
    tables are created; unknown keys are left for :func:`validate` to report.
    """
    errors = []
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            errors.append(f"--set {item!r}: expected KEY=VALUE, e.g. simulation.time_step=\"5 ms\"")
            continue
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        parts = key.strip().split(".")
        node = data
        for i, part in enumerate(parts):
            where = ".".join(parts[:i]) or "top level"
            last = i == len(parts) - 1
            if isinstance(node, list):
                if not (part.isdigit() and int(part) < len(node)):
                    errors.append(f"--set {key}: [{where}] is a list of {len(node)}; "
                                  f"'{part}' is not an index 0 to {len(node) - 1}")
                    break
                part = int(part)
            elif not isinstance(node, dict):
                errors.append(f"--set {key}: [{where}] is a value ({node!r}), not a table")
                break
            if last:
                if parts == ["model", "wheel"] and isinstance(node, dict) and node.get("wheel", "white-paper") != value:
                    _drop_other_models_options(node, value)
                node[part] = value
            else:
                node = node.setdefault(part, {}) if isinstance(node, dict) else node[part]
    if errors:
        raise ConfigError(errors, source=source)
    return data


def _drop_other_models_options(model_table: dict, wheel) -> None:
    """A ``--set model.wheel=...`` that changes the model drops the options of the model it leaves.

    A resolved ``config.toml`` lists every option of its model (``bulldozing = true`` for
    the white paper's); switching the model must not carry them over, where they would be
    refused as options of the other model.  Options set by later ``--set`` items stay.
    """
    from .models import WONG_REECE, WONG_REECE_OPTIONS

    leaving = ("bulldozing",) if wheel == WONG_REECE else WONG_REECE_OPTIONS
    for key in leaving:
        model_table.pop(key, None)


def load_scenario(name_or_path: str, overrides: list[str] = ()) -> tuple[ScenarioConfig, str]:
    """Read, override and validate a scenario; returns (config, label used in messages)."""
    path = scenario_path(name_or_path)
    label = path.name if path.parent.name == "scenarios" else str(path)
    try:
        stamp = _stamp(path)
    except OSError as error:
        raise ConfigError([f"cannot read: {error.strerror or error}"], source=label) from None
    data = copy.deepcopy(_parsed_toml(path, *stamp, label))
    _paths_beside(data, path.parent)
    data = apply_overrides(data, list(overrides), source=label)
    return validate(data, label), label


def _paths_beside(data: dict, folder: Path) -> None:
    """A site map's and route files' relative paths are relative to the scenario file that names them."""
    terrain = data.get("terrain")
    if not isinstance(terrain, dict):
        return
    if isinstance(terrain.get("site"), str):
        terrain["site"] = str(folder / Path(terrain["site"]).expanduser())
    routes = terrain.get("route")
    if isinstance(routes, str):
        terrain["route"] = str(folder / Path(routes).expanduser())
    for route in routes if isinstance(routes, list) else [routes] if isinstance(routes, dict) else []:
        if isinstance(route, dict) and isinstance(route.get("file"), str):
            route["file"] = str(folder / Path(route["file"]).expanduser())


def _stamp(path: Path) -> tuple:
    """What identifies a file's content for the parse cache: modification time and size."""
    stat = path.stat()
    return stat.st_mtime_ns, stat.st_size


@functools.lru_cache(maxsize=64)
def _parsed_toml(path: Path, mtime_ns: int, size: int, label: str) -> dict:
    """The parsed TOML of ``path`` (cached by content stamp: a batch reads one scenario a thousand times)."""
    return read_toml(path, label)


def read_toml(path: Path, label: str | None = None) -> dict:
    """A TOML file as a dict; UTF-8 with or without a byte-order mark, else a ConfigError naming the byte."""
    label = str(path) if label is None else label
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise ConfigError([f"cannot read: {error.strerror or error}"], source=label) from None
    try:
        text = raw.decode("utf-8-sig")  # a BOM (as some Windows editors write) is not part of the TOML
    except UnicodeDecodeError as error:
        before = raw[:error.start]
        line = before.count(b"\n") + 1
        column = error.start - (before.rfind(b"\n") + 1) + 1
        raise ConfigError([f"not UTF-8 text: byte 0x{raw[error.start]:02x} at byte offset {error.start} "
                           f"(line {line}, column {column}); save the file as UTF-8"], source=label) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError([f"not valid TOML: {error}"], source=label) from None


def validate(data: dict, label: str = "config") -> ScenarioConfig:
    """A :class:`ScenarioConfig` from a raw dict, or a ConfigError listing every problem.

    Two passes: each key on its own (types, units, ranges), then the checks that need
    several keys at once (:func:`physical_problems`: axle spacing, step count, ...).
    """
    try:
        config = ScenarioConfig.model_validate(data)
    except pydantic.ValidationError as error:
        raise ConfigError([_message(e, data) for e in error.errors()], source=label) from None
    problems = physical_problems(config)
    if problems:
        raise ConfigError(problems, source=label)
    return config


def _model_at(loc) -> type[BaseModel] | None:
    """The pydantic model class that holds the last key of ``loc``."""
    model: Any = ScenarioConfig
    for part in loc[:-1]:
        if isinstance(part, int) or model is None:
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        model = _inner_model(field.annotation)
    return model


def _inner_model(annotation):
    import typing

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _inner_model(arg)
        if found is not None:
            return found
    return None


_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="), "less_than": ("lt", "<"),
           "less_than_equal": ("le", "<=")}


def _unit_at(loc) -> str | None:
    """The unit of the value at ``loc`` (a field, or one element of a ``[distance, speed]`` pair)."""
    if loc and isinstance(loc[-1], int) and len(loc) >= 3:  # element of a tuple inside a list
        model = _model_at(loc[:-2])
        field = model.model_fields.get(str(loc[-3])) if model else None
        units = _tuple_units(field) if field else []
        return units[loc[-1]] if loc[-1] < len(units) else None
    model = _model_at(loc)
    field = model.model_fields.get(str(loc[-1])) if model and loc else None
    return _unit_of(field) if field else None


def _bound(value: float, unit: str | None) -> str:
    text = f"{value:.6g}"
    if unit == "rad":
        return f"{text} rad ({math.degrees(value):.6g} deg)"
    return f"{text} {unit.replace('*', ' ')}".rstrip() if unit else text


def _message(error: dict, data: dict) -> str:
    loc = [p for p in error["loc"] if not (isinstance(p, str) and (p.startswith("function-") or p in
                                                                     ("str", "float", "int", "list")))]
    keys = [str(p) for p in loc]
    section = ".".join(keys[:-1]) or "top level"
    key = keys[-1] if keys else ""
    kind = error["type"]
    if kind == "extra_forbidden":
        model = _model_at(loc)
        if model is None:
            return f"[{section}] unknown key '{key}'"
        hint = suggest(key, model.model_fields) or f"; allowed: {', '.join(model.model_fields)}"
        return f"[{section}] unknown key '{key}'{hint}"
    if kind == "missing":
        unit = _unit_at(loc)
        needs = f" (a quantity in {unit.replace('*', ' ')}, e.g. {key} = \"1 {unit.replace('*', ' ')}\")" \
            if unit else ""
        return f"[{section}] missing required key '{key}'{needs}"
    message = error["msg"].removeprefix("Value error, ")
    if kind in _BOUNDS:
        # pydantic compares the SI value: say so, with the unit, so "5 ms" vs "0.05" is not a riddle
        name, op = _BOUNDS[kind]
        unit = _unit_at(loc)
        message = f"must be {op} {_bound(float(error['ctx'][name]), unit)}"
    if error["type"] == "value_error" and error.get("input") is not None and isinstance(error["input"], dict):
        return f"[{'.'.join(keys) or 'top level'}] {message}"
    shown = error.get("input")
    return f"[{section}] {key} = {shown!r}: {message}"


# --------------------------------------------------------------------------- checks across keys

# A run advances one time step at a time; 1e8 steps take about a day at the present ~1 ms a
# step.  More is a typo ("1 us" for "1 ms") or a limit in the wrong unit, not a plan.
STEP_BUDGET = 10**8
# Heavier than any wheeled vehicle: the largest mining trucks weigh about 800 t loaded.
MASS_LIMIT = 1.0e6
# A centre of mass 10 m up is taller than any wheeled vehicle (a 400 t mining truck is ~7 m tall).
COM_HEIGHT_LIMIT = 10.0


# Plausible ranges of values the simulation multiplies together: outside them a value is a
# unit slip or a typo, and the chassis balance or the drive overflows (NaN within a step).
# (key, unit, low, high, why)
_PLAUSIBLE = {
    "gravity": ("m/s^2", 1e-5, 30.0, "from small asteroids (about 1e-4 m/s^2) to Jupiter's 24.8 m/s^2"),
    "motor_torque": ("N m", 0.0, 1e6, "stall torques of traction motors are below about 1e5 N m"),
    "gear_ratio": ("", 0.0, 1e5, "multi-stage gearboxes reach about 1e4:1"),
    "max_motor_speed": ("rad/s", 0.0, 1e5, "about 1e6 rpm; the fastest motors run at about 1e4 rad/s"),
    "rated_power": ("W", 0.0, 1e7, "the largest vehicle wheel motors are rated about 1e6 W"),
    "torque": ("N m", 0.0, 1e7, "brake torques of the largest vehicles are about 1e6 N m"),
    "inertia": ("kg m^2", 1e-7, 1e6, "a micro-rover wheel has about 1e-5 kg m^2, a mining-truck wheel 1e5"),
    "suspension_stiffness": ("N/m", 1.0, 1e10, "vehicle suspensions are 1e4 to 1e7 N/m"),
}


def _plausible(section: str, model: BaseModel) -> list[str]:
    problems = []
    for key in _PLAUSIBLE.keys() & type(model).model_fields.keys():
        unit, low, high, why = _PLAUSIBLE[key]
        value = getattr(model, key)
        if value is not None and not low <= value <= high:
            problems.append(f"[{section}] {key} = {_q(value, unit).strip()} is outside the plausible range "
                            f"{low:g} to {high:g} {unit}".rstrip() + f" ({why}); check the unit")
    return problems


def step_count(simulation: SimulationConfig) -> float:
    """``time_limit / time_step`` as a float (inf when it overflows; never an OverflowError)."""
    ratio = simulation.time_limit / simulation.time_step  # floats: overflow gives inf, not an exception
    return ratio if math.isfinite(ratio) else math.inf


def physical_problems(config: ScenarioConfig) -> list[str]:
    """What is impossible or implausible in a config whose keys are each valid, in TOML terms.

    Axle spacing against wheel size, a driven axle, plausible mass and centre-of-mass
    height, the time step against the time limit and the step budget, the recording's
    size, and the soil values the library itself checks (k_phi range, values a preset lacks).
    """
    problems = []
    r, sim = config.rover, config.simulation
    if r.mass > MASS_LIMIT:
        problems.append(f"[rover] mass = {_q(r.mass, 'kg')}: above {_q(MASS_LIMIT, 'kg')} (1000 t), heavier "
                        "than any wheeled vehicle (the largest mining trucks weigh about 800 t loaded); "
                        "check the unit")
    if r.com_height > COM_HEIGHT_LIMIT:
        problems.append(f"[rover] com_height = {_q(r.com_height, 'm')}: above {_q(COM_HEIGHT_LIMIT, 'm')}, "
                        "higher than on any wheeled vehicle; it is the height of the centre of mass above "
                        "the ground (the LRV's is about 0.55 m)")
    problems += _plausible("rover", r) + _plausible("rover.wheel", r.wheel) + _plausible("rover.drive", r.drive)
    problems += _plausible("rover.brake", r.brake)
    for i, a in enumerate(r.axles):
        problems += _plausible(f"rover.axles.{i}", a)
        for part in ("wheel", "drive", "brake"):
            if getattr(a, part) is not None:
                problems += _plausible(f"rover.axles.{i}.{part}", getattr(a, part))
    problems += _wheel_problems("rover.wheel", r.wheel)
    for i, a in enumerate(r.axles):
        if a.wheel is not None:
            problems += _wheel_problems(f"rover.axles.{i}.wheel", a.wheel)
    positions = [a.position for a in r.axles]
    if not min(positions) <= r.com_position <= max(positions):
        problems.append(f"[rover] com_position = {_q(r.com_position, 'm')} is outside the wheelbase "
                        f"({_q(min(positions), 'm')} to {_q(max(positions), 'm')}, from rover.axles position): "
                        "the rover would tip over; both are measured from the rear axle, positive forward")
    axles = sorted(enumerate(r.axles), key=lambda item: item[1].position)
    for (i, a), (j, b) in zip(axles, axles[1:]):
        da, db = (a.wheel or r.wheel).diameter, (b.wheel or r.wheel).diameter
        gap = b.position - a.position
        if gap < 0.5 * (da + db):
            where = "rover.wheel" if a.wheel is None and b.wheel is None else f"rover.axles.{i}/{j}.wheel"
            problems.append(
                f"[rover.axles] axles {i} and {j} are {_q(gap, 'm')} apart, less than their wheels' radii "
                f"together ({_q(0.5 * (da + db), 'm')}, diameter {_q(da, 'm')} and {_q(db, 'm')} in [{where}]): "
                "the wheels would overlap; move rover.axles.N.position apart or use smaller wheels")
    if not any(a.driven for a in r.axles):
        problems.append("[rover.axles] no axle is driven (every axle has driven = false): the rover cannot move "
                        "and the run would last its whole time limit; set driven = true on an axle (to study a "
                        "rover coasting without drive torque, keep it driven and set rover.drive.motor_torque = "
                        "\"0 N m\")")
    steps = step_count(sim)
    if sim.time_step > sim.time_limit:
        problems.append(f"[simulation] time_step = {_q(sim.time_step, 's')} is longer than time_limit = "
                        f"{_q(sim.time_limit, 's')}: the run would not take one step; lower simulation.time_step "
                        "or raise simulation.time_limit")
    elif steps > STEP_BUDGET:
        count = "more than 1e308" if math.isinf(steps) else f"{steps:.3g}"
        problems.append(f"[simulation] time_limit / time_step = {_q(sim.time_limit, 's')} / "
                        f"{_q(sim.time_step, 's')} is {count} steps, above the budget of {STEP_BUDGET:.0e} steps "
                        "(about a day of computing); raise simulation.time_step (e.g. \"10 ms\") or lower "
                        "simulation.time_limit")
    else:
        problems += _recording_problems(config, int(math.ceil(steps - 1e-9)))
    for i, zone in enumerate(config.terrain.soil or []):
        problems += _soil_problems(f"terrain.soil.{i}", zone)
    return problems


def _wheel_problems(section: str, w: WheelConfig) -> list[str]:
    from .wheel import WheelParameter

    try:
        WheelParameter(diameter=w.diameter, width=w.width)
    except ParameterError as error:
        return [f"[{section}] {_api_to_toml(error, _q(error.value, 'm'))}"]
    if w.grouser_height > 0.0 and w.grouser_count == 0:
        return [f"[{section}] grouser_height = {_q(w.grouser_height, 'm')} needs grouser_count > 0 (the number "
                "of grousers on the wheel); for a smooth wheel set grouser_height = \"0 m\""]
    if w.grouser_height >= 0.5 * w.diameter:
        return [f"[{section}] grouser_height = {_q(w.grouser_height, 'm')} must be below half the diameter "
                f"({_q(0.5 * w.diameter, 'm')})"]
    return []


def _q(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}"


def _recording_problems(config: ScenarioConfig, steps: int) -> list[str]:
    """The recorded timeseries must fit in memory (the same limit the simulator enforces)."""
    try:
        from .sim.simulation import RECORD_LIMIT, ROVER_CHANNELS, WHEEL_CHANNELS
    except ImportError:  # the simulator checks on its own
        return []
    every = config.simulation.record_every
    rows = -(-steps // every)  # ceil, as the simulator counts them
    wheels = sum(a.wheels for a in config.rover.axles)
    size = rows * (len(ROVER_CHANNELS) + wheels * len(WHEEL_CHANNELS)) * 8
    if size <= RECORD_LIMIT:
        return []
    needed = math.ceil(every * size / RECORD_LIMIT)
    return [f"[simulation] record_every = {every}: recording {rows} rows would take about "
            f"{size / 2**30:.1f} GiB of memory (at most {RECORD_LIMIT / 2**30:.0f} GiB); set "
            f"simulation.record_every to {needed} or more, or raise simulation.time_step"]


# Soil values a wheel on this soil needs that some presets do not give, and what needs them.
_NEEDED_SOIL = (("unit_weight", "N/m^3", "the safe load (eq. 11) and bulldozing (eq. 17)"),
                ("shear_modulus", "m", "the tractive force (eq. 23)"))


def _soil_problems(section: str, zone: SoilZoneConfig) -> list[str]:
    problems = []
    try:
        values = zone.soil_values()
    except ParameterError:  # k_c / k_phi units: reported by the first pass
        return []
    for key, unit, use in _NEEDED_SOIL:
        if values.get(key) is None:
            problems.append(f"[{section}] preset {zone.preset!r} has no {key} (its source gives none), and "
                            f"{use} {'need' if ' and ' in use else 'needs'} it; "
                            f"add {key} = \"VALUE {unit}\" to this zone")
    if problems:
        return problems
    try:
        _checked_soil(tuple(sorted(values.items())))
    except ParameterError as error:
        raw = getattr(zone, error.field, None) if error.field else None
        field = SoilZoneConfig.model_fields.get(error.field or "")
        if isinstance(raw, float) and field is not None:  # held in SI: shown with its unit
            raw = _q(raw, (_unit_of(field) or "").replace("*", " ")).strip()
        problems.append(f"[{section}] {_api_to_toml(error, raw)}")
    return problems


@functools.lru_cache(maxsize=256)
def _checked_soil(items: tuple) -> None:
    """SoilParameter's own checks of these values (cached: a batch checks the same soil many times)."""
    from .soil import SoilParameter

    SoilParameter(**dict(items))


def _api_to_toml(error: ParameterError, raw) -> str:
    """A library ParameterError (``SoilParameter.k_phi = 1e-300 N/m^(n+2) is outside ...``) in TOML terms."""
    import re

    text = " ".join(str(error).split())
    head, sep, rest = text.partition(" is ")
    sentences = re.split(r"(?<=[.?!])\s+", rest if sep else text)
    rest = " ".join(s for s in sentences if "Python API" not in s and "=..." not in s)
    key = error.field or "value"
    if raw is None:  # the preset's value, not the file's
        return f"{key} (from the preset) = {error.value!r} is {rest}" if sep else rest
    return f"{key} = {raw!r} is {rest}" if sep else rest


# --------------------------------------------------------------------------- writing back


def resolved_toml(config: ScenarioConfig) -> str:
    """The fully resolved config as TOML text: SI values with their units, defaults filled in.

    ``[model]`` holds every option of the chosen model (the others are left out: they are
    refused with it).
    """
    import tomli_w

    return tomli_w.dumps(_to_toml(config))


def _to_toml(model: BaseModel) -> dict:
    out = {}
    for name, field in type(model).model_fields.items():
        value = getattr(model, name)
        if value is None:
            continue
        unit = _unit_of(field)
        out[name] = _value(value, unit, field)
    return out


def _unit_of(field) -> str | None:
    extra = field.json_schema_extra
    if isinstance(extra, dict) and _UNIT_KEY in extra:
        return extra[_UNIT_KEY]
    for meta in field.metadata:
        extra = getattr(meta, "json_schema_extra", None)
        if isinstance(extra, dict) and _UNIT_KEY in extra:
            return extra[_UNIT_KEY]
    return _unit_in_annotation(field.annotation)


def _unit_in_annotation(annotation):
    import typing

    for meta in getattr(annotation, "__metadata__", ()):
        extra = getattr(meta, "json_schema_extra", None)
        if isinstance(extra, dict) and _UNIT_KEY in extra:
            return extra[_UNIT_KEY]
    for arg in typing.get_args(annotation):
        found = _unit_in_annotation(arg)
        if found is not None:
            return found
    return None


def _tuple_units(field) -> list[str]:
    import typing

    def find_tuple(annotation):
        if typing.get_origin(annotation) is tuple:
            return [_unit_in_annotation(a) for a in typing.get_args(annotation)]
        for arg in typing.get_args(annotation):
            found = find_tuple(arg)
            if found:
                return found
        return None

    return find_tuple(field.annotation) or []


def _quantity(value: float, unit: str) -> str | float:
    if unit in ("",):
        return value
    return f"{value!r} {unit.replace('*', ' ')}"


def _value(value, unit, field):
    if isinstance(value, BaseModel):
        return _to_toml(value)
    if isinstance(value, list):
        if value and isinstance(value[0], BaseModel):
            return [_to_toml(v) for v in value]
        if value and isinstance(value[0], tuple):
            units = _tuple_units(field)
            return [[x if u is None else _quantity(x, u) for x, u in zip(item, units)] for item in value]
        return list(value)
    if isinstance(value, float) and unit is not None:
        return _quantity(value, unit)
    return value


# --------------------------------------------------------------------------- building the run


def build(config: ScenarioConfig, label: str = "config"):
    """The simulation objects of a validated config: (rover, controller, terrain, profile, settings).

    A domain error (say, a grouser height without grousers) becomes a ConfigError
    naming the section.
    """
    from .sim import Axle, Controller, Drive, Rover, SimulationSettings, SoilZone, SpeedProfile, Terrain
    from .soil import SoilParameter
    from .wheel import WheelParameter

    errors = []

    def attempt(section, make):
        try:
            return make()
        except ParameterError as error:
            if f"[{section}] {error}" not in errors:  # axles sharing [rover.wheel] fail alike
                errors.append(f"[{section}] {error}")
            return None

    r = config.rover

    def wheel_of(w: WheelConfig):
        return WheelParameter(diameter=w.diameter, width=w.width, rolling_coefficient=w.rolling_coefficient,
                              braked_rolling_coefficient=w.braked_rolling_coefficient,
                              grouser_count=w.grouser_count, grouser_height=w.grouser_height)

    def drive_of(d: DriveConfig):
        return Drive(motor_torque=d.motor_torque, gear_ratio=d.gear_ratio, max_motor_speed=d.max_motor_speed,
                     efficiency=d.efficiency, rated_power=d.rated_power)

    axles = []
    for i, a in enumerate(r.axles):
        section = f"rover.axles.{i}"
        wcfg = a.wheel or r.wheel
        wheel = attempt(f"{section}.wheel" if a.wheel else "rover.wheel", lambda: wheel_of(wcfg))
        drive = attempt(f"{section}.drive" if a.drive else "rover.drive", lambda: drive_of(a.drive or r.drive))
        if wheel is None or drive is None:
            continue
        axle = attempt(section, lambda: Axle(
            position=a.position, wheel=wheel, inertia=wcfg.inertia, drive=drive if a.driven else None,
            brake_torque=(a.brake or r.brake).torque, suspension_stiffness=a.suspension_stiffness,
            wheels=a.wheels))
        if axle is not None:
            axles.append(axle)
    rover = attempt("rover", lambda: Rover(mass=r.mass, com_position=r.com_position, com_height=r.com_height,
                                           axles=tuple(axles), gravity=r.gravity, name=r.name)) \
        if len(axles) == len(r.axles) else None
    zones = []
    for i, z in enumerate(config.terrain.soil or []):
        soil = attempt(f"terrain.soil.{i}", lambda: SoilParameter(**z.soil_values()))
        if soil is not None:
            zones.append(SoilZone(start=z.start, soil=soil))
    if config.terrain.site is not None:
        from .maps.scenario import terrain_of

        terrain = attempt("terrain", lambda: terrain_of(config.terrain))
    else:
        distance, elevation = config.terrain.points()
        terrain = attempt("terrain", lambda: Terrain(distance, elevation, zones)) \
            if len(zones) == len(config.terrain.soil) else None
    c = config.controller
    controller = attempt("controller", lambda: Controller(kp=c.kp, ki=c.ki, hold_speed=c.hold_speed))
    if c.speed_profile is not None:
        profile_d, profile_v = [p[0] for p in c.speed_profile], [p[1] for p in c.speed_profile]
    else:
        profile_d, profile_v = [0.0], [c.target_speed]
    stops = tuple((stop.position, stop.duration) for stop in c.stops)
    profile = attempt("controller", lambda: SpeedProfile(tuple(profile_d), tuple(profile_v), stops))
    sim = config.simulation
    settings = SimulationSettings(time_step=sim.time_step, time_limit=sim.time_limit, stuck_time=sim.stuck_time,
                                  stuck_speed=sim.stuck_speed, record_every=sim.record_every)
    if errors:
        raise ConfigError(errors, source=label)
    return rover, controller, terrain, profile, settings


def batch_model(configs, label: str = "config"):
    """One BatchModel for several validated configs that differ only in rover and controller.

    The configs must share terrain, speed profile and stops, simulation settings and axle
    layout, since a BatchModel holds one of each: anything else is refused (a ConfigError
    naming the section that differs), never merged.  For runs that differ in anything,
    use :func:`terramech.run_batch`.
    """
    from .sim import BatchModel

    configs = list(configs)
    first = configs[0]
    shared = {"terrain": first.terrain, "simulation": first.simulation,
              "controller speed profile and stops": (first.controller.target_speed, first.controller.speed_profile,
                                                     first.controller.stops)}
    for i, c in enumerate(configs[1:], start=1):
        other = {"terrain": c.terrain, "simulation": c.simulation,
                 "controller speed profile and stops": (c.controller.target_speed, c.controller.speed_profile,
                                                        c.controller.stops)}
        differ = [name for name in shared if shared[name] != other[name]]
        if differ:
            raise ConfigError([f"config {i} ({c.scenario.name}) differs from config 0 in its {', '.join(differ)}; "
                               "one batch model holds one of each: run such studies with terramech.run_batch"],
                              source=label)
    built = [build(c, label) for c in configs]
    models = [_wheel_model(c, b[0], b[2], label) for c, b in zip(configs, built)]
    sim = first.simulation
    return BatchModel.from_rovers(
        [b[0] for b in built], [b[1] for b in built], built[0][2], built[0][3],
        slip_speed_floor=sim.slip_speed_floor, moving_speed=sim.stuck_speed,
        newton_tolerance=sim.newton_tolerance, newton_max_iterations=sim.newton_max_iterations,
        names=[c.scenario.name for c in configs], wheel_models=models), built[0][4]


def _wheel_model(config: ScenarioConfig, rover, terrain, label: str):
    """The config's WheelModel, its options checked against every wheel and soil zone of the run."""
    model = config.model.wheel_model()
    for axle in rover.axles:
        for zone in terrain.zones:
            try:
                model.check(zone.soil, axle.wheel)
            except ParameterError as error:
                raise ConfigError([f"[model] {error}"], source=label) from None
    return model
