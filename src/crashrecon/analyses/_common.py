"""Small helpers shared by the analysis adapters."""

from __future__ import annotations

from typing import Any

import numpy as np

from crashrecon.output import Value

__all__ = ["flag_cell", "rows", "v"]


def v(si: Any, kind: str = "dimensionless") -> Value:
    """Shorthand for :class:`~crashrecon.output.Value`; scalars become floats."""
    if np.ndim(si) == 0:
        si = float(si)
    return Value(si, kind)


def rows(*items: tuple[Any, ...]) -> tuple[tuple[Any, ...], ...]:
    return tuple(tuple(r) for r in items)


def flag_cell(flag: Any) -> Value:
    """A yes/no table cell (kind ``flag``); over Monte-Carlo draws it shows the share of
    "yes", which the Monte-Carlo run accumulates over all chunks."""
    a = np.asarray(flag, dtype=bool)
    return Value(bool(a) if a.ndim == 0 else a, "flag")
