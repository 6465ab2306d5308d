"""crash_test_pulse in three steps: it is an Adapter, Monte Carlo reads the record in step (a)
and runs only inputs and compute on the drawn impact speed and mass, and the samples
equal the core called directly, draw by draw, on a record conditioned here apart from
the adapter (channels averaged, pre-trigger offset removed, CFC 60)."""

from __future__ import annotations

import numpy as np
import pytest

import crashrecon.io
import crashrecon.uncertainty as unc
from crashrecon.adapter import Adapter
from crashrecon.analyses.crash_pulse import CrashTestPulseAdapter, analyse_test
from crashrecon.case import analysis_type, load_case_text
from crashrecon.core import pulse, signals
from crashrecon.errors import CaseFileError, CrashReconError
from crashrecon.solve import run_case

CAMRY = """
title: NHTSA 10146 with a drawn impact speed and test mass
vehicles: {}
analyses:
  - type: crash_test_pulse
    name: camry
    data: nhtsa/v10146
    severity: true
    impact_speed: {normal: {mean: 57 km/h, sd: 1 km/h}}
    mass: {normal: {mean: 1719 kg, sd: 20 kg}}
"""


def _conditioned(values, time):
    """Offset before t = 0 removed, then CFC 60 (SAE J211), as the pulse analysis says."""
    a = signals.remove_offset(time, values)
    return signals.cfc_filter(a, signals.uniform_sampling_interval(time), 60)


def _camry_record(shipped_data):
    """Rear-seat crossmember x accelerometers 93 and 94 averaged, and the wall's force."""
    test = crashrecon.io.read_test(shipped_data / "nhtsa" / "v10146")
    chans = [test.channel(number=n) for n in (93, 94)]
    t = chans[0].time
    a = np.mean([_conditioned(c.values, t) for c in chans], axis=0)
    wall = test.barrier_force()
    force = _conditioned(-wall.force, wall.time)  # the file's wall Fx is negative
    return t, a, force


def test_crash_test_pulse_is_an_adapter():
    kind = analysis_type("crash_test_pulse")
    assert isinstance(kind.adapter, CrashTestPulseAdapter)
    assert isinstance(kind.adapter, Adapter)


def test_monte_carlo_reads_the_record_per_chunk_and_runs_only_inputs_and_compute(
    monkeypatch, shipped_data
):
    presented, reads = [], []
    real_present, real_read = CrashTestPulseAdapter.present, crashrecon.io.read_test

    def counting(self, *args):
        presented.append(1)
        return real_present(self, *args)

    def reading(*args, **kwargs):
        reads.append(1)
        return real_read(*args, **kwargs)

    def no_arrays_in_models(*args, **kwargs):  # the old path put arrays into the specs
        raise AssertionError("arrays were put into the pydantic models")

    monkeypatch.setattr(CrashTestPulseAdapter, "present", counting)
    monkeypatch.setattr(crashrecon.io, "read_test", reading)
    monkeypatch.setattr(unc, "substitute", no_arrays_in_models)
    mc = unc.run_monte_carlo(
        load_case_text(CAMRY), 48, seed=5, chunk_size=16, sensitivity=None, keep_samples="all"
    )
    assert len(presented) == 1  # the nominal run's presentation, not once per chunk
    # step (a) reads the file: once for the nominal solve and once per chunk of 16 draws
    # (uncertainty runs inputs() in each chunk's job), never once per draw
    assert len(reads) == 1 + 48 // 16
    v0 = mc.inputs["analyses.camry.impact_speed"]
    m = mc.inputs["analyses.camry.mass"]
    monkeypatch.undo()

    # the core, draw by draw, on the record conditioned here
    t, a, force = _camry_record(shipped_data)
    dv = mc.samples_of("camry.pulse.delta_v")
    k = mc.samples_of("camry.pulse.restitution")
    impulse = mc.samples_of("camry.barrier.impulse")
    momentum = mc.samples_of("camry.barrier.momentum_change")
    stiffness = mc.samples_of("camry.bilinear_spring.loading_stiffness")
    for i in (0, 17, 47):
        b = pulse.analyse_barrier_test(t, force, a, float(v0[i]), float(m[i]))
        law = pulse.bilinear_equivalent(pulse.spring_diagram(b.pulse), float(m[i]))
        assert dv[i] == pytest.approx(b.pulse.delta_v, rel=1e-12)
        assert k[i] == pytest.approx(b.pulse.restitution, rel=1e-12)
        assert impulse[i] == pytest.approx(b.impulse, rel=1e-12)
        assert stiffness[i] == pytest.approx(law.loading_stiffness, rel=1e-12)
    # the definitions: k = ΔV/v0 − 1 and the accelerometer's momentum change m·ΔV
    np.testing.assert_allclose(k, dv / v0 - 1, rtol=1e-12)
    np.testing.assert_allclose(momentum, m * dv, rtol=1e-12)
    # statistics in the kinds the results declare, not in SI for want of a table
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["camry.spring_diagram.loading_area"] == "energy_per_mass"
    assert kinds["camry.spring_diagram.loading_stiffness_per_mass"] == "frequency_squared"
    assert kinds["camry.barrier.momentum_change"] == "impulse"
    # checks() runs on the drawn arrays: each check's failed draws are counted one by one
    (out,) = mc.outputs
    check = next(c for c in out.checks if c.name.startswith("barrier impulse equals"))
    assert check.draws == 48
    assert check.failed_draws == int(np.count_nonzero(np.abs(impulse / momentum - 1) > 0.05))
    # the nominal presentation, severity included (the record's: no drawn input changes it)
    assert "Occupant severity of vehicle 1 (2018)" in [tb.title for tb in out.tables]


