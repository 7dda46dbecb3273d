"""Results you can trust: concurrent writers, damaged directories, and the result objects.

Eight processes writing the same results directory at once must take turns: every one
succeeds, one complete result stays, and no hidden ``.NAME.old-*`` or ``.NAME.partial-*``
is left.  ``load_result`` must refuse, with :class:`~terramech.errors.ResultError` naming
the file, every kind of damage: a cut-off last row, an empty timeseries, a summary of
``{}``, a missing or unparsable file, a leftover hidden directory.
"""

from __future__ import annotations

import json
import multiprocessing
import shutil
import sys

import pytest

import terramech
from terramech.errors import MissingDependencyError, ResultError, TerramechError
from terramech.run import run_scenario
from terramech.sim import results

SHORT = ['simulation.time_limit="2 s"', 'simulation.time_step="20 ms"']  # 100 steps


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("trust") / "result"
    outcome = run_scenario("apollo15-traverse", SHORT, out, plots=False)
    return outcome, out


@pytest.fixture
def copy(written, tmp_path):
    """A fresh copy of the complete result, to damage."""
    _, out = written
    target = tmp_path / "result"
    shutil.copytree(out, target)
    return target


# ----------------------------------------------------------------------------- concurrent writers

def _writer(out, summary, result, config_toml, name, barrier, failures):
    barrier.wait(timeout=60)  # all eight start writing at once
    try:
        results.write_run(out, summary, result, config_toml, scenario_name=name)
    except BaseException as error:  # reported to the test, which fails on any
        failures.put(f"{name}: {type(error).__name__}: {error}")
        raise


def _write_concurrently(out, written, count):
    """``count`` processes write ``out`` at once; returns their names (every one must succeed)."""
    outcome, source = written
    context = multiprocessing.get_context("fork")
    barrier, failures = context.Barrier(count), context.Queue()
    config_toml = (source / "config.toml").read_text(encoding="utf-8")
    names = [f"writer-{i}" for i in range(count)]
    workers = [context.Process(target=_writer, args=(out, outcome["summary"], outcome["result"], config_toml, name,
                                                     barrier, failures)) for name in names]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    codes = [worker.exitcode for worker in workers]
    problems = [failures.get(timeout=5) for code in codes if code != 0]
    assert codes == [0] * count, problems
    return names


@pytest.mark.skipif(sys.platform != "linux", reason="fork start method and flock: Linux")
def test_eight_concurrent_writers_take_turns(written, tmp_path):
    out = tmp_path / "result"
    names = _write_concurrently(out, written, 8)  # every writer succeeded
    loaded = terramech.load_result(out)
    assert loaded.summary["scenario"] in names
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]  # no .result.old-* / .partial-*


@pytest.mark.skipif(sys.platform != "linux", reason="fork start method and flock: Linux")
def test_concurrent_writers_over_an_earlier_result(written, copy):
    names = _write_concurrently(copy, written, 8)
    assert terramech.load_result(copy).summary["scenario"] in names
    assert sorted(p.name for p in copy.parent.iterdir()) == ["result"]


# ----------------------------------------------------------------------------- damaged directories

def damage(path, name, change):
    file = path / name
    file.write_bytes(change(file.read_bytes()))


def refused(path, *needles):
    with pytest.raises(ResultError) as info:
        terramech.load_result(path)
    message = str(info.value)
    for needle in needles:
        assert needle in message, message
    assert isinstance(info.value, TerramechError) and isinstance(info.value, ValueError)
    return message


def test_the_complete_copy_loads(copy):
    assert terramech.load_result(copy).summary["duration"] == pytest.approx(2.0, rel=1e-12)  # 100 x 20 ms


def test_cut_off_last_row(copy):
    # a write cut short: the last line loses its end (here: all but its first 40 bytes)
    def cut(data):
        head, _, last = data.rstrip(b"\n").rpartition(b"\n")
        return head + b"\n" + last[:40]
    damage(copy, "timeseries.csv", cut)
    refused(copy, "timeseries.csv", "damaged")


