"""What a calibration writes: ``calibration.json``, ``soil.toml``, ``model.toml``, the figures, ``posterior.csv``.

The directory is written under a hidden name and renamed into place when complete
(:func:`terramech.sim.results.put_in_place`), ``calibration.json`` last, so an interrupted
calibration never looks finished.
"""

from __future__ import annotations

import json
import math
import shutil
import tempfile
from pathlib import Path

from ..errors import ResultError, TerramechError
from .parameters import SOIL_NAMES, SPECS

__all__ = ["write_calibration", "soil_toml", "model_toml", "check_replaceable", "CALIBRATION_FILES"]

CALIBRATION_FILES = ("calibration.json", "soil.toml", "model.toml", "fit.png", "residuals.png", "posterior.csv")


def _quantity(value: float, unit: str) -> str:
    return f'"{float(value)!r} {unit}"'


def soil_toml(calibration) -> str:
    """A soil table for a scenario's ``[[terrain.soil]]`` (or a site map's class): every value, with units."""
    soil = calibration.to_soil()
    n = soil.n
    base = calibration._base_soil
    lines = [f"# soil from {calibration.source_text()}",
             f"# data sha256 {calibration.measurements.sha256}" if calibration.measurements is not None else "#",
             "# fitted: " + ", ".join(calibration.names) + "; the others fixed (see calibration.json)"]
    from ..soil import soil_presets

    if base is not None and base.name in soil_presets():
        lines.append(f'preset = "{base.name}"')
    lines.append(f"n = {n!r}")
    lines.append(f"k_c = {_quantity(soil.k_c, SPECS['k_c'].unit_for(n))}")
    lines.append(f"k_phi = {_quantity(soil.k_phi, SPECS['k_phi'].unit_for(n))}")
    lines.append(f"cohesion = {_quantity(soil.cohesion, 'Pa')}")
    lines.append(f"friction_angle = {_quantity(soil.friction_angle, 'rad')}   "
                 f"# {math.degrees(soil.friction_angle):.4g} deg")
    for key, unit in (("unit_weight", "N/m^3"), ("shear_modulus", "m")):
        value = getattr(soil, key)
        if value is not None:
            lines.append(f"{key} = {_quantity(value, unit)}")
    source = soil.source.replace("\\", "/").replace('"', "'")
    lines.append(f'source = "{source}"')
    model = model_toml(calibration)
    if model:
        lines.append("# the model these values were fitted with (model.toml), for the scenario's [model]:")
        lines.extend("# " + line for line in model.strip().splitlines())
    return "\n".join(lines) + "\n"


def model_toml(calibration) -> str:
    """The scenario's ``[model]`` table the soil was fitted with ("" for a plate or shear test)."""
    if calibration.kind != "wheel":
        return ""
    values = calibration.all_values
    lines = ["[model]", f'wheel = "{calibration.model}"']
    if calibration.model == "wong-reece":
        for key in ("a0", "a1", "sinkage_exponent_slope", "grouser_factor"):
            lines.append(f"{key} = {float(values[key])!r}")
        lines.append(f"rear_angle = {_quantity(values['rear_angle'], 'rad')}")
        lines.append(f"lyasko = {'true' if calibration.options.get('lyasko') else 'false'}")
    else:
        lines.append(f"bulldozing = {'true' if calibration.options.get('bulldozing', True) else 'false'}")
    return "\n".join(lines) + "\n"


def check_replaceable(out: Path):
    """Refuse to replace anything but an earlier calibration."""
    if not out.exists() and not out.is_symlink():
        return
    if out.is_symlink() or not out.is_dir():
        raise TerramechError(f"{out} exists and is not a plain directory; choose another --out")
    foreign = sorted(p.name for p in out.iterdir() if p.name not in CALIBRATION_FILES)
    if foreign:
        raise TerramechError(f"{out} exists and is not a calibration (it holds {', '.join(foreign[:3])}); "
                             "choose another --out")


def write_calibration(out, calibration, *, plots: bool = True) -> list:
    """Write the calibration's files to ``out`` atomically; returns notes (a figure skipped, say)."""
    from ..sim.results import put_in_place

    out = Path(out)
    if str(out) in ("", ".") or out.name in ("", ".", ".."):
        raise ResultError(f"{str(out)!r} names no directory of its own; give a directory name", path=out)
    check_replaceable(out)
    notes = []
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    except OSError as error:
        raise ResultError(f"cannot write {out}: {error.strerror or error}", path=out) from None
    try:
        tmp.chmod(0o755)
        if calibration.kind == "wheel" or any(k in SOIL_NAMES for k in calibration.names):
            try:
                (tmp / "soil.toml").write_text(soil_toml(calibration), encoding="utf-8")
            except TerramechError as error:          # a plate test without a base soil: no complete table
                notes.append(f"soil.toml not written: {error}")
        model = model_toml(calibration)
        if model:
            (tmp / "model.toml").write_text(model, encoding="utf-8")
        if calibration.posterior is not None:
            from .posterior import write_posterior_csv

            write_posterior_csv(tmp / "posterior.csv", calibration)
        if plots:
            try:
                from .plots import draw_fit, draw_residuals

                draw_fit(calibration, tmp / "fit.png")
                draw_residuals(calibration, tmp / "residuals.png")
            except ImportError:
                notes.append('figures skipped: matplotlib is not installed (pip install "terramech[plot]")')
        document = calibration.as_dict()
        (tmp / "calibration.json").write_text(json.dumps(document, indent=2, allow_nan=False) + "\n",
                                              encoding="utf-8")
        put_in_place(tmp, out, check=check_replaceable)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return notes
