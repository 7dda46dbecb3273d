"""Running a study's runs: in chunks, on a local process pool, in-process or on a Dask cluster.

A study is a list of runs, each the study's resolved base config (TOML text) and the
overrides of its point.  The runs are split into chunks of consecutive runs; each chunk
is one :func:`terramech.run_batch` call and is keyed by its index, so results are put
back in run order whatever order chunks finish in, and a chunk that is run again (its
worker died) replaces its first result instead of adding to it.  Since every run of a
batch gets exactly the result it gets alone, the results are the same, bit for bit,
whatever the chunk size, the number of workers or where they run.

Where the chunks go:

* ``workers=1``: in this process, one after the other;
* ``workers=N`` (default: every core this process may use; a study of at most 16 runs
  runs in-process unless workers are asked for): a local process pool of N
  workers, started by ``forkserver`` where the platform has it (else ``spawn``): the
  server imports terramech and loads the compiled kernel from numba's on-disk cache
  once, and each worker is forked from it ready to run;
* ``scheduler=ADDRESS`` (or the ``TERRAMECH_SCHEDULER`` environment variable): the
  workers of a Dask distributed cluster (``pip install "terramech[dask]"``); terramech
  must be importable on them.

Inside a worker the kernel runs on one numba thread, so N workers use N cores.
"""

from __future__ import annotations

import copy
import math
import os
import time
import tomllib
from dataclasses import dataclass

from ..errors import TerramechError

__all__ = ["Chunk", "plan_chunks", "execute", "run_chunk", "default_workers", "WorkerLost", "SCHEDULER_ENV"]

SCHEDULER_ENV = "TERRAMECH_SCHEDULER"
SMALL_STUDY = 16
"""A study of at most this many runs runs in-process unless workers are asked for: a pool's start-up
(a fresh interpreter loading terramech and the compiled kernel, a few seconds) would cost more than it saves."""
POOL_RESTARTS = 3
"""How many times a local pool whose worker died is started again before the study gives up."""


class WorkerLost(TerramechError, RuntimeError):
    """Workers kept dying: the study stopped (nothing that looks complete is written)."""


@dataclass(frozen=True)
class Chunk:
    """Runs ``start`` to ``stop`` (exclusive) of a study, the ``index``-th chunk."""

    index: int
    start: int
    stop: int

    @property
    def size(self) -> int:
        return self.stop - self.start


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def default_chunk_size(runs: int, workers: int) -> int:
    """About four chunks a worker (for load balance and a moving progress bar), at most 64 runs each."""
    return max(1, min(64, math.ceil(runs / (4 * max(1, workers)))))


def plan_chunks(runs: int, chunk_size: int) -> list[Chunk]:
    """Consecutive chunks of at most ``chunk_size`` runs covering runs 0 to ``runs - 1``."""
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be >= 1, not {chunk_size}")
    return [Chunk(i, start, min(start + chunk_size, runs)) for i, start in enumerate(range(0, runs, chunk_size))]


# --------------------------------------------------------------------------- one chunk (runs in a worker)


def configs_of(base_toml: str, overrides_list, label: str = "study"):
    """Validated configs: the base config with each run's overrides applied."""
    from ..config import apply_overrides, validate

    base = tomllib.loads(base_toml)
    configs = []
    for i, overrides in enumerate(overrides_list):
        data = apply_overrides(copy.deepcopy(base), list(overrides), source=f"{label} run {i}")
        configs.append(validate(data, f"{label} run {i}"))
    return configs


def run_chunk(index: int, base_toml: str, overrides_list, threads: int | None = 1):
    """Run one chunk: ``(index, rows)``, a row of metrics (plain Python values) per run, in order.

    A run whose state goes non-finite is reported as ``termination = "failed"`` with the
    error in its ``note``; the chunk's other runs are unaffected.
    """
    from ..errors import SimulationError
    from ..run import run_batch
    from .results import metric_row

    previous = _set_threads(threads)
    try:
        configs = configs_of(base_toml, overrides_list)
        try:
            outcomes = run_batch(configs)
            return index, [metric_row(o["summary"]) for o in outcomes]
        except SimulationError:
            rows = []
            for config in configs:  # find the run that failed: each alone gives the same result as in the batch
                try:
                    rows.append(metric_row(run_batch([config])[0]["summary"]))
                except SimulationError as error:
                    rows.append(metric_row(None, note=str(error).replace("\n", " ")))
            return index, rows
    finally:
        _set_threads(previous)


