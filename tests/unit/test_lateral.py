"""Sideways force of both wheel models (terramech.formulas.lateral, terramech.lateral)."""

import dataclasses
import math

import numpy as np
import pytest
from scipy import integrate

import terramech as tm
from terramech.errors import ParameterError
from terramech.formulas import bulldozing_resistance, ideal_tractive_force
from terramech.formulas.lateral import longitudinal_slip, shared_tractive_force, sidewall_bulldozing, slip_vector
from terramech.lateral import hegedus_coefficients
from terramech.resistance import LateralWheelForces
from terramech.wong_reece import LateralWongReeceForces

LUNAR = tm.SoilParameter.from_preset("lunar-white-paper")
LRV = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.01, grouser_count=0)
GROUSERED = tm.WheelParameter(diameter=0.818, width=0.23, grouser_count=18, grouser_height=0.01)
CONTACT = tm.WheelSoilContact(LUNAR, LRV)


def paper(wheel=LRV):
    return tm.WheelResistance(tm.WheelSoilContact(LUNAR, wheel))


def wong(**options):
    return tm.WongReeceResistance(CONTACT, **options)


# --------------------------------------------------------------------------- the slip vector


def test_slip_vector_by_hand():
    # driving s = 0.2 at 30 deg: u = 1, |v| = 0.8, v = 0.8 (cos 30, sin 30) = (0.69282, 0.4):
    #   (u - v_x, -v_y) / max(u, |v|) = (0.30718, -0.4)
    s_x, s_y = slip_vector(0.2, math.radians(30.0))
    assert s_x == pytest.approx(1.0 - 0.8 * math.cos(math.radians(30.0)), rel=1e-15)  # 1 - cos by the versine
    assert s_y == pytest.approx(-0.4, rel=1e-15)
    # braked s = -0.5 at 60 deg: |v| = 1, u = 0.5, v = (0.5, 0.866025): (0.5 - 0.5, -0.866025) / 1
    s_x, s_y = slip_vector(-0.5, math.radians(60.0))
    assert s_x == pytest.approx(0.0, abs=1e-15)       # 0.5 - cos(60 deg), rounding of cos only
    assert s_y == pytest.approx(-math.sqrt(3.0) / 2.0, rel=1e-15)
    # a wheel sliding straight sideways with its rim at the travel speed: (1, -1)
    assert slip_vector(0.0, 0.5 * math.pi) == pytest.approx((1.0, -1.0), rel=1e-15)


def test_slip_vector_is_exactly_the_slip_at_zero_angle():
    s = np.linspace(-1.0, 1.0, 201)
    s_x, s_y = slip_vector(s, 0.0 * s)
    assert np.array_equal(s_x, s) and np.all(s_y == 0.0)
    assert np.array_equal(longitudinal_slip(s, 0.0 * s), s)


def test_longitudinal_slip_by_hand():
    # driving s = 0.2 at 30 deg: u = 1, v_x = 0.8 cos 30 = 0.69282: s_long = 1 - 0.69282 = 0.30718
    assert longitudinal_slip(0.2, math.radians(30.0)) == pytest.approx(1.0 - 0.8 * math.cos(math.radians(30.0)),
                                                                       rel=1e-15)
    # braked s = -0.5 at 30 deg: u = 0.5 < v_x = 0.866025: s_long = u / v_x - 1 = -0.42265
    assert longitudinal_slip(-0.5, math.radians(30.0)) == pytest.approx(0.5 / math.cos(math.radians(30.0)) - 1.0,
                                                                        rel=1e-14)   # two roundings of cos
    # braked s = -0.5 at 70 deg: u = 0.5 > v_x = 0.342020: driven along the heading, 1 - v_x / u = 0.31596
    assert longitudinal_slip(-0.5, math.radians(70.0)) == pytest.approx(1.0 - math.cos(math.radians(70.0)) / 0.5,
                                                                        rel=1e-14)
    # locked and sliding sideways: float pi/2 leaves v_x = cos(pi/2) = 6e-17 > u = 0, a locked wheel (D3)
    assert longitudinal_slip(-1.0, 0.5 * math.pi) == -1.0
    assert longitudinal_slip(-1.0 + 1e-17, 0.5 * math.pi) == -1.0


