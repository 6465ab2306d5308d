"""Runs the per-sample planar model (:mod:`crashrecon.core._planar_kernels`) over inputs.

One sample (every input a number) calls the Python functions directly: no
numba, no JIT, a few microseconds. Arrays are flattened to 1-D (broadcast
inputs keep stride 0, nothing is copied) and run by the compiled loops of
:mod:`crashrecon.core._planar_jit`, in ranges of samples on up to two threads
(:mod:`crashrecon.core._threads`; the loops release the GIL). A loop computes
the outputs of a few hundred samples into a cache-resident scratch array and
then copies each output's stretch to its array, so the physics never waits
on memory and each output streams to memory in one sequential pass.

Per-sample errors are those of the earlier numpy code, which evaluated blocks
of ``BLOCK_SIZE`` samples in order: the first block with a failed check
raises its first check (in the order of :data:`~crashrecon.core._planar_kernels.CHECKS`),
naming that block's first offending sample and counting its others, with the
mask of that check's samples over all blocks.
"""

from __future__ import annotations

import math
import struct
from typing import Any

import numpy as np

from crashrecon.core import _planar_kernels as _k
from crashrecon.core import _ranges
from crashrecon.core._inputs import flat, readonly
from crashrecon.core.planar_body import _index_text
from crashrecon.errors import CrashReconError, InputError, NoSolutionError

#: Inputs of :func:`_planar_kernels.impulse` (keys of ``planar._prepare``'s arrays).
IMPULSE_KEYS = (
    "a_m", "a_J", "a_x", "a_y", "a_vx", "a_vy", "a_w",
    "b_m", "b_J", "b_x", "b_y", "b_vx", "b_vy", "b_w",
    "cx", "cy", "theta", "k", "mu", "rho", "ratio",
)  # fmt: skip
#: The bodies as :func:`_planar_kernels.outputs` takes them (with the headings).
BODY_KEYS = (
    "a_m", "a_J", "a_x", "a_y", "a_heading", "a_vx", "a_vy", "a_w",
    "b_m", "b_J", "b_x", "b_y", "b_heading", "b_vx", "b_vy", "b_w",
)  # fmt: skip


def _layout(fields: tuple[tuple[str, bool], ...]) -> list[tuple[str, int, bool]]:
    out, row = [], 0
    for name, vector in fields:
        out.append((name, row, vector))
        row += 2 if vector else 1
    return out


_FULL_LAYOUT = _layout(_k.FULL_FIELDS)
_VELOCITY_LAYOUT = _layout(_k.VELOCITY_FIELDS)


def _rows(layout: list[tuple[str, int, bool]], size: int) -> tuple[Any, Any]:
    """``((names, rows), (names, rows))`` of the vectors and the numbers in rows ``< size``.

    The vectors' rows as an ``(n, 2)`` index array, the numbers' as an index vector.
    """
    kept = [(name, row, vector) for name, row, vector in layout if row < size]
    vectors = tuple(name for name, _, vector in kept if vector)
    vector_rows = np.array([[row, row + 1] for _, row, vector in kept if vector])
    scalars = tuple(name for name, _, vector in kept if not vector)
    rows = np.array([row for _, row, vector in kept if not vector])
    return (vectors, vector_rows), (scalars, rows)


#: One impact's velocities (:func:`one_velocities`), by ``fixed2``.
_ONE_VELOCITIES = {
    False: _rows(_VELOCITY_LAYOUT, _k.VELOCITY_SIZE),
    True: _rows(_VELOCITY_LAYOUT, _k.VELOCITY_SIZE_FIXED),
}
#: The fields :func:`velocities` leaves out against an obstacle.
_VEHICLE2_VELOCITIES = tuple(
    name for name, row, _ in _VELOCITY_LAYOUT if row >= _k.VELOCITY_SIZE_FIXED
)


