"""Monte Carlo and sensitivity: closed-form moments, invalid samples, reproducibility."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats
from typer.testing import CliRunner

from crashrecon import case as case_module
from crashrecon.case import load_case_text
from crashrecon.cli import app
from crashrecon.errors import CaseFileError
from crashrecon.mc_tables import summary_tables
from crashrecon.uncertainty import run_monte_carlo

TWO_CARS = """
title: mc
vehicles:
  a: {{mass: {m1}}}
  b: {{mass: 1000 kg}}
analyses:
  - type: collinear_impact
    name: rear
    vehicle_1: a
    vehicle_2: b
    v1: {v1}
    v2: {v2}
    restitution: {k}
{extra}
"""


def _case(
    m1="1000 kg",
    v1="{normal: {mean: 30 m/s, sd: 1 m/s}}",
    v2="{normal: {mean: 10 m/s, sd: 2 m/s}}",
    k=0.2,
    extra="",
):
    return load_case_text(TWO_CARS.format(m1=m1, v1=v1, v2=v2, k=k, extra=extra))


def test_linear_output_moments_match_closed_form():
    # equal masses: u = (v1 + v2)/2 → mean 20 m/s, sd = sqrt(1² + 2²)/2
    mc = run_monte_carlo(_case(), 200_000, seed=7, sensitivity=None)
    u = mc.samples_of("rear.common_velocity")
    assert u.size == 200_000
    assert u.mean() == pytest.approx(20.0, abs=4 * math.sqrt(5) / 2 / math.sqrt(u.size))
    assert u.std() == pytest.approx(math.sqrt(5) / 2, rel=0.01)


def test_correlation_through_the_copula():
    extra = "correlations:\n  - {inputs: [analyses.rear.v1, analyses.rear.v2], coefficient: 0.5}"
    mc = run_monte_carlo(_case(extra=extra), 200_000, seed=3, sensitivity=None)
    v1, v2 = mc.inputs["analyses.rear.v1"], mc.inputs["analyses.rear.v2"]
    assert np.corrcoef(v1, v2)[0, 1] == pytest.approx(0.5, abs=0.01)
    # var(u) = (σ1² + σ2² + 2ρσ1σ2)/4 = 7/4
    assert mc.samples_of("rear.common_velocity").std() == pytest.approx(math.sqrt(7) / 2, rel=0.01)


def test_invalid_samples_are_counted_with_their_reason():
    # v1 ~ U(0, 10) m/s against v2 = 4 m/s: P(v1 < v2) = 0.4 exactly
    case = _case(v1="{uniform: {low: 0 m/s, high: 10 m/s}}", v2="4 m/s")
    n = 100_000
    mc = run_monte_carlo(case, n, seed=11, sensitivity=None)
    (bad,) = mc.invalid
    assert bad.analysis == "rear"
    assert bad.count + int(mc.valid["rear"].sum()) == n
    assert bad.count / n == pytest.approx(0.4, abs=4 * math.sqrt(0.24 / n))
    assert "do not collide" in bad.reasons[0][0]
    # the valid samples are exactly those with v1 >= v2
    v1 = mc.inputs["analyses.rear.v1"]
    assert np.array_equal(mc.valid["rear"], v1 >= 4.0)
    table = next(t for t in summary_tables(mc) if t.title.startswith("Samples without"))
    assert table.rows[0][1] == str(bad.count)


def test_probability_question_against_the_uniform_cdf():
    extra = "probabilities:\n  - {output: rear.closing_speed, greater_than: 3 m/s}"
    case = _case(v1="{uniform: {low: 4 m/s, high: 10 m/s}}", v2="0 m/s", extra=extra)
    mc = run_monte_carlo(case, 100_000, seed=5, sensitivity=None)
    (p,) = mc.probabilities
    assert p.probability == 1.0
    extra = "probabilities:\n  - {output: rear.closing_speed, greater_than: 7 m/s}"
    mc = run_monte_carlo(
        _case(v1="{uniform: {low: 4 m/s, high: 10 m/s}}", v2="0 m/s", extra=extra), 100_000, seed=5
    )
    (p,) = mc.probabilities
    assert p.probability == pytest.approx(0.5, abs=4 * p.standard_error)
    assert p.standard_error == pytest.approx(math.sqrt(0.25 / 100_000), rel=0.01)


def test_oat_elasticities_closed_form():
    # E = (1 − k²)/2 · m1 m2/(m1 + m2) · v1² (v2 = 0): ∂lnE/∂ln v1 = 2,
    # ∂lnE/∂ln k = −2k²/(1 − k²), ∂lnE/∂ln m1 = m2/(m1 + m2)
    case = _case(
        m1="{normal: {mean: 1500 kg, sd: 10 kg}}",
        v1="{normal: {mean: 20 m/s, sd: 0.5 m/s}}",
        v2="0 m/s",
        k="{uniform: {low: 0.1, high: 0.3}}",
    )
    mc = run_monte_carlo(case, 1000, seed=1, sensitivity="oat")
    sens = next(s for s in mc.sensitivity if s.output == "rear.energy_loss")
    e = dict(zip(sens.inputs, sens.elasticity, strict=True))
    assert e["analyses.rear.v1"] == pytest.approx(2.0, rel=1e-3)
    assert e["analyses.rear.restitution"] == pytest.approx(-2 * 0.04 / (1 - 0.04), rel=1e-3)
    assert e["vehicles.a.mass"] == pytest.approx(1000 / 2500, rel=1e-3)
    # the tornado swing for v1 brackets the nominal output
    i = sens.inputs.index("analyses.rear.v1")
    assert sens.low[i] < sens.nominal < sens.high[i]


def test_sobol_indices_of_a_linear_model():
    # u = (v1 + v2)/2, independent normals σ1 = 1, σ2 = 2: S1 = 0.2, S2 = 0.8 (first = total)
    mc = run_monte_carlo(_case(), 2000, seed=2, sensitivity="sobol", sobol_samples=2**14)
    s = next(x for x in mc.sensitivity if x.output == "rear.common_velocity")
    first = dict(zip(s.inputs, s.sobol_first, strict=True))
    total = dict(zip(s.inputs, s.sobol_total, strict=True))
    assert first["analyses.rear.v1"] == pytest.approx(0.2, abs=0.04)
    assert first["analyses.rear.v2"] == pytest.approx(0.8, abs=0.04)
    assert total["analyses.rear.v1"] == pytest.approx(0.2, abs=0.04)
    assert total["analyses.rear.v2"] == pytest.approx(0.8, abs=0.04)


def test_one_vectorised_call_per_chunk(monkeypatch):
    from crashrecon.analyses.collinear import CollinearImpactAdapter

    original = CollinearImpactAdapter.compute
    calls = []

    def counting(self, x):
        calls.append(np.size(x.v1))
        return original(self, x)

    monkeypatch.setattr(CollinearImpactAdapter, "compute", counting)
    run_monte_carlo(_case(), 100_000, seed=1, chunk_size=25_000, sensitivity=None)
    # one call per chunk (no loop over samples), and the nominal solve presented
    assert sorted(calls) == [1] + [25_000] * 4


def test_a_plain_function_plug_in_is_refused_in_monte_carlo(monkeypatch):
    types = case_module.analysis_types()
    kind = types["collinear_impact"]
    plain = kind.__class__("collinear_impact", kind.spec, kind.run, "")  # no adapter
    monkeypatch.setitem(case_module._REGISTRY, "collinear_impact", plain)
    with pytest.raises(CaseFileError, match=r"three-step crashrecon\.adapter\.Adapter"):
        run_monte_carlo(_case(), 1_000, seed=1, sensitivity=None)


def test_reproducible_and_independent_of_workers():
    a = run_monte_carlo(_case(), 40_000, seed=9, chunk_size=10_000, sensitivity=None)
    b = run_monte_carlo(_case(), 40_000, seed=9, chunk_size=10_000, sensitivity=None, workers=2)
    c = run_monte_carlo(_case(), 40_000, seed=10, chunk_size=10_000, sensitivity=None)
    ua, ub, uc = (m.samples_of("rear.v2_after") for m in (a, b, c))
    assert np.array_equal(ua, ub)
    assert not np.array_equal(ua, uc)


def test_dask_local_cluster_gives_the_same_samples():
    distributed = pytest.importorskip("dask.distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        d = run_monte_carlo(
            _case(), 30_000, seed=4, chunk_size=10_000, client=client, sensitivity=None
        )
    local = run_monte_carlo(_case(), 30_000, seed=4, chunk_size=10_000, sensitivity=None)
    assert np.array_equal(
        d.samples_of("rear.common_velocity"), local.samples_of("rear.common_velocity")
    )


def test_ctrl_c_stops_cleanly_with_what_was_done():
    def interrupt(done, total):
        if done >= 20_000:
            raise KeyboardInterrupt

    mc = run_monte_carlo(
        _case(), 100_000, seed=1, chunk_size=10_000, progress=interrupt, sensitivity=None
    )
    assert mc.interrupted and mc.samples_done == 20_000
    assert mc.samples_of("rear.common_velocity").size == 20_000
    assert any("interrupted" in w for w in mc.warnings)


def test_bad_correlations_are_case_file_errors():
    with pytest.raises(
        CaseFileError,
        match=r"correlations\[0\].inputs\[1\]: 'analyses.rear.restitution' is not an uncertain input",
    ):
        _case(
            extra="correlations:\n  - {inputs: [analyses.rear.v1, analyses.rear.restitution], coefficient: 0.5}"
        )
    extra = """correlations:
  - {inputs: [analyses.rear.v1, analyses.rear.v2], coefficient: 0.9}
  - {inputs: [analyses.rear.v1, vehicles.a.mass], coefficient: 0.9}
  - {inputs: [analyses.rear.v2, vehicles.a.mass], coefficient: -0.9}"""
    case = _case(m1="{normal: {mean: 1000 kg, sd: 10 kg}}", extra=extra)
    with pytest.raises(CaseFileError, match="not positive definite"):
        run_monte_carlo(case, 100, seed=1)


def test_kinds_are_the_declared_ones_not_guessed_from_names():
    mc = run_monte_carlo(_case(), 2000, seed=1, sensitivity=None)
    kinds = {s.path: s.kind for s in mc.stats}
    assert kinds["rear.closing_speed"] == "speed"
    assert kinds["rear.energy_loss"] == "energy"
    assert kinds["rear.restitution_impulse"] == "impulse"
    assert kinds["rear.separation_speed"] == "speed"


def test_angles_are_averaged_on_the_circle():
    from crashrecon.uncertainty import _stats_of

    a = np.deg2rad(np.r_[np.full(500, 359.0), np.full(500, 1.0)])
    st = _stats_of(a, "x.pdof", "angle")
    assert np.rad2deg(st.mean) % 360 == pytest.approx(0.0, abs=1e-9) or np.rad2deg(
        st.mean
    ) % 360 == pytest.approx(360.0, abs=1e-9)
    assert np.rad2deg(st.sd) == pytest.approx(1.0, rel=1e-3)
    assert np.rad2deg(st.p95 - st.p5) == pytest.approx(2.0, abs=1e-9)


def test_fast_sampling_equals_the_quantile_function():
    from scipy import special

    from crashrecon.distributions import parse_distribution

    z = np.random.default_rng(0).standard_normal(10_000)
    u = np.clip(special.ndtr(z), 1e-15, 1 - 1e-15)
    for spec, kind in [
        ({"normal": {"mean": "1 m", "sd": "2 m"}}, "length"),
        ({"uniform": {"low": "1 m", "high": "2 m"}}, "length"),
        ({"triangular": {"low": 0.1, "mode": 0.2, "high": 0.5}}, "dimensionless"),
        ({"lognormal": {"median": "2 m", "sd_log": 0.3}}, "length"),
        (
            {"truncated_normal": {"mean": "1 m", "sd": "1 m", "low": "0 m", "high": "3 m"}},
            "length",
        ),
    ]:
        d = parse_distribution(spec, kind)
        assert np.allclose(d.from_standard_normal(z), d.ppf(u), rtol=1e-9, atol=1e-9)


def test_negative_seed_is_refused():
    from crashrecon.errors import InputError

    with pytest.raises(InputError, match="seed -1"):
        run_monte_carlo(_case(), 100, seed=-1)


def test_cli_monte_carlo_json_and_plots(tmp_path):
    path = tmp_path / "mc.yaml"
    path.write_text(
        TWO_CARS.format(
            m1="1000 kg",
            v1="{normal: {mean: 30 m/s, sd: 1 m/s}}",
            v2="10 m/s",
            k=0.2,
            extra="outputs: [rear.closing_speed]",
        )
    )
    out = tmp_path / "r.json"
    res = CliRunner().invoke(
        app,
        [
            "solve",
            str(path),
            "--samples",
            "5000",
            "--seed",
            "1",
            "--json",
            str(out),
            "--plot",
            str(tmp_path / "fig"),
        ],
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    mc = doc["monte_carlo"]
    assert mc["samples_done"] == 5000 and mc["seed"] == 1
    closing = next(s for s in mc["stats"] if s["path"] == "rear.closing_speed")
    assert closing["mean"] == pytest.approx(20.0, abs=0.1)
    assert stats.norm(20, 1).ppf(0.95) == pytest.approx(closing["p95"], abs=0.1)
    names = sorted(p.name for p in (tmp_path / "fig").glob("*.png"))
    assert "mc-rear.closing_speed.png" in names and "tornado-rear.closing_speed.png" in names
    assert "Monte Carlo: 5000 samples" in res.output


# --- exact statistics without keeping the samples -----------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(65_536, 140_000),
    shape=st.sampled_from(["normal", "sorted", "ties", "constant", "heavy"]),
    seed=st.integers(0, 2**16),
)
def test_fast_percentiles_equal_numpys_bit_for_bit(n, shape, seed):
    from crashrecon.uncertainty import _stats_of

    rng = np.random.default_rng(seed)
    a = {
        "normal": lambda: rng.normal(3.0, 2.0, n),
        "sorted": lambda: np.sort(rng.normal(0.0, 1.0, n)),
        "ties": lambda: np.round(rng.normal(0.0, 2.0, n)),
        "constant": lambda: np.full(n, 7.25),
        "heavy": lambda: rng.standard_cauchy(n),
    }[shape]()
    st_a = _stats_of(a, "x", "length")
    assert [st_a.p5, st_a.p50, st_a.p95] == list(np.percentile(a, [5, 50, 95]))


def _stream_of(pieces, kind="speed"):
    from crashrecon.uncertainty import _Stream

    s = _Stream(kind)
    for p in pieces:
        s.add(p)
    return s


def test_streamed_statistics_equal_those_of_all_samples():
    rng = np.random.default_rng(4)
    a = rng.lognormal(2.0, 0.5, 300_001) + 1e6  # a large mean must not cancel the spread
    a[[5, 77, 100_000]] = [np.nan, np.inf, -np.inf]
    s = _stream_of(np.array_split(a, 7)).stats("x")
    ok = a[np.isfinite(a)]
    assert s.n_valid == ok.size
    assert [s.p5, s.p50, s.p95] == list(np.percentile(ok, [5, 50, 95]))  # exact
    assert s.mean == pytest.approx(ok.mean(), rel=1e-14)
    assert s.sd == pytest.approx(ok.std(ddof=1), rel=1e-9)
    assert _stream_of(np.array_split(a, 7)).nonfinite == 3


def test_a_misleading_first_piece_is_detected_not_hidden():
    from crashrecon.uncertainty import _WindowMissError

    # not independent draws: the first piece lies far below the rest
    pieces = [np.linspace(0, 1, 50_000), np.linspace(10, 11, 50_000)]
    with pytest.raises(_WindowMissError):
        _stream_of(pieces).stats("x")


def test_statistics_do_not_depend_on_which_samples_are_kept(monkeypatch):
    import crashrecon.uncertainty as unc

    case = _case(k="{uniform: {low: 0.1, high: 0.3}}")
    listed = run_monte_carlo(case, 60_000, seed=3, chunk_size=7_000, keep_samples="listed")
    kept = run_monte_carlo(case, 60_000, seed=3, chunk_size=7_000, keep_samples="all")
    assert listed.stats == kept.stats
    u = kept.samples_of("rear.common_velocity")
    st_u = next(s for s in kept.stats if s.path == "rear.common_velocity")
    assert [st_u.p5, st_u.p50, st_u.p95] == list(np.percentile(u, [5, 50, 95]))
    with pytest.raises(CaseFileError, match="samples were not kept"):
        listed.samples_of("rear.common_velocity")
    # brackets too narrow to hold the percentiles: the run repeats keeping every
    # sample and gives the same numbers
    monkeypatch.setattr(unc, "WINDOW_SIGMAS", 0.0)
    narrow = run_monte_carlo(case, 60_000, seed=3, chunk_size=7_000, keep_samples="listed")
    assert narrow.stats == kept.stats


def test_a_check_failing_in_one_chunk_fails_the_run():
    from dataclasses import dataclass

    from crashrecon.output import AnalysisOutput, Check, Value
    from crashrecon.uncertainty import _Tracker

    @dataclass(frozen=True)
    class R:
        x: np.ndarray

    def piece(x, passed):
        return AnalysisOutput(
            name="a",
            type="t",
            title="t",
            result=R(x),
            checks=(Check("c", passed, Value(x, "speed")),),
            warnings=(f"w{passed}", f"car2: weight {x[0] + 1:.1f} % off", "car1: weight 1 % off"),
        )

    tr = _Tracker("a", 30, "all", set())
    tr.add(1, 10, [(np.arange(10), piece(np.full(10, 2.0), False))])
    tr.add(0, 0, [(np.arange(10), piece(np.full(10, 1.0), True))])
    out, _ = tr.finish()
    assert out.checks[0].passed is False
    # distinct warnings are all kept; one that differs only in its numbers is said
    # once, as the first chunk says it
    assert out.warnings == (
        "wTrue",
        "car2: weight 2.0 % off",
        "car1: weight 1 % off",
        "wFalse",
    )
    # kept samples come in chunk order, whatever order the chunks finished in
    assert np.array_equal(out.result.x, np.r_[np.full(10, 1.0), np.full(10, 2.0)])
    assert out.checks[0].measured.si.mean == pytest.approx(1.5)


@pytest.mark.parametrize(
    ("spec", "kind"),
    [
        ({"normal": {"mean": "1 m", "sd": "2 m"}}, "length"),
        ({"uniform": {"low": "1 m", "high": "2 m"}}, "length"),
        ({"triangular": {"low": 0.1, "mode": 0.2, "high": 0.5}}, "dimensionless"),
        ({"lognormal": {"median": "2 m", "sd_log": 0.3}}, "length"),
        (
            {"truncated_normal": {"mean": "1 m", "sd": "1 m", "low": "0 m", "high": "3 m"}},
            "length",
        ),
    ],
)
def test_native_sampling_has_the_stated_distribution(spec, kind):
    from crashrecon.distributions import parse_distribution

    d = parse_distribution(spec, kind)
    x = d.sample(np.random.default_rng(12), 200_000)
    # Kolmogorov–Smirnov at the 0.1 % level (fixed seed: deterministic)
    assert stats.kstest(x, d.frozen().cdf).statistic < 1.95 / math.sqrt(x.size)


def test_unknown_output_paths_fail_before_the_run():
    extra = "outputs: [nope.closing_speed]"
    with pytest.raises(CaseFileError, match="no analysis named 'nope'"):
        run_monte_carlo(_case(extra=extra), 1_000_000, seed=1)


def test_cli_chunk_size_defaults_to_the_runners():
    import inspect

    from crashrecon import cli, jobs
    from crashrecon.uncertainty import DEFAULT_CHUNK

    assert inspect.signature(cli.solve).parameters["chunk_size"].default == DEFAULT_CHUNK
    # the report's run (crashrecon.jobs) too
    assert jobs.REPORT_CHUNK == DEFAULT_CHUNK
    assert inspect.signature(jobs.monte_carlo).parameters["chunk_size"].default == DEFAULT_CHUNK


@pytest.mark.parametrize("example", ["seed-s9-right-angle", "seed-s12-energy-balance"])
def test_every_summarised_output_has_a_declared_kind(example):
    # a field no table shows is labelled by its result class, never left as "SI"
    # (a PDOF in degrees labelled SI would claim radians)
    from importlib.resources import files

    text = (files("crashrecon") / "examples" / f"{example}.yaml").read_text()
    text = text.replace('speed: "12 m/s"}', 'speed: {uniform: {low: "11 m/s", high: "13 m/s"}}}')
    text = text.replace("friction: 0.35", "friction: {uniform: {low: 0.3, high: 0.4}}")
    mc = run_monte_carlo(load_case_text(text), 3000, seed=1, sensitivity=None)
    assert mc.stats
    assert not [s.path for s in mc.stats if s.kind == "si"]
    assert not [s.path for s in mc.stats if s.path.endswith("pdof_deg")]


@pytest.mark.parametrize("chunk_size", [0, 2.5, True])
def test_a_chunk_size_that_is_not_a_positive_integer_is_refused(chunk_size):
    from crashrecon.errors import InputError

    with pytest.raises(InputError, match="chunk_size"):
        run_monte_carlo(_case(), 100, seed=1, chunk_size=chunk_size)


def test_an_output_undefined_in_every_sample_is_not_a_failed_sample():
    """A rigid wall's mass is inf in every draw: that is the configuration, not draws
    without a solution, and the masses show in kg (not "SI")."""
    case = load_case_text(
        """
