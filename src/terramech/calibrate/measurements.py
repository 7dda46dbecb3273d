"""Measurement files: CSV with the unit of each column in its header, read through the unit boundary.

A measurement file is a CSV file whose header names each column and its unit in
brackets, ``slip [-]``, ``normal_load [N]``, ``sinkage [mm]``; lines starting with ``#``
are comments.  The columns the library knows (:data:`QUANTITIES`, and ``std_NAME`` for
the per-point standard deviation of a quantity) are converted to SI with
:func:`terramech.units.to_si`; a unit that is not one of the quantity's dimension is an
error.  Every other column (a trial number, a commanded speed) is kept as written, in
its own unit, for grouping and selecting runs, and a fit lists it as ignored.

Every error names the file, the line and the column: a missing unit, a unit that does
not fit its quantity, an empty cell, a value that is not a finite number, a negative
load or stress, a slip outside [-1, 1].
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError, suggest
from ..units import to_si

__all__ = ["Measurements", "read_measurements", "QUANTITIES", "MeasurementError", "bundled"]


class MeasurementError(ParameterError):
    """A measurement file is wrong; the message names the file, the line and the column."""


# name -> (SI unit, what it is, allowed (low, high) or None, example unit)
QUANTITIES = {
    "slip": ("", "slip s, eq. (22)", (-1.0, 1.0), "-"),
    "slip_angle": ("rad", "angle between the wheel's heading and its travel", None, "deg"),
    "normal_load": ("N", "load on the wheel normal to the ground", (0.0, None), "N"),
    "drawbar_pull": ("N", "drawbar pull, positive forward", None, "N"),
    "driving_torque": ("N*m", "torque the soil resists the wheel with", None, "N m"),
    "sinkage": ("m", "sinkage below the undisturbed surface", None, "mm"),
    "lateral_force": ("N", "force across the wheel", None, "N"),
    "plate_width": ("m", "smaller dimension of the plate, b (a circular plate's radius)", (0.0, None), "mm"),
    "pressure": ("Pa", "pressure under the plate", (0.0, None), "kPa"),
    "normal_stress": ("Pa", "normal stress on the shear plane", (0.0, None), "kPa"),
    "shear_displacement": ("m", "shear displacement j", None, "mm"),
    "shear_stress": ("Pa", "shear stress tau", None, "kPa"),
}
_HEADER = re.compile(r"\s*(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]*)\]\s*")
_POSITIVE = ("plate_width",)          # strictly > 0 (a divisor of eq. 6)


@dataclass
class Measurements:
    """The rows of a measurement file: known quantities in SI, other columns as written.

    ``columns`` maps each known quantity (and ``std_NAME``) to its SI values;
    ``extra`` maps every other column to its values in the file's own unit
    (``extra_units``), as floats where every cell is a number, else as text.
    ``lines`` holds the file line of each row (the header is line 1).
    """

    path: str
    columns: dict
    units: dict
    extra: dict
    extra_units: dict
    lines: np.ndarray
    sha256: str
    header: list = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.lines.size)

    def has(self, name: str) -> bool:
        return name in self.columns

    def std(self, name: str) -> np.ndarray:
        """The per-point standard deviation of a quantity (``std_NAME``), zeros where the file has none. [SI]"""
        return self.columns.get(f"std_{name}", np.zeros(len(self)))

    def subset(self, mask) -> Measurements:
        """The rows where ``mask`` is true (a boolean array or row indices)."""
        index = np.arange(len(self))[mask]
        return Measurements(self.path, {k: v[index] for k, v in self.columns.items()}, dict(self.units),
                            {k: (v[index] if isinstance(v, np.ndarray) else [v[i] for i in index])
                             for k, v in self.extra.items()},
                            dict(self.extra_units), self.lines[index], self.sha256, list(self.header))

    def column(self, name: str):
        """A column by name: a known quantity in SI, or another column as written."""
        if name in self.columns:
            return self.columns[name]
        if name in self.extra:
            return self.extra[name]
        known = list(self.columns) + list(self.extra)
        raise MeasurementError(f"{self.path}: no column '{name}'{suggest(name, known) or ''}; columns: "
                               f"{', '.join(known)}", field=name)

    def unit_of(self, name: str) -> str:
        """The SI unit of a known quantity, or the file's unit of another column."""
        if name in self.columns:
            base = name[4:] if name.startswith("std_") else name
            return QUANTITIES[base][0]
        return self.extra_units[name]

    def groups(self, name: str) -> list:
        """The distinct values of a column, in order of first appearance."""
        values = self.column(name)
        seen = []
        for value in (values.tolist() if isinstance(values, np.ndarray) else values):
            if value not in seen:
                seen.append(value)
        return seen

    def require(self, names, what: str) -> None:
        """A MeasurementError naming the first missing column of ``names`` that ``what`` needs."""
        for name in names:
            if name not in self.columns:
                unit = QUANTITIES[name][3]
                raise MeasurementError(
                    f"{self.path}: line 1: the required column '{name} [{unit}]' is missing; {what} needs it "
                    f"(columns: {', '.join(self.header)})", field=name)

    def select(self, name: str, value: str) -> Measurements:
        """The rows whose column ``name`` equals ``value`` (written with a unit for a known quantity)."""
        column = self.column(name)
        where = f"{self.path}: --select {name}={value}"
        if name in self.columns:
            target = to_si(value, self.unit_of(name), field=f"--select {name}")
            tolerance = 1e-9 * max(1.0, abs(target))
            mask = np.abs(column - target) <= tolerance
        elif isinstance(column, np.ndarray):
            try:
                target = float(value)
            except ValueError:
                raise MeasurementError(f"{where}: the column holds numbers (in {self.extra_units[name]}); "
                                       "give one", field=name) from None
            mask = column == target
        else:
            mask = np.array([v == value.strip() for v in column], dtype=bool)
        if not mask.any():
            raise MeasurementError(f"{where}: no row has this value; values: "
                                   f"{', '.join(str(v) for v in self.groups(name)[:12])}", field=name)
        return self.subset(mask)


