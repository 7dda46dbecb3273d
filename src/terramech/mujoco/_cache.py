"""Keep the compiled host's on-disk cache from going stale.

numba keys a cached function by the time stamp of its own source file, but the host's
compiled step links in code of other modules (the wheel laws here and the planar kernel's
``terramech/sim/kernel.py``): an edit there would leave the cached step running the old
physics.  :func:`fresh` keeps a digest of every source the package's compiled code is made
of next to numba's cache and drops the package's cache files when it differs.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCES = (*sorted(HERE.glob("*.py")), HERE.parent / "sim" / "kernel.py")
STAMP = "terramech-mujoco.sources"


def digest() -> str:
    """SHA-256 of the sources the compiled host is made of."""
    h = hashlib.sha256()
    for path in SOURCES:
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def fresh(cache: Path = HERE / "__pycache__") -> bool:
    """Drop this package's numba cache if its sources changed; True if it was dropped."""
    now = digest()
    stamp = cache / STAMP
    try:
        if stamp.read_text(encoding="utf-8") == now:
            return False
    except OSError:
        pass
    try:
        for path in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(now, encoding="utf-8")
    except OSError:         # a read-only install: numba then caches elsewhere, written fresh by the install
        return False
    return True
