"""The compiled run-out kernels against the physics they implement.

The run-out (``core/deceleration.py``, ``core/runout_path.py``) is one set of
scalar formulas compiled by numba and run per sample, for a single number and
for Monte-Carlo arrays alike. These properties pin it:

- a plain per-sample loop of the closed form, written here from the model of
  the module docstrings (not from the kernels), gives the same speeds, times
  and itemised work;
- the work of the resistances uses up exactly the kinetic energy;
- the forward run-out from the backward speed ends where the path ends
  (inverse ∘ forward = identity), and the two closed forms of one stretch
  invert each other;
- a call on arrays gives, sample by sample, what a call on each sample's
  numbers gives; an offending sample raises what it raises alone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from crashrecon.core import _runout_kernels, deceleration, runout
from crashrecon.core.constants import STANDARD_GRAVITY as G
from crashrecon.errors import CrashReconError, NoSolutionError

#: (low, high) of each PathSegment number drawn here (physical ranges; λ in [0, 1]).
RANGES = {
    "length": (0.0, 15.0),
    "friction": (0.0, 1.0),
    "rolling_resistance": (0.0, 0.05),
    "slip_angle": (-math.pi, math.pi),
    "locked_fraction": (0.0, 1.0),
    "grade": (-0.08, 0.1),
    "rotation_arc": (0.0, 4.0),
    "drag_force": (0.0, 500.0),
    "kerb_height": (0.0, 0.2),
    "kerb_loss": (0.0, 1000.0),
}
KINDS = ("zero", "number", "array", "array_with_zeros")
ITEMS = ("sideslip", "rolling", "rotation", "braking", "grade", "kerb", "drag")
#: Every comparison of two computations of one number (round-off of a few operations).
RTOL = 1e-12


def _number(draw, rng, name, n):
    low, high = RANGES[name]
    kind = draw(st.sampled_from(KINDS))
    if kind == "zero":
        return 0.0
    if kind == "number":
        return float(rng.uniform(low, high))
    arr = rng.uniform(low, high, n)
    if kind == "array_with_zeros" and low <= 0:
        arr[rng.random(n) < 0.3] = 0.0
    return arr


@st.composite
def cases(draw):
    """(segment field dicts, mass, end speed, n): constant-friction run-outs of n samples."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.sampled_from([1, 2, 7, 33]))
    fields = [
        {name: _number(draw, rng, name, n) for name in RANGES}
        for _ in range(draw(st.integers(1, 3)))
    ]
    mass = float(rng.uniform(500, 3000)) if draw(st.booleans()) else rng.uniform(500, 3000, n)
    end_speed = draw(st.sampled_from([0.0, "number", "array"]))
    if end_speed == "number":
        end_speed = float(rng.uniform(0, 5))
    elif end_speed == "array":
        end_speed = rng.uniform(0, 5, n)
    return fields, mass, end_speed, n


def _at(x, j):
    return float(np.broadcast_to(x, np.shape(x) or (1,))[j if np.ndim(x) else 0])


