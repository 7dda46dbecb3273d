"""Shear strength, wheel slip and the tractive force of smooth and grousered wheels.

White paper eqs. (3) and (22)–(27).  Sources: Janosi & Hanamoto (1961) for the
shear-displacement law behind eq. (23); Wong, *Theory of Ground Vehicles* (2008)
for the bounded skid definition of slip (decision D3); Akin, after Bekker (1969),
for eq. (26).
"""

from __future__ import annotations

import math

import numpy as np

from ._xp import named_broadcast, namespace
from .bekker import contact_area

__all__ = [
    "shear_strength",
    "slip_ratio",
    "grousers_in_contact",
    "shear_displacement_factor",
    "ideal_tractive_force",
    "grouser_ideal_tractive_force",
    "smooth_tractive_force",
    "grouser_tractive_force",
]

# Below this value of x = |s| l / K the bracket of eq. (23) is summed as its Taylor
# series: the closed form 1 + expm1(-x)/x loses about 2e-16 / x of relative accuracy
# to cancellation, the 5-term series truncates at x**6 / 5040; both are ~4e-14 here.
_SERIES_BELOW = 1e-2


@named_broadcast
def shear_strength(normal_stress, cohesion, friction_angle):
    """Mohr–Coulomb shear strength, eq. (3): ``tau = c + sigma tan(phi)``.

    Parameters
    ----------
    normal_stress : array_like
        Normal stress sigma on the shear plane. [Pa]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]

    Returns
    -------
    float or ndarray
        Maximum shear stress tau. [Pa]
    """
    xp = namespace(normal_stress, cohesion, friction_angle)
    return cohesion + xp.asarray(normal_stress) * xp.tan(friction_angle)


@named_broadcast
def slip_ratio(speed, angular_speed, radius):
    """Longitudinal slip of a wheel, eq. (22) with the bounded skid definition.

    Driving (omega r >= V >= 0): ``s = 1 - V / (omega r)`` in [0, 1] (eq. 22).
    Braking (omega r < V): ``s = omega r / V - 1`` in [-1, 0) (decision D3, Wong).
    Both at rest: s = 0.  In general ``s = (omega r - V) / max(|omega r|, |V|)``,
    clipped to [-1, 1], which is the two definitions above for forward motion and
    gives reversing the sign of the thrust it produces.

    Parameters
    ----------
    speed : array_like
        Wheel translational speed V along its rolling direction. [m/s]
    angular_speed : array_like
        Wheel rotational rate omega. [rad/s]
    radius : array_like
        Wheel radius r = D / 2. [m]

    Returns
    -------
    float or ndarray
        Slip s in [-1, 1]. [-]
    """
    _check_slip_inputs(speed, angular_speed, radius)
    xp = namespace(speed, angular_speed, radius)
    v = xp.asarray(speed)
    u = xp.asarray(angular_speed) * radius
    scale = xp.maximum(xp.abs(u), xp.abs(v))
    moving = scale > 0.0
    return xp.where(moving, xp.clip((u - v) / xp.where(moving, scale, 1.0), -1.0, 1.0), 0.0 * scale)


@named_broadcast
def grousers_in_contact(grouser_count, contact_length, diameter):
    """Number of grousers in contact with the soil, eq. (27): ``N_g = N l / (pi D)``.

    Parameters
    ----------
    grouser_count : array_like
        Total number of grousers on the wheel, N. [-]
    contact_length : array_like
        Contact length l, eq. (24). [m]
    diameter : array_like
        Wheel diameter, D. [m]

    Returns
    -------
    float or ndarray
        N_g, a real number (a fraction of a grouser is partly in the soil). [-]
    """
    xp = namespace(grouser_count, contact_length, diameter)
    return xp.asarray(grouser_count) * xp.asarray(contact_length) / (xp.pi * xp.asarray(diameter))


@named_broadcast
def shear_displacement_factor(slip, contact_length, shear_modulus):
    """The slip bracket of eqs. (23) and (26), odd in slip.

    ``f = sign(s) [1 - K / (|s| l) (1 - exp(-|s| l / K))]`` (Janosi & Hanamoto 1961).
    f(0) = 0 is the exact limit of the 0/0 at zero slip (decision D5) and braking
    gives f(-s) = -f(s) (decision D4).

    Parameters
    ----------
    slip : array_like
        Slip s in [-1, 1], eq. (22). [-]
    contact_length : array_like
        Contact length l, eq. (24). [m]
    shear_modulus : array_like
        Coefficient of soil slip (shear deformation modulus), K > 0. [m]

    Returns
    -------
    float or ndarray
        f in (-1, 1). [-]
    """
    xp = namespace(slip, contact_length, shear_modulus)
    s = xp.asarray(slip)
    x = xp.abs(s) * xp.asarray(contact_length) / xp.asarray(shear_modulus)
    bracket = xp.piecewise(
        x, x >= _SERIES_BELOW,
        lambda x: 1.0 + xp.expm1(-x) / x,  # the closed form
        lambda x: x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x / 720.0)))),  # its series
    )
    return xp.sign(s) * bracket


@named_broadcast
def ideal_tractive_force(contact_area, normal_load, cohesion, friction_angle):
    """Ideal soil thrust of a smooth wheel, eq. (25): ``H = A c + W tan(phi)``.

    The limit of eq. (23) as |s| l / K grows without bound (decision D6); a real wheel
    at s = 1 reaches only part of it.

    Parameters
    ----------
    contact_area : array_like
        Contact area A = b l. [m^2]
    normal_load : array_like
        Load on the wheel normal to the ground, W; loads <= 0 give zero. [N]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]

    Returns
    -------
    float or ndarray
        Ideal thrust. [N]
    """
    xp = namespace(contact_area, normal_load, cohesion, friction_angle)
    load = xp.maximum(xp.asarray(normal_load), 0.0)
    return xp.asarray(contact_area) * xp.asarray(cohesion) + load * xp.tan(friction_angle)


