"""A single-wheel test rig: an Apollo LRV wheel on the white paper's lunar soil at three loads.

Sweeps the slip from -1 to 1 at each load and prints, per load, the self-propelled slip
(drawbar pull 0), the peak tractive efficiency and its slip, and the drawbar-pull
coefficient at 20 % slip.  Run ``python examples/rig.py [PLOT.png]``; with a file name it
also draws the three-panel rig plot (needs matplotlib).
"""

import sys

import numpy as np

import terramech as tm

wheel = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)
loads = [150.0, 283.5, 450.0]  # N; 283.5 N is a 700 kg LRV on the Moon, per wheel
result = tm.rig(wheel, "lunar-white-paper", loads, points=201)

at_20 = int(np.argmin(np.abs(result.slip - 0.2)))
print(f"{'load [N]':>9} {'sinkage [m]':>12} {'self-propelled s':>17} {'peak eta':>9} {'at s':>7} {'DP/W at s=0.2':>14}")
for i, load in enumerate(result.normal_load):
    print(f"{load:>9.1f} {result.sinkage[i, 0]:>12.5f} {result.self_propelled_slip[i]:>17.4f} "
          f"{result.peak_efficiency[i]:>9.4f} {result.peak_efficiency_slip[i]:>7.4f} "
          f"{result.drawbar_pull_coefficient[i, at_20]:>14.4f}")

table = result.to_pandas()  # one row per (load, slip)
print(f"{len(table)} rows, columns: {', '.join(table.columns)}")
if len(sys.argv) > 1:
    print(f"plot: {result.plot(sys.argv[1])}")
