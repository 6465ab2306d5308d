"""Monte Carlo in bounded memory, reduced in the workers, the same for any worker count.

Issue 15 items 4–5 and issue 16 item 6. The statistics are checked against an
independent computation (numpy on all the samples at once); the structure that
bounds memory (what a stream keeps) is checked directly. Speed is measured in
``benchmarks/bench_speed.py``, never here.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from crashrecon.case import load_case_text
from crashrecon.uncertainty import NARROW_AT, _Stream, run_monte_carlo

CASE = """
title: mc workers
seed: 5
vehicles:
  a: {mass: {normal: {mean: 1000 kg, sd: 50 kg}}}
  b: {mass: 1000 kg}
analyses:
  - type: collinear_impact
    name: rear
    vehicle_1: a
    vehicle_2: b
    v1: {normal: {mean: 30 m/s, sd: 1 m/s}}
    v2: {normal: {mean: 10 m/s, sd: 2 m/s}}
    restitution: {uniform: {low: 0.1, high: 0.3}}
"""


def _stream(pieces, kind="length"):
    s = _Stream(kind)
    for p in pieces:
        s.add(p)
    return s


def _kept(s: _Stream) -> int:
    """Values a stream holds (not counts): what its memory grows with."""
    return sum(a.size for j in range(3) for a in s.part.inside[j])


def test_many_pieces_give_numpys_statistics_and_keep_few_values():
    rng = np.random.default_rng(11)
    pieces = [rng.gamma(2.0, 3.0, 20_000) for _ in range(60)]  # 1.2 million samples
    a = np.concatenate(pieces)
    s = _stream(pieces)
    st = s.stats("x")
    assert [st.p5, st.p50, st.p95] == list(np.percentile(a, [5, 50, 95]))  # exact
    assert st.mean == pytest.approx(a.mean(), rel=1e-13)
    assert st.sd == pytest.approx(a.std(ddof=1), rel=1e-12)
    # the brackets narrow as samples come: far fewer values than samples are kept
    assert _kept(s) < 3 * 2 * NARROW_AT + 0.1 * pieces[0].size
    assert _kept(s) < a.size / 20


def test_a_stream_that_knows_its_total_keeps_fewer_values_and_the_same_numbers(monkeypatch):
    # the final percentile moves from the current one by √(q(1-q)(1/n - 1/N)) in rank:
    # windows narrowed to that keep less, more so near the end, with the same results
    from crashrecon import _mc_stream

    monkeypatch.setattr(_mc_stream, "NARROW_AT", 256)  # as 10⁸ samples are, at this size
    rng = np.random.default_rng(12)
    pieces = [rng.normal(5.0, 2.0, 20_000) for _ in range(60)]
    a = np.concatenate(pieces)
    plain, knowing = _Stream("length"), _Stream("length", total=a.size)
    peak = [0, 0]
    for p in pieces:
        plain.add(p)
        knowing.add(p)
        peak = [max(peak[0], _kept(plain)), max(peak[1], _kept(knowing))]
    assert knowing.stats("x") == plain.stats("x")
    st = knowing.stats("x")
    assert [st.p5, st.p50, st.p95] == list(np.percentile(a, [5, 50, 95]))  # exact
    assert _kept(knowing) < 0.2 * _kept(plain)  # at the end
    assert peak[1] < 0.9 * peak[0]


@pytest.mark.parametrize(
    ("make", "kind"),
    [
        (lambda rng, n: np.full(n, 7.25), "length"),  # a constant output
        (lambda rng, n: rng.random(n) < 0.3, "flag"),  # a flag
        (lambda rng, n: rng.integers(0, 4, n), "dimensionless"),  # a category
    ],
)
def test_constants_flags_and_categories_are_counted_not_kept(make, kind):
    rng = np.random.default_rng(3)
    pieces = [make(rng, 50_000) for _ in range(12)]
    a = np.concatenate(pieces).astype(float)
    s = _stream(pieces, kind)
    st = s.stats("x")
    assert [st.p5, st.p50, st.p95] == list(np.percentile(a, [5, 50, 95]))
    assert st.mean == pytest.approx(a.mean(), rel=1e-13)
    assert st.sd == pytest.approx(a.std(ddof=1), rel=1e-12, abs=1e-300)
    # every value sits at an end of its bracket: counted; at most the pilot's few kept
    assert _kept(s) <= 2 * NARROW_AT


def test_a_miss_is_never_hidden_by_partials_reduced_with_an_older_plan(monkeypatch):
    # workers reduce with the plan of when their chunk was sent; the stream has
    # narrowed since. With windows made far too narrow (misses on purpose), each
    # result must be numpy's percentiles exactly or a detected miss, never wrong
    from crashrecon import _mc_stream
    from crashrecon._mc_stream import _WindowMissError

    monkeypatch.setattr(_mc_stream, "WINDOW_SIGMAS", 1.0)
    monkeypatch.setattr(_mc_stream, "NARROW_AT", 16)
    outcomes = {"exact": 0, "missed": 0}
    for seed in range(140):  # before partials were counted again, seeds 33, 83, 135 were wrong
        rng = np.random.default_rng(seed)
        pieces = [
            (rng.normal(0, 1, 400) if seed % 2 else rng.integers(0, 9, 400)).astype(float)
            for _ in range(30)
        ]
        s = _Stream("length", total=None if seed % 4 < 2 else 12_000)
        s.add(pieces[0])
        plans = [s.plan]
        for p in pieces[1:]:
            s.merge(plans[max(0, len(plans) - 3)].reduce(p))  # a plan three pieces old
            plans.append(s.plan)
        try:
            st = s.stats("x")
        except _WindowMissError:
            outcomes["missed"] += 1
            continue
        a = np.concatenate(pieces)
        assert [st.p5, st.p50, st.p95] == list(np.percentile(a, [5, 50, 95])), seed
        outcomes["exact"] += 1
    assert outcomes["exact"] > 0 and outcomes["missed"] > 0  # both outcomes were tried


def test_the_order_pieces_arrive_in_does_not_change_a_bit():
    rng = np.random.default_rng(8)
    pieces = [rng.lognormal(1.0, 0.7, 9_000) + 1e5 for _ in range(25)]
    a, b = _Stream("length"), _Stream("length")
    a.add(pieces[0])
    b.add(pieces[0])  # the pilot is the same (the first chunk, in every run)
    plan = a.plan
    parts = [plan.reduce(p) for p in pieces[1:]]  # as workers reduce them
    for p in parts:
        a.merge(p)
    for i in np.random.default_rng(1).permutation(len(parts)):
        b.merge(parts[i])
    assert a.stats("x") == b.stats("x")


def test_statistics_are_bit_identical_for_one_and_two_workers():
    case = load_case_text(CASE)
    kw = {"chunk_size": 6_000, "sensitivity": None}
    one = run_monte_carlo(case, 50_000, seed=5, workers=1, **kw)
    two = run_monte_carlo(case, 50_000, seed=5, workers=2, **kw)
    assert json.dumps(one.to_dict()) == json.dumps(two.to_dict())


def test_cli_json_is_the_same_for_one_and_two_workers(tmp_path):
    path = tmp_path / "case.yaml"
    path.write_text(CASE)
    docs = []
    for w in (1, 2):
        out = tmp_path / f"w{w}.json"
        cmd = [sys.executable, "-c", "import sys; from crashrecon.cli import main; main()"]
        cmd += ["solve", str(path), "--samples", "40000", "--chunk-size", "5000"]
        cmd += ["--workers", str(w), "--json", str(out), "--quiet"]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr
        docs.append(json.loads(out.read_text())["monte_carlo"])
    assert docs[0] == docs[1]
    assert docs[0]["samples_done"] == 40_000


_FAULTS_PER_ROUND = """
import resource, sys, numpy as np
if sys.argv[1] == "start":
    from crashrecon.uncertainty import _pool_worker_start
    _pool_worker_start()
