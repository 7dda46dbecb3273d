"""The single-wheel test rig: hand calculations, agreement with `terramech wheel`, output, errors, docs."""

from __future__ import annotations

import csv
import json
import math
import re
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import terramech as tm
from terramech.cli import main

ROOT = Path(__file__).resolve().parents[2]
LRV = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)

# Hand calculation for the LRV wheel on lunar-white-paper at W = 283.5 N, without bulldozing
# (n = 1, k_c + b k_phi = 1400 + 0.23 * 820000 = 190000 N/m^2, phi = 33 deg, c = 170 Pa, K = 0.018 m):
#   z   = (3 * 283.5 / (2 * 190000 * sqrt(0.818)))**(2/3)            = 0.0182954339 m     eq. 8
#   R_c = 190000 * z**2 / 2                                           = 31.7986755 N       eq. 7
#   R_r = 0.05 * 283.5                                                = 14.175 N           eq. 15
#   R   = R_c + R_r                                                   = 45.9736755 N
#   l   = 0.409 * acos(1 - 2 z / 0.818) = 0.122794909 m; A = 0.23 l  = 0.0282428290 m^2   eqs. 18, 24
#   H_ideal = A c + W tan(phi) = 4.80128 + 184.10705                  = 188.908334 N       eq. 25
#   at s = 0.5: x = 0.5 l / K = 3.41096968, bracket 1 - (1 - e^-x)/x  = 0.716505594
#   H = 135.353878 N, DP = H - R = 89.3802023 N, eta = DP / H (1 - s) = 0.330172300
HAND = {"sinkage": 0.0182954339, "R": 45.9736755, "H_half": 135.353878, "DP_half": 89.3802023,
        "eta_half": 0.330172300}
HAND_RTOL = 1e-8   # the hand values above are written to 9 significant figures


def no_bulldozing_at(slips, load=283.5):
    return tm.rig(LRV, "lunar-white-paper", load, slip=slips, bulldozing=False)


# ----------------------------------------------------------------------------- hand calculations


def test_towed_wheel_pulls_minus_its_resistance_exactly():
    result = no_bulldozing_at([-0.5, 0.0, 0.5])
    # at s = 0 the thrust is exactly 0 (the bracket's 0/0 limit), so DP = -R bit for bit
    assert result.tractive_force[0, 1] == 0.0
    assert result.drawbar_pull[0, 1] == -result.motion_resistance[0, 1]
    assert result.driving_torque[0, 1] == 0.0
    assert_allclose(result.motion_resistance[0, 1], HAND["R"], rtol=HAND_RTOL)
    assert_allclose(result.drawbar_pull_coefficient[0, 1], -HAND["R"] / 283.5, rtol=HAND_RTOL)
    assert_allclose(result.sinkage[0], HAND["sinkage"], rtol=HAND_RTOL)   # sinkage does not depend on slip


def test_drawbar_pull_torque_and_efficiency_at_half_slip_by_hand():
    result = no_bulldozing_at([-0.5, 0.0, 0.5])
    assert_allclose(result.tractive_force[0, 2], HAND["H_half"], rtol=HAND_RTOL)
    assert_allclose(result.drawbar_pull[0, 2], HAND["DP_half"], rtol=HAND_RTOL)
    assert_allclose(result.drawbar_pull_coefficient[0, 2], HAND["DP_half"] / 283.5, rtol=HAND_RTOL)
    assert_allclose(result.driving_torque[0, 2], 0.409 * HAND["H_half"], rtol=HAND_RTOL)   # T = r H
    assert_allclose(result.tractive_efficiency[0, 2], HAND["eta_half"], rtol=HAND_RTOL)
    # braking: the thrust is odd in slip, the resistance is not; a braked wheel has no tractive efficiency
    assert result.tractive_force[0, 0] == -result.tractive_force[0, 2]
    assert_allclose(result.drawbar_pull[0, 0], -HAND["H_half"] - HAND["R"], rtol=HAND_RTOL)
    assert result.tractive_efficiency[0, 0] == 0.0


