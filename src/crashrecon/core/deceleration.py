"""Deceleration laws of a run-out and their integration (paper §11–13).

Every run-out resistance of this package has the form ``a(v) = c + k·μ(v)``
along one stretch of path (:class:`ResistanceLaw`): a constant part ``c``
(rolling resistance, grade, fixed drag per unit mass; negative downhill)
and a friction part ``k·μ(v)``. The run-out of a vehicle
(:mod:`crashrecon.core.runout`) and of a train joined to a vehicle
(:mod:`crashrecon.core.rail`) are sequences of such laws, integrated here:

- constant friction: the closed form ``v_out² = v_in² − 2 a L`` per stretch,
  in one compiled kernel (numba, :mod:`crashrecon.core._runout_kernels`) for
  scalars and arrays alike;
- speed-dependent friction: the quadrature ``s(v₀) = ∫₀^{v₀} v / a(v) dv``
  (the paper's stepwise method, §13, done exactly), on one speed grid shared
  by every sample when the law is the same for all, else one grid per
  sample, inverted in ``E = v²/2``;
- the independent check: an adaptive Runge–Kutta integration in time
  (:func:`integrate_laws`, DOP853 of :mod:`crashrecon.core._ode` with stop events).

:func:`forward_runout` runs a body from its initial speed until it stops;
:func:`backward_runout` goes from the end of the path back to its start
(the paper's direction, §11). Entry losses (a kerb) take ``2·loss`` off
``v²`` where a stretch starts.

Units: SI throughout (m, s, m/s, m/s², J/kg).

References
----------
Source paper §11–13 (``docs/methods.md``). Hairer, Nørsett & Wanner,
*Solving Ordinary Differential Equations I* (DOP853, :mod:`crashrecon.core._ode`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._inputs import Array, flat, shape_of, store
from crashrecon.core._inputs import finite as _finite
from crashrecon.core._inputs import length as _check_length
from crashrecon.core._inputs import nonnegative as _nonnegative
from crashrecon.core._result import Result
from crashrecon.core.friction import FrictionLike, _evaluate, _normalise_friction
from crashrecon.errors import ConvergenceError, CrashReconError, InputError, NoSolutionError

__all__ = [
    "ROW_NODES",
    "SHARED_NODES",
    "LawProfile",
    "LawTrajectory",
    "ResistanceLaw",
    "backward_runout",
    "forward_runout",
    "integrate_laws",
]

#: Grid nodes of the speed quadrature when every sample shares one law.
SHARED_NODES = 4097
#: Grid nodes per sample when the law itself varies from sample to sample.
ROW_NODES = 1025
#: Upper bound of grid cells held in memory at once (rows × nodes): 64 rows of
#: ROW_NODES, tables of 512 KiB that stay in the cache (a workspace of a few MiB).
_CHUNK_CELLS = 1 << 16
#: The rows of per-sample grids are independent, so the chunk size changes no number;
#: only which offending sample an error reports first may depend on it: where a chunk
#: raises, the quadrature is run again in chunks of this many cells (the reference).
_ERROR_CHUNK_CELLS = 1 << 21


def _kernels() -> Any:
    """The compiled kernels (:mod:`crashrecon.core._runout_kernels`), imported on first use."""
    from crashrecon.core import _runout_kernels

    return _runout_kernels


def _enter(v: Array, p: _Flat, stop_index: NDArray[np.int64], index: int) -> Array:
    """The entry losses of a stretch on ``v`` (in place); the losses incurred, J/kg."""
    n = v.shape[0]
    if p.entry.ndim == 0 and p.entry == 0:
        return np.zeros(n)  # no loss: nothing changes
    loss = np.empty(n)
    _kernels()._enter_kernel(v, flat(p.entry, (n,)), loss, stop_index, index)
    return loss


def _advance_constant(
    v: Array, p: _Flat, index: int, stop_index: NDArray[np.int64]
) -> tuple[Array, Array, Array]:
    """Closed form over one constant-friction stretch, on ``v`` in place (to the exit speed;
    a body it stops stops here): (distance, time, ∫μ ds)."""
    n = v.shape[0]
    length, base, gain, mu = (flat(x, (n,)) for x in (p.length, p.base, p.gain, p.mu))
    alive = v > 0
    dist, tim, mud = (np.empty(n) for _ in range(3))
    if (
        _kernels()._advance_kernel(v, length, base, gain, mu, dist, tim, mud, stop_index, index)
        >= 0
    ):
        a = (base + gain * mu)[alive & np.isinf(length)]
        raise NoSolutionError(
            f"the run-out would never end: beyond the path (stretch {index}, "
            f"{p.law.label or 'unnamed'}) the deceleration is {float(np.min(a)):.4g} m/s² <= 0 "
            "(no resistance, or a downgrade steeper than the friction)"
        )
    return dist, tim, mud


def _retreat_constant(v: Array, p: _Flat, index: int) -> tuple[Array, Array]:
    """Closed form backward over a constant stretch and its entry loss, on ``v`` in place
    (from the speed where it ends to the speed arriving at its start): (time, ∫μ ds)."""
    n = v.shape[0]
    length, base, gain, mu = (flat(x, (n,)) for x in (p.length, p.base, p.gain, p.mu))
    tim, mud = np.empty(n), np.empty(n)
    no_rest, unreachable = _kernels()._retreat_kernel(
        v, length, base, gain, mu, flat(p.entry, (n,)), tim, mud
    )
    if no_rest >= 0:
        raise NoSolutionError(
            f"a body cannot come to rest on stretch {index} ({p.law.label or 'unnamed'}): its "
            f"deceleration is {float(np.min(base + gain * mu)):.4g} m/s² <= 0 (no resistance, "
            "or a downgrade steeper than the friction)"
        )
    if unreachable >= 0:
        raise NoSolutionError(
            f"no speed at the start of stretch {index} ({p.law.label or 'unnamed'}) reaches the "
            "given speed at its end: the downgrade would accelerate the body beyond it"
        )
    return tim, mud


# --------------------------------------------------------------------------- laws
@dataclass(frozen=True, eq=False)
class ResistanceLaw:
    """Deceleration along one stretch of path: ``a(v) = c + k·μ(v)``.

    The common form of every run-out resistance in this package: a constant
    part ``c`` (rolling, grade, fixed drag per unit mass; may be negative
    downhill) and a friction part ``k·μ(v)``. :meth:`PathSegment.law` and the
    rail module build these; :func:`forward_runout`,
    :func:`backward_runout` and :func:`integrate_laws` integrate them.

    Attributes
    ----------
    length
        Length of the stretch, m (>= 0; ``inf`` only for the last law of a
        forward run-out).
    constant_deceleration
        c, m/s² (signed).
    friction_gain
        k, m/s² (>= 0): the normal force per unit mass that μ multiplies.
    friction
        μ: a number (or array), or a function of speed (m/s).
    entry_loss
        Specific energy lost where the stretch starts (a kerb), J/kg.
    label
        Free text.
    """

    length: ArrayLike
    constant_deceleration: ArrayLike = 0.0
    friction_gain: ArrayLike = 0.0
    friction: FrictionLike = 0.0
    entry_loss: ArrayLike = 0.0
    label: str = ""
    _mu: Any = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "length", store(_check_length(self.length, "length", allow_inf=True))
        )
        object.__setattr__(
            self,
            "constant_deceleration",
            store(_finite(self.constant_deceleration, "constant_deceleration")),
        )
        object.__setattr__(
            self, "friction_gain", store(_nonnegative(self.friction_gain, "friction_gain"))
        )
        object.__setattr__(
            self, "entry_loss", store(_nonnegative(self.entry_loss, "entry_loss", "J/kg"))
        )
        mu, _ = _normalise_friction(self.friction, "friction")
        if mu is not None:
            object.__setattr__(self, "friction", store(mu))
        object.__setattr__(self, "_mu", mu)

    @property
    def speed_dependent(self) -> bool:
        """True if μ is a function of speed."""
        return self._mu is None

    def friction_at(self, speed: ArrayLike) -> Array:
        """μ(v) at ``speed`` (m/s), checked finite and >= 0."""
        return _evaluate(
            self.friction, np.maximum(np.asarray(speed, dtype=float), 0.0), "friction"
        )

    def deceleration(self, speed: ArrayLike) -> Array:
        """a(v), m/s², at ``speed`` (m/s)."""
        return np.asarray(self.constant_deceleration) + np.asarray(
            self.friction_gain
        ) * self.friction_at(speed)

    def _params(self) -> tuple[Any, ...]:
        return (self.length, self.constant_deceleration, self.friction_gain, self.entry_loss) + (
            (self.friction,) if self._mu is not None else ()
        )


def _check_laws(
    laws: Sequence[ResistanceLaw] | ResistanceLaw, open_end: bool
) -> tuple[ResistanceLaw, ...]:
    if isinstance(laws, ResistanceLaw):
        laws = (laws,)
    laws = tuple(laws)
    if not laws:
        raise InputError("laws", "[]", reason="give at least one resistance law")
    for i, law in enumerate(laws):
        if not isinstance(law, ResistanceLaw):
            raise InputError(f"laws[{i}]", type(law).__name__, reason="is not a ResistanceLaw")
        last = i == len(laws) - 1
        if np.any(np.isinf(law.length)) and not (open_end and last):
            raise InputError(
                f"laws[{i}].length",
                "inf",
                reason="only the last stretch of a forward run-out may be endless",
            )
    return laws


@dataclass(frozen=True)
class LawProfile(Result):
    """Speeds, distances and times of a run-out over a sequence of laws (SI).

    Attributes
    ----------
    initial_speed
        Speed where the first stretch starts, m/s.
    exit_speed
        Speed where the last stretch ends, m/s (0 if the body stopped).
    distance
        Distance travelled, m.
    time
        Time taken, s.
    stop_index
        Index of the stretch on which the body came to rest, -1 if it did
        not (integer array).
    entry_speeds
        Per stretch, the speed arriving at its start (before its entry
        loss), m/s.
    distances, times
        Per stretch, distance travelled on it (m) and time spent (s).
    friction_distances
        Per stretch, ``∫ μ ds`` over the distance travelled on it, m.
    entry_losses
        Per stretch, specific energy actually lost where it starts, J/kg.
    """

    initial_speed: Array
    exit_speed: Array
    distance: Array
    time: Array
    stop_index: NDArray[np.int64]
    entry_speeds: tuple[Array, ...]
    distances: tuple[Array, ...]
    times: tuple[Array, ...]
    friction_distances: tuple[Array, ...]
    entry_losses: tuple[Array, ...]


class _Flat:
    """A law's parameters flattened to the sample axis (or left 0-d)."""

    def __init__(self, law: ResistanceLaw, shape: tuple[int, ...]):
        n = math.prod(shape)

        def flat_param(x: Any) -> Array:
            a = np.asarray(x, dtype=float)
            if a.ndim == 0:
                return a
            if law.speed_dependent and a.size and np.all(a == a.flat[0]):
                # an array of one repeated value lets every sample share one speed grid
                return np.asarray(a.flat[0])
            return flat(a, shape) if a.shape != (n,) else a

        self.law = law
        self.length = flat_param(law.length)
        self.base = flat_param(law.constant_deceleration)
        self.gain = flat_param(law.friction_gain)
        self.entry = flat_param(law.entry_loss)
        self.mu = None if law._mu is None else flat_param(law._mu)
        self.shared = self.base.ndim == 0 and self.gain.ndim == 0


