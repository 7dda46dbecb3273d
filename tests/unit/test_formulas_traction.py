"""terramech.formulas.traction: eqs. (3), (22)-(27) and decisions D3-D6, D14.

The slip bracket of eq. (23) is f(x) = 1 - (1 - exp(-x)) / x with x = |s| l / K; its
series is f(x) = x/2 - x^2/6 + x^3/24 - x^4/120 + ...  The reference values near
x = 0 below are that series summed in exact rational arithmetic (40 terms) and
rounded to double.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech.formulas import (
    grouser_ideal_tractive_force,
    grouser_tractive_force,
    grousers_in_contact,
    ideal_tractive_force,
    shear_displacement_factor,
    shear_strength,
    slip_ratio,
    smooth_tractive_force,
)

PHI_33 = math.radians(33.0)  # tan(33 deg) = 0.6494076

# A wheel of the LRV's size with a rounded contact length: l = 0.12 m, b = 0.23 m,
# A = b l = 0.0276 m^2, W = 283.5 N, c = 170 Pa, phi = 33 deg, K = 0.018 m.
SMOOTH = dict(normal_load=283.5, contact_length=0.12, width=0.23, cohesion=170.0, friction_angle=PHI_33,
              shear_modulus=0.018)
# eq. (25): A c + W tan(phi) = 0.0276 * 170 + 283.5 * 0.6494076 = 4.692 + 184.1071 = 188.7991 N
IDEAL = 188.7991
# N = 16 grousers: N_g = N l / (pi D) = 16 * 0.12 / (pi * 0.818) = 1.92 / 2.569823 = 0.7471332
N_G = 0.7471332


# ----------------------------------------------------------------------------- eq. (3)


def test_shear_strength_mohr_coulomb():
    # tau = c + sigma tan(phi) = 170 + 10000 * 0.6494076 = 6664.076 Pa; rtol 1e-6: 7 figures.
    assert_allclose(shear_strength(10000.0, 170.0, PHI_33), 6664.076, rtol=1e-6)


def test_shear_strength_without_normal_stress_is_cohesion():
    assert shear_strength(0.0, 170.0, PHI_33) == 170.0


# ----------------------------------------------------------------------------- eq. (22), decision D3


@pytest.mark.parametrize("speed, angular_speed, expected", [
    (1.0, 0.5, -0.5),  # braking, omega r = 0.5 < V = 1: s = omega r / V - 1 = -0.5 (not 1 - V/(omega r) = -1)
    (1.0, 0.0, -1.0),  # locked wheel sliding: s = 0 / 1 - 1 = -1 (eq. 22 as printed: -infinity)
    (1.0, 2.0, 0.5),   # driving, omega r = 2 > V = 1: s = 1 - 1/2 = 0.5
    (0.0, 0.0, 0.0),   # at rest: s = 0 (eq. 22 as printed: 0/0)
    (0.0, 3.0, 1.0),   # spinning in place: s = 1 - 0/3 = 1
    (1.0, 1.0, 0.0),   # rolling freely: omega r = V
    (2.0, 1.5, -0.25),  # braking: 1.5 / 2 - 1 = -0.25
])
def test_slip_ratio_bounded_skid_definition(speed, angular_speed, expected):
    # radius 1 so that omega r is exact; the values are exact in binary.
    assert slip_ratio(speed, angular_speed, 1.0) == expected


def test_slip_ratio_driving_is_eq22():
    # V = 1 m/s, omega = 5 rad/s, r = 0.409 m: omega r = 2.045 m/s, s = 1 - 1 / 2.045 = 0.5110024
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(slip_ratio(1.0, 5.0, 0.409), 0.5110024, rtol=1e-6)


def test_slip_ratio_braking_is_bounded():
    # V = 1 m/s, omega r = 0.409 * 1.0 = 0.409 m/s: s = 0.409 / 1 - 1 = -0.591 (eq. 22 would give -1.445)
    # rtol 1e-14: two roundings.
    assert_allclose(slip_ratio(1.0, 1.0, 0.409), -0.591, rtol=1e-14)


def test_slip_ratio_reversing_mirrors_forward():
    # Driving backwards (V = -1, omega r = -2) is driving forwards mirrored: s = -0.5, so the thrust
    # it produces (odd in s) points backwards.  A wheel turning backwards while the rover moves
    # forwards (omega r = -1, V = 1) is clipped to the locked-wheel bound -1.
    assert slip_ratio(-1.0, -2.0, 1.0) == -0.5
    assert slip_ratio(1.0, -1.0, 1.0) == -1.0
    assert slip_ratio(-1.0, 1.0, 1.0) == 1.0


def test_slip_ratio_arrays_include_rest_without_warnings():
    speed = np.array([0.0, 1.0, 1.0, 0.0, 1.0])
    omega = np.array([0.0, 0.5, 0.0, 3.0, 2.0])
    assert_allclose(slip_ratio(speed, omega, 1.0), [0.0, -0.5, -1.0, 1.0, 0.5], rtol=0, atol=0)  # exact


def test_slip_ratio_stays_in_bounds():
    rng = np.random.default_rng(20240601)
    speed = rng.normal(scale=3.0, size=1000)
    omega = rng.normal(scale=5.0, size=1000)
    s = slip_ratio(speed, omega, 0.409)
    assert ((s >= -1.0) & (s <= 1.0)).all()


# ----------------------------------------------------------------------------- eq. (27)


def test_grousers_in_contact():
    # N_g = N l / (pi D) = 16 * 0.12 / (pi * 0.818) = 0.7471332; rtol 1e-6: 7 figures.
    assert_allclose(grousers_in_contact(16, 0.12, 0.818), N_G, rtol=1e-6)


def test_no_grousers_in_contact_without_contact_or_grousers():
    assert grousers_in_contact(16, 0.0, 0.818) == 0.0
    assert grousers_in_contact(0, 0.12, 0.818) == 0.0


# ----------------------------------------------------------------------------- slip bracket, decisions D4, D5


def test_shear_displacement_factor_lrv_like():
    # x = s l / K = 1 * 0.12 / 0.018 = 6.666667; f = 1 - (1 - exp(-6.666667)) / 6.666667
    #   = 1 - (1 - 0.001272634) / 6.666667 = 0.8501909
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(shear_displacement_factor(1.0, 0.12, 0.018), 0.8501909, rtol=1e-6)
    # s = 0.2: x = 1.333333, f = 1 - (1 - 0.2635971) / 1.333333 = 0.4476979
    assert_allclose(shear_displacement_factor(0.2, 0.12, 0.018), 0.4476979, rtol=1e-6)  # 7 figures


def test_zero_slip_gives_exactly_zero_without_warning():
    # decision D5: eq. (23) is 0/0 at s = 0; the limit is 0.  Warnings are errors in this suite.
    assert shear_displacement_factor(0.0, 0.12, 0.018) == 0.0
    assert shear_displacement_factor(-0.0, 0.12, 0.018) == 0.0
    f = shear_displacement_factor(np.array([0.0, -0.0, 0.2]), 0.12, 0.018)
    assert f[0] == 0.0 and f[1] == 0.0 and f[2] > 0.0
    # no contact (l = 0) is the same 0/0
    assert shear_displacement_factor(0.5, 0.0, 0.018) == 0.0


@pytest.mark.parametrize("x, exact", [
    (1e-3, 0.000499833374991668),
    (0.009, 0.004486530320406907),
    (float(np.nextafter(0.01, 0.0)), 0.004983374916805357),  # last x of the series branch
    (0.01, 0.004983374916805358),                            # first x of the closed form
    (float(np.nextafter(0.01, 1.0)), 0.004983374916805359),
    (0.011, 0.005479888669881664),
    (0.1, 0.04837418035959573),
])
def test_series_and_closed_form_agree_around_the_switch(x, exact):
    # l = K = 1 makes x = |s| exactly.  rtol 1e-13: the module's error budget at the switch is
    # ~4e-14 on either side (cancellation 2e-16/x of the closed form, x^5/2520 of the series).
    assert_allclose(shear_displacement_factor(x, 1.0, 1.0), exact, rtol=1e-13)


def test_no_jump_at_the_switch():
    below = shear_displacement_factor(float(np.nextafter(0.01, 0.0)), 1.0, 1.0)
    at = shear_displacement_factor(0.01, 1.0, 1.0)
    # f' = 1/2 - x/3 ~ 0.4967 and one ulp of x is 1.7e-18, so the true f moves by ~1e-18 between
    # neighbours.  The branches may disagree by their error budget, 4e-14 relative = 2e-16 absolute
    # (today: the series, truncated after x^5, is 2.0e-16 high and the closed form 1.9e-17 low,
    # so f steps down by 2.2e-16 here); a wrong branch would jump by far more.
    assert abs(at - below) < 4e-16


@pytest.mark.parametrize("x, exact", [
    (1e-6, 4.99999833333375e-07),
    (1e-10, 4.9999999998333336e-11),
    (1e-300, 5e-301),  # x/2: the x^2/6 term is below one ulp
])
def test_small_slip_is_half_x(x, exact):
    # f ~ x/2 - x^2/6: exact for small x, no 0/0.  rtol 1e-15: the series is exact to rounding here.
    assert_allclose(shear_displacement_factor(x, 1.0, 1.0), exact, rtol=1e-15)


@pytest.mark.parametrize("slip", [1e-12, 1e-4, 0.009, 0.2, 0.5, 1.0])
def test_shear_displacement_factor_is_odd(slip):
    # decision D4: f(-s) = -f(s), exactly (the magnitude depends on |s| only).
    assert shear_displacement_factor(-slip, 0.12, 0.018) == -shear_displacement_factor(slip, 0.12, 0.018)


# ----------------------------------------------------------------------------- eqs. (23), (25), decision D6


def test_ideal_tractive_force():
    # eq. (25): A c + W tan(phi) = 0.0276 * 170 + 283.5 * 0.6494076 = 188.7991 N; rtol 1e-6: 7 figures.
    assert_allclose(ideal_tractive_force(0.0276, 283.5, 170.0, PHI_33), IDEAL, rtol=1e-6)


@pytest.mark.parametrize("load", [0.0, -100.0])
def test_ideal_tractive_force_without_load(load):
    assert ideal_tractive_force(0.0, load, 170.0, PHI_33) == 0.0


def test_smooth_tractive_force_eq23():
    # H = (A c + W tan phi) f(s l / K) = 188.7991 * 0.4476979 = 84.52493 N at s = 0.2
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(smooth_tractive_force(0.2, **SMOOTH), 84.52493, rtol=1e-6)


def test_full_slip_reaches_85_percent_of_the_ideal_thrust():
    # decision D6: at s = 1 the wheel gets f(6.666667) = 0.8501909 of eq. (25), not all of it.
    # H(1) = 188.7991 * 0.8501909 = 160.5152 N; rtol 1e-6: 7 figures.
    h1 = smooth_tractive_force(1.0, **SMOOTH)
    assert_allclose(h1, 160.5152, rtol=1e-6)
    assert 0.84 < h1 / ideal_tractive_force(0.0276, 283.5, 170.0, PHI_33) < 0.86
    # eq. (25) is the limit s l / K -> infinity: a very stiff soil (K -> 0) approaches it.
    # f(1 * 0.12 / 1e-6) = 1 - 1/120000 = 0.99999167; rtol 1e-7: 8 figures.
    assert_allclose(smooth_tractive_force(1.0, **{**SMOOTH, "shear_modulus": 1e-6}), IDEAL * 0.99999167, rtol=1e-6)


def test_smooth_tractive_force_zero_slip_and_odd():
    assert smooth_tractive_force(0.0, **SMOOTH) == 0.0  # decision D5, exact
    for s in (0.05, 0.2, 1.0):
        assert smooth_tractive_force(-s, **SMOOTH) == -smooth_tractive_force(s, **SMOOTH)  # decision D4, exact


# ----------------------------------------------------------------------------- eq. (26), decision D14


def test_grouser_ideal_tractive_force_as_printed():
    # h_g = 0.02 m, b = 0.23 m, N_g = 0.7471332:
    # A c (1 + (2 h_g / b) N_g) = 4.692 * (1 + 0.1739130 * 0.7471332) = 4.692 * 1.129936 = 5.301660
    # W tan phi (1 + 0.64 (h_g / b) atan(b / h_g)) = 184.1071 * (1 + 0.64 * 0.08695652 * atan(11.5))
    #   = 184.1071 * (1 + 0.64 * 0.08695652 * 1.484058) = 184.1071 * 1.082591 = 199.3126
    # sum = 204.6143 N
    ideal = grouser_ideal_tractive_force(0.0276, 283.5, 0.23, 170.0, PHI_33, 0.02, N_G)
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(ideal, 204.6143, rtol=1e-6)


def test_grouser_tractive_force_as_printed():
    # eq. (26) = 204.6143 * f(0.2 * 0.12 / 0.018) = 204.6143 * 0.4476979 = 91.60539 N
    h = grouser_tractive_force(0.2, **SMOOTH, grouser_height=0.02, grousers_in_contact=N_G)
    # rtol 1e-6: the literal has 7 significant figures.
    assert_allclose(h, 91.60539, rtol=1e-6)
    assert grouser_tractive_force(0.0, **SMOOTH, grouser_height=0.02, grousers_in_contact=N_G) == 0.0
    assert (grouser_tractive_force(-0.2, **SMOOTH, grouser_height=0.02, grousers_in_contact=N_G)
            == -grouser_tractive_force(0.2, **SMOOTH, grouser_height=0.02, grousers_in_contact=N_G))


@pytest.mark.parametrize("slip", [-1.0, -0.3, 0.0, 1e-6, 0.2, 1.0])
def test_zero_grouser_height_is_eq23_exactly(slip):
    # decision D14: h_g = 0 reduces eq. (26) to eq. (23), with no division by zero (b / h_g).
    grousered = grouser_tractive_force(slip, **SMOOTH, grouser_height=0.0, grousers_in_contact=N_G)
    assert grousered == smooth_tractive_force(slip, **SMOOTH)
    assert (grouser_ideal_tractive_force(0.0276, 283.5, 0.23, 170.0, PHI_33, 0.0, N_G)
            == ideal_tractive_force(0.0276, 283.5, 170.0, PHI_33))


def test_zero_grouser_height_in_an_array():
    h = np.array([0.0, 0.02])
    out = grouser_tractive_force(0.2, **SMOOTH, grouser_height=h, grousers_in_contact=N_G)
    assert out[0] == smooth_tractive_force(0.2, **SMOOTH)
    assert_allclose(out[1], 91.60539, rtol=1e-6)  # as test_grouser_tractive_force_as_printed


def test_subnormal_grouser_height_without_overflow():
    # b / h_g overflows for a subnormal h_g (numpy warned "overflow encountered in divide", an error
    # in this suite); atan(b / h_g) is pi/2 there and the grouser terms vanish: eq. (25) exactly.
    h = np.array([0.0, 5e-324, 2.2e-309, 1e-300])
    ideal = grouser_ideal_tractive_force(0.0276, 283.5, 0.23, 170.0, PHI_33, h, N_G)
    assert (ideal == ideal_tractive_force(0.0276, 283.5, 170.0, PHI_33)).all()
    assert grouser_ideal_tractive_force(0.0276, 283.5, 0.23, 170.0, PHI_33, 5e-324, N_G) == ideal[0]


@pytest.mark.parametrize("h", [1e-4, 1e-5, 1e-6, 1e-7])
def test_grouser_thrust_converges_to_smooth_as_height_vanishes(h):
    # d/dh of eq. (26)'s bracket at h = 0: A c 2 N_g / b + W tan(phi) 0.64 pi / (2 b)
    #   = 4.692 * 2 * 0.7471332 / 0.23 + 184.1071 * 0.64 * pi / 0.46 = 30.48304 + 804.7156 = 835.1987 N/m,
    # so H_grouser - H_smooth = 835.1987 * f(0.2 * 0.12 / 0.018) * h (1 + O(h)) = 835.1987 * 0.4476979 h = 373.9167 h.
    # The O(h) term comes from atan(b/h) = pi/2 - h/b + ...: a relative error below h / b.
    smooth = smooth_tractive_force(0.2, **SMOOTH)
    quotient = (grouser_tractive_force(0.2, **SMOOTH, grouser_height=h, grousers_in_contact=N_G) - smooth) / h
    # rtol h/b + 1e-6: the first-order error plus the 7-figure literal; at h = 1e-7 the subtraction
    # of two ~85 N values leaves ~4e-5 N, good to ~1e-9 relative.
    assert_allclose(quotient, 373.9167, rtol=h / 0.23 + 1e-6)


# ----------------------------------------------------------------------------- input types


@pytest.mark.parametrize("function, kwargs", [
    (shear_strength, dict(normal_stress=10000.0, cohesion=170.0, friction_angle=PHI_33)),
    (slip_ratio, dict(speed=1.0, angular_speed=3.0, radius=0.409)),
    (slip_ratio, dict(speed=1.0, angular_speed=1.0, radius=0.409)),
    (grousers_in_contact, dict(grouser_count=16, contact_length=0.12, diameter=0.818)),
    (shear_displacement_factor, dict(slip=0.2, contact_length=0.12, shear_modulus=0.018)),
    (shear_displacement_factor, dict(slip=0.001, contact_length=0.12, shear_modulus=0.018)),  # series branch
    (ideal_tractive_force, dict(contact_area=0.0276, normal_load=283.5, cohesion=170.0, friction_angle=PHI_33)),
    (grouser_ideal_tractive_force, dict(contact_area=0.0276, normal_load=283.5, width=0.23, cohesion=170.0,
                                        friction_angle=PHI_33, grouser_height=0.02, grousers_in_contact=N_G)),
    (smooth_tractive_force, dict(slip=0.2, **SMOOTH)),
    (grouser_tractive_force, dict(slip=0.2, **SMOOTH, grouser_height=0.02, grousers_in_contact=N_G)),
], ids=lambda v: getattr(v, "__name__", ""))
def test_input_types(check_input_types, function, kwargs):
    check_input_types(function, **kwargs)


def test_numpy_scalar_slip():
    # A slip taken out of an array (np.float64) uses the math backend; sign() must accept it.
    s = np.linspace(-1.0, 1.0, 5)[3]  # np.float64(0.5)
    assert_allclose(smooth_tractive_force(s, **SMOOTH), smooth_tractive_force(0.5, **SMOOTH), rtol=0)  # same path
