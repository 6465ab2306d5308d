"""Base class of the frozen result dataclasses."""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Any

import numpy as np

__all__ = ["Result", "ResultMap", "to_builtin"]


def to_builtin(value: Any) -> Any:
    """Convert numpy scalars/arrays, dataclasses and containers to JSON-able builtins."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_builtin(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return to_builtin(value.item())
        return [to_builtin(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return to_builtin(value.item())
    if isinstance(value, dict):
        return {str(k): to_builtin(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_builtin(v) for v in value]
    if isinstance(value, float):
        # JSON has no inf/nan; keep them readable and round-trippable as strings.
        if value != value or value in (float("inf"), float("-inf")):
            return str(value)
        return value
    return value


@dataclasses.dataclass(frozen=True)
class Result:
    """Mixin for results: frozen, SI fields, and :meth:`to_dict`.

    Subclasses are declared with ``@dataclass(frozen=True)``. Field values are
    plain floats or numpy arrays in SI units (the docstring of each subclass
    names the unit of every field).
    """

    #: Quantity kinds (:data:`crashrecon.units.KINDS`) of fields that no table of
    #: the analysis shows, for the Monte-Carlo statistics; ``None`` marks a field
    #: that is not summarised (a re-expression of another field in other units).
    #: Not annotated, so that it is no dataclass field (not even a ClassVar one).
    field_kinds = MappingProxyType({})

    def to_dict(self) -> dict[str, Any]:
        """All fields as JSON-serialisable builtins (SI units)."""
        return to_builtin(self)

    def undetermined(self) -> dict[str, str]:
        """``{field name: why}`` of the fields that hold no determined value.

        A field the method cannot compute for these inputs (a standard error
        with no residual degree of freedom) keeps a placeholder value (``inf``,
        NaN); the edges show it as "not determined — why", never as a number.
        A NaN anywhere is taken as not determined anyway; this names the
        fields whose placeholder is not NaN, and says why. Default: none.
        """
        return {}


class ResultMap(dict):
    """Results or values keyed by names the case gives (vehicles, models), where a
    frozen dataclass's fixed fields cannot hold them; ``value_kind`` is the quantity
    kind of its bare values, for the Monte-Carlo statistics (as ``field_kinds``).

    Examples
    --------
    >>> speeds = ResultMap({"searle": 9.5, "collins": 10.1}, value_kind="speed")
    >>> speeds["collins"], speeds.value_kind
    (10.1, 'speed')
    """

    def __init__(self, items: Any = (), value_kind: str | None = None) -> None:
        super().__init__(items)
        self.value_kind = value_kind
