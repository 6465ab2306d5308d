"""Energy balance after the impact and speeds from the run-out (paper §11–12).

After separation each vehicle carries the kinetic energy, translational plus
rotational,

    E' = M/2 · (v'² + i² ω'²),

which the external resistances use up along its path to rest,
``E' = Σ ∫ W ds`` (paper §11). The paper recommends running the balance
*backward*: from the measured paths and rest positions to the speeds just
after the impact (§11), and it itemises the resistances of each vehicle
(§12): sideslip friction, rolling resistance, the friction work of the
tyres sweeping arcs while the vehicle yaws, lifting over a kerb, and so on.

The run-out is built from three modules, re-exported here:

- :mod:`crashrecon.core.friction` — friction laws: a constant μ, a table
  μ(v), the ASTM E1960 exponential, presets;
- :mod:`crashrecon.core.deceleration` — the deceleration laws
  ``a(v) = c + k·μ(v)``, their closed forms, speed quadrature and ODE
  integration (shared with :mod:`crashrecon.core.rail`);
- :mod:`crashrecon.core.runout_path` — path segments, the coefficients of
  their resistances and the itemised work (the model of a path segment is
  stated there).

This module holds the skid formulas, the kinetic energies and their
reconciliation, the run-out of a vehicle forward (:func:`runout_distance`)
and backward (:func:`speed_from_runout`), the time history
(:func:`integrate_runout`) and the root-finding inverses.

Adding the rotation item to the translational items follows the paper;
since the slip speed of a tyre is at most the c.g. speed plus ``|ω| r``, the
sum is an upper bound of the sliding work of a vehicle that translates and
yaws at once, so speeds from it lean high.

Units and signs
---------------
SI throughout: m, s, kg, N, J, rad. Headings follow ISO 8855 (yaw positive
counter-clockwise from the x axis). All closed forms broadcast over numpy
arrays; :class:`PathSegment` fields may be arrays (Monte Carlo draws).

References
----------
Source paper §11–13 (``docs/methods.md``). Brach, Brach & Mason,
*Vehicle Accident Analysis and Reconstruction Methods*, 3rd ed., SAE
(energy methods, drag factor, speed from skid marks). ASTM E1960, *Standard
Practice for Calculating International Friction Index of a Pavement
Surface* (the exponential fall of wet friction with slip speed used by
:class:`ExponentialFriction`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import check_nonnegative, check_positive
from crashrecon.core._inputs import Array
from crashrecon.core._inputs import finite as _finite
from crashrecon.core._inputs import fraction as _fraction
from crashrecon.core._inputs import length as _check_length
from crashrecon.core._inputs import nonnegative as _nonnegative
from crashrecon.core._inputs import positive as _positive
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.deceleration import (
    ROW_NODES,
    SHARED_NODES,
    LawProfile,
    LawTrajectory,
    ResistanceLaw,
    backward_runout,
    forward_runout,
    integrate_laws,
)
from crashrecon.core.friction import (
    KMH,
    ExponentialFriction,
    FrictionCurve,
    FrictionLike,
    ScaledFriction,
    _is_function,
    dry_asphalt,
    lubricated,
    wet_asphalt,
)
from crashrecon.core.runout_path import (
    PathSegment,
    RunoutWork,
    Surface,
    check_segments,
    itemise,
    laws_and_work,
    polyline_path,
    rotation_arc,
    runout_work,
    segment_between,
    tyre_sweep_radius,
    unit_law,
)
from crashrecon.errors import ConvergenceError, InputError, NoSolutionError

__all__ = [
    "KMH",
    "ROW_NODES",
    "SHARED_NODES",
    "CollisionEnergyBalance",
    "EnergyReconciliation",
    "ExponentialFriction",
    "FrictionCurve",
    "FrictionLike",
    "KineticEnergy",
    "LawProfile",
    "LawTrajectory",
    "PathSegment",
    "ResistanceLaw",
    "RunoutDistance",
    "RunoutSpeed",
    "RunoutTrajectory",
    "RunoutWork",
    "ScaledFriction",
    "Surface",
    "backward_runout",
    "collision_energy_balance",
    "dry_asphalt",
    "effective_drag_factor",
    "forward_runout",
    "friction_scale_for_distance",
    "integrate_laws",
    "integrate_runout",
    "kinetic_energy",
    "lubricated",
    "polyline_path",
    "post_impact_speed",
    "reconcile",
    "rotation_arc",
    "runout_distance",
    "runout_work",
    "segment_between",
    "skid_distance",
    "skid_drag_factor",
    "skid_speed",
    "speed_for_distance",
    "speed_from_runout",
    "tyre_sweep_radius",
    "wet_asphalt",
]


# --------------------------------------------------------------------------- closed forms
def effective_drag_factor(
    friction: ArrayLike,
    rolling_resistance: ArrayLike = 0.0,
    slip_angle: ArrayLike = 0.0,
    locked_fraction: ArrayLike = 0.0,
) -> Array:
    """Drag factor along the path of a sliding, partly braked vehicle.

    ``f = λ μ + (1 − λ)(μ |sin β| + μ_r |cos β|)`` (§12's decomposition into
    sideslip across the wheels and rolling along them; locked wheels slide
    against the motion).

    Parameters
    ----------
    friction
        Sliding friction μ (dimensionless, >= 0).
    rolling_resistance
        Rolling resistance coefficient μ_r (force per weight, >= 0;
        2.5 kp/t = 0.0025).
    slip_angle
        β, rad, between the c.g. path and the vehicle's longitudinal axis.
    locked_fraction
        λ in [0, 1]: share of the weight on locked wheels, or a braking
        efficiency (drag factor ``λ μ`` on a straight path).

    Returns
    -------
    Array
        Drag factor f (dimensionless): deceleration on the level is ``f g``.
    """
    mu = _nonnegative(friction, "friction")
    mur = _nonnegative(rolling_resistance, "rolling_resistance")
    beta = _finite(slip_angle, "slip_angle")
    lam = _fraction(locked_fraction, "locked_fraction")
    # the deceleration per g on the level of a segment without rotation
    base, gain = unit_law(mu, 1.0, rolling_resistance=mur, slip_angle=beta, locked_fraction=lam)
    return base + gain * mu


def _skid_deceleration(drag_factor: ArrayLike, grade: ArrayLike, gravity: float) -> Array:
    f = _nonnegative(drag_factor, "drag_factor")
    g = _finite(grade, "grade")
    # locked wheels (λ = 1): a = f g cos θ + g sin θ
    base, gain = unit_law(f, gravity, locked_fraction=1.0, grade=g)
    return base + gain * f


def skid_speed(
    distance: ArrayLike,
    drag_factor: ArrayLike,
    grade: ArrayLike = 0.0,
    end_speed: ArrayLike = 0.0,
    gravity: float = STANDARD_GRAVITY,
) -> Array:
    """Speed at the start of a skid of known length, m/s.

    ``v = sqrt(v_e² + 2 g s (f cos θ + sin θ))``, ``tan θ = grade``: the
    classic skid-to-stop speed ``sqrt(2 g s (μ ± G))`` (``v_e = 0``) in its
    exact form on a slope; for small grades ``f cos θ + sin θ ≈ f + G``.

    Parameters
    ----------
    distance
        Skid length along the road, m (>= 0).
    drag_factor
        Drag factor f: friction μ for four locked wheels on the level, or
        :func:`effective_drag_factor` (dimensionless, >= 0).
    grade
        Rise over run in the direction of travel (positive uphill,
        −0.06 = 6 % downhill).
    end_speed
        Speed where the marks end, m/s (0: skid to stop).
    gravity
        m/s².

    Returns
    -------
    Array
        m/s.

    Raises
    ------
    InputError
        Negative distance, drag factor or end speed.
    NoSolutionError
        A body could not come to rest on that slope (downgrade steeper than
        the drag factor, or no resistance at all), or the end speed cannot be
        reached.
    """
    s = _check_length(distance, "distance")
    ve = _nonnegative(end_speed, "end_speed", "m/s")
    a = _skid_deceleration(drag_factor, grade, gravity)
    if np.any((a <= 0) & (ve == 0) & (s > 0)):
        raise NoSolutionError(
            "the deceleration f·g·cos θ + g·sin θ is <= 0 (no resistance, or a downgrade steeper "
            "than the drag factor): a sliding body would never stop there"
        )
    v2 = ve**2 + 2.0 * a * s
    if np.any(v2 < 0):
        raise NoSolutionError("the end speed cannot be reached from rest on that downgrade")
    return np.sqrt(v2)


def skid_distance(
    speed: ArrayLike,
    drag_factor: ArrayLike,
    grade: ArrayLike = 0.0,
    end_speed: ArrayLike = 0.0,
    gravity: float = STANDARD_GRAVITY,
) -> Array:
    """Distance to slow from ``speed`` to ``end_speed``, m: ``(v² − v_e²)/(2 a)``.

    ``a = g (f cos θ + sin θ)``; see :func:`skid_speed` for the parameters.

    Raises
    ------
    NoSolutionError
        ``a <= 0`` (the body would never stop or slow down), or
        ``end_speed > speed``.
    """
    v = _nonnegative(speed, "speed", "m/s")
    ve = _nonnegative(end_speed, "end_speed", "m/s")
    a = _skid_deceleration(drag_factor, grade, gravity)
    if np.any((a <= 0) & (v > ve)):
        raise NoSolutionError(
            "the deceleration is <= 0 (no resistance, or a downgrade steeper than the drag "
            "factor): the body would never stop"
        )
    if np.any(ve > v):
        raise NoSolutionError("end_speed exceeds speed: a resisted body does not speed up")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(v > ve, (v**2 - ve**2) / (2.0 * np.where(a > 0, a, 1.0)), 0.0)


def skid_drag_factor(
    speed: ArrayLike,
    distance: ArrayLike,
    grade: ArrayLike = 0.0,
    end_speed: ArrayLike = 0.0,
    gravity: float = STANDARD_GRAVITY,
) -> Array:
    """Drag factor needed to slow from ``speed`` to ``end_speed`` within ``distance``.

    ``f = ((v² − v_e²)/(2 g s) − sin θ)/cos θ`` (dimensionless). A negative
    result means the slope alone brakes more than that.

    Raises
    ------
    InputError
        Distance not > 0.
    """
    v = _nonnegative(speed, "speed", "m/s")
    ve = _nonnegative(end_speed, "end_speed", "m/s")
    s = _positive(distance, "distance", "m")
    g = _finite(grade, "grade")
    base, gain = unit_law(np.zeros(()), gravity, locked_fraction=1.0, grade=g)  # g sin θ, g cos θ
    return ((v**2 - ve**2) / (2.0 * s) - base) / gain


# --------------------------------------------------------------------------- energies
@dataclass(frozen=True)
class KineticEnergy(Result):
    """Kinetic energy of a vehicle, J.

    Attributes
    ----------
    translational
        ``M v²/2``, J.
    rotational
        ``M i² ω²/2``, J.
    total
        Sum, J.
    """

    translational: Array
    rotational: Array
    total: Array


def kinetic_energy(
    mass: ArrayLike,
    speed: ArrayLike,
    yaw_rate: ArrayLike = 0.0,
    radius_of_gyration: ArrayLike = 0.0,
) -> KineticEnergy:
    """Kinetic energy ``E = M/2 (v² + i² ω²)`` (paper §1, §11).

    Parameters
    ----------
    mass
        M, kg.
    speed
        Speed of the c.g., m/s (for velocity components give their
        ``hypot``; the sign is irrelevant).
    yaw_rate
        ω, rad/s.
    radius_of_gyration
        i, m, about the vertical axis through the c.g. (``J = M i²``).

    Returns
    -------
    KineticEnergy
    """
    m = _positive(mass, "mass", "kg")
    v = _finite(speed, "speed")
    w = _finite(yaw_rate, "yaw_rate")
    i = _nonnegative(radius_of_gyration, "radius_of_gyration", "m")
    trans = 0.5 * m * v**2
    rot = 0.5 * m * i**2 * w**2
    return KineticEnergy(translational=trans, rotational=rot, total=trans + rot)


def post_impact_speed(
    work: ArrayLike,
    mass: ArrayLike,
    yaw_rate: ArrayLike = 0.0,
    radius_of_gyration: ArrayLike = 0.0,
) -> Array:
    """Speed just after the impact from the run-out work, m/s.

    ``v' = sqrt(2 W / M − i² ω'²)``: the energy balance ``E' = Σ W`` solved
    for the translational speed when the yaw rate is known (§11).

    Raises
    ------
    NoSolutionError
        The rotational energy alone exceeds the work.
    """
    w = _nonnegative(work, "work", "J")
    m = _positive(mass, "mass", "kg")
    om = _finite(yaw_rate, "yaw_rate")
    i = _nonnegative(radius_of_gyration, "radius_of_gyration", "m")
    v2 = 2.0 * w / m - i**2 * om**2
    if np.any(v2 < 0):
        raise NoSolutionError(
            "the rotational energy M i² ω²/2 exceeds the run-out work: yaw rate or radius of "
            "gyration too large for the measured run-out"
        )
    return np.sqrt(v2)


@dataclass(frozen=True)
class EnergyReconciliation(Result):
    """Impact-derived against run-out-derived energy of one vehicle.

    Attributes
    ----------
    impact_energy
        Kinetic energy just after the impact from the impact analysis, J.
    runout_energy
        Work of the resistances along the run-out, J.
    difference
        ``runout_energy − impact_energy``, J.
    relative_difference
        ``difference / impact_energy`` (dimensionless; 0.02 = 2 %).
    """

    impact_energy: Array
    runout_energy: Array
    difference: Array
    relative_difference: Array

    field_kinds = MappingProxyType(
        {
            "impact_energy": "energy",
            "runout_energy": "energy",
            "difference": "energy",
            "relative_difference": "dimensionless",
        }
    )


def reconcile(impact_energy: ArrayLike, runout_energy: ArrayLike) -> EnergyReconciliation:
    """Compare a vehicle's post-impact energy with its run-out work (§12).

    The paper finds ~2 % disagreement for car 1 of §12 and calls the
    agreement a confirmation of both analyses.

    Parameters
    ----------
    impact_energy
        J (> 0).
    runout_energy
        J (>= 0), e.g. ``runout_work(...).total``.
    """
    e = _positive(impact_energy, "impact_energy", "J")
    w = _nonnegative(runout_energy, "runout_energy", "J")
    difference = w - e
    return EnergyReconciliation(
        impact_energy=e,
        runout_energy=w,
        difference=difference,
        relative_difference=difference / e,
    )


@dataclass(frozen=True)
class CollisionEnergyBalance(Result):
    """Energy balance of a whole collision (§11–12), J.

    Attributes
    ----------
    initial_energy
        Kinetic energy of all vehicles before the impact, J.
    post_impact_energy
        Sum over vehicles of the kinetic energy just after the impact, J.
    deformation_energy
        ``initial − post_impact``: dissipated in the impact (deformation,
        and the elastic part not returned), J.
    runout_energy
        Sum over vehicles of the run-out work, J.
    deformation_energy_from_runout
        ``initial − runout``: the same estimate with the run-out energies, J.
    vehicles
        Per vehicle, in the order given: impact against run-out energy.
    """

    field_kinds = MappingProxyType(
        dict.fromkeys(
            (
                "initial_energy",
                "post_impact_energy",
                "deformation_energy",
                "runout_energy",
                "deformation_energy_from_runout",
            ),
            "energy",
        )
    )

    initial_energy: Array
    post_impact_energy: Array
    deformation_energy: Array
    runout_energy: Array
    deformation_energy_from_runout: Array
    vehicles: tuple[EnergyReconciliation, ...]


def collision_energy_balance(
    initial_energy: ArrayLike,
    post_impact_energies: Sequence[ArrayLike],
    runout_energies: Sequence[ArrayLike],
) -> CollisionEnergyBalance:
    """Initial energy = deformation energy + post-impact energy (§11).

    Parameters
    ----------
    initial_energy
        Total kinetic energy before the impact, J (e.g. the sum of
        :func:`kinetic_energy` totals).
    post_impact_energies
        Per vehicle, kinetic energy just after the impact from the impact
        analysis, J.
    runout_energies
        Per vehicle (same order), the run-out work, J.

    Raises
    ------
    InputError
        The two sequences differ in length or are empty.
    NoSolutionError
        The post-impact energies exceed the initial energy (the impact would
        create energy).
    """
    e0 = _nonnegative(initial_energy, "initial_energy", "J")
    if len(post_impact_energies) != len(runout_energies) or not post_impact_energies:
        raise InputError(
            "runout_energies",
            f"{len(runout_energies)} values for {len(post_impact_energies)} vehicles",
            reason="give one post-impact energy and one run-out energy per vehicle",
        )
    vehicles = tuple(
        reconcile(e, w) for e, w in zip(post_impact_energies, runout_energies, strict=True)
    )
    return _collision_balance(e0, vehicles)


def _collision_balance(
    e0: Array, vehicles: tuple[EnergyReconciliation, ...]
) -> CollisionEnergyBalance:
    """:func:`collision_energy_balance` from the checked initial energy and reconciliations."""
    post = sum(r.impact_energy for r in vehicles)
    run = sum(r.runout_energy for r in vehicles)
    if np.any(post > e0 * (1 + 1e-12)):
        raise NoSolutionError(
            "the post-impact kinetic energies exceed the initial kinetic energy: the impact "
            "would create energy; check the velocities after the impact"
        )
    return CollisionEnergyBalance(
        initial_energy=e0,
        post_impact_energy=np.asarray(post, dtype=float),
        deformation_energy=e0 - post,
        runout_energy=np.asarray(run, dtype=float),
        deformation_energy_from_runout=e0 - run,
        vehicles=vehicles,
    )


# --------------------------------------------------------------------------- rotation geometry


# --------------------------------------------------------------------------- vehicle run-outs
def _laws(
    segs: tuple[PathSegment, ...], m: Array, gravity: float
) -> tuple[list[ResistanceLaw], list[ResistanceLaw]]:
    """The laws of the path (backward) and of the path with its last surface continued
    (forward), from one evaluation of each segment's coefficients."""
    pairs = [s.laws(m, gravity) for s in segs]
    path = [law for law, _ in pairs]
    return path, [*path, pairs[-1][1]]


