"""The single-wheel test rig: a wheel on a soil swept through slip at fixed normal loads.

The software counterpart of a laboratory single-wheel test bed (Wong, *Theory of
Ground Vehicles*, 4th ed., 2008): the carriage holds the wheel at a
normal load W, the wheel is driven at a set slip s, and the rig measures the
drawbar pull DP, the driving torque T and the sinkage z.  Here every quantity comes
from the white paper's wheel model (:func:`terramech.resistance.evaluate_forces`,
eqs. 7-27), evaluated once for the whole sweep as arrays of shape (loads, slips).

Definitions (each curve is one normal load):

* ``drawbar_pull`` DP = H - R, the net forward force the wheel gives the carriage; [N]
* ``drawbar_pull_coefficient`` DP / W; [-]
* ``tractive_force`` H, eq. (23) or (26), odd in slip; [N]
* ``motion_resistance`` R = R_c + R_b + R_r, eqs. (7), (17), (15) (``total_resistance``
  of :class:`~terramech.resistance.WheelForces`); [N]
* ``driving_torque`` T = r H: the torque the axle must get to hold the wheel at this
  slip in steady rolling.  In this model the soil acts on the wheel rim through the
  thrust H only (the resistances act on the carriage), so the wheel's torque balance
  is T = r H, the same balance the rover simulator integrates; negative when braking; [N m]
* ``sinkage`` z, eq. (8): in the paper's model it depends on the load, not the slip; [m]
* ``tractive_efficiency`` eta = DP V / (T omega), drawbar power over the power into
  the axle (Wong 2008, ch. 4, the tractive efficiency of a wheel, eta_d = F_d V / (M omega)).
  With V = omega r (1 - s) (eq. 22) and T = r H this is eta = (DP / H)(1 - s) for
  driving slips s in (0, 1], and 0
  where DP <= 0 or T <= 0 (no useful output, or a braked wheel). [-]

With ``model=WheelModel("wong-reece")`` every quantity comes from the Wong-Reece
model (:class:`terramech.WongReeceResistance`) instead: DP = F_t - R of its stress
integrals, ``tractive_force`` F_t, ``motion_resistance`` R (the normal stress's, the
soil's alone), ``driving_torque`` T the shear stress's moment about the axle,
``sinkage`` r (1 - cos theta_1) (it changes with slip), and the tractive efficiency
DP V / (T omega) = DP (1 - s) r / T, with the same zeros.

Two points of each curve are found on the exact formula, not on the grid:

* ``self_propelled_slip``: the driving slip at which DP = 0 (the towed wheel's
  drawbar pull is -R at s = 0 and rises with slip); NaN (None in JSON) where DP
  stays below 0 up to s = 1.  Found by bisection on the formula to the last bit.
* ``peak_efficiency_slip``: the slip of the highest tractive efficiency, found by a
  golden-section search between the self-propelled slip and 1 (eta is the product
  of an increasing concave and a decreasing linear factor, so it has one maximum);
  NaN where DP never becomes positive.

For Wong-Reece both are found on the model itself (each step one vectorised
evaluation over the loads): DP(0) < 0 and DP rises with slip at a fixed load up to a
high slip (it can fall a little towards s = 1), so the first root is bracketed by a
scan in steps of 0.01 and then bisected; the golden-section search assumes one
maximum of the efficiency on [s_sp, 1] (which the model's curves show).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import formulas as f
from .contact import WheelSoilContact
from .errors import ParameterError, check_range
from .models import WheelModel
from .resistance import WheelResistance
from .soil import SoilParameter
from .wheel import WheelParameter

__all__ = ["RigResult", "rig", "CURVE_FIELDS", "DEFAULT_POINTS"]

DEFAULT_POINTS = 201
"""Slip values of a sweep by default: -1 to 1 in steps of 0.01."""

CURVE_FIELDS = ("drawbar_pull", "drawbar_pull_coefficient", "tractive_force", "motion_resistance",
                "driving_torque", "sinkage", "tractive_efficiency")
"""The arrays of a rig curve, in the order of the JSON and CSV output."""

UNITS = {"normal_load": "N", "slip": "-", "drawbar_pull": "N", "drawbar_pull_coefficient": "-",
         "tractive_force": "N", "motion_resistance": "N", "driving_torque": "N m", "sinkage": "m",
         "tractive_efficiency": "-", "self_propelled_slip": "-", "peak_efficiency_slip": "-",
         "peak_efficiency": "-"}

_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass
class RigResult:
    """A slip sweep of one wheel on one soil at one or more normal loads.

    Arrays of the curves have shape (loads, slips); ``normal_load`` (loads,) and
    ``slip`` (slips,) are their axes.  SI units (see :data:`UNITS`).
    """

    wheel: WheelParameter
    soil: SoilParameter
    normal_load: np.ndarray
    slip: np.ndarray
    drawbar_pull: np.ndarray
    drawbar_pull_coefficient: np.ndarray
    tractive_force: np.ndarray
    motion_resistance: np.ndarray
    driving_torque: np.ndarray
    sinkage: np.ndarray
    tractive_efficiency: np.ndarray
    self_propelled_slip: np.ndarray
    """Driving slip where DP = 0, per load; NaN where DP < 0 up to s = 1. [-]"""
    peak_efficiency_slip: np.ndarray
    """Slip of the highest tractive efficiency, per load; NaN where DP never exceeds 0. [-]"""
    peak_efficiency: np.ndarray
    """That highest tractive efficiency, per load (0 where DP never exceeds 0). [-]"""
    bulldozing: bool = True
    braked: bool = False
    units: dict = field(default_factory=lambda: dict(UNITS))
    model: WheelModel = field(default_factory=WheelModel)
    """The wheel-soil model of the curves (and its options)."""
    embedded: np.ndarray | None = None
    """(loads, slips): the wheel sank to its axle there (z >= D/2, or theta_1 = 90 deg with Wong-Reece);
    the curves at such points are the clamped geometry's, not a wheel rolling on the soil. [-]"""

    def curves(self) -> list[dict]:
        """One JSON-ready dict per load: ``normal_load``, the arrays as lists, the two marked slips,
        ``embedded`` (the wheel sank to its axle at some slip).

        A marked slip that does not exist is None.
        """
        out = []
        for i, load in enumerate(self.normal_load):
            curve = {"normal_load": float(load), "slip": self.slip.tolist()}
            for name in CURVE_FIELDS:
                curve[name] = getattr(self, name)[i].tolist()
            for name in ("self_propelled_slip", "peak_efficiency_slip"):
                value = float(getattr(self, name)[i])
                curve[name] = None if math.isnan(value) else value
            if self.embedded is not None:   # sunk to the axle at some slip: the curves are the clamped geometry's
                curve["embedded"] = bool(np.any(self.embedded[i]))
            out.append(curve)
        return out

    def to_pandas(self):
        """A long table: one row per (load, slip), columns ``normal_load``, ``slip`` and the curves.

        Needs pandas (``pip install "terramech[pandas]"``).
        """
        try:
            import pandas as pd
        except ImportError as error:
            raise ImportError('RigResult.to_pandas needs pandas, which is not installed; '
                              'pip install "terramech[pandas]"', name=error.name) from error
        loads, slips = self.normal_load.size, self.slip.size
        columns = {"normal_load": np.repeat(self.normal_load, slips), "slip": np.tile(self.slip, loads)}
        for name in CURVE_FIELDS:
            columns[name] = getattr(self, name).reshape(-1)
        return pd.DataFrame(columns)

    def plot(self, path, *, title=None):
        """Draw the three-panel rig plot (DP/W, driving torque, tractive efficiency against slip).

        See :func:`terramech.rig.plot_rig`.
        """
        return plot_rig(self, path, title=title)