vehicles:
  car: {mass: {normal: {mean: 1960 kg, sd: 50 kg}}}
analyses:
  - type: spring_two_vehicles
    name: barrier
    vehicle_1: car
    wall: true
    v1: 13.42 m/s
    crush_1: {stiffness_per_mass: 700 1/s^2, restitution: 0.265}
"""
    )
    mc = run_monte_carlo(case, 500, seed=1, sensitivity=None)
    assert mc.invalid == ()
    stats_by_path = {s.path: s for s in mc.stats}
    assert "barrier.mass2" not in stats_by_path
    mass1 = stats_by_path["barrier.mass1"]
    assert mass1.kind == "mass" and mass1.n_valid == 500
    # the reduced mass against a wall is the car's mass, draw by draw
    assert stats_by_path["barrier.reduced_mass"].mean == pytest.approx(mass1.mean, rel=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    st.floats(-1e6, 1e6),
    st.floats(1e-9, 1e6),
    st.sampled_from(["normal", "uniform", "triangular", "lognormal", "truncated_normal"]),
)
def test_nominal_values_are_the_distributions_own(centre, width, family):
    from crashrecon.distributions import Distribution

    params = {
        "normal": {"mean": centre, "sd": width},
        "uniform": {"low": centre, "high": centre + width},
        "triangular": {"low": centre, "mode": centre + width / 3, "high": centre + width},
        "lognormal": {"median": abs(centre) + 1.0, "sd_log": min(width, 3.0)},
        "truncated_normal": {
            "mean": centre,
            "sd": width,
            "low": centre - width,
            "high": centre + 2 * width,
        },
    }[family]
    d = Distribution(family, tuple(params.items()), "speed")
    # mean (normal, uniform, truncated normal), mode (triangular), median (lognormal):
    # scipy's frozen distribution is the independent value
    f = d.frozen()
    expected = {"triangular": params.get("mode"), "lognormal": float(f.median())}.get(
        family, float(f.mean())
    )
    assert d.nominal == pytest.approx(expected, rel=1e-12, abs=1e-9 * width)


def test_statistics_are_the_same_reduced_on_one_thread_or_two(monkeypatch):
    # a chunk's outputs (and the pilot's stream starts) are reduced on the core's
    # threads: the statistics must not depend on how many, nor errors get lost
    import crashrecon._mc_stream as stream_module
    from crashrecon.core import _threads

    case = _case(k="{uniform: {low: 0.1, high: 0.3}}")
    runs = {}
    for n_threads in (1, 2):
        monkeypatch.setattr(_threads, "get_threads", lambda n=n_threads: n)
        runs[n_threads] = run_monte_carlo(
            case, 60_000, seed=4, chunk_size=7_000, keep_samples="listed"
        )
    assert runs[1].stats == runs[2].stats and len(runs[1].stats) > 10
    assert runs[1].input_stats == runs[2].input_stats

    def broken(self, values):
        raise RuntimeError("reduction failed")

    for name in ("reduce", "start"):
        target = stream_module._Plan if name == "reduce" else stream_module._Stream
        with monkeypatch.context() as m:
            m.setattr(target, name, broken)
            with pytest.raises(RuntimeError, match="reduction failed"):
                run_monte_carlo(case, 30_000, seed=4, chunk_size=7_000, sensitivity=None)


def test_constant_pieces_reduce_without_the_kernel_to_the_same_statistics(monkeypatch):
    # a constant output (one value broadcast, or computed equal in every sample) is
    # reduced in closed form; its statistics are those of all its samples, and a
    # constant piece of an output that varies elsewhere is counted where it lies
    import crashrecon._reduce_kernel as kernel

    calls = []
    real = kernel.reduce
    monkeypatch.setattr(kernel, "reduce", lambda *a: calls.append(1) or real(*a))
    const = [np.full(40_000, 3.5), np.broadcast_to(3.5, (50_000,)), np.full(30_000, 3.5)]
    s = _stream_of(const).stats("x")
    assert not calls  # the pilot was one value: no piece went through the kernel
    assert (s.n_valid, s.mean, s.sd, s.p5, s.p50, s.p95) == (120_000, 3.5, 0.0, 3.5, 3.5, 3.5)
    rng = np.random.default_rng(8)
    pieces = [
        rng.normal(10.0, 2.0, 40_000),
        np.broadcast_to(np.float64(10.01), (300,)),  # inside the median's window
        np.broadcast_to(np.float64(-5.0), (200,)),  # below every window
        np.broadcast_to(np.float64(np.nan), (100,)),
        rng.normal(10.0, 2.0, 40_000),
    ]
    s = _stream_of(pieces).stats("x")
    every = np.concatenate([np.asarray(p) for p in pieces])
    ok = every[np.isfinite(every)]
    assert s.n_valid == ok.size
    assert [s.p5, s.p50, s.p95] == list(np.percentile(ok, [5, 50, 95]))
    assert s.mean == pytest.approx(ok.mean(), rel=1e-13)
    assert s.sd == pytest.approx(ok.std(ddof=1), rel=1e-9)


@pytest.mark.parametrize("chunk_size", [7_000, 6_999])
def test_the_draw_masks_are_the_same_kept_as_bits_or_as_bytes(chunk_size):
    # the validity of each draw is kept one bit a draw where chunks start on whole
    # bytes; a chunk size that is not a multiple of 8 keeps a byte a draw: same masks
    from crashrecon.uncertainty import DrawMasks, _DrawMask

    n = 30_001
    mc = run_monte_carlo(
        _case(v1="{uniform: {low: 0 m/s, high: 10 m/s}}", v2="4 m/s"), n, seed=5,
        chunk_size=chunk_size, sensitivity=None, keep_inputs=True,
    )  # fmt: skip
    assert isinstance(mc.valid, DrawMasks) and list(mc.valid) == ["rear"]
    assert mc.valid.masks["rear"].packed == (chunk_size % 8 == 0)
    mask = mc.valid["rear"]
    assert mask.dtype == bool and mask.shape == (n,)
    np.testing.assert_array_equal(mask, mc.inputs["analyses.rear.v1"] >= 4.0)
    assert 0 < mask.sum() < n
    mask[:] = False  # a read is a copy: the result keeps its masks
    assert mc.valid["rear"].sum() > 0
    # packing round trip at every length around whole bytes
    rng = np.random.default_rng(2)
    for size in (1, 7, 8, 9, 16, 1001):
        bits = rng.random(size) < 0.5
        np.testing.assert_array_equal(_DrawMask.of(bits).array(), bits)


@pytest.mark.parametrize("chunk_size", [16, 13])
def test_a_draw_mask_marks_failures_and_a_chunk_set_again_replaces_them(chunk_size):
    # only failures are written (a run without any writes nothing): chunks all solved,
    # some failed, and a chunk first failed then all solved read back as set last
    from crashrecon.uncertainty import _DrawMask

    n = 5 * chunk_size - 3
    m = _DrawMask(n, chunk_size)
    assert m.array().all() and m.array().shape == (n,)
    rng = np.random.default_rng(4)
    want = np.ones(n, bool)
    for at in range(0, n, chunk_size):
        size = min(chunk_size, n - at)
        mask = rng.random(size) < 0.6 if at // chunk_size % 2 else np.ones(size, bool)
        m.set(at, mask)
        want[at : at + size] = mask
    assert not want.all()
    np.testing.assert_array_equal(m.array(), want)
    m.set(chunk_size, np.ones(chunk_size, bool))
    want[chunk_size : 2 * chunk_size] = True
    np.testing.assert_array_equal(m.array(), want)
    a, b = (chunk_size // 8, chunk_size // 4) if m.packed else (chunk_size, 2 * chunk_size)
    assert not m.failed[a:b].any()  # the failures set before are cleared
