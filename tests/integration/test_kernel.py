"""The compiled kernel against the numpy reference, one step at a time and one formula at a time.

The numpy step (:func:`terramech.sim.dynamics.step`, built on the vectorised
:mod:`terramech.formulas`) is an independent implementation of the same scheme: the
kernel is a scalar transcription.  Along the trajectories of every built-in scenario
and of random rovers (grousers, three sprung axles with lift-off, several soil
zones, braking, stops), the kernel's step from a state must give the numpy step's
result from that state.

Tolerance 1e-12 relative: both evaluate the same expressions in the same order;
what remains is libm against numpy's own (SIMD) transcendentals, a few units in the
last place, which the sinkage's power 2 / (2n + 1) and the Newton solve may amplify
by a few hundred at most.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

import terramech as tm
from terramech import formulas as f
from terramech.config import batch_model, builtin_scenarios, load_scenario
from terramech.resistance import evaluate_forces
from terramech.sim import dynamics
from terramech.sim import kernel as k
from terramech.sim.batch import initial_state, pack
from terramech.sim.vehicle import normal_loads

RTOL = 1e-12  # see the module docstring


def close(actual, expected, scale=None, what=""):
    """|actual - expected| <= RTOL * max(|expected|, scale): relative, with the channel's scale near zero."""
    expected = np.asarray(expected, dtype=float)
    scale = np.max(np.abs(expected)) if scale is None else scale
    assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * max(scale, 1e-300), err_msg=what)


# --------------------------------------------------------------------------- the scalar wheel model


def random_soils_and_wheels(rng, size):
    phi = rng.uniform(np.radians(20), np.radians(45), size)
    soil = dict(k_c=rng.uniform(0, 5e3, size), k_phi=rng.uniform(5e4, 1.5e6, size), n=rng.uniform(0.5, 1.5, size),
                cohesion=rng.uniform(0, 3e3, size), friction_angle=phi, unit_weight=rng.uniform(1e3, 3e4, size),
                shear_modulus=rng.uniform(0.005, 0.05, size))
    soil["N_q"] = f.bearing_capacity_factor_q(phi)
    soil["N_c"] = f.bearing_capacity_factor_c(phi)
    soil["N_gamma"] = f.bearing_capacity_factor_gamma(phi)
    soil["K_c"] = f.cohesive_deformation_modulus(phi)
    soil["K_gamma"] = f.density_deformation_modulus(phi)
    grousers = rng.random(size) < 0.5
    wheel = dict(diameter=rng.uniform(0.2, 1.5, size), width=rng.uniform(0.05, 0.5, size),
                 rolling_coefficient=rng.uniform(0, 0.3, size), braked_rolling_coefficient=rng.uniform(0, 0.5, size),
                 grouser_count=np.where(grousers, rng.integers(4, 40, size), 0).astype(float),
                 grouser_height=np.where(grousers, rng.uniform(0.001, 0.05, size), 0.0))
    return soil, wheel


