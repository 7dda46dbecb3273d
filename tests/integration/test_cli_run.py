"""``terramech run`` and ``terramech scenarios`` end to end: files, summary, reproduction, exit codes.

The runs are short (5 s of simulated time at 20 ms steps, 250 steps, about a second
each): this checks the command-line layer, not the physics.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from terramech.cli import main
from terramech.config import builtin_scenarios
from terramech.sim.torques import REGIMES

BUILTIN = ["apollo15-traverse", "downhill-brakes", "lrv-rated-level", "slope-climb", "soft-soil", "south-pole-route"]
TIME_LIMIT, TIME_STEP = 5.0, 0.02                                   # [s]
SHORT = ["--set", 'simulation.time_limit="5 s"', "--set", 'simulation.time_step="20 ms"',
         "--set", "simulation.record_every=1"]                       # every step a row
STEPS = 250                                                         # 5 s / 20 ms
SUMMARY_TYPES = {
    "termination": str, "distance": float, "duration": float, "energy": float,
    "energy_per_distance": (float, type(None)), "max_sinkage": float, "mean_slip": float,
    "regime_fraction": dict, "safe_load_exceeded": int, "stuck_position": (float, type(None)),
}
WHEEL_CHANNELS = {"normal_load": "N", "sinkage": "m", "slip": "-", "tractive_force": "N", "resistance": "N",
                  "motor_torque": "N m", "angular_speed": "rad/s", "regime": "-"}


def cli(*argv):
    """``terramech ARGV``: (status, stdout, stderr), for module-scoped fixtures where capsys is not available."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One short run of the default scenario, with plots: (directory, stdout, stderr)."""
    out = tmp_path_factory.mktemp("run") / "apollo"
    status, stdout, stderr = cli("run", "--out", str(out), *SHORT)
    assert status == 0, stderr
    return out, stdout, stderr


