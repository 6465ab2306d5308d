"""Case-file analysis of a train striking a vehicle on a level crossing (paper §13).

One type, ``rail_crossing``: momentum along the rails gives the joined
masses' velocity u' for a train speed; the energy balance over the measured
run-out gives the sliding resistance that speed requires (the paper's first
cut), and the question is answered both ways — the train speed a sliding
resistance (constant, or a μ(v) curve integrated stepwise) implies, and the
resistance a train speed requires.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import flag_cell, v
from crashrecon.analyses.runout import FrictionChoice
from crashrecon.case import AnalysisSpec, Case, Quantity, register_analysis
from crashrecon.core import rail
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.friction import FrictionCurve
from crashrecon.errors import InputError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Source paper §13 (oblique impact of a bus and a train on a level crossing, Figs. 13–14).",
)
ASSUMPTIONS = (
    "The train moves only along its rails; the rails take the impulse across them, so the "
    "vehicle's cross-track velocity is destroyed and only momentum along the rails is conserved.",
    "Restitution, if any, acts along the rails; the joined run-out still starts from the "
    "momentum-conserving common velocity u', as if the train caught the separated vehicle "
    "again at once (not modelled: a warning says so when restitution > 0).",
    "The train is one rigid mass including its rotating parts (the paper's second criticism: "
    "really a chain of masses coupled by buffer springs).",
    "Rolling resistance and grade act on the weight of train_weight (default: m₂·g, as the paper "
    "computes 368 kp and 880 kp); grade_on_vehicle adds the vehicle's weight to the grade.",
    "The vehicle slides on the rails on its underside with its full weight (wheels hanging free) "
    "unless vehicle_load_fraction says otherwise.",
)
METHOD = """Momentum along the rails (angle α between the paths):
$$ (m_1 + m_2) u' = m_2 v_2 + m_1 v_1 cos α     (§13: u' = 0.9375 v_2 − 0.645 m/s)
First cut, all forces constant over the run-out s:
$$ b_m = u'²/(2 s),  P_m = (m_1 + m_2) b_m,  F_slide = P_m − F_roll − F_drag − F_grade
With a speed-dependent friction μ(v) of the vehicle on the rails (stepwise integration):
$$ s = ∫_0^{u'} v / a(v) dv,  a(v) = (F_roll + F_drag + F_grade + μ(v) N_1)/(m_1 + m_2)"""


class RailCrossingSpec(AnalysisSpec):
    """Train on rails striking a crossing vehicle; the train speed from the run-out (§13)."""

    vehicle_fields = ("train", "vehicle")
    type: Literal["rail_crossing"]
    train: str = Field(description="Name of the train (in vehicles:; give it kind: train).")
    vehicle: str = Field(
        description="Name of the road vehicle struck on the crossing (in vehicles:)."
    )
    vehicle_speed: Quantity(
        "speed", ge=0.0, description="Speed of the road vehicle just before the impact."
    )
    crossing_angle: Quantity(
        "angle",
        ge=0.0,
        le=math.pi,
        description="Angle α between the train's direction of travel and the road vehicle's, 0° to 180° (unsigned; 90°: at right angles, 180°: head-on); only cos α enters, the momentum along the rails.",
    )
    distance: Quantity(
        "length",
        gt=0.0,
        description="Run-out of the joined train and vehicle along the rails, from the impact to rest, m.",
    )
    train_speed: (
        Quantity(
            "speed",
            ge=0.0,
            description="Train speed to test (e.g. the speed limit): gives the sliding resistance that speed requires.",
        )
        | None
    ) = None
    restitution: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        plausible="restitution",
        description="Coefficient of restitution along the rails (0: the vehicle is carried along).",
    ) = 0.0
    train_rolling_resistance: Quantity(
        "specific_force",
        ge=0.0,
        description="Rolling resistance of the train per unit mass, e.g. '2.5 kp/t'.",
    ) = 0.0
    grade: Quantity(
        "dimensionless",
        plausible="grade",
        description="Grade of the track, rise over run in the train's direction of travel (positive uphill), e.g. '-6 permille'.",
    ) = 0.0
    drag_force: Quantity(
        "force",
        ge=0.0,
        description="Constant resisting force of the train's machinery (drag, brakes), N.",
    ) = 0.0
    train_weight: (
        Quantity(
            "force",
            gt=0.0,
            description="Weight the rolling resistance and grade act on (default the train's m·g).",
        )
        | None
    ) = None
    grade_on_vehicle: bool = Field(
        True,
        description="true: the grade acts on the vehicle's weight too (false: on the train's only, as in the paper).",
    )
    vehicle_load_fraction: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        description="Share of the vehicle's weight resting on the rails while it slides (1: all of it).",
    ) = 1.0
    sliding_resistance: (
        Quantity(
            "force",
            ge=0.0,
            description="Path-mean force of the vehicle sliding on the rails to test: gives the train speed it implies.",
        )
        | None
    ) = None
    vehicle_friction: FrictionChoice | None = Field(
        None,
        description="Friction of the vehicle sliding on the rails, a number, a μ(v) table or a preset (see FrictionChoice): gives the train speed it implies, integrated stepwise.",
    )

    @model_validator(mode="after")
    def _a_question(self):
        if (
            self.train_speed is None
            and self.sliding_resistance is None
            and self.vehicle_friction is None
        ):
            raise ValueError(
                "give train_speed (the speed to test), sliding_resistance or vehicle_friction"
            )
        return self


