"""Direct central (collinear) impact of two bodies with restitution.

The classical Newton/Poisson impact of two bodies moving along one line,
as restated in the source paper §2–4 (see ``docs/methods.md``): the
bodies reach a common velocity at maximum compression (the centre-of-gravity
velocity), and the restitution impulse is ``k`` times the compression impulse.

Sign convention: velocities are along one axis, positive in the direction of
vehicle 1's travel; vehicle 1 is the striking vehicle behind vehicle 2, so an
impact requires ``v1 >= v2`` (closing speed ``v1 - v2 >= 0``). A rigid wall
is ``m2 = inf`` with ``v2 = 0``.

All functions take SI floats or numpy arrays and broadcast. :func:`impact`
runs its physics, written once per sample in
:mod:`crashrecon.core._collinear_kernels`, in Python for one impact and
compiled (numba, cached) in one fused loop for arrays.

References
----------
Source paper §2–4; Brach, Brach & Mason, *Vehicle Accident Analysis and
Reconstruction Methods*, 3rd ed., ch. 4 (collinear impact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core import _collinear_kernels as _kernels
from crashrecon.core import _ranges
from crashrecon.core._checks import (
    as_float_array,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive_or_inf,
)
from crashrecon.core._inputs import flat, number, readonly, shape_of
from crashrecon.core._new import fast_new
from crashrecon.core._result import Result
from crashrecon.errors import InputError

__all__ = [
    "CollinearImpact",
    "DeltaVFromEnergy",
    "closing_speed_from_delta_v",
    "closing_speed_from_energy",
    "delta_v_from_energy",
    "impact",
    "pre_impact_velocities",
    "pre_impact_velocity_from_partner",
    "reduced_mass",
]

Array = NDArray[np.float64]


def _masses(m1: ArrayLike, m2: ArrayLike) -> tuple[Array, Array]:
    m1a = check_positive_or_inf(m1, "m1", "kg")
    m2a = check_positive_or_inf(m2, "m2", "kg")
    both = np.isinf(m1a) & np.isinf(m2a)
    if np.any(both):
        raise InputError("m1, m2", "inf, inf", reason="at most one body may be rigid (infinite)")
    return m1a, m2a


def _mass_fractions(m1: Array, m2: Array) -> tuple[Array, Array]:
    """Return (m1/(m1+m2), m2/(m1+m2)), exact where one mass is infinite."""
    with np.errstate(invalid="ignore", divide="ignore"):
        f1 = np.where(np.isinf(m1), 1.0, np.where(np.isinf(m2), 0.0, m1 / (m1 + m2)))
    return f1, 1.0 - f1


def reduced_mass(m1: ArrayLike, m2: ArrayLike) -> Array:
    """Reduced mass ``m1·m2/(m1+m2)``, kg; equals the finite mass against a wall.

    Parameters
    ----------
    m1, m2
        Masses, kg; one of them may be ``inf`` (a rigid obstacle).
    """
    m1a, m2a = _masses(m1, m2)
    _, f2 = _mass_fractions(m1a, m2a)
    with np.errstate(invalid="ignore"):
        return np.where(np.isinf(m1a), m2a, m1a * f2)


@dataclass(frozen=True)
class CollinearImpact(Result):
    """Result of a collinear impact; every field in SI.

    Attributes
    ----------
    common_velocity
        Velocity of both bodies at maximum compression (= system c.g.), m/s.
    v1_after, v2_after
        Velocities after separation, m/s.
    delta_v1, delta_v2
        Velocity changes ``v_after - v_before``, m/s (signed).
    closing_speed
        ``v1 - v2`` before the impact, m/s.
    separation_speed
        ``v2_after - v1_after``, m/s (``= restitution · closing_speed``).
    energy_loss
        Kinetic energy dissipated, J.
    compression_impulse
        Impulse of the compression phase on body 2 (on body 1 it is
        opposite), N·s.
    restitution_impulse
        Impulse of the restitution phase on body 2, N·s.
    restitution
        The coefficient of restitution used (dimensionless).
    """

    #: every field's quantity kind (Monte-Carlo statistics are shown in these)
    field_kinds = MappingProxyType(
        {
            "common_velocity": "speed",
            "v1_after": "speed",
            "v2_after": "speed",
            "delta_v1": "speed",
            "delta_v2": "speed",
            "closing_speed": "speed",
            "separation_speed": "speed",
            "energy_loss": "energy",
            "compression_impulse": "impulse",
            "restitution_impulse": "impulse",
            "restitution": "dimensionless",
        }
    )

    common_velocity: Array
    v1_after: Array
    v2_after: Array
    delta_v1: Array
    delta_v2: Array
    closing_speed: Array
    separation_speed: Array
    energy_loss: Array
    compression_impulse: Array
    restitution_impulse: Array
    restitution: Array


def impact(
    m1: ArrayLike,
    v1: ArrayLike,
    m2: ArrayLike,
    v2: ArrayLike,
    restitution: ArrayLike,
) -> CollinearImpact:
    """Collinear impact of two bodies (paper §2–4).

    ``u = (m1 v1 + m2 v2)/(m1 + m2)``,
    ``v1' = u − k m2 (v1 − v2)/(m1 + m2)``, ``v2' = u + k m1 (v1 − v2)/(m1 + m2)``,
    ``E_v = (1 − k²)/2 · m1 m2/(m1 + m2) · (v1 − v2)²``.

    Parameters
    ----------
    m1, m2
        Masses, kg. ``m2 = inf`` is a rigid wall (then ``v2`` is its velocity,
        normally 0).
    v1, v2
        Velocities before the impact along the common line, m/s; ``v1 >= v2``.
    restitution
        Coefficient of restitution ``k`` in [0, 1]: ratio of restitution to
        compression impulse.

    Returns
    -------
    CollinearImpact
        From 2¹⁹ samples on, the ten outputs are the rows of one new array
        (one allocation, written faster): keeping one of them keeps the memory
        of all ten, so copy one to keep it alone from a large call.

    Raises
    ------
    InputError
        Non-positive or NaN masses, non-finite velocities, restitution outside
        [0, 1], or bodies that do not approach (``v1 < v2``).

    Examples
    --------
    The paper's rear-end impact (§7: 200 kp·s²/m each, 40 and 20 km/h, k = 0.2;
    printed v1' = 7.78 m/s, v2' = 8.89 m/s, 1481 m·kp lost):

    >>> r = impact(1961.33, 40 / 3.6, 1961.33, 20 / 3.6, 0.2)
    >>> round(float(r.v1_after), 2), round(float(r.v2_after), 2)
    (7.78, 8.89)
    >>> round(float(r.energy_loss) / 9.80665)  # m·kp
    1481

    Arrays broadcast: a million barrier tests in one call.

    >>> import numpy as np
    >>> many = impact(1500.0, np.linspace(5.0, 20.0, 1_000_000), np.inf, 0.0, 0.2)
    >>> many.v1_after.shape, float(many.v1_after[0])
    ((1000000,), -1.0)
    """
    x = (number(m1), number(v1), number(m2), number(v2), number(restitution))
    if None not in x:  # one impact of numbers: the kernel's Python function, no numba
        r = _kernels.impact(*x)  # type: ignore[arg-type]
        if r[0]:
            m1a, v1a = as_float_array(m1, "m1"), as_float_array(v1, "v1")
            m2a, v2a = as_float_array(m2, "m2"), as_float_array(v2, "v2")
            _check_impact_inputs(m1a, v1a, m2a, v2a, as_float_array(restitution, "restitution"))
        fields = dict(zip(_kernels.FIELDS, map(np.float64, r[1:]), strict=True))
        # The restitution as as_float_array gives it: the caller's 0-d array, or a new one.
        fields["restitution"] = (
            restitution if type(restitution) is np.ndarray else np.asarray(x[4])
        )
        return fast_new(CollinearImpact, fields)  # type: ignore[no-any-return]
    m1a = as_float_array(m1, "m1")
    v1a = as_float_array(v1, "v1")
    m2a = as_float_array(m2, "m2")
    v2a = as_float_array(v2, "v2")
    k = as_float_array(restitution, "restitution")
    shape = shape_of(m1a, v1a, m2a, v2a, k)
    if shape == ():  # one impact of other types (0-d arrays of ints, ...)
        r = _kernels.impact(float(m1a), float(v1a), float(m2a), float(v2a), float(k))
        if r[0]:
            _check_impact_inputs(m1a, v1a, m2a, v2a, k)
        values: list[Any] = [np.float64(x) for x in r[1:]]
    else:
        from crashrecon.core._collinear_jit import impact_loop

        n = math.prod(shape)
        ins = [readonly(flat(a, shape)) for a in (m1a, v1a, m2a, v2a, k)]
        out = tuple(_ranges.output_arrays([1] * len(_kernels.FIELDS), n))
        if _ranges.run(lambda lo, hi: int(impact_loop(*ins, lo, hi, out)), n):
            _check_impact_inputs(m1a, v1a, m2a, v2a, k)
        values = [o.reshape(shape) for o in out]
    return CollinearImpact(**dict(zip(_kernels.FIELDS, values, strict=True)), restitution=k)


def _check_impact_inputs(m1: Array, v1: Array, m2: Array, v2: Array, k: Array) -> None:
    """Raise the error of the first input of :func:`impact` out of range (the kernel found one)."""
    _masses(m1, m2)
    v1a = check_finite(v1, "v1")
    v2a = check_finite(v2, "v2")
    check_in_range(k, "restitution", 0.0, 1.0)
    closing = v1a - v2a
    apart = closing < 0
    if np.any(apart):
        bad = closing[apart] if closing.ndim else closing
        raise InputError(
            "closing_speed",
            f"{float(np.ravel(bad)[0]):g} m/s",
            reason="the bodies move apart (v1 < v2), so they do not collide; "
            "vehicle 1 must be the one behind, with v1 >= v2",
            mask=apart,
        )
    raise AssertionError("collinear kernel refused inputs that pass every check")  # a bug


def pre_impact_velocities(
    m1: ArrayLike,
    v1_after: ArrayLike,
    m2: ArrayLike,
    v2_after: ArrayLike,
    restitution: ArrayLike,
) -> tuple[Array, Array]:
    """Pre-impact velocities from post-impact velocities and ``k`` (inverse of :func:`impact`).

    Momentum gives the system velocity ``u``; restitution gives the closing
    speed ``(v2' − v1')/k``. Needs ``k > 0`` (with ``k = 0`` the separation
    speed is zero and carries no information on the closing speed).

    Parameters
    ----------
    m1, m2
        Masses, kg (finite).
    v1_after, v2_after
        Velocities after separation, m/s, with ``v2_after >= v1_after``.
    restitution
        ``k`` in (0, 1].

    Returns
    -------
    (v1, v2)
        Velocities before the impact, m/s.
    """
    m1a = check_positive_or_inf(m1, "m1", "kg")
    m2a = check_positive_or_inf(m2, "m2", "kg")
    if np.any(np.isinf(m1a) | np.isinf(m2a)):
        raise InputError(
            "m1, m2",
            "inf",
            reason="momentum cannot be inverted against a rigid wall; "
            "use v1 = -v1_after / restitution",
        )
    v1p = check_finite(v1_after, "v1_after")
    v2p = check_finite(v2_after, "v2_after")
    k = check_in_range(restitution, "restitution", 0.0, 1.0, low_open=True)
    sep = v2p - v1p
    if np.any(sep < 0):
        raise InputError(
            "separation_speed",
            f"{float(np.ravel(sep[sep < 0] if sep.ndim else sep)[0]):g} m/s",
            reason="v2_after < v1_after: the bodies would still interpenetrate",
        )
    f1, f2 = _mass_fractions(m1a, m2a)
    u = f1 * v1p + f2 * v2p
    closing = sep / k
    return u + f2 * closing, u - f1 * closing


def pre_impact_velocity_from_partner(
    m1: ArrayLike,
    v1_after: ArrayLike,
    m2: ArrayLike,
    v2: ArrayLike,
    v2_after: ArrayLike,
) -> Array:
    """Velocity of body 1 before the impact from momentum alone, m/s.

    ``v1 = (m1 v1' + m2 v2' − m2 v2)/m1``: needs the partner's velocity before
    and after, and no restitution.
    """
    m1a = check_positive_or_inf(m1, "m1", "kg")
    m2a = check_positive_or_inf(m2, "m2", "kg")
    if np.any(np.isinf(m1a) | np.isinf(m2a)):
        raise InputError(
            "m1, m2", "inf", reason="both masses must be finite for a momentum balance"
        )
    v1p = check_finite(v1_after, "v1_after")
    v2a = check_finite(v2, "v2")
    v2p = check_finite(v2_after, "v2_after")
    return v1p + m2a / m1a * (v2p - v2a)


def closing_speed_from_delta_v(
    delta_v1: ArrayLike, m1: ArrayLike, m2: ArrayLike, restitution: ArrayLike
) -> Array:
    """Closing speed from the magnitude of vehicle 1's ΔV, m/s.

    ``|Δv1| = (1 + k)·m2/(m1 + m2)·(v1 − v2)``.

    Parameters
    ----------
    delta_v1
        Magnitude of vehicle 1's velocity change, m/s (the sign is ignored).
    m1, m2
        Mass of the vehicle whose ΔV is given, and of its partner, kg;
        ``m2 = inf`` for a wall.
    restitution
        ``k`` in [0, 1].
    """
    m1a, m2a = _masses(m1, m2)
    if np.any(np.isinf(m1a)):
        raise InputError(
            "m1", "inf", reason="the vehicle whose delta-V is given must have a finite mass"
        )
    dv = np.abs(check_finite(delta_v1, "delta_v1"))
    k = check_in_range(restitution, "restitution", 0.0, 1.0)
    _, f2 = _mass_fractions(m1a, m2a)
    return dv / ((1.0 + k) * f2)


@dataclass(frozen=True)
class DeltaVFromEnergy(Result):
    """Closing speed and ΔVs implied by an absorbed energy (SI).

    Attributes
    ----------
    closing_speed
        m/s.
    delta_v1, delta_v2
        Magnitudes of the velocity changes, m/s.
    """

    closing_speed: Array
    delta_v1: Array
    delta_v2: Array


def closing_speed_from_energy(
    energy_loss: ArrayLike, m1: ArrayLike, m2: ArrayLike, restitution: ArrayLike
) -> Array:
    """Closing speed from the energy absorbed in the impact, m/s.

    Inverts ``E = (1 − k²)/2 · m1 m2/(m1 + m2) · v_c²``; ``E`` is, for
    instance, the sum of both vehicles' crush energies.

    Parameters
    ----------
    energy_loss
        Energy dissipated, J (>= 0).
    m1, m2
        Masses, kg; one may be ``inf`` (a wall).
    restitution
        ``k`` in [0, 1): with ``k = 1`` no energy is lost.
    """
    e = check_nonnegative(energy_loss, "energy_loss", "J")
    k = check_in_range(restitution, "restitution", 0.0, 1.0, high_open=True)
    mu = reduced_mass(m1, m2)
    return np.sqrt(2.0 * e / ((1.0 - k**2) * mu))


def delta_v_from_energy(
    energy_loss: ArrayLike, m1: ArrayLike, m2: ArrayLike, restitution: ArrayLike
) -> DeltaVFromEnergy:
    """Closing speed and both ΔV magnitudes from the absorbed energy.

    ``Δv1 = (1 + k)·m2/(m1 + m2)·v_c``, ``Δv2 = (1 + k)·m1/(m1 + m2)·v_c``
    (the CRASH3 energy method, with restitution; Campbell 1974, CRASH3 manual).
    """
    vc = closing_speed_from_energy(energy_loss, m1, m2, restitution)
    m1a, m2a = _masses(m1, m2)
    k = np.asarray(restitution, dtype=float)
    f1, f2 = _mass_fractions(m1a, m2a)
    return DeltaVFromEnergy(
        closing_speed=vc,
        delta_v1=(1.0 + k) * f2 * vc,
        delta_v2=(1.0 + k) * f1 * vc,
    )
