"""The rover simulator against hand calculations: slopes, load transfer, braking, stops, axles, energy.

Every run records every step (``simulation.record_every=1``) and lasts tens of simulated
seconds.  Expected values are worked by hand below from the built-in LRV-class rover
(``apollo15-traverse``):

    m = 697 kg, g = 1.62 m/s^2, W = m g = 1129.14 N
    rear axle at 0 m, front axle at 2.29 m, centre of mass 1.143 m from the rear, h = 0.55 m:
    offsets from the centre of mass x_r = -1.143 m, x_f = +1.147 m, wheelbase L = 2.29 m
    wheel D = 0.818 m (r = 0.409 m), b = 0.23 m, c_f = 0.05 released / 0.2 braked, I = 0.6 kg m^2
    drive 1.9 N m x 80 = 152 N m stall torque at the wheel, 10000 rpm / 80 = 13.09 rad/s no-load,
    rated 186 W (0.25 hp) per wheel, efficiency 0.75; brake 150 N m per wheel

The quasi-static balance of the chassis (frame along the ground, two axles, so
statically determinate), with F the sum of the wheels' ground forces along the
ground (F = m a + W sin(theta)):

    N_r + N_f = W cos(theta)                       (normal forces carry the weight)
    x_r N_r + x_f N_f = -h F                       (moment about the centre of mass)
 => N_f = (-x_r W cos(theta) - h F) / L,  N_r = (x_f W cos(theta) + h F) / L

Forces of the soil at a given load come from the library's WheelResistance, an
independent path through the white paper's formulas (tested on their own against
the paper); the dynamics, the load balance, the controller, the bookkeeping and
the event logic are what is checked here.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import terramech as tm
from terramech.sim import REGIMES

BASE = "apollo15-traverse"
M, G = 697.0, 1.62
W = M * G                                   # 1129.14 N
X_R, X_F, L, H = -1.143, 1.147, 2.29, 0.55
RADIUS, INERTIA = 0.409, 0.6
STALL = 1.9 * 80.0                          # 152 N m at the wheel
RATED = 186.0                               # W per wheel, 0.25 hp
# a rating far above the torque-speed line's peak, 152 * 13.09 / 4 = 497 W: the drive is its line alone (for
# the tests of the chassis balance that ask for more speed than the rated drive gives on a slope)
LINE_ONLY = 'rover.drive.rated_power="1 MW"'
TOP = 10000.0 * 2.0 * math.pi / 60.0 / 80.0  # 13.0900 rad/s at the wheel
EFFICIENCY, BRAKE = 0.75, 150.0
DT = 0.01                                   # the scenario's time step [s]
BRAKE = 150.0                               # the scenario's brake torque per wheel [N m]
REAR, FRONT = slice(0, 2), slice(2, 4)      # wheels are ordered rear axle first


def run(overrides, scenario=BASE):
    out = tm.run_scenario(scenario, ["simulation.record_every=1", *overrides], out=None)
    return out["result"], out["summary"]


def segments(*pairs):
    inner = ", ".join(f'{{length="{length}", slope="{slope}"}}' for length, slope in pairs)
    return f"terrain.segments=[{inner}]"


def axle_loads(slope, force):
    """Front and rear axle loads of the LRV from the balance in the module docstring. [N]"""
    fz = W * math.cos(slope)
    return (-X_R * fz - H * force) / L, (X_F * fz + H * force) / L


def lrv_resistance(diameter=0.818):
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    wheel = tm.WheelParameter(diameter=diameter, width=0.23, rolling_coefficient=0.05,
                              braked_rolling_coefficient=0.2)
    return tm.WheelResistance(tm.WheelSoilContact(soil, wheel))


# --------------------------------------------------------------------------- constant slope, steady speed

SLOPE = math.radians(6.0)


@pytest.fixture(scope="module")
def slope_run():
    # 6 deg, 1.5 m/s, 30 s: about 39 m, steady for the last ~10 s.  The rated drive would hold the rover to
    # about 0.94 m/s here; these tests are about the chassis balance, so the drive is its line alone
    return run([segments(("200 m", "6 deg")), 'controller.target_speed="1.5 m/s"', 'simulation.time_limit="30 s"',
                LINE_ONLY])


def test_steady_climb_pulls_m_g_sin_theta(slope_run):
    result, _ = slope_run
    ts = result.timeseries
    # sum over wheels of (H - R) = m g sin(theta) = 1129.14 * sin(6 deg) = 1129.14 * 0.104528 = 118.027 N
    drawbar = (ts["tractive_force"][-1, 0] - ts["resistance"][-1, 0]).sum()
    # 1e-3: after 30 s the speed is within 1e-4 m/s of the target and still settling by under
    # 1e-4 m/s^2, so m a < 0.07 N = 6e-4 of the pull
    assert drawbar == pytest.approx(W * math.sin(SLOPE), rel=1e-3)
    assert ts["speed"][-1, 0] == pytest.approx(1.5, rel=1e-3)   # the same settling


def test_steady_climb_loads_carry_weight_cos_theta_with_the_slope_load_transfer(slope_run):
    result, _ = slope_run
    load = result.timeseries["normal_load"][-1, 0]
    # F = W sin(theta) = 118.027 N at steady speed, W cos(theta) = 1129.14 * 0.994522 = 1122.955 N
    # N_f = (1.143 * 1122.955 - 0.55 * 118.027) / 2.29 = (1283.538 - 64.915) / 2.29 = 532.150 N -> 266.07 N a wheel
    # N_r = (1.147 * 1122.955 + 64.915) / 2.29 = (1288.029 + 64.915) / 2.29 = 590.805 N -> 295.40 N a wheel
    front, rear = axle_loads(SLOPE, W * math.sin(SLOPE))
    assert front / 2 == pytest.approx(266.07, abs=0.01) and rear / 2 == pytest.approx(295.40, abs=0.01)
    # 1e-4: m a < 0.07 N moves a load by h m a / L < 0.02 N of ~280 N (rel 6e-5)
    np.testing.assert_allclose(load[FRONT], front / 2, rtol=1e-4)
    np.testing.assert_allclose(load[REAR], rear / 2, rtol=1e-4)
    # without the slope's transfer the axles would carry 560.46 and 562.49 N: 5 % off, far outside
    assert load.sum() == pytest.approx(W * math.cos(SLOPE), rel=1e-9)  # exact balance, rounding only


def test_accelerating_start_moves_load_to_the_rear(slope_run):
    # accelerating up the slope, F = m a + W sin(theta): beyond the steady climb's loads the rear axle
    # carries h m a / L more, the front as much less
    result, _ = slope_run
    ts = result.timeseries
    v, x = ts["speed"][:, 0], ts["position"][:, 0]
    a = np.gradient(v, DT)                                  # central differences of the recorded speed
    front_steady, rear_steady = axle_loads(SLOPE, W * math.sin(SLOPE))
    # both axles on the slope (the rear axle is 1.143 m behind the centre of mass, which starts at 0 m)
    # and still accelerating by more than 0.1 m/s^2 (about 3.5 s to 7.3 s), away from the drive leaving
    # its torque limit (where a drops by 0.05 m/s^2 within a few steps)
    smooth = np.abs(np.gradient(a)) < 5e-4
    rows = np.flatnonzero((x > 1.2) & (a > 0.1) & smooth)
    assert rows.size > 200
    for k in rows[::40]:
        # 0.55 * 697 * 0.15 / 2.29 = 25 N at a = 0.15 m/s^2; 1 %: a changes by 1.5e-4 m/s^2 a step here, so
        # whether the balance uses this step's acceleration or the last one's moves it by 0.1 %
        rear = ts["normal_load"][k, 0, REAR].sum() - rear_steady
        front = ts["normal_load"][k, 0, FRONT].sum() - front_steady
        assert rear == pytest.approx(H * M * a[k] / L, rel=1e-2), k
        assert front == pytest.approx(-H * M * a[k] / L, rel=1e-2), k


# --------------------------------------------------------------------------- the rated drive on level ground


def power_limited_steady_speed(power=RATED):
    """The level steady speed of the LRV whose four motors run at ``power`` each, quasi-statically. [m/s]

    Steady and level, the ground forces sum to zero (F = 0): the loads are the static lever rule,
    N_f = 1.143 W / 2.29 / 2 = 281.79 N and N_r = 1.147 W / 2.29 / 2 = 282.78 N a wheel.  The paper's
    resistances depend on the load only (R_f = R_c + R_b + R_r = 140.69 N on a leading front wheel,
    R_r = R_c + R_r = 45.83 N on a rear one, sum 373.04 N).  A steadily turning wheel has T = r H, so the
    motor's power is P = T omega = H omega r = H V / (1 - s): each wheel's slip solves
    H(s) / (1 - s) = P / V.  The speed is where the four thrusts balance the resistances,
    2 H_f + 2 H_r = 2 R_f + 2 R_r, with H and R from WheelResistance (an independent path through the
    paper's formulas).  By hand, with one slip s ~ 0.23 for all four: V = 4 P (1 - s) / sum R =
    744 * 0.77 / 373 = 1.53 m/s.
    """
    resistance = lrv_resistance()
    front, rear = axle_loads(0.0, 0.0)
    loads = np.array([front / 2, rear / 2])
    leading = np.array([True, False])
    total = 2.0 * float(np.sum(resistance.evaluate(loads, slip=0.5, bulldozing=leading).total_resistance))

    def bisect(function, low, high):     # the root of an increasing function
        for _ in range(200):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if function(middle) < 0.0 else (low, middle)
        return 0.5 * (low + high)

    def thrust(v):
        slips = [bisect(lambda s, n=n: resistance.evaluate(n, slip=s).tractive_force / (1.0 - s) - power / v,
                        0.0, 1.0 - 1e-12) for n in loads]
        return 2.0 * sum(float(resistance.evaluate(n, slip=s).tractive_force) for n, s in zip(loads, slips))

    return bisect(lambda v: total - thrust(v), 0.05, 5.0), total   # thrust falls with speed


@pytest.fixture(scope="module")
def rated_level_run():
    # the built-in lrv-rated-level: 500 m level, 3 m/s asked, the rated 186 W a wheel
    return run(["simulation.record_every=1"], scenario="lrv-rated-level")


def test_a_power_limited_rover_settles_where_the_rated_power_meets_the_resistance(rated_level_run):
    result, summary = rated_level_run
    ts = result.timeseries
    expected, total = power_limited_steady_speed()
    assert expected == pytest.approx(1.533, abs=2e-3) and total == pytest.approx(373.04, abs=0.01)   # by hand
    # 1e-7: steady for minutes (the speed settles with a time constant m V / R = 697 * 1.53 / 373 = 2.9 s),
    # and backward Euler's fixed point is the exact steady state; the Newton tolerance is 1e-9 m/s
    assert ts["speed"][-1, 0] == pytest.approx(expected, rel=1e-7)
    assert summary["final_speed"] == pytest.approx(expected, rel=1e-7)
    assert summary["termination"] == "completed" and summary["motor_limited_fraction"] > 0.99
    # the energy per distance in the steady part: battery power 4 P / eta = 992 W over the speed (1e-7: as
    # above; the energy and the position are sums of the same steps)
    x, energy = ts["position"][:, 0], ts["energy"][:, 0]
    steady = np.flatnonzero((x > 100.0) & (x < 450.0))
    per_metre = (energy[steady[-1]] - energy[steady[0]]) / (x[steady[-1]] - x[steady[0]])
    assert per_metre == pytest.approx(4 * RATED / EFFICIENCY / expected, rel=1e-7)


def test_the_motor_power_never_exceeds_the_rating_and_the_drive_is_stall_limited_near_rest(rated_level_run):
    result, _ = rated_level_run
    ts = result.timeseries
    torque, omega = ts["motor_torque"][:, 0], ts["angular_speed"][:, 0]
    # 1e-12: on the cap the torque is P / omega, and T omega gives P back up to rounding
    assert np.max(torque * omega) <= RATED * (1 + 1e-12)
    # the limit by hand: line 152 (1 - omega / 13.09) clipped to [0, 152], capped at 186 / omega where the
    # wheel turns forward; the controller asks for more than either all the way (3 m/s is out of reach)
    line = STALL * np.clip(1.0 - omega / TOP, 0.0, 1.0)
    limit = np.where(omega > 0.0, np.minimum(line, RATED / np.where(omega > 0.0, omega, 1.0)), line)
    np.testing.assert_allclose(torque, limit, rtol=1e-12)   # the same arithmetic: rounding only
    # both branches occur: the line near rest (below omega = 1.35 rad/s, where 152 (1 - w / 13.09) w = 186 W:
    # the first step, 0.01 s, before the wheels spin up to 2.5 rad/s), the power cap from then on
    on_line = line * omega < RATED
    assert on_line[0].all() and (torque[0] > 0.9 * STALL).all() and not on_line[1:].any()


# --------------------------------------------------------------------------- braked stop and science stop

STOP_AT, STOP_FOR = 30.0, 6.0


@pytest.fixture(scope="module")
def stop_run():
    # flat, 2 m/s asked (the rated drive gives about 1.5 m/s), a 6 s science stop at 30 m, then on: 40 s
    # (about 23 s to the stop, driving on from about 30 s)
    return run([segments(("200 m", "0 deg")), 'controller.target_speed="2 m/s"',
                f'controller.stops=[{{position="{STOP_AT} m", duration="{STOP_FOR} s"}}]',
                'simulation.time_limit="40 s"'])


def skid_deceleration():
    """Deceleration of the LRV with all four wheels locked on flat soil, by fixed point. [m/s^2]

    Locked wheels slide at slip -1: each takes -H_max(N) and the braked resistance R(N)
    (bulldozing on the leading front wheels); m a = -sum(H_max + R) and the loads follow
    the balance with F = m a.
    """
    resistance = lrv_resistance()
    a = 0.0
    for _ in range(50):
        front, rear = axle_loads(0.0, M * a)
        f = resistance.evaluate(np.array([front / 2, rear / 2]), slip=-1.0,
                                bulldozing=np.array([True, False]), braked=True)
        a = -2.0 * float(np.sum(f.max_tractive_force + f.total_resistance)) / M
    return a


def test_braked_stop_decelerates_as_locked_wheels_sliding(stop_run):
    result, _ = stop_run
    ts = result.timeseries
    a = skid_deceleration()
    # the fixed point: loads 132.6 / 432.0 N a wheel (h m a / L = 0.55 * 1250.8 / 2.29 = 300.4 N to the front),
    # sum(H_max + R) = 2 (72.9 + 38.1) + 2 (249.7 + 264.7) = 1250.8 N, a = -1250.8 / 697 = -1.795 m/s^2
    assert a == pytest.approx(-1.795, abs=2e-3)
    v, omega = ts["speed"][:, 0], ts["angular_speed"][:, 0]
    # the engaged rolling coefficient 0.2 applies at full brake torque (decision D18): those steps
    full = np.all(ts["brake_torque"][:, 0] == BRAKE, axis=1)
    skid = np.all(np.abs(omega) < 1e-6, axis=1) & (v > 0.1) & (ts["target_speed"][:, 0] == 0.0) & full
    rows = np.flatnonzero(skid)
    assert rows.size > 50                      # about 1.5 m/s / 1.795 m/s^2 = 0.84 s of sliding
    # braking hard enough to hold the wheels still: above r H_max of the front wheel (0.409 * 249.7 = 102 N m)
    assert np.all(ts["brake_torque"][rows, 0] > 102.0)
    measured = np.diff(v)[rows[1:] - 1] / DT
    # constant deceleration: backward Euler is exact for it; 1e-3 for the loads lagging the first step
    np.testing.assert_allclose(measured, a, rtol=1e-3)
    front, rear = axle_loads(0.0, M * a)
    np.testing.assert_allclose(ts["normal_load"][rows[5:], 0, FRONT], front / 2, rtol=1e-3)   # as above
    np.testing.assert_allclose(ts["normal_load"][rows[5:], 0, REAR], rear / 2, rtol=1e-3)


def test_braked_stop_distance(stop_run):
    result, _ = stop_run
    ts = result.timeseries
    v, x, omega = ts["speed"][:, 0], ts["position"][:, 0], ts["angular_speed"][:, 0]
    a = skid_deceleration()
    first = np.flatnonzero(np.all(np.abs(omega) < 1e-6, axis=1) & (v > 0.1))[0]   # wheels just locked
    halt = first + np.flatnonzero(v[first:] == 0.0)[0]
    # v0^2 / (2 |a|): ~1.5^2 / 3.59 = 0.63 m (the rated drive holds the rover to about 1.5 m/s, below the
    # 2 m/s asked for); 2 %: the discrete position x += dt v lags the integral by dt v0 / 2 = 0.008 m (1.2 %)
    assert x[halt] - x[first] == pytest.approx(v[first] ** 2 / (2 * -a), rel=2e-2)
    # the stop was asked for at 30 m (position of the centre of mass) and the rover halts beyond it
    # (a row's target is decided at the start of its step, at the previous row's position)
    commanded = np.flatnonzero(ts["target_speed"][:, 0] == 0.0)[0]
    assert x[commanded - 2] < STOP_AT <= x[commanded - 1]
    assert STOP_AT < x[halt] < STOP_AT + 1.3   # 0.63 m of sliding plus the lock-up steps


def test_science_stop_holds_for_its_duration_then_drives_on(stop_run):
    result, _ = stop_run
    ts = result.timeseries
    t, v, x, target = ts["time"][:, 0], ts["speed"][:, 0], ts["position"][:, 0], ts["target_speed"][:, 0]
    stopped = np.flatnonzero(target == 0.0)
    slow = stopped[np.abs(v[stopped]) < 0.05][0]              # slower than hold_speed (0.05 m/s)
    resume = stopped[-1] + 1                                   # first row with the target back
    assert target[resume] == 2.0
    # held for exactly 6 s from the first step slower than hold_speed: within one step either side
    assert t[resume] - t[slow] == pytest.approx(STOP_FOR, abs=1.5 * DT)
    # the brakes hold it still for the whole stop: not a millimetre of creep
    still = slice(np.flatnonzero(v == 0.0)[0], resume)
    assert np.ptp(x[still]) < 1e-3
    assert np.all(ts["brake_torque"][still, 0] > 0.0)
    # and it drives on: back above 1 m/s before the end (40 s, ~10 s later; the rated drive's steady speed
    # on level ground is about 1.5 m/s), with the motors
    assert v[-1] > 1.0 and x[-1] > x[resume] + 5.0
    assert ts["motor_torque"][resume + 10, 0].min() > 0.0


# --------------------------------------------------------------------------- per-axle settings


@pytest.fixture(scope="module")
def small_front_run():
    # front axle: its own 0.6 m wheel (inertia 0.4 kg m^2) and no brake; stop at 18 m to see the brakes
    wheel = ('{diameter="0.6 m", width="0.23 m", rolling_coefficient=0.05, braked_rolling_coefficient=0.2, '
             'inertia="0.4 kg m^2"}')
    return run([segments(("100 m", "0 deg")), 'controller.target_speed="1.5 m/s"',
                f"rover.axles.1.wheel={wheel}", 'rover.axles.1.brake={torque="0 N m"}',
                'controller.stops=[{position="18 m", duration="1 s"}]', 'simulation.time_limit="17 s"'])


def test_per_axle_wheel_is_the_one_simulated(small_front_run):
    result, _ = small_front_run
    ts = result.timeseries
    k = np.flatnonzero(ts["time"][:, 0] >= 11.0)[0]        # driving at ~1.5 m/s, before the stop
    v, omega, slip = ts["speed"][k, 0], ts["angular_speed"][k, 0], ts["slip"][k, 0]
    assert v > 1.0 and np.all(slip > 0.0)
    # driving slip s = 1 - V / (omega r)  =>  omega r (1 - s) = V, with each axle's own radius:
    # front 0.3 m, rear 0.409 m (1e-9: the same definition, rounding only)
    np.testing.assert_allclose(omega[FRONT] * 0.3 * (1 - slip[FRONT]), v, rtol=1e-9)
    np.testing.assert_allclose(omega[REAR] * RADIUS * (1 - slip[REAR]), v, rtol=1e-9)
    # the soil under the front axle answers the 0.6 m wheel: its sinkage at its recorded load
    small, large = lrv_resistance(0.6), lrv_resistance()
    load = ts["normal_load"][k, 0]
    np.testing.assert_allclose(ts["sinkage"][k, 0, FRONT], small.evaluate(load[FRONT]).sinkage, rtol=1e-9)
    np.testing.assert_allclose(ts["sinkage"][k, 0, REAR], large.evaluate(load[REAR]).sinkage, rtol=1e-9)


def test_per_axle_brake_is_the_one_applied(small_front_run):
    result, _ = small_front_run
    brake = result.timeseries["brake_torque"][:, 0]
    assert brake[:, REAR].max() == BRAKE              # braking for the stop at 18 m
    assert np.all(brake[:, FRONT] == 0.0)             # the front axle has no brake


def test_undriven_axle_has_no_motor_and_is_towed():
    # rear drive alone cannot overcome four wheels' resistance on level soil; 6 deg downhill it rolls off
    result, _ = run([segments(("100 m", "-6 deg")), "rover.axles.1.driven=false", 'simulation.time_limit="8 s"'])
    ts = result.timeseries
    v, omega, thrust = ts["speed"][:, 0], ts["angular_speed"][:, 0], ts["tractive_force"][:, 0]
    assert v[-1] > 0.4
    assert np.all(ts["motor_torque"][:, 0, FRONT] == 0.0)
    assert ts["motor_torque"][:, 0, REAR].max() > 100.0          # rear drives: near stall at the start
    # a towed wheel is spun up by the soil alone: I d(omega)/dt = -r H, so H = -I (omega_k - omega_k-1) / (r dt)
    # (a ~ 0.074 m/s^2: H ~ -0.6 * 0.074 / 0.409^2 = -0.27 N, a slip of a few 1e-4 backwards)
    expected = -INERTIA * np.diff(omega[:, FRONT], axis=0) / (RADIUS * DT)
    # 2 %: backward Euler puts H at the step's end, exactly, up to the Newton iteration's tolerance
    np.testing.assert_allclose(thrust[50:, FRONT], expected[49:], rtol=2e-2)
    assert np.all(ts["slip"][50:, 0, FRONT] < 0.0) and np.all(ts["slip"][50:, 0, FRONT] > -1e-2)
    assert np.all(ts["slip"][:, 0, REAR] > 0.5)                  # the rear wheels carry all the drive


def test_per_axle_drive_is_the_one_applied():
    # front drive 0.3 N m x 80 = 24 N m stall at the wheel, rear 1.9 N m x 80 = 152 N m; the standing start
    # asks for more than either
    drive = '{motor_torque="0.3 N m", gear_ratio=80, max_motor_speed="10000 rpm", efficiency=0.75}'
    result, _ = run([segments(("100 m", "0 deg")), f"rover.axles.1.drive={drive}", 'simulation.time_limit="3 s"'])
    torque = result.timeseries["motor_torque"][:, 0]
    omega = result.timeseries["angular_speed"][:, 0]
    # the torque-speed line T = T_stall (1 - omega / omega_max) of each axle's own drive (1e-9: rounding)
    np.testing.assert_allclose(torque[0, FRONT], 24.0 * (1 - omega[0, FRONT] / TOP), rtol=1e-9)
    np.testing.assert_allclose(torque[0, REAR], STALL * (1 - omega[0, REAR] / TOP), rtol=1e-9)
    assert torque[:, FRONT].max() <= 24.0 and torque[:, REAR].max() > 100.0


def test_per_axle_rated_power_is_the_one_applied():
    # the front axle's own drive, rated 50 W; the rear keeps the scenario's 186 W.  After the first second the
    # front wheels turn at 1.2-2 rad/s, the rear ones at 2.8-3.4 rad/s, where both caps bind (the line would
    # give over 160 W at the front, 330 W at the rear): T omega = P on each axle
    drive = '{motor_torque="1.9 N m", gear_ratio=80, max_motor_speed="10000 rpm", efficiency=0.75, rated_power="50 W"}'
    result, _ = run([segments(("100 m", "0 deg")), f"rover.axles.1.drive={drive}", 'simulation.time_limit="5 s"'])
    power = (result.timeseries["motor_torque"][:, 0] * result.timeseries["angular_speed"][:, 0])[100:]
    np.testing.assert_allclose(power[:, FRONT], 50.0, rtol=1e-12)     # P / omega x omega: rounding only
    np.testing.assert_allclose(power[:, REAR], RATED, rtol=1e-12)


# --------------------------------------------------------------------------- stuck detection

CLIMB_18 = segments(("3 m", "0 deg"), ("100 m", "18 deg"))


def test_stuck_is_declared_stuck_time_after_every_driven_wheel_spins_at_rest():
    result, summary = run([CLIMB_18, 'simulation.time_limit="25 s"'], scenario="slope-climb")
    ts = result.timeseries
    t = ts["time"][:, 0]
    spinning = np.all(ts["regime"][:, 0] == REGIMES.index("spin"), axis=1) & (np.abs(ts["speed"][:, 0]) < 0.01)
    assert summary["termination"] == "stuck" and spinning[-1]
    # the last run of steps with every wheel spinning, slower than stuck_speed: it began at `start`
    start = len(spinning) - np.argmin(spinning[::-1]) if not spinning.all() else 0
    # stuck_time = 5 s (slope-climb); within one step (the counter starts at the step's end or its start)
    assert summary["duration"] - t[start] == pytest.approx(5.0, abs=1.5 * DT)
    assert summary["stuck_position"] == pytest.approx(ts["position"][-1, 0], abs=1e-9)


def test_not_stuck_while_one_driven_axle_does_not_spin():
    # weak front drive (24 N m stall, below what the soil takes at its load): the front wheels stall at
    # their motor's limit while the rear wheels spin, the rover at rest on 18 deg: not stuck (not every
    # driven wheel spins) but stalled, stuck_time (5 s) after it came to rest, not at the 30 s time limit
    drive = '{motor_torque="0.3 N m", gear_ratio=80, max_motor_speed="10000 rpm", efficiency=0.75}'
    result, summary = run([CLIMB_18, f"rover.axles.1.drive={drive}", 'simulation.time_limit="30 s"'],
                          scenario="slope-climb")
    ts = result.timeseries
    at_rest = np.abs(ts["speed"][:, 0]) < 0.01
    regime = ts["regime"][:, 0]
    spin, stall = REGIMES.index("spin"), REGIMES.index("stall")
    none_propels = np.all((regime == spin) | (regime == stall), axis=1)
    all_spin = np.all(regime == spin, axis=1)
    last = ts["time"][:, 0] > summary["duration"] - 5.0 + 1e-9     # the last stuck_time of the run
    assert np.all((at_rest & none_propels & ~all_spin)[last])      # at rest, no wheel propels, not stuck
    assert np.any(np.all(regime[:, REAR] == spin, axis=1) & np.all(regime[:, FRONT] == stall, axis=1))
    assert summary["termination"] == "stalled" and summary["stuck_position"] is None
    assert summary["duration"] < 30.0


# --------------------------------------------------------------------------- speed profile


def test_speed_profile_is_followed_in_order_of_distance(tmp_path):
    # [[0 m, 1 m/s], [10 m, 2 m/s]]: 1 m/s from the start to 10 m, then 2 m/s (a file: an override
    # cannot remove target_speed)
    text = tm.config.scenario_path(BASE).read_text(encoding="utf-8")
    text = re.sub(r"(?m)^target_speed = .*$", 'speed_profile = [["0 m", "1 m/s"], ["10 m", "2 m/s"]]', text)
    path = tmp_path / "profile.toml"
    path.write_text(text, encoding="utf-8")
    result, _ = run([segments(("100 m", "0 deg")), 'simulation.time_limit="20 s"'], scenario=str(path))
    ts = result.timeseries
    x, v, target = ts["position"][:, 0], ts["speed"][:, 0], ts["target_speed"][:, 0]
    # a row's target is decided at the start of its step, at the previous row's position
    assert target[0] == 1.0
    assert np.all(target[1:][x[:-1] < 10.0] == 1.0) and np.all(target[1:][x[:-1] >= 10.0] == 2.0)
    # settled on the first speed before 10 m (PI transient over by ~8 s): within 3 %
    assert v[np.flatnonzero(x < 10.0)[-1]] == pytest.approx(1.0, rel=3e-2)
    # and then faster, on the second (the rated drive gives about 1.5 m/s of the 2 m/s asked): 1.2 m/s is
    # well beyond the first speed's 3 % band
    assert v.max() > 1.2


# --------------------------------------------------------------------------- energy terms, each on its own


def independent_energy(result, slope):
    """Each term of the energy balance integrated from the recorded steps (rectangle rule, end of step).

    Forces are recomputed at the recorded loads and slips with WheelResistance; the
    front axle leads (the rover never reverses in these runs); a wheel is braked when
    its brake torque is above zero.  The rolling coefficient of a partly applied brake is
    c_f = 0.05 + (0.2 - 0.05) T_b / 150 N m (decision D18): R_r = W c_f by hand.
    """
    ts = result.timeseries
    load, slip = ts["normal_load"][:, 0], ts["slip"][:, 0]
    v, omega = ts["speed"][:, 0], ts["angular_speed"][:, 0]
    assert np.all(v >= 0.0)
    braked = ts["brake_torque"][:, 0] > 0.0
    leading = np.zeros_like(braked)
    leading[:, FRONT] = True
    forces = lrv_resistance().evaluate(load, slip=slip, bulldozing=leading, braked=braked)
    speed = np.abs(v)[:, None]
    motor = ts["motor_torque"][:, 0] * omega
    x_end = ts["position"][-1, 0]
    return {
        "compaction": DT * np.sum(forces.compression * speed),
        "bulldozing": DT * np.sum(forces.bulldozing * speed),
        "rolling": DT * np.sum(np.maximum(load, 0.0) * (0.05 + 0.15 * ts["brake_torque"][:, 0] / BRAKE) * speed),
        "slip": DT * np.sum(forces.tractive_force * (omega * RADIUS - v[:, None])),
        "brake": DT * np.sum(ts["brake_torque"][:, 0] * np.abs(omega)),
        "motor_work": DT * np.sum(motor),
        "battery": DT * np.sum(np.maximum(motor, 0.0) / EFFICIENCY),
        # 1/2 m V^2 + sum over the four wheels of 1/2 I omega^2, at the end
        "kinetic": 0.5 * M * v[-1] ** 2 + 0.5 * INERTIA * np.sum(omega[-1] ** 2),
        # m g dz, the path starting at elevation 0 and rising x tan(theta)
        "potential": W * x_end * math.tan(slope),
    }


@pytest.mark.parametrize("case", ["slope", "stop"])
def test_each_energy_term_is_its_own_integral(case, slope_run, stop_run):
    result, summary = slope_run if case == "slope" else stop_run
    expected = independent_energy(result, SLOPE if case == "slope" else 0.0)
    e = summary["energy_balance"]
    for term in ("compaction", "bulldozing", "rolling", "slip", "brake", "motor_work", "battery"):
        # 2e-3: the summary may evaluate a step's power at its start or its end; the two differ
        # over a run by dt (P_end - P_start) / (P T), about dt / T = 0.01 s / 30 s = 3e-4 here
        assert e[term] == pytest.approx(expected[term], rel=2e-3, abs=1e-6), term
    # kinetic and potential are of the final state alone: rounding only
    assert e["kinetic"] == pytest.approx(expected["kinetic"], rel=1e-9)
    assert e["potential"] == pytest.approx(expected["potential"], rel=1e-9, abs=1e-9)
    assert e["drive"] == pytest.approx(expected["battery"] - expected["motor_work"], rel=2e-3)  # as above
    assert summary["energy"] == e["battery"]


def test_energy_terms_cover_the_stop_and_the_climb(slope_run, stop_run):
    # the terms are not trivially zero where physics says they are not
    slope_terms = slope_run[1]["energy_balance"]
    stop_terms = stop_run[1]["energy_balance"]
    # potential: 697 * 1.62 * x tan(6 deg) with x ~ 38.8 m: ~4.6 kJ
    assert 4.0e3 < slope_terms["potential"] < 5.2e3
    # the wheels' spin at the end: omega ~ 1.5 / (0.409 (1 - 0.34..0.45)) ~ 5.6..6.6 rad/s, so the four
    # wheels hold 0.5 * 0.6 * sum(omega^2) ~ 40 J next to the chassis' 0.5 * 697 * 1.5^2 = 784.1 J
    assert 30.0 < slope_terms["kinetic"] - 0.5 * M * 1.5**2 < 55.0
    assert stop_terms["brake"] > 0.0 and slope_terms["brake"] == 0.0


def test_independent_energy_terms_close_the_balance(slope_run, stop_run):
    # motor work = kinetic + potential + compaction + bulldozing + rolling + slip + brake, each term from its
    # own integral: the balance of work and energy that Newton's laws imply, not a residual by definition
    for result, _summary, slope in ((*slope_run, SLOPE), (*stop_run, 0.0)):
        e = independent_energy(result, slope)
        stored = e["kinetic"] + e["potential"]
        losses = sum(e[k] for k in ("compaction", "bulldozing", "rolling", "slip", "brake"))
        # 1 %: backward Euler dissipates O(dt) of the work in transients (the locked-wheel skid,
        # the standing start); the steady parts close exactly
        assert stored + losses == pytest.approx(e["motor_work"], rel=1e-2)


def test_stuck_with_an_undriven_axle_counts_the_driven_wheels_only():
    # front axle undriven: the rear drive alone cannot climb 18 deg; its wheels spin with the rover at rest, and
    # that is "every driven wheel" (the towed front wheels never spin), so the run is stuck 5 s later
    result, summary = run([CLIMB_18, "rover.axles.1.driven=false", 'simulation.time_limit="20 s"'],
                          scenario="slope-climb")
    ts = result.timeseries
    regime = ts["regime"][:, 0]
    assert summary["termination"] == "stuck"
    assert np.all(regime[-1, REAR] == REGIMES.index("spin")) and not np.any(regime[-1, FRONT] == REGIMES.index("spin"))
    spinning = np.all(regime[:, REAR] == REGIMES.index("spin"), axis=1) & (np.abs(ts["speed"][:, 0]) < 0.01)
    start = len(spinning) - np.argmin(spinning[::-1]) if not spinning.all() else 0
    assert summary["duration"] - ts["time"][start, 0] == pytest.approx(5.0, abs=1.5 * DT)   # within a step
