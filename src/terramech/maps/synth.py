"""A deterministic SYNTHETIC lunar site: fractal relief, an equilibrium crater population, soil classes.

No rover-scale lunar elevation model ships in any package, so ``terramech site synth``
makes one.  It is not a measurement of any place; every figure it draws says so.

* Relief: a self-affine (fractal) surface by spectral synthesis, power spectral density
  ``P(q) ~ q^-(2 + 2H)`` with Hurst exponent ``H = 0.9``, the median of 462 lunar NAC
  terrain models (Cai & Fa, 2020).  Its amplitude is chosen, not measured: an RMS height
  difference of ``RMS_AT_10M`` over 10 m (an RMS slope of about 3 deg at that baseline).
* Craters: diameters from the equilibrium cumulative size-frequency distribution
  ``N(>D) = K D^-2`` per m^2 (D in m), ``K = CRATER_K`` (equilibrium fits lie between about
  0.05 and 0.08; Gault (1970) gives 10^-1.1 = 0.079), between ``3 dx`` (smaller ones are below
  the grid) and a tenth of the site; centres uniform.  Shape: a parabolic bowl of depth
  ``d = (d/D) D`` with ``d/D`` uniform in 0.1-0.2 (fresh small craters; Pike 1977 gives about
  0.2, degraded ones are shallower), and a rim of height ``0.18 d`` (``h_r / D`` about
  0.036, Pike 1977) decaying as ``(R / r)^3`` outside.  Every crater is drawn fresh, which
  makes the site rougher than a real equilibrium surface, whose craters are mostly degraded.
* Soil classes (the uncertainty stated per class in :data:`CLASSES`, illustrative values
  within the ranges of the Lunar Sourcebook, Carrier et al. 1991, ch. 9): 1 intercrater
  plains, 2 slopes steeper than 12 deg (loose), 3 the rims of craters over 20 m (blocky,
  denser), 4 the floors of craters over 30 m (fine, soft).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["synth_site", "write_site", "HURST", "CRATER_K", "CLASSES", "MALAPERT"]

HURST = 0.9
"""Hurst exponent of the relief: the median of 462 lunar NAC DTMs (Cai & Fa, 2020)."""
RMS_AT_10M = 0.3
"""RMS height difference over 10 m [m]: chosen (about a 3 deg RMS slope at 10 m), not measured."""
CRATER_K = 0.065
"""Coefficient of the equilibrium crater SFD N(>D) = K D^-2 per m^2 (fits lie in about 0.05-0.08)."""
DEPTH_RATIO = (0.1, 0.2)
"""Depth over diameter of the craters, uniform in this range (fresh small craters)."""
DEGRADATION = (0.1, 0.6)
"""Depth kept by each crater's degradation, uniform in this range: chosen, not measured (an equilibrium
population is mostly degraded; all-fresh craters would make every wall steeper than the LRV can climb)."""
RIM_RATIO = 0.18
"""Rim height over depth (h_r / D = 0.036 over d / D = 0.2, Pike 1977)."""
MALAPERT = (2.9, -86.0)
"""(longitude, latitude) [deg] where the built-in synthetic site is placed: near Malapert massif, a lunar
south-polar region (only the place is real; the terrain is synthetic)."""
MOON_RADIUS = 1737400.0  # m, IAU 2015 sphere

CLASSES = [
    {"id": 1, "name": "intercrater plains regolith", "preset": "lunar-white-paper",
     "uncertainty": {
         "cohesion": {"distribution": "lognormal", "cov": 0.3, "correlation": "exponential", "length": "30 m"},
         "friction_angle": {"distribution": "truncnorm", "sd": "1.5 deg", "low": "25 deg", "high": "45 deg",
                            "correlation": "exponential", "length": "30 m"}},
     "cross_correlation": [{"parameters": ["cohesion", "friction_angle"], "coefficient": 0.5}]},
    {"id": 2, "name": "loose slope regolith (steeper than 12 deg)", "preset": "lunar-white-paper",
     "cohesion": "100 Pa", "friction_angle": "30 deg",
     "uncertainty": {
         "cohesion": {"distribution": "lognormal", "cov": 0.5, "correlation": "exponential", "length": "20 m"},
         "friction_angle": {"distribution": "truncnorm", "sd": "3 deg", "low": "22 deg", "high": "40 deg",
                            "correlation": "exponential", "length": "20 m"}},
     "cross_correlation": [{"parameters": ["cohesion", "friction_angle"], "coefficient": 0.5}]},
    {"id": 3, "name": "blocky crater-rim regolith", "preset": "lunar-sourcebook", "friction_angle": "38 deg",
     "uncertainty": {
         "friction_angle": {"distribution": "truncnorm", "sd": "2 deg", "low": "30 deg", "high": "48 deg",
                            "correlation": "exponential", "length": "15 m"}}},
    {"id": 4, "name": "soft crater-floor fines", "n": 1.2, "k_c": "1000 N/m^2.2", "k_phi": "80000 N/m^3.2",
     "cohesion": "50 Pa", "friction_angle": "26 deg", "unit_weight": "2470 N/m^3", "shear_modulus": "2.5 cm",
     "source": "illustrative soft fines (not a measured soil)",
     "uncertainty": {
         "k_phi": {"distribution": "lognormal", "cov": 0.4, "correlation": "exponential", "length": "25 m"},
         "friction_angle": {"distribution": "truncnorm", "sd": "3 deg", "low": "18 deg", "high": "36 deg",
                            "correlation": "exponential", "length": "25 m"}}},
]


def polar_xy(lon: float, lat: float) -> tuple[float, float]:
    """IAU_2015:30135 coordinates of a south-polar point (Snyder 1987 eq. 21-2 on the sphere, k0 = 1). [m]"""
    r = 2.0 * MOON_RADIUS * math.tan(math.radians(90.0 + lat) / 2.0)
    return r * math.sin(math.radians(lon)), r * math.cos(math.radians(lon))


def _fractal(shape, spacing, rng):
    """A self-affine surface with Hurst exponent HURST, RMS height difference RMS_AT_10M over 10 m."""
    from scipy import fft

    ny, nx = shape
    qy = fft.fftfreq(ny, spacing)[:, None]
    qx = fft.rfftfreq(nx, spacing)[None, :]
    q = np.hypot(qx, qy)
    q[0, 0] = np.inf
    amplitude = q ** (-(1.0 + HURST))       # sqrt of q^-(2 + 2H)
    noise = rng.standard_normal((ny, nx // 2 + 1)) + 1j * rng.standard_normal((ny, nx // 2 + 1))
    z = fft.irfft2(amplitude * noise, s=shape)
    lag = max(1, int(round(10.0 / spacing)))
    rms = math.sqrt(0.5 * (np.mean((z[:, lag:] - z[:, :-lag]) ** 2) + np.mean((z[lag:] - z[:-lag]) ** 2)))
    scale = RMS_AT_10M * (lag * spacing / 10.0) ** HURST
    return z * (scale / rms)


def _craters(size_x, size_y, spacing, rng):
    """(x, y, diameter, depth) of the crater population over the site. [m]"""
    d_min = 3.0 * spacing
    d_max = min(size_x, size_y) / 10.0
    area = size_x * size_y
    count = rng.poisson(CRATER_K * area * (d_min ** -2 - d_max ** -2))
    u = rng.random(count)
    diameter = (d_min ** -2 - u * (d_min ** -2 - d_max ** -2)) ** -0.5     # inverse of the truncated D^-2 law
    x = rng.random(count) * size_x
    y = rng.random(count) * size_y
    depth = diameter * rng.uniform(*DEPTH_RATIO, size=count) * rng.uniform(*DEGRADATION, size=count)
    return x, y, diameter, depth


def _stamp(z, cls_rim, cls_floor, x, y, diameter, depth, spacing):
    """Add each crater's bowl and rim to ``z``; mark rims (D > 20 m) and floors (D > 30 m)."""
    ny, nx = z.shape
    for cx, cy, dd, d in zip(x, y, diameter, depth):
        r0 = dd / 2.0
        reach = 1.5 * r0
        j0, j1 = max(0, int((cx - reach) / spacing)), min(nx, int((cx + reach) / spacing) + 2)
        i0, i1 = max(0, int((cy - reach) / spacing)), min(ny, int((cy + reach) / spacing) + 2)
        if j0 >= j1 or i0 >= i1:
            continue
        gx = np.arange(j0, j1) * spacing - cx
        gy = np.arange(i0, i1) * spacing - cy
        r = np.hypot(gx[None, :], gy[:, None]) / r0
        rim = RIM_RATIO * d
        inside = r < 1.0
        with np.errstate(divide="ignore"):
            outside = np.where(r <= 1.5, rim * np.minimum(1.0, r) ** -3 * (1.5 - r) / 0.5, 0.0)
        shape = np.where(inside, (d + rim) * r * r - d, outside)
        z[i0:i1, j0:j1] += shape
        if dd > 20.0:
            cls_rim[i0:i1, j0:j1] |= (r >= 0.85) & (r <= 1.3)
        if dd > 30.0:
            cls_floor[i0:i1, j0:j1] |= r < 0.5


