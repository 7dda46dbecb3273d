"""Monte Carlo studies: a scenario run over sampled inputs (``terramech montecarlo``).

Every run's inputs are drawn before any run from the seed (see
:mod:`terramech.study.distributions`), so a study is the same whatever runs it.  The
report: the probability of getting stuck with its 95 % confidence interval (Wilson's
score interval, :meth:`scipy.stats.binomtest(...).proportion_ci <scipy.stats.binomtest>`;
E. B. Wilson, J. Amer. Statist. Assoc. 22 (1927) 209-212), percentiles of energy per
distance and of mean slip, and which input matters most: Spearman's rank correlation
(:func:`scipy.stats.spearmanr`) of each input with the metric for random and Latin
hypercube designs, Sobol' first- and total-order indices (SALib, Saltelli's design) for
the ``sobol`` design.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import suggest
from .campaign import base_config, check_arguments, check_run_count, check_runs, resolve_keys, run_study
from .distributions import DESIGNS, parse_distribution, sample
from .keys import UsageProblem, vary_items
from .results import METRICS, StudyTable, column_title

__all__ = ["montecarlo", "SENSITIVITY_METRICS", "PERCENTILES"]

PERCENTILES = (5, 50, 95)
SENSITIVITY_METRICS = ("energy_per_distance", "mean_slip", "distance", "duration", "max_sinkage", "stuck")
"""What a sensitivity can be of: a numeric metric, or ``stuck`` (1 for a stuck run, else 0)."""


def check_count(value, option: str) -> int:
    """A positive whole number from an int (numpy's too) or its text, or a UsageProblem naming the option."""
    whole = isinstance(value, (int, np.integer)) or (isinstance(value, str) and value.strip().isdigit())
    if isinstance(value, (bool, np.bool_)) or not whole:
        raise UsageProblem(f"{option} {value!r}: expected a positive whole number, e.g. {option} 1000", option=option)
    count = int(value)
    if count < 1:
        raise UsageProblem(f"{option} {value!r}: expected a positive whole number, e.g. {option} 1000", option=option)
    return count


def check_seed(value) -> int:
    if isinstance(value, bool) or not (isinstance(value, int) or (isinstance(value, str) and value.strip().isdigit())):
        raise UsageProblem(f"--seed {value!r}: expected a whole number >= 0, e.g. --seed 1", option="--seed")
    return int(value)


def _vary_items(vary):
    """``[(key, distribution)]`` from ``["KEY=DISTRIBUTION", ...]`` or ``{key: distribution}``."""
    return vary_items(vary, "DISTRIBUTION", 'terrain.soil.0.friction_angle="uniform(30 deg, 40 deg)"')


def montecarlo(scenario: str = "apollo15-traverse", vary=(), *, samples: int, seed: int, design: str = "random",
               overrides=(), out=None, metric: str = "energy_per_distance", workers: int | None = None,
               scheduler=None, chunk_size: int | None = None, progress=None, plots: bool = True,
               max_runs: int | None = None, vary_from=None) -> StudyTable:
    """Run a scenario over inputs sampled from distributions; the probability of getting stuck and more.

    Parameters
    ----------
    scenario : str
        A built-in scenario name, a TOML file or a results directory.
    vary : list of str or dict
        ``"KEY=DISTRIBUTION"`` strings as ``--vary`` takes
        (``'terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)'``) or ``{key: "DISTRIBUTION"}``.
    samples : int
        Runs for the ``random`` and ``lhs`` designs; base points for ``sobol`` (a power of 2),
        which runs ``samples * (keys + 2)``.
    seed : int
        The seed every input is drawn from (recorded in ``summary.json``).
    design : {"random", "lhs", "sobol"}
        Independent draws, a Latin hypercube, or Saltelli's design for Sobol' indices
        (``pip install "terramech[sobol]"``).
    metric : str
        What the sensitivity is of (one of :data:`SENSITIVITY_METRICS`).
    overrides, out, workers, scheduler, chunk_size, progress, plots, max_runs
        As for :func:`terramech.sweep`.
    vary_from : str, optional
        A calibration's ``posterior.csv`` (or ``terrain.soil.K=posterior.csv``): its
        parameters are drawn jointly, whole rows (:mod:`terramech.study.posterior`).

    Returns
    -------
    StudyTable
        Column title -> values; ``.summary`` holds ``samples``, ``seed``, ``p_stuck``,
        ``p_stuck_interval``, ``energy_per_distance_percentiles``, ``mean_slip_percentiles``,
        ``sensitivity`` (one value per key) and more.
    """
    check_arguments(scenario=scenario, overrides=overrides, out=out, workers=workers, chunk_size=chunk_size,
                    progress=progress, plots=plots, max_runs=max_runs)
    samples = check_count(samples, "--samples")
    seed = check_seed(seed)
    if design not in DESIGNS:
        raise UsageProblem(f"--design {design!r}: not a design{suggest(design, DESIGNS)}; known: "
                           f"{', '.join(DESIGNS)}", option="--design")
    if metric not in SENSITIVITY_METRICS:
        raise UsageProblem(f"--metric {metric!r}: not a metric a sensitivity can be of"
                           f"{suggest(metric, SENSITIVITY_METRICS)}; known: {', '.join(SENSITIVITY_METRICS)}",
                           option="--metric")
    if design == "sobol":
        _check_sobol(samples)
    config, base_toml, label = base_config(scenario, overrides)
    items = _vary_items(vary)
    if not items and vary_from is None:
        raise UsageProblem("--vary: give at least one KEY=DISTRIBUTION")
    keys = resolve_keys([k for k, _ in items], config)
    check_run_count(samples * (len(keys) + 2) if design == "sobol" else samples, config, max_runs, "--samples")
    distributions = [parse_distribution(key, spec) for key, (_, spec) in zip(keys, items)]
    keys = [d.key for d in distributions]   # a categorical key holds the choices given, in their order
    values = sample(distributions, samples, seed, design)
    joint, overrides_of = _posterior(vary_from, config, keys, samples, seed, design)
    if joint is not None:
        keys, values = keys + joint[0], np.column_stack([values, joint[1]]) if keys else joint[1]
        overrides_of = overrides_of(keys)

    def describe(i):
        return "sample " + str(i) + " (" + ", ".join(f"{k.key} = {k.format(v)}" for k, v in zip(keys, values[i])) \
            + "); narrow its distribution or bound it with truncnorm(mean, sd, low, high)"

    overrides_list = check_runs(base_toml, keys, values.tolist(), describe, progress=progress,
                                option="--vary-from" if joint is not None else "--vary", overrides_of=overrides_of)
    summary = {"samples": samples, "seed": seed, "design": design,
               "keys": [{"key": k.key, "column": k.column, **d.describe()} for k, d in zip(keys, distributions)],
               "overrides": list(overrides), "sensitivity_metric": metric}
    if joint is not None:
        summary["vary_from"] = joint[2]
        summary["keys"] += [{"key": k.key, "column": k.column, "distribution": "posterior", "unit": k.unit,
                             "text": joint[2]["file"]} for k in joint[0]]

    def analyse(columns):
        return analyse_runs(columns, keys, values, design=design, samples=samples, seed=seed, metric=metric)

    def plot(folder, columns, document):
        from .plots import montecarlo_plots

        return montecarlo_plots(folder, keys, columns, document, label=config.scenario.name)

    return run_study("montecarlo", config.scenario.name, base_toml, keys, values.tolist(), overrides_list,
                     summary=summary, analyse=analyse, plot=plot if plots else None, out=out, workers=workers,
                     scheduler=scheduler, chunk_size=chunk_size, progress=progress)


def _posterior(vary_from, config, keys, samples, seed, design):
    """``((keys, values, description), overrides_of)`` of ``--vary-from``, or ``(None, None)``."""
    if vary_from is None:
        return None, None
    from .posterior import posterior_inputs, posterior_overrides

    if design == "sobol":
        raise UsageProblem("--vary-from: the sobol design needs independent inputs; a posterior's are joint "
                           "(use --design random or lhs)", option="--vary-from")
    joint = posterior_inputs(vary_from, config, samples, seed)
    for key in joint[0]:
        if any(k.key == key.key for k in keys):
            raise UsageProblem(f"--vary-from {key.key}: also given with --vary; give it once", option="--vary-from")
    return joint, posterior_overrides
SOBOL_MIN_SAMPLES = 8
"""The fewest base points of the sobol design.  The 95 % intervals of the indices are bootstrap intervals
(SALib resamples the N base points 100 times); N points have only C(2N-1, N) distinct resamples, 35 for
N = 4 and 6435 for N = 8, so below 8 the interval is no interval (with one base point the estimator can
give a total index of 2.0 with an interval of width 0)."""


def _check_sobol(samples: int) -> None:
    if samples < SOBOL_MIN_SAMPLES:
        raise UsageProblem(f"--samples {samples}: the sobol design needs at least {SOBOL_MIN_SAMPLES} base points "
                           "(a power of 2); with fewer the indices and their bootstrap intervals mean nothing, "
                           f"e.g. --samples {SOBOL_MIN_SAMPLES} or more", option="--samples")
    if samples & (samples - 1):
        below = 1 << (samples.bit_length() - 1)
        raise UsageProblem(f"--samples {samples}: the sobol design needs a power of 2 of base points "
                           f"(Sobol' sequences balance only there), e.g. --samples {below} or {below * 2}",
                           option="--samples")
    try:
        import SALib  # noqa: F401
    except ImportError:
        raise UsageProblem('--design sobol needs SALib: pip install "terramech[sobol]"', option="--design") from None


def metric_values(columns, metric: str) -> np.ndarray:
    """A metric's values as floats (NaN where undefined); ``stuck`` as 1.0 or 0.0."""
    if metric == "stuck":
        return np.array([1.0 if t == "stuck" else 0.0 for t in columns["termination"]])
    return np.array([np.nan if v is None else float(v) for v in columns[column_title(metric, METRICS[metric])]])


def percentiles(values: np.ndarray) -> dict:
    """The 5th, 50th and 95th percentiles of the defined values (None if there are none)."""
    defined = values[np.isfinite(values)]
    if defined.size == 0:
        return {str(p): None for p in PERCENTILES}
    return {str(p): float(v) for p, v in zip(PERCENTILES, np.percentile(defined, PERCENTILES))}


def stuck_probability(stuck: int, runs: int) -> tuple[float, list[float]]:
    """The fraction of runs stuck and its 95 % Wilson score interval (scipy's binomtest)."""
    from scipy.stats import binomtest

    interval = binomtest(stuck, runs).proportion_ci(confidence_level=0.95, method="wilson")
    return stuck / runs, [float(interval.low), float(interval.high)]


def spearman(x: np.ndarray, y: np.ndarray) -> tuple[float | None, float | None]:
    """Spearman's rank correlation of x and y over the runs where y is defined (None if it cannot be had)."""
    from scipy.stats import spearmanr

    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if x.size < 3 or np.ptp(x) == 0.0 or np.ptp(y) == 0.0:  # constant: no ranking, scipy would warn
        return None, None
    result = spearmanr(x, y)
    return float(result.statistic), float(result.pvalue)


def sobol_indices(values: np.ndarray, y: np.ndarray, seed: int) -> dict | None:
    """First- and total-order Sobol' indices with their 95 % half-widths (SALib), or None if y is undefined."""
    from SALib.analyze import sobol

    from .distributions import _problem

    if not np.isfinite(y).all() or np.ptp(y) == 0.0:
        return None
    result = sobol.analyze(_problem(values.shape[1]), y, calc_second_order=False, conf_level=0.95, seed=seed,
                           print_to_console=False)
    return {name: [float(v) for v in result[name]] for name in ("S1", "S1_conf", "ST", "ST_conf")}


def analyse_runs(columns, keys, values, *, design, samples, seed, metric) -> dict:
    """The summary figures of a Monte Carlo table (see :func:`montecarlo`)."""
    values = np.asarray(values, dtype=float)
    terminations = columns["termination"]
    runs = len(terminations)
    stuck = sum(t == "stuck" for t in terminations)
    p_stuck, interval = stuck_probability(stuck, runs)
    out = {"p_stuck": p_stuck, "p_stuck_interval": interval, "p_stuck_method": "wilson", "stuck_runs": stuck,
           "energy_per_distance_percentiles": percentiles(metric_values(columns, "energy_per_distance")),
           "mean_slip_percentiles": percentiles(metric_values(columns, "mean_slip")),
           "distance_percentiles": percentiles(metric_values(columns, "distance")),
           "max_sinkage_percentiles": percentiles(metric_values(columns, "max_sinkage"))}
    y = metric_values(columns, metric)
    notes = []
    if design == "sobol":
        indices = sobol_indices(values, y, seed)
        out["sensitivity_method"] = "sobol total-order index (SALib, Saltelli design)"
        if indices is None:
            notes.append(f"no Sobol' indices: {metric} is undefined in some runs or the same in every run")
            out["sensitivity"] = {k.key: None for k in keys}
            out["sensitivity_detail"] = {k.key: None for k in keys}
        else:
            out["sensitivity"] = {k.key: indices["ST"][j] for j, k in enumerate(keys)}
            out["sensitivity_detail"] = {k.key: {name: indices[name][j] for name in indices}
                                         for j, k in enumerate(keys)}
            out["sensitivity_interval"] = {k.key: [indices["ST"][j] - indices["ST_conf"][j],
                                                   indices["ST"][j] + indices["ST_conf"][j]]
                                           for j, k in enumerate(keys)}
            outside = [f"{name} of {k.key} = {indices[name][j]:.3g} +- {indices[name + '_conf'][j]:.3g}"
                       for j, k in enumerate(keys) for name in ("S1", "ST")
                       if indices[name][j] - indices[name + "_conf"][j] > 1.0
                       or indices[name][j] + indices[name + "_conf"][j] < 0.0]
            if outside:
                notes.append("Sobol' indices outside [0, 1] beyond their 95 % interval (" + "; ".join(outside)
                             + "): the estimates have not converged; raise --samples")
    else:
        out["sensitivity_method"] = "spearman rank correlation"
        detail = {k.key: spearman(values[:, j], y) for j, k in enumerate(keys)}
        out["sensitivity"] = {key: rho for key, (rho, _) in detail.items()}
        out["sensitivity_detail"] = {key: {"rho": rho, "p_value": p} for key, (rho, p) in detail.items()}
        undefined = int((~np.isfinite(y)).sum())
        if undefined:
            notes.append(f"{undefined} runs without a defined {metric} left out of the rank correlation")
        out["sensitivity_by_metric"] = {
            m: {k.key: spearman(values[:, j], metric_values(columns, m))[0] for j, k in enumerate(keys)}
            for m in SENSITIVITY_METRICS}
    out["p_stuck_sensitivity"] = _stuck_sensitivity(columns, keys, values, design, seed)
    ranked = [(abs(v), k) for k, v in out["sensitivity"].items() if v is not None and math.isfinite(v)]
    out["most_influential"] = max(ranked)[1] if ranked else None
    if design == "sobol":
        notes.append("runs of a Saltelli design are not independent draws: p_stuck's interval is approximate")
    out["analysis_notes"] = notes
    return out


def _stuck_sensitivity(columns, keys, values, design, seed) -> dict:
    """Each input's sensitivity for getting stuck, over every run (a stuck run has no energy per distance,
    but it has a 0/1 stuck indicator): Spearman's rho with it, or its Sobol' total index; None where the
    indicator is the same in every run."""
    stuck = metric_values(columns, "stuck")
    if design == "sobol":
        indices = sobol_indices(values, stuck, seed)
        return {k.key: None if indices is None else indices["ST"][j] for j, k in enumerate(keys)}
    return {k.key: spearman(values[:, j], stuck)[0] for j, k in enumerate(keys)}
