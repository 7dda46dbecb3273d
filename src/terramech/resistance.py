"""``WheelResistance``: motion resistances and tractive force of one wheel (section IV.B)."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from . import formulas as f
from .contact import FieldRecord, WheelSoilContact, check_normal_load, evaluate_contact
from .errors import check_finite, check_flag, check_range
from .formulas._xp import check_shapes

__all__ = ["WheelForces", "LateralWheelForces", "WheelResistance", "evaluate_forces"]


@dataclass(slots=True)
class WheelForces(FieldRecord):
    """Forces on one wheel at one load and slip (floats, or arrays of one broadcast shape).

    Resistances are magnitudes that oppose the motion; ``tractive_force`` and
    ``drawbar_pull`` are positive forward.  Gravity is not included (white paper III.C).
    """

    slip: object
    """Slip s, eq. (22) bounded (decision D3). [-]"""
    normal_load: object
    """Load on the wheel normal to the ground, W. [N]"""
    sinkage: object
    """Sinkage z, eq. (8). [m]"""
    compression: object
    """Compression resistance R_c, eq. (7). [N]"""
    bulldozing: object
    """Bulldozing resistance R_b, eq. (17); 0 on a trailing wheel (decision D13). [N]"""
    rolling: object
    """Rolling resistance R_r, eq. (15), with the brake-dependent coefficient. [N]"""
    total_resistance: object
    """compression + bulldozing + rolling. [N]"""
    tractive_force: object
    """Tractive force H at this slip, eq. (23) or (26), odd in slip. [N]"""
    max_tractive_force: object
    """H at slip 1: the most this soil gives this wheel (decision D6). [N]"""
    ideal_tractive_force: object
    """Limit of H for s l / K -> infinity: eq. (25), or eq. (26)'s first bracket with grousers. [N]"""
    drawbar_pull: object
    """tractive_force - total_resistance. [N]"""
    contact_angle: object
    """Angle of attack alpha, eq. (18). [rad]"""
    contact_length: object
    """Contact length l, eq. (24). [m]"""
    contact_area: object
    """Contact area A = b l. [m^2]"""
    rupture_length: object
    """Rupture length l_0, eq. (19). [m]"""
    safe_load: object
    """Safe wheel load W_s, eq. (11). [N]"""
    grousers_in_contact: object
    """Grousers in contact N_g, eq. (27). [-]"""
    overloaded: object
    """normal_load > safe_load. [bool]"""
    embedded: object
    """Sinkage reached the axle (decision D16). [bool]"""


FORCE_FIELDS = tuple(fld.name for fld in fields(WheelForces))


@dataclass(slots=True)
class LateralWheelForces(WheelForces):
    """:class:`WheelForces` at a slip angle, with the sideways force (:mod:`terramech.lateral`)."""

    slip_angle: object = 0.0
    """beta = atan2(v_lateral, |v_longitudinal|). [rad]"""
    lateral_force: object = 0.0
    """Force across the wheel, positive to its left: shared shear plus sidewall bulldozing. [N]"""


class WheelResistance:
    """Resistances and tractive force of a wheel on soil (white paper section IV.B).

    Holds one :class:`WheelSoilContact` and delegates every quantity to
    :mod:`terramech.formulas`: compression (eq. 7), bulldozing (eq. 17), rolling
    (eq. 15), and the tractive force of a smooth (eq. 23) or grousered (eq. 26)
    wheel.  Gravitational resistance (eq. 16) belongs to the vehicle dynamics.

    Parameters
    ----------
    contact : WheelSoilContact
    """

    __slots__ = ("contact",)

    def __init__(self, contact: WheelSoilContact):
        if not isinstance(contact, WheelSoilContact):
            raise TypeError(f"WheelResistance.contact must be a WheelSoilContact, not {type(contact).__name__}")
        self.contact = contact

    def __repr__(self):
        return f"WheelResistance({self.contact!r})"

    @property
    def soil(self):
        return self.contact.soil

    @property
    def wheel(self):
        return self.contact.wheel

    def evaluate(self, normal_load, slip=None, *, speed=None, angular_speed=None,
                 bulldozing=True, braked=False, slip_angle=None) -> WheelForces:
        """Every force on the wheel at a load and a slip.

        Parameters
        ----------
        normal_load : array_like
            Load on the wheel normal to the ground, W; <= 0 means no contact. [N]
        slip : array_like, optional
            Slip s in [-1, 1].  Omit it to give ``speed`` and ``angular_speed``
            instead; with neither, the wheel is towed at s = 0. [-]
        speed : array_like, optional
            Wheel translational speed V. [m/s]
        angular_speed : array_like, optional
            Wheel rotational rate omega. [rad/s]
        bulldozing : bool or array_like of bool
            Whether the wheel bulldozes (a leading wheel, decision D13).
        braked : bool or array_like of bool
            Whether the brakes are engaged (selects the rolling coefficient, eq. 15).
        slip_angle : array_like, optional
            beta = atan2(v_lateral, |v_longitudinal|) in [-pi/2, pi/2]: with it the
            record is a :class:`LateralWheelForces` with
            ``lateral_force`` (beyond the paper, :mod:`terramech.lateral`). [rad]

        Returns
        -------
        WheelForces
            Every field has the broadcast shape of the inputs.
        """
        owner = "WheelResistance.evaluate"
        normal_load = check_normal_load(owner, normal_load)
        slip = checked_slip(owner, slip, speed, angular_speed, self.contact.wheel.radius)
        # "no" and "false" are truthy strings: only real booleans (or boolean arrays) are switches
        bulldozing = check_flag(owner, "bulldozing", bulldozing, arrays=True)
        braked = check_flag(owner, "braked", braked, arrays=True)
        if slip_angle is None:
            check_shapes(owner, normal_load=normal_load, slip=slip, bulldozing=bulldozing, braked=braked)
            return self._evaluate(normal_load, slip, bulldozing, braked)
        from .lateral import check_slip_angle, paper_lateral

        slip_angle = check_slip_angle(owner, slip_angle)
        check_shapes(owner, normal_load=normal_load, slip=slip, bulldozing=bulldozing, braked=braked,
                     slip_angle=slip_angle)
        return LateralWheelForces(**paper_lateral(self.contact.soil, self.contact.wheel,
                                                  self._evaluate(normal_load, slip, bulldozing, braked), slip_angle))

    def _evaluate(self, normal_load, slip, bulldozing, braked) -> WheelForces:
        """``evaluate`` without input checks, for callers that validated already."""
        soil = self.contact.soil
        soil.require("shear_modulus", "the tractive force (eq. 23)")
        soil.require("unit_weight", "the safe load (eq. 11)")
        return evaluate_forces(soil, self.contact.wheel, normal_load, slip, bulldozing, braked)


