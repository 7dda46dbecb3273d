"""A route study's figures and files: ``segments.csv``, ``runs.csv``, ``summary.json``, ``config.toml``, PNGs.

Written as a run's results are: into a temporary sibling directory, ``summary.json``
last, then renamed into place under a lock with signals held
(:func:`terramech.sim.results.put_in_place`); an interrupted study leaves the earlier one
in place, and a directory that is not a route study is never replaced.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .montecarlo import PERCENTILES, percentiles
from .results import csv_text

__all__ = ["analyse", "write_route_study", "check_route_replaceable", "ROUTE_FILES", "segment_interval",
           "paired_difference"]

ROUTE_FILES = ("segments.csv", "runs.csv", "summary.json", "config.toml", "risk-map.png", "along-track.png")


def segment_interval(stuck: int, runs: int):
    """(p, low, high): the fraction stuck and its 95 % interval (Wilson; exact upper bound for none stuck)."""
    from scipy.stats import binomtest

    if runs == 0:
        return None, None, None
    if stuck == 0:
        return 0.0, 0.0, float(1.0 - 0.025 ** (1.0 / runs))   # Clopper-Pearson: the exact two-sided 95 % bound
    ci = binomtest(stuck, runs).proportion_ci(confidence_level=0.95, method="wilson")
    return stuck / runs, float(ci.low), float(ci.high)


def paired_difference(a, b, bounds=None):
    """(mean of a - b, its 95 % t interval) over pairs where both are defined; (None, None) for < 2 pairs.

    ``bounds`` clips the interval (a difference of probabilities lies in [-1, 1]).
    """
    from scipy.stats import t

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    keep = np.isfinite(a) & np.isfinite(b)
    d = a[keep] - b[keep]
    if d.size < 2:
        return None, None
    mean = float(d.mean())
    half = float(t.ppf(0.975, d.size - 1) * d.std(ddof=1) / math.sqrt(d.size))
    low, high = mean - half, mean + half
    if bounds is not None:
        low, high = max(low, bounds[0]), min(high, bounds[1])
    return mean, [low, high]


def _cvar95(values) -> float | None:
    """Mean of the worst (largest) 5 % of the defined values (conditional value at risk at 95 %)."""
    v = np.sort(np.asarray([x for x in values if x is not None], dtype=float))
    if v.size == 0:
        return None
    tail = max(1, int(math.ceil(0.05 * v.size)))
    return float(v[-tail:].mean())


def _floats(rows, key):
    return np.array([np.nan if r[key] is None else float(r[key]) for r in rows])


def analyse(study, profiles, names, keys, values, rows, edges, cross_slope_limit):
    """(segments columns, runs columns, summary) of a route study's rows (sample-major, routes within)."""
    count = len(names)
    samples = study["samples"]
    segments = {c: [] for c in ("route", "segment", "start [m]", "end [m]", "runs", "stuck_runs", "p_stuck",
                                "p_stuck_low", "p_stuck_high", "halted_runs", "p_reach", "max_cross_slope [deg]",
                                "cross_slope_flag", "max_slope [deg]", "soil_classes", "energy_median [J]")}
    summary_routes = []
    by_route = {}
    for r, (name, profile) in enumerate(zip(names, profiles)):
        mine = [rows[i * count + r] for i in range(samples)]
        by_route[name] = mine
        e = np.asarray(edges[name])
        final = _floats(mine, "distance")
        stuck_seg = {}
        for row in mine:
            for kind, key in (("stuck", "stuck_position"), ("halted", "halt_position")):
                if row["termination"] == kind and row[key] is not None:
                    k = int(np.clip(np.searchsorted(e, row[key], side="right") - 1, 0, e.size - 2))
                    stuck_seg.setdefault((kind, k), 0)
                    stuck_seg[(kind, k)] += 1
        for k in range(e.size - 1):
            start, end = float(e[k]), float(e[k + 1])
            reached = int(np.sum(np.nan_to_num(final, nan=-1.0) >= start)) if k else sum(
                r_["termination"] != "failed" for r_ in mine)
            stuck = stuck_seg.get(("stuck", k), 0)
            halted = stuck_seg.get(("halted", k), 0)
            p, lo, hi = segment_interval(stuck, reached)
            inside = (profile.distance >= start) & (profile.distance <= end)
            cross = float(np.degrees(np.abs(profile.cross_slope[inside]).max())) if inside.any() else 0.0
            slope = float(np.degrees(np.abs(profile.slope[inside]).max())) if inside.any() else 0.0
            classes = ";".join(str(c) for c in sorted(set(profile.soil_class[inside].tolist())))
            energies = [row["segment_energy"][k] for row in mine if row["segment_energy"][k] is not None]
            for column, value in (("route", name), ("segment", k), ("start [m]", start), ("end [m]", end),
                                  ("runs", reached), ("stuck_runs", stuck), ("p_stuck", p), ("p_stuck_low", lo),
                                  ("p_stuck_high", hi), ("halted_runs", halted), ("p_reach", reached / samples),
                                  ("max_cross_slope [deg]", cross),
                                  ("cross_slope_flag", int(cross > math.degrees(cross_slope_limit))),
                                  ("max_slope [deg]", slope), ("soil_classes", classes),
                                  ("energy_median [J]", float(np.median(energies)) if energies else None)):
                segments[column].append(value)
        summary_routes.append(_route_summary(name, profile, mine, samples, stuck_seg, e, segments, cross_slope_limit))
    runs = _runs_table(names, keys, values, rows, samples)
    summary = dict(study)
    summary["routes"] = summary_routes
    summary["runs"] = len(rows)
    if count >= 2:
        summary["comparison"] = _comparison(names, by_route)
    return segments, runs, summary


