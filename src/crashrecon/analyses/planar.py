"""Case-file analysis of planar impacts with rotation (paper §9–10; Kudlich–Slibar), in
the three steps of :mod:`crashrecon.adapter`: inputs (masses, yaw inertias, states at
first contact, impact point and contact direction, restitution and friction, in SI),
the core call (:func:`crashrecon.core.planar.impact`, or
:func:`crashrecon.core.planar_paper.impact_paper`), and the presentation of its
result."""

from __future__ import annotations

import dataclasses
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Discriminator, Field, Tag, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import flag_cell, pair_vector, read_yaw_inertia, v, yaw_inertia
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import _threads, planar, planar_paper
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.distributions import DISTRIBUTIONS
from crashrecon.errors import CaseFileError, InputError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §9–10 (right-angle and oblique collisions, Figs. 10–12) and §11–12.",
    "Kudlich, H. (1966), Beitrag zur Mechanik des Kraftfahrzeug-Verkehrsunfalls, TU Wien; "
    "Slibar — full and sliding impact.",
    "Steffan, H., Moser, A. (1996), The Collision and Trajectory Models of PC-CRASH, SAE 960886.",
    "Brach, R. M. (1983), Analysis of Planar Vehicle Collisions Using Equations of Impulse "
    "and Momentum, Accid. Anal. Prev. 15(1) — critical impulse ratio.",
    "Carpenter, N. J., Welcher, J. B. (2019), SAE 2019-01-0422 — restitution on the "
    "compression impulse, sliding impact.",
    "SAE J224, Collision Deformation Classification (PDOF clock).",
    "Brach, R. M. (1991), Mechanical Impact Dynamics: Rigid Body Collisions, Wiley; Brach, "
    "R. M., Brach, R. M. (2011), Vehicle Accident Analysis and Reconstruction Methods, SAE — "
    "restitution model with impulse ratio, critical ratio μ₀(e), tangential restitution.",
)
ASSUMPTIONS = (
    "Two rigid bodies in the ground plane meet at one impact point; the impact is "
    "infinitely short, so the bodies do not move during it.",
    "Tyre and other external forces are negligible against the impact force during the "
    "impact (checked afterwards: tyre-impulse ratio).",
    "Full impact: at maximum compression both impact points have one common velocity; "
    "where that needs |P_t| > μ P_n the impact slides with P_t = ±μ P_n.",
    "Restitution (Poisson, as in Kudlich–Slibar): the restitution impulse is k times the "
    "compression impulse, in the same direction (restitution_model: brach instead fixes "
    "the normal separation speed and the tangential one at separation, Brach's model).",
)
METHOD = """Relative velocity of the impact points, w = v_C1 − v_C2, changes linearly with the impulse P on vehicle 2:
$$ w(P) = w − K P,  K = (1/m_1 + 1/m_2) I + Σ_i (ẑ×r_i)(ẑ×r_i)ᵀ / J_i
Full impact (common velocity at maximum compression):
$$ P_c = K⁻¹ w,  μ_c = P_tc / P_nc  (Kudlich–Slibar's critical impulse ratio; Brach's μ₀ only for k = 0)
Sliding impact where |μ_c| > μ:
$$ P_tc = μ' P_nc,  μ' = clip(μ_c, −μ, μ),  P_nc = w_n / (K_nn + K_nt μ')
Restitution and the velocities after the impact:
$$ P = (1 + k) P_c,  v_1' = v_1 − P/m_1,  ω_1' = ω_1 − (r_1 × P)/J_1,  v_2' = v_2 + P/m_2,  ω_2' = ω_2 + (r_2 × P)/J_2
Energy dissipated, split into normal (deformation) and tangential (friction) work:
$$ E = P_n (w_n + w_n')/2 + P_t (w_t + w_t')/2"""
METHOD_BRACH = """Brach's model: the normal restitution e and the impulse ratio μ = P_t/P_n hold through the whole impact:
$$ P_n = (1 + e) w_n / (K_nn + K_nt μ),  P_t = μ P_n,  w_n' = −e w_n
Critical impulse ratio (the tangential relative velocity at separation is −e_t w_t; e_t = 0: arrested):
$$ μ₀ = [(1 + e_t) K_nn w_t − (1 + e) K_nt w_n] / [(1 + e) K_tt w_n − (1 + e_t) K_nt w_t]
μ = μ₀ unless given (a number, or a fraction of μ₀), bounded by the friction coefficient |μ| ≤ μ_f."""
METHOD_GIVEN_RATIO = """Impulse ratio given (a number, or a fraction of the model's critical ratio), bounded by the friction coefficient:
$$ P_n = (1 + k) w_n / (K_nn + K_nt μ),  P_t = μ P_n"""
METHOD_PAPER = """The paper's procedure (§9–10): assume the direction e of the impulse; shift it along its line to where it crosses each vehicle's longitudinal axis; its component across the axis acts with the lever arm p (vehicle 1) or q (vehicle 2):
$$ p = (r_1 × e)/(h_1 × e),  J_1 Δω_1 = −p (h_1 × P),  J_2 Δω_2 = q (h_2 × P)
"Complete impact": the impact points share one velocity at maximum compression (2×2 linear system for P_c); P = (1 + k) P_c. Set e to the direction of P and repeat until consistent; the fixed point is the full impact."""


