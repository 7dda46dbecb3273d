"""The numpy loop (``simulate_reference``) against the compiled loop (``simulate``), on runs short enough to be fast.

Two independent transcriptions of the same run: the numpy step of terramech.sim.dynamics in
a Python loop, and the numba kernel.  Each run here ends in a different way (completed,
stuck, time limit), records every third step of a step count that three does not divide,
and a batch holds rovers that finish at different times, so that every branch of the loop's
bookkeeping (the active mask, the stuck timer, the summary's totals and the recorded rows)
is compared, value by value.  The long scenarios are compared in tests/integration/test_kernel.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import terramech as tm
from terramech.config import batch_model, load_scenario
from terramech.sim.simulation import RECORD_LIMIT, SimulationSettings, _check_recording_size, step_count

FAST = ['simulation.time_step="20 ms"']
SHORT_PATH = ['terrain.segments=[{length="6 m", slope="0 deg"}]']


def runs(name, overrides, variants=([],)):
    """Kernel and numpy results of a batch of ``name`` with one rover per entry of ``variants``."""
    configs = [load_scenario(name, [*FAST, *overrides, *variant])[0] for variant in variants]
    model, settings = batch_model(configs, name)
    return tm.sim.simulate(model, settings), tm.sim.simulate_reference(model, settings)


def same(fast, slow, where=""):
    """Equal summaries: strings and None exactly, numbers to 1e-9 (the kernel and numpy round differently
    in the last bits of each step; over a few hundred smooth steps that stays far below 1e-9)."""
    if isinstance(slow, dict):
        assert fast.keys() == slow.keys(), where
        for key in slow:
            same(fast[key], slow[key], f"{where}.{key}")
    elif isinstance(slow, list):
        assert len(fast) == len(slow), where
        for i, (a, b) in enumerate(zip(fast, slow)):
            same(a, b, f"{where}[{i}]")
    elif slow is None or isinstance(slow, str):
        assert fast == slow, where
    else:
        assert fast == pytest.approx(slow, rel=1e-9, abs=1e-9), where


def same_timeseries(fast, slow):
    assert fast.timeseries.keys() == slow.timeseries.keys()
    for name, values in slow.timeseries.items():
        assert fast.timeseries[name].shape == values.shape, name
        # 1e-9 as in same(); abs 1e-9 for channels that pass through zero (slip, torque at rest)
        np.testing.assert_allclose(fast.timeseries[name], values, rtol=1e-9, atol=1e-9, err_msg=name)


def test_a_completed_run_recorded_every_third_step():
    # 6 m of level path at 1.5 m/s from rest: completed after ~6 s; 7 s at 20 ms = 350 steps
    fast, slow = runs("apollo15-traverse", [*SHORT_PATH, 'simulation.time_limit="7 s"', "simulation.record_every=3"])
    assert slow.termination == ["completed"] and fast.termination == slow.termination
    same(fast.summary, slow.summary)
    same_timeseries(fast, slow)
    # rows at steps 0, 3, 6, ...: the last recorded step is the last multiple of 3 before the end
    steps = round(slow.summary[0]["duration"] / 0.02)
    assert len(slow.timeseries["time"]) == -(-steps // 3)
    assert slow.timeseries["time"][1, 0] == pytest.approx(4 * 0.02, rel=1e-12)   # step 3 ends at t = 4 dt
    assert slow.names == fast.names and slow.wheel_names == fast.wheel_names
    assert slow.units == fast.units and slow.terrain is fast.terrain


def test_a_stuck_run():
    # the soft patch from 0.5 m: the wheels spin at once and the rover is stuck after stuck_time
    fast, slow = runs("soft-soil", ['simulation.time_limit="8 s"', 'terrain.soil.1.start="0.5 m"',
                                    'simulation.stuck_time="0.5 s"'])
    assert slow.termination == ["stuck"] == fast.termination
    same(fast.summary, slow.summary)
    same_timeseries(fast, slow)
    assert slow.summary[0]["duration"] == pytest.approx(0.5, abs=0.03)     # within a step or so of stuck_time
    assert slow.summary[0]["stuck_position"] == pytest.approx(slow.summary[0]["distance"], rel=1e-12)


def test_a_run_to_the_time_limit_on_a_downhill_with_brakes():
    fast, slow = runs("downhill-brakes", ['simulation.time_limit="4 s"'])
    assert slow.termination == ["time_limit"] == fast.termination
    assert slow.summary[0]["duration"] == pytest.approx(4.0, rel=1e-12)
    same(fast.summary, slow.summary)
    same_timeseries(fast, slow)


def test_a_batch_whose_rovers_finish_at_different_times():
    # three rovers on one 6 m path: a light one, a heavy one and one with a weak motor that cannot
    # start (at rest with its motors at their limit: it ends stalled, stuck_time after it came to rest);
    # each rover's summary is its own, a finished rover is frozen
    variants = ([], ['rover.mass="1400 kg"'], ['rover.drive.motor_torque="0.15 N m"'])
    fast, slow = runs("apollo15-traverse", [*SHORT_PATH, 'simulation.time_limit="9 s"', "simulation.record_every=2"],
                      variants)
    assert slow.termination == fast.termination
    assert slow.termination[0] == "completed" and slow.termination[2] == "stalled"
    durations = [s["duration"] for s in slow.summary]
    assert len(set(durations)) == 3                                       # three different ends
    same(fast.summary, slow.summary)
    # the recorded rows of each rover up to its own end (rows at steps 0, 2, 4, ...); after it the two
    # loops record differently: the kernel repeats a finished rover's last row, the numpy loop keeps its
    # position and speed but records the time and the forces of the frozen state
    for i, duration in enumerate(durations):
        rows = -(-round(duration / 0.02) // 2)
        for name, values in slow.timeseries.items():
            np.testing.assert_allclose(fast.timeseries[name][:rows, i], values[:rows, i], rtol=1e-9, atol=1e-9,
                                       err_msg=f"{name} of rover {i}")
    # a finished rover is frozen: the light rover's position and speed stay where it completed, in both
    done = -(-round(durations[0] / 0.02) // 2)
    for result in (fast, slow):
        for name in ("position", "speed", "energy"):
            column = result.timeseries[name][:, 0]
            assert np.all(column[done - 1:] == column[done - 1]), name


def test_a_batch_without_recording_has_no_timeseries():
    configs = [load_scenario("apollo15-traverse", [*FAST, *SHORT_PATH, 'simulation.time_limit="1 s"'])[0]]
    model, settings = batch_model(configs, "x")
    settings = SimulationSettings(**{**settings.__dict__, "record": False})
    assert tm.sim.simulate_reference(model, settings).timeseries == {}
    assert tm.sim.simulate(model, settings).timeseries == {}


def test_the_numpy_loop_runs_the_white_papers_model_only():
    config, label = load_scenario("apollo15-traverse", [*FAST, 'model.wheel="wong-reece"'])
    model, settings = batch_model([config], label)
    with pytest.raises(NotImplementedError, match="white paper's wheel model only"):
        tm.sim.simulate_reference(model, settings)


def test_step_count_is_the_time_limit_over_the_step_rounded_up():
    # 1 s / 0.3 s = 3.33: 4 steps; 0.9 s / 0.3 s is 3 steps however 0.9 / 0.3 rounds (2.9999999999999996)
    assert step_count(SimulationSettings(time_step=0.3, time_limit=1.0)) == 4
    assert step_count(SimulationSettings(time_step=0.3, time_limit=0.9)) == 3


def test_a_recording_over_the_memory_limit_is_refused_before_the_run():
    # 7 rover channels + 4 wheels x 9 wheel channels = 43 doubles a rover a row: 344 bytes
    per_row = (7 + 4 * 9) * 8
    rows = RECORD_LIMIT // per_row                       # fits exactly (one rover)
    _check_recording_size(rows, 1, 4)
    with pytest.raises(tm.ParameterError) as caught:
        _check_recording_size(rows + 1, 1, 4)
    size = (rows + 1) * per_row / 2**30
    assert str(caught.value) == (
        f"SimulationSettings.record: recording {rows + 1} rows of 1 rovers would take about {size:.1f} GiB "
        "(at most 4 GiB); set record=False for a batch, or record_every to a larger step count")
    assert caught.value.field == "record"
    assert math.isclose(RECORD_LIMIT, 4 * 2**30)
