"""The reduction of a Monte-Carlo output (numba; used by :mod:`crashrecon.uncertainty`).

Three passes over a piece of samples give everything the exact statistics need
(see :class:`crashrecon.uncertainty._Stream`): the sums of ``x − shift`` and of
its square, the count of non-finite values, and for each percentile window
``[lo, hi]`` the values below it, at each end, and the values strictly inside
(copied out). numpy needed some 15 passes and as many temporaries for the same,
which made the statistics take more than half of a Monte-Carlo run.

Sums: four lanes within blocks of 512 values, the block sums added with
Neumaier's compensation, so the error does not grow with the chunk. The order
of operations depends on the piece only, so a result is the same bit for bit
wherever the piece is reduced. ``cache=True``: compiled once per machine (in
``__pycache__`` beside this file, or ``~/.cache/numba`` on a read-only install).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_LANE_BLOCK = 512


@nb.njit(cache=True, nogil=True)
def reduce_piece(x, shift, lo, hi, counts, mid, nmid):  # pragma: no cover - compiled
    """Reduce ``x`` (float64, contiguous) against windows ``lo``/``hi`` (3 each).

    ``counts`` (int64[10]) is incremented: ``[0]`` non-finite, ``[1 + j]`` below
    window ``j``, ``[4 + j]`` equal to its lower end, ``[7 + j]`` equal to its
    upper end (when the ends differ); the values strictly inside window ``j``
    are written to ``mid[j, nmid[j]:]`` (``mid`` has one spare column: every
    value is written and the count advanced only for those inside, so there is
    no branch to mispredict). Returns the sums of ``x − shift`` and of its
    square over the finite values.
    """
    n = x.size
    lo0, lo1, lo2 = lo[0], lo[1], lo[2]
    hi0, hi1, hi2 = hi[0], hi[1], hi[2]
    two0 = hi0 != lo0
    two1 = hi1 != lo1
    two2 = hi2 != lo2
    m0, m1, m2 = nmid[0], nmid[1], nmid[2]
    s1 = 0.0
    c1 = 0.0
    s2 = 0.0
    c2 = 0.0
    start = 0
    while start < n:
        end = min(start + _LANE_BLOCK, n)
        # sums: four lanes (a chain of dependent additions is latency-bound)
        a0 = a1 = a2 = a3 = 0.0
        q0 = q1 = q2 = q3 = 0.0
        i = start
        while i + 4 <= end:
            v0, v1, v2, v3 = x[i], x[i + 1], x[i + 2], x[i + 3]
            d0 = v0 - shift if abs(v0) < math.inf else 0.0
            d1 = v1 - shift if abs(v1) < math.inf else 0.0
            d2 = v2 - shift if abs(v2) < math.inf else 0.0
            d3 = v3 - shift if abs(v3) < math.inf else 0.0
            a0 += d0
            a1 += d1
            a2 += d2
            a3 += d3
            q0 += d0 * d0
            q1 += d1 * d1
            q2 += d2 * d2
            q3 += d3 * d3
            i += 4
        while i < end:
            v0 = x[i]
            d0 = v0 - shift if abs(v0) < math.inf else 0.0
            a0 += d0
            q0 += d0 * d0
            i += 1
        a = (a0 + a1) + (a2 + a3)
        t = s1 + a
        if abs(s1) >= abs(a):
            c1 += (s1 - t) + a
        else:
            c1 += (a - t) + s1
        s1 = t
        b = (q0 + q1) + (q2 + q3)
        t = s2 + b
        if abs(s2) >= abs(b):
            c2 += (s2 - t) + b
        else:
            c2 += (b - t) + s2
        s2 = t
        start = end
    # counts over the whole piece: no stores, so the compiler vectorises the loop (in
    # the blocks above it did not: 18 % of the kernel's time went to it)
    nf = 0
    b0 = b1 = b2 = 0
    e0 = e1 = e2 = 0
    f0 = f1 = f2 = 0
    for i in range(n):
        v = x[i]
        fin = abs(v) < math.inf
        nf += not fin
        b0 += fin & (v < lo0)
        b1 += fin & (v < lo1)
        b2 += fin & (v < lo2)
        e0 += v == lo0
        e1 += v == lo1
        e2 += v == lo2
        f0 += two0 & (v == hi0)
        f1 += two1 & (v == hi1)
        f2 += two2 & (v == hi2)
    counts[0] += nf
    counts[1] += b0
    counts[2] += b1
    counts[3] += b2
    counts[4] += e0
    counts[5] += e1
    counts[6] += e2
    counts[7] += f0
    counts[8] += f1
    counts[9] += f2
    # the values strictly inside (never a non-finite one: both tests fail)
    for i in range(n):
        v = x[i]
        mid[0, m0] = v
        m0 += (v > lo0) & (v < hi0)
        mid[1, m1] = v
        m1 += (v > lo1) & (v < hi1)
        mid[2, m2] = v
        m2 += (v > lo2) & (v < hi2)
    nmid[0], nmid[1], nmid[2] = m0, m1, m2
    return s1 + c1, s2 + c2


def reduce(x: np.ndarray, shift: float, lo: np.ndarray, hi: np.ndarray):
    """:func:`reduce_piece` on a fresh output: ``(s1, s2, counts, [inside_j])``."""
    counts = np.zeros(10, dtype=np.int64)
    nmid = np.zeros(3, dtype=np.int64)
    mid = np.empty((3, x.size + 1))  # pages never written are never resident
    s1, s2 = reduce_piece(x, shift, lo, hi, counts, mid, nmid)
    inside = [mid[j, : nmid[j]].copy() for j in range(3)]
    return s1, s2, counts, inside