def _reference_backward(fields, m, v_end):
    """The model by hand, one sample: (speed at the start, time, work items) or None.

    Segment by segment from the end: ``v_in² = v_out² + 2 a L`` with
    ``a = g cos θ (μ (λ + (1−λ)|sin β| + arc/L) + μ_r (1−λ)|cos β|) + g sin θ + F/m``,
    time ``(v_in − v_out)/a``, then the entry loss ``g h + E/m`` (plus the spin on the
    spot ``μ g cos θ arc`` where ``L = 0``) adds ``2·loss`` to ``v²``. None where a
    body could not have come to rest or reached the end speed.
    """
    v = v_end
    time = 0.0
    work = dict.fromkeys(ITEMS, 0.0)
    for f in reversed(fields):
        L, mu, rr = f["length"], f["friction"], f["rolling_resistance"]
        beta, lam, grade, arc = (
            f["slip_angle"],
            f["locked_fraction"],
            f["grade"],
            f["rotation_arc"],
        )
        drag, height, loss = f["drag_force"], f["kerb_height"], f["kerb_loss"]
        cos_t = 1.0 / math.sqrt(1.0 + grade * grade)
        sin_t = grade * cos_t
        n_force = m * G * cos_t  # normal force, N
        side, roll = (1 - lam) * abs(math.sin(beta)), (1 - lam) * abs(math.cos(beta))
        force = (
            n_force * mu * (lam + side)
            + n_force * rr * roll
            + m * G * sin_t
            + drag
            + (n_force * mu * arc / L if L > 0 else 0.0)
        )
        a = force / m
        if L > 0 and v == 0 and a <= 0:
            return None
        v2 = v * v + 2 * a * L
        if v2 < 0:
            return None
        v_in = math.sqrt(v2)
        if L > 0:
            time += (v_in - v) / a if a != 0 else L / v_in
        work["sideslip"] += n_force * mu * side * L
        work["braking"] += n_force * mu * lam * L
        work["rolling"] += n_force * rr * roll * L
        work["grade"] += m * G * sin_t * L
        work["drag"] += drag * L
        work["rotation"] += n_force * mu * arc  # over L, or on the spot where L = 0
        work["kerb"] += m * G * height + loss
        v = math.sqrt(v2 + 2 * (G * height + loss / m + (G * cos_t * mu * arc if L == 0 else 0)))
    return v, time, work


def _segments(fields):
    return tuple(runout.PathSegment(**f) for f in fields)


@settings(max_examples=200, deadline=None)
@given(cases())
def test_backward_kernel_equals_a_loop_of_the_closed_form(case):
    fields, m, end_speed, n = case
    refs = [
        _reference_backward(
            [{k: _at(v, j) for k, v in f.items()} for f in fields], _at(m, j), _at(end_speed, j)
        )
        for j in range(n)
    ]
    segs = _segments(fields)
    if any(r is None for r in refs):
        with pytest.raises(NoSolutionError):
            runout.speed_from_runout(m, segs, end_speed=end_speed)
        return
    got = runout.speed_from_runout(m, segs, end_speed=end_speed)
    scale = max(1.0, max(0.5 * _at(m, j) * refs[j][0] ** 2 for j in range(n)))  # J
    for j, (v0, time, work) in enumerate(refs):
        assert _at(got.initial_speed, j) == pytest.approx(v0, rel=RTOL, abs=1e-12)
        assert _at(got.time, j) == pytest.approx(time, rel=1e-10, abs=1e-12)
        for key in ITEMS:
            # items that cancel (a downhill grade) leave round-off of the energy scale
            assert _at(got.work.items[key], j) == pytest.approx(
                work[key], rel=RTOL, abs=RTOL * scale
            ), key


@settings(max_examples=200, deadline=None)
@given(cases(), st.floats(0.0, 3.0), st.floats(0.0, 1.5))
def test_work_uses_up_the_kinetic_energy(case, yaw, gyration):
    fields, m, end_speed, _ = case
    segs = _segments(fields)
    try:
        back = runout.speed_from_runout(m, segs, end_speed=end_speed)
    except NoSolutionError:
        return
    m_ = np.asarray(m)
    e0 = 0.5 * m_ * back.initial_speed**2
    left = 0.5 * m_ * np.asarray(end_speed) ** 2
    np.testing.assert_allclose(back.work.total + left, e0, rtol=1e-10, atol=1e-10 * e0.max())
    np.testing.assert_allclose(back.energy, e0, rtol=RTOL)
    # forward, with the yaw energy: the items use up M/2 (v² + i² ω²) where the body stops
    try:
        fwd = runout.runout_distance(
            back.initial_speed, m, segs, yaw_rate=yaw, radius_of_gyration=gyration
        )
    except NoSolutionError:
        return  # the last surface continued would never stop the body
    e_total = 0.5 * m_ * (back.initial_speed**2 + gyration**2 * yaw**2)
    np.testing.assert_allclose(
        fwd.work.total, e_total, rtol=1e-10, atol=1e-10 * max(1.0, e_total.max())
    )
    assert np.all(fwd.distance >= back.work.distance * (1 - 1e-10))