def _numbers(name, value, unit):
    """A number or a list of numbers as floats; a string (a unit), None or text: ParameterError naming it."""
    items = value if isinstance(value, (list, tuple, np.ndarray)) else [value]
    if value is None or any(isinstance(v, (str, bytes)) or v is None or isinstance(v, bool) for v in items):
        raise ParameterError(f"rig.{name} = {value!r}: expected a number or a list of numbers in {unit} (the Python "
                             "API takes SI numbers; a unit string belongs on the command line)", field=name,
                             value=value)
    try:
        return np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"rig.{name} = {value!r}: expected a number or a list of numbers in {unit}",
                             field=name, value=value) from None


def _loads(normal_load) -> np.ndarray:
    loads = _numbers("normal_load", normal_load, "N")
    if loads.ndim != 1 or loads.size == 0:
        raise ParameterError(f"rig.normal_load must be a number or a list of numbers, not shape {loads.shape}",
                             field="normal_load", value=normal_load)
    check_range("rig", "normal_load", loads, "N", low=0.0, low_open=True,
                hint="The rig needs the wheel on the ground: every normal load > 0 N.")
    return loads


def _slips(slip, points) -> np.ndarray:
    if slip is None:
        if isinstance(points, bool) or not isinstance(points, (int, float, np.integer, np.floating)) \
                or not float(points).is_integer() or points < 2:
            raise ParameterError(f"rig.points = {points!r} must be a whole number >= 2 (the sweep runs from "
                                 "slip -1 to 1)", field="points", value=points)
        return np.linspace(-1.0, 1.0, int(points))
    slips = _numbers("slip", slip, "[-1, 1]")
    if slips.ndim != 1 or slips.size == 0:
        raise ParameterError(f"rig.slip must be a list of slips, not shape {slips.shape}", field="slip", value=slip)
    check_range("rig", "slip", slips, "", low=-1.0, high=1.0, hint="Slip is a ratio in [-1, 1] (0.2 means 20 %).")
    return slips


