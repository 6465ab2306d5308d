"""Time-domain integrator for N vehicles in a line with crush springs (paper §6–8).

:func:`simulate_line` integrates a line of vehicles, each adjacent pair in
contact through its own pair of laws (:mod:`crashrecon.core.spring_laws`): it
agrees with the closed forms of :mod:`crashrecon.core.springs` and handles
tabulated laws, gaps, repeated contact and simultaneous contacts. One
scenario per call (scalar parameters, vectors over vehicles); sign
convention as in :mod:`crashrecon.core.springs`.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
    check_positive_or_inf,
)
from crashrecon.core._ode import MIN_RTOL, brentq, dop853
from crashrecon.core._result import Result
from crashrecon.core.spring_laws import (
    CrushLaw,
    RigidLaw,
    _check_law,
)
from crashrecon.errors import ConvergenceError, InputError, NoSolutionError

__all__ = ["ContactEpisode", "LineSimulation", "simulate_line"]

Array = NDArray[np.float64]


# ---------------------------------------------------------------------------
# Time-domain integrator: N vehicles in a line
# ---------------------------------------------------------------------------

_OPEN, _LOADING, _ELASTIC, _STUCK = 0, 1, 2, 3
#: Hysteresis on the "faces close again" events, m: touching faces must not chatter.
_EPS_X = 1e-10
#: Relative force tolerance of the stuck (rigid drop segment) transitions.
_TOL_F = 1e-9
#: Elastic rebounds shorter than this (m) are treated as fully plastic by the integrator.
_MIN_REBOUND = 1e-9
#: Unloading lines stiffer than this many times the loading secant are integrated as plastic
#: (a continuous law with k < 0.003): they would only make the ODE needlessly stiff.
_MAX_UNLOADING_RATIO = 1e5
#: Relative speeds below this (m/s) are no collision (and never a turning point).
_MIN_SPEED = 1e-7


class _Curve:
    """Monotone piecewise-linear ``y(x)``; slope ``end`` beyond the last point (None: hold)."""

    __slots__ = ("end", "xs", "ys")

    def __init__(self, xs: list[float], ys: list[float], end: float | None):
        self.xs, self.ys, self.end = xs, ys, end

    def __call__(self, x: float) -> float:
        xs, ys = self.xs, self.ys
        if x <= xs[0]:
            return ys[0]
        if x >= xs[-1]:
            return ys[-1] + (self.end * (x - xs[-1]) if self.end else 0.0)
        i = bisect.bisect_right(xs, x) - 1
        return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])

    def array(self, x: Array) -> Array:
        y = np.interp(x, self.xs, self.ys) if len(self.xs) > 1 else np.full_like(x, self.ys[0])
        if self.end:
            y = np.where(x > self.xs[-1], self.ys[-1] + self.end * (x - self.xs[-1]), y)
        return y


class _Side:
    """One vehicle's crush zone at one contact: law and memory of its maximum crush."""

    __slots__ = ("absorbed", "force", "inverse", "lamu", "law", "permanent", "rigid", "x_max")

    def __init__(self, law: CrushLaw):
        self.law = law
        self.rigid = isinstance(law, RigidLaw)
        xs, ps, k_end = law._loading_points()
        if self.rigid:
            self.inverse = _Curve([0.0], [0.0], 0.0)
        else:
            self.inverse = _Curve(ps, xs, None if k_end is None else 1.0 / k_end)
        self.x_max = self.permanent = self.lamu = self.force = self.absorbed = 0.0

    def unload(self, x_max: float) -> None:
        self.x_max = x_max
        if self.rigid or x_max <= 0:
            self.permanent = x_max
            self.lamu = self.force = self.absorbed = 0.0
            return
        un = self.law.unloading(x_max)
        cu = float(un.unloading_stiffness)
        secant = float(un.peak_force) / x_max
        if float(un.rebound) < _MIN_REBOUND or cu > _MAX_UNLOADING_RATIO * secant:
            # Practically plastic: an elastic line this short would only be a very stiff
            # spring for the integrator (tiny k); keep the crush, dissipate everything.
            self.permanent, self.lamu, self.force = x_max, 0.0, 0.0
            self.absorbed = float(un.energy_stored)
            return
        self.permanent = float(un.permanent_set)
        self.lamu = 1.0 / cu
        self.force = float(un.unloading_force)
        self.absorbed = float(un.energy_absorbed)

    def state(self) -> tuple[float, float, float]:
        return self.x_max, self.permanent, self.lamu


Piece = tuple[float, float, float, float]  # (x from, x to, force at x from, slope), m, m, N, N/m


def _pieces(xs: list[float], ys: list[float], end: float | None) -> list[Piece]:
    """Linear pieces of a piecewise-linear P(X); ``end``: slope of an unbounded last piece."""
    out = [
        (xs[i], xs[i + 1], ys[i], (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]))
        for i in range(len(xs) - 1)
    ]
    if end is not None:
        out.append((xs[-1], math.inf, ys[-1], end))
    return out


