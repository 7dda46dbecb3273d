"""The kernel's Wong-Reece step against the numpy reference step, along every scenario and random rovers.

:func:`terramech.sim.wong_reece_step.step_wong_reece` is the same frozen-stress scheme
(decision D22) written with the vectorised :class:`terramech.WongReeceResistance`: its
entry-angle solve, node rule, braked split and stress law.  From the same state, the
kernel's step must give its result.

Tolerance 1e-10 relative: the kernel's scalar transcription of the model agrees with the
vectorised one to 1e-11 (test_kernel_wong_reece: summation order, libm against numpy's
transcendentals, and two root solves that each stop within 1e-13 of the load); the
Newton solve may amplify that by a few at most.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose
from test_kernel import numpy_state, random_rover

import terramech as tm
from terramech import kernel as k
from terramech.config import batch_model, builtin_scenarios, load_scenario
from terramech.sim.batch import initial_state, pack
from terramech.sim.wong_reece_step import step_wong_reece

RTOL = 1e-10  # see the module docstring

CHANNELS = {"normal_load": k.C_LOAD, "sinkage": k.C_SINKAGE, "entry_angle": k.C_ENTRY, "slip": k.C_SLIP,
            "tractive_force": k.C_THRUST, "soil_torque": k.C_SOIL_TORQUE, "resistance": k.C_RESISTANCE,
            "compression": k.C_COMPRESSION, "rolling": k.C_ROLLING, "max_tractive_force": k.C_MAX_THRUST,
            "safe_load": k.C_SAFE_LOAD, "motor_torque": k.C_MOTOR, "brake_torque": k.C_BRAKE,
            "motor_power": k.C_P_MOTOR, "battery_power": k.C_P_BATTERY, "slip_power": k.C_P_SLIP,
            "compaction_power": k.C_P_COMPACTION, "rolling_power": k.C_P_ROLLING, "brake_power": k.C_P_BRAKE}


def close(actual, expected, scale, what):
    """Relative to the channel's largest value (its scale near zero), element by element."""
    expected = np.asarray(expected, dtype=float)
    size = max(float(np.max(np.abs(expected))), scale)
    assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * size, err_msg=what)


def compare_along(model, settings, points=40, seen=None):
    """Run the kernel; at ``points`` steps along the way, one kernel step and one numpy step from its state."""
    packed = pack(model, replace(settings, record=False))
    assert packed.rp[0, k.MODEL] == k.MODEL_WONG_REECE
    ss, omega, aw = initial_state(packed)
    rr, rw = np.zeros((1, 1, len(k.REC_ROVER))), np.zeros((1, 1, packed.wp.shape[1], len(k.REC_WHEEL)))
    dt = settings.time_step
    first = initial_state(packed)
    k.run_serial(int(packed.rp[0, k.NSTEPS]), *packed.arrays(), *first, rr, rw)
    total = int(first[0][0, k.STEP])
    checked = 0
    for target in np.unique(np.linspace(0, total - 1, points).astype(int)):
        k.run_serial(int(target), *packed.arrays(), ss, omega, aw, rr, rw)
        if ss[0, k.ACTIVE] == 0.0:
            break
        ch, cr = k.step_once(0, *packed.arrays(), ss, omega)
        new, expected = step_wong_reece(model, numpy_state(ss, omega, 0, dt), dt)
        where = f"step {int(ss[0, k.STEP])}"
        weight = float(model.weight[0])
        for name, column in CHANNELS.items():
            close(ch[:, column], expected[name][0], 1e-3 if name in ("slip", "entry_angle", "sinkage") else 1.0,
                  f"{where} {name}")
        close(ch[:, k.C_OMEGA], new.angular_speed[0], 1e-3, f"{where} angular_speed")
        close(cr[k.R_V], new.speed[0], 1e-3, f"{where} speed")
        close(cr[k.R_X], new.position[0], 1.0, f"{where} position")
        close(cr[k.R_LONGITUDINAL], new.longitudinal_force[0], weight, f"{where} longitudinal")
        close(cr[k.R_INTEGRAL], new.integral[0], 1e-3, f"{where} integral")
        assert np.array_equal(ch[:, k.C_REGIME].astype(int), expected["regime"][0]), where
        assert np.array_equal(ch[:, k.C_OVERLOADED] > 0, expected["overloaded"][0]), where
        assert np.array_equal(ch[:, k.C_MOTOR_LIMITED] > 0, expected["motor_limited"][0]), where
        assert cr[k.R_ITERATIONS] == expected["iterations"][0] and bool(cr[k.R_CAPPED]) == expected["capped"][0]
        if seen is not None:
            seen["braked"] |= bool(np.any((ch[:, k.C_SLIP] < 0.0) & (ch[:, k.C_LOAD] > 0.0)))
            seen["backwards"] |= bool(cr[k.R_V] < 0.0 or ss[0, k.V] < 0.0)
            seen["regimes"] |= set(ch[:, k.C_REGIME].astype(int).tolist())
            seen["lift_off"] |= bool((ch[:, k.C_LOAD] == 0.0).any())
        checked += 1
    return checked


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_wong_reece_kernel_step_equals_numpy_step_along_every_builtin_scenario(name):
    config, label = load_scenario(name, ['model.wheel="wong-reece"'])
    model, settings = batch_model([config], label)
    assert compare_along(model, settings) > 20


def test_wong_reece_kernel_step_equals_numpy_step_for_random_rovers():
    rng = np.random.default_rng(2027)
    seen = {"braked": False, "backwards": False, "regimes": set(), "lift_off": False}
    settings = tm.sim.SimulationSettings(time_step=0.01, time_limit=60.0, record=False)
    for trial in range(6):
        model = random_rover(rng, axles=3 if trial % 2 == 0 else 2)
        a0 = float(rng.uniform(0.3, 0.5))
        model.wheel_models = [tm.WheelModel(wheel="wong-reece", a0=a0, a1=float(rng.uniform(-0.2, 0.3)),
                                            rear_angle=-float(rng.uniform(0.0, 0.1)),
                                            sinkage_exponent_slope=float(rng.uniform(0.0, 0.4)) * (trial % 3 == 0),
                                            lyasko=trial % 2 == 1, grouser_factor=float(rng.uniform(0.3, 1.0)))]
        assert compare_along(model, settings, points=30, seen=seen) > 10
    # the comparison covered braked wheels (negative slip, the three-panel rule) and more than one regime
    assert seen["braked"] and len(seen["regimes"]) >= 2
