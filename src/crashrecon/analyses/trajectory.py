"""Case-file analysis ``trajectory``: a vehicle with tyres from a given state to rest (issue 14).

The post-impact state is given directly (position, heading, velocities and
yaw rate) or taken from a planar impact through links: every state input is a
:func:`~crashrecon.case.Quantity`, so ``velocity: [{from: imp.impact.vehicle1.
velocity_after.0}, {from: imp.impact.vehicle1.velocity_after.1}]`` and
``yaw_rate: {from: imp.impact.vehicle1.yaw_rate_after}`` follow the impact,
in a nominal run as one trajectory and under ``--samples`` as one trajectory
per draw (one batched call of the core). Time histories are kept only when
the state is one value (the nominal run). Secondary impacts are out of scope.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import read_yaw_inertia, v, yaw_inertia
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import runout, tyres
from crashrecon.core import vehicle_motion as vm
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.errors import CaseFileError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Gillespie, Fundamentals of Vehicle Dynamics, SAE 1992, ch. 6 (planar vehicle model).",
    "Rill, Road Vehicle Dynamics, CRC 2012, §3.7 (TM-Easy) and ch. 10.",
    "Pacejka, Tyre and Vehicle Dynamics, 3rd ed., 2012, §4.3.2 (Magic Formula 5.2).",
    "Source paper §11–12 (the energy method on the same run-out).",
)
ASSUMPTIONS = (
    "Rigid body in the road plane (x, y, yaw); four wheels at the axle positions and tracks.",
    "Each wheel's longitudinal slip is prescribed by its brake (locked −1, free 0, ABS at the "
    "tyre's peak slip, or the slip of a fraction of the peak braking force at static load).",
    "Load transfer follows the tyre forces with a 50 ms lag; no camber, aligning moment or "
    "relaxation length.",
    "Constant friction per zone and a constant grade; no kerbs, no secondary impacts.",
    "Fixed-step fourth-order Runge–Kutta; rest below 0.05 m/s.",
    "Secondary impacts (with the other vehicle, kerbs or objects) are out of scope: the "
    "vehicle moves from its given state to rest on the road alone.",
    "Pre-impact motion is not simulated: the state is the one just after the impact.",
    "Energy method (paper §11–12) on the same run-out, as an analyst reads the scene: the "
    "straight line from the start to the rest position, in 32 pieces with the friction of "
    "the zone under each, its first half at the sideslip angle of the start heading against "
    "that line and its second at that of the rest heading, the rotation arc of the "
    "net yaw change times the load-weighted tyre sweep radius, and the static-load share of "
    "braked wheels as the locked fraction (ABS and fractions count as their share).",
)
METHOD = """Body axes, tyre forces F_i at the wheel positions (x_i, y_i):
$$ m (\\dot v_x − r v_y) = Σ F_{x,i} + m g_x,   m (\\dot v_y + r v_x) = Σ F_{y,i} + m g_y
$$ I_z \\dot r = Σ (x_i F_{y,i} − y_i F_{x,i})
Work: the tyre slides with v_slip = (−κ·u, w) in its contact; the brake takes −F_x·(1 + κ)·u.
Energy balance: E_kin,0 − E_kin,rest = Σ W_tyre + Σ W_brake + Σ W_roll + m g Δz."""

WHEEL_LABELS = ("front left", "front right", "rear left", "rear right")


class LinearTyreSpec(StrictModel):
    model: Literal["linear"] = Field(
        description="linear: a linear tyre limited by the friction ellipse (Steffan & Moser, SAE 960886)."
    )
    cornering_stiffness_coefficient: Quantity(
        "dimensionless",
        gt=0,
        description="c_α = (∂Fy/∂α)/Fz at zero slip angle, per radian (typically 8-15 for cars).",
    )  # (∂Fy/∂α)/Fz, 1/rad
    longitudinal_stiffness_coefficient: Quantity(
        "dimensionless",
        gt=0,
        description="c_κ = (∂Fx/∂κ)/Fz at zero slip ratio (typically 15-30).",
    )
    lateral_friction_ratio: Quantity(
        "dimensionless",
        gt=0,
        description="r: the lateral friction limit over the longitudinal one (1: the friction circle).",
    ) = 1.0


class TMEasyExampleSpec(StrictModel):
    model: Literal["tmeasy_example"] = Field(
        description="tmeasy_example: the built-in TMeasy tyre with example parameters of a passenger-car tyre."
    )


class MagicFormulaSpec(StrictModel):
    model: Literal["magic_formula"] = Field(
        description="magic_formula: a Pacejka Magic Formula tyre read from a .tir file."
    )
    file: str = Field(description=".tir file, relative to the case file")
    reference_friction: Quantity(
        "dimensionless",
        gt=0,
        plausible="tyre_friction",
        description="The friction at which the .tir file was measured; the road's friction scales the tyre's force limits by friction/reference_friction.",
    ) = 1.0


class FrictionZoneSpec(StrictModel):
    polygon: list[list[Quantity("length")]] = Field(
        description="vertices [[x, y], ...] in the road frame, at least three"
    )
    friction: Quantity(
        "dimensionless",
        gt=0,
        plausible="tyre_friction",
        description="Tyre-road friction inside the polygon (instead of the analysis's friction).",
    )
    label: str = Field("", description="Name of the zone (e.g. 'grass verge'), shown in figures.")

    @model_validator(mode="after")
    def _shape(self):
        if len(self.polygon) < 3 or any(len(p) != 2 for p in self.polygon):
            raise ValueError("polygon: give at least three vertices, each [x, y]")
        return self


class TrajectorySpec(AnalysisSpec):
    """One vehicle with tyres from a given state to rest."""

    vehicle_fields = ("vehicle",)
    type: Literal["trajectory"]
    vehicle: str = Field(
        description="Name of the vehicle (in vehicles:; needs length, width, wheelbase, track_width and a yaw inertia)."
    )
    tyre: LinearTyreSpec | TMEasyExampleSpec | MagicFormulaSpec = Field(
        discriminator="model",
        description="The tyre model, chosen by its model: key: linear, tmeasy_example or magic_formula.",
    )
    cg_to_front_axle: Quantity(
        "length",
        gt=0,
        description="Distance from the c.g. to the front axle along the vehicle's x axis, m, between 0 and the wheelbase.",
    )
    cg_height: Quantity(
        "length", ge=0, description="Height of the c.g. above the road, m (for the load transfer)."
    )
    cg_to_front: (
        Quantity(
            "length",
            gt=0,
            description="Distance from the c.g. to the front of the body, m (places the outline; default: equal front and rear overhangs).",
        )
        | None
    ) = None
    friction: Quantity(
        "dimensionless",
        gt=0,
        plausible="tyre_friction",
        description="Tyre-road friction of the road outside the zones.",
    )
    zones: list[FrictionZoneSpec] = Field(
        default_factory=list, description="friction zones (the last one containing a wheel wins)"
    )
    grade_x: Quantity(
        "dimensionless",
        plausible="grade",
        description="Grade of the road plane along the road frame's x axis, dz/dx (positive: rising towards +x).",
    ) = 0.0
    grade_y: Quantity(
        "dimensionless",
        plausible="grade",
        description="Grade of the road plane along the road frame's y axis, dz/dy (positive: rising towards +y).",
    ) = 0.0
    rolling_resistance: Quantity(
        "dimensionless",
        ge=0,
        plausible="rolling_resistance",
        description="Rolling-resistance coefficient of every wheel, force per wheel load.",
    ) = 0.0
    x: Quantity("length", description="Start position of the c.g., x in the road frame, m.") = 0.0
    y: Quantity("length", description="Start position of the c.g., y in the road frame, m.") = 0.0
    heading: Quantity(
        "angle",
        description="Start heading of the vehicle's x axis (forward), counter-clockwise from the road frame's x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg).",
    ) = 0.0
    forward_velocity: (
        Quantity(
            "speed",
            description="Start velocity of the c.g. along the vehicle's x axis (forward positive), body axes.",
        )
        | None
    ) = None
    lateral_velocity: (
        Quantity(
            "speed",
            description="Start velocity of the c.g. along the vehicle's y axis (left positive), body axes.",
        )
        | None
    ) = None
    velocity: list[Quantity("speed")] | None = Field(
        default=None,
        description="velocity of the c.g. in the road frame [vx, vy] (a planar impact's "
        "velocity_after), instead of forward_velocity and lateral_velocity",
    )
    yaw_rate: Quantity(
        "angular_velocity",
        description="Start yaw rate, positive counter-clockwise (seen from above).",
    ) = 0.0
    rest_position: list[Quantity("length")] | None = Field(
        default=None, description="measured rest position [x, y] of the c.g., for comparison"
    )
    rest_heading: Quantity("angle") | None = Field(
        default=None,
        description="measured rest heading of the vehicle's x axis, counter-clockwise from "
        "the road frame's x axis, for comparison",
    )
    outline_interval: Quantity("time", gt=0) = Field(
        default=0.25, description="time between the vehicle outlines drawn on the scene"
    )
    brakes: list[Literal["locked", "free", "abs"] | float] = Field(
        default_factory=lambda: ["locked"] * 4,
        description="FL, FR, RL, RR (or one for all): locked, free, abs, or a fraction in [0, 1]",
    )
    steering: Quantity(
        "angle",
        description="Road-wheel steering angle of the front wheels, positive to the left (counter-clockwise about z), held constant.",
    ) = 0.0
    time_step: Quantity("time", gt=0, description="Time step of the integration, s.") = 0.005
    max_time: Quantity(
        "time",
        gt=0,
        description="Longest simulated time, s: the run stops there if the vehicle has not come to rest.",
    ) = 30.0

    @model_validator(mode="after")
    def _state(self):
        if self.velocity is not None:
            if self.forward_velocity is not None or self.lateral_velocity is not None:
                raise ValueError(
                    "give velocity [vx, vy] (road frame) or forward_velocity and "
                    "lateral_velocity (body axes), not both"
                )
            if len(self.velocity) != 2:
                raise ValueError("velocity needs two components [vx, vy]")
        elif self.forward_velocity is None:
            raise ValueError("give forward_velocity (body axes) or velocity [vx, vy] (road frame)")
        if self.rest_position is not None and len(self.rest_position) != 2:
            raise ValueError("rest_position needs two components [x, y]")
        return self

    @model_validator(mode="after")
    def _brakes(self):
        if len(self.brakes) not in (1, 4):
            raise ValueError("brakes: give one entry for all wheels or four (FL, FR, RL, RR)")
        for b in self.brakes:
            if isinstance(b, float) and not 0.0 <= b <= 1.0:
                raise ValueError(f"brakes: fraction {b:g} is outside [0, 1]")
        return self


def _read_tyre(x: CoreInputs, t, case: Case) -> None:
    """Step (a) for a tyre spec ``t``: a linear tyre's coefficients; a TM-Easy example
    or a .tir file as the core's model (a file is read once, here). The core's tyre
    models take one value per coefficient, not draws: read without their paths, a
    distribution on them is refused in Monte Carlo with one line."""
    if isinstance(t, LinearTyreSpec):
        for key in (
            "cornering_stiffness_coefficient",
            "longitudinal_stiffness_coefficient",
            "lateral_friction_ratio",
        ):
            x.read(f"tyre.{key}", getattr(t, key))
        return
    if isinstance(t, TMEasyExampleSpec):
        x.read("tyre", tyres.TMEasyTyre.example_passenger_car())
        return
    from crashrecon.io.tir import read_tir

    file = Path(t.file)
    if not file.is_absolute() and case.source:
        file = Path(case.source).parent / file
    x.read("tyre", read_tir(file, reference_friction=t.reference_friction))


def _tyre(x: CoreInputs):
    """Step (b): the core tyre model of what :func:`_read_tyre` read."""
    if "tyre" in x:
        return x.tyre
    return tyres.LinearTyre(
        x["tyre.cornering_stiffness_coefficient"],
        x["tyre.longitudinal_stiffness_coefficient"],
        x["tyre.lateral_friction_ratio"],
    )


def tyre_model(t, case: Case):
    """The core tyre model of a tyre spec (linear, TM-Easy example or a .tir file)."""
    x = CoreInputs()
    _read_tyre(x, t, case)
    return _tyre(x)


def _brake_slips(x: CoreInputs, tyre, static_loads: list[float]) -> list[float]:
    entries = x.brakes * 4 if len(x.brakes) == 1 else x.brakes
    mu = float(np.mean(x.friction))  # the slip of a fraction is set at the mean friction
    out = []
    for b, fz in zip(entries, static_loads, strict=True):
        if b == "locked":
            out.append(-1.0)
        elif b == "free":
            out.append(0.0)
        elif b == "abs":
            out.append(tyres.peak_slip(tyre, fz, mu))
        else:
            out.append(tyres.slip_for_brake_fraction(tyre, float(b), fz, mu))
    return out


def body_velocity(x: CoreInputs) -> tuple[object, object]:
    """(forward, lateral) velocity of the c.g., m/s, body axes, from either form of the state."""
    if "vx" not in x:
        return x.forward_velocity, x.lateral_velocity
    vx, vy = np.asarray(x.vx, float), np.asarray(x.vy, float)
    c, s = np.cos(x.heading), np.sin(x.heading)
    return vx * c + vy * s, -vx * s + vy * c


def _locked_fraction(x: CoreInputs) -> float:
    """Static-load share of the braked wheels (locked and ABS 1, free 0, a fraction its own)."""
    a, wb = x.cg_to_front_axle, x.wheelbase
    entries = x.brakes * 4 if len(x.brakes) == 1 else x.brakes
    shares = ((wb - a) / wb / 2,) * 2 + (a / wb / 2,) * 2
    level = {"locked": 1.0, "abs": 1.0, "free": 0.0}
    return float(
        sum(
            sh * (level[b] if isinstance(b, str) else b)
            for b, sh in zip(entries, shares, strict=True)
        )
    )


#: Pieces of the straight run-out line whose friction the energy method reads from the zones.
ENERGY_METHOD_PIECES = 32


def _friction_at(x: CoreInputs, px, py):
    """μ under the points (px, py), m, arrays of N: the last zone containing a point wins."""
    mu = np.broadcast_to(np.asarray(x.friction, float), np.shape(px)).copy()
    for i, poly in enumerate(x.zone_polygons):
        mu_z = np.broadcast_to(np.asarray(x[f"zone_friction{i}"], float), np.shape(px))
        # the core's own point-in-polygon test, so the zones mean the same thing here
        inside = np.array(
            [vm._inside(a, b, poly) for a, b in zip(px.flat, py.flat, strict=True)], bool
        )
        mu[inside.reshape(np.shape(px))] = mu_z[inside.reshape(np.shape(px))]
    return mu


def _energy_method(x: CoreInputs, r) -> runout.RunoutWork:
    """The paper's §11–12 work of the resistances on the simulated run-out (see ASSUMPTIONS)."""
    x0, y0, psi0, lam = x.x, x.y, x.heading, _locked_fraction(x)
    dx, dy = r.rest_x - x0, r.rest_y - y0
    length = np.hypot(dx, dy)
    line = np.arctan2(dy, dx)
    arc = runout.rotation_arc(
        r.rest_heading - psi0,
        runout.tyre_sweep_radius(x.wheelbase, x.track_width, x.cg_to_front_axle),
    )
    k = ENERGY_METHOD_PIECES
    segs = []
    for j in range(k):
        f = (j + 0.5) / k
        heading = psi0 if j < k // 2 else r.rest_heading
        segs.append(
            runout.PathSegment(
                length=length / k,
                friction=_friction_at(x, x0 + f * dx, y0 + f * dy),
                rolling_resistance=x.rolling_resistance,
                slip_angle=line - heading,
                locked_fraction=lam,
                rotation_arc=arc / k,
            )
        )
    return runout.runout_work(x.m1, segs)


