"""terramech route: the risk of a route behaves, is reproducible anywhere, and is written safely."""

from __future__ import annotations

import copy
import json
import logging
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import tomli_w

from terramech.config import read_toml, scenario_path
from terramech.study.route import SlipCheck, route_study

SOFT = {"n": 1.2, "k_c": "1000 N/m^2.2", "k_phi": "80000 N/m^3.2", "cohesion": "50 Pa", "friction_angle": "24 deg",
        "unit_weight": "2470 N/m^3", "shear_modulus": "2.5 cm"}


def cli(*args, timeout=600):
    done = subprocess.run([sys.executable, "-m", "terramech", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)
    return done.returncode, done.stdout, done.stderr


def _scenario(folder, elevation, soil_class, classes, routes, spacing=1.0, origin=(0.0, 2.0)):
    folder.mkdir(parents=True, exist_ok=True)
    np.savez(folder / "site.npz", elevation=elevation, soil_class=soil_class)
    site = {"site": {"name": folder.name, "crs": "LOCAL", "synthetic": True},
            "grid": {"spacing": f"{spacing} m", "origin": [f"{origin[0]} m", f"{origin[1]} m"]},
            "layers": {"elevation": {"file": "site.npz", "array": "elevation", "units": "m"},
                       "soil_class": {"file": "site.npz", "array": "soil_class"}},
            "classes": classes}
    (folder / "site.toml").write_text(tomli_w.dumps(site))
    data = copy.deepcopy(read_toml(scenario_path("apollo15-traverse")))
    data["terrain"] = {"site": "site.toml", "route": routes}
    (folder / "scenario.toml").write_text(tomli_w.dumps(data))
    return folder / "scenario.toml"


@pytest.fixture(scope="module")
def climb(tmp_path_factory):
    """Flat hard soil to 300 m, a 15 deg climb in soft uncertain soil to 400 m (horizontal), flat hard to 1000 m."""
    x = np.arange(1001.0)
    rise = math.tan(math.radians(15.0))
    z = np.where(x < 300, 0.0, np.where(x <= 400, (x - 300) * rise, 100 * rise))
    classes = np.ones((5, 1001), np.int16)
    classes[:, 300:400] = 2       # pixels centred at 300 to 399 m: the soft soil spans 299.5 to 399.5 m
    soft = dict(SOFT, id=2, name="soft", uncertainty={
        "cohesion": {"distribution": "lognormal", "cov": 0.3, "correlation": "exponential", "length": "20 m"}})
    return _scenario(tmp_path_factory.mktemp("climb"), np.tile(z, (5, 1)), classes,
                     [{"id": 1, "name": "hard", "preset": "lunar-white-paper"}, soft],
                     [{"name": "climb", "waypoints": [[0, 0], [1000, 0]]}])


SAMPLES = 30


@pytest.fixture(scope="module")
def climb_study(climb, tmp_path_factory):
    out = tmp_path_factory.mktemp("climb-out") / "study"
    return route_study(str(climb), samples=SAMPLES, seed=1, out=out, workers=1), out


def test_risk_is_on_the_soft_climb_and_nowhere_else(climb_study):
    study, out = climb_study
    seg = study.segments
    assert seg["route"] == ["climb"] * 10 and seg["start [m]"][3] == 300.0 and seg["end [m]"][3] == 400.0
    assert seg["p_stuck"][3] >= 0.9                                  # the issue's >= 0.9 on the climb
    for k in (0, 1, 2):                                               # and <= 0.01 where runs were before it
        assert seg["runs"][k] == SAMPLES and seg["p_stuck"][k] <= 0.01
    for k in range(4, 10):                                            # after it: runs that passed, none stuck
        assert seg["stuck_runs"][k] == 0 and (seg["runs"][k] == 0 or seg["p_stuck"][k] <= 0.01)
    # no stuck run in 30: the exact two-sided 95 % upper bound 1 - 0.025^(1/30) = 0.1158
    assert math.isclose(seg["p_stuck_high"][0], 1 - 0.025 ** (1 / 30), rel_tol=1e-12) and seg["p_stuck_low"][0] == 0
    route = study.summary["routes"][0]
    # the route's P(stuck) is counted from the runs: every stuck run is in the climb segment
    assert route["stuck_runs"] == seg["stuck_runs"][3] and route["p_stuck"] == seg["stuck_runs"][3] / SAMPLES
    assert math.isclose(seg["max_slope [deg]"][3], 15.0, abs_tol=1e-9)    # the ramp, sampled exactly
    header = (out / "segments.csv").read_text().splitlines()[0].split(",")
    for column in ("route", "segment", "start [m]", "end [m]", "runs", "stuck_runs", "p_stuck", "p_stuck_low",
                   "p_stuck_high", "max_cross_slope [deg]", "energy_median [J]"):
        assert column in header
    summary = json.loads((out / "summary.json").read_text())
    assert {"samples", "seed", "routes"} <= set(summary) and summary["samples"] == SAMPLES
    assert {"name", "length", "p_stuck", "p_stuck_interval", "energy_per_distance_percentiles",
            "duration_percentiles", "energy_cvar95", "stuck_segments"} <= set(summary["routes"][0])
    assert (out / "risk-map.png").stat().st_size > 10_000 and (out / "along-track.png").stat().st_size > 10_000


def test_segment_energy_is_the_energy_spent_in_the_segment(climb_study):
    study, _ = climb_study
    seg = study.segments
    # the flat hard segments before the climb cost the same per metre: 100 m each
    e = seg["energy_median [J]"]
    assert e[0] > 0 and abs(e[1] - e[2]) / e[1] < 0.02   # the same soil, slope and speed (the start is in e[0])
    runs = study.runs
    # energy to the stuck point is at least that of the three segments before it
    assert min(v for v, t in zip(runs["energy [J]"], runs["termination"]) if t == "stuck") > e[1] + e[2]


@pytest.fixture(scope="module")
def incline(tmp_path_factory):
    """A 6 deg incline in one uncertain soil; two routes 30 m apart (the field's length is 40 m)."""
    x = np.arange(0, 502.0, 2.0)
    z = np.tile(x * math.tan(math.radians(6.0)), (40, 1))
    soil = {"id": 1, "name": "uncertain", "preset": "lunar-white-paper", "uncertainty": {
        "cohesion": {"distribution": "lognormal", "cov": 0.6, "correlation": "exponential", "length": "40 m"}}}
    return _scenario(tmp_path_factory.mktemp("incline"), z, np.ones(z.shape, np.int16), [soil],
                     [{"name": "A", "waypoints": [[1, 0], [401, 0]]},
                      {"name": "B", "waypoints": [[1, -30], [401, -30]]}],
                     spacing=2.0, origin=(0.0, 10.0))


def test_common_random_numbers_narrow_the_interval_on_the_difference(incline, tmp_path):
    n = 40
    paired = route_study(str(incline), samples=n, seed=3, workers=1)
    (comparison,) = paired.summary["comparison"]
    low, high = comparison["p_stuck_difference_interval"]
    # the same routes as independent studies (different seeds): Wald interval of a difference of two
    # independent proportions, 2 * 1.96 * sqrt(pA (1 - pA) / n + pB (1 - pB) / n)
    a = route_study(str(incline), samples=n, seed=4, workers=1, routes=[_route_file(tmp_path, "A", 0)])
    b = route_study(str(incline), samples=n, seed=5, workers=1, routes=[_route_file(tmp_path, "B", -30)])
    pa, pb = a.summary["routes"][0]["p_stuck"], b.summary["routes"][0]["p_stuck"]
    assert 0.1 < pa < 0.9 and 0.1 < pb < 0.9       # neither certain: a difference can be measured
    independent = 2 * 1.96 * math.sqrt(pa * (1 - pa) / n + pb * (1 - pb) / n)
    assert high - low < independent


def _route_file(folder, name, y):
    path = folder / f"{name}.csv"
    path.write_text(f"x [m],y [m]\n1,{y}\n401,{y}\n")
    return path


def test_a_slip_check_halts_runs_before_they_stick(climb, climb_study):
    study = route_study(str(climb), samples=4, seed=1, workers=1, slip_check=SlipCheck(2.0, 0.5))
    runs = study.runs
    assert runs["termination"] == ["halted"] * 4
    # the same realisations as the unchecked study (a realisation depends only on seed and index): each run
    # halts on the soft climb's foot (soft from 299.5 m), before the point where it got stuck without the check
    stuck = climb_study[0].runs["stuck_position [m]"][:4]
    for halt, at in zip(runs["halt_position [m]"], stuck):
        assert 299.5 - 2.29 < halt < at      # the front axle (2.29 m ahead) on the soft soil, the rear not stuck yet
    assert study.summary["routes"][0]["p_stuck"] == 0.0 and study.summary["routes"][0]["halted_runs"] == 4
    assert study.segments["halted_runs"][2] + study.segments["halted_runs"][3] == 4


# ----------------------------------------------------------------------------- the same result anywhere


@pytest.fixture(scope="module")
def reference(incline, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "study"
    route_study(str(incline), samples=6, seed=2, out=out, workers=1, plots=False)
    return out


@pytest.mark.parametrize("workers, chunk_size", [(2, 1), (2, 5)])
def test_pool_gives_byte_identical_segments(incline, reference, tmp_path, workers, chunk_size):
    route_study(str(incline), samples=6, seed=2, out=tmp_path / "s", workers=workers, chunk_size=chunk_size,
                plots=False)
    for name in ("segments.csv", "runs.csv"):
        assert (tmp_path / "s" / name).read_bytes() == (reference / name).read_bytes()


def test_dask_local_cluster_gives_byte_identical_segments(incline, reference, tmp_path):
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=logging.CRITICAL) as cluster:
        study = route_study(str(incline), samples=6, seed=2, out=tmp_path / "s", scheduler=cluster.scheduler_address,
                            chunk_size=4, plots=False)
    assert study.summary["execution"]["executor"] == "dask"
    assert (tmp_path / "s" / "segments.csv").read_bytes() == (reference / "segments.csv").read_bytes()


def test_a_killed_pool_worker_loses_no_run(incline, reference, tmp_path):
    import multiprocessing

    killed = []
    others = {p.pid for p in multiprocessing.active_children()}

    def kill_one_worker(done, total):
        if done and not killed:
            victim = next(p for p in multiprocessing.active_children() if p.pid not in others)
            os.kill(victim.pid, signal.SIGKILL)
            killed.append(victim.pid)

    study = route_study(str(incline), samples=6, seed=2, out=tmp_path / "s", workers=2, chunk_size=2, plots=False,
                        progress=kill_one_worker)
    assert killed and study.summary["execution"]["restarts"] >= 1
    assert (tmp_path / "s" / "segments.csv").read_bytes() == (reference / "segments.csv").read_bytes()


# ----------------------------------------------------------------------------- the command and its safety


def test_the_built_in_south_pole_route_runs_and_draws_its_map(tmp_path):
    status, stdout, stderr = cli("route", "south-pole-route", "--samples", 3, "--seed", 1, "--workers", 1,
                                 "--out", tmp_path / "sp", "--quiet")
    assert status == 0, stderr
    assert "SYNTHETIC" in stdout and "direct" in stdout and "detour" in stdout
    summary = json.loads((tmp_path / "sp" / "summary.json").read_text())
    assert [r["name"] for r in summary["routes"]] == ["direct", "detour"] and summary["synthetic_site"] is True
    assert summary["comparison"][0]["routes"] == ["direct", "detour"]
    assert (tmp_path / "sp" / "risk-map.png").is_file() and (tmp_path / "sp" / "along-track.png").is_file()


@pytest.mark.parametrize("route, expected", [
    ("off.csv", r"off.csv \[route\]: route 'off' leaves the map"),
    ("bad.geojson", r"bad.geojson \[geometry.type\]: the route must be a GeoJSON LineString"),
    ("cols.csv", r"cols.csv \[x \[m\]\]: no column 'x \[m\]'"),
])
def test_bad_routes_exit_2_with_one_line_and_write_nothing(incline, tmp_path, route, expected):
    import re

    (tmp_path / "off.csv").write_text("x [m],y [m]\n1,0\n900,0\n")
    (tmp_path / "bad.geojson").write_text(json.dumps({"type": "Point", "coordinates": [1, 0]}))
    (tmp_path / "cols.csv").write_text("east,north\n1,0\n2,0\n")
    status, _, stderr = cli("route", incline, "--samples", 2, "--seed", 1, "--route", tmp_path / route,
                            "--out", tmp_path / "out")
    assert status == 2
    assert len(stderr.strip().splitlines()) == 1 and re.search(expected, stderr), stderr
    assert not (tmp_path / "out").exists()


def test_a_bad_site_exits_2_naming_the_file_and_key(incline, tmp_path):
    site = incline.parent / "site.toml"
    text = site.read_text()
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "site.npz").write_bytes((incline.parent / "site.npz").read_bytes())
    (broken / "site.toml").write_text(text.replace('units = "m"', ""))
    (broken / "scenario.toml").write_text(incline.read_text())
    status, _, stderr = cli("route", broken / "scenario.toml", "--samples", 2, "--seed", 1, "--out", tmp_path / "o")
    assert status == 2 and len(stderr.strip().splitlines()) == 1
    assert "site.toml [layers.elevation]: elevation has no unit" in stderr
    assert not (tmp_path / "o").exists()