def test_efficiency_is_zero_at_full_slip_and_where_the_wheel_does_not_pull():
    result = tm.rig(LRV, "lunar-white-paper", [283.5], points=201)
    eta, pull, slip = result.tractive_efficiency[0], result.drawbar_pull[0], result.slip
    assert eta[-1] == 0.0                         # s = 1: V = 0, no output power
    assert np.all(eta[pull <= 0.0] == 0.0)
    assert np.all(eta[slip <= 0.0] == 0.0)
    assert np.all((eta > 0.0) == ((pull > 0.0) & (slip > 0.0) & (slip < 1.0)))


def test_self_propelled_slip_is_the_root_of_the_exact_formula_not_a_grid_point(capsys):
    result = tm.rig(LRV, "lunar-white-paper", [283.5, 450.0], points=201)
    for i, load in enumerate((283.5, 450.0)):
        s0 = float(result.self_propelled_slip[i])
        assert 0.0 < s0 < 1.0
        assert abs(s0 * 100 - round(s0 * 100)) > 1e-3          # not on the 0.01 grid
        # an independent path: `terramech wheel` (scalar math) a hair either side of the root.
        # 1e-9 in slip moves DP by ~1e-7 N (dDP/ds ~ 100 N here), far above DP's rounding (~1e-13 N)
        below = wheel_json(capsys, "--load", f"{load} N", "--slip", repr(s0 - 1e-9))["drawbar_pull"]
        above = wheel_json(capsys, "--load", f"{load} N", "--slip", repr(s0 + 1e-9))["drawbar_pull"]
        assert below < 0.0 < above
        at = wheel_json(capsys, "--load", f"{load} N", "--slip", repr(s0))["drawbar_pull"]
        assert abs(at) < 1e-10   # the root to the last bits: |DP| below 1e-12 of the forces (~150 N)


def test_self_propelled_slip_is_none_where_the_wheel_never_pulls(capsys):
    # at 150 N the bulldozing LRV wheel's resistance exceeds H(1) (DP(1) = -5.47 N): no self-propelled point
    data = rig_json(capsys, "--load", "150 N", "--points", "11")
    curve = data["curves"][0]
    assert curve["drawbar_pull"][-1] < 0.0
    assert curve["self_propelled_slip"] is None and curve["peak_efficiency_slip"] is None
    assert max(curve["tractive_efficiency"]) == 0.0


def test_peak_efficiency_slip_maximises_the_efficiency():
    result = tm.rig(LRV, "lunar-white-paper", [283.5, 450.0], points=100_001)
    for i in range(2):
        sp = result.peak_efficiency_slip[i]
        grid_best = result.slip[np.argmax(result.tractive_efficiency[i])]
        # the grid's best point is within one grid step (2e-5) of the exact maximum
        assert abs(sp - grid_best) <= 2e-5
        # and no grid point beats the exact maximum (beyond rounding, 1e-15 of eta)
        assert result.tractive_efficiency[i].max() <= result.peak_efficiency[i] * (1 + 1e-12)
        assert result.self_propelled_slip[i] < sp < 1.0


# ----------------------------------------------------------------------------- `terramech wheel` agreement


