"""The compiled wheel law of the 3-D host: one wheel's load, slip and forces from its contact state.

The white paper's pipeline (eqs. 7-27) is :func:`terramech.sim.kernel.wheel_forces` (its form with the
soil's tangents given, ``_wheel_forces``), the
planar kernel's own transcription, called here unchanged; this module adds only what a
3-D engine needs around it, in the order and with the names of
:mod:`terramech.formulas.lateral`:

* :func:`static_load`, the inverse of eq. (8): the load that sinks the wheel by z;
* :func:`relaxed_slip`, the relaxed slip vector sigma ds/dt + max(|u|, |v|) s = (u - v_x, -v_y),
  integrated exactly over a step with u and v held (decision D28);
* :func:`shared_thrust` and :func:`sidewall_blade`: decisions D25 and D26.

Tests hold every function equal to :mod:`terramech.formulas` on random inputs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..sim.kernel import _wheel_forces, shear_factor

__all__ = ["SOIL_FIELDS", "WHEEL_FIELDS", "OUT_FIELDS", "static_load", "relaxed_slip", "shared_thrust",
           "sidewall_blade", "wheel_law", "soil_row"]

#: Columns of a wheel's soil row: SoilParameter attribute names, then three constant tangents of phi.
SOIL_FIELDS = ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus", "N_q", "N_c",
               "N_gamma", "K_c", "K_gamma", "tan_phi", "tan_rupture", "tan_passive")
#: Columns of a wheel's parameter row: WheelParameter values, then the host's per-wheel constants.
WHEEL_FIELDS = ("diameter", "width", "rolling_coefficient", "grouser_count", "grouser_height", "leading",
                "damping_ratio", "mass_share", "relaxation_floor")
#: What :func:`wheel_law` writes per wheel.
OUT_FIELDS = ("normal_load", "sinkage", "tractive_force", "resistance", "lateral_force", "max_tractive_force",
              "contact_length", "slip_x", "slip_y")
N_OUT = len(OUT_FIELDS)


def soil_row(soil) -> np.ndarray:
    """A SoilParameter as the float row of :data:`SOIL_FIELDS` (the tangents as the planar kernel computes them)."""
    phi = soil.friction_angle
    return np.array([float(getattr(soil, name)) for name in SOIL_FIELDS[:12]]
                    + [math.tan(phi), math.tan(0.25 * math.pi - 0.5 * phi), math.tan(0.25 * math.pi + 0.5 * phi)])


@njit(cache=True, error_model="numpy")
def static_load(sinkage, diameter, width, k_c, k_phi, n):
    """Inverse of eq. (8): W = (3 - n)(k_c + b k_phi) sqrt(D) z**((2n + 1)/2) / 3; 0 for z <= 0. [N]"""
    if sinkage <= 0.0:
        return 0.0
    return (3.0 - n) * (k_c + width * k_phi) * math.sqrt(diameter) * sinkage ** (0.5 * (2.0 * n + 1.0)) / 3.0


@njit(cache=True, error_model="numpy")
def relaxed_slip(slip, rate, scale, length, dt):
    """One step of sigma ds/dt + scale s = rate, exactly for rate and scale held over dt.

    ``s + (rate - scale s) (dt / sigma) (1 - exp(-x)) / x`` with x = scale dt / sigma; the
    factor (1 - exp(-x)) / x is 1 at x = 0 (a standing wheel integrates its slip
    displacement) and is evaluated without cancellation.  Its steady state is rate / scale.
    """
    x = scale * dt / length
    factor = -math.expm1(-x) / x if x > 1e-8 else 1.0 - 0.5 * x
    return slip + (rate - scale * slip) * (dt / length) * factor


@njit(cache=True, error_model="numpy")
def shared_thrust(ideal, slip_x, slip_y, contact_length, shear_modulus):
    """(H_x, H_y): eq. (23)'s bracket at the slip vector's magnitude, along it (formulas.lateral, D25). [N]"""
    magnitude = math.sqrt(slip_x * slip_x + slip_y * slip_y)
    total = ideal * shear_factor(magnitude, contact_length, shear_modulus)
    share = total / magnitude if magnitude > 0.0 else 0.0
    return share * slip_x, share * slip_y


@njit(cache=True, error_model="numpy")
def sidewall_blade(sinkage, contact_length, rupture_length, cohesion, friction_angle, unit_weight, K_c, K_gamma,
                   tan_passive=np.nan):
    """Eq. (17) at alpha = pi/2 for the wheel's side, width l (formulas.lateral.sidewall_bulldozing / |s_y|). [N]

    ``tan_passive`` is tan(pi/4 + phi/2), computed here when not given.
    """
    z = sinkage if sinkage > 0.0 else 0.0
    l0 = rupture_length
    passive = tan_passive if tan_passive == tan_passive else math.tan(0.25 * math.pi + 0.5 * friction_angle)
    return (0.5 * contact_length * (2.0 * z * cohesion * K_c + unit_weight * z * z * K_gamma)
            + l0 * l0 * l0 * unit_weight / 3.0 * (0.5 * math.pi - friction_angle)
            + cohesion * l0 * l0 * (1.0 + passive))


@njit(cache=True, error_model="numpy")
def wheel_law(sinkage, sinkage_rate, rim_speed, v_x, v_y, slip_x, slip_y, dt, soil, wheel, lateral, out):
    """One wheel: load from sinkage (eq. 8 inverted, plus a damper), relaxed slip, forces; into ``out``.

    ``soil`` and ``wheel`` are rows of :data:`SOIL_FIELDS` and :data:`WHEEL_FIELDS`;
    ``out`` receives :data:`OUT_FIELDS`.  The damper is c = 2 zeta sqrt(k m) on the
    tangent stiffness k = dW/dz = (2n + 1)/2 W / z of eq. (8) and the wheel's share m of
    its vehicle's mass (decision D28); the load never pulls (W >= 0).
    """
    k_c, k_phi, n, c, phi, gamma, K = soil[0], soil[1], soil[2], soil[3], soil[4], soil[5], soil[6]
    diameter, width = wheel[0], wheel[1]
    # load: the inverse of eq. (8), damped on the soil's tangent stiffness
    load = static_load(sinkage, diameter, width, k_c, k_phi, n)
    if load > 0.0:
        stiffness = 0.5 * (2.0 * n + 1.0) * load / sinkage
        load += 2.0 * wheel[6] * math.sqrt(stiffness * wheel[7]) * sinkage_rate
        if load < 0.0:
            load = 0.0
    z, length, _, _, _, total, ideal, most, _, _, _ = _wheel_forces(
        load, diameter, width, wheel[2], wheel[3], wheel[4], wheel[5] > 0.5, k_c, k_phi, n, c, phi, gamma, K,
        soil[7], soil[8], soil[9], soil[10], soil[11], soil[12], soil[13], soil[14])
    # relaxed slip vector over the contact length (floored: a wheel off the ground keeps a lag)
    sigma = length if length > wheel[8] else wheel[8]
    speed = math.sqrt(v_x * v_x + v_y * v_y)
    scale = abs(rim_speed) if abs(rim_speed) > speed else speed
    slip_x = relaxed_slip(slip_x, rim_speed - v_x, scale, sigma, dt)
    if lateral:
        slip_y = relaxed_slip(slip_y, -v_y, scale, sigma, dt)
        h_x, h_y = shared_thrust(ideal, slip_x, slip_y, length, K)
        t = soil[13]
        side = sidewall_blade(z, length, z * t * t, c, phi, gamma, soil[10], soil[11], soil[14]) * slip_y
    else:
        slip_y = 0.0
        h_x = ideal * shear_factor(slip_x, length, K)
        h_y = 0.0
        side = 0.0
    out[0] = load
    out[1] = z
    out[2] = h_x
    out[3] = total
    out[4] = h_y + side
    out[5] = most
    out[6] = length
    out[7] = slip_x
    out[8] = slip_y
