"""The planar impulse model, one sample at a time: written once, run two ways.

Every formula of :func:`crashrecon.core.planar.impact` and
:func:`~crashrecon.core.planar.impact_velocities` (the model and its signs are
in :mod:`crashrecon.core.planar`) is a plain Python function of floats here,
using :mod:`math` only:

- :func:`impulse`: the contact frame, the inverse effective mass ``K``, the
  critical impulse limited by friction (or a given impulse ratio) and the
  per-sample checks, as a status code (:data:`CHECKS`) and the offending value;
- :func:`velocities`: the outputs IMPC computes (velocities, yaw rates, ΔV
  magnitudes, impulse, energy loss);
- :func:`outputs`: every output of :class:`~crashrecon.core.planar.PlanarImpact`
  (PDOF, energy split, state at maximum compression, momentum residuals ...),
  also from the paper's lever-arm moments (:mod:`crashrecon.core.planar_paper`).

A single impact (scalar inputs) calls these functions directly, so that a
plain solve imports no compiler and starts no JIT. Arrays go through
:mod:`crashrecon.core._planar_jit`, which compiles the *same* functions with
numba (``cache=True``) together with the loops below that run them per
sample over 1-D arrays: one copy of the physics, two ways to run it. This
module must not import numba or numpy.

Results are tuples of floats in the order of :data:`VELOCITY_FIELDS` and
:data:`FULL_FIELDS` (a vector as two consecutive entries ``x, y``); the last
entries of :func:`outputs` are ``sliding`` and the two PDOF clock hours
(whole numbers as floats), stored as bool and int64 arrays by the loops.
"""

from __future__ import annotations

import math

#: Status codes of :func:`impulse`, in the order the checks are made (0 = solved).
CHECKS = ("", "contact_plane", "approach", "tension", "ratio_tension", "energy")

_TWO_PI = 2.0 * math.pi
_DEG = 180.0 / math.pi
_INF = math.inf
#: What :func:`_vehicle` returns for an obstacle (nothing).
_NO_VEHICLE = (math.nan,) * 25

#: (name, is_vector) of :func:`velocities`' results; vehicle 2's last (absent for an obstacle).
VELOCITY_FIELDS = (
    ("impulse", True),
    ("energy_loss", False),
    ("velocity1_after", True),
    ("yaw_rate1_after", False),
    ("delta_v1_magnitude", False),
    ("velocity2_after", True),
    ("yaw_rate2_after", False),
    ("delta_v2_magnitude", False),
)
#: Floats :func:`velocities` returns, and how many of them against an obstacle.
VELOCITY_SIZE = 11
VELOCITY_SIZE_FIXED = 7

_SYSTEM = (
    ("normal", True),
    ("tangent", True),
    ("impulse", True),
    ("impulse_magnitude", False),
    ("normal_impulse", False),
    ("tangential_impulse", False),
    ("compression_impulse", True),
    ("impulse_ratio", False),
    ("critical_impulse_ratio", False),
    ("closing_speed", False),
    ("relative_velocity_before", True),
    ("relative_velocity_at_max_compression", True),
    ("relative_velocity_after", True),
    ("energy_before", False),
    ("energy_at_max_compression", False),
    ("energy_after", False),
    ("energy_loss", False),
    ("energy_loss_normal", False),
    ("energy_loss_tangential", False),
    ("energy_loss_at_max_compression", False),
    ("linear_momentum_residual", True),
    ("angular_momentum_residual", False),
)
_VEHICLE = (
    ("velocity_after", True),
    ("velocity_at_max_compression", True),
    ("speed_before", False),
    ("speed_after", False),
    ("yaw_rate_after", False),
    ("yaw_rate_at_max_compression", False),
    ("delta_v", True),
    ("delta_v_magnitude", False),
    ("delta_yaw_rate", False),
    ("moment_arm", False),
    ("pdof", False),
    ("pdof_deg", False),
    ("kinetic_energy_before", False),
    ("kinetic_energy_after", False),
    ("linear_momentum_residual", True),
    ("angular_momentum_residual", False),
)
#: (name, is_vector) of :func:`outputs`' float results: the system's, vehicle 1's
#: (with its impulse), vehicle 2's (its impulse is the system's); then come
#: ``sliding``, ``1.pdof_clock`` and ``2.pdof_clock``.
FULL_FIELDS = (
    *_SYSTEM,
    ("1.impulse", True),
    *(("1." + n, v) for n, v in _VEHICLE),
    *(("2." + n, v) for n, v in _VEHICLE),
)


