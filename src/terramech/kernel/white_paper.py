"""The white paper's wheel law (eqs. 7-27) on floats, and its part in the implicit step.

A scalar transcription of :mod:`terramech.formulas` in the same operation order and
with the same names, held equal to ``WheelResistance.evaluate`` (through
``terramech.resistance.evaluate_forces``) by the tests.

The step's law (:func:`at_step_start`, :func:`linearised`, :func:`forces`) is what
:func:`terramech.kernel.step.advance` calls for a rover on this model: the soil's answer
at the step's load, then the thrust H(s) of eq. (23)/(26) and its slope at every Newton
iterate, then the forces of the new state.
"""

from __future__ import annotations

import math

from . import layout as L
from ._cache import inlined, jit
from .slip import sign

__all__ = ["shear_factor", "bracket_and_slope", "wheel_forces", "at_step_start", "linearised", "forces"]

SERIES_BELOW = 1e-2         # as terramech.formulas.traction: the bracket's series below x = 1e-2
SLOPE_SERIES_BELOW = 0.05   # the slope's series below x = 0.05, where its closed form cancels

# a wheel's law state within a step, LW[w, :]
LW_IDEAL, LW_LENGTH, LW_SHEAR = range(3)


@jit
def shear_factor(slip, contact_length, shear_modulus):
    """The slip bracket of eqs. (23)/(26), odd in slip: terramech.formulas.shear_displacement_factor."""
    x = abs(slip) * contact_length / shear_modulus
    if x >= SERIES_BELOW:
        bracket = 1.0 + math.expm1(-x) / x
    else:
        bracket = x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x / 720.0))))
    return sign(slip) * bracket


@jit
def bracket_and_slope(x):
    """Eq. (23)'s bracket 1 - (1 - exp(-x)) / x at x = |s| l / K, and its slope d/dx, sharing one expm1.

    The bracket as :func:`terramech.formulas.shear_displacement_factor` (its series below
    x = 1e-2); the slope (1 - (1 + x) exp(-x)) / x**2 as ``dynamics._shear_factor_slope``
    (its series 1/2 - x/3 + x**2/8 - x**3/30 below x = 0.05, where the closed form cancels).
    """
    e = math.expm1(-x) if x >= SERIES_BELOW else 0.0
    if x >= SERIES_BELOW:
        bracket = 1.0 + e / x
    else:
        bracket = x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x / 720.0))))
    if x >= SLOPE_SERIES_BELOW:
        slope = (-e - x * math.exp(-x)) / (x * x)
    else:
        slope = 0.5 - x * (1.0 / 3.0 - x * (1.0 / 8.0 - x / 30.0))
    return bracket, slope


@jit
def wheel_forces(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                 k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma, K_c,
                 K_gamma):
    """One wheel on one soil at one load: the pipeline of ``WheelResistance.evaluate`` on floats.

    Returns (sinkage, contact_length, compression, bulldozing, rolling, total_resistance,
    ideal_tractive_force, max_tractive_force, safe_load, contact_angle, grousers_in_contact).
    """
    return soil_answer(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                       k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma,
                       K_c, K_gamma, math.tan(friction_angle), math.tan(0.25 * math.pi - 0.5 * friction_angle),
                       math.tan(0.25 * math.pi + 0.5 * friction_angle))


@inlined
def soil_answer(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma, K_c,
                K_gamma, tan_phi, tan_rupture, tan_passive):
    """:func:`wheel_forces` with the soil's constant tangents given (the kernel computes them once a zone)."""
    load = normal_load if normal_load >= 0.0 else 0.0
    # eq. (8)
    base = 3.0 * load / ((3.0 - n) * (k_c + width * k_phi) * math.sqrt(diameter))
    z = base ** (2.0 / (2.0 * n + 1.0))
    # eqs. (18), (24), A = b l
    ratio = 2.0 * z / diameter
    ratio = 0.0 if ratio < 0.0 else (1.0 if ratio > 1.0 else ratio)
    alpha = math.acos(1.0 - ratio)
    length = 0.5 * diameter * alpha
    area = length * width
    # eq. (11)
    bearing = cohesion * N_c + unit_weight * (z * N_q + 0.5 * width * N_gamma)
    safe = area * bearing
    # eq. (19)
    t = tan_rupture
    zz = z if z >= 0.0 else 0.0
    l0 = zz * t * t
    # eq. (27)
    n_g = grouser_count * length / (math.pi * diameter)
    # eq. (7)
    n1 = n + 1.0
    compression = (k_c + width * k_phi) * zz ** n1 / n1
    # eq. (17), leading wheels only
    if leading:
        wedge = 0.5 * width * (1.0 + tan_phi / math.tan(alpha)) if alpha > 0.0 else 0.0 * alpha
        front = wedge * (2.0 * zz * cohesion * K_c + unit_weight * zz * zz * K_gamma)
        bulldozing = (front + l0 * l0 * l0 * unit_weight / 3.0 * (0.5 * math.pi - friction_angle)
                      + cohesion * l0 * l0 * (1.0 + tan_passive))
    else:
        bulldozing = 0.0 * z
    # eq. (15)
    rolling = load * rolling_coefficient
    total = compression + bulldozing + rolling
    # eqs. (25) / (26)
    if grouser_height > 0.0:
        h_ratio = grouser_height / width
        side = 0.64 * h_ratio * math.atan2(width, grouser_height)
        ideal = area * cohesion * (1.0 + 2.0 * h_ratio * n_g) + load * tan_phi * (1.0 + side)
    else:
        ideal = area * cohesion + load * tan_phi
    most = ideal * shear_factor(1.0, length, shear_modulus)
    return z, length, compression, bulldozing, rolling, total, ideal, most, safe, alpha, n_g