def _constant_friction(segs: tuple[PathSegment, ...]) -> bool:
    return not any(_is_function(s.friction) for s in segs)


def _forward_laws(segs: tuple[PathSegment, ...], m: Array, gravity: float) -> list[ResistanceLaw]:
    return _laws(segs, m, gravity)[1]


def _energy_speed(v: Array, yaw_rate: ArrayLike, radius_of_gyration: ArrayLike) -> Array:
    w = _finite(yaw_rate, "yaw_rate")
    i = _nonnegative(radius_of_gyration, "radius_of_gyration", "m")
    return np.sqrt(v**2 + i**2 * w**2)


@dataclass(frozen=True)
class RunoutDistance(Result):
    """Forward run-out of a vehicle from its speed just after the impact (SI).

    Attributes
    ----------
    distance
        Distance along the path to rest, m.
    time
        Time to rest, s (with yaw, for the energy-equivalent speed).
    beyond_path
        True where the vehicle came to rest beyond the given path (the last
        segment's surface was continued without rotation or kerb).
    stop_segment
        Index of the segment on which it came to rest (``len(segments)``
        beyond the path).
    work
        Itemised work of the resistances, J (its total equals the initial
        kinetic energy).
    """

    distance: Array
    time: Array
    beyond_path: Array
    stop_segment: NDArray[np.int64]
    work: RunoutWork


