"""The result records' own behaviour: their repr, pandas, the check of a results directory before a run,
and the config overrides that switch the wheel model."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from terramech.config import apply_overrides
from terramech.errors import MissingDependencyError, ResultError
from terramech.sim.results import RunResult, check_writable
from terramech.sim.simulation import BatchResult


def test_a_run_results_repr_names_its_place_end_distance_duration_and_size():
    result = RunResult(path=Path("runs/a"), summary={"termination": "completed", "distance": 12.5, "duration": 3.25},
                       config={}, timeseries={"time": np.zeros(4), "speed": np.ones(4)})
    assert repr(result) == "RunResult('runs/a', completed, distance=12.5 m, duration=3.25 s, 2 columns x 4 rows)"
    empty = RunResult(path=Path("b"), summary={}, config={})
    assert repr(empty) == "RunResult('b', None, distance=0 m, duration=0 s, 0 columns x 0 rows)"


def test_a_run_result_as_a_dataframe_or_the_way_to_get_pandas(monkeypatch):
    result = RunResult(path=Path("a"), summary={}, config={}, timeseries={"time": np.array([0.1, 0.2])})
    frame = result.to_pandas()
    assert list(frame.columns) == ["time"] and frame["time"].tolist() == [0.1, 0.2]
    monkeypatch.setitem(sys.modules, "pandas", None)          # import fails as without pandas
    with pytest.raises(MissingDependencyError) as caught:
        result.to_pandas()
    assert str(caught.value) == ('RunResult.to_pandas needs pandas, which is not installed; '
                                 'pip install "terramech[pandas]"')


def batch(names, rows):
    ends = ["completed", "stuck", "time_limit", "stuck"][:len(names)]
    timeseries = {"time": np.zeros((rows, len(names)))} if rows else {}
    return BatchResult(names=names, wheel_names=[], termination=ends, summary=[], timeseries=timeseries)


def test_a_batch_results_repr_shows_three_rovers_and_counts_the_rest():
    assert repr(batch(["a", "b", "c", "d"], 3)) == \
        "BatchResult(a: completed, b: stuck, c: time_limit, ... (4 rovers); 3 recorded rows)"
    assert repr(batch(["a", "b", "c"], 0)) == "BatchResult(a: completed, b: stuck, c: time_limit; 0 recorded rows)"


def test_check_writable_refuses_what_names_no_directory(tmp_path):
    with pytest.raises(ResultError, match="^the results directory is an empty path; give a directory name$"):
        check_writable("")
    with pytest.raises(ResultError) as caught:
        check_writable(tmp_path / "..")
    assert str(caught.value).startswith(f"{tmp_path / '..'} names no directory of its own; give a directory "
                                        f"name such as {tmp_path / '..'}/run")


def test_check_writable_creates_nothing_it_leaves_behind(tmp_path):
    out = tmp_path / "a" / "b" / "run"
    check_writable(out)
    assert list(tmp_path.iterdir()) == []        # the missing parents made for the probe are removed again
    (tmp_path / "file").write_text("x", encoding="utf-8")
    with pytest.raises(ResultError) as caught:
        check_writable(tmp_path / "file" / "deeper" / "run")
    assert str(caught.value).startswith(f"cannot write {tmp_path / 'file' / 'deeper' / 'run'}: ")
    assert f"{tmp_path / 'file'} is a file, not a directory" in str(caught.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_switching_the_wheel_model_drops_the_options_of_the_model_left():
    paper = {"model": {"wheel": "white-paper", "bulldozing": True}}
    assert apply_overrides(paper, ['model.wheel="wong-reece"']) == {"model": {"wheel": "wong-reece"}}
    wong = {"model": {"wheel": "wong-reece", "a0": 0.4, "a1": 0.3, "rear_angle": "0 deg",
                      "sinkage_exponent_slope": 0.0, "lyasko": True, "grouser_factor": 1.0}}
    assert apply_overrides(wong, ['model.wheel="white-paper"']) == {"model": {"wheel": "white-paper"}}
    # the same model again keeps its options; an option set after the switch stays
    same = {"model": {"wheel": "wong-reece", "a0": 0.4}}
    assert apply_overrides(same, ['model.wheel="wong-reece"']) == {"model": {"wheel": "wong-reece", "a0": 0.4}}
    later = {"model": {"wheel": "white-paper", "bulldozing": False}}
    assert apply_overrides(later, ['model.wheel="wong-reece"', "model.a0=0.5"]) == \
        {"model": {"wheel": "wong-reece", "a0": 0.5}}