# --------------------------------------------------------------------------- the law in the implicit step


@inlined
def at_step_start(b, w, axle, last_axle, load, v, om, floor, coefficient, leading, rp, wp, soil, zone, aw, ch,
                  lw, field):
    """The soil's answer at the step's load (eqs. 7-27) into ``ch[w]``, and the wheel's law state into ``lw[w]``.

    Both end axles' bulldozing is computed as if leading (decision D13): the step decides
    the direction, and with it which one leads (``C_AHEAD`` / ``C_BEHIND``).  ``zone`` is
    the soil zone under the wheel.  (``v``, ``om``, ``floor``, ``aw`` and ``field`` are
    for the Wong-Reece law, which shares this signature; this one does not need them.)
    """
    z, length, comp, bull, roll, _total, ideal, most, safe, _alpha, _n_g = soil_answer(
        load, wp[b, w, L.W_DIAMETER], wp[b, w, L.W_WIDTH], coefficient, wp[b, w, L.W_GROUSERS],
        wp[b, w, L.W_GROUSER_HEIGHT], leading, soil[b, zone, L.S_KC], soil[b, zone, L.S_KPHI],
        soil[b, zone, L.S_N], soil[b, zone, L.S_C], soil[b, zone, L.S_PHI], soil[b, zone, L.S_GAMMA],
        soil[b, zone, L.S_K], soil[b, zone, L.S_NQ], soil[b, zone, L.S_NC], soil[b, zone, L.S_NGAMMA],
        soil[b, zone, L.S_KCB], soil[b, zone, L.S_KGAMMA], soil[b, zone, L.S_TAN_PHI],
        soil[b, zone, L.S_TAN_RUPTURE], soil[b, zone, L.S_TAN_PASSIVE])
    ch[w, L.C_LOAD] = load
    ch[w, L.C_SINKAGE] = z
    ch[w, L.C_COMPRESSION] = comp
    ch[w, L.C_BULLDOZING] = bull
    ch[w, L.C_ROLLING] = roll
    ch[w, L.C_AHEAD] = comp + (bull if axle == last_axle else 0.0) + roll
    ch[w, L.C_BEHIND] = comp + (bull if axle == 0 else 0.0) + roll
    ch[w, L.C_MAX_THRUST] = most
    ch[w, L.C_SAFE_LOAD] = safe
    ch[w, L.C_OVERLOADED] = 1.0 if load > safe else 0.0
    ch[w, L.C_IDEAL] = ideal
    ch[w, L.C_LENGTH] = length
    lw[w, LW_IDEAL] = ideal
    lw[w, LW_LENGTH] = length
    lw[w, LW_SHEAR] = soil[b, zone, L.S_K]


@inlined
def linearised(lw, field, w, s, ds_du, ds_dv, r):
    """H(s) of eq. (23)/(26) and the torque r H at a Newton iterate, with their slopes in (omega, V).

    ``state`` is the wheel's ``lw`` row; ``ds_du`` and ``ds_dv`` the slip's derivatives
    in the rim speed u = omega r and in V.  Returns (thrust, dH/domega / r, dH/dV,
    torque, dT/domega / r, dT/dV) as the step's Newton solve takes them.
    """
    ideal = lw[w, LW_IDEAL]
    length = lw[w, LW_LENGTH]
    shear = lw[w, LW_SHEAR]
    bracket, factor_slope = bracket_and_slope(abs(s) * length / shear)
    thrust = ideal * (sign(s) * bracket)
    slope_h = ideal * factor_slope * (length / shear)
    aa = slope_h * ds_du * r
    cc = -slope_h * ds_dv
    return thrust, aa, cc, r * thrust, r * aa, r * cc


@inlined
def forces(lw, field, w, s, r, om, v):
    """The new state's thrust, soil torque and slip power H (omega r - V) at slip s."""
    thrust = lw[w, LW_IDEAL] * shear_factor(s, lw[w, LW_LENGTH], lw[w, LW_SHEAR])
    return thrust, r * thrust, thrust * (om * r - v)
