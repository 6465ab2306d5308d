"""The three-step adapters of chain_sequential, chain_spring, rail_crossing,
pedestrian_throw, compare and cfc_filter, and Monte Carlo over them: only
inputs and compute run on the draws, and the samples are those of the method's
closed forms (or of a direct core call, draw by draw) on the drawn inputs."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import crashrecon.uncertainty as unc
from crashrecon.adapter import Adapter
from crashrecon.case import analysis_types, load_case_text
from crashrecon.core import chain, rail
from crashrecon.core.agreement import coverage_factor
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.solve import examples, run_case

G = STANDARD_GRAVITY
TYPES = (
    "chain_sequential",
    "chain_spring",
    "rail_crossing",
    "pedestrian_throw",
    "compare",
    "cfc_filter",
)


@pytest.mark.parametrize("name", TYPES)
def test_my_types_are_three_step_adapters(name):
    adapter = analysis_types()[name].adapter
    assert isinstance(adapter, Adapter), name
    # checks are stated apart from the presentation (Monte Carlo counts them draw by draw)
    assert type(adapter).checks is not Adapter.checks, name


def _only_inputs_and_compute(monkeypatch, adapter_type: str) -> list[int]:
    """Count the presentations of ``adapter_type`` and forbid the old whole-runner path."""
    cls = type(analysis_types()[adapter_type].adapter)
    presented: list[int] = []
    real = cls.present

    def counting(self, *args):
        presented.append(1)
        return real(self, *args)

    def no_arrays_in_models(*args, **kwargs):  # the old path put arrays into the specs
        raise AssertionError("arrays were put into the pydantic models")

    monkeypatch.setattr(cls, "present", counting)
    monkeypatch.setattr(unc, "substitute", no_arrays_in_models)
    return presented


# --- chain_sequential ---------------------------------------------------------------

CHAIN = """
title: chain in three steps
vehicles:
  a: {mass: {normal: {mean: 1500 kg, sd: 60 kg}}}
  b: {mass: 1200 kg}
  c: {mass: {uniform: {low: 900 kg, high: 1100 kg}}}
analyses:
  - type: chain_sequential
    name: two
    vehicles: [a, b]
    velocities: [{uniform: {low: 50 km/h, high: 70 km/h}}, 10 km/h]
    restitution: {uniform: {low: 0.1, high: 0.3}}
  - type: chain_sequential
    name: three
    vehicles: [a, b, c]
    velocities: [60 km/h, {uniform: {low: 25 km/h, high: 35 km/h}}, 0 km/h]
    restitution: 0.2
    pair_restitution: [{uniform: {low: 0.1, high: 0.3}}, 0.15]
    gaps: [{uniform: {low: 0.5 m, high: 2 m}}, 1 m]
    front_stiffness: {a: {uniform: {low: 1000 kN/m, high: 1400 kN/m}}, b: 1200 kN/m}
    rear_stiffness: {b: 900 kN/m, c: 800 kN/m}
