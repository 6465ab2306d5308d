"""Case files: validation (pydantic) and unit conversion (pint), once, at the edge.

A case file (YAML, TOML or JSON) describes vehicles and one or more analyses;
quantities are strings with units (``"48.3 km/h"``). :func:`load_case` reads
and validates it and returns a :class:`Case` whose numbers are plain SI floats,
ready for the physics core. Every problem becomes one
:class:`~crashrecon.errors.CaseFileError` naming the key path, e.g.
``analyses[0].restitution: 1.3 is outside [0, 1]``.

The schema of each analysis type lives in its adapter module under
:mod:`crashrecon.analyses` and is registered with :func:`register_analysis`;
see ``docs/dev/analysis-plugins.md`` and ``docs/case-files.md``.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictInt,
    ValidationError,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from crashrecon.errors import CaseFileError, CrashReconError, UnitError, excerpt
from crashrecon.inputs import map_inputs
from crashrecon.units import KINDS, parse_quantity

__all__ = [
    "AnalysisSpec",
    "AnalysisType",
    "Case",
    "Quantity",
    "Vehicle",
    "analysis_types",
    "load_case",
    "load_case_text",
    "register_analysis",
    "validate_case",
]


# ---------------------------------------------------------------------------
# Quantity fields


def _quantity_validator(kind: str) -> Callable[[Any], Any]:
    def parse(value: Any) -> Any:
        from crashrecon import distributions  # local: avoids a cycle at import

        if isinstance(value, Mapping) and "from" in value:
            # A linked input: another analysis's output (see crashrecon.links).
            from crashrecon.links import parse_link

            return parse_link(value, kind)
        if isinstance(value, Mapping):
            # An uncertain input: a distribution with units (see docs/case-files.md).
            return distributions.parse_distribution(value, kind)
        try:
            return parse_quantity(value, kind, field="")
        except UnitError as exc:
            # pydantic adds the location; strip our own empty field prefix.
            raise ValueError(str(exc).removeprefix(": ")) from None

    return parse


_KIND_DEFAULT = "kind default"


def Quantity(  # noqa: N802 - reads as a type in annotations
    kind: str,
    *,
    ge: float | None = None,
    le: float | None = None,
    gt: float | None = None,
    plausible: str | None = _KIND_DEFAULT,
    description: str | None = None,
):
    """Annotated type for a case-file quantity of ``kind``, parsed to an SI float.

    ``Quantity("speed")`` accepts ``"48.3 km/h"`` and yields ``13.4166…`` (m/s).
    Bounds (in SI) give the valid range and are reported in errors. A mapping
    (``{normal: {mean: "50 km/h", sd: "2 km/h"}}``) yields a
    :class:`crashrecon.distributions.Distribution` for Monte-Carlo runs.

    ``plausible`` names the plausible range (:data:`crashrecon.plausibility.RANGES`,
    e.g. ``"tyre_friction"``): a value outside it is accepted with a warning
    (an error with ``--strict``). By default the kind's own range applies where
    it has one (speeds up to 400 km/h, yaw rates, crush against the vehicle's
    length); ``None`` declares that the quantity has none. ``description`` is the
    key's meaning for the case-file reference (unit, sign, frame).
    """
    if kind not in KINDS:
        raise CrashReconError(f"unknown quantity kind {kind!r}")
    from crashrecon.plausibility import KIND_DEFAULTS, check_range_name

    if plausible == _KIND_DEFAULT:
        plausible = KIND_DEFAULTS.get(kind)
    check_range_name(plausible)
    unit = KINDS[kind].display["si"]

    from crashrecon.units import display_unit, from_si

    unit = display_unit(kind, "si")

    def shown_value(x: float) -> str:
        # in the display unit of the kind: an angle bound reads "45 °", not "0.785398 deg"
        return f"{from_si(x, kind, 'si'):g}"

    lo_text = (
        f"({shown_value(gt)}"
        if gt is not None
        else (f"[{shown_value(ge)}" if ge is not None else "(-inf")
    )
    hi_text = f"{shown_value(le)}]" if le is not None else "inf)"
    valid = f"{lo_text}, {hi_text}" + (f" {unit}" if unit else "")

    def check_bounds(value: Any) -> Any:
        from crashrecon.distributions import Distribution
        from crashrecon.links import Link

        if isinstance(value, Link):
            return value  # its value exists only once the source has run
        if isinstance(value, Distribution):
            value.check_support(ge=ge, le=le, gt=gt)
            return value
        bad = (
            (ge is not None and value < ge)
            or (gt is not None and value <= gt)
            or (le is not None and value > le)
        )
        if bad:
            shown = f"{shown_value(value)} {unit}" if unit else f"{value:g}"
            raise ValueError(f"{shown} is outside {valid}")
        return value

    from pydantic import AfterValidator

    return Annotated[
        Any,
        BeforeValidator(_quantity_validator(kind)),
        AfterValidator(check_bounds),
        WithJsonSchema(
            {
                "type": "string",
                "description": f"{KINDS[kind].description} with unit, e.g. '1 {unit}'",
            }
        ),
        Field(
            json_schema_extra={"kind": kind, "plausible": plausible},
            **({"description": description} if description else {}),
        ),
    ]


# ---------------------------------------------------------------------------
# Schema


class StrictModel(BaseModel):
    """Base of all case-file models: unknown keys are errors, values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)


