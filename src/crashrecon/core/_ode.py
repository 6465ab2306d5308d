"""Explicit Runge–Kutta 8(5,3) (DOP853) with dense output, terminal events and Brent's root.

The time-domain spring model (:mod:`crashrecon.core.spring_line`) integrates
its line of vehicles with this module, so that a plain solve does not import
``scipy.integrate`` (0.5–1 s: it pulls in ``scipy.special``, ``scipy.optimize``
and ``scipy.sparse``) nor ``scipy.optimize`` for one root.

The method is Dormand and Prince's DOP853 as Hairer, Nørsett and Wanner give it
(coefficients of their ``dop853.f``), with the step-size control, initial step,
7th-order dense output and event handling of ``scipy.integrate.solve_ivp``
(method ``"DOP853"``, ``dense_output=True``, terminal events located by Brent's
method to ``4·eps``). ``tests/test_ode.py`` holds it to ``solve_ivp`` and to
closed-form solutions.

Not done (``dop853``'s Notes list them): ``first_step``, backward time,
``rtol`` per component, non-terminal events, ``t_eval``.

References
----------
E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations
I: Nonstiff Problems*, 2nd ed., Springer 1993: §II.4 (step-size control and
the starting step), §II.5 (Dormand and Prince's 8th-order method), §II.6
(its 7th-order dense output, p. 194) and §II.10 (the code DOP853 and its
error estimator of orders 5 and 3, p. 254).
R. P. Brent, *Algorithms for Minimization without Derivatives*, ch. 4 (1973).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crashrecon.errors import ConvergenceError, InputError, excerpt

__all__ = ["MIN_RTOL", "OdeRun", "brentq", "dop853"]

Array = NDArray[np.float64]

EPS = float(np.finfo(float).eps)
#: Smallest ``rtol`` (solve_ivp's floor, 100·eps): below it the error estimate is round-off.
MIN_RTOL = 100 * EPS
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_N_STAGES = 12  # stages of a step; stages 13–15 only for the dense output
_TOO_SMALL_STEP = "Required step size is less than spacing between numbers."

# --- DOP853 coefficients (Hairer's dop853.f, as in SciPy's dop853_coefficients.py) ----------
_C = (
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
)
_A_ROWS = (
    {},
    {0: 0.05260015195876773},
    {0: 0.0197250569845379, 1: 0.0591751709536137},
    {0: 0.02958758547680685, 2: 0.08876275643042054},
    {0: 0.2413651341592667, 2: -0.8845494793282861, 3: 0.924834003261792},
    {0: 0.037037037037037035, 3: 0.17082860872947386, 4: 0.12546768756682242},
    {0: 0.037109375, 3: 0.17025221101954405, 4: 0.06021653898045596, 5: -0.017578125},
    {
        0: 0.03709200011850479,
        3: 0.17038392571223998,
        4: 0.10726203044637328,
        5: -0.015319437748624402,
        6: 0.008273789163814023,
    },
    {
        0: 0.6241109587160757,
        3: -3.3608926294469414,
        4: -0.868219346841726,
        5: 27.59209969944671,
        6: 20.154067550477894,
        7: -43.48988418106996,
    },
    {
        0: 0.47766253643826434,
        3: -2.4881146199716677,
        4: -0.590290826836843,
        5: 21.230051448181193,
        6: 15.279233632882423,
        7: -33.28821096898486,
        8: -0.020331201708508627,
    },
    {
        0: -0.9371424300859873,
        3: 5.186372428844064,
        4: 1.0914373489967295,
        5: -8.149787010746927,
        6: -18.52006565999696,
        7: 22.739487099350505,
        8: 2.4936055526796523,
        9: -3.0467644718982196,
    },
    {
        0: 2.273310147516538,
        3: -10.53449546673725,
        4: -2.0008720582248625,
        5: -17.9589318631188,
        6: 27.94888452941996,
        7: -2.8589982771350235,
        8: -8.87285693353063,
        9: 12.360567175794303,
        10: 0.6433927460157636,
    },
    {
        0: 0.054293734116568765,
        5: 4.450312892752409,
        6: 1.8915178993145003,
        7: -5.801203960010585,
        8: 0.3111643669578199,
        9: -0.1521609496625161,
        10: 0.20136540080403034,
        11: 0.04471061572777259,
    },
    {
        0: 0.056167502283047954,
        6: 0.25350021021662483,
        7: -0.2462390374708025,
        8: -0.12419142326381637,
        9: 0.15329179827876568,
        10: 0.00820105229563469,
        11: 0.007567897660545699,
        12: -0.008298,
    },
    {
        0: 0.03183464816350214,
        5: 0.028300909672366776,
        6: 0.053541988307438566,
        7: -0.05492374857139099,
        10: -0.00010834732869724932,
        11: 0.0003825710908356584,
        12: -0.00034046500868740456,
        13: 0.1413124436746325,
    },
    {
        0: -0.42889630158379194,
        5: -4.697621415361164,
        6: 7.683421196062599,
        7: 4.06898981839711,
        8: 0.3567271874552811,
        12: -0.0013990241651590145,
        13: 2.9475147891527724,
        14: -9.15095847217987,
    },
)
_B = (
    0.054293734116568765,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    0.3111643669578199,
    -0.1521609496625161,
    0.20136540080403034,
    0.04471061572777259,
)
_E3 = (
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
    0.0,
)
_E5 = (
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
    0.0,
)
_D = (
    (
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ),
    (
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ),
    (
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ),
    (
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ),
)


_A = np.zeros((16, 16))
for _i, _row in enumerate(_A_ROWS):
    for _j, _a in _row.items():
        _A[_i, _j] = _a
_C_ARR = np.array(_C)
_A_STEP, _C_STEP = _A[:_N_STAGES, :_N_STAGES], _C_ARR[:_N_STAGES]
_A_EXTRA, _C_EXTRA = _A[_N_STAGES + 1 :], _C_ARR[_N_STAGES + 1 :]
_B_ARR, _E3_ARR, _E5_ARR, _D_ARR = np.array(_B), np.array(_E3), np.array(_E5), np.array(_D)


def _rms(x: Array) -> float:
    return float(np.linalg.norm(x) / x.size**0.5)


class _Dense:
    """7th-order interpolant of one step ``[t_old, t]``."""

    __slots__ = ("f", "h", "t", "t_old", "y_old")

    def __init__(self, t_old: float, t: float, y_old: Array, f: Array):
        self.t_old, self.t, self.h, self.y_old, self.f = t_old, t, t - t_old, y_old, f

    def __call__(self, t: float | Array) -> Array:
        t = np.asarray(t, dtype=float)
        x = (t - self.t_old) / self.h
        if t.ndim == 0:
            y = np.zeros_like(self.y_old)
        else:
            x = x[:, None]
            y = np.zeros((len(x), len(self.y_old)))
        for i, f in enumerate(reversed(self.f)):
            y += f
            if i % 2 == 0:
                y *= x
            else:
                y *= 1 - x
        y += self.y_old
        return y.T


class _Constant:
    """The dense output of a zero-length span: ``y0`` at every time."""

    __slots__ = ("y_old",)

    def __init__(self, y: Array):
        self.y_old = y

    def __call__(self, t: float | Array) -> Array:
        t = np.asarray(t, dtype=float)
        if t.ndim == 0:
            return self.y_old.copy()
        return np.repeat(self.y_old[:, None], t.size, axis=1)


class DenseSolution:
    """The solution between the first and the last step, from the steps' interpolants."""

    def __init__(self, ts: Array, pieces: list[_Dense | _Constant]):
        self.ts, self.pieces = ts, pieces

    def __call__(self, t: float | Array) -> Array:
        t = np.asarray(t, dtype=float)
        last = len(self.pieces) - 1
        if t.ndim == 0:
            # a time on a step boundary is taken from the earlier step
            k = int(np.searchsorted(self.ts, t, side="left"))
            return self.pieces[min(max(k - 1, 0), last)](t)
        seg = np.clip(np.searchsorted(self.ts, t, side="left") - 1, 0, last)
        out = np.empty((self.pieces[0].y_old.size, t.size))
        # sorted(set()), not np.unique: that imports numpy.ma (13 ms of a CLI solve)
        for s in sorted(set(seg.tolist())):
            mask = seg == s
            out[:, mask] = self.pieces[s](t[mask])
        return out


