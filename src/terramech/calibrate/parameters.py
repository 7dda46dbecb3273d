"""The parameters a calibration can fit: their names, units, default bounds and how each is searched.

The names are those of :class:`terramech.SoilParameter` (``n``, ``k_c``, ``k_phi``,
``cohesion``, ``friction_angle``, ``unit_weight``, ``shear_modulus``), of the Wong–Reece
options (``a0``, ``a1``, ``rear_angle``, ``sinkage_exponent_slope``, ``grouser_factor``)
and of the wheel (``rolling_coefficient``, ``braked_rolling_coefficient``), the same as
``terramech wheel`` and a scenario use.  Values are SI; the default bounds hold every
measured soil of Wong (2008, Table 2.3) and the white paper's lunar soil, and can be
narrowed or widened per fit.  Parameters that span decades (k_phi, K) are searched on a
log scale; all others on a linear one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError, suggest

__all__ = ["ParameterSpec", "SPECS", "SOIL_NAMES", "MODEL_NAMES", "WHEEL_NAMES", "spec", "parse_bounds"]


@dataclass(frozen=True)
class ParameterSpec:
    """One fittable parameter: its unit (SI, as shown), default bounds and search scale."""

    name: str
    unit: str
    lower: float
    upper: float
    log: bool
    kind: str          # "soil", "model" or "wheel"
    meaning: str

    def unit_for(self, n: float | None = None) -> str:
        """The unit with the exponent of n filled in (``N/m^2.46``) for k_c and k_phi."""
        if self.name in ("k_c", "k_phi") and n is not None:
            power = n + (1.0 if self.name == "k_c" else 2.0)
            return f"N/m^{int(power)}" if float(power).is_integer() else f"N/m^{power!r}"
        return self.unit


_DEG = math.pi / 180.0
SPECS = {s.name: s for s in (
    ParameterSpec("n", "", 0.2, 2.5, False, "soil", "exponent of sinkage (eq. 6)"),
    ParameterSpec("k_c", "N/m^(n+1)", 0.0, 2.0e5, False, "soil", "cohesive modulus of deformation (eq. 6)"),
    ParameterSpec("k_phi", "N/m^(n+2)", 1.0e4, 1.0e9, True, "soil", "frictional modulus of deformation (eq. 6)"),
    ParameterSpec("cohesion", "Pa", 0.0, 2.0e4, False, "soil", "cohesion c (Mohr-Coulomb, eq. 3)"),
    ParameterSpec("friction_angle", "rad", 5.0 * _DEG, 60.0 * _DEG, False, "soil",
                  "angle of internal friction phi (eq. 3)"),
    ParameterSpec("unit_weight", "N/m^3", 1.0e3, 3.0e4, False, "soil", "weight density gamma (eq. 17)"),
    ParameterSpec("shear_modulus", "m", 1.0e-4, 0.2, True, "soil", "coefficient of soil slip K (Janosi, eq. 23)"),
    ParameterSpec("a0", "", 0.3, 0.7, False, "model", "Wong-Reece: a0 of theta_m = (a0 + a1 s) theta_1"),
    ParameterSpec("a1", "", -0.3, 0.3, False, "model", "Wong-Reece: a1 of theta_m = (a0 + a1 s) theta_1"),
    ParameterSpec("rear_angle", "rad", -30.0 * _DEG, 0.0, False, "model", "Wong-Reece: rear contact angle"),
    ParameterSpec("sinkage_exponent_slope", "", -0.5, 1.0, False, "model",
                  "Wong-Reece: n1 of the slip-dependent exponent n + n1 |s|"),
    ParameterSpec("grouser_factor", "", 0.0, 1.0, False, "model", "Wong-Reece: lambda of r_s = r + lambda h_g"),
    ParameterSpec("rolling_coefficient", "", 0.0, 0.5, False, "wheel",
                  "white paper: rolling coefficient c_f, brakes released (eq. 15)"),
    ParameterSpec("braked_rolling_coefficient", "", 0.0, 0.5, False, "wheel",
                  "white paper: rolling coefficient c_f, brakes engaged (eq. 15)"),
)}
SOIL_NAMES = tuple(n for n, s in SPECS.items() if s.kind == "soil")
MODEL_NAMES = tuple(n for n, s in SPECS.items() if s.kind == "model")
WHEEL_NAMES = tuple(n for n, s in SPECS.items() if s.kind == "wheel")


def spec(name: str, allowed=None) -> ParameterSpec:
    """The spec of a parameter name, or a ParameterError with the closest name."""
    allowed = tuple(SPECS) if allowed is None else tuple(allowed)
    if name not in allowed:
        raise ParameterError(f"'{name}' is not a parameter this fit can free{suggest(name, allowed) or ''} "
                             f"(allowed: {', '.join(allowed)})", field=name, value=name)
    return SPECS[name]


def parse_bounds(items, allowed) -> dict:
    """``{name: (low, high)}`` in SI from ``["cohesion=0 Pa:5 kPa", ...]`` (units as a quantity takes them)."""
    from ..units import to_si

    bounds = {}
    for item in items or ():
        name, sep, rest = str(item).partition("=")
        name = name.strip()
        low_text, colon, high_text = rest.partition(":")
        if not sep or not colon:
            raise ParameterError(f"--bounds {item!r}: expected NAME=LOW:HIGH, e.g. --bounds \"cohesion=0 Pa:5 kPa\"",
                                 field="--bounds", value=item)
        s = spec(name, allowed)
        unit = "" if s.name in ("k_c", "k_phi") else s.unit
        values = []
        for text in (low_text, high_text):
            text = text.strip()
            if s.name not in ("k_c", "k_phi"):
                values.append(to_si(text, unit, field=f"--bounds {name}"))
                continue
            try:           # the unit of k_c and k_phi moves with n: the bounds are SI numbers
                values.append(float(text))
            except ValueError:
                raise ParameterError(f"--bounds {name}: {text!r} is not a plain number (SI: N/m^(n+1) for k_c, "
                                     "N/m^(n+2) for k_phi)", field="--bounds", value=item) from None
        low, high = values
        if not low < high:
            raise ParameterError(f"--bounds {item!r}: LOW must be below HIGH", field="--bounds", value=item)
        if SPECS[name].log and low <= 0.0:
            raise ParameterError(f"--bounds {item!r}: {name} is searched on a log scale; LOW must be > 0",
                                 field="--bounds", value=item)
        bounds[name] = (low, high)
    return bounds
