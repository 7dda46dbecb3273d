"""``terramech wheel`` and ``terramech rig`` (and ``terramech.rig``) with the Wong-Reece model.

Expected values come from an independent path: :class:`terramech.wong_reece.WongReeceResistance`
built here from the wheel and soil, evaluated at the same load and slip, and scipy's
root finder and bounded minimiser for the marked slips.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq, minimize_scalar

import terramech as tm
from terramech.cli import main
from terramech.contact import WheelSoilContact
from terramech.models import WheelModel
from terramech.rig import CURVE_FIELDS
from terramech.wong_reece import WR_FIELDS, WongReeceResistance

LRV = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)
SOIL = tm.SoilParameter.from_preset("lunar-white-paper")
LOAD = 283.5   # the commands' default load: 700 kg x 1.62 m/s^2 / 4


def wong_reece(**options):
    return WongReeceResistance(WheelSoilContact(SOIL, LRV), **options)


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def run_json(capsys, *argv):
    status, out, err = run(capsys, *argv, "--json")
    assert status == 0, err
    assert err == ""
    return json.loads(out)


def assert_one_line_error(capsys, argv, *needles):
    status, out, err = run(capsys, *argv)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1, err
    assert err.startswith(f"terramech {argv[0]}: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


# --------------------------------------------------------------------------- terramech wheel


def test_wheel_json_is_the_wong_reece_forces_by_name(capsys):
    data = run_json(capsys, "wheel", "--model", "wong-reece")
    expected = wong_reece().evaluate(LOAD, slip=0.2)
    assert [k for k in data if k not in ("soil", "wheel", "model")] == list(WR_FIELDS)
    for name in WR_FIELDS:
        # the same function on the same floats: equal to the last bit
        assert data[name] == (bool(getattr(expected, name)) if name == "embedded" else getattr(expected, name)), name
    assert data["model"] == {"wheel": "wong-reece", "a0": 0.43, "a1": 0.32, "rear_angle": 0.0,
                             "sinkage_exponent_slope": 0.0, "lyasko": False, "grouser_factor": 1.0}
    assert data["soil"]["name"] == "lunar-white-paper"
    assert data["wheel"]["diameter"] == 0.818
    assert "conditions" not in data    # bulldozing and the braked coefficient are the white paper's


def test_wheel_options_reach_the_model(capsys):
    data = run_json(capsys, "wheel", "--model", "wong-reece", "--a0", "0.4", "--a1", "0.2", "--rear-angle", "-5 deg",
                    "--sinkage-exponent-slope", "0.1", "--lyasko", "--grouser-factor", "0.5", "--grousers", "12",
                    "--grouser-height", "2 cm", "--load", "400 N", "--slip", "35%")
    wheel = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2,
                              grouser_count=12, grouser_height=0.02)
    rear = -5.0 * math.pi / 180.0       # "-5 deg" in radians
    expected = WongReeceResistance(WheelSoilContact(SOIL, wheel), 0.4, 0.2, rear_angle=rear,
                                   sinkage_exponent_slope=0.1, lyasko=True, grouser_factor=0.5).evaluate(400.0,
                                                                                                       slip=0.35)
    assert data["model"] == {"wheel": "wong-reece", "a0": 0.4, "a1": 0.2, "rear_angle": pytest.approx(rear, rel=1e-15),
                             "sinkage_exponent_slope": 0.1, "lyasko": True, "grouser_factor": 0.5}
    assert_allclose(data["rear_angle"], rear, rtol=1e-15)     # pint's deg -> rad: one rounding
    assert_allclose(data["sinkage_exponent"], 1.0 + 0.1 * 0.35, rtol=1e-15)   # n0 + n1 |s| with n0 = 1
    for name in ("sinkage", "entry_angle", "tractive_force", "total_resistance", "drawbar_pull", "driving_torque"):
        # the rear angle passes through pint: a difference of one ulp in it moves the integrals ~1e-15
        assert_allclose(data[name], getattr(expected, name), rtol=1e-12, err_msg=name)


def test_wheel_white_paper_json_gains_only_the_model_key(capsys):
    data = run_json(capsys, "wheel")
    assert data["model"] == {"wheel": "white-paper", "bulldozing": True}
    assert data["conditions"] == {"bulldozing": True, "braked": False}
    off = run_json(capsys, "wheel", "--no-bulldozing", "--model", "white-paper")
    assert off["model"] == {"wheel": "white-paper", "bulldozing": False}
    assert off["bulldozing"] == 0.0


def test_wheel_report_of_wong_reece(capsys):
    status, out, err = run(capsys, "wheel", "--model", "wong-reece")
    assert status == 0, err
    expected = wong_reece().evaluate(LOAD, slip=0.2)
    assert "model: Wong-Reece, a0 = 0.43, a1 = 0.32, rear angle = 0 deg" in out
    for name in ("sinkage", "entry_angle", "max_stress_angle", "tractive_force", "total_resistance", "drawbar_pull",
                 "driving_torque"):
        line = next(line for line in out.splitlines() if line.strip().startswith(name + " "))
        assert f"{getattr(expected, name):.6g}" in line, line
    assert "embedded          no" in out


def test_wheel_plot_of_wong_reece(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    target = tmp_path / "wr.png"
    status, out, err = run(capsys, "wheel", "--model", "wong-reece", "--plot", target)
    assert status == 0, err
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, needles", [
    (["--a0", "1.5"], ["--a0 '1.5'", "1.5", "[0.0, 1.0]"]),
    (["--a0", "x"], ["--a0", "'x'"]),
    (["--a1", "0.9"], ["--a1 '0.9'", "0.9", "[-0.43, 0.43]"]),
    (["--rear-angle", "5 deg"], ["--rear-angle '5 deg'", "5 deg", "(-90, 0] deg"]),
    (["--rear-angle", "-0.1"], ["--rear-angle", "'-0.1'", "no unit"]),
    (["--sinkage-exponent-slope", "2.5"], ["--sinkage-exponent-slope '2.5'", "2.5", "(-1, 2)"]),
    (["--grouser-factor", "1.2"], ["--grouser-factor '1.2'", "1.2", "[0.0, 1.0]"]),
    (["--bulldozing"], ["--bulldozing", "white paper"]),
    (["--no-bulldozing"], ["--no-bulldozing", "white paper"]),
    (["--braked"], ["--braked", "negative --slip"]),
])
@pytest.mark.parametrize("command", ["wheel", "rig"])
def test_bad_wong_reece_options_are_one_line(capsys, command, argv, needles):
    assert_one_line_error(capsys, [command, "--model", "wong-reece", *argv], *needles)


@pytest.mark.parametrize("argv", [["--a0", "0.4"], ["--a1", "0.2"], ["--rear-angle", "-2 deg"],
                                  ["--sinkage-exponent-slope", "0.1"], ["--lyasko"], ["--no-lyasko"],
                                  ["--grouser-factor", "0.5"]])
@pytest.mark.parametrize("command", ["wheel", "rig"])
def test_wong_reece_options_are_refused_with_the_white_paper(capsys, command, argv):
    assert_one_line_error(capsys, [command, *argv], argv[0], "Wong-Reece", "--model wong-reece")


def test_model_name_is_checked(capsys):
    assert_one_line_error(capsys, ["wheel", "--model", "wong"], "--model", "'wong'", "white-paper", "wong-reece")


def test_wong_reece_needs_the_shear_modulus_not_the_unit_weight(capsys):
    # dry-sand-lll has neither K nor gamma: Wong-Reece asks for K alone (gamma enters the white paper's eq. 11, 17)
    status, out, err = run(capsys, "wheel", "--model", "wong-reece", "--soil", "dry-sand-lll")
    assert status == 2 and "--shear-modulus" in err and "--unit-weight" not in err and err.count("\n") == 1, err
    # hit-lss1-simulant has K but no gamma: the white paper's report is refused, Wong-Reece's is not
    status, _, err = run(capsys, "wheel", "--soil", "hit-lss1-simulant")
    assert status == 2 and "--unit-weight" in err
    data = run_json(capsys, "wheel", "--model", "wong-reece", "--soil", "hit-lss1-simulant")
    soil = tm.SoilParameter.from_preset("hit-lss1-simulant")
    expected = WongReeceResistance(WheelSoilContact(soil, LRV)).evaluate(LOAD, slip=0.2)
    assert data["drawbar_pull"] == expected.drawbar_pull


# --------------------------------------------------------------------------- terramech.rig


@pytest.fixture(scope="module")
def wr_rig():
    return tm.rig(LRV, SOIL, [150.0, LOAD, 600.0], model=WheelModel("wong-reece"))


def test_rig_points_are_the_model_at_the_same_load_and_slip(wr_rig):
    r = wr_rig
    model = wong_reece()
    for i, load in enumerate(r.normal_load):
        f = model.evaluate(load, slip=r.slip)
        # one vectorised call against another on the same floats
        assert_allclose(r.drawbar_pull[i], f.drawbar_pull, rtol=1e-13, atol=1e-12)
        assert_allclose(r.tractive_force[i], f.tractive_force, rtol=1e-13, atol=1e-12)
        assert_allclose(r.motion_resistance[i], f.total_resistance, rtol=1e-13, atol=1e-12)
        assert_allclose(r.driving_torque[i], f.driving_torque, rtol=1e-13, atol=1e-12)
        assert_allclose(r.sinkage[i], f.sinkage, rtol=1e-13)
        assert_allclose(r.drawbar_pull_coefficient[i], f.drawbar_pull / load, rtol=1e-13, atol=1e-15)
    assert r.model == WheelModel("wong-reece")
    assert [k for k in r.curves()[0]] == ["normal_load", "slip", *CURVE_FIELDS, "self_propelled_slip",
                                          "peak_efficiency_slip", "embedded"]


def test_rig_efficiency_is_drawbar_power_over_axle_power(wr_rig):
    r = wr_rig
    j = int(np.flatnonzero(np.isclose(r.slip, 0.3))[0])
    i = 1
    # eta = DP V / (T omega), V = omega r (1 - s): DP (1 - s) r / T, by hand from the curves
    by_hand = r.drawbar_pull[i, j] * (1.0 - 0.3) * 0.409 / r.driving_torque[i, j]
    assert 0.0 < by_hand < 1.0
    assert_allclose(r.tractive_efficiency[i, j], by_hand, rtol=1e-12)   # 0.3 is the grid's float near 0.3
    assert np.all(r.tractive_efficiency[:, r.slip <= 0.0] == 0.0)        # no drive power at s <= 0
    assert np.all(r.tractive_efficiency[r.drawbar_pull <= 0.0] == 0.0)


def test_self_propelled_slip_is_where_the_pull_vanishes(wr_rig):
    r = wr_rig
    model = wong_reece()
    for i, load in enumerate(r.normal_load):
        s0 = r.self_propelled_slip[i]
        assert model.evaluate(load, slip=0.0).drawbar_pull < 0.0    # a towed Wong-Reece wheel pulls back
        # independent root: scipy's brentq on [0, 0.5] (DP(0) < 0 < DP(0.5) at these loads), to 1e-14
        root = brentq(lambda s, w=load: model.evaluate(w, slip=s).drawbar_pull, 0.0, 0.5, xtol=1e-14)
        # the rig's bisection stops at a bracket of 1e-12 in slip
        assert abs(s0 - root) <= 2e-12
        # DP there: below 1e-12 x dDP/ds (~ 1e3 N per unit slip at 600 N): 1e-8 N is generous
        assert abs(model.evaluate(load, slip=s0).drawbar_pull) < 1e-8


def test_peak_efficiency_is_the_maximum(wr_rig):
    r = wr_rig
    model = wong_reece()
    for i, load in enumerate(r.normal_load):
        def minus_eta(s, load=load):
            f = model.evaluate(load, slip=s)
            return -f.drawbar_pull * (1.0 - s) * 0.409 / f.driving_torque

        best = minimize_scalar(minus_eta, bounds=(r.self_propelled_slip[i], 1.0), method="bounded",
                               options={"xatol": 1e-10})
        # eta is flat at its maximum: the two searches agree to ~1e-6 in slip and ~1e-12 in eta
        assert abs(r.peak_efficiency_slip[i] - best.x) < 1e-5
        assert_allclose(r.peak_efficiency[i], -best.fun, rtol=1e-9)
        assert r.peak_efficiency[i] >= r.tractive_efficiency[i].max()


def test_rig_refuses_white_paper_options_with_wong_reece():
    with pytest.raises(tm.ParameterError, match="bulldozing"):
        tm.rig(LRV, SOIL, LOAD, model=WheelModel("wong-reece"), bulldozing=True)
    with pytest.raises(tm.ParameterError, match="braked"):
        tm.rig(LRV, SOIL, LOAD, model=WheelModel("wong-reece"), braked=True)
    with pytest.raises(TypeError, match="WheelModel"):
        tm.rig(LRV, SOIL, LOAD, model="wong-reece")


def test_rig_white_paper_follows_the_model_bulldozing():
    plain = tm.rig(LRV, SOIL, LOAD, points=11)
    off = tm.rig(LRV, SOIL, LOAD, points=11, model=WheelModel(bulldozing=False))
    same = tm.rig(LRV, SOIL, LOAD, points=11, bulldozing=False)
    assert plain.bulldozing and not off.bulldozing
    assert np.array_equal(off.drawbar_pull, same.drawbar_pull)
    # no bulldozing: R_b (95.387 N at 283.5 N, the wheel page's value) less resistance
    assert_allclose(off.motion_resistance[0, 0], plain.motion_resistance[0, 0] - 95.387, rtol=1e-4)


def test_rig_cli_json_has_the_same_curve_keys_for_both_models(capsys):
    white = run_json(capsys, "rig", "--points", "5")
    wr = run_json(capsys, "rig", "--points", "5", "--model", "wong-reece", "--load", "150 N", "--load", "283.5 N")
    assert list(wr["curves"][0]) == list(white["curves"][0])
    assert white["model"] == {"wheel": "white-paper", "bulldozing": True}
    assert wr["model"]["wheel"] == "wong-reece"
    assert "conditions" in white and "conditions" not in wr
    direct = tm.rig(LRV, SOIL, [150.0, 283.5], points=5, model=WheelModel("wong-reece"))
    for i in range(2):
        assert wr["curves"][i]["drawbar_pull"] == direct.drawbar_pull[i].tolist()
        assert wr["curves"][i]["self_propelled_slip"] == float(direct.self_propelled_slip[i])


def test_rig_cli_report_of_wong_reece(capsys):
    status, out, err = run(capsys, "rig", "--model", "wong-reece", "--points", "11")
    assert status == 0, err
    direct = tm.rig(LRV, SOIL, LOAD, points=11, model=WheelModel("wong-reece"))
    assert "model: Wong-Reece" in out
    assert f"self-propelled (DP = 0): s = {direct.self_propelled_slip[0]:.5f}" in out
    assert "F_t [N]" in out
