"""core/_ode.py: DOP853 with dense output and terminal events, and Brent's root.

Checked against closed-form solutions (harmonic oscillator, exponential decay,
their event times) and against ``scipy.integrate.solve_ivp`` (method DOP853,
dense output, terminal events), which it replaces on the spring model's path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq as scipy_brentq

from crashrecon.core._ode import brentq, dop853
from crashrecon.errors import ConvergenceError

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
