"""Force–deflection laws of the crush springs (paper §5–7).

:class:`IdealisedLaw` (the paper's spring diagram: linear loading, force
dropping at maximum compression, unloading to the permanent set),
:class:`LinearLaw` (continuous, the unloading slope giving a restitution
``k``), :class:`TabulatedLaw` (a measured piecewise-linear loading curve with
an unloading rule) and :class:`RigidLaw` (a rigid barrier face), with
:func:`series_stiffness`. Crush (deflection) is positive when compressed; SI
units (m, N, N/m, J). The models that use them are
:mod:`crashrecon.core.springs` (closed forms) and
:mod:`crashrecon.core.spring_line` (time-domain integrator).
"""

from __future__ import annotations

import abc
import math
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
from crashrecon.core._result import Result
from crashrecon.errors import InputError, NoSolutionError

__all__ = [
    "RIGID",
    "CrushLaw",
    "IdealisedLaw",
    "LinearLaw",
    "RigidLaw",
    "SpringDiagram",
    "TabulatedLaw",
    "Unloading",
    "series_stiffness",
]

Array = NDArray[np.float64]


_SLACK = 1e-9
#: Types of a number :class:`LinearLaw` checks with float comparisons.
_FLOATS = (float, np.float64)


def _stored(arr: Array) -> Any:
    """Keep scalars as plain floats (readable repr), arrays as arrays."""
    return float(arr) if arr.ndim == 0 else arr


# ---------------------------------------------------------------------------
# Force–deflection laws
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Unloading(Result):
    """The unloading line a law gives after a maximum crush; every field in SI.

    Attributes
    ----------
    max_crush
        Maximum crush reached on the loading curve, m.
    peak_force
        Loading force at the maximum crush, N.
    unloading_force
        Force at the start of the unloading line (after any drop), N; equal
        to ``peak_force`` for a continuous law, 0 for a fully plastic one.
    unloading_stiffness
        Slope ``c′`` of the unloading line, N/m (``inf`` when nothing is
        returned: fully plastic).
    rebound
        Elastic recovery ``δ = max_crush − permanent_set``, m.
    permanent_set
        Crush remaining at zero force ``Δ``, m.
    energy_stored
        Area under the loading curve up to ``max_crush``, J.
    energy_returned
        Area under the unloading line ``unloading_force·rebound/2``, J.
    energy_absorbed
        ``energy_stored − energy_returned``, J: dissipated in the crush.
    """

    max_crush: Array
    peak_force: Array
    unloading_force: Array
    unloading_stiffness: Array
    rebound: Array
    permanent_set: Array
    energy_stored: Array
    energy_returned: Array
    energy_absorbed: Array


@dataclass(frozen=True)
class SpringDiagram(Result):
    """Force against crush of one law, loading and unloading (paper Figs. 2, 5, 9).

    Attributes
    ----------
    loading_crush, loading_force
        The loading curve from 0 to the maximum crush, m and N.
    unloading_crush, unloading_force
        The unloading branch from the maximum crush down to the permanent
        set: the vertical drop (if any) then the unloading line, m and N.
    unloading
        The :class:`Unloading` state at the maximum crush.
    """

    loading_crush: Array
    loading_force: Array
    unloading_crush: Array
    unloading_force: Array
    unloading: Unloading


