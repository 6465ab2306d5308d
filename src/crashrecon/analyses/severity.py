"""Case-file analysis ``occupant_severity``: ASI, THIV/PHD, OIV/ORA and OLC of a pulse.

The pulse is one of

- ``measured``: a crash test (NHTSA EV5, ISO-MME or CSV, read with
  :mod:`crashrecon.io`); the x accelerometers are the ones the pulse analysis
  uses (:func:`crashrecon.analyses.crash_pulse.default_channels`, averaged) unless
  named, with optional y accelerometer and yaw-rate channels; the pre-trigger
  offset is removed and the channels are CFC-filtered;
- ``table``: a tabulated acceleration history;
- ``spring``: the closed-form spring model of paper §6–7
  (:func:`crashrecon.core.springs.two_vehicles`), whose pulse is a function of
  the impact speed and the crush law, so that Monte Carlo draws it.

The indices are those of :mod:`crashrecon.core.severity`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import v
from crashrecon.analyses.signals import ChannelSelection, csv_units
from crashrecon.analyses.springs import CrushSpring, crush_law
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import severity, springs
from crashrecon.core._result import Result, to_builtin
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.errors import CaseFileError, CrashReconError, InputError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

TYPE = "occupant_severity"
INDICES = ("asi", "thiv", "oiv", "olc")
REFERENCES = (
    "EN 1317-1:2010, Road restraint systems, Part 1 (ASI, THIV, PHD).",
    "Laker, I. B., Payne, A. R., Theoretical head impact velocity concept (THIV).",
    "Michie, J. D., Collision risk assessment based on occupant flail-space model, "
    "Transportation Research Record 796 (1981); NCHRP Report 350 (1993); AASHTO MASH (OIV, ORA).",
    "Kübler, L., Gargallo, S., Elsäßer, K., Characterization and evaluation of frontal crash "
    "pulses with respect to occupant safety, Airbag 2008 (OLC); Euro NCAP TB 027 (its "
    "calculation).",
    "Gabauer, D. J., Gabler, H. C., Comparison of roadside crash injury metrics using event "
    "data recorders, Accident Analysis & Prevention 40 (2008).",
)
ASSUMPTIONS = (
    "The accelerations are those of the vehicle's c.g. (or of a point of the rigid occupant "
    "compartment), in the vehicle frame: x forward, y left, z up.",
    "The occupant (THIV: the head; OIV, OLC: the occupant) starts at rest relative to the "
    "vehicle at time zero, first contact, and moves freely until it meets the boundary.",
    "THIV includes yaw when a yaw rate is given; OIV and OLC are translational only.",
    "The standards' own filtering of the records is the user's choice: a measured pulse is "
    "CFC-filtered at the class given (SAE J211), a table or a spring pulse is used as it is.",
)
METHOD = """Moving averages over windows δ starting at each sample (exact integrals of the
piecewise-linear record). Acceleration severity index (δ = 50 ms):
$$ ASI = max √((ā_x/12 g)² + (ā_y/9 g)² + (ā_z/10 g)²)
Free occupant relative to the vehicle (flail space, no yaw):
$$ v_rel = −∫a dt,  x_rel = ∫v_rel dt;  t*: x_rel = D_x or |y_rel| = D_y;  OIV = v_rel(t*)
$$ ORA = max_{t ≥ t*} |ā_10ms|  per axis
Theoretical head (EN 1317-1), the same with the vehicle's yaw ψ = ∫ψ̇ dt:
$$ d = r_0 + ∫(ω_0 × r_0 − ∫R(ψ) a dt) dt,  r = Rᵀ d,  ṙ = Rᵀ ḋ − ω × r
$$ THIV = |ṙ(T)|,  PHD = max_{t ≥ T} (√(a_x² + a_y²))_10ms
Occupant load criterion (free flight s_1, then constant deceleration over s_2):
$$ D(t_1) = s_1,  D(t_2) − D(t_1) − ΔV(t_2)(t_2 − t_1)/2 = s_2,  OLC = ΔV(t_2)/(t_2 − t_1)"""


class MeasuredPulse(StrictModel):
    """A pulse read from a crash test (channels averaged, offset removed, CFC-filtered)."""

    data: str = Field(
        description="NHTSA EV5 folder, ISO-MME folder or CSV file (relative to the case file, "
        "the working directory or $CRASHRECON_DATA)"
    )
    vehicle: int = Field(1, description="test object whose pulse is used (1, 2, …)")
    channels_x: list[int] | None = Field(
        None,
        description="channel numbers of the x accelerometers, averaged (vehicle frame, x "
        "forward); default the c.g. or rear-seat crossmember ones the pulse analysis uses",
    )
    channel_y: ChannelSelection | None = Field(
        None, description="the y accelerometer (vehicle frame, y left); default none (y = 0)"
    )
    channel_z: ChannelSelection | None = Field(
        None, description="the z accelerometer (up), used by the ASI only; default none"
    )
    channel_yaw_rate: ChannelSelection | None = Field(
        None, description="the yaw-rate sensor (counter-clockwise positive), used by THIV only"
    )
    cfc: Literal[60, 180, 600, 1000] | None = Field(
        60, description="SAE J211 channel frequency class, Hz; null for the raw record"
    )
    unit: str | None = Field(None, description="CSV only: acceleration unit (g, m/s^2, ft/s^2)")
    time_unit: Literal["s", "ms"] | None = Field(None, description="CSV only: time unit")
    end_time: Annotated[
        Quantity("time", gt=0.0) | None,
        Field(
            description="last time used, s from first contact (cuts off late drift); "
            "default the end of the record"
        ),
    ] = None


class TabulatedPulse(StrictModel):
    """An acceleration history given as a table (vehicle frame, time zero at first contact)."""

    time: list[Quantity("time")] = Field(description="sample times, strictly increasing, ≥ 3")
    acceleration_x: list[Quantity("acceleration")] = Field(
        description="x acceleration (forward positive: negative in a frontal impact)"
    )
    acceleration_y: list[Quantity("acceleration")] | None = Field(
        None, description="y acceleration (left positive); default 0"
    )
    acceleration_z: list[Quantity("acceleration")] | None = Field(
        None, description="z acceleration (up positive), used by the ASI only; default 0"
    )
    yaw_rate: list[Quantity("angular_velocity")] | None = Field(
        None, description="yaw rate (counter-clockwise positive), used by THIV only; default 0"
    )

    @model_validator(mode="after")
    def _lengths(self):
        n = len(self.time)
        if n < 3:
            raise ValueError("time needs at least 3 samples")
        for name in ("acceleration_x", "acceleration_y", "acceleration_z", "yaw_rate"):
            col = getattr(self, name)
            if col is not None and len(col) != n:
                raise ValueError(f"{name} has {len(col)} samples, time has {n}")
        return self


class SpringPulse(StrictModel):
    """The pulse of the closed-form spring model (paper §6–7) of ``vehicle`` against
    ``partner`` (or a rigid barrier)."""

    impact_speed: Quantity("speed", gt=0.0) = Field(
        description="closing speed at first contact (the vehicle's speed against a barrier)"
    )
    crush: CrushSpring = Field(description="the vehicle's crush law (linear loading)")
    partner_crush: CrushSpring | None = Field(
        None,
        description="the partner's crush law; default the vehicle's (rigid for a barrier)",
    )
    samples: int = Field(1001, ge=101, le=20001, description="time samples of the pulse")

    @model_validator(mode="after")
    def _linear(self):
        for name in ("crush", "partner_crush"):
            law = getattr(self, name)
            if law is not None and not law.is_linear:
                raise ValueError(f"{name}: the closed-form spring pulse needs a linear spring")
        return self


class OccupantSeveritySpec(AnalysisSpec):
    """Occupant severity indices of a vehicle's pulse: ASI, THIV/PHD, OIV/ORA, OLC."""

    vehicle_fields = ("vehicle", "partner")
    type: Literal["occupant_severity"]
    vehicle: str | None = Field(
        None, description="the vehicle whose pulse it is (needed for a spring pulse: its mass)"
    )
    partner: str | None = Field(
        None, description="spring pulse only: the other vehicle; default a rigid barrier"
    )
    measured: MeasuredPulse | None = Field(None, description="a pulse from a crash-test file")
    table: TabulatedPulse | None = Field(None, description="a tabulated pulse")
    spring: SpringPulse | None = Field(None, description="the spring model's pulse")
    indices: list[Literal["asi", "thiv", "oiv", "olc"]] = Field(
        list(INDICES), description="indices to compute (all by default)"
    )
    forward_distance: Quantity("length", gt=0.0) = Field(
        0.6, description="THIV box / flail space ahead of the occupant (EN 1317-1, MASH: 0.6 m)"
    )
    lateral_distance: Quantity("length", gt=0.0) = Field(
        0.3, description="THIV box / flail space to either side (EN 1317-1, MASH: 0.3 m)"
    )
    head_position: tuple[Quantity("length"), Quantity("length")] = Field(
        (0.0, 0.0),
        description="THIV: head start (x forward, y left) relative to the accelerometer, "
        "vehicle frame; matters only with yaw",
    )
    free_flight: Quantity("length", gt=0.0) = Field(
        0.065, description="OLC: free flight of the occupant before the restraint acts (65 mm)"
    )
    restraint_distance: Quantity("length", gt=0.0) = Field(
        0.235,
        description="OLC: relative travel while restrained at constant deceleration (235 mm)",
    )

    @model_validator(mode="after")
    def _one_pulse(self):
        given = [n for n in ("measured", "table", "spring") if getattr(self, n) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one pulse: measured (a test file), table or spring"
                + (f" (got {', '.join(given)})" if given else "")
            )
        if self.spring is not None and self.vehicle is None:
            raise ValueError("a spring pulse needs vehicle (its mass)")
        if self.partner is not None and self.spring is None:
            raise ValueError("partner applies to a spring pulse only")
        if not self.indices:
            raise ValueError("indices is empty; name at least one of asi, thiv, oiv, olc")
        _refuse_distributions(
            {
                "forward_distance": self.forward_distance,
                "lateral_distance": self.lateral_distance,
                "head_position[0]": self.head_position[0],
                "head_position[1]": self.head_position[1],
                "free_flight": self.free_flight,
                "restraint_distance": self.restraint_distance,
                "measured.end_time": None if self.measured is None else self.measured.end_time,
                **(
                    {f"table.time[{i}]": x for i, x in enumerate(self.table.time)}
                    if self.table
                    else {}
                ),
            },
            "they define the index (EN 1317-1, MASH, Kübler et al.) or the record, they are not "
            "uncertain inputs; give a fixed value",
        )
        return self