def rig(wheel, soil, normal_load, slip=None, *, points=DEFAULT_POINTS, bulldozing=None,
        braked=False, model=None) -> RigResult:
    """Sweep a wheel on a soil through slip at one or more normal loads (a single-wheel test rig).

    Parameters
    ----------
    wheel : WheelParameter
        The wheel.
    soil : SoilParameter or str
        The soil, or the name of a soil preset (``terramech soils``).
    normal_load : float or sequence of float
        Normal load(s) W on the wheel, each > 0; one curve per load. [N]
    slip : sequence of float, optional
        The slips of the sweep, each in [-1, 1]; ``points`` values evenly from -1 to 1
        if omitted. [-]
    points : int
        Number of slips of the default sweep (>= 2).
    bulldozing : bool, optional
        Whether the wheel bulldozes (a leading wheel, eq. 17); by default the model's
        ``bulldozing`` (on).  White paper only.
    braked : bool
        Whether the brakes are engaged (selects the rolling coefficient, eq. 15).
        White paper only (with Wong-Reece a negative slip is a braked wheel).
    model : WheelModel, optional
        The wheel-soil model: the white paper's (default) or Wong-Reece's, with its options.

    Returns
    -------
    RigResult
        Curves of shape (loads, slips), the self-propelled and peak-efficiency slips
        per load.  The module docstring defines every quantity.
    """
    if isinstance(soil, str):
        soil = SoilParameter.from_preset(soil)
    model = WheelModel() if model is None else model
    if not isinstance(model, WheelModel):
        raise TypeError(f"rig.model must be a terramech.WheelModel, not {type(model).__name__}")
    if model.is_wong_reece:
        if bulldozing is not None:
            raise ParameterError(f"rig.bulldozing = {bulldozing!r}: bulldozing is an option of the white paper's "
                                 "model; the Wong-Reece model's resistance has no separate bulldozing term (leave "
                                 "bulldozing out)", field="bulldozing", value=bulldozing)
        if braked:
            raise ParameterError("rig.braked = True: the braked rolling coefficient is the white paper's model's; "
                                 "with Wong-Reece a negative slip is a braked wheel (leave braked out)",
                                 field="braked", value=braked)
        return _rig_wong_reece(wheel, soil, _loads(normal_load), _slips(slip, points), model)
    bulldozing = model.bulldozing if bulldozing is None else bulldozing
    resistance = WheelResistance(WheelSoilContact(soil, wheel))
    loads = _loads(normal_load)
    slips = _slips(slip, points)
    forces = resistance.evaluate(loads[:, None], slip=slips[None, :], bulldozing=bool(bulldozing),
                                 braked=bool(braked))
    radius = wheel.radius
    thrust = forces.tractive_force
    pull = forces.drawbar_pull
    torque = radius * thrust
    efficiency = _efficiency(pull, thrust, slips[None, :])

    # the slip-independent terms of each load, for the two marked points
    resistance_of_load = forces.total_resistance[:, 0]
    ideal = forces.ideal_tractive_force[:, 0]
    length = forces.contact_length[:, 0]
    self_propelled = _self_propelled(ideal, length, soil.shear_modulus, resistance_of_load)
    peak_slip, peak = _peak_efficiency(ideal, length, soil.shear_modulus, resistance_of_load, self_propelled)
    return RigResult(
        wheel=wheel, soil=soil, normal_load=loads, slip=slips, drawbar_pull=pull,
        drawbar_pull_coefficient=pull / loads[:, None], tractive_force=thrust,
        motion_resistance=forces.total_resistance, driving_torque=torque, sinkage=forces.sinkage,
        tractive_efficiency=efficiency, self_propelled_slip=self_propelled, peak_efficiency_slip=peak_slip,
        peak_efficiency=peak, bulldozing=bool(bulldozing), braked=bool(braked),
        model=model.replace(bulldozing=bool(bulldozing)), embedded=np.broadcast_to(forces.embedded, pull.shape).copy())


