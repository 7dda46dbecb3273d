"""Plots of a rover run: the dashboard against time and the traverse profile (matplotlib, optional).

Both figures are drawn from a :class:`RunData`, one rover's channels as 1-d arrays
(time) and 2-d arrays (time, wheel).  A :class:`RunData` comes either from a live
:class:`~terramech.sim.simulation.BatchResult` (:meth:`RunData.from_batch`, what
``terramech run`` draws) or from a saved results directory
(:meth:`RunData.from_saved`, what ``terramech plot DIR`` draws), so a saved result
redraws exactly the figures of the run.

What the figures show, beyond the recorded channels:

* wheels whose channel is identical (left = right on a straight path) are drawn as
  one line labelled so, and every line has a legend entry; legends sit outside the
  axes, so none covers data;
* terrain segment boundaries and soil-zone boundaries are vertical lines on every time
  plot; stops (target speed 0) are shaded; a stuck rover's end is marked;
* the torque panel draws each driven axle's torque limit (the motor's torque-speed
  line at the wheel's recorded angular speed) and takes its limits from the run after
  the start transient, which is shaded and named when it goes off scale;
* the profile states its vertical exaggeration and marks the stops, the end and the
  stuck point.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..sim.terrain import SoilZone, Terrain
from ..sim.torques import REGIMES
from .canvas import _matplotlib, save_figure

__all__ = ["RunData", "plot_dashboard", "plot_profile", "draw_dashboard", "draw_profile", "dashboard_figure",
           "profile_figure", "plot_saved", "START_TRANSIENT", "NICE_EXAGGERATIONS"]

REGIME_COLOURS = {"roll": "tab:green", "stall": "tab:orange", "slip": "tab:blue", "spin": "tab:red"}
AXLE_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink")
SIDE_STYLES = ("-", "--", ":", "-.")

# Seconds after the start whose values do not set the torque and sinkage axis limits:
# a standing start asks for the stall torque for a fraction of a second.
START_TRANSIENT = 1.0
# Vertical exaggerations the profile may use, largest that fits the data first.
NICE_EXAGGERATIONS = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000)

WHEEL_SERIES = ("normal_load", "sinkage", "slip", "tractive_force", "resistance", "motor_torque",
                "brake_torque", "angular_speed")
ROVER_SERIES = ("position", "elevation", "speed", "target_speed", "slope", "energy")


@dataclass
class RunData:
    """One rover's run, ready to plot (SI units).

    ``rover`` maps channel name to a (T,) array, ``wheel`` maps channel name to a
    (T, W) array, ``regime`` holds regime codes (indices into ``REGIMES``), (T, W).
    ``stall_torque``, ``max_wheel_speed`` and ``rated_power`` are per wheel, (W,), 0, inf
    and inf for an undriven wheel (``rated_power`` inf for a drive without a power
    limit); ``None`` when the rover's drive is not known.
    """

    name: str
    time: np.ndarray
    rover: dict
    wheels: list
    wheel: dict
    regime: np.ndarray
    summary: dict
    terrain: Terrain | None = None
    stall_torque: np.ndarray | None = None
    max_wheel_speed: np.ndarray | None = None
    rated_power: np.ndarray | None = None
    stops: list = field(default_factory=list)      # (position [m], duration [s])

    @classmethod
    def from_batch(cls, result, index: int = 0, config=None) -> RunData:
        """Rover ``index`` of a BatchResult; ``config`` (ScenarioConfig, dict or TOML text) adds the drive."""
        ts = result.timeseries
        if not ts:
            raise ValueError("the run recorded no timeseries (record=False); there is nothing to plot")
        scenario = _scenario(config)
        data = cls(name=str(result.names[index]), time=np.asarray(ts["time"][:, index], dtype=float),
                   rover={n: np.asarray(ts[n][:, index], dtype=float) for n in ROVER_SERIES},
                   wheels=list(result.wheel_names),
                   wheel={n: np.asarray(ts[n][:, index, :], dtype=float) for n in WHEEL_SERIES},
                   regime=np.asarray(ts["regime"][:, index, :], dtype=int),
                   summary=dict(result.summary[index]), terrain=result.terrain)
        if scenario is not None:
            data._add_config(scenario)
        return data

    @classmethod
    def from_saved(cls, saved) -> RunData:
        """A saved results directory as loaded by :func:`~terramech.load_result` (or its path)."""
        if not hasattr(saved, "timeseries"):
            from ..sim.results import load_result

            saved = load_result(saved)
        ts = saved.timeseries
        if not ts:
            raise ValueError(f"{saved.path}: timeseries.csv holds no rows; there is nothing to plot")
        wheels = list(saved.summary.get("wheels") or _wheels_of_columns(ts))
        codes = {name: code for code, name in enumerate(REGIMES)}
        regime = np.stack([np.array([codes[v] for v in ts[f"{w}.regime"]], dtype=int) for w in wheels], axis=1)
        scenario = _scenario(saved.config)
        data = cls(name=str(saved.summary.get("scenario") or saved.config.get("scenario", {}).get("name", "")),
                   time=np.asarray(ts["time"], dtype=float),
                   rover={n: np.asarray(ts[n], dtype=float) for n in ROVER_SERIES},
                   wheels=wheels,
                   wheel={n: np.stack([np.asarray(ts[f"{w}.{n}"], dtype=float) for w in wheels], axis=1)
                          for n in WHEEL_SERIES},
                   regime=regime, summary=dict(saved.summary),
                   terrain=_terrain(scenario) if scenario is not None else None)
        if scenario is not None:
            data._add_config(scenario)
        return data

    def _add_config(self, scenario) -> None:
        """Drive limits per wheel and the stops, from a validated ScenarioConfig."""
        rover = scenario.rover
        front_first = sorted(rover.axles, key=lambda a: a.position, reverse=True)
        stall, top, power = [], [], []
        for name in self.wheels:
            axle_label = name.split("_", 1)[0]                   # "axle1": axle 1 is the front axle
            axle = front_first[int(axle_label.removeprefix("axle")) - 1]
            drive = (axle.drive or rover.drive) if axle.driven else None
            stall.append(drive.motor_torque * drive.gear_ratio if drive else 0.0)
            top.append(drive.max_motor_speed / drive.gear_ratio if drive else math.inf)
            power.append(drive.rated_power if drive and drive.rated_power is not None else math.inf)
        self.stall_torque, self.max_wheel_speed = np.array(stall), np.array(top)
        self.rated_power = np.array(power)
        self.stops = [(stop.position, stop.duration) for stop in scenario.controller.stops]

    @property
    def stuck(self) -> bool:
        return self.summary.get("termination") == "stuck"


def _wheels_of_columns(ts: dict) -> list[str]:
    return list(dict.fromkeys(name.split(".", 1)[0] for name in ts if name.endswith(".regime")))


def _scenario(config):
    """A validated ScenarioConfig from a ScenarioConfig, a dict or TOML text; None if not given."""
    if config is None:
        return None
    from ..config import ScenarioConfig, validate

    if isinstance(config, ScenarioConfig):
        return config
    if isinstance(config, (str, bytes)):
        config = tomllib.loads(config if isinstance(config, str) else config.decode("utf-8"))
    # The figures need the rover, the terrain and the controller, not the numerical settings:
    # leaving [simulation] out keeps results of other terramech versions drawable.
    return validate({key: value for key, value in config.items() if key != "simulation"}, "config.toml")


def _terrain(scenario) -> Terrain:
    from ..soil import SoilParameter

    if getattr(scenario.terrain, "site", None) is not None:
        from ..maps.scenario import terrain_of

        return terrain_of(scenario.terrain)
    zones = [SoilZone(start=z.start, soil=SoilParameter(**z.soil_values())) for z in scenario.terrain.soil]
    distance, elevation = scenario.terrain.points()
    return Terrain(distance, elevation, zones)


# --------------------------------------------------------------------------- the two figures of a run


def plot_dashboard(result, index, path, *, config=None):
    """Draw the dashboard of rover ``index`` of a BatchResult into ``path``.

    ``config`` (the run's ScenarioConfig, its dict or TOML text) gives the motor limits
    and the stops; when omitted, a ``config.toml`` beside ``path`` (as ``terramech run``
    writes it before its plots) is read.
    """
    if config is None and (Path(path).parent / "config.toml").is_file():
        config = (Path(path).parent / "config.toml").read_text(encoding="utf-8")
    return draw_dashboard(RunData.from_batch(result, index, config), path)


def plot_profile(result, index, path, terrain=None, *, config=None):
    """Draw the traverse profile of rover ``index`` of a BatchResult into ``path`` (see plot_dashboard)."""
    if config is None and (Path(path).parent / "config.toml").is_file():
        config = (Path(path).parent / "config.toml").read_text(encoding="utf-8")
    data = RunData.from_batch(result, index, config)
    if terrain is not None:
        data.terrain = terrain
    return draw_profile(data, path)


# --------------------------------------------------------------------------- dashboard


def _wheel_groups(wheels, values):
    """``[(label, colour, style, series)]``: one line per axle where its wheels agree, else one per wheel.

    ``values`` is (T, W), wheels named ``axle1_left``-style; identical series (left =
    right on a straight path) share one line so that no line hides another.
    """
    if all(np.array_equal(values[:, w], values[:, 0]) for w in range(1, len(wheels))):
        return [("all wheels" if len(wheels) > 1 else wheels[0], AXLE_COLOURS[0], "-", values[:, 0])]
    axles = {}
    for w, name in enumerate(wheels):
        axles.setdefault(name.split("_", 1)[0], []).append(w)
    groups = []
    for k, (axle, members) in enumerate(axles.items()):
        colour = AXLE_COLOURS[k % len(AXLE_COLOURS)]
        position = _axle_word(axle, len(axles))
        first = values[:, members[0]]
        if all(np.array_equal(values[:, m], first) for m in members[1:]):
            sides = " = ".join(wheels[m].split("_", 1)[1] for m in members)
            label = f"{position}, {sides}" if len(members) > 1 else position
            groups.append((label, colour, "-", first))
        else:
            for j, m in enumerate(members):
                side = wheels[m].split("_", 1)[1]
                groups.append((f"{position} {side}", colour, SIDE_STYLES[j % len(SIDE_STYLES)], values[:, m]))
    return groups


def _axle_word(axle: str, count: int) -> str:
    """``axle1`` -> ``axle 1 (front)``; the rearmost is ``(rear)``."""
    number = int(axle.removeprefix("axle"))
    where = " (front)" if number == 1 else " (rear)" if number == count else ""
    return f"axle {number}{where}"


def _crossing_times(data: RunData, positions) -> list[tuple[float, float]]:
    """``(position, time)`` of the first recorded time the rover reached each position."""
    x, t = data.rover["position"], data.time
    out = []
    for p in positions:
        reached = np.flatnonzero(x >= p)
        if reached.size:
            out.append((float(p), float(t[reached[0]])))
    return out


def _stop_spans(data: RunData) -> list[tuple[float, float]]:
    """Time spans with a zero target speed (a stop, or the hold at the end of a profile)."""
    halted = data.rover["target_speed"] <= 0.0
    spans, t = [], data.time
    edges = np.flatnonzero(np.diff(np.concatenate([[0], halted.astype(np.int8), [0]])))
    for start, end in zip(edges[::2], edges[1::2]):
        spans.append((float(t[start]), float(t[end - 1])))
    return spans


def _robust_limits(t, series, skip: float):
    """Axis limits from the values after ``skip`` seconds, padded; and whether the start goes off scale."""
    after = t >= t[0] + skip if t[-1] - t[0] > 3.0 * skip else np.ones_like(t, dtype=bool)
    stacked = np.concatenate([np.asarray(s)[after] for s in series])
    low, high = float(np.min(stacked)), float(np.max(stacked))
    pad = 0.08 * (high - low) or 0.05 * max(abs(high), 1e-3)
    low, high = low - pad, high + pad
    everything = np.concatenate([np.asarray(s) for s in series])
    off_scale = bool(np.any(everything < low) or np.any(everything > high))
    return (low, high), off_scale


def _legend(ax, **kwargs):
    """A legend outside the axes, on the right, so it never covers data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small",
                     **kwargs)


