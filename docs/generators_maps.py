"""Generated regions of docs/maps.md, docs/fields.md, docs/cli-route.md and docs/performance.md, and their images.

``GENERATORS`` maps each region name (``<!-- generated: NAME -->``) to a function that
returns the region's text; ``docs/generate.py`` fills and checks them.  ``IMAGES`` draws
the pages' figures into ``docs/img/``.
"""

from __future__ import annotations

import functools
import json
import math
import tempfile
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
ROUTE_SAMPLES, ROUTE_SEED = 20, 1
FIELD_REALISATIONS, FIELD_SHAPE, FIELD_DX, FIELD_LENGTH = 200, (64, 128), 5.0, 30.0


# --------------------------------------------------------------------------- georeferencing


def _plane_site(a, b, crs, origin, spacing, shape):
    from terramech.maps import SiteMap, SoilClass
    from terramech.soil import SoilParameter

    lunar = SoilParameter.from_preset("lunar-white-paper")
    values = {k: getattr(lunar, k) for k in ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight",
                                              "shear_modulus")}
    rows, cols = shape
    x = origin[0] + np.arange(cols) * spacing
    y = origin[1] - np.arange(rows) * spacing
    z = a * x[None, :] + b * y[:, None]
    return SiteMap.from_arrays(z, spacing, origin=origin, crs=crs, soil_class=np.ones(shape, int),
                               classes={1: SoilClass(1, "lunar", values)})


def georeferencing() -> str:
    """Measured errors of the sampling against analytic planes, the sphere's geodesic and a spike."""
    from terramech.maps import Route, SiteMap

    rows = []
    a, b = 0.05, -0.03
    site = _plane_site(a, b, "LOCAL", (100.0, 900.0), 2.0, (300, 400))
    route = Route.from_points([[150.0, 850.0], [700.0, 700.0]])
    p = route.profile(site, 1.0)
    u = np.array([550.0, -150.0]) / math.hypot(550.0, 150.0)
    e_along = np.abs(p.slope - math.atan(a * u[0] + b * u[1])).max()
    e_cross = np.abs(p.cross_slope - math.atan(-(a * u[1] - b * u[0]))).max()
    rows.append(("plane z = 0.05 x - 0.03 y, local frame, 570 m line", f"{e_along:.1e}", f"{e_cross:.1e}", "-"))
    radius = 1737400.0
    site = _plane_site(0.02, 0.04, "IAU_2015:30135", (-6000.0, 158000.0), 20.0, (700, 601))
    route = Route.from_points([[-5000.0, 151713.0], [5000.0, 151713.0]])
    p = route.profile(site, 5.0)
    k = 1.0 + (p.x ** 2 + p.y ** 2) / (4 * radius ** 2)
    e_along = np.abs(p.slope - np.arctan(k * 0.02)).max()
    e_cross = np.abs(p.cross_slope - np.arctan(k * 0.04)).max()
    chi = 2 * np.arctan(np.hypot([-5000.0, 5000.0], [151713.0, 151713.0]) / (2 * radius))
    lat, lon = -math.pi / 2 + chi, np.arctan2([-5000.0, 5000.0], [151713.0, 151713.0])
    h = (math.sin((lat[1] - lat[0]) / 2) ** 2
         + math.cos(lat[0]) * math.cos(lat[1]) * math.sin((lon[1] - lon[0]) / 2) ** 2)
    geodesic = 2 * radius * math.asin(math.sqrt(h))
    rows.append(("plane z = 0.02 x + 0.04 y, IAU_2015:30135 at 85 deg S, 10 km line", f"{e_along:.1e}",
                 f"{e_cross:.1e}", f"relative error {abs(p.length / geodesic - 1):.1e} (the map's length: "
                 f"{abs(route.length / geodesic - 1):.1e})"))
    z = np.zeros((50, 80))
    z[20, 37] = 5.0
    spike = SiteMap.from_arrays(z, 4.0, soil_class=np.ones(z.shape, int), classes=site.classes)
    q = Route.from_points([[10.0, -80.0], [300.0, -80.0]]).profile(spike, 0.5)
    i = int(np.argmax(q.elevation))
    rows.append(("one-pixel spike at (148, -80) m, 4 m pixels", "-", "-",
                 f"peak found at ({q.x[i]:g}, {q.y[i]:g}) m, {q.distance[i]:g} m along"))
    lines = ["| case | along-track slope error [rad] | cross slope error [rad] | length against the geodesic |",
             "|---|---|---|---|"]
    lines += [f"| {c} | {x} | {y} | {w} |" for c, x, y, w in rows]
    return "\n".join(lines)


# --------------------------------------------------------------------------- fields


@functools.cache
def _fields():
    from terramech.fields import gaussian_field

    return np.array([gaussian_field(FIELD_SHAPE, FIELD_DX, length=FIELD_LENGTH, seed=s)
                     for s in range(FIELD_REALISATIONS)])


