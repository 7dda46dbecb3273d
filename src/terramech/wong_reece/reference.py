"""The Wong–Reece model's slow check: one state by adaptive quadrature and Brent's root."""

from __future__ import annotations

import math

from .model import WongReeceResistance
from .numerics import _ENTRY_MAX, _SKID_FLOOR


def reference_forces(model: WongReeceResistance, normal_load: float, slip: float) -> dict:
    """One state by adaptive quadrature (scipy ``quad``) and Brent's root: the check on the fast path.

    Integrates the stresses on theta directly, split at theta_m (and, for a braked
    wheel, at the features it finds itself: the sign change of j and steps into the
    shear layer behind theta_1, which an adaptive rule can otherwise step over), without
    the change of variable and without the log-secant solve; slow (milliseconds to a
    second), scalar only.  Returns the fields of :class:`WongReeceForces` that
    the integrals give: entry_angle, sinkage, tractive_force, total_resistance,
    drawbar_pull, driving_torque and the load the solved angle carries (``solved_load``).
    """
    from scipy import integrate, optimize

    soil, wheel = model.contact.soil, model.contact.wheel
    r, b, r_s = wheel.radius, wheel.width, model.shear_radius
    k = soil.k_c / b + soil.k_phi
    n = soil.n + model.sinkage_exponent_slope * abs(slip)
    m = (1.0 + max(slip, 0.0)) / (1.0 - 0.5 * max(slip, 0.0)) if model.lyasko else 1.0
    rho = 1.0 - slip if slip >= 0.0 else 1.0 / max(1.0 + slip, _SKID_FLOOR)
    tan_phi, c, K = math.tan(soil.friction_angle), soil.cohesion, soil.shear_modulus

    def rear(theta1):
        return max(model.rear_angle, -theta1)     # no rebound above the surface (decision D21)

    def stresses(theta, theta1):
        theta2 = rear(theta1)
        theta_m = (model.a0 + model.a1 * slip) * theta1
        if theta >= theta_m:
            equivalent = theta
        else:
            equivalent = theta1 - (theta - theta2) / (theta_m - theta2) * (theta1 - theta_m)
        # r (cos(equivalent) - cos(theta1)), as a product of sines: no cancellation near theta_1
        depth = 2.0 * r * math.sin(0.5 * (theta1 + equivalent)) * math.sin(0.5 * (theta1 - equivalent))
        sigma = k * (max(depth, 0.0) / m) ** n
        j = r_s * (theta1 - theta) - r * rho * (math.sin(theta1) - math.sin(theta))
        tau = math.copysign((c + sigma * tan_phi) * -math.expm1(-min(abs(j) / K, 700.0)), j)
        return sigma, tau

    # an absolute tolerance of 1e-13 of the load's scale: near theta_1 = 0 the integrals vanish and a
    # purely relative one cannot be met
    scale = 1e-13 * max(normal_load, 1e-300) / (r * b)

    def features(theta1):
        """Breakpoints of a braked wheel's integrand, found here by their own means: j's sign change (Brent)
        and the shear layer behind theta_1 (several widths K / (dj/dtheta) at theta_1, in steps)."""
        if rho <= 1.0 or theta1 <= 0.0:
            return []
        theta2 = rear(theta1)

        def j(t):
            return r_s * (theta1 - t) - r * rho * (math.sin(theta1) - math.sin(t))

        points = []
        top = math.acos(min(r_s / (r * rho), 1.0))
        if j(theta2) < 0.0 < j(min(top, theta1) - 1e-15):
            points.append(optimize.brentq(j, theta2, min(top, theta1) - 1e-15, xtol=1e-15))
        slope = r * rho * math.cos(theta1) - r_s
        if slope > 0.0:
            points += [theta1 - m * K / slope for m in (1.0, 4.0, 16.0, 64.0) if theta1 - m * K / slope > theta2]
        return points

    def integral(fn, theta1):
        theta_m = (model.a0 + model.a1 * slip) * theta1
        edges = [rear(theta1)]
        for e in sorted({theta_m, theta1, *features(theta1)}):
            if e - edges[-1] > 1e-12:          # a breakpoint at rounding distance from another is none
                edges.append(e)
        edges[-1] = theta1
        total = 0.0
        for a, z in zip(edges[:-1], edges[1:]):
            if z > a:
                total += integrate.quad(lambda t: fn(*stresses(t, theta1), t), a, z, epsabs=scale, epsrel=1e-11,
                                        limit=200)[0]
        return total

    def load(theta1):
        return (r * b * integral(lambda s_, t_, t: s_ * math.cos(t), theta1)
                + r_s * b * integral(lambda s_, t_, t: t_ * math.sin(t), theta1))

    if normal_load <= 0.0:
        theta1 = 0.0
    elif load(_ENTRY_MAX) < normal_load:
        theta1 = _ENTRY_MAX
    else:
        theta1 = optimize.brentq(lambda t: load(t) - normal_load, 0.0, _ENTRY_MAX, xtol=1e-15, rtol=1e-15,
                                 maxiter=200)
    tractive = r_s * b * integral(lambda s_, t_, t: t_ * math.cos(t), theta1)
    resistance = r * b * integral(lambda s_, t_, t: s_ * math.sin(t), theta1)
    return dict(entry_angle=theta1, sinkage=r * (1.0 - math.cos(theta1)), tractive_force=tractive,
                total_resistance=resistance, drawbar_pull=tractive - resistance,
                driving_torque=r_s * r_s * b * integral(lambda s_, t_, t: t_, theta1),
                solved_load=load(theta1) if theta1 > 0.0 else 0.0)
