"""Gradeability: the steepest constant slope a scenario's rover climbs at a steady speed.

The balance is the rover simulator's (``terramech run``), at steady motion:

* **Loads.** The chassis balance of :func:`terramech.sim.normal_loads` on the slope
  theta: the normal loads carry m g cos(theta), and the wheels' ground forces, whose sum
  in a steady climb is m g sin(theta), act ``com_height`` below the centre of mass and
  move load to the rear axle (an axle whose load would turn negative lifts off).
* **Resistance.** Every wheel's motion resistance R at its load (eqs. 7, 15, 17), with
  bulldozing on the front (leading) axle only and the brakes released.
* **Thrust.** A wheel's tractive force H(s) rises with slip to its most,
  H(1) = ``max_tractive_force`` (eqs. 23/26).  Its drive gives at most the torque
  T_stall (1 - omega / omega_max) (the motor's torque-speed line, with
  T_stall = motor_torque x gear_ratio at the wheel), and a steadily turning wheel
  needs r H(s) = T.  As the speed V tends to 0 (the rover crawls up the steepest
  slope it can), the line gives its stall torque, so the most thrust a wheel
  sustains is ``min(H(1), T_stall / r)``: the soil's limit or the motor's.  A drive's
  rated power P caps its torque at P / omega only at speed: a wheel at slip s moving
  the rover at V turns at omega = V / (r (1 - s)) and needs H(s) V / (1 - s) of power,
  which tends to 0 with V for any slip short of 1.  So the supremum of the steady
  thrust as V tends to 0 is the same with or without the cap, and the cap does not
  change the gradeability (it limits how fast the rover climbs, not how steep).

A steady climb at some V > 0 exists while the available thrust beats the resistance
and gravity::

    sum_i min(H_i(1), T_stall,i / r_i)  >  sum_i R_i + m g sin(theta)

with both sides at the loads of that slope.  The maximum slope is the root of the
difference, found by bisection in theta (each step solving the loads at that slope).
At that slope the rover's speed tends to 0: any steeper and it spins in place or
stalls (and rolls back); a little less steep and it climbs slowly.

**Wong-Reece** (a scenario's ``[model] wheel = "wong-reece"``).  The soil's forces on a
wheel come from the Wong-Reece stress integrals, and the soil resists the wheel's turning
with a torque T(s) that rises with slip.  A wheel's drive holds it at any slip up to
s*, the slip where T(s*) = T_stall (or s* = 1 when T(1) <= T_stall), so the most net
forward force it gives at crawl speed is the largest drawbar pull on [0, s*] less its
rolling friction::

    max_{0 <= s <= s*} DP(s) - c_f W

(DP(s) = F_t - R of the model; c_f W is eq. 15, brakes released, which the simulator
applies with either model).  DP rises with slip up to a high slip, so the largest is
DP(s*) unless DP has its peak below s* (at high slip it can fall a little).  An
undriven wheel rolls where T(s) = 0 and gives DP(s) - c_f W there.  The rover climbs
while the sum over the wheels beats m g sin(theta).  A wheel is limited by its motor
when the largest pull is at s* < 1 (more torque would give more pull).  With an
unlimited motor s* = 1; with unlimited traction a wheel does not slip and gives
T_stall / r less the model's resistance at s = 0 and its rolling friction.

**Tipping.**  However strong its grip, a rover pitches over backwards about its rearmost axle
at the static slope ``tip_over_slope`` (:func:`terramech.tipping.tip_over_slope`); the maximum
slope is never above it.

``limited_by`` says which limit binds at the maximum slope: ``"tip-over"`` when the
static tip-over slope is below the traction and motor answer, else ``"motor"`` when the
wheels held back by their motor's stall torque (T_stall / r < H(1)) give the larger
share of the available thrust, ``"traction"`` otherwise.

Where the model stops meaning anything (a wheel's motion resistance above its own load, at a
gravity of 1e-5 m/s^2 or a rover of grams), the result says so in ``notes``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["GradeabilityResult", "gradeability", "DEFAULT_SCENARIO"]

DEFAULT_SCENARIO = "apollo15-traverse"

_STEEPEST = math.radians(89.0)   # the search range in slope, both ways (loads vanish at 90 deg)
_SCAN_STEP = math.radians(0.25)  # the scan that brackets the root before the bisection


@dataclass
class GradeabilityResult:
    """The steepest slope a rover climbs at steady speed, and the balance there.

    Reads like a dict as well: ``result["max_slope"]``; :meth:`as_dict` gives the JSON
    object of ``terramech gradeability --json``.
    """

    max_slope: float
    """Steepest constant slope climbed at a steady speed > 0. [rad]"""
    limited_by: str
    """``"traction"``, ``"motor"`` or ``"tip-over"``: the limit that binds at ``max_slope``."""
    traction_limit_slope: float | None
    """The maximum slope with an unlimited motor (only the soil's traction limits); None if it
    climbs every slope to 89 deg. [rad]"""
    motor_limit_slope: float | None
    """The maximum slope with unlimited traction (only the motors' stall torque limits); None if
    it climbs every slope to 89 deg (a drive strong enough to hold the rover on any slope). [rad]"""
    scenario: str
    soil_zone: int
    soil: str
    mass: float
    gravity: float
    wheels: list = field(default_factory=list)
    """Per wheel at ``max_slope``: name, normal_load, motion_resistance, max_tractive_force,
    motor_thrust (T_stall / r), available_thrust and limited_by; with Wong-Reece also
    ``slip`` (where the wheel runs) and ``stall_slip`` (s*)."""
    model: dict = field(default_factory=lambda: {"wheel": "white-paper", "bulldozing": True})
    """The wheel-soil model and its options (:meth:`terramech.models.WheelModel.options`)."""
    tip_over_slope: float | None = None
    """The static slope where the rover pitches over backwards about its rearmost axle,
    atan(x_r / com_height). [rad]"""
    traction_motor_slope: float | None = None
    """The maximum slope by traction and motor alone, before tipping is taken into account. [rad]"""
    notes: list = field(default_factory=list)
    """Where the answer means less than it seems (a wheel whose resistance exceeds its load)."""
    _balance: object = field(default=None, repr=False)

    @property
    def max_slope_deg(self) -> float:
        """``max_slope`` in degrees. [deg]"""
        return math.degrees(self.max_slope)

    def as_dict(self) -> dict:
        """The JSON object of ``terramech gradeability --json`` (SI, radians; degrees where named)."""
        return {
            "max_slope": self.max_slope, "max_slope_deg": self.max_slope_deg, "limited_by": self.limited_by,
            "traction_limit_slope": self.traction_limit_slope,
            "traction_limit_slope_deg": _degrees(self.traction_limit_slope),
            "motor_limit_slope": self.motor_limit_slope,
            "motor_limit_slope_deg": _degrees(self.motor_limit_slope),
            "scenario": self.scenario, "soil_zone": self.soil_zone, "soil": self.soil, "mass": self.mass,
            "gravity": self.gravity, "wheels": [dict(w) for w in self.wheels], "model": dict(self.model),
            "tip_over_slope": self.tip_over_slope, "tip_over_slope_deg": _degrees(self.tip_over_slope),
            "traction_motor_slope": self.traction_motor_slope,
            "traction_motor_slope_deg": _degrees(self.traction_motor_slope), "notes": list(self.notes),
        }

    def __getitem__(self, key):
        return self.as_dict()[key]

    def keys(self):
        return self.as_dict().keys()

    def curves(self, slopes):
        """Available and required drawbar pull of the whole rover against slope.

        Returns a dict of arrays shaped like ``slopes`` [rad]: ``available`` (sum of
        min(H(1), T_stall / r) less the resistances), ``traction_only`` (sum of H(1)
        less the resistances), ``motor_only`` (sum of T_stall / r less the resistances)
        and ``required`` (m g sin(theta)). [N]  With Wong-Reece each wheel's term is its net
        forward force of the module docstring (its largest drawbar pull up to s* less c_f W).
        """
        return self._balance.curves(np.asarray(slopes, dtype=float))

    def plot(self, path, *, title=None):
        """Draw available and required drawbar pull against slope, the maximum marked."""
        return plot_gradeability(self, path, title=title)


def _degrees(angle):
    return None if angle is None else math.degrees(angle)


class _Balance:
    """The steady-climb force balance of one rover on one soil, vectorised over slopes."""

    def __init__(self, model, soil, wheel_model=None):
        from .models import WheelModel
        from .sim.dynamics import BatchModel

        assert isinstance(model, BatchModel)
        self.model = model
        self.soil = soil
        self.wheel_model = WheelModel() if wheel_model is None else wheel_model
        self.wong_reece = _WongReeceWheels(self.wheel_model, soil, model) if self.wheel_model.is_wong_reece else None
        self.weight = float(model.weight[0])
        self.radius = model.radius                                    # (1, W)
        self.stall = model.stall_torque                               # (1, W)
        self.driven = self.stall > 0.0
        self.motor_thrust = np.where(self.driven, self.stall / self.radius, 0.0)
        front = model.axle_offset.shape[1] - 1
        self.leading = (model.wheel_axle == front) & bool(self.wheel_model.bulldozing)   # (W,) the front axle
        self.radius_row = self.radius[0]

    def wheel_forces(self, slopes):
        """(loads, resistance, H(1)), each (n, W), at the slopes (n,). [N]"""
        from .resistance import evaluate_forces
        from .sim.vehicle import normal_loads

        m = self.model
        slopes = np.atleast_1d(slopes)
        weight = np.full(slopes.shape, self.weight)
        loads = normal_loads(weight, slopes, weight * np.sin(slopes), m.axle_offset, m.axle_stiffness,
                             m.com_height, m.wheels_per_axle)
        forces = evaluate_forces(self.soil, m.wheel, loads, 1.0, self.leading, False)
        return loads, forces.total_resistance, forces.max_tractive_force

    def loads(self, slopes):
        """The normal load on every wheel, (n, W), at the slopes (n,). [N]"""
        from .sim.vehicle import normal_loads

        m = self.model
        slopes = np.atleast_1d(slopes)
        weight = np.full(slopes.shape, self.weight)
        return normal_loads(weight, slopes, weight * np.sin(slopes), m.axle_offset, m.axle_stiffness,
                            m.com_height, m.wheels_per_axle)

    def curves(self, slopes, which=None):
        shape = np.shape(slopes)
        flat = np.reshape(slopes, -1)
        if self.wong_reece is not None:
            terms = self.wong_reece.terms(self.loads(flat), self.stall, self.radius_row, which)
            out = {name: value.sum(axis=1) for name, value in terms.items()}
            out["required"] = self.weight * np.sin(flat)
            return {k: np.reshape(v, shape) for k, v in out.items()}
        _, resistance, most = self.wheel_forces(flat)
        available = np.where(self.driven, np.minimum(most, self.motor_thrust), 0.0)
        total_r = resistance.sum(axis=1)
        out = {
            "available": available.sum(axis=1) - total_r,
            "traction_only": np.where(self.driven, most, 0.0).sum(axis=1) - total_r,
            "motor_only": np.broadcast_to(self.motor_thrust, most.shape).sum(axis=1) - total_r,
            "required": self.weight * np.sin(flat),
        }
        return {k: np.reshape(v, shape) for k, v in out.items()}

    def max_slope(self, which="available") -> float | None:
        """The root in slope of ``curves()[which] - required``, bracketed by a scan, then bisected.

        None when the rover climbs every slope up to the search's end, 89 deg (the
        motor-only limit of a strong drive); -89 deg when it moves on none.
        """

        def excess(theta):
            c = self.curves(np.asarray(theta, dtype=float), which)
            return c[which] - c["required"]

        at_zero = float(excess(0.0))
        direction = 1.0 if at_zero > 0.0 else -1.0
        grid = direction * np.arange(0.0, _STEEPEST + _SCAN_STEP / 2, _SCAN_STEP)
        values = excess(grid)
        climbs = values > 0.0
        # first grid slope (going up from 0 if the rover moves on the level, down otherwise) where
        # the answer changes
        change = np.flatnonzero(climbs != climbs[0])
        if change.size == 0:
            return None if climbs[0] else float(grid[-1])
        i = int(change[0])
        lo, hi = float(grid[i - 1]), float(grid[i])   # climbs at lo (direction up) / fails at lo (down)
        good, bad = (lo, hi) if climbs[i - 1] else (hi, lo)
        for _ in range(200):
            mid = 0.5 * (good + bad)
            if mid in (good, bad) or abs(good - bad) <= 1e-13:
                break
            if float(excess(mid)) > 0.0:
                good = mid
            else:
                bad = mid
        return good


def gradeability(scenario: str = DEFAULT_SCENARIO, overrides=(), *, soil_zone: int = 0,
                 model=None) -> GradeabilityResult:
    """The steepest constant slope the scenario's rover climbs at steady speed on its soil.

    Parameters
    ----------
    scenario : str
        A built-in scenario name (``terramech scenarios``), a TOML file or a results
        directory.
    overrides : list of str
        ``KEY=VALUE`` settings by dotted name, as ``--set`` takes them
        (``'rover.mass="900 kg"'``).
    soil_zone : int
        Index of the scenario's soil zone (``terrain.soil``) to climb on; the first by
        default.
    model : terramech.models.WheelModel, optional
        The wheel-soil model, in place of the scenario's ``[model]`` section.

    Returns
    -------
    GradeabilityResult
        ``max_slope`` [rad], ``max_slope_deg``, ``limited_by`` and the balance at the
        maximum (see the module docstring).
    """
    import os

    from .config import batch_model, load_scenario
    from .errors import ConfigError, ParameterError

    if not isinstance(scenario, (str, os.PathLike)):
        raise ParameterError(f"gradeability: scenario = {scenario!r} ({type(scenario).__name__}): expected a "
                             "built-in scenario name or a TOML file path", field="scenario", value=scenario)
    if isinstance(overrides, str):
        raise ConfigError([f"overrides must be a list of KEY=VALUE strings, not one string ({overrides!r}); "
                           f"write [{overrides!r}]"], source="gradeability")
    if not isinstance(overrides, (list, tuple)) or not all(isinstance(o, str) for o in overrides):
        raise ParameterError(f"gradeability: overrides = {overrides!r}: expected a list of KEY=VALUE strings, e.g. "
                             "['rover.mass=\"900 kg\"']", field="overrides", value=overrides)
    from .models import WheelModel

    config, label = load_scenario(scenario, list(overrides))
    given_model = model is not None
    if model is None:
        wheel_model = config.model.wheel_model()
    elif isinstance(model, WheelModel):
        wheel_model = model
    else:
        raise TypeError(f"gradeability: model must be a terramech.models.WheelModel, not {type(model).__name__}")
    model, _ = batch_model([config], label)
    zones = model.terrain.zones
    if isinstance(soil_zone, bool) or not isinstance(soil_zone, (int, np.integer)) \
            or not 0 <= soil_zone < len(zones):
        raise ParameterError(f"soil_zone = {soil_zone!r}: {label} has {len(zones)} soil "
                             f"zone{'s' if len(zones) > 1 else ''} (terrain.soil.0 to terrain.soil.{len(zones) - 1}); "
                             f"give an index 0 to {len(zones) - 1}", field="soil_zone", value=soil_zone)
    soil = zones[int(soil_zone)].soil
    if wheel_model.is_wong_reece:
        try:
            wheel_model.check(soil, _first_wheel(model))
        except ParameterError as error:
            if given_model:   # the caller's WheelModel: their error, by its field
                raise
            raise ConfigError([f"[model] {error}"], source=label) from None
        soil.require("shear_modulus", "the shear stress of the Wong-Reece model")
    balance = _Balance(model, soil, wheel_model)
    theta = balance.max_slope("available")
    if theta is None:  # not with any soil: H(1) <= W tan(phi) + A c, and W -> 0 as the slope -> 90 deg
        theta = _STEEPEST
    common = dict(traction_limit_slope=balance.max_slope("traction_only"),
                  motor_limit_slope=balance.max_slope("motor_only"), scenario=config.scenario.name,
                  soil_zone=int(soil_zone), soil=soil.name or f"terrain.soil.{soil_zone}", mass=float(model.mass[0]),
                  gravity=float(model.gravity[0]), _balance=balance, model=wheel_model.options())
    result = _result(balance, theta, wheel_model, model, common)
    from .tipping import answer_limits, tip_over_slope

    tip = tip_over_slope(model.axle_offset[0], float(model.com_height[0]))
    if tip < theta:   # it tips over before traction or motor stop it: the balance there
        result = _result(balance, tip, wheel_model, model, common)
        result.limited_by = "tip-over"
    result.tip_over_slope, result.traction_motor_slope = tip, theta
    result.notes += answer_limits(result, _STEEPEST)
    return result


def _result(balance, theta, wheel_model, model, common) -> GradeabilityResult:
    """The balance of every wheel at the slope ``theta`` and the limit that binds there (traction or motor)."""
    if wheel_model.is_wong_reece:
        return _wong_reece_result(balance, theta, common)
    loads, resistance, most = balance.wheel_forces(np.array([theta]))
    available = np.where(balance.driven, np.minimum(most, balance.motor_thrust), 0.0)[0]
    motor_bound = (balance.driven & (balance.motor_thrust < most))[0]
    motor_share = float(available[motor_bound].sum())
    limited_by = "motor" if motor_share > 0.5 * float(available.sum()) or not balance.driven.any() else "traction"
    wheels = []
    for w, name in enumerate(model.wheel_names):
        wheels.append({
            "name": name, "normal_load": float(loads[0, w]), "motion_resistance": float(resistance[0, w]),
            "max_tractive_force": float(most[0, w]), "motor_thrust": float(balance.motor_thrust[0, w]),
            "available_thrust": float(available[w]),
            "limited_by": ("motor" if motor_bound[w] else "traction") if balance.driven[0, w] else "undriven",
        })
    return GradeabilityResult(max_slope=theta, limited_by=limited_by, wheels=wheels, **common)


def _first_wheel(model):
    from .wheel import WheelParameter

    w = model.wheel
    return WheelParameter(diameter=float(w.diameter[0, 0]), width=float(w.width[0, 0]),
                          rolling_coefficient=float(w.rolling_coefficient[0, 0]),
                          braked_rolling_coefficient=float(w.braked_rolling_coefficient[0, 0]),
                          grouser_count=int(w.grouser_count[0, 0]), grouser_height=float(w.grouser_height[0, 0]))


def _wong_reece_result(balance, theta, common) -> GradeabilityResult:
    """The result at the maximum slope by the Wong-Reece model."""
    m = balance.model
    loads = balance.loads(np.array([theta]))
    terms = balance.wong_reece.terms(loads, balance.stall, balance.radius_row)
    driven = balance.driven[0]
    thrust = terms["tractive_force"][0]
    motor_bound = terms["motor_bound"][0] & driven
    motor_share = float(thrust[motor_bound].sum())
    limited_by = "motor" if motor_share > 0.5 * float(thrust[driven].sum()) or not driven.any() else "traction"
    wheels = []
    for w, name in enumerate(m.wheel_names):
        wheels.append({
            "name": name, "normal_load": float(loads[0, w]), "motion_resistance": float(terms["resistance"][0, w]),
            "max_tractive_force": float(terms["max_tractive_force"][0, w]),
            "motor_thrust": float(balance.motor_thrust[0, w]), "available_thrust": float(thrust[w]),
            "limited_by": ("motor" if motor_bound[w] else "traction") if driven[w] else "undriven",
            "slip": float(terms["slip"][0, w]),
            "stall_slip": float(terms["stall_slip"][0, w]) if driven[w] else None,
        })
    return GradeabilityResult(max_slope=theta, limited_by=limited_by, wheels=wheels, **common)


# The slips of the Wong-Reece balance are solved to these tolerances: the pull is flat at its
# maximum (an error e in slip is an error ~e^2 in pull) and the torque is solved to 1e-12 in
# slip, far below what moves the maximum slope by 1e-9 rad.
_SLIP_TOLERANCE = 1e-12
_PEAK_SCAN = 32


def _vertex(left, mid, right, h):
    """Offset from the middle point of the vertex of the parabola through three points h apart (0 if flat)."""
    curvature = left - 2.0 * mid + right
    safe = np.where(curvature < 0.0, curvature, -1.0)
    return np.where(curvature < 0.0, np.clip(0.5 * h * (left - right) / safe, -h, h), 0.0)


class _WongReeceWheels:
    """The Wong-Reece model on every wheel of a BatchModel (wheels of equal parameters share one evaluation)."""

    _FIELDS = ("diameter", "width", "rolling_coefficient", "braked_rolling_coefficient", "grouser_count",
               "grouser_height")

    def __init__(self, wheel_model, soil, model):
        from .contact import WheelSoilContact
        from .wheel import WheelParameter

        w = model.wheel
        count = w.diameter.shape[1]
        groups: dict = {}
        for i in range(count):
            key = tuple(float(getattr(w, f)[0, i]) for f in self._FIELDS)
            groups.setdefault(key, []).append(i)
        self.groups = []
        for key, index in groups.items():
            values = dict(zip(self._FIELDS, key))
            values["grouser_count"] = int(values["grouser_count"])
            wheel = WheelParameter(**values)
            self.groups.append((wheel_model.resistance(WheelSoilContact(soil, wheel)), np.array(index)))
        self.rolling = w.rolling_coefficient[0]                     # (W,) brakes released

    def evaluate(self, loads, slips):
        """(drawbar pull, driving torque, tractive force, resistance), each of the shape (n, W, ...) of the inputs."""
        loads, slips = np.broadcast_arrays(loads, slips)
        out = np.empty((4, *loads.shape))
        for resistance, index in self.groups:
            f = resistance.evaluate(loads[:, index], slip=slips[:, index])
            for k, name in enumerate(("drawbar_pull", "driving_torque", "tractive_force", "total_resistance")):
                out[k][:, index] = getattr(f, name)
        return out

    def _torque_root(self, loads, target):
        """The slip in [-1, 1] where the driving torque T(s) = target, (n, W); 1 where T(1) <= target.

        T rises with slip; Illinois regula falsi keeps the bracket and stops when it is
        below 1e-12 in slip or T is matched to 1e-12 relative.
        """
        lo = np.full(loads.shape, -1.0)
        hi = np.ones(loads.shape)
        f_lo = self.evaluate(loads, lo)[1] - target
        f_hi = self.evaluate(loads, hi)[1] - target
        done = f_hi <= 0.0
        scale = np.maximum(np.abs(target), 1e-9 * np.maximum(loads, 1.0))
        s = np.where(done, 1.0, 0.0)
        f_lo = np.where(done, -1.0, f_lo)
        f_hi = np.where(done, 1.0, f_hi)
        side = np.zeros(loads.shape)
        for _ in range(100):
            open_ = ~done
            if not open_.any():
                break
            c = np.where(open_, hi - f_hi * (hi - lo) / np.where(f_hi != f_lo, f_hi - f_lo, 1.0), s)
            c = np.where(open_ & ((c <= lo) | (c >= hi)), 0.5 * (lo + hi), c)
            fc = self.evaluate(loads, c)[1] - target
            s = np.where(open_, c, s)
            converged = open_ & ((np.abs(fc) <= 1e-12 * scale) | (hi - lo <= _SLIP_TOLERANCE))
            up = open_ & (fc > 0.0)
            down = open_ & ~up
            # Illinois: halve the value at the end that stays twice in a row
            f_lo = np.where(up & (side == 1), 0.5 * f_lo, f_lo)
            f_hi = np.where(down & (side == -1), 0.5 * f_hi, f_hi)
            hi, f_hi = np.where(up, c, hi), np.where(up, fc, f_hi)
            lo, f_lo = np.where(down, c, lo), np.where(down, fc, f_lo)
            side = np.where(up, 1, np.where(down, -1, side))
            done = done | converged
        return s

    def _largest_pull(self, loads, top):
        """(slip, pull) of the largest DP on [min(0, top), top] per state (n, W).

        A scan of 33 slips finds the best one; where it is inside the range, two parabolas
        through three points each (the scan's spacing h, then h / 16 about the first
        vertex) put the maximum to well below 1e-6 in slip, where the pull is flat: its
        error is below 1e-9 N.  Where the pull still rises at ``top``, ``top`` is the answer.
        """
        low = np.minimum(top, 0.0)
        u = np.linspace(0.0, 1.0, _PEAK_SCAN + 1)
        grid = low[..., None] + (top - low)[..., None] * u                    # (n, W, K)
        pulls = self.evaluate(loads[..., None], grid)[0]
        k = np.argmax(pulls, axis=-1)
        best_s = np.take_along_axis(grid, k[..., None], -1)[..., 0]
        best = np.take_along_axis(pulls, k[..., None], -1)[..., 0]
        inside = (k > 0) & (k < _PEAK_SCAN)
        if not inside.any():
            return best_s, best
        h = (top - low) / _PEAK_SCAN
        kk = np.clip(k, 1, _PEAK_SCAN - 1)
        left = np.take_along_axis(pulls, (kk - 1)[..., None], -1)[..., 0]
        mid = np.take_along_axis(pulls, kk[..., None], -1)[..., 0]
        right = np.take_along_axis(pulls, (kk + 1)[..., None], -1)[..., 0]
        centre = np.take_along_axis(grid, kk[..., None], -1)[..., 0]
        s = centre + _vertex(left, mid, right, h)
        for step in (h / 16.0,):
            three = s[..., None] + step[..., None] * np.array([-1.0, 0.0, 1.0])
            three = np.clip(three, low[..., None], top[..., None])
            f = self.evaluate(loads[..., None], three)[0]
            s = three[..., 1] + _vertex(f[..., 0], f[..., 1], f[..., 2], step)
        s = np.clip(s, low, top)
        refined = self.evaluate(loads, s)[0]
        use = inside & (refined >= best)                # never below the scan's best point
        return np.where(use, s, best_s), np.where(use, refined, best)

    def terms(self, loads, stall, radius, which=None):
        """Per wheel (n, W): net forward force with the motor ("available"), with an unlimited motor
        ("traction_only") and with unlimited traction ("motor_only"); ``which`` one of them alone,
        or (None) all three and the details of "available"."""
        stall = np.broadcast_to(stall, loads.shape)
        driven = stall > 0.0
        loaded = loads > 0.0
        rolling = self.rolling * loads                                         # eq. 15, brakes released
        out = {}
        free_slip = (self._torque_root(loads, np.zeros(loads.shape)) if (~driven).any()
                     else np.zeros(loads.shape))
        free_pull = self.evaluate(loads, free_slip)[0] if (~driven).any() else np.zeros(loads.shape)
        if which in (None, "motor_only"):
            still = self.evaluate(loads, np.zeros(loads.shape))[3]
            motor = np.where(driven, stall / radius - still, free_pull)
            out["motor_only"] = np.where(loaded, motor - rolling, np.where(driven, stall / radius, 0.0))
        if which in (None, "traction_only", "available"):
            full_slip, full_pull = self._largest_pull(loads, np.ones(loads.shape))
            out["traction_only"] = np.where(loaded, np.where(driven, full_pull, free_pull) - rolling, 0.0)
        if which in (None, "available"):
            stall_slip = np.where(driven, self._torque_root(loads, np.where(driven, stall, 0.0)), 1.0)
            if np.all(stall_slip[driven] >= full_slip[driven]):
                slip, pull = full_slip, full_pull        # the motor lets every wheel reach its largest pull
            else:
                slip, pull = self._largest_pull(loads, np.where(driven, stall_slip, 1.0))
            slip = np.where(driven, slip, free_slip)
            pull = np.where(driven, pull, free_pull)
            out["available"] = np.where(loaded, pull - rolling, 0.0)
        if which is None:
            at = self.evaluate(loads, slip)
            out.update({
                "slip": slip, "stall_slip": np.where(driven, stall_slip, np.nan),
                "tractive_force": at[2], "resistance": at[3] + rolling,
                "max_tractive_force": np.where(driven, self.evaluate(loads, full_slip)[2], at[2]),
                "motor_bound": driven & (stall_slip < 1.0) & (slip >= stall_slip - 1e-9),
            })
        return out


def plot_gradeability(result: GradeabilityResult, path, *, title=None):
    """Available and required drawbar pull of the rover against slope; the maximum slope marked.

    matplotlib is imported here (Agg canvas, no pyplot).  Returns the path written.
    """
    from .plotting import _matplotlib, save_figure

    Figure, _ = _matplotlib()
    top = max(result.max_slope_deg, 5.0)
    degrees = np.linspace(min(0.0, result.max_slope_deg - 5.0), min(1.6 * top + 3.0, 89.0), 400)
    c = result.curves(np.radians(degrees))
    figure = Figure(figsize=(7.5, 4.8), dpi=120, layout="constrained")
    axes = figure.add_subplot()
    axes.plot(degrees, c["required"], color="tab:red", linewidth=1.8, label=r"required: $m g \sin\theta$")
    if result.model.get("wheel") == "wong-reece":
        labels = (r"available: $\sum \max_{s \leq s^*} DP(s) - \sum c_f W$ (Wong-Reece)",
                  r"soil limit only: $\sum \max_{s \leq 1} DP(s) - \sum c_f W$",
                  r"motor limit only: $\sum T_{stall}/r - \sum (R(0) + c_f W)$")
    else:
        labels = (r"available: $\sum \min(H(1), T_{stall}/r) - \sum R$", r"soil limit only: $\sum H(1) - \sum R$",
                  r"motor limit only: $\sum T_{stall}/r - \sum R$")
    axes.plot(degrees, c["available"], color="tab:blue", linewidth=2.0, label=labels[0])
    axes.plot(degrees, c["traction_only"], "--", color="tab:green", linewidth=1.2, label=labels[1])
    axes.plot(degrees, c["motor_only"], ":", color="tab:purple", linewidth=1.5, label=labels[2])
    theta = result.max_slope
    pull = result.mass * result.gravity * math.sin(theta)
    axes.plot([result.max_slope_deg], [pull], "o", color="black", markersize=6, zorder=5)
    axes.annotate(f"max slope {result.max_slope_deg:.2f} deg\n(limited by {result.limited_by})",
                  (result.max_slope_deg, pull), xytext=(10, -30), textcoords="offset points", fontsize=8)
    axes.axhline(0.0, color="0.25", linewidth=0.9)
    axes.set_xlim(degrees[0], degrees[-1])
    low = min(float(np.min(c["required"])), float(np.min(c["available"])))
    high = max(float(np.max(c["required"])), float(np.max(c["available"])), float(np.max(c["traction_only"])))
    axes.set_ylim(low - 0.1 * (high - low), high + 0.15 * (high - low))
    axes.set_xlabel(r"slope $\theta$ [deg]")
    axes.set_ylabel("drawbar pull of the rover [N]")
    axes.grid(True, color="0.9", linewidth=0.6)
    axes.legend(loc="upper left", fontsize=8)
    model = ", Wong-Reece" if result.model.get("wheel") == "wong-reece" else ""
    axes.set_title(title or f"gradeability: {result.scenario} on {result.soil}{model}, m = {result.mass:g} kg, "
                            f"g = {result.gravity:g} m/s^2", fontsize=9)
    return save_figure(figure, path)
