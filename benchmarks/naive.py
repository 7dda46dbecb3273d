"""The baseline of the benchmark: the white paper's equations written out plainly in numpy.

This is the code a careful engineer would write from the paper without thinking about
speed: one function per output, each computing that output from the wheel load with
its own equation chain as printed (so the bulldozing resistance recomputes z, alpha and
l_0 from eqs. 8, 18 and 19, and the compression resistance is eq. 9 of the load).  It
follows the project's modelling decisions (``docs/decisions.md``) where they
change a result: bounded slip used as given (#3), H odd in slip (#4) with the 0/0 at
zero slip and zero sinkage taken as its limit under ``np.errstate`` (#5), the soil
constants computed from phi (#2, eqs. 12-14, 20-21), the contact angle clamped at the
axle (#16), and bulldozing on a leading wheel (#13).

It is deliberately independent of :mod:`terramech`: it imports nothing from the
library, so the benchmark's agreement check compares two separate implementations.
It works on numpy arrays and on Python floats alike (through numpy).

Sums that are not paper equations (total resistance, drawbar pull) and the two flags
reuse the outputs already computed, as anyone would write them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NaiveWheel"]


class NaiveWheel:
    """A smooth or grousered rigid wheel on a Bekker-Terzaghi soil, every output from W.

    Parameters (SI, radians): soil ``n, k_c, k_phi, c, phi, gamma, K``; wheel ``D, b,
    c_f, c_f_braked``, grousers ``N`` (count) and ``h_g`` (height).
    """

    def __init__(self, *, n, k_c, k_phi, c, phi, gamma, K, D, b, c_f, c_f_braked=None, N=0, h_g=0.0):
        self.n, self.k_c, self.k_phi, self.c, self.phi, self.gamma, self.K = n, k_c, k_phi, c, phi, gamma, K
        self.D, self.b, self.c_f = D, b, c_f
        self.c_f_braked = c_f if c_f_braked is None else c_f_braked
        self.N, self.h_g = N, h_g
        # Soil constants from phi (decision D2), eqs. (12), (13), (14), (20), (21).
        self.N_q = np.exp((1.5 * np.pi - phi) * np.tan(phi)) / (2.0 * np.cos(np.pi / 4 + phi / 2) ** 2)
        self.N_c = (self.N_q - 1.0) / np.tan(phi)
        self.N_gamma = 2.0 * (self.N_q + 1.0) * np.tan(phi) / (1.0 + 0.4 * np.sin(4.0 * phi))
        self.K_c = (self.N_c - np.tan(phi)) * np.cos(phi) ** 2
        self.K_gamma = (2.0 * self.N_gamma / np.tan(phi) + 1.0) * np.cos(phi) ** 2

    # --- contact (section III.A, E) -------------------------------------------------

    def sinkage(self, W):
        """Eq. (8); loads <= 0 mean no contact."""
        W = np.maximum(W, 0.0)
        n = self.n
        return (3.0 / (3.0 - n) * W / ((self.k_c + self.b * self.k_phi) * np.sqrt(self.D))) ** (2.0 / (2.0 * n + 1.0))

    def contact_angle(self, W):
        """Eq. (18), clamped at the axle (decision D16)."""
        z = self.sinkage(W)
        return np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))

    def contact_length(self, W):
        """Eq. (24), clamped at the axle (decision D16)."""
        z = self.sinkage(W)
        return self.D / 2.0 * np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))

    def contact_area(self, W):
        """A = b l, with l from eq. (24)."""
        return self.b * self.contact_length(W)

    def rupture_length(self, W):
        """Eq. (19)."""
        z = self.sinkage(W)
        return z * np.tan(np.pi / 4 - self.phi / 2) ** 2

    def safe_load(self, W):
        """Eq. (11), footing width b as printed (decision D11)."""
        z = self.sinkage(W)
        A = self.b * self.D / 2.0 * np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))
        return A * (self.c * self.N_c + self.gamma * z * self.N_q + 0.5 * self.gamma * self.b * self.N_gamma)

    def grousers_in_contact(self, W):
        """Eq. (27)."""
        return self.N * self.contact_length(W) / (self.D * np.pi)

    # --- resistances (section III.A, B, D) ------------------------------------------

    def compression(self, W):
        """Eq. (9) of the load."""
        W = np.maximum(W, 0.0)
        n = self.n
        return (
            1.0 / (n + 1.0)
            * (3.0 / (3.0 - n) * W / np.sqrt(self.D)) ** (2.0 * (n + 1.0) / (2.0 * n + 1.0))
            * (1.0 / (self.k_c + self.b * self.k_phi)) ** (1.0 / (2.0 * n + 1.0))
        )

    def bulldozing(self, W):
        """Eq. (17) with z, alpha and l_0 from eqs. (8), (18), (19); 0/0 at z = 0 is 0."""
        b, c, phi, gamma = self.b, self.c, self.phi, self.gamma
        z = self.sinkage(W)
        alpha = np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))
        l0 = z * np.tan(np.pi / 4 - phi / 2) ** 2
        with np.errstate(divide="ignore", invalid="ignore"):
            wedge = np.where(alpha > 0.0, b * np.sin(alpha + phi) / (2.0 * np.sin(alpha) * np.cos(phi)), 0.0)
        return (
            wedge * (2.0 * z * c * self.K_c + gamma * z**2 * self.K_gamma)
            + l0**3 * gamma / 3.0 * (np.pi / 2 - phi)
            + c * l0**2 * (1.0 + np.tan(np.pi / 4 + phi / 2))
        )

    def rolling(self, W, braked=False):
        """Eq. (15) with the wheel's normal load (decision D12)."""
        return np.maximum(W, 0.0) * (self.c_f_braked if braked else self.c_f)

    # --- traction (section III.E) ---------------------------------------------------

    def ideal_tractive_force(self, W):
        """Eq. (25) for a smooth wheel; the first bracket of eq. (26) with grousers."""
        z = self.sinkage(W)
        l = self.D / 2.0 * np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))
        A = self.b * l
        W = np.maximum(W, 0.0)
        if self.N > 0 and self.h_g > 0.0:
            N_g = self.N * l / (self.D * np.pi)
            h, b = self.h_g, self.b
            return (A * self.c * (1.0 + 2.0 * h / b * N_g)
                    + W * np.tan(self.phi) * (1.0 + 0.64 * h / b * np.arctan(b / h)))
        return A * self.c + W * np.tan(self.phi)

    def tractive_force(self, W, s):
        """Eq. (23) (smooth) or eq. (26) (grousers), odd in slip; 0/0 at s l = 0 is 0."""
        z = self.sinkage(W)
        l = self.D / 2.0 * np.arccos(1.0 - np.clip(2.0 * z / self.D, 0.0, 1.0))
        A = self.b * l
        W = np.maximum(W, 0.0)
        if self.N > 0 and self.h_g > 0.0:
            N_g = self.N * l / (self.D * np.pi)
            h, b = self.h_g, self.b
            thrust = (A * self.c * (1.0 + 2.0 * h / b * N_g)
                      + W * np.tan(self.phi) * (1.0 + 0.64 * h / b * np.arctan(b / h)))
        else:
            thrust = A * self.c + W * np.tan(self.phi)
        x = np.abs(s) * l / self.K
        with np.errstate(divide="ignore", invalid="ignore"):
            bracket = np.where(x > 0.0, 1.0 + np.expm1(-x) / x, 0.0)
        return np.sign(s) * thrust * bracket

    # --- everything -----------------------------------------------------------------

    def evaluate(self, W, s, braked=False):
        """Every output of ``terramech.WheelResistance.evaluate`` (leading wheel), by name."""
        compression = self.compression(W)
        bulldozing = self.bulldozing(W)
        rolling = self.rolling(W, braked)
        total = compression + bulldozing + rolling
        tractive = self.tractive_force(W, s)
        safe = self.safe_load(W)
        sinkage = self.sinkage(W)
        return {
            "slip": s,
            "normal_load": W,
            "sinkage": sinkage,
            "compression": compression,
            "bulldozing": bulldozing,
            "rolling": rolling,
            "total_resistance": total,
            "tractive_force": tractive,
            "max_tractive_force": self.tractive_force(W, 1.0),
            "ideal_tractive_force": self.ideal_tractive_force(W),
            "drawbar_pull": tractive - total,
            "contact_angle": self.contact_angle(W),
            "contact_length": self.contact_length(W),
            "contact_area": self.contact_area(W),
            "rupture_length": self.rupture_length(W),
            "safe_load": safe,
            "grousers_in_contact": self.grousers_in_contact(W),
            "overloaded": W > safe,
            "embedded": sinkage >= self.D / 2.0,
        }
