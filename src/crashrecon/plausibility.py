"""Plausible ranges of case-file quantities: warnings for valid but unlikely inputs.

A quantity's *valid* range (``Quantity("mass", gt=0)``) says what the physics
accepts; outside it the case is refused. Its *plausible* range says what a real
collision of road vehicles is likely to show: a tyre–road friction of 12.5 or a
vehicle of 1 g is valid arithmetic but almost surely a typing error. Both are
declared together, in the field's ``Quantity(kind, ..., plausible="name")``; the
names are those of :data:`RANGES`, where each range has its bounds, what it is
and its source.

A value outside its plausible range, or a distribution that puts more than
:data:`DISTRIBUTION_SHARE` of its probability outside it, gives a warning that
names the key, the value and the range. The warnings travel with the analysis
outputs (terminal, JSON, report); ``--strict`` makes them errors (exit 2).

A case relaxes a range with ``plausibility: {tyre_friction: [0.05, 2.0]}``
(bounds with units, ``null`` for none), and a vehicle with ``kind: train``
takes the train ranges of mass and length instead of the road vehicle's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from crashrecon.units import display_unit, format_value, from_si, parse_quantity

if TYPE_CHECKING:  # annotations only
    from crashrecon.case import Case

__all__ = [
    "DISTRIBUTION_SHARE",
    "RANGES",
    "Finding",
    "PlausibleRange",
    "findings",
    "plausibility_error",
    "with_plausibility_warnings",
]

#: A distribution with more probability than this outside its plausible range is warned about.
DISTRIBUTION_SHARE = 0.01


@dataclass(frozen=True)
class PlausibleRange:
    """A plausible range of one physical quantity (bounds in SI).

    Attributes
    ----------
    name
        Its key in a case's ``plausibility:`` mapping (``tyre_friction``).
    kind
        Quantity kind of the bounds (:data:`crashrecon.units.KINDS`).
    low, high
        Bounds in SI; ``None`` for no bound on that side.
    what
        What the quantity is, as a warning says it ("tyre-road friction coefficient").
    source
        Where the bounds come from (a standard, a handbook, or "crashrecon's envelope").
    magnitude
        Compare the magnitude ``|x|`` (signed quantities: velocity components, yaw rates).
    relative_to
        ``None`` for an absolute range; ``"length"`` for a ratio to the vehicle's
        length (the bounds are then dimensionless fractions of it).
    """

    name: str
    kind: str
    low: float | None
    high: float | None
    what: str
    source: str
    magnitude: bool = False
    relative_to: str | None = None
    hint: str = ""

    def text(self, system: str = "si") -> str:
        """The range as shown in warnings and docs, in the display units of ``system``."""
        if self.relative_to is not None:
            return f"[{self.low:g}, {self.high:g}] × the vehicle's {self.relative_to}"
        unit = display_unit(self.kind, system)

        def shown(x: float | None, default: str) -> str:
            if x is None:
                return default
            return _number(from_si(x, self.kind, system))

        lo = shown(self.low, "-inf")
        sep = "" if unit == "°" else " "
        if self.magnitude and self.low is None:
            return f"|x| ≤ {shown(self.high, 'inf')}{sep}{unit}".rstrip()
        return f"[{lo}, {shown(self.high, 'inf')}]{sep}{unit}".rstrip()

    def share_outside(self, dist: Any) -> float:
        """Probability that a draw of ``dist`` falls outside this (absolute) range."""
        lo, hi = self.low, self.high
        if self.magnitude:
            share = 0.0
            if hi is not None:
                share += dist.cdf(-hi) + dist.sf(hi)
            if lo is not None and lo > 0:
                share += dist.cdf(lo) - dist.cdf(-lo)
            return share
        share = dist.cdf(lo) if lo is not None else 0.0
        if hi is not None:
            share += dist.sf(hi)
        return share

    def contains(self, x: float) -> bool:
        y = abs(x) if self.magnitude else x
        return (self.low is None or y >= self.low) and (self.high is None or y <= self.high)


def _r(*args: Any, **kwargs: Any) -> tuple[str, PlausibleRange]:
    rng = PlausibleRange(*args, **kwargs)
    return rng.name, rng


_KMH = 1 / 3.6
_DEG = math.pi / 180

#: The plausible ranges, by the name fields and ``plausibility:`` use. Sources: see
#: docs/case-files.md ("Plausible ranges"); the bounds are deliberately wide: a warning
#: should mean "look again", not "unusual but real".
RANGES: dict[str, PlausibleRange] = dict(
    (
        _r(
            "tyre_friction",
            "dimensionless",
            0.05,
            1.5,
            "tyre-road friction coefficient",
            "Wong, Theory of Ground Vehicles (Wiley), §1.4: about 0.07-0.1 on ice to 0.8-0.9 "
            "on dry asphalt for road tyres; racing tyres reach about 1.5",
        ),
        _r(
            "contact_friction",
            "dimensionless",
            0.0,
            1.5,
            "friction coefficient between the colliding bodies",
            "crashrecon's envelope (steel on steel about 0.6, rubber on steel up to about 1)",
        ),
        _r(
            "sliding_friction",
            "dimensionless",
            0.1,
            1.5,
            "friction coefficient of a body sliding on the road (a pedestrian, a vehicle on "
            "its side)",
            "crashrecon's envelope around published pedestrian-road values (about 0.4-0.8)",
        ),
        _r(
            "vehicle_mass",
            "mass",
            50.0,
            60_000.0,
            "mass of a road vehicle",
            "crashrecon issue 16; 60 t is the European Modular System combination "
            "(Directive 96/53/EC allows 40-44 t in international traffic)",
            hint="give the vehicle kind: train if it is one",
        ),
        _r(
            "train_mass",
            "mass",
            10_000.0,
            1.0e8,
            "mass of a train",
            "a rail vehicle weighs at least about 10 t; the heaviest heavy-haul ore trains "
            "about 1e5 t",
        ),
        _r(
            "vehicle_length",
            "length",
            1.0,
            26.0,
            "length of a road vehicle",
            "Directive 96/53/EC: 25.25 m for a European Modular System combination",
            hint="give the vehicle kind: train if it is one",
        ),
        _r(
            "train_length",
            "length",
            5.0,
            4000.0,
            "length of a train",
            "crashrecon's envelope: one rail vehicle to the longest heavy-haul trains",
        ),
        _r(
            "vehicle_width",
            "length",
            0.3,
            3.5,
            "width of a vehicle",
            "Directive 96/53/EC: 2.55 m (2.60 m refrigerated); wide loads and rail vehicles "
            "up to about 3.4 m",
        ),
        _r(
            "speed",
            "speed",
            None,
            400.0 * _KMH,
            "speed",
            "crashrecon issue 16: above the top speed of any vehicle in ordinary traffic",
            magnitude=True,
        ),
        _r(
            "yaw_rate",
            "angular_velocity",
            None,
            720.0 * _DEG,
            "yaw rate",
            "crashrecon's envelope: two turns a second",
            magnitude=True,
        ),
        _r(
            "restitution",
            "dimensionless",
            0.0,
            0.6,
            "coefficient of restitution of a vehicle collision",
            "vehicle-to-vehicle and barrier tests give about 0-0.3 at moderate speeds and "
            "rarely above 0.5 even at low speeds (Antonetti, SAE 980552, 1998)",
        ),
        _r(
            "grade",
            "dimensionless",
            None,
            0.4,
            "road grade (rise over run)",
            "the steepest public streets are about 35-37 % (e.g. Ffordd Pen Llech, Harlech)",
            magnitude=True,
        ),
        _r(
            "rolling_resistance",
            "dimensionless",
            0.0,
            0.3,
            "rolling-resistance coefficient",
            "Wong, Theory of Ground Vehicles, §1.2: about 0.01-0.015 for car tyres on "
            "asphalt, up to about 0.3 in loose sand",
        ),
        _r(
            "body_mass",
            "mass",
            3.0,
            250.0,
            "body mass of a pedestrian",
            "crashrecon's envelope: a newborn to the heaviest adults in ordinary life",
        ),
        _r(
            "radius_of_gyration",
            "dimensionless",
            0.2,
            0.45,
            "yaw radius of gyration",
            "a uniform slab of length L and width W has k = sqrt((L²+W²)/12) ≈ 0.29-0.32 L; "
            "measured cars lie near it (MacInnis et al., SAE 970951, 1997; "
            "Garrott et al., SAE 881767, 1988)",
            relative_to="length",
        ),
        _r(
            "crush",
            "dimensionless",
            0.0,
            1.0,
            "crush depth",
            "a vehicle cannot be crushed by more than its length",
            relative_to="length",
        ),
    )
)

#: The ranges a vehicle of ``kind: train`` takes instead of a road vehicle's.
TRAIN_RANGES = {"vehicle_mass": "train_mass", "vehicle_length": "train_length"}

#: The plausible range a quantity kind has when its field names none.
KIND_DEFAULTS = {"speed": "speed", "angular_velocity": "yaw_rate", "crush": "crush"}


def check_range_name(name: str | None) -> None:
    """Refuse an unknown range name in a field declaration (a programming error)."""
    if name is not None and name not in RANGES:
        raise KeyError(f"unknown plausible range {name!r}; one of {', '.join(RANGES)}")


def parse_overrides(raw: Mapping[str, Any]) -> dict[str, PlausibleRange]:
    """The ranges a case's ``plausibility:`` mapping sets (``{name: [low, high]}``).

    Raises
    ------
    ValueError
        An unknown name, or bounds that are not a pair of quantities of the range's kind.
    """
    import dataclasses

    out = {}
    for name, bounds in raw.items():
        if name not in RANGES:
            raise ValueError(f"{name}: unknown plausible range; one of {', '.join(RANGES)}")
        base = RANGES[name]
        if not isinstance(bounds, (list, tuple)) or len(bounds) != 2:
            raise ValueError(f"{name}: give [low, high] (null for no bound), got {bounds!r}")
        parsed = []
        for b in bounds:
            if b is None:
                parsed.append(None)
                continue
            try:
                parsed.append(parse_quantity(b, base.kind, field=name))
            except Exception as exc:
                raise ValueError(str(exc)) from None
        lo, hi = parsed
        if lo is not None and hi is not None and not lo <= hi:
            raise ValueError(f"{name}: low {bounds[0]} is above high {bounds[1]}")
        out[name] = dataclasses.replace(base, low=lo, high=hi)
    return out


@dataclass(frozen=True)
class Finding:
    """One input outside its plausible range.

    Attributes
    ----------
    path
        The input's path (``vehicles.car1.mass``, ``analyses.<name>.friction``).
    analysis
        The analysis whose output carries the warning.
    message
        The warning: key, value, range and how to relax it.
    """

    path: str
    analysis: str
    message: str


def _meta(obj: Any, key: str, found: list[Any]) -> None:
    """Collect the ``key`` entries of the Quantity annotations in ``obj`` (through unions)."""
    import typing

    extra = getattr(obj, "json_schema_extra", None)
    if isinstance(extra, dict) and "kind" in extra:
        found.append((extra["kind"], extra.get(key)))
        return
    for meta in getattr(obj, "metadata", None) or getattr(obj, "__metadata__", ()) or ():
        _meta(meta, key, found)
    for arg in typing.get_args(obj):
        _meta(arg, key, found)


def field_range_name(model: type, field: str) -> str | None:
    """The plausible-range name a model's field declares (``None`` if none)."""
    info = model.model_fields[field]
    found: list[Any] = []
    _meta(info, "plausible", found)
    _meta(info.annotation, "plausible", found)
    names = {name for _, name in found}
    return names.pop() if len(names) == 1 else None