@settings(max_examples=200, deadline=None)
@given(cases())
def test_forward_from_the_backward_speed_ends_where_the_path_ends(case):
    fields, m, _, _ = case
    segs = _segments(fields)
    try:
        back = runout.speed_from_runout(m, segs)
        fwd = runout.runout_distance(back.initial_speed, m, segs)
    except NoSolutionError:
        return
    # the distance to rest is a sum of v²/(2a) and of lengths: round-off of its terms
    total = np.asarray(back.work.distance)
    np.testing.assert_allclose(fwd.distance, total, rtol=1e-9, atol=1e-9)
    # the body comes to rest exactly where the path ends, and may nearly stop at a
    # boundary between segments: round-off of v² there (relative 1e-14 of v₀² at most)
    # is a speed of sqrt(1e-14)·v₀, which the segment after takes sqrt(·)/a to lose — a
    # time term that no relative tolerance of the whole bounds (hypothesis found
    # 9.4e-8 s on 9.3 s, then 3.8e-6 s on 35.4 s); fwd.time is otherwise back.time
    laws = [seg.law(m) for seg in segs] + [segs[-1].law(m, extension=True)]
    decel = [
        np.abs(np.asarray(law.constant_deceleration + law.friction_gain * seg.friction))
        for law, seg in zip(laws, [*segs, segs[-1]], strict=True)
    ]
    with np.errstate(divide="ignore", invalid="ignore"):
        slack = sum(
            np.nan_to_num(np.sqrt(1e-14 * back.initial_speed**2) / a, posinf=np.inf) for a in decel
        )
    assert np.all(np.abs(fwd.time - back.time) <= 1e-9 * back.time + slack + 1e-12)
    # speed_from_runout's own round trip is that forward run-out, from the same start:
    # the same numbers (once its start was sqrt(2E/M), an ulp above, which hypothesis
    # found running on where a downgrade continued the path and the forward run stopped)
    trip = runout.speed_from_runout(m, segs, round_trip=True)
    np.testing.assert_array_equal(trip.round_trip_distance, fwd.distance)


