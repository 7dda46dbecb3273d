"""The names of a run's recorded channels (with their units) and of its energy terms.

Shared by the kernel's packing and summaries (:mod:`terramech.sim.batch`) and by the
simulation loop (:mod:`terramech.sim.simulation`), which both need them; neither imports
the other's module for them.
"""

from __future__ import annotations

__all__ = ["WHEEL_CHANNELS", "ROVER_CHANNELS", "ENERGY_TERMS"]

# per-wheel channels recorded in the timeseries, with their units
WHEEL_CHANNELS = {
    "normal_load": "N", "sinkage": "m", "slip": "-", "tractive_force": "N", "resistance": "N",
    "motor_torque": "N m", "brake_torque": "N m", "angular_speed": "rad/s", "regime": "-",
}
ROVER_CHANNELS = {
    "time": "s", "position": "m", "elevation": "m", "speed": "m/s", "target_speed": "m/s", "slope": "rad",
    "energy": "J",
}
ENERGY_TERMS = ("slip", "compaction", "bulldozing", "rolling", "brake")