def _refuse_distributions(fixed: dict[str, Any], why: str) -> None:
    from crashrecon.distributions import Distribution

    for name, value in fixed.items():
        if isinstance(value, Distribution):
            raise ValueError(f"{name} cannot be a distribution: {why}")


# --------------------------------------------------------------------------- pulses


def _index(spec: AnalysisSpec, case: Case) -> int:
    return next(i for i, a in enumerate(case.analyses) if a.name == spec.name)


def _measured(spec: OccupantSeveritySpec, case: Case) -> tuple[dict[str, Any], str]:
    from crashrecon.analyses.crash_pulse import default_channels
    from crashrecon.case import resolve_data_path
    from crashrecon.io import read_test

    m = spec.measured
    where = f"analyses[{_index(spec, case)}].measured"
    path = resolve_data_path(m.data, case, f"{where}.data")
    test = read_test(path, **csv_units(path, m.unit, m.time_unit, "unit", "time_unit"))
    xs = (
        [test.channel(number=n) for n in m.channels_x]
        if m.channels_x
        else default_channels(test, m.vehicle)
    )
    picked = {"acceleration_x": xs}
    for key, sel in (
        ("acceleration_y", m.channel_y),
        ("acceleration_z", m.channel_z),
        ("yaw_rate", m.channel_yaw_rate),
    ):
        if sel is not None:
            picked[key] = [test.channel(**sel.criteria())]
    t = xs[0].time
    out: dict[str, Any] = {}
    for key, chans in picked.items():
        want = "angular_velocity" if key == "yaw_rate" else "acceleration"
        for c in chans:
            if c.kind != want:
                raise InputError(
                    f"{where}.{key}", c.label, reason=f"is a {c.kind} channel, not {want}"
                )
            if c.time.shape != t.shape or not np.allclose(c.time, t, rtol=0, atol=1e-9):
                raise CaseFileError(
                    f"{c.label} is not on the time base of {xs[0].label}",
                    location=f"{where}.{key}",
                )
        conditioned = []
        for c in chans:
            if np.any(c.time < 0):
                c = c.offset_removed()
            if m.cfc is not None:
                c = c.filtered(m.cfc)
            conditioned.append(c.values)
        out[key] = np.mean(conditioned, axis=0)
    end = t[-1] if m.end_time is None else m.end_time
    keep = (t >= 0.0) & (t <= end)
    if keep.sum() < 3:
        raise CaseFileError(
            f"fewer than 3 samples between first contact and end_time {end:g} s",
            location=f"{where}.end_time",
        )
    label = ", ".join(c.label for c in xs)
    source = f"{test.info.test_number or path.name}: {label}" + (
        f", CFC {m.cfc}" if m.cfc is not None else ", unfiltered"
    )
    return {"time": t[keep], **{k: a[keep] for k, a in out.items()}}, source