def test_shared_limit_is_never_exceeded_and_points_along_the_slip():
    rng = np.random.default_rng(5)
    s = rng.uniform(-1.0, 1.0, 500)
    beta = rng.uniform(-0.5 * math.pi, 0.5 * math.pi, 500)
    ideal, length, K = 300.0, 0.12, 0.018
    hx, hy = shared_tractive_force(ideal, s, beta, length, K)
    s_x, s_y = slip_vector(s, beta)
    # the resultant is eq. (23)'s bracket at |s_vec| l / K times the ideal thrust, written out here
    m = np.hypot(s_x, s_y)
    x = m * length / K
    expected = ideal * (1.0 - (1.0 - np.exp(-x)) / x)
    assert np.allclose(np.hypot(hx, hy), expected, rtol=1e-12)    # closed form vs the series below x = 1e-2
    assert np.all(np.hypot(hx, hy) <= ideal)
    # parallel to the slip vector: the cross product vanishes, the dot product is positive
    assert np.allclose(hx * s_y - hy * s_x, 0.0, atol=1e-12 * ideal)
    assert np.all(hx * s_x + hy * s_y >= 0.0)


def test_sidewall_bulldozing_by_hand():
    # z = 0.01 m, l = 0.1 m, phi = 30 deg, c = 100 Pa, gamma = 2000 N/m^3, K_c = 10, K_gamma = 20,
    # l_0 = z tan^2(30 deg) = 0.0033333 m; eq. (17) at alpha = pi/2 with b -> l:
    #   0.5 l (2 z c K_c + gamma z^2 K_gamma) = 0.05 (20 + 4)               = 1.2
    #   l_0^3 gamma / 3 (pi/2 - phi) = 3.7037e-8 x 666.67 x 1.047198         = 2.58569e-5
    #   c l_0^2 (1 + tan 60 deg) = 100 x 1.11111e-5 x 2.7320508               = 3.03561e-3
    #   R = 1.20306147 N; at a lateral slip s_y = -0.5 the side gets 0.5 R = 0.60153 N, against the travel
    phi = math.radians(30.0)
    l0 = 0.01 * math.tan(0.25 * math.pi - 0.5 * phi) ** 2
    side = sidewall_bulldozing(0.01, 0.1, l0, 100.0, phi, 2000.0, 10.0, 20.0, -0.5)
    assert side == pytest.approx(-1.20306147 * 0.5, rel=1e-8)        # the hand sum's 9 digits
    # the same as eq. (17)'s own function at alpha = pi/2 (where its cot(alpha) is 6e-17)
    assert -side / 0.5 == pytest.approx(bulldozing_resistance(0.01, 0.5 * math.pi, l0, 0.1, 100.0, phi, 2000.0, 10.0,
                                                              20.0), rel=1e-14)


def test_hegedus_coefficients_by_hand():
    # phi = 30 deg: X_c = 30 deg, cot X_c = 1.7320508, tan(X_c + phi) = tan 60 = 1.7320508: D1 = 3.4641016
    # D2 = cot X_c + cot^2 X_c tan(phi) = 1.7320508 + 3 x 0.5773503 = 3.4641016
    d1, d2 = hegedus_coefficients(math.radians(30.0))
    assert d1 == pytest.approx(2.0 * math.sqrt(3.0), rel=1e-14)
    assert d2 == pytest.approx(2.0 * math.sqrt(3.0), rel=1e-14)


# --------------------------------------------------------------------------- the models at beta = 0


