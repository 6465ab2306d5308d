"""Chain collisions: N vehicles in a line (paper §8).

Two models of the same pile-up:

* :func:`simultaneous_impacts` — the spring model: every adjacent pair in
  contact through its crush springs, integrated in time by
  :func:`crashrecon.core.springs.simulate_line` (contacts may overlap in time;
  the paper's limiting case is three cars hitting at once, the middle one
  acting as a partially elastic wall).
* :func:`sequential_impacts` — instantaneous impacts
  (:func:`crashrecon.core.collinear.impact`) one pair at a time, in a given order
  (the paper's "car 3 hits car 2 first" / "car 2 hits car 1 first") or in
  the order the kinematics produce from initial gaps, with repeated contacts
  whenever a faster vehicle catches up again.

Vehicles are indexed from the rear (0) to the front (N−1), velocities
positive forwards, as in :mod:`crashrecon.core.collinear` (vehicle 1 behind
vehicle 2); contact (pair) ``j`` is vehicle ``j``'s front against vehicle
``j + 1``'s rear. The paper numbers the cars from the front: its car 3
(50 km/h) is index 0 here, its car 1 (10 km/h) index 2.

Energy split between the two vehicles of one impact. In the spring model
each crush zone dissipates what its own law gives (loading area minus the
area returned on unloading). In the instantaneous model the impact's loss
``E = (1 − k²)/2 · μ · v_c²`` is split in proportion to the compliances of
the two crush zones, ``E_rear = E (1/c_rear)/(1/c_rear + 1/c_front)``: that is
exact for linear springs in series (equal force, crush ``P/c_i``, energy
``P²/(2c_i)``) with the same ``k`` on both sides, and gives an equal split
for equal vehicles. Without stiffnesses, finite vehicles count as equal and
infinite masses (barriers) as rigid.

References
----------
Source paper §8 and Figs. 7–9 (restored in ``docs/methods.md``);
Brach, Brach & Mason, *Vehicle Accident Analysis and Reconstruction
Methods*, 3rd ed. (collinear impact).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core import collinear, springs
from crashrecon.core._checks import (
    as_float_array,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive_or_inf,
)
from crashrecon.core._result import Result
from crashrecon.errors import ConvergenceError, InputError

__all__ = ["ChainCollision", "ChainVehicle", "sequential_impacts", "simultaneous_impacts"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ChainVehicle(Result):
    """One vehicle's totals in a chain collision; SI, sample shape ``S``.

    Attributes
    ----------
    velocity_before, velocity_after
        m/s.
    delta_v
        Net velocity change, m/s (signed).
    delta_v_total
        Sum of ``|ΔV|`` over its impacts, m/s.
    energy_absorbed
        J.
    energy_share
        Fraction of the chain's total energy loss.
    """

    velocity_before: Array
    velocity_after: Array
    delta_v: Array
    delta_v_total: Array
    energy_absorbed: Array
    energy_share: Array

    field_kinds = MappingProxyType({"energy_absorbed": "energy", "energy_share": "dimensionless"})


@dataclass(frozen=True)
class ChainCollision(Result):
    """A chain collision: every impact and every vehicle's totals; SI.

    Shapes: per vehicle ``(N, *S)``, per impact ``(E, *S)`` with ``S`` the
    broadcast sample shape (empty for one scenario) and ``E`` the largest
    number of impacts over the samples; slots of samples with fewer impacts
    have ``impact_occurred`` False, ``impact_contact`` −1 and zeros.

    Attributes
    ----------
    model
        ``"spring"`` (simultaneous contact, time domain) or
        ``"instantaneous"`` (sequential impacts).
    velocities_before, velocities_after
        m/s.
    delta_v
        Net velocity change ``v_after − v_before``, m/s (signed).
    delta_v_total
        Sum over its impacts of each vehicle's ``|ΔV|``, m/s (exceeds
        ``|delta_v|`` when a vehicle is hit from behind and hits the one ahead).
    energy_absorbed
        Energy dissipated in each vehicle, J.
    energy_share
        ``energy_absorbed / energy_loss`` (0 when nothing was lost).
    energy_loss
        Total dissipated, J.
    impact_count
        Number of impacts (contact episodes).
    impact_occurred
        Whether each slot holds an impact.
    impact_contact
        Pair index ``j`` of each impact (−1 for an empty slot).
    impact_time
        Time of the impact (start of contact), s; 0 in a given order (the
        instantaneous model without positions).
    impact_closing_speed
        ``v_j − v_{j+1}`` at the impact, m/s.
    impact_delta_v_rear, impact_delta_v_front
        Velocity changes of the rear (striking) and front (struck) vehicle
        in that impact, m/s (signed).
    impact_energy_loss
        Energy dissipated in the impact, J.
    impact_energy_rear, impact_energy_front
        Its split between the rear vehicle's front and the front vehicle's
        rear, J.
    impact_restitution
        Separation over closing speed of the impact.
    simulation
        The underlying :class:`crashrecon.core.springs.LineSimulation` (spring
        model) or None.
    """

    model: str
    velocities_before: Array
    velocities_after: Array
    delta_v: Array
    delta_v_total: Array
    energy_absorbed: Array
    energy_share: Array
    energy_loss: Array
    impact_count: NDArray[np.int64]
    impact_occurred: NDArray[np.bool_]
    impact_contact: NDArray[np.int64]
    impact_time: Array
    impact_closing_speed: Array
    impact_delta_v_rear: Array
    impact_delta_v_front: Array
    impact_energy_loss: Array
    impact_energy_rear: Array
    impact_energy_front: Array
    impact_restitution: Array
    simulation: springs.LineSimulation | None = None

    field_kinds = MappingProxyType(
        {
            "velocities_before": "speed",
            "velocities_after": "speed",
            "energy_absorbed": "energy",
            "impact_contact": None,  # an index, not a quantity
            "impact_delta_v_rear": "speed",
            "impact_delta_v_front": "speed",
            "impact_energy_rear": "energy",
            "impact_energy_front": "energy",
        }
    )

    def vehicle(self, index: int) -> ChainVehicle:
        """The totals of vehicle ``index`` (0 = rear), arrays of the sample shape."""
        n = self.velocities_before.shape[0]
        if (
            isinstance(index, bool)
            or not isinstance(index, int | np.integer)
            or not 0 <= index < n
        ):
            raise InputError("index", index, f"vehicle indices 0 ... {n - 1}")
        return ChainVehicle(
            velocity_before=self.velocities_before[index],
            velocity_after=self.velocities_after[index],
            delta_v=self.delta_v[index],
            delta_v_total=self.delta_v_total[index],
            energy_absorbed=self.energy_absorbed[index],
            energy_share=self.energy_share[index],
        )


def _share(total: Array, part: Array) -> Array:
    safe = np.where(total > 0, total, 1.0)
    return np.where(total > 0, part / safe, 0.0)


def simultaneous_impacts(
    masses: ArrayLike,
    velocities: ArrayLike,
    laws: springs.CrushLaw
    | Sequence[springs.CrushLaw | tuple[springs.CrushLaw, springs.CrushLaw]],
    gaps: ArrayLike = 0.0,
    **options: Any,
) -> ChainCollision:
    """A chain collision with the spring model (paper §8, simultaneous case).

    Runs :func:`crashrecon.core.springs.simulate_line` and reports every contact
    episode as an impact: ΔV from that contact's impulse alone, energy from
    the two crush laws. With all cars touching and equal, the middle car of
    three keeps its speed (it acts as a partially elastic wall), and each
    outer car meets it like a wall through the series spring ``c/2``:
    ``ω² = c/(2m)``.

    Parameters
    ----------
    masses, velocities
        kg and m/s, shape (N,), rear vehicle first.
    laws
        As for :func:`crashrecon.core.springs.simulate_line`.
    gaps
        Initial clearances, m (default all touching).
    **options
        Passed to :func:`crashrecon.core.springs.simulate_line` (``rtol``,
        ``max_step``, ...).

    Returns
    -------
    ChainCollision
        With ``simulation`` holding the time histories.
    """
    sim = springs.simulate_line(masses, velocities, laws, gaps, **options)
    m = np.asarray(masses, dtype=float)
    eps = sim.episodes
    n = m.size
    count = len(eps)
    contact = np.array([e.contact for e in eps], dtype=np.int64)
    dv_rear = np.array([e.delta_v_rear for e in eps], dtype=float)
    dv_front = np.array([e.delta_v_front for e in eps], dtype=float)
    e_rear = np.array([e.energy_absorbed_rear for e in eps], dtype=float)
    e_front = np.array([e.energy_absorbed_front for e in eps], dtype=float)
    dv_total = np.zeros(n)
    np.add.at(dv_total, contact, np.abs(dv_rear))
    np.add.at(dv_total, contact + 1, np.abs(dv_front))
    loss = np.asarray(sim.energy_loss, dtype=float)
    return ChainCollision(
        model="spring",
        velocities_before=sim.velocities_before,
        velocities_after=sim.velocities_after,
        delta_v=sim.delta_v,
        delta_v_total=dv_total,
        energy_absorbed=sim.energy_absorbed,
        energy_share=_share(loss, sim.energy_absorbed),
        energy_loss=loss,
        impact_count=np.asarray(count, dtype=np.int64),
        impact_occurred=np.ones(count, dtype=bool),
        impact_contact=contact,
        impact_time=np.array([e.start_time for e in eps], dtype=float),
        impact_closing_speed=np.array([e.closing_speed for e in eps], dtype=float),
        impact_delta_v_rear=dv_rear,
        impact_delta_v_front=dv_front,
        impact_energy_loss=e_rear + e_front,
        impact_energy_rear=e_rear,
        impact_energy_front=e_front,
        impact_restitution=np.array([e.restitution for e in eps], dtype=float),
        simulation=sim,
    )


def _per_axis(value: ArrayLike | None, length: int, sample: tuple[int, ...], field: str) -> Array:
    """Broadcast a scalar, (length,) or (length, *sample) input to (length, *sample)."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.broadcast_to(a, (length, *sample))
    if a.shape[0] != length:
        raise InputError(field, f"shape {a.shape}", f"scalar, ({length},) or ({length}, *samples)")
    a = _align(a, sample)
    try:
        return np.broadcast_to(a, (length, *sample))
    except ValueError as exc:
        raise InputError(field, f"shape {a.shape}", f"({length}, *{sample})") from exc


