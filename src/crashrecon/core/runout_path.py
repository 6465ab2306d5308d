"""Run-out paths and the work of their resistances (paper §12).

A run-out is a sequence of :class:`PathSegment` s (surface zones, or legs of
a polyline), each with its own friction. On a segment of length ``L`` (the
c.g. path, m), grade ``tan θ`` (rise over run in the direction of travel,
positive uphill) and slip angle ``β`` (between the c.g. path and the
vehicle's longitudinal axis, i.e. the wheel planes) the resistances are,
with weight ``W = m g``:

- sideslip   ``μ W cos θ · (1 − λ) |sin β| · L``  (free wheels sliding across)
- rolling    ``μ_r W cos θ · (1 − λ) |cos β| · L`` (free wheels rolling along)
- braking    ``μ W cos θ · λ · L``  (share ``λ`` of the weight on locked wheels)
- rotation   ``μ W cos θ · arc``  (the tyres sweep ``arc`` about the c.g.)
- grade      ``W sin θ · L``  (negative downhill: the slope returns energy)
- fixed drag ``F · L``  (dragged parts)
- kerb       ``W h + E_kerb``  (lifting over a kerb of height ``h`` plus the
  impact loss at the kerb; applied where the segment starts)

The deceleration along the path of a segment is therefore
``a(v) = g cos θ [μ(v) k_s + μ_r k_r] + g sin θ + F/m`` with
``k_s = λ + (1 − λ)|sin β| + arc/L`` and ``k_r = (1 − λ)|cos β|``: the
rotation work is spread evenly over the segment (:meth:`PathSegment.law`).
A spin on the spot (``L = 0``, constant μ) is a point loss ``μ g cos θ · arc``
per unit mass where the segment starts.

These coefficients and the work items are written once, as scalar
functions compiled by numba (``segment_coefficients`` and ``work_items`` in
:mod:`crashrecon.core._runout_kernels`), and run per sample over arrays of
any shape.

References
----------
Source paper §12 (``docs/methods.md``); Brach, Brach & Mason, *Vehicle
Accident Analysis and Reconstruction Methods*, 3rd ed., SAE (drag factor of
a partly braked, sideslipping vehicle).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from crashrecon.core._inputs import Array, flat, frozen, shape_of, store
from crashrecon.core._inputs import finite as _finite
from crashrecon.core._inputs import fraction as _fraction
from crashrecon.core._inputs import length as _check_length
from crashrecon.core._inputs import nonnegative as _nonnegative
from crashrecon.core._inputs import positive as _positive
from crashrecon.core._result import Result
from crashrecon.core.constants import STANDARD_GRAVITY
from crashrecon.core.deceleration import ResistanceLaw, _kernels
from crashrecon.core.friction import (
    FrictionLike,
    ScaledFriction,
    _is_function,
    _normalise_friction,
)
from crashrecon.errors import InputError

__all__ = [
    "PathSegment",
    "RunoutWork",
    "Surface",
    "polyline_path",
    "rotation_arc",
    "runout_work",
    "segment_between",
    "tyre_sweep_radius",
]

#: Numeric fields of a PathSegment, in the order the kernels take them.
SEGMENT_NUMBERS = (
    "length",
    "friction",
    "rolling_resistance",
    "slip_angle",
    "locked_fraction",
    "grade",
    "rotation_arc",
    "drag_force",
    "kerb_height",
    "kerb_loss",
)
ITEM_KEYS = ("sideslip", "rolling", "rotation", "braking", "grade", "kerb", "drag")


def _fields(seg: PathSegment) -> list[Any]:
    """The segment's numbers in kernel order; a speed-dependent μ as 0 (see above)."""
    values = [getattr(seg, name) for name in SEGMENT_NUMBERS]
    if _is_function(seg.friction):
        values[1] = 0.0
    return values