def _read_table(x: CoreInputs, spec: OccupantSeveritySpec) -> None:
    """Step (a) for a tabulated pulse: each entry with its path (the times are fixed)."""
    tab = spec.table
    p = f"analyses.{spec.name}.table"
    x.read("time", np.asarray(tab.time, dtype=float))
    for key in ("acceleration_x", "acceleration_y", "acceleration_z", "yaw_rate"):
        col = getattr(tab, key)
        if col is not None:
            x.read(f"{key}.n", len(col))
            for i, value in enumerate(col):
                x.read(f"{key}[{i}]", value, f"{p}.{key}[{i}]")
    x.read("source", f"a table of {len(tab.time)} samples")


def _table(x: CoreInputs) -> dict[str, Any]:
    out = {"time": x.time}
    for key in ("acceleration_x", "acceleration_y", "acceleration_z", "yaw_rate"):
        if f"{key}.n" in x:
            col = [x[f"{key}[{i}]"] for i in range(x[f"{key}.n"])]
            out[key] = np.stack(np.broadcast_arrays(*col), axis=-1)  # samples may be arrays (MC)
    return out


def _slice_result(r: Any, sl: slice, count: int) -> Any:
    """The records ``sl`` of a result whose per-record fields have ``count`` rows."""
    update = {}
    for f in dataclasses.fields(r):
        val = getattr(r, f.name)
        if isinstance(val, np.ndarray) and val.ndim >= 1 and val.shape[0] == count:
            update[f.name] = val[sl]
    return dataclasses.replace(r, **update)


