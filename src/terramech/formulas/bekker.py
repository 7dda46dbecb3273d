"""Bekker pressure–sinkage soil model and the rigid-wheel resistances.

White paper (Li & Bingham) section II and III.A–D: eqs. (4)–(10) and (15)–(19).
Sources: Bekker, *Theory of Land Locomotion* (1956) and *Introduction to
Terrain-Vehicle Systems* (1969); Wong, *Theory of Ground Vehicles* (4th ed., 2008).
"""

from __future__ import annotations

from ._xp import namespace

__all__ = [
    "pressure",
    "sinkage",
    "compression_resistance",
    "compression_resistance_from_load",
    "angle_of_attack",
    "contact_length",
    "contact_area",
    "rupture_length",
    "bulldozing_resistance",
    "rolling_resistance",
    "gravitational_resistance",
]


def pressure(sinkage, width, k_c, k_phi, n):
    """Bekker pressure under a plate of width b at sinkage z, eqs. (4)–(6).

    ``p = (k_c / b + k_phi) z**n``.  White paper eq. (6); Bekker (1956).

    Parameters
    ----------
    sinkage : array_like
        Compression depth z; values <= 0 give zero pressure. [m]
    width : array_like
        Smaller dimension of the loaded area, b. [m]
    k_c : array_like
        Cohesive modulus of deformation. [N/m^(n+1)]
    k_phi : array_like
        Frictional modulus of deformation. [N/m^(n+2)]
    n : array_like
        Exponent of sinkage. [-]

    Returns
    -------
    float or ndarray
        Pressure p. [Pa]
    """
    xp = namespace(sinkage, width, k_c, k_phi, n)
    z = xp.maximum(xp.asarray(sinkage), 0.0)
    return (xp.asarray(k_c) / width + k_phi) * xp.power(z, n)


def sinkage(normal_load, diameter, width, k_c, k_phi, n):
    """Static sinkage of a rigid wheel, eq. (8) (Bekker 1956).

    ``z = (3 W / ((3 - n) (k_c + b k_phi) sqrt(D)))**(2 / (2 n + 1))``.

    The closed form rests on Bekker's approximation of the contact arc; it is exact
    for n = 0 and n = 1 and a few per cent off in between (decision D8).  The wheel
    sinkage of the whole library is this one (decision D15), not the plate sinkage of
    eq. (4).

    Parameters
    ----------
    normal_load : array_like
        Load on the wheel normal to the ground, W; loads <= 0 mean no contact. [N]
    diameter : array_like
        Wheel diameter, D. [m]
    width : array_like
        Wheel width, b. [m]
    k_c : array_like
        Cohesive modulus of deformation. [N/m^(n+1)]
    k_phi : array_like
        Frictional modulus of deformation. [N/m^(n+2)]
    n : array_like
        Exponent of sinkage, 0 < n < 3. [-]

    Returns
    -------
    float or ndarray
        Sinkage z below the undisturbed surface; 0 where the load is <= 0. [m]
    """
    xp = namespace(normal_load, diameter, width, k_c, k_phi, n)
    load = xp.maximum(xp.asarray(normal_load), 0.0)
    n = xp.asarray(n)
    base = 3.0 * load / ((3.0 - n) * (k_c + xp.asarray(width) * k_phi) * xp.sqrt(diameter))
    return xp.power(base, 2.0 / (2.0 * n + 1.0))


def compression_resistance(sinkage, width, k_c, k_phi, n):
    """Compression (rut-forming) resistance of a rigid wheel, eq. (7).

    ``R_c = (k_c + b k_phi) z**(n+1) / (n + 1)`` (Bekker 1956).

    Parameters
    ----------
    sinkage : array_like
        Wheel sinkage z, eq. (8); values <= 0 give zero resistance. [m]
    width : array_like
        Wheel width, b. [m]
    k_c : array_like
        Cohesive modulus of deformation. [N/m^(n+1)]
    k_phi : array_like
        Frictional modulus of deformation. [N/m^(n+2)]
    n : array_like
        Exponent of sinkage. [-]

    Returns
    -------
    float or ndarray
        Compression resistance R_c, opposing the motion. [N]
    """
    xp = namespace(sinkage, width, k_c, k_phi, n)
    z = xp.maximum(xp.asarray(sinkage), 0.0)
    n1 = xp.asarray(n) + 1.0
    return (k_c + xp.asarray(width) * k_phi) * xp.power(z, n1) / n1