def _select(pieces: list[Piece], x: float, w: float) -> int:
    """The piece holding ``x``; within ``_EPS_X`` of a boundary, the one the motion enters."""
    starts = [p[0] for p in pieces]
    i = min(max(bisect.bisect_right(starts, x) - 1, 0), len(pieces) - 1)
    if w < 0 and i > 0 and x - pieces[i][0] <= _EPS_X:
        i -= 1
    elif w > 0 and i < len(pieces) - 1 and pieces[i][1] - x <= _EPS_X:
        i += 1
    return i


class _Contact:
    """Adjacent pair ``j`` (vehicle j's front against vehicle j+1's rear)."""

    def __init__(self, index: int, rear: CrushLaw, front: CrushLaw, gap: float):
        self.index = index
        self.sides = (_Side(rear), _Side(front))
        self.gap = gap
        if self.sides[0].rigid and self.sides[1].rigid:
            raise InputError(
                f"laws[{index}]", "RIGID, RIGID", reason="two rigid faces cannot be in contact"
            )
        # Series loading curve X(P) = Σ x_i(P) (equal force), inverted to P(X).
        ends = [s.inverse.end for s in self.sides]
        p_end = min(
            (s.inverse.xs[-1] for s in self.sides if s.inverse.end is None), default=math.inf
        )
        ps = sorted({p for s in self.sides for p in s.inverse.xs if p <= p_end})
        xs = [sum(s.inverse(p) for s in self.sides) for p in ps]
        slope = None if any(e is None for e in ends) else 1.0 / sum(ends)  # type: ignore[arg-type]
        self.load = _Curve(xs, ps, slope)
        self.load_pieces = _pieces(xs, ps, slope)
        self.mode = _OPEN
        self.piece = 0
        self.p_peak = 0.0
        self.x_peak = 0.0
        self.sum_perm = 0.0
        self.p_low = 0.0
        self.elastic_pieces: list[Piece] | None = None
        self.episode: dict[str, float] | None = None

    def set_peak(self, x_rel: float) -> None:
        """Maximum compression at total crush ``x_rel``: each side's unloading line."""
        x_rel = max(x_rel, self.x_peak)  # the memory of the maximum crush never shrinks
        p = self.load(x_rel)
        for s in self.sides:
            s.unload(s.inverse(p))
        self.p_peak = p
        self.x_peak = sum(s.x_max for s in self.sides)
        self.sum_perm = sum(s.permanent for s in self.sides)
        # Elastic branch: each side x_i(P) = min(x_max, Δ + P/c′) in series.
        pts = sorted({0.0, *(s.force for s in self.sides)})
        xs: list[float] = []
        ys: list[float] = []
        for q in pts:
            x = sum(min(s.x_max, s.permanent + s.lamu * q) for s in self.sides)
            if not xs or x > xs[-1]:
                xs.append(x)
                ys.append(q)
        if len(xs) > 1:
            self.elastic_pieces = _pieces(xs, ys, None)
            self.p_low = ys[-1]
        else:
            self.elastic_pieces, self.p_low = None, 0.0

    def pieces(self) -> list[Piece] | None:
        if self.mode == _LOADING:
            return self.load_pieces
        if self.mode == _ELASTIC:
            return self.elastic_pieces
        return None

    def current(self) -> Piece | None:
        ps = self.pieces()
        return None if ps is None else ps[self.piece]


@dataclass(frozen=True)
class ContactEpisode(Result):
    """One contact episode of an adjacent pair, from touch to separation; SI.

    Attributes
    ----------
    contact
        Index ``j`` of the pair (vehicle ``j`` behind, vehicle ``j + 1`` ahead).
    start_time, time_of_max_crush, separation_time
        s; ``time_of_max_crush`` is the last maximum compression in the
        episode (the time of the peak force if there was no new loading).
    compression_duration, restitution_duration
        ``time_of_max_crush − start_time`` and
        ``separation_time − time_of_max_crush``, s.
    closing_speed, separation_speed
        Relative speed of the pair at touch and at separation, m/s.
    restitution
        ``separation_speed/closing_speed`` (kinematic; other contacts may act
        at the same time).
    peak_force
        N.
    delta_v_rear, delta_v_front
        Velocity changes caused by this contact's impulse alone, m/s.
    energy_absorbed_rear, energy_absorbed_front
        Energy dissipated in the rear vehicle's front and in the front
        vehicle's rear during the episode, J.
    """

    contact: int
    start_time: float
    time_of_max_crush: float
    separation_time: float
    compression_duration: float
    restitution_duration: float
    closing_speed: float
    separation_speed: float
    restitution: float
    peak_force: float
    delta_v_rear: float
    delta_v_front: float
    energy_absorbed_rear: float
    energy_absorbed_front: float