def _model(arrays: dict[str, Any]) -> tuple[int, bool]:
    """``(mode, energy)`` of :func:`_planar_kernels.impulse` from ``_prepare``'s arrays."""
    mode = 1 if "ratio" in arrays else 2 if "of_critical" in arrays else 0
    return mode, bool(arrays.get("energy", False))


def _inputs(arrays: dict[str, Any]) -> dict[str, Any]:
    """The arrays with the model's numbers under the kernel's names (``rho``, ``ratio``)."""
    a = dict(arrays)
    a.setdefault("rho", 1.0)
    if "of_critical" in a:
        a["ratio"] = a.pop("of_critical")
    a.setdefault("ratio", 0.0)
    return a


# --------------------------------------------------------------------------- buffers

#: Samples the compiled loops compute into their scratch before copying it out: the
#: scratch (some 75 rows) stays in the L2 cache.
SCRATCH_WIDTH = 256


def scratch(stride: int) -> np.ndarray:
    """The 1-D scratch of one loop call: ``stride`` outputs of ``SCRATCH_WIDTH`` samples.

    Output-major, one row of ``SCRATCH_WIDTH + 8`` per output: padded by one
    cache line so that rows a power of two apart do not all fall into the same
    sets of the L1 cache (a sample writes down a column of the rows).
    """
    return np.empty((SCRATCH_WIDTH + 8) * stride)


def _allocate(
    layout: list[tuple[str, int, bool]], rows: int, n: int
) -> tuple[dict[str, np.ndarray], tuple[np.ndarray, ...]]:
    """One array per output (a vector ``(2, n)``) and the tuple of all their rows.

    The arrays come from :func:`_ranges.output_arrays` (one block for a large
    call, separate arrays for a Monte-Carlo chunk's).
    """
    used = [(name, vector) for name, row, vector in layout if row < rows]
    made = _ranges.output_arrays([2 if vector else 1 for _, vector in used], n)
    arrays = {name: a for (name, _), a in zip(used, made, strict=True)}
    flat_rows: list[np.ndarray] = []
    for (_, vector), a in zip(used, made, strict=True):
        flat_rows += [a[0], a[1]] if vector else [a]
    return arrays, tuple(flat_rows)


# --------------------------------------------------------------------------- errors


def make_error(
    code: int, value: float, mask: np.ndarray, offset: int, fixed2: bool
) -> CrashReconError:
    """The error of a failed check ``code`` (:data:`_planar_kernels.CHECKS`)."""
    where = _index_text(mask, offset)
    if code == 1:
        what = "vehicle 1's c.g. and the impact point" if fixed2 else "two c.g.s"
        return InputError(
            "contact_plane_angle",
            f"{math.degrees(value):.6g}°{where}",
            reason=f"the contact plane runs through both the {what}, so it does not "
            "separate the bodies; give the direction of the contact plane's tangent",
            mask=mask,
            check="contact_plane",
        )
    if code == 2:
        return NoSolutionError(
            "the bodies do not approach each other at the impact point: normal closing "
            f"speed {value:.6g} m/s <= 0{where}. Check "
            "the velocities, the impact point and the contact plane (its normal points "
            "from vehicle 1 to vehicle 2).",
            mask=mask,
            check="approach",
            field="normal_closing_speed",
        )
    if code == 3:
        return NoSolutionError(
            "a full (sticking) impact would need a tensile normal impulse "
            f"({value:.6g} N·s){where}: "
            "this impact must slide; give a finite inter-vehicle friction coefficient",
            mask=mask,
            check="tension",
            field="normal_impulse",
        )
    if code == 4:
        return NoSolutionError(
            f"the impulse ratio {value:.6g}{where} "
            "would need a tensile normal impulse (the normal approach never ends: "
            "K_nn + K_nt μ <= 0); give a smaller |impulse_ratio|",
            mask=mask,
            check="tension",
            field="impulse_ratio",
        )
    return NoSolutionError(
        f"the impact would create kinetic energy ({value:.6g} J)"
        f"{where}: the restitution and the impulse ratio are "
        "inconsistent; lower the restitution or the |impulse ratio|",
        mask=mask,
        check="energy",
        field="energy_loss",
    )


