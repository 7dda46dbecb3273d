"""The Wong–Reece rigid-wheel model: hand calculations, limits, and an adaptive-quadrature reference."""

import math

import numpy as np
import pytest
from scipy import integrate, special

import terramech as tm
from terramech.contact import WheelSoilContact
from terramech.errors import ParameterError
from terramech.formulas import sinkage as bekker_sinkage
from terramech.models import WheelModel
from terramech.soil import SoilParameter
from terramech.wheel import WheelParameter
from terramech.wong_reece import WongReeceResistance, lyasko_multiplier, reference_forces

LUNAR = tm.SoilParameter.from_preset("lunar-white-paper")
LRV = tm.WheelParameter(diameter=0.818, width=0.23)


def model(soil=LUNAR, wheel=LRV, **options):
    return WongReeceResistance(tm.WheelSoilContact(soil, wheel), **options)


def frictionless(n=1.0):
    """A soil without shear strength (c = 0, phi = 0): the Wong-Reece stresses are Bekker's pressure alone."""
    return tm.SoilParameter(k_c=1400.0, k_phi=820000.0, n=n, cohesion=0.0, friction_angle=0.0, unit_weight=2470.0,
                            shear_modulus=0.018)


# --------------------------------------------------------------------------- hand calculations


def test_pressure_only_wheel_by_hand():
    # Shear off (c = phi = 0), theta_m = 0 (a0 = a1 = 0), theta_2 = 0, n = 1: sigma = k r (cos t - cos t1) on
    # [0, t1] with k = k_c / b + k_phi = 1400 / 0.23 + 820000 = 826086.96 N/m^3, r = 0.409 m, b = 0.23 m:
    #   W = r b int sigma cos = k r^2 b (t1 / 2 - sin(2 t1) / 4)
    #   R = r b int sigma sin = k r^2 b (1 - cos t1)^2 / 2
    # At t1 = 0.3 rad: k r^2 b = 826086.96 x 0.167281 x 0.23 = 31783.4 N;
    #   W = 31783.4 x (0.15 - 0.564642 / 4) = 31783.4 x 0.0088395 = 280.946 N
    #   R = 31783.4 x (1 - 0.955336)^2 / 2 = 31783.4 x 0.00099746 = 31.7012 N
    krb = (1400.0 / 0.23 + 820000.0) * 0.409**2 * 0.23
    load = krb * (0.15 - math.sin(0.6) / 4.0)
    assert load == pytest.approx(280.9455, rel=1e-6)  # the arithmetic above, to its printed digits
    f = model(frictionless(), a0=0.0, a1=0.0).evaluate(load, slip=0.3)
    # the quadrature is exact to ~1e-15 for this polynomial-in-cos integrand; the root solve stops at 1e-13 in W,
    # and dW/dt1 / W ~ 3 / t1 here, so t1 is good to ~1e-14
    assert f.entry_angle == pytest.approx(0.3, rel=1e-12)
    assert f.total_resistance == pytest.approx(krb * (1.0 - math.cos(0.3)) ** 2 / 2.0, rel=1e-12)
    assert f.sinkage == pytest.approx(0.409 * (1.0 - math.cos(0.3)), rel=1e-12)
    assert f.tractive_force == 0.0 and f.driving_torque == 0.0      # no shear strength, no shear
    assert f.drawbar_pull == pytest.approx(-f.total_resistance, rel=1e-15)
    assert f.contact_length == pytest.approx(0.409 * 0.3, rel=1e-12)