def test_short_row_in_the_middle(copy):
    lines = (copy / "timeseries.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    lines[5] = ",".join(lines[5].split(",")[:7]) + "\n"  # row 5 keeps 7 of its 43 columns
    (copy / "timeseries.csv").write_text("".join(lines), encoding="utf-8")
    refused(copy, "timeseries.csv", "row 5 has 7 of 43 columns")


def test_empty_timeseries(copy):
    damage(copy, "timeseries.csv", lambda data: b"")
    refused(copy, "timeseries.csv", "empty")


def test_header_only_timeseries(copy):
    damage(copy, "timeseries.csv", lambda data: data.split(b"\n", 1)[0] + b"\n")
    refused(copy, "timeseries.csv", "no rows")


def test_a_number_that_is_not_one(copy):
    lines = (copy / "timeseries.csv").read_text(encoding="utf-8").splitlines(keepends=True)
    cells = lines[2].split(",")
    cells[3] = "fast"
    lines[2] = ",".join(cells)
    (copy / "timeseries.csv").write_text("".join(lines), encoding="utf-8")
    refused(copy, "column 'speed' row 2 holds 'fast'")


def test_missing_timeseries(copy):
    (copy / "timeseries.csv").unlink()
    refused(copy, "timeseries.csv: missing")


@pytest.mark.parametrize("text, needle", [
    ("{}", "missing the keys termination, distance"),
    ("[]", "holds a list"),
    ('{"termination": "completed"', "not valid JSON"),
    ("", "not valid JSON"),
])
def test_damaged_summary(copy, text, needle):
    (copy / "summary.json").write_text(text, encoding="utf-8")
    refused(copy, "summary.json", needle)


def test_summary_value_of_the_wrong_type(copy):
    summary = json.loads((copy / "summary.json").read_text(encoding="utf-8"))
    summary["distance"] = "12 m"
    summary["safe_load_exceeded"] = 1.5
    (copy / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    refused(copy, "summary.json", "distance (a finite number)", "safe_load_exceeded (a whole number)")


def test_missing_or_damaged_config(copy):
    (copy / "config.toml").write_text("[rover\n", encoding="utf-8")
    refused(copy, "config.toml", "not valid TOML")
    (copy / "config.toml").unlink()
    refused(copy, "config.toml: missing")


@pytest.mark.parametrize("prefix", [".result.old-", ".result.partial-"])
def test_hidden_leftover_is_refused_even_if_complete(copy, prefix):
    # a complete copy under a writer's temporary name (left by a kill): not a result
    leftover = copy.parent / f"{prefix}x1y2z3"
    copy.rename(leftover)
    refused(leftover, str(leftover), "temporary directory")


def test_not_a_directory(tmp_path):
    refused(tmp_path / "nothing", "no such directory")


# ----------------------------------------------------------------------------- the result objects

def test_run_result_repr_is_one_short_line(written):
    _, out = written
    text = repr(terramech.load_result(out))
    assert "\n" not in text and len(text) < 200, text
    # 100 steps, a row every 10th (the scenario's record_every = 10): 10 rows; 7 + 4 wheels x 9 = 43 columns
    assert text.startswith(f"RunResult({str(out)!r}, time_limit, ") and "43 columns x 10 rows" in text


def test_batch_result_repr_is_one_short_line(written):
    outcome, _ = written
    text = repr(outcome["result"])
    (name,) = outcome["result"].names  # the run's label, as the batch names it
    assert text == f"BatchResult({name}: time_limit; 10 recorded rows)"  # 10 rows, as above


def test_to_pandas_without_pandas_says_how_to_install(written, monkeypatch):
    _, out = written
    loaded = terramech.load_result(out)
    monkeypatch.setitem(sys.modules, "pandas", None)  # makes "import pandas" raise ImportError
    with pytest.raises(MissingDependencyError, match=r'pip install "terramech\[pandas\]"') as info:
        loaded.to_pandas()
    assert isinstance(info.value, ImportError) and isinstance(info.value, TerramechError)


def test_check_writable_refuses_an_empty_path():
    with pytest.raises(ResultError, match="empty path"):
        results.check_writable("")


def test_four_terramech_runs_into_one_out(tmp_path):
    # the whole command, four at once (0.2 s of simulated time each): all succeed, one result stays.
    # Four, not eight: each process spends ~3 s of CPU importing, and eight writers are tested above.
    import os
    import subprocess

    out = tmp_path / "result"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    runs = [subprocess.Popen([sys.executable, "-m", "terramech", "run", "--quiet", "--no-plots", "--out", str(out),
                              "--set", 'simulation.time_limit="0.2 s"', "--set", f'scenario.name="writer-{i}"'],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env) for i in range(4)]
    errors = [run.communicate(timeout=300)[1] for run in runs]
    assert [run.returncode for run in runs] == [0] * 4, errors
    assert terramech.load_result(out).summary["scenario"] in {f"writer-{i}" for i in range(4)}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]


@pytest.mark.parametrize("out", ["", "sub/.."])
def test_write_run_refuses_a_path_without_a_name(written, tmp_path, monkeypatch, out):
    outcome, _ = written
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ResultError, match="names no results directory of its own"):
        results.write_run(out, outcome["summary"], outcome["result"], "")
    assert list(tmp_path.iterdir()) == []