def one_round():  # a chunk's arrays, as a worker allocates and frees them: 150 x 1 MiB
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    arrays = [np.ones(131_072) for _ in range(150)]
    del arrays
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
print([one_round() for _ in range(4)])
"""


def _faults_per_round(mode: str) -> list[int]:
    cmd = [sys.executable, "-c", _FAULTS_PER_ROUND, mode]
    # glibc's defaults, whatever tunables the environment running the tests sets
    env = {k: v for k, v in os.environ.items() if not k.startswith(("MALLOC_", "GLIBC_TUNABLES"))}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True, env=env)
    return json.loads(proc.stdout)


def test_a_pool_worker_keeps_its_freed_chunk_memory():
    """A pool worker's later chunks reuse the first chunk's memory (no page faults):
    without its start-up, glibc hands the memory back and every round faults again.
    """
    import platform

    if platform.libc_ver()[0] != "glibc":  # nothing is set: the call is harmless
        from crashrecon.uncertainty import _pool_worker_start

        assert _pool_worker_start() is None
        return
    plain, started = _faults_per_round("plain"), _faults_per_round("start")
    pages = 150 * 2**20 // 4096
    assert min(plain[1:]) > pages // 2  # the default: each round faults its pages in again
    assert started[0] > pages // 2  # the first round touches new memory
    assert max(started[1:]) < pages // 20  # later rounds reuse it


def test_the_pool_starts_its_workers_with_the_worker_start(monkeypatch):
    import concurrent.futures

    from crashrecon import uncertainty

    seen = []
    real = concurrent.futures.ProcessPoolExecutor

    def recording(*args, **kwargs):
        seen.append(kwargs.get("initializer"))
        return real(*args, **kwargs)

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", recording)
    case = load_case_text(CASE)
    run_monte_carlo(case, 20_000, seed=5, workers=2, chunk_size=5_000, sensitivity=None)
    assert seen == [uncertainty._pool_worker_start]


def test_a_dask_cluster_of_two_workers_gives_the_local_statistics():
    from dask.distributed import Client, LocalCluster

    case = load_case_text(CASE)
    kw = {"chunk_size": 5_000, "sensitivity": None}
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        remote = run_monte_carlo(case, 30_000, seed=2, client=client, **kw)
    local = run_monte_carlo(case, 30_000, seed=2, **kw)
    assert remote.to_dict() == local.to_dict()


def test_another_chunk_size_changes_the_draws_within_their_error():
    # documented (docs/uncertainty.md): each chunk draws from its own stream, so a
    # chunk size gives other draws; the statistics agree within Monte-Carlo error
    case = load_case_text(CASE)
    a = run_monte_carlo(case, 60_000, seed=5, chunk_size=6_000, sensitivity=None)
    b = run_monte_carlo(case, 60_000, seed=5, chunk_size=20_000, sensitivity=None)
    sa = {s.path: s for s in a.stats}
    sb = {s.path: s for s in b.stats}
    assert sa.keys() == sb.keys()
    for path, x in sa.items():
        y = sb[path]
        se = math.hypot(x.sd, y.sd) / math.sqrt(x.n_valid)
        assert abs(x.mean - y.mean) <= 5 * se + 1e-12 * abs(x.mean), path
