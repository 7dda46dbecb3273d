"""Sideways force of both wheel models at a slip angle (beyond the white paper).

``WheelResistance.evaluate(..., slip_angle=beta)`` and
``WongReeceResistance.evaluate(..., slip_angle=beta)`` return ``LateralWheelForces`` and
``LateralWongReeceForces``, filled by this module's functions (which return their fields
by name): every field of the planar record plus ``lateral_force`` (positive to the
wheel's left; it opposes the lateral travel) and, for Wong–Reece, ``aligning_moment``.

* White paper model (:mod:`terramech.formulas.lateral`): one Mohr–Coulomb limit shared
  along the slip velocity (decision D25) and eq. (17) on the wheel's side (D26).
  ``tractive_force`` and ``drawbar_pull`` become the longitudinal share of that limit;
  at beta = 0 they are the planar values, bit for bit.
* Wong–Reece (Ishigami, Miwa, Nagatani & Yoshida 2007, J. Field Robotics 24(3)):
  lateral shear stress over the contact arc from the lateral shear displacement
  ``j_y = r rho (theta_1 - theta) tan beta`` with the Janosi–Hanamoto law,
  ``tau_y = (c + sigma tan phi)(1 - exp(-|j_y| / K))``, and sidewall bulldozing
  ``F_u = int R_b(h) (r - h cos theta) dtheta`` with Hegedus's per-width resistance
  ``R_b(h) = D1 (c h + D2 gamma h**2 / 2)``, ``h = r (cos theta - cos theta_1)``,
  ``D1 = cot X_c + tan(X_c + phi)``, ``D2 = cot X_c + cot(X_c)**2 tan phi``,
  ``X_c = pi/4 - phi/2``; weighted by the lateral slip |s_y| (decision D26).  The longitudinal
  outputs are those of the planar solve at every beta: Ishigami's directions are
  independent (decision D27).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import check_finite, check_range
from .formulas import lateral as fl
from .wong_reece.numerics import _SKID_FLOOR

__all__ = ["check_slip_angle", "paper_lateral",
           "wong_reece_at_angle", "wong_reece_lateral", "hegedus_coefficients"]


def check_slip_angle(owner: str, slip_angle):
    """slip_angle as float or float array, in [-pi/2, pi/2], or a ParameterError."""
    value = check_finite(owner, "slip_angle", slip_angle, "rad")
    return check_range(owner, "slip_angle", value, "rad", low=-0.5 * math.pi, high=0.5 * math.pi,
                       allowed="[-pi/2, pi/2]",
                       hint="beta = atan2(v_lateral, |v_longitudinal|) is in radians; did you pass degrees?")


def _at_zero(beta, planar, value):
    """The planar value where beta == 0 (bit for bit), else the lateral model's."""
    if np.ndim(beta) == 0 and np.ndim(planar) == 0 and np.ndim(value) == 0:
        return planar if beta == 0.0 else value
    return np.where(np.asarray(beta) == 0.0, planar, value)


def paper_lateral(soil, wheel, forces, slip_angle) -> dict:
    """The fields of the white paper model's record at a slip angle, from its planar record (D24 to D26)."""
    tx, ty = fl.shared_tractive_force(forces.ideal_tractive_force, forces.slip, slip_angle, forces.contact_length,
                                      soil.shear_modulus)
    side = fl.sidewall_bulldozing(forces.sinkage, forces.contact_length, forces.rupture_length, soil.cohesion,
                                  soil.friction_angle, soil.unit_weight, soil.K_c, soil.K_gamma,
                                  fl.slip_vector(forces.slip, slip_angle)[1])
    values = forces.as_dict()
    values["tractive_force"] = _at_zero(slip_angle, forces.tractive_force, tx)
    values["drawbar_pull"] = _at_zero(slip_angle, forces.drawbar_pull, tx - forces.total_resistance)
    values.update(slip_angle=slip_angle, lateral_force=(ty + side) + 0.0)
    if any(isinstance(values[k], np.ndarray) for k in ("lateral_force", "tractive_force", "slip_angle")):
        shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()))
        values = {k: np.array(np.broadcast_to(v, shape)) for k, v in values.items()}
    return values


def hegedus_coefficients(friction_angle):
    """(D1, D2) of Hegedus's bulldozing resistance per unit width, as Ishigami et al. (2007) use it. [-]"""
    x_c = 0.25 * np.pi - 0.5 * np.asarray(friction_angle, dtype=float)
    cot = 1.0 / np.tan(x_c)
    tan_phi = np.tan(friction_angle)
    return cot + np.tan(x_c + friction_angle), cot + cot * cot * tan_phi