def test_locked_wheel_mobilises_the_whole_shear_strength():
    # At s = -1 (omega = 0) the rim slides on the soil everywhere: j -> -infinity and tau = -(c + sigma tan phi).
    # Independently of the fast rule: at the returned entry angle, integrate the fully mobilised shear with quad.
    f = model().evaluate(285.0, slip=-1.0)
    t1, tm_ = f.entry_angle, f.max_stress_angle
    k, r, b = 1400.0 / 0.23 + 820000.0, 0.409, 0.23
    tan_phi = math.tan(LUNAR.friction_angle)

    def sigma(t):
        eq = t if t >= tm_ else t1 - t / tm_ * (t1 - tm_)   # theta_2 = 0: the rear maps [0, tm] onto [t1, tm]
        return k * r * (math.cos(eq) - math.cos(t1))

    def quad(fn):
        return sum(integrate.quad(fn, a, z, epsabs=0.0, epsrel=1e-12)[0] for a, z in ((0.0, tm_), (tm_, t1)))

    tractive = -r * b * quad(lambda t: (170.0 + sigma(t) * tan_phi) * math.cos(t))
    torque = -r * r * b * quad(lambda t: 170.0 + sigma(t) * tan_phi)
    load = r * b * quad(lambda t: sigma(t) * math.cos(t) - (170.0 + sigma(t) * tan_phi) * math.sin(t))
    # 1e-10: the quad tolerance is 1e-12; the fast rule is good to ~1e-13 on this smooth integrand
    assert f.tractive_force == pytest.approx(tractive, rel=1e-10)
    assert f.driving_torque == pytest.approx(torque, rel=1e-10)
    assert load == pytest.approx(285.0, rel=1e-10)


# --------------------------------------------------------------------------- the reference


STATES = [(285.0, 0.2), (285.0, 0.0), (285.0, 1.0), (285.0, -0.05), (285.0, -0.3), (285.0, -0.9), (285.0, -0.999),
          (285.0, -1.0), (20.0, 0.5), (1500.0, 0.7), (3.0, 0.1)]
SOILS = [LUNAR, tm.SoilParameter.from_preset("lunar-sourcebook"),
         tm.SoilParameter.from_preset("dry-sand-lll").replace(unit_weight=15000.0, shear_modulus=0.01),
         tm.SoilParameter.from_preset("clayey-soil-thailand-38pct").replace(unit_weight=15000.0, shear_modulus=0.02),
         tm.SoilParameter.from_preset("snow-us").replace(unit_weight=3000.0, shear_modulus=0.04)]


@pytest.mark.parametrize("soil", SOILS, ids=lambda s: s.name)
def test_agrees_with_adaptive_quadrature(soil):
    wr = model(soil)
    loads, slips = np.array(STATES).T
    fast = wr.evaluate(loads, slip=slips)
    for i, (load, slip) in enumerate(STATES):
        ref = reference_forces(wr, load, slip)
        for name in ("entry_angle", "sinkage", "tractive_force", "total_resistance", "drawbar_pull",
                     "driving_torque"):
            # 1e-8 relative: the reference's quad runs to 1e-12, the fixed 16-node rule is measured at <= 1e-9 for
            # 0.5 <= n <= 1.6 (the power-law edge of the stress at theta_1 converges algebraically for n != 1)
            assert getattr(fast, name)[i] == pytest.approx(ref[name], rel=1e-8, abs=1e-12), (name, load, slip)


def test_options_agree_with_the_reference():
    grousered = LRV.replace(grouser_count=24, grouser_height=0.015)
    wr = model(wheel=grousered, rear_angle=-0.05, sinkage_exponent_slope=0.4, lyasko=True, grouser_factor=0.5)
    for load, slip in [(285.0, 0.3), (285.0, -0.4), (100.0, 0.9)]:
        fast = wr.evaluate(load, slip=slip)
        ref = reference_forces(wr, load, slip)
        for name in ("entry_angle", "tractive_force", "total_resistance", "driving_torque"):
            assert getattr(fast, name) == pytest.approx(ref[name], rel=1e-8), (name, load, slip)  # as above


def test_force_balance():
    # the solved entry angle carries the given load: W(theta_1) integrated by quad, independently of the fast rule
    wr = model()
    loads = np.array([5.0, 100.0, 285.0, 900.0, 285.0, 285.0])
    slips = np.array([0.0, 0.4, -0.2, 1.0, -0.95, 0.05])
    f = wr.evaluate(loads, slip=slips)
    for i in range(loads.size):
        ref = reference_forces(wr, loads[i], slips[i])
        # reference_forces solves its own angle; its load at the fast angle is what the balance asks for
        assert ref["solved_load"] == pytest.approx(loads[i], rel=1e-10)
        assert f.entry_angle[i] == pytest.approx(ref["entry_angle"], rel=1e-10)


