"""Error messages in TOML terms: pydantic's errors and the library's ParameterErrors, with units.

Each message names the section and key, the value as written, what is allowed (in the
field's unit, not only in SI) and, for an unknown key, the nearest known one.
"""

from __future__ import annotations

import math

from ..errors import ParameterError, suggest
from .schema import _model_at, _tuple_units, _unit_of

_BOUNDS = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="), "less_than": ("lt", "<"),
           "less_than_equal": ("le", "<=")}


def _unit_at(loc) -> str | None:
    """The unit of the value at ``loc`` (a field, or one element of a ``[distance, speed]`` pair)."""
    if loc and isinstance(loc[-1], int) and len(loc) >= 3:  # element of a tuple inside a list
        model = _model_at(loc[:-2])
        field = model.model_fields.get(str(loc[-3])) if model else None
        units = _tuple_units(field) if field else []
        return units[loc[-1]] if loc[-1] < len(units) else None
    model = _model_at(loc)
    field = model.model_fields.get(str(loc[-1])) if model and loc else None
    return _unit_of(field) if field else None


def _bound(value: float, unit: str | None) -> str:
    text = f"{value:.6g}"
    if unit == "rad":
        return f"{text} rad ({math.degrees(value):.6g} deg)"
    return f"{text} {unit.replace('*', ' ')}".rstrip() if unit else text


def _message(error: dict, data: dict) -> str:
    loc = [p for p in error["loc"] if not (isinstance(p, str) and (p.startswith("function-") or p in
                                                                     ("str", "float", "int", "list")))]
    keys = [str(p) for p in loc]
    section = ".".join(keys[:-1]) or "top level"
    key = keys[-1] if keys else ""
    kind = error["type"]
    if kind == "extra_forbidden":
        model = _model_at(loc)
        if model is None:
            return f"[{section}] unknown key '{key}'"
        hint = suggest(key, model.model_fields) or f"; allowed: {', '.join(model.model_fields)}"
        return f"[{section}] unknown key '{key}'{hint}"
    if kind == "missing":
        unit = _unit_at(loc)
        needs = f" (a quantity in {unit.replace('*', ' ')}, e.g. {key} = \"1 {unit.replace('*', ' ')}\")" \
            if unit else ""
        return f"[{section}] missing required key '{key}'{needs}"
    message = error["msg"].removeprefix("Value error, ")
    if kind in _BOUNDS:
        # pydantic compares the SI value: say so, with the unit, so "5 ms" vs "0.05" is not a riddle
        name, op = _BOUNDS[kind]
        unit = _unit_at(loc)
        message = f"must be {op} {_bound(float(error['ctx'][name]), unit)}"
    if error["type"] == "value_error" and error.get("input") is not None and isinstance(error["input"], dict):
        return f"[{'.'.join(keys) or 'top level'}] {message}"
    shown = error.get("input")
    return f"[{section}] {key} = {shown!r}: {message}"


def _q(value: float, unit: str) -> str:
    return f"{value:.6g} {unit}"


def _api_to_toml(error: ParameterError, raw) -> str:
    """A library ParameterError (``SoilParameter.k_phi = 1e-300 N/m^(n+2) is outside ...``) in TOML terms."""
    import re

    text = " ".join(str(error).split())
    head, sep, rest = text.partition(" is ")
    sentences = re.split(r"(?<=[.?!])\s+", rest if sep else text)
    rest = " ".join(s for s in sentences if "Python API" not in s and "=..." not in s)
    key = error.field or "value"
    if raw is None:  # the preset's value, not the file's
        return f"{key} (from the preset) = {error.value!r} is {rest}" if sep else rest
    return f"{key} = {raw!r} is {rest}" if sep else rest
