"""Case-file analyses of the spring-mass crash model (paper §6–7).

One type, ``spring_two_vehicles``: two vehicles (or one against a barrier)
with linear crush springs in series, in closed form — compression as a quarter
period of the loading spring, restitution on the unloading lines — checked
against the time-domain integrator. :class:`CrushSpring`, the case-file form
of a crush law, is shared with the chain analyses (``analyses/chain.py``).
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import v
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import collinear, springs
from crashrecon.errors import CaseFileError, InputError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §5–7 and Figs. 2–6 (spring diagram; barrier and two-car impacts as "
    "oscillations).",
    "Brach, Brach & Mason, Vehicle Accident Analysis and Reconstruction Methods, 3rd ed., SAE.",
    "Rose, Fenton & Beauchamp (2006), Restitution Modeling for Crush Analysis, "
    "SAE 2006-01-0908 (continuous unloading slope c/k²).",
)
ASSUMPTIONS = (
    "One line of motion through both centres of gravity; no tyre, brake or drive forces "
    "during the contact (paper §7).",
    "Each vehicle's crush zone is a massless spring with linear loading stiffness c; in series "
    "both carry the same force, so the pair is one spring c1·c2/(c1 + c2) on the reduced mass.",
    "Restitution k of a crush zone: its unloading line returns k² of the energy it stored; "
    "with an unloading_stiffness c′ the force drops at maximum compression to the line of "
    "slope c′ (the paper's idealised diagram), without one it unloads continuously with c/k².",
    "The laws are rate-independent; the permanent crush is where each unloading line reaches "
    "zero force.",
)
METHOD = """Compression (quarter period of the series spring c on the reduced mass μ):
$$ ω² = c/μ,  a = (v_1 − v_2)/ω,  t_1 = π/(2ω),  P_max = c a,  x_i,max = P_max/c_i
Each vehicle returns k_i² of its stored energy P_max²/(2 c_i) on its unloading line:
$$ δ_i = √(2 k_i² E_i / c′_i),  Δ_i = x_i,max − δ_i,  F_i = c′_i δ_i
Restitution (series unloading c′, two stages where the F_i differ):
$$ Ω² = c′/μ,  t_2 = π/(2Ω) for equal laws
$$ k² = (k_1²/c_1 + k_2²/c_2)/(1/c_1 + 1/c_2),  v_2' − v_1' = k (v_1 − v_2)"""


class CrushSpring(StrictModel):
    """A crush zone's force–deflection law (see :mod:`crashrecon.core.springs`).

    Exactly one of ``stiffness``, ``stiffness_per_mass`` (the paper's ``c/m``,
    e.g. ``"700 1/s^2"``) or a measured ``deflection``/``force`` table. With a
    linear stiffness, ``restitution`` is required; adding ``unloading_stiffness``
    gives the paper's idealised diagram (the force drops at maximum
    compression to the line of that slope), without it the unloading is
    continuous with slope ``c/k²``. A table needs ``restitution``,
    ``unloading_stiffness`` or both.
    """

    stiffness: (
        Quantity(
            "stiffness",
            gt=0.0,
            description="Linear loading stiffness c of the crush zone (force per crush depth), e.g. '140000 kp/m'.",
        )
        | None
    ) = None
    stiffness_per_mass: (
        Quantity(
            "frequency_squared",
            gt=0.0,
            description="Stiffness per unit mass c/m (the paper's form), e.g. '700 1/s^2'; multiplied by the vehicle's mass.",
        )
        | None
    ) = None
    deflection: (
        list[
            Quantity(
                "crush",
                ge=0.0,
                description="Measured crush depths of a force-deflection table (increasing), m; with force.",
            )
        ]
        | None
    ) = None
    force: (
        list[
            Quantity(
                "force",
                ge=0.0,
                description="Crush forces at those deflections (>= 0), N; with deflection.",
            )
        ]
        | None
    ) = None
    restitution: (
        Quantity(
            "dimensionless",
            ge=0.0,
            le=1.0,
            plausible="restitution",
            description="Coefficient of restitution k of this crush zone: the share k² of its stored energy it returns.",
        )
        | None
    ) = None
    unloading_stiffness: (
        Quantity(
            "stiffness",
            gt=0.0,
            description="Slope c' of the unloading line after maximum compression (the paper's idealised diagram), N/m.",
        )
        | None
    ) = None

    @model_validator(mode="after")
    def _one_law(self):
        table = self.deflection is not None or self.force is not None
        given = [self.stiffness is not None, self.stiffness_per_mass is not None, table]
        if sum(given) != 1:
            raise ValueError(
                "give exactly one of stiffness, stiffness_per_mass or a deflection/force table"
            )
        if table:
            if self.deflection is None or self.force is None:
                raise ValueError("a table needs both deflection and force")
            if len(self.deflection) != len(self.force) or len(self.force) < 2:
                raise ValueError("deflection and force need the same number (>= 2) of points")
            if self.restitution is None and self.unloading_stiffness is None:
                raise ValueError("a table needs restitution, unloading_stiffness or both")
        elif self.restitution is None:
            raise ValueError(
                "restitution is required (add unloading_stiffness for the paper's drop of the "
                "force at maximum compression)"
            )
        return self

    @property
    def is_linear(self) -> bool:
        return self.deflection is None

    def read(self, x: CoreInputs, key: str, path: str) -> None:
        """Step (a): the law's values into ``x`` as ``<key>.<field>``, read at ``path``."""
        for name in ("stiffness", "stiffness_per_mass", "restitution", "unloading_stiffness"):
            value = getattr(self, name)
            if value is not None:
                x.read(f"{key}.{name}", value, f"{path}.{name}")
        if self.deflection is not None:
            x.read(f"{key}.points", len(self.deflection))
            for i, (d, f) in enumerate(zip(self.deflection, self.force, strict=True)):
                x.read(f"{key}.deflection[{i}]", d, f"{path}.deflection[{i}]")
                x.read(f"{key}.force[{i}]", f, f"{path}.force[{i}]")

    def law(self, mass: Any, where: str = "") -> springs.CrushLaw:
        """The core law; ``mass`` (kg) turns ``stiffness_per_mass`` into a stiffness."""
        x = CoreInputs()
        self.read(x, "law", where)
        return crush_law(x, "law", mass, where)


