"""Case-file analysis ``pedestrian_throw``: impact speed from a pedestrian's or cyclist's throw.

The particle models of :mod:`crashrecon.core.pedestrian` (Searle's minimum
and maximum and, for a given launch angle, Searle's speed; Collins' forward
projection) and any empirical fits the case gives with their scatter and
range. ``fit_residual`` (in standard deviations) draws the fits' scatter in
Monte Carlo: ``fit_residual: {normal: {mean: 0, sd: 1}}``.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import v
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import pedestrian
from crashrecon.core._result import ResultMap
from crashrecon.errors import CaseFileError, UnitError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

TYPE = "pedestrian_throw"
REFERENCES = (
    "Searle, J. A., Searle, A., The trajectories of pedestrians, motorcycles, motorcyclists, "
    "etc., following a road accident, SAE 831622 (1983).",
    "Collins, J. C., Accident Reconstruction, Charles C. Thomas, 1979.",
    "Wood, D. P., Impact and movement of pedestrians in frontal collisions with vehicles, "
    "Proc. IMechE D 202 (1988); Wood, D. P., Simms, C. K., A hybrid model for pedestrian "
    "impact and projection, IJCrash 5 (2000) (momentum transfer).",
)
ASSUMPTIONS = (
    "The body is a particle launched from its c.g. height; air drag is neglected.",
    "Level ground; the body decelerates at friction · g from landing to rest.",
    "Searle: the landing's friction impulse takes friction × the vertical landing speed from "
    "the horizontal one. Collins: a horizontal launch and no landing impulse.",
    "Throw distance is measured from the point of impact to the body's point of rest.",
    "The vehicle speed equals the launch speed unless both masses are given (then a fully "
    "plastic primary impact); the vehicle's braking before the launch is neglected.",
)
METHOD = """Searle (launch speed v at angle θ from c.g. height h, friction μ):
$$ s = v² (cos θ + μ sin θ)²/(2 μ g) + μ h
$$ v_min = √(2 μ g (s − μ h)/(1 + μ²))  (tan θ = μ),   v_max = √(2 μ g (s − μ h))  (θ = 0)
Collins (forward projection, horizontal launch, slide from the full speed):
$$ s = v √(2 h/g) + v²/(2 μ g),   v = √(2 μ g) (√(s + μ h) − √(μ h))
Empirical fits with their scatter σ (fit_residual z in standard deviations):
$$ v = a s^b + z σ
Vehicle speed from the launch speed (plastic primary impact):
$$ v_vehicle = v (m_vehicle + m_body)/m_vehicle"""


class EmpiricalFitSpec(StrictModel):
    """A published regression ``v = coefficient · s^exponent`` in the paper's own units."""

    name: str = Field(description="short name shown in the table, e.g. 'appel-1975'")
    coefficient: float = Field(gt=0.0, description="a, for v in speed_unit and s in distance_unit")
    exponent: float = Field(gt=0.0, description="b (½ for a square-root fit)")
    speed_unit: str = Field("km/h", description="unit of v in the paper's formula")
    distance_unit: str = Field("m", description="unit of s in the paper's formula")
    scatter: Quantity("speed", ge=0.0) | None = Field(
        None, description="standard deviation of the data about the fit (absolute)"
    )
    relative_scatter: Quantity("dimensionless", ge=0.0) | None = Field(
        None, description="the same as a fraction of the fitted speed ('12 %')"
    )
    valid_from: Quantity("length", ge=0.0) = Field(
        description="shortest throw distance of the fit's data"
    )
    valid_to: Quantity("length", gt=0.0) = Field(
        description="longest throw distance of the fit's data"
    )
    source: str = Field(description="citation of the paper (required)")

    @model_validator(mode="after")
    def _scatter(self):
        if (self.scatter is None) == (self.relative_scatter is None):
            raise ValueError("give exactly one of scatter (a speed) or relative_scatter")
        if not self.valid_to > self.valid_from:
            raise ValueError("valid_to must be longer than valid_from")
        if not self.source.strip():
            raise ValueError("source must cite the fit's paper")
        from crashrecon.distributions import Distribution

        for name in ("scatter", "relative_scatter", "valid_from", "valid_to"):
            if isinstance(getattr(self, name), Distribution):
                raise ValueError(
                    f"{name} cannot be a distribution: it is a published constant of the fit; "
                    "its scatter is drawn through fit_residual"
                )
        return self

    def core(self) -> pedestrian.EmpiricalFit:
        from crashrecon.units import parse_quantity

        su = parse_quantity(f"1 {self.speed_unit}", "speed", "speed_unit")
        du = parse_quantity(f"1 {self.distance_unit}", "length", "distance_unit")
        relative = self.relative_scatter is not None
        return pedestrian.EmpiricalFit(
            name=self.name,
            coefficient=self.coefficient * su / du**self.exponent,
            exponent=self.exponent,
            scatter=float(self.relative_scatter if relative else self.scatter),
            throw_distance_range=(float(self.valid_from), float(self.valid_to)),
            source=self.source,
            relative_scatter=relative,
        )


