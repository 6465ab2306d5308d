"""Analysis of a measured crash test (§5): the ``crash_test_pulse`` analysis type.

A case file names it like any other analysis (``type: crash_test_pulse`` with
``data:`` a test folder or file), so it runs in ``crashrecon solve``, reports
and Monte Carlo (``impact_speed`` and ``mass`` may be distributions: the
record is one measurement, the stated speed and mass may be uncertain);
``crashrecon pulse PATH`` is a thin command over :func:`analyse_test`, which
runs the same three steps as the case-file type (:class:`CrashTestPulseAdapter`):

(a) :func:`read_test_inputs` reads the test once and conditions its pulse(s);
(b) the core calls on them give a :class:`CrashTestPulse` (arrays of drawn
    speeds and masses in Monte Carlo);
(c) the tables, checks, warnings and figures of that result.

:func:`analyse_test` reads a test folder or file (NHTSA EV5, ISO-MME or a CSV
pulse, via :mod:`crashrecon.io`), removes the pre-trigger offset (or keeps
it, ``pre_trigger_offset="keep"``) and applies a CFC filter
(:mod:`crashrecon.core.signals`), runs the pulse analysis of
:mod:`crashrecon.core.pulse` and returns an :class:`~crashrecon.output.AnalysisOutput`
(tables, checks, warnings and figures) that the CLI prints, dumps to JSON and
plots like any case-file analysis.

- A barrier test (or a CSV pulse): the vehicle's ΔV, restitution, crush and
  spring diagram (paper §5, Figs. 1–2); with a load-cell wall also the
  force–deflection curve and the impulse check ``∫F dt = m·ΔV``.
- A vehicle-to-vehicle test: both vehicles' ΔV on one axis, read at one
  instant, and the momentum check ``m1Δv1 = −m2Δv2``.

ΔV, rebound and k are read at a declared instant (``at``, see
:mod:`crashrecon.core.pulse`): the end of contact by default (from the
barrier's load cells when the test has them, else from the vehicle's own
force ``m·b``; for two vehicles from their relative velocity or their
contact force), the largest ΔV, the end of the record or a given time. With
``severity=True`` the occupant severity indices of the pulse
(:mod:`crashrecon.core.severity`) are added.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import v
from crashrecon.case import AnalysisSpec, Case, Quantity, register_analysis
from crashrecon.core import pulse as core
from crashrecon.core import severity as sev
from crashrecon.core._result import Result, to_builtin
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.springs import IdealisedLaw
from crashrecon.errors import CrashReconError, DataFileError, InputError, NoSolutionError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

__all__ = [
    "CrashTestPulse",
    "CrashTestPulseAdapter",
    "CrashTestPulseSpec",
    "PulseSeverity",
    "analyse_test",
    "default_channels",
    "read_test_inputs",
]

TYPE = "crash_test_pulse"
REFERENCES = (
    "Source paper §5 (restitution and spring diagram from a measured pulse), §6.",
    "SAE J211-1 (sign convention, CFC filters); NHTSA Test Reference Guide vol. I (EV5).",
    "Huang, M., Vehicle Crash Mechanics, CRC Press 2002, ch. 2–3.",
)
ASSUMPTIONS_BARRIER = (
    "The barrier is rigid: the displacement of the instrumented point is the crush.",
    "The vehicle behind the crush zone is rigid: the accelerometer shows the c.g. motion.",
    "The pulse starts at first contact (t = 0 of the record); ΔV, rebound and k are read at "
    "the declared instant (the table says which, and how it was found).",
)
ASSUMPTIONS_PAIR = (
    "Only the contact force acts along the common axis during the pulse (tyres neglected).",
    "Each accelerometer shows its vehicle's c.g. acceleration along the common axis "
    "(yaw and the angle between the vehicles are neglected).",
    "One contact has one end: both vehicles' ΔV are read at the same instant (the table says "
    "which, and how it was found).",
)
METHOD_BARRIER = """Velocity and displacement by trapezoidal integration from first contact:
$$ v(t) = v_0 + ∫a dt,   s(t) = ∫v dt
Velocity change, restitution and crush (rigid barrier):
$$ ΔV = ∫b dt = (1 + k) v_0  (to the declared instant),   s_max = s(v = 0)
End of contact against a load-cell barrier: the largest accumulated barrier impulse
$$ t_c = argmax ∫F dt
Spring diagram b(s): its enclosed area is the energy lost per unit mass
$$ ∮ b ds = v_0²/2 · (1 − k²)
Equal-area linear loading line and compression time:
$$ c/m = ω² = 2 A_load / s_max²,   t_c = π/(2ω)"""
METHOD_PAIR = """Both velocities on vehicle 1's axis, by trapezoidal integration:
$$ v_i(t) = v_i + ∫a_i dt
End of contact (one instant for both): the largest separation speed, or the largest
accumulated contact impulse from both records:
$$ t_c = argmax (v_2 − v_1),   or   t_c = argmax ½ (m_2 Δv_2(t) − m_1 Δv_1(t))
Momentum check with both ΔV at that instant:
$$ m_1 Δv_1(t_c) + m_2 Δv_2(t_c) = 0"""

#: Accelerometer locations tried in turn when no channel is given (NHTSA codes).
_PREFERRED_LOCATIONS = (("VECG",), ("FLLR", "FLRR"), ("SILL", "SILR"), ("DSLF", "DSRF"))


def default_channels(test: Any, vehicle: int) -> list[Any]:
    """The vehicle's x accelerometers used when none is named.

    The c.g. (``VECG``) if there is one; else the left and right rear-seat
    crossmembers (``FLLR``, ``FLRR``), the sills, or the door sills, averaged.
    The first valid channel per location is taken (redundant sensors follow
    the primary one in NHTSA files).

    Raises
    ------
    DataFileError
        None of them is present; the message lists the vehicle's x
        accelerometers to choose from.
    """
    xs = test.channels(vehicle=vehicle, sensor="AC", direction="X")
    for locations in _PREFERRED_LOCATIONS:
        chosen = []
        for loc in locations:
            match = [c for c in xs if c.location.upper() == loc]
            if match:
                chosen.append(match[0])
        if chosen:
            return chosen
    if len(xs) == 1 and test.format == "csv":
        return list(xs)
    listing = "; ".join(c.label for c in xs[:12]) or "none"
    raise DataFileError(
        f"{test.source}: no c.g. or rear-seat accelerometer of vehicle {vehicle}; "
        f"name one with --channel (x accelerometers: {listing})"
    )


def _condition(
    channels: Sequence[Any], cfc: float | None, offset: str = "remove"
) -> tuple[np.ndarray, np.ndarray]:
    """Mean of the channels, pre-trigger offset removed (or kept), CFC-filtered, in m/s²."""
    from crashrecon.core import signals

    t = channels[0].time
    for c in channels[1:]:
        if c.time.shape != t.shape or not np.allclose(c.time, t, rtol=0, atol=1e-9):
            raise DataFileError(
                f"{c.source}: {c.label} is not on the time base of {channels[0].label}"
            )
    for c in channels:
        if c.kind != "acceleration":
            raise InputError("channel", c.label, reason=f"is a {c.kind} channel, not acceleration")
    a = np.mean([c.values for c in channels], axis=0)
    if offset == "remove" and np.any(t < 0):
        a = signals.remove_offset(t, a)
    if cfc is not None:
        a = signals.cfc_filter(a, signals.uniform_sampling_interval(t), cfc)
    return np.asarray(t, dtype=float), a


def _pick(
    test: Any, vehicle: int, numbers: Sequence[int] | None, column: int | str | None = None
) -> list[Any]:
    if test.format == "csv" and not numbers:
        from crashrecon.io import pick_column

        return [pick_column(test, column)]
    if not numbers:
        return default_channels(test, vehicle)
    picked = [test.channel(number=n) for n in numbers]
    for c in picked:
        if c.kind != "acceleration":
            raise InputError("channel", c.label, reason=f"is a {c.kind} channel, not acceleration")
    other = [c for c in picked if c.vehicle not in (vehicle, None)]
    if other:
        raise InputError(
            "channel",
            ", ".join(str(c.number) for c in other),
            reason=f"belongs to another test object than vehicle {vehicle}",
        )
    return picked


def analyse_test(
    path: str | Path,
    *,
    vehicle: int | None = None,
    channels: Sequence[int] | None = None,
    column: int | str | None = None,
    cfc: float | None = 60,
    impact_speed: Any = None,
    mass: Any = None,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
    contact_end_from: str = "relative_velocity",
    pre_trigger_offset: str = "remove",
    acceleration_unit: str = "display",
    severity: bool = False,
    unit: str | None = None,
    time_unit: str | None = None,
    name: str | None = None,
    title: str | None = None,
) -> AnalysisOutput:
    """Read a crash test, filter it and analyse its pulse(s).

    Parameters
    ----------
    path
        NHTSA test folder or ``.EV5`` file, ISO-MME folder or ``.mme`` file,
        or a CSV pulse (time, one or more acceleration columns).
    vehicle
        Vehicle to analyse in a barrier test (default 1). Leave it out for a
        vehicle-to-vehicle test: both vehicles are analysed together.
    channels
        Channel numbers of the x accelerometer(s) to use (averaged); in a
        vehicle-to-vehicle test, channels of both vehicles; in a CSV pulse the
        numbers of acceleration columns. Default: :func:`default_channels`.
    column
        CSV only: the acceleration column, by header name or number (from 1,
        the time column not counted); needed when the file has several.
    cfc
        CFC filter class, Hz (60 by default, J211's class for vehicle
        structure integration); ``None`` for the raw record.
    impact_speed
        Impact speed, m/s; default the file's. A CSV pulse without it gives
        ΔV only (the integral of the acceleration); the velocity, crush,
        restitution and spring diagram need it.
    mass
        Test mass, kg; default the file's (needed for the barrier force check
        and the spring stiffnesses in N/m).
    start_time, end_time
        Pulse window, s (see :func:`crashrecon.core.pulse.analyse_pulse`).
    at
        Instant ΔV, rebound and k are read at: ``"end_of_contact"`` (default),
        ``"max_delta_v"``, ``"end_of_record"`` or a time in s.
    contact_end_from
        Two vehicles: ``"relative_velocity"`` (default) or ``"force"``.
    pre_trigger_offset
        ``"remove"`` (default: subtract the mean of the samples before t = 0
        from every channel, when the record has them) or ``"keep"``.
    acceleration_unit
        Figures' acceleration axis: ``"display"`` (the unit system's, m/s² or
        ft/s²) or ``"g"``.
    severity
        Add the occupant severity indices of the pulse (ASI, THIV/PHD,
        OIV/ORA, OLC) from the vehicle's x acceleration.
    unit, time_unit
        Units of a CSV pulse (``"g"``, ``"m/s^2"``, ``"ft/s^2"``; ``"s"``, the
        default, or ``"ms"``). ``unit`` is required for a CSV pulse; both are
        refused for NHTSA and ISO-MME tests, which carry their units (except
        ``time_unit="s"``, the CLI's default, which is what they use).
    name, title
        The output's name and heading (default ``pulse-<test number>`` and a
        title from the file).

    Returns
    -------
    crashrecon.output.AnalysisOutput
        ``result`` is a :class:`CrashTestPulse` of the core results
        (``pulse``, ``spring_diagram``, ``barrier``, ``delta_v`` when there is
        no impact speed; or ``pair`` for two vehicles; ``severity`` when asked
        for).

    Raises
    ------
    DataFileError
        Unreadable test, or no suitable channel.
    InputError
        Bad options (a vehicle that is not in the test, a channel of the
        wrong kind, a missing CSV unit or column, units given for a format
        that has its own, an unknown reading instant).
    NoSolutionError
        The vehicle does not stop against the barrier (see
        :func:`crashrecon.core.pulse.analyse_pulse`).
    """
    x = read_test_inputs(
        path,
        vehicle=vehicle,
        channels=channels,
        column=column,
        cfc=cfc,
        impact_speed=impact_speed,
        mass=mass,
        start_time=start_time,
        end_time=end_time,
        at=at,
        contact_end_from=contact_end_from,
        pre_trigger_offset=pre_trigger_offset,
        acceleration_unit=acceleration_unit,
        severity=severity,
        unit=unit,
        time_unit=time_unit,
        name=name,
        title=title,
    )
    adapter = CrashTestPulseAdapter()
    return adapter.present(None, None, x, adapter.compute(x))


def read_test_inputs(
    path: str | Path,
    *,
    vehicle: int | None = None,
    channels: Sequence[int] | None = None,
    column: int | str | None = None,
    cfc: float | None = 60,
    impact_speed: Any = None,
    mass: Any = None,
    start_time: float = 0.0,
    end_time: float | None = None,
    at: str | float = "end_of_contact",
    contact_end_from: str = "relative_velocity",
    pre_trigger_offset: str = "remove",
    acceleration_unit: str = "display",
    severity: bool = False,
    unit: str | None = None,
    time_unit: str | None = None,
    name: str | None = None,
    title: str | None = None,
    prefix: str | None = None,
) -> CoreInputs:
    """Step (a) of :func:`analyse_test` (its parameters, see there): the test read
    once, its pulse(s) conditioned, and the core inputs with what the file says.

    ``impact_speed`` and ``mass``, when given, are read from ``prefix.impact_speed``
    and ``prefix.mass`` (a case file's ``analyses.<name>``; None from the CLI),
    the inputs a Monte-Carlo run may draw; the record itself is one measurement
    and travels without a path.
    """
    from crashrecon.analyses.signals import csv_units
    from crashrecon.io import detect_format, read_test

    for option, value, allowed in (
        ("pre_trigger_offset", pre_trigger_offset, PRE_TRIGGER_OFFSET),
        ("acceleration_unit", acceleration_unit, ACCELERATION_UNITS),
        ("contact_end_from", contact_end_from, core.CONTACT_END_FROM),
    ):
        if value not in allowed:
            raise InputError(option, repr(value), reason="is not one of " + ", ".join(allowed))
    fmt = detect_format(path)
    if time_unit == "s" and fmt != "csv":
        time_unit = None  # the CLI passes its default "s"; it is what these formats use
    if column is not None and fmt != "csv":
        raise InputError(
            "column",
            repr(column),
            reason=f"applies to CSV files only; choose {fmt} channels by number (channels)",
        )
    test = read_test(path, **csv_units(path, unit, time_unit, "unit", "time_unit"))
    label = test.info.test_number or Path(path).stem
    if vehicle is not None:
        numbers = [vi.number for vi in test.vehicles] or [1]  # a CSV pulse is one vehicle
        if isinstance(vehicle, bool) or vehicle not in numbers:
            raise InputError(
                "vehicle",
                vehicle,
                reason=f"is not a vehicle of test {label}; its vehicles are "
                + ", ".join(str(n) for n in numbers)
                + (" (0 is the barrier)" if test.barrier is not None else ""),
            )
    opts = _Options(
        cfc, start_time, end_time, at, contact_end_from, pre_trigger_offset, acceleration_unit
    )
    x = CoreInputs()
    for key, value in (("test", test), ("label", label), ("opts", opts), ("severity", severity)):
        x.read(key, value)
    x.read("name", name)
    x.read("title", title)
    pair = vehicle is None and len(test.vehicles) >= 2 and test.barrier is None
    if pair:
        for field, given in (("impact_speed", impact_speed), ("mass", mass)):
            if given is not None:  # never silently replaced by the file's values
                raise InputError(
                    field,
                    None,
                    reason="applies to one vehicle against a barrier; a vehicle-to-vehicle "
                    "test takes both vehicles' speeds and masses from the file (leave it "
                    "out, or give vehicle: 1 or 2 for one vehicle's pulse)",
                )
        _read_pair(x, test, channels, opts)
    else:
        if vehicle is not None and len(test.vehicles) >= 2 and test.barrier is None:
            raise InputError(
                "vehicle",
                vehicle,
                reason="is part of a vehicle-to-vehicle test, whose vehicles do not stop "
                "against a barrier; leave the vehicle out to analyse both together",
            )
        number = 1 if vehicle is None else vehicle
        _read_single(x, test, number, channels, column, impact_speed, mass, opts, prefix)
    return x


PRE_TRIGGER_OFFSET = ("remove", "keep")
#: ``acceleration_unit`` values of the figures.
ACCELERATION_UNITS = ("display", "g")


@dataclasses.dataclass(frozen=True)
class _Options:
    cfc: float | None
    start_time: float
    end_time: float | None
    at: str | float
    contact_end_from: str
    offset: str
    acceleration_unit: str

    def conditioning(self) -> str:
        filt = f"CFC {self.cfc:g}" if self.cfc is not None else "unfiltered"
        kept = "pre-trigger offset kept" if self.offset == "keep" else "pre-trigger offset removed"
        return f"{filt}; {kept}"


def _vehicle_info(test: Any, number: int):
    try:
        return test.vehicle(number)
    except DataFileError:
        if test.format == "csv":
            return None
        raise


def _vehicle_label(number: int, info: Any) -> str:
    """``vehicle 1 (2018)``: NHTSA files code make and model as numbers, so only the year."""
    year = getattr(info, "year", None)
    return f"vehicle {number} ({year})" if year else f"vehicle {number}"


_INSTANT_NAMES = {
    "end_of_contact": "end of contact",
    "max_delta_v": "largest ΔV",
    "end_of_record": "end of the record",
    "time": "given time",
}


def _reading_text(r: Any) -> str:
    """``end of contact (barrier load cells: largest accumulated ∫F dt)``."""
    return f"{_INSTANT_NAMES[r.reading_instant]} ({r.reading_method})"


def _barrier_force(test, t, m, opts, warnings):
    """The wall's total force (N, positive in compression) on the pulse's time base, or None."""
    from crashrecon.core import signals

    if m is None or test.barrier is None:
        return None
    try:
        wall = test.barrier_force()
    except DataFileError:
        return None
    force = -wall.force  # NHTSA/ISO wall Fx is negative in compression
    if opts.offset == "remove" and np.any(wall.time < 0):
        force = signals.remove_offset(wall.time, force)
    if opts.cfc is not None:
        force = signals.cfc_filter(force, signals.uniform_sampling_interval(wall.time), opts.cfc)
    if not (wall.time.shape == t.shape and np.allclose(wall.time, t, rtol=0, atol=1e-9)):
        warnings.append("barrier force is on another time base; force check skipped")
        return None
    if wall.excluded:
        warnings.append(
            f"{len(wall.excluded)} barrier cell(s) left out of the force sum "
            f"({', '.join(e.location for e in wall.excluded)}): "
            + "; ".join(e.reason for e in wall.excluded)
        )
    return force


def _read_single(x, test, number, numbers, column, impact_speed, mass, opts, prefix) -> None:
    """Step (a) of a barrier test or a CSV pulse: the vehicle's pulse (and the wall's
    force), its impact speed and mass (from ``prefix`` when the case gives them)."""
    info = _vehicle_info(test, number)
    chans = _pick(test, number, numbers, column)
    v0, v0_path = impact_speed, None if prefix is None else f"{prefix}.impact_speed"
    if v0 is None:
        v0_path = None  # the file's value: one measurement, not drawn
        if info is not None:
            v0 = info.impact_speed
        if v0 is None:
            v0 = chans[0].initial_velocity
    if v0 is None and test.format != "csv":
        raise InputError(
            "impact_speed", None, reason="is not in the file; give it (e.g. --speed '48.3 km/h')"
        )
    m, m_path = mass, None if prefix is None else f"{prefix}.mass"
    if m is None:
        m, m_path = (info.test_mass if info is not None else None), None
    t, a = _condition(chans, opts.cfc, opts.offset)
    warnings: list[str] = []
    who = _vehicle_label(number, info)
    x.read("info", info)
    x.read("who", who)
    x.read(
        "note",
        f"{', '.join(c.label for c in chans)}; {opts.conditioning()}; window from "
        f"{opts.start_time:g} s",
    )
    x.read("time", t)
    x.read("acceleration", a)
    if v0 is None:
        x.read("layout", "delta_v")  # mass is of no use without a speed: not read
    else:
        x.read("layout", "barrier")
        x.read("impact_speed", v0, v0_path)
        x.read("mass", m, m_path)
        x.read("barrier_force", _barrier_force(test, t, m, opts, warnings))
    x.read("read_warnings", tuple(warnings))


def _read_pair(x, test, numbers, opts) -> None:
    """Step (a) of a vehicle-to-vehicle test: both pulses, speeds and masses, the file's."""
    infos = (test.vehicle(1), test.vehicle(2))
    if numbers:
        picked = [test.channel(number=n) for n in numbers]
        by_vehicle = {
            1: [c for c in picked if c.vehicle == 1],
            2: [c for c in picked if c.vehicle == 2],
        }
        for k, chans in by_vehicle.items():
            if not chans:
                raise InputError(
                    "channel",
                    ", ".join(map(str, numbers)),
                    reason=f"names no channel of vehicle {k}; give one per vehicle",
                )
    else:
        by_vehicle = {1: default_channels(test, 1), 2: default_channels(test, 2)}
    t1, a1 = _condition(by_vehicle[1], opts.cfc, opts.offset)
    t2, a2 = _condition(by_vehicle[2], opts.cfc, opts.offset)
    if t1.shape != t2.shape or not np.allclose(t1, t2, rtol=0, atol=1e-9):
        raise DataFileError(f"{test.source}: the two vehicles' channels have different time bases")
    v1 = infos[0].impact_speed
    if v1 is None:
        raise InputError("impact_speed", None, reason="of vehicle 1 is not in the file")
    # The partner's x axis points along or against vehicle 1's travel; the impulse on it
    # is along vehicle 1's travel, which fixes the sign (a head-on partner is reversed).
    i0 = np.searchsorted(t2, opts.start_time)
    i1 = t2.size if opts.end_time is None else np.searchsorted(t2, opts.end_time, side="right")
    own = float(np.trapezoid(a2[i0:i1], t2[i0:i1]))
    x.read("layout", "pair")
    x.read("infos", infos)
    x.read("names", tuple(_vehicle_label(i.number, i) for i in infos))
    x.read(
        "channel_text",
        "; ".join(
            f"vehicle {k}: " + ", ".join(c.label for c in chans) for k, chans in by_vehicle.items()
        ),
    )
    x.read("time", t1)
    x.read("acceleration_1", a1)
    x.read("acceleration_2", a2)  # as recorded (the severity of its own pulse)
    x.read("sign", 1.0 if own >= 0 else -1.0)
    # the file's speeds and masses: one test, not drawn (impact_speed and mass of a
    # case apply to one vehicle against a barrier)
    x.read("v1", v1)
    x.read("v2", infos[1].impact_speed or 0.0)
    x.read("m1", infos[0].test_mass)
    x.read("m2", infos[1].test_mass)
    x.read("read_warnings", ())