def _segment_laws(
    seg: PathSegment, m: Array, gravity: float
) -> tuple[ResistanceLaw, ResistanceLaw]:
    """(law, law continued beyond the path) of a segment for the checked mass ``m``."""
    values = [*_fields(seg), m]
    shape = shape_of(*values)
    n = math.prod(shape)
    out = [np.empty(n) for _ in range(4)]
    _kernels()._law_kernel(*(flat(x, shape) for x in values), float(gravity), *out)
    return _laws_of(seg, shape, out)


def unit_law(
    friction: Array,
    gravity: float,
    *,
    rolling_resistance: ArrayLike = 0.0,
    slip_angle: ArrayLike = 0.0,
    locked_fraction: ArrayLike = 0.0,
    grade: ArrayLike = 0.0,
) -> tuple[Array, Array]:
    """(c, k) of the translational law ``a = c + k μ`` of a segment without rotation,
    drag or kerb, m/s²: the closed forms of a skid and of a drag factor are this law."""
    seg = PathSegment(
        1.0,
        friction,
        rolling_resistance=rolling_resistance,
        slip_angle=slip_angle,
        locked_fraction=locked_fraction,
        grade=grade,
    )
    continued = _segment_laws(seg, np.asarray(1.0), gravity)[1]
    return np.asarray(continued.constant_deceleration), np.asarray(continued.friction_gain)


def _laws_of(
    seg: PathSegment, shape: tuple[int, ...], coefficients: list[Array]
) -> tuple[ResistanceLaw, ResistanceLaw]:
    """(law, law continued beyond the path) from (base, gain_translation, gain, entry)."""
    n = math.prod(shape)
    if shape != (n,):
        coefficients = [x.reshape(shape).copy() for x in coefficients]  # own their data
    base, gain_translation, gain, entry = (frozen(x) for x in coefficients)
    law = ResistanceLaw(seg.length, base, gain, seg.friction, entry_loss=entry, label=seg.label)
    continued = ResistanceLaw(
        math.inf, base, gain_translation, seg.friction, label=seg.label + " (continued)"
    )
    return law, continued


def laws_and_work(
    segments: tuple[PathSegment, ...], m: Array, gravity: float, *shaped_like: Any
) -> tuple[list[tuple[ResistanceLaw, ResistanceLaw]], RunoutWork]:
    """Per segment (law, law continued), and the work over the whole path (:func:`runout_work`).

    For constant-friction segments, from one evaluation of each segment's
    coefficients; ``m`` is the checked mass, kg. The work has the shape of the
    segments, the mass and ``shaped_like`` broadcast together.
    """
    fields = [[*_fields(seg), m] for seg in segments]
    shape = shape_of(*(x for values in fields for x in values), *shaped_like)
    n = math.prod(shape)
    work = [np.zeros(n) for _ in range(9)]
    pairs = []
    for seg, values in zip(segments, fields, strict=True):
        coefficients = [np.empty(n) for _ in range(4)]
        _kernels()._law_work_kernel(
            *(flat(x, shape) for x in values), float(gravity), *coefficients, *work
        )
        pairs.append(_laws_of(seg, shape, coefficients))
    arrays = [x.reshape(shape) for x in work]
    return pairs, RunoutWork(*arrays)


# --------------------------------------------------------------------------- rotation geometry
def tyre_sweep_radius(
    wheelbase: ArrayLike,
    track_width: ArrayLike,
    cg_to_front_axle: ArrayLike | None = None,
) -> Array:
    """Load-weighted mean distance of the tyre contacts from the c.g., m.

    A vehicle yawing by ``Δψ`` about its c.g. drags each tyre over an arc
    ``r_j |Δψ|``; with static axle loads ``W b/L`` (front) and ``W a/L``
    (rear), the rotation work is ``μ W r |Δψ|`` with
    ``r = (b·sqrt(a² + (t/2)²) + a·sqrt(b² + (t/2)²)) / L``.

    Parameters
    ----------
    wheelbase
        L, m (> 0).
    track_width
        t, m (>= 0).
    cg_to_front_axle
        a, m, in [0, L]; default L/2 (then ``r = sqrt((L/2)² + (t/2)²)``).
    """
    wb = _positive(wheelbase, "wheelbase", "m")
    t = _nonnegative(track_width, "track_width", "m")
    if cg_to_front_axle is None:
        a = wb / 2.0
    else:
        a = _nonnegative(cg_to_front_axle, "cg_to_front_axle", "m")
        if np.any(a > wb):
            raise InputError("cg_to_front_axle", f"{float(np.max(a)):g} m", "[0, wheelbase]")
    b = wb - a
    half = t / 2.0
    return (b * np.hypot(a, half) + a * np.hypot(b, half)) / wb


