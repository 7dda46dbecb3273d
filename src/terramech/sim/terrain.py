"""Terrain along the path: an elevation profile and soil zones (white paper III.A.1).

The paper asks that soil parameters be "variables in the sim" so they can be driven
by soil data; here every soil parameter is a function of the position along the
path, piecewise constant over zones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..soil import SoilParameter

__all__ = ["SoilZone", "Terrain", "SOIL_FIELDS"]

# The soil values the simulator needs, by SoilParameter attribute name.
SOIL_FIELDS = ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus",
               "N_q", "N_c", "N_gamma", "K_c", "K_gamma")


@dataclass(frozen=True)
class SoilZone:
    """A soil from ``start`` [m] (horizontal distance along the path) to the next zone."""

    start: float
    soil: SoilParameter


class Terrain:
    """A path: elevation as a piecewise-linear function of horizontal distance, and soil zones.

    Parameters
    ----------
    distance : array_like
        Horizontal distances of the profile points, strictly increasing, first 0. [m]
    elevation : array_like
        Elevation at each point. [m]
    zones : list of SoilZone
        Soil zones; the first starts at 0, starts increase strictly.
    """

    def __init__(self, distance, elevation, zones):
        d = np.asarray(distance, dtype=float)
        z = np.asarray(elevation, dtype=float)
        if d.ndim != 1 or d.size < 2 or d.shape != z.shape:
            raise ParameterError("Terrain needs at least two profile points with one elevation each",
                                 field="profile")
        if d[0] != 0.0 or np.any(np.diff(d) <= 0.0) or not np.all(np.isfinite(d)) or not np.all(np.isfinite(z)):
            raise ParameterError("Terrain profile distances must start at 0 m and increase strictly "
                                 f"(got {d.tolist()})", field="profile")
        slopes = np.arctan(np.diff(z) / np.diff(d))
        if np.any(np.abs(slopes) >= np.radians(60.0)):
            raise ParameterError("Terrain profile has a segment steeper than 60 deg; "
                                 "the quasi-static load model is not meant for walls", field="profile")
        if not zones:
            raise ParameterError("Terrain needs at least one soil zone", field="soil")
        starts = np.array([zone.start for zone in zones], dtype=float)
        if starts[0] != 0.0 or np.any(np.diff(starts) <= 0.0):
            raise ParameterError(f"Soil zones must start at 0 m and increase strictly (got {starts.tolist()})",
                                 field="soil")
        self.distance = d
        self.elevation = z
        self.segment_slope = slopes
        self.zones = list(zones)
        self.zone_start = starts
        for zone in zones:
            zone.soil.require("shear_modulus", "the rover simulation's traction")
            zone.soil.require("unit_weight", "the rover simulation's bulldozing and safe load")
        # soil table: one row per zone, columns SOIL_FIELDS
        self.soil_table = {name: np.array([getattr(zone.soil, name) for zone in zones], dtype=float)
                           for name in SOIL_FIELDS}

    @property
    def length(self) -> float:
        """Horizontal length of the path. [m]"""
        return float(self.distance[-1])

    def elevation_at(self, x):
        """Elevation at horizontal distance ``x`` (clamped to the path ends). [m]"""
        return np.interp(x, self.distance, self.elevation)

    def ground_at(self, x):
        """Elevation of the ground under ``x``, the end segments extended beyond the path. [m]

        The chassis pitch uses it: a rover that starts on a slope stands on that slope
        with its rear axle too, behind the path's first point.
        """
        x = np.asarray(x, dtype=float)
        d, z = self.distance, self.elevation
        i = np.clip(np.searchsorted(d, x, side="right") - 1, 0, d.size - 2)
        return (z[i + 1] - z[i]) / (d[i + 1] - d[i]) * (x - d[i]) + z[i]

    def slope_at(self, x):
        """Slope angle of the segment under ``x``, positive uphill in the driving direction. [rad]"""
        index = np.clip(np.searchsorted(self.distance, x, side="right") - 1, 0, self.segment_slope.size - 1)
        return self.segment_slope[index]

    def zone_at(self, x):
        """Index of the soil zone under ``x``."""
        return np.clip(np.searchsorted(self.zone_start, x, side="right") - 1, 0, len(self.zones) - 1)

    def soil_at(self, x) -> dict:
        """Every soil value of SOIL_FIELDS at ``x``: arrays shaped like ``x`` (floats for one zone)."""
        if len(self.zones) == 1:
            return {name: float(column[0]) for name, column in self.soil_table.items()}
        index = self.zone_at(x)
        return {name: column[index] for name, column in self.soil_table.items()}
