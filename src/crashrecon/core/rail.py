"""Constrained collision: a train on rails strikes a crossing vehicle (paper §13).

A body constrained to a line (the train on its rails, mass ``m₂``, speed
``v₂`` along the rails) meets a free body (a bus, ``m₁``, ``v₁``) whose path
makes the angle ``α`` with the train's (``crossing_angle``; 125° in §13).
Only momentum *along the rails* is conserved: the rails take the impulse
across them (through the locomotive's wheels), which stops the vehicle's
cross-track motion. The paper's vector diagram (Fig. 13) projects the
momentum sum onto the rails:

    (m₁ + m₂) u' = m₂ v₂ + m₁ v₁ cos α      (§13: cos 125° = −sin 35°)

Restitution
-----------
Here ``restitution`` k acts along the rails only, the one direction in
which the train can move: the restitution impulse along the rails is k
times the compression impulse (Poisson, as in ``collinear``), so the
vehicle leaves ahead of the train with ``v₁' − v₂' = k (v₂ − v₁ cos α)``.
Across the rails the vehicle's velocity component is destroyed in every
case (it is carried on the locomotive front). k = 0 is the paper's
"completely inelastic" impact. With k > 0 the heavy train accelerates the
light vehicle (the paper's first criticism); because the train decelerates
far less than the sliding vehicle it catches it again within a short
distance, so the joined run-out is still started, to first order, from the
momentum-conserving common velocity ``u'`` (the energy of the re-contacts is
not modelled).

Run-out of the joined masses
----------------------------
The joined masses (inertia ``m₁ + m₂``; ``m₂`` includes the rotating parts)
are stopped over the distance ``s`` by

- the train's rolling resistance ``μ_r W_t cos θ`` (2.5 kp per tonne of
  weight: ``μ_r = 0.0025``),
- the grade ``W sin θ`` (``tan θ = grade``; negative = downhill, a driving
  force),
- fixed drags (machinery hanging down and dragging, 400 kp in §13),
- the sliding resistance of the vehicle's underside on the rails,
  ``μ(v) · N₁``, ``N₁ = f · m₁ g cos θ`` (its wheels hang free).

Which weight the paper uses: its 368 kp of rolling resistance is
2.5 kp/t × 147.1 t and its 880 kp of grade force is 6 ‰ × 147.1 t, the
weight ``m₂ g`` of the train's *inertial* mass 15 000 kp·s²/m (which already
contains the rotating-mass allowance, so it slightly over-states the real
weight), and the bus's own weight is left out of the grade term. Here
``train_weight_mass`` (default ``train_mass``, the paper's reading) sets the
weight for rolling and grade, and ``grade_on_vehicle`` (default True, the
physics) adds the vehicle's weight to the grade; set it False to reproduce
the paper's −880 kp.

References
----------
Source paper §13 (``docs/methods.md``), Figs. 13–14.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core import collinear
from crashrecon.core._checks import (
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
)
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.deceleration import (
    ResistanceLaw,
    backward_runout,
    forward_runout,
    integrate_laws,
)
from crashrecon.core.friction import FrictionLike
from crashrecon.errors import ConvergenceError, InputError, NoSolutionError

__all__ = [
    "CrossingImpact",
    "RailEnergyBalance",
    "RailFrictionScale",
    "RailResistances",
    "RailRunout",
    "RailSpeed",
    "RailTrajectory",
    "crossing_impact",
    "friction_scale_for_train_speed",
    "integrate_rail_runout",
    "rail_law",
    "rail_runout",
    "required_sliding_resistance",
    "train_speed_for_distance",
    "train_speed_from_common_velocity",
    "train_speed_from_sliding_resistance",
]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------- impact
@dataclass(frozen=True)
class CrossingImpact(Result):
    """Impact of a train on a crossing vehicle, along the rails (SI).

    Velocities are along the rails, positive in the train's direction.

    Attributes
    ----------
    common_velocity
        u', velocity of both at maximum compression (= after a completely
        inelastic impact), m/s.
    train_velocity_after, vehicle_velocity_after
        After separation, m/s (equal to ``common_velocity`` for k = 0).
    vehicle_velocity_along_rails
        ``v₁ cos α`` before the impact, m/s.
    vehicle_velocity_across_rails
        ``v₁ sin α`` before the impact, m/s (destroyed by the impact).
    closing_speed
        ``v₂ − v₁ cos α``, m/s.
    impulse_along_rails
        Impulse on the vehicle along the rails, N·s (on the train opposite).
    lateral_impulse
        Impulse across the rails on the vehicle, ``−m₁ v₁ sin α``, N·s,
        reacted by the track through the train.
    energy_loss
        Kinetic energy dissipated, J, including the vehicle's cross-track
        kinetic energy.
    restitution
        k used (along the rails).
    """

    common_velocity: Array
    train_velocity_after: Array
    vehicle_velocity_after: Array
    vehicle_velocity_along_rails: Array
    vehicle_velocity_across_rails: Array
    closing_speed: Array
    impulse_along_rails: Array
    lateral_impulse: Array
    energy_loss: Array
    restitution: Array

    field_kinds = MappingProxyType(
        {
            "vehicle_velocity_along_rails": "speed",
            "vehicle_velocity_across_rails": "speed",
            "impulse_along_rails": "impulse",
            "restitution": "dimensionless",
        }
    )


def _angle(crossing_angle: ArrayLike) -> Array:
    return check_in_range(crossing_angle, "crossing_angle", 0.0, math.pi)


def crossing_impact(
    train_mass: ArrayLike,
    train_speed: ArrayLike,
    vehicle_mass: ArrayLike,
    vehicle_speed: ArrayLike,
    crossing_angle: ArrayLike,
    restitution: ArrayLike = 0.0,
) -> CrossingImpact:
    """Impact of a train (constrained to its rails) on a crossing vehicle (§13).

    ``(m₁ + m₂) u' = m₂ v₂ + m₁ v₁ cos α``; with restitution k along the
    rails, ``v₂' = u' − k m₁/(m₁ + m₂)·(v₂ − v₁ cos α)`` and
    ``v₁' = u' + k m₂/(m₁ + m₂)·(v₂ − v₁ cos α)`` (see the module docstring).

    Parameters
    ----------
    train_mass
        m₂, kg, including the rotating-mass allowance.
    train_speed
        v₂, m/s (>= 0) along the rails.
    vehicle_mass
        m₁, kg.
    vehicle_speed
        v₁, m/s (>= 0).
    crossing_angle
        α, rad in [0, π], between the train's and the vehicle's velocities
        (125° in §13: the vehicle moves against the train at ``v₁ sin 35°``
        along the rails).
    restitution
        k in [0, 1] along the rails.

    Returns
    -------
    CrossingImpact

    Raises
    ------
    InputError
        Bad masses, speeds or angle, or a vehicle that moves along the rails
        faster than the train (the train does not strike it).
    """
    m2 = check_positive(train_mass, "train_mass", "kg")
    v2 = check_nonnegative(train_speed, "train_speed", "m/s")
    m1 = check_positive(vehicle_mass, "vehicle_mass", "kg")
    v1 = check_nonnegative(vehicle_speed, "vehicle_speed", "m/s")
    alpha = _angle(crossing_angle)
    k = check_in_range(restitution, "restitution", 0.0, 1.0)
    along = v1 * np.cos(alpha)
    across = v1 * np.sin(alpha)
    # cos(π/2) is 6e-17, not 0: forgive round-off before deciding who catches whom
    along = np.where(np.abs(along - v2) <= 1e-12 * (v1 + v2), np.minimum(along, v2), along)
    if np.any(along > v2):
        raise InputError(
            "vehicle_speed",
            f"{float(np.max(along)):g} m/s along the rails",
            reason="exceeds the train speed: the train does not catch the vehicle",
        )
    r = collinear.impact(m2, v2, m1, along, k)
    return CrossingImpact(
        common_velocity=r.common_velocity,
        train_velocity_after=r.v1_after,
        vehicle_velocity_after=r.v2_after,
        vehicle_velocity_along_rails=along,
        vehicle_velocity_across_rails=across,
        closing_speed=r.closing_speed,
        impulse_along_rails=r.compression_impulse + r.restitution_impulse,
        lateral_impulse=-m1 * across,
        energy_loss=r.energy_loss + 0.5 * m1 * across**2,
        restitution=k,
    )


def train_speed_from_common_velocity(
    common_velocity: ArrayLike,
    train_mass: ArrayLike,
    vehicle_mass: ArrayLike,
    vehicle_speed: ArrayLike,
    crossing_angle: ArrayLike,
) -> Array:
    """Train speed before the impact from the joined masses' velocity, m/s.

    ``v₂ = ((m₁ + m₂) u' − m₁ v₁ cos α) / m₂`` (inverse of the momentum
    balance along the rails, valid for any restitution).
    """
    u = check_nonnegative(common_velocity, "common_velocity", "m/s")
    m2 = check_positive(train_mass, "train_mass", "kg")
    m1 = check_positive(vehicle_mass, "vehicle_mass", "kg")
    v1 = check_nonnegative(vehicle_speed, "vehicle_speed", "m/s")
    alpha = _angle(crossing_angle)
    return ((m1 + m2) * u - m1 * v1 * np.cos(alpha)) / m2


# --------------------------------------------------------------------------- resistances
@dataclass(frozen=True, eq=False)
class RailResistances:
    """Known resistances of the joined train and vehicle on the rails (SI).

    Attributes
    ----------
    train_mass
        m₂, kg: inertial mass including the rotating-mass allowance.
    vehicle_mass
        m₁, kg.
    train_rolling_resistance
        μ_r, force per weight (2.5 kp/t = 0.0025).
    grade
        Rise over run in the direction of travel (−0.006: 6 ‰ downhill).
    drag_force
        Fixed drag (parts dragging on the track), N (>= 0).
    train_weight_mass
        Mass whose weight carries the rolling resistance and the grade
        force, kg; default ``train_mass`` (the paper's 368 and 880 kp).
    grade_on_vehicle
        Whether the vehicle's weight is on the grade too (True: physics;
        False: the paper).
    vehicle_load_fraction
        Share of the vehicle's weight carried by its sliding underside
        (default 1: the wheels hang free, §13).
    gravity
        m/s².
    """

    train_mass: ArrayLike
    vehicle_mass: ArrayLike
    train_rolling_resistance: ArrayLike = 0.0
    grade: ArrayLike = 0.0
    drag_force: ArrayLike = 0.0
    train_weight_mass: ArrayLike | None = None
    grade_on_vehicle: bool = True
    vehicle_load_fraction: ArrayLike = 1.0
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        check_positive(self.train_mass, "train_mass", "kg")
        check_positive(self.vehicle_mass, "vehicle_mass", "kg")
        check_nonnegative(self.train_rolling_resistance, "train_rolling_resistance")
        check_finite(self.grade, "grade")
        check_nonnegative(self.drag_force, "drag_force", "N")
        if self.train_weight_mass is not None:
            check_positive(self.train_weight_mass, "train_weight_mass", "kg")
        check_in_range(self.vehicle_load_fraction, "vehicle_load_fraction", 0.0, 1.0)
        check_positive(self.gravity, "gravity", "m/s²")

    def _trig(self) -> tuple[Array, Array]:
        g = np.asarray(self.grade, dtype=float)
        sec = np.sqrt(1.0 + g**2)
        return 1.0 / sec, g / sec

    @property
    def total_mass(self) -> Array:
        """``m₁ + m₂``, kg."""
        return np.asarray(self.train_mass, dtype=float) + np.asarray(
            self.vehicle_mass, dtype=float
        )

    @property
    def _weight_mass(self) -> Array:
        return np.asarray(
            self.train_mass if self.train_weight_mass is None else self.train_weight_mass,
            dtype=float,
        )

    @property
    def rolling_force(self) -> Array:
        """Train rolling resistance ``μ_r W_t cos θ``, N."""
        cos_t, _ = self._trig()
        return np.asarray(self.train_rolling_resistance) * self._weight_mass * self.gravity * cos_t

    @property
    def grade_force(self) -> Array:
        """Resisting force of the grade, N (negative downhill: it drives)."""
        _, sin_t = self._trig()
        mass = self._weight_mass + (
            np.asarray(self.vehicle_mass, dtype=float) if self.grade_on_vehicle else 0.0
        )
        return mass * self.gravity * sin_t

    @property
    def known_force(self) -> Array:
        """Rolling + grade + drag, N (everything but the vehicle's sliding)."""
        return self.rolling_force + self.grade_force + np.asarray(self.drag_force, dtype=float)

    @property
    def vehicle_normal_force(self) -> Array:
        """Normal force under the sliding vehicle, N: ``f m₁ g cos θ``."""
        cos_t, _ = self._trig()
        return (
            np.asarray(self.vehicle_load_fraction)
            * np.asarray(self.vehicle_mass)
            * self.gravity
            * cos_t
        )


def _resistances(resistances: RailResistances) -> RailResistances:
    if not isinstance(resistances, RailResistances):
        raise InputError(
            "resistances", type(resistances).__name__, reason="is not a RailResistances"
        )
    return resistances


# --------------------------------------------------------------------------- constant forces
@dataclass(frozen=True)
class RailEnergyBalance(Result):
    """The paper's first cut (§13): all forces constant over the distance (SI).

    Attributes
    ----------
    common_velocity
        u' of the joined masses just after the impact, m/s.
    distance
        s, run-out along the rails, m.
    kinetic_energy
        ``(m₁ + m₂) u'²/2``, J: the rectangle of Fig. 14.
    mean_deceleration
        Path-mean deceleration ``u'²/(2 s)``, m/s².
    mean_resisting_force
        ``(m₁ + m₂) · mean_deceleration``, N.
    rolling_force, grade_force, drag_force
        The known forces, N (grade negative downhill).
    sliding_resistance
        Path-mean sliding resistance of the vehicle on the rails that the
        balance requires, N.
    sliding_friction
        That resistance over the vehicle's normal force (mean μ).
    """

    common_velocity: Array
    distance: Array
    kinetic_energy: Array
    mean_deceleration: Array
    mean_resisting_force: Array
    rolling_force: Array
    grade_force: Array
    drag_force: Array
    sliding_resistance: Array
    sliding_friction: Array

    field_kinds = MappingProxyType(
        {"sliding_resistance": "force", "sliding_friction": "dimensionless"}
    )


def required_sliding_resistance(
    common_velocity: ArrayLike, distance: ArrayLike, resistances: RailResistances
) -> RailEnergyBalance:
    """Sliding resistance the joined masses need to stop within ``distance`` (§13).

    ``b_m = u'²/(2 s)``, ``P_m = (m₁ + m₂) b_m``, and the vehicle's sliding
    resistance is what is left after the known forces:
    ``F = P_m − rolling − grade − drag``. With the run-out ``s`` fixed, a
    larger resistance means a larger ``u'`` and so a faster train: the train
    was within a speed limit if the true (path-mean) sliding resistance was
    *at most* ``F`` for the ``u'`` of that speed. The path-mean of any μ(v)
    that stops the masses in ``s`` equals this ``F`` (energy balance), so only
    the *distance* of a μ(v) run-out needs the stepwise integration.

    Parameters
    ----------
    common_velocity
        u', m/s (>= 0).
    distance
        s, m (> 0).
    resistances
        :class:`RailResistances`.
    """
    res = _resistances(resistances)
    u = check_nonnegative(common_velocity, "common_velocity", "m/s")
    s = check_positive(distance, "distance", "m")
    # The project's old notes said "within the limit if that sliding resistance was at least
    # 1825 kp": the wrong way round (s fixed: more resistance needs a larger u'). The OCR'd
    # paper has it right ("not greater than 1825 kg" → not over 15 km/h); docs/methods.md §13.
    b = u**2 / (2.0 * s)
    p = res.total_mass * b
    slide = p - res.known_force
    normal = res.vehicle_normal_force
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = np.where(normal > 0, slide / np.where(normal > 0, normal, 1.0), np.inf)
    return RailEnergyBalance(
        common_velocity=u,
        distance=s,
        kinetic_energy=0.5 * res.total_mass * u**2,
        mean_deceleration=b,
        mean_resisting_force=p,
        rolling_force=res.rolling_force,
        grade_force=res.grade_force,
        drag_force=np.asarray(res.drag_force, dtype=float),
        sliding_resistance=slide,
        sliding_friction=mu,
    )


@dataclass(frozen=True)
class RailSpeed(Result):
    """Speeds implied by a run-out along the rails (SI).

    Attributes
    ----------
    common_velocity
        u' of the joined masses just after the impact, m/s.
    train_speed
        v₂ before the impact, m/s.
    """

    common_velocity: Array
    train_speed: Array


def train_speed_from_sliding_resistance(
    sliding_resistance: ArrayLike,
    distance: ArrayLike,
    vehicle_speed: ArrayLike,
    crossing_angle: ArrayLike,
    resistances: RailResistances,
) -> RailSpeed:
    """Train speed a constant sliding resistance implies (§13, the first cut).

    ``u' = sqrt(2 s (F + known)/(m₁ + m₂))``, then momentum along the rails
    backward to ``v₂``.

    Raises
    ------
    NoSolutionError
        The total resistance is not positive (the masses would never stop).
    """
    res = _resistances(resistances)
    f = check_nonnegative(sliding_resistance, "sliding_resistance", "N")
    s = check_positive(distance, "distance", "m")
    total = f + res.known_force
    if np.any(total <= 0):
        raise NoSolutionError(
            "the resistances sum to <= 0 (the downgrade drives harder than everything resists): "
            "the joined masses would never stop"
        )
    u = np.sqrt(2.0 * s * total / res.total_mass)
    v2 = train_speed_from_common_velocity(
        u, res.train_mass, res.vehicle_mass, vehicle_speed, crossing_angle
    )
    return RailSpeed(common_velocity=u, train_speed=v2)


# --------------------------------------------------------------------------- speed-dependent sliding
def rail_law(
    resistances: RailResistances,
    vehicle_friction: FrictionLike,
    length: ArrayLike = math.inf,
    *,
    friction_scale: ArrayLike = 1.0,
) -> ResistanceLaw:
    """The joined masses' deceleration as a :class:`~crashrecon.core.deceleration.ResistanceLaw`.

    ``a(v) = (F_roll + F_drag + F_grade + c μ(v) N₁)/(m₁ + m₂)``.

    Parameters
    ----------
    resistances
        :class:`RailResistances`.
    vehicle_friction
        μ of the vehicle's underside on the rails (number or function of speed).
    length
        m; ``inf`` for a forward run-out.
    friction_scale
        c, factor on μ (dimensionless, >= 0; scalar or one per sample), e.g.
        :attr:`RailFrictionScale.scale`.
    """
    res = _resistances(resistances)
    c = check_nonnegative(friction_scale, "friction_scale")
    m = res.total_mass
    return ResistanceLaw(
        length,
        constant_deceleration=res.known_force / m,
        friction_gain=c * res.vehicle_normal_force / m,
        friction=vehicle_friction,
        label="joined train and vehicle",
    )


@dataclass(frozen=True)
class RailRunout(Result):
    """Run-out of the joined masses along the rails (SI).

    Attributes
    ----------
    distance
        To rest, m.
    time
        To rest, s.
    rolling, grade, drag, sliding
        Work of each resistance, J (grade negative downhill).
    total
        Sum, J (= the kinetic energy ``(m₁ + m₂) u'²/2``).
    mean_sliding_force
        ``sliding / distance``, N: the path-mean sliding resistance.
    """

    distance: Array
    time: Array
    rolling: Array
    grade: Array
    drag: Array
    sliding: Array
    total: Array
    mean_sliding_force: Array

    field_kinds = MappingProxyType(
        dict.fromkeys(("rolling", "grade", "drag", "sliding", "total"), "energy")
    )


def _rail_items(
    res: RailResistances, distance: Array, friction_distance: Array, time: Array
) -> RailRunout:
    rolling = res.rolling_force * distance
    grade = res.grade_force * distance
    drag = np.asarray(res.drag_force, dtype=float) * distance
    sliding = res.vehicle_normal_force * friction_distance
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(distance > 0, sliding / np.where(distance > 0, distance, 1.0), 0.0)
    return RailRunout(
        distance=np.asarray(distance, dtype=float),
        time=np.asarray(time, dtype=float),
        rolling=rolling,
        grade=grade,
        drag=drag,
        sliding=sliding,
        total=rolling + grade + drag + sliding,
        mean_sliding_force=mean,
    )


def rail_runout(
    common_velocity: ArrayLike,
    resistances: RailResistances,
    vehicle_friction: FrictionLike,
    *,
    friction_scale: ArrayLike = 1.0,
) -> RailRunout:
    """Forward: distance and time to rest of the joined masses, vectorised.

    Constant μ: closed form; μ(v): the speed quadrature of
    :func:`crashrecon.core.deceleration.forward_runout` (the paper's stepwise
    integration, §13). ``friction_scale`` multiplies μ (see :func:`rail_law`).

    Raises
    ------
    NoSolutionError
        The masses would never stop (downgrade steeper than all resistances).
    """
    res = _resistances(resistances)
    u = check_nonnegative(common_velocity, "common_velocity", "m/s")
    c = check_nonnegative(friction_scale, "friction_scale")
    prof = forward_runout(u, rail_law(res, vehicle_friction, friction_scale=c))
    return _rail_items(res, prof.distance, c * prof.friction_distances[0], prof.time)


def train_speed_for_distance(
    distance: ArrayLike,
    vehicle_speed: ArrayLike,
    crossing_angle: ArrayLike,
    resistances: RailResistances,
    vehicle_friction: FrictionLike,
) -> RailSpeed:
    """Backward: the train speed a sliding friction (constant or μ(v)) implies (§13).

    From rest at ``distance`` back to ``u'`` (closed form or the speed
    quadrature), then momentum along the rails back to ``v₂``. Vectorised.
    """
    res = _resistances(resistances)
    s = check_positive(distance, "distance", "m")
    prof = backward_runout(rail_law(res, vehicle_friction, length=s))
    u = prof.initial_speed
    v2 = train_speed_from_common_velocity(
        u, res.train_mass, res.vehicle_mass, vehicle_speed, crossing_angle
    )
    return RailSpeed(common_velocity=u, train_speed=v2)


@dataclass(frozen=True)
class RailTrajectory(Result):
    """History of the joined masses' run-out (ODE), for Fig. 14 (SI).

    Attributes
    ----------
    time, distance, speed
        s, m, m/s.
    sliding_force
        Vehicle's sliding resistance along the history, N.
    rolling_force, grade_force, drag_force
        The constant forces, N.
    stop_distance, stop_time
        m, s.
    work
        Itemised work (:class:`RailRunout`).
    """

    time: Array
    distance: Array
    speed: Array
    sliding_force: Array
    rolling_force: float
    grade_force: float
    drag_force: float
    stop_distance: float
    stop_time: float
    work: RailRunout


def integrate_rail_runout(
    common_velocity: float,
    resistances: RailResistances,
    vehicle_friction: FrictionLike,
    *,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> RailTrajectory:
    """Stepwise (ODE) run-out of the joined masses, with its force history.

    Scalar; the independent check of :func:`rail_runout`, and the data of
    the force–distance diagram (Fig. 14).
    """
    res = _resistances(resistances)
    u = check_nonnegative(common_velocity, "common_velocity", "m/s")
    law = rail_law(res, vehicle_friction)
    tr = integrate_laws(float(u), law, rtol=rtol, atol=atol)
    sliding = res.vehicle_normal_force * law.friction_at(tr.speed)
    work = _rail_items(
        res,
        np.asarray(tr.stop_distance),
        np.asarray(tr.friction_distances[0]),
        np.asarray(tr.stop_time),
    )
    return RailTrajectory(
        time=tr.time,
        distance=tr.distance,
        speed=tr.speed,
        sliding_force=sliding,
        rolling_force=float(res.rolling_force),
        grade_force=float(res.grade_force),
        drag_force=float(np.asarray(res.drag_force)),
        stop_distance=tr.stop_distance,
        stop_time=tr.stop_time,
        work=work,
    )


@dataclass(frozen=True)
class RailFrictionScale(Result):
    """Friction level a train speed requires (SI; arrays broadcast over samples).

    Attributes
    ----------
    scale
        Factor c on the given μ(v) curve (dimensionless).
    common_velocity
        u' for the given train speed, m/s.
    mean_sliding_force
        Path-mean sliding resistance of the scaled curve over the run-out, N
        (equals :func:`required_sliding_resistance`'s value by the energy
        balance).
    mean_friction
        ``mean_sliding_force / N₁`` (dimensionless).
    """

    scale: Array
    common_velocity: Array
    mean_sliding_force: Array
    mean_friction: Array

    field_kinds = MappingProxyType({"scale": "dimensionless", "mean_friction": "dimensionless"})


#: Composite Gauss–Legendre rule of the inverse's speed quadrature: panels × nodes.
_PANELS, _NODES = 64, 8
#: Samples × nodes handled at once (bounds the memory of large Monte-Carlo runs).
_CHUNK_CELLS = 1 << 21


def _speed_rule() -> tuple[Array, Array]:
    """Nodes x in (0, 1) and weights (sum 1) of the composite Gauss–Legendre rule."""
    xi, wi = np.polynomial.legendre.leggauss(_NODES)
    start = np.arange(_PANELS)[:, None] / _PANELS
    x = (start + 0.5 * (xi[None, :] + 1.0) / _PANELS).ravel()
    w = np.tile(0.5 * wi / _PANELS, _PANELS)
    return x, w


def friction_scale_for_train_speed(
    train_speed: ArrayLike,
    distance: ArrayLike,
    vehicle_speed: ArrayLike,
    crossing_angle: ArrayLike,
    resistances: RailResistances,
    vehicle_friction: FrictionLike,
    *,
    xtol: float = 1e-12,
    max_iterations: int = 100,
) -> RailFrictionScale:
    """Factor on a μ(v) curve that stops the joined masses in ``distance`` (vectorised).

    The "sliding resistance a train speed implies" with a speed-dependent
    friction: keep the curve's shape and find its level c. For each sample,
    with ``K = known/(m₁ + m₂)`` and ``G = N₁/(m₁ + m₂)``,

        s(c) = ∫₀^{u'} v / (K + c G μ(v)) dv = s_measured,

    by a composite Gauss–Legendre quadrature in speed (the continuous form of
    the paper's stepwise integration, §13) and a safeguarded Newton iteration
    on c (s(c) is convex and decreasing). Check it with :func:`rail_runout`
    (``friction_scale=scale``), an independent quadrature.

    Parameters
    ----------
    train_speed, distance, vehicle_speed, crossing_angle
        v₂ (m/s), run-out s (m), v₁ (m/s), α (rad); scalars or arrays.
    resistances
        :class:`RailResistances`.
    vehicle_friction
        μ of the vehicle on the rails: a number (or array), or a function of
        speed.
    xtol
        Relative tolerance on c.
    max_iterations
        Newton iterations allowed.

    Returns
    -------
    RailFrictionScale

    Raises
    ------
    NoSolutionError
        The known forces alone stop the masses before ``distance``, or no
        factor can stop them (μ vanishes at some speed while the known forces
        drive); its ``mask`` marks those samples.
    ConvergenceError
        The iteration did not converge.
    """
    res = _resistances(resistances)
    s = check_positive(distance, "distance", "m")
    tol = float(check_positive(xtol, "xtol"))
    imp = crossing_impact(
        res.train_mass, train_speed, res.vehicle_mass, vehicle_speed, crossing_angle
    )
    u = imp.common_velocity
    m = res.total_mass
    known = res.known_force / m
    gain = res.vehicle_normal_force / m
    law = rail_law(res, vehicle_friction)
    constant = None if law.speed_dependent else np.asarray(law.friction, dtype=float)
    shape = np.broadcast_shapes(
        np.shape(u), np.shape(s), np.shape(known), np.shape(gain), np.shape(constant)
    )
    n = int(np.prod(shape))

    def flat(a: ArrayLike) -> Array:
        return np.broadcast_to(np.asarray(a, dtype=float), shape).reshape(n)

    u_f, s_f, k_f, g_f = flat(u), flat(s), flat(known), flat(gain)
    x, w = _speed_rule()
    scale = np.zeros(n)
    friction_distance = np.zeros(n)
    short = (u_f <= 0) | ((k_f > 0) & (u_f**2 <= 2.0 * k_f * s_f))
    never = np.zeros(n, dtype=bool)
    step = max(1, _CHUNK_CELLS // x.size)
    for start in range(0, n, step):  # blocks of samples, to bound the memory
        rows = np.arange(start, min(start + step, n))
        speeds = u_f[rows, None] * x[None, :]
        if constant is None:
            mu = law.friction_at(speeds)
        else:
            mu = np.broadcast_to(flat(constant)[rows, None], speeds.shape)
        grip = g_f[rows, None] * mu
        # a driving downgrade and no friction at some speed: nothing stops the masses
        never[rows] = (k_f[rows] <= 0) & np.any(grip <= 0, axis=-1) & ~short[rows]
        ok = ~(short[rows] | never[rows])
        if not np.any(ok):
            continue
        good = rows[ok]
        scale[good], friction_distance[good], never[good] = _solve_scale(
            u_f[good], s_f[good], k_f[good], grip[ok], mu[ok], x, w, tol, max_iterations
        )
    if np.any(short | never):
        exc = NoSolutionError(
            "the known resistances alone stop the joined masses before the given distance: "
            "no sliding friction fits"
            if np.any(short)
            else "no factor on μ(v) stops the joined masses within the given distance (the "
            "friction vanishes over part of the speed range)",
            field="friction_scale",
            mask=(short | never).reshape(shape),
            check="no_friction_fits",
        )
        raise exc
    mean_friction = scale * friction_distance / s_f  # path-mean of c·μ over the run-out
    return RailFrictionScale(
        scale=scale.reshape(shape),
        common_velocity=np.broadcast_to(u, shape).astype(float),
        mean_sliding_force=(flat(res.vehicle_normal_force) * mean_friction).reshape(shape),
        mean_friction=mean_friction.reshape(shape),
    )


def _solve_scale(
    u: Array,
    s: Array,
    known: Array,
    grip: Array,
    mu: Array,
    x: Array,
    w: Array,
    xtol: float,
    max_iterations: int,
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Safeguarded Newton on c for one block of samples.

    Returns c, ``∫μ ds`` of the unscaled μ at c, and where no factor brings the
    run-out down to ``s`` (μ vanishes over so much of the speed range).
    """
    u2 = u**2
    with np.errstate(divide="ignore"):
        # below c_lo the deceleration is not positive at some speed (a driving downgrade)
        c_lo = np.where(known < 0, np.max(-known[:, None] / grip, axis=-1), 0.0)

    def miss(c: Array) -> tuple[Array, Array]:
        a = known[:, None] + c[:, None] * grip
        f = u2 * np.sum(w * x / a, axis=-1) - s
        slope = -u2 * np.sum(w * x * grip / a**2, axis=-1)
        return f, slope

    lo = c_lo.copy()
    hi = np.maximum(1.0, 2.0 * c_lo)
    more = np.ones(u.shape, dtype=bool)
    for _ in range(400):  # s(c) → 0 as c → ∞ where μ > 0 at every speed
        f, _slope = miss(hi)
        more = f > 0
        if not np.any(more):
            break
        lo = np.where(more, hi, lo)
        hi = np.where(more, 2.0 * hi, hi)
    unbracketed = more
    c = hi.copy()
    for _ in range(max_iterations):
        f, slope = miss(c)
        lo = np.where(f > 0, c, lo)
        hi = np.where(f <= 0, c, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = c - f / slope
        inside = (newton > lo) & (newton < hi)
        new = np.where(inside, newton, 0.5 * (lo + hi))
        new = np.where(f == 0, c, new)
        done = (np.abs(new - c) <= xtol * np.maximum(np.abs(new), 1.0)) | unbracketed
        c = new
        if np.all(done):
            break
    else:
        raise ConvergenceError(
            f"the friction factor did not converge in {max_iterations} iterations"
        )
    a = known[:, None] + c[:, None] * grip
    friction_distance = u2 * np.sum(w * x * mu / a, axis=-1)
    return c, friction_distance, unbracketed
