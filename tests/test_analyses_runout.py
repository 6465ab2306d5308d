"""Case-file adapter of the run-out energy balance (§11–12): example, CLI, errors, Monte Carlo."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from crashrecon.case import load_case_text
from crashrecon.cli import app
from crashrecon.core import runout
from crashrecon.core.constants import KILOPOND
from crashrecon.errors import CaseFileError, CrashReconError
from crashrecon.solve import examples, run_case

MKP = KILOPOND
EXAMPLE = "seed-s12-energy-balance"

CASE = """
title: t
description: d
reference: r
vehicles:
  car: {mass: "1200 kg", radius_of_gyration: "1.2 m", wheelbase: "2.6 m", track_width: "1.5 m"}
analyses:
  - type: runout_energy_balance
    name: rb
    rotation_work_model: additive_paper
    runouts:
      - vehicle: car
        speed_after: "12 m/s"
        yaw_rate_after: "1.5 rad/s"
        segments:
          - label: asphalt
            length: "8 m"
            slip_angle: "40 deg"
            friction: 0.7
            rolling_resistance: 0.015
            locked_fraction: 0
            yaw_change: "90 deg"
          - label: grass
            length: "6 m"
            slip_angle: "60 deg"
            locked_fraction: 0
            friction_curve: {speeds: ["0 m/s", "10 m/s", "20 m/s"], friction: [0.5, 0.45, 0.4]}
            grade: "3 %"
"""


def _only(text: str):
    (out,) = run_case(load_case_text(text, "yaml"))
    return out


def test_seed_s12_example_reproduces_the_paper():
    (out,) = run_case(load_case_text(examples()[EXAMPLE].read_text(), "yaml"))
    car1, car2 = out.result["car1"], out.result["car2"]
    # §12: 1225 + 1015 + 176 = 2416 m·kp (printed "2225", "3416": slips), against 2365
    assert car1["work"].rotation / MKP == pytest.approx(1225.0, abs=1e-9)
    assert car1["work"].total / MKP == pytest.approx(2416.0, abs=1e-9)
    assert car1["reconciliation"].impact_energy / MKP == pytest.approx(2365.0, abs=0.5)
    # car 2: 741 + 2698 + 144 + 150 = 3733 (printed 3734 with rotation 742); the example
    # gives §9's unrounded 6.168 m/s: 3702 (the rounded 6.17 gives 3703, printed 3704)
    assert car2["work"].total / MKP == pytest.approx(3734.0, abs=1.5)
    assert car2["reconciliation"].impact_energy / MKP == pytest.approx(3702.0, abs=1.5)
    assert out.result["collision"].initial_energy / MKP == pytest.approx(10400.0, rel=1e-12)
    assert out.result["collision"].deformation_energy / MKP == pytest.approx(4330.0, abs=5.0)
    assert not [c.name for c in out.checks if c.passed is False]
    assert out.tables and out.references and out.method and out.warnings  # rounded weight G
    for fig in out.figures:
        for units in ("si", "technical", "us"):
            assert fig.draw(units) is not None


def test_mixed_surfaces_against_the_core():
    out = _only(CASE)
    r = out.result["car"]
    radius = runout.tyre_sweep_radius(2.6, 1.5)
    segs = [
        runout.PathSegment(
            8.0,
            0.7,
            rolling_resistance=0.015,
            slip_angle=np.radians(40),
            rotation_arc=radius * np.pi / 2,
        ),
        runout.PathSegment(
            6.0,
            runout.FrictionCurve([0, 10, 20], [0.5, 0.45, 0.4]),
            slip_angle=np.radians(60),
            grade=0.03,
        ),
    ]
    back = runout.speed_from_runout(1200.0, segs)
    assert r["work"].total == pytest.approx(float(back.work.total), rel=1e-12)
    v_exp = runout.post_impact_speed(back.work.total, 1200.0, 1.5, 1.2)
    assert r["speed_from_runout"] == pytest.approx(float(v_exp), rel=1e-12)
    e_impact = runout.kinetic_energy(1200.0, 12.0, 1.5, 1.2).total
    assert r["reconciliation"].impact_energy == pytest.approx(float(e_impact))
    # the forward check: distance implied by the impact energy on the same path
    ve = np.sqrt(2 * e_impact / 1200.0)
    assert r["predicted_distance"] == pytest.approx(
        float(runout.runout_distance(ve, 1200.0, segs).distance), rel=1e-9
    )
    failed = [c.name for c in out.checks if c.passed is False]
    assert failed == [
        "car: run-out work agrees with the impact energy"
    ]  # 12 m/s is far too fast here


def test_skid_to_stop():
    text = """