def read_measurements(path, *, text: str | None = None) -> Measurements:
    """Read a measurement file (see the module docstring); ``text`` reads it from a string instead.

    Raises
    ------
    MeasurementError
        Naming the file, the line and the column of the first problem.
    """
    label = str(path)
    if text is None:
        try:
            raw = Path(path).read_bytes()
        except OSError as error:
            raise MeasurementError(f"{label}: cannot read the file: {error.strerror or error}") from None
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise MeasurementError(f"{label}: is not a UTF-8 text file") from None
    else:
        raw = text.encode("utf-8")
    sha256 = hashlib.sha256(raw).hexdigest()
    numbered = [(i + 1, line) for i, line in enumerate(io.StringIO(text).read().splitlines())
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise MeasurementError(f"{label}: the file holds no header and no rows")
    header_line, header_text = numbered[0]
    header = next(csv.reader([header_text]))
    names, units = _parse_header(label, header_line, header)
    rows = numbered[1:]
    if not rows:
        raise MeasurementError(f"{label}: line {header_line}: a header and no rows of data")
    cells = []
    for number, line in rows:
        values = next(csv.reader([line]))
        if len(values) != len(names):
            raise MeasurementError(f"{label}: line {number}: {len(values)} cells for the header's {len(names)} "
                                   "columns")
        cells.append(values)
    lines = np.array([n for n, _ in rows])
    columns, col_units, extra, extra_units = {}, {}, {}, {}
    for j, (name, unit) in enumerate(zip(names, units)):
        raw_cells = [row[j].strip() for row in cells]
        base = name[4:] if name.startswith("std_") else name
        if base in QUANTITIES:
            columns[name] = _quantity_column(label, lines, j, header[j], name, unit, raw_cells)
            col_units[name] = unit
        else:
            extra[name], extra_units[name] = _extra_column(raw_cells), unit
    return Measurements(label, columns, col_units, extra, extra_units, lines, sha256, [h.strip() for h in header])


def _parse_header(label, line, header):
    names, units = [], []
    for j, title in enumerate(header):
        match = _HEADER.fullmatch(title)
        where = f"{label}: line {line}, column {j + 1} '{title.strip()}'"
        if match is None or not match["name"]:
            plain = title.strip()
            example = QUANTITIES.get(plain, (None, None, None, "UNIT"))[3]
            raise MeasurementError(f"{where}: the header gives no unit; write the column as '{plain or 'NAME'} "
                                   f"[{example}]' ('[-]' for a plain number)", field=plain)
        name = match["name"]
        if name in names:
            raise MeasurementError(f"{where}: the column '{name}' is given twice", field=name)
        base = name[4:] if name.startswith("std_") else name
        if name.startswith("std_") and base not in QUANTITIES:
            raise MeasurementError(f"{where}: '{base}' is not a measured quantity{suggest(base, QUANTITIES) or ''}; "
                                   f"known: {', '.join(QUANTITIES)}", field=name)
        names.append(name)
        units.append(match["unit"].strip())
    return names, units


def _factor(label, line, j, title, name, unit) -> float:
    """SI value of one of ``unit`` for a known quantity, or a MeasurementError naming the column."""
    base = name[4:] if name.startswith("std_") else name
    si, what, _, example = QUANTITIES[base]
    where = f"{label}: line {line}, column {j + 1} '{title.strip()}'"
    if si == "":
        if unit not in ("-", "", "1", "%", "percent"):
            raise MeasurementError(f"{where}: '{unit}' is not a unit of {base} ({what}, a plain number); "
                                   "write [-] (or [%])", field=name)
        return 0.01 if unit in ("%", "percent") else 1.0
    try:
        return to_si(f"1 {unit}", si, field=name)
    except ParameterError:
        raise MeasurementError(f"{where}: '{unit}' is not a unit of {base} ({what}, in {si.replace('*', ' ')}); "
                               f"write for example [{example}]", field=name) from None


def _quantity_column(label, lines, j, title, name, unit, raw_cells) -> np.ndarray:
    base = name[4:] if name.startswith("std_") else name
    factor = _factor(label, 1, j, title, name, unit)
    values = np.empty(len(raw_cells))
    for i, cell in enumerate(raw_cells):
        where = f"{label}: line {lines[i]}, column {j + 1} '{title.strip()}'"
        if not cell:
            raise MeasurementError(f"{where}: the cell is empty; a quantity this test did not measure is left "
                                   "out of the file, not left blank", field=name)
        try:
            value = float(cell)
        except ValueError:
            raise MeasurementError(f"{where}: {cell!r} is not a number", field=name) from None
        if not math.isfinite(value):
            raise MeasurementError(f"{where}: {cell!r} is not a finite number; drop the row or measure it again",
                                   field=name)
        values[i] = value * factor
    for i, value in enumerate(values):
        where = f"{label}: line {lines[i]}, column {j + 1} '{title.strip()}'"
        if base == "slip" and not name.startswith("std_"):
            if abs(value) > 1.0:
                raise MeasurementError(f"{where}: {raw_cells[i]} [{unit}] is outside [-1, 1]; slip is a ratio "
                                       "(0.2 means 20 %, -1 a locked wheel; a column in [%] is read as percent)",
                                       field=name)
        elif name.startswith("std_") or QUANTITIES[base][2] is not None:
            strict = base in _POSITIVE and not name.startswith("std_")
            if value < 0.0 or (strict and value == 0.0):
                what = f"a standard deviation of {base}" if name.startswith("std_") else base
                raise MeasurementError(f"{where}: {raw_cells[i]} is {'zero or ' if strict else ''}negative; {what} "
                                       f"is {'> 0' if strict else '>= 0'}", field=name)
    return values


def _extra_column(raw_cells):
    try:
        return np.array([float(c) for c in raw_cells])
    except ValueError:
        return list(raw_cells)


def bundled(name: str):
    """The path of a measurement file shipped with terramech (``"cmu-smooth-wheel-sand"``; see its README)."""
    from importlib import resources

    path = resources.files("terramech.data.experiments").joinpath(f"{name}.csv")
    if not path.is_file():
        known = sorted(p.name[:-4] for p in resources.files("terramech.data.experiments").iterdir()
                       if p.name.endswith(".csv"))
        raise MeasurementError(f"no bundled measurements named {name!r}{suggest(name, known) or ''}; "
                               f"bundled: {', '.join(known)}", field="name", value=name)
    return str(path)
