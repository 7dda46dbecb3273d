"""Gradeability: the balance by an independent path, agreement with the simulator, CLI, docs."""

from __future__ import annotations

import json
import math
import re
import runpy
import sys
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

import terramech as tm
from terramech.cli import main

ROOT = Path(__file__).resolve().parents[2]
WEAK_MOTOR = 'rover.drive.motor_torque="0.7 N m"'
HEAVY = 'rover.mass="1200 kg"'
GROUSERS = ["rover.wheel.grouser_count=20", 'rover.wheel.grouser_height="2 cm"']
SOURCEBOOK = 'terrain.soil.0.preset="lunar-sourcebook"'


def lrv_balance(theta, mass=697.0, motor_torque=1.9, wheel=None, soil="lunar-white-paper"):
    """Available thrust less resistance less m g sin(theta) of the LRV-class rover, by hand statics.

    Two axles at 0 m and 2.29 m, centre of mass 1.143 m from the rear axle and 0.55 m high,
    g = 1.62 m/s^2; the ground forces m g sin(theta) act 0.55 m below the centre of mass:
        N_front + N_rear = m g cos(theta)
        1.147 N_front - 1.143 N_rear = -0.55 m g sin(theta)
    so N_front = (1.143 m g cos(theta) - 0.55 m g sin(theta)) / 2.29.  Each axle has two
    wheels; the front one bulldozes; the drive gives T_stall = motor_torque x 80 at the wheel.
    """
    wheel = wheel or tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05,
                                       braked_rolling_coefficient=0.2)
    resistance = tm.WheelResistance(tm.WheelSoilContact(tm.SoilParameter.from_preset(soil), wheel))
    weight = mass * 1.62
    front = (1.143 * weight * math.cos(theta) - 0.55 * weight * math.sin(theta)) / 2.29
    rear = weight * math.cos(theta) - front
    motor = motor_torque * 80.0 / 0.409
    total = -weight * math.sin(theta)
    wheels = {}
    for name, axle_load, leading in (("rear", rear, False), ("front", front, True)):
        forces = resistance.evaluate(axle_load / 2, slip=1.0, bulldozing=leading, braked=False)
        thrust = min(forces.max_tractive_force, motor)
        total += 2 * (thrust - forces.total_resistance)
        wheels[name] = (axle_load / 2, forces.total_resistance, forces.max_tractive_force, thrust)
    return total, wheels


@pytest.mark.parametrize("overrides, hand", [
    ([], {}),
    ([HEAVY], {"mass": 1200.0}),
    ([WEAK_MOTOR], {"motor_torque": 0.7}),
    ([SOURCEBOOK], {"soil": "lunar-sourcebook"}),
], ids=["default", "heavy", "weak-motor", "sourcebook-soil"])
def test_max_slope_is_the_root_of_the_hand_balance(overrides, hand):
    g = tm.gradeability("apollo15-traverse", overrides)
    residual, wheels = lrv_balance(g.max_slope, **hand)
    # the bisection ends within 1e-13 rad of the root; the balance's slope is ~1e3 N/rad, so the
    # residual is ~1e-10 N, plus rounding of sums of ~1e3 N (~1e-12 N)
    assert abs(residual) < 1e-8
    # and the balance changes sign across it (1e-6 rad moves it by ~1e-3 N)
    assert lrv_balance(g.max_slope - 1e-6, **hand)[0] > 0.0 > lrv_balance(g.max_slope + 1e-6, **hand)[0]
    by_name = {w["name"]: w for w in g.wheels}
    for name, axle in (("axle2_left", "rear"), ("axle1_left", "front")):
        load, resistance, most, thrust = wheels[axle]
        assert_allclose(by_name[name]["normal_load"], load, rtol=1e-12)   # a few ulp of the two statics
        assert_allclose(by_name[name]["motion_resistance"], resistance, rtol=1e-12)
        assert_allclose(by_name[name]["max_tractive_force"], most, rtol=1e-12)
        assert_allclose(by_name[name]["available_thrust"], thrust, rtol=1e-12)
    assert g.max_slope_deg == math.degrees(g.max_slope)


