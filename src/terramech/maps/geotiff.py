"""GeoTIFF layers through rasterio (the ``maps`` extra): reading one band, writing one."""

from __future__ import annotations

import numpy as np

from .errors import MapError

__all__ = ["read_geotiff", "write_geotiff"]


def _rasterio(what: str):
    try:
        import rasterio
    except ImportError:
        raise MapError(f"{what} needs rasterio: pip install \"terramech[maps]\" (or ship the layers as .npz)",
                       key="layers") from None
    return rasterio


def read_geotiff(file, path, key):
    """(array with NaN for no-data (float layers) or 0 (integer layers), grid, unit or None)."""
    rasterio = _rasterio(f"the GeoTIFF {file}")
    try:
        with rasterio.open(file) as src:
            if src.count < 1:
                raise MapError(f"{file.name} has no band", path=path, key=key)
            t = src.transform
            if t.b != 0.0 or t.d != 0.0:
                raise MapError(f"{file.name} is a rotated grid (geotransform terms {t.b}, {t.d}); warp it onto a "
                               "north-up grid (gdalwarp)", path=path, key=key)
            if t.e >= 0.0 or t.a <= 0.0:
                raise MapError(f"{file.name} is not north-up (pixel sizes {t.a}, {t.e}); warp it onto a north-up "
                               "grid (gdalwarp)", path=path, key=key)
            if src.crs is None:
                raise MapError(f"{file.name} has no coordinate system; set one (gdal_edit.py -a_srs ...)", path=path,
                               key=key)
            array = src.read(1)
            nodata = src.nodata
            unit = (src.units[0] if src.units else None) or None
            from .crs import _crs, check_projected

            wkt = src.crs.to_wkt()
            crs = _crs(wkt)
            if crs.is_geographic:
                check_projected(wkt, f"{path} ({file.name})")
            grid = {"spacing": (float(t.a), float(-t.e)), "origin": (float(t.c + t.a / 2), float(t.f + t.e / 2)),
                    "crs": crs}
    except rasterio.errors.RasterioIOError as error:
        raise MapError(f"cannot read {file.name}: {error}", path=path, key=key) from None
    if array.dtype.kind == "f":
        array = array.astype(float)
        if nodata is not None:
            array[array == nodata] = np.nan
    elif nodata is not None:
        array = np.where(array == nodata, 0, array)
    return array, grid, unit


def write_geotiff(file, array, spacing, origin, crs: str, *, nodata=None, unit: str | None = None) -> None:
    """One band, north-up, ``origin`` the centre of the north-west pixel. [m]"""
    rasterio = _rasterio("writing a GeoTIFF")
    from rasterio.transform import Affine

    from .crs import _crs

    dx, dy = spacing
    # the north-west corner of the north-west pixel (rasterio's from_origin, written out: it warns on affine 3)
    transform = Affine(dx, 0.0, origin[0] - dx / 2, 0.0, -dy, origin[1] + dy / 2)
    crs_obj = rasterio.crs.CRS.from_wkt(_crs(crs).to_wkt())
    with rasterio.open(file, "w", driver="GTiff", height=array.shape[0], width=array.shape[1], count=1,
                       dtype=array.dtype, crs=crs_obj, transform=transform, nodata=nodata, compress="deflate") as dst:
        dst.write(array, 1)
        if unit:
            dst.units = (unit,)