class PlanarState(StrictModel):
    """Position and motion of a vehicle at first contact (global frame, ISO 8855)."""

    position: tuple[Quantity("length"), Quantity("length")] = Field(
        description="Position [x, y] of the c.g. at first contact in the global frame (ISO 8855 ground axes), m."
    )
    heading: Quantity(
        "angle",
        description="Direction of the vehicle's x axis (forward) at first contact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg).",
    )
    speed: Quantity("speed", ge=0.0, description="Speed of the c.g. at first contact.")
    course: (
        Quantity(
            "angle",
            description="Direction of the c.g. velocity at first contact, counter-clockwise from the global x axis (ISO 8855, z up; see docs/figures/planar-conventions.svg); default the heading (no sideslip).",
        )
        | None
    ) = None
    yaw_rate: Quantity(
        "angular_velocity",
        description="Yaw rate at first contact, positive counter-clockwise (seen from above).",
    ) = 0.0


class ImpulseRatioOfCritical(StrictModel):
    """An impulse ratio given as a fraction of the restitution model's critical ratio."""

    of_critical: Quantity("dimensionless", ge=0.0) = Field(
        description="fraction (>= 0) of the model's critical impulse ratio P_t/P_n (e.g. "
        "0.85); the sign is the critical ratio's; bounded by friction"
    )


class PolarImpactPoint(StrictModel):
    """Brach's impact point: distance and direction from a vehicle's c.g. in its body frame."""

    d: Quantity("length", ge=0.0) = Field(
        description="distance from the c.g. of the vehicle named in impact_point_frame to "
        "the impact point, m"
    )
    phi: Quantity("angle") = Field(
        description="direction from the c.g. to the impact point, counter-clockwise from the "
        "vehicle's forward x axis seen from above (ISO 8855, y left); an angle in the SAE "
        "J670 sense (y right, clockwise) is its negative"
    )


def _impulse_ratio_form(value: Any) -> str:
    """Which form of ``impulse_ratio`` a value is: a fraction of the critical one, or a number."""
    if isinstance(value, ImpulseRatioOfCritical):
        return "fraction"
    if isinstance(value, dict) and not any(key in DISTRIBUTIONS for key in value):
        return "fraction"  # its errors then name the keys of {of_critical: …}
    return "number"  # a number, a string with a unit, or a distribution


#: Frames in which the impact point and the contact direction may be given.
FRAMES = ("global", "vehicle_1", "vehicle_2")


