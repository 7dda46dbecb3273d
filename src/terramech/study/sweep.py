"""Trade studies: a scenario run over a grid of config values (``terramech sweep``)."""

from __future__ import annotations

import itertools
import math
import re

import numpy as np

from ..errors import suggest
from .campaign import base_config, check_arguments, check_run_count, check_runs, resolve_keys, run_study
from .keys import StudyKey, UsageProblem, vary_items
from .results import METRICS, StudyTable, column_title

__all__ = ["sweep", "parse_range", "PLOT_METRICS", "NUMERIC_METRICS"]

PLOT_METRICS = ("energy_per_distance", "mean_slip", "max_sinkage", "distance")
"""The metrics plotted when none are chosen."""

GRID_VALUES_LIMIT = 10_000_000
"""The most values of one key (a study's run limit, ``max_runs``, caps the whole grid)."""

NUMERIC_METRICS = tuple(name for name, unit in METRICS.items() if unit is not None)


def parse_range(key: StudyKey, spec: str, option: str = "--vary") -> list[float]:
    """The values of ``START:STOP:COUNT`` (``"0.6 m:1.2 m:4"``): COUNT evenly spaced values, in SI."""
    where = f"{option} {key.key}"
    parts = spec.split(":") if isinstance(spec, str) else []
    if len(parts) != 3:
        raise UsageProblem(f"{where}={spec!r}: expected START:STOP:COUNT, e.g. {key.key}=\"{_example(key)}\"",
                           option=option)
    start, stop = (key.to_si(p, option) if p.strip() else _missing(where, name, option)
                   for p, name in zip(parts[:2], ("START", "STOP")))
    count_text = parts[2].strip()
    if not re.fullmatch(r"\+?\d+", count_text) or int(count_text) < 1:
        raise UsageProblem(f"{where}: COUNT {count_text!r} must be a positive whole number of values "
                           f"(START:STOP:COUNT, e.g. {_example(key)})", option=option)
    return _grid(key, start, stop, int(count_text), spec, option)


def _grid(key: StudyKey, start: float, stop: float, count: int, spec, option: str = "--vary") -> list[float]:
    """COUNT evenly spaced values from START to STOP (SI), whole numbers for a count key."""
    where = f"{option} {key.key}"
    if count < 1:
        raise UsageProblem(f"{where}: COUNT {count!r} must be a positive whole number of values", option=option)
    if count > GRID_VALUES_LIMIT:   # before linspace allocates them (10^9 values: 8 GB)
        raise UsageProblem(f"{where}: COUNT {count} is more values than a study can run (at most "
                           f"{GRID_VALUES_LIMIT} on one key)", option=option)
    if count == 1 and start != stop:
        raise UsageProblem(f"{where}: COUNT 1 with START != STOP; give COUNT >= 2 for a range, or START = STOP",
                           option=option)
    values = [start] if count == 1 else [start, *(_tidy(v) for v in np.linspace(start, stop, count)[1:-1]), stop]
    if key.integer:
        if any(v != round(v) for v in values):
            raise UsageProblem(f"{where}: the key is a whole number and {spec!r} gives "
                               f"{', '.join(f'{v:g}' for v in values)}; choose a COUNT that lands on whole numbers",
                               option=option)
        values = [float(round(v)) for v in values]
    return values


def _tidy(value: float) -> float:
    """A grid value to 12 significant digits: 0.8, not linspace's 0.7999999999999999."""
    return float(f"{value:.12g}")


def _missing(where, name, option):
    raise UsageProblem(f"{where}: {name} is empty (START:STOP:COUNT)", option=option)


def _example(key: StudyKey) -> str:
    unit = key.unit.replace("*", " ")
    if key.unit == "rad":
        return "30 deg:40 deg:5"
    return f"1 {unit}:2 {unit}:5" if unit else "0.1:0.5:5"


