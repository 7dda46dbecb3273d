"""What keeps a study from losing what is at its ``--out``: one study at a time, and only a study of its kind replaced.

:func:`study_lock` is held by a study from before its first run until its directory is
in place.  It is an exclusive ``flock`` on a hidden sibling file ``.NAME.lock`` (beside
``NAME``, holding the owner's process id), taken without waiting: a second study given
the same ``--out`` while the first runs is refused at once, with the first one's
process id, instead of both reporting success and one result vanishing.  The lock is the
kernel's, so a study that is killed releases it; the file it leaves is reused.

:func:`check_study_kind` refuses to replace a study of another kind (a sweep over a
Monte Carlo study, or back; a route study over either) or a damaged one: the earlier
study stays, and the message says how to keep both.

Every study command (``sweep``, ``montecarlo`` and any other built on
:func:`terramech.study.campaign.run_study`) goes through both.
"""

from __future__ import annotations

import json
import os
from contextlib import contextmanager
from pathlib import Path

from ..errors import TerramechError

__all__ = ["StudyBusy", "study_lock", "check_study_kind", "study_kind"]


class StudyBusy(TerramechError):
    """Another study is writing the same results directory."""


def _lock_path(out: Path) -> Path:
    return out.parent / f".{out.name}.lock"


@contextmanager
def study_lock(out):
    """Hold the study lock of results directory ``out`` (see the module docstring); StudyBusy if taken."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock (the rename still refuses to mix two results)
        yield
        return
    out = Path(out)
    created = _make_parents(out.parent)
    try:
        with _locked(out, fcntl):
            yield
    finally:
        for folder in reversed(created):   # a study that failed leaves no empty directories behind
            try:
                folder.rmdir()
            except OSError:
                break


def _make_parents(folder: Path) -> list[Path]:
    missing = []
    while not folder.exists() and folder != folder.parent:
        missing.append(folder)
        folder = folder.parent
    created = []
    for part in reversed(missing):
        part.mkdir()
        created.append(part)
    return created


@contextmanager
def _locked(out: Path, fcntl):
    path = _lock_path(out)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _read_owner(fd)
            os.close(fd)
            raise StudyBusy(f"{out}: another study{owner} is writing this results directory; wait for it to end, "
                            "or choose another --out") from None
        except OSError:  # a file system without flock: go on without (the rename refuses to mix results)
            os.close(fd)
            yield
            return
        # the holder before us may have removed the file after we opened it: lock the file at the path
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        try:
            os.unlink(path)
        except OSError:
            pass
        os.close(fd)   # releases the lock


def _read_owner(fd: int) -> str:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return ""
    return f" (process {text})" if text.isdigit() else ""


def study_kind(out) -> str | None:
    """The ``study`` of the summary.json at ``out`` ("sweep", "montecarlo", ...); None if there is none.

    Raises TerramechError for a summary.json that is not a study's (damaged, or of a run).
    """
    summary = Path(out) / "summary.json"
    if not summary.is_file():
        return None
    try:
        document = json.loads(summary.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        document = None
    kind = document.get("study") if isinstance(document, dict) else None
    if not isinstance(kind, str):
        raise TerramechError(f"{out} holds a damaged study (its summary.json names no study kind); a new study "
                             "does not replace it: delete it first, or choose another --out")
    return kind


def check_study_kind(out, kind: str) -> None:
    """Refuse to replace a study of another kind than ``kind`` at ``out``."""
    found = study_kind(out)
    if found is not None and found != kind:
        raise TerramechError(f"{out} holds a {found} study; a {kind} does not replace it: choose another --out, "
                             f"or delete {out} first")