def _rig_wong_reece(wheel, soil, loads, slips, model) -> RigResult:
    """The rig's curves and marked slips by the Wong-Reece model."""
    resistance = model.resistance(WheelSoilContact(soil, wheel))
    soil.require("shear_modulus", "the shear stress of the Wong-Reece model")
    forces = resistance.evaluate(loads[:, None], slip=slips[None, :])
    radius = wheel.radius
    efficiency = _wr_efficiency(forces.drawbar_pull, forces.driving_torque, slips[None, :], radius)

    def pull(s):
        return resistance.evaluate(loads, slip=s).drawbar_pull

    def eta(s):
        f = resistance.evaluate(loads, slip=s)
        return _wr_efficiency(f.drawbar_pull, f.driving_torque, s, radius)

    self_propelled = _wr_self_propelled(pull, loads.size)
    peak_slip, peak = _golden_peak(eta, self_propelled)
    pull_grid = forces.drawbar_pull
    return RigResult(
        wheel=wheel, soil=soil, normal_load=loads, slip=slips, drawbar_pull=pull_grid,
        drawbar_pull_coefficient=pull_grid / loads[:, None], tractive_force=forces.tractive_force,
        motion_resistance=forces.total_resistance, driving_torque=forces.driving_torque, sinkage=forces.sinkage,
        tractive_efficiency=efficiency, self_propelled_slip=self_propelled, peak_efficiency_slip=peak_slip,
        peak_efficiency=peak, bulldozing=False, braked=False, model=model,
        embedded=np.broadcast_to(forces.embedded, pull_grid.shape).copy())


def _wr_efficiency(pull, torque, slip, radius):
    """eta = DP V / (T omega) = DP (1 - s) r / T for driving slips with DP > 0 and T > 0, else 0."""
    useful = (slip > 0.0) & (pull > 0.0) & (torque > 0.0)
    return np.where(useful, pull * (1.0 - slip) * radius / np.where(useful, torque, 1.0), 0.0)


# The self-propelled slip and the efficiency peak are found to this slip (each Wong-Reece step costs a solve),
# and 1e-12 is far below any slip a rig or a controller can hold.
_SLIP_TOLERANCE = 1e-12