def read_csv(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


# ----------------------------------------------------------------------------- output files


def test_run_writes_every_file(run_dir):
    out, _, stderr = run_dir
    assert sorted(p.name for p in out.iterdir()) == ["config.toml", "dashboard.png", "profile.png",
                                                     "summary.json", "timeseries.csv"]
    for png in ("dashboard.png", "profile.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert stderr == ""  # not a terminal: no progress bar
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no partial or old directory


def test_summary_table_on_stdout(run_dir):
    out, stdout, _ = run_dir
    rows = dict(re.split(r"\s{2,}", line, maxsplit=1) for line in stdout.splitlines())
    assert rows["scenario"] == "apollo15-traverse"
    assert rows["termination"] == "time_limit"
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert rows["distance"] == f"{summary['distance']:.4g} m"
    assert rows["duration"] == "5 s"
    assert rows["results"] == str(out)
    for key in ("energy (battery)", "energy per distance", "max sinkage", "mean slip", "regimes (wheel-time)",
                "safe load exceeded", "stuck at", "energy balance error"):
        assert key in rows


def test_summary_json_has_every_figure_with_its_type(run_dir):
    out, _, _ = run_dir
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    for key, kind in SUMMARY_TYPES.items():
        assert isinstance(summary[key], kind), (key, summary[key])
    assert summary["termination"] in {"completed", "stuck", "time_limit"}
    assert summary["termination"] == "time_limit"                # 5 s cannot cover the 1 km traverse
    assert summary["stuck_position"] is None
    assert math.isclose(summary["duration"], TIME_LIMIT, rel_tol=1e-12)  # 250 additions of 0.02: rounding only
    assert 0.0 < summary["distance"] < 3.0 * TIME_LIMIT            # at most the 3 m/s target speed for 5 s
    assert math.isclose(summary["energy_per_distance"], summary["energy"] / summary["distance"], rel_tol=1e-15)
    assert 0.0 < summary["max_sinkage"] < 0.409                    # below the axle (D/2 = 0.409 m)
    assert 0.0 <= summary["mean_slip"] <= 1.0
    assert summary["safe_load_exceeded"] >= 0
    assert list(summary["regime_fraction"]) == list(REGIMES) == ["roll", "stall", "slip", "spin"]
    assert all(0.0 <= f <= 1.0 for f in summary["regime_fraction"].values())
    # the fractions partition the wheel-time: 1 up to rounding of a few hundred sums
    assert abs(sum(summary["regime_fraction"].values()) - 1.0) < 1e-9
    assert summary["scenario"] == "apollo15-traverse"
    assert summary["wheels"] == ["axle2_left", "axle2_right", "axle1_left", "axle1_right"]
    assert summary["terramech_version"] and summary["references"]


def test_timeseries_csv_has_units_and_every_wheel(run_dir):
    out, _, _ = run_dir
    header, rows = read_csv(out / "timeseries.csv")
    titles = [re.fullmatch(r"([\w.]+) \[([^\]]+)\]", title) for title in header]
    assert all(titles), [h for h, t in zip(header, titles, strict=True) if not t]
    units = {t[1]: t[2] for t in titles}
    assert len(units) == len(header)  # no column twice
    for name, unit in {"time": "s", "position": "m", "speed": "m/s", "energy": "J"}.items():
        assert units[name] == unit
    wheels = json.loads((out / "summary.json").read_text(encoding="utf-8"))["wheels"]
    for wheel in wheels:
        for channel, unit in WHEEL_CHANNELS.items():
            assert units[f"{wheel}.{channel}"] == unit
    assert len(rows) == STEPS  # one row per recorded step (record_every = 1)
    assert all(len(row) == len(header) for row in rows)
    regimes = {row[header.index(f"{w}.regime [-]")] for row in rows for w in wheels}
    assert regimes <= set(REGIMES)


def test_set_time_step_is_written_and_used(run_dir):
    out, _, _ = run_dir
    config = (out / "config.toml").read_text(encoding="utf-8").splitlines()
    assert 'time_step = "0.02 s"' in config
    assert 'time_limit = "5.0 s"' in config
    header, rows = read_csv(out / "timeseries.csv")
    time = np.array([float(row[header.index("time [s]")]) for row in rows])
    # times are written with 10 significant digits; steps of 0.02 s are exact to that
    np.testing.assert_allclose(np.diff(time), TIME_STEP, rtol=1e-8)
    np.testing.assert_allclose(time[[0, -1]], [TIME_STEP, TIME_LIMIT], rtol=1e-9)


def test_record_every_thins_the_timeseries(tmp_path):
    out = tmp_path / "thin"
    status, _, err = cli("run", "--out", str(out), "--no-plots", *SHORT, "--set", "simulation.record_every=10")
    assert status == 0, err
    _, rows = read_csv(out / "timeseries.csv")
    assert len(rows) == STEPS // 10   # steps 0, 10, ..., 240 are recorded


def test_stuck_run_reports_where(tmp_path):
    out = tmp_path / "stuck"
    status, _, err = cli("run", "slope-climb", "--out", str(out), "--no-plots", "--set",
                         'simulation.time_step="20 ms"')
    assert status == 0, err
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["termination"] == "stuck"
    # the 18 deg slope begins at 30 m; the rover gets stuck on it, short of its top (30 + 95 m)
    assert 30.0 < summary["stuck_position"] < 125.0
    assert summary["stuck_position"] == summary["distance"]


def test_json_prints_the_summary(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path / "j"), "--no-plots", "--json", *SHORT]) == 0
    out, err = capsys.readouterr()
    printed = json.loads(out)
    written = json.loads((tmp_path / "j" / "summary.json").read_text(encoding="utf-8"))
    assert {k: written[k] for k in printed} == printed
    assert set(SUMMARY_TYPES) <= set(printed)


# ----------------------------------------------------------------------------- reproduction


def test_config_toml_reproduces_the_run_exactly(run_dir, tmp_path):
    out, _, _ = run_dir
    again = tmp_path / "again"
    status, _, err = cli("run", str(out / "config.toml"), "--out", str(again), "--no-plots")
    assert status == 0, err
    first = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    second = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    assert second == first   # exact: the same floats, bit for bit, not approximately
    for name in ("distance", "energy", "energy_per_distance", "max_sinkage", "mean_slip", "duration"):
        assert second[name] == first[name]
    assert (again / "config.toml").read_text(encoding="utf-8") == (out / "config.toml").read_text(encoding="utf-8")
    assert (again / "timeseries.csv").read_bytes() == (out / "timeseries.csv").read_bytes()