def _grid_1d(v_top: float, law: ResistanceLaw, nodes: int) -> Array:
    grid = np.linspace(0.0, v_top, nodes)
    extra = getattr(law.friction, "breakpoints", None)
    if extra is not None:
        extra = np.asarray(extra, dtype=float)
        grid = np.union1d(grid, extra[(extra > 0) & (extra < v_top)])
    return grid


def _cumtrapz(f: Array, dv: Array) -> Array:
    """Cumulative trapezoid along the last axis, starting at 0; ``dv`` per interval."""
    out = np.empty_like(f)
    out[..., 0] = 0.0
    step = np.add(f[..., 1:], f[..., :-1])
    np.multiply(step, 0.5, out=step)
    np.multiply(step, dv, out=step)  # 0.5 (f_j + f_j+1) dv_j
    np.cumsum(step, axis=-1, out=out[..., 1:])
    return out


def _tables(
    grid: Array, base: Array, gain: Array, law: ResistanceLaw, index: int
) -> tuple[Array, Array, Array]:
    """Cumulative s(v) = ∫v/a dv, t(v) = ∫1/a dv, m(v) = ∫μ v/a dv on a grid."""
    mu = _evaluate(law.friction, grid, "friction")
    a = (
        np.asarray(base)[..., None] + np.asarray(gain)[..., None] * mu
        if np.ndim(base)
        else base + gain * mu
    )
    if np.any(a <= 0):
        flat_a = np.broadcast_to(a, np.broadcast_shapes(a.shape, grid.shape))
        j = int(np.argmax((flat_a <= 0).ravel()))
        v_bad = np.broadcast_to(grid, flat_a.shape).ravel()[j]
        raise NoSolutionError(
            f"on stretch {index} ({law.label or 'unnamed'}) the deceleration falls to "
            f"{flat_a.ravel()[j]:.4g} m/s² at {v_bad:.4g} m/s: with a speed-dependent friction the "
            "deceleration must stay positive at every speed (a downgrade steeper than the friction, "
            "or no resistance, and the body would never stop)"
        )
    dv = np.diff(grid, axis=-1)
    return _cumtrapz(grid / a, dv), _cumtrapz(1.0 / a, dv), _cumtrapz(mu * grid / a, dv)


