"""Imported once by the forkserver of a study's process pool: terramech and its compiled kernel.

Every pool worker is forked from that server, so none imports the package or loads the
kernel from numba's cache again.  The warm-up runs one step of the default scenario on
the serial kernel (no numba threads are started, so forking stays safe).
"""

from __future__ import annotations


def _warm_up() -> None:
    try:
        from ..run import run_batch

        run_batch([("apollo15-traverse", ['simulation.time_limit="0.02 s"'])])
    except Exception:  # noqa: BLE001 - a worker that finds no warm kernel compiles or loads it itself
        pass


_warm_up()