def wong_reece_at_angle(model, normal_load, slip, slip_angle) -> dict:
    """The fields of the Wong–Reece record at a slip angle (inputs checked by the caller).

    The planar solve runs at the slip along the heading,
    :func:`terramech.formulas.lateral.longitudinal_slip` (Ishigami's slip is defined
    with v_x; exactly ``slip`` at beta = 0), then :func:`wong_reece_lateral` adds the
    sideways force.  The record's ``slip`` is the given one.
    """
    forces = model._evaluate(normal_load, fl.longitudinal_slip(slip, slip_angle))
    return wong_reece_lateral(model, forces, slip, slip_angle)


def wong_reece_lateral(model, forces, slip, slip_angle) -> dict:
    """Lateral shear and sidewall over the solved contact of ``forces`` (decision D27).

    The contact (theta_1, theta_m, theta_2, n) is the planar solve's; the lateral
    shear displacement is ``j_y = r rho sin(beta) (theta_1 - theta)`` with rho = |v| / (omega r)
    of the given slip (1 - s driving, 1 / (1 + s) braked); the integrals use the
    same smoothstep Gauss–Legendre panels [theta_2, theta_m] and [theta_m, theta_1]
    as the planar ones.
    """
    soil, wheel = model.contact.soil, model.contact.wheel
    r, b = wheel.radius, wheel.width
    k = soil.k_c / b + soil.k_phi
    c, tan_phi, K, gamma = soil.cohesion, math.tan(soil.friction_angle), soil.shear_modulus, soil.unit_weight
    d1, d2 = (float(v) for v in hegedus_coefficients(soil.friction_angle))
    beta = np.asarray(slip_angle, dtype=float)
    s = np.asarray(slip, dtype=float)
    t1 = np.asarray(forces.entry_angle, dtype=float)
    shape = np.broadcast_shapes(beta.shape, s.shape, t1.shape)
    beta, s, t1 = (np.broadcast_to(v, shape).ravel() for v in (beta, s, t1))
    tm = np.broadcast_to(np.asarray(forces.max_stress_angle, dtype=float), shape).ravel()
    t2 = np.broadcast_to(np.asarray(forces.rear_angle, dtype=float), shape).ravel()
    n = np.broadcast_to(np.asarray(forces.sinkage_exponent, dtype=float), shape).ravel()
    s_long = np.broadcast_to(np.asarray(forces.slip, dtype=float), shape).ravel()
    m = model._parameters(s_long)[2]                  # Lyasko's multiplier at the solve's slip, or None (off)
    m = np.ones_like(s) if m is None else np.broadcast_to(m, s.shape)
    rho = np.where(s >= 0.0, 1.0 - s, 1.0 / np.maximum(1.0 + s, _SKID_FLOOR))
    u, du = model._u, model._du
    # panels: front theta = t1 - (t1 - tm) u, rear theta = t2 + (tm - t2) u (stress of the front law at the
    # mapped angle, as the planar solve)
    span_f, span_r = (t1 - tm)[:, None], (tm - t2)[:, None]
    front = t1[:, None] - span_f * u
    rear = t2[:, None] + span_r * u
    theta = np.concatenate((front, rear), axis=1)
    weight = np.concatenate((span_f * du, span_r * du), axis=1)
    depth = np.maximum(np.cos(front) - np.cos(t1)[:, None], 0.0) * r        # h at the front law's angle
    sigma_f = k * np.power(depth / m[:, None], n[:, None])
    sigma = np.concatenate((sigma_f, sigma_f), axis=1)
    j_y = r * rho[:, None] * (t1[:, None] - theta) * np.abs(np.sin(beta))[:, None]
    tau = (c + sigma * tan_phi) * -np.expm1(-j_y / K)     # Janosi-Hanamoto on the lateral displacement
    sign = np.sign(beta)[:, None]
    shear = -sign * r * b * tau * weight                                     # dF_y per node
    lateral_shear = shear.sum(axis=1)
    moment = (shear * r * np.sin(theta)).sum(axis=1)
    # sidewall: h is the rim's depth below the undisturbed surface at the node's own angle
    h = np.maximum(np.cos(theta) - np.cos(t1)[:, None], 0.0) * r
    wall = (d1 * (c * h + 0.5 * d2 * gamma * h * h) * (r - h * np.cos(theta)) * weight).sum(axis=1)
    lateral = lateral_shear + fl.slip_vector(s, beta)[1] * wall      # weighted by s_y (decision D26)
    values = forces.as_dict()
    values["slip"] = slip
    scalar = all(np.ndim(v) == 0 for v in (slip_angle, slip, forces.entry_angle))
    if scalar:
        extra = dict(slip_angle=float(slip_angle), lateral_force=float(lateral[0]) + 0.0,
                     aligning_moment=float(moment[0]) + 0.0)
    else:
        extra = dict(slip_angle=beta.reshape(shape), lateral_force=lateral.reshape(shape) + 0.0,
                     aligning_moment=moment.reshape(shape) + 0.0)
        values = {name: np.array(np.broadcast_to(v, shape)) for name, v in values.items()}
    return {**values, **extra}