def _raise_failed(
    status: np.ndarray,
    shape: tuple[int, ...],
    flats: dict[str, Any],
    fixed2: bool,
    mode: int,
    energy: bool,
    block: int,
) -> None:
    """Raise the error a serial loop over blocks of ``block`` samples meets first."""
    st = status.reshape(shape)
    n0 = shape[0]
    first: tuple[int, int, np.ndarray] | None = None
    union = np.zeros(shape, dtype=bool)
    blocks_failed = 0
    for a in range(0, n0, block):
        region = st[a : a + block]
        codes = region[region != 0]
        if not codes.size:
            continue
        code = int(codes.min())
        if first is None:
            first = (code, a, region == code)
        elif code != first[0]:
            continue
        union[a : a + block] |= region == code
        blocks_failed += 1
    assert first is not None  # called only where a sample failed
    code, a, mask = first
    idx = list(np.argwhere(mask)[0])
    idx[0] += a
    i = int(np.ravel_multi_index(tuple(idx), shape))
    value = (
        float(flats["theta"][i]) if code == 1 else _impulse_at(flats, i, fixed2, mode, energy)[1]
    )
    exc = make_error(code, value, mask, a, fixed2)
    if n0 > block:
        note = f"{int(union.sum())} samples in all" if blocks_failed > 1 else None
        exc = exc.with_mask(union, note)
    raise exc


def _impulse_at(values: Any, i: Any, fixed2: bool, mode: int, energy: bool) -> tuple[float, ...]:
    """:func:`_planar_kernels.impulse` of sample ``i`` of ``values`` (key → sequence or number)."""
    x = [float(values[key][i] if i is not None else values[key]) for key in IMPULSE_KEYS]
    theta = x[16]
    return _k.impulse(*x[:16], math.sin(theta), math.cos(theta), *x[17:], fixed2, mode, energy)


# --------------------------------------------------------------------------- runs


def _run(
    loop: Any, args: tuple[Any, ...], outs: tuple[Any, ...], n: int, scratch_rows: int
) -> int:
    """``loop`` over ranges of samples (each call its own scratch); the failed samples."""
    return _ranges.run(lambda lo, hi: int(loop(*args, lo, hi, scratch(scratch_rows), *outs)), n)


def solve(
    arrays: dict[str, Any], shape: tuple[int, ...], fixed2: bool, full: bool, block: int
) -> dict[str, Any]:
    """Outputs of :func:`planar.impact` (``full``) or :func:`planar.impact_velocities` over arrays.

    Returns name → array of ``shape`` (not ``()``: one sample is :func:`one`);
    a vector as an array ``(2, *shape)``. ``block`` is the block size of the error emulation.
    """
    a = _inputs(arrays)
    mode, energy = _model(arrays)
    layout = _FULL_LAYOUT if full else _VELOCITY_LAYOUT
    from crashrecon.core import _planar_jit as jit

    n = math.prod(shape)
    flats = {key: readonly(flat(a[key], shape)) for key in (*IMPULSE_KEYS, *BODY_KEYS)}
    status = np.empty(n, np.int8)
    sliding = np.empty(n, bool)
    if full:
        rows = _k.FULL_SIZE_FIXED if fixed2 else _k.FULL_SIZE
        arrays_out, row_arrays = _allocate(layout, rows, n)
        clock1 = np.empty(n, np.int64)
        clock2 = np.empty(n if not fixed2 else 0, np.int64)
        args = (
            *(flats[key] for key in BODY_KEYS),
            *(flats[key] for key in ("cx", "cy", "theta", "k", "mu", "rho", "ratio")),
            fixed2, mode, energy,
        )  # fmt: skip
        outs = (row_arrays, sliding, clock1, clock2, status)
        failed = _run(jit.full_loop, args, outs, n, _k.FULL_SIZE + 3)
    else:
        rows = _k.VELOCITY_SIZE_FIXED if fixed2 else _k.VELOCITY_SIZE
        arrays_out, row_arrays = _allocate(layout, rows, n)
        args = (*(flats[key] for key in IMPULSE_KEYS), fixed2, mode, energy)
        failed = _run(
            jit.velocities_loop, args, (row_arrays, sliding, status), n, _k.VELOCITY_SIZE
        )
    if failed:
        _raise_failed(status, shape, flats, fixed2, mode, energy, block)
    out: dict[str, Any] = {}
    for name, a in arrays_out.items():
        out[name] = a.reshape(a.shape[:-1] + shape)
    out["sliding"] = sliding.reshape(shape)
    if full:
        out["1.pdof_clock"] = clock1.reshape(shape)
        if not fixed2:
            out["2.pdof_clock"] = clock2.reshape(shape)
    return out


