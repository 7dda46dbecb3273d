"""Ctrl-C (SIGINT) and SIGTERM at every phase of ``terramech run``: a clean stop, nothing that looks complete.

Each case runs ``terramech run`` in a subprocess whose script sends the signal to its own
process (``os.kill``, a real signal through the kernel) at one moment: while the
scenario is read (start-up), at the simulator's first progress report (mid-run), as
the results directory is written, inside the CSV formatting loop, and at the final
rename.  Sending it from inside makes the moment exact; a timer from outside could land
anywhere on a busy machine.  Expected: exit 128 + signal number (130, 143), one line on
stderr, no traceback, and no results directory or hidden ``.partial-*`` / ``.old-*``
left -- except at the final rename, where the signal is held until the complete result
is in place and the message says so.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import types
from pathlib import Path

import numpy as np
import pytest

from terramech.sim import results
from terramech.sim.simulation import ROVER_CHANNELS, WHEEL_CHANNELS

SHORT = ["--set", 'simulation.time_limit="2 s"', "--set", 'simulation.time_step="20 ms"']  # 100 steps

HOOKS = textwrap.dedent("""
    import os, signal, sys
    import numpy as np
    import terramech.cli.run as cli_run
    import terramech.config as config
    import terramech.sim.results as results

    SIG, PHASE = getattr(signal, sys.argv[1]), sys.argv[2]

    def fire():
        os.kill(os.getpid(), SIG)

    if PHASE == "start-up":          # while the scenario file is read and validated
        real_load = config.load_scenario
        def load_scenario(*args, **kwargs):
            fire()
            return real_load(*args, **kwargs)
        config.load_scenario = load_scenario
    elif PHASE == "mid-run":         # at the simulator's first progress report
        real_run = cli_run.run_scenario
        def run_scenario(*args, progress=None, **kwargs):
            def report(fraction):
                progress(fraction)
                fire()
            return real_run(*args, progress=report, **kwargs)
        cli_run.run_scenario = run_scenario
    elif PHASE == "writing":         # config.toml written, the timeseries about to be
        real_csv = results.timeseries_csv
        def timeseries_csv(*args, **kwargs):
            fire()
            return real_csv(*args, **kwargs)
        results.timeseries_csv = timeseries_csv
    elif PHASE == "formatting":      # inside the loop that formats the numbers
        class Column(np.ndarray):
            def tolist(self):
                fire()
                return np.asarray(self).tolist()
        real_columns = results._columns
        def columns(*args, **kwargs):
            cols = real_columns(*args, **kwargs)
            name, unit, values = cols[3]
            cols[3] = (name, unit, np.asarray(values, dtype=float).view(Column))
            return cols
        results._columns = columns
    elif PHASE == "rename":          # just before the complete result is renamed into place
        real_replace = os.replace
        def replace(src, dst):
            if ".partial-" in str(src):
                fire()
            return real_replace(src, dst)
        os.replace = replace

    from terramech.cli import main
    sys.exit(main(sys.argv[3:]))
