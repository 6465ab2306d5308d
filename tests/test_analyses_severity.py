"""The ``occupant_severity`` adapter: tabulated, measured and spring pulses, Monte Carlo, errors."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from crashrecon.case import load_case_text
from crashrecon.cli import app
from crashrecon.core import severity, springs
from crashrecon.core.constants import STANDARD_GRAVITY as G
from crashrecon.data import SHIPPED_DATA
from crashrecon.errors import CaseFileError
from crashrecon.solve import examples, run_case

EXAMPLE = "occupant-severity-nhtsa-10146"

# A rectangular 15 g pulse, 0.3 s long, sampled every ms.
TIMES = ", ".join(f'"{i} ms"' for i in range(301))
ACC = ", ".join(['"-147.09975 m/s^2"'] * 301)
TABLE_CASE = f"""
vehicles:
  car: {{mass: "1500 kg"}}
analyses:
  - type: occupant_severity
    name: rect
    vehicle: car
    table:
      time: [{TIMES}]
      acceleration_x: [{ACC}]
"""

SPRING_CASE = """
vehicles:
  car: {mass: "1500 kg"}
  van: {mass: "2500 kg"}
analyses:
  - type: occupant_severity
    name: s
    vehicle: car
    partner: van
    spring:
      impact_speed: "50 km/h"
      crush: {stiffness: "1.0e6 N/m", restitution: 0.2}
