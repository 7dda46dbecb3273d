"""``terramech.run``: a scenario from name or file to results, in one call."""

from __future__ import annotations

from pathlib import Path

from .sim.results import check_replaceable, load_result, write_run
from .sim.simulation import simulate

__all__ = ["run_scenario", "load_result"]

DEFAULT_SCENARIO = "apollo15-traverse"


def run_scenario(scenario: str = DEFAULT_SCENARIO, overrides=(), out=None, *, progress=None, plots=True):
    """Run a built-in scenario or a TOML file; optionally write its results to ``out``.

    Parameters
    ----------
    scenario : str
        A built-in scenario name (``terramech scenarios``), a TOML file, or a results
        directory (its ``config.toml`` is run again).
    overrides : list of str
        ``KEY=VALUE`` settings by dotted name, e.g. ``'simulation.time_step="5 ms"'``.
    out : path, optional
        Results directory to write (atomically).
    progress : callable, optional
        Called with the fraction of the path done.

    Returns
    -------
    dict
        ``summary`` (the run's figures), ``result`` (the BatchResult), ``config``
        (the validated ScenarioConfig), ``label`` and ``out`` (the directory or None),
        ``notes`` (messages such as skipped plots).
    """
    from .config import batch_model, load_scenario, resolved_toml

    config, label = load_scenario(scenario, list(overrides))
    model, settings = batch_model([config], label)
    if out is not None:
        check_replaceable(Path(out))  # before the run, not after it
    result = simulate(model, settings, progress=progress)
    summary = result.summary[0]
    notes = []
    written = None
    if out is not None:
        written, notes = write_run(Path(out), summary, result, resolved_toml(config), plots=plots,
                                   scenario_name=config.scenario.name)
    return {"summary": summary, "result": result, "config": config, "label": label, "out": written,
            "notes": notes}
