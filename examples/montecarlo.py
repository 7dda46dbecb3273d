"""Monte Carlo: how likely is the LRV-class rover to get stuck on a slope of uncertain grade and soil?

Runs the slope-climb scenario 400 times with the slope's grade uniform between 10 and
16 degrees and the soil's friction angle uniform over the white paper's range of 30 to
40 degrees (``terramech.montecarlo``, the Python side of ``terramech montecarlo``);
prints the probability of getting stuck with its 95 % interval, the energy per distance
percentiles and which input matters most, and writes runs.csv, summary.json,
config.toml and the plots to the results directory.

    python examples/montecarlo.py [OUT]
"""

from __future__ import annotations

import sys

import terramech as tm

VARY = ["terrain.segments.1.slope=uniform(10 deg, 16 deg)",
        "terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)"]


def main(out="terramech-out/montecarlo-slope", samples=400):
    table = tm.montecarlo("slope-climb", VARY, samples=samples, seed=1, design="lhs", metric="stuck", out=out)
    s = table.summary
    low, high = s["p_stuck_interval"]
    e = s["energy_per_distance_percentiles"]
    print(f"runs: {s['runs']} (Latin hypercube, seed {s['seed']})")
    print(f"p(stuck): {s['p_stuck']:.3f} (95 % Wilson interval {low:.3f} to {high:.3f})")
    print(f"energy per distance: p5 {e['5']:.0f}, p50 {e['50']:.0f}, p95 {e['95']:.0f} J/m")
    for key, rho in s["sensitivity"].items():
        print(f"rank correlation with getting stuck: {key} {rho:+.2f}")
    print(f"matters most: {s['most_influential']}; results in {table.out}")
    return table


if __name__ == "__main__":
    main(*sys.argv[1:2])
