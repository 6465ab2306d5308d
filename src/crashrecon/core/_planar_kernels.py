"""The planar impulse model, one sample at a time: written once, run two ways.

Every formula of :func:`crashrecon.core.planar.impact` and
:func:`~crashrecon.core.planar.impact_velocities` (the model and its signs are
in :mod:`crashrecon.core.planar`) is a plain Python function of floats here,
using :mod:`math` only:

- :func:`contact_velocity`, :func:`contact_normal`, :func:`inverse_mass`: the
  lever arms and relative velocity at the impact point, the contact plane's
  normal and ``K`` in any frame; plain arithmetic, so the paper's procedure
  (:mod:`crashrecon.core.planar_paper`) runs them on numpy arrays as well;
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

:func:`velocities` and :func:`outputs` write their results into a sequence
``o`` (a list for one sample, a column of a cache-resident scratch array in
the compiled loops) in the order of :data:`VELOCITY_FIELDS` and
:data:`FULL_FIELDS` (a vector as two consecutive entries ``x, y``); after the
floats of :func:`outputs` come ``sliding`` and the two PDOF clock hours
(whole numbers as floats), stored as bool and int64 arrays by the loops.
"""

from __future__ import annotations

import math
from typing import Any

#: Status codes of :func:`impulse`, in the order the checks are made (0 = solved).
CHECKS = ("", "contact_plane", "approach", "tension", "ratio_tension", "energy")

_TWO_PI = 2.0 * math.pi
_DEG = 180.0 / math.pi
_INF = math.inf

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
#: Floats :func:`velocities` writes, and how many of them against an obstacle.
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
#: Where vehicle 1's and vehicle 2's outputs start among them.
_V1 = _size(_SYSTEM) + 2
_V2 = FULL_SIZE_FIXED


def _div(a: float, b: float) -> float:
    """``a/b`` with IEEE semantics (±inf, NaN) where ``b`` is 0, as numpy divides."""
    if b != 0:
        return a / b
    if a != a or a == 0:
        return math.nan
    return math.copysign(_INF, a) * math.copysign(1.0, b)


# The three functions below are plain arithmetic without a branch on a sample's
# values, so they also run on numpy arrays as they are: the paper's procedure
# (crashrecon.core.planar_paper) evaluates them on whole arrays.


def contact_velocity(
    x1: Any, y1: Any, vx1: Any, vy1: Any, w1: Any,
    x2: Any, y2: Any, vx2: Any, vy2: Any, w2: Any,
    cx: Any, cy: Any, fixed2: bool,
) -> tuple[Any, Any, Any, Any, Any, Any]:  # fmt: skip
    """Lever arms ``r_i = C − x_i`` and relative velocity ``w = v_C1 − v_C2`` at ``C`` (SI).

    The material point of vehicle i at ``C`` moves at ``v_i + ω_i ẑ × r_i`` with
    ``ẑ × r = (−r_y, r_x)``. Against an obstacle ``r_2 = 0`` and ``v_C2 = v_2``.
    Returns ``(r1x, r1y, r2x, r2y, wx, wy)``.
    """
    r1x = cx - x1
    r1y = cy - y1
    if fixed2:
        r2x = 0.0
        r2y = 0.0
        vc2x = vx2
        vc2y = vy2
    else:
        r2x = cx - x2
        r2y = cy - y2
        vc2x = vx2 - w2 * r2y
        vc2y = vy2 + w2 * r2x
    wx = (vx1 - w1 * r1y) - vc2x
    wy = (vy1 + w1 * r1x) - vc2y
    return r1x, r1y, r2x, r2y, wx, wy


