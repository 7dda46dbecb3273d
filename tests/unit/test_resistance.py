"""WheelResistance: every force on one wheel (decisions D3-D6, D12-D14, D16 and the known LRV facts).

LRV wheel on lunar-white-paper at W = 283.5 N and s = 0.2, by hand (contact geometry in
test_contact.py: z = 0.01829543 m, alpha = 0.3002321 rad, l = 0.1227949 m, A = 0.02824283 m^2,
l_0 = 0.005393510 m; K_c = 33.36807, K_gamma = 72.77184 from test_formulas_bearing.py):
  R_c = 190000 * 0.01829543^2 / 2 = 31.79868 N                                             eq. (7)
  R_b: wedge = 0.23 sin(0.3002321 + 0.5759587) / (2 sin(0.3002321) cos(33 deg))
             = 0.23 * 0.7683062 / (2 * 0.2957419 * 0.8386706) = 0.3562279
       wedge (2 z c K_c + gamma z^2 K_gamma) = 0.3562279 * (207.5643 + 60.16525) = 95.37275
       l_0^3 gamma / 3 (pi/2 - phi) = 0.00012851;  c l_0^2 (1 + tan(61.5 deg)) = 0.01405339
       R_b = 95.37275 + 0.00012851 + 0.01405339 = 95.38693 N                                 eq. (17)
  R_r = 283.5 * 0.05 = 14.175 N (released), 283.5 * 0.2 = 56.7 N (braked)                  eq. (15)
  total = 31.79868 + 95.38693 + 14.175 = 141.3606 N
  ideal = A c + W tan(phi) = 0.02824283 * 170 + 283.5 * 0.6494076 = 4.801281 + 184.1071 = 188.9083 N  eq. (25)
  s l / K = 0.2 * 0.1227949 / 0.018 = 1.364388:  f = 1 - (1 - exp(-1.364388)) / 1.364388
          = 1 - (1 - 0.2555370) / 1.364388 = 0.4543612;  H = 188.9083 * 0.4543612 = 85.83262 N      eq. (23)
  l / K = 6.821939:  f = 1 - (1 - 0.001089606) / 6.821939 = 0.8535738;  H(1) = 161.2472 N
  drawbar pull = 85.83262 - 141.3606 = -55.52799 N
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech import ParameterError, SoilParameter, WheelForces, WheelResistance, WheelSoilContact

FIELDS = tuple(fld.name for fld in dataclasses.fields(WheelForces))
FLAGS = ("overloaded", "embedded")
NUMBERS = tuple(name for name in FIELDS if name not in FLAGS)
FORCES = ("compression", "bulldozing", "rolling", "total_resistance", "tractive_force", "max_tractive_force",
          "ideal_tractive_force", "drawbar_pull")


def resistance(soil, wheel):
    return WheelResistance(WheelSoilContact(soil, wheel))


# ----------------------------------------------------------------------------- the LRV by hand


def test_lrv_wheel_by_hand(lrv_resistance):
    forces = lrv_resistance.evaluate(283.5, 0.2)
    # rtol 1e-6 throughout: the literals (module docstring) have 7 significant figures.
    assert_allclose(forces.sinkage, 0.01829543, rtol=1e-6)
    assert_allclose(forces.compression, 31.79868, rtol=1e-6)
    assert_allclose(forces.bulldozing, 95.38693, rtol=1e-6)
    assert_allclose(forces.rolling, 14.175, rtol=1e-12)  # one multiplication
    assert_allclose(forces.total_resistance, 141.3606, rtol=1e-6)
    assert_allclose(forces.ideal_tractive_force, 188.9083, rtol=1e-6)
    assert_allclose(forces.tractive_force, 85.83262, rtol=1e-6)
    assert_allclose(forces.max_tractive_force, 161.2472, rtol=1e-6)
    assert_allclose(forces.drawbar_pull, -55.52799, rtol=1e-6)
    assert_allclose(forces.contact_length, 0.1227949, rtol=1e-6)
    assert_allclose(forces.safe_load, 538.9298, rtol=1e-6)
    assert forces.slip == 0.2 and forces.normal_load == 283.5
    assert forces.overloaded is False and forces.embedded is False


def test_known_facts_of_the_paper(lrv_resistance):
    # Known limits (docs/decisions.md): 700 kg LRV, g = 1.62, four wheels -> W = 283.5 N per wheel:
    # sinkage 18.3 mm, R_c = 31.8 N, R_b = 95.4 N per leading wheel.
    forces = lrv_resistance.evaluate(700.0 * 1.62 / 4, 0.2)
    assert round(forces.sinkage * 1000.0, 1) == 18.3
    assert round(forces.compression, 1) == 31.8
    assert round(forces.bulldozing, 1) == 95.4


def test_bulldozing_is_about_half_of_the_vehicle_resistance(lrv_resistance):
    # decision D13 and "Known limits": the two front wheels bulldoze, the two rear ones run in their ruts.
    # Vehicle: 4 R_c + 2 R_b + 4 R_r = 4 * 31.79868 + 2 * 95.38693 + 4 * 14.175 = 374.6686 N,
    # of which 2 R_b = 190.7739 N = 0.5091803.
    forces = lrv_resistance.evaluate(np.full(4, 283.5), 0.2, bulldozing=np.array([True, True, False, False]))
    assert forces.bulldozing[2] == 0.0 and forces.bulldozing[3] == 0.0
    assert_allclose(forces.total_resistance.sum(), 374.6686, rtol=1e-6)  # 7-figure literal
    assert_allclose(forces.bulldozing.sum() / forces.total_resistance.sum(), 0.5091803, rtol=1e-6)  # 7 figures


def test_max_and_ideal_tractive_force(lrv_resistance):
    # decision D6: max_tractive_force is H at s = 1, ideal_tractive_force is eq. (25);
    # the LRV gets f(6.821939) = 0.8535738 of the ideal, "85 %".
    forces = lrv_resistance.evaluate(283.5, 0.2)
    ratio = forces.max_tractive_force / forces.ideal_tractive_force
    assert_allclose(ratio, 0.8535738, rtol=1e-6)  # 7-figure literal
    assert round(ratio, 2) == 0.85
    full = lrv_resistance.evaluate(283.5, 1.0)
    assert full.tractive_force == forces.max_tractive_force  # the same evaluation at s = 1


def test_braked_rolling_coefficient(lrv_resistance):
    # decision D12: the braked c_f = 0.2 gives R_r = 283.5 * 0.2 = 56.7 N; total 31.79868 + 95.38693 + 56.7.
    forces = lrv_resistance.evaluate(283.5, 0.2, braked=True)
    assert_allclose(forces.rolling, 56.7, rtol=1e-12)  # one multiplication
    assert_allclose(forces.total_resistance, 183.8856, rtol=1e-6)  # 7-figure literal
    both = lrv_resistance.evaluate([283.5, 283.5], 0.2, braked=[False, True])
    assert_allclose(both.rolling, [14.175, 56.7], rtol=1e-12)  # one multiplication each


# ----------------------------------------------------------------------------- modelling decisions


def test_no_bulldozing_on_a_trailing_wheel(lrv_resistance):
    # decision D13: bulldozing=False gives exactly zero R_b; the single-wheel default is a leading wheel.
    trailing = lrv_resistance.evaluate(283.5, 0.2, bulldozing=False)
    assert trailing.bulldozing == 0.0
    assert trailing.total_resistance == trailing.compression + trailing.rolling
    # 31.79868 + 14.175 = 45.97368 N; rtol 1e-6: 7 figures.
    assert_allclose(trailing.total_resistance, 45.97368, rtol=1e-6)
    leading = lrv_resistance.evaluate(283.5, 0.2)
    assert leading.bulldozing > 0.0
    assert trailing.tractive_force == leading.tractive_force  # bulldozing is a resistance only


def test_zero_slip_gives_exactly_zero_thrust(lrv_resistance):
    # decision D5: H(0) = 0 exactly, without a warning (warnings are errors in this suite).
    assert lrv_resistance.evaluate(283.5, 0.0).tractive_force == 0.0
    towed = lrv_resistance.evaluate(283.5)  # no slip and no speeds: a towed wheel
    assert towed.slip == 0.0 and towed.tractive_force == 0.0
    arr = lrv_resistance.evaluate(283.5, np.array([0.0, -0.0, 0.1]))
    assert arr.tractive_force[0] == 0.0 and arr.tractive_force[1] == 0.0


@pytest.mark.parametrize("slip", [1e-9, 0.05, 0.2, 0.7, 1.0])
def test_braking_thrust_is_odd_in_slip(lrv_resistance, slip):
    # decision D4: H(-s) = -H(s), exactly; the resistances do not depend on the sign.
    forward, backward = lrv_resistance.evaluate(283.5, slip), lrv_resistance.evaluate(283.5, -slip)
    assert backward.tractive_force == -forward.tractive_force
    assert backward.max_tractive_force == forward.max_tractive_force > 0.0
    assert backward.total_resistance == forward.total_resistance


@pytest.mark.parametrize("speed, omega_r, slip", [
    (1.0, 0.5, -0.5),  # braking: omega r / V - 1
    (1.0, 0.0, -1.0),  # locked wheel
    (1.0, 2.0, 0.5),   # driving: 1 - V / (omega r)
    (0.0, 0.0, 0.0),   # at rest
    (0.0, 1.0, 1.0),   # spinning in place
])
def test_slip_from_speeds_is_bounded(lrv_resistance, speed, omega_r, slip):
    # decision D3.  omega = (omega r) / 0.409; rtol 1e-15: dividing and multiplying by r rounds twice.
    forces = lrv_resistance.evaluate(283.5, speed=speed, angular_speed=omega_r / 0.409)
    assert_allclose(forces.slip, slip, rtol=1e-15, atol=0)
    if slip == -1.0:
        assert forces.tractive_force == -forces.max_tractive_force  # a locked wheel gets the full skid force
    if slip == 1.0:
        assert forces.tractive_force == forces.max_tractive_force


def test_grousered_wheel_eq26_as_printed(lunar_soil, grousered_wheel):
    # decision D14, N = 16, h_g = 0.02 m on the LRV wheel at W = 283.5 N:
    # N_g = 16 * 0.1227949 / (pi * 0.818) = 0.7645346
    # A c (1 + (2 h_g / b) N_g) = 4.801281 * (1 + 0.1739130 * 0.7645346) = 4.801281 * 1.132963 = 5.439671
    # W tan(phi) (1 + 0.64 (h_g / b) atan(b / h_g)) = 184.1071 * (1 + 0.64 * 0.08695652 * 1.484058)
    #   = 184.1071 * 1.082591 = 199.3127
    # ideal = 5.439671 + 199.3127 = 204.7523 N; H(0.2) = 204.7523 * 0.4543612 = 93.03151 N;
    # H(1) = 204.7523 * 0.8535738 = 174.7712 N
    forces = resistance(lunar_soil, grousered_wheel).evaluate(283.5, 0.2)
    # rtol 1e-6: 7-figure literals.
    assert_allclose(forces.grousers_in_contact, 0.7645346, rtol=1e-6)
    assert_allclose(forces.ideal_tractive_force, 204.7523, rtol=1e-6)
    assert_allclose(forces.tractive_force, 93.03151, rtol=1e-6)
    assert_allclose(forces.max_tractive_force, 174.7712, rtol=1e-6)
    assert_allclose(forces.sinkage, 0.01829543, rtol=1e-6)  # grousers leave eq. (8) alone


def test_zero_grouser_height_is_the_smooth_wheel(lunar_soil, lrv_wheel):
    # decision D14: eq. (26) with h_g = 0 is eq. (23), exactly.
    counted = resistance(lunar_soil, lrv_wheel.replace(grouser_count=16))
    smooth = resistance(lunar_soil, lrv_wheel)
    for slip in (-1.0, -0.2, 0.0, 0.2, 1.0):
        a, b = counted.evaluate(283.5, slip), smooth.evaluate(283.5, slip)
        for name in NUMBERS:
            if name != "grousers_in_contact":
                assert getattr(a, name) == getattr(b, name), (slip, name)


@pytest.mark.parametrize("load", [1e5, 1e6, 1e9])
def test_embedded_wheel_has_finite_forces(lrv_resistance, load):
    # decision D16: z >= D/2 clamps alpha at pi/2 and l at pi D / 4 = 0.6424557 m; nothing is NaN.
    forces = lrv_resistance.evaluate(load, 0.3)
    assert forces.embedded is True and forces.overloaded is True
    assert forces.contact_angle == math.pi / 2
    assert_allclose(forces.contact_length, 0.6424557, rtol=1e-6)  # 7-figure literal
    for name in NUMBERS:
        assert math.isfinite(getattr(forces, name)), name


@pytest.mark.parametrize("load", [0.0, -1.0, -283.5])
def test_no_load_gives_zero_forces(lrv_resistance, load):
    forces = lrv_resistance.evaluate(load, 0.5)
    assert forces.sinkage == 0.0
    for name in FORCES:
        assert getattr(forces, name) == 0.0, name
    arr = lrv_resistance.evaluate(np.array([load, 283.5]), 0.5)
    for name in FORCES:
        assert getattr(arr, name)[0] == 0.0, name


# ----------------------------------------------------------------------------- shapes


def test_scalar_in_python_floats_out(lrv_resistance):
    forces = lrv_resistance.evaluate(283.5, 0.2)
    for name in NUMBERS:
        assert type(getattr(forces, name)) is float, name
    for name in FLAGS:
        assert type(getattr(forces, name)) is bool, name
    assert type(lrv_resistance.evaluate(283, 0).sinkage) is float  # ints are accepted


@pytest.mark.parametrize("kind", ["list", "ndarray"])
def test_array_in_arrays_out(lrv_resistance, kind):
    loads, slips = [0.0, 283.5, 1000.0], [0.5, 0.2, -0.2]
    if kind == "ndarray":
        loads, slips = np.array(loads), np.array(slips)
    forces = lrv_resistance.evaluate(loads, slips)
    for name in FIELDS:
        value = getattr(forces, name)
        assert isinstance(value, np.ndarray) and value.shape == (3,), name
    assert_allclose(forces.tractive_force[1], 85.83262, rtol=1e-6)  # as test_lrv_wheel_by_hand
    assert forces.tractive_force[2] < 0.0


def test_slip_array_with_a_scalar_load(lrv_resistance):
    forces = lrv_resistance.evaluate(283.5, [0.0, 0.2, 1.0])
    for name in FIELDS:
        assert np.shape(getattr(forces, name)) == (3,), name
    assert_allclose(forces.tractive_force, [0.0, 85.83262, 161.2472], rtol=1e-6)  # 7-figure literals
    assert (forces.compression == forces.compression[0]).all()


def test_broadcasting_load_column_against_slip_row(lrv_resistance):
    loads = np.array([[0.0], [283.5], [1000.0]])  # shape (3, 1)
    slips = np.array([-1.0, 0.0, 0.2, 1.0])      # shape (4,)
    forces = lrv_resistance.evaluate(loads, slips)
    for name in FIELDS:
        value = getattr(forces, name)
        assert isinstance(value, np.ndarray) and value.shape == (3, 4), name
        value[0, 0] = value[0, 0]  # every field is a writable array, not a broadcast view
    assert_allclose(forces.tractive_force[1, 2], 85.83262, rtol=1e-6)  # as test_lrv_wheel_by_hand
    assert_allclose(forces.compression[1], 31.79868, rtol=1e-6)  # the same in the whole row
    assert (forces.tractive_force[0] == 0.0).all()
    assert (forces.slip[:, 2] == 0.2).all()


def test_broadcasting_with_speeds(lrv_resistance):
    omega_r = np.array([0.0, 0.5, 1.0, 2.0])
    forces = lrv_resistance.evaluate(np.full((2, 1), 283.5), speed=1.0, angular_speed=omega_r / 0.409)
    assert forces.slip.shape == (2, 4)
    # rtol 1e-15, atol 1e-16: dividing and multiplying by r rounds twice; the 0 slip may be ~1e-17.
    assert_allclose(forces.slip[0], [-1.0, -0.5, 0.0, 0.5], rtol=1e-15, atol=1e-16)


def test_as_dict_and_parts(lrv_resistance, lunar_soil, lrv_wheel):
    forces = lrv_resistance.evaluate(283.5, 0.2)
    assert list(forces.as_dict()) == list(FIELDS)
    assert lrv_resistance.soil == lunar_soil and lrv_resistance.wheel == lrv_wheel
    assert repr(lrv_resistance).startswith("WheelResistance(WheelSoilContact(")


# ----------------------------------------------------------------------------- known problems


def test_traction_without_unit_weight_is_refused_with_a_clear_error(lrv_wheel):
    # Decision (docs/model.md): the contact state always carries the safe load (eq. 11), which needs
    # gamma; a soil whose source gives none is refused with an error saying how to supply it, rather
    # than a state with a missing or invented safe load.
    soil = SoilParameter.from_preset("hit-lss1-simulant")
    with pytest.raises(ParameterError, match=r"unit_weight is not given .*hit-lss1-simulant.*unit_weight=\.\.\."):
        resistance(soil, lrv_wheel).evaluate(283.5, 0.2, bulldozing=False)
    # given a unit weight (1.85 t/m^3 x 1.62 m/s^2 = 2997 N/m^3, illustrative), traction works
    forces = resistance(soil.replace(unit_weight=2997.0), lrv_wheel).evaluate(283.5, 0.2, bulldozing=False)
    assert forces.bulldozing == 0.0 and forces.tractive_force > 0.0


def test_numpy_bool_switches_give_python_floats(lrv_resistance):
    forces = lrv_resistance.evaluate(283.5, 0.2, bulldozing=np.False_, braked=np.True_)
    assert forces.bulldozing == 0.0 and forces.rolling == 56.7
    for name in NUMBERS:
        assert type(getattr(forces, name)) is float, name
