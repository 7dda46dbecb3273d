"""The results files of a run, from a hand-made result: CSV text, summary.json, and reading them back.

A BatchResult written by hand (two recorded steps of a two-wheeled rover, values chosen
so that every formatting rule shows) stands in for a run, so each expected line is
written out here.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import terramech
from terramech.config import load_scenario, resolved_toml
from terramech.sim import BatchResult, results
from terramech.sim.batch import summary_dict
from terramech.sim.simulation import ROVER_CHANNELS, WHEEL_CHANNELS

ROVER_NAMES = ("time", "position", "elevation", "speed", "target_speed", "slope", "energy")
WHEEL_NAMES = ("normal_load", "sinkage", "slip", "tractive_force", "resistance", "motor_torque", "brake_torque",
               "angular_speed", "regime")


def hand_result(rovers=1, rows=2):
    """Rover channels: time 0.02 and 0.04 s, the rest 1.5e-07 (an exponent in %.10g) and 1/3 (10 digits).

    Wheel channels of rover b, wheel w: 100 b + 10 w + step; regimes roll and spin.
    """
    ts = {}
    for name in ROVER_NAMES:
        ts[name] = np.tile(np.array([[1.5e-07], [1.0 / 3.0]])[:rows], (1, rovers))
    ts["time"] = np.tile(np.array([[0.02], [0.04]])[:rows], (1, rovers))
    for name in WHEEL_NAMES:
        ts[name] = np.array([[[100.0 * b + 10.0 * w + k for w in range(2)] for b in range(rovers)]
                             for k in range(rows)])
    ts["regime"] = np.array([[[0, 3]] * rovers, [[3, 0]] * rovers][:rows], dtype=np.int8)
    return BatchResult(names=["a"] * rovers, wheel_names=["axle1_1", "axle2_1"], termination=["completed"] * rovers,
                       summary=[SUMMARY] * rovers, timeseries=ts, units={**ROVER_CHANNELS, **WHEEL_CHANNELS})


# the resolved config of the default scenario (load_result checks it parses as a scenario)
CONFIG = resolved_toml(load_scenario("apollo15-traverse")[0])
# a complete summary (load_result checks every key), built as the simulator builds one: 1 m in 0.04 s
SUMMARY = summary_dict(termination="completed", distance=1.0, duration=0.04, battery=100.0, motor=75.0,
                       losses={"slip": 10.0, "compaction": 20.0, "bulldozing": 30.0, "rolling": 10.0, "brake": 0.0},
                       max_sinkage=0.01, slip_sum=0.4, wheel_steps=4.0, regime_steps=[2.0, 0.0, 0.0, 2.0],
                       overloaded=0, stuck_position=None, final_speed=1.0, kinetic=5.0, potential=0.0,
                       motor_limited=0.0, driven_steps=4.0, capped=0, iterations=6.0, steps=2.0)


def test_csv_text_of_a_hand_made_result():
    text = results.timeseries_csv(hand_result())                  # the first rover unless told
    lines = text.split("\n")
    assert "\r" not in text and lines[-1] == ""                   # one "\n" per row, none else
    header = lines[0].split(",")
    assert header[:7] == ["time [s]", "position [m]", "elevation [m]", "speed [m/s]", "target_speed [m/s]",
                          "slope [rad]", "energy [J]"]
    assert header[7:10] == ["axle1_1.normal_load [N]", "axle1_1.sinkage [m]", "axle1_1.slip [-]"]
    assert header[-1] == "axle2_1.regime [-]" and len(header) == 7 + 2 * 9
    # %.10g: 1.5e-07 keeps its lower-case exponent, 1/3 gives ten significant digits
    assert lines[1].split(",")[:3] == ["0.02", "1.5e-07", "1.5e-07"]
    assert lines[2].split(",")[:3] == ["0.04", "0.3333333333", "0.3333333333"]
    row = lines[1].split(",")
    assert row[7] == "0" and row[7 + 9] == "10"                   # wheel 0 and 1 of rover 0, first step
    assert row[7 + 8] == "roll" and row[-1] == "spin"             # regimes by name


def test_csv_of_the_second_rover_of_a_batch():
    text = results.timeseries_csv(hand_result(rovers=2), index=1)
    assert text.split("\n")[2].split(",")[7] == "101"             # 100 b + 10 w + k, b = 1, w = 0, k = 1


def test_csv_of_an_unrecorded_run_is_empty():
    result = hand_result()
    result.timeseries = {}
    assert results.timeseries_csv(result) == ""


def test_write_run_makes_the_parents_and_writes_the_summary(tmp_path):
    out = tmp_path / "deep" / "er" / "run"
    written, notes = results.write_run(out, {"distance": 1.0}, hand_result(), "x = 1\n")
    assert written == out and notes == []
    document = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert document["distance"] == 1.0 and document["scenario"] == ""       # no scenario name given
    assert document["wheels"] == ["axle1_1", "axle2_1"]
    assert document["terramech_version"] == terramech.__version__
    assert document["references"] == results.REFERENCES
    assert (out / "config.toml").read_text(encoding="utf-8") == "x = 1\n"
    assert sorted(p.name for p in out.iterdir()) == ["config.toml", "summary.json", "timeseries.csv"]
    # an ordinary directory, as the umask makes it (mkdtemp's would be private, 0o700)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o7777 == 0o777 & ~umask


def test_write_run_draws_the_plots_it_is_given(tmp_path):
    pytest.importorskip("matplotlib")
    from terramech.run import _figures, run_scenario

    outcome = run_scenario("apollo15-traverse", ['simulation.time_limit="0.4 s"', 'simulation.time_step="20 ms"'])
    out = tmp_path / "run"
    results.write_run(out, outcome["summary"], outcome["result"], resolved_toml(outcome["config"]),
                      figures=_figures(outcome["result"]), scenario_name="demo")
    assert (out / "dashboard.png").stat().st_size > 0 and (out / "profile.png").stat().st_size > 0
    assert json.loads((out / "summary.json").read_text(encoding="utf-8"))["scenario"] == "demo"


def test_load_result_reads_back_what_was_written(tmp_path):
    out = tmp_path / "run"
    results.write_run(out, SUMMARY, hand_result(), CONFIG)
    loaded = terramech.load_result(out)
    assert loaded.config["scenario"]["name"] == "apollo15-traverse" and loaded.summary["distance"] == 1.0
    assert loaded.units["speed"] == "m/s" and loaded.units["axle2_1.normal_load"] == "N"
    assert loaded.units["axle1_1.slip"] == "-"
    np.testing.assert_array_equal(loaded["time"], [0.02, 0.04])
    np.testing.assert_array_equal(loaded["axle2_1.normal_load"], [10.0, 11.0])
    assert loaded["axle1_1.regime"].tolist() == ["roll", "spin"]


@pytest.mark.parametrize("csv", ["header only", "empty", "missing"])
def test_load_result_refuses_a_result_without_its_rows(tmp_path, csv):
    # a run records at least its first step: a timeseries without rows is a damaged result
    out = tmp_path / "run"
    results.write_run(out, SUMMARY, hand_result(), CONFIG)
    header = (out / "timeseries.csv").read_text(encoding="utf-8").split("\n")[0]
    if csv == "header only":
        (out / "timeseries.csv").write_text(header + "\n", encoding="utf-8")
    elif csv == "empty":
        (out / "timeseries.csv").write_text("", encoding="utf-8")
    else:
        (out / "timeseries.csv").unlink()
    with pytest.raises(terramech.TerramechError, match="timeseries.csv"):
        terramech.load_result(out)


def test_write_run_hands_the_figures_the_directory_before_its_summary(tmp_path):
    # the results writer draws nothing: it calls figures(directory) with config.toml and the
    # timeseries written and summary.json not yet, and passes its notes on
    seen = {}

    def figures(directory):
        seen["files"] = sorted(p.name for p in directory.iterdir())
        seen["directory"] = directory
        (directory / "figure.png").write_bytes(b"drawn")
        return ["a note"]

    out, notes = results.write_run(tmp_path / "run", {"distance": 1.0}, hand_result(), "x = 1\n", figures=figures)
    assert seen["files"] == ["config.toml", "timeseries.csv"]
    assert seen["directory"].name.startswith(".run.partial-")
    assert notes == ["a note"] and (out / "figure.png").read_bytes() == b"drawn"
    assert sorted(p.name for p in out.iterdir()) == ["config.toml", "figure.png", "summary.json", "timeseries.csv"]


def test_write_run_without_figures_writes_only_the_data(tmp_path):
    out, notes = results.write_run(tmp_path / "run", {"distance": 1.0}, hand_result(), "")
    assert notes == [] and sorted(p.name for p in out.iterdir()) == ["config.toml", "summary.json", "timeseries.csv"]


def test_the_run_figures_are_both_plots_of_the_chosen_rover_with_the_terrain(tmp_path, monkeypatch):
    from terramech.run import _figures

    calls = []
    monkeypatch.setattr("terramech.plotting.rover.plot_dashboard",
                        lambda result, index, path: calls.append(("dashboard", index, path.name)))
    monkeypatch.setattr("terramech.plotting.rover.plot_profile",
                        lambda result, index, path, terrain: calls.append(("profile", index, path.name, terrain)))
    result = hand_result(rovers=2)
    result.terrain = "the terrain"
    results.write_run(tmp_path / "run", {"distance": 1.0}, result, "", index=1, figures=_figures(result, 1))
    assert calls == [("dashboard", 1, "dashboard.png"), ("profile", 1, "profile.png", "the terrain")]


def test_the_run_figures_without_matplotlib_say_how_to_get_the_plots(tmp_path, monkeypatch):
    from terramech.run import _figures

    monkeypatch.setitem(sys.modules, "terramech.plotting.rover", None)     # import fails as without matplotlib
    out, notes = results.write_run(tmp_path / "run", {"distance": 1.0}, hand_result(), "",
                                   figures=_figures(hand_result()))
    assert notes == ['plots skipped: matplotlib is not installed (pip install "terramech[plot]")']
    assert (out / "summary.json").is_file() and not (out / "dashboard.png").exists()


def test_summary_json_is_indented_and_refuses_nan(tmp_path):
    out = tmp_path / "run"
    results.write_run(out, {"distance": 1.0}, hand_result(), "")
    assert (out / "summary.json").read_text(encoding="utf-8").startswith('{\n  "distance": 1.0,\n  "scenario": ""')
    # NaN is not JSON: refused, and nothing is left behind
    with pytest.raises(ValueError):
        results.write_run(tmp_path / "nan", {"distance": float("nan")}, hand_result(), "")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_replacing_a_result_parks_the_old_one_beside_it(tmp_path, monkeypatch):
    out = tmp_path / "run"
    results.write_run(out, {"distance": 1.0}, hand_result(), "")
    moves = []
    real_replace = os.replace
    monkeypatch.setattr(os, "replace", lambda src, dst: (moves.append((Path(src), Path(dst))), real_replace(src, dst)))
    results.write_run(out, {"distance": 2.0}, hand_result(), "")
    # first the old result to a hidden placeholder in the same directory (a rename, not a copy), then the new in
    (old_src, old_dst), (new_src, new_dst) = moves
    assert old_src == out and old_dst.parent == tmp_path and old_dst.name.startswith(".run.old-")
    assert new_src.parent == tmp_path and new_src.name.startswith(".run.partial-") and new_dst == out
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert json.loads((out / "summary.json").read_text(encoding="utf-8"))["distance"] == 2.0


@pytest.mark.parametrize("names, listed", [
    (["a.txt"], "a.txt"),
    (["a.txt", "b.txt", "c.txt"], "a.txt, b.txt, c.txt"),
    (["a.txt", "b.txt", "c.txt", "d.txt"], "a.txt, b.txt, c.txt, ..."),      # the first three, sorted
])
def test_an_existing_directory_that_is_not_a_result_is_refused_naming_what_it_holds(tmp_path, names, listed):
    out = tmp_path / "project"
    out.mkdir()
    for name in reversed(names):
        (out / name).write_text("keep", encoding="utf-8")
    (out / "summary.json").write_text("{}", encoding="utf-8")                # result files do not count
    with pytest.raises(terramech.TerramechError) as error:
        results.check_replaceable(out)
    assert str(error.value) == (f"{out} exists and is not a terramech result (it holds {listed}); "
                                "choose another results directory")
    assert sorted(p.name for p in out.iterdir()) == sorted([*names, "summary.json"])   # untouched