@dataclass(frozen=True)
class LineSimulation(Result):
    """Time-domain simulation of N vehicles in a line; SI.

    Vehicles are indexed from the rear (0) to the front (N−1); contact ``j``
    is between vehicle ``j``'s front and vehicle ``j + 1``'s rear.

    Attributes
    ----------
    time
        Output times, s (solver steps and every event; a time appears twice
        where the force jumps, e.g. the drop at maximum compression).
    position
        Displacement of each c.g. from its initial position, m, shape (N, T).
    velocity, acceleration
        m/s and m/s², shape (N, T).
    contact_force
        Compression force of each contact, N, shape (N−1, T).
    front_crush, rear_crush
        Crush of each vehicle's front and rear, m, shape (N, T) (zero where
        that end has no contact).
    velocities_before, velocities_after, delta_v
        m/s, shape (N,).
    max_front_crush, max_rear_crush, permanent_front_crush, permanent_rear_crush
        m, shape (N,).
    energy_absorbed_front, energy_absorbed_rear, energy_absorbed
        Energy dissipated in each vehicle's front, rear and in total, J, (N,).
    peak_force
        Largest force of each contact, N, shape (N−1,).
    energy_loss
        Total dissipated energy, J.
    episodes
        Every contact episode in time order.
    """

    time: Array
    position: Array
    velocity: Array
    acceleration: Array
    contact_force: Array
    front_crush: Array
    rear_crush: Array
    velocities_before: Array
    velocities_after: Array
    delta_v: Array
    max_front_crush: Array
    max_rear_crush: Array
    permanent_front_crush: Array
    permanent_rear_crush: Array
    energy_absorbed_front: Array
    energy_absorbed_rear: Array
    energy_absorbed: Array
    peak_force: Array
    energy_loss: float
    episodes: tuple[ContactEpisode, ...]

    def restitution(self) -> float:
        """Effective restitution of a two-vehicle run: ``(v2′ − v1′)/(v1 − v2)``."""
        if self.velocities_before.size != 2:
            raise InputError(
                "vehicles", self.velocities_before.size, reason="restitution() needs exactly 2"
            )
        v1, v2 = self.velocities_before
        w1, w2 = self.velocities_after
        return float((w2 - w1) / (v1 - v2))


