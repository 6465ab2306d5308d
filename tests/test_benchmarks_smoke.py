"""Smoke test of benchmarks/run.py: its --quick logic on tiny N, without pycrash.

It keeps the benchmark script from rotting when the core APIs change. It never
asserts on a timing: only that every part of the table is produced, that the
numbers it reports are finite, and that the helpers (exponent fit, unit
conversions into pycrash's inputs) compute what they claim.
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("crashrecon_benchmark_run", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need the module registered
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop(spec.name, None)


def tiny_config(bench):
    return bench.Config(
        quick=True,
        pycrash=False,
        sizes=(200, 2000),
        n_throughput=2000,
        mc_samples=2000,
        repeats=1,
        scalar_repeats=1,
    )


@pytest.fixture(scope="module")
def tiny_run(bench, tmp_path_factory):
    """One run of main() with the tiny config: the table, and the JSON it writes."""
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    saved = bench.make_config
    bench.make_config = lambda quick, no_pycrash: tiny_config(bench)
    try:
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            code = bench.main(["--quick", "--json", str(out)])
    finally:
        bench.make_config = saved
    return code, buf.getvalue(), json.loads(out.read_text(encoding="utf-8"))


def test_quick_main_prints_one_table_with_all_parts(tiny_run):
    code, text, data = tiny_run
    assert code == 0
    parts = {row["part"] for row in data["rows"]}
    assert parts == {
        "0 start-up",
        "1 throughput",
        "1 bandwidth",
        "1 single solve",
        "2 MC",
        "3 pycrash",
        "4 scaling",
        "5 CLI scaling",
    }
    assert "crashrecon benchmark" in text
    for part in parts:
        assert part in text


def test_every_available_solver_is_timed_with_finite_numbers(bench, tiny_run):
    _, _, data = tiny_run
    rows = {r["what"]: r for r in data["rows"] if r["part"] == "1 throughput"}
    assert set(rows) == {w.label for w in bench.WORKLOADS}
    for w in bench.WORKLOADS:
        reason = bench.availability(w)
        if reason:  # a module still being written is reported, not hidden
            assert rows[w.label]["result"].startswith("n/a")
            continue
        assert "M samples/s" in rows[w.label]["result"], rows[w.label]
        per = data["per_solve"][w.key]
        assert math.isfinite(per["vector"]) and per["vector"] > 0
        assert math.isfinite(per["scalar"]) and per["scalar"] > 0


def test_scaling_rows_and_measurements(bench, tiny_run):
    _, _, data = tiny_run
    for key, res in data.get("scaling", {}).items():
        measured = [p for p in res["points"] if "seconds" in p]
        # Scaled solvers run every N; the others a probe (max(N/100, smallest N)) and N.
        assert [p["n"] for p in measured] == [200, 2000], key
        assert all(p["seconds"] > 0 and p["peak_rss_increase"] >= 0 for p in measured)
    labels = [r["what"] for r in data["rows"] if r["part"] == "4 scaling"]
    for key in data.get("scaling", {}):
        if key in bench.SCALED:
            w = bench.WORKLOAD[key]
            assert f"{w.label}: t(N)" in labels
            assert f"{w.label}: exponent p of t ∝ N^p" in labels


def test_pycrash_is_skipped_and_never_imported(tiny_run):
    _, _, data = tiny_run
    (row,) = [r for r in data["rows"] if r["part"] == "3 pycrash"]
    assert row["result"].startswith("skipped")
    assert "pycrash" not in sys.modules


def test_monte_carlo_row_reports_a_measurement_or_why_not(tiny_run):
    _, _, data = tiny_run
    rows = [r for r in data["rows"] if r["part"] == "2 MC"]
    assert rows
    if "monte_carlo" in data:
        (mc,) = data["monte_carlo"]["runs"]  # --quick measures the default call only
        assert mc["variant"] == "default"
        assert mc["samples_done"] == 2000
        assert mc["seconds"] > 0 and mc["peak_rss"] > mc["peak_rss_increase"] >= 0
        whats = [r["what"] for r in rows]
        assert whats[1:] == ["statistics' share, default", "peak memory, default"]
        # the statistics' time is measured inside the call, so it is part of it
        assert 0 < mc["statistics_seconds"] < mc["seconds"]
        assert f"of {mc['seconds']:.2f} s" in rows[1]["result"]
    else:
        assert rows[0]["result"].startswith(("n/a", "error"))


def test_child_mc_runs_a_case_with_distributions(bench, tmp_path):
    pytest.importorskip("crashrecon.uncertainty")
    case = tmp_path / "mc.yaml"
    case.write_text(
        "title: smoke\n"
        "reference: test\n"
        "vehicles:\n"
        "  a: {mass: {normal: {mean: 1500 kg, sd: 50 kg}}}\n"
        "  b: {mass: 1200 kg}\n"
        "analyses:\n"
        "  - type: collinear_impact\n"
        "    name: rear\n"
        "    vehicle_1: a\n"
        "    vehicle_2: b\n"
        "    v1: {uniform: {low: 40 km/h, high: 60 km/h}}\n"
        "    v2: 20 km/h\n"
        "    restitution: 0.2\n",
        encoding="utf-8",
    )
    r = bench.child_mc(str(case), 500, 1, "default")
    assert r["samples_done"] == 500
    assert r["invalid"] == 0
    assert r["analyses"] == ["collinear_impact"]


def test_builtin_mc_case_is_a_valid_s9_s12_case(bench):
    """The fallback case of part 2 must keep validating as the schemas evolve."""
    case_mod = pytest.importorskip("crashrecon.case")
    pytest.importorskip("crashrecon.uncertainty")
    if not all(t in case_mod.analysis_types() for t in bench.MC_TYPES):
        pytest.skip("the §9/§12 analysis adapters are not registered")
    r = bench.child_mc("builtin", 300, 2, "sensitivity=None")
    assert r["analyses"] == list(bench.MC_TYPES)
    assert r["samples_done"] == 300
    assert r["invalid"] == 0  # the drawn ranges are all physically solvable


def test_has_samples_only_matches_the_top_level_key(bench):
    assert bench._has_samples("title: x\nsamples: 1000\n")
    assert not bench._has_samples("title: x\n  samples: 1000\n# samples: 3\n")


def test_fit_exponent_recovers_known_power_laws(bench):
    ns = [10**3, 10**4, 10**5, 10**6]
    linear = [{"n": n, "seconds": 2e-8 * n} for n in ns]
    quadratic = [{"n": n, "seconds": 1e-12 * n**2} for n in ns]
    assert bench.fit_exponent(linear, 10**3) == pytest.approx(1.0, abs=1e-12)
    assert bench.fit_exponent(quadratic, 10**4) == pytest.approx(2.0, abs=1e-12)
    skipped = [*linear[:1], {"n": 10**4, "skipped": "memory"}]
    assert bench.fit_exponent(skipped, 10**3) is None  # one point only


def test_best_time_counts_calls_per_batch(bench):
    calls = []
    t, per_batch, made = bench.best_time(lambda: calls.append(1), repeats=2, min_batch_s=0.001)
    assert t > 0
    assert len(calls) == made == 1 + 2 * per_batch


def test_pycrash_impc_inputs_convert_units_and_mirror_axes(bench):
    case = bench.planar_cases()[2]  # both vehicles yawing, headings not 0
    matched = bench.to_pycrash_impc(case, matched_mass=True)
    nominal = bench.to_pycrash_impc(case, matched_mass=False)
    for i, car in ((1, case.car1), (2, case.car2)):
        v = matched[f"veh{i}"]
        # pycrash's mass is weight/32.2 (slug); matched weight makes it the case's mass.
        assert v["weight"] / bench.PYCRASH_G * bench.SLUG == pytest.approx(car.mass, rel=1e-14)
        assert nominal[f"veh{i}"]["weight"] * bench.LB == pytest.approx(car.mass, rel=1e-14)
        assert v["izz"] * 1.3558179483314004 == pytest.approx(car.yaw_inertia, rel=1e-14)
        # SAE mirror: heading and yaw rate change sign, speed is kept.
        assert v["head_angle"] == pytest.approx(-math.degrees(car.heading))
        assert v["omega_z"] == pytest.approx(-math.degrees(car.yaw_rate))
        speed = math.hypot(v["vx_initial"], v["vy_initial"]) * bench.FT
        assert speed == pytest.approx(math.hypot(*car.velocity), rel=1e-14)
        # The impact point in the vehicle frame is at the same distance from the c.g.
        dist = math.hypot(v["pimpact_x"], v["pimpact_y"]) * bench.FT
        rx = case.impact_point[0] - car.position[0]
        ry = case.impact_point[1] - car.position[1]
        assert dist == pytest.approx(math.hypot(rx, ry), rel=1e-14)
    # Vehicle 1's local velocity: forward component kept, lateral one flips (y right).
    h = case.car1.heading
    vx, vy = case.car1.velocity
    fwd = math.cos(h) * vx + math.sin(h) * vy
    left = -math.sin(h) * vx + math.cos(h) * vy
    assert matched["veh1"]["vx_initial"] * bench.FT == pytest.approx(fwd)
    assert matched["veh1"]["vy_initial"] * bench.FT == pytest.approx(-left)
    # pycrash's tangent direction heading1 + normal + 90° is the mirrored contact plane.
    theta = matched["veh1"]["head_angle"] + matched["sim_inputs"]["impact_norm_deg"] + 90.0
    assert theta == pytest.approx(-math.degrees(case.contact_plane_angle))


def test_pycrash_result_conversion_inverts_the_input_mapping(bench):
    """A pycrash-shaped answer built from crashrecon's ΔVs converts back to the same ΔVs."""
    pytest.importorskip("crashrecon.core.planar")
    case = bench.planar_cases()[0]
    mine = bench.crashrecon_planar(case)
    fake = {}
    for i, car in ((1, case.car1), (2, case.car2)):
        d = mine[f"veh{i}"]
        mph = bench.PYCRASH_FPS_TO_MPH / bench.FT
        post_iso = car.yaw_rate + d["dyaw"]
        fake[f"veh{i}"] = {
            "dvx": d["dvx"] * mph,
            "dvy": -d["dvy"] * mph,
            "oz_deg": -math.degrees(post_iso),
        }
    back = bench.pycrash_planar_result(fake, case)
    assert bench.impc_difference(mine, back) < 1e-14
    fake["veh2"]["dvx"] *= 1.001
    assert bench.impc_difference(mine, bench.pycrash_planar_result(fake, case)) > 1e-4