def synth_site(size: float, spacing: float, seed: int, *, centre=MALAPERT):
    """``(elevation, soil_class, origin)`` of a square synthetic site ``size`` [m] wide at ``spacing`` [m].

    ``origin`` is the centre of its north-west pixel in IAU_2015:30135 (south polar
    stereographic), the site centred on ``centre`` (longitude, latitude) [deg].
    """
    n = int(round(size / spacing))
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    z = _fractal((n, n), spacing, rng)
    rim = np.zeros((n, n), dtype=bool)
    floor = np.zeros((n, n), dtype=bool)
    x, y, diameter, depth = _craters(n * spacing, n * spacing, spacing, rng)
    order = np.argsort(-diameter)              # large first: small craters sit on large ones
    _stamp(z, rim, floor, x[order], y[order], diameter[order], depth[order], spacing)
    gy, gx = np.gradient(z, spacing)
    steep = np.degrees(np.arctan(np.hypot(gx, gy))) > 12.0
    soil = np.ones((n, n), dtype=np.int8)
    soil[rim] = 3
    soil[floor] = 4
    soil[steep & ~floor] = 2
    cx, cy = polar_xy(*centre)
    origin = (round(cx - (n - 1) * spacing / 2.0, 3), round(cy + (n - 1) * spacing / 2.0, 3))
    return z.astype(np.float32), soil, origin