title: t
description: d
reference: r
analyses:
  - type: skid_to_stop
    distance: "100 ft"
    drag_factor: 0.7
"""
    out = _only(text)
    assert out.result["speed"] == pytest.approx(float(runout.skid_speed(30.48, 0.7)), rel=1e-14)
    assert out.checks[0].passed
    text2 = text.replace(
        "drag_factor: 0.7", 'friction: 0.7\n    locked_fraction: 0.5\n    grade: "-2 %"'
    )
    out2 = _only(text2)
    f = runout.effective_drag_factor(0.7, 0.0, 0.0, 0.5)
    assert out2.result["speed"] == pytest.approx(
        float(runout.skid_speed(30.48, f, -0.02)), rel=1e-14
    )


def test_cli_solve_json(tmp_path):
    out = tmp_path / "r.json"
    res = CliRunner().invoke(
        app, ["solve", "--example", EXAMPLE, "--json", str(out), "--units", "technical"]
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    first = doc["analyses"][0]
    assert first["type"] == "runout_energy_balance"
    assert first["result"]["car1"]["work"]["total"] / MKP == pytest.approx(2416.0, abs=1e-9)
    assert all(c["passed"] is not False for a in doc["analyses"] for c in a["checks"])
    assert "2\u2009416 m·kp" in res.output  # thin-space digit groups


@pytest.mark.parametrize(
    ("change", "where"),
    [
        (("friction: 0.7\n", "friction: -0.7\n"), "friction"),
        (("friction: 0.7\n", "friction_preset: icy\n"), "friction_preset"),
        (
            ("friction: 0.7\n", "friction: 0.7\n            friction_preset: wet_asphalt\n"),
            "exactly one",
        ),
        (("[0.5, 0.45, 0.4]", "[0.5, 0.45]"), "pairs"),
        (
            ('["0 m/s", "10 m/s", "20 m/s"]', '["0 m/s", "10 m/s", "10 m/s"]'),
            "strictly increasing",
        ),
        (('length: "8 m"', 'length: "-8 m"'), "length"),
        (('length: "8 m"', 'rolling_distance: "8 m"'), "sideslip_distance"),
        (("vehicle: car", "vehicle: truck"), "unknown vehicle 'truck'"),
        (
            ('yaw_change: "90 deg"', 'yaw_change: "90 deg"\n            rotation_arc: "2 m"'),
            "not both",
        ),
        (('speed_after: "12 m/s"', 'speed_after: "12 m"'), "speed_after"),
        (('slip_angle: "40 deg"', 'slipangle: "40 deg"'), "slipangle"),
    ],
)
def test_bad_case_names_the_field(tmp_path, change, where):
    assert change[0] in CASE
    text = CASE.replace(*change, 1)
    with pytest.raises(CaseFileError, match=where):
        load_case_text(text, "yaml")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2
    assert where.split("'")[0].strip() in res.output and "analyses[0]" in res.output


def test_yaw_without_inertia_is_a_case_error():
    text = CASE.replace(', radius_of_gyration: "1.2 m"', "")
    with pytest.raises(CaseFileError, match="radius_of_gyration"):
        run_case(load_case_text(text, "yaml"))


def test_monte_carlo_through_the_adapter():
    from crashrecon.uncertainty import run_monte_carlo

    text = CASE.replace("friction: 0.7", "friction: {uniform: {low: 0.6, high: 0.8}}")
    mc = run_monte_carlo(load_case_text(text, "yaml"), 3000, seed=5, sensitivity=None)
    v = mc.samples_of("rb.car.speed_from_runout")
    assert v.shape == (3000,) and np.all(np.isfinite(v))
    nominal = _only(CASE).result["car"]["speed_from_runout"]
    assert float(np.mean(v)) == pytest.approx(float(nominal), rel=0.01)  # nearly linear in μ
    assert float(np.std(v)) > 0


def test_seed_s12_example_shows_the_energy_its_description_states():
    # the description says 3702 m·kp for car 2; the rounded 6.17 m/s printed 3703
    case = load_case_text(examples()[EXAMPLE].read_text(), "yaml")
    (out,) = run_case(case)
    e2 = float(out.result["car2"]["reconciliation"].impact_energy) / MKP
    assert round(e2) == 3702
    assert "against 3702" in " ".join(case.description.split())


def test_energy_check_notes_name_the_paper_cars_correctly():
    (out,) = run_case(load_case_text(examples()[EXAMPLE].read_text(), "yaml"))
    notes = [c.note for c in out.checks if c.name.endswith("agrees with the impact energy")]
    assert len(notes) == 2
    for note in notes:  # car 2's check used to cite only "its car 1"
        assert "its car 1" in note and "its car 2" in note


@pytest.mark.parametrize(
    ("weight", "rounding"), [("1224 kp", True), ("1600 kp", False)], ids=["2pc", "33pc"]
)
def test_weight_warning_mentions_the_paper_rounding_only_when_small(weight, rounding):
    # m·g = 1200 kp: 1224 kp is +2.0 % (like the paper's 1000 kp for 980.7), 1600 kp +33 %
    out = _only(
        CASE.replace('speed_after: "12 m/s"', f'speed_after: "12 m/s"\n        weight: "{weight}"')
    )
    (warning,) = [w for w in out.warnings if "off mass·g" in w]
    assert ("rounds G to 1000 kp" in warning) is rounding
    assert f"{float(weight.split()[0]) / 1200 - 1:+.1%}" in warning
    assert not [w for w in _only(CASE).warnings if "off mass·g" in w]  # no weight given


# ----------------------------------------------------------------------------- fast paths
MC_CASE = """
title: t
units: technical
vehicles:
  car1:
    mass: {normal: {mean: "100 kp*s^2/m", sd: "3 kp*s^2/m"}}
    radius_of_gyration: {uniform: {low: "1.2 m", high: "1.4 m"}}
  car2:
    mass: "100 kp*s^2/m"
    radius_of_gyration: "1.3 m"
