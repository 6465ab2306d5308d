"""One timing model for crash pulses: the declared reading instant, the pre-trigger offset,
CSV columns, ΔV without an impact speed, figures in g and the occupant severity of a pulse.

The ΔV values are checked against trapezoid sums written here (not scipy's), on the shipped
NHTSA data (tests 10146 and 07292) and on synthetic pulses with closed forms.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from crashrecon.analyses.crash_pulse import analyse_test
from crashrecon.cli import app
from crashrecon.core.constants import STANDARD_GRAVITY as G
from crashrecon.errors import CaseFileError, InputError

runner = CliRunner()


def trapezoid_sums(t, a):
    """∫a dt from t[0] to every sample, by explicit trapezoids (independent of scipy)."""
    out = np.zeros_like(t)
    out[1:] = np.cumsum(0.5 * (a[1:] + a[:-1]) * np.diff(t))
    return out


# ----------------------------------------------------------------- NHTSA 10146 (barrier)


@pytest.fixture(scope="module")
def t10146(shipped_data):
    from crashrecon.io import read_test

    test = read_test(shipped_data / "nhtsa" / "v10146")
    chans = [test.channel(number=n).offset_removed().filtered(60) for n in (93, 94)]
    t = chans[0].time
    a = 0.5 * (chans[0].values + chans[1].values)
    wall = test.barrier_force()
    force = -wall.force
    force = force - force[wall.time < 0].mean()  # offset: mean before the trigger
    from crashrecon.core.signals import cfc_filter

    force = cfc_filter(force, wall.time[1] - wall.time[0], 60)
    keep = t >= 0
    return {
        "t": t[keep],
        "a": a[keep],
        "force": force[keep],
        "mass": test.vehicle(1).test_mass,
        "folder": shipped_data / "nhtsa" / "v10146",
    }


def test_nhtsa_10146_delta_v_at_end_of_contact_and_at_max(t10146):
    d = t10146
    dv = -trapezoid_sums(d["t"], d["a"])
    impulse = trapezoid_sums(d["t"], d["force"])
    i_contact = int(np.argmax(impulse))  # the wall force has ended for good
    i_max = int(np.argmax(dv))
    # The numbers: end of contact 0.135 s from the load cells, largest ΔV 0.113 s.
    assert d["t"][i_contact] == pytest.approx(0.135, abs=1e-3)
    assert d["t"][i_max] == pytest.approx(0.113, abs=1e-3)

    out = analyse_test(d["folder"])  # at: end_of_contact (default)
    p = out.result.pulse
    assert p.reading_instant == "end_of_contact"
    assert p.reading_method.startswith("barrier load cells")
    assert p.reading_time == d["t"][i_contact]
    # 1e-9: the same samples, the sums in another order.
    assert p.delta_v == pytest.approx(dv[i_contact], rel=1e-9)
    assert p.max_delta_v == pytest.approx(dv[i_max], rel=1e-9)
    assert p.time_of_max_delta_v == d["t"][i_max]
    # The car's accelerometer loses 0.25 m/s between the two instants (1.4 %): k 0.164 → 0.148.
    assert p.delta_v == pytest.approx(18.21, abs=0.01)
    assert p.max_delta_v == pytest.approx(18.46, abs=0.01)
    assert p.restitution == pytest.approx(dv[i_contact] / p.impact_speed - 1, rel=1e-9)
    rows = {r[0]: r[1] for r in out.tables[0].rows}
    assert rows["ΔV read at"].startswith("end of contact (barrier load cells")
    assert rows["reading time"].si == p.reading_time
    # The barrier's impulse is read at the same instant as ΔV.
    b = out.result.barrier
    assert b.impulse == pytest.approx(impulse[i_contact], rel=1e-9)
    assert b.momentum_change == pytest.approx(d["mass"] * dv[i_contact], rel=1e-9)

    at_max = analyse_test(d["folder"], at="max_delta_v").result.pulse
    assert at_max.reading_time == d["t"][i_max]
    assert at_max.delta_v == pytest.approx(dv[i_max], rel=1e-9)

    end = analyse_test(d["folder"], at="end_of_record").result.pulse
    assert end.reading_time == d["t"][-1]
    assert end.delta_v == pytest.approx(dv[-1], rel=1e-9)

    given = analyse_test(d["folder"], at=0.12).result.pulse
    i = int(np.argmin(np.abs(d["t"] - 0.12)))
    assert given.reading_instant == "time" and given.reading_time == pytest.approx(0.12)
    assert given.delta_v == pytest.approx(dv[i], rel=1e-9)


def test_case_file_at_and_its_errors(shipped_data):
    from crashrecon.case import load_case_text
    from crashrecon.solve import run_case

    def case(extra):
        return load_case_text(
            "title: t\nvehicles: {}\nanalyses:\n"
            f"  - {{type: crash_test_pulse, name: p, data: nhtsa/v10146{extra}}}\n",
            "yaml",
        )

    (out,) = run_case(case(", at: '120 ms'"))
    assert out.result.pulse.reading_time == pytest.approx(0.12)
    with pytest.raises(CaseFileError, match="at"):
        case(", at: sometime")
    with pytest.raises(CaseFileError, match="at cannot be uncertain"):
        case(", at: {uniform: {low: '0.1 s', high: '0.12 s'}}")
    with pytest.raises(InputError, match=r"at 0\.5 s is outside \[0, 0\.2999\] s"):
        analyse_test(shipped_data / "nhtsa" / "v10146", at=0.5)
    with pytest.raises(InputError, match="at 'sometime': is not one of end_of_contact"):
        analyse_test(shipped_data / "nhtsa" / "v10146", at="sometime")
    with pytest.raises(InputError, match="pre_trigger_offset 'drop': is not one of remove, keep"):
        analyse_test(shipped_data / "nhtsa" / "v10146", pre_trigger_offset="drop")
    with pytest.raises(InputError, match="column 'ax': applies to CSV files only"):
        analyse_test(shipped_data / "nhtsa" / "v10146", column="ax")


# ----------------------------------------------------------------- NHTSA 07292 (two cars)


def test_nhtsa_07292_one_separation_time(shipped_data):
    from crashrecon.io import read_test

    folder = shipped_data / "nhtsa" / "v07292"
    test = read_test(folder)
    t = test.channel(number=149).time
    a1 = test.channel(number=149).offset_removed().filtered(60).values
    a2 = -test.channel(number=275).offset_removed().filtered(60).values  # faces vehicle 1
    m1, m2 = test.vehicle(1).test_mass, test.vehicle(2).test_mass
    keep = t >= 0
    t, a1, a2 = t[keep], a1[keep], a2[keep]
    dv1, dv2 = trapezoid_sums(t, a1), trapezoid_sums(t, a2)
    i_sep = int(np.argmax(dv2 - dv1))  # largest separation speed v2 − v1

    out = analyse_test(folder)
    r = out.result.pair
    # One instant for both vehicles (before: 0.151 s and 0.078 s).
    assert r.reading_time == t[i_sep] == pytest.approx(0.0787, abs=5e-4)
    assert r.delta_v1 == pytest.approx(dv1[i_sep], rel=1e-9)
    assert r.delta_v2 == pytest.approx(dv2[i_sep], rel=1e-9)
    assert (r.time_of_max_delta_v1, r.time_of_max_delta_v2) == pytest.approx(
        (0.1507, 0.0778), abs=5e-4
    )
    # Momentum: m1 Δv1 + m2 Δv2 should stay zero at every instant of the contact. These x
    # records swing by ±6.7 kN·s between 50 and 70 ms (vehicle 2's steps +5.5 m/s in 10 ms
    # with no counterpart in vehicle 1's; 7°, no frame-rail overlap, yaw). At the one
    # separation time the sum lies within that scatter, not within 10 %.
    total = m1 * dv1 + m2 * dv2
    early = (t >= 0.05) & (t <= 0.07)
    scatter = np.max(np.abs(total[early]))
    assert scatter == pytest.approx(6.7e3, rel=0.05)
    assert abs(total[i_sep]) <= scatter
    exchanged = 0.5 * (m1 * abs(dv1[i_sep]) + m2 * abs(dv2[i_sep]))
    assert r.momentum_residual == pytest.approx(total[i_sep] / exchanged, rel=1e-9)
    assert r.momentum_residual == pytest.approx(0.36, abs=0.01)
    assert r.momentum_residual_max == pytest.approx(
        np.max(np.abs(total[: i_sep + 1])) / exchanged, rel=1e-9
    )
    momentum = next(c for c in out.checks if c.name.startswith("momentum"))
    assert momentum.passed is False and momentum.tolerance == "10 %"
    rows = {row[0]: row[1] for row in out.tables[1].rows}
    assert rows["ΔV of both read at"].startswith("end of contact (relative velocity")

    # From the contact force of both records: the same instant here (equal masses, 1 ms).
    with_force = analyse_test(folder, contact_end_from="force", severity=True)
    force = with_force.result.pair
    assert force.reading_time == pytest.approx(r.reading_time, abs=1e-3)
    assert force.reading_method.startswith("contact force")
    # Each vehicle's severity from its own x record (vehicle frame): the x-only ASI is the
    # largest 50 ms mean |ā_x| / 12 g; 50 ms is 625 samples at 12.5 kHz.
    n = round(float(0.05 / (t[1] - t[0])))
    for key, a in (("severity_vehicle_1", a1), ("severity_vehicle_2", -a2)):
        v_t = trapezoid_sums(t, a)
        asi = np.max(np.abs(v_t[n:] - v_t[:-n])) / 0.05 / (12 * G)
        assert getattr(with_force.result, key).asi.asi == pytest.approx(asi, rel=1e-9)
    titles = [tb.title for tb in with_force.tables]
    assert sum(tt.startswith("Occupant severity of vehicle") for tt in titles) == 2
    # The largest ΔV is no instant of one contact.
    with pytest.raises(InputError, match="at 'max_delta_v': is an instant of one vehicle"):
        analyse_test(folder, at="max_delta_v")


# ----------------------------------------------------------------- synthetic pulses


def half_sine_csv(path, offset_g=0.0, amplitude_g=20.0, duration=0.08, extra_columns=False):
    """A half-sine pulse −A sin(πt/T) on [0, T] in g, 10 kHz, 20 ms pre-trigger, plus an offset."""
    t = np.round(np.arange(-0.02, 0.15 + 1e-9, 1e-4), 10)
    a = np.where((t >= 0) & (t <= duration), -amplitude_g * np.sin(np.pi * t / duration), 0.0)
    a = a + offset_g
    if extra_columns:
        rows = [f"{ti:.4f},{0.5 * ai:.12g},{ai:.12g}" for ti, ai in zip(t, a, strict=True)]
        path.write_text("time_s,ay_g,ax_g\n" + "\n".join(rows) + "\n")
    else:
        rows = [f"{ti:.4f},{ai:.12g}" for ti, ai in zip(t, a, strict=True)]
        path.write_text("time_s,ax_g\n" + "\n".join(rows) + "\n")
    return path


def test_pre_trigger_offset_remove_or_keep_closed_form(tmp_path):
    amp, dur, c = 20.0, 0.08, 0.5  # g, s, g
    path = half_sine_csv(tmp_path / "offset.csv", offset_g=c, amplitude_g=amp, duration=dur)
    exact = 2 * amp * G * dur / math.pi  # ∫ A sin(πt/T) dt over [0, T]
    t_end = 0.15
    opts = {"unit": "g", "cfc": None, "at": "end_of_record"}
    removed = analyse_test(path, **opts).result.delta_v
    kept = analyse_test(path, pre_trigger_offset="keep", **opts).result.delta_v
    # Trapezoids on a half-sine at 10 kHz: error (πΔt/T)²/12 = 1.3e-6 relative.
    assert removed.delta_v == pytest.approx(exact, rel=2e-6)
    # Kept, the offset c (forward, +x) is integrated over [0, t_end]: ΔV − c·g·t_end.
    assert kept.delta_v == pytest.approx(exact - c * G * t_end, rel=2e-6)
    note = analyse_test(path, pre_trigger_offset="keep", **opts).tables[0].note
    assert "pre-trigger offset kept" in note


def test_csv_columns_by_name_and_number(tmp_path):
    path = half_sine_csv(tmp_path / "two.csv", extra_columns=True)
    exact = 2 * 20.0 * G * 0.08 / math.pi
    opts = {"unit": "g", "cfc": None, "at": "end_of_record"}
    by_name = analyse_test(path, column="ax_g", **opts).result.delta_v
    by_number = analyse_test(path, column=2, **opts).result.delta_v
    by_text = analyse_test(path, column="2", **opts).result.delta_v
    y = analyse_test(path, column="AY_G", **opts).result.delta_v
    assert by_name.delta_v == pytest.approx(exact, rel=2e-6)
    assert by_number.delta_v == by_name.delta_v == by_text.delta_v
    assert y.delta_v == pytest.approx(0.5 * exact, rel=2e-6)
    listing = r"1 'ay_g', 2 'ax_g'"
    with pytest.raises(
        InputError, match=rf"column not given: .* has 2 acceleration columns \({listing}\)"
    ):
        analyse_test(path, **opts)
    with pytest.raises(InputError, match=rf"column 'az_g': is no column .*{listing}"):
        analyse_test(path, column="az_g", **opts)
    with pytest.raises(InputError, match=r"column 3: is not an acceleration column"):
        analyse_test(path, column=3, **opts)
    # the command line: --column, and --channel (the column's number)
    res = runner.invoke(app, ["pulse", str(path), "--unit", "g", "--column", "ax_g"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["pulse", str(path), "--unit", "g", "--channel", "2"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["pulse", str(path), "--unit", "g"])
    assert res.exit_code == 2 and "ay_g" in res.output and "ax_g" in res.output
    assert len(res.output.strip().splitlines()) == 1


def test_csv_delta_v_needs_no_impact_speed_and_crush_does(tmp_path):
    path = half_sine_csv(tmp_path / "one.csv")
    exact = 2 * 20.0 * G * 0.08 / math.pi
    out = analyse_test(path, unit="g", cfc=None)
    dv = out.result.delta_v
    assert dv.delta_v == pytest.approx(exact, rel=2e-6)  # trapezoids: 1.3e-6
    # no force record: the end of contact is the largest ∫b dt, and says so
    assert dv.reading_instant == "end_of_contact" and "m·b" in dv.reading_method
    assert dv.reading_time == pytest.approx(0.08, abs=1e-4)
    assert any("impact speed" in w and "crush" in w for w in out.warnings)
    with_speed = analyse_test(path, unit="g", cfc=None, impact_speed=exact / 1.1)
    assert with_speed.result.pulse.delta_v == pytest.approx(exact, rel=2e-6)
    assert with_speed.result.pulse.restitution == pytest.approx(0.1, abs=1e-5)


def test_figures_in_g(tmp_path):
    path = half_sine_csv(tmp_path / "g.csv")
    out = analyse_test(path, unit="g", cfc=None, impact_speed=5.0, acceleration_unit="g")
    fig = next(f for f in out.figures if f.name == "deceleration").draw("us")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "deceleration b / g"
    peak = max(np.max(line.get_ydata()) for line in ax.get_lines() if len(line.get_ydata()) > 2)
    assert peak == pytest.approx(20.0, rel=1e-9)  # the file's 20 g, not 643 ft/s²
    spring = next(f for f in out.figures if f.name == "spring-diagram").draw("si")
    assert spring.axes[0].get_ylabel() == "deceleration b / g"
    display = analyse_test(path, unit="g", cfc=None, impact_speed=5.0)
    fig = next(f for f in display.figures if f.name == "deceleration").draw("us")
    assert fig.axes[0].get_ylabel() == "deceleration b / ft/s²"


# ----------------------------------------------------------------- occupant severity


def rectangle_csv(path, amplitude_g=15.0, duration=0.12):
    t = np.round(np.arange(0.0, 0.25 + 1e-9, 1e-4), 10)
    a = np.where(t <= duration, -amplitude_g, 0.0)
    path.write_text("t,a\n" + "\n".join(f"{ti:.4f},{ai:g}" for ti, ai in zip(t, a, strict=True)))
    return path


def test_severity_of_a_rectangular_pulse_closed_form(tmp_path):
    amp_g, dur = 15.0, 0.12
    path = rectangle_csv(tmp_path / "rect.csv", amp_g, dur)
    out = analyse_test(path, unit="g", cfc=None, severity=True)
    s = out.result.severity
    # ASI from x only: the 50 ms mean is A wherever the window fits: A / 12 g.
    assert s.asi.asi == pytest.approx(amp_g / 12.0, rel=1e-6)
    # Free occupant: x = A t²/2 reaches 0.6 m at t* = √(1.2/A), OIV = A t* (t* < 120 ms).
    a = amp_g * G
    t_star = math.sqrt(2 * 0.6 / a)
    assert s.oiv.time_of_occupant_impact == pytest.approx(t_star, rel=1e-4)
    assert abs(s.oiv.occupant_impact_velocity_x) == pytest.approx(a * t_star, rel=1e-4)
    assert s.thiv.thiv == pytest.approx(a * t_star, rel=1e-4)  # no yaw: THIV = OIV
    titles = [tb.title for tb in out.tables]
    assert "Occupant severity of vehicle 1" in titles
    table = out.tables[titles.index("Occupant severity of vehicle 1")]
    assert "x accelerometer(s) of the pulse only" in table.note


def test_severity_of_nhtsa_10146_is_the_occupant_severity_analysis(shipped_data):
    from crashrecon.jobs import example_case
    from crashrecon.solve import run_case

    out = analyse_test(shipped_data / "nhtsa" / "v10146", severity=True, end_time=0.25)
    mine = out.result.severity
    case = example_case("occupant-severity-nhtsa-10146")
    case = type(case)(**{**case.__dict__, "analyses": case.analyses[:1]})
    (theirs,) = run_case(case)
    for key, field in (("asi", "asi"), ("thiv", "thiv"), ("olc", "olc")):
        assert getattr(getattr(mine, key), field) == pytest.approx(
            getattr(getattr(theirs.result, key), field), rel=1e-9
        )


def test_severity_in_monte_carlo_and_reports(tmp_path):
    from crashrecon.case import load_case_text
    from crashrecon.uncertainty import run_monte_carlo

    path = rectangle_csv(tmp_path / "rect.csv")
    case = load_case_text(
        "title: t\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: p, data: '{path}', unit: g, cfc: null, "
        "severity: true, impact_speed: {uniform: {low: '15 m/s', high: '17 m/s'}}}\n",
        "yaml",
    )
    mc = run_monte_carlo(case, 32, seed=1, chunk_size=16, sensitivity=None, keep_samples="all")
    v0 = mc.inputs["analyses.p.impact_speed"]
    dv = mc.samples_of("p.pulse.delta_v")
    np.testing.assert_allclose(mc.samples_of("p.pulse.restitution"), dv / v0 - 1, rtol=1e-12)
    # The indices are those of the record, which the drawn speed does not change.
    (nominal,) = mc.outputs
    assert nominal.result.severity.asi.asi == pytest.approx(15.0 / 12.0, rel=1e-6)
    json.dumps(nominal.to_dict(), allow_nan=False)

    from crashrecon.jobs import report_text

    html = report_text(case, "si")[0]
    assert "Occupant severity of vehicle 1" in html and "ΔV read at" in html