def compression_resistance_from_load(normal_load, diameter, width, k_c, k_phi, n):
    """Compression resistance written in the load, eq. (9).

    ``R_c = 1/(n+1) (3 W / ((3-n) sqrt(D)))**(2(n+1)/(2n+1)) (k_c + b k_phi)**(-1/(2n+1))``.
    Identical to eq. (7) evaluated at the sinkage of eq. (8); for n = 1 it is
    eq. (10), ``0.85854 (W**4 / ((k_c + b k_phi) D**2))**(1/3)``.

    Parameters
    ----------
    normal_load : array_like
        Load on the wheel normal to the ground, W; loads <= 0 give zero. [N]
    diameter : array_like
        Wheel diameter, D. [m]
    width : array_like
        Wheel width, b. [m]
    k_c : array_like
        Cohesive modulus of deformation. [N/m^(n+1)]
    k_phi : array_like
        Frictional modulus of deformation. [N/m^(n+2)]
    n : array_like
        Exponent of sinkage, 0 < n < 3. [-]

    Returns
    -------
    float or ndarray
        Compression resistance R_c. [N]
    """
    xp = namespace(normal_load, diameter, width, k_c, k_phi, n)
    load = xp.maximum(xp.asarray(normal_load), 0.0)
    n = xp.asarray(n)
    stiffness = k_c + xp.asarray(width) * k_phi
    base = 3.0 * load / ((3.0 - n) * xp.sqrt(diameter))
    return (
        xp.power(base, 2.0 * (n + 1.0) / (2.0 * n + 1.0))
        * xp.power(stiffness, -1.0 / (2.0 * n + 1.0))
        / (n + 1.0)
    )


def angle_of_attack(sinkage, diameter):
    """Angle of attack (contact angle) of the wheel on the soil, eq. (18).

    ``alpha = acos(1 - 2 z / D)``.  Where the sinkage reaches the axle (z >= D/2) the
    wheel is embedded and the angle is clamped at pi/2 (decision D16).

    Parameters
    ----------
    sinkage : array_like
        Wheel sinkage z. [m]
    diameter : array_like
        Wheel diameter, D. [m]

    Returns
    -------
    float or ndarray
        Angle alpha in [0, pi/2]. [rad]
    """
    xp = namespace(sinkage, diameter)
    ratio = xp.clip(2.0 * xp.asarray(sinkage) / diameter, 0.0, 1.0)
    return xp.arccos(1.0 - ratio)


def contact_length(sinkage, diameter):
    """Length of the contact arc, eq. (24): ``l = (D / 2) acos(1 - 2 z / D)``.

    Clamped at the axle like :func:`angle_of_attack` (decision D16).

    Parameters
    ----------
    sinkage : array_like
        Wheel sinkage z. [m]
    diameter : array_like
        Wheel diameter, D. [m]

    Returns
    -------
    float or ndarray
        Contact length l in [0, pi D / 4]. [m]
    """
    xp = namespace(sinkage, diameter)
    return 0.5 * xp.asarray(diameter) * angle_of_attack(sinkage, diameter)


def contact_area(contact_length, width):
    """Contact patch area, ``A = b l`` (white paper, below eq. 23).

    Parameters
    ----------
    contact_length : array_like
        Contact length l, eq. (24). [m]
    width : array_like
        Wheel width, b. [m]

    Returns
    -------
    float or ndarray
        Contact area A. [m^2]
    """
    xp = namespace(contact_length, width)
    return xp.asarray(contact_length) * width


def rupture_length(sinkage, friction_angle):
    """Length of soil ruptured ahead of the wheel, eq. (19).

    ``l_0 = z tan**2(pi/4 - phi/2)`` (Bekker 1969).

    Parameters
    ----------
    sinkage : array_like
        Wheel sinkage z. [m]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]

    Returns
    -------
    float or ndarray
        Rupture length l_0. [m]
    """
    xp = namespace(sinkage, friction_angle)
    t = xp.tan(0.25 * xp.pi - 0.5 * xp.asarray(friction_angle))
    return xp.maximum(xp.asarray(sinkage), 0.0) * t * t