def runout_distance(
    initial_speed: ArrayLike,
    mass: ArrayLike,
    segments: Sequence[PathSegment] | PathSegment,
    *,
    yaw_rate: ArrayLike = 0.0,
    radius_of_gyration: ArrayLike = 0.0,
    gravity: float = STANDARD_GRAVITY,
) -> RunoutDistance:
    """Forward check: how far a vehicle runs out from its post-impact motion.

    The kinetic energy ``M/2 (v'² + i² ω'²)`` is run through the segments'
    resistances (module docstring) until it is used up; past the end of the
    given path the last surface continues. Vectorised (see
    :func:`forward_runout`).

    Parameters
    ----------
    initial_speed
        c.g. speed just after the impact, m/s.
    mass
        kg.
    segments
        Path segments in order.
    yaw_rate, radius_of_gyration
        ω' (rad/s) and i (m): the rotational energy is added to the
        translational (the paper's balance of totals, §12).
    gravity
        m/s².

    Returns
    -------
    RunoutDistance
    """
    m = _positive(mass, "mass", "kg")
    segs = check_segments(segments)
    v = _nonnegative(initial_speed, "initial_speed", "m/s")
    ve = _energy_speed(v, yaw_rate, radius_of_gyration)
    prof = forward_runout(ve, _forward_laws(segs, m, gravity))
    ext = (*segs, segs[-1].extension())
    work = itemise(ext, m, gravity, prof.distances, prof.friction_distances, prof.entry_losses)
    return RunoutDistance(
        distance=prof.distance,
        time=prof.time,
        beyond_path=prof.stop_index == len(segs),
        stop_segment=prof.stop_index,
        work=work,
    )