def crush_law(x: CoreInputs, key: str, mass: Any, where: str = "") -> springs.CrushLaw:
    """Step (b): the core law from what :meth:`CrushSpring.read` read as ``key``;
    ``mass`` (kg) turns ``stiffness_per_mass`` into a stiffness."""
    restitution = x.get(f"{key}.restitution")
    unloading = x.get(f"{key}.unloading_stiffness")
    if f"{key}.points" in x:
        n = x[f"{key}.points"]
        return springs.TabulatedLaw(
            np.asarray([x[f"{key}.deflection[{i}]"] for i in range(n)], dtype=float),
            np.asarray([x[f"{key}.force[{i}]"] for i in range(n)], dtype=float),
            unloading_stiffness=unloading,
            restitution=restitution,
        )
    if f"{key}.stiffness" in x:
        c = x[f"{key}.stiffness"]
    else:
        if np.any(np.isinf(mass)):
            raise CaseFileError(
                "stiffness_per_mass needs a finite mass; give a stiffness for a barrier face",
                location=where or None,
            )
        c = np.asarray(x[f"{key}.stiffness_per_mass"]) * np.asarray(mass)
    if unloading is None:
        return springs.LinearLaw(c, restitution)
    return springs.IdealisedLaw(c, unloading, restitution)