def test_an_interrupted_study_leaves_the_earlier_one_and_a_second_study_is_refused(incline, tmp_path):
    out = tmp_path / "study"
    route_study(str(incline), samples=2, seed=1, out=out, workers=1, plots=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    process = subprocess.Popen([sys.executable, "-m", "terramech", "route", str(incline), "--samples", "2000",
                                "--seed", "1", "--workers", "2", "--out", str(out), "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        children = Path(f"/proc/{process.pid}/task/{process.pid}/children")
        # the long study holds --out, and its pool is running (a child process): it is past its imports
        while not ((tmp_path / ".study.lock").exists() and children.read_text().split()):
            assert time.monotonic() < deadline and process.poll() is None
            time.sleep(0.2)
        time.sleep(2.0)
        status, _, stderr = cli("route", incline, "--samples", 2, "--seed", 9, "--out", out, "--quiet")
        assert status == 2 and "another terramech route study is writing there now" in stderr
    finally:
        os.killpg(process.pid, signal.SIGINT)
        _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before       # the earlier study, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == [".study.lock", "study"]   # no partial directory left


def test_vary_inputs_are_drawn_per_sample_and_shared_by_the_routes(incline):
    study = route_study(str(incline), samples=3, seed=1, workers=1, vary=["rover.mass=normal(697 kg, 30 kg)"],
                        plots=False)
    masses = study.runs["rover.mass [kg]"]
    assert masses[0] == masses[1] and masses[2] == masses[3] and masses[0] != masses[2]   # sample-major, A then B
    assert study.summary["keys"][0]["key"] == "rover.mass"
    field = study.summary["field"]
    assert field["uncertain"] == {"1": ["cohesion"]} and 0.0 <= field["negative_fraction"] <= 1e-10
    assert math.isclose(abs(field["frame_angle_deg"]), 0.0, abs_tol=1e-6) or \
        math.isclose(abs(field["frame_angle_deg"]), 180.0, abs_tol=1e-6)   # the routes run east: the frame too
