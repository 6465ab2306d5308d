"""Case-file analyses of the run-out after the impact (paper §11–12).

Two types:

- ``runout_energy_balance``: for each vehicle, the itemised work of the
  resistances along its path to rest, the speed just after the impact that
  it implies (the paper's backward analysis), its agreement with the energy
  from the impact analysis, and the energy balance of the whole collision;
- ``skid_to_stop``: the classic speed at the start of skid marks.
"""

from __future__ import annotations

import dataclasses
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import ByName, v
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import coupled_friction, runout
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.errors import CaseFileError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §11–12 (energy balance after the impact, itemised run-out work).",
    "Brach, Brach & Mason, Vehicle Accident Analysis and Reconstruction Methods, 3rd ed., SAE "
    "(energy methods, drag factor).",
)
ASSUMPTIONS = (
    "After separation only external resistances act: E' = M/2 (v'² + i²ω'²) = Σ ∫W ds (§11).",
    "Each c.g. path segment is straight; sliding is split into the components across the "
    "wheels (sideslip, friction μ) and along them (rolling, μ_r) against the vehicle's axis "
    "at separation (§12).",
    "rotation_work_model coupled (the default): the yawing part of the run-out is a rigid body "
    "on four sliding wheels (Coulomb friction μ N against each contact's own velocity v + ω × r, "
    "quarter loads, c.g. midway between the axles, level road), solved from the state after "
    "the impact to rest; its sliding work beyond that of the c.g. displacement is the rotation "
    "item. On a path of several yawing segments the coupled slide is solved for their summed "
    "displacement and yaw change, and its rotation work shared out in proportion to their arcs.",
    "rotation_work_model additive_paper: the paper's §12 estimate, friction over the arc the "
    "tyres sweep about the c.g. added to the translational items; an upper bound of the "
    "combined sliding work.",
    "A segment's locked_fraction defaults to 1 (every tyre sliding, as in skid_to_stop); "
    "free-rolling wheels (the paper's sideslip and rolling split) need locked_fraction 0.",
    "Kerb lifting work and kerb-impact losses are applied where a segment starts.",
    "With a speed-dependent friction the run-out is integrated stepwise (speed quadrature), "
    "the rotation work spread evenly over its segment.",
)
METHOD = """Kinetic energy just after the impact, translational plus rotational:
$$ E' = M/2 · (v'² + i² ω'²)
Work of the resistances along each segment (weight W = m g, grade tan θ, slip angle β, locked share λ):
$$ W_side = μ W cosθ (1−λ)|sin β| L,  W_roll = μ_r W cosθ (1−λ)|cos β| L,  W_brake = μ W cosθ λ L
$$ W_rot = μ W cosθ · arc (paper, additive),  W_rot = μ W cosθ · (S − L) (coupled),  W_grade = W sinθ L,  W_kerb = W h + E_kerb,  W_drag = F L
Coupled model: S = Σ (N_i/W) ∫ |v + ω × r_i| dt, the load-weighted sliding distance of the four
contacts of the slide to rest that ends at the measured displacement L and yaw change Δψ
(max(L, r Δψ) ≤ S ≤ L + r Δψ, the paper's additive sum).
Backward analysis: v' from E' = Σ W (with μ(v): s(v) = ∫ v / a(v) dv, inverted);
the disagreement (Σ W − E')/E' with the impact analysis checks both."""

PRESETS = {
    "dry_asphalt": runout.dry_asphalt,
    "wet_asphalt": runout.wet_asphalt,
    "lubricated": runout.lubricated,
}


class FrictionTable(StrictModel):
    """A μ(v) table: sliding speeds (strictly increasing) and friction values."""

    speeds: list[
        Quantity("speed", ge=0.0, description="Sliding speeds of the table, strictly increasing.")
    ]
    friction: list[
        Quantity(
            "dimensionless",
            ge=0.0,
            plausible="tyre_friction",
            description="Friction coefficient μ at each of those speeds (linear in between, constant beyond).",
        )
    ]

    @model_validator(mode="after")
    def _a_function_of_speed(self):
        runout.FrictionCurve(self.speeds, self.friction)  # raises with field, value and range
        return self

    def curve(self) -> runout.FrictionCurve:
        return runout.FrictionCurve(self.speeds, self.friction)


class FrictionChoice(StrictModel):
    """Exactly one of ``friction`` (a number), ``friction_curve`` or ``friction_preset``."""

    friction: (
        Quantity(
            "dimensionless",
            ge=0.0,
            plausible="tyre_friction",
            description="Sliding friction coefficient μ of the tyres (or the sliding body) on this surface, a number.",
        )
        | None
    ) = None
    friction_curve: FrictionTable | None = Field(
        None,
        description="A speed-dependent friction μ(v) as a table (see FrictionTable), instead of friction.",
    )
    friction_preset: Literal["dry_asphalt", "wet_asphalt", "lubricated"] | None = Field(
        None,
        description="A built-in μ(v) curve instead of friction: dry_asphalt, wet_asphalt or lubricated (illustrative, not measured).",
    )

    @model_validator(mode="after")
    def _one_friction(self):
        given = [
            n
            for n in ("friction", "friction_curve", "friction_preset")
            if getattr(self, n) is not None
        ]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of friction (a number), friction_curve (speeds and friction "
                f"lists) or friction_preset (dry_asphalt, wet_asphalt, lubricated); got {given or 'none'}"
            )
        return self

    def friction_model(self) -> Any:
        if self.friction is not None:
            return self.friction
        if self.friction_curve is not None:
            return self.friction_curve.curve()
        return PRESETS[self.friction_preset]()