class _Line:
    """The event-driven state machine behind :func:`simulate_line`.

    Between events every contact force is linear in the overlap (one piece
    of its piecewise-linear branch, extended smoothly beyond the piece), so
    the integrator never steps across a kink; the events are the piece
    boundaries, maximum compression, separation, touch and the ends of the
    stuck (rigid) states.
    """

    def __init__(
        self,
        masses: Array,
        velocities: Array,
        contacts: list[_Contact],
        rtol: float,
        atol: float,
        max_step: float,
        max_time: float,
        max_segments: int,
    ):
        self.n = masses.size
        self.inv_m = [0.0 if math.isinf(m) else 1.0 / m for m in masses.tolist()]
        self.contacts = contacts
        self.gaps = [c.gap for c in contacts]
        self.rtol, self.max_step, self.max_time = rtol, max_step, max_time
        self.max_segments = max_segments
        spread = float(np.ptp(velocities))
        self.tol_v = max(1e-9 * spread, _MIN_SPEED)
        finite = [m for m in masses.tolist() if not math.isinf(m)]
        mv = max(finite) * max(spread, 1.0)
        n = self.n
        self.atol = np.concatenate(
            [np.full(n, atol), np.full(n, atol * max(spread, 1.0)), np.full(n - 1, atol * mv)]
        )
        self.segments: list[tuple[Array, Array, list[tuple[Any, ...]]]] = []
        self.episodes: list[ContactEpisode] = []
        self._active: list[tuple[int, float, float, float]] = []
        self._stuck: list[int] = []
        self._stuck_inv: Array | None = None

    # -- forces ------------------------------------------------------------------
    def _rel(self, j: int, y: Sequence[float]) -> tuple[float, float]:
        n = self.n
        return y[j] - y[j + 1] - self.gaps[j], y[n + j] - y[n + j + 1]

    def _prepare(self, y: Sequence[float]) -> None:
        """Pick each active contact's piece and set up the stuck constraint system."""
        self._active = []
        for c in self.contacts:
            ps = c.pieces()
            if ps is not None:
                x, w = self._rel(c.index, y)
                c.piece = _select(ps, x, w)
                x0, _, p0, s = ps[c.piece]
                self._active.append((c.index, x0 + c.gap, p0, s))
        self._stuck = [c.index for c in self.contacts if c.mode == _STUCK]
        self._stuck_inv = self._stuck_matrix(self._stuck)

    def _stuck_matrix(self, stuck: list[int]) -> Array | None:
        if not stuck:
            return None
        im = self.inv_m
        pos = {j: r for r, j in enumerate(stuck)}
        a = np.zeros((len(stuck), len(stuck)))
        for r, j in enumerate(stuck):
            a[r, r] = -(im[j] + im[j + 1])
            if j - 1 in pos:
                a[r, pos[j - 1]] = im[j]
            if j + 1 in pos:
                a[r, pos[j + 1]] = im[j + 1]
        return np.linalg.inv(a)

    def _solve_stuck(self, p: list[float], stuck: list[int], inv: Array) -> None:
        """Constraint forces keeping each stuck pair together (equal accelerations)."""
        im = self.inv_m
        members = set(stuck)
        rhs = []
        for j in stuck:
            b = 0.0
            if j - 1 >= 0 and j - 1 not in members:
                b -= im[j] * p[j - 1]
            if j + 1 < self.n - 1 and j + 1 not in members:
                b -= im[j + 1] * p[j + 1]
            rhs.append(b)
        for j, q in zip(stuck, (inv @ np.array(rhs)).tolist(), strict=True):
            p[j] = q

    def forces(self, y: Sequence[float]) -> list[float]:
        p = [0.0] * (self.n - 1)
        for j, x0, p0, s in self._active:
            p[j] = p0 + s * (y[j] - y[j + 1] - x0)
        if self._stuck_inv is not None:
            self._solve_stuck(p, self._stuck, self._stuck_inv)
        return p

    def rhs(self, t: float, y: Array) -> Array:
        yl = y.tolist()
        n = self.n
        p = self.forces(yl)
        im = self.inv_m
        acc = [0.0] * n
        for j, q in enumerate(p):
            if q:
                acc[j] -= q * im[j]
                acc[j + 1] += q * im[j + 1]
        return np.array(yl[n : 2 * n] + acc + p)

    def trial_stuck_force(self, j: int, y: Sequence[float]) -> float:
        """Contact force if pair ``j`` were held at its current crush."""
        stuck = sorted({*self._stuck, j})
        inv = self._stuck_matrix(stuck)
        p = [0.0] * (self.n - 1)
        for i, x0, p0, s in self._active:
            if i != j:
                p[i] = p0 + s * (y[i] - y[i + 1] - x0)
        self._solve_stuck(p, stuck, inv)  # type: ignore[arg-type]
        return p[j]

    # -- transitions ----------------------------------------------------------
    def _release_level(self, c: _Contact) -> float:
        return max(c.p_low - _TOL_F * c.p_peak, 0.5 * _TOL_F * c.p_peak)

    def _start(self, c: _Contact, t: float, y: Sequence[float]) -> None:
        _, w = self._rel(c.index, y)
        c.mode = _ELASTIC if c.elastic_pieces is not None else _LOADING
        c.episode = {
            "start": t,
            "closing": w,
            "impulse": y[2 * self.n + c.index],
            "abs0": c.sides[0].absorbed,
            "abs1": c.sides[1].absorbed,
            "peak_time": t,
            "peak": 0.0,
        }

    def _end(self, c: _Contact, t: float, y: Sequence[float]) -> None:
        c.mode = _OPEN
        ep = c.episode
        if ep is None:  # pragma: no cover - an open contact always has an episode
            return
        _, w = self._rel(c.index, y)
        j = c.index
        imp = y[2 * self.n + j] - ep["impulse"]
        closing = ep["closing"]
        self.episodes.append(
            ContactEpisode(
                contact=j,
                start_time=ep["start"],
                time_of_max_crush=ep["peak_time"],
                separation_time=t,
                compression_duration=ep["peak_time"] - ep["start"],
                restitution_duration=t - ep["peak_time"],
                closing_speed=closing,
                separation_speed=-w,
                restitution=(-w / closing) if closing > 0 else 0.0,
                peak_force=ep["peak"],
                delta_v_rear=-imp * self.inv_m[j],
                delta_v_front=imp * self.inv_m[j + 1],
                energy_absorbed_rear=c.sides[0].absorbed - ep["abs0"],
                energy_absorbed_front=c.sides[1].absorbed - ep["abs1"],
            )
        )
        c.episode = None

    def _peak(self, c: _Contact, t: float, y: list[float]) -> None:
        x_rel, _ = self._rel(c.index, y)
        c.set_peak(x_rel)
        if c.episode is not None and c.p_peak >= c.episode["peak"]:
            c.episode["peak"] = c.p_peak
            c.episode["peak_time"] = t
        pc = self.trial_stuck_force(c.index, y)
        if pc > c.p_low + _TOL_F * c.p_peak:
            c.mode = _STUCK
            self._lock(c.index, y)
            return
        self._lock(c.index, y)  # the pair at one velocity: exactly the turning point
        if c.elastic_pieces is not None:
            c.mode = _ELASTIC
        else:
            self._end(c, t, y)

    def _lock(self, j: int, y: list[float]) -> None:
        """Give pair ``j`` (and every vehicle stuck to it) one velocity, keeping momentum.

        The maximum-compression event fires at a relative speed of ``-tol_v``;
        without this projection (it changes the kinetic energy by about
        ``μ tol_v²/2``, 1e-13 J) a stuck pair would drift apart at that speed and
        re-trigger the event, and a plastic pair would creep apart for ever.
        """
        n = self.n
        lo = hi = j
        while lo > 0 and self.contacts[lo - 1].mode == _STUCK:
            lo -= 1
        while hi < n - 2 and self.contacts[hi + 1].mode == _STUCK:
            hi += 1
        block = range(lo, hi + 2)
        rigid = [i for i in block if self.inv_m[i] == 0.0]
        if rigid:
            v = y[n + rigid[0]]
        else:
            mass = [1.0 / self.inv_m[i] for i in block]
            v = sum(m * y[n + i] for m, i in zip(mass, block, strict=True)) / sum(mass)
        for i in block:
            y[n + i] = v

    def _release(self, c: _Contact, t: float, y: Sequence[float]) -> None:
        if c.elastic_pieces is not None:
            c.mode = _ELASTIC
        else:
            self._end(c, t, y)

    def settle(self, t: float, y: list[float]) -> None:
        """Apply every transition the state calls for (events at the same instant)."""
        for _ in range(8 * self.n + 16):
            self._prepare(y)
            changed = False
            for c in self.contacts:
                x, w = self._rel(c.index, y)
                if c.mode == _LOADING:
                    if w < -self.tol_v or x < c.x_peak - 2 * _EPS_X:
                        self._peak(c, t, y)
                        changed = True
                    elif c.piece == len(c.load_pieces) - 1 and x > c.load_pieces[-1][1]:
                        self._overflow(c, t)
                elif c.mode == _ELASTIC:
                    if x < c.sum_perm - _EPS_X or (x <= c.sum_perm and w <= 0):
                        self._end(c, t, y)
                        changed = True
                    elif x > c.x_peak + _EPS_X:
                        c.mode = _LOADING
                        changed = True
                elif c.mode == _OPEN:
                    if x > c.sum_perm + _EPS_X:
                        self._start(c, t, y)
                        changed = True
                else:
                    pc = self.forces(y)[c.index]
                    if pc > c.p_peak * (1 + _TOL_F):
                        c.mode = _LOADING
                        changed = True
                    elif pc < self._release_level(c):
                        self._release(c, t, y)
                        changed = True
                if changed:
                    break
            if not changed:
                self._prepare(y)
                return
        raise ConvergenceError(  # pragma: no cover - guards against chattering
            f"contact states did not settle at t = {t:g} s"
        )

    @staticmethod
    def _overflow(c: _Contact, t: float) -> None:
        raise NoSolutionError(
            f"contact {c.index}: the crush exceeds the tabulated loading curve at "
            f"t = {t:g} s; extend the table"
        )

    def _events(self) -> tuple[list[Any], list[tuple[int, str, float, float | None]]]:
        """Event functions and their tags (pair, kind, direction, overlap level or None)."""
        funcs: list[Any] = []
        tags: list[tuple[int, str, float, float | None]] = []
        n = self.n

        def add(fun: Any, direction: float, j: int, kind: str, level: float | None = None) -> None:
            fun.direction = direction  # every event ends the segment
            funcs.append(fun)
            tags.append((j, kind, direction, level))

        def crossing(j: int, level: float, direction: float, kind: str) -> None:
            add(lambda t, y: y[j] - y[j + 1] - level, direction, j, kind, level)

        for c in self.contacts:
            j, g = c.index, c.gap
            if c.mode == _LOADING:
                tol = self.tol_v
                add(lambda t, y, j=j, tol=tol: y[n + j] - y[n + j + 1] + tol, -1, j, "peak")
                x0, x1, _, _ = c.load_pieces[c.piece]
                # Piece boundaries with hysteresis ±_EPS_X (the force is continuous there),
                # so that a state sitting on a boundary cannot re-fire the event at once.
                if c.piece > 0:
                    crossing(j, x0 - _EPS_X + g, -1, "piece")
                # Closing too slowly for the peak event to see it turn: unloading regardless.
                crossing(j, c.x_peak - _EPS_X + g, -1, "fallback")
                if math.isfinite(x1):
                    last = c.piece == len(c.load_pieces) - 1
                    crossing(j, x1 + _EPS_X + g, 1, "overflow" if last else "piece")
            elif c.mode == _ELASTIC:
                pieces = c.elastic_pieces or []
                x0, x1, _, _ = pieces[c.piece]
                if c.piece == 0:
                    crossing(j, c.sum_perm + g, -1, "separate")
                else:
                    crossing(j, x0 - _EPS_X + g, -1, "piece")
                if c.piece == len(pieces) - 1:
                    crossing(j, c.x_peak + _EPS_X + g, 1, "reload")
                else:
                    crossing(j, x1 + _EPS_X + g, 1, "piece")
            elif c.mode == _OPEN:
                crossing(j, c.sum_perm + _EPS_X + g, 1, "touch")
            else:
                top, low = c.p_peak * (1 + _TOL_F), self._release_level(c)
                add(lambda t, y, j=j, top=top: self.forces(y.tolist())[j] - top, 1, j, "yield")
                add(lambda t, y, j=j, low=low: self.forces(y.tolist())[j] - low, -1, j, "release")
        return funcs, tags

    def _missed(
        self, sol: Any, tags: list[tuple[int, str, float, float | None]]
    ) -> tuple[float, int] | None:
        """The earliest overlap event that crossed its level and came back within one step.

        The integrator compares the signs of an event function at the two ends of a
        step, so a pair that passes a piece boundary and turns back inside one step
        goes unseen (and is integrated on the wrong piece). Every overlap is
        monotone between its turning points, so checking the step points and the
        turning points (roots of the relative velocity) finds every crossing.
        """
        ts = sol.t
        if ts.size < 2:
            return None
        n = self.n
        ys = sol.y
        turns = []
        for j in range(n - 1):
            w = ys[n + j] - ys[n + j + 1]
            # signs, not the product w[k]·w[k+1], which underflows to 0 for tiny speeds
            for k in np.nonzero(np.sign(w[:-1]) * np.sign(w[1:]) < 0)[0].tolist():
                turns.append(
                    brentq(lambda tt, j=j: _rel_speed(sol.sol(tt), n, j), ts[k], ts[k + 1])
                )
        if turns:
            tc = np.sort(np.concatenate([ts, turns]))
            yc = sol.sol(tc)
        else:
            tc, yc = ts, ys
        best: tuple[float, int] | None = None
        for i, (j, _, direction, level) in enumerate(tags):
            if level is None or sol.t_events[i].size:
                continue
            beyond = np.nonzero(direction * (yc[j] - yc[j + 1] - level) > 0)[0]
            if beyond.size == 0 or beyond[0] == 0:
                continue
            k = int(beyond[0])

            def g(tt: float, j: int = j, level: float = level) -> float:
                yy = sol.sol(tt)
                return float(yy[j] - yy[j + 1] - level)

            root = brentq(g, tc[k - 1], tc[k], xtol=1e-15)
            if root < ts[-1] and (best is None or root < best[0]):
                best = (root, i)
        return best

    def _snapshot(self) -> list[tuple[Any, ...]]:
        return [
            (c.mode, c.current(), c.sides[0].state(), c.sides[1].state()) for c in self.contacts
        ]

    def run(self, y0: Array) -> tuple[float, Array]:
        n = self.n
        t, y = 0.0, y0.copy()
        # Pairs touching and closing at t = 0 start loading; all others are open.
        for c in self.contacts:
            x, w = self._rel(c.index, y.tolist())
            if x >= 0 and w > self.tol_v:
                self._start(c, t, y.tolist())
        for _ in range(self.max_segments):
            yl = y.tolist()
            self.settle(t, yl)
            y = np.array(yl)
            if all(c.mode == _OPEN for c in self.contacts):
                best, who = math.inf, None
                for c in self.contacts:
                    x, w = self._rel(c.index, y.tolist())
                    if w > self.tol_v:
                        tau = max((c.sum_perm - x) / w, 0.0)
                        if tau < best:
                            best, who = tau, c
                if who is None:
                    if not self.segments:  # nothing ever touched: one output point
                        self.segments.append((np.array([t]), y[:, None].copy(), self._snapshot()))
                    return t, y
                y1 = y.copy()
                y1[:n] += y[n : 2 * n] * best
                self.segments.append(
                    (np.array([t, t + best]), np.stack([y, y1], 1), self._snapshot())
                )
                t, y = t + best, y1
                self._start(who, t, y.tolist())
                continue
            funcs, tags = self._events()
            snap = self._snapshot()
            # Short steps against the stiffest active piece keep the dense output (which
            # locates the events and gives the state there) as accurate as the steps.
            rates = [s * (self.inv_m[j] + self.inv_m[j + 1]) for j, _, _, s in self._active]
            fastest = math.sqrt(max(rates, default=0.0))
            step = min(self.max_step, 0.05 * 2 * math.pi / fastest) if fastest else self.max_step
            sol = dop853(
                self.rhs,
                (t, t + self.max_time),
                y,
                events=funcs,
                rtol=self.rtol,
                atol=self.atol,
                max_step=step,
            )
            if sol.status == -1:  # pragma: no cover - the right-hand side is bounded
                raise ConvergenceError(f"integration failed at t = {t:g} s: {sol.message}")
            if sol.status == 0:
                raise ConvergenceError(
                    f"contacts still active {self.max_time:g} s after t = {t:g} s; raise max_time"
                )
            fired = [i for i, te in enumerate(sol.t_events) if te.size]
            ts, ys = sol.t, sol.y
            missed = self._missed(sol, tags)
            if missed is not None:
                # A crossing the step-end sign test could not see: end the segment there.
                t_m, i_m = missed
                keep = ts < t_m
                ts = np.append(ts[keep], t_m)
                ys = np.column_stack([ys[:, keep], sol.sol(t_m)])
                fired = [i_m]
            elif len(fired) == 1 and tags[fired[0]][1] == "peak":
                # The peak event fires at a relative speed of -tol_v (robust detection);
                # the turning point itself is where that speed is zero.
                j = tags[fired[0]][0]
                w = ys[n + j] - ys[n + j + 1]
                before = np.nonzero(w >= 0)[0]
                if before.size:
                    k = int(before[-1])
                    t_m = brentq(
                        lambda tt, j=j, d=sol.sol: _rel_speed(d(tt), n, j),
                        ts[k],
                        ts[-1],
                        xtol=1e-15,
                    )
                    keep = ts < t_m
                    ts = np.append(ts[keep], t_m)
                    ys = np.column_stack([ys[:, keep], sol.sol(t_m)])
            self.segments.append((ts, ys, snap))
            t, y = float(ts[-1]), ys[:, -1].copy()
            yl = y.tolist()
            for i in fired:
                j, kind = tags[i][0], tags[i][1]
                c = self.contacts[j]
                if kind in ("peak", "fallback"):
                    self._peak(c, t, yl)
                elif kind == "overflow":
                    self._overflow(c, t)
                elif kind in ("reload", "yield"):
                    c.mode = _LOADING
                elif kind == "separate":
                    self._end(c, t, yl)
                elif kind == "touch":
                    self._start(c, t, yl)
                elif kind == "release":
                    self._release(c, t, yl)
                # "piece": the next piece is picked by _prepare in settle().
                self._prepare(yl)
            y = np.array(yl)
        raise ConvergenceError(f"more than {self.max_segments} contact phases; raise max_segments")

    # -- output -----------------------------------------------------------------
    def histories(self) -> tuple[Array, Array, Array, Array, Array]:
        n = self.n
        ts, ys, fs, front, rear = [], [], [], [], []
        for t, y, snap in self.segments:
            x = y[:n]
            p = np.zeros((n - 1, t.size))
            stuck = []
            for j, (mode, piece, _, _) in enumerate(snap):
                if piece is not None:
                    x0, _, p0, s = piece
                    # Clip the roundoff of the event at which the segment ends.
                    p[j] = np.maximum(p0 + s * (x[j] - x[j + 1] - self.gaps[j] - x0), 0.0)
                elif mode == _STUCK:
                    stuck.append(j)
            if stuck:
                inv = self._stuck_matrix(stuck)
                for k in range(t.size):
                    col = p[:, k].tolist()
                    self._solve_stuck(col, stuck, inv)  # type: ignore[arg-type]
                    p[:, k] = col
            fr = np.zeros((n, t.size))
            re = np.zeros((n, t.size))
            for j, (mode, _, s0, s1) in enumerate(snap):
                for side, state, out, row in ((0, s0, fr, j), (1, s1, re, j + 1)):
                    x_max, perm, lamu = state
                    if mode == _LOADING:
                        out[row] = self.contacts[j].sides[side].inverse.array(p[j])
                    elif mode == _OPEN:
                        out[row] = perm
                    else:
                        out[row] = np.minimum(x_max, perm + lamu * p[j])
            ts.append(t)
            ys.append(y)
            fs.append(p)
            front.append(fr)
            rear.append(re)
        return (
            np.concatenate(ts),
            np.concatenate(ys, axis=1),
            np.concatenate(fs, axis=1),
            np.concatenate(front, axis=1),
            np.concatenate(rear, axis=1),
        )


