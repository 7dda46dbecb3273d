"""SoilParameter and the bundled presets (white paper Table 1, decisions D1, D2, D9)."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from terramech import ParameterError, SoilParameter, soil_presets
from terramech.soil import SoilPreset


def test_lunar_white_paper_preset_is_table_1(lunar_soil):
    assert lunar_soil.name == "lunar-white-paper"
    assert lunar_soil.n == 1.0
    assert lunar_soil.k_c == 1400.0
    # decision D1: Table 1 and the Lunar Sourcebook give 820000 N/m^3 (section III.A.1 says 830000).
    assert lunar_soil.k_phi == 820000.0
    assert lunar_soil.cohesion == 170.0
    # decision D2: phi = 33 deg, stored in radians.
    assert lunar_soil.friction_angle == math.radians(33.0)
    assert lunar_soil.unit_weight == 2470.0
    assert lunar_soil.shear_modulus == 0.018  # Table 1: K = 0.018 m
    assert "Table 1" in lunar_soil.source


@pytest.mark.parametrize("field, hand, table", [
    # Hand values as in test_formulas_bearing.py (eqs. 12-14, 20-21 at 33 deg).
    ("N_q", 32.22988, "32.23"),
    ("N_c", 48.08980, "48.09"),
    ("N_gamma", 33.26977, "33.27"),
    ("K_c", 33.36807, "33.37"),
    ("K_gamma", 72.77184, "72.77"),
])
def test_table_1_constants_from_the_preset(lunar_soil, field, hand, table):
    value = getattr(lunar_soil, field)
    assert type(value) is float
    assert_allclose(value, hand, rtol=1e-6)  # rtol 1e-6: the hand values have 7 significant figures
    assert f"{value:.4g}" == table  # decision D2: Table 1 to 4 significant figures


def test_lunar_sourcebook_preset():
    soil = SoilParameter.from_preset("lunar-sourcebook")
    assert soil.k_phi == 820000.0  # decision D1 (Lunar Sourcebook Table 9.14: 0.82 N/cm^3)
    assert soil.friction_angle == math.radians(35.0)
    assert soil.shear_modulus == 0.0178  # the paper's "about 1.78 cm"
    # N_q at 35 deg, hand value from test_formulas_bearing.py; rtol 1e-6: 7 figures.
    assert_allclose(soil.N_q, 41.43973, rtol=1e-6)


def test_every_preset_loads_and_cites_its_source():
    presets = soil_presets()
    assert "lunar-white-paper" in presets and "dry-sand-lll" in presets
    for name, preset in presets.items():
        assert isinstance(preset, SoilPreset)
        assert preset.source.strip(), name
        soil = SoilParameter.from_preset(name)
        assert soil.name == name
        assert 0.0 <= soil.friction_angle < math.pi / 2  # the csv's degrees became radians
        for key, value in soil.as_dict().items():
            assert value is None or math.isfinite(value), (name, key)


def test_presets_store_radians():
    # dry-sand-lll: phi = 28 deg in the csv; 28 * pi / 180 = 0.4886922 rad; rtol 1e-7: 8 figures.
    assert_allclose(soil_presets()["dry-sand-lll"].friction_angle, 0.48869219, rtol=1e-7)


def test_preset_overrides_fill_missing_values():
    soil = SoilParameter.from_preset("dry-sand-lll", unit_weight=15000.0, shear_modulus=0.025)
    assert soil.unit_weight == 15000.0 and soil.shear_modulus == 0.025
    assert soil.k_c == 990.0 and soil.n == 1.1  # the rest from the preset


# ----------------------------------------------------------------------------- decision D2: overrides


def test_n_c_override_and_k_c_follows(lunar_soil):
    soil = SoilParameter.from_preset("lunar-white-paper", N_c=50.0)
    assert soil.N_c == 50.0
    # K_c = (N_c - tan phi) cos^2 phi = (50 - 0.6494076) * 0.7033683 = 34.71164; rtol 1e-6: 7 figures.
    assert_allclose(soil.K_c, 34.71164, rtol=1e-6)
    # the factors that do not depend on N_c stay derived from phi
    assert soil.N_q == lunar_soil.N_q and soil.N_gamma == lunar_soil.N_gamma
    assert soil.K_gamma == lunar_soil.K_gamma


def test_n_gamma_override_and_k_gamma_follows(lunar_soil):
    soil = lunar_soil.replace(N_gamma=33.27)
    assert soil.N_gamma == 33.27
    # K_gamma = (2 * 33.27 / 0.6494076 + 1) * 0.7033683 = 72.77233; rtol 1e-6: 7 figures.
    assert_allclose(soil.K_gamma, 72.77233, rtol=1e-6)
    assert soil.K_c == lunar_soil.K_c


def test_direct_k_overrides(lunar_soil):
    soil = lunar_soil.replace(K_c=33.37, K_gamma=72.77)  # Table 1 as printed
    assert (soil.K_c, soil.K_gamma) == (33.37, 72.77)
    assert soil.N_c == lunar_soil.N_c  # no back-propagation to N_c


def test_replace_recomputes_derived_constants(lunar_soil):
    soil = lunar_soil.replace(friction_angle=math.radians(35.0))
    assert_allclose(soil.N_q, 41.43973, rtol=1e-6)  # as test_lunar_sourcebook_preset
    assert lunar_soil.N_q == SoilParameter.from_preset("lunar-white-paper").N_q  # original untouched


def test_replace_keeps_overrides():
    soil = SoilParameter.from_preset("lunar-white-paper", N_c=50.0).replace(friction_angle=math.radians(35.0))
    assert soil.N_c == 50.0
    # K_c follows the kept override at the new angle: (50 - tan 35 deg) cos^2 35 deg
    #   = (50 - 0.7002075) * 0.6710101 = 33.08066; rtol 1e-6: 7 figures.
    assert_allclose(soil.K_c, 33.08066, rtol=1e-6)


# ----------------------------------------------------------------------------- decision D9: phi = 0


def test_cohesive_soil_uses_the_limits():
    clay = SoilParameter(k_c=12700.0, k_phi=1555950.0, n=0.13, cohesion=68950.0, friction_angle=0.0,
                         unit_weight=18000.0, shear_modulus=0.01)
    assert clay.N_c == 1.5 * math.pi + 1.0  # 5.712389
    assert clay.K_c == 1.5 * math.pi + 1.0
    assert clay.N_gamma == 0.0
    assert_allclose(clay.N_q, 1.0, rtol=1e-15)  # 1 / (2 cos^2(pi/4)): one rounding
    assert_allclose(clay.K_gamma, 9.0, rtol=1e-15)  # (4 (N_q + 1) + 1) cos^2(0): as N_q


def test_n_gamma_override_at_zero_friction_angle_needs_k_gamma():
    # eq. (21) divides by tan(0); with an explicit N_gamma the limit is not known.
    with pytest.raises(ParameterError, match="K_gamma") as info:
        SoilParameter(1400.0, 820000.0, 1.0, 170.0, 0.0, N_gamma=1.0)
    assert info.value.field == "K_gamma"
    soil = SoilParameter(1400.0, 820000.0, 1.0, 170.0, 0.0, N_gamma=1.0, K_gamma=9.0)
    assert (soil.N_gamma, soil.K_gamma) == (1.0, 9.0)


# ----------------------------------------------------------------------------- behaviour of the class


def test_integers_are_stored_as_floats():
    soil = SoilParameter(1400, 820000, 1, 170, 0)
    assert all(type(v) is float for v in (soil.k_c, soil.k_phi, soil.n, soil.cohesion, soil.friction_angle))


def test_optional_fields_default_to_none():
    soil = SoilParameter(1400.0, 820000.0, 1.0, 170.0, 0.5)
    assert soil.unit_weight is None and soil.shear_modulus is None


def test_soil_is_immutable(lunar_soil):
    with pytest.raises(AttributeError, match="replace"):
        lunar_soil.k_c = 0.0


def test_equality_and_hash():
    a = SoilParameter.from_preset("lunar-white-paper")
    b = SoilParameter.from_preset("lunar-white-paper")
    assert a == b and hash(a) == hash(b)
    assert a != a.replace(cohesion=171.0)
    assert len({a, b}) == 1


def test_as_dict_has_every_field_and_constant(lunar_soil):
    d = lunar_soil.as_dict()
    assert set(d) == {"k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus",
                      "N_q", "N_c", "N_gamma", "K_c", "K_gamma"}
    assert d["k_phi"] == 820000.0


def test_repr_names_the_preset(lunar_soil):
    assert repr(lunar_soil).startswith("SoilParameter(name='lunar-white-paper', k_c=1400.0")


def test_require_returns_the_value_or_names_the_user(lunar_soil):
    assert lunar_soil.require("shear_modulus", "traction") == 0.018
    sand = SoilParameter.from_preset("dry-sand-lll")
    with pytest.raises(ParameterError) as info:
        sand.require("shear_modulus", "the tractive force (eq. 23)")
    assert info.value.field == "shear_modulus"
    message = str(info.value)
    assert "'dry-sand-lll'" in message and "the tractive force (eq. 23)" in message
    assert "shear_modulus=..." in message


def test_an_explicit_N_q_carries_through_to_N_c_N_gamma_and_the_K():
    import math as _m

    # phi = 33 deg, tan = 0.6494076, sin(4 phi) = sin(132 deg) = 0.7431448, cos^2 = 0.7033683
    # N_q = 30: N_c = 29 / 0.6494076 = 44.65608; N_gamma = 2 * 31 * 0.6494076 / (1 + 0.4 * 0.7431448)
    # = 40.262271 / 1.2972579 = 31.03721; K_c = (44.65608 - 0.6494076) * 0.7033683 = 30.95290
    # K_gamma = (4 * 31 / 1.2972579 + 1) * 0.7033683 = 96.586157 * 0.7033683 = 67.93570
    soil = SoilParameter.from_preset("lunar-white-paper", N_q=30.0)
    assert soil.N_q == 30.0
    assert soil.N_c == pytest.approx(44.65608, rel=1e-6)      # literals to 7 figures
    assert soil.N_gamma == pytest.approx(31.03721, rel=1e-6)
    assert soil.K_c == pytest.approx(30.95290, rel=1e-6)
    assert soil.K_gamma == pytest.approx(67.93570, rel=1e-6)
    assert _m.isclose(soil.friction_angle, _m.radians(33.0))
