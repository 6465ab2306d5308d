"""Case-file analysis: pre-impact speeds from linear momentum, backwards (§9–10, §12)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import flag_cell, pair_vector, read_yaw_inertia, v, yaw_inertia
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import momentum
from crashrecon.core._result import Result
from crashrecon.errors import InputError, NoSolutionError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §9–10, §12: vector diagram of momenta, energy balance backwards from the "
    "rest positions.",
    "Brach, R. M., Brach, R. M., Mason, Vehicle Accident Analysis and Reconstruction "
    "Methods, 3rd ed., SAE — momentum analysis and first-order uncertainty.",
)
ASSUMPTIONS = (
    "The impact is impulsive: no external (tyre) impulse during it, so the total momentum "
    "of the two vehicles is the same just before and just after it.",
    "The directions of approach (of the c.g. velocities) are known; the post-impact "
    "velocities come from the run-out (departure direction, speed from the energy balance).",
    "Input standard deviations are independent and small enough for first-order "
    "(linear) propagation.",
)
METHOD = """Momentum before = momentum after, with known approach directions ê_i and unknown speeds s_i:
$$ m_1 s_1 ê_1 + m_2 s_2 ê_2 = m_1 v_1' + m_2 v_2' = Q
$$ s_1 = (Q × ê_2)/(m_1 sin γ),  s_2 = (ê_1 × Q)/(m_2 sin γ),  γ = α_2 − α_1
The determinant m_1 m_2 sin γ vanishes for collinear approach (γ → 0°, 180°): ill-conditioned.
With the yaw-rate changes, each vehicle's yaw gives the line of action of the impulse:
$$ h_i = J_i Δω_i / |P|  (its signed distance from c.g. i); both lines coincide if angular momentum is conserved"""


class PostImpact(StrictModel):
    """Motion of one vehicle just after the impact (from its run-out)."""

    speed: (
        Quantity(
            "speed",
            ge=0.0,
            description="Speed of the centre of gravity just after the impact (e.g. from its run-out).",
        )
        | None
    ) = None
    departure_angle: (
        Quantity(
            "angle",
            description="Direction of the c.g. velocity just after the impact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg).",
        )
        | None
    ) = None
    velocity: tuple[Quantity("speed"), Quantity("speed")] | None = Field(
        None,
        description="Velocity of the c.g. just after the impact as [vx, vy] in the global frame (x, y of the scene), instead of speed and departure_angle.",
    )
    yaw_rate: (
        Quantity(
            "angular_velocity",
            description="Yaw rate just after the impact, positive counter-clockwise (seen from above); with at_impact_*, it gives the line of action of the impulse.",
        )
        | None
    ) = None

    @model_validator(mode="after")
    def _one_form(self):
        polar = self.speed is not None or self.departure_angle is not None
        if polar and self.velocity is not None:
            raise ValueError("give speed and departure_angle, or velocity, not both")
        if self.velocity is None and (self.speed is None or self.departure_angle is None):
            raise ValueError("give speed and departure_angle (or velocity: [vx, vy])")
        return self

    def vector(self) -> np.ndarray:
        if self.velocity is not None:
            x, y = self.velocity
        else:
            x = self.speed * np.cos(self.departure_angle)
            y = self.speed * np.sin(self.departure_angle)
        return np.stack(np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float)), -1)


class AtImpact(StrictModel):
    """Where a vehicle was at the impact (only for the impulse line)."""

    position: tuple[Quantity("length"), Quantity("length")] = Field(
        description="Position [x, y] of the c.g. at the impact in the global frame, m."
    )
    heading: (
        Quantity(
            "angle",
            description="Heading of the vehicle's x axis (forward) at the impact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg); default its approach angle.",
        )
        | None
    ) = None
    yaw_rate_before: Quantity(
        "angular_velocity",
        description="Yaw rate just before the impact, positive counter-clockwise.",
    ) = 0.0


class Uncertainty(StrictModel):
    """Standard deviations of the inputs (independent)."""

    mass_1: Quantity(
        "mass",
        ge=0.0,
        plausible=None,
        description="Standard deviation of vehicle 1's mass (linear propagation), kg.",
    ) = 0.0
    mass_2: Quantity(
        "mass", ge=0.0, plausible=None, description="Standard deviation of vehicle 2's mass, kg."
    ) = 0.0
    approach_angle_1: Quantity(
        "angle", ge=0.0, description="Standard deviation of approach_angle_1 (unsigned)."
    ) = 0.0
    approach_angle_2: Quantity(
        "angle", ge=0.0, description="Standard deviation of approach_angle_2 (unsigned)."
    ) = 0.0
    speed_after_1: Quantity(
        "speed", ge=0.0, description="Standard deviation of vehicle 1's post-impact speed."
    ) = 0.0
    speed_after_2: Quantity(
        "speed", ge=0.0, description="Standard deviation of vehicle 2's post-impact speed."
    ) = 0.0
    departure_angle_1: Quantity(
        "angle",
        ge=0.0,
        description="Standard deviation of vehicle 1's departure angle (unsigned).",
    ) = 0.0
    departure_angle_2: Quantity(
        "angle",
        ge=0.0,
        description="Standard deviation of vehicle 2's departure angle (unsigned).",
    ) = 0.0

    def core(self) -> momentum.InputUncertainty:
        return momentum.InputUncertainty(
            mass1=self.mass_1,
            mass2=self.mass_2,
            approach_angle1=self.approach_angle_1,
            approach_angle2=self.approach_angle_2,
            speed1_after=self.speed_after_1,
            speed2_after=self.speed_after_2,
            departure_angle1=self.departure_angle_1,
            departure_angle2=self.departure_angle_2,
        )


class PlanarMomentumSpec(AnalysisSpec):
    """Pre-impact speeds from the approach directions and the post-impact velocities."""

    vehicle_fields = ("vehicle_1", "vehicle_2")
    type: Literal["planar_momentum"]
    vehicle_1: str = Field(description="Name of the first vehicle (in vehicles:).")
    vehicle_2: str = Field(description="Name of the second vehicle (in vehicles:).")
    approach_angle_1: Quantity(
        "angle",
        description="Direction of vehicle 1's c.g. velocity just before the impact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg).",
    )
    approach_angle_2: Quantity(
        "angle",
        description="Direction of vehicle 2's c.g. velocity just before the impact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg).",
    )
    after_1: PostImpact = Field(description="Vehicle 1 just after the impact (see PostImpact).")
    after_2: PostImpact = Field(description="Vehicle 2 just after the impact (see PostImpact).")
    at_impact_1: AtImpact | None = Field(
        None,
        description="Vehicle 1's position (and heading, yaw rate) at the impact, for the line of action of the impulse (see AtImpact).",
    )
    at_impact_2: AtImpact | None = Field(
        None, description="Vehicle 2's position at the impact (see AtImpact)."
    )
    std: Uncertainty | None = Field(
        None,
        description="Standard deviations of the inputs for a linear (first-order) uncertainty estimate (see Uncertainty); Monte Carlo needs none.",
    )
    min_angle: Quantity(
        "angle",
        ge=0.0,
        le=np.pi / 2,
        description="Smallest angle between the two approach directions (or its supplement) not warned about as ill-conditioned, 0° to 90°.",
    ) = float(np.radians(10.0))
    line_tolerance: Quantity(
        "length",
        ge=0.0,
        description="Largest distance between the two impulse lines (from the yaw rates) that passes the angular-momentum check, m.",
    ) = 0.05

    @model_validator(mode="after")
    def _yaw(self):
        yaw = [self.after_1.yaw_rate is not None, self.after_2.yaw_rate is not None]
        where = [self.at_impact_1 is not None, self.at_impact_2 is not None]
        if any(yaw) and not all(yaw):
            raise ValueError("give the yaw rate after the impact of both vehicles, or of none")
        if all(yaw) and not all(where):
            raise ValueError(
                "the angular-momentum check needs at_impact_1 and at_impact_2 (positions)"
            )
        if any(where) and not all(yaw):
            raise ValueError("at_impact_* is only used with both yaw rates after the impact")
        return self


def _read_after(x: CoreInputs, which: int, after: PostImpact, prefix: str) -> None:
    """(a) the post-impact velocity of vehicle ``which``: polar or [vx, vy], as given."""
    if after.velocity is not None:
        x.read(f"vx{which}", after.velocity[0], f"{prefix}.velocity[0]")
        x.read(f"vy{which}", after.velocity[1], f"{prefix}.velocity[1]")
    else:
        x.read(f"speed{which}_after", after.speed, f"{prefix}.speed")
        x.read(f"departure_angle{which}", after.departure_angle, f"{prefix}.departure_angle")


def _after_vector(x: CoreInputs, which: int) -> np.ndarray:
    """The post-impact velocity ``(..., 2)`` of vehicle ``which`` from its inputs."""
    if f"vx{which}" in x:
        vx, vy = x[f"vx{which}"], x[f"vy{which}"]
    else:
        s, a = x[f"speed{which}_after"], x[f"departure_angle{which}"]
        vx, vy = s * np.cos(a), s * np.sin(a)
    return np.stack(np.broadcast_arrays(np.asarray(vx, float), np.asarray(vy, float)), -1)


_STD_FIELDS = (
    ("mass_1", "mass1"),
    ("mass_2", "mass2"),
    ("approach_angle_1", "approach_angle1"),
    ("approach_angle_2", "approach_angle2"),
    ("speed_after_1", "speed1_after"),
    ("speed_after_2", "speed2_after"),
    ("departure_angle_1", "departure_angle1"),
    ("departure_angle_2", "departure_angle2"),
)


@dataclass(frozen=True)
class PlanarMomentum(Result):
    """Pre-impact speeds from momentum and, with both yaw rates, the line of action of
    the impulse (SI): ``speeds`` a
    :class:`~crashrecon.core.momentum.MomentumReconstruction`, ``impulse_line`` an
    :class:`~crashrecon.core.momentum.ImpulseLine` or ``None``."""

    speeds: momentum.MomentumReconstruction
    impulse_line: momentum.ImpulseLine | None


def _rotational_energies(x: CoreInputs) -> dict[str, Any]:
    """``J ω²`` (twice the rotational energy) of each yaw rate, by its case-file key;
    the yaw inertias are derived here, in (b), so that a drawn mass moves them."""
    j1 = yaw_inertia(x, 1)
    j2 = yaw_inertia(x, 2)
    with np.errstate(over="ignore", invalid="ignore"):
        return {
            "at_impact_1.yaw_rate_before": j1 * np.square(x.yaw_rate_before1),
            "at_impact_2.yaw_rate_before": j2 * np.square(x.yaw_rate_before2),
            "after_1.yaw_rate": j1 * np.square(x.yaw_rate1),
            "after_2.yaw_rate": j2 * np.square(x.yaw_rate2),
        }


def _energies(x: CoreInputs, res: PlanarMomentum) -> tuple[Any, Any]:
    """Kinetic energy of both vehicles before and after (J), rotation included when
    the yaw rates are given."""
    r = res.speeds
    e_before, e_after = r.translational_energy_before, r.translational_energy_after
    if res.impulse_line is not None:
        rot = _rotational_energies(x)
        e_before = e_before + 0.5 * (
            rot["at_impact_1.yaw_rate_before"] + rot["at_impact_2.yaw_rate_before"]
        )
        e_after = e_after + 0.5 * (rot["after_1.yaw_rate"] + rot["after_2.yaw_rate"])
    return e_before, e_after


@register_analysis(
    "planar_momentum",
    PlanarMomentumSpec,
    "Pre-impact speeds from linear momentum, backwards; impulse line from the yaw rates",
)
class PlanarMomentumAdapter(Adapter):
    def inputs(self, spec: PlanarMomentumSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        veh1 = case.vehicle(spec.vehicle_1, location="vehicle_1")
        veh2 = case.vehicle(spec.vehicle_2, location="vehicle_2")
        x = CoreInputs()
        # the vehicle names, for the core's error reworded for a case file
        x.read("names", (spec.vehicle_1, spec.vehicle_2))
        x.read("m1", veh1.mass, f"vehicles.{spec.vehicle_1}.mass")
        x.read("m2", veh2.mass, f"vehicles.{spec.vehicle_2}.mass")
        x.read("approach_angle1", spec.approach_angle_1, f"{p}.approach_angle_1")
        x.read("approach_angle2", spec.approach_angle_2, f"{p}.approach_angle_2")
        _read_after(x, 1, spec.after_1, f"{p}.after_1")
        _read_after(x, 2, spec.after_2, f"{p}.after_2")
        x.read("min_angle", spec.min_angle, f"{p}.min_angle")
        if spec.std is not None:
            for key, _ in _STD_FIELDS:
                x.read(f"std.{key}", getattr(spec.std, key), f"{p}.std.{key}")
        if spec.at_impact_1 is not None and spec.at_impact_2 is not None:
            for i, (veh, vname, a, after) in enumerate(
                (
                    (veh1, spec.vehicle_1, spec.at_impact_1, spec.after_1),
                    (veh2, spec.vehicle_2, spec.at_impact_2, spec.after_2),
                ),
                start=1,
            ):
                read_yaw_inertia(x, i, veh, vname)
                q = f"{p}.at_impact_{i}"
                x.read(f"x{i}", a.position[0], f"{q}.position[0]")
                x.read(f"y{i}", a.position[1], f"{q}.position[1]")
                if a.heading is not None:
                    x.read(f"heading{i}", a.heading, f"{q}.heading")
                x.read(f"yaw_rate_before{i}", a.yaw_rate_before, f"{q}.yaw_rate_before")
                x.read(f"yaw_rate{i}", after.yaw_rate, f"{p}.after_{i}.yaw_rate")
            x.read("line_tolerance", spec.line_tolerance, f"{p}.line_tolerance")
        return x

    def compute(self, x: CoreInputs) -> PlanarMomentum:
        u1, u2 = _after_vector(x, 1), _after_vector(x, 2)
        _finite_energy(x.m1, x.m2, u1, u2, None)
        std = None
        if "std.mass_1" in x:
            std = momentum.InputUncertainty(**{core: x[f"std.{k}"] for k, core in _STD_FIELDS})
        try:
            with np.errstate(over="ignore"):  # overflow is refused just below, with the field
                r = momentum.pre_impact_speeds(
                    x.m1,
                    x.approach_angle1,
                    u1,
                    x.m2,
                    x.approach_angle2,
                    u2,
                    std=std,
                    min_angle=x.min_angle,
                    warn=False,
                )
        except NoSolutionError as exc:
            raise _for_case_files(exc, x.names) from exc
        _finite_energy(x.m1, x.m2, u1, u2, r.translational_energy_before)
        if "yaw_rate1" not in x:
            return PlanarMomentum(r, None)
        line = momentum.impulse_line(
            r.impulse,
            pair_vector((x.x1, x.y1)),
            yaw_inertia(x, 1),
            x.yaw_rate1 - x.yaw_rate_before1,
            x.get("heading1", x.approach_angle1),
            pair_vector((x.x2, x.y2)),
            yaw_inertia(x, 2),
            x.yaw_rate2 - x.yaw_rate_before2,
            x.get("heading2", x.approach_angle2),
            tolerance=x.line_tolerance,
        )
        yaw = {
            "at_impact_1.yaw_rate_before": x.yaw_rate_before1,
            "at_impact_2.yaw_rate_before": x.yaw_rate_before2,
            "after_1.yaw_rate": x.yaw_rate1,
            "after_2.yaw_rate": x.yaw_rate2,
        }
        for field, energy in _rotational_energies(x).items():
            bad = ~np.isfinite(np.asarray(energy, float))
            if np.any(bad):
                value = np.broadcast_to(np.asarray(yaw[field], float), bad.shape)[bad].flat[0]
                raise InputError(
                    field,
                    f"{value:g} rad/s",
                    reason="is too large: its rotational kinetic energy J·ω²/2 overflows",
                    mask=bad if bad.ndim else None,
                )
        return PlanarMomentum(r, line)

    def checks(
        self, spec: PlanarMomentumSpec, case: Case, x: CoreInputs, res: PlanarMomentum
    ) -> tuple[Check, ...]:
        r, line = res.speeds, res.impulse_line
        # masses may be (N,) Monte-Carlo draws against (N, 2) velocity vectors
        m1, m2 = np.asarray(x.m1, float)[..., None], np.asarray(x.m2, float)[..., None]
        q_before = m1 * r.velocity1 + m2 * r.velocity2
        resid = np.linalg.norm(q_before - r.total_momentum, axis=-1)
        scale = np.linalg.norm(r.total_momentum, axis=-1) + 1.0
        checks: list[Check] = [
            Check(
                "momentum before equals momentum after",
                bool(np.all(resid <= 1e-9 * scale)),
                v(resid, "impulse"),
                v(np.zeros_like(resid), "impulse"),
                "1e-9 of the momentum",
                residual=True,
            ),
        ]
        if line is not None:
            gap = np.abs(line.line_offset)  # a distance: its sign only says which side
            checks.append(
                Check(
                    "angular momentum: both yaw changes give one line of action",
                    np.asarray(line.consistent),  # per draw under Monte Carlo
                    v(gap, "length"),
                    v(np.zeros_like(gap), "length"),
                    f"{float(np.mean(spec.line_tolerance)):.3g} m",
                    "J₁Δω₁ + J₂Δω₂ + (x₂ − x₁) × P = 0",
                )
            )
        e_before, e_after = _energies(x, res)
        checks.append(
            Check(
                "energy not created (kinetic energy before >= after)",
                np.asarray(e_before >= e_after),  # per draw under Monte Carlo
                v(e_after, "energy"),
                v(e_before, "energy"),
                "after <= before",
                "a reconstruction that creates energy is inconsistent",
            )
        )
        return tuple(checks)

    def present(
        self, spec: PlanarMomentumSpec, case: Case, x: CoreInputs, res: PlanarMomentum
    ) -> AnalysisOutput:
        r, line = res.speeds, res.impulse_line
        u1, u2 = _after_vector(x, 1), _after_vector(x, 2)
        names = (spec.vehicle_1, spec.vehicle_2)
        speed_rows: list[tuple[Any, ...]] = [
            (
                "approach direction",
                v(spec.approach_angle_1, "angle"),
                v(spec.approach_angle_2, "angle"),
            ),
            ("speed before (solved)", v(r.speed1, "speed"), v(r.speed2, "speed")),
        ]
        if r.speed1_std is not None:
            speed_rows.append(
                (
                    "  standard deviation (first order)",
                    v(r.speed1_std, "speed"),
                    v(r.speed2_std, "speed"),
                )
            )
        speed_rows += [
            (
                "speed after",
                v(np.linalg.norm(u1, axis=-1), "speed"),
                v(np.linalg.norm(u2, axis=-1), "speed"),
            ),
            (
                "departure direction",
                v(np.arctan2(u1[..., 1], u1[..., 0]), "angle"),
                v(np.arctan2(u2[..., 1], u2[..., 0]), "angle"),
            ),
            ("ΔV", v(r.delta_v1_magnitude, "speed"), v(r.delta_v2_magnitude, "speed")),
        ]
        tables = [
            Table("Speeds from momentum", ("quantity", *names), tuple(speed_rows)),
            Table(
                "Conditioning",
                ("quantity", "value"),
                (
                    (
                        "angle between the approach directions",
                        v(r.approach_angle_between, "angle"),
                    ),
                    ("condition number of [ê₁ ê₂]", v(r.condition_number)),
                    ("ill-conditioned", flag_cell(r.ill_conditioned)),
                    *(
                        (("correlation of the two speeds", v(r.speed_correlation)),)
                        if r.speed_correlation is not None
                        else ()
                    ),
                    ("impulse on vehicle 2", v(np.linalg.norm(r.impulse, axis=-1), "impulse")),
                    ("total momentum", v(np.linalg.norm(r.total_momentum, axis=-1), "impulse")),
                ),
            ),
        ]
        e_before, e_after = _energies(x, res)
        checks = self.checks(spec, case, x, res)
        warnings: list[str] = [r.warning] if r.warning else []
        if line is not None:
            gap = np.abs(line.line_offset)  # a distance: its sign only says which side
            tables.append(
                Table(
                    "Line of action of the impulse (from the yaw rates)",
                    ("quantity", *names),
                    (
                        (
                            "moment arm (from Δω)",
                            v(line.moment_arm1, "length"),
                            v(line.moment_arm2, "length"),
                        ),
                        (
                            "crossing of the longitudinal axis (p, q)",
                            _axis_cell(line.axis_offset1),
                            _axis_cell(line.axis_offset2),
                        ),
                    ),
                    note=_axis_note(line.axis_offset1, line.axis_offset2, names),
                )
            )
            tables.append(
                Table(
                    "Angular momentum: do both yaw changes give one line?",
                    ("quantity", "value"),
                    (
                        ("distance between the two lines", v(gap, "length")),
                        (
                            "change of the total angular momentum",
                            v(line.angular_momentum_residual, "angular_impulse"),
                        ),
                        ("one line within the tolerance", flag_cell(line.consistent)),
                    ),
                )
            )
        rotation = "" if line is None else ", rotation included"
        tables.insert(
            1,
            Table(
                "Kinetic energy of both vehicles",
                ("quantity", "value"),
                (
                    (f"before the impact (total{rotation})", v(e_before, "energy")),
                    (f"after the impact (total{rotation})", v(e_after, "energy")),
                    ("dissipated in the impact", v(e_before - e_after, "energy")),
                ),
            ),
        )
        figures = (
            FigureSpec(
                "momentum-diagram",
                "Vector diagram of momenta, backwards",
                lambda units: _plot(names, x.m1, x.m2, spec, r, units),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Pre-impact speeds of {spec.vehicle_1} and {spec.vehicle_2}",
            result=res,
            tables=tuple(tables),
            checks=tuple(checks),
            warnings=tuple(warnings),
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES,
            figures=figures,
        )


def _for_case_files(exc: NoSolutionError, names: tuple[str, str]) -> NoSolutionError:
    """The core's error reworded for a case file (it cannot pass ``on_negative``)."""
    text = str(exc)
    if "comes out negative" in text:
        which = 1 if text.startswith("speed1") else 2
        name = names[which - 1]
        head = text.split(": the vehicle", 1)[0]
        text = (
            f"{head.replace(f'speed{which}', f'the speed of {name} (vehicle_{which})')}: it would "
            "have travelled against its stated approach direction, so the inputs are "
            f"inconsistent; check approach_angle_1 and approach_angle_2 (a 180° slip?), and "
            "after_1 and after_2 (the post-impact velocities and their directions)"
        )
    return NoSolutionError(text, field=exc.field, mask=exc.mask, check=exc.check)


