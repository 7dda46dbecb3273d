"""Physics-sanity properties over the valid domain (hypothesis).

The domain is what SoilParameter and WheelParameter accept, bounded to physical
magnitudes: k_c in [0, 1e6], k_phi in [1e3, 1e8], n in (0, 3), c in [0, 1e5] Pa,
phi in [0, 45 deg] (up to 80 deg for the finiteness checks), gamma in [100, 3e4] N/m^3,
K in [1e-4, 0.1] m; D in [0.1, 3] m, b in [0.02, 1] m, up to 40 grousers of height
up to D/4 (zero and subnormal heights included); loads from -1 kN (no contact) to
10 MN (deeply embedded); slip in [-1, 1].  numpy warnings are errors in this suite
(pyproject filterwarnings), so every property also checks "no warning".
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from terramech import SoilParameter, WheelForces, WheelParameter, WheelResistance, WheelSoilContact
from terramech import formulas as f

FIELDS = tuple(WheelForces.__dataclass_fields__)
FAST = settings(max_examples=150, deadline=None)
# Tiny loads (1e-157 N is in the domain) give subnormal forces, which carry only a few significant
# bits; an absolute slack of 1e-300 N, far below anything physical, keeps the relative checks honest.
TINY = 1e-300


def reals(low, high, **kwargs):
    return st.floats(low, high, allow_nan=False, allow_infinity=False, **kwargs)


@st.composite
def soils(draw, max_friction_deg=45.0):
    return SoilParameter(
        k_c=draw(reals(0.0, 1e6)),
        k_phi=draw(reals(1e3, 1e8)),
        n=draw(reals(0.0, 3.0, exclude_min=True, exclude_max=True)),
        cohesion=draw(reals(0.0, 1e5)),
        friction_angle=draw(reals(0.0, math.radians(max_friction_deg))),
        unit_weight=draw(reals(100.0, 3e4)),
        shear_modulus=draw(reals(1e-4, 0.1)),
    )


@st.composite
def wheels(draw):
    diameter = draw(reals(0.1, 3.0))
    count = draw(st.integers(0, 40))
    height = draw(reals(0.0, diameter / 4)) if count else 0.0
    return WheelParameter(diameter=diameter, width=draw(reals(0.02, 1.0)),
                          rolling_coefficient=draw(reals(0.0, 1.0)), braked_rolling_coefficient=draw(reals(0.0, 1.0)),
                          grouser_count=count, grouser_height=height)


loads = reals(-1e3, 1e7)
positive_loads = reals(1e-3, 1e7)
slips = reals(-1.0, 1.0)


def model(soil, wheel):
    return WheelResistance(WheelSoilContact(soil, wheel))


# ----------------------------------------------------------------------------- sinkage, eq. (8)


@FAST
@given(soils(), wheels(), positive_loads, positive_loads)
def test_sinkage_rises_with_load(soil, wheel, w1, w2):
    assume(w2 > w1 * (1 + 1e-6))  # a relative step the result can resolve
    contact = WheelSoilContact(soil, wheel)
    assert contact.evaluate(w1).sinkage < contact.evaluate(w2).sinkage


@FAST
@given(soils(), wheels(), positive_loads, reals(1e3, 1e8))
def test_sinkage_falls_with_k_phi(soil, wheel, load, k_phi):
    assume(abs(k_phi / soil.k_phi - 1.0) > 1e-6)
    soft, stiff = sorted([soil, soil.replace(k_phi=k_phi)], key=lambda s: s.k_phi)
    assert WheelSoilContact(soft, wheel).evaluate(load).sinkage > WheelSoilContact(stiff, wheel).evaluate(load).sinkage


@FAST
@given(soils(), wheels(), loads)
def test_eq9_equals_eq7_at_eq8(soil, wheel, load):
    args = (wheel.width, soil.k_c, soil.k_phi, soil.n)
    z = f.sinkage(load, wheel.diameter, *args)
    # rtol 1e-11: two algebraically identical paths whose powers (exponents up to ~6) round differently;
    # atol TINY for subnormal results.
    assert_allclose(f.compression_resistance_from_load(load, wheel.diameter, *args),
                    f.compression_resistance(z, *args), rtol=1e-11, atol=TINY)


@FAST
@given(soils(), wheels(), loads)
def test_contact_geometry_bounds(soil, wheel, load):
    state = WheelSoilContact(soil, wheel).evaluate(load)
    assert 0.0 <= state.contact_angle <= math.pi / 2
    # rtol 1e-15 above the bound: pi D / 4 is (D/2)(pi/2) rounded once more.
    assert 0.0 <= state.contact_length <= math.pi * wheel.diameter / 4 * (1 + 1e-15)
    assert state.embedded == (state.sinkage >= wheel.diameter / 2)


# ----------------------------------------------------------------------------- thrust, eqs. (23), (26)


@FAST
@given(soils(), wheels(), loads, slips, slips)
def test_thrust_rises_with_slip(soil, wheel, load, s1, s2):
    s1, s2 = sorted((s1, s2))
    resistance = model(soil, wheel)
    low, high = resistance.evaluate(load, s1), resistance.evaluate(load, s2)
    # Slack 1e-13 of the ideal thrust: the slip bracket switches from its series to its closed form at
    # x = 1e-2 and the two branches differ by up to 4e-14 relative (test_formulas_traction.py).
    assert low.tractive_force <= high.tractive_force + 1e-13 * low.ideal_tractive_force + TINY


@FAST
@given(soils(), wheels(), loads, slips)
def test_thrust_is_odd_in_slip(soil, wheel, load, slip):
    resistance = model(soil, wheel)
    forward, backward = resistance.evaluate(load, slip), resistance.evaluate(load, -slip)
    assert backward.tractive_force == -forward.tractive_force  # decision D4, exactly
    assert resistance.evaluate(load, 0.0).tractive_force == 0.0  # decision D5, exactly


@FAST
@given(soils(), wheels(), loads, slips)
def test_thrust_is_bounded_by_max_and_ideal(soil, wheel, load, slip):
    forces = model(soil, wheel).evaluate(load, slip)
    # rtol 1e-15: f(|s|) <= f(1) up to the rounding of the bracket; max <= ideal since f(1) < 1.
    assert abs(forces.tractive_force) <= forces.max_tractive_force * (1 + 1e-15) + TINY
    assert 0.0 <= forces.max_tractive_force <= forces.ideal_tractive_force


@FAST
@given(soils(), wheels(), loads, reals(0.0, 1.0))
def test_grousers_only_add_thrust(soil, wheel, load, slip):
    smooth = model(soil, wheel.replace(grouser_count=0, grouser_height=0.0)).evaluate(load, slip)
    forces = model(soil, wheel).evaluate(load, slip)
    # Both brackets of eq. (26) are >= 1; rtol 1e-15: equality when h_g = 0, up to rounding.
    assert forces.tractive_force >= smooth.tractive_force * (1 - 1e-15) - TINY


# ----------------------------------------------------------------------------- bulldozing, eq. (17)


@FAST
@given(soils(max_friction_deg=45.0), wheels(), positive_loads, positive_loads)
def test_bulldozing_rises_with_sinkage(soil, wheel, w1, w2):
    # Eq. (17) as a function of z (alpha and l_0 follow z) is monotone for phi up to 45 deg; it is
    # not for steep friction angles at deep sinkage (about phi >= 60 deg, z > 0.2 D), where the
    # wedge factor sin(alpha + phi) / sin(alpha) falls faster than z c K_c grows.
    w1, w2 = sorted((w1, w2))
    resistance = model(soil, wheel)
    low, high = resistance.evaluate(w1, 0.0), resistance.evaluate(w2, 0.0)
    assert low.sinkage <= high.sinkage
    # rtol 1e-14: the tan form of the wedge factor is within 1e-14 of the printed one (bekker.py).
    assert low.bulldozing <= high.bulldozing * (1 + 1e-14) + TINY


@FAST
@given(soils(), wheels(), positive_loads, slips)
def test_trailing_wheel_never_bulldozes(soil, wheel, load, slip):
    resistance = model(soil, wheel)
    trailing, leading = resistance.evaluate(load, slip, bulldozing=False), resistance.evaluate(load, slip)
    assert trailing.bulldozing == 0.0 <= leading.bulldozing
    assert trailing.total_resistance <= leading.total_resistance


# ----------------------------------------------------------------------------- finiteness


@FAST
@given(soils(max_friction_deg=80.0), wheels(), loads, slips, st.booleans(), st.booleans())
def test_every_field_is_finite(soil, wheel, load, slip, bulldozing, braked):
    forces = model(soil, wheel).evaluate(load, slip, bulldozing=bulldozing, braked=braked)
    for name in FIELDS:
        value = getattr(forces, name)
        assert isinstance(value, (float, bool)), name
        assert math.isfinite(value), name


@FAST
@given(soils(max_friction_deg=80.0), wheels(), st.lists(loads, min_size=1, max_size=4),
       st.lists(slips, min_size=1, max_size=4))
def test_every_field_is_finite_for_arrays(soil, wheel, load_list, slip_list):
    loads_column = np.array(load_list)[:, None]
    forces = model(soil, wheel).evaluate(loads_column, np.array(slip_list))
    shape = (len(load_list), len(slip_list))
    for name in FIELDS:
        value = getattr(forces, name)
        assert value.shape == shape, name
        assert np.isfinite(value.astype(float)).all(), name


# ----------------------------------------------------------------------------- slip, eq. (22)


@FAST
@given(reals(-50.0, 50.0), reals(-100.0, 100.0), reals(0.05, 2.0))
def test_slip_ratio_is_bounded_and_matches_the_definitions(speed, angular_speed, radius):
    s = f.slip_ratio(speed, angular_speed, radius)
    assert -1.0 <= s <= 1.0
    u = angular_speed * radius
    if speed >= 0.0 and u >= 0.0 and max(u, speed) > 0.0:
        expected = 1.0 - speed / u if u >= speed else u / speed - 1.0  # decision D3
        # atol 1e-15: the two forms round differently at the last bit of a number in [-1, 1].
        assert_allclose(s, expected, rtol=0, atol=1e-15)