def _leaves(value: Any, path: str) -> Iterator[tuple[str, Any]]:
    """Numbers and distributions under a field value (lists, tuples, mappings), with paths."""
    from pydantic import BaseModel

    if isinstance(value, BaseModel):
        return
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{path}.{k}")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from _leaves(v, f"{path}[{i}]")
    elif isinstance(value, (float, int)) and not isinstance(value, bool):
        yield path, float(value)
    elif type(value).__name__ == "Distribution":
        yield path, value


def _walk_model(model: Any, path: str, train: bool) -> Iterator[tuple[str, Any, str]]:
    """``(path, value, range name)`` of every input under ``model`` with a plausible range."""
    from pydantic import BaseModel

    for name in type(model).model_fields:
        value = getattr(model, name)
        if value is None or name not in model.model_fields_set:
            continue  # a default is not the user's value
        here = f"{path}.{name}"
        rng = field_range_name(type(model), name)
        if rng is not None:
            if train:
                rng = TRAIN_RANGES.get(rng, rng)
            for p, x in _leaves(value, here):
                yield p, x, rng
        items = value if isinstance(value, (list, tuple)) else [value]
        for i, item in enumerate(items):
            if isinstance(item, BaseModel):
                sub = f"{here}[{i}]" if isinstance(value, (list, tuple)) else here
                yield from _walk_model(item, sub, train)