@dataclass(frozen=True)
class CrushLaw(Result, abc.ABC):
    """Base class of the force–deflection laws of a vehicle's crush zone.

    A law maps crush (m, positive in compression) to contact force (N) on
    loading, and gives, for any maximum crush, the unloading line (see
    :meth:`unloading`). Reloading after a partial unloading retraces the
    unloading line up to the maximum crush and then continues on the loading
    curve (elastic–plastic memory of the maximum crush only).
    """

    #: True for laws with a straight loading line (closed forms apply).
    is_linear = False

    @abc.abstractmethod
    def loading_force(self, crush: ArrayLike) -> Array:
        """Force on the loading curve at ``crush`` (m), N."""

    @abc.abstractmethod
    def loading_energy(self, crush: ArrayLike) -> Array:
        """Area under the loading curve from 0 to ``crush`` (m), J."""

    @abc.abstractmethod
    def unloading(self, max_crush: ArrayLike) -> Unloading:
        """The unloading line after a maximum crush ``max_crush`` (m)."""

    def spring_diagram(self, max_crush: float, samples: int = 101) -> SpringDiagram:
        """Loading and unloading branches up to ``max_crush`` (m), for plots.

        Parameters
        ----------
        max_crush
            Maximum crush, m (> 0, scalar).
        samples
            Points on the loading curve (>= 2).
        """
        xm = float(check_positive(max_crush, "max_crush", "m"))
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
            raise InputError("samples", samples, "integers >= 2")
        un = self.unloading(xm)
        xs = np.linspace(0.0, xm, samples)
        if isinstance(self, TabulatedLaw):
            inner = self.deflection[(self.deflection > 0) & (self.deflection < xm)]
            xs = np.union1d(xs, inner)
        ps = np.asarray(self.loading_force(xs), dtype=float)
        ps = np.broadcast_to(ps, xs.shape).copy()
        unl_x = np.array([xm, xm, float(un.permanent_set)])
        unl_p = np.array([float(un.peak_force), float(un.unloading_force), 0.0])
        return SpringDiagram(xs, ps, unl_x, unl_p, un)

    # -- internal, scalar, used by the integrator -----------------------------
    def _loading_points(self) -> tuple[list[float], list[float], float | None]:
        """(crush points, force points, stiffness beyond the last point or None)."""
        raise TypeError(f"{type(self).__name__} does not define its loading points")

    def _linear_parameters(self) -> tuple[Array, Array, Array, Array]:
        """(compliance 1/c, unloading compliance 1/c′, restitution k, force ratio F/P)."""
        raise TypeError(f"{type(self).__name__} is not a linear law")

    def _scalar_parameters(self) -> tuple[float, float, float, float] | None:
        """:meth:`_linear_parameters` as floats, or None if any parameter is an array."""
        return None


@dataclass(frozen=True)
class RigidLaw(CrushLaw):
    """A rigid face: no crush at any force (a rigid barrier, paper §6).

    Use :data:`RIGID`. In series with a deformable law it leaves the other
    law alone; two rigid faces cannot be combined.
    """

    is_linear = True

    def loading_force(self, crush: ArrayLike) -> Array:
        """A rigid face has no loading curve; only zero crush is admissible."""
        x = check_nonnegative(crush, "crush", "m")
        if np.any(x > 0):
            raise InputError(
                "crush", f"{float(np.max(x)):g} m", "0 m (a rigid face does not crush)"
            )
        return np.zeros_like(x)

    def loading_energy(self, crush: ArrayLike) -> Array:
        """Always 0 J."""
        return self.loading_force(crush)

    def unloading(self, max_crush: ArrayLike) -> Unloading:
        """Nothing to unload (all fields 0, unloading stiffness ``inf``)."""
        z = self.loading_force(max_crush)
        return Unloading(z, z, z, np.full_like(z, np.inf), z, z, z, z, z)

    def _loading_points(self) -> tuple[list[float], list[float], float | None]:
        return [0.0], [0.0], math.inf

    def _linear_parameters(self) -> tuple[Array, Array, Array, Array]:
        z = np.zeros(())
        return z, z, z, z

    def _scalar_parameters(self) -> tuple[float, float, float, float] | None:
        return 0.0, 0.0, 0.0, 0.0


#: The rigid barrier face.
RIGID = RigidLaw()


