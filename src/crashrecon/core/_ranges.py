"""Ranges of samples for the compiled loops, on the core's threads (internal).

The loops of the kernel modules release the GIL, so two threads
(:mod:`crashrecon.core._threads`) run two ranges at once. Each sample's
outputs depend on that sample alone, so results never depend on the ranges.
The loops' output arrays are made by :func:`output_arrays`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from crashrecon.core import _threads

#: Samples of one range at least: below twice this a call runs in the calling thread.
TASK_SIZE = 16384

#: From this many samples on, a call's outputs are the rows of one array.
ONE_BLOCK_FROM = 1 << 19


def output_arrays(widths: Sequence[int], n: int) -> list[np.ndarray]:
    """New float arrays for a compiled loop's outputs: ``(n,)`` for a width of 1, else ``(w, n)``.

    From :data:`ONE_BLOCK_FROM` samples on, they are the rows of one array:
    one mapping (above glibc's mmap threshold) that the kernel backs with huge
    pages where it can (numpy asks for them), written at about twice the rate
    of separate arrays of small heap pages, each faulted in again on every call
    (measured: a full planar impact at 10⁶ samples 216 → 178 ns a sample, the
    collinear impact 17.4 → 10.4 ns). Below, separate arrays: a Monte-Carlo
    chunk's (131 072 samples) come again from the heap, where one block would
    be a fresh mapping every chunk. Keeping one output of a block keeps the
    memory of all.
    """
    if n < ONE_BLOCK_FROM:
        return [np.empty(n) if w == 1 else np.empty((w, n)) for w in widths]
    block = np.empty((sum(widths), n))
    out, at = [], 0
    for w in widths:
        out.append(block[at] if w == 1 else block[at : at + w])
        at += w
    return out


def ranges(n: int) -> list[tuple[int, int]]:
    """``(lo, hi)`` ranges covering ``0:n``: a few per thread, so a slowed thread holds up little."""
    threads = _threads.get_threads()
    if threads <= 1 or n < 2 * TASK_SIZE:
        return [(0, n)]
    size = max(TASK_SIZE, -(-n // (4 * threads)))
    return [(lo, min(lo + size, n)) for lo in range(0, n, size)]


def run(call: Callable[[int, int], int], n: int) -> int:
    """``sum(call(lo, hi))`` over :func:`ranges` of ``n``; an exception is raised again."""
    parts = ranges(n)
    if len(parts) == 1:
        return call(0, n)
    results = _threads.block_map(lambda t: call(*parts[t]), len(parts))
    total = 0
    for entry in results:
        ok, value = entry  # type: ignore[misc]
        if not ok:
            raise value
        total += int(value)
    return total