@dataclasses.dataclass(frozen=True)
class _Pulse:
    """A pulse on one time base: one record, or ``count`` records drawn in blocks."""

    time: np.ndarray
    count: int | None  # None: one record (then ``take`` returns it whole)
    take: Callable[[slice], dict[str, Any]]
    spring: Any = None


def _read_spring(x: CoreInputs, spec: OccupantSeveritySpec, case: Case) -> None:
    """Step (a) for the spring model's pulse: masses, impact speed and crush laws."""
    sp = spec.spring
    p = f"analyses.{spec.name}.spring"
    where = f"analyses[{_index(spec, case)}].spring"
    x.read("where", where)
    x.read("m1", case.vehicle(spec.vehicle).mass, f"vehicles.{spec.vehicle}.mass")
    if spec.partner is None:
        x.read("m2", math.inf)
    else:
        x.read("m2", case.vehicle(spec.partner).mass, f"vehicles.{spec.partner}.mass")
    x.read("impact_speed", sp.impact_speed, f"{p}.impact_speed")
    x.read("samples", sp.samples)
    sp.crush.read(x, "crush", f"{p}.crush")
    x.read("barrier", spec.partner is None)
    x.read("partner_law", sp.partner_crush is not None or spec.partner is not None)
    if sp.partner_crush is not None:
        sp.partner_crush.read(x, "partner_crush", f"{p}.partner_crush")
    elif spec.partner is not None:  # the partner has the vehicle's crush law
        sp.crush.read(x, "partner_crush", f"{p}.crush")
    who = spec.partner or "a rigid barrier"
    x.read("source", f"spring model against {who}")


