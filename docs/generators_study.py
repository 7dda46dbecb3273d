"""Generated regions of docs/cli-sweep.md and docs/cli-montecarlo.md, and their images.

``GENERATORS`` maps each region name (``<!-- generated: NAME -->``) to a function that
returns the region's text; the tests check every region equals its generator's output.
``python docs/generators_study.py --write`` fills the regions in the pages and
``--images`` redraws the pages' plots into ``docs/img/``.
"""

from __future__ import annotations

import functools
import json
import re
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
PAGES = ("cli-sweep.md", "cli-montecarlo.md")

SWEEP = ["rover.wheel.diameter=0.6 m:1.2 m:4"]
HEATMAP = ["terrain.segments.1.slope=8 deg:16 deg:9", "terrain.soil.0.friction_angle=30 deg:40 deg:6"]
MONTECARLO = ["terrain.segments.1.slope=uniform(10 deg, 16 deg)",
              "terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)"]
MC_SAMPLES, MC_SEED = 200, 1


@functools.cache
def _sweep():
    import terramech as tm

    return tm.sweep("apollo15-traverse", SWEEP, workers=1)


@functools.cache
def _montecarlo():
    import terramech as tm

    return tm.montecarlo("slope-climb", MONTECARLO, samples=MC_SAMPLES, seed=MC_SEED, design="lhs", metric="stuck",
                          workers=1)


def _g(value, digits=4):
    return "-" if value is None else f"{value:.{digits}g}"


def sweep_table() -> str:
    """The worked sweep's points (from runs.csv), as a Markdown table."""
    t = _sweep()
    columns = [("rover.wheel.diameter [m]", "D [m]"), ("termination", "termination"),
               ("duration [s]", "duration [s]"), ("energy_per_distance [J/m]", "energy per distance [J/m]"),
               ("mean_slip [-]", "mean slip"), ("max_sinkage [m]", "max sinkage [m]"),
               ("motor_limited_fraction [-]", "motor-limited")]
    lines = ["| " + " | ".join(title for _, title in columns) + " |", "|" + "---|" * len(columns)]
    for i in range(t.rows):
        lines.append("| " + " | ".join(_g(t[c][i]) if not isinstance(t[c][i], str) else t[c][i]
                                       for c, _ in columns) + " |")
    return "\n".join(lines)


def sweep_header() -> str:
    """The header line of the worked sweep's runs.csv."""
    return "```text\n" + ",".join(_sweep()) + "\n```"


def montecarlo_report() -> str:
    """The worked Monte Carlo study's figures, as ``terramech montecarlo`` prints them (without its time line)."""
    from terramech.cli.montecarlo import format_report

    lines = [line for line in format_report(_montecarlo()).splitlines() if not line.startswith(("time", "results"))]
    return "```text\n" + "\n".join(lines) + "\n```"


def montecarlo_summary() -> str:
    """An excerpt of the worked study's summary.json: the figures an analysis reads."""
    s = _montecarlo().summary
    keys = ("samples", "seed", "design", "runs", "termination_counts", "p_stuck", "p_stuck_interval",
            "p_stuck_method", "energy_per_distance_percentiles", "mean_slip_percentiles", "sensitivity",
            "sensitivity_method", "sensitivity_metric", "most_influential")

    def rounded(v):
        if isinstance(v, float):
            return float(f"{v:.6g}")
        if isinstance(v, dict):
            return {k: rounded(x) for k, x in v.items()}
        if isinstance(v, list):
            return [rounded(x) for x in v]
        return v

    return "```json\n" + json.dumps({k: rounded(s[k]) for k in keys}, indent=2) + "\n```"


