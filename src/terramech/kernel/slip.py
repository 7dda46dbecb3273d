"""The slip of a wheel and the sign function, as the numpy step defines them (``dynamics.regularised_slip``)."""

from __future__ import annotations

from ._cache import jit

__all__ = ["sign", "regularised_slip"]


@jit
def sign(x):
    """-1, 0 or 1 as x; a signed zero stays itself and nan stays nan (``x * 0.0``)."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else x * 0.0)


@jit
def regularised_slip(speed, circumferential_speed, floor):
    """Slip (u - V) / max(|u|, |V|, floor) clipped to [-1, 1], with ds/du and ds/dV (dynamics.regularised_slip)."""
    u, v = circumferential_speed, speed
    au, av = abs(u), abs(v)
    scale = max(max(au, av), floor)
    s_raw = (u - v) / scale
    s = -1.0 if s_raw < -1.0 else (1.0 if s_raw > 1.0 else s_raw)
    inside = (1.0 if s == s_raw else 0.0) / scale
    ds_du = inside * (1.0 - (s * sign(u) if (au >= av and au >= floor) else 0.0))
    ds_dv = inside * (-1.0 - (s * sign(v) if (av > au and av >= floor) else 0.0))
    return s, ds_du, ds_dv