class Vehicle(StrictModel):
    """A vehicle of the case. Only ``mass`` is always required; each analysis
    says which further properties it needs."""

    mass: Quantity(
        "mass",
        gt=0,
        plausible="vehicle_mass",
        description="Mass of the vehicle as it crashed (with occupants and load), e.g. "
        "'1450 kg' or '150 kp*s^2/m'. A train's mass is plausible with kind: train.",
    )
    kind: Literal["road", "train"] | None = Field(
        default=None,
        description="What the vehicle is, for the plausible ranges of its mass and length: "
        "road (the default when not given: cars, trucks, buses, two-wheelers) or train.",
    )
    description: str = Field(
        default="", description="Free text shown in reports (make, model, test mass...)."
    )
    yaw_inertia: (
        Quantity(
            "yaw_inertia",
            gt=0,
            plausible=None,  # checked against mass and length (radius_of_gyration range)
            description="Moment of inertia about the vertical axis through the centre of "
            "gravity, e.g. '2500 kg*m^2'. Give it or radius_of_gyration, not both.",
        )
        | None
    ) = None
    radius_of_gyration: (
        Quantity(
            "length",
            gt=0,
            description="Yaw radius of gyration k = sqrt(yaw_inertia/mass), m; the source paper's "
            "i. Plausible: 0.2-0.45 of the length (when the length is given).",
        )
        | None
    ) = None
    length: (
        Quantity(
            "length",
            gt=0,
            plausible="vehicle_length",
            description="Overall length, bumper to bumper, m. Bounds the plausible crush depth and "
            "radius of gyration.",
        )
        | None
    ) = None
    width: (
        Quantity(
            "length",
            gt=0,
            plausible="vehicle_width",
            description="Overall width (without mirrors), m.",
        )
        | None
    ) = None
    wheelbase: (
        Quantity(
            "length",
            gt=0,
            description="Distance between the front and rear axles, m.",
        )
        | None
    ) = None
    track_width: (
        Quantity(
            "length",
            gt=0,
            description="Distance between the left and right wheel centres of an axle, m.",
        )
        | None
    ) = None

    @model_validator(mode="after")
    def _inertia_once(self) -> Vehicle:
        if self.yaw_inertia is not None and self.radius_of_gyration is not None:
            raise ValueError("give yaw_inertia or radius_of_gyration, not both")
        return self

    def yaw_inertia_si(self, location: str = "vehicle") -> float:
        """Yaw inertia in kg·m², from ``yaw_inertia`` or ``mass·radius_of_gyration²``."""
        if self.yaw_inertia is not None:
            return self.yaw_inertia
        if self.radius_of_gyration is not None:
            return yaw_inertia_of(self.mass, self.radius_of_gyration)
        raise CaseFileError("needs yaw_inertia or radius_of_gyration", location=location)


