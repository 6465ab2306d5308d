"""Result objects of the planar impact (paper §9–10).

:class:`VehicleImpact` (one vehicle's change of motion), :class:`PlanarImpact`
(the whole impact) and :class:`PaperImpact` (the paper's own procedure,
:func:`crashrecon.core.planar_paper.impact_paper`). Fields are SI; the model
and its signs are described in :mod:`crashrecon.core.planar`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from crashrecon.core._result import Result

__all__ = ["PaperImpact", "PlanarImpact", "VehicleImpact"]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class VehicleImpact(Result):
    """What the impact does to one vehicle (SI; global frame; signs in the module doc).

    Attributes
    ----------
    velocity_before, velocity_after
        Velocity of the c.g. before and after the impact, m/s, ``(..., 2)``.
    velocity_at_max_compression
        Velocity of the c.g. at maximum compression (end of the compression
        phase; the paper's energy-balance velocity, §11), m/s, ``(..., 2)``.
    speed_before, speed_after
        Magnitudes of ``velocity_before`` and ``velocity_after``, m/s.
    yaw_rate_before, yaw_rate_after, yaw_rate_at_max_compression
        Yaw rates, rad/s, counter-clockwise positive.
    delta_v
        Velocity change ``velocity_after − velocity_before``, m/s, ``(..., 2)``.
    delta_v_magnitude
        ``|delta_v|``, m/s.
    delta_yaw_rate
        ``yaw_rate_after − yaw_rate_before``, rad/s.
    impulse
        Impulse received by this vehicle, N·s, global ``(..., 2)``.
    impulse_point
        Point of application of the impulse (the impact point), m, ``(..., 2)``.
    moment_arm
        Signed perpendicular distance of the impulse's line of action from the
        c.g., m: ``(C − x) × P̂``; positive turns the vehicle counter-clockwise.
    pdof
        Principal direction of force, rad, **clockwise** from the heading, in
        [0, 2π): the direction the impulse comes from (SAE J224 sense).
    pdof_deg
        The same in degrees, [0, 360).
    pdof_clock
        SAE J224 clock direction, integers 1–12 (12 = frontal, 3 = right).
    kinetic_energy_before, kinetic_energy_after
        Translational plus rotational energy ``m v²/2 + J ω²/2``, J.
    linear_momentum_residual
        ``m (v' − v) − impulse``, N·s, ``(..., 2)``: the vehicle's own impulse–
        momentum balance (zero to rounding).
    angular_momentum_residual
        ``J (ω' − ω) − (C − x) × impulse``, N·m·s: the angular impulse balance
        about the c.g. (zero to rounding for :func:`impact`; not zero for an
        unconverged :func:`impact_paper`, whose lever arms differ).
    """

    velocity_before: Array
    velocity_after: Array
    velocity_at_max_compression: Array
    speed_before: Array
    speed_after: Array
    yaw_rate_before: Array
    yaw_rate_after: Array
    yaw_rate_at_max_compression: Array
    delta_v: Array
    delta_v_magnitude: Array
    delta_yaw_rate: Array
    impulse: Array
    impulse_point: Array
    moment_arm: Array
    pdof: Array
    pdof_deg: Array
    pdof_clock: NDArray[np.int64]
    kinetic_energy_before: Array
    kinetic_energy_after: Array
    linear_momentum_residual: Array
    angular_momentum_residual: Array

    # kinds of the fields no table shows (the Monte-Carlo statistics); pdof_deg
    # restates pdof in degrees and is not summarised
    field_kinds = MappingProxyType(
        {
            "pdof_deg": None,
            "pdof_clock": "dimensionless",
            "yaw_rate_at_max_compression": "angular_velocity",
            "angular_momentum_residual": "angular_impulse",
        }
    )


@dataclass(frozen=True)
class PlanarImpact(Result):
    """Result of a planar impact (SI; global frame; signs in the module doc).

    Attributes
    ----------
    vehicle1, vehicle2
        Per-vehicle results (:class:`VehicleImpact`); ``vehicle2`` is ``None``
        for a fixed obstacle.
    impact_point
        ``C``, m, ``(..., 2)``.
    normal, tangent
        Unit contact normal ``n`` (from vehicle 1 into vehicle 2) and tangent
        ``t`` (``n`` turned 90° counter-clockwise), ``(..., 2)``.
    impulse
        Impulse on vehicle 2 (vehicle 1 receives its negative), N·s, ``(..., 2)``.
    impulse_magnitude
        ``|impulse|``, N·s.
    normal_impulse, tangential_impulse
        ``P·n`` (>= 0) and ``P·t``, N·s.
    compression_impulse
        Impulse on vehicle 2 up to maximum compression, ``P/(1 + k)``, N·s,
        ``(..., 2)``.
    impulse_ratio
        ``P_t/P_n`` used (dimensionless).
    critical_impulse_ratio
        The restitution model's own critical (sticking) impulse ratio
        ``P*_t/P*_n``: Kudlich–Slibar's full impact (``w' = −k w``), or
        Brach's ``μ₀(e, e_t)`` (``w'_t = −e_t w_t``); the two are equal for
        ``k = 0``. ``±inf`` where sticking would need a tensile normal impulse.
    sliding
        True where the friction coefficient limited the impulse ratio.
    closing_speed
        Normal approach speed at the impact point ``w·n`` before impact, m/s.
    relative_velocity_before, relative_velocity_at_max_compression, relative_velocity_after
        ``w = v_C1 − v_C2`` at the impact point, m/s, ``(..., 2)``, computed
        from the bodies' velocities; zero at maximum compression in a full
        impact.
    energy_before, energy_at_max_compression, energy_after
        Kinetic energy of the vehicle(s) (an obstacle's is not counted), J.
    energy_loss
        Energy dissipated by the impact ``P·(w + w')/2``, J (>= 0).
    energy_loss_normal
        Part done by the normal impulse ``P_n (w_n + w'_n)/2`` (deformation), J.
    energy_loss_tangential
        Part done by the tangential impulse ``P_t (w_t + w'_t)/2`` (inter-
        vehicle friction and tangential arrest), J.
    energy_loss_at_max_compression
        Work of the compression impulse ``P_c·(w + w_c)/2``: dissipated plus
        elastically stored energy at maximum compression, J.
    linear_momentum_residual
        Change of total linear momentum ``Σ m (v' − v)``, N·s, ``(..., 2)``
        (plus the impulse taken up by a fixed obstacle); zero to rounding.
    angular_momentum_residual
        Change of total angular momentum about the global origin,
        ``Σ [J (ω' − ω) + m x × (v' − v)]`` (plus ``C × P`` taken up by an
        obstacle), N·m·s; zero to rounding for :func:`impact`.
    restitution, friction
        ``k`` and ``μ`` used.
    """

    vehicle1: VehicleImpact
    vehicle2: VehicleImpact | None
    impact_point: Array
    normal: Array
    tangent: Array
    impulse: Array
    impulse_magnitude: Array
    normal_impulse: Array
    tangential_impulse: Array
    compression_impulse: Array
    impulse_ratio: Array
    critical_impulse_ratio: Array
    sliding: NDArray[np.bool_]
    closing_speed: Array
    relative_velocity_before: Array
    relative_velocity_at_max_compression: Array
    relative_velocity_after: Array
    energy_before: Array
    energy_at_max_compression: Array
    energy_after: Array
    energy_loss: Array
    energy_loss_normal: Array
    energy_loss_tangential: Array
    energy_loss_at_max_compression: Array
    linear_momentum_residual: Array
    angular_momentum_residual: Array
    restitution: Array
    friction: Array

    field_kinds = MappingProxyType(
        {
            "energy_loss_at_max_compression": "energy",
            "angular_momentum_residual": "angular_impulse",
            "friction": "dimensionless",
        }
    )


@dataclass(frozen=True)
class PaperImpact(Result):
    """Result of the paper's assumed-direction procedure (:func:`impact_paper`).

    Attributes
    ----------
    impact
        The impact computed with the last assumed direction
        (:class:`PlanarImpact`; its contact normal is the assumed direction
        unless ``contact_plane_angle`` is given, ``friction`` is ``inf``,
        ``sliding`` all false). Before convergence
        the energy losses are the drop of the vehicles' kinetic energy (the
        lever-arm moments differ from ``r × P``; the normal/tangential split
        is then the impulse work at ``C`` and need not add up to it), and the
        vehicles' ``angular_momentum_residual`` shows the inconsistency.
    assumed_direction
        Direction of the impulse on vehicle 2 assumed in the last step, rad.
    impulse_direction
        Direction of the impulse on vehicle 2 that step produced, rad.
    direction_error
        ``impulse_direction − assumed_direction`` wrapped to (−π, π], rad.
    lever_arm1, lever_arm2
        The paper's ``p`` and ``q``: signed distance, m, from each c.g. along
        its heading to where the assumed line of action crosses the vehicle's
        longitudinal axis (0 for an obstacle).
    iterations
        Number of direction updates made (0 = the first assumption kept).
    fallback
        True where the iteration did not converge by itself and the known
        fixed point (the full-impact direction) was checked instead.
    converged
        True where ``|direction_error| <= tolerance`` and the lever-arm yaw
        impulses equal ``r × P`` (to 1e-9 m of moment arm).
    """

    field_kinds = MappingProxyType(
        {
            "assumed_direction": "angle",
            "impulse_direction": "angle",
            "direction_error": "angle",
            "lever_arm1": "length",
            "lever_arm2": "length",
        }
    )

    impact: PlanarImpact
    assumed_direction: Array
    impulse_direction: Array
    direction_error: Array
    lever_arm1: Array
    lever_arm2: Array
    iterations: int
    converged: NDArray[np.bool_]
    fallback: NDArray[np.bool_]