def _rel_speed(y: Array, n: int, j: int) -> float:
    return float(y[n + j] - y[n + j + 1])


def _pair_laws(laws: Any, count: int) -> list[tuple[CrushLaw, CrushLaw]]:
    if isinstance(laws, CrushLaw):
        laws = [laws] * count
    if (
        count == 1
        and isinstance(laws, tuple)
        and len(laws) == 2
        and all(isinstance(law, CrushLaw) for law in laws)
    ):
        laws = [laws]  # two vehicles: (front law of vehicle 0, rear law of vehicle 1)
    if not isinstance(laws, Sequence) or len(laws) != count:
        raise InputError(
            "laws",
            f"{type(laws).__name__} of length {len(laws) if isinstance(laws, Sequence) else '?'}",
            reason=f"give one law, or {count} entries (one per adjacent pair), each a law "
            "or a (rear vehicle's front law, front vehicle's rear law) pair",
        )
    out = []
    for j, item in enumerate(laws):
        if isinstance(item, CrushLaw):
            pair = (item, item)
        elif isinstance(item, Sequence) and len(item) == 2:
            pair = (_check_law(item[0], f"laws[{j}][0]"), _check_law(item[1], f"laws[{j}][1]"))
        else:
            raise InputError(
                f"laws[{j}]", type(item).__name__, reason="is not a law or a pair of laws"
            )
        for i, law in enumerate(pair):
            for name in ("loading_stiffness", "unloading_stiffness", "restitution"):
                if np.ndim(getattr(law, name, 0.0) if law.is_linear else 0.0) != 0:
                    raise InputError(
                        f"laws[{j}][{i}].{name}",
                        "an array",
                        reason="simulate_line runs one scenario: law parameters must be scalars",
                    )
        out.append(pair)
    return out