class PedestrianThrowSpec(AnalysisSpec):
    """Impact speed from the throw distance of a pedestrian or cyclist."""

    vehicle_fields = ("vehicle",)
    type: Literal["pedestrian_throw"]
    body: Literal["pedestrian", "cyclist"] = Field(
        "pedestrian", description="who was thrown (labels only; μ and h carry the difference)"
    )
    trajectory: Literal["wrap", "forward_projection"] = Field(
        "wrap",
        description="wrap (the body folds onto the bonnet, launched at a small upward angle) or "
        "forward_projection (a bluff front, launched about horizontally): which model leads",
    )
    throw_distance: Quantity("length", gt=0.0) = Field(
        description="ground distance from the point of impact to the point of rest"
    )
    friction: Quantity("dimensionless", gt=0.0, plausible="sliding_friction") = Field(
        description="drag coefficient μ of the body sliding and tumbling on the surface"
    )
    launch_height: Quantity("length", ge=0.0) = Field(
        0.0, description="the body's c.g. height above the ground at launch"
    )
    launch_angle: Quantity("angle", ge=0.0, le=1.5) | None = Field(
        None,
        description="launch angle above the horizontal, for Searle's speed at that angle "
        "(default: only Searle's minimum and maximum)",
    )
    vehicle: str | None = Field(
        None, description="the striking vehicle (its mass turns launch speed into vehicle speed)"
    )
    body_mass: Quantity("mass", gt=0.0, plausible="body_mass") | None = Field(
        None, description="mass of the pedestrian (or of cyclist and bicycle)"
    )
    fits: list[EmpiricalFitSpec] = Field(
        [], description="empirical speed–throw fits, each with its scatter, range and source"
    )
    fit_residual: Quantity("dimensionless") = Field(
        0.0,
        description="displacement from every fit in its standard deviations; a normal(0, 1) "
        "distribution draws the fits' scatter in Monte Carlo",
    )

    @model_validator(mode="after")
    def _masses(self):
        if (self.vehicle is None) != (self.body_mass is None):
            raise ValueError(
                "give both vehicle and body_mass (for the momentum transfer) or neither"
            )
        return self


def _models(x: CoreInputs, r: dict[str, Any]) -> list[tuple[str, str, Any, str]]:
    """The speed rows in the order shown: ``(key, label, launch speed, basis)``."""
    bounds = r["searle"]
    models: list[tuple[str, str, Any, str]] = [
        ("searle_min", "Searle minimum (tan θ = μ)", bounds.speed_min, "launch angle arctan μ"),
        (
            "searle_max",
            "Searle maximum (θ = 0)",
            bounds.speed_max,
            "horizontal launch, landing impulse",
        ),
    ]
    if "searle_speed" in r:
        models.append(
            ("searle", "Searle at the given launch angle", r["searle_speed"], "θ as given")
        )
    collins_row = (
        "collins",
        "Collins (forward projection)",
        r["collins_speed"],
        "horizontal launch, no landing impulse",
    )
    if x.trajectory == "forward_projection":
        models.insert(0, collins_row)
    else:
        models.append(collins_row)
    for fit in x.fits:
        lo, hi = fit.throw_distance_range
        models.append(
            (
                f"fit_{fit.name}",
                f"{fit.name} (empirical)",
                r[f"fit_{fit.name}"].speed,
                f"σ as published; data {lo:g}–{hi:g} m; {fit.source}",
            )
        )
    return models