# --------------------------------------------------------------------------- (b) result


@dataclasses.dataclass(frozen=True)
class PulseSeverity(Result):
    """Occupant severity indices of one x-acceleration record (vehicle frame), SI:
    the core's results (:mod:`crashrecon.core.severity`), ``None`` for an index the
    record does not give (``missing`` says why, one line per index)."""

    asi: sev.AccelerationSeverity | None = None
    thiv: sev.HeadImpact | None = None
    oiv: sev.FlailSpace | None = None
    olc: sev.OccupantLoad | None = None
    missing: str = ""

    def to_dict(self) -> dict[str, Any]:
        return to_builtin({k: getattr(self, k) for k in ("asi", "thiv", "oiv", "olc")})


@dataclasses.dataclass(frozen=True)
class CrashTestPulse(Result):
    """The core results of a measured crash test (SI; ``None`` where the layout
    has none; :mod:`crashrecon.core.pulse`).

    A barrier test or CSV pulse with an impact speed: ``pulse``,
    ``spring_diagram`` (None when the record has none: ``why_no_spring_diagram``),
    ``barrier`` (load-cell wall), ``bilinear_spring`` (with a mass); without an
    impact speed ``delta_v`` alone; two vehicles ``pair``. ``severity`` (one
    vehicle) or ``severity_vehicle_1`` and ``severity_vehicle_2``: the occupant
    severity indices of the pulse(s), when asked for.
    """

    pulse: core.PulseAnalysis | None = None
    spring_diagram: core.PulseSpringDiagram | None = None
    barrier: core.BarrierTest | None = None
    bilinear_spring: IdealisedLaw | None = None
    delta_v: core.PulseDeltaV | None = None
    pair: core.TwoVehiclePulses | None = None
    severity: PulseSeverity | None = None
    severity_vehicle_1: PulseSeverity | None = None
    severity_vehicle_2: PulseSeverity | None = None
    why_no_spring_diagram: str | None = None
    why_no_bilinear_spring: str | None = None

    def _keys(self) -> tuple[str, ...]:
        if self.pair is not None:
            keys: tuple[str, ...] = ("pair",)
        elif self.delta_v is not None:
            keys = ("delta_v", "pulse", "spring_diagram", "barrier")
        else:
            keys = ("pulse", "spring_diagram", "barrier")
            keys += ("bilinear_spring",) if self.bilinear_spring is not None else ()
        severities = ("severity", "severity_vehicle_1", "severity_vehicle_2")
        return keys + tuple(k for k in severities if getattr(self, k) is not None)

    def to_dict(self) -> dict[str, Any]:
        """The results of the layout (the JSON's ``result``), in SI."""
        out = {}
        for key in self._keys():
            value = getattr(self, key)
            out[key] = value.to_dict() if hasattr(value, "to_dict") else to_builtin(value)
        return out


