"""Exact, mergeable Monte-Carlo statistics of one output, without its samples.

The streaming machinery of :mod:`crashrecon.uncertainty`: a pilot piece fixes
each output's shift and percentile brackets (:class:`_Plan`); every later piece,
in the main process or a worker, is reduced to counts, sums and the few values
inside the brackets (:class:`_Partial`, by the kernel of
:mod:`crashrecon._reduce_kernel`); :class:`_Stream` merges them and gives the
same mean, standard deviation and percentiles as numpy on all samples
(:class:`OutputStats`). The run's per-draw validity is kept one bit a draw
(:class:`DrawMasks`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from crashrecon.core._threads import block_map

#: Half-width of a percentile's bracket, in binomial standard deviations of
#: the rank estimated from the samples so far (see :class:`_Stream`).
WINDOW_SIGMAS = 6.0

#: A bracket holding more values than this is narrowed to what the samples so
#: far allow (and again each time it has doubled since): memory ~ √N, not N.
NARROW_AT = 16_384

_QUANTILES = (0.05, 0.5, 0.95)
_PILOT = 32_768  # values the first brackets are chosen from


class _WindowMissError(Exception):
    """A percentile fell outside the bracket chosen from the first samples."""


@dataclass(frozen=True)
class _Plan:
    """How a piece of one output is reduced: its shift, reference angle and the
    three percentile brackets ``[lo[j], hi[j]]``. Sent to the workers: the
    brackets change only what is kept (memory), never a result."""

    kind: str
    shift: float
    ref: float | None
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def prepare(self, values: Any) -> np.ndarray:
        a = np.ascontiguousarray(values, dtype=float)
        if self.kind == "angle":
            a = _unwrap(a, self.ref)  # a new array where it shifts any
        return a

    def reduce(self, values: Any) -> _Partial:
        from crashrecon._reduce_kernel import reduce

        v = np.asarray(values)
        if self.kind != "angle" and v.ndim == 1 and v.size and v.strides[0] == 0:
            return self._constant(float(v[0]), v.size)  # one value broadcast: no pass at all
        a = self.prepare(v)
        if (
            self.lo[0] == self.hi[2]  # the pilot was one value: every window collapsed to it
            and a.size
            and a[0] == self.lo[0]
            and bool(np.all(a == a[0]))  # one vectorised pass, a fifth of the kernel's time
        ):
            return self._constant(float(a[0]), a.size)
        s1, s2, counts, inside = reduce(a, self.shift, np.array(self.lo), np.array(self.hi))
        c = counts.tolist()
        return _Partial(
            int(a.size) - c[0], c[0], [s1], [s2], c[1:4], c[4:7], c[7:10], [[m] for m in inside],
            self.lo, self.hi,
        )  # fmt: skip

    def _constant(self, x: float, n: int) -> _Partial:
        """The partial of ``n`` copies of ``x``, as the kernel counts them."""
        if not math.isfinite(x):
            return _Partial(nonfinite=n)
        d = x - self.shift
        part = _Partial(n=n, s1=[n * d], s2=[n * (d * d)], lo=self.lo, hi=self.hi)
        for j in range(3):
            lo, hi = self.lo[j], self.hi[j]
            part.below[j] = n if x < lo else 0
            part.at_lo[j] = n if x == lo else 0
            part.at_hi[j] = n if x == hi and hi != lo else 0
            if lo < x < hi:
                part.inside[j] = [np.full(n, x)]
        return part


@dataclass
class _Partial:
    """What pieces add to an output's statistics; partials merge exactly in any order
    (counts, multisets of values; the sums are added with :func:`math.fsum` at the end)."""

    n: int = 0
    nonfinite: int = 0
    s1: list[float] = field(default_factory=list)
    s2: list[float] = field(default_factory=list)
    below: list[int] = field(default_factory=lambda: [0, 0, 0])
    at_lo: list[int] = field(default_factory=lambda: [0, 0, 0])
    at_hi: list[int] = field(default_factory=lambda: [0, 0, 0])
    inside: list[list[np.ndarray]] = field(default_factory=lambda: [[], [], []])
    #: the windows (lows, highs) the counts were made against (None: nothing counted)
    lo: tuple[float, ...] | None = None
    hi: tuple[float, ...] | None = None


def _unwrap(a: np.ndarray, ref: float) -> np.ndarray:
    """The angles shifted by whole turns into [ref − π, ref + π) (in place if needed)."""
    if a.size and ref - math.pi <= a.min() and a.max() < ref + math.pi:
        return a  # the usual case for concentrated angles: nothing to shift
    x = a - ref
    out = ~((x >= -math.pi) & (x < math.pi))  # NaN stays NaN either way
    x[out] = np.remainder(x[out] + math.pi, 2 * math.pi) - math.pi
    x += ref
    return x


def _brackets(m: int) -> tuple[list[Any], list[Any]]:
    """The ranks (among ``m`` values) that bracket each percentile with
    ±WINDOW_SIGMAS binomial deviations; ∓inf where a bracket reaches past the ends."""
    los: list[Any] = []
    his: list[Any] = []
    for q in _QUANTILES:
        half = WINDOW_SIGMAS * math.sqrt(q * (1 - q) / m) + WINDOW_SIGMAS / m
        plo, phi = q - half, q + half
        r_hi = math.ceil(phi * (m - 1)) + 1
        los.append(-math.inf if plo <= 0 else math.floor(plo * (m - 1)))
        his.append(math.inf if phi >= 1 or r_hi >= m else r_hi)
    return los, his


def _rebin(
    below: int,
    at_lo: int,
    at_hi: int,
    pool: np.ndarray,
    old: tuple[float, float],
    new: tuple[float, float],
) -> tuple[int, int, int, np.ndarray]:
    """A window's counts and kept values, made against ``old`` = (low, high), counted
    again against ``new``, which lies within it (windows only ever narrow).

    Returns ``(below, at_lo, at_hi, inside)`` for ``new``; what lies above it is
    the rest of the samples, counted nowhere.
    """
    (old_lo, old_hi), (lo, hi) = old, new
    below += int(np.count_nonzero(pool < lo)) + (at_lo if old_lo < lo else 0)
    n_lo = (at_lo if old_lo == lo else 0) + int(np.count_nonzero(pool == lo))
    if hi == lo:  # a collapsed window counts its one value at its low end
        n_hi = 0
        n_lo += at_hi if old_hi == lo else 0
    else:
        n_hi = (at_hi if old_hi == hi else 0) + int(np.count_nonzero(pool == hi))
    return below, n_lo, n_hi, pool[(pool > lo) & (pool < hi)]


class _Stream:
    """Exact statistics of one output, accumulated piece by piece without its samples.

    Mean and standard deviation from sums about a shift (the first piece's
    median), so a large mean does not cancel the spread; the sums of each
    piece are added with :func:`math.fsum`, so they do not depend on the order
    in which pieces arrive. Each percentile of ``np.percentile``'s linear
    method is bracketed by a window of values chosen from the first piece
    (±``WINDOW_SIGMAS`` binomial standard deviations of the rank); every piece
    adds how many of its values fall below each window and at each of its ends,
    and keeps those strictly inside. A window holding more than ``NARROW_AT``
    values is narrowed to what all the samples so far allow, so the values kept
    grow like √N (a constant output keeps none: all its values sit at the ends;
    a flag or a category ends with a window between two neighbouring values). At
    the end the counts prove that the two order statistics each percentile needs
    lie inside their window, and a selection among the kept values gives them
    exactly — the same numbers as ``np.percentile`` on all samples. The samples
    of a Monte-Carlo run are independent draws, so a miss is a ~1e-9 event; it is
    detected, never papered over (:class:`_WindowMissError`), and the run is
    repeated keeping every sample. Angles are first unwrapped by whole turns to
    within ±π of the first piece's circular mean, so that 359° and 1° average to
    0°, not 180°; their statistics are those of the unwrapped angles.

    ``total``, if given, bounds the number of values the stream will see (the
    run's samples: one value a sample at most; a stream given more would find
    its windows missed, which is detected as any miss is).
    The final percentile of ``N`` values lies from that of the first ``n`` by a
    standard deviation of √(q(1−q)(1/n − 1/N)) as a fraction of the samples, not
    √(q(1−q)/n): the values still to come are independent of those seen.
    Narrowed to that, the windows hold at most about half of what they held at
    the end of a run without ``total`` (at the run's middle), and little at its end.

    A partial reduced with an older plan (in a worker, while this stream
    narrowed its windows) is counted again against the current windows.
    """

    def __init__(self, kind: str, total: int | None = None) -> None:
        self.kind = kind
        self.total = total
        self.plan: _Plan | None = None
        self.part = _Partial()
        self._next = [NARROW_AT] * 3

    # the totals, as the tests and callers read them
    @property
    def n(self) -> int:
        return self.part.n

    @property
    def nonfinite(self) -> int:
        return self.part.nonfinite

    def start(self, values: Any) -> None:
        """Shift, reference angle and brackets from the finite ``values`` of a first piece."""
        a = np.asarray(values, dtype=float)
        a = a[np.isfinite(a)]
        if a.size == 0:
            return
        ref = None
        if self.kind == "angle":
            # the reference from a subsample: any angle near the bulk unwraps the same
            _, _, unwrapped = circular_spread(a if a.size <= 49_152 else a[:: a.size // 32_768])
            ref = float(np.median(unwrapped))
            a = _unwrap(a, ref)
        # ~32 768 values: a larger subsample costs more to select than it saves later
        sub = a if a.size <= 49_152 else a[:: a.size // _PILOT]
        m = sub.size
        los, his = _brackets(m)
        ranks = sorted({r for r in (*los, *his) if isinstance(r, int)} | {(m - 1) // 2})
        part = np.partition(sub, ranks)
        shift = float(part[(m - 1) // 2])
        lo = tuple(float(part[r]) if isinstance(r, int) else r for r in los)
        hi = tuple(float(part[r]) if isinstance(r, int) else r for r in his)
        self.plan = _Plan(self.kind, shift, ref, lo, hi)

    def add(self, values: Any) -> None:
        """Reduce and merge one piece (the first one also fixes the plan)."""
        if self.plan is None:
            self.start(values)
        if self.plan is None:  # nothing finite yet, so nothing finite here
            self.part.nonfinite += int(np.size(values))
            return
        self.merge(self.plan.reduce(values))

    def merge(self, p: _Partial) -> None:
        """Add a partial reduced with this stream's plan (or an earlier one of it)."""
        t = self.part
        t.n += p.n
        t.nonfinite += p.nonfinite
        t.s1 += p.s1
        t.s2 += p.s2
        plan = self.plan
        for j in range(3):
            inside = [x for x in p.inside[j] if x.size]
            below, at_lo, at_hi = p.below[j], p.at_lo[j], p.at_hi[j]
            if p.lo is not None and (p.lo[j], p.hi[j]) != (plan.lo[j], plan.hi[j]):
                # reduced (in a worker) with an older plan, whose window was wider:
                # counted again against this one, else a miss could pass unseen
                pool = np.concatenate(inside) if inside else np.empty(0)
                below, at_lo, at_hi, pool = _rebin(
                    below, at_lo, at_hi, pool, (p.lo[j], p.hi[j]), (plan.lo[j], plan.hi[j])
                )
                inside = [pool] if pool.size else []
            t.below[j] += below
            t.at_lo[j] += at_lo
            t.at_hi[j] += at_hi
            t.inside[j] += inside
        self._maybe_narrow()

    def _pool(self, j: int) -> np.ndarray:
        parts = self.part.inside[j]
        if len(parts) != 1:
            self.part.inside[j] = [np.concatenate(parts) if parts else np.empty(0)]
        return self.part.inside[j][0]

    def _maybe_narrow(self) -> None:
        t, plan = self.part, self.plan
        lo, hi = list(plan.lo), list(plan.hi)
        changed = False
        for j in range(3):
            inside = sum(x.size for x in t.inside[j])
            if inside + t.at_lo[j] + t.at_hi[j] <= self._next[j] and (
                # knowing the total, the windows shrink towards the end: narrowed again
                # once they hold twice what the samples so far allow
                self.total is None or inside <= max(NARROW_AT, 4 * self._half(j) * t.n)
            ):
                continue
            pool = self._pool(j)
            new_lo, new_hi = self._narrowed(j, pool)
            if (new_lo, new_hi) != (lo[j], hi[j]):
                below, at_lo, at_hi, pool = _rebin(
                    t.below[j], t.at_lo[j], t.at_hi[j], pool, (lo[j], hi[j]), (new_lo, new_hi)
                )
                t.below[j], t.at_lo[j], t.at_hi[j] = below, at_lo, at_hi
                t.inside[j] = [pool]
                lo[j], hi[j] = new_lo, new_hi
                changed = True
            self._next[j] = max(NARROW_AT, 2 * (pool.size + t.at_lo[j] + t.at_hi[j]))
        if changed:
            self.plan = dataclasses.replace(plan, lo=tuple(lo), hi=tuple(hi))

    def _half(self, j: int) -> float:
        """Half-width of percentile ``j``'s window, as a fraction of the samples so far."""
        q, n = _QUANTILES[j], self.part.n
        # the rank deviation of the final percentile from this one (values yet to come
        # are independent); N ≥ the final count, so 1/N only ever widens the window
        to_come = 1.0 / n - (1.0 / self.total if self.total else 0.0)
        return WINDOW_SIGMAS * math.sqrt(q * (1 - q) * max(to_come, 0.0)) + WINDOW_SIGMAS / n

    def _narrowed(self, j: int, pool: np.ndarray) -> tuple[float, float]:
        """The bracket of percentile ``j`` that all samples so far allow (within the old)."""
        t, q = self.part, _QUANTILES[j]
        n = t.n
        half = self._half(j)
        lo, hi = self.plan.lo[j], self.plan.hi[j]
        ranks = []
        if q - half > 0:
            ranks.append(math.floor((q - half) * (n - 1)) - t.below[j])
        if q + half < 1:
            ranks.append(math.ceil((q + half) * (n - 1)) + 1 - t.below[j])
        vals = self._at_ranks(j, pool, ranks)
        if q - half > 0:
            v = vals.pop(0)
            if v is not None and v > lo:
                lo = v
        if q + half < 1:
            v = vals.pop(0)
            if v is not None and v < hi:
                hi = v
        return lo, hi

    def _at_ranks(self, j: int, pool: np.ndarray, ranks: list[int]) -> list[float | None]:
        """The values of the given ranks within window ``j`` (None: not in the window)."""
        t = self.part
        a, b = t.at_lo[j], pool.size
        inner = sorted({r - a for r in ranks if a <= r < a + b})
        part = np.partition(pool, inner) if inner else pool
        out: list[float | None] = []
        for r in ranks:
            if 0 <= r < a:
                out.append(self.plan.lo[j])
            elif a <= r < a + b:
                out.append(float(part[r - a]))
            elif a + b <= r < a + b + t.at_hi[j]:
                out.append(self.plan.hi[j])
            else:
                out.append(None)
        return out

    def stats(self, path: str, samples: np.ndarray | None = None) -> OutputStats:
        """The statistics; ``samples`` (all of them, if kept) stand in for a missed window."""
        t = self.part
        n = t.n
        if n == 0:
            return OutputStats(
                path, self.kind, 0, math.nan, math.nan, math.nan, math.nan, math.nan
            )
        pct = []
        for j, q in enumerate(_QUANTILES):
            virtual = (n - 1) * q  # numpy's virtual index for the linear method
            k = math.floor(virtual)
            k2 = min(k + 1, n - 1)
            frac = virtual - k
            got = self._at_ranks(j, self._pool(j), [k - t.below[j], k2 - t.below[j]])
            if None in got:
                if samples is None:
                    raise _WindowMissError(path)
                a = np.asarray(samples, dtype=float)
                a = a[np.isfinite(a)]
                a = _unwrap(a, self.plan.ref) if self.kind == "angle" else a
                pct = list(np.percentile(a, [5, 50, 95]))
                break
            x, y = got
            diff = y - x  # numpy's lerp, exact at both ends
            pct.append(y - diff * (1.0 - frac) if frac >= 0.5 else x + diff * frac)
        s1, s2 = math.fsum(t.s1), math.fsum(t.s2)
        mean = self.plan.shift + s1 / n
        var = (s2 - s1 * s1 / n) / (n - 1) if n > 1 else 0.0
        sd = math.sqrt(max(var, 0.0))
        return OutputStats(path, self.kind, n, mean, sd, pct[0], pct[1], pct[2])

    @property
    def varies(self) -> bool:
        """Not one and the same value in every sample (or some not finite)."""
        return self.part.nonfinite > 0 or any(x > 0 for x in self.part.s2)


def _reduce_with(plan: _Plan | None, values: Any) -> _Partial | np.ndarray:
    """A piece reduced with ``plan``; without a plan yet, the finite values themselves
    (the main process starts the stream from the earliest chunk that has some)."""
    if plan is not None:
        return plan.reduce(values)
    a = np.asarray(values, dtype=float)
    if not np.isfinite(a).any():
        return _Partial(nonfinite=int(a.size))
    return a


def _merge_into(acc: _Partial, p: _Partial) -> None:
    """Add ``p`` to ``acc``: partials of one chunk, reduced with one plan."""
    if p.lo is not None:
        acc.lo, acc.hi = p.lo, p.hi
    acc.n += p.n
    acc.nonfinite += p.nonfinite
    acc.s1 += p.s1
    acc.s2 += p.s2
    for j in range(3):
        acc.below[j] += p.below[j]
        acc.at_lo[j] += p.at_lo[j]
        acc.at_hi[j] += p.at_hi[j]
        acc.inside[j] += p.inside[j]


@dataclass(frozen=True)
class OutputStats:
    """Statistics of one output over the valid samples (SI).

    ``path`` is ``<analysis>.<result field>``; ``kind`` its quantity kind, as
    the analysis declared it in its tables (``"si"`` where it shows the field nowhere).
    """

    path: str
    kind: str
    n_valid: int
    mean: float
    sd: float
    p5: float
    p50: float
    p95: float


def circular_spread(a: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Circular mean and standard deviation of angles (rad), and the angles unwrapped
    to within ±π of the mean: an average of 359° and 1° is 0°, not 180°."""
    s, c = np.mean(np.sin(a)), np.mean(np.cos(a))
    mean = math.atan2(s, c)
    r = min(math.hypot(s, c), 1.0)
    sd = math.sqrt(-2.0 * math.log(r)) if r > 0 else math.inf
    unwrapped = mean + np.angle(np.exp(1j * (a - mean)))
    # report the mean in the range the samples were given in
    shift = 2 * math.pi * round((float(np.median(a)) - mean) / (2 * math.pi))
    return mean + shift, sd, unwrapped + shift


def stats_dict(s: OutputStats) -> dict[str, Any]:
    """JSON of an output's statistics: a yes/no output gives its ``share`` of "yes"
    (no mean ± sd, no percentiles); the others their SI statistics and ``si_unit``."""
    from crashrecon.core._result import to_builtin
    from crashrecon.units import KINDS

    if s.kind == "flag":
        return {
            "path": s.path,
            "kind": "flag",
            "n_valid": s.n_valid,
            "share": to_builtin(s.mean) if s.n_valid else None,
        }
    out = to_builtin(s)
    out["si_unit"] = KINDS[s.kind].si_unit if s.kind in KINDS else ""
    return out


def _all_stats(streams: dict[str, _Stream], kept: dict[str, np.ndarray]) -> dict[str, OutputStats]:
    """Each stream's final statistics (its own selection: on the core's threads), in order;
    the first error (a missed window) is raised as a serial loop would meet it."""
    items = list(streams.items())
    done = block_map(lambda i: items[i][1].stats(items[i][0], kept.get(items[i][0])), len(items))
    out: dict[str, OutputStats] = {}
    for (k, _), entry in zip(items, done, strict=True):
        if entry is None:  # not run: an earlier stream's error stopped the map
            break
        ok, value = entry  # type: ignore[misc]
        if not ok:
            raise value
        out[k] = value
    return out


class _DrawMask:
    """Which of ``n`` draws an analysis solved, one bit a draw (``np.packbits``) where the
    chunks start on whole bytes (a chunk size that is a multiple of 8), else one byte.

    The bits mark the draws *not* solved, in zeroed memory that a chunk whose draws
    were all solved never writes: the kernel maps such pages only when touched, so
    a run without failures holds no memory for them at all.
    """

    def __init__(self, n: int, chunk_size: int) -> None:
        self.n = n
        self.packed = chunk_size % 8 == 0
        self.failed = np.zeros(
            (n + 7) // 8 if self.packed else n, np.uint8 if self.packed else bool
        )

    @classmethod
    def of(cls, mask: np.ndarray) -> _DrawMask:
        out = cls(mask.size, 8)
        out.set(0, mask)
        return out

    def set(self, at: int, mask: np.ndarray) -> None:
        """The draws ``at`` to ``at + mask.size`` (``at`` a chunk's start)."""
        a, b = (at // 8, at // 8 + (mask.size + 7) // 8) if self.packed else (at, at + mask.size)
        if mask.all():
            if self.failed[a:b].any():  # set before (reading untouched pages maps none)
                self.failed[a:b] = 0
        else:
            self.failed[a:b] = np.packbits(~mask) if self.packed else ~mask

    def array(self) -> np.ndarray:
        if self.packed:
            return ~np.unpackbits(self.failed, count=self.n).astype(bool)
        return ~self.failed


class DrawMasks(Mapping):
    """Per analysis, a boolean mask over the draws done (``name → array``).

    Held one bit a draw (the failures, so that a run without any holds none),
    so that 10⁸ draws of two analyses take at most 25 MB, not 200 MB; each read
    unpacks a new boolean array.
    """

    def __init__(self, masks: dict[str, _DrawMask]) -> None:
        self.masks = masks

    def __getitem__(self, name: str) -> np.ndarray:
        return self.masks[name].array()

    def __iter__(self) -> Iterator[str]:
        return iter(self.masks)

    def __len__(self) -> int:
        return len(self.masks)

    def __repr__(self) -> str:
        return f"DrawMasks({', '.join(self.masks)})"
