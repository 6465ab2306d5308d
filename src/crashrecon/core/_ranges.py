"""Ranges of samples for the compiled loops, on the core's threads (internal).

The loops of the kernel modules release the GIL, so two threads
(:mod:`crashrecon.core._threads`) run two ranges at once. Each sample's
outputs depend on that sample alone, so results never depend on the ranges.
"""

from __future__ import annotations

from collections.abc import Callable

from crashrecon.core import _threads

#: Samples of one range at least: below twice this a call runs in the calling thread.
TASK_SIZE = 16384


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