def _number(v: float) -> str:
    """A bound as people write it: ``0.05``, ``60 000``, ``1e+08``."""
    if 1e4 <= abs(v) < 1e9:
        return f"{float(f'{v:.4g}'):,.0f}".replace(",", "\u2009")  # as format_value groups
    return f"{v:.4g}"


def _shown(x: float, kind: str, system: str) -> str:
    return format_value(x, kind, system, digits=4)


def findings(case: Case) -> list[Finding]:
    """Every input of ``case`` outside its plausible range, in case order.

    A vehicle's finding is carried by the first analysis that names the vehicle
    (else by the first analysis), so that it is said once.
    """
    from crashrecon.distributions import Distribution

    ranges = {**RANGES, **case.plausibility}
    system = case.units
    relax = "relax it with plausibility: {{{name}: [low, high]}} in the case"
    first = case.analyses[0].name if case.analyses else ""
    user_of: dict[str, str] = {}
    for spec in case.analyses:
        for f in spec.vehicle_fields:
            refs = getattr(spec, f)
            for r in refs if isinstance(refs, (list, tuple)) else [refs]:
                if isinstance(r, str):
                    user_of.setdefault(r, spec.name)
    out: list[Finding] = []

    def say(path: str, analysis: str, rng: PlausibleRange, what: str) -> None:
        out.append(
            Finding(
                path,
                analysis,
                f"{path}: {what} the plausible range {rng.text(system)} "
                f"({rng.what}); check the input, "
                + (f"{rng.hint}, " if rng.hint else "")
                + f"or {relax.format(name=rng.name)}",
            )
        )

    def check(path: str, analysis: str, x: Any, rng: PlausibleRange) -> None:
        if isinstance(x, Distribution):
            share = rng.share_outside(x)
            if share > DISTRIBUTION_SHARE:
                lead = f"the {x.family} distribution puts {share:.1%} of its draws outside"
                say(path, analysis, rng, lead)
        elif not rng.contains(x):
            say(path, analysis, rng, f"{_shown(x, rng.kind, system)} is outside")

    for vname, veh in case.vehicles.items():
        train = getattr(veh, "kind", "road") == "train"
        where = user_of.get(vname, first)
        for p, x, name in _walk_model(veh, f"vehicles.{vname}", train):
            check(p, where, x, ranges[name])
        _vehicle_consistency(vname, veh, where, ranges, say, out)
    for spec in case.analyses:
        prefix = f"analyses.{spec.name}."
        for p, x, name in _walk_model(spec, prefix[:-1], False):
            rng = ranges[name]
            if rng.relative_to is None:
                check(p, spec.name, x, rng)
                continue
            # a crush depth: against the length of its vehicle, where that is known
            field = re.match(r"\w+", p[len(prefix) :]).group()
            owner, length = _crush_owner(case, spec, field)
            depth = _nominal(x)
            if length and depth is not None and not rng.contains(depth / length):
                shown = _shown(depth, "crush", system)
                lead = f"{shown} ({depth / length:.3g} × the length of {owner}) is outside"
                say(p, spec.name, rng, lead)
    return out


