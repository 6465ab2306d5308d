"""Case-file adapters of planar impacts: examples, CLI, errors, Monte Carlo."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from crashrecon.case import load_case_text
from crashrecon.cli import app
from crashrecon.core import planar
from crashrecon.core.constants import TECHNICAL_MASS_UNIT
from crashrecon.display import format_cell
from crashrecon.errors import CaseFileError
from crashrecon.solve import examples, run_case

MINE = ("seed-s9-right-angle", "seed-s10-oblique", "planar-sideswipe-sliding")
MKP = TECHNICAL_MASS_UNIT  # J per m·kp
TEXT = {name: examples()[name].read_text() for name in MINE}


def _out(name):
    return {o.name: o for o in run_case(load_case_text(TEXT[name], "yaml"))}


@pytest.mark.parametrize("name", MINE)
def test_my_examples_run_clean(name):
    outputs = _out(name)
    assert outputs
    for out in outputs.values():
        assert not [c.name for c in out.checks if c.passed is False], out.name
        assert out.tables and out.references and out.method and out.assumptions
        assert out.figures
        for fig in out.figures:
            for units in ("si", "us", "technical"):
                assert fig.draw(units) is not None


def test_seed_s9_example_reproduces_fig10b():  # printed to 2–3 digits; c.g. rounded to 0.1 mm
    out = _out("seed-s9-right-angle")
    for name in ("complete-impact", "paper-procedure"):
        r = out[name].result.impact
        np.testing.assert_allclose(r.vehicle1.velocity_after, [6.0, -1.83], atol=0.005)
        np.testing.assert_allclose(r.vehicle2.velocity_after, [6.0, -6.17], atol=0.005)
        assert r.vehicle1.yaw_rate_after == pytest.approx(-2.17, abs=0.005)
        assert r.vehicle2.yaw_rate_after == pytest.approx(0.0, abs=1e-3)
        assert r.energy_before / MKP == pytest.approx(10400.0, rel=1e-12)
        assert r.vehicle1.kinetic_energy_after / MKP == pytest.approx(2365.0, abs=0.5)
        assert r.vehicle2.kinetic_energy_after / MKP == pytest.approx(3702.2, abs=0.2)  # not 3704
    paper = out["paper-procedure"].result.paper
    assert paper.converged and paper.lever_arm1 == pytest.approx(2.0, abs=1e-4)  # p = 2.0 m
    back = out["backwards"].result
    # The printed run-out velocities (6.0, 1.83; 6.0, 6.17) sum to 12 and 8 exactly.
    assert back.speeds.speed1 == pytest.approx(12.0, abs=1e-12)
    assert back.speeds.speed2 == pytest.approx(8.0, abs=1e-12)
    assert back.impulse_line.consistent
    # The line of action crosses car 1's axis at the lever arm p = 2.0 m (printed ω rounding).
    assert back.impulse_line.axis_offset1 == pytest.approx(2.0, abs=0.01)


def test_seed_s10_example_paper_method_equals_full_impact():
    out = _out("seed-s10-oblique")
    paper = out["paper-iterated"].result
    full = out["full-impact"].result.impact
    assert paper.paper.converged and paper.paper.iterations > 0
    np.testing.assert_allclose(paper.impact.vehicle1.velocity_after, full.vehicle1.velocity_after)
    np.testing.assert_allclose(paper.impact.vehicle2.yaw_rate_after, full.vehicle2.yaw_rate_after)
    assert paper.impact.energy_loss == pytest.approx(full.energy_loss, rel=1e-9)
    # Both impulses eccentric (§10): both vehicles turn.
    assert abs(full.vehicle1.yaw_rate_after) > 0.1 and abs(full.vehicle2.yaw_rate_after) > 0.1
    sliding = out["with-friction"].result.impact
    assert sliding.sliding and abs(sliding.impulse_ratio) == pytest.approx(0.5)
    assert sliding.energy_loss < full.energy_loss


def test_sideswipe_example_slides_and_warns():
    out = _out("planar-sideswipe-sliding")["sideswipe"]
    r = out.result.impact
    assert r.sliding
    assert abs(r.impulse_ratio) == pytest.approx(0.3)  # nominal μ = mean of U(0.2, 0.4)
    assert r.energy_loss_tangential > r.energy_loss_normal  # mostly friction work
    assert any("tyre forces" in w for w in out.warnings)  # weak impulse: an honest warning


def test_cli_solve_json_and_plots(tmp_path):
    out = tmp_path / "r.json"
    res = CliRunner().invoke(
        app,
        ["solve", "--example", "seed-s9-right-angle", "--json", str(out), "--plot", str(tmp_path)],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    first = doc["analyses"][0]
    assert first["type"] == "planar_impact"
    v1 = first["result"]["impact"]["vehicle1"]["velocity_after"]
    assert v1 == pytest.approx([6.0, -1.8319783], abs=1e-4)
    assert all(c["passed"] is not False for a in doc["analyses"] for c in a["checks"])
    assert (tmp_path / "complete-impact-vector-diagram.svg").exists()
    assert (tmp_path / "complete-impact-configuration.png").exists()
    assert (tmp_path / "backwards-momentum-diagram.svg").exists()


CASE = """
title: t
description: d
reference: r
vehicles:
  a: {mass: "1200 kg", yaw_inertia: "1800 kg*m^2"}
  b: {mass: "1400 kg", radius_of_gyration: "1.3 m"}
