"""Speed of studies: a 1000-run Monte Carlo of the default scenario, and how cost grows with runs and workers.

Not a test (the machine is shared and noisy): run it by hand,

    python benchmarks/bench_study.py [--runs 1000] [--json benchmarks/results/bench_study.json]

What it measures, each as whole-call wall time (``time.perf_counter``) of
``terramech.montecarlo`` / ``terramech.sweep``, process start-up of the pool included:

1. **campaign**: ``--runs`` runs of apollo15-traverse with the soil's friction angle
   uniform over 30-40 deg, the rover's mass normal(697 kg, 30 kg) and the wheel diameter
   uniform over 0.75-0.9 m, on every core (the default pool), writing runs.csv,
   runs.parquet, summary.json and the plots;
2. **runs**: the same campaign at a quarter, half and all of ``--runs`` on every core;
3. **workers**: ``--runs / 4`` runs with 1 (in-process), 2, 3 and 4 workers;
4. **sweep**: the four-point wheel-diameter sweep of the user guide, ``terramech sweep`` with
   default settings in a fresh process (interpreter start, import and plots included);
5. **CPU per run**: ``--runs / 8`` runs in this process on one numba thread, CPU time
   per run (``time.process_time``), what a run costs a core when nothing else runs.

The machine's load average is recorded before and after: other processes on a shared
machine take cores from the workers, and wall times rise with it.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

VARY = ["terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)", "rover.mass=normal(697 kg, 30 kg)",
        "rover.wheel.diameter=uniform(0.75 m, 0.9 m)"]


def machine() -> dict:
    import numba
    import numpy as np

    model = ""
    try:
        with open("/proc/cpuinfo") as handle:
            model = next((line.split(":", 1)[1].strip() for line in handle if line.startswith("model name")), "")
    except OSError:
        pass
    from terramech.study.execution import default_workers

    return {"cpu": model, "cores": default_workers(), "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__, "platform": platform.platform()}


def campaign(runs: int, workers=None, out=None, seed=1):
    import terramech as tm

    started = time.perf_counter()
    table = tm.montecarlo("apollo15-traverse", VARY, samples=runs, seed=seed, workers=workers, out=out,
                          plots=out is not None)
    wall = time.perf_counter() - started
    ex = table.summary["execution"]
    return {"runs": runs, "workers": ex["workers"], "executor": ex["executor"], "chunks": ex["chunks"],
            "wall_s": round(wall, 3), "runs_per_s": round(runs / wall, 2), "p_stuck": table.summary["p_stuck"],
            "load_after": round(os.getloadavg()[0], 2)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "bench_study.json"))
    args = parser.parse_args(argv)
    import terramech as tm

    tm.run_batch([("apollo15-traverse", ['simulation.time_limit="1 s"'])])  # kernel loaded: not timed below
    report = {"machine": machine(), "load_average_start": os.getloadavg(), "vary": VARY}
    with tempfile.TemporaryDirectory() as tmp:
        report["campaign"] = campaign(args.runs, out=Path(tmp) / "mc")
        print("campaign", report["campaign"], flush=True)
    report["by_runs"] = [campaign(n) for n in (args.runs // 4, args.runs // 2)] + [report["campaign"]]
    print("by_runs", report["by_runs"], flush=True)
    report["by_workers"] = [campaign(args.runs // 4, workers=w) for w in (1, 2, 3, 4)]
    print("by_workers", report["by_workers"], flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        command = [sys.executable, "-m", "terramech", "sweep", "apollo15-traverse", "--vary",
                   "rover.wheel.diameter=0.6 m:1.2 m:4", "--out", str(Path(tmp) / "sweep"), "--quiet"]
        started = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        report["sweep_4_points_s"] = round(time.perf_counter() - started, 3)  # a fresh process: import included
    import numba

    from terramech.study.execution import execute

    numba.set_num_threads(1)
    from terramech.study.campaign import base_config

    _, base, _ = base_config("apollo15-traverse")
    n = max(1, args.runs // 8)
    cpu = time.process_time()
    execute(base, [[f'rover.wheel.diameter="{0.75 + 0.15 * i / n!r} m"'] for i in range(n)], workers=1)
    report["cpu_per_run_s"] = round((time.process_time() - cpu) / n, 4)
    report["load_average_end"] = os.getloadavg()
    print(json.dumps(report, indent=2))
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    sys.exit(main())