class PlanarImpactSpec(AnalysisSpec):
    """Forward planar impact: positions and motions at contact → everything after."""

    vehicle_fields = ("vehicle_1", "vehicle_2")
    type: Literal["planar_impact"]
    vehicle_1: str = Field(
        description="Name of vehicle 1 (in vehicles:); the impulse is the one vehicle 1 exerts on vehicle 2."
    )
    vehicle_2: str | None = Field(None, description="Name of vehicle 2; omit it with wall: true.")
    wall: bool = Field(
        False,
        description="true: vehicle 1 strikes a fixed obstacle (infinite mass and yaw inertia, at rest) instead of vehicle_2.",
    )
    state_1: PlanarState = Field(
        description="Position and motion of vehicle 1 at first contact (see PlanarState)."
    )
    state_2: PlanarState | None = Field(
        None, description="Position and motion of vehicle 2 at first contact (see PlanarState)."
    )
    impact_point: tuple[Quantity("length"), Quantity("length")] | PolarImpactPoint = Field(
        description="impact point C: (x, y) in impact_point_frame, m (global: ISO 8855 "
        "ground axes; a vehicle frame: origin its c.g., x forward, y left), or Brach's "
        "{d, phi} in a vehicle frame"
    )
    impact_point_frame: Literal["global", "vehicle_1", "vehicle_2"] = Field(
        "global",
        description="frame of impact_point, contact_plane and contact_normal: global, or the "
        "body frame of vehicle_1 / vehicle_2 at first contact (x forward, y left, angles "
        "counter-clockwise from its heading)",
    )
    contact_plane: Quantity("angle") | None = Field(
        None,
        description="direction of the contact plane's tangent, counter-clockwise from the x "
        "axis of impact_point_frame (modulo 180°); or give contact_normal",
    )
    contact_normal: Quantity("angle") | None = Field(
        None,
        description="direction of the contact normal, counter-clockwise from the x axis of "
        "impact_point_frame (modulo 180°: it is oriented from vehicle 1 into vehicle 2); "
        "or give contact_plane",
    )
    restitution: Quantity("dimensionless", ge=0.0, le=1.0, plausible="restitution") = Field(
        0.0,
        description="coefficient of restitution k (Brach's e) in [0, 1]: normal separation "
        "speed over normal closing speed at the impact point",
    )
    friction: Quantity("dimensionless", ge=0.0, plausible="contact_friction") | None = Field(
        None,
        description="inter-vehicle friction coefficient: the Coulomb bound of the impulse "
        "ratio's magnitude, P_t/P_n in [−friction, friction] (default unbounded)",
    )
    restitution_model: Literal["kudlich_slibar", "brach"] = Field(
        "kudlich_slibar",
        description="kudlich_slibar: the critical impulse is the full impact, w' = −k w; "
        "brach: w'_n = −e w_n and w'_t = −e_t w_t (Brach's critical ratio μ₀(e))",
    )
    tangential_restitution: Quantity("dimensionless", ge=-1.0, le=1.0) | None = Field(
        None,
        description="Brach's tangential restitution e_t in [−1, 1] (restitution_model brach; "
        "default 0, the tangential relative motion arrested at separation)",
    )
    impulse_ratio: (
        Annotated[
            Annotated[ImpulseRatioOfCritical, Tag("fraction")]
            | Annotated[Quantity("dimensionless"), Tag("number")],
            Discriminator(_impulse_ratio_form),
        ]
        | None
    ) = Field(
        None,
        description="impulse ratio μ = P_t/P_n instead of the critical one: a signed number "
        "(sign of P_t on vehicle 2 along the tangent, the normal turned 90° counter-"
        "clockwise), or {of_critical: fraction}; bounded by friction",
    )
    method: Literal["kudlich_slibar", "paper"] = Field(
        "kudlich_slibar",
        description="kudlich_slibar: the impulse from the impact-point velocities (closed form); paper: the source paper's §9-10 procedure with an assumed, iterated impulse direction.",
    )
    assumed_direction: (
        Literal["through_cg2", "through_cg1", "relative_velocity"] | Quantity("angle") | None
    ) = Field(
        None,
        description="method: paper only: the first assumed direction of the impulse on "
        "vehicle 2, an angle counter-clockwise from the global x axis (ISO 8855; see "
        "docs/figures/planar-conventions.svg), or through_cg2 / through_cg1 (its line through "
        "that c.g.) or relative_velocity",
    )
    iterate: bool = Field(
        True,
        description="method: paper: correct the assumed direction until it agrees with the computed impulse (false: one pass, as printed in the paper).",
    )
    impact_duration: Quantity(
        "time",
        gt=0.0,
        description="Duration of the contact, s, for the check that the tyre forces are small against the impulse (μ_tyre m g Δt / |P|).",
    ) = 0.1
    tyre_friction: Quantity(
        "dimensionless",
        ge=0.0,
        plausible="tyre_friction",
        description="Tyre-road friction for that check only (the impact itself ignores tyre forces).",
    ) = 0.8

    @model_validator(mode="after")
    def _consistent(self):
        if self.wall and (self.vehicle_2 is not None or self.state_2 is not None):
            raise ValueError("give vehicle_2 and state_2, or wall: true, not both")
        if not self.wall and (self.vehicle_2 is None or self.state_2 is None):
            raise ValueError("vehicle_2 and state_2 are needed (or wall: true for an obstacle)")
        if (self.contact_plane is None) == (self.contact_normal is None):
            raise ValueError(
                "give the contact by contact_plane (its tangent's direction) or by "
                "contact_normal (the normal's direction), one of them"
                + (", not both" if self.contact_plane is not None else "")
            )
        if self.wall and self.impact_point_frame == "vehicle_2":
            raise ValueError("impact_point_frame: vehicle_2 needs a vehicle 2 (not wall: true)")
        if isinstance(self.impact_point, PolarImpactPoint) and self.impact_point_frame == "global":
            raise ValueError(
                "impact_point {d, phi} is given from a vehicle's c.g.: set impact_point_frame "
                "to vehicle_1 or vehicle_2"
            )
        if self.tangential_restitution is not None and self.restitution_model != "brach":
            raise ValueError("tangential_restitution applies to restitution_model: brach only")
        if self.method == "paper":
            if self.assumed_direction is None:
                raise ValueError("method: paper needs assumed_direction (an angle or a keyword)")
            if self.friction is not None:
                raise ValueError("method: paper is a full impact; friction does not apply")
            if self.restitution_model != "kudlich_slibar" or self.impulse_ratio is not None:
                raise ValueError(
                    "method: paper is the paper's full impact; restitution_model and "
                    "impulse_ratio apply to method: kudlich_slibar"
                )
        elif self.assumed_direction is not None:
            raise ValueError("assumed_direction applies to method: paper only")
        return self

    def label_2(self) -> str:
        return "wall" if self.wall else str(self.vehicle_2)