def test_scalar_wheel_model_equals_the_vectorised_library():
    rng = np.random.default_rng(11)
    size = 3000
    soil, wheel = random_soils_and_wheels(rng, size)
    load = rng.uniform(-50, 3000, size)
    leading = rng.random(size) < 0.5
    # the library, vectorised: every wheel treated as grousered where it has grousers
    ns_soil = type("Soil", (), soil)
    smooth = wheel["grouser_height"] == 0.0
    expected = {}
    for mask, grousered in ((~smooth, True), (smooth, False)):
        w = type("Wheel", (), {key: value[mask] for key, value in wheel.items()} | {"has_grousers": grousered})
        s = type("Soil", (), {key: value[mask] for key, value in soil.items()})
        forces = evaluate_forces(s, w, load[mask], 1.0, leading[mask], False)
        for name in ("sinkage", "contact_length", "compression", "bulldozing", "rolling", "total_resistance",
                     "ideal_tractive_force", "max_tractive_force", "safe_load", "contact_angle",
                     "grousers_in_contact"):
            expected.setdefault(name, np.zeros(size))[mask] = getattr(forces, name)
    del ns_soil
    names = ("sinkage", "contact_length", "compression", "bulldozing", "rolling", "total_resistance",
             "ideal_tractive_force", "max_tractive_force", "safe_load", "contact_angle", "grousers_in_contact")
    got = np.array([k.wheel_forces(load[i], wheel["diameter"][i], wheel["width"][i], wheel["rolling_coefficient"][i],
                                   wheel["grouser_count"][i], wheel["grouser_height"][i], leading[i],
                                   *(soil[key][i] for key in ("k_c", "k_phi", "n", "cohesion", "friction_angle",
                                                               "unit_weight", "shear_modulus", "N_q", "N_c",
                                                               "N_gamma", "K_c", "K_gamma")))
                    for i in range(size)])
    for j, name in enumerate(names):
        # element by element: each value relative to itself (0 where the load is <= 0, exactly)
        assert_allclose(got[:, j], expected[name], rtol=RTOL, atol=0.0, err_msg=name)


def test_scalar_slip_bracket_and_slip_equal_the_library():
    rng = np.random.default_rng(12)
    s = np.concatenate([rng.uniform(-1, 1, 2000), [0.0, 1.0, -1.0, 1e-9, -1e-9]])
    length, modulus = rng.uniform(0.001, 0.3, s.size), rng.uniform(0.005, 0.05, s.size)
    got = np.array([k.shear_factor(a, b, c) for a, b, c in zip(s, length, modulus)])
    assert_allclose(got, f.shear_displacement_factor(s, length, modulus), rtol=RTOL, atol=0.0)
    x = np.concatenate([rng.uniform(0, 0.1, 1000), rng.uniform(0, 30, 1000), [0.0, 1e-2, 0.05]])
    got = np.array([k.bracket_and_slope(value) for value in x]).T
    assert_allclose(got[0], f.shear_displacement_factor(1.0, x, 1.0), rtol=RTOL, atol=0.0)
    assert_allclose(got[1], dynamics._shear_factor_slope(x), rtol=RTOL, atol=0.0)
    v, u = rng.uniform(-3, 3, 2000), rng.uniform(-3, 3, 2000)
    u[:100] = v[:100]                     # no slip
    u[100:200], v[100:200] = 1e-4 * u[100:200], 1e-4 * v[100:200]   # below the floor
    expected = dynamics.regularised_slip(v, u, 0.01)
    got = np.array([k.regularised_slip(a, b, 0.01) for a, b in zip(v, u)]).T
    for j in range(3):
        assert_allclose(got[j], expected[j], rtol=RTOL, atol=0.0)


def test_scalar_drive_limit_and_its_slope_equal_the_library():
    # the torque-speed line capped by the rated power, and the slope of its active branch, on every branch:
    # at rest, backwards, on the line, on the power cap, beyond the no-load speed, with and without a limit
    from terramech.sim.control import available_torque, available_torque_slope

    rng = np.random.default_rng(14)
    size = 4000
    stall, top = rng.uniform(0.0, 400.0, size), rng.uniform(1.0, 30.0, size)
    omega = rng.uniform(-10.0, 40.0, size)
    omega[:200] = 0.0
    power = np.where(rng.random(size) < 0.3, np.inf, rng.uniform(10.0, 800.0, size))
    expected = available_torque(stall, omega, top, rated_power=power)
    slope = available_torque_slope(stall, omega, top, rated_power=power)
    got = np.array([k._line(*values) for values in zip(stall, omega, top, power)])
    got_slope = np.array([k._line_slope(*values) for values in zip(stall, omega, top, power)])
    assert_allclose(got, expected, rtol=RTOL, atol=0.0)
    assert_allclose(got_slope, slope, rtol=RTOL, atol=0.0)
    assert np.all(np.isfinite(expected)) and np.all(np.isfinite(slope))     # no inf x 0, no 0 / 0
    capped = expected < stall * np.clip(1.0 - omega / top, 0.0, 1.0)
    assert capped.sum() > 300 and (~capped & np.isfinite(power)).sum() > 300   # both branches are exercised
    # on the cap the mechanical power is the rated power (1e-12: one division and one product)
    assert_allclose(expected[capped] * omega[capped], power[capped], rtol=1e-12)