class SegmentSpec(FrictionChoice):
    """One segment of a vehicle's run-out path (a surface zone or a straight leg)."""

    label: str = Field(
        "", description="Name of the segment (the surface), shown in tables and figures."
    )
    length: (
        Quantity(
            "length",
            ge=0.0,
            description="Length of the c.g. path on this segment, m (with slip_angle; or give rolling_distance and sideslip_distance).",
        )
        | None
    ) = None
    slip_angle: (
        Quantity(
            "angle",
            description="Angle β from the vehicle's longitudinal axis (at separation) to the c.g. path on this segment, positive counter-clockwise, i.e. to the left (ISO 8855): 0° straight ahead, 90° pure sideslip; the additive items use |sin β| and |cos β|, the coupled model the sign too.",
        )
        | None
    ) = None
    rolling_distance: (
        Quantity(
            "length",
            ge=0.0,
            description="Part of the path travelled along the vehicle's axis (rolling), m; with sideslip_distance instead of length and slip_angle.",
        )
        | None
    ) = None
    sideslip_distance: (
        Quantity(
            "length",
            ge=0.0,
            description="Part of the path travelled across the vehicle's axis (sliding sideways), m.",
        )
        | None
    ) = None
    rolling_resistance: Quantity(
        "dimensionless",
        ge=0.0,
        plausible="rolling_resistance",
        description="Rolling-resistance coefficient μ_r, force per weight, of the rolling wheels (0.01-0.02 for cars, §12).",
    ) = 0.0
    locked_fraction: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        description="Share λ of the weight on sliding (locked) wheels, or the braking efficiency, 0 to 1; default 1 (tyres sliding), as in skid_to_stop; 0 for free-rolling wheels (the paper's §12 sideslip and rolling split).",
    ) = 1.0  # as skid_to_stop: a run-out after an impact slides unless the case says not
    grade: Quantity(
        "dimensionless",
        plausible="grade",
        description="Grade, rise over run in the direction of travel (positive uphill).",
    ) = 0.0
    rotation_arc: (
        Quantity(
            "length",
            ge=0.0,
            description="Arc swept by the tyres about the c.g. while the vehicle yaws on this segment, m (§12's rotation work; or give yaw_change).",
        )
        | None
    ) = None
    yaw_change: (
        Quantity(
            "angle",
            description="Yaw angle the vehicle turns through on this segment, positive counter-clockwise seen from above (ISO 8855); the additive model uses its magnitude (with sweep_radius or the vehicle's wheelbase and track_width), the coupled model its sign relative to slip_angle.",
        )
        | None
    ) = None
    sweep_radius: (
        Quantity(
            "length",
            ge=0.0,
            description="Distance of the tyres from the c.g. for yaw_change, m (default from wheelbase and track_width).",
        )
        | None
    ) = None
    drag_force: Quantity(
        "force", ge=0.0, description="Constant resisting force along the path (dragged parts), N."
    ) = 0.0
    kerb_height: Quantity(
        "length",
        ge=0.0,
        description="Height the vehicle is lifted where this segment starts (a kerb), m.",
    ) = 0.0
    kerb_loss: Quantity(
        "energy", ge=0.0, description="Energy lost in the impact with that kerb, J."
    ) = 0.0

    @model_validator(mode="after")
    def _geometry(self):
        by_length = self.length is not None
        by_parts = self.rolling_distance is not None or self.sideslip_distance is not None
        if by_length == by_parts:
            raise ValueError(
                "give either length (with slip_angle) or rolling_distance and sideslip_distance"
            )
        if by_parts and (self.rolling_distance is None or self.sideslip_distance is None):
            raise ValueError("give both rolling_distance and sideslip_distance")
        if by_parts and self.slip_angle is not None:
            raise ValueError("slip_angle follows from rolling_distance and sideslip_distance")
        if self.rotation_arc is not None and self.yaw_change is not None:
            raise ValueError("give rotation_arc or yaw_change (with sweep_radius), not both")
        if self.sweep_radius is not None and self.yaw_change is None:
            raise ValueError("sweep_radius goes with yaw_change")
        return self


class VehicleRunout(StrictModel):
    """One vehicle's motion just after the impact and its path to rest."""

    vehicle: str = Field(description="Name of the vehicle (in vehicles:).")
    speed_before: (
        Quantity(
            "speed",
            ge=0.0,
            description="The vehicle's speed just before the collision, for the collision's energy balance (optional).",
        )
        | None
    ) = None
    yaw_rate_before: Quantity(
        "angular_velocity",
        description="Yaw rate just before the collision, positive counter-clockwise (for the energy balance).",
    ) = 0.0
    speed_after: (
        Quantity(
            "speed",
            ge=0.0,
            description="Speed just after the impact from the impact analysis, to compare with the run-out work (optional).",
        )
        | None
    ) = None
    velocity_after: (
        list[
            Quantity(
                "speed",
                description="Velocity just after the impact as [vx, vy] (any fixed ground frame; only its magnitude is used), instead of speed_after.",
            )
        ]
        | None
    ) = None
    yaw_rate_after: Quantity(
        "angular_velocity",
        description="Yaw rate just after the impact, positive counter-clockwise: its rotational energy is added to the impact energy.",
    ) = 0.0
    weight: (
        Quantity(
            "force",
            gt=0.0,
            description="Weight the resistances act on (default mass·g; the paper's rounded weights).",
        )
        | None
    ) = None
    end_speed: Quantity(
        "speed",
        ge=0.0,
        description="Speed where the path ends (0: the vehicle comes to rest there).",
    ) = 0.0
    segments: list[SegmentSpec] = Field(
        min_length=1,
        description="The path from the impact to rest, segment by segment in order (see SegmentSpec).",
    )

    @model_validator(mode="after")
    def _after(self):
        if self.speed_after is not None and self.velocity_after is not None:
            raise ValueError("give speed_after or velocity_after (two components), not both")
        if self.velocity_after is not None and len(self.velocity_after) != 2:
            raise ValueError("velocity_after needs two components, e.g. ['6.0 m/s', '1.83 m/s']")
        return self