@settings(max_examples=500, deadline=None)
@given(st.floats(1e-3, 60.0), st.floats(-3.0, 12.0), st.floats(0.0, 100.0))
def test_the_two_closed_forms_of_a_stretch_invert_each_other(v_out, a, length):
    v_in, t_back = _runout_kernels.stretch_backward(v_out, a, length)
    if not v_in > 0:
        return  # a downgrade that no entry speed climbs to that exit speed
    dist, t_fwd, v_exit = _runout_kernels.stretch_forward(v_in, a, length)
    assert dist == pytest.approx(length, rel=1e-9, abs=1e-9)
    assert v_exit == pytest.approx(v_out, rel=1e-6, abs=1e-6)
    assert t_fwd == pytest.approx(t_back, rel=1e-6, abs=1e-9)
    # the kinematics: v_in² − v_out² = 2 a L and L = (v_in + v_out)/2 · t
    assert v_in**2 - v_out**2 == pytest.approx(2 * a * length, rel=1e-9, abs=1e-9)
    assert length == pytest.approx(0.5 * (v_in + v_out) * t_back, rel=1e-9, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(cases())
def test_arrays_give_what_each_sample_gives_alone(case):
    fields, m, end_speed, n = case

    def one(j):
        sample = [{k: _at(v, j) for k, v in f.items()} for f in fields]
        return _segments(sample), _at(m, j), _at(end_speed, j)

    segs = _segments(fields)
    try:
        back = runout.speed_from_runout(m, segs, end_speed=end_speed)
    except CrashReconError as exc:
        alone = []
        for j in range(n):
            try:
                s, mj, ej = one(j)
                runout.speed_from_runout(mj, s, end_speed=ej)
            except CrashReconError as e:
                alone.append(e)
        assert alone and type(alone[0]) is type(exc)
        return
    speed = np.linspace(0.0, 30.0, n)
    try:
        fwd = runout.runout_distance(speed, m, segs)
    except CrashReconError:
        fwd = None
    for j in range(n):
        s, mj, ej = one(j)
        b = runout.speed_from_runout(mj, s, end_speed=ej)
        for name in ("initial_speed", "time", "energy"):
            assert _at(getattr(back, name), j) == pytest.approx(
                float(getattr(b, name)), rel=RTOL, abs=1e-300
            )
        for key in (*ITEMS, "total", "distance"):
            assert _at(getattr(back.work, key), j) == pytest.approx(
                float(getattr(b.work, key)), rel=RTOL, abs=1e-9
            )
        if fwd is not None:
            f = runout.runout_distance(speed[j], mj, s)
            assert _at(fwd.distance, j) == pytest.approx(float(f.distance), rel=RTOL)
            assert int(np.ravel(fwd.stop_segment)[j]) == int(f.stop_segment)


def test_a_deterministic_solve_and_a_monte_carlo_array_share_the_kernel():
    # the §12 car 1 with uncertain sideslip, μ and μ_r, as the Monte-Carlo benchmark draws it
    rng = np.random.default_rng(3)
    n = 1000
    side = rng.uniform(2.6, 3.2, n)
    mu = rng.uniform(0.3, 0.4, n)
    rr = rng.uniform(0.01, 0.02, n)
    seg = runout.PathSegment.from_components(
        8.8, side, mu, rolling_resistance=rr, rotation_arc=3.5
    )
    back = runout.speed_from_runout(1000.0, seg)
    for j in (0, 17, 999):
        one = runout.PathSegment.from_components(
            8.8, side[j], mu[j], rolling_resistance=rr[j], rotation_arc=3.5
        )
        assert back.initial_speed[j] == pytest.approx(
            float(runout.speed_from_runout(1000.0, one).initial_speed), rel=RTOL
        )
    # work = μ W (sideslip + arc) + μ_r W rolling (§12 on the level)
    w = 1000.0 * G
    np.testing.assert_allclose(back.work.total, mu * w * (side + 3.5) + rr * w * 8.8, rtol=RTOL)
    # the forward run-out from the backward result covers the path again (Σ L, one segment)
    trip = runout.speed_from_runout(1000.0, (seg,), round_trip=True)
    assert back.round_trip_distance is None
    np.testing.assert_allclose(trip.initial_speed, back.initial_speed, rtol=RTOL)
    np.testing.assert_allclose(trip.round_trip_distance, np.hypot(8.8, side), rtol=1e-9)


def test_effective_drag_factor_is_the_level_deceleration_of_a_segment():
    rng = np.random.default_rng(5)
    mu, rr = rng.uniform(0, 1, 50), rng.uniform(0, 0.05, 50)
    beta, lam = rng.uniform(-3, 3, 50), rng.uniform(0, 1, 50)
    f = runout.effective_drag_factor(mu, rr, beta, lam)
    seg = runout.PathSegment(10.0, mu, rolling_resistance=rr, slip_angle=beta, locked_fraction=lam)
    law = seg.law(1000.0)
    a = law.constant_deceleration + law.friction_gain * mu
    np.testing.assert_allclose(f * G, a, rtol=RTOL)
    np.testing.assert_allclose(
        f,
        lam * mu + (1 - lam) * (mu * np.abs(np.sin(beta)) + rr * np.abs(np.cos(beta))),
        rtol=RTOL,
    )


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_energy_functions_equal_their_formulas(data):
    n = data.draw(st.sampled_from([1, 5, 300]))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))

    def pick(low, high):
        kind = data.draw(st.sampled_from(("zero", "number", "array")))
        if kind == "zero":
            return 0.0
        return float(rng.uniform(low, high)) if kind == "number" else rng.uniform(low, high, n)

    m = rng.uniform(500, 3000, n) if data.draw(st.booleans()) else float(rng.uniform(500, 3000))
    v, w, i = pick(0, 30), pick(-3, 3), pick(0, 1.5)
    m_, v_, w_, i_ = (np.asarray(x, dtype=float) for x in (m, v, w, i))
    trans, rot = 0.5 * m_ * v_**2, 0.5 * m_ * i_**2 * w_**2
    ke = runout.kinetic_energy(m, v, w, i)
    np.testing.assert_allclose(ke.translational, trans, rtol=RTOL)
    np.testing.assert_allclose(ke.rotational, rot, rtol=RTOL)
    np.testing.assert_allclose(ke.total, trans + rot, rtol=RTOL)
    work = np.abs(np.asarray(pick(0, 5e5)))
    v2 = 2.0 * work / m_ - i_**2 * w_**2
    if np.any(v2 < 0):
        with pytest.raises(CrashReconError, match="rotational energy"):
            runout.post_impact_speed(work, m, w, i)
    else:
        np.testing.assert_allclose(runout.post_impact_speed(work, m, w, i), np.sqrt(v2), rtol=RTOL)
    e = rng.uniform(1e3, 1e5, n)
    r = runout.reconcile(e, work)
    np.testing.assert_allclose(r.difference, work - e, rtol=RTOL)
    np.testing.assert_allclose(r.relative_difference, (work - e) / e, rtol=RTOL)
    e0 = np.asarray(4e5 + rng.uniform(0, 1e5, n))
    c = runout.collision_energy_balance(e0, [e, e * 0.5], [work, work * 2.0])
    np.testing.assert_allclose(c.post_impact_energy, 1.5 * e, rtol=RTOL)
    np.testing.assert_allclose(c.runout_energy, 3.0 * work, rtol=RTOL)
    np.testing.assert_allclose(c.deformation_energy, e0 - 1.5 * e, rtol=RTOL)