def _spring(x: CoreInputs) -> _Pulse:
    where = x.where
    m1, m2 = x.m1, x.m2
    law1 = crush_law(x, "crush", m1, f"{where}.crush")
    if not x.partner_law:
        law2 = springs.RIGID
    else:
        law2 = crush_law(x, "partner_crush", m2, where if x.barrier else f"{where}.partner_crush")
    r = springs.two_vehicles(m1, x.impact_speed, m2, 0.0, law1, law2)
    dv = np.asarray(np.abs(r.delta_v1), dtype=float)
    # long enough for the contact and for the free occupant to cross the flail space after it
    travel = max(float(x.forward_distance), float(x.free_flight + x.restraint_distance))
    # (+ 20 ms: the 10 ms ridedown and head-deceleration windows after the occupant impact)
    t_end = float(np.max(r.contact_duration)) * 1.2 + travel / max(float(np.min(dv)), 1e-3) + 0.02
    t = np.linspace(0.0, min(t_end, 5.0), x.samples)
    count = None if np.ndim(r.closing_speed) == 0 else int(np.shape(r.closing_speed)[0])

    def take(sl: slice) -> dict[str, Any]:
        part = r if count is None else _slice_result(r, sl, count)
        return {"time": t, "acceleration_x": part.history(t).a1}

    return _Pulse(t, count, take, r)


def pulse_of(x: CoreInputs) -> _Pulse:
    """Step (b): the analysis's pulse (SI arrays: time, acceleration_x and the optional
    components), from the inputs (one record, or a stack of drawn records)."""
    if x.pulse == "spring":
        return _spring(x)
    pulse = x.record if x.pulse == "measured" else _table(x)
    t = pulse["time"]
    stacked = [a for k, a in pulse.items() if k != "time" and np.ndim(a) > 1]
    count = int(stacked[0].shape[0]) if stacked else None

    def take(sl: slice) -> dict[str, Any]:
        if count is None:
            return pulse
        return {k: (a[sl] if k != "time" and np.ndim(a) > 1 else a) for k, a in pulse.items()}

    return _Pulse(t, count, take)


# --------------------------------------------------------------------------- runner


def _g(x: Any) -> Any:
    return v(np.asarray(x) / STANDARD_GRAVITY)


def _check_olc_travel(r: severity.OccupantLoad) -> Check:
    """The restrained occupant's travel relative to the vehicle, integrated afresh.

    On a Monte-Carlo stack the first record is checked (the same code runs on all).
    """
    t = r.time
    dv_all = np.asarray(r.vehicle_delta_v).reshape(-1, t.size)
    t1, t2, olc = (
        float(np.ravel(x)[0]) for x in (r.free_flight_end_time, r.restraint_end_time, r.olc)
    )
    # ∫(ΔV_vehicle − ΔV_occupant) dt up to t2 on a grid that holds t1 and t2
    grid = np.unique(np.concatenate([t[t < t2], [t1, t2]]))
    dv = np.interp(grid, t, dv_all[0])
    occ = np.where(grid <= t1, 0.0, olc * (grid - t1))
    gap = dv - occ
    travel = float(np.sum(np.diff(grid) * 0.5 * (gap[1:] + gap[:-1])))
    expected = r.free_flight + r.restraint_distance
    return Check(
        "OLC: occupant travel relative to the vehicle at the end of the restraint phase",
        bool(abs(travel - expected) <= 1e-3 * expected),
        v(travel, "length"),
        v(expected, "length"),
        "1e-3 relative",
        "free flight + restraint distance, from the virtual occupant's motion integrated "
        "apart from the root search",
    )


#: Samples × records per block of a Monte-Carlo stack (about 16 MB per history).
_BLOCK_ELEMENTS = 2_000_000


def _concat(parts: list[Any]) -> Any:
    """One result from the results of consecutive blocks of records."""
    first = parts[0]
    update = {}
    for f in dataclasses.fields(first):
        val = getattr(first, f.name)
        if isinstance(val, np.ndarray) and val.ndim >= 1:
            update[f.name] = np.concatenate([getattr(q, f.name) for q in parts], axis=0)
    return dataclasses.replace(first, **update)