def write_site(out, size: float, spacing: float, seed: int, *, fmt: str = "npz", name: str = "synthetic-site",
               centre=MALAPERT) -> Path:
    """Write a synthetic site (layers and ``site.toml``) into the directory ``out``; returns the TOML path."""
    import tomli_w

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    z, soil, origin = synth_site(size, spacing, seed, centre=centre)
    crs = "IAU_2015:30135"
    description = (f"SYNTHETIC terrain (not a measurement): fractal relief H = {HURST} (Cai & Fa 2020), equilibrium "
                   f"craters N(>D) = {CRATER_K} D^-2 per m^2, d/D 0.1-0.2; {size:g} m square at {spacing:g} m, seed "
                   f"{seed}, placed at {abs(centre[1])} deg S {centre[0]} deg E")
    site = {"site": {"name": name, "description": description, "crs": crs, "synthetic": True}}
    if fmt == "geotiff":
        from .geotiff import write_geotiff

        write_geotiff(out / "elevation.tif", z, (spacing, spacing), origin, crs, unit="metre")
        write_geotiff(out / "soil_class.tif", soil.astype(np.uint8), (spacing, spacing), origin, crs, nodata=0)
        site["layers"] = {"elevation": {"file": "elevation.tif", "units": "m"},
                          "soil_class": {"file": "soil_class.tif"}}
    else:
        centimetres = np.round(z.astype(float) * 100.0)
        compact = np.abs(centimetres).max() < 32000
        # whole centimetres in int16 where they fit: half the size of float32, and the site is synthetic anyway
        np.savez_compressed(out / "site.npz", elevation=centimetres.astype(np.int16) if compact else z,
                            soil_class=soil)
        site["grid"] = {"spacing": f"{spacing!r} m", "origin": [f"{origin[0]!r} m", f"{origin[1]!r} m"]}
        site["layers"] = {"elevation": {"file": "site.npz", "array": "elevation", "units": "cm" if compact else "m"},
                          "soil_class": {"file": "site.npz", "array": "soil_class"}}
    site["classes"] = CLASSES
    path = out / "site.toml"
    path.write_text("# SYNTHETIC site made by terramech site synth: not a measurement of any place.\n"
                    + tomli_w.dumps(site), encoding="utf-8")
    return path