""")

PHASES = ("start-up", "mid-run", "writing", "formatting", "rename")


def run_with_signal(tmp_path, signame, phase, out):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    argv = ["run", "--out", str(out), "--quiet", "--no-plots", *SHORT]
    return subprocess.run([sys.executable, "-c", HOOKS, signame, phase, *argv], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path, env=env)


@pytest.mark.parametrize("phase", PHASES)
@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_signal_at_every_phase(tmp_path, signame, phase):
    out = tmp_path / "result"
    done = run_with_signal(tmp_path, signame, phase, out)
    signum = getattr(signal, signame)
    assert done.returncode == 128 + signum, done.stderr   # 130 for SIGINT, 143 for SIGTERM
    assert done.stdout == "" and "Traceback" not in done.stderr
    what = "interrupted" if signame == "SIGINT" else "stopped by SIGTERM"
    if phase == "rename":
        # held back until the rename is done: the result is complete, and said to be
        assert done.stderr == f"terramech run: {what}; the results were complete and are in {out}\n"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]
        assert results.load_result(out).summary["duration"] == pytest.approx(2.0, rel=1e-12)  # 100 x 20 ms
    else:
        assert done.stderr == f"terramech run: {what}; nothing written to {out}\n"
        assert list(tmp_path.iterdir()) == []   # no result, no .result.partial-*


@pytest.fixture(scope="module")
def earlier(tmp_path_factory):
    """A complete earlier result, to be left untouched by interrupted runs."""
    folder = tmp_path_factory.mktemp("earlier")
    done = subprocess.run([sys.executable, "-m", "terramech", "run", "--out", str(folder / "result"), "--quiet",
                           "--no-plots", *SHORT, "--set", 'simulation.time_limit="1 s"'],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert done.returncode == 0, done.stderr
    return {p.name: p.read_bytes() for p in (folder / "result").iterdir()}


@pytest.mark.parametrize("phase", ["writing", "formatting"])
def test_sigterm_while_writing_keeps_the_earlier_result(tmp_path, earlier, phase):
    out = tmp_path / "result"
    out.mkdir()
    for name, data in earlier.items():
        (out / name).write_bytes(data)
    done = run_with_signal(tmp_path, "SIGTERM", phase, out)
    assert done.returncode == 143, done.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == earlier
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result"]


def synthetic_result(rows: int, wheels: int = 4):
    """A recorded run of ``rows`` rows (random channels), shaped as the simulator records one rover."""
    rng = np.random.default_rng(1)
    ts = {name: rng.random((rows, 1)) for name in ROVER_CHANNELS}
    ts.update({name: rng.random((rows, 1, wheels)) for name in WHEEL_CHANNELS})
    ts["regime"] = np.zeros((rows, 1, wheels), dtype=np.int8)
    return types.SimpleNamespace(timeseries=ts, units={**ROVER_CHANNELS, **WHEEL_CHANNELS},
                                 wheel_names=[f"w{i}" for i in range(wheels)], terrain=None)


class Stop(KeyboardInterrupt):
    pass


def test_ctrl_c_from_outside_during_formatting_is_not_swallowed(tmp_path):
    # 100 000 rows x 43 columns take about a second to format; a SIGINT from another thread after
    # 0.1 s must stop it with KeyboardInterrupt and leave no directory behind.
    result = synthetic_result(100_000)
    armed = threading.Event()
    armed.set()

    def handler(signum, frame):
        if armed.is_set():
            raise Stop

    previous = signal.signal(signal.SIGINT, handler)
    timer = threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT))
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            results.write_run(tmp_path / "result", {"termination": "completed"}, result, "")
    finally:
        armed.clear()
        timer.cancel()
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert list(tmp_path.iterdir()) == []


def test_formatted_csv_is_what_percent_g_gives():
    # the Python loop that replaced np.char.mod("%.10g", ...) must write the same text
    result = synthetic_result(3, wheels=2)
    text = results.timeseries_csv(result)
    header, first, *_ = text.splitlines()
    assert header.startswith("time [s],position [m],elevation [m],speed [m/s]")
    assert first.split(",")[3] == "%.10g" % result.timeseries["speed"][0, 0]  # noqa: UP031 - the CSV's printf format
    assert first.split(",")[-1] == "roll"  # regime code 0


def test_sigint_ignored_by_the_parent_stays_ignored(tmp_path):
    # a shell starts a background job with SIGINT ignored; the run must keep ignoring it (POSIX
    # convention, as Python itself does) and finish, while SIGTERM would still stop it
    script = "import signal, sys\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\n" + HOOKS.replace(
        "import os, signal, sys\n", "import os\n", 1)
    out = tmp_path / "result"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run([sys.executable, "-c", script, "SIGINT", "mid-run", "run", "--out", str(out), "--quiet",
                           "--no-plots", *SHORT], capture_output=True, text=True, timeout=120, cwd=tmp_path, env=env)
    assert done.returncode == 0, done.stderr
    assert results.load_result(out).summary["duration"] == pytest.approx(2.0, rel=1e-12)  # 100 x 20 ms, complete


def _wait_until_numpy_is_loaded(process, timeout=60.0):
    """Return once the process has numpy's compiled core mapped (its /proc maps), or it has ended."""
    import time

    maps = Path(f"/proc/{process.pid}/maps")
    end = time.monotonic() + timeout
    while time.monotonic() < end and process.poll() is None:
        try:
            if "_multiarray_umath" in maps.read_text():
                return
        except OSError:
            return
        time.sleep(0.002)


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs /proc to see when numpy is loaded")
@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_a_signal_while_the_package_imports_ends_the_command_quietly(tmp_path, signame):
    # python -m terramech: a signal during the package's imports (numpy, pydantic: a few tenths of a second)
    # or just after them ends with one line and 130 / 143, no traceback, nothing written.  The interpreter's
    # own start-up comes before any terramech code and can take far longer on a loaded machine than on an idle
    # one, so the signal is sent once numpy's extension is mapped into the process (terramech imports numpy
    # after installing its guard), then after a little more, when the imports are further along or done and the
    # command's own modules load (the guard stays until terramech.cli.main takes over).
    import time

    signum = getattr(signal, signame)
    for delay in (0.0, 0.06, 0.15, 0.3):
        out = tmp_path / f"run-{delay}"
        process = subprocess.Popen([sys.executable, "-m", "terramech", "run", "--no-plots", "--quiet", "--out",
                                    str(out)], stderr=subprocess.PIPE, text=True,
                                   env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
        _wait_until_numpy_is_loaded(process)
        time.sleep(delay)
        process.send_signal(signum)
        err = process.communicate(timeout=120)[1]
        if process.returncode == 0:
            continue                                   # the whole run was faster than the delay
        assert process.returncode == 128 + signum, (delay, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, (delay, err)
        assert not out.exists()
