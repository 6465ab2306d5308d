"""analyse_test: reading, filtering and analysing real and CSV crash tests (the CLI job)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from crashrecon.analyses.crash_pulse import analyse_test, default_channels
from crashrecon.core import pulse
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.errors import DataFileError, InputError

V0, K, W2, W2_UNLOAD = 13.42, 0.265, 700.0, 500.0  # §5's car, §7's unloading ratio
KMH = 1 / 3.6


def s5_csv(path, dt=1e-5, uniform=False):
    """The idealised §5/§6 pulse written as a CSV in ms and g (with a pre-trigger).

    With ``uniform=False`` a sample is put exactly at the force drop (max crush).
    """
    w, big_w = math.sqrt(W2), math.sqrt(W2_UNLOAD)
    t_c, t_r = 0.5 * math.pi / w, 0.5 * math.pi / big_w
    delta = K * V0 / big_w
    if uniform:
        t = dt * np.arange(-1000, 16_000)
    else:
        t = np.concatenate([np.arange(-0.01, t_c, dt), [t_c], t_c + dt * np.arange(1, 10_000)])
    tau = t - t_c
    b = np.where(
        t < 0,
        0.0,
        np.where(
            t <= t_c,
            V0 * w * np.sin(w * np.clip(t, 0, None)),
            np.where(tau <= t_r, W2_UNLOAD * delta * np.cos(big_w * tau), 0.0),
        ),
    )
    rows = "\n".join(
        f"{ti * 1e3:.6f},{-bi / STANDARD_GRAVITY:.12g}" for ti, bi in zip(t, b, strict=True)
    )
    path.write_text("time_ms,accel_g\n" + rows + "\n")
    return path


@pytest.fixture(scope="module")
def s5_file(tmp_path_factory):
    return s5_csv(tmp_path_factory.mktemp("csv") / "s5.csv")


def test_csv_pulse_reproduces_s5(s5_file):
    # Unfiltered: the §5 numbers as in test_pulse.py (1e-4: the force drop at max crush).
    out = analyse_test(s5_file, unit="g", time_unit="ms", impact_speed=V0, cfc=None)
    p = out.result.pulse
    d = out.result.spring_diagram
    assert p.delta_v == pytest.approx((1 + K) * V0, rel=1e-4)
    assert p.max_crush == pytest.approx(V0 / math.sqrt(W2), rel=1e-5)
    assert d.loading_stiffness_per_mass == pytest.approx(W2, rel=1e-5)
    assert d.compression_duration == pytest.approx(0.0594, abs=5e-5)
    assert out.result.barrier is None
    assert not [c for c in out.checks if c.passed is False]
    json.dumps(out.to_dict(), allow_nan=False)


def test_csv_pulse_filtered_keeps_the_integral(tmp_path):
    # CFC 60 smooths the drop but keeps ΔV (a low-pass of unit DC gain): 0.5 %.
    path = s5_csv(tmp_path / "uniform.csv", uniform=True)
    raw = analyse_test(path, unit="g", time_unit="ms", impact_speed=V0, cfc=None)
    filt = analyse_test(path, unit="g", time_unit="ms", impact_speed=V0, cfc=60)
    assert filt.result.pulse.delta_v == pytest.approx(raw.result.pulse.delta_v, rel=5e-3)
    assert filt.result.pulse.max_crush == pytest.approx(raw.result.pulse.max_crush, rel=5e-3)
    # ...while the drop at maximum crush is smoothed: 1 ms after it the raw pulse has fallen
    # to c'δ = 79.5 m/s², the filtered one not yet.
    p_raw, p_filt = raw.result.pulse, filt.result.pulse
    i = np.searchsorted(p_raw.time, 0.5 * math.pi / math.sqrt(W2) + 1e-3)
    assert p_raw.deceleration[i] < 80.0 < p_filt.deceleration[i]


def test_csv_needs_units_but_no_impact_speed_for_delta_v(s5_file):
    with pytest.raises(InputError, match="unit"):
        analyse_test(s5_file)
    # ΔV is the integral of the acceleration: no impact speed needed (§5: (1 + k) v0).
    out = analyse_test(s5_file, unit="g", time_unit="ms", cfc=None)
    dv = out.result.delta_v
    assert dv.delta_v == pytest.approx((1 + K) * V0, rel=1e-4)
    assert out.result.pulse is None and out.result.spring_diagram is None
    assert any("needs none" in w and "crush" in w for w in out.warnings)
    assert out.figures[0].draw("si") is not None


def test_nhtsa_10146_barrier_test(shipped_data):
    out = analyse_test(shipped_data / "nhtsa" / "v10146")
    p, b = out.result.pulse, out.result.barrier
    assert out.type == "crash_test_pulse" and out.name == "pulse-10146"
    # The default channels are the rear-seat crossmembers (no c.g. sensor in NCAP tests).
    assert "FLLR" in out.tables[0].note and "FLRR" in out.tables[0].note
    assert p.impact_speed == pytest.approx(57.09 * KMH)
    assert b.mass == 1719.0
    assert not [c.name for c in out.checks if c.passed is False]
    assert any("LC0601" in w for w in out.warnings)  # the two dead wall cells are reported
    law = out.result.bilinear_spring
    assert law.loading_stiffness == pytest.approx(
        1719.0 * out.result.spring_diagram.loading_stiffness_per_mass
    )
    json.dumps(out.to_dict(), allow_nan=False)
    names = {f.name for f in out.figures}
    assert names == {
        "deceleration",
        "velocity",
        "displacement",
        "spring-diagram",
        "force-deflection",
    }
    for fig in out.figures:
        assert fig.draw("us") is not None


def test_nhtsa_10146_same_as_core(shipped_data):
    # The adapter adds nothing to the physics: same numbers as the core on the same signals.
    from crashrecon.io import read_test

    test = read_test(shipped_data / "nhtsa" / "v10146")
    chans = [test.channel(number=n).offset_removed().filtered(60) for n in (93, 94)]
    a = 0.5 * (chans[0].values + chans[1].values)
    # (without a force record the core ends the contact at the largest ΔV)
    core = pulse.analyse_pulse(chans[0].time, a, test.vehicle(1).impact_speed)
    out = analyse_test(
        shipped_data / "nhtsa" / "v10146", channels=[93, 94], cfc=60, at="max_delta_v"
    )
    assert out.result.pulse.delta_v == pytest.approx(core.delta_v, rel=1e-12)
    assert out.result.pulse.max_crush == pytest.approx(core.max_crush, rel=1e-12)


def test_nhtsa_07292_pair(shipped_data):
    out = analyse_test(shipped_data / "nhtsa" / "v07292")
    r = out.result.pair
    assert r.delta_v1 < 0 < r.delta_v2
    assert any("against vehicle 1's travel" in w for w in out.warnings)  # head-on partner
    # At one reading time the x records disagree with momentum by 36 % (test_pulse.py): the
    # 10 % check fails, and a warning gives the records' own scatter during the contact.
    assert [c.name for c in out.checks if c.passed is False] == [
        "momentum: m1·Δv1 = −m2·Δv2 at the one reading time"
    ]
    assert any("disagree with the conservation of momentum" in w for w in out.warnings)
    for fig in out.figures:
        assert fig.draw("si") is not None
    with pytest.raises(InputError, match="vehicle-to-vehicle"):
        analyse_test(shipped_data / "nhtsa" / "v07292", vehicle=1)


def test_nhtsa_channel_choice_errors(shipped_data):
    from crashrecon.io import read_test

    folder = shipped_data / "nhtsa" / "v10146"
    with pytest.raises(InputError, match="not acceleration"):
        analyse_test(folder, channels=[107])  # a wall load cell
    with pytest.raises(InputError, match="vehicle 2"):
        analyse_test(shipped_data / "nhtsa" / "v07292", channels=[149])  # vehicle 1's only
    test = read_test(folder)
    assert [c.number for c in default_channels(test, 1)] == [93, 94]
    with pytest.raises(DataFileError, match="--channel"):
        default_channels(test, 2)


KMH = 1 / 3.6


def test_vehicle_not_in_the_test_is_refused(s5_file, shipped_data):
    # vehicle=0 used to be read as "not given" and analyse vehicle 1 silently
    with pytest.raises(InputError, match="its vehicles are 1"):
        analyse_test(s5_file, unit="g", time_unit="ms", impact_speed=V0, vehicle=0)
    with pytest.raises(InputError, match=r"vehicle 0: .*its vehicles are 1 \(0 is the barrier\)"):
        analyse_test(shipped_data / "nhtsa" / "v10146", vehicle=0)
    with pytest.raises(InputError, match="its vehicles are 1, 2"):
        analyse_test(shipped_data / "nhtsa" / "v07292", vehicle=3)


def test_csv_unit_message_and_time_unit_for_nhtsa(s5_file, shipped_data):
    with pytest.raises(InputError) as info:
        analyse_test(s5_file, impact_speed=V0)
    assert str(info.value) == ("unit: a CSV pulse needs its acceleration unit (g, m/s^2, ft/s^2)")
    folder = shipped_data / "nhtsa" / "v10146"
    with pytest.raises(InputError, match="time_unit 'ms': applies to CSV files only"):
        analyse_test(folder, time_unit="ms")
    with pytest.raises(InputError, match="unit 'g': applies to CSV files only"):
        analyse_test(folder, unit="g")
    # "s" is the CLI's default (and what NHTSA files use): accepted
    assert analyse_test(folder, time_unit="s").result.pulse is not None


def test_nhtsa_07292_no_common_velocity_no_time_of_max_approach(shipped_data):
    out = analyse_test(shipped_data / "nhtsa" / "v07292")
    assert not bool(np.all(out.result.pair.common_velocity_reached))
    rows = {r[0]: r[1] for r in out.tables[1].rows}
    assert rows["common velocity reached"] == "no"
    assert rows["time of maximum mutual approach"] == "not reached"
    assert rows["mutual approach then"] == "not reached"


def _pulse_case(path, extra=""):
    from crashrecon.case import load_case_text

    text = (
        "title: §5 pulse\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: s5, data: '{path}', unit: g, time_unit: ms, "
        f"cfc: null{extra}}}\n"
    )
    return load_case_text(text, "yaml")


def test_crash_test_pulse_is_a_case_file_analysis(s5_file):
    from crashrecon.case import analysis_types
    from crashrecon.solve import run_case

    assert "crash_test_pulse" in analysis_types()
    (out,) = run_case(_pulse_case(s5_file, ", impact_speed: '13.42 m/s'"))
    direct = analyse_test(s5_file, unit="g", time_unit="ms", impact_speed=V0, cfc=None)
    assert out.name == "s5" and out.type == "crash_test_pulse"
    assert out.result.pulse.delta_v == pytest.approx((1 + K) * V0, rel=1e-4)
    # the case-file analysis is the CLI job: the same numbers
    assert out.result.pulse.delta_v == pytest.approx(direct.result.pulse.delta_v, rel=1e-12)
    assert out.result.pulse.restitution == pytest.approx(K, abs=1e-3)


def test_crash_test_pulse_refuses_an_uncertain_window(s5_file):
    from crashrecon.errors import CaseFileError

    with pytest.raises(CaseFileError, match="start_time cannot be uncertain"):
        _pulse_case(s5_file, ", start_time: {uniform: {low: '0 s', high: '1 ms'}}")


def test_crash_test_pulse_in_monte_carlo(s5_file):
    # The record fixes ΔV (∫b dt to separation does not depend on v0); an uncertain stated
    # impact speed gives k = ΔV/v0 − 1 sample by sample.
    from crashrecon.uncertainty import run_monte_carlo

    case = _pulse_case(s5_file, ", impact_speed: {uniform: {low: '13 m/s', high: '14 m/s'}}")
    mc = run_monte_carlo(case, 64, seed=3, chunk_size=32, sensitivity=None, keep_samples="all")
    v0 = mc.inputs["analyses.s5.impact_speed"]
    dv = mc.samples_of("s5.pulse.delta_v")
    assert dv == pytest.approx(np.full(64, (1 + K) * V0), rel=1e-4)
    np.testing.assert_allclose(mc.samples_of("s5.pulse.restitution"), dv / v0 - 1, rtol=1e-12)
    assert v0.min() >= 13 and v0.max() <= 14


def test_no_product_module_is_named_like_a_test():
    from pathlib import Path

    import crashrecon

    src = Path(crashrecon.__file__).parent
    named = [
        p for p in src.rglob("*.py") if p.name.startswith("test_") or p.stem.endswith("_test")
    ]
    assert not named