def test_scalar_axle_loads_equal_the_library_with_lift_off():
    rng = np.random.default_rng(13)
    lifted = 0
    for _ in range(300):
        axles = int(rng.integers(2, 5))
        offset = np.sort(rng.uniform(-2, 2, axles))
        offset[0], offset[-1] = min(offset[0], -0.3), max(offset[-1], 0.3)   # CoM inside the wheelbase
        stiffness = rng.uniform(1e4, 1e6, axles)
        weight, slope = rng.uniform(100, 5000), rng.uniform(-0.5, 0.5)
        longitudinal, height = rng.uniform(-3000, 3000), rng.uniform(0, 1.5)
        per_axle = np.ones(axles, dtype=int)
        expected = normal_loads(np.array([weight]), np.array([slope]), np.array([longitudinal]), offset[None],
                                stiffness[None], height, per_axle)[0]
        got = np.zeros(axles)
        k.axle_loads(weight * np.cos(slope), -(height * longitudinal), offset, stiffness, axles,
                     np.zeros(axles, dtype=bool), got)
        close(got, expected, what="axle loads")
        lifted += int((expected == 0.0).any())
    assert lifted > 20  # the lift-off branch is exercised, not only the loaded one


# --------------------------------------------------------------------------- one step along trajectories


def numpy_state(ss, omega, i, dt):
    row = slice(i, i + 1)
    return dynamics.State(time=float(ss[i, k.STEP]) * dt, position=ss[row, k.X].copy(), speed=ss[row, k.V].copy(),
                          angular_speed=omega[row].copy(), integral=ss[row, k.INTEGRAL].copy(),
                          longitudinal_force=ss[row, k.LONGITUDINAL].copy(),
                          stop_index=ss[row, k.STOP_INDEX].astype(np.int64), stop_timer=ss[row, k.STOP_TIMER].copy())


WHEEL_CHANNELS = {"normal_load": k.C_LOAD, "sinkage": k.C_SINKAGE, "slip": k.C_SLIP, "tractive_force": k.C_THRUST,
                  "resistance": k.C_RESISTANCE, "motor_torque": k.C_MOTOR, "brake_torque": k.C_BRAKE,
                  "compression": k.C_COMPRESSION, "bulldozing": k.C_BULLDOZING, "rolling": k.C_ROLLING,
                  "max_tractive_force": k.C_MAX_THRUST, "safe_load": k.C_SAFE_LOAD, "motor_power": k.C_P_MOTOR,
                  "battery_power": k.C_P_BATTERY, "slip_power": k.C_P_SLIP, "compaction_power": k.C_P_COMPACTION,
                  "bulldozing_power": k.C_P_BULLDOZING, "rolling_power": k.C_P_ROLLING, "brake_power": k.C_P_BRAKE}