def _read_vehicle(x: CoreInputs, i: int, spec: PlanarImpactSpec, case: Case) -> None:
    """Step (a) for vehicle ``i``: its mass, yaw inertia (or radius of gyration) and
    its ``state_i`` at first contact, each with its case-file path."""
    name = spec.vehicle_1 if i == 1 else spec.vehicle_2
    state = spec.state_1 if i == 1 else spec.state_2
    if name is None or state is None:  # the validator already refuses this
        raise CaseFileError("vehicle_2 and state_2 are needed", location=spec.name)
    veh = case.vehicle(name, location=f"vehicle_{i}")
    p = f"analyses.{spec.name}.state_{i}"
    x.read(f"m{i}", veh.mass, f"vehicles.{name}.mass")
    x.read(f"x{i}", state.position[0], f"{p}.position[0]")
    x.read(f"y{i}", state.position[1], f"{p}.position[1]")
    x.read(f"heading{i}", state.heading, f"{p}.heading")
    x.read(f"speed{i}", state.speed, f"{p}.speed")
    if state.course is not None:
        x.read(f"course{i}", state.course, f"{p}.course")
    x.read(f"yaw_rate{i}", state.yaw_rate, f"{p}.yaw_rate")
    read_yaw_inertia(x, i, veh, name)


def _body(x: CoreInputs, i: int) -> planar.PlanarBody:
    """Step (b): the :class:`~crashrecon.core.planar.PlanarBody` of vehicle ``i``."""
    m, speed = x[f"m{i}"], x[f"speed{i}"]
    with np.errstate(over="ignore", invalid="ignore"):
        energy = np.asarray(0.5 * m * np.square(speed), float)
    # energy >= 0, so it is finite everywhere if its maximum is (NaN makes it NaN).
    bad = np.zeros(()) if energy.size and energy.max() < np.inf else ~np.isfinite(energy)
    if np.any(bad):  # the impact would print inf and nan as results
        raise InputError(
            f"state_{i}.speed",
            f"{float(np.broadcast_to(np.asarray(speed, float), bad.shape)[bad].flat[0]):g} m/s",
            reason="is too large: the kinetic energy overflows; check the value and its unit",
            mask=bad if bad.ndim else None,
        )
    return planar.PlanarBody.from_speed(
        m,
        yaw_inertia(x, i),
        pair_vector((x[f"x{i}"], x[f"y{i}"])),
        x[f"heading{i}"],
        speed,
        x.get(f"course{i}"),
        x[f"yaw_rate{i}"],
    )


def bodies(x: CoreInputs) -> tuple[planar.PlanarBody, planar.PlanarBody]:
    """Step (b): the two :class:`~crashrecon.core.planar.PlanarBody` of the inputs (SI)."""
    b1 = _body(x, 1)
    if x.wall:
        return b1, planar.PlanarBody.obstacle()
    return b1, _body(x, 2)


def frame_of(x: CoreInputs) -> tuple[Any, Any] | None:
    """Origin (c.g.) and heading of the vehicle frame the impact point is given in.

    ``None`` for the global frame. SI values (arrays in a Monte-Carlo run).
    """
    if x.frame == "global":
        return None
    i = 1 if x.frame == "vehicle_1" else 2
    return pair_vector((x[f"x{i}"], x[f"y{i}"])), x[f"heading{i}"]


def _read_geometry(x: CoreInputs, spec: PlanarImpactSpec) -> None:
    """Step (a) for the impact point, its frame and the contact direction."""
    p = f"analyses.{spec.name}"
    if spec.wall and spec.impact_point_frame == "vehicle_2":  # the validator refuses this
        raise CaseFileError("vehicle_2 has no state_2", location=f"{spec.name}.impact_point_frame")
    x.read("frame", spec.impact_point_frame)
    point = spec.impact_point
    if isinstance(point, PolarImpactPoint):
        x.read("point_d", point.d, f"{p}.impact_point.d")
        x.read("point_phi", point.phi, f"{p}.impact_point.phi")
    else:
        x.read("point_x", point[0], f"{p}.impact_point[0]")
        x.read("point_y", point[1], f"{p}.impact_point[1]")
    if spec.contact_normal is None:
        x.read("contact_plane", spec.contact_plane, f"{p}.contact_plane")
    else:
        x.read("contact_normal", spec.contact_normal, f"{p}.contact_normal")


def impact_geometry(x: CoreInputs) -> tuple[np.ndarray, Any]:
    """Step (b): global impact point ``C``, m, and contact-plane (tangent) angle, rad.

    A body-frame point ``(x, y)`` or Brach's ``(d, φ)`` is turned by the vehicle's
    heading ``h`` and moved to its c.g.: ``C = x_cg + R(h) (x, y)``; a direction in
    the body frame is ``h`` plus its angle; the tangent is the normal turned by 90°.
    """
    if "point_d" in x:
        d, phi = x.point_d, x.point_phi
        local = pair_vector((d * np.cos(phi), d * np.sin(phi)))
    else:
        local = pair_vector((x.point_x, x.point_y))
    angle = x.contact_plane if "contact_plane" in x else x.contact_normal - np.pi / 2
    frame = frame_of(x)
    if frame is None:
        return local, angle
    origin, heading = frame
    ch, sh = np.cos(heading), np.sin(heading)
    lx, ly = local[..., 0], local[..., 1]
    c = origin + pair_vector((ch * lx - sh * ly, sh * lx + ch * ly))
    return c, angle + heading