analyses:
  - type: runout_energy_balance
    name: rb
    rotation_work_model: additive_paper
    runouts:
      - vehicle: car1
        speed_before: "12 m/s"
        velocity_after: ["6.0 m/s", {uniform: {low: "1.7 m/s", high: "1.9 m/s"}}]
        yaw_rate_after: "2.17 rad/s"
        weight: "1000 kp"
        segments:
          - rolling_distance: "8.8 m"
            sideslip_distance: {uniform: {low: "2.6 m", high: "3.2 m"}}
            friction: {uniform: {low: 0.30, high: 0.40}}
            rolling_resistance: {uniform: {low: 0.01, high: 0.02}}
            locked_fraction: 0
            rotation_arc: "3.5 m"
      - vehicle: car2
        speed_before: "8 m/s"
        velocity_after: ["6.0 m/s", "6.17 m/s"]
        segments:
          - length: {uniform: {low: "6 m", high: "7 m"}}
            slip_angle: "45 deg"
            locked_fraction: 0
            friction: 0.38
            kerb_height: "0.15 m"
          - length: "0 m"
            slip_angle: "SLIP"
            locked_fraction: 0
            friction: {uniform: {low: 0.3, high: 0.4}}
            rotation_arc: "1.95 m"
            kerb_loss: {uniform: {low: "0 m*kp", high: "20 m*kp"}}