def _align(a: Array, sample: tuple[int, ...]) -> Array:
    """Insert unit axes after the first so that ``a``'s sample axes align on the right."""
    missing = len(sample) - (a.ndim - 1)
    return a.reshape(a.shape[:1] + (1,) * missing + a.shape[1:]) if missing > 0 else a


def _sample_shape(value: ArrayLike | None, length: int, field: str) -> tuple[int, ...]:
    """The sample shape of a per-pair or per-vehicle input (after its first axis)."""
    if value is None:
        return ()
    a = as_float_array(value, field)
    if a.ndim == 0:
        return ()
    if a.shape[0] != length:
        raise InputError(field, f"shape {a.shape}", f"scalar, ({length},) or ({length}, *samples)")
    return a.shape[1:]


def _compliance(stiffness: ArrayLike | None, masses: Array, field: str) -> Array:
    if stiffness is None:
        return np.where(np.isinf(masses), 0.0, 1.0)
    c = check_positive_or_inf(stiffness, field, "N/m")
    c = _per_axis(c, masses.shape[0], masses.shape[1:], field)
    return np.where(np.isinf(c), 0.0, 1.0 / np.where(np.isinf(c), 1.0, c))


class _Recorder:
    def __init__(self) -> None:
        self.rows: list[tuple[Array, ...]] = []

    def add(self, *row: Array) -> None:
        self.rows.append(tuple(np.asarray(r) for r in row))

    def stack(self, sample: tuple[int, ...]) -> list[Array]:
        if not self.rows:
            return [np.zeros((0, *sample)) for _ in range(10)]
        return [np.stack(col) for col in zip(*self.rows, strict=True)]