def impulse_ratio_inputs(x: CoreInputs) -> dict[str, Any]:
    """The impulse-ratio keywords of :func:`crashrecon.core.planar.impact` from the inputs."""
    for key in ("impulse_ratio", "impulse_ratio_of_critical"):
        if key in x:
            return {key: x[key]}
    return {}


def whole_cell(count: Any) -> Any:
    """An integer-valued table cell (a count, a clock hour): an int, or draws as a Value."""
    if np.ndim(count) == 0:
        return int(count)
    return v(np.asarray(count, dtype=float))


def _direction(vec: np.ndarray) -> np.ndarray:
    return np.arctan2(vec[..., 1], vec[..., 0])


def _directions(r: planar.PlanarImpact) -> dict[tuple[str, str], np.ndarray]:
    """The directions the tables show, keyed by (vehicle or "", field).

    Over Monte-Carlo arrays each is an ``arctan2`` over all samples (a few ms):
    they run as separate tasks on the core's threads (same values as serially).
    """
    vectors = {("", "impulse"): r.impulse}
    for p, veh in (("1", r.vehicle1), ("2", r.vehicle2)):
        if veh is not None:
            for f in ("velocity_before", "velocity_after", "delta_v"):
                vectors[p, f] = getattr(veh, f)
    keys = list(vectors)
    if max(np.size(a) for a in vectors.values()) < 100_000:
        return {key: _direction(vectors[key]) for key in keys}
    done = _threads.block_map(lambda i: _direction(vectors[keys[i]]), len(keys))
    out = {}
    for key, outcome in zip(keys, done, strict=True):
        ok, value = outcome  # type: ignore[misc]
        if not ok:
            raise value
        out[key] = value
    return out


def vehicle_rows(
    r: planar.PlanarImpact, directions: dict[tuple[str, str], np.ndarray] | None = None
) -> tuple[tuple[Any, ...], ...]:
    """Per-vehicle table rows (vehicle 2 column empty for an obstacle)."""
    a, b = r.vehicle1, r.vehicle2
    dirs = _directions(r) if directions is None else directions

    def cells(get, kind):
        return (v(get(a), kind), None if b is None else v(get(b), kind))

    def direction(f):
        return (
            v(dirs["1", f], "angle"),
            None if b is None else v(dirs["2", f], "angle"),
        )

    return (
        ("speed before", *cells(lambda x: x.speed_before, "speed")),
        ("direction of travel before", *direction("velocity_before")),
        ("yaw rate before", *cells(lambda x: x.yaw_rate_before, "angular_velocity")),
        ("speed after", *cells(lambda x: x.speed_after, "speed")),
        ("direction of travel after", *direction("velocity_after")),
        ("yaw rate after", *cells(lambda x: x.yaw_rate_after, "angular_velocity")),
        ("ΔV", *cells(lambda x: x.delta_v_magnitude, "speed")),
        ("ΔV direction", *direction("delta_v")),
        ("Δ yaw rate", *cells(lambda x: x.delta_yaw_rate, "angular_velocity")),
        ("PDOF (clockwise from the front)", *cells(lambda x: x.pdof, "angle")),
        (
            "PDOF clock (SAE J224)",
            whole_cell(a.pdof_clock),
            None if b is None else whole_cell(b.pdof_clock),
        ),
        ("moment arm of the impulse", *cells(lambda x: x.moment_arm, "length")),
        ("kinetic energy before", *cells(lambda x: x.kinetic_energy_before, "energy")),
        ("kinetic energy after", *cells(lambda x: x.kinetic_energy_after, "energy")),
    )


#: Label of each restitution model's own critical impulse ratio.
CRITICAL_RATIO_LABELS = {
    "kudlich_slibar": "critical impulse ratio P_t/P_n of the full impact (Kudlich–Slibar, "
    "w' = −k w)",
    "brach": "critical impulse ratio μ₀ (Brach, w'_t = −e_t w_t)",
    "paper": "impulse ratio P_t/P_n of the full impact (the paper's procedure)",
}