def scaling_table() -> str:
    """The measured cost of campaigns by runs and by workers (benchmarks/results/bench_study.json)."""
    report = json.loads((ROOT / "benchmarks" / "results" / "bench_study.json").read_text(encoding="utf-8"))
    m = report["machine"]
    lines = [f"Measured on {m['cpu'] or 'an unnamed CPU'}, {m['cores']} cores, Python {m['python']}, numba "
             f"{m['numba']}; load average {report['load_average_start'][0]:.1f} at the start and "
             f"{report['load_average_end'][0]:.1f} at the end (other processes shared the cores).", "",
             "| runs | workers | how | chunks | wall time [s] | runs per second | load average after |",
             "|---|---|---|---|---|---|---|"]
    rows = [*report["by_runs"], *report["by_workers"]]
    seen = set()
    for r in rows:
        key = (r["runs"], r["workers"], r["executor"])
        if key in seen:
            continue
        seen.add(key)
        load = r.get("load_after")
        lines.append(f"| {r['runs']} | {r['workers']} | {r['executor']} | {r['chunks']} | {r['wall_s']:.1f} | "
                     f"{r['runs_per_s']:.1f} | {'-' if load is None else f'{load:.1f}'} |")
    c = report["campaign"]
    lines += ["", f"The {c['runs']}-run campaign, writing its files and plots: {c['wall_s']:.1f} s. One run costs "
                  f"{1e3 * report['cpu_per_run_s']:.0f} ms of CPU on one core. The four-point sweep of the user guide, "
                  f"`terramech sweep` in a fresh process (interpreter start, import, kernel load, four runs and "
                  f"four plots), took {report['sweep_4_points_s']:.1f} s."]
    return "\n".join(lines)


GENERATORS = {
    "study-sweep-table": sweep_table,
    "study-sweep-header": sweep_header,
    "study-montecarlo-report": montecarlo_report,
    "study-montecarlo-summary": montecarlo_summary,
    "study-scaling": scaling_table,
}

REGION = re.compile(r"(<!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>.*?)(\n<!-- end generated -->)", re.DOTALL)


def regions(text: str) -> dict:
    """Region name -> its current text in a page."""
    return {m.group("name"): m.group("body") for m in REGION.finditer(text)}


def fill(text: str) -> str:
    """The page with every region replaced by its generator's output."""
    return REGION.sub(lambda m: m.group(1) + GENERATORS[m.group("name")]() + m.group(4), text)


def draw_images() -> list:
    """The pages' plots: the worked sweep's line plot and the worked study's histograms and sensitivity."""
    import shutil

    import terramech as tm

    img = DOCS / "img"
    with tempfile.TemporaryDirectory() as tmp:
        tm.sweep("apollo15-traverse", SWEEP, workers=1, out=Path(tmp) / "sweep")
        for metric in ("energy_per_distance", "mean_slip"):
            shutil.copy(Path(tmp) / "sweep" / f"{metric}.png", img / f"study-sweep-{metric}.png")
        tm.sweep("slope-climb", HEATMAP, workers=1, out=Path(tmp) / "grid", metrics=["distance"])
        shutil.copy(Path(tmp) / "grid" / "distance.png", img / "study-sweep-heatmap.png")
        tm.montecarlo("slope-climb", MONTECARLO, samples=MC_SAMPLES, seed=MC_SEED, design="lhs", metric="stuck",
                      workers=1, out=Path(tmp) / "mc")
        for name in ("histograms", "sensitivity"):
            shutil.copy(Path(tmp) / "mc" / f"{name}.png", img / f"study-montecarlo-{name}.png")
    return [img / name for name in IMAGE_NAMES]


IMAGE_NAMES = ("study-sweep-energy_per_distance.png", "study-sweep-mean_slip.png", "study-sweep-heatmap.png",
               "study-montecarlo-histograms.png", "study-montecarlo-sensitivity.png")
IMAGES = (draw_images,)


if __name__ == "__main__":
    if "--images" in sys.argv:
        draw_images()
    if "--write" in sys.argv:
        for page in PAGES:
            path = DOCS / page
            path.write_text(fill(path.read_text(encoding="utf-8")), encoding="utf-8")
