"""Writing a config back: the fully resolved TOML (SI values with their units, defaults filled in)."""

from __future__ import annotations

from pydantic import BaseModel

from .schema import ScenarioConfig, _tuple_units, _unit_of


def resolved_toml(config: ScenarioConfig) -> str:
    """The fully resolved config as TOML text: SI values with their units, defaults filled in.

    ``[model]`` holds every option of the chosen model (the others are left out: they are
    refused with it).
    """
    import tomli_w

    return tomli_w.dumps(_to_toml(config))


def _to_toml(model: BaseModel) -> dict:
    out = {}
    for name, field in type(model).model_fields.items():
        value = getattr(model, name)
        if value is None:
            continue
        unit = _unit_of(field)
        out[name] = _value(value, unit, field)
    return out


def _quantity(value: float, unit: str) -> str | float:
    if unit in ("",):
        return value
    return f"{value!r} {unit.replace('*', ' ')}"


def _value(value, unit, field):
    if isinstance(value, BaseModel):
        return _to_toml(value)
    if isinstance(value, list):
        if value and isinstance(value[0], BaseModel):
            return [_to_toml(v) for v in value]
        if value and isinstance(value[0], tuple):
            units = _tuple_units(field)
            return [[x if u is None else _quantity(x, u) for x, u in zip(item, units)] for item in value]
        return list(value)
    if isinstance(value, float) and unit is not None:
        return _quantity(value, unit)
    return value
