"""Result assembly of the planar impact (:mod:`crashrecon.core.planar`, :mod:`~crashrecon.core.planar_paper`).

The outputs themselves are computed per sample by
:mod:`crashrecon.core._planar_kernels` (run over arrays by
:mod:`crashrecon.core._planar_solve`); here they become the result objects.
Outputs are a dict: name -> a number or an array of the broadcast shape, a
vector as an array ``(2, *shape)`` (the paper's procedure passes pairs
``(x, y)``, stored by :func:`_store`). Outputs that restate an input
(velocities and yaw rates before, the impact point) or another output
(vehicle 2's impulse is the impulse) are not computed at all: :func:`_build`
shows the same array, read-only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crashrecon.core import _planar_solve
from crashrecon.core._new import fast_new
from crashrecon.core.planar_body import (
    PlanarBody,
    _Body,
    _Kin,
)
from crashrecon.core.planar_results import (
    PlanarImpact,
    VehicleImpact,
)

Array = NDArray[np.float64]

_VEHICLE_VECTORS = (
    "velocity_before",
    "velocity_after",
    "velocity_at_max_compression",
    "delta_v",
    "impulse",
    "impulse_point",
    "linear_momentum_residual",
)
_SYSTEM_VECTORS = (
    "impact_point",
    "normal",
    "tangent",
    "impulse",
    "compression_impulse",
    "relative_velocity_before",
    "relative_velocity_at_max_compression",
    "relative_velocity_after",
    "linear_momentum_residual",
)


def _outputs(
    dest: dict[str, Any],
    b1: _Body,
    b2: _Body,
    kin: _Kin,
    cx: Any,
    cy: Any,
    nx: Any,
    ny: Any,
    tx: Any,
    pn: Any,
    pt: Any,
    f: Any,
    mu0: Any,
    sliding: Any,
    inverses: tuple[Any, Any, Any, Any],
    wn: Any = None,
    wt: Any = None,
    moments: tuple[Any, Any] | None = None,
) -> dict[str, Any]:
    """All outputs from the total impulse ``(P_n, P_t)`` on vehicle 2 (the paper's procedure).

    ``f`` is ``1 + k``; ``moments`` the lever-arm yaw impulses on the vehicles
    (instead of ``r × P``). The formulas are those of every planar impact,
    :func:`crashrecon.core._planar_kernels.outputs`; ``dest``, ``kin``, ``tx``,
    ``inverses``, ``wn`` and ``wt`` are implied by the other inputs and not read.
    """
    bodies = [getattr(b, key) for b in (b1, b2) for key in _BODY_FIELDS]
    return _planar_solve.outputs(
        bodies, cx, cy, b2.fixed, nx, ny, pn, pt, f, mu0, sliding, moments
    )


_BODY_FIELDS = ("m", "J", "x", "y", "heading", "vx", "vy", "w")


_GIVEN = ("velocity_before", "yaw_rate_before", "impulse_point")
#: (field, key in the outputs, is a vector) of what :func:`_build` reads, per result.
_PLAN = {
    p: tuple(
        (f, p + f, f in _VEHICLE_VECTORS)
        for f in VehicleImpact.__dataclass_fields__
        if f not in _GIVEN and not (p == "2." and f == "impulse")
    )
    for p in ("1.", "2.")
}
_SYSTEM_PLAN = tuple(
    (f, f, f in _SYSTEM_VECTORS)
    for f in PlanarImpact.__dataclass_fields__
    if f not in ("vehicle1", "vehicle2", "impact_point", "impulse", "restitution", "friction")
)


def _shown(value: Array, target: tuple[int, ...]) -> Array:
    """An input restated as an output: read-only, broadcast to ``target``."""
    if target == () and type(value) is np.ndarray and value.ndim == 0:
        return value[()]  # a numpy number: read-only by nature
    if np.shape(value) == target:
        view = np.asarray(value).view()
        view.flags.writeable = False
        return view
    return np.broadcast_to(value, target)


def _one_rows(plans: tuple[tuple[tuple[str, str, bool], ...], ...]) -> tuple[Any, ...]:
    """Where :func:`_build_one` finds each result's fields in :func:`_planar_solve.one`'s floats.

    The rows of all the vectors, as one ``(n, 2)`` index array, and of all the
    numbers; then per result its field names (vectors first) and the slices
    of its vectors and numbers among those.
    """
    at = {name: row for name, row, _ in _planar_solve._FULL_LAYOUT}
    vector_rows: list[list[int]] = []
    rows: list[int] = []
    results = []
    for plan in plans:
        kept = [(f, key, vector) for f, key, vector in plan if key in at]
        names = tuple(f for f, _, v in kept if v) + tuple(f for f, _, v in kept if not v)
        v0, n0 = len(vector_rows), len(rows)
        vector_rows += [[at[key], at[key] + 1] for _, key, v in kept if v]
        rows += [at[key] for _, key, v in kept if not v]
        results.append((names, slice(v0, len(vector_rows)), slice(n0, len(rows))))
    return (np.array(vector_rows), np.array(rows), *results)


#: :func:`_one_rows` of the system and the vehicles, and against an obstacle.
_ONE_ROWS = {
    False: _one_rows(((("impulse", "impulse", True), *_SYSTEM_PLAN), _PLAN["1."], _PLAN["2."])),
    True: _one_rows(((("impulse", "impulse", True), *_SYSTEM_PLAN), _PLAN["1."])),
}
#: Where :func:`_planar_solve.one` puts ``sliding`` and the PDOF clock hours.
_SLIDING, _CLOCK1, _CLOCK2 = (
    _planar_solve._k.FULL_SIZE, _planar_solve._k.FULL_SIZE + 1, _planar_solve._k.FULL_SIZE + 2,
)  # fmt: skip


def _read_only(value: Array) -> Array:
    """A read-only view of an input array, shown as an output."""
    view = value.view()
    view.setflags(write=False)  # faster than through .flags
    return view


def _build_one(
    r: list[float],
    fixed2: bool,
    k: np.float64,
    mu: np.float64,
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: Array,
) -> PlanarImpact:
    """The result of one impact from :func:`_planar_solve.one`'s floats ``r``.

    Numbers become numpy float64 scalars, vectors ``(2,)`` rows of one fresh
    array (two fancy indexings of one array of ``r``); ``impact_point`` is
    the checked ``(2,)`` array, ``k`` and ``mu`` numbers.
    """
    vector_rows, rows, system, *vehicles = _ONE_ROWS[fixed2]
    values = _planar_solve.one_array(r)
    vectors = list(values[vector_rows])
    numbers = list(values[rows])
    point = _read_only(impact_point)
    names, vs, ns = system
    kw = dict(zip(names, vectors[vs] + numbers[ns], strict=True))
    kw["sliding"] = np.True_ if r[_SLIDING] != 0.0 else np.False_
    kw["impact_point"] = point
    kw["restitution"] = k
    kw["friction"] = mu
    out = []
    for (names, vs, ns), body, clock in zip(
        vehicles, (body1, body2), (_CLOCK1, _CLOCK2), strict=False
    ):
        v = dict(zip(names, vectors[vs] + numbers[ns], strict=True))
        v["velocity_before"] = _read_only(body.velocity)
        v["yaw_rate_before"] = body.yaw_rate[()]
        v["impulse_point"] = point
        v["pdof_clock"] = np.int64(r[clock])
        v.setdefault("impulse", kw["impulse"])  # vehicle 2's is the system's
        out.append(fast_new(VehicleImpact, v))
    kw["vehicle1"] = out[0]
    kw["vehicle2"] = None if fixed2 else out[1]
    return fast_new(PlanarImpact, kw)  # type: ignore[no-any-return]


def _build(
    full: dict[str, Any],
    fixed2: bool,
    k: Array,
    mu: Array,
    shape: tuple[int, ...],
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: Array,
) -> PlanarImpact:
    one = shape == ()
    get = _getter(full, shape, (*range(1, len(shape) + 1), 0))

    # One read-only array wherever an output restates an input or another output.
    point = _shown(impact_point, (*shape, 2))
    impulse = get("impulse", True)
    if not one:
        impulse.flags.writeable = False

    def vehicle(p: str, body: PlanarBody) -> VehicleImpact:
        kw = {f: get(key, vector) for f, key, vector in _PLAN[p]}
        kw["velocity_before"] = _shown(body.velocity, (*shape, 2))
        kw["yaw_rate_before"] = _shown(body.yaw_rate, shape)
        kw["impulse_point"] = point
        if p == "2.":
            kw["impulse"] = impulse
        return fast_new(VehicleImpact, kw)  # type: ignore[no-any-return]

    kw = {f: get(key, vector) for f, key, vector in _SYSTEM_PLAN}
    kw["vehicle1"] = vehicle("1.", body1)
    kw["vehicle2"] = None if fixed2 else vehicle("2.", body2)
    kw["impact_point"] = point
    kw["impulse"] = impulse
    kw["restitution"] = _shown(k, shape)
    kw["friction"] = _shown(mu, shape)
    return fast_new(PlanarImpact, kw)  # type: ignore[no-any-return]


def _pair(val: tuple[Any, Any], shape: tuple[int, ...]) -> Array:
    """A vector given as ``(x, y)`` as one read-only ``(*shape, 2)`` array."""
    return np.broadcast_to(np.stack(np.broadcast_arrays(*val), axis=-1), (*shape, 2))


def _getter(full: dict[str, Any], shape: tuple[int, ...], last: tuple[int, ...]) -> Any:
    """Output ``key`` of arrays: a vector ``(2, *shape)`` as a ``(*shape, 2)`` view."""

    def get(key: str, vector: bool) -> Array:
        val = full[key]
        if vector:
            if isinstance(val, tuple):
                return _pair(val, shape)
            return val if not shape else val.transpose(last)
        return val if val.shape == shape else np.broadcast_to(val, shape)

    return get


def _store(
    full: dict[str, Any],
    res: dict[str, Any],
    sl: slice,
    shape: tuple[int, ...],
    dest: dict[str, Any],
) -> None:
    """Put one block's outputs into the full arrays (vectors as ``(2, *shape)``).

    The first block (``full`` empty) allocates them. An output without the
    blocked axis depends on unblocked inputs only, so it is the same in every
    block: it is kept once at its own shape and broadcast (read-only, no copy)
    when the result is built. An output already computed into its view of
    ``dest`` is not copied again.
    """
    nd = len(shape)
    for key, val in res.items():
        view = dest.get(key)
        if view is not None:
            if isinstance(val, tuple):
                for v, t in zip(val, view, strict=True):
                    if v is not t:
                        t[...] = v
            elif val is not view:
                view[...] = val
            continue
        first = val[0] if isinstance(val, tuple) else val
        if key not in full:
            if isinstance(val, tuple):
                small = np.ndim(val[0]) < nd or np.ndim(val[1]) < nd
            else:
                small = np.ndim(val) < nd
            if nd and not small:
                small = np.shape(first)[0] == 1 and shape[0] > 1
            if small or nd == 0:
                full[key] = val if isinstance(val, tuple) else np.asarray(val)
                continue
            if isinstance(val, tuple):
                full[key] = np.empty((2, *shape))
            else:
                full[key] = np.empty(shape, np.result_type(val))
        target = full[key]
        if isinstance(target, tuple) or target.shape != (
            (2, *shape) if isinstance(val, tuple) else shape
        ):
            continue
        idx = (sl,) if nd else ()
        if isinstance(val, tuple):
            target[(0, *idx)] = val[0]
            target[(1, *idx)] = val[1]
        else:
            target[idx] = val


#: Kept for callers that set it: the threads take ranges of samples
#: (:data:`crashrecon.core._ranges.TASK_SIZE`); results never depend on it.
_THREAD_GROUP = 2


def _block_shape(*arrays: Any) -> tuple[int, ...]:
    shapes = {a.shape if type(a) is np.ndarray else np.shape(a) for a in arrays}
    if len(shapes) == 1:  # one impact: every input a number (no broadcasting to do)
        return shapes.pop()
    return np.broadcast_shapes(*shapes)
