"""Throughput of ``WheelResistance.evaluate`` against a plain numpy transliteration of the paper.

Run ``python benchmarks/bench_wheel.py`` (``--help`` for options, ``--json`` for a
machine-readable record).  The script

1. builds the ``lunar-white-paper`` soil and an Apollo LRV wheel (0.818 m x 0.23 m,
   c_f 0.05 released / 0.2 braked, smooth), and draws ``--n`` random loads
   (uniform 0..600 N) and slips (uniform -1..1) from a recorded seed;
2. evaluates every output of ``WheelResistance.evaluate`` and of the naive baseline
   (``benchmarks/naive.py``) and asserts that they agree on every output
   (rtol 1e-9), so that both sides compute the same thing;
3. times the two in interleaved rounds (alternating which goes first), and reports
   the median evaluations per second of each and the median of the per-round ratios,
   plus the median time of one scalar ``evaluate(283.5, slip=0.2)`` call and of the
   naive one on Python floats.

The machine this runs on is shared and noisy: only medians and ratios are reported.
Goals: vectorised at least 2x the naive baseline, never slower; a scalar
call under 15 microseconds.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from naive import NaiveWheel  # noqa: E402

import terramech  # noqa: E402
from terramech import SoilParameter, WheelParameter, WheelResistance, WheelSoilContact  # noqa: E402
from terramech.resistance import FORCE_FIELDS  # noqa: E402

DEFAULT_SEED = 20240917
# Both sides are double precision.  The largest honest difference is in the slip bracket of
# eq. (23) at tiny x = |s| l / K: the library sums its Taylor series below x = 1e-2, the naive
# closed form 1 + expm1(-x)/x loses ~2e-16 / x there (8e-12 at the smallest x of 10^6 draws).
RTOL = 1e-9
# Floor for values that are exactly 0 on one side (a 0/0 limit) and round-off on the other. [N, m, -]
ATOL = 1e-12
TARGET_RATIO = 2.0
TARGET_SCALAR_US = 15.0


def machine() -> dict:
    """CPU model (lscpu), core count and library versions."""
    model = platform.processor() or platform.machine()
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=5, check=True).stdout
        for line in out.splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except (OSError, subprocess.SubprocessError):
        pass
    return {
        "cpu": model,
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "terramech": terramech.__version__,
        "platform": platform.platform(),
    }


def build():
    soil = SoilParameter.from_preset("lunar-white-paper")
    wheel = WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)
    model = WheelResistance(WheelSoilContact(soil, wheel))
    naive = NaiveWheel(n=soil.n, k_c=soil.k_c, k_phi=soil.k_phi, c=soil.cohesion, phi=soil.friction_angle,
                       gamma=soil.unit_weight, K=soil.shear_modulus, D=wheel.diameter, b=wheel.width,
                       c_f=wheel.rolling_coefficient, c_f_braked=wheel.braked_rolling_coefficient,
                       N=wheel.grouser_count, h_g=wheel.grouser_height)
    return soil, wheel, model, naive


def check_agreement(model, naive, load, slip) -> dict:
    """Assert every output agrees (rtol 1e-9); return the largest relative difference of each.

    The drawbar pull is a difference, H - (R_c + R_b + R_r), that passes through zero;
    it is compared relative to the size of its two terms, the only scale its rounding
    error has.
    """
    ours = model.evaluate(load, slip).as_dict()
    theirs = naive.evaluate(load, slip)
    assert set(theirs) == set(FORCE_FIELDS), sorted(set(theirs) ^ set(FORCE_FIELDS))
    worst = {}
    for name in FORCE_FIELDS:
        a = np.asarray(ours[name], dtype=float)
        b = np.broadcast_to(np.asarray(theirs[name], dtype=float), a.shape)
        if name == "drawbar_pull":
            scale = np.abs(np.asarray(theirs["tractive_force"])) + np.abs(np.asarray(theirs["total_resistance"]))
        else:
            scale = np.abs(b)
        scale = np.broadcast_to(scale, a.shape)
        diff = np.abs(a - b)
        bad = diff > ATOL + RTOL * scale
        assert not bad.any(), (
            f"output {name!r} disagrees at {int(bad.sum())} of {bad.size} points, e.g. "
            f"terramech {a[bad].flat[0]!r} vs naive {b[bad].flat[0]!r}")
        nonzero = scale > 0
        worst[name] = float((diff[nonzero] / scale[nonzero]).max(initial=0.0))
    return worst


def profile(model, load, slip, rounds) -> list[tuple[str, float]]:
    """Median time [s] of each formula call that ``WheelResistance.evaluate`` makes, on the same inputs."""
    from terramech import formulas as f
    from terramech.errors import check_finite, check_range

    soil, wheel = model.soil, model.wheel
    D, b, c, phi, K = wheel.diameter, wheel.width, soil.cohesion, soil.friction_angle, soil.shear_modulus
    z = f.sinkage(load, D, b, soil.k_c, soil.k_phi, soil.n)
    alpha = f.angle_of_attack(z, D)
    length = 0.5 * D * alpha
    area = f.contact_area(length, b)
    l0 = f.rupture_length(z, phi)
    ideal = f.ideal_tractive_force(area, load, c, phi)
    safe = f.safe_load(area, z, b, c, soil.unit_weight, soil.N_c, soil.N_q, soil.N_gamma)
    steps = [
        ("input checks (check_finite, check_range)",
         lambda: (check_range("o", "slip", check_finite("o", "slip", slip, ""), "", low=-1.0, high=1.0),
                  check_finite("o", "normal_load", load, "N"))),
        ("sinkage, eq. 8", lambda: f.sinkage(load, D, b, soil.k_c, soil.k_phi, soil.n)),
        ("angle_of_attack, eq. 18", lambda: f.angle_of_attack(z, D)),
        ("contact_length = (D/2) alpha, eq. 24", lambda: 0.5 * D * alpha),
        ("contact_area, A = b l", lambda: f.contact_area(length, b)),
        ("safe_load, eq. 11", lambda: f.safe_load(area, z, b, c, soil.unit_weight, soil.N_c, soil.N_q, soil.N_gamma)),
        ("rupture_length, eq. 19", lambda: f.rupture_length(z, phi)),
        ("grousers_in_contact, eq. 27", lambda: f.grousers_in_contact(wheel.grouser_count, length, D)),
        ("overloaded, embedded flags", lambda: (load > safe, z >= 0.5 * D)),
        ("compression_resistance, eq. 7", lambda: f.compression_resistance(z, b, soil.k_c, soil.k_phi, soil.n)),
        ("bulldozing_resistance, eq. 17", lambda: f.bulldozing_resistance(
            z, alpha, l0, b, c, phi, soil.unit_weight, soil.K_c, soil.K_gamma)),
        ("rolling_resistance, eq. 15", lambda: f.rolling_resistance(load, wheel.rolling_coefficient)),
        ("ideal_tractive_force, eq. 25", lambda: f.ideal_tractive_force(area, load, c, phi)),
        ("tractive_force = ideal x shear_displacement_factor(s)",
         lambda: ideal * f.shear_displacement_factor(slip, length, K)),
        ("max_tractive_force = ideal x shear_displacement_factor(1)",
         lambda: ideal * f.shear_displacement_factor(1.0, length, K)),
        ("sums (total_resistance, drawbar_pull)", lambda: ideal - (z + l0 + area)),
        ("WheelResistance.evaluate, all of it", lambda: model.evaluate(load, slip)),
    ]
    times = {name: [] for name, _ in steps}
    for _ in range(rounds):
        for name, fn in steps:
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return [(name, statistics.median(ts)) for name, ts in times.items()]


def time_vector(model, naive, load, slip, rounds):
    """Interleaved rounds; returns per-round seconds of each side."""
    ours, theirs = [], []
    for i in range(rounds):
        order = [("ours", model.evaluate), ("naive", naive.evaluate)]
        if i % 2:
            order.reverse()
        for label, fn in order:
            gc.collect()
            t0 = time.perf_counter()
            fn(load, slip)
            dt = time.perf_counter() - t0
            (ours if label == "ours" else theirs).append(dt)
    return ours, theirs


def time_scalar(model, naive, calls, rounds):
    """Median per-call time [s] of each side's scalar evaluate, interleaved rounds of ``calls``."""
    ours_fn = lambda: model.evaluate(283.5, slip=0.2)  # noqa: E731
    naive_fn = lambda: naive.evaluate(283.5, 0.2)  # noqa: E731
    naive_calls = max(calls // 10, 1)  # the naive scalar path is numpy on floats: ~10x slower
    ours, theirs = [], []
    for i in range(rounds):
        order = [(ours, ours_fn, calls), (theirs, naive_fn, naive_calls)]
        if i % 2:
            order.reverse()
        for store, fn, number in order:
            store.append(timeit.timeit(fn, number=number) / number)
    return ours, theirs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=10**6, help="number of random (load, slip) pairs [default 10^6]")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"numpy default_rng seed [{DEFAULT_SEED}]")
    parser.add_argument("--rounds", type=int, default=15, help="interleaved rounds of each side [15]")
    parser.add_argument("--scalar-calls", type=int, default=20000, help="scalar calls per round [20000]")
    parser.add_argument("--profile", action="store_true",
                        help="also time each formula call of WheelResistance.evaluate (median of rounds)")
    parser.add_argument("--strict", action="store_true", help="exit with status 1 when a target is not met")
    parser.add_argument("--json", nargs="?", const="-", metavar="PATH",
                        help="also write the results as JSON to PATH (or stdout with no PATH)")
    args = parser.parse_args(argv)

    soil, wheel, model, naive = build()
    rng = np.random.default_rng(args.seed)
    load = rng.uniform(0.0, 600.0, args.n)
    slip = rng.uniform(-1.0, 1.0, args.n)

    worst_each = check_agreement(model, naive, load, slip)
    worst_scalar_each = check_agreement(model, naive, 283.5, 0.2)
    worst, worst_scalar = max(worst_each.values()), max(worst_scalar_each.values())

    ours, theirs = time_vector(model, naive, load, slip, args.rounds)
    ratios = [t / o for o, t in zip(ours, theirs)]
    s_ours, s_theirs = time_scalar(model, naive, args.scalar_calls, args.rounds)
    s_ratios = [t / o for o, t in zip(s_ours, s_theirs)]

    result = {
        "machine": machine(),
        "config": {"n": args.n, "seed": args.seed, "rounds": args.rounds, "scalar_calls": args.scalar_calls,
                   "soil": soil.name, "wheel": wheel.as_dict(), "load_N": [0.0, 600.0], "slip": [-1.0, 1.0]},
        "agreement": {"rtol": RTOL, "atol": ATOL, "max_rel_diff_vector": worst_each,
                      "max_rel_diff_scalar": worst_scalar_each},
        "vector": {
            "terramech_evals_per_s_median": args.n / statistics.median(ours),
            "naive_evals_per_s_median": args.n / statistics.median(theirs),
            "ratio_median": statistics.median(ratios),
            "ratio_min": min(ratios),
            "ratio_max": max(ratios),
        },
        "scalar": {
            "terramech_us_median": 1e6 * statistics.median(s_ours),
            "naive_us_median": 1e6 * statistics.median(s_theirs),
            "ratio_median": statistics.median(s_ratios),
        },
    }
    v, s, m = result["vector"], result["scalar"], result["machine"]
    v["meets_target"] = v["ratio_median"] >= TARGET_RATIO and v["ratio_min"] >= 1.0
    s["meets_target"] = s["terramech_us_median"] < TARGET_SCALAR_US

    print(f"machine: {m['cpu']}, {m['cpus']} CPUs; Python {m['python']}, numpy {m['numpy']}, "
          f"terramech {m['terramech']}")
    print(f"inputs: n = {args.n:,} (load U(0, 600) N, slip U(-1, 1)), seed = {args.seed}, "
          f"{args.rounds} interleaved rounds")
    print(f"agreement: all {len(FORCE_FIELDS)} outputs within rtol {RTOL:g} "
          f"(largest relative difference {worst:.1e} in {max(worst_each, key=worst_each.get)}; "
          f"scalar {worst_scalar:.1e})")
    print()
    rows = [
        ("vectorised", "evaluations/s (median)", f"{v['terramech_evals_per_s_median']:.3g}",
         f"{v['naive_evals_per_s_median']:.3g}",
         f"{v['ratio_median']:.2f}x (min {v['ratio_min']:.2f}, max {v['ratio_max']:.2f})"),
        ("scalar", "us per call (median)", f"{s['terramech_us_median']:.2f}", f"{s['naive_us_median']:.2f}",
         f"{s['ratio_median']:.1f}x"),
    ]
    header = ("path", "measure", "terramech", "naive", "speed-up (median of rounds)")
    widths = [max(len(r[i]) for r in (*rows, header)) for i in range(len(header))]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths)))
    print("  ".join("-" * w for w in widths))
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)))
    print()
    print(f"targets: vectorised >= {TARGET_RATIO:g}x and never slower: {'met' if v['meets_target'] else 'NOT met'}; "
          f"scalar < {TARGET_SCALAR_US:g} us: {'met' if s['meets_target'] else 'NOT met'}")

    if args.profile:
        steps = profile(model, load, slip, args.rounds)
        whole = steps[-1][1]
        result["profile_ms"] = {name: 1e3 * seconds for name, seconds in steps}
        print()
        print(f"profile (median of {args.rounds} rounds, n = {args.n:,}):")
        width = max(len(name) for name, _ in steps)
        for name, seconds in steps:
            print(f"  {name.ljust(width)}  {1e3 * seconds:7.2f} ms  {100 * seconds / whole:5.1f} %")

    if args.json:
        text = json.dumps(result, indent=2, default=float)
        if args.json == "-":
            print(text)
        else:
            Path(args.json).write_text(text + "\n", encoding="utf-8")
    if args.strict and not (v["meets_target"] and s["meets_target"]):
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