def _window(x: CoreInputs) -> dict[str, Any]:
    o = x.opts
    return {"start_time": o.start_time, "end_time": o.end_time, "at": o.at}


def _records(x: CoreInputs) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """``(result key, who, time, acceleration)`` of the pulse(s), for the severity."""
    if x.layout == "pair":
        return [
            ("severity_vehicle_1", x.names[0], x.time, x.acceleration_1),
            ("severity_vehicle_2", x.names[1], x.time, x.acceleration_2),
        ]
    return [("severity", x.who, x.time, x.acceleration)]


def _compute_single(x: CoreInputs) -> dict[str, Any]:
    window = _window(x)
    if x.layout == "delta_v":
        return {"delta_v": core.pulse_delta_v(x.time, x.acceleration, **window)}
    out: dict[str, Any] = {}
    t, a, v0, m = x.time, x.acceleration, x.impact_speed, x.mass
    barrier = None
    if x.barrier_force is not None:
        barrier = core.analyse_barrier_test(t, x.barrier_force, a, v0, m, **window)
    p = barrier.pulse if barrier is not None else core.analyse_pulse(t, a, v0, **window)
    out.update(pulse=p, barrier=barrier)
    try:
        out["spring_diagram"] = diagram = core.spring_diagram(p)
    except NoSolutionError as exc:
        diagram = None
        out["why_no_spring_diagram"] = str(exc)
    if diagram is not None and m is not None:
        try:
            out["bilinear_spring"] = core.bilinear_equivalent(diagram, m)
        except (InputError, NoSolutionError) as exc:
            # e.g. a stated impact speed far from the record's: no consistent spring
            out["why_no_bilinear_spring"] = str(exc)
    return out


