"""The kernel's loop at its edges: stops, undriven rovers, recording strides, reversing, packing, sums.

Each expected value comes from a hand argument stated beside it or from an independent
run (the same rover without the feature, the rover alone instead of in a batch).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import terramech as tm
from terramech import kernel as k
from terramech.config import batch_model, load_scenario
from terramech.sim.batch import pack

FLAT = ['terrain.segments=[{length = "150 m", slope = "0 deg"}]']


def run(overrides, scenario="apollo15-traverse"):
    return tm.run_scenario(scenario, list(overrides), plots=False)


def test_a_zero_length_stop_is_no_stop():
    # a stop of 0 s is over the moment it is reached: the target never drops to 0, so the run is exactly the
    # run without it (the same arithmetic, step for step)
    base = [*FLAT, 'simulation.time_limit="40 s"']
    plain = run(base)["summary"]
    stopped = run([*base, 'controller.stops=[{position = "20 m", duration = "0 s"}]'])["summary"]
    assert stopped == plain


def test_a_stop_holds_the_rover_for_its_duration():
    # a 3 s stop at 20 m: the rover brakes to below hold_speed (0.05 m/s) there, its timer runs 3 s while held,
    # then it drives on.  So the run takes at least 3 s longer to reach 100 m than one without the stop.
    base = [*FLAT, 'simulation.time_limit="300 s"', 'terrain.segments=[{length = "100 m", slope = "0 deg"}]']
    plain = run(base)["summary"]
    stopped = run([*base, 'controller.stops=[{position = "20 m", duration = "3 s"}]'])["summary"]
    assert plain["termination"] == stopped["termination"] == "completed"
    assert stopped["duration"] >= plain["duration"] + 3.0


def test_a_rover_without_a_driven_wheel_is_never_stuck():
    # no motor torque on any wheel: no wheel is driven, so "every driven wheel spins" never holds and the rover
    # at rest on level ground runs to its time limit (stuck needs a driven wheel spinning)
    summary = run([*FLAT, 'rover.drive.motor_torque="0 N m"', 'simulation.time_limit="12 s"',
                   'simulation.stuck_time="2 s"'])["summary"]
    assert summary["termination"] == "time_limit"
    assert summary["stuck_position"] is None
    assert summary["distance"] == 0.0 and summary["motor_limited_fraction"] == 0.0


@pytest.mark.parametrize(("limit", "every", "rows", "last_time"), [
    # 105 steps of 10 ms, a row every 10 steps: rows at steps 0, 10, ..., 100 -> 11 rows, the last at t = 1.01 s
    ("1.05 s", 10, 11, 1.01),
    # 100 steps, a row every 10: steps 0, ..., 90 -> 10 rows, the last at t = 0.91 s
    ("1 s", 10, 10, 0.91),
    # 7 steps, a row every 3: steps 0, 3, 6 -> 3 rows, the last at t = 0.07 s
    ("0.07 s", 3, 3, 0.07),
])
def test_the_last_recorded_row_when_the_stride_does_not_divide_the_steps(limit, every, rows, last_time):
    result = run([f'simulation.time_limit="{limit}"', f"simulation.record_every={every}"])["result"]
    time = result.timeseries["time"][:, 0]
    assert time.size == rows
    assert time[-1] == pytest.approx(last_time, rel=1e-12)      # (k + 1) dt, one product
    assert np.all(np.isfinite(result.timeseries["speed"]))


def test_a_rover_that_ends_early_records_up_to_its_last_step():
    # a 12 m track completes after K steps; with a row every 7 steps the rows are steps 0, 7, ..., the last
    # recorded one the last multiple of 7 below K: ceil(K / 7) rows, the last at ((K - 1) // 7 * 7 + 1) dt
    out = run(['terrain.segments=[{length = "12 m", slope = "0 deg"}]', "simulation.record_every=7"])
    steps = round(out["summary"]["duration"] / 0.01)
    time = out["result"].timeseries["time"][:, 0]
    assert out["summary"]["termination"] == "completed"
    assert time.size == -(-steps // 7)
    assert time[-1] == pytest.approx(((steps - 1) // 7 * 7 + 1) * 0.01, rel=1e-12)


def test_recorded_energy_is_the_battery_energy():
    # the recorded energy channel at the last row of a run recorded every step is the summary's battery energy
    out = run([*FLAT, 'simulation.time_limit="5 s"', "simulation.record_every=1"])
    assert out["result"].timeseries["energy"][-1, 0] == out["summary"]["energy_balance"]["battery"]
    assert out["summary"]["energy_balance"]["battery"] > out["summary"]["energy_balance"]["motor_work"]


def test_a_rover_driven_backwards_on_level_ground_mirrors_one_driven_forwards():
    # the white paper's rover symmetric about its centre of mass (axles at 0 and 2.29 m, centre of mass at
    # 1.145 m on the ground, both axles bulldozing as the leading one): a step from (V, omega) and one from
    # (-V, -omega) are mirror images: speeds and forces negated, loads and sinkage alike
    config, label = load_scenario("apollo15-traverse", [
        *FLAT, 'rover.drive.motor_torque="0 N m"', 'rover.brake.torque="0 N m"', 'rover.com_height="0 m"',
        'rover.com_position="1.145 m"', 'controller.target_speed="0 m/s"'])
    model, settings = batch_model([config], label)
    packed = pack(model, settings)
    ss, omega, _aw = tm.sim.batch.initial_state(packed)
    ss[0, k.X] = 50.0
    steps = []
    for sign in (1.0, -1.0):
        state, rates = ss.copy(), omega.copy()
        state[0, k.V] = sign * 2.0
        rates[0, :] = sign * 2.0 / 0.409 * 1.05
        steps.append(k.step_once(0, *packed.arrays(), state, rates))
    (ch_f, cr_f), (ch_b, cr_b) = steps
    assert cr_f[k.R_V] == pytest.approx(-cr_b[k.R_V], rel=1e-14)
    for channel in (k.C_THRUST, k.C_OMEGA, k.C_SLIP):
        assert ch_f[:, channel] == pytest.approx(-ch_b[:, channel], rel=1e-14)
    for channel in (k.C_LOAD, k.C_SINKAGE):
        assert ch_f[:, channel] == pytest.approx(ch_b[:, channel], rel=1e-14)
    # the resistances swap axles: the leading one's includes its bulldozing
    assert ch_f[:, k.C_RESISTANCE] == pytest.approx(ch_b[::-1, k.C_RESISTANCE], rel=1e-14)
    # going forward the front axle (wheels 2, 3) bulldozes, going backward the rear one (wheels 0, 1)
    assert np.all(ch_f[2:, k.C_BULLDOZING] > 0.0) and np.all(ch_f[:2, k.C_BULLDOZING] == 0.0)
    assert np.all(ch_b[:2, k.C_BULLDOZING] > 0.0) and np.all(ch_b[2:, k.C_BULLDOZING] == 0.0)


def test_identical_wheels_are_grouped_per_axle_and_counted():
    # the LRV: four identical wheels, two per axle; wheels on different axles stand at different loads, so
    # each axle is its own group: leads 0 and 2, counted twice each
    config, label = load_scenario("apollo15-traverse")
    wp = pack(*batch_model([config], label)).wp[0]
    assert wp[:, k.W_LEAD].tolist() == [0.0, 0.0, 2.0, 2.0]
    assert wp[:, k.W_COUNT].tolist() == [2.0, 0.0, 2.0, 0.0]
    # an undriven front axle differs from the rear one only in its drive: still two groups
    config, label = load_scenario("apollo15-traverse", ["rover.axles.1.driven=false"])
    wp = pack(*batch_model([config], label)).wp[0]
    assert wp[:, k.W_LEAD].tolist() == [0.0, 0.0, 2.0, 2.0] and wp[2, k.W_STALL] == 0.0 < wp[0, k.W_STALL]


def test_packed_columns_are_the_models_fields():
    config, label = load_scenario("apollo15-traverse", ['rover.wheel.braked_rolling_coefficient=0.3',
                                                        'controller.kp="250 N m s/m"', 'controller.ki="40 N m/m"'])
    model, settings = batch_model([config], label)
    packed = pack(model, settings)
    rp, wp = packed.rp[0], packed.wp[0]
    assert np.all(wp[:, k.W_ROLLING] == 0.05) and np.all(wp[:, k.W_BRAKED_ROLLING] == 0.3)
    assert rp[k.KP] == 250.0 and rp[k.KI] == 40.0
    # the run completes when the front axle reaches the terrain's end: the centre of mass at the length less
    # the front axle's offset ahead of it
    assert rp[k.END] == model.terrain.length - model.axle_offset[0, -1]
    phi = model.terrain.zones[0].soil.friction_angle
    soil = packed.soil[0, 0]
    assert soil[k.S_TAN_PHI] == math.tan(phi)
    assert soil[k.S_TAN_RUPTURE] == math.tan(0.25 * math.pi - 0.5 * phi)      # eq. (19)
    assert soil[k.S_TAN_PASSIVE] == math.tan(0.25 * math.pi + 0.5 * phi)      # eq. (17)


def test_a_mixed_batch_gives_every_rover_its_alone_result_on_either_law():
    # white-paper and Wong-Reece rovers interleaved in one batch, with different soils, slopes and stops: each
    # rover's summary is exactly its run alone (rovers share nothing; each law's rovers run in their own loop)
    runs = [("apollo15-traverse", [f'model.wheel="{m}"', f'terrain.segments=[{{length = "60 m", slope = "{a} deg"}}]',
                                   'simulation.time_limit="25 s"', *extra])
            for m, a, extra in (("wong-reece", 4, []), ("white-paper", -3, ['controller.stops=[{position = "5 m", '
                                                                               'duration = "2 s"}]']),
                                ("white-paper", 8, []), ("wong-reece", -2, ['terrain.soil=[{start = "0 m", preset = '
                                                                            '"lunar-sourcebook"}]']))]
    together = tm.run_batch(runs)
    for (scenario, overrides), batch in zip(runs, together):
        assert batch["summary"] == run(overrides, scenario)["summary"]


def test_a_stuck_rover_is_stuck_where_it_stands():
    # a 20 deg climb is beyond this rover's gradeability on the paper's soil: it never moves (its brakes hold it
    # at the start while the wheels spin), so it is stuck at 0 m, its final position
    out = run(['terrain.segments=[{length = "100 m", slope = "20 deg"}]', 'simulation.time_limit="20 s"',
               "simulation.record_every=1"])
    summary, series = out["summary"], out["result"].timeseries
    assert summary["termination"] == "stuck"
    assert summary["stuck_position"] == summary["distance"] == 0.0
    # stuck_time (5 s) after the first step of the spell in which every driven wheel spins and the rover is slower
    # than stuck_speed: that spell's first step k0 (0-based) makes the run end after step k0 + 500, at
    # (k0 + 500) x 10 ms
    spinning = np.all(series["regime"][:, 0, :] == tm.sim.REGIMES.index("spin"), axis=1)
    slow = np.abs(series["speed"][:, 0]) < 0.01
    spell = spinning & slow
    k0 = int(np.flatnonzero(~spell)[-1]) + 1 if not spell.all() else 0
    assert spell[k0:].all() and spell[k0:].size == 500
    assert summary["duration"] == pytest.approx((k0 + 500) * 0.01, rel=1e-12)


def test_a_motor_turned_backwards_draws_nothing_from_the_battery():
    # rolling backwards at 1 m/s while the controller asks for forward torque: the motor's power T omega is
    # negative (the wheel drives the motor), and the battery neither gives nor takes (no regeneration): 0 W
    config, label = load_scenario("apollo15-traverse", [*FLAT, 'controller.target_speed="2 m/s"'])
    model, settings = batch_model([config], label)
    packed = pack(model, settings)
    ss, omega, _aw = tm.sim.batch.initial_state(packed)
    ss[0, k.X] = 50.0
    ss[0, k.V] = -1.0
    omega[0, :] = -1.0 / 0.409
    ch, _cr = k.step_once(0, *packed.arrays(), ss, omega)
    assert np.all(ch[:, k.C_MOTOR] > 0.0) and np.all(ch[:, k.C_OMEGA] < 0.0)
    assert np.all(ch[:, k.C_P_MOTOR] < 0.0)
    assert np.all(ch[:, k.C_P_BATTERY] == 0.0)


def _step_at(overrides, v, omega_rim, x=50.0, integral=0.0):
    """One kernel step and one numpy step from a state (speed v, every rim at ``omega_rim`` m/s)."""
    from test_kernel import numpy_state

    from terramech.sim import dynamics

    config, label = load_scenario("apollo15-traverse", list(overrides))
    model, settings = batch_model([config], label)
    packed = pack(model, settings)
    ss, omega, _aw = tm.sim.batch.initial_state(packed)
    ss[0, k.X], ss[0, k.V], ss[0, k.INTEGRAL] = x, v, integral
    omega[0, :] = omega_rim / 0.409
    ch, cr = k.step_once(0, *packed.arrays(), ss, omega)
    new, expected = dynamics.step(model, numpy_state(ss, omega, 0, settings.time_step), settings.time_step)
    return ch, cr, new, expected


def test_a_parking_brake_that_slips_backwards_dissipates_power():
    # at rest on a 25 deg climb with brakes of 5 N m: the parking brake cannot hold (gravity's torque at a wheel
    # is about 697 x 1.62 x sin 25 deg / 4 x 0.409 = 49 N m), the wheels turn backwards, and the brake dissipates
    # T_b |omega| > 0 (never a negative power)
    ch, _cr, _new, expected = _step_at(['terrain.segments=[{length = "100 m", slope = "25 deg"}]',
                                         'rover.brake.torque="5 N m"', 'controller.target_speed="0 m/s"'],
                                        v=-0.02, omega_rim=-0.02)
    assert np.all(ch[:, k.C_BRAKE] == 5.0) and np.all(ch[:, k.C_OMEGA] < 0.0)
    assert np.all(ch[:, k.C_P_BRAKE] > 0.0)
    assert ch[:, k.C_P_BRAKE] == pytest.approx(5.0 * np.abs(ch[:, k.C_OMEGA]), rel=1e-15)
    assert ch[:, k.C_P_BRAKE] == pytest.approx(expected["brake_power"][0], rel=1e-12)   # the numpy step's


def test_a_rover_slower_than_the_moving_speed_that_cannot_climb_does_not_propel():
    # creeping up a 20 deg climb at 9 mm/s (below moving_speed, 1 cm/s) with the motors on: the thrust cannot beat
    # gravity and the resistance, so no wheel propels (stall or spin), as the numpy step classifies it
    ch, cr, _new, expected = _step_at(['terrain.segments=[{length = "100 m", slope = "20 deg"}]'],
                                      v=0.009, omega_rim=0.009)
    assert 0.0 < cr[k.R_V] < 0.01
    assert set(ch[:, k.C_REGIME].astype(int).tolist()) <= {tm.sim.REGIMES.index("stall"),
                                                             tm.sim.REGIMES.index("spin")}
    assert np.array_equal(ch[:, k.C_REGIME].astype(int), expected["regime"][0])


def test_a_rover_held_at_rest_and_pushed_backwards_has_its_rear_axle_leading():
    # held by its brakes on a 12 deg climb: at rest, the direction is the one it is pushed, backwards (downhill),
    # so the rear axle is the leading one: only its wheels bulldoze, and the resistance is the one behind
    ch, cr, _new, expected = _step_at(['terrain.segments=[{length = "100 m", slope = "12 deg"}]',
                                       'controller.target_speed="0 m/s"'], v=0.0, omega_rim=0.0)
    assert cr[k.R_V] == 0.0
    assert np.all(ch[:2, k.C_BULLDOZING] > 0.0) and np.all(ch[2:, k.C_BULLDOZING] == 0.0)
    assert ch[:, k.C_BULLDOZING] == pytest.approx(expected["bulldozing"][0], rel=1e-12)
    assert ch[:, k.C_RESISTANCE] == pytest.approx(expected["resistance"][0], rel=1e-12)


@pytest.mark.parametrize("ratio", [-1.5, -0.8, -0.3, 0.2, 0.6, 0.9, 1.1, 1.6, 2.5])
def test_steps_from_skidding_and_spinning_wheels_follow_the_numpy_newton(ratio):
    # the rims at ratio x the ground speed: from a wheel turning backwards, skidding or spinning, the Newton
    # solve may jump across s = 0 and restart there; its iterations and result are the numpy step's
    ch, cr, new, expected = _step_at([*FLAT], v=1.5, omega_rim=1.5 * ratio)
    assert cr[k.R_ITERATIONS] == expected["iterations"][0]
    assert ch[:, k.C_OMEGA] == pytest.approx(new.angular_speed[0], rel=1e-12, abs=1e-12)
    assert cr[k.R_V] == pytest.approx(new.speed[0], rel=1e-12)


def test_the_integrator_holds_when_the_brakes_are_exactly_at_their_limit():
    # 3.5 m/s against a 3 m/s target, no integral: u = kp e = 300 x (3 - 3.5) = -150 N m, exactly the brakes'
    # 150 N m, so they are at their limit and the integral must not wind up (anti-windup): its rate is 0
    ch, cr, new, _expected = _step_at([*FLAT], v=3.5, omega_rim=3.5)
    assert np.all(ch[:, k.C_BRAKE] == 150.0)
    assert cr[k.R_INTEGRAL] == 0.0 == new.integral[0]


def test_the_stuck_test_counts_only_spinning_driven_wheels():
    # the loop's bookkeeping phase alone: a rover is "spinning" when every driven wheel is in regime spin; one
    # driven wheel rolling, slipping or stalled makes it not; undriven wheels do not count; with no driven wheel
    # there is nothing to spin (and the rover is never stuck)
    from terramech.kernel.loop import add_sums

    config, label = load_scenario("apollo15-traverse", ["rover.axles.1.driven=false"])
    packed = pack(*batch_model([config], label))
    wp = packed.wp
    spin, roll, slip, stall = (tm.sim.REGIMES.index(name) for name in ("spin", "roll", "slip", "stall"))
    for regimes, spinning in (((spin, spin, roll, roll), True), ((spin, roll, spin, spin), False),
                              ((slip, spin, spin, spin), False), ((stall, spin, spin, spin), False)):
        ch = np.zeros((4, k.N_CH))
        ch[:, k.C_REGIME] = regimes
        got = add_sums(0, 0.01, wp, np.zeros((1, 4)), np.zeros((1, 4, k.N_AW)), ch)
        assert (got[0], got[2]) == (spinning, True), regimes     # wheels 0, 1 (rear axle) driven, 2, 3 not
    undriven = wp.copy()
    undriven[:, :, k.W_STALL] = 0.0
    ch = np.zeros((4, k.N_CH))
    ch[:, k.C_REGIME] = spin
    assert add_sums(0, 0.01, undriven, np.zeros((1, 4)), np.zeros((1, 4, k.N_AW)), ch)[2] is False


def test_a_run_completes_at_the_first_step_that_reaches_the_end():
    # at 0.5 m/s a step moves 5 mm: the run ends at the first step whose position reaches the end of the path
    # (the front axle at the terrain's end: the length less the front axle's offset ahead of the centre of mass),
    # so the step before it is still short of the end
    overrides = ['terrain.segments=[{length = "6 m", slope = "0 deg"}]', 'controller.target_speed="0.5 m/s"',
                 "simulation.record_every=1"]
    out = run(overrides)
    config, label = load_scenario("apollo15-traverse", overrides)
    model, _settings = batch_model([config], label)
    end = model.terrain.length - model.axle_offset[0, -1]
    x = out["result"].timeseries["position"][:, 0]
    assert out["summary"]["termination"] == "completed"
    assert x[-2] < end <= x[-1] == out["summary"]["distance"]
