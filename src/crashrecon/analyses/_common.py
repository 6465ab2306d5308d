"""Small helpers shared by the analysis adapters."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from crashrecon.case import yaw_inertia_of
from crashrecon.output import Value

__all__ = [
    "ByName",
    "flag_cell",
    "no_impact_warnings",
    "pair_vector",
    "read_yaw_inertia",
    "rows",
    "v",
    "yaw_inertia",
]


def v(si: Any, kind: str = "dimensionless") -> Value:
    """Shorthand for :class:`~crashrecon.output.Value`; scalars become floats."""
    if np.ndim(si) == 0:
        si = float(si)
    return Value(si, kind)


def read_yaw_inertia(x: Any, i: int, vehicle: Any, name: str) -> None:
    """Step (a) for the yaw inertia of vehicle ``i`` (named ``name``): its
    ``yaw_inertia`` (``J{i}``) or its ``radius_of_gyration`` (``k{i}``) as given; the
    inertia ``m k²`` of the latter is derived in step (b) by :func:`yaw_inertia`."""
    if vehicle.yaw_inertia is not None:
        x.read(f"J{i}", vehicle.yaw_inertia, f"vehicles.{name}.yaw_inertia")
    elif vehicle.radius_of_gyration is not None:
        x.read(f"k{i}", vehicle.radius_of_gyration, f"vehicles.{name}.radius_of_gyration")
    else:
        vehicle.yaw_inertia_si(location=f"vehicles.{name}")  # the error naming what is missing


def yaw_inertia(x: Any, i: int) -> Any:
    """Step (b): the yaw inertia of vehicle ``i`` (kg·m²) from what
    :func:`read_yaw_inertia` read, with its mass ``m{i}`` (the same formula as
    :meth:`crashrecon.case.Vehicle.yaw_inertia_si`)."""
    if f"J{i}" in x:
        return x[f"J{i}"]
    return yaw_inertia_of(x[f"m{i}"], x[f"k{i}"])


def rows(*items: tuple[Any, ...]) -> tuple[tuple[Any, ...], ...]:
    return tuple(tuple(r) for r in items)


def flag_cell(flag: Any) -> Value:
    """A yes/no table cell (kind ``flag``); over Monte-Carlo draws it shows the share of
    "yes", which the Monte-Carlo run accumulates over all chunks."""
    a = np.asarray(flag, dtype=bool)
    return Value(bool(a) if a.ndim == 0 else a, "flag")


def no_impact_warnings(
    closing_speed: Any, what: str = "the vehicles do not approach"
) -> tuple[str, ...]:
    """The warning for a legal but empty case: no closing speed means no impact.

    Parameters
    ----------
    closing_speed
        Closing speed(s), m/s (a Monte-Carlo array gives the share of draws).
    what
        The sentence to say (e.g. "no vehicle approaches the one ahead").
    """
    c = np.asarray(closing_speed, dtype=float)
    none = c <= 0.0
    if c.ndim == 0:
        if none:
            return (f"{what} (closing speed 0): there is no impact, the velocities are unchanged",)
        return ()
    share = float(np.mean(none)) if c.size else 0.0
    return (f"{what} in {share:.1%} of the draws: no impact there",) if share else ()


def quantity_kind_of(data: dict[str, Any]) -> str:
    """The ``kind:`` a spec names for its own values (shared inputs, comparisons).

    Raises
    ------
    ValueError
        Not a quantity kind (pydantic shows it with the location).
    """
    from crashrecon.units import KINDS

    kind = data.get("kind")
    if kind not in KINDS or kind in ("si", "flag"):
        shown = ", ".join(k for k in KINDS if k not in ("si", "flag"))
        raise ValueError(f"kind: {kind!r} is not a quantity kind; one of {shown}")
    return kind


def parsed_already(value: Any) -> bool:
    """True for a value a Quantity validator has already turned into SI (or a link or draw)."""
    from crashrecon.distributions import Distribution
    from crashrecon.links import Link

    return isinstance(value, (Distribution, Link, float, tuple)) or hasattr(value, "shape")


class ByName:
    """``result["field"]``: a result's fields read by name as well (as the dicts they
    replace were read)."""

    def __getitem__(self, name: str) -> Any:
        if name not in {f.name for f in dataclasses.fields(self)}:
            raise KeyError(name)
        return getattr(self, name)


def pair_vector(xy: Any) -> np.ndarray:
    """A pair of SI values (floats or Monte-Carlo arrays) as an (..., 2) array."""
    return np.stack(np.broadcast_arrays(np.asarray(xy[0], float), np.asarray(xy[1], float)), -1)