def yaw_inertia_of(mass: Any, radius_of_gyration: Any) -> Any:
    """Yaw inertia ``m k²``, kg·m², of a mass (kg) with a radius of gyration (m)."""
    return mass * radius_of_gyration**2


class AnalysisSpec(StrictModel):
    """Base of every analysis's schema. Subclasses add ``type: Literal[...]``."""

    type: str = Field(description="The analysis type (see `crashrecon analyses`).")
    name: str = Field(
        default="",
        description="Unique name of the analysis in the case, used in output paths, links "
        '({from: "<name>.<output>"}) and reports; default <type>-<position>.',
    )
    title: str = Field(
        default="", description="Heading of the analysis in the output and reports."
    )

    #: vehicle-reference fields checked against ``vehicles`` (names of fields).
    vehicle_fields: ClassVar[tuple[str, ...]] = ()

    def implied_correlations(self) -> tuple[tuple[str, str, float], ...]:
        """Correlations of this analysis's own uncertain inputs that its data imply,
        as ``(path, path, coefficient)`` relative to the analysis (e.g. A and B of a
        fitted stiffness series). A pair the case's ``correlations:`` names keeps the
        case's coefficient."""
        return ()


@dataclass(frozen=True)
class AnalysisType:
    """A registered analysis: its case-file ``type``, schema and runner.

    ``adapter`` is the :class:`crashrecon.adapter.Adapter` when the analysis is
    written in three steps (inputs, core call, presentation; Monte Carlo then
    runs only the first two on arrays), else ``None`` (``run`` alone).
    """

    type: str
    spec: type[AnalysisSpec]
    run: Callable[[Any, Case], Any]
    summary: str
    adapter: Any = None


_REGISTRY: dict[str, AnalysisType] = {}


def register_analysis(type_name: str, spec: type[AnalysisSpec], summary: str = ""):
    """Decorator registering an analysis for ``type_name``: a function
    ``run(spec, case) -> AnalysisOutput``, or a :class:`crashrecon.adapter.Adapter`
    subclass (its three steps; it is instantiated once)."""

    def deco(obj: Any) -> Any:
        adapter = obj() if isinstance(obj, type) else None
        run = adapter.run if adapter is not None else obj
        old = _REGISTRY.get(type_name)
        if (
            old is not None
            and (old.run is not run)
            and (adapter is None or type(old.adapter) is not obj)
        ):
            raise CrashReconError(f"analysis type {type_name!r} registered twice")
        _REGISTRY[type_name] = AnalysisType(
            type_name, spec, run, summary or (obj.__doc__ or "").strip().split("\n")[0], adapter
        )
        return obj

    return deco


def analysis_types() -> dict[str, AnalysisType]:
    """All registered analysis types (imports every adapter module)."""
    from crashrecon.analyses import load_all

    load_all()
    return dict(sorted(_REGISTRY.items()))


def analysis_type_names() -> list[str]:
    """The case-file ``type`` names, in name order, without importing any adapter."""
    from crashrecon.analyses import MODULES

    return sorted({*MODULES, *_REGISTRY})


def analysis_type(type_name: str) -> AnalysisType:
    """The registered analysis ``type_name``, importing its adapter module on first use.

    Raises
    ------
    KeyError
        No analysis has that type name.
    """
    if type_name not in _REGISTRY:
        from crashrecon.analyses import load

        load(type_name)
    return _REGISTRY[type_name]


