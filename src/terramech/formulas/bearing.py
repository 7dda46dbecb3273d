"""Terzaghi bearing capacity and the soil-deformation moduli of the bulldozing model.

White paper eqs. (11)–(14) and (20)–(21).  Sources: Terzaghi, *Theoretical Soil
Mechanics* (1943); Coduto, *Foundation Design* (2nd ed., 2001) for the closed form
of N_gamma, eq. (14); Bekker (1969) for K_c and K_gamma.
"""

from __future__ import annotations

from ._xp import namespace

__all__ = [
    "bearing_capacity_factor_q",
    "bearing_capacity_factor_c",
    "bearing_capacity_factor_gamma",
    "cohesive_deformation_modulus",
    "density_deformation_modulus",
    "safe_load",
]


def _exponent(xp, phi):
    # (3 pi / 2 - phi) tan(phi), the exponent of eq. (12)
    return (1.5 * xp.pi - phi) * xp.tan(phi)


def bearing_capacity_factor_q(friction_angle):
    """Terzaghi's bearing capacity factor N_q, eq. (12).

    ``N_q = exp((3 pi/2 - phi) tan(phi)) / (2 cos**2(pi/4 + phi/2))``.  N_q = 1 at phi = 0;
    32.23 at phi = 33 deg (white paper Table 1).

    Parameters
    ----------
    friction_angle : array_like
        Angle of internal friction, phi, in [0, pi/2). [rad]

    Returns
    -------
    float or ndarray
        N_q. [-]
    """
    xp = namespace(friction_angle)
    phi = xp.asarray(friction_angle)
    c = xp.cos(0.25 * xp.pi + 0.5 * phi)
    return xp.exp(_exponent(xp, phi)) / (2.0 * c * c)


def bearing_capacity_factor_c(friction_angle, N_q=None):
    """Terzaghi's cohesion bearing capacity factor N_c, eq. (13).

    ``N_c = (N_q - 1) / tan(phi)``.  At phi = 0 eq. (13) is 0/0; the exact limit
    3 pi/2 + 1 is used (decision D9).  N_q - 1 is evaluated without cancellation as
    ``(expm1(a) + sin(phi)) / (1 - sin(phi))``, which equals eq. (12) minus one
    because 2 cos**2(pi/4 + phi/2) = 1 - sin(phi).

    Parameters
    ----------
    friction_angle : array_like
        Angle of internal friction, phi, in [0, pi/2). [rad]
    N_q : array_like, optional
        An explicit N_q instead of eq. (12); then phi must be > 0 (the phi = 0 limit
        above is that of eq. 12). [-]

    Returns
    -------
    float or ndarray
        N_c. [-]
    """
    xp = namespace(friction_angle) if N_q is None else namespace(friction_angle, N_q)
    phi = xp.asarray(friction_angle)
    tan_phi = xp.tan(phi)
    if N_q is None:
        s = xp.sin(phi)
        nq_minus_1 = (xp.expm1(_exponent(xp, phi)) + s) / (1.0 - s)
    else:
        nq_minus_1 = xp.asarray(N_q) - 1.0
    frictional = tan_phi > 0.0
    return xp.where(frictional, nq_minus_1 / xp.where(frictional, tan_phi, 1.0), 1.5 * xp.pi + 1.0)


def bearing_capacity_factor_gamma(friction_angle, N_q=None):
    """Bearing capacity factor N_gamma, eq. (14) (Coduto's closed form).

    ``N_gamma = 2 (N_q + 1) tan(phi) / (1 + 0.4 sin(4 phi))``.  A fit to Terzaghi's
    tabulated values, a few per cent above them at lunar friction angles; used
    because it is the paper's (decision D10).

    Parameters
    ----------
    friction_angle : array_like
        Angle of internal friction, phi, in [0, pi/2). [rad]
    N_q : array_like, optional
        An explicit N_q instead of eq. (12). [-]

    Returns
    -------
    float or ndarray
        N_gamma. [-]
    """
    xp = namespace(friction_angle) if N_q is None else namespace(friction_angle, N_q)
    phi = xp.asarray(friction_angle)
    n_q = bearing_capacity_factor_q(phi) if N_q is None else xp.asarray(N_q)
    return 2.0 * (n_q + 1.0) * xp.tan(phi) / (1.0 + 0.4 * xp.sin(4.0 * phi))