def _compute_pair(x: CoreInputs) -> dict[str, Any]:
    o = x.opts
    pair = core.analyse_two_vehicle_pulses(
        x.time,
        x.acceleration_1,
        x.sign * x.acceleration_2,
        x.v1,
        x.v2,
        x.m1,
        x.m2,
        start_time=o.start_time,
        end_time=o.end_time,
        at=o.at,
        contact_end_from=o.contact_end_from,
    )
    return {"pair": pair}


# --------------------------------------------------------------------------- (c) tables


def _checks_single(x: CoreInputs, res: CrashTestPulse) -> list[Check]:
    p, diagram, barrier, info = res.pulse, res.spring_diagram, res.barrier, x.info
    checks: list[Check] = []
    if p is None:
        return checks
    if info is not None and info.max_crush:
        checks.append(
            Check(
                "maximum dynamic crush exceeds the measured static crush",
                p.max_crush > info.max_crush,
                v(p.max_crush, "crush"),
                v(info.max_crush, "crush"),
                "dynamic > static",
                "the structure springs back after the impact",
            )
        )
    if diagram is not None:
        checks.append(
            Check(
                "area of the spring diagram equals v0²/2 · (1 − k²)",
                np.abs(diagram.energy_residual) < 1e-3,
                v(diagram.enclosed_area, "energy_per_mass"),
                v(diagram.expected_enclosed_area, "energy_per_mass"),
                "1e-3 relative",
                "areas integrated over the crush against the energy from the velocity",
            )
        )
    if barrier is not None:
        checks += [
            Check(
                "barrier impulse equals the vehicle's momentum change m·ΔV",
                np.abs(barrier.impulse_ratio - 1.0) <= 0.05,
                v(barrier.impulse, "impulse"),
                v(barrier.momentum_change, "impulse"),
                "5 %",
                "independent sensors, both to the reading time; missing cells and tyre forces",
            ),
            Check(
                "barrier impulse to maximum crush equals m·v0 (the file's speed)",
                np.abs(barrier.compression_impulse_ratio - 1.0) <= 0.05,
                v(barrier.compression_impulse, "impulse"),
                v(barrier.impact_momentum, "impulse"),
                "5 %",
            ),
            Check(
                "barrier work ∫F ds against the energy lost",
                None,
                v(barrier.barrier_work, "energy"),
                v(barrier.energy_loss, "energy"),
                "",
                "informative: the wall force acts on the front structure, not on the "
                "instrumented point",
            ),
        ]
    return checks


