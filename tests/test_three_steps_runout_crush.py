"""The run-out and crush types in three steps (crashrecon.adapter): Monte Carlo runs only
inputs and compute on the drawn arrays, and its samples are the physics of those draws."""

from __future__ import annotations

import numpy as np
import pytest

import crashrecon.uncertainty as unc
from crashrecon.adapter import Adapter
from crashrecon.case import analysis_types, load_case_text
from crashrecon.core import crush
from crashrecon.core.constants import STANDARD_GRAVITY as G
from crashrecon.errors import CaseFileError

TYPES = (
    "runout_energy_balance",
    "skid_to_stop",
    "crush_energy",
    "crush_delta_v",
    "crush_stiffness_fit",
)


@pytest.mark.parametrize("name", TYPES)
def test_types_are_three_step_adapters(name):
    assert isinstance(analysis_types()[name].adapter, Adapter)


def _mc_without_presentation(monkeypatch, text, n=3000, seed=3):
    """Monte Carlo of ``text`` with every presentation counted and the old path refused."""
    presented = []
    for name in TYPES:
        cls = type(analysis_types()[name].adapter)
        real = cls.present

        def counting(self, *args, _real=real):
            presented.append(type(self).__name__)
            return _real(self, *args)

        monkeypatch.setattr(cls, "present", counting)
    monkeypatch.setattr(unc, "substitute", lambda *a, **k: pytest.fail("whole-runner path"))
    case = load_case_text(text, "yaml")
    mc = unc.run_monte_carlo(case, n, seed=seed, chunk_size=1000, sensitivity=None)
    analyses = len(case.analyses)
    assert len(presented) == analyses  # the nominal presentation only, not once per chunk
    return mc


RUNOUT = """
title: run-out in three steps
vehicles:
  car: {mass: {normal: {mean: 1300 kg, sd: 40 kg}}, radius_of_gyration: {uniform: {low: 1.1 m, high: 1.3 m}}}
analyses:
  - type: runout_energy_balance
    name: rb
    rotation_work_model: additive_paper
    tolerance: 0.5
    runouts:
      - vehicle: car
        speed_after: {normal: {mean: 14 m/s, sd: 0.5 m/s}}
        yaw_rate_after: {uniform: {low: 0.5 rad/s, high: 1.0 rad/s}}
        segments:
          - length: {uniform: {low: 14 m, high: 16 m}}
            friction: {uniform: {low: 0.6, high: 0.8}}
"""


def test_runout_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    mc = _mc_without_presentation(monkeypatch, RUNOUT)
    assert not mc.invalid
    p = "analyses.rb.runouts[0]"
    m, k = mc.inputs["vehicles.car.mass"], mc.inputs["vehicles.car.radius_of_gyration"]
    length, mu = mc.inputs[f"{p}.segments[0].length"], mc.inputs[f"{p}.segments[0].friction"]
    v_after, omega = mc.inputs[f"{p}.speed_after"], mc.inputs[f"{p}.yaw_rate_after"]
    # closed form: locked wheels on the level, W = μ m g L = m/2 (v'² + k² ω'²)
    work = mu * m * G * length
    np.testing.assert_allclose(mc.samples_of("rb.car.work.total"), work, rtol=1e-12)
    np.testing.assert_allclose(
        mc.samples_of("rb.car.speed_from_runout"),
        np.sqrt(2 * mu * G * length - k**2 * omega**2),
        rtol=1e-12,
    )
    impact = 0.5 * m * (v_after**2 + k**2 * omega**2)
    np.testing.assert_allclose(
        mc.samples_of("rb.car.reconciliation.relative_difference"),
        (work - impact) / impact,
        rtol=1e-9,  # a difference of two energies: its round-off is relative to either
        atol=1e-12,
    )
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["rb.car.work.total"] == "energy" and kinds["rb.car.speed_from_runout"] == "speed"
    # the check is counted draw by draw: |ΔE/E| <= 0.5 fails where the two disagree
    (out,) = mc.outputs
    agree = next(c for c in out.checks if "agrees" in c.name)
    rel = (work - impact) / impact
    assert agree.draws == rel.size and agree.failed_draws == int(np.sum(np.abs(rel) > 0.5))


