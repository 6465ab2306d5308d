"""Crash-pulse analysis: velocity, crush, restitution and the spring diagram (§5).

From a measured acceleration history of a vehicle and its impact speed, the
velocity and the displacement follow by integration (trapezoidal rule,
:func:`scipy.integrate.cumulative_trapezoid`). Against a rigid barrier the
displacement of the vehicle (its c.g. or the occupant compartment) is the
dynamic crush. The paper (§5, Figs. 1–2) reads from one such record:

- the velocity change ``∫b dt = (1 + k) v0`` and so the restitution ``k``;
- the time of maximum crush (velocity zero), the maximum and the permanent
  crush;
- the *spring diagram* ``b(s)`` (deceleration against crush), the force–
  compression curve of an energy-dissipating spring per unit mass, whose
  enclosed area is the energy lost per unit mass, ``v0²/2 · (1 − k²)``;
- a smoothed linear loading line of equal area, ``c/m = ω²``, with the
  compression time ``π/(2ω)``.

Sign convention
---------------
``acceleration`` is the vehicle's longitudinal acceleration, positive in its
direction of travel before the impact, as NHTSA and ISO record it (x forward,
SAE J211 / ISO 8855): it is **negative** during a frontal impact. The
deceleration ``b = −acceleration`` of the paper is positive then. Velocities
are along the direction of travel, so the vehicle rebounds with a negative
velocity; ``rebound_speed`` is its magnitude. For a rear impact into a
barrier pass the acceleration along the direction of (backward) travel,
i.e. the negated x acceleration.

Pulse window and reading instant
--------------------------------
The pulse starts at ``start_time`` (0 s by default: first contact, the time
zero of NHTSA and ISO-MME records) and is integrated over the window
``[start_time, end_time]``. ΔV, the rebound and the restitution are read at
one declared instant, ``at``:

- ``"end_of_contact"`` (default): when the contact force ends. Against a
  load-cell barrier it is the time of the largest accumulated barrier impulse
  ``∫F dt`` (:func:`analyse_barrier_test`); for a vehicle alone the only force
  record is its own ``m·b``, so it is the time of the largest accumulated
  ``∫b dt`` (the same instant as ``"max_delta_v"``); for two vehicles it is the
  time of the largest separation speed ``v2 − v1`` (the relative velocity stops
  changing, ``a1 = a2``) or, with ``contact_end_from="force"``, of the largest
  accumulated contact impulse ``½ (m2 Δv2 − m1 Δv1)``;
- ``"max_delta_v"``: the time of the largest accumulated ``∫b dt``;
- ``"end_of_record"``: the last sample of the window;
- a time in s: the sample nearest to it.

Every result records the instant (``reading_time``), what was declared
(``reading_instant``) and how the time was found (``reading_method``), and
also gives the largest ΔV and its time whatever the declared instant. Late
sensor drift or spikes (a zero shift after a shock, a second contact) can
move the maxima; limit the window with ``end_time`` then. Data are not
filtered here: filter them (CFC 60 or 180, :mod:`crashrecon.core.signals`)
before the analysis; integration itself is insensitive to the filter, the
spring diagram is not.

:func:`pulse_delta_v` is the velocity change alone, which needs no impact
speed (it is the integral of the acceleration); :func:`analyse_pulse` adds
the velocity and displacement, which do.

:func:`spring_diagram` reads the areas and the equal-area linear springs
(:class:`PulseSpringDiagram`); :func:`bilinear_equivalent` turns them into
the :class:`crashrecon.core.springs.IdealisedLaw` of §6, so a measured car can
drive the oscillation models of :mod:`crashrecon.core.springs`. Two-vehicle
tests (:func:`analyse_two_vehicle_pulses`) give both ΔV and the momentum
check; load-cell barrier tests (:func:`analyse_barrier_test`) the force–
deflection curve and the impulse check ``∫F dt = m·ΔV``.

All functions accept one record (``acceleration`` of shape ``(n,)``) or a
stack of records sharing one time base (shape ``(..., n)``), with the
scalars broadcasting against the leading axes.

References
----------
Source paper §5 (restitution and spring diagram from a measured pulse) and
§6 (the barrier impact as an oscillation, the bilinear spring); SAE J211-1
(sign convention); Huang, M., *Vehicle Crash Mechanics*, CRC Press 2002,
ch. 2–3 (pulse integration, dynamic crush, restitution from the rebound).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import cumulative_trapezoid

from crashrecon.core._checks import check_finite, check_positive
from crashrecon.core._pulse_records import (
    _STOP_TOLERANCE,
    READING_INSTANTS,
    _first_index,
    _max_crush,
    _reading_index,
    _signal,
    _take,
    _time_base,
    _window,
)
from crashrecon.core._result import Result
from crashrecon.core.springs import IdealisedLaw
from crashrecon.errors import InputError, NoSolutionError

__all__ = [
    "CONTACT_END_FROM",
    "READING_INSTANTS",
    "BarrierTest",
    "PulseAnalysis",
    "PulseDeltaV",
    "PulseSpringDiagram",
    "TwoVehiclePulses",
    "analyse_barrier_test",
    "analyse_pulse",
    "analyse_two_vehicle_pulses",
    "bilinear_equivalent",
    "pulse_delta_v",
    "spring_diagram",
]

Array = NDArray[np.float64]


def _kinds(*lines: str) -> MappingProxyType:
    """``field_kinds`` from lines ``"kind: field field ..."``."""
    pairs = (line.split(":") for line in lines)
    return MappingProxyType({f: k for k, names in pairs for f in names.split()})


# --------------------------------------------------------------------------- single pulse


@dataclass(frozen=True)
class PulseDeltaV(Result):
    """The velocity change of a crash pulse read at a declared instant (SI).

    It is the integral of the acceleration alone: no impact speed is needed.
    Time histories have the record's leading shape plus one axis of the
    window's samples; the scalars have the leading shape.

    Attributes
    ----------
    time
        Sample times in the pulse window, s.
    acceleration
        Longitudinal acceleration as given, m/s² (negative in a frontal impact).
    deceleration
        ``b = −acceleration``, m/s² (the paper's ``b``).
    accumulated_delta_v
        ``∫b dt`` from ``start_time`` to each sample, m/s (trapezoidal rule).
    delta_v
        ``∫b dt`` up to ``reading_time``, m/s.
    reading_time
        The instant ΔV is read at, s (a sample time).
    reading_instant
        What was declared: ``"end_of_contact"``, ``"max_delta_v"``,
        ``"end_of_record"`` or ``"time"`` (a given time).
    reading_method
        How ``reading_time`` was found (text).
    max_delta_v
        Largest ``∫b dt`` in the window, m/s.
    time_of_max_delta_v
        s.
    pulse_duration
        ``reading_time − start_time``, s.
    peak_deceleration
        Largest ``b`` between the start and the reading time, m/s².
    time_of_peak_deceleration
        s.
    mean_deceleration
        ``delta_v / pulse_duration``, m/s².
    start_time
        Start of the window (contact), s.
    """

    # kinds for the Monte-Carlo statistics and the outputs reference
    field_kinds = _kinds(
        "time: time reading_time time_of_max_delta_v pulse_duration time_of_peak_deceleration",
        "time: start_time",
        "acceleration: acceleration deceleration peak_deceleration mean_deceleration",
        "speed: accumulated_delta_v delta_v max_delta_v",
    )

    time: Array
    acceleration: Array
    deceleration: Array
    accumulated_delta_v: Array
    delta_v: Array
    reading_time: Array
    reading_instant: str
    reading_method: str
    max_delta_v: Array
    time_of_max_delta_v: Array
    pulse_duration: Array
    peak_deceleration: Array
    time_of_peak_deceleration: Array
    mean_deceleration: Array
    start_time: float


def pulse_delta_v(
    time: ArrayLike,
    acceleration: ArrayLike,
    *,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
    contact_end_time: ArrayLike | None = None,
    contact_end_method: str = "given end of contact",
) -> PulseDeltaV:
    """ΔV of a pulse, ``∫b dt`` from ``start_time`` to a declared instant ``at``.

    The velocity change is the integral of the acceleration (trapezoidal
    rule); it needs no impact speed.

    Parameters
    ----------
    time
        Sample times, s, shape ``(n,)``, strictly increasing.
    acceleration
        Longitudinal acceleration, m/s², positive in the direction of travel,
        shape ``(..., n)``.
    start_time, end_time
        Window, s (see :func:`analyse_pulse`).
    at
        ``"end_of_contact"`` (default), ``"max_delta_v"``, ``"end_of_record"``
        or a time in s (the nearest sample is taken); see the module notes.
    contact_end_time
        End of contact found from another record (a load-cell barrier), s;
        used by ``at="end_of_contact"`` (nearest sample). Without it the end of
        contact is the time of the largest ``∫b dt``.
    contact_end_method
        How ``contact_end_time`` was found (text recorded in the result).

    Returns
    -------
    PulseDeltaV

    Raises
    ------
    InputError
        Bad arrays, a window outside the record, an unknown ``at`` or a time
        outside the window.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 0.1, 1001)
    >>> a = -100.0 * np.sin(np.pi * t / 0.1)   # half-sine, ΔV = 2·100·0.1/π
    >>> round(float(pulse_delta_v(t, a, at="end_of_record").delta_v), 4)
    6.3662
    """
    t_all = _time_base(time)
    a_all = _signal(acceleration, "acceleration", t_all.size)
    window, t_start, _ = _window(t_all, start_time, end_time)
    t = t_all[window]
    a = a_all[..., window]
    contact = None
    shape = a.shape[:-1]
    if contact_end_time is not None:
        te = check_finite(contact_end_time, "contact_end_time")
        shape = np.broadcast_shapes(shape, te.shape)
        contact = (np.argmin(np.abs(t - te[..., None]), axis=-1), contact_end_method)
    a = np.broadcast_to(a, (*shape, t.size))
    b = -a
    accumulated = cumulative_trapezoid(b, t, axis=-1, initial=0.0)
    i_max = np.argmax(accumulated, axis=-1)
    i_read, instant, method = _reading_index(t, at, shape, largest=i_max, contact_end=contact)
    i_read = np.asarray(i_read)
    delta_v = _take(accumulated, i_read)
    in_pulse = np.arange(t.size) <= i_read[..., None]
    i_peak = np.argmax(np.where(in_pulse, b, -np.inf), axis=-1)
    duration = t[i_read] - t[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.where(duration > 0, delta_v / np.where(duration > 0, duration, 1.0), 0.0)
    return PulseDeltaV(
        time=t,
        acceleration=a,
        deceleration=b,
        accumulated_delta_v=accumulated,
        delta_v=delta_v,
        reading_time=t[i_read],
        reading_instant=instant,
        reading_method=method,
        max_delta_v=_take(accumulated, i_max),
        time_of_max_delta_v=t[i_max],
        pulse_duration=duration,
        peak_deceleration=_take(b, i_peak),
        time_of_peak_deceleration=t[i_peak],
        mean_deceleration=mean,
        start_time=float(t_start),
    )


@dataclass(frozen=True)
class PulseAnalysis(Result):
    """A vehicle's crash pulse against a rigid barrier, integrated (SI).

    Time histories have the record's leading shape plus one axis of the
    window's samples; the scalars have the leading shape. ΔV, rebound,
    restitution and the permanent crush are read at ``reading_time`` (see
    :class:`PulseDeltaV`, whose fields this result repeats).

    Attributes
    ----------
    time
        Sample times in the pulse window, s.
    acceleration
        Longitudinal acceleration as given, m/s² (negative in a frontal impact).
    deceleration
        ``b = −acceleration``, m/s² (the paper's ``b``).
    velocity
        ``v(t) = v0 + ∫a dt``, m/s, along the direction of travel.
    displacement
        ``s(t) = ∫v dt``, m: the dynamic crush against a rigid barrier.
    impact_speed
        ``v0``, m/s.
    delta_v
        Magnitude of the velocity change up to the reading time, ``∫b dt``, m/s.
    rebound_speed
        Speed of the vehicle away from the barrier at the reading time,
        ``delta_v − v0``, m/s.
    restitution
        ``k = ∫b dt / v0 − 1 = rebound_speed / v0`` (dimensionless).
    time_of_max_crush
        Time of the largest displacement up to the later of the reading time
        and the time of the largest ΔV, s, refined to the zero crossing of the
        velocity (end of compression) between samples.
    max_crush
        That largest displacement, m (maximum dynamic crush).
    permanent_crush
        Displacement at the reading time, m: the record's estimate of the
        permanent (residual) crush. Elastic spring-back after separation and
        the difference between the instrumented point and the measured face
        make it differ from a static crush measurement.
    reading_time
        The instant ΔV, rebound and k are read at, s.
    reading_instant
        What was declared (``"end_of_contact"``, ``"max_delta_v"``,
        ``"end_of_record"``, ``"time"``).
    reading_method
        How ``reading_time`` was found (text).
    max_delta_v
        Largest ``∫b dt`` in the window, m/s.
    time_of_max_delta_v
        s.
    pulse_duration
        ``reading_time − start_time``, s.
    peak_deceleration
        Largest ``b`` between start and the reading time, m/s².
    time_of_peak_deceleration
        s.
    mean_deceleration
        ``delta_v / pulse_duration``, m/s².
    start_time
        Start of the window (contact), s.
    """

    # kinds for the Monte-Carlo statistics and the outputs reference
    field_kinds = _kinds(
        "time: time time_of_max_crush reading_time time_of_max_delta_v pulse_duration",
        "time: time_of_peak_deceleration start_time",
        "acceleration: acceleration deceleration peak_deceleration mean_deceleration",
        "speed: velocity impact_speed delta_v rebound_speed max_delta_v",
        "crush: displacement max_crush permanent_crush",
        "dimensionless: restitution",
    )

    time: Array
    acceleration: Array
    deceleration: Array
    velocity: Array
    displacement: Array
    impact_speed: Array
    delta_v: Array
    rebound_speed: Array
    restitution: Array
    time_of_max_crush: Array
    max_crush: Array
    permanent_crush: Array
    reading_time: Array
    reading_instant: str
    reading_method: str
    max_delta_v: Array
    time_of_max_delta_v: Array
    pulse_duration: Array
    peak_deceleration: Array
    time_of_peak_deceleration: Array
    mean_deceleration: Array
    start_time: float


def analyse_pulse(
    time: ArrayLike,
    acceleration: ArrayLike,
    impact_speed: ArrayLike,
    *,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
    contact_end_time: ArrayLike | None = None,
    contact_end_method: str = "given end of contact",
) -> PulseAnalysis:
    """Integrate a barrier crash pulse and read ΔV, restitution and crush (§5).

    ``v(t) = v0 + ∫a dt``, ``s(t) = ∫v dt`` (trapezoidal rule, from
    ``start_time``); ``ΔV = ∫b dt`` to the declared instant ``at``
    (:func:`pulse_delta_v`), ``k = ΔV/v0 − 1``; the maximum crush is the
    largest ``s``, where ``v = 0`` (interpolated between samples).

    Parameters
    ----------
    time
        Sample times, s, shape ``(n,)``, strictly increasing; ``t = 0`` is
        first contact.
    acceleration
        Longitudinal acceleration, m/s², positive in the direction of travel
        (negative while a frontal impact decelerates the car), shape
        ``(..., n)``. Convert g to m/s² with ``constants.STANDARD_GRAVITY``.
    impact_speed
        Speed at ``start_time``, m/s (> 0), broadcasting against the leading
        shape of ``acceleration``. Only the velocity and displacement (crush)
        need it; ΔV does not.
    start_time
        Start of the pulse (first contact), s.
    end_time
        Last time considered, s; default the end of the record. Use it to cut
        off late drift, spikes or a second impact.
    at, contact_end_time, contact_end_method
        The instant ΔV, rebound and k are read at (see :func:`pulse_delta_v`).

    Returns
    -------
    PulseAnalysis

    Raises
    ------
    InputError
        Non-finite or mis-shaped arrays, a time base that does not increase,
        a non-positive impact speed, a window outside the record, a bad ``at``.
    NoSolutionError
        The velocity never comes within ``1e-4·v0`` of zero up to the later of
        the reading time and the time of the largest ΔV (wrong sign of the
        acceleration, wrong impact speed, or a record that ends too early).

    Notes
    -----
    Assumes a rigid barrier, so that the displacement of the instrumented
    point is the crush, and a rigid vehicle behind the crush zone (the
    instrumented point moves with the c.g.). The trapezoidal rule is exact for
    piecewise-linear acceleration; its error is O(Δt²) otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> omega = np.sqrt(700.0)
    >>> t = np.linspace(0.0, np.pi / omega, 2001)
    >>> a = -13.42 * omega * np.sin(omega * t)   # an elastic half-sine pulse
    >>> r = analyse_pulse(t, a, 13.42)
    >>> round(float(r.max_crush), 3), round(float(r.restitution), 3)
    (0.507, 1.0)
    """
    dv = pulse_delta_v(
        time,
        acceleration,
        start_time=start_time,
        end_time=end_time,
        at=at,
        contact_end_time=contact_end_time,
        contact_end_method=contact_end_method,
    )
    v0 = check_positive(impact_speed, "impact_speed", "m/s")
    t = dv.time
    shape = np.broadcast_shapes(dv.delta_v.shape, v0.shape)
    v0 = np.broadcast_to(v0, shape)
    v = v0[..., None] - np.broadcast_to(dv.accumulated_delta_v, (*shape, t.size))
    x = cumulative_trapezoid(v, t, axis=-1, initial=0.0)
    i_read = np.broadcast_to(np.searchsorted(t, dv.reading_time), shape)
    i_max = np.broadcast_to(np.searchsorted(t, dv.time_of_max_delta_v), shape)
    t_max, x_max, stopped = _max_crush(t, v, x, np.maximum(i_read, i_max), _STOP_TOLERANCE * v0)
    if not np.all(stopped):
        where = _first_index(stopped)
        raise NoSolutionError(
            f"the velocity never reaches zero in the pulse window{f' (record {where})' if where else ''}:"
            " the vehicle does not stop. Check the impact speed and the sign of the acceleration"
            " (NHTSA/ISO x acceleration is negative in a frontal impact), or extend end_time."
        )
    delta_v = np.broadcast_to(dv.delta_v, shape)

    def wide(y: Array) -> Array:
        return np.broadcast_to(y, shape)

    return PulseAnalysis(
        time=t,
        acceleration=np.broadcast_to(dv.acceleration, (*shape, t.size)),
        deceleration=np.broadcast_to(dv.deceleration, (*shape, t.size)),
        velocity=v,
        displacement=x,
        impact_speed=v0,
        delta_v=delta_v,
        rebound_speed=delta_v - v0,
        restitution=delta_v / v0 - 1.0,
        time_of_max_crush=t_max,
        max_crush=x_max,
        permanent_crush=_take(x, i_read),
        reading_time=wide(dv.reading_time),
        reading_instant=dv.reading_instant,
        reading_method=dv.reading_method,
        max_delta_v=wide(dv.max_delta_v),
        time_of_max_delta_v=wide(dv.time_of_max_delta_v),
        pulse_duration=wide(dv.pulse_duration),
        peak_deceleration=wide(dv.peak_deceleration),
        time_of_peak_deceleration=wide(dv.time_of_peak_deceleration),
        mean_deceleration=wide(dv.mean_deceleration),
        start_time=dv.start_time,
    )


# --------------------------------------------------------------------------- spring diagram


@dataclass(frozen=True)
class PulseSpringDiagram(Result):
    """Areas of the spring diagram ``b(s)`` and its linear equivalents (§5–6).

    All "areas" are energies per unit mass, m²/s² (= J/kg).

    Attributes
    ----------
    loading_area
        ``∫b ds`` over the compression (0 → maximum crush), m²/s²: the kinetic
        energy per unit mass absorbed, ideally ``v0²/2``.
    returned_area
        Area under the unloading branch (maximum crush → reading time), m²/s²:
        the elastic energy per unit mass given back, ideally
        ``rebound_speed²/2``.
    enclosed_area
        ``loading_area − returned_area``, m²/s²: energy lost per unit mass.
    expected_enclosed_area
        ``v0²/2 · (1 − k²)`` from the impact speed and the restitution of the
        velocity record, m²/s².
    energy_residual
        ``enclosed_area / expected_enclosed_area − 1`` (dimensionless); only
        discretisation error for an exact record.
    loading_stiffness_per_mass
        ``c/m = ω² = 2·loading_area / max_crush²``, s⁻²: slope of the
        straight loading line through the origin that has the loading area
        and reaches the same maximum crush (equal area, §5).
    angular_frequency
        ``ω``, rad/s.
    compression_duration
        ``π/(2ω)``, s: time to maximum crush of the linear equivalent.
    unloading_stiffness_per_mass
        ``c′/m = Ω² = 2·returned_area / (max_crush − permanent_crush)²``,
        s⁻²: slope of the straight unloading line of equal area ending at the
        permanent set (§6).
    rebound
        ``max_crush − permanent_crush``, m.
    permanent_set
        Permanent crush ``Δ`` of the bilinear spring, m (= the pulse's
        ``permanent_crush``).
    max_crush
        m.
    restitution_from_areas
        ``√(returned_area / loading_area)`` (dimensionless), to compare with
        the restitution from the velocity.
    """

    # kinds for the Monte-Carlo statistics and the outputs reference
    field_kinds = _kinds(
        "energy_per_mass: loading_area returned_area enclosed_area expected_enclosed_area",
        "dimensionless: energy_residual restitution_from_areas",
        "frequency_squared: loading_stiffness_per_mass unloading_stiffness_per_mass",
        "angular_frequency: angular_frequency",
        "time: compression_duration",
        "crush: rebound permanent_set max_crush",
    )

    loading_area: Array
    returned_area: Array
    enclosed_area: Array
    expected_enclosed_area: Array
    energy_residual: Array
    loading_stiffness_per_mass: Array
    angular_frequency: Array
    compression_duration: Array
    unloading_stiffness_per_mass: Array
    rebound: Array
    permanent_set: Array
    max_crush: Array
    restitution_from_areas: Array


def _polygon_area(x: Array, y: Array, mask: Array) -> Array:
    """``∫y dx`` by trapezoids over the segments whose both ends are in ``mask``."""
    seg = mask[..., 1:] & mask[..., :-1]
    return np.sum(np.where(seg, 0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(x, axis=-1), 0.0), -1)


def spring_diagram(pulse: PulseAnalysis) -> PulseSpringDiagram:
    """Spring-diagram areas and the equal-area linear springs of a pulse (§5–6).

    The diagram is ``pulse.deceleration`` against ``pulse.displacement``. Its
    areas are integrated by trapezoids in the displacement (the area of the
    plotted polygon), independently of the velocity, with the point of maximum
    crush interpolated; the energy check compares the enclosed area with
    ``v0²/2 · (1 − k²)``.

    The linear equivalent of the loading branch has equal area and the same
    maximum crush, ``ω² = 2 A_load / s_max²`` (for an exact record
    ``= (v0/s_max)²``), so that the compression of the equivalent harmonic
    oscillator takes ``π/(2ω)`` (§6: ``x = a sin ωt``, ``a = v0/ω``). The
    unloading line ``P/m = Ω² (s − Δ)`` has the area of the unloading branch and
    ends at the permanent set ``Δ``.

    Parameters
    ----------
    pulse
        Result of :func:`analyse_pulse`.

    Returns
    -------
    PulseSpringDiagram

    Raises
    ------
    NoSolutionError
        The record shows no elastic rebound (permanent crush not below the
        maximum crush), so no unloading stiffness exists, or the pulse is read
        before its maximum crush (no unloading branch).
    """
    t = pulse.time
    s, b = pulse.displacement, pulse.deceleration
    t_max = pulse.time_of_max_crush[..., None]
    t_sep = pulse.reading_time[..., None]
    if np.any(pulse.reading_time < pulse.time_of_max_crush):
        raise NoSolutionError(
            "ΔV is read before the maximum crush (reading time "
            f"{float(np.min(pulse.reading_time)):g} s): the spring diagram needs the unloading "
            "branch; read at end_of_contact, max_delta_v or a later time"
        )
    # Interpolated deceleration at the instant of maximum crush.
    b_max = _interp_last(t, b, pulse.time_of_max_crush)
    s_max = pulse.max_crush

    before = t < t_max
    after = (t > t_max) & (t <= t_sep)
    i_last = np.sum(before, axis=-1) - 1  # last sample before t_max
    i_first = i_last + 1  # first sample at/after t_max
    load = _polygon_area(s, b, before)
    load = load + 0.5 * (_take(b, i_last) + b_max) * (s_max - _take(s, i_last))
    first_after = np.minimum(i_first, t.size - 1)
    returned = _polygon_area(s, b, after | (np.arange(t.size) == first_after[..., None]))
    returned = returned + 0.5 * (b_max + _take(b, first_after)) * (_take(s, first_after) - s_max)
    returned = -returned  # ds < 0 on the way back: the area is given back
    enclosed = load - returned

    v0, k = pulse.impact_speed, pulse.restitution
    expected = 0.5 * v0**2 * (1.0 - k**2)
    omega2 = 2.0 * load / s_max**2
    omega = np.sqrt(omega2)
    rebound = s_max - pulse.permanent_crush
    if np.any(rebound <= 1e-9 * s_max):
        raise NoSolutionError(
            "the permanent crush of the record is not below its maximum crush: no elastic "
            "rebound, so the unloading stiffness is undefined"
        )
    with np.errstate(invalid="ignore"):
        k_areas = np.sqrt(np.clip(returned, 0.0, None) / load)
    return PulseSpringDiagram(
        loading_area=load,
        returned_area=returned,
        enclosed_area=enclosed,
        expected_enclosed_area=expected,
        energy_residual=enclosed / expected - 1.0,
        loading_stiffness_per_mass=omega2,
        angular_frequency=omega,
        compression_duration=0.5 * np.pi / omega,
        unloading_stiffness_per_mass=2.0 * returned / rebound**2,
        rebound=rebound,
        permanent_set=pulse.permanent_crush,
        max_crush=s_max,
        restitution_from_areas=k_areas,
    )


def _interp_last(t: Array, y: Array, t_at: Array) -> Array:
    """Linear interpolation of ``y(t)`` (last axis) at per-record times ``t_at``."""
    j = np.clip(np.searchsorted(t, t_at, side="right"), 1, t.size - 1)
    j = np.asarray(j)
    ta, tb = t[j - 1], t[j]
    w = (t_at - ta) / (tb - ta)
    return (1.0 - w) * _take(y, j - 1) + w * _take(y, j)


def bilinear_equivalent(diagram: PulseSpringDiagram, mass: ArrayLike) -> IdealisedLaw:
    """The paper's idealised crush spring (§6) equivalent to a measured pulse.

    Loading ``P = c·s`` with ``c = m·ω²`` to the maximum crush, a drop, then
    unloading along ``P = c′·(s − Δ)`` with ``c′ = m·Ω²`` to the permanent set
    ``Δ``; returned as a :class:`crashrecon.core.springs.IdealisedLaw` with the
    restitution ``k = √(returned/loading area)``, for which
    ``Δ/x_m = 1 − k √(c/c′)`` is the measured permanent set, so the law can
    drive :func:`crashrecon.core.springs.barrier` or
    :func:`crashrecon.core.springs.two_vehicles` directly.

    Parameters
    ----------
    diagram
        Result of :func:`spring_diagram`.
    mass
        Vehicle mass, kg (> 0).

    Returns
    -------
    crashrecon.core.springs.IdealisedLaw
        ``loading_stiffness`` and ``unloading_stiffness`` in N/m,
        ``restitution`` (dimensionless).

    Raises
    ------
    InputError
        Non-positive mass, or a record whose permanent crush is negative
        (the unloading line would end behind the contact face).
    """
    m = check_positive(mass, "mass", "kg")
    return IdealisedLaw(
        loading_stiffness=m * diagram.loading_stiffness_per_mass,
        unloading_stiffness=m * diagram.unloading_stiffness_per_mass,
        restitution=np.minimum(diagram.restitution_from_areas, 1.0),
    )


# --------------------------------------------------------------------------- two vehicles


@dataclass(frozen=True)
class TwoVehiclePulses(Result):
    """Both vehicles' pulses of a two-vehicle test on one axis (SI).

    The axis is positive in vehicle 1's direction of travel (as in
    :mod:`crashrecon.core.collinear`); vehicle 1 is the striking vehicle with
    ``v1 > v2``, so its ΔV is negative and vehicle 2's positive.

    Attributes
    ----------
    time
        Sample times of the window, s.
    velocity1, velocity2
        ``v_i(t) = v_i + ∫a_i dt``, m/s.
    relative_velocity
        ``v1(t) − v2(t)``, m/s (> 0 while the vehicles approach).
    relative_displacement
        ``∫(v1 − v2) dt``, m: the sum of both dynamic crushes while in contact.
    closing_speed
        ``v1 − v2`` at the start, m/s.
    delta_v1, delta_v2
        Signed velocity changes of each vehicle up to the one reading time, m/s.
    reading_time
        The one instant both ΔV are read at, s: the end of contact by default
        (see :func:`analyse_two_vehicle_pulses`).
    reading_instant
        What was declared (``"end_of_contact"``, ``"end_of_record"``, ``"time"``).
    reading_method
        How ``reading_time`` was found (text).
    max_delta_v1, max_delta_v2
        Each vehicle's signed ΔV of largest magnitude in the window, m/s
        (informative: the two maxima fall at different times).
    time_of_max_delta_v1, time_of_max_delta_v2
        s.
    v1_after, v2_after
        ``v_i + delta_v_i``, m/s.
    separation_speed
        ``v2_after − v1_after``, m/s.
    restitution
        ``separation_speed / closing_speed``. Negative when the vehicles do
        not reach a common velocity (an offset impact in which they slide
        past each other); it is then no restitution in the sense of §2.
    common_velocity_reached
        Whether ``v1(t) − v2(t)`` comes within ``1e-4`` of the closing speed of
        zero up to the reading time (bool).
    time_of_max_crush
        Time of the largest ``relative_displacement`` up to the reading time,
        refined to the zero crossing of ``relative_velocity`` (the common
        velocity), s. Without a common velocity it is the reading time.
    max_crush
        ``relative_displacement`` at that time, m (the summed maximum dynamic
        crush, if the common velocity is reached).
    momentum1, momentum2
        ``m_i·delta_v_i``, N·s.
    momentum_residual
        ``(m1 Δv1 + m2 Δv2) / (½ (m1|Δv1| + m2|Δv2|))`` at the reading time
        (dimensionless): zero when the two records agree with the conservation
        of momentum.
    momentum_residual_max
        Largest ``|m1 Δv1(t) + m2 Δv2(t)|`` from the start to the reading time,
        over the same ``½ (m1|Δv1| + m2|Δv2|)`` (dimensionless): how far the two
        records disagree with momentum during the contact, where the sum must
        stay zero at every instant; the scatter of the measurement.
    """

    # kinds for the Monte-Carlo statistics and the outputs reference
    field_kinds = _kinds(
        "time: time reading_time time_of_max_delta_v1 time_of_max_delta_v2 time_of_max_crush",
        "speed: velocity1 velocity2 relative_velocity closing_speed delta_v1 delta_v2",
        "speed: max_delta_v1 max_delta_v2 v1_after v2_after separation_speed",
        "crush: relative_displacement max_crush",
        "dimensionless: restitution momentum_residual momentum_residual_max",
        "impulse: momentum1 momentum2",
    )

    time: Array
    velocity1: Array
    velocity2: Array
    relative_velocity: Array
    relative_displacement: Array
    closing_speed: Array
    delta_v1: Array
    delta_v2: Array
    reading_time: Array
    reading_instant: str
    reading_method: str
    max_delta_v1: Array
    max_delta_v2: Array
    time_of_max_delta_v1: Array
    time_of_max_delta_v2: Array
    v1_after: Array
    v2_after: Array
    separation_speed: Array
    restitution: Array
    common_velocity_reached: Array
    time_of_max_crush: Array
    max_crush: Array
    momentum1: Array
    momentum2: Array
    momentum_residual: Array
    momentum_residual_max: Array


#: How the end of contact of two vehicles is found.
CONTACT_END_FROM = ("relative_velocity", "force")


def analyse_two_vehicle_pulses(
    time: ArrayLike,
    acceleration1: ArrayLike,
    acceleration2: ArrayLike,
    v1: ArrayLike,
    v2: ArrayLike,
    m1: ArrayLike,
    m2: ArrayLike,
    *,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
    contact_end_from: str = "relative_velocity",
) -> TwoVehiclePulses:
    """ΔV of both vehicles from their pulses and the momentum check ``m1Δv1 = −m2Δv2``.

    Both ΔV are read at one instant, as one contact has one end: by default the
    end of contact, found from the relative velocity (the time of the largest
    separation speed ``v2 − v1``, after which ``a1 − a2`` no longer pushes the
    vehicles apart) or, with ``contact_end_from="force"``, from the contact
    force estimated from both records (the time of the largest accumulated
    impulse ``½ (m2 Δv2 − m1 Δv1)``); or at the end of the record or a given
    time. ``end_time`` cuts the window for both.

    Parameters
    ----------
    time
        Common time base, s, shape ``(n,)``.
    acceleration1, acceleration2
        Accelerations **along the common axis** (positive in vehicle 1's
        direction of travel), m/s², shape ``(..., n)``. For a vehicle facing
        the other way (head-on), negate its x acceleration.
    v1, v2
        Velocities at ``start_time`` along the axis, m/s, ``v1 > v2``.
    m1, m2
        Masses, kg (finite, > 0).
    start_time, end_time
        Window, s (as in :func:`analyse_pulse`).
    at
        ``"end_of_contact"`` (default), ``"end_of_record"`` or a time in s.
        ``"max_delta_v"`` is refused: the two vehicles reach their largest ΔV
        at different times.
    contact_end_from
        ``"relative_velocity"`` (default) or ``"force"``.

    Returns
    -------
    TwoVehiclePulses

    Raises
    ------
    InputError
        Bad arrays or masses, ``v1 <= v2`` (no closing speed), a bad ``at``
        or ``contact_end_from``.

    Notes
    -----
    Assumes that only the contact force acts in the axis during the pulse
    (tyre forces neglected) and that each accelerometer shows its vehicle's
    c.g. acceleration; off-c.g. sensors on a yawing vehicle do not.
    """
    t_all = _time_base(time)
    a1_all = _signal(acceleration1, "acceleration1", t_all.size)
    a2_all = _signal(acceleration2, "acceleration2", t_all.size)
    v1a = check_finite(v1, "v1")
    v2a = check_finite(v2, "v2")
    m1a = check_positive(m1, "m1", "kg")
    m2a = check_positive(m2, "m2", "kg")
    closing = v1a - v2a
    if np.any(closing <= 0):
        raise InputError(
            "closing_speed",
            f"{float(np.ravel(closing)[np.argmax(np.ravel(closing) <= 0)]):g} m/s",
            reason="v1 must exceed v2 (vehicle 1 is the striking vehicle on the common axis)",
        )
    window, _, _ = _window(t_all, start_time, end_time)
    t = t_all[window]
    shape = np.broadcast_shapes(
        a1_all.shape[:-1], a2_all.shape[:-1], v1a.shape, v2a.shape, m1a.shape, m2a.shape
    )
    a1 = np.broadcast_to(a1_all[..., window], (*shape, t.size))
    a2 = np.broadcast_to(a2_all[..., window], (*shape, t.size))
    v1b, v2b = np.broadcast_to(v1a, shape), np.broadcast_to(v2a, shape)
    m1b, m2b = np.broadcast_to(m1a, shape), np.broadcast_to(m2a, shape)
    closing_b = v1b - v2b

    dv1 = cumulative_trapezoid(a1, t, axis=-1, initial=0.0)
    dv2 = cumulative_trapezoid(a2, t, axis=-1, initial=0.0)
    vel1 = v1b[..., None] + dv1
    vel2 = v2b[..., None] + dv2
    rel_v = vel1 - vel2
    rel_x = cumulative_trapezoid(rel_v, t, axis=-1, initial=0.0)
    if contact_end_from == "relative_velocity":
        i_contact = np.argmin(rel_v, axis=-1)
        method = "relative velocity: largest separation speed v2 − v1 (a1 = a2 there)"
    elif contact_end_from == "force":
        exchanged = 0.5 * (m2b[..., None] * dv2 - m1b[..., None] * dv1)
        i_contact = np.argmax(exchanged, axis=-1)
        method = "contact force from both records: largest accumulated ½ (m2 Δv2 − m1 Δv1)"
    else:
        raise InputError(
            "contact_end_from",
            repr(contact_end_from),
            reason="is not one of " + ", ".join(CONTACT_END_FROM),
        )
    i_read, instant, method = _reading_index(
        t, at, shape, largest=None, contact_end=(i_contact, method)
    )
    i_read = np.asarray(i_read)
    delta_v1, delta_v2 = _take(dv1, i_read), _take(dv2, i_read)
    i1 = np.argmax(-dv1, axis=-1)  # vehicle 1 is pushed backwards
    i2 = np.argmax(dv2, axis=-1)

    t_max, x_max, reached = _max_crush(t, rel_v, rel_x, i_read, _STOP_TOLERANCE * closing_b)

    p1, p2 = m1b * delta_v1, m2b * delta_v2
    scale = 0.5 * (np.abs(p1) + np.abs(p2))
    total = m1b[..., None] * dv1 + m2b[..., None] * dv2
    during = np.arange(t.size) <= i_read[..., None]
    worst = np.max(np.where(during, np.abs(total), 0.0), axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        positive = scale > 0
        residual = np.where(positive, (p1 + p2) / np.where(positive, scale, 1.0), 0.0)
        residual_max = np.where(positive, worst / np.where(positive, scale, 1.0), 0.0)
    v1_after, v2_after = v1b + delta_v1, v2b + delta_v2
    sep = v2_after - v1_after
    return TwoVehiclePulses(
        time=t,
        velocity1=vel1,
        velocity2=vel2,
        relative_velocity=rel_v,
        relative_displacement=rel_x,
        closing_speed=v1b - v2b,
        delta_v1=delta_v1,
        delta_v2=delta_v2,
        reading_time=t[i_read],
        reading_instant=instant,
        reading_method=method,
        max_delta_v1=_take(dv1, i1),
        max_delta_v2=_take(dv2, i2),
        time_of_max_delta_v1=t[i1],
        time_of_max_delta_v2=t[i2],
        v1_after=v1_after,
        v2_after=v2_after,
        separation_speed=sep,
        restitution=sep / (v1b - v2b),
        common_velocity_reached=reached,
        time_of_max_crush=t_max,
        max_crush=x_max,
        momentum1=p1,
        momentum2=p2,
        momentum_residual=residual,
        momentum_residual_max=residual_max,
    )


# --------------------------------------------------------------------------- load-cell barrier


@dataclass(frozen=True)
class BarrierTest(Result):
    """A load-cell barrier test: force–deflection curve and impulse check (SI).

    Attributes
    ----------
    pulse
        The vehicle's :class:`PulseAnalysis` (from its accelerometer).
    force
        Total barrier force, N, positive in compression (pushing the vehicle
        back), on the pulse's time base.
    crush
        Vehicle displacement (the pulse's ``displacement``), m: the abscissa
        of the force–deflection curve.
    peak_force
        N.
    time_of_peak_force
        s.
    contact_end_time
        Time of the largest accumulated barrier impulse, s: the end of contact.
    crush_at_contact_end
        Vehicle displacement at ``contact_end_time``, m: the record's estimate
        of the permanent crush when the contact force ends.
    impulse
        ``∫F dt`` from the start to the pulse's ``reading_time``, N·s (to the
        end of contact when ΔV is read there).
    momentum_change
        ``m·delta_v`` of the accelerometer record, N·s.
    impulse_ratio
        ``impulse / momentum_change`` (dimensionless, 1 ideally).
    compression_impulse
        ``∫F dt`` up to the time of maximum crush, N·s.
    impact_momentum
        ``m·v0``, N·s.
    compression_impulse_ratio
        ``compression_impulse / impact_momentum``: checks the impact speed and
        the time of maximum crush against the barrier's own sensors.
    barrier_work
        ``∫F ds`` over the vehicle displacement from the start to the reading time,
        J: the area of the force–deflection loop.
    energy_loss
        ``m v0²/2 · (1 − k²)`` from the accelerometer record, J.
    work_ratio
        ``barrier_work / energy_loss``. Not 1 in general: the barrier force
        acts on the front structure, whose parts (engine, wheels) decelerate
        before the instrumented point, so ``∫F ds`` along that point's path is
        only an approximation of the energy dissipated.
    mass
        Vehicle test mass, kg.
    """

    # kinds for the Monte-Carlo statistics and the outputs reference
    field_kinds = _kinds(
        "force: force peak_force",
        "crush: crush crush_at_contact_end",
        "time: time_of_peak_force contact_end_time",
        "impulse: impulse momentum_change compression_impulse impact_momentum",
        "dimensionless: impulse_ratio compression_impulse_ratio work_ratio",
        "energy: barrier_work energy_loss",
        "mass: mass",
    )

    pulse: PulseAnalysis
    force: Array
    crush: Array
    peak_force: Array
    time_of_peak_force: Array
    contact_end_time: Array
    crush_at_contact_end: Array
    impulse: Array
    momentum_change: Array
    impulse_ratio: Array
    compression_impulse: Array
    impact_momentum: Array
    compression_impulse_ratio: Array
    barrier_work: Array
    energy_loss: Array
    work_ratio: Array
    mass: Array


def analyse_barrier_test(
    time: ArrayLike,
    barrier_force: ArrayLike,
    acceleration: ArrayLike,
    impact_speed: ArrayLike,
    mass: ArrayLike,
    *,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
) -> BarrierTest:
    """Force–deflection curve of a load-cell barrier test and its impulse check.

    The vehicle's displacement comes from the double-integrated accelerometer
    (:func:`analyse_pulse`); the barrier force is plotted against it. The end
    of contact is the time of the largest accumulated barrier impulse ``∫F dt``
    (the force has ended for good); by default ΔV, rebound and k are read
    there. The impulse up to the reading time must equal the vehicle's
    momentum change ``m·ΔV``, and up to the time of maximum crush ``m·v0``.

    Parameters
    ----------
    time
        Common time base of force and acceleration, s, shape ``(n,)``.
    barrier_force
        Total barrier force, N, **positive in compression**, shape ``(..., n)``.
        NHTSA load-cell walls record Fx negative in compression: pass ``−Fx``
        summed over the cells.
    acceleration
        Vehicle longitudinal acceleration, m/s² (see :func:`analyse_pulse`).
    impact_speed
        m/s (> 0).
    mass
        Vehicle test mass, kg (> 0).
    start_time, end_time
        Window, s.
    at
        Reading instant (see :func:`pulse_delta_v`); ``"end_of_contact"`` is
        found from the load cells.

    Returns
    -------
    BarrierTest

    Raises
    ------
    InputError, NoSolutionError
        As :func:`analyse_pulse`.

    Notes
    -----
    The impulse check assumes that the barrier force is the only horizontal
    force (tyre forces negligible) and that no load cell is missing: cells
    without valid data lower the measured impulse.
    """
    t_all = _time_base(time)
    f_all = _signal(barrier_force, "barrier_force", t_all.size)
    m = check_positive(mass, "mass", "kg")
    window, _, _ = _window(t_all, start_time, end_time)
    t = t_all[window]
    cum_f = cumulative_trapezoid(f_all[..., window], t, axis=-1, initial=0.0)
    t_contact = t[np.argmax(cum_f, axis=-1)]
    pulse = analyse_pulse(
        time,
        acceleration,
        impact_speed,
        start_time=start_time,
        end_time=end_time,
        at=at,
        contact_end_time=t_contact,
        contact_end_method="barrier load cells: largest accumulated ∫F dt",
    )
    shape = np.broadcast_shapes(f_all.shape[:-1], pulse.delta_v.shape, m.shape)
    f = np.broadcast_to(f_all[..., window], (*shape, t.size))
    x = np.broadcast_to(pulse.displacement, (*shape, t.size))
    m = np.broadcast_to(m, shape)

    cum = np.broadcast_to(cum_f, (*shape, t.size))
    i_end = np.argmax(cum, axis=-1)
    i_read = np.broadcast_to(np.searchsorted(t, pulse.reading_time), shape)
    impulse = _take(cum, i_read)
    compression = _interp_last(t, cum, np.broadcast_to(pulse.time_of_max_crush, shape))
    i_peak = np.argmax(f, axis=-1)
    work = _polygon_area(x, f, np.arange(t.size) <= i_read[..., None])
    dp = m * pulse.delta_v
    p0 = m * pulse.impact_speed
    e_loss = 0.5 * m * pulse.impact_speed**2 * (1.0 - pulse.restitution**2)
    return BarrierTest(
        pulse=pulse,
        force=f,
        crush=x,
        peak_force=_take(f, i_peak),
        time_of_peak_force=t[i_peak],
        contact_end_time=t[i_end],
        crush_at_contact_end=_take(x, i_end),
        impulse=impulse,
        momentum_change=dp,
        impulse_ratio=impulse / dp,
        compression_impulse=compression,
        impact_momentum=p0,
        compression_impulse_ratio=compression / p0,
        barrier_work=work,
        energy_loss=e_loss,
        work_ratio=work / e_loss,
        mass=m,
    )
