"""Rigid bodies of the planar impact and their kinematics at the impact point.

The inputs of :mod:`crashrecon.core.planar` (paper §9–10): :class:`PlanarBody`
with its checks, the body components in the contact frame, the relative
velocity at the impact point and the contact normal, and the angle helpers
(direction, PDOF clock). Axes, signs and the model are described in
:mod:`crashrecon.core.planar`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    check_finite,
    check_nonnegative,
    check_positive,
    check_positive_or_inf,
)
from crashrecon.errors import InputError

__all__ = ["PlanarBody", "direction_angle", "pdof_clock"]

Array = NDArray[np.float64]


_TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- inputs


def _vector(value: ArrayLike, field_name: str) -> Array:
    arr = check_finite(value, field_name)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise InputError(
            field_name,
            f"of shape {arr.shape}",
            reason="must be a vector (x, y): an array of shape (2,) or (N, 2)",
        )
    return arr


@dataclass(frozen=True)
class PlanarBody:
    """A rigid body in the ground plane at the instant of impact (SI).

    Attributes
    ----------
    mass
        Mass, kg; ``inf`` for a fixed obstacle.
    yaw_inertia
        Moment of inertia about the vertical axis through the c.g., kg·m²
        (``J = m i²``, ``i`` the radius of gyration); ``inf`` for an obstacle.
    position
        Global position of the c.g., m, shape ``(2,)`` or ``(N, 2)``; may be
        ``None`` only for an obstacle (infinite mass and inertia).
    heading
        Heading of the longitudinal axis, rad, counter-clockwise from global x.
    velocity
        Velocity of the c.g. just before the impact, m/s, ``(2,)`` or ``(N, 2)``.
    yaw_rate
        Yaw rate just before the impact, rad/s, counter-clockwise positive.

    Use :meth:`from_radius_of_gyration`, :meth:`from_speed` or
    :meth:`obstacle` to build one from the quantities a case usually gives.

    Raises
    ------
    InputError
        Non-positive or NaN mass or inertia, non-finite vectors or angles, a
        vector that is not ``(..., 2)``, a missing position, or only one of
        mass and yaw inertia infinite.
    """

    mass: Array
    yaw_inertia: Array
    position: Array | None
    heading: Array
    velocity: Array
    yaw_rate: Array = field(default_factory=lambda: np.zeros(()))

    def __post_init__(self) -> None:
        m = check_positive_or_inf(self.mass, "mass", "kg")
        j = check_positive_or_inf(self.yaw_inertia, "yaw_inertia", "kg·m²")
        if m.ndim == 0 and j.ndim == 0:  # one body: no reductions
            finite = bool(m < np.inf and j < np.inf)
        else:
            try:
                np.broadcast_shapes(m.shape, j.shape)
                # Both are > 0 here: finite everywhere is max < inf.
                finite = bool(m.size and j.size and m.max() < np.inf and j.max() < np.inf)
            except ValueError:  # raised below, as always
                finite = False
        if finite:
            fixed_all = False
        else:
            fixed = np.isinf(m) & np.isinf(j)
            if np.any(np.isinf(m) != np.isinf(j)):
                raise InputError(
                    "mass, yaw_inertia",
                    "one infinite",
                    reason="a fixed obstacle needs both infinite (PlanarBody.obstacle()); "
                    "a vehicle needs both finite",
                )
            if np.any(fixed) and not np.all(fixed):
                raise InputError(
                    "mass",
                    "inf in some samples",
                    reason="a body is an obstacle in all samples or none",
                )
            fixed_all = bool(np.all(fixed))
        if self.position is None:
            if not fixed_all:
                raise InputError("position", None, reason="is required for a body of finite mass")
            pos = None
        else:
            pos = _vector(self.position, "position")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "yaw_inertia", j)
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "heading", check_finite(self.heading, "heading"))
        object.__setattr__(self, "velocity", _vector(self.velocity, "velocity"))
        object.__setattr__(self, "yaw_rate", check_finite(self.yaw_rate, "yaw_rate"))
        object.__setattr__(self, "_fixed", fixed_all)  # not a field: is_fixed, computed once

    @property
    def is_fixed(self) -> bool:
        """True for a fixed obstacle (mass and yaw inertia infinite)."""
        try:
            return self._fixed  # type: ignore[attr-defined, no-any-return]
        except AttributeError:
            return bool(np.all(np.isinf(self.mass)))

    @classmethod
    def from_radius_of_gyration(
        cls,
        mass: ArrayLike,
        radius_of_gyration: ArrayLike,
        position: ArrayLike,
        heading: ArrayLike,
        velocity: ArrayLike,
        yaw_rate: ArrayLike = 0.0,
    ) -> PlanarBody:
        """Body with ``yaw_inertia = mass · radius_of_gyration²`` (paper §1, ``J = m i²``).

        Parameters
        ----------
        radius_of_gyration
            ``i``, m (> 0). Other parameters as in the class.
        """
        m = check_positive(mass, "mass", "kg")
        i = check_positive(radius_of_gyration, "radius_of_gyration", "m")
        return cls(m, m * i**2, position, heading, velocity, yaw_rate)

    @classmethod
    def from_speed(
        cls,
        mass: ArrayLike,
        yaw_inertia: ArrayLike,
        position: ArrayLike,
        heading: ArrayLike,
        speed: ArrayLike,
        course: ArrayLike | None = None,
        yaw_rate: ArrayLike = 0.0,
    ) -> PlanarBody:
        """Body moving at ``speed`` along ``course`` (default: along its heading).

        Parameters
        ----------
        speed
            Speed of the c.g., m/s (>= 0).
        course
            Direction of the c.g. velocity, rad counter-clockwise from x;
            differs from ``heading`` by the sideslip angle.
        Other parameters as in the class.
        """
        s = check_nonnegative(speed, "speed", "m/s")
        c = check_finite(heading if course is None else course, "course")
        vel = np.stack(np.broadcast_arrays(s * np.cos(c), s * np.sin(c)), axis=-1)
        return cls(mass, yaw_inertia, position, heading, vel, yaw_rate)

    @classmethod
    def obstacle(
        cls, position: ArrayLike | None = None, velocity: ArrayLike = (0.0, 0.0)
    ) -> PlanarBody:
        """A fixed obstacle (wall, pole, rigid barrier): infinite mass and yaw inertia.

        Parameters
        ----------
        position
            Optional reference position, m (does not affect the result).
        velocity
            Velocity of the obstacle, m/s (default at rest).
        """
        return cls(np.inf, np.inf, position, 0.0, velocity, 0.0)


# --------------------------------------------------------------------------- helpers


def direction_angle(vector: ArrayLike) -> Array:
    """Direction of a vector, rad counter-clockwise from global x, in (−π, π].

    Parameters
    ----------
    vector
        ``(..., 2)`` array.
    """
    v = _vector(vector, "vector")
    return np.arctan2(v[..., 1], v[..., 0])


def pdof_clock(pdof_deg: ArrayLike) -> NDArray[np.int64]:
    """SAE J224 clock direction (1–12) from a PDOF in degrees clockwise from the front.

    Each hour covers ±15° about its centre; a boundary (15°, 45°, …) belongs
    to the hour clockwise from it. 0° (frontal) is 12 o'clock, 90° is 3.
    """
    d = np.mod(check_finite(pdof_deg, "pdof_deg"), 360.0)
    return _clock(d)


def _clock(deg: Array) -> NDArray[np.int64]:
    """Clock hour of a PDOF already in [0, 360)."""
    hour = ((deg + 15.0) * (1.0 / 30.0)).astype(np.int64)
    return np.where(hour == 0, 12, hour)


def _wrap(angle: Array) -> Array:
    """Wrap to (−π, π]."""
    return np.pi - np.mod(np.pi - angle, _TWO_PI)


def _norm(x: Array, y: Array) -> Array:
    # sqrt(x² + y²) is several times faster than np.hypot and exact enough here.
    return np.sqrt(x * x + y * y)


def _index_text(mask: NDArray[np.bool_], offset: int) -> str:
    if mask.ndim == 0:
        return ""
    idx = [int(i) for i in np.argwhere(mask)[0]]
    idx[0] += offset
    more = int(mask.sum()) - 1
    return (
        f" (sample {tuple(idx) if len(idx) > 1 else idx[0]}{f', and {more} more' if more else ''})"
    )


def _first_value(mask: NDArray[np.bool_], values: ArrayLike) -> float:
    return float(np.broadcast_to(values, mask.shape)[mask].ravel()[0])


@dataclass
class _Body:
    """Scalar components of one body, broadcastable to the block (internal)."""

    m: Any
    J: Any
    x: Any
    y: Any
    heading: Any
    vx: Any
    vy: Any
    w: Any
    fixed: bool


def _components(body: PlanarBody, cx: Array, cy: Array) -> _Body:
    if body.position is None:
        x, y = cx, cy
    else:
        x, y = body.position[..., 0], body.position[..., 1]
    return _Body(
        body.mass,
        body.yaw_inertia,
        x,
        y,
        body.heading,
        body.velocity[..., 0],
        body.velocity[..., 1],
        body.yaw_rate,
        body.is_fixed,
    )


def _check_pair(body1: PlanarBody, body2: PlanarBody) -> None:
    if not isinstance(body1, PlanarBody) or not isinstance(body2, PlanarBody):
        raise InputError(
            "body1, body2", type(body1).__name__, reason="must both be PlanarBody instances"
        )
    if body1.is_fixed:
        raise InputError(
            "body1.mass",
            "inf",
            reason="vehicle 1 must have a finite mass; put the obstacle second",
        )


@dataclass
class _Kin:
    """Impact-point kinematics of a block (internal)."""

    r1x: Any
    r1y: Any
    r2x: Any
    r2y: Any
    wx: Any
    wy: Any
