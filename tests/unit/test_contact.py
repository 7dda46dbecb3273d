"""WheelSoilContact: sinkage, contact geometry, safe load (decisions D15, D16).

LRV wheel on lunar-white-paper at W = 283.5 N (see conftest.py), by hand:
  z     = (3 * 283.5 / (2 * 190000 * sqrt(0.818)))**(2/3) = 0.01829543 m       eq. (8)
  alpha = acos(1 - 2 * 0.01829543 / 0.818) = acos(0.9552679) = 0.3002321 rad   eq. (18)
  l     = 0.409 * 0.3002321 = 0.1227949 m                                      eq. (24)
  A     = 0.23 * 0.1227949 = 0.02824283 m^2
  l_0   = 0.01829543 * tan(28.5 deg)^2 = 0.01829543 * 0.2948009 = 0.005393510 m   eq. (19)
  W_s   = A (c N_c + gamma z N_q + gamma b N_gamma / 2)                        eq. (11)
        = 0.02824283 * (170 * 48.08980 + 2470 * 0.01829543 * 32.22988 + 2470 * 0.23 * 33.26977 / 2)
        = 0.02824283 * (8175.267 + 1456.460 + 9450.279) = 0.02824283 * 19082.01 = 538.9298 N
        (decision D11: the footing width in gamma b N_gamma / 2 is the wheel width b = 0.23 m, as
        printed, not the shorter contact length l = 0.123 m that Terzaghi's theory would take)
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech import ContactState, WheelSoilContact

FLOAT_FIELDS = ("normal_load", "sinkage", "contact_angle", "contact_length", "contact_area", "rupture_length",
                "safe_load", "grousers_in_contact")
FLAG_FIELDS = ("overloaded", "embedded")


def test_lrv_contact_by_hand(lrv_contact):
    state = lrv_contact.evaluate(283.5)
    # rtol 1e-6 throughout: the literals (module docstring) have 7 significant figures.
    assert_allclose(state.sinkage, 0.01829543, rtol=1e-6)
    assert round(state.sinkage * 1000.0, 1) == 18.3  # known limits (decisions.md): 18.3 mm
    assert_allclose(state.contact_angle, 0.3002321, rtol=1e-6)
    assert_allclose(state.contact_length, 0.1227949, rtol=1e-6)
    assert_allclose(state.contact_area, 0.02824283, rtol=1e-6)
    assert_allclose(state.rupture_length, 0.005393510, rtol=1e-6)
    assert_allclose(state.safe_load, 538.9298, rtol=1e-6)
    assert state.normal_load == 283.5
    assert state.grousers_in_contact == 0.0
    assert state.overloaded is False and state.embedded is False


def test_wheel_sinkage_is_eq8_not_the_plate_sinkage(lrv_contact):
    # decision D15: eq. (4) with P = W / A = 283.5 / 0.02824283 = 10037.95 Pa would give the plate
    # sinkage z = P / (k_c / b + k_phi) = 10037.95 / 826087.0 = 0.01215120 m (12 mm); the wheel
    # sinkage is eq. (8)'s 18.3 mm.
    state = lrv_contact.evaluate(283.5)
    assert_allclose(state.sinkage, 0.01829543, rtol=1e-6)  # 7-figure literal
    assert abs(state.sinkage - 0.01215120) > 0.006


def test_grousers_in_contact(lunar_soil, grousered_wheel):
    # N_g = N l / (pi D) = 16 * 0.1227949 / (pi * 0.818) = 1.964718 / 2.569823 = 0.7645346; rtol 1e-6: 7 figures.
    state = WheelSoilContact(lunar_soil, grousered_wheel).evaluate(283.5)
    assert_allclose(state.grousers_in_contact, 0.7645346, rtol=1e-6)
    assert_allclose(state.sinkage, 0.01829543, rtol=1e-6)  # grousers do not change eq. (8)


def test_overloaded_when_the_load_exceeds_the_safe_load(lrv_contact):
    # W = 1000 N: z = (3 * 1000 / (2 * 190000 * 0.9044335))**(2/3) = 0.04239429 m,
    # alpha = acos(0.8963465) = 0.4593373 rad, l = 0.409 * 0.4593373 = 0.1878690 m, A = 0.04320986 m^2,
    # W_s = 0.04320986 * (8175.267 + 2470 * 0.04239429 * 32.22988 + 9450.279)
    #     = 0.04320986 * (8175.267 + 3374.917 + 9450.279) = 0.04320986 * 21000.46 = 907.4271 N < 1000 N
    state = lrv_contact.evaluate(1000.0)
    assert_allclose(state.safe_load, 907.4271, rtol=1e-6)  # 7-figure literal
    assert state.overloaded is True
    assert lrv_contact.evaluate(283.5).overloaded is False  # 283.5 N < 538.9 N


@pytest.mark.parametrize("load", [1e5, 1e6, 1e9])
def test_embedded_wheel_is_clamped_not_nan(lrv_contact, load):
    # decision D16.  W = 1e6 N: z = (3e6 / (2 * 190000 * 0.9044335))**(2/3) = 8.728930**(2/3) = 4.239429 m,
    # ten times D/2 = 0.409 m (acos(1 - 2z/D) would be acos(-9.4), NaN).
    state = lrv_contact.evaluate(load)
    assert state.embedded is True
    assert state.sinkage >= 0.409
    assert state.contact_angle == math.pi / 2
    # l = pi D / 4 = pi * 0.818 / 4 = 0.6424557 m; rtol 1e-6: 7 figures.
    assert_allclose(state.contact_length, 0.6424557, rtol=1e-6)
    assert_allclose(state.contact_area, 0.23 * 0.6424557, rtol=1e-6)  # as above
    for name in FLOAT_FIELDS:
        assert math.isfinite(getattr(state, name)), name


def test_embedding_starts_at_the_axle(lrv_contact):
    # z = D/2 = 0.409 m where W = (2/3) (k_c + b k_phi) sqrt(D) (D/2)**(3/2)
    #   = (2/3) * 190000 * 0.9044335 * 0.2615682 = 29965.67 N
    below, above = lrv_contact.evaluate(np.array([29900.0, 30100.0])).embedded
    assert not below and above
    state = lrv_contact.evaluate(29900.0)
    assert state.contact_angle < math.pi / 2 and state.sinkage < 0.409


@pytest.mark.parametrize("load", [0.0, -1.0, -283.5])
def test_no_load_means_no_contact(lrv_contact, load):
    state = lrv_contact.evaluate(load)
    for name in ("sinkage", "contact_angle", "contact_length", "contact_area", "rupture_length", "safe_load",
                 "grousers_in_contact"):
        assert getattr(state, name) == 0.0, name
    assert state.normal_load == load
    assert state.overloaded is False and state.embedded is False


def test_scalar_in_floats_out(lrv_contact):
    state = lrv_contact.evaluate(283.5)
    for name in FLOAT_FIELDS:
        assert type(getattr(state, name)) is float, name
    for name in FLAG_FIELDS:
        assert type(getattr(state, name)) is bool, name


def test_integer_load(lrv_contact):
    assert type(lrv_contact.evaluate(283).sinkage) is float


@pytest.mark.parametrize("loads", [[0.0, 283.5, 1000.0], (0.0, 283.5, 1000.0), np.array([0.0, 283.5, 1000.0])],
                         ids=["list", "tuple", "ndarray"])
def test_array_in_arrays_out(lrv_contact, loads):
    state = lrv_contact.evaluate(loads)
    for name in FLOAT_FIELDS + FLAG_FIELDS:
        value = getattr(state, name)
        assert isinstance(value, np.ndarray) and value.shape == (3,), name
    assert_allclose(state.sinkage, [0.0, 0.01829543, 0.04239429], rtol=1e-6)  # 7-figure literals
    assert state.overloaded.tolist() == [False, False, True]


def test_two_dimensional_loads(lrv_contact):
    state = lrv_contact.evaluate(np.full((3, 1), 283.5))
    for name in ("sinkage", "contact_angle", "contact_length", "safe_load", "embedded"):
        assert np.shape(getattr(state, name)) == (3, 1), name


def test_as_dict(lrv_contact):
    d = lrv_contact.evaluate(283.5).as_dict()
    assert set(d) == set(FLOAT_FIELDS + FLAG_FIELDS)
    assert isinstance(lrv_contact.evaluate(283.5), ContactState)


def test_holds_its_parts(lunar_soil, lrv_wheel):
    contact = WheelSoilContact(lunar_soil, lrv_wheel)
    assert contact.soil is lunar_soil and contact.wheel is lrv_wheel
    assert repr(contact).startswith("WheelSoilContact(SoilParameter(name='lunar-white-paper'")