def test_default_rover_is_traction_limited_and_a_weak_motor_binds():
    default = tm.gradeability()
    assert default.limited_by == "traction"
    assert all(w["limited_by"] == "traction" for w in default.wheels)
    assert default.traction_limit_slope == default.max_slope
    assert default.motor_limit_slope is None          # 4 x 1.9 x 80 / 0.409 N beats m g at any slope
    weak = tm.gradeability(overrides=[WEAK_MOTOR])
    assert weak.limited_by == "motor"
    # T_stall / r = 0.7 N m x 80 / 0.409 m = 136.919 N, below every wheel's H(1) at this slope
    assert all(w["limited_by"] == "motor" for w in weak.wheels)
    assert_allclose([w["available_thrust"] for w in weak.wheels], 0.7 * 80 / 0.409, rtol=1e-15)
    assert weak.max_slope == weak.motor_limit_slope < default.max_slope
    assert weak.traction_limit_slope == default.max_slope   # the soil's limit does not depend on the motor


def test_every_builtin_scenario_has_a_gradeability():
    from terramech.config import builtin_scenarios

    for name in builtin_scenarios():
        g = tm.gradeability(name)
        assert g.scenario == name and g.soil_zone == 0
        assert 0.0 < g.max_slope < math.radians(60.0)
        assert g.limited_by in ("traction", "motor")


def test_a_soil_the_rover_cannot_cross_gives_a_negative_max_slope():
    soft = tm.gradeability("soft-soil", soil_zone=1)
    # the soft patch: resistance beats thrust on level ground; the rover moves only downhill
    assert soft.max_slope < 0.0
    residual_level = soft.curves([0.0])
    assert residual_level["available"][0] < residual_level["required"][0]
    for bad in (2, -1, 0.5, "1"):
        with pytest.raises(tm.ParameterError, match="soil_zone"):
            tm.gradeability("soft-soil", soil_zone=bad)


# ----------------------------------------------------------------------------- the simulator agrees

SIM_CASES = [
    ("default", []),
    ("heavy", [HEAVY]),
    ("weak-motor", [WEAK_MOTOR]),
    ("grousers", GROUSERS),
    ("sourcebook-soil", [SOURCEBOOK]),
    ("three-axles", ['rover.axles=[{position="0 m"}, {position="1.145 m"}, {position="2.29 m"}]']),
    ("front-undriven", ["rover.axles.1.driven=false"]),   # a negative max slope: it needs a descent
]


def constant_slope(slope_deg):
    # 40 m from rest at a constant slope; 30 min covers it at 2 cm/s, slower than any climb that
    # 0.5 deg of margin allows here (the weak motor's is the slowest, ~3.5 cm/s)
    return [f'terrain.segments=[{{length="40 m", slope="{slope_deg!r} deg"}}]', 'simulation.time_limit="30 min"',
            "controller.stops=[]"]


def test_simulator_climbs_half_a_degree_below_and_not_half_a_degree_above():
    """`terramech run` from rest on 40 m of constant slope, 0.5 deg either side of the max slope."""
    runs, expected = [], []
    for label, overrides in SIM_CASES:
        g = tm.gradeability("apollo15-traverse", overrides)
        for offset in (-0.5, 0.5):
            runs.append(("apollo15-traverse", overrides + constant_slope(g.max_slope_deg + offset)))
            expected.append((label, g, offset))
    limited = {label: g.limited_by for label, g, _ in expected}
    assert limited["weak-motor"] == "motor"
    assert {v for k, v in limited.items() if k != "weak-motor"} == {"traction"}
    assert [g.max_slope < 0 for label, g, _ in expected[::2]] == [label == "front-undriven"
                                                                 for label, _ in SIM_CASES]
    for (label, g, offset), outcome in zip(expected, tm.run_batch(runs)):
        summary = outcome["summary"]
        # the run ends when the front axle reaches the end: 40 m cos(slope) less the front axle's
        # offset from the centre of mass (1.147 m in every case)
        end = 40.0 * math.cos(math.radians(g.max_slope_deg + offset)) - 1.147
        if offset < 0:
            assert summary["termination"] == "completed", (label, summary)
            assert summary["distance"] >= end - 1e-9
        else:
            # a motor too weak for the slope stops the rover at rest with its motors at their limit: stalled
            # (it ran to its time limit before that termination); the others spin in place: stuck
            assert summary["termination"] in (("stalled",) if label == "weak-motor" else ("stuck", "time_limit")), \
                (label, summary)
            assert summary["distance"] < end
            assert summary["distance"] < 1.0, (label, summary)   # it never really gets going