def _linear_unloading(
    c: Array, max_crush: ArrayLike, unloading_compliance: Array, force_ratio: Array
) -> Unloading:
    xm = check_nonnegative(max_crush, "max_crush", "m")
    peak = c * xm
    stored = 0.5 * c * xm**2
    fu = force_ratio * peak
    rebound = unloading_compliance * fu
    returned = 0.5 * fu * rebound
    with np.errstate(divide="ignore", over="ignore"):
        cu = np.where(
            unloading_compliance > 0,
            1.0 / np.where(unloading_compliance > 0, unloading_compliance, 1.0),
            np.inf,
        )
    return Unloading(
        max_crush=xm * np.ones_like(peak),
        peak_force=peak,
        unloading_force=fu,
        unloading_stiffness=cu * np.ones_like(peak),
        rebound=rebound,
        permanent_set=np.maximum(xm - rebound, 0.0),
        energy_stored=stored,
        energy_returned=returned,
        energy_absorbed=stored - returned,
    )


@dataclass(frozen=True)
class _StraightLoading(CrushLaw):
    """A crush law with the straight loading line ``P = c x`` and a linear unloading
    line given by :meth:`_linear_parameters` (the idealised and the linear laws)."""

    def loading_force(self, crush: ArrayLike) -> Array:
        """``P = c x``, N."""
        return np.asarray(self.loading_stiffness) * check_nonnegative(crush, "crush", "m")

    def loading_energy(self, crush: ArrayLike) -> Array:
        """``c x²/2``, J."""
        return (
            0.5 * np.asarray(self.loading_stiffness) * check_nonnegative(crush, "crush", "m") ** 2
        )

    def unloading(self, max_crush: ArrayLike) -> Unloading:
        """The unloading line after ``max_crush`` (m): force drop by the ratio F/P, then
        the slope ``c′`` down to the permanent set."""
        lam, lamu, _, ratio = self._linear_parameters()
        return _linear_unloading(1.0 / lam, max_crush, lamu, ratio)

    def _loading_points(self) -> tuple[list[float], list[float], float | None]:
        return [0.0], [0.0], float(self.loading_stiffness)


