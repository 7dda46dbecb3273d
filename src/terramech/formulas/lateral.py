"""Sideways force of the white paper's wheel model (beyond the paper, decisions D24 to D27).

The paper's model is planar: it has no force across the wheel.  A wheel whose travel
makes a slip angle beta = atan2(v_lateral, |v_longitudinal|) with its heading gets,
in this extension,

* a shared Mohr–Coulomb limit: the soil's thrust capacity of eq. (25), or eq. (26)'s
  first bracket with grousers, is one limit for both directions; it is mobilised by
  eq. (23)'s Janosi–Hanamoto bracket at the magnitude of the slip *vector* and points
  along the slip velocity of the rim (decision D25);
* sidewall bulldozing: eq. (17) with eqs. (18)-(21) applied to the side of the wheel
  (a vertical blade, alpha = pi/2, as wide as the contact length l of eq. (24) and as
  deep as the sinkage z), weighted by the lateral slip |s_y| (decision D26).

The slip s keeps its meaning of eq. (22) with decision D3, with V the wheel's travel
speed |v| (decision D24, the convention of the measured slip-angle data).  With
beta = 0 the slip vector is exactly (s, 0).
"""

from __future__ import annotations

from ._xp import namespace
from .traction import shear_displacement_factor

__all__ = ["slip_vector", "longitudinal_slip", "shared_tractive_force", "sidewall_bulldozing"]


def slip_vector(slip, slip_angle):
    """The rim's slip velocity over the ground in the wheel's frame, as a ratio (decision D24).

    ``(u - v_x, -v_y) / max(u, |v|)`` with u = omega r the rim speed and
    (v_x, v_y) = |v| (cos beta, sin beta) the wheel's travel velocity, written in s and
    beta: driving (s >= 0, u = 1, |v| = 1 - s): ``(s + (1 - s) 2 sin(beta/2)**2, -(1 - s) sin beta)``;
    braked (s < 0, |v| = 1, u = 1 + s): ``(s + 2 sin(beta/2)**2, -sin beta)``
    (1 - cos beta written as 2 sin(beta/2)**2: no cancellation, and exactly (s, 0) at beta = 0).

    Parameters
    ----------
    slip : array_like
        Slip s in [-1, 1], eq. (22) with decision D3, V the travel speed |v|. [-]
    slip_angle : array_like
        beta = atan2(v_lateral, |v_longitudinal|) in [-pi/2, pi/2]. [rad]

    Returns
    -------
    tuple
        (s_x, s_y): along the heading (positive: the rim outruns the ground) and across
        it (negative for a wheel moving to its left, beta > 0). [-]
    """
    xp = namespace(slip, slip_angle)
    s = xp.asarray(slip)
    beta = xp.asarray(slip_angle)
    half = xp.sin(0.5 * beta)
    versine = 2.0 * half * half                          # 1 - cos(beta)
    travel = xp.where(s >= 0.0, 1.0 - s, 1.0)            # |v| over the larger of u and |v|
    return s + travel * versine, -travel * xp.sin(beta)


def longitudinal_slip(slip, slip_angle):
    """Slip of eq. (22) / decision D3 with V = v_x, the travel speed along the heading (decision D27). [-]

    From u = omega r and v_x = |v| cos beta in the units of :func:`slip_vector`: driving,
    ``s + (1 - s) 2 sin(beta/2)**2``; braked, ``(s + 2 sin(beta/2)**2) / max(1 + s, cos beta)``
    (a braked wheel at a slip angle is driven along its heading once omega r > v_x);
    0 where u = v_x = 0.  Exactly s at beta = 0.
    """
    xp = namespace(slip, slip_angle)
    s = xp.asarray(slip)
    beta = xp.asarray(slip_angle)
    half = xp.sin(0.5 * beta)
    versine = 2.0 * half * half
    scale = xp.maximum(1.0 + s, xp.cos(beta))
    # (s + versine) is u - v_x, which loses its digits when both are tiny: the ratio is in [-1, 1] exactly,
    # and the clip keeps rounding there
    braked = xp.minimum(xp.maximum((s + versine) / xp.where(scale > 0.0, scale, 1.0), -1.0), 1.0)
    return xp.where(s >= 0.0, s + (1.0 - s) * versine, xp.where(scale > 0.0, braked, 0.0 * s))