def _indices(x: CoreInputs, pulse: dict[str, Any], keep_histories: bool) -> dict:
    t = pulse["time"]
    ax = pulse["acceleration_x"]
    ay = pulse.get("acceleration_y")
    az = pulse.get("acceleration_z")
    wz = pulse.get("yaw_rate")
    keep = {"keep_histories": keep_histories}
    box = {"forward_distance": x.forward_distance, "lateral_distance": x.lateral_distance}
    out: dict[str, Any] = {}
    if "asi" in x.indices:
        out["asi"] = severity.acceleration_severity_index(t, ax, ay, az, **keep)
    if "thiv" in x.indices:
        head = (float(x.head_x), float(x.head_y))
        out["thiv"] = severity.theoretical_head_impact(
            t, ax, ay, wz, head_position=head, **box, **keep
        )
    if "oiv" in x.indices:
        out["oiv"] = severity.flail_space(t, ax, ay, **box, **keep)
    if "olc" in x.indices:
        out["olc"] = severity.occupant_load_criterion(
            t, ax, free_flight=x.free_flight, restraint_distance=x.restraint_distance, **keep
        )
    return out


def _rows(result: dict[str, Any], lateral: bool) -> list[tuple[Any, ...]]:
    rows: list[tuple[Any, ...]] = []
    if "asi" in result:
        r = result["asi"]
        rows += [
            ("ASI (EN 1317-1, 50 ms)", v(r.asi), None),
            ("  start of its 50 ms window", v(r.time_of_asi, "time"), None),
            (
                "  mean ā_x there",
                v(r.mean_acceleration_x, "acceleration"),
                _g(r.mean_acceleration_x),
            ),
        ]
        if lateral:
            rows.append(
                (
                    "  mean ā_y there",
                    v(r.mean_acceleration_y, "acceleration"),
                    _g(r.mean_acceleration_y),
                )
            )
    if "thiv" in result:
        r = result["thiv"]
        rows += [
            ("THIV (EN 1317-1)", v(r.thiv, "speed"), None),
            ("  time of head impact", v(r.time_of_head_impact, "time"), None),
            ("PHD (10 ms, after the head impact)", v(r.phd, "acceleration"), _g(r.phd)),
        ]
    if "oiv" in result:
        r = result["oiv"]
        rows += [
            (
                "OIV longitudinal (flail space)",
                v(np.abs(r.occupant_impact_velocity_x), "speed"),
                None,
            ),
            ("  time of occupant impact", v(r.time_of_occupant_impact, "time"), None),
            (
                "ORA longitudinal (10 ms)",
                v(r.ridedown_acceleration_x, "acceleration"),
                _g(r.ridedown_acceleration_x),
            ),
        ]
        if lateral:
            rows += [
                ("OIV lateral", v(np.abs(r.occupant_impact_velocity_y), "speed"), None),
                (
                    "ORA lateral",
                    v(r.ridedown_acceleration_y, "acceleration"),
                    _g(r.ridedown_acceleration_y),
                ),
            ]
    if "olc" in result:
        r = result["olc"]
        rows += [
            ("OLC (Kübler et al.)", v(r.olc, "acceleration"), _g(r.olc)),
            ("  end of free flight t1", v(r.free_flight_end_time, "time"), None),
            ("  end of restraint t2", v(r.restraint_end_time, "time"), None),
        ]
    return rows


@dataclasses.dataclass(frozen=True)
class OccupantSeverity(Result):
    """The indices computed (SI; ``None`` for one not asked for, and left out of the
    JSON): ``asi``, ``thiv``, ``oiv``, ``olc`` the core's results
    (:mod:`crashrecon.core.severity`)."""

    asi: severity.AccelerationSeverity | None = None
    thiv: severity.HeadImpact | None = None
    oiv: severity.FlailSpace | None = None
    olc: severity.OccupantLoad | None = None

    def computed(self) -> dict[str, Any]:
        """``{index: its result}`` of the indices computed, in the order of :data:`INDICES`."""
        return {k: getattr(self, k) for k in INDICES if getattr(self, k) is not None}

    def to_dict(self) -> dict[str, Any]:
        return to_builtin(self.computed())