def _size(fields: tuple[tuple[str, bool], ...]) -> int:
    return sum(2 if v else 1 for _, v in fields)


#: Floats of :func:`outputs` before the three whole-number entries, all and without vehicle 2.
FULL_SIZE = _size(FULL_FIELDS)
FULL_SIZE_FIXED = FULL_SIZE - _size(_VEHICLE)


def _div(a: float, b: float) -> float:
    """``a/b`` with IEEE semantics (±inf, NaN) where ``b`` is 0, as numpy divides."""
    if b != 0:
        return a / b
    if a != a or a == 0:
        return math.nan
    return math.copysign(_INF, a) * math.copysign(1.0, b)


def impulse(
    m1: float, J1: float, x1: float, y1: float, vx1: float, vy1: float, w1: float,
    m2: float, J2: float, x2: float, y2: float, vx2: float, vy2: float, w2: float,
    cx: float, cy: float, theta: float, k: float, mu: float, rho: float, ratio: float,
    fixed2: bool, mode: int, energy: bool,
) -> tuple[float, ...]:  # fmt: skip
    """Impulse on vehicle 2 in the contact frame, and the checks of one sample (SI).

    ``mode`` 0: the restitution model's critical impulse limited by friction;
    1: the impulse ratio ``ratio`` itself; 2: the fraction ``ratio`` of the
    critical ratio. ``rho = (1 + e_t)/(1 + k)`` (Brach; 1 for Kudlich–Slibar);
    ``energy``: refuse an impulse that creates kinetic energy.

    Returns ``(status, value, nx, ny, wn, wt, knn, knt, ktt, pn, pt, mu0,
    sliding)``; ``status`` indexes :data:`CHECKS` (0 = solved) and ``value``
    is the offending number of a failed check (the contact-plane angle, rad;
    the closing speed; the normal impulse; the impulse ratio; the energy).
    """
    nan = math.nan
    # Material-point velocity at C: v + ω ẑ×r with ẑ×r = (−r_y, r_x).
    r1x = cx - x1
    r1y = cy - y1
    if fixed2:
        r2x = 0.0
        r2y = 0.0
        vc2x = vx2
        vc2y = vy2
        dx = r1x
        dy = r1y
    else:
        r2x = cx - x2
        r2y = cy - y2
        vc2x = vx2 - w2 * r2y
        vc2y = vy2 + w2 * r2x
        dx = x2 - x1
        dy = y2 - y1
    wx = (vx1 - w1 * r1y) - vc2x
    wy = (vy1 + w1 * r1x) - vc2y
    # Unit normal of the plane whose tangent points at θ, oriented from 1 to 2.
    nx0 = -math.sin(theta)
    ny0 = math.cos(theta)
    side = nx0 * dx + ny0 * dy
    if abs(side) <= 1e-9 * math.sqrt(dx * dx + dy * dy):
        return (1.0, theta, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0.0)
    sgn = 1.0 if side > 0 else -1.0
    nx = sgn * nx0
    ny = sgn * ny0
    tx = -ny
    ty = nx
    wn = wx * nx + wy * ny
    wt = wx * tx + wy * ty
    if not wn > 0:
        return (2.0, wn, nx, ny, wn, wt, nan, nan, nan, nan, nan, nan, 0.0)
    # Inverse effective mass K at C in the (n, t) frame.
    r1n = r1x * nx + r1y * ny
    r1t = r1x * tx + r1y * ty
    ims = 1.0 / m1 + 1.0 / m2
    iJ1 = 1.0 / J1
    knn = ims + iJ1 * (r1t * r1t)
    knt = -iJ1 * (r1n * r1t)
    ktt = ims + iJ1 * (r1n * r1n)
    if not fixed2:
        r2n = r2x * nx + r2y * ny
        r2t = r2x * tx + r2y * ty
        iJ2 = 1.0 / J2
        knn = knn + iJ2 * (r2t * r2t)
        knt = knt - iJ2 * (r2n * r2t)
        ktt = ktt + iJ2 * (r2n * r2n)
    det = knn * ktt - knt * knt
    # Critical impulse over (1 + k): K⁻¹ (w_n, ρ w_t); the full impact P_c = K⁻¹ w for ρ = 1.
    wt_c = rho * wt
    pnf = (ktt * wn - knt * wt_c) / det
    ptf = (knn * wt_c - knt * wn) / det
    stick_possible = pnf > 0.0
    mu0 = ptf / pnf if stick_possible else math.copysign(_INF, wt)
    if mode != 1 and not stick_possible and mu == _INF:
        return (3.0, pnf, nx, ny, wn, wt, knn, knt, ktt, nan, nan, mu0, 0.0)
    if mode != 0:
        # A given ratio, or a fraction of the critical one (infinite in the slip's
        # direction where sticking is impossible; 0 × an infinite ratio is 0).
        if mode == 1:
            target = ratio
        elif stick_possible:
            target = ratio * mu0
        else:
            target = (1.0 if ratio > 0 else 0.0) * mu0
        if math.isnan(target):
            target = 0.0
        mup = target if target > -mu else -mu
        mup = mup if mup < mu else mu
        sliding = abs(target) > mu
        denom = knn + knt * mup
        if not denom > 0:
            return (4.0, mup, nx, ny, wn, wt, knn, knt, ktt, nan, nan, mu0, 0.0)
        pnc = wn / denom
        ptc = mup * pnc
    else:
        sliding = abs(mu0) > mu or not stick_possible
        if sliding:
            # Friction saturates in the direction the sticking impulse would need.
            if stick_possible:
                mup = mu0 if mu0 > -mu else -mu
                mup = mup if mup < mu else mu
            else:
                mup = mu * (0.0 if wt == 0 else math.copysign(1.0, wt))
            pnc = _div(wn, knn + knt * mup)
            ptc = mup * pnc
        else:
            pnc = pnf
            ptc = ptf
    f = 1.0 + k
    pn = f * pnc
    pt = f * ptc
    if energy:
        wn2 = 2.0 * wn - (knn * pn + knt * pt)
        wt2 = 2.0 * wt - (knt * pn + ktt * pt)
        loss = 0.5 * (pn * wn2 + pt * wt2)
        if loss < -1e-9 * (abs(pn) * abs(wn) + abs(pt) * abs(wt)):
            return (5.0, loss, nx, ny, wn, wt, knn, knt, ktt, pn, pt, mu0, 0.0)
    return (0.0, 0.0, nx, ny, wn, wt, knn, knt, ktt, pn, pt, mu0, 1.0 if sliding else 0.0)