class RunoutEnergyBalanceSpec(AnalysisSpec):
    """Itemised run-out work, backward speeds and the collision's energy balance (§11–12)."""

    vehicle_fields = ("vehicle_names",)
    type: Literal["runout_energy_balance"]
    runouts: list[VehicleRunout] = Field(
        min_length=1, description="One run-out per vehicle (see VehicleRunout)."
    )
    tolerance: Quantity(
        "dimensionless",
        gt=0.0,
        description="Relative difference allowed between the run-out work and the impact energy in the check (0.05 = 5 %).",
    ) = 0.05
    rotation_work_model: Literal["coupled", "additive_paper"] = Field(
        "coupled",
        description="How a yawing segment's rotation work is found: coupled (default), the 3-DOF slide of four sliding wheels, whose work is less than the sum of translation and rotation; additive_paper, the paper's §12 estimate μ W · rotation_arc added to the translational items.",
    )

    @model_validator(mode="after")
    def _each_vehicle_once(self):
        names = [r.vehicle for r in self.runouts]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"each vehicle has one run-out; repeated: {', '.join(dup)}")
        return self

    @property
    def vehicle_names(self) -> tuple[str, ...]:
        """The vehicles of ``runouts`` in order (checked against ``vehicles:``)."""
        return tuple(r.vehicle for r in self.runouts)


# --------------------------------------------------------------------------- results
@dataclasses.dataclass(frozen=True)
class ModelRunout(ByName, Result):
    """The run-out under the rotation work model not chosen (the report shows both):
    its itemised work (J) and the speed just after the impact it gives (m/s)."""

    field_kinds = MappingProxyType({"speed_from_runout": "speed"})

    work: runout.RunoutWork
    speed_from_runout: Any


@dataclasses.dataclass(frozen=True)
class VehicleBalance(ByName, Result):
    """One vehicle's run-out energy balance (SI).

    Attributes
    ----------
    work
        Itemised work of the resistances along the path, J (and its length, m).
    speed_from_runout
        Speed just after the impact that the run-out implies, m/s.
    runout_energy
        Work plus the kinetic energy left where the path ends, J.
    reconciliation
        Against the energy from the impact analysis (None without ``speed_after``).
    predicted_distance
        Run-out distance the impact analysis's speed implies, m (single solves only).
    coupled_slide
        The coupled 3-DOF slide of the yawing segments (None without yaw).
    coupled, additive_paper
        The run-out under the other rotation work model (at most one of them; None
        for the one the analysis uses).
    """

    field_kinds = MappingProxyType(
        {"speed_from_runout": "speed", "runout_energy": "energy", "predicted_distance": "length"}
    )

    work: runout.RunoutWork
    speed_from_runout: Any
    runout_energy: Any
    reconciliation: runout.EnergyReconciliation | None
    predicted_distance: Any
    coupled_slide: coupled_friction.CoupledSlide | None = None
    coupled: ModelRunout | None = None
    additive_paper: ModelRunout | None = None

    def to_dict(self) -> dict[str, Any]:
        # the optional parts appear only where they exist (the JSON paths stay as they were)
        out = super().to_dict()
        for key in ("coupled_slide", "coupled", "additive_paper"):
            if out[key] is None:
                del out[key]
        return out


@dataclasses.dataclass(frozen=True)
class _Run:
    """What the presentation and the checks use of a vehicle's run-out beyond its result."""

    name: str
    mass: Any
    work_mass: Any
    segments: tuple[runout.PathSegment, ...]
    paper_segments: tuple[runout.PathSegment, ...]
    time: Any
    initial_speed: Any
    round_trip_distance: Any
    impact_energy: Any
    impact_speed: Any
    end_speed: Any


class RunoutBalance(dict):
    """The balance's result: ``{vehicle name: VehicleBalance, …, "collision":
    CollisionEnergyBalance}`` (the JSON paths ``<name>.<vehicle>.…``), read-only; ``runs``
    holds per vehicle what the checks and tables use besides."""

    def __init__(self, items: dict[str, Any], runs: tuple[_Run, ...]) -> None:
        super().__init__(items)
        self.runs = runs

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("a run-out balance is read-only")

    __setitem__ = __delitem__ = update = pop = popitem = clear = setdefault = _refuse

    def __reduce__(self):
        return (type(self), (dict(self), self.runs))

    def to_dict(self) -> dict[str, Any]:
        return {k: x.to_dict() for k, x in self.items()}


# --------------------------------------------------------------------------- (b) from values
_SEGMENT_VALUES = (
    "length",
    "slip_angle",
    "rolling_distance",
    "sideslip_distance",
    "rolling_resistance",
    "locked_fraction",
    "grade",
    "rotation_arc",
    "yaw_change",
    "sweep_radius",
    "drag_force",
    "kerb_height",
    "kerb_loss",
)
_VEHICLE_VALUES = ("radius_of_gyration", "yaw_inertia", "wheelbase", "track_width")
_RUNOUT_VALUES = (
    "speed_before",
    "yaw_rate_before",
    "speed_after",
    "yaw_rate_after",
    "weight",
    "end_speed",
)


def _radius_of_gyration(x: CoreInputs, j: int) -> Any:
    if x[f"{j}.radius_of_gyration"] is not None:
        return x[f"{j}.radius_of_gyration"]
    if x[f"{j}.yaw_inertia"] is not None:
        return np.sqrt(x[f"{j}.yaw_inertia"] / x[f"{j}.mass"])
    return None


def _needs_gyration(yaw: Any, gyration: Any, location: str) -> Any:
    if gyration is None:
        if np.any(np.asarray(yaw) != 0):
            raise CaseFileError(
                "a yaw rate needs the vehicle's radius_of_gyration or yaw_inertia",
                location=location,
            )
        return 0.0
    return gyration


