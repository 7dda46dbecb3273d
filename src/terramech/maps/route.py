"""Routes across a site and their profiles: what the simulator drives.

A :class:`Route` is a polyline of waypoints in the map's coordinates [m], from GeoJSON
(a LineString, or a Feature or FeatureCollection holding one), CSV (columns ``x [m]`` and
``y [m]``) or TOML (``waypoints = [[x, y], ...]``).  :meth:`Route.profile` samples a site
along it:

* samples every ``spacing`` metres of map length along each leg, and at every waypoint;
* elevation bilinear between pixel centres, soil class from the nearest pixel (the pixel
  the point lies in), gradients by central differences at pixel centres, bilinear between
  them (see :mod:`terramech.maps.grid`);
* ``distance`` is the true horizontal ground distance: each step's map length over the
  projection's scale factor at its midpoint;
* ``slope`` is signed along the track, positive uphill, ``cross_slope`` positive when the
  ground falls to the right of the direction of travel (both from the ground gradient);
* soil zones of :meth:`RouteProfile.terrain` start exactly where the route crosses a pixel
  edge between classes; where only a value changes (a parameter raster, a field) a zone
  starts halfway between the two samples.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MapError

__all__ = ["Route", "RouteProfile"]


class Route:
    """A polyline of at least two waypoints ``(x east, y north)`` [m] in a map's coordinates."""

    def __init__(self, points, name: str = "route", source: str = "waypoints"):
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
            raise MapError(f"a route needs at least two [x, y] waypoints, not an array of shape {p.shape}",
                           path=source, key="route")
        if not np.all(np.isfinite(p)):
            raise MapError("route waypoints must be finite coordinates in metres", path=source, key="route")
        legs = np.hypot(*np.diff(p, axis=0).T)
        if np.any(legs == 0.0):
            k = int(np.flatnonzero(legs == 0.0)[0])
            raise MapError(f"waypoints {k} and {k + 1} are the same point ({p[k, 0]}, {p[k, 1]}); remove one",
                           path=source, key="route")
        self.points = p
        self.name = str(name)
        self.source = source

    @classmethod
    def from_points(cls, points, name: str = "route") -> Route:
        """A route from ``[[x, y], ...]`` waypoints. [m]"""
        return cls(points, name)

    @classmethod
    def read(cls, path, name: str | None = None) -> Route:
        """A route from a GeoJSON (``.geojson``, ``.json``), CSV or TOML file."""
        path = Path(path)
        name = name or path.stem
        suffix = path.suffix.lower()
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise MapError("no such route file", path=path, key="route") from None
        except (OSError, UnicodeDecodeError) as error:
            raise MapError(f"cannot read the route file: {error}", path=path, key="route") from None
        if suffix in (".geojson", ".json"):
            return cls(_geojson_points(text, path), name, str(path))
        if suffix == ".csv":
            return cls(_csv_points(text, path), name, str(path))
        if suffix == ".toml":
            import tomllib

            try:
                data = tomllib.loads(text)
            except tomllib.TOMLDecodeError as error:
                raise MapError(f"not valid TOML: {error}", path=path, key="route") from None
            if "waypoints" not in data:
                raise MapError("no waypoints = [[x, y], ...] in the file", path=path, key="waypoints")
            return cls(_toml_points(data["waypoints"], path), str(data.get("name", name)), str(path))
        raise MapError("route files are GeoJSON (.geojson), CSV (.csv, columns 'x [m]', 'y [m]') or TOML (.toml)",
                       path=path, key="route")

    @property
    def length(self) -> float:
        """Length of the polyline in map coordinates (ground length: ``profile(site).length``). [m]"""
        return float(np.hypot(*np.diff(self.points, axis=0).T).sum())

    def sample_points(self, spacing: float):
        """(x, y, leg, fraction along the leg) of the samples: every ``spacing`` m of map length, and each waypoint."""
        if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
            raise MapError(f"spacing = {spacing!r} must be a positive length in metres", path=self.source,
                           key="spacing")
        xs, ys, legs, fracs = [], [], [], []
        p = self.points
        for leg in range(len(p) - 1):
            a, b = p[leg], p[leg + 1]
            length = math.hypot(*(b - a))
            count = max(1, math.ceil(length / spacing - 1e-9))
            t = np.arange(count) / count
            xs.append(a[0] + t * (b[0] - a[0]))
            ys.append(a[1] + t * (b[1] - a[1]))
            legs.append(np.full(count, leg))
            fracs.append(t)
        xs.append([p[-1, 0]])
        ys.append([p[-1, 1]])
        legs.append([len(p) - 2])
        fracs.append([1.0])
        return np.concatenate(xs), np.concatenate(ys), np.concatenate(legs).astype(int), np.concatenate(fracs)

    def profile(self, site, spacing: float = 1.0) -> RouteProfile:
        """The site sampled along the route (see the module docstring)."""
        return RouteProfile.sample(self, site, spacing)


