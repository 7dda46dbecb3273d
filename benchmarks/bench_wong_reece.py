"""Speed of the Wong–Reece model: vectorised, compiled, and in the simulator, each against a baseline.

Run ``python benchmarks/bench_wong_reece.py`` (``--json`` writes
``benchmarks/results/bench_wong_reece.json``).  In one run, on the ``lunar-white-paper``
soil and the Apollo LRV wheel (0.818 m x 0.23 m, smooth):

1. **vectorised**: ``WongReeceResistance.evaluate`` on a batch of ``--n`` states (loads
   uniform 50..1000 N; slips uniform in [-1, 1], and separately in [0, 1] and [-1, 0)), CPU time per
   state, median of ``--rounds`` rounds; the baseline is the adaptive-quadrature
   reference (``reference_forces``: scipy quad and brentq) on ``--reference`` of those
   states, which also gives the largest relative difference between the two;
2. **compiled**: the kernel's scalar transcription on the same states in a compiled
   loop, per state;
3. **simulator**: the default scenario's CPU time with each wheel model, interleaved
   rounds, and the ratio.

Only medians and ratios are reported (the machine is shared).  Goal: at most 20 us per
wheel state in a batch of 10^4.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_wheel import machine  # noqa: E402

import terramech as tm  # noqa: E402
from terramech import kernel as kw  # noqa: E402
from terramech.wong_reece import WongReeceResistance, reference_forces  # noqa: E402

DEFAULT_SEED = 20261215
TARGET_US = 20.0
FIELDS = ("entry_angle", "tractive_force", "total_resistance", "driving_torque")


@njit          # not cached: a cache keyed by this file alone would keep a changed kernel's old code
def _compiled(loads, slips, soil, wheel, options, out):
    field = np.zeros((kw.N_WRF, kw.MAX_NODES))
    for i in range(loads.size):
        t1, _z, ft, rs, tq, _e, _c = kw.wr_wheel(loads[i], slips[i], wheel[0], wheel[1], 0.0, soil[0], soil[1], soil[2],
                                              soil[3], soil[4], soil[5], options[0], options[1], 0.0, 0.0, False,
                                              1.0, 0.0, field)
        out[i, 0] = t1
        out[i, 1] = ft
        out[i, 2] = rs
        out[i, 3] = tq


def cpu(fn, rounds):
    times = []
    for _ in range(rounds):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=10_000, help="states in the batch (default 10000)")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--reference", type=int, default=40, help="states run through the scipy reference")
    parser.add_argument("--sim-rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED)
    parser.add_argument("--json", action="store_true", help="write benchmarks/results/bench_wong_reece.json")
    args = parser.parse_args(argv)

    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    wheel = tm.WheelParameter(diameter=0.818, width=0.23)
    wr = WongReeceResistance(tm.WheelSoilContact(soil, wheel))
    rng = np.random.default_rng(args.seed)
    loads = rng.uniform(50.0, 1000.0, args.n)
    slips = rng.uniform(-1.0, 1.0, args.n)
    driving = rng.uniform(0.0, 1.0, args.n)
    braked = rng.uniform(-1.0, 0.0, args.n)

    wr.evaluate(loads[:100], slip=slips[:100])        # warm-up
    vector_mixed = cpu(lambda: wr.evaluate(loads, slip=slips), args.rounds) / args.n
    vector_driving = cpu(lambda: wr.evaluate(loads, slip=driving), args.rounds) / args.n
    vector_braked = cpu(lambda: wr.evaluate(loads, slip=braked), args.rounds) / args.n

    f = wr.evaluate(loads, slip=slips)
    sample = np.linspace(0, args.n - 1, args.reference).astype(int)
    start = time.process_time()
    worst = 0.0
    for i in sample:
        ref = reference_forces(wr, float(loads[i]), float(slips[i]))
        for name in FIELDS:
            worst = max(worst, abs(getattr(f, name)[i] - ref[name]) / abs(ref[name]))
    reference = (time.process_time() - start) / sample.size

    soil_row = np.array([soil.k_c, soil.k_phi, soil.n, soil.cohesion, soil.friction_angle, soil.shear_modulus])
    wheel_row = np.array([wheel.diameter, wheel.width])
    options = np.array([wr.a0, wr.a1])
    out = np.zeros((args.n, 4))
    _compiled(loads[:10], slips[:10], soil_row, wheel_row, options, out)      # compile
    compiled = cpu(lambda: _compiled(loads, slips, soil_row, wheel_row, options, out), args.rounds) / args.n
    compiled_error = max(float(np.max(np.abs(out[:, j] - getattr(f, name)) / np.abs(getattr(f, name))))
                         for j, name in enumerate(FIELDS))

    # the simulator: the default scenario with each model, interleaved
    sims = {"white-paper": [], "wong-reece": []}
    steps = {}
    for m in sims:            # compile and cache outside the timing
        steps[m] = tm.run_scenario("apollo15-traverse", [f'model.wheel="{m}"'], plots=False)["result"]
    for r in range(args.sim_rounds):
        for m in (sims if r % 2 == 0 else reversed(list(sims))):
            start = time.process_time()
            run = tm.run_scenario("apollo15-traverse", [f'model.wheel="{m}"'], plots=False)
            sims[m].append((time.process_time() - start, run["summary"]["duration"]))
    sim = {m: {"cpu_s": statistics.median(t for t, _ in v), "simulated_s": v[0][1]} for m, v in sims.items()}
    for m in sim:
        sim[m]["real_time_per_cpu_s"] = sim[m]["simulated_s"] / sim[m]["cpu_s"]

    record = {
        "machine": machine(), "seed": args.seed, "states": args.n, "rounds": args.rounds,
        "vectorised_us_per_state": vector_mixed * 1e6,
        "vectorised_driving_us_per_state": vector_driving * 1e6,
        "vectorised_braked_us_per_state": vector_braked * 1e6,
        "compiled_us_per_state": compiled * 1e6,
        "reference_ms_per_state": reference * 1e3,
        "speedup_over_reference": reference / vector_mixed,
        "largest_difference_from_reference": worst,
        "largest_difference_compiled_vs_vectorised": compiled_error,
        "simulator": sim,
        "simulator_cpu_ratio": sim["wong-reece"]["cpu_s"] / sim["white-paper"]["cpu_s"],
        "target_us": TARGET_US,
    }
    print(f"vectorised, slips in [-1, 1]: {vector_mixed * 1e6:.1f} us per state (CPU, median of {args.rounds}); "
          f"slips in [0, 1]: {vector_driving * 1e6:.1f} us; in [-1, 0): {vector_braked * 1e6:.1f} us; "
          f"target <= {TARGET_US:g} us")
    print(f"adaptive reference (scipy): {reference * 1e3:.1f} ms per state: the vectorised model is "
          f"{reference / vector_mixed:.0f}x faster; largest relative difference {worst:.1e}")
    print(f"compiled transcription: {compiled * 1e6:.2f} us per state; largest difference from the vectorised "
          f"model {compiled_error:.1e}")
    for m, v in sim.items():
        print(f"simulator, default scenario, {m}: {v['cpu_s']:.2f} s CPU for {v['simulated_s']:.0f} s simulated "
              f"({v['real_time_per_cpu_s']:.0f}x real time per CPU-second)")
    print(f"Wong-Reece / white paper CPU time in the simulator: {record['simulator_cpu_ratio']:.1f}")
    if args.json:
        path = Path(__file__).resolve().parent / "results" / "bench_wong_reece.json"
        path.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {path}")
    return 0 if vector_mixed * 1e6 <= TARGET_US else 1


if __name__ == "__main__":
    raise SystemExit(main())