def checked_slip(owner: str, slip, speed, angular_speed, radius):
    """The slip of an ``evaluate`` call: given in [-1, 1], from speed and angular speed (eq. 22), or 0."""
    if slip is None:
        if speed is None and angular_speed is None:
            return 0.0
        if speed is None or angular_speed is None:
            raise TypeError(f"{owner}: give both speed and angular_speed, or slip")
        return f.slip_ratio(check_finite(owner, "speed", speed, "m/s"),
                            check_finite(owner, "angular_speed", angular_speed, "rad/s"), radius)
    if speed is not None or angular_speed is not None:
        raise TypeError(f"{owner}: give slip or speed and angular_speed, not both")
    return check_range(owner, "slip", check_finite(owner, "slip", slip, ""), "", low=-1.0, high=1.0,
                       hint="Slip is a ratio in [-1, 1] (0.2 means 20 %).")


def evaluate_forces(soil, wheel, normal_load, slip, bulldozing=True, braked=False, *,
                    broadcast=True) -> WheelForces:
    """The pipeline of :meth:`WheelResistance.evaluate`, on any soil and wheel values.

    ``soil`` and ``wheel`` need only the attributes of :class:`SoilParameter` and
    :class:`WheelParameter`; they may be arrays (the rover simulator passes the soil
    under every wheel of every rover, shape (B, W)).  No input checks.  With
    ``broadcast=False`` fields keep their own shapes (a scalar slip stays a scalar).
    """
    shear_modulus = soil.shear_modulus
    state = evaluate_contact(soil, wheel, normal_load)
    z, length, area = state.sinkage, state.contact_length, state.contact_area
    b, c, phi = wheel.width, soil.cohesion, soil.friction_angle

    if isinstance(bulldozing, np.bool_):
        bulldozing = bool(bulldozing)  # one element of a per-wheel switch array acts as a Python bool
    if isinstance(braked, np.bool_):
        braked = bool(braked)
    compression = f.compression_resistance(z, b, soil.k_c, soil.k_phi, soil.n)
    if bulldozing is False:
        bull = 0.0 * z
    else:
        bull = f.bulldozing_resistance(z, state.contact_angle, state.rupture_length, b, c, phi,
                                       soil.unit_weight, soil.K_c, soil.K_gamma)
        if bulldozing is not True:
            bull = np.where(bulldozing, bull, 0.0)
    if braked is True or braked is False:
        coefficient = wheel.braked_rolling_coefficient if braked else wheel.rolling_coefficient
    else:
        coefficient = np.where(braked, wheel.braked_rolling_coefficient, wheel.rolling_coefficient)
    rolling = f.rolling_resistance(normal_load, coefficient)
    total = compression + bull + rolling

    # Eq. (23) and eq. (26) are an ideal thrust times the slip bracket; f.smooth_tractive_force
    # and f.grouser_tractive_force compute exactly ``ideal * f.shear_displacement_factor(...)``.
    # The ideal thrust is the same at every slip, so it is computed once for the three outputs.
    if wheel.has_grousers:
        ideal = f.grouser_ideal_tractive_force(area, normal_load, b, c, phi, wheel.grouser_height,
                                               state.grousers_in_contact)
    else:
        ideal = f.ideal_tractive_force(area, normal_load, c, phi)
    most = ideal * f.shear_displacement_factor(1.0, length, shear_modulus)
    tractive = most if type(slip) is float and slip == 1.0 else ideal * f.shear_displacement_factor(
        slip, length, shear_modulus)

    forces = WheelForces(
        slip=slip, normal_load=normal_load, sinkage=z, compression=compression, bulldozing=bull,
        rolling=rolling, total_resistance=total, tractive_force=tractive, max_tractive_force=most,
        ideal_tractive_force=ideal, drawbar_pull=tractive - total, contact_angle=state.contact_angle,
        contact_length=length, contact_area=area, rupture_length=state.rupture_length,
        safe_load=state.safe_load, grousers_in_contact=state.grousers_in_contact,
        overloaded=state.overloaded, embedded=state.embedded,
    )
    if broadcast and (isinstance(tractive, np.ndarray) or isinstance(total, np.ndarray)):
        _broadcast_fields(forces)
    return forces


def _broadcast_fields(forces: WheelForces) -> None:
    """Give every array field the one broadcast shape of all of them (copies, writable)."""
    values = [getattr(forces, name) for name in FORCE_FIELDS]
    shape = np.broadcast_shapes(*(np.shape(v) for v in values))
    for name, value in zip(FORCE_FIELDS, values):
        if np.shape(value) != shape:
            setattr(forces, name, np.array(np.broadcast_to(value, shape)))
        elif not isinstance(value, np.ndarray):
            setattr(forces, name, np.asarray(value))
