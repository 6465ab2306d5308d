"""core/_ode.py: DOP853 with dense output and terminal events, and Brent's root.

Checked against closed-form solutions (harmonic oscillator, exponential decay,
their event times) and against ``scipy.integrate.solve_ivp`` (method DOP853,
dense output, terminal events), which it replaces on the spring model's path.
"""

from __future__ import annotations

import math
import re
import signal
import warnings
from contextlib import contextmanager
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq as scipy_brentq

from crashrecon.core import spring_line
from crashrecon.core._ode import MIN_RTOL, brentq, dop853
from crashrecon.core.spring_laws import LinearLaw
from crashrecon.errors import ConvergenceError, InputError

OMEGA = 26.457513110645905  # 1/s, the §7 example's compression ω


def _oscillator(t, y):
    return np.array([y[1], -(OMEGA**2) * y[0]])


def _event(fun, direction):
    fun.terminal = True  # for solve_ivp; dop853 ends at every event
    fun.direction = direction
    return fun


def test_harmonic_oscillator_matches_the_closed_form_at_steps_and_between():
    v0 = 20 / 3.6
    run = dop853(_oscillator, (0.0, 0.3), [0.0, v0], rtol=1e-10, atol=1e-12)
    assert run.status == 0 and run.t[-1] == 0.3
    exact = np.stack([v0 / OMEGA * np.sin(OMEGA * run.t), v0 * np.cos(OMEGA * run.t)])
    np.testing.assert_allclose(run.y, exact, rtol=0, atol=1e-9)
    tt = np.linspace(0.0, 0.3, 97)
    dense = run.sol(tt)
    np.testing.assert_allclose(dense[0], v0 / OMEGA * np.sin(OMEGA * tt), rtol=0, atol=1e-9)
    exact_at = [v0 / OMEGA * math.sin(OMEGA * 0.1234), v0 * math.cos(OMEGA * 0.1234)]
    np.testing.assert_allclose(run.sol(0.1234), exact_at, rtol=0, atol=1e-9)


def test_terminal_events_stop_at_the_closed_form_times():
    # maximum compression: velocity falls through zero at t = π/(2ω)
    peak = _event(lambda t, y: y[1], -1)
    run = dop853(_oscillator, (0.0, 10.0), [0.0, 5.0], events=[peak], rtol=1e-10, atol=1e-12)
    assert run.status == 1
    assert run.t_events[0].size == 1
    assert run.t[-1] == run.t_events[0][0]
    assert run.t_events[0][0] == pytest.approx(math.pi / (2 * OMEGA), rel=1e-10)
    # the rising crossing is not taken for a falling event: the next falling one is
    rise = _event(lambda t, y: y[0] - 0.1, 1)
    decay = dop853(lambda t, y: -y, (0.0, 5.0), [1.0], events=[rise], rtol=1e-10, atol=1e-12)
    assert decay.status == 0 and decay.t_events[0].size == 0
    fall = _event(lambda t, y: y[0] - 0.1, -1)
    decay = dop853(lambda t, y: -y, (0.0, 5.0), [1.0], events=[fall], rtol=1e-10, atol=1e-12)
    assert decay.t_events[0][0] == pytest.approx(math.log(10.0), rel=1e-10)


def _van_der_pol(t, y):
    return np.array([y[1], 3.0 * (1 - y[0] ** 2) * y[1] - y[0]])