analyses:
  - type: planar_impact
    vehicle_1: a
    vehicle_2: b
    state_1: {position: ["0 m", "0 m"], heading: "0 deg", speed: "50 km/h"}
    state_2: {position: ["3 m", "0.4 m"], heading: "90 deg", speed: "30 km/h"}
    impact_point: ["2.1 m", "0 m"]
    contact_plane: "90 deg"
    restitution: 0.1
    friction: 0.6
"""


@pytest.mark.parametrize(
    ("change", "where"),
    [
        (("restitution: 0.1", "restitution: 1.3"), "restitution"),
        (("friction: 0.6", "friction: -0.6"), "friction"),
        (('heading: "0 deg", speed', 'heading: "0 m", speed'), "heading"),
        (('speed: "50 km/h"}', 'speed: "50 km/h", spin: 1}'), "spin"),
        (("    vehicle_2: b\n", "    vehicle_2: c\n"), "vehicle_2"),
        (("friction: 0.6", "method: paper\n    assumed_direction: up"), "assumed_direction"),
        (('    impact_point: ["2.1 m", "0 m"]\n', ""), "impact_point"),
    ],
)
def test_bad_case_names_the_field(tmp_path, change, where):
    text = CASE.replace(*change)
    assert text != CASE
    with pytest.raises(CaseFileError, match=where):
        load_case_text(text, "yaml")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2
    assert where in res.output and "analyses[0]" in res.output


def test_case_level_rules():
    wall_and_partner = CASE.replace("    vehicle_2: b\n", "    vehicle_2: b\n    wall: true\n")
    with pytest.raises(CaseFileError, match="not both"):
        load_case_text(wall_and_partner, "yaml")
    paper_with_friction = CASE.replace(
        "friction: 0.6", "friction: 0.6\n    method: paper\n    assumed_direction: through_cg2"
    )
    with pytest.raises(CaseFileError, match="friction does not apply"):
        load_case_text(paper_with_friction, "yaml")


def test_separating_vehicles_fail_with_one_line(tmp_path):
    text = CASE.replace('speed: "50 km/h"', 'speed: "50 km/h", course: "180 deg"')
    path = tmp_path / "apart.yaml"
    path.write_text(text)
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2
    assert "do not approach" in res.output


def test_wall_case_matches_core():
    text = """
title: t
description: d
reference: r
vehicles:
  a: {mass: "1200 kg", yaw_inertia: "1800 kg*m^2", length: "4.2 m", width: "1.7 m"}