def _impact_speed(x: CoreInputs, j: int) -> Any:
    """Speed just after the impact from the impact analysis (None if not given)."""
    if f"{j}.velocity_after[0]" in x:
        return np.hypot(x[f"{j}.velocity_after[0]"], x[f"{j}.velocity_after[1]"])
    return x[f"{j}.speed_after"]


def _sweep_radius(wheelbase: Any, track_width: Any) -> Any:
    if wheelbase is None or track_width is None:
        return None
    return runout.tyre_sweep_radius(wheelbase, track_width)


def _segment(s: dict[str, Any], wheelbase: Any, track_width: Any, where: str):
    """A path segment from its case-file values (SI)."""
    arc: Any = 0.0 if s["rotation_arc"] is None else s["rotation_arc"]
    if s["yaw_change"] is not None:
        radius = s["sweep_radius"]
        if radius is None:
            radius = _sweep_radius(wheelbase, track_width)
            if radius is None:
                raise CaseFileError(
                    "yaw_change needs sweep_radius, or wheelbase and track_width of the vehicle",
                    location=where,
                )
        arc = runout.rotation_arc(s["yaw_change"], radius)
    common = {
        "rolling_resistance": s["rolling_resistance"],
        "locked_fraction": s["locked_fraction"],
        "grade": s["grade"],
        "rotation_arc": arc,
        "drag_force": s["drag_force"],
        "kerb_height": s["kerb_height"],
        "kerb_loss": s["kerb_loss"],
        "label": s["label"],
    }
    if s["length"] is not None:
        return runout.PathSegment(
            s["length"],
            s["friction"],
            slip_angle=0.0 if s["slip_angle"] is None else s["slip_angle"],
            **common,
        )
    return runout.PathSegment.from_components(
        s["rolling_distance"], s["sideslip_distance"], s["friction"], **common
    )


def _yaw(s: dict[str, Any], wheelbase: Any, track_width: Any, where: str) -> Any:
    """Signed heading change on a segment, rad (None without rotation).

    From ``yaw_change``; from ``rotation_arc`` over the vehicle's tyre sweep
    radius (counter-clockwise: an arc has no sign).
    """
    if s["yaw_change"] is not None:
        return s["yaw_change"]
    if s["rotation_arc"] is None:
        return None
    radius = _sweep_radius(wheelbase, track_width)
    if radius is None:
        raise CaseFileError(
            "rotation_work_model coupled places the wheels from the vehicle's wheelbase "
            "and track_width; give them, or rotation_work_model: additive_paper",
            location=where,
        )
    return s["rotation_arc"] / radius


def _rotates(seg: runout.PathSegment) -> bool:
    return not _all_zero(seg.rotation_arc)


def _couple(
    name: str,
    values: list[dict[str, Any]],
    segs: tuple[runout.PathSegment, ...],
    wheelbase: Any,
    track_width: Any,
    gyration: Any,
    where: str,
) -> tuple[coupled_friction.CoupledSlide, tuple[runout.PathSegment, ...]]:
    """The coupled slide of the yawing segments, and the segments with its rotation work.

    The yawing segments' displacements (in the vehicle's axes at separation)
    and yaw changes are summed; the coupled slide's sliding work beyond the
    c.g. displacement is shared out over them in proportion to their arcs.
    """
    turning = [j for j, seg in enumerate(segs) if _rotates(seg)]
    for label, value in (("wheelbase", wheelbase), ("track_width", track_width)):
        if value is None:
            raise CaseFileError(
                f"rotation_work_model coupled places the wheels from the vehicle's {label}; "
                "give wheelbase and track_width, or rotation_work_model: additive_paper",
                location=f"vehicles.{name}",
            )
    if gyration is None:
        raise CaseFileError(
            "rotation_work_model coupled needs the vehicle's radius_of_gyration or yaw_inertia "
            "(the yaw of the slide); give one, or rotation_work_model: additive_paper",
            location=f"vehicles.{name}",
        )
    dx: Any = 0.0
    dy: Any = 0.0
    dpsi: Any = 0.0
    arcs: Any = 0.0
    mu_arc: Any = 0.0
    for j in turning:
        loc = f"{where}.segments[{j}]"
        seg = segs[j]
        lam = np.asarray(seg.locked_fraction)
        if np.any(lam < 1):
            raise CaseFileError(
                f"locked_fraction {float(np.min(lam)):g} on a segment that yaws: "
                "rotation_work_model coupled models tyres that slide (locked_fraction 1); give "
                "locked_fraction: 1, or rotation_work_model: additive_paper for free wheels",
                location=loc,
            )
        dx = dx + seg.length * np.cos(seg.slip_angle)
        dy = dy + seg.length * np.sin(seg.slip_angle)
        dpsi = dpsi + _yaw(values[j], wheelbase, track_width, loc)
        arcs = arcs + seg.rotation_arc
        # the friction only scales the start state of the slide (μ(v): its value at rest)
        mu = seg.friction(np.zeros(())) if callable(seg.friction) else seg.friction
        mu_arc = mu_arc + np.asarray(mu) * seg.rotation_arc
    slide = coupled_friction.coupled_slide(
        np.hypot(dx, dy),
        np.arctan2(dy, dx),
        dpsi,
        wheelbase=wheelbase,
        track_width=track_width,
        radius_of_gyration=gyration,
        friction=np.maximum(mu_arc / arcs, 1e-9),
    )
    extra = np.maximum(slide.coupled_rotation_arc, 0.0)
    out = list(segs)
    for j in turning:
        share = np.asarray(segs[j].rotation_arc) / arcs
        out[j] = dataclasses.replace(segs[j], rotation_arc=extra * share)
    return slide, tuple(out)