def one_inputs(arrays: dict[str, Any]) -> tuple[list[float], float, float, int, bool]:
    """``(x, h1, h2, mode, energy)`` of :func:`one` from ``_prepare``'s checked 0-d arrays."""
    a = _inputs(arrays)
    mode, energy = _model(arrays)
    x = [float(a[key]) for key in IMPULSE_KEYS]
    return x, float(a["a_heading"]), float(a["b_heading"]), mode, energy


def one(
    x: list[float], h1: float, h2: float, fixed2: bool, mode: int, energy: bool, full: bool
) -> list[float]:
    """One sample, by the kernel's Python functions themselves; raises its check's error.

    ``x``: the checked inputs as floats in the order of :data:`IMPULSE_KEYS`;
    ``h1``, ``h2``: the headings (read by the full outputs only). Returns the
    floats :func:`_planar_kernels.outputs` (``full``) or
    :func:`_planar_kernels.velocities` writes, then ``sliding`` (and, for
    ``full``, the clock hours), as the loops' scratch holds them.
    """
    theta = x[16]
    s = _k.impulse(*x[:16], math.sin(theta), math.cos(theta), *x[17:], fixed2, mode, energy)
    if s[0]:
        value = theta if s[0] == 1.0 else s[1]
        raise make_error(int(s[0]), value, np.asarray(True), 0, fixed2)
    if full:
        b = [*x[:4], math.cos(h1), math.sin(h1), *x[4:11], math.cos(h2), math.sin(h2)]
        b += x[11:14]
        r = [0.0] * (_k.FULL_SIZE + 3)
        _k.outputs(
            *b, x[14], x[15], fixed2, s[2], s[3], s[9], s[10], 1.0 + x[17], s[11],
            s[12], False, 0.0, 0.0, r, 0, 1,
        )  # fmt: skip
        return r
    r = [0.0] * (_k.VELOCITY_SIZE + 1)
    _k.velocities(*x[:16], fixed2, *s[2:11], r, 0, 1)
    r[_k.VELOCITY_SIZE] = s[12]
    return r


#: Packers of :func:`one`'s two lengths of floats (velocities, all outputs).
_PACK = {n: struct.Struct(f"{n}d").pack for n in (_k.VELOCITY_SIZE + 1, _k.FULL_SIZE + 3)}


def one_array(r: list[float]) -> np.ndarray:
    """:func:`one`'s floats as one read-only array, to be indexed (fancy indexing copies).

    Packed by :mod:`struct`: some 3× faster than ``np.array`` of a list of floats.
    """
    return np.frombuffer(_PACK[len(r)](*r))