def velocities(
    m1: float, J1: float, x1: float, y1: float, vx1: float, vy1: float, w1: float,
    m2: float, J2: float, x2: float, y2: float, vx2: float, vy2: float, w2: float,
    cx: float, cy: float, fixed2: bool,
    nx: float, ny: float, wn: float, wt: float, knn: float, knt: float, ktt: float,
    pn: float, pt: float,
) -> tuple[float, ...]:  # fmt: skip
    """The outputs IMPC computes, in the order of :data:`VELOCITY_FIELDS` (SI)."""
    px = pn * nx - pt * ny
    py = pn * ny + pt * nx
    pmag = math.sqrt(px * px + py * py)
    im1 = 1.0 / m1
    r1x = cx - x1
    r1y = cy - y1
    # Energy P·(w + w')/2 with w' = w − K P in the contact frame.
    wn2 = 2.0 * wn - (knn * pn + knt * pt)
    wt2 = 2.0 * wt - (knt * pn + ktt * pt)
    loss = 0.5 * (pn * wn2 + pt * wt2)
    v1x = vx1 - px * im1
    v1y = vy1 - py * im1
    w1a = w1 - (r1x * py - r1y * px) / J1
    dv1 = pmag * im1
    if fixed2:
        return (px, py, loss, v1x, v1y, w1a, dv1, 0.0, 0.0, 0.0, 0.0)
    im2 = 1.0 / m2
    r2x = cx - x2
    r2y = cy - y2
    return (
        px, py, loss, v1x, v1y, w1a, dv1,
        vx2 + px * im2, vy2 + py * im2, w2 + (r2x * py - r2y * px) / J2, pmag * im2,
    )  # fmt: skip


