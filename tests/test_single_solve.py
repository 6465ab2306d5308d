"""One solve (issue 15 item 2): numbers take a lean path; its results and errors are the array path's.

A planar or collinear impact whose every input is one number is checked with
float comparisons and run by the kernel's Python functions; any other input
type, and every refused value, goes through the numpy checks. Here, sample
by sample over a few hundred random impacts (sticking and sliding, every
restitution model, an obstacle): the lean path, the numpy-checked path of
one sample (the same numbers as a float subclass, which the lean path does
not take) and the compiled array run agree (rtol 1e-12), with the same
result types; and the errors of bad single inputs are those of the checked
path, field, value, range, check and mask.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from crashrecon.core import collinear, planar, springs
from crashrecon.core.planar import PlanarBody
from crashrecon.errors import CrashReconError

RTOL = 1e-12
N = 300


class Num(float):
    """A float the lean path does not recognise: the inputs go through the numpy checks."""


def leaves(obj, prefix=""):
    out = {}
    for name in obj.__dataclass_fields__:
        val = getattr(obj, name)
        if hasattr(val, "__dataclass_fields__"):
            out.update(leaves(val, f"{prefix}{name}."))
        else:
            out[prefix + name] = val
    return out


def draw(n, seed, obstacle):
    rng = np.random.default_rng(seed)
    m1, m2 = rng.uniform(800, 2500, n), rng.uniform(800, 2500, n)
    i1, i2 = rng.uniform(1.0, 1.6, n), rng.uniform(1.0, 1.6, n)
    return {
        "m1": m1, "j1": m1 * i1**2, "m2": m2, "j2": m2 * i2**2,
        "x2": np.stack([np.full(n, 2.9), rng.uniform(-0.6, 0.6, n)], -1),
        "h1": rng.uniform(-0.2, 0.2, n), "h2": -np.pi / 2 + rng.uniform(-0.2, 0.2, n),
        "v1": np.stack([rng.uniform(8, 25, n), rng.uniform(-1, 1, n)], -1),
        "v2": np.stack([rng.uniform(-1, 1, n), -rng.uniform(5, 15, n)], -1),
        "w1": rng.uniform(-0.3, 0.3, n), "w2": rng.uniform(-0.3, 0.3, n),
        "c": np.stack([np.full(n, 2.0), rng.uniform(-0.4, 0.4, n)], -1),
        "theta": np.pi / 2 + rng.uniform(-0.15, 0.15, n),
        "k": rng.uniform(0, 0.3, n),
        # friction from nearly frictionless to sticking everywhere
        "mu": np.where(rng.uniform(size=n) < 0.15, np.inf, rng.uniform(0.05, 0.9, n)),
        "obstacle": obstacle,
    }  # fmt: skip


def bodies(d, i=None, num=float):
    """The bodies of all samples (``i`` None) or of sample ``i`` as numbers of type ``num``."""

    def at(key):
        x = d[key] if i is None else d[key][i]
        return x if i is None else (num(x) if np.ndim(x) == 0 else tuple(map(num, x)))

    b1 = PlanarBody(at("m1"), at("j1"), (0.0, 0.0), at("h1"), at("v1"), at("w1"))
    if d["obstacle"]:
        return b1, PlanarBody.obstacle(velocity=(0.0, 0.5))
    return b1, PlanarBody(at("m2"), at("j2"), at("x2"), at("h2"), at("v2"), at("w2"))


def inputs(d, i=None, num=float):
    if i is None:
        return d["c"], d["theta"], d["k"], d["mu"]
    return tuple(map(num, d["c"][i])), num(d["theta"][i]), num(d["k"][i]), num(d["mu"][i])


OPTIONS = [
    {},
    {"restitution_model": "brach"},
    {"restitution_model": "brach", "tangential_restitution": 0.2},
    {"impulse_ratio_of_critical": 0.8},
    {"impulse_ratio": 0.15},
]


def assert_same_kind(one, many_value, key):
    """One sample's field has the type a single solve has always returned."""
    if isinstance(many_value, np.ndarray) and many_value.ndim == 2:  # (N, 2) vectors
        assert type(one) is np.ndarray and one.shape == (2,) and one.dtype == np.float64, key
    elif many_value.dtype == np.bool_:
        assert type(one) is np.bool_, key
    elif many_value.dtype == np.int64:
        assert type(one) is np.int64, key
    else:
        assert type(one) is np.float64, key


