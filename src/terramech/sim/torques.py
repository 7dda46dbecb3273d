"""The torque balance of each wheel and the white paper's four regimes (section IV).

White paper section IV: with the motor torque, the traction torque (radius x maximum
tractive force), the net torque from motor and gravity, and the resistance torque
(radius x total resistance):

* ``roll``  – T_motor < T_traction and T_net > T_resistance: rotates and propels;
* ``stall`` – T_motor < T_traction and T_net < T_resistance: does not propel, rover at rest;
* ``slip``  – T_motor > T_traction and T_net > T_resistance: slips but propels;
* ``spin``  – T_motor > T_traction and T_net < T_resistance: spins, rover at rest (stuck).

"Roll" means thrust within the soil's capacity, with small bounded slip, not s = 0
(ERRATA #7).  T_traction uses ``max_tractive_force`` (H at s = 1, ERRATA #6).

In the first inequality T_motor is the torque the controller asks of the motor:
a motor on its torque-speed line delivers, in a steady spin, exactly the torque
the soil takes (T_motor = T_traction, undecidable), while the demand says whether
the drive is trying to overpower the soil.  In T_net the motor torque is the one
applied.

The second inequality decides whether the wheels propel the rover.  The wheels
share one rigid chassis, so it is taken over the rover (sum of T_net against sum
of T_resistance over its wheels): one wheel cannot propel a rover that the others
hold at rest.  It decides a rover at rest; a rover in steady motion has
T_net = T_resistance exactly (that is what steady means), so there the strict
inequality cannot decide and the motion itself, the outcome the inequality
predicts, does: the wheels of a rover moving faster than ``moving_speed`` propel it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["REGIMES", "TorqueBalance", "classify"]

REGIMES = ("roll", "stall", "slip", "spin")
ROLL, STALL, SLIP, SPIN = range(4)


def classify(motor, traction, net, resistance, moving=False):
    """Regime code (index into REGIMES) from the paper's two inequalities.

    ``moving`` (broadcastable bool) marks wheels of rovers in motion, which propel
    by definition (see the module docstring).
    """
    over_traction = motor > traction
    propels = (net > resistance) | moving
    return np.where(over_traction, np.where(propels, SLIP, SPIN), np.where(propels, ROLL, STALL)).astype(np.int8)


@dataclass
class TorqueBalance:
    """The torques on every wheel at one step (arrays shaped (B, W)). [N m]"""

    motor: np.ndarray
    """Motor torque applied at the wheel."""
    demand: np.ndarray
    """Torque the controller asks of the motor: T_motor of the first inequality."""
    traction: np.ndarray
    """radius x max_tractive_force, T_traction."""
    gravity: np.ndarray
    """radius x the wheel's load share of m g sin(slope), positive downhill-resisting."""
    resistance: np.ndarray
    """radius x total_resistance, T_resistance."""
    brake: np.ndarray
    """Brake torque applied."""

    @classmethod
    def collect(cls, radius, motor, demand, max_tractive_force, total_resistance, normal_load, weight, slope,
                brake):
        total_load = normal_load.sum(axis=1, keepdims=True)
        share = np.where(total_load > 0.0, normal_load / np.where(total_load > 0.0, total_load, 1.0), 0.0)
        gravity = radius * share * (weight * np.sin(slope))[:, None]
        return cls(motor=motor, demand=demand, traction=radius * max_tractive_force, gravity=gravity,
                   resistance=radius * total_resistance, brake=brake)

    @property
    def net(self) -> np.ndarray:
        """T_net = T_motor - T_gravity - T_brake: motor and gravitational effect, less the brake.

        The paper's list of torques has no brake; a brake holding a wheel counts against
        the net torque (it is what keeps a rover on a slope at rest).
        """
        return self.motor - self.gravity - self.brake

    def regime(self, moving=False) -> np.ndarray:
        """Regime code per wheel (index into REGIMES); ``moving`` (B,) marks rovers in motion."""
        net = self.net.sum(axis=-1, keepdims=True)
        resistance = self.resistance.sum(axis=-1, keepdims=True)
        return classify(self.demand, self.traction, net, resistance, np.asarray(moving)[..., None])