def rotation_arc(yaw_change: ArrayLike, sweep_radius: ArrayLike) -> Array:
    """Arc swept by the tyres while the vehicle yaws by ``yaw_change``: ``r |Δψ|``, m.

    Parameters
    ----------
    yaw_change
        Δψ, rad (the sign is irrelevant; more than one turn is allowed).
    sweep_radius
        r, m, e.g. :func:`tyre_sweep_radius`.
    """
    dpsi = _finite(yaw_change, "yaw_change")
    r = _nonnegative(sweep_radius, "sweep_radius", "m")
    return np.abs(dpsi) * r


# --------------------------------------------------------------------------- path segments
@dataclass(frozen=True, eq=False)
class PathSegment:
    """One stretch of a vehicle's run-out (a surface zone or a polyline leg).

    All fields are SI and may be numpy arrays (draws) that broadcast.

    Attributes
    ----------
    length
        Length of the c.g. path on this segment, m (>= 0).
    friction
        Sliding friction μ of the tyres on this surface: a number, a
        :class:`FrictionCurve`, :class:`ExponentialFriction` or a function of
        speed (m/s) returning μ elementwise for arrays.
    rolling_resistance
        μ_r, force per weight (>= 0; 0.01–0.02 for cars, §12).
    slip_angle
        β, rad, angle between the c.g. path and the vehicle's longitudinal
        axis (0: rolling straight, π/2: pure sideslip).
    locked_fraction
        λ in [0, 1], share of the weight on locked (sliding) wheels, or the
        braking efficiency.
    grade
        Rise over run in the direction of travel (positive uphill).
    rotation_arc
        Arc swept by the tyres about the c.g. on this segment, m (>= 0);
        see :func:`rotation_arc`.
    drag_force
        Fixed resisting force along the path (dragged parts), N (>= 0).
    kerb_height
        Height the vehicle is lifted where this segment starts (a kerb), m.
    kerb_loss
        Impact loss at that kerb, J (>= 0).
    label
        Free text (surface name) for tables and figures.
    """

    length: ArrayLike
    friction: FrictionLike
    rolling_resistance: ArrayLike = 0.0
    slip_angle: ArrayLike = 0.0
    locked_fraction: ArrayLike = 0.0
    grade: ArrayLike = 0.0
    rotation_arc: ArrayLike = 0.0
    drag_force: ArrayLike = 0.0
    kerb_height: ArrayLike = 0.0
    kerb_loss: ArrayLike = 0.0
    label: str = ""

    def __post_init__(self) -> None:
        checks: dict[str, Array] = {
            "length": _check_length(self.length, "length"),
            "rolling_resistance": _nonnegative(self.rolling_resistance, "rolling_resistance"),
            "slip_angle": _finite(self.slip_angle, "slip_angle"),
            "locked_fraction": _fraction(self.locked_fraction, "locked_fraction"),
            "grade": _finite(self.grade, "grade"),
            "rotation_arc": _nonnegative(self.rotation_arc, "rotation_arc", "m"),
            "drag_force": _nonnegative(self.drag_force, "drag_force", "N"),
            "kerb_height": _nonnegative(self.kerb_height, "kerb_height", "m"),
            "kerb_loss": _nonnegative(self.kerb_loss, "kerb_loss", "J"),
        }
        for name, arr in checks.items():
            object.__setattr__(self, name, store(arr))
        mu, _ = _normalise_friction(self.friction, "friction")
        if mu is not None:
            object.__setattr__(self, "friction", store(mu))
        elif np.any((checks["length"] == 0) & (checks["rotation_arc"] > 0)):
            raise InputError(
                "rotation_arc",
                f"{float(np.max(checks['rotation_arc'])):g} m on a segment of length 0",
                reason="a spin on the spot needs a constant friction; give the segment a length "
                "(the rotation work is spread over it) or a constant μ",
            )

    @classmethod
    def from_components(
        cls,
        rolling_distance: ArrayLike,
        sideslip_distance: ArrayLike,
        friction: FrictionLike,
        **kwargs: Any,
    ) -> PathSegment:
        """Segment from the path's components along and across the wheels (§12).

        ``length = hypot(rolling, sideslip)``, ``slip_angle = atan2(sideslip,
        rolling)``, so that the sideslip and rolling items are
        ``μ W · sideslip_distance`` and ``μ_r W · rolling_distance``.

        Parameters
        ----------
        rolling_distance, sideslip_distance
            m (>= 0).
        friction
            μ, as for :class:`PathSegment`.
        **kwargs
            Other :class:`PathSegment` fields.
        """
        roll = _check_length(rolling_distance, "rolling_distance")
        side = _check_length(sideslip_distance, "sideslip_distance")
        # fresh arrays: frozen here, the segment keeps them without a copy
        length = frozen(np.hypot(roll, side))
        return cls(length, friction, slip_angle=frozen(np.arctan2(side, roll)), **kwargs)

    @property
    def rolling_distance(self) -> Array:
        """Component of the path along the wheels, m."""
        return np.asarray(self.length) * np.abs(np.cos(self.slip_angle))

    @property
    def sideslip_distance(self) -> Array:
        """Component of the path across the wheels, m."""
        return np.asarray(self.length) * np.abs(np.sin(self.slip_angle))

    def scaled_friction(self, factor: float) -> PathSegment:
        """The same segment with its sliding friction multiplied by ``factor``."""
        if _is_function(self.friction):
            return dataclasses.replace(self, friction=ScaledFriction(self.friction, factor))
        return dataclasses.replace(self, friction=np.asarray(self.friction) * factor)

    def law(
        self, mass: ArrayLike, gravity: float = STANDARD_GRAVITY, *, extension: bool = False
    ) -> ResistanceLaw:
        """The deceleration law of this segment for a vehicle of ``mass`` (kg).

        With ``extension=True``: the same surface continued without end and
        without rotation or kerb (how a forward run-out continues beyond the
        given path).
        """
        law, continued = self.laws(mass, gravity)
        return continued if extension else law

    def laws(
        self, mass: ArrayLike, gravity: float = STANDARD_GRAVITY
    ) -> tuple[ResistanceLaw, ResistanceLaw]:
        """``(law(mass, gravity), law(mass, gravity, extension=True))`` from one evaluation."""
        return _segment_laws(self, _positive(mass, "mass", "kg"), gravity)

    def extension(self) -> PathSegment:
        """The same surface continued beyond the path: without rotation or kerb."""
        return dataclasses.replace(self, rotation_arc=0.0, kerb_height=0.0, kerb_loss=0.0)


