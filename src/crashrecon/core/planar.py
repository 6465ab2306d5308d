r"""Planar impact of two rigid bodies with rotation (paper §9–10; Kudlich–Slibar).

Two vehicles, or a vehicle and a fixed obstacle, are rigid bodies moving in
the ground plane. They meet at one impact point ``C`` on a contact plane.
The impact is impulsive: it takes no time, the bodies do not move during it,
and tyre and other external forces are negligible against the impact force
(the paper's assumptions, §9; check them afterwards with
:func:`check_impulsive_assumptions`).

Axes and signs (ISO 8855 / global frame)
----------------------------------------
* ``x``, ``y`` span the ground plane, ``z`` points up; positions, velocities
  and impulses are global ``(..., 2)`` arrays whose last axis holds ``(x, y)``.
* Headings, the contact-plane angle and impulse directions are angles in rad,
  measured counter-clockwise from the global ``x`` axis.
* Yaw rates ``ω`` are positive counter-clockwise (seen from above), rad/s.
* The 2-D cross product is ``a × b = a_x b_y − a_y b_x`` (the ``z`` component):
  a positive moment ``r × P`` turns a body counter-clockwise.
* ``r_i = C − x_i`` is the impact point relative to body ``i``'s c.g.; the
  velocity of body ``i``'s material point at ``C`` is ``v_i + ω_i ẑ × r_i``
  with ``ẑ × r = (−r_y, r_x)``.
* ``P`` is the impulse that vehicle 1 exerts on vehicle 2 (vehicle 1
  receives ``−P``). The contact normal ``n`` points from vehicle 1 into
  vehicle 2 (chosen so that ``n·(x_2 − x_1) > 0``; against an obstacle
  ``n·(C − x_1) > 0``), and ``t`` is ``n`` turned 90° counter-clockwise.
  ``P_n = P·n >= 0``; ``P_t = P·t`` is signed.
* The relative velocity at the impact point is ``w = v_C1 − v_C2``; the
  bodies approach where ``w_n = w·n > 0`` (the normal closing speed).
* PDOF (principal direction of force, SAE J224): the direction *from which*
  the impulse on a vehicle comes, measured **clockwise** from the vehicle's
  heading (0° = frontal, 90° = from the right side, 180° = rear, 270° = from
  the left); ``pdof_clock`` is the J224 clock direction 1–12 (12 = frontal,
  3 = right, 6 = rear, 9 = left), each hour covering ±15°. Note that this
  clockwise sense is the opposite of the ISO yaw sign used everywhere else.

The impact model (Kudlich 1966; Slibar; Steffan & Moser 1996; Brach 1983)
-------------------------------------------------------------------------
During the impact the relative velocity at ``C`` changes linearly with the
impulse: ``w(P) = w − K P``, where the 2×2 symmetric positive-definite
matrix, in the ``(n, t)`` frame,

.. math::

    K = (1/m_1 + 1/m_2)\,I + \sum_i \frac{1}{J_i}
        \begin{pmatrix} r_{it}^2 & -r_{in} r_{it} \\
                         -r_{in} r_{it} & r_{in}^2 \end{pmatrix}

(``J_i`` the yaw inertia, ``r_in = r_i·n``, ``r_it = r_i·t``; ``1/∞ = 0``
for a fixed obstacle) is the inverse of the effective mass at ``C``.

*Full ("complete") impact* — the paper's §9 condition: at maximum compression
the impact points of both bodies have one common velocity, ``w − K P_c = 0``,
so ``P_c = K⁻¹ w``. Its impulse ratio ``P_tc/P_nc`` is Kudlich–Slibar's
critical (full-impact) ratio; it equals Brach's critical ratio ``μ₀`` only
for ``k = 0`` (see *Restitution models* below). Sticking at the contact
needs ``P_nc > 0`` and ``|P_tc/P_nc| <= μ`` (inter-vehicle friction
coefficient ``μ``).

*Sliding impact* — otherwise the tangential impulse is limited by friction:
``P_tc = μ' P_nc`` with ``μ' = clip(μ₀, −μ, μ)`` (friction saturates in the
direction the sticking impulse would need; where ``P_nc <= 0`` sticking is
impossible and ``μ' = μ·sign(w_t)``, the direction of the initial slip), and
``P_nc = w_n/(K_nn + K_nt μ')`` ends the normal approach at maximum
compression. This is the one compression impulse whose end state obeys
Coulomb's law (stuck, or still sliding in the direction friction opposes),
and it never creates energy.

*Restitution* — Poisson's hypothesis as in the collinear case (§2–4) and in
Kudlich–Slibar: the restitution impulse is ``k`` times the compression
impulse, ``P = (1 + k) P_c`` (the form of Carpenter & Welcher 2019, whose
point-impact model pycrash implements); the normal separation speed is then
``−w'_n = k w_n``. In a full impact the whole relative velocity reverses,
``w' = −k w`` (Brach's model instead sets ``w'_t = 0`` at separation; the two
agree for ``k = 0``, the paper's case). A compliant contact with Coulomb
friction agrees with this model in the stiff limit for ``k = 0`` and for
impacts that slide throughout (a test integrates one); for ``k > 0`` with
``|μ₀|`` just above ``μ`` it would stick during restitution, where this model
keeps the compression phase's impulse ratio.

*Restitution models* (``restitution_model``). Both set the normal separation
``w'_n = −k w_n`` (``k``, Brach's ``e``: the restitution) and differ in what
the critical (sticking) impulse does to the tangential relative velocity:

* ``"kudlich_slibar"`` (default): the full impact with Poisson restitution,
  ``w' = −k w`` — the tangential relative velocity reverses too;
* ``"brach"`` (Brach 1983, 1991; Brach & Brach 2011): the tangential relative
  velocity at separation is ``w'_t = −e_t w_t`` with the tangential
  restitution ``e_t`` (default 0: the tangential motion is arrested,
  ``w'_t = 0``). The critical impulse solves
  ``K P* = ((1 + e) w_n, (1 + e_t) w_t)``, in closed form

  .. math::

      μ₀ = \frac{P^*_t}{P^*_n}
         = \frac{(1 + e_t) K_{nn} w_t − (1 + e) K_{nt} w_n}
                 {(1 + e) K_{tt} w_n − (1 + e_t) K_{nt} w_t}

  (Kudlich–Slibar's is this with ``e_t = e``; the two agree for ``e = 0``).

In both models ``critical_impulse_ratio`` is the model's own ``P*_t/P*_n``.
Either model also takes the impulse ratio ``μ = P_t/P_n`` itself
(``impulse_ratio``, signed as ``P_t``) or as a fraction of the critical one
(``impulse_ratio_of_critical``, sign taken from it) — Brach's practice; the
ratio holds through the whole impact, so ``P_n = (1 + e) w_n/(K_nn + K_nt μ)``
and ``P_t = μ P_n``. The friction coefficient bounds ``|μ|`` in every case
(``sliding`` where it does). Unlike Kudlich–Slibar's own impulse, a given
ratio or Brach's arrest of the tangential motion may create kinetic energy
(a large ``e`` in an eccentric impact, or a ratio of the wrong sign or too
large): such samples are refused (``NoSolutionError``, ``check == "energy"``).
Energy dissipated in Brach's model, in closed form (from ``E = P·(w + w')/2``;
cf. Brach 1984):

.. math::

    E = \frac{(1 + e) w_n}{2 D} \Big[(1 − e) w_n + 2 μ w_t
        − \frac{(1 + e) w_n μ (K_{nt} + K_{tt} μ)}{D}\Big],
    \qquad D = K_{nn} + K_{nt} μ .

Energy dissipated (exact, since ``w`` is linear in the impulse along the
straight path ``s ↦ s P``):

.. math::

    E = P·(w + w')/2 = \underbrace{P_n (w_n + w'_n)/2}_{\text{normal}}
      + \underbrace{P_t (w_t + w'_t)/2}_{\text{tangential}},

with ``E_n = (1 − k²) P_nc w_n/2 >= 0`` (deformation, "crush" energy) and
``E_t`` the work of the tangential impulse (sliding and the arrest of the
tangential relative motion). ``E >= 0`` for ``0 <= k <= 1``, ``μ >= 0``;
``k = 1`` with ``μ = 0`` conserves kinetic energy. ``E_t`` may be slightly
negative in a strongly eccentric full impact (the tangential impulse then
does positive work on the relative motion, paid for by ``E_n``).

The paper's own procedure (§9–10, Figs. 10–12) is
:func:`crashrecon.core.planar_paper.impact_paper`: an
assumed impulse direction, lever arms from where its line of action crosses
each vehicle's longitudinal axis, the common-velocity condition, and
iteration of the direction until it agrees with the result.

Modules: the bodies and their kinematics are :mod:`crashrecon.core.planar_body`,
the result objects :mod:`crashrecon.core.planar_results`, the impulse model
and every output, one sample at a time, :mod:`crashrecon.core._planar_kernels`
(run by :mod:`crashrecon.core._planar_solve`), the result assembly
:mod:`crashrecon.core._planar_blocks`, and the paper's iterated procedure
:mod:`crashrecon.core.planar_paper`; this module holds the inputs' checks and
re-exports the public names of the first two.

All functions take SI floats or numpy arrays and broadcast: scalars of shape
``()`` or ``(N,)``, vectors of shape ``(2,)`` or ``(N, 2)`` (any broadcastable
leading shape works). One impact (every input a number) runs the kernel's
Python functions directly; arrays run the same functions compiled by numba
(cached on disk, :mod:`crashrecon.core._jit`), fused into one loop per call,
on up to two threads (:mod:`crashrecon.core._threads`;
``with crashrecon.core._threads.threads(1):`` forces one); results are the same
bit for bit on any number of threads, and those of one impact agree with an
array's to rounding (1e-12 relative). For Monte
Carlo over 10⁶ draws :func:`impact_velocities` returns only the essential
arrays. Result fields that restate an input (velocities and yaw rates before,
the impact point) or another field (vehicle 2's impulse is ``impulse``) are
read-only views of one array, not copies.
Errors about individual samples (bodies not approaching, a sticking impact
needing tension, a contact plane through both c.g.s) carry ``mask``, the
boolean array of the offending samples over the whole input, so that a
Monte-Carlo run can set exactly those aside.

References
----------
Source paper §1, §9–10 (see ``docs/methods.md``).
Kudlich, H. (1966), *Beitrag zur Mechanik des Kraftfahrzeug-Verkehrsunfalls*,
TU Wien; extended by Slibar.
Steffan, H., Moser, A. (1996), "The Collision and Trajectory Models of
PC-CRASH", SAE 960886.
Brach, R. M. (1983), "Analysis of Planar Vehicle Collisions Using Equations
of Impulse and Momentum", Accident Analysis & Prevention 15(1).
Carpenter, N. J., Welcher, J. B. (2019), SAE 2019-01-0422.
Brach, R. M. (1991, 2007), *Mechanical Impact Dynamics: Rigid Body Collisions*,
Wiley (impulse ratio, critical ratio, tangential restitution, energy loss).
Brach, R. M. (1984), "Friction, Restitution, and Energy Loss in Planar
Collisions", J. Appl. Mech. 51(1), 164–170.
Brach, R. M., Brach, R. M. (2011), *Vehicle Accident Analysis and
Reconstruction Methods*, 2nd ed., SAE (planar impact mechanics).
SAE J224, *Collision Deformation Classification* (PDOF clock).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core import _planar_solve
from crashrecon.core._checks import (
    as_float_array,
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
)
from crashrecon.core._inputs import number
from crashrecon.core._new import fast_new
from crashrecon.core._planar_blocks import (
    _block_shape,
    _build,
    _build_one,
)
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.planar_body import (
    PlanarBody,
    _Body,
    _check_pair,
    _components,
    _first_value,
    _index_text,
    _vector,
    direction_angle,
    pdof_clock,
)
from crashrecon.core.planar_results import (
    PlanarImpact,
    VehicleImpact,
)
from crashrecon.errors import InputError

__all__ = [
    "ImpactAssumptionCheck",
    "PlanarBody",
    "PlanarImpact",
    "PlanarImpactVelocities",
    "VehicleImpact",
    "check_impulsive_assumptions",
    "direction_angle",
    "impact",
    "impact_velocities",
    "pdof_clock",
    "tyre_impulse_ratios",
]

Array = NDArray[np.float64]

#: Samples per block of the per-sample errors: an error names the first
#: offending sample of the first block of this many samples that has one, and
#: counts that block's others (the blocks the earlier numpy code evaluated in
#: turn); results do not depend on it.
BLOCK_SIZE = 16384

# --------------------------------------------------------------------------- the model


def _check_friction(friction: ArrayLike) -> Array:
    mu = as_float_array(friction, "friction")
    if mu.ndim == 0:
        if mu >= 0:  # NaN compares False
            return mu
    elif mu.size and mu.min() >= 0:  # NaN makes the minimum NaN
        return mu
    bad = np.asarray(~(mu >= 0))
    if np.any(bad):
        raise InputError(
            "friction", f"{_first_value(bad, mu):g}{_index_text(bad, 0)}", "[0, inf]", mask=bad
        )
    return mu


_BODY_KEYS = ("m", "J", "x", "y", "heading", "vx", "vy", "w")


def _body_arrays(prefix: str, b: _Body) -> dict[str, Any]:
    return {prefix + key: getattr(b, key) for key in _BODY_KEYS}


def _bodies_from(kw: dict[str, Any], fixed2: bool) -> tuple[_Body, _Body]:
    b1 = _Body(*(kw["a_" + key] for key in _BODY_KEYS), fixed=False)
    b2 = _Body(*(kw["b_" + key] for key in _BODY_KEYS), fixed=fixed2)
    return b1, b2


RestitutionModel = Literal["kudlich_slibar", "brach"]
RESTITUTION_MODELS: tuple[str, ...] = ("kudlich_slibar", "brach")


def _prepare(
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: ArrayLike,
    contact_plane_angle: ArrayLike,
    restitution: ArrayLike,
    friction: ArrayLike,
    restitution_model: str = "kudlich_slibar",
    impulse_ratio: ArrayLike | None = None,
    impulse_ratio_of_critical: ArrayLike | None = None,
    tangential_restitution: ArrayLike | None = None,
) -> tuple[bool, dict[str, Any], tuple[int, ...], Array, Array, Array]:
    """Validate the inputs of :func:`impact` and unpack them into components.

    The model options go into ``arrays`` only where they change the kernel:
    ``rho`` (Brach: ``(1 + e_t)/(1 + e)``), ``ratio`` (a given impulse ratio),
    ``of_critical`` (a fraction of the critical one), ``energy`` (check that
    no energy is created, where the model does not guarantee it).
    """
    _check_pair(body1, body2)
    c = _vector(impact_point, "impact_point")
    k = check_in_range(restitution, "restitution", 0.0, 1.0)
    mu = _check_friction(friction)
    theta = check_finite(contact_plane_angle, "contact_plane_angle")
    if restitution_model not in RESTITUTION_MODELS:
        raise InputError(
            "restitution_model", repr(restitution_model), " or ".join(RESTITUTION_MODELS)
        )
    cx, cy = c[..., 0], c[..., 1]
    fixed2 = body2.is_fixed
    b1 = _components(body1, cx, cy)
    b2 = _components(body2, cx, cy)
    arrays = {**_body_arrays("a_", b1), **_body_arrays("b_", b2)}
    arrays.update(cx=cx, cy=cy, theta=theta, k=k, mu=mu)
    if restitution_model == "brach":
        e_t = 0.0 if tangential_restitution is None else tangential_restitution
        e_t = check_in_range(e_t, "tangential_restitution", -1.0, 1.0)
        arrays["rho"] = (1.0 + e_t) / (1.0 + k)
    elif tangential_restitution is not None:
        raise InputError(
            "tangential_restitution",
            tangential_restitution if np.ndim(tangential_restitution) == 0 else "given",
            reason="applies to restitution_model 'brach' only (Kudlich–Slibar's full impact "
            "reverses the whole relative velocity, e_t = k)",
        )
    if impulse_ratio is not None and impulse_ratio_of_critical is not None:
        raise InputError(
            "impulse_ratio, impulse_ratio_of_critical",
            "both given",
            reason="give the impulse ratio as a number or as a fraction of the critical one, "
            "not both",
        )
    if impulse_ratio is not None:
        arrays["ratio"] = check_finite(impulse_ratio, "impulse_ratio")
    if impulse_ratio_of_critical is not None:
        arrays["of_critical"] = check_nonnegative(
            impulse_ratio_of_critical, "impulse_ratio_of_critical"
        )
    if restitution_model == "brach" or "ratio" in arrays or "of_critical" in arrays:
        # Kudlich–Slibar's own impulse never creates energy; the others need not.
        arrays["energy"] = True
    shape = _block_shape(*(a for key, a in arrays.items() if key != "energy"))
    return fixed2, arrays, shape, k, mu, c


# --------------------------------------------------------------------------- one impact

_INF = float("inf")
_FLOAT64 = np.dtype(np.float64)


def _point(value: Any) -> Array | None:
    """One impact point as a ``(2,)`` float array (the caller's own, if it is one), else None."""
    if type(value) is np.ndarray:  # numpy's float64 dtype is one object: compared by `is`
        return value if value.dtype is _FLOAT64 and value.shape == (2,) else None
    if type(value) in (tuple, list) and len(value) == 2:
        x, y = number(value[0]), number(value[1])
        if x is not None and y is not None:
            return np.array((x, y))
    return None


def _body_floats(body: PlanarBody, cx: float, cy: float) -> tuple[list[float], float] | None:
    """``([m, J, x, y, vx, vy, ω], heading)`` of a body of one sample, else None.

    A :class:`PlanarBody` checked its values when it was built; an obstacle
    without a position sits at the impact point (as in :func:`_components`).
    """
    m, j, p, h, v, w = (
        body.mass, body.yaw_inertia, body.position, body.heading, body.velocity, body.yaw_rate,
    )  # fmt: skip
    if m.ndim or j.ndim or h.ndim or w.ndim or v.shape != (2,):
        return None
    if p is None:
        return [m.item(), j.item(), cx, cy, *v.tolist(), w.item()], h.item()
    if p.shape == (2,):
        return [m.item(), j.item(), *p.tolist(), *v.tolist(), w.item()], h.item()
    return None


def _one(
    body1: Any,
    body2: Any,
    impact_point: Any,
    contact_plane_angle: Any,
    restitution: Any,
    friction: Any,
    restitution_model: Any,
    impulse_ratio: Any,
    impulse_ratio_of_critical: Any,
    tangential_restitution: Any,
) -> tuple[list[float], float, float, int, bool, bool, Array] | None:
    """The kernel's inputs of one impact whose every input is one valid number, else None.

    Returns ``(x, h1, h2, mode, energy, fixed2, c)``: the floats of
    :data:`_planar_solve.IMPULSE_KEYS`, the headings, the kernel's options
    and the impact point. Float comparisons check what :func:`_prepare`
    checks with numpy (a few µs each); an input that is not one number, or
    any value they refuse, gives None, and :func:`_prepare` then checks the
    inputs again and raises its error — one source for every message.
    """
    if not (isinstance(body1, PlanarBody) and isinstance(body2, PlanarBody)) or body1.is_fixed:
        return None
    c = _point(impact_point)
    k = number(restitution)
    mu = number(friction)
    theta = number(contact_plane_angle)
    if c is None or k is None or mu is None or theta is None:
        return None
    cx, cy = c.tolist()
    # Ranges as _prepare's checks (NaN fails every comparison).
    if not (0.0 <= k <= 1.0 and mu >= 0.0 and -_INF < theta < _INF):
        return None
    if not (-_INF < cx < _INF and -_INF < cy < _INF):
        return None
    rho, ratio, mode = 1.0, 0.0, 0
    if restitution_model == "brach":
        e_t = 0.0 if tangential_restitution is None else number(tangential_restitution)
        if e_t is None or not -1.0 <= e_t <= 1.0:
            return None
        rho = (1.0 + e_t) / (1.0 + k)
    elif restitution_model != "kudlich_slibar" or tangential_restitution is not None:
        return None
    if impulse_ratio is not None:
        if impulse_ratio_of_critical is not None:
            return None
        r = number(impulse_ratio)
        if r is None or not -_INF < r < _INF:
            return None
        ratio, mode = r, 1
    elif impulse_ratio_of_critical is not None:
        r = number(impulse_ratio_of_critical)
        if r is None or not 0.0 <= r < _INF:
            return None
        ratio, mode = r, 2
    a = _body_floats(body1, cx, cy)
    b = _body_floats(body2, cx, cy)
    if a is None or b is None:
        return None
    x = a[0] + b[0]
    x += (cx, cy, theta, k, mu, rho, ratio)
    # Kudlich–Slibar's own impulse never creates energy; the others need not.
    energy = restitution_model == "brach" or mode != 0
    return x, a[1], b[1], mode, energy, body2.is_fixed, c


def impact(
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: ArrayLike,
    contact_plane_angle: ArrayLike,
    restitution: ArrayLike = 0.0,
    friction: ArrayLike = np.inf,
    *,
    restitution_model: RestitutionModel = "kudlich_slibar",
    impulse_ratio: ArrayLike | None = None,
    impulse_ratio_of_critical: ArrayLike | None = None,
    tangential_restitution: ArrayLike | None = None,
) -> PlanarImpact:
    """Planar impact of two rigid bodies (full/sliding impact of Kudlich–Slibar).

    Compression impulse ``P_c`` on vehicle 2, in the contact frame:

    * full impact ``P_c = K⁻¹ w`` (common velocity of both impact points at
      maximum compression, the paper's "complete impact", §9) where
      ``P_nc > 0`` and ``|P_tc| <= μ P_nc``;
    * otherwise sliding: ``P_tc = μ' P_nc``, ``μ' = clip(μ₀, −μ, μ)`` (or
      ``μ sign(w_t)`` where sticking would need tension) and
      ``P_nc = w_n/(K_nn + K_nt μ')``;

    total impulse ``P = (1 + k) P_c``. Then ``v_1' = v_1 − P/m_1``,
    ``ω_1' = ω_1 − (r_1 × P)/J_1``, ``v_2' = v_2 + P/m_2``,
    ``ω_2' = ω_2 + (r_2 × P)/J_2``. The module docstring gives the matrix
    ``K``, the energy split and all sign conventions.

    Assumptions (paper §9): rigid bodies meeting at one point, infinitely
    short impact, no tyre or other external forces during it; check them
    afterwards with :func:`check_impulsive_assumptions`.

    Parameters
    ----------
    body1
        Vehicle 1 (finite mass), :class:`PlanarBody`.
    body2
        Vehicle 2, or a fixed obstacle (:meth:`PlanarBody.obstacle`).
    impact_point
        Global impact point ``C``, m, ``(2,)`` or ``(N, 2)``.
    contact_plane_angle
        Direction of the contact plane's tangent, rad counter-clockwise from
        x (defined modulo π; the normal is oriented from vehicle 1 to 2).
    restitution
        Coefficient of restitution ``k`` in [0, 1] (restitution impulse over
        compression impulse). The paper's "complete impact" is ``k = 0``.
    friction
        Inter-vehicle friction coefficient ``μ >= 0`` bounding ``|P_t|/P_n``;
        ``inf`` (default) always gives a full impact.
    restitution_model
        ``"kudlich_slibar"`` (default; the critical impulse is the full impact,
        ``w' = −k w``) or ``"brach"`` (``w'_n = −k w_n``, ``w'_t = −e_t w_t``);
        see the module docstring.
    impulse_ratio
        The impulse ratio ``μ = P_t/P_n`` itself, signed as ``P_t`` (Brach's
        input), instead of the critical one; bounded by ``friction``.
    impulse_ratio_of_critical
        The impulse ratio as a fraction (>= 0) of the model's critical ratio,
        sign taken from it (e.g. 0.85); bounded by ``friction``. Not with
        ``impulse_ratio``.
    tangential_restitution
        Brach's ``e_t`` in [−1, 1] (``restitution_model="brach"`` only;
        default 0): the tangential relative velocity at separation is
        ``−e_t w_t`` for the critical impulse.

    Returns
    -------
    PlanarImpact

    Raises
    ------
    InputError
        Invalid bodies, ``k`` outside [0, 1], ``μ < 0`` or NaN, a contact plane
        that does not separate the bodies, a non-``(…, 2)`` impact point; an
        unknown ``restitution_model``, ``e_t`` outside [−1, 1] or given for
        Kudlich–Slibar, both impulse-ratio inputs, a negative fraction.
    NoSolutionError
        The bodies do not approach at the impact point (``w_n <= 0``), or
        ``μ = inf`` where a full impact would need a tensile normal impulse;
        a given impulse ratio whose normal approach never ends
        (``K_nn + K_nt μ <= 0``); an impulse that would create energy (Brach's
        model, or a given ratio).

    Examples
    --------
    The right-angle collision of §9 (Fig. 10b), masses in kp·s²/m: car 1
    along +x at 12 m/s, car 2 crossing to its right at 8 m/s, lever arm
    ``p = 2 m``, ``i = 1.3 m``, impulse through car 2's c.g.:

    >>> import numpy as np
    >>> m, i, p = 100.0, 1.3, 2.0
    >>> car1 = PlanarBody.from_radius_of_gyration(m, i, (0, 0), 0.0, (12, 0))
    >>> d = np.array([6.0, 1.8293]); d /= np.hypot(*d)
    >>> car2 = PlanarBody.from_radius_of_gyration(m, i, (p, 0) + 0.9 * d, -np.pi / 2, (0, -8))
    >>> r = impact(car1, car2, (p, 0), np.pi / 2, restitution=0.0, friction=0.5)
    >>> print(np.round(r.vehicle1.velocity_after, 2), round(float(r.vehicle1.yaw_rate_after), 2))
    [ 6.   -1.83] -2.17
    """
    one = _one(
        body1, body2, impact_point, contact_plane_angle, restitution, friction,
        restitution_model, impulse_ratio, impulse_ratio_of_critical, tangential_restitution,
    )  # fmt: skip
    if one is None:
        fixed2, arrays, shape, k, mu, c = _prepare(
            body1, body2, impact_point, contact_plane_angle, restitution, friction,
            restitution_model, impulse_ratio, impulse_ratio_of_critical, tangential_restitution,
        )  # fmt: skip
        if shape != ():
            full = _planar_solve.solve(arrays, shape, fixed2, True, BLOCK_SIZE)
            return _build(full, fixed2, k, mu, shape, body1, body2, c)
        one = (*_planar_solve.one_inputs(arrays), fixed2, c)
    # One impact: the kernel's Python functions, no numba.
    x, h1, h2, mode, energy, fixed2, c = one
    r = _planar_solve.one(x, h1, h2, fixed2, mode, energy, True)
    return _build_one(r, fixed2, np.float64(x[17]), np.float64(x[18]), body1, body2, c)


@dataclass(frozen=True)
class PlanarImpactVelocities(Result):
    """The essential outputs of :func:`impact_velocities` (SI; global frame).

    Attributes
    ----------
    velocity1_after, velocity2_after
        Velocities of the c.g.s after the impact, m/s, ``(..., 2)``;
        ``velocity2_after`` is ``None`` against a fixed obstacle.
    yaw_rate1_after, yaw_rate2_after
        Yaw rates after the impact, rad/s, counter-clockwise positive
        (``yaw_rate2_after`` ``None`` against an obstacle).
    delta_v1_magnitude, delta_v2_magnitude
        Magnitudes of the c.g. velocity changes, m/s (``None`` for an obstacle).
    impulse
        Impulse on vehicle 2 (or on the obstacle), N·s, ``(..., 2)``.
    energy_loss
        Kinetic energy dissipated ``P·(w + w')/2``, J.
    sliding
        True where the tangential impulse was limited by friction.
    """

    velocity1_after: Array
    yaw_rate1_after: Array
    delta_v1_magnitude: Array
    velocity2_after: Array | None
    yaw_rate2_after: Array | None
    delta_v2_magnitude: Array | None
    impulse: Array
    energy_loss: Array
    sliding: NDArray[np.bool_]


def impact_velocities(
    body1: PlanarBody,
    body2: PlanarBody,
    impact_point: ArrayLike,
    contact_plane_angle: ArrayLike,
    restitution: ArrayLike = 0.0,
    friction: ArrayLike = np.inf,
    *,
    restitution_model: RestitutionModel = "kudlich_slibar",
    impulse_ratio: ArrayLike | None = None,
    impulse_ratio_of_critical: ArrayLike | None = None,
    tangential_restitution: ArrayLike | None = None,
) -> PlanarImpactVelocities:
    """The same impact as :func:`impact`, with only the essential outputs.

    For Monte Carlo runs over 10⁶ draws: :func:`impact` returns some 70
    arrays per sample (≈0.6 GB for 10⁶ samples); this returns 9, several
    times faster. Same model, same parameters, same errors (see
    :func:`impact`); a test checks that both agree.

    Returns
    -------
    PlanarImpactVelocities
    """
    one = _one(
        body1, body2, impact_point, contact_plane_angle, restitution, friction,
        restitution_model, impulse_ratio, impulse_ratio_of_critical, tangential_restitution,
    )  # fmt: skip
    if one is None:
        fixed2, arrays, shape, _, _, c = _prepare(
            body1, body2, impact_point, contact_plane_angle, restitution, friction,
            restitution_model, impulse_ratio, impulse_ratio_of_critical, tangential_restitution,
        )  # fmt: skip
        if shape != ():
            full = _planar_solve.solve(arrays, shape, fixed2, False, BLOCK_SIZE)
            for name in ("velocity1_after", "velocity2_after", "impulse"):
                if name in full:  # vectors (2, *shape) → (*shape, 2) views
                    full[name] = np.moveaxis(full[name], 0, -1)
            get = full.get
            return fast_new(  # type: ignore[no-any-return]
                PlanarImpactVelocities,
                {f: get(f) for f in PlanarImpactVelocities.__dataclass_fields__},
            )
        one = (*_planar_solve.one_inputs(arrays), fixed2, c)
    # One impact: the kernel's Python functions, no numba.
    x, h1, h2, mode, energy, fixed2, _ = one
    r = _planar_solve.one(x, h1, h2, fixed2, mode, energy, False)
    return fast_new(  # type: ignore[no-any-return]
        PlanarImpactVelocities, _planar_solve.one_velocities(r, fixed2)
    )


# --------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class ImpactAssumptionCheck(Result):
    """How well the impulsive-impact assumptions hold for an assumed duration (SI).

    Attributes
    ----------
    duration
        Assumed impact duration, s.
    tyre_impulse_ratio1, tyre_impulse_ratio2
        Upper bound of the tyre-force impulse over the impact, ``μ_tyre m g Δt``,
        divided by the impact impulse (dimensionless; should be ≪ 1, say < 0.1).
        ``None`` for an obstacle.
    travel1, travel2
        Distance the c.g. travels during the impact at the mean of the speeds
        before and after, m (should be small against the vehicle length).
    rotation1, rotation2
        Yaw angle turned during the impact, rad (mean yaw rate × duration).
    mean_force
        Mean impact force ``|P|/Δt``, N.
    """

    duration: Array
    tyre_impulse_ratio1: Array
    tyre_impulse_ratio2: Array | None
    travel1: Array
    travel2: Array | None
    rotation1: Array
    rotation2: Array | None
    mean_force: Array


def check_impulsive_assumptions(
    result: PlanarImpact,
    duration: ArrayLike,
    tyre_friction: ArrayLike = 1.0,
    mass1: ArrayLike | None = None,
    mass2: ArrayLike | None = None,
    gravity: float = STANDARD_GRAVITY,
) -> ImpactAssumptionCheck:
    """Check the paper's assumptions afterwards (§9): short impact, tyre forces negligible.

    The tyre forces can at most transmit ``μ_tyre m g`` each; over the impact
    duration ``Δt`` (typically 0.08–0.15 s for cars) their impulse is at most
    ``μ_tyre m g Δt``, to be compared with the impact impulse ``|P|``.

    Parameters
    ----------
    result
        A :class:`PlanarImpact`.
    duration
        Impact duration ``Δt``, s (> 0).
    tyre_friction
        Tyre–road friction coefficient, >= 0 (1.0 is a safe upper bound).
    mass1, mass2
        Vehicle masses, kg (needed for the tyre-impulse bound).
    gravity
        m/s².

    Returns
    -------
    ImpactAssumptionCheck
    """
    dt, ratio1, ratio2 = tyre_impulse_ratios(
        result, duration, tyre_friction, mass1, mass2, gravity
    )
    pmag = result.impulse_magnitude

    def travel(v: VehicleImpact) -> tuple[Array, Array]:
        mean_speed = 0.5 * (v.speed_before + v.speed_after)
        mean_rate = 0.5 * (v.yaw_rate_before + v.yaw_rate_after)
        return mean_speed * dt, np.abs(mean_rate) * dt

    t1, rot1 = travel(result.vehicle1)
    t2, rot2 = (None, None) if result.vehicle2 is None else travel(result.vehicle2)
    return ImpactAssumptionCheck(
        duration=dt,
        tyre_impulse_ratio1=ratio1,
        tyre_impulse_ratio2=ratio2,
        travel1=t1,
        travel2=t2,
        rotation1=rot1,
        rotation2=rot2,
        mean_force=pmag / dt,
    )


def tyre_impulse_ratios(
    result: PlanarImpact,
    duration: ArrayLike,
    tyre_friction: ArrayLike,
    mass1: ArrayLike | None,
    mass2: ArrayLike | None,
    gravity: float,
) -> tuple[Array, Array, Array | None]:
    """Tyre impulse over the impact duration, as a share of the impact impulse (§9).

    The paper's impulsive assumption neglects the tyre forces during the
    impact; their largest possible impulse is ``μ m g Δt``. This returns that
    bound divided by the impact impulse ``|P|`` for each vehicle — the numbers
    :func:`check_impulsive_assumptions` judges, for callers that need them on
    arrays without the check's verdict.

    Parameters
    ----------
    result : PlanarImpact
        The impact (its ``impulse_magnitude``, N·s).
    duration : array_like
        Impact duration ``Δt``, s, > 0.
    tyre_friction : array_like
        Tyre–road friction coefficient ``μ``, >= 0.
    mass1, mass2 : array_like or None
        Masses, kg, > 0; ``mass2`` is required when vehicle 2 is not fixed.
    gravity : float
        Gravitational acceleration, m/s².

    Returns
    -------
    tuple
        ``(Δt, ratio1, ratio2)``: the checked duration (s) and the two
        dimensionless ratios ``μ m_i g Δt/|P|`` (``ratio2`` None for a fixed
        obstacle).

    Raises
    ------
    InputError
        A duration, friction or mass out of range, or a missing mass.
    """
    dt = check_positive(duration, "duration", "s")
    mu = check_nonnegative(tyre_friction, "tyre_friction")
    if mass1 is None:
        raise InputError("mass1", None, reason="is required for the tyre-impulse bound")
    m1 = check_positive(mass1, "mass1", "kg")
    pmag = result.impulse_magnitude
    ratio2 = None
    if result.vehicle2 is not None:
        if mass2 is None:
            raise InputError("mass2", None, reason="is required for vehicle 2")
        m2 = check_positive(mass2, "mass2", "kg")
        ratio2 = mu * m2 * gravity * dt / pmag
    return dt, mu * m1 * gravity * dt / pmag, ratio2