def contact_normal(
    x1: Any, y1: Any, x2: Any, y2: Any, r1x: Any, r1y: Any,
    sin_t: Any, cos_t: Any, fixed2: bool,
) -> tuple[Any, Any, Any]:  # fmt: skip
    """Unit normal of the contact plane whose tangent points at θ, oriented from 1 to 2.

    ``(−sin θ, cos θ)`` turned towards vehicle 2's c.g. (towards ``C`` against an
    obstacle, whose c.g. is undefined). Returns ``(nx, ny, degenerate)``:
    ``degenerate`` is true where the plane runs through both points (to 1e-9 of
    their distance), so that it does not separate the bodies.
    """
    if fixed2:
        dx = r1x
        dy = r1y
    else:
        dx = x2 - x1
        dy = y2 - y1
    nx0 = -sin_t
    ny0 = cos_t
    side = nx0 * dx + ny0 * dy
    degenerate = abs(side) <= 1e-9 * (dx * dx + dy * dy) ** 0.5
    sgn = (side > 0) * 2.0 - 1.0  # +1 where side > 0, else −1
    return sgn * nx0, sgn * ny0, degenerate


def inverse_mass(
    m1: Any, J1: Any, a1: Any, b1: Any, m2: Any, J2: Any, a2: Any, b2: Any, fixed2: bool
) -> tuple[Any, Any, Any]:
    """Inverse effective mass ``K`` at ``C`` in a right-handed frame ``(e_a, e_b)`` (1/kg).

    ``(a_i, b_i)`` are the components of the lever arm ``r_i`` along ``e_a`` and
    ``e_b``: ``K = (1/m_1 + 1/m_2) I + Σ (ẑ × r_i)(ẑ × r_i)ᵀ / J_i``, so
    ``K_aa = Σ 1/m + Σ b_i²/J_i``, ``K_ab = −Σ a_i b_i/J_i``, ``K_bb = Σ 1/m + Σ a_i²/J_i``
    (vehicle 2's terms vanish against an obstacle). Returns ``(K_aa, K_ab, K_bb)``.
    """
    ims = 1.0 / m1 + 1.0 / m2
    iJ1 = 1.0 / J1
    kaa = ims + iJ1 * (b1 * b1)
    kab = -iJ1 * (a1 * b1)
    kbb = ims + iJ1 * (a1 * a1)
    if not fixed2:
        iJ2 = 1.0 / J2
        kaa = kaa + iJ2 * (b2 * b2)
        kab = kab - iJ2 * (a2 * b2)
        kbb = kbb + iJ2 * (a2 * a2)
    return kaa, kab, kbb


