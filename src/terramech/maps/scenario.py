"""A scenario's ``[terrain]`` with ``site`` and ``route``: the site sampled along the driven route.

``[terrain] site = "site.toml"`` names the site file, ``route`` one route (a file, or
``{ name = "A", waypoints = [[x, y], ...] }``) or a list of them, ``drive`` the route a run
drives (default the first), ``spacing`` the profile's sample spacing (default 1 m) and
``field = { seed = S, realisation = I, spacing = "5 m" }`` a realisation of the site's
random soil fields (default: every class at its nominal values).  The fields are drawn
over the corridor of every route listed, so the routes of one scenario share their soil
where they share ground.  Sites, profiles and fields are cached in the process: a batch of
a thousand runs on one site reads it once.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from .errors import MapError

__all__ = ["terrain_of", "site_of", "routes_of", "profiles_of", "field_of", "DEFAULT_SPACING"]

DEFAULT_SPACING = 1.0
"""Sample spacing of a route profile when ``[terrain] spacing`` is not given. [m]"""


def _stamp(path: str) -> tuple:
    try:
        stat = Path(path).stat()
    except OSError:
        raise MapError("no such file", path=path) from None
    return path, stat.st_mtime_ns, stat.st_size


@lru_cache(maxsize=8)
def _site(path: str, mtime: int, size: int):
    from .grid import SiteMap

    return SiteMap.read(path)


def site_of(path: str):
    """The site of a site file (cached by the file's modification time and size)."""
    return _site(*_stamp(path))


@lru_cache(maxsize=64)
def _route_file(path: str, mtime: int, size: int, name):
    from .route import Route

    return Route.read(path, name=name)


def routes_of(terrain) -> list:
    """The :class:`Route` objects of a ``[terrain]`` section, named (``route 0`` where unnamed)."""
    from .route import Route

    out = []
    for i, spec in enumerate(terrain.route):
        name = spec.name or f"route {i}"
        if spec.file is not None:
            route = _route_file(*_stamp(spec.file), name)
        else:
            route = Route.from_points(spec.waypoints, name=name)
        out.append(route)
    return out


def _key(routes) -> tuple:
    return tuple((r.name, tuple(map(tuple, r.points.tolist())), str(r.source)) for r in routes)


@lru_cache(maxsize=16)
def _profiles(site_stamp, routes_key, spacing):
    from .route import Route

    site = _site(*site_stamp)
    return tuple(Route(points, name, source).profile(site, spacing) for name, points, source in routes_key)


def profiles_of(site_path: str, routes, spacing: float | None = None) -> tuple:
    """Profiles of ``routes`` on the site (cached)."""
    return _profiles(_stamp(site_path), _key(routes), float(spacing or DEFAULT_SPACING))


@lru_cache(maxsize=8)
def _field(site_stamp, routes_key, spacing, field_spacing):
    from .realise import RouteField

    return RouteField(_profiles(site_stamp, routes_key, spacing), field_spacing)


def field_of(site_path: str, routes, spacing: float | None, field_spacing: float):
    """The :class:`~terramech.maps.realise.RouteField` over ``routes`` (cached)."""
    return _field(_stamp(site_path), _key(routes), float(spacing or DEFAULT_SPACING), float(field_spacing))


@lru_cache(maxsize=4)
def _realisation(site_stamp, routes_key, spacing, field_spacing, seed, index):
    return _field(site_stamp, routes_key, spacing, field_spacing).values(seed, index)


def terrain_of(terrain):
    """The simulator's Terrain for a validated ``[terrain]`` with a site; a ParameterError naming the problem."""
    from ..errors import ParameterError

    try:
        routes = routes_of(terrain)
        names = [r.name for r in routes]
        index = names.index(terrain.drive) if terrain.drive is not None else 0
        spacing = float(terrain.spacing or DEFAULT_SPACING)
        stamp = _stamp(terrain.site)
        profiles = _profiles(stamp, _key(routes), spacing)
        values = None
        if terrain.field is not None:
            values = _realisation(stamp, _key(routes), spacing, float(terrain.field.spacing), terrain.field.seed,
                                  terrain.field.realisation)[index]
        return profiles[index].terrain(values)
    except MapError as error:
        raise ParameterError(str(error), field="site") from None