def subset(d, idx):
    return {key: (value if key == "obstacle" else value[idx]) for key, value in d.items()}


@pytest.mark.parametrize("solver", ["impact", "impact_velocities"])
@pytest.mark.parametrize("options", OPTIONS, ids=lambda o: ",".join(o) or "default")
@pytest.mark.parametrize("obstacle", [False, True])
def test_one_impact_of_numbers_is_the_array_runs_sample(solver, options, obstacle):
    d = draw(N, seed=len(options) + 10 * obstacle, obstacle=obstacle)
    solve = getattr(planar, solver)
    lean, slow, solved = [], [], []
    for i in range(N):
        try:
            one = solve(*bodies(d, i), *inputs(d, i), **options)
        except CrashReconError as exc:  # the checked path refuses it the same way
            assert _error(lambda i=i: solve(*bodies(d, i, Num), *inputs(d, i, Num), **options))[
                :3
            ] == (type(exc), str(exc), exc.field)
            continue
        lean.append(leaves(one))
        slow.append(leaves(solve(*bodies(d, i, Num), *inputs(d, i, Num), **options)))
        solved.append(i)
    assert len(solved) > N // 2  # most solve (the rest: Brach's energy check, tension)
    d = subset(d, np.array(solved))
    many = leaves(solve(*bodies(d), *inputs(d), **options))
    for j, (one, checked) in enumerate(zip(lean, slow, strict=True)):
        assert one.keys() == many.keys() == checked.keys()
        for key, value in one.items():
            if value is None:
                assert many[key] is None and checked[key] is None, key
                continue
            assert_same_kind(value, many[key], key)
            assert type(checked[key]) is type(value), key
            np.testing.assert_allclose(value, many[key][j], rtol=RTOL, atol=1e-9, err_msg=key)
            np.testing.assert_allclose(value, checked[key], rtol=RTOL, atol=0, err_msg=key)


def test_restated_inputs_stay_read_only_views_of_the_inputs():
    d = draw(1, seed=5, obstacle=False)
    b1, b2 = bodies(d, 0)
    point = np.array(d["c"][0])
    r = planar.impact(b1, b2, point, float(d["theta"][0]), 0.1, 0.5)
    assert np.shares_memory(r.impact_point, point) and not r.impact_point.flags.writeable
    v = r.vehicle1.velocity_before
    assert np.shares_memory(v, b1.velocity) and not v.flags.writeable
    assert r.vehicle2.impulse is r.impulse
    assert type(r.restitution) is np.float64 and type(r.friction) is np.float64


def _error(call):
    with pytest.raises(CrashReconError) as exc:
        call()
    e = exc.value
    mask = None if e.mask is None else np.asarray(e.mask).tolist()
    return type(e), str(e), e.field, e.check, mask


_CAR1 = ((1000.0, 1690.0, (0.0, 0.0), 0.0, (12.0, 0.0)),)
_CAR2 = ((1000.0, 1690.0, (2.9, 0.3), -math.pi / 2),)


def _bad_cases():
    base = {
        "c": (2.0, 0.1),
        "theta": math.pi / 2,
        "k": 0.1,
        "mu": 0.5,
        "opts": {},
        "v2": (0.0, -8.0),
    }
    cases = [
        {"k": -0.1}, {"k": 1.5}, {"k": math.nan}, {"mu": -1.0}, {"mu": math.nan},
        {"theta": math.inf}, {"theta": math.nan}, {"c": (math.nan, 0.0)}, {"c": (0.0, math.inf)},
        {"opts": {"restitution_model": "newton"}},
        {"opts": {"tangential_restitution": 0.2}},
        {"opts": {"restitution_model": "brach", "tangential_restitution": 1.5}},
        {"opts": {"impulse_ratio": 0.1, "impulse_ratio_of_critical": 0.5}},
        {"opts": {"impulse_ratio": math.nan}},
        {"opts": {"impulse_ratio_of_critical": -0.5}},
        # the kernel's checks: the contact plane through both c.g.s, no approach, energy
        {"theta": math.atan2(0.3, 2.9)},
        {"v2": (30.0, 8.0)},
        {"k": 0.9, "mu": 2.0, "opts": {"impulse_ratio": -0.9}},
    ]  # fmt: skip
    return [{**base, **case} for case in cases]


