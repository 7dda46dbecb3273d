"""``terramech calibrate`` end to end: its files, its errors, soil.toml in ``terramech run``, a posterior in a study."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import terramech as tm
from terramech import calibrate as cal
from terramech.cli import main

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
from calibrate_data import SHEAR, csv_text, shear_columns  # noqa: E402

MINIMAL = """[scenario]
name = "calibrated-soil"
[rover]
mass = "700 kg"
com_position = "1.1 m"
com_height = "0.5 m"
gravity = "1.62 m/s^2"
[rover.wheel]
diameter = "81.8 cm"
width = "23 cm"
rolling_coefficient = 0.05
braked_rolling_coefficient = 0.2
inertia = "0.6 kg m^2"
[rover.drive]
motor_torque = "1.9 N m"
gear_ratio = 80
max_motor_speed = "10000 rpm"
efficiency = 0.75
[rover.brake]
torque = "150 N m"
[[rover.axles]]
position = "0 m"
[[rover.axles]]
position = "2.2 m"
[terrain]
segments = [{ length = "100 m", slope = "0 deg" }]
[controller]
kp = "300 N m s/m"
ki = "100 N m/m"
target_speed = "2 m/s"
[simulation]
time_limit = "1 s"
"""


def _rig_file(tmp_path) -> Path:
    """Drawbar pull and sinkage of an LRV wheel on a soil 20 % stronger than the paper's, by the paper's model."""
    soil = tm.SoilParameter.from_preset("lunar-white-paper", cohesion=204.0, friction_angle=math.radians(36.0))
    wheel = tm.WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.05)
    load, slip = np.meshgrid([200.0, 283.5, 400.0], np.linspace(0.0, 0.8, 9), indexing="ij")
    f = tm.WheelResistance(tm.WheelSoilContact(soil, wheel)).evaluate(load.ravel(), slip=slip.ravel())
    path = tmp_path / "rig.csv"
    path.write_text(csv_text({"slip [-]": slip.ravel(), "normal_load [N]": load.ravel(),
                              "drawbar_pull [N]": f.drawbar_pull, "sinkage [mm]": 1e3 * f.sinkage,
                              "trial [-]": np.ones(slip.size)}), encoding="utf-8")
    return path


WHEEL_ARGS = ["--diameter", "81.8 cm", "--width", "23 cm", "--rolling-coefficient", "0.05",
              "--soil", "lunar-white-paper"]


def test_a_wheel_calibration_writes_its_files_and_json(tmp_path, capsys):
    data = _rig_file(tmp_path)
    out = tmp_path / "cal"
    status = main(["calibrate", "wheel", str(data), *WHEEL_ARGS, "--free", "cohesion,friction_angle",
                   "--bootstrap", "10", "--workers", "1", "--starts", "2", "--out", str(out), "--json",
                   "--holdout", "normal_load"])
    assert status == 0, capsys.readouterr().err
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((out / "calibration.json").read_text(encoding="utf-8"))
    assert printed == written
    assert sorted(p.name for p in out.iterdir()) == ["calibration.json", "fit.png", "model.toml", "residuals.png",
                                                      "soil.toml"]
    p = written["parameters"]
    # noise-free runs of the model itself: 204 Pa and 36 deg back, to 1e-6 (root-solve and quadrature error)
    assert p["cohesion"]["value"] == pytest.approx(204.0, rel=1e-6)
    assert p["friction_angle"]["value"] == pytest.approx(math.radians(36.0), rel=1e-6)
    assert p["friction_angle"]["unit"] == "rad" and len(p["cohesion"]["interval"]) == 2
    assert set(written["rmse"]) == set(written["r2"]) == {"drawbar_pull", "sinkage"}
    assert written["model"] == "white-paper" and written["fixed"]["shear_modulus"] == 0.018
    assert written["data"]["sha256"] == cal.read_measurements(data).sha256
    assert [h["value"] for h in written["holdout"]] == [200.0, 283.5, 400.0]
    assert "trial [-]: not a quantity this fit uses" in written["ignored_columns"]


def test_the_soil_table_runs_in_a_scenario_and_reproduces_the_fit(tmp_path, capsys):
    data = _rig_file(tmp_path)
    out = tmp_path / "cal"
    assert main(["calibrate", "wheel", str(data), *WHEEL_ARGS, "--free", "cohesion,friction_angle,shear_modulus",
                 "--bootstrap", "0", "--workers", "1", "--starts", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    soil_table = (out / "soil.toml").read_text(encoding="utf-8")
    scenario = tmp_path / "calibrated.toml"
    scenario.write_text(MINIMAL + "\n[[terrain.soil]]\n" + soil_table, encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "terramech", "run", str(scenario), "--out", str(tmp_path / "run"),
                          "--no-plots", "--quiet"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    result = tm.load_result(tmp_path / "run")
    calibration = json.loads((out / "calibration.json").read_text(encoding="utf-8"))
    fitted = {k: v["value"] for k, v in calibration["parameters"].items()}
    zone = tomllib.loads(soil_table)
    assert tm.units.to_si(zone["cohesion"], "Pa") == fitted["cohesion"]           # written with repr: exact
    # the simulator's wheels sink as the calibrated model says at each recorded load (its eq. 8, compiled):
    # 1e-9 relative, the kernel's agreement with the library (held at 1e-12 by its own tests)
    soil = tm.SoilParameter.from_preset("lunar-white-paper", **fitted)
    wheel = tm.WheelParameter(diameter=0.818, width=0.23)
    load = result.timeseries["axle1_left.normal_load"]
    expected = tm.WheelResistance(tm.WheelSoilContact(soil, wheel)).evaluate(load, slip=0.0).sinkage
    np.testing.assert_allclose(result.timeseries["axle1_left.sinkage"], expected, rtol=1e-9)


def test_a_plate_and_a_shear_calibration_from_the_command_line(tmp_path, capsys):
    path = tmp_path / "shear.csv"
    path.write_text(csv_text(shear_columns()), encoding="utf-8")
    assert main(["calibrate", "shear", str(path), "--workers", "1", "--bootstrap", "0", "--soil", "dry-sand-lll",
                 "--out", str(tmp_path / "shear")]) == 0
    report = capsys.readouterr().out
    assert "cohesion" in report and "identifiable" in report and "shear_stress: RMSE" in report
    zone = tomllib.loads((tmp_path / "shear" / "soil.toml").read_text(encoding="utf-8"))
    assert zone["preset"] == "dry-sand-lll"
    assert tm.units.to_si(zone["shear_modulus"], "m") == pytest.approx(SHEAR["shear_modulus"], rel=1e-9)


@pytest.mark.parametrize(("argv", "message"), [
    (["calibrate", "wheel", "{data}", "--diameter", "80 cm", "--width", "20 cm", "--free", "cohesion,frction_angle"],
     "'frction_angle' is not a parameter this fit can free; did you mean 'friction_angle'?"),
    (["calibrate", "wheel", "{data}", "--diameter", "80 cm", "--width", "20 cm", "--free", "cohesion", "--loss", "l2"],
     "--loss 'l2': not a loss"),
    (["calibrate", "wheel", "{data}", "--diameter", "80 kg", "--width", "20 cm", "--free", "cohesion"],
     "--diameter = '80 kg' has the wrong unit"),
    (["calibrate", "plate", "{data}"], "the required column 'plate_width [mm]' is missing"),
    (["calibrate", "wheel", "missing.csv", "--diameter", "80 cm", "--width", "20 cm", "--free", "cohesion"],
     "missing.csv: cannot read the file"),
    (["calibrate", "wheel", "{data}", "--diameter", "80 cm", "--width", "20 cm", "--free", "cohesion", "--a0", "0.4"],
     "--a0 '0.4': is an option of the Wong-Reece model"),
])
def test_mistakes_exit_2_with_one_line(tmp_path, capsys, argv, message):
    data = _rig_file(tmp_path)
    status = main([a.replace("{data}", str(data)) for a in argv])
    err = capsys.readouterr().err
    assert status == 2
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_posterior_is_sampled_and_a_study_draws_it_jointly(tmp_path, capsys):
    # a posterior file with two correlated soil values (correlation 0.8): a study's runs keep it
    rng = np.random.default_rng(4)
    draws = rng.multivariate_normal([400.0, 0.6], [[40.0 ** 2, 0.8 * 40.0 * 0.02], [0.8 * 40.0 * 0.02, 0.02 ** 2]],
                                    size=4000)
    path = tmp_path / "posterior.csv"
    rows = "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in draws)
    path.write_text("cohesion [Pa],friction_angle [rad]\n" + rows + "\n", encoding="utf-8")
    table = tm.montecarlo("apollo15-traverse", [], samples=400, seed=3, vary_from=str(path), workers=1,
                          overrides=['simulation.time_limit="0.2 s"'], plots=False)
    c = np.array(table["terrain.soil.0.cohesion [Pa]"])
    phi = np.array(table["terrain.soil.0.friction_angle [rad]"])
    # 400 draws: the mean within 4 standard errors (40 / sqrt(400) = 2 Pa); the correlation's standard error is
    # (1 - 0.64) / sqrt(400) = 0.018, so 0.8 within 0.08
    assert abs(c.mean() - draws[:, 0].mean()) < 4 * 2.0
    assert abs(np.corrcoef(c, phi)[0, 1] - 0.8) < 0.08
    assert table.summary["vary_from"]["samples_in_file"] == 4000
    # every run's pair is one row of the file: the joint distribution, not two independent marginals
    rows = {(a, b) for a, b in draws}
    assert all((a, b) in rows for a, b in zip(c, phi))


def test_the_calibrate_posterior_file_and_its_diagnostics(tmp_path, capsys):
    path = tmp_path / "shear.csv"
    rng = np.random.default_rng(8)
    path.write_text(csv_text(shear_columns(noise=100.0, rng=rng)), encoding="utf-8")
    out = tmp_path / "post"
    assert main(["calibrate", "shear", str(path), "--workers", "1", "--bootstrap", "0", "--posterior", "800",
                 "--burn", "100", "--out", str(out), "--json"]) == 0
    document = json.loads(capsys.readouterr().out)
    post = document["posterior"]
    assert post["walkers"] == 16 and post["steps"] == 100 + 50          # 800 samples / 16 walkers = 50 kept
    assert 0.1 < post["acceptance_fraction"] < 0.9                       # the affine-invariant sampler's usual range
    assert set(post["autocorrelation_time"]) == {"cohesion", "friction_angle", "shear_modulus"}
    lines = (out / "posterior.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0] == "cohesion [Pa],friction_angle [rad],shear_modulus [m]" and len(lines) == 801
    samples = np.loadtxt(out / "posterior.csv", delimiter=",", skiprows=1)
    # a well-determined linear-ish fit: the posterior's spread is the Jacobian's standard error within 40 %
    # (800 correlated samples estimate a standard deviation to about 15 %)
    se = np.array([document["parameters"][n]["standard_error"] for n in ("cohesion", "friction_angle",
                                                                          "shear_modulus")])
    assert np.all(np.abs(samples.std(axis=0) / se - 1.0) < 0.4)