def _vehicle(x: CoreInputs) -> vm.Vehicle:
    """Step (b): the core vehicle (its yaw inertia from a drawn mass and radius of gyration)."""
    return vm.Vehicle(
        mass=x.m1,
        yaw_inertia=yaw_inertia(x, 1),
        wheelbase=x.wheelbase,
        cg_to_front_axle=x.cg_to_front_axle,
        front_track=x.track_width,
        rear_track=x.track_width,
        cg_height=x.cg_height,
        length=x.length,
        width=x.width,
        cg_to_front=_cg_to_front(x),
        rolling_resistance=x.rolling_resistance,
    )


def _cg_to_front(x: CoreInputs):
    if "cg_to_front" in x:
        return x.cg_to_front
    # equal overhangs (only the outline check uses it)
    return x.cg_to_front_axle + 0.5 * (x.length - x.wheelbase)


@register_analysis("trajectory", TrajectorySpec, "A vehicle with tyres from a given state to rest")
class TrajectoryAdapter(Adapter):
    def inputs(self, spec: TrajectorySpec, case: Case) -> CoreInputs:
        where = f"analyses[{spec.name or 'trajectory'}]"
        car = case.vehicle(spec.vehicle, location=f"{where}.vehicle")
        missing = [
            k for k in ("wheelbase", "track_width", "length", "width") if getattr(car, k) is None
        ]
        if missing:
            raise CaseFileError(
                f"vehicle {spec.vehicle!r} needs {', '.join(missing)} for a trajectory",
                location=f"vehicles.{spec.vehicle}",
            )
        p, q = f"analyses.{spec.name}", f"vehicles.{spec.vehicle}"
        x = CoreInputs()
        x.read("m1", car.mass, f"{q}.mass")
        read_yaw_inertia(x, 1, car, spec.vehicle)
        for key in ("wheelbase", "track_width", "length", "width"):
            x.read(key, getattr(car, key), f"{q}.{key}")
        for key in ("cg_to_front_axle", "cg_height", "rolling_resistance", "friction"):
            x.read(key, getattr(spec, key), f"{p}.{key}")
        if spec.cg_to_front is not None:
            x.read("cg_to_front", spec.cg_to_front, f"{p}.cg_to_front")
        _read_tyre(x, spec.tyre, case)
        x.read("zone_polygons", tuple(np.asarray(z.polygon, float) for z in spec.zones))
        for i, z in enumerate(spec.zones):
            x.read(f"zone_friction{i}", z.friction, f"{p}.zones[{i}].friction")
        x.read("grade", (float(spec.grade_x), float(spec.grade_y)))
        for key in ("x", "y", "heading", "yaw_rate", "steering"):
            x.read(key, getattr(spec, key), f"{p}.{key}")
        if spec.velocity is None:
            x.read("forward_velocity", spec.forward_velocity, f"{p}.forward_velocity")
            if spec.lateral_velocity is None:
                x.read("lateral_velocity", 0.0)
            else:
                x.read("lateral_velocity", spec.lateral_velocity, f"{p}.lateral_velocity")
        else:
            x.read("vx", spec.velocity[0], f"{p}.velocity[0]")
            x.read("vy", spec.velocity[1], f"{p}.velocity[1]")
        x.read("brakes", list(spec.brakes))
        x.read("time_step", spec.time_step)
        x.read("max_time", spec.max_time)
        return x

    def compute(self, x: CoreInputs) -> vm.TrajectoryResult:
        vehicle = _vehicle(x)
        tyre = _tyre(x)
        m, wb, a = float(np.mean(x.m1)), x.wheelbase, x.cg_to_front_axle
        static = [m * STANDARD_GRAVITY * s for s in ((wb - a) / wb / 2,) * 2 + (a / wb / 2,) * 2]
        slips = _brake_slips(x, tyre, [float(np.mean(f)) for f in static])
        forward, lateral = body_velocity(x)
        state = (x.x, x.y, x.heading, forward, lateral, x.yaw_rate)
        # one trajectory (the nominal run) keeps its time histories; draws keep rest states only
        nominal = all(np.ndim(q) == 0 for q in state)
        zones = tuple(
            vm.FrictionZone(poly, x[f"zone_friction{i}"]) for i, poly in enumerate(x.zone_polygons)
        )
        r = vm.simulate(
            vehicle,
            tyre,
            vm.Road(x.friction, zones=zones, grade=x.grade),
            x=x.x,
            y=x.y,
            heading=x.heading,
            forward_velocity=forward,
            lateral_velocity=lateral,
            yaw_rate=x.yaw_rate,
            brakes=vm.Schedule.constant(np.array(slips)),
            steering=vm.Schedule.constant(x.steering),
            time_step=x.time_step,
            max_time=x.max_time,
            keep_history=nominal,
        )
        if r.history is not None:
            r = dataclasses.replace(r, history=_until_rest(r.history, r.rest_time[0]))
        return r

    def checks(
        self, spec: TrajectorySpec, case: Case, x: CoreInputs, r: vm.TrajectoryResult
    ) -> tuple[Check, ...]:
        lost = r.initial_kinetic_energy - r.final_kinetic_energy
        work = r.dissipated_work + r.potential_energy_change
        scale = np.maximum(r.initial_kinetic_energy, 1e-300)
        em = _energy_method(x, r)
        return (
            Check(
                "energy balance: kinetic energy lost = tyre + brake + rolling work + m·g·Δz",
                bool(np.all(np.abs(lost - work) <= 1e-6 * scale)),
                v(_one(work), "energy"),
                v(_one(lost), "energy"),
                "1e-6 of the initial kinetic energy",
            ),
            Check(
                "energy method (§11–12) on the same run-out: work of the resistances against "
                "the kinetic energy just after the impact",
                None,
                v(_one(em.total), "energy"),
                v(_one(r.initial_kinetic_energy), "energy"),
                "informative",
                "equal for a straight locked-wheel skid; rotation, rolling wheels, a curved "
                "path and load transfer make them differ",
            ),
        )

    def present(
        self, spec: TrajectorySpec, case: Case, x: CoreInputs, r: vm.TrajectoryResult
    ) -> AnalysisOutput:
        scale = np.maximum(r.initial_kinetic_energy, 1e-300)
        em = _energy_method(x, r)
        warnings = []
        if not np.all(r.at_rest):
            warnings.append(f"the vehicle had not come to rest after max_time {x.max_time:g} s")
        rest_rows = [
            ("rest position x", v(_one(r.rest_x), "length")),
            ("rest position y", v(_one(r.rest_y), "length")),
            ("rest heading", v(_one(r.rest_heading), "angle")),
            ("time to rest", v(_one(r.rest_time), "time")),
            ("path length of the c.g.", v(_one(r.distance_travelled), "length")),
            ("initial kinetic energy", v(_one(r.initial_kinetic_energy), "energy")),
        ]
        if spec.rest_position is not None:
            miss = np.hypot(r.rest_x - spec.rest_position[0], r.rest_y - spec.rest_position[1])
            rest_rows += [
                ("measured rest position x", v(spec.rest_position[0], "length")),
                ("measured rest position y", v(spec.rest_position[1], "length")),
                ("distance simulated to measured rest", v(_one(miss), "length")),
            ]
        if spec.rest_heading is not None:
            dpsi = np.angle(np.exp(1j * (r.rest_heading - spec.rest_heading)))
            rest_rows += [
                ("measured rest heading", v(spec.rest_heading, "angle")),
                ("heading simulated − measured", v(_one(dpsi), "angle")),
            ]
        rest = Table("Rest", ("quantity", spec.vehicle), tuple(rest_rows))
        work_table = Table(
            "Work per wheel",
            ("wheel", "tyre sliding", "brake", "rolling resistance"),
            tuple(
                (
                    WHEEL_LABELS[i],
                    v(_one(r.tyre_slip_work[:, i]), "energy"),
                    v(_one(r.brake_work[:, i]), "energy"),
                    v(_one(r.rolling_work[:, i]), "energy"),
                )
                for i in range(4)
            ),
        )
        em_table = Table(
            "Energy method on the same run-out (§11–12)",
            ("quantity", spec.vehicle),
            (
                ("straight-line run-out distance", v(_one(em.distance), "length")),
                *((f"work: {k}", v(_one(w), "energy")) for k, w in em.items.items() if np.any(w)),
                ("work of the resistances (energy method)", v(_one(em.total), "energy")),
                (
                    "kinetic energy just after the impact (simulated)",
                    v(_one(r.initial_kinetic_energy), "energy"),
                ),
                (
                    "work done by the tyres, brakes and rolling (simulated)",
                    v(_one(r.dissipated_work), "energy"),
                ),
                ("energy method / simulation", v(_one(em.total / scale))),
            ),
        )
        figures = ()
        if r.history is not None:
            figures = _figures(spec, _vehicle(x), r, _cg_to_front(x))
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Trajectory of {spec.vehicle} to rest",
            result=r,
            tables=(rest, work_table, em_table),
            checks=self.checks(spec, case, x, r),
            warnings=tuple(warnings),
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES,
            figures=figures,
        )


