"""The ``trajectory`` analysis from a planar impact to rest: links, Monte Carlo, figures."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import yaml

from crashrecon.case import load_case, load_case_text
from crashrecon.solve import examples, run_case
from crashrecon.uncertainty import run_monte_carlo

EXAMPLE = "trajectory-s9-to-rest"
RESULT_FIELDS = ("rest_x", "rest_y", "rest_heading", "tyre_slip_work", "distance_travelled")


def _example_dict() -> dict:
    with open(examples()[EXAMPLE], encoding="utf-8") as f:
        return yaml.safe_load(f)


def _trajectories_only(data: dict, impact_outputs) -> dict:
    """The example with each trajectory's state written out from the impact's outputs."""
    imp = impact_outputs.result.impact
    for a in data["analyses"]:
        if a["type"] != "trajectory":
            continue
        side = imp.vehicle1 if a["vehicle"] == "car_1" else imp.vehicle2
        vx, vy = (float(c) for c in np.asarray(side.velocity_after).reshape(2))
        a["velocity"] = [f"{vx!r} m/s", f"{vy!r} m/s"]
        a["yaw_rate"] = f"{float(side.yaw_rate_after)!r} rad/s"
    data["analyses"] = [a for a in data["analyses"] if a["type"] == "trajectory"]
    return data


def test_linked_states_reproduce_the_direct_states():
    linked = {o.name: o for o in run_case(load_case(examples()[EXAMPLE]))}
    direct_case = _trajectories_only(_example_dict(), linked["complete-impact"])
    direct = {o.name: o for o in run_case(load_case_text(yaml.safe_dump(direct_case)))}
    for name in ("car1-to-rest", "car2-to-rest"):
        for f in RESULT_FIELDS:
            np.testing.assert_allclose(
                getattr(direct[name].result, f), getattr(linked[name].result, f), rtol=1e-12
            )
        assert linked[name].result.at_rest.all()


def test_world_frame_velocity_is_the_body_frame_one_turned_by_the_heading():
    # a second construction of the same state: body axes (u, w) at heading ψ
    psi, u, w = math.radians(-90.0), 8.0, 1.5
    vx, vy = u * math.cos(psi) - w * math.sin(psi), u * math.sin(psi) + w * math.cos(psi)
    data = _example_dict()
    car2 = next(a for a in data["analyses"] if a["name"] == "car2-to-rest")
    world = dict(car2, velocity=[f"{vx!r} m/s", f"{vy!r} m/s"], yaw_rate="0.3 rad/s")
    body = {k: x for k, x in world.items() if k != "velocity"}
    body.update(forward_velocity=f"{u} m/s", lateral_velocity=f"{w} m/s")
    data["analyses"] = [dict(world, name="world"), dict(body, name="body")]
    data.pop("outputs")
    a, b = run_case(load_case_text(yaml.safe_dump(data)))
    for f in RESULT_FIELDS:
        np.testing.assert_allclose(getattr(a.result, f), getattr(b.result, f), rtol=1e-9)


def test_monte_carlo_gives_one_trajectory_per_draw_equal_to_single_runs():
    data = _example_dict()
    imp = data["analyses"][0]
    imp["state_1"]["speed"] = {"normal": {"mean": "12 m/s", "sd": "1 m/s"}}
    data["analyses"] = [a for a in data["analyses"] if a["type"] != "runout_energy_balance"]
    case = load_case_text(yaml.safe_dump(data))
    n = 3
    mc = run_monte_carlo(case, samples=n, seed=7, sensitivity=None, keep_samples="all")
    (path,) = [p for p in mc.inputs if p.endswith("speed")]
    speeds = mc.inputs[path]
    assert speeds.shape == (n,) and np.ptp(speeds) > 0
    rest_x = mc.samples_of("car1-to-rest.rest_x")
    rest_y = mc.samples_of("car2-to-rest.rest_y")
    assert rest_x.shape == (n,) and rest_y.shape == (n,)
    for i, speed in enumerate(speeds):
        imp["state_1"]["speed"] = f"{float(speed)!r} m/s"
        single = {o.name: o.result for o in run_case(load_case_text(yaml.safe_dump(data)))}
        assert single["car1-to-rest"].rest_x[0] == pytest.approx(rest_x[i], rel=1e-9)
        assert single["car2-to-rest"].rest_y[0] == pytest.approx(rest_y[i], rel=1e-9)
    # the draws keep no time histories; they differ from one another
    assert np.ptp(rest_x) > 1e-3


def test_measured_rest_and_zones_appear_in_the_tables():
    (out,) = run_case(load_case(examples()["trajectory-loss-of-control"]))
    rows = {r[0]: r[1] for r in out.tables[0].rows}
    r = out.result
    miss = np.hypot(r.rest_x[0] - 92.0, r.rest_y[0] - 36.0)
    assert float(rows["distance simulated to measured rest"].si) == pytest.approx(miss, rel=1e-12)
    # the rest position lies on the verge (y > 3.5 m), so the energy method's friction is
    # the verge's there: its braking work is below μ_road m g L
    em = {r[0]: r[1] for r in out.tables[2].rows}
    length = float(em["straight-line run-out distance"].si)
    assert float(em["work: braking"].si) < 0.55 * 1450 * 9.80665 * length


def test_energy_method_on_a_straight_locked_skid_across_a_zone():
    # closed form: μ1 m g L1 + μ2 m g L2 = ½ m v² with the zone boundary at x = 10 m
    text = """