def _row_interp(target: Array, xp: Array, fp: Array) -> Array:
    """Row-wise linear interpolation: xp, fp of shape (n, N), xp increasing per row."""
    n, big = xp.shape
    rows = np.arange(n)
    t = np.clip(target, xp[:, 0], xp[:, -1])
    lo = np.zeros(n, dtype=np.intp)
    hi = np.full(n, big - 1, dtype=np.intp)
    # bisection: hi − lo falls from big − 1 to 1 in ceil(log2(big − 1)) halvings at most, and
    # a halving of hi − lo = 1 changes nothing where xp[lo] <= t (mid = lo): then no test of
    # hi − lo is needed; else (a NaN) the loop tests as it goes
    fixed = bool(np.all(xp[:, 0] <= t))
    halvings = max(1, big - 2).bit_length()
    while (halvings > 0) if fixed else np.any(hi - lo > 1):
        halvings -= 1
        mid = (lo + hi) // 2
        go = xp[rows, mid] <= t
        lo = np.where(go, mid, lo)
        hi = np.where(go, hi, mid)
    x0, x1 = xp[rows, lo], xp[rows, hi]
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(x1 > x0, (t - x0) / np.where(x1 > x0, x1 - x0, 1.0), 0.0)
    return fp[rows, lo] + w * (fp[rows, hi] - fp[rows, lo])


