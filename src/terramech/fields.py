"""Spatially correlated random soil fields: Gaussian random fields by circulant embedding, and their marginals.

A stationary Gaussian field with covariance ``C(h)`` on a regular grid is drawn exactly by
circulant embedding (C. R. Dietrich & G. N. Newsam, SIAM J. Sci. Comput. 18 (1997)
1088-1107; A. T. A. Wood & G. Chan, J. Comput. Graph. Stat. 3 (1994) 409-432): the grid is
embedded in a periodic one of ``M`` cells per axis, the covariance of the periodic grid's
lags is diagonalised by one FFT (its eigenvalues ``lambda``), and
``FFT(sqrt(lambda / M) * (e1 + i e2))`` with standard normal ``e1, e2`` gives two independent
fields with exactly that covariance (its real and imaginary parts).

The periodic grid needs ``M >= 2 (n - 1)`` for the embedding to hold every lag of the grid
exactly; here it is padded by ``min(n, ceil(c l / dx))`` cells per axis instead (``c = 10``
for the exponential model, whose correlation has fallen to ``exp(-10) = 4.5e-5`` there, and
``4`` for the Gaussian, ``exp(-16)``), which changes no covariance of the grid by more than
that and keeps the FFT small.  Negative eigenvalues are never clipped silently: the padding
is doubled until the negative part is below ``1e-10`` of the total (that remainder is set
to zero and reported in :attr:`Embedding.negative_fraction`), and a :class:`FieldError` is
raised if it does not get there.

Correlation models (``l`` is the correlation length, the same definition everywhere):
``exponential``: ``rho(h) = exp(-h / l)``; ``gaussian``: ``rho(h) = exp(-(h / l)^2)``.

Marginals: a standard normal field ``z`` becomes a parameter by :func:`marginal` (normal,
truncated normal, lognormal or uniform, through the normal CDF where needed).
Cross-correlation: the latent standard normal fields of several parameters sharing one
correlation model are mixed by the Cholesky factor of their correlation matrix
(:func:`correlate`), which gives them that correlation at every point (the intrinsic
coregionalisation model); for a lognormal parameter the correlation is that of its
logarithm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import ParameterError, TerramechError

__all__ = ["gaussian_field", "circulant_embedding", "Embedding", "FieldError", "marginal", "correlate",
           "correlation", "COVARIANCES", "field_rng"]

COVARIANCES = ("exponential", "gaussian")
_REACH = {"exponential": 10.0, "gaussian": 4.0}
NEGATIVE_TOLERANCE = 1e-10
"""The largest negative part of the embedding's eigenvalues (a fraction of their sum) treated as rounding."""
MAX_CELLS = 2**26
"""The largest periodic grid tried (about 67 million cells, 1 GB of complex numbers)."""


class FieldError(TerramechError, ValueError):
    """A field cannot be drawn as asked (the embedding is not positive, or the grid too large)."""


def correlation(h, covariance: str = "exponential"):
    """Correlation at the scaled lag ``h = |lag| / l`` (dimensionless). [-]"""
    h = np.asarray(h, dtype=float)
    if covariance == "exponential":
        return np.exp(-h)
    if covariance == "gaussian":
        return np.exp(-h * h)
    raise ParameterError(f"covariance = {covariance!r} is not a correlation model; one of {', '.join(COVARIANCES)}",
                         field="covariance", value=covariance)


@dataclass(frozen=True)
class Embedding:
    """A circulant embedding, ready to draw from: ``sqrt(lambda / M)`` on the periodic grid, and its report.

    ``negative_fraction`` is the negative part of the eigenvalues (over their absolute sum)
    that was set to zero: 0 when the embedding is exact, at most ``NEGATIVE_TOLERANCE``.
    """

    shape: tuple
    periodic_shape: tuple
    root: np.ndarray
    negative_fraction: float
    min_eigenvalue: float


def _lengths(length):
    lengths = np.atleast_1d(np.asarray(length, dtype=float))
    if lengths.size == 1:
        lengths = np.repeat(lengths, 2)
    if lengths.size != 2 or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ParameterError(f"gaussian_field: length = {length!r} must be a positive correlation length [m], or "
                             "two (along axis 0, along axis 1)", field="length", value=length)
    return float(lengths[0]), float(lengths[1])


