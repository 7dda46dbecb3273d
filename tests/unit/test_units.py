"""terramech.units: the one place unit strings become SI floats."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from terramech import ParameterError
from terramech.units import format_quantity, to_si


@pytest.mark.parametrize("text, unit, expected", [
    ("81.8 cm", "m", 0.818),
    ("818 mm", "m", 0.818),
    ("0.023 km", "m", 23.0),
    ("33 deg", "rad", 0.5759587),   # 33 * pi / 180 = 0.5759587 rad
    ("33 degree", "rad", 0.5759587),
    ("1.4 kN/m^2", "N/m^2", 1400.0),
    ("820000 N/m^3", "N/m^3", 820000.0),
    ("0.82 N/cm^3", "N/m^3", 820000.0),  # the Lunar Sourcebook's unit (decision D1)
    ("5 ms", "s", 0.005),
    ("1.78 cm", "m", 0.0178),
    ("283.5 N", "N", 283.5),
    ("9.81 m/s**2", "m/s^2", 9.81),
    ("1 kg/(m*s^2)", "Pa", 1.0),
    ("990 N/m^2.1", "N/m^2.1", 990.0),  # k_c of a soil with n = 1.1
    ("-2 m", "m", -2.0),                # the sign is the caller's business
    ("  81.8 cm  ", "m", 0.818),
    ("1e-3 km", "m", 1.0),
])
def test_conversions(text, unit, expected):
    # rtol 1e-7: 0.5759587 has 7 figures; the others are exact up to a rounding or two.
    assert_allclose(to_si(text, unit), expected, rtol=1e-7)


@pytest.mark.parametrize("value, expected", [
    ("20 %", 0.2), ("20%", 0.2), ("0.2", 0.2), (0.2, 0.2), (1, 1.0), ("1.5 percent", 0.015),
])
def test_dimensionless(value, expected):
    # rtol 1e-15: one division by 100 at most.
    out = to_si(value, "")
    assert type(out) is float
    assert_allclose(out, expected, rtol=1e-15)


def test_returns_a_python_float():
    assert type(to_si("81.8 cm", "m")) is float


@pytest.mark.parametrize("value", ["0.818", 0.818, 1])
def test_missing_unit(value):
    with pytest.raises(ParameterError) as info:
        to_si(value, "m", field="diameter", where="rover.toml [wheel]")
    message = str(info.value)
    assert message.startswith("rover.toml [wheel] diameter = ")
    assert "has no unit" in message
    assert f'"{str(value).strip()} m"' in message  # the fix, spelled out
    assert info.value.field == "diameter"


@pytest.mark.parametrize("text, unit, expected", [
    ("0.818 kg", "m", "a quantity convertible to m"),
    ("33 m", "rad", "a quantity convertible to rad"),
    ("0.2 m", "", "a plain number"),
])
def test_wrong_unit(text, unit, expected):
    with pytest.raises(ParameterError, match="has the wrong unit") as info:
        to_si(text, unit, field="x")
    assert expected in str(info.value) and repr(text) in str(info.value)


@pytest.mark.parametrize("text", [
    "banana", "", "   ", "m",              # no number at all ("m" alone would be 1 m to pint)
    "5 m/", "/", "(1 m",                   # incomplete expressions (pint raised AssertionError on "5 m/")
    "1..2 m", "1.2.3 m", "2 3 m", "1 m 2",  # juxtaposed numbers (pint multiplies them: 0.2 m, 0.36 m, 6 m)
    "7~m&", "6;2?", "3 m)",                # stray characters pint skips
    "1,5 m",                               # a decimal comma
])
def test_garbage_text(text):
    with pytest.raises(ParameterError, match="is not a quantity pint can read") as info:
        to_si(text, "m", field="diameter")
    assert 'e.g. "1 m"' in str(info.value)


def test_garbage_dimensionless_text_suggests_a_number():
    with pytest.raises(ParameterError, match=r'e\.g\. "0\.2" or "20 %"'):
        to_si("fast", "", field="slip")


@pytest.mark.parametrize("value", ["nan m", "inf m", "1e400 m", math.nan, math.inf])
def test_non_finite(value):
    unit = "m" if isinstance(value, str) else ""
    with pytest.raises(ParameterError, match="is not a finite number"):
        to_si(value, unit)


@pytest.mark.parametrize("value", [True, None, [1.0], {"m": 1}])
def test_not_a_quantity(value):
    with pytest.raises(ParameterError, match="quantity"):
        to_si(value, "m")


def test_format_quantity():
    assert format_quantity(0.818, "m") == "0.818 m"
    assert format_quantity(0.2, "") == "0.2"
    assert format_quantity(1234567.0, "N", digits=3) == "1.23e+06 N"