#: With the run-out fixed, a larger sliding resistance needs a larger u', i.e. a faster
#: train. The project's old notes ("within the limit if that sliding resistance was at least
#: 1825 kp") stated the conclusion the wrong way round (docs/methods.md §13). The OCR'd paper itself has it right:
#: the question "whether the train exceeded its limit" reduces to "whether the sliding
#: resistance was greater than 1825 kg", and its closing sentence says a path-mean resistance
#: "not greater than 1825 kg" means the train was not over 15 km/h.
WITHIN_NOTE = (
    "With the run-out distance fixed, a larger sliding resistance means a faster train: the "
    "train was within the tested speed only if the true (path-mean) sliding resistance was at "
    "most the required value."
)


def _mean_friction(friction: Any) -> Any:
    """A constant μ drawn per sample at its mean (scalar ODE checks and figures)."""
    if callable(friction) or np.ndim(friction) == 0:
        return friction
    return float(np.mean(friction))


def _read_friction(x: CoreInputs, choice: FrictionChoice, path: str) -> None:
    """(a) for the vehicle's friction on the rails: a number ``mu``, the points of a μ(v)
    table (``curve_speed{i}``, ``curve_friction{i}``), or a preset's curve (no input)."""
    if choice.friction is not None:
        x.read("mu", choice.friction, f"{path}.friction")
    elif choice.friction_curve is not None:
        table = choice.friction_curve
        x.read("curve_points", len(table.speeds))
        for i, (s, mu) in enumerate(zip(table.speeds, table.friction, strict=True)):
            x.read(f"curve_speed{i}", s, f"{path}.friction_curve.speeds[{i}]")
            x.read(f"curve_friction{i}", mu, f"{path}.friction_curve.friction[{i}]")
    else:
        x.read("preset", choice.friction_model())  # a built-in curve: nothing to draw


def _friction(x: CoreInputs) -> Any:
    """(b): the friction model of what :func:`_read_friction` read (None: none given)."""
    if "mu" in x:
        return x.mu
    if "curve_points" in x:
        n = x.curve_points
        return FrictionCurve(
            [x[f"curve_speed{i}"] for i in range(n)], [x[f"curve_friction{i}"] for i in range(n)]
        )
    return x.get("preset")


