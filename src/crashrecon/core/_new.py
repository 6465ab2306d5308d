"""Building frozen result dataclasses quickly (internal; for single solves)."""

from __future__ import annotations

from typing import Any


def fast_new(cls: type[Any], fields: dict[str, Any]) -> Any:
    """``cls(**fields)`` for a frozen result dataclass without ``__post_init__``.

    The generated ``__init__`` of a frozen dataclass sets each field through
    ``object.__setattr__``, some 0.2 µs a field: 5 µs of a 20 µs single impact
    for the 70 fields of a ``PlanarImpact``. The instance is the same; every
    field must be given.
    """
    if len(fields) != len(cls.__dataclass_fields__):
        missing = set(cls.__dataclass_fields__) - set(fields)
        raise TypeError(f"{cls.__name__}: fields missing: {sorted(missing)}")
    obj = object.__new__(cls)
    obj.__dict__.update(fields)
    return obj
