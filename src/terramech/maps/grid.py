"""``SiteMap``: one regular north-up grid of a site, its layers and its coordinate system.

Conventions (the same in every reader):

* ``x`` is east, ``y`` is north, in metres of the map's projected coordinate system (or
  of an explicit local frame, ``crs = "LOCAL"``);
* ``origin`` is the centre of the first (north-west) pixel: pixel ``(row i, column j)``
  has its centre at ``x = origin_x + j * dx``, ``y = origin_y - i * dy``;
* elevation is sampled by bilinear interpolation between pixel centres (a plane is
  reproduced exactly, a one-pixel spike peaks at its pixel's centre); the soil class and
  the per-parameter rasters by the nearest pixel (the class of the pixel a point lies in);
* the area that can be sampled is the rectangle of the pixel centres; a point outside it
  is off the map;
* distances and slopes are true ground values: the projection's scale factor ``k`` (1 in
  a local frame) turns map lengths into ground lengths (``ground = map / k``) and map
  gradients into ground gradients (``ground = map * k``).  ``k`` comes from pyproj's
  Tissot factors (``Proj.get_factors``); it is exact for conformal projections (polar
  stereographic, Mercator, Lambert conformal), where the scale is the same in every
  direction, and the geometric mean of the meridional and parallel scales otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from .crs import LOCAL
from .errors import MapError

__all__ = ["SiteMap", "LOCAL"]


def _pair(value, name: str, where: str) -> tuple[float, float]:
    if np.ndim(value) == 0:
        value = (value, value)
    if len(value) != 2:
        raise MapError(f"{name} must be one number or a pair (dx, dy), not {value!r}", path=where, key=name)
    a, b = float(value[0]), float(value[1])
    return a, b


class SiteMap:
    """A site: elevation (and optionally soil classes and parameter rasters) on one regular north-up grid.

    Use :meth:`from_arrays` or :meth:`read`; the attributes are read-only by convention.

    Attributes
    ----------
    elevation : ndarray (rows, columns)
        Elevation at the pixel centres, NaN where there is no data. [m]
    soil_class : ndarray of int (rows, columns) or None
        Soil class of each pixel, 0 for no data.
    classes : dict of int -> SoilClass
        The class table (see :mod:`terramech.maps.classes`).
    layers : dict of str -> ndarray
        Per-parameter rasters in SI (``"cohesion"``: [Pa]); NaN where the class value holds.
    spacing : (float, float)
        Pixel size east and north, dx and dy. [m]
    origin : (float, float)
        Centre of the north-west pixel. [m]
    crs : str
        ``"LOCAL"`` or a projected coordinate system pyproj knows (``"IAU_2015:30135"``).
    """

    def __init__(self, elevation, spacing, origin, crs, soil_class=None, classes=None, layers=None, *,
                 name: str = "", description: str = "", source: str = "arrays"):
        z = np.asarray(elevation, dtype=float)
        if z.ndim != 2 or z.shape[0] < 2 or z.shape[1] < 2:
            raise MapError(f"elevation must be a 2-D array of at least 2 x 2 pixels, not shape {z.shape}",
                           path=source, key="elevation")
        dx, dy = _pair(spacing, "spacing", source)
        if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
            raise MapError(f"spacing must be positive pixel sizes in metres, not {spacing!r}", path=source,
                           key="spacing")
        ox, oy = _pair(origin, "origin", source)
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise MapError(f"origin must be finite coordinates in metres, not {origin!r}", path=source, key="origin")
        if np.isinf(z).any():
            raise MapError("elevation holds infinite values; mark missing pixels as NaN or no-data", path=source,
                           key="elevation")
        self.elevation = z
        self.spacing = (dx, dy)
        self.origin = (ox, oy)
        self.crs = _check_crs(crs, source)
        self.name = name
        self.synthetic = False          # set from [site] synthetic = true: every figure says so
        self.description = description
        self.source = source
        if soil_class is not None:
            c = np.asarray(soil_class)
            if c.shape != z.shape:
                raise MapError(f"soil_class has shape {c.shape}, elevation {z.shape}: layers must share one grid "
                               "(resample them onto the elevation grid first; terramech never resamples)",
                               path=source, key="soil_class")
            if c.dtype.kind == "f":
                if not np.all(np.isfinite(c)) or np.any(c != np.round(c)):
                    raise MapError("soil_class must hold whole class numbers (0 for no data)", path=source,
                                   key="soil_class")
            elif c.dtype.kind not in "iu":
                raise MapError(f"soil_class must be integers, not {c.dtype}", path=source, key="soil_class")
            c = c.astype(np.int64)
            if c.min() < 0:
                raise MapError(f"soil_class holds {int(c.min())}; classes are 1, 2, ... and 0 means no data",
                               path=source, key="soil_class")
            self.soil_class = c
        else:
            self.soil_class = None
        self.classes = dict(classes or {})
        if self.soil_class is not None:
            missing = sorted(set(np.unique(self.soil_class).tolist()) - {0} - set(self.classes))
            if missing:
                raise MapError(f"soil_class uses classes {missing} that the class table does not define; "
                               f"add [[classes]] entries with id = {missing[0]}", path=source, key="classes")
        self.layers = {}
        for key, array in (layers or {}).items():
            a = np.asarray(array, dtype=float)
            if a.shape != z.shape:
                raise MapError(f"layer {key!r} has shape {a.shape}, elevation {z.shape}: layers must share one "
                               "grid (resample first; terramech never resamples)", path=source, key=f"layers.{key}")
            self.layers[key] = a
        self._scale_cache = None

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_arrays(cls, elevation, spacing, *, origin=(0.0, 0.0), crs: str = LOCAL, soil_class=None, classes=None,
                    layers=None, name: str = "") -> SiteMap:
        """A site from numpy arrays (no extra needed).

        Parameters
        ----------
        elevation : array_like (rows, columns)
            Elevation at the pixel centres, the first row the northernmost. [m]
        spacing : float or (float, float)
            Pixel size, or (east, north) sizes. [m]
        origin : (float, float)
            Centre of the first (north-west) pixel, (x east, y north). [m]
        crs : str
            ``"LOCAL"`` (default) or a projected coordinate system (needs the ``maps`` extra).
        soil_class : array_like of int, optional
            Soil class per pixel (0 = no data), on the elevation's grid.
        classes : dict of int -> SoilClass or list of SoilClass, optional
            The class table; a list is keyed by each class's ``id``.
        layers : dict of str -> array_like, optional
            Per-parameter rasters in SI overriding the class values where finite.
        """
        if isinstance(classes, (list, tuple)):
            classes = {c.id: c for c in classes}
        return cls(elevation, spacing, origin, crs, soil_class, classes, layers, name=name)

    @classmethod
    def read(cls, path) -> SiteMap:
        """A site from its TOML file (see :mod:`terramech.maps.site_file`)."""
        from .site_file import read_site

        parts = read_site(path)
        synthetic = parts.pop("synthetic")
        site = cls(**parts)
        site.synthetic = synthetic
        return site

    # ------------------------------------------------------------------ geometry

    @property
    def shape(self) -> tuple[int, int]:
        return self.elevation.shape

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(west, south, east, north) of the pixel centres: the area that can be sampled. [m]"""
        (dx, dy), (ox, oy) = self.spacing, self.origin
        rows, cols = self.shape
        return ox, oy - (rows - 1) * dy, ox + (cols - 1) * dx, oy

    def _fractional(self, x, y):
        """Fractional (row, column) of points; a MapError if any lies off the map."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        (dx, dy), (ox, oy) = self.spacing, self.origin
        col = (x - ox) / dx
        row = (oy - y) / dy
        rows, cols = self.shape
        tol = 1e-9
        off = ~((col >= -tol) & (col <= cols - 1 + tol) & (row >= -tol) & (row <= rows - 1 + tol))
        if np.any(off):
            k = int(np.flatnonzero(off.ravel())[0])
            w, s, e, n = self.bounds
            px, py = np.broadcast_to(x, off.shape).ravel()[k], np.broadcast_to(y, off.shape).ravel()[k]
            raise MapError(f"point ({px:.3f}, {py:.3f}) m "
                           f"is off the map (its pixel centres span x {w:.3f} to {e:.3f} m, y {s:.3f} to {n:.3f} m)",
                           path=self.source, key="route")
        return np.clip(row, 0.0, rows - 1.0), np.clip(col, 0.0, cols - 1.0)

    @staticmethod
    def _corners(frac, size):
        i0 = np.minimum(np.floor(frac).astype(np.int64), size - 2)
        return i0, frac - i0

    def _bilinear(self, array, row, col):
        rows, cols = array.shape
        i0, fr = self._corners(row, rows)
        j0, fc = self._corners(col, cols)
        a = array[i0, j0]
        b = array[i0, j0 + 1]
        c = array[i0 + 1, j0]
        d = array[i0 + 1, j0 + 1]
        return (a * (1 - fc) + b * fc) * (1 - fr) + (c * (1 - fc) + d * fc) * fr

    def _nearest(self, array, row, col):
        # a point on a pixel edge belongs to the pixel east or south of it
        return array[np.floor(row + 0.5).astype(np.int64), np.floor(col + 0.5).astype(np.int64)]

    def elevation_at(self, x, y):
        """Elevation at (x, y), bilinear between pixel centres; NaN next to a no-data pixel. [m]"""
        row, col = self._fractional(x, y)
        return self._bilinear(self.elevation, row, col)

    def soil_class_at(self, x, y):
        """Soil class of the pixel (x, y) lies in (0: no data, or no soil layer)."""
        row, col = self._fractional(x, y)
        if self.soil_class is None:
            return np.zeros(np.shape(row), dtype=np.int64)
        return self._nearest(self.soil_class, row, col)

    def layer_at(self, name: str, x, y):
        """A per-parameter raster at (x, y), nearest pixel (NaN where the class value holds). [SI]"""
        row, col = self._fractional(x, y)
        return self._nearest(self.layers[name], row, col)

    def map_gradient_at(self, x, y):
        """(dz/dx, dz/dy) in map units: central differences at the pixel centres, bilinear between them. [-]"""
        row, col = self._fractional(x, y)
        rows, cols = self.shape
        (dx, dy) = self.spacing
        i0, fr = self._corners(row, rows)
        j0, fc = self._corners(col, cols)
        z = self.elevation
        gx = np.zeros(np.shape(row))
        gy = np.zeros(np.shape(row))
        for di, wi in ((0, 1 - fr), (1, fr)):
            for dj, wj in ((0, 1 - fc), (1, fc)):
                i, j = i0 + di, j0 + dj
                jl, jr = np.maximum(j - 1, 0), np.minimum(j + 1, cols - 1)
                iu, idn = np.maximum(i - 1, 0), np.minimum(i + 1, rows - 1)
                ex = (z[i, jr] - z[i, jl]) / ((jr - jl) * dx)
                # rows run south: north is up one row
                ny = (z[iu, j] - z[idn, j]) / ((idn - iu) * dy)
                gx = gx + wi * wj * ex
                gy = gy + wi * wj * ny
        return gx, gy

    def scale_factor(self, x, y):
        """The projection's point scale factor k at (x, y): map length over ground length (1 locally). [-]"""
        if self.crs == LOCAL:
            return np.ones(np.shape(np.asarray(x, dtype=float)))
        from .crs import scale_factor

        return scale_factor(self.crs, x, y)

    def gradient_at(self, x, y):
        """Ground gradient (dz/d east, dz/d north) at (x, y), the scale factor applied. [-]"""
        gx, gy = self.map_gradient_at(x, y)
        k = self.scale_factor(x, y)
        return gx * k, gy * k

    def slope_at(self, x, y):
        """(slope, downhill azimuth) at (x, y). [rad]

        ``slope`` is the angle of steepest descent from horizontal; ``azimuth`` the direction
        downhill, clockwise from map north (0 north, pi/2 east), in [0, 2 pi); 0 on flat ground.
        """
        gx, gy = self.gradient_at(x, y)
        slope = np.arctan(np.hypot(gx, gy))
        azimuth = np.mod(np.arctan2(-gx, -gy), 2.0 * np.pi)
        return slope, azimuth

    def describe(self) -> dict:
        """The map's grid as plain values (for results)."""
        w, s, e, n = self.bounds
        return {"name": self.name, "source": str(self.source), "crs": self.crs, "shape": list(self.shape),
                "spacing": list(self.spacing), "origin": list(self.origin), "bounds": [w, s, e, n],
                "classes": {str(k): c.name for k, c in sorted(self.classes.items())}}


def _check_crs(crs, source) -> str:
    if crs is None or str(crs).strip() == "":
        raise MapError("no coordinate system: give crs = \"LOCAL\" for a local frame in metres or a projected "
                       "system such as \"IAU_2015:30135\"", path=source, key="crs")
    text = str(crs).strip()
    if text.upper() == LOCAL:
        return LOCAL
    from .crs import check_projected

    return check_projected(text, source)
