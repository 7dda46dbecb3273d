"""The Wong-Reece model in the compiled kernel: its scalar transcription, and rovers that run on it.

The kernel's ``wr_wheel`` is a scalar transcription of ``WongReeceResistance``;
the simulator freezes the stress field within a step (decision D20).  Checked here:
the transcription against the vectorised model on random inputs; the frozen field's
shear and its slip derivatives; and whole runs against independent quasi-static
balances computed with the vectorised model.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import terramech as tm
from terramech import kernel as kw
from terramech import wong_reece
from terramech.kernel import wong_reece as kernel_wr
from terramech.sim import torques
from terramech.wong_reece import WongReeceResistance

FLAT = ['terrain.segments=[{length = "150 m", slope = "0 deg"}]']


def random_case(rng):
    soil = tm.SoilParameter(k_c=rng.uniform(0, 5e3), k_phi=rng.uniform(5e4, 1.5e6), n=rng.uniform(0.5, 1.5),
                            cohesion=rng.uniform(0, 3e3), friction_angle=rng.uniform(0.35, 0.8),
                            unit_weight=rng.uniform(1e3, 3e4), shear_modulus=rng.uniform(0.005, 0.05))
    grousers = rng.random() < 0.5
    wheel = tm.WheelParameter(diameter=rng.uniform(0.2, 1.5), width=rng.uniform(0.05, 0.5),
                              grouser_count=int(rng.integers(4, 40)) if grousers else 0,
                              grouser_height=rng.uniform(0.001, 0.05) if grousers else 0.0)
    a0 = rng.uniform(0.2, 0.6)
    options = dict(a0=a0, a1=rng.uniform(-1, 1) * min(a0, 1 - a0),
                   rear_angle=-rng.uniform(0, 0.3) * (rng.random() < 0.5),
                   sinkage_exponent_slope=rng.uniform(0, 0.5) * (rng.random() < 0.5), lyasko=bool(rng.random() < 0.5),
                   grouser_factor=rng.uniform(0, 1))
    return soil, wheel, options


def kernel_wheel(soil, wheel, o, load, slip, guess=0.0):
    field = np.zeros((kw.N_WRF, kw.MAX_NODES))
    out = kw.wr_wheel(load, slip, wheel.diameter, wheel.width, wheel.grouser_height, soil.k_c, soil.k_phi, soil.n,
                   soil.cohesion, soil.friction_angle, soil.shear_modulus, o["a0"], o["a1"], o["rear_angle"],
                   o["sinkage_exponent_slope"], o["lyasko"], o["grouser_factor"], guess, field)
    return out, field


def test_the_kernels_literal_constants_are_the_librarys():
    # the kernel keeps its constants as literals (numba's cache would not see a change imported from elsewhere)
    assert kernel_wr.WR_NQ == wong_reece.QUADRATURE_NODES
    for name in ("ENTRY_MAX", "LOG_ENTRY_MAX", "LOAD_TOLERANCE", "SECANT_STEPS", "ROOT_TOLERANCE", "ROOT_ITERATIONS",
                 "SPLIT_NEWTON", "SKID_FLOOR"):
        assert getattr(kernel_wr, f"_WR_{name}") == getattr(wong_reece, f"_{name}"), name
    u, du = wong_reece._nodes(wong_reece.QUADRATURE_NODES)
    assert np.array_equal(kernel_wr._WR_U, u) and np.array_equal(kernel_wr._WR_DU, du)
    assert kw.REGIME_TOLERANCE == torques.REGIME_TOLERANCE


def test_scalar_transcription_equals_the_vectorised_model():
    rng = np.random.default_rng(8)
    worst = 0.0
    for _ in range(300):
        soil, wheel, o = random_case(rng)
        wr = WongReeceResistance(tm.WheelSoilContact(soil, wheel), **o)
        loads = rng.uniform(-20, 3000, 10)
        slips = rng.uniform(-1, 1, 10)
        slips[:2] = (-1.0, 1.0)
        f = wr.evaluate(loads, slip=slips)
        for i in range(10):
            (t1, z, ft, rs, tq, embedded, _count), _ = kernel_wheel(soil, wheel, o, loads[i], slips[i])
            scale = max(loads[i], 1.0)
            for got, want, size in ((t1, f.entry_angle[i], 1.0), (z, f.sinkage[i], wheel.diameter),
                                    (ft, f.tractive_force[i], scale), (rs, f.total_resistance[i], scale),
                                    (tq, f.driving_torque[i], scale * wheel.diameter)):
                error = abs(got - want) / max(abs(want), 1e-3 * size)
                worst = max(worst, error)
            assert embedded == f.embedded[i]
    # 1e-11: the same expressions in the same order; summation order (einsum against a loop) and libm against
    # numpy's SIMD transcendentals differ by ulps, and the root solve stops anywhere within 1e-13 of the load
    assert worst < 1e-11


def test_a_warm_start_finds_the_same_entry_angle():
    soil, wheel = tm.SoilParameter.from_preset("lunar-white-paper"), tm.WheelParameter(diameter=0.818, width=0.23)
    o = dict(a0=0.43, a1=0.32, rear_angle=0.0, sinkage_exponent_slope=0.0, lyasko=False, grouser_factor=1.0)
    cold = kernel_wheel(soil, wheel, o, 285.0, 0.2)[0][0]
    for guess in (0.9 * cold, 1.1 * cold, 0.2, 1.2):
        warm = kernel_wheel(soil, wheel, o, 285.0, 0.2, guess)[0][0]
        # both stop within |W / load - 1| <= 1e-13, and dW/dtheta_1 / W ~ 3 / theta_1
        assert warm == pytest.approx(cold, rel=1e-12)


def test_frozen_field_shear_and_its_slip_derivatives():
    soil, wheel = tm.SoilParameter.from_preset("lunar-white-paper"), tm.WheelParameter(diameter=0.818, width=0.23)
    o = dict(a0=0.43, a1=0.32, rear_angle=0.0, sinkage_exponent_slope=0.0, lyasko=False, grouser_factor=1.0)
    wr = WongReeceResistance(tm.WheelSoilContact(soil, wheel))
    r = 0.409
    for s0 in (-0.6, -0.05, 0.0, 0.15, 0.8):
        (t1, _z, _ft, _rs, _tq, _e, count), field = kernel_wheel(soil, wheel, o, 285.0, s0)
        ft, dft, tq, dtq = kw.wr_shear(field, count, t1, s0, r, r, soil.shear_modulus, 0.23)
        f = wr.evaluate(285.0, slip=s0)
        # at its own slip the frozen field is the solved state: the vectorised forces, to the transcription's 1e-11
        assert ft == pytest.approx(f.tractive_force, rel=1e-11)
        assert tq == pytest.approx(f.driving_torque, rel=1e-11)
        for s in (s0 - 0.01, s0 + 0.01):
            if not -1.0 <= s <= 1.0 or s * s0 < 0.0:
                continue
            h = 1e-6
            up = kw.wr_shear(field, count, t1, s + h, r, r, soil.shear_modulus, 0.23)
            down = kw.wr_shear(field, count, t1, s - h, r, r, soil.shear_modulus, 0.23)
            at = kw.wr_shear(field, count, t1, s, r, r, soil.shear_modulus, 0.23)
            # central difference: O(h^2) = 1e-12 truncation, 1e-16 / h = 1e-10 rounding relative to the force
            assert at[1] == pytest.approx((up[0] - down[0]) / (2 * h), rel=1e-6, abs=1e-6)
            assert at[3] == pytest.approx((up[2] - down[2]) / (2 * h), rel=1e-6, abs=1e-6)


def run_wong_reece(overrides=()):
    return tm.run_scenario("apollo15-traverse", ['model.wheel="wong-reece"', *FLAT, *overrides], plots=False)


def test_a_steady_level_cruise_is_the_quasi_static_balance():
    # A 697 kg rover at 1.62 m/s^2 on level ground at a steady speed: the wheels carry 697 x 1.62 = 1129.14 N in
    # all, the ground forces sum to zero, and each drive turns its wheel against the soil's torque.  Independently
    # of the kernel: at the kernel's final loads and slips, the vectorised model's pulls must balance the wheels'
    # rolling friction (eq. 15, c_f = 0.05), and its soil torques must equal the motor torques.
    run = run_wong_reece(['controller.target_speed="1.5 m/s"'])
    summary, series = run["summary"], run["result"].timeseries
    assert summary["termination"] == "completed"
    loads, slips = series["normal_load"][-1, 0, :], series["slip"][-1, 0, :]
    assert loads.sum() == pytest.approx(697.0 * 1.62, rel=1e-12)
    wr = WongReeceResistance(tm.WheelSoilContact(tm.SoilParameter.from_preset("lunar-white-paper"),
                                                 tm.WheelParameter(diameter=0.818, width=0.23)))
    f = wr.evaluate(loads, slip=slips)
    # the PI controller holds the speed to ~1e-6 m/s: the residual acceleration force is below 1e-2 N
    assert np.sum(f.drawbar_pull - 0.05 * loads) == pytest.approx(0.0, abs=1e-2)
    # the wheels' inertia 0.6 kg m^2 at a steady rate: torque balance to the Newton tolerance
    assert f.driving_torque == pytest.approx(series["motor_torque"][-1, 0, :], rel=1e-6)
    assert series["sinkage"][-1, 0, :] == pytest.approx(f.sinkage, rel=1e-9)


def test_the_time_step_is_converged():
    runs = {dt: run_wong_reece([f'simulation.time_step="{dt} ms"'])["summary"] for dt in (10, 5)}
    for key in ("duration", "energy_per_distance", "mean_slip", "max_sinkage"):
        # the frozen field lags the slip by one step; halving the step moves these by less than 0.5 %
        assert runs[10][key] == pytest.approx(runs[5][key], rel=5e-3), key


def test_both_models_in_one_batch_give_each_its_own_result():
    runs = [("apollo15-traverse", [*FLAT, f'model.wheel="{m}"']) for m in ("white-paper", "wong-reece")]
    together = tm.run_batch(runs)
    for (scenario, overrides), batch in zip(runs, together):
        alone = tm.run_scenario(scenario, overrides, plots=False)["summary"]
        for key, value in alone.items():
            if isinstance(value, float) and math.isfinite(value):
                assert batch["summary"][key] == value, key


@pytest.mark.parametrize("scenario", ["soft-soil", "downhill-brakes", "slope-climb"])
def test_every_builtin_scenario_runs_on_wong_reece(scenario):
    run = tm.run_scenario(scenario, ['model.wheel="wong-reece"'], plots=False)
    for key, value in run["summary"].items():
        if isinstance(value, float):
            assert math.isfinite(value) or key == "stuck_position", key


def test_bulldozing_off_in_the_kernel_equals_the_reference():
    from terramech.config import batch_model, load_scenario
    from terramech.sim.simulation import simulate, simulate_reference

    config, label = load_scenario("apollo15-traverse", [*FLAT, "model.bulldozing=false",
                                                         'simulation.time_limit="20 s"'])
    model, settings = batch_model([config], label)
    fast = simulate(model, settings).summary[0]
    slow = simulate_reference(model, settings).summary[0]
    # 1e-9: the kernel and the numpy loop agree to 1e-12 a step (test_kernel); 2000 steps accumulate it
    assert fast["distance"] == pytest.approx(slow["distance"], rel=1e-9)
    assert fast["energy_balance"]["bulldozing"] == 0.0
    on = tm.run_scenario("apollo15-traverse", [*FLAT, 'simulation.time_limit="20 s"'], plots=False)["summary"]
    assert on["energy_balance"]["bulldozing"] > 0.0 and fast["distance"] > on["distance"]


def test_a_resolved_config_switches_model_with_one_override(tmp_path):
    # a resolved config.toml lists every option of its model; switching the model drops them
    from terramech.config import load_scenario, resolved_toml

    paper, _ = load_scenario("apollo15-traverse")
    path = tmp_path / "config.toml"
    path.write_text(resolved_toml(paper), encoding="utf-8")
    assert "bulldozing = true" in path.read_text(encoding="utf-8")
    wong, _ = load_scenario(str(path), ['model.wheel="wong-reece"', "model.a0=0.4"])
    assert wong.model.wheel_model().is_wong_reece and wong.model.wheel_model().a0 == 0.4
    path.write_text(resolved_toml(wong), encoding="utf-8")
    back, _ = load_scenario(str(path), ['model.wheel="white-paper"'])
    assert back.model.wheel_model() == tm.WheelModel()


def test_recorded_sinkage_is_the_models_at_the_load_and_the_slip_the_step_started_with():
    # decision D22: a step solves the entry angle at its load and at the slip the wheel starts it with (the
    # previous step's); with every step recorded, row i's sinkage is the vectorised model's at row i's load and
    # row i-1's slip.  With every option on, grousers included, along a standing start and a climb.
    options = ['model.wheel="wong-reece"', "model.a0=0.4", "model.a1=0.2", 'model.rear_angle="-3 deg"',
               "model.sinkage_exponent_slope=0.3", "model.lyasko=true", "model.grouser_factor=0.5",
               "rover.wheel.grouser_count=24", 'rover.wheel.grouser_height="1.5 cm"',
               'terrain.segments=[{length = "10 m", slope = "0 deg"}, {length = "40 m", slope = "10 deg"}]',
               'simulation.time_limit="12 s"', "simulation.record_every=1"]
    run = tm.run_scenario("apollo15-traverse", options, plots=False)
    series = run["result"].timeseries
    load, slip, sinkage = (series[k][:, 0, 0] for k in ("normal_load", "slip", "sinkage"))
    wheel = tm.WheelParameter(diameter=0.818, width=0.23, grouser_count=24, grouser_height=0.015)
    wr = WongReeceResistance(tm.WheelSoilContact(tm.SoilParameter.from_preset("lunar-white-paper"), wheel),
                             a0=0.4, a1=0.2, rear_angle=math.radians(-3.0), sinkage_exponent_slope=0.3, lyasko=True,
                             grouser_factor=0.5)
    expected = wr.evaluate(load[1:], slip=slip[:-1]).sinkage
    assert np.ptp(slip) > 0.1 and np.ptp(load) > 10.0          # the run went through different states
    # the transcription's 1e-11, and the warm start's stop within 1e-13 of the load
    assert sinkage[1:] == pytest.approx(expected, rel=1e-10)


def test_a_wheel_moving_backwards_is_the_mirror_of_one_moving_forwards():
    # A coasting rover (no drive, no brake) on level ground, symmetric about its centre of mass (axles at 0 and
    # 2.29 m, centre of mass at 1.145 m and on the ground): the step from (V, omega) and the one from
    # (-V, -omega) must be mirror images, forces and speeds negated and sinkage alike.
    from terramech.config import batch_model, load_scenario
    from terramech.sim.batch import initial_state, pack

    config, label = load_scenario("apollo15-traverse", [
        'model.wheel="wong-reece"', *FLAT, 'rover.drive.motor_torque="0 N m"', 'rover.brake.torque="0 N m"',
        'rover.com_height="0 m"', 'rover.com_position="1.145 m"', 'controller.target_speed="0 m/s"'])
    model, settings = batch_model([config], label)
    packed = pack(model, settings)
    ss, omega, _aw = initial_state(packed)
    ss[0, kw.X] = 50.0
    results = []
    for sign in (1.0, -1.0):
        state, rates = ss.copy(), omega.copy()
        state[0, kw.V] = sign * 2.0
        rates[0, :] = sign * 2.0 / 0.409 * 1.05          # the rims 5 % faster than the ground: slip 0.048
        results.append(kw.step_once(0, *packed.arrays(), state, rates))
    (ch_f, cr_f), (ch_b, cr_b) = results
    assert cr_f[kw.R_V] == pytest.approx(-cr_b[kw.R_V], rel=1e-14)
    for channel in (kw.C_THRUST, kw.C_SOIL_TORQUE, kw.C_OMEGA, kw.C_SLIP):
        assert ch_f[:, channel] == pytest.approx(-ch_b[:, channel], rel=1e-14)
    assert ch_f[:, kw.C_SINKAGE] == pytest.approx(ch_b[:, kw.C_SINKAGE], rel=1e-14)
    assert ch_f[0, kw.C_THRUST] > 0.0          # the forward one is driven by its rim: a forward shear