class Correlation(StrictModel):
    """Correlation of two uncertain inputs (Gaussian copula), by input path."""

    inputs: tuple[str, str] = Field(
        description="The two input paths, as Monte Carlo names them (vehicles.<vehicle>.<key>, "
        "analyses.<analysis name>.<key>); both must be distributions."
    )
    coefficient: float = Field(
        ge=-1.0, le=1.0, description="Correlation coefficient of the two inputs, -1 to 1."
    )


class ProbabilityQuestion(StrictModel):
    """A question: the probability that an output exceeds, or stays below, a value."""

    output: str = Field(description="The output path, <analysis name>.<output path>.")
    greater_than: str | float | None = Field(
        default=None, description="The value (with unit) the output is to exceed."
    )
    less_than: str | float | None = Field(
        default=None, description="The value (with unit) the output is to stay below."
    )

    @model_validator(mode="after")
    def _one_bound(self) -> ProbabilityQuestion:
        if (self.greater_than is None) == (self.less_than is None):
            raise ValueError("give exactly one of greater_than or less_than")
        return self


class DisplayUnits(StrictModel):
    """A display system with per-kind overrides: ``{system: metric, speed: mph}``."""

    system: Literal["metric", "si", "technical", "us"] = Field(
        default="metric", description="The base display system."
    )
    overrides: dict[str, str] = Field(
        default_factory=dict,
        exclude=True,
        description="Display units of single kinds, given as further keys: {speed: mph}.",
    )

    @model_validator(mode="before")
    @classmethod
    def _split(cls, data: Any) -> Any:
        if isinstance(data, str):  # `units: metric`, the common form
            return {"system": data, "overrides": {}}
        if not isinstance(data, Mapping):
            return data
        data = dict(data)
        system = data.pop("system", "metric")
        for kind, unit in data.items():
            if kind not in KINDS or KINDS[kind].dimensionless:
                shown = ", ".join(k for k, v in KINDS.items() if not v.dimensionless)
                raise ValueError(
                    f"unknown quantity kind {kind!r}; display units can be set for {shown}"
                )
            if not isinstance(unit, str):
                raise ValueError(f"{kind}: give the display unit as text, e.g. 'mph'")
        return {"system": system, "overrides": data}

    def name(self) -> str:
        from crashrecon.units import display_system

        try:
            return display_system(self.system, self.overrides)
        except UnitError as exc:
            raise ValueError(str(exc)) from None

    @model_validator(mode="after")
    def _known_units(self) -> DisplayUnits:
        self.name()
        return self


class CaseMetadata(StrictModel):
    """Who made the reconstruction, for whom and when: printed at the top of reports.

    All of it is given in the case file; nothing is taken from the clock.
    """

    analyst: str = Field(default="", description="Name of the analyst responsible for the case.")
    organisation: str = Field(default="", description="The analyst's organisation.")
    case_reference: str = Field(
        default="",
        description="The file or court reference of the case (e.g. 'LG Köln 12 O 34/26').",
    )
    date: str = Field(
        default="",
        pattern=r"^(\d{4}-\d{2}-\d{2})?$",
        description="Date of the report as the analyst states it, ISO 8601 (YYYY-MM-DD).",
    )