title: skid across a zone
reference: closed form
vehicles:
  car: {mass: 1500 kg, yaw_inertia: 2500 kg*m^2, length: 4.5 m, width: 1.8 m, wheelbase: 2.7 m, track_width: 1.5 m}
analyses:
  - type: trajectory
    vehicle: car
    tyre: {model: linear, cornering_stiffness_coefficient: 10, longitudinal_stiffness_coefficient: 10}
    cg_to_front_axle: 1.35 m
    cg_height: 0 m
    friction: 0.8
    zones: [{polygon: [[10 m, -5 m], [100 m, -5 m], [100 m, 5 m], [10 m, 5 m]], friction: 0.4}]
    forward_velocity: 72 km/h
"""
    (out,) = run_case(load_case_text(text))
    em = {r[0]: r[1] for r in out.tables[2].rows}
    g, m = 9.80665, 1500.0
    x_rest = 10.0 + (0.5 * 20.0**2 - 0.8 * g * 10.0) / (0.4 * g)
    assert out.result.rest_x[0] == pytest.approx(x_rest, rel=2e-3)
    # the energy method on the same line: 32 pieces, one straddles the boundary
    assert float(em["work of the resistances (energy method)"].si) == pytest.approx(
        0.5 * m * 20.0**2, rel=0.02
    )


@pytest.mark.parametrize("name", ["trajectory-s9-to-rest", "trajectory-loss-of-control"])
def test_figures_draw_without_warnings_and_reproducibly(name):
    from crashrecon.plots import svg_text

    outs = [o for o in run_case(load_case(examples()[name])) if o.type == "trajectory"]
    for o in outs:
        assert {f.name for f in o.figures} == {"scene", "time-histories", "animation"}
        for f in o.figures:
            if f.name == "animation":
                continue  # an SVG text, not a matplotlib figure (tests/test_animation.py)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                one, two = svg_text(f.draw("metric")), svg_text(f.draw("metric"))
            assert one == two
            assert "<svg" in one


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('forward_velocity: "5 m/s"', "not both"),
        ('rest_position: ["1 m"]', "rest_position needs two components"),
    ],
)
def test_cli_refuses_an_ambiguous_state_in_one_line(tmp_path, extra, message):
    from typer.testing import CliRunner

    from crashrecon.cli import app

    text = (
        examples()[EXAMPLE]
        .read_text(encoding="utf-8")
        .replace(
            '    brakes: [locked]\n    time_step: "3 ms"\n  - type: trajectory',
            f'    brakes: [locked]\n    time_step: "3 ms"\n    {extra}\n  - type: trajectory',
            1,
        )
    )
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2
    assert message in res.output
    assert "Traceback" not in res.output