def _check_pair(r: core.TwoVehiclePulses) -> Check:
    return Check(
        "momentum: m1·Δv1 = −m2·Δv2 at the one reading time",
        np.abs(r.momentum_residual) <= 0.10,
        v(r.momentum1, "impulse"),
        v(-r.momentum2, "impulse"),
        "10 %",
        "c.g. sensors of a real test: yaw, offset angle, spikes",
    )


def _severity_of(t: np.ndarray, a: np.ndarray) -> PulseSeverity:
    """ASI, THIV/PHD, OIV/ORA and OLC of one x-acceleration record (vehicle frame)."""
    out: dict[str, Any] = {}
    missing: list[str] = []
    for key, fn in (
        ("asi", lambda: sev.acceleration_severity_index(t, a, keep_histories=False)),
        ("thiv", lambda: sev.theoretical_head_impact(t, a, keep_histories=False)),
        ("oiv", lambda: sev.flail_space(t, a, keep_histories=False)),
        ("olc", lambda: sev.occupant_load_criterion(t, a, keep_histories=False)),
    ):
        try:
            out[key] = fn()
        except CrashReconError as exc:
            out[key] = None
            missing.append(f"{key.upper()}: {exc}")
    return PulseSeverity(**out, missing="\n".join(missing))


def _compute_severity(x: CoreInputs) -> dict[str, PulseSeverity]:
    """The severity indices of each pulse in the window (the record's: nothing drawn)."""
    o = x.opts
    out = {}
    for key, _who, t, a in _records(x):
        end = t[-1] if o.end_time is None else o.end_time
        keep = (t >= o.start_time) & (t <= end)
        out[key] = _severity_of(t[keep] - o.start_time, a[keep])
    return out