class SpringTwoVehiclesSpec(AnalysisSpec):
    """Two vehicles, or one and a barrier, as masses with crush springs (§6–7)."""

    vehicle_fields = ("vehicle_1", "vehicle_2")
    type: Literal["spring_two_vehicles"]
    vehicle_1: str = Field(description="Name of the striking vehicle (in vehicles:).")
    vehicle_2: str | None = Field(
        None, description="Name of the struck vehicle; omit it with wall: true."
    )
    wall: bool = Field(
        False,
        description="true: vehicle 1 strikes a barrier (rigid, or with crush_2 as its face) instead of vehicle_2.",
    )
    v1: Quantity(
        "speed",
        description="Velocity of vehicle 1 before the impact, along the common line, positive in vehicle 1's direction of travel.",
    )
    v2: Quantity(
        "speed",
        description="Velocity of vehicle 2 before the impact, along the common line, positive in vehicle 1's direction of travel (negative: head-on).",
    ) = 0.0
    crush_1: CrushSpring = Field(description="Crush-zone law of vehicle 1 (see CrushSpring).")
    crush_2: CrushSpring | None = Field(
        None,
        description="Crush-zone law of vehicle 2 (default: the same as crush_1), or of the barrier face with wall: true (default: rigid).",
    )
    verify: bool = Field(
        True,
        description="Also integrate the equations of motion in time and check the closed form against them.",
    )

    @model_validator(mode="after")
    def _partner(self):
        if self.wall and self.vehicle_2 is not None:
            raise ValueError("give vehicle_2 or wall: true, not both")
        if not self.wall and self.vehicle_2 is None:
            raise ValueError("vehicle_2 is missing (or set wall: true for a barrier)")
        for name, spring in (("crush_1", self.crush_1), ("crush_2", self.crush_2)):
            if spring is not None and not spring.is_linear:
                raise ValueError(
                    f"{name}: the closed form needs linear springs; use chain_spring (the "
                    "time-domain model) for a deflection/force table"
                )
        return self

    def label_2(self) -> str:
        return "barrier" if self.wall else str(self.vehicle_2)


def _laws(x: CoreInputs) -> tuple[springs.CrushLaw, ...]:
    """Step (b): both crush laws (``stiffness_per_mass`` times the drawn masses)."""
    law1 = crush_law(x, "crush1", x.m1, x.where + "_1")
    law2 = springs.RIGID if "rigid2" in x else crush_law(x, "crush2", x.m2, x.where + "_2")
    return law1, law2


def _tables(spec: SpringTwoVehiclesSpec, r: springs.SpringImpact) -> tuple[Table, ...]:
    a, b = spec.vehicle_1, spec.label_2()
    pair = Table(
        "Spring model: both phases",
        ("quantity", "value"),
        (
            ("closing speed", v(r.closing_speed, "speed")),
            ("common velocity at maximum compression", v(r.common_velocity, "speed")),
            ("reduced mass", v(r.reduced_mass, "mass")),
            ("series stiffness c", v(r.series_stiffness, "stiffness")),
            ("ω (compression)", v(r.angular_frequency, "angular_frequency")),
            ("compression duration t1 = π/(2ω)", v(r.compression_duration, "time")),
            ("maximum crush, total (a)", v(r.max_crush, "crush")),
            ("peak force P_max", v(r.peak_force, "force")),
            (
                "Ω (restitution, both unloading)",
                v(r.restitution_angular_frequency, "angular_frequency"),
            ),
            ("restitution duration t2", v(r.restitution_duration, "time")),
            ("of which only one vehicle unloads", v(r.first_unloading_duration, "time")),
            ("contact duration", v(r.contact_duration, "time")),
            ("permanent crush, total", v(r.permanent_crush, "crush")),
            ("separation speed", v(r.separation_speed, "speed")),
            ("effective restitution k", v(r.restitution)),
            ("energy dissipated", v(r.energy_loss, "energy")),
        ),
    )
    per = Table(
        "Each vehicle",
        ("quantity", a, b),
        (
            ("maximum crush", v(r.max_crush1, "crush"), v(r.max_crush2, "crush")),
            ("rebound δ", v(r.rebound1, "crush"), v(r.rebound2, "crush")),
            ("permanent crush Δ", v(r.permanent_crush1, "crush"), v(r.permanent_crush2, "crush")),
            (
                "force after the drop",
                v(r.unloading_force1, "force"),
                v(r.unloading_force2, "force"),
            ),
            (
                "unloading stiffness c′",
                v(r.unloading_stiffness1, "stiffness"),
                v(r.unloading_stiffness2, "stiffness"),
            ),
            (
                "peak acceleration P_max/m",
                v(r.peak_acceleration1, "acceleration"),
                v(r.peak_acceleration2, "acceleration"),
            ),
            (
                "energy at maximum compression",
                v(r.deformation_energy1, "energy"),
                v(r.deformation_energy2, "energy"),
            ),
            ("energy returned", v(r.energy_returned1, "energy"), v(r.energy_returned2, "energy")),
            ("energy absorbed", v(r.energy_absorbed1, "energy"), v(r.energy_absorbed2, "energy")),
            ("velocity after", v(r.v1_after, "speed"), v(r.v2_after, "speed")),
            ("ΔV", v(r.delta_v1, "speed"), v(r.delta_v2, "speed")),
        ),
    )
    return pair, per