@dataclass(frozen=True)
class RunoutSpeed(Result):
    """Backward analysis: speed just after the impact from the run-out (SI).

    Attributes
    ----------
    initial_speed
        Translational c.g. speed where the path starts, m/s.
    energy
        Kinetic energy there, J (translational plus rotational).
    entry_speeds
        Energy-equivalent speed arriving at the start of each segment, m/s.
    time
        Duration of the run-out, s.
    work
        Itemised work of the resistances, J.
    round_trip_distance
        With ``round_trip=True``: the distance the forward run-out
        (:func:`runout_distance`) from this energy covers on the same path (its
        last surface continued to rest), m. Where the path ends at rest
        (``end_speed = 0``) it equals the path's length ``Σ L`` when the two
        integrations agree: a check of the backward solution, not a second
        result; with ``end_speed > 0`` it is longer. Else ``None``.
    """

    initial_speed: Array
    energy: Array
    entry_speeds: tuple[Array, ...]
    time: Array
    work: RunoutWork
    round_trip_distance: Array | None = None


def speed_from_runout(
    mass: ArrayLike,
    segments: Sequence[PathSegment] | PathSegment,
    *,
    end_speed: ArrayLike = 0.0,
    yaw_rate: ArrayLike = 0.0,
    radius_of_gyration: ArrayLike = 0.0,
    gravity: float = STANDARD_GRAVITY,
    round_trip: bool = False,
) -> RunoutSpeed:
    """Backward analysis (§11): the speed just after the impact from the path to rest.

    With constant friction this is ``E' = Σ W`` solved for the speed; with a
    speed-dependent friction the stepwise integration, backward from rest
    (see :func:`backward_runout`). With a skid that ends at a known speed,
    give ``end_speed``. Vectorised.

    Parameters
    ----------
    mass
        kg.
    segments
        Path segments in order; the vehicle is at rest (or at ``end_speed``)
        where the last ends.
    end_speed
        m/s at the end of the path.
    yaw_rate, radius_of_gyration
        ω' (rad/s) and i (m) just after the impact: the rotational energy is
        taken out of the balance before the translational speed is solved.
    gravity
        m/s².
    round_trip
        Also run the forward run-out from the result (its speed and the yaw
        energy, as :func:`runout_distance` does) over the same path and its
        last surface continued, into ``round_trip_distance``.

    Raises
    ------
    NoSolutionError
        The vehicle could not have come to rest there, or its rotational
        energy alone exceeds the work; with ``round_trip``, the errors of
        :func:`runout_distance` from that energy.
    """
    m = _positive(mass, "mass", "kg")
    segs = check_segments(segments)
    speed, forward = _backward(m, segs, end_speed, yaw_rate, radius_of_gyration, gravity)
    if not round_trip:
        return speed
    # from the result's speed and yaw as runout_distance starts (the rotational share
    # runs out as well): the same round-off, so a path whose continued surface cannot
    # stop the body fails or passes in both alike (not by an ulp of sqrt(2E/M))
    start = _energy_speed(speed.initial_speed, yaw_rate, radius_of_gyration)
    trip = forward_runout(start, forward).distance
    return replace(speed, round_trip_distance=trip)


