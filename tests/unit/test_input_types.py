"""Strict input types at the Python API: flags are booleans, counts are numbers, shapes are named.

``"no"`` and ``"false"`` are truthy strings, so a flag given as one would silently do the
opposite of what was meant; these must be refused.  Mismatched array shapes must be
reported with the argument names, not as numpy's anonymous broadcasting error.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import terramech
from terramech import ParameterError, WheelParameter
from terramech.formulas import shear_displacement_factor, smooth_tractive_force
from terramech.units import to_si


@pytest.mark.parametrize("flag", ["braked", "bulldozing"])
@pytest.mark.parametrize("value", ["no", "false", "True", 0, 1, None, 1.0])
def test_flags_must_be_booleans(lrv_resistance, lrv_load, flag, value):
    with pytest.raises(TypeError, match=rf"WheelResistance.evaluate: {flag} must be True or False"):
        lrv_resistance.evaluate(lrv_load, 0.2, **{flag: value})


def test_numpy_bools_and_boolean_arrays_are_flags(lrv_resistance, lrv_load):
    # R_r = c_f W: braked 0.2 x 283.5 N = 56.7 N, released 0.05 x 283.5 N = 14.175 N (rel 1e-12: two roundings)
    assert lrv_resistance.evaluate(lrv_load, 0.2, braked=np.bool_(True)).rolling == pytest.approx(56.7, rel=1e-12)
    rolling = lrv_resistance.evaluate(lrv_load, 0.2, braked=np.array([True, False])).rolling
    np.testing.assert_allclose(rolling, [56.7, 14.175], rtol=1e-12)
    assert lrv_resistance.evaluate(lrv_load, 0.2, bulldozing=np.bool_(False)).bulldozing == 0.0


@pytest.mark.parametrize("count", ["16", None, [16]])
def test_grouser_count_must_be_a_number(count):
    with pytest.raises(TypeError, match="WheelParameter.grouser_count must be a whole number"):
        WheelParameter(0.818, 0.23, grouser_count=count)


@pytest.mark.parametrize("args, error, needle", [
    ((None, 10.0, 0.409), TypeError, "slip_ratio: speed must be a number"),
    ((1.0, None, 0.409), TypeError, "slip_ratio: angular_speed must be a number"),
    ((1.0, 10.0, None), TypeError, "slip_ratio: radius must be a number"),
    (("1 m/s", 10.0, 0.409), TypeError, "slip_ratio: speed"),
    ((math.nan, 10.0, 0.409), ParameterError, "slip_ratio.speed = nan is not a finite number"),
    ((1.0, math.inf, 0.409), ParameterError, "slip_ratio.angular_speed = inf"),
    ((1.0, 10.0, -0.409), ParameterError, "slip_ratio.radius = -0.409 m is outside (0.0, inf)"),
    ((1.0, 10.0, 0.0), ParameterError, "slip_ratio.radius = 0.0 m"),
    ((1.0, 10.0, np.array([0.4, -0.4])), ParameterError, "slip_ratio.radius = -0.4 m"),
    ((np.ones(2), np.ones(3), 0.409), ParameterError, "speed (2,), angular_speed (3,)"),
])
def test_slip_ratio_checks_its_inputs(args, error, needle):
    with pytest.raises(error) as info:
        terramech.slip_ratio(*args)
    assert needle in str(info.value), str(info.value)


def test_slip_ratio_still_computes():
    # omega r = 10 x 0.409 = 4.09 m/s > V = 1 m/s: s = 1 - 1 / 4.09 = 0.75550...
    assert terramech.slip_ratio(1.0, 10.0, 0.409) == pytest.approx(1.0 - 1.0 / 4.09, rel=1e-15)


def test_evaluate_names_mismatched_shapes(lrv_resistance):
    with pytest.raises(ParameterError, match=r"WheelResistance.evaluate: .*normal_load \(3,\), slip \(4,\)"):
        lrv_resistance.evaluate(np.full(3, 283.5), np.full(4, 0.2))


def test_formula_names_mismatched_shapes():
    with pytest.raises(ParameterError, match=r"shear_displacement_factor: .*slip \(2,\), contact_length \(3,\)"):
        shear_displacement_factor(np.full(2, 0.2), np.full(3, 0.12), 0.018)
    with pytest.raises(ParameterError, match=r"smooth_tractive_force: .*normal_load \(2,\), contact_length \(3,\)"):
        smooth_tractive_force(0.2, np.full(2, 283.5), np.full(3, 0.12), 0.23, 170.0, 0.576, 0.018)


def test_broadcastable_shapes_still_broadcast():
    assert shear_displacement_factor(np.full((2, 1), 0.2), np.full(3, 0.12), 0.018).shape == (2, 3)


@pytest.mark.parametrize("load", [1e300, 1e11])
def test_absurd_wheel_load_is_refused(lrv_resistance, load):
    with pytest.raises(ParameterError, match=r"normal_load = .* N is outside loads up to 1e\+10 N"):
        lrv_resistance.evaluate(load, 0.2)


def test_close_fractional_powers_convert():
    # n + 1 = 2.234567 may be 2.2345670000000002 in floating point; the unit must still match
    assert to_si("1.4 kN/m^2.234567", f"N/m^{1.234567 + 1.0!r}") == pytest.approx(1400.0, rel=1e-12)
    with pytest.raises(ParameterError, match="wrong unit"):
        to_si("1.4 kN/m^2.3", "N/m^2.234567")
