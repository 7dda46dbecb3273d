"""Validation: each key on its own (the schema), then the checks that need several keys at once.

:func:`physical_problems` finds what is impossible or implausible in a config whose keys
are each valid: axle spacing against wheel size, a driven axle, plausible magnitudes, the
step count and the recording's size, and the soil values the library checks itself.
"""

from __future__ import annotations

import functools
import math

import pydantic
from pydantic import BaseModel

from ..errors import ConfigError, ParameterError
from .messages import _api_to_toml, _message, _q
from .schema import ScenarioConfig, SimulationConfig, SoilZoneConfig, WheelConfig, _unit_of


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
    problems += bound_problems(config)
    return problems


# Bounds of values that, each valid in TOML terms, make a run mean nothing (a run of 1e-30 kg, a recording
# stride longer than the run).  Each is a physical or a logical limit, with its reason in the message.
MASS_MIN = 0.1
"""[kg] lighter than any wheeled rover (the MINERVA-II hoppers on Ryugu weigh about 1 kg)."""
SPEED_LIMIT = 100.0
"""[m/s] 360 km/h: faster than any wheeled vehicle off a road (the terramechanics models are of slow wheels)."""
PATH_LIMIT = 1.0e6
"""[m] 1000 km: a path longer than any planetary traverse (Opportunity drove 45 km in 14 years)."""
GROUSER_LIMIT = 1000
"""more grousers than any wheel has room for (a 0.8 m wheel with 1000 would space them 2.5 mm apart)."""


def bound_problems(config: ScenarioConfig) -> list[str]:
    """Values without a bound of their own that would run to a meaningless answer, each with why."""
    problems = []
    r, sim, control = config.rover, config.simulation, config.controller
    if r.mass < MASS_MIN:
        problems.append(f"[rover] mass = {_q(r.mass, 'kg')}: below {_q(MASS_MIN, 'kg')}, lighter than any wheeled "
                        "rover (the MINERVA-II hoppers weigh about 1 kg); the soil models have no meaning for it; "
                        "check the unit")
    speeds = [("target_speed", control.target_speed), ("hold_speed", control.hold_speed)]
    speeds += [(f"speed_profile.{i}", v) for i, (_, v) in enumerate(control.speed_profile or [])]
    for key, value in speeds:
        if value is not None and value > SPEED_LIMIT:
            problems.append(f"[controller] {key} = {_q(value, 'm/s')}: above {_q(SPEED_LIMIT, 'm/s')} (360 km/h), "
                            "faster than any wheeled vehicle off a road; check the unit")
    asked = max((v for key, v in speeds if v is not None and key != "hold_speed"), default=0.0)
    if asked > 0.0 and sim.stuck_speed >= asked:
        problems.append(f"[simulation] stuck_speed = {_q(sim.stuck_speed, 'm/s')} is not below the fastest speed "
                        f"asked for ({_q(asked, 'm/s')}): every run would count as stuck at full speed; lower "
                        "simulation.stuck_speed (default 0.01 m/s)")
    if sim.stuck_time < sim.time_step:
        problems.append(f"[simulation] stuck_time = {_q(sim.stuck_time, 's')} is shorter than time_step = "
                        f"{_q(sim.time_step, 's')}: getting stuck is judged over whole steps; raise "
                        "simulation.stuck_time (default 5 s)")
    for i, seg in enumerate(config.terrain.segments or []):
        if seg.length > PATH_LIMIT:
            problems.append(f"[terrain.segments.{i}] length = {_q(seg.length, 'm')}: above {_q(PATH_LIMIT, 'm')} "
                            "(1000 km), longer than any planetary traverse; check the unit")
    wheels = [("rover.wheel", r.wheel)] + [(f"rover.axles.{i}.wheel", a.wheel) for i, a in enumerate(r.axles)
                                           if a.wheel is not None]
    for section, wheel in wheels:
        if wheel.grouser_count > GROUSER_LIMIT:
            problems.append(f"[{section}] grouser_count = {wheel.grouser_count}: above {GROUSER_LIMIT}, more than a "
                            "wheel has room for; it is the number of grousers around the rim (the LRV's mesh "
                            "wheel had none, rover wheels have 12 to 60)")
    steps = step_count(sim)
    if math.isfinite(steps) and sim.time_step <= sim.time_limit and sim.record_every > max(1.0, steps):
        problems.append(f"[simulation] record_every = {sim.record_every} is more than the run's "
                        f"{math.ceil(steps - 1e-9)} steps (time_limit / time_step): the timeseries would hold "
                        "at most its first row; lower simulation.record_every")
    return problems


def _wheel_problems(section: str, w: WheelConfig) -> list[str]:
    from ..wheel import WheelParameter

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


def _recording_problems(config: ScenarioConfig, steps: int) -> list[str]:
    """The recorded timeseries must fit in memory (the same limit the simulator enforces)."""
    try:
        from ..sim.simulation import RECORD_LIMIT, ROVER_CHANNELS, WHEEL_CHANNELS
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
    from ..soil import SoilParameter

    SoilParameter(**dict(items))