@dataclass(frozen=True)
class IdealisedLaw(_StraightLoading):
    """The paper's idealised spring diagram (§6–7, Fig. 5): force drops at maximum crush.

    Loading ``P = c x``. At the maximum crush ``x_m`` the force drops
    abruptly to the unloading line ``P = c′ (x − Δ)``, which returns the
    fraction ``k²`` of the stored energy ``c x_m²/2``:

    ``δ = x_m − Δ = k x_m √(c/c′)``, ``Δ = x_m (1 − k √(c/c′))``,
    force after the drop ``F = c′ δ = k √(c′/c) · c x_m``.

    Which parameter determines what: ``c`` alone fixes the compression phase
    (``ω² = c/μ``, maximum crush, peak force); ``k`` alone fixes the energy
    returned (``k²`` of the stored energy) and hence the separation speed;
    ``c′`` only shapes the restitution phase — its duration ``π/(2Ω)``,
    ``Ω² = c′/μ``, the split of ``x_m`` into rebound ``δ`` and permanent set
    ``Δ``, and the force after the drop. The paper's §7 gives ``c``, ``k``
    and ``c′`` (140 000 kp/m, 0.2, 100 000 kp/m per car) and derives
    ``δ = √(2·k²E/c′)``: exactly this law. ``c′`` alone (as in §6, where
    ``Δ`` stays open) does not fix the diagram: either add a measured
    permanent set (:meth:`from_permanent_set_ratio`) or require the force
    to be continuous, which gives ``k = √(c/c′)`` — that is
    :class:`LinearLaw` (:meth:`LinearLaw.from_unloading_stiffness`).

    Parameters
    ----------
    loading_stiffness
        ``c``, N/m (> 0).
    unloading_stiffness
        ``c′``, N/m, within ``[k² c, c/k²]``: below, the permanent set would
        be negative; above, the force would rise when unloading starts
        (``c′ = c/k²`` is the continuous :class:`LinearLaw`).
    restitution
        ``k`` in [0, 1] of this crush zone alone (against a rigid wall).

    Raises
    ------
    InputError
        A parameter outside its range.
    """

    loading_stiffness: ArrayLike
    unloading_stiffness: ArrayLike
    restitution: ArrayLike
    is_linear = True

    def __post_init__(self) -> None:
        c = check_positive(self.loading_stiffness, "loading_stiffness", "N/m")
        cu = check_positive(self.unloading_stiffness, "unloading_stiffness", "N/m")
        k = check_in_range(self.restitution, "restitution", 0.0, 1.0)
        shape = np.broadcast(c, cu, k).shape
        low = np.broadcast_to(k**2 * c, shape)
        cub = np.broadcast_to(cu, shape)
        bad = cub < low * (1 - _SLACK)
        if np.any(bad):
            i = int(np.argmax(np.ravel(bad)))
            raise InputError(
                "unloading_stiffness",
                f"{float(np.ravel(cub)[i]):g} N/m",
                f">= restitution²·loading_stiffness = {float(np.ravel(low)[i]):g} N/m "
                "(else the permanent set would be negative)",
                mask=bad,
            )
        high_bad = np.broadcast_to(k**2 * cu > c * (1 + _SLACK), shape)
        if np.any(high_bad):
            i = int(np.argmax(np.ravel(high_bad)))
            raise InputError(
                "unloading_stiffness",
                f"{float(np.ravel(cub)[i]):g} N/m",
                "<= loading_stiffness/restitution² (else the force would rise when "
                "unloading starts; use LinearLaw for the continuous law)",
                mask=high_bad,
            )
        object.__setattr__(self, "loading_stiffness", _stored(c))
        object.__setattr__(self, "unloading_stiffness", _stored(cu))
        object.__setattr__(self, "restitution", _stored(k))

    @classmethod
    def from_permanent_set_ratio(
        cls,
        loading_stiffness: ArrayLike,
        unloading_stiffness: ArrayLike,
        permanent_set_ratio: ArrayLike,
    ) -> IdealisedLaw:
        """The law whose permanent set is ``permanent_set_ratio · x_m`` (e.g. measured).

        ``k = (1 − Δ/x_m) √(c′/c)``.

        Parameters
        ----------
        loading_stiffness, unloading_stiffness
            ``c`` and ``c′``, N/m.
        permanent_set_ratio
            ``Δ/x_m`` in [0, 1].
        """
        c = check_positive(loading_stiffness, "loading_stiffness", "N/m")
        cu = check_positive(unloading_stiffness, "unloading_stiffness", "N/m")
        r = check_in_range(permanent_set_ratio, "permanent_set_ratio", 0.0, 1.0)
        k = (1.0 - r) * np.sqrt(cu / c)
        bad = k > 1 + _SLACK
        if np.any(bad):
            raise InputError(
                "permanent_set_ratio",
                f"{float(np.min(r)):g}",
                reason="with this unloading stiffness the rebound would return more energy "
                "than was stored (restitution > 1); use a larger permanent set",
                mask=bad,
            )
        return cls(c, cu, np.minimum(k, 1.0))

    @property
    def permanent_set_ratio(self) -> Array:
        """``Δ/x_m = 1 − k √(c/c′)`` (dimensionless)."""
        return 1.0 - self.restitution * np.sqrt(
            np.asarray(self.loading_stiffness) / np.asarray(self.unloading_stiffness)
        )

    def _linear_parameters(self) -> tuple[Array, Array, Array, Array]:
        c = np.asarray(self.loading_stiffness, dtype=float)
        cu = np.asarray(self.unloading_stiffness, dtype=float)
        k = np.asarray(self.restitution, dtype=float)
        return 1.0 / c, 1.0 / cu, k, k * np.sqrt(cu / c)

    def _scalar_parameters(self) -> tuple[float, float, float, float] | None:
        c, cu, k = self.loading_stiffness, self.unloading_stiffness, self.restitution
        if not (isinstance(c, float) and isinstance(cu, float) and isinstance(k, float)):
            return None
        return 1.0 / c, 1.0 / cu, k, k * math.sqrt(cu / c)


