"""Synthetic measurement files for the calibration tests, made by the models' own formulas with known values."""

from __future__ import annotations

import numpy as np

# the soil every synthetic test uses: hand-picked values inside the default bounds
PLATE = {"k_c": 1500.0, "k_phi": 8.0e5, "n": 1.1}
SHEAR = {"cohesion": 800.0, "friction_angle": 0.6, "shear_modulus": 0.012}


def csv_text(columns: dict) -> str:
    """CSV with 'name [unit]' headers from {title: values}."""
    titles = list(columns)
    rows = zip(*(columns[t] for t in titles))
    return "\n".join([",".join(titles)] + [",".join(repr(float(v)) for v in row) for row in rows]) + "\n"


def plate_columns(widths=(0.05, 0.1, 0.2), noise=0.0, rng=None, points=12):
    """Pressure-sinkage curves by eq. (6): p = (k_c / b + k_phi) z^n, sinkage 5-60 mm."""
    b, z = np.meshgrid(np.asarray(widths), np.linspace(0.005, 0.06, points), indexing="ij")
    b, z = b.ravel(), z.ravel()
    p = (PLATE["k_c"] / b + PLATE["k_phi"]) * z ** PLATE["n"]
    if noise:
        p = p * (1.0 + noise * rng.standard_normal(p.size))
    return {"plate_width [m]": b, "sinkage [m]": z, "pressure [Pa]": p}


def shear_columns(stresses=(5e3, 10e3, 20e3), noise=0.0, rng=None, points=15):
    """Shear curves: tau = (c + sigma tan phi)(1 - exp(-j / K)), displacement 0.5-40 mm."""
    s, j = np.meshgrid(np.asarray(stresses), np.linspace(0.0005, 0.04, points), indexing="ij")
    s, j = s.ravel(), j.ravel()
    tau = (SHEAR["cohesion"] + s * np.tan(SHEAR["friction_angle"])) * (1.0 - np.exp(-j / SHEAR["shear_modulus"]))
    if noise:
        tau = tau + noise * rng.standard_normal(tau.size)
    return {"normal_stress [Pa]": s, "shear_displacement [m]": j, "shear_stress [Pa]": tau}
