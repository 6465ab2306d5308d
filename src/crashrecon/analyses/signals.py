"""Case-file analysis: read a measured channel and CFC-filter it (SAE J211-1).

``type: cfc_filter`` reads a crash test (NHTSA EV5 folder, ISO-MME folder or
CSV pulse; relative paths are taken from the case file's folder), picks one
channel, removes its pre-trigger offset and filters it with the standard's
phaseless Butterworth filter, then reports peaks and the integral of the
signal (ΔV for an acceleration, impulse for a force) before and after.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import v
from crashrecon.case import AnalysisSpec, Case, Quantity, register_analysis
from crashrecon.core import signals
from crashrecon.errors import CaseFileError, InputError
from crashrecon.io import Channel, CrashTest, read_test
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "SAE J211-1 (MAR95), Instrumentation for Impact Test, Part 1: Electronic "
    "Instrumentation, Figure 1 (corridor) and Appendix C (digital filter).",
    "ISO 6487, Road vehicles: Measurement techniques in impact tests, Instrumentation.",
    "NHTSA, Test Reference Guide, Vol. I: Vehicle Tests (EV5 format).",
)
ASSUMPTIONS = (
    "Uniform sampling (checked) and no overload in the raw data: filtering can mask "
    "clipping, so inspect the raw trace.",
    "The mean before the trigger (t < 0, or the given window) is the sensor's zero offset.",
    "The record extends beyond the event at both ends; the filter's reflected padding "
    "pins the filtered end samples to the raw ones.",
)
METHOD = """Zero offset: the mean of the samples in the offset window is subtracted.
Filter (SAE J211-1 Appendix C), run forward and then backward (no phase shift):
$$ ω_d = 2π · CFC · 2.0775 (ISO 6487: 1.25 · 5/3),  ω_a = tan(ω_d T/2)
$$ a_0 = ω_a²/(1 + √2 ω_a + ω_a²),  a_1 = 2 a_0,  a_2 = a_0
$$ b_1 = −2(ω_a² − 1)/(1 + √2 ω_a + ω_a²),  b_2 = (−1 + √2 ω_a − ω_a²)/(1 + √2 ω_a + ω_a²)
$$ Y_t = a_0 X_t + a_1 X_{t−1} + a_2 X_{t−2} + b_1 Y_{t−1} + b_2 Y_{t−2}
The record is extended at each end by its point reflection over max(10 ms, 3/CFC), each
pass starting in steady state. The forward-plus-backward gain is
$$ G(f) = 1/(1 + (tan(πfT)/ω_a)⁴)
checked against the J211-1 corridor at the channel's sampling interval T."""

#: Channel kinds shown with a unit kind of crashrecon.units, and the kind of their integral.
_DISPLAY = {
    "acceleration": ("acceleration", "speed", "velocity change ∫a dt"),
    "force": ("force", "impulse", "impulse ∫F dt"),
    "speed": ("speed", "length", "displacement ∫v dt"),
    "length": ("length", None, ""),
    "angle": ("angle", None, ""),
    "angular_velocity": ("angular_velocity", "angle", "rotation ∫ω dt"),
}


