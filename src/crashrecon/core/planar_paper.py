"""The paper's own planar-impact procedure (§9–10, Figs. 10–12).

An assumed impulse direction, lever arms from where its line of action
crosses each vehicle's longitudinal axis, the common-velocity condition, and
iteration of the direction until it agrees with the result. The general
model, with its axes and signs, is :mod:`crashrecon.core.planar`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    check_finite,
    check_in_range,
    check_positive,
)
from crashrecon.core._planar_blocks import (
    _block_shape,
    _build,
    _outputs,
)
from crashrecon.core._planar_kernels import contact_normal, contact_velocity, inverse_mass
from crashrecon.core.planar import (
    _body_arrays,
)
from crashrecon.core.planar_body import (
    PlanarBody,
    _Body,
    _check_pair,
    _components,
    _first_value,
    _index_text,
    _Kin,
    _norm,
    _vector,
    _wrap,
)
from crashrecon.core.planar_results import (
    PaperImpact,
)
from crashrecon.errors import ConvergenceError, InputError, NoSolutionError

__all__ = ["impact_paper"]

Array = NDArray[np.float64]


# --------------------------------------------------------------------------- paper method


def _axis_lever_arm(rx: Any, ry: Any, heading: Any, ex: Any, ey: Any) -> tuple[Any, Any]:
    """Distance along the heading from the c.g. to where the line (C, e) crosses the axis.

    ``s = (r × e)/(h × e)``; for a line parallel to the axis (``|h × e| <
    1e-12``) the foot of the impact point on the axis, ``s = r·h``, is used
    (exact when C is on it; with C off the axis the line never crosses it and
    the paper's lever arm does not exist). Returns ``(s, h × e)``.
    """
    hx, hy = np.cos(heading), np.sin(heading)
    cross_he = hx * ey - hy * ex
    parallel = np.abs(cross_he) < 1e-12
    # The quotient is discarded where parallel (it may overflow for e.g. a denormal angle).
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return np.where(parallel, rx * hx + ry * hy, (rx * ey - ry * ex) / cross_he), cross_he


def _iterate_direction(
    evaluate: Callable[[Any], tuple[Any, Any, tuple[Any, ...]]],
    phi: Any,
    mismatch: Any,
    tol: float,
    max_steps: int,
) -> tuple[Any, Any, Any, tuple[Any, ...], int]:
    """The paper's correction of the assumed direction: e ← P/|P|, then secant steps.

    Plain substitution alone oscillates where the lever arms change fast with
    the direction; steps are limited to 0.3 rad.
    """
    phi_old, mis_old = phi, mismatch
    phi = phi + mismatch
    n = 0
    while True:
        mismatch, done, out = evaluate(phi)
        n += 1
        if np.all(done) or n >= max_steps:
            return phi, mismatch, done, out, n
        slope = mismatch - mis_old
        usable = np.abs(slope) > 1e-14
        secant = np.where(
            usable, -mismatch * (phi - phi_old) / np.where(usable, slope, 1.0), 0.5 * mismatch
        )
        phi_old, mis_old = phi, mismatch
        phi = np.where(done, phi, phi + np.clip(secant, -0.3, 0.3))


def _kinematics(b1: _Body, b2: _Body, cx: Any, cy: Any) -> _Kin:
    """Lever arms and relative velocity at ``C`` (the planar kernel's, on arrays)."""
    return _Kin(
        *contact_velocity(b1.x, b1.y, b1.vx, b1.vy, b1.w, b2.x, b2.y, b2.vx, b2.vy, b2.w,
                          cx, cy, b2.fixed)
    )  # fmt: skip


def _normal(b1: _Body, b2: _Body, kin: _Kin, theta: Any) -> tuple[Any, Any]:
    """The contact plane's unit normal, from vehicle 1 to 2 (the planar kernel's, on arrays)."""
    nx, ny, degenerate = contact_normal(
        b1.x, b1.y, b2.x, b2.y, kin.r1x, kin.r1y, np.sin(theta), np.cos(theta), b2.fixed
    )
    bad = np.asarray(degenerate)
    if np.any(bad):
        what = "vehicle 1's c.g. and the impact point" if b2.fixed else "two c.g.s"
        raise InputError(
            "contact_plane_angle",
            f"{np.degrees(_first_value(bad, theta)):.6g}°{_index_text(bad, 0)}",
            reason=f"the contact plane runs through both the {what}, so it does not "
            "separate the bodies; give the direction of the contact plane's tangent",
            mask=bad,
            check="contact_plane",
        )
    return nx, ny


def _require_approach(wn: Any) -> None:
    bad = np.asarray(~(wn > 0))
    if np.any(bad):
        raise NoSolutionError(
            "the bodies do not approach each other at the impact point: normal closing "
            f"speed {_first_value(bad, wn):.6g} m/s <= 0{_index_text(bad, 0)}. Check "
            "the velocities, the impact point and the contact plane (its normal points "
            "from vehicle 1 to vehicle 2).",
            mask=bad,
            check="approach",
            field="normal_closing_speed",
        )


def _full_impact_direction(b1: _Body, b2: _Body, kin: _Kin) -> Any:
    """Direction of the full-impact compression impulse ``K⁻¹ w`` on vehicle 2, rad."""
    # K in the global frame (e_a, e_b) = (x, y): the lever arms' components are (r_x, r_y)
    kxx, kxy, kyy = inverse_mass(
        b1.m, b1.J, kin.r1x, kin.r1y, b2.m, b2.J, kin.r2x, kin.r2y, b2.fixed
    )
    # K⁻¹ w up to the positive factor 1/det.
    return np.arctan2(kxx * kin.wy - kxy * kin.wx, kyy * kin.wx - kxy * kin.wy)


def _raise_no_consistent_direction(
    b1: _Body, b2: _Body, kin: _Kin, phi: Any, bad: NDArray[np.bool_], mismatch: Any
) -> None:
    """The error of :func:`impact_paper` where no direction was found consistent.

    Where the bodies have a relative velocity at ``C``, the full-impact
    direction ``phi`` is the one consistent direction unless the paper's lever
    arm does not exist there: the line of action runs parallel to a vehicle's
    axis with ``C`` off it (it never crosses the axis, ``p`` or ``q`` is
    infinite). Anything else is a failure of the iteration.
    """
    shape = np.shape(bad)
    no_w = bad & np.broadcast_to(_norm(kin.wx, kin.wy) == 0, shape)
    if np.any(no_w):
        raise NoSolutionError(
            "the bodies have no relative velocity at the impact point"
            f"{_index_text(no_w, 0)}: there is no impact",
            mask=no_w,
            check="approach",
            field="relative_velocity",
        )
    ex, ey = np.cos(phi), np.sin(phi)
    pole = np.zeros(shape, dtype=bool)
    for b, rx, ry in ((b1, kin.r1x, kin.r1y), (b2, kin.r2x, kin.r2y)):
        if b.fixed:
            continue
        _, cross_he = _axis_lever_arm(rx, ry, b.heading, ex, ey)
        arm = np.abs(rx * ey - ry * ex)  # distance of C from the line (c.g., e)
        pole |= (np.abs(cross_he) < 1e-12) & (arm > 1e-9 * (1.0 + _norm(rx, ry)))
    pole &= bad
    if np.any(pole):
        raise NoSolutionError(
            "the paper's procedure has no consistent impulse direction here"
            f"{_index_text(pole, 0)}: the only candidate, the full-impact direction, "
            "runs parallel to a vehicle's longitudinal axis with the impact point off "
            "it, so its line of action never crosses the axis (infinite lever arm p or "
            "q, §10); use planar.impact (the closed-form full impact)",
            mask=pole,
            check="lever_arm",
            field="impulse_direction",
        )
    raise ConvergenceError(
        "the impulse direction did not converge (direction error still "
        f"{float(np.max(np.abs(mismatch))):.3g} rad); assume another initial direction "
        "(e.g. 'relative_velocity'), or use planar.impact (the closed-form full impact)"
    )


def impact_paper(
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: ArrayLike,
    assumed_direction: ArrayLike | Literal["through_cg2", "through_cg1", "relative_velocity"],
    restitution: ArrayLike = 0.0,
    *,
    iterate: bool = True,
    tolerance: float = 1e-10,
    max_iterations: int = 50,
    contact_plane_angle: ArrayLike | None = None,
) -> PaperImpact:
    """The paper's procedure (§9–10): an assumed impulse direction, iterated.

    1. Assume the direction ``e`` of the impulse on vehicle 2; its line of
       action passes through the impact point ``C``: through vehicle 2's
       c.g. (§9, Fig. 10), along ``v_1`` or the relative velocity (Fig. 11),
       or any angle.
    2. Shift the impulse along its line to where it crosses each vehicle's
       longitudinal axis (§10): the component across the axis acts with the
       lever arm ``p`` (vehicle 1) or ``q`` (vehicle 2), the distance of that
       crossing from the c.g. along the heading ``h``,
       ``s = (r × e)/(h × e)``; the component along the axis passes through
       the c.g. So the yaw impulse is ``J Δω = ± s (h × P)``
       (§9: ``p ∫P₂dt = M₁ i₁² ω₁``).
    3. "Complete impact": at maximum compression both impact points have one
       velocity. With the momentum of each vehicle and the yaw impulses of
       step 2 this is a 2×2 linear system for the compression impulse
       ``P_c = K_p⁻¹ w``, ``K_p = (1/m_1 + 1/m_2) I + Σ (s_i/J_i)
       (ẑ × r_i)(ẑ × h_i)ᵀ``; the total impulse is ``P = (1 + k) P_c``.
    4. Compare the direction of ``P`` with ``e`` and correct ``e`` until they
       agree (``iterate=True``): first ``e ← P/|P|``, then secant steps on
       the direction mismatch (plain substitution may oscillate where the
       lever arms change fast with the direction). At a consistent direction
       the lever-arm moments equal ``r × P`` exactly, so it solves the full
       impact of :func:`impact` (``μ = ∞``) for the same impact point: it is
       unique, the direction of ``K⁻¹ w``. Where the iteration does not reach
       it in ``max_iterations`` steps (near a pole of ``p`` or ``q``, where
       the line of action runs nearly along an axis; or where ``K_p`` is
       singular at it, e.g. both axes along ``w``: every assumption then gives
       the pure translation ``P = w/(1/m_1 + 1/m_2)``, whose line runs along
       the axes), that direction is checked in the lever-arm system directly
       (``fallback``): ``P = K_p⁻¹ w``, or where that fails the impulse along
       it that satisfies the lever-arm equations. The paper's lever arm does
       not exist only where ``K⁻¹ w`` runs parallel to an axis (to 1e-12 rad)
       with ``C`` off it (the line never crosses the axis): there the
       procedure has no consistent direction (``NoSolutionError``).

    With ``iterate=False`` the first assumption is kept (the paper's printed
    calculation); the mismatch then shows in ``direction_error`` and in the
    vehicles' ``angular_momentum_residual``. Not blocked for speed: it is a
    hand-calculation method, vectorised over samples all the same.

    Parameters
    ----------
    body1, body2
        As in :func:`impact` (``body2`` may be a fixed obstacle).
    impact_point
        ``C``, m, ``(2,)`` or ``(N, 2)``.
    assumed_direction
        Initial direction of the impulse on vehicle 2, rad counter-clockwise
        from x, or ``"through_cg2"`` (from ``C`` to vehicle 2's c.g.),
        ``"through_cg1"`` (from vehicle 1's c.g. through ``C``) or
        ``"relative_velocity"`` (along ``v_C1 − v_C2``, the direction of the
        force at first contact, §9).
    restitution
        ``k`` in [0, 1]; the paper uses 0.
    iterate
        Iterate the direction until consistent (default) or keep the first.
    tolerance
        Convergence tolerance on the direction, rad (> 0).
    max_iterations
        Maximum number of direction updates before the fallback (>= 1).
    contact_plane_angle
        Optional direction of the contact plane's tangent, rad: the frame in
        which the result's normal and tangential impulses and energies are
        reported (it does not enter the paper's calculation). Default: the
        normal is the assumed impulse direction.

    Returns
    -------
    PaperImpact

    Raises
    ------
    InputError
        As :func:`impact`; an unknown ``assumed_direction`` keyword.
    NoSolutionError
        The bodies do not approach along the assumed direction, or the
        lever-arm system is singular (``iterate=False``); the bodies have no
        relative velocity at ``C``; or (``iterate=True``) no direction is
        consistent: the full-impact direction runs parallel to a vehicle's
        axis with ``C`` off it (``check == "lever_arm"``; use :func:`impact`).
        ``mask`` marks the samples.
    ConvergenceError
        The direction did not converge within ``max_iterations`` and the
        fallback failed (not expected where a consistent direction exists).
    """
    _check_pair(body1, body2)
    c = _vector(impact_point, "impact_point")
    k = check_in_range(restitution, "restitution", 0.0, 1.0)
    tol = float(check_positive(tolerance, "tolerance", "rad"))
    if int(max_iterations) < 1:
        raise InputError("max_iterations", max_iterations, ">= 1")
    cx, cy = c[..., 0], c[..., 1]
    fixed2 = body2.is_fixed
    b1 = _components(body1, cx, cy)
    b2 = _components(body2, cx, cy)
    kin = _kinematics(b1, b2, cx, cy)
    if isinstance(assumed_direction, str):
        choices = {
            "through_cg2": (-kin.r2x, -kin.r2y),
            "through_cg1": (kin.r1x, kin.r1y),
            "relative_velocity": (kin.wx, kin.wy),
        }
        if assumed_direction not in choices or (fixed2 and assumed_direction == "through_cg2"):
            raise InputError(
                "assumed_direction",
                repr(assumed_direction),
                "an angle in rad or 'through_cg2' (not for an obstacle), 'through_cg1', "
                "'relative_velocity'",
            )
        ex, ey = choices[assumed_direction]
        length = _norm(ex, ey)
        if np.any(length == 0):
            raise InputError(
                "assumed_direction",
                repr(assumed_direction),
                reason="is undefined here (zero-length vector); give an angle",
            )
        ex, ey = ex / length, ey / length
    else:
        ang = check_finite(assumed_direction, "assumed_direction")
        ex, ey = np.cos(ang), np.sin(ang)

    ims = 1.0 / b1.m + 1.0 / b2.m
    h1x, h1y = np.cos(b1.heading), np.sin(b1.heading)
    h2x, h2y = np.cos(b2.heading), np.sin(b2.heading)

    def step(ex: Any, ey: Any, strict: bool) -> tuple[Any, ...]:
        s1 = _axis_lever_arm(kin.r1x, kin.r1y, b1.heading, ex, ey)[0]
        a1 = s1 / b1.J
        # K_p = ims I + Σ (s_i/J_i) (ẑ×r_i)(ẑ×h_i)ᵀ with ẑ×v = (−v_y, v_x).
        k11 = ims + a1 * kin.r1y * h1y
        k12 = -a1 * kin.r1y * h1x
        k21 = -a1 * kin.r1x * h1y
        k22 = ims + a1 * kin.r1x * h1x
        if fixed2:
            s2 = 0.0 * s1
        else:
            s2 = _axis_lever_arm(kin.r2x, kin.r2y, b2.heading, ex, ey)[0]
            a2 = s2 / b2.J
            k11 = k11 + a2 * kin.r2y * h2y
            k12 = k12 - a2 * kin.r2y * h2x
            k21 = k21 - a2 * kin.r2x * h2y
            k22 = k22 + a2 * kin.r2x * h2x
        det = k11 * k22 - k12 * k21
        singular = np.asarray(~(np.abs(det) > 1e-12 * ims * ims))
        if np.any(singular) and not strict:
            # While searching: a pole of P (treated as such by the consistency test).
            det = np.where(singular, np.where(det < 0, -1e-12, 1e-12) * ims * ims, det)
        elif np.any(singular):
            raise NoSolutionError(
                "the lever-arm system of the assumed impulse direction is singular"
                f"{_index_text(singular, 0)}; assume another direction",
                mask=singular,
                check="singular",
                field="impulse_direction",
            )
        pcx = (k22 * kin.wx - k12 * kin.wy) / det
        pcy = (k11 * kin.wy - k21 * kin.wx) / det
        # Yaw impulses of +P_c about each c.g. in the lever-arm model: s (h × P_c).
        m1c = s1 * (h1x * pcy - h1y * pcx)
        m2c = s2 * (h2x * pcy - h2y * pcx)
        return pcx, pcy, s1, s2, m1c, m2c

    def consistent(pcx: Any, pcy: Any, m1c: Any, m2c: Any, mismatch: Any) -> Any:
        # Converged: direction agrees and the lever-arm moments are r × P (to 1e-9 m
        # of moment arm); near a direction parallel to an axis (p or q → ∞) the
        # first can hold without the second. A zero P (no relative velocity) is not.
        with np.errstate(divide="ignore", invalid="ignore"):
            length = _norm(pcx, pcy)
            d1 = np.abs(m1c - (kin.r1x * pcy - kin.r1y * pcx)) / length
            ok = (np.abs(mismatch) <= tol) & (d1 <= 1e-9 * (1.0 + _norm(kin.r1x, kin.r1y)))
            if not fixed2:
                d2 = np.abs(m2c - (kin.r2x * pcy - kin.r2y * pcx)) / length
                ok = ok & (d2 <= 1e-9 * (1.0 + _norm(kin.r2x, kin.r2y)))
        return ok

    def evaluate(phi: Any, strict: bool = False) -> tuple[Any, Any, tuple[Any, ...]]:
        out = step(np.cos(phi), np.sin(phi), strict)
        mismatch = _wrap(np.arctan2(out[1], out[0]) - phi)
        return mismatch, consistent(out[0], out[1], out[4], out[5], mismatch), out

    def evaluate_along(phi: Any) -> tuple[Any, Any, tuple[Any, ...]]:
        # The paper's equations solved for an impulse along e itself, P = λe: its
        # lever-arm yaw impulses are λ s_i (h_i × e), so the velocity change of C is
        # λ g with g = K_p e = ims e + Σ (s_i (h_i × e)/J_i) (ẑ × r_i) (= K e); λ fits
        # λ g = w, accepted where the fit is exact (g ∥ w to the tolerance). Where K_p
        # is regular that is the one solution K_p⁻¹ w; where it is singular (e.g. both
        # axes along w: every assumed direction then gives the pure translation
        # P = w/ims, which never agrees with it) the one consistent solution of many.
        ex, ey = np.cos(phi), np.sin(phi)
        s1, c1 = _axis_lever_arm(kin.r1x, kin.r1y, b1.heading, ex, ey)
        u1 = s1 * c1 / b1.J
        gx = ims * ex - u1 * kin.r1y
        gy = ims * ey + u1 * kin.r1x
        if fixed2:
            s2 = c2 = 0.0 * s1
        else:
            s2, c2 = _axis_lever_arm(kin.r2x, kin.r2y, b2.heading, ex, ey)
            u2 = s2 * c2 / b2.J
            gx = gx - u2 * kin.r2y
            gy = gy + u2 * kin.r2x
        with np.errstate(divide="ignore", invalid="ignore"):
            gg = gx * gx + gy * gy
            lam = (gx * kin.wx + gy * kin.wy) / gg
            residual = np.abs(gx * kin.wy - gy * kin.wx) / (np.sqrt(gg) * _norm(kin.wx, kin.wy))
        pcx, pcy = lam * ex, lam * ey
        out = (pcx, pcy, s1, s2, s1 * (lam * c1), s2 * (lam * c2))
        mismatch = _wrap(np.arctan2(pcy, pcx) - phi)
        done = consistent(pcx, pcy, out[4], out[5], mismatch) & (residual <= tol)
        return mismatch, done, out

    phi = np.arctan2(ey, ex)
    mismatch, done, out = evaluate(phi, strict=not iterate)
    phi = np.broadcast_to(phi, np.shape(mismatch)).copy()
    fallback = np.zeros(np.shape(mismatch), dtype=bool)
    n_iter = 0
    if iterate and not np.all(done):
        phi, mismatch, done, out, n_iter = _iterate_direction(
            evaluate, phi, mismatch, tol, int(max_iterations)
        )
        if not np.all(done):
            # The consistent direction is unique: that of the full impact K⁻¹w (at it
            # the lever-arm moments are r × P). Check it in the lever-arm system.
            fallback = ~np.asarray(done)
            phi = np.where(done, phi, _full_impact_direction(b1, b2, kin))
            mismatch, done, out = evaluate(phi)
            n_iter += 1
        if not np.all(done):
            # There K_p may be singular (P = K_p⁻¹ w is 0/0) or ill-conditioned:
            # solve the paper's equations for the impulse along that direction.
            mis_a, done_a, out_a = evaluate_along(phi)
            take = fallback & ~np.asarray(done) & done_a
            if np.any(take):
                mismatch = np.where(take, mis_a, mismatch)
                out = tuple(np.where(take, a, b) for a, b in zip(out_a, out, strict=True))
                done = np.asarray(done) | take
        if not np.all(done):
            _raise_no_consistent_direction(b1, b2, kin, phi, ~np.asarray(done), mismatch)
    pcx, pcy, s1, s2, m1c, m2c = out
    ex, ey = np.cos(phi), np.sin(phi)
    # Report in the contact plane's frame, or in one whose normal is the assumed direction.
    if contact_plane_angle is None:
        nx, ny = ex, ey
    else:
        theta = check_finite(contact_plane_angle, "contact_plane_angle")
        nx, ny = _normal(b1, b2, kin, theta)
    tx, ty = -ny, nx
    if contact_plane_angle is not None:
        _require_approach(kin.wx * nx + kin.wy * ny)
    pnc = pcx * nx + pcy * ny
    ptc = pcx * tx + pcy * ty
    f = 1.0 + k
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = ptc / pnc
    shape = _block_shape(
        *_body_arrays("a_", b1).values(), *_body_arrays("b_", b2).values(), cx, cy, pcx, k
    )
    full = _outputs(
        b1, b2, cx, cy, nx, ny, f * pnc, f * ptc, f, ratio,
        np.zeros(np.shape(pnc), dtype=bool), moments=(f * m1c, f * m2c),
    )  # fmt: skip
    res = _build(full, fixed2, k, np.asarray(np.inf), shape, body1, body2, c)
    direction_out = np.arctan2(pcy, pcx)
    assumed = np.arctan2(ey, ex)
    derr = _wrap(direction_out - assumed)
    bshape = res.closing_speed.shape
    return PaperImpact(
        impact=res,
        assumed_direction=np.broadcast_to(assumed, bshape),
        impulse_direction=np.broadcast_to(direction_out, bshape),
        direction_error=np.broadcast_to(derr, bshape),
        lever_arm1=np.broadcast_to(s1, bshape),
        lever_arm2=np.broadcast_to(s2, bshape),
        iterations=n_iter,
        converged=np.broadcast_to(consistent(pcx, pcy, m1c, m2c, derr), bshape),
        fallback=np.broadcast_to(fallback, bshape),
    )