def _backward(work_mass: Any, segs: tuple[runout.PathSegment, ...], end_speed: Any) -> Any:
    """speed_from_runout with the forward round trip (a round trip that fails raises
    its error here: its samples are set aside). The yaw is the adapter's own business:
    the rotational energy is taken out after, by post_impact_speed."""
    return runout.speed_from_runout(work_mass, segs, end_speed=end_speed, round_trip=True)


def _work_speed(x: CoreInputs, j: int, work_mass: Any, segs: tuple, gyration: Any) -> Any:
    """The work and speed just after the impact under the model not chosen (no round trip)."""
    m, end_speed = x[f"{j}.mass"], x[f"{j}.end_speed"]
    work = runout.speed_from_runout(work_mass, segs, end_speed=end_speed).work
    speed = runout.post_impact_speed(
        work.total + 0.5 * m * end_speed**2, m, x[f"{j}.yaw_rate_after"], gyration
    )
    return ModelRunout(work, speed)


def _vehicle(x: CoreInputs, j: int, model: str) -> tuple[VehicleBalance, _Run]:
    name = x[f"{j}.name"]
    where = x[f"{j}.where"]
    m = x[f"{j}.mass"]
    gyr = _radius_of_gyration(x, j)
    wheelbase, track_width = x[f"{j}.wheelbase"], x[f"{j}.track_width"]
    weight, end_speed, yaw_after = x[f"{j}.weight"], x[f"{j}.end_speed"], x[f"{j}.yaw_rate_after"]
    work_mass = m if weight is None else weight / STANDARD_GRAVITY
    values = [
        {f: x[f"{j}.{k}.{f}"] for f in (*_SEGMENT_VALUES, "friction", "label")}
        for k in range(x[f"{j}.segments"])
    ]
    paper = tuple(
        _segment(s, wheelbase, track_width, f"{where}.segments[{k}]") for k, s in enumerate(values)
    )
    segs, slide, other_segs = paper, None, None
    if any(_rotates(seg) for seg in paper):
        if model == "coupled":
            slide, segs = _couple(name, values, paper, wheelbase, track_width, gyr, where)
            other_segs = paper
        else:
            try:  # the coupled model beside the paper's, where the case allows it
                slide, other_segs = _couple(
                    name, values, paper, wheelbase, track_width, gyr, where
                )
            except CaseFileError:
                slide, other_segs = None, None
    back = _backward(work_mass, segs, end_speed)
    gyration = _needs_gyration(yaw_after, gyr, where)
    # the run-out energy is the work plus what is left where the path ends
    energy = back.work.total + 0.5 * m * end_speed**2
    v_back = runout.post_impact_speed(energy, m, yaw_after, gyration)
    others: dict[str, ModelRunout] = {}
    if other_segs is not None:
        other = "additive_paper" if model == "coupled" else "coupled"
        others[other] = _work_speed(x, j, work_mass, other_segs, gyration)
    v_after = _impact_speed(x, j)
    impact = rec = predicted = None
    if v_after is not None:
        impact = runout.kinetic_energy(m, v_after, yaw_after, gyration).total
        rec = runout.reconcile(impact, energy)
        # forward check: the run-out the impact-derived energy would give on the same path;
        # on a deterministic solve only — on Monte-Carlo arrays it would double the run's time
        if np.ndim(impact) == 0 and np.ndim(energy) == 0:
            predicted = runout.runout_distance(
                np.sqrt(2.0 * impact / work_mass), work_mass, segs
            ).distance
    balance = VehicleBalance(back.work, v_back, energy, rec, predicted, slide, **others)
    run = _Run(
        name,
        m,
        work_mass,
        segs,
        paper,
        back.time,
        back.initial_speed,
        back.round_trip_distance,
        impact,
        v_after,
        end_speed,
    )
    return balance, run


def _all_zero(x: Any) -> bool:
    """``np.all(np.asarray(x) == 0)``: no element is non-zero (NaN is non-zero either way)."""
    return not np.any(np.asarray(x))


def _mean_segment(seg: runout.PathSegment) -> runout.PathSegment:
    """A segment with every array field at its mean (figures of Monte-Carlo runs)."""
    changes = {}
    for f in dataclasses.fields(seg):
        val = getattr(seg, f.name)
        if isinstance(val, np.ndarray):
            changes[f.name] = float(np.mean(val))
    return dataclasses.replace(seg, **changes) if changes else seg


ITEM_LABELS = (
    ("sideslip", "sideslip (friction across the wheels)"),
    ("rolling", "rolling resistance"),
    ("rotation", "rotation (tyres sweeping arcs; see the rotation work model)"),
    ("braking", "braking (locked wheels)"),
    ("grade", "grade"),
    ("kerb", "kerb (lifting and impact)"),
    ("drag", "fixed drag"),
)


