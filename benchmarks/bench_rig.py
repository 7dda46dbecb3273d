"""CPU time of a single-wheel rig sweep: ``terramech.rig`` over 10^5 slips.

Run ``python benchmarks/bench_rig.py`` (``--help`` for options).  The script sweeps an
Apollo LRV wheel on the ``lunar-white-paper`` soil at one normal load (283.5 N) through
``--points`` slips (default 10^5) from -1 to 1, in ``--rounds`` rounds, and reports the
median, minimum and maximum CPU time (``time.process_time``) and wall time of a round.
A round is the whole ``terramech.rig`` call: input checks, the wheel model on the
arrays, tractive efficiency, and the two root searches (self-propelled slip, peak
efficiency).  It also times the sweep with three loads (3 x 10^5 points).  It writes
``benchmarks/results/bench_rig.json`` (``--out`` to change).

The machine is shared and noisy: only medians (and the spread) are reported.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import statistics
import sys
import time
from datetime import date
from pathlib import Path

import numpy as np

import terramech as tm

HERE = Path(__file__).resolve().parent


def machine() -> dict:
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as stream:
            for line in stream:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count(), "python": platform.python_version(), "numpy": np.__version__,
            "terramech": tm.__version__, "load_average_1min_at_start": os.getloadavg()[0]}


def time_rounds(call, rounds: int) -> dict:
    call()  # warm-up: imports, caches
    cpu, wall = [], []
    for _ in range(rounds):
        gc.collect()
        c0, w0 = time.process_time(), time.perf_counter()
        call()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return {"cpu_s_median": statistics.median(cpu), "cpu_s_min": min(cpu), "cpu_s_max": max(cpu),
            "wall_s_median": statistics.median(wall), "rounds_cpu_s": cpu}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000, help="slips of the sweep [100000]")
    parser.add_argument("--rounds", type=int, default=21, help="timed rounds [21]")
    parser.add_argument("--out", default=str(HERE / "results" / "bench_rig.json"), help="JSON record to write")
    args = parser.parse_args(argv)

    wheel = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    one = time_rounds(lambda: tm.rig(wheel, soil, 283.5, points=args.points), args.rounds)
    three = time_rounds(lambda: tm.rig(wheel, soil, [150.0, 283.5, 450.0], points=args.points), args.rounds)
    record = {
        "machine": machine(), "date": date.today().isoformat(),
        "configuration": {"wheel": "Apollo LRV, 0.818 m x 0.23 m, smooth", "soil": "lunar-white-paper",
                          "points": args.points, "rounds": args.rounds, "bulldozing": True},
        "one_load": one, "three_loads": three,
        "points_per_cpu_s_one_load": args.points / one["cpu_s_median"],
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    print(f"rig sweep of {args.points} slips, one load: median {1e3 * one['cpu_s_median']:.2f} ms CPU "
          f"(min {1e3 * one['cpu_s_min']:.2f}, max {1e3 * one['cpu_s_max']:.2f}; {args.rounds} rounds), "
          f"{1e3 * one['wall_s_median']:.2f} ms wall")
    print(f"three loads ({3 * args.points} points): median {1e3 * three['cpu_s_median']:.2f} ms CPU")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