@lru_cache(maxsize=64)
def circulant_embedding(shape, spacing, length, covariance="exponential", angle: float = 0.0) -> Embedding:
    """The embedding of a grid ``shape`` (rows, columns) at ``spacing`` [m] (one value or (axis 0, axis 1)).

    ``length`` is ``l`` (one value, or ``(l_a, l_b)`` of an anisotropic field whose axis a
    makes ``angle`` [rad] with grid axis 1, counter-clockwise towards axis 0).
    """
    shape = tuple(int(s) for s in shape)
    if len(shape) != 2 or min(shape) < 1:
        raise ParameterError(f"gaussian_field: shape = {shape!r} must be (rows, columns) >= 1", field="shape")
    d0, d1 = (float(spacing), float(spacing)) if np.ndim(spacing) == 0 else (float(spacing[0]), float(spacing[1]))
    if not (d0 > 0 and d1 > 0 and math.isfinite(d0) and math.isfinite(d1)):
        raise ParameterError(f"gaussian_field: spacing = {spacing!r} must be positive [m]", field="spacing")
    la, lb = _lengths(length)
    correlation(0.0, covariance)  # the model's name checked
    reach = _REACH[covariance] * max(la, lb)
    pads = [min(n, math.ceil(reach / d)) if n > 1 else 0 for n, d in zip(shape, (d0, d1))]
    from scipy import fft

    while True:
        periodic = tuple(fft.next_fast_len(n + p) for n, p in zip(shape, pads))
        if periodic[0] * periodic[1] > MAX_CELLS:
            raise FieldError(f"gaussian_field: the periodic grid {periodic} needed for a positive embedding is over "
                             f"{MAX_CELLS} cells; draw a smaller grid or use a coarser spacing")
        k0 = np.arange(periodic[0])
        k1 = np.arange(periodic[1])
        lag0 = np.where(k0 <= periodic[0] // 2, k0, k0 - periodic[0]) * d0
        lag1 = np.where(k1 <= periodic[1] // 2, k1, k1 - periodic[1]) * d1
        h0, h1 = np.meshgrid(lag0, lag1, indexing="ij")
        ca, sa = math.cos(angle), math.sin(angle)
        along = h1 * ca + h0 * sa
        across = -h1 * sa + h0 * ca
        c = correlation(np.hypot(along / la, across / lb), covariance)
        eig = fft.fft2(c).real
        total = float(np.abs(eig).sum())
        negative = float(-eig[eig < 0].sum()) / total
        if negative <= NEGATIVE_TOLERANCE:
            root = np.sqrt(np.maximum(eig, 0.0) / (periodic[0] * periodic[1]))
            return Embedding(shape, periodic, root, negative, float(eig.min()))
        if all(p >= n for p, n in zip(pads, shape)) and periodic[0] * periodic[1] * 4 > MAX_CELLS:
            raise FieldError(f"gaussian_field: the circulant embedding stays indefinite (negative eigenvalues "
                             f"{negative:.3g} of the total) up to a periodic grid of {periodic}")
        pads = [max(2 * p, 1) if n > 1 else 0 for p, n in zip(pads, shape)]


def field_rng(seed, *key) -> np.random.Generator:
    """The generator of one field: ``seed`` (campaign seed) and ``key`` (run index, class, parameter).

    ``numpy.random.SeedSequence(seed, spawn_key=key)`` is the ``key``-th child of the
    seed's sequence, made directly: a realisation depends on its key only, never on which
    worker draws it or in what order.
    """
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=tuple(int(k) for k in key)))


