"""Tests of crashrecon.core.planar: the paper's §9 example, the laws, a compliant-contact check."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from crashrecon.core import collinear, planar, planar_paper
from crashrecon.core.constants import TECHNICAL_MASS_UNIT
from crashrecon.core.planar import PlanarBody
from crashrecon.errors import InputError, NoSolutionError

MKP = TECHNICAL_MASS_UNIT  # 1 m·kp in J has the same number as 1 kp·s²/m in kg (= g)
PROPERTY = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def point_velocity(v, w, r):
    """v + ω ẑ×r, written out independently of the module."""
    return np.stack([v[..., 0] - w * r[..., 1], v[..., 1] + w * r[..., 0]], axis=-1)


def kinetic(body, v, w):
    return 0.5 * body.mass * np.sum(np.asarray(v) ** 2, axis=-1) + 0.5 * body.yaw_inertia * w**2


# --------------------------------------------------------------------------- §9, Fig. 10b

M9 = 100.0 * TECHNICAL_MASS_UNIT  # 100 kp·s²/m
I9, P9, V1, V2 = 1.3, 2.0, 12.0, 8.0


def seed_s9_closed_form():
    """The paper's own formulas (§9, equal masses), independent of planar.py."""
    omega1 = V2 / (P9 + 2 * I9**2 / P9)
    v12 = I9**2 / P9 * omega1
    return {"v11": V1 / 2, "v21": V1 / 2, "omega1": omega1, "v12": v12, "v22": V2 - v12}


def seed_s9_bodies(car2_cg=None):
    """Car 1 along +x; car 2 crosses to car 1's right (−y), so car 1 turns clockwise.

    The impact point is on car 1's axis at the lever arm p ahead of its c.g.;
    car 2's side is the contact plane (tangent along y). By default car 2's
    c.g. lies on the line of action of the impulse (§9: 'the force, as a
    vector, was in the direction of the c.g. of vehicle 2'), 0.9 m from C.
    """
    ref = seed_s9_closed_form()
    car1 = PlanarBody.from_radius_of_gyration(M9, I9, (0.0, 0.0), 0.0, (V1, 0.0))
    impulse_dir = np.array([ref["v21"], ref["v12"]])  # impulse on car 2 ∝ its Δv
    impulse_dir /= np.linalg.norm(impulse_dir)
    cg2 = np.array([P9, 0.0]) + 0.9 * impulse_dir if car2_cg is None else np.asarray(car2_cg)
    car2 = PlanarBody.from_radius_of_gyration(M9, I9, cg2, -np.pi / 2, (0.0, -V2))
    return car1, car2


def test_seed_s9_fig10b_velocities():  # paper prints 6.0, 2.17, 1.83, 6.17: 2–3 digits
    car1, car2 = seed_s9_bodies()
    r = planar.impact(car1, car2, (P9, 0.0), np.pi / 2, restitution=0.0, friction=0.5)
    ref = seed_s9_closed_form()
    # Physics against the paper's closed form (to rounding)...
    np.testing.assert_allclose(r.vehicle1.velocity_after, [ref["v11"], -ref["v12"]], atol=1e-12)
    np.testing.assert_allclose(r.vehicle2.velocity_after, [ref["v21"], -ref["v22"]], atol=1e-12)
    assert r.vehicle1.yaw_rate_after == pytest.approx(-ref["omega1"], abs=1e-12)  # clockwise
    assert r.vehicle2.yaw_rate_after == pytest.approx(0.0, abs=1e-12)  # central on car 2
    # ...and against the printed numbers (rounded to the printed digits).
    assert r.vehicle1.velocity_after[0] == pytest.approx(6.0, abs=0.005)
    assert -r.vehicle1.velocity_after[1] == pytest.approx(1.83, abs=0.005)
    assert -r.vehicle1.yaw_rate_after == pytest.approx(2.17, abs=0.005)
    assert -r.vehicle2.velocity_after[1] == pytest.approx(6.17, abs=0.005)
    # 'Complete impact': the impact points share one velocity (k = 0), no sliding.
    np.testing.assert_allclose(r.relative_velocity_after, 0.0, atol=1e-12)
    assert not r.sliding


def test_seed_s9_s12_energies():  # paper: 10 400 → 2365 + 3704 m·kp; 3704 is a slip for 3702
    car1, car2 = seed_s9_bodies()
    r = planar.impact(car1, car2, (P9, 0.0), np.pi / 2, restitution=0.0, friction=0.5)
    assert r.energy_before / MKP == pytest.approx(10400.0, abs=1e-9)
    assert r.vehicle1.kinetic_energy_after / MKP == pytest.approx(2365.0, abs=0.5)  # rounding
    # Printed 3704 = 50(6.17² + 6.0²) needs 6.17 → 50·(6.17² + 36) = 3703.4; the exact
    # velocities give 3702.2 (seed-methods.md restores 3702). Test the physics.
    assert r.vehicle2.kinetic_energy_after / MKP == pytest.approx(3702.2, abs=0.1)
    # "≈4330 m·kp went into deformation"
    assert r.energy_loss / MKP == pytest.approx(4332.8, abs=0.1)
    assert r.energy_loss == pytest.approx(r.energy_before - r.energy_after, rel=1e-12)


def test_seed_s9_paper_first_step_reproduces_fig10b():  # exact: same equations as §9
    # Car 2's c.g. straight across from the impact point; the paper assumes the
    # impulse through it, so car 2 gets no yaw whatever the impulse's direction.
    car1, car2 = seed_s9_bodies(car2_cg=(P9 + 0.9, 0.0))
    res = planar_paper.impact_paper(car1, car2, (P9, 0.0), "through_cg2", iterate=False)
    ref = seed_s9_closed_form()
    r = res.impact
    np.testing.assert_allclose(r.vehicle1.velocity_after, [ref["v11"], -ref["v12"]], atol=1e-12)
    np.testing.assert_allclose(r.vehicle2.velocity_after, [ref["v21"], -ref["v22"]], atol=1e-12)
    assert r.vehicle1.yaw_rate_after == pytest.approx(-ref["omega1"], abs=1e-12)
    assert r.vehicle2.yaw_rate_after == 0.0
    assert res.lever_arm1 == pytest.approx(P9) and res.lever_arm2 == pytest.approx(0.0)
    # The assumed direction (along x) differs from the result (atan(1.83/6) ≈ 17°):
    assert np.degrees(res.direction_error) == pytest.approx(np.degrees(np.arctan2(ref["v12"], 6)))
    # ... which shows as car 2's unbalanced angular impulse about its c.g.
    assert abs(r.vehicle2.angular_momentum_residual) > 100.0
    assert r.vehicle1.kinetic_energy_after / MKP == pytest.approx(2365.0, abs=0.5)


