"""Figures of one wheel on its soil: drawbar pull, tractive force and resistance against slip."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .canvas import _matplotlib, save_figure


def plot_slip_curves(resistance, normal_load, path, *, bulldozing=True, braked=False, slip=None,
                     title=None, points=401) -> Path:
    """Draw drawbar pull, tractive force and total resistance of a wheel against slip.

    Slip runs from -1 (locked wheel sliding) through 0 to 1 (spinning in place),
    see decision D3 (docs/decisions.md#d3); tractive force is odd in slip (decision D4).

    Parameters
    ----------
    resistance : WheelResistance or WongReeceResistance
        The wheel on its soil, by the white paper's model or Wong-Reece's (whose
        resistance takes no ``bulldozing`` or ``braked``: a negative slip brakes).
    normal_load : float or sequence of float
        Load on the wheel normal to the ground, W; several loads draw one set of
        curves each, told apart by line style. [N]
    path : str or os.PathLike
        Image file to write; the format follows the suffix (``.png``).
    bulldozing : bool
        Whether the wheel bulldozes (a leading wheel, decision D13).
    braked : bool
        Whether the brakes are engaged (selects the rolling coefficient, eq. 15).
    slip : float, optional
        An operating point to mark on the curves (of every load). [-]
    title : str, optional
        Figure title; a description of wheel, soil and load if omitted.
    points : int
        Number of slip values on [-1, 1].

    Returns
    -------
    pathlib.Path
        ``path``, written atomically (see :func:`save_figure`).
    """
    return save_figure(slip_curves_figure(resistance, normal_load, bulldozing=bulldozing, braked=braked,
                                          slip=slip, title=title, points=points), path)


_LOAD_STYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)))


def slip_curves_figure(resistance, normal_load, *, bulldozing=True, braked=False, slip=None, title=None,
                       points=401):
    """The figure of :func:`plot_slip_curves` (a matplotlib Figure on the Agg canvas)."""
    Figure, _ = _matplotlib()
    loads = [float(w) for w in np.atleast_1d(np.asarray(normal_load, dtype=float)).ravel()]
    if not loads:
        raise ValueError("plot_slip_curves needs at least one normal load")
    slips = np.linspace(-1.0, 1.0, int(points))

    figure = Figure(figsize=(8.5 if len(loads) == 1 else 9.5, 4.8), dpi=120, layout="constrained")
    axes = figure.add_subplot()
    axes.axhline(0.0, color="0.25", linewidth=1.0, zorder=2)
    axes.axvline(0.0, color="0.25", linewidth=1.0, zorder=2)
    from ..wong_reece import WongReeceResistance

    wong_reece = isinstance(resistance, WongReeceResistance)
    if wong_reece:
        curves = (
            ("drawbar_pull", "drawbar pull $DP = F_t - R$", "tab:blue", "-"),
            ("tractive_force", r"tractive force $F_t = r_s b \int \tau \cos\theta$, Wong-Reece", "tab:green", "--"),
            ("total_resistance", r"resistance $R = r b \int \sigma \sin\theta$", "tab:red", ":"),
        )

        def evaluate(load, slip):
            return resistance.evaluate(load, slip=slip)
    else:
        equation = "(26), grousers" if resistance.wheel.has_grousers else "(23)"
        curves = (
            ("drawbar_pull", "drawbar pull $DP = H - R$", "tab:blue", "-"),
            ("tractive_force", f"tractive force $H$, eq. {equation}", "tab:green", "--"),
            ("total_resistance", "total resistance $R = R_c + R_b + R_r$", "tab:red", ":"),
        )

        def evaluate(load, slip):
            return resistance.evaluate(load, slip=slip, bulldozing=bulldozing, braked=braked)
    for k, load in enumerate(loads):
        forces = evaluate(load, slips)
        for name, label, color, style in curves:
            if len(loads) > 1:   # colour tells the quantity, line style the load
                style, label = _LOAD_STYLES[k % len(_LOAD_STYLES)], f"{label.split(',')[0]}, W = {load:g} N"
            axes.plot(slips, np.broadcast_to(getattr(forces, name), slips.shape), linestyle=style, color=color,
                      linewidth=1.8, label=label, zorder=3)
        if slip is not None:
            here = evaluate(load, float(slip))
            for name, _, color, _ in curves:
                axes.plot([here.slip], [getattr(here, name)], "o", color=color, markersize=5, zorder=4)
            axes.annotate(f"s = {here.slip:g}\nDP = {here.drawbar_pull:.1f} N", (here.slip, here.drawbar_pull),
                          xytext=(8, -26), textcoords="offset points", fontsize=8, color="tab:blue")
    axes.set_xlim(-1.0, 1.0)
    axes.set_xlabel("slip $s$ [-]   (negative: braking, positive: driving)")
    axes.set_ylabel("force per wheel [N]")
    if title is None:
        wheel, soil = resistance.wheel, resistance.soil
        load_text = ", ".join(f"{w:g}" for w in loads)
        conditions = ", Wong-Reece" if wong_reece else \
            f"{', bulldozing' if bulldozing else ''}{', braked' if braked else ''}"
        title = (f"wheel D = {wheel.diameter:g} m, b = {wheel.width:g} m on {soil.name or 'soil'}, "
                 f"W = {load_text} N{conditions}")
    axes.set_title(title, fontsize=9)
    axes.grid(True, color="0.9", linewidth=0.6, zorder=0)
    axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, fontsize=8)
    return figure