def impulse(
    m1: float, J1: float, x1: float, y1: float, vx1: float, vy1: float, w1: float,
    m2: float, J2: float, x2: float, y2: float, vx2: float, vy2: float, w2: float,
    cx: float, cy: float, sin_t: float, cos_t: float, k: float, mu: float, rho: float,
    ratio: float, fixed2: bool, mode: int, energy: bool,
) -> tuple[float, ...]:  # fmt: skip
    """Impulse on vehicle 2 in the contact frame, and the checks of one sample (SI).

    ``mode`` 0: the restitution model's critical impulse limited by friction;
    1: the impulse ratio ``ratio`` itself; 2: the fraction ``ratio`` of the
    critical ratio. ``rho = (1 + e_t)/(1 + k)`` (Brach; 1 for Kudlich–Slibar);
    ``energy``: refuse an impulse that creates kinetic energy. ``sin_t``,
    ``cos_t`` are the sine and cosine of the contact-plane angle θ (computed by
    the caller, once for a run of samples with the same θ).

    Returns ``(status, value, nx, ny, wn, wt, knn, knt, ktt, pn, pt, mu0,
    sliding)``; ``status`` indexes :data:`CHECKS` (0 = solved) and ``value``
    is the offending number of a failed check (the closing speed; the normal
    impulse; the impulse ratio; the energy; 0 for the contact plane, whose
    angle the caller has).
    """
    nan = math.nan
    r1x, r1y, r2x, r2y, wx, wy = contact_velocity(
        x1, y1, vx1, vy1, w1, x2, y2, vx2, vy2, w2, cx, cy, fixed2
    )
    nx, ny, degenerate = contact_normal(x1, y1, x2, y2, r1x, r1y, sin_t, cos_t, fixed2)
    if degenerate:
        return (1.0, 0.0, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0.0)
    tx = -ny
    ty = nx
    wn = wx * nx + wy * ny
    wt = wx * tx + wy * ty
    if not wn > 0:
        return (2.0, wn, nx, ny, wn, wt, nan, nan, nan, nan, nan, nan, 0.0)
    # Inverse effective mass K at C in the (n, t) frame.
    knn, knt, ktt = inverse_mass(
        m1, J1, r1x * nx + r1y * ny, r1x * tx + r1y * ty,
        m2, J2, r2x * nx + r2y * ny, r2x * tx + r2y * ty, fixed2,
    )  # fmt: skip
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
    pn: float, pt: float, o: Any, at: int, step: int,
) -> None:  # fmt: skip
    """Write the outputs IMPC computes into ``o[at::step]`` in the order of :data:`VELOCITY_FIELDS` (SI)."""
    px = pn * nx - pt * ny
    py = pn * ny + pt * nx
    pmag = math.sqrt(px * px + py * py)
    im1 = 1.0 / m1
    # Energy P·(w + w')/2 with w' = w − K P in the contact frame.
    wn2 = 2.0 * wn - (knn * pn + knt * pt)
    wt2 = 2.0 * wt - (knt * pn + ktt * pt)
    o[at + 0 * step] = px
    o[at + 1 * step] = py
    o[at + 2 * step] = 0.5 * (pn * wn2 + pt * wt2)
    o[at + 3 * step] = vx1 - px * im1
    o[at + 4 * step] = vy1 - py * im1
    o[at + 5 * step] = w1 - ((cx - x1) * py - (cy - y1) * px) / J1
    o[at + 6 * step] = pmag * im1
    if not fixed2:
        im2 = 1.0 / m2
        o[at + 7 * step] = vx2 + px * im2
        o[at + 8 * step] = vy2 + py * im2
        o[at + 9 * step] = w2 + ((cx - x2) * py - (cy - y2) * px) / J2
        o[at + 10 * step] = pmag * im2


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
    m: float, J: float, ch: float, sh: float, vx: float, vy: float, w: float,
    qx: float, qy: float, rx: float, ry: float, finv: float, pinv: float,
    has_moment: bool, moment: float, o: Any, at: int, step: int,
) -> tuple[float, float, float, float, float, float, float, float, float]:  # fmt: skip
    """Write one vehicle's :data:`_VEHICLE` outputs into ``o[at::step]``.

    ``ch``, ``sh`` are the cosine and sine of its heading; ``q`` is the impulse it receives, ``r`` = C − its c.g.; ``moment``
    overrides its yaw impulse where ``has_moment`` (the paper's lever-arm
    model). Returns ``(v'_x, v'_y, ω', KE, KE', m Δv_x, m Δv_y, J Δω)`` for the
    system sums and the PDOF clock hour.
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
    pdof = _pdof(ch * qx + sh * qy, ch * qy - sh * qx)
    pdof_deg = pdof * _DEG
    ke_b = 0.5 * (m * (vx * vx + vy * vy) + J * (w * w))
    ke_a = 0.5 * (m * (vax * vax + vay * vay) + J * (wa * wa))
    o[at] = vax
    o[at + 1 * step] = vay
    o[at + 2 * step] = vx + dvx * finv
    o[at + 3 * step] = vy + dvy * finv
    o[at + 4 * step] = math.sqrt(vx * vx + vy * vy)
    o[at + 5 * step] = math.sqrt(vax * vax + vay * vay)
    o[at + 6 * step] = wa
    o[at + 7 * step] = w + dw * finv
    o[at + 8 * step] = dvx
    o[at + 9 * step] = dvy
    o[at + 10 * step] = math.sqrt(dvx * dvx + dvy * dvy)
    o[at + 11 * step] = dw
    o[at + 12 * step] = true_mz * pinv
    o[at + 13 * step] = pdof
    o[at + 14 * step] = pdof_deg
    o[at + 15 * step] = ke_b
    o[at + 16 * step] = ke_a
    o[at + 17 * step] = mdvx - qx
    o[at + 18 * step] = mdvy - qy
    o[at + 19 * step] = jdw - true_mz
    return vax, vay, wa, ke_b, ke_a, mdvx, mdvy, jdw, _clock(pdof_deg)


def outputs(
    m1: float, J1: float, x1: float, y1: float, c1: float, s1: float,
    vx1: float, vy1: float, w1: float,
    m2: float, J2: float, x2: float, y2: float, c2: float, s2: float,
    vx2: float, vy2: float, w2: float,
    cx: float, cy: float, fixed2: bool,
    nx: float, ny: float, pn: float, pt: float, f: float, mu0: float, sliding: float,
    has_moments: bool, moment1: float, moment2: float, o: Any, at: int, step: int,
) -> None:  # fmt: skip
    """Write every output of one sample from the total impulse ``(P_n, P_t)`` on vehicle 2 (SI).

    ``c1``, ``s1``, ``c2``, ``s2``: cosine and sine of the headings. ``f`` is
    ``1 + k``; ``mu0`` the critical impulse ratio; ``moment1``,
    ``moment2`` (where ``has_moments``) the yaw impulses on the vehicles of the
    paper's lever-arm model instead of ``r × P``. ``o[at::step]`` gets the
    :data:`FULL_FIELDS` floats (vehicle 2's only if it is not fixed), then
    ``sliding`` and the two clock hours (vehicle 2's only if it is not fixed).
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
    va1x, va1y, wa1, ke1b, ke1a, mdv1x, mdv1y, jdw1, clock1 = _vehicle(
        m1, J1, c1, s1, vx1, vy1, w1, q1x, q1y, r1x, r1y, finv, pinv, has_moments, -moment1, o,
        at + _V1 * step, step,
    )  # fmt: skip
    # Relative velocity before and after the impact at C, from the bodies' velocities.
    wax = va1x - wa1 * r1y
    way = va1y + wa1 * r1x
    ang = jdw1 + (x1 * mdv1y - y1 * mdv1x)
    wx1 = vx1 - w1 * r1y
    wy1 = vy1 + w1 * r1x
    if fixed2:
        wx = wx1 - vx2
        wy = wy1 - vy2
        wax = wax - vx2
        way = way - vy2
        e_before = ke1b
        e_after = ke1a
        lin_x = mdv1x + px
        lin_y = mdv1y + py
        ang = ang + (cx * py - cy * px)
    else:
        r2x = cx - x2
        r2y = cy - y2
        va2x, va2y, wa2, ke2b, ke2a, mdv2x, mdv2y, jdw2, clock2 = _vehicle(
            m2, J2, c2, s2, vx2, vy2, w2, px, py, r2x, r2y, finv, pinv, has_moments, moment2, o,
            at + _V2 * step, step,
        )  # fmt: skip
        o[at + (FULL_SIZE + 2) * step] = clock2
        wx = wx1 - (vx2 - w2 * r2y)
        wy = wy1 - (vy2 + w2 * r2x)
        wax = wax - (va2x - wa2 * r2y)
        way = way - (va2y + wa2 * r2x)
        e_before = ke1b + ke2b
        e_after = ke1a + ke2a
        lin_x = mdv1x + mdv2x
        lin_y = mdv1y + mdv2y
        ang = (ang + jdw2) + (x2 * mdv2y - y2 * mdv2x)
    wn = wx * nx + wy * ny
    wt = wx * tx + wy * ty
    e_n = 0.5 * pn * (wn + (wax * nx + way * ny))
    e_t = 0.5 * pt * (wt + (wax * tx + way * ty))
    # The state at maximum compression lies at the fraction 1/(1 + k) of the impulse.
    wcx = wx + (wax - wx) * finv
    wcy = wy + (way - wy) * finv
    loss_c = 0.5 * finv * (px * (wx + wcx) + py * (wy + wcy))
    o[at + 0 * step] = nx
    o[at + 1 * step] = ny
    o[at + 2 * step] = tx
    o[at + 3 * step] = ty
    o[at + 4 * step] = px
    o[at + 5 * step] = py
    o[at + 6 * step] = pmag
    o[at + 7 * step] = pn
    o[at + 8 * step] = pt
    o[at + 9 * step] = px * finv
    o[at + 10 * step] = py * finv
    o[at + 11 * step] = _div(pt, pn)
    o[at + 12 * step] = mu0
    o[at + 13 * step] = wn
    o[at + 14 * step] = wx
    o[at + 15 * step] = wy
    o[at + 16 * step] = wcx
    o[at + 17 * step] = wcy
    o[at + 18 * step] = wax
    o[at + 19 * step] = way
    o[at + 20 * step] = e_before
    o[at + 21 * step] = e_before - loss_c
    o[at + 22 * step] = e_after
    # Lever-arm moments ≠ r × P: the impulse work at C is not the energy change.
    o[at + 23 * step] = e_before - e_after if has_moments and not fixed2 else e_n + e_t
    o[at + 24 * step] = e_n
    o[at + 25 * step] = e_t
    o[at + 26 * step] = loss_c
    o[at + 27 * step] = lin_x
    o[at + 28 * step] = lin_y
    o[at + 29 * step] = ang
    o[at + 30 * step] = q1x
    o[at + 31 * step] = q1y
    o[at + FULL_SIZE * step] = sliding
    o[at + (FULL_SIZE + 1) * step] = clock1


# --------------------------------------------------------------------------- loops
# Run by :mod:`crashrecon.core._planar_jit` compiled, with the functions above
# compiled too. Inputs are 1-D float arrays of any strides (a broadcast number
# has stride 0), samples ``lo:hi``; a sample whose check fails gets its status
# and no outputs. Each returns the number of failed samples.


def _copy_out(scratch, step, nrows, rows, a, b):  # type: ignore[no-untyped-def]
    """Samples ``a:b`` of each output from its row of ``scratch`` to its array."""
    for j in range(nrows):
        rows[j][a:b] = scratch[j * step : j * step + b - a]


def velocities_loop(
    m1, J1, x1, y1, vx1, vy1, w1, m2, J2, x2, y2, vx2, vy2, w2,
    cx, cy, theta, k, mu, rho, ratio, fixed2, mode, energy, lo, hi,
    scratch, rows, sliding, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`impulse` and :func:`velocities` for samples ``lo:hi``.

    ``scratch`` holds ``width`` samples of every output, output ``j`` of sample
    ``a + i`` at ``i + j·step`` (``step`` = ``width`` plus a cache line, so that
    the rows do not fall into the same cache sets); it stays in the cache, and
    at the end of each stretch of ``width`` samples each output's row is
    copied to its array: the physics writes to the cache, and each output
    streams to memory in one sequential copy. The sine and cosine of θ are computed again only where θ changes.
    """
    nrows = VELOCITY_SIZE_FIXED if fixed2 else VELOCITY_SIZE
    stride = VELOCITY_SIZE
    step = scratch.size // stride
    width = step - 8
    failed = 0
    t_last = math.nan
    st = ct = 0.0
    for a in range(lo, hi, width):
        b = min(a + width, hi)
        for i in range(a, b):
            th = theta[i]
            if th != t_last:
                st = math.sin(th)
                ct = math.cos(th)
                t_last = th
            s = impulse(
                m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
                m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
                cx[i], cy[i], st, ct, k[i], mu[i], rho[i], ratio[i], fixed2, mode, energy,
            )  # fmt: skip
            status[i] = s[0]
            if s[0] != 0.0:
                failed += 1
                continue
            velocities(
                m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
                m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
                cx[i], cy[i], fixed2, s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10],
                scratch, i - a, step,
            )  # fmt: skip
            sliding[i] = s[12] != 0.0
        _copy_out(scratch, step, nrows, rows, a, b)
    return failed


def full_loop(
    m1, J1, x1, y1, h1, vx1, vy1, w1, m2, J2, x2, y2, h2, vx2, vy2, w2,
    cx, cy, theta, k, mu, rho, ratio, fixed2, mode, energy, lo, hi,
    scratch, rows, sliding, clock1, clock2, status,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`impulse` and :func:`outputs` for samples ``lo:hi`` (see :func:`velocities_loop`).

    The sines and cosines of θ and of the headings are computed again only where they change.
    """
    nrows = FULL_SIZE_FIXED if fixed2 else FULL_SIZE
    stride = FULL_SIZE + 3
    step = scratch.size // stride
    width = step - 8
    failed = 0
    t_last = g1_last = g2_last = math.nan
    st = ct = c1 = s1 = c2 = s2 = 0.0
    for a in range(lo, hi, width):
        b = min(a + width, hi)
        for i in range(a, b):
            th = theta[i]
            if th != t_last:
                st = math.sin(th)
                ct = math.cos(th)
                t_last = th
            s = impulse(
                m1[i], J1[i], x1[i], y1[i], vx1[i], vy1[i], w1[i],
                m2[i], J2[i], x2[i], y2[i], vx2[i], vy2[i], w2[i],
                cx[i], cy[i], st, ct, k[i], mu[i], rho[i], ratio[i], fixed2, mode, energy,
            )  # fmt: skip
            status[i] = s[0]
            if s[0] != 0.0:
                failed += 1
                continue
            g = h1[i]
            if g != g1_last:
                c1 = math.cos(g)
                s1 = math.sin(g)
                g1_last = g
            g = h2[i]
            if g != g2_last:
                c2 = math.cos(g)
                s2 = math.sin(g)
                g2_last = g
            at = i - a
            outputs(
                m1[i], J1[i], x1[i], y1[i], c1, s1, vx1[i], vy1[i], w1[i],
                m2[i], J2[i], x2[i], y2[i], c2, s2, vx2[i], vy2[i], w2[i],
                cx[i], cy[i], fixed2, s[2], s[3], s[9], s[10], 1.0 + k[i], s[11], s[12],
                False, 0.0, 0.0, scratch, at, step,
            )  # fmt: skip
            sliding[i] = scratch[at + FULL_SIZE * step] != 0.0
            clock1[i] = scratch[at + (FULL_SIZE + 1) * step]
            if not fixed2:
                clock2[i] = scratch[at + (FULL_SIZE + 2) * step]
        _copy_out(scratch, step, nrows, rows, a, b)
    return failed


def outputs_loop(
    m1, J1, x1, y1, h1, vx1, vy1, w1, m2, J2, x2, y2, h2, vx2, vy2, w2,
    cx, cy, fixed2, nx, ny, pn, pt, f, mu0, sliding_in, has_moments, moment1, moment2,
    scratch, rows, sliding, clock1, clock2,
):  # type: ignore[no-untyped-def]  # fmt: skip
    """:func:`outputs` per sample from a given impulse (the paper's procedure)."""
    nrows = FULL_SIZE_FIXED if fixed2 else FULL_SIZE
    stride = FULL_SIZE + 3
    step = scratch.size // stride
    width = step - 8
    n = sliding.size
    for a in range(0, n, width):
        b = min(a + width, n)
        for i in range(a, b):
            at = i - a
            outputs(
                m1[i], J1[i], x1[i], y1[i], math.cos(h1[i]), math.sin(h1[i]),
                vx1[i], vy1[i], w1[i],
                m2[i], J2[i], x2[i], y2[i], math.cos(h2[i]), math.sin(h2[i]),
                vx2[i], vy2[i], w2[i],
                cx[i], cy[i], fixed2, nx[i], ny[i], pn[i], pt[i], f[i], mu0[i], sliding_in[i],
                has_moments, moment1[i], moment2[i], scratch, at, step,
            )  # fmt: skip
            sliding[i] = scratch[at + FULL_SIZE * step] != 0.0
            clock1[i] = scratch[at + (FULL_SIZE + 1) * step]
            if not fixed2:
                clock2[i] = scratch[at + (FULL_SIZE + 2) * step]
        _copy_out(scratch, step, nrows, rows, a, b)
    return 0