def test_seed_s9_iteration_converges_to_full_impact():
    car1, car2 = seed_s9_bodies(car2_cg=(P9 + 0.9, 0.0))
    res = planar_paper.impact_paper(car1, car2, (P9, 0.0), "through_cg2")
    full = planar.impact(car1, car2, (P9, 0.0), np.pi / 2)
    assert res.converged and res.iterations > 0
    np.testing.assert_allclose(res.impact.vehicle1.velocity_after, full.vehicle1.velocity_after)
    np.testing.assert_allclose(res.impact.vehicle2.velocity_after, full.vehicle2.velocity_after)
    assert res.impact.vehicle2.yaw_rate_after == pytest.approx(full.vehicle2.yaw_rate_after)
    assert res.impact.vehicle2.angular_momentum_residual == pytest.approx(0.0, abs=1e-6)
    assert res.impact.energy_loss == pytest.approx(full.energy_loss, rel=1e-9)


def test_seed_s9_general_geometry_consistent_line_needs_no_iteration():
    # With car 2's c.g. on the impulse line, the first assumption is already right.
    car1, car2 = seed_s9_bodies()
    res = planar_paper.impact_paper(car1, car2, (P9, 0.0), "through_cg2")
    assert res.iterations <= 1
    assert abs(res.direction_error) < 1e-9


def test_seed_s10_oblique_paper_method_converges():
    # §10 prints no numbers: an oblique crossing (paths at 60°), both impulses
    # eccentric; start along v1 as the paper suggests (Fig. 11).
    car1 = PlanarBody.from_radius_of_gyration(1200.0, 1.25, (0.0, 0.0), 0.0, (15.0, 0.0), 0.0)
    a2 = np.radians(120.0)
    car2 = PlanarBody.from_radius_of_gyration(
        1500.0, 1.35, (2.9, -1.6), a2, 10.0 * np.array([np.cos(a2), np.sin(a2)]), 0.0
    )
    c = (2.2, -0.5)
    res = planar_paper.impact_paper(car1, car2, c, 0.0)
    full = planar.impact(car1, car2, c, a2)
    assert res.converged
    np.testing.assert_allclose(res.impact.vehicle1.velocity_after, full.vehicle1.velocity_after)
    np.testing.assert_allclose(res.impact.vehicle2.yaw_rate_after, full.vehicle2.yaw_rate_after)
    # Along v1 = car 1's axis with C off it, the lever arm p is infinite: the paper's
    # first guess is the worst one here; the iteration still finds the fixed point.
    assert res.lever_arm1 != pytest.approx(0.0)
    short = planar_paper.impact_paper(car1, car2, c, 0.0, max_iterations=1)
    assert short.fallback and short.converged
    np.testing.assert_allclose(short.impact.vehicle1.velocity_after, full.vehicle1.velocity_after)
    with pytest.raises(InputError, match="max_iterations"):
        planar_paper.impact_paper(car1, car2, c, 0.0, max_iterations=0)
    # a reporting plane through both c.g.s does not separate the bodies: the same error
    # as planar.impact's, with its check and the mask of the samples
    through = float(np.arctan2(-1.6, 2.9))
    with pytest.raises(InputError, match="contact plane runs through both") as paper_err:
        planar_paper.impact_paper(car1, car2, c, 0.0, contact_plane_angle=[a2, through])
    with pytest.raises(InputError, match="contact plane runs through both") as impact_err:
        planar.impact(car1, car2, c, [a2, through])
    assert paper_err.value.check == impact_err.value.check == "contact_plane"
    np.testing.assert_array_equal(paper_err.value.mask, [False, True])


# --------------------------------------------------------------------------- random impacts

finite = {"allow_nan": False, "allow_infinity": False}


@st.composite
def scenarios(draw, obstacle=False):
    """A random pair of bodies approaching at an impact point (or a body and a wall)."""
    m1 = draw(st.floats(500, 3000, **finite))
    m2 = draw(st.floats(500, 30000, **finite))
    i1 = draw(st.floats(0.6, 1.8, **finite))
    i2 = draw(st.floats(0.6, 2.5, **finite))
    c = np.array([draw(st.floats(-2, 2, **finite)), draw(st.floats(-2, 2, **finite))])
    r1 = draw(st.floats(0.3, 3.0, **finite))
    r2 = draw(st.floats(0.3, 3.0, **finite))
    a1 = draw(st.floats(-np.pi, np.pi, **finite))
    a2 = draw(st.floats(-np.pi, np.pi, **finite))
    x1 = c - r1 * np.array([np.cos(a1), np.sin(a1)])
    x2 = c + r2 * np.array([np.cos(a2), np.sin(a2)])
    theta = draw(st.floats(-np.pi, np.pi, **finite))
    v1 = np.array([draw(st.floats(-30, 30, **finite)), draw(st.floats(-30, 30, **finite))])
    v2 = np.array([draw(st.floats(-30, 30, **finite)), draw(st.floats(-30, 30, **finite))])
    w1 = draw(st.floats(-3, 3, **finite))
    w2 = draw(st.floats(-3, 3, **finite))
    h1 = draw(st.floats(-np.pi, np.pi, **finite))
    h2 = draw(st.floats(-np.pi, np.pi, **finite))
    n = np.array([-np.sin(theta), np.cos(theta)])
    d = (c - x1) if obstacle else (x2 - x1)
    assume(abs(n @ d) > 0.05 * np.linalg.norm(d))
    n = n if n @ d > 0 else -n
    if obstacle:
        v2, w2 = np.zeros(2), 0.0
    w = point_velocity(v1, w1, c - x1) - (v2 if obstacle else point_velocity(v2, w2, c - x2))
    assume(abs(w @ n) > 0.2)
    if w @ n < 0:  # reverse time: the same geometry, approaching
        v1, v2, w1, w2 = -v1, -v2, -w1, -w2
        if obstacle:
            v2, w2 = np.zeros(2), 0.0
    b1 = PlanarBody.from_radius_of_gyration(m1, i1, x1, h1, v1, w1)
    b2 = (
        PlanarBody.obstacle()
        if obstacle
        else PlanarBody.from_radius_of_gyration(m2, i2, x2, h2, v2, w2)
    )
    return b1, b2, c, theta