def test_the_rear_angle_goes_no_further_back_than_the_entry_angle():
    # the soil cannot rebound above the surface it was pressed from: theta_2 >= -theta_1.  Without that a wide
    # rear angle would leave a contact (and its cohesive shear) at no sinkage at all, W(theta_1 -> 0) != 0.
    wr = model(rear_angle=-0.8)
    light = wr.evaluate(np.array([1e-3, 20.0, 3000.0]), slip=0.3).as_dict()
    assert light["rear_angle"][:2] == pytest.approx(-light["entry_angle"][:2], rel=1e-15)
    assert light["entry_angle"][0] < 0.01                          # a tiny load, a tiny contact
    assert light["contact_length"][1] == pytest.approx(0.409 * 2 * light["entry_angle"][1], rel=1e-14)
    for load in (1e-3, 20.0, 3000.0):
        fast, ref = wr.evaluate(load, slip=0.3), reference_forces(wr, load, 0.3)
        assert fast.entry_angle == pytest.approx(ref["entry_angle"], rel=1e-8)   # as the reference test
        assert ref["solved_load"] == pytest.approx(load, rel=1e-10)


def test_quadrature_converges_with_nodes():
    soil = SOILS[2]          # n = 1.1: the slowest of the soils above to converge
    ref = reference_forces(model(soil), 285.0, 0.3)
    errors = [abs(model(soil, nodes=k).evaluate(285.0, slip=0.3).drawbar_pull / ref["drawbar_pull"] - 1.0)
              for k in (4, 8, 16, 32)]
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[2] < 1e-8 and errors[0] > 1e-6     # the default of 16 is the first below the 1e-8 target


# --------------------------------------------------------------------------- behaviour


@pytest.mark.parametrize("soil", SOILS[:3], ids=lambda s: s.name)
@pytest.mark.parametrize("load", [50.0, 285.0, 1000.0])
def test_drawbar_pull_rises_with_slip(soil, load):
    # up to s = 0.35: at 1000 N on dry sand DP peaks at s = 0.38 (see the next test)
    slips = np.linspace(0.0, 0.35, 71)
    dp = model(soil).evaluate(load, slip=slips).drawbar_pull
    assert np.all(np.diff(dp) > 0.0)
    if soil.cohesion < 500.0:
        assert dp[0] < 0.0      # a towed wheel (s = 0) needs a pull: DP(0) < 0
    # On the LLL dry sand (c = 1040 Pa) under 1000 N, DP(0) = +24 N: at s = 0 the shear displacement is still
    # >= 0 over the contact, and with that much cohesion its forward shear outweighs the compaction
    # resistance.  That is the model's, not the code's: the reference quadrature agrees.


def test_drawbar_pull_peaks_where_slip_sinkage_wins():
    # Past some slip the sinkage that theta_m = (a0 + a1 s) theta_1 brings (the stress peak moves forward and
    # the wheel sinks to carry its load) costs more resistance than the shear gains: measured on the LRV wheel
    # on the white paper's soil, DP peaks at s = 0.77 under 285 N and at s = 0.51 under 1000 N, and rises to
    # s = 1 under 50 N.
    slips = np.linspace(0.0, 1.0, 101)
    wr = model()
    light = wr.evaluate(50.0, slip=slips).drawbar_pull
    assert np.all(np.diff(light) > 0.0)
    for load, peak in ((285.0, 0.77), (1000.0, 0.51)):
        dp = wr.evaluate(load, slip=slips).drawbar_pull
        assert slips[np.argmax(dp)] == pytest.approx(peak, abs=0.011)      # the grid step is 0.01
    sinkage = wr.evaluate(285.0, slip=slips).sinkage
    assert np.all(np.diff(sinkage) > 0.0) and sinkage[-1] > 1.4 * sinkage[0]   # the slip-sinkage behind it


