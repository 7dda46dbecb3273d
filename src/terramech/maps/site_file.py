"""Reading a site file (TOML) and its layers: ``.npz``/``.npy`` arrays (no extra) or GeoTIFF (``maps`` extra).

::

    [site]
    name = "my-site"
    description = "..."
    crs = "IAU_2015:30135"        # or "LOCAL"; a GeoTIFF's own system must agree
    synthetic = false

    [grid]                        # for array layers only: a GeoTIFF carries its own grid
    spacing = "5 m"               # or ["5 m", "5 m"] (east, north)
    origin = ["1000 m", "-2000 m"]  # centre of the north-west pixel (x east, y north)

    [layers.elevation]            # required
    file = "elevation.tif"        # or "site.npz" with array = "elevation", or "elevation.npy"
    units = "m"                   # required unless the GeoTIFF band states its unit
    [layers.soil_class]           # optional: small integers, 0 = no data
    file = "soil_class.tif"
    [layers.cohesion]             # optional: a parameter raster overriding the class value where finite
    file = "cohesion.tif"
    units = "kPa"

    [[classes]]                   # see terramech.maps.classes
    id = 1
    preset = "lunar-white-paper"

Paths are relative to the site file.  Refused, each naming the file and key: a geographic
(longitude/latitude) system, an elevation without a unit, layers on different grids, a
rotated or south-up grid.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

from ..units import to_si
from .classes import PARAMETERS, parse_class
from .crs import LOCAL
from .errors import MapError

__all__ = ["read_site", "read_toml"]

_SITE_KEYS = {"site", "grid", "layers", "classes"}


def read_toml(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MapError("no such site file", path=path) from None
    except tomllib.TOMLDecodeError as error:
        raise MapError(f"not valid TOML: {error}", path=path) from None
    except (OSError, UnicodeDecodeError) as error:
        raise MapError(f"cannot read the site file: {error}", path=path) from None


def read_site(path) -> dict:
    """The keyword arguments of :class:`~terramech.maps.SiteMap` (and ``synthetic``) from a site TOML file."""
    path = Path(path)
    data = read_toml(path)
    unknown = sorted(set(data) - _SITE_KEYS)
    if unknown:
        from ..errors import suggest

        raise MapError(f"unknown table {unknown[0]!r}{suggest(unknown[0], _SITE_KEYS)}", path=path, key=unknown[0])
    site = data.get("site", {})
    layers = data.get("layers", {})
    if "elevation" not in layers:
        raise MapError("no elevation layer: add [layers.elevation] with file = ... and units = \"m\"", path=path,
                       key="layers.elevation")
    crs_text = site.get("crs")
    if crs_text is None:
        raise MapError("no coordinate system: give crs = \"LOCAL\" or a projected system such as "
                       "\"IAU_2015:30135\"", path=path, key="site.crs")
    grids = {}
    arrays = {}
    for name, spec in layers.items():
        if not isinstance(spec, dict) or "file" not in spec:
            raise MapError("a layer needs file = \"...\"", path=path, key=f"layers.{name}")
        if name not in ("elevation", "soil_class") and name not in PARAMETERS:
            from ..errors import suggest

            raise MapError(f"no layer {name!r}{suggest(name, ['elevation', 'soil_class', *PARAMETERS])}; layers are "
                           "elevation, soil_class and soil parameters", path=path, key=f"layers.{name}")
        file = (path.parent / spec["file"]).resolve()
        array, grid, unit = _read_layer(file, spec, path, f"layers.{name}")
        if grid is None:
            grid = _grid_spec(data.get("grid"), path, crs_text)
        elif str(grid["crs"]) != str(crs_text):
            _same_crs(grid["crs"], crs_text, path, f"layers.{name}")
        grids[name] = grid
        arrays[name] = (array, unit, spec)
    first = grids["elevation"]
    for name, grid in grids.items():
        if array_shape(arrays[name][0]) != array_shape(arrays["elevation"][0]) or any(
                not math.isclose(a, b, rel_tol=0, abs_tol=1e-6) for a, b in
                zip((*grid["spacing"], *grid["origin"]), (*first["spacing"], *first["origin"]))):
            raise MapError(f"layer {name!r} is on another grid than the elevation (shape "
                           f"{array_shape(arrays[name][0])} spacing {grid['spacing']} origin {grid['origin']}, "
                           f"elevation {array_shape(arrays['elevation'][0])} {first['spacing']} {first['origin']}); "
                           "terramech never "
                           "resamples: warp every layer onto one grid (gdalwarp -te ... -tr ...)", path=path,
                           key=f"layers.{name}")
    elevation, unit, spec = arrays["elevation"]
    scale = _unit_scale(spec.get("units", unit), "m", path, "layers.elevation",
                        "elevation has no unit: add units = \"m\" to [layers.elevation] (a GeoTIFF may state it "
                        "in its band metadata)")
    elevation = elevation.astype(float) * scale
    classes = {}
    for i, entry in enumerate(data.get("classes", [])):
        if not isinstance(entry, dict):
            raise MapError("each [[classes]] entry is a table", path=path, key=f"classes.{i}")
        c = parse_class(entry, str(path))
        if c.id in classes:
            raise MapError(f"class id {c.id} defined twice", path=path, key="classes")
        classes[c.id] = c
    soil_class = arrays["soil_class"][0] if "soil_class" in arrays else None
    if soil_class is not None:
        soil_class = np.where(np.isfinite(soil_class), soil_class, 0) if soil_class.dtype.kind == "f" else soil_class
    params = {}
    for name, (array, unit, spec) in arrays.items():
        if name in PARAMETERS:
            si_unit = PARAMETERS[name]
            if si_unit is None:
                raise MapError(f"a {name} raster is not supported (its unit depends on n); give {name} per class",
                               path=path, key=f"layers.{name}")
            factor = _unit_scale(spec.get("units", unit), si_unit, path, f"layers.{name}",
                                 f"{name} has no unit: add units = \"{si_unit or '1'}\"") if si_unit else 1.0
            params[name] = array.astype(float) * factor
    return {"elevation": elevation, "spacing": first["spacing"], "origin": first["origin"], "crs": crs_text,
            "soil_class": soil_class, "classes": classes, "layers": params, "name": str(site.get("name", path.stem)),
            "description": str(site.get("description", "")), "source": str(path),
            "synthetic": bool(site.get("synthetic", False))}


def array_shape(a):
    return tuple(a.shape)


def _same_crs(a, b, path, key):
    """A layer's system must be the site's: the same points, to 1 mm, at a few places around the origin."""
    from .crs import _crs, require

    pyproj = require("a GeoTIFF layer")
    site = None if b.upper() == LOCAL else _crs(b)
    same = False
    if site is not None:
        layer = _crs(a) if isinstance(a, str) else a
        points = np.array([[0.0, 1e3, -1e4, 5e4], [0.0, -2e3, 3e4, 7e4]])
        try:
            x, y = pyproj.Transformer.from_crs(site, layer, always_xy=True).transform(*points)
            same = bool(np.all(np.abs(np.array([x, y]) - points) < 1e-3))
        except pyproj.exceptions.ProjError:
            same = False
    if not same:
        raise MapError(f"the layer's coordinate system ({getattr(a, 'name', a)}) differs from the site's crs = {b!r}; "
                       "reproject the layer or correct [site] crs", path=path, key=key)


def _unit_scale(unit, target: str, path, key, missing: str) -> float:
    if unit is None or str(unit).strip() == "":
        raise MapError(missing, path=path, key=key)
    from ..errors import ParameterError

    text = str(unit).strip()
    if text in ("metre", "meter", "metres", "meters"):
        text = "m"
    try:
        return to_si(f"1 {text}", target, field="units", where=f"{path} [{key}]")
    except ParameterError as error:
        raise MapError(str(error), path=path, key=key) from None


def _grid_spec(grid, path, crs_text):
    if not isinstance(grid, dict) or "spacing" not in grid or "origin" not in grid:
        raise MapError("array layers need [grid] with spacing = \"... m\" and origin = [\"x m\", \"y m\"] (the centre "
                       "of the north-west pixel)", path=path, key="grid")
    if grid.get("rotation") not in (None, 0, 0.0, "0 deg"):
        raise MapError("rotated grids are not supported: warp the layers onto a north-up grid", path=path,
                       key="grid.rotation")
    from ..errors import ParameterError

    try:
        spacing = grid["spacing"] if isinstance(grid["spacing"], list) else [grid["spacing"]] * 2
        spacing = tuple(to_si(v, "m", field="spacing", where=f"{path} [grid]") for v in spacing)
        origin = tuple(to_si(v, "m", field="origin", where=f"{path} [grid]") for v in grid["origin"])
    except (ParameterError, TypeError) as error:
        raise MapError(str(error), path=path, key="grid") from None
    if len(spacing) != 2 or len(origin) != 2:
        raise MapError("spacing is one length or two, origin two coordinates", path=path, key="grid")
    return {"spacing": spacing, "origin": origin, "crs": crs_text}


def _read_layer(file: Path, spec: dict, path, key):
    """(array, grid or None, unit or None) of one layer file."""
    suffix = file.suffix.lower()
    if not file.is_file():
        raise MapError(f"layer file {file} not found", path=path, key=key)
    if suffix in (".npz", ".npy"):
        try:
            if suffix == ".npy":
                array = np.load(file, allow_pickle=False)
            else:
                with np.load(file, allow_pickle=False) as archive:
                    name = spec.get("array")
                    if name is None or name not in archive.files:
                        raise MapError(f"array = {name!r}: {file.name} holds {sorted(archive.files)}", path=path,
                                       key=key)
                    array = archive[name]
        except (ValueError, OSError) as error:
            raise MapError(f"cannot read {file.name}: {error}", path=path, key=key) from None
        if array.ndim != 2:
            raise MapError(f"{file.name}: a layer is a 2-D array, not shape {array.shape}", path=path, key=key)
        return array, None, None
    if suffix in (".tif", ".tiff"):
        from .geotiff import read_geotiff

        return read_geotiff(file, path, key)
    raise MapError(f"{file.name}: layer files are .npz, .npy or GeoTIFF (.tif)", path=path, key=key)