_WR_SCAN = 100   # slips 0, 0.01, ..., 1 bracket the first root of DP


def _wr_self_propelled(pull, count):
    """The smallest driving slip where DP(s) = 0, per load; NaN where DP < 0 on the whole scan, 0 where DP(0) >= 0.

    DP rises with slip from DP(0) < 0 but need not rise all the way to s = 1 (at high
    slip the maximum-stress angle moves forward and the resistance grows), so the root
    is bracketed by a scan in steps of 0.01 (the first step where DP turns >= 0), then
    bisected to hi - lo <= 1e-12 with DP(lo) < 0 <= DP(hi); hi is returned.
    """
    grid = np.linspace(0.0, 1.0, _WR_SCAN + 1)
    values = np.stack([pull(np.full(count, s)) for s in grid], axis=1)     # (loads, scan)
    at_zero = values[:, 0] >= 0.0
    turned = values >= 0.0
    exists = turned.any(axis=1)
    first = np.where(exists, np.argmax(turned, axis=1), 1)
    lo = grid[np.maximum(first - 1, 0)]
    hi = grid[np.maximum(first, 1)]
    while np.any(hi - lo > _SLIP_TOLERANCE):   # about 34 halvings from a 0.01 bracket
        mid = 0.5 * (lo + hi)
        below = pull(mid) < 0.0
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.where(at_zero, 0.0, np.where(exists, hi, np.nan))


def _golden_peak(eta, self_propelled):
    """(slip, efficiency) of the highest efficiency on [s_sp, 1] per load by golden-section search.

    Stops when the bracket is below 1e-12 in slip; NaN and 0 where there is no positive efficiency.
    """
    found = np.isfinite(self_propelled)
    a = np.where(found, self_propelled, 0.0)
    b = np.ones_like(a)
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc, fd = eta(c), eta(d)
    for _ in range(200):   # 0.618**60 < 1e-12
        if np.all(b - a <= _SLIP_TOLERANCE):
            break
        left = fc >= fd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c_new = np.where(left, b - _GOLDEN * (b - a), d)
        d_new = np.where(left, c, a + _GOLDEN * (b - a))
        fc_new = np.where(left, eta(c_new), fd)
        fd_new = np.where(left, fc, eta(d_new))
        c, d, fc, fd = c_new, d_new, fc_new, fd_new
    s = 0.5 * (a + b)
    best = eta(s)
    useful = found & (best > 0.0)
    return np.where(useful, s, np.nan), np.where(useful, best, 0.0)


def _efficiency(pull, thrust, slip):
    """eta = (DP / H)(1 - s) for driving slips with DP > 0 and H > 0, else 0 (Wong 2008)."""
    useful = (slip > 0.0) & (pull > 0.0) & (thrust > 0.0)
    return np.where(useful, pull / np.where(useful, thrust, 1.0) * (1.0 - slip), 0.0)


def _pull(s, ideal, length, shear_modulus, resistance):
    """DP(s) = H(s) - R on the exact formula, per load (eq. 23/26 bracket times the ideal thrust)."""
    return ideal * f.shear_displacement_factor(s, length, shear_modulus) - resistance


def _self_propelled(ideal, length, shear_modulus, resistance):
    """The driving slip where DP = 0, per load, by bisection on the formula; NaN where none.

    DP rises with slip (the bracket is increasing), DP(0) = -R <= 0; the root is in
    [0, 1] where DP(1) >= 0.  The bisection halves [lo, hi] until the two are adjacent
    floats: the result is the smallest float with DP >= 0.
    """
    lo = np.zeros_like(ideal)
    hi = np.ones_like(ideal)
    exists = _pull(hi, ideal, length, shear_modulus, resistance) >= 0.0
    at_zero = resistance <= 0.0
    for _ in range(1100):  # float64 bisection on [0, 1] ends in at most ~1075 halvings; ~60 in practice
        mid = 0.5 * (lo + hi)
        open_ = (mid > lo) & (mid < hi)
        if not open_.any():
            break
        below = _pull(mid, ideal, length, shear_modulus, resistance) < 0.0
        lo = np.where(open_ & below, mid, lo)
        hi = np.where(open_ & ~below, mid, hi)
    return np.where(at_zero, 0.0, np.where(exists, hi, np.nan))