@register_analysis(
    TYPE,
    OccupantSeveritySpec,
    "Occupant severity of a pulse: ASI, THIV/PHD, OIV/ORA, OLC (EN 1317-1, MASH, Kübler)",
)
class OccupantSeverityAdapter(Adapter):
    def inputs(self, spec: OccupantSeveritySpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("indices", tuple(spec.indices))
        x.read("forward_distance", spec.forward_distance, f"{p}.forward_distance")
        x.read("lateral_distance", spec.lateral_distance, f"{p}.lateral_distance")
        x.read("head_x", spec.head_position[0], f"{p}.head_position[0]")
        x.read("head_y", spec.head_position[1], f"{p}.head_position[1]")
        x.read("free_flight", spec.free_flight, f"{p}.free_flight")
        x.read("restraint_distance", spec.restraint_distance, f"{p}.restraint_distance")
        if spec.spring is not None:
            x.read("pulse", "spring")
            _read_spring(x, spec, case)
        elif spec.measured is not None:
            x.read("pulse", "measured")
            record, source = _measured(spec, case)  # the record is read once, not drawn
            x.read("record", record)
            x.read("source", source)
        else:
            x.read("pulse", "table")
            _read_table(x, spec)
        return x

    def compute(self, x: CoreInputs) -> OccupantSeverity:
        p = pulse_of(x)
        if p.count is None:
            return OccupantSeverity(**_indices(x, p.take(slice(None)), keep_histories=True))
        # a Monte-Carlo stack: in blocks, indices only (bounded memory)
        block = max(1, _BLOCK_ELEMENTS // p.time.size)
        parts = []
        for start in range(0, p.count, block):
            sl = slice(start, min(start + block, p.count))
            try:
                parts.append(_indices(x, p.take(sl), keep_histories=False))
            except CrashReconError as exc:
                if exc.mask is None:
                    raise
                # the block's rows, placed among all samples
                full = np.zeros(p.count, dtype=bool)
                full[sl] = np.broadcast_to(np.asarray(exc.mask, dtype=bool), (sl.stop - start,))
                raise exc.with_mask(full) from exc
        return OccupantSeverity(**{k: _concat([part[k] for part in parts]) for k in parts[0]})

    def checks(
        self, spec: OccupantSeveritySpec, case: Case, x: CoreInputs, res: OccupantSeverity
    ) -> tuple[Check, ...]:
        checks: list[Check] = []
        olc = res.olc
        if olc is not None and olc.time is not None:
            checks.append(_check_olc_travel(olc))
        if x.pulse == "spring" and olc is not None and olc.vehicle_delta_v is not None:
            # the spring model's ΔV, rebuilt from the inputs with the same functions
            dv = np.abs(pulse_of(x).spring.delta_v1)
            last = np.abs(olc.vehicle_delta_v[..., -1])
            checks.append(
                Check(
                    "pulse: ΔV integrated from the spring pulse",
                    bool(np.allclose(last, dv, rtol=2e-3)),
                    v(last, "speed"),
                    v(dv, "speed"),
                    "2e-3 relative",
                    "∫a dt of the sampled pulse against the spring model's ΔV",
                )
            )
        return tuple(checks)

    def present(
        self, spec: OccupantSeveritySpec, case: Case, x: CoreInputs, res: OccupantSeverity
    ) -> AnalysisOutput:
        result = res.computed()
        lateral = (spec.table is not None and spec.table.acceleration_y is not None) or (
            spec.measured is not None and spec.measured.channel_y is not None
        )
        rows = _rows(result, lateral)
        source = x.source
        tables = (
            Table(
                f"Occupant severity ({source})",
                ("index", "value", "g"),
                tuple(rows),
                note="Accelerations are magnitudes; OIV components as magnitudes (NCHRP 350 / "
                "MASH).",
            ),
        )
        p = pulse_of(x)
        figures = ()
        if p.count is None:
            pulse = p.take(slice(None))
            figures = (
                FigureSpec(
                    "pulse",
                    "Pulse and its 50 ms average",
                    lambda units: _plot_pulse(pulse, result, units),
                ),
                FigureSpec(
                    "occupant",
                    "Free occupant relative to the vehicle",
                    lambda units: _plot_occupant(result, units),
                ),
            )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Occupant severity of {spec.vehicle or source}",
            result=res,
            tables=tables,
            checks=self.checks(spec, case, x, res),
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES,
            figures=figures,
        )


def _plot_pulse(pulse, result, units):
    from crashrecon.plots.severity import pulse_figure

    return pulse_figure(pulse, result, units)


def _plot_occupant(result, units):
    from crashrecon.plots.severity import occupant_figure

    return occupant_figure(result, units)