@dataclass(frozen=True, eq=False)
class Surface:
    """A surface zone: sliding friction and rolling resistance (see :class:`PathSegment`)."""

    friction: FrictionLike
    rolling_resistance: ArrayLike = 0.0
    label: str = ""


def segment_between(
    start: ArrayLike,
    end: ArrayLike,
    heading: float,
    surface: Surface,
    *,
    yaw_change: float = 0.0,
    sweep_radius: float = 0.0,
    **kwargs: Any,
) -> PathSegment:
    """Straight segment from the separation position to the rest position.

    The path is decomposed against the vehicle's longitudinal axis at
    separation (the paper's "original direction of motion", §12), and the
    heading change gives the rotation arc ``sweep_radius · |yaw_change|``.

    Parameters
    ----------
    start, end
        (x, y) of the c.g., m.
    heading
        Direction of the vehicle's longitudinal axis, rad (ISO 8855 yaw).
    surface
        :class:`Surface` of the segment.
    yaw_change
        Heading change from separation to rest, rad (signed; may exceed π).
    sweep_radius
        m, e.g. :func:`tyre_sweep_radius`.
    **kwargs
        Further :class:`PathSegment` fields (grade, locked_fraction, ...).
    """
    return polyline_path(
        [start, end],
        [surface],
        heading,
        yaw_change=yaw_change,
        sweep_radius=sweep_radius,
        **kwargs,
    )[0]