def _present_barrier(x: CoreInputs, res: CrashTestPulse, checks: list[Check]) -> AnalysisOutput:
    test, label, who, opts = x.test, x.label, x.who, x.opts
    p, diagram, barrier, law = res.pulse, res.spring_diagram, res.barrier, res.bilinear_spring
    warnings = list(x.read_warnings)
    if res.why_no_spring_diagram is not None:
        warnings.append(f"no spring diagram: {res.why_no_spring_diagram}")
    if test.barrier is None and test.format != "csv":
        warnings.append(
            "no barrier record: the displacement is crush only against a rigid barrier"
        )
    tables = [
        Table(
            f"Pulse of {who}",
            ("quantity", "value"),
            (
                ("impact speed v0", v(p.impact_speed, "speed")),
                ("ΔV read at", _reading_text(p)),
                ("reading time", v(p.reading_time, "time")),
                ("ΔV = ∫b dt to the reading time", v(p.delta_v, "speed")),
                ("rebound speed", v(p.rebound_speed, "speed")),
                ("restitution k = ΔV/v0 − 1", v(p.restitution)),
                ("largest ΔV", v(p.max_delta_v, "speed")),
                ("time of largest ΔV", v(p.time_of_max_delta_v, "time")),
                ("time of maximum crush (v = 0)", v(p.time_of_max_crush, "time")),
                ("maximum dynamic crush", v(p.max_crush, "crush")),
                ("displacement at the reading time", v(p.permanent_crush, "crush")),
                ("pulse duration (to the reading time)", v(p.pulse_duration, "time")),
                ("peak deceleration", v(p.peak_deceleration, "acceleration")),
                ("peak deceleration / g", v(p.peak_deceleration / STANDARD_GRAVITY)),
                ("time of peak deceleration", v(p.time_of_peak_deceleration, "time")),
                ("mean deceleration ΔV/duration", v(p.mean_deceleration, "acceleration")),
            ),
            note=x.note,
        )
    ]
    if diagram is not None:
        rows = [
            ("loading area ∫b ds (to maximum crush)", v(diagram.loading_area, "energy_per_mass")),
            ("returned area (unloading)", v(diagram.returned_area, "energy_per_mass")),
            ("enclosed area (energy lost per mass)", v(diagram.enclosed_area, "energy_per_mass")),
            ("v0²/2 · (1 − k²)", v(diagram.expected_enclosed_area, "energy_per_mass")),
            (
                "equal-area loading c/m = ω²",
                v(diagram.loading_stiffness_per_mass, "frequency_squared"),
            ),
            ("ω", v(diagram.angular_frequency, "angular_frequency")),
            ("compression time π/(2ω)", v(diagram.compression_duration, "time")),
            (
                "equal-area unloading c′/m = Ω²",
                v(diagram.unloading_stiffness_per_mass, "frequency_squared"),
            ),
            ("permanent set Δ", v(diagram.permanent_set, "crush")),
            ("restitution from the areas", v(diagram.restitution_from_areas)),
        ]
        if res.why_no_bilinear_spring is not None:
            warnings.append(f"no equivalent bilinear spring: {res.why_no_bilinear_spring}")
        if law is not None:
            rows += [
                ("loading stiffness c", v(law.loading_stiffness, "stiffness")),
                ("unloading stiffness c′", v(law.unloading_stiffness, "stiffness")),
            ]
        tables.append(Table("Spring diagram (§5)", ("quantity", "value"), tuple(rows)))
    if barrier is not None:
        tables.append(
            Table(
                "Load-cell barrier",
                ("quantity", "value"),
                (
                    ("peak barrier force", v(barrier.peak_force, "force")),
                    ("time of peak force", v(barrier.time_of_peak_force, "time")),
                    ("end of contact (largest ∫F dt)", v(barrier.contact_end_time, "time")),
                    ("displacement at end of contact", v(barrier.crush_at_contact_end, "crush")),
                    ("impulse ∫F dt to the reading time", v(barrier.impulse, "impulse")),
                    ("m·ΔV (accelerometer)", v(barrier.momentum_change, "impulse")),
                    ("impulse to maximum crush", v(barrier.compression_impulse, "impulse")),
                    ("m·v0", v(barrier.impact_momentum, "impulse")),
                    ("work ∫F ds (to the reading time)", v(barrier.barrier_work, "energy")),
                    ("m v0²/2 · (1 − k²)", v(barrier.energy_loss, "energy")),
                    ("test mass", v(barrier.mass, "mass")),
                ),
            )
        )
    g = opts.acceleration_unit
    figures = [
        FigureSpec(
            "deceleration",
            "Deceleration against time (Fig. 1)",
            lambda units: _plots().deceleration_history(p, units, acceleration_unit=g),
        ),
        FigureSpec(
            "velocity", "Velocity against time", lambda units: _plots().velocity_history(p, units)
        ),
        FigureSpec(
            "displacement",
            "Displacement against time",
            lambda units: _plots().displacement_history(p, units),
        ),
        FigureSpec(
            "spring-diagram",
            "Spring diagram (Fig. 2)",
            lambda units: _plots().spring_diagram(p, diagram, units, acceleration_unit=g),
        ),
    ]
    if barrier is not None:
        figures.append(
            FigureSpec(
                "force-deflection",
                "Barrier force against crush",
                lambda units: _plots().force_deflection(barrier, units),
            )
        )
    return AnalysisOutput(
        name=f"pulse-{label}",
        type=TYPE,
        title=f"Crash pulse of test {label}, {who}: {test.info.title}".rstrip(": "),
        result=res,
        tables=tuple(tables),
        checks=tuple(checks),
        warnings=tuple(warnings),
        method=METHOD_BARRIER,
        assumptions=ASSUMPTIONS_BARRIER,
        references=REFERENCES,
        figures=tuple(figures),
    )


def _present_delta_v(x: CoreInputs, res: CrashTestPulse) -> AnalysisOutput:
    """A pulse without an impact speed: ΔV, the integral of the acceleration, alone."""
    dv, who = res.delta_v, x.who
    table = Table(
        f"Velocity change of {who}",
        ("quantity", "value"),
        (
            ("ΔV read at", _reading_text(dv)),
            ("reading time", v(dv.reading_time, "time")),
            ("ΔV = ∫b dt to the reading time", v(dv.delta_v, "speed")),
            ("largest ΔV", v(dv.max_delta_v, "speed")),
            ("time of largest ΔV", v(dv.time_of_max_delta_v, "time")),
            ("pulse duration (to the reading time)", v(dv.pulse_duration, "time")),
            ("peak deceleration", v(dv.peak_deceleration, "acceleration")),
            ("peak deceleration / g", v(dv.peak_deceleration / STANDARD_GRAVITY)),
            ("time of peak deceleration", v(dv.time_of_peak_deceleration, "time")),
            ("mean deceleration ΔV/duration", v(dv.mean_deceleration, "acceleration")),
        ),
        note=x.note,
    )
    g = x.opts.acceleration_unit
    return AnalysisOutput(
        name=f"pulse-{x.label}",
        type=TYPE,
        title=f"Crash pulse of {x.label}, {who}",
        result=res,
        tables=(table,),
        warnings=(
            *x.read_warnings,
            "no impact speed given: ΔV is the integral of the acceleration and needs none; the "
            "velocity, the crush, the restitution and the spring diagram do (give impact_speed, "
            "or --speed)",
        ),
        method=METHOD_BARRIER,
        assumptions=ASSUMPTIONS_BARRIER,
        references=REFERENCES,
        figures=(
            FigureSpec(
                "deceleration",
                "Deceleration against time (Fig. 1)",
                lambda units: _plots().deceleration_history(dv, units, acceleration_unit=g),
            ),
        ),
    )