@register_analysis(
    TYPE,
    PedestrianThrowSpec,
    "Pedestrian/cyclist throw: impact speed by Searle, Collins and empirical fits",
)
class PedestrianThrowAdapter(Adapter):
    def inputs(self, spec: PedestrianThrowSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("throw_distance", spec.throw_distance, f"{p}.throw_distance")
        x.read("friction", spec.friction, f"{p}.friction")
        x.read("launch_height", spec.launch_height, f"{p}.launch_height")
        if spec.launch_angle is not None:
            x.read("launch_angle", spec.launch_angle, f"{p}.launch_angle")
        if spec.vehicle is not None:
            x.read(
                "vehicle_mass", case.vehicle(spec.vehicle).mass, f"vehicles.{spec.vehicle}.mass"
            )
            x.read("body_mass", spec.body_mass, f"{p}.body_mass")
        # the fits are published constants (their validator refuses distributions)
        fits = []
        for i, f in enumerate(spec.fits):
            try:
                fits.append(f.core())
            except UnitError as exc:  # a unit string that does not parse
                raise CaseFileError(str(exc), location=f"{p}.fits[{i}]") from None
        x.read("fits", tuple(fits))
        x.read("fit_residual", spec.fit_residual, f"{p}.fit_residual")
        x.read("trajectory", spec.trajectory)  # a label: which model leads
        return x

    def compute(self, x: CoreInputs) -> dict[str, Any]:
        """The models' results by name (the JSON's keys, some only when their input is
        given, ``fit_<name>`` per fit), and ``vehicle_speed`` by model."""
        s, mu, h = x.throw_distance, x.friction, x.launch_height
        bounds = pedestrian.searle_speed_bounds(s, mu, h)
        collins = pedestrian.collins_speed(s, mu, h)
        result: dict[str, Any] = {"searle": bounds, "collins_speed": collins}
        if "launch_angle" in x:
            result["searle_speed"] = pedestrian.searle_speed(s, mu, x.launch_angle, h)
        for fit in x.fits:
            result[f"fit_{fit.name}"] = fit.speed(s, x.fit_residual)
        speeds = {}
        for key, _, launch, _ in _models(x, result):
            speeds[key] = launch
            if "vehicle_mass" in x:
                speeds[key] = pedestrian.vehicle_speed_from_launch(
                    launch, x.vehicle_mass, x.body_mass
                )
        result["vehicle_speed"] = ResultMap(speeds, value_kind="speed")
        return result

    def checks(
        self, spec: PedestrianThrowSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> tuple[Check, ...]:
        s, mu, h = x.throw_distance, x.friction, x.launch_height
        bounds, collins = result["searle"], result["collins_speed"]
        # Round trips: each closed-form speed thrown forward lands at the given distance.
        checks = []
        for label, launch, angle, impulse in (
            ("Searle minimum", bounds.speed_min, bounds.angle_of_min, True),
            ("Searle maximum", bounds.speed_max, 0.0, True),
            ("Collins", collins, 0.0, False),
        ):
            back = pedestrian.throw_distance(launch, mu, angle, h, landing_impulse=impulse)
            checks.append(
                Check(
                    f"{label}: the forward throw lands at the given distance",
                    bool(np.allclose(back, s, rtol=1e-9)),
                    v(back, "length"),
                    v(s, "length"),
                    "1e-9 relative",
                    "flight, landing and slide computed forward from the speed",
                )
            )
        return tuple(checks)

    def present(
        self, spec: PedestrianThrowSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> AnalysisOutput:
        s, mu, h = x.throw_distance, x.friction, x.launch_height
        bounds, collins = result["searle"], result["collins_speed"]
        vehicle_speed = result["vehicle_speed"]
        rows = [
            (label, v(launch, "speed"), v(vehicle_speed[key], "speed"), note)
            for key, label, launch, note in _models(x, result)
        ]
        checks = self.checks(spec, case, x, result)
        warnings = []
        if spec.trajectory == "wrap" and spec.launch_angle is None:
            warnings.append(
                "wrap trajectory without a launch angle: the speed lies between Searle's minimum and "
                "maximum; give launch_angle (or a distribution of it) to narrow it"
            )
        body = "cyclist" if spec.body == "cyclist" else "pedestrian"
        tables = (
            Table(
                f"Impact speed from a {body}'s throw of the given distance ({spec.trajectory.replace('_', ' ')})",
                ("model", "launch speed", "vehicle speed", "basis"),
                tuple(rows),
                note="Vehicle speed = launch speed unless vehicle and body_mass are given.",
            ),
        )
        traj = {
            "searle_min": pedestrian.throw_trajectory(
                bounds.speed_min, mu, bounds.angle_of_min, h
            ),
            "searle_max": pedestrian.throw_trajectory(bounds.speed_max, mu, 0.0, h),
            "collins": pedestrian.throw_trajectory(collins, mu, 0.0, h, landing_impulse=False),
        }
        figures = (
            FigureSpec(
                "trajectories",
                "Throw trajectories of the particle models",
                lambda units: _plot_trajectories(traj, s, units),
            ),
            FigureSpec(
                "speeds",
                "Impact speed by model",
                lambda units: _plot_speeds(rows, units),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"{body.capitalize()} throw of {float(np.mean(s)):.3g} m",
            result=result,
            tables=tables,
            checks=tuple(checks),
            warnings=tuple(warnings),
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES + tuple(f.source for f in x.fits),
            figures=figures,
        )


def _plot_trajectories(traj, s, units):
    from crashrecon.plots.pedestrian import trajectories

    return trajectories(traj, s, units)


def _plot_speeds(rows, units):
    from crashrecon.plots.pedestrian import speeds

    return speeds([(r[0], r[2].si) for r in rows], units)