SKID = """
title: skid in three steps
vehicles: {}
analyses:
  - type: skid_to_stop
    name: skid
    distance: {uniform: {low: 20 m, high: 24 m}}
    friction: {uniform: {low: 0.6, high: 0.8}}
    rolling_resistance: {uniform: {low: 0.01, high: 0.02}}
    slip_angle: {uniform: {low: 0 deg, high: 20 deg}}
    locked_fraction: {uniform: {low: 0.7, high: 1.0}}
    grade: {uniform: {low: -0.05, high: 0.05}}
    end_speed: {uniform: {low: 0 m/s, high: 5 m/s}}
"""


def test_skid_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    mc = _mc_without_presentation(monkeypatch, SKID)
    x = {k.rpartition(".")[2]: a for k, a in mc.inputs.items()}
    lam, mu, beta = x["locked_fraction"], x["friction"], x["slip_angle"]
    f = lam * mu + (1 - lam) * (mu * np.abs(np.sin(beta)) + x["rolling_resistance"] * np.cos(beta))
    theta = np.arctan(x["grade"])
    speed = np.sqrt(
        x["end_speed"] ** 2 + 2 * G * x["distance"] * (f * np.cos(theta) + np.sin(theta))
    )
    np.testing.assert_allclose(mc.samples_of("skid.drag_factor"), f, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("skid.speed"), speed, rtol=1e-12)
    assert {s.path: s.kind for s in mc.stats}["skid.speed"] == "speed"


CRUSH = """
title: crush in three steps
vehicles:
  a: {mass: {normal: {mean: 1400 kg, sd: 30 kg}}}
  b: {mass: 1200 kg}
analyses:
  - type: crush_energy
    name: ce
    vehicle: a
    crush_profile: [{uniform: {low: 0.18 m, high: 0.22 m}}, 0.3 m, 0.3 m, 0.2 m]
    damage_width: {uniform: {low: 1.4 m, high: 1.6 m}}
    stiffness_a: {normal: {mean: 50000 N/m, sd: 5000 N/m}}
    stiffness_b: 800000 N/m^2
    force_angle: {uniform: {low: 0 deg, high: 20 deg}}
  - type: crush_delta_v
    name: dv
    vehicle_1: a
    vehicle_2: b
    restitution: {uniform: {low: 0.0, high: 0.2}}
    damage_1:
      crush_profile: [0.2 m, {uniform: {low: 0.25 m, high: 0.35 m}}, 0.3 m, 0.2 m]
      damage_width: 1.5 m
      stiffness_a: 50000 N/m
      stiffness_b: {normal: {mean: 800000 N/m^2, sd: 50000 N/m^2}}
    damage_2:
      crush_profile: [0.1 m, 0.2 m, 0.2 m, 0.1 m]
      damage_width: 1.4 m
      stiffness_a: 40000 N/m
      stiffness_b: 600000 N/m^2
  - type: crush_stiffness_fit
    name: fit
    tests:
      - {mass: {normal: {mean: 2263 kg, sd: 10 kg}}, speed: 24.6 km/h, damage_width: 2017 mm,
         average_crush: {uniform: {low: 130 mm, high: 150 mm}}}
      - {mass: 2267 kg, speed: {normal: {mean: 40.4 km/h, sd: 0.5 km/h}}, damage_width: 2017 mm,
         average_crush: 284 mm}
      - {mass: 2267 kg, speed: 48.3 km/h, damage_width: 2017 mm, average_crush: 340 mm}
"""