class ChannelSelection(BaseModel):
    """Which channel of the test (every given criterion must match; wildcards allowed)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    vehicle: int | None = Field(None, description="test object: 1, 2 … vehicles, 0 the barrier")
    sensor: str | None = Field(None, description="NHTSA SENTYP (AC, LC…) or ISO-MME dimension")
    location: str | None = Field(None, description="NHTSA SENATT (FLLR…) or ISO-MME location")
    axis: str | None = Field(None, description="axis code as in the file (XG, XL, X…)")
    direction: Literal["X", "Y", "Z", "R"] | None = Field(None, description="axis direction")
    kind: str | None = Field(None, description="acceleration, force, …")
    number: int | None = Field(None, description="channel number in the test")
    name: str | None = Field(None, description="pattern on the description, e.g. '*CG X'")

    def criteria(self) -> dict[str, Any]:
        return {k: val for k, val in self.model_dump().items() if val is not None}


class CfcFilterSpec(AnalysisSpec):
    """A measured channel, its zero offset removed and CFC-filtered."""

    type: Literal["cfc_filter"]
    data: str = Field(
        description="NHTSA EV5 folder, ISO-MME folder or CSV file; relative to the case file"
    )
    channel: ChannelSelection = Field(
        ChannelSelection(), description="which channel (all given criteria must match)"
    )
    unit: str | None = Field(None, description="CSV only: g, m/s^2 or ft/s^2")
    time_unit: Literal["s", "ms"] | None = Field(
        None, description="CSV only: unit of the time column (default s)"
    )
    include_invalid: bool = Field(False, description="allow a channel the file flags as invalid")
    cfc: Literal[60, 180, 600, 1000] = Field(description="channel frequency class, Hz")
    design_constant: Literal["J211", "ISO6487"] = Field(
        "J211", description="2.0775 (SAE J211-1) or 1.25·5/3 (ISO 6487)"
    )
    remove_offset: bool = Field(True, description="subtract the pre-trigger mean first")
    offset_window: tuple[Quantity("time"), Quantity("time")] | None = Field(
        None, description="(start, end) of the offset mean; default all t < 0"
    )
    start_time: Annotated[Quantity("time"), Field(description="start of the peak/ΔV window")] = 0.0
    end_time: Annotated[Quantity("time") | None, Field(description="end of that window")] = None

    @model_validator(mode="after")
    def _window(self):
        from crashrecon.distributions import Distribution

        # A measured record is one realisation: its windows are choices, not uncertain inputs.
        fixed = {"start_time": self.start_time, "end_time": self.end_time}
        if self.offset_window is not None:
            fixed |= {f"offset_window[{i}]": t for i, t in enumerate(self.offset_window)}
        for name, value in fixed.items():
            if isinstance(value, Distribution):
                raise ValueError(
                    f"{name} cannot be uncertain (a distribution) in cfc_filter: the filter "
                    "runs on one measured record; give a fixed time such as '250 ms'"
                )
        if self.end_time is not None and not self.end_time > self.start_time:
            raise ValueError("end_time must be after start_time")
        if self.offset_window is not None and not self.offset_window[0] < self.offset_window[1]:
            raise ValueError("offset_window must be (start, end) with start < end")
        return self


def csv_units(
    path: str | Path, unit: str | None, time_unit: str | None, unit_name: str, time_name: str
) -> dict[str, Any]:
    """``unit``/``time_unit`` for :func:`crashrecon.io.read_test`, checked against the format.

    A CSV pulse needs its acceleration unit (its time unit defaults to s); the
    other formats carry their units, so giving either is refused. ``unit_name``
    and ``time_name`` name the options in the messages (case-file key or CLI flag).
    """
    from crashrecon.io import detect_format

    fmt = detect_format(path)
    if fmt == "csv":
        if unit is None:
            exc = InputError(unit_name, None, reason="missing")
            # the standard "field value: reason" form would read "unit None: missing"
            exc.args = (
                f"{unit_name}: a CSV pulse needs its acceleration unit (g, m/s^2, ft/s^2)",
            )
            raise exc
        return {"unit": unit, "time_unit": "s" if time_unit is None else time_unit}
    for name, value in ((unit_name, unit), (time_name, time_unit)):
        if value is not None:
            raise InputError(
                name,
                repr(value),
                reason=f"applies to CSV files only; {fmt} files carry their units",
            )
    return {}


def _data_path(spec: CfcFilterSpec, case: Case) -> Path:
    """``data`` resolved as :func:`crashrecon.case.resolve_data_path` does."""
    from crashrecon.case import resolve_data_path

    index = next(i for i, a in enumerate(case.analyses) if a.name == spec.name)
    return resolve_data_path(spec.data, case, f"analyses[{index}].data")


def _cell(si: float, channel: Channel, kind: str | None):
    if kind is not None:
        return v(si, kind)
    return f"{si:.6g} {channel.unit}"


def _window_mask(t: np.ndarray, spec: CfcFilterSpec) -> np.ndarray:
    end = t[-1] if spec.end_time is None else spec.end_time
    mask = (t >= spec.start_time) & (t <= end)
    if mask.sum() < 2:
        raise CaseFileError(
            f"the window {spec.start_time:g} s to {end:g} s holds fewer than two samples "
            f"(record {t[0]:g} s to {t[-1]:g} s)",
            location=f"analyses.{spec.name}.start_time",
        )
    return mask


@register_analysis(
    "cfc_filter", CfcFilterSpec, "Measured channel: zero offset and SAE J211 CFC filter"
)
class CfcFilterAdapter(Adapter):
    def inputs(self, spec: CfcFilterSpec, case: Case) -> CoreInputs:
        """The channel's samples as read from the data (one measured record: nothing in
        it can be drawn) and the filter's settings."""
        path = _data_path(spec, case)
        test: CrashTest = read_test(
            path, **csv_units(path, spec.unit, spec.time_unit, "unit", "time_unit")
        )
        ch = test.channel(include_invalid=spec.include_invalid, **spec.channel.criteria())
        x = CoreInputs()
        x.read("test", test)  # for the tables: number, format
        x.read("channel", ch)  # its samples, unit and labels
        x.read("cfc", spec.cfc)
        x.read("design_constant", spec.design_constant)
        x.read("offset_window", spec.offset_window)
        x.read("remove_offset", spec.remove_offset)
        return x

    def compute(self, x: CoreInputs) -> signals.ConditionedSignal:
        ch = x.channel
        return signals.condition_signal(
            ch.time,
            ch.values,
            x.cfc,
            design_constant=x.design_constant,
            offset_window=x.offset_window,
            remove_pre_trigger_offset=x.remove_offset,
        )

    def checks(
        self, spec: CfcFilterSpec, case: Case, x: CoreInputs, r: signals.ConditionedSignal
    ) -> tuple[Check, ...]:
        T = r.coefficients.sampling_interval
        _, integral_kind, integral_name = _DISPLAY.get(x.channel.kind, (None, None, ""))
        margin = signals.corridor_margin(T, spec.cfc, spec.design_constant)
        checks = [
            Check(
                "filter response inside the SAE J211-1 corridor at this sampling rate",
                margin >= 0.0,
                None,
                None,
                "0.1 Hz to min(10·F_N, fs/4)",
                f"smallest margin to the corridor {margin:.3f} dB",
            ),
            Check(
                "sampling rate at least 10 × F_H (J211-1 recommendation)",
                T * 10.0 * spec.cfc <= 1.0,
                None,
                None,
                "",
                f"{1.0 / T:.6g} Hz against {10 * spec.cfc} Hz",
            ),
        ]
        if integral_kind is not None:
            mask = _window_mask(r.time, spec)
            centred = r.raw - r.offset
            raw_int = float(np.trapezoid(centred[mask], r.time[mask]))
            filt_int = float(np.trapezoid(r.filtered[mask], r.time[mask]))
            checks.append(
                Check(
                    f"{integral_name} unchanged by the filter (gain 1 at 0 Hz)",
                    abs(filt_int - raw_int) <= 1e-3 * max(abs(raw_int), 1e-300),
                    v(filt_int, integral_kind),
                    v(raw_int, integral_kind),
                    "1e-3 relative",
                    "the difference comes from smoothing across the window's ends",
                )
            )
        return tuple(checks)

    def present(
        self, spec: CfcFilterSpec, case: Case, x: CoreInputs, r: signals.ConditionedSignal
    ) -> AnalysisOutput:
        return _present(spec, x.test, x.channel, r, self.checks(spec, case, x, r))


