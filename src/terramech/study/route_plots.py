"""A route study's figures: ``risk-map.png`` (the site, its soil, each route by P(stuck)) and ``along-track.png``.

matplotlib through its Agg canvas (no pyplot: no global state), written atomically.
"""

from __future__ import annotations

import numpy as np

__all__ = ["risk_map", "along_track"]

MAX_PIXELS = 900
"""The relief is drawn from at most this many pixels a side (every n-th pixel of a larger map)."""


def _figure(**kwargs):
    from ..plotting.canvas import _matplotlib

    figure, _ = _matplotlib()
    return figure(layout="constrained", **kwargs)


def _save(figure, path, dpi):
    from ..plotting.canvas import save_figure

    figure.set_dpi(dpi)
    save_figure(figure, path)


def _segment_values(segments, name, column):
    return [v for route, v in zip(segments["route"], segments[column]) if route == name]


def risk_map(path, profiles, segments, runs, summary) -> str:
    """Shaded relief, soil classes, the routes coloured by P(stuck) per segment and where runs got stuck."""
    from matplotlib import colormaps
    from matplotlib.collections import LineCollection
    from matplotlib.colors import BoundaryNorm, LightSource, ListedColormap, Normalize

    site = profiles[0].site
    step = max(1, int(np.ceil(max(site.shape) / MAX_PIXELS)))
    z = site.elevation[::step, ::step]
    (dx, dy), (ox, oy) = site.spacing, site.origin
    rows, cols = site.shape
    extent = (ox - dx / 2, ox + (cols - 0.5) * dx, oy - (rows - 0.5) * dy, oy + dy / 2)
    fig = _figure(figsize=(8.0, 8.0))
    ax = fig.subplots()
    shade = LightSource(azdeg=315, altdeg=35).hillshade(np.nan_to_num(z, nan=float(np.nanmean(z))),
                                                        vert_exag=2.0, dx=dx * step, dy=dy * step)
    ax.imshow(shade, cmap="gray", extent=extent, origin="upper", interpolation="nearest")
    if site.soil_class is not None:
        ids = sorted(site.classes)
        colours = colormaps["Set2"](np.arange(len(ids)) % 8)
        cmap = ListedColormap(colours)
        norm = BoundaryNorm(np.append(np.array(ids) - 0.5, ids[-1] + 0.5), cmap.N)
        classes = np.ma.masked_equal(site.soil_class[::step, ::step], 0)
        ax.imshow(classes, cmap=cmap, norm=norm, alpha=0.28, extent=extent, origin="upper", interpolation="nearest")
        for i, c in zip(ids, colours):
            ax.plot([], [], "s", color=c, alpha=0.5, label=f"class {i}: {site.classes[i].name}")
    risk = colormaps["plasma"].with_extremes(bad="0.75")    # grey: a segment no run reached
    line = None
    for profile in profiles:
        name = profile.route.name
        edges = np.append(_segment_values(segments, name, "start [m]"), _segment_values(segments, name, "end [m]")[-1])
        p = np.array([np.nan if v is None else v for v in _segment_values(segments, name, "p_stuck")])
        k = np.clip(np.searchsorted(edges, profile.distance, side="right") - 1, 0, p.size - 1)
        pts = np.column_stack([profile.x, profile.y])
        seg = np.stack([pts[:-1], pts[1:]], axis=1)
        ax.add_collection(LineCollection(seg, colors="white", linewidths=6.0))   # an outline for contrast
        line = LineCollection(seg, cmap=risk, norm=Normalize(0.0, 1.0), linewidths=4.0)
        line.set_array(np.ma.masked_invalid(p[k[:-1]]))
        ax.add_collection(line)
        at = profile.x.size * 2 // 5       # the name 40 % along: the routes of one study often share a start
        ax.annotate(name, (profile.x[at], profile.y[at]), textcoords="offset points", xytext=(8, -12), fontsize=9,
                    color="black", bbox={"boxstyle": "round", "fc": "white", "alpha": 0.7})
        mine = [d for route, term, d in zip(runs["route"], runs["termination"], runs["distance [m]"])
                if route == name and term in ("stuck", "halted") and d is not None]
        if mine:
            ax.plot(np.interp(mine, profile.distance, profile.x), np.interp(mine, profile.distance, profile.y), "x",
                    color="red", markersize=6, label=f"stuck or halted ({name})" if len(profiles) < 4 else None)
    if line is not None:
        fig.colorbar(line, ax=ax, shrink=0.8, label="P(stuck) in the segment (grey: not reached)")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_aspect("equal")
    crs = site.crs
    synthetic = " (SYNTHETIC site)" if getattr(site, "synthetic", False) else ""
    ax.set_title(f"{site.name or 'site'}{synthetic}: {summary['samples']} samples, seed {summary['seed']} ({crs})",
                 fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=7, framealpha=0.8)
    _save(fig, path, 110)
    return path.name


def along_track(path, profiles, segments) -> str:
    """Per route: elevation; slope and cross slope; soil class; P(stuck) per segment with its interval."""
    n = len(profiles)
    fig = _figure(figsize=(5.5 * n, 9.0))
    axes = fig.subplots(4, n, sharex="col", squeeze=False)
    for j, profile in enumerate(profiles):
        name = profile.route.name
        d = profile.distance
        a = axes[:, j]
        a[0].plot(d, profile.elevation, color="0.2")
        a[0].set_ylabel("elevation [m]")
        a[0].set_title(name)
        a[1].plot(d, np.degrees(profile.slope), label="slope (uphill +)")
        a[1].plot(d, np.degrees(profile.cross_slope), label="cross slope (falls right +)", alpha=0.8)
        a[1].set_ylabel("[deg]")
        a[1].legend(fontsize=7)
        a[2].step(d, profile.soil_class, where="post", color="tab:brown")
        a[2].set_ylabel("soil class")
        a[2].set_yticks(sorted(set(profile.soil_class.tolist())))
        start = np.array(_segment_values(segments, name, "start [m]"))
        end = np.array(_segment_values(segments, name, "end [m]"))
        mid = 0.5 * (start + end)
        p = np.array([np.nan if v is None else v for v in _segment_values(segments, name, "p_stuck")])
        lo = np.array([np.nan if v is None else v for v in _segment_values(segments, name, "p_stuck_low")])
        hi = np.array([np.nan if v is None else v for v in _segment_values(segments, name, "p_stuck_high")])
        a[3].bar(mid, np.nan_to_num(p), width=0.9 * (end - start), color="tab:red", alpha=0.6)
        a[3].errorbar(mid, np.nan_to_num(p), yerr=[np.nan_to_num(p - lo), np.nan_to_num(hi - p)], fmt="none",
                      ecolor="black", capsize=2, lw=0.8)
        a[3].set_ylim(0.0, 1.0)
        a[3].set_ylabel("P(stuck) in segment\n(95 % interval)")
        a[3].set_xlabel("distance along the route [m]")
    _save(fig, path, 100)
    return path.name