@register_analysis(
    "runout_energy_balance",
    RunoutEnergyBalanceSpec,
    "Run-out work, speeds after the impact and the energy balance (§11–12)",
)
class RunoutEnergyBalanceAdapter(Adapter):
    def inputs(self, spec: RunoutEnergyBalanceSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("model", spec.rotation_work_model)
        x.read("tolerance", spec.tolerance, f"{p}.tolerance")
        x.read("vehicles", len(spec.runouts))
        for j, r in enumerate(spec.runouts):
            q = f"{p}.runouts[{j}]"
            veh = case.vehicle(r.vehicle, location=q)
            # labels, for the results' keys and the errors' locations
            x.read(f"{j}.name", r.vehicle)
            x.read(f"{j}.where", q)
            x.read(f"{j}.mass", veh.mass, f"vehicles.{r.vehicle}.mass")
            for f in _VEHICLE_VALUES:
                value = getattr(veh, f)
                x.read(f"{j}.{f}", value, None if value is None else f"vehicles.{r.vehicle}.{f}")
            for f in _RUNOUT_VALUES:
                value = getattr(r, f)
                x.read(f"{j}.{f}", value, None if value is None else f"{q}.{f}")
            if r.velocity_after is not None:
                for i in (0, 1):
                    key = f"velocity_after[{i}]"
                    x.read(f"{j}.{key}", r.velocity_after[i], f"{q}.{key}")
            x.read(f"{j}.segments", len(r.segments))
            for k, s in enumerate(r.segments):
                qs = f"{q}.segments[{k}]"
                for f in _SEGMENT_VALUES:
                    value = getattr(s, f)
                    x.read(f"{j}.{k}.{f}", value, None if value is None else f"{qs}.{f}")
                if s.friction is not None:
                    x.read(f"{j}.{k}.friction", s.friction, f"{qs}.friction")
                else:  # a μ(v) table or preset: fixed (a table is refused as a distribution)
                    x.read(f"{j}.{k}.friction", s.friction_model())
                x.read(f"{j}.{k}.label", s.label)
        return x

    def compute(self, x: CoreInputs) -> RunoutBalance:
        pairs = [_vehicle(x, j, x.model) for j in range(x.vehicles)]
        items: dict[str, Any] = {run.name: bal for bal, run in pairs}
        if all(
            x[f"{j}.speed_before"] is not None and run.impact_energy is not None
            for j, (_, run) in enumerate(pairs)
        ):
            e0: Any = 0
            for j in range(x.vehicles):
                gyration = _needs_gyration(
                    x[f"{j}.yaw_rate_before"], _radius_of_gyration(x, j), x[f"{j}.where"]
                )
                e0 = (
                    e0
                    + runout.kinetic_energy(
                        x[f"{j}.mass"], x[f"{j}.speed_before"], x[f"{j}.yaw_rate_before"], gyration
                    ).total
                )
            c = runout.collision_energy_balance(
                e0,
                [run.impact_energy for _, run in pairs],
                [bal.runout_energy for bal, _ in pairs],
            )
            items["collision"] = c
        return RunoutBalance(items, tuple(run for _, run in pairs))

    def checks(
        self, spec: RunoutEnergyBalanceSpec, case: Case, x: CoreInputs, res: RunoutBalance
    ) -> tuple[Check, ...]:
        checks: list[Check] = []
        tol = x.tolerance
        for run in res.runs:
            bal = res[run.name]
            path = bal.work.distance
            # the vehicle leaves the path where it ends at a speed: nothing to compare
            ends = (np.asarray(run.end_speed) > 0) | (
                np.abs(run.round_trip_distance - path) <= 1e-6 * np.maximum(path, 1e-9)
            )
            checks.append(
                Check(
                    f"{run.name}: forward run-out from the backward speed ends at the rest "
                    "position",
                    ends,  # per draw under Monte Carlo
                    v(run.round_trip_distance, "length"),
                    v(path, "length"),
                    "1e-6 relative",
                )
            )
            if bal.reconciliation is not None:
                rel = bal.reconciliation.relative_difference
                checks.append(
                    Check(
                        f"{run.name}: run-out work agrees with the impact energy",
                        np.abs(rel) <= tol,
                        v(bal.runout_energy, "energy"),
                        v(run.impact_energy, "energy"),
                        f"{float(np.mean(tol)):.0%} relative",
                        "relative to the impact energy; the paper's own §12 numbers differ by "
                        "about 2 % (its car 1) and 1 % (its car 2)",
                    )
                )
        collision = res.get("collision")
        if collision is not None:
            balance = collision.deformation_energy + collision.post_impact_energy
            e0 = collision.initial_energy
            checks.append(
                Check(
                    "initial energy = deformation + post-impact energy",
                    np.abs(balance - e0) <= 1e-8 + 1e-12 * np.abs(e0),
                    v(balance, "energy"),
                    v(e0, "energy"),
                    "1e-12 relative + 1e-8 J",
                )
            )
        return tuple(checks)

    def present(
        self, spec: RunoutEnergyBalanceSpec, case: Case, x: CoreInputs, res: RunoutBalance
    ) -> AnalysisOutput:
        return _present_balance(spec, x, res, self.checks(spec, case, x, res))


def _present_balance(
    spec: RunoutEnergyBalanceSpec, x: CoreInputs, res: RunoutBalance, checks: tuple
) -> AnalysisOutput:
    model = spec.rotation_work_model
    runs = res.runs
    bals = [res[run.name] for run in runs]
    names = tuple(run.name for run in runs)

    item_rows = []
    for key, label in ITEM_LABELS:
        values = [b.work.items[key] for b in bals]
        if all(_all_zero(w) for w in values):
            continue
        item_rows.append((label, *(v(w, "energy") for w in values)))
    item_rows.append(("total work", *(v(b.work.total, "energy") for b in bals)))
    work_table = Table("Run-out work of the resistances (§12)", ("item", *names), tuple(item_rows))

    def cells(fn, kind):
        return tuple(
            None if fn(b, r) is None else v(fn(b, r), kind)
            for b, r in zip(bals, runs, strict=True)
        )

    balance_rows = [
        ("path length", *cells(lambda b, r: b.work.distance, "length")),
        ("duration of the run-out", *cells(lambda b, r: r.time, "time")),
        (
            "energy just after the impact (impact analysis)",
            *cells(lambda b, r: r.impact_energy, "energy"),
        ),
        ("energy used up on the run-out", *cells(lambda b, r: b.runout_energy, "energy")),
        (
            "difference run-out − impact",
            *cells(
                lambda b, r: None if b.reconciliation is None else b.reconciliation.difference,
                "energy",
            ),
        ),
        (
            "relative difference",
            *cells(
                lambda b, r: (
                    None if b.reconciliation is None else b.reconciliation.relative_difference
                ),
                "dimensionless",
            ),
        ),
        (
            "speed just after the impact from the run-out",
            *cells(lambda b, r: b.speed_from_runout, "speed"),
        ),
        (
            "speed just after the impact (impact analysis)",
            *cells(lambda b, r: r.impact_speed, "speed"),
        ),
        (
            "run-out distance the impact speed implies",
            *cells(lambda b, r: b.predicted_distance, "length"),
        ),
    ]
    balance_table = Table(
        "Energy balance per vehicle (§11–12)", ("quantity", *names), tuple(balance_rows)
    )
    tables = [work_table, balance_table]
    compared = [(b, r) for b, r in zip(bals, runs, strict=True) if _other(b) is not None]
    if compared:
        tables.append(_model_table(model, compared))

    warnings: list[str] = []
    for r, run in zip(spec.runouts, runs, strict=True):
        warnings += _segment_warnings(run.name, r, run.paper_segments)
    for j, run in enumerate(runs):
        if x[f"{j}.weight"] is not None:
            ratio = float(np.mean(np.asarray(run.work_mass / run.mass) - 1.0))
            if abs(ratio) > 1e-9:
                # only a small mismatch reads as the paper's rounding of G to 1000 kp
                why = " (as the paper rounds G to 1000 kp)" if abs(ratio) <= 0.025 else ""
                warnings.append(
                    f"{run.name}: the run-out uses a weight {ratio:+.1%} off mass·g{why}; the "
                    "energy balance inherits that difference"
                )

    collision = res.get("collision")
    if collision is not None:
        tables.append(
            Table(
                "Energy balance of the collision (§11)",
                ("quantity", "value"),
                (
                    ("kinetic energy before the impact", v(collision.initial_energy, "energy")),
                    (
                        "kinetic energy just after (impact analysis)",
                        v(collision.post_impact_energy, "energy"),
                    ),
                    (
                        "dissipated in the impact (deformation)",
                        v(collision.deformation_energy, "energy"),
                    ),
                    ("energy used up on the run-outs", v(collision.runout_energy, "energy")),
                    (
                        "dissipated in the impact, from the run-outs",
                        v(collision.deformation_energy_from_runout, "energy"),
                    ),
                ),
            )
        )

    def draw_energy(units: str):
        from crashrecon.plots.runout import energy_balance

        return energy_balance(
            names, [r.impact_energy for r in runs], [b.work for b in bals], units
        )

    def draw_speed(units: str):
        from crashrecon.plots.runout import speed_distance

        curves = []
        for r in runs:
            segs = [_mean_segment(s) for s in r.segments]
            v0 = float(np.mean(r.initial_speed))
            tr = runout.integrate_runout(v0, float(np.mean(r.work_mass)), segs)
            bounds = np.cumsum([float(s.length) for s in segs])[:-1]
            curves.append((r.name, tr, bounds))
        return speed_distance(curves, units)

    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or f"Run-out energy balance of {', '.join(names)}",
        result=res,
        tables=tuple(tables),
        checks=checks,
        warnings=tuple(warnings),
        method=METHOD,
        assumptions=ASSUMPTIONS,
        references=REFERENCES,
        figures=(
            FigureSpec(
                "energy-balance", "Impact energy beside the work of each resistance", draw_energy
            ),
            FigureSpec("speed-distance", "Speed against distance on the run-out", draw_speed),
        ),
    )