def _figures(spec: TrajectorySpec, vehicle: vm.Vehicle, r, cg_to_front) -> tuple[FigureSpec, ...]:
    zones = [(np.asarray(z.polygon, float), float(z.friction), z.label) for z in spec.zones]
    measured = None
    if spec.rest_position is not None:
        measured = (
            float(spec.rest_position[0]),
            float(spec.rest_position[1]),
            None if spec.rest_heading is None else float(spec.rest_heading),
        )
    body = (float(cg_to_front), float(vehicle.length) - float(cg_to_front), float(vehicle.width))

    def draw_scene(units: str):
        from crashrecon.plots.trajectory import scene

        return scene(
            [(spec.vehicle, r.history, body)],
            units,
            zones=zones,
            measured=[measured],
            outline_interval=float(spec.outline_interval),
        )

    def draw_histories(units: str):
        from crashrecon.plots.trajectory import time_histories

        return time_histories(spec.vehicle, r.history, r.rest_time[0], units)

    def draw_animation(units: str) -> str:
        from crashrecon.plots.animation import motion_svg

        h = r.history
        return motion_svg([(spec.vehicle, h.time, h.x[0], h.y[0], h.heading[0], body)])

    return (
        FigureSpec("scene", "The run-out to rest: path, outlines and rest positions", draw_scene),
        FigureSpec(
            "time-histories", "Speed, yaw rate and tyre forces against time", draw_histories
        ),
        FigureSpec("animation", "The motion to rest (animated SVG, no script)", draw_animation),
    )


def _until_rest(h: vm.TrajectoryHistory, rest_time: float) -> vm.TrajectoryHistory:
    """The histories up to the rest time (after it they only repeat the rest state)."""
    k = min(h.time.size, int(np.searchsorted(h.time, rest_time, side="right")) + 1)
    return vm.TrajectoryHistory(
        **{f.name: getattr(h, f.name)[..., :k] for f in dataclasses.fields(h)}
    )


def _one(x):
    """A scalar for a single trajectory (the core's arrays have one element then)."""
    x = np.asarray(x)
    return x.reshape(x.shape[1:]) if x.shape[:1] == (1,) else x
