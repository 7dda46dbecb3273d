"""terramech.formulas.bearing: Terzaghi factors, eqs. (11)-(14), and K_c, K_gamma, eqs. (20)-(21).

Hand values at phi = 33 deg (decision D2), with the intermediate numbers:
  tan(phi) = 0.6494076, cos^2(phi) = 0.7033683
  (3 pi/2 - phi) tan(phi) = 4.136430 * 0.6494076 = 2.686229, exp(2.686229) = 14.67623
  2 cos^2(pi/4 + phi/2) = 2 * 0.4771588^2 = 0.4553610
  N_q     = 14.67623 / 0.4553610 = 32.22988
  N_c     = (32.22988 - 1) / 0.6494076 = 48.08980
  N_gamma = 2 (32.22988 + 1) 0.6494076 / (1 + 0.4 sin(132 deg)) = 43.15948 / 1.297258 = 33.26977
            (decision D10: eq. 14 is Coduto's closed form, used as the paper prints it)
  K_c     = (48.08980 - 0.6494076) * 0.7033683 = 47.44040 * 0.7033683 = 33.36807
  K_gamma = (2 * 33.26977 / 0.6494076 + 1) * 0.7033683 = 103.4619 * 0.7033683 = 72.77184
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech.formulas import (
    bearing_capacity_factor_c,
    bearing_capacity_factor_gamma,
    bearing_capacity_factor_q,
    cohesive_deformation_modulus,
    density_deformation_modulus,
    safe_load,
)

PHI_33 = math.radians(33.0)
P = 1.5 * math.pi  # 3 pi / 2 = 4.71238898

# (function, hand value at 33 deg to 7 figures, white paper Table 1)
TABLE_1 = [
    (bearing_capacity_factor_q, 32.22988, "32.23"),
    (bearing_capacity_factor_c, 48.08980, "48.09"),
    (bearing_capacity_factor_gamma, 33.26977, "33.27"),
    (cohesive_deformation_modulus, 33.36807, "33.37"),
    (density_deformation_modulus, 72.77184, "72.77"),
]


@pytest.mark.parametrize("function, hand, table", TABLE_1, ids=lambda v: getattr(v, "__name__", str(v)))
def test_table_1_constants_at_33_degrees(function, hand, table):
    value = function(PHI_33)
    # rtol 1e-6: the hand values have 7 significant figures (module docstring).
    assert_allclose(value, hand, rtol=1e-6)
    # decision D2: the paper's Table 1 constants are eqs. 12-14, 20-21 at 33 deg, to 4 figures.
    assert f"{value:.4g}" == table


@pytest.mark.parametrize("function, hand", [
    # phi = 35 deg (lunar-sourcebook): tan = 0.7002075, cos^2 = 0.6710101
    (bearing_capacity_factor_q, 41.43973),      # exp((4.712389 - 0.6108652) 0.7002075) / (2 cos^2(62.5 deg))
    (bearing_capacity_factor_c, 57.75391),      # (41.43973 - 1) / 0.7002075
    (bearing_capacity_factor_gamma, 47.27748),  # 2 * 42.43973 * 0.7002075 / (1 + 0.4 sin(140 deg))
    (cohesive_deformation_modulus, 38.28361),   # (57.75391 - 0.7002075) * 0.6710101
    (density_deformation_modulus, 91.28319),    # (2 * 47.27748 / 0.7002075 + 1) * 0.6710101
], ids=lambda v: getattr(v, "__name__", str(v)))
def test_factors_at_35_degrees(function, hand):
    # rtol 1e-6: the hand values have 7 significant figures.
    assert_allclose(function(math.radians(35.0)), hand, rtol=1e-6)


# ----------------------------------------------------------------------------- phi -> 0 (decision D9)


def test_limits_at_zero_friction_angle():
    # N_q(0) = exp(0) / (2 cos^2(pi/4)) = 1; rtol 1e-15: cos(pi/4)^2 is 0.5 within an ulp.
    assert_allclose(bearing_capacity_factor_q(0.0), 1.0, rtol=1e-15)
    # eq. (13) is 0/0 at phi = 0; its limit is 3 pi/2 + 1 = 5.712389 (decision D9).
    assert bearing_capacity_factor_c(0.0) == 1.5 * math.pi + 1.0
    # N_gamma = 2 (N_q + 1) tan(0) / 1 = 0 exactly.
    assert bearing_capacity_factor_gamma(0.0) == 0.0
    # K_c = (N_c - tan 0) cos^2 0 = N_c.
    assert cohesive_deformation_modulus(0.0) == 1.5 * math.pi + 1.0
    # K_gamma: 2 N_gamma / tan(phi) -> 4 (N_q + 1) / (1 + 0.4 sin 4 phi) = 8, so K_gamma -> 9 (decision D9).
    # rtol 1e-15: N_q(0) is 1 within an ulp.
    assert_allclose(density_deformation_modulus(0.0), 9.0, rtol=1e-15)


def test_limits_at_zero_friction_angle_arrays_without_warnings():
    # An array holding phi = 0 takes the limit branch element-wise; warnings are errors here.
    phi = np.array([0.0, PHI_33])
    assert_allclose(bearing_capacity_factor_c(phi), [P + 1.0, 48.08980], rtol=1e-6)  # 7-figure literal
    assert_allclose(density_deformation_modulus(phi), [9.0, 72.77184], rtol=1e-6)  # 7-figure literal


# First-order series about phi = 0 (tan x = x + O(x^3), sin x = x + O(x^3)):
#   N_q     = 1 + (P + 1) phi + O(phi^2)                      P + 1 = 5.712389
#   N_c     = (P + 1) + (P^2/2 + P) phi + O(phi^2)            P^2/2 + P = 15.81569
#   K_c     = (P + 1) + (P^2/2 + P - 1) phi + O(phi^2)
#   K_gamma = 9 + (4 P - 8.8) phi + O(phi^2)                  4 P - 8.8 = 10.04956
#   N_gamma = 4 phi + O(phi^2)
# The O(phi^2) terms have coefficients of a few tens: ~3e-11 at phi = 1e-6, ~3e-17 at 1e-9.
@pytest.mark.parametrize("phi, rtol", [
    (1e-9, 1e-14),  # the series is exact to rounding; eq. (13) taken literally, (N_q - 1)/tan, loses 1e-7 here
    (1e-6, 1e-10),  # the neglected phi^2 term is ~3e-11 absolute, ~5e-12 relative
])
def test_continuity_at_tiny_friction_angles(phi, rtol):
    assert_allclose(bearing_capacity_factor_q(phi), 1.0 + 5.71238898 * phi, rtol=rtol)
    assert_allclose(bearing_capacity_factor_c(phi), 5.71238898038469 + 15.8156939316 * phi, rtol=rtol)
    assert_allclose(cohesive_deformation_modulus(phi), 5.71238898038469 + 14.8156939316 * phi, rtol=rtol)
    assert_allclose(density_deformation_modulus(phi), 9.0 + 10.0495559215 * phi, rtol=rtol)


@pytest.mark.parametrize("phi", [1e-9, 1e-6])
def test_n_gamma_vanishes_linearly(phi):
    # N_gamma = 4 phi (1 + O(phi)); rtol 1e-5: the relative O(phi) correction is ~1.3 phi.
    assert_allclose(bearing_capacity_factor_gamma(phi), 4.0 * phi, rtol=1e-5)


# ----------------------------------------------------------------------------- identities, overrides


@pytest.mark.parametrize("phi", [0.01, 0.3, PHI_33, 0.8, 1.2])
def test_n_c_is_eq13_of_n_q(phi):
    # N_c is computed as (expm1(a) + sin phi) / (1 - sin phi) / tan phi, not from N_q; the two
    # forms agree: N_c tan(phi) + 1 = N_q.  rtol 1e-13: different rounding paths of a few ulp,
    # amplified at most by N_q / (N_q - 1).
    assert_allclose(bearing_capacity_factor_c(phi) * math.tan(phi) + 1.0, bearing_capacity_factor_q(phi), rtol=1e-13)


@pytest.mark.parametrize("phi", [0.01, 0.3, PHI_33, 0.8, 1.2])
def test_k_gamma_from_explicit_n_gamma_matches_the_derived_one(phi):
    # eq. (21) with N_gamma given vs eq. (21) with eq. (14) substituted (the tan cancelled).
    # rtol 1e-13: two algebraically identical paths, a few ulp apart.
    assert_allclose(density_deformation_modulus(phi, bearing_capacity_factor_gamma(phi)),
                    density_deformation_modulus(phi), rtol=1e-13)


def test_k_c_from_explicit_n_c():
    # K_c = (N_c - tan phi) cos^2 phi = (50 - 0.6494076) * 0.7033683 = 49.35059 * 0.7033683 = 34.71164
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(cohesive_deformation_modulus(PHI_33, N_c=50.0), 34.71164, rtol=1e-6)


def test_k_gamma_from_explicit_n_gamma():
    # K_gamma = (2 N_gamma / tan phi + 1) cos^2 phi = (2 * 33.27 / 0.6494076 + 1) * 0.7033683
    #         = 103.4626 * 0.7033683 = 72.77233
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(density_deformation_modulus(PHI_33, N_gamma=33.27), 72.77233, rtol=1e-6)


# ----------------------------------------------------------------------------- eq. (11)


def test_safe_load_by_hand():
    # W_s = A (c N_c + gamma z N_q + gamma b N_gamma / 2), Table 1 factors, A = 0.23 * 0.12 = 0.0276 m^2;
    # the footing width is the wheel width b = 0.23 m, not the shorter l = 0.12 m (decision D11);
    # z = 0.0183 m: c N_c = 170 * 48.09 = 8175.3; gamma z N_q = 2470 * 0.0183 * 32.23 = 1456.828;
    # gamma b N_gamma / 2 = 2470 * 0.23 * 33.27 / 2 = 9450.344
    # W_s = 0.0276 * (8175.3 + 1456.828 + 9450.344) = 0.0276 * 19082.47 = 526.6762 N
    ws = safe_load(0.0276, 0.0183, 0.23, 170.0, 2470.0, 48.09, 32.23, 33.27)
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(ws, 526.6762, rtol=1e-6)


def test_safe_load_without_contact_is_zero():
    assert safe_load(0.0, 0.0, 0.23, 170.0, 2470.0, 48.09, 32.23, 33.27) == 0.0


def test_safe_load_cohesionless():
    # c = 0: W_s = 0.0276 * (1456.828 + 9450.344) = 301.0379 N; rtol 1e-6: 7-figure literal.
    assert_allclose(safe_load(0.0276, 0.0183, 0.23, 0.0, 2470.0, 48.09, 32.23, 33.27), 301.0379, rtol=1e-6)


# ----------------------------------------------------------------------------- input types


@pytest.mark.parametrize("function, kwargs", [
    (bearing_capacity_factor_q, dict(friction_angle=PHI_33)),
    (bearing_capacity_factor_c, dict(friction_angle=PHI_33)),
    (bearing_capacity_factor_gamma, dict(friction_angle=PHI_33)),
    (cohesive_deformation_modulus, dict(friction_angle=PHI_33)),
    (cohesive_deformation_modulus, dict(friction_angle=PHI_33, N_c=48.09)),
    (density_deformation_modulus, dict(friction_angle=PHI_33)),
    (density_deformation_modulus, dict(friction_angle=PHI_33, N_gamma=33.27)),
    (safe_load, dict(contact_area=0.0276, sinkage=0.0183, width=0.23, cohesion=170.0, unit_weight=2470.0,
                     N_c=48.09, N_q=32.23, N_gamma=33.27)),
], ids=lambda v: getattr(v, "__name__", ""))
def test_input_types(check_input_types, function, kwargs):
    check_input_types(function, **kwargs)


def test_safe_load_integer_factors_with_a_list_of_cohesions():
    # A list times a Python int is list repetition; every argument must be taken as an array.
    # c N_c = [170, 0] * 48 = [8160, 0]; W_s = 0.0276 * ([8160, 0] + 1456.828 + 9450.344)
    #       = 0.0276 * [19067.17, 10907.17] = [526.2539, 301.0379]  (N_q = 32.23, N_gamma = 33.27)
    ws = safe_load(0.0276, 0.0183, 0.23, [170.0, 0.0], 2470.0, 48, 32.23, 33.27)
    assert ws.shape == (2,)
    assert_allclose(ws, [526.2539, 301.0379], rtol=1e-6)  # 7-figure literals