@dataclass(frozen=True)
class LinearLaw(_StraightLoading):
    """Linear loading and a continuous linear unloading giving restitution ``k``.

    Loading ``P = c x``; unloading from ``(x_m, c x_m)`` with slope
    ``c′ = c/k²`` to the permanent set ``Δ = x_m (1 − k²)``. The returned
    energy is ``k²`` of the stored one, so against a rigid wall the
    coefficient of restitution is ``k`` at every speed (Rose et al. 2006).
    ``k = 0`` is fully plastic (vertical unloading, ``Δ = x_m``).

    Parameters
    ----------
    loading_stiffness
        ``c``, N/m (> 0).
    restitution
        ``k`` in [0, 1].
    """

    loading_stiffness: ArrayLike
    restitution: ArrayLike
    is_linear = True

    def __post_init__(self) -> None:
        c, k = self.loading_stiffness, self.restitution
        if type(c) in _FLOATS and type(k) in _FLOATS and 0.0 < c < math.inf and 0.0 <= k <= 1.0:
            # One law of numbers in range (a single solve): float comparisons, not the
            # numpy checks (some 3 µs); stored as _stored stores them.
            if type(c) is not float:
                object.__setattr__(self, "loading_stiffness", float(c))
            if type(k) is not float:
                object.__setattr__(self, "restitution", float(k))
            return
        c = check_positive(c, "loading_stiffness", "N/m")
        k = check_in_range(k, "restitution", 0.0, 1.0)
        object.__setattr__(self, "loading_stiffness", _stored(c))
        object.__setattr__(self, "restitution", _stored(k))

    @classmethod
    def from_unloading_stiffness(
        cls, loading_stiffness: ArrayLike, unloading_stiffness: ArrayLike
    ) -> LinearLaw:
        """The continuous law with unloading slope ``c′ >= c``: ``k = √(c/c′)``."""
        c = check_positive(loading_stiffness, "loading_stiffness", "N/m")
        cu = check_positive_or_inf(unloading_stiffness, "unloading_stiffness", "N/m")
        bad = cu < c * (1 - _SLACK)
        if np.any(bad):
            raise InputError(
                "unloading_stiffness",
                f"{float(np.min(cu)):g} N/m",
                ">= loading_stiffness for a continuous law (a flatter line would return "
                "more energy than stored; IdealisedLaw drops the force instead)",
                mask=bad,
            )
        return cls(c, np.minimum(np.sqrt(c / cu), 1.0))

    @property
    def unloading_stiffness(self) -> Array:
        """``c′ = c/k²``, N/m (``inf`` for ``k = 0``)."""
        c = np.asarray(self.loading_stiffness, dtype=float)
        k = np.asarray(self.restitution, dtype=float)
        with np.errstate(divide="ignore", over="ignore"):
            return np.where(k > 0, c / np.where(k > 0, k, 1.0) ** 2, np.inf)

    def _linear_parameters(self) -> tuple[Array, Array, Array, Array]:
        c = np.asarray(self.loading_stiffness, dtype=float)
        k = np.asarray(self.restitution, dtype=float)
        return 1.0 / c, k**2 / c, k, np.ones_like(k * c)

    def _scalar_parameters(self) -> tuple[float, float, float, float] | None:
        c, k = self.loading_stiffness, self.restitution
        if not (isinstance(c, float) and isinstance(k, float)):
            return None
        return 1.0 / c, k**2 / c, k, 1.0


