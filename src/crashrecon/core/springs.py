"""Vehicles as masses with energy-dissipating crush springs (paper §5–7).

The source paper (see ``docs/methods.md`` §5–7) smooths a measured
barrier pulse into a *spring diagram*: a linear loading line of stiffness
``c`` up to the maximum crush, and an unloading line of smaller slope ``c′``
that reaches zero force at the permanent set ``Δ``. A collision is then an
oscillation: a quarter period of the loading spring to maximum compression,
and a quarter period (or less) of the unloading spring to separation.

This module provides

* force–deflection **laws** (frozen dataclasses): :class:`IdealisedLaw` (the
  paper's diagram, force drops at maximum compression), :class:`LinearLaw`
  (continuous, unloading slope giving a restitution ``k``),
  :class:`TabulatedLaw` (a measured, piecewise-linear loading curve with an
  unloading rule) and :class:`RigidLaw` (a rigid barrier face);
* the **closed form** of two vehicles (or a vehicle and a barrier) with
  linear-loading laws in series, :func:`two_vehicles` and :func:`barrier`,
  with time histories on request (:meth:`SpringImpact.history`);
* a **time-domain integrator** for N vehicles in a line, each adjacent pair
  in contact through its own pair of laws, :func:`simulate_line`, which
  agrees with the closed forms and handles tabulated laws, gaps, repeated
  contact and simultaneous contacts.

The laws live in :mod:`crashrecon.core.spring_laws` and the integrator in
:mod:`crashrecon.core.spring_line`; this module holds the closed forms and
re-exports both, so ``springs.LinearLaw`` and ``springs.simulate_line`` are
the public names.

Sign convention (as in :mod:`crashrecon.core.collinear`): one axis, positive in
the direction of travel; in a pair, vehicle 1 is *behind* vehicle 2, so an
impact needs ``v1 > v2``. Crush (deflection) is positive when compressed.
Displacements in time histories are measured from each vehicle's position
at first contact (``t = 0``); their difference ``x1 − x2`` is the total crush
(the paper's Fig. 6).

Springs in series carry the same force (Newton's third law at the contact
face), so with linear laws the pair acts as one spring of stiffness
``c = c1 c2/(c1 + c2)`` on the reduced mass ``μ = m1 m2/(m1 + m2)``
(equal cars: half a car's stiffness on half a car's mass, hence the paper's
``ω² = c/m`` of one car). Each vehicle's crush is ``P/c_i``, so the crush
energy divides in proportion to the compliances ``1/c_i``.

All functions take SI numbers (m, s, kg, N, N/m, J); the closed forms
broadcast over numpy arrays (laws may hold arrays of parameters), the
integrator works on one scenario (scalar parameters, vectors over vehicles).

References
----------
Source paper §5–7 and Figs. 2–6 (restored in ``docs/methods.md``);
Brach, Brach & Mason, *Vehicle Accident Analysis and Reconstruction
Methods*, 3rd ed. (collinear impact, restitution and crush springs);
Rose, Fenton & Beauchamp (2006), SAE 2006-01-0908 (linear loading/unloading
restitution model, unloading slope ``c/k²`` of the continuous law).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    check_finite,
    check_nonnegative,
    check_positive_or_inf,
)
from crashrecon.core._new import fast_new
from crashrecon.core._result import Result
from crashrecon.core.spring_laws import (
    RIGID,
    CrushLaw,
    IdealisedLaw,
    LinearLaw,
    RigidLaw,
    SpringDiagram,
    TabulatedLaw,
    Unloading,
    _check_law,
    series_stiffness,
)
from crashrecon.core.spring_line import (
    ContactEpisode,
    LineSimulation,
    simulate_line,
)
from crashrecon.errors import InputError

__all__ = [
    "RIGID",
    "ContactEpisode",
    "CrushLaw",
    "IdealisedLaw",
    "LineSimulation",
    "LinearLaw",
    "RigidLaw",
    "SpringDiagram",
    "SpringHistory",
    "SpringImpact",
    "TabulatedLaw",
    "Unloading",
    "barrier",
    "series_stiffness",
    "simulate_line",
    "two_vehicles",
]


Array = NDArray[np.float64]


# ---------------------------------------------------------------------------
# Closed form: two vehicles with linear loading laws
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class SpringHistory(Result):
    """Time histories of a two-vehicle spring impact (paper Fig. 6); SI.

    Arrays have the result's shape with time as the last axis.

    Attributes
    ----------
    time
        s, from first contact.
    x1, x2
        Displacements of the centres of gravity from their positions at
        first contact, m (``x1 − x2`` is the total crush while in contact).
    v1, v2
        Velocities, m/s.
    a1, a2
        Accelerations, m/s².
    force
        Contact force, N (compression positive).
    crush1, crush2
        Each vehicle's crush, m.
    """

    time: Array
    x1: Array
    x2: Array
    v1: Array
    v2: Array
    a1: Array
    a2: Array
    force: Array
    crush1: Array
    crush2: Array


@dataclass(frozen=True)
class SpringImpact(Result):
    """Closed-form spring-mass impact of two vehicles (paper §6–7); every field SI.

    Phase 1 (compression) is a quarter period of the series loading spring;
    at maximum compression each vehicle's force drops to its unloading line
    (:class:`IdealisedLaw`) or not (:class:`LinearLaw`); phase 2
    (restitution) runs in up to two stages: while the contact force is above
    the smaller of the two unloading-start forces only the vehicle with the
    larger one unloads (``first_unloading_duration``, zero for equal laws),
    then both unload in series until the force is zero (separation).

    Attributes
    ----------
    mass1, mass2
        kg (``mass2 = inf``: barrier).
    closing_speed
        ``v1 − v2`` at contact, m/s.
    common_velocity
        Velocity of both at maximum compression (system c.g.), m/s.
    reduced_mass
        ``m1 m2/(m1 + m2)``, kg.
    series_stiffness
        Loading stiffness of the pair ``c1 c2/(c1 + c2)``, N/m.
    angular_frequency
        ``ω = √(c/μ)`` of the compression phase, rad/s.
    compression_duration
        ``t1 = π/(2ω)``, s.
    max_crush
        Total crush at maximum compression ``a = v_c/ω``, m.
    max_crush1, max_crush2
        Each vehicle's maximum crush ``P_max/c_i``, m.
    peak_force
        ``P_max = c·a``, N.
    peak_acceleration1, peak_acceleration2
        ``P_max/m_i``, m/s² (magnitudes; 0 for an infinite mass).
    unloading_force1, unloading_force2
        Force at the start of each vehicle's unloading line (after the
        drop), N.
    unloading_stiffness1, unloading_stiffness2
        ``c′_i``, N/m (``inf``: nothing returned).
    rebound1, rebound2
        Elastic recoveries ``δ_i``, m.
    permanent_crush1, permanent_crush2
        Permanent sets ``Δ_i = max_crush_i − δ_i``, m.
    permanent_crush
        ``Δ1 + Δ2``, m (the paper's ``x1 − x2`` at the end).
    restitution_angular_frequency
        ``Ω = √(c′/μ)`` with ``c′`` the series unloading stiffness, rad/s
        (``inf`` when both are fully plastic).
    first_unloading_duration
        Stage of phase 2 in which only one vehicle unloads, s.
    restitution_duration
        Phase 2, s (``π/(2Ω)`` for equal laws).
    contact_duration
        ``compression_duration + restitution_duration``, s.
    v1_after, v2_after
        Velocities after separation, m/s.
    delta_v1, delta_v2
        ``v_after − v_before``, m/s.
    separation_speed
        ``v2_after − v1_after``, m/s.
    deformation_energy1, deformation_energy2
        Energy in each crush spring at maximum compression ``P_max²/(2c_i)``, J.
    energy_returned1, energy_returned2
        Area under each unloading line, J.
    energy_absorbed1, energy_absorbed2
        Energy dissipated in each vehicle, J.
    energy_loss
        Total dissipated, J (``= (1 − k²) μ v_c²/2``).
    restitution
        Effective coefficient of restitution of the pair,
        ``k² = (k1²/c1 + k2²/c2)/(1/c1 + 1/c2)`` (dimensionless).
    """

    #: the kinds of the fields (Monte-Carlo statistics and their units)
    field_kinds = MappingProxyType(
        {
            "closing_speed": "speed",
            "common_velocity": "speed",
            "mass1": "mass",
            "mass2": "mass",
            "reduced_mass": "mass",
            "series_stiffness": "stiffness",
            "angular_frequency": "angular_frequency",
            "compression_duration": "time",
            "max_crush": "crush",
            "peak_force": "force",
            "restitution_angular_frequency": "angular_frequency",
            "restitution_duration": "time",
            "first_unloading_duration": "time",
            "contact_duration": "time",
            "permanent_crush": "crush",
            "separation_speed": "speed",
            "restitution": "dimensionless",
            "energy_loss": "energy",
            "max_crush1": "crush",
            "max_crush2": "crush",
            "rebound1": "crush",
            "rebound2": "crush",
            "permanent_crush1": "crush",
            "permanent_crush2": "crush",
            "unloading_force1": "force",
            "unloading_force2": "force",
            "unloading_stiffness1": "stiffness",
            "unloading_stiffness2": "stiffness",
            "peak_acceleration1": "acceleration",
            "peak_acceleration2": "acceleration",
            "deformation_energy1": "energy",
            "deformation_energy2": "energy",
            "energy_returned1": "energy",
            "energy_returned2": "energy",
            "energy_absorbed1": "energy",
            "energy_absorbed2": "energy",
            "v1_after": "speed",
            "v2_after": "speed",
            "delta_v1": "speed",
            "delta_v2": "speed",
        }
    )

    mass1: Array
    mass2: Array
    closing_speed: Array
    common_velocity: Array
    reduced_mass: Array
    series_stiffness: Array
    angular_frequency: Array
    compression_duration: Array
    max_crush: Array
    max_crush1: Array
    max_crush2: Array
    peak_force: Array
    peak_acceleration1: Array
    peak_acceleration2: Array
    unloading_force1: Array
    unloading_force2: Array
    unloading_stiffness1: Array
    unloading_stiffness2: Array
    rebound1: Array
    rebound2: Array
    permanent_crush1: Array
    permanent_crush2: Array
    permanent_crush: Array
    restitution_angular_frequency: Array
    first_unloading_duration: Array
    restitution_duration: Array
    contact_duration: Array
    v1_after: Array
    v2_after: Array
    delta_v1: Array
    delta_v2: Array
    separation_speed: Array
    deformation_energy1: Array
    deformation_energy2: Array
    energy_returned1: Array
    energy_returned2: Array
    energy_absorbed1: Array
    energy_absorbed2: Array
    energy_loss: Array
    restitution: Array

    def history(self, time: ArrayLike | None = None, samples: int = 201) -> SpringHistory:
        """Closed-form time histories (paper Fig. 6) at the times ``time``.

        Phase 1: ``X = a sin ωt``; first unloading stage
        ``P = F_hi cos(Ω_1 τ)``; second stage ``P = R cos(Ω τ + φ)`` with
        ``X = Δ1 + Δ2 + P/c′``; after separation free flight. Each vehicle
        moves as ``x1 = u t + m2/(m1 + m2)·X``, ``x2 = u t − m1/(m1 + m2)·X``.

        Parameters
        ----------
        time
            Times from first contact, s (>= 0), 1-D; default ``samples``
            points from 0 to the (largest) contact duration.
        samples
            Number of default points (>= 2).
        """
        if time is None:
            if isinstance(samples, bool) or not isinstance(samples, int) or samples < 2:
                raise InputError("samples", samples, "integers >= 2")
            t = np.linspace(0.0, float(np.max(self.contact_duration)), samples)
        else:
            t = check_nonnegative(time, "time", "s")
            if t.ndim != 1:
                raise InputError("time", f"shape {t.shape}", reason="must be 1-D")
        return _history(self, t)


def _split(m1: Array, m2: Array) -> tuple[Array, Array, Array]:
    """(m1/(m1+m2), m2/(m1+m2), reduced mass), exact when one mass is infinite."""
    inf1, inf2 = np.isinf(m1), np.isinf(m2)
    with np.errstate(invalid="ignore"):
        f1 = np.where(inf1, 1.0, np.where(inf2, 0.0, m1 / (m1 + m2)))
        mu = np.where(inf1, m2, np.where(inf2, m1, m1 * m2 / (m1 + m2)))
    return f1, 1.0 - f1, mu


def two_vehicles(
    m1: ArrayLike,
    v1: ArrayLike,
    m2: ArrayLike,
    v2: ArrayLike,
    law1: CrushLaw,
    law2: CrushLaw,
) -> SpringImpact:
    """Two vehicles with linear crush springs in series, in closed form (paper §7).

    Compression (phase 1): ``μ Ẍ = −c X``, ``ω² = c/μ``, ``X = a sin ωt``,
    ``a = (v1 − v2)/ω``, ``t1 = π/(2ω)``, ``P_max = c a``, each vehicle's
    crush ``P_max/c_i``. At maximum compression each vehicle's force drops to
    its unloading line ``P = c′_i (x_i − Δ_i)``, which returns ``k_i²`` of
    its stored energy ``P_max²/(2c_i)``. Restitution (phase 2): harmonic
    unloading in series, ``Ω² = c′/μ`` (two stages when the vehicles'
    unloading-start forces differ). Separation speed
    ``k (v1 − v2)``, ``k² = (k1²/c1 + k2²/c2)/(1/c1 + 1/c2)``; final
    velocities as :func:`crashrecon.core.collinear.impact` with that ``k``.

    Assumptions: one line of motion, no tyre or brake forces during contact
    (paper §7), massless springs, rate-independent laws.

    Parameters
    ----------
    m1, m2
        Masses, kg; ``m2 = inf`` is a barrier (see :func:`barrier`).
    v1, v2
        Velocities at contact, m/s, with ``v1 >= v2`` (vehicle 1 behind).
    law1, law2
        Crush laws with linear loading (:class:`IdealisedLaw`,
        :class:`LinearLaw` or :data:`RIGID`; not both rigid). Parameters may
        be arrays; everything broadcasts.

    Returns
    -------
    SpringImpact
        Use :meth:`SpringImpact.history` for time histories.

    Raises
    ------
    InputError
        Bad masses or velocities, ``v1 < v2``, a non-linear or missing law,
        two rigid faces.
    """
    law1 = _check_law(law1, "law1")
    law2 = _check_law(law2, "law2")
    if _numbers(m1, v1, m2, v2):
        # Fast path for one scenario: the same formulas on Python floats.
        p1, p2 = law1._scalar_parameters(), law2._scalar_parameters()
        if p1 is not None and p2 is not None:
            m1f, m2f, v1f, v2f = float(m1), float(m2), float(v1), float(v2)  # type: ignore[arg-type]
            if not (m1f > 0 and m2f > 0 and math.isfinite(v1f) and math.isfinite(v2f)):
                _check_pair(m1, v1, m2, v2)  # raises the precise error
            if math.isinf(m1f) and math.isinf(m2f):
                raise InputError("m1, m2", "inf, inf", reason="at most one body may be infinite")
            if v1f < v2f:
                _raise_apart(v1f - v2f)
            if p1[0] + p2[0] <= 0:
                raise InputError(
                    "law1, law2", "RIGID, RIGID", reason="two rigid faces have no spring"
                )
            return _closed_form(_ScalarOps, None, m1f, v1f, m2f, v2f, p1, p2)
    m1a, v1a, m2a, v2a = _check_pair(m1, v1, m2, v2)
    pa1, pa2 = law1._linear_parameters(), law2._linear_parameters()
    if np.any(pa1[0] + pa2[0] <= 0):
        raise InputError("law1, law2", "RIGID, RIGID", reason="two rigid faces have no spring")
    shape = np.broadcast(m1a, m2a, v1a, v2a, *pa1, *pa2).shape
    with np.errstate(divide="ignore", invalid="ignore"):
        return _closed_form(np, shape, m1a, v1a, m2a, v2a, pa1, pa2)


def _numbers(*values: Any) -> bool:
    """True where every value is a Python (or numpy) float or an int, not a bool."""
    for a in values:
        if type(a) is not float and (not isinstance(a, float | int) or isinstance(a, bool)):
            return False
    return True


def _raise_apart(closing: float, mask: Any = None) -> None:
    raise InputError(
        "closing_speed",
        f"{closing:g} m/s",
        reason="the vehicles move apart (v1 < v2); vehicle 1 must be the one behind",
        mask=mask,
    )


def _check_pair(
    m1: ArrayLike, v1: ArrayLike, m2: ArrayLike, v2: ArrayLike
) -> tuple[Array, Array, Array, Array]:
    m1a = check_positive_or_inf(m1, "m1", "kg")
    m2a = check_positive_or_inf(m2, "m2", "kg")
    both = np.isinf(m1a) & np.isinf(m2a)
    if np.any(both):
        raise InputError(
            "m1, m2", "inf, inf", reason="at most one body may be infinite", mask=both
        )
    v1a = check_finite(v1, "v1")
    v2a = check_finite(v2, "v2")
    apart = v1a < v2a
    if np.any(apart):
        _raise_apart(float(np.min(v1a - v2a)), mask=apart)
    return m1a, v1a, m2a, v2a


class _ScalarOps:
    """The numpy functions the closed form uses, on Python floats (fast path)."""

    pi = math.pi
    inf = math.inf
    sqrt = staticmethod(math.sqrt)
    arccos = staticmethod(math.acos)
    hypot = staticmethod(math.hypot)
    arctan2 = staticmethod(math.atan2)
    isinf = staticmethod(math.isinf)

    @staticmethod
    def where(cond: bool, a: float, b: float) -> float:
        return a if cond else b

    @staticmethod
    def clip(x: float, low: float, high: float) -> float:
        return low if x < low else high if x > high else x

    @staticmethod
    def maximum(a: float, b: float) -> float:
        return a if a > b else b


def _closed_form(
    ns: Any,
    shape: tuple[int, ...] | None,
    m1: Any,
    v1: Any,
    m2: Any,
    v2: Any,
    p1: tuple[Any, Any, Any, Any],
    p2: tuple[Any, Any, Any, Any],
) -> SpringImpact:
    """The two-vehicle closed form on floats (``ns = _ScalarOps``) or arrays (``ns = np``)."""
    where, sqrt = ns.where, ns.sqrt
    lam1, lamu1, k1, rho1 = p1
    lam2, lamu2, k2, rho2 = p2
    lam = lam1 + lam2
    inf1, inf2 = ns.isinf(m1), ns.isinf(m2)
    f1 = where(inf1, 1.0, where(inf2, 0.0, m1 / (m1 + m2)))
    f2 = 1.0 - f1
    mu = where(inf1, m2, where(inf2, m1, m1 * m2 / (m1 + m2)))
    closing = v1 - v2
    u = f1 * v1 + f2 * v2

    # Phase 1: quarter period of the series loading spring.
    root = sqrt(mu * lam)
    t1 = 0.5 * ns.pi * root
    peak = closing * sqrt(mu / lam)
    xm1, xm2 = lam1 * peak, lam2 * peak
    e1, e2 = 0.5 * lam1 * peak**2, 0.5 * lam2 * peak**2
    fu1, fu2 = rho1 * peak, rho2 * peak
    d1, d2 = lamu1 * fu1, lamu2 * fu2
    r1, r2 = 0.5 * fu1 * d1, 0.5 * fu2 * d2
    # Rounding can leave −1e-18 at the permanent-set-zero limit c′ = k²c.
    perm1, perm2 = ns.maximum(xm1 - d1, 0.0), ns.maximum(xm2 - d2, 0.0)

    # Phase 2, stage 1: only the side with the larger unloading force unloads
    # (the other sits on the vertical part of its diagram).
    hi1 = fu1 >= fu2
    f_hi = where(hi1, fu1, fu2)
    f_lo = where(hi1, fu2, fu1)
    lamu_hi = where(hi1, lamu1, lamu2)
    ratio = where(f_hi > 0, f_lo / where(f_hi > 0, f_hi, 1.0), 1.0)
    ta = ns.arccos(ns.clip(ratio, 0.0, 1.0)) * sqrt(mu * lamu_hi)
    w_a = sqrt(ns.maximum(f_hi**2 - f_lo**2, 0.0) * lamu_hi / mu)
    # Stage 2: both unload in series, P = R cos(Ωτ + φ).
    lamu = lamu1 + lamu2
    safe = where(lamu > 0, lamu, 1.0)
    b = where(lamu > 0, w_a * sqrt(mu / safe), 0.0)
    amp = ns.hypot(f_lo, b)
    phi = ns.arctan2(b, f_lo)
    tb = where(amp > 0, (0.5 * ns.pi - phi) * sqrt(mu * lamu), 0.0)
    t2 = ta + tb
    big_omega = where(lamu > 0, 1.0 / sqrt(mu * safe), ns.inf)

    k_eff = sqrt((k1**2 * lam1 + k2**2 * lam2) / lam)
    sep = k_eff * closing
    v1p = u - f2 * sep
    v2p = u + f1 * sep
    acc1 = where(inf1, 0.0, peak / m1)
    acc2 = where(inf2, 0.0, peak / m2)
    cu1 = where(lamu1 > 0, 1.0 / where(lamu1 > 0, lamu1, 1.0), ns.inf)
    cu2 = where(lamu2 > 0, 1.0 / where(lamu2 > 0, lamu2, 1.0), ns.inf)

    fields = {
        "mass1": m1,
        "mass2": m2,
        "closing_speed": closing,
        "common_velocity": u,
        "reduced_mass": mu,
        "series_stiffness": 1.0 / lam,
        "angular_frequency": 1.0 / root,
        "compression_duration": t1,
        "max_crush": xm1 + xm2,
        "max_crush1": xm1,
        "max_crush2": xm2,
        "peak_force": peak,
        "peak_acceleration1": acc1,
        "peak_acceleration2": acc2,
        "unloading_force1": fu1,
        "unloading_force2": fu2,
        "unloading_stiffness1": cu1,
        "unloading_stiffness2": cu2,
        "rebound1": d1,
        "rebound2": d2,
        "permanent_crush1": perm1,
        "permanent_crush2": perm2,
        "permanent_crush": perm1 + perm2,
        "restitution_angular_frequency": big_omega,
        "first_unloading_duration": ta,
        "restitution_duration": t2,
        "contact_duration": t1 + t2,
        "v1_after": v1p,
        "v2_after": v2p,
        "delta_v1": v1p - v1,
        "delta_v2": v2p - v2,
        "separation_speed": sep,
        "deformation_energy1": e1,
        "deformation_energy2": e2,
        "energy_returned1": r1,
        "energy_returned2": r2,
        "energy_absorbed1": e1 - r1,
        "energy_absorbed2": e2 - r2,
        "energy_loss": e1 - r1 + e2 - r2,
        "restitution": k_eff,
    }
    if shape is None:  # one scenario: numbers as they are, no per-field checks
        return fast_new(SpringImpact, fields)  # type: ignore[no-any-return]
    for name, value in fields.items():
        if np.shape(value) != shape:
            fields[name] = np.broadcast_to(value, shape)
    return SpringImpact(**fields)


def barrier(
    m: ArrayLike, v: ArrayLike, law: CrushLaw, barrier_law: CrushLaw = RIGID
) -> SpringImpact:
    """A vehicle against a fixed barrier as an oscillation (paper §6).

    ``ẍ + ω² x = 0``, ``ω² = c/m``, ``x = a sin ωt``, ``a = v0/ω``, peak
    deceleration ``a ω²``; restitution on the unloading line
    ``P = c′ (x − Δ)``. This is :func:`two_vehicles` with ``m2 = inf``,
    ``v2 = 0``; vehicle 1's fields describe the vehicle.

    Parameters
    ----------
    m
        Vehicle mass, kg.
    v
        Impact speed towards the barrier, m/s (>= 0).
    law
        The vehicle's crush law (linear loading).
    barrier_law
        The barrier face (default rigid).

    Examples
    --------
    §6: ω² = c/m = 700 s⁻², v0 = 13.42 m/s; the paper prints a = v0/ω = 0.508 m
    (0.507 unrounded) and a peak deceleration aω² of 355.6 m/s².

    >>> r = barrier(1500.0, 13.42, LinearLaw(loading_stiffness=700.0 * 1500, restitution=0.265))
    >>> round(float(r.max_crush), 3), round(float(r.peak_acceleration1), 1)
    (0.507, 355.1)
    """
    return two_vehicles(m, v, math.inf, 0.0, law, barrier_law)


def _history(r: SpringImpact, t: Array) -> SpringHistory:
    sh = np.shape(r.closing_speed)
    tt = np.broadcast_to(t, (*sh, t.size))

    def e(a: Array) -> Array:
        return np.asarray(a)[..., None]

    m1, m2 = e(r.mass1), e(r.mass2)
    f1, f2, mu = _split(m1, m2)
    closing, u = e(r.closing_speed), e(r.common_velocity)
    omega, t1 = e(r.angular_frequency), e(r.compression_duration)
    peak, xmax = e(r.peak_force), e(r.max_crush)
    fu1, fu2 = e(r.unloading_force1), e(r.unloading_force2)
    with np.errstate(divide="ignore", over="ignore"):
        lamu1 = 1.0 / e(r.unloading_stiffness1)
        lamu2 = 1.0 / e(r.unloading_stiffness2)
    xm1, xm2 = e(r.max_crush1), e(r.max_crush2)
    p1, p2 = e(r.permanent_crush1), e(r.permanent_crush2)
    ta, t2 = e(r.first_unloading_duration), e(r.restitution_duration)
    sep = e(r.separation_speed)

    hi1 = fu1 >= fu2
    f_hi, f_lo = np.where(hi1, fu1, fu2), np.where(hi1, fu2, fu1)
    lamu_hi = np.where(hi1, lamu1, lamu2)
    lamu = lamu1 + lamu2
    rate_a = np.where(lamu_hi > 0, 1.0 / np.sqrt(mu * np.where(lamu_hi > 0, lamu_hi, 1.0)), 0.0)
    w_a = np.sqrt(np.maximum(f_hi**2 - f_lo**2, 0.0) * lamu_hi / mu)
    safe = np.where(lamu > 0, lamu, 1.0)
    rate_b = np.where(lamu > 0, 1.0 / np.sqrt(mu * safe), 0.0)
    b = np.where(lamu > 0, w_a * np.sqrt(mu / safe), 0.0)
    amp, phi = np.hypot(f_lo, b), np.arctan2(b, f_lo)

    in1 = tt <= t1
    ina = (~in1) & (tt <= t1 + ta)
    inb = (~in1) & (~ina) & (tt <= t1 + t2)
    after = ~(in1 | ina | inb)
    # phase 1
    s1 = np.sin(omega * tt)
    x_rel = np.where(in1, xmax * s1, 0.0)
    w_rel = np.where(in1, closing * np.cos(omega * tt), 0.0)
    force = np.where(in1, peak * s1, 0.0)
    # stage a
    tau = tt - t1
    pa = f_hi * np.cos(rate_a * tau)
    force = np.where(ina, pa, force)
    x_rel = np.where(ina, xmax - lamu_hi * (f_hi - pa), x_rel)
    w_rel = np.where(ina, -f_hi * np.sqrt(lamu_hi / mu) * np.sin(rate_a * tau), w_rel)
    # stage b
    tau = tt - t1 - ta
    pb = amp * np.cos(rate_b * tau + phi)
    force = np.where(inb, np.maximum(pb, 0.0), force)
    x_rel = np.where(inb, p1 + p2 + lamu * pb, x_rel)
    w_rel = np.where(inb, -amp * np.sqrt(lamu / mu) * np.sin(rate_b * tau + phi), w_rel)
    # free flight
    x_rel = np.where(after, p1 + p2 - sep * (tt - t1 - t2), x_rel)
    w_rel = np.where(after, -sep, w_rel)

    # Equal force in series: each crush is its compliance times the force.
    crush1 = np.where(in1, xm1 * s1, np.minimum(xm1, p1 + lamu1 * force))
    crush2 = np.where(in1, xm2 * s1, np.minimum(xm2, p2 + lamu2 * force))
    crush1 = np.where(after, p1, crush1)
    crush2 = np.where(after, p2, crush2)
    with np.errstate(divide="ignore", invalid="ignore"):
        a1 = np.where(np.isinf(m1), 0.0, -force / m1)
        a2 = np.where(np.isinf(m2), 0.0, force / m2)
    return SpringHistory(
        time=np.array(tt),
        x1=u * tt + f2 * x_rel,
        x2=u * tt - f1 * x_rel,
        v1=u + f2 * w_rel,
        v2=u - f1 * w_rel,
        a1=a1,
        a2=a2,
        force=force,
        crush1=crush1,
        crush2=crush2,
    )