def _mark_time_events(ax, data: RunData, boundaries, zone_starts, stops, *, labels: bool):
    """Segment and soil-zone boundaries, stops and the stuck end on one time axis."""
    for k, (_, time) in enumerate(boundaries):
        ax.axvline(time, color="0.45", lw=0.8, ls=":", zorder=1,
                   label="terrain segment boundary" if labels and k == 0 else None)
    for k, (_, time) in enumerate(zone_starts):
        ax.axvline(time, color="saddlebrown", lw=1.0, ls="-.", zorder=1,
                   label="soil zone boundary" if labels and k == 0 else None)
    for k, (start, end) in enumerate(stops):
        ax.axvspan(start, end, color="0.85", alpha=0.6, lw=0, zorder=0,
                   label="stop (target speed 0)" if labels and k == 0 else None)
    if data.stuck:
        ax.axvline(data.time[-1], color="tab:red", lw=1.5, zorder=1,
                   label=f"stuck at {data.summary['stuck_position']:.1f} m" if labels else None)


def draw_dashboard(data: RunData, path):
    """Write the dashboard of ``data`` to ``path`` (atomically); returns ``path``."""
    return save_figure(dashboard_figure(data), path)


def dashboard_figure(data: RunData):
    """Speed, slip, sinkage, torques and regimes against time: a matplotlib Figure (Agg, no pyplot)."""
    Figure, _ = _matplotlib()
    t = data.time
    fig = Figure(figsize=(11, 12.5), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True)
    terrain = data.terrain
    boundaries = _crossing_times(data, terrain.distance[1:-1]) if terrain is not None else []
    zone_starts = _crossing_times(data, terrain.zone_start[1:]) if terrain is not None else []
    stops = _stop_spans(data)

    # 1. speed
    ax = axes[0]
    ax.plot(t, data.rover["speed"], color="tab:blue", lw=1.5, label="speed")
    ax.plot(t, data.rover["target_speed"], "--", color="0.4", lw=1.2, label="target speed")
    ax.set_ylabel("speed [m/s]")
    _mark_time_events(ax, data, boundaries, zone_starts, stops, labels=True)
    _legend(ax)
    if terrain is not None:
        _label_segments(ax, data, boundaries)

    # 2. slip
    ax = axes[1]
    ax.axhline(0.0, color="black", lw=0.5)
    for label, colour, style, series in _wheel_groups(data.wheels, data.wheel["slip"]):
        ax.plot(t, series, style, color=colour, lw=1.2, label=label)
    ax.set_ylabel("slip [-]")
    _mark_time_events(ax, data, boundaries, zone_starts, stops, labels=False)
    _legend(ax, title="slip per wheel")

    # 3. sinkage
    ax = axes[2]
    groups = _wheel_groups(data.wheels, data.wheel["sinkage"])
    for label, colour, style, series in groups:
        ax.plot(t, 1e3 * series, style, color=colour, lw=1.2, label=label)
    limits, off_scale = _robust_limits(t, [1e3 * g[3] for g in groups], START_TRANSIENT)
    ax.set_ylim(*limits)
    ax.set_ylabel("sinkage [mm]")
    _mark_time_events(ax, data, boundaries, zone_starts, stops, labels=False)
    if off_scale:
        _shade_transient(ax, t)
    _legend(ax, title="sinkage per wheel")

    # 4. torques
    ax = axes[3]
    ax.axhline(0.0, color="black", lw=0.5)
    drawn = []
    for label, colour, style, series in _wheel_groups(data.wheels, data.wheel["motor_torque"]):
        ax.plot(t, series, style, color=colour, lw=1.2, label=f"{label}: motor")
        drawn.append(series)
    if data.stall_torque is not None:
        omega = data.wheel["angular_speed"]
        from ..sim.control import available_torque

        power = data.rated_power if data.rated_power is not None else np.inf
        limit = available_torque(data.stall_torque, omega, data.max_wheel_speed, rated_power=power)
        limit_name = "torque-speed line" if np.all(np.isinf(power)) else "torque-speed line, rated power"
        for label, colour, style, series in _wheel_groups(data.wheels, limit):
            if np.any(series > 0.0):
                ax.plot(t, series, color=colour, lw=1.3, alpha=0.9, zorder=4,
                        dashes=(1, 1.5) if style == "-" else (3, 1.5, 1, 1.5),
                        label=f"{label}: motor limit ({limit_name})")
                drawn.append(series)
    brakes = data.wheel["brake_torque"]
    braked = bool(np.any(brakes > 0.0))
    if braked:
        for label, colour, style, series in _wheel_groups(data.wheels, data.wheel["brake_torque"]):
            ax.plot(t, -series, color=colour, lw=1.1, alpha=0.85, dashes=(6, 2, 1, 2) if style == "-" else (6, 2),
                    label=f"{label}: brake (drawn negative)")
            drawn.append(-series)
    limits, off_scale = _robust_limits(t, drawn, START_TRANSIENT)
    ax.set_ylim(*limits)
    ax.set_ylabel("torque at the wheel [N m]")
    _mark_time_events(ax, data, boundaries, zone_starts, stops, labels=False)
    if off_scale:
        _shade_transient(ax, t)
    _legend(ax, title=None if braked else "brakes not applied")

    # 5. regimes
    ax = axes[4]
    _draw_regimes(ax, data)
    _mark_time_events(ax, data, boundaries, zone_starts, stops, labels=False)
    ax.set_xlabel("time [s]")
    ax.set_xlim(t[0] - 0.01 * (t[-1] - t[0]), t[-1] + 0.01 * (t[-1] - t[0]))

    s = data.summary
    fig.suptitle(f"{data.name}: {s.get('termination', '')}, {s.get('distance', float('nan')):.1f} m "
                 f"in {s.get('duration', float('nan')):.1f} s")
    return fig


