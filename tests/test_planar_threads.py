"""Tests of the blocked, threaded evaluation of crashrecon.core.planar and of crashrecon.core._threads.

The threaded path must give the serial results bit for bit and the same errors
(message, check and the mask of offending samples) for any block size; the
fast paths (branch-free select, input-check shortcuts, shared read-only
outputs) must equal what they replace.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crashrecon.core import _ranges, _threads, planar
from crashrecon.core._checks import check_finite, check_positive, check_positive_or_inf
from crashrecon.core.planar import PlanarBody
from crashrecon.errors import CrashReconError, InputError, NoSolutionError

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def leaves(obj, prefix=""):
    """Every array of a result (recursively), as name -> array."""
    out = {}
    for name in obj.__dataclass_fields__:
        val = getattr(obj, name)
        if hasattr(val, "__dataclass_fields__"):
            out.update(leaves(val, f"{prefix}{name}."))
        elif val is not None:
            out[prefix + name] = np.asarray(val)
    return out


def assert_identical(a, b):
    """Same fields, shapes, dtypes and bits (NaN included)."""
    la, lb = leaves(a), leaves(b)
    assert la.keys() == lb.keys()
    for key in la:
        x, y = la[key], lb[key]
        assert x.dtype == y.dtype and x.shape == y.shape, key
        assert x.tobytes() == y.tobytes(), key


def outcome(fn):
    """A result, or the error's type, message, check and offending samples."""
    try:
        return fn()
    except CrashReconError as exc:
        mask = getattr(exc, "mask", None)
        where = None if mask is None else np.flatnonzero(np.asarray(mask)).tolist()
        return (type(exc), str(exc), getattr(exc, "check", None), where)


def random_case(seed, n, bad):
    """n impacts of random vehicles; the samples in ``bad`` move apart or have a bad plane."""
    rng = np.random.default_rng(seed)
    m1, m2 = rng.uniform(800, 2500, n), rng.uniform(800, 2500, n)
    j1, j2 = m1 * rng.uniform(1.0, 1.6, n) ** 2, m2 * rng.uniform(1.0, 1.6, n) ** 2
    c = np.stack([np.full(n, 2.0), rng.uniform(-0.4, 0.4, n)], -1)
    x2 = np.stack([np.full(n, 2.9), rng.uniform(-0.6, 0.6, n)], -1)
    v1 = np.stack([rng.uniform(8, 25, n), np.zeros(n)], -1)
    v2 = np.stack([np.zeros(n), -rng.uniform(5, 15, n)], -1)
    theta = np.pi / 2 + rng.uniform(-0.15, 0.15, n)
    k, mu = rng.uniform(0, 0.4, n), rng.uniform(0.1, 0.7, n)
    for i, kind in bad:
        if i < n:
            if kind == "approach":
                v1[i] *= -1.0
            else:  # a contact plane through both c.g.s
                theta[i] = np.arctan2(x2[i, 1], x2[i, 0])
    b1 = PlanarBody(m1, j1, (0.0, 0.0), 0.0, v1, rng.uniform(-0.3, 0.3, n))
    b2 = PlanarBody(m2, j2, x2, -np.pi / 2, v2, 0.0)
    return b1, b2, c, theta, k, mu


def run_with(block, threads, task, fn):
    """``fn``'s outcome with error blocks of ``block`` samples, on ``threads`` threads
    taking ranges of ``task`` samples (small here, so that the threads do split the run)."""
    old = planar.BLOCK_SIZE, _ranges.TASK_SIZE
    try:
        planar.BLOCK_SIZE, _ranges.TASK_SIZE = block, task
        with _threads.threads(threads):
            return outcome(fn)
    finally:
        planar.BLOCK_SIZE, _ranges.TASK_SIZE = old


bad_samples = st.lists(
    st.tuples(st.integers(0, 60), st.sampled_from(["approach", "plane"])), max_size=4
)