coefficients = st.tuples(
    st.floats(0.0, 1.0, **finite), st.one_of(st.just(np.inf), st.floats(0.0, 2.0, **finite))
)


def run(b1, b2, c, theta, k, mu):
    """planar.impact, skipping draws where a sticking impact (μ = ∞) would need tension."""
    try:
        return planar.impact(b1, b2, c, theta, k, mu)
    except NoSolutionError as exc:
        assume(not (np.isinf(mu) and "tensile" in str(exc)))
        raise


def momenta(body, v, w, q):
    """Linear and angular momentum (about q) of one body."""
    lin = body.mass * np.asarray(v)
    ang = body.yaw_inertia * w + body.mass * cross(body.position - q, np.asarray(v))
    return lin, ang


@PROPERTY
@given(scenarios(), coefficients, st.tuples(st.floats(-50, 50), st.floats(-50, 50)))
def test_momentum_and_angular_momentum_about_any_point_conserved(sc, coef, q):
    b1, b2, c, theta = sc
    k, mu = coef
    r = run(b1, b2, c, theta, k, mu)
    q = np.array(q)
    l1, a1 = momenta(b1, b1.velocity, b1.yaw_rate, q)
    l2, a2 = momenta(b2, b2.velocity, b2.yaw_rate, q)
    l1p, a1p = momenta(b1, r.vehicle1.velocity_after, r.vehicle1.yaw_rate_after, q)
    l2p, a2p = momenta(b2, r.vehicle2.velocity_after, r.vehicle2.yaw_rate_after, q)
    scale = np.linalg.norm(l1) + np.linalg.norm(l2) + 1.0
    np.testing.assert_allclose(l1 + l2, l1p + l2p, atol=1e-9 * scale)
    arm = 60.0 + np.linalg.norm(c)
    assert a1 + a2 == pytest.approx(a1p + a2p, abs=1e-9 * scale * arm)
    np.testing.assert_allclose(r.linear_momentum_residual, 0.0, atol=1e-9 * scale)


@PROPERTY
@given(scenarios(), coefficients)
def test_energy_never_created(sc, coef):
    b1, b2, c, theta = sc
    k, mu = coef
    r = run(b1, b2, c, theta, k, mu)
    before = kinetic(b1, b1.velocity, b1.yaw_rate) + kinetic(b2, b2.velocity, b2.yaw_rate)
    after = kinetic(b1, r.vehicle1.velocity_after, r.vehicle1.yaw_rate_after) + kinetic(
        b2, r.vehicle2.velocity_after, r.vehicle2.yaw_rate_after
    )
    tol = 1e-9 * before + 1e-9
    assert after <= before + tol
    assert r.energy_loss == pytest.approx(before - after, abs=tol)
    assert r.energy_loss_normal >= -tol
    assert r.energy_loss_normal + r.energy_loss_tangential == pytest.approx(r.energy_loss, abs=tol)
    if not r.sliding:  # then restitution only gives energy back (sliding may dissipate more)
        assert r.energy_loss_at_max_compression >= r.energy_loss - tol


@PROPERTY
@given(scenarios())
def test_elastic_frictionless_impact_conserves_energy(sc):
    b1, b2, c, theta = sc
    r = planar.impact(b1, b2, c, theta, restitution=1.0, friction=0.0)
    before = kinetic(b1, b1.velocity, b1.yaw_rate) + kinetic(b2, b2.velocity, b2.yaw_rate)
    after = kinetic(b1, r.vehicle1.velocity_after, r.vehicle1.yaw_rate_after) + kinetic(
        b2, r.vehicle2.velocity_after, r.vehicle2.yaw_rate_after
    )
    assert after == pytest.approx(before, rel=1e-9)
    assert r.tangential_impulse == 0.0


@PROPERTY
@given(scenarios(), st.floats(0.0, 1.0, **finite))
def test_full_impact_common_velocity_at_max_compression(sc, k):
    b1, b2, c, theta = sc
    r = run(b1, b2, c, theta, k, np.inf)
    v1 = r.vehicle1
    v2 = r.vehicle2

    def rel(va, wa, vb, wb):
        return point_velocity(va, wa, c - b1.position) - point_velocity(vb, wb, c - b2.position)

    w0 = rel(b1.velocity, b1.yaw_rate, b2.velocity, b2.yaw_rate)
    wc = rel(
        v1.velocity_at_max_compression,
        v1.yaw_rate_at_max_compression,
        v2.velocity_at_max_compression,
        v2.yaw_rate_at_max_compression,
    )
    wa = rel(v1.velocity_after, v1.yaw_rate_after, v2.velocity_after, v2.yaw_rate_after)
    scale = np.linalg.norm(w0)
    np.testing.assert_allclose(wc, 0.0, atol=1e-9 * scale)
    np.testing.assert_allclose(wa, -k * w0, atol=1e-9 * scale)  # Poisson/Kudlich–Slibar
    if k == 0.0:
        np.testing.assert_allclose(wa, 0.0, atol=1e-9 * scale)


@PROPERTY
@given(scenarios(), st.floats(0.0, 1.0, **finite), st.floats(0.0, 1.5, **finite))
def test_friction_bound_and_sliding_direction(sc, k, mu):
    b1, b2, c, theta = sc
    r = planar.impact(b1, b2, c, theta, restitution=k, friction=mu)
    pn, pt = r.normal_impulse, r.tangential_impulse
    assert pn > 0
    assert abs(pt) <= mu * pn * (1 + 1e-12) + 1e-12
    # Normal separation: w'_n = −k w_n in every case (restitution on the normal impulse).
    n = r.normal
    assert r.relative_velocity_after @ n == pytest.approx(-k * r.closing_speed, abs=1e-9 * 30)
    if r.sliding:
        assert abs(pt) == pytest.approx(mu * pn, rel=1e-9, abs=1e-12)
        # Coulomb: at max compression body 1 still slides over body 2 the way
        # the friction impulse on body 2 points (or has just stuck).
        slip = r.relative_velocity_at_max_compression @ r.tangent
        assert pt * slip >= -1e-9 * abs(pt) * 30
    else:
        np.testing.assert_allclose(r.relative_velocity_at_max_compression, 0.0, atol=1e-8)


