"""What a sweep and a Monte Carlo study share: the base config, checking every run first, running, writing."""

from __future__ import annotations

import copy
import time
import tomllib
from pathlib import Path

from ..errors import ConfigError
from .execution import execute
from .keys import UsageProblem, point_overrides, resolve_key
from .results import StudyTable, table_columns, write_study

__all__ = ["base_config", "resolve_keys", "check_runs", "run_study"]


def base_config(scenario: str, overrides=()):
    """``(config, resolved TOML text, label)`` of the study's scenario with its ``--set`` overrides."""
    from ..config import load_scenario, resolved_toml

    config, label = load_scenario(str(scenario), list(overrides))
    return config, resolved_toml(config), label


def resolve_keys(names, config, option: str = "--vary"):
    """The :class:`StudyKey` of each name; a key given twice is refused."""
    keys = []
    for name in names:
        key = resolve_key(name, config, option=option)
        if any(k.key == key.key for k in keys):
            raise UsageProblem(f"{option} {key.key}: given twice", option=option)
        keys.append(key)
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


def check_runs(base_toml: str, keys, values, describe, option: str = "--vary", overrides_of=None):
    """Every run's overrides, after validating each run's config (before anything runs).

    ``describe(i)`` names run ``i`` in a message (``point 3 (rover.wheel.diameter = 0.2 m)``);
    ``overrides_of(point)`` writes a run's overrides (default: each key's own, :func:`point_overrides`).
    """
    from ..config import apply_overrides, build, validate

    base = tomllib.loads(base_toml)
    overrides_list = []
    for i, point in enumerate(values):
        overrides = overrides_of(point) if overrides_of is not None else point_overrides(keys, point)
        try:
            build(validate(apply_overrides(copy.deepcopy(base), overrides, source="study"), "study"), "study")
        except ConfigError as error:
            problems = "; ".join(error.errors)
            named = keys[0].key if len(keys) == 1 else ", ".join(k.key for k in keys)
            raise UsageProblem(f"{option} {named}: {describe(i)} is not a valid config: {problems}",
                               option=option) from None
        overrides_list.append(overrides)
    return overrides_list


def run_study(kind: str, scenario_label: str, base_toml: str, keys, values, overrides_list, *, summary: dict,
              analyse, plot, out, workers, scheduler, chunk_size, progress) -> StudyTable:
    """Run a study's runs, analyse the table, write the directory; the table with its summary."""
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
                            plot=None if plot is None else (lambda folder: plot(folder, columns, document)))
    document["execution"]["elapsed"] = round(time.perf_counter() - started, 3)
    return StudyTable(columns, document, written, notes)


def _counts(terminations) -> dict:
    counts: dict = {}
    for t in terminations:
        counts[t] = counts.get(t, 0) + 1
    return dict(sorted(counts.items()))