def _peak_efficiency(ideal, length, shear_modulus, resistance, self_propelled):
    """(slip, efficiency) of the highest tractive efficiency per load, by golden-section search.

    eta(s) = (1 - R / H(s))(1 - s) on [s_sp, 1] is log-concave (H is increasing and
    concave), so golden-section search converges to its one maximum; the search stops
    when the bracket is below 1e-12 in slip.
    """

    def eta(s):
        thrust = ideal * f.shear_displacement_factor(s, length, shear_modulus)
        return _efficiency(thrust - resistance, thrust, s)

    return _golden_peak(eta, self_propelled)


# --------------------------------------------------------------------------- plot


def plot_rig(result: RigResult, path, *, title=None):
    """Three panels against slip, one curve per load: DP/W, driving torque, tractive efficiency.

    The self-propelled point (DP = 0) is marked on the first panel, the peak
    efficiency on the third.  matplotlib is imported here (Agg canvas, no pyplot).

    Returns
    -------
    pathlib.Path
        ``path``, written atomically.
    """
    from .plotting import _matplotlib, save_figure

    Figure, _ = _matplotlib()
    figure = Figure(figsize=(7.5, 8.4), dpi=110, layout="constrained")
    panels = figure.subplots(3, 1, sharex=True)
    colors = [f"C{i}" for i in range(10)]
    for i, load in enumerate(result.normal_load):
        color = colors[i % len(colors)]
        s0, sp, peak = result.self_propelled_slip[i], result.peak_efficiency_slip[i], result.peak_efficiency[i]
        label = (f"W = {load:g} N: DP = 0 at s = {s0:.3f}" if np.isfinite(s0) else f"W = {load:g} N: DP < 0")
        if np.isfinite(sp):
            label += f", peak {peak:.3f} at s = {sp:.3f}"
        panels[0].plot(result.slip, result.drawbar_pull_coefficient[i], color=color, linewidth=1.6, label=label)
        panels[1].plot(result.slip, result.driving_torque[i], color=color, linewidth=1.6)
        panels[2].plot(result.slip, result.tractive_efficiency[i], color=color, linewidth=1.6)
        if np.isfinite(s0):
            panels[0].plot([s0], [0.0], "o", color=color, markersize=5)
        if np.isfinite(sp):
            panels[2].plot([sp], [peak], "o", color=color, markersize=5)
    for axes in panels:
        axes.axhline(0.0, color="0.25", linewidth=0.9)
        axes.axvline(0.0, color="0.25", linewidth=0.9)
        axes.grid(True, color="0.9", linewidth=0.6)
    panels[0].set_ylabel("drawbar-pull coefficient DP/W [-]")
    panels[1].set_ylabel("driving torque T [N m]" if result.model.is_wong_reece else "driving torque T = r H [N m]")
    panels[2].set_ylabel("tractive efficiency [-]")
    panels[2].set_xlabel("slip $s$ [-]   (negative: braking, positive: driving)")
    panels[2].set_xlim(float(result.slip.min()), float(result.slip.max()))
    panels[0].legend(loc="lower right", fontsize=7, title="self-propelled point (o) and peak efficiency",
                     title_fontsize=7)
    if title is None:
        wheel, soil = result.wheel, result.soil
        grousers = f", {wheel.grouser_count} grousers" if wheel.has_grousers else ""
        title = (f"single-wheel rig: D = {wheel.diameter:g} m, b = {wheel.width:g} m{grousers} on "
                 f"{soil.name or 'soil'}{', Wong-Reece' if result.model.is_wong_reece else ''}"
                 f"{', bulldozing' if result.bulldozing else ''}"
                 f"{', braked' if result.braked else ''}")
    panels[0].set_title(title, fontsize=9)
    return save_figure(figure, path)