def _present_pair(x: CoreInputs, res: CrashTestPulse, check: Check) -> AnalysisOutput:
    r, names, infos = res.pair, x.names, x.infos
    warnings = [
        "vehicle 2's x axis is taken "
        + ("along" if x.sign > 0 else "against")
        + " vehicle 1's travel, from the sign of its velocity change",
    ]
    crab = infos[1].crab_angle
    if crab:
        warnings.append(
            f"vehicle 2 stands at {np.degrees(crab):.0f}° to the common axis; its x acceleration "
            "is used unprojected"
        )
    reached = bool(np.all(r.common_velocity_reached))
    if not reached:
        warnings.append(
            "the vehicles do not reach a common velocity (they slide past each other): the "
            "'restitution' is only a ratio of speeds and the maximum crush is not defined"
        )
    tables = (
        Table(
            "Vehicles (common axis: vehicle 1's direction of travel)",
            ("quantity", names[0], names[1]),
            (
                ("mass", v(x.m1, "mass"), v(x.m2, "mass")),
                ("velocity before", v(x.v1, "speed"), v(x.v2, "speed")),
                ("ΔV at the reading time", v(r.delta_v1, "speed"), v(r.delta_v2, "speed")),
                ("velocity after", v(r.v1_after, "speed"), v(r.v2_after, "speed")),
                ("momentum change m·ΔV", v(r.momentum1, "impulse"), v(r.momentum2, "impulse")),
                (
                    "largest |ΔV| (informative)",
                    v(r.max_delta_v1, "speed"),
                    v(r.max_delta_v2, "speed"),
                ),
                (
                    "time of largest |ΔV|",
                    v(r.time_of_max_delta_v1, "time"),
                    v(r.time_of_max_delta_v2, "time"),
                ),
            ),
            note=f"{x.channel_text}; {x.opts.conditioning()}",
        ),
        Table(
            "Impact",
            ("quantity", "value"),
            (
                ("ΔV of both read at", _reading_text(r)),
                ("reading time (one for both)", v(r.reading_time, "time")),
                ("closing speed", v(r.closing_speed, "speed")),
                ("separation speed v2' − v1'", v(r.separation_speed, "speed")),
                ("separation / closing speed", v(r.restitution)),
                ("common velocity reached", "yes" if reached else "no"),
                # undefined when they slide past each other (see the warning)
                (
                    "time of maximum mutual approach",
                    v(r.time_of_max_crush, "time") if reached else "not reached",
                ),
                ("mutual approach then", v(r.max_crush, "crush") if reached else "not reached"),
                ("momentum residual at the reading time", v(r.momentum_residual)),
                (
                    "largest momentum residual during the contact (the records' scatter)",
                    v(r.momentum_residual_max),
                ),
            ),
        ),
    )
    if not check.passed:
        warnings.append(
            "the two records disagree with the conservation of momentum at the one reading "
            f"time (residual {float(np.max(np.abs(r.momentum_residual))):.0%}); during the "
            f"contact the momentum sum, zero for exact records, reaches "
            f"{float(np.max(r.momentum_residual_max)):.0%}: sensors off the c.g., yaw, the "
            "angle between the vehicles or a sensor spike"
        )
    figures = (
        FigureSpec(
            "velocities",
            "Velocities of both vehicles",
            lambda units: _plots().two_vehicle_velocities(r, names, units),
        ),
        FigureSpec(
            "mutual-approach",
            "Mutual approach",
            lambda units: _plots().relative_displacement(r, units),
        ),
    )
    return AnalysisOutput(
        name=f"pulse-{x.label}",
        type=TYPE,
        title=f"Crash pulses of test {x.label}: {x.test.info.title}".rstrip(": "),
        result=res,
        tables=tables,
        checks=(check,),
        warnings=tuple(warnings),
        method=METHOD_PAIR,
        assumptions=ASSUMPTIONS_PAIR,
        references=REFERENCES,
        figures=figures,
    )


SEVERITY_NOTE = (
    "From the x accelerometer(s) of the pulse only, in the vehicle frame: y, z and the yaw rate "
    "are taken as zero, so the ASI is that of ā_x alone (|ā_x|/12 g: a lower bound of the "
    "three-axis ASI, which needs the y and z channels), THIV/PHD and OIV/ORA are longitudinal "
    "(EN 1317-1 box and flail space 0.6 m ahead, 0.3 m to the side), OLC with 65 mm free "
    "flight and 235 mm restraint. For all three axes and yaw use the occupant_severity analysis."
)


def _severity_rows(r: PulseSeverity) -> list[tuple[Any, ...]]:
    def g(x: Any) -> Any:
        return v(np.asarray(x) / STANDARD_GRAVITY)

    rows: list[tuple[Any, ...]] = []
    if r.asi is not None:
        rows += [
            ("ASI (EN 1317-1, 50 ms; x only)", v(r.asi.asi), None),
            ("  start of its 50 ms window", v(r.asi.time_of_asi, "time"), None),
        ]
    if r.thiv is not None:
        rows += [
            ("THIV (EN 1317-1)", v(r.thiv.thiv, "speed"), None),
            ("  time of head impact", v(r.thiv.time_of_head_impact, "time"), None),
            (
                "PHD (10 ms, after the head impact)",
                v(r.thiv.phd, "acceleration"),
                g(r.thiv.phd),
            ),
        ]
    if r.oiv is not None:
        o = r.oiv
        rows += [
            (
                "OIV longitudinal (flail space)",
                v(np.abs(o.occupant_impact_velocity_x), "speed"),
                None,
            ),
            ("  time of occupant impact", v(o.time_of_occupant_impact, "time"), None),
            (
                "ORA longitudinal (10 ms)",
                v(o.ridedown_acceleration_x, "acceleration"),
                g(o.ridedown_acceleration_x),
            ),
        ]
    if r.olc is not None:
        rows += [
            ("OLC (Kübler et al.)", v(r.olc.olc, "acceleration"), g(r.olc.olc)),
            ("  end of free flight t1", v(r.olc.free_flight_end_time, "time"), None),
            ("  end of restraint t2", v(r.olc.restraint_end_time, "time"), None),
        ]
    return rows


def _with_severity(out: AnalysisOutput, x: CoreInputs, res: CrashTestPulse) -> AnalysisOutput:
    """``out`` with the tables and warnings of the occupant severity indices."""
    tables = list(out.tables)
    warnings = list(out.warnings)
    for key, who, _t, _a in _records(x):
        r = getattr(res, key)
        tables.append(
            Table(
                f"Occupant severity of {who}",
                ("index", "value", "g"),
                tuple(_severity_rows(r)),
                note=SEVERITY_NOTE,
            )
        )
        warnings += [f"{who}: no {m}" for m in r.missing.splitlines()]
    return dataclasses.replace(
        out,
        tables=tuple(tables),
        warnings=tuple(warnings),
        references=(*out.references, *SEVERITY_REFERENCES),
    )