def _checks(spec, r, x, law1, law2) -> tuple[Check, ...]:
    m1, m2 = x.m1, x.m2
    v1, v2 = np.asarray(x.v1, dtype=float), np.asarray(x.v2, dtype=float)
    out = []
    finite = not np.any(np.isinf(m2))
    if finite:
        before = m1 * v1 + m2 * v2
        after = m1 * r.v1_after + m2 * r.v2_after
        scale = np.abs(m1 * v1) + np.abs(m2 * v2) + 1e-300
        out.append(
            Check(
                "linear momentum conserved",
                bool(np.all(np.abs(after - before) <= 1e-9 * scale)),
                v(after, "impulse"),
                v(before, "impulse"),
                "1e-9 relative",
            )
        )
        ke_lost = 0.5 * m1 * (v1**2 - r.v1_after**2) + 0.5 * m2 * (v2**2 - r.v2_after**2)
    else:
        ke_lost = 0.5 * m1 * (v1**2 - r.v1_after**2)
    absorbed = r.energy_absorbed1 + r.energy_absorbed2
    ke_scale = 0.5 * m1 * v1**2 + (0.5 * m2 * v2**2 if finite else 0.0) + 1e-300
    out.append(
        Check(
            "kinetic energy lost = energy absorbed by the crush zones",
            bool(np.all(np.abs(ke_lost - absorbed) <= 1e-9 * ke_scale)),
            v(ke_lost, "energy"),
            v(absorbed, "energy"),
            "1e-9 of the kinetic energy",
            "the unloading lines return the rest",
        )
    )
    c = collinear.impact(m1, v1, m2, v2, r.restitution)
    out.append(
        Check(
            "final velocities equal the impact laws (§2–4) with the effective k",
            bool(np.allclose(c.v1_after, r.v1_after, rtol=1e-9, atol=1e-9)),
            v(r.v1_after, "speed"),
            v(c.v1_after, "speed"),
            "1e-9 relative + 1e-9 m/s",
        )
    )
    scalar = all(np.ndim(x) == 0 for x in (m1, m2, v1, v2, r.max_crush))
    if spec.verify and scalar:
        sim = springs.simulate_line([m1, m2], [float(v1), float(v2)], [(law1, law2)])
        ep = sim.episodes[0]
        pairs = (
            (sim.velocities_after[0], r.v1_after, "speed", 1e-7),
            (sim.max_front_crush[0] + sim.max_rear_crush[1], r.max_crush, "crush", 1e-7),
            (
                sim.permanent_front_crush[0] + sim.permanent_rear_crush[1],
                r.permanent_crush,
                "crush",
                1e-6,
            ),
            (ep.separation_time, r.contact_duration, "time", 1e-6),
        )
        ok = all(
            abs(float(a) - float(b)) <= tol * max(abs(float(b)), 1e-12) + 1e-12
            for a, b, _, tol in pairs
        )
        out.append(
            Check(
                "time-domain integration (DOP853 with events) agrees with the closed form",
                ok,
                v(ep.separation_time, "time"),
                v(r.contact_duration, "time"),
                "1e-7 (velocity, max crush), 1e-6 (permanent crush, duration) relative",
                "contact duration shown; velocity, maximum and permanent crush compared too",
            )
        )
    elif spec.verify:
        out.append(
            Check(
                "time-domain integration agrees with the closed form",
                None,
                note="not run on Monte-Carlo samples (the integrator runs one scenario)",
            )
        )
    return tuple(out)