@SETTINGS
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 9),
    st.integers(-2, 2),
    st.integers(1, 6),
    st.integers(1, 3),
    bad_samples,
    st.booleans(),
)
def test_threaded_blocks_equal_serial_unblocked_results_and_errors(
    seed, block, extra, nblocks, task, bad, obstacle
):
    # N around block boundaries (a partial last block, exactly full blocks, one block).
    n = max(1, block * nblocks + extra)
    b1, b2, c, theta, k, mu = random_case(seed, n, bad)
    if obstacle:
        b2 = PlanarBody.obstacle()
    for fn in (
        lambda: planar.impact(b1, b2, c, theta, k, mu),
        lambda: planar.impact_velocities(b1, b2, c, theta, k, mu),
        lambda: planar.impact(b1, b2, c, theta, k),  # μ = ∞: some need tension
    ):
        serial = run_with(block, 1, 10**9, fn)
        threaded = run_with(block, 2, task, fn)
        whole = run_with(10**9, 1, 10**9, fn)
        if isinstance(serial, tuple):  # an error: the same in every detail
            assert threaded == serial
            # Unblocked, another check may come first (as it always could).
            assert isinstance(whole, tuple)
        else:
            assert_identical(threaded, serial)
            assert_identical(whole, serial)


def test_errors_of_a_failing_task_are_those_of_its_blocks():
    # Blocks of 4, the 40 samples in ranges of 5 on two threads: the failing samples sit
    # in different blocks and ranges; errors name the first and count all, as serially.
    v = np.tile([12.0, 0.0], (40, 1))
    v[[5, 6, 9, 30]] *= -1
    car1 = PlanarBody(1000.0, 1500.0, (0.0, 0.0), 0.0, v)
    car2 = PlanarBody(1000.0, 1500.0, (2.9, 0.0), -np.pi / 2, (0.0, -8.0))
    serial = run_with(4, 1, 10**9, lambda: planar.impact(car1, car2, (2.0, 0.0), np.pi / 2))
    threaded = run_with(4, 2, 3, lambda: planar.impact(car1, car2, (2.0, 0.0), np.pi / 2))
    assert serial == threaded
    assert serial[0] is NoSolutionError and serial[3] == [5, 6, 9, 30]
    assert "(sample 5, and 1 more)" in serial[1] and "[4 samples in all]" in serial[1]


def test_outputs_that_restate_inputs_are_shared_read_only_views():
    b1, b2, c, theta, k, mu = random_case(3, 50, [])
    r = planar.impact(b1, b2, c, theta, k, mu)
    assert r.vehicle2.impulse is r.impulse
    assert r.vehicle1.impulse_point is r.impact_point is r.vehicle2.impulse_point
    np.testing.assert_array_equal(r.vehicle1.velocity_before, b1.velocity)
    np.testing.assert_array_equal(r.vehicle1.yaw_rate_before, b1.yaw_rate)
    np.testing.assert_array_equal(r.impact_point, c)
    np.testing.assert_array_equal(r.vehicle1.impulse, -r.impulse)
    for shared in (
        r.impulse,
        r.impact_point,
        r.vehicle1.velocity_before,
        r.vehicle2.yaw_rate_before,
    ):
        with pytest.raises(ValueError, match="read-only"):
            shared[...] = 0.0
    before = b1.velocity.copy()
    r.vehicle1.velocity_after[...] = 0.0  # computed outputs stay writable, as before
    np.testing.assert_array_equal(b1.velocity, before)


@pytest.mark.parametrize(
    "value",
    [np.array([1.0, np.nan]), np.array([np.inf, 1.0]), np.array([-1.0, 2.0]), np.array([0.0]),
     np.array([]), np.array(5.0), np.array([[1e308, 1e308]]), np.array([-np.inf]),
     np.array([1.0, 2.0, 3.0]), np.array([[np.inf, np.inf]])],
)  # fmt: skip
def test_input_checks_accept_exactly_the_valid_elements(value):
    """The checks' reduction shortcut (one min/max or sum) gives the same verdict and the
    same error mask as the element-wise definition, written here independently."""
    definitions = (
        (check_finite, np.isfinite),
        (check_positive, lambda a: np.isfinite(a) & (a > 0)),
        (check_positive_or_inf, lambda a: a > 0),
    )
    for check, valid in definitions:
        ok = valid(value)
        try:
            got = check(value, "x")
        except InputError as exc:
            assert not np.all(ok), (check.__name__, value)
            assert np.array_equal(exc.mask, ~ok), (check.__name__, value)
        else:
            assert np.all(ok), (check.__name__, value)
            assert np.array_equal(got, value)


