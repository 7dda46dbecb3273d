"""A study's table and results directory: ``runs.csv`` (and ``runs.parquet``), ``summary.json``, ``config.toml``.

``runs.csv`` has one row per run: ``run`` (its index, the ROW of ``--replay``), the varied
values in SI with their unit in the column title (``rover.wheel.diameter [m]``), then the
run's summary metrics (:data:`METRICS`).  Floats are written with ``repr``, so the values
read back are the floats that ran, and the file is the same bit for bit whenever the
same study runs again.  ``config.toml`` is the resolved base config: the run of a row is
``terramech run DIR/config.toml --set KEY=VALUE ...`` with the row's values.

The directory is written into a temporary sibling (``.NAME.partial-XXXX``) and renamed
to its name only when every file is complete, ``summary.json`` last: an interrupted
study never leaves a directory that looks complete.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

__all__ = ["METRICS", "metric_row", "StudyTable", "write_study", "check_replaceable", "read_runs", "replay_overrides"]

# summary metric -> unit ("-" for a plain number, None for text); the columns after the varied keys
METRICS = {
    "termination": None,
    "distance": "m",
    "duration": "s",
    "energy": "J",
    "energy_per_distance": "J/m",
    "mean_slip": "-",
    "max_sinkage": "m",
    "regime_fraction.roll": "-",
    "regime_fraction.stall": "-",
    "regime_fraction.slip": "-",
    "regime_fraction.spin": "-",
    "motor_limited_fraction": "-",
    "safe_load_exceeded": "-",
    "stuck_position": "m",
    "final_speed": "m/s",
    "newton_capped_steps": "-",
    "note": None,
}

STUDY_FILES = ("runs.csv", "runs.parquet", "summary.json", "config.toml")


def column_title(name: str, unit: str | None) -> str:
    return name if unit is None else f"{name} [{unit}]"


def metric_row(summary: dict | None, note: str = "") -> dict:
    """The metrics of one run's summary as plain Python values (None where undefined)."""
    row: dict = {}
    for name in METRICS:
        if name == "note":
            row[name] = note
            continue
        if summary is None:
            row[name] = "failed" if name == "termination" else None
            continue
        head, _, tail = name.partition(".")
        value = summary.get(head)
        if tail:
            value = value[tail]
        row[name] = _plain(value)
    return row


def _plain(value):
    if value is None or isinstance(value, (str, bool)):
        return value
    if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
        return int(value)
    value = float(value)
    return value if math.isfinite(value) else None


class StudyTable(dict):
    """A study's table, column title -> list of values (``pandas.DataFrame(table)`` takes it as is).

    ``summary`` is the document of ``summary.json``, ``out`` the results directory (or None),
    ``notes`` messages such as skipped plots.
    """

    def __init__(self, columns: dict, summary: dict, out=None, notes=()):
        super().__init__(columns)
        self.summary = summary
        self.out = out
        self.notes = list(notes)

    def to_pandas(self):
        """The table as a pandas DataFrame (``pip install "terramech[pandas]"``)."""
        import pandas as pd

        return pd.DataFrame(dict(self))

    @property
    def rows(self) -> int:
        return len(next(iter(self.values()), []))


def table_columns(keys, values, rows) -> dict:
    """Columns of ``runs.csv``: run index, each key's SI values, each metric."""
    columns = {"run": list(range(len(rows)))}
    for j, key in enumerate(keys):
        columns[key.column] = [key.cell(v[j]) for v in values]
    for name, unit in METRICS.items():
        columns[column_title(name, unit)] = [row[name] for row in rows]
    return columns


def csv_text(columns: dict) -> str:
    """The CSV text of a table: floats by ``repr`` (exact), empty cells for undefined values."""
    def cell(v):
        if v is None:
            return ""
        if isinstance(v, float):
            return repr(v)
        return str(v)

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(list(columns))
    writer.writerows([[cell(v) for v in row] for row in zip(*columns.values())])
    return buffer.getvalue()


