"""The collinear impact (paper §2–4), one sample at a time: written once, run two ways.

:func:`impact` is :func:`crashrecon.core.collinear.impact`'s physics for one
pair of bodies, on floats with :mod:`math` only; :func:`impact_loop` runs it
over 1-D arrays of any strides (a broadcast number has stride 0), writing each
output once. A single impact calls :func:`impact` directly (no numba); arrays
go through the compiled versions (:mod:`crashrecon.core._jit`). The model,
signs and sources are in :mod:`crashrecon.core.collinear`. This module must
not import numba or numpy.
"""

from __future__ import annotations

import math

#: The outputs of :func:`impact` after its status, in order (fields of ``CollinearImpact``).
FIELDS = (
    "common_velocity",
    "v1_after",
    "v2_after",
    "delta_v1",
    "delta_v2",
    "closing_speed",
    "separation_speed",
    "energy_loss",
    "compression_impulse",
    "restitution_impulse",
)

_INF = math.inf
_FAILED = (1.0, *(math.nan,) * 10)


def impact(m1: float, v1: float, m2: float, v2: float, k: float) -> tuple[float, ...]:
    """``(status, *FIELDS)`` of one collinear impact (SI).

    ``status`` is 0, or 1 where an input is out of range (a mass not > 0, a
    velocity not finite, ``k`` outside [0, 1], both masses infinite) or the
    bodies move apart (``v1 < v2``); the caller's checks then say which.
    """
    if not (m1 > 0.0 and m2 > 0.0 and 0.0 <= k <= 1.0) or (m1 == _INF and m2 == _INF):
        return _FAILED
    closing = v1 - v2
    if not closing >= 0.0 or not (abs(v1) < _INF and abs(v2) < _INF):
        return _FAILED
    if m1 == _INF or m2 == _INF:  # a rigid body: the mass fractions exactly 1 and 0
        f1 = 1.0 if m1 == _INF else 0.0
        f2 = 1.0 - f1
        mu = m2 if m1 == _INF else m1
    else:
        f2 = m2 / (m1 + m2)
        f1 = 1.0 - f2
        mu = m1 * f2
    one_plus_k = 1.0 + k
    delta_v1 = -one_plus_k * f2 * closing
    delta_v2 = one_plus_k * f1 * closing
    s_comp = mu * closing
    return (
        0.0,
        v1 - f2 * closing,  # = f1 v1 + f2 v2
        v1 + delta_v1,
        v2 + delta_v2,
        delta_v1,
        delta_v2,
        closing,
        k * closing,
        0.5 * (1.0 - k * k) * s_comp * closing,
        s_comp,
        k * s_comp,
    )


def impact_loop(m1, v1, m2, v2, k, lo, hi, out):  # type: ignore[no-untyped-def]
    """:func:`impact` for samples ``lo:hi``; ``out`` is a tuple of the 10 output arrays.

    Returns the number of samples whose status is not 0 (their outputs are not written).
    """
    o0, o1, o2, o3, o4, o5, o6, o7, o8, o9 = out
    count = 0
    for i in range(lo, hi):
        r = impact(m1[i], v1[i], m2[i], v2[i], k[i])
        if r[0] != 0.0:
            count += 1
            continue
        o0[i] = r[1]
        o1[i] = r[2]
        o2[i] = r[3]
        o3[i] = r[4]
        o4[i] = r[5]
        o5[i] = r[6]
        o6[i] = r[7]
        o7[i] = r[8]
        o8[i] = r[9]
        o9[i] = r[10]
    return count