def _finite_energy(m1: Any, m2: Any, u1: Any, u2: Any, before: Any) -> None:
    """Refuse inputs so large that a kinetic energy overflows to infinity.

    Called before the core with ``before=None`` (the post-impact energies), and
    after it with the energy before the impact from the solved speeds.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        if before is None:
            energies = {
                "after_1": 0.5 * m1 * np.sum(np.square(u1), axis=-1),
                "after_2": 0.5 * m2 * np.sum(np.square(u2), axis=-1),
            }
            when = "after"
        else:
            energies = {"after_1 and after_2": before}
            when = "before (from the solved speeds)"
    for field, energy in energies.items():
        bad = ~np.isfinite(np.asarray(energy, float))
        if np.any(bad):
            raise InputError(
                field,
                "(the post-impact velocity)",
                reason=f"is too large: the kinetic energy {when} the impact overflows; check "
                "the values and their units",
                mask=bad if bad.ndim else None,
            )


def _axis_cell(offset: Any) -> Any:
    """Where the impulse line crosses an axis; none where it is parallel to the axis."""
    finite = np.isfinite(np.asarray(offset, float))
    if not np.any(finite):
        return "none (impulse parallel to the axis)"
    return v(offset, "length")  # draws parallel to the axis are left out (see the note)


def _axis_note(offset1: Any, offset2: Any, names: tuple[str, str]) -> str:
    parts = []
    for offset, name in ((offset1, names[0]), (offset2, names[1])):
        finite = np.isfinite(np.asarray(offset, float))
        if finite.ndim and np.any(~finite) and np.any(finite):
            parts.append(
                f"{name}: the impulse is parallel to the axis in {int(np.sum(~finite))} of "
                f"{finite.size} draws (no crossing; left out)"
            )
    return "; ".join(parts)


def _plot(names, m1, m2, spec, r, units):
    from crashrecon.plots.momentum import momentum_diagram

    return momentum_diagram(names, m1, m2, spec.approach_angle_1, spec.approach_angle_2, r, units)
