"""Results directories: written atomically, loaded back in one call.

A run writes into a hidden ``.NAME.partial-XXXX`` sibling and renames it when every file
is complete; an interrupt or a kill must never leave a directory that looks complete,
and an earlier result at the same place is replaced only by a complete new one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

import terramech
from terramech import TerramechError
from terramech.run import run_scenario
from terramech.sim import results
from terramech.sim.torques import REGIMES

SHORT = ['simulation.time_limit="5 s"', 'simulation.time_step="20 ms"']


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A short run written to disk without plots: (outcome of run_scenario, its directory)."""
    out = tmp_path_factory.mktemp("io") / "result"
    outcome = run_scenario("downhill-brakes", SHORT, out, plots=False)
    return outcome, out


def hidden(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


# ----------------------------------------------------------------------------- loading


def test_load_result_is_exported_at_the_top_level():
    assert terramech.load_result is results.load_result
    assert terramech.run_scenario is run_scenario


def test_load_result_gives_summary_config_and_arrays(written):
    outcome, out = written
    loaded = terramech.load_result(out)
    assert loaded.path == out
    assert loaded.summary == json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert loaded.summary["distance"] == outcome["summary"]["distance"]   # JSON round-trips floats exactly
    assert loaded.config["scenario"]["name"] == "downhill-brakes"
    assert loaded.config["simulation"]["time_step"] == "0.02 s"
    rows = outcome["result"].timeseries["time"].shape[0]
    for name, column in loaded.timeseries.items():
        assert isinstance(column, np.ndarray) and column.shape == (rows,), name
        assert column.dtype.kind == "U" if name.endswith(".regime") else column.dtype == np.float64, name
    assert loaded["speed"] is loaded.timeseries["speed"]
    assert loaded.units["speed"] == "m/s" and loaded.units["axle1_left.sinkage"] == "m"
    assert set(loaded["axle1_left.regime"]) <= set(REGIMES)


def test_loaded_timeseries_matches_the_run(written):
    outcome, out = written
    loaded = terramech.load_result(out)
    ts = outcome["result"].timeseries
    wheels = outcome["result"].wheel_names
    # the CSV holds 10 significant digits (%.10g): the rounding is at most half a unit of the
    # 10th digit, 5e-10 relative for a value whose leading digit is 1 (the worst case)
    np.testing.assert_allclose(loaded["speed"], ts["speed"][:, 0], rtol=5e-10)
    for w, wheel in enumerate(wheels):
        np.testing.assert_allclose(loaded[f"{wheel}.normal_load"], ts["normal_load"][:, 0, w], rtol=5e-10)
        np.testing.assert_allclose(loaded[f"{wheel}.slip"], ts["slip"][:, 0, w], rtol=5e-10)
        assert list(loaded[f"{wheel}.regime"]) == [REGIMES[c] for c in ts["regime"][:, 0, w]]


def test_to_pandas_has_the_same_columns(written):
    _, out = written
    loaded = terramech.load_result(out)
    frame = loaded.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == list(loaded.timeseries)
    assert len(frame) == len(loaded["time"])
    np.testing.assert_array_equal(frame["position"].to_numpy(), loaded["position"])


def test_load_result_refuses_an_incomplete_directory(tmp_path):
    (tmp_path / "config.toml").write_text("", encoding="utf-8")
    with pytest.raises(TerramechError, match="is not a complete terramech result"):
        terramech.load_result(tmp_path)


# ----------------------------------------------------------------------------- atomic writes


def interrupt_plots(monkeypatch):
    def ctrl_c(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("terramech.plotting.rover.plot_profile", ctrl_c)


def test_interrupt_while_writing_leaves_nothing(monkeypatch, tmp_path):
    interrupt_plots(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        run_scenario("apollo15-traverse", SHORT, tmp_path / "result")
    assert list(tmp_path.iterdir()) == []  # neither the result nor a partial directory


def test_interrupt_keeps_the_earlier_result(monkeypatch, tmp_path):
    out = tmp_path / "result"
    run_scenario("apollo15-traverse", SHORT, out, plots=False)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    interrupt_plots(monkeypatch)
    with pytest.raises(KeyboardInterrupt):
        run_scenario("apollo15-traverse", [*SHORT, 'simulation.time_limit="2 s"'], out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert hidden(tmp_path) == []


def test_a_complete_new_result_replaces_the_old_one(tmp_path):
    out = tmp_path / "result"
    run_scenario("apollo15-traverse", SHORT, out, plots=False)
    run_scenario("apollo15-traverse", [*SHORT, 'simulation.time_limit="2 s"'], out, plots=False)
    assert terramech.load_result(out).summary["duration"] == pytest.approx(2.0, rel=1e-12)  # 100 steps of 0.02 s
    assert hidden(tmp_path) == []


def test_interrupt_at_the_final_rename_restores_the_earlier_result(monkeypatch, tmp_path):
    out = tmp_path / "result"
    run_scenario("apollo15-traverse", SHORT, out, plots=False)
    before = (out / "summary.json").read_bytes()
    real_replace = os.replace

    def replace(src, dst):
        if str(src).startswith(str(tmp_path / ".result.partial-")):
            raise KeyboardInterrupt  # the moment between moving the old result away and the new one in
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        run_scenario("apollo15-traverse", SHORT, out, plots=False)
    assert (out / "summary.json").read_bytes() == before
    assert hidden(tmp_path) == []


def test_a_killed_run_leaves_no_complete_looking_directory(tmp_path):
    # SIGKILL while the plots are drawn: no cleanup runs at all
    script = textwrap.dedent(f"""
        import os, signal
        import terramech.plotting.rover as plots
        from terramech.run import run_scenario

        def die(*args, **kwargs):
            os.kill(os.getpid(), signal.SIGKILL)

        plots.plot_profile = die
        run_scenario("apollo15-traverse", {SHORT!r}, {str(tmp_path / "result")!r})
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == -9, done.stderr
    assert not (tmp_path / "result").exists()
    (leftover,) = tmp_path.iterdir()
    assert leftover.name.startswith(".result.partial-")
    assert not (leftover / "summary.json").exists()  # written last, so a leftover is never complete
    with pytest.raises(TerramechError):
        terramech.load_result(leftover)


def test_write_run_refuses_to_replace_a_file(written, tmp_path):
    outcome, _ = written
    target = tmp_path / "result"
    target.write_text("precious", encoding="utf-8")
    with pytest.raises(TerramechError, match="exists and is not a plain directory"):
        results.write_run(target, outcome["summary"], outcome["result"], "")
    assert target.read_text(encoding="utf-8") == "precious"
    assert hidden(tmp_path) == []