@named_broadcast
def grouser_ideal_tractive_force(
    contact_area, normal_load, width, cohesion, friction_angle, grouser_height, grousers_in_contact,
):
    """First bracket of eq. (26): the ideal thrust of a grousered wheel.

    ``A c (1 + 2 h_g N_g / b) + W tan(phi) (1 + 0.64 (h_g / b) atan(b / h_g))``, implemented
    exactly as printed (decision D14).  At h_g = 0 the last term is the limit 0 and the
    expression is eq. (25) exactly.

    Parameters
    ----------
    contact_area : array_like
        Contact area A = b l. [m^2]
    normal_load : array_like
        Load on the wheel normal to the ground, W; loads <= 0 give zero. [N]
    width : array_like
        Wheel width, b. [m]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]
    grouser_height : array_like
        Grouser height h_g >= 0. [m]
    grousers_in_contact : array_like
        Grousers in contact N_g, eq. (27). [-]

    Returns
    -------
    float or ndarray
        Ideal thrust of the grousered wheel. [N]
    """
    xp = namespace(contact_area, normal_load, width, cohesion, friction_angle, grouser_height,
                   grousers_in_contact)
    load = xp.maximum(xp.asarray(normal_load), 0.0)
    width, cohesion, n_g = xp.asarray(width), xp.asarray(cohesion), xp.asarray(grousers_in_contact)
    h = xp.asarray(grouser_height)
    ratio = h / width
    # atan(b / h_g) as atan2(b, h_g): no division, so no overflow for a tiny h_g; pi/2 at h_g = 0,
    # where ratio = 0 makes the term exactly 0
    side = 0.64 * ratio * xp.arctan2(width, h)
    return (
        xp.asarray(contact_area) * cohesion * (1.0 + 2.0 * ratio * n_g)
        + load * xp.tan(friction_angle) * (1.0 + side)
    )


@named_broadcast
def smooth_tractive_force(slip, normal_load, contact_length, width, cohesion, friction_angle, shear_modulus):
    """Tractive force of a smooth wheel, eq. (23).

    ``H = (A c + W tan(phi)) [1 - K / (s l) (1 - exp(-s l / K))]`` with A = b l, odd in
    slip (decision D4) and 0 at s = 0 (decision D5).

    Parameters
    ----------
    slip : array_like
        Slip s in [-1, 1], eq. (22). [-]
    normal_load : array_like
        Load on the wheel normal to the ground, W. [N]
    contact_length : array_like
        Contact length l, eq. (24). [m]
    width : array_like
        Wheel width, b. [m]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]
    shear_modulus : array_like
        Coefficient of soil slip K > 0. [m]

    Returns
    -------
    float or ndarray
        Tractive force H, positive forward. [N]
    """
    area = contact_area(contact_length, width)
    ideal = ideal_tractive_force(area, normal_load, cohesion, friction_angle)
    return ideal * shear_displacement_factor(slip, contact_length, shear_modulus)


@named_broadcast
def grouser_tractive_force(
    slip, normal_load, contact_length, width, cohesion, friction_angle, shear_modulus,
    grouser_height, grousers_in_contact,
):
    """Tractive force of a grousered wheel, eq. (26), exactly as printed (decision D14).

    ``H = [A c (1 + 2 h_g N_g / b) + W tan(phi) (1 + 0.64 (h_g / b) atan(b / h_g))] f(s)``
    with f the slip bracket of eq. (23).  Reduces to eq. (23) exactly at h_g = 0.

    Parameters
    ----------
    slip : array_like
        Slip s in [-1, 1], eq. (22). [-]
    normal_load : array_like
        Load on the wheel normal to the ground, W. [N]
    contact_length : array_like
        Contact length l, eq. (24). [m]
    width : array_like
        Wheel width, b. [m]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]
    shear_modulus : array_like
        Coefficient of soil slip K > 0. [m]
    grouser_height : array_like
        Grouser height h_g >= 0. [m]
    grousers_in_contact : array_like
        Grousers in contact N_g, eq. (27). [-]

    Returns
    -------
    float or ndarray
        Tractive force H, positive forward. [N]
    """
    area = contact_area(contact_length, width)
    ideal = grouser_ideal_tractive_force(area, normal_load, width, cohesion, friction_angle,
                                         grouser_height, grousers_in_contact)
    return ideal * shear_displacement_factor(slip, contact_length, shear_modulus)


def _check_slip_inputs(speed, angular_speed, radius):
    """Finite speeds and a positive radius, of shapes that broadcast (slip_ratio is public)."""
    from ..errors import check_finite, check_range
    from ._xp import check_shapes

    owner = "slip_ratio"
    for name, value, unit in (("speed", speed, "m/s"), ("angular_speed", angular_speed, "rad/s")):
        if value is None or isinstance(value, (str, bool)):
            raise TypeError(f"{owner}: {name} must be a number or an array of numbers [{unit}], not {value!r}")
        check_finite(owner, name, value, unit)
    if radius is None or isinstance(radius, (str, bool)):
        raise TypeError(f"{owner}: radius must be a number or an array of numbers [m], not {radius!r}")
    if not (type(radius) is float and math.isfinite(radius) and radius > 0.0):  # else the common case: ok
        check_range(owner, "radius", radius if np.ndim(radius) else float(radius), "m", low=0.0, low_open=True,
                    hint="The radius is half the wheel diameter, in metres.")
    check_shapes(owner, speed=speed, angular_speed=angular_speed, radius=radius)