def _shade_transient(ax, t):
    ax.axvspan(t[0], t[0] + START_TRANSIENT, color="gold", alpha=0.3, lw=0, zorder=0,
               label=f"start transient (first {START_TRANSIENT:g} s, off scale)")


def _label_segments(ax, data: RunData, boundaries):
    """The slope of each terrain segment, above the top panel, between its boundary times."""
    terrain = data.terrain
    edges = [data.time[0], *[time for _, time in boundaries], data.time[-1]]
    reached = len(boundaries) + 1
    for k in range(min(reached, terrain.segment_slope.size)):
        start, end = edges[k], edges[k + 1]
        if end <= start:
            continue
        ax.text(0.5 * (start + end), 1.02, f"{math.degrees(terrain.segment_slope[k]):+.1f}°".replace("+0.0", "0"),
                transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize="small", color="0.3")
    ax.text(0.0, 1.12, "terrain slope per segment:", transform=ax.transAxes, ha="left", va="bottom",
            fontsize="small", color="0.3")


def _draw_regimes(ax, data: RunData):
    """One row per wheel, coloured by regime, with the share of wheel-time of each in the legend."""
    t = data.time
    step = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    from matplotlib.patches import Patch

    for w in range(len(data.wheels)):
        codes = data.regime[:, w]
        edges = np.flatnonzero(np.diff(codes)) + 1
        starts = np.concatenate([[0], edges])
        ends = np.concatenate([edges, [codes.size]])
        for code in range(len(REGIMES)):
            runs = [(t[a] - step, t[b - 1] - t[a] + step) for a, b in zip(starts, ends) if codes[a] == code]
            if runs:
                ax.broken_barh(runs, (w - 0.35, 0.7), color=REGIME_COLOURS[REGIMES[code]], lw=0)
    ax.set_yticks(range(len(data.wheels)), [_wheel_word(n, data.wheels) for n in data.wheels])
    ax.set_ylim(-0.6, len(data.wheels) - 0.4)
    ax.set_ylabel("regime per wheel")
    share = data.summary.get("regime_fraction") or {}
    handles = [Patch(color=REGIME_COLOURS[name],
                     label=f"{name} ({100 * share[name]:.1f} % of wheel-time)" if name in share else name)
               for name in REGIMES]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
              fontsize="small", title="torque regime")


