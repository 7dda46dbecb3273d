"""Every ParameterError names the field, the value, the allowed range and a hint (STYLE 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from terramech import (
    ConfigError,
    ParameterError,
    SoilParameter,
    TerramechError,
    WheelParameter,
    WheelResistance,
    WheelSoilContact,
)
from terramech.errors import check_finite, check_range, suggest


def raises(call, *needles, field=None):
    """The ParameterError raised by ``call``, after checking its message and ``field``."""
    with pytest.raises(ParameterError) as info:
        call()
    message = str(info.value)
    for needle in needles:
        assert needle in message, f"{needle!r} not in {message!r}"
    if field is not None:
        assert info.value.field == field
    return info.value


def test_parameter_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)
    assert issubclass(ParameterError, TerramechError)
    assert issubclass(ConfigError, ValueError)


# ----------------------------------------------------------------------------- WheelParameter


@pytest.mark.parametrize("kwargs, field, value, hint", [
    (dict(diameter=-0.818, width=0.23), "diameter", "-0.818 m", "metres"),
    (dict(diameter=0.0, width=0.23), "diameter", "0.0 m", "0.818 m"),
    (dict(diameter=0.818, width=-0.23), "width", "-0.23 m", "metres"),
    (dict(diameter=0.818, width=0.0), "width", "0.0 m", "0.23 m"),
])
def test_nonpositive_wheel_size(kwargs, field, value, hint):
    error = raises(lambda: WheelParameter(**kwargs), f"WheelParameter.{field} = {value}", "(0.0, inf", hint,
                   field=field)
    assert error.value == float(value.split()[0])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_wheel_size(bad):
    raises(lambda: WheelParameter(diameter=bad, width=0.23), f"WheelParameter.diameter = {bad!r}",
           "not a finite number", "(0.0, inf", "metres", field="diameter")


@pytest.mark.parametrize("field", ["rolling_coefficient", "braked_rolling_coefficient"])
def test_rolling_coefficient_out_of_range(field):
    # 5.0 looks like "5 %": the hint says c_f is a ratio.
    raises(lambda: WheelParameter(0.818, 0.23, **{field: 5.0}), f"WheelParameter.{field} = 5.0", "[0.0, 1.0]",
           "not a percentage", field=field)


def test_grouser_height_without_grousers():
    raises(lambda: WheelParameter(0.818, 0.23, grouser_height=0.02),
           "WheelParameter.grouser_height = 0.02 m", "grouser_count = 0", "set grouser_count", "grouser_height=0.0",
           field="grouser_height")


@pytest.mark.parametrize("height", [0.409, 0.5, -0.01])
def test_grouser_height_out_of_range(height):
    raises(lambda: WheelParameter(0.818, 0.23, grouser_count=16, grouser_height=height),
           f"WheelParameter.grouser_height = {height!r} m", "[0, D/2 = 0.409 m)", "metres", field="grouser_height")


@pytest.mark.parametrize("count", [2.5, -1, True, math.nan])
def test_grouser_count_not_a_whole_number(count):
    raises(lambda: WheelParameter(0.818, 0.23, grouser_count=count),
           f"WheelParameter.grouser_count = {count!r}", "whole number >= 0", field="grouser_count")


# ----------------------------------------------------------------------------- SoilParameter


def lunar(**changes):
    return SoilParameter.from_preset("lunar-white-paper", **changes)


@pytest.mark.parametrize("n", [3.0, 3.5, 0.0, -1.0])
def test_sinkage_exponent_outside_0_3(n):
    # decision D8: eq. (8) has (3 - n) and is only meaningful for 0 < n < 3.
    raises(lambda: lunar(n=n), f"SoilParameter.n = {n!r}", "(0.0, 3.0)", "decision D8", "0 < n < 3", field="n")


def test_friction_angle_in_degrees():
    error = raises(lambda: lunar(friction_angle=33.0),
                   "SoilParameter.friction_angle = 33.0 rad is outside [0, pi/2).",
                   "Angles are radians in the Python API; did you mean math.radians(33.0)?",
                   field="friction_angle")
    assert error.value == 33.0


@pytest.mark.parametrize("phi", [-0.1, math.pi / 2, 2.0])
def test_friction_angle_out_of_range(phi):
    raises(lambda: lunar(friction_angle=phi), f"SoilParameter.friction_angle = {phi!r} rad", "[0, pi/2)",
           "math.radians", field="friction_angle")


def test_friction_angle_whose_factors_overflow():
    # phi = 1.57 rad: (3 pi/2 - phi) tan(phi) = 3.1424 * 1255.8 = 3946 > 709.8, so exp overflows.
    # The math backend raises OverflowError there; the class reports it as a ParameterError.
    raises(lambda: lunar(friction_angle=1.57), "SoilParameter.friction_angle = 1.57 rad", "overflow",
           "below about 1.5 rad", field="friction_angle")


def test_negative_cohesion():
    raises(lambda: lunar(cohesion=-170.0), "SoilParameter.cohesion = -170.0 Pa", "[0.0, inf", "170 Pa",
           field="cohesion")


@pytest.mark.parametrize("field, value, allowed, hint", [
    ("k_c", -1400.0, "[0, 1e8]", "1400 N/m^2"),
    ("k_phi", 0.0, "[1e3, 1e10]", "820000 N/m^3"),
    ("unit_weight", 0.0, "(0.0, inf", "density times gravity"),
    ("shear_modulus", -1.78, "(0.0, inf", "metres"),  # 1.78 cm passed as -1.78 by mistake
])
def test_other_soil_fields_out_of_range(field, value, allowed, hint):
    raises(lambda: lunar(**{field: value}), f"SoilParameter.{field} = {value!r}", allowed, hint, field=field)


@pytest.mark.parametrize("field", ["k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight",
                                   "shear_modulus"])
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_soil_values(field, bad):
    raises(lambda: lunar(**{field: bad}), f"SoilParameter.{field} = {bad!r}", "not a finite number", "allowed",
           field=field)


@pytest.mark.parametrize("key", ["N_q", "N_c", "N_gamma", "K_c", "K_gamma"])
def test_negative_factor_override(key):
    raises(lambda: lunar(**{key: -1.0}), f"SoilParameter.{key} = -1.0", "[0.0, inf",
           f"Leave {key} out to derive it from friction_angle", field=key)


def test_unknown_preset_suggests_the_closest_name():
    error = raises(lambda: SoilParameter.from_preset("lunar-white-papr"),
                   "SoilParameter preset 'lunar-white-papr' is unknown; did you mean 'lunar-white-paper'?",
                   "Known presets: lunar-white-paper, lunar-sourcebook", field="preset")
    assert error.value == "lunar-white-papr"


def test_unknown_preset_without_a_close_name():
    raises(lambda: SoilParameter.from_preset("basalt"),
           "SoilParameter preset 'basalt' is unknown. Known presets: lunar-white-paper", field="preset")


def test_preset_without_shear_modulus_refuses_traction(lrv_wheel):
    # dry-sand-lll (Wong Table 2.3) gives neither K nor a unit weight.
    resistance = WheelResistance(WheelSoilContact(SoilParameter.from_preset("dry-sand-lll"), lrv_wheel))
    error = raises(lambda: resistance.evaluate(283.5, 0.2),
                   "SoilParameter.shear_modulus is not given for soil 'dry-sand-lll'", "tractive force (eq. 23)",
                   "pass shear_modulus=...", "SoilParameter.from_preset('dry-sand-lll', shear_modulus=...)",
                   field="shear_modulus")
    assert error.value is None


def test_soil_without_unit_weight_refuses_the_safe_load(lrv_wheel):
    contact = WheelSoilContact(SoilParameter.from_preset("dry-sand-lll"), lrv_wheel)
    raises(lambda: contact.evaluate(283.5), "SoilParameter.unit_weight is not given", "safe load (eq. 11)",
           "unit_weight=...", field="unit_weight")


# ----------------------------------------------------------------------------- evaluate()


@pytest.mark.parametrize("slip, shown", [(1.5, "1.5"), (-1.01, "-1.01"), (20.0, "20.0")])
def test_slip_outside_minus_one_one(lrv_resistance, slip, shown):
    # 20.0 is "20 %" passed as a number: the hint says 0.2 means 20 %.
    raises(lambda: lrv_resistance.evaluate(283.5, slip), f"WheelResistance.evaluate.slip = {shown}",
           "[-1.0, 1.0]", "(0.2 means 20 %)", field="slip")


def test_slip_array_reports_the_first_bad_element(lrv_resistance):
    raises(lambda: lrv_resistance.evaluate(283.5, [0.1, 1.5, -2.0]),
           "WheelResistance.evaluate.slip = 1.5 (first of 2 bad elements)", "[-1.0, 1.0]", field="slip")


@pytest.mark.parametrize("load", [math.nan, math.inf, -math.inf])
def test_non_finite_normal_load(lrv_resistance, lrv_contact, load):
    raises(lambda: lrv_resistance.evaluate(load, 0.2), f"WheelResistance.evaluate.normal_load = {load!r}",
           "not a finite number", "allowed finite numbers", field="normal_load")
    raises(lambda: lrv_contact.evaluate(load), f"WheelSoilContact.evaluate.normal_load = {load!r}",
           "not a finite number", field="normal_load")


def test_non_finite_normal_load_in_an_array(lrv_resistance):
    raises(lambda: lrv_resistance.evaluate(np.array([283.5, np.nan, np.inf]), 0.2),
           "normal_load = nan (first of 2 bad elements)", "not a finite number", field="normal_load")


@pytest.mark.parametrize("kwargs, field", [
    (dict(speed=math.nan, angular_speed=1.0), "speed"),
    (dict(speed=1.0, angular_speed=math.inf), "angular_speed"),
    (dict(slip=math.nan), "slip"),
])
def test_non_finite_motion(lrv_resistance, kwargs, field):
    raises(lambda: lrv_resistance.evaluate(283.5, **kwargs), f"WheelResistance.evaluate.{field} = ",
           "not a finite number", field=field)


@pytest.mark.parametrize("kwargs, needle", [
    (dict(slip=0.1, speed=1.0, angular_speed=1.0), "not both"),
    (dict(speed=1.0), "give both speed and angular_speed"),
    (dict(angular_speed=1.0), "give both speed and angular_speed"),
])
def test_ambiguous_motion_is_a_type_error(lrv_resistance, kwargs, needle):
    with pytest.raises(TypeError, match=needle):
        lrv_resistance.evaluate(283.5, **kwargs)


def test_classes_check_their_parts(lunar_soil, lrv_wheel):
    with pytest.raises(TypeError, match="WheelSoilContact.soil must be a SoilParameter, not WheelParameter"):
        WheelSoilContact(lrv_wheel, lunar_soil)
    with pytest.raises(TypeError, match="WheelSoilContact.wheel must be a WheelParameter"):
        WheelSoilContact(lunar_soil, None)
    with pytest.raises(TypeError, match="WheelResistance.contact must be a WheelSoilContact, not SoilParameter"):
        WheelResistance(lunar_soil)


# ----------------------------------------------------------------------------- the helpers


def test_check_range_returns_the_value_unchanged():
    assert check_range("X", "a", 2.0, "m", low=0.0) == 2.0
    array = np.array([1.0, 2.0])
    assert check_range("X", "a", array, "m", low=0.0) is array


def test_check_range_bounds_open_and_closed():
    assert check_range("X", "a", 0.0, "m", low=0.0) == 0.0
    with pytest.raises(ParameterError, match=r"X\.a = 0\.0 m is outside \(0\.0, 1\.0\]\. hint"):
        check_range("X", "a", 0.0, "m", low=0.0, high=1.0, low_open=True, hint="hint")
    with pytest.raises(ParameterError, match=r"outside \[0\.0, 1\.0\)"):
        check_range("X", "a", 1.0, "", low=0.0, high=1.0, high_open=True)


def test_check_finite_converts():
    assert type(check_finite("X", "a", 3, "N")) is float
    out = check_finite("X", "a", [1, 2], "N")
    assert isinstance(out, np.ndarray) and out.dtype == float
    with pytest.raises(ParameterError, match="X.a = nan is not a finite number"):
        check_finite("X", "a", float("nan"), "N")


def test_suggest():
    assert suggest("friction_angel", ["friction_angle", "cohesion"]) == "; did you mean 'friction_angle'?"
    assert suggest("zzz", ["friction_angle", "cohesion"]) == ""


def test_config_error_collects_every_problem():
    error = ConfigError(["[soil] unknown key 'friction_angel'", "[wheel] diameter missing"], source="rover.toml")
    assert error.errors == ["[soil] unknown key 'friction_angel'", "[wheel] diameter missing"]
    assert str(error) == "rover.toml: [soil] unknown key 'friction_angel'\nrover.toml: [wheel] diameter missing"
