"""The drive and its controller: the torque-speed line, the speed profile's stops, PI control and brakes.

Floats transcriptions of :mod:`terramech.sim.control` (``available_torque``,
``available_torque_slope``, ``Controller``, ``SpeedProfile``), as the numpy step uses them.
"""

from __future__ import annotations

from . import layout as L
from ._cache import inlined, jit
from .terrain import index_right

__all__ = ["drive_line", "drive_line_slope", "target_speed", "control"]


@jit
def drive_line(stall, omega, top, power):
    """The most torque the drive gives at the wheel (control.available_torque): its line, power-capped."""
    f = 1.0 - omega / top
    f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
    line = stall * f
    if omega > 0.0 and line * omega > power:   # never true for power = inf: no inf x 0, no division by 0
        return power / omega
    return line


@jit
def drive_line_slope(stall, omega, top, power):
    """d(drive_line)/d(omega) of the active branch (control.available_torque_slope)."""
    f = 1.0 - omega / top
    f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
    if omega > 0.0 and stall * f * omega > power:
        return -power / (omega * omega)
    return -stall / top if (omega > 0.0 and omega < top) else 0.0


@inlined
def target_speed(x, v, dt, hold_speed, stop_index, timer, stop_position, stop_duration, profile_distance,
                 profile_speed, profile_count):
    """The profile's speed at x, or 0 at a stop: (target, stop_index, timer) after this step.

    A stop holds the rover once it is slower than ``hold_speed`` there; its timer runs
    only while held, and when it reaches the stop's duration the next stop is the one
    ahead.
    """
    stopping = x >= stop_position[stop_index]
    if stopping and abs(v) < hold_speed:
        timer = timer + dt
    if stopping and timer >= stop_duration[stop_index]:
        stopping = False
        stop_index += 1
        timer = 0.0
    if stopping:
        return 0.0, stop_index, timer
    return profile_speed[index_right(profile_distance, profile_count, x)], stop_index, timer


@inlined
def control(b, x, v, dt, rp, wp, pdist, pspeed, spos, sdur, ss, omega, ch):
    """Stops, PI control with anti-windup and brakes of rover b: each wheel's demand and brake into ``ch``.

    Returns (target speed, the integral's rate, stop index, stop timer).  The integral
    stops while a drive is at its line or the brakes at their limit in the direction the
    error pushes (anti-windup); at rest with a zero target the brakes hold (parking).
    """
    hold_speed = rp[b, L.HOLD]
    target, stop_index, timer = target_speed(x, v, dt, hold_speed, int(ss[b, L.STOP_INDEX]), ss[b, L.STOP_TIMER],
                                             spos[b], sdur[b], pdist[b], pspeed[b], int(rp[b, L.NPROFILE]))
    error = target - v
    u = rp[b, L.KP] * error + rp[b, L.KI] * ss[b, L.INTEGRAL]
    parking = target <= 0.0 and abs(v) < hold_speed
    high = error > 0.0
    low = error < 0.0
    for w in range(ch.shape[0]):
        if wp[b, w, L.W_COUNT] == 0.0:
            continue
        stall = wp[b, w, L.W_STALL]
        brake_max = wp[b, w, L.W_BRAKE]
        demand = 0.0 if u < 0.0 else (stall if u > stall else u)
        brake = 0.0 if -u < 0.0 else (brake_max if -u > brake_max else -u)
        if parking:
            brake = brake_max
            demand = 0.0
        available = drive_line(stall, omega[b, w], wp[b, w, L.W_TOP], wp[b, w, L.W_POWER])
        if stall > 0.0 and not u >= available:
            high = False
        if not -u >= brake_max:
            low = False
        ch[w, L.C_DEMAND] = demand
        ch[w, L.C_BRAKE] = brake
    integral_rate = 0.0 if (high or low) else error
    return target, integral_rate, stop_index, timer