def _route_summary(name, profile, mine, samples, stuck_seg, edges, segments, cross_slope_limit):
    from .montecarlo import stuck_probability

    stuck = sum(r["termination"] == "stuck" for r in mine)
    p, interval = stuck_probability(stuck, samples)
    if stuck == 0:
        interval = [0.0, float(1.0 - 0.025 ** (1.0 / samples))]
    counts = {}
    for row in mine:
        counts[row["termination"]] = counts.get(row["termination"], 0) + 1
    positions = [r["stuck_position"] for r in mine if r["termination"] == "stuck" and r["stuck_position"] is not None]
    where = [{"segment": k, "start [m]": float(edges[k]), "end [m]": float(edges[k + 1]), "stuck_runs": n}
             for (kind, k), n in sorted(stuck_seg.items()) if kind == "stuck"]
    flagged = [k for k, (route, f) in enumerate(zip(segments["route"], segments["cross_slope_flag"]))
               if route == name and f]
    first = segments["route"].index(name)
    return {
        "name": name, "length": profile.length, "runs": samples, "stuck_runs": stuck, "p_stuck": p,
        "p_stuck_interval": interval, "p_stuck_method": "wilson (exact upper bound when none stuck)",
        "halted_runs": counts.get("halted", 0), "termination_counts": dict(sorted(counts.items())),
        "energy_per_distance_percentiles": percentiles(_floats(mine, "energy_per_distance")),
        "duration_percentiles": percentiles(_floats(mine, "duration")),
        "energy_cvar95": _cvar95([r["energy_per_distance"] for r in mine]),
        "energy_cvar95_unit": "J/m",
        "stuck_positions_percentiles": percentiles(np.asarray(positions, dtype=float)),
        "stuck_segments": where,
        "max_cross_slope_deg": float(np.degrees(np.abs(profile.cross_slope).max())),
        "cross_slope_flagged_segments": [segments["segment"][k] for k in flagged if k >= first],
    }


def _comparison(names, by_route):
    out = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            a, b = by_route[names[i]], by_route[names[j]]
            sa = [1.0 if r["termination"] == "stuck" else 0.0 for r in a]
            sb = [1.0 if r["termination"] == "stuck" else 0.0 for r in b]
            dp, dp_int = paired_difference(sa, sb, bounds=(-1.0, 1.0))
            de, de_int = paired_difference(_floats(a, "energy_per_distance"), _floats(b, "energy_per_distance"))
            out.append({"routes": [names[i], names[j]], "p_stuck_difference": dp, "p_stuck_difference_interval": dp_int,
                        "energy_per_distance_difference": de, "energy_per_distance_difference_interval": de_int,
                        "method": "paired differences over samples (common random numbers), 95 % t interval"})
    return out


def _runs_table(names, keys, values, rows, samples):
    count = len(names)
    columns = {"run": [], "sample": [], "route": []}
    for key in keys:
        columns[key.column] = []
    for c in ("termination", "distance [m]", "duration [s]", "energy [J]", "energy_per_distance [J/m]",
              "mean_slip [-]", "stuck_position [m]", "halt_position [m]", "note"):
        columns[c] = []
    plain = {"termination": "termination", "distance [m]": "distance", "duration [s]": "duration",
             "energy [J]": "energy", "energy_per_distance [J/m]": "energy_per_distance", "mean_slip [-]": "mean_slip",
             "stuck_position [m]": "stuck_position", "halt_position [m]": "halt_position", "note": "note"}
    for n, row in enumerate(rows):
        i, r = divmod(n, count)
        columns["run"].append(n)
        columns["sample"].append(i)
        columns["route"].append(names[r])
        for j, key in enumerate(keys):
            columns[key.column].append(key.cell(values[i][j]))
        for column, name in plain.items():
            columns[column].append(row[name])
    return columns


# --------------------------------------------------------------------------- writing


def check_route_replaceable(out: Path):
    """Refuse to replace anything but an earlier route study."""
    from ..errors import TerramechError

    if not out.exists() and not out.is_symlink():
        return
    if out.is_symlink() or not out.is_dir():
        raise TerramechError(f"{out} exists and is not a plain directory; choose another results directory")
    try:
        foreign = sorted(p.name for p in out.iterdir() if p.name not in ROUTE_FILES)
    except FileNotFoundError:
        return
    if foreign:
        raise TerramechError(f"{out} exists and is not a terramech route study (it holds {', '.join(foreign[:3])}"
                             f"{', ...' if len(foreign) > 3 else ''}); choose another results directory")


def write_route_study(out, segments, runs, summary, config_toml, profiles, *, plots=True) -> list[str]:
    """Write the study's directory atomically; returns notes (skipped plots)."""
    from ..sim.results import put_in_place

    out = Path(out)
    check_route_replaceable(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    notes = []
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    try:
        tmp.chmod(0o777 & ~umask)
        (tmp / "config.toml").write_text(config_toml, encoding="utf-8")
        (tmp / "segments.csv").write_text(csv_text(segments), encoding="utf-8")
        (tmp / "runs.csv").write_text(csv_text(runs), encoding="utf-8")
        if plots:
            try:
                from .route_plots import along_track, risk_map

                summary["plots"] = [risk_map(tmp / "risk-map.png", profiles, segments, runs, summary),
                                    along_track(tmp / "along-track.png", profiles, segments)]
            except ImportError:
                notes.append('plots skipped: matplotlib is not installed (pip install "terramech[plot]")')
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        put_in_place(tmp, out, check=check_route_replaceable)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return notes


__all__ += ["PERCENTILES"]