@pytest.mark.parametrize("max_step", [math.inf, 0.05])
def test_same_steps_events_and_dense_output_as_solve_ivp(max_step):
    cross = _event(lambda t, y: y[0] + 1.5, -1)
    atol = np.array([1e-12, 1e-11])
    mine = dop853(
        _van_der_pol,
        (0.0, 20.0),
        [2.0, 0.0],
        events=[cross],
        rtol=1e-10,
        atol=atol,
        max_step=max_step,
    )
    ref = solve_ivp(
        _van_der_pol,
        (0.0, 20.0),
        [2.0, 0.0],
        method="DOP853",
        events=[cross],
        rtol=1e-10,
        atol=atol,
        max_step=max_step,
        dense_output=True,
    )
    assert mine.status == ref.status == 1
    assert mine.t.shape == ref.t.shape  # the same accepted steps
    np.testing.assert_allclose(mine.t, ref.t, rtol=1e-12, atol=0)
    np.testing.assert_allclose(mine.y, ref.y, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(mine.t_events[0], ref.t_events[0], rtol=1e-12)
    tt = np.linspace(0.0, float(ref.t[-1]), 301)
    np.testing.assert_allclose(mine.sol(tt), ref.sol(tt), rtol=1e-12, atol=1e-14)


def test_brentq_finds_roots_as_scipy_does():
    cases = [
        (lambda x: x**3 - 2.0, 0.0, 2.0, 2.0 ** (1 / 3)),
        (lambda x: math.cos(x) - x, 0.0, 1.0, None),
        (lambda x: math.exp(x) - 10.0, -3.0, 5.0, math.log(10.0)),
        (lambda x: (x - 0.3) * (1.0 + x * x), 0.0, 1.0, 0.3),
    ]
    for f, a, b, exact in cases:
        root = brentq(f, a, b, xtol=1e-15)
        assert root == pytest.approx(scipy_brentq(f, a, b, xtol=1e-15), rel=1e-14, abs=1e-14)
        if exact is not None:
            assert root == pytest.approx(exact, rel=1e-12)
    assert brentq(lambda x: x - 1.0, 1.0, 2.0) == 1.0


def test_brentq_refuses_a_bracket_without_a_sign_change():
    with pytest.raises(ConvergenceError, match="same sign"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)


# --- edge cases: each was a hang, a wrong answer or a raw exception before --------------------


@contextmanager
def _no_hang(seconds=120):
    """Turn a hang (these inputs used to loop for ever) into a failure; a watchdog, not a timing."""

    def stop(signum, frame):
        raise AssertionError(f"still running after {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, stop)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_brentq_refuses_a_same_sign_bracket_whose_product_underflows():
    # 1e-170·1e-170 underflows to 0: a product test let this through and returned 0.0
    f = lambda x: 1e-170 * (x + 1.0)  # noqa: E731
    with pytest.raises(ValueError, match="different signs"):
        scipy_brentq(f, 1.0, 2.0)
    with pytest.raises(ConvergenceError, match="same sign"):
        brentq(f, 1.0, 2.0)
    # opposite signs as tiny: the root is found, as SciPy finds it
    g = lambda x: 1e-170 * (x - 1.3)  # noqa: E731
    assert brentq(g, 1.0, 2.0) == pytest.approx(scipy_brentq(g, 1.0, 2.0), abs=4e-12)
    assert brentq(g, 1.0, 2.0) == pytest.approx(1.3, abs=4e-12)


def test_brentq_names_the_bracket_ends_in_full():
    a = 4.90208e-149
    b = math.nextafter(a, 1.0)
    with pytest.raises(ConvergenceError) as err:
        brentq(lambda x: 1.0, a, b)
    assert repr(a) in str(err.value) and repr(b) in str(err.value)
    assert repr(a) != repr(b)


@pytest.mark.parametrize(
    ("f", "where"),
    [
        (lambda x: math.nan, "f(1.0) = nan"),  # NaN everywhere: returned 1.8e-12
        (lambda x: math.nan if x == 1.0 else x - 1.5, "f(1.0) = nan"),  # at a: returned 0.0
        (lambda x: x - 1.5 if x == 2.0 else math.inf, "f(1.0) = inf"),
        (lambda x: math.nan if 1.2 < x < 1.8 else x - 1.5, "= nan is not finite"),  # inside
    ],
)
def test_brentq_refuses_values_that_are_not_finite(f, where):
    with pytest.raises(ConvergenceError, match=re.escape(where)):
        brentq(f, 1.0, 2.0)


def test_spring_line_finds_a_turning_point_between_tiny_speeds(monkeypatch):
    # the relative speed of pair 0 changes sign between the first two steps with values
    # whose product underflows: the turning point must still be bracketed and located
    brackets = []

    def record(f, a, b, **kw):
        brackets.append((a, b))
        return brentq(f, a, b, **kw)

    monkeypatch.setattr(spring_line, "brentq", record)
    ts = np.array([0.0, 1.0, 2.0])
    ys = np.zeros((5, 3))
    ys[2] = [1e-170, -1e-170, -2e-170]  # vehicle 0's speed; vehicle 1 at rest

    def dense(t):
        return np.array([np.interp(t, ts, row) for row in ys])

    sol = SimpleNamespace(t=ts, y=ys, sol=dense, t_events=[])
    assert spring_line._Line._missed(SimpleNamespace(n=2), sol, []) is None
    assert brackets == [(0.0, 1.0)]


def _decay(t, y):
    return -y


@pytest.mark.parametrize(
    ("y0", "field"),
    [([1.0, math.nan], "y0"), ([math.inf], "y0"), ([], "y0"), ([[1.0]], "y0")],
)
def test_dop853_refuses_a_bad_initial_state(y0, field):
    with _no_hang(), pytest.raises(InputError, match=rf"^{field} "):
        dop853(_decay, (0.0, 1.0), y0)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_dop853_refuses_a_right_hand_side_not_finite_at_the_start(value):
    # inf gave a ZeroDivisionError in the initial step, NaN an endless loop
    with _no_hang(), pytest.raises(InputError, match=r"^fun\(t0, y0\) \[.*\]"):
        dop853(lambda t, y: np.array([value]), (0.0, 1.0), [1.0])


def test_dop853_refuses_backward_time():
    with _no_hang(), pytest.raises(InputError, match=r"^t_span \(1\.0, 0\.0\).*forward"):
        dop853(_decay, (1.0, 0.0), [1.0])


def test_dop853_reports_an_initial_step_that_underflows():
    # finite f0 whose scaled norm overflows: h0 = 0 (a ZeroDivisionError before); solve_ivp
    # gives up too, with status -1
    def fun(t, y):
        return np.array([0.0, 1e300])

    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ref = solve_ivp(fun, (0.0, 1.0), [1.0, 0.0], method="DOP853", atol=1e-12)
    assert ref.status == -1
    with _no_hang(), pytest.raises(ConvergenceError, match="no initial step"):
        dop853(fun, (0.0, 1.0), [1.0, 0.0], atol=1e-12)


def test_dop853_refuses_an_atol_of_zero_on_a_zero_component():
    # no error scale: the initial step was NaN and the loop endless (solve_ivp's too)
    with _no_hang(), pytest.raises(InputError, match=r"^atol 0\.0"):
        dop853(_decay, (0.0, 1.0), [1.0, 0.0], atol=0.0)


def test_dop853_refuses_rtol_below_its_floor_and_spring_line_states_it():
    with pytest.raises(InputError, match=r"^rtol 1e-14 .*2\.220446049250313e-14"):
        dop853(_decay, (0.0, 1.0), [1.0], rtol=1e-14)
    with pytest.raises(InputError, match=r"^rtol .*scalar"):
        dop853(_decay, (0.0, 1.0), [1.0, 2.0], rtol=[1e-6, 1e-8])
    run = dop853(_decay, (0.0, 1.0), [1.0], rtol=MIN_RTOL, atol=1e-300)
    assert run.y[0, -1] == pytest.approx(math.exp(-1.0), rel=1e-12)
    with pytest.raises(InputError, match=r"^rtol 1e-14 is outside \[2\.22045e-14, 0\.001\]"):
        spring_line.simulate_line([1000.0, 1500.0], [15.0, 0.0], LinearLaw(1.4e6, 0.3), rtol=1e-14)


def test_dop853_stops_at_max_steps_with_an_error():
    with _no_hang(), pytest.raises(ConvergenceError, match=r"100 steps reached .*max_steps"):
        dop853(_decay, (0.0, 1.0), [1.0], max_step=1e-9, max_steps=100)
    # the steps a run needs are allowed
    run = dop853(_decay, (0.0, 1.0), [1.0], max_step=0.125, max_steps=8)
    assert run.status == 0 and run.t.size == 9
    for bad in (0, 1.5, True):
        with pytest.raises(InputError, match=r"^max_steps"):
            dop853(_decay, (0.0, 1.0), [1.0], max_steps=bad)
    with pytest.raises(InputError, match=r"^max_step nan"):
        dop853(_decay, (0.0, 1.0), [1.0], max_step=math.nan)


def test_dop853_ends_a_run_whose_right_hand_side_turns_nan():
    # NaN error estimates reject every step until it is too small: status -1 as solve_ivp's
    def fun(t, y):
        return -y if t < 0.5 else np.full_like(y, math.nan)

    with np.errstate(all="ignore"):
        ref = solve_ivp(fun, (0.0, 1.0), [1.0], method="DOP853")
        with _no_hang():
            run = dop853(fun, (0.0, 1.0), [1.0])
    assert run.status == ref.status == -1
    assert run.message == ref.message


def test_zero_length_span_gives_the_constant_initial_state_as_solve_ivp():
    y0 = [2.0, 3.0]
    ref = solve_ivp(_decay, (1.0, 1.0), y0, method="DOP853", dense_output=True)
    with _no_hang():
        run = dop853(_decay, (1.0, 1.0), y0)
    assert run.status == ref.status == 0
    np.testing.assert_array_equal(run.t, ref.t)
    np.testing.assert_array_equal(run.y, ref.y)
    np.testing.assert_array_equal(run.sol(1.0), y0)
    tt = np.array([0.5, 1.0, 2.0])
    np.testing.assert_array_equal(run.sol(tt), ref.sol(tt))
    np.testing.assert_array_equal(run.sol(tt), np.array([y0] * 3).T)


def test_an_event_at_t0_fires_there_as_in_solve_ivp():
    # g(t0) = 0: the sign test g_old <= 0 <= g_new takes it, in a span and in a zero span
    at_start = _event(lambda t, y: y[0] - 1.0, 0)
    for span in ((0.0, 2.0), (0.0, 0.0)):
        ref = solve_ivp(_decay, span, [1.0], method="DOP853", events=[at_start])
        run = dop853(_decay, span, [1.0], events=[at_start])
        assert run.status == ref.status == 1
        np.testing.assert_array_equal(run.t, ref.t)
        np.testing.assert_array_equal(run.t_events[0], ref.t_events[0])
        assert run.t_events[0].tolist() == [0.0]


def test_a_direction_zero_event_takes_either_crossing():
    # g = x - 0.1 on x = ±0.2 cos(ωt): the same event function falls in one run, rises in the other
    either = _event(lambda t, y: y[0] - 0.1, 0)
    start = [0.2, 0.0]  # x = 0.2 cos(ωt): falls through 0.1 at acos(0.5)/ω
    run = dop853(_oscillator, (0.0, 1.0), start, events=[either], rtol=1e-10, atol=1e-12)
    ref = solve_ivp(
        _oscillator, (0.0, 1.0), start, method="DOP853", events=[either], rtol=1e-10, atol=1e-12
    )
    assert run.status == ref.status == 1
    assert run.t_events[0][0] == pytest.approx(math.acos(0.5) / OMEGA, rel=1e-10)
    np.testing.assert_allclose(run.t_events[0], ref.t_events[0], rtol=1e-12)
    rising = [-0.2, 0.0]  # x = -0.2 cos(ωt): rises through 0.1 at acos(-0.5)/ω
    run = dop853(_oscillator, (0.0, 1.0), rising, events=[either], rtol=1e-10, atol=1e-12)
    assert run.t_events[0][0] == pytest.approx(math.acos(-0.5) / OMEGA, rel=1e-10)


def test_two_events_in_one_step_the_earliest_ends_the_run():
    # loose tolerances: one step from 0.237 to past ln 2 crosses 0.52 (at ln(1/0.52)) and 0.5
    late = _event(lambda t, y: y[0] - 0.5, 0)
    early = _event(lambda t, y: y[0] - 0.52, 0)
    ref = solve_ivp(_decay, (0.0, 5.0), [1.0], method="DOP853", events=[late, early])
    run = dop853(_decay, (0.0, 5.0), [1.0], events=[late, early])
    assert run.status == ref.status == 1
    assert run.t.size == ref.t.size == 3  # both crossings are in the last step
    steps = dop853(_decay, (0.0, 5.0), [1.0]).t  # the same steps without the events
    assert steps[1] == run.t[1] and steps[1] < math.log(1 / 0.52) < math.log(2.0) < steps[2]
    assert run.t_events[0].size == ref.t_events[0].size == 0
    np.testing.assert_allclose(run.t_events[1], ref.t_events[1], rtol=1e-12)
    assert run.t[-1] == run.t_events[1][0]
    assert run.t_events[1][0] == pytest.approx(math.log(1 / 0.52), rel=1e-3)  # rtol 1e-3 run
