"""Studies that cannot mislead or lose: answers that mean what they say, and the earlier study kept.

Wrong answers that looked right (replay by position, a float count, Sobol' indices of too
few samples, n of a preset zone, gradeability through a tip-over, a timeseries cut at a line
end, an embedded rig wheel, a scheduler from the environment), then what must never be
lost: two campaigns on one ``--out``, a study of the other kind, a signal at each phase
of a campaign, a killed campaign's pool.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

import terramech as tm
from terramech.cli import main
from terramech.errors import ResultError, TerramechError
from terramech.study.results import read_runs, replay_overrides

SHORT = ['simulation.time_limit="0.2 s"', 'simulation.time_step="20 ms"']   # 10 steps a run
SET = [a for o in SHORT for a in ("--set", o)]
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
ENV.pop("TERRAMECH_SCHEDULER", None)


def study_files(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "masses"
    tm.sweep("apollo15-traverse", {"rover.mass": [600.0, 700.0, 800.0]}, overrides=SHORT, out=out, workers=1,
             plots=False)
    return out


# ----------------------------------------------------------------------------- wrong answers that look right

def test_replay_takes_the_run_id_not_the_position(tmp_path, sweep_dir):
    # delete run 1's line: --replay D 2 is still the 800 kg run, --replay D 1 is refused
    edited = tmp_path / "edited"
    edited.mkdir()
    for name, data in study_files(sweep_dir).items():
        (edited / name).write_bytes(data)
    lines = (edited / "runs.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    assert lines[2].startswith("1,700.0,")
    (edited / "runs.csv").write_text("".join(lines[:2] + lines[3:]), encoding="utf-8")
    _, overrides = replay_overrides(edited, 2)
    assert overrides == ['rover.mass="800.0 kg"']
    with pytest.raises(TerramechError, match=r"no run 1 in runs.csv; the study has runs 0 to 2; 1 run ids are "
                                             "missing"):
        replay_overrides(edited, 1)


@pytest.mark.parametrize("damage, fragment", [
    (lambda d: (d / "summary.json").write_text("{", encoding="utf-8"), "summary.json is damaged"),
    (lambda d: (d / "summary.json").write_text("[]", encoding="utf-8"), "no list of varied keys"),
    (lambda d: (d / "runs.csv").write_text("run,x\n0,1\n", encoding="utf-8"), "no column 'rover.mass [kg]'"),
    (lambda d: (d / "runs.csv").write_text("run,rover.mass [kg]\n0,heavy\n", encoding="utf-8"),
     "holds 'heavy', not a value of the key"),
    (lambda d: (d / "runs.csv").write_text("run,rover.mass [kg]\nzero,1\n", encoding="utf-8"), "has no run id"),
    (lambda d: (d / "runs.csv").write_text("run,rover.mass [kg]\n0,1\n0,2\n", encoding="utf-8"),
     "run 0 appears 2 times"),
    (lambda d: (d / "runs.csv").write_bytes(b"run,rover.mass [kg]\n0,\xff\n"), "runs.csv is damaged"),
])
def test_replay_of_a_damaged_study_is_one_line(capsys, tmp_path, sweep_dir, damage, fragment):
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    for name, data in study_files(sweep_dir).items():
        (damaged / name).write_bytes(data)
    damage(damaged)
    assert main(["sweep", "--replay", str(damaged), "0"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and fragment in err, err


def test_sobol_reports_every_index_with_its_interval(capsys):
    # 8 base points, 2 keys: 8 x (2 + 2) = 32 runs; every index comes with its 95 % half-width
    vary = {"rover.mass": "uniform(600 kg, 800 kg)", "rover.wheel.width": "uniform(20 cm, 25 cm)"}
    table = tm.montecarlo("apollo15-traverse", vary, samples=8, seed=1, design="sobol", overrides=SHORT, workers=1,
                          plots=False)
    s = table.summary
    assert s["runs"] == 32
    for key in vary:
        detail = s["sensitivity_detail"][key]
        assert detail is None or set(detail) == {"S1", "S1_conf", "ST", "ST_conf"}
        if detail is not None:
            low, high = s["sensitivity_interval"][key]
            assert low == pytest.approx(detail["ST"] - detail["ST_conf"], rel=1e-12)   # the same two floats
            assert high == pytest.approx(detail["ST"] + detail["ST_conf"], rel=1e-12)
    assert set(s["p_stuck_sensitivity"]) == set(vary)


def test_p_stuck_has_a_sensitivity_over_every_run():
    # mass from light to far too heavy on a slope: some runs get stuck, some not; all count for p_stuck
    table = tm.montecarlo("slope-climb", {"rover.mass": "uniform(300 kg, 3000 kg)"}, samples=12, seed=3,
                          workers=1, plots=False, overrides=['simulation.time_step="20 ms"'])
    s = table.summary
    from scipy.stats import spearmanr

    rho = s["p_stuck_sensitivity"]["rover.mass"]
    stuck = [1.0 if t == "stuck" else 0.0 for t in table["termination"]]
    assert 0 < s["stuck_runs"] < s["runs"]
    # every run counts, stuck or not (an independent path: scipy on the table's own columns)
    assert rho == pytest.approx(spearmanr(table["rover.mass [kg]"], stuck).statistic, rel=1e-12)


def test_gradeability_stops_at_the_tip_over_slope():
    # CoM 9 m up, 1.143 m ahead of the rear axle: tan(theta) = 1.143 / 9 = 0.127, theta = 0.126321 rad = 7.2378 deg
    g = tm.gradeability("apollo15-traverse", ['rover.com_height="9 m"'])
    assert g.tip_over_slope == pytest.approx(math.atan2(1.143, 9.0), rel=1e-12)   # the same two floats
    assert g.max_slope_deg == pytest.approx(7.2378, abs=5e-5)      # rounded to 4 decimals by hand
    assert g.limited_by == "tip-over"
    assert g.traction_motor_slope > g.tip_over_slope               # traction alone would climb further
    assert g.as_dict()["tip_over_slope_deg"] == pytest.approx(7.2378, abs=5e-5)


def test_gradeability_says_when_the_model_means_nothing():
    # at 1e-5 m/s^2 a front wheel's resistance exceeds its load: the slope is no answer, and the result says so
    g = tm.gradeability("apollo15-traverse", ['rover.gravity="1e-5 m/s^2"'])
    assert any("exceeds its normal load" in note for note in g.notes)
    assert tm.gradeability("apollo15-traverse").notes == []


def test_a_timeseries_cut_at_a_line_end_is_refused(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--quiet", "--no-plots", "--set", 'simulation.time_limit="5 s"',
                 "--set", "simulation.record_every=1"]) == 0
    rows = json.loads((out / "summary.json").read_text(encoding="utf-8"))["timeseries_rows"]
    lines = (out / "timeseries.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    assert len(lines) == rows + 1                                 # header + every row
    (out / "timeseries.csv").write_text("".join(lines[:1 + rows // 2]), encoding="utf-8")
    with pytest.raises(ResultError, match=f"{rows // 2} rows where summary.json records {rows}"):
        tm.load_result(out)


def test_rig_flags_an_embedded_wheel(capsys):
    # 1e9 N on the LRV wheel: sinkage 424 m, far past the axle (D/2 = 0.409 m)
    assert main(["rig", "--load", "1e9 N", "--points", "11"]) == 0
    out = capsys.readouterr().out
    assert "EMBEDDED at every slip" in out
    assert main(["rig", "--load", "1e9 N", "--load", "283.5 N", "--points", "11", "--json"]) == 0
    curves = json.loads(capsys.readouterr().out)["curves"]
    assert [c["embedded"] for c in curves] == [True, False]


def test_workers_asked_for_win_over_the_environment_scheduler(monkeypatch, tmp_path):
    monkeypatch.setenv("TERRAMECH_SCHEDULER", "tcp://127.0.0.1:1")   # stale: nothing listens there
    table = tm.sweep("apollo15-traverse", {"rover.mass": [600.0]}, overrides=SHORT, workers=1, plots=False)
    assert table.summary["execution"]["executor"] == "in-process"
    with pytest.raises(TerramechError, match=r"at tcp://127.0.0.1:1 \(from \$TERRAMECH_SCHEDULER; unset "
                                             "TERRAMECH_SCHEDULER to run locally\\)"):
        tm.sweep("apollo15-traverse", {"rover.mass": [600.0]}, overrides=SHORT, plots=False)


# ----------------------------------------------------------------------------- nothing lost

SLOW = textwrap.dedent("""
    import os, sys, time
    import terramech.study.campaign as campaign
    real = campaign.execute
    def execute(*args, **kwargs):
        open(sys.argv[1], "w").close()      # the study holds its lock and is running
        time.sleep(float(sys.argv[2]))
        return real(*args, **kwargs)
    campaign.execute = execute
    from terramech.cli import main
    sys.exit(main(sys.argv[3:]))
