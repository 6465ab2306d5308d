"""planar_impact, occupant_severity and trajectory in three steps: each is an
Adapter, Monte Carlo runs only its inputs and compute on the drawn arrays, and the
samples equal the core called directly on the drawn inputs (the bodies, the inertia
m k² and the body-frame impact point rebuilt here, independently of the adapter)."""

from __future__ import annotations

import numpy as np
import pytest

import crashrecon.uncertainty as unc
from crashrecon.adapter import Adapter
from crashrecon.case import analysis_type, load_case_text
from crashrecon.core import planar, planar_paper

VEHICLES = """
title: planar impact, many inputs drawn
vehicles:
  a:
    mass: {normal: {mean: 1300 kg, sd: 40 kg}}
    radius_of_gyration: {uniform: {low: 1.2 m, high: 1.4 m}}
  b:
    mass: {uniform: {low: 900 kg, high: 1100 kg}}
    yaw_inertia: {uniform: {low: 1400 kg*m^2, high: 1800 kg*m^2}}
"""

KUDLICH = (
    VEHICLES
    + """
analyses:
  - type: planar_impact
    name: hit
    vehicle_1: a
    vehicle_2: b
    state_1:
      position: ["0 m", {uniform: {low: "-0.1 m", high: "0.1 m"}}]
      heading: {uniform: {low: "-3 deg", high: "3 deg"}}
      speed: {uniform: {low: "11 m/s", high: "13 m/s"}}
      course: {uniform: {low: "-2 deg", high: "2 deg"}}
      yaw_rate: {uniform: {low: "-0.2 rad/s", high: "0.2 rad/s"}}
    state_2:
      position: ["2.9 m", "0.3 m"]
      heading: "-90 deg"
      speed: {uniform: {low: "7 m/s", high: "9 m/s"}}
    impact_point: {d: {uniform: {low: "1.9 m", high: "2.1 m"}}, phi: {uniform: {low: "-3 deg", high: "3 deg"}}}
    impact_point_frame: vehicle_1
    contact_normal: {uniform: {low: "-5 deg", high: "5 deg"}}
    restitution: {uniform: {low: 0.0, high: 0.2}}
    friction: {uniform: {low: 0.3, high: 0.7}}
    tyre_friction: {uniform: {low: 0.6, high: 0.9}}
    impact_duration: {uniform: {low: "0.08 s", high: "0.12 s"}}
"""
)

PAPER = (
    VEHICLES
    + """
analyses:
  - type: planar_impact
    name: paper
    vehicle_1: a
    vehicle_2: b
    state_1: {position: ["0 m", "0 m"], heading: "0 deg", speed: {uniform: {low: "11 m/s", high: "13 m/s"}}}
    state_2: {position: ["2.8608 m", "0.2628 m"], heading: "-90 deg", speed: "8 m/s"}
    impact_point: ["2.0 m", {uniform: {low: "-0.1 m", high: "0.1 m"}}]
    contact_plane: "90 deg"
    restitution: {uniform: {low: 0.0, high: 0.1}}
    method: paper
    assumed_direction: through_cg2
"""
)


def _counting_mc(monkeypatch, adapter_cls, text, n, **kw):
    """Monte Carlo with ``present`` counted and the old whole-runner path refused."""
    presented = []
    real = adapter_cls.present

    def counting(self, *args):
        presented.append(1)
        return real(self, *args)

    def no_arrays_in_models(*args, **kwargs):  # the old path put arrays into the specs
        raise AssertionError("arrays were put into the pydantic models")

    monkeypatch.setattr(adapter_cls, "present", counting)
    monkeypatch.setattr(unc, "substitute", no_arrays_in_models)
    mc = unc.run_monte_carlo(load_case_text(text), n, seed=3, sensitivity=None, **kw)
    assert len(presented) == 1  # the nominal run's presentation only, not once per chunk
    return mc


def _rot(heading, local_x, local_y):
    return (
        np.cos(heading) * local_x - np.sin(heading) * local_y,
        np.sin(heading) * local_x + np.cos(heading) * local_y,
    )


@pytest.mark.parametrize("type_name", ["planar_impact", "occupant_severity", "trajectory"])
def test_the_types_are_adapters(type_name):
    assert isinstance(analysis_type(type_name).adapter, Adapter)