def test_body_checks_and_is_fixed_unchanged():
    assert PlanarBody.obstacle().is_fixed
    assert not PlanarBody(np.array([1.0, 2.0]), 3.0, (0, 0), 0.0, (1, 0)).is_fixed
    with pytest.raises(InputError, match="one infinite"):
        PlanarBody(np.array([1.0, np.inf]), np.array([1.0, 2.0]), (0, 0), 0.0, (1, 0))
    with pytest.raises(InputError, match="inf in some samples"):
        PlanarBody(np.array([1.0, np.inf]), np.array([1.0, np.inf]), (0, 0), 0.0, (1, 0))
    with pytest.raises(InputError, match=r"mass nan \(and 1 more\) is outside \(0, inf\] kg"):
        PlanarBody(np.array([np.nan, 1.0, -1.0]), 1.0, (0, 0), 0.0, (1, 0))
    with pytest.raises(InputError, match="velocity inf is outside finite numbers"):
        PlanarBody(1.0, 1.0, (0, 0), 0.0, (np.inf, 0))
    with pytest.raises(ValueError, match="broadcast"):
        PlanarBody(np.ones(3), np.ones(4), (0, 0), 0.0, (1, 0))


# --------------------------------------------------------------------------- _threads


def test_thread_settings():
    old = _threads.get_threads()
    try:
        _threads.set_threads(3)
        assert _threads.get_threads() == 3
        with _threads.threads(1):
            assert _threads.get_threads() == 1
            with _threads.threads(None):
                assert _threads.get_threads() == 3
        assert _threads.get_threads() == 3
        seen = []
        t = threading.Thread(target=lambda: seen.append(_threads.get_threads()))
        with _threads.threads(1):
            t.start()  # another thread sees the process-wide setting
            t.join()
        assert seen == [3]
        for bad in (0, -1, True, 1.5, "2"):
            with pytest.raises(ValueError, match="threads"):
                _threads.set_threads(bad)
        _threads.set_threads(np.int64(2))
        assert _threads.get_threads() == 2
    finally:
        _threads.set_threads(None)
    assert 1 <= _threads.get_threads() <= _threads.MAX_DEFAULT_THREADS
    assert old == _threads.get_threads()


def test_threads_from_environment(monkeypatch):
    monkeypatch.setenv("CRASHRECON_THREADS", "1")
    assert _threads.get_threads() == 1
    monkeypatch.setenv("CRASHRECON_THREADS", "zero")
    with pytest.raises(ValueError, match="CRASHRECON_THREADS"):
        _threads.get_threads()


@pytest.mark.parametrize("n_threads", [1, 2, 4])
def test_block_map_runs_every_block_in_order_and_stops_after_a_fatal_error(n_threads):
    with _threads.threads(n_threads):
        assert _threads.block_map(lambda i: i * i, 7) == [(True, i * i) for i in range(7)]
        assert _threads.block_map(lambda i: i, 0) == []

        def fn(i):
            if i in (2, 5):
                raise KeyError(i)
            return i

        out = _threads.block_map(fn, 40, fatal=lambda exc: exc.args == (5,))
    assert out[:5] == [(True, 0), (True, 1), out[2], (True, 3), (True, 4)]
    assert out[2][0] is False and isinstance(out[2][1], KeyError)  # not fatal: went on
    assert out[5][0] is False and out[5][1].args == (5,)
    # Blocks after a fatal one are not started (a few may already be running).
    assert all(o is None or o[0] for o in out[6:])
    if n_threads == 1:
        assert out[6:] == [None] * 34


def test_block_map_runs_in_the_callers_context():
    with _threads.threads(2), np.errstate(divide="ignore"):
        out = _threads.block_map(lambda i: np.geterr()["divide"], 6)
    assert out == [(True, "ignore")] * 6


def test_block_map_nested_in_a_worker_does_not_deadlock():
    def inner(i):
        return sum(v for _, v in _threads.block_map(lambda j: j, 5))

    with _threads.threads(2):
        out = _threads.block_map(inner, 4)
    assert out == [(True, 10)] * 4
