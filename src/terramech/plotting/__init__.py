"""Plots of terramech results (matplotlib, an optional dependency: ``pip install "terramech[plot]"``).

matplotlib is imported inside the functions that draw, so importing terramech never
needs it.  Figures are drawn with the object-oriented API on the Agg canvas, without
pyplot: no global backend is switched and no figure is left open.

:mod:`~terramech.plotting.canvas` holds the Agg canvas and the atomic :func:`save_figure`,
:mod:`~terramech.plotting.wheel` the slip curves of one wheel, :mod:`~terramech.plotting.rover`
the dashboard and profile of a rover run (drawn from a :class:`~terramech.plotting.rover.RunData`).
"""

from __future__ import annotations

from pathlib import Path

from .canvas import MISSING_MATPLOTLIB, _matplotlib, save_figure
from .wheel import _LOAD_STYLES, plot_slip_curves, slip_curves_figure

__all__ = ["MISSING_MATPLOTLIB", "plot_result", "plot_slip_curves", "save_figure", "slip_curves_figure"]


def plot_result(result, out_dir=None) -> list[Path]:
    """Redraw every figure of a run (``dashboard.png``, ``profile.png``) without running it again.

    Parameters
    ----------
    result : RunResult, str or os.PathLike, or dict
        A saved result (``terramech.load_result(DIR)``), its directory, or what
        :func:`terramech.run_scenario` returned.
    out_dir : str or os.PathLike, optional
        Directory to write the figures into (created if needed); by default the
        result's own directory.

    Returns
    -------
    list of pathlib.Path
        The figures written.
    """
    from . import rover as plots

    if isinstance(result, dict) and "result" in result:      # what run_scenario returned
        if result.get("out") is not None:
            return plots.plot_saved(result["out"], out_dir)
        if out_dir is None:
            raise ValueError("plot_result: the run was not written to a directory; give out_dir")
        data = plots.RunData.from_batch(result["result"], 0, result["config"])
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        return [plots.draw_dashboard(data, out_dir / plots.FIGURES[0]),
                plots.draw_profile(data, out_dir / plots.FIGURES[1])]
    return plots.plot_saved(result, out_dir)
