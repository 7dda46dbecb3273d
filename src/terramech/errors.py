"""The library's own exceptions, each a subclass of the builtin it refines."""

from __future__ import annotations

import difflib
import math

import numpy as np

__all__ = ["TerramechError", "ParameterError", "ConfigError", "SimulationError", "suggest", "check_range",
           "check_finite"]


class TerramechError(Exception):
    """Base class of every error terramech raises on purpose."""


class ParameterError(TerramechError, ValueError):
    """A parameter is outside its physical or numerical domain.

    The message names the field, the value with its unit, the allowed range and a
    hint, for example::

        SoilParameter.friction_angle = 33.0 rad is outside [0, pi/2).
        Angles are radians in the Python API; did you mean math.radians(33.0)?
    """

    def __init__(self, message: str, *, field: str | None = None, value=None):
        super().__init__(message)
        self.field = field
        self.value = value


class SimulationError(TerramechError, ArithmeticError):
    """A run could not go on: its state became non-finite, or the numerics failed.

    The message names the rover, the step, the simulated time and the quantity, for
    example ``rover 'apollo15-traverse': speed became non-finite at step 412 (t = 4.12 s)``.
    ``step``, ``time`` and ``quantity`` hold the same facts for programs.
    """

    def __init__(self, message: str, *, step: int | None = None, time: float | None = None,
                 quantity: str | None = None):
        super().__init__(message)
        self.step = step
        self.time = time
        self.quantity = quantity


class ConfigError(TerramechError, ValueError):
    """One or more errors in a configuration file or command-line override.

    ``errors`` holds every problem found (all of one file are reported together).
    """

    def __init__(self, errors: list[str], source: str = "config"):
        self.errors = list(errors)
        self.source = source
        super().__init__("\n".join(f"{source}: {e}" for e in self.errors))


def suggest(name: str, candidates) -> str:
    """``"; did you mean 'x'?"`` for the closest candidate, or ``""``."""
    match = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{match[0]}'?" if match else ""


def _format(value) -> str:
    if isinstance(value, float):
        return repr(value)
    return str(value)


def check_range(owner: str, field: str, value, unit: str, *, low=None, high=None,
                low_open=False, high_open=False, allowed: str | None = None, hint: str = ""):
    """Raise :class:`ParameterError` unless every element of ``value`` lies in the range.

    Returns ``value`` unchanged so it can be used inline.  The check is
    ``low <(=) value <(=) high`` with either bound optional; NaN and inf always fail.
    """
    if isinstance(value, (int, float, np.floating, np.integer)):
        arr = None
        if _inside(float(value), low, high, low_open, high_open):
            return value
        bad_value = float(value)
    else:
        arr = np.asarray(value, dtype=float)
        ok = np.isfinite(arr)
        if low is not None:
            ok &= (arr > low) if low_open else (arr >= low)
        if high is not None:
            ok &= (arr < high) if high_open else (arr <= high)
        if ok.all():
            return value
        bad_value = float(arr[~ok].flat[0])
    if allowed is None:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        lo = "(" if low is None else lo
        hi = ")" if high is None else hi
        allowed = f"{lo}{'-inf' if low is None else _format(low)}, {'inf' if high is None else _format(high)}{hi}"
    unit_text = f" {unit}" if unit else ""
    count = "" if arr is None or arr.size == 1 else f" (first of {int((~ok).sum())} bad elements)"
    message = f"{owner}.{field} = {_format(bad_value)}{unit_text}{count} is outside {allowed}."
    if not math.isfinite(bad_value):
        message = f"{owner}.{field} = {_format(bad_value)}{count} is not a finite number; allowed {allowed}."
    if hint:
        message += " " + hint
    raise ParameterError(message, field=field, value=bad_value)


def _inside(value, low, high, low_open, high_open) -> bool:
    if not math.isfinite(value):
        return False
    if low is not None and (value <= low if low_open else value < low):
        return False
    if high is not None and (value >= high if high_open else value > high):
        return False
    return True


def check_finite(owner: str, field: str, value, unit: str):
    """``value`` as a float (scalars) or float array, or a ParameterError naming it if not finite."""
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        value = float(value)
        if math.isfinite(value):
            return value
    else:
        value = np.asarray(value, dtype=float)
        if np.isfinite(value).all():
            return value
    return check_range(owner, field, value, unit, allowed="finite numbers")