# ----------------------------------------------------------------------------- command line


def test_overrides_must_be_a_list():
    with pytest.raises(tm.ConfigError, match="list of KEY=VALUE"):
        tm.gradeability("apollo15-traverse", 'rover.mass="900 kg"')


def test_json_has_the_keys_and_agrees_with_the_python_api(capsys):
    assert main(["gradeability", "--json", "--set", WEAK_MOTOR]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    data = json.loads(out)
    for key in ("max_slope", "max_slope_deg", "limited_by"):
        assert key in data
    g = tm.gradeability("apollo15-traverse", [WEAK_MOTOR])
    assert data["max_slope"] == g.max_slope and data["max_slope_deg"] == g.max_slope_deg
    assert data["limited_by"] == "motor" == g["limited_by"]
    assert [w["name"] for w in data["wheels"]] == ["axle2_left", "axle2_right", "axle1_left", "axle1_right"]


def test_report_and_plot(tmp_path, capsys):
    path = tmp_path / "grade.png"
    assert main(["gradeability", "slope-climb", "--plot", str(path)]) == 0
    out, _ = capsys.readouterr()
    g = tm.gradeability("slope-climb")
    assert f"max slope         {g.max_slope_deg:.3f} deg" in out
    assert "limited by        traction" in out
    assert f"plot: {path}" in out
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "matplotlib.pyplot" not in sys.modules


@pytest.mark.parametrize("argv, needles", [
    (["--soil-zone", "3"], ["--soil-zone '3'", "1 soil zone"]),
    (["--soil-zone", "-1"], ["--soil-zone '-1'", "whole number"]),
    (["--soil-zone", "first"], ["--soil-zone 'first'"]),
    (["--set", "rover.mas=3"], ["[rover] unknown key 'mas'", "did you mean 'mass'"]),
    (["--set", 'rover.mass="-3 kg"'], ["rover", "mass"]),
    (["no-such-scenario"], ["no built-in scenario"]),
    (["--plot", "grade.unknown"], ["--plot", "cannot write a plot"]),
])
def test_bad_input_is_one_line(capsys, argv, needles):
    status = main(["gradeability", *argv])
    out, err = capsys.readouterr()
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("terramech gradeability: error: "), err
    for needle in needles:
        assert needle in err, err


# ----------------------------------------------------------------------------- example and docs


def test_gradeability_example_runs(capsys):
    runpy.run_path(str(ROOT / "examples" / "gradeability.py"), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["case", "max"]
    rows = {line[:26].strip(): line[26:].split() for line in lines[1:]}
    assert len(rows) == len(tm.config.builtin_scenarios()) + 4     # the built-ins and four variants
    g = tm.gradeability()
    assert rows["apollo15-traverse"][:2] == [f"{g.max_slope_deg:.2f}", "traction"]
    assert rows["weak motor (0.7 N m)"][1] == "motor"


GENERATED = re.compile(r"<!-- generated: (?P<name>[\w.-]+) -->\n(?P<body>.*?)<!-- end generated -->", re.S)


def test_gradeability_page_regions_equal_their_generators():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        from generators_rig import GENERATORS
    finally:
        sys.path.remove(str(ROOT / "docs"))
    text = (ROOT / "docs" / "cli-gradeability.md").read_text(encoding="utf-8")
    regions = {m["name"]: m["body"] for m in GENERATED.finditer(text)}
    assert set(regions) == {"gradeability-example", "gradeability-weak-motor", "gradeability-cases",
                            "gradeability-closer", "gradeability-wong-reece", "gradeability-models"}
    for name, body in regions.items():
        assert body == GENERATORS[name](), f"docs/cli-gradeability.md region {name!r} is stale; regenerate it"
    assert (ROOT / "docs" / "img" / "gradeability-weak-motor.png").is_file()
