"""terramech.formulas.bekker: white paper eqs. (4)-(10) and (15)-(19).

Expected values are worked by hand from the equations (the arithmetic is in the
comment next to each); none is computed by calling the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech.formulas import (
    angle_of_attack,
    bulldozing_resistance,
    compression_resistance,
    compression_resistance_from_load,
    contact_area,
    contact_length,
    gravitational_resistance,
    pressure,
    rolling_resistance,
    rupture_length,
    sinkage,
)

PHI_33 = math.radians(33.0)  # the lunar-white-paper friction angle (decision D2)

# LRV wheel on the paper's lunar soil: W = 283.5 N, D = 0.818 m, b = 0.23 m,
# k_c = 1400, k_phi = 820000 (decision D1), n = 1; k_c + b k_phi = 1400 + 0.23 * 820000 = 190000.
LRV = dict(normal_load=283.5, diameter=0.818, width=0.23, k_c=1400.0, k_phi=820000.0, n=1.0)


# ----------------------------------------------------------------------------- eqs. (4)-(6)


def test_pressure_plate():
    # p = (k_c / b + k_phi) z**n = (1400 / 0.23 + 820000) * 0.012 = 826086.957 * 0.012 = 9913.04348 Pa
    # rtol 1e-8: the literal has 9 significant figures.
    assert_allclose(pressure(0.012, 0.23, 1400.0, 820000.0, 1.0), 9913.04348, rtol=1e-8)


def test_pressure_fractional_exponent():
    # dry sand (Wong Table 2.3): k_c = 990, k_phi = 1528430, n = 0.5 here, b = 0.3 m, z = 0.01 m
    # p = (990 / 0.3 + 1528430) * 0.01**0.5 = 1531730 * 0.1 = 153173 Pa (exact in decimal)
    # rtol 1e-12: exact arithmetic up to floating-point rounding of a few operations.
    assert_allclose(pressure(0.01, 0.3, 990.0, 1528430.0, 0.5), 153173.0, rtol=1e-12)


@pytest.mark.parametrize("z", [0.0, -0.01])
def test_pressure_without_contact_is_zero(z):
    assert pressure(z, 0.23, 1400.0, 820000.0, 1.0) == 0.0


# ----------------------------------------------------------------------------- eq. (8)


def test_sinkage_lrv_wheel_on_lunar_soil():
    # z = (3 W / ((3 - n) (k_c + b k_phi) sqrt(D)))**(2 / (2n + 1))
    #   = (3 * 283.5 / (2 * 190000 * sqrt(0.818)))**(2/3) = 0.01829543 m   (known limits: 18.3 mm)
    # rtol 1e-6: the literal has 7 significant figures.
    z = sinkage(**LRV)
    assert type(z) is float
    assert_allclose(z, 0.01829543, rtol=1e-6)


@pytest.mark.parametrize("n, expected", [
    # 3 / (3 - 0.5) = 1.2, exponent 2 / 2 = 1: z = 1.2 * 283.5 / (190000 * 0.9044335) = 0.00197972 m
    (0.5, 0.00197972),
    # 3 / (3 - 1.3) = 1.7647059, exponent 2 / 3.6 = 0.5555556:
    # z = (1.7647059 * 283.5 / (190000 * 0.9044335))**0.5555556 = 0.00291134**0.5555556 = 0.0390089 m
    (1.3, 0.0390089),
    # 3 / (3 - 2) = 3, exponent 2 / 5 = 0.4: z = (3 * 283.5 / (190000 * 0.9044335))**0.4 = 0.119624 m
    (2.0, 0.119624),
])
def test_sinkage_other_exponents(n, expected):
    # rtol 5e-6: the literals have 6 significant figures.
    assert_allclose(sinkage(**{**LRV, "n": n}), expected, rtol=5e-6)


@pytest.mark.parametrize("load", [0.0, -1.0, -283.5])
def test_sinkage_without_load_is_zero(load):
    assert sinkage(**{**LRV, "normal_load": load}) == 0.0


def test_sinkage_array_with_nonpositive_loads():
    z = sinkage(np.array([-5.0, 0.0, 283.5]), 0.818, 0.23, 1400.0, 820000.0, 1.0)
    assert z[0] == 0.0 and z[1] == 0.0
    assert_allclose(z[2], 0.01829543, rtol=1e-6)  # as test_sinkage_lrv_wheel_on_lunar_soil


def test_sinkage_at_n_zero_is_the_closed_form():
    # n = 0 is outside SoilParameter's (0, 3) but the formula still evaluates: exponent 2,
    # z = (3 / 3 * 283.5 / (190000 * sqrt(0.818)))**2 = 0.00164977**2 = 2.72173e-6 m
    # rtol 5e-6: the literal has 6 significant figures.
    assert_allclose(sinkage(**{**LRV, "n": 0.0}), 2.72173e-6, rtol=5e-6)


# ----------------------------------------------------------------------------- eqs. (7), (9), (10)


def test_compression_resistance_eq7():
    # R_c = (k_c + b k_phi) z**(n+1) / (n+1) = 190000 * 0.0183**2 / 2 = 190000 * 0.00033489 / 2 = 31.81455 N
    # rtol 1e-12: exact decimal arithmetic, only float rounding.
    assert_allclose(compression_resistance(0.0183, 0.23, 1400.0, 820000.0, 1.0), 31.81455, rtol=1e-12)


def test_compression_resistance_eq7_fractional_exponent():
    # n = 0.5: R_c = 190000 * 0.01**1.5 / 1.5 = 190000 * 0.001 / 1.5 = 126.666667 N
    # rtol 1e-8: the literal has 9 significant figures.
    assert_allclose(compression_resistance(0.01, 0.23, 1400.0, 820000.0, 0.5), 126.666667, rtol=1e-8)


@pytest.mark.parametrize("z", [0.0, -0.02])
def test_compression_resistance_without_sinkage_is_zero(z):
    assert compression_resistance(z, 0.23, 1400.0, 820000.0, 1.0) == 0.0


def test_compression_resistance_from_load_lrv():
    # eq. (9) at n = 1: R_c = 1/2 (3/2 W / sqrt(D))**(4/3) (k_c + b k_phi)**(-1/3)
    #   = 0.5 * (1.5 * 283.5 / 0.9044335)**(4/3) * 190000**(-1/3) = 31.7987 N   (known limits: 31.8 N)
    # rtol 2e-6: the literal has 6 significant figures.
    assert_allclose(compression_resistance_from_load(**LRV), 31.7987, rtol=2e-6)


@pytest.mark.parametrize("n", [0.05, 0.25, 0.5, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5, 2.95])
@pytest.mark.parametrize("load, diameter, width", [(283.5, 0.818, 0.23), (50.0, 0.3, 0.1), (2.0e4, 2.0, 0.6)])
def test_eq9_is_eq7_at_the_sinkage_of_eq8(n, load, diameter, width):
    soil = dict(k_c=1400.0, k_phi=820000.0, n=n)
    z = sinkage(load, diameter, width, **soil)
    via_sinkage = compression_resistance(z, width, **soil)
    direct = compression_resistance_from_load(load, diameter, width, **soil)
    # rtol 1e-12: two algebraically identical paths; the powers are evaluated in a different
    # order, which costs a few ulp times the exponents (at most about 6).
    assert_allclose(direct, via_sinkage, rtol=1e-12)


@pytest.mark.parametrize("load, diameter, width, expected", [
    # k_c + b k_phi = 1400 + 0.23 * 820000 = 190000; W**4 / (190000 * 0.818**2) = 50810.333
    # R_c = 0.85854 * 50810.333**(1/3) = 0.85854 * 37.03827 = 31.79884 N
    (283.5, 0.818, 0.23, 31.79884),
    # k_c + b k_phi = 1400 + 0.1 * 820000 = 83400; 50**4 / (83400 * 0.3**2) = 832.6672
    # R_c = 0.85854 * 832.6672**(1/3) = 0.85854 * 9.407852 = 8.077017 N
    (50.0, 0.3, 0.1, 8.077017),
    # k_c + b k_phi = 1400 + 0.4 * 820000 = 329400; 2000**4 / (329400 * 1.5**2) = 21588072.6
    # R_c = 0.85854 * 21588072.6**(1/3) = 0.85854 * 278.4441 = 239.0554 N
    (2000.0, 1.5, 0.4, 239.0554),
])
def test_eq10_is_eq9_at_n_equal_one(load, diameter, width, expected):
    # Eq. (10): the coefficient 0.85854 is eq. (9)'s 1/2 (3/2)**(4/3) = 0.8585357 rounded to 5 figures.
    rc = compression_resistance_from_load(load, diameter, width, 1400.0, 820000.0, 1.0)
    # rtol 1e-5: 0.85854 differs from 0.8585357 by 5e-6 relative, and the literals have 7 figures.
    assert_allclose(rc, expected, rtol=1e-5)


@pytest.mark.parametrize("load", [0.0, -10.0])
def test_compression_resistance_from_load_without_load_is_zero(load):
    assert compression_resistance_from_load(**{**LRV, "normal_load": load}) == 0.0


# ----------------------------------------------------------------------------- eqs. (18), (24), A = b l


def test_angle_of_attack_lrv():
    # alpha = acos(1 - 2 z / D) = acos(1 - 2 * 0.0183 / 0.818) = acos(0.95525672) = 0.3002698 rad
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(angle_of_attack(0.0183, 0.818), 0.3002698, rtol=1e-6)


def test_contact_length_lrv():
    # l = (D / 2) alpha = 0.409 * 0.3002698 = 0.1228103 m
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(contact_length(0.0183, 0.818), 0.1228103, rtol=1e-6)


def test_contact_area_is_width_times_length():
    # A = b l = 0.23 * 0.12 = 0.0276 m^2; rtol 1e-15: one multiplication.
    assert_allclose(contact_area(0.12, 0.23), 0.0276, rtol=1e-15)


@pytest.mark.parametrize("z", [0.0, -0.01])
def test_geometry_without_sinkage_is_zero(z):
    assert angle_of_attack(z, 0.818) == 0.0
    assert contact_length(z, 0.818) == 0.0


@pytest.mark.parametrize("z", [0.409, 0.5, 0.818, 10.0, 1e6])
def test_geometry_is_clamped_at_the_axle(z):
    # decision D16: z >= D/2 = 0.409 m means the wheel is buried to the axle; alpha stays
    # at acos(0) = pi/2 and l at (D/2)(pi/2) = pi D / 4, never NaN (z > D would be acos(< -1)).
    assert angle_of_attack(z, 0.818) == math.pi / 2
    assert_allclose(contact_length(z, 0.818), math.pi * 0.818 / 4, rtol=1e-15)  # same product, one rounding
    zs = np.array([0.2, z])
    assert np.isfinite(angle_of_attack(zs, 0.818)).all()
    assert angle_of_attack(zs, 0.818)[1] == np.pi / 2


def test_geometry_just_below_the_axle_is_continuous():
    # 1 - 2 z / D for z = D/2 (1 - 1e-12) is 1e-12, alpha = pi/2 - 1e-12 to first order.
    z = 0.409 * (1 - 1e-12)
    # atol 1e-11: acos near 0 has slope -1, plus the rounding of 2z/D near 1 (~1e-16).
    assert_allclose(angle_of_attack(z, 0.818), math.pi / 2 - 1e-12, rtol=0, atol=1e-11)


# ----------------------------------------------------------------------------- eq. (19)


def test_rupture_length_lrv():
    # l_0 = z tan^2(pi/4 - phi/2) = 0.0183 * tan(28.5 deg)**2 = 0.0183 * 0.5429557**2
    #     = 0.0183 * 0.2948009 = 0.005394856 m
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(rupture_length(0.0183, PHI_33), 0.005394856, rtol=1e-6)


def test_rupture_length_cohesive_soil():
    # phi = 0: tan(pi/4)**2 = 1, l_0 = z; rtol 1e-15: tan(pi/4) is 1 within an ulp.
    assert_allclose(rupture_length(0.02, 0.0), 0.02, rtol=1e-15)


def test_rupture_length_without_sinkage_is_zero():
    assert rupture_length(-0.01, PHI_33) == 0.0
    assert rupture_length(0.0, PHI_33) == 0.0


# ----------------------------------------------------------------------------- eq. (17)


def test_bulldozing_resistance_by_hand():
    # Table 1 values K_c = 33.37, K_gamma = 72.77; z = 0.0183 m, alpha = 0.3 rad, l_0 = 0.0054 m,
    # b = 0.23 m, c = 170 Pa, phi = 33 deg, gamma = 2470 N/m^3:
    # wedge = b sin(alpha + phi) / (2 sin(alpha) cos(phi)) = 0.23 * 0.7681576 / (2 * 0.2955202 * 0.8386706)
    #       = 0.3564262
    # 2 z c K_c = 2 * 0.0183 * 170 * 33.37 = 207.6281;  gamma z^2 K_gamma = 2470 * 0.0183^2 * 72.77 = 60.19376
    # l_0^3 gamma / 3 (pi/2 - phi) = 0.0054^3 * 2470 / 3 * 0.9948377 = 0.000128976
    # c l_0^2 (1 + tan(pi/4 + phi/2)) = 170 * 0.0054^2 * (1 + 1.841771) = 0.01408723
    # R_b = 0.3564262 * (207.6281 + 60.19376) + 0.000128976 + 0.01408723 = 95.45874 + 0.01422 = 95.47296 N
    rb = bulldozing_resistance(0.0183, 0.3, 0.0054, 0.23, 170.0, PHI_33, 2470.0, 33.37, 72.77)
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(rb, 95.47296, rtol=1e-6)


def test_bulldozing_resistance_without_sinkage_is_exactly_zero():
    # The wedge term is 0/0 at z = 0 (alpha = 0): its limit is 0, evaluated without a warning
    # (warnings are errors in this suite).
    args = (170.0, PHI_33, 2470.0, 33.37, 72.77)
    assert bulldozing_resistance(0.0, 0.0, 0.0, 0.23, *args) == 0.0
    out = bulldozing_resistance(np.array([0.0, 0.0183]), np.array([0.0, 0.3]), np.array([0.0, 0.0054]), 0.23, *args)
    assert out[0] == 0.0
    assert_allclose(out[1], 95.47296, rtol=1e-6)  # as test_bulldozing_resistance_by_hand


def test_bulldozing_resistance_cohesionless_soil():
    # c = 0 leaves only the gamma terms: wedge * gamma z^2 K_gamma + l_0^3 gamma / 3 (pi/2 - phi)
    # = 0.3564262 * 60.19376 + 0.000128976 = 21.45463 + 0.00012898 = 21.45476 N
    rb = bulldozing_resistance(0.0183, 0.3, 0.0054, 0.23, 0.0, PHI_33, 2470.0, 33.37, 72.77)
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(rb, 21.45476, rtol=1e-6)


# ----------------------------------------------------------------------------- eqs. (15), (16)


@pytest.mark.parametrize("coefficient, expected", [
    (0.05, 14.175),  # brakes released: R_r = 283.5 * 0.05 = 14.175 N
    (0.2, 56.7),     # brakes engaged:  R_r = 283.5 * 0.2 = 56.7 N
])
def test_rolling_resistance(coefficient, expected):
    # rtol 1e-15: one multiplication.
    assert_allclose(rolling_resistance(283.5, coefficient), expected, rtol=1e-15)


@pytest.mark.parametrize("load", [0.0, -283.5])
def test_rolling_resistance_without_load_is_zero(load):
    assert rolling_resistance(load, 0.05) == 0.0


@pytest.mark.parametrize("slope_deg, expected", [
    (10.0, 196.9170),    # R_g = W_v sin(theta) = 700 * 1.62 * sin(10 deg) = 1134 * 0.1736482 = 196.9170 N
    (-10.0, -196.9170),  # downhill: negative (gravity helps)
])
def test_gravitational_resistance(slope_deg, expected):
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(gravitational_resistance(1134.0, math.radians(slope_deg)), expected, rtol=1e-6)


def test_gravitational_resistance_level_ground_is_zero():
    assert gravitational_resistance(1134.0, 0.0) == 0.0


# ----------------------------------------------------------------------------- input types


@pytest.mark.parametrize("function, kwargs", [
    (pressure, dict(sinkage=0.012, width=0.23, k_c=1400.0, k_phi=820000.0, n=1.0)),
    (sinkage, LRV),
    (compression_resistance, dict(sinkage=0.0183, width=0.23, k_c=1400.0, k_phi=820000.0, n=1.0)),
    (compression_resistance_from_load, LRV),
    (angle_of_attack, dict(sinkage=0.0183, diameter=0.818)),
    (contact_length, dict(sinkage=0.0183, diameter=0.818)),
    (contact_area, dict(contact_length=0.12, width=0.23)),
    (rupture_length, dict(sinkage=0.0183, friction_angle=PHI_33)),
    (bulldozing_resistance, dict(sinkage=0.0183, angle_of_attack=0.3, rupture_length=0.0054, width=0.23,
                                 cohesion=170.0, friction_angle=PHI_33, unit_weight=2470.0, K_c=33.37,
                                 K_gamma=72.77)),
    (rolling_resistance, dict(normal_load=283.5, rolling_coefficient=0.05)),
    (gravitational_resistance, dict(weight=1134.0, slope=0.1)),
], ids=lambda v: getattr(v, "__name__", ""))
def test_input_types(check_input_types, function, kwargs):
    # scalar -> float; list, tuple, ndarray in any argument -> ndarray; (3,1) with (4,) -> (3,4)
    check_input_types(function, **kwargs)