@dataclass(frozen=True)
class TabulatedLaw(CrushLaw):
    """A measured loading curve (piecewise linear) with an unloading rule.

    Loading: straight lines between the points ``(deflection[i], force[i])``;
    the table starts at ``(0, 0)`` and both columns strictly increase (a
    smoothed curve, as the paper's §5 argues: force fluctuations of parts
    collapsing one after another do not reach the centre of gravity; a
    plateau can be given a small slope). Crush beyond the last point is an
    error (:class:`~crashrecon.errors.NoSolutionError`), not an
    extrapolation.

    Unloading from the maximum crush ``x_m`` (force ``P_m``, stored energy
    ``W``), by the parameters given:

    * ``unloading_stiffness`` only: continuous, slope ``c′`` from
      ``(x_m, P_m)``: ``Δ = x_m − P_m/c′`` (returned ``P_m²/(2c′)``);
    * ``restitution`` only: continuous, the slope that returns ``k² W``:
      ``Δ = x_m − 2k²W/P_m``;
    * both: the paper's drop — the line of slope ``c′`` that returns
      ``k² W``: ``δ = √(2k²W/c′)``, force after the drop ``c′δ``.

    A rule that would return more energy than stored, need a negative
    permanent set or a force rise raises
    :class:`~crashrecon.errors.NoSolutionError` at that crush.

    Parameters
    ----------
    deflection
        Crush points, m, strictly increasing from 0.
    force
        Forces at those points, N, strictly increasing from 0.
    unloading_stiffness
        ``c′``, N/m, or None.
    restitution
        ``k`` in [0, 1] of the returned energy (``k²`` of the stored), or None.
    """

    deflection: ArrayLike
    force: ArrayLike
    unloading_stiffness: float | None = None
    restitution: float | None = None

    def __post_init__(self) -> None:
        x = check_finite(self.deflection, "deflection")
        p = check_finite(self.force, "force")
        if x.ndim != 1 or p.ndim != 1 or x.size != p.size or x.size < 2:
            raise InputError(
                "deflection, force",
                f"shapes {x.shape}, {p.shape}",
                reason="need two 1-D columns of equal length >= 2",
            )
        if x[0] != 0.0 or p[0] != 0.0:
            raise InputError(
                "deflection[0], force[0]",
                f"({x[0]:g} m, {p[0]:g} N)",
                "(0 m, 0 N): the table starts unloaded",
            )
        for name, col, unit in (("deflection", x, "m"), ("force", p, "N")):
            step = np.diff(col)
            if np.any(step <= 0):
                i = int(np.argmax(step <= 0)) + 1
                raise InputError(
                    f"{name}[{i}]",
                    f"{col[i]:g} {unit}",
                    f"> {name}[{i - 1}] = {col[i - 1]:g} {unit} (strictly increasing)",
                )
        if self.unloading_stiffness is None and self.restitution is None:
            raise InputError(
                "unloading_stiffness, restitution",
                "None, None",
                reason="give an unloading rule: unloading_stiffness, restitution or both "
                "(restitution 0 is fully plastic)",
            )
        cu = None
        if self.unloading_stiffness is not None:
            cu = float(check_positive(self.unloading_stiffness, "unloading_stiffness", "N/m"))
        k = None
        if self.restitution is not None:
            k = float(check_in_range(self.restitution, "restitution", 0.0, 1.0))
        x.setflags(write=False)
        p.setflags(write=False)
        energy = np.concatenate(([0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(x))))
        energy.setflags(write=False)
        object.__setattr__(self, "deflection", x)
        object.__setattr__(self, "force", p)
        object.__setattr__(self, "unloading_stiffness", cu)
        object.__setattr__(self, "restitution", k)
        object.__setattr__(self, "_energy", energy)

    def _check_range(self, crush: ArrayLike, field: str) -> Array:
        x = check_nonnegative(crush, field, "m")
        top = float(self.deflection[-1])
        if np.any(x > top * (1 + 1e-12)):
            raise NoSolutionError(
                f"{field} {float(np.max(x)):g} m exceeds the tabulated loading curve "
                f"(last point {top:g} m); extend the table"
            )
        return np.minimum(x, top)

    def loading_force(self, crush: ArrayLike) -> Array:
        """Interpolated force, N."""
        x = self._check_range(crush, "crush")
        return np.interp(x, self.deflection, self.force)

    def loading_energy(self, crush: ArrayLike) -> Array:
        """Exact area under the piecewise-linear curve, J."""
        x = self._check_range(crush, "crush")
        xs, ps, es = self.deflection, self.force, self._energy  # type: ignore[attr-defined]
        i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
        slope = (ps[i + 1] - ps[i]) / (xs[i + 1] - xs[i])
        d = x - xs[i]
        return es[i] + ps[i] * d + 0.5 * slope * d**2

    def unloading(self, max_crush: ArrayLike) -> Unloading:
        """Unloading by the rule in the class description."""
        xm = self._check_range(max_crush, "max_crush")
        pm = self.loading_force(xm)
        w = self.loading_energy(xm)
        cu, k = self.unloading_stiffness, self.restitution
        if cu is not None and k is not None:
            returned = k**2 * w
            rebound = np.sqrt(2.0 * returned / cu)
            fu = cu * rebound
            stiff = np.full_like(xm, cu)
            if np.any(fu > pm * (1 + _SLACK) + 1e-12):
                raise NoSolutionError(
                    f"unloading_stiffness {cu:g} N/m with restitution {k:g}: the force would "
                    "rise when unloading starts; lower the unloading stiffness"
                )
        elif cu is not None:
            fu = pm
            rebound = pm / cu
            returned = 0.5 * pm * rebound
            stiff = np.full_like(xm, cu)
            if np.any(returned > w * (1 + _SLACK) + 1e-12):
                bad = float(np.ravel(xm)[np.argmax(np.ravel(returned > w))])
                raise NoSolutionError(
                    f"unloading_stiffness {cu:g} N/m from crush {bad:g} m would return more energy "
                    "than the loading curve stored; use a stiffer unloading line"
                )
        else:
            fu = pm
            returned = float(k or 0.0) ** 2 * w
            with np.errstate(divide="ignore", invalid="ignore"):
                rebound = np.where(pm > 0, 2.0 * returned / np.where(pm > 0, pm, 1.0), 0.0)
                stiff = np.where(rebound > 0, pm / np.where(rebound > 0, rebound, 1.0), np.inf)
        if np.any(rebound > xm * (1 + _SLACK) + 1e-15):
            raise NoSolutionError(
                "the unloading rule needs a negative permanent set (the rebound exceeds the "
                "maximum crush); lower the restitution or stiffen the unloading line"
            )
        rebound = np.minimum(rebound, xm)
        return Unloading(
            max_crush=xm,
            peak_force=pm,
            unloading_force=fu,
            unloading_stiffness=stiff,
            rebound=rebound,
            permanent_set=xm - rebound,
            energy_stored=w,
            energy_returned=returned,
            energy_absorbed=w - returned,
        )

    def _loading_points(self) -> tuple[list[float], list[float], float | None]:
        return self.deflection.tolist(), self.force.tolist(), None  # type: ignore[union-attr]

    def _linear_parameters(self) -> tuple[Array, Array, Array, Array]:
        raise InputError(
            "law",
            "TabulatedLaw",
            reason="the closed form needs linear loading laws; use simulate_line for a "
            "tabulated curve",
        )


def _check_law(law: Any, field: str) -> CrushLaw:
    if not isinstance(law, CrushLaw):
        raise InputError(
            field,
            type(law).__name__,
            reason="is not a crush law (IdealisedLaw, LinearLaw, TabulatedLaw or RIGID)",
        )
    return law


def series_stiffness(c1: ArrayLike, c2: ArrayLike) -> Array:
    """Stiffness of two linear springs in series ``c1 c2/(c1 + c2)``, N/m (paper §7).

    ``inf`` is a rigid face (then the result is the other stiffness).

    Parameters
    ----------
    c1, c2
        Stiffnesses, N/m (> 0, ``inf`` allowed; not both ``inf``).
    """
    a = check_positive_or_inf(c1, "c1", "N/m")
    b = check_positive_or_inf(c2, "c2", "N/m")
    if np.any(np.isinf(a) & np.isinf(b)):
        raise InputError("c1, c2", "inf, inf", reason="two rigid faces have no series spring")
    return 1.0 / (1.0 / a + 1.0 / b)