def _nominal(x: Any) -> float | None:
    from crashrecon.distributions import Distribution

    if isinstance(x, Distribution):
        return x.nominal
    if isinstance(x, (float, int)) and not isinstance(x, bool):
        return float(x)
    return None  # a link: known only once its source has run


def _vehicle_consistency(vname, veh, where, ranges, say, out) -> None:
    """Yaw inertia against mass and length; wheelbase and track against length and width."""
    path = f"vehicles.{vname}"
    length = _nominal(veh.length) if veh.length is not None else None
    mass = _nominal(veh.mass)
    if getattr(veh, "kind", "road") != "train" and length and mass:
        k = key = None
        if veh.radius_of_gyration is not None:
            k, key = _nominal(veh.radius_of_gyration), "radius_of_gyration"
        elif veh.yaw_inertia is not None:
            inertia = _nominal(veh.yaw_inertia)
            k = math.sqrt(inertia / mass) if inertia is not None and inertia > 0 else None
            key = "yaw_inertia"
        rng = ranges["radius_of_gyration"]
        if k is not None and not rng.contains(k / length):
            say(
                f"{path}.{key}",
                where,
                rng,
                f"k = sqrt(yaw_inertia/mass) = {k:.3g} m ({k / length:.3g} × the length "
                f"{length:g} m) is outside",
            )
    for part, whole in (("wheelbase", "length"), ("track_width", "width")):
        a = _nominal(getattr(veh, part)) if getattr(veh, part) is not None else None
        b = _nominal(getattr(veh, whole)) if getattr(veh, whole) is not None else None
        if a is not None and b is not None and a > b:
            out.append(
                Finding(
                    f"{path}.{part}",
                    where,
                    f"{path}.{part}: {a:g} m is more than the vehicle's {whole} {b:g} m; "
                    "check both inputs",
                )
            )