def simulate_line(
    masses: ArrayLike,
    velocities: ArrayLike,
    laws: CrushLaw | Sequence[CrushLaw | tuple[CrushLaw, CrushLaw]],
    gaps: ArrayLike = 0.0,
    *,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    max_step: float = math.inf,
    max_time: float = 100.0,
    max_segments: int = 10_000,
) -> LineSimulation:
    """Integrate N vehicles in a line with crush springs between neighbours.

    ``m_i ẍ_i = P_{i−1} − P_i`` with contact forces ``P_j(X_j) >= 0`` of the
    overlap ``X_j = x_j − x_{j+1} − gap_j``, found by equal force in the two
    crush zones of the pair (springs in series). Each side follows its law:
    loading curve while its crush grows; at maximum compression (event
    ``Ẋ_j = 0``) the force drops to the unloading lines; unloading/reloading
    along them; separation at zero force (event ``X_j = Δ``); re-contact when
    the deformed faces touch again; reloading past the maximum crush
    continues on the loading curve. While a pair sits on the rigid part of a
    drop (force between the unloading and the peak force) it moves as one
    body and carries the constraint force (simultaneous contacts).
    DOP853 (:func:`crashrecon.core._ode.dop853`, as ``solve_ivp``'s) between the events; free flight
    (all faces apart) is advanced exactly.

    Numerics: between events every contact force is linear in the overlap
    (one piece of its piecewise-linear branch), so no step straddles a kink;
    crossings that a step enters and leaves again (near a turning point) are
    found on the dense output; the turning point of each maximum compression
    is located where the relative speed is zero. Steps are at most 1/20 of
    the shortest period of the active pieces. Relative speeds below
    ``max(1e-9·(speed spread), 1e-7 m/s)`` count as zero; faces touch again
    0.1 nm past contact (hysteresis against chattering). An unloading line
    shorter than 1 nm, or stiffer than 1e5 times the loading secant (a
    continuous law with ``k < 0.003``), is integrated as fully plastic: its
    energy counts as absorbed and it returns none (the closed form keeps the
    exact ``k``).

    For two vehicles with linear laws this reproduces :func:`two_vehicles`
    (to ~1e-8 relative with the default tolerances).

    Parameters
    ----------
    masses
        kg, shape (N,), N >= 2, ordered from the rear vehicle to the front
        one; ``inf`` is a barrier (never two adjacent).
    velocities
        m/s, shape (N,), at ``t = 0``.
    laws
        One :class:`CrushLaw` for every face, or N−1 entries (pair ``j`` =
        vehicle ``j``'s front and vehicle ``j + 1``'s rear), each a law (both
        faces) or a tuple ``(rear vehicle's front law, front vehicle's rear
        law)``. Scalar parameters (one scenario).
    gaps
        Initial clearances between the faces, m, scalar or shape (N−1,).
    rtol, atol
        Integrator tolerances (``atol`` in m, scaled for velocities and
        impulses).
    max_step
        Largest solver step, s (smaller gives denser histories).
    max_time
        Longest time any contact phase may last, s.
    max_segments
        Largest number of contact phases (guards against chattering).

    Returns
    -------
    LineSimulation

    Raises
    ------
    InputError
        Bad masses, velocities, gaps or laws.
    NoSolutionError
        A crush beyond a tabulated curve, or an inconsistent unloading rule.
    ConvergenceError
        Contacts that do not end within ``max_time`` or ``max_segments``.
    """
    m = check_positive_or_inf(masses, "masses", "kg")
    v = check_finite(velocities, "velocities")
    if m.ndim != 1 or m.size < 2:
        raise InputError("masses", f"shape {m.shape}", reason="need a 1-D array of >= 2 masses")
    if v.shape != m.shape:
        raise InputError("velocities", f"shape {v.shape}", f"shape {m.shape} (one per vehicle)")
    inf = np.isinf(m)
    if np.any(inf[1:] & inf[:-1]):
        raise InputError(
            "masses", "inf, inf", reason="two adjacent bodies cannot both be infinite"
        )
    if np.all(inf):  # pragma: no cover - caught above for N >= 2
        raise InputError("masses", "inf", reason="need a finite mass")
    g = check_nonnegative(gaps, "gaps", "m")
    try:
        g = np.broadcast_to(g, (m.size - 1,)).astype(float)
    except ValueError as exc:
        raise InputError("gaps", f"shape {g.shape}", f"scalar or shape ({m.size - 1},)") from exc
    pairs = _pair_laws(laws, m.size - 1)
    rtol_f = float(check_in_range(rtol, "rtol", MIN_RTOL, 1e-3))  # dop853 refuses less
    atol_f = float(check_positive(atol, "atol"))
    max_step_f = float(check_positive_or_inf(max_step, "max_step", "s"))
    max_time_f = float(check_positive(max_time, "max_time", "s"))
    if isinstance(max_segments, bool) or not isinstance(max_segments, int) or max_segments < 1:
        raise InputError("max_segments", max_segments, "integers >= 1")
    contacts = [_Contact(j, a, b, float(g[j])) for j, (a, b) in enumerate(pairs)]
    line = _Line(m, v, contacts, rtol_f, atol_f, max_step_f, max_time_f, max_segments)
    y0 = np.concatenate([np.zeros(m.size), v, np.zeros(m.size - 1)])
    _, y_end = line.run(y0)
    time, y, force, front, rear = line.histories()
    n = m.size
    vel = y[n : 2 * n]
    acc = np.zeros_like(vel)
    inv_m = np.array(line.inv_m)[:, None]
    acc[:-1] -= force * inv_m[:-1]
    acc[1:] += force * inv_m[1:]
    front_state = [c.sides[0] for c in contacts]
    rear_state = [c.sides[1] for c in contacts]
    zero = np.zeros(1)
    max_front = np.concatenate([[s.x_max for s in front_state], zero])
    max_rear = np.concatenate([zero, [s.x_max for s in rear_state]])
    perm_front = np.concatenate([[s.permanent for s in front_state], zero])
    perm_rear = np.concatenate([zero, [s.permanent for s in rear_state]])
    abs_front = np.concatenate([[s.absorbed for s in front_state], zero])
    abs_rear = np.concatenate([zero, [s.absorbed for s in rear_state]])
    v_after = y_end[n : 2 * n].copy()
    episodes = tuple(sorted(line.episodes, key=lambda e: (e.start_time, e.contact)))
    return LineSimulation(
        time=time,
        position=y[:n],
        velocity=vel,
        acceleration=acc,
        contact_force=force,
        front_crush=front,
        rear_crush=rear,
        velocities_before=v.copy(),
        velocities_after=v_after,
        delta_v=v_after - v,
        max_front_crush=max_front,
        max_rear_crush=max_rear,
        permanent_front_crush=perm_front,
        permanent_rear_crush=perm_rear,
        energy_absorbed_front=abs_front,
        energy_absorbed_rear=abs_rear,
        energy_absorbed=abs_front + abs_rear,
        peak_force=np.array([c.p_peak for c in contacts]),
        energy_loss=float(np.sum(abs_front + abs_rear)),
        episodes=episodes,
    )