def _segment_warnings(
    name: str, r: VehicleRunout, segs: tuple[runout.PathSegment, ...]
) -> list[str]:
    """A segment whose friction does no work; rolling inputs that locked wheels ignore."""
    out = []
    for j, (spec, seg) in enumerate(zip(r.segments, segs, strict=True)):
        what = f"{name}: segment {j + 1}" + (f" ({spec.label})" if spec.label else "")
        lam = np.asarray(seg.locked_fraction)
        idle = (lam == 0) & (np.sin(seg.slip_angle) == 0) & (np.asarray(seg.rotation_arc) == 0)
        given = spec.friction is None or np.any(np.asarray(spec.friction) > 0)
        if given and np.any(idle):
            out.append(
                f"{what}: the friction does no work there (locked_fraction 0, slip_angle 0, "
                "no yaw): only rolling resistance, grade, kerbs and drag slow the vehicle; "
                "give locked_fraction 1 if the tyres slid, or the slip_angle"
            )
        rolling_inputs = spec.rolling_distance is not None or np.any(
            np.asarray(spec.rolling_resistance) > 0
        )
        if "locked_fraction" not in spec.model_fields_set and rolling_inputs:
            out.append(
                f"{what}: locked_fraction not given, so 1 (every tyre sliding, as in "
                "skid_to_stop): its rolling resistance and the split along and across the "
                "wheels do no work; give locked_fraction: 0 for free-rolling wheels (§12)"
            )
    return out


MODEL_NAMES = {
    "coupled": "coupled (3-DOF slide)",
    "additive_paper": "additive (paper §12)",
}


def _other(b: VehicleBalance) -> ModelRunout | None:
    return b.coupled if b.coupled is not None else b.additive_paper


def _model_table(model: str, compared: list[tuple[VehicleBalance, _Run]]) -> Table:
    """Rotation work and speed under both rotation work models, with the difference."""
    other = "additive_paper" if model == "coupled" else "coupled"
    rows: list[tuple] = []

    def pair(label: str, kind: str, chosen, alternative):
        for b, r in compared:
            a, c = chosen(b), alternative(_other(b))
            coupled, additive = (a, c) if model == "coupled" else (c, a)
            rows.append(
                (
                    f"{r.name}: {label}",
                    v(coupled, kind),
                    v(additive, kind),
                    v(coupled - additive, kind),
                )
            )

    pair("rotation work", "energy", lambda b: b.work.rotation, lambda o: o.work.rotation)
    pair("total work", "energy", lambda b: b.work.total, lambda o: o.work.total)
    pair(
        "speed just after the impact from the run-out",
        "speed",
        lambda b: b.speed_from_runout,
        lambda o: o.speed_from_runout,
    )
    for b, r in compared:
        c = b.coupled_slide
        rows.append(
            (
                f"{r.name}: sliding distance of the yawing part (S | L + r̄|Δψ|)",
                v(c.sliding_distance, "length"),
                v(c.additive_distance, "length"),
                v(c.sliding_distance - c.additive_distance, "length"),
            )
        )
    return Table(
        f"Rotation work: coupled model against the paper's additive §12 estimate "
        f"(this analysis uses {MODEL_NAMES[model]}; not used: {MODEL_NAMES[other]})",
        ("quantity", MODEL_NAMES["coupled"], MODEL_NAMES["additive_paper"], "coupled − additive"),
        tuple(rows),
    )


