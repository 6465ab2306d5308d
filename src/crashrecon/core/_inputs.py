"""Input checks and storage of the run-out modules (friction, deceleration, runout).

Shared helpers, not physics: the checks of :mod:`crashrecon.core._checks`
with a shortcut for large arrays (two reductions, min and max, decide the
usual case; anything else goes through the shared check, which raises with
the field, the value, the valid range and the mask of the offending samples).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    as_float_array,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
)
from crashrecon.errors import InputError

Array = NDArray[np.float64]

#: Arrays at least this large are first checked by their min and max alone.
_FAST_CHECK_SIZE = 256


def store(arr: Array) -> float | Array:
    """Scalars as Python floats (readable reprs), arrays as read-only arrays.

    An array that is already read-only and owns its data is kept as it is
    (nobody can change it); anything else is copied and frozen.
    """
    if arr.ndim == 0:
        return float(arr)
    if arr.dtype == np.float64 and arr.base is None and not arr.flags.writeable:
        return arr
    out = np.array(arr, dtype=float)
    out.setflags(write=False)
    return out


def frozen(arr: Any) -> Any:
    """A fresh array made read-only (so that :func:`store` need not copy it)."""
    if isinstance(arr, np.ndarray) and arr.ndim:
        arr.setflags(write=False)
    return arr


def _fast(arr: Array, low_ok: Any, high_ok: Any) -> bool:
    if arr.size < _FAST_CHECK_SIZE:
        return False
    lo, hi = float(arr.min()), float(arr.max())
    return bool(low_ok(lo) and high_ok(hi))


def nonnegative(value: ArrayLike, field_name: str, unit: str = "") -> Array:
    """:func:`check_nonnegative` (finite, >= 0)."""
    arr = as_float_array(value, field_name)
    if _fast(arr, lambda lo: lo >= 0, lambda hi: hi < math.inf):
        return arr
    return check_nonnegative(arr, field_name, unit)


def positive(value: ArrayLike, field_name: str, unit: str = "") -> Array:
    """:func:`check_positive` (finite, > 0)."""
    arr = as_float_array(value, field_name)
    if _fast(arr, lambda lo: lo > 0, lambda hi: hi < math.inf):
        return arr
    return check_positive(arr, field_name, unit)


def finite(value: ArrayLike, field_name: str) -> Array:
    """:func:`check_finite`."""
    arr = as_float_array(value, field_name)
    if _fast(arr, math.isfinite, math.isfinite):
        return arr
    return check_finite(arr, field_name)


def fraction(value: ArrayLike, field_name: str) -> Array:
    """:func:`check_in_range` on [0, 1]."""
    arr = as_float_array(value, field_name)
    if _fast(arr, lambda lo: lo >= 0, lambda hi: hi <= 1):
        return arr
    return check_in_range(arr, field_name, 0.0, 1.0)


def length(value: ArrayLike, field_name: str, allow_inf: bool = False) -> Array:
    """A length, m: >= 0 and finite (or ``inf`` with ``allow_inf``)."""
    arr = as_float_array(value, field_name)
    if _fast(arr, lambda lo: lo >= 0, lambda hi: allow_inf or hi < math.inf):
        return arr
    ok = arr >= 0 if allow_inf else np.isfinite(arr) & (arr >= 0)
    if not np.all(ok):
        bad = arr[~ok] if arr.ndim else arr
        shown = f"{float(np.ravel(bad)[0]):g}"
        raise InputError(field_name, shown, f"[0, {'inf]' if allow_inf else 'inf)'} m")
    return arr


#: numpy's float64 dtype: one object, compared by identity (a dtype == costs 0.2 µs).
_FLOAT64 = np.dtype(np.float64)


def number(value: Any) -> float | None:
    """``value`` as a float where it is one number (a float, an int, a 0-d float64 array).

    Anything else (arrays, other types, bools, huge ints) is None: a single solve
    checks the numbers with float comparisons and leaves everything else, and
    every refused value, to the numpy checks (which raise the error).
    """
    t = type(value)
    if t is float or t is np.float64:
        return float(value)
    if t is np.ndarray and value.dtype is _FLOAT64 and value.ndim == 0:
        return value.item()  # type: ignore[no-any-return]
    if t is int and -(2**53) <= value <= 2**53:
        return float(value)
    return None


def shape_of(*values: Any) -> tuple[int, ...]:
    """The broadcast shape of ``values``; an InputError if they do not broadcast."""
    try:
        return np.broadcast_shapes(*(np.shape(x) for x in values))
    except ValueError as exc:
        shapes = ", ".join(str(np.shape(x)) for x in values)
        raise InputError(
            "inputs", shapes, reason="these array shapes cannot be broadcast together"
        ) from exc


def flat(x: Any, shape: tuple[int, ...]) -> Array:
    """``x`` broadcast to ``shape`` and flattened to 1-D (a view where it can be)."""
    a = np.asarray(x, dtype=float)
    n = math.prod(shape)
    if a.shape == (n,):
        return a
    if a.ndim == 0 or a.size == 1:
        return np.broadcast_to(a.reshape(()), (n,))
    return np.broadcast_to(a, shape).reshape(n)


def readonly(x: Array) -> Array:
    """A read-only view (compiled loops take read-only inputs: one signature for all)."""
    if x.flags.writeable:
        x = x.view()
        x.flags.writeable = False
    return x