def polyline_path(
    points: ArrayLike,
    surfaces: Sequence[Surface],
    heading: float,
    *,
    yaw_change: float = 0.0,
    sweep_radius: float = 0.0,
    **kwargs: Any,
) -> tuple[PathSegment, ...]:
    """Segments of a c.g. path given as a polyline crossing surface zones.

    Each leg gets its own :class:`Surface`; its slip angle is the leg's
    course minus ``heading`` (the decomposition against the vehicle's axis
    at separation, §12), and the yaw change is shared among the legs in
    proportion to their length. Put a vertex wherever the path crosses
    from one surface into another.

    Parameters
    ----------
    points
        (n + 1, 2) array of c.g. positions, m; the first is the separation
        position, the last the rest position.
    surfaces
        n surfaces, one per leg.
    heading
        Vehicle axis direction at separation, rad (ISO 8855 yaw).
    yaw_change
        Total heading change from separation to rest, rad.
    sweep_radius
        m (see :func:`tyre_sweep_radius`).
    **kwargs
        Further :class:`PathSegment` fields applied to every leg.

    Returns
    -------
    tuple of PathSegment
    """
    pts = _finite(points, "points")
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise InputError(
            "points",
            f"shape {pts.shape}",
            reason="give two or more (x, y) points as an (n + 1, 2) array",
        )
    if len(surfaces) != pts.shape[0] - 1:
        raise InputError(
            "surfaces",
            f"{len(surfaces)} surfaces for {pts.shape[0] - 1} legs",
            reason="give one surface per leg",
        )
    psi = float(_finite(heading, "heading"))
    dpsi = float(_finite(yaw_change, "yaw_change"))
    r = float(_nonnegative(sweep_radius, "sweep_radius", "m"))
    legs = np.diff(pts, axis=0)
    lengths = np.hypot(legs[:, 0], legs[:, 1])
    total = float(lengths.sum())
    courses = np.arctan2(legs[:, 1], legs[:, 0])
    segments = []
    for leg_length, course, surf in zip(lengths, courses, surfaces, strict=True):
        share = leg_length / total if total > 0 else 1.0 / len(surfaces)
        segments.append(
            PathSegment(
                float(leg_length),
                surf.friction,
                rolling_resistance=surf.rolling_resistance,
                slip_angle=float(course - psi) if leg_length > 0 else 0.0,
                rotation_arc=abs(dpsi) * share * r,
                label=surf.label,
                **kwargs,
            )
        )
    return tuple(segments)


def check_segments(segments: Sequence[PathSegment] | PathSegment) -> tuple[PathSegment, ...]:
    if isinstance(segments, PathSegment):
        return (segments,)
    segs = tuple(segments)
    if not segs:
        raise InputError("segments", "[]", reason="give at least one path segment")
    for i, s in enumerate(segs):
        if not isinstance(s, PathSegment):
            raise InputError(f"segments[{i}]", type(s).__name__, reason="is not a PathSegment")
    return segs