def test_braked_branch():
    slips = np.linspace(-1.0, 0.0, 101)
    f = model().evaluate(285.0, slip=slips)
    assert np.all(f.drawbar_pull < 0.0)                       # a braked wheel is held back
    # a towed wheel (s = 0) still has j >= 0 on its whole contact, so a forward shear; the shear force changes
    # sign once, at a small skid, and brakes beyond it
    sign_changes = np.flatnonzero(np.diff(np.sign(f.tractive_force)))
    assert sign_changes.size == 1 and -0.1 < slips[sign_changes[0]] < 0.0
    assert np.all(f.driving_torque[slips <= -0.1] < 0.0)     # the soil turns the wheel forward against its brake
    # less skid, less braking force, from s = -0.75 (measured: the braking force peaks at s = -0.76, where the
    # skid's sinkage begins to cost more than it adds)
    middle = (slips >= -0.75)
    assert np.all(np.diff(f.drawbar_pull[middle]) > 0.0)
    # the braked branch meets the driven one at s = 0 without a jump (rho = 1 from both sides)
    near = model().evaluate(285.0, slip=np.array([-1e-9, 0.0, 1e-9]))
    # dDP/ds is about 640 N here, so 1e-9 of slip either side moves DP by 6.4e-7 N
    assert np.ptp(near.drawbar_pull) < 2e-6


def test_grouser_limit():
    smooth = model().evaluate(285.0, slip=0.3)
    tiny = model(wheel=LRV.replace(grouser_count=20, grouser_height=1e-9)).evaluate(285.0, slip=0.3)
    # r_s = r + 1e-9 m: every force moves by O(1e-9 / r) relative
    assert tiny.drawbar_pull == pytest.approx(smooth.drawbar_pull, rel=1e-7)
    assert tiny.driving_torque == pytest.approx(smooth.driving_torque, rel=1e-7)
    tall = model(wheel=LRV.replace(grouser_count=20, grouser_height=0.02)).evaluate(285.0, slip=0.3)
    assert tall.tractive_force > smooth.tractive_force
    flat = model(wheel=LRV.replace(grouser_count=20, grouser_height=0.02), grouser_factor=0.0).evaluate(285.0, slip=0.3)
    assert flat.drawbar_pull == smooth.drawbar_pull           # lambda = 0: the rim shears, grousers ignored


def test_common_limit_with_the_closed_form_n1():
    # Shear off, theta_m = 0, theta_2 = 0: W = r b k int (cos t - cos t1)^n cos t dt is exactly the integral eq. (8)
    # approximates, with the rim's circle replaced by the parabola z - x^2 / D.  For n = 1 that is its only
    # approximation, an O(z/D) one: measured |z / z_8 - 1| / (z / D) = 0.200 at small sinkage, 0.207 at z / D = 0.05.
    wr = model(frictionless(), a0=0.0, a1=0.0)
    loads = np.array([1.0, 10.0, 100.0, 1000.0])
    z = wr.evaluate(loads, slip=0.0).sinkage
    z8 = bekker_sinkage(loads, 0.818, 0.23, 1400.0, 820000.0, 1.0)
    error = np.abs(z / z8 - 1.0)
    assert np.all(error <= 0.25 * z8 / 0.818)
    assert np.all(np.diff(error) > 0.0) and error[0] < 2e-4        # and it vanishes with the load


