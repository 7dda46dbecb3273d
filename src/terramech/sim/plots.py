"""Plots of a rover run: the dashboard against time and the traverse profile (matplotlib, optional)."""

from __future__ import annotations

import numpy as np

from ..plotting import _matplotlib, save_figure
from .torques import REGIMES

__all__ = ["plot_dashboard", "plot_profile"]

_REGIME_COLOURS = {"roll": "tab:green", "stall": "tab:orange", "slip": "tab:blue", "spin": "tab:red"}


def plot_dashboard(result, index, path):
    """Speed, slip, sinkage, torques and regimes against time for rover ``index`` of a BatchResult."""
    Figure, _ = _matplotlib()
    ts = result.timeseries
    t = ts["time"][:, index]
    names = result.wheel_names
    fig = Figure(figsize=(10, 12), constrained_layout=True)
    axes = fig.subplots(5, 1, sharex=True)
    ax = axes[0]
    ax.plot(t, ts["speed"][:, index], label="speed")
    ax.plot(t, ts["target_speed"][:, index], "--", color="grey", label="target speed")
    ax.set_ylabel("speed [m/s]")
    ax.legend(loc="best")
    ax = axes[1]
    for w, name in enumerate(names):
        ax.plot(t, ts["slip"][:, index, w], label=name, lw=1)
    ax.set_ylabel("slip [-]")
    ax.axhline(0.0, color="black", lw=0.5)
    ax.legend(loc="best", fontsize="small", ncol=2)
    ax = axes[2]
    for w, name in enumerate(names):
        ax.plot(t, 1e3 * ts["sinkage"][:, index, w], label=name, lw=1)
    ax.set_ylabel("sinkage [mm]")
    ax = axes[3]
    for w, name in enumerate(names):
        ax.plot(t, ts["motor_torque"][:, index, w], lw=1, label=f"{name} motor")
    ax.plot(t, -ts["brake_torque"][:, index].mean(axis=1), color="black", lw=1, label="brake (mean, negative)")
    ax.set_ylabel("torque [N m]")
    ax.axhline(0.0, color="black", lw=0.5)
    ax.legend(loc="best", fontsize="small", ncol=2)
    ax = axes[4]
    regime = ts["regime"][:, index]
    for w in range(len(names)):
        for code, label in enumerate(REGIMES):
            mask = regime[:, w] == code
            if mask.any():
                ax.scatter(t[mask], np.full(mask.sum(), w), s=4, marker="s", color=_REGIME_COLOURS[label],
                           label=label if w == 0 or label not in ax.get_legend_handles_labels()[1] else None)
    ax.set_yticks(range(len(names)), names)
    ax.set_ylabel("regime")
    ax.set_xlabel("time [s]")
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(unique.values(), unique.keys(), loc="upper right", fontsize="small", ncol=4)
    fig.suptitle(f"{result.names[index]}: speed, slip, sinkage, torques and regimes")
    return save_figure(fig, path)


def plot_profile(result, index, path, terrain=None):
    """The traverse: terrain elevation against distance and where the rover went."""
    Figure, _ = _matplotlib()
    ts = result.timeseries
    fig = Figure(figsize=(10, 4), constrained_layout=True)
    ax = fig.subplots()
    if terrain is not None:
        ax.plot(terrain.distance, terrain.elevation, color="saddlebrown", lw=4, alpha=0.6, label="terrain")
        ends = [*terrain.zone_start[1:], terrain.length]
        for k, (zone, end) in enumerate(zip(terrain.zones, ends)):
            ax.axvspan(zone.start, end, color="khaki" if k % 2 == 0 else "tan", alpha=0.25, lw=0)
            ax.text(0.5 * (zone.start + end), 1.0, zone.soil.name or zone.soil.source or f"soil zone {k + 1}",
                    transform=ax.get_xaxis_transform(), ha="center", va="bottom", fontsize="small")
    ax.plot(ts["position"][:, index], ts["elevation"][:, index], "--", color="tab:blue", lw=1.5,
            label="rover track")
    ax.plot(ts["position"][-1, index], ts["elevation"][-1, index], "o", color="tab:red", label="end")
    ax.set_xlabel("horizontal distance [m]")
    ax.set_ylabel("elevation [m]")
    ax.legend(loc="best")
    ax.set_title(f"{result.names[index]}: traverse profile", pad=18)
    return save_figure(fig, path)