def _advance_curve(
    v: Array,
    alive: Array,
    p: _Flat,
    index: int,
    nodes: tuple[int, int],
    cells: int = _ERROR_CHUNK_CELLS,
) -> tuple[Array, Array, Array, Array]:
    """Speed quadrature over one speed-dependent stretch (forward)."""
    n = v.shape[0]
    dist, tim, mud, vout = (np.zeros(n) for _ in range(4))
    idx = np.flatnonzero(alive)
    if idx.size == 0:
        return dist, tim, mud, vout
    length = np.broadcast_to(p.length, (n,))
    if p.shared:
        grid = _grid_1d(float(v[idx].max()), p.law, nodes[0])
        s_tab, t_tab, m_tab = _tables(grid, p.base, p.gain, p.law, index)
        vin = v[idx]
        s_in, t_in, m_in = (np.interp(vin, grid, tab) for tab in (s_tab, t_tab, m_tab))
        stops = s_in <= length[idx]
        # invert s(E), E = v²/2: nearly linear in E, so linear interpolation stays accurate near rest
        e_out = np.interp(np.where(stops, 0.0, s_in - length[idx]), s_tab, 0.5 * grid**2)
        v_o = np.where(stops, 0.0, np.sqrt(2.0 * e_out))
        dist[idx] = np.where(stops, s_in, length[idx])
        tim[idx] = t_in - np.interp(v_o, grid, t_tab)
        mud[idx] = m_in - np.interp(v_o, grid, m_tab)
        vout[idx] = v_o
        return dist, tim, mud, vout
    base = np.broadcast_to(p.base, (n,))
    gain = np.broadcast_to(p.gain, (n,))
    big = nodes[1]
    x = np.linspace(0.0, 1.0, big)
    step = max(1, cells // big)
    for start in range(0, idx.size, step):
        rows = idx[start : start + step]
        vin = v[rows]
        grid = vin[:, None] * x[None, :]
        s_tab, t_tab, m_tab = _tables(grid, base[rows], gain[rows], p.law, index)
        s_in, t_in, m_in = s_tab[:, -1], t_tab[:, -1], m_tab[:, -1]
        stops = s_in <= length[rows]
        e_out = _row_interp(np.where(stops, 0.0, s_in - length[rows]), s_tab, 0.5 * grid**2)
        v_o = np.where(stops, 0.0, np.sqrt(2.0 * e_out))
        dist[rows] = np.where(stops, s_in, length[rows])
        tim[rows] = t_in - _row_interp(v_o, grid, t_tab)
        mud[rows] = m_in - _row_interp(v_o, grid, m_tab)
        vout[rows] = v_o
    return dist, tim, mud, vout


def _in_chunks(quadrature: Callable[..., Any], *args: Any) -> Any:
    """``quadrature(*args)`` in chunks of _CHUNK_CELLS; where that raises, in chunks of
    _ERROR_CHUNK_CELLS, so that the error is the one those chunks meet first."""
    try:
        return quadrature(*args, cells=_CHUNK_CELLS)
    except CrashReconError:
        return quadrature(*args, cells=_ERROR_CHUNK_CELLS)


def _reshape_profile(shape: tuple[int, ...], **kw: Any) -> LawProfile:
    def r(a: Any) -> Any:
        return np.asarray(a).reshape(shape)

    return LawProfile(
        initial_speed=r(kw["initial_speed"]),
        exit_speed=r(kw["exit_speed"]),
        distance=r(kw["distance"]),
        time=r(kw["time"]),
        stop_index=r(kw["stop_index"]),
        entry_speeds=tuple(r(a) for a in kw["entry_speeds"]),
        distances=tuple(r(a) for a in kw["distances"]),
        times=tuple(r(a) for a in kw["times"]),
        friction_distances=tuple(r(a) for a in kw["friction_distances"]),
        entry_losses=tuple(r(a) for a in kw["entry_losses"]),
    )


def forward_runout(
    initial_speed: ArrayLike,
    laws: Sequence[ResistanceLaw] | ResistanceLaw,
    *,
    nodes: tuple[int, int] = (SHARED_NODES, ROW_NODES),
) -> LawProfile:
    """Run a body with ``initial_speed`` through a sequence of laws until it stops.

    Constant-friction stretches use the closed form ``v_out² = v_in² − 2 a L``;
    speed-dependent ones the quadrature ``s(v) = ∫₀^v u/a(u) du`` on a speed
    grid (one shared grid when the law is the same for every sample, else one
    grid per sample), inverted in ``E = v²/2``. Vectorised over samples.

    Parameters
    ----------
    initial_speed
        m/s (>= 0), scalar or array.
    laws
        :class:`ResistanceLaw` s in path order; the last may have
        ``length = inf`` (the body then always stops on it).
    nodes
        Grid nodes (shared grid, per-sample grid) of the quadrature.

    Returns
    -------
    LawProfile

    Raises
    ------
    NoSolutionError
        The body would never stop on an endless last stretch, or a
        speed-dependent deceleration is not positive at some speed.
    """
    laws = _check_laws(laws, open_end=True)
    v0 = _nonnegative(initial_speed, "initial_speed", "m/s")
    shape = shape_of(v0, *(x for law in laws for x in law._params()))
    n = int(np.prod(shape))
    v = np.array(np.broadcast_to(v0, shape).reshape(n), dtype=float)
    stop_index = np.full(n, -1, dtype=np.int64)
    out: dict[str, list[Array]] = {
        k: [] for k in ("entry_speeds", "distances", "times", "friction_distances", "entry_losses")
    }
    for i, law in enumerate(laws):
        p = _Flat(law, shape)
        out["entry_speeds"].append(v.copy())
        loss = _enter(v, p, stop_index, i)
        if law.speed_dependent:
            alive = v > 0
            d, t, md, v_out = _in_chunks(_advance_curve, v, alive, p, i, nodes)
            stop_index[alive & (v_out <= 0)] = i
            v = np.where(alive & (v_out > 0), v_out, 0.0)
        else:
            d, t, md = _advance_constant(v, p, i, stop_index)
        for k, val in zip(
            ("distances", "times", "friction_distances", "entry_losses"),
            (d, t, md, loss),
            strict=True,
        ):
            out[k].append(val)
    return _reshape_profile(
        shape,
        initial_speed=np.broadcast_to(v0, shape),
        exit_speed=v,
        distance=sum(out["distances"]),
        time=sum(out["times"]),
        stop_index=stop_index,
        **out,
    )


def _retreat_curve(
    v_out: Array,
    p: _Flat,
    index: int,
    n: int,
    nodes: tuple[int, int],
    cells: int = _ERROR_CHUNK_CELLS,
) -> tuple[Array, Array, Array]:
    """Speed quadrature backward over a speed-dependent stretch: (v_in, time, ∫μ ds)."""
    length = np.broadcast_to(p.length, (n,))
    v_in, tim, mud = np.zeros(n), np.zeros(n), np.zeros(n)
    if p.shared:
        a_here = float(np.max(p.law.deceleration(v_out)))
        v_top = (
            math.sqrt(float(np.max(v_out)) ** 2 + 2.0 * float(np.max(length)) * max(a_here, 0.0))
            * 1.25
            + 0.1
        )
        for _ in range(64):
            grid = _grid_1d(v_top, p.law, nodes[0])
            s_tab, t_tab, m_tab = _tables(grid, p.base, p.gain, p.law, index)
            need = np.interp(v_out, grid, s_tab) + length
            if need.max() <= s_tab[-1]:
                break
            v_top *= 2.0
        else:  # pragma: no cover - needs a deceleration that vanishes faster than 1/v
            raise ConvergenceError("could not bracket the speed at the start of a stretch")
        v_in = np.sqrt(2.0 * np.interp(need, s_tab, 0.5 * grid**2))
        tim = np.interp(v_in, grid, t_tab) - np.interp(v_out, grid, t_tab)
        mud = np.interp(v_in, grid, m_tab) - np.interp(v_out, grid, m_tab)
        return v_in, tim, mud
    base = np.broadcast_to(p.base, (n,))
    gain = np.broadcast_to(p.gain, (n,))
    big = nodes[1]
    x = np.linspace(0.0, 1.0, big)
    step = max(1, cells // big)
    for start in range(0, n, step):
        rows = np.arange(start, min(n, start + step))
        vo = v_out[rows]
        a_here = base[rows] + gain[rows] * _evaluate(p.law.friction, vo, "friction")
        v_top = np.sqrt(vo**2 + 2.0 * length[rows] * np.maximum(a_here, 0.0)) * 1.25 + 0.1
        todo = np.ones(rows.size, dtype=bool)
        for _ in range(64):
            sub = np.flatnonzero(todo)
            grid = v_top[sub, None] * x[None, :]
            s_tab, t_tab, m_tab = _tables(grid, base[rows[sub]], gain[rows[sub]], p.law, index)
            s_out = _row_interp(vo[sub], grid, s_tab)
            need = s_out + length[rows[sub]]
            ok = need <= s_tab[:, -1]
            good = sub[ok]
            if good.size:
                vi = np.sqrt(2.0 * _row_interp(need[ok], s_tab[ok], 0.5 * grid[ok] ** 2))
                v_in[rows[good]] = vi
                tim[rows[good]] = _row_interp(vi, grid[ok], t_tab[ok]) - _row_interp(
                    vo[good], grid[ok], t_tab[ok]
                )
                mud[rows[good]] = _row_interp(vi, grid[ok], m_tab[ok]) - _row_interp(
                    vo[good], grid[ok], m_tab[ok]
                )
            todo[good] = False
            if not np.any(todo):
                break
            v_top[sub[~ok]] *= 2.0
        else:  # pragma: no cover
            raise ConvergenceError("could not bracket the speed at the start of a stretch")
    return v_in, tim, mud


def backward_runout(
    laws: Sequence[ResistanceLaw] | ResistanceLaw,
    end_speed: ArrayLike = 0.0,
    *,
    nodes: tuple[int, int] = (SHARED_NODES, ROW_NODES),
) -> LawProfile:
    """Speeds from the end of the path back to its start (the paper's direction, §11).

    Each stretch is traversed fully; the body has ``end_speed`` (0: at rest)
    where the last ends. Constant stretches: ``v_in² = v_out² + 2 a L``;
    speed-dependent ones: ``s(v_in) = s(v_out) + L`` with the quadrature of
    :func:`forward_runout`. Entry losses add ``2·loss`` to ``v²``.

    Parameters
    ----------
    laws
        Finite-length :class:`ResistanceLaw` s in path order.
    end_speed
        m/s (>= 0).

    Returns
    -------
    LawProfile

    Raises
    ------
    NoSolutionError
        A body could not come to rest on the last stretch (deceleration
        <= 0) or could not have reached the end speed.
    """
    laws = _check_laws(laws, open_end=False)
    ve = _nonnegative(end_speed, "end_speed", "m/s")
    shape = shape_of(ve, *(x for law in laws for x in law._params()))
    n = int(np.prod(shape))
    v = np.array(np.broadcast_to(ve, shape).reshape(n), dtype=float)
    exit_speed = v.copy()
    keys = ("entry_speeds", "distances", "times", "friction_distances", "entry_losses")
    out: dict[str, list[Array]] = {k: [] for k in keys}
    for i in range(len(laws) - 1, -1, -1):
        p = _Flat(laws[i], shape)
        entry = flat(p.entry, (n,))
        if laws[i].speed_dependent:
            v_in, t, md = _in_chunks(_retreat_curve, v, p, i, n, nodes)
            v = np.empty(n)
            _kernels()._reenter_kernel(v_in, entry, v)
        else:
            t, md = _retreat_constant(v, p, i)
        for k, val in zip(
            keys, (v.copy(), np.broadcast_to(p.length, (n,)), t, md, entry), strict=True
        ):
            out[k].insert(0, val)
    return _reshape_profile(
        shape,
        initial_speed=v,
        exit_speed=exit_speed,
        distance=sum(out["distances"]),
        time=sum(out["times"]),
        stop_index=np.where(exit_speed == 0, len(laws) - 1, -1),
        **out,
    )


# --------------------------------------------------------------------------- ODE integration
@dataclass(frozen=True)
class LawTrajectory(Result):
    """Time history of a scalar run-out integrated by an adaptive Runge–Kutta method (SI).

    Attributes
    ----------
    time, distance, speed
        Samples of the history (s, m, m/s), including every stretch boundary
        and the stop.
    stop_distance, stop_time
        Where and when the body came to rest (m, s); for a finite path that
        it leaves, the path end and the time there.
    exit_speed
        Speed at the end of the path, m/s (0 if it stopped on it).
    stop_index
        Stretch on which it stopped, -1 if it did not.
    distances, times, friction_distances, entry_losses
        Per stretch, as in :class:`LawProfile`.
    """

    time: Array
    distance: Array
    speed: Array
    stop_distance: float
    stop_time: float
    exit_speed: float
    stop_index: int
    distances: tuple[float, ...]
    times: tuple[float, ...]
    friction_distances: tuple[float, ...]
    entry_losses: tuple[float, ...]


def _integrate(
    rhs: Callable[[float, Array], Any],
    t_max: float,
    y0: list[float],
    events: list[Callable[[float, Array], float]],
    method: str,
    rtol: float,
    atol: float,
) -> Any:
    """One stretch to its first terminal event: DOP853 by :mod:`crashrecon.core._ode`
    (the core's one integrator, the algorithm of ``solve_ivp``'s), another ``solve_ivp``
    method by SciPy (imported here: 0.3–1 s). The result has ``t_events``, ``y`` (the
    event's state last), ``sol``, ``status`` and ``message``."""
    if method == "DOP853":
        from crashrecon.core._ode import dop853

        return dop853(rhs, (0.0, t_max), y0, events=events, rtol=rtol, atol=atol)
    from scipy.integrate import solve_ivp

    return solve_ivp(
        rhs, (0.0, t_max), y0, method=method, rtol=rtol, atol=atol, events=events,
        dense_output=True,
    )  # fmt: skip


def integrate_laws(
    initial_speed: float,
    laws: Sequence[ResistanceLaw] | ResistanceLaw,
    *,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    method: str = "DOP853",
    points_per_stretch: int = 200,
) -> LawTrajectory:
    """Integrate ``ds/dt = v, dv/dt = −a(v)`` stretch by stretch until rest.

    The paper's stepwise method (§13) done by an adaptive Runge–Kutta
    integrator (DOP853, :func:`crashrecon.core._ode.dop853`) with terminal events at rest
    (``v = 0``) and at the end of each stretch; entry losses are applied
    between stretches. Scalar only (loop over samples if you must; use
    :func:`forward_runout` for arrays). Also integrates ``∫ μ ds``.

    Parameters
    ----------
    initial_speed
        m/s (>= 0).
    laws
        As for :func:`forward_runout`; laws must be scalar.
    rtol, atol
        Local error tolerances of the integrator.
    method
        ``"DOP853"`` (default: the core's integrator), or another ``scipy.integrate.solve_ivp``
        method, run by SciPy.
    points_per_stretch
        Samples of the history per stretch (>= 2).

    Raises
    ------
    InputError
        Array-valued input.
    NoSolutionError
        As for :func:`forward_runout`.
    ConvergenceError
        The integrator failed or no event was reached.
    """
    laws = _check_laws(laws, open_end=True)
    v0 = _nonnegative(initial_speed, "initial_speed", "m/s")
    if v0.ndim or any(np.ndim(x) for law in laws for x in law._params()):
        raise InputError(
            "initial_speed",
            "an array",
            reason="integrate_laws is scalar; use forward_runout for arrays",
        )
    v = float(v0)
    t_hist: list[Array] = [np.array([0.0])]
    s_hist: list[Array] = [np.array([0.0])]
    v_hist: list[Array] = [np.array([v])]
    t_now = s_now = 0.0
    dists: list[float] = []
    times: list[float] = []
    mud: list[float] = []
    losses: list[float] = []
    stop_index = -1
    for i, law in enumerate(laws):
        length = float(law.length)
        loss = min(float(law.entry_loss), 0.5 * v * v) if v > 0 else 0.0
        v = math.sqrt(max(v * v - 2.0 * loss, 0.0))
        losses.append(loss)
        if loss > 0:
            t_hist.append(np.array([t_now]))
            s_hist.append(np.array([s_now]))
            v_hist.append(np.array([v]))
        if v <= 0 or length == 0:
            if v <= 0 and stop_index < 0 and float(law.entry_loss) > 0:
                stop_index = i
            dists.append(0.0)
            times.append(0.0)
            mud.append(0.0)
            continue
        probe = np.linspace(0.0, v, 257)
        a_probe = law.deceleration(probe)
        a_min = float(np.min(a_probe))
        if law.speed_dependent and a_min <= 0:
            j = int(np.argmin(a_probe))
            raise NoSolutionError(
                f"on stretch {i} ({law.label or 'unnamed'}) the deceleration falls to {a_min:.4g} m/s² "
                f"at {probe[j]:.4g} m/s: with a speed-dependent friction it must stay positive"
            )
        if math.isinf(length) and a_min <= 0:
            raise NoSolutionError(
                f"the run-out would never end: beyond the path the deceleration is {a_min:.4g} m/s² <= 0"
            )
        # a >= a_min > 0 stops the body within v/a_min; a <= 0 (constant) keeps v >= v_in on L
        t_max = (v / a_min if a_min > 0 else length / v) * 1.5 + 1.0

        def rhs(_t: float, y: Array, law: ResistanceLaw = law) -> list[float]:
            vv = max(y[1], 0.0)
            return [
                y[1],
                -float(law.deceleration(vv)),
                float(_evaluate(law.friction, np.asarray(vv), "friction")) * y[1],
            ]

        def at_rest(_t: float, y: Array) -> float:
            return y[1]

        at_rest.terminal = True  # type: ignore[attr-defined]
        at_rest.direction = -1  # type: ignore[attr-defined]
        events = [at_rest]
        if not math.isinf(length):

            def at_end(_t: float, y: Array, length: float = length) -> float:
                return y[0] - length

            at_end.terminal = True  # type: ignore[attr-defined]
            at_end.direction = 1  # type: ignore[attr-defined]
            events.append(at_end)
        sol = _integrate(rhs, t_max, [0.0, v, 0.0], events, method, rtol, atol)
        if sol.status != 1:
            raise ConvergenceError(
                f"the integration reached neither rest nor the end of stretch {i} ({sol.message})"
            )
        hit = [k for k, te in enumerate(sol.t_events) if te.size]
        k_evt = hit[0] if len(hit) == 1 else int(np.argmin([sol.t_events[k][0] for k in hit]))
        t_end = float(sol.t_events[k_evt][0])
        y_end = sol.y[:, -1]  # the terminal event's state (the last point of the run)
        stopped = k_evt == 0
        ts = np.linspace(0.0, t_end, max(2, points_per_stretch))
        ys = sol.sol(ts)
        ys[:, -1] = y_end
        t_hist.append(t_now + ts[1:])
        s_hist.append(s_now + ys[0, 1:])
        v_hist.append(np.maximum(ys[1, 1:], 0.0))
        if stopped:
            v_hist[-1][-1] = 0.0
        d_seg = float(y_end[0]) if stopped else length
        dists.append(d_seg)
        times.append(t_end)
        mud.append(float(y_end[2]))
        t_now += t_end
        s_now += d_seg
        v = 0.0 if stopped else float(y_end[1])
        if stopped:
            stop_index = i
            for _ in laws[i + 1 :]:
                dists.append(0.0)
                times.append(0.0)
                mud.append(0.0)
                losses.append(0.0)
            break
    return LawTrajectory(
        time=np.concatenate(t_hist),
        distance=np.concatenate(s_hist),
        speed=np.concatenate(v_hist),
        stop_distance=s_now,
        stop_time=t_now,
        exit_speed=v,
        stop_index=stop_index,
        distances=tuple(dists),
        times=tuple(times),
        friction_distances=tuple(mud),
        entry_losses=tuple(losses),
    )