"""


def _numbers(x, path="out", acc=None):
    """Every number and array of an analysis output, by path."""
    from crashrecon.output import AnalysisOutput, Check, Table, Value

    acc = {} if acc is None else acc
    if isinstance(x, AnalysisOutput):
        for name in ("result", "tables", "checks"):
            _numbers(getattr(x, name), f"{path}.{name}", acc)
    elif isinstance(x, (Table, Value, Check)) or dataclasses.is_dataclass(x):
        for f in dataclasses.fields(x):
            _numbers(getattr(x, f.name), f"{path}.{f.name}", acc)
    elif isinstance(x, dict):
        for k, val in x.items():
            _numbers(val, f"{path}[{k!r}]", acc)
    elif isinstance(x, (tuple, list)):
        for k, val in enumerate(x):
            _numbers(val, f"{path}[{k}]", acc)
    elif isinstance(x, (np.ndarray, np.generic, float)) and not isinstance(x, bool):
        acc[path] = np.asarray(x)
    return acc


def _solve(run, spec, case):
    try:
        return _numbers(run(spec, case))
    except CrashReconError as exc:
        return exc


@pytest.mark.parametrize("slip", ["30 deg", "0 deg"])  # 0°: the extension never stops
def test_monte_carlo_arrays_give_what_each_sample_gives_alone(slip):
    # one call on arrays of draws against one call per draw: every per-sample array of the
    # output holds, at each sample, the number of that sample's own solve (rtol 1e-12: the
    # same kernels, only the order of a few sums may differ); a failing draw fails alone
    from crashrecon.case import analysis_types
    from crashrecon.uncertainty import sample_inputs, substitute

    n = 12
    case = load_case_text(MC_CASE.replace("SLIP", slip), "yaml")
    draws = sample_inputs(case, n, np.random.default_rng(n))
    spec = substitute(case, draws).analyses[0]
    run = analysis_types()[spec.type].run
    together = _solve(run, spec, substitute(case, draws))
    alone = []
    for j in range(n):
        one = substitute(case, {path: float(x[j]) for path, x in draws.items()})
        alone.append(_solve(run, one.analyses[0], one))
    failed = np.array([isinstance(r, CrashReconError) for r in alone])
    if isinstance(together, CrashReconError):
        assert failed.any()
        assert any(type(r) is type(together) for r in alone if isinstance(r, CrashReconError))
        mask = getattr(together, "mask", None)
        if mask is not None and np.shape(mask) == (n,):
            assert np.array_equal(np.asarray(mask, dtype=bool), failed)
        return
    assert not failed.any()
    compared = 0
    for path, arr in together.items():
        if arr.shape != (n,) or not np.issubdtype(arr.dtype, np.floating):
            continue
        for j in range(n):
            if path in alone[j]:
                np.testing.assert_allclose(
                    arr[j], alone[j][path], rtol=1e-12, atol=0, err_msg=path
                )
                compared += 1
    assert compared >= 20 * n


# ------------------------------------------------------------- defaults, warnings, models
TRAP = """
title: t
vehicles:
  car: {mass: "1200 kg", radius_of_gyration: "1.2 m", wheelbase: "2.6 m", track_width: "1.5 m"}
analyses:
  - type: runout_energy_balance
    name: rb
    MODEL
    runouts:
      - vehicle: car
        segments:
          - {label: asphalt, length: 11 m, friction: 0.7, EXTRA}