def _crush_owner(case: Case, spec: Any, field: str) -> tuple[str | None, float | None]:
    """The vehicle a crush under ``field`` belongs to, and its length (``None`` if unknown).

    A field ending in ``_<n>`` (``damage_1``) belongs to the spec's ``vehicle_<n>``;
    otherwise, when the analysis names exactly one vehicle, to that one.
    """
    suffix = field.rpartition("_")[2]
    if suffix.isdigit() and f"vehicle_{suffix}" in type(spec).model_fields:
        owner = getattr(spec, f"vehicle_{suffix}")
    else:
        named = [getattr(spec, f) for f in spec.vehicle_fields]
        named = [n for n in named if isinstance(n, str)]
        owner = named[0] if len(named) == 1 else None
    veh = case.vehicles.get(owner) if isinstance(owner, str) else None
    if veh is None or veh.length is None:
        return owner, None
    return owner, _nominal(veh.length)


def with_plausibility_warnings(case: Case, outputs: list[Any]) -> list[Any]:
    """``outputs`` with each analysis's plausibility warnings added to its own."""
    import dataclasses

    by_analysis: dict[str, list[str]] = {}
    for f in findings(case):
        by_analysis.setdefault(f.analysis, []).append(f.message)
    return [
        dataclasses.replace(o, warnings=(*by_analysis[o.name], *o.warnings))
        if o.name in by_analysis
        else o
        for o in outputs
    ]


def plausibility_error(case: Case):
    """The ``--strict`` error for ``case`` (a :class:`CaseFileError`), or ``None``."""
    from crashrecon.errors import CaseFileError

    found = findings(case)
    if not found:
        return None
    more = len(found) - 1
    tail = f" (and {more} more implausible input{'s' if more > 1 else ''})" if more else ""
    return CaseFileError(
        f"{found[0].message} (--strict: implausible inputs are errors){tail}",
        path=case.source or None,
    )
