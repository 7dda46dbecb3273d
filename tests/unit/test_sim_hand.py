"""Parts of the rover simulator against hand calculations: loads, drives, profile, regimes, terrain, summary.

Fast (the few runs are a second or two of simulated time), so that they also serve
as the first tests a mutation run tries.  The LRV-class numbers are those of the
built-in scenarios: m = 697 kg, g = 1.62 m/s^2 (W = 1129.14 N), axles 2.29 m apart with the
centre of mass 1.143 m ahead of the rear one (offsets -1.143 m and +1.147 m), h = 0.55 m.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

import terramech as tm
from terramech.cli.run import format_summary
from terramech.sim import (
    REGIMES,
    Axle,
    BatchModel,
    Controller,
    Drive,
    Rover,
    SimulationSettings,
    SoilZone,
    SpeedProfile,
    Terrain,
    TorqueBalance,
    normal_loads,
    simulate,
)
from terramech.sim.control import available_torque, available_torque_slope

W = 697.0 * 1.62                     # 1129.14 N


def exact(message):
    """A pattern for pytest.raises(match=...) that matches the whole message and nothing more."""
    return f"^{re.escape(message)}$"
LRV_OFFSETS = np.array([-1.143, 1.147])


def lrv_loads(slope, force, height=0.55, offsets=LRV_OFFSETS, stiffness=(1.0, 1.0), per_axle=(2, 2), weight=W):
    return normal_loads(np.array([weight]), np.array([slope]), np.array([force]), np.asarray(offsets, dtype=float),
                        np.asarray(stiffness, dtype=float), height, np.array(per_axle))[0]


# --------------------------------------------------------------------------- normal loads


def test_lrv_on_a_six_degree_climb_at_steady_speed():
    # F = W sin(6 deg) = 1129.14 * 0.1045285 = 118.027 N; W cos(6 deg) = 1122.955 N
    # N_f = (1.143 * 1122.955 - 0.55 * 118.027) / 2.29 = 532.150 N, N_r = 1122.955 - 532.150 = 590.805 N
    theta = math.radians(6.0)
    got = lrv_loads(theta, W * math.sin(theta))
    assert_allclose(got, [295.4025, 295.4025, 266.0750, 266.0750], rtol=1e-5)   # literals to 7 figures


def test_lrv_braking_on_level_ground_moves_load_forward():
    # locked-wheel skid, F = m a = -1250.8 N: h F / L = 0.55 * -1250.8 / 2.29 = -300.41 N off the rear axle
    # N_f = (1.143 * 1129.14 + 0.55 * 1250.8) / 2.29 = (1290.607 + 687.940) / 2.29 = 863.994 N,
    # N_r = 1129.14 - 863.994 = 265.146 N
    got = lrv_loads(0.0, -1250.8)
    assert_allclose(got, [132.5728, 132.5728, 431.9972, 431.9972], rtol=1e-5)  # literals to 7 figures


def test_load_transfer_scales_with_the_centre_of_mass_height():
    # the transfer is h F / L: twice the height, twice the transfer (F = 200 N, h = 0.5 / 1.0 m, L = 2.29 m)
    level = lrv_loads(0.0, 0.0)
    low, high = lrv_loads(0.0, 200.0, height=0.5), lrv_loads(0.0, 200.0, height=1.0)
    assert_allclose(low[:2].sum() - level[:2].sum(), 0.5 * 200.0 / 2.29, rtol=1e-12)  # exact arithmetic
    assert_allclose(high[:2].sum() - level[:2].sum(), 1.0 * 200.0 / 2.29, rtol=1e-12)


def test_three_axles_on_unequal_springs():
    # x = -1, 0, 1 m with k = 1, 2, 1 (one wheel each): s0 = 4, s1 = 0, s2 = 2
    # heave = Fz / s0 = 1000 / 4 = 250, pitch = M / s2 = (-0.5 * 100) / 2 = -25
    # N = k (heave + pitch x) = 1 * (250 + 25), 2 * 250, 1 * (250 - 25) = 275, 500, 225 N
    got = lrv_loads(0.0, 100.0, height=0.5, offsets=[-1.0, 0.0, 1.0], stiffness=[1.0, 2.0, 1.0], per_axle=(1, 1, 1),
                    weight=1000.0)
    assert_allclose(got, [275.0, 500.0, 225.0], rtol=1e-12)   # exact arithmetic


def test_three_axles_with_the_front_lifting_off_re_solve_on_two():
    # x = -1, 0, 1 m, equal k, Fz = 900 N, M = -h F = -1 * 900 = -900 N m:
    # all three: N = 300 - 450 x -> 750, 300, -150: the front lifts off; on the rear two (x = -1, 0):
    # s0 = 2, s1 = -1, s2 = 1, det = 1: heave = (900 * 1 - (-900)(-1)) / 1 = 0, pitch = (-900 * 2 - 900 * -1) / 1 = -900
    # N = heave + pitch x = 900, 0, (lifted) 0
    got = lrv_loads(0.0, 900.0, height=1.0, offsets=[-1.0, 0.0, 1.0], stiffness=[1.0, 1.0, 1.0], per_axle=(1, 1, 1),
                    weight=900.0)
    assert_allclose(got, [900.0, 0.0, 0.0], atol=1e-9)        # rounding of exact arithmetic


def test_a_batch_of_loads_is_row_by_row():
    # two rovers at once: the LRV level and climbing 6 deg as above
    theta = math.radians(6.0)
    got = normal_loads(np.array([W, W]), np.array([0.0, theta]), np.array([0.0, W * math.sin(theta)]),
                       LRV_OFFSETS, np.ones(2), 0.55, np.array([2, 2]))
    # level: N_f = 1.143 * 1129.14 / 2.29 = 563.584 N, N_r = 565.556 N
    assert_allclose(got[0], [282.7778, 282.7778, 281.7922, 281.7922], rtol=1e-5)  # literals to 7 figures
    assert_allclose(got[1], [295.4025, 295.4025, 266.0750, 266.0750], rtol=1e-5)


# --------------------------------------------------------------------------- rover, drive, torques


def test_drive_at_the_wheel():
    # 1.9 N m x 80 = 152 N m; 10000 rpm = 1047.198 rad/s, / 80 = 13.08997 rad/s
    drive = Drive(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.1976, efficiency=0.75)
    assert drive.wheel_torque == pytest.approx(152.0, rel=1e-12)          # exact arithmetic
    assert drive.max_wheel_speed == pytest.approx(13.08997, rel=1e-6)     # literal to 7 figures


def test_torque_speed_line():
    # T = 152 (1 - omega / 13.09): 152 at rest and backwards, 76 at half speed, 0 at and beyond 13.09
    got = available_torque(152.0, np.array([-1.0, 0.0, 6.545, 13.09, 20.0]), 13.09)
    assert_allclose(got, [152.0, 152.0, 76.0, 0.0, 0.0], rtol=1e-12, atol=1e-12)  # exact arithmetic


def test_torque_speed_line_capped_by_the_rated_power():
    # line 152 (1 - omega / 13.09) and P / omega with P = 186 W: the line binds near rest, the power at speed.
    # omega = 0: 152 (no power at rest); -1: 152 (driven backwards, the motor gives no power); 1: line 140.39,
    # 186 / 1 = 186, the line; 2: line 128.78 (257.6 W), 186 / 2 = 93; 6.545: line 76 (497 W), 186 / 6.545 =
    # 28.419; 13.09 and beyond: 0 (the line)
    omega = np.array([-1.0, 0.0, 1.0, 2.0, 6.545, 13.09, 20.0])
    got = available_torque(152.0, omega, 13.09, rated_power=186.0)
    expected = [152.0, 152.0, 152.0 * (1 - 1 / 13.09), 93.0, 186.0 / 6.545, 0.0, 0.0]
    assert_allclose(got, expected, rtol=1e-12, atol=1e-12)    # exact arithmetic
    # no limit (inf, the default) is the line, with no inf x 0 or 0 / 0 at rest
    assert_allclose(available_torque(152.0, omega, 13.09, rated_power=np.inf), available_torque(152.0, omega, 13.09),
                    rtol=0.0, atol=0.0)
    # the slope of the active branch: 0 backwards and at rest, -152 / 13.09 on the line, -186 / omega^2 on the cap
    slope = available_torque_slope(152.0, omega, 13.09, rated_power=186.0)
    assert_allclose(slope, [0.0, 0.0, -152.0 / 13.09, -186.0 / 4.0, -186.0 / 6.545**2, 0.0, 0.0],
                    rtol=1e-12, atol=1e-12)   # exact arithmetic


def test_drive_rated_power_is_optional_and_reaches_the_wheel_as_it_is():
    drive = Drive(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.2, efficiency=0.75)
    assert drive.rated_power is None and drive.power_limit == math.inf
    assert Drive(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.2, efficiency=0.75,
                 rated_power=186.0).power_limit == 186.0    # the gear's losses are in the efficiency


@pytest.mark.parametrize("kwargs, message", [
    (dict(motor_torque=-1.0), "Drive.motor_torque = -1.0 N m is outside [0.0, inf)."),
    (dict(gear_ratio=0.0), "Drive.gear_ratio = 0.0 is outside (0.0, inf)."),
    (dict(max_motor_speed=0.0), "Drive.max_motor_speed = 0.0 rad/s is outside (0.0, inf)."),
    (dict(efficiency=1.5), "Drive.efficiency = 1.5 is outside (0.0, 1.0]."),
    (dict(efficiency=0.0), "Drive.efficiency = 0.0 is outside (0.0, 1.0]."),
    (dict(rated_power=0.0), "Drive.rated_power = 0.0 W is outside (0.0, inf). Leave it out (None) for a drive "
                            "without a power limit."),
    (dict(rated_power=-186.0), "Drive.rated_power = -186.0 W is outside (0.0, inf). Leave it out (None) for a "
                               "drive without a power limit."),
    (dict(rated_power=math.inf), "Drive.rated_power = inf is not a finite number; allowed (0.0, inf). Leave it "
                                 "out (None) for a drive without a power limit."),
])
def test_drive_refuses_values_out_of_range(kwargs, message):
    values = dict(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.2, efficiency=0.75) | kwargs
    with pytest.raises(tm.ParameterError, match=exact(message)) as error:
        Drive(**values)
    assert error.value.field == next(iter(kwargs))


def test_drive_accepts_its_closed_bounds():
    # no motor (0 N m) and a lossless drive (efficiency 1) are allowed
    drive = Drive(motor_torque=0.0, gear_ratio=80.0, max_motor_speed=1047.2, efficiency=1.0)
    assert drive.wheel_torque == 0.0


def lrv_wheel(diameter=0.818):
    return tm.WheelParameter(diameter=diameter, width=0.23, rolling_coefficient=0.05,
                             braked_rolling_coefficient=0.2)


def lrv_axles(front_wheels=2, front_drive=True):
    drive = Drive(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.1976, efficiency=0.75)
    return (Axle(position=2.29, wheel=lrv_wheel(), inertia=0.6, drive=drive if front_drive else None,
                 brake_torque=150.0, wheels=front_wheels),
            Axle(position=0.0, wheel=lrv_wheel(), inertia=0.6, drive=drive, brake_torque=150.0))


def test_rover_sorts_axles_and_names_wheels_front_first():
    rover = Rover(mass=697.0, com_position=1.143, com_height=0.55, axles=lrv_axles(front_wheels=3), gravity=1.62)
    assert [a.position for a in rover.axles] == [0.0, 2.29]                 # rear first
    assert rover.wheel_count == 5
    assert rover.wheel_axle.tolist() == [0, 0, 1, 1, 1]
    assert rover.wheel_names() == ["axle2_left", "axle2_right", "axle1_1", "axle1_2", "axle1_3"]


@pytest.mark.parametrize("kwargs, message", [
    (dict(mass=0.0), "Rover.mass = 0.0 kg is outside (0.0, inf)."),
    (dict(com_height=-0.1), "Rover.com_height = -0.1 m is outside [0.0, inf)."),
    (dict(gravity=0.0), "Rover.gravity = 0.0 m/s^2 is outside (0.0, inf)."),
    (dict(com_position=2.5), "Rover.com_position = 2.5 m is outside the wheelbase [0.0, 2.29] m"),
    (dict(com_position=-0.1), "Rover.com_position = -0.1 m is outside the wheelbase [0.0, 2.29] m"),
])
def test_rover_refuses_values_out_of_range(kwargs, message):
    values = dict(mass=697.0, com_position=1.143, com_height=0.55, axles=lrv_axles(), gravity=1.62) | kwargs
    with pytest.raises(tm.ParameterError, match=exact(message)) as error:
        Rover(**values)
    assert error.value.field == next(iter(kwargs))


def test_rover_accepts_its_closed_bounds():
    # centre of mass on the ground and over either axle: allowed
    for position in (0.0, 2.29):
        rover = Rover(mass=697.0, com_position=position, com_height=0.0, axles=lrv_axles(), gravity=1.62)
        assert rover.com_position == position and rover.name == "" and rover.source == {}


def test_rover_needs_two_axles_at_distinct_positions():
    front, rear = lrv_axles()
    with pytest.raises(tm.ParameterError, match="^Rover needs at least two axles$") as error:
        Rover(mass=697.0, com_position=0.0, com_height=0.55, axles=(rear,), gravity=1.62)
    assert error.value.field == "axles"
    with pytest.raises(tm.ParameterError, match=exact("Rover axles must be at distinct positions "
                                                          "(got [0.0, 0.0])")) as error:
        Rover(mass=697.0, com_position=0.0, com_height=0.55, axles=(rear, rear), gravity=1.62)
    assert error.value.field == "axles"


@pytest.mark.parametrize("kwargs, message", [
    (dict(inertia=0.0), "Axle.inertia = 0.0 kg m^2 is outside (0.0, inf)."),
    (dict(brake_torque=-1.0), "Axle.brake_torque = -1.0 N m is outside [0.0, inf)."),
    (dict(suspension_stiffness=0.0), "Axle.suspension_stiffness = 0.0 N/m is outside (0.0, inf)."),
    (dict(wheels=0), "Axle.wheels = 0 must be a whole number >= 1"),
    (dict(wheels=1.5), "Axle.wheels = 1.5 must be a whole number >= 1"),
])
def test_axle_refuses_values_out_of_range(kwargs, message):
    values = dict(position=0.0, wheel=lrv_wheel(), inertia=0.6, drive=None, brake_torque=150.0) | kwargs
    with pytest.raises(tm.ParameterError, match=exact(message)) as error:
        Axle(**values)
    assert error.value.field == next(iter(kwargs))


def test_axle_defaults_and_closed_bounds():
    # two wheels on 1e5 N/m unless told; no brake (0 N m) and one wheel are allowed
    axle = Axle(position=0.0, wheel=lrv_wheel(), inertia=0.6, drive=None, brake_torque=0.0, wheels=1)
    assert (axle.wheels, axle.brake_torque) == (1, 0.0)
    assert Axle(position=0.0, wheel=lrv_wheel(), inertia=0.6, drive=None, brake_torque=1.0).wheels == 2
    assert Axle(position=0.0, wheel=lrv_wheel(), inertia=0.6, drive=None,
                brake_torque=1.0).suspension_stiffness == 1.0e5


def test_torque_balance_shares_gravity_by_load():
    # r = 0.409 m, W sin(theta) = 1129.14 * sin(6 deg) = 118.027 N shared as the loads 300 / 100 of 400 N:
    # T_gravity = 0.409 * 118.027 * 0.75 = 36.205 N m and 0.409 * 118.027 * 0.25 = 12.068 N m
    theta = math.radians(6.0)
    t = TorqueBalance.collect(np.array([[0.409, 0.409]]), np.array([[50.0, 40.0]]), np.array([[60.0, 60.0]]),
                              np.array([[100.0, 80.0]]), np.array([[30.0, 20.0]]), np.array([[300.0, 100.0]]),
                              np.array([W]), np.array([theta]), np.array([[5.0, 0.0]]))
    assert_allclose(t.gravity, [[36.2048, 12.0683]], rtol=1e-5)                  # literals to 6 figures
    assert_allclose(t.traction, [[40.9, 32.72]], rtol=1e-12)                     # 0.409 x 100, 0.409 x 80
    assert_allclose(t.resistance, [[12.27, 8.18]], rtol=1e-12)                   # 0.409 x 30, 0.409 x 20
    # T_net = motor - gravity - brake = 50 - 36.2048 - 5, 40 - 12.0683
    assert_allclose(t.net, [[8.7952, 27.9317]], rtol=1e-5)
    # applied 50 > traction 40.9 and 40 > 32.72: both overpower the soil; a rover the ground pushes forward
    # is propelled (drive 50 > brake 5, 40 > 0), one at rest and not pushed is not (decision D19)
    assert [REGIMES[c] for c in t.regime(np.array([False]), np.array([True]))[0]] == ["slip", "slip"]
    assert [REGIMES[c] for c in t.regime(np.array([False]), np.array([False]))[0]] == ["spin", "spin"]


def test_torque_balance_without_load_has_no_gravity_share():
    t = TorqueBalance.collect(np.array([[0.4]]), np.array([[10.0]]), np.array([[10.0]]), np.array([[50.0]]),
                              np.array([[5.0]]), np.array([[0.0]]), np.array([W]), np.array([0.2]),
                              np.array([[0.0]]))
    assert t.gravity[0, 0] == 0.0                        # a wheel off the ground carries none of the weight


def test_regime_is_decided_from_the_applied_torque():
    # two wheels, traction torque 20 N m each (r = 1 m, H_max = 20 N): applied 10 and 19.99 N m stay below
    # it (19.99 is within 0.1 % of 20: a steady spin's motor sits there, so it counts as overpowering)
    def regimes(motor, brake=(0.0, 0.0), moving=True):
        t = TorqueBalance.collect(np.ones((1, 2)), np.array([motor]), np.array([[30.0, 30.0]]),
                                  np.array([[20.0, 20.0]]), np.array([[5.0, 5.0]]), np.array([[1.0, 1.0]]),
                                  np.array([1.0]), np.array([0.0]), np.array([brake]))
        return [REGIMES[c] for c in t.regime(np.array([moving]), np.array([False]))[0]]

    assert regimes([10.0, 19.99]) == ["roll", "slip"]
    assert regimes([10.0, 19.99], moving=False) == ["stall", "spin"]
    assert regimes([10.0, 2.0], brake=(0.0, 3.0)) == ["roll", "stall"]   # braking more than driving
    assert regimes([0.0, 0.0]) == ["stall", "stall"]                       # coasting does not propel


# --------------------------------------------------------------------------- speed profile


def test_speed_profile_applies_each_speed_from_its_distance_on():
    # [[0 m, 1 m/s], [50 m, 2 m/s]]: 1 m/s from the start, 2 m/s from 50 m
    profile = SpeedProfile((0.0, 50.0), (1.0, 2.0))
    assert profile.at(np.array([0.0, 10.0, 49.999, 50.0, 80.0])).tolist() == [1.0, 1.0, 1.0, 2.0, 2.0]
    assert profile.at(-1.0) == 1.0                        # behind the start: the first speed


def test_speed_profile_stops_as_arrays_with_a_sentinel():
    profile = SpeedProfile((0.0,), (2.0,), ((30.0, 6.0), (80.0, 20.0)))
    assert profile.stop_position.tolist() == [30.0, 80.0, math.inf]
    assert profile.stop_duration.tolist() == [6.0, 20.0, 0.0]


@pytest.mark.parametrize("distance, speed, stops, message, field", [
    ((1.0,), (2.0,), (), "SpeedProfile distances must start at 0 m and increase strictly, one speed each",
     "target_speed"),
    ((0.0, 10.0, 5.0), (1.0, 2.0, 3.0), (),
     "SpeedProfile distances must start at 0 m and increase strictly, one speed each", "target_speed"),
    ((0.0, 10.0, 10.0), (1.0, 2.0, 3.0), (),
     "SpeedProfile distances must start at 0 m and increase strictly, one speed each", "target_speed"),
    ((0.0, 10.0), (1.0,), (), "SpeedProfile distances must start at 0 m and increase strictly, one speed each",
     "target_speed"),
    ((), (), (), "SpeedProfile distances must start at 0 m and increase strictly, one speed each",
     "target_speed"),
    (((0.0,),), ((1.0,),), (), "SpeedProfile distances must start at 0 m and increase strictly, one speed each",
     "target_speed"),
    ((0.0,), (-1.0,), (), "SpeedProfile.speed = -1.0 m/s is outside [0.0, inf).", "speed"),
    ((0.0,), (1.0,), ((50.0, 1.0), (20.0, 1.0)), "SpeedProfile stops must be in order of position", "stops"),
    ((0.0,), (1.0,), ((-5.0, 1.0),), "SpeedProfile.stops.position = -5.0 m is outside [0.0, inf).",
     "stops.position"),
    ((0.0,), (1.0,), ((5.0, -1.0),), "SpeedProfile.stops.duration = -1.0 s is outside [0.0, inf).",
     "stops.duration"),
])
def test_speed_profile_refuses_a_bad_profile(distance, speed, stops, message, field):
    with pytest.raises(tm.ParameterError, match=exact(message)) as error:
        SpeedProfile(distance, speed, stops)
    assert error.value.field == field


def test_speed_profile_accepts_a_stop_at_the_start_and_no_hold():
    profile = SpeedProfile((0.0,), (0.0,), ((0.0, 0.0), (0.0, 5.0)))
    assert profile.stop_position.tolist() == [0.0, 0.0, math.inf]
    # points may be as close as the user likes, as long as they increase
    assert SpeedProfile((0.0, 0.5, 0.75), (1.0, 2.0, 0.5)).at(0.6) == 2.0


@pytest.mark.parametrize("kwargs, message", [
    (dict(kp=-1.0, ki=0.0), "Controller.kp = -1.0 N m s/m is outside [0.0, inf)."),
    (dict(kp=1.0, ki=-1.0), "Controller.ki = -1.0 N m/m is outside [0.0, inf)."),
    (dict(kp=1.0, ki=1.0, hold_speed=-0.1), "Controller.hold_speed = -0.1 m/s is outside [0.0, inf)."),
])
def test_controller_refuses_negative_gains(kwargs, message):
    with pytest.raises(tm.ParameterError, match=exact(message)):
        Controller(**kwargs)


def test_controller_defaults_and_closed_bounds():
    assert Controller(kp=0.0, ki=0.0).hold_speed == 0.05      # 5 cm/s unless told
    assert Controller(kp=0.0, ki=0.0, hold_speed=0.0).hold_speed == 0.0


# --------------------------------------------------------------------------- terrain


def test_terrain_elevation_slope_and_zones():
    # 0-100 m level, then 100-200 m rising 10 m (atan(0.1) = 5.7106 deg); soil zones from 0 and 150 m
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    loose = tm.SoilParameter.from_preset("lunar-sourcebook")
    terrain = Terrain([0.0, 100.0, 200.0], [0.0, 0.0, 10.0], [SoilZone(0.0, soil), SoilZone(150.0, loose)])
    assert terrain.length == 200.0
    assert_allclose(terrain.elevation_at(np.array([-5.0, 50.0, 150.0, 250.0])), [0.0, 0.0, 5.0, 10.0], atol=1e-12)
    assert_allclose(terrain.slope_at(np.array([-5.0, 50.0, 100.0, 150.0, 250.0])),
                    [0.0, 0.0, math.atan(0.1), math.atan(0.1), math.atan(0.1)], rtol=1e-12)
    assert terrain.zone_at(np.array([-1.0, 0.0, 149.9, 150.0, 300.0])).tolist() == [0, 0, 0, 1, 1]
    assert terrain.soil_at(np.array([10.0, 160.0]))["k_phi"].tolist() == [soil.k_phi, loose.k_phi]


@pytest.mark.parametrize("distance, elevation, starts, message, field", [
    ([0.0], [0.0], [0.0], "Terrain needs at least two profile points with one elevation each", "profile"),
    ([0.0, 1.0], [0.0], [0.0], "Terrain needs at least two profile points with one elevation each", "profile"),
    ([[0.0, 1.0]], [[0.0, 1.0]], [0.0], "Terrain needs at least two profile points with one elevation each",
     "profile"),
    ([1.0, 2.0], [0.0, 0.0], [0.0], "Terrain profile distances must start at 0 m and increase strictly "
     "(got [1.0, 2.0])", "profile"),
    ([0.0, 2.0, 2.0], [0.0, 0.0, 0.0], [0.0], "Terrain profile distances must start at 0 m and increase strictly "
     "(got [0.0, 2.0, 2.0])", "profile"),
    ([0.0, math.inf], [0.0, 0.0], [0.0], "Terrain profile distances must start at 0 m and increase strictly "
     "(got [0.0, inf])", "profile"),
    ([0.0, 1.0], [0.0, math.nan], [0.0], "Terrain profile distances must start at 0 m and increase strictly "
     "(got [0.0, 1.0])", "profile"),
    ([0.0, 10.0], [0.0, 20.0], [0.0], "Terrain profile has a segment steeper than 60 deg; "
     "the quasi-static load model is not meant for walls", "profile"),
    ([0.0, 10.0], [0.0, -17.33], [0.0], "Terrain profile has a segment steeper than 60 deg; "
     "the quasi-static load model is not meant for walls", "profile"),     # atan(1.733) = 60.01 deg
    ([0.0, 10.0], [0.0, 0.0], [], "Terrain needs at least one soil zone", "soil"),
    ([0.0, 10.0], [0.0, 0.0], [0.0, 0.0], "Soil zones must start at 0 m and increase strictly (got [0.0, 0.0])",
     "soil"),
    ([0.0, 10.0], [0.0, 0.0], [1.0], "Soil zones must start at 0 m and increase strictly (got [1.0])", "soil"),
])
def test_terrain_refuses_a_bad_path(distance, elevation, starts, message, field):
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    with pytest.raises(tm.ParameterError, match=exact(message)) as error:
        Terrain(distance, elevation, [SoilZone(s, soil) for s in starts])
    assert error.value.field == field


def test_terrain_accepts_a_slope_just_below_60_degrees():
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    terrain = Terrain([0.0, 10.0], [0.0, 17.32], [SoilZone(0.0, soil)])      # atan(1.732) = 59.9997 deg
    assert terrain.slope_at(5.0) == pytest.approx(math.atan(1.732), rel=1e-12)
    # profile points may be closer than a metre: 0.5 m rising 0.1 m is atan(0.2) = 11.31 deg
    close = Terrain([0.0, 0.5, 10.0], [0.0, 0.1, 0.1], [SoilZone(0.0, soil)])
    assert close.slope_at(0.25) == pytest.approx(math.atan(0.2), rel=1e-12) and close.slope_at(5.0) == 0.0


def test_terrain_needs_the_soil_values_of_the_simulation():
    soil = tm.SoilParameter(k_c=1400.0, k_phi=820000.0, n=1.0, cohesion=170.0, friction_angle=math.radians(33.0))
    with pytest.raises(tm.ParameterError, match=re.escape(
            "SoilParameter.shear_modulus is not given for this soil, and the rover simulation's traction needs it.")):
        Terrain([0.0, 10.0], [0.0, 0.0], [SoilZone(0.0, soil)])
    with pytest.raises(tm.ParameterError, match=re.escape(
            "SoilParameter.unit_weight is not given for this soil, and the rover simulation's bulldozing and safe "
            "load needs it.")):
        Terrain([0.0, 10.0], [0.0, 0.0], [SoilZone(0.0, soil.replace(shear_modulus=0.018))])


def test_terrain_limits_are_sharp():
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    # exactly 60 deg is a wall already (atan(tan(60 deg)) is 60 deg to the last bit)
    with pytest.raises(tm.ParameterError, match="steeper than 60 deg"):
        Terrain([0.0, 1.0], [0.0, math.tan(math.radians(60.0))], [SoilZone(0.0, soil)])
    # soil zones may be as short as the user likes
    terrain = Terrain([0.0, 10.0], [0.0, 0.0], [SoilZone(0.0, soil), SoilZone(0.5, soil), SoilZone(0.75, soil)])
    assert terrain.zone_at(np.array([0.6, 0.8])).tolist() == [1, 2]


# --------------------------------------------------------------------------- summary table


def summary(**changes):
    s = {"termination": "completed", "distance": 1000.0, "duration": 400.0, "energy": 7.2e6,
         "energy_per_distance": 7200.0, "max_sinkage": 0.0123, "mean_slip": 0.25,
         "regime_fraction": {"roll": 0.75, "stall": 0.0, "slip": 0.25, "spin": 0.0}, "safe_load_exceeded": 3,
         "stuck_position": None, "energy_balance": {"residual_fraction": 2.5e-4}, "motor_limited_fraction": 0.125,
         "newton_capped_steps": 0}
    return s | changes


def test_summary_table_units():
    rows = dict(line.split("  ", 1) for line in format_summary("demo", summary(), "out/demo").splitlines())
    rows = {k.strip(): v.strip() for k, v in rows.items()}
    # 7.2e6 J = 7200 kJ = 7.2e6 / 3.6e6 kWh = 2 kWh
    assert rows["energy (battery)"] == "7200 kJ  (2 kWh)"
    assert rows["energy per distance"] == "7200 J/m"
    assert rows["max sinkage"] == "12.3 mm"                     # 0.0123 m
    assert rows["distance"] == "1000 m" and rows["duration"] == "400 s"
    assert rows["regimes (wheel-time)"] == "roll 75.0 %, stall 0.0 %, slip 25.0 %, spin 0.0 %"
    assert rows["safe load exceeded"] == "3 wheel-steps"
    assert rows["motor-limited"] == "12.5 % of driven wheel-time"  # 0.125
    assert rows["stuck at"] == "-"
    assert rows["energy balance error"] == "0.025 % of motor work"  # 2.5e-4 of the motor work
    assert rows["results"] == "out/demo" and rows["scenario"] == "demo" and rows["termination"] == "completed"


def test_summary_table_of_a_stuck_run_without_results():
    text = format_summary("demo", summary(termination="stuck", stuck_position=123.456, energy=3.6e5), None)
    rows = {k.strip(): v.strip() for k, v in (line.split("  ", 1) for line in text.splitlines())}
    assert rows["stuck at"] == "123.5 m"                        # 4 significant figures
    assert rows["energy (battery)"] == "360 kJ  (0.1 kWh)"      # 3.6e5 J / 3.6e6 J/kWh
    assert "results" not in rows
    widths = {len(line) - len(line.lstrip()) for line in text.splitlines()}
    assert widths == {0}                                        # keys flush left, values in one column
    assert len({line.index(v) for line, v in zip(text.splitlines(), rows.values()) if v}) == 1


# --------------------------------------------------------------------------- summary figures of a short run


@pytest.fixture(scope="module")
def short_run():
    # the LRV, 2 s of a standing start on level lunar soil at 20 ms steps, every step recorded
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    rover = Rover(mass=697.0, com_position=1.143, com_height=0.55, axles=lrv_axles(), gravity=1.62)
    terrain = Terrain([0.0, 100.0], [0.0, 0.0], [SoilZone(0.0, soil)])
    model = BatchModel.from_rovers([rover], [Controller(kp=300.0, ki=100.0)], terrain, SpeedProfile((0.0,), (3.0,)))
    settings = SimulationSettings(time_step=0.02, time_limit=2.0, record_every=1)
    return simulate(model, settings), model


def test_summary_figures_are_those_of_the_recorded_steps(short_run):
    result, model = short_run
    ts, s = result.timeseries, result.summary[0]
    assert ts["time"].shape == (100, 1)                          # 2 s / 20 ms
    assert_allclose(ts["time"][:, 0], 0.02 * np.arange(1, 101), rtol=1e-12)   # end of each step
    assert s["termination"] == "time_limit"
    assert s["duration"] == pytest.approx(2.0, rel=1e-12)        # rounding of 100 x 0.02
    assert s["distance"] == ts["position"][-1, 0] and s["final_speed"] == ts["speed"][-1, 0]
    assert s["energy"] == pytest.approx(ts["energy"][-1, 0], rel=1e-12)      # the same running sum
    # below 1 m driven there is no energy per distance (the standing start says nothing of the cost)
    assert s["distance"] < 1.0 and s["energy_per_distance"] is None
    assert s["max_sinkage"] == ts["sinkage"].max()
    assert s["mean_slip"] == pytest.approx(ts["slip"].mean(), rel=1e-12)     # over steps and wheels
    for code, name in enumerate(REGIMES):
        assert s["regime_fraction"][name] == pytest.approx(np.mean(ts["regime"] == code), abs=1e-12), name
    assert s["safe_load_exceeded"] == 0 and s["stuck_position"] is None
    # stored energy of the final state: 1/2 m V^2 + the four wheels' 1/2 I omega^2; level ground, no m g dz
    v, omega = ts["speed"][-1, 0], ts["angular_speed"][-1, 0]
    e = s["energy_balance"]
    assert e["kinetic"] == pytest.approx(0.5 * 697.0 * v**2 + 0.5 * 0.6 * np.sum(omega**2), rel=1e-12)  # rounding
    assert e["potential"] == 0.0


def test_battery_energy_is_motor_power_over_efficiency(short_run):
    result, _ = short_run
    ts = result.timeseries
    # E = sum over steps and wheels of max(T omega, 0) / 0.75 x 20 ms, running
    power = np.maximum(ts["motor_torque"][:, 0] * ts["angular_speed"][:, 0], 0.0).sum(axis=1) / 0.75
    assert_allclose(ts["energy"][:, 0], 0.02 * np.cumsum(power), rtol=1e-12)  # the same sum, rounding only
    e = result.summary[0]["energy_balance"]
    assert e["battery"] - e["motor_work"] == pytest.approx(e["drive"], rel=1e-12)
    assert e["drive"] == pytest.approx(e["battery"] * 0.25, rel=1e-12)       # 1 - 0.75 of the battery


def test_record_every_keeps_every_kth_step(short_run):
    result, model = short_run
    fifth = simulate(model, SimulationSettings(time_step=0.02, time_limit=2.0, record_every=5))
    # steps 1, 6, 11, ... (k % 5 == 0 for k = 0, 5, ...): 20 rows of the 100
    assert fifth.timeseries["time"].shape == (20, 1)
    assert_allclose(fifth.timeseries["speed"], result.timeseries["speed"][::5], rtol=1e-12)  # same steps
    assert fifth.summary[0]["energy"] == pytest.approx(result.summary[0]["energy"], rel=1e-12)
    unrecorded = simulate(model, SimulationSettings(time_step=0.02, time_limit=2.0, record=False))
    assert unrecorded.timeseries == {}
    assert unrecorded.summary[0]["distance"] == result.summary[0]["distance"]


def test_safe_load_exceeded_counts_wheel_steps():
    # the LRV wheel's safe load on the paper's soil is far above its ~282 N (no step counted above); on
    # a weak soil (cohesion and friction nearly nil) every wheel is overloaded at every step
    weak = tm.SoilParameter.from_preset("lunar-white-paper").replace(cohesion=1.0, friction_angle=math.radians(5.0))
    rover = Rover(mass=697.0, com_position=1.143, com_height=0.55, axles=lrv_axles(), gravity=1.62)
    model = BatchModel.from_rovers([rover], [Controller(kp=300.0, ki=100.0)],
                                   Terrain([0.0, 100.0], [0.0, 0.0], [SoilZone(0.0, weak)]),
                                   SpeedProfile((0.0,), (3.0,)))
    result = simulate(model, SimulationSettings(time_step=0.02, time_limit=0.2))
    assert result.summary[0]["safe_load_exceeded"] == 4 * 10    # 4 wheels x 10 steps


# --------------------------------------------------------------------------- controller and stops, step by step
# (these call terramech.sim.control's step functions directly; their signatures are the simulator's internals)


def pi(speed, target, integral=0.0, kp=300.0, ki=100.0, hold=0.05, stall=(152.0, 0.0), available=(200.0, 0.0),
       brake=(150.0, 150.0)):
    from terramech.sim.control import control

    row = lambda values: np.array([values], dtype=float)                        # noqa: E731
    demand, brake_torque, rate = control(np.array([speed]), np.array([target]), np.array([integral]),
                                         np.array([kp]), np.array([ki]), np.array([hold]), row(stall),
                                         row(available), row(brake))
    return demand[0].tolist(), brake_torque[0].tolist(), float(rate[0])


def test_pi_drive_clipped_to_the_stall_torque():
    # e = 1.5 - 1 = 0.5, u = 300 * 0.5 + 100 * 0.2 = 170 N m: the driven wheel gets its 152 N m stall torque,
    # the undriven one (stall 0) nothing; below the 200 N m available the integrator runs at e = 0.5 m/s
    assert pi(1.0, 1.5, 0.2) == ([152.0, 0.0], [0.0, 0.0], 0.5)


def test_pi_integrator_stops_at_the_torque_line():
    # u = 170 >= 100 N m available on the driven wheel (the undriven one does not count): anti-windup holds I
    assert pi(1.0, 1.5, 0.2, available=(100.0, 0.0)) == ([152.0, 0.0], [0.0, 0.0], 0.0)
    # exactly at the line: u = 200 * 0.5 = 100 N m = available, saturated too
    assert pi(1.0, 1.5, kp=200.0, ki=0.0, available=(100.0, 0.0))[2] == 0.0
    # a positive error unwinds a negative integrator even while the brakes are at their limit
    # (u = 300 * 0.5 - 100 * 10 = -850 N m)
    assert pi(1.0, 1.5, -10.0) == ([0.0, 0.0], [150.0, 150.0], 0.5)
    # a negative error never winds the integrator against the line
    assert pi(1.5, 1.0, available=(0.0, 0.0), brake=(400.0, 400.0))[2] == -0.5


def test_pi_brakes_when_too_fast():
    # e = 1 - 2 = -1, u = -300 N m: brakes give 150 N m, saturated, so the integrator holds
    assert pi(2.0, 1.0) == ([0.0, 0.0], [150.0, 150.0], 0.0)
    # with 400 N m brakes u = -300 is within reach: brake 300 N m and the integrator runs at e = -1
    assert pi(2.0, 1.0, brake=(400.0, 400.0)) == ([0.0, 0.0], [300.0, 300.0], -1.0)
    # exactly at the brake limit: -u = 150 * 1 = 150 N m, saturated
    assert pi(2.0, 1.0, kp=150.0, ki=0.0)[2] == 0.0


def test_parking_brake_below_hold_speed_with_a_zero_target():
    # target 0, 0.04 m/s < 0.05 m/s: full brakes, no drive, whatever the PI says (u = -12 N m)
    assert pi(0.04, 0.0)[:2] == ([0.0, 0.0], [150.0, 150.0])
    assert pi(0.0, 0.0)[:2] == ([0.0, 0.0], [150.0, 150.0])        # at rest: u = 0, still parked
    assert pi(-0.04, 0.0)[:2] == ([0.0, 0.0], [150.0, 150.0])      # rolling back slowly too
    # at exactly 0.05 m/s the PI brakes as usual: u = 300 * -0.05 = -15 N m
    demand, brake, _ = pi(0.05, 0.0)
    assert demand == [0.0, 0.0] and brake == pytest.approx([15.0, 15.0], rel=1e-12)   # rounding of 300 * 0.05
    # a positive target does not park however slow: u = 300 * 1 = 300 N m, clipped to the stall torque
    assert pi(0.0, 1.0)[:2] == ([152.0, 0.0], [0.0, 0.0])


STOPS_PROFILE = SpeedProfile((0.0,), (2.0,), ((30.0, 1.0), (80.0, 0.5)))


def stops(position, speed, index=0, timer=0.0, dt=0.25, hold=0.05, profile=STOPS_PROFILE):
    from terramech.sim.control import stop_logic

    stopping, next_index, next_timer = stop_logic(profile, np.array([position]), np.array([speed]),
                                                  np.array([index]), np.array([timer]), np.array([hold]), dt)
    return bool(stopping[0]), int(next_index[0]), float(next_timer[0])


def test_stop_begins_at_its_position():
    assert stops(29.99, 2.0) == (False, 0, 0.0)
    assert stops(30.0, 2.0) == (True, 0, 0.0)           # from its position on, told to stop; still too fast
    assert stops(30.5, 0.05) == (True, 0, 0.0)          # at hold_speed exactly: not yet held


def test_stop_holds_for_its_duration_then_moves_on_to_the_next():
    # dt = 0.25 s (exact in binary), 1 s stop: held for the steps ending at 0.25, 0.5, 0.75 s, done at 1 s
    state, history = (0, 0.0), []
    for _ in range(4):
        stopping, index, timer = stops(30.4, 0.0, *state)
        history.append((stopping, index, timer))
        state = (index, timer)
    assert history == [(True, 0, 0.25), (True, 0, 0.5), (True, 0, 0.75), (False, 1, 0.0)]
    # the next stop is at 80 m, 0.5 s
    assert stops(50.0, 0.0, 1) == (False, 1, 0.0)
    assert stops(80.0, 0.0, 1) == (True, 1, 0.25)
    assert stops(80.0, 0.0, 1, 0.25) == (False, 2, 0.0)
    assert stops(500.0, 0.0, 2) == (False, 2, 0.0)      # no stops left


def test_a_stop_of_no_duration_is_passed_at_once():
    profile = SpeedProfile((0.0,), (2.0,), ((30.0, 0.0),))
    assert stops(30.0, 2.0, profile=profile) == (False, 1, 0.0)


def test_pi_saturation_counts_driven_wheels_only_however_weak():
    # a 0.5 N m drive is a drive: u = 0.6 * 0.5 = 0.3 N m is below its 0.5 N m line, so not saturated (the
    # other wheel's 0.2 N m line alone does not stop the integrator)
    assert pi(1.0, 1.5, kp=0.6, ki=0.0, stall=(0.5, 152.0), available=(0.5, 0.2))[2] == 0.5
    # no driven wheel at all: nothing to wind up against, the integrator holds even with u < 0
    # (u = 300 * 0.5 - 100 * 5 = -350 N m)
    assert pi(1.0, 1.5, -5.0, stall=(0.0, 0.0), available=(0.0, 0.0))[2] == 0.0


def test_pi_of_a_batch_is_rover_by_rover():
    from terramech.sim.control import control

    # rover 0 as in the first PI test but saturated (u = 170 >= 100 available), rover 1 not (u = 170 < 200)
    demand, brake, rate = control(np.array([1.0, 1.0]), np.array([1.5, 1.5]), np.array([0.2, 0.2]),
                                  np.array([300.0, 300.0]), np.array([100.0, 100.0]), np.array([0.05, 0.05]),
                                  np.full((2, 2), 152.0), np.array([[100.0, 100.0], [200.0, 200.0]]),
                                  np.full((2, 2), 150.0))
    assert rate.tolist() == [0.0, 0.5] and demand.tolist() == [[152.0, 152.0]] * 2 and brake.max() == 0.0
    # braking: rover 0 at its brake limit (u = -300, 150 N m brakes), rover 1 within it (400 N m brakes)
    demand, brake, rate = control(np.array([2.0, 2.0]), np.array([1.0, 1.0]), np.zeros(2), np.full(2, 300.0),
                                  np.full(2, 100.0), np.full(2, 0.05), np.full((2, 2), 152.0),
                                  np.full((2, 2), 152.0), np.array([[150.0, 150.0], [400.0, 400.0]]))
    assert rate.tolist() == [0.0, -1.0] and brake.tolist() == [[150.0, 150.0], [300.0, 300.0]]


def test_regimes_of_a_batch_rover_by_rover():
    # two rovers of four wheels (r = 1 m, flat, no brake), applied motor torque 30 and 10 N m, traction 20 N m:
    # rover 0 overpowers the soil (30 > 20): slip where it is propelled, spin where not;
    # rover 1 does not (10 < 20): roll where it is propelled, stall where not (decision D19)
    motor = np.array([[30.0] * 4, [10.0] * 4])
    t = TorqueBalance.collect(np.ones((2, 4)), motor, motor, np.full((2, 4), 20.0),
                              np.array([[5.0] * 4, [15.0] * 4]), np.ones((2, 4)), np.ones(2), np.zeros(2),
                              np.zeros((2, 4)))
    names = lambda codes: [[REGIMES[c] for c in row] for row in codes]         # noqa: E731
    assert names(t.regime()) == [["spin"] * 4, ["stall"] * 4]                  # not propelled unless told
    assert names(t.regime(np.array([False, False]))) == [["spin"] * 4, ["stall"] * 4]
    assert names(t.regime(np.array([False, True]))) == [["spin"] * 4, ["roll"] * 4]      # moving: rover 1
    assert names(t.regime(np.array([False, False]), np.array([True, False]))) == [["slip"] * 4, ["stall"] * 4]
    assert names(t.regime(np.array([True, True]))) == [["slip"] * 4, ["roll"] * 4]


def test_classify_defaults_to_at_rest_and_is_strict_about_traction():
    from terramech.sim import classify

    assert REGIMES[int(classify(10.0, 20.0, 0.0, False))] == "stall"        # not propelled: stall
    # T_motor within 0.1 % of T_traction overpowers the soil (a steady spin's motor sits on it): slip
    assert REGIMES[int(classify(19.99, 20.0, 0.0, True))] == "slip"
    assert REGIMES[int(classify(19.97, 20.0, 0.0, True))] == "roll"         # 0.15 % below: within its capacity


def test_gravity_share_of_a_batch_by_each_rovers_own_load():
    # rover 0: 1129.14 N on 6 deg, loads 300 / 100 / 100 / 100 N (share 0.5, 1/6, 1/6, 1/6):
    #   0.409 * 118.027 * 0.5 = 24.1365 N m and 0.409 * 118.027 / 6 = 8.0455 N m
    # rover 1: a 0.4 N model on the same slope, loads 0.1 N each (a quarter): 0.409 * 0.4 * 0.104528 / 4
    #   = 0.0042752 N m (tiny loads are loads too)
    theta = math.radians(6.0)
    load = np.array([[300.0, 100.0, 100.0, 100.0], [0.1, 0.1, 0.1, 0.1]])
    zeros = np.zeros((2, 4))
    t = TorqueBalance.collect(np.full((2, 4), 0.409), zeros, zeros, zeros, zeros, load, np.array([W, 0.4]),
                              np.array([theta, theta]), zeros)
    assert_allclose(t.gravity[0], [24.1365, 8.0455, 8.0455, 8.0455], rtol=1e-4)       # literals to 5-6 figures
    assert_allclose(t.gravity[1], [0.0042752] * 4, rtol=1e-4)


def test_loads_of_a_batch_of_different_rovers():
    # rover 0: the LRV level (offsets -1.143 / 1.147 m): N_f = 1.143 * 1129.14 / 2.29 = 563.584 N, N_r = 565.556 N
    # rover 1: 1000 N on axles at -1 and +1 m pulling F = 2000 N with h = 1 m: M = -2000 N m would need
    #          N_f = 500 - 1000 = -500 N, so the front lifts off and the rear carries all 1000 N
    # rover 2: 900 N on three axles at -1, 0, 1 m with k = 1, 2, 1, F = 100 N, h = 1 m:
    #          heave = 900 / 4 = 225, pitch = -100 / 2 = -50 -> N = 275, 450, 175 N
    offsets = np.array([[-1.143, 1.147, 1.147], [-1.0, 1.0, 1.0], [-1.0, 0.0, 1.0]])
    stiffness = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 2.0, 1.0]])
    # (three "axles" each; the first two rovers' third axle has no stiffness and so carries nothing)
    got = normal_loads(np.array([W, 1000.0, 900.0]), np.zeros(3), np.array([0.0, 2000.0, 100.0]), offsets,
                       stiffness, np.array([0.55, 1.0, 1.0]), np.array([1, 1, 1]))
    assert_allclose(got[0], [565.5556, 563.5844, 0.0], rtol=1e-6, atol=1e-9)     # literals to 7 figures
    assert_allclose(got[1], [1000.0, 0.0, 0.0], atol=1e-9)                        # rounding of exact arithmetic
    assert_allclose(got[2], [275.0, 450.0, 175.0], rtol=1e-12)


def test_rover_on_three_axles_accepts_its_centre_of_mass_anywhere_in_the_wheelbase():
    wheel = lrv_wheel()
    axles = tuple(Axle(position=p, wheel=wheel, inertia=0.6, drive=None, brake_torque=0.0) for p in (3.0, 1.0, 0.0))
    assert Rover(mass=900.0, com_position=2.0, com_height=0.6, axles=axles, gravity=1.62).com_position == 2.0
    with pytest.raises(tm.ParameterError, match=exact("Rover.com_position = 3.5 m is outside the wheelbase "
                                                      "[0.0, 3.0] m")) as error:
        Rover(mass=900.0, com_position=3.5, com_height=0.6, axles=axles, gravity=1.62)
    assert error.value.field == "com_position" and error.value.value == 3.5


@pytest.mark.parametrize("stiffness", [1.0e5, 0.5])
def test_lift_off_leaves_all_the_weight_on_the_last_axle_whatever_its_stiffness(stiffness):
    # the LRV pulling hard (F = 2500 N, h = 0.55 m): N_f = (1.143 * 1129.14 - 0.55 * 2500) / 2.29 = -36.85 N,
    # so the front lifts off and the rear axle alone carries W = 1129.14 N (564.57 N a wheel), for a stiff
    # (1e5 N/m) or a soft (0.5 N/m) suspension alike
    got = lrv_loads(0.0, 2500.0, stiffness=(stiffness, stiffness))
    assert_allclose(got, [564.57, 564.57, 0.0, 0.0], rtol=1e-12, atol=1e-9)      # rounding only
    three = lrv_loads(0.0, 2500.0, offsets=[-1.143, 0.0, 1.147], stiffness=(stiffness,) * 3, per_axle=(1, 1, 1))
    assert three.min() >= 0.0 and three.sum() == pytest.approx(W, rel=1e-12)


@pytest.mark.parametrize("positions", [(0.0, 2.29), (0.0, 1.0, 2.29)])
def test_a_run_completes_when_the_front_axle_reaches_the_end(positions):
    # a 12 m level path: the front axle is 2.29 - 1.143 = 1.147 m ahead of the centre of mass, so the run ends
    # at the first step with the centre of mass at or beyond 12 - 1.147 = 10.853 m (two or three axles alike)
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    drive = Drive(motor_torque=1.9, gear_ratio=80.0, max_motor_speed=1047.1976, efficiency=0.75)
    axles = tuple(Axle(position=p, wheel=lrv_wheel(), inertia=0.6, drive=drive, brake_torque=150.0) for p in positions)
    rover = Rover(mass=697.0, com_position=1.143, com_height=0.55, axles=axles, gravity=1.62)
    model = BatchModel.from_rovers([rover], [Controller(kp=300.0, ki=100.0)],
                                   Terrain([0.0, 12.0], [0.0, 0.0], [SoilZone(0.0, soil)]),
                                   SpeedProfile((0.0,), (3.0,)))
    result = simulate(model, SimulationSettings(time_step=0.02, time_limit=30.0))
    x = result.timeseries["position"][:, 0]
    assert result.summary[0]["termination"] == "completed"
    assert x[-1] >= 12.0 - 1.147 > x[-2]
    assert result.summary[0]["duration"] == pytest.approx(0.02 * len(x), rel=1e-12)   # rounding of the sum


def test_summary_says_what_roll_means_beside_a_large_mean_slip():
    # "roll 100 %" beside a mean slip of 0.30 reads as a contradiction: one row says a rolling wheel slips
    rows = dict(line.split("  ", 1) for line in format_summary("demo", summary(mean_slip=0.30), None).splitlines())
    rows = {k.strip(): v.strip() for k, v in rows.items()}
    assert rows["roll means"] == ("motor torque below the soil's limit r H(1) and the wheel propels; in the slip "
                                  "model a rolling wheel still slips (0.30 on average here)")
    # below a mean slip of 0.05 (ROLL_NOTE_SLIP) there is nothing to explain
    assert "roll means" not in format_summary("demo", summary(mean_slip=0.01), None)