def one_velocities(r: list[float], fixed2: bool) -> dict[str, Any]:
    """:func:`one`'s velocities as the fields of ``PlanarImpactVelocities``.

    Numbers as numpy float64 scalars, vectors as ``(2,)`` rows of one array;
    vehicle 2's fields None against an obstacle.
    """
    (vector_names, vector_rows), (names, rows) = _ONE_VELOCITIES[fixed2]
    values = one_array(r)
    # Not strict=True: its extra next() on an array iterator costs a StopIteration (0.6 µs).
    out = dict(zip(vector_names, values[vector_rows], strict=False))
    out.update(zip(names, values[rows], strict=False))
    out["sliding"] = np.True_ if r[_k.VELOCITY_SIZE] != 0.0 else np.False_
    if fixed2:
        out.update(dict.fromkeys(_VEHICLE2_VELOCITIES))
    return out


def outputs(
    bodies: list[Any],
    cx: Any,
    cy: Any,
    fixed2: bool,
    nx: Any,
    ny: Any,
    pn: Any,
    pt: Any,
    f: Any,
    mu0: Any,
    sliding: Any,
    moments: tuple[Any, Any] | None,
) -> dict[str, Any]:
    """:func:`_planar_kernels.outputs` over broadcast inputs (the paper's procedure).

    ``bodies`` are the 16 body components in the order of :data:`BODY_KEYS`.
    Returns name → array (a vector as a pair ``(x, y)``), as the paper's
    procedure stores them.
    """
    m1, m2 = (0.0, 0.0) if moments is None else moments
    values = [*bodies, cx, cy, nx, ny, pn, pt, f, mu0, sliding, m1, m2]
    try:
        shape = np.broadcast_shapes(*(np.shape(v) for v in values))
    except ValueError as exc:  # the paper's code broadcasts its own arrays: a bug
        raise RuntimeError(f"planar outputs: inputs do not broadcast: {exc}") from exc
    has = moments is not None
    rows = _k.FULL_SIZE_FIXED if fixed2 else _k.FULL_SIZE
    if shape == ():
        r = [0.0] * (_k.FULL_SIZE + 3)
        c = [float(v) for v in bodies]
        h1, h2 = c[4], c[12]
        c = [*c[:4], math.cos(h1), math.sin(h1), *c[5:12], math.cos(h2), math.sin(h2), *c[13:]]
        _k.outputs(
            *c, float(cx), float(cy), fixed2, float(nx), float(ny),
            float(pn), float(pt), float(f), float(mu0), float(sliding), has, float(m1),
            float(m2), r, 0, 1,
        )  # fmt: skip
        buf = np.array(r[:rows])
        clocks = (np.int64(r[-2]), np.int64(r[-1]) if not fixed2 else None)
        slid = np.bool_(r[_k.FULL_SIZE] != 0.0)
        row_arrays = tuple(buf[j].reshape(()) for j in range(rows))
    else:
        from crashrecon.core import _planar_jit as jit

        n = math.prod(shape)
        fl = [readonly(flat(v, shape)) for v in values]
        _, row_arrays = _allocate(_FULL_LAYOUT, rows, n)
        c1, c2 = np.empty(n, np.int64), np.empty(n, np.int64)
        sl = np.empty(n, bool)
        jit.outputs_loop(
            *fl[:18], fixed2, *fl[18:25], has, *fl[25:], scratch(_k.FULL_SIZE + 3),
            row_arrays, sl, c1, c2,
        )  # fmt: skip
        clocks = (c1.reshape(shape), c2.reshape(shape))
        slid = sl.reshape(shape)
    out: dict[str, Any] = {}
    for name, row, vector in _FULL_LAYOUT:
        if row >= rows:
            break
        if vector:
            out[name] = (row_arrays[row].reshape(shape), row_arrays[row + 1].reshape(shape))
        else:
            out[name] = row_arrays[row].reshape(shape)
    out["sliding"] = slid
    out["1.pdof_clock"] = clocks[0]
    if not fixed2:
        out["2.pdof_clock"] = clocks[1]
    return out