def _wheel_word(name: str, wheels) -> str:
    axle, side = name.split("_", 1)
    count = len({w.split("_", 1)[0] for w in wheels})
    return f"{_axle_word(axle, count)} {side}"


# --------------------------------------------------------------------------- profile


def exaggeration_for(x_range: float, y_range: float, box_aspect: float) -> int:
    """The largest of NICE_EXAGGERATIONS at which ``y_range`` [m] fits the box height.

    ``box_aspect`` is the axes' height over its width on the page.  A y range that is
    (nearly) zero takes a floor of 1 m so that a level path is not blown up.
    """
    y_range = max(y_range, 1.0)
    natural = box_aspect * x_range / y_range
    fitting = [e for e in NICE_EXAGGERATIONS if e <= natural]
    return fitting[-1] if fitting else 1


def draw_profile(data: RunData, path):
    """Write the profile of ``data`` to ``path`` (atomically); returns ``path``."""
    return save_figure(profile_figure(data), path)


def profile_figure(data: RunData):
    """Terrain elevation against distance, the rover's track, stops, end and stuck point: a Figure."""
    Figure, _ = _matplotlib()
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    ax = fig.subplots()
    x, z = data.rover["position"], data.rover["elevation"]
    terrain = data.terrain
    if terrain is not None:
        xs, zs = terrain.distance, terrain.elevation
        ax.plot(xs, zs, color="saddlebrown", lw=3, alpha=0.7, label="terrain", zorder=2)
        ends = [*terrain.zone_start[1:], terrain.length]
        for k, (zone, end) in enumerate(zip(terrain.zones, ends)):
            ax.axvspan(zone.start, end, color="khaki" if k % 2 == 0 else "tan", alpha=0.3, lw=0, zorder=0,
                       label=f"soil: {zone.soil.name or zone.soil.source or f'zone {k + 1}'}")
        for k, slope in enumerate(terrain.segment_slope):
            mid = 0.5 * (xs[k] + xs[k + 1])
            # beside a sloped segment on its upper side (left of a climb, right of a descent), above a level one
            offset, align = ((0, 10), "center") if slope == 0 else ((-10, 4), "right") if slope > 0 else \
                ((10, 4), "left")
            ax.annotate(f"{math.degrees(slope):+.1f}°".replace("+0.0", "0"), (mid, 0.5 * (zs[k] + zs[k + 1])),
                        xytext=offset, textcoords="offset points", ha=align, va="bottom", fontsize="small",
                        color="0.25", bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    else:
        xs, zs = x, z
    ax.plot(x, z, "--", color="tab:blue", lw=1.5, label="rover track", zorder=3)
    for k, (position, duration) in enumerate(data.stops):
        ax.plot([position], [np.interp(position, xs, zs)], "v", color="0.2", markersize=8, zorder=4,
                label="stop" if k == 0 else None)
        ax.annotate(f"stop {duration:g} s", (position, np.interp(position, xs, zs)), xytext=(0, -16),
                    textcoords="offset points", ha="center", fontsize="small")
    if data.stuck:
        where = float(data.summary["stuck_position"])
        height = float(np.interp(where, xs, zs))
        ax.plot([where], [height], "X", color="tab:red", markersize=11, zorder=5, clip_on=False,
                label=f"stuck at {where:.1f} m")
    else:
        end = float(data.summary.get("distance", x[-1]))
        ax.plot([end], [np.interp(end, xs, zs)], "o", color="tab:green", markersize=7, zorder=5, clip_on=False,
                label=f"end ({data.summary.get('termination', '')}, {end:.1f} m)")
    ax.set_xlabel("horizontal distance [m]")
    ax.set_ylabel("elevation [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")
    x_low, x_high = float(min(xs[0], x.min())), float(max(xs[-1], x.max()))
    y_low, y_high = float(min(zs.min(), z.min())), float(max(zs.max(), z.max()))
    pad = 0.15 * max(y_high - y_low, 1.0)
    # The axes box is about 0.72 of the figure's width (legend on the right) and 0.8 of its height.
    box_aspect = (0.8 * 4.8) / (0.72 * 11)
    exaggeration = exaggeration_for(x_high - x_low, y_high - y_low + 2 * pad, box_aspect)
    # Fix the limits of one axis only; the aspect then widens the other one ("datalim").
    if exaggeration <= box_aspect * (x_high - x_low) / max(y_high - y_low + 2 * pad, 1.0):
        ax.set_xlim(x_low, x_high)
        ax.update_datalim([(x_low, y_low - pad), (x_high, y_high + pad)])
    else:
        ax.set_ylim(y_low - pad, y_high + pad)
    ax.set_aspect(exaggeration, adjustable="datalim")     # y drawn `exaggeration` times the x scale
    steepest = float(np.max(np.abs(terrain.segment_slope))) if terrain is not None else 0.0
    note = f"vertical exaggeration {exaggeration}×"
    if exaggeration > 1 and steepest > 0.0:
        drawn = math.degrees(math.atan(exaggeration * math.tan(steepest)))
        note += f": the steepest slope, {math.degrees(steepest):.1f}°, is drawn at {drawn:.0f}°"
    ax.text(0.0, 1.02, note, transform=ax.transAxes, ha="left", va="bottom", fontsize="small",
            color="0.2", gid="exaggeration-note")
    ax.set_title(f"{data.name}: traverse profile", pad=20)
    return fig


# --------------------------------------------------------------------------- a saved result

FIGURES = ("dashboard.png", "profile.png")


def plot_saved(result, out_dir=None) -> list[Path]:
    """Redraw every figure of a saved result; returns the paths written.

    ``result`` is a :class:`~terramech.sim.results.RunResult` (``load_result(DIR)``) or a
    results directory; ``out_dir`` defaults to the result's own directory.
    """
    _matplotlib()                      # an ImportError naming the extra before anything is written
    data = RunData.from_saved(result)
    if out_dir is None:
        out_dir = result.path if hasattr(result, "path") else Path(result)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [draw_dashboard(data, out_dir / FIGURES[0]), draw_profile(data, out_dir / FIGURES[1])]