def sequential_impacts(
    masses: ArrayLike,
    velocities: ArrayLike,
    restitution: ArrayLike,
    *,
    order: Sequence[int] | None = None,
    gaps: ArrayLike | None = None,
    settle: bool = False,
    front_stiffness: ArrayLike | None = None,
    rear_stiffness: ArrayLike | None = None,
    max_impacts: int = 10_000,
    speed_tolerance: float = 1e-9,
) -> ChainCollision:
    """A chain collision as instantaneous impacts, one pair at a time (paper §8).

    Each impact is :func:`crashrecon.core.collinear.impact` of the two vehicles
    of a pair: ``u = (m_j v_j + m_{j+1} v_{j+1})/(m_j + m_{j+1})``, the
    restitution impulse ``k`` times the compression impulse, loss
    ``(1 − k²)/2 · μ · (v_j − v_{j+1})²``; vehicles not in the pair are not
    touched (the impact is infinitely short).

    * ``order`` given: those pairs in that sequence, each once; a pair that
      is not closing at its turn has no impact (slot marked not occurred).
      This is the paper's "ignoring repeated contacts". With
      ``settle=True`` the repeated contacts follow afterwards (vehicles
      touching, next the kinematics' order).
    * ``order`` None: the kinematics decide. Faces start ``gaps`` apart
      (default all touching); each step the pair that closes its gap first
      collides (ties: the faster-closing pair first, then the rear-most),
      and so on until no pair closes any more — repeated contacts included.

    Assumptions: instantaneous impacts, no crush geometry (the gaps are not
    changed by crush), no tyre or brake forces.

    Parameters
    ----------
    masses, velocities
        kg and m/s, shape (N,) or (N, *S), rear vehicle first; a barrier is
        ``inf``.
    restitution
        ``k`` in [0, 1]: scalar, (N−1,) per pair, or (N−1, *S).
    order
        Pair indices ``j`` (0 ... N−2) in impact order, or None.
    gaps
        Initial clearances, m, scalar, (N−1,) or (N−1, *S); only without
        ``order``.
    settle
        With ``order``: continue with repeated contacts afterwards.
    front_stiffness, rear_stiffness
        Crush stiffness of each vehicle's front and rear, N/m, (N,) or
        (N, *S), for the energy split (see the module notes); default equal
        for finite masses, rigid for infinite ones.
    max_impacts
        Largest number of impacts (inelastic collapse of touching vehicles
        needs many).
    speed_tolerance
        Closing speeds at or below this count as not closing, m/s.

    Returns
    -------
    ChainCollision

    Raises
    ------
    InputError
        Bad shapes or values, an ``order`` index out of range, ``gaps`` with
        ``order``.
    ConvergenceError
        More than ``max_impacts`` impacts.
    """
    m = check_positive_or_inf(masses, "masses", "kg")
    v = check_finite(velocities, "velocities")
    if m.ndim == 0 or m.shape[0] < 2:
        raise InputError(
            "masses", f"shape {m.shape}", reason="need >= 2 vehicles on the first axis"
        )
    try:
        shape = np.broadcast_shapes(m.shape, v.shape)
    except ValueError as exc:
        raise InputError(
            "velocities", f"shape {v.shape}", f"broadcastable with {m.shape}"
        ) from exc
    if v.ndim == 0 or v.shape[0] != m.shape[0] or shape[0] != m.shape[0]:
        raise InputError(
            "velocities", f"shape {v.shape}", f"first axis {m.shape[0]} (one per vehicle)"
        )
    n = shape[0]
    extras = [shape[1:]]
    for value, length, field in (
        (restitution, n - 1, "restitution"),
        (gaps, n - 1, "gaps"),
        (front_stiffness, n, "front_stiffness"),
        (rear_stiffness, n, "rear_stiffness"),
    ):
        extras.append(_sample_shape(value, length, field))
    try:
        sample = np.broadcast_shapes(*extras)
    except ValueError as exc:
        raise InputError(
            "masses, velocities, restitution, gaps, stiffness",
            "shapes " + ", ".join(str(e) for e in extras),
            reason="the sample shapes (after the vehicle or pair axis) do not broadcast",
        ) from exc
    shape = (n, *sample)
    m = np.broadcast_to(_align(m, sample), shape)
    v = np.array(np.broadcast_to(_align(v, sample), shape))
    adjacent = np.isinf(m[1:]) & np.isinf(m[:-1])
    if np.any(adjacent):
        raise InputError(
            "masses",
            "inf, inf",
            reason="two adjacent bodies cannot both be infinite",
            mask=np.any(adjacent, axis=0),
        )
    k = _per_axis(
        check_in_range(restitution, "restitution", 0.0, 1.0), n - 1, sample, "restitution"
    )
    lam_front = _compliance(front_stiffness, m, "front_stiffness")
    lam_rear = _compliance(rear_stiffness, m, "rear_stiffness")
    lam_pair = lam_front[:-1] + lam_rear[1:]
    if np.any(lam_pair <= 0):
        raise InputError(
            "front_stiffness, rear_stiffness", "inf, inf", reason="two rigid faces in one pair"
        )
    share_rear = lam_front[:-1] / lam_pair
    tol = float(check_nonnegative(speed_tolerance, "speed_tolerance", "m/s"))
    if isinstance(max_impacts, bool) or not isinstance(max_impacts, int) or max_impacts < 1:
        raise InputError("max_impacts", max_impacts, "integers >= 1")
    if order is not None and gaps is not None:
        raise InputError(
            "gaps", "given with order", reason="give either an impact order or the gaps, not both"
        )
    v0 = v.copy()
    rec = _Recorder()
    dv_total = np.zeros(shape)
    absorbed = np.zeros(shape)

    def collide(j: Array, active: Array, time: Array) -> None:
        """Impact of pair ``j`` (per sample) where ``active``; record the slot."""
        jj = j[None]
        m_r = np.take_along_axis(m, jj, 0)[0]
        m_f = np.take_along_axis(m, jj + 1, 0)[0]
        v_r = np.take_along_axis(v, jj, 0)[0]
        v_f = np.take_along_axis(v, jj + 1, 0)[0]
        # Samples without an impact collide at zero closing speed: no change, not recorded.
        k_pair = np.take_along_axis(k, jj, 0)[0]
        r = collinear.impact(m_r, v_r, m_f, np.where(active, v_f, v_r), k_pair)
        np.put_along_axis(v, jj, np.where(active, r.v1_after, v_r)[None], 0)
        np.put_along_axis(v, jj + 1, np.where(active, r.v2_after, v_f)[None], 0)
        loss = np.where(active, r.energy_loss, 0.0)
        e_rear = loss * np.take_along_axis(share_rear, jj, 0)[0]
        dvr, dvf = np.where(active, r.delta_v1, 0.0), np.where(active, r.delta_v2, 0.0)
        for idx, dv, e in ((jj, dvr, e_rear), (jj + 1, dvf, loss - e_rear)):
            np.put_along_axis(dv_total, idx, np.take_along_axis(dv_total, idx, 0) + np.abs(dv), 0)
            np.put_along_axis(absorbed, idx, np.take_along_axis(absorbed, idx, 0) + e, 0)
        closing = np.where(active, r.closing_speed, 0.0)
        safe = np.where(closing > 0, closing, 1.0)
        rec.add(
            active,
            np.where(active, j, -1),
            np.where(active, time, 0.0),
            closing,
            dvr,
            dvf,
            loss,
            e_rear,
            loss - e_rear,
            np.where(closing > 0, r.separation_speed / safe, 0.0),
        )

    kinematic = order is None or settle
    if order is not None:
        for pos, j in enumerate(order):
            if isinstance(j, bool) or not isinstance(j, int | np.integer) or not 0 <= j <= n - 2:
                raise InputError(f"order[{pos}]", j, f"pair indices 0 ... {n - 2}")
        for j in order:
            jj = np.full(sample, int(j), dtype=np.int64)
            closing = v[j] - v[j + 1]
            collide(jj, closing > tol, np.zeros(sample))
        gap = np.zeros((n - 1, *sample))
    else:
        g = check_nonnegative(0.0 if gaps is None else gaps, "gaps", "m")
        gap = np.array(_per_axis(g, n - 1, sample, "gaps"))
    if kinematic:
        time = np.zeros(sample)
        for count in range(max_impacts + 1):
            closing = v[:-1] - v[1:]
            approach = closing > tol
            tau = np.where(approach, gap / np.where(approach, closing, 1.0), np.inf)
            first = tau.min(axis=0)
            active = np.isfinite(first)
            if not np.any(active):
                break
            if count == max_impacts:
                raise ConvergenceError(
                    f"more than {max_impacts} impacts (vehicles keep catching up); raise "
                    "max_impacts or speed_tolerance"
                )
            # Simultaneous arrivals: the faster-closing pair first, then the rear-most.
            tie = approach & (tau <= first * (1 + 1e-12) + 1e-15)
            fastest = np.max(np.where(tie, closing, -np.inf), axis=0)
            j = np.argmax(tie & (closing >= fastest * (1 - 1e-12)), axis=0)
            dt = np.where(active, first, 0.0)
            gap = np.maximum(gap - closing * dt, 0.0)
            time = time + dt
            np.put_along_axis(
                gap,
                j[None],
                np.where(active, 0.0, np.take_along_axis(gap, j[None], 0)[0])[None],
                0,
            )
            collide(j, active, time)
    cols = rec.stack(sample)
    occurred, contact, times, closing_s, dvr_s, dvf_s, loss_s, er_s, ef_s, k_s = cols
    loss_total = np.sum(absorbed, axis=0)
    return ChainCollision(
        model="instantaneous",
        velocities_before=v0,
        velocities_after=v,
        delta_v=v - v0,
        delta_v_total=dv_total,
        energy_absorbed=absorbed,
        energy_share=_share(loss_total[None], absorbed),
        energy_loss=loss_total,
        impact_count=np.sum(occurred, axis=0).astype(np.int64),
        impact_occurred=occurred.astype(bool),
        impact_contact=contact.astype(np.int64),
        impact_time=times,
        impact_closing_speed=closing_s,
        impact_delta_v_rear=dvr_s,
        impact_delta_v_front=dvf_s,
        impact_energy_loss=loss_s,
        impact_energy_rear=er_s,
        impact_energy_front=ef_s,
        impact_restitution=k_s,
    )
