"""What a sweep and a Monte Carlo study share: the base config, checking every run first, running, writing."""

from __future__ import annotations

import copy
import time
import tomllib
from pathlib import Path

from ..errors import ConfigError
from .execution import execute, scheduler_of
from .guard import check_study_kind, study_lock
from .keys import UsageProblem, point_overrides, resolve_key
from .results import StudyTable, check_replaceable, table_columns, write_study

__all__ = ["base_config", "resolve_keys", "check_runs", "run_study", "check_arguments", "check_run_count",
           "MAX_RUNS"]

MAX_RUNS = 100_000
"""The most runs a study starts without being asked for more (``max_runs``, ``--max-runs``): every run's
config is validated before any runs (1 to 3 ms each), and a million runs of the default
traverse are 1.2e11 simulated steps, days on a workstation."""


def base_config(scenario: str, overrides=()):
    """``(config, resolved TOML text, label)`` of the study's scenario with its ``--set`` overrides."""
    from ..config import load_scenario, resolved_toml

    config, label = load_scenario(str(scenario), list(overrides))
    return config, resolved_toml(config), label


def check_arguments(*, scenario, overrides, out, workers, chunk_size, progress, plots, max_runs) -> None:
    """The API arguments a study shares, checked before anything runs: UsageProblem naming the argument.

    (A unit string, a list or None where a number, path or function belongs would otherwise end in a
    raw error from ``float()``, ``pathlib`` or ``re``.)
    """
    import os

    def refuse(name, value, expected):
        raise UsageProblem(f"{name} = {value!r} ({type(value).__name__}): expected {expected}", option=name)

    if not isinstance(scenario, (str, os.PathLike)) or not str(scenario).strip():
        refuse("scenario", scenario, "a built-in scenario name or a TOML file path")
    if isinstance(overrides, str) or not isinstance(overrides, (list, tuple)) \
            or not all(isinstance(o, str) for o in overrides):
        refuse("overrides", overrides, 'a list of KEY=VALUE strings, e.g. [\'rover.mass="900 kg"\']')
    if out is not None and (not isinstance(out, (str, os.PathLike)) or str(out).strip() in ("", ".", "..")):
        refuse("out", out, "a results directory path of its own (or None)")
    for name, value in (("workers", workers), ("chunk_size", chunk_size), ("max_runs", max_runs)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
            refuse(name, value, "a whole number >= 1 (or None)")
    if progress is not None and not callable(progress):
        refuse("progress", progress, "a function progress(done, total) (or None)")
    if not isinstance(plots, bool):
        refuse("plots", plots, "True or False")


def check_run_count(runs: int, config, max_runs: int | None, option: str = "--vary") -> None:
    """Refuse, before anything is drawn or validated, a study above ``max_runs`` runs (default :data:`MAX_RUNS`)."""
    limit = MAX_RUNS if max_runs is None else max_runs
    if runs <= limit:
        return
    sim = config.simulation
    steps = runs * (sim.time_limit / sim.time_step)
    raise UsageProblem(f"{option}: {runs} runs (up to {steps:.2g} simulated steps of {sim.time_step:g} s, and about "
                       f"{runs * 3e-3:.3g} s to check every run's config first) is above the limit of {limit} runs; "
                       f"narrow the study, or pass --max-runs {runs} (max_runs={runs}) to run it", option=option)


def resolve_keys(names, config, option: str = "--vary"):
    """The :class:`StudyKey` of each name; a key given twice is refused."""
    keys = []
    for name in names:
        key = resolve_key(name, config, option=option)
        if any(k.key == key.key for k in keys):
            raise UsageProblem(f"{option} {key.key}: given twice", option=option)
        keys.append(key)
        _check_exponent(key, config, option)
    if len(keys) > 1:
        _check_moduli(keys, option)
    return keys


def _check_moduli(keys, option):
    """k_c and k_phi are written in N/m^(n+1) and N/m^(n+2): their unit moves with the zone's n."""
    names = {k.key for k in keys}
    for k in keys:
        head, _, leaf = k.key.rpartition(".")
        if leaf in ("k_c", "k_phi") and f"{head}.n" in names:
            raise UsageProblem(f"{option} {k.key}: cannot vary with {head}.n (its unit N/m^(n+1) or N/m^(n+2) "
                               "depends on n); vary one of them", option=option)


def _check_exponent(key, config, option):
    """A zone's n varies only with its own k_c and k_phi: a preset's numbers are in units that move with n."""
    parts = key.key.split(".")
    if len(parts) != 4 or parts[0] != "terrain" or parts[1] != "soil" or parts[3] != "n":
        return
    zone = config.terrain.soil[int(parts[2])]
    inherited = [k for k in ("k_c", "k_phi") if getattr(zone, k) is None]
    if inherited:
        raise UsageProblem(f"{option} {key.key}: the zone's {' and '.join(inherited)} come from the preset "
                           f"{zone.preset!r} as numbers in N/m^(n+1) and N/m^(n+2) for its n, so with another n "
                           "each point would be a different soil; vary a zone that sets n, k_c and k_phi itself "
                           "(their units then follow n, and each point is checked)", option=option)


CHECK_REPORT_EVERY = 500
"""Runs between two reports of the config check (about a second: a check takes 1 to 3 ms a run)."""


def check_runs(base_toml: str, keys, values, describe, option: str = "--vary", progress=None,
               overrides_of=None):
    """Every run's overrides, after validating each run's config (before anything runs).

    ``describe(i)`` names run ``i`` in a message (``point 3 (rover.wheel.diameter = 0.2 m)``).
    ``progress``: a study's progress callable; if it has a ``checking(done, total)`` attribute, that is
    called every :data:`CHECK_REPORT_EVERY` runs while the configs are checked (a bar before the runs).
    ``overrides_of(point)`` writes a run's overrides (default: each key's own, :func:`point_overrides`).
    """
    from ..config import apply_overrides, build, validate

    base = tomllib.loads(base_toml)
    overrides_list = []
    report = getattr(progress, "checking", None)
    for i, point in enumerate(values):
        if report is not None and i % CHECK_REPORT_EVERY == 0:
            report(i, len(values))
        overrides = overrides_of(point) if overrides_of is not None else point_overrides(keys, point)
        try:
            build(validate(apply_overrides(copy.deepcopy(base), overrides, source="study"), "study"), "study")
        except ConfigError as error:
            problems = "; ".join(error.errors)
            named = keys[0].key if len(keys) == 1 else ", ".join(k.key for k in keys)
            raise UsageProblem(f"{option} {named}: {describe(i)} is not a valid config: {problems}",
                               option=option) from None
        overrides_list.append(overrides)
    if report is not None:
        report(len(values), len(values))
    return overrides_list


def run_study(kind: str, scenario_label: str, base_toml: str, keys, values, overrides_list, *, summary: dict,
              analyse, plot, out, workers, scheduler, chunk_size, progress) -> StudyTable:
    """Run a study's runs, analyse the table, write the directory; the table with its summary.

    With ``out``, the study holds the study lock of ``out`` from before its first run until its
    directory is in place, and refuses at once what it must not replace (see :mod:`.guard`).
    """
    if out is None:
        return _run_study(kind, scenario_label, base_toml, keys, values, overrides_list, summary=summary,
                          analyse=analyse, plot=plot, out=None, workers=workers, scheduler=scheduler,
                          chunk_size=chunk_size, progress=progress)
    scheduler_of(scheduler, environment=workers is None)   # a malformed address: refused before anything is made
    out = Path(out)
    with study_lock(out):
        check_replaceable(out)
        check_study_kind(out, kind)
        return _run_study(kind, scenario_label, base_toml, keys, values, overrides_list, summary=summary,
                          analyse=analyse, plot=plot, out=out, workers=workers, scheduler=scheduler,
                          chunk_size=chunk_size, progress=progress)


def _run_study(kind, scenario_label, base_toml, keys, values, overrides_list, *, summary, analyse, plot, out,
               workers, scheduler, chunk_size, progress) -> StudyTable:
    started = time.perf_counter()
    rows, info = execute(base_toml, overrides_list, workers=workers, scheduler=scheduler, chunk_size=chunk_size,
                         progress=progress)
    columns = table_columns(keys, values, rows)
    document = {"study": kind, "scenario": scenario_label, **summary, "runs": len(rows),
                "termination_counts": _counts(columns["termination"])}
    document.update(analyse(columns))
    document["execution"] = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in info.items()}
    from .._version import __version__

    document["terramech_version"] = __version__
    notes = []
    written = None
    if out is not None:
        written = Path(out)
        document["replay"] = f"terramech {kind} --replay {written} ROW"
        notes = write_study(written, columns, document, base_toml,
                            plot=None if plot is None else (lambda folder: plot(folder, columns, document)), kind=kind)
    document["execution"]["elapsed"] = round(time.perf_counter() - started, 3)
    return StudyTable(columns, document, written, notes)


def _counts(terminations) -> dict:
    counts: dict = {}
    for t in terminations:
        counts[t] = counts.get(t, 0) + 1
    return dict(sorted(counts.items()))