def compare_along(model, settings, points=60, seen=None):
    """Run the kernel; at ``points`` steps along the way, one kernel step and one numpy step from its state."""
    packed = pack(model, replace(settings, record=False))
    ss, omega, aw = initial_state(packed)
    rr, rw = np.zeros((1, 1, len(k.REC_ROVER))), np.zeros((1, 1, packed.wp.shape[1], len(k.REC_WHEEL)))
    dt = settings.time_step
    first = initial_state(packed)
    k.run_serial(int(packed.rp[0, k.NSTEPS]), *packed.arrays(), *first, rr, rw)
    total = int(first[0][0, k.STEP])   # the steps the run takes: sample along all of them
    checked = 0
    for target in np.unique(np.linspace(0, total - 1, points).astype(int)):
        k.run_serial(int(target), *packed.arrays(), ss, omega, aw, rr, rw)
        if ss[0, k.ACTIVE] == 0.0:
            break
        ch, cr = k.step_once(0, *packed.arrays(), ss, omega)
        new, expected = dynamics.step(model, numpy_state(ss, omega, 0, dt), dt)
        where = f"step {int(ss[0, k.STEP])}"
        for name, column in WHEEL_CHANNELS.items():
            close(ch[:, column], expected[name][0], what=f"{where} {name}")
        close(ch[:, k.C_OMEGA], new.angular_speed[0], what=f"{where} angular_speed")
        close(cr[k.R_V], new.speed[0], scale=max(abs(new.speed[0]), 1e-3), what=f"{where} speed")
        close(cr[k.R_X], new.position[0], what=f"{where} position")
        close(cr[k.R_PITCH], expected["pitch"][0], scale=1.0, what=f"{where} pitch")   # [rad]: 1e-12 of a radian
        close(cr[k.R_INTEGRAL], new.integral[0], scale=max(abs(new.integral[0]), 1e-3), what=f"{where} integral")
        close(cr[k.R_LONGITUDINAL], new.longitudinal_force[0], scale=model.weight[0], what=f"{where} longitudinal")
        assert cr[k.R_STOP_INDEX] == new.stop_index[0] and cr[k.R_STOP_TIMER] == pytest.approx(new.stop_timer[0])
        assert np.array_equal(ch[:, k.C_REGIME].astype(int), expected["regime"][0]), where
        assert np.array_equal(ch[:, k.C_MOTOR_LIMITED] > 0, expected["motor_limited"][0]), where
        assert cr[k.R_ITERATIONS] == expected["iterations"][0] and bool(cr[k.R_CAPPED]) == expected["capped"][0]
        if seen is not None:
            seen["lift_off"] |= bool((ch[:, k.C_LOAD] == 0.0).any())
            seen["braking"] |= bool((ch[:, k.C_BRAKE] > 0.0).any())
            seen["regimes"] |= set(ch[:, k.C_REGIME].astype(int).tolist())
            seen["zones"].add(int(np.searchsorted(model.terrain.zone_start, ss[0, k.X], side="right")))
            omega_new = ch[:, k.C_OMEGA]
            power = model.rated_power[0]
            # the motor on the power branch: held back, and at its rated power (1e-12: one division)
            seen["power_bound"] |= bool(np.any((ch[:, k.C_MOTOR_LIMITED] > 0) & (omega_new > 0.0) & np.isfinite(power)
                                               & (np.abs(ch[:, k.C_MOTOR] * omega_new - power) <= 1e-12 * power)))
        checked += 1
    return checked


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_kernel_step_equals_numpy_step_along_every_builtin_scenario(name):
    config, label = load_scenario(name)
    model, settings = batch_model([config], label)
    assert compare_along(model, settings) > 30