def _lag(f, cells):
    return float(np.corrcoef(f[:, :, :-cells].ravel(), f[:, :, cells:].ravel())[0, 1])


def field_statistics() -> str:
    """Measured statistics of 200 seeded realisations against their targets."""
    from terramech.fields import correlate, marginal

    f = _fields()
    rows = [("pointwise variance (target 1)", f"{f.var(axis=0).mean():.4f}",
             f"{abs(f.var(axis=0).mean() - 1) * 100:.2f} %", "5 %")]
    for lag in (FIELD_LENGTH / 2, FIELD_LENGTH, 2 * FIELD_LENGTH):
        target = math.exp(-lag / FIELD_LENGTH)
        got = _lag(f, round(lag / FIELD_DX))
        rows.append((f"correlation at {lag:g} m (target exp(-{lag / FIELD_LENGTH:g}) = {target:.4f})", f"{got:.4f}",
                     f"{abs(got - target):.4f}", "0.03"))
    v = marginal(f, "lognormal", 200.0, cov=0.5)
    median, cov = float(np.median(v)), float(v.std() / v.mean())
    rows.append(("lognormal median (target 200 Pa)", f"{median:.2f} Pa", f"{abs(median / 200 - 1) * 100:.2f} %", "3 %"))
    rows.append(("lognormal cov (target 0.5)", f"{cov:.4f}", f"{abs(cov / 0.5 - 1) * 100:.2f} %", "5 %"))
    mixed = correlate(np.stack([f[:100], f[100:]]), [[1.0, -0.4], [-0.4, 1.0]])
    rho = float(np.corrcoef(mixed[0].ravel(), mixed[1].ravel())[0, 1])
    rows.append(("imposed cross-correlation (target -0.4)", f"{rho:.4f}", f"{abs(rho + 0.4):.4f}", "0.05"))
    lines = [f"{FIELD_REALISATIONS} realisations of an exponential field, l = {FIELD_LENGTH:g} m, on "
             f"{FIELD_SHAPE[0]} x {FIELD_SHAPE[1]} cells of {FIELD_DX:g} m, seeds 0 to {FIELD_REALISATIONS - 1}:", "",
             "| statistic | measured | error | allowed by the tests |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    return "\n".join(lines)


def draw_variogram() -> list:
    """docs/img/fields-variogram.png: semivariograms of realisations against the models, both correlation models."""
    from matplotlib.figure import Figure

    from terramech.fields import gaussian_field
    from terramech.plotting.canvas import save_figure

    fig = Figure(figsize=(6.4, 4.2), layout="constrained", dpi=100)
    ax = fig.subplots()
    lags = np.arange(1, 25)
    h = lags * FIELD_DX
    for covariance, colour in (("exponential", "tab:blue"), ("gaussian", "tab:orange")):
        f = _fields() if covariance == "exponential" else np.array(
            [gaussian_field(FIELD_SHAPE, FIELD_DX, length=FIELD_LENGTH, covariance="gaussian", seed=s)
             for s in range(FIELD_REALISATIONS)])
        gamma = [0.5 * np.mean((f[:, :, k:] - f[:, :, :-k]) ** 2) for k in lags]
        model = 1 - (np.exp(-h / FIELD_LENGTH) if covariance == "exponential" else np.exp(-(h / FIELD_LENGTH) ** 2))
        ax.plot(h, model, color=colour, label=f"{covariance} model, l = {FIELD_LENGTH:g} m")
        ax.plot(h, gamma, "o", color=colour, ms=4, label=f"{FIELD_REALISATIONS} realisations")
    ax.set_xlabel("lag h [m]")
    ax.set_ylabel("semivariogram gamma(h) [variance]")
    ax.legend(fontsize=8)
    path = DOCS / "img" / "fields-variogram.png"
    save_figure(fig, path)
    return [path]


# --------------------------------------------------------------------------- route study


@functools.cache
def _route_study():
    from terramech.study.route import route_study

    folder = Path(tempfile.mkdtemp(prefix="terramech-docs-route-"))
    return route_study("south-pole-route", samples=ROUTE_SAMPLES, seed=ROUTE_SEED, out=folder / "study"), folder


def route_report() -> str:
    """The worked route study, as ``terramech route`` prints it (without its time line)."""
    from terramech.cli.route import format_report

    study, _ = _route_study()
    lines = [line for line in format_report(study).splitlines() if " runs (" not in line]
    return "```text\n" + "\n".join(lines) + "\n```"


def route_segments() -> str:
    """The first rows of the worked study's segments.csv, each route."""
    study, folder = _route_study()
    text = (folder / "study" / "segments.csv").read_text(encoding="utf-8").splitlines()
    keep = [text[0]] + [line for line in text[1:] if line.split(",")[1] in ("0", "1", "2")]
    return "```text\n" + "\n".join(keep) + "\n```"


def route_summary() -> str:
    """An excerpt of the worked study's summary.json."""
    study, _ = _route_study()
    s = study.summary

    def rounded(v):
        if isinstance(v, float):
            return float(f"{v:.5g}")
        if isinstance(v, dict):
            return {k: rounded(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rounded(x) for x in v]
        return v

    route = {k: s["routes"][1][k] for k in ("name", "length", "runs", "stuck_runs", "p_stuck", "p_stuck_interval",
                                             "energy_per_distance_percentiles", "duration_percentiles",
                                             "energy_cvar95", "max_cross_slope_deg")}
    out = {"samples": s["samples"], "seed": s["seed"], "routes": ["...", route], "comparison": s["comparison"]}
    return "```json\n" + json.dumps(rounded(out), indent=2) + "\n```"


def draw_route() -> list:
    import shutil

    _, folder = _route_study()
    out = []
    for name in ("risk-map.png", "along-track.png"):
        target = DOCS / "img" / f"route-{name}"
        shutil.copy(folder / "study" / name, target)
        out.append(target)
    return out


# --------------------------------------------------------------------------- benchmarks


def bench_maps() -> str:
    """The measured speed of maps, fields and route studies (benchmarks/results/bench_maps.json)."""
    path = ROOT / "benchmarks" / "results" / "bench_maps.json"
    b = json.loads(path.read_text(encoding="utf-8"))
    m, s, f, r, y = b["machine"], b["sampling"], b["fields"], b["route_study"], b["synth"]
    pool = r["pool"]
    d1, d2 = r["dask"]
    return "\n".join([
        f"Measured on {b['date']} on {m['cpu'] or 'an unnamed CPU'}, {m['cores']} cores (1-minute load average "
        f"{b['load_average_start'][0]:.1f} at the start, {b['load_average_end'][0]:.1f} at the end: other work "
        f"shared the cores), Python {m['python']}, numpy {m['numpy']}, numba {m['numba']} "
        "(`python benchmarks/bench_maps.py --json benchmarks/results/bench_maps.json`):",
        "",
        "| figure | measured | goal |",
        "|---|---|---|",
        f"| sampling a 10 km route (1 m samples) from a 3200 × 3200 map, local frame, median CPU | "
        f"**{s['LOCAL']['cpu_median_s'] * 1e3:.0f} ms** (`map_coordinates`, elevation only: "
        f"{s['baseline_map_coordinates_cpu_s'] * 1e3:.1f} ms) | ≤ 1 s |",
        f"| the same in IAU_2015:30135 (pyproj scale factor at every sample), median CPU | "
        f"**{s['IAU_2015:30135']['cpu_median_s'] * 1e3:.0f} ms** | ≤ 1 s |",
        f"| one realisation of 4 soil parameters over 10 km × 1 km at 5 m, median CPU | "
        f"**{f['cached_cpu_median_s']:.3f} s** (the first of a study, embeddings included: {f['first_cpu_s']:.2f} s; "
        f"gstools' default generator, scaled from 100 × 1000 cells: {f['gstools_cpu_s_scaled']:.0f} s) | ≤ 0.15 s |",
        f"| a realisation of a {pool['route_length_m'] / 1e3:.0f} km route, end to end (field, terrain, run, "
        f"segments), CPU of one core, {pool['in_process_realisations']} in one process | "
        f"**{pool['cpu_per_realisation_s']:.2f} CPU-s**: 1000 on all {m['cores']} cores "
        f"**{pool['cpu_1000_on_all_cores_s'] / 60:.1f} min** of CPU each (extrapolated, linear) | ≤ 6 min wall |",
        f"| {pool['realisations']} realisations on the local pool ({pool['workers']} workers), wall under the load "
        f"above | {pool['wall_s']:.0f} s; extrapolated linearly to 1000: "
        f"{pool['extrapolated_1000_wall_s'] / 60:.0f} min wall | ≤ 6 min |",
        f"| peak memory | {pool['peak_rss_one_process_mb']:.0f} MB a process; about "
        f"{pool['peak_rss_estimate_mb'] / 1024:.1f} GB for the pool and its parent | ≤ 3 GB |",
        f"| Dask LocalCluster, {d1['realisations']} realisations, 1 and 2 workers | {d1['wall_s']:.0f} s and "
        f"{d2['wall_s']:.0f} s wall: **{r['dask_speedup_2_over_1']:.2f}× faster with 2** | linear in workers |",
        f"| synthetic 4 km² site at 1 m (2000 × 2000) | **{y['cpu_s']:.2f} s CPU** ({y['wall_s']:.2f} s wall) | "
        "≤ 5 s |",
    ])


GENERATORS = {
    "maps-georeferencing": georeferencing,
    "fields-statistics": field_statistics,
    "route-report": route_report,
    "route-segments": route_segments,
    "route-summary": route_summary,
    "bench-maps": bench_maps,
}
IMAGES = (draw_variogram, draw_route)