def test_crush_monte_carlo_runs_only_inputs_and_compute(monkeypatch):
    mc = _mc_without_presentation(monkeypatch, CRUSH)
    x = mc.inputs
    m1 = x["vehicles.a.mass"]
    # crush_energy: the core on the drawn profile, and EES = sqrt(2E/m)
    profile = np.stack(np.broadcast_arrays(x["analyses.ce.crush_profile[0]"], 0.3, 0.3, 0.2), -1)
    e = crush.crush_energy(
        profile,
        x["analyses.ce.damage_width"],
        x["analyses.ce.stiffness_a"],
        8e5,
        force_angle=x["analyses.ce.force_angle"],
    ).energy
    np.testing.assert_allclose(mc.samples_of("ce.crush_energy.energy"), e, rtol=1e-12)
    np.testing.assert_allclose(mc.samples_of("ce.energy_equivalent_speed"), np.sqrt(2 * e / m1))
    # crush_delta_v: E1 + E2 = (1 − k²)/2 · μ v_c², |ΔV1| = (1 + k) m2/(m1 + m2) v_c
    p1 = np.stack(
        np.broadcast_arrays(0.2, x["analyses.dv.damage_1.crush_profile[1]"], 0.3, 0.2), -1
    )
    e1 = crush.crush_energy(p1, 1.5, 5e4, x["analyses.dv.damage_1.stiffness_b"]).energy
    e2 = crush.crush_energy([0.1, 0.2, 0.2, 0.1], 1.4, 4e4, 6e5).energy
    k, m2 = x["analyses.dv.restitution"], 1200.0
    vc = np.sqrt(2 * (e1 + e2) * (m1 + m2) / ((1 - k**2) * m1 * m2))
    np.testing.assert_allclose(mc.samples_of("dv.delta_v.closing_speed"), vc, rtol=1e-12)
    np.testing.assert_allclose(
        mc.samples_of("dv.delta_v.delta_v1"), (1 + k) * m2 / (m1 + m2) * vc, rtol=1e-12
    )
    # crush_stiffness_fit: least squares of speed on crush, A = m b0 b1/L, B = m b1²/L
    speed = np.stack(
        np.broadcast_arrays(24.6 / 3.6, x["analyses.fit.tests[1].speed"], 48.3 / 3.6), -1
    )
    c = np.stack(np.broadcast_arrays(x["analyses.fit.tests[0].average_crush"], 0.284, 0.340), -1)
    mass = np.stack(np.broadcast_arrays(x["analyses.fit.tests[0].mass"], 2267.0, 2267.0), -1)
    cm, vm = c.mean(-1, keepdims=True), speed.mean(-1, keepdims=True)
    b1 = np.sum((c - cm) * (speed - vm), -1) / np.sum((c - cm) ** 2, -1)
    b0 = vm[..., 0] - b1 * cm[..., 0]
    m_ref, width = mass.mean(-1), 2.017
    np.testing.assert_allclose(mc.samples_of("fit.crush_slope"), b1, rtol=1e-9)
    np.testing.assert_allclose(
        mc.samples_of("fit.coefficients.stiffness_a"), m_ref * b0 * b1 / width, rtol=1e-9
    )
    np.testing.assert_allclose(
        mc.samples_of("fit.coefficients.stiffness_b"), m_ref * b1**2 / width, rtol=1e-9
    )
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["fit.coefficients.stiffness_a"] == "force_per_width"
    assert (
        kinds["dv.delta_v.closing_speed"] == "speed"
        and kinds["ce.crush_energy.energy"] == "energy"
    )


def test_runout_inputs_read_every_drawn_value_with_its_path():
    text = RUNOUT.replace(
        "        segments:\n",
        "        end_speed: {uniform: {low: 0 m/s, high: 1 m/s}}\n        segments:\n",
    )
    case = load_case_text(text, "yaml")
    spec = case.analyses[0]
    adapter = analysis_types()["runout_energy_balance"].adapter
    x = adapter.inputs(spec, unc.nominal_case(case))
    assert x.paths["0.end_speed"] == "analyses.rb.runouts[0].end_speed"
    assert x.paths["0.0.friction"] == "analyses.rb.runouts[0].segments[0].friction"
    assert x.paths["0.radius_of_gyration"] == "vehicles.car.radius_of_gyration"
    drawn = set(unc.sample_inputs(case, 2, np.random.default_rng(0)))
    assert "analyses.rb.runouts[0].end_speed" in drawn
    adapter.check_uncertain(spec, x, drawn)  # none refused: each drawn value is read
    with pytest.raises(CaseFileError, match="cannot be uncertain"):
        adapter.check_uncertain(spec, x, {"analyses.rb.runouts[0].segments[0].not_read"})