def _pdof(fx: float, fy: float) -> float:
    """PDOF in [0, 2π) from the impulse ``f`` in the vehicle frame (see :func:`_vehicle`)."""
    # ccw angle φ of f; −f points at φ + π, clockwise from the front that is π − φ.
    pdof = math.pi - math.atan2(fy, fx)
    return pdof - _TWO_PI if pdof >= _TWO_PI else pdof  # φ = −π from a signed zero


def _clock(deg: float) -> float:
    """SAE J224 clock hour of a PDOF in [0, 360) degrees (hour 0 is 12)."""
    hour = float(int((deg + 15.0) * (1.0 / 30.0)))
    return 12.0 if hour == 0.0 else hour


def _vehicle(
    m: float, J: float, heading: float, vx: float, vy: float, w: float,
    qx: float, qy: float, rx: float, ry: float, finv: float, pinv: float,
    has_moment: bool, moment: float,
) -> tuple[float, ...]:  # fmt: skip
    """One vehicle's outputs; ``q`` is the impulse it receives, ``r`` = C − its c.g.

    ``moment`` overrides its yaw impulse where ``has_moment`` (the paper's
    lever-arm model). Returns the :data:`_VEHICLE` outputs, then ``m Δv_x,
    m Δv_y, J Δω, ω'`` for the system sums and the PDOF clock hour.
    """
    true_mz = rx * qy - ry * qx
    mz = moment if has_moment else true_mz
    im = 1.0 / m
    dvx = qx * im
    dvy = qy * im
    dw = mz * (1.0 / J)
    vax = vx + dvx
    vay = vy + dvy
    wa = w + dw
    mdvx = m * (vax - vx)
    mdvy = m * (vay - vy)
    jdw = J * (wa - w)
    # Vehicle frame (x forward, y left); PDOF is where the impulse comes from,
    # clockwise from the front: atan2(f_y, −f_x).
    ch = math.cos(heading)
    sh = math.sin(heading)
    pdof = _pdof(ch * qx + sh * qy, ch * qy - sh * qx)
    pdof_deg = pdof * _DEG
    ke_b = 0.5 * (m * (vx * vx + vy * vy) + J * (w * w))
    ke_a = 0.5 * (m * (vax * vax + vay * vay) + J * (wa * wa))
    return (
        vax, vay, vx + dvx * finv, vy + dvy * finv,
        math.sqrt(vx * vx + vy * vy), math.sqrt(vax * vax + vay * vay),
        wa, w + dw * finv,
        dvx, dvy, math.sqrt(dvx * dvx + dvy * dvy), dw,
        true_mz * pinv, pdof, pdof_deg, ke_b, ke_a,
        mdvx - qx, mdvy - qy, jdw - true_mz,
        mdvx, mdvy, jdw, wa, _clock(pdof_deg),
    )  # fmt: skip