def _vary_items(vary):
    """``[(key, spec)]`` from ``["KEY=START:STOP:COUNT", ...]`` or ``{key: spec}``."""
    return vary_items(vary, "START:STOP:COUNT", 'rover.wheel.diameter="0.6 m:1.2 m:4"', unquote=True)


def parse_choices(key: StudyKey, spec, option: str = "--vary") -> list[float]:
    """The indices of the choices of a categorical key, written ``white-paper,wong-reece`` (or a list of names)."""
    names = [p for p in spec.split(",")] if isinstance(spec, str) else [str(v) for v in spec]
    if not any(n.strip() for n in names):
        raise UsageProblem(f"{option} {key.key}={spec!r}: expected a comma-separated list of choices, e.g. "
                           f"{key.key}={','.join(key.choices)}", option=option)
    values = [key.choice_index(n, option) for n in names]
    if len(set(values)) != len(values):
        raise UsageProblem(f"{option} {key.key}={spec!r}: a choice is given twice", option=option)
    return values


def _values_of(key: StudyKey, spec) -> list[float]:
    if key.categorical:
        return parse_choices(key, spec)
    if isinstance(spec, str):
        return parse_range(key, spec)
    if isinstance(spec, tuple):
        # (start, stop, count): a count is a whole number (a Python or numpy integer), never a float or a bool,
        # which would be taken for a third value ((600.0, 800.0, 3.0) is not the masses 600, 800 and 3 kg)
        count = spec[2] if len(spec) == 3 else None
        if len(spec) != 3 or isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)):
            what = f"a tuple of {len(spec)}" if len(spec) != 3 else f"COUNT {count!r} ({type(count).__name__})"
            raise UsageProblem(f"--vary {key.key}: {what}; a tuple is (START, STOP, COUNT) with COUNT a whole "
                               "number (an int), e.g. (0.6, 1.2, 4); give explicit values as a list")
        start, stop = (_number(key, v) for v in spec[:2])
        return _grid(key, start, stop, int(count), spec)
    if not isinstance(spec, (list, np.ndarray)):
        raise UsageProblem(f"--vary {key.key}: {spec!r} ({type(spec).__name__}) is not a range; give "
                           "\"START:STOP:COUNT\", a tuple (START, STOP, COUNT) or a list of values")
    values = [_number(key, v) for v in spec]  # explicit values (SI if numbers)
    if not values:
        raise UsageProblem(f"--vary {key.key}: no values")
    return values


def _number(key: StudyKey, value) -> float:
    """A value of a key given in the API: a string with its unit, or a finite number in the key's SI unit."""
    if isinstance(value, str):
        return key.to_si(value)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value):
        raise UsageProblem(f"--vary {key.key}: {value!r} is not a value; give a finite number in "
                           f"{key.unit or 'its unit'} or a string with its unit")
    number = float(value)
    if key.integer and number != round(number):
        raise UsageProblem(f"--vary {key.key} = {value!r}: the key is a whole number (a count)")
    return number


def check_metrics(metrics, option: str = "--metric") -> list[str]:
    """Metric names checked against the table's numeric metrics."""
    out = []
    for m in metrics:
        if m not in NUMERIC_METRICS:
            hint = suggest(m, NUMERIC_METRICS) or f"; known: {', '.join(NUMERIC_METRICS)}"
            raise UsageProblem(f"{option} {m!r}: not a metric of the table{hint}", option=option)
        out.append(m)
    return out