""")


def test_two_campaigns_on_one_out_one_is_refused(tmp_path):
    # the first holds the study lock while it runs; the second is refused at once, and the first's result stays
    out = tmp_path / "study"
    started = tmp_path / "started"
    first = subprocess.Popen([sys.executable, "-c", SLOW, str(started), "3", "sweep", "--vary",
                              "rover.mass=600 kg:800 kg:2", "--out", str(out), "--quiet", "--no-plots", *SET],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    deadline = time.monotonic() + 120
    while not started.exists() and time.monotonic() < deadline and first.poll() is None:
        time.sleep(0.05)
    second = subprocess.run([sys.executable, "-m", "terramech", "sweep", "--vary", "rover.mass=900 kg:1000 kg:2",
                             "--out", str(out), "--quiet", "--no-plots", *SET], capture_output=True, text=True,
                            env=ENV, timeout=120)
    _, first_err = first.communicate(timeout=120)
    assert first.returncode == 0, first_err
    assert second.returncode == 2, second.stderr
    assert second.stderr.count("\n") == 1 and "another study (process " in second.stderr, second.stderr
    assert [r["rover.mass [kg]"] for r in read_runs(out / "runs.csv")] == ["600.0", "800.0"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["started", "study"]   # no lock file left


def test_a_study_of_the_other_kind_is_not_replaced(capsys, tmp_path, sweep_dir):
    out = tmp_path / "masses"
    out.mkdir()
    for name, data in study_files(sweep_dir).items():
        (out / name).write_bytes(data)
    code = main(["montecarlo", "--samples", "2", "--seed", "1", "--vary", "rover.mass=uniform(600 kg, 800 kg)",
                        "--out", str(out), "--quiet", "--no-plots", *SET])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "holds a sweep study; a montecarlo does not replace it" in err
    assert study_files(out) == study_files(sweep_dir)


HOOKS = textwrap.dedent("""
    import os, signal, sys
    import terramech.config as config
    import terramech.study.execution as execution
    import terramech.study.results as study_results

    SIG, PHASE = getattr(signal, sys.argv[1]), sys.argv[2]

    def fire():
        os.kill(os.getpid(), SIG)

    if PHASE == "start-up":          # while the scenario is read
        real_load = config.load_scenario
        def load_scenario(*args, **kwargs):
            fire()
            return real_load(*args, **kwargs)
        config.load_scenario = load_scenario
    elif PHASE == "pool running":    # as the first chunk of a pool comes back
        real_pool = execution._run_pool
        def run_pool(chunks, base, overrides, workers, store, results, *task):
            def stored(*args):
                store(*args)
                fire()
            return real_pool(chunks, base, overrides, workers, stored, results, *task)
        execution._run_pool = run_pool
    elif PHASE == "writing":         # as runs.csv is formatted
        real_csv = study_results.csv_text
        def csv_text(*args, **kwargs):
            fire()
            return real_csv(*args, **kwargs)
        study_results.csv_text = csv_text
    elif PHASE == "putting in place":  # just before the complete study is renamed into place
        real_replace = os.replace
        def replace(src, dst):
            if ".partial-" in str(src):
                fire()
            return real_replace(src, dst)
        os.replace = replace

    from terramech.cli import main
    sys.exit(main(sys.argv[3:]))