"""


def test_rectangular_table_pulse_gives_the_closed_forms():
    (out,) = run_case(load_case_text(TABLE_CASE, "yaml"))
    A = 147.09975
    r = out.result
    assert r.asi.asi == pytest.approx(A / (12 * G), rel=1e-9)
    # 1 ms samples, yet exact: the travel is quadratic within each sample interval
    assert r.oiv.occupant_impact_velocity_x == pytest.approx(np.sqrt(2 * A * 0.6), rel=1e-9)
    assert r.thiv.thiv == pytest.approx(np.sqrt(2 * A * 0.6), rel=1e-9)
    assert r.olc.olc == pytest.approx(A * 0.3 / 0.235, rel=1e-9)
    assert all(c.passed for c in out.checks)
    for fig in out.figures:
        for units in ("si", "us", "technical"):
            assert fig.draw(units) is not None


def test_spring_pulse_is_the_spring_models_acceleration():
    (out,) = run_case(load_case_text(SPRING_CASE, "yaml"))
    r = springs.two_vehicles(
        1500.0, 50 / 3.6, 2500.0, 0.0, springs.LinearLaw(1.0e6, 0.2), springs.LinearLaw(1.0e6, 0.2)
    )
    t = out.result.olc.time
    direct = severity.occupant_load_criterion(t, r.history(t).a1)
    assert out.result.olc.olc == pytest.approx(direct.olc, rel=1e-12)
    assert all(c.passed for c in out.checks)


def test_spring_pulse_through_monte_carlo():
    from crashrecon.uncertainty import run_monte_carlo

    text = SPRING_CASE.replace(
        'impact_speed: "50 km/h"',
        'impact_speed: {uniform: {low: "40 km/h", high: "60 km/h"}}',
    )
    mc = run_monte_carlo(load_case_text(text, "yaml"), samples=300, seed=2, sensitivity=None)
    assert mc.samples_done == 300
    olc = mc.samples_of("s.olc.olc")
    asi = mc.samples_of("s.asi.asi")
    assert olc.shape == (300,) and np.ptp(olc) > 0 and np.ptp(asi) > 0
    # a linear spring's pulse scales with the speed at a fixed duration: ASI ∝ v
    v = mc.inputs["analyses.s.spring.impact_speed"]
    np.testing.assert_allclose(asi / v, asi[0] / v[0], rtol=1e-6)


def test_example_runs_clean_through_the_cli(tmp_path):
    res = CliRunner().invoke(
        app, ["solve", "--example", EXAMPLE, "--json", str(tmp_path / "o.json")]
    )
    assert res.exit_code == 0, res.output
    for out in run_case(load_case_text(examples()[EXAMPLE].read_text(), "yaml")):
        assert out.checks and all(c.passed for c in out.checks)
        for fig in out.figures:
            assert fig.draw("si") is not None


def test_measured_pulse_is_the_pulse_analysis_signal():
    # the same channels, conditioning and core as in a direct call
    from crashrecon.io import read_test

    test = read_test(SHIPPED_DATA / "nhtsa" / "v10146")  # shipped with the package
    ch = [test.channel(number=n).offset_removed().filtered(60) for n in (93, 94)]
    keep = (ch[0].time >= 0) & (ch[0].time <= 0.25)
    a = 0.5 * (ch[0].values + ch[1].values)[keep]
    direct = severity.occupant_load_criterion(ch[0].time[keep], a)
    outs = run_case(load_case_text(examples()[EXAMPLE].read_text(), "yaml"))
    assert outs[0].result.olc.olc == pytest.approx(direct.olc, rel=1e-12)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("    vehicle: car\n    partner: van\n", "", "a spring pulse needs vehicle"),
        ("restitution: 0.2}", "restitution: 1.2}", "restitution"),
        (
            "    spring:\n",
            "    measured: {data: nhtsa/v10146}\n    spring:\n",
            "exactly one pulse",
        ),
        ("    partner: van\n", "    partner: bus\n", "bus"),
        ('impact_speed: "50 km/h"', 'impact_speed: "50 kg"', "impact_speed"),
    ],
)
def test_bad_cases_name_the_field(old, new, message):
    text = SPRING_CASE.replace(old, new)
    assert text != SPRING_CASE
    with pytest.raises(CaseFileError, match="analyses") as err:
        run_case(load_case_text(text, "yaml"))
    assert message in str(err.value)


def test_table_lengths_must_agree():
    text = TABLE_CASE.replace(f"acceleration_x: [{ACC}]", 'acceleration_x: ["1 m/s^2", "2 m/s^2"]')
    with pytest.raises(CaseFileError, match="acceleration_x has 2 samples"):
        run_case(load_case_text(text, "yaml"))


def test_a_mild_pulse_is_a_one_line_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(TABLE_CASE.replace("-147.09975 m/s^2", "-1 m/s^2"))
    res = CliRunner().invoke(app, ["solve", str(bad)])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "does not reach" in lines[0]


def test_definitions_of_the_indices_cannot_be_distributions():
    text = SPRING_CASE.replace(
        "    spring:\n", "    free_flight: {uniform: {low: '50 mm', high: '80 mm'}}\n    spring:\n"
    )
    with pytest.raises(CaseFileError, match="free_flight cannot be a distribution"):
        run_case(load_case_text(text, "yaml"))


def test_a_subset_of_indices_spares_a_mild_pulse():
    # 1 m/s² never brings the occupant to the flail space, but the ASI is defined
    text = TABLE_CASE.replace("-147.09975 m/s^2", "-1 m/s^2").replace(
        "    vehicle: car\n", "    vehicle: car\n    indices: [asi]\n"
    )
    (out,) = run_case(load_case_text(text, "yaml"))
    assert set(out.result.computed()) == {"asi"}
    assert out.result.asi.asi == pytest.approx(1 / (12 * G), rel=1e-9)


def _stacked_spring_case(speeds):
    from crashrecon.case import map_inputs
    from crashrecon.distributions import Distribution

    text = SPRING_CASE.replace(
        'impact_speed: "50 km/h"', 'impact_speed: {uniform: {low: "40 km/h", high: "60 km/h"}}'
    )
    case = load_case_text(text, "yaml")
    return map_inputs(case, lambda _, x: speeds if isinstance(x, Distribution) else x)


def test_a_stack_is_computed_in_blocks_as_in_one_piece(monkeypatch):
    from crashrecon.analyses import severity as adapter

    case = _stacked_spring_case(np.linspace(8.0, 18.0, 7))
    whole = adapter.OccupantSeverityAdapter().run(case.analyses[0], case).result
    monkeypatch.setattr(adapter, "_BLOCK_ELEMENTS", 2 * 1001)  # blocks of 2 records
    blocks = adapter.OccupantSeverityAdapter().run(case.analyses[0], case).result
    assert blocks.olc.olc.shape == (7,) and blocks.olc.time is None
    for key, field in (
        ("asi", "asi"),
        ("thiv", "thiv"),
        ("oiv", "ridedown_acceleration_x"),
        ("olc", "olc"),
    ):
        np.testing.assert_allclose(
            getattr(getattr(blocks, key), field), getattr(getattr(whole, key), field), rtol=1e-12
        )


def test_a_blocks_refused_samples_are_marked_among_all(monkeypatch):
    from crashrecon.analyses import severity as adapter
    from crashrecon.errors import NoSolutionError

    speeds = np.linspace(8.0, 18.0, 7)
    case = _stacked_spring_case(speeds)
    monkeypatch.setattr(adapter, "_BLOCK_ELEMENTS", 2 * 1001)
    real = severity.flail_space

    def refuse_the_fastest(t, ax, *args, **kw):
        # the car's ΔV = 1.2 v · 2500/4000: above 13 m/s only for v = 18 m/s
        bad = -np.trapezoid(ax, t, axis=-1) > 13.0
        if np.any(bad):
            exc = NoSolutionError("refused for the test")
            exc.mask = bad
            raise exc
        return real(t, ax, *args, **kw)

    monkeypatch.setattr(adapter.severity, "flail_space", refuse_the_fastest)
    with pytest.raises(NoSolutionError) as info:
        adapter.OccupantSeverityAdapter().run(case.analyses[0], case)
    mask = info.value.mask
    assert mask.shape == (7,) and mask.tolist() == [False] * 6 + [True]
