"""Trade study: how wheel diameter changes the default traverse's energy, slip and sinkage.

Runs the apollo15-traverse scenario at four wheel diameters from 0.6 m to 1.2 m
(``terramech.sweep``, the Python side of ``terramech sweep``), prints the table and
writes runs.csv, summary.json and line plots to the results directory.

    python examples/sweep.py [OUT]
"""

from __future__ import annotations

import sys

import terramech as tm


def main(out="terramech-out/sweep-diameter"):
    table = tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.6 m:1.2 m:4"], out=out)
    frame = table.to_pandas()
    columns = ["rover.wheel.diameter [m]", "termination", "energy_per_distance [J/m]", "mean_slip [-]",
               "max_sinkage [m]"]
    print(frame[columns].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    best = frame.loc[frame["energy_per_distance [J/m]"].idxmin()]
    print(f"least energy per distance: {best['energy_per_distance [J/m]']:.4g} J/m "
          f"at D = {best['rover.wheel.diameter [m]']:.3g} m; results in {table.out}")
    return table


if __name__ == "__main__":
    main(*sys.argv[1:2])
