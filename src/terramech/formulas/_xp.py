"""Array namespace used by the formula functions.

Every formula in :mod:`terramech.formulas` is written once against a small
namespace ``xp``.  For plain Python scalars the namespace is backed by
:mod:`math` (a single evaluation then costs microseconds, not the tens of
microseconds of numpy's per-call overhead); for anything else it is numpy and
the formulas broadcast over arrays.  The functions are written so that no
branch ever divides by zero or leaves a function's domain, which is why neither
backend needs ``np.errstate``.
"""

from __future__ import annotations

import functools
import inspect
import math

import numpy as np

__all__ = ["namespace", "scalar", "vector", "check_shapes", "named_broadcast"]


class _Scalar:
    """math-backed twin of the numpy functions the formulas use."""

    pi = math.pi
    sqrt = staticmethod(math.sqrt)
    exp = staticmethod(math.exp)
    expm1 = staticmethod(math.expm1)
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    tan = staticmethod(math.tan)
    arccos = staticmethod(math.acos)
    arctan = staticmethod(math.atan)
    arctan2 = staticmethod(math.atan2)
    abs = staticmethod(abs)
    cbrt = staticmethod(math.cbrt)

    @staticmethod
    def power(x, y):
        return x**y

    @staticmethod
    def where(condition, x, y):
        return x if condition else y

    @staticmethod
    def minimum(x, y):
        return x if x <= y else y

    @staticmethod
    def maximum(x, y):
        return x if x >= y else y

    @staticmethod
    def sign(x):
        # as numpy.sign: 1.0, -1.0, 0.0 (nan for nan).  Not ``(x > 0) - (x < 0)``, which
        # raises TypeError for numpy scalars (numpy booleans cannot be subtracted).
        return 1.0 if x > 0 else -1.0 if x < 0 else x * 0.0

    @staticmethod
    def clip(x, lo, hi):
        return lo if x < lo else hi if x > hi else x

    @staticmethod
    def logical_and(a, b):
        return bool(a and b)

    @staticmethod
    def piecewise(x, condition, f_true, f_false):
        return f_true(x) if condition else f_false(x)

    @staticmethod
    def asarray(x):
        return x


class _Vector:
    """numpy functions under the names the formulas use."""

    pi = np.pi
    sqrt = staticmethod(np.sqrt)
    exp = staticmethod(np.exp)
    expm1 = staticmethod(np.expm1)
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    tan = staticmethod(np.tan)
    arccos = staticmethod(np.arccos)
    arctan = staticmethod(np.arctan)
    arctan2 = staticmethod(np.arctan2)
    abs = staticmethod(np.abs)
    cbrt = staticmethod(np.cbrt)
    power = staticmethod(np.power)
    where = staticmethod(np.where)
    minimum = staticmethod(np.minimum)
    maximum = staticmethod(np.maximum)
    sign = staticmethod(np.sign)
    clip = staticmethod(np.clip)
    logical_and = staticmethod(np.logical_and)

    @staticmethod
    def piecewise(x, condition, f_true, f_false):
        """``f_true(x)`` where ``condition``, ``f_false(x)`` elsewhere, each computed only where needed.

        The result equals ``np.where(condition, f_true(x), f_false(x))`` element for
        element, without evaluating ``f_false`` on the whole array: when every element
        takes ``f_true`` (the common case) ``f_false`` is not called at all, otherwise
        only on the elements that take it.  ``f_true`` is evaluated on every element
        with floating-point warnings silenced, as its values where ``condition`` is
        false are discarded (a division that is 0/0 there, say).  ``f_false`` must be
        elementwise in ``x`` alone (it may close over scalars, not arrays).
        """
        x = np.asarray(x, dtype=float)
        condition = np.asarray(condition)
        if condition.all():
            return f_true(x)
        with np.errstate(all="ignore"):
            result = f_true(x)
        if np.shape(result) != x.shape or condition.shape != x.shape or not condition.any():
            # f_true broadcasts x to a larger shape (or no element takes it): np.where gives
            # the broadcast shape, which f_false alone would not
            return np.where(condition, result, f_false(x))
        if result is x or not (isinstance(result, np.ndarray) and result.flags.writeable):
            result = np.array(result, dtype=float)  # never write into the caller's array
        other = ~condition
        result[other] = f_false(x[other])
        return result

    @staticmethod
    def asarray(x):
        return np.asarray(x, dtype=float)


scalar = _Scalar()
vector = _Vector()

_SCALAR_TYPES = (float, int, bool, np.floating, np.integer, np.bool_)


def namespace(*values):
    """Return the math-backed namespace if every value is a real scalar, else numpy's."""
    for value in values:
        if type(value) is not float and not isinstance(value, _SCALAR_TYPES):
            return vector
    return scalar


def check_shapes(owner: str, **arrays) -> tuple:
    """The broadcast shape of the named arguments, or a ParameterError naming them and their shapes."""
    if all(type(value) in (float, bool) or value is None for value in arrays.values()):
        return ()                           # scalars broadcast with anything: the scalar call's fast path
    shapes = {name: np.shape(value) for name, value in arrays.items() if value is not None}
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        from ..errors import ParameterError

        listed = ", ".join(f"{name} {shape}" for name, shape in shapes.items() if shape != ())
        error = ParameterError(f"{owner}: the array arguments have shapes that do not broadcast together "
                               f"({listed}); give arrays of one shape, or shapes numpy can broadcast "
                               "(a scalar, or 1 in a dimension)", field=next(iter(shapes), None))
        error.broadcast = True
        raise error from None


def named_broadcast(function):
    """Turn numpy's "operands could not be broadcast together" inside ``function`` into an error naming its arguments.

    Costs nothing when the shapes agree: the arguments are inspected only after a failure.
    """
    signature = inspect.signature(function)

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        try:
            return function(*args, **kwargs)
        except ValueError as error:
            # numpy's own error, or an inner formula's naming *its* arguments: name the caller's
            if not (getattr(error, "broadcast", False) or "could not be broadcast" in str(error)):
                raise
            bound = signature.bind(*args, **kwargs)
            check_shapes(f"{function.__module__.removeprefix('terramech.')}.{function.__name__}",
                         **bound.arguments)
            raise

    return wrapper