def parquet_bytes(columns: dict) -> bytes | None:
    """The table as Parquet (None when pyarrow is not installed)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    sink = io.BytesIO()
    pq.write_table(pa.table({name: pa.array(values) for name, values in columns.items()}), sink)
    return sink.getvalue()


def check_replaceable(out: Path):
    """Refuse to replace anything but an earlier study result (``--out ~/project`` must not delete a project)."""
    from ..errors import TerramechError

    if not out.exists() and not out.is_symlink():
        return
    if out.is_symlink() or not out.is_dir():
        raise TerramechError(f"{out} exists and is not a plain directory; choose another results directory")
    foreign = sorted(p.name for p in out.iterdir() if p.name not in STUDY_FILES and not p.name.endswith(".png"))
    if foreign:
        raise TerramechError(f"{out} exists and is not a terramech study (it holds {', '.join(foreign[:3])}"
                             f"{', ...' if len(foreign) > 3 else ''}); choose another results directory")


def write_study(out: Path, columns: dict, summary: dict, config_toml: str, plot=None, kind: str | None = None
                ) -> list[str]:
    """Write a study's directory atomically; ``plot(folder)`` draws its PNGs there. Returns notes.

    ``kind`` (``"sweep"``, ``"montecarlo"``): a study of another kind at ``out`` is not replaced.
    """
    from .guard import check_study_kind

    out = Path(out)

    def check(folder):
        check_replaceable(folder)
        if kind is not None:
            check_study_kind(folder, kind)

    check(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    from ..sim.results import _signals_held, put_in_place

    notes = []
    umask = os.umask(0)
    os.umask(umask)
    tmp = None
    try:
        with _signals_held():  # a signal right after mkdtemp is delivered inside the try: tmp is removed
            tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
        tmp.chmod(0o777 & ~umask)
        (tmp / "config.toml").write_text(config_toml, encoding="utf-8")
        (tmp / "runs.csv").write_text(csv_text(columns), encoding="utf-8")
        parquet = parquet_bytes(columns)
        if parquet is not None:
            (tmp / "runs.parquet").write_bytes(parquet)
        if plot is not None:
            try:
                summary["plots"] = plot(tmp)
            except ImportError:
                notes.append('plots skipped: matplotlib is not installed (pip install "terramech[plot]")')
        # summary.json last: its presence marks a complete directory
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
        put_in_place(tmp, out, check=check)   # locked, signals held, as a run's results
    except BaseException:
        if tmp is not None:
            with _signals_held():
                shutil.rmtree(tmp, ignore_errors=True)
        raise
    return notes


def read_runs(path) -> list[dict]:
    """The rows of a study's ``runs.csv`` (strings, keyed by column title)."""
    with Path(path).open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def replay_overrides(folder, row: int) -> tuple[Path, list[str]]:
    """``(config.toml, overrides)`` that run the run numbered ``row`` of a study directory again, exactly.

    The row is found by its ``run`` id (the first column of ``runs.csv``), not by its position:
    a table with a line deleted or reordered replays the run asked for or says it is not there.
    A damaged study (unreadable JSON, a missing column, a value that is not a number) is refused
    with the file and what is wrong.
    """
    from ..config import load_scenario
    from ..errors import TerramechError
    from .keys import UsageProblem, point_overrides, resolve_key

    folder = Path(folder)
    summary_file, config_file, runs_file = (folder / n for n in ("summary.json", "config.toml", "runs.csv"))
    if not summary_file.is_file() or not config_file.is_file() or not runs_file.is_file():
        raise TerramechError(f"--replay {folder}: not a complete terramech study (needs summary.json, config.toml "
                             "and runs.csv)")

    def damaged(file, what):
        return TerramechError(f"--replay {folder}: {file.name} is damaged: {what}")

    try:
        summary = json.loads(summary_file.read_text(encoding="utf-8"))
        rows = read_runs(runs_file)
    except (UnicodeDecodeError, json.JSONDecodeError, csv.Error) as error:
        file = summary_file if isinstance(error, json.JSONDecodeError) else runs_file
        raise damaged(file, str(error).splitlines()[0]) from None
    except OSError as error:
        raise TerramechError(f"--replay {folder}: cannot read it: {error.strerror or error}") from None
    entries = summary.get("keys") if isinstance(summary, dict) else None
    if not isinstance(entries, list) or not all(isinstance(e, dict) and isinstance(e.get("key"), str)
                                                for e in entries):
        raise damaged(summary_file, "no list of varied keys ('keys')")
    ids = []
    for number, line in enumerate(rows, start=2):   # line 1 is the header
        text = line.get("run")
        if text is None or not text.strip().isdigit():
            raise damaged(runs_file, f"line {number} has no run id (the 'run' column), {text!r}")
        ids.append(int(text))
    matches = [i for i, run in enumerate(ids) if run == row]
    if not matches:
        known = f"runs {min(ids)} to {max(ids)}" if ids else "no runs"
        missing = f"; {len(set(range(max(ids) + 1)) - set(ids))} run ids are missing from runs.csv" \
            if ids and len(set(ids)) != max(ids) + 1 else ""
        raise TerramechError(f"--replay {folder} {row}: no run {row} in runs.csv; the study has {known}{missing}")
    if len(matches) > 1:
        raise damaged(runs_file, f"run {row} appears {len(matches)} times")
    line = rows[matches[0]]
    try:
        config, _ = load_scenario(str(config_file))
    except TerramechError as error:
        raise damaged(config_file, str(error).replace("\n", " ")) from None
    keys, point = [], []
    for entry in entries:
        try:
            key = resolve_key(entry["key"], config, option="--replay")
        except UsageProblem as error:
            raise damaged(summary_file, str(error)) from None
        text = line.get(key.column)
        if text is None:
            raise damaged(runs_file, f"no column {key.column!r}")
        keys.append(key)
        try:
            value = key.choice_index(text, "--replay") if key.categorical else int(text) if key.integer \
                else float(text)
        except (ValueError, UsageProblem):
            raise damaged(runs_file, f"run {row}: {key.column} holds {text!r}, not a value of the key") from None
        if not key.categorical and not math.isfinite(value):
            raise damaged(runs_file, f"run {row}: {key.column} holds {text!r}, not a finite number")
        point.append(value)
    return config_file, point_overrides(keys, point)