def cohesive_deformation_modulus(friction_angle, N_c=None):
    """Cohesive modulus of soil deformation K_c, eq. (20).

    ``K_c = (N_c - tan(phi)) cos**2(phi)``; 33.37 at phi = 33 deg (Table 1).

    Parameters
    ----------
    friction_angle : array_like
        Angle of internal friction, phi. [rad]
    N_c : array_like, optional
        Cohesion bearing capacity factor; eq. (13) of ``friction_angle`` if omitted. [-]

    Returns
    -------
    float or ndarray
        K_c. [-]
    """
    if N_c is None:
        N_c = bearing_capacity_factor_c(friction_angle)
    xp = namespace(friction_angle, N_c)
    phi = xp.asarray(friction_angle)
    c = xp.cos(phi)
    return (xp.asarray(N_c) - xp.tan(phi)) * c * c


def density_deformation_modulus(friction_angle, N_gamma=None, N_q=None):
    """Density modulus of soil deformation K_gamma, eq. (21).

    ``K_gamma = (2 N_gamma / tan(phi) + 1) cos**2(phi)``; 72.77 at phi = 33 deg.

    Without an explicit ``N_gamma``, eq. (14) is substituted, which cancels the
    division: ``2 N_gamma / tan(phi) = 4 (N_q + 1) / (1 + 0.4 sin(4 phi))``; at phi = 0
    this gives the exact limit K_gamma = 9 (decision D9).

    Parameters
    ----------
    friction_angle : array_like
        Angle of internal friction, phi. [rad]; > 0 when ``N_gamma`` is given.
    N_gamma : array_like, optional
        Density bearing capacity factor; eq. (14) of ``friction_angle`` if omitted. [-]
    N_q : array_like, optional
        An explicit N_q for eq. (14) when ``N_gamma`` is omitted; eq. (12) if omitted. [-]

    Returns
    -------
    float or ndarray
        K_gamma. [-]
    """
    xp = namespace(*(v for v in (friction_angle, N_gamma, N_q) if v is not None))
    phi = xp.asarray(friction_angle)
    if N_gamma is None:
        n_q = bearing_capacity_factor_q(phi) if N_q is None else xp.asarray(N_q)
        ratio = 4.0 * (n_q + 1.0) / (1.0 + 0.4 * xp.sin(4.0 * phi))
    else:
        ratio = 2.0 * xp.asarray(N_gamma) / xp.tan(phi)
    c = xp.cos(phi)
    return (ratio + 1.0) * c * c


def safe_load(contact_area, sinkage, width, cohesion, unit_weight, N_c, N_q, N_gamma):
    """Safe wheel load from Terzaghi's bearing capacity, eq. (11).

    ``W_s = A (c N_c + gamma z N_q + gamma b N_gamma / 2)``.  The footing width is the
    wheel width b, as printed (decision D11: Terzaghi's footing width is the smaller
    contact dimension, which for a long narrow patch would be b anyway but for the
    LRV is the contact length).

    Parameters
    ----------
    contact_area : array_like
        Contact area A = b l. [m^2]
    sinkage : array_like
        Wheel sinkage z. [m]
    width : array_like
        Wheel width, b. [m]
    cohesion : array_like
        Soil cohesion, c. [Pa]
    unit_weight : array_like
        Soil weight density, gamma. [N/m^3]
    N_c, N_q, N_gamma : array_like
        Terzaghi bearing capacity factors, eqs. (12)–(14). [-]

    Returns
    -------
    float or ndarray
        Safe load W_s. [N]
    """
    xp = namespace(contact_area, sinkage, width, cohesion, unit_weight, N_c, N_q, N_gamma)
    cohesion, unit_weight = xp.asarray(cohesion), xp.asarray(unit_weight)
    N_c, N_q, N_gamma = xp.asarray(N_c), xp.asarray(N_q), xp.asarray(N_gamma)
    bearing = cohesion * N_c + unit_weight * (xp.asarray(sinkage) * N_q + 0.5 * xp.asarray(width) * N_gamma)
    return xp.asarray(contact_area) * bearing