def test_planar_monte_carlo_is_inputs_and_compute_and_equals_the_core(monkeypatch):
    adapter_cls = type(analysis_type("planar_impact").adapter)
    mc = _counting_mc(monkeypatch, adapter_cls, KUDLICH, 6_000, chunk_size=2_000)
    i = mc.inputs
    assert not mc.invalid
    p = "analyses.hit"
    m1, k1 = i["vehicles.a.mass"], i["vehicles.a.radius_of_gyration"]
    h1 = i[f"{p}.state_1.heading"]
    c1 = i[f"{p}.state_1.course"]
    s1 = i[f"{p}.state_1.speed"]
    y1 = i[f"{p}.state_1.position[1]"]
    b1 = planar.PlanarBody(
        m1,
        m1 * k1 * k1,
        np.stack([np.zeros_like(y1), y1], -1),
        h1,
        np.stack([s1 * np.cos(c1), s1 * np.sin(c1)], -1),
        i[f"{p}.state_1.yaw_rate"],
    )
    s2 = i[f"{p}.state_2.speed"]
    b2 = planar.PlanarBody(
        i["vehicles.b.mass"],
        i["vehicles.b.yaw_inertia"],
        np.array([2.9, 0.3]),
        -np.pi / 2,
        np.stack([s2 * np.cos(-np.pi / 2), s2 * np.sin(-np.pi / 2)], -1),
        0.0,
    )
    d, phi = i[f"{p}.impact_point.d"], i[f"{p}.impact_point.phi"]
    cx, cy = _rot(h1, d * np.cos(phi), d * np.sin(phi))
    point = np.stack([cx, y1 + cy], -1)
    plane = i[f"{p}.contact_normal"] - np.pi / 2 + h1
    direct = planar.impact(b1, b2, point, plane, i[f"{p}.restitution"], i[f"{p}.friction"])
    for path, want in (
        ("hit.impact.energy_loss", direct.energy_loss),
        ("hit.impact.vehicle1.speed_after", direct.vehicle1.speed_after),
        ("hit.impact.vehicle2.yaw_rate_after", direct.vehicle2.yaw_rate_after),
        ("hit.impact.impulse_magnitude", direct.impulse_magnitude),
    ):
        np.testing.assert_allclose(mc.samples_of(path), want, rtol=1e-12, atol=1e-12)
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["hit.impact.energy_loss"] == "energy"
    assert kinds["hit.impact.vehicle1.speed_after"] == "speed"
    # the checks are counted over the draws through Adapter.checks
    (out,) = mc.outputs
    counted = {c.name: c for c in out.checks}
    assert counted["energy not created"].draws == 6_000
    assert counted["energy not created"].failed_draws == 0
    assert out.tables and out.title.startswith("Planar impact")


def test_planar_paper_method_monte_carlo_equals_the_core(monkeypatch):
    adapter_cls = type(analysis_type("planar_impact").adapter)
    mc = _counting_mc(monkeypatch, adapter_cls, PAPER, 2_000)
    i = mc.inputs
    m1, k1 = i["vehicles.a.mass"], i["vehicles.a.radius_of_gyration"]
    b1 = planar.PlanarBody.from_speed(
        m1, m1 * k1**2, (0.0, 0.0), 0.0, i["analyses.paper.state_1.speed"]
    )
    b2 = planar.PlanarBody.from_speed(
        i["vehicles.b.mass"], i["vehicles.b.yaw_inertia"], (2.8608, 0.2628), -np.pi / 2, 8.0
    )
    y = i["analyses.paper.impact_point[1]"]
    point = np.stack([np.full_like(y, 2.0), y], -1)
    direct = planar_paper.impact_paper(
        b1,
        b2,
        point,
        "through_cg2",
        i["analyses.paper.restitution"],
        contact_plane_angle=np.pi / 2,
    )
    np.testing.assert_allclose(
        mc.samples_of("paper.impact.energy_loss"), direct.impact.energy_loss, rtol=1e-12
    )
    np.testing.assert_allclose(
        mc.samples_of("paper.paper.lever_arm2"), direct.lever_arm2, rtol=1e-12, atol=1e-12
    )
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["paper.paper.assumed_direction"] == "angle"
    assert kinds["paper.paper.lever_arm1"] == "length"


SPRING = """
title: spring pulse with drawn inputs
vehicles:
  car: {mass: {uniform: {low: 1400 kg, high: 1600 kg}}}
analyses:
  - type: occupant_severity
    name: sev
    vehicle: car
    spring:
      impact_speed: {uniform: {low: "45 km/h", high: "55 km/h"}}
      crush:
        stiffness_per_mass: {uniform: {low: "500 1/s^2", high: "900 1/s^2"}}
        restitution: 0.1
"""