def shared_tractive_force(ideal_tractive_force, slip, slip_angle, contact_length, shear_modulus):
    """Thrust along and across the wheel from one shared Mohr–Coulomb limit (decision D25).

    ``H = H_ideal f(|s_vec|)`` with f eq. (23)'s bracket (Janosi & Hanamoto 1961) at the
    shear displacement |s_vec| l, split along the slip vector of :func:`slip_vector`:
    ``(H_x, H_y) = H (s_x, s_y) / |s_vec|``.  So H_x**2 + H_y**2 <= H_ideal**2 (the
    Mohr–Coulomb limit c A + W tan(phi) of eq. 25, or eq. 26's first bracket, is shared).

    Parameters
    ----------
    ideal_tractive_force : array_like
        H_ideal, eq. (25) or eq. (26)'s first bracket. [N]
    slip : array_like
        Slip s in [-1, 1]. [-]
    slip_angle : array_like
        beta in [-pi/2, pi/2]. [rad]
    contact_length : array_like
        Contact length l, eq. (24). [m]
    shear_modulus : array_like
        K of eq. (23). [m]

    Returns
    -------
    tuple
        (tractive_force, lateral_shear_force), positive forward and to the wheel's left. [N]
    """
    xp = namespace(ideal_tractive_force, slip, slip_angle, contact_length, shear_modulus)
    s_x, s_y = slip_vector(slip, slip_angle)
    magnitude = xp.sqrt(s_x * s_x + s_y * s_y)
    total = xp.asarray(ideal_tractive_force) * shear_displacement_factor(magnitude, contact_length, shear_modulus)
    share = total / xp.where(magnitude > 0.0, magnitude, 1.0)   # total is 0 where the magnitude is
    return share * s_x, share * s_y


def sidewall_bulldozing(sinkage, contact_length, rupture_length, cohesion, friction_angle, unit_weight, K_c,
                        K_gamma, lateral_slip):
    """Bulldozing of the wheel's side moving across the soil: eq. (17) on the side (decision D26).

    ``R_side = R_b(z, alpha = pi/2, l_0, width = l) |s_y|``: eq. (17) for a vertical
    blade (the wheel's side) as wide as the contact length l (eq. 24) and as deep as the
    sinkage z (eq. 8), with l_0 of eq. (19) and K_c, K_gamma of eqs. (20)-(21),
    weighted by the lateral slip |s_y| = |v_y| / max(omega r, |v|) of :func:`slip_vector`,
    the share of the wheel's speed scale that is sideways (sin beta for a braked or
    free-rolling wheel, (1 - s) sin beta for a driven one).  With alpha = pi/2
    eq. (17)'s wedge factor b sin(alpha + phi) / (2 sin alpha cos phi) is b / 2.

    Parameters
    ----------
    sinkage : array_like
        z, eq. (8). [m]
    contact_length : array_like
        l, eq. (24). [m]
    rupture_length : array_like
        l_0, eq. (19). [m]
    cohesion, friction_angle, unit_weight, K_c, K_gamma : array_like
        c [Pa], phi [rad], gamma [N/m^3], eqs. (20)-(21) [-].
    lateral_slip : array_like
        s_y of :func:`slip_vector`, in [-1, 1]; negative for a wheel moving to its left. [-]

    Returns
    -------
    float or ndarray
        The side's bulldozing force, signed against the lateral travel (negative for beta > 0). [N]
    """
    xp = namespace(sinkage, contact_length, rupture_length, cohesion, friction_angle, unit_weight, K_c, K_gamma,
                   lateral_slip)
    z = xp.maximum(xp.asarray(sinkage), 0.0)
    l0, phi = xp.asarray(rupture_length), xp.asarray(friction_angle)
    c, gamma = xp.asarray(cohesion), xp.asarray(unit_weight)
    # eq. (17) at alpha = pi/2: the wedge factor (b / 2)(1 + tan(phi) / tan(alpha)) is b / 2 exactly, b -> l
    blade = (0.5 * xp.asarray(contact_length) * (2.0 * z * c * xp.asarray(K_c) + gamma * z * z * xp.asarray(K_gamma))
             + l0 * l0 * l0 * gamma / 3.0 * (0.5 * xp.pi - phi)
             + c * l0 * l0 * (1.0 + xp.tan(0.25 * xp.pi + 0.5 * phi)))
    return blade * xp.asarray(lateral_slip)
