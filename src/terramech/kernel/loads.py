"""Axle loads: the rigid chassis on springs, with lift-off (``vehicle.normal_loads`` on floats)."""

from __future__ import annotations

import math

from ._cache import inlined

__all__ = ["axle_loads"]


@inlined
def axle_loads(fz, moment, axle_offset, axle_stiffness, n_axles, active, loads):
    """Axle loads of the rigid chassis on springs with lift-off (vehicle.normal_loads), into ``loads``.

    ``fz`` is the weight normal to the ground, ``moment`` the sum of x_i N_i the load
    transfer asks for; ``active`` is scratch.  The axles' heave and pitch solve the
    springs' balance; the most negative loaded axle lifts off and the rest solve again,
    until no load is negative.
    """
    for a in range(n_axles):
        active[a] = True
    for _ in range(n_axles):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for a in range(n_axles):
            ka = axle_stiffness[a] if active[a] else 0.0
            s0 += ka
            s1 += ka * axle_offset[a]
            s2 += ka * axle_offset[a] * axle_offset[a]
        det = s0 * s2 - s1 * s1
        if det <= 1e-12 * s0 * s2:
            heave = fz / max(s0, 1e-300)
            pitch = 0.0
        else:
            heave = (fz * s2 - moment * s1) / det
            pitch = (moment * s0 - fz * s1) / det
        worst = -1
        worst_load = math.inf
        for a in range(n_axles):
            ka = axle_stiffness[a] if active[a] else 0.0
            loads[a] = ka * (heave + pitch * axle_offset[a])
            if active[a] and loads[a] < 0.0 and loads[a] < worst_load:
                worst_load = loads[a]
                worst = a
        if worst < 0:
            break
        active[worst] = False
    for a in range(n_axles):
        if loads[a] < 0.0:
            loads[a] = 0.0