def _present(
    spec: CfcFilterSpec,
    test: CrashTest,
    ch: Channel,
    r: signals.ConditionedSignal,
    checks: tuple[Check, ...],
) -> AnalysisOutput:
    T = r.coefficients.sampling_interval
    kind, integral_kind, integral_name = _DISPLAY.get(ch.kind, (None, None, ""))
    centred = r.raw - r.offset
    mask = _window_mask(r.time, spec)

    tables = [
        Table(
            "Channel",
            ("item", "value"),
            (
                ("data", spec.data),  # as given: a resolved path would differ per machine
                ("test", f"{test.info.test_number} ({test.format})"),
                ("channel", ch.label),
                ("unit in the file", ch.source_unit),
                ("data status", ch.status or "—"),
                ("samples", str(ch.time.size)),
                ("sampling interval", v(T, "time")),
                ("sampling rate", f"{1.0 / T:.6g} Hz"),
                ("zero offset removed", _cell(float(r.offset), ch, kind)),
            ),
        ),
        Table(
            "Filter (SAE J211-1 Appendix C)",
            ("constant", "value"),
            (
                ("CFC", f"{spec.cfc} Hz"),
                ("design constant ω_d/(2π·CFC)", f"{r.coefficients.design_constant:.5f}"),
                ("ω_d", f"{r.coefficients.wd:.6g} rad/s"),
                ("ω_a", f"{r.coefficients.wa:.9g}"),
                ("a0 = a2", f"{r.coefficients.a0:.9g}"),
                ("a1", f"{r.coefficients.a1:.9g}"),
                ("b1", f"{r.coefficients.b1:.9g}"),
                ("b2", f"{r.coefficients.b2:.9g}"),
                ("reflected padding per end", f"{r.pad_samples} samples"),
            ),
        ),
    ]
    rows = []
    for label, x in (("raw (offset removed)", centred), (f"CFC {spec.cfc}", r.filtered)):
        xi = x[mask]
        ti = r.time[mask]
        i_min, i_max = int(np.argmin(xi)), int(np.argmax(xi))
        row = [
            label,
            _cell(float(xi[i_min]), ch, kind),
            v(float(ti[i_min]), "time"),
            _cell(float(xi[i_max]), ch, kind),
            v(float(ti[i_max]), "time"),
        ]
        if integral_kind is not None:
            row.append(v(float(np.trapezoid(xi, ti)), integral_kind))
        rows.append(tuple(row))
    columns = ["signal", "minimum", "at", "maximum", "at"]
    if integral_kind is not None:
        columns.append(integral_name)
    end = r.time[mask][-1]
    tables.append(
        Table(
            f"Raw and filtered, {spec.start_time:g} s to {end:g} s",
            tuple(columns),
            tuple(rows),
        )
    )

    warnings = []
    if not ch.valid:
        warnings.append(f"the file flags this channel as not valid (status {ch.status!r})")
    if ch.filter_cfc is not None:
        warnings.append(f"the channel was already filtered at CFC {ch.filter_cfc:g} in the file")
    if ch.prefilter is not None and ch.prefilter < 1.65 * spec.cfc:
        warnings.append(
            f"the hardware pre-filter ({ch.prefilter:g} Hz) is below F_N of CFC {spec.cfc}"
        )
    if kind is None:
        warnings.append(f"values of kind {ch.kind!r} are shown in SI ({ch.unit})")

    figures = (
        FigureSpec(
            "signal",
            f"Raw and CFC {spec.cfc} signal",
            lambda units: _plot_signal(ch, r, kind, spec, units),
        ),
        FigureSpec(
            "response",
            "Filter response and the SAE J211-1 corridor",
            lambda units: _plot_response(r, spec),
        ),
    )
    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or f"CFC {spec.cfc} filter of {ch.name or ch.label}",
        result=r,
        tables=tuple(tables),
        checks=tuple(checks),
        warnings=tuple(warnings),
        method=METHOD,
        assumptions=ASSUMPTIONS,
        references=REFERENCES,
        figures=figures,
    )


def _plot_signal(ch: Channel, r: signals.ConditionedSignal, kind, spec: CfcFilterSpec, units):
    from crashrecon.plots.signals import raw_and_filtered

    return raw_and_filtered(r, kind, f"CFC {spec.cfc}", ch.label, ch.unit, units)


def _plot_response(r: signals.ConditionedSignal, spec: CfcFilterSpec):
    from crashrecon.plots.signals import response_and_corridor

    return response_and_corridor(r.coefficients, spec.cfc, spec.design_constant)
