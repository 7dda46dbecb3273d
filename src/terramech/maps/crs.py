"""Coordinate systems through pyproj (the ``maps`` extra): checking a projected system, its scale factor.

Only this module and the GeoTIFF reader import pyproj or rasterio.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .errors import MapError

__all__ = ["check_projected", "scale_factor", "to_lonlat", "require", "POLAR_STEREOGRAPHIC", "LOCAL"]

LOCAL = "LOCAL"
"""The coordinate system of a map in a local frame: metres east and north of an arbitrary origin, no projection."""

POLAR_STEREOGRAPHIC = {"IAU_2015:30135": (-1.0, 1737400.0), "IAU_2015:30130": (1.0, 1737400.0)}
"""The Moon's IAU 2015 polar stereographic systems (south, north; sphere of 1737.4 km, scale 1 at the pole).

Without pyproj these are handled in closed form (J. P. Snyder, Map Projections - A Working
Manual, USGS PP 1395 (1987), eqs. 21-1 to 21-4 for the sphere): a point at distance ``r``
from the pole has colatitude ``2 atan(r / 2R)`` and scale factor ``k = 1 + r^2 / (4 R^2)``;
so a site in them needs no extra.  With pyproj installed, pyproj is used.
"""


def _pyproj_or_none():
    try:
        import pyproj
    except ImportError:
        return None
    return pyproj

REPROJECT_HINT = ("reproject it to a projected system in metres first, e.g. for a lunar south-polar site "
                  "`gdalwarp -t_srs IAU_2015:30135 -r bilinear -tr 5 5 in.tif out.tif` (polar stereographic)")


def require(what: str):
    """pyproj, or a MapError with the pip command."""
    try:
        import pyproj
    except ImportError:
        raise MapError(f"{what} needs pyproj: pip install \"terramech[maps]\" (or use crs = \"LOCAL\" with "
                       ".npz layers)", key="crs") from None
    return pyproj


@lru_cache(maxsize=32)
def _crs(text: str):
    pyproj = require(f"the coordinate system {text!r}")
    try:
        return pyproj.CRS.from_user_input(text)
    except pyproj.exceptions.CRSError as error:
        raise MapError(f"unknown coordinate system {text!r} ({error}); give an authority code such as "
                       "\"IAU_2015:30135\" or \"EPSG:32633\", WKT, or \"LOCAL\"", key="crs") from None


def check_projected(text: str, source) -> str:
    """``text`` if it names a projected system in metres; a MapError naming the fix otherwise."""
    if text in POLAR_STEREOGRAPHIC and _pyproj_or_none() is None:
        return text
    crs = _crs(text)
    if crs.is_geographic:
        raise MapError(f"the coordinate system {text!r} is geographic (longitude/latitude, degrees): the grid "
                       f"must be in metres; {REPROJECT_HINT}", path=source, key="crs")
    if not crs.is_projected:
        raise MapError(f"the coordinate system {text!r} is not a projected system in metres; {REPROJECT_HINT}",
                       path=source, key="crs")
    units = {axis.unit_name for axis in crs.axis_info}
    if units - {"metre", "meter"}:
        raise MapError(f"the coordinate system {text!r} has axes in {sorted(units)}, not metres; {REPROJECT_HINT}",
                       path=source, key="crs")
    return text


@lru_cache(maxsize=32)
def _transformer(text: str):
    pyproj = require("a projected map")
    crs = _crs(text)
    return pyproj.Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True), pyproj.Proj(crs)


def to_lonlat(text: str, x, y):
    """(longitude, latitude) [deg] of map points."""
    if text in POLAR_STEREOGRAPHIC and _pyproj_or_none() is None:
        sign, radius = POLAR_STEREOGRAPHIC[text]
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        colatitude = 2.0 * np.arctan(np.hypot(x, y) / (2.0 * radius))
        return np.degrees(np.arctan2(x, -sign * y)), sign * (90.0 - np.degrees(colatitude))
    transformer, _ = _transformer(text)
    return transformer.transform(np.asarray(x, dtype=float), np.asarray(y, dtype=float))


def scale_factor(text: str, x, y):
    """Point scale factor k (map length / ground length) at map points (Tissot, pyproj ``get_factors``). [-]"""
    if text in POLAR_STEREOGRAPHIC and _pyproj_or_none() is None:
        _, radius = POLAR_STEREOGRAPHIC[text]
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return 1.0 + (x * x + y * y) / (4.0 * radius * radius)
    _, proj = _transformer(text)
    lon, lat = to_lonlat(text, x, y)
    factors = proj.get_factors(np.atleast_1d(lon), np.atleast_1d(lat))
    h = np.asarray(factors.meridional_scale, dtype=float)
    k = np.asarray(factors.parallel_scale, dtype=float)
    out = np.where(np.isclose(h, k, rtol=1e-9, atol=0.0), k, np.sqrt(h * k))
    return out.reshape(np.shape(np.asarray(x, dtype=float)))