@pytest.mark.parametrize("solver", ["impact", "impact_velocities"])
@pytest.mark.parametrize("case", _bad_cases())
def test_errors_of_one_impact_are_the_checked_paths(solver, case):
    solve = getattr(planar, solver)

    def run(num, array=False):
        b1 = PlanarBody(*(num(x) if np.ndim(x) == 0 else x for x in _CAR1[0]))
        b2 = PlanarBody(*(num(x) if np.ndim(x) == 0 else x for x in _CAR2[0][:4]), case["v2"])
        c = np.array([case["c"]]) if array else tuple(map(num, case["c"]))
        return solve(
            b1, b2, c, num(case["theta"]), num(case["k"]), num(case["mu"]), **case["opts"]
        )

    lean, checked = _error(lambda: run(float)), _error(lambda: run(Num))
    assert lean == checked
    # the array path of one sample names the same field and check
    one = _error(lambda: run(lambda x: np.array([x]), array=True))
    assert lean[2:4] == one[2:4]


def test_one_collinear_impact_of_numbers_is_the_array_runs_sample():
    rng = np.random.default_rng(11)
    m1, m2 = rng.uniform(800, 2500, N), rng.uniform(800, 2500, N)
    m2[::10] = np.inf  # a wall
    v1, v2 = rng.uniform(10, 25, N), rng.uniform(-5, 9, N)
    v2[::10] = 0.0
    k = rng.uniform(0, 1, N)
    many = collinear.impact(m1, v1, m2, v2, k)
    for i in range(N):
        args = (m1[i], v1[i], m2[i], v2[i], k[i])
        lean = collinear.impact(*map(float, args))
        slow = collinear.impact(*map(Num, args))
        for name in collinear.CollinearImpact.__dataclass_fields__:
            value = getattr(lean, name)
            assert type(value) is type(getattr(slow, name)), name
            if name == "restitution":  # a 0-d array, as as_float_array gives it
                assert type(value) is np.ndarray and value.shape == ()
            else:
                assert type(value) is np.float64, name
            np.testing.assert_allclose(value, getattr(many, name)[i], rtol=RTOL, err_msg=name)
            np.testing.assert_allclose(value, getattr(slow, name), rtol=RTOL, err_msg=name)


@pytest.mark.parametrize(
    "args",
    [
        (-1.0, 10.0, 1000.0, 2.0, 0.2),
        (1000.0, math.nan, 1000.0, 2.0, 0.2),
        (1000.0, 10.0, 1000.0, 2.0, 1.5),
        (math.inf, 10.0, math.inf, 2.0, 0.2),
        (1000.0, 10.0, 1000.0, 12.0, 0.2),
    ],
)
def test_errors_of_one_collinear_impact_are_the_checked_paths(args):
    lean = _error(lambda: collinear.impact(*args))
    assert lean == _error(lambda: collinear.impact(*map(Num, args)))


def test_one_linear_law_of_numbers_checks_as_the_numpy_checks():
    law = springs.LinearLaw(np.float64(1.2e6), 0.2)
    assert type(law.loading_stiffness) is float and law.restitution == 0.2
    for c, k in [(0.0, 0.2), (-1.0, 0.2), (math.inf, 0.2), (math.nan, 0.2), (1e6, 1.5),
                 (1e6, -0.1), (1e6, math.nan)]:  # fmt: skip
        assert _error(lambda c=c, k=k: springs.LinearLaw(c, k)) == _error(
            lambda c=c, k=k: springs.LinearLaw(Num(c), Num(k))
        )
    rng = np.random.default_rng(2)
    for _ in range(50):
        m1, m2, v1, v2 = rng.uniform(800, 2000), rng.uniform(800, 2000), 20.0, rng.uniform(0, 9)
        c1, c2, k1, k2 = rng.uniform(0.8e6, 1.5e6, 2).tolist() + rng.uniform(0, 0.4, 2).tolist()
        lean = springs.two_vehicles(
            m1, v1, m2, v2, springs.LinearLaw(c1, k1), springs.LinearLaw(c2, k2)
        )
        slow = springs.two_vehicles(
            m1,
            v1,
            m2,
            v2,
            springs.LinearLaw(Num(c1), Num(k1)),
            springs.LinearLaw(Num(c2), Num(k2)),
        )
        for name in springs.SpringImpact.__dataclass_fields__:
            np.testing.assert_allclose(
                getattr(lean, name), getattr(slow, name), rtol=RTOL, err_msg=name
            )