def sweep(scenario: str = "apollo15-traverse", vary=(), *, overrides=(), out=None, metrics=PLOT_METRICS,
          workers: int | None = None, scheduler=None, chunk_size: int | None = None, progress=None,
          plots: bool = True, max_runs: int | None = None) -> StudyTable:
    """Run a scenario over the full grid of one or more config keys.

    Parameters
    ----------
    scenario : str
        A built-in scenario name, a TOML file or a results directory.
    vary : list of str or dict
        ``"KEY=START:STOP:COUNT"`` strings as ``--vary`` takes (``'rover.wheel.diameter=0.6 m:1.2 m:4'``),
        or a dict ``{key: "START:STOP:COUNT"}``, ``{key: (start, stop, count)}`` or ``{key: [values]}``
        (strings with units, or numbers in the key's SI unit).  Several keys give the full grid,
        the first varying slowest.
    overrides : list of str
        ``KEY=VALUE`` settings applied to the base scenario (as ``--set``).
    out : path, optional
        Results directory: ``runs.csv``, ``runs.parquet`` (with pyarrow), ``summary.json``,
        ``config.toml`` and the plots (written atomically).
    metrics : list of str
        Metrics plotted: a line plot each for one key, a heat map each for two.
    workers, scheduler, chunk_size, progress
        Where and how the runs go (see :func:`terramech.study.execution.execute`);
        ``progress(done, total)`` is called as chunks complete.
    plots : bool
        Draw the PNG plots (with ``out``).
    max_runs : int, optional
        The most runs the study may have (default :data:`terramech.study.campaign.MAX_RUNS`); a
        larger grid is refused before anything is validated, with its size.

    Returns
    -------
    StudyTable
        Column title -> values (``pandas.DataFrame(table)``); ``.summary`` is ``summary.json``.
    """
    check_arguments(scenario=scenario, overrides=overrides, out=out, workers=workers, chunk_size=chunk_size,
                    progress=progress, plots=plots, max_runs=max_runs)
    if isinstance(metrics, str) or not all(isinstance(m, str) for m in metrics):
        raise UsageProblem(f"metrics = {metrics!r}: expected a list of metric names", option="metrics")
    config, base_toml, label = base_config(scenario, overrides)
    items = _vary_items(vary)
    if not items:
        raise UsageProblem("--vary: give at least one KEY=START:STOP:COUNT")
    metrics = check_metrics(list(metrics))
    keys = resolve_keys([k for k, _ in items], config)
    axes = [_values_of(key, spec) for key, (_, spec) in zip(keys, items)]
    check_run_count(math.prod(len(a) for a in axes), config, max_runs)
    grid = [list(p) for p in itertools.product(*axes)]

    def describe(i):
        return "point " + str(i) + " (" + ", ".join(f"{k.key} = {k.format(v)}" for k, v in zip(keys, grid[i])) + ")"

    overrides_list = check_runs(base_toml, keys, grid, describe, progress=progress)
    summary = {"keys": [{"key": k.key, "unit": k.unit, "column": k.column, "values": [k.cell(x) for x in v],
                         "spec": s if isinstance(s, str) else None}
                        for k, v, (_, s) in zip(keys, axes, items)],
               "grid": [len(v) for v in axes], "overrides": list(overrides), "plot_metrics": metrics}

    def analyse(columns):
        return {"metrics": _extremes(columns)}

    def plot(folder, columns, document):
        from .plots import sweep_plots

        return sweep_plots(folder, keys, axes, columns, metrics, label=config.scenario.name)

    return run_study("sweep", config.scenario.name, base_toml, keys, grid, overrides_list, summary=summary,
                     analyse=analyse, plot=plot if plots else None, out=out, workers=workers, scheduler=scheduler,
                     chunk_size=chunk_size, progress=progress)


def _extremes(columns) -> dict:
    """Each numeric metric's smallest and largest value and the runs they came from."""
    out = {}
    for name in NUMERIC_METRICS:
        values = columns[column_title(name, METRICS[name])]
        defined = [(v, i) for i, v in enumerate(values) if v is not None]
        if not defined:
            out[name] = {"min": None, "max": None, "min_run": None, "max_run": None, "unit": METRICS[name]}
            continue
        low, high = min(defined), max(defined, key=lambda p: (p[0], -p[1]))
        out[name] = {"min": low[0], "min_run": low[1], "max": high[0], "max_run": high[1], "unit": METRICS[name]}
    return out
