"""Config keys a study varies: does the key exist, what is its unit, how is a value written back.

A study varies numeric config keys by their dotted names (``rover.wheel.diameter``,
``terrain.soil.0.friction_angle``).  Each is checked against the scenario schema
before anything runs: an unknown key is refused with the closest known one, and the
key's SI unit comes from the schema's field metadata (the unit its values are held in).
Values then travel as overrides written in that unit (``rover.wheel.diameter="0.8 m"``),
with ``repr`` of the float so that the value read back is the same float.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError, suggest
from ..units import to_si

__all__ = ["StudyKey", "resolve_key", "UsageProblem", "vary_items"]


class UsageProblem(ParameterError):
    """A study's option is wrong (bad key, unit, range or distribution); ``option`` names it."""

    def __init__(self, message: str, *, option: str = "--vary"):
        super().__init__(message, field=option)
        self.option = option


@dataclass(frozen=True)
class StudyKey:
    """A numeric config key a study varies."""

    key: str          # dotted name, as --set takes it
    unit: str         # its SI unit ("" for a plain number, "rad" for an angle)
    integer: bool     # a count (grouser_count): only whole values

    @property
    def column(self) -> str:
        """The key's column title in ``runs.csv``: ``rover.wheel.diameter [m]``."""
        return f"{self.key} [{self.unit.replace('*', ' ') or '-'}]"

    def to_si(self, text, option: str = "--vary") -> float:
        """A value written with its unit (``"81.8 cm"``, ``"33 deg"``) in the key's SI unit."""
        try:
            value = to_si(text.strip() if isinstance(text, str) else text, self.unit, field=f"{option} {self.key}")
        except ParameterError as error:
            raise UsageProblem(str(error), option=option) from None
        if self.integer and value != math.floor(value):
            raise UsageProblem(f"{option} {self.key} = {text!r}: the key is a whole number (a count)",
                               option=option)
        return value

    def override(self, value: float) -> str:
        """The ``KEY=VALUE`` override setting the key to ``value`` (SI), exactly."""
        if self.integer:
            return f"{self.key}={int(value)}"
        if self.unit == "":
            return f"{self.key}={float(value)!r}"
        return f'{self.key}="{float(value)!r} {self.unit}"'

    def format(self, value: float) -> str:
        """``0.8 m``: a value for messages and plot labels."""
        return f"{value:.6g} {self.unit.replace('*', ' ')}".rstrip()


def resolve_key(key: str, config, option: str = "--vary") -> StudyKey:
    """The :class:`StudyKey` of a dotted key of ``config`` (a validated ScenarioConfig).

    Raises :class:`UsageProblem` naming the option for a key that does not exist (with the
    closest name), a list index out of range, or a key that is not a number.
    """
    from ..config import ScenarioConfig, _inner_model, _modulus_unit, _unit_of

    parts = key.strip().split(".")
    if not key.strip() or any(not p for p in parts):
        raise UsageProblem(f"{option} {key!r}: expected a dotted config key such as rover.wheel.diameter",
                           option=option)
    model = ScenarioConfig
    node = config
    field = None
    i = 0
    while i < len(parts):
        part = parts[i]
        where = ".".join(parts[:i]) or "top level"
        if model is None:
            raise UsageProblem(f"{option} {key}: [{where}] is a value, not a table", option=option)
        field = model.model_fields.get(part)
        if field is None:
            hint = suggest(part, model.model_fields) or f"; allowed: {', '.join(model.model_fields)}"
            raise UsageProblem(f"{option} {key}: [{where}] has no key '{part}'{hint}", option=option)
        node = getattr(node, part, None) if node is not None else None
        inner = _inner_model(field.annotation)
        if isinstance(node, list) and inner is not None:
            if i + 1 >= len(parts) or not parts[i + 1].isdigit() or int(parts[i + 1]) >= len(node):
                index = parts[i + 1] if i + 1 < len(parts) else ""
                raise UsageProblem(f"{option} {key}: [{'.'.join(parts[:i + 1])}] is a list of {len(node)}; "
                                   f"'{index}' is not an index 0 to {len(node) - 1}", option=option)
            node = node[int(parts[i + 1])]
            i += 1
        elif node is None and inner is not None:
            if i + 1 < len(parts) and parts[i + 1].isdigit():
                raise UsageProblem(f"{option} {key}: this scenario has no [{'.'.join(parts[:i + 1])}] list "
                                   "(it uses another form of the section)", option=option)
            # an optional table not present in this scenario (rover.axles.0.wheel): its fields stay valid
        model = inner
        i += 1
    assert field is not None
    if model is not None:
        raise UsageProblem(f"{option} {key}: is a table; name one of its keys: {', '.join(model.model_fields)}",
                           option=option)
    leaf = parts[-1]
    if parts[0] == "terrain" and len(parts) == 4 and leaf in ("k_c", "k_phi"):
        zone = config.terrain.soil[int(parts[2])]
        return StudyKey(key=key.strip(), unit=_modulus_unit(leaf, zone.soil_values()["n"]), integer=False)
    unit = _unit_of(field)
    numeric = _numeric_kind(field.annotation)
    if numeric is None:
        raise UsageProblem(f"{option} {key}: is not a number (a study varies numeric keys)", option=option)
    if unit is None and numeric == "float":
        unit = ""
    return StudyKey(key=key.strip(), unit=unit or "", integer=numeric == "int")


def _numeric_kind(annotation) -> str | None:
    """``"float"``, ``"int"`` or None for a field's annotation (through Optional and Annotated)."""
    import typing

    if annotation is float:
        return "float"
    if annotation is int:
        return "int"
    if annotation is bool or typing.get_origin(annotation) in (list, tuple):
        return None
    for arg in typing.get_args(annotation):
        if arg is type(None):
            continue
        found = _numeric_kind(arg)
        if found is not None:
            return found
    return None


def vary_items(vary, expected: str, example: str, *, unquote: bool = False) -> list:
    """``[(key, spec)]`` from ``["KEY=SPEC", ...]``, one such string, or ``{key: spec}``.

    ``expected`` names the form of SPEC in a message (``START:STOP:COUNT``) and ``example``
    shows one whole ``--vary`` value; ``unquote`` strips quotes the shell left around SPEC.
    """
    if isinstance(vary, dict):
        return list(vary.items())
    if isinstance(vary, str):
        vary = [vary]
    items = []
    for item in vary:
        key, sep, spec = str(item).partition("=")
        if not sep:
            raise UsageProblem(f"--vary {item!r}: expected KEY={expected}, e.g. --vary {example}")
        spec = spec.strip()
        items.append((key.strip(), spec.strip('"').strip("'") if unquote else spec))
    return items