def impact_rows(
    r: planar.PlanarImpact,
    directions: dict[tuple[str, str], np.ndarray] | None = None,
    spec: PlanarImpactSpec | None = None,
) -> tuple[tuple[Any, ...], ...]:
    impulse_direction = _direction(r.impulse) if directions is None else directions["", "impulse"]
    model = "kudlich_slibar" if spec is None else spec.restitution_model
    if spec is not None and spec.method == "paper":
        model = "paper"
    given = None if spec is None else spec.impulse_ratio
    if isinstance(given, ImpulseRatioOfCritical):
        ratio_label = "impulse ratio P_t/P_n (the given fraction of the critical one)"
    elif given is not None:
        ratio_label = "impulse ratio P_t/P_n (given)"
    else:
        ratio_label = "impulse ratio P_t/P_n"
    model_rows: tuple[tuple[Any, ...], ...] = ()
    if model == "brach":
        e_t = spec.tangential_restitution if spec is not None else None
        model_rows = (
            ("restitution model", "Brach"),
            ("tangential restitution e_t", v(0.0 if e_t is None else e_t)),
        )
    elif model == "kudlich_slibar" and spec is not None:
        model_rows = (("restitution model", "Kudlich–Slibar"),)
    return (
        ("normal closing speed at the impact point", v(r.closing_speed, "speed")),
        ("impulse on vehicle 2 |P|", v(r.impulse_magnitude, "impulse")),
        ("direction of the impulse on vehicle 2", v(impulse_direction, "angle")),
        ("normal impulse P_n", v(r.normal_impulse, "impulse")),
        ("tangential impulse P_t", v(r.tangential_impulse, "impulse")),
        (ratio_label, v(r.impulse_ratio)),
        (CRITICAL_RATIO_LABELS[model], v(r.critical_impulse_ratio)),
        ("sliding impact (no: full impact)", flag_cell(r.sliding)),
        *model_rows,
        ("restitution k", v(r.restitution)),
        ("kinetic energy before", v(r.energy_before, "energy")),
        ("kinetic energy at maximum compression", v(r.energy_at_max_compression, "energy")),
        ("kinetic energy after", v(r.energy_after, "energy")),
        ("energy dissipated", v(r.energy_loss, "energy")),
        ("  normal part (deformation)", v(r.energy_loss_normal, "energy")),
        ("  tangential part (friction)", v(r.energy_loss_tangential, "energy")),
    )


def conservation_checks(
    x: CoreInputs, r: planar.PlanarImpact, spec: PlanarImpactSpec
) -> list[Check]:
    """Momentum, angular momentum and energy checks of a planar result."""
    # |v| before is the vehicle's speed_before (the same sqrt(v_x² + v_y²) as
    # np.linalg.norm); the other norms are written out the same way.
    p_scale = np.asarray(x.m1, float) * r.vehicle1.speed_before + 1.0
    if not x.wall and r.vehicle2 is not None:
        p_scale = p_scale + np.asarray(x.m2, float) * r.vehicle2.speed_before
    lin = _norm(r.linear_momentum_residual)
    point = r.impact_point
    reach = max(float(np.max(point)), -float(np.min(point))) + 10.0  # max |C|
    ang = np.abs(r.angular_momentum_residual)
    tolerance = 1e-9 * p_scale
    checks = [
        Check(
            "linear momentum conserved",
            bool(np.all(lin <= tolerance)),
            v(lin, "impulse"),
            v(0.0 * lin, "impulse"),
            "1e-9 of the momentum",
            "Σ m (v' − v) (plus the impulse taken up by an obstacle)",
            residual=True,
        ),
        Check(
            "angular momentum about the origin conserved",
            bool(np.all(ang <= tolerance * reach)),
            v(ang, "angular_impulse"),
            v(0.0 * ang, "angular_impulse"),
            "1e-9 of momentum × distance",
            "Σ [J (ω' − ω) + m x × (v' − v)]; non-zero means the moments used are not r × P",
            residual=True,
        ),
        Check(
            "energy not created",
            np.asarray(r.energy_loss >= -1e-9 * r.energy_before),  # per draw
            v(r.energy_loss, "energy"),
            v(0.0 * r.energy_loss, "energy"),
            "dissipated >= −1e-9 of the energy before",
        ),
    ]
    sliding = np.asarray(r.sliding)
    if spec.restitution_model == "brach" and spec.impulse_ratio is None:
        if not np.all(sliding):
            checks.append(_brach_tangential_check(x, r, sliding))
    elif spec.impulse_ratio is not None:
        pass  # a given ratio: no sticking condition to check
    elif not np.all(sliding):
        stick = ~sliding
        wc = _norm(r.relative_velocity_at_max_compression)
        w0 = _norm(r.relative_velocity_before)
        checks.append(
            Check(
                "full impact: common velocity of the impact points at maximum compression",
                np.asarray((wc <= 1e-9 * w0) | sliding),  # per draw
                v(np.where(stick, wc, 0.0), "speed"),
                v(0.0 * wc, "speed"),
                "1e-9 of the approach speed",
                residual=True,
            )
        )
    return checks


def _brach_tangential_check(x: CoreInputs, r: planar.PlanarImpact, sliding: np.ndarray) -> Check:
    """Brach's critical impulse: w'_t = −e_t w_t where friction does not limit it."""
    e_t = 0.0 if x.tangential_restitution is None else x.tangential_restitution
    t = r.tangent
    after = np.sum(r.relative_velocity_after * t, axis=-1)
    wanted = -np.asarray(e_t) * np.sum(r.relative_velocity_before * t, axis=-1)
    error = np.where(sliding, 0.0, np.abs(after - wanted))
    w0 = _norm(r.relative_velocity_before)
    return Check(
        "critical impulse: tangential relative velocity at separation −e_t w_t (Brach)",
        bool(np.all(error <= 1e-9 * w0)),
        v(np.where(sliding, wanted, after), "speed"),
        v(wanted, "speed"),
        "1e-9 of the approach speed",
        "where the friction coefficient does not limit the impulse ratio",
    )