@dataclass(frozen=True)
class OdeRun:
    """What :func:`dop853` returns (the fields of ``solve_ivp``'s result that are used).

    Attributes
    ----------
    t, y
        Step times, shape (T,), and states, shape (n, T); the last point is the
        terminal event's, if one fired.
    t_events
        Times of each event, one array per event function.
    sol
        Dense output over ``[t[0], t[-1]]``: ``sol(t)``, shape (n,) or (n, k).
    status
        0: ``t_bound`` reached; 1: a terminal event; -1: the step size collapsed.
    message
        Why it stopped.
    """

    t: Array
    y: Array
    t_events: list[Array]
    sol: DenseSolution
    status: int
    message: str


def _initial_step(fun, t0, y0, f0, t_bound, max_step, rtol, atol) -> float:
    """Hairer–Nørsett–Wanner's starting step (§II.4), for an error estimator of order 7."""
    length = t_bound - t0  # > 0: dop853 takes a zero-length span apart
    scale = atol + np.abs(y0) * rtol
    with np.errstate(over="ignore"):  # an overflow to inf is refused just below
        d0, d1 = _rms(y0 / scale), _rms(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    if not h0 > 0:
        # |f0|/scale overflowed to inf (solve_ivp divides by zero here and ends with status -1)
        raise ConvergenceError(
            f"dop853: no initial step: fun(t0, y0) = {excerpt(f0.tolist())} "
            "is too large against atol + rtol·|y0|"
        )
    h0 = min(h0, length)
    f1 = fun(t0 + h0, y0 + h0 * f0)
    d2 = _rms((f1 - f0) / scale) / h0
    flat = d1 <= 1e-15 and d2 <= 1e-15
    h1 = max(1e-6, h0 * 1e-3) if flat else (0.01 / max(d1, d2)) ** (1 / 8)
    return min(100 * h0, h1, length, max_step)


def dop853(
    fun: Callable[[float, Array], Any],
    t_span: tuple[float, float],
    y0: Any,
    *,
    events: Sequence[Callable[[float, Array], float]] = (),
    rtol: float = 1e-3,
    atol: Any = 1e-6,
    max_step: float = math.inf,
    max_steps: int = 1_000_000,
) -> OdeRun:
    """Integrate ``y' = fun(t, y)`` forward from ``t_span[0]`` until ``t_span[1]`` or an event.

    Every event is terminal: the run stops at the earliest root of any event
    function ``g(t, y)`` whose sign change in a step matches the function's
    ``direction`` attribute (+1 rising, −1 falling, 0 either). The root is
    located on the dense output by Brent's method (``xtol = rtol = 4·eps``).
    As in ``solve_ivp``, an event function that is zero at ``t0`` fires there
    (the sign test is ``g_old <= 0 <= g_new`` for a rise), and a zero-length
    span (``t_bound == t0``) gives ``t = [t0, t0]``, status 0 (or 1 for such an
    event) and a ``sol`` that is the constant ``y0``.

    Parameters
    ----------
    fun
        Right-hand side, returning shape (n,).
    t_span
        ``(t0, t_bound)``, finite, ``t_bound >= t0``.
    y0
        Initial state, finite, shape (n,) with n >= 1; ``fun(t0, y0)`` must be
        finite too.
    events
        Event functions, each with an optional ``direction`` attribute.
    rtol, atol
        Local error tolerances: ``rtol`` a scalar >= 100·eps (2.22e-14),
        ``atol`` >= 0, scalar or shape (n,); the error is kept below
        ``atol + rtol·|y|`` in the RMS norm.
    max_step
        Largest step, > 0.
    max_steps
        Largest number of accepted steps (a ``max_step`` far below the span
        ends with an error instead of running for hours).

    Returns
    -------
    OdeRun
        ``status`` −1 (with ``solve_ivp``'s message) when the step size falls
        below ten times the spacing of floating-point numbers at ``t``, which
        is also how a right-hand side that turns NaN or inf during the run ends.

    Raises
    ------
    InputError
        A non-finite or empty ``y0``, a non-finite ``fun(t0, y0)``,
        ``t_bound < t0``, ``atol`` 0 where ``y0`` is 0, or ``rtol``, ``atol``,
        ``max_step``, ``max_steps`` out of range.
    ConvergenceError
        More than ``max_steps`` steps; no initial step (``fun(t0, y0)`` so
        large that its scaled norm overflows); an event root Brent's method
        cannot locate (a non-finite event function).

    Notes
    -----
    What ``solve_ivp`` has and this does not: ``first_step`` (the initial step
    is always Hairer's estimate), backward integration (``t_bound < t0``),
    ``rtol`` per component, non-terminal events, ``t_eval``, ``vectorized``,
    complex ``y``, and the ``nfev``/``njev`` counts. ``rtol`` below 100·eps is
    refused where ``solve_ivp`` raises it to 100·eps with a warning.
    """
    t0, t_bound = float(t_span[0]), float(t_span[1])
    if not (math.isfinite(t0) and math.isfinite(t_bound)) or t_bound < t0:
        raise InputError(
            "t_span",
            f"({t0!r}, {t_bound!r})",
            reason="need finite t0 <= t_bound (forward time only)",
        )
    y = np.asarray(y0, dtype=float)
    if y.ndim != 1 or y.size == 0:
        raise InputError("y0", f"shape {y.shape}", reason="need shape (n,) with n >= 1")
    if not np.all(np.isfinite(y)):
        raise InputError("y0", excerpt(y.tolist()), reason="need finite values")
    if np.ndim(rtol) != 0:
        raise InputError("rtol", excerpt(np.asarray(rtol).tolist()), reason="need a scalar")
    rtol = float(rtol)
    if not MIN_RTOL <= rtol < math.inf:
        raise InputError("rtol", repr(rtol), f"[{MIN_RTOL!r} (100·eps), inf)")
    atol = np.asarray(atol, dtype=float)
    if atol.shape not in ((), y.shape) or not np.all((atol >= 0) & np.isfinite(atol)):
        raise InputError("atol", excerpt(atol.tolist()), f"finite >= 0, scalar or shape {y.shape}")
    if np.any(atol + rtol * np.abs(y) == 0):
        # no error scale: the initial step is 0/0 (solve_ivp loops for ever on it)
        raise InputError(
            "atol", excerpt(atol.tolist()), reason="need atol > 0 where y0 is 0 (no error scale)"
        )
    max_step = float(max_step)
    if not max_step > 0:
        raise InputError("max_step", repr(max_step), "(0, inf]")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise InputError("max_steps", repr(max_steps), "integers >= 1")

    def f_of(t: float, yy: Array) -> Array:
        return np.asarray(fun(t, yy), dtype=float)

    n = y.size
    t = t0
    f = f_of(t, y)
    if f.shape != y.shape or not np.all(np.isfinite(f)):
        raise InputError(
            "fun(t0, y0)", excerpt(f.tolist()), reason=f"need finite values of shape {y.shape}"
        )
    if t0 < t_bound:
        h_abs = _initial_step(f_of, t, y, f, t_bound, max_step, rtol, atol)
    k = np.empty((16, n))
    directions = np.array([float(getattr(e, "direction", 0.0)) for e in events])
    g = [float(e(t, y)) for e in events]
    t_events: list[list[float]] = [[] for _ in events]
    ts, ys, pieces = [t], [y], []
    status = None
    message = ""
    while status is None:
        if t == t_bound:
            # only for t_bound == t0 (a step reaching t_bound ends the loop below):
            # solve_ivp's one step of length 0, the constant y0 as its dense output
            status = 0
            t_old = t
            piece: _Dense | _Constant = _Constant(y)
        else:
            if len(pieces) >= max_steps:
                raise ConvergenceError(
                    f"dop853: {max_steps} steps reached at t = {t!r} of "
                    f"[{t0!r}, {t_bound!r}] (max_step = {max_step!r}); "
                    "raise max_steps or max_step",
                    field="max_steps",
                )
            # --- one accepted step (Hairer's step-size control, as solve_ivp's)
            min_step = 10 * abs(math.nextafter(t, math.inf) - t)
            h_abs = min(max(h_abs, min_step), max_step)
            rejected = False
            while True:
                if not h_abs >= min_step:  # also a NaN step (from a NaN error estimate)
                    status, message = -1, _TOO_SMALL_STEP
                    break
                t_new = min(t + h_abs, t_bound)
                h = t_new - t
                h_abs = abs(h)
                k[0] = f
                for s in range(1, _N_STAGES):
                    k[s] = f_of(t + _C_STEP[s] * h, y + np.dot(k[:s].T, _A_STEP[s, :s]) * h)
                y_new = y + h * np.dot(k[:_N_STAGES].T, _B_ARR)
                f_new = f_of(t + h, y_new)
                k[_N_STAGES] = f_new
                scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
                kk = k[: _N_STAGES + 1].T
                err5 = np.linalg.norm(np.dot(kk, _E5_ARR) / scale) ** 2
                err3 = np.linalg.norm(np.dot(kk, _E3_ARR) / scale) ** 2
                if err5 == 0 and err3 == 0:
                    error = 0.0
                else:
                    error = abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)
                if error < 1:
                    factor = (
                        _MAX_FACTOR
                        if error == 0
                        else min(_MAX_FACTOR, _SAFETY * error ** (-1 / 8))
                    )
                    h_abs *= min(1.0, factor) if rejected else factor
                    break
                h_abs *= max(_MIN_FACTOR, _SAFETY * error ** (-1 / 8))
                rejected = True
            if status == -1:
                break
            t_old, y_old, f_old = t, y, f
            t, y, f = t_new, y_new, f_new
            if t - t_bound >= 0:
                status = 0
            # --- dense output of the step: three more stages
            for s, (a, c) in enumerate(zip(_A_EXTRA, _C_EXTRA, strict=True), start=_N_STAGES + 1):
                k[s] = f_of(t_old + c * h, y_old + np.dot(k[:s].T, a[:s]) * h)
            dy = y - y_old
            fd = np.empty((7, n))
            fd[0] = dy
            fd[1] = h * f_old - dy
            fd[2] = 2 * dy - h * (f + f_old)
            fd[3:] = h * np.dot(_D_ARR, k)
            piece = _Dense(t_old, t, y_old, fd)
        pieces.append(piece)
        # --- events: sign changes in the step's direction, the earliest root ends the run
        if events:
            g_new = [float(e(t, y)) for e in events]
            fired = []
            for i, (a, b) in enumerate(zip(g, g_new, strict=True)):
                up, down = a <= 0 <= b, a >= 0 >= b
                d = directions[i]
                if (up and d > 0) or (down and d < 0) or ((up or down) and d == 0):
                    fired.append(i)
            if fired:
                roots = [
                    brentq(
                        lambda tt, e=events[i], p=piece: e(tt, p(tt)),
                        t_old,
                        t,
                        xtol=4 * EPS,
                        rtol=4 * EPS,
                    )
                    for i in fired
                ]
                first = int(np.argsort(roots)[0])
                t_events[fired[first]].append(roots[first])
                status = 1
                t = roots[first]
                y = piece(t)
            g = g_new
        if not (len(ts) > 1 and ts[-1] == t):
            ts.append(t)
            ys.append(y)
        else:  # pragma: no cover - an event exactly at the previous step's end
            pieces.pop()
    if status == 0:
        message = "The solver successfully reached the end of the integration interval."
    elif status == 1:
        message = "A termination event occurred."
    t_arr = np.array(ts)
    return OdeRun(
        t=t_arr,
        y=np.vstack(ys).T,
        t_events=[np.asarray(te) for te in t_events],
        sol=DenseSolution(t_arr, pieces),
        status=status,
        message=message,
    )


