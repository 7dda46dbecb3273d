"""``SoilParameter``: the soil of the white paper's Table 1 (section IV.B)."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from functools import cache
from importlib import resources

from . import formulas as f
from .errors import ParameterError, check_range, suggest

__all__ = ["SoilParameter", "SoilPreset", "soil_presets"]

_OWNER = "SoilParameter"

# Plausible ranges of the Bekker moduli (SI).  Measured soils (Wong 2008, Table 2.3; the
# lunar values of the white paper) have k_c from 0 to about 1e5 N/m^(n+1) and k_phi from
# about 6.6e4 (snow) to 5.3e6 N/m^(n+2) (LETE sand); the bounds leave a margin of about
# 60x below the softest and 1000x above the stiffest, and catch a typo such as 1e-300.
K_C_MAX = 1e8
K_PHI_MIN = 1e3
K_PHI_MAX = 1e10
# (low, high, unit, why) of other soil values, with the same margin over measured soils
_PLAUSIBLE = {
    "cohesion": (0.0, 1e7, "Pa", "Soils have up to about 7e4 Pa (heavy clay, Wong 2008 Table 2.3); check the unit."),
    "unit_weight": (1.0, 1e5, "N/m^3", "Soils weigh about 2.7e4 N/m^3 on Earth (2470 N/m^3 lunar); check the unit."),
    "shear_modulus": (1e-5, 1.0, "m", "K is about 0.01 to 0.05 m for measured soils; check the unit."),
}
_DEGREES_HINT = "Angles are radians in the Python API; did you mean math.radians({value})?"


@dataclass(frozen=True)
class SoilPreset:
    """One row of the bundled soil catalogue, in SI units, with its source."""

    name: str
    n: float
    k_c: float
    k_phi: float
    cohesion: float
    friction_angle: float
    unit_weight: float | None
    shear_modulus: float | None
    source: str


@cache
def soil_presets() -> dict[str, SoilPreset]:
    """The bundled soil presets by name (``terramech/data/soils.csv``)."""
    text = resources.files("terramech.data").joinpath("soils.csv").read_text(encoding="utf-8")
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))

    def optional(value: str) -> float | None:
        return float(value) if value.strip() else None

    presets = {}
    for row in rows:
        presets[row["name"]] = SoilPreset(
            name=row["name"],
            n=float(row["n"]),
            k_c=float(row["k_c"]),
            k_phi=float(row["k_phi"]),
            cohesion=float(row["cohesion"]),
            friction_angle=math.radians(float(row["friction_angle_deg"])),
            unit_weight=optional(row["unit_weight"]),
            shear_modulus=optional(row["shear_modulus"]),
            source=row["source"],
        )
    return presets


class SoilParameter:
    """Soil properties of the Bekker–Mohr–Coulomb–Terzaghi model (white paper Table 1).

    Holds and validates the soil; the derived constants N_q, N_c, N_gamma (eqs. 12–14)
    and K_c, K_gamma (eqs. 20–21) are computed from ``friction_angle`` unless given
    explicitly (decision D2).  All values SI, angles in radians.

    Parameters
    ----------
    k_c : float
        Cohesive modulus of deformation, 0 <= k_c <= 1e8 (measured soils: up to about 1e5). [N/m^(n+1)]
    k_phi : float
        Frictional modulus of deformation, 1e3 <= k_phi <= 1e10 (measured soils: about 6.6e4 to
        5.3e6). [N/m^(n+2)]
    n : float
        Exponent of sinkage, 0 < n < 3 (decision D8). [-]
    cohesion : float
        Cohesion c, >= 0. [Pa]
    friction_angle : float
        Angle of internal friction phi, 0 <= phi < pi/2. [rad]
    unit_weight : float, optional
        Weight density gamma, > 0; needed for bulldozing and the safe load. [N/m^3]
    shear_modulus : float, optional
        Coefficient of soil slip K, > 0; needed for traction. [m]
    N_q, N_c, N_gamma, K_c, K_gamma : float, optional
        Overrides of the derived constants. [-]
    name, source : str, optional
        A label and the citation the values come from.
    """

    __slots__ = ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus",
                 "N_q", "N_c", "N_gamma", "K_c", "K_gamma", "name", "source", "_overrides")

    def __init__(self, k_c, k_phi, n, cohesion, friction_angle, unit_weight=None, shear_modulus=None,
                 *, N_q=None, N_c=None, N_gamma=None, K_c=None, K_gamma=None, name="", source=""):
        set_ = object.__setattr__
        set_(self, "k_c", float(check_range(_OWNER, "k_c", k_c, "N/m^(n+1)", low=0.0, high=K_C_MAX,
                                            allowed="[0, 1e8] N/m^(n+1), the plausible range",
                                            hint="Lunar soil has k_c = 1400 N/m^2 (n = 1); measured soils "
                                                 "span 0 to about 1e5 N/m^(n+1) (Wong 2008, Table 2.3).")))
        set_(self, "k_phi", float(check_range(_OWNER, "k_phi", k_phi, "N/m^(n+2)", low=K_PHI_MIN, high=K_PHI_MAX,
                                              allowed="[1e3, 1e10] N/m^(n+2), the plausible range",
                                              hint="Lunar soil has k_phi = 820000 N/m^3 (n = 1); measured soils "
                                                   "span about 6.6e4 (snow) to 5.3e6 N/m^(n+2) (LETE sand) "
                                                   "(Wong 2008, Table 2.3), so this is a unit or typing "
                                                   "mistake.")))
        set_(self, "n", float(check_range(
            _OWNER, "n", n, "", low=0.0, high=3.0, low_open=True, high_open=True,
            hint="Eq. (8) holds for 0 < n < 3 only (decision D8); lunar soil has n = 1.")))
        set_(self, "cohesion", float(check_range(
            _OWNER, "cohesion", cohesion, "Pa", low=0.0,
            hint="Cohesion is a stress in Pa (lunar soil: 170 Pa; 0 for a cohesionless sand).")))
        set_(self, "friction_angle", float(check_range(
            _OWNER, "friction_angle", friction_angle, "rad", low=0.0, high=math.pi / 2, high_open=True,
            allowed="[0, pi/2)", hint=_DEGREES_HINT.format(value=friction_angle))))
        set_(self, "unit_weight", None if unit_weight is None else float(check_range(
            _OWNER, "unit_weight", unit_weight, "N/m^3", low=0.0, low_open=True,
            hint="Unit weight is density times gravity (lunar regolith: 1525 kg/m^3 x 1.62 m/s^2).")))
        set_(self, "shear_modulus", None if shear_modulus is None else float(check_range(
            _OWNER, "shear_modulus", shear_modulus, "m", low=0.0, low_open=True,
            hint="K is a length in metres (lunar soil: about 0.018 m).")))
        for key, (low, high, unit, why) in _PLAUSIBLE.items():  # after the checks above, with their own hints
            if getattr(self, key) is not None:
                check_range(_OWNER, key, getattr(self, key), unit, low=low, high=high,
                            allowed=f"[{low:g}, {high:g}] {unit}, the plausible range", hint=why)
        overrides = {"N_q": N_q, "N_c": N_c, "N_gamma": N_gamma, "K_c": K_c, "K_gamma": K_gamma}
        for key, value in overrides.items():
            if value is not None:
                check_range(_OWNER, key, value, "", low=0.0,
                            hint=f"Leave {key} out to derive it from friction_angle (eqs. 12-14, 20-21).")
        set_(self, "_overrides", {k: float(v) for k, v in overrides.items() if v is not None})
        phi = self.friction_angle
        # an override carries through: N_c and N_gamma follow an explicit N_q (eqs. 13, 14),
        # K_c and K_gamma follow explicit N_c, N_gamma or N_q (eqs. 20, 21)
        given_nq = self._overrides.get("N_q")
        derived = {
            "N_q": lambda: f.bearing_capacity_factor_q(phi),
            "N_c": lambda: f.bearing_capacity_factor_c(phi, given_nq),
            "N_gamma": lambda: f.bearing_capacity_factor_gamma(phi, given_nq),
            "K_c": lambda: f.cohesive_deformation_modulus(phi, self.N_c),
            "K_gamma": lambda: f.density_deformation_modulus(phi, self._overrides.get("N_gamma"), given_nq),
        }
        if given_nq is not None and phi == 0.0 and "N_c" not in self._overrides:
            raise ParameterError(
                "SoilParameter.N_c cannot be derived from an explicit N_q at friction_angle = 0 "
                "(eq. 13 divides by tan(phi)); give N_c as well.", field="N_c")
        if "N_gamma" in self._overrides and phi == 0.0 and "K_gamma" not in self._overrides:
            raise ParameterError(
                "SoilParameter.K_gamma cannot be derived from an explicit N_gamma at friction_angle = 0 "
                "(eq. 21 divides by tan(phi)); give K_gamma as well.", field="K_gamma")
        for key, compute in derived.items():
            value = self._overrides.get(key)
            if value is None:
                try:
                    value = compute()
                except OverflowError:  # math.exp of a float raises where numpy gives inf
                    value = math.inf
            set_(self, key, float(value))
            if not math.isfinite(getattr(self, key)):
                raise ParameterError(
                    f"SoilParameter.friction_angle = {phi!r} rad makes {key} overflow to infinity; "
                    "allowed friction angles of real soils are below about 1.5 rad (86 deg).",
                    field="friction_angle", value=phi)
        set_(self, "name", str(name))
        set_(self, "source", str(source))

    def __setattr__(self, key, value):
        raise AttributeError(f"SoilParameter is immutable; use soil.replace({key}=...)")

    @classmethod
    def from_preset(cls, name: str, **overrides) -> SoilParameter:
        """A bundled soil by name (see :func:`soil_presets`), with optional overrides.

        >>> SoilParameter.from_preset("lunar-white-paper").N_q   # doctest: +ELLIPSIS
        32.229...
        """
        presets = soil_presets()
        if name not in presets:
            raise ParameterError(
                f"SoilParameter preset {name!r} is unknown{suggest(name, presets) or '.'} "
                f"Known presets: {', '.join(presets)}.", field="preset", value=name)
        allowed = ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus",
                   "N_q", "N_c", "N_gamma", "K_c", "K_gamma", "name", "source")
        for key in overrides:
            if key not in allowed:
                raise ParameterError(
                    f"SoilParameter.from_preset({name!r}) got an unknown field {key!r}{suggest(key, allowed) or '.'} "
                    f"Fields: {', '.join(allowed)}.", field=key)
        p = presets[name]
        values = dict(k_c=p.k_c, k_phi=p.k_phi, n=p.n, cohesion=p.cohesion, friction_angle=p.friction_angle,
                      unit_weight=p.unit_weight, shear_modulus=p.shear_modulus, name=p.name, source=p.source)
        values.update(overrides)
        return cls(**values)

    def replace(self, **changes) -> SoilParameter:
        """A copy with some fields changed; derived constants follow unless overridden."""
        values = {k: getattr(self, k) for k in ("k_c", "k_phi", "n", "cohesion", "friction_angle",
                                                "unit_weight", "shear_modulus", "name", "source")}
        values.update(self._overrides)
        values.update(changes)
        return SoilParameter(**values)

    def require(self, field: str, needed_for: str) -> float:
        """The value of an optional field, or a clear error naming what needs it."""
        value = getattr(self, field)
        if value is None:
            label = f"soil {self.name!r}" if self.name else "this soil"
            raise ParameterError(
                f"SoilParameter.{field} is not given for {label}, and {needed_for} needs it. "
                f"Its source gives none; pass {field}=... (for example "
                f"SoilParameter.from_preset({self.name or 'NAME'!r}, {field}=...)).", field=field)
        return value

    def as_dict(self) -> dict:
        """Every field and derived constant, SI."""
        keys = ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight", "shear_modulus",
                "N_q", "N_c", "N_gamma", "K_c", "K_gamma")
        return {k: getattr(self, k) for k in keys}

    def __eq__(self, other):
        if not isinstance(other, SoilParameter):
            return NotImplemented
        return self.as_dict() == other.as_dict()

    def __hash__(self):
        return hash(tuple(self.as_dict().values()))

    def __repr__(self):
        inner = ", ".join(f"{k}={v!r}" for k, v in self.as_dict().items() if k[0].islower())
        label = f"name={self.name!r}, " if self.name else ""
        return f"SoilParameter({label}{inner})"