def _norm(vec: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(vec, axis=-1)`` of an ``(..., 2)`` array, bit for bit, faster."""
    x, y = vec[..., 0], vec[..., 1]
    return np.sqrt(x * x + y * y)


def _tyre_impulse_ratio(x: CoreInputs, r: planar.PlanarImpact) -> Any:
    """The larger tyre-impulse ratio μ_tyre m g Δt / |P| of the two vehicles."""
    # The tyre-impulse ratios of planar.check_impulsive_assumptions, without the
    # travel and rotation it also computes (not shown here).
    _, ratio1, ratio2 = planar.tyre_impulse_ratios(
        r,
        x.impact_duration,
        x.tyre_friction,
        np.asarray(x.m1, float),
        None if x.wall else np.asarray(x.m2, float),
        STANDARD_GRAVITY,
    )
    return ratio1 if ratio2 is None else np.maximum(ratio1, ratio2)


def _assumption_check(x: CoreInputs, r: planar.PlanarImpact) -> tuple[Check, list[str]]:
    worst = _tyre_impulse_ratio(x, r)
    top = float(np.max(worst))
    warnings = []
    if np.any(worst > 0.2):
        warnings.append(
            f"tyre forces could transmit up to {top:.0%} of the impact "
            f"impulse over {float(np.mean(x.impact_duration)):.2g} s (μ_tyre "
            f"{float(np.mean(x.tyre_friction)):.2g}): the impulsive-impact assumption is "
            "weak; treat the post-impact velocities as approximate"
        )
    here = f"here {'up to ' if np.ndim(worst) else ''}{top:.3g}"
    verdict = "the impulsive assumption is weak" if top > 0.2 else "the assumption holds"
    return (
        Check(
            "tyre impulse small against the impact impulse (§9 assumption)",
            None,
            v(worst),
            None,
            "",
            f"μ_tyre m g Δt / |P| with Δt = {float(np.mean(x.impact_duration)):.3g} s should "
            f"be well below 1 for an impulsive impact; {here}: {verdict}",
        ),
        warnings,
    )


def _paper_table(res: planar_paper.PaperImpact) -> Table:
    return Table(
        "The paper's procedure: assumed impulse direction",
        ("quantity", "value"),
        (
            ("assumed direction of the impulse on vehicle 2", v(res.assumed_direction, "angle")),
            ("resulting direction", v(res.impulse_direction, "angle")),
            ("difference", v(res.direction_error, "angle")),
            ("lever arm p (vehicle 1, along its axis)", v(res.lever_arm1, "length")),
            ("lever arm q (vehicle 2, along its axis)", v(res.lever_arm2, "length")),
            ("direction updates (iterations)", whole_cell(res.iterations)),
        ),
    )


@dataclasses.dataclass(frozen=True)
class PlanarImpactResult(Result):
    """A planar impact (SI): ``impact`` the
    :class:`~crashrecon.core.planar.PlanarImpact`, ``paper`` the
    :class:`~crashrecon.core.planar_paper.PaperImpact` of the paper's procedure
    (``None`` for ``method: kudlich_slibar``; its ``impact`` is ``impact``)."""

    impact: planar.PlanarImpact
    paper: planar_paper.PaperImpact | None


@register_analysis(
    "planar_impact",
    PlanarImpactSpec,
    "Planar impact with rotation: full/sliding impact, or the paper's method (§9–10)",
)
class PlanarImpactAdapter(Adapter):
    def inputs(self, spec: PlanarImpactSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("wall", spec.wall)
        _read_vehicle(x, 1, spec, case)
        if spec.wall:
            x.read("m2", np.inf)
        else:
            _read_vehicle(x, 2, spec, case)
        _read_geometry(x, spec)
        x.read("restitution", spec.restitution, f"{p}.restitution")
        x.read("method", spec.method)
        if spec.method == "paper":
            direction = spec.assumed_direction
            x.read(
                "assumed_direction",
                direction,
                None if isinstance(direction, str) else f"{p}.assumed_direction",
            )
            x.read("iterate", spec.iterate)
        else:
            if spec.friction is None:
                x.read("friction", np.inf)
            else:
                x.read("friction", spec.friction, f"{p}.friction")
            x.read("restitution_model", spec.restitution_model)
            if spec.tangential_restitution is None:
                x.read("tangential_restitution", None)
            else:
                x.read(
                    "tangential_restitution",
                    spec.tangential_restitution,
                    f"{p}.tangential_restitution",
                )
            ratio = spec.impulse_ratio
            if isinstance(ratio, ImpulseRatioOfCritical):
                x.read(
                    "impulse_ratio_of_critical",
                    ratio.of_critical,
                    f"{p}.impulse_ratio.of_critical",
                )
            elif ratio is not None:
                x.read("impulse_ratio", ratio, f"{p}.impulse_ratio")
        # for the check of the impulsive-impact assumption only
        x.read("impact_duration", spec.impact_duration, f"{p}.impact_duration")
        x.read("tyre_friction", spec.tyre_friction, f"{p}.tyre_friction")
        return x

    def compute(self, x: CoreInputs) -> PlanarImpactResult:
        b1, b2 = bodies(x)
        c, contact_plane = impact_geometry(x)
        if x.method == "paper":
            paper = planar_paper.impact_paper(
                b1,
                b2,
                c,
                x.assumed_direction,
                x.restitution,
                iterate=x.iterate,
                contact_plane_angle=contact_plane,
            )
            return PlanarImpactResult(paper.impact, paper)
        r = planar.impact(
            b1,
            b2,
            c,
            contact_plane,
            x.restitution,
            x.friction,
            restitution_model=x.restitution_model,
            tangential_restitution=x.tangential_restitution,
            **impulse_ratio_inputs(x),
        )
        return PlanarImpactResult(r, None)

    def checks(
        self, spec: PlanarImpactSpec, case: Case, x: CoreInputs, res: PlanarImpactResult
    ) -> tuple[Check, ...]:
        r, paper = res.impact, res.paper
        checks = conservation_checks(x, r, spec)
        if paper is not None and not x.iterate:
            # Unconverged lever arms do not conserve angular momentum: informative only.
            checks[1] = dataclasses.replace(checks[1], passed=None)
        if paper is not None:
            checks.append(
                Check(
                    "assumed impulse direction agrees with the result",
                    np.asarray(paper.converged) if x.iterate else None,  # per draw
                    v(paper.direction_error, "angle"),
                    v(0.0 * paper.direction_error, "angle"),
                    "1e-10 rad, lever-arm moments r × P to 1e-9 of the arm",
                    "the paper's iteration; without it the difference shows the error of the "
                    "assumption",
                    residual=x.iterate,
                )
            )
        checks.append(_assumption_check(x, r)[0])
        return tuple(checks)

    def present(
        self, spec: PlanarImpactSpec, case: Case, x: CoreInputs, res: PlanarImpactResult
    ) -> AnalysisOutput:
        r, paper = res.impact, res.paper
        warnings: list[str] = []
        if paper is not None:
            if not x.iterate and np.any(np.abs(paper.direction_error) > np.radians(1.0)):
                warnings.append(
                    "the assumed impulse direction differs from the resulting one by up to "
                    f"{float(np.degrees(np.max(np.abs(paper.direction_error)))):.1f}°: iterate "
                    "(iterate: true) for a consistent result"
                )
            method = METHOD_PAPER
        else:
            method = METHOD
            if spec.restitution_model == "brach":
                method += "\n" + METHOD_BRACH
            elif spec.impulse_ratio is not None:
                method += "\n" + METHOD_GIVEN_RATIO
        names = (spec.vehicle_1, spec.label_2())
        directions = _directions(r)
        tables = [
            Table("Vehicles", ("quantity", *names), vehicle_rows(r, directions)),
            Table("Impact", ("quantity", "value"), impact_rows(r, directions, spec)),
        ]
        if paper is not None:
            tables.append(_paper_table(paper))
        warnings.extend(_assumption_check(x, r)[1])
        if np.any(r.sliding) and spec.friction is not None:
            share = float(np.mean(r.sliding))
            if share < 1.0:
                warnings.append(f"the impact slides in {share:.0%} of the samples")
        geometry = _geometry(case, spec)
        contact_plane = impact_geometry(x)[1]
        b1, b2 = bodies(x)
        frame = frame_of(x)
        figures = (
            FigureSpec(
                "vector-diagram",
                "Vector diagram of momenta and velocities (Figs. 10b, 12)",
                lambda units: _plot_vectors(names, b1, b2, r, units),
            ),
            FigureSpec(
                "configuration",
                "Impact configuration: outlines, impact point, contact plane, PDOF",
                lambda units: _plot_configuration(
                    names, b1, b2, r, geometry, spec, frame, contact_plane, units
                ),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Planar impact {spec.vehicle_1} → {spec.label_2()}",
            result=res,
            tables=tuple(tables),
            checks=self.checks(spec, case, x, res),
            warnings=tuple(warnings),
            method=method,
            assumptions=ASSUMPTIONS,
            references=REFERENCES,
            figures=figures,
        )


def _geometry(case: Case, spec: PlanarImpactSpec) -> list[tuple[float | None, float | None]]:
    dims = []
    for name in (spec.vehicle_1, spec.vehicle_2):
        if name is None:
            dims.append((None, None))
            continue
        veh = case.vehicle(name)
        dims.append((veh.length, veh.width))
    return dims


def _plot_vectors(names, b1, b2, r, units):
    from crashrecon.plots.planar import vector_diagram

    return vector_diagram(names, b1, b2, r, units)


def _plot_configuration(names, b1, b2, r, geometry, spec, frame, contact_plane, units):
    from crashrecon.plots.planar import configuration

    return configuration(
        names,
        b1,
        b2,
        r,
        geometry,
        units,
        contact_plane=contact_plane,
        frame=None if frame is None else (*frame, spec.impact_point_frame),
    )