SEVERITY_REFERENCES = (
    "EN 1317-1:2010 (ASI, THIV, PHD); NCHRP Report 350 / AASHTO MASH (OIV, ORA); Kübler, L., "
    "Gargallo, S., Elsäßer, K., Airbag 2008 (OLC).",
)


def _plots():
    from crashrecon.plots import pulse as plots

    return plots


class CrashTestPulseSpec(AnalysisSpec):
    """A measured crash pulse (§5): ΔV, restitution, crush and spring diagram of a
    barrier test, or both vehicles' ΔV in a vehicle-to-vehicle test."""

    type: Literal["crash_test_pulse"]
    data: str = Field(
        description="NHTSA EV5 folder, ISO-MME folder or CSV file; relative to the case file"
    )
    vehicle: int | None = Field(
        None,
        description="vehicle of a barrier test (default 1); leave out for a vehicle-to-vehicle test",
    )
    channels: list[int] | None = Field(
        None, description="channel numbers of the x accelerometer(s), averaged"
    )
    column: int | str | None = Field(
        None,
        description="CSV only: the acceleration column, by header name or number (from 1, the "
        "time column not counted); needed when the file has several",
    )
    cfc: Literal[60, 180, 600, 1000] | None = Field(
        60, description="CFC filter class, Hz; null for the raw record"
    )
    at: Annotated[
        Literal["end_of_contact", "max_delta_v", "end_of_record"] | Quantity("time"),
        Field(
            description="instant ΔV, rebound and k are read at: end_of_contact (from the "
            "barrier load cells, else the vehicle's own force; two vehicles: contact_end_from), "
            "max_delta_v (one vehicle), end_of_record, or a time such as '120 ms'"
        ),
    ] = "end_of_contact"
    contact_end_from: Literal["relative_velocity", "force"] = Field(
        "relative_velocity",
        description="two vehicles: end of contact at the largest separation speed v2 − v1, or "
        "at the largest accumulated contact impulse ½ (m2 Δv2 − m1 Δv1)",
    )
    pre_trigger_offset: Literal["remove", "keep"] = Field(
        "remove",
        description="remove (subtract the mean of the samples before t = 0 from every channel) "
        "or keep the sensors' zero offset",
    )
    acceleration_unit: Literal["display", "g"] = Field(
        "display",
        description="acceleration axis of the figures: the display units' (m/s², ft/s²) or g",
    )
    severity: bool = Field(
        False,
        description="add the occupant severity indices of the pulse (ASI, THIV/PHD, OIV/ORA, "
        "OLC) from its x acceleration",
    )
    impact_speed: Annotated[
        Quantity("speed", gt=0) | None,
        Field(
            description="impact speed (default: the file's); a CSV pulse without it gives ΔV "
            "only: crush, restitution and the spring diagram need it"
        ),
    ] = None
    mass: Annotated[
        Quantity("mass", gt=0, plausible="vehicle_mass") | None,
        Field(description="test mass (default: the file's)"),
    ] = None
    start_time: Annotated[Quantity("time"), Field(description="start of the pulse window")] = 0.0
    end_time: Annotated[Quantity("time") | None, Field(description="end of the window")] = None
    unit: str | None = Field(None, description="CSV only: g, m/s^2 or ft/s^2")
    time_unit: Literal["s", "ms"] | None = Field(
        None, description="CSV only: unit of the time column (default s)"
    )

    @model_validator(mode="after")
    def _window(self):
        from crashrecon.distributions import Distribution

        # The record is one realisation: its window is a choice, not an uncertain input.
        for name in ("start_time", "end_time", "at"):
            if isinstance(getattr(self, name), Distribution):
                raise ValueError(
                    f"{name} cannot be uncertain (a distribution) in crash_test_pulse: it "
                    "windows one measured record; give a fixed time such as '250 ms'"
                )
        if self.end_time is not None and not self.end_time > self.start_time:
            raise ValueError("end_time must be after start_time")
        return self


@register_analysis(
    TYPE, CrashTestPulseSpec, "Measured crash pulse: ΔV, restitution, crush, spring diagram (§5)"
)
class CrashTestPulseAdapter(Adapter):
    """The three steps of a measured crash test; :func:`analyse_test` (the
    ``crashrecon pulse`` command) runs the same steps on a path and options."""

    def inputs(self, spec: CrashTestPulseSpec, case: Case) -> CoreInputs:
        from crashrecon.case import resolve_data_path

        index = next(i for i, a in enumerate(case.analyses) if a.name == spec.name)
        path = resolve_data_path(spec.data, case, f"analyses[{index}].data")
        return read_test_inputs(
            path,
            vehicle=spec.vehicle,
            channels=spec.channels,
            column=spec.column,
            cfc=None if spec.cfc is None else float(spec.cfc),
            at=spec.at,
            contact_end_from=spec.contact_end_from,
            pre_trigger_offset=spec.pre_trigger_offset,
            acceleration_unit=spec.acceleration_unit,
            severity=spec.severity,
            impact_speed=spec.impact_speed,
            mass=spec.mass,
            start_time=spec.start_time,
            end_time=spec.end_time,
            unit=spec.unit,
            time_unit=spec.time_unit,
            name=spec.name,
            title=spec.title or None,
            prefix=f"analyses.{spec.name}",
        )

    def compute(self, x: CoreInputs) -> CrashTestPulse:
        found = _compute_pair(x) if x.layout == "pair" else _compute_single(x)
        if x.severity:
            found.update(_compute_severity(x))
        return CrashTestPulse(**found)

    def checks(
        self, spec: Any, case: Any, x: CoreInputs, res: CrashTestPulse
    ) -> tuple[Check, ...]:
        if x.layout == "pair":
            return (_check_pair(res.pair),)
        return tuple(_checks_single(x, res))

    def present(self, spec: Any, case: Any, x: CoreInputs, res: CrashTestPulse) -> AnalysisOutput:
        """(c) of ``x`` alone: ``spec`` and ``case`` may be None (:func:`analyse_test`)."""
        checks = self.checks(spec, case, x, res)
        if x.layout == "pair":
            out = _present_pair(x, res, checks[0])
        elif x.layout == "delta_v":
            out = _present_delta_v(x, res)
        else:
            out = _present_barrier(x, res, list(checks))
        if x.severity:
            out = _with_severity(out, x, res)
        return dataclasses.replace(out, name=x.name or out.name, title=x.title or out.title)