@pytest.mark.parametrize("n", [0.5, 1.6])
def test_common_limit_with_the_closed_form_other_n(n):
    # For n != 1, eq. (8) also approximates int_0^1 (1 - t^2)^n dt = sqrt(pi) Gamma(n + 1) / (2 Gamma(n + 3/2))
    # by (3 - n) / 3 (exact at n = 1).  As z/D -> 0 the integral model's sinkage tends to eq. (8)'s times
    # ((3 - n) / (3 I_n))^(2 / (2 n + 1)).
    exact = math.sqrt(math.pi) * special.gamma(n + 1.0) / (2.0 * special.gamma(n + 1.5))
    factor = ((3.0 - n) / (3.0 * exact)) ** (2.0 / (2.0 * n + 1.0))
    wr = model(frictionless(n), a0=0.0, a1=0.0)
    z = wr.evaluate(1e-3, slip=0.0).sinkage
    z8 = bekker_sinkage(1e-3, 0.818, 0.23, 1400.0, 820000.0, n)
    # the O(z/D) circle-vs-parabola term is below 1e-5 at this load (z/D < 1e-4)
    assert z / z8 == pytest.approx(factor, rel=1e-4)


def test_lyasko_and_slip_dependent_exponent():
    # Lyasko's multiplier, by hand: (1 + 0.5) / (1 - 0.25) = 2; (1 + 1) / (1 - 0.5) = 4; braked wheels keep 1
    assert lyasko_multiplier(np.array([0.0, 0.5, 1.0, -0.5])) == pytest.approx([1.0, 2.0, 4.0, 1.0], rel=1e-15)
    base = model().evaluate(285.0, slip=np.array([0.0, 0.5]))
    slipping = model(lyasko=True).evaluate(285.0, slip=np.array([0.0, 0.5]))
    assert slipping.sinkage[0] == base.sinkage[0]                      # off at s = 0
    assert slipping.sinkage[1] > 1.5 * base.sinkage[1]                 # deeper with slip (the stress law is softer)
    exponent = model(sinkage_exponent_slope=0.4).evaluate(285.0, slip=np.array([0.0, 0.5, -0.5]))
    assert exponent.sinkage_exponent == pytest.approx([1.0, 1.2, 1.2], rel=1e-15)     # n0 + n1 |s|
    assert exponent.sinkage[0] == base.sinkage[0]


# --------------------------------------------------------------------------- interface


def test_broadcasts_like_scalars():
    wr = model()
    loads = np.array([[100.0], [285.0], [0.0]])
    slips = np.array([-0.5, 0.0, 0.25, 1.0])
    f = wr.evaluate(loads, slip=slips)
    assert f.drawbar_pull.shape == (3, 4) and f.embedded.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            one = wr.evaluate(float(loads[i, 0]), slip=float(slips[j]))
            assert isinstance(one.drawbar_pull, float)
            # 1e-12: a state solved alone takes the same steps as in the batch, up to summation order
            assert one.drawbar_pull == pytest.approx(f.drawbar_pull[i, j], rel=1e-12, abs=1e-12)


def test_a_batch_solved_in_blocks_is_the_batch_solved_whole(monkeypatch):
    import terramech.wong_reece.model as module  # where WongReeceResistance reads _BLOCK

    rng = np.random.default_rng(2)
    loads, slips = rng.uniform(-10, 1000, (30, 70)), rng.uniform(-1, 1, (30, 70))
    blocked = model().evaluate(loads, slip=slips)          # 2100 states: three blocks of 1024 or fewer
    monkeypatch.setattr(module, "_BLOCK", 10**9)
    whole = model().evaluate(loads, slip=slips)
    for name in module.WR_FIELDS:
        assert np.array_equal(getattr(blocked, name), getattr(whole, name)), name   # state by state: identical
    assert blocked.drawbar_pull.shape == (30, 70)


def test_no_contact_and_embedded():
    f = model().evaluate(np.array([0.0, -5.0, 1e7]), slip=0.3)
    assert list(f.drawbar_pull[:2]) == [0.0, 0.0] and list(f.sinkage[:2]) == [0.0, 0.0]
    assert list(f.embedded) == [False, False, True]
    assert f.entry_angle[2] == pytest.approx(math.pi / 2) and np.all(np.isfinite(f.drawbar_pull))


def test_speed_and_angular_speed_give_the_slip():
    wr = model()
    # omega r = 2.5 m/s, V = 2 m/s: s = 1 - 2 / 2.5 = 0.2
    by_speed = wr.evaluate(285.0, speed=2.0, angular_speed=2.5 / 0.409)
    assert by_speed.slip == pytest.approx(0.2, rel=1e-14)
    assert by_speed.drawbar_pull == pytest.approx(wr.evaluate(285.0, slip=0.2).drawbar_pull, rel=1e-12)


