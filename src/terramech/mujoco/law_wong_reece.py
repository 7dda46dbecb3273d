"""The 3-D host's compiled Wong–Reece wheel law: load, forces and sideways force at a given entry angle.

The planar kernel's transcription (:func:`terramech.sim.kernel.wr_nodes`, ``_wr_sums``,
``wr_state_parameters``) gives the normal load, thrust, resistance and torque of the
contact at the entry angle the wheel's sinkage sets (theta_1 = acos(1 - z / r): in a 3-D
engine the geometry gives the sinkage, so no root solve is needed); this module adds the
sideways force of :func:`terramech.lateral.wong_reece_lateral` (Ishigami et al. 2007,
decision D27) on the same two smoothstep Gauss–Legendre panels, in its order and names.
Tests hold it equal to ``tm.WongReeceResistance.evaluate(load, slip=, slip_angle=)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..sim.kernel import _WR_DU, _WR_U, MAX_NODES, N_WRF, WR_NQ, _wr_sigma, _wr_sums, wr_nodes, wr_state_parameters
from .law import relaxed_slip

__all__ = ["WR_FIELDS", "wr_row", "wong_reece_lateral_at", "wong_reece_law", "wong_reece_host_law", "new_field"]

#: Columns of a wheel's Wong–Reece row (WongReeceResistance attributes, then Hegedus's D1 and D2).
WR_FIELDS = ("a0", "a1", "rear_angle", "sinkage_exponent_slope", "lyasko", "grouser_factor", "D1", "D2")


def wr_row(model) -> np.ndarray:
    """A WongReeceResistance's options as the float row of :data:`WR_FIELDS`."""
    from ..lateral import hegedus_coefficients

    d1, d2 = hegedus_coefficients(model.soil.friction_angle)
    return np.array([model.a0, model.a1, model.rear_angle, model.sinkage_exponent_slope,
                     1.0 if model.lyasko else 0.0, model.grouser_factor, float(d1), float(d2)])


@njit(cache=True, error_model="numpy")
def wong_reece_lateral_at(t1, ratio, n, mult, k, c, tan_phi, K, gamma, r, b, theta2, lateral_ratio, s_y, d1, d2):
    """(lateral_force, aligning_moment) of a contact at entry angle t1 (terramech.lateral.wong_reece_lateral).

    ``lateral_ratio`` is v_y / (omega r) (its magnitude is rho |sin beta|), ``s_y`` the
    slip vector's lateral component that weights the sidewall (decision D26).
    """
    theta2 = max(theta2, -t1)
    tm = ratio * t1
    span_f, span_r = t1 - tm, tm - theta2
    cos1 = math.cos(t1)
    a = abs(lateral_ratio)
    sign = 1.0 if lateral_ratio > 0.0 else (-1.0 if lateral_ratio < 0.0 else 0.0)
    shear = 0.0
    moment = 0.0
    wall = 0.0
    for p in range(2):
        for i in range(WR_NQ):
            if p == 0:      # front panel from theta_1 down
                th = t1 - span_f * _WR_U[i]
                w = span_f * _WR_DU[i]
            else:           # rear panel from theta_2 up, the front law's stress at the mapped angle
                th = theta2 + span_r * _WR_U[i]
                w = span_r * _WR_DU[i]
            front = t1 - span_f * _WR_U[i]
            sigma = _wr_sigma(math.cos(front), t1, n, mult, r, k)
            j = r * a * (t1 - th)
            tau = (c + sigma * tan_phi) * -math.expm1(-j / K)
            d_shear = -sign * r * b * tau * w
            shear += d_shear
            moment += d_shear * r * math.sin(th)
            cos_t = math.cos(th)
            h = (cos_t - cos1) * r
            h = h if h > 0.0 else 0.0
            wall += d1 * (c * h + 0.5 * d2 * gamma * h * h) * (r - h * cos_t) * w
    return shear + s_y * wall, moment