"""


def test_chain_sequential_inputs_only_read_values_with_their_paths():
    case = unc.nominal_case(load_case_text(CHAIN))
    x = analysis_types()["chain_sequential"].adapter.inputs(case.analyses[1], case)
    assert x.paths["m0"] == "vehicles.a.mass" and x.paths["m2"] == "vehicles.c.mass"
    assert x.paths["v1"] == "analyses.three.velocities[1]"
    assert x.paths["k0"] == "analyses.three.pair_restitution[0]"
    assert x.paths["gap0"] == "analyses.three.gaps[0]"
    assert x.paths["front.a"] == "analyses.three.front_stiffness.a"
    assert x.paths["rear.c"] == "analyses.three.rear_stiffness.c"
    assert x.m1 == 1200.0 and x.v2 == 0.0 and x.k1 == 0.15


def test_chain_sequential_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    presented = _only_inputs_and_compute(monkeypatch, "chain_sequential")
    mc = unc.run_monte_carlo(
        load_case_text(CHAIN), 6_000, seed=3, chunk_size=2_000, sensitivity=None
    )
    assert len(presented) == 2  # the nominal presentation of each analysis, not per chunk
    assert not mc.invalid
    ma, mc_ = mc.inputs["vehicles.a.mass"], mc.inputs["vehicles.c.mass"]
    # two cars, one impact: the collinear closed form (§2–4), written out here
    v1, k = mc.inputs["analyses.two.velocities[0]"], mc.inputs["analyses.two.restitution"]
    mb, v2 = 1200.0, 10 / 3.6
    u = (ma * v1 + mb * v2) / (ma + mb)
    after_a = u - k * mb * (v1 - v2) / (ma + mb)
    after_b = u + k * ma * (v1 - v2) / (ma + mb)
    loss = 0.5 * (1 - k**2) * ma * mb / (ma + mb) * (v1 - v2) ** 2
    np.testing.assert_allclose(mc.samples_of("two.a.velocity_after"), after_a, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("two.b.velocity_after"), after_b, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("two.chain.energy_loss"), loss, rtol=1e-12)
    # three cars with gaps and stiffness: a direct scalar core call on each draw
    vb = mc.inputs["analyses.three.velocities[1]"]
    k0 = mc.inputs["analyses.three.pair_restitution[0]"]
    gap = mc.inputs["analyses.three.gaps[0]"]
    ca = mc.inputs["analyses.three.front_stiffness.a"]
    got_c = mc.samples_of("three.c.velocity_after")
    got_share = mc.samples_of("three.b.energy_share")
    for i in np.linspace(0, 5_999, 25).astype(int):
        one = chain.sequential_impacts(
            [ma[i], 1200.0, mc_[i]],
            [60 / 3.6, vb[i], 0.0],
            [k0[i], 0.15],
            gaps=[gap[i], 1.0],
            front_stiffness=[ca[i], 1.2e6, 1.0],
            rear_stiffness=[1.0, 9e5, 8e5],
        )
        assert got_c[i] == pytest.approx(float(one.velocities_after[2]), rel=1e-12)
        assert got_share[i] == pytest.approx(float(one.energy_share[1]), rel=1e-12, abs=1e-15)
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["two.a.velocity_after"] == "speed"
    assert kinds["three.b.energy_absorbed"] == "energy"  # declared by the core result


def test_chain_sequential_one_drawn_row_meets_constant_rows():
    """Drawn masses with fixed speeds: every row is stacked to the samples' shape (a
    constant row of shape (3,) must not broadcast against drawn (3, 1) to (3, 3))."""
    text = examples()["seed-s8-chain"].read_text()
    text = text.replace(
        'car3:\n    mass: "200 kp*s^2/m"',
        'car3:\n    mass: {normal: {mean: "200 kp*s^2/m", sd: "10 kp*s^2/m"}}',
    )
    case = load_case_text(text)
    case = dataclasses.replace(case, analyses=case.analyses[1:2])
    mc = unc.run_monte_carlo(case, 1_000, seed=1, chunk_size=1_000, sensitivity=None)
    assert not mc.invalid
    m3 = mc.inputs["vehicles.car3.mass"]
    m = 200 * G
    # car 3 into car 2 (k = 0.2), then car 2 into car 1: the collinear formula twice
    v3, v2, v1, k = 50 / 3.6, 30 / 3.6, 10 / 3.6, 0.2
    u = (m3 * v3 + m * v2) / (m3 + m)
    v2a = u + k * m3 * (v3 - v2) / (m3 + m)
    u2 = (v2a + v1) / 2
    v1a = u2 + k * (v2a - v1) / 2
    np.testing.assert_allclose(mc.samples_of("car3-first.car1.velocity_after"), v1a, rtol=1e-12)


def test_chain_spring_monte_carlo_sets_every_draw_aside_with_the_reason(monkeypatch):
    presented = _only_inputs_and_compute(monkeypatch, "chain_spring")
    text = (
        examples()["seed-s8-chain"]
        .read_text()
        .replace(
            'velocities: ["50 km/h", "30 km/h", "10 km/h"]\n    crush',
            'velocities: [{uniform: {low: "45 km/h", high: "55 km/h"}}, "30 km/h", "10 km/h"]\n'
            "    crush",
        )
    )
    case = load_case_text(text)
    case = dataclasses.replace(case, analyses=case.analyses[:1])
    x = analysis_types()["chain_spring"].adapter.inputs(case.analyses[0], unc.nominal_case(case))
    assert x.paths["front0.stiffness"] == "analyses.simultaneous.crush.stiffness"
    assert x.paths["v0"] == "analyses.simultaneous.velocities[0]"
    mc = unc.run_monte_carlo(case, 200, seed=1, chunk_size=100, sensitivity=None)
    (bad,) = mc.invalid
    assert bad.count == 200
    assert "Monte Carlo is not supported" in json.dumps(mc.to_dict()["invalid"])
    assert len(presented) <= 1  # at most the nominal presentation


# --- pedestrian_throw ------------------------------------------------------------

PEDESTRIAN = """
title: pedestrian in three steps
vehicles:
  car: {mass: {normal: {mean: 1400 kg, sd: 50 kg}}}