def brentq(
    f: Callable[[float], float],
    a: float,
    b: float,
    xtol: float = 2e-12,
    rtol: float = 4 * EPS,
    maxiter: int = 100,
) -> float:
    """A root of ``f`` in ``[a, b]`` (``f(a)``, ``f(b)`` of opposite signs) by Brent's method.

    Inverse quadratic interpolation, secant or bisection, as R. P. Brent's
    ``zero`` (1973) and SciPy's ``brentq``: the result is within
    ``xtol + rtol·|x|`` of a sign change of ``f``. Signs are compared by the
    sign bit, not by the product ``f(a)·f(b)``, which underflows to 0 for tiny
    values (``1e-170·1e-170``) and would pass a bracket without a sign change.

    Raises
    ------
    ConvergenceError
        ``f(a)`` and ``f(b)`` of the same sign, a value of ``f`` that is not
        finite, or no convergence in ``maxiter``.
    """
    xpre, xcur = float(a), float(b)
    fpre, fcur = _finite_value(f, xpre), _finite_value(f, xcur)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ConvergenceError(
            f"brentq: f({xpre!r}) = {fpre!r} and f({xcur!r}) = {fcur!r} have the same sign"
        )
    xblk = fblk = spre = scur = 0.0
    for _ in range(maxiter):
        if fpre != 0 and fcur != 0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # secant
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # inverse quadratic interpolation
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry  # the interpolation step is good
            else:
                spre = scur = sbis  # bisection
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = _finite_value(f, xcur)
    raise ConvergenceError(f"brentq: no convergence in {maxiter} iterations on [{a!r}, {b!r}]")


def _finite_value(f: Callable[[float], float], x: float) -> float:
    """``f(x)`` as a float; a NaN or inf would steer the iteration anywhere."""
    value = float(f(x))
    if not math.isfinite(value):
        raise ConvergenceError(f"brentq: f({x!r}) = {value!r} is not finite")
    return value
