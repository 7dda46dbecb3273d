"""Static tip-over of a rover on a slope, and where a gradeability answer stops meaning anything.

A rover on a slope theta pitches over backwards about its rearmost axle once the moment of
its weight's downhill component about that axle (m g sin(theta) h) beats that of the
component normal to the slope (m g cos(theta) x_r): tan(theta_tip) = x_r / h, with x_r the
distance of the centre of mass ahead of the rearmost axle and h its height.  The front
axle's load is then zero in :func:`terramech.sim.normal_loads`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["tip_over_slope", "answer_limits"]


def tip_over_slope(axle_offset, com_height: float) -> float:
    """The static slope where a rover pitches over backwards about its rearmost axle. [rad]

    tan(theta_tip) = x_r / h: x_r the distance of the centre of mass ahead of the rearmost axle
    (``-min(axle_offset)``), h the height of the centre of mass.
    """
    behind = -float(np.min(axle_offset))
    return math.atan2(max(behind, 0.0), float(com_height))


def answer_limits(result, steepest: float) -> list[str]:
    """Where a gradeability answer means little: a wheel whose resistance exceeds its load, or no slope at all.

    ``result`` is a :class:`terramech.gradeability.GradeabilityResult`; ``steepest`` the search's end. [rad]
    """
    heavy = [w for w in result.wheels if w["normal_load"] > 0.0 and w["motion_resistance"] > w["normal_load"]]
    if heavy:
        w = heavy[0]
        return [f"the motion resistance of {w['name']} ({w['motion_resistance']:.3g} N) exceeds its normal load "
                f"({w['normal_load']:.3g} N): at a load this small (mass {result.mass:.3g} kg, gravity "
                f"{result.gravity:.3g} m/s^2) the model's resistance terms are outside the soils they describe, "
                "and the slope means little"]
    if result.max_slope <= -steepest + 1e-12:
        return ["the rover moves on no slope the search reaches (down to -89 deg): its wheels' resistance beats "
                "their thrust even with gravity's help"]
    return []
