"""``WheelParameter``: the wheel of the white paper's Table 2 (section IV.B)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from .errors import ParameterError, check_range

__all__ = ["WheelParameter"]

_OWNER = "WheelParameter"

# Plausible wheel sizes [m]: a 1 cm wheel is smaller than any rover's (Sojourner's were 13 cm),
# 20 m is five times the largest tyres (mining trucks, about 4 m); outside them a value is a
# unit slip ("5 mm" for "5 m") or a typo, and the power laws of eq. (8) overflow.
_PLAUSIBLE = {"diameter": (0.01, 20.0), "width": (0.001, 10.0)}


@dataclass(frozen=True, slots=True)
class WheelParameter:
    """Geometry and rolling friction of a rigid wheel (white paper Table 2).

    Parameters
    ----------
    diameter : float
        Wheel diameter D, 0.01 to 20 (the plausible range). [m]
    width : float
        Wheel width b, 0.001 to 10 (the plausible range). [m]
    rolling_coefficient : float
        Coefficient of rolling friction c_f with the brakes released, eq. (15), >= 0. [-]
    braked_rolling_coefficient : float, optional
        c_f with the brakes engaged; the released value if omitted. [-]
    grouser_count : int
        Total number of grousers N, eq. (27), >= 0. [-]
    grouser_height : float
        Grouser height h_g, 0 <= h_g < D/2; > 0 needs ``grouser_count`` > 0. [m]
    """

    diameter: float
    width: float
    rolling_coefficient: float = 0.0
    braked_rolling_coefficient: float | None = None
    grouser_count: int = 0
    grouser_height: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "diameter", float(check_range(
            _OWNER, "diameter", self.diameter, "m", low=0.0, low_open=True,
            hint="Sizes are metres in the Python API (the Apollo LRV wheel: 0.818 m).")))
        set_(self, "width", float(check_range(
            _OWNER, "width", self.width, "m", low=0.0, low_open=True,
            hint="Sizes are metres in the Python API (the Apollo LRV wheel: 0.23 m).")))
        for name, (low, high) in _PLAUSIBLE.items():  # after the positivity checks, which give their own hints
            check_range(_OWNER, name, getattr(self, name), "m", low=low, high=high,
                        allowed=f"[{low:g}, {high:g}] m, the plausible range",
                        hint="Wheels of rovers and vehicles are from a few centimetres (planetary micro-rovers) "
                             "to about 4 m (mining trucks); check the unit.")
        set_(self, "rolling_coefficient", float(check_range(
            _OWNER, "rolling_coefficient", self.rolling_coefficient, "", low=0.0, high=1.0,
            hint="c_f is the dimensionless ratio R_r / W of eq. (15), not a percentage.")))
        braked = self.braked_rolling_coefficient
        if braked is None:
            braked = self.rolling_coefficient
        set_(self, "braked_rolling_coefficient", float(check_range(
            _OWNER, "braked_rolling_coefficient", braked, "", low=0.0, high=1.0,
            hint="c_f is the dimensionless ratio R_r / W of eq. (15), not a percentage.")))
        count = self.grouser_count
        if not isinstance(count, (int, float, np.integer, np.floating, np.bool_)):
            raise TypeError(f"{_OWNER}.grouser_count must be a whole number (int), not {count!r} "
                            f"({type(count).__name__})")
        if isinstance(count, (bool, np.bool_)) or not float(count).is_integer() or count < 0:
            raise ParameterError(
                f"{_OWNER}.grouser_count = {count!r} must be a whole number >= 0.",
                field="grouser_count", value=count)
        set_(self, "grouser_count", int(count))
        set_(self, "grouser_height", float(check_range(
            _OWNER, "grouser_height", self.grouser_height, "m", low=0.0, high=self.diameter / 2, high_open=True,
            allowed=f"[0, D/2 = {self.diameter / 2!r} m)", hint="Heights are metres in the Python API.")))
        if self.grouser_height > 0.0 and self.grouser_count == 0:
            raise ParameterError(
                f"{_OWNER}.grouser_height = {self.grouser_height!r} m is given but grouser_count = 0; "
                "set grouser_count to the number of grousers on the wheel, or grouser_height=0.0.",
                field="grouser_height", value=self.grouser_height)

    @property
    def radius(self) -> float:
        """Wheel radius r = D / 2. [m]"""
        return 0.5 * self.diameter

    @property
    def has_grousers(self) -> bool:
        """True when eq. (26) applies instead of eq. (23)."""
        return self.grouser_count > 0 and self.grouser_height > 0.0

    @property
    def circumference(self) -> float:
        """pi D. [m]"""
        return math.pi * self.diameter

    def replace(self, **changes) -> WheelParameter:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """Every field, SI."""
        return asdict(self)