def test_a_results_directory_runs_again(run_dir, tmp_path):
    out, _, _ = run_dir
    again = tmp_path / "again"
    assert cli("run", str(out), "--out", str(again), "--no-plots")[0] == 0
    assert (again / "summary.json").read_text() == (out / "summary.json").read_text()


# ----------------------------------------------------------------------------- exit codes and terminals


def test_ctrl_c_exits_130_with_one_line(monkeypatch, capsys, tmp_path):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("terramech.cli.run.run_scenario", interrupted)
    out = tmp_path / "never"
    assert main(["run", "--out", str(out)]) == 130
    stdout, err = capsys.readouterr()
    assert stdout == ""
    assert err == f"terramech run: interrupted; nothing written to {out}\n"
    assert not out.exists()


def test_unwritable_out_exits_2_with_one_line_before_the_run(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory", encoding="utf-8")
    out = blocker / "result"
    assert main(["run", "--out", str(out), "--no-plots", *SHORT]) == 2
    stdout, err = capsys.readouterr()
    assert stdout == ""
    assert err == (f"terramech run: error: --out {str(out)!r}: cannot write {out}: "
                   f"{blocker} is a file, not a directory\n")


def test_out_that_is_not_a_result_is_not_replaced(capsys, tmp_path):
    project = tmp_path / "project"
    project.mkdir()
    (project / "notes.txt").write_text("keep me", encoding="utf-8")
    assert main(["run", "--out", str(project), "--no-plots", *SHORT]) == 2
    _, err = capsys.readouterr()
    assert err == (f"terramech run: error: {project} exists and is not a terramech result (it holds notes.txt); "
                   "choose another results directory\n")
    assert [p.name for p in project.iterdir()] == ["notes.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["project"]


def test_progress_bar_on_a_terminal_only_after_the_config_is_valid(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["run", "--out", str(tmp_path / "tty"), "--no-plots", *SHORT]) == 0
    _, err = capsys.readouterr()
    # 5 s of a standing start drive a few metres of the 997.7 m path: the bar ends there (0 %), not at
    # 100 %, and says why the run stopped
    assert "terramech run apollo15-traverse:   0%|" in err and "100%" not in err
    assert "time_limit at " in err
    # a config error on a terminal: the error line alone, not glued to the end of a bar
    assert main(["run", "--out", str(tmp_path / "bad"), "--set", "rover.mass=1"]) == 2
    _, err = capsys.readouterr()
    assert err.startswith("terramech run: error: ") and err.count("\n") == 1, err


def test_quiet_has_no_bar_on_a_terminal(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert main(["run", "--quiet", "--out", str(tmp_path / "q"), "--no-plots", *SHORT]) == 0
    assert capsys.readouterr().err == ""


def test_python_m_terramech_run_help():
    done = subprocess.run([sys.executable, "-m", "terramech", "run", "--help"], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: terramech run [-h] [--out DIR] [--set KEY=VALUE]")
    assert "--set KEY=VALUE" in done.stdout and "SCENARIO" in done.stdout


# ----------------------------------------------------------------------------- terramech scenarios


def test_scenarios_json_lists_the_builtin_names(capsys):
    assert main(["scenarios", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out) == BUILTIN
    assert err == ""


def test_scenarios_lists_descriptions_and_sources(capsys):
    assert main(["scenarios"]) == 0
    out, _ = capsys.readouterr()
    blocks = re.split(r"\n(?=\S)", out.strip())
    assert [b.splitlines()[0] for b in blocks] == BUILTIN
    for name, block in zip(BUILTIN, blocks, strict=True):
        lines = block.splitlines()
        assert lines[1].startswith("    ") and len(lines[1].strip()) > 10  # the description
        sources = [line for line in lines if line.startswith("    source: ")]
        assert sources, name
        text = builtin_scenarios()[name].read_text(encoding="utf-8")
        assert all(line.removeprefix("    source: ") in text for line in sources)