def wheel_json(capsys, *argv):
    assert main(["wheel", "--json", *argv]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    return json.loads(out)


def rig_json(capsys, *argv):
    status = main(["rig", "--json", *argv])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""
    return json.loads(out)


CURVE_KEYS = ["normal_load", "slip", "drawbar_pull", "drawbar_pull_coefficient", "tractive_force",
              "motion_resistance", "driving_torque", "sinkage", "tractive_efficiency", "self_propelled_slip",
              "peak_efficiency_slip", "embedded"]

# The rig evaluates the formulas on numpy arrays, `terramech wheel` on Python floats through `math`.
# numpy's vectorised exp/log/pow may differ from libm in the last bit; through the formulas that is a
# few ulp (measured: 98 % of 9648 values bit-identical, the worst 9e-14 relative, a drawbar pull
# near its zero).  1e-12 relative allows that and nothing more; the drawbar pull, a difference H - R
# that crosses zero, is held to 1e-12 of the size of its terms, the only scale its rounding has.
AGREE_RTOL = 1e-12
AGREE_ATOL = 1e-12   # [N] for values that are exactly 0 on one side (H at s = 0)


@pytest.mark.parametrize("options", [
    [],
    ["--no-bulldozing"],
    ["--grousers", "20", "--grouser-height", "2 cm"],
    ["--grousers", "16", "--grouser-height", "1.5 cm", "--no-bulldozing", "--braked"],
    ["--soil", "lunar-sourcebook", "--diameter", "70 cm", "--width", "20 cm"],
], ids=["default", "no-bulldozing", "grousers", "grousers-trailing-braked", "other-soil-and-wheel"])
def test_every_point_equals_terramech_wheel(capsys, options):
    loads = ["120 N", "283.5 N", "0.6 kN"]
    data = rig_json(capsys, *options, *[arg for load in loads for arg in ("--load", load)], "--points", "201")
    assert len(data["curves"]) == 3
    for curve, load in zip(data["curves"], loads):
        assert list(curve) == CURVE_KEYS
        for j in (0, 37, 99, 100, 101, 163, 200):          # braking, s = 0 and either side, driving, s = 1
            slip = curve["slip"][j]
            ref = wheel_json(capsys, *options, "--load", load, "--slip", repr(slip))
            assert ref["slip"] == slip
            radius = ref["wheel"]["diameter"] / 2
            expected = {
                "drawbar_pull": ref["drawbar_pull"],
                "drawbar_pull_coefficient": ref["drawbar_pull"] / ref["normal_load"],
                "tractive_force": ref["tractive_force"],
                "motion_resistance": ref["total_resistance"],
                "driving_torque": radius * ref["tractive_force"],
                "sinkage": ref["sinkage"],
            }
            assert curve["normal_load"] == ref["normal_load"]
            terms = abs(ref["tractive_force"]) + abs(ref["total_resistance"])
            for name, value in expected.items():
                atol = AGREE_ATOL
                if name == "drawbar_pull":
                    atol = AGREE_RTOL * terms
                elif name == "drawbar_pull_coefficient":
                    atol = AGREE_RTOL * terms / ref["normal_load"]
                assert_allclose(curve[name][j], value, rtol=AGREE_RTOL, atol=atol, err_msg=f"{name} s={slip}")
            eta = (ref["drawbar_pull"] / ref["tractive_force"] * (1 - slip)
                   if slip > 0 and ref["drawbar_pull"] > 0 and ref["tractive_force"] > 0 else 0.0)
            assert_allclose(curve["tractive_efficiency"][j], eta, rtol=AGREE_RTOL, atol=AGREE_ATOL)


# ----------------------------------------------------------------------------- shapes and outputs


def test_shapes_and_the_long_table():
    result = tm.rig(LRV, "lunar-white-paper", [100.0, 200.0, 300.0], points=11)
    assert result.normal_load.shape == (3,) and result.slip.shape == (11,)
    for name in ("drawbar_pull", "drawbar_pull_coefficient", "tractive_force", "motion_resistance",
                 "driving_torque", "sinkage", "tractive_efficiency"):
        assert getattr(result, name).shape == (3, 11), name
    assert result.self_propelled_slip.shape == result.peak_efficiency_slip.shape == (3,)
    assert_allclose(result.slip, np.linspace(-1, 1, 11), rtol=0, atol=0)
    table = result.to_pandas()
    assert list(table.columns) == ["normal_load", "slip", "drawbar_pull", "drawbar_pull_coefficient",
                                   "tractive_force", "motion_resistance", "driving_torque", "sinkage",
                                   "tractive_efficiency"]
    assert len(table) == 33
    row = table.iloc[11 + 7]                   # second load, eighth slip
    assert row["normal_load"] == 200.0 and row["slip"] == result.slip[7]
    assert row["drawbar_pull"] == result.drawbar_pull[1, 7]


def test_the_sweep_is_vectorised_not_a_loop_over_slips(monkeypatch):
    import terramech.formulas as formulas

    calls = []
    original = formulas.shear_displacement_factor

    def counting(*args):
        calls.append(np.size(args[0]))
        return original(*args)

    monkeypatch.setattr(formulas, "shear_displacement_factor", counting)
    tm.rig(LRV, "lunar-white-paper", 283.5, points=11)
    few = len(calls)
    calls.clear()
    tm.rig(LRV, "lunar-white-paper", 283.5, points=100_000)
    # the number of formula calls does not grow with the sweep (the root searches iterate on the
    # loads, a fixed number of times); the sweep itself is one call over all 10^5 slips
    assert len(calls) == few
    assert max(calls) == 100_000


def test_rig_takes_every_wheel_and_soil_option_of_terramech_wheel():
    from terramech.cli import build_parser

    subcommands = next(a for a in build_parser()._actions if a.dest == "command").choices
    options = {name: {o for a in subcommands[name]._actions for o in a.option_strings} for name in ("wheel", "rig")}
    only_wheel = options["wheel"] - options["rig"]
    assert only_wheel == {"--slip"}                      # the rig sweeps the slip
    assert options["rig"] - options["wheel"] == {"--points", "--csv"}


def test_table_report_lists_each_load(capsys):
    assert main(["rig", "--load", "283.5 N", "--load", "450 N", "--points", "11"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert out.startswith("Apollo LRV wheel (default)")
    assert out.count("load W = ") == 2
    assert "self-propelled (DP = 0): s = 0.57051" in out
    rows = [line for line in out.splitlines() if re.match(r"^\s+-?\d\.\d{3}\s", line)]
    assert len(rows) == 22                                  # 11 slips per load
    first = rows[0].split()
    assert first[0] == "-1.000"


def test_csv_has_every_point_and_the_json_values(tmp_path, capsys):
    path = tmp_path / "rig.csv"
    data = rig_json(capsys, "--load", "200 N", "--load", "400 N", "--points", "7", "--csv", str(path))
    with open(path, newline="", encoding="utf-8") as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == ["normal_load [N]", "slip [-]", "drawbar_pull [N]", "drawbar_pull_coefficient [-]",
                       "tractive_force [N]", "motion_resistance [N]", "driving_torque [N m]", "sinkage [m]",
                       "tractive_efficiency [-]"]
    assert len(rows) == 1 + 2 * 7
    second = data["curves"][1]
    row = [float(v) for v in rows[1 + 7 + 3]]                # second load, fourth slip: written with repr
    assert row[0] == second["normal_load"] and row[1] == second["slip"][3]
    assert row[2] == second["drawbar_pull"][3] and row[8] == second["tractive_efficiency"][3]


def test_plot_writes_a_png_headless(tmp_path, capsys):
    def open_figures():
        pyplot = sys.modules.get("matplotlib.pyplot")     # another test may have loaded it
        return set(pyplot.get_fignums()) if pyplot is not None else set()

    before = open_figures()
    path = tmp_path / "rig.png"
    assert main(["rig", "--load", "283.5 N", "--load", "450 N", "--plot", str(path)]) == 0
    out, _ = capsys.readouterr()
    assert f"plot: {path}" in out
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert open_figures() == before      # drawn on its own Agg canvas: no pyplot figure left behind


# ----------------------------------------------------------------------------- bad input


def one_line_error(capsys, argv, *needles):
    status = main(["rig", *argv])
    out, err = capsys.readouterr()
    assert status == 2, (out, err)
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("terramech rig: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


@pytest.mark.parametrize("argv, needles", [
    (["--load", "0 N"], ["--load '0 N'", "> 0 N"]),
    (["--load", "283.5 N", "--load", "-5 N"], ["--load '-5 N'", "negative"]),
    (["--load", "heavy"], ["--load"]),
    (["--load", "3 m"], ["--load"]),
    (["--points", "1"], ["--points '1'", ">= 2"]),
    (["--points", "2.5"], ["--points '2.5'", "whole number"]),
    (["--points", "many"], ["--points"]),
    (["--friction-angle", "33"], ["--friction-angle", "deg"]),
    (["--soil", "lunar-whitepaper"], ["--soil", "did you mean"]),
    (["--grouser-height", "2 cm"], ["--grouser-height", "--grousers"]),
    (["--plot", "rig.unknown"], ["--plot", "cannot write a plot"]),
])
def test_bad_input_is_one_line_naming_the_option(capsys, argv, needles):
    one_line_error(capsys, argv, *needles)


def test_slip_is_not_an_option_of_the_rig(capsys):
    # argparse's own message for an unknown option comes from the top-level parser (as for every command)
    assert main(["rig", "--slip", "0.2"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == "terramech: error: unrecognized arguments: --slip 0.2\n"


def test_csv_to_a_missing_directory_is_one_line(tmp_path, capsys):
    one_line_error(capsys, ["--csv", str(tmp_path / "missing" / "rig.csv")], "--csv", "cannot write")


def test_python_api_refuses_bad_values_naming_the_field():
    with pytest.raises(tm.ParameterError, match="normal_load"):
        tm.rig(LRV, "lunar-white-paper", [283.5, 0.0])
    with pytest.raises(tm.ParameterError, match="slip"):
        tm.rig(LRV, "lunar-white-paper", 283.5, slip=[0.0, 1.5])
    with pytest.raises(tm.ParameterError, match="points"):
        tm.rig(LRV, "lunar-white-paper", 283.5, points=1)


# ----------------------------------------------------------------------------- example and docs


def test_rig_example_runs(tmp_path, capsys, monkeypatch):
    path = tmp_path / "example.png"
    monkeypatch.setattr(sys, "argv", ["rig.py", str(path)])
    runpy.run_path(str(ROOT / "examples" / "rig.py"), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["load", "[N]"]
    rows = {line.split()[0]: line.split() for line in lines[1:4]}
    assert set(rows) == {"150.0", "283.5", "450.0"}
    assert rows["150.0"][2] == "nan"                      # no self-propelled point at 150 N (see above)
    assert rows["283.5"][2] == "0.5705"                   # as in the table report
    assert lines[4].startswith("603 rows")                # 3 loads x 201 slips
    assert path.read_bytes()[:4] == b"\x89PNG"


GENERATED = re.compile(r"<!-- generated: (?P<name>[\w.-]+) -->\n(?P<body>.*?)<!-- end generated -->", re.S)


def generated_regions(page):
    return {m["name"]: m["body"] for m in GENERATED.finditer((ROOT / "docs" / page).read_text(encoding="utf-8"))}


def test_rig_page_regions_equal_their_generators():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        from generators_rig import GENERATORS
    finally:
        sys.path.remove(str(ROOT / "docs"))
    regions = generated_regions("cli-rig.md")
    assert regions, "docs/cli-rig.md has no generated regions"
    for name, body in regions.items():
        assert body == GENERATORS[name](), f"docs/cli-rig.md region {name!r} is stale; regenerate it"
    assert (ROOT / "docs" / "img" / "rig-lrv.png").is_file()


def test_efficiency_definition_matches_power_ratio():
    # eta = DP V / (T omega) with V = omega r (1 - s), T = r H: check against the power ratio directly
    result = no_bulldozing_at([0.3, 0.7])
    omega = 2.0                                   # any wheel speed: the ratio does not depend on it [rad/s]
    for j, s in enumerate((0.3, 0.7)):
        speed = omega * 0.409 * (1 - s)
        power_out = result.drawbar_pull[0, j] * speed
        power_in = result.driving_torque[0, j] * omega
        assert_allclose(result.tractive_efficiency[0, j], power_out / power_in, rtol=1e-14)  # a few ulp
    assert math.isclose(float(result.slip[0]), 0.3)