@pytest.mark.parametrize("wheel", [LRV, GROUSERED])
def test_paper_model_at_zero_angle_is_the_planar_model_bit_for_bit(wheel):
    rng = np.random.default_rng(1)
    load = rng.uniform(0.0, 800.0, 300)
    slip = rng.uniform(-1.0, 1.0, 300)
    planar = paper(wheel).evaluate(load, slip=slip)
    lateral = paper(wheel).evaluate(load, slip=slip, slip_angle=np.zeros(300))
    assert isinstance(lateral, LateralWheelForces)
    for fld in dataclasses.fields(planar):
        assert np.array_equal(getattr(planar, fld.name), getattr(lateral, fld.name)), fld.name
    assert np.all(lateral.lateral_force == 0.0)
    # and for scalars (the math-backed path)
    one = paper(wheel).evaluate(283.5, slip=0.2, slip_angle=0.0)
    assert one.tractive_force == paper(wheel).evaluate(283.5, slip=0.2).tractive_force
    assert one.lateral_force == 0.0


def test_wong_reece_at_zero_angle_is_the_planar_model_bit_for_bit():
    load = np.array([50.0, 283.5, 600.0, 283.5])
    slip = np.array([0.3, -0.4, 0.0, -1.0])
    planar = wong().evaluate(load, slip=slip)
    lateral = wong().evaluate(load, slip=slip, slip_angle=0.0)
    assert isinstance(lateral, LateralWongReeceForces)
    for fld in dataclasses.fields(planar):
        assert np.array_equal(getattr(planar, fld.name), getattr(lateral, fld.name)), fld.name
    assert np.all(lateral.lateral_force == 0.0) and np.all(lateral.aligning_moment == 0.0)


# --------------------------------------------------------------------------- the models at a slip angle


@pytest.mark.parametrize("make", [paper, wong])
def test_lateral_force_opposes_the_lateral_travel_and_is_odd(make):
    beta = np.radians([5.0, 15.0, 45.0, 90.0])
    for s in (-1.0, -0.3, 0.0, 0.3, 0.9):
        left = make().evaluate(283.5, slip=s, slip_angle=beta)
        right = make().evaluate(283.5, slip=s, slip_angle=-beta)
        assert np.all(left.lateral_force < 0.0)
        assert np.array_equal(right.lateral_force, -left.lateral_force)
        assert np.array_equal(right.tractive_force, left.tractive_force)


def test_paper_model_shares_the_limit_between_the_directions():
    f0 = paper().evaluate(283.5, slip=0.2)
    f = paper().evaluate(283.5, slip=0.2, slip_angle=math.radians(30.0))
    side = sidewall_bulldozing(f.sinkage, f.contact_length, f.rupture_length, LUNAR.cohesion, LUNAR.friction_angle,
                               LUNAR.unit_weight, LUNAR.K_c, LUNAR.K_gamma, slip_vector(0.2, math.radians(30.0))[1])
    shear = f.lateral_force - side
    ideal = ideal_tractive_force(f.contact_area, 283.5, LUNAR.cohesion, LUNAR.friction_angle)
    assert math.hypot(f.tractive_force, shear) < ideal
    # the longitudinal share is below the planar thrust at the same slip, the resistances are the planar ones
    assert f.tractive_force < f0.tractive_force
    assert f.total_resistance == f0.total_resistance
    assert f.drawbar_pull == pytest.approx(f.tractive_force - f.total_resistance, rel=1e-15)


