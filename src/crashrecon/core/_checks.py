"""Input checks shared by the physics core.

Each check raises :class:`~crashrecon.errors.InputError` naming the field, the
offending value and the valid range. They accept scalars and numpy arrays
(checking every element) and return the input as a float array, so the
caller can use the result directly. Never use ``assert`` for input checks.

For arrays, each check first proves the input valid with one or two
reductions (``min``/``max``, or a sum for finiteness: NaN and infinity make
it non-finite), which is several times cheaper than building the element-wise
mask of offending values; only when the reduction does not prove the input
valid is the mask built, to raise with it (or, if the sum merely overflowed,
to find every element finite after all).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.errors import InputError

__all__ = [
    "as_float_array",
    "check_finite",
    "check_in_range",
    "check_nonnegative",
    "check_positive",
    "check_positive_or_inf",
]


def _describe(bad: NDArray[np.float64]) -> str:
    """Show the first offending value of an array, or the scalar itself."""
    if bad.ndim == 0:
        return f"{float(bad):g}"
    first = bad.ravel()[0]
    if bad.size == 1:
        return f"{float(first):g}"
    return f"{float(first):g} (and {bad.size - 1} more)"


def as_float_array(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Convert to a float array, naming ``field`` if that fails."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(field, repr(value), reason="is not a number or array of numbers") from exc
    return arr


#: Inputs of at most this many elements are checked as Python floats: a reduction
#: costs a microsecond or more of call overhead, a comparison of floats some 30 ns.
_SMALL = 8


def _values(arr: NDArray[np.float64]) -> list[float]:
    """The elements as Python floats."""
    if arr.ndim == 0:
        return [arr.item()]
    return arr.ravel().tolist()  # type: ignore[no-any-return]


def check_finite(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Require every element to be finite (no NaN, no infinity)."""
    arr = as_float_array(value, field)
    if arr.size <= _SMALL:
        if all(map(math.isfinite, _values(arr))):
            return arr
    elif arr.size > 1:
        with np.errstate(over="ignore", invalid="ignore"):
            if np.isfinite(np.add.reduce(arr, axis=None)):
                return arr
    bad = ~np.isfinite(arr)
    if np.any(bad):
        raise InputError(field, _describe(arr[bad]), "finite numbers", mask=bad)
    return arr


def check_positive(value: ArrayLike, field: str, unit: str = "") -> NDArray[np.float64]:
    """Require every element to be finite and > 0."""
    arr = as_float_array(value, field)
    if arr.size <= _SMALL:
        if all(0.0 < x < math.inf for x in _values(arr)):
            return arr
    elif arr.min() > 0 and arr.max() < np.inf:
        return arr
    bad = ~(np.isfinite(arr) & (arr > 0))
    if np.any(bad):
        raise InputError(
            field, _describe(arr[bad]), f"(0, inf){' ' + unit if unit else ''}", mask=bad
        )
    return arr


def check_positive_or_inf(value: ArrayLike, field: str, unit: str = "") -> NDArray[np.float64]:
    """Require every element to be > 0; +inf is allowed (a rigid obstacle)."""
    arr = as_float_array(value, field)
    if arr.size <= _SMALL:
        if all(x > 0.0 for x in _values(arr)):  # NaN is not > 0
            return arr
    elif arr.min() > 0:  # min is NaN, not > 0, if any element is NaN
        return arr
    bad = ~(arr > 0)  # NaN compares False, so it is caught here too
    if np.any(bad):
        raise InputError(
            field, _describe(arr[bad]), f"(0, inf]{' ' + unit if unit else ''}", mask=bad
        )
    return arr


def check_nonnegative(value: ArrayLike, field: str, unit: str = "") -> NDArray[np.float64]:
    """Require every element to be finite and >= 0."""
    arr = as_float_array(value, field)
    if arr.size <= _SMALL:
        if all(0.0 <= x < math.inf for x in _values(arr)):
            return arr
    elif arr.min() >= 0 and arr.max() < np.inf:
        return arr
    bad = ~(np.isfinite(arr) & (arr >= 0))
    if np.any(bad):
        raise InputError(
            field, _describe(arr[bad]), f"[0, inf){' ' + unit if unit else ''}", mask=bad
        )
    return arr


def check_in_range(
    value: ArrayLike,
    field: str,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> NDArray[np.float64]:
    """Require ``low <= value <= high`` (or open bounds) for every element."""
    arr = as_float_array(value, field)
    if arr.size <= _SMALL:
        values = _values(arr)
        if all(
            (x > low if low_open else x >= low) and (x < high if high_open else x <= high)
            for x in values
        ):
            return arr
    elif not (low_open or high_open) and arr.min() >= low and arr.max() <= high:
        return arr
    ok_low = arr > low if low_open else arr >= low
    ok_high = arr < high if high_open else arr <= high
    bad = ~(ok_low & ok_high)
    if np.any(bad):
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise InputError(field, _describe(arr[bad]), f"{lb}{low:g}, {high:g}{hb}", mask=bad)
    return arr
