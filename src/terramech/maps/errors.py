"""The error of a map, a route or a site file that cannot be used as given."""

from __future__ import annotations

from ..errors import TerramechError

__all__ = ["MapError"]


class MapError(TerramechError, ValueError):
    """A site map, layer, class table or route is unusable: the message names the file, the key and the fix.

    ``path`` is the file (or ``"arrays"`` for a map made in Python), ``key`` the layer or
    setting at fault (``"layers.elevation"``, ``"route"``).
    """

    def __init__(self, message: str, *, path=None, key: str | None = None):
        self.path = path
        self.key = key
        where = f"{path}" if path is not None else ""
        if key:
            where = f"{where} [{key}]" if where else f"[{key}]"
        super().__init__(f"{where}: {message}" if where else message)
