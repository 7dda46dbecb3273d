"""``terramech sweep`` and ``terramech.sweep``: the grid, the table, the plots, bad input, atomic output.

Every point of a sweep is a run of its own: the expected metrics of a point come from
``terramech.run_scenario`` with the point's override, a separate path through config
loading (the scenario file, not the resolved base config the study sends its workers).
"""

from __future__ import annotations

import contextlib
import csv
import functools
import io
import json
import math
import runpy
from pathlib import Path

import pytest

import terramech as tm
from terramech.cli import main
from terramech.study.results import METRICS, column_title

ROOT = Path(__file__).resolve().parents[2]
DIAMETERS = [0.6, 0.8, 1.0, 1.2]  # "0.6 m:1.2 m:4": step (1.2 - 0.6) / 3 = 0.2 m
SHORT = ["--set", 'simulation.time_limit="20 s"']  # 2000 steps of 10 ms: the grid machinery, not the physics


def cli(*argv):
    """``terramech ARGV``: (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def read_runs(path):
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def number(text):
    return None if text == "" else float(text)


@pytest.fixture(scope="module")
def diameter_sweep(tmp_path_factory):
    """The four-point diameter sweep of the default scenario, full length, through the CLI (local pool)."""
    out = tmp_path_factory.mktemp("sweep") / "diameter"
    status, stdout, stderr = cli("sweep", "apollo15-traverse", "--vary", "rover.wheel.diameter=0.6 m:1.2 m:4",
                                 "--out", out, "--quiet")
    assert status == 0, stderr
    return out, stdout, stderr


def test_diameter_sweep_writes_one_row_per_point_with_units_in_the_header(diameter_sweep):
    out, stdout, _ = diameter_sweep
    rows = read_runs(out / "runs.csv")
    header = list(rows[0])
    assert header[:2] == ["run", "rover.wheel.diameter [m]"]
    for name in ("termination", "distance [m]", "energy_per_distance [J/m]", "mean_slip [-]", "max_sinkage [m]",
                 "regime_fraction.roll [-]", "regime_fraction.stall [-]", "regime_fraction.slip [-]",
                 "regime_fraction.spin [-]"):
        assert name in header
    assert [float(r["rover.wheel.diameter [m]"]) for r in rows] == DIAMETERS
    assert [r["run"] for r in rows] == ["0", "1", "2", "3"]
    assert "4 runs" in stdout.splitlines()[-1]


def test_each_point_is_the_run_of_its_override_alone(diameter_sweep):
    out, _, _ = diameter_sweep
    rows = read_runs(out / "runs.csv")
    for row, d in zip(rows, DIAMETERS):
        alone = tm.run_scenario("apollo15-traverse", [f'rover.wheel.diameter="{d} m"'])["summary"]
        assert row["termination"] == alone["termination"]
        for name, unit in METRICS.items():
            if unit is None:
                continue
            head, _, tail = name.partition(".")
            expected = alone[head][tail] if tail else alone[head]
            # exact: the study runs the same kernel on the same config, and writes floats by repr
            assert number(row[column_title(name, unit)]) == (None if expected is None else float(expected)), name


def test_diameter_sweep_summary_and_plots(diameter_sweep):
    out, _, _ = diameter_sweep
    summary = json.loads((out / "summary.json").read_text())
    assert summary["study"] == "sweep" and summary["runs"] == 4
    assert summary["keys"][0]["key"] == "rover.wheel.diameter" and summary["keys"][0]["unit"] == "m"
    assert summary["keys"][0]["values"] == DIAMETERS
    rows = read_runs(out / "runs.csv")
    energies = [float(r["energy_per_distance [J/m]"]) for r in rows]
    assert summary["metrics"]["energy_per_distance"]["min"] == min(energies)
    assert summary["metrics"]["energy_per_distance"]["min_run"] == energies.index(min(energies))
    for metric in ("energy_per_distance", "mean_slip", "max_sinkage", "distance"):
        assert (out / f"{metric}.png").stat().st_size > 1000
    assert sorted(summary["plots"]) == sorted(f"{m}.png" for m in ("energy_per_distance", "mean_slip",
                                                                   "max_sinkage", "distance"))
    assert (out / "config.toml").is_file() and (out / "runs.parquet").is_file()


def test_parquet_holds_the_csv_table(diameter_sweep):
    pq = pytest.importorskip("pyarrow.parquet")
    out, _, _ = diameter_sweep
    table = pq.read_table(out / "runs.parquet").to_pydict()
    rows = read_runs(out / "runs.csv")
    assert list(table) == list(rows[0])
    assert table["rover.wheel.diameter [m]"] == DIAMETERS
    assert table["energy_per_distance [J/m]"] == [float(r["energy_per_distance [J/m]"]) for r in rows]


def test_range_in_other_units_and_angles():
    table = tm.sweep("apollo15-traverse", ['terrain.soil.0.friction_angle=30 deg:40 deg:3'], overrides=SHORT[1:],
                     workers=1)
    # 30, 35, 40 deg in radians: pi / 6, 7 pi / 36, 2 pi / 9
    assert table["terrain.soil.0.friction_angle [rad]"] == pytest.approx(
        [math.pi / 6, 7 * math.pi / 36, 2 * math.pi / 9], rel=1e-15)  # pint's deg factor is pi / 180 to 1 ulp
    table = tm.sweep("apollo15-traverse", {"rover.wheel.width": "20 cm:30 cm:2"}, overrides=SHORT[1:], workers=1)
    assert table["rover.wheel.width [m]"] == pytest.approx([0.2, 0.3], rel=1e-15)  # cm -> m by pint, to 1 ulp


def test_two_keys_give_the_full_grid_first_key_slowest_and_heat_maps(tmp_path):
    table = tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.7 m:0.9 m:2", "rover.mass=600 kg:800 kg:3"],
                     overrides=[SHORT[1]], out=tmp_path / "grid", workers=2, chunk_size=2)
    assert table["rover.wheel.diameter [m]"] == [0.7, 0.7, 0.7, 0.9, 0.9, 0.9]
    assert table["rover.mass [kg]"] == [600.0, 700.0, 800.0] * 2
    assert table.summary["grid"] == [2, 3]
    assert (tmp_path / "grid" / "energy_per_distance.png").stat().st_size > 1000
    frame = table.to_pandas()
    assert frame.shape == (6, 1 + 2 + len(METRICS))  # run, two keys, the metrics
    # a heavier rover on the same wheel sinks deeper: sinkage grows with load (eq. 8, z ~ W^(2/3) for n = 1)
    sinkage = frame["max_sinkage [m]"].to_numpy().reshape(2, 3)
    assert (sinkage[:, 1:] > sinkage[:, :-1]).all()


def test_integer_key_only_whole_values():
    # the base scenario must be valid on its own: grousers 1 cm high need a grouser count there too
    table = tm.sweep("apollo15-traverse", ["rover.wheel.grouser_count=8:16:3"],
                     overrides=[SHORT[1], 'rover.wheel.grouser_height="1 cm"', "rover.wheel.grouser_count=8"],
                     workers=1)
    assert table["rover.wheel.grouser_count [-]"] == [8, 12, 16]
    status, _, err = cli("sweep", "--vary", "rover.wheel.grouser_count=0:16:4", *SHORT)
    assert status == 2 and "whole number" in err and "--vary rover.wheel.grouser_count" in err


@pytest.mark.parametrize("vary, expected", [
    ("rover.wheel.diameter=0.6 m:1.2 m", "START:STOP:COUNT"),
    ("rover.wheel.diameter=0.6 m:1.2 m:4:5", "START:STOP:COUNT"),
    ("rover.wheel.diameter=0.6 m:1.2 m:0", "COUNT '0' must be a positive whole number"),
    ("rover.wheel.diameter=0.6 m:1.2 m:2.5", "COUNT '2.5' must be a positive whole number"),
    ("rover.wheel.diameter=0.6 m:1.2 m:x", "COUNT 'x'"),
    ("rover.wheel.diameter=:1.2 m:4", "START is empty"),
    ("rover.wheel.diameter=0.6 s:1.2 s:4", "wrong unit"),
    ("rover.wheel.diameter=0.6:1.2:4", "has no unit"),
    ("rover.wheel.diamter=0.6 m:1.2 m:4", "did you mean 'diameter'?"),
    ("rover.whel.diameter=0.6 m:1.2 m:4", "did you mean 'wheel'?"),
    ("terrain.soil.3.friction_angle=30 deg:40 deg:3", "is a list of 1"),
    ("rover.wheel=0.6 m:1.2 m:4", "is a table"),
    ("rover.name=0.6 m:1.2 m:4", "is not a number"),
    ("rover.wheel.diameter", "expected KEY=START:STOP:COUNT"),
    ("rover.wheel.grouser_height=0 m:2 cm:3", "point 1 (rover.wheel.grouser_height = 0.01 m) is not a valid config"),
    ("rover.wheel.diameter=0 m:1.2 m:4", "point 0 (rover.wheel.diameter = 0 m) is not a valid config"),
])
def test_bad_range_or_key_exits_2_with_one_line_naming_the_option(tmp_path, vary, expected):
    out = tmp_path / "study"
    status, stdout, stderr = cli("sweep", "--vary", vary, "--out", out, *SHORT)
    assert status == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("terramech sweep: error: --vary"), stderr
    assert expected in lines[0]
    assert "Traceback" not in stderr and stdout == ""
    assert not out.exists() and not list(tmp_path.iterdir())  # nothing that looks like a table


@pytest.mark.parametrize("argv, expected", [
    ([], "--vary is required"),
    (["--vary", "rover.wheel.diameter=0.6 m:1.2 m:2", "--workers", "0"], "--workers '0'"),
    (["--vary", "rover.wheel.diameter=0.6 m:1.2 m:2", "--chunk-size", "x"], "--chunk-size 'x'"),
    (["--vary", "rover.wheel.diameter=0.6 m:1.2 m:2", "--metric", "energy_per_distanse"],
     "did you mean 'energy_per_distance'"),
    (["--vary", "rover.wheel.diameter=0.6 m:1.2 m:2", "--vary", "rover.wheel.diameter=1 m:2 m:2"], "given twice"),
])
def test_bad_options_exit_2(tmp_path, argv, expected):
    status, _, stderr = cli("sweep", *argv, "--out", tmp_path / "s", *SHORT)
    assert status == 2 and len(stderr.strip().splitlines()) == 1 and expected in stderr, stderr
    assert not (tmp_path / "s").exists()


def test_an_interrupted_sweep_leaves_nothing_that_looks_complete(tmp_path):
    out = tmp_path / "study"

    def interrupt(done, total):
        if 0 < done < total:  # Ctrl-C after the first point ran
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.6 m:1.2 m:4"], overrides=[SHORT[1]], out=out,
                 workers=1, chunk_size=1, progress=interrupt)
    assert list(tmp_path.iterdir()) == []
    # an earlier result survives an interrupted study of the same name, untouched
    tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.6 m:1.2 m:2"], overrides=[SHORT[1]], out=out, workers=1)
    before = (out / "runs.csv").read_bytes()
    with pytest.raises(KeyboardInterrupt):
        tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.6 m:1.2 m:4"], overrides=[SHORT[1]], out=out,
                 workers=1, chunk_size=1, progress=interrupt)
    assert (out / "runs.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study"]


def test_refuses_to_replace_a_directory_that_is_not_a_study(tmp_path):
    (tmp_path / "project").mkdir()
    (tmp_path / "project" / "notes.txt").write_text("mine")
    status, _, stderr = cli("sweep", "--vary", "rover.wheel.diameter=0.6 m:1.2 m:2", "--out", tmp_path / "project",
                            *SHORT)
    assert status == 2 and "is not a terramech study" in stderr
    assert (tmp_path / "project" / "notes.txt").read_text() == "mine"


def test_sweep_replay_reruns_a_row(tmp_path):
    out = tmp_path / "s"
    tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.7 m:0.9 m:3"], overrides=[SHORT[1]], out=out, workers=1)
    status, stdout, stderr = cli("sweep", "--replay", out, 2, "--out", tmp_path / "row2", "--no-plots")
    assert status == 0, stderr
    replayed = json.loads((tmp_path / "row2" / "summary.json").read_text())
    row = read_runs(out / "runs.csv")[2]
    assert replayed["distance"] == float(row["distance [m]"])  # exact: same config, same kernel
    assert "rover.wheel.diameter=\"0.9 m\"" in stdout


def test_progress_is_runs_done_of_total():
    calls = []
    tm.sweep("apollo15-traverse", ["rover.wheel.diameter=0.6 m:1.2 m:5"], overrides=[SHORT[1]], workers=1,
             chunk_size=2, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(0, 5), (2, 5), (4, 5), (5, 5)]  # the start, then chunks of 2, 2 and 1 runs


def test_sweep_example_prints_the_table_and_the_best_diameter(tmp_path, capsys):
    example = runpy.run_path(str(ROOT / "examples" / "sweep.py"), run_name="example")
    table = example["main"](tmp_path / "example")
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split()[:2] == ["rover.wheel.diameter", "[m]"]
    assert len(lines) == 1 + 4 + 1                      # header, four diameters, the conclusion
    energies = table["energy_per_distance [J/m]"]
    best = DIAMETERS[energies.index(min(energies))]
    assert lines[-1].startswith("least energy per distance") and f"D = {best:.3g} m" in lines[-1]
    assert (tmp_path / "example" / "runs.csv").is_file()


@functools.cache
def _generators():
    return runpy.run_path(str(ROOT / "docs" / "generators_study.py"), run_name="generators_study")


@pytest.mark.parametrize("page", ["cli-sweep.md", "cli-montecarlo.md"])
def test_generated_regions_of_the_study_pages_are_current(page):
    generators = _generators()
    text = (ROOT / "docs" / page).read_text(encoding="utf-8")
    regions = generators["regions"](text)
    assert regions, f"{page} has no generated region"
    for name, body in regions.items():
        assert body == generators["GENERATORS"][name](), f"{page} region {name} is stale: " \
                                                          "run python docs/generators_study.py --write"
    for image in ("study-sweep-energy_per_distance.png", "study-sweep-mean_slip.png", "study-sweep-heatmap.png",
                  "study-montecarlo-histograms.png", "study-montecarlo-sensitivity.png"):
        assert (ROOT / "docs" / "img" / image).stat().st_size > 1000


def test_a_list_the_scenario_does_not_have(tmp_path):
    import re

    from terramech.config import scenario_path

    text = scenario_path("apollo15-traverse").read_text(encoding="utf-8")
    text = re.sub(r"segments = \[.*?\n\]", 'profile = [["0 m", "0 m"], ["100 m", "0 m"]]', text, flags=re.DOTALL)
    scenario = tmp_path / "flat.toml"
    scenario.write_text(text, encoding="utf-8")
    status, _, stderr = cli("sweep", scenario, "--vary", "terrain.segments.0.length=10 m:20 m:2", "--out",
                            tmp_path / "s")
    assert status == 2 and "this scenario has no [terrain.segments] list" in stderr, stderr