@pytest.mark.parametrize("options, field", [
    ({"a0": 1.5}, "a0"), ({"a0": 0.43, "a1": 0.6}, "a1"), ({"rear_angle": 0.1}, "rear_angle"),
    ({"sinkage_exponent_slope": 2.5}, "sinkage_exponent_slope"), ({"grouser_factor": 2.0}, "grouser_factor"),
    ({"nodes": 1}, "nodes"), ({"a0": math.nan}, "a0"),
])
def test_bad_options_name_the_field(options, field):
    with pytest.raises(ParameterError) as error:
        model(**options)
    assert error.value.field == field and field in str(error.value)


def test_bad_inputs():
    wr = model()
    with pytest.raises(ParameterError, match="slip"):
        wr.evaluate(285.0, slip=1.5)
    with pytest.raises(ParameterError, match="normal_load"):
        wr.evaluate(math.inf, slip=0.1)
    with pytest.raises(TypeError, match="lyasko"):
        model(lyasko="yes")
    with pytest.raises(ParameterError, match="shear_modulus"):
        model(tm.SoilParameter.from_preset("dry-sand-lll")).evaluate(285.0, slip=0.2)


def test_no_warning_over_the_valid_domain():
    # warnings are errors in the test run: sweep the domain's corners in one batch
    wr = model(wheel=LRV.replace(grouser_count=10, grouser_height=0.03), lyasko=True, sinkage_exponent_slope=0.5,
               rear_angle=-0.2)
    loads = np.array([1e-9, 1e-3, 1.0, 285.0, 1e4, 1e6, 1e10])[:, None]
    slips = np.array([-1.0, -0.999999, -0.5, -1e-12, 0.0, 1e-12, 0.5, 1.0])
    f = wr.evaluate(loads, slip=slips)
    for name, value in f.as_dict().items():
        assert np.all(np.isfinite(np.asarray(value, dtype=float))), name


# ----------------------------------------------------------------------------- the physical root of the load balance

def _load_curve(resistance, slip, thetas):
    """W(theta_1) of the model at one slip on the given entry angles (the integrals the solve balances)."""
    from terramech import wong_reece as wr

    n, rho, multiplier = resistance._parameters(np.full(thetas.size, float(slip)))
    soil, wheel = resistance.contact.soil, resistance.contact.wheel
    const = wr._Constants(k=soil.k_c / wheel.width + soil.k_phi, c=soil.cohesion,
                          tan_phi=math.tan(soil.friction_angle), K=soil.shear_modulus, r=wheel.radius,
                          r_s=resistance.shear_radius, b=wheel.width, theta2=resistance.rear_angle)
    ratio = np.full(thetas.size, resistance.a0 + resistance.a1 * float(slip))
    return wr._integrals(thetas, n, rho, multiplier, ratio, const, resistance._u, resistance._du, load_only=True)[0]


def _edge_wheel():
    # the soil of the reported case: c = 65.1 kPa, phi = 10.4 deg, n = 0.525 on a 34.1 cm x 5.64 cm wheel
    soil = SoilParameter(k_c=535.0, k_phi=1.44e5, n=0.525, cohesion=65.1e3, friction_angle=math.radians(10.4),
                         unit_weight=1e4, shear_modulus=0.038)
    return WheelModel("wong-reece").resistance(WheelSoilContact(soil, WheelParameter(diameter=0.341, width=0.0564)))