""")


@pytest.mark.parametrize("phase", ["start-up", "pool running", "writing", "putting in place"])
@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_a_signal_at_every_phase_of_a_campaign(tmp_path, sweep_dir, signame, phase):
    out = tmp_path / "masses"
    out.mkdir()
    for name, data in study_files(sweep_dir).items():
        (out / name).write_bytes(data)
    workers = ["--workers", "2", "--chunk-size", "1"] if phase == "pool running" else ["--workers", "1"]
    done = subprocess.run([sys.executable, "-c", HOOKS, signame, phase, "sweep", "--vary",
                           "rover.mass=900 kg:1000 kg:3", "--out", str(out), "--quiet", "--no-plots", *workers, *SET],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path, env=ENV)
    signum = getattr(signal, signame)
    assert done.returncode == 128 + signum, done.stderr     # 130 for SIGINT, 143 for SIGTERM
    assert done.stdout == "" and "Traceback" not in done.stderr and done.stderr.count("\n") == 1, done.stderr
    what = "interrupted" if signame == "SIGINT" else "stopped by SIGTERM"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["masses"]   # no .partial-, .old- or lock left
    if phase == "putting in place":   # held until the rename is done: the new study is complete, and said to be
        assert done.stderr == f"terramech sweep: {what}; the study was complete and is in {out}\n"
        assert [r["rover.mass [kg]"] for r in read_runs(out / "runs.csv")] == ["900.0", "950.0", "1000.0"]
    else:
        assert done.stderr == f"terramech sweep: {what}; nothing written to {out}; the earlier study there is " \
                              "unchanged\n"
        assert study_files(out) == study_files(sweep_dir)


KILL_SELF = textwrap.dedent("""
    import os, signal, sys
    import terramech.study.execution as execution
    real_pool = execution._run_pool
    def run_pool(chunks, base, overrides, workers, store, results, *task):
        def stored(*args):
            store(*args)
            print("chunk", flush=True)
            os.kill(os.getpid(), signal.SIGKILL)   # the study's process dies; it cannot stop its pool
        return real_pool(chunks, base, overrides, workers, stored, results, *task)
    execution._run_pool = run_pool
    from terramech.cli import main
    sys.exit(main(sys.argv[1:]))
