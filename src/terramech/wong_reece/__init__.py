"""``WongReeceResistance``: the Wong–Reece rigid-wheel model, beside the white paper's closed form.

The white paper (section IV.B) sums closed-form resistances (eqs. 7, 15, 17) and a
thrust (eq. 23) that assume a flat contact patch.  Wong and Reece (1967) integrate the
stresses along the contact arc instead; this is the model most terramechanics
research starts from.  For a rigid wheel of radius r and width b at entry angle
theta_1, rear angle theta_2 (<= 0) and slip s:

* normal stress, Bekker's pressure law at the depth of the rim:
  front of the maximum-stress angle theta_m = (a0 + a1 s) theta_1,
  ``sigma = (k_c / b + k_phi) (r (cos theta - cos theta_1))**n``;
  behind it, the front's stress at the angle mapped linearly from [theta_2, theta_m]
  onto [theta_1, theta_m] (Wong & Reece's symmetric rear distribution);
* shear stress, Mohr–Coulomb with Janosi–Hanamoto on the shear displacement of the rim,
  ``tau = (c + sigma tan phi) (1 - exp(-|j| / K)) sign(j)`` with
  ``j = r_s (theta_1 - theta) - r rho (sin theta_1 - sin theta)``, where rho = V / (omega r)
  is 1 - s when driving and 1 / (1 + s) when braked (the skid of decision D3);
* normal load ``W = r b int(sigma cos) + r_s b int(tau sin)``, tractive force
  ``r_s b int(tau cos)``, resistance ``r b int(sigma sin)``, driving torque
  ``r_s**2 b int(tau)``, all over [theta_2, theta_1]; the entry angle is the root of
  W(theta_1) = the given load.

Grousers enter through an equivalent shearing radius ``r_s = r + lambda h_g``.  Two
slip-sinkage options, both off by default: a slip-dependent exponent n = n0 + n1 |s|,
and Lyasko's multiplier of the sinkage.

Numerics: each integral is a fixed Gauss–Legendre rule on two panels split at
theta_m, after a smoothstep change of variable that clusters the nodes at the panel
ends (where the stress has a power-law edge of order n); a braked wheel gets a third
panel at the feature of its shear (the sign change of j, or the thin layer behind
theta_1 near lock).  The entry angle is solved by secant steps on ln W against
ln theta_1 from eq. (8)'s sinkage, with a bracketed Illinois regula falsi as the
fallback.  Everything is vectorised over the broadcast shape of the inputs;
:func:`reference_forces` is the adaptive-quadrature check.

The package has a module a job: :mod:`~terramech.wong_reece.model` the classes
(:class:`WongReeceResistance`, :class:`WongReeceForces`), :mod:`~terramech.wong_reece.numerics`
the quadrature and the entry-angle solve, :mod:`~terramech.wong_reece.reference` the slow
adaptive check.
"""

from __future__ import annotations

from .model import (
    _BLOCK,  # with the private names below: read by tests and the kernel's copies, importable here as before
    _OWNER,
    DEFAULT_A0,
    DEFAULT_A1,
    DEFAULT_GROUSER_FACTOR,
    QUADRATURE_NODES,
    WR_FIELDS,
    LateralWongReeceForces,
    WongReeceForces,
    WongReeceResistance,
    lyasko_multiplier,
)
from .numerics import (
    _ENTRY_MAX,
    _LOAD_TOLERANCE,
    _LOG_ENTRY_MAX,
    _ROOT_ITERATIONS,
    _ROOT_TOLERANCE,
    _SECANT_STEPS,
    _SKID_FLOOR,
    _SPLIT_NEWTON,
    _bracketed,
    _braked_split,
    _Constants,
    _entry_angle,
    _first_crossing,
    _integrals,
    _nodes,
    _pick,
    _regula_falsi,
    _sigma,
    _sums,
    _three_panels,
    _two_panels,
    most_carried_load,
)
from .reference import reference_forces

__all__ = ["WongReeceForces", "LateralWongReeceForces", "WongReeceResistance", "lyasko_multiplier", "DEFAULT_A0",
           "DEFAULT_A1", "DEFAULT_GROUSER_FACTOR", "QUADRATURE_NODES", "most_carried_load"]