@PROPERTY
@given(scenarios(), coefficients)
def test_swapping_vehicle_labels_mirrors_the_result(sc, coef):
    b1, b2, c, theta = sc
    k, mu = coef
    a = run(b1, b2, c, theta, k, mu)
    b = run(b2, b1, c, theta, k, mu)
    for x, y in ((a.vehicle1, b.vehicle2), (a.vehicle2, b.vehicle1)):
        np.testing.assert_allclose(x.velocity_after, y.velocity_after, rtol=1e-10, atol=1e-10)
        assert x.yaw_rate_after == pytest.approx(y.yaw_rate_after, rel=1e-9, abs=1e-9)
        assert x.pdof_deg == pytest.approx(y.pdof_deg, abs=1e-7)
    np.testing.assert_allclose(a.impulse, -b.impulse, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(a.normal, -b.normal, atol=1e-15)
    assert a.energy_loss == pytest.approx(b.energy_loss, rel=1e-9, abs=1e-6)
    assert a.sliding == b.sliding


@PROPERTY
@given(scenarios(obstacle=True), coefficients)
def test_obstacle_absorbs_impulse_and_never_creates_energy(sc, coef):
    b1, wall, c, theta = sc
    k, mu = coef
    r = run(b1, wall, c, theta, k, mu)
    assert r.vehicle2 is None
    after = kinetic(b1, r.vehicle1.velocity_after, r.vehicle1.yaw_rate_after)
    before = kinetic(b1, b1.velocity, b1.yaw_rate)
    assert after <= before * (1 + 1e-9) + 1e-9
    assert r.energy_loss == pytest.approx(before - after, rel=1e-9, abs=1e-6)
    np.testing.assert_allclose(b1.mass * r.vehicle1.delta_v, -r.impulse, rtol=1e-10, atol=1e-8)
    if np.isinf(mu):
        wa = point_velocity(r.vehicle1.velocity_after, r.vehicle1.yaw_rate_after, c - b1.position)
        np.testing.assert_allclose(wa, -k * r.relative_velocity_before, atol=1e-8)


def paper_lever_arms_exist(bodies, c, direction):
    """Whether the paper's lever arms p, q exist for a line of action through C (§10).

    They do unless the line runs parallel to a vehicle's axis with C off that
    axis: it never crosses the axis (impact_paper's threshold: 1e-12 rad, 1e-9 m
    of moment arm). None within rounding of that boundary.
    """
    e = np.array([np.cos(direction), np.sin(direction)])
    answer = True
    for b in bodies:
        if b.is_fixed:
            continue
        h = np.array([np.cos(b.heading), np.sin(b.heading)])
        r = np.asarray(c) - b.position
        along, arm, tol = abs(cross(h, e)), abs(cross(r, e)), 1e-9 * (1 + np.linalg.norm(r))
        if along > 1e-11 or arm < 0.5 * tol:
            continue
        if along < 1e-13 and arm > 2 * tol:
            return False
        answer = None
    return answer


def check_paper_equals_full_impact(b1, b2, c, start, k, full):
    """impact_paper converges to the full impact where the paper's lever arms exist at its
    direction (the only consistent one), and refuses clearly where they do not."""
    exists = paper_lever_arms_exist((b1, b2), c, planar.direction_angle(full.impulse))
    if exists is None:
        return None
    if not exists:
        with pytest.raises(NoSolutionError, match="no consistent impulse direction") as err:
            planar_paper.impact_paper(b1, b2, c, start, k)
        assert err.value.check == "lever_arm" and err.value.mask
        return None
    res = planar_paper.impact_paper(b1, b2, c, start, k)
    assert res.converged
    scale = 1.0 + float(np.max(np.abs(full.vehicle1.velocity_after)))
    np.testing.assert_allclose(
        res.impact.vehicle1.velocity_after, full.vehicle1.velocity_after, atol=1e-7 * scale
    )
    np.testing.assert_allclose(
        res.impact.vehicle2.velocity_after, full.vehicle2.velocity_after, atol=1e-7 * scale
    )
    assert res.impact.vehicle2.yaw_rate_after == pytest.approx(
        full.vehicle2.yaw_rate_after, abs=1e-7 * scale
    )
    assert abs(res.impact.vehicle1.angular_momentum_residual) <= 1e-6 * (
        1.0 + float(np.linalg.norm(full.impulse)) * (1.0 + np.linalg.norm(c - b1.position))
    )
    return res


@PROPERTY
@given(scenarios(), st.floats(-np.pi, np.pi, **finite), st.floats(0.0, 1.0, **finite))
def test_paper_iteration_converges_to_the_full_impact(sc, start, k):
    b1, b2, c, theta = sc
    full = run(b1, b2, c, theta, k, np.inf)
    check_paper_equals_full_impact(b1, b2, c, start, k, full)


@PROPERTY
@given(
    st.tuples(st.floats(500, 3000, **finite), st.floats(0.6, 1.8, **finite)),
    st.tuples(st.floats(500, 30000, **finite), st.floats(0.6, 2.5, **finite)),
    st.tuples(*[st.floats(-2, 2, **finite)] * 4),
    st.floats(-np.pi, np.pi, **finite),
    st.tuples(st.booleans(), st.booleans()),
    st.tuples(st.floats(0.5, 30, **finite), st.floats(-30, 30, **finite)),
    st.floats(-np.pi, np.pi, **finite),
    st.floats(0.0, 1.0, **finite),
)
def test_paper_method_with_both_axes_along_the_relative_velocity(
    car1, car2, offsets, course, reversed_, speeds, start, k
):
    # Both axes along w (e.g. a rear-end or head-on impact with a lateral offset):
    # every assumed direction gives P = w/(1/m1 + 1/m2), along the axes, where the
    # lever arms do not fit it; the lever-arm system is singular at the consistent
    # direction, which the fallback must still find.
    u = np.array([np.cos(course), np.sin(course)])
    n = np.array([-u[1], u[0]])
    a1, b1_, a2, b2_ = offsets
    c = np.zeros(2)
    x1 = c - (1.0 + abs(a1)) * u + b1_ * n
    x2 = c + (1.0 + abs(a2)) * u + b2_ * n
    v_closing, v_common = speeds
    b1 = PlanarBody.from_radius_of_gyration(
        car1[0], car1[1], x1, course + np.pi * reversed_[0], (v_common + v_closing) * u
    )
    b2 = PlanarBody.from_radius_of_gyration(
        car2[0], car2[1], x2, course + np.pi * reversed_[1], v_common * u
    )
    full = planar.impact(b1, b2, c, course + np.pi / 2, k, np.inf)
    res = check_paper_equals_full_impact(b1, b2, c, start, k, full)
    if res is not None and not np.all(res.fallback):
        # The iteration by itself only gets there where the start already was consistent.
        assert res.iterations <= 1


@pytest.mark.parametrize(
    "x1, j1, x2, heading2",
    [
        # Found by hypothesis: C on car 1's axis, both axes and w along x. K_p is
        # singular at K⁻¹w (a RuntimeWarning and a ConvergenceError before).
        ((-1.0, 0.0), 281.25, (np.cos(1.0), np.sin(1.0)), 0.0),
        ((-1.0, 0.0), 500.0, (np.cos(1.0), np.sin(1.0)), 0.0),
        # C on car 2's axis instead.
        ((np.cos(2.0), -np.sin(2.0)), 500.0, (1.0, 0.0), 0.0),
        # C on neither axis.
        ((-1.0, 0.1), 281.25, (np.cos(1.0), np.sin(1.0)), 0.0),
        # Nearly singular: P = K_p⁻¹ w loses the digits there.
        ((-1.0, 0.0), 281.25, (np.cos(1.0), np.sin(1.0)), 1e-10),
    ],
)
def test_paper_method_where_the_lever_arm_system_is_singular_at_the_solution(x1, j1, x2, heading2):
    # Starting along the axes, the spurious fixed point P = w/(1/m1 + 1/m2).
    b1 = PlanarBody(500.0, j1, x1, 0.0, (0.0, 0.0))
    b2 = PlanarBody(500.0, 500.0, x2, heading2, (-1.0, 0.0))
    full = planar.impact(b1, b2, (0.0, 0.0), -1.0, 0.0, np.inf)
    res = planar_paper.impact_paper(b1, b2, (0.0, 0.0), 0.0, 0.0)  # no RuntimeWarning either
    assert res.converged and res.fallback
    assert abs(res.direction_error) < 1e-12
    np.testing.assert_allclose(res.impact.impulse, full.impulse, rtol=1e-12)
    np.testing.assert_allclose(
        res.impact.vehicle1.velocity_after, full.vehicle1.velocity_after, rtol=1e-12, atol=1e-15
    )
    assert res.impact.vehicle1.yaw_rate_after == pytest.approx(full.vehicle1.yaw_rate_after)
    assert res.impact.vehicle2.yaw_rate_after == pytest.approx(full.vehicle2.yaw_rate_after)
    for v in (res.impact.vehicle1, res.impact.vehicle2):
        assert abs(v.angular_momentum_residual) < 1e-9
    # The lever arms are the paper's: where the line of action crosses each axis.
    e = np.array([np.cos(res.assumed_direction), np.sin(res.assumed_direction)])
    for s, b in ((res.lever_arm1, b1), (res.lever_arm2, b2)):
        h = np.array([np.cos(b.heading), np.sin(b.heading)])
        assert abs(cross(b.position + s * h, e)) < 1e-9  # on the line through C = 0


def test_paper_method_reproducer_regression():
    # The reported case, verbatim.
    b1 = PlanarBody(500, 281.25, (-1, 0), 0, (0, 0))
    b2 = PlanarBody(500, 500, (np.cos(1), np.sin(1)), 0, (-1, 0))
    full = planar.impact(b1, b2, (0, 0), -1.0, 0.0, np.inf)
    res = planar_paper.impact_paper(b1, b2, (0, 0), 0.0, 0.0)
    assert res.converged and res.fallback
    np.testing.assert_allclose(res.impact.impulse, full.impulse, rtol=1e-12)
    assert res.impulse_direction == pytest.approx(0.111254116319139, abs=1e-12)
    # A denormal start (overflowed in the lever arm before) converges, too.
    b2 = PlanarBody(500, 500, (np.cos(1), np.sin(1)), 0, (0, 0), 1.0)
    res = planar_paper.impact_paper(b1, b2, (0, 0), 2.225073858507e-311, 0.0)
    assert res.converged


def test_paper_method_refuses_where_its_lever_arm_does_not_exist():
    # Offset rear-end impact, both cars on one line, equal yaw inertias: the full
    # impulse runs along both axes, 0.5 m beside them. Its line never crosses the
    # axes, so the paper's lever arms p, q do not exist for the only consistent
    # direction; the closed-form full impact has no such limit.
    car1 = PlanarBody(1200.0, 1800.0, (-0.5, -2.0), np.pi / 2, (0.0, 10.0))
    car2 = PlanarBody(1200.0, 1800.0, (-0.5, 2.0), np.pi / 2, (0.0, 2.0))
    full = planar.impact(car1, car2, (0.0, 0.0), 0.0, 0.0, np.inf)
    assert (
        paper_lever_arms_exist((car1, car2), (0.0, 0.0), planar.direction_angle(full.impulse))
        is False
    )
    with pytest.raises(NoSolutionError, match=r"no consistent impulse direction.*planar\.impact"):
        planar_paper.impact_paper(car1, car2, (0.0, 0.0), 1.0)
    # The samples are marked for a Monte-Carlo run.
    many = PlanarBody(1200.0, [1800.0, 1900.0, 1800.0], (-0.5, -2.0), np.pi / 2, (0.0, 10.0))
    with pytest.raises(NoSolutionError, match="sample 0, and 1 more") as err:
        planar_paper.impact_paper(many, car2, (0.0, 0.0), 1.0)
    assert err.value.check == "lever_arm"
    np.testing.assert_array_equal(err.value.mask, [True, False, True])
    # Off the exact symmetry the lever arms are finite (here ~1e5 m) and it converges.
    near = PlanarBody(1200.0, 1800.0 * (1 + 1e-9), (-0.5, -2.0), np.pi / 2, (0.0, 10.0))
    res = planar_paper.impact_paper(near, car2, (0.0, 0.0), 1.0)
    full = planar.impact(near, car2, (0.0, 0.0), 0.0, 0.0, np.inf)
    assert res.converged and abs(res.lever_arm1) > 1e4
    np.testing.assert_allclose(res.impact.impulse, full.impulse, atol=1e-9 * full.impulse[1])
    # With no relative velocity at C there is no impact at all.
    rest = PlanarBody(1200.0, 1800.0, (-0.5, -2.0), np.pi / 2, (0.0, 2.0))
    with pytest.raises(NoSolutionError, match="no relative velocity"):
        planar_paper.impact_paper(rest, car2, (0.0, 0.0), 1.0)


def _random_arrays(rng, n):
    """n random approaching impacts as arrays, with per-sample scalars for a loop."""
    m1 = rng.uniform(800, 2500, n)
    m2 = rng.uniform(800, 2500, n)
    j1 = m1 * rng.uniform(1.0, 1.6, n) ** 2
    j2 = m2 * rng.uniform(1.0, 1.6, n) ** 2
    c = rng.uniform(-1, 1, (n, 2))
    x1 = c - np.array([2.0, 0.0]) + rng.uniform(-0.5, 0.5, (n, 2))
    x2 = c + np.array([1.0, 0.3]) + rng.uniform(-0.5, 0.5, (n, 2))
    theta = np.pi / 2 + rng.uniform(-0.4, 0.4, n)
    v1 = np.stack([rng.uniform(8, 25, n), rng.uniform(-3, 3, n)], -1)
    v2 = np.stack([rng.uniform(-3, 3, n), rng.uniform(-15, 15, n)], -1)
    w1 = rng.uniform(-0.5, 0.5, n)
    w2 = rng.uniform(-0.5, 0.5, n)
    k = rng.uniform(0, 0.5, n)
    mu = rng.uniform(0.1, 0.8, n)
    return m1, m2, j1, j2, c, x1, x2, theta, v1, v2, w1, w2, k, mu


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_broadcasting_equals_loop_and_blocking(seed):
    rng = np.random.default_rng(seed)
    m1, m2, j1, j2, c, x1, x2, theta, v1, v2, w1, w2, k, mu = _random_arrays(rng, 23)
    b1 = PlanarBody(m1, j1, x1, 0.1, v1, w1)
    b2 = PlanarBody(m2, j2, x2, -1.4, v2, w2)
    old = planar.BLOCK_SIZE
    try:
        planar.BLOCK_SIZE = 5  # exercise the block-wise kernel (5 blocks, a partial last)
        vec = planar.impact(b1, b2, c, theta, k, mu)
        fast = planar.impact_velocities(b1, b2, c, theta, k, mu)
    finally:
        planar.BLOCK_SIZE = old
    whole = planar.impact(b1, b2, c, theta, k, mu)
    np.testing.assert_array_equal(vec.vehicle1.velocity_after, whole.vehicle1.velocity_after)
    for i in range(23):
        s1 = PlanarBody(m1[i], j1[i], x1[i], 0.1, v1[i], w1[i])
        s2 = PlanarBody(m2[i], j2[i], x2[i], -1.4, v2[i], w2[i])
        one = planar.impact(s1, s2, c[i], theta[i], k[i], mu[i])
        np.testing.assert_allclose(vec.vehicle1.velocity_after[i], one.vehicle1.velocity_after)
        np.testing.assert_allclose(vec.vehicle2.velocity_after[i], one.vehicle2.velocity_after)
        assert vec.vehicle2.yaw_rate_after[i] == pytest.approx(one.vehicle2.yaw_rate_after)
        assert vec.energy_loss[i] == pytest.approx(one.energy_loss)
        assert vec.vehicle1.pdof_clock[i] == one.vehicle1.pdof_clock
        assert vec.sliding[i] == one.sliding
    np.testing.assert_allclose(fast.velocity1_after, vec.vehicle1.velocity_after, rtol=1e-12)
    np.testing.assert_allclose(fast.velocity2_after, vec.vehicle2.velocity_after, rtol=1e-12)
    np.testing.assert_allclose(fast.yaw_rate2_after, vec.vehicle2.yaw_rate_after, rtol=1e-10)
    np.testing.assert_allclose(fast.energy_loss, vec.energy_loss, rtol=1e-9)
    np.testing.assert_allclose(fast.delta_v1_magnitude, vec.vehicle1.delta_v_magnitude, rtol=1e-12)
    np.testing.assert_array_equal(fast.sliding, vec.sliding)


def test_two_dimensional_broadcast_and_scalar_inputs():
    car1 = PlanarBody(
        1200.0, 1900.0, (0.0, 0.0), 0.0, np.array([[14.0, 0.0], [10.0, 1.0]])[:, None]
    )
    car2 = PlanarBody(1400.0, 2300.0, (3.0, 0.5), np.pi / 2, (0.0, 6.0))
    mu = np.array([0.1, 0.3, 0.6, np.inf])
    r = planar.impact(car1, car2, (2.0, 0.2), np.pi / 2, 0.2, mu)
    assert r.vehicle1.velocity_after.shape == (2, 4, 2)
    assert r.energy_loss.shape == (2, 4)
    one = planar.impact(
        PlanarBody(1200.0, 1900.0, (0.0, 0.0), 0.0, (10.0, 1.0)),
        car2,
        (2.0, 0.2),
        np.pi / 2,
        0.2,
        0.6,
    )
    np.testing.assert_allclose(r.vehicle1.velocity_after[1, 2], one.vehicle1.velocity_after)
    single = planar.impact(car2, PlanarBody.obstacle(), (3.0, 1.5), 0.0)
    assert single.vehicle1.velocity_after.shape == (2,)
    assert single.energy_loss.shape == ()


# --------------------------------------------------------------------------- cross-checks


def test_central_impact_equals_collinear_module():  # independent code, §2–4
    m1, m2, u1, u2, k = 1500.0, 1100.0, 20.0, 5.0, 0.3
    a = PlanarBody(m1, 2500.0, (0.0, 0.0), 0.0, (u1, 0.0))
    b = PlanarBody(m2, 1700.0, (4.0, 0.0), 0.0, (u2, 0.0))
    r = planar.impact(a, b, (2.2, 0.0), np.pi / 2, k, 0.5)
    ref = collinear.impact(m1, u1, m2, u2, k)
    assert r.vehicle1.velocity_after[0] == pytest.approx(ref.v1_after, rel=1e-13)
    assert r.vehicle2.velocity_after[0] == pytest.approx(ref.v2_after, rel=1e-13)
    assert r.energy_loss == pytest.approx(ref.energy_loss, rel=1e-12)
    assert r.vehicle1.yaw_rate_after == pytest.approx(0.0, abs=1e-15)
    wall = planar.impact(a, PlanarBody.obstacle(), (2.2, 0.0), np.pi / 2, k)
    ref = collinear.impact(m1, u1, np.inf, 0.0, k)
    assert wall.vehicle1.velocity_after[0] == pytest.approx(ref.v1_after, rel=1e-13)
    assert wall.energy_loss == pytest.approx(ref.energy_loss, rel=1e-12)


@pytest.mark.parametrize(
    ("bullet_from", "expected_deg", "clock"),
    [("front", 0.0, 12), ("right", 90.0, 3), ("rear", 180.0, 6), ("left", 270.0, 9)],
)
def test_pdof_sae_j224_sense(bullet_from, expected_deg, clock):
    # Target at the origin heading +y (π/2): its front is +y, its right is +x.
    heading = np.pi / 2
    towards = {"front": (0, 1), "right": (1, 0), "rear": (0, -1), "left": (-1, 0)}[bullet_from]
    d = np.array(towards, dtype=float)
    target = PlanarBody(1500.0, 2500.0, (0.0, 0.0), heading, (0.0, 0.0))
    bullet = PlanarBody(1500.0, 2500.0, 4.0 * d, 0.0, -10.0 * d)
    c = 1.5 * d
    theta = np.arctan2(d[0], -d[1])  # contact plane perpendicular to d
    r = planar.impact(bullet, target, c, theta, 0.1)
    assert 0.0 <= r.vehicle2.pdof_deg < 360.0
    off = (r.vehicle2.pdof_deg - expected_deg + 180.0) % 360.0 - 180.0
    assert off == pytest.approx(0.0, abs=1e-9)
    assert r.vehicle2.pdof_clock == clock
    assert np.degrees(r.vehicle2.pdof) == pytest.approx(float(r.vehicle2.pdof_deg))


def test_pdof_clock_boundaries():
    got = planar.pdof_clock([0.0, 14.99, 15.0, 44.99, 90.0, 344.99, 345.0, 359.9, -30.0, 720.0])
    assert got.tolist() == [12, 12, 1, 1, 3, 11, 12, 12, 11, 12]


def test_check_impulsive_assumptions():
    car1, car2 = seed_s9_bodies()
    r = planar.impact(car1, car2, (P9, 0.0), np.pi / 2, 0.0, 0.5)
    chk = planar.check_impulsive_assumptions(r, 0.1, 0.8, M9, M9)
    expected = 0.8 * M9 * 9.80665 * 0.1 / np.linalg.norm(r.impulse)
    assert chk.tyre_impulse_ratio1 == pytest.approx(expected, rel=1e-12)
    assert chk.tyre_impulse_ratio2 == pytest.approx(expected, rel=1e-12)
    assert chk.travel1 == pytest.approx(0.05 * (12.0 + np.linalg.norm([6.0, 1.8319783])), rel=1e-6)
    assert chk.rotation2 == pytest.approx(0.0)
    assert chk.mean_force == pytest.approx(np.linalg.norm(r.impulse) / 0.1)
    with pytest.raises(InputError, match="duration"):
        planar.check_impulsive_assumptions(r, 0.0, 0.8, M9, M9)


# --------------------------------------------------------------------------- errors


def test_input_errors_name_field_value_and_range():
    car1, car2 = seed_s9_bodies()
    with pytest.raises(InputError, match=r"restitution 1.3 is outside \[0, 1\]"):
        planar.impact(car1, car2, (P9, 0.0), np.pi / 2, 1.3)
    with pytest.raises(InputError, match=r"friction -0.1"):
        planar.impact(car1, car2, (P9, 0.0), np.pi / 2, 0.0, -0.1)
    with pytest.raises(InputError, match="friction nan"):
        planar.impact(car1, car2, (P9, 0.0), np.pi / 2, 0.0, np.nan)
    with pytest.raises(InputError, match="mass -5"):
        PlanarBody(-5.0, 100.0, (0, 0), 0.0, (1, 0))
    with pytest.raises(InputError, match="velocity"):
        PlanarBody(5.0, 100.0, (0, 0), 0.0, (1, 0, 3))
    with pytest.raises(InputError, match="yaw_inertia"):
        PlanarBody(5.0, np.inf, (0, 0), 0.0, (1, 0))
    with pytest.raises(InputError, match="position"):
        PlanarBody(5.0, 9.0, None, 0.0, (1, 0))
    with pytest.raises(InputError, match="impact_point"):
        planar.impact(car1, car2, 2.0, np.pi / 2)
    with pytest.raises(InputError, match="body1"):
        planar.impact(PlanarBody.obstacle(), car1, (P9, 0.0), np.pi / 2)
    with pytest.raises(InputError, match="contact_plane_angle"):
        # tangent along the line through both c.g.s: it does not separate them
        planar.impact(car1, car2, (P9, 0.0), np.arctan2(*car2.position[::-1]))
    with pytest.raises(InputError, match="assumed_direction"):
        planar_paper.impact_paper(car1, car2, (P9, 0.0), "sideways")


def test_separating_bodies_have_no_impact():
    car1, car2 = seed_s9_bodies()
    away = PlanarBody(car1.mass, car1.yaw_inertia, car1.position, 0.0, (-12.0, 0.0))
    with pytest.raises(NoSolutionError, match="do not approach"):
        planar.impact(away, car2, (P9, 0.0), np.pi / 2)
    many = PlanarBody(car1.mass, car1.yaw_inertia, car1.position, 0.0, [[12.0, 0], [-12.0, 0]])
    with pytest.raises(NoSolutionError, match="sample 1"):
        planar.impact(many, car2, (P9, 0.0), np.pi / 2)


def test_invalid_samples_are_marked_for_monte_carlo_across_blocks(monkeypatch):
    monkeypatch.setattr(planar, "BLOCK_SIZE", 4)
    v = np.tile([12.0, 0.0], (20, 1))
    v[[3, 9, 10, 17]] *= -1  # these four move away from car 2
    car1 = PlanarBody(1000.0, 1500.0, (0.0, 0.0), 0.0, v)
    car2 = PlanarBody(1000.0, 1500.0, (2.9, 0.0), -np.pi / 2, (0.0, -8.0))
    with pytest.raises(NoSolutionError, match=r"sample 3\).*\[4 samples in all\]") as err:
        planar.impact(car1, car2, (2.0, 0.0), np.pi / 2)
    assert np.flatnonzero(err.value.mask).tolist() == [3, 9, 10, 17]
    with pytest.raises(InputError) as bad:
        planar.impact(car1, car2, (2.0, 0.0), np.pi / 2, np.linspace(-0.1, 0.9, 20))
    assert np.flatnonzero(bad.value.mask).tolist() == [0, 1]


def test_infinite_friction_refused_where_sticking_needs_tension():
    # A glancing sideswipe: sticking would need the vehicles to pull on each other.
    a = PlanarBody(1500.0, 1500 * 1.3**2, (0.0, 0.0), 0.0, (25.0, 0.3))
    b = PlanarBody(1200.0, 1200 * 1.2**2, (-1.0, 1.8), np.pi, (-15.0, 0.0))
    c = (1.6, 0.9)
    r = planar.impact(a, b, c, 0.0, 0.0, 0.5)
    assert r.sliding and np.isinf(r.critical_impulse_ratio)
    with pytest.raises(NoSolutionError, match="tensile"):
        planar.impact(a, b, c, 0.0, 0.0, np.inf)


def test_core_module_imports_no_edge_libraries():
    code = (
        "import sys, crashrecon.core.planar, crashrecon.core.momentum; "
        "bad = [m for m in ('pint', 'pydantic', 'matplotlib', 'yaml') if m in sys.modules]; "
        "print(','.join(bad))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


# --------------------------------------------------------------------------- compliant contact


def _rot(a, v):
    c, s = np.cos(a), np.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def simulate_contact(b1, b2, c, normal, mu, stiffness, stop, eps=1e-3):
    """Brute force: two rigid bodies, a linear normal spring and regularised Coulomb
    friction between their material points at C, integrated with solve_ivp.

    Returns the velocities and yaw rates at separation or at maximum compression.
    """
    n = np.asarray(normal, float)
    t = np.array([-n[1], n[0]])
    body = [(float(b.mass), float(b.yaw_inertia)) for b in (b1, b2)]
    rho = [_rot(-float(b.heading), np.asarray(c) - b.position) for b in (b1, b2)]

    def contact(y):
        r1, r2 = _rot(y[2], rho[0]), _rot(y[8], rho[1])
        depth = ((y[0:2] + r1) - (y[6:8] + r2)) @ n
        vp1 = y[3:5] + y[5] * np.array([-r1[1], r1[0]])
        vp2 = y[9:11] + y[11] * np.array([-r2[1], r2[0]])
        return r1, r2, depth, vp1 - vp2

    def rhs(_, y):
        r1, r2, depth, w = contact(y)
        fn = stiffness * max(depth, 0.0)
        f = fn * n + mu * fn * np.tanh((w @ t) / eps) * t  # on body 2
        (m1, j1), (m2, j2) = body
        return np.concatenate(
            [y[3:5], [y[5]], -f / m1, [-(r1[0] * f[1] - r1[1] * f[0]) / j1],
             y[9:11], [y[11]], f / m2, [(r2[0] * f[1] - r2[1] * f[0]) / j2]]
        )  # fmt: skip

    def event(_, y):
        _, _, depth, w = contact(y)
        return depth if stop == "separation" else w @ n

    event.terminal, event.direction = True, -1
    y0 = np.concatenate(
        [b1.position, [b1.heading], b1.velocity, [b1.yaw_rate],
         b2.position, [b2.heading], b2.velocity, [b2.yaw_rate]]
    )  # fmt: skip
    m_eff = 1.0 / (1.0 / body[0][0] + 1.0 / body[1][0])
    period = np.pi * np.sqrt(m_eff / stiffness)
    sol = solve_ivp(
        rhs, (0, 20 * period), y0, method="Radau", events=event, rtol=1e-9, atol=1e-12,
        max_step=period / 20,
    )  # fmt: skip
    assert sol.status == 1, sol.message
    y = sol.y_events[0][0]
    return np.concatenate([y[3:6], y[9:12]])


def _state(r):
    return np.concatenate(
        [r.vehicle1.velocity_after, [r.vehicle1.yaw_rate_after],
         r.vehicle2.velocity_after, [r.vehicle2.yaw_rate_after]]
    )  # fmt: skip


OBLIQUE = (
    PlanarBody.from_radius_of_gyration(1000.0, 1.3, (0.0, 0.0), 0.0, (12.0, 0.0), 0.1),
    PlanarBody.from_radius_of_gyration(1300.0, 1.4, (2.9, -0.2), -np.pi / 2, (0.0, -8.0), -0.2),
    (2.0, 0.3),
    np.pi / 2,
)
SIDESWIPE = (
    PlanarBody(1500.0, 1500 * 1.3**2, (0.0, 0.0), 0.0, (20.0, 1.5)),
    PlanarBody(1200.0, 1200 * 1.2**2, (1.0, 1.8), np.pi, (-10.0, 0.0)),
    (1.6, 0.9),
    0.0,
)


@pytest.mark.parametrize(
    ("case", "k", "mu", "stop", "sliding"),
    [
        (OBLIQUE, 0.0, 1.5, "max_compression", False),  # full impact, sticks
        (OBLIQUE, 0.0, 0.2, "max_compression", True),  # slides throughout
        (OBLIQUE, 1.0, 0.0, "separation", True),  # elastic, frictionless
        (SIDESWIPE, 1.0, 0.3, "separation", True),  # elastic, sliding all through
    ],
)
def test_impulse_model_is_the_stiff_limit_of_a_compliant_contact(case, k, mu, stop, sliding):
    # An undamped spring returns all its energy (k = 1) at separation; at maximum
    # compression the velocities are those of the k = 0 impulse model. The
    # bodies move and turn during the contact, by less the stiffer it is: the
    # error must shrink like the contact time, ∝ stiffness^(-1/2).
    b1, b2, c, theta = case
    r = planar.impact(b1, b2, c, theta, k, mu)
    assert bool(r.sliding) == sliding
    ref = _state(r)
    errors = [
        np.max(np.abs(simulate_contact(b1, b2, c, r.normal, mu, ks, stop) - ref))
        for ks in (1e7, 1e9)
    ]
    scale = float(np.max(np.abs(ref - _state_before(b1, b2))))
    assert errors[1] < errors[0] / 5  # ideal: 10× over two decades
    assert errors[1] < 0.005 * scale


def _state_before(b1, b2):
    return np.concatenate([b1.velocity, [b1.yaw_rate], b2.velocity, [b2.yaw_rate]])
