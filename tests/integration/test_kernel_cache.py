"""The compiled kernel's cache works when the installed package cannot be written to."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import terramech

SCRIPT = """
import terramech as tm
s = tm.run_scenario("apollo15-traverse", ['simulation.time_limit="2 s"'])["summary"]
print(s["termination"], s["distance"] > 0.0)
"""


def _make_read_only(root: Path) -> None:
    for path in [root, *root.rglob("*")]:
        mode = path.stat().st_mode
        path.chmod(mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def _without_write_override() -> list[str]:
    """A command prefix under which file permissions bind even for root (no CAP_DAC_OVERRIDE)."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("running as root without setpriv: a read-only directory cannot be made binding")
    return [setpriv, "--bounding-set", "-dac_override,-fowner", "--"]


def test_kernel_cache_falls_back_to_the_user_cache_when_the_package_is_read_only(tmp_path):
    package = Path(terramech.__file__).parent
    site = tmp_path / "site"
    shutil.copytree(package, site / "terramech", ignore=shutil.ignore_patterns("__pycache__"))
    _make_read_only(site)
    cache = tmp_path / "cache"
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env.update(PYTHONPATH=str(site), XDG_CACHE_HOME=str(cache), HOME=str(tmp_path), PYTHONDONTWRITEBYTECODE="1")
    try:
        done = subprocess.run([*_without_write_override(), sys.executable, "-c", SCRIPT], env=env,
                              capture_output=True, text=True, timeout=600)
    finally:
        for path in [site, *site.rglob("*")]:
            path.chmod(path.stat().st_mode | stat.S_IWUSR)   # let pytest clean up
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["time_limit", "True"]
    assert not list(site.rglob("*.nbi"))                       # nothing written beside the package
    assert list((cache / "numba").rglob("*.nbi"))       # the user-wide numba cache holds it