# --------------------------------------------------------------------------- run-out work
@dataclass(frozen=True)
class RunoutWork(Result):
    """Work of each resistance along a run-out, J (paper §12's table).

    Attributes
    ----------
    sideslip
        Friction of the free wheels sliding across their planes, J.
    rolling
        Rolling resistance of the free wheels, J.
    rotation
        Friction of the tyres sweeping arcs while the vehicle yaws, J.
    braking
        Friction of the locked wheels, J.
    grade
        Work against gravity, J (negative downhill).
    kerb
        Lifting over kerbs and kerb-impact losses, J.
    drag
        Fixed forces (dragged parts), J.
    total
        Sum of the items, J: equal to the kinetic energy used up.
    distance
        Path length travelled, m.
    """

    field_kinds = MappingProxyType(
        {
            **dict.fromkeys(
                ("sideslip", "rolling", "rotation", "braking", "grade", "kerb", "drag", "total"),
                "energy",
            ),
            "distance": "length",
        }
    )

    sideslip: Array
    rolling: Array
    rotation: Array
    braking: Array
    grade: Array
    kerb: Array
    drag: Array
    total: Array
    distance: Array

    @property
    def items(self) -> dict[str, Array]:
        """The work items by name (without total and distance), J."""
        return {
            "sideslip": self.sideslip,
            "rolling": self.rolling,
            "rotation": self.rotation,
            "braking": self.braking,
            "grade": self.grade,
            "kerb": self.kerb,
            "drag": self.drag,
        }


def itemise(
    segments: Sequence[PathSegment],
    m: Array,
    gravity: float,
    distances: Sequence[ArrayLike],
    friction_distances: Sequence[ArrayLike],
    entry_losses: Sequence[ArrayLike],
) -> RunoutWork:
    """Work items from each segment's travelled distance D, ∫μ ds and entry loss.

    ``m`` is the checked mass, kg; the rest as in ``_runout_kernels.work_items``.
    """
    per_segment = [
        [*_fields(seg), d, md, e]
        for seg, d, md, e in zip(
            segments, distances, friction_distances, entry_losses, strict=True
        )
    ]
    shape = shape_of(m, *(x for values in per_segment for x in values))
    n = math.prod(shape)
    items = [np.zeros(n) for _ in ITEM_KEYS]
    total, distance = np.zeros(n), np.zeros(n)
    for values in per_segment:
        args = [flat(x, shape) for x in values]
        _kernels()._items_kernel(
            *args[:10], flat(m, shape), float(gravity), *args[10:], *items, total, distance
        )
    return RunoutWork(
        **{key: x.reshape(shape) for key, x in zip(ITEM_KEYS, items, strict=True)},
        total=total.reshape(shape),
        distance=distance.reshape(shape),
    )


def runout_work(
    mass: ArrayLike,
    segments: Sequence[PathSegment] | PathSegment,
    gravity: float = STANDARD_GRAVITY,
) -> RunoutWork:
    """Itemised work of the resistances over whole segments (constant friction), J.

    The paper's §12 table: each item over the full length of every segment
    (see the module docstring for the formulas). Broadcasts over array
    fields.

    Parameters
    ----------
    mass
        Vehicle mass, kg (its weight ``m g`` carries the friction).
    segments
        The run-out path.
    gravity
        m/s².

    Raises
    ------
    InputError
        A segment has a speed-dependent friction: its work depends on the
        speed along the path; use :func:`speed_from_runout` or
        :func:`runout_distance`, which return the itemised work as well.
    """
    m = _positive(mass, "mass", "kg")
    segs = check_segments(segments)
    for i, s in enumerate(segs):
        if _is_function(s.friction):
            raise InputError(
                f"segments[{i}].friction",
                "a speed-dependent friction",
                reason="its work depends on the speed along the path; use speed_from_runout or "
                "runout_distance, which return the itemised work",
            )
    return laws_and_work(segs, m, gravity)[1]