def outputs(
    m1: float, J1: float, x1: float, y1: float, h1: float, vx1: float, vy1: float, w1: float,
    m2: float, J2: float, x2: float, y2: float, h2: float, vx2: float, vy2: float, w2: float,
    cx: float, cy: float, fixed2: bool,
    nx: float, ny: float, pn: float, pt: float, f: float, mu0: float, sliding: float,
    has_moments: bool, moment1: float, moment2: float,
) -> tuple[float, ...]:  # fmt: skip
    """Every output of one sample from the total impulse ``(P_n, P_t)`` on vehicle 2 (SI).

    ``f`` is ``1 + k``; ``mu0`` the critical impulse ratio; ``moment1``,
    ``moment2`` (where ``has_moments``) the yaw impulses on the vehicles of the
    paper's lever-arm model instead of ``r × P``. Returns the
    :data:`FULL_FIELDS` floats, then ``sliding`` and the two clock hours.
    """
    tx = -ny
    ty = nx
    r1x = cx - x1
    r1y = cy - y1
    px = pn * nx + pt * tx
    py = pn * ny + pt * ty
    pmag = math.sqrt(px * px + py * py)
    pinv = _div(1.0, pmag)
    finv = 1.0 / f
    q1x = -px
    q1y = -py
    a = _vehicle(m1, J1, h1, vx1, vy1, w1, q1x, q1y, r1x, r1y, finv, pinv, has_moments, -moment1)
    # Relative velocity before and after the impact at C, from the bodies' velocities.
    wa1 = a[6]
    wax = a[0] - wa1 * r1y
    way = a[1] + wa1 * r1x
    ang = a[22] + (x1 * a[21] - y1 * a[20])
    wx1 = vx1 - w1 * r1y
    wy1 = vy1 + w1 * r1x
    if fixed2:
        wx = wx1 - vx2
        wy = wy1 - vy2
        wax = wax - vx2
        way = way - vy2
        e_before = a[15]
        e_after = a[16]
        lin_x = a[20] + px
        lin_y = a[21] + py
        ang = ang + (cx * py - cy * px)
        b = _NO_VEHICLE
    else:
        r2x = cx - x2
        r2y = cy - y2
        b = _vehicle(m2, J2, h2, vx2, vy2, w2, px, py, r2x, r2y, finv, pinv, has_moments, moment2)
        wx = wx1 - (vx2 - w2 * r2y)
        wy = wy1 - (vy2 + w2 * r2x)
        wa2 = b[6]
        wax = wax - (b[0] - wa2 * r2y)
        way = way - (b[1] + wa2 * r2x)
        e_before = a[15] + b[15]
        e_after = a[16] + b[16]
        lin_x = a[20] + b[20]
        lin_y = a[21] + b[21]
        ang = (ang + b[22]) + (x2 * b[21] - y2 * b[20])
    wn = wx * nx + wy * ny
    wt = wx * tx + wy * ty
    e_n = 0.5 * pn * (wn + (wax * nx + way * ny))
    e_t = 0.5 * pt * (wt + (wax * tx + way * ty))
    # The state at maximum compression lies at the fraction 1/(1 + k) of the impulse.
    wcx = wx + (wax - wx) * finv
    wcy = wy + (way - wy) * finv
    loss_c = 0.5 * finv * (px * (wx + wcx) + py * (wy + wcy))
    # Lever-arm moments ≠ r × P: the impulse work at C is not the energy change.
    loss = e_before - e_after if has_moments and not fixed2 else e_n + e_t
    ratio = _div(pt, pn)
    return (
        nx, ny, tx, ty, px, py, pmag, pn, pt, px * finv, py * finv, ratio, mu0, wn,
        wx, wy, wcx, wcy, wax, way,
        e_before, e_before - loss_c, e_after, loss, e_n, e_t, loss_c,
        lin_x, lin_y, ang,
        q1x, q1y,
        a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8], a[9], a[10], a[11], a[12],
        a[13], a[14], a[15], a[16], a[17], a[18], a[19],
        b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12],
        b[13], b[14], b[15], b[16], b[17], b[18], b[19],
        sliding, a[24], b[24],
    )  # fmt: skip