class _CaseHeader(StrictModel):
    """The top-level keys of a case file."""

    name: str = Field(default="", description="Short name of the case.")
    title: str = Field(default="", description="Title of the case, at the top of reports.")
    description: str = Field(
        default="", description="What happened and what is asked (free text, shown in reports)."
    )
    reference: str = Field(
        default="", description="Where the case or its method comes from (e.g. 'Source paper §9')."
    )
    units: DisplayUnits = Field(
        default_factory=lambda: DisplayUnits(system="metric"),
        description=(
            "Display units of the results: metric (km/h, kg, kN, kJ, m, °), si (m/s, N, J), "
            "technical (the source paper's kp, kp·s²/m, m·kp) or us (mph, lb, lbf, ft·lbf, ft); "
            "or a mapping {system: metric, speed: mph, ...} that overrides single kinds. "
            "Angles always show in degrees and yaw rates in °/s. Results are computed in SI "
            "whatever is chosen."
        ),
    )
    metadata: CaseMetadata = Field(
        default_factory=CaseMetadata,
        description="Analyst, organisation, case reference and date, shown at the top of reports.",
    )
    # strict: `seed: true` or `samples: 1e3` is a mistake, not seed 1 or 1000 samples
    seed: StrictInt | None = Field(
        default=None,
        ge=0,
        description="Seed of the Monte-Carlo random numbers (an integer >= 0; --seed overrides).",
    )
    samples: StrictInt | None = Field(
        default=None,
        gt=0,
        description="Number of Monte-Carlo samples of the distributions (--samples overrides); "
        "none: a single solve at the nominal values.",
    )
    check_failure_threshold: float = Field(
        default=0.05,
        description=(
            "Monte Carlo: the share of draws in which a consistency check may fail before it "
            "fails the run (exit code 3), a number 0–1 or a percentage ('5 %'); a check that "
            "fails in the nominal case fails the run whatever this says."
        ),
    )
    vehicles: dict[str, Vehicle] = Field(
        default_factory=dict,
        description="The vehicles by name (see Vehicle); analyses refer to them by that name.",
    )
    analyses: list[dict[str, Any]] = Field(
        min_length=1,
        description="The analyses, each a mapping with its type: and the keys of that type.",
    )
    correlations: list[Correlation] = Field(
        default_factory=list,
        description="Correlations between uncertain inputs (Monte Carlo), by input path.",
    )
    probabilities: list[ProbabilityQuestion] = Field(
        default_factory=list,
        description="Questions for the Monte Carlo: P(output > value) or P(output < value).",
    )
    outputs: list[str] = Field(
        default_factory=list,
        description="Output paths of interest (<analysis name>.<output path>): summarised first, "
        "exported with --samples-csv, and a run fails if one is not determined.",
    )
    plausibility: dict[str, Any] = Field(
        default_factory=dict,
        description="Relaxed plausible ranges by name, {name: [low, high]} with units, null for "
        "no bound, e.g. {tyre_friction: [0.05, 2.0]} for a racing tyre; the names and default "
        "ranges are in the section 'Plausible ranges' below.",
    )

    @field_validator("plausibility")
    @classmethod
    def _ranges(cls, value: dict[str, Any]) -> dict[str, Any]:
        from crashrecon.plausibility import parse_overrides

        parse_overrides(value)  # bad names and bounds fail here, at this key
        return value

    @field_validator("check_failure_threshold", mode="before")
    @classmethod
    def _share(cls, value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ValueError(f"{excerpt(value)} is not a share; give a number 0–1 or '5 %'")
        try:
            share = parse_quantity(value, "dimensionless", field="")
        except UnitError as exc:
            raise ValueError(str(exc).removeprefix(": ")) from None
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"{share:g} is outside [0, 1] (a share of the draws)")
        return share


@dataclass(frozen=True)
class Case:
    """A validated case: header, vehicles and analysis specs, all SI.

    Attributes
    ----------
    raw
        The document as read, untouched (for the input echo).
    sha256
        Hash of the file's bytes (or of the canonical JSON when built in memory).
    """

    name: str
    title: str
    description: str
    reference: str
    units: str
    seed: int | None
    samples: int | None
    vehicles: dict[str, Vehicle]
    analyses: tuple[AnalysisSpec, ...]
    raw: dict[str, Any] = field(repr=False)
    sha256: str = ""
    source: str = ""
    correlations: tuple[Correlation, ...] = ()
    probabilities: tuple[ProbabilityQuestion, ...] = ()
    outputs: tuple[str, ...] = ()
    metadata: CaseMetadata | None = None
    #: plausible ranges the case relaxes (``plausibility:``), by name, SI
    plausibility: Mapping[str, Any] = field(default_factory=dict)
    #: Share of Monte-Carlo draws a check may fail in and still pass (``crashrecon.verdict``).
    check_failure_threshold: float = 0.05

    def vehicle(self, name: str, location: str = "") -> Vehicle:
        try:
            return self.vehicles[name]
        except KeyError:
            raise CaseFileError(
                f"unknown vehicle {excerpt(name)}; the case defines {', '.join(self.vehicles) or 'none'}",
                location=location,
            ) from None

    def echo_si(self) -> dict[str, Any]:
        """The validated inputs in SI (for the JSON output and reports)."""
        return {
            "vehicles": {k: _dump(v) for k, v in self.vehicles.items()},
            "analyses": [_dump(a) for a in self.analyses],
        }


