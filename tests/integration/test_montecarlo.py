"""``terramech montecarlo`` and ``terramech.montecarlo``: sampling, statistics, execution anywhere, bad input.

The campaigns run the slope-climb scenario (about 40 ms a run) with its slope's grade
drawn between 10 and 16 degrees, across the grade the model's rover can climb (about
13 degrees), so that some runs get stuck and some do not.
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import math
import os
import runpy
import signal
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import terramech as tm
from terramech.cli import main
from terramech.study.results import read_runs

ROOT = Path(__file__).resolve().parents[2]
VARY = ["terrain.segments.1.slope=uniform(10 deg, 16 deg)",
        "terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)"]
LOW = (math.radians(10), math.radians(30))    # [rad]
HIGH = (math.radians(16), math.radians(40))   # [rad]
SAMPLES, SEED = 24, 7


def cli(*argv):
    """``terramech ARGV``: (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def campaign(out, **options):
    options = {"samples": SAMPLES, "seed": SEED, **options}
    return tm.montecarlo("slope-climb", VARY, out=out, plots=False, **options)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The campaign run in this process, one run after the other: the reference of every other way."""
    out = tmp_path_factory.mktemp("mc") / "one-process"
    table = campaign(out, workers=1, chunk_size=SAMPLES)
    assert table.summary["execution"]["executor"] == "in-process"
    return out, table


@pytest.fixture(scope="module")
def cli_study(tmp_path_factory):
    """A CLI campaign with plots (local pool): (directory, stdout, stderr)."""
    out = tmp_path_factory.mktemp("mc") / "cli"
    status, stdout, stderr = cli("montecarlo", "slope-climb", "--samples", SAMPLES, "--seed", SEED,
                                 *[a for v in VARY for a in ("--vary", v)], "--out", out, "--quiet")
    assert status == 0, stderr
    return out, stdout, stderr


# ----------------------------------------------------------------------------- sampling


def test_random_inputs_are_the_seeds_uniform_draws(reference):
    out, _ = reference
    rows = read_runs(out / "runs.csv")
    # independent path: numpy's PCG64 from the seed, one row of two uniform numbers a run, scaled to each range
    u = np.random.default_rng(SEED).random((SAMPLES, 2))
    expected = np.asarray(LOW) + u * (np.asarray(HIGH) - np.asarray(LOW))
    got = np.array([[float(r["terrain.segments.1.slope [rad]"]), float(r["terrain.soil.0.friction_angle [rad]"])]
                    for r in rows])
    # scipy's uniform.ppf is loc + u * scale, the same two operations: equal to an ulp or two
    np.testing.assert_allclose(got, expected, rtol=1e-15, atol=0)


def test_latin_hypercube_puts_one_sample_in_each_stratum():
    table = tm.montecarlo("slope-climb", VARY, samples=10, seed=2, design="lhs", workers=1,
                          overrides=['simulation.time_limit="1 s"'])
    for column, low, high in zip(["terrain.segments.1.slope [rad]", "terrain.soil.0.friction_angle [rad]"], LOW, HIGH):
        u = (np.array(table[column]) - low) / (high - low)
        # a Latin hypercube of 10: exactly one of the 10 points in each tenth [k/10, (k+1)/10) of each axis
        assert sorted(np.floor(u * 10).astype(int).tolist()) == list(range(10))


@pytest.mark.parametrize("spec, check", [
    ("normal(0.818 m, 2 cm)", lambda x: abs(np.mean(x) - 0.818) < 4 * 0.02 / math.sqrt(200)),  # 4 standard errors
    ("truncnorm(0.818 m, 10 cm, 0.75 m, 0.85 m)", lambda x: x.min() >= 0.75 and x.max() <= 0.85),
    ("lognormal(81.8 cm, 0.05)", lambda x: abs(np.median(np.log(x)) - math.log(0.818)) < 4 * 1.2533 * 0.05
     / math.sqrt(200)),  # the median of ln x: sd of a sample median is 1.2533 sigma / sqrt(n); 4 of them
])
def test_distributions_with_units(spec, check):
    table = tm.montecarlo("apollo15-traverse", [f"rover.wheel.diameter={spec}"], samples=200, seed=5, workers=1,
                          overrides=['simulation.time_limit="0.1 s"'])
    x = np.array(table["rover.wheel.diameter [m]"])
    assert x.size == 200 and check(x)


# ----------------------------------------------------------------------------- the report


def test_summary_holds_the_required_figures(cli_study):
    out, stdout, _ = cli_study
    summary = json.loads((out / "summary.json").read_text())
    rows = read_runs(out / "runs.csv")
    assert summary["samples"] == SAMPLES and summary["seed"] == SEED and summary["runs"] == SAMPLES == len(rows)
    stuck = sum(r["termination"] == "stuck" for r in rows)
    assert 0 < stuck < SAMPLES                                        # the grade range straddles the limit
    assert summary["p_stuck"] == stuck / SAMPLES
    # Wilson score interval, E. B. Wilson, J. Amer. Statist. Assoc. 22 (1927) 209, written out:
    # centre (p + z^2/2n) / (1 + z^2/n), half-width z / (1 + z^2/n) sqrt(p (1 - p) / n + z^2 / 4n^2), z = 1.95996
    n, p, z = SAMPLES, stuck / SAMPLES, stats.norm.ppf(0.975)
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # rtol 1e-12: the same formula in another order of operations
    assert summary["p_stuck_interval"] == pytest.approx([centre - half, centre + half], rel=1e-12)
    energy = np.array([float(r["energy_per_distance [J/m]"]) for r in rows if r["energy_per_distance [J/m]"]])
    assert list(summary["energy_per_distance_percentiles"]) == ["5", "50", "95"]
    assert [summary["energy_per_distance_percentiles"][k] for k in ("5", "50", "95")] == \
        np.percentile(energy, [5, 50, 95]).tolist()
    slip = np.array([float(r["mean_slip [-]"]) for r in rows])
    assert summary["mean_slip_percentiles"]["50"] == float(np.median(slip))
    assert set(summary["sensitivity"]) == {"terrain.segments.1.slope", "terrain.soil.0.friction_angle"}
    assert (out / "config.toml").is_file()
    for name in ("histograms.png", "sensitivity.png"):
        assert (out / name).stat().st_size > 1000
    assert "p(stuck)" in stdout


def test_spearman_sensitivity_matches_ranks_by_hand(cli_study):
    out, _, _ = cli_study
    summary = json.loads((out / "summary.json").read_text())
    rows = read_runs(out / "runs.csv")
    energy = np.array([float(r["energy_per_distance [J/m]"]) for r in rows])
    for key, rho in summary["sensitivity"].items():
        x = np.array([float(r[f"{key} [rad]"]) for r in rows])
        # Spearman's rho is Pearson's r of the ranks: computed here from the ranks, not by spearmanr
        expected = np.corrcoef(stats.rankdata(x), stats.rankdata(energy))[0, 1]
        assert rho == pytest.approx(expected, abs=1e-12)  # two summation orders of the same 24 terms
    stuck = summary["sensitivity_by_metric"]["stuck"]
    # a steeper grade is what gets the rover stuck: the grade ranks with getting stuck, and above the soil
    assert stuck["terrain.segments.1.slope"] > 0.5 and abs(stuck["terrain.segments.1.slope"]) > \
        abs(stuck["terrain.soil.0.friction_angle"])


def test_sobol_design_total_index_of_an_input_without_effect_is_zero():
    pytest.importorskip("SALib")
    vary = ["terrain.soil.0.friction_angle=uniform(30 deg, 40 deg)", "simulation.stuck_time=uniform(4 s, 6 s)"]
    table = tm.montecarlo("apollo15-traverse", vary, samples=8, seed=1, design="sobol", workers=1,
                          overrides=['simulation.time_limit="60 s"'])
    s = table.summary
    assert s["runs"] == 8 * (2 + 2)                      # Saltelli without second order: N (d + 2)
    assert s["sensitivity_method"].startswith("sobol")
    # no run gets stuck, so the stuck time changes nothing: f(A_B^(j)) = f(A) in every row, ST = 0 exactly
    assert s["sensitivity"]["simulation.stuck_time"] == 0.0
    assert s["sensitivity"]["terrain.soil.0.friction_angle"] > 0.5
    assert s["most_influential"] == "terrain.soil.0.friction_angle"
    assert set(s["sensitivity_detail"]["terrain.soil.0.friction_angle"]) == {"S1", "S1_conf", "ST", "ST_conf"}


# ----------------------------------------------------------------------------- the same result anywhere


@pytest.mark.parametrize("workers, chunk_size", [(2, 5), (2, 1), (2, 24), (3, 4), (1, 7)])
def test_local_pool_gives_the_same_table_bit_for_bit(reference, tmp_path, workers, chunk_size):
    out, _ = reference
    table = campaign(tmp_path / "pool", workers=workers, chunk_size=chunk_size)
    assert (tmp_path / "pool" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()
    assert table.summary["p_stuck"] == json.loads((out / "summary.json").read_text())["p_stuck"]


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=logging.CRITICAL) as local:
        yield local


@pytest.mark.parametrize("chunk_size", [3, 10])
def test_dask_local_cluster_gives_the_same_table_bit_for_bit(reference, cluster, tmp_path, chunk_size):
    out, _ = reference
    table = campaign(tmp_path / "dask", scheduler=cluster.scheduler_address, chunk_size=chunk_size)
    assert table.summary["execution"]["executor"] == "dask"
    assert (tmp_path / "dask" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()


def test_scheduler_from_the_environment(reference, cluster, tmp_path, monkeypatch):
    out, _ = reference
    monkeypatch.setenv("TERRAMECH_SCHEDULER", cluster.scheduler_address)
    status, _, stderr = cli("montecarlo", "slope-climb", "--samples", SAMPLES, "--seed", SEED,
                            *[a for v in VARY for a in ("--vary", v)], "--out", tmp_path / "env", "--no-plots",
                            "--quiet")
    assert status == 0, stderr
    summary = json.loads((tmp_path / "env" / "summary.json").read_text())
    assert summary["execution"]["executor"] == "dask"
    assert (tmp_path / "env" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()


def test_a_killed_pool_worker_is_replaced_and_no_run_is_lost_or_counted_twice(reference, tmp_path):
    import multiprocessing

    out, _ = reference
    killed = []
    others = {p.pid for p in multiprocessing.active_children()}  # say, a Dask cluster's processes: not ours

    def kill_one_worker(done, total):
        if done and not killed:  # after the first chunk, while the others run: kill a pool worker outright
            victim = next(p for p in multiprocessing.active_children() if p.pid not in others)
            os.kill(victim.pid, signal.SIGKILL)
            killed.append(victim.pid)

    table = campaign(tmp_path / "killed", workers=2, chunk_size=2, progress=kill_one_worker)
    assert killed and table.summary["execution"]["restarts"] >= 1
    assert table.rows == SAMPLES and table["run"] == list(range(SAMPLES))
    assert (tmp_path / "killed" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()


def test_a_killed_dask_worker_is_replaced_and_no_run_is_lost_or_counted_twice(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _ = reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=logging.CRITICAL) as local, distributed.Client(local) as client:
        pids = client.run(os.getpid)
        killed = []

        def kill_one_worker(done, total):
            if done and not killed:
                victim = next(iter(pids.values()))
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        table = campaign(tmp_path / "killed", scheduler=client, chunk_size=2, progress=kill_one_worker)
        assert killed and killed[0] not in client.run(os.getpid).values()   # the nanny started a new one
    assert table.rows == SAMPLES
    assert (tmp_path / "killed" / "runs.csv").read_bytes() == (out / "runs.csv").read_bytes()


# ----------------------------------------------------------------------------- replay


def test_replay_reruns_one_row_exactly(cli_study, tmp_path):
    out, _, _ = cli_study
    row = 5
    status, stdout, stderr = cli("montecarlo", "--replay", out, row, "--out", tmp_path / "row", "--no-plots")
    assert status == 0, stderr
    replayed = json.loads((tmp_path / "row" / "summary.json").read_text())
    expected = read_runs(out / "runs.csv")[row]
    assert replayed["termination"] == expected["termination"]
    for name in ("distance", "duration", "energy", "mean_slip", "max_sinkage"):
        unit = {"distance": "m", "duration": "s", "energy": "J", "mean_slip": "-", "max_sinkage": "m"}[name]
        assert replayed[name] == float(expected[f"{name} [{unit}]"])   # exact: floats written by repr
    # and the same run from the built-in scenario file with the row's values (another config path)
    slope, phi = expected["terrain.segments.1.slope [rad]"], expected["terrain.soil.0.friction_angle [rad]"]
    alone = tm.run_scenario("slope-climb", [f'terrain.segments.1.slope="{slope} rad"',
                                            f'terrain.soil.0.friction_angle="{phi} rad"'])["summary"]
    assert alone["distance"] == replayed["distance"] and alone["energy"] == replayed["energy"]
    assert "same as: terramech run" in stdout


@pytest.mark.parametrize("argv, expected", [
    (["--replay", "nowhere", "1"], "not a complete terramech study"),
    (["--replay", "{out}", "99"], "no run 99 in runs.csv; the study has runs 0 to 23"),
    (["--replay", "{out}", "x"], "ROW must be a run number"),
])
def test_bad_replay(cli_study, argv, expected):
    out, _, _ = cli_study
    status, _, stderr = cli("montecarlo", *[a.format(out=out) for a in argv])
    assert status == 2 and expected in stderr and len(stderr.strip().splitlines()) == 1, stderr


# ----------------------------------------------------------------------------- bad input


BASE = ["--samples", "10", "--seed", "1"]


@pytest.mark.parametrize("argv, option, expected", [
    (["--vary", "rover.wheel.diameter=unifrom(0.7 m, 0.9 m)"], "--vary", "did you mean 'uniform'?"),
    (["--vary", "rover.wheel.diameter=uniform(0.7 m)"], "--vary", "uniform takes 2 arguments (low, high), got 1"),
    (["--vary", "rover.wheel.diameter=normal(0.8 m, 1 cm, 3 cm)"], "--vary", "normal takes 2 arguments"),
    (["--vary", "rover.wheel.diameter=uniform(0.7 s, 0.9 s)"], "--vary", "wrong unit"),
    (["--vary", "terrain.soil.0.friction_angle=uniform(30, 40)"], "--vary", "has no unit"),
    (["--vary", "rover.wheel.diamter=uniform(0.7 m, 0.9 m)"], "--vary", "did you mean 'diameter'?"),
    (["--vary", "rover.wheel.diameter=uniform(0.9 m, 0.7 m)"], "--vary", "low < high"),
    (["--vary", "rover.wheel.diameter=normal(0.8 m, 0 m)"], "--vary", "standard deviation > 0"),
    (["--vary", "rover.wheel.diameter=0.8 m"], "--vary", "expected a distribution"),
    (["--vary", "rover.wheel.diameter=normal(0.2 m, 0.3 m)"], "--vary", "truncnorm(mean, sd, low, high)"),
    (["--vary", "rover.wheel.grouser_count=uniform(1, 5)"], "--vary", "whole number"),
    (["--samples", "0", "--seed", "1", "--vary", VARY[0]], "--samples", "positive whole number"),
    (["--samples", "-5", "--seed", "1", "--vary", VARY[0]], "--samples", "positive whole number"),
    (["--samples", "2.5", "--seed", "1", "--vary", VARY[0]], "--samples", "positive whole number"),
    (["--samples", "many", "--seed", "1", "--vary", VARY[0]], "--samples", "positive whole number"),
    (["--seed", "1", "--vary", VARY[0]], "--samples", "--samples is required"),
    (["--samples", "10", "--vary", VARY[0]], "--seed", "--seed is required"),
    (["--samples", "10", "--seed", "x", "--vary", VARY[0]], "--seed", "whole number >= 0"),
    (["--design", "sobl", "--vary", VARY[0]], "--design", "did you mean 'sobol'?"),
    (["--design", "sobol", "--vary", VARY[0]], "--samples", "power of 2"),
    (["--metric", "slip", "--vary", VARY[0]], "--metric", "not a metric"),
    ([], "--vary", "--vary is required"),
])
def test_bad_input_exits_2_with_one_line_naming_the_option(tmp_path, argv, option, expected):
    argv = argv if "--samples" in argv or "--seed" in argv else BASE + argv
    out = tmp_path / "study"
    status, stdout, stderr = cli("montecarlo", "slope-climb", *argv, "--out", out)
    lines = stderr.strip().splitlines()
    assert status == 2 and len(lines) == 1, stderr
    assert lines[0].startswith("terramech montecarlo: error: ") and option in lines[0] and expected in lines[0], \
        lines[0]
    assert "Traceback" not in stderr and stdout == ""
    assert not list(tmp_path.iterdir())  # no partial table


# ----------------------------------------------------------------------------- the example


def test_montecarlo_example_prints_the_stuck_probability(tmp_path, capsys):
    example = runpy.run_path(str(ROOT / "examples" / "montecarlo.py"), run_name="example")
    table = example["main"](tmp_path / "example", samples=40)
    lines = capsys.readouterr().out.strip().splitlines()
    s = table.summary
    assert lines[0] == "runs: 40 (Latin hypercube, seed 1)"
    assert lines[1].startswith(f"p(stuck): {s['p_stuck']:.3f}")
    assert lines[-1].startswith(f"matters most: {s['most_influential']}")
    assert s["most_influential"] == "terrain.segments.1.slope"   # the grade decides, within these ranges


def test_progress_bar_on_a_terminal_counts_runs(tmp_path):
    import fcntl
    import pty
    import struct
    import subprocess
    import sys
    import termios

    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))  # a 120-column terminal
    command = [sys.executable, "-m", "terramech", "montecarlo", "slope-climb", "--samples", "6", "--seed", "1",
               "--vary", VARY[0], "--out", str(tmp_path / "s"), "--no-plots", "--chunk-size", "2"]
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=follower, timeout=300)
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 65536)
        except OSError:  # the terminal closed
            break
        if not data:
            break
        chunks.append(data)
    os.close(leader)
    terminal = b"".join(chunks).decode(errors="replace")
    assert done.returncode == 0, terminal
    assert "terramech montecarlo" in terminal and "6/6" in terminal     # runs done of N
    assert "run/s" in terminal or "s/run" in terminal                      # the rate, from which the ETA
    assert "<" in terminal                                                 # elapsed<remaining


def test_ctrl_c_stops_the_workers_and_writes_nothing(tmp_path):
    import subprocess
    import sys
    import time

    out = tmp_path / "study"
    command = [sys.executable, "-m", "terramech", "montecarlo", "apollo15-traverse", "--samples", "3000", "--seed",
               "1", "--vary", "rover.mass=normal(697 kg, 30 kg)", "--workers", "2", "--out", str(out), "--quiet"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    time.sleep(8)  # the pool is up and running chunks (3000 runs take a minute or more on two cores)
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C on a terminal: the whole foreground process group
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert stderr.strip().splitlines() == [f"terramech montecarlo: interrupted; nothing written to {out}"]
    assert list(tmp_path.iterdir()) == []
    deadline = time.monotonic() + 20
    while True:  # no worker left behind in the group
        try:
            os.killpg(process.pid, 0)
        except ProcessLookupError:
            break
        assert time.monotonic() < deadline, "worker processes outlived the interrupted study"
        time.sleep(0.2)


def test_a_run_whose_state_goes_non_finite_is_reported_failed_and_the_others_are_kept(reference, monkeypatch):
    import terramech.run
    from terramech.errors import SimulationError

    real = terramech.run.run_batch
    reference_table = reference[1]
    bad_slope = reference_table["terrain.segments.1.slope [rad]"][3]

    def failing(runs, **kwargs):  # the kernel reports a non-finite state for the run of sample 3
        runs = list(runs)
        if any(c.terrain.segments[1].slope == bad_slope for c in runs):
            raise SimulationError("rover 'run 3': speed became non-finite at step 12 (t = 0.12 s)", step=12)
        return real(runs, **kwargs)

    monkeypatch.setattr(terramech.run, "run_batch", failing)
    table = campaign(None, workers=1, chunk_size=5)
    assert table["termination"][3] == "failed" and "non-finite" in table["note"][3]
    assert table["distance [m]"][3] is None
    others = [i for i in range(SAMPLES) if i != 3]
    # every other run of the chunk, rerun alone, gets its result: the same as in the reference table
    assert [table["distance [m]"][i] for i in others] == [reference_table["distance [m]"][i] for i in others]
    assert table.summary["termination_counts"]["failed"] == 1