analyses:
  - type: planar_impact
    name: pole
    vehicle_1: a
    wall: true
    state_1: {position: ["0 m", "0 m"], heading: "0 deg", speed: "40 km/h"}
    impact_point: ["2.1 m", "0.5 m"]
    contact_plane: "90 deg"
    restitution: 0.15
"""
    (out,) = run_case(load_case_text(text, "yaml"))
    r = out.result.impact
    assert r.vehicle2 is None
    car = planar.PlanarBody(1200.0, 1800.0, (0.0, 0.0), 0.0, (40 / 3.6, 0.0))
    ref = planar.impact(car, planar.PlanarBody.obstacle(), (2.1, 0.5), np.pi / 2, 0.15)
    np.testing.assert_allclose(r.vehicle1.velocity_after, ref.vehicle1.velocity_after, rtol=1e-12)
    assert r.vehicle1.pdof_clock == 12
    assert not [c for c in out.checks if c.passed is False]
    for fig in out.figures:
        assert fig.draw("si") is not None


def test_monte_carlo_through_the_adapter_sets_aside_separating_samples():
    from crashrecon.uncertainty import run_monte_carlo

    # Car A's drift towards B from −0.5° to +4°: below about −0.1° the cars do not
    # approach at the contact point; those samples are set aside, not returned as NaN.
    text = TEXT["planar-sideswipe-sliding"].replace(
        'course: "2.3 deg"', 'course: {uniform: {low: "-0.5 deg", high: "4 deg"}}'
    )
    case = load_case_text(text, "yaml")
    mc = run_monte_carlo(case, 3000, seed=5, sensitivity=None)
    loss = mc.samples_of("sideswipe.impact.energy_loss")
    dv = mc.samples_of("sideswipe.impact.vehicle1.delta_v_magnitude")
    assert 2000 < loss.shape[0] < 3000 and dv.shape == loss.shape
    assert np.all(loss >= 0) and np.all(np.isfinite(dv))
    assert sum(i.count for i in mc.invalid) == 3000 - loss.shape[0]
    reasons = [text for i in mc.invalid for text, _ in i.reasons]
    assert any("do not approach" in text for text in reasons), reasons


def _rows(out, title):
    table = next(t for t in out.tables if t.title == title)
    return {r[0]: r[1:] for r in table.rows}


def test_counts_and_flags_are_shown_as_integers_and_words():
    # "PDOF clock 11.00", "sliding 1.000", "iterations 9.000" read as measurements
    s9 = _out("seed-s9-right-angle")
    clock = _rows(s9["complete-impact"], "Vehicles")["PDOF clock (SAE J224)"]
    assert clock == (11, 2) and all(type(c) is int for c in clock)
    (sliding,) = _rows(s9["complete-impact"], "Impact")["sliding impact (no: full impact)"]
    assert sliding.kind == "flag" and format_cell(sliding, "si") == "no"
    (iterations,) = _rows(
        s9["paper-procedure"], "The paper's procedure: assumed impulse direction"
    )["direction updates (iterations)"]
    assert type(iterations) is int and iterations == s9["paper-procedure"].result.paper.iterations
    slide = _out("planar-sideswipe-sliding")["sideswipe"]
    (sliding,) = _rows(slide, "Impact")["sliding impact (no: full impact)"]
    assert format_cell(sliding, "si") == "yes"


def test_tyre_impulse_check_states_a_criterion():
    out = _out("seed-s9-right-angle")["complete-impact"]
    check = next(c for c in out.checks if c.name.startswith("tyre impulse"))
    assert "should be well below 1 for an impulsive impact; here 0.125: the assumption holds" in (
        check.note
    )
    long = TEXT["seed-s9-right-angle"].replace(
        "    name: complete-impact\n", "    name: complete-impact\n    impact_duration: 3 s\n"
    )
    (first, *_) = run_case(load_case_text(long, "yaml"))
    check = next(c for c in first.checks if c.name.startswith("tyre impulse"))
    assert "here 3.75: the impulsive assumption is weak" in check.note
    assert any("impulsive-impact assumption is weak" in w for w in first.warnings)


def test_huge_speed_is_an_input_error_not_inf_results(tmp_path):
    text = TEXT["seed-s9-right-angle"].replace('speed: "8 m/s"}', 'speed: "1e300 m/s"}', 1)
    assert text != TEXT["seed-s9-right-angle"]
    path = tmp_path / "huge.yaml"
    path.write_text(text)
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2, res.output
    assert "state_2.speed" in res.output and "overflows" in res.output


# --------------------------------------------------------------------------- practitioners' inputs


def _run(text):
    (out,) = run_case(load_case_text(text, "yaml"))
    return out


def _bodies_of_case():
    a = planar.PlanarBody(1200.0, 1800.0, (0.0, 0.0), 0.0, (50 / 3.6, 0.0))
    b = planar.PlanarBody.from_speed(1400.0, 1400.0 * 1.3**2, (3.0, 0.4), np.pi / 2, 30 / 3.6)
    return a, b


@pytest.mark.parametrize(
    ("change", "kw"),
    [
        (
            ("friction: 0.6", "friction: 0.6\n    restitution_model: brach"),
            {"restitution_model": "brach"},
        ),
        (
            (
                "friction: 0.6",
                "friction: 0.6\n    restitution_model: brach\n    tangential_restitution: 0.05",
            ),
            {"restitution_model": "brach", "tangential_restitution": 0.05},
        ),
        (
            ("friction: 0.6", "friction: 0.6\n    impulse_ratio: {of_critical: 0.85}"),
            {"impulse_ratio_of_critical": 0.85},
        ),
        (("friction: 0.6", "friction: 0.6\n    impulse_ratio: -0.3"), {"impulse_ratio": -0.3}),
        (
            (
                "friction: 0.6",
                "friction: 0.6\n    restitution_model: brach\n    impulse_ratio: {of_critical: 0.5}",
            ),
            {"restitution_model": "brach", "impulse_ratio_of_critical": 0.5},
        ),
    ],
)
def test_restitution_models_and_impulse_ratios_reach_the_core(change, kw):
    text = CASE.replace(*change)
    assert text != CASE
    out = _run(text)
    a, b = _bodies_of_case()
    ref = planar.impact(a, b, (2.1, 0.0), np.pi / 2, 0.1, 0.6, **kw)
    r = out.result.impact
    np.testing.assert_allclose(r.vehicle2.velocity_after, ref.vehicle2.velocity_after, rtol=1e-12)
    assert not [c for c in out.checks if c.passed is False]
    rows = {row[0]: row for row in out.tables[1].rows}
    model = kw.get("restitution_model", "kudlich_slibar")
    label = "μ₀ (Brach" if model == "brach" else "full impact (Kudlich–Slibar"
    assert any(label in key for key in rows)


def test_body_frame_polar_point_and_contact_normal_equal_the_global_inputs():
    """Vehicle 2 heads 90°: its body (x, y) is global (−y, x) about its c.g."""
    c = np.array([2.1, 0.0])
    local = np.array([c[1] - 0.4, -(c[0] - 3.0)])  # R(−90°) (C − x2)
    local = [float(x) for x in local]
    d, phi = float(np.hypot(*local)), float(np.degrees(np.arctan2(local[1], local[0])))
    variants = [
        f'impact_point: ["{local[0]!r} m", "{local[1]!r} m"]\n    impact_point_frame: vehicle_2\n'
        '    contact_plane: "0 deg"',
        f'impact_point: {{d: "{d!r} m", phi: "{phi!r} deg"}}\n    impact_point_frame: vehicle_2\n'
        '    contact_normal: "90 deg"',
        'impact_point: ["2.1 m", "0 m"]\n    impact_point_frame: vehicle_1\n'
        '    contact_normal: "0 deg"',
        'impact_point: ["2.1 m", "0 m"]\n    contact_normal: "180 deg"',
    ]
    ref = _run(CASE).result.impact
    for variant in variants:
        text = CASE.replace('impact_point: ["2.1 m", "0 m"]\n    contact_plane: "90 deg"', variant)
        assert text != CASE
        out = _run(text)
        r = out.result.impact
        np.testing.assert_allclose(r.impact_point, ref.impact_point, atol=1e-12)
        np.testing.assert_allclose(
            r.vehicle1.velocity_after, ref.vehicle1.velocity_after, rtol=1e-10
        )
        np.testing.assert_allclose(r.normal, ref.normal, atol=1e-12)
        for fig in out.figures:
            assert fig.draw("si") is not None


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (('    contact_plane: "90 deg"\n', ""), "contact_plane.*contact_normal"),
        (
            ('contact_plane: "90 deg"', 'contact_plane: "90 deg"\n    contact_normal: "0 deg"'),
            "not both",
        ),
        (("friction: 0.6", "friction: 0.6\n    tangential_restitution: 0.1"), "brach only"),
        (
            ("friction: 0.6", "friction: 0.6\n    impulse_ratio: {of_critical: -0.5}"),
            "of_critical",
        ),
        (("friction: 0.6", "friction: 0.6\n    impulse_ratio: {fraction: 0.5}"), "impulse_ratio"),
        (
            ('impact_point: ["2.1 m", "0 m"]', 'impact_point: {d: "1 m", phi: "10 deg"}'),
            "impact_point_frame",
        ),
        (("friction: 0.6", "friction: 0.6\n    restitution_model: newton"), "restitution_model"),
        (
            (
                "friction: 0.6",
                "friction: 0.6\n    restitution_model: brach\n    tangential_restitution: 1.5",
            ),
            "tangential_restitution",
        ),
    ],
)
def test_bad_practitioner_inputs_are_one_line_errors(change, message):
    text = CASE.replace(*change)
    assert text != CASE
    with pytest.raises(CaseFileError, match=message) as info:
        load_case_text(text, "yaml")
    assert "\n" not in str(info.value).strip() or len(str(info.value).splitlines()) <= 2


def test_energy_creating_impulse_ratio_fails_with_one_line(tmp_path):
    path = tmp_path / "wrong-sign.yaml"
    path.write_text(CASE.replace("friction: 0.6", "impulse_ratio: 2.0"))
    res = CliRunner().invoke(app, ["solve", str(path)])
    assert res.exit_code == 2
    assert "create kinetic energy" in res.output or "tensile" in res.output


def test_new_inputs_take_distributions(tmp_path):
    text = CASE.replace(
        "friction: 0.6",
        "friction: 0.6\n    restitution_model: brach\n"
        "    tangential_restitution: {uniform: {low: -0.1, high: 0.1}}\n"
        "    impulse_ratio: {of_critical: {uniform: {low: 0.7, high: 0.95}}}",
    ).replace(
        'impact_point: ["2.1 m", "0 m"]\n    contact_plane: "90 deg"',
        'impact_point: {d: {normal: {mean: "2.1 m", sd: "0.05 m"}}, phi: "0 deg"}\n'
        '    impact_point_frame: vehicle_1\n    contact_normal: {uniform: {low: "-5 deg", high: "5 deg"}}',
    )
    path = tmp_path / "mc.yaml"
    path.write_text(text)
    res = CliRunner().invoke(
        app, ["solve", str(path), "--samples", "300", "--json", str(tmp_path / "o.json")]
    )
    assert res.exit_code == 0, res.output


def test_brach_example_runs_clean_and_uses_85_percent_of_its_critical_ratio():
    from crashrecon.case import load_case
    from crashrecon.solve import example_path

    brach, ks = run_case(load_case(example_path("planar-brach-offset-frontal")))
    rb, rk = brach.result.impact, ks.result.impact
    assert rb.impulse_ratio == pytest.approx(0.85 * rb.critical_impulse_ratio, rel=1e-12)
    assert rk.impulse_ratio == pytest.approx(rk.critical_impulse_ratio, rel=1e-12)
    assert abs(rb.critical_impulse_ratio - rk.critical_impulse_ratio) > 0.01  # k > 0
    for out in (brach, ks):
        assert not [c for c in out.checks if c.passed is False]
