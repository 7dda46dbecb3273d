"""The unit boundary: quantities written with units (configs, presets, CLI) become SI floats.

This is the only module that parses units.  Everything past it is SI and radians.
Uses pint, loaded on first use so that importing terramech stays fast.

>>> to_si("81.8 cm", "m")
0.818
>>> to_si("33 deg", "rad")    # doctest: +ELLIPSIS
0.5759...
"""

from __future__ import annotations

import math
import re
from functools import cache, lru_cache

from .errors import ParameterError

__all__ = ["to_si", "format_quantity", "registry"]

# What a quantity may look like: one number, then optionally a unit expression of names
# (m, kN, deg, percent, %) joined by spaces, '*' or '/', each with an optional integer
# power ('^2', '**-1', '^2.1' for k_phi at n = 1.1), with at most one level of parentheses.  pint alone reads far more
# than that: it multiplies juxtaposed numbers ("1..2 m" is 0.2 m, "2 3 m" is 6 m), ignores
# stray characters ("7~m&" is 7 m) and takes a bare unit as one of it ("m" is 1 m), so a
# typo in a config would silently become a different number.
_NUMBER = r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf(?:inity)?)"
_EXPONENT = r"[+-]?(?:\d+\.?\d*|\.\d+)"
_POWER = rf"(?:\s*(?:\^|\*\*)\s*(?:{_EXPONENT}|\(\s*{_EXPONENT}\s*\)))?"
_FACTOR = rf"(?:(?:[^\W\d]+|%|°){_POWER})"
_PRODUCT = rf"(?:{_FACTOR}(?:\s*[*/]\s*{_FACTOR}|\s+{_FACTOR})*)"
_GROUP = rf"(?:{_FACTOR}|\(\s*{_PRODUCT}\s*\){_POWER})"
_UNIT = rf"(?:{_GROUP}(?:\s*[*/]\s*{_GROUP}|\s+{_GROUP})*)"
_QUANTITY = re.compile(rf"\s*{_NUMBER}\s*(?:(?:\*\s*)?{_UNIT})?\s*", re.IGNORECASE)


@cache
def registry():
    """The shared pint UnitRegistry (created on first use)."""
    import pint

    ureg = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    return ureg


def to_si(value, unit: str, *, field: str = "value", where: str = "") -> float:
    """``value`` (a string such as ``"2 cm"``, or a number) converted to ``unit``.

    Parameters
    ----------
    value : str or float
        The quantity.  A bare number is accepted only for dimensionless ``unit``
        (``""``); a dimensional quantity must carry its unit.
    unit : str
        The SI unit wanted (``"m"``, ``"N"``, ``"rad"``, ``"N/m^2"``, ``""`` for none).
    field : str
        The name to put in an error message (option or config key).
    where : str
        A prefix for error messages (file and section).

    Returns
    -------
    float
        The magnitude in ``unit``.

    Raises
    ------
    ParameterError
        Unparsable text, a missing or wrong unit, or a non-finite value.
    """
    prefix = f"{where} " if where else ""
    if isinstance(value, bool):
        raise ParameterError(f"{prefix}{field} = {value!r} is not a quantity", field=field, value=value)
    dimensionless = unit in ("", "1", "dimensionless")
    if isinstance(value, (int, float)):
        if not dimensionless:
            raise ParameterError(
                f"{prefix}{field} = {value!r} has no unit; write it with one, e.g. \"{value} {unit}\"",
                field=field, value=value)
        magnitude = float(value)
    elif isinstance(value, str):
        magnitude = _in_unit_itself(value, unit)
        if magnitude is None:
            magnitude = _parse(value, unit, dimensionless, field, prefix)
    else:
        raise ParameterError(
            f"{prefix}{field} = {value!r} must be a number or a quantity string such as \"2 cm\"",
            field=field, value=value)
    if not math.isfinite(magnitude):
        raise ParameterError(f"{prefix}{field} = {value!r} is not a finite number", field=field, value=value)
    return magnitude


_PLAIN = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s+(\S+)\s*")


def _in_unit_itself(text: str, unit: str):
    """``float`` of ``"653.2 kg"`` when its unit is written exactly as ``unit`` (``"kg"``, ``"m/s"``), else None.

    No conversion happens, so nothing can differ from pint's answer; it spares a batch of
    thousands of runs pint's parser for values that need none.
    """
    match = _PLAIN.fullmatch(text)
    if match is None or match.group(2) != unit or not unit:
        return None
    return float(match.group(1))


@lru_cache(maxsize=16384)
def _parse(text: str, unit: str, dimensionless: bool, field: str, prefix: str) -> float:
    """The magnitude of ``text`` in ``unit``; memoised (a batch of runs repeats the same strings, and pint's
    parser takes about a millisecond a value).  Errors are raised, never cached."""
    import pint

    unreadable = ParameterError(
        f"{prefix}{field} = {text!r} is not a quantity pint can read; "
        + ("write a plain number or a percentage, e.g. \"0.2\" or \"20 %\"" if dimensionless
           else f"write a number and a unit, e.g. \"1 {unit}\""), field=field, value=text)
    if not _QUANTITY.fullmatch(text):
        raise unreadable
    ureg = registry()
    stripped = text.strip().replace("%", " percent")
    try:
        quantity = ureg.Quantity(stripped)
    except Exception:  # pint's parser raises many kinds (AssertionError, ZeroDivisionError, ...)
        raise unreadable from None
    target = ureg.Quantity(1.0, unit) if not dimensionless else ureg.Quantity(1.0)
    if quantity.unitless and not dimensionless:
        raise ParameterError(
            f"{prefix}{field} = {text!r} has no unit; write it with one, e.g. \"{text.strip()} {unit}\"",
            field=field, value=text)
    try:
        return float(quantity.to(target.units).magnitude)
    except pint.errors.DimensionalityError:
        close = _convert_close_powers(quantity, target)
        if close is not None:
            return close
        wanted = "a plain number" if dimensionless else f"a quantity convertible to {unit}"
        raise ParameterError(
            f"{prefix}{field} = {text!r} has the wrong unit; expected {wanted}",
            field=field, value=text) from None


def _convert_close_powers(quantity, target) -> float | None:
    """``quantity`` in ``target`` units when their dimensions differ only by float rounding, else None.

    k_c is in N/m^(n+1): with n = 1.234567 the file says ``m^2.234567`` while ``n + 1``
    may be 2.2345670000000002; pint compares the powers exactly and would refuse.
    """
    have, want = quantity.to_base_units(), target.to_base_units()
    a, b = dict(have.dimensionality), dict(want.dimensionality)
    if a.keys() != b.keys() or any(not math.isclose(a[k], b[k], rel_tol=1e-9, abs_tol=1e-12) for k in a):
        return None
    return float(have.magnitude / want.magnitude)


def format_quantity(value: float, unit: str, digits: int = 6) -> str:
    """``"0.818 m"``: a float and its unit for messages and reports."""
    text = f"{value:.{digits}g}"
    return f"{text} {unit}".rstrip()
