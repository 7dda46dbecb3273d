"""The Bayesian posterior of a calibration, sampled with emcee (``pip install "terramech[bayes]"``).

The likelihood is the fit's: independent normal errors of each measured value with the
standard deviation the fit weighed it by (the point's own and its quantity's scatter);
the prior is uniform over the bounds.  Walkers start in a small ball about the optimum
(emcee's affine-invariant ensemble, Foreman-Mackey et al. 2013, PASP 125, 306), and the
first ``burn`` steps are dropped.  Convergence is reported, not assumed: the integrated
autocorrelation time of each parameter (emcee's estimate), the acceptance fraction, the
effective number of samples, and whether the kept chain is longer than 50 times the
longest autocorrelation time (emcee's rule of thumb).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import MissingDependencyError
from . import engine

__all__ = ["posterior", "write_posterior_csv", "CONVERGED_TAUS"]

#: A chain is called converged when its kept length is this many autocorrelation times or more.
CONVERGED_TAUS = 50


class _LogProbability:
    """log posterior of a batch of parameter vectors (one per walker): -inf outside the bounds."""

    def __init__(self, problem, scales):
        self.problem = problem
        self.scales = scales

    def __call__(self, batch):
        batch = np.atleast_2d(batch)
        out = np.full(batch.shape[0], -np.inf)
        p = self.problem
        for i, values in enumerate(batch):
            if np.all(values >= p.lower) and np.all(values <= p.upper):
                r = p.residuals(p.to_unit(values), self.scales)
                out[i] = -0.5 * float(np.sum(r ** 2))
        return out


def _chunk_task(args):
    function, batch = args
    return function(batch)


class _Split:
    """emcee's vectorised log probability, the walkers split over processes."""

    def __init__(self, function, pool, workers):
        self.function, self.pool, self.workers = function, pool, workers

    def __call__(self, batch):
        if self.pool is None:
            return self.function(batch)
        parts = np.array_split(batch, self.workers)
        return np.concatenate(list(self.pool.map(_chunk_task, [(self.function, part) for part in parts])))


def posterior(calibration, samples: int = 20000, *, walkers: int | None = None, burn: int = 300, seed: int = 0,
              workers=None) -> dict:
    """Sample the posterior of a :class:`Calibration`'s free parameters; also stored as ``calibration.posterior``.

    Returns
    -------
    dict
        ``samples`` (array, samples x parameters, SI), ``names``, ``walkers``, ``steps``,
        ``burn``, ``acceptance_fraction``, ``autocorrelation_time`` (per parameter, in
        steps), ``effective_samples``, ``converged``, ``mean``, ``sd``, ``correlation``.
    """
    try:
        import emcee
    except ImportError:
        raise MissingDependencyError('the posterior needs emcee: pip install "terramech[bayes]"') from None
    fit = calibration.fit_result
    problem = fit.problem
    names = problem.names
    dim = len(names)
    walkers = int(walkers) if walkers else max(16, 2 * dim + 2)
    walkers += walkers % 2
    kept = math.ceil(samples / walkers)
    rng = np.random.default_rng(seed)
    spread = np.where(np.isfinite(fit.standard_errors) & (fit.standard_errors > 0),
                      fit.standard_errors, 1e-3 * (problem.upper - problem.lower))
    spread = np.minimum(spread, 0.1 * (problem.upper - problem.lower))
    start = fit.values + 0.1 * spread * rng.standard_normal((walkers, dim))
    start = np.clip(start, problem.lower + 1e-9 * (problem.upper - problem.lower),
                    problem.upper - 1e-9 * (problem.upper - problem.lower))
    log_probability = _LogProbability(problem, fit.scales)
    workers = engine.default_workers(workers)
    pool = None
    if workers > 1:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
        context = multiprocessing.get_context(method)
        if method == "forkserver":
            context.set_forkserver_preload(["terramech.calibrate"])
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    try:
        sampler = emcee.EnsembleSampler(walkers, dim, _Split(log_probability, pool, workers), vectorize=True)
        sampler.random_state = np.random.RandomState(int(seed)).get_state()      # its moves' draws, from the seed
        sampler.run_mcmc(start, burn + kept, progress=False)
    finally:
        if pool is not None:
            pool.shutdown()
    chain = sampler.get_chain(discard=burn, flat=True)[:samples]
    tau = np.asarray(sampler.get_autocorr_time(discard=burn, tol=0), dtype=float)
    longest = float(np.nanmax(tau)) if np.isfinite(tau).any() else math.inf
    sd = chain.std(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        correlation = np.corrcoef(chain, rowvar=False) if dim > 1 else np.ones((1, 1))
    result = {
        "samples": chain, "names": list(names), "walkers": walkers, "steps": burn + kept, "burn": burn,
        "seed": int(seed), "acceptance_fraction": float(np.mean(sampler.acceptance_fraction)),
        "autocorrelation_time": {n: float(t) for n, t in zip(names, tau)},
        "effective_samples": float(walkers * kept / longest) if math.isfinite(longest) and longest > 0 else 0.0,
        "converged": bool(math.isfinite(longest) and kept >= CONVERGED_TAUS * longest),
        "mean": {n: float(v) for n, v in zip(names, chain.mean(axis=0))},
        "sd": {n: float(v) for n, v in zip(names, sd)},
        "correlation": {a: {b: float(np.nan_to_num(correlation[i, j])) for j, b in enumerate(names)}
                        for i, a in enumerate(names)},
        "likelihood": "normal errors with the fit's standard deviations; prior uniform over the bounds",
    }
    calibration.posterior = result
    return result


def write_posterior_csv(path, calibration) -> None:
    """``posterior.csv``: one column per free parameter, ``name [SI unit]``, one row per sample."""
    from .parameters import SPECS

    post = calibration.posterior
    header = ",".join(f"{n} [{SPECS[n].unit or '-'}]" for n in post["names"])
    lines = [header] + [",".join(repr(float(v)) for v in row) for row in post["samples"]]
    from pathlib import Path

    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