def _set_threads(threads: int | None) -> int | None:
    """Set numba's thread count for this thread; returns the previous count (None: left alone)."""
    if threads is None:
        return None
    import numba

    previous = numba.get_num_threads()
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    return previous


def _init_worker(parent: int | None = None):
    """Pool worker start: Ctrl-C is the parent's to handle (it stops the pool); one numba thread.

    A worker starts no processes of its own; its default start method is set to fork so that
    the lock numba's threading layer creates is an unnamed one, and a worker the parent ends
    (Ctrl-C) leaves no named semaphore behind for the resource tracker to warn about.

    A worker writes nothing to the terminal (its stdout goes to the null device), and it ends
    itself within :data:`ORPHAN_CHECK` seconds once the study's process ``parent`` is gone (killed
    with SIGKILL, it cannot stop its pool): an orphaned worker would hold the terminal or the
    pipe the study's output goes to, and a pipeline (``terramech sweep ... | tee log``) would never end.
    """
    import multiprocessing
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    multiprocessing.set_start_method("fork", force=True)
    _set_threads(1)
    _detach_output()
    if parent is not None:
        _watch_parent(parent)


ORPHAN_CHECK = 0.5
"""Seconds between a pool worker's checks that the study's process is alive. [s]"""


def _detach_output():
    """Point this process's stdout at the null device (the pipe it inherited stays with the study's process)."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)
    except OSError:
        pass


def _alive(pid: int) -> bool:
    """Process ``pid`` runs: it exists, is ours, and is not a zombie (dead, not yet reaped by its own parent)."""
    try:
        os.kill(pid, 0)
    except OSError:   # gone, or another user's (the number reused)
        return False
    try:
        with open(f"/proc/{pid}/stat", "rb") as stat:
            state = stat.read().rpartition(b")")[2].split()[0]
    except (OSError, IndexError):   # no /proc (not Linux): kill() said it exists
        return True
    return state not in (b"Z", b"X")


def _watch_parent(parent: int):
    """A daemon thread that ends this process when process ``parent`` no longer exists."""
    import threading

    def watch():
        while True:
            time.sleep(ORPHAN_CHECK)
            if not _alive(parent):
                os._exit(1)

    threading.Thread(target=watch, name="terramech-orphan-check", daemon=True).start()


# --------------------------------------------------------------------------- the campaign


def execute(base_toml: str, overrides_list, *, workers: int | None = None, scheduler=None,
            chunk_size: int | None = None, progress=None, task=None) -> tuple[list[dict], dict]:
    """Run every run of a study; returns (rows in run order, how it ran).

    Parameters
    ----------
    base_toml : str
        The resolved base config (``terramech.config.resolved_toml``).
    overrides_list : list of list of str
        Each run's ``KEY=VALUE`` overrides.
    workers : int, optional
        Local pool size (default: every core, or this process alone for a study of at most
        :data:`SMALL_STUDY` runs); 1 runs in this process.  Ignored with a scheduler given here;
        given, it wins over ``$TERRAMECH_SCHEDULER``.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://host:8786``) or client; default ``$TERRAMECH_SCHEDULER``
        when no ``workers`` are given.  ``info["scheduler_from"]`` says which.
    chunk_size : int, optional
        Runs per chunk (one ``run_batch`` call each); default about four chunks a worker.
    progress : callable, optional
        Called as ``progress(runs_done, runs_total)`` at the start and whenever a chunk completes.
    task : callable, optional
        What runs one chunk, ``task(index, base_toml, overrides) -> (index, rows)``, a module-level
        function (it is pickled to workers); default :func:`run_chunk`.

    Returns
    -------
    rows : list of dict
        One per run, in order (see :func:`terramech.study.results.metric_row`).
    info : dict
        ``executor`` ("in-process", "pool" or "dask"), ``workers``, ``chunk_size``, ``chunks``,
        ``restarts`` (times a dead worker's chunks were run again), ``elapsed`` [s].
    """
    overrides_list = [list(o) for o in overrides_list]
    task = run_chunk if task is None else task
    total = len(overrides_list)
    # the environment's scheduler is a default: workers asked for (--workers 1) run here, not on it
    scheduler, source = scheduler_of(scheduler, environment=workers is None)
    started = time.perf_counter()
    client, own_client = None, False
    if scheduler is not None:
        client, own_client = _client(scheduler, source)
        workers = max(1, sum(client.nthreads().values()))
        executor = "dask"
        address = client.scheduler.address
    else:
        small = workers is None and total <= SMALL_STUDY
        workers = 1 if small else default_workers() if workers is None else int(workers)
        if workers < 1:
            raise ValueError(f"workers must be >= 1, not {workers}")
        executor = "in-process" if workers == 1 else "pool"
    size = chunk_size or default_chunk_size(total, workers)
    chunks = plan_chunks(total, size)
    if executor == "pool" and len(chunks) == 1:
        executor = "in-process"  # one chunk: a pool would only add its start-up
    results: dict[int, list] = {}
    done = [0]

    def store(index, rows):
        if index in results:  # a chunk run twice (its first worker was thought lost): keep one
            return
        if len(rows) != chunks[index].size:
            raise RuntimeError(f"chunk {index} returned {len(rows)} rows for {chunks[index].size} runs")
        results[index] = rows
        done[0] += len(rows)
        if progress is not None:
            progress(done[0], total)

    if progress is not None:
        progress(0, total)  # the bar shows at once, not after the first chunk
    restarts = 0
    try:
        if executor == "dask":
            _run_dask(client, chunks, base_toml, overrides_list, store, task)
        elif executor == "pool":
            restarts = _run_pool(chunks, base_toml, overrides_list, min(workers, len(chunks)), store, results, task)
        else:
            for chunk in chunks:
                store(*task(chunk.index, base_toml, overrides_list[chunk.start:chunk.stop], threads=1))
    finally:
        if own_client:
            client.close()
    rows = [row for chunk in chunks for row in results[chunk.index]]
    info = {"executor": executor, "workers": workers if executor != "in-process" else 1, "chunk_size": size,
            "chunks": len(chunks), "restarts": restarts, "elapsed": time.perf_counter() - started}
    if executor == "dask":
        info["scheduler"] = address
        info["scheduler_from"] = source
    return rows, info


def scheduler_of(scheduler, environment: bool = True) -> tuple[object, str | None]:
    """``(scheduler, where it came from)``: the argument (``"--scheduler"``), ``$TERRAMECH_SCHEDULER`` or none.

    An address is checked here (``tcp://host:port``, ``tls://``, ``inproc://`` or ``host:port``); an empty or
    malformed one is refused with where it came from, before any client starts (a Dask client given a bad
    address waits in its teardown for tens of seconds).
    """
    from ..errors import TerramechError

    if scheduler is None:
        text = os.environ.get(SCHEDULER_ENV) if environment else None
        if text is None or text.strip() == "":
            return None, None
        scheduler, source = text, f"${SCHEDULER_ENV}"
    else:
        source = "--scheduler"
    if not isinstance(scheduler, str):
        if type(scheduler).__name__ == "Client":
            return scheduler, "client"
        raise TerramechError(f"scheduler = {scheduler!r} ({type(scheduler).__name__}): expected a Dask scheduler "
                             "address such as tcp://host:8786 or a distributed.Client")
    import re

    address = scheduler.strip()
    unset = f"; unset {SCHEDULER_ENV} to run locally" if source.startswith("$") else ""
    match = re.fullmatch(r"(?:(tcp|tls|ucx|ws|wss)://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})", address)
    if not (match and 0 < int(match.group(3)) < 65536) and not re.fullmatch(r"inproc://\S+", address):
        raise TerramechError(f"{source} {scheduler!r} is not a Dask scheduler address; expected tcp://HOST:PORT, "
                             f"e.g. tcp://127.0.0.1:8786{unset}")
    return address, source


def _context():
    """The start method of pool workers: forkserver (with terramech preloaded) where available, else spawn.

    Not fork: a process that has run numba's threaded kernel must not be forked.
    """
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["terramech.study._preload"])
        return context
    return multiprocessing.get_context("spawn")


def _run_pool(chunks, base_toml, overrides_list, workers, store, results, task=run_chunk) -> int:
    """Run the chunks on a local process pool; a pool broken by a dead worker is started again."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    restarts = 0
    context = _context()
    while True:
        pending = [c for c in chunks if c.index not in results]
        if not pending:
            return restarts
        pool = ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=context,
                                   initializer=_init_worker, initargs=(os.getpid(),))
        try:
            futures = [pool.submit(task, c.index, base_toml, overrides_list[c.start:c.stop]) for c in pending]
            try:
                for future in as_completed(futures):
                    store(*future.result())
            except BrokenProcessPool:
                # a worker died (killed, out of memory): keep every chunk that finished, run the rest again
                for future in futures:
                    if future.done() and not future.cancelled() and future.exception() is None:
                        store(*future.result())
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise WorkerLost(f"pool workers died {restarts} times; {len(chunks) - len(results)} of "
                                     f"{len(chunks)} chunks not run") from None
                continue
        except BaseException:
            _stop(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _stop(pool):
    """Stop a pool at once (Ctrl-C, an error): cancel what is queued and end its workers."""
    # no public way to end running workers; taken before shutdown, which forgets them
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
    pool.shutdown(wait=True, cancel_futures=True)  # the pool, broken now, releases its queues and locks


CONNECT_TIMEOUT = 10.0
"""Seconds a study waits to reach a Dask scheduler before it says it cannot. [s]"""


def _client(scheduler, source="--scheduler"):
    """A Dask client for an address (ours to close) or the client given (the caller's)."""
    from ..errors import TerramechError

    where = f"{scheduler} (from {source}{f'; unset {SCHEDULER_ENV} to run locally' if source[:1] == '$' else ''})"
    try:
        from distributed import Client
    except ImportError:
        raise TerramechError(f'a Dask scheduler ({where}) needs the dask extra: pip install "terramech[dask]"') \
            from None
    if isinstance(scheduler, Client):
        return scheduler, False
    _probe(scheduler, where)
    try:
        return Client(str(scheduler), set_as_default=False, timeout=f"{CONNECT_TIMEOUT:g}s"), True
    except (OSError, TimeoutError, ValueError) as error:
        raise TerramechError(f"cannot reach the Dask scheduler at {where}: {error}") from None


def _probe(address: str, where: str) -> None:
    """Refuse at once a tcp scheduler nothing listens on (a Dask client would retry, then wait in its teardown)."""
    import socket

    from ..errors import TerramechError

    host_port = address.split("://", 1)[-1]
    if address.startswith(("inproc://", "ucx://")) or ":" not in host_port:
        return
    host, _, port = host_port.rpartition(":")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT):
            pass
    except OSError as error:
        raise TerramechError(f"cannot reach the Dask scheduler at {where}: {error.strerror or error}") from None


def _run_dask(client, chunks, base_toml, overrides_list, store, task=run_chunk):
    """Run the chunks as Dask tasks; the scheduler runs a lost worker's tasks again elsewhere."""
    import uuid

    from distributed import as_completed

    token = uuid.uuid4().hex[:12]
    base = client.scatter(base_toml, broadcast=True)
    futures = [client.submit(task, c.index, base, overrides_list[c.start:c.stop], key=f"terramech-chunk-{token}"
                             f"-{c.index}", pure=False, retries=POOL_RESTARTS) for c in chunks]
    try:
        for future in as_completed(futures, loop=client.loop):
            try:
                result = future.result()
            except Exception as error:
                if type(error).__name__ != "KilledWorker":
                    raise
                raise WorkerLost(f"Dask workers died running a chunk {POOL_RESTARTS + 1} times ({error})") from None
            store(*result)
    finally:
        client.cancel(futures)