# --------------------------------------------------------------------------- loops
# Run by :mod:`crashrecon.core._planar_jit` compiled, with the functions above
# compiled too. Inputs are 1-D float arrays of any strides (a broadcast number
# has stride 0), samples ``lo:hi``; a sample whose check fails gets its status
# and no outputs. Each returns the number of failed samples.


def velocities_loop(
    m1, J1, x1, y1, vx1, vy1, w1, m2, J2, x2, y2, vx2, vy2, w2,
    cx, cy, theta, k, mu, rho, ratio, fixed2, mode, energy, lo, hi, out, sliding, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    nrows = VELOCITY_SIZE_FIXED if fixed2 else VELOCITY_SIZE
    failed = 0
    for i in range(lo, hi):
        s = impulse(
            m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
            m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], theta[i], k[i], mu[i], rho[i], ratio[i], fixed2, mode, energy,
        )  # fmt: skip
        status[i] = s[0]
        if s[0] != 0.0:
            failed += 1
            continue
        r = velocities(
            m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
            m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], fixed2, s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10],
        )  # fmt: skip
        for j in range(nrows):
            out[j, i] = r[j]
        sliding[i] = s[12] != 0.0
    return failed


def full_loop(
    m1, J1, x1, y1, h1, vx1, vy1, w1, m2, J2, x2, y2, h2, vx2, vy2, w2,
    cx, cy, theta, k, mu, rho, ratio, fixed2, mode, energy, lo, hi,
    out, sliding, clock1, clock2, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    nrows = FULL_SIZE_FIXED if fixed2 else FULL_SIZE
    failed = 0
    for i in range(lo, hi):
        s = impulse(
            m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
            m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], theta[i], k[i], mu[i], rho[i], ratio[i], fixed2, mode, energy,
        )  # fmt: skip
        status[i] = s[0]
        if s[0] != 0.0:
            failed += 1
            continue
        r = outputs(
            m1[i], J1[i], x1[i], y1[i], h1[i], vx1[i], vy1[i], w1[i],
            m2[i], J2[i], x2[i], y2[i], h2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], fixed2, s[2], s[3], s[9], s[10], 1.0 + k[i], s[11], s[12],
            False, 0.0, 0.0,
        )  # fmt: skip
        for j in range(nrows):
            out[j, i] = r[j]
        sliding[i] = r[FULL_SIZE] != 0.0
        clock1[i] = r[FULL_SIZE + 1]
        if not fixed2:
            clock2[i] = r[FULL_SIZE + 2]
    return failed


def outputs_loop(
    m1, J1, x1, y1, h1, vx1, vy1, w1, m2, J2, x2, y2, h2, vx2, vy2, w2,
    cx, cy, fixed2, nx, ny, pn, pt, f, mu0, sliding_in, has_moments, moment1, moment2,
    out, sliding, clock1, clock2,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`outputs` per sample from a given impulse (the paper's procedure)."""
    nrows = FULL_SIZE_FIXED if fixed2 else FULL_SIZE
    for i in range(out.shape[1]):
        r = outputs(
            m1[i], J1[i], x1[i], y1[i], h1[i], vx1[i], vy1[i], w1[i],
            m2[i], J2[i], x2[i], y2[i], h2[i], vx2[i], vy2[i], w2[i],
            cx[i], cy[i], fixed2, nx[i], ny[i], pn[i], pt[i], f[i], mu0[i], sliding_in[i],
            has_moments, moment1[i], moment2[i],
        )  # fmt: skip
        for j in range(nrows):
            out[j, i] = r[j]
        sliding[i] = r[FULL_SIZE] != 0.0
        clock1[i] = r[FULL_SIZE + 1]
        if not fixed2:
            clock2[i] = r[FULL_SIZE + 2]
    return 0