def test_spring_cases_match_pycrash_sdof_inputs(bench):
    pytest.importorskip("crashrecon.core.springs")
    case = bench.spring_cases()[0]  # §7: 140 000 kp/m per car in series
    sdof = bench.to_pycrash_sdof(case)
    assert sdof["k"] * bench.LBF / bench.FT == pytest.approx(70_000 * 9.80665, rel=1e-14)
    assert sdof["veh1"]["vx_initial"] * bench.MPH == pytest.approx(40 / 3.6, rel=1e-14)
    r = bench.crashrecon_springs(case)
    # §7: ΔV = (1 + k)·m2/(m1 + m2)·(v1 − v2) at pycrash's rounded speeds (mph·1.46667 ft/s).
    closing = (40 - 20) / 3.6 * bench.PYCRASH_MPH_TO_FPS * bench.FT / bench.MPH
    assert r["delta_v2"] == pytest.approx(1.2 * 0.5 * closing, rel=1e-12)
    assert r["max_crush"] == pytest.approx(0.210, abs=5e-4)  # paper §7 prints 0.210 m


def test_sizes_fmt(bench):
    assert bench.fmt_n(10**6) == "10⁶"
    assert bench.fmt_n(20_000) == "20,000"
    assert bench.fmt_time(1.5e-6) == "1.5 µs"
    assert np.isclose(bench.SLUG, 14.593902937206364)


