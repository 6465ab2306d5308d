"""Case-file analyses of chain collisions: N vehicles in a line (paper §8).

Two types:

- ``chain_spring``: the spring model in the time domain (every adjacent pair
  through its crush springs, contacts overlapping in time, gaps, repeated
  contact, tabulated force–deflection curves, a barrier ahead);
- ``chain_sequential``: instantaneous impacts one pair at a time, in a given
  order (the paper's "car 3 hits car 2 first") or in the order the gaps
  produce, with repeated contacts.

Vehicles are listed from the rear to the front.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import no_impact_warnings, v
from crashrecon.analyses.springs import CrushSpring, crush_law
from crashrecon.case import AnalysisSpec, Case, Quantity, register_analysis
from crashrecon.core import chain, springs
from crashrecon.errors import InputError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §8 and Figs. 7–9 (chain-reaction collisions).",
    "Brach, Brach & Mason, Vehicle Accident Analysis and Reconstruction Methods, 3rd ed., SAE.",
)
ASSUMPTIONS_COMMON = (
    "All vehicles on one line; no tyre, brake or drive forces during the contacts.",
    "Vehicles are listed from the rear to the front; velocities are positive forwards.",
)
ASSUMPTIONS_SPRING = (
    *ASSUMPTIONS_COMMON,
    "Each face is a massless crush spring (linear or tabulated loading, unloading by the "
    "face's rule); the two faces of a pair carry the same force (springs in series).",
    "A crush zone remembers its maximum crush: a later contact runs up its unloading line "
    "(elastic) and only beyond the earlier maximum on the loading curve again.",
)
ASSUMPTIONS_SEQUENTIAL = (
    *ASSUMPTIONS_COMMON,
    "Each impact is instantaneous and involves one pair only (§2–4 with restitution k); the "
    "other vehicles are not touched during it.",
    "Gaps change only by the vehicles' motion between impacts, not by the crush.",
    "An impact's energy loss is split between the two crush zones in proportion to their "
    "compliances 1/c (exact for linear springs in series with one k); equal when no "
    "stiffness is given, nothing to a barrier.",
)
METHOD_SPRING = """Every adjacent pair j in contact through its two crush springs in series:
$$ m_i ẍ_i = P_{i−1} − P_i,  P_j = P_j(x_j − x_{j+1} − gap_j) ≥ 0 (equal force on both faces)
Loading curve to maximum compression (event ẋ_j − ẋ_{j+1} = 0), the drop to the unloading
lines, unloading to separation (event: zero force), touch again when the deformed faces meet;
integrated with DOP853 (Dormand–Prince 8th order) between the events.
§8's limit: three equal cars at once — the middle one keeps its speed, each outer car meets it
like a wall through c/2:
$$ ω² = c/(2m),  a = Δv/ω,  E_0 = m Δv²/2,  lost (1 − k²) E_0 per impact"""
METHOD_SEQUENTIAL = """Each impact, pair j (rear j, front j+1), as a collinear impact (§2–4):
$$ u = (m_j v_j + m_{j+1} v_{j+1})/(m_j + m_{j+1}),  v_j' = u − k m_{j+1} Δv/(m_j + m_{j+1})
$$ E_v = (1 − k²)/2 · m_j m_{j+1}/(m_j + m_{j+1}) · Δv²,  E_rear = E_v (1/c_rear)/(1/c_rear + 1/c_front)
Order: as given, or the pair that closes its gap first (gap/Δv), until no pair closes any more.
The paper's §8 estimate (k ≈ 0 for the speeds, then (1 − k²) on the energies):
$$ E = m/4 (1 − k²) [Δv_1² + Δv_2²]"""


class _Line(AnalysisSpec):
    vehicle_fields = ("vehicles",)
    vehicles: list[str] = Field(
        min_length=1,
        description="Names of the vehicles in the line, rear vehicle first (in vehicles:).",
    )
    velocities: list[
        Quantity(
            "speed",
            description="Velocity of each vehicle before the first impact, rear vehicle first; positive forwards (the direction of travel of the line).",
        )
    ]
    wall: bool = Field(
        False, description="true: a rigid barrier stands in front of the first (front) vehicle."
    )

    @model_validator(mode="after")
    def _line(self):
        if len(self.velocities) != len(self.vehicles):
            raise ValueError(
                f"velocities: give one per vehicle ({len(self.vehicles)}), rear vehicle first"
            )
        if len(set(self.vehicles)) != len(self.vehicles):
            raise ValueError("vehicles: a vehicle can appear only once in the line")
        if len(self.vehicles) + self.wall < 2:
            raise ValueError("a chain needs at least two bodies (two vehicles, or wall: true)")
        return self

    def labels(self) -> list[str]:
        return [*self.vehicles, *(["barrier"] if self.wall else [])]

    def masses(self, case: Case) -> list[Any]:
        out = [case.vehicle(n).mass for n in self.vehicles]
        return [*out, *([math.inf] if self.wall else [])]

    def speeds(self) -> list[Any]:
        return [*self.velocities, *([0.0] if self.wall else [])]

    def read_line(self, case: Case) -> CoreInputs:
        """(a) for the line: ``labels``, ``masses`` ``m{i}`` and ``velocities`` ``v{i}``, rear
        first, each with its path (a barrier: ``inf`` and 0, no path)."""
        x = CoreInputs()
        x.read("labels", tuple(self.labels()))
        for i, name in enumerate(self.vehicles):
            x.read(f"m{i}", case.vehicle(name).mass, f"vehicles.{name}.mass")
            x.read(f"v{i}", self.velocities[i], f"analyses.{self.name}.velocities[{i}]")
        if self.wall:
            x.read(f"m{len(self.vehicles)}", math.inf)
            x.read(f"v{len(self.vehicles)}", 0.0)
        return x


def _masses(x: CoreInputs) -> list[Any]:
    return [x[f"m{i}"] for i in range(len(x.labels))]


def _speeds(x: CoreInputs) -> list[Any]:
    return [x[f"v{i}"] for i in range(len(x.labels))]


def _result(labels: tuple[str, ...], r: chain.ChainCollision) -> dict[str, Any]:
    """The chain's result and each body's, by name (the JSON's ``<name>.<vehicle>.…``)."""
    return {"chain": r, **{name: r.vehicle(i) for i, name in enumerate(labels)}}


def _stack(values: list[Any], samples: tuple[int, ...] = ()) -> np.ndarray:
    """One row per vehicle; Monte-Carlo samples (arrays of shape ``samples``, (N,)) on the
    second axis, also for a row of constants (so that (3,) never meets (3, 1))."""
    arrays = [np.asarray(x, dtype=float) for x in values]
    return np.stack(np.broadcast_arrays(*arrays, np.empty(samples))[:-1])


def _samples(x: CoreInputs) -> tuple[int, ...]:
    """The shape of the drawn samples among the inputs (() in a single solve)."""
    return np.broadcast_shapes(
        *(np.shape(a) for a in x.values() if isinstance(a, (float, np.ndarray)))
    )


def _vehicle_table(labels: list[str], r: chain.ChainCollision, extra=()) -> Table:
    rows = [
        ("velocity before", *(v(r.velocities_before[i], "speed") for i in range(len(labels)))),
        ("velocity after", *(v(r.velocities_after[i], "speed") for i in range(len(labels)))),
        ("ΔV (net)", *(v(r.delta_v[i], "speed") for i in range(len(labels)))),
        ("Σ |ΔV| over its impacts", *(v(r.delta_v_total[i], "speed") for i in range(len(labels)))),
        ("energy absorbed", *(v(r.energy_absorbed[i], "energy") for i in range(len(labels)))),
        ("share of the energy", *(v(r.energy_share[i]) for i in range(len(labels)))),
        *extra,
    ]
    return Table("Each vehicle (rear first)", ("quantity", *labels), tuple(rows))


def _impact_table(labels: list[str], r: chain.ChainCollision, timed: bool) -> Table:
    rows = []
    for e in range(r.impact_contact.shape[0]):
        if not bool(r.impact_occurred[e]):
            continue
        j = int(r.impact_contact[e])
        rows.append(
            (
                f"{e + 1}: {labels[j]} → {labels[j + 1]}",
                v(r.impact_time[e], "time") if timed else "—",
                v(r.impact_closing_speed[e], "speed"),
                v(r.impact_delta_v_rear[e], "speed"),
                v(r.impact_delta_v_front[e], "speed"),
                v(r.impact_restitution[e]),
                v(r.impact_energy_loss[e], "energy"),
                v(r.impact_energy_rear[e], "energy"),
                v(r.impact_energy_front[e], "energy"),
            )
        )
    return Table(
        "Impacts in time order",
        (
            "impact",
            "time",
            "closing speed",
            "ΔV rear",
            "ΔV front",
            "k",
            "energy",
            "to rear",
            "to front",
        ),
        tuple(rows),
    )


def _balance_checks(
    masses: np.ndarray, r: chain.ChainCollision, settled: bool = True
) -> tuple[Check, ...]:
    v0, v1 = r.velocities_before, r.velocities_after
    masses = masses.reshape(masses.shape[:1] + (1,) * (v0.ndim - masses.ndim) + masses.shape[1:])
    finite = np.isfinite(masses)
    m = np.where(finite, masses, 0.0)
    p0, p1 = np.sum(m * v0, axis=0), np.sum(m * v1, axis=0)
    scale = np.sum(np.abs(m * v0), axis=0) + 1e-300
    checks = []
    walls_still = bool(np.all(np.where(finite, 0.0, np.abs(v0)) == 0))
    if np.all(finite):
        checks.append(
            Check(
                "linear momentum conserved",
                bool(np.all(np.abs(p1 - p0) <= 1e-9 * scale)),
                v(p1, "impulse"),
                v(p0, "impulse"),
                "1e-9 relative",
            )
        )
    if walls_still:
        ke0 = np.sum(0.5 * m * v0**2, axis=0)
        lost = ke0 - np.sum(0.5 * m * v1**2, axis=0)
        checks.append(
            Check(
                "kinetic energy lost = energy absorbed by the vehicles",
                bool(np.all(np.abs(lost - r.energy_loss) <= 1e-7 * (ke0 + 1e-300))),
                v(lost, "energy"),
                v(r.energy_loss, "energy"),
                "1e-7 of the kinetic energy",
            )
        )
    closing = np.max(v1[:-1] - v1[1:], axis=0)
    checks.append(
        Check(
            "no vehicle is still closing on the one ahead",
            bool(np.all(closing <= 1e-6)) if settled and walls_still else None,
            v(closing, "speed"),
            v(0.0, "speed"),
            "1e-6 m/s",
            "informative only when the repeated contacts after a given order are ignored",
        )
    )
    return tuple(checks)


# ---------------------------------------------------------------------------
# chain_spring


class ChainSpringSpec(_Line):
    """N vehicles in a line with crush springs, integrated in time (§8, simultaneous)."""

    type: Literal["chain_spring"]
    gaps: (
        list[
            Quantity(
                "length",
                ge=0.0,
                description="Gap between each adjacent pair before the start, rear pair first, m (default: all in contact).",
            )
        ]
        | None
    ) = None
    crush: CrushSpring = Field(
        description="Crush-zone law of every face not given in front: or rear: (see CrushSpring)."
    )
    front: dict[str, CrushSpring] = Field(
        default_factory=dict,
        description="Crush-zone laws of single vehicles' front faces, by vehicle name (overriding crush).",
    )
    rear: dict[str, CrushSpring] = Field(
        default_factory=dict,
        description="Crush-zone laws of single vehicles' rear faces, by vehicle name (overriding crush).",
    )
    wall_crush: CrushSpring | None = Field(
        None, description="Crush-zone law of the barrier's face (with wall: true; default: rigid)."
    )
    max_step: (
        Quantity(
            "time",
            gt=0.0,
            description="Largest time step of the integration, s (default: chosen by the solver).",
        )
        | None
    ) = None

    @model_validator(mode="after")
    def _faces(self):
        if self.gaps is not None and len(self.gaps) != len(self.labels()) - 1:
            raise ValueError(
                f"gaps: give one per adjacent pair ({len(self.labels()) - 1}), rear pair first"
            )
        for which, faces in (("front", self.front), ("rear", self.rear)):
            unknown = sorted(set(faces) - set(self.vehicles))
            if unknown:
                raise ValueError(f"{which}: {', '.join(unknown)} is not in vehicles")
        if self.wall_crush is not None and not self.wall:
            raise ValueError("wall_crush needs wall: true")
        return self


def _refuse_samples(name: str, values: list[Any]) -> None:
    """Refuse drawn samples (all of them, with the reason): the spring model integrates
    one scenario in time."""
    sizes = [np.size(x) for x in values if np.ndim(x) > 0]
    if sizes:
        n = max(sizes)
        raise InputError(
            name,
            f"{n} samples",
            reason="chain_spring integrates one scenario in time; Monte Carlo is not supported "
            "(use chain_sequential or spring_two_vehicles for distributions)",
            mask=np.ones(n, dtype=bool),
        )


@register_analysis(
    "chain_spring",
    ChainSpringSpec,
    "Chain collision with crush springs, in the time domain (§8, simultaneous impacts)",
)
class ChainSpringAdapter(Adapter):
    def inputs(self, spec: ChainSpringSpec, case: Case) -> CoreInputs:
        x = spec.read_line(case)
        x.read("name", spec.name)  # for the refusal of samples
        p = f"analyses.{spec.name}"
        labels = spec.labels()
        for j in range(len(labels) - 1):
            if spec.gaps is not None:
                x.read(f"gap{j}", spec.gaps[j], f"{p}.gaps[{j}]")
            else:
                x.read(f"gap{j}", 0.0)
            a, b = labels[j], labels[j + 1]
            front = f"{p}.front.{a}" if a in spec.front else f"{p}.crush"
            spec.front.get(a, spec.crush).read(x, f"front{j}", front)
            x.read(f"front{j}.where", f"{spec.name}.front.{a}")
            if spec.wall and j == len(labels) - 2:
                if spec.wall_crush is not None:
                    spec.wall_crush.read(x, f"rear{j}", f"{p}.wall_crush")
                    x.read(f"rear{j}.where", "")
            else:
                rear = f"{p}.rear.{b}" if b in spec.rear else f"{p}.crush"
                spec.rear.get(b, spec.crush).read(x, f"rear{j}", rear)
                x.read(f"rear{j}.where", f"{spec.name}.rear.{b}")
        if spec.max_step is not None:
            x.read("max_step", spec.max_step, f"{p}.max_step")
        return x

    def compute(self, x: CoreInputs) -> dict[str, Any]:
        """The time integration (one scenario: drawn samples are refused, with a reason),
        as ``chain`` and each body's totals by name."""
        masses, speeds = _masses(x), _speeds(x)
        pairs = len(x.labels) - 1
        gaps = [x[f"gap{j}"] for j in range(pairs)]
        _refuse_samples(x.name, [*masses, *speeds, *gaps, x.get("max_step", 0.0)])
        laws = []
        for j in range(pairs):
            front = crush_law(x, f"front{j}", masses[j], x[f"front{j}.where"])
            if f"rear{j}.where" not in x:
                rear = springs.RIGID  # a rigid barrier
            else:
                rear = crush_law(x, f"rear{j}", masses[j + 1], x[f"rear{j}.where"])
            laws.append((front, rear))
        _refuse_samples(
            x.name,
            [
                getattr(law, name)
                for pair in laws
                for law in pair
                if law.is_linear
                for name in ("loading_stiffness", "unloading_stiffness", "restitution")
                if hasattr(law, name)
            ]
            + [  # the points of a tabulated law, as drawn
                value
                for key, value in x.items()
                if key.startswith(("front", "rear")) and "[" in key
            ],
        )
        options = {} if "max_step" not in x else {"max_step": x.max_step}
        r = chain.simultaneous_impacts(masses, speeds, laws, gaps, **options)
        return _result(x.labels, r)

    def checks(
        self, spec: ChainSpringSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> tuple[Check, ...]:
        r = result["chain"]
        sim = r.simulation
        checks = list(_balance_checks(np.asarray(_masses(x), dtype=float), r))
        checks.append(
            Check(
                "contact forces never pull (compression only)",
                bool(np.all(sim.contact_force >= 0.0)),
                v(np.min(sim.contact_force) if sim.contact_force.size else 0.0, "force"),
                v(0.0, "force"),
                ">= 0",
            )
        )
        return tuple(checks)

    def present(
        self, spec: ChainSpringSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> AnalysisOutput:
        labels = list(x.labels)
        r = result["chain"]
        sim = r.simulation
        extra = (
            ("maximum crush, front", *(v(c, "crush") for c in sim.max_front_crush)),
            ("permanent crush, front", *(v(c, "crush") for c in sim.permanent_front_crush)),
            ("maximum crush, rear", *(v(c, "crush") for c in sim.max_rear_crush)),
            ("permanent crush, rear", *(v(c, "crush") for c in sim.permanent_rear_crush)),
        )
        episodes = Table(
            "Contact episodes (spring model)",
            (
                "contact",
                "start",
                "max. crush at",
                "separation",
                "closing speed",
                "k",
                "peak force",
                "energy rear",
                "energy front",
            ),
            tuple(
                (
                    f"{labels[e.contact]} → {labels[e.contact + 1]}",
                    v(e.start_time, "time"),
                    v(e.time_of_max_crush, "time"),
                    v(e.separation_time, "time"),
                    v(e.closing_speed, "speed"),
                    v(e.restitution),
                    v(e.peak_force, "force"),
                    v(e.energy_absorbed_rear, "energy"),
                    v(e.energy_absorbed_front, "energy"),
                )
                for e in sim.episodes
            ),
        )
        figures = (
            FigureSpec(
                "velocities",
                "Velocity of every vehicle against time",
                lambda units: _plots().velocity_diagram(r, labels, units),
            ),
            FigureSpec(
                "forces",
                "Contact forces and crush against time",
                lambda units: _plots().contact_history(r, labels, units),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Chain collision (spring model): {' → '.join(reversed(labels))}",
            result=result,
            tables=(_vehicle_table(labels, r, extra), episodes),
            warnings=no_impact_warnings(
                float(len(sim.episodes)), "no vehicle approaches the one ahead"
            ),
            checks=self.checks(spec, case, x, result),
            method=METHOD_SPRING,
            assumptions=ASSUMPTIONS_SPRING,
            references=REFERENCES,
            figures=figures,
        )


# ---------------------------------------------------------------------------
# chain_sequential


class ChainSequentialSpec(_Line):
    """N vehicles in a line, instantaneous impacts one pair at a time (§8, successive)."""

    type: Literal["chain_sequential"]
    restitution: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        plausible="restitution",
        description="Coefficient of restitution k of every impact, 0 (plastic) to 1 (elastic).",
    )
    pair_restitution: (
        list[Quantity("dimensionless", ge=0.0, le=1.0, plausible="restitution")] | None
    ) = Field(
        None,
        description="Restitution of each adjacent pair, rear pair first (instead of one "
        "restitution for all).",
    )
    order: list[tuple[str, str]] | None = Field(
        None,
        description="The impacts in order, each [striking, struck] (neighbours, the striking one directly behind); default: the order the gaps produce.",
    )
    gaps: (
        list[
            Quantity(
                "length",
                ge=0.0,
                description="Gap between each adjacent pair before the start, rear pair first, m; the impacts follow in the order the gaps close.",
            )
        ]
        | None
    ) = None
    settle: bool = Field(
        False,
        description="After the given order, continue with the impacts the velocities still produce until no pair closes.",
    )
    front_stiffness: dict[
        str,
        Quantity(
            "stiffness",
            gt=0.0,
            description="Front crush stiffness of vehicles by name, N/m: splits each impact's energy loss between the two faces (equal when none is given).",
        ),
    ] = Field(default_factory=dict)
    rear_stiffness: dict[
        str,
        Quantity(
            "stiffness",
            gt=0.0,
            description="Rear crush stiffness of vehicles by name, N/m (see front_stiffness).",
        ),
    ] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _order(self):
        labels = self.labels()
        pairs = len(labels) - 1
        if self.pair_restitution is not None and len(self.pair_restitution) != pairs:
            raise ValueError(f"pair_restitution: give one per adjacent pair ({pairs})")
        if self.order is not None and self.gaps is not None:
            raise ValueError("give an impact order or the gaps, not both")
        if self.gaps is not None and len(self.gaps) != pairs:
            raise ValueError(f"gaps: give one per adjacent pair ({pairs}), rear pair first")
        if self.settle and self.order is None:
            raise ValueError("settle continues after a given order: give order")
        for striking, struck in self.order or ():
            if striking not in labels or struck not in labels:
                raise ValueError(f"order: {striking} → {struck}: both must be in vehicles")
            if labels.index(struck) != labels.index(striking) + 1:
                raise ValueError(
                    f"order: {striking} → {struck} are not neighbours (the striking vehicle "
                    "must be directly behind the struck one)"
                )
        faces = (
            ("front_stiffness", self.front_stiffness),
            ("rear_stiffness", self.rear_stiffness),
        )
        for which, given in faces:
            unknown = sorted(set(given) - set(self.vehicles))
            if unknown:
                raise ValueError(f"{which}: {', '.join(unknown)} is not in vehicles")
        if self.front_stiffness or self.rear_stiffness:
            # The split needs both faces of every pair that can touch (a barrier is rigid).
            need_front, need_rear = self.vehicles[: len(labels) - 1], self.vehicles[1:]
            missing = [f"front_stiffness.{n}" for n in need_front if n not in self.front_stiffness]
            missing += [f"rear_stiffness.{n}" for n in need_rear if n not in self.rear_stiffness]
            if missing:
                raise ValueError(
                    f"{', '.join(missing)} missing: give the stiffness of every face in "
                    "contact, or none (equal split)"
                )
        return self


@register_analysis(
    "chain_sequential",
    ChainSequentialSpec,
    "Chain collision as successive instantaneous impacts, in an order or by the gaps (§8)",
)
class ChainSequentialAdapter(Adapter):
    def inputs(self, spec: ChainSequentialSpec, case: Case) -> CoreInputs:
        x = spec.read_line(case)
        p = f"analyses.{spec.name}"
        labels = spec.labels()
        pairs = len(labels) - 1
        # read even with pair_restitution: the paper's estimate row shows it
        x.read("restitution", spec.restitution, f"{p}.restitution")
        if spec.pair_restitution is not None:
            for j, k in enumerate(spec.pair_restitution):
                x.read(f"k{j}", k, f"{p}.pair_restitution[{j}]")
        if spec.gaps is not None:
            for j in range(pairs):
                x.read(f"gap{j}", spec.gaps[j], f"{p}.gaps[{j}]")
        if spec.order is not None:
            x.read("order", tuple(labels.index(a) for a, _ in spec.order))
        x.read("settle", spec.settle)
        x.read("split", bool(spec.front_stiffness or spec.rear_stiffness))
        for face, given in (("front", spec.front_stiffness), ("rear", spec.rear_stiffness)):
            for name, c in given.items():
                x.read(f"{face}.{name}", c, f"{p}.{face}_stiffness.{name}")
        x.read("wall", spec.wall)
        x.read("vehicles", tuple(spec.vehicles))
        return x

    def compute(self, x: CoreInputs) -> dict[str, Any]:
        """The successive impacts (samples on the last axis), as ``chain`` and each
        body's totals by name."""
        pairs = len(x.labels) - 1
        n = _samples(x)
        if "k0" in x:
            k = _stack([x[f"k{j}"] for j in range(pairs)], n)
        else:
            # Samples of one k go on the second axis: (pairs, N), never mistaken for per-pair.
            k = _stack([x.restitution] * pairs, n)

        def stiffness(face: str) -> np.ndarray | None:
            if not x.split:
                return None
            # Faces that never touch anything get 1 N/m (unused); a barrier is rigid.
            faces = [x.get(f"{face}.{name}", 1.0) for name in x.vehicles]
            return _stack(faces + [np.inf] * x.wall, n)

        r = chain.sequential_impacts(
            _stack(_masses(x), n),
            _stack(_speeds(x), n),
            k,
            order=None if "order" not in x else list(x.order),
            gaps=None if "gap0" not in x else _stack([x[f"gap{j}"] for j in range(pairs)], n),
            settle=x.settle,
            front_stiffness=stiffness("front"),
            rear_stiffness=stiffness("rear"),
        )
        return _result(x.labels, r)

    def checks(
        self, spec: ChainSequentialSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> tuple[Check, ...]:
        settled = spec.order is None or spec.settle
        return _balance_checks(_stack(_masses(x)), result["chain"], settled=settled)

    def present(
        self, spec: ChainSequentialSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> AnalysisOutput:
        labels = list(x.labels)
        r = result["chain"]
        tables = [_vehicle_table(labels, r)]
        if np.ndim(r.energy_loss) == 0:
            tables.append(_impact_table(labels, r, timed=spec.order is None or spec.settle))
        estimate = "—"
        if spec.order is not None and spec.pair_restitution is None:
            estimate = v(
                _paper_estimate(x.restitution, _stack(_masses(x)), _stack(_speeds(x)), x.order),
                "energy",
            )
        tables.append(
            Table(
                "Chain",
                ("quantity", "value"),
                (
                    ("impacts", v(r.impact_count)),
                    ("energy dissipated in all impacts", v(r.energy_loss, "energy")),
                    (
                        "(1 − k²) × energy if every impact were plastic (the paper's estimate)",
                        estimate,
                    ),
                ),
            )
        )
        figures = (
            FigureSpec(
                "velocities",
                "Velocity of every vehicle, impact by impact",
                lambda units: _plots().velocity_diagram(r, labels, units),
            ),
            FigureSpec(
                "energy-shares",
                "Energy absorbed by each vehicle",
                lambda units: _plots().energy_shares(r, labels, units),
            ),
        )
        how = "in the given order" if spec.order is not None else "in the order of the gaps"
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Chain collision, successive impacts {how}",
            result=result,
            tables=tuple(tables),
            checks=self.checks(spec, case, x, result),
            warnings=no_impact_warnings(r.impact_count, "no vehicle approaches the one ahead"),
            method=METHOD_SEQUENTIAL,
            assumptions=ASSUMPTIONS_SEQUENTIAL,
            references=REFERENCES,
            figures=figures,
        )


def _paper_estimate(restitution: Any, m: np.ndarray, vel: np.ndarray, order: tuple[int, ...]):
    plastic = chain.sequential_impacts(m, vel, 0.0, order=list(order))
    return (1.0 - np.asarray(restitution, dtype=float) ** 2) * plastic.energy_loss


def _plots():
    from crashrecon.plots import chain as plots

    return plots