@pytest.mark.parametrize("slip", [-0.999, -0.99, -0.95])
@pytest.mark.parametrize("load", [1e-9, 1e-7, 1e-6, 5e-6, 1e-5])
def test_a_braked_wheel_at_a_tiny_load_sinks_to_the_first_root(slip, load):
    # W(theta_1) rises from 0, peaks (1.8e-5 N at s = -0.999) and falls below zero: a braked wheel on this soil
    # carries micronewtons at most; where it carries the load, it sinks to the first crossing, not to the axle
    resistance = _edge_wheel()
    forces = resistance.evaluate(load, slip=slip)
    grid = np.geomspace(1e-9, math.pi / 2, 20000)            # a fine scan, independent of the solve's own
    w = _load_curve(resistance, slip, grid)
    first = grid[np.flatnonzero(w >= load)[0]]
    assert not forces.embedded
    # the scan's spacing is 0.1 % (ln(pi/2 / 1e-9) / 20000 = 1.06e-3): the root lies in the step below `first`
    assert first * (1.0 - 1.1e-3) <= float(forces.entry_angle) <= first
    w_root = _load_curve(resistance, slip, np.array([float(forces.entry_angle)]))[0]
    assert w_root == pytest.approx(load, rel=1e-9)          # the solve's own tolerance is 1e-13 on W / load
    assert abs(float(forces.tractive_force)) < 1.0          # not the -714 N of the clamped state at the axle


def test_a_load_no_sinkage_carries_is_flagged_with_what_the_soil_carries(capsys):
    from terramech.cli import main
    from terramech.wong_reece import most_carried_load

    resistance = _edge_wheel()
    most, _ = most_carried_load(resistance, -0.999)
    grid = np.geomspace(1e-9, math.pi / 2, 20000)
    assert most == pytest.approx(_load_curve(resistance, -0.999, grid).max(), rel=1e-3)   # scans of 2000 and 20000
    assert 1e-5 < most < 1e-4                                 # micronewtons: no state for 1 mN to 3 kN
    for load in (1e-3, 1.0, 3e3):
        assert resistance.evaluate(load, slip=-0.999).embedded
    status = main(["wheel", "--model", "wong-reece", "--diameter", "34.1 cm", "--width", "5.64 cm", "--n", "0.525",
                   "--k-c", "535 N/m^1.525", "--k-phi", "1.44e5 N/m^2.525", "--cohesion", "65.1 kPa",
                   "--friction-angle", "10.4 deg", "--unit-weight", "1e4 N/m^3", "--shear-modulus", "3.8 cm",
                   "--slip", "-0.999", "--load", "1 N"])
    out = capsys.readouterr().out
    assert status == 0
    assert "NO BALANCE: no sinkage up to the axle carries W = 1 N at s = -0.999; at this slip the soil carries at " \
           "most 1.82e-05 N" in out


def test_braked_states_of_plausible_soils_sit_on_the_physical_branch():
    # random plausible soils, braked slips and loads: a balanced state is the first crossing of W through the
    # load; a state flagged embedded has no crossing at all
    rng = np.random.default_rng(14)
    grid = np.geomspace(1e-9, math.pi / 2, 4000)
    for _ in range(60):
        soil = SoilParameter(k_c=10 ** rng.uniform(2, 4.5), k_phi=10 ** rng.uniform(5, 7), n=rng.uniform(0.5, 1.5),
                             cohesion=10 ** rng.uniform(2, 4.9), friction_angle=math.radians(rng.uniform(5, 45)),
                             unit_weight=1.5e4, shear_modulus=10 ** rng.uniform(-2.7, -1.3))
        wheel = WheelParameter(diameter=rng.uniform(0.2, 1.0), width=rng.uniform(0.05, 0.3))
        resistance = WheelModel("wong-reece").resistance(WheelSoilContact(soil, wheel))
        slip, load = -rng.uniform(0.5, 1.0), 10 ** rng.uniform(-9, 3.5)
        forces = resistance.evaluate(load, slip=slip)
        carried = np.flatnonzero(_load_curve(resistance, slip, grid) >= load)
        if forces.embedded:
            assert carried.size == 0, (soil, wheel, slip, load)
        else:
            # the grid's step is 0.53 % (ln(pi/2 / 1e-9) / 4000): no crossing a step or more below the root
            assert carried.size and grid[carried[0]] >= float(forces.entry_angle) * (1.0 - 6e-3), (soil, slip, load)