def _wong_reece_lateral_by_quad(model, load, slip, beta):
    """Ishigami's lateral integrals at the solved contact, by adaptive quadrature on theta (no shared code)."""
    f = model.evaluate(load, slip=slip, slip_angle=beta)
    soil, r, b = model.soil, model.wheel.radius, model.wheel.width
    k, n = soil.k_c / b + soil.k_phi, f.sinkage_exponent
    t1, tm_, t2 = f.entry_angle, f.max_stress_angle, f.rear_angle
    rho = 1.0 - slip if slip >= 0.0 else 1.0 / (1.0 + slip)
    x_c = 0.25 * math.pi - 0.5 * soil.friction_angle
    d1 = 1.0 / math.tan(x_c) + math.tan(x_c + soil.friction_angle)
    d2 = 1.0 / math.tan(x_c) + math.tan(soil.friction_angle) / math.tan(x_c) ** 2

    def sigma(t):
        e = t if t >= tm_ else t1 - (t - t2) / (tm_ - t2) * (t1 - tm_)
        return k * (r * max(math.cos(e) - math.cos(t1), 0.0)) ** n

    def tau(t):
        j = r * rho * (t1 - t) * abs(math.sin(beta))
        return (soil.cohesion + sigma(t) * math.tan(soil.friction_angle)) * -math.expm1(-j / soil.shear_modulus)

    def wall(t):
        h = r * (math.cos(t) - math.cos(t1))
        return d1 * (soil.cohesion * h + 0.5 * d2 * soil.unit_weight * h * h) * (r - h * math.cos(t))

    shear = sum(integrate.quad(tau, a, z, epsrel=1e-12)[0] for a, z in ((t2, tm_), (tm_, t1)))
    moment = sum(integrate.quad(lambda t: tau(t) * r * math.sin(t), a, z, epsrel=1e-12)[0]
                 for a, z in ((t2, tm_), (tm_, t1)))
    side = integrate.quad(wall, t2, t1, epsrel=1e-12)[0]
    sign = math.copysign(1.0, beta)
    travel = 1.0 - slip if slip >= 0.0 else 1.0               # |v| over max(omega r, |v|)
    return f, -sign * r * b * shear - travel * math.sin(beta) * side, -sign * r * b * moment


@pytest.mark.parametrize("slip, beta_deg", [(0.3, 15.0), (0.0, 45.0), (-0.4, 30.0), (0.8, 80.0)])
def test_wong_reece_lateral_against_adaptive_quadrature(slip, beta_deg):
    model = wong()
    f, lateral, moment = _wong_reece_lateral_by_quad(model, 283.5, slip, math.radians(beta_deg))
    # 16 smoothstep Gauss nodes a panel against quad at 1e-12: the rule is good to ~1e-7 on these smooth
    # integrands (the lateral shear's build-up near theta_1 is the least smooth part)
    assert f.lateral_force == pytest.approx(lateral, rel=1e-6)
    assert f.aligning_moment == pytest.approx(moment, rel=1e-6)


def test_wong_reece_longitudinal_outputs_use_the_slip_along_the_heading():
    beta = math.radians(30.0)
    f = wong().evaluate(283.5, slip=0.2, slip_angle=beta)
    planar = wong().evaluate(283.5, slip=longitudinal_slip(0.2, beta))
    assert f.tractive_force == planar.tractive_force and f.entry_angle == planar.entry_angle
    assert f.slip == 0.2


# --------------------------------------------------------------------------- inputs


@pytest.mark.parametrize("make", [paper, wong])
def test_slip_angle_in_degrees_is_refused_with_a_hint(make):
    with pytest.raises(ParameterError, match="slip_angle.*degrees"):
        make().evaluate(283.5, slip=0.1, slip_angle=30.0)
    with pytest.raises(ParameterError, match="slip_angle"):
        make().evaluate(283.5, slip=0.1, slip_angle=float("nan"))
    with pytest.raises(ParameterError, match="broadcast"):
        make().evaluate(np.ones(3), slip=0.1, slip_angle=np.zeros(2))


def test_broadcasting_over_angles_and_loads():
    beta = np.radians([0.0, 10.0, 20.0])[:, None]
    f = paper().evaluate(np.array([100.0, 200.0]), slip=0.1, slip_angle=beta)
    assert f.lateral_force.shape == (3, 2) and f.sinkage.shape == (3, 2)
    assert np.all(f.lateral_force[0] == 0.0) and np.all(np.diff(f.lateral_force, axis=0) < 0.0)
    g = wong().evaluate(np.array([100.0, 200.0]), slip=0.1, slip_angle=beta)
    assert g.lateral_force.shape == (3, 2) and g.entry_angle.shape == (3, 2)