# --------------------------------------------------------------------------- skid to stop
class SkidToStopSpec(AnalysisSpec):
    """Speed at the start of skid marks: sqrt(v_e² + 2 g s (f cos θ + sin θ))."""

    type: Literal["skid_to_stop"]
    distance: Quantity(
        "length", ge=0.0, description="Length of the skid marks (the c.g. path while sliding), m."
    )
    drag_factor: (
        Quantity(
            "dimensionless",
            ge=0.0,
            plausible="tyre_friction",
            description="Drag factor f: the deceleration over g on the level (instead of friction and its companions).",
        )
        | None
    ) = None
    friction: (
        Quantity(
            "dimensionless",
            ge=0.0,
            plausible="tyre_friction",
            description="Sliding friction coefficient μ of the tyres (with rolling_resistance, slip_angle, locked_fraction).",
        )
        | None
    ) = None
    rolling_resistance: Quantity(
        "dimensionless",
        ge=0.0,
        plausible="rolling_resistance",
        description="Rolling-resistance coefficient of the wheels that are not locked, force per weight.",
    ) = 0.0
    slip_angle: Quantity(
        "angle",
        description="Angle between the path and the vehicle's axis while skidding (unsigned; 0° straight).",
    ) = 0.0
    locked_fraction: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        description="Share of the weight on locked wheels, 0 to 1 (1: all wheels locked, the default).",
    ) = 1.0
    grade: Quantity(
        "dimensionless",
        plausible="grade",
        description="Grade, rise over run in the direction of travel (positive uphill).",
    ) = 0.0
    end_speed: Quantity(
        "speed",
        ge=0.0,
        description="Speed where the marks end (0: the vehicle stopped there; > 0: it struck something).",
    ) = 0.0

    @model_validator(mode="after")
    def _one_drag(self):
        if (self.drag_factor is None) == (self.friction is None):
            raise ValueError(
                "give drag_factor, or friction (with rolling_resistance, slip_angle, locked_fraction)"
            )
        return self


@dataclasses.dataclass(frozen=True)
class SkidToStop(ByName, Result):
    """Speed at the start of the skid marks (m/s) and the drag factor used (over g)."""

    field_kinds = MappingProxyType({"speed": "speed", "drag_factor": "dimensionless"})

    speed: Any
    drag_factor: Any


@register_analysis("skid_to_stop", SkidToStopSpec, "Speed at the start of skid marks (§11)")
class SkidToStopAdapter(Adapter):
    def inputs(self, spec: SkidToStopSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        drag = ("drag_factor",) if spec.drag_factor is not None else _DRAG_PARTS
        for f in ("distance", *drag, "grade", "end_speed"):
            x.read(f, getattr(spec, f), f"{p}.{f}")
        return x

    def compute(self, x: CoreInputs) -> SkidToStop:
        if "drag_factor" in x:
            f = x.drag_factor
        else:
            f = runout.effective_drag_factor(*(x[k] for k in _DRAG_PARTS))
        return SkidToStop(runout.skid_speed(x.distance, f, x.grade, x.end_speed), f)

    def checks(
        self, spec: SkidToStopSpec, case: Case, x: CoreInputs, r: SkidToStop
    ) -> tuple[Check, ...]:
        back = runout.skid_distance(r.speed, r.drag_factor, x.grade, x.end_speed)
        return (
            Check(
                "skid distance from that speed reproduces the marks",
                np.abs(back - x.distance) <= 1e-12 + 1e-9 * np.abs(x.distance),  # per draw
                v(back, "length"),
                v(x.distance, "length"),
                "1e-9 relative + 1e-12 m",
            ),
        )

    def present(
        self, spec: SkidToStopSpec, case: Case, x: CoreInputs, r: SkidToStop
    ) -> AnalysisOutput:
        f = r.drag_factor
        small = np.sqrt(x.end_speed**2 + 2 * STANDARD_GRAVITY * x.distance * (f + x.grade))
        table = Table(
            "Skid to stop",
            ("quantity", "value"),
            (
                ("skid length", v(x.distance, "length")),
                ("drag factor f", v(f)),
                ("grade (rise over run)", v(x.grade)),
                ("speed where the marks end", v(x.end_speed, "speed")),
                ("speed at the start of the marks", v(r.speed, "speed")),
                ("small-grade form sqrt(2 g s (f ± G))", v(small, "speed")),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or "Speed from skid marks",
            result=r,
            tables=(table,),
            checks=self.checks(spec, case, x, r),
            method="$$ v = sqrt(v_e² + 2 g s (f cos θ + sin θ)),  tan θ = grade\n"
            "with the drag factor of a partly braked, sideslipping vehicle\n"
            "$$ f = λ μ + (1 − λ)(μ |sin β| + μ_r |cos β|)",
            assumptions=(
                "Constant drag factor over the skid; the grade is rise over run along the marks.",
            ),
            references=REFERENCES,
        )


#: The inputs of the drag factor of a partly braked, sideslipping vehicle, in the order
#: of :func:`~crashrecon.core.runout.effective_drag_factor`.
_DRAG_PARTS = ("friction", "rolling_resistance", "slip_angle", "locked_fraction")

__all__ = ["RunoutEnergyBalanceSpec", "SkidToStopSpec"]
