"""The input distributions' CDF, survival function, quantiles and support.

Checked against scipy.stats (a second implementation): the case file's checks
and the one-at-a-time sensitivity study use closed forms, so that neither
imports scipy.stats (about a second); the truncated normal stays with scipy.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from crashrecon.distributions import Distribution


def _draw(family: str, rng: np.random.Generator) -> Distribution:
    if family == "normal":
        params = (("mean", rng.normal(0, 100)), ("sd", rng.uniform(0.01, 50)))
    elif family == "lognormal":
        params = (("median", rng.uniform(0.1, 1e6)), ("sd_log", rng.uniform(0.01, 2)))
    elif family == "uniform":
        a = rng.normal(0, 100)
        params = (("low", a), ("high", a + rng.uniform(0.01, 100)))
    elif family == "triangular":
        a = rng.normal(0, 100)
        b = a + rng.uniform(0.01, 100)
        params = (("low", a), ("mode", rng.uniform(a, b)), ("high", b))
    else:
        mean, sd = rng.normal(0, 10), rng.uniform(0.5, 5)
        params = (("mean", mean), ("sd", sd), ("low", mean - 2 * sd), ("high", mean + sd))
    return Distribution(family, params, "length")


FAMILIES = ["normal", "lognormal", "uniform", "triangular", "truncated_normal"]


@pytest.mark.parametrize("family", FAMILIES)
def test_quantiles_are_scipys_to_the_last_bit(family):
    # the same formulas scipy.stats evaluates, with its values at 0, 1 and outside
    rng = np.random.default_rng(FAMILIES.index(family))
    q = np.concatenate([rng.random(40), [0.0, 1.0, 0.05, 0.95, 1e-12, 1 - 1e-12, -0.1, 1.1]])
    for _ in range(60):
        d = _draw(family, rng)
        np.testing.assert_array_equal(d.ppf(q), d.frozen().ppf(q))
        assert d.support() == tuple(float(x) for x in d.frozen().support())


@pytest.mark.parametrize("family", FAMILIES)
def test_cdf_and_survival_agree_with_scipy(family):
    # each tail computed directly (scipy takes the triangular's upper one as 1 - cdf:
    # the two differ by its round-off, ~1e-12 of a tail of 1e-5)
    rng = np.random.default_rng(10 + FAMILIES.index(family))
    for _ in range(60):
        d = _draw(family, rng)
        f = d.frozen()
        lo, hi = d.support()
        centre = d.nominal
        for x in [*rng.normal(centre, 50, 12), lo, hi, centre]:
            if not math.isfinite(x):
                continue
            assert d.cdf(x) == pytest.approx(float(f.cdf(x)), rel=1e-9, abs=1e-300)
            assert d.sf(x) == pytest.approx(float(f.sf(x)), rel=1e-9, abs=1e-300)


def test_far_tails_keep_their_precision():
    # P(X < 0) for a mass of 1500 ± 50 kg is ~1e-198, not 0 from 1 - (1 - p)
    d = Distribution("normal", (("mean", 1500.0), ("sd", 50.0)), "mass")
    assert 0.0 < d.cdf(0.0) < 1e-190
    assert d.cdf(0.0) == pytest.approx(float(d.frozen().cdf(0.0)), rel=1e-12)
    assert d.sf(3000.0) == pytest.approx(float(d.frozen().sf(3000.0)), rel=1e-12)


def test_checking_and_sampling_a_case_does_not_import_scipy_stats():
    code = """
import sys
from crashrecon.case import load_case_text
from crashrecon.uncertainty import run_monte_carlo
case = load_case_text('''
title: t
vehicles:
  a: {mass: {normal: {mean: 1000 kg, sd: 50 kg}}}
  b: {mass: {lognormal: {median: 1200 kg, sd_log: 0.05}}}
analyses:
  - type: collinear_impact
    name: rear
    vehicle_1: a
    vehicle_2: b
    v1: {triangular: {low: 25 m/s, mode: 30 m/s, high: 32 m/s}}
    v2: {uniform: {low: 5 m/s, high: 10 m/s}}
    restitution: 0.2
''')
run_monte_carlo(case, 2000, seed=1)
print("scipy.stats" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
