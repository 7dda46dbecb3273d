"""Parts of the rover simulator, each alone: load balance, regimes, slip, the library coupling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import terramech as tm
from terramech.sim.dynamics import regularised_slip
from terramech.sim.torques import REGIMES, classify
from terramech.sim.vehicle import normal_loads

PER_AXLE = np.array([2, 2])


def loads(weight, slope, force, offsets, stiffness=None, height=0.55, per_axle=PER_AXLE):
    offsets = np.asarray(offsets, dtype=float)
    stiffness = np.ones_like(offsets) if stiffness is None else np.asarray(stiffness, dtype=float)
    return normal_loads(np.array([weight]), np.array([slope]), np.array([force]), offsets, stiffness,
                        height, per_axle)[0]


def test_level_ground_centred_mass_splits_evenly():
    # W = 697 kg * 1.62 m/s^2 = 1129.14 N on 4 wheels: 282.285 N each
    assert_allclose(loads(1129.14, 0.0, 0.0, [-1.145, 1.145]), [282.285] * 4, rtol=1e-12)  # exact arithmetic


def test_offset_centre_of_mass_follows_the_lever_rule():
    # rear axle 1.0 m behind the centre of mass, front 1.29 m ahead (wheelbase 2.29 m), W = 1000 N:
    # N_front = 1000 * 1.0 / 2.29 = 436.681 N, N_rear = 1000 * 1.29 / 2.29 = 563.319 N; two wheels per axle
    got = loads(1000.0, 0.0, 0.0, [-1.0, 1.29])
    assert_allclose(got, [281.6594, 281.6594, 218.3406, 218.3406], rtol=1e-6)  # literals to 7 figures


def test_slope_and_traction_transfer_load_to_the_rear():
    # theta = 10 deg, W = 1000 N held on the slope: sum of ground forces = W sin(theta) = 173.648 N,
    # N_f + N_r = W cos(theta) = 984.808 N, 1.145 (N_f - N_r) = -0.55 * 173.648 = -95.506 -> N_f - N_r = -83.411
    # N_f = 450.698 N, N_r = 534.109 N; per wheel half of each
    theta = math.radians(10.0)
    got = loads(1000.0, theta, 1000.0 * math.sin(theta), [-1.145, 1.145])
    assert_allclose(got, [267.0547, 267.0547, 225.3492, 225.3492], rtol=1e-5)  # literals to 6-7 figures


def test_three_axles_on_equal_springs_share_heave_and_pitch():
    # x = -1, 0, 1 m, equal k: heave = Fz / 3k, pitch = M / 2k -> N_i = Fz/3 + M x_i / 2
    # Fz = 900 N, M = -h F = -0.5 * 120 = -60 N m -> 330, 300, 270 N (one wheel per axle)
    got = loads(900.0, 0.0, 120.0, [-1.0, 0.0, 1.0], height=0.5, per_axle=np.array([1, 1, 1]))
    assert_allclose(got, [330.0, 300.0, 270.0], rtol=1e-12)  # exact arithmetic


def test_a_wheel_that_would_pull_lifts_off_instead():
    # +-1 m axles, Fz = 1000 N, moment -h F = -2000 N m would need N_f = -500 N: the front lifts off
    got = loads(1000.0, 0.0, 2000.0, [-1.0, 1.0], height=1.0, per_axle=np.array([1, 1]))
    assert got.min() >= 0.0
    assert_allclose(got, [1000.0, 0.0], atol=1e-9)  # all load on the rear axle


@pytest.mark.parametrize("motor, traction, brake, propelling, expected", [
    (10.0, 20.0, 0.0, True, "roll"),       # T_motor < T_traction, the rover propelled
    (10.0, 20.0, 0.0, False, "stall"),     # T_motor < T_traction, the rover not propelled
    (30.0, 20.0, 0.0, True, "slip"),       # T_motor > T_traction, propelled
    (30.0, 20.0, 0.0, False, "spin"),      # T_motor > T_traction, not propelled: stuck
    (19.99, 20.0, 0.0, False, "spin"),     # within 0.1 % of T_traction: a steady spin's motor sits on it
    (19.97, 20.0, 0.0, False, "stall"),    # 0.15 % below: the soil is not overpowered
    (0.0, 20.0, 0.0, True, "stall"),       # coasting (no drive torque) does not propel
    (0.0, 0.0, 0.0, False, "stall"),       # lifted, undriven wheel: nothing applied
    (5.0, 20.0, 8.0, True, "stall"),       # braking more than driving does not propel
    (5.0, 0.0, 0.0, True, "slip"),         # a lifted wheel (T_traction = 0) under drive torque
])
def test_four_regimes_follow_the_papers_inequalities(motor, traction, brake, propelling, expected):
    assert REGIMES[int(classify(motor, traction, brake, propelling))] == expected


def test_regularised_slip_is_the_library_slip_above_the_floor():
    rng = np.random.default_rng(7)
    v = rng.uniform(-5, 5, 2000)
    u = rng.uniform(-5, 5, 2000)
    keep = np.maximum(abs(u), abs(v)) > 0.01
    s, _, _ = regularised_slip(v[keep], u[keep], 0.01)
    assert_allclose(s, tm.slip_ratio(v[keep], u[keep], 1.0), rtol=1e-14, atol=1e-15)  # same formula


def test_regularised_slip_partials_match_finite_differences():
    v = np.array([1.0, 2.0, 0.5, -1.0, 0.004])
    u = np.array([1.5, 1.0, 0.5, -2.0, 0.002])
    s, ds_du, ds_dv = regularised_slip(v, u, 0.01)
    h = 1e-7
    fd_u = (regularised_slip(v, u + h, 0.01)[0] - regularised_slip(v, u - h, 0.01)[0]) / (2 * h)
    fd_v = (regularised_slip(v + h, u, 0.01)[0] - regularised_slip(v - h, u, 0.01)[0]) / (2 * h)
    # central differences with h = 1e-7 on O(1) functions: truncation and rounding ~1e-7
    assert_allclose(ds_du, fd_u, rtol=1e-5, atol=1e-6)
    assert_allclose(ds_dv, fd_v, rtol=1e-5, atol=1e-6)


def test_a_recording_too_large_for_memory_is_refused_before_the_run():
    from terramech.sim.simulation import _check_recording_size

    # 37 730 rows x 1000 rovers x (7 + 4 * 9) channels x 8 bytes = 13.0 GB > 4 GiB
    with pytest.raises(tm.ParameterError, match=r"record=False"):
        _check_recording_size(37_730, 1000, 4)
    _check_recording_size(37_730, 1, 4)   # one rover: 13 MB, fine
