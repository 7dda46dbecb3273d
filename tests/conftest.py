"""Shared fixtures: the paper's lunar soil and an Apollo LRV wheel on it.

The LRV numbers used throughout the tests (known limits, docs/decisions.md): 700 kg on four
wheels under lunar gravity, so each wheel carries W = 700 * 1.62 / 4 = 283.5 N; the
wheel is 0.818 m x 0.23 m; rolling coefficients c_f = 0.05 (brakes released) and
0.2 (brakes engaged).
"""

from __future__ import annotations

import signal

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech import SoilParameter, WheelParameter, WheelResistance, WheelSoilContact

LRV_WHEEL_LOAD = 283.5  # N: 700 kg * 1.62 m/s^2 / 4 wheels


def pytest_configure(config):
    """Give the suite a normal Ctrl-C even when it is started in the background.

    A shell starts a background job with SIGINT ignored, and an ignored signal is inherited
    by every child process: the tests that send SIGINT to a ``terramech`` process would
    then see it ignored (on purpose, see ``test_sigint_ignored_by_the_parent_stays_ignored``).
    """
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def lunar_soil() -> SoilParameter:
    """White paper Table 1 at phi = 33 deg (decisions D1, D2)."""
    return SoilParameter.from_preset("lunar-white-paper")


@pytest.fixture
def lrv_wheel() -> WheelParameter:
    """Smooth LRV wheel, D = 0.818 m, b = 0.23 m, c_f = 0.05 released / 0.2 braked."""
    return WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)


@pytest.fixture
def grousered_wheel(lrv_wheel) -> WheelParameter:
    """The LRV wheel with N = 16 grousers of height h_g = 0.02 m (eq. 26)."""
    return lrv_wheel.replace(grouser_count=16, grouser_height=0.02)


@pytest.fixture
def lrv_contact(lunar_soil, lrv_wheel) -> WheelSoilContact:
    return WheelSoilContact(lunar_soil, lrv_wheel)


@pytest.fixture
def lrv_resistance(lrv_contact) -> WheelResistance:
    return WheelResistance(lrv_contact)


@pytest.fixture
def lrv_load() -> float:
    """W = 283.5 N per wheel. [N]"""
    return LRV_WHEEL_LOAD


@pytest.fixture
def check_input_types():
    """Check a formula function with one input type at a time (the pvlib convention).

    Plain floats must give a Python float; each argument in turn given as a list, a
    tuple or an ndarray of two equal values must give an ndarray of shape (2,) with
    the float's value; each argument given as shape (3, 1) with the first one as
    shape (4,) must broadcast to (3, 4); numpy scalars must give a float.
    """

    def check(function, **kwargs):
        expected = function(**kwargs)
        assert type(expected) is float, f"{function.__name__}: {type(expected).__name__}, not float"
        names = list(kwargs)
        for name in names:
            value = kwargs[name]
            variants = {"list": [value, value], "tuple": (value, value), "ndarray": np.array([value, value])}
            for kind, array in variants.items():
                out = function(**{**kwargs, name: array})
                assert isinstance(out, np.ndarray) and out.shape == (2,), (function.__name__, name, kind)
                # rtol 1e-14: the math (scalar) and numpy (array) backends evaluate the same
                # expression; libm and numpy may differ in the last bit of exp, sin, tan.
                assert_allclose(out, expected, rtol=1e-14, err_msg=f"{function.__name__}({name}={kind})")
            for kind, scalar in {"np.float64": np.float64(value), "0-d ndarray": np.array(value)}.items():
                out = function(**{**kwargs, name: scalar})
                assert np.shape(out) == (), (function.__name__, name, kind)
                assert_allclose(out, expected, rtol=1e-14, err_msg=f"{function.__name__}({name}={kind})")
        first = names[0]
        for name in names[1:]:
            out = function(**{**kwargs, first: [kwargs[first]] * 4, name: [[kwargs[name]]] * 3})
            assert np.shape(out) == (3, 4), (function.__name__, first, name)
            assert_allclose(out, expected, rtol=1e-14)  # as above: same expression, two backends

    return check