@pytest.mark.parametrize("friction", [runout.wet_asphalt(), runout.lubricated()])
def test_speed_dependent_quadrature_does_not_depend_on_its_chunks(monkeypatch, friction):
    # per-sample grids: rows are independent, so chunks of 2 rows give the numbers of the
    # reference chunks; where a chunk raises, the error is that of the reference chunks
    rng = np.random.default_rng(11)
    n = 40
    seg = runout.PathSegment(
        rng.uniform(2, 12, n),
        friction,
        slip_angle=rng.uniform(0.2, 1.4, n),
        rolling_resistance=rng.uniform(0.0, 0.02, n),
        grade=rng.uniform(-0.03, 0.05, n),
    )
    m = rng.uniform(900, 1500, n)
    speed = rng.uniform(0, 25, n)
    results = []
    for cells in (deceleration._ERROR_CHUNK_CELLS, 2 * deceleration.ROW_NODES):
        monkeypatch.setattr(deceleration, "_CHUNK_CELLS", cells)
        out = []
        for call in (
            lambda: runout.speed_from_runout(m, seg),
            lambda: runout.runout_distance(speed, m, seg),
        ):
            try:
                out.append(call())
            except CrashReconError as exc:
                out.append(exc)
        results.append(out)
    for ref, small in zip(results[0], results[1], strict=True):
        if isinstance(ref, CrashReconError):
            assert type(small) is type(ref) and str(small) == str(ref)
        else:
            np.testing.assert_allclose(small.work.total, ref.work.total, rtol=RTOL)
            np.testing.assert_allclose(small.time, ref.time, rtol=RTOL)


def test_the_kernels_are_cached_on_disk():
    # cache=True: a second interpreter loads them instead of compiling again
    for kernel in (_runout_kernels._advance_kernel, _runout_kernels._law_work_kernel):
        assert kernel.stats.cache_path, kernel


def test_the_round_trip_runs_the_rotational_share_out_too_and_past_a_moving_end():
    # one level locked-wheel slide: deceleration μ g, so from rest at the end the path
    # is L, and from an end speed v_e the forward run-out goes L + v_e²/(2 μ g) to rest
    mu, length, m = 0.7, 12.0, 1200.0
    seg = runout.PathSegment(length, mu, locked_fraction=1.0)
    # yawing: the energy M/2 (v² + i² ω²) runs out over the same path
    spun = runout.speed_from_runout(m, seg, yaw_rate=1.5, radius_of_gyration=1.2, round_trip=True)
    np.testing.assert_allclose(spun.round_trip_distance, length, rtol=1e-12)
    np.testing.assert_allclose(
        spun.initial_speed**2 + (1.2 * 1.5) ** 2, 2 * mu * G * length, rtol=1e-12
    )
    moving = runout.speed_from_runout(m, seg, end_speed=5.0, round_trip=True)
    np.testing.assert_allclose(
        moving.round_trip_distance, length + 5.0**2 / (2 * mu * G), rtol=1e-12
    )
    assert runout.speed_from_runout(m, seg).round_trip_distance is None