def _geojson_points(text, path):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise MapError(f"not valid JSON: {error}", path=path, key="route") from None
    geometry = data
    if isinstance(data, dict) and data.get("type") == "FeatureCollection":
        lines = [f.get("geometry") for f in data.get("features", []) if (f.get("geometry") or {}).get("type")
                 == "LineString"]
        if len(lines) != 1:
            raise MapError(f"a route file holds one LineString; this FeatureCollection has {len(lines)}", path=path,
                           key="features")
        geometry = lines[0]
    elif isinstance(data, dict) and data.get("type") == "Feature":
        geometry = data.get("geometry") or {}
    if not isinstance(geometry, dict) or geometry.get("type") != "LineString":
        kind = geometry.get("type") if isinstance(geometry, dict) else type(geometry).__name__
        raise MapError(f"the route must be a GeoJSON LineString, not {kind!r}", path=path, key="geometry.type")
    coordinates = geometry.get("coordinates")
    try:
        return [[float(c[0]), float(c[1])] for c in coordinates]
    except (TypeError, ValueError, IndexError):
        raise MapError("LineString coordinates must be [x, y] pairs in metres", path=path,
                       key="geometry.coordinates") from None


def _csv_points(text, path):
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise MapError("the CSV file is empty; it needs the columns 'x [m]' and 'y [m]'", path=path, key="x [m]")
    header = [h.strip() for h in rows[0]]
    for column in ("x [m]", "y [m]"):
        if column not in header:
            raise MapError(f"no column {column!r} (the header is {header}); write the waypoints in metres under "
                           "'x [m]' and 'y [m]'", path=path, key=column)
    ix, iy = header.index("x [m]"), header.index("y [m]")
    points = []
    for n, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            points.append([float(row[ix]), float(row[iy])])
        except (ValueError, IndexError):
            raise MapError(f"line {n}: {row!r} is not two numbers", path=path, key="x [m]") from None
    return points


def _toml_points(waypoints, path):
    try:
        return [[float(p[0]), float(p[1])] for p in waypoints if len(p) == 2] if all(
            len(p) == 2 for p in waypoints) else None
    except (TypeError, ValueError):
        raise MapError("waypoints = [[x, y], ...] in metres (plain numbers)", path=path, key="waypoints") from None


@dataclass
class RouteProfile:
    """A site sampled along a route: equal-length arrays, one entry per sample.

    ``distance`` [m] (horizontal ground distance from the start), ``x``, ``y`` [m],
    ``elevation`` [m], ``slope`` and ``cross_slope`` [rad], ``soil_class``; ``values`` holds
    each soil parameter's nominal value per sample (the class value, or a parameter
    raster's where it has one) in SI.
    """

    route: Route
    site: object
    distance: np.ndarray
    x: np.ndarray
    y: np.ndarray
    elevation: np.ndarray
    slope: np.ndarray
    cross_slope: np.ndarray
    soil_class: np.ndarray
    values: dict = field(default_factory=dict)
    boundaries: dict = field(default_factory=dict)   # sample k -> exact distance where its class begins

    @property
    def length(self) -> float:
        """Ground length of the route. [m]"""
        return float(self.distance[-1])

    @classmethod
    def sample(cls, route: Route, site, spacing: float) -> RouteProfile:
        x, y, legs, _ = route.sample_points(spacing)
        # distances first: an off-map point is named by its distance along the route
        k_mid = _scale_or_raise(site, route, x, y)
        step = np.hypot(np.diff(x), np.diff(y)) / k_mid
        distance = np.concatenate([[0.0], np.cumsum(step)])
        elevation = site.elevation_at(x, y)
        bad = ~np.isfinite(elevation)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise MapError(f"route {route.name!r} crosses missing elevation (no-data or NaN) at {distance[k]:.1f} m "
                           f"along it, point ({x[k]:.2f}, {y[k]:.2f}) m; fill the gap or move the route",
                           path=site.source, key="layers.elevation")
        soil_class = site.soil_class_at(x, y)
        if site.soil_class is None:
            raise MapError("the site has no soil_class layer; add [layers.soil_class] and a class table",
                           path=site.source, key="layers.soil_class")
        if np.any(soil_class == 0):
            k = int(np.flatnonzero(soil_class == 0)[0])
            raise MapError(f"route {route.name!r} crosses soil class 0 (no data) at {distance[k]:.1f} m along it, "
                           f"point "
                           f"({x[k]:.2f}, {y[k]:.2f}) m; give the pixel a class or move the route", path=site.source,
                           key="layers.soil_class")
        gx, gy = site.gradient_at(x, y)
        p = route.points
        direction = p[legs + 1] - p[legs]
        direction = direction / np.hypot(direction[:, 0], direction[:, 1])[:, None]
        ux, uy = direction[:, 0], direction[:, 1]
        slope = np.arctan(gx * ux + gy * uy)
        cross_slope = np.arctan(-(gx * uy - gy * ux))   # right of travel is (uy, -ux)
        from .classes import PARAMETERS

        values = {}
        for name in PARAMETERS:
            nominal = np.array([site.classes[c].values[name] for c in soil_class.tolist()], dtype=float) \
                if soil_class.size else np.zeros(0)
            if name in site.layers:
                raster = site.layer_at(name, x, y)
                nominal = np.where(np.isfinite(raster), raster, nominal)
            values[name] = nominal
        boundaries = _class_boundaries(site, x, y, distance, legs, soil_class)
        return cls(route, site, distance, x, y, elevation, slope, cross_slope, soil_class, values, boundaries)

    def segment_edges(self, length: float = 100.0) -> np.ndarray:
        """Edges of segments of ``length`` [m] along the route (the last one shorter). [m]"""
        count = max(1, math.ceil(self.length / length - 1e-9))
        return np.append(np.arange(count) * length, self.length)

    def terrain(self, values: dict | None = None):
        """The simulator's :class:`~terramech.sim.Terrain`: this profile's elevation and soil zones.

        ``values`` (parameter -> per-sample SI values, e.g. a random field realisation)
        replaces the nominal values it names.  Collinear profile points are merged (a flat
        route is two points), and so are consecutive samples of identical soil.
        """
        from ..sim import SoilZone, Terrain

        per_sample = dict(self.values)
        per_sample.update(values or {})
        names = list(per_sample)
        table = np.column_stack([self.soil_class.astype(float)] + [np.asarray(per_sample[n], float) for n in names])
        change = np.flatnonzero(np.any(table[1:] != table[:-1], axis=1)) + 1
        starts = [0.0]
        rows = [0]
        for k in change.tolist():
            if k in self.boundaries and self.soil_class[k] != self.soil_class[k - 1]:
                start = self.boundaries[k]
            else:
                start = 0.5 * (self.distance[k - 1] + self.distance[k])
            if start <= starts[-1]:
                rows[-1] = k
                continue
            starts.append(start)
            rows.append(k)
        zones = []
        for start, k in zip(starts, rows):
            c = self.site.classes[int(self.soil_class[k])]
            zones.append(SoilZone(start=float(start), soil=c.soil(**{n: float(per_sample[n][k]) for n in names})))
        d, z = _merge_collinear(self.distance, self.elevation)
        return Terrain(d, z, zones)