def standard_fields(embedding: Embedding, count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """``count`` independent standard normal fields (unit variance) from one embedding, two per FFT."""
    from scipy import fft

    n0, n1 = embedding.shape
    out = []
    while len(out) < count:
        noise = rng.standard_normal(embedding.periodic_shape) + 1j * rng.standard_normal(embedding.periodic_shape)
        y = fft.fft2(embedding.root * noise)
        out.append(np.ascontiguousarray(y.real[:n0, :n1]))
        if len(out) < count:
            out.append(np.ascontiguousarray(y.imag[:n0, :n1]))
    return out


def gaussian_field(shape, spacing, *, length, covariance: str = "exponential", variance: float = 1.0, seed=0,
                   angle: float = 0.0) -> np.ndarray:
    """A realisation of a zero-mean stationary Gaussian random field on a regular grid.

    Parameters
    ----------
    shape : (int, int)
        Grid size (rows, columns).
    spacing : float or (float, float)
        Cell size, or (along axis 0, along axis 1). [m]
    length : float or (float, float)
        Correlation length ``l`` (see the module docstring), or ``(l_a, l_b)`` of an anisotropic
        field whose axis a makes ``angle`` with grid axis 1. [m]
    covariance : {"exponential", "gaussian"}
        The correlation model.
    variance : float
        Pointwise variance. [unit^2]
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        What the field is drawn from; the same seed gives the same field.
    angle : float
        Orientation of the anisotropy. [rad]

    Returns
    -------
    ndarray (rows, columns)
    """
    if not (isinstance(variance, (int, float)) and math.isfinite(variance) and variance >= 0):
        raise ParameterError(f"gaussian_field: variance = {variance!r} must be a finite number >= 0",
                             field="variance", value=variance)
    spacing = float(spacing) if np.ndim(spacing) == 0 else tuple(float(s) for s in spacing)
    length = float(length) if np.ndim(length) == 0 else tuple(float(v) for v in length)
    embedding = circulant_embedding(tuple(int(s) for s in shape), spacing, length, covariance, float(angle))
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return math.sqrt(variance) * standard_fields(embedding, 1, rng)[0]


def correlate(z, matrix) -> np.ndarray:
    """Mix independent standard normal values ``z`` (parameters first) to the correlation ``matrix``."""
    z = np.asarray(z, dtype=float)
    try:
        lower = np.linalg.cholesky(np.asarray(matrix, dtype=float))
    except np.linalg.LinAlgError:
        raise ParameterError("correlate: the correlation matrix is not positive definite", field="matrix") from None
    return np.tensordot(lower, z, axes=(1, 0))


def _normal_cdf(z):
    from scipy.special import ndtr

    return ndtr(z)


def marginal(z, distribution: str, centre, *, sd=None, cov=None, low=None, high=None):
    """Parameter values with a given marginal distribution from standard normal values ``z``.

    Parameters
    ----------
    z : array_like
        Standard normal values (a latent field).
    distribution : {"normal", "truncnorm", "lognormal", "uniform"}
    centre : array_like
        Mean (normal), parent mean (truncnorm), median (lognormal) or midpoint (uniform
        without ``low``/``high``). [unit]
    sd, cov : float, optional
        The spread: a standard deviation [unit] or its ratio to ``centre`` [-].  For the
        lognormal, ``cov`` is that of the lognormal itself (``sigma = sqrt(ln(1 + cov^2))``),
        and ``sd`` its standard deviation.
    low, high : float, optional
        Truncation bounds (truncnorm) or the range (uniform). [unit]
    """
    z = np.asarray(z, dtype=float)
    centre = np.asarray(centre, dtype=float)
    if distribution == "uniform" and low is not None and high is not None:
        return low + (high - low) * _normal_cdf(z)
    s = np.asarray(sd, dtype=float) if sd is not None else np.abs(centre) * float(cov)
    if distribution == "normal":
        return centre + s * z
    if distribution == "truncnorm":
        from scipy.special import ndtr, ndtri

        a = -np.inf if low is None else (low - centre) / s
        b = np.inf if high is None else (high - centre) / s
        pa, pb = ndtr(a), ndtr(b)
        u = pa + (pb - pa) * ndtr(z)
        x = centre + s * ndtri(np.clip(u, 1e-300, 1.0 - 1e-16))
        lo = -np.inf if low is None else low
        hi = np.inf if high is None else high
        return np.clip(x, lo, hi)
    if distribution == "lognormal":
        if cov is not None:
            sigma = math.sqrt(math.log1p(float(cov) ** 2))
        else:
            r = s / centre
            sigma = np.sqrt(np.log(0.5 * (1.0 + np.sqrt(1.0 + 4.0 * r * r))))
        return centre * np.exp(sigma * z)
    if distribution == "uniform":
        half = math.sqrt(3.0) * s
        return centre - half + 2.0 * half * _normal_cdf(z)
    raise ParameterError(f"marginal: distribution = {distribution!r}; one of normal, truncnorm, lognormal, uniform",
                         field="distribution", value=distribution)