def _backward(
    m: Array,
    segs: tuple[PathSegment, ...],
    end_speed: ArrayLike,
    yaw_rate: ArrayLike,
    radius_of_gyration: ArrayLike,
    gravity: float,
) -> tuple[RunoutSpeed, list[ResistanceLaw]]:
    """:func:`speed_from_runout` from the checked mass and segments; and the laws of the
    forward run-out (the path and its last surface continued)."""
    if _constant_friction(segs):
        # every segment is traversed in full: its work is runout_work's, from the same pass
        pairs, work = laws_and_work(segs, m, gravity, end_speed, yaw_rate, radius_of_gyration)
        prof = backward_runout([law for law, _ in pairs], end_speed)
    else:
        pairs = [s.laws(m, gravity) for s in segs]
        prof = backward_runout([law for law, _ in pairs], end_speed)
        work = itemise(
            segs, m, gravity, prof.distances, prof.friction_distances, prof.entry_losses
        )
    energy = 0.5 * m * prof.initial_speed**2
    w = _finite(yaw_rate, "yaw_rate")
    i = _nonnegative(radius_of_gyration, "radius_of_gyration", "m")
    v2 = prof.initial_speed**2 - i**2 * w**2
    if np.any(v2 < 0):
        raise NoSolutionError(
            "the rotational energy M i² ω²/2 exceeds the run-out energy: yaw rate or radius of "
            "gyration too large for the measured run-out"
        )
    speed = RunoutSpeed(
        initial_speed=np.sqrt(v2),
        energy=energy,
        entry_speeds=prof.entry_speeds,
        time=prof.time,
        work=work,
    )
    return speed, [*(law for law, _ in pairs), pairs[-1][1]]


