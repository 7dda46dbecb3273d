"""Studies of many runs: trade-study sweeps over a grid and Monte Carlo campaigns over distributions.

Both run through :func:`terramech.run_batch`, in chunks on a local process pool or a
Dask cluster (:mod:`terramech.study.execution`), and write ``runs.csv``,
``summary.json``, ``config.toml`` and plots into a results directory.
"""

from __future__ import annotations

from .montecarlo import montecarlo
from .results import StudyTable, replay_overrides
from .sweep import sweep

__all__ = ["sweep", "montecarlo", "StudyTable", "replay_overrides"]