def _resistances(x: CoreInputs) -> rail.RailResistances:
    """The known resistances of the joined masses (the weights from the masses drawn)."""
    return rail.RailResistances(
        train_mass=x.m2,
        vehicle_mass=x.m1,
        train_rolling_resistance=x.train_rolling_resistance / STANDARD_GRAVITY,
        grade=x.grade,
        drag_force=x.drag_force,
        train_weight_mass=None if "train_weight" not in x else x.train_weight / STANDARD_GRAVITY,
        grade_on_vehicle=x.grade_on_vehicle,
        vehicle_load_fraction=x.vehicle_load_fraction,
    )


#: The spec's optional inputs that (a) reads only when they are given.
_OPTIONAL = ("train_speed", "train_weight", "sliding_resistance")
_ALWAYS = (
    "vehicle_speed",
    "crossing_angle",
    "distance",
    "restitution",
    "train_rolling_resistance",
    "grade",
    "drag_force",
    "vehicle_load_fraction",
)


@register_analysis(
    "rail_crossing",
    RailCrossingSpec,
    "Train striking a vehicle on a level crossing: train speed from the run-out (§13)",
)
class RailCrossingAdapter(Adapter):
    def inputs(self, spec: RailCrossingSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("m2", case.vehicle(spec.train).mass, f"vehicles.{spec.train}.mass")
        x.read("m1", case.vehicle(spec.vehicle).mass, f"vehicles.{spec.vehicle}.mass")
        for name in _ALWAYS:
            x.read(name, getattr(spec, name), f"{p}.{name}")
        for name in _OPTIONAL:
            if getattr(spec, name) is not None:
                x.read(name, getattr(spec, name), f"{p}.{name}")
        x.read("grade_on_vehicle", spec.grade_on_vehicle)
        if spec.vehicle_friction is not None:
            _read_friction(x, spec.vehicle_friction, f"{p}.vehicle_friction")
        return x

    def compute(self, x: CoreInputs) -> dict[str, Any]:
        """The answers to the questions the case asks, by name (only those asked):
        ``impact`` and ``energy_balance`` at ``train_speed``, ``from_sliding_resistance``,
        ``from_vehicle_friction`` (and with ``train_speed``, ``runout_at_tested_speed`` and,
        where sliding is needed, ``friction_scale``)."""
        res = _resistances(x)
        result: dict[str, Any] = {}
        balance = None
        if "train_speed" in x:
            at_rest = np.asarray(x.train_speed) <= 0.0
            if np.any(at_rest):
                # a defined answer, not a negative common velocity further down (issue 17)
                raise InputError(
                    "train_speed",
                    "0 m/s",
                    reason="a train at rest does not strike the vehicle: there is no impact to "
                    "analyse",
                    mask=at_rest if at_rest.ndim else None,
                )
            imp = rail.crossing_impact(
                x.m2, x.train_speed, x.m1, x.vehicle_speed, x.crossing_angle, x.restitution
            )
            balance = rail.required_sliding_resistance(imp.common_velocity, x.distance, res)
            result["impact"] = imp
            result["energy_balance"] = balance
        if "sliding_resistance" in x:
            result["from_sliding_resistance"] = rail.train_speed_from_sliding_resistance(
                x.sliding_resistance, x.distance, x.vehicle_speed, x.crossing_angle, res
            )
        friction = _friction(x)
        if friction is not None:
            result["from_vehicle_friction"] = rail.train_speed_for_distance(
                x.distance, x.vehicle_speed, x.crossing_angle, res, friction
            )
            if balance is not None:
                u_test = result["impact"].common_velocity
                result["runout_at_tested_speed"] = rail.rail_runout(u_test, res, friction)
                # Only where some sliding is needed at the tested speed (else warned).
                if np.all(balance.sliding_resistance > 0):
                    result["friction_scale"] = rail.friction_scale_for_train_speed(
                        x.train_speed, x.distance, x.vehicle_speed, x.crossing_angle, res, friction
                    )
        return result

    def checks(
        self, spec: RailCrossingSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> tuple[Check, ...]:
        res = _resistances(x)
        friction = _friction(x)
        checks: list[Check] = []
        if "impact" in result:
            imp, balance = result["impact"], result["energy_balance"]
            cos_a = np.cos(x.crossing_angle)
            along_before = x.m2 * x.train_speed + x.m1 * x.vehicle_speed * cos_a
            along_after = x.m2 * imp.train_velocity_after + x.m1 * imp.vehicle_velocity_after
            checks.append(
                Check(
                    "momentum along the rails conserved",
                    bool(np.allclose(along_after, along_before, rtol=1e-12, atol=0.0)),
                    v(along_after, "impulse"),
                    v(along_before, "impulse"),
                    "1e-12 relative",
                )
            )
            back = rail.train_speed_from_sliding_resistance(
                np.maximum(balance.sliding_resistance, 0.0),
                x.distance,
                x.vehicle_speed,
                x.crossing_angle,
                res,
            )
            if np.all(balance.sliding_resistance >= 0):
                checks.append(
                    Check(
                        "the required sliding resistance gives back the tested train speed",
                        bool(np.allclose(back.train_speed, x.train_speed, rtol=1e-9, atol=0.0)),
                        v(back.train_speed, "speed"),
                        v(x.train_speed, "speed"),
                        "1e-9 relative",
                    )
                )
        if "from_vehicle_friction" in result:
            implied = result["from_vehicle_friction"]
            fwd = rail.rail_runout(implied.common_velocity, res, friction)
            checks.append(
                Check(
                    "stepwise run-out from that speed ends at the measured distance",
                    # per-sample speed grids (Monte-Carlo draws of the masses) agree to ~1.3e-6
                    bool(np.allclose(fwd.distance, x.distance, rtol=1e-5, atol=0.0)),
                    v(fwd.distance, "length"),
                    v(x.distance, "length"),
                    "1e-5 relative",
                    "forward and backward speed quadratures",
                )
            )
            u0 = float(np.mean(implied.common_velocity))
            res_mean = _mean_resistances(res)
            ode = rail.integrate_rail_runout(u0, res_mean, _mean_friction(friction))
            quad = rail.rail_runout(u0, res_mean, _mean_friction(friction))
            checks.append(
                Check(
                    "speed quadrature agrees with the ODE integration",
                    bool(np.isclose(quad.distance, ode.stop_distance, rtol=1e-6, atol=0.0)),
                    v(quad.distance, "length"),
                    v(ode.stop_distance, "length"),
                    "1e-6 relative",
                )
            )
        if "runout_at_tested_speed" in result:
            at, balance = result["runout_at_tested_speed"], result["energy_balance"]
            checks.append(
                Check(
                    "run-out work at the tested speed = kinetic energy of the joined masses",
                    bool(np.allclose(at.total, balance.kinetic_energy, rtol=1e-6, atol=0.0)),
                    v(at.total, "energy"),
                    v(balance.kinetic_energy, "energy"),
                    "1e-6 relative",
                )
            )
        if "friction_scale" in result:
            fs, balance = result["friction_scale"], result["energy_balance"]
            u_test = result["impact"].common_velocity
            scaled = rail.rail_runout(u_test, res, friction, friction_scale=fs.scale)
            checks += [
                Check(
                    "run-out with μ(v) times that factor ends at the measured distance",
                    bool(np.allclose(scaled.distance, x.distance, rtol=1e-6, atol=0.0)),
                    v(scaled.distance, "length"),
                    v(x.distance, "length"),
                    "1e-6 relative",
                    "independent speed quadrature",
                ),
                Check(
                    "path-mean sliding force of μ(v) = the constant-force requirement",
                    bool(
                        np.allclose(
                            scaled.mean_sliding_force,
                            balance.sliding_resistance,
                            rtol=1e-6,
                            atol=0.0,
                        )
                    ),
                    v(scaled.mean_sliding_force, "force"),
                    v(balance.sliding_resistance, "force"),
                    "1e-6 relative",
                    "energy balance: the shape of μ(v) changes the distance, not the mean force",
                ),
            ]
        return tuple(checks)

    def present(
        self, spec: RailCrossingSpec, case: Case, x: CoreInputs, result: dict[str, Any]
    ) -> AnalysisOutput:
        return _present(spec, x, result, self.checks(spec, case, x, result))


def _present(
    spec: RailCrossingSpec, x: CoreInputs, result: dict[str, Any], checks: tuple[Check, ...]
) -> AnalysisOutput:
    m1, m2 = x.m1, x.m2
    res = _resistances(x)
    friction = _friction(x)
    tables: list[Table] = []
    warnings: list[str] = []
    cos_a = np.cos(spec.crossing_angle)
    slope = m2 / (m1 + m2)
    intercept = m1 * spec.vehicle_speed * cos_a / (m1 + m2)

    forces = Table(
        "Known resistances of the joined masses",
        ("force", "value"),
        (
            ("train rolling resistance", v(res.rolling_force, "force")),
            ("fixed drag (dragging parts)", v(res.drag_force, "force")),
            ("grade (negative: drives)", v(res.grade_force, "force")),
            ("normal force under the sliding vehicle", v(res.vehicle_normal_force, "force")),
            ("mass of the joined masses", v(res.total_mass, "mass")),
        ),
    )
    tables.append(forces)

    if np.any(np.asarray(spec.restitution) > 0):
        warnings.append(
            "restitution > 0: the vehicle separates from the train (it leaves ahead of it), yet "
            "every run-out here is that of the joined masses from the momentum-conserving u' — "
            "as if the train caught the vehicle again at once, the energy of the re-contacts "
            "not modelled; the train speeds and sliding resistances are then only "
            "approximate (restitution: 0 is the paper's completely inelastic analysis)"
        )
    balance = result.get("energy_balance")
    u_test = None
    if spec.train_speed is not None:
        imp = result["impact"]
        u_test = imp.common_velocity
        rows = [
            ("u' = a·v₂ + b: slope a", v(slope)),
            ("u' = a·v₂ + b: intercept b", v(intercept, "speed")),
            ("train speed tested", v(spec.train_speed, "speed")),
            ("common velocity u' just after the impact", v(u_test, "speed")),
        ]
        if np.any(np.asarray(spec.restitution) > 0):
            rows += [
                ("train velocity after separation", v(imp.train_velocity_after, "speed")),
                ("vehicle velocity after separation", v(imp.vehicle_velocity_after, "speed")),
            ]
        rows += [
            ("impulse taken by the rails (across them)", v(imp.lateral_impulse, "impulse")),
            ("energy dissipated in the impact", v(imp.energy_loss, "energy")),
        ]
        tables.append(
            Table("Impact along the rails (§13, Fig. 13)", ("quantity", "value"), tuple(rows))
        )
        tables.append(
            Table(
                "Energy balance with constant forces (§13, Fig. 14)",
                ("quantity", "value"),
                (
                    ("kinetic energy of the joined masses", v(balance.kinetic_energy, "energy")),
                    (
                        "path-mean deceleration u'²/(2s)",
                        v(balance.mean_deceleration, "acceleration"),
                    ),
                    ("path-mean resisting force", v(balance.mean_resisting_force, "force")),
                    (
                        "required sliding resistance of the vehicle",
                        v(balance.sliding_resistance, "force"),
                    ),
                    ("as a mean friction coefficient", v(balance.sliding_friction)),
                ),
                note=WITHIN_NOTE,
            )
        )
        if not np.all(balance.sliding_resistance >= 0):
            warnings.append(
                "the known resistances alone stop the joined masses within the distance: no "
                "sliding resistance is needed at the tested speed"
            )

    if spec.sliding_resistance is not None:
        implied = result["from_sliding_resistance"]
        rows = [
            ("sliding resistance given", v(spec.sliding_resistance, "force")),
            ("common velocity u' it implies", v(implied.common_velocity, "speed")),
            ("train speed it implies", v(implied.train_speed, "speed")),
        ]
        if spec.train_speed is not None:
            rows.append(
                (
                    "train within the tested speed",
                    flag_cell(implied.train_speed <= spec.train_speed * (1 + 1e-12)),
                )
            )
        tables.append(
            Table(
                "Train speed from a constant sliding resistance",
                ("quantity", "value"),
                tuple(rows),
                note=(
                    "Within the tested speed only if this resistance is at most the required one "
                    "(energy balance above)."
                    if spec.train_speed is not None
                    else ""
                ),
            )
        )

    if spec.vehicle_friction is not None:
        implied = result["from_vehicle_friction"]
        fwd = rail.rail_runout(implied.common_velocity, res, friction)
        rows = [
            ("train speed the friction implies (stepwise)", v(implied.train_speed, "speed")),
            ("common velocity u'", v(implied.common_velocity, "speed")),
            ("path-mean sliding resistance on the run-out", v(fwd.mean_sliding_force, "force")),
        ]
        if spec.train_speed is not None:
            at = result["runout_at_tested_speed"]
            rows += [
                ("run-out distance at the tested speed", v(at.distance, "length")),
                ("train within the tested speed", flag_cell(at.distance >= spec.distance)),
            ]
            if "friction_scale" in result:
                fs = result["friction_scale"]
                rows += [
                    ("factor on μ(v) that the tested speed requires", v(fs.scale)),
                    ("its path-mean sliding resistance", v(fs.mean_sliding_force, "force")),
                ]
        tables.append(
            Table(
                "With a speed-dependent sliding friction μ(v) (stepwise)",
                ("quantity", "value"),
                tuple(rows),
                note=(
                    "The train was within the tested speed if μ(v) stops the joined masses from "
                    "it in at least the measured distance (factor on μ(v) at most 1)."
                    if spec.train_speed is not None
                    else ""
                ),
            )
        )

    def draw_forces(units: str):
        from crashrecon.plots.rail import force_distance

        res_mean = _mean_resistances(res)
        traj = None
        if friction is not None and u_test is not None:
            traj = rail.integrate_rail_runout(
                float(np.mean(u_test)), res_mean, _mean_friction(friction)
            )
        required = None if balance is None else float(np.mean(balance.sliding_resistance))
        return force_distance(res_mean, float(np.mean(spec.distance)), required, traj, units)

    def draw_speed(units: str):
        from crashrecon.plots.rail import speed_distance

        res_mean = _mean_resistances(res)
        u0 = None if u_test is None else float(np.mean(u_test))
        traj = (
            None
            if friction is None or u0 is None
            else rail.integrate_rail_runout(u0, res_mean, _mean_friction(friction))
        )
        return speed_distance(u0, float(np.mean(spec.distance)), traj, units)

    figures = ()
    if spec.train_speed is not None:
        figures = (
            FigureSpec(
                "force-distance", "Resisting forces against distance (Fig. 14)", draw_forces
            ),
            FigureSpec(
                "speed-distance", "Speed of the joined masses against distance", draw_speed
            ),
        )
    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or f"{spec.train} strikes {spec.vehicle} on a level crossing",
        result=result,
        tables=tuple(tables),
        checks=checks,
        warnings=tuple(warnings),
        method=METHOD,
        assumptions=ASSUMPTIONS,
        references=REFERENCES,
        figures=figures,
    )


def _mean_resistances(res: rail.RailResistances) -> rail.RailResistances:
    """The resistances with every array field at its mean (figures, scalar checks)."""

    def m(x: Any) -> Any:
        return None if x is None else float(np.mean(x))

    return rail.RailResistances(
        train_mass=m(res.train_mass),
        vehicle_mass=m(res.vehicle_mass),
        train_rolling_resistance=m(res.train_rolling_resistance),
        grade=m(res.grade),
        drag_force=m(res.drag_force),
        train_weight_mass=m(res.train_weight_mass),
        grade_on_vehicle=res.grade_on_vehicle,
        vehicle_load_fraction=m(res.vehicle_load_fraction),
        gravity=res.gravity,
    )


__all__ = ["RailCrossingSpec"]
