"""Formatting of output values for terminals and reports (the edge)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from crashrecon.output import Check, Value
from crashrecon.units import display_unit, format_value, from_si

__all__ = ["format_cell", "format_check"]


def _num(x: float, digits: int = 4) -> str:
    from crashrecon.units import _format_number

    return _format_number(float(x), digits)


def format_cell(cell: Any, units: str, digits: int = 4) -> str:
    """Text of a table cell in ``units``; arrays show mean ± sd and the 5–95 % range."""
    if cell is None:
        return "—"
    if isinstance(cell, bool):
        return "yes" if cell else "no"
    if isinstance(cell, (int, np.integer)):
        return str(int(cell))
    if isinstance(cell, Value):
        if cell.kind == "flag":
            return _format_flag(cell.si)
        if _is_summary(cell.si):
            return _format_summary(cell.si, cell.kind, units, digits)
        if cell.is_array and cell.kind == "angle":
            from crashrecon.uncertainty import circular_spread

            a = np.asarray(cell.si, dtype=float)
            a = a[np.isfinite(a)]
            if a.size == 0:
                return "no valid sample"
            mean, sd, unwrapped = circular_spread(a)
            p5, p95 = np.percentile(unwrapped, [5, 95])
            f = from_si(1.0, "angle", units)
            return f"{_num(mean * f, digits)} ± {_num(sd * f, 2)}° [{_num(p5 * f, 3)} … {_num(p95 * f, 3)}]"
        if cell.is_array:
            arr = from_si(np.asarray(cell.si, dtype=float), cell.kind, units)
            arr = arr[np.isfinite(arr)]
            unit = display_unit(cell.kind, units)
            if arr.size == 0:
                return "no valid sample"
            p5, p95 = np.percentile(arr, [5, 95])
            return f"{_num(arr.mean(), digits)} ± {_num(arr.std(ddof=1) if arr.size > 1 else 0.0, 2)} {unit} [{_num(p5, 3)} … {_num(p95, 3)}]".replace(
                " ]", "]"
            )
        if isinstance(cell.si, float) and math.isnan(cell.si):
            return "no solution"
        if isinstance(cell.si, float) and not math.isfinite(cell.si):
            return str(cell.si)
        return format_value(cell.si, cell.kind, units, digits)
    if isinstance(cell, float):
        return _num(cell, digits)
    return str(cell)


def _format_flag(si: Any) -> str:
    if _is_summary(si):
        share = si.mean
    elif np.ndim(si) == 0:
        return "yes" if bool(si) else "no"
    else:
        share = float(np.mean(np.asarray(si, dtype=bool)))
    return f"yes in {share:.1%} of the draws"


def _is_summary(x: Any) -> bool:
    """A Monte-Carlo statistics record (:class:`crashrecon.uncertainty.OutputStats`)."""
    return all(hasattr(x, a) for a in ("mean", "sd", "p5", "p95", "n_valid"))


def _format_summary(st: Any, kind: str, units: str, digits: int) -> str:
    """mean ± sd [5 % … 95 %] of a Monte-Carlo output in ``units``, as for an array cell."""
    if st.n_valid == 0:
        return "no valid sample"
    f = from_si(1.0, kind, units)  # display units are factors of SI (no offsets)
    mean, sd, p5, p95 = (
        _num(x * f, d) for x, d in ((st.mean, digits), (st.sd, 2), (st.p5, 3), (st.p95, 3))
    )
    if kind == "angle":
        return f"{mean} ± {sd}° [{p5} … {p95}]"
    return f"{mean} ± {sd} {display_unit(kind, units)} [{p5} … {p95}]".replace(" ]", "]")


def format_check(check: Check, units: str) -> tuple[str, str, str]:
    """(status, name, detail) of a check."""
    status = {True: "ok", False: "FAILED", None: "info"}[check.passed]
    parts = []
    if check.measured is not None:
        parts.append(format_cell(check.measured, units, digits=6))
    if check.expected is not None:
        parts.append("vs " + format_cell(check.expected, units, digits=6))
    rel = check.relative_difference
    if rel is not None and check.measured is not None and not check.measured.is_array:
        parts.append(f"({rel * 100:+.2f} %)")
    if check.tolerance:
        parts.append(f"tolerance {check.tolerance}")
    if check.note:
        parts.append(f"— {check.note}")
    return status, check.name, " ".join(parts)