"""


def _trap(model: str = "", extra: str = "yaw_change: 35 deg"):
    text = TRAP.replace("MODEL", model).replace("EXTRA", extra)
    return _only(text)


def test_a_segment_slides_by_default_as_skid_to_stop():
    # the trap of issue 12: {length: 11 m, friction: 0.7} used to give 0 work of the friction
    out = _trap(extra="")
    skid = float(runout.skid_speed(11.0, 0.7))  # skid_to_stop's default: locked_fraction 1
    assert out.result["car"]["speed_from_runout"] == pytest.approx(skid, rel=1e-12)
    assert not out.warnings


def test_rotation_models_coupled_by_default_and_the_paper_on_request():
    mu, g, m = 0.7, 9.80665, 1200.0
    arc = float(runout.rotation_arc(np.radians(35.0), runout.tyre_sweep_radius(2.6, 1.5)))
    coupled = _trap()
    paper = _trap("rotation_work_model: additive_paper")
    # additive §12: μ m g (L + arc), in closed form
    v_paper = math.sqrt(2 * mu * g * (11.0 + arc))
    assert paper.result["car"]["speed_from_runout"] == pytest.approx(v_paper, rel=1e-12)
    # coupled: above the plain skid, below the additive sum; equal to its own slide's energy
    v_skid = math.sqrt(2 * mu * g * 11.0)
    v_coupled = float(coupled.result["car"]["speed_from_runout"])
    assert v_skid < v_coupled < v_paper
    slide = coupled.result["car"]["coupled_slide"]
    assert float(coupled.result["car"]["work"].total) == pytest.approx(
        mu * m * g * float(slide.sliding_distance), rel=1e-12
    )
    # each run shows the other model beside it, with the difference
    for out, other in ((coupled, "additive_paper"), (paper, "coupled")):
        assert float(out.result["car"][other]["speed_from_runout"]) == pytest.approx(
            v_paper if other == "additive_paper" else v_coupled, rel=1e-9
        )
        (table,) = [t for t in out.tables if t.title.startswith("Rotation work: coupled")]
        assert table.columns[-1] == "coupled − additive"
        rows = {r[0]: r for r in table.rows}
        speed = rows["car: speed just after the impact from the run-out"]
        assert float(speed[3].si) == pytest.approx(v_coupled - v_paper, rel=1e-9)


def test_a_segment_where_the_friction_does_no_work_is_warned_everywhere(tmp_path):
    extra = "locked_fraction: 0, rolling_resistance: 0.015"
    out = _trap("rotation_work_model: additive_paper", extra)
    (warning,) = out.warnings
    assert "segment 1 (asphalt)" in warning and "friction does no work" in warning
    # with a slip angle or sliding tyres the friction works: no warning
    assert not _trap(extra="locked_fraction: 0, slip_angle: 30 deg").warnings
    path, js = tmp_path / "c.yaml", tmp_path / "r.json"
    path.write_text(TRAP.replace("MODEL", "").replace("EXTRA", extra))
    res = CliRunner().invoke(app, ["solve", str(path), "--json", str(js)])
    assert res.exit_code == 0, res.output
    assert "friction does no work" in " ".join(res.output.split())
    (doc,) = json.loads(js.read_text())["analyses"]
    assert any("segment 1 (asphalt)" in w for w in doc["warnings"])


def test_rolling_inputs_without_locked_fraction_are_warned():
    out = _trap(extra="rolling_resistance: 0.015")
    (warning,) = out.warnings
    assert "locked_fraction not given" in warning and "segment 1 (asphalt)" in warning


@pytest.mark.parametrize(
    ("extra", "vehicle", "where"),
    [
        ("yaw_change: 35 deg, locked_fraction: 0.5", None, "locked_fraction 0.5"),
        ("yaw_change: 35 deg, sweep_radius: 1.5 m", ', wheelbase: "2.6 m"', "wheelbase"),
    ],
)
def test_coupled_model_refuses_what_it_does_not_model(extra, vehicle, where):
    text = TRAP.replace("MODEL", "").replace("EXTRA", extra)
    if vehicle:
        text = text.replace(vehicle, "")
    with pytest.raises(CaseFileError, match=where):
        run_case(load_case_text(text, "yaml"))
    # the paper's estimate does not need it
    assert _only(
        text.replace("    runouts:", "    rotation_work_model: additive_paper\n    runouts:")
    )
