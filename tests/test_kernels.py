"""The per-sample kernels (issue 15 items 2–3): one source, run as Python and compiled.

A single solve runs the kernel functions of ``core/_planar_kernels.py`` and
``core/_collinear_kernels.py`` in Python; arrays run the same functions
compiled by numba. Here: both ways agree (rtol 1e-12, the compiled ``math``
functions may round differently in the last bit), at the stretch and thread
boundaries of the loops; the planar kernel reduces to the collinear closed
form for a central impact (an independent formula); momentum and energy
balance; errors through the kernel path are those of the input checks; a
single solve imports no numba.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import crashrecon
from crashrecon.core import _planar_solve, _ranges, _threads, collinear, planar
from crashrecon.core._new import fast_new
from crashrecon.core.planar import PlanarBody
from crashrecon.core.planar_results import VehicleImpact
from crashrecon.errors import InputError, NoSolutionError

RTOL = 1e-12
SRC = str(Path(crashrecon.__file__).resolve().parents[1])


def leaves(obj, prefix=""):
    out = {}
    for name in obj.__dataclass_fields__:
        val = getattr(obj, name)
        if hasattr(val, "__dataclass_fields__"):
            out.update(leaves(val, f"{prefix}{name}."))
        elif val is not None:
            out[prefix + name] = np.asarray(val)
    return out


def case(n, seed=3, obstacle=False):
    rng = np.random.default_rng(seed)
    m1, m2 = rng.uniform(800, 2500, n), rng.uniform(800, 2500, n)
    j1, j2 = m1 * rng.uniform(1.0, 1.6, n) ** 2, m2 * rng.uniform(1.0, 1.6, n) ** 2
    c = np.stack([np.full(n, 2.0), rng.uniform(-0.4, 0.4, n)], -1)
    x2 = np.stack([np.full(n, 2.9), rng.uniform(-0.6, 0.6, n)], -1)
    v1 = np.stack([rng.uniform(8, 25, n), rng.uniform(-1, 1, n)], -1)
    v2 = np.stack([rng.uniform(-1, 1, n), -rng.uniform(5, 15, n)], -1)
    theta = np.pi / 2 + rng.uniform(-0.15, 0.15, n)
    k, mu = rng.uniform(0, 0.4, n), rng.uniform(0.05, 0.9, n)
    h1 = rng.uniform(-0.2, 0.2, n)
    b1 = PlanarBody(m1, j1, (0.0, 0.0), h1, v1, rng.uniform(-0.3, 0.3, n))
    b2 = PlanarBody.obstacle() if obstacle else PlanarBody(m2, j2, x2, -np.pi / 2, v2, 0.2)
    return b1, b2, c, theta, k, mu


def sample(b, i):
    if b.is_fixed:
        return b
    n = b.mass.shape

    def at(x, vector=False):
        return np.broadcast_to(x, (*n, 2) if vector else n)[i]

    return PlanarBody(
        b.mass[i], b.yaw_inertia[i], at(b.position, True), at(b.heading), at(b.velocity, True),
        at(b.yaw_rate),
    )  # fmt: skip


@pytest.mark.parametrize("solver", ["impact", "impact_velocities"])
@pytest.mark.parametrize(
    "options",
    [
        {},
        {"restitution_model": "brach", "tangential_restitution": 0.1},
        {"impulse_ratio_of_critical": 0.8},
    ],
)
@pytest.mark.parametrize("obstacle", [False, True])
def test_one_sample_in_python_equals_the_compiled_array_run(solver, options, obstacle):
    n = 40
    b1, b2, c, theta, k, mu = case(n, obstacle=obstacle)
    solve = getattr(planar, solver)
    if options.get("restitution_model") == "brach":
        k = k * 0.5  # Brach's arrest can create energy for large e: keep these solvable
    many = leaves(solve(b1, b2, c, theta, k, mu, **options))
    for i in range(0, n, 7):
        one = leaves(solve(sample(b1, i), sample(b2, i), c[i], theta[i], k[i], mu[i], **options))
        assert one.keys() == many.keys()
        for key, value in one.items():
            np.testing.assert_allclose(value, many[key][i], rtol=RTOL, atol=1e-9, err_msg=key)


@pytest.mark.parametrize(
    "n", [1, 255, 256, 257, 2 * _planar_solve.SCRATCH_WIDTH + 3, 2 * _ranges.TASK_SIZE + 5]
)
def test_results_do_not_depend_on_the_stretches_or_the_threads(n):
    b1, b2, c, theta, k, mu = case(n, seed=n)
    with _threads.threads(1):
        serial = leaves(planar.impact(b1, b2, c, theta, k, mu))
    with _threads.threads(2):
        threaded = leaves(planar.impact(b1, b2, c, theta, k, mu))
    for key, value in serial.items():
        assert value.tobytes() == threaded[key].tobytes(), key
    # the last sample of the array, alone, in Python
    last = leaves(
        planar.impact(sample(b1, n - 1), sample(b2, n - 1), c[-1], theta[-1], k[-1], mu[-1])
    )
    for key, value in last.items():
        np.testing.assert_allclose(value, serial[key][-1], rtol=RTOL, atol=1e-9, err_msg=key)


@pytest.mark.parametrize("solver", ["impact", "impact_velocities", "collinear"])
@pytest.mark.parametrize("obstacle", [False, True])
def test_outputs_in_one_block_are_the_separate_arrays_own_values(solver, obstacle, monkeypatch):
    # a large call's outputs are rows of one array (_ranges.output_arrays): the same
    # values, bit for bit, and no two outputs share memory
    n = 300
    if solver == "collinear":
        rng = np.random.default_rng(5)
        args = (rng.uniform(800, 2000, n), rng.uniform(10, 20, n), np.inf if obstacle else
                rng.uniform(800, 2000, n), rng.uniform(0, 5, n), rng.uniform(0, 1, n))  # fmt: skip

        def solve():
            r = collinear.impact(*args)
            return {f: getattr(r, f) for f in collinear._kernels.FIELDS}
    else:
        b1, b2, c, theta, k, mu = case(n, seed=9, obstacle=obstacle)

        def solve():
            return leaves(getattr(planar, solver)(b1, b2, c, theta, k, mu))

    separate = solve()
    monkeypatch.setattr(_ranges, "ONE_BLOCK_FROM", 64)
    blocked = solve()
    assert blocked.keys() == separate.keys()
    for key, value in separate.items():
        assert blocked[key].dtype == value.dtype and blocked[key].shape == value.shape, key
        assert blocked[key].tobytes() == value.tobytes(), key
    bases = [a.base for a in blocked.values() if a.dtype == np.float64 and a.base is not None]
    assert len({id(b) for b in bases}) < len(bases)  # the block path was taken
    # outputs share memory in one block exactly where they did as separate arrays
    # (an input restated, vehicle 2's impulse the system's): no new aliasing
    keys = list(separate)
    for i, key in enumerate(keys):
        for other in keys[i + 1 :]:
            assert np.shares_memory(blocked[key], blocked[other]) == np.shares_memory(
                separate[key], separate[other]
            ), (key, other)


@pytest.mark.parametrize("n", [None, 300])
def test_a_central_planar_impact_is_the_collinear_closed_form(n):
    """Both c.g.s on the x axis, no yaw, contact plane ⟂ x: no rotation, collinear ΔVs."""
    rng = np.random.default_rng(7)
    size = () if n is None else (n,)
    m1, m2 = rng.uniform(900, 2000, size), rng.uniform(900, 2000, size)
    v1, v2 = rng.uniform(10, 20, size), rng.uniform(-5, 5, size)
    k = rng.uniform(0, 1, size)
    zero = np.zeros(size)
    b1 = PlanarBody(m1, m1 * 1.7, (0.0, 0.0), 0.0, np.stack([v1, zero], -1))
    b2 = PlanarBody(m2, m2 * 1.9, (4.0, 0.0), np.pi, np.stack([v2, zero], -1))
    r = planar.impact(b1, b2, (2.0, 0.0), np.pi / 2, restitution=k, friction=0.3)
    c = collinear.impact(m1, v1, m2, v2, k)
    np.testing.assert_allclose(r.vehicle1.velocity_after[..., 0], c.v1_after, rtol=1e-12)
    np.testing.assert_allclose(r.vehicle2.velocity_after[..., 0], c.v2_after, rtol=1e-12)
    np.testing.assert_allclose(r.energy_loss, c.energy_loss, rtol=1e-10)
    np.testing.assert_allclose(r.vehicle1.yaw_rate_after, 0.0, atol=1e-12)
    np.testing.assert_allclose(r.vehicle1.velocity_after[..., 1], 0.0, atol=1e-12)


@pytest.mark.parametrize("n", [None, 1000])
def test_collinear_kernel_conserves_momentum_and_states_the_energy(n):
    rng = np.random.default_rng(11)
    size = None if n is None else n
    m1, m2 = rng.uniform(500, 3000, size), rng.uniform(500, 3000, size)
    v1, v2 = rng.uniform(10, 30, size), rng.uniform(-10, 10, size)
    k = rng.uniform(0, 1, size)
    r = collinear.impact(m1, v1, m2, v2, k)
    np.testing.assert_allclose(m1 * r.v1_after + m2 * r.v2_after, m1 * v1 + m2 * v2, rtol=1e-12)
    before = 0.5 * (m1 * v1**2 + m2 * v2**2)
    after = 0.5 * (m1 * r.v1_after**2 + m2 * r.v2_after**2)
    np.testing.assert_allclose(before - after, r.energy_loss, rtol=1e-9)
    # v2' − v1' cancels: rounding of the velocities (~1e-15 · 30 m/s), not of the model
    np.testing.assert_allclose(r.separation_speed, r.v2_after - r.v1_after, rtol=0, atol=1e-12)


def test_collinear_arrays_and_numbers_agree_and_a_wall_is_exact():
    m1 = np.array([1500.0, 1200.0, 900.0])
    m2 = np.array([1000.0, np.inf, 2.0e3])
    r = collinear.impact(m1, 20.0, m2, 0.0, 0.25)
    for i in range(3):
        one = collinear.impact(float(m1[i]), 20.0, float(m2[i]), 0.0, 0.25)
        for name in collinear.CollinearImpact.__dataclass_fields__:
            np.testing.assert_allclose(
                getattr(one, name), np.broadcast_to(getattr(r, name), (3,))[i], rtol=RTOL
            )
    assert r.v1_after[1] == -0.25 * 20.0  # the wall: v1' = −k v1 exactly
    assert r.v2_after[1] == 0.0


def test_collinear_errors_through_the_kernel_are_the_checks_errors():
    v1 = np.array([10.0, 5.0, 12.0, 3.0])
    with pytest.raises(InputError, match="closing_speed") as exc:
        collinear.impact(1000.0, v1, 1000.0, 6.0, 0.2)
    assert np.flatnonzero(exc.value.mask).tolist() == [1, 3]
    with pytest.raises(InputError, match="m2"):
        collinear.impact(1000.0, v1, np.array([1.0, np.nan, 1.0, 1.0]), 0.0, 0.2)
    with pytest.raises(InputError, match="restitution"):
        collinear.impact(1000.0, 10.0, 1000.0, 0.0, 1.5)
    with pytest.raises(InputError, match="m1, m2"):
        collinear.impact(np.inf, 10.0, np.inf, 0.0, 0.2)
    with pytest.raises(InputError, match="v1"):
        collinear.impact(1000.0, np.array([np.inf, 1.0]), 1000.0, 0.0, 0.2)


def test_planar_errors_name_the_first_failing_sample_of_the_first_block():
    n = 50
    b1, b2, c, theta, k, mu = case(n)
    v = b1.velocity.copy()
    v[[7, 20]] *= -1.0  # they move apart
    bad = PlanarBody(b1.mass, b1.yaw_inertia, (0.0, 0.0), b1.heading, v, b1.yaw_rate)
    with pytest.raises(NoSolutionError, match=r"sample 7, and 1 more") as exc:
        planar.impact_velocities(bad, b2, c, theta, k, mu)
    assert exc.value.check == "approach"
    assert np.flatnonzero(exc.value.mask).tolist() == [7, 20]


def test_fast_new_is_the_dataclass_and_refuses_missing_fields():
    b1, b2, c, theta, k, mu = case(1)
    r = planar.impact(sample(b1, 0), sample(b2, 0), c[0], theta[0], k[0], mu[0])
    fields = {f: getattr(r.vehicle1, f) for f in VehicleImpact.__dataclass_fields__}
    assert VehicleImpact(**fields) == fast_new(VehicleImpact, fields)
    del fields["pdof"]
    with pytest.raises(TypeError, match="pdof"):
        fast_new(VehicleImpact, fields)


_PROBE = """
import json, sys
import numpy as np
from crashrecon.core import collinear, planar
car1 = planar.PlanarBody.from_radius_of_gyration(1000.0, 1.3, (0.0, 0.0), 0.0, (12.0, 0.0))
car2 = planar.PlanarBody.from_radius_of_gyration(1000.0, 1.3, (2.9, 0.4), -1.5, (0.0, -8.0))
planar.impact(car1, car2, (2.0, 0.0), 1.6, 0.1, 0.5)
planar.impact_velocities(car1, car2, (2.0, 0.0), 1.6, 0.1, 0.5)
collinear.impact(1500.0, 20.0, 1200.0, 5.0, 0.2)
one = "numba" in sys.modules
collinear.impact(1500.0, np.array([20.0, 25.0]), 1200.0, 5.0, 0.2)
print(json.dumps({"single": one, "arrays": "numba" in sys.modules}))
"""


def test_a_single_solve_starts_no_compiler_and_arrays_do():
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": SRC, "PATH": "/usr/bin:/bin"},
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == {"single": False, "arrays": True}


@pytest.mark.parametrize("fixed2", [False, True])
def test_contact_functions_run_on_arrays_as_on_numbers_and_match_the_impulse_response(fixed2):
    # contact_velocity, contact_normal and inverse_mass are shared by the compiled
    # kernel (numbers) and the paper's procedure (numpy arrays): the same function.
    from crashrecon.core import _planar_kernels as k

    rng = np.random.default_rng(11)
    n = 200
    m1, m2 = rng.uniform(800, 2500, n), rng.uniform(800, 2500, n)
    j1, j2 = rng.uniform(1000, 4000, n), rng.uniform(1000, 4000, n)
    x1, y1, x2, y2 = (rng.uniform(-3, 3, n) for _ in range(4))
    vx1, vy1, vx2, vy2 = (rng.uniform(-20, 20, n) for _ in range(4))
    w1, w2 = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    cx, cy, theta = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)
    if fixed2:
        m2, j2 = np.full(n, np.inf), np.full(n, np.inf)
    kin = k.contact_velocity(x1, y1, vx1, vy1, w1, x2, y2, vx2, vy2, w2, cx, cy, fixed2)
    normal = k.contact_normal(x1, y1, x2, y2, kin[0], kin[1], np.sin(theta), np.cos(theta), fixed2)
    kmat = k.inverse_mass(m1, j1, kin[0], kin[1], m2, j2, kin[2], kin[3], fixed2)
    for i in range(0, n, 37):
        one = k.contact_velocity(
            x1[i], y1[i], vx1[i], vy1[i], w1[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], fixed2,
        )  # fmt: skip
        np.testing.assert_allclose(one, [np.broadcast_to(a, (n,))[i] for a in kin], rtol=1e-15)
        nrm = k.contact_normal(
            x1[i], y1[i], x2[i], y2[i], one[0], one[1], np.sin(theta[i]), np.cos(theta[i]), fixed2
        )
        assert nrm[:2] == pytest.approx((normal[0][i], normal[1][i]), rel=1e-15)

    # w is the rate of change of the two material points at C: x_i + v_i t + R(ω_i t) r_i
    # differentiated numerically at t = 0 (central difference, exact for the rotation to h²)
    def point(t, x, y, vx, vy, w, rx, ry):
        c, s_ = np.cos(w * t), np.sin(w * t)
        return x + vx * t + c * rx - s_ * ry, y + vy * t + s_ * rx + c * ry

    h = 1e-6
    r1x, r1y, r2x, r2y = kin[:4]
    p1 = [point(t, x1, y1, vx1, vy1, w1, r1x, r1y) for t in (h, -h)]
    p2 = [point(t, x2, y2, vx2, vy2, w2, r2x, r2y) for t in (h, -h)]
    if fixed2:  # an obstacle moves with its velocity and does not turn
        p2 = [(cx + vx2 * t, cy + vy2 * t) for t in (h, -h)]
    for axis, w_axis in ((0, kin[4]), (1, kin[5])):
        rate = (p1[0][axis] - p1[1][axis] - (p2[0][axis] - p2[1][axis])) / (2 * h)
        np.testing.assert_allclose(w_axis, rate, rtol=1e-6, atol=1e-6)
    # the normal: unit, perpendicular to the tangent (cos θ, sin θ), pointing to body 2
    nx, ny, degenerate = normal
    assert not np.any(degenerate)
    np.testing.assert_allclose(nx * nx + ny * ny, 1.0, rtol=1e-14)
    np.testing.assert_allclose(nx * np.cos(theta) + ny * np.sin(theta), 0.0, atol=1e-14)
    towards = (cx - x1, cy - y1) if fixed2 else (x2 - x1, y2 - y1)
    assert np.all(nx * towards[0] + ny * towards[1] > 0)
    # a plane through both reference points does not separate the bodies: flagged per sample
    ref = (cx, cy) if fixed2 else (x2, y2)
    along = np.arctan2(ref[1] - y1, ref[0] - x1)
    along = np.where(np.arange(n) % 2 == 0, along, theta)  # every other sample
    flagged = k.contact_normal(
        x1, y1, x2, y2, kin[0], kin[1], np.sin(along), np.cos(along), fixed2
    )
    np.testing.assert_array_equal(flagged[2], np.arange(n) % 2 == 0)
    # K P = −Δw: a unit impulse P on body 2 (−P on body 1) changes the relative velocity
    # of the contact points by −K P (rigid bodies: Δv = ±P/m, Δω = ±(r × P)/J)
    for px, py in ((1.0, 0.0), (0.0, 1.0), (0.6, -0.8)):
        dvx1, dvy1, dw1 = -px / m1, -py / m1, -(r1x * py - r1y * px) / j1
        dvx2, dvy2, dw2 = px / m2, py / m2, (r2x * py - r2y * px) / j2
        dwx = (dvx1 - dw1 * r1y) - (dvx2 - dw2 * r2y)
        dwy = (dvy1 + dw1 * r1x) - (dvy2 + dw2 * r2x)
        kxx, kxy, kyy = kmat
        np.testing.assert_allclose(kxx * px + kxy * py, -dwx, rtol=1e-12)
        np.testing.assert_allclose(kxy * px + kyy * py, -dwy, rtol=1e-12)