def _scale_or_raise(site, route, x, y):
    """Scale factors at the midpoints of the sample steps; off-map points named by their map distance."""
    w, s, e, n = site.bounds
    tol = 1e-9 * max(1.0, abs(w), abs(e), abs(s), abs(n))
    off = (x < w - tol) | (x > e + tol) | (y < s - tol) | (y > n + tol)
    if off.any():
        k = int(np.flatnonzero(off)[0])
        along = float(np.hypot(np.diff(x[:k + 1]), np.diff(y[:k + 1])).sum())
        raise MapError(f"route {route.name!r} leaves the map at about {along:.1f} m along it, point ({x[k]:.2f}, "
                       f"{y[k]:.2f}) m (the map's pixel centres span x {w:.2f} to {e:.2f} m, y {s:.2f} to {n:.2f} m); "
                       "shorten the route or use a larger map", path=route.source, key="route")
    xm, ym = 0.5 * (x[1:] + x[:-1]), 0.5 * (y[1:] + y[:-1])
    return site.scale_factor(xm, ym)


def _class_boundaries(site, x, y, distance, legs, soil_class) -> dict:
    """Exact distance where each sample's class begins, for samples whose class differs from the previous one.

    On a straight step the class changes where the step crosses a pixel edge; the crossing
    closest to the new class's sample is taken (rounded to a nanometre, so an edge at 400 m
    is 400.0 m).
    """
    out = {}
    (dx, dy), (ox, oy) = site.spacing, site.origin
    for k in (np.flatnonzero(soil_class[1:] != soil_class[:-1]) + 1).tolist():
        x0, y0, x1, y1 = x[k - 1], y[k - 1], x[k], y[k]
        ts = []
        for a, b, o, d, sign in ((x0, x1, ox, dx, 1.0), (y0, y1, oy, dy, -1.0)):
            if a == b:
                continue
            u0, u1 = sign * (a - o) / d + 0.5, sign * (b - o) / d + 0.5   # edges at whole values
            lo, hi = sorted((u0, u1))
            for edge in range(math.floor(lo) + 1, math.floor(hi) + 1) if hi > lo else []:
                t = (edge - u0) / (u1 - u0)
                if 0.0 < t <= 1.0:
                    ts.append(t)
        if not ts:
            out[k] = float(distance[k])
            continue
        t = max(ts)
        out[k] = round(float(distance[k - 1] + t * (distance[k] - distance[k - 1])), 9)
    return out


def _merge_collinear(distance, elevation):
    """Profile points without those whose two neighbouring segments have the same slope (exactly)."""
    slope = np.diff(elevation) / np.diff(distance)
    keep = np.ones(distance.size, dtype=bool)
    keep[1:-1] = slope[1:] != slope[:-1]
    return distance[keep], elevation[keep]
