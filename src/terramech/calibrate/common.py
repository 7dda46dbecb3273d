"""What the three fits share: reading their data argument, and the columns a fit does not use."""

from __future__ import annotations

from pathlib import Path

from .measurements import Measurements, read_measurements

__all__ = ["as_measurements", "ignored_columns"]


def as_measurements(data) -> Measurements:
    """A :class:`Measurements` from itself or a file path."""
    if isinstance(data, Measurements):
        return data
    if isinstance(data, (str, Path)):
        return read_measurements(data)
    raise TypeError(f"data must be a measurement file's path or a Measurements, not {type(data).__name__}")


def ignored_columns(measurements: Measurements, used, reasons=None) -> list:
    """``"trial [-]: not a quantity this fit uses"`` for every column of the file the fit leaves out."""
    reasons = reasons or {}
    out = []
    for title in measurements.header:
        name = title.partition("[")[0].strip()
        if name in used:
            continue
        base = name[4:] if name.startswith("std_") else name
        reason = reasons.get(name) or reasons.get(base) or (
            "the standard deviation of a quantity this fit does not use" if name.startswith("std_")
            else "not a quantity this fit uses")
        out.append(f"{title}: {reason}")
    return out
