"""Speed of the rover simulator: real-time factor of one run, throughput of a batch.

Not a test (the machine is shared and noisy): run it by hand,

    python benchmarks/bench_sim.py [--rounds 3] [--batch 1000] [--json]

and read ratios and medians.  What it measures, in the same run:

1. the default scenario (apollo15-traverse, 10 ms steps, recording every step, no
   files written): simulated seconds per wall second, median of ``--rounds``;
2. a batch of ``--batch`` copies of that rover, advanced ``--batch-seconds`` of
   simulated time without recording: rover-seconds of simulated time per wall
   second, median of rounds;
3. the baseline for (2): the same rover-seconds as sequential single runs (a batch of
   one, ``--batch-seconds`` each), so the batch's gain is a ratio measured in one run.

Goals: (1) faster than 300x real time on one core; (2) more than
20 000 rover-seconds per wall second for a batch of 1000.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np

from terramech.config import batch_model, load_scenario
from terramech.sim import SimulationSettings, simulate


def machine() -> dict:
    model = ""
    try:
        with open("/proc/cpuinfo") as handle:
            model = next((line.split(":", 1)[1].strip() for line in handle if line.startswith("model name")), "")
    except OSError:
        pass
    return {"cpu": model or platform.processor(), "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__}


def realtime_factor(rounds: int) -> list[float]:
    config, label = load_scenario("apollo15-traverse")
    factors = []
    for _ in range(rounds):
        model, settings = batch_model([config], label)
        start = time.perf_counter()
        result = simulate(model, settings)
        wall = time.perf_counter() - start
        factors.append(result.summary[0]["duration"] / wall)
    return factors


def batch_throughput(size: int, seconds: float, rounds: int) -> tuple[list[float], list[float]]:
    config, label = load_scenario("apollo15-traverse")
    settings = SimulationSettings(time_step=0.01, time_limit=seconds, record=False)
    batch, single = [], []
    for _ in range(rounds):
        model, _ = batch_model([config] * size, label)
        start = time.perf_counter()
        simulate(model, settings)
        batch.append(size * seconds / (time.perf_counter() - start))
        model, _ = batch_model([config], label)
        start = time.perf_counter()
        for _ in range(max(1, min(size, 20))):      # 20 single runs are plenty to time one
            simulate(model, settings)
        single.append(max(1, min(size, 20)) * seconds / (time.perf_counter() - start))
    return batch, single


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--batch", type=int, default=1000)
    parser.add_argument("--batch-seconds", type=float, default=5.0)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    factors = realtime_factor(args.rounds)
    batch, single = batch_throughput(args.batch, args.batch_seconds, args.rounds)
    ratios = [b / s for b, s in zip(batch, single)]
    figures = {
        "machine": machine(),
        "realtime_factor_median": statistics.median(factors),
        "realtime_factor_rounds": factors,
        "batch_size": args.batch,
        "batch_rover_seconds_per_second_median": statistics.median(batch),
        "single_rover_seconds_per_second_median": statistics.median(single),
        "batch_over_single_ratio_median": statistics.median(ratios),
    }
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    print(f"machine: {figures['machine']}")
    print(f"default scenario, 10 ms steps: {figures['realtime_factor_median']:.1f}x real time "
          f"(median of {args.rounds}; target > 300x)")
    print(f"batch of {args.batch}: {figures['batch_rover_seconds_per_second_median']:.0f} rover-s per wall s "
          f"(median; target > 20 000)")
    print(f"single runs: {figures['single_rover_seconds_per_second_median']:.1f} rover-s per wall s; "
          f"batch / single = {figures['batch_over_single_ratio_median']:.0f}x (median of per-round ratios)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