""")


def test_a_killed_campaign_leaves_no_worker_holding_its_output(tmp_path):
    # the pipe of the study's stdout reaches its end once the main process is killed: no orphan holds it
    process = subprocess.Popen([sys.executable, "-c", KILL_SELF, "sweep", "--vary", "rover.mass=600 kg:1000 kg:8",
                                "--out", str(tmp_path / "s"), "--quiet", "--no-plots", "--workers", "2",
                                "--chunk-size", "1", "--set", 'simulation.time_limit="20 s"',
                                "--set", 'simulation.time_step="20 ms"'],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=ENV)
    start = time.monotonic()
    out, _ = process.communicate(timeout=180)   # EOF on stdout: every holder of the pipe is gone
    assert process.returncode == -signal.SIGKILL
    assert out == "chunk\n"
    assert time.monotonic() - start < 180


def test_a_pool_that_keeps_dying_is_one_line(capsys, tmp_path, monkeypatch):
    # WorkerLost is the library's error: one line, exit 1 (not the user's mistake), nothing written
    from terramech.study import execution

    def dying(*args, **kwargs):
        raise execution.WorkerLost("pool workers died 4 times; 2 of 2 chunks not run")

    monkeypatch.setattr(execution, "_run_pool", dying)
    out = tmp_path / "study"
    code = main(["sweep", "--vary", "rover.mass=600 kg:800 kg:2", "--workers", "2", "--chunk-size", "1", "--out",
                 str(out), "--quiet", "--no-plots", *SET])
    err = capsys.readouterr().err
    assert code == 1
    assert err == ("terramech sweep: error: pool workers died 4 times; 2 of 2 chunks not run; nothing written to "
                   f"{out}\n")
    assert list(tmp_path.iterdir()) == []
    assert issubclass(execution.WorkerLost, TerramechError)