def random_rover(rng, axles):
    soil = tm.SoilParameter.from_preset("lunar-white-paper")
    positions = np.sort(rng.uniform(0, 3.5, axles))
    positions -= positions[0]
    positions[-1] = max(positions[-1], 1.5)
    axle_list = []
    for p in positions:
        grousers = rng.random() < 0.6
        wheel = tm.WheelParameter(diameter=rng.uniform(0.5, 1.0), width=rng.uniform(0.15, 0.35),
                                  rolling_coefficient=rng.uniform(0.02, 0.08), braked_rolling_coefficient=0.2,
                                  grouser_count=int(rng.integers(8, 24)) if grousers else 0,
                                  grouser_height=rng.uniform(0.005, 0.03) if grousers else 0.0)
        # rated power: none, one that binds (the line peaks at T_stall omega_max / 4 = 260-790 W here, and the
        # wheels turn at up to about 10 rad/s), or one far above the line's peak, which never binds
        power = (None, float(rng.uniform(80.0, 250.0)), 5.0e3)[int(rng.integers(0, 3))]
        drive = tm.sim.Drive(motor_torque=rng.uniform(1.0, 3.0), gear_ratio=80.0, max_motor_speed=1047.2,
                             efficiency=0.75, rated_power=power) if rng.random() < 0.8 or p == positions[-1] else None
        axle_list.append(tm.sim.Axle(position=float(p), wheel=wheel, inertia=rng.uniform(0.3, 1.0), drive=drive,
                                     brake_torque=rng.uniform(50, 200), suspension_stiffness=rng.uniform(3e4, 3e5)))
    # a CoM high and far back: hard braking downhill and acceleration uphill lift an axle off
    rover = tm.sim.Rover(mass=rng.uniform(300, 1200), com_position=float(positions[-1] * rng.uniform(0.05, 0.3)),
                         com_height=rng.uniform(0.8, 1.5), axles=tuple(axle_list), gravity=1.62)
    soft = soil.replace(k_phi=soil.k_phi * rng.uniform(0.2, 0.6), cohesion=soil.cohesion * 0.5)
    zones = [tm.sim.SoilZone(0.0, soil), tm.sim.SoilZone(float(rng.uniform(10, 20)), soft),
             tm.sim.SoilZone(float(rng.uniform(25, 35)), soil)]
    terrain = tm.sim.Terrain([0.0, 8.0, 25.0, 40.0, 60.0], [0.0, 0.0, 5.0, 5.0, -3.0], zones)
    profile = tm.sim.SpeedProfile((0.0, 20.0, 40.0), (2.5, 0.8, 1.8), stops=((30.0, 2.0),))
    controller = tm.sim.Controller(kp=rng.uniform(200, 600), ki=rng.uniform(50, 200))
    return tm.sim.BatchModel.from_rovers([rover], [controller], terrain, profile)


def test_kernel_step_equals_numpy_step_for_random_rovers():
    rng = np.random.default_rng(2026)
    seen = {"lift_off": False, "braking": False, "regimes": set(), "zones": set(), "power_bound": False}
    settings = tm.sim.SimulationSettings(time_step=0.01, time_limit=90.0, record=False)
    powers = set()
    for trial in range(8):
        model = random_rover(rng, axles=3 if trial % 2 == 0 else 2)
        assert compare_along(model, settings, points=80, seen=seen) > 10
        powers |= {"none" if np.isinf(p) else ("high" if p > 1e3 else "low") for p in model.rated_power[0]}
    # the features the comparison is meant to cover did occur along the way
    assert seen["lift_off"] and seen["braking"] and seen["power_bound"]
    assert powers == {"none", "low", "high"}    # drives without a limit, with one that binds, one that does not
    assert len(seen["zones"]) >= 2 and len(seen["regimes"]) >= 2


# --------------------------------------------------------------------------- whole runs


def test_whole_short_runs_of_kernel_and_numpy_loop_agree():
    # the two loops, not only the two steps: the same summary from the same config.  1e-9: thousands of
    # steps may each differ in the last bits (see the module docstring); the run is smooth, so they do not
    # grow beyond that
    for overrides in ([], ['terrain.segments=[{length="60 m", slope="6 deg"}]']):
        config, label = load_scenario("apollo15-traverse", ['simulation.time_limit="15 s"', *overrides])
        model, settings = batch_model([config], label)
        fast = tm.sim.simulate(model, settings).summary[0]
        slow = tm.sim.simulate_reference(model, settings).summary[0]
        assert fast["termination"] == slow["termination"]
        for key in ("distance", "duration", "energy", "max_sinkage", "mean_slip", "motor_limited_fraction"):
            assert fast[key] == pytest.approx(slow[key], rel=1e-9, abs=1e-12), key
        for name, value in slow["regime_fraction"].items():
            assert fast["regime_fraction"][name] == pytest.approx(value, abs=1e-9), name


