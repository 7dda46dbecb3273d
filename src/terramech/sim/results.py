"""Writing and reading a run's results directory.

A run writes into a temporary sibling directory (``.NAME.partial-XXXX``) and renames
it to its final name only when every file is complete, so an interrupted or killed
run never leaves a directory that looks complete.  Contents:

``summary.json``   the run's figures (see :data:`SUMMARY_KEYS`), the package version
                   and the models' references;
``timeseries.csv`` one row per recorded step, units in the header (``speed [m/s]``,
                   ``axle1_left.sinkage [m]``);
``config.toml``    the fully resolved config: ``terramech run DIR/config.toml``
                   reproduces the run exactly;
``dashboard.png``, ``profile.png``   plots (with the ``plot`` extra installed).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import tempfile
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .torques import REGIMES

__all__ = ["RunResult", "write_run", "load_result", "check_replaceable", "SUMMARY_KEYS", "REFERENCES"]

SUMMARY_KEYS = ("termination", "distance", "duration", "energy", "energy_per_distance", "max_sinkage",
                "mean_slip", "regime_fraction", "safe_load_exceeded", "stuck_position")

REFERENCES = [
    "Li & Bingham, Terramechanics for LTV Modeling and Simulation, NASA JSC white paper",
    "Bekker, Theory of Land Locomotion (1956); Introduction to Terrain-Vehicle Systems (1969)",
    "Wong, Theory of Ground Vehicles, 4th ed. (2008)",
    "Janosi & Hanamoto, The analytical determination of drawbar pull as a function of slip (1961)",
    "Terzaghi, Theoretical Soil Mechanics (1943); Coduto, Foundation Design (2001)",
    "Carrier, Olhoeft & Mendell, Physical properties of the lunar surface, Lunar Sourcebook (1991)",
]


@dataclass
class RunResult:
    """A run's results as loaded back: summary, resolved config and timeseries."""

    path: Path
    summary: dict
    config: dict
    timeseries: dict = field(default_factory=dict)   # column name (no unit) -> ndarray
    units: dict = field(default_factory=dict)        # column name -> unit

    def to_pandas(self):
        """The timeseries as a pandas DataFrame (needs pandas: ``pip install "terramech[pandas]"``)."""
        import pandas as pd

        return pd.DataFrame(self.timeseries)

    def __getitem__(self, column):
        return self.timeseries[column]


def _columns(result, index: int) -> list[tuple[str, str, np.ndarray]]:
    ts, units = result.timeseries, result.units
    cols = []
    for name in ("time", "position", "elevation", "speed", "target_speed", "slope", "energy"):
        cols.append((name, units[name], ts[name][:, index]))
    for w, wheel in enumerate(result.wheel_names):
        for name in ("normal_load", "sinkage", "slip", "tractive_force", "resistance", "motor_torque",
                     "brake_torque", "angular_speed", "regime"):
            values = ts[name][:, index, w]
            if name == "regime":
                values = np.asarray(REGIMES, dtype=object)[values]
            cols.append((f"{wheel}.{name}", units[name], values))
    return cols


def timeseries_csv(result, index: int = 0) -> str:
    """The CSV text of one rover's recorded channels."""
    if not result.timeseries:
        return ""
    cols = _columns(result, index)
    header = [f"{name} [{unit}]" for name, unit, _ in cols]
    text_cols = [np.char.mod("%.10g", v.astype(float)) if v.dtype != object else v.astype(str) for _, _, v in cols]
    rows = np.stack(text_cols, axis=1)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows.tolist())
    return buffer.getvalue()


def write_run(out: Path, summary: dict, result, config_toml: str, *, index: int = 0, plots: bool = True,
              scenario_name: str = "") -> tuple[Path, list[str]]:
    """Write one rover's results to ``out`` atomically; returns (out, notes)."""
    from .. import __version__

    out = Path(out)
    check_replaceable(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    notes = []
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    try:
        tmp.chmod(0o777 & ~umask)  # mkdtemp makes it private; the result is an ordinary directory
        document = {**summary, "scenario": scenario_name, "terramech_version": __version__,
                    "wheels": list(result.wheel_names), "references": REFERENCES}
        (tmp / "config.toml").write_text(config_toml, encoding="utf-8")
        (tmp / "timeseries.csv").write_text(timeseries_csv(result, index), encoding="utf-8")
        if plots:
            try:
                from .plots import plot_dashboard, plot_profile

                plot_dashboard(result, index, tmp / "dashboard.png")
                plot_profile(result, index, tmp / "profile.png", terrain=result.terrain)
            except ImportError:
                notes.append('plots skipped: matplotlib is not installed (pip install "terramech[plot]")')
        # summary.json last: its presence marks a complete directory
        (tmp / "summary.json").write_text(json.dumps(document, indent=2, allow_nan=False) + "\n",
                                          encoding="utf-8")
        if out.exists():
            # an empty placeholder that rename may replace: unique even after a killed run
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old)
            try:
                os.replace(tmp, out)
            except BaseException:
                os.replace(old, out)  # put the earlier result back
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out, notes


RESULT_FILES = ("summary.json", "timeseries.csv", "config.toml", "dashboard.png", "profile.png")


def check_replaceable(out: Path):
    """Refuse to replace anything but an earlier result: ``--out ~/project`` must not delete a project."""
    from ..errors import TerramechError

    if not out.exists() and not out.is_symlink():
        return
    if out.is_symlink() or not out.is_dir():
        raise TerramechError(f"{out} exists and is not a plain directory; choose another results directory")
    foreign = sorted(p.name for p in out.iterdir() if p.name not in RESULT_FILES)
    if foreign:
        raise TerramechError(f"{out} exists and is not a terramech result (it holds {', '.join(foreign[:3])}"
                             f"{', ...' if len(foreign) > 3 else ''}); choose another results directory")


def load_result(path) -> RunResult:
    """Load a results directory written by ``terramech run`` (summary, config and timeseries).

    >>> result = load_result("out/apollo15-traverse")        # doctest: +SKIP
    >>> result.summary["distance"], result["speed"][-1]       # doctest: +SKIP
    """
    path = Path(path)
    summary_file = path / "summary.json"
    if not summary_file.is_file():
        from ..errors import TerramechError

        raise TerramechError(f"{path} is not a complete terramech result (no summary.json)")
    summary = json.loads(summary_file.read_text(encoding="utf-8"))
    config = tomllib.loads((path / "config.toml").read_text(encoding="utf-8"))
    timeseries, units = {}, {}
    csv_file = path / "timeseries.csv"
    if csv_file.is_file() and csv_file.stat().st_size > 0:
        with csv_file.open(newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
        header, body = rows[0], rows[1:]
        columns = list(zip(*body)) if body else [()] * len(header)
        for title, values in zip(header, columns):
            name, _, unit = title.partition(" [")
            unit = unit.rstrip("]")
            if name.endswith(".regime"):
                timeseries[name] = np.array(values, dtype=str)
            else:
                timeseries[name] = np.array(values, dtype=float)
            units[name] = unit
    return RunResult(path=path, summary=summary, config=config, timeseries=timeseries, units=units)
