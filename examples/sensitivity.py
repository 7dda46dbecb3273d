"""Sensitivity of the default scenario to the rover values that are estimates, not public facts.

Runs the apollo15-traverse scenario as one batch (``terramech.run_batch``): the nominal
rover, each estimated value at half and at one and a half times its nominal value (an
efficiency at most 1), and the soil's friction angle at the ends of the paper's range
of 30 to 40 degrees; prints energy per distance, duration and mean slip relative to the
nominal run.  Every run of a batch gets exactly the result it would get alone, whatever
differs between them (rover, soil, terrain, speed profile).

    python examples/sensitivity.py
"""

from __future__ import annotations

import terramech as tm

NOMINAL = {
    "rover.com_height": ("0.55", "m"),
    "rover.wheel.inertia": ("0.6", "kg m^2"),
    "rover.drive.motor_torque": ("1.9", "N m"),
    "rover.drive.efficiency": ("0.75", ""),
    "rover.wheel.rolling_coefficient": ("0.05", ""),
}


def cases():
    yield "nominal", []
    for key, (value, unit) in NOMINAL.items():
        for factor in (0.5, 1.5):
            scaled = float(value) * factor
            if key.endswith("efficiency"):
                scaled = min(scaled, 1.0)   # an efficiency cannot pass 1
            text = f'"{scaled:g} {unit}"' if unit else f"{scaled:g}"
            yield f"{key} = {text.strip(chr(34))}", [f"{key}={text}"]
    for phi in (30, 40):
        yield f"soil friction_angle = {phi} deg", [
            f'terrain.soil=[{{start="0 m", preset="lunar-white-paper", friction_angle="{phi} deg"}}]']


def main():
    labels, runs = [], []
    for label, overrides in cases():
        labels.append(label)
        runs.append(("apollo15-traverse", overrides))
    summaries = [run["summary"] for run in tm.run_batch(runs)]
    base = summaries[0]
    print(f"{'case':42s} {'termination':12s} {'E/d [J/m]':>10s} {'dE/d':>8s} {'duration [s]':>13s} "
          f"{'d dur':>8s} {'mean slip':>9s}")
    for label, s in zip(labels, summaries):
        de = s["energy_per_distance"] / base["energy_per_distance"] - 1.0
        dd = s["duration"] / base["duration"] - 1.0
        print(f"{label:42s} {s['termination']:12s} {s['energy_per_distance']:10.1f} {100 * de:+7.1f}% "
              f"{s['duration']:13.1f} {100 * dd:+7.1f}% {s['mean_slip']:9.3f}")


if __name__ == "__main__":
    main()
