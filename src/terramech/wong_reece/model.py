"""``WongReeceResistance`` and ``WongReeceForces``: the Wong–Reece model's classes (see :mod:`terramech.wong_reece`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..contact import FieldRecord, WheelSoilContact, check_normal_load
from ..errors import ParameterError, check_finite, check_flag, check_range
from ..formulas._xp import check_shapes
from ..resistance import checked_slip
from .numerics import _SKID_FLOOR, _Constants, _entry_angle, _integrals, _nodes, _pick

#: Wong & Reece's coefficients of the maximum-stress angle, theta_m = (a0 + a1 s) theta_1, measured on
#: their compact sand (Wong & Reece 1967, part I; their loose sand gave 0.18 and 0.32).
DEFAULT_A0 = 0.43
DEFAULT_A1 = 0.32
#: lambda of the equivalent shearing radius r_s = r + lambda h_g of a grousered wheel.
DEFAULT_GROUSER_FACTOR = 1.0
#: Gauss–Legendre nodes per panel (two panels: behind and in front of theta_m).
QUADRATURE_NODES = 16

_OWNER = "WongReeceResistance"
_BLOCK = 1024                       # states solved together (see WongReeceResistance._evaluate)


def lyasko_multiplier(slip):
    """Lyasko's slip-sinkage multiplier (1 + s) / (1 - 0.5 s): total over static sinkage. [-]

    Lyasko (2010), "Slip sinkage effect in soil–vehicle mechanics", J. Terramechanics
    47(1).  1 at s = 0, 4 at s = 1.  The law is for driven wheels: a braked wheel
    (s < 0) keeps its static sinkage, multiplier 1.
    """
    a = np.maximum(slip, 0.0)
    return (1.0 + a) / (1.0 - 0.5 * a)


@dataclass(slots=True)
class WongReeceForces(FieldRecord):
    """Forces on one wheel by the Wong–Reece model (floats, or arrays of one broadcast shape).

    ``tractive_force`` and ``drawbar_pull`` are positive forward, ``total_resistance``
    positive against the motion, ``driving_torque`` positive when the soil resists a
    driving wheel.  Gravity is not included.
    """

    slip: object
    """Slip s in [-1, 1] (decision D3). [-]"""
    normal_load: object
    """Load on the wheel normal to the ground, W. [N]"""
    sinkage: object
    """Sinkage at the front of the contact, r (1 - cos theta_1). [m]"""
    entry_angle: object
    """theta_1, where the rim meets the undisturbed surface. [rad]"""
    max_stress_angle: object
    """theta_m = (a0 + a1 s) theta_1. [rad]"""
    rear_angle: object
    """theta_2, where the rim leaves the soil: the option, but no further back than -theta_1. [rad]"""
    contact_length: object
    """Arc length of the contact, r (theta_1 - theta_2). [m]"""
    sinkage_exponent: object
    """The exponent n at this slip (n0 + n1 |s| with the slip-dependent option). [-]"""
    tractive_force: object
    """Horizontal part of the shear stress, r_s b int(tau cos theta). [N]"""
    total_resistance: object
    """Horizontal part of the normal stress, r b int(sigma sin theta). [N]"""
    drawbar_pull: object
    """tractive_force - total_resistance. [N]"""
    driving_torque: object
    """Torque of the shear stress about the axle, r_s^2 b int(tau). [N m]"""
    embedded: object
    """The load could not be carried above the axle: theta_1 = pi/2 and W is not balanced. [bool]"""


WR_FIELDS = tuple(fld.name for fld in fields(WongReeceForces))


@dataclass(slots=True)
class LateralWongReeceForces(WongReeceForces):
    """:class:`WongReeceForces` at a slip angle, with the sideways force (:mod:`terramech.lateral`)."""

    slip_angle: object = 0.0
    """beta = atan2(v_lateral, |v_longitudinal|). [rad]"""
    lateral_force: object = 0.0
    """Force across the wheel, positive to its left: lateral shear plus sidewall bulldozing. [N]"""
    aligning_moment: object = 0.0
    """Moment of the lateral shear stress about the wheel's vertical axis, positive counter-clockwise
    seen from above (x forward, y left). [N m]"""


class WongReeceResistance:
    """The Wong–Reece rigid-wheel model on a :class:`WheelSoilContact`.

    Parameters
    ----------
    contact : WheelSoilContact
        The wheel and the soil; the soil needs ``shear_modulus`` (K).
    a0, a1 : float
        Coefficients of the maximum-stress angle theta_m = (a0 + a1 s) theta_1; Wong's
        0.43 and 0.32 by default.  a0 in [0, 1] and |a1| <= min(a0, 1 - a0), so that
        theta_m stays inside the contact at every slip.
    rear_angle : float
        theta_2 in (-pi/2, 0]: 0 for a rigid wheel on soil that does not rebound. [rad]
    sinkage_exponent_slope : float
        n1 of the slip-dependent exponent n = n0 + n1 |s| (n0 the soil's n; the form of
        Ding et al. 2011, whose n1 is fitted to each wheel and soil: there is no general
        value); 0 turns it off.  n0 + n1 must stay in (0, 3). [-]
    lyasko : bool
        Multiply the sinkage of a driven wheel by Lyasko's (1 + s) / (1 - 0.5 s) (see
        :func:`lyasko_multiplier`); the pressure at a depth z becomes that of the
        static law at z / multiplier, so the load balance still holds.
    grouser_factor : float
        lambda of the shearing radius r_s = r + lambda h_g of a grousered wheel, in [0, 1].
    nodes : int
        Gauss–Legendre nodes on each of the two panels.
    """

    __slots__ = ("contact", "a0", "a1", "rear_angle", "sinkage_exponent_slope", "lyasko", "grouser_factor",
                 "nodes", "_u", "_du")

    def __init__(self, contact: WheelSoilContact, a0: float = DEFAULT_A0, a1: float = DEFAULT_A1, *,
                 rear_angle: float = 0.0, sinkage_exponent_slope: float = 0.0, lyasko: bool = False,
                 grouser_factor: float = DEFAULT_GROUSER_FACTOR, nodes: int = QUADRATURE_NODES):
        if not isinstance(contact, WheelSoilContact):
            raise TypeError(f"{_OWNER}.contact must be a WheelSoilContact, not {type(contact).__name__}")
        self.contact = contact
        self.a0 = float(check_range(_OWNER, "a0", check_finite(_OWNER, "a0", a0, ""), "", low=0.0, high=1.0,
                                    hint="theta_m = (a0 + a1 s) theta_1 must lie inside the contact; "
                                         "Wong's a0 is 0.43."))
        limit = min(self.a0, 1.0 - self.a0)
        self.a1 = float(check_range(_OWNER, "a1", check_finite(_OWNER, "a1", a1, ""), "", low=-limit, high=limit,
                                    allowed=f"[-{limit:g}, {limit:g}] (|a1| <= min(a0, 1 - a0) with a0 = {self.a0:g})",
                                    hint="Otherwise theta_m leaves [0, theta_1] at some slip; Wong's a1 is 0.32."))
        self.rear_angle = float(check_range(_OWNER, "rear_angle", check_finite(_OWNER, "rear_angle", rear_angle,
                                                                               "rad"), "rad",
                                            low=-0.5 * math.pi, high=0.0, low_open=True, allowed="(-pi/2, 0]",
                                            hint="Angles are radians; 0 for a rigid wheel on soil that does "
                                                 "not rebound."))
        n0 = contact.soil.n
        self.sinkage_exponent_slope = float(check_range(
            _OWNER, "sinkage_exponent_slope", check_finite(_OWNER, "sinkage_exponent_slope",
                                                           sinkage_exponent_slope, ""), "",
            low=-n0, high=3.0 - n0, low_open=True, high_open=True,
            allowed=f"({-n0:g}, {3.0 - n0:g}) with the soil's n = {n0:g}",
            hint="n = n0 + n1 |s| must stay in (0, 3) at every slip; 0 turns the option off."))
        self.lyasko = check_flag(_OWNER, "lyasko", lyasko)
        self.grouser_factor = float(check_range(_OWNER, "grouser_factor",
                                                check_finite(_OWNER, "grouser_factor", grouser_factor, ""), "",
                                                low=0.0, high=1.0,
                                                hint="r_s = r + lambda h_g lies between the rim and the grouser "
                                                     "tips."))
        if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or not 2 <= nodes <= 200:
            raise ParameterError(f"{_OWNER}.nodes = {nodes!r} is outside [2, 200] (an integer).", field="nodes",
                                 value=nodes)
        self.nodes = int(nodes)
        self._u, self._du = _nodes(self.nodes)

    def __repr__(self):
        options = [f"a0={self.a0!r}", f"a1={self.a1!r}"]
        if self.rear_angle:
            options.append(f"rear_angle={self.rear_angle!r}")
        if self.sinkage_exponent_slope:
            options.append(f"sinkage_exponent_slope={self.sinkage_exponent_slope!r}")
        if self.lyasko:
            options.append("lyasko=True")
        return f"WongReeceResistance({self.contact!r}, {', '.join(options)})"

    @property
    def soil(self):
        return self.contact.soil

    @property
    def wheel(self):
        return self.contact.wheel

    @property
    def shear_radius(self) -> float:
        """r_s = r + lambda h_g (r for a smooth wheel). [m]"""
        w = self.contact.wheel
        return w.radius + self.grouser_factor * w.grouser_height

    def evaluate(self, normal_load, slip=None, *, speed=None, angular_speed=None,
                 slip_angle=None) -> WongReeceForces:
        """Every force on the wheel at a load and a slip (arrays broadcast, as WheelResistance).

        Parameters
        ----------
        normal_load : array_like
            Load on the wheel normal to the ground, W; <= 0 means no contact. [N]
        slip : array_like, optional
            Slip s in [-1, 1]; or give ``speed`` and ``angular_speed``; with neither,
            s = 0. [-]
        speed, angular_speed : array_like, optional
            Wheel translational speed V [m/s] and rotational rate omega [rad/s].
        slip_angle : array_like, optional
            beta in [-pi/2, pi/2]: with it the record is a :class:`LateralWongReeceForces`
            with ``lateral_force`` and ``aligning_moment`` (Ishigami et al. 2007,
            :mod:`terramech.lateral`). [rad]
        """
        owner = f"{_OWNER}.evaluate"
        normal_load = check_normal_load(owner, normal_load)
        slip = checked_slip(owner, slip, speed, angular_speed, self.contact.wheel.radius)
        if slip_angle is not None:
            from ..lateral import check_slip_angle, wong_reece_at_angle

            slip_angle = check_slip_angle(owner, slip_angle)
        check_shapes(owner, normal_load=normal_load, slip=slip, slip_angle=slip_angle)
        self.contact.soil.require("shear_modulus", "the shear stress of the Wong-Reece model")
        if slip_angle is None:
            return self._evaluate(normal_load, slip)
        self.contact.soil.require("unit_weight", "the sidewall bulldozing (Ishigami et al. 2007)")
        return LateralWongReeceForces(**wong_reece_at_angle(self, normal_load, slip, slip_angle))

    def _evaluate(self, normal_load, slip) -> WongReeceForces:
        """``evaluate`` without input checks.

        States are solved in blocks of ``_BLOCK``: the (states x nodes) work arrays of a
        block stay in the CPU's cache, which more than pays for the blocks' overhead.
        """
        scalar = np.ndim(normal_load) == 0 and np.ndim(slip) == 0
        load, s = np.broadcast_arrays(np.asarray(normal_load, dtype=float), np.asarray(slip, dtype=float))
        shape = load.shape
        load, s = load.ravel(), s.ravel()
        if load.size <= _BLOCK:
            out = self._solve(load, s)
        else:
            parts = [self._solve(load[i:i + _BLOCK], s[i:i + _BLOCK]) for i in range(0, load.size, _BLOCK)]
            out = {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}
        values = {name: (value.reshape(shape) if not scalar else value.reshape(()).item())
                  for name, value in out.items()}
        return WongReeceForces(**values)

    # ------------------------------------------------------------------ the model

    def _parameters(self, s):
        """Per-state (n, rho, multiplier): n None when it is 1 everywhere, the multiplier None when off."""
        n0 = self.contact.soil.n
        if self.sinkage_exponent_slope:
            n = n0 + self.sinkage_exponent_slope * np.abs(s)
        else:
            n = None if n0 == 1.0 else n0
        # driving: rho = V / (omega r) = 1 - s; braked (decision D3, s = omega r / V - 1): 1 / (1 + s)
        rho = np.where(s >= 0.0, 1.0 - s, 1.0 / np.maximum(1.0 + s, _SKID_FLOOR))
        multiplier = lyasko_multiplier(s) if self.lyasko else None
        return n, rho, multiplier

    def _solve(self, load, s) -> dict:
        soil, wheel = self.contact.soil, self.contact.wheel
        r, b = wheel.radius, wheel.width
        n, rho, multiplier = self._parameters(s)
        ratio = self.a0 + self.a1 * s
        const = _Constants(k=soil.k_c / b + soil.k_phi, c=soil.cohesion, tan_phi=math.tan(soil.friction_angle),
                           K=soil.shear_modulus, r=r, r_s=self.shear_radius, b=b, theta2=self.rear_angle)
        theta1 = np.zeros_like(load)
        embedded = np.zeros(load.shape, dtype=bool)
        loaded = load > 0.0
        Ft, R, T = np.zeros((3, load.size))
        if loaded.any():
            idx = np.flatnonzero(loaded)
            t1, emb, forces, have = _entry_angle(load[idx], _pick(n, idx), rho[idx], _pick(multiplier, idx),
                                                 ratio[idx], const, self._u, self._du, wheel.diameter,
                                                 soil.k_c + b * soil.k_phi)
            theta1[idx] = t1
            embedded[idx] = emb
            Ft[idx], R[idx], T[idx] = forces
            rest = idx[~have]     # solved in a bracket: their forces are evaluated here
            if rest.size:
                _, Ft[rest], R[rest], T[rest] = _integrals(theta1[rest], _pick(n, rest), rho[rest],
                                                           _pick(multiplier, rest), ratio[rest], const, self._u,
                                                           self._du)
        exponent = np.broadcast_to(1.0 if n is None else n, s.shape)
        return dict(slip=s, normal_load=load, sinkage=r * (1.0 - np.cos(theta1)), entry_angle=theta1,
                    max_stress_angle=ratio * theta1, rear_angle=np.maximum(self.rear_angle, -theta1),
                    contact_length=r * (theta1 - np.maximum(self.rear_angle, -theta1)),
                    sinkage_exponent=exponent,
                    tractive_force=Ft, total_resistance=R, drawbar_pull=Ft - R, driving_torque=T,
                    embedded=embedded)