@dataclass(frozen=True)
class RunoutTrajectory(Result):
    """Speed against distance and time of a scalar run-out (SI).

    Attributes
    ----------
    time, distance, speed
        The history (s, m, m/s).
    stop_distance, stop_time
        Distance (m) and time (s) to rest.
    beyond_path
        True if it came to rest beyond the given path.
    work
        Itemised work, J.
    """

    time: Array
    distance: Array
    speed: Array
    stop_distance: float
    stop_time: float
    beyond_path: bool
    work: RunoutWork


def integrate_runout(
    initial_speed: float,
    mass: float,
    segments: Sequence[PathSegment] | PathSegment,
    *,
    yaw_rate: float = 0.0,
    radius_of_gyration: float = 0.0,
    gravity: float = STANDARD_GRAVITY,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> RunoutTrajectory:
    """Stepwise (ODE) run-out of one vehicle: the independent check of the quadrature.

    Same model as :func:`runout_distance`, integrated in time by
    :func:`integrate_laws`; returns the speed–distance history for figures.
    """
    m = _positive(mass, "mass", "kg")
    segs = check_segments(segments)
    v = _nonnegative(initial_speed, "initial_speed", "m/s")
    ve = float(_energy_speed(v, yaw_rate, radius_of_gyration))
    tr = integrate_laws(ve, _forward_laws(segs, m, gravity), rtol=rtol, atol=atol)
    ext = (*segs, segs[-1].extension())
    work = itemise(
        ext,
        m,
        gravity,
        [np.asarray(x) for x in tr.distances],
        [np.asarray(x) for x in tr.friction_distances],
        [np.asarray(x) for x in tr.entry_losses],
    )
    return RunoutTrajectory(
        time=tr.time,
        distance=tr.distance,
        speed=tr.speed,
        stop_distance=tr.stop_distance,
        stop_time=tr.stop_time,
        beyond_path=tr.stop_index == len(segs),
        work=work,
    )


def _scalar(value: ArrayLike, name: str, check: Callable[..., Array], *args: Any) -> float:
    arr = check(value, name, *args)
    if arr.ndim:
        raise InputError(name, "an array", reason="this root-finding inverse is scalar")
    return float(arr)


def speed_for_distance(
    distance: float,
    mass: float,
    segments: Sequence[PathSegment] | PathSegment,
    *,
    gravity: float = STANDARD_GRAVITY,
    xtol: float = 1e-6,
) -> float:
    """Initial speed whose stepwise run-out ends at ``distance``, m/s (brentq).

    Root of ``integrate_runout(v).stop_distance − distance``; the path
    beyond the segments continues the last surface. Agrees with
    :func:`speed_from_runout` (a quadrature) when ``distance`` is the path
    length: the two are independent checks of each other.

    Parameters
    ----------
    distance
        Measured distance to rest along the path, m (>= 0).
    xtol
        Absolute tolerance on the speed, m/s (default 1e-6, well inside the
        0.01 m/s a reconstruction needs).
    """
    d = _scalar(distance, "distance", _check_length)
    m = _scalar(mass, "mass", check_positive, "kg")
    segs = check_segments(segments)

    def miss(v: float) -> float:
        return integrate_runout(v, m, segs, gravity=gravity).stop_distance - d

    if d == 0:
        return 0.0
    hi = max(1.0, math.sqrt(2.0 * STANDARD_GRAVITY * d))
    for _ in range(60):
        if miss(hi) > 0:
            break
        hi *= 2.0
    else:  # pragma: no cover
        raise ConvergenceError("could not bracket the initial speed")
    from scipy.optimize import brentq  # here: scipy.optimize takes ~0.3 s to import

    return float(brentq(miss, 0.0, hi, xtol=xtol, rtol=1e-12))


def friction_scale_for_distance(
    initial_speed: float,
    distance: float,
    mass: float,
    segments: Sequence[PathSegment] | PathSegment,
    *,
    gravity: float = STANDARD_GRAVITY,
    xtol: float = 1e-9,
) -> float:
    """Factor on every segment's sliding friction that stops the vehicle at ``distance``.

    The inverse "which resistance would this speed require" (brentq on the
    stepwise run-out): multiply each μ (or μ(v) curve, keeping its shape) by
    the returned factor.

    Raises
    ------
    NoSolutionError
        The other resistances alone stop the vehicle before ``distance``
        (no non-negative factor fits).
    """
    v = _scalar(initial_speed, "initial_speed", check_nonnegative, "m/s")
    d = _scalar(distance, "distance", check_positive, "m")
    m = _scalar(mass, "mass", check_positive, "kg")
    segs = check_segments(segments)

    def miss(c: float) -> float:
        scaled = [s.scaled_friction(c) for s in segs]
        try:
            return integrate_runout(v, m, scaled, gravity=gravity).stop_distance - d
        except NoSolutionError:
            return 1e30  # no stop at all: far too little resistance (finite for brentq)

    if miss(0.0) <= 0:
        raise NoSolutionError(
            "even without sliding friction the other resistances stop the vehicle before the "
            "given distance: no friction level fits"
        )
    hi = 1.0
    for _ in range(80):
        if miss(hi) < 0:
            break
        hi *= 2.0
    else:  # pragma: no cover
        raise ConvergenceError("could not bracket the friction factor")
    from scipy.optimize import brentq  # here: scipy.optimize takes ~0.3 s to import

    return float(brentq(miss, 0.0, hi, xtol=xtol, rtol=1e-12))