def test_csv_pulse_in_monte_carlo_equals_the_core_on_the_drawn_inputs(tmp_path):
    # a half-sine pulse of 0.1 s, 25 g peak (ΔV 15.6 m/s: the car stops and rebounds);
    # no barrier record, so no wall force
    t = np.round(np.arange(0.0, 0.2 + 1e-9, 1e-4), 10)
    g = np.where(t <= 0.1, -25.0 * np.sin(np.pi * t / 0.1), 0.0)
    path = tmp_path / "half-sine.csv"
    path.write_text(
        "t,a\n" + "\n".join(f"{ti:.4f},{gi:.12g}" for ti, gi in zip(t, g, strict=True))
    )
    case = load_case_text(
        "title: t\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: p, data: '{path}', unit: g, cfc: null, "
        "impact_speed: {uniform: {low: '12.6 m/s', high: '13.4 m/s'}}, "
        "mass: {uniform: {low: '1200 kg', high: '1400 kg'}}}\n",
        "yaml",
    )
    mc = unc.run_monte_carlo(case, 40, seed=2, chunk_size=10, sensitivity=None, keep_samples="all")
    v0, m = mc.inputs["analyses.p.impact_speed"], mc.inputs["analyses.p.mass"]
    acc = g * 9.80665
    stiffness = mc.samples_of("p.bilinear_spring.loading_stiffness")
    crush = mc.samples_of("p.pulse.max_crush")
    for i in range(0, 40, 13):
        p = pulse.analyse_pulse(t, acc, float(v0[i]))
        law = pulse.bilinear_equivalent(pulse.spring_diagram(p), float(m[i]))
        assert crush[i] == pytest.approx(p.max_crush, rel=1e-12)
        assert stiffness[i] == pytest.approx(law.loading_stiffness, rel=1e-12)
    # ΔV of a half sine, 2 A T / π, whatever speed is stated (trapezoid error at 1e-4 s)
    dv = mc.samples_of("p.pulse.delta_v")
    np.testing.assert_allclose(dv, 2 * 25 * 9.80665 * 0.1 / np.pi, rtol=1e-5)


def test_case_file_and_cli_run_the_same_steps(shipped_data):
    case = load_case_text(
        "title: t\nvehicles: {}\nanalyses:\n"
        "  - {type: crash_test_pulse, name: camry, data: nhtsa/v10146, at: max_delta_v}\n",
        "yaml",
    )
    spec = case.analyses[0]
    from_case = analysis_type("crash_test_pulse").run(spec, case)
    from_cli = analyse_test(shipped_data / "nhtsa" / "v10146", at="max_delta_v")
    assert from_case.name == "camry" and from_cli.name == "pulse-10146"
    assert from_case.to_dict()["result"] == from_cli.to_dict()["result"]
    assert [tb.rows for tb in from_case.tables] == [tb.rows for tb in from_cli.tables]
    assert [c.passed for c in from_case.checks] == [c.passed for c in from_cli.checks]


@pytest.mark.parametrize(
    ("data", "extra", "key"),
    [
        # no impact speed: ΔV alone, which needs no mass
        ("CSV", "mass: {uniform: {low: '1200 kg', high: '1400 kg'}}", "mass"),
    ],
)
def test_a_drawn_input_the_analysis_does_not_use_is_refused(tmp_path, data, extra, key):
    if data == "CSV":
        path = tmp_path / "p.csv"
        path.write_text("t,a\n0,0\n0.001,-10\n0.002,-10\n0.003,0\n")
        data = str(path)
    case = load_case_text(
        "title: t\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: p, data: '{data}', unit: g, cfc: null, {extra}}}\n"
        if key == "mass"
        else "title: t\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: p, data: '{data}', {extra}}}\n",
        "yaml",
    )
    with pytest.raises(CaseFileError, match=f"{key}.* of crash_test_pulse cannot be uncertain"):
        unc.run_monte_carlo(case, 8, seed=1, sensitivity=None)


@pytest.mark.parametrize(
    "extra", ["impact_speed: {uniform: {low: 50 km/h, high: 60 km/h}}", "mass: 1500 kg"]
)
def test_a_speed_or_mass_given_for_a_vehicle_to_vehicle_test_is_refused(extra):
    # the file's speeds and masses are both vehicles'; the case's value would be ignored
    case = load_case_text(
        "title: t\nvehicles: {}\nanalyses:\n"
        f"  - {{type: crash_test_pulse, name: p, data: nhtsa/v07292, {extra}}}\n",
        "yaml",
    )
    field = extra.partition(":")[0]
    with pytest.raises(
        CrashReconError, match=f"{field}.*applies to one vehicle against a barrier"
    ):
        run_case(unc.nominal_case(case))
    if "uniform" in extra:
        with pytest.raises(CrashReconError, match="applies to one vehicle against a barrier"):
            unc.run_monte_carlo(case, 8, seed=1, sensitivity=None)


def test_monte_carlo_without_every_sample_kept_rebuilds_the_result():
    # "listed" keeps no output's samples here: the result is rebuilt around statistics,
    # which the spring diagram's law would refuse in its own validation (found at 2000
    # draws, past the keep budget)
    mc = unc.run_monte_carlo(
        load_case_text(CAMRY),
        400,
        seed=1,
        chunk_size=200,
        sensitivity=None,
        keep_samples="listed",
    )
    (out,) = mc.outputs
    stiffness = out.result.bilinear_spring.loading_stiffness
    assert isinstance(stiffness, unc.OutputStats)
    kept = unc.run_monte_carlo(
        load_case_text(CAMRY), 400, seed=1, chunk_size=200, sensitivity=None, keep_samples="all"
    )
    samples = kept.samples_of("camry.bilinear_spring.loading_stiffness")
    assert stiffness.mean == pytest.approx(np.mean(samples), rel=1e-12)