def _dump(model: BaseModel) -> dict[str, Any]:
    from crashrecon.core._result import to_builtin

    return to_builtin(model.model_dump(exclude_none=True))


def _loc(parts: tuple[Any, ...]) -> str:
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += f".{p}" if out else str(p)
    return out


def _format_validation_error(
    exc: ValidationError, prefix: tuple[Any, ...] = ()
) -> tuple[str, str]:
    errors = exc.errors(include_url=False)
    # A misspelt key also makes the real key "missing": report the misspelling.
    errors.sort(key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = _loc(
        prefix
        + tuple(
            p
            for p in err["loc"]
            if not (isinstance(p, str) and ("[" in p or p.startswith("function-")))
        )
    )
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key (check the spelling; see docs/case-files.md)"
    elif err["type"] == "missing":
        msg = "required field is missing"
    elif "input" in err and err["type"] not in ("value_error", "assertion_error"):
        msg = f"{msg} (got {excerpt(err['input'])})"
    more = len(exc.errors()) - 1
    if more:
        msg += f" (and {more} more problem{'s' if more > 1 else ''})"
    return msg, loc


def validate_case(document: Mapping[str, Any], *, source: str = "", sha256: str = "") -> Case:
    """Validate a parsed case document; see :func:`load_case`."""
    if not isinstance(document, Mapping):
        raise CaseFileError(
            "a case file must be a mapping with 'vehicles' and 'analyses'", path=source or None
        )
    from crashrecon.plausibility import parse_overrides

    raw = copy.deepcopy(dict(document))
    try:
        header = _CaseHeader.model_validate(raw)
    except ValidationError as exc:
        msg, loc = _format_validation_error(exc)
        raise CaseFileError(msg, location=loc, path=source or None) from None
    type_names = analysis_type_names()
    specs: list[AnalysisSpec] = []
    for i, entry in enumerate(header.analyses):
        where = f"analyses[{i}]"
        kind = entry.get("type")
        if kind is not None and not isinstance(kind, str):
            raise CaseFileError(
                f"'type' must be a name, got {excerpt(kind)}",
                location=f"{where}.type",
                path=source or None,
            )
        if kind is None:
            raise CaseFileError(
                f"missing 'type'; one of: {', '.join(type_names)}",
                location=where,
                path=source or None,
            )
        if kind not in type_names:
            raise CaseFileError(
                f"unknown analysis type {excerpt(kind)}; one of: {', '.join(type_names)}",
                location=f"{where}.type",
                path=source or None,
            )
        try:
            spec = analysis_type(kind).spec.model_validate(entry)
        except ValidationError as exc:
            msg, loc = _format_validation_error(exc, ("analyses", i))
            raise CaseFileError(msg, location=loc, path=source or None) from None
        for fname in spec.vehicle_fields:
            ref = getattr(spec, fname)
            refs = ref if isinstance(ref, (list, tuple)) else [ref]
            for j, r in enumerate(refs):
                if r is not None and r not in header.vehicles:
                    suffix = f"[{j}]" if isinstance(ref, (list, tuple)) else ""
                    raise CaseFileError(
                        f"unknown vehicle {excerpt(r)}; the case defines {', '.join(header.vehicles) or 'none'}",
                        location=f"{where}.{fname}{suffix}",
                        path=source or None,
                    )
        refs = [
            (f, getattr(spec, f)) for f in spec.vehicle_fields if isinstance(getattr(spec, f), str)
        ]
        for j, (f, r) in enumerate(refs):
            for g, other in refs[:j]:
                if r == other:
                    raise CaseFileError(
                        f"vehicle {excerpt(r)} is already {g}: a collision needs two different vehicles",
                        location=f"{where}.{f}",
                        path=source or None,
                    )
        if not spec.name:
            spec = spec.model_copy(update={"name": f"{kind}-{i + 1}"})
        specs.append(spec)
    names = [s.name for s in specs]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise CaseFileError(
            f"analysis names must be unique; repeated: {', '.join(sorted(dup))}",
            path=source or None,
        )
    # outputs: and probabilities: name analyses; a typo is an error on every run,
    # not only when --samples is given (their result fields are checked by run_case)
    questions = [q.output for q in header.probabilities]
    for where, paths in (("outputs", header.outputs), ("probabilities", questions)):
        for i, path in enumerate(paths):
            analysis = path.partition(".")[0]
            if analysis not in names:
                loc = f"{where}[{i}]" if where == "outputs" else f"{where}[{i}].output"
                raise CaseFileError(
                    f"output {excerpt(path)}: no analysis named {excerpt(analysis)}; "
                    f"analyses: {', '.join(names)}",
                    location=loc,
                    path=source or None,
                )
    if not sha256:
        sha256 = hashlib.sha256(json.dumps(raw, sort_keys=True, default=str).encode()).hexdigest()
    case = Case(
        name=header.name,
        title=header.title,
        description=header.description,
        reference=header.reference,
        units=header.units.name(),
        seed=header.seed,
        samples=header.samples,
        vehicles=dict(header.vehicles),
        analyses=tuple(specs),
        raw=raw,
        sha256=sha256,
        source=source,
        correlations=tuple(header.correlations)
        + _implied_correlations(specs, header.correlations),
        probabilities=tuple(header.probabilities),
        outputs=tuple(header.outputs),
        metadata=header.metadata,
        plausibility=parse_overrides(header.plausibility),
        check_failure_threshold=header.check_failure_threshold,
    )
    _check_correlations(case)
    from crashrecon.links import analysis_order

    analysis_order(case)  # unknown sources and cycles fail here, before any run
    return case


def _implied_correlations(
    specs: list[AnalysisSpec], given: list[Correlation]
) -> tuple[Correlation, ...]:
    """The analyses' implied correlations (:meth:`AnalysisSpec.implied_correlations`)
    of pairs the case does not correlate itself."""
    named = {frozenset(c.inputs) for c in given}
    out = []
    for spec in specs:
        for a, b, rho in spec.implied_correlations():
            pair = (f"analyses.{spec.name}.{a}", f"analyses.{spec.name}.{b}")
            if frozenset(pair) not in named:
                out.append(Correlation(inputs=pair, coefficient=rho))
    return tuple(out)


def _parse_text(text: str, fmt: str, source: str) -> Any:
    from crashrecon._parse import parse_text

    return parse_text(text, fmt, source)


_FORMATS = {".yaml": "yaml", ".yml": "yaml", ".toml": "toml", ".json": "json"}


def load_case_text(
    text: str, fmt: Literal["yaml", "toml", "json"] = "yaml", source: str = "<string>"
) -> Case:
    """Validate a case given as text in ``fmt``."""
    doc = _parse_text(text, fmt, source)
    return validate_case(doc, source=source, sha256=hashlib.sha256(text.encode()).hexdigest())


def load_case(path: str | Path) -> Case:
    """Read and validate a case file (YAML, TOML or JSON by extension).

    Raises
    ------
    CaseFileError
        Missing or unreadable file, syntax error, unknown key, missing field,
        wrong dimension, value out of range, unknown vehicle reference.
    """
    p = Path(path)
    fmt = _FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise CaseFileError(
            f"unknown case-file extension {p.suffix!r}; use .yaml, .toml or .json", path=str(p)
        )
    from crashrecon._limits import CASE_SIZE_ENV, read_bounded

    # bounded, regular files only: /dev/zero or a FIFO named as a case is refused, not read
    data = read_bounded(
        p, CASE_SIZE_ENV, lambda why: CaseFileError(f"the file {why}", path=str(p)), "case file"
    )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise CaseFileError("the file is not UTF-8 text", path=str(p)) from None
    doc = _parse_text(text, fmt, str(p))
    return validate_case(doc, source=str(p), sha256=hashlib.sha256(data).hexdigest())


def resolve_data_path(text: str, case: Case, location: str) -> Path:
    """Resolve a case file's data path (a crash-test folder or file).

    An absolute path is taken as is; a relative one is looked up beside the
    case file, in the working directory, in ``$CRASHRECON_DATA`` and in the
    shipped data (:func:`crashrecon.data.data_candidates`) — so shipped
    examples can say ``data: nhtsa/v10146``.

    Raises
    ------
    CaseFileError
        Nothing exists at any of the places tried (they are listed).
    """
    from crashrecon.data import data_candidates, not_found_message, path_exists

    folder: Path | None = None
    if case.source.startswith("example:"):
        from crashrecon.shipped import example_path

        folder = example_path(case.source.removeprefix("example:")).parent
    elif case.source and not case.source.startswith("<"):
        folder = Path(case.source).resolve().parent
    candidates = data_candidates(text, folder)
    for c, _ in candidates:
        if path_exists(c):
            return c.resolve()
    raise CaseFileError(
        not_found_message(text, candidates), location=location, path=case.source or None
    )


def finite_or_error(value: float, location: str) -> float:
    """Guard for derived values that must be finite."""
    if not math.isfinite(value):
        raise CaseFileError(f"computed value {value} is not finite", location=location)
    return value


def uncertain_inputs(case: Case) -> dict[str, Any]:
    """All distributions of ``case`` by input path, in a stable order."""
    from crashrecon.distributions import Distribution

    found: dict[str, Any] = {}

    def probe(path: str, value: Any) -> Any:
        if isinstance(value, Distribution):
            found[path] = value
        return value

    map_inputs(case, probe)
    return found


def has_distributions(case: Case) -> bool:
    """True if any input of ``case`` is a distribution (an uncertain input)."""
    return bool(uncertain_inputs(case))


def nominal_case(case: Case) -> Case:
    """``case`` with every distribution replaced by its nominal value."""
    from crashrecon.distributions import Distribution

    return map_inputs(case, lambda _, x: x.nominal if isinstance(x, Distribution) else x)


def _check_correlations(case: Case) -> None:
    if not case.correlations:
        return
    known = uncertain_inputs(case)
    for i, corr in enumerate(case.correlations):
        for j, path in enumerate(corr.inputs):
            if path not in known:
                hint = ", ".join(known) or "none: give the inputs as distributions first"
                raise CaseFileError(
                    f"{excerpt(path)} is not an uncertain input; the uncertain inputs are: {hint}",
                    location=f"correlations[{i}].inputs[{j}]",
                    path=case.source or None,
                )
        if corr.inputs[0] == corr.inputs[1]:
            raise CaseFileError(
                "an input cannot be correlated with itself",
                location=f"correlations[{i}]",
                path=case.source or None,
            )
        pair = frozenset(corr.inputs)
        for j, earlier in enumerate(case.correlations[:i]):
            if frozenset(earlier.inputs) == pair:
                raise CaseFileError(
                    f"this pair is already correlated by correlations[{j}]; give each pair once",
                    location=f"correlations[{i}]",
                    path=case.source or None,
                )