def test_startup_and_cli_scaling_parts_report_finite_measurements(tiny_run):
    _, _, data = tiny_run
    rows = data["startup"]["rows"]
    assert rows[0]["command"] == 'python -c "import numpy"'
    assert all(math.isfinite(r["best_s"]) and r["best_s"] > 0 for r in rows)
    points = data["cli_scaling"]["points"]
    assert points and all(p["peak_rss"] > 0 and math.isfinite(p["seconds"]) for p in points)


def test_the_scaling_fit_recovers_known_exponents():
    spec = importlib.util.spec_from_file_location("bench_speed", BENCH.parent / "bench_speed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    pts = [{"n": n, "t": 3e-6 * n**1.0, "m": 5e7 + 0 * n} for n in (10**4, 10**5, 10**6)]
    assert module.fit(pts, "t") == pytest.approx(1.0, abs=1e-9)
    assert module.fit(pts, "m") == pytest.approx(0.0, abs=1e-9)


def test_the_bandwidth_bound_is_bytes_over_the_measured_bandwidth(bench, tiny_run):
    """Each bound row states bytes per sample / copy bandwidth, and the ratio to it."""
    _, _, data = tiny_run
    rows = [r for r in data["rows"] if r["part"] == "1 bandwidth"]
    assert {r["what"].split(" [")[0] for r in rows} >= {
        "collinear.impact",
        "planar.impact",
        "planar.impact_velocities",
    }
    for r in rows:
        assert "B (" in r["result"] and "GB/s" in r["result"] and "× the bound" in r["result"]
    assert bench.copy_bandwidth(nbytes=2**20, repeats=2) > 0


def test_the_workers_part_runs_three_ways_with_the_same_statistics(bench):
    # part 6 on a small N: three CLI runs (one core, the default, two workers), no verdict
    report = bench.Report()
    bench.part_workers(report, samples=20_000)
    rows = [r for r in report.rows if r.part == "6 workers"]
    assert len(rows) == 4
    res = report.raw["workers"]
    assert res["identical_statistics"] is True
    assert all(math.isfinite(r["seconds"]) for runs in res["runs"] for r in runs)
    assert rows[-1].target == "" and rows[-1].verdict == ""  # judged at 10⁷ only