def test_severity_monte_carlo_is_inputs_and_compute_and_equals_the_core(monkeypatch):
    from crashrecon.core import severity, springs

    adapter_cls = type(analysis_type("occupant_severity").adapter)
    mc = _counting_mc(monkeypatch, adapter_cls, SPRING, 40)
    i = mc.inputs
    m = i["vehicles.car.mass"]
    c = i["analyses.sev.spring.crush.stiffness_per_mass"] * m
    r = springs.two_vehicles(
        m,
        i["analyses.sev.spring.impact_speed"],
        np.inf,
        0.0,
        springs.LinearLaw(c, 0.1),
        springs.RIGID,
    )
    # the adapter's time base: the contact, then the occupant's 0.6 m at the smallest ΔV
    dv = np.abs(r.delta_v1)
    t_end = float(np.max(r.contact_duration)) * 1.2 + 0.6 / float(np.min(dv)) + 0.02
    t = np.linspace(0.0, min(t_end, 5.0), 1001)
    a = r.history(t).a1
    asi = severity.acceleration_severity_index(t, a, keep_histories=False)
    olc = severity.occupant_load_criterion(t, a, keep_histories=False)
    np.testing.assert_allclose(mc.samples_of("sev.asi.asi"), asi.asi, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("sev.olc.olc"), olc.olc, rtol=1e-12)
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["sev.olc.olc"] == "acceleration"


TRAJECTORY = """
title: a car from a drawn state to rest
vehicles:
  car:
    mass: {uniform: {low: 1300 kg, high: 1500 kg}}
    radius_of_gyration: {uniform: {low: 1.2 m, high: 1.4 m}}
    wheelbase: 2.7 m
    track_width: 1.5 m
    length: 4.5 m
    width: 1.8 m
analyses:
  - type: trajectory
    name: run
    vehicle: car
    tyre:
      model: linear
      cornering_stiffness_coefficient: 16
      longitudinal_stiffness_coefficient: 20
      lateral_friction_ratio: 1.0
    cg_to_front_axle: 1.2 m
    cg_height: 0.55 m
    friction: {uniform: {low: 0.5, high: 0.8}}
    heading: "10 deg"
    velocity: [{uniform: {low: "10 m/s", high: "14 m/s"}}, "2 m/s"]
    yaw_rate: {uniform: {low: "-1 rad/s", high: "1 rad/s"}}
    brakes: [locked]
    time_step: 5 ms
"""


def test_trajectory_monte_carlo_is_inputs_and_compute_and_equals_the_core(monkeypatch):
    from crashrecon.core import tyres
    from crashrecon.core import vehicle_motion as vm

    adapter_cls = type(analysis_type("trajectory").adapter)
    assert isinstance(analysis_type("trajectory").adapter, Adapter)
    mc = _counting_mc(monkeypatch, adapter_cls, TRAJECTORY, 6)
    i = mc.inputs
    m, k = i["vehicles.car.mass"], i["vehicles.car.radius_of_gyration"]
    car = vm.Vehicle(
        mass=m,
        yaw_inertia=m * k * k,
        wheelbase=2.7,
        cg_to_front_axle=1.2,
        front_track=1.5,
        rear_track=1.5,
        cg_height=0.55,
        length=4.5,
        width=1.8,
        cg_to_front=1.2 + 0.5 * (4.5 - 2.7),
        rolling_resistance=0.0,
    )
    tyre = tyres.LinearTyre(16.0, 20.0, 1.0)
    h = np.radians(10.0)
    vx, vy = i["analyses.run.velocity[0]"], 2.0
    direct = vm.simulate(
        car,
        tyre,
        vm.Road(i["analyses.run.friction"]),
        heading=h,
        forward_velocity=vx * np.cos(h) + vy * np.sin(h),
        lateral_velocity=-vx * np.sin(h) + vy * np.cos(h),
        yaw_rate=i["analyses.run.yaw_rate"],
        brakes=vm.Schedule.constant(np.array([-1.0] * 4)),  # locked wheels: slip −1
        steering=vm.Schedule.constant(0.0),
        time_step=0.005,
        max_time=load_case_text(TRAJECTORY).analyses[0].max_time,
    )
    for field in ("rest_x", "rest_y", "rest_heading", "initial_kinetic_energy"):
        np.testing.assert_allclose(
            mc.samples_of(f"run.{field}"), getattr(direct, field), rtol=1e-12, atol=1e-12
        )


def test_a_drawn_tyre_coefficient_is_refused_in_one_line():
    # the core's tyre models take one value per coefficient (not draws)
    from crashrecon.errors import CaseFileError

    text = TRAJECTORY.replace(
        "cornering_stiffness_coefficient: 16",
        "cornering_stiffness_coefficient: {uniform: {low: 14, high: 18}}",
    )
    with pytest.raises(
        CaseFileError, match=r"tyre\.cornering_stiffness_coefficient of trajectory"
    ):
        unc.run_monte_carlo(load_case_text(text), 4, seed=1, sensitivity=None)