@register_analysis(
    "spring_two_vehicles",
    SpringTwoVehiclesSpec,
    "Two vehicles, or one and a barrier, as masses with crush springs (§6–7)",
)
class SpringTwoVehiclesAdapter(Adapter):
    def inputs(self, spec: SpringTwoVehiclesSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("m1", case.vehicle(spec.vehicle_1).mass, f"vehicles.{spec.vehicle_1}.mass")
        if spec.wall:
            x.read("m2", math.inf)
        else:
            x.read("m2", case.vehicle(spec.vehicle_2).mass, f"vehicles.{spec.vehicle_2}.mass")
        x.read("v1", spec.v1, f"{p}.v1")
        x.read("v2", spec.v2, f"{p}.v2")
        x.read("where", f"{spec.name}.crush")  # where a law's error points (no value)
        spec.crush_1.read(x, "crush1", f"{p}.crush_1")
        if spec.crush_2 is not None:
            spec.crush_2.read(x, "crush2", f"{p}.crush_2")
        elif spec.wall:
            x.read("rigid2", True)  # a rigid barrier: no crush law of its own
        else:  # the same law (the same draws) as vehicle 1's
            spec.crush_1.read(x, "crush2", f"{p}.crush_1")
        return x

    def compute(self, x: CoreInputs) -> springs.SpringImpact:
        law1, law2 = _laws(x)
        same = np.asarray(x.v1) == np.asarray(x.v2)
        if np.any(same):
            # no closing speed, no impact: the springs never load (issue 17: was an IndexError)
            raise InputError(
                "closing_speed",
                "0 m/s",
                reason="the vehicles do not approach (v1 = v2): there is no impact",
                mask=same if same.ndim else None,
            )
        return springs.two_vehicles(x.m1, x.v1, x.m2, x.v2, law1, law2)

    def present(
        self, spec: SpringTwoVehiclesSpec, case: Case, x: CoreInputs, r: springs.SpringImpact
    ) -> AnalysisOutput:
        law1, law2 = _laws(x)
        a, b = spec.vehicle_1, spec.label_2()
        warnings = []
        if np.any(np.asarray(r.permanent_crush) <= 0) and np.any(np.asarray(r.restitution) < 1):
            warnings.append("the unloading lines leave no permanent crush: check c′ against k²c")
        figures = (
            FigureSpec(
                "spring-diagram",
                "Spring diagram: force against crush, loading and unloading (Figs. 2, 5)",
                lambda units: _plots().spring_diagram(r, a, b, units),
            ),
            FigureSpec(
                "time-history",
                "Time history of the impact (Fig. 6)",
                lambda units: _plots().time_history(r, a, b, units),
            ),
        )
        title = (
            f"Spring model: {a} against a barrier"
            if spec.wall
            else f"Spring model: {a} striking {b}"
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or title,
            result=r,
            tables=_tables(spec, r),
            checks=_checks(spec, r, x, law1, law2),
            warnings=tuple(warnings),
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES,
            figures=figures,
        )


def _plots():
    from crashrecon.plots import springs as plots

    return plots