analyses:
  - type: pedestrian_throw
    name: p
    throw_distance: {uniform: {low: 15 m, high: 17 m}}
    friction: {uniform: {low: 0.6, high: 0.8}}
    launch_height: {uniform: {low: 0.8 m, high: 1.1 m}}
    launch_angle: {uniform: {low: 0 deg, high: 10 deg}}
    vehicle: car
    body_mass: {uniform: {low: 60 kg, high: 90 kg}}
    fit_residual: {normal: {mean: 0, sd: 1}}
    fits:
      - name: made-up
        coefficient: 10.0
        exponent: 0.5
        speed_unit: km/h
        distance_unit: m
        scatter: "3 km/h"
        valid_from: "5 m"
        valid_to: "40 m"
        source: "a fit made up for this test (no published numbers)"
"""


def test_pedestrian_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    presented = _only_inputs_and_compute(monkeypatch, "pedestrian_throw")
    mc = unc.run_monte_carlo(
        load_case_text(PEDESTRIAN), 8_000, seed=4, chunk_size=2_000, sensitivity=None
    )
    assert len(presented) == 1 and not mc.invalid
    p = "analyses.p."
    s, mu = mc.inputs[p + "throw_distance"], mc.inputs[p + "friction"]
    h, z = mc.inputs[p + "launch_height"], mc.inputs[p + "fit_residual"]
    m_car, m_body = mc.inputs["vehicles.car.mass"], mc.inputs[p + "body_mass"]
    # Searle's bounds and Collins' forward projection, closed forms (docs/methods.md)
    v_max = np.sqrt(2 * mu * G * (s - mu * h))
    v_min = v_max / np.sqrt(1 + mu**2)
    collins = np.sqrt(2 * mu * G) * (np.sqrt(s + mu * h) - np.sqrt(mu * h))
    np.testing.assert_allclose(mc.samples_of("p.searle.speed_min"), v_min, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("p.searle.speed_max"), v_max, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("p.collins_speed"), collins, rtol=1e-12)
    # the fit a s^b + z σ, its units km/h and m
    fit = (10.0 * np.sqrt(s) + z * 3.0) / 3.6
    np.testing.assert_allclose(mc.samples_of("p.fit_made-up.speed"), fit, rtol=1e-12)
    # the vehicle's speed from the launch speed, a plastic primary impact
    np.testing.assert_allclose(
        mc.samples_of("p.vehicle_speed.searle_max"),
        v_max * (m_car + m_body) / m_car,
        rtol=1e-12,
    )
    kinds = {st.path: st.kind for st in mc.stats}
    assert kinds["p.searle.speed_min"] == "speed" and kinds["p.collins_speed"] == "speed"
    # keyed by model, so named by no field: the ResultMap's declared kind
    for model in ("searle_min", "searle_max", "collins"):
        assert kinds[f"p.vehicle_speed.{model}"] == "speed", model


# --- rail_crossing ------------------------------------------------------------------


def _rail_case():
    text = examples()["seed-s13-train-bus"].read_text()
    for old, new in (
        ('drag_force: "400 kp"', 'drag_force: {normal: {mean: "400 kp", sd: "40 kp"}}'),
        ('distance: "50 m"', 'distance: {uniform: {low: "45 m", high: "55 m"}}'),
        ('vehicle_speed: "18 m/s"', 'vehicle_speed: {normal: {mean: "18 m/s", sd: "1 m/s"}}'),
        ('train_speed: "15 km/h"', 'train_speed: {uniform: {low: "14 km/h", high: "16 km/h"}}'),
        (
            'sliding_resistance: "1825 kp"',
            'sliding_resistance: {normal: {mean: "1825 kp", sd: "50 kp"}}',
        ),
        ("friction_preset: lubricated", "friction: {uniform: {low: 0.25, high: 0.35}}"),
    ):
        assert old in text, old
        text = text.replace(old, new)
    return load_case_text(text)


def test_rail_inputs_only_read_values_with_their_paths():
    case = unc.nominal_case(_rail_case())
    x = analysis_types()["rail_crossing"].adapter.inputs(case.analyses[0], case)
    p = "analyses.s13-train-bus."
    assert x.paths["m2"] == "vehicles.train.mass" and x.paths["m1"] == "vehicles.bus.mass"
    assert x.paths["mu"] == p + "vehicle_friction.friction"
    assert x.paths["train_speed"] == p + "train_speed"
    assert x.paths["sliding_resistance"] == p + "sliding_resistance"


def test_rail_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    presented = _only_inputs_and_compute(monkeypatch, "rail_crossing")
    mc = unc.run_monte_carlo(_rail_case(), 600, seed=5, chunk_size=200, sensitivity=None)
    assert len(presented) == 1 and not mc.invalid
    p = "analyses.s13-train-bus."
    m2, m1 = 15000 * G, 1000 * G
    v2, v1 = mc.inputs[p + "train_speed"], mc.inputs[p + "vehicle_speed"]
    s, drag = mc.inputs[p + "distance"], mc.inputs[p + "drag_force"]
    # momentum along the rails, closed form (§13)
    u = (m2 * v2 + m1 * v1 * math.cos(math.radians(125))) / (m1 + m2)
    name = "s13-train-bus"
    np.testing.assert_allclose(mc.samples_of(f"{name}.impact.common_velocity"), u, rtol=1e-12)
    np.testing.assert_allclose(
        mc.samples_of(f"{name}.energy_balance.kinetic_energy"), 0.5 * (m1 + m2) * u**2, rtol=1e-12
    )
    # the rest by direct core calls on the drawn arrays
    res = rail.RailResistances(
        train_mass=m2,
        vehicle_mass=m1,
        train_rolling_resistance=2.5 * 1e-3,
        grade=-0.006,
        drag_force=drag,
        grade_on_vehicle=False,
    )
    need = rail.required_sliding_resistance(u, s, res)
    np.testing.assert_allclose(
        mc.samples_of(f"{name}.energy_balance.sliding_resistance"),
        need.sliding_resistance,
        rtol=1e-12,
    )
    mu = mc.inputs[p + "vehicle_friction.friction"]
    implied = rail.train_speed_for_distance(s, v1, math.radians(125), res, mu)
    np.testing.assert_allclose(
        mc.samples_of(f"{name}.from_vehicle_friction.train_speed"), implied.train_speed, rtol=1e-12
    )
    kinds = {st.path: st.kind for st in mc.stats}
    assert kinds[f"{name}.energy_balance.sliding_resistance"] == "force"
    assert kinds[f"{name}.runout_at_tested_speed.total"] == "energy"
    assert kinds[f"{name}.friction_scale.scale"] == "dimensionless"


# --- compare ------------------------------------------------------------------------

COMPARE = """
title: compare in three steps
vehicles: {}
analyses:
  - type: compare
    name: v
    quantity: speed of car 1
    kind: speed
    estimates:
      - {label: a, value: {normal: {mean: 50 km/h, sd: 2 km/h}}, standard_uncertainty: {uniform: {low: 1 km/h, high: 3 km/h}}}
      - {label: b, value: {normal: {mean: 52 km/h, sd: 2 km/h}}, tolerance: "10 %"}
      - {label: edr, value: 51 km/h, edr: speed}