def test_a_drive_without_a_rating_packs_inf_and_runs_as_an_unreachable_one():
    # no rated power packs W_POWER = inf (undriven wheels too), and the run is finite and exactly that of a
    # rating no wheel reaches (1 MW, against the line's 497 W peak): the cap's branch is never taken and
    # no inf x 0 or 0 / 0 enters anywhere (the kernel's status check would fail a non-finite state)
    import tomllib

    text = builtin_scenarios()["apollo15-traverse"].read_text(encoding="utf-8")
    assert 'rated_power = "186 W"' in text
    data = tomllib.loads(text.replace('rated_power = "186 W"', ""))
    data["simulation"]["time_limit"] = "60 s"
    for undriven_front in (False, True):
        data["rover"]["axles"][1]["driven"] = not undriven_front
        none = tm.config.ScenarioConfig.model_validate(data)
        assert none.rover.drive.rated_power is None
        model, settings = batch_model([none], "no rating")
        assert np.all(pack(model, settings).wp[0, :, k.W_POWER] == np.inf)
        rated = load_scenario("apollo15-traverse", ['simulation.time_limit="60 s"', 'rover.drive.rated_power="1 MW"']
                              + (["rover.axles.1.driven=false"] if undriven_front else []))[0]
        got = tm.sim.simulate(model, settings).summary[0]
        assert got == tm.sim.simulate(*batch_model([rated], "1 MW")).summary[0]   # exactly: the same arithmetic
        assert got["termination"] != "failed" and np.isfinite(got["energy_balance"]["residual"])
        # the front axle undriven: stuck on level ground (its gradeability is negative), its rear wheels spinning
        assert got["termination"] == ("stuck" if undriven_front else "time_limit")


def test_results_do_not_depend_on_the_thread_count():
    import numba

    runs = [("apollo15-traverse", [f'rover.mass="{m} kg"', 'simulation.time_limit="20 s"']) for m in
            np.linspace(500, 900, 16)]
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = tm.run_batch(runs)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = tm.run_batch(runs)
    finally:
        numba.set_num_threads(before)
    assert [r["summary"] for r in one] == [r["summary"] for r in many]   # exactly: rovers share nothing


def test_a_state_that_goes_non_finite_is_a_simulation_error():
    # gravity 1e300 m/s^2: the weight overflows to inf at the first step; the kernel stops the rover and
    # Python raises the library's error naming step, time and quantity
    config, label = load_scenario("apollo15-traverse", ['simulation.time_limit="1 s"'])
    model, settings = batch_model([config], label)
    model.gravity = np.array([1e300])
    model.__post_init__()
    with pytest.raises(tm.SimulationError, match=r"became non-finite at step 1 \(t = 0.01 s\)") as info:
        tm.sim.simulate(model, settings)
    assert info.value.step == 1 and info.value.time == pytest.approx(0.01) and info.value.quantity


def test_a_motor_limited_rover_that_stops_ends_stalled_in_both_loops():
    # slope-climb's 18 deg slope with a 0.7 N m motor: the rover climbs a little, stops and stays at rest with
    # every driven wheel in stall (its motor at its limit) or spin; it ends "stalled" stuck_time (5 s) after it
    # stopped, instead of running to its 900 s time limit.  The numpy loop is the independent path (1e-9 as above)
    config, label = load_scenario("slope-climb", ['rover.drive.motor_torque="0.7 N m"', 'simulation.time_step="20 ms"'])
    model, settings = batch_model([config], label)
    fast = tm.sim.simulate(model, settings)
    slow = tm.sim.simulate_reference(model, settings).summary[0]
    s = fast.summary[0]
    assert s["termination"] == slow["termination"] == "stalled"
    for key in ("distance", "duration", "energy"):
        assert s[key] == pytest.approx(slow[key], rel=1e-9, abs=1e-12), key
    assert s["duration"] < 100.0 and s["stuck_position"] is None
    speed = fast.timeseries["speed"][:, 0]
    time = fast.timeseries["time"][:, 0]
    at_rest = time > s["duration"] - 5.0 + 1e-9          # the last stuck_time of the run
    assert np.all(np.abs(speed[at_rest]) < 0.01)          # slower than stuck_speed all through it