def bulldozing_resistance(
    sinkage, angle_of_attack, rupture_length, width, cohesion, friction_angle,
    unit_weight, K_c, K_gamma,
):
    """Bulldozing resistance of a leading wheel, eq. (17) (Bekker 1969).

    ``R_b = b sin(alpha + phi) / (2 sin(alpha) cos(phi)) (2 z c K_c + gamma z**2 K_gamma)
    + l_0**3 gamma / 3 (pi/2 - phi) + c l_0**2 (1 + tan(pi/4 + phi/2))``.

    The first term is a removable 0/0 at z = 0 (alpha = 0): it is evaluated as 0
    there, without division by zero.  Its factor sin(alpha + phi) / (sin(alpha) cos(phi))
    is evaluated as the identical 1 + tan(phi) / tan(alpha) (angle-sum formula), which
    is faster and as accurate for the contact angles of eq. (18), 0 <= alpha <= pi/2.
    Applies to leading wheels only (decision D13).

    Parameters
    ----------
    sinkage : array_like
        Wheel sinkage z, eq. (8). [m]
    angle_of_attack : array_like
        Angle of attack alpha, eq. (18), in [0, pi/2]. [rad]
    rupture_length : array_like
        Rupture length l_0, eq. (19). [m]
    width : array_like
        Wheel width, b. [m]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    friction_angle : array_like
        Angle of internal friction, phi. [rad]
    unit_weight : array_like
        Soil weight density, gamma. [N/m^3]
    K_c : array_like
        Cohesive modulus of soil deformation, eq. (20). [-]
    K_gamma : array_like
        Density modulus of soil deformation, eq. (21). [-]

    Returns
    -------
    float or ndarray
        Bulldozing resistance R_b, opposing the motion. [N]
    """
    xp = namespace(sinkage, angle_of_attack, rupture_length, width, cohesion,
                   friction_angle, unit_weight, K_c, K_gamma)
    z = xp.maximum(xp.asarray(sinkage), 0.0)
    alpha = xp.asarray(angle_of_attack)
    phi = xp.asarray(friction_angle)
    l0 = xp.asarray(rupture_length)
    width, cohesion = xp.asarray(width), xp.asarray(cohesion)
    unit_weight, K_c, K_gamma = xp.asarray(unit_weight), xp.asarray(K_c), xp.asarray(K_gamma)
    # b sin(alpha + phi) / (2 sin(alpha) cos(phi)) = (b / 2) (1 + tan(phi) / tan(alpha)) by the
    # angle-sum formula, for 0 < alpha <= pi/2: the printed factor, in the form that needs one
    # transcendental of an array instead of two (numpy's float64 sin is ~10x slower than tan).
    tan_phi = xp.tan(phi)
    wedge = xp.piecewise(
        alpha, alpha > 0.0,
        lambda alpha: 0.5 * width * (1.0 + tan_phi / xp.tan(alpha)),
        lambda alpha: 0.0 * alpha,  # the removable 0/0 at alpha = 0
    )
    front = wedge * (2.0 * z * cohesion * K_c + unit_weight * z * z * K_gamma)
    return (
        front
        + l0 * l0 * l0 * unit_weight / 3.0 * (0.5 * xp.pi - phi)
        + cohesion * l0 * l0 * (1.0 + xp.tan(0.25 * xp.pi + 0.5 * phi))
    )


def rolling_resistance(normal_load, rolling_coefficient):
    """Rolling resistance from tyre, bearing and motor friction, eq. (15).

    ``R_r = W c_f``.  The paper writes the level-ground vehicle weight W_v; the
    library takes the wheel's normal load everywhere (on a slope the caller passes
    W cos(theta) shares, decision D12).

    Parameters
    ----------
    normal_load : array_like
        Load on the wheel normal to the ground, W; loads <= 0 give zero. [N]
    rolling_coefficient : array_like
        Coefficient of rolling friction c_f (brakes released or engaged). [-]

    Returns
    -------
    float or ndarray
        Rolling resistance R_r. [N]
    """
    xp = namespace(normal_load, rolling_coefficient)
    return xp.maximum(xp.asarray(normal_load), 0.0) * xp.asarray(rolling_coefficient)


def gravitational_resistance(weight, slope):
    """Gravitational resistance on an incline, eq. (16): ``R_g = W_v sin(theta)``.

    Not part of a wheel's motion resistance: the paper (III.C) treats gravity as an
    external force of the vehicle dynamics.

    Parameters
    ----------
    weight : array_like
        Vehicle weight W_v (mass times gravity). [N]
    slope : array_like
        Incline theta, positive uphill. [rad]

    Returns
    -------
    float or ndarray
        Gravitational resistance, positive when it opposes uphill motion. [N]
    """
    xp = namespace(weight, slope)
    return xp.asarray(weight) * xp.sin(slope)