@njit(cache=True, error_model="numpy")
def wong_reece_law(t1, slip_long, lateral_ratio, s_y, soil, diameter, width, grouser_height, wr, lateral, field):
    """(load, tractive, resistance, torque, lateral, moment, tractive at s = 1) of a contact at entry angle t1.

    ``soil`` is the host's soil row (k_c, k_phi, n, c, phi, gamma, K, ...), ``wr`` a row of
    :data:`WR_FIELDS`; ``slip_long`` the slip along the heading (V = v_x, decision D3).
    """
    k_c, k_phi, n0, c, phi, gamma, K = soil[0], soil[1], soil[2], soil[3], soil[4], soil[5], soil[6]
    r = 0.5 * diameter
    r_s = r + wr[5] * grouser_height
    k = k_c / width + k_phi
    tan_phi = math.tan(phi)
    if not t1 > 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    rho, ratio, n, mult = wr_state_parameters(slip_long, n0, wr[3], wr[4] > 0.5, wr[0], wr[1])
    count = wr_nodes(t1, rho, ratio, n, mult, k, c, tan_phi, r, wr[2], K, r_s, field)
    load, tractive, resistance, torque = _wr_sums(field, count, t1, rho, r, r_s, K, width, False)
    rho1, ratio1, n1, mult1 = wr_state_parameters(1.0, n0, wr[3], wr[4] > 0.5, wr[0], wr[1])
    count1 = wr_nodes(t1, rho1, ratio1, n1, mult1, k, c, tan_phi, r, wr[2], K, r_s, field)
    most = _wr_sums(field, count1, t1, rho1, r, r_s, K, width, False)[1]
    side, moment = 0.0, 0.0
    if lateral:
        side, moment = wong_reece_lateral_at(t1, ratio, n, mult, k, c, tan_phi, K, gamma, r, width, wr[2],
                                             lateral_ratio, s_y, wr[6], wr[7])
    return load, tractive, resistance, torque, side, moment, most


def new_field():
    """A node field for :func:`wong_reece_law` (the kernel's layout)."""
    return np.zeros((N_WRF, MAX_NODES))


@njit(cache=True, error_model="numpy")
def wong_reece_host_law(sinkage, sinkage_rate, rim_speed, v_x, v_y, slip_x, slip_y, dt, soil, wheel, wr, lateral,
                        field, out):
    """One wheel by the Wong–Reece model in the host; ``out`` as :func:`terramech.mujoco.law.wheel_law`'s.

    The entry angle is the sinkage's, theta_1 = 2 asin(sqrt(z / D)); the relaxed slip
    vector is that of the white paper model's law, read as the model's slip (its first
    component, clipped to [-1, 1]) and v_y / (omega r) of the lateral shear (-s_y driven,
    -s_y / (1 + s) braked): exact in steady motion along the heading and for a driven
    wheel; for a braked wheel at a slip angle the slip is the |v|-normalised one.  The damper (decision D28) adds to the
    normal force; the stresses are those of the contact at the sinkage.  Returns
    (driving torque about the axle, aligning moment).
    """
    diameter, width = wheel[0], wheel[1]
    r = 0.5 * diameter
    z = sinkage if sinkage > 0.0 else 0.0
    ratio_zd = z / diameter
    t1 = 2.0 * math.asin(math.sqrt(ratio_zd if ratio_zd < 0.5 else 0.5))      # at most pi/2: to the axle
    speed = math.sqrt(v_x * v_x + v_y * v_y)
    scale = abs(rim_speed) if abs(rim_speed) > speed else speed
    sigma = r * t1 if r * t1 > wheel[8] else wheel[8]
    slip_x = relaxed_slip(slip_x, rim_speed - v_x, scale, sigma, dt)
    slip_y = relaxed_slip(slip_y, -v_y, scale, sigma, dt) if lateral else 0.0
    # the relaxed slip vector read as the model's inputs: its first component is the slip (exactly, at beta = 0),
    # and v_y / (omega r) = -s_y driven (the scale is omega r) or -s_y / (1 + s) braked (u / |v| = 1 + s)
    slip_long = -1.0 if slip_x < -1.0 else (1.0 if slip_x > 1.0 else slip_x)
    rim_share = 1.0 + slip_long if slip_long < 0.0 else 1.0
    lateral_ratio = -slip_y / (rim_share if rim_share > 1e-12 else 1e-12)
    load, tractive, resistance, torque, side, moment, most = wong_reece_law(
        t1, slip_long, lateral_ratio, slip_y, soil, diameter, width, wheel[4], wr, lateral, field)
    normal = load
    if load > 0.0:
        stiffness = 0.5 * (2.0 * soil[2] + 1.0) * load / z
        normal = load + 2.0 * wheel[6] * math.sqrt(stiffness * wheel[7]) * sinkage_rate
        normal = normal if normal > 0.0 else 0.0
    out[0] = normal
    out[1] = r * (1.0 - math.cos(t1))
    out[2] = tractive
    out[3] = resistance + wheel[2] * normal        # plus rolling friction (as the planar kernel, decision D22)
    out[4] = side
    out[5] = most
    out[6] = r * t1
    out[7] = slip_x
    out[8] = slip_y
    return torque, moment
