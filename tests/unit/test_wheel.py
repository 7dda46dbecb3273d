"""WheelParameter (white paper Table 2)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech import ParameterError, WheelParameter


def test_lrv_wheel(lrv_wheel):
    assert (lrv_wheel.diameter, lrv_wheel.width) == (0.818, 0.23)
    assert lrv_wheel.radius == 0.409  # r = D / 2, exact in binary scaling
    # pi D = pi * 0.818 = 2.569823 m; rtol 1e-6: 7 figures.
    assert_allclose(lrv_wheel.circumference, 2.569823, rtol=1e-6)
    assert lrv_wheel.rolling_coefficient == 0.05
    assert lrv_wheel.braked_rolling_coefficient == 0.2  # decision D12: two c_f values
    assert lrv_wheel.grouser_count == 0 and lrv_wheel.grouser_height == 0.0
    assert not lrv_wheel.has_grousers


def test_braked_coefficient_defaults_to_released():
    wheel = WheelParameter(0.818, 0.23, rolling_coefficient=0.05)
    assert wheel.braked_rolling_coefficient == 0.05


def test_defaults_are_a_frictionless_smooth_wheel():
    wheel = WheelParameter(0.818, 0.23)
    assert wheel.rolling_coefficient == 0.0 and wheel.braked_rolling_coefficient == 0.0
    assert not wheel.has_grousers


def test_grousers(grousered_wheel):
    assert grousered_wheel.grouser_count == 16 and grousered_wheel.grouser_height == 0.02
    assert grousered_wheel.has_grousers


def test_grouser_count_without_height_is_smooth():
    # eq. (26) with h_g = 0 is eq. (23) (decision D14); such a wheel is treated as smooth.
    assert not WheelParameter(0.818, 0.23, grouser_count=16).has_grousers


@pytest.mark.parametrize("count", [16, 16.0, np.int64(16)])
def test_grouser_count_is_stored_as_int(count):
    wheel = WheelParameter(0.818, 0.23, grouser_count=count, grouser_height=0.02)
    assert wheel.grouser_count == 16 and type(wheel.grouser_count) is int


def test_values_are_stored_as_floats():
    wheel = WheelParameter(1, 1, rolling_coefficient=0, grouser_count=2, grouser_height=0)
    assert all(type(v) is float for v in (wheel.diameter, wheel.width, wheel.rolling_coefficient,
                                          wheel.braked_rolling_coefficient, wheel.grouser_height))


def test_wheel_is_frozen(lrv_wheel):
    with pytest.raises(dataclasses.FrozenInstanceError):
        lrv_wheel.diameter = 1.0


def test_replace_validates(lrv_wheel):
    bigger = lrv_wheel.replace(diameter=1.0)
    assert bigger.diameter == 1.0 and bigger.width == 0.23
    assert lrv_wheel.diameter == 0.818
    with pytest.raises(ParameterError):
        lrv_wheel.replace(width=-1.0)


def test_as_dict(lrv_wheel):
    assert lrv_wheel.as_dict() == {"diameter": 0.818, "width": 0.23, "rolling_coefficient": 0.05,
                                   "braked_rolling_coefficient": 0.2, "grouser_count": 0, "grouser_height": 0.0}


def test_grouser_height_just_below_half_the_diameter_is_allowed():
    h = math.nextafter(0.409, 0.0)
    assert WheelParameter(0.818, 0.23, grouser_count=8, grouser_height=h).grouser_height == h