"""


def test_compare_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    case = load_case_text(COMPARE)
    x = analysis_types()["compare"].adapter.inputs(case.analyses[0], unc.nominal_case(case))
    assert x.paths["value0"] == "analyses.v.estimates[0].value"
    assert x.paths["u0"] == "analyses.v.estimates[0].standard_uncertainty"
    assert x.paths["tol1"] == "analyses.v.estimates[1].tolerance[1]"
    presented = _only_inputs_and_compute(monkeypatch, "compare")
    mc = unc.run_monte_carlo(case, 4_000, seed=6, chunk_size=1_000, sensitivity=None)
    assert len(presented) == 1 and not mc.invalid
    a, b = mc.inputs["analyses.v.estimates[0].value"], mc.inputs["analyses.v.estimates[1].value"]
    ua = mc.inputs["analyses.v.estimates[0].standard_uncertainty"]
    ub = np.abs(b) * 0.10 / math.sqrt(3)  # a ±10 % bound as a rectangular distribution
    ue = (1 / 3.6) / math.sqrt(3)  # 49 CFR 563: ±1 km/h
    k = coverage_factor(0.9)
    agree = (
        (np.abs(b - a) <= k * np.hypot(ua, ub))
        & (np.abs(51 / 3.6 - a) <= k * np.hypot(ua, ue))
        & (np.abs(51 / 3.6 - b) <= k * np.hypot(ub, ue))
    )
    np.testing.assert_array_equal(mc.samples_of("v.all_agree"), agree)


# --- cfc_filter ---------------------------------------------------------------------


def test_cfc_filter_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    text = examples()["nhtsa-10146-cfc-filter"].read_text()
    text = text.replace('mass: "1719 kg"', 'mass: {normal: {mean: "1719 kg", sd: "10 kg"}}')
    case = load_case_text(text)
    case = dataclasses.replace(case, analyses=case.analyses[:1])
    (single,) = run_case(unc.nominal_case(case))
    presented = _only_inputs_and_compute(monkeypatch, "cfc_filter")
    mc = unc.run_monte_carlo(case, 50, seed=1, chunk_size=25, sensitivity=None)
    assert len(presented) == 1 and not mc.invalid
    # one measured record: nothing drawn reaches the filter, the result is the single solve's
    (out,) = mc.outputs
    np.testing.assert_array_equal(out.result.filtered, single.result.filtered)
    assert [c.name for c in out.checks] == [c.name for c in single.checks]
